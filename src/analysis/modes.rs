//! `modes`: natural frequencies and mode shapes of a flexible body (optionally spinning),
//! with the modal kinetic energy by region; results in NAME.json, NAME_shapes.csv and the
//! shape plots NAME_shapes.svg and NAME_shapes.png.

use super::compiled::{Compiled, Needs};
use super::{one, written, Analysis, Command, Outcome, RunOptions, Written};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::mode_plot;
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
        // The mesh's lines for the shape plots (a modes analysis is always of a flexible body).
        let edges = match &a.kind {
            AnalysisKind::Modes(ma) => c.program.models[a.model].bodies[ma.body].flexible.as_ref().map(|f| mode_plot::edges(&f.mesh)),
            _ => None,
        };
        written(a, &opts.output, || modes(c, analysis), summary, report::table, |dir, r| files(dir, r, edges.as_deref()))
    }
}

/// What a modes report holds, for its summary line.
fn summary(r: &ModesReport) -> String {
    format!("{}: {} modes", r.analysis, r.modes.len())
}

/// Writes a modes report's JSON and mode-shape CSV under `dir`, and the shape plots drawn
/// along `edges` (the mesh's lines; without them, the nodes in order when they make a line).
fn files(dir: &Path, r: &ModesReport, edges: Option<&[(usize, usize)]>) -> std::io::Result<Vec<PathBuf>> {
    let (json, csv) = report::write(dir, r)?;
    let chain;
    let edges = match edges {
        Some(e) => e,
        None => {
            chain = mode_plot::chain(&r.node_positions);
            &chain
        }
    };
    let mut out = vec![json, csv];
    out.extend(mode_plot::write(dir, r, edges)?);
    Ok(out)
}

/// Writes a modes report under `dir` (for the mode sets of `mbdc modes` without analyses).
pub fn write(r: ModesReport, dir: &Path) -> std::io::Result<Written<ModesReport>> {
    let start = std::time::Instant::now();
    let files = files(dir, &r, None)?;
    let timings = crate::timings::Timings { write: crate::timings::since(start), ..Default::default() };
    let what = summary(&r);
    Ok(Written::new(r, files, what, report::table, timings))
}

/// Runs a modes analysis in memory: the body's mode set, or (with a rotation) the normal
/// modes of the rotating structure, with the modal kinetic energy by region.
pub fn modes(c: &Compiled, analysis: usize) -> Result<ModesReport, Diagnostics> {
    modes_of(c, &c.program.analyses[analysis])
}

/// [`modes`] of an analysis of the program, or of a sweep's modes analysis on a model
/// variant of its swept arguments.
pub(super) fn modes_of(c: &Compiled, a: &hir::Analysis) -> Result<ModesReport, Diagnostics> {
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

/// The consistent units of a deck from the command line: three unit names, of length, mass
/// and time (`m,kg,s`, `mm,t,s`).
pub fn parse_units(s: &str) -> Result<crate::fem::nastran::Units, String> {
    use crate::sema::units::{lookup, Dim};
    let names: Vec<&str> = s.split(',').map(str::trim).collect();
    let [l, m, t] = names.as_slice() else {
        return Err(format!("`--units {s}` needs three units, of length, mass and time: e.g. `m,kg,s` or `mm,t,s`"));
    };
    let mut out = [0.0; 3];
    for (k, (name, dim, what)) in [(l, Dim::LENGTH, "length"), (m, Dim::MASS, "mass"), (t, Dim::TIME, "time")].into_iter().enumerate() {
        match lookup(name) {
            Some(u) if u.dim == dim => out[k] = u.factor,
            Some(_) => return Err(format!("`{name}` in `--units` is not a unit of {what}")),
            None => return Err(format!("`{name}` in `--units` is not a unit")),
        }
    }
    Ok(crate::fem::nastran::Units { length: out[0], mass: out[1], time: out[2] })
}

/// `mbdc modes DECK.bdf --units …`: the modes of a bulk-data deck by itself, held by its
/// SPCs (free-free without any), reported as a modes analysis named after the file. The
/// source map holds the deck's files for the diagnostics; warnings come with the report.
#[allow(clippy::type_complexity)]
pub fn deck(
    path: &Path,
    units: &crate::fem::nastran::Units,
    count: usize,
    spc: Option<u32>,
) -> (crate::source::SourceMap, Result<(ModesReport, Vec<Diagnostic>), Vec<Diagnostic>>) {
    use crate::fem::{modal, nastran};
    use crate::sema::nastran as import;
    let mut sources = crate::source::SourceMap::new();
    let (files, bulk) = import::read_with_files(path);
    let ids = import::register(&mut sources, &files);
    // Problems of the deck as a whole are shown at its start.
    let call = crate::source::Span::new(ids.first().copied().unwrap_or(crate::source::FileId(0)), 0, 0);
    let errors = |e: Vec<nastran::NastranError>| e.iter().map(|e| import::diagnostic(e, &ids, None)).collect::<Vec<_>>();
    let bulk = match bulk {
        Ok(b) => b,
        Err(e) => return (sources, Err(errors(e))),
    };
    let warnings: Vec<Diagnostic> = import::unsupported_warning(&bulk.unsupported, call).into_iter().collect();
    let mesh = match nastran::to_mesh(&bulk, units, spc) {
        Ok(m) => m,
        Err(e) => return (sources, Err(errors(e))),
    };
    if let Err(d) = import::shell_check(&mesh) {
        return (sources, Err(vec![d.at(call, "in this deck")]));
    }
    let spec = modal::ModalSpec { count: Some(count), cutoff: None, clamped: vec![], interface: vec![], pinned: vec![] };
    let name = path.file_stem().map_or("deck".to_string(), |s| s.to_string_lossy().into_owned());
    match modal::reduce(&mesh, &spec) {
        Ok(basis) => {
            let r = report::of_basis(&name, &name, &name, &mesh, &spec, basis, None, None);
            (sources, Ok((r, warnings)))
        }
        Err(e) => {
            let (d, label) = crate::sema::flexible::modal_error(&mesh, e);
            (sources, Err(vec![d.at(call, label)]))
        }
    }
}
