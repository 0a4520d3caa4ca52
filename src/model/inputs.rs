//! Inputs of the compiled model: `input` loads lowered onto the spanning tree.
//!
//! Each input's load is `value + p`, where `p` is a parameter of its own (named
//! `input NAME`, which no source text can spell, default 0): simulations see the value, and
//! the linearization's input columns are the exact derivatives of the residual and the outputs
//! with respect to `p` (`formulate::implicit`).

use super::{flexible, joint_state_law, Body, Importer, Joint, TreePoint};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::{Dag, NodeId};
use crate::kinds::Vec3;
use crate::sema::hir::{self, BodyRef};

/// What an input loads.
#[derive(Clone, Debug)]
pub enum InputLoad {
    /// Generalized force on the coordinate of a tree joint (index into `Model::joints`).
    Joint(usize),
    /// Force along the unit vector `direction` (axes of `frame`, world when `None`) at a point.
    Force { point: TreePoint, direction: Vec3, frame: Option<usize> },
    /// Torque about the unit vector `axis` (axes of `frame`) on the body of a point (on its node
    /// for a flexible body).
    Torque { point: TreePoint, axis: Vec3, frame: Option<usize> },
    /// An increment of the prescribed coordinate of a driven tree joint: `value + p` is part of
    /// the joint's drive law (`Joint::driven`), so the input acts through the drive row.
    Motion(usize),
    /// A rise \[m\] of the runway under contact `Model::contacts[i]`: `value + p` adds to the
    /// elevation the contact sees.
    Elevation(usize),
    /// An increment \[m/s\] of the free-stream wind along world x of aero element
    /// `Model::aeros[i]` (`value` is the nominal wind speed).
    Wind(usize),
}

/// An input (`input NAME = …`).
#[derive(Clone, Debug)]
pub struct Input {
    pub name: String,
    pub span: crate::source::Span,
    pub load: InputLoad,
    /// Nominal value \[N or N·m\] over t, q, u, p.
    pub value: NodeId,
    /// Index of the parameter that carries the increment.
    pub param: usize,
    /// `N` or `N*m`.
    pub unit: String,
}

/// Lowers the hir inputs; appends one parameter per input to `params`.
#[allow(clippy::too_many_arguments)]
pub(super) fn lower(
    h: &hir::Model,
    imp: &mut Importer,
    dag: &mut Dag,
    joint_of_hir: &[usize],
    body_of_hir: &[usize],
    joints: &mut [Joint],
    bodies: &[Body],
    flex: &[flexible::FlexBody],
    params: &mut Vec<hir::Param>,
    diags: &mut Diagnostics,
) -> Vec<Input> {
    let mut out = Vec::new();
    let body = |b: BodyRef| match b {
        BodyRef::Ground => None,
        BodyRef::Body(i) => Some(body_of_hir[i]),
    };
    for i in &h.inputs {
        let value = imp.node(dag, i.value);
        let value = match joint_state_law(dag, value, h, joint_of_hir, joints) {
            Ok(v) => v,
            Err(j) => {
                diags.push(value_on_loop_joint(h, i, j));
                continue;
            }
        };
        let mut point_of = |p: &hir::PointRef, dag: &mut Dag, diags: &mut Diagnostics| -> Option<TreePoint> {
            let mut tp = TreePoint { body: body(p.body), offset: imp.vec(dag, &p.offset), node: None };
            match flexible::point_node(dag, bodies, flex, &tp) {
                Ok(n) => tp.node = n,
                Err(flexible::NotANode) => {
                    let b = tp.body.expect("flexible points are on bodies");
                    diags.push(off_the_nodes(i, &bodies[b]));
                    return None;
                }
            }
            Some(tp)
        };
        let param = params.len();
        let load = match &i.target {
            hir::InputTarget::Motion(j) => {
                let ti = joint_of_hir[*j];
                if ti == usize::MAX {
                    diags.push(motion_of_loop_joint(h, i, *j));
                    continue;
                }
                let p = dag.var(crate::eqn::Var::P(param as u32));
                let w = dag.add(value, p);
                let law = joints[ti].driven.expect("checked by sema: the joint is driven");
                joints[ti].driven = Some(dag.add(law, w));
                InputLoad::Motion(ti)
            }
            hir::InputTarget::Joint(j) => {
                let ti = joint_of_hir[*j];
                if ti == usize::MAX {
                    diags.push(load_on_loop_joint(h, i, *j));
                    continue;
                }
                InputLoad::Joint(ti)
            }
            hir::InputTarget::Force { point, direction, frame } => {
                let Some(p) = point_of(point, dag, diags) else { continue };
                InputLoad::Force { point: p, direction: imp.vec(dag, direction), frame: body(*frame) }
            }
            hir::InputTarget::Elevation(c) => InputLoad::Elevation(*c),
            hir::InputTarget::Torque { point, axis, frame } => {
                let Some(p) = point_of(point, dag, diags) else { continue };
                InputLoad::Torque { point: p, axis: imp.vec(dag, axis), frame: body(*frame) }
            }
        };
        params.push(hir::Param { name: format!("input {}", i.name), dim: i.dim, default: Dag::ZERO, span: i.span });
        out.push(Input { name: i.name.clone(), span: i.span, load, value, param, unit: input_unit(i.dim).into() });
    }
    out
}

/// The SI unit an input's value is given in: a force, a length, an angle, else a torque.
fn input_unit(dim: crate::sema::units::Dim) -> &'static str {
    match dim {
        d if d == crate::sema::units::Dim::FORCE => "N",
        d if d == crate::sema::units::Dim::LENGTH => "m",
        d if d == crate::sema::units::Dim::ANGLE => "rad",
        _ => "N*m",
    }
}

/// The error for an input whose value uses the coordinate of loop-closing joint `j`.
fn value_on_loop_joint(h: &hir::Model, i: &hir::Input, j: usize) -> Diagnostic {
    Diagnostic::error(
        Code::UnsupportedJointForce,
        format!("the value of input `{}` uses joint `{}`, which closes a kinematic loop", i.name, h.joints[j].name),
    )
    .at(i.span, "this input")
    .also(h.joints[j].span, "a loop-closing joint has no coordinate of its own")
    .hint("write the value with coordinates of tree joints")
}

/// The error for an input on a flexible body at a point that is none of its nodes.
fn off_the_nodes(i: &hir::Input, body: &Body) -> Diagnostic {
    Diagnostic::error(Code::NoSuchNode, format!("input `{}` acts on flexible body `{}` away from its nodes", i.name, body.name))
        .at(i.span, "this input")
        .also(body.span, "this body")
        .hint("load a node: `point tip = node(10)` in the body, then `force(body.tip, …)`")
}

/// The error for a motion input on loop-closing joint `j`.
fn motion_of_loop_joint(h: &hir::Model, i: &hir::Input, j: usize) -> Diagnostic {
    Diagnostic::error(
        Code::UnsupportedJointForce,
        format!("input `{}` moves joint `{}`, which closes a kinematic loop", i.name, h.joints[j].name),
    )
    .at(i.span, "this input")
    .hint("drive a joint of the spanning tree")
}

/// The error for a force input on loop-closing joint `j`.
fn load_on_loop_joint(h: &hir::Model, i: &hir::Input, j: usize) -> Diagnostic {
    Diagnostic::error(
        Code::UnsupportedJointForce,
        format!("input `{}` acts on joint `{}`, which closes a kinematic loop", i.name, h.joints[j].name),
    )
    .at(i.span, "this input")
    .also(h.joints[j].span, "this joint closes a loop: it is a constraint, not a coordinate")
    .hint("declare this joint before the one that now closes the loop, or load a point with `force(POINT, [x, y, z])`")
}
