//! Analyses: what a file asks to be computed from its models, each kind in its own file
//! with how `mbdc check` verifies it, how it runs and how its results are written.
//!
//! ```text
//! driver::load ──▶ Session ──Compiled::build──▶ Compiled (program, models' equations and
//!                                                tapes, built once with the kinds' needs)
//!                                     │
//!      registry::of(kind) ──▶ &dyn Analysis ── check(&Compiled, a)   (mbdc check)
//!                                          └── run(&Compiled, a, &RunOptions) ──▶ Outcome
//! ```
//!
//! A new kind of analysis is a `hir::AnalysisKind` variant (its elaboration in
//! `sema::analysis`), a file here implementing [`Analysis`], and one line in
//! [`registry`]: the command line, `mbdc check` and the tests reach it through the registry.

pub mod campbell;
mod check;
pub mod compiled;
pub mod equilibrium;
pub mod floquet;
pub mod linearize;
pub mod modes;
pub mod performance;
pub mod progress;
pub mod registry;
pub mod simulate;
pub(crate) mod start;
pub mod steady;
pub mod sweep;

pub use check::{check, Checked, ModelReport};
pub use compiled::{Built, Compiled, Failed, Needs, Session};
pub use registry::REGISTRY;

// The in-memory entries of each kind, for the tests and the library's users.
pub use campbell::campbell;
pub use equilibrium::equilibrium;
pub use floquet::floquet;
pub use linearize::linearize;
pub use modes::modes;
pub use simulate::{sim_report, simulate};
pub use start::{prepare, Prepared};

use crate::backend::Backend;
use crate::diag::{Diagnostic, Diagnostics};
use crate::sema::hir;
use crate::timings::Timings;
use std::path::{Path, PathBuf};

/// The command-line subcommands that run analyses. `mbdc sim` runs every kind; the others
/// run the kinds that list them in [`Analysis::commands`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    Sim,
    Modes,
    Linearize,
    /// `mbdc sweep`: the sweeps (which `mbdc sim` also runs).
    Sweep,
}

/// How a run is made.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub backend: Backend,
    /// Directory for the result files.
    pub output: PathBuf,
    /// Show progress bars for long runs (they appear only on a terminal).
    pub progress: bool,
    /// Threads and shard of a sweep.
    pub sweep: sweep::SweepOptions,
}

/// One kind of analysis.
pub trait Analysis: Sync {
    /// The keyword that declares it (`simulate NAME on MODEL { … }`).
    fn keyword(&self) -> &'static str;

    /// The subcommands that run it (every kind runs under `mbdc sim`).
    fn commands(&self) -> &'static [Command];

    /// What it needs of its model's equations.
    fn needs(&self, a: &hir::Analysis) -> Needs;

    /// Whether it integrates the index-3 equations (so a singular mass matrix held by the
    /// constraints is admissible at its start).
    fn index3(&self, _a: &hir::Analysis) -> bool {
        false
    }

    /// What `mbdc check` verifies beyond the start state (an equilibrium solved, a set-up
    /// verified), bounded in time: diagnostics of every problem found.
    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic>;

    /// Runs analysis `analysis` and writes its results under `opts.output`. `Err`: it could
    /// not run (nothing written); a run that stopped early returns its outcome, partial.
    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics>;
}

/// What a finished run reports on the command line.
pub trait Outcome {
    /// Its table (stdout), empty for none.
    fn table(&self) -> String {
        String::new()
    }
    /// Its summary lines (stderr): what was computed and where it was written.
    fn summary(&self) -> Vec<String>;
    /// Warnings of the run.
    fn warnings(&self) -> &[Diagnostic] {
        &[]
    }
    /// Why the run stopped early (its results are partial), if it did.
    fn error(&self) -> Option<&Diagnostic> {
        None
    }
    /// The run's own stages: compile, solve, write.
    fn timings(&self) -> Timings;
}

/// A single diagnostic as a list.
pub(crate) fn one(d: Diagnostic) -> Diagnostics {
    let mut ds = Diagnostics::new();
    ds.push(d);
    ds
}

/// The errors of a list labelled with the analysis they arose in.
pub(crate) fn in_analysis(a: &hir::Analysis, mut ds: Diagnostics) -> Diagnostics {
    ds.list = ds.list.into_iter().map(|d| if d.is_error() { d.also(a.span, "in this analysis") } else { d }).collect();
    ds
}

/// E0701 for results that cannot be written.
pub(crate) fn cannot_write(a: &hir::Analysis, dir: &Path, e: std::io::Error) -> Diagnostics {
    one(Diagnostic::error(crate::diag::Code::OutputWriteFailed, format!("cannot write results to `{}`: {e}", dir.display()))
        .at(a.span, "results of this analysis")
        .hint("choose another directory with `-o DIR`, or remove what stands in the way"))
}

/// The summary line of a report: `NAME: WHAT -> files`.
pub(crate) fn files_line(what: String, files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    format!("{what} -> {}", names.join(", "))
}

/// A report written to its files: its table on stdout and one summary line
/// (`NAME: WHAT -> files`).
pub struct Written<R> {
    pub report: R,
    pub files: Vec<PathBuf>,
    /// What was computed, for the summary line (`spin: 12 Floquet modes`).
    what: String,
    table: fn(&R) -> String,
    /// Seconds computing and writing it.
    timings: Timings,
}

impl<R> Written<R> {
    /// A report and the files it was written to.
    pub(crate) fn new(report: R, files: Vec<PathBuf>, what: String, table: fn(&R) -> String, timings: Timings) -> Written<R> {
        Written { report, files, what, table, timings }
    }
}

impl<R> Outcome for Written<R> {
    fn table(&self) -> String {
        (self.table)(&self.report)
    }

    fn summary(&self) -> Vec<String> {
        vec![files_line(self.what.clone(), &self.files)]
    }

    fn timings(&self) -> Timings {
        self.timings
    }
}

/// Computes a report of analysis `a` with `compute` and writes it under `dir` with `write`;
/// E0701 when it cannot be written.
pub(crate) fn written<R: 'static>(
    a: &hir::Analysis,
    dir: &Path,
    compute: impl FnOnce() -> Result<R, Diagnostics>,
    what: fn(&R) -> String,
    table: fn(&R) -> String,
    write: impl FnOnce(&Path, &R) -> std::io::Result<Vec<PathBuf>>,
) -> Result<Box<dyn Outcome>, Diagnostics> {
    let start = std::time::Instant::now();
    let report = compute()?;
    let solve = crate::timings::since(start);
    let start = std::time::Instant::now();
    let files = write(dir, &report).map_err(|e| cannot_write(a, dir, e))?;
    let timings = Timings { solve, write: crate::timings::since(start), ..Default::default() };
    let what = what(&report);
    Ok(Box::new(Written::new(report, files, what, table, timings)))
}
