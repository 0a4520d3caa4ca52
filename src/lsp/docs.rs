//! What hover says about a keyword or a property key, and the keys completion offers in each
//! kind of block: one-line summaries of `docs/language.md`, with the section to read.
//!
//! The key lists are the compiler's: joint keys come from [`JointKind::keys`]; the others are
//! written here and a test compiles a block of each kind with an unknown key, so that the
//! compiler's own list of what it accepts (its E0211 note) must equal the one written here.

use crate::kinds::JointKind;

/// The kind of block a property stands in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    Model,
    Component,
    RigidBody,
    FlexibleBody,
    /// A point with a block: a lumped mass at a node of a flexible body.
    NodePoint,
    Joint(JointKind),
    /// A joint whose kind is not (yet) a known kind.
    UnknownJoint,
    Spring,
    /// `spring_damper NAME on JOINT { … }`.
    JointSpring,
    Input,
    /// `state NAME { … }`: a controller state.
    State,
    /// `coupler NAME(input, output) { … }`.
    Coupler,
    Aero,
    /// `aerodynamics NAME(point) { … }`: airframe lift, drag and moment.
    Aerodynamics,
    Runway,
    Contact,
    /// An analysis block, by kind: `simulate`, `equilibrium`, …
    Analysis(&'static str),
    /// `report { … }` of a `simulate` analysis.
    Report,
    /// `airfoil NAME { … }`: a polar.
    Airfoil,
    /// `rotor NAME { … }`: blades for blade-element momentum.
    Rotor,
}

impl Block {
    /// The keys the compiler accepts in the block.
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            Block::Model => &["space", "gravity"],
            Block::Component | Block::UnknownJoint => &[],
            Block::RigidBody => &["mass", "inertia", "com", "at", "orientation", "shape"],
            Block::FlexibleBody => {
                &["at", "orientation", "mesh", "modes", "damping", "stiffening", "regions", "initial", "rate", "symmetry"]
            }
            Block::NodePoint => &["mass", "inertia"],
            Block::Joint(k) => k.keys(),
            Block::Spring => &["k", "c", "length"],
            Block::JointSpring => &["k", "c", "offset", "torque", "force"],
            Block::Input => &["value"],
            Block::State => crate::sema::states::STATE_KEYS,
            Block::Coupler => &["ratio"],
            Block::Aero => crate::sema::aerodynamics::AERO_KEYS,
            Block::Aerodynamics => crate::sema::airframe_aero::AIRFRAME_KEYS,
            Block::Runway => crate::sema::ground::RUNWAY_KEYS,
            Block::Contact => crate::sema::contacts::CONTACT_KEYS,
            Block::Analysis(kind) => match kind {
                "simulate" => &["duration", "solver", "rtol", "atol", "max_step", "first_step", "max_steps", "start", "ground_speed"],
                "equilibrium" => &["tolerance", "max_iterations", "time"],
                "modes" => &["body", "count", "rotation", "axis"],
                "linearize" => &["about", "time"],
                "campbell" => &["about", "time", "rotor_speed", "speeds"],
                "floquet" => &["about", "time", "rotor", "period", "steps", "blades"],
                "sweep" => &["grid", "list", "file", "latin_hypercube", "monte_carlo", "results", "histories", "plot"],
                "performance" => crate::sema::aero::PERFORMANCE_KEYS,
                _ => &[],
            },
            Block::Report => &["signals", "from", "segment", "overlap", "bands", "comfort", "plot"],
            Block::Airfoil => crate::sema::aero::AIRFOIL_KEYS,
            Block::Rotor => crate::sema::aero::ROTOR_KEYS,
        }
    }

    /// A word for the block, as messages say it: "a revolute joint".
    pub fn describe(self) -> String {
        match self {
            Block::Model => "a model".into(),
            Block::Component => "a component".into(),
            Block::RigidBody => "a rigid body".into(),
            Block::FlexibleBody => "a flexible body".into(),
            Block::NodePoint => "a node point".into(),
            Block::Joint(k) => format!("a {} joint", k.name()),
            Block::UnknownJoint => "a joint".into(),
            Block::Spring => "a spring-damper".into(),
            Block::JointSpring => "a joint spring-damper".into(),
            Block::Input => "an input".into(),
            Block::State => "a state".into(),
            Block::Coupler => "a coupler".into(),
            Block::Aero => "an aero element".into(),
            Block::Aerodynamics => "an aerodynamics element".into(),
            Block::Runway => "a runway".into(),
            Block::Contact => "a contact".into(),
            Block::Analysis(k) => format!("a {k} analysis"),
            Block::Report => "a report".into(),
            Block::Airfoil => "an airfoil".into(),
            Block::Rotor => "a rotor".into(),
        }
    }
}

/// The one-line meaning of `key` in `block`, with the reference section.
pub fn key_doc(block: Block, key: &str) -> Option<&'static str> {
    let joint = matches!(block, Block::Joint(_) | Block::UnknownJoint);
    let analysis = matches!(block, Block::Analysis(_));
    Some(match (key, block) {
        ("alpha", Block::Airfoil) => "angles of attack, strictly increasing from -180° to 180° (§20.1)",
        ("cl" | "cd" | "cm", Block::Airfoil) => "lift, drag or quarter-chord moment coefficient at each angle (§20.1)",
        ("interpolation", Block::Airfoil) => "`\"cubic\"` (default, AeroDyn InterpOrd 3) or `\"linear\"` (§20.1)",
        ("blades", Block::Rotor) => "number of blades (§20.2)",
        ("hub_radius" | "tip_radius", Block::Rotor) => "rotor apex to blade root or tip, along the blade (HubRad, TipRad; §20.2)",
        ("precone", Block::Rotor) => "cone angle of the blades (PreCone; default 0, §20.2)",
        ("air_density", Block::Rotor) => "air density, kg/m^3 (§20.2)",
        ("span", Block::Rotor) => "stations: distance from the blade root (BlSpn, §20.2)",
        ("chord" | "twist", Block::Rotor) => "per station: chord, or twist positive towards feather (BlChord, BlTwist; §20.2)",
        ("airfoil", Block::Rotor) => "per station: airfoil id from 1 in the order of `airfoils` (BlAFID, §20.2)",
        ("airfoils", Block::Rotor) => "the rotor's `airfoil` items, by name (§20.2)",
        ("tip_loss" | "hub_loss", Block::Rotor) => "Prandtl tip or hub loss (default `true`, §20.2)",
        ("tangential_induction", Block::Rotor) => "tangential induction a′ (default `true`, TanInd; §20.2)",
        ("drag_in_induction", Block::Rotor) => "drag in the induction factors (default `true`, AIDrag/TIDrag; §20.2)",
        ("wind", Block::Analysis("performance")) => "free-stream wind speeds (§20.3)",
        ("rotor_speed", Block::Analysis("performance")) => "rotor speeds: one, or one per point (§20.3)",
        ("pitch", Block::Analysis("performance")) => "collective pitch, positive towards feather: one, or one per point (§20.3)",
        ("stations", Block::Analysis("performance")) => "`true`: also write NAME_stations.csv (§20.3)",
        ("space", Block::Model) => "`planar` or `spatial` (default): planar models move in the x–y plane (§8)",
        ("gravity", Block::Model) => {
            "the acceleration of gravity, a world-frame vector, e.g. `[0, -9.81, 0] m/s^2`; without it bodies are weightless (W0402, §8)"
        }
        ("mass", Block::RigidBody | Block::NodePoint) => "the mass (kg); from `shape` when a shape is given (§9.2)",
        ("inertia", Block::RigidBody | Block::NodePoint) => {
            "moment of inertia about the centre of mass, body axes: a scalar (planar), `[Ixx, Iyy, Izz]` or a 3×3 tensor (kg*m^2, §9.2)"
        }
        ("com", _) => "the centre of mass in the body frame (length vector, default `[0, 0, 0]`, §9.2)",
        ("at", Block::RigidBody | Block::FlexibleBody) => {
            "the world position of the body-frame origin in the reference configuration (§9.2)"
        }
        ("orientation", _) => "the body frame's rotation matrix in the world (planar models: an angle about z; §9.2)",
        ("shape", _) => "a record `{ mass, inertia }`, e.g. `std::shapes::rod(…)` (§9.2)",
        ("mesh", _) => "the finite-element mesh of a flexible body: `beam2d(…)` / `beam3d(…)` polylines, a bulk-data deck `nastran(\"wing.bdf\", …)`, or a mesh written by connectivity `mesh { node a = …; beam3d(a, b, …) }` (§9.3)",
        ("modes", _) => "how many elastic modes of the mesh the body keeps (§9.3)",
        ("damping", Block::FlexibleBody) => "modal damping ratios of the kept modes (§9.3)",
        ("damping", Block::Contact) => "the tire's damping c in F = k δ + c δ̇ (N*s/m, §18.2)",
        ("stiffening", _) => "geometric stiffening of a rotating flexible body (`true`/`false`, §9.3)",
        ("symmetry", _) => "the plane of symmetry of a half structure, `plane(y = 0 m)`: the whole structure from its symmetric and antisymmetric modes (§9.3)",
        ("regions", _) => "sections of the mesh with their own properties (§9.3)",
        ("initial", Block::FlexibleBody) => "start values of the modal coordinates (§9.3)",
        ("rate", Block::FlexibleBody) => "start rates of the modal coordinates (§9.3)",
        ("at", _) if joint => "the world point where the joint is placed, in the reference configuration (§10.2)",
        ("axis", _) if joint => "the joint's axis, a world-frame direction (revolute default z; prismatic required; §10.3)",
        ("axis2", _) if joint => "the universal joint's second axis, turning with the child (§10.3)",
        ("initial", _) if joint => "the joint coordinate's start value: angle (rad, deg) or slide (m) (§10.4)",
        ("rate", _) if joint => "the joint coordinate's start rate (rad/s or m/s, §10.4)",
        ("velocity", _) if joint => "a free joint's start velocity of the joint point, in the parent's axes (§10.4)",
        ("spring", _) if joint => "a linear spring on the joint coordinate (N*m/rad or N/m, §10.5)",
        ("damper", _) if joint => "a linear damper on the joint coordinate (N*m*s/rad or N*s/m, §10.5)",
        ("offset", _) if joint => "the coordinate at which the joint spring's load is zero (§10.5)",
        ("torque", _) if joint => "a load on the joint coordinate, any expression (N*m or N for a slide, §10.5)",
        ("pitch", _) if joint => "the screw's slide per revolution (negative: left-hand, §10.1)",
        ("slide", _) if joint => "start value of the joint's slide(s) (§10.1)",
        ("slide_rate", _) if joint => "start rate of the joint's slide(s) (§10.1)",
        ("closes_loop", _) if joint => "`true`: this joint closes a kinematic loop (a constraint row, §10.8)",
        ("driven", _) if joint => "a prescribed motion of the joint coordinate (a drive, §10.9)",
        ("speed", _) if joint => "a prescribed rate of the joint coordinate (a drive, §10.9)",
        ("k", _) => "the spring's stiffness (N/m, or N*m/rad on a revolute joint; §11)",
        ("c", _) => "the damping coefficient (N*s/m, or N*m*s/rad on a revolute joint; §11)",
        ("length", _) => "the free length ℓ₀ (default: the distance in the reference configuration, §11.1)",
        ("offset", Block::JointSpring) => "the joint coordinate at which the spring's load is zero (§11.2)",
        ("torque" | "force", Block::JointSpring) => "a load law on the joint coordinate, any expression (§11.2)",
        ("value", Block::Input) => "the input's nominal load (the linear model's input is added to it, §13.4)",
        ("profile", Block::Runway) => "`flat`, or `table(d, h)`: elevations at distances, splined (§18.1)",
        ("features", _) => "bumps, steps and ramps along the track: `step(…)`, `ramp(…)`, `cycloid_bump(…)`, `one_cosine(…)` (§18.1)",
        ("roughness", _) => "random roughness of a given PSD, seeded (ISO 8608 classes, §18.1)",
        ("cross_slope", Block::Runway) => "the transverse slope: rise per metre to the left of the track, e.g. 0.015 (§18.1)",
        ("initial", Block::State) => "the start value, which sets the state's unit (§13.5)",
        ("derivative", Block::State) => "dz/dt, in the state's unit per second (§13.5)",
        ("min", Block::State) | ("max", Block::State) => {
            "a limit: the state holds there while the derivative pushes past it (anti-windup, §13.5)"
        }
        ("rotor", Block::Aero) => "the `rotor` item whose stations and airfoils the blades carry (§20.4)",
        ("hub", Block::Aero) => "the hub body: origin at the rotor apex, x along the shaft downwind (§20.4)",
        ("wind", Block::Aero) => "free-stream wind velocity at the reference height, world axes, over t (§20.4)",
        ("turbulence", Block::Aero) => "a TurbSim full-field file (.bts): the wind at each section, Taylor's frozen turbulence (§20.4)",
        ("shear", Block::Aero) => "power-law shear exponent α: V(z) = V (z / z_ref)^α (default 0, §20.4)",
        ("reference_height", Block::Aero) => "height z_ref of `wind` (default: the hub's height, §20.4)",
        ("wind_input", Block::Aero) => "the wind speed along x as an input of the linear model, `NAME.wind` (§20.4)",
        ("start", Block::Aero) => "the inflow states' start: `steady` (default) or `zero` (§20.4)",
        ("tower_base", Block::Aero) => "the tower's base, a world point on its axis: the potential flow around it disturbs the wind (§20.4)",
        ("tower_top", Block::Aero) => "the tower's top, a world point on its axis (§20.4)",
        ("tower_diameter", Block::Aero) => "the tower's diameter, one number or one per `tower_heights` (§20.4)",
        ("tower_heights", Block::Aero) => "distances from the tower's base along its axis where `tower_diameter` is given (§20.4)",
        ("skewed_wake", Block::Aero) => "`pitt_peters`: the skewed-wake correction of the axial induction in yawed inflow; `none` (default, §20.4)",
        ("area", Block::Aerodynamics) => "reference area S of the coefficients [m²] (§18.5)",
        ("chord", Block::Aerodynamics) => "reference chord c of the moment coefficient [m] (§18.5)",
        ("density", Block::Aerodynamics) => "air density ρ [kg/m³], over t (default 1.225, ISA sea level; §18.5)",
        ("cl", Block::Aerodynamics) => "lift coefficient over the angle of attack `alpha` (§18.5)",
        ("cd", Block::Aerodynamics) => "drag coefficient over `alpha` (default 0; §18.5)",
        ("cm", Block::Aerodynamics) => "pitching-moment coefficient about the reference point, nose-up, over `alpha` (§18.5)",
        ("wind", Block::Aerodynamics) => "the air's velocity over the ground, world axes, over t (§18.5)",
        ("runway", Block::Aerodynamics) => "the runway the air is still over: the ground speed blows over the airframe (§18.5)",
        ("forward", Block::Aerodynamics) => "the reference line (α = 0) in body axes (default x; §18.5)",
        ("up", Block::Aerodynamics) => "positive lift at α = 0, body axes (default z, planar y; §18.5)",
        ("ratio", Block::Coupler) => {
            "the output joint's motion per unit motion of the input joint (1 for two rotations, m/rad from a rotation to a slide; §10.10)"
        }
        ("rate_limit", Block::State) => "|dz/dt| at most this (a rate limiter, §13.5)",
        ("speed", Block::Runway) => "the ground speed: a constant or `profile(t, v)` (§18.1)",
        ("direction", _) => "the along-track unit direction, perpendicular to gravity (default `[1, 0, 0]`, §18.1)",
        ("origin", _) => "the world point of station 0 and elevation 0 (§18.1)",
        ("radius", _) => "the rolling radius (0: a point contact, §18.2)",
        ("stiffness", _) => "the tire's linear stiffness k in F = k δ + c δ̇ (N/m, §18.2)",
        ("force", Block::Contact) => "the normal force law, an expression of `deflection` and `deflection_rate` (§18.2)",
        ("restitution", _) => "coefficient of restitution of the touch-down impact (§18.2)",
        ("along", _) => "the force's line: `normal` (default) or `vertical` (§18.2)",
        ("friction", _) => "longitudinal friction μ over the slip ratio `slip`, e.g. `coulomb(slip, mu = 0.8)` (§18.2)",
        ("rolling_resistance", _) => "rolling resistance coefficient f_r (needs `friction`, §18.2)",
        ("low_speed", _) => "the slip ratio's speed floor (§18.2)",
        ("axle", _) => "the wheel's spin axis in its body's axes (spatial models, §18.2)",
        ("side_friction", _) => "lateral friction μ_y over the slip angle `slip_angle` (needs `axle`, §18.2)",
        ("duration", _) => "the end time of the run; required (§14)",
        ("solver", _) => "`dop853` (default), `dopri5`, `gen_alpha` or `bdf` (§14)",
        ("rtol", _) => "relative tolerance of the step control, in [1e-14, 1) (default 1e-8, §14)",
        ("atol", _) => "absolute tolerance, every state in SI units (default 1e-10, §14)",
        ("max_step", _) => "the largest step (default: the duration, §14)",
        ("first_step", _) => "the first step (default: chosen automatically, §14)",
        ("max_steps", _) => "the step limit; reaching it stops the run (E0604, §14)",
        ("start", _) => "`given` (default): the start values as written; `equilibrium`: the static equilibrium nearest them (§14)",
        ("ground_speed", _) => "the speed of every runway of the model for this run (§18)",
        ("tolerance", _) => "convergence tolerance of the static solve (§14, equilibrium)",
        ("max_iterations", _) => "iteration limit of the static solve (§14, equilibrium)",
        ("time", _) if analysis => "the time at which the model is taken (time-dependent loads, §14)",
        ("body", _) => "the flexible body whose modes are computed (§14, modes)",
        ("count", _) => "how many modes to report (§14, modes)",
        ("rotation", _) => "the spin speed the modes are computed at (§14, modes)",
        ("axis", _) => "the spin axis (§14, modes)",
        ("about", _) => "the operating point: `equilibrium` (default), `given` or a trajectory (§14, linearize)",
        ("rotor_speed", _) => "the parameter that is the rotor speed (§14, campbell)",
        ("speeds", _) => "the rotor speeds of the diagram (§14, campbell)",
        ("rotor", _) => "the rotor joint of the periodic system (§14, floquet)",
        ("period", _) => "the period of the orbit (§14, floquet)",
        ("steps", _) => "integration steps over one period (§14, floquet)",
        ("blades", _) => "the blades for the multiblade transform (§14, floquet)",
        ("grid", _) => "a full-factorial design: `{ param = [values…] }` (§14, sweep)",
        ("list", _) => "cases given one by one (§14, sweep)",
        ("file", _) => "cases read from a CSV file (§14, sweep)",
        ("latin_hypercube", _) => "a Latin-hypercube design over parameter ranges (§14, sweep)",
        ("monte_carlo", _) => "random cases drawn from distributions (§14, sweep)",
        ("results", _) => "the per-case results: `{ name = max(x), … }` (§14, sweep)",
        ("histories", _) => "time histories kept for each case (§14, sweep)",
        ("plot", Block::Analysis("sweep")) => "`true`: each result against each swept parameter as SVG and PNG (§14, sweep)",
        ("signals", _) => "result columns to analyse (default: every column, §14 report)",
        ("from", _) => "start of the analysed window (§14 report)",
        ("segment", _) => "Welch segment length (§14 report)",
        ("overlap", _) => "fraction of segment overlap, 0 ≤ o < 1 (default 0.5, §14 report)",
        ("bands", _) => "`third_octave` (default) or `octave` (IEC 61260-1, §14 report)",
        ("comfort", _) => "ISO 2631-1 comfort axes `{ z = …, x = …, y = … }` (§14 report)",
        ("plot", _) => "`true`: time histories and spectra as SVG and PNG (§14 report)",
        _ => return None,
    })
}

/// Words hover explains: the reserved words and the words that start a declaration or a
/// statement only where they stand (`component`, `input`, `report`, …).
pub const KEYWORDS: &[(&str, &str)] = &[
    ("use", "`use std::shapes::rod`, `use \"./parts.mbd\"`: imports a module or its items (§2)"),
    ("const", "`const N = 8`: a value fixed when the file is compiled (§7.1)"),
    ("fn", "`fn area(w: m, h: m) = w * h`: a pure function, checked for dimensions (§7.3)"),
    ("model", "`model Name { … }`: a mechanism of bodies, joints, forces and outputs (§8)"),
    ("component", "`component Gear(mount: body, k: N/m = 2e5 N/m) { … }`: a reusable group of elements (§19)"),
    ("instance", "`instance main_l = Gear(k = 2e5 N/m, mount = airframe @ [1, 0, 0] m)`: a component's elements, named `main_l.…` (§19)"),
    ("param", "`param L = 1 m`: a parameter, symbolic in the equations and overridable with `--set` or `set` (§7.2)"),
    ("body", "`body NAME: rigid { mass = …, inertia = … }` or `: flexible { mesh = … }` (§9)"),
    ("joint", "`joint NAME: revolute(parent, child) { at = …, axis = … }` (§10)"),
    ("spring_damper", "`spring_damper NAME(a, b) { k = …, c = … }` between two points, or `on JOINT` (§11)"),
    ("output", "`output NAME = expr as UNIT`: a result column (§13)"),
    ("input", "`input NAME = torque(JOINT) { value = … }`: a load that is an input of the linear model (§13.4)"),
    ("point", "`point NAME = [x, y, z] m` in a body (a marker), or `= body @ offset` (§9.1)"),
    ("state", "`state NAME { initial = …, derivative = … }`: a controller state, a first-order state of the equations (§13.5)"),
    ("coupler", "`coupler NAME(input, output) { ratio = … }`: the output joint moves `ratio` times the input joint (a gear pair, §10.10)"),
    ("aerodynamics", "`aerodynamics NAME(POINT) { area = …, cl = …, cd = …, cm = … }`: airframe lift, drag and pitching moment over the angle of attack (§18.5)"),
    ("runway", "`runway NAME { profile = …, features = […] }`: the ground under contacts (§18.1)"),
    ("contact", "`contact NAME: wheel(BODY, RUNWAY) { radius = …, stiffness = … }` (§18.2)"),
    ("group", "`group NAME = [outputs…]`: a named list of outputs (§13)"),
    ("for", "`for i in 0..N { … }`: compile-time repetition, end excluded (§12)"),
    ("in", "`for i in 0..N`; in a unit, the inch"),
    ("if", "`if cond { … } else { … }`: statements or a value chosen at compile time (§5.4, §12.1)"),
    ("else", "the other branch of an `if` (§5.4)"),
    ("set", "`set NAME = expr`: an analysis overrides a parameter (§14)"),
    ("initial", "`initial JOINT = expr`: an analysis overrides a start value (§14)"),
    ("record", "`record every 1 ms { a, b }`: which outputs a simulation writes, and how often (§14)"),
    ("every", "`record every 1 ms`: the sample interval (§14)"),
    ("report", "`report { signals = […], bands = octave }`: spectra and comfort of a simulation (§14)"),
    ("when", "`when NAME: CONDITION { stop | record | set NAME = … }`: an event of a simulation (§14)"),
    ("stop", "an event action: the run ends at the event (§14)"),
    ("on", "`simulate NAME on MODEL`, `spring_damper NAME on JOINT`"),
    ("as", "`output x = … as mm`: the display unit; `use … as name`: an alias"),
    ("true", "the boolean true"),
    ("false", "the boolean false"),
    ("simulate", "`simulate NAME on MODEL { duration = … }`: a time history (§14)"),
    ("equilibrium", "`equilibrium NAME on MODEL { … }`: the static equilibrium (§14)"),
    ("modes", "`modes NAME on MODEL { body = … }`: natural frequencies of a flexible body (§14)"),
    ("linearize", "`linearize NAME on MODEL { about = … }`: the linear model A, B, C, D (§14)"),
    ("campbell", "`campbell NAME on MODEL { rotor_speed = …, speeds = … }`: frequencies over rotor speed (§14)"),
    ("floquet", "`floquet NAME on MODEL { rotor = …, period = … }`: stability of a periodic orbit (§14)"),
    ("sweep", "`sweep NAME on ANALYSIS { grid = … }`: one analysis over many cases (§14)"),
    ("rigid", "a rigid body: mass, inertia and centre of mass (§9)"),
    ("flexible", "a flexible body: a finite-element mesh reduced to its modes (§9.3)"),
    ("mesh", "`mesh { node a = [0, 0, 0] m; beam3d(a, b, section = …); fix(a) }`: a finite-element mesh written by connectivity; elements `beam3d`, `rod`, `shell`, `spring`, `mass`, `rigid`, constraints `fix`, node sets `set` (§9.3)"),
    ("node", "`node a = [x, y, z] m` in a `mesh { … }` block: a named node; `node(a)` or `node(12)` names a node of a flexible body's mesh (§9.3)"),
    ("wheel", "`contact NAME: wheel(BODY, RUNWAY)`: a wheel rolling on a runway (§18.2)"),
];

/// Words that start a statement inside a model or component block, inside an analysis block,
/// and an item at file level (the parser's lists, which its did-you-mean reads too).
pub use crate::syntax::parser::{
    ANALYSIS_STATEMENT_KEYWORDS as ANALYSIS_STATEMENTS, ITEM_KEYWORDS as ITEMS, MODEL_STATEMENT_KEYWORDS as STATEMENTS,
};

/// The documentation of a keyword.
pub fn keyword_doc(word: &str) -> Option<&'static str> {
    KEYWORDS.iter().find(|(w, _)| *w == word).map(|(_, d)| *d)
}

/// A joint kind's one-line summary.
pub fn joint_kind_doc(k: JointKind, space: &str) -> String {
    let dof = k.dof(if space == "planar" { crate::kinds::Space::Planar } else { crate::kinds::Space::Spatial });
    format!("`{}` joint: {dof} degree(s) of freedom; keys: {} (§10.1)", k.name(), k.keys().join(", "))
}
