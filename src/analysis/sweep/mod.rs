//! `sweep`: a `simulate` or `equilibrium` analysis run once per case of a design, in parallel
//! on one compiled model (parameters are symbolic: no case recompiles anything), each case's
//! row streamed to DIR/NAME.csv in case order; then DIR/NAME_envelope.csv and DIR/NAME.arrow.
//!
//! A case that fails (a diverging parameter value, a refused mass) is a row with its
//! diagnostic code in `status` and no results; the sweep goes on. A rerun skips the cases
//! already in the table. `--shard i/N` runs the i-th of N contiguous slices of the cases into
//! DIR/NAME.shard-i-of-N.csv, for cluster job arrays; `--slurm` writes and submits the Slurm
//! job array that runs the shards ([`slurm`], the script in `sweep::slurm`).

mod cluster;
mod eigen;
mod summary;

pub use cluster::{collect, slurm};

use super::compiled::{Built, Compiled, Needs};
use super::simulate::{self, Case};
use super::start::built;
use super::{cannot_write, one, registry, Analysis, Command, Outcome, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::fmt_f64;
use crate::post::report::SimReport;
use crate::sema::hir::{self, AnalysisKind, ReportFigure, SweepQuantity};
use crate::solve::dynamics::Equations;
use crate::solve::Trajectory;
use crate::sweep::plot as sweep_plot;
use crate::sweep::table::{self, Layout, Resume, OK};
use crate::timings::Timings;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The `sweep` kind.
pub struct Sweep;

/// How a sweep is run (`mbdc sweep --jobs N --shard i/N`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SweepOptions {
    /// Threads (default: every core).
    pub jobs: Option<usize>,
    /// `(i, n)`: run only the i-th (from 1) of n slices of the cases.
    pub shard: Option<(usize, usize)>,
    /// Run nothing: merge the shards' tables into the sweep's table (`--collect`).
    pub collect: bool,
}

/// The base analysis of a sweep, as an analysis of the sweep's model.
fn base_of(a: &hir::Analysis) -> Option<hir::Analysis> {
    let AnalysisKind::Sweep(s) = &a.kind else { return None };
    Some(hir::Analysis { name: a.name.clone(), span: a.span, model: a.model, kind: (*s.base_kind).clone() })
}

impl Analysis for Sweep {
    fn keyword(&self) -> &'static str {
        "sweep"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim, Command::Sweep]
    }

    fn needs(&self, a: &hir::Analysis) -> Needs {
        base_of(a).map_or(Needs::EQUATIONS, |b| registry::of(&b.kind).needs(&b))
    }

    fn index3(&self, a: &hir::Analysis) -> bool {
        base_of(a).is_some_and(|b| registry::of(&b.kind).index3(&b))
    }

    /// The base analysis is checked as itself; the cases are the run's.
    fn check(&self, _c: &Compiled, _analysis: usize) -> Vec<Diagnostic> {
        Vec::new()
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        run(c, analysis, opts).map(|o| Box::new(o) as Box<dyn Outcome>)
    }
}

/// What runs a case: a simulation on its model — or on each model variant of the swept
/// compile-time arguments, each built and compiled once — an equilibrium, or an eigenvalue
/// analysis (a linear model, a Campbell diagram, a mode set).
enum Runner {
    Simulate(Vec<SimRun>),
    Equilibrium,
    Eigen(eigen::EigenRun),
}

/// A simulation every case of one model variant runs.
struct SimRun {
    /// The base analysis on this variant's model (the base analysis itself without swept
    /// arguments).
    analysis: hir::Analysis,
    /// Its model built, when not the compiled one (boxed: it is large).
    built: Option<Box<Built>>,
    code: Equations,
    /// The swept parameters' indices in this variant's model.
    params: Vec<usize>,
    /// System columns recorded, and where each result's column is among them (none for
    /// a figure over every comfort axis).
    columns: Vec<usize>,
    at: Vec<Option<usize>>,
    /// The base simulation's report, over the signals the results read, when they read it.
    report: Option<hir::Report>,
    /// Seconds it took to build (lower, formulate, schedule, compile) the variant.
    build_s: f64,
}

impl SimRun {
    fn built<'c>(&'c self, c: &'c Compiled) -> Result<&'c Built, Diagnostics> {
        match &self.built {
            Some(b) => Ok(b),
            None => built(c, &self.analysis),
        }
    }
}

/// One result of a case: a number (NaN: not available, an empty cell) or a text (the ISO
/// 2631-1 comfort reaction).
#[derive(Clone, Debug, PartialEq)]
enum Cell {
    Number(f64),
    Text(String),
}

/// A case's results or the diagnostic it failed with.
type CaseResult = Result<Vec<Cell>, Diagnostic>;

/// The sweep's settings in the program.
fn sweep_of(c: &Compiled, analysis: usize) -> Result<(&hir::Analysis, &hir::Sweep), Diagnostics> {
    let a = &c.program.analyses[analysis];
    match &a.kind {
        AnalysisKind::Sweep(s) => Ok((a, s)),
        _ => Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a sweep", a.name)).at(a.span, "here"))),
    }
}

/// The slice of `n` cases shard `(i, of)` runs.
pub fn shard_range(n: usize, shard: Option<(usize, usize)>) -> std::ops::Range<usize> {
    match shard {
        None => 0..n,
        Some((i, of)) => (i - 1) * n / of..i * n / of,
    }
}

/// The name of a shard's table (without `.csv`).
pub fn shard_name(name: &str, shard: Option<(usize, usize)>) -> String {
    match shard {
        None => name.to_string(),
        Some((i, of)) => format!("{name}.shard-{i}-of-{of}"),
    }
}

/// The table's columns: case id, name, each swept parameter and result with its unit, status.
fn layout(c: &Compiled, a: &hir::Analysis, s: &hir::Sweep, b: Option<&Built>) -> Layout {
    let hm = &c.program.models[a.model];
    let mut header = vec!["case".to_string(), "name".to_string()];
    header.extend(s.params.iter().map(|&p| format!("{} [{}]", hm.params[p].name, hm.params[p].dim.si_unit())));
    header.extend(s.arguments.iter().map(|g| if g.unit.is_empty() { g.name.clone() } else { format!("{} [{}]", g.name, g.unit) }));
    let mut text = Vec::new();
    for r in &s.results {
        if r.quantity.is_text() {
            text.push(header.len());
            header.push(r.name.clone());
            continue;
        }
        let unit = match (r.quantity.own_unit(), r.quantity.column()) {
            (Some(u), _) => u.to_string(),
            (None, Some(c)) => {
                b.and_then(|b| b.system.columns.iter().find(|col| col.name == c)).map_or(String::new(), |col| col.unit.clone())
            }
            (None, None) => String::new(),
        };
        header.push(format!("{} [{unit}]", r.name));
    }
    header.push("status".to_string());
    Layout { header, params: s.params.len() + s.arguments.len(), results: s.results.len(), text }
}

/// The first cells of case `k`'s row: id, name and swept values.
fn row_prefix(s: &hir::Sweep, k: usize) -> Option<String> {
    let case = s.cases.get(k)?;
    let mut row = format!("{},{}", k + 1, case.name);
    for v in &case.values {
        row.push(',');
        row.push_str(&fmt_f64(*v));
    }
    row.push(',');
    Some(row)
}

/// Case `k`'s whole row.
fn row(s: &hir::Sweep, k: usize, r: &CaseResult) -> String {
    let mut line = row_prefix(s, k).unwrap_or_default();
    match r {
        Ok(values) => {
            for v in values {
                match v {
                    Cell::Number(v) if v.is_finite() => line.push_str(&fmt_f64(*v)),
                    Cell::Number(_) => {}
                    Cell::Text(t) => line.push_str(t),
                }
                line.push(',');
            }
            line.push_str(OK);
        }
        Err(d) => {
            line.push_str(&",".repeat(s.results.len()));
            line.push_str(d.code.as_str());
        }
    }
    line
}

/// The results of one simulated case from its trajectory (recorded columns `at`) and its
/// report (when the results read one).
fn results_of(s: &hir::Sweep, tr: &Trajectory, at: &[Option<usize>], report: Option<&SimReport>) -> Vec<Cell> {
    let n = tr.columns.len();
    let samples = tr.times.len();
    let col = |j: usize| (0..samples).map(move |i| tr.values[i * n + j]);
    let arg = |j: usize, better: fn(f64, f64) -> bool| {
        let mut best: Option<(f64, f64)> = None;
        for (i, v) in col(j).enumerate() {
            if best.is_none_or(|(b, _)| better(v, b)) {
                best = Some((v, tr.times[i]));
            }
        }
        best.unwrap_or((f64::NAN, f64::NAN))
    };
    s.results
        .iter()
        .zip(at)
        .map(|(r, &j)| {
            let j = j.unwrap_or(0);
            Cell::Number(match &r.quantity {
                SweepQuantity::Max(_) => arg(j, |v, b| v > b).0,
                SweepQuantity::Min(_) => arg(j, |v, b| v < b).0,
                SweepQuantity::TimeOfMax(_) => arg(j, |v, b| v > b).1,
                SweepQuantity::TimeOfMin(_) => arg(j, |v, b| v < b).1,
                SweepQuantity::Final(_) => col(j).next_back().unwrap_or(f64::NAN),
                SweepQuantity::At(_, t) => at_time(&tr.times, &col(j).collect::<Vec<_>>(), *t),
                SweepQuantity::Value(_) | SweepQuantity::Eigen(_) => f64::NAN,
                SweepQuantity::Report(f) => return report.map_or(Cell::Number(f64::NAN), |rep| figure(rep, f)),
            })
        })
        .collect()
}

/// A figure of a case's report, as `mbdc sim` writes it in `NAME_report.json`.
fn figure(r: &SimReport, f: &ReportFigure) -> Cell {
    let signal = |c: &str| r.signals.iter().find(|g| g.name == c);
    Cell::Number(match f {
        ReportFigure::Rms(c) => signal(c).map_or(f64::NAN, |g| g.peaks.rms),
        ReportFigure::Mean(c) => signal(c).map_or(f64::NAN, |g| g.peaks.mean),
        ReportFigure::BandRms(c, hz) => {
            signal(c).and_then(|g| g.bands.iter().find(|b| b.lower_hz <= *hz && *hz < b.upper_hz)).map_or(f64::NAN, |b| b.rms)
        }
        ReportFigure::Aw(axis, _) => r.comfort.iter().find(|x| x.axis == axis.to_string()).map_or(f64::NAN, |x| x.a_w),
        ReportFigure::VibrationTotal => r.vibration_total.unwrap_or(f64::NAN),
        ReportFigure::Comfort => return r.comfort_reaction.clone().map_or(Cell::Number(f64::NAN), Cell::Text),
    })
}

/// The part of a simulation's report a sweep's results read: the signals they name and every
/// comfort axis (a_v is over all of them); none when they read no figure.
fn report_for(s: &hir::Sweep, sim: &hir::Simulate) -> Option<hir::Report> {
    let r = sim.report.as_ref()?;
    let figures: Vec<&ReportFigure> =
        s.results.iter().filter_map(|x| if let SweepQuantity::Report(f) = &x.quantity { Some(f) } else { None }).collect();
    if figures.is_empty() {
        return None;
    }
    let mut signals: Vec<String> = Vec::new();
    for f in &figures {
        if let ReportFigure::Rms(c) | ReportFigure::Mean(c) | ReportFigure::BandRms(c, _) = f {
            if !signals.contains(c) {
                signals.push(c.clone());
            }
        }
    }
    Some(hir::Report { signals, plot: false, ..r.clone() })
}

/// Linear interpolation of samples `v` at times `times` to `t` (NaN outside them).
fn at_time(times: &[f64], v: &[f64], t: f64) -> f64 {
    let Some(k) = times.iter().position(|&x| x >= t) else { return f64::NAN };
    if times[k] == t {
        return v[k];
    }
    if k == 0 {
        return f64::NAN;
    }
    let w = (t - times[k - 1]) / (times[k] - times[k - 1]);
    v[k - 1] + w * (v[k] - v[k - 1])
}

impl Runner {
    /// Builds what every case shares: for a simulation its variant and compiled equations.
    fn new(c: &Compiled, s: &hir::Sweep, opts: &RunOptions) -> Result<Runner, Diagnostics> {
        let base = &c.program.analyses[s.base];
        if let Some(run) = eigen::EigenRun::new(c, s) {
            return Ok(Runner::Eigen(run));
        }
        if !matches!(base.kind, AnalysisKind::Simulate(_)) {
            return Ok(Runner::Equilibrium);
        }
        if s.variants.is_empty() {
            return Ok(Runner::Simulate(vec![SimRun::new(c, s, base.clone(), s.params.clone(), opts)?]));
        }
        let mut runs = Vec::new();
        for v in &s.variants {
            let a = hir::Analysis { name: base.name.clone(), span: base.span, model: v.model, kind: v.kind.clone() };
            runs.push(SimRun::new(c, s, a, v.params.clone(), opts)?);
        }
        Ok(Runner::Simulate(runs))
    }

    /// The first run's model (every variant has the same output columns and units); none
    /// for a mode set, which is not built into equations.
    fn model<'c>(&'c self, c: &'c Compiled, s: &hir::Sweep) -> Result<Option<&'c Built>, Diagnostics> {
        match self {
            Runner::Simulate(runs) if !runs.is_empty() => runs[0].built(c).map(Some),
            Runner::Eigen(eigen::EigenRun::Modes(_)) => Ok(None),
            _ => built(c, &c.program.analyses[s.base]).map(Some),
        }
    }
}

impl SimRun {
    /// Builds (when the compiled program has not) and compiles the model of `base` — the
    /// sweep's simulation, or that simulation on a variant of the model.
    fn new(c: &Compiled, s: &hir::Sweep, base: hir::Analysis, params: Vec<usize>, opts: &RunOptions) -> Result<SimRun, Diagnostics> {
        let AnalysisKind::Simulate(sim) = &base.kind else {
            return Err(one(Diagnostic::error(Code::InternalError, "a sweep's simulation is not a simulation").at(base.span, "here")));
        };
        let clock = std::time::Instant::now();
        let mut own = simulate::variant(c, &base, sim)?;
        if own.is_none() && c.model(base.model).is_none() {
            own = Some(super::compiled::build(&c.program, base.model, registry::of(&base.kind).needs(&base))?);
        }
        let b = match &own {
            Some(v) => v,
            None => built(c, &base)?,
        };
        let mut bar = super::progress::Steps::spinner(
            opts.progress && opts.backend != crate::backend::Backend::Interp,
            &format!("{}: compiling the equations", base.name),
        );
        let code = simulate::case_code(&base, sim, b, opts.backend)?;
        bar.finish();
        let build_s = clock.elapsed().as_secs_f64();
        let hm = &c.program.models[base.model];
        let mut columns = if s.histories { simulate::record_columns(b, hm, sim) } else { Vec::new() };
        let report = report_for(s, sim);
        let mut record = |name: &str, span| {
            let Some(k) = b.system.columns.iter().position(|col| col.name == name) else {
                return Err(one(Diagnostic::error(
                    Code::InternalError,
                    format!("a sweep's result reads `{name}`, no column of the model"),
                )
                .at(span, "here")));
            };
            Ok(columns.iter().position(|&x| x == k).unwrap_or_else(|| {
                columns.push(k);
                columns.len() - 1
            }))
        };
        let mut at = Vec::new();
        for r in &s.results {
            at.push(r.quantity.column().map(|c| record(c, r.span)).transpose()?);
        }
        if let Some(rep) = &report {
            for c in [&rep.comfort_x, &rep.comfort_y, &rep.comfort_z].into_iter().flatten() {
                record(c, rep.span)?;
            }
        }
        Ok(SimRun { analysis: base, built: own.map(Box::new), code, params, columns, at, report, build_s })
    }
}

impl Runner {
    /// Runs case `k`, writing its history under `histories` when asked; with the seconds
    /// its solver took (integration or equilibrium iterations) and the seconds of the rest
    /// of the case on its thread (set-up, results).
    fn case(&self, c: &Compiled, s: &hir::Sweep, k: usize, histories: Option<&Path>) -> (CaseResult, f64, f64) {
        let mut solve = 0.0;
        let clock = std::time::Instant::now();
        let r = self.case_inner(c, s, k, histories, &mut solve);
        (r, solve, (clock.elapsed().as_secs_f64() - solve).max(0.0))
    }

    fn case_inner(&self, c: &Compiled, s: &hir::Sweep, k: usize, histories: Option<&Path>, solve: &mut f64) -> CaseResult {
        let fixed: Vec<(usize, f64)> = s.params.iter().copied().zip(s.cases[k].values.iter().copied()).collect();
        let first = |ds: Diagnostics| {
            ds.list
                .into_iter()
                .find(Diagnostic::is_error)
                .unwrap_or_else(|| Diagnostic::error(Code::InternalError, "a case failed without a diagnostic"))
        };
        match self {
            Runner::Eigen(run) => {
                let clock = std::time::Instant::now();
                let r = run.case(c, s, k, &fixed).map_err(first);
                *solve = clock.elapsed().as_secs_f64();
                r
            }
            Runner::Equilibrium => {
                let report = super::equilibrium::equilibrium_with(c, s.base, &fixed).map_err(first)?;
                *solve = report.wall_time_s;
                Ok(s.results
                    .iter()
                    .map(|r| {
                        Cell::Number(
                            report.outputs.iter().find(|q| Some(q.name.as_str()) == r.quantity.column()).map_or(f64::NAN, |q| q.value),
                        )
                    })
                    .collect())
            }
            Runner::Simulate(runs) => {
                // The variant of the case's argument values (the one run without arguments).
                let np = s.params.len();
                let values = &s.cases[k].values[np..];
                let which = s.variants.iter().position(|v| v.values.iter().zip(values).all(|(a, b)| a.to_bits() == b.to_bits()));
                let Some(run) = runs.get(which.unwrap_or(0)) else {
                    return Err(Diagnostic::error(Code::InternalError, format!("case {} has no model variant", k + 1)));
                };
                let SimRun { code, columns, at, report, .. } = run;
                let fixed: Vec<(usize, f64)> = run.params.iter().copied().zip(s.cases[k].values.iter().copied()).collect();
                let b = run.built(c).map_err(first)?;
                let case = Case { code, fixed: &fixed, columns: columns.clone(), progress: false };
                let (tr, _, _, wall) = simulate::simulate_case(c, &run.analysis, b, &case).map_err(first)?;
                *solve = wall;
                if let Some(dir) = histories {
                    let text = crate::post::csv_text(&tr);
                    let path = dir.join(format!("case-{}.csv", k + 1));
                    let tmp = dir.join(format!(".case-{}.csv.tmp", k + 1));
                    std::fs::write(&tmp, text)
                        .and_then(|_| std::fs::rename(&tmp, &path))
                        .map_err(|e| Diagnostic::error(Code::OutputWriteFailed, format!("cannot write `{}`: {e}", path.display())))?;
                }
                if let Some(d) = tr.error {
                    return Err(d);
                }
                let report = match report {
                    Some(r) => Some(case_report(c, &run.analysis, r, &tr)?),
                    None => None,
                };
                Ok(results_of(s, &tr, at, report.as_ref()))
            }
        }
    }
}

/// The report of one case (`report` restricted to what the results read), computed as
/// `mbdc sim` computes it; E0617 when it cannot be made (too few samples in the window).
fn case_report(c: &Compiled, a: &hir::Analysis, r: &hir::Report, tr: &Trajectory) -> Result<SimReport, Diagnostic> {
    let hm = &c.program.models[a.model];
    // Display unit → SI for a column: the output's scale (SI × scale = shown), as for `mbdc sim`.
    let si = |col: &str| hm.outputs.iter().find(|o| o.columns().iter().any(|c| c == col)).map_or(1.0, |o| 1.0 / o.scale);
    crate::post::report::compute(&a.name, r, tr, si).map_err(|msg| {
        Diagnostic::error(Code::ReportUnavailable, format!("the report of `{}` cannot be made: {msg}", a.name)).at(r.span, "this report")
    })
}

/// A finished sweep: what it ran and wrote.
pub struct SweepOutcome {
    lines: Vec<String>,
    warnings: Vec<Diagnostic>,
    timings: Timings,
    /// Cases run now, failed among all in the table, and already in the table before.
    pub ran: usize,
    pub failed: usize,
    pub skipped: usize,
    pub files: Vec<PathBuf>,
}

impl Outcome for SweepOutcome {
    fn summary(&self) -> Vec<String> {
        self.lines.clone()
    }
    fn warnings(&self) -> &[Diagnostic] {
        &self.warnings
    }
    fn timings(&self) -> Timings {
        self.timings
    }
}

/// Failed cases reported one by one on the command line; the rest are counted.
const SHOWN_FAILURES: usize = 3;

/// Runs a sweep (or its shard) and writes its table, envelope and Arrow copy.
pub fn run(c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<SweepOutcome, Diagnostics> {
    if opts.sweep.collect {
        return collect(c, analysis, &opts.output);
    }
    let (a, s) = sweep_of(c, analysis)?;
    let dir = &opts.output;
    let shard = opts.sweep.shard;
    let name = shard_name(&a.name, shard);
    let names = [format!("{name}.csv"), format!("{name}_envelope.csv"), format!("{name}.arrow"), format!("{name}.json")];
    crate::post::files::preflight(dir, &names).map_err(|e| cannot_write(a, dir, e))?;
    let runner = Runner::new(c, s, opts)?;
    let b = runner.model(c, s)?;
    let layout = layout(c, a, s, b);
    let range = shard_range(s.cases.len(), shard);
    let path = dir.join(&names[0]);
    let (mut file, done) = table::open(&path, &layout, |k| row_prefix(s, range.start + k)).map_err(|e| match e {
        Resume::Io(e) => cannot_write(a, dir, e),
        Resume::Mismatch(why) => one(Diagnostic::error(
            Code::SweepTableMismatch,
            format!("`{}` is not a table of this sweep: {why}", path.display()),
        )
        .at(a.span, "this sweep")
        .note("a rerun continues the table it finds, case by case; this one was written by a different design or with different results")
        .hint("remove the file to start again, or write to another directory with `-o DIR`")),
    })?;
    let histories = s.histories.then(|| dir.join(&name));
    if let Some(h) = &histories {
        std::fs::create_dir_all(h).map_err(|e| cannot_write(a, h, e))?;
    }
    let todo: Vec<usize> = (range.start + done.min(range.len())..range.end).collect();
    let jobs = opts.sweep.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).clamp(1, todo.len().max(1));
    let clock = std::time::Instant::now();
    let mut warnings = Vec::new();
    let mut failed_now = 0;
    let mut solving = 0.0;
    let mut own: Vec<f64> = Vec::with_capacity(todo.len());
    let bar = progress(opts.progress, todo.len(), &a.name);
    let written = parallel(
        jobs,
        &todo,
        |k| runner.case(c, s, k, histories.as_deref()),
        |k, (r, seconds, rest)| {
            solving += seconds;
            own.push(*rest);
            if let Err(d) = r {
                failed_now += 1;
                if failed_now <= SHOWN_FAILURES {
                    warnings.push(failed_case(a, s, k, d));
                }
            }
            bar.inc(1);
            table::append(&mut file, &row(s, k, r))
        },
    );
    bar.finish_and_clear();
    written.map_err(|e| cannot_write(a, dir, e))?;
    drop(file);
    let solve = crate::timings::since(clock);
    let wall = clock.elapsed().as_secs_f64();
    let clock = std::time::Instant::now();
    let rows = table::read(&path, &layout).map_err(|e| cannot_write(a, dir, e))?;
    let failed = rows.rows.iter().filter(|r| r.last().is_some_and(|st| st != OK)).count();
    let mut files = vec![path.clone()];
    if shard.is_none() {
        let json = summary::json(c, a, s, &rows, &runner.builds(c, s));
        files.extend(finish(dir, &name, &rows, &plots(c, a, s), &json).map_err(|e| cannot_write(a, dir, e))?);
    }
    if failed_now > SHOWN_FAILURES {
        warnings.push(
            Diagnostic::warning(Code::SweepCaseFailed, format!("{} more cases failed", failed_now - SHOWN_FAILURES))
                .note("their diagnostic codes are in the table's `status` column"),
        );
    }
    let rate = if wall > 0.0 { todo.len() as f64 / wall } else { 0.0 };
    let what = format!(
        "{name}: {} cases, {} run in {wall:.2} s ({rate:.1} cases/s on {jobs} thread{}), {} already in the table, {failed} failed",
        range.len(),
        todo.len(),
        if jobs == 1 { "" } else { "s" },
        range.len() - todo.len(),
    );
    let timings = Timings { solve, write: crate::timings::since(clock), ..Default::default() };
    let mut lines = vec![super::files_line(what, &files)];
    if !s.variants.is_empty() {
        let builds = runner.builds(c, s);
        let each: Vec<String> = builds
            .iter()
            .map(|b| match b.build_s {
                Some(t) => format!("{} ({} cases, built in {t:.2} s)", b.model, b.cases),
                None => format!("{} ({} cases)", b.model, b.cases),
            })
            .collect();
        let what = if matches!(runner, Runner::Eigen(_)) { "builds of the mode set" } else { "builds of the model" };
        lines.push(format!("    {} {what}, one per distinct value of its swept arguments: {}", builds.len(), each.join(", ")));
    }
    if !todo.is_empty() {
        let n = todo.len() as f64;
        let besides = (wall * jobs as f64 - solving).max(0.0) / n;
        // The median of a case's own set-up and results: the mean above also holds the time a
        // thread waits or is descheduled, which a loaded machine makes large and erratic.
        own.sort_by(f64::total_cmp);
        let median = own.get(own.len() / 2).copied().unwrap_or(0.0);
        lines.push(format!(
            "    per case: {:.3} ms solving, {:.3} ms besides (set-up, results, the row) per thread; a case's own set-up and results {:.3} ms (median)",
            1e3 * solving / n,
            1e3 * besides,
            1e3 * median
        ));
    }
    Ok(SweepOutcome { lines, warnings, timings, ran: todo.len(), failed, skipped: range.len() - todo.len(), files })
}

/// The envelope, the Arrow copy and the plots of a complete table, installed together.
fn finish(dir: &Path, name: &str, rows: &table::Rows, plots: &Plots, json: &str) -> std::io::Result<Vec<PathBuf>> {
    let mut batch = crate::post::files::Batch::new(dir)?;
    finish_into(&mut batch, dir, name, rows, plots, json)?;
    batch.commit()
}

/// What a sweep's plots need besides its table: the swept parameters with their SI units and
/// the cases' values (none without `plot = true`), whether the design is a grid, and for a
/// sweep of a Campbell diagram its speed axis.
struct Plots {
    params: Vec<sweep_plot::Quantity>,
    cases: Vec<Vec<f64>>,
    grid: bool,
    speeds: Option<SpeedAxis>,
}

/// The speeds of a swept Campbell diagram, and the results given at every speed (`f1 =
/// frequency(1)`: the columns `f1@0rpm`, `f1@5rpm`, …), each drawn over the speeds.
struct SpeedAxis {
    axis: sweep_plot::Quantity,
    /// In the diagram's display unit.
    values: Vec<f64>,
    /// Per result written without a speed: its name and its columns' results (indices into
    /// `Sweep::results`) in speed order.
    groups: Vec<(String, Vec<usize>)>,
}

fn plots(c: &Compiled, a: &hir::Analysis, s: &hir::Sweep) -> Plots {
    let hm = &c.program.models[a.model];
    if !s.plot {
        return Plots { params: Vec::new(), cases: Vec::new(), grid: false, speeds: None };
    }
    let mut params: Vec<sweep_plot::Quantity> =
        s.params.iter().map(|&p| sweep_plot::Quantity { name: hm.params[p].name.clone(), unit: hm.params[p].dim.si_unit() }).collect();
    params.extend(s.arguments.iter().map(|g| sweep_plot::Quantity { name: g.name.clone(), unit: g.unit.clone() }));
    let speeds = match &*s.base_kind {
        AnalysisKind::Campbell(ca) => {
            let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
            // A result given at every speed is named `NAME@SPEED` (a name has no `@`).
            for (i, r) in s.results.iter().enumerate() {
                let Some((group, _)) = r.name.split_once('@') else { continue };
                match groups.iter_mut().find(|(g, _)| g == group) {
                    Some((_, members)) => members.push(i),
                    None => groups.push((group.to_string(), vec![i])),
                }
            }
            let (unit, factor) = &ca.speed_unit;
            let values = ca.speeds.iter().map(|&n| c.program.dag.as_const(n).unwrap_or(f64::NAN) * factor).collect();
            Some(SpeedAxis { axis: sweep_plot::Quantity { name: ca.param_name.clone(), unit: unit.clone() }, values, groups })
        }
        _ => None,
    };
    Plots { params, cases: s.cases.iter().map(|k| k.values.clone()).collect(), grid: s.design == "grid", speeds }
}

/// Stages the envelope, the Arrow copy of a table and, with `plot = true`, each numeric
/// result's plot `DIR/NAME_RESULT.svg`/`.png` in `batch`; their paths.
fn finish_into(
    batch: &mut crate::post::files::Batch,
    dir: &Path,
    name: &str,
    rows: &table::Rows,
    plots: &Plots,
    json: &str,
) -> std::io::Result<Vec<PathBuf>> {
    let envelope = batch.write(&dir.join(format!("{name}_envelope.csv")), rows.envelope_csv().as_bytes())?;
    let ipc = rows.arrow_ipc().map_err(std::io::Error::other)?;
    let arrow = batch.write(&dir.join(format!("{name}.arrow")), &ipc)?;
    let record = batch.write(&dir.join(format!("{name}.json")), json.as_bytes())?;
    let mut files = vec![envelope, arrow, record];
    if plots.params.is_empty() {
        return Ok(files);
    }
    let layout = &rows.layout;
    let first = 2 + layout.params;
    let status = layout.header.len() - 1;
    // The header cell `name [unit]` of column k, and its values over the cases (NaN where a
    // case failed or gave none); rows are in case order from the first case (a whole table).
    let column = |k: usize| {
        let cell = &layout.header[k];
        let (result, unit) = cell.split_once(" [").map_or((cell.as_str(), ""), |(n, u)| (n, u.trim_end_matches(']')));
        let values: Vec<f64> =
            rows.rows.iter().map(|r| if r[status] == OK { r[k].parse().unwrap_or(f64::NAN) } else { f64::NAN }).collect();
        (sweep_plot::Quantity { name: result.to_string(), unit: unit.to_string() }, values)
    };
    let over_speed: Vec<usize> =
        plots.speeds.iter().flat_map(|sp| sp.groups.iter().flat_map(|(_, m)| m.iter().map(|i| first + i))).collect();
    for k in (first..first + layout.results).filter(|k| !layout.text.contains(k) && !over_speed.contains(k)) {
        let (q, values) = column(k);
        let cases = &plots.cases[..values.len().min(plots.cases.len())];
        let chart = sweep_plot::chart(name, &plots.params, &q, cases, &values, plots.grid);
        files.extend(chart.write(batch, &dir.join(format!("{name}_{}", q.name)))?);
    }
    // A Campbell figure given at every speed: over the speeds, one curve per case.
    if let Some(sp) = &plots.speeds {
        for (group, members) in &sp.groups {
            let columns: Vec<(sweep_plot::Quantity, Vec<f64>)> = members.iter().map(|i| column(first + i)).collect();
            let Some((q, _)) = columns.first() else { continue };
            let result = sweep_plot::Quantity { name: group.clone(), unit: q.unit.clone() };
            let per_case: Vec<Vec<f64>> = (0..rows.rows.len()).map(|case| columns.iter().map(|(_, v)| v[case]).collect()).collect();
            let cases = &plots.cases[..per_case.len().min(plots.cases.len())];
            let chart = sweep_plot::over_speeds(name, &plots.params, cases, &sp.axis, &sp.values, &result, &per_case);
            files.extend(chart.write(batch, &dir.join(format!("{name}_{group}")))?);
        }
    }
    Ok(files)
}

/// W0705 for a case that failed (its row holds the code).
fn failed_case(a: &hir::Analysis, s: &hir::Sweep, k: usize, d: &Diagnostic) -> Diagnostic {
    let case = &s.cases[k];
    let values: Vec<String> = case.values.iter().map(|v| fmt_f64(*v)).collect();
    Diagnostic::warning(Code::SweepCaseFailed, format!("case {} (`{}`) failed with {}: {}", k + 1, case.name, d.code.as_str(), d.message))
        .at(a.span, "in this sweep")
        .note(format!("swept values (SI): {}", values.join(", ")))
        .note("the case's row holds the code in `status`; the other cases ran")
}

/// A progress bar on stderr (drawn only on a terminal) with cases per second and the time left.
fn progress(show: bool, n: usize, name: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::with_draw_target(Some(n as u64), indicatif::ProgressDrawTarget::stderr());
    if let Ok(style) = indicatif::ProgressStyle::with_template("{prefix}: [{bar:30}] {pos}/{len} cases, {per_sec}, ETA {eta}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(name.to_string());
    bar
}

/// Runs `case` for every index of `todo` on `jobs` rayon threads, each taking the next case
/// in order, and hands the results to `done` in `todo`'s order (reordered as they arrive), on
/// the calling thread. The first error of `done` stops the workers and is returned.
fn parallel<R: Send>(
    jobs: usize,
    todo: &[usize],
    case: impl Fn(usize) -> R + Sync,
    mut done: impl FnMut(usize, &R) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, R)>();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).stack_size(WORKER_STACK).build().map_err(std::io::Error::other)?;
    std::thread::scope(|scope| {
        let (next, stop, case) = (&next, &stop, &case);
        scope.spawn(move || {
            pool.scope(|ps| {
                for _ in 0..jobs {
                    let tx = tx.clone();
                    ps.spawn(move |_| loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= todo.len() || stop.load(Ordering::Relaxed) {
                            break;
                        }
                        if tx.send((i, case(todo[i]))).is_err() {
                            break;
                        }
                    });
                }
            });
            drop(tx);
        });
        let mut pending = std::collections::BTreeMap::new();
        let mut want = 0;
        for (i, r) in rx {
            pending.insert(i, r);
            while let Some(r) = pending.remove(&want) {
                if let Err(e) = done(todo[want], &r) {
                    stop.store(true, Ordering::Relaxed);
                    return Err(e);
                }
                want += 1;
            }
        }
        Ok(())
    })
}

/// The stack of a worker thread: the solvers' deepest calls need far less than the compiler's
/// passes (which run on the main thread).
const WORKER_STACK: usize = 16 << 20;
