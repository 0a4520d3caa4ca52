//! Lowering a model to its tree: the spanning tree of the bodies, the tree and loop joints with
//! their geometry in the frames of their ends, and the springs and measurements in tree indices.

use super::{
    flexible, joint_state_law, world_reference, Body, Importer, Joint, JointRef, LoopJoint, Spring, SpringKind, StateInfo, TreeMeasure,
    TreePoint,
};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::{Dag, Var};
use crate::kinds::sym::{dot3, identity, mat_mul, mat_vec, normalize, scale3, sub3, transpose};
use crate::kinds::{JointKind, Mat3, Vec3};
use crate::sema::hir::{self, BodyRef, Measure, PointRef};

/// The spanning tree of a model's bodies, found breadth-first from the ground.
pub(super) struct Tree {
    /// hir body indices in tree order.
    pub(super) order: Vec<usize>,
    /// Tree index of each hir body.
    pub(super) body_of_hir: Vec<usize>,
    /// The joint to its parent of each hir body: (hir joint, reversed).
    pub(super) tree_joint: Vec<Option<(usize, bool)>>,
    /// hir joints that close loops.
    pub(super) cut: Vec<usize>,
}

impl Tree {
    /// The tree index of a body (`None`: the ground).
    fn body(&self, b: BodyRef) -> Option<usize> {
        match b {
            BodyRef::Ground => None,
            BodyRef::Body(b) => Some(self.body_of_hir[b]),
        }
    }
}

/// Searches the joints breadth-first from the ground as undirected edges: a joint that reaches
/// a new body is its tree joint, one that reaches a body met before closes a loop. Two kinds
/// of joint are put off until the search has nothing else left: those marked `closes_loop`
/// (they always close a loop) and those that would carry a flexible body at a node its modes
/// move (the body's frame follows its tree joint, so another joint at a clamped node should
/// carry it; if none does, the joint becomes the tree joint and lowering reports it). Reports
/// ground-to-ground joints, loop joints that cannot close loops, multi-axis joints written
/// child first and bodies the search does not reach.
pub(super) fn spanning_tree(dag: &Dag, h: &hir::Model, diags: &mut Diagnostics) -> Tree {
    let nb = h.bodies.len();
    let mut order: Vec<usize> = Vec::new();
    let mut body_of_hir = vec![usize::MAX; nb];
    let mut tree_joint: Vec<Option<(usize, bool)>> = vec![None; nb];
    let mut used = vec![false; h.joints.len()];
    let mut cut: Vec<usize> = Vec::new();
    let mut deferred: Vec<usize> = Vec::new();
    let mut frontier = vec![BodyRef::Ground];
    loop {
        while let Some(b) = frontier.first().copied() {
            frontier.remove(0);
            for (ji, j) in h.joints.iter().enumerate() {
                if used[ji] {
                    continue;
                }
                let (other, reversed) = if j.parent == b {
                    (j.child, false)
                } else if j.child == b {
                    (j.parent, true)
                } else {
                    continue;
                };
                if let BodyRef::Body(o) = other {
                    if body_of_hir[o] == usize::MAX && (j.closes_loop.is_some() || elastic_end(dag, h, ji, o)) {
                        if !deferred.contains(&ji) {
                            deferred.push(ji);
                        }
                        continue;
                    }
                }
                used[ji] = true;
                reach(h, ji, other, reversed, diags, &mut body_of_hir, &mut order, &mut tree_joint, &mut cut, &mut frontier);
            }
        }
        // Nothing else reaches a new body: the first joint put off for its flexible end that
        // still does becomes a tree joint, and the search goes on from its body.
        let next = deferred.iter().position(|&ji| {
            let j = &h.joints[ji];
            let reached = |b| is_reached(&body_of_hir, b);
            !used[ji] && j.closes_loop.is_none() && reached(j.parent) != reached(j.child)
        });
        let Some(i) = next else { break };
        let ji = deferred.remove(i);
        let j = &h.joints[ji];
        let reversed = matches!(j.parent, BodyRef::Body(p) if body_of_hir[p] == usize::MAX);
        used[ji] = true;
        let other = if reversed { j.parent } else { j.child };
        reach(h, ji, other, reversed, diags, &mut body_of_hir, &mut order, &mut tree_joint, &mut cut, &mut frontier);
    }
    for ji in deferred {
        if used[ji] {
            continue;
        }
        let j = &h.joints[ji];
        let reached = |b| is_reached(&body_of_hir, b);
        if reached(j.parent) && reached(j.child) {
            match loop_kind_error(h, ji) {
                Some(d) => diags.push(d),
                None => cut.push(ji),
            }
        } else if let (Some(at), BodyRef::Body(o)) = (j.closes_loop, if reached(j.parent) { j.child } else { j.parent }) {
            diags.push(
                Diagnostic::error(
                    Code::NotConnected,
                    format!("joint `{}` closes a loop, but only it reaches body `{}`", j.name, h.bodies[o].name),
                )
                .at(at, "marked as closing a loop")
                .also(j.span, "no other chain of joints reaches the body")
                .hint("remove `closes_loop = true`, or join the body to the mechanism by another joint that carries it"),
            );
        }
    }
    for (bi, b) in h.bodies.iter().enumerate() {
        if body_of_hir[bi] == usize::MAX && !diags.has_errors() {
            diags.push(
                Diagnostic::error(Code::NotConnected, format!("body `{}` is not connected to the ground", b.name))
                    .at(b.span, "floats: no chain of joints reaches the ground")
                    .hint(format!("join it to another body, or make it a flying body with `joint {0}_free: free(ground, {0})`", b.name)),
            );
        }
    }
    Tree { order, body_of_hir, tree_joint, cut }
}

/// Whether the search has reached `b` (the ground always).
fn is_reached(body_of_hir: &[usize], b: BodyRef) -> bool {
    match b {
        BodyRef::Ground => true,
        BodyRef::Body(i) => body_of_hir[i] != usize::MAX,
    }
}

/// Joint `ji`, met from a body of the tree, reaches `other`: its tree joint if `other` is new,
/// a loop-closing joint otherwise.
#[allow(clippy::too_many_arguments)]
fn reach(
    h: &hir::Model,
    ji: usize,
    other: BodyRef,
    reversed: bool,
    diags: &mut Diagnostics,
    body_of_hir: &mut [usize],
    order: &mut Vec<usize>,
    tree_joint: &mut [Option<(usize, bool)>],
    cut: &mut Vec<usize>,
    frontier: &mut Vec<BodyRef>,
) {
    let j = &h.joints[ji];
    let reached = match other {
        // Both ends on the ground.
        BodyRef::Ground if j.parent == j.child => {
            diags.push(
                Diagnostic::error(Code::SelfJoint, format!("joint `{}` connects the ground to the ground", j.name))
                    .at(j.span, "both ends are on the ground"),
            );
            return;
        }
        // A joint to the ground met from its body (it was put off): it closes a loop.
        BodyRef::Ground => true,
        BodyRef::Body(o) => body_of_hir[o] != usize::MAX,
    };
    if reached {
        match loop_kind_error(h, ji) {
            Some(d) => diags.push(d),
            None => cut.push(ji),
        }
        return;
    }
    if reversed && !(j.kind.is_single() || j.kind == JointKind::Fixed) {
        diags.push(
            Diagnostic::error(Code::ReversedJoint, format!("{} joint `{}` is written child first", j.kind.name(), j.name))
                .at(j.parent_span, "written first, but this is the child (farther from the ground)")
                .also(j.child_span, "this end is nearer the ground: it is the parent")
                .hint(format!("swap the two bodies: `{}({}, {}, …)`", j.kind.name(), h.body_name(j.child), h.body_name(j.parent))),
        );
        return;
    }
    let BodyRef::Body(o) = other else { return };
    body_of_hir[o] = order.len();
    order.push(o);
    tree_joint[o] = Some((ji, reversed));
    frontier.push(other);
}

/// Whether joint `ji` sits on flexible body `o` at a node its modes move (from the joint's and
/// the body's reference placement; a placement not known at compile time counts as not).
fn elastic_end(dag: &Dag, h: &hir::Model, ji: usize, o: usize) -> bool {
    let b = &h.bodies[o];
    let Some(f) = &b.flexible else { return false };
    let c = |v: &Vec3| -> Option<[f64; 3]> { Some([dag.as_const(v[0])?, dag.as_const(v[1])?, dag.as_const(v[2])?]) };
    let (Some(x), Some(at)) = (c(&h.joints[ji].position), c(&b.position)) else { return false };
    let mut r = [[0.0; 3]; 3];
    for (i, row) in b.orientation.iter().enumerate() {
        match c(row) {
            Some(v) => r[i] = v,
            None => return false,
        }
    }
    // Body-frame offset Rᵀ (x − at).
    let d = [x[0] - at[0], x[1] - at[1], x[2] - at[2]];
    let local: [f64; 3] = std::array::from_fn(|k| (0..3).map(|i| r[i][k] * d[i]).sum());
    let size = f.mesh.nodes.iter().map(|p| p.iter().map(|c| c * c).sum::<f64>().sqrt()).fold(1.0, f64::max);
    let Some(node) = f.mesh.nodes.iter().position(|p| (0..3).all(|k| (p[k] - local[k]).abs() <= 1e-9 * size)) else { return false };
    let per = f.mesh.per_node();
    f.basis.shapes.iter().any(|s| (0..per).any(|c| s[node * per + c] != 0.0))
}

/// One model being lowered: its tree, the model's DAG with the importer of hir nodes, and the
/// reference frames of the tree bodies once [`Lowering::bodies`] has run.
pub(super) struct Lowering<'p> {
    pub(super) program: &'p hir::Program,
    pub(super) h: &'p hir::Model,
    pub(super) tree: Tree,
    pub(super) dag: Dag,
    pub(super) imp: Importer<'p>,
    pub(super) ref_pos: Vec<Vec3>,
    pub(super) ref_rot: Vec<Mat3>,
}

/// The tree joints and the generalized coordinates and speeds they define.
pub(super) struct TreeJoints {
    pub(super) joints: Vec<Joint>,
    pub(super) coordinates: Vec<StateInfo>,
    pub(super) speeds: Vec<StateInfo>,
    pub(super) quaternions: Vec<usize>,
    pub(super) joint_of_hir: Vec<usize>,
}

impl Lowering<'_> {
    /// The reference frame of a tree body, or the world's (`None`: the ground).
    fn frame(&self, b: Option<usize>) -> (Vec3, Mat3) {
        match b {
            None => ([Dag::ZERO; 3], identity()),
            Some(p) => (self.ref_pos[p], self.ref_rot[p]),
        }
    }

    /// A point with tree indices, its offset in the model's DAG (node not yet known).
    fn tree_point(&mut self, p: &PointRef) -> TreePoint {
        TreePoint { body: self.tree.body(p.body), offset: self.imp.vec(&mut self.dag, &p.offset), node: None }
    }

    /// The bodies in tree order, and their reference frames.
    pub(super) fn bodies(&mut self) -> Vec<Body> {
        let (h, dag, imp) = (self.h, &mut self.dag, &mut self.imp);
        let mut bodies = Vec::new();
        for &hb in &self.tree.order {
            let b = &h.bodies[hb];
            bodies.push(Body {
                name: b.name.clone(),
                span: b.span,
                hir: hb,
                mass: imp.node(dag, b.mass),
                inertia: imp.mat(dag, &b.inertia),
                com: imp.vec(dag, &b.com),
                flex: None,
            });
            self.ref_pos.push(imp.vec(dag, &b.position));
            self.ref_rot.push(imp.mat(dag, &b.orientation));
        }
        bodies
    }

    /// One joint per tree body, its coordinates and speeds laid out in tree order.
    pub(super) fn tree_joints(&mut self) -> TreeJoints {
        let h = self.h;
        let mut out = TreeJoints {
            joints: Vec::new(),
            coordinates: Vec::new(),
            speeds: Vec::new(),
            quaternions: Vec::new(),
            joint_of_hir: vec![usize::MAX; h.joints.len()],
        };
        let (mut qo, mut uo) = (0, 0);
        for ti in 0..self.tree.order.len() {
            let (hj, reversed) = self.tree.tree_joint[self.tree.order[ti]].expect("every tree body has a joint");
            let j = &h.joints[hj];
            out.joint_of_hir[hj] = ti;
            let state = |c: &crate::kinds::State| StateInfo { name: c.name(&j.name), unit: c.unit.into(), joint: ti };
            out.coordinates.extend(j.kind.coordinates(h.space).iter().map(state));
            out.speeds.extend(j.kind.speeds(h.space).iter().map(state));
            out.quaternions.extend(j.kind.quaternion(h.space).map(|k| qo + k));
            let joint = self.tree_joint(ti, hj, reversed, qo, uo);
            qo += joint.nq;
            uo += joint.nu;
            out.joints.push(joint);
        }
        out
    }

    /// The joint of tree body `ti` (hir joint `hj`), its geometry in the parent's and the
    /// child's frames, its first coordinate `qo` and speed `uo`.
    fn tree_joint(&mut self, ti: usize, hj: usize, reversed: bool, qo: usize, uo: usize) -> Joint {
        let h = self.h;
        let j = &h.joints[hj];
        let parent = self.tree.body(if reversed { j.child } else { j.parent });
        let (rp0, cp0) = self.frame(parent);
        let child = (self.ref_pos[ti], self.ref_rot[ti]);
        let (dag, imp) = (&mut self.dag, &mut self.imp);
        let g = joint_geometry(dag, imp, j, reversed, (rp0, cp0), child);
        let axis2 = match j.kind {
            JointKind::Universal => {
                let a = imp.vec(dag, &j.axis2.expect("universal joints have axis2"));
                let ap = mat_vec(dag, &transpose(&cp0), &a);
                normalize(dag, &ap)
            }
            JointKind::Planar => in_plane_axis(dag, &g.axis, &self.program.dag, &h.params),
            _ => [Dag::ZERO; 3],
        };
        let lead = match j.pitch {
            Some(p) => {
                let p = imp.node(dag, p);
                let tau = dag.constant(std::f64::consts::TAU);
                dag.div(p, tau)
            }
            None => Dag::ZERO,
        };
        Joint {
            name: j.name.clone(),
            span: j.span,
            hir: hj,
            kind: j.kind,
            parent,
            reversed,
            s_parent: g.s_a,
            s_child: g.s_b,
            axis: g.axis,
            axis2,
            lead,
            c0: g.c0,
            q_offset: qo,
            u_offset: uo,
            nq: j.kind.coordinates(h.space).len(),
            nu: j.kind.dof(h.space),
            driven: j.driven.map(|(n, _)| imp.node(dag, n)),
            driven_span: j.driven.map(|(_, s)| s),
            stop: j.stop.map(|st| (imp.node(dag, st.lo), imp.node(dag, st.hi), st.restitution, st.span)),
            parent_node: None,
        }
    }

    /// The loop-closing joints, with the geometry of tree joints (`a` as the parent, `b` as
    /// the child), and the index in them of each hir joint.
    pub(super) fn loop_joints(&mut self) -> (Vec<LoopJoint>, Vec<usize>) {
        let h = self.h;
        let mut loops = Vec::new();
        let mut loop_of_hir = vec![usize::MAX; h.joints.len()];
        self.tree.cut.sort_unstable();
        for ci in 0..self.tree.cut.len() {
            let ji = self.tree.cut[ci];
            let j = &h.joints[ji];
            let (a, b) = (self.tree.body(j.parent), self.tree.body(j.child));
            let (fa, fb) = (self.frame(a), self.frame(b));
            let (dag, imp) = (&mut self.dag, &mut self.imp);
            let g = joint_geometry(dag, imp, j, false, fa, fb);
            let axis2 = match j.axis2 {
                Some(a2) => {
                    let w = imp.vec(dag, &a2);
                    let ap = mat_vec(dag, &transpose(&fa.1), &w);
                    normalize(dag, &ap)
                }
                None => [Dag::ZERO; 3],
            };
            loop_of_hir[ji] = loops.len();
            loops.push(LoopJoint {
                name: j.name.clone(),
                span: j.span,
                hir: ji,
                kind: j.kind,
                a,
                b,
                s_a: g.s_a,
                s_b: g.s_b,
                axis: g.axis,
                axis2,
                c0: g.c0,
                node_a: None,
                node_b: None,
            });
        }
        (loops, loop_of_hir)
    }

    /// The spring-dampers with tree indices; those on loop-closing joints, or with load laws
    /// of their coordinates, are reported.
    pub(super) fn springs(&mut self, joint_of_hir: &[usize], joints: &[Joint], diags: &mut Diagnostics) -> Vec<Spring> {
        let h = self.h;
        let mut springs = Vec::new();
        for s in &h.springs {
            let kind = match &s.kind {
                hir::SpringKind::PointToPoint { a, b, free_length } => {
                    let (ta, tbp) = (self.tree_point(a), self.tree_point(b));
                    let free_length = match free_length {
                        Some(l) => self.imp.node(&mut self.dag, *l),
                        None => {
                            // Default free length: the distance in the reference configuration.
                            let dag = &mut self.dag;
                            let wa = world_reference(dag, &self.ref_pos, &self.ref_rot, &ta);
                            let wb = world_reference(dag, &self.ref_pos, &self.ref_rot, &tbp);
                            let d = sub3(dag, &wb, &wa);
                            crate::kinds::sym::norm(dag, &d)
                        }
                    };
                    SpringKind::PointToPoint { a: ta, b: tbp, free_length }
                }
                hir::SpringKind::Joint { joint, offset } => {
                    if joint_of_hir[*joint] == usize::MAX {
                        let j = &h.joints[*joint];
                        diags.push(
                            Diagnostic::error(Code::UnsupportedJointForce, format!("spring-damper `{}` acts on joint `{}`, which closes a kinematic loop", s.name, j.name))
                                .at(s.span, "a spring-damper on a loop-closing joint")
                                .also(j.span, "this joint closes a loop: it is a constraint, not a coordinate")
                                .note("joint spring-dampers act on coordinates of the spanning tree (the joints met first from the ground)")
                                .hint("declare this joint before the one that now closes the loop, or connect the two bodies with a point-to-point `spring_damper s(a, b)`"),
                        );
                        continue;
                    }
                    SpringKind::Joint { joint: joint_of_hir[*joint], offset: self.imp.node(&mut self.dag, *offset) }
                }
            };
            let law = match s.law {
                None => None,
                Some(n) => {
                    let n = self.imp.node(&mut self.dag, n);
                    match joint_state_law(&mut self.dag, n, h, joint_of_hir, joints) {
                        Ok(n) => Some(n),
                        Err(joint) => {
                            let j = &h.joints[joint];
                            diags.push(
                                Diagnostic::error(
                                    Code::UnsupportedJointForce,
                                    format!("the load of `{}` uses joint `{}`, which closes a kinematic loop", s.name, j.name),
                                )
                                .at(s.span, "this load")
                                .also(j.span, "a loop-closing joint has no coordinate of its own")
                                .hint("write the load with coordinates of tree joints"),
                            );
                            continue;
                        }
                    }
                }
            };
            let (stiffness, damping) = (self.imp.node(&mut self.dag, s.stiffness), self.imp.node(&mut self.dag, s.damping));
            springs.push(Spring {
                name: s.name.clone(),
                span: s.span,
                law,
                kind,
                stiffness,
                damping,
                stiffness_span: s.stiffness_span,
                damping_span: s.damping_span,
            });
        }
        springs
    }

    /// The measurements of the outputs with tree indices (points not yet on their nodes).
    pub(super) fn measures(&mut self, joint_of_hir: &[usize], loop_of_hir: &[usize], bodies: &[Body]) -> Vec<TreeMeasure> {
        let jr = |j: usize| if joint_of_hir[j] != usize::MAX { JointRef::Tree(joint_of_hir[j]) } else { JointRef::Loop(loop_of_hir[j]) };
        let h = self.h;
        h.measures
            .iter()
            .map(|m| {
                let tb = |b: BodyRef| self.tree.body(b);
                match *m {
                    Measure::Coordinate { joint } => TreeMeasure::Coordinate { joint: jr(joint) },
                    Measure::Rate { joint } => TreeMeasure::Rate { joint: jr(joint) },
                    Measure::Reaction { joint, frame, comp } => TreeMeasure::Reaction { joint: jr(joint), frame: tb(frame), comp },
                    Measure::ReactionTorque { joint, frame, comp } => {
                        TreeMeasure::ReactionTorque { joint: jr(joint), frame: tb(frame), comp }
                    }
                    Measure::AngularAcceleration { body, relative_to, frame, comp } => {
                        TreeMeasure::AngularAcceleration { body: tb(body), relative_to: tb(relative_to), frame: tb(frame), comp }
                    }
                    Measure::PlanarAngle { body } => TreeMeasure::PlanarAngle { body: tb(body) },
                    Measure::Rotation { body, relative_to, row, col } => {
                        TreeMeasure::Rotation { body: tb(body), relative_to: tb(relative_to), row, col }
                    }
                    Measure::SpecificForce { point, frame, comp } => {
                        let frame = tb(frame);
                        TreeMeasure::SpecificForce { point: self.tree_point(&point), frame, comp }
                    }
                    Measure::BodyEnergy { body, kinetic } => TreeMeasure::BodyEnergy { body: self.tree.body_of_hir[body], kinetic },
                    Measure::RunwayHeight { point, runway, rate } => {
                        TreeMeasure::RunwayHeight { point: self.tree_point(&point), runway, rate }
                    }
                    Measure::Drive { joint } => TreeMeasure::Drive { joint: joint_of_hir[joint] },
                    Measure::CouplerLoad { coupler } => TreeMeasure::CouplerLoad { coupler },
                    Measure::Aero { aero, quantity } => TreeMeasure::Aero { aero, quantity },
                    Measure::Airframe { element, field } => TreeMeasure::Airframe { element, field },
                    Measure::Position { point, relative_to, comp } => {
                        let relative_to = tb(relative_to);
                        TreeMeasure::Position { point: self.tree_point(&point), relative_to, comp }
                    }
                    Measure::Velocity { point, relative_to, comp } => {
                        let relative_to = tb(relative_to);
                        TreeMeasure::Velocity { point: self.tree_point(&point), relative_to, comp }
                    }
                    Measure::Acceleration { point, relative_to, comp } => {
                        let relative_to = tb(relative_to);
                        TreeMeasure::Acceleration { point: self.tree_point(&point), relative_to, comp }
                    }
                    Measure::AngularVelocity { body, relative_to, frame, comp } => {
                        TreeMeasure::AngularVelocity { body: tb(body), relative_to: tb(relative_to), frame: tb(frame), comp }
                    }
                    Measure::SpringForce { spring } => TreeMeasure::SpringForce { spring },
                    Measure::SpringLength { spring } => TreeMeasure::SpringLength { spring },
                    Measure::KineticEnergy => TreeMeasure::KineticEnergy,
                    Measure::PotentialEnergy => TreeMeasure::PotentialEnergy,
                    Measure::LinearMomentum { comp } => TreeMeasure::LinearMomentum { comp },
                    Measure::AngularMomentum { comp } => TreeMeasure::AngularMomentum { comp },
                    Measure::ModalCoordinate { body, mode } => TreeMeasure::ModalCoordinate {
                        flex: bodies[self.tree.body_of_hir[body]].flex.expect("checked by sema"),
                        mode: mode as usize,
                    },
                    Measure::ElasticRotation { point, comp } => TreeMeasure::ElasticRotation { point: self.tree_point(&point), comp },
                    Measure::SectionLoad { point, moment, comp } => {
                        TreeMeasure::SectionLoad { point: self.tree_point(&point), moment, comp }
                    }
                    Measure::ContactDeflection { contact } => TreeMeasure::ContactDeflection { contact },
                    Measure::ContactDeflectionRate { contact } => TreeMeasure::ContactDeflectionRate { contact },
                    Measure::ContactForce { contact } => TreeMeasure::ContactForce { contact },
                    Measure::ContactStation { contact } => TreeMeasure::ContactStation { contact },
                    Measure::ContactElevation { contact } => TreeMeasure::ContactElevation { contact },
                    Measure::ContactSlip { contact } => TreeMeasure::ContactSlip { contact },
                    Measure::ContactDrag { contact } => TreeMeasure::ContactDrag { contact },
                    Measure::ContactSlipAngle { contact } => TreeMeasure::ContactSlipAngle { contact },
                    Measure::ContactSideForce { contact } => TreeMeasure::ContactSideForce { contact },
                }
            })
            .collect()
    }
}

/// Puts the points of measurements on flexible bodies on their mesh nodes (they move with the
/// modes); reports points away from the nodes.
pub(super) fn place_on_nodes(
    dag: &Dag,
    bodies: &[Body],
    flex: &[flexible::FlexBody],
    measures: &mut [TreeMeasure],
    diags: &mut Diagnostics,
) {
    for m in measures {
        if let TreeMeasure::Position { point, .. }
        | TreeMeasure::Velocity { point, .. }
        | TreeMeasure::Acceleration { point, .. }
        | TreeMeasure::SpecificForce { point, .. }
        | TreeMeasure::RunwayHeight { point, .. }
        | TreeMeasure::ElasticRotation { point, .. }
        | TreeMeasure::SectionLoad { point, .. } = m
        {
            match flexible::point_node(dag, bodies, flex, point) {
                Ok(n) => point.node = n,
                Err(flexible::NotANode) => {
                    let b = point.body.expect("flexible points are on bodies");
                    diags.push(
                        Diagnostic::error(
                            Code::NoSuchNode,
                            format!("a point on flexible body `{}` is not at one of its nodes", bodies[b].name),
                        )
                        .at(bodies[b].span, "this body")
                        .hint("measure at a node: `point tip = node(10)` in the body, then `position(body.tip)`"),
                    );
                }
            }
        }
    }
}

/// Mobility by the Grübler–Kutzbach count: the body freedoms less what each joint takes,
/// less one per drive and per coupler, plus the modal coordinates.
pub(super) fn gruebler(h: &hir::Model, flexible: &[flexible::FlexBody]) -> i64 {
    let per_body = h.space.body_dof() as i64;
    // Each drive prescribes one coordinate; each coupler ties one to another.
    let drives = (h.joints.iter().filter(|j| j.driven.is_some()).count() + h.couplers.len()) as i64;
    let modal: i64 = flexible.iter().map(|f| f.n as i64).sum();
    h.joints.iter().map(|j| j.kind.dof(h.space) as i64 - per_body).sum::<i64>() + per_body * h.bodies.len() as i64 - drives + modal
}

/// Joint geometry in the frames of its two ends.
struct Geometry {
    s_a: Vec3,
    s_b: Vec3,
    axis: Vec3,
    c0: Mat3,
}

/// The joint point in the frame of each end, the unit axis in the first end's frame, and the
/// reference relative orientation, from the joint's world data and the ends' reference frames
/// (`a`: parent, `b`: child; `reversed` negates the axis of a joint turned round).
fn joint_geometry(dag: &mut Dag, imp: &mut Importer, j: &hir::Joint, reversed: bool, a: (Vec3, Mat3), b: (Vec3, Mat3)) -> Geometry {
    let ((rp0, cp0), (rc0, cc0)) = (a, b);
    let pos = imp.vec(dag, &j.position);
    let cpt = transpose(&cp0);
    let cct = transpose(&cc0);
    let (s_a, s_b) = if j.kind == JointKind::Free {
        let d = sub3(dag, &rc0, &rp0);
        (mat_vec(dag, &cpt, &d), [Dag::ZERO; 3])
    } else {
        let dp = sub3(dag, &pos, &rp0);
        let dc = sub3(dag, &pos, &rc0);
        (mat_vec(dag, &cpt, &dp), mat_vec(dag, &cct, &dc))
    };
    let axis = match j.axis {
        Some(a) => {
            let aw = imp.vec(dag, &a);
            let aw = if reversed { aw.map(|x| dag.neg(x)) } else { aw };
            let ap = mat_vec(dag, &cpt, &aw);
            normalize(dag, &ap)
        }
        None => [Dag::ZERO; 3],
    };
    let c0 = mat_mul(dag, &cpt, &cc0);
    Geometry { s_a, s_b, axis, c0 }
}

/// The first in-plane axis of a planar joint with unit normal `n`: the coordinate axis least
/// aligned with `n` (at the parameters' defaults; the first of equals) projected into the
/// plane — x for a plane with normal z, so that `slide = [x, y]` reads naturally; the second
/// is n × this.
fn in_plane_axis(dag: &mut Dag, n: &Vec3, hdag: &Dag, params: &[hir::Param]) -> Vec3 {
    let defaults: Vec<f64> = params.iter().map(|p| hdag.eval(&[p.default], |_| 0.0)[0]).collect();
    let a = dag.eval(n, |v| match v {
        Var::P(i) => defaults[i as usize],
        _ => 0.0,
    });
    let k = (0..3).min_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs())).unwrap_or(0);
    let mut helper = [Dag::ZERO; 3];
    helper[k] = Dag::ONE;
    let hn = dot3(dag, &helper, n);
    let along = scale3(dag, hn, n);
    let c = sub3(dag, &helper, &along);
    normalize(dag, &c)
}

/// Why joint `ji` cannot close a loop, if it cannot.
fn loop_kind_error(h: &hir::Model, ji: usize) -> Option<Diagnostic> {
    let j = &h.joints[ji];
    let base = |what: String| {
        Diagnostic::error(Code::ClosedLoop, format!("joint `{}` closes a kinematic loop but {what}", j.name))
            .at(j.span, "this joint closes a loop")
            .note(format!("`{}` and `{}` are already connected through other joints", h.body_name(j.parent), h.body_name(j.child)))
    };
    if j.stop.is_some() {
        return Some(
            base("has stops".into())
                .hint("stops act on a coordinate of the spanning tree: declare this joint before the joints that close the loop"),
        );
    }
    if j.driven.is_some() {
        return Some(base("is driven".into()).hint(
            "a drive must be on a joint of the spanning tree: declare this joint before the joints that close the loop, or drive another joint of the loop",
        ));
    }
    match j.kind {
        JointKind::Free => Some(base("a free joint constrains nothing".into()).hint("remove it: the bodies are already connected")),
        JointKind::Screw => Some(base("a screw joint cannot close a loop in this version".into()).hint(
            "declare the joints so that the screw is met first from the ground (it then belongs to the spanning tree), and close the loop with another joint",
        )),
        _ => None,
    }
}
