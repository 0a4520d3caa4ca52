//! `modes`: natural frequencies and mode shapes of a flexible body (optionally spinning),
//! with the modal kinetic energy by region; results in NAME.json and NAME_shapes.csv.

use super::compiled::{Compiled, Needs};
use super::{one, written, Analysis, Command, Outcome, RunOptions, Written};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::modes::{self as report, ModesReport};
use crate::sema::hir::{self, AnalysisKind};
use std::path::{Path, PathBuf};

/// The `modes` kind.
pub struct Modes;

impl Analysis for Modes {
    fn keyword(&self) -> &'static str {
        "modes"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim, Command::Modes]
    }

    fn needs(&self, _a: &hir::Analysis) -> Needs {
        // The finite-element model alone: the equations of motion are not built for it.
        Needs::default()
    }

    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic> {
        modes(c, analysis).err().map(|d| d.list).unwrap_or_default()
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        let a = &c.program.analyses[analysis];
        written(a, &opts.output, || modes(c, analysis), summary, report::table, files)
    }
}

/// What a modes report holds, for its summary line.
fn summary(r: &ModesReport) -> String {
    format!("{}: {} modes", r.analysis, r.modes.len())
}

/// Writes a modes report's JSON and mode-shape CSV under `dir`.
fn files(dir: &Path, r: &ModesReport) -> std::io::Result<Vec<PathBuf>> {
    let (json, csv) = report::write(dir, r)?;
    Ok(vec![json, csv])
}

/// Writes a modes report under `dir` (for the mode sets of `mbdc modes` without analyses).
pub fn write(r: ModesReport, dir: &Path) -> std::io::Result<Written<ModesReport>> {
    let start = std::time::Instant::now();
    let files = files(dir, &r)?;
    let timings = crate::timings::Timings { write: crate::timings::since(start), ..Default::default() };
    let what = summary(&r);
    Ok(Written::new(r, files, what, report::table, timings))
}

/// Runs a modes analysis in memory: the body's mode set, or (with a rotation) the normal
/// modes of the rotating structure, with the modal kinetic energy by region.
pub fn modes(c: &Compiled, analysis: usize) -> Result<ModesReport, Diagnostics> {
    let a = &c.program.analyses[analysis];
    let AnalysisKind::Modes(ma) = &a.kind else {
        return Err(
            one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a modes analysis", a.name)).at(a.span, "here")),
        );
    };
    let hm = &c.program.models[a.model];
    let body = &hm.bodies[ma.body];
    // The elaborator refuses a modes analysis of a rigid body, so this is a bug.
    let Some(flex) = body.flexible.as_ref() else {
        return Err(one(Diagnostic::error(Code::InternalError, format!("body `{}` of this modes analysis is not flexible", body.name))
            .at(a.span, "this analysis")
            .hint("this is a bug in mbdc; please report it with the model")));
    };
    report::report(&a.name, &hm.name, &body.name, flex, ma.count, ma.rotation.as_ref())
        .map_err(|msg| one(Diagnostic::error(Code::BadMesh, msg).at(a.span, "in this analysis").also(flex.mesh_span, "the mesh")))
}

/// The mode set of every flexible body of a program, for `mbdc modes` on a file without a
/// `modes` analysis: `(report name, report or why it cannot be made)`.
pub fn every_body(program: &hir::Program) -> Vec<(String, Result<ModesReport, String>)> {
    let mut out = Vec::new();
    for hm in &program.models {
        for b in &hm.bodies {
            let Some(flex) = &b.flexible else { continue };
            let name = format!("{}_modes", b.name);
            let r = report::report(&name, &hm.name, &b.name, flex, None, None);
            out.push((name, r));
        }
    }
    out
}
