//! The compiled model: the mechanism as a kinematic tree in joint coordinates.
//!
//! [`lower`] turns a [`hir::Model`] into a [`Model`]: bodies ordered so that every parent comes
//! before its children, one joint per body connecting it to its parent (joints written child
//! first are turned round), joint geometry expressed in the parent's body frame, and the
//! generalized coordinates q and speeds u laid out joint by joint. Quantities stay DAG nodes
//! over the parameters; [`validate`] checks the physics numerically for given parameter values.
//!
//! Invariant of [`Model`]: `joints[i]` connects `bodies[i]` to `joints[i].parent` (an earlier
//! body or the ground); every body is reachable from the ground; the tree has no loop.

pub mod aero;
pub mod airframe_aero;
pub mod ground;
pub mod initial;
pub mod inputs;
mod lowering;
pub mod validate;

use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::{Dag, NodeId, Var};
use crate::kinds::sym::{add3, mat_vec};
use crate::kinds::{JointKind, Mat3, Space, Vec3};
use crate::sema::hir::{self, Measure};
use crate::source::Span;

pub mod flexible;

pub use initial::{initial_state, param_values, param_values_with, InitialState};
pub use validate::validate;

use lowering::{gruebler, place_on_nodes, spanning_tree, Lowering, TreeJoints};

/// A rigid body of the tree.
#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    pub span: Span,
    /// Index in `hir::Model::bodies`.
    pub hir: usize,
    /// \[kg\]
    pub mass: NodeId,
    /// About the centre of mass, body axes \[kg·m²\].
    pub inertia: Mat3,
    /// Centre of mass, body frame \[m\].
    pub com: Vec3,
    /// Index in `Model::flexible` of a flexible body (its mass, com and inertia above are
    /// those of the undeformed mesh).
    pub flex: Option<usize>,
}

/// A joint connecting a body to its parent in the tree.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub span: Span,
    /// Index in `hir::Model::joints`.
    pub hir: usize,
    pub kind: JointKind,
    /// Parent body (tree index), `None` for the ground.
    pub parent: Option<usize>,
    /// The joint was written child first and has been turned round (axis negated).
    pub reversed: bool,
    /// Joint point in the parent's body frame \[m\].
    pub s_parent: Vec3,
    /// Joint point in the child's body frame \[m\] (zero for free joints: the child origin).
    pub s_child: Vec3,
    /// Unit axis in the parent's body frame (revolute, prismatic, screw, cylindrical; the
    /// first axis of a universal joint; the normal of a planar joint; zero otherwise).
    pub axis: Vec3,
    /// Second unit axis, parent frame in the reference configuration: a universal joint's
    /// child axis, a planar joint's first in-plane direction (zero otherwise).
    pub axis2: Vec3,
    /// Slide per radian of a screw, pitch/(2π) \[m/rad\] (zero otherwise).
    pub lead: NodeId,
    /// Child orientation relative to the parent in the reference configuration, R_p0ᵀ R_c0.
    pub c0: Mat3,
    /// First generalized coordinate and speed of this joint.
    pub q_offset: usize,
    pub u_offset: usize,
    pub nq: usize,
    pub nu: usize,
    /// Prescribed coordinate q(t) \[rad\] or \[m\] of a driven joint (over `Var::Time`, `Var::P`).
    pub driven: Option<NodeId>,
    /// Where the drive is written.
    pub driven_span: Option<Span>,
    /// Rigid stops (unilateral constraints): limits (over parameters), restitution, span.
    pub stop: Option<(NodeId, NodeId, f64, Span)>,
    /// The node of a flexible parent the joint sits on, when the modes move it: the joint
    /// frame then rides on the node's elastic displacement and rotation.
    pub parent_node: Option<usize>,
}

/// A joint that closes a kinematic loop: not part of the tree, it becomes loop-closure
/// constraint rows Φ(q) = 0 between its two bodies (`formulate::constraints`).
///
/// Geometry as for a tree joint, with `a` in the role of the parent and `b` of the child:
/// the joint point is `s_a` on `a` and `s_b` on `b`, the axis is fixed in `a`'s frame, and
/// `c0` = R_a0ᵀ R_b0 is the relative orientation in the reference configuration.
#[derive(Clone, Debug)]
pub struct LoopJoint {
    pub name: String,
    pub span: Span,
    /// Index in `hir::Model::joints`.
    pub hir: usize,
    pub kind: JointKind,
    /// Tree body of the first end (`None`: the ground).
    pub a: Option<usize>,
    /// Tree body of the second end (`None`: the ground).
    pub b: Option<usize>,
    /// Joint point in `a`'s and in `b`'s frame \[m\].
    pub s_a: Vec3,
    pub s_b: Vec3,
    /// Unit axis in `a`'s frame (revolute, prismatic, cylindrical; a universal joint's first
    /// axis; a planar joint's normal; zero otherwise).
    pub axis: Vec3,
    /// A universal joint's second axis, in `a`'s frame in the reference configuration (zero
    /// otherwise).
    pub axis2: Vec3,
    pub c0: Mat3,
    /// The node of a flexible end the joint rides on, when its modes move it (`s_a`, `s_b`
    /// are then that node's position at rest): the end's point and axes follow the node's
    /// elastic displacement and rotation.
    pub node_a: Option<usize>,
    pub node_b: Option<usize>,
}

/// A coupler: the constraint row q_out − q_out,0 − N (q_in − q_in,0) = 0 between the
/// coordinates of two single-axis tree joints (`formulate::constraints`). Nodes over `Var::P`.
#[derive(Clone, Debug)]
pub struct Coupler {
    pub name: String,
    pub span: Span,
    /// Tree joints (`Model::joints`), different.
    pub input: usize,
    pub output: usize,
    /// N: output motion per input motion (1, or m/rad from a rotation to a slide).
    pub ratio: NodeId,
    /// Start coordinates q_in,0, q_out,0 \[rad or m\].
    pub input_start: NodeId,
    pub output_start: NodeId,
}

/// What a generalized coordinate or speed is, for names and units in results.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StateInfo {
    pub name: String,
    pub unit: String,
    /// Tree joint it belongs to.
    pub joint: usize,
}

/// A spring-damper with tree indices.
#[derive(Clone, Debug)]
pub enum SpringKind {
    PointToPoint { a: TreePoint, b: TreePoint, free_length: NodeId },
    Joint { joint: usize, offset: NodeId },
}

#[derive(Clone, Debug)]
pub struct Spring {
    pub name: String,
    pub span: Span,
    pub kind: SpringKind,
    pub stiffness: NodeId,
    pub damping: NodeId,
    pub stiffness_span: Option<Span>,
    pub damping_span: Option<Span>,
    /// Nonlinear load along the joint \[N or N·m\], over `Var::Q`, `Var::U`, `Var::P`,
    /// `Var::Time` (see `hir::SpringDamper::law`).
    pub law: Option<NodeId>,
}

/// A point on a tree body (`None`: the ground, offset in world coordinates).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TreePoint {
    pub body: Option<usize>,
    pub offset: Vec3,
    /// The mesh node of a point on a flexible body (it moves with the modes).
    pub node: Option<usize>,
}

/// A joint of the compiled model: in the tree (`Model::joints`) or closing a loop
/// (`Model::loops`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointRef {
    Tree(usize),
    Loop(usize),
}

/// A measurement with tree indices: `hir::Measure` after the tree is built. It is a type of
/// its own because its joints may close loops (`JointRef`), its points carry the mesh node
/// and offsets in the model's DAG, and a modal coordinate names an index of
/// `Model::flexible`; the variants otherwise follow `hir::Measure` one to one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TreeMeasure {
    Coordinate {
        joint: JointRef,
    },
    Rate {
        joint: JointRef,
    },
    /// Force \[N\] (`Reaction`) or moment about the joint point \[N·m\] (`ReactionTorque`) the
    /// joint exerts on its child (tree joints) or on its second body (loop joints), world axes.
    Reaction {
        joint: JointRef,
        frame: Option<usize>,
        comp: u8,
    },
    ReactionTorque {
        joint: JointRef,
        frame: Option<usize>,
        comp: u8,
    },
    /// The new measures of `hir::Measure` (same meaning, tree body indices).
    AngularAcceleration {
        body: Option<usize>,
        relative_to: Option<usize>,
        frame: Option<usize>,
        comp: u8,
    },
    PlanarAngle {
        body: Option<usize>,
    },
    Rotation {
        body: Option<usize>,
        relative_to: Option<usize>,
        row: u8,
        col: u8,
    },
    SpecificForce {
        point: TreePoint,
        frame: Option<usize>,
        comp: u8,
    },
    BodyEnergy {
        body: usize,
        kinetic: bool,
    },
    RunwayHeight {
        point: TreePoint,
        runway: usize,
        rate: bool,
    },
    /// Generalized force of the drive of tree joint `joint` \[N·m or N\].
    Drive {
        joint: usize,
    },
    /// Generalized force of coupler `Model::couplers[coupler]` on its output joint.
    CouplerLoad {
        coupler: usize,
    },
    /// A rotor-level quantity of aero element `Model::aeros[aero]`.
    Aero {
        aero: usize,
        quantity: hir::AeroQuantity,
    },
    /// A quantity of aerodynamics element `Model::airframes[element]`.
    Airframe {
        element: usize,
        field: hir::AirframeField,
    },
    Position {
        point: TreePoint,
        relative_to: Option<usize>,
        comp: u8,
    },
    Velocity {
        point: TreePoint,
        relative_to: Option<usize>,
        comp: u8,
    },
    Acceleration {
        point: TreePoint,
        relative_to: Option<usize>,
        comp: u8,
    },
    AngularVelocity {
        body: Option<usize>,
        relative_to: Option<usize>,
        frame: Option<usize>,
        comp: u8,
    },
    SpringForce {
        spring: usize,
    },
    SpringLength {
        spring: usize,
    },
    KineticEnergy,
    PotentialEnergy,
    LinearMomentum {
        comp: u8,
    },
    AngularMomentum {
        comp: u8,
    },
    ModalCoordinate {
        /// Index in `Model::flexible`.
        flex: usize,
        mode: usize,
    },
    ElasticRotation {
        point: TreePoint,
        comp: u8,
    },
    SectionLoad {
        point: TreePoint,
        moment: bool,
        comp: u8,
    },
    /// Penetration δ of contact `Model::contacts[i]` \[m\] (negative: clearance).
    ContactDeflection {
        contact: usize,
    },
    ContactDeflectionRate {
        contact: usize,
    },
    /// Normal force of the contact \[N\].
    ContactForce {
        contact: usize,
    },
    /// Station \[m\] and runway elevation \[m\] under the wheel.
    ContactStation {
        contact: usize,
    },
    ContactElevation {
        contact: usize,
    },
    /// Slip ratio κ \[1\] and drag load \[N\] of a contact with friction.
    ContactSlip {
        contact: usize,
    },
    ContactDrag {
        contact: usize,
    },
    /// Slip angle \[rad\] and side force \[N\] of a contact with an axle.
    ContactSlipAngle {
        contact: usize,
    },
    ContactSideForce {
        contact: usize,
    },
}

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub span: Span,
    pub space: Space,
    /// All quantities of this model, over `Var::P` (and `Var::Time`, `Var::Measure` in outputs).
    pub dag: Dag,
    pub params: Vec<hir::Param>,
    /// \[m/s²\], world frame.
    pub gravity: Vec3,
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    /// Joints cut from the tree to close kinematic loops.
    pub loops: Vec<LoopJoint>,
    pub springs: Vec<Spring>,
    pub outputs: Vec<hir::Output>,
    /// Controller states (`Var::Z` in their order), their nodes on this DAG.
    pub states: Vec<hir::State>,
    /// Couplers between joint coordinates (gear pairs).
    pub couplers: Vec<Coupler>,
    /// Rotor aerodynamics on blades; their inflow states are among `states`.
    pub aeros: Vec<aero::Aero>,
    /// Airframe aerodynamics from coefficient laws (`aerodynamics` elements).
    pub airframes: Vec<airframe_aero::Airframe>,
    /// Loads that are inputs of the linear model; each has a parameter of its own.
    pub inputs: Vec<inputs::Input>,
    /// Runways and the wheel contacts on them.
    pub runways: Vec<ground::Runway>,
    pub contacts: Vec<ground::Contact>,
    pub measures: Vec<TreeMeasure>,
    /// Reference configuration of each body (tree order): origin \[m\] and orientation.
    pub reference_position: Vec<Vec3>,
    pub reference_orientation: Vec<Mat3>,
    pub coordinates: Vec<StateInfo>,
    pub speeds: Vec<StateInfo>,
    /// Offsets in q of the unit quaternions (spherical and free joints), renormalised after
    /// every step.
    pub quaternions: Vec<usize>,
    /// Tree index of each hir joint (`usize::MAX` for loop joints) and body.
    pub joint_of_hir: Vec<usize>,
    /// Index in `loops` of each hir joint (`usize::MAX` for tree joints).
    pub loop_of_hir: Vec<usize>,
    pub body_of_hir: Vec<usize>,
    /// Mobility by the Grübler–Kutzbach count: 6 per body (3 in planar models) minus the
    /// constraints of every joint, minus one per drive (plus the modal coordinates).
    pub gruebler: i64,
    /// Flexible bodies, in tree order.
    pub flexible: Vec<flexible::FlexBody>,
}

impl Model {
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    pub fn nu(&self) -> usize {
        self.speeds.len()
    }
}

/// Builds the tree of a model. Joints met again by the breadth-first search from the ground
/// close loops and become [`LoopJoint`]s. Errors: bodies not connected to ground (E0501), loop
/// joints of kinds that cannot close a loop (E0502), multi-axis joints written child first
/// (E0505).
pub fn lower(program: &hir::Program, index: usize) -> Result<Model, Diagnostics> {
    let h = &program.models[index];
    let mut diags = Diagnostics::new();
    let tree = spanning_tree(&program.dag, h, &mut diags);
    if diags.has_errors() {
        return Err(diags);
    }
    // Bring every hir quantity of this model into the model's own DAG.
    let imp = Importer { from: &program.dag, cache: rustc_hash::FxHashMap::default() };
    let mut lw = Lowering { program, h, tree, dag: Dag::new(), imp, ref_pos: Vec::new(), ref_rot: Vec::new() };
    let mut bodies = lw.bodies();
    let TreeJoints { mut joints, mut coordinates, mut speeds, quaternions, joint_of_hir } = lw.tree_joints();
    let flexible = flexible::lower_flexible(h, &lw.tree.order, &mut coordinates, &mut speeds);
    for (i, f) in flexible.iter().enumerate() {
        bodies[f.body].flex = Some(i);
    }
    let (mut loops, loop_of_hir) = lw.loop_joints();
    let mut springs = lw.springs(&joint_of_hir, &joints, &mut diags);
    flexible::check_attachments(&lw.dag, &bodies, &flexible, &mut joints, &mut loops, &mut springs, &mut diags);
    if diags.has_errors() {
        return Err(diags);
    }
    let mut measures = lw.measures(&joint_of_hir, &loop_of_hir, &bodies);
    place_on_nodes(&lw.dag, &bodies, &flexible, &mut measures, &mut diags);
    if diags.has_errors() {
        return Err(diags);
    }
    let Lowering { mut dag, mut imp, tree, ref_pos, ref_rot, .. } = lw;
    let body_of_hir = tree.body_of_hir;
    let outputs = h
        .outputs
        .iter()
        .map(|o| {
            let mut o = o.clone();
            o.components = o.components.iter().map(|n| imp.node(&mut dag, *n)).collect();
            o
        })
        .collect();
    let mut states: Vec<hir::State> = h
        .states
        .iter()
        .map(|s| {
            let mut s = s.clone();
            s.initial = imp.node(&mut dag, s.initial);
            s.derivative = imp.node(&mut dag, s.derivative);
            for n in [&mut s.min, &mut s.max, &mut s.rate_limit].into_iter().flatten() {
                *n = imp.node(&mut dag, *n);
            }
            s
        })
        .collect();
    let mut params: Vec<hir::Param> = h
        .params
        .iter()
        .map(|p| {
            let mut p = p.clone();
            p.default = imp.node(&mut dag, p.default);
            p
        })
        .collect();
    let mut inputs =
        inputs::lower(h, &mut imp, &mut dag, &joint_of_hir, &body_of_hir, &mut joints, &bodies, &flexible, &mut params, &mut diags);
    let aero_tree = aero::Tree { bodies: &bodies, flexible: &flexible, body_of_hir: &body_of_hir, ref_pos: &ref_pos, ref_rot: &ref_rot };
    let aeros = aero::lower(program, h, &mut imp, &mut dag, &aero_tree, &mut states, &mut params, &mut inputs, &mut diags);
    let runways = ground::lower_runways(h, &mut imp, &mut dag);
    let contacts = ground::lower_contacts(h, &mut imp, &mut dag, &joint_of_hir, &body_of_hir, &joints, &bodies, &flexible, &mut diags);
    let airframes = airframe_aero::lower(h, &mut imp, &mut dag, &joint_of_hir, &body_of_hir, &joints, &bodies, &mut diags);
    if diags.has_errors() {
        return Err(diags);
    }
    let mut couplers = Vec::new();
    for c in &h.couplers {
        // A loop-closing joint's coordinate is measured from its bodies by atan2, which wraps
        // at ±π: a coupler on it would jump once per turn.
        if let Some(&j) = [c.input, c.output].iter().find(|&&j| joint_of_hir[j] == usize::MAX) {
            diags.push(
                Diagnostic::error(
                    Code::CouplerJoints,
                    format!("coupler `{}` on joint `{}`, which closes a kinematic loop", c.name, h.joints[j].name),
                )
                .at(c.span, "couples a loop-closing joint")
                .also(h.joints[j].span, "this joint is cut from the tree to close the loop")
                .hint("a coupler needs the coordinates of tree joints: mark another joint of the loop `closes_loop = true`"),
            );
            continue;
        }
        couplers.push(Coupler {
            name: c.name.clone(),
            span: c.span,
            input: joint_of_hir[c.input],
            output: joint_of_hir[c.output],
            ratio: imp.node(&mut dag, c.ratio),
            input_start: imp.node(&mut dag, c.input_start),
            output_start: imp.node(&mut dag, c.output_start),
        });
    }
    if diags.has_errors() {
        return Err(diags);
    }
    let gravity = imp.vec(&mut dag, &h.gravity);
    let gruebler = gruebler(h, &flexible);
    Ok(Model {
        name: h.name.clone(),
        span: h.span,
        space: h.space,
        dag,
        params,
        gravity,
        bodies,
        joints,
        loops,
        springs,
        outputs,
        states,
        couplers,
        aeros,
        airframes,
        inputs,
        runways,
        contacts,
        measures,
        reference_position: ref_pos,
        reference_orientation: ref_rot,
        coordinates,
        speeds,
        quaternions,
        joint_of_hir,
        loop_of_hir,
        body_of_hir,
        gruebler,
        flexible,
    })
}

/// Copies hir nodes into the model's DAG (memoised).
/// A load law of joint coordinates and rates (`Var::Measure`) written in the tree's q and u;
/// `Err(hir joint)` for a loop-closing joint, which has no coordinate of its own.
pub(crate) fn joint_state_law(dag: &mut Dag, n: NodeId, h: &hir::Model, joint_of_hir: &[usize], joints: &[Joint]) -> Result<NodeId, usize> {
    let mut map: rustc_hash::FxHashMap<u32, NodeId> = rustc_hash::FxHashMap::default();
    for id in dag.cone(&[n]) {
        let crate::eqn::Node::Var(Var::Measure(k)) = dag.node(id) else { continue };
        let (joint, rate) = match h.measures[k as usize] {
            Measure::Coordinate { joint } => (joint, false),
            Measure::Rate { joint } => (joint, true),
            _ => continue,
        };
        let ti = joint_of_hir[joint];
        if ti == usize::MAX {
            return Err(joint);
        }
        let v = if rate { Var::U(joints[ti].u_offset as u32) } else { Var::Q(joints[ti].q_offset as u32) };
        map.insert(k, dag.var(v));
    }
    Ok(dag.substitute(&[n], |v| match v {
        Var::Measure(k) => map.get(&k).copied(),
        _ => None,
    })[0])
}

struct Importer<'p> {
    from: &'p Dag,
    cache: rustc_hash::FxHashMap<NodeId, NodeId>,
}

impl Importer<'_> {
    fn node(&mut self, dag: &mut Dag, n: NodeId) -> NodeId {
        if let Some(&m) = self.cache.get(&n) {
            return m;
        }
        let m = dag.import(self.from, &[n])[0];
        self.cache.insert(n, m);
        m
    }
    fn vec(&mut self, dag: &mut Dag, v: &Vec3) -> Vec3 {
        v.map(|n| self.node(dag, n))
    }
    fn mat(&mut self, dag: &mut Dag, m: &Mat3) -> Mat3 {
        m.map(|r| r.map(|n| self.node(dag, n)))
    }
}

/// World position of a point in the reference configuration.
pub fn world_reference(dag: &mut Dag, pos: &[Vec3], rot: &[Mat3], p: &TreePoint) -> Vec3 {
    match p.body {
        None => p.offset,
        Some(b) => {
            let r = mat_vec(dag, &rot[b], &p.offset);
            add3(dag, &pos[b], &r)
        }
    }
}
