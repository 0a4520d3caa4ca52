//! `simulate`: time integration of the equations of motion from a start state, recorded
//! outputs, the run's summary and its `report { … }`; results in NAME.csv and NAME.json.

use super::compiled::{Built, Compiled, Needs};
use super::start::{self, built, initial_check, prepare_with, Prepared};
use super::{cannot_write, one, Analysis, Command, Outcome, RunOptions};
use crate::backend::jit::JitError;
use crate::backend::Backend;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::kinds::Method;
use crate::post::{self, EnergySummary, SolverSummary, Summary};
use crate::sema::hir::{self, AnalysisKind};
use crate::solve::dynamics::{Dynamics, Equations};
use crate::solve::{rk, RunSpec, StepControl, Trajectory};
use crate::timings::Timings;
use std::path::PathBuf;

/// The `simulate` kind.
pub struct Simulate;

impl Analysis for Simulate {
    fn keyword(&self) -> &'static str {
        "simulate"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim]
    }

    fn needs(&self, a: &hir::Analysis) -> Needs {
        let AnalysisKind::Simulate(sim) = &a.kind else { return Needs::EQUATIONS };
        Needs { residual: sim.solver.method.is_implicit() || sim.start == hir::Start::Equilibrium, ..Needs::EQUATIONS }
    }

    fn index3(&self, a: &hir::Analysis) -> bool {
        matches!(&a.kind, AnalysisKind::Simulate(sim) if sim.solver.method.is_implicit())
    }

    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic> {
        let a = &c.program.analyses[analysis];
        let (AnalysisKind::Simulate(sim), Some(b)) = (&a.kind, c.model(a.model)) else { return Vec::new() };
        let mut found: Vec<Diagnostic> =
            large_output(a, sim, record_columns(b, &c.program.models[a.model], sim).len()).into_iter().collect();
        if sim.solver.method.is_implicit() {
            if let Some(d) = crate::solve::gen_alpha::unsupported(&b.system, &b.model, sim.solver.method.name()) {
                found.push(d.also(a.span, "in this analysis"));
                return found;
            }
        }
        // The measurements the events read are built with the model at the run: their
        // problems are the check's.
        if !sim.event_outputs.is_empty() {
            if let Some(Err(d)) = run_variant(&c.program, a, sim).map(|p2| super::compiled::build(&p2, a.model, self.needs(a))) {
                found.extend(d.list.into_iter().map(|d| d.also(a.span, "in this analysis")));
                return found;
            }
        }
        if sim.start == hir::Start::Equilibrium {
            let hm = &c.program.models[a.model];
            if let Err(d) = start::solve_equilibrium(
                &c.program,
                hm,
                b,
                start::RunStart { sets: &sim.sets, initial: &sim.initial, fixed: &[], turning: &sim.turning },
                &Default::default(),
            ) {
                found.extend(d.list.into_iter().map(|d| d.also(a.span, "in this analysis")));
            }
        }
        found
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        run_and_write(c, analysis, opts).map(|o| Box::new(o) as Box<dyn Outcome>)
    }
}

/// A finished simulation and the files it wrote.
pub struct SimOutcome {
    pub trajectory: Trajectory,
    pub summary: Summary,
    pub csv: PathBuf,
    pub json: PathBuf,
    /// `NAME_events.csv`, for a run with events.
    pub events_csv: Option<PathBuf>,
    /// The `report { … }` of the analysis and the files it wrote.
    pub report: Option<(crate::post::report::SimReport, Vec<PathBuf>)>,
    /// Why the `report { … }` could not be made (the run's own results are written).
    pub report_error: Option<Diagnostic>,
    /// Seconds by stage, the writing included.
    pub timings: Timings,
}

impl Outcome for SimOutcome {
    fn table(&self) -> String {
        self.report.as_ref().map(|(r, _)| post::report::table(r)).unwrap_or_default()
    }

    fn summary(&self) -> Vec<String> {
        let sm = &self.summary;
        let tr = &self.trajectory;
        let mut lines = vec![format!(
            "{}: {} to t = {} s in {:.3} s ({} steps, {} rejected, {} evaluations, {} backend) -> {}",
            sm.analysis,
            if tr.error.is_some() {
                "stopped early, partial results".to_string()
            } else if let Some(f) = &tr.stopped_by {
                format!("stopped by event `{}` at t = {:.9} s, simulated", f.event, f.time)
            } else {
                "simulated".to_string()
            },
            sm.t_end,
            sm.wall_time_s,
            sm.steps,
            sm.rejected_steps,
            sm.function_evaluations,
            sm.backend,
            self.csv.display()
        )];
        if let Some(e) = &sm.energy {
            lines.push(format!("    energy: {}", post::energy_line(e)));
        }
        if !tr.event_counts.is_empty() {
            let counts: Vec<String> = tr.event_counts.iter().map(|(n, c)| format!("`{n}` {c}×")).collect();
            let file = self.events_csv.as_ref().map(|f| format!(" -> {}", f.display())).unwrap_or_default();
            lines.push(format!("    events: {}{file}", counts.join(", ")));
        }
        let impacts = &tr.stats.impacts;
        if !impacts.is_empty() {
            let first: Vec<String> =
                impacts.iter().take(4).map(|i| format!("{} at t = {:.9} s (impulse {:.4e})", i.element, i.time, i.impulse)).collect();
            lines.push(format!("    impacts: {}: {}{}", impacts.len(), first.join(", "), if impacts.len() > 4 { ", …" } else { "" }));
        }
        if let Some((_, files)) = &self.report {
            lines.push(super::files_line(format!("{}: report", sm.analysis), files));
        }
        if let Some(c) = &sm.constraints {
            lines.push(format!(
                "    constraints: {} rows ({} redundant), largest drift {:.1e} (position) {:.1e} (velocity) before projection, {} projections",
                c.rows,
                c.redundant.len(),
                c.max_position_drift,
                c.max_velocity_drift,
                c.projections
            ));
        }
        lines
    }

    fn warnings(&self) -> &[Diagnostic] {
        &self.trajectory.warnings
    }

    fn error(&self) -> Option<&Diagnostic> {
        self.trajectory.error.as_ref().or(self.report_error.as_ref())
    }

    fn timings(&self) -> Timings {
        // The run's own stages; the file's are printed once for all its analyses.
        Timings { compile: self.timings.compile, solve: self.timings.solve, write: self.timings.write, ..Default::default() }
    }
}

/// The simulation settings of an analysis.
fn simulation(c: &Compiled, analysis: usize) -> Result<(&hir::Analysis, &hir::Simulate), Diagnostics> {
    let a = &c.program.analyses[analysis];
    match &a.kind {
        AnalysisKind::Simulate(sim) => Ok((a, sim)),
        _ => Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a simulation", a.name)).at(a.span, "here"))),
    }
}

/// The report of a simulation's trajectory (`report { … }`), in memory.
pub fn sim_report(c: &Compiled, analysis: usize, tr: &Trajectory) -> Result<Option<crate::post::report::SimReport>, Diagnostics> {
    let (a, sim) = simulation(c, analysis)?;
    let Some(r) = &sim.report else { return Ok(None) };
    let hm = &c.program.models[a.model];
    // Display unit → SI for a column: the output's scale (SI × scale = shown).
    let si = |col: &str| hm.outputs.iter().find(|o| o.columns().iter().any(|c| c == col)).map_or(1.0, |o| 1.0 / o.scale);
    crate::post::report::compute(&a.name, r, tr, si).map(Some).map_err(|msg| {
        one(Diagnostic::error(Code::ReportUnavailable, format!("the report of `{}` cannot be made: {msg}", a.name))
            .at(r.span, "this report")
            .hint("record often enough and long enough: the window after `from` needs samples for several Welch segments"))
    })
}

/// E0702 (or E0703 for a refused cache) when the compiled back end cannot start.
pub(crate) fn jit_diagnostic(a: &hir::Analysis, e: JitError) -> Diagnostics {
    let hint = match &e {
        JitError::RustcMissing(_) => {
            "install a Rust toolchain (rustc on PATH, or its path in $RUSTC), or run with `--backend interp`".to_string()
        }
        JitError::Io(_) => {
            "the cache directory is not writable: set MBDC_CACHE_DIR to a writable directory, or run with `--backend interp`".to_string()
        }
        JitError::CompileFailed(_) | JitError::LoadFailed(_) => {
            "this is a bug in mbdc's code generator: please report it with the model; `--backend interp` runs the same equations"
                .to_string()
        }
        JitError::CacheRefused { path, problem } => problem.hint(path),
        JitError::Unsupported(_) => {
            "run with `--backend rustc` (needs a Rust toolchain, which knows more processors) or `--backend interp`".to_string()
        }
        JitError::Codegen(_) => {
            "this is a bug in mbdc's Cranelift translation: please report it with the model; `--backend rustc` or `--backend interp` runs the same equations"
                .to_string()
        }
    };
    // A refused cache is not a failure of the back end but a decision not to trust it.
    let (code, message) = match &e {
        JitError::CacheRefused { .. } => (Code::JitCacheRefused, e.to_string()),
        _ => (Code::JitFailed, format!("the compiled back end is unavailable: {e}")),
    };
    one(Diagnostic::error(code, message).at(a.span, "in this analysis").hint(hint))
}

/// The start of an `start = equilibrium` run: the steady state (at rest, but for driven
/// joints turning at their rate and the `turning` joints at their start rate), with the
/// drives' velocities assembled at t = 0. With `steady` (`start = steady(…)`) the turning
/// joints' speeds and the controller states are solved for as well (`analysis::steady`).
pub(crate) fn equilibrium_start(dy: &mut Dynamics, b: &Built, y0: &mut [f64], turning: &[usize], steady: bool) -> Result<(), Diagnostics> {
    let (nq, nu) = (b.system.nq, b.system.nu);
    let (u, held) = if steady {
        let found = super::steady::trim(dy, b, y0, turning, &Default::default()).map_err(one)?;
        y0.copy_from_slice(&found.y);
        start::steady_speeds(b, y0, turning)
    } else {
        start::steady_speeds(b, y0, turning)
    };
    let eq = crate::solve::equilibrium::solve_turning(dy, &b.system, &b.model, &y0[..nq], &u, &held, &Default::default()).map_err(one)?;
    y0[..nq].copy_from_slice(&eq.q);
    y0[nq..nq + nu].copy_from_slice(&u);
    if !b.system.constraints.is_empty() {
        // The rest state satisfies the loops; the assembly gives the drives' velocities and
        // keeps the turning joints' rates.
        let given: Vec<bool> = (0..nu).map(|i| held.contains(&i)).collect();
        crate::solve::constrained::assemble(dy, &b.system, &b.model, y0, &vec![true; nq], &given).map_err(one)?;
    }
    Ok(())
}

/// The integrator of a simulation: explicit Runge–Kutta settings, or an implicit method; both
/// on the same step control.
pub(crate) fn integrator(sim: &hir::Simulate) -> (rk::Settings, Option<crate::solve::Implicit>) {
    let sv = &sim.solver;
    let control = StepControl {
        rtol: sv.rtol,
        atol: sv.atol,
        t_end: sim.duration,
        max_step: sv.max_step.unwrap_or(sim.duration),
        first_step: sv.first_step,
        max_steps: sv.max_steps,
    };
    let implicit = match sv.method {
        Method::Bdf => Some(crate::solve::Implicit::Bdf(crate::solve::bdf::Settings { step: sv.step, control })),
        m if m.is_implicit() => {
            Some(crate::solve::Implicit::GenAlpha(crate::solve::gen_alpha::Settings { rho_inf: sv.rho_inf, step: sv.step, control }))
        }
        _ => None,
    };
    (rk::Settings { method: sv.method, control }, implicit)
}

/// Runs one simulation in memory. `Err` holds the diagnostics of a run that could not start;
/// a run that stopped early returns `Ok` with a partial trajectory and its diagnostic in
/// `trajectory.error`.
pub fn simulate(c: &Compiled, analysis: usize, backend: Backend) -> Result<(Trajectory, Summary), Diagnostics> {
    simulate_with(c, analysis, backend, false)
}

/// [`simulate`], with progress bars on a terminal when `progress`.
fn simulate_with(c: &Compiled, analysis: usize, backend: Backend, progress: bool) -> Result<(Trajectory, Summary), Diagnostics> {
    let (a, sim) = simulation(c, analysis)?;
    let hm = &c.program.models[a.model];
    let variant = variant(c, a, sim)?;
    let b = match &variant {
        Some(v) => v,
        None => built(c, a)?,
    };
    let clock = std::time::Instant::now();
    let mut bar = super::progress::Steps::spinner(progress && backend != Backend::Interp, &format!("{}: compiling the equations", a.name));
    let code = case_code(a, sim, b, backend)?;
    bar.finish();
    let compile = crate::timings::since(clock);
    let case = Case { code: &code, fixed: &[], columns: record_columns(b, hm, sim), progress };
    let (tr, pr, dy, wall) = simulate_case(c, a, b, &case)?;
    let mut summary = summary(c, a, sim, b, &pr, &dy, &tr, wall, backend);
    summary.timings = Timings { compile, solve: wall, ..c.timings };
    Ok((tr, summary))
}

/// Runs simulation `analysis` on its model built anew by `build` (from the program the
/// simulation runs: its ground speed and events applied, with its needs), recording only the
/// system's columns from `first_column` on: what a caller appends to the model's columns
/// (`compiled::build_with_columns`, the 3-D viewer's poses). Returns the built model, the
/// trajectory (partial when the run stopped early, as for [`simulate`]) and the parameter
/// values of the run.
pub fn simulate_extra_columns(
    c: &Compiled,
    analysis: usize,
    backend: Backend,
    progress: bool,
    build: impl FnOnce(&hir::Program, usize, Needs) -> Result<(Built, usize), Diagnostics>,
) -> Result<(Built, Trajectory, Vec<f64>), Diagnostics> {
    let (a, sim) = simulation(c, analysis)?;
    let variant = run_variant(&c.program, a, sim);
    let (b, first_column) = build(variant.as_ref().unwrap_or(&c.program), a.model, Simulate.needs(a))?;
    let mut bar = super::progress::Steps::spinner(progress && backend != Backend::Interp, &format!("{}: compiling the equations", a.name));
    let code = case_code(a, sim, &b, backend)?;
    bar.finish();
    let case = Case { code: &code, fixed: &[], columns: (first_column..b.system.columns.len()).collect(), progress };
    let (tr, pr, _, _) = simulate_case(c, a, &b, &case)?;
    Ok((b, tr, pr.p))
}

/// The model a simulation runs when it is not the compiled one (see [`run_variant`]), built.
pub(crate) fn variant(c: &Compiled, a: &hir::Analysis, sim: &hir::Simulate) -> Result<Option<Built>, Diagnostics> {
    run_variant(&c.program, a, sim).map(|p2| super::compiled::build(&p2, a.model, Simulate.needs(a))).transpose()
}

/// The compiled equations every run of a simulation evaluates (checked to suit its integrator).
pub(crate) fn case_code(a: &hir::Analysis, sim: &hir::Simulate, b: &Built, backend: Backend) -> Result<Equations, Diagnostics> {
    if sim.solver.method.is_implicit() {
        if let Some(d) = crate::solve::gen_alpha::unsupported(&b.system, &b.model, sim.solver.method.name()) {
            return Err(one(d.also(a.span, "in this analysis")));
        }
    }
    let tapes = if Simulate.needs(a).residual { start::residual_tapes(b)? } else { &b.tapes };
    Equations::compile(tapes, backend, &b.model.name).map_err(|e| jit_diagnostic(a, e))
}

/// One run of a simulation: its compiled equations, parameters fixed to numbers (a sweep's
/// case; none for the analysis itself), the result columns to record.
pub(super) struct Case<'a> {
    pub code: &'a Equations,
    pub fixed: &'a [(usize, f64)],
    pub columns: Vec<usize>,
    pub progress: bool,
}

/// Runs one case of simulation `a` on `b` (its model, or the variant it runs): the
/// trajectory, the prepared start, the evaluator and the seconds integrating. `a` is an
/// analysis of the program, or a sweep's base analysis on a model variant of the sweep.
pub(super) fn simulate_case(
    c: &Compiled,
    a: &hir::Analysis,
    b: &Built,
    case: &Case,
) -> Result<(Trajectory, Prepared, Dynamics, f64), Diagnostics> {
    let AnalysisKind::Simulate(sim) = &a.kind else {
        return Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a simulation", a.name)).at(a.span, "here")));
    };
    let program = &c.program;
    let hm = &program.models[a.model];
    let implicit_method = sim.solver.method.is_implicit();
    let pr = prepare_with(program, hm, b, &sim.sets, case.fixed, &sim.initial)?;
    if let Some(d) = initial_check(b, &pr, implicit_method) {
        return Err(one(d));
    }
    let tapes = if Simulate.needs(a).residual { start::residual_tapes(b)? } else { &b.tapes };
    let mut dy = Dynamics::with_code(&b.system, tapes, case.code, &pr.p).map_err(|e| jit_diagnostic(a, e))?;
    pr.configure(&mut dy);
    let mut y0 = pr.y0.clone();
    if sim.start == hir::Start::Equilibrium {
        equilibrium_start(&mut dy, b, &mut y0, &sim.turning, sim.steady)?;
    }
    let (settings, implicit) = integrator(sim);
    let spec = RunSpec {
        settings,
        every: sim.record_every.unwrap_or(sim.duration / 1000.0),
        columns: case.columns.clone(),
        params: pr.p.clone(),
        progress: case.progress,
        events: sim.events.clone(),
        param_check: param_check(program, hm, sim),
    };
    let start = std::time::Instant::now();
    let mut tr = match &implicit {
        Some(method) => crate::solve::simulate_implicit(&mut dy, &b.system, &b.model, &y0, &spec, method),
        None => crate::solve::simulate(&mut dy, &b.system, &b.model, &y0, &spec),
    };
    let wall = start.elapsed().as_secs_f64();
    stop_at_non_finite_output(&mut tr, &spec.columns, b, hm);
    tr.warnings = pr.warnings.clone();
    tr.warnings.extend(large_output(a, sim, spec.columns.len()));
    Ok((tr, pr, dy, wall))
}

/// The program a simulation runs when it is not the compiled one: with its `ground_speed` on
/// the model's runways, and the measurements its events read after the model's outputs.
fn run_variant(program: &hir::Program, a: &hir::Analysis, sim: &hir::Simulate) -> Option<hir::Program> {
    if sim.ground_speed.is_none() && sim.event_outputs.is_empty() {
        return None;
    }
    let mut p2 = program.clone();
    if let Some(gs) = &sim.ground_speed {
        for r in &mut p2.models[a.model].runways {
            r.speed = gs.clone();
        }
    }
    p2.models[a.model].outputs.extend(sim.event_outputs.iter().cloned());
    Some(p2)
}

/// The start-time validation of the model's parameter values, for the values the events'
/// `set` actions give (`None` when no event sets one).
fn param_check(program: &hir::Program, hm: &hir::Model, sim: &hir::Simulate) -> Option<crate::solve::events::ParamCheck> {
    let sets = sim.events.iter().any(|e| e.actions.iter().any(|a| matches!(a, crate::kinds::event::Action::Set { .. })));
    sets.then(|| {
        let (dag, hm) = (program.dag.clone(), hm.clone());
        crate::solve::events::ParamCheck(std::sync::Arc::new(move |p: &[f64]| {
            crate::model::validate(&dag, &hm, p).list.into_iter().find(|d| d.severity == crate::diag::Severity::Error)
        }))
    })
}

/// The JSON summary of a finished (or stopped) run.
#[allow(clippy::too_many_arguments)]
fn summary(
    c: &Compiled,
    a: &hir::Analysis,
    sim: &hir::Simulate,
    b: &Built,
    pr: &Prepared,
    dy: &Dynamics,
    tr: &Trajectory,
    wall: f64,
    backend: Backend,
) -> Summary {
    let hm = &c.program.models[a.model];
    let constraints = match (&dy.constrained, &pr.assembly) {
        (Some(cs), Some((_, asm))) => Some(crate::post::ConstraintSummary {
            rows: cs.nc,
            redundant: asm.redundant.iter().map(|&r| crate::solve::constrained::row_name(&b.system.constraints, r)).collect(),
            assembly_iterations: asm.iterations,
            max_position_drift: cs.max_position_drift,
            max_velocity_drift: cs.max_velocity_drift,
            position_tolerance: cs.position_tol,
            velocity_tolerance: cs.velocity_tol,
            projections: cs.projections,
        }),
        _ => None,
    };
    Summary {
        analysis: a.name.clone(),
        model: hm.name.clone(),
        file: c.file_name(),
        status: tr.status,
        partial: tr.error.is_some(),
        message: tr.error.as_ref().map(|d| d.message.clone()),
        t_end: tr.t_end,
        duration: sim.duration,
        steps: tr.stats.steps,
        rejected_steps: tr.stats.rejected_steps,
        function_evaluations: tr.stats.function_evaluations,
        wall_time_s: wall,
        backend: backend.name(),
        solver: SolverSummary { method: sim.solver.method, rtol: sim.solver.rtol, atol: sim.solver.atol },
        samples: tr.times.len(),
        columns: tr.columns.clone(),
        params: crate::post::param_quantities(&hm.params, &pr.p),
        energy: tr.energy.map(|(e0, e1)| EnergySummary {
            initial: e0,
            r#final: e1,
            max_drift: tr.energy_drift,
            nonconservative_work: tr.energy_balance.map(|b| b.0),
            balance_error: tr.energy_balance.map(|b| b.1),
        }),
        constraints,
        impacts: tr.stats.impacts.clone(),
        events: tr.events.clone(),
        event_counts: tr.event_counts.iter().map(|(n, c)| post::EventCount { event: n.clone(), count: *c }).collect(),
        stopped_by: tr.stopped_by.clone(),
        csv: format!("{}.csv", a.name),
        events_csv: (!sim.events.is_empty()).then(|| post::events_csv_name(&a.name)),
        timings: Timings::default(),
    }
}

/// The result columns a simulation records (indices into `System::columns`): all the model's
/// outputs, or the components of the outputs of its `record` list.
pub(crate) fn record_columns(b: &Built, hm: &hir::Model, sim: &hir::Simulate) -> Vec<usize> {
    match &sim.record {
        // The model's own outputs (the measurements of the events come after them).
        None => (0..b.system.output_first_column.get(hm.outputs.len()).copied().unwrap_or(b.system.columns.len())).collect(),
        Some(outs) => outs
            .iter()
            .flat_map(|&o| {
                let first = b.system.output_first_column[o];
                first..first + hm.outputs[o].components.len()
            })
            .collect(),
    }
}

/// Result files above this size (bytes, estimated at 24 per value) are worth a warning.
const LARGE_OUTPUT_BYTES: f64 = 1e9;

/// W0701 when a simulation's CSV file will be larger than [`LARGE_OUTPUT_BYTES`].
fn large_output(a: &hir::Analysis, sim: &hir::Simulate, columns: usize) -> Option<Diagnostic> {
    let samples = (sim.duration / sim.record_every.unwrap_or(sim.duration / 1000.0)).floor() + 1.0;
    let bytes = samples * (columns + 1) as f64 * 24.0;
    (bytes > LARGE_OUTPUT_BYTES).then(|| {
        Diagnostic::warning(Code::LargeOutput, format!("`{}` will write about {:.1} GB of results", a.name, bytes / 1e9))
            .at(a.span, "this analysis")
            .note(format!("{samples:.0} samples of {columns} columns, about 24 bytes per value in the CSV file"))
            .hint("record less often (`record every …`) or fewer outputs (`record every 1 ms { a, b }`)")
    })
}

/// Ends a trajectory before its first sample with a non-finite output (NaN or ±∞: `acos` of
/// a value beyond ±1, a logarithm of a negative number, an overflowing `exp`): the samples
/// before it are kept, the run is marked partial and the error names the output and the time,
/// so no result file holds a NaN that reads as a number.
fn stop_at_non_finite_output(tr: &mut Trajectory, columns: &[usize], b: &Built, hm: &hir::Model) {
    let n = columns.len();
    if n == 0 {
        return;
    }
    let Some(bad) = tr.values.iter().position(|v| !v.is_finite()) else { return };
    let (row, col) = (bad / n, bad % n);
    let (t, v) = (tr.times[row], tr.values[bad]);
    let column = &tr.columns[col].name;
    let output = (0..hm.outputs.len()).find(|&o| {
        let first = b.system.output_first_column[o];
        (first..first + hm.outputs[o].components.len()).contains(&columns[col])
    });
    let what = if v.is_nan() { "NaN (not a number)" } else { "infinite" };
    let mut d = Diagnostic::error(Code::NonFiniteOutput, format!("output `{column}` is {what} at t = {t:.6} s"));
    d = match output {
        Some(o) => d.at(hm.outputs[o].span, "this output"),
        None => d.at(hm.span, "in this model"),
    };
    let d = d
        .note(if row == 0 {
            "the output is not finite at the start: no sample is kept; the result is marked failed".to_string()
        } else {
            format!("the {row} samples before t = {t:.6} s are kept; the result is marked partial")
        })
        .hint("check the output's expression for values outside a function's domain (acos or asin beyond ±1, ln or a fractional power of a negative number, exp overflowing)");
    tr.times.truncate(row);
    tr.values.truncate(row * n);
    tr.t_end = tr.times.last().copied().unwrap_or(0.0);
    tr.status = if row == 0 { crate::solve::Status::Failed } else { crate::solve::Status::Partial };
    // An earlier stop of the solver happened after this sample: the output's error is the first.
    tr.error = Some(d);
}

/// Runs one simulation and writes `NAME.csv` and `NAME.json` (also for a run that stopped
/// early: its samples are kept and the summary says `partial`), with its report's files.
pub fn run_and_write(c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<SimOutcome, Diagnostics> {
    let (a, sim) = simulation(c, analysis)?;
    let out_dir = &opts.output;
    // The output directory is checked before the run: a long simulation must not end unable
    // to save what it computed.
    post::files::preflight(out_dir, &post::result_names(&a.name, !sim.events.is_empty())).map_err(|e| cannot_write(a, out_dir, e))?;
    let (trajectory, summary) = simulate_with(c, analysis, opts.backend, opts.progress)?;
    // A run that stopped early is written too: its summary says `"partial": true` and why.
    // A report that cannot be made does not lose the run's results.
    let (report, report_error) = match sim_report(c, analysis, &trajectory) {
        Ok(r) => (r, None),
        Err(mut d) => (None, d.list.pop()),
    };
    let clock = std::time::Instant::now();
    let mut batch = post::files::Batch::new(out_dir).map_err(|e| cannot_write(a, out_dir, e))?;
    let files = post::write_results(&mut batch, &a.name, &trajectory, &summary).map_err(|e| cannot_write(a, out_dir, e))?;
    let report = match report {
        None => None,
        Some(r) => {
            let plot = sim.report.as_ref().is_some_and(|r| r.plot);
            let files = post::report::write(&mut batch, &r, &trajectory, plot).map_err(|e| cannot_write(a, out_dir, e))?;
            Some((r, files))
        }
    };
    batch.commit().map_err(|e| cannot_write(a, out_dir, e))?;
    let timings = Timings { write: crate::timings::since(clock), ..summary.timings };
    Ok(SimOutcome { trajectory, summary, csv: files.csv, json: files.json, events_csv: files.events, report, report_error, timings })
}
