//! The elaborated program: every name resolved, every quantity dimension-checked and in SI,
//! every `for` expanded, no error nodes.
//!
//! Quantities are DAG nodes over the model's parameters (`Var::P`), so they stay symbolic and
//! a `set` never needs a new compile. Output expressions may also contain time (`Var::Time`)
//! and measurement placeholders (`Var::Measure`, see [`Measure`]); geometry, masses and
//! initial values never do (the elaborator reports E0310 otherwise).
//!
//! Positions written in a body block (centre of mass, points) are in the body frame; joint
//! positions and axes are in world coordinates of the reference configuration (every body at
//! its `at` and `orientation`), as in Adams.

use crate::eqn::{Dag, NodeId};
use crate::sema::units::Dim;
use crate::source::Span;

pub use crate::kinds::{JointKind, Mat3, Method, Space, Vec3};

/// Everything one compilation produced.
#[derive(Clone, Debug)]
pub struct Program {
    pub dag: Dag,
    pub models: Vec<Model>,
    pub analyses: Vec<Analysis>,
    /// The file's `rotor` items (validated, SI).
    pub rotors: Vec<Rotor>,
    /// The `performance` analyses: steady operating points of a rotor, outside the
    /// time-domain models.
    pub performances: Vec<Performance>,
}

/// A `rotor` item: blades for blade-element momentum.
#[derive(Clone, Debug)]
pub struct Rotor {
    pub name: String,
    /// The rotor's name where it is declared.
    pub span: Span,
    pub rotor: crate::aero::Rotor,
}

/// `performance NAME on ROTOR { wind = …, rotor_speed = …, pitch = … }`: the rotor's steady
/// loads at each operating point.
#[derive(Clone, Debug)]
pub struct Performance {
    pub name: String,
    pub span: Span,
    /// Index into [`Program::rotors`].
    pub rotor: usize,
    /// The operating points, in the order written (SI: m/s, rad/s, rad).
    pub points: Vec<crate::aero::OperatingPoint>,
    /// Also write the solution at every blade station (NAME_stations.csv).
    pub stations: bool,
}

impl Program {
    pub fn model_index(&self, name: &str) -> Option<usize> {
        self.models.iter().position(|m| m.name == name)
    }
}

#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub dim: Dim,
    /// Default value; may depend on earlier parameters.
    pub default: NodeId,
    pub span: Span,
}

/// A body or the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BodyRef {
    Ground,
    Body(usize),
}

/// A point fixed on a body, given by its body-frame coordinates \[m\] (world coordinates for
/// the ground).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PointRef {
    pub body: BodyRef,
    pub offset: Vec3,
}

#[derive(Clone, Debug)]
pub struct NamedPoint {
    pub name: String,
    /// Body-frame coordinates \[m\].
    pub offset: Vec3,
    pub span: Span,
    /// The mesh node of a point on a flexible body.
    pub node: Option<usize>,
}

#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    pub span: Span,
    /// Mass \[kg\].
    pub mass: NodeId,
    pub mass_span: Span,
    /// Inertia tensor about the centre of mass in body axes \[kg·m²\]; zero when not given
    /// (a point mass).
    pub inertia: Mat3,
    /// Where the inertia was written (`None`: not given, a point mass).
    pub inertia_span: Option<Span>,
    /// Centre of mass in the body frame \[m\].
    pub com: Vec3,
    /// Reference position of the body-frame origin in world coordinates \[m\].
    pub position: Vec3,
    /// Reference orientation: columns are the body axes in world coordinates.
    pub orientation: Mat3,
    pub orientation_span: Option<Span>,
    pub points: Vec<NamedPoint>,
    /// The structure of a flexible body (`None`: rigid). Its undeformed mesh gives `mass`,
    /// `com` and `inertia` above.
    pub flexible: Option<Box<Flexible>>,
}

/// A flexible body: its beam mesh in the body frame, reduced to modes.
///
/// Invariants: `basis` is the reduction of `mesh` (lumped masses of the body's points
/// included) by `spec`; `damping` has one ratio per mode of `basis`.
#[derive(Clone, Debug)]
pub struct Flexible {
    pub mesh: crate::fem::Mesh,
    pub spec: crate::fem::modal::ModalSpec,
    pub basis: crate::fem::modal::ModalBasis,
    /// Modal damping ratio ζ per mode (fraction of critical).
    pub damping: Vec<f64>,
    /// Geometric (centrifugal and gravity) stiffening of the modes in time-domain analyses.
    pub stiffening: bool,
    /// Where the mesh and the mode set were written.
    pub mesh_span: Span,
    pub modes_span: Span,
    /// Start values of the modal coordinates η (one per mode, as in the results' `NAME.etaK`)
    /// and of their rates \[1/s\], where written (`None`: zero, and free for assembly).
    pub initial: Option<(Vec<NodeId>, Span)>,
    pub rate: Option<(Vec<NodeId>, Span)>,
    /// A body given as a half about a plane of symmetry (`symmetry = plane(…)`): `mesh` is
    /// then the full structure, `spec` its mode set on the full structure's nodes, and the
    /// basis the union of the half's symmetric and antisymmetric modes, reflected.
    pub symmetry: Option<Box<crate::fem::symmetry::Symmetric>>,
}

/// A start value as written.
#[derive(Clone, Debug, PartialEq)]
pub enum InitialValue {
    /// A joint angle \[rad\] or slide \[m\], a rate, or a planar rotation.
    Scalar(NodeId),
    /// A relative rotation (spherical and free joints), parent frame.
    Rotation(Mat3),
    /// An angular velocity \[rad/s\] or a velocity \[m/s\], parent-frame components.
    Vector(Vec3),
}

impl InitialValue {
    /// The value's nodes.
    pub fn nodes(&self) -> Vec<NodeId> {
        match self {
            InitialValue::Scalar(n) => vec![*n],
            InitialValue::Rotation(r) => r.iter().flatten().copied().collect(),
            InitialValue::Vector(v) => v.to_vec(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub span: Span,
    pub kind: JointKind,
    pub parent: BodyRef,
    pub child: BodyRef,
    pub parent_span: Span,
    pub child_span: Span,
    /// Joint position in world coordinates of the reference configuration \[m\].
    pub position: Vec3,
    /// Axis in world coordinates of the reference configuration (revolute, prismatic);
    /// not normalised.
    pub axis: Option<Vec3>,
    pub axis_span: Option<Span>,
    /// Start coordinate: angle/slide, or rotation relative to the reference pose.
    pub initial: Option<(InitialValue, Span)>,
    /// Start rate: scalar for single-axis joints, angular velocity (parent frame) otherwise.
    pub rate: Option<(InitialValue, Span)>,
    /// Start velocity of the child origin relative to the parent, parent frame (free joints).
    pub velocity: Option<(Vec3, Span)>,
    /// The world points that must coincide in the reference configuration (`at` and points
    /// given as the joint's ends), where each was written; validated for each parameter set.
    pub coincident: Vec<(Vec3, Span)>,
    /// Second axis (universal: fixed in the child), world frame of the reference
    /// configuration, not normalised.
    pub axis2: Option<Vec3>,
    /// Slide per revolution of a screw \[m\].
    pub pitch: Option<NodeId>,
    /// Start slide: cylindrical \[m\] (one component), planar \[m\] (in-plane x, y), and its
    /// rate \[m/s\].
    pub slide: Option<(Vec<NodeId>, Span)>,
    pub slide_rate: Option<(Vec<NodeId>, Span)>,
    /// Stops as unilateral constraints (`limits` with `stop = constraint`).
    pub stop: Option<StopConstraint>,
    /// A prescribed coordinate q(t) (`driven = …`, or `speed = ω` meaning initial + ω t)
    /// \[rad\] or \[m\], a node over `Var::Time` and the parameters, and where it is written.
    pub driven: Option<(NodeId, Span)>,
    /// `closes_loop = true`: the joint is a loop-closure constraint, never the tree joint of
    /// a body (where it is written).
    pub closes_loop: Option<Span>,
}

/// Rigid stops at the ends of a joint's travel: unilateral constraints lo ≤ q ≤ hi with an
/// impact of Newton's restitution on arrival.
#[derive(Clone, Copy, Debug)]
pub struct StopConstraint {
    /// Limits \[rad or m\] (over parameters).
    pub lo: NodeId,
    pub hi: NodeId,
    /// Coefficient of restitution in \[0, 1\].
    pub restitution: f64,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum SpringKind {
    /// Between two points; force along the line, positive in tension.
    PointToPoint { a: PointRef, b: PointRef, free_length: Option<NodeId> },
    /// On a single-axis joint's coordinate; `offset` is the coordinate at zero force.
    Joint { joint: usize, offset: NodeId },
}

/// A linear spring-damper: force = k (ℓ − ℓ₀) + c ℓ̇ (point-to-point) or generalized force
/// = −k (q − q₀) − c q̇ on a joint.
#[derive(Clone, Debug)]
pub struct SpringDamper {
    pub name: String,
    pub span: Span,
    pub kind: SpringKind,
    /// Stiffness \[N/m\] or \[N·m/rad\].
    pub stiffness: NodeId,
    /// Damping \[N·s/m\] or \[N·m·s/rad\].
    pub damping: NodeId,
    pub stiffness_span: Option<Span>,
    pub damping_span: Option<Span>,
    /// A nonlinear load along the joint coordinate \[N or N·m\] (joint springs only), added to
    /// k (q − q₀) + c q̇ with the same sign: over parameters, `Var::Time` and
    /// `Var::Measure` of joint coordinates and rates.
    pub law: Option<NodeId>,
}

/// A measurement used by an output expression; the formulation replaces each
/// `Var::Measure(i)` by the expression of `measures[i]`.
///
/// The compiled model has its own `model::TreeMeasure` rather than this type over other
/// indices, because lowering does more than renumber: a joint becomes a tree joint or a
/// loop-closing one (`JointRef`), which only the tree knows; a point's offset moves into the
/// model's DAG and gains the mesh node it sits on; a modal coordinate names the flexible body
/// among `Model::flexible`, not among all bodies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Measure {
    /// Joint coordinate (single-axis joints) \[rad\] or \[m\].
    Coordinate {
        joint: usize,
    },
    /// Joint rate \[rad/s\] or \[m/s\].
    Rate {
        joint: usize,
    },
    /// Component `comp` of a point's position, world frame or relative to a body (in its frame).
    Position {
        point: PointRef,
        relative_to: BodyRef,
        comp: u8,
    },
    Velocity {
        point: PointRef,
        relative_to: BodyRef,
        comp: u8,
    },
    Acceleration {
        point: PointRef,
        relative_to: BodyRef,
        comp: u8,
    },
    /// Angular velocity of `body` relative to `relative_to`, components in the axes of
    /// `frame` (world axes for the ground).
    AngularVelocity {
        body: BodyRef,
        relative_to: BodyRef,
        frame: BodyRef,
        comp: u8,
    },
    /// Angular acceleration \[rad/s²\] of `body` relative to `relative_to`: the time
    /// derivative, seen from `relative_to`, of the relative angular velocity in its axes;
    /// components in the axes of `frame`.
    AngularAcceleration {
        body: BodyRef,
        relative_to: BodyRef,
        frame: BodyRef,
        comp: u8,
    },
    /// Absolute angle \[rad\] of a body about z in a planar model (not wrapped).
    PlanarAngle {
        body: BodyRef,
    },
    /// Entry (`row`, `col`) of the rotation matrix of `body` relative to `relative_to`
    /// (`relative_to` ← body) \[1\].
    Rotation {
        body: BodyRef,
        relative_to: BodyRef,
        row: u8,
        col: u8,
    },
    /// Specific force a − g \[m/s²\] at a point (what an accelerometer there reads),
    /// components in the axes of `frame`.
    SpecificForce {
        point: PointRef,
        frame: BodyRef,
        comp: u8,
    },
    /// Kinetic or gravitational potential energy \[J\] of one rigid body.
    BodyEnergy {
        body: usize,
        kinetic: bool,
    },
    /// Height \[m\] of a point above a runway's surface under it, along the runway's up
    /// (`rate = false`), or its time derivative \[m/s\].
    RunwayHeight {
        point: PointRef,
        runway: usize,
        rate: bool,
    },
    /// Component `comp` of the force \[N\] a joint exerts on its child body, in the axes of
    /// `frame` (world axes for the ground).
    Reaction {
        joint: usize,
        frame: BodyRef,
        comp: u8,
    },
    /// Component `comp` of the moment \[N·m\] a joint exerts on its child body about the
    /// joint point, in the axes of `frame`.
    ReactionTorque {
        joint: usize,
        frame: BodyRef,
        comp: u8,
    },
    /// The generalized force a drive applies along its joint's coordinate \[N·m\] or \[N\].
    Drive {
        joint: usize,
    },
    /// The torque \[N·m\] (or force \[N\]) coupler `coupler` applies along its output joint's
    /// coordinate (the input joint receives −N times it).
    CouplerLoad {
        coupler: usize,
    },
    /// A rotor-level quantity of `aero` element `aero` (thrust, torque, power, wind speed).
    Aero {
        aero: usize,
        quantity: AeroQuantity,
    },
    /// A quantity of `aerodynamics` element `element` (lift, drag, moment, angle of attack,
    /// dynamic pressure, airspeed); the angle of attack is also the variable of its
    /// coefficient laws.
    Airframe {
        element: usize,
        field: AirframeField,
    },
    /// Spring-damper force \[N\] (tension positive) or joint torque.
    SpringForce {
        spring: usize,
    },
    /// Spring length \[m\] or joint coordinate.
    SpringLength {
        spring: usize,
    },
    KineticEnergy,
    PotentialEnergy,
    /// Linear momentum of all bodies, world frame \[kg·m/s\].
    LinearMomentum {
        comp: u8,
    },
    /// Angular momentum of all bodies about the world origin, world frame \[kg·m²/s\].
    AngularMomentum {
        comp: u8,
    },
    /// Modal coordinate `mode` (0-based) of a flexible body \[1\].
    ModalCoordinate {
        body: usize,
        mode: u32,
    },
    /// Elastic rotation of a node of a flexible body, Σ ψ_k η_k, body axes \[rad\].
    ElasticRotation {
        point: PointRef,
        comp: u8,
    },
    /// Deflection of a contact (penetration of the wheel into the runway, positive in
    /// contact) \[m\].
    ContactDeflection {
        contact: usize,
    },
    /// Its rate \[m/s\].
    ContactDeflectionRate {
        contact: usize,
    },
    /// Normal force of a contact \[N\] (≥ 0).
    ContactForce {
        contact: usize,
    },
    /// Station \[m\] of the wheel along its runway, and the runway elevation \[m\] there.
    ContactStation {
        contact: usize,
    },
    ContactElevation {
        contact: usize,
    },
    /// Longitudinal slip ratio κ of a contact with friction \[1\] (SAE sign: negative while the
    /// wheel turns slower than it rolls, −1 locked).
    ContactSlip {
        contact: usize,
    },
    /// Drag load of a contact \[N\]: the friction force of the runway on the tire against the
    /// direction of travel (positive aft).
    ContactDrag {
        contact: usize,
    },
    /// Slip angle α \[rad\] of a contact with an `axle` (positive when the patch slides to
    /// the wheel's left) and its side force \[N\] (positive to the wheel's left).
    ContactSlipAngle {
        contact: usize,
    },
    ContactSideForce {
        contact: usize,
    },
    /// Internal force (`moment = false`, \[N\]) or moment (\[N·m\]) of a flexible body's
    /// section at a node, element axes, from the modes.
    SectionLoad {
        point: PointRef,
        moment: bool,
        comp: u8,
    },
}

/// A runway: the ground surface that contacts roll on, moving under the model at the ground
/// speed.
///
/// Invariant: `direction` and `up` are perpendicular unit vectors (world axes); a table
/// profile's distances increase strictly and a periodic one starts and ends at the same
/// elevation; a speed profile's times start at 0 and increase, its speeds are ≥ 0.
#[derive(Clone, Debug)]
pub struct Runway {
    pub name: String,
    pub span: Span,
    /// Along-track unit vector (world axes): stations grow this way.
    pub direction: [f64; 3],
    /// Unit vector up (against gravity): elevations grow this way.
    pub up: [f64; 3],
    /// World point of station 0 at elevation 0 \[m\].
    pub origin: [f64; 3],
    pub profile: Profile,
    pub features: Vec<Feature>,
    pub roughness: Option<crate::ground::roughness::RoughnessSpec>,
    /// How fast the runway moves under the model (the aircraft's ground speed).
    pub speed: GroundSpeed,
    /// Transverse slope \[1\]: the rise per unit distance to the left of the track (up ×
    /// direction); `Dag::ZERO` for a level cross-section.
    pub cross_slope: NodeId,
}

/// The elevation profile of a runway.
#[derive(Clone, Debug)]
pub enum Profile {
    Flat,
    /// Elevation \[m\] vs distance \[m\]: a C² cubic spline with zero end slopes, level
    /// beyond the ends; `periodic`: repeated (periodic spline).
    Table {
        distance: Vec<f64>,
        elevation: Vec<f64>,
        periodic: bool,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeatureKind {
    /// Rises by `height` at `start` (a discontinuity; `length` unused).
    Step,
    /// Rises linearly by `height` over `length`.
    Ramp,
    /// Cycloidal rise over `length`/2 and mirrored fall (zero slope at both ends, seed 000).
    CycloidBump,
    /// Cycloidal rise by `height` over `length`, level after (zero slope at both ends).
    CycloidRamp,
    /// `height`·(1 − cos 2πξ)/2 over `length`.
    OneCosine,
}

impl FeatureKind {
    pub fn name(self) -> &'static str {
        match self {
            FeatureKind::Step => "step",
            FeatureKind::Ramp => "ramp",
            FeatureKind::CycloidBump => "cycloid_bump",
            FeatureKind::CycloidRamp => "cycloid_ramp",
            FeatureKind::OneCosine => "one_cosine",
        }
    }
}

/// A feature placed along a runway: start station, length and height \[m\] (parameters allowed).
#[derive(Clone, Debug)]
pub struct Feature {
    pub kind: FeatureKind,
    pub start: NodeId,
    pub length: NodeId,
    pub height: NodeId,
}

/// The ground speed: a constant \[m/s\] (parameters allowed) or piecewise linear in time.
#[derive(Clone, Debug)]
pub enum GroundSpeed {
    Constant(NodeId),
    /// Times \[s\] (from 0, increasing) and speeds \[m/s\] (≥ 0); held after the last.
    Profile {
        time: Vec<f64>,
        speed: Vec<f64>,
    },
}

/// A wheel (or point) contact on a runway.
///
/// One type for the program and the compiled model, generic over how the wheel's point is
/// named: here a [`PointRef`] with nodes in the program's DAG; the model's
/// `model::ground::Contact` is `Contact<model::TreePoint>`, with its nodes imported into the
/// model's DAG and the joint states of `law` written in q and u.
#[derive(Clone, Debug)]
pub struct Contact<P = PointRef> {
    pub name: String,
    pub span: Span,
    /// The wheel centre.
    pub wheel: P,
    pub runway: usize,
    /// Rolling radius \[m\] (0 for a point contact).
    pub radius: NodeId,
    /// Normal force \[N\] as a function of the deflection placeholders
    /// (`Measure::ContactDeflection`, `ContactDeflectionRate`), parameters, `t` and joint
    /// states (in the model: `Var::Q`, `Var::U`); `None` for a rigid contact.
    pub law: Option<NodeId>,
    /// Coefficient of restitution of the touch-down impact, in \[0, 1\]; `None`: no impact
    /// (compliant only).
    pub restitution: Option<f64>,
    /// The force acts along the vertical through the wheel centre (seeds 000 and 001) rather
    /// than along the runway's normal.
    pub vertical: bool,
    /// Friction: the coefficient μ(κ) \[1\] of the longitudinal force μ·F_n over the slip
    /// placeholder (`Measure::ContactSlip`), `t`, parameters and joint states; `None`:
    /// frictionless.
    pub friction: Option<NodeId>,
    /// Rolling-resistance coefficient f_r \[1\] (≥ 0): the moment f_r·F_n·r_l against the
    /// wheel's rolling.
    pub rolling_resistance: NodeId,
    /// The speed \[m/s\] (> 0) below which the slip ratio is taken over it rather than over
    /// the wheel's forward speed (MF-Tyre's VXLOW): κ = −v_sx / max(|V_x|, v_low).
    pub low_speed: NodeId,
    /// The wheel's spin axis in its body's axes (unit vector; spatial models): the wheel's
    /// heading is axle × n, and the side force acts along n × heading. `None`: the heading is
    /// the runway's track (planar models always).
    pub axle: Option<[f64; 3]>,
    /// Side friction: the coefficient μ_y(α) \[1\] over the slip-angle placeholder
    /// (`Measure::ContactSlipAngle`), with the sign of α; needs `axle`.
    pub side_friction: Option<NodeId>,
}

/// What an `input` acts on.
#[derive(Clone, Debug)]
pub enum InputTarget {
    /// A generalized force along a joint's coordinate (revolute, screw: torque; prismatic:
    /// force), acting on the child and reacting on the parent.
    Joint(usize),
    /// A force along `direction` (unit vector; world axes, or the axes of `frame`) at a point.
    Force { point: PointRef, direction: Vec3, frame: BodyRef },
    /// A torque about `axis` (unit vector; world axes, or the axes of `frame`) on the body of
    /// a point (at a node of a flexible body: on that node).
    Torque { point: PointRef, axis: Vec3, frame: BodyRef },
    /// An increment of a driven joint's prescribed coordinate (`motion(JOINT)`), e.g. blade
    /// pitch: the value adds to the drive law.
    Motion(usize),
    /// A rise of the runway under contact `i` (`elevation(CONTACT)`) \[m\].
    Elevation(usize),
}

/// `input NAME = …`: a load whose value the model gives (`value = …`, zero by default) and
/// whose increment is an input of the linear model (a column of B and D).
#[derive(Clone, Debug)]
pub struct Input {
    pub name: String,
    pub span: Span,
    pub target: InputTarget,
    /// The nominal value \[N or N·m\]: parameters, `t`, joint coordinates and rates
    /// (`Var::Measure` of those only, like a joint load law).
    pub value: NodeId,
    /// Force or torque; angle or length for a motion.
    pub dim: Dim,
}

/// `state NAME { … }`: a controller state z, a first-order state of the equations with
/// ż = `derivative`.
///
/// Invariant: `initial`, `min`, `max` and `rate_limit` are over parameters only; `derivative`
/// is over parameters, `t`, `Var::Z` and measurement placeholders of what outputs may read but
/// accelerations and reactions.
#[derive(Clone, Debug)]
pub struct State {
    pub name: String,
    pub span: Span,
    /// The state's dimension (that of `initial`; a bare 0 is dimensionless).
    pub dim: Dim,
    /// The start value (SI).
    pub initial: NodeId,
    /// dz/dt (SI, the state's unit per second).
    pub derivative: NodeId,
    /// Anti-windup limits: the state holds at a limit while the derivative would push it past.
    pub min: Option<NodeId>,
    pub max: Option<NodeId>,
    /// |ż| ≤ `rate_limit` (the state's unit per second).
    pub rate_limit: Option<NodeId>,
}

/// `coupler NAME(input, output) { ratio = N }`: the constraint
/// q_out − q_out,0 = N (q_in − q_in,0) between two single-axis joints (revolute, prismatic,
/// screw), q_0 their start values. Invariant: `input` ≠ `output`, indices in `Model::joints`.
#[derive(Clone, Debug)]
pub struct Coupler {
    pub name: String,
    pub span: Span,
    pub input: usize,
    pub output: usize,
    /// Output motion per input motion (SI: 1 for two rotations, m/rad from a rotation to a
    /// slide), over parameters.
    pub ratio: NodeId,
    pub ratio_span: Span,
    /// The joints' start coordinates \[rad or m\] (0 where not given), over parameters.
    pub input_start: NodeId,
    pub output_start: NodeId,
}

/// `aero NAME(blade, …) { rotor = ROTOR, hub = HUB, wind = … }`: the blade-element momentum
/// aerodynamics of rotor `rotor` acting on the model's blades, with the dynamic inflow (Øye)
/// of each blade station as states of the equations. Invariants: `blades.len()` is the
/// rotor's blade count; `blades` and `hub` are distinct bodies of the model.
#[derive(Clone, Debug)]
pub struct Aero {
    pub name: String,
    pub span: Span,
    /// Index into [`Program::rotors`].
    pub rotor: usize,
    /// The blade bodies in azimuth order, each with the span that named it. A blade's body
    /// frame has its origin at the blade root and x along the pitch axis to the tip, z
    /// downwind (flapwise) and y toward the leading edge at zero pitch and twist.
    pub blades: Vec<(BodyRef, Span)>,
    /// The hub: its body origin is the rotor apex and its x axis the shaft axis downwind.
    pub hub: (BodyRef, Span),
    /// Free-stream wind velocity at the reference height \[m/s\], world axes; shape (3), over
    /// `Var::Time` and `Var::P`.
    pub wind: [NodeId; 3],
    /// Power-law shear exponent α \[-\] (V(z) = V (z / z_ref)^α; 0: uniform), over parameters.
    pub shear: NodeId,
    /// Reference height z_ref \[m\] of `wind` (world z), over parameters; `None`: the hub's
    /// reference height.
    pub reference_height: Option<NodeId>,
    /// Full-field turbulence (`turbulence = "FILE.bts"`): the free stream at a section is the
    /// field's velocity there (Taylor's frozen turbulence) plus `wind`.
    pub turbulence: Option<std::sync::Arc<crate::wind::TurbSimField>>,
    /// Whether the wind speed along world x is an input of the linear model (`NAME.wind`).
    pub wind_input: bool,
    /// Whether the inflow states start at their steady value (else at zero induction).
    pub steady_start: bool,
    /// The tower whose potential flow disturbs the wind at the sections (`tower_base`, …).
    pub tower: Option<crate::aero::Tower>,
    /// Whether the axial induction takes the skewed-wake correction of yawed inflow
    /// (`skewed_wake = pitt_peters`).
    pub skewed_wake: bool,
}

/// What an `aero` element's output field measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AeroQuantity {
    /// Rotor thrust along the hub's x axis \[N\].
    Thrust,
    /// Aerodynamic torque about the hub's x axis \[N·m\].
    Torque,
    /// Aerodynamic power, torque times the hub's angular speed about its x axis \[W\].
    Power,
    /// Free-stream wind speed along world x at the reference height \[m/s\].
    WindSpeed,
}

/// `aerodynamics NAME(BODY_OR_POINT) { … }`: lift, drag and pitching moment of an airframe
/// from coefficients over the angle of attack, acting at a reference point of a rigid body
/// (`sema::airframe_aero`; the loads are built in `formulate::airframe_aero`).
///
/// Invariants: `area` and `chord` are positive where they are numbers; `forward` and `up` are
/// perpendicular unit vectors; `cl`, `cd`, `cm` are over the angle-of-attack placeholder
/// (`Measure::Airframe { field: Alpha }`), joint coordinates and rates (`Var::Measure`), states
/// (`Var::Z`), `t` and parameters; `density` and `wind` over `t` and parameters.
#[derive(Clone, Debug)]
pub struct Airframe<P = PointRef> {
    pub name: String,
    pub span: Span,
    /// The reference point (the moment reference, where the loads act).
    pub at: P,
    /// Reference area S \[m²\] and reference chord c \[m\] (of the moment), over parameters.
    pub area: NodeId,
    pub chord: NodeId,
    /// Air density ρ \[kg/m³\], over `t` and parameters.
    pub density: NodeId,
    /// Lift, drag and pitching-moment coefficients \[1\] (nose-up positive).
    pub cl: NodeId,
    pub cd: NodeId,
    pub cm: NodeId,
    /// The wind: the air's velocity over the ground \[m/s\], world axes; over `t` and parameters.
    pub wind: [NodeId; 3],
    /// The runway the air is still over (it moves under the model at the ground speed, and so
    /// does the air); `None`: the air is still in the model's frame.
    pub runway: Option<usize>,
    /// The airframe's forward (chord) and up axes in the body's axes (unit, perpendicular);
    /// the nose-up pitch axis is forward × up.
    pub forward: [f64; 3],
    pub up: [f64; 3],
}

/// What an `aerodynamics` element's field measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AirframeField {
    /// Lift \[N\]: the force perpendicular to the airspeed, in the plane of the airspeed and
    /// the up axis (positive up).
    Lift,
    /// Drag \[N\]: the force against the airspeed.
    Drag,
    /// Pitching moment \[N·m\] about the reference point, nose-up positive.
    Moment,
    /// Angle of attack α \[rad\]: atan2(−V·up, V·forward) of the airspeed V.
    Alpha,
    /// Dynamic pressure q = ½ ρ |V|² \[Pa\].
    DynamicPressure,
    /// Airspeed |V| \[m/s\]: the reference point's speed through the air.
    Airspeed,
    /// Component `0..3` of the aerodynamic force (lift plus drag) \[N\], world axes.
    Force(u8),
}

#[derive(Clone, Debug)]
pub struct Output {
    pub name: String,
    pub span: Span,
    /// One node for a scalar, several for a vector (columns `name.x`, `name.y`, `name.z`).
    pub components: Vec<NodeId>,
    pub dim: Dim,
    /// Unit printed in result headers.
    pub unit: String,
    /// SI value × scale = printed value (1 unless `as UNIT` was given).
    pub scale: f64,
}

impl Output {
    /// Column names of this output: `name` for a scalar, `name.x` … `name.z` for a vector of
    /// 2 or 3, `name.w` … `name.z` for a quaternion (4, scalar first), `name.11` … `name.33`
    /// for a 3×3 matrix row by row.
    pub fn columns(&self) -> Vec<String> {
        match self.components.len() {
            1 => vec![self.name.clone()],
            4 => ["w", "x", "y", "z"].iter().map(|c| format!("{}.{c}", self.name)).collect(),
            9 => (0..9).map(|k| format!("{}.{}{}", self.name, k / 3 + 1, k % 3 + 1)).collect(),
            n => ["x", "y", "z"].iter().take(n).map(|c| format!("{}.{c}", self.name)).collect(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub span: Span,
    pub space: Space,
    /// Gravitational acceleration in world coordinates \[m/s²\].
    pub gravity: Vec3,
    pub gravity_given: bool,
    /// Where gravity was written.
    pub gravity_span: Option<Span>,
    pub params: Vec<Param>,
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub springs: Vec<SpringDamper>,
    pub outputs: Vec<Output>,
    pub inputs: Vec<Input>,
    pub runways: Vec<Runway>,
    pub contacts: Vec<Contact>,
    /// Controller states, in the order of `Var::Z`.
    pub states: Vec<State>,
    pub couplers: Vec<Coupler>,
    /// Rotor aerodynamics on the blades (`aero` elements).
    pub aeros: Vec<Aero>,
    /// Airframe aerodynamics from coefficient laws (`aerodynamics` elements).
    pub airframes: Vec<Airframe>,
    pub measures: Vec<Measure>,
}

impl Model {
    pub fn body_name(&self, b: BodyRef) -> &str {
        match b {
            BodyRef::Ground => "ground",
            BodyRef::Body(i) => &self.bodies[i].name,
        }
    }

    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
}

#[derive(Clone, Debug)]
pub struct SolverSettings {
    pub method: Method,
    pub rtol: f64,
    pub atol: f64,
    /// Largest step \[s\] (`None`: the duration).
    pub max_step: Option<f64>,
    /// First step \[s\] (`None`: chosen automatically).
    pub first_step: Option<f64>,
    pub max_steps: u64,
    /// Spectral radius at infinite frequency of generalized-α, in \[0, 1\].
    pub rho_inf: f64,
    /// Fixed step of generalized-α \[s\] (`None`: step-size control by rtol/atol).
    pub step: Option<f64>,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            method: Method::Dop853,
            rtol: 1e-8,
            atol: 1e-10,
            max_step: None,
            first_step: None,
            max_steps: 10_000_000,
            rho_inf: 0.9,
            step: None,
        }
    }
}

/// A parameter value set by an analysis (or `--set`).
#[derive(Clone, Debug)]
pub struct ParamSet {
    pub param: usize,
    /// Over the model's parameters.
    pub value: NodeId,
    pub span: Span,
}

/// Which start value of a joint an analysis overrides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialWhich {
    /// `initial j = …`
    Coordinate,
    /// `initial j.rate = …`
    Rate,
    /// `initial j.velocity = …` (free joints)
    Velocity,
}

/// A start value set by an analysis.
#[derive(Clone, Debug)]
pub struct InitialOverride {
    pub joint: usize,
    pub which: InitialWhich,
    pub value: InitialValue,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Simulate {
    /// End time \[s\] (the run starts at 0).
    pub duration: f64,
    pub sets: Vec<ParamSet>,
    pub initial: Vec<InitialOverride>,
    pub solver: SolverSettings,
    /// Sampling interval \[s\] (`None`: duration / 1000).
    pub record_every: Option<f64>,
    /// Indices of the recorded outputs (`None`: all outputs).
    pub record: Option<Vec<usize>>,
    /// Start from the given state, or from the static equilibrium nearest to it.
    pub start: Start,
    /// `start = equilibrium(turning = …)`: joints (indices) held at their start rate in the
    /// steady solve, the others' coordinates in balance (a free rotor at its start speed).
    pub turning: Vec<usize>,
    /// `start = steady(…)`: the `turning` joints' speeds and the controller states are solved
    /// for too, so that every speed and every state is constant (the controller's trim).
    pub steady: bool,
    /// `report { … }`: spectra, band RMS, ride comfort and plots of the recorded outputs.
    pub report: Option<Report>,
    /// `ground_speed = …`: replaces the `speed` of every runway of the model for this run.
    pub ground_speed: Option<GroundSpeed>,
    /// `when CONDITION { ACTIONS }`: events located on the integrator's dense output.
    pub events: Vec<crate::kinds::event::Event>,
    /// The measurements the events read directly (`when coordinate(j) > 0.3 rad`): outputs
    /// of this run only, after the model's own (the events' output `model.outputs.len() + k`
    /// is `event_outputs[k]`), evaluated for the events and never recorded.
    pub event_outputs: Vec<Output>,
}

/// Third-octave or octave bands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Bands {
    Octave,
    ThirdOctave,
}

/// The report of a simulation (`report { … }` in `simulate`).
#[derive(Clone, Debug)]
pub struct Report {
    /// Result columns analysed (names as in the CSV header, e.g. `cockpit.z`).
    pub signals: Vec<String>,
    /// Start of the analysed window \[s\] (the transient before it is left out).
    pub from: f64,
    /// Welch segment length \[s\] (`None`: the window's eighth) and overlap (0 ≤ o < 1).
    pub segment: Option<f64>,
    pub overlap: f64,
    pub bands: Bands,
    /// ISO 2631-1 comfort: the columns of the vertical (Wk) and horizontal (Wd) accelerations.
    pub comfort_z: Option<String>,
    pub comfort_x: Option<String>,
    pub comfort_y: Option<String>,
    /// Time histories and spectra as SVG and PNG.
    pub plot: bool,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    Given,
    Equilibrium,
}

/// `sweep NAME on ANALYSIS { … }`: the analysis `base` run once per case of a design, with
/// the swept parameters set to the case's values; one row of results per case.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The analysis every case runs (an index into `Program::analyses`).
    pub base: usize,
    /// A copy of the base analysis' kind (what its model must be built for).
    pub base_kind: Box<AnalysisKind>,
    /// The swept parameters (indices into the model's parameters), in the table's order.
    pub params: Vec<usize>,
    /// Which design made the cases: `grid`, `list`, `file`, `latin_hypercube`, `monte_carlo`.
    pub design: &'static str,
    /// The cases in design order (case id = position + 1).
    pub cases: Vec<SweepCase>,
    /// The quantities of each case's row, in the table's order.
    pub results: Vec<SweepResult>,
    /// Write each case's full time history (`histories = true`).
    pub histories: bool,
    /// Plot each numeric result against each swept parameter (`plot = true`).
    pub plot: bool,
    /// The model's compile-time arguments the design sweeps: their values come after the
    /// parameters' in each case's `values`.
    pub arguments: Vec<SweepArgument>,
    /// One build of the model per distinct set of argument values, in the order the cases
    /// first need them (empty without swept arguments: every case runs the base analysis).
    pub variants: Vec<SweepVariant>,
}

/// A compile-time argument of the model swept by a design.
#[derive(Clone, Debug)]
pub struct SweepArgument {
    pub name: String,
    /// The SI unit of its values (empty for a whole number or a boolean, written 0 and 1).
    pub unit: String,
}

/// A model variant a sweep runs: the base analysis elaborated on the model with the
/// arguments' values.
#[derive(Clone, Debug)]
pub struct SweepVariant {
    /// The arguments' values (SI; a boolean as 0 or 1), in `Sweep::arguments` order.
    pub values: Vec<f64>,
    /// The variant's model (an index into `Program::models`) and its name, `Wing(modes = 4)`.
    pub model: usize,
    pub display: String,
    /// The base analysis on that model.
    pub kind: AnalysisKind,
    /// The swept parameters in that model (`Sweep::params` names them in the base model).
    pub params: Vec<usize>,
}

/// One case of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCase {
    /// Its name in the table: grid indices (`2.1.3`), the case file's `case` column, or the id.
    pub name: String,
    /// The swept parameters' values (SI), in `Sweep::params` order.
    pub values: Vec<f64>,
}

/// A named quantity of a sweep's table.
#[derive(Clone, Debug)]
pub struct SweepResult {
    pub name: String,
    pub quantity: SweepQuantity,
    pub span: Span,
}

/// What a sweep's result measures: of an output column (its name in the result files) over
/// a simulation's samples, or of an equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepQuantity {
    /// `max(out)`: the largest sample.
    Max(String),
    /// `min(out)`: the smallest sample.
    Min(String),
    /// `time_of_max(out)` \[s\]: the time of the largest sample (the first if repeated).
    TimeOfMax(String),
    /// `time_of_min(out)` \[s\].
    TimeOfMin(String),
    /// `final(out)`: the last sample.
    Final(String),
    /// `at(out, time)`: linear interpolation between the samples around `time` \[s\].
    At(String, f64),
    /// `value(name)`: an output or coordinate at an equilibrium.
    Value(String),
    /// A figure of the base simulation's `report { … }`, computed as `mbdc sim` computes it
    /// (over the report's window, with its Welch settings).
    Report(ReportFigure),
    /// An eigenvalue figure of a `linearize` analysis' linear model, of a `campbell`
    /// diagram at one of its speeds, or of a `modes` analysis' mode set.
    Eigen(EigenFigure),
}

/// What an eigenvalue result of a sweep reads. `mode` counts from 1 in the order the base
/// analysis reports its modes (a linear model's: rigid modes first, then by natural
/// frequency; a Campbell diagram's tracks: their order at its first speed; a mode set's:
/// by frequency); `speed` is the index of a Campbell diagram's speed (`None` otherwise).
#[derive(Clone, Debug, PartialEq)]
pub enum EigenFigure {
    /// `frequency(k)`: the natural frequency |λ|/2π \[Hz\].
    Frequency { mode: usize, speed: Option<usize> },
    /// `damped_frequency(k)`: Im λ/2π \[Hz\] (0 for an overdamped, real λ).
    DampedFrequency { mode: usize, speed: Option<usize> },
    /// `damping(k)`: the damping ratio −Re λ/|λ| \[1\] (negative: unstable; empty for a rigid
    /// mode).
    Damping { mode: usize, speed: Option<usize> },
    /// `unstable`: how many modes grow (Re λ above the spectrum's round-off; a complex pair
    /// is one mode) — of a Campbell diagram, how many tracks grow at some speed \[1\].
    Unstable,
    /// `max_real`: the largest Re λ of the modes that are not rigid — of a Campbell
    /// diagram, over every speed \[1/s\].
    MaxReal,
}

/// A figure of a simulation's report that a sweep's row may hold.
#[derive(Clone, Debug, PartialEq)]
pub enum ReportFigure {
    /// `report.rms(out)`: RMS about zero of a signal over the window \[the column's unit\].
    Rms(String),
    /// `report.mean(out)` \[the column's unit\].
    Mean(String),
    /// `report.band_rms(out, f)`: RMS in the report's band that holds frequency f \[Hz\]
    /// (lower edge ≤ f < upper edge) \[the column's unit\].
    BandRms(String, f64),
    /// `report.a_w(axis)`: ISO 2631-1 frequency-weighted RMS acceleration of the comfort axis
    /// `x`, `y` or `z` (its column second) \[m/s²\].
    Aw(char, String),
    /// `report.vibration_total`: a_v of ISO 2631-1 §8.2 over the comfort axes \[m/s²\].
    VibrationTotal,
    /// `report.comfort`: the comfort reaction of ISO 2631-1 Annex C (text).
    Comfort,
}

impl SweepQuantity {
    /// The output column it reads (none for the report's figures over every comfort axis).
    pub fn column(&self) -> Option<&str> {
        match self {
            SweepQuantity::Max(c)
            | SweepQuantity::Min(c)
            | SweepQuantity::TimeOfMax(c)
            | SweepQuantity::TimeOfMin(c)
            | SweepQuantity::Final(c)
            | SweepQuantity::At(c, _)
            | SweepQuantity::Value(c)
            | SweepQuantity::Report(ReportFigure::Rms(c) | ReportFigure::Mean(c) | ReportFigure::BandRms(c, _) | ReportFigure::Aw(_, c)) => {
                Some(c)
            }
            SweepQuantity::Report(ReportFigure::VibrationTotal | ReportFigure::Comfort) | SweepQuantity::Eigen(_) => None,
        }
    }

    /// Its unit when it is not the column's: `s` for a time, `m/s^2` for ISO 2631-1's
    /// weighted accelerations, none (`Some("")`) for a text.
    pub fn own_unit(&self) -> Option<&'static str> {
        match self {
            SweepQuantity::TimeOfMax(_) | SweepQuantity::TimeOfMin(_) => Some("s"),
            SweepQuantity::Report(ReportFigure::Aw(..) | ReportFigure::VibrationTotal) => Some("m/s^2"),
            SweepQuantity::Report(ReportFigure::Comfort) => Some(""),
            SweepQuantity::Eigen(EigenFigure::Frequency { .. } | EigenFigure::DampedFrequency { .. }) => Some("Hz"),
            SweepQuantity::Eigen(EigenFigure::Damping { .. } | EigenFigure::Unstable) => Some("1"),
            SweepQuantity::Eigen(EigenFigure::MaxReal) => Some("1/s"),
            _ => None,
        }
    }

    /// Is it a text rather than a number (the ISO 2631-1 comfort reaction)?
    pub fn is_text(&self) -> bool {
        matches!(self, SweepQuantity::Report(ReportFigure::Comfort))
    }

    /// Is it a figure of the simulation's report?
    pub fn is_report(&self) -> bool {
        matches!(self, SweepQuantity::Report(_))
    }
}

/// `equilibrium NAME on MODEL { … }`: the configuration at rest where the loads balance.
#[derive(Clone, Debug)]
pub struct EquilibriumAnalysis {
    pub sets: Vec<ParamSet>,
    /// Start values: the first guess.
    pub initial: Vec<InitialOverride>,
    /// Relative tolerance of the Newton iteration.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Time at which drives and time-dependent loads are evaluated \[s\].
    pub time: f64,
}

/// `modes NAME on MODEL { body = …, rotation = …, axis = … }`: the normal modes of a
/// flexible body's finite-element model.
#[derive(Clone, Debug)]
pub struct ModesAnalysis {
    /// The flexible body (index in the model's bodies).
    pub body: usize,
    /// Number of modes to report (default: the body's mode set).
    pub count: Option<usize>,
    /// Constant rotation of the body about an axis through its frame origin.
    pub rotation: Option<crate::fem::modal::Rotation>,
}

/// `linearize NAME on MODEL { about = equilibrium | given, … }`: the linear model about an
/// operating point.
#[derive(Clone, Debug)]
pub struct LinearizeAnalysis {
    pub sets: Vec<ParamSet>,
    pub initial: Vec<InitialOverride>,
    /// The operating point: the static equilibrium nearest the start values, or the start
    /// state as given (e.g. a rotor driven at constant speed).
    pub about: Start,
    /// `about = equilibrium(turning = …)`: joints held at their start rate in the steady solve.
    pub turning: Vec<usize>,
    /// `about = steady(…)`: the turning joints' speeds and the controller states solved for
    /// as well (the controller's trim).
    pub steady: bool,
    /// Time of the operating point \[s\].
    pub time: f64,
    /// `about = trajectory`: the point at `time` of the motion from the start state (not a
    /// steady state: the linear model of the motion's neighbourhood at that instant).
    pub trajectory: bool,
}

/// `campbell NAME on MODEL { param = W, speeds = [..] rpm, … }`: linear models over a range
/// of rotor speeds, the modes tracked from one speed to the next.
#[derive(Clone, Debug)]
pub struct CampbellAnalysis {
    /// The linearization at every speed (its `sets` get the speed's value).
    pub linearize: LinearizeAnalysis,
    /// The parameter that sets the speed, its name and the values \[SI\] and their display.
    pub param: usize,
    pub param_name: String,
    pub speeds: Vec<NodeId>,
    pub speed_unit: (String, f64),
}

/// `floquet NAME on MODEL { rotor = J | period = T, steps = N, blades = [b1, b2, b3] }`: the
/// periodic steady state by shooting, the linear periodic system at `steps` azimuth steps,
/// Floquet exponents from the monodromy matrix and, with `blades`, the multiblade transform.
#[derive(Clone, Debug)]
pub struct FloquetAnalysis {
    /// Sets and start values (the orbit's first guess); `about` and `time` are not used.
    pub linearize: LinearizeAnalysis,
    /// The rotor's joint (hir index), driven at constant speed: its period is 2π/Ω.
    pub rotor: Option<usize>,
    /// The period \[s\] when written.
    pub period: Option<f64>,
    /// Steps per period (the orbit's samples and the Magnus steps of the monodromy).
    pub steps: usize,
    /// Bodies (hir indices) of the blades in the order of increasing azimuth, for the
    /// multiblade transform; empty for none.
    pub blades: Vec<usize>,
    /// Where `blades` is written.
    pub blades_span: Option<Span>,
}

// A file holds a handful of analyses: the size of the largest kind does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum AnalysisKind {
    Simulate(Simulate),
    Equilibrium(EquilibriumAnalysis),
    Modes(ModesAnalysis),
    Linearize(LinearizeAnalysis),
    Campbell(CampbellAnalysis),
    Floquet(FloquetAnalysis),
    Sweep(Sweep),
}

impl AnalysisKind {
    pub fn sets(&self) -> &[ParamSet] {
        match self {
            AnalysisKind::Simulate(s) => &s.sets,
            AnalysisKind::Equilibrium(e) => &e.sets,
            AnalysisKind::Modes(_) => &[],
            AnalysisKind::Linearize(l) => &l.sets,
            AnalysisKind::Campbell(c) => &c.linearize.sets,
            AnalysisKind::Floquet(f) => &f.linearize.sets,
            // A sweep starts as its base analysis does (before a case sets its values).
            AnalysisKind::Sweep(s) => s.base_kind.sets(),
        }
    }

    pub fn initial(&self) -> &[InitialOverride] {
        match self {
            AnalysisKind::Simulate(s) => &s.initial,
            AnalysisKind::Equilibrium(e) => &e.initial,
            AnalysisKind::Modes(_) => &[],
            AnalysisKind::Linearize(l) => &l.initial,
            AnalysisKind::Campbell(c) => &c.linearize.initial,
            AnalysisKind::Floquet(f) => &f.linearize.initial,
            AnalysisKind::Sweep(s) => s.base_kind.initial(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Analysis {
    pub name: String,
    pub span: Span,
    pub model: usize,
    pub kind: AnalysisKind,
}
