//! Flexible bodies in the compiled model: their modal coordinates and the numeric data of the
//! floating-frame formulation (inertia shape integrals, modal stiffness and damping, modal
//! geometric stiffness), and the check that everything attached to them sits where this
//! version can attach it.

use super::{Joint, LoopJoint, StateInfo, TreePoint};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::Dag;
use crate::fem::ffrf::{self, Invariants, Stiffening};
use crate::sema::hir;

/// A flexible body of the tree.
///
/// Invariants: its `n` modal coordinates η are q\[q_offset..q_offset+n\] with q̇ = u on
/// u\[u_offset..u_offset+n\]; `node_shapes[node][k]` is mode k's translation at the node
/// (body axes, m per unit η); the node is `elastic` when any mode moves it.
#[derive(Clone, Debug)]
pub struct FlexBody {
    /// Tree index of the body.
    pub body: usize,
    pub q_offset: usize,
    pub u_offset: usize,
    pub n: usize,
    pub inv: Invariants,
    /// Modal stiffness ω² \[1/s²\] and damping 2ζω \[1/s\] per mode (unit modal mass).
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    /// Modal geometric stiffness per unit gravity and centrifugal load (`None`: off).
    pub stiffening: Option<Stiffening>,
    /// Node positions in the body frame \[m\].
    pub nodes: Vec<[f64; 3]>,
    pub node_shapes: Vec<Vec<[f64; 3]>>,
    /// Per node and mode: the rotation (body axes, rad per unit η).
    pub node_rotations: Vec<Vec<[f64; 3]>>,
    /// Per node and mode: the section's internal force and moment \[N; N·m per unit η\] in
    /// the axes of the element that starts at the node (the last element at the tip), with
    /// the beam-theory signs N = EA u′, M = EI w″ (the load the outboard part puts on the
    /// inboard one at a cut).
    pub section_loads: Vec<Vec<[f64; 6]>>,
    pub elastic: Vec<bool>,
    /// Size of the mesh (largest node distance from the origin) \[m\], for point matching.
    pub size: f64,
}

impl FlexBody {
    /// The node at body-frame position `x`, if any.
    pub fn node_at(&self, x: [f64; 3]) -> Option<usize> {
        let tol = 1e-9 * self.size.max(1.0);
        self.nodes.iter().position(|p| (0..3).all(|c| (p[c] - x[c]).abs() <= tol))
    }
}

/// Builds the flexible bodies (tree order), appending their coordinates and speeds.
pub fn lower_flexible(h: &hir::Model, order: &[usize], coordinates: &mut Vec<StateInfo>, speeds: &mut Vec<StateInfo>) -> Vec<FlexBody> {
    let mut out = Vec::new();
    for (ti, &hb) in order.iter().enumerate() {
        let b = &h.bodies[hb];
        let Some(f) = &b.flexible else { continue };
        let n = f.basis.shapes.len();
        let inv = ffrf::invariants(&f.mesh, &f.basis);
        let mut held = f.spec.clamped.clone();
        held.extend(f.spec.interface.iter().copied());
        // (A free-free body has no held node for the static load cases; such a body cannot be
        // attached in this version anyway, `check_attachments`.)
        let stiffening = if f.stiffening && n > 0 && !held.is_empty() { ffrf::stiffening(&f.mesh, &f.basis, &held) } else { None };
        let p = f.mesh.per_node();
        let node_shapes: Vec<Vec<[f64; 3]>> = (0..f.mesh.nodes.len())
            .map(|k| {
                f.basis
                    .shapes
                    .iter()
                    .map(|s| if f.mesh.planar { [s[k * p], s[k * p + 1], 0.0] } else { [s[k * p], s[k * p + 1], s[k * p + 2]] })
                    .collect()
            })
            .collect();
        let node_rotations: Vec<Vec<[f64; 3]>> = (0..f.mesh.nodes.len())
            .map(|k| {
                f.basis
                    .shapes
                    .iter()
                    .map(|s| if f.mesh.planar { [0.0, 0.0, s[k * p + 2]] } else { [s[k * p + 3], s[k * p + 4], s[k * p + 5]] })
                    .collect()
            })
            .collect();
        let section_loads = section_loads(&f.mesh, &f.basis);
        let elastic = (0..f.mesh.nodes.len()).map(|k| f.basis.shapes.iter().any(|s| (0..p).any(|c| s[k * p + c] != 0.0))).collect();
        let size = f.mesh.nodes.iter().map(|x| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()).fold(0.0, f64::max);
        let (qo, uo) = (coordinates.len(), speeds.len());
        for k in 0..n {
            coordinates.push(StateInfo { name: format!("{}.eta{}", b.name, k + 1), unit: "1".into(), joint: ti });
            speeds.push(StateInfo { name: format!("{}.eta{}.rate", b.name, k + 1), unit: "1/s".into(), joint: ti });
        }
        out.push(FlexBody {
            body: ti,
            q_offset: qo,
            u_offset: uo,
            n,
            inv,
            stiffness: f.basis.frequencies.iter().map(|w| w * w).collect(),
            damping: f.basis.frequencies.iter().zip(&f.damping).map(|(w, z)| 2.0 * z * w).collect(),
            stiffening,
            nodes: f.mesh.nodes.clone(),
            node_shapes,
            node_rotations,
            section_loads,
            elastic,
            size,
        });
    }
    out
}

/// Internal loads per node and mode (see `FlexBody::section_loads`): −k d at the first node
/// of the element starting at the node, +k d at the second node of the last element.
fn section_loads(mesh: &crate::fem::Mesh, basis: &crate::fem::modal::ModalBasis) -> Vec<Vec<[f64; 6]>> {
    let p = mesh.per_node();
    let nd = 2 * p;
    (0..mesh.nodes.len())
        .map(|node| {
            let (e, sign, off) = match mesh.elements.iter().find(|e| e.nodes[0] == node) {
                Some(e) => (e, -1.0, 0),
                None => match mesh.elements.iter().find(|e| e.nodes[1] == node) {
                    Some(e) => (e, 1.0, p),
                    None => return vec![[0.0; 6]; basis.shapes.len()],
                },
            };
            let (k, _) = crate::fem::beam::element_matrices(&e.section, mesh.length(e), mesh.planar);
            basis
                .shapes
                .iter()
                .map(|s| {
                    let d = mesh.local_elastic(e, s);
                    let f: Vec<f64> = (0..p).map(|i| sign * (0..nd).map(|j| k[(off + i) * nd + j] * d[j]).sum::<f64>()).collect();
                    if mesh.planar {
                        [f[0], f[1], 0.0, 0.0, 0.0, f[2]]
                    } else {
                        [f[0], f[1], f[2], f[3], f[4], f[5]]
                    }
                })
                .collect()
        })
        .collect()
}

/// Where joints and spring-dampers attach to flexible bodies: a tree joint whose parent is
/// flexible sits on a node (it rides on the node's elastic motion: `Joint::parent_node`); a
/// spring-damper end on a node (`TreePoint::node`); a flexible body's own joint, and loop
/// joints, at nodes the modes do not move (the clamped ones: the frame follows them). Reports
/// what does not fit.
#[allow(clippy::too_many_arguments)]
pub fn check_attachments(
    dag: &Dag,
    bodies: &[super::Body],
    flex: &[FlexBody],
    joints: &mut [Joint],
    loops: &[LoopJoint],
    springs: &mut [super::Spring],
    diags: &mut Diagnostics,
) {
    let fb = |b: usize| bodies[b].flex.map(|i| &flex[i]);
    let at = |v: &[crate::eqn::NodeId; 3]| -> Option<[f64; 3]> {
        let c: Option<Vec<f64>> = v.iter().map(|n| dag.as_const(*n)).collect();
        c.map(|c| [c[0], c[1], c[2]])
    };
    let mut later = Vec::new();
    // `child`: the flexible body is the child of a tree joint, which could be turned around
    // (a parent may attach at an elastic node); loop-closing joints cannot.
    let mut check = |body: Option<usize>, offset: &[crate::eqn::NodeId; 3], what: &str, span: crate::source::Span, child: bool| {
        let Some(b) = body else { return };
        let Some(f) = fb(b) else { return };
        let ok = at(offset).and_then(|x| f.node_at(x)).is_some_and(|k| !f.elastic[k]);
        if !ok {
            diags.push(
                Diagnostic::error(Code::FlexibleNotSolvable, format!("{what} attaches to flexible body `{}` where its modes move it", bodies[b].name))
                    .at(span, "attached here")
                    .note("a flexible body's frame follows the node of its own joint, which must be clamped in its mode set; loop-closing joints attach at clamped nodes too in this version")
                    .hint(if child {
                        "clamp that node (`modes = component(n, clamped = node(k))`), or let the flexible body be the parent of this joint"
                    } else {
                        "clamp that node (`modes = component(n, clamped = node(k))`): a joint that closes a loop attaches at a clamped node"
                    }),
            );
        }
    };
    let mut later_nodes: Vec<(usize, Option<usize>)> = Vec::new();
    for (ji, j) in joints.iter().enumerate() {
        let Some(p) = j.parent else { continue };
        let Some(f) = fb(p) else { continue };
        match at(&j.s_parent).and_then(|x| f.node_at(x)) {
            Some(k) => later_nodes.push((ji, f.elastic[k].then_some(k))),
            None => later.push(
                Diagnostic::error(Code::NoSuchNode, format!("joint `{}` is not at a node of flexible body `{}`", j.name, bodies[p].name))
                    .at(j.span, "attached here")
                    .hint("attach joints to a flexible body at its nodes: declare `point NAME = node(k)` and join `body.NAME`"),
            ),
        }
    }
    for (b, j) in joints.iter().enumerate() {
        if j.kind != crate::kinds::JointKind::Free {
            check(Some(b), &j.s_child, &format!("joint `{}`", j.name), j.span, true);
        } else if fb(b).is_some() {
            // A free flexible body: its frame needs reference conditions a clamped node gives.
            let f = fb(b).expect("checked");
            if f.elastic.iter().all(|e| *e) {
                later.push(
                    Diagnostic::error(
                        Code::FlexibleNotSolvable,
                        format!("free flexible body `{}` needs a clamped node as its frame", bodies[b].name),
                    )
                    .at(j.span, "free joint")
                    .hint("clamp the node the frame follows, `modes = component(n, clamped = node(k))`"),
                );
            }
        }
    }
    for l in loops {
        check(l.a, &l.s_a, &format!("joint `{}`", l.name), l.span, false);
        check(l.b, &l.s_b, &format!("joint `{}`", l.name), l.span, false);
    }
    for s in springs.iter_mut() {
        if let super::SpringKind::PointToPoint { a, b, .. } = &mut s.kind {
            for end in [a, b] {
                let Some(body) = end.body else { continue };
                let Some(f) = fb(body) else { continue };
                match at(&end.offset).and_then(|x| f.node_at(x)) {
                    Some(k) => end.node = f.elastic[k].then_some(k),
                    None => later.push(
                        Diagnostic::error(
                            Code::NoSuchNode,
                            format!("spring-damper `{}` is not at a node of flexible body `{}`", s.name, bodies[body].name),
                        )
                        .at(s.span, "attached here")
                        .hint("attach it at a node: declare `point NAME = node(k)` and use `body.NAME`"),
                    ),
                }
            }
        }
    }
    for (ji, node) in later_nodes {
        joints[ji].parent_node = node;
    }
    for d in later {
        diags.push(d);
    }
}

/// A point on a flexible body that is not at one of its nodes.
#[derive(Debug)]
pub struct NotANode;

/// The node of a point on a flexible body (for outputs): `None` on rigid bodies.
pub fn point_node(dag: &Dag, bodies: &[super::Body], flex: &[FlexBody], p: &TreePoint) -> Result<Option<usize>, NotANode> {
    let Some(b) = p.body else { return Ok(None) };
    let Some(fi) = bodies[b].flex else { return Ok(None) };
    let c: Option<Vec<f64>> = p.offset.iter().map(|n| dag.as_const(*n)).collect();
    let Some(c) = c else { return Err(NotANode) };
    flex[fi].node_at([c[0], c[1], c[2]]).map(Some).ok_or(NotANode)
}
