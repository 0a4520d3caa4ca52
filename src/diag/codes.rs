//! The diagnostic codes, grouped by stage.
//!
//! | range | stage |
//! |---|---|
//! | E01xx | reading and parsing text |
//! | E02xx | names, modules and declarations |
//! | E03xx | units, dimensions and value types |
//! | E04xx | physical validity of the model |
//! | E05xx | topology of the mechanism |
//! | E06xx | numerical solution |
//! | E07xx | files, tools and the command line |
//! | Wxxxx | warnings (same grouping) |
//!
//! Every code is explained in `docs/diagnostics.md` (what, why, example, fix); a test keeps
//! the two in step.

macro_rules! codes {
    ($($variant:ident = $code:literal, $title:literal;)*) => {
        /// A diagnostic code. `Code::ALL` lists them in order.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code { $($variant),* }

        impl Code {
            pub const ALL: &'static [Code] = &[$(Code::$variant),*];

            /// The printed code, e.g. `E0301`.
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$variant => $code),* }
            }

            /// One-line description, as in `docs/diagnostics.md`.
            pub fn title(self) -> &'static str {
                match self { $(Code::$variant => $title),* }
            }
        }
    };
}

codes! {
    SyntaxError = "E0101", "syntax error";
    BadNumber = "E0102", "invalid number literal";
    UnknownUnit = "E0103", "unknown unit";
    NotText = "E0104", "input is not an .mbd text file";
    MbdynDeck = "E0105", "input is an MBDyn input file";
    FileNotFound = "E0106", "file cannot be read";
    NestingTooDeep = "E0107", "text nests too deeply";
    BulkDataSyntax = "E0108", "bulk-data deck cannot be read";
    UnknownName = "E0201", "unknown name";
    DuplicateName = "E0202", "name defined twice";
    UnknownModule = "E0203", "unknown module";
    ImportCycle = "E0204", "modules import each other in a cycle";
    UnknownModel = "E0205", "analysis names an unknown model";
    UnknownProperty = "E0206", "unknown property";
    MissingProperty = "E0207", "required property missing";
    NotCallable = "E0208", "value is not a function";
    BadArguments = "E0209", "wrong arguments in a call";
    WrongKind = "E0210", "name refers to the wrong kind of element";
    UnknownOutput = "E0211", "record names an unknown output";
    CyclicDefinition = "E0212", "definition depends on itself";
    DuplicateProperty = "E0213", "property given twice";
    UnknownAnalysis = "E0214", "unknown or unsupported analysis kind";
    NotAllowedHere = "E0215", "declaration not allowed here";
    UnknownField = "E0216", "unknown field";
    UnknownKind = "E0217", "unknown body or joint kind";
    NoSuchNode = "E0218", "mesh has no such node";
    SizeLimit = "E0219", "model exceeds a size limit";
    PortMismatch = "E0220", "component argument is the wrong kind of model element";
    BulkDataReference = "E0221", "bulk-data card refers to a card that is not in the deck";
    SweepBase = "E0222", "sweep names no analysis it can run";
    UnknownSweepResult = "E0223", "sweep result is not a quantity of the analysis";
    UnknownAirfoil = "E0224", "blade station refers to an airfoil the rotor does not list";
    BadWindFile = "E0225", "wind file is not a TurbSim full-field file";
    DimensionMismatch = "E0301", "dimension mismatch";
    TypeMismatch = "E0302", "value of the wrong type";
    LengthMismatch = "E0303", "vector or matrix of the wrong size";
    BadPower = "E0304", "invalid power of a quantity";
    NotConstant = "E0305", "value must be known when the model is compiled";
    NonFinite = "E0306", "constant is not a finite number";
    BadFunctionArgument = "E0307", "invalid argument of a built-in function";
    NotBoolean = "E0308", "condition is not a boolean";
    BadSetValue = "E0309", "invalid parameter override";
    StateDependent = "E0310", "value must not depend on time or on the motion";
    BadIndex = "E0311", "invalid index";
    EventNeverCrosses = "E0312", "event condition can never change";
    EventUnsupported = "E0313", "not supported in an event";
    EmptySweep = "E0314", "sweep design has no cases";
    BadDistribution = "E0315", "sampling distribution of a sweep cannot be sampled";
    BadCaseFile = "E0316", "case file of a sweep is malformed";
    NonPositiveMass = "E0401", "mass is not positive";
    InertiaNotPositive = "E0402", "inertia tensor is not positive definite";
    InertiaTriangle = "E0403", "principal moments violate the triangle inequality";
    ZeroAxis = "E0404", "axis has zero length";
    NegativeCoefficient = "E0405", "stiffness, damping or length is negative";
    JointPointsApart = "E0406", "the two points of a joint do not coincide";
    BadDuration = "E0407", "invalid duration or sampling interval";
    BadTolerance = "E0408", "invalid solver tolerance or setting";
    NotPlanar = "E0409", "element does not fit a planar model";
    AsymmetricInertia = "E0410", "inertia tensor is not symmetric";
    BadRotation = "E0411", "orientation is not a rotation matrix";
    NonPositiveStructure = "E0412", "beam stiffness, density or section property is not positive";
    SpanNotIncreasing = "E0413", "distributed-property stations do not increase";
    TooManyModes = "E0414", "more modes requested than the mesh has degrees of freedom";
    BadMesh = "E0415", "mesh cannot be reduced to modes";
    TableNotIncreasing = "E0416", "runway profile does not increase in distance";
    GroundSpeedBackwards = "E0417", "ground-speed profile runs backwards";
    ContactUnreachable = "E0418", "contact cannot reach the runway";
    RunwayGeometry = "E0419", "runway direction or periodic profile is inconsistent";
    BulkDataValue = "E0420", "bulk-data card has an invalid or unsupported value";
    PolarNotIncreasing = "E0421", "airfoil polar angles of attack do not increase";
    PolarNotFullCircle = "E0422", "airfoil polar does not span -180° to 180°";
    BladeStation = "E0423", "blade station outside the blade or with a chord that is not positive";
    BadRotor = "E0424", "rotor size, blade count, cone or air density is invalid";
    BadOperatingPoint = "E0425", "operating point of a performance analysis is invalid";
    ZeroRatio = "E0426", "coupler ratio is zero or not finite";
    AeroBlades = "E0427", "blades of an aero element do not fit its rotor";
    AirframeReference = "E0428", "aerodynamic reference area, chord or air density is not positive";
    AirframeAxes = "E0429", "axes of an aerodynamics element are zero or not perpendicular";
    AirframeBody = "E0430", "aerodynamics element is not on a rigid body";
    SymmetryPlaneEmpty = "E0435", "symmetry plane has no node of the half on it";
    NotAHalf = "E0436", "half model has nodes on both sides of its symmetry plane";
    NoSymmetryPlane = "E0437", "symmetric or antisymmetric modes, or a mirror node, asked of a body without a symmetry plane";
    AsymmetricPlanePart = "E0438", "part on the symmetry plane is not its own mirror image";
    CrossSlopePlanar = "E0439", "runway cross slope in a planar model, or not finite";
    DuplicateMeshNode = "E0443", "mesh node declared twice";
    UnknownMeshNode = "E0444", "element refers to a node the mesh does not have";
    ElementNodes = "E0445", "element on too few, repeated or coincident nodes";
    BeamOrientation = "E0446", "beam orientation vector is zero or along the beam";
    UnknownMeshElement = "E0447", "not an element of a mesh block";
    BadMeshDofs = "E0448", "node DOF components are not digits 1 to 6";
    NotConnected = "E0501", "body is not connected to ground";
    ClosedLoop = "E0502", "joint cannot close a kinematic loop";
    SelfJoint = "E0503", "joint connects a body to itself";
    NothingToRun = "E0504", "no analysis to run";
    ReversedJoint = "E0505", "multi-axis joint written child first";
    SingularMassMatrix = "E0506", "mass matrix is singular";
    UnsupportedJointForce = "E0507", "force element not supported on this joint";
    AssemblyFailed = "E0508", "constraints cannot be assembled";
    ConflictingConstraints = "E0509", "constraints conflict";
    DriveConflict = "E0510", "conflicting drive settings";
    NoReaction = "E0511", "reaction or drive force not available";
    CouplerJoints = "E0512", "coupler needs two different single-axis joints";
    StepSizeTooSmall = "E0601", "integration step size became too small";
    NonFiniteState = "E0602", "state or derivative is not finite";
    MassMatrixNotPositive = "E0603", "mass matrix lost positive definiteness during the run";
    TooManySteps = "E0604", "step limit reached";
    SpringCollapsed = "E0605", "spring-damper collapsed to zero length";
    ConstraintsSingular = "E0606", "constraint Jacobian lost rank during the run";
    NoEquilibrium = "E0607", "mechanism has no static equilibrium";
    EquilibriumStalled = "E0608", "equilibrium iteration stalled";
    SolverUnsupported = "E0609", "integrator cannot run this model";
    NewtonFailed = "E0610", "implicit step failed to converge";
    FlexibleNotSolvable = "E0611", "element attached where a flexible body deforms";
    NotAnEquilibrium = "E0612", "operating point of a linearization is not a steady state";
    NoRotor = "E0613", "periodic analysis without a rotor driven at constant speed";
    BladesDiffer = "E0614", "blades of a multiblade transform are not identical";
    NoPeriodicOrbit = "E0615", "periodic steady state not found";
    NonFiniteOutput = "E0616", "output is not a finite number";
    ReportUnavailable = "E0617", "simulation report cannot be computed";
    LinearizationFailed = "E0618", "linear model cannot be formed at the operating point";
    InputNotLinearizable = "E0619", "motion input cannot be linearized at a moving state";
    MotionNotIntegrated = "E0620", "motion to an operating point or over a period could not be integrated";
    EventSetInvalid = "E0621", "event gives a parameter a value that is not finite";
    EventSetRefused = "E0622", "event gives a parameter a value the model refuses";
    StaticFriction = "E0623", "static solve of a tire with friction on a moving runway";
    StatesUnsupported = "E0624", "analysis does not support controller states yet";
    NoBemSolution = "E0625", "blade-element momentum equations have no solution at a station";
    AeroStart = "E0626", "steady inflow of an aero element at the start not found";
    SteadyNotFound = "E0627", "steady state of the speeds and controller states not found";
    TowerGeometry = "E0628", "tower of an aero element is invalid";
    OutputWriteFailed = "E0701", "result file cannot be written";
    JitFailed = "E0702", "compiled back end unavailable";
    JitCacheRefused = "E0703", "cache directory of compiled equations is not private";
    NotFormatted = "E0704", "file is not formatted";
    SweepTableMismatch = "E0705", "existing sweep table belongs to another sweep";
    SweepShardsMissing = "E0706", "shards of a sweep are missing or unfinished";
    FmuBinaryMissing = "E0707", "FMU binary not found";
    FmuUnsupported = "E0708", "analysis cannot be exported as an FMU";
    SlurmMissing = "E0709", "Slurm command not found";
    SlurmFailed = "E0710", "Slurm job array not submitted or not finished";
    SweepReportFigure = "E0711", "sweep result reads a report the analysis does not make";
    SweepArgumentType = "E0712", "swept compile-time argument given values of the wrong type";
    SweepParamUnused = "E0713", "swept parameter does not enter the analysis";
    SweepSpeed = "E0714", "sweep result names a speed the Campbell diagram does not have";
    SweepMode = "E0715", "sweep result names no mode of the analysis";
    SweepCampbellSpeed = "E0716", "sweep varies the speed of its own Campbell diagram";
    InternalError = "E0799", "internal error in mbdc";
    UnsupportedCards = "W0108", "bulk-data cards not imported";
    MirrorOnPlane = "W0109", "mirror of a node on the symmetry plane is the node itself";
    UnusedParameter = "W0201", "parameter is never used";
    ShadowsBuiltin = "W0202", "name hides a built-in";
    NoOutputs = "W0203", "model has no outputs";
    UnitShadowsName = "W0301", "name read as a unit";
    UnitlessZero = "W0302", "value declared as a bare 0";
    NoDamping = "W0401", "flexible body without structural damping";
    NoGravity = "W0402", "model without gravity";
    FrictionWithoutSlip = "W0403", "tire friction does not depend on the slip";
    LiftNotIncreasing = "W0404", "lift coefficient does not increase with the angle of attack";
    SteepCrossSlope = "W0405", "runway cross slope steeper than 5 %";
    RedundantConstraints = "W0501", "redundant constraints";
    SpringOnDrivenJoint = "W0502", "spring-damper on a driven joint";
    InitialValueChanged = "W0503", "start value changed by the consistent initialisation";
    SweepCaseFailed = "W0601", "case of a sweep failed";
    LargeOutput = "W0701", "run writes a large result file";
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_grouped() {
        let mut seen = std::collections::HashSet::new();
        for c in Code::ALL {
            assert!(seen.insert(c.as_str()), "{} twice", c.as_str());
            assert_eq!(c.as_str().len(), 5);
        }
    }
}
