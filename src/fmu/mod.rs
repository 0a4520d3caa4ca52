//! FMI 3.0 co-simulation export of a `simulate` analysis (`mbdc fmu`, docs/fmi.md).
//!
//! An FMU is a zip archive: `modelDescription.xml` ([`description`]), the binary that
//! implements the FMI C API (the `mbdc-fmi` crate, `fmi/`, built beside `mbdc`) under
//! `binaries/PLATFORM/`, and under `resources/` the model's source files and the settings
//! ([`Settings`]) the binary reads when it is instantiated: it compiles the model in process
//! (interpreter or Cranelift, no Rust toolchain needed) and runs it through [`cosim::CoSim`].

pub mod cosim;
pub mod description;
mod package;
pub mod variables;

pub use package::{binary_path, write, BINARY_ENV};

use crate::analysis::{registry, Compiled};
use crate::diag::{Code, Diagnostic};
use crate::sema::hir::{AnalysisKind, InputTarget};

/// The file under `resources/` that says what the binary runs.
pub const SETTINGS_FILE: &str = "mbdc-fmu.json";

/// What the FMU's binary runs: written by `mbdc fmu`, read at instantiation.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// The model file, relative to `resources/model/`, `/`-separated.
    pub file: String,
    /// The `simulate` analysis.
    pub analysis: String,
    /// `interp` or `cranelift`.
    pub backend: String,
    /// `--set NAME=VALUE` overrides given to `mbdc fmu`.
    pub sets: Vec<(String, String)>,
    /// The instantiation token of `modelDescription.xml`, checked at instantiation.
    pub token: String,
}

/// The analysis named `name` in `c`, or E0504 naming the simulations there are.
pub fn find_analysis(c: &Compiled, name: &str) -> Result<usize, Diagnostic> {
    let all = &c.program.analyses;
    if let Some(i) = all.iter().position(|a| a.name == name) {
        return Ok(i);
    }
    let sims: Vec<&str> = all.iter().filter(|a| matches!(a.kind, AnalysisKind::Simulate(_))).map(|a| a.name.as_str()).collect();
    let mut d = Diagnostic::error(Code::NothingToRun, format!("`{}` has no analysis `{name}`", c.file_name()));
    if let Some(n) = crate::diag::did_you_mean(name, all.iter().map(|a| a.name.as_str())) {
        d = d.hint(format!("did you mean `{n}`?"));
    }
    Err(d.note(if sims.is_empty() {
        "the file has no simulate analysis".to_string()
    } else {
        format!("its simulate analyses: {}", sims.join(", "))
    }))
}

/// E0708 for an analysis that is not a simulation.
pub fn not_a_simulation(c: &Compiled, i: usize) -> Diagnostic {
    let a = &c.program.analyses[i];
    Diagnostic::error(
        Code::FmuUnsupported,
        format!(
            "`{}` is not a simulation but an analysis of kind `{}`: an FMU runs a `simulate` analysis",
            a.name,
            registry::of(&a.kind).keyword()
        ),
    )
    .at(a.span, "this analysis")
    .hint("name a `simulate` analysis with `--analysis NAME`: its model, parameters, integrator and start are the FMU's")
}

/// Why analysis `i` cannot be exported (E0708), or `None`: not a simulation; events
/// (`when`), whose firings and parameter changes the FMU cannot report to its importer;
/// `motion` inputs, whose rate and acceleration a value held over a step does not give.
pub fn exportable(c: &Compiled, i: usize) -> Option<Diagnostic> {
    let a = &c.program.analyses[i];
    let AnalysisKind::Simulate(sim) = &a.kind else { return Some(not_a_simulation(c, i)) };
    if let Some(e) = sim.events.first() {
        return Some(
            Diagnostic::error(Code::FmuUnsupported, format!("`{}` has events (`when`), which an FMU of mbdc does not support", a.name))
                .at(e.span, "this event")
                .note("the FMU exports co-simulation without event mode: an event's firing, its `set` and its `stop` cannot be reported to the importer")
                .hint("export an analysis without `when` blocks; let the importer act on the FMU's outputs instead"),
        );
    }
    let hm = &c.program.models[a.model];
    if let Some(input) = hm.inputs.iter().find(|i| matches!(i.target, InputTarget::Motion(_))) {
        return Some(
            Diagnostic::error(Code::FmuUnsupported, format!("input `{}` is a `motion` input, which an FMU of mbdc does not support", input.name))
                .at(input.span, "this input")
                .note("a prescribed motion enters the equations with its rate and acceleration, which a value held over a communication step does not have")
                .hint("drive the joint through a `torque`/`force` input, or write the motion into the joint's `driven = …` law"),
        );
    }
    None
}
