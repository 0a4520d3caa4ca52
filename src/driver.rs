//! The pipeline strung together for the command line and the tests: load and compile a file,
//! build a model's equations, check it, run an analysis, write results.

use crate::backend::Backend;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::formulate::{formulate, System};
use crate::model::{self, Model};
use crate::post::{self, EnergySummary, SolverSummary, Summary};
use crate::sema::analysis::SetOverride;
use crate::sema::hir::{self, AnalysisKind, Program};
use crate::solve::dynamics::{Dynamics, Tapes};
use crate::solve::{rk, RunSpec, Trajectory};
use crate::source::{FileId, Origin, SourceMap};
use std::path::{Path, PathBuf};

/// A compiled file.
pub struct Session {
    pub sources: SourceMap,
    pub diags: Diagnostics,
    pub program: Option<Program>,
    pub root: Option<FileId>,
    /// Show progress bars for long runs (the command line sets it unless `--quiet`; they
    /// appear only on a terminal).
    pub progress: bool,
}

/// Reads and compiles a model file; `sets` are `--set NAME=VALUE` pairs.
pub fn load(path: &Path, sets: &[(String, String)]) -> Session {
    load_for(path, sets, None)
}

/// Like [`load`], with the `--set` values meant for one analysis only.
pub fn load_for(path: &Path, sets: &[(String, String)], analysis: Option<&str>) -> Session {
    let mut sources = SourceMap::new();
    let mut diags = Diagnostics::new();
    let text = match crate::sema::read_source(path) {
        Ok(t) => t,
        Err(d) => {
            diags.push(d);
            return Session { sources, diags, program: None, root: None, progress: false };
        }
    };
    let canon = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    let root = sources.add(path.display().to_string(), Origin::Disk(canon), text);
    compile_into(sources, root, sets, analysis, diags)
}

/// Compiles a text (tests, `--set` experiments) as if it were the file `name`.
pub fn load_text(name: &str, text: &str, sets: &[(String, String)]) -> Session {
    let mut sources = SourceMap::new();
    let root = sources.add(name, Origin::Virtual(name.to_string()), text);
    compile_into(sources, root, sets, None, Diagnostics::new())
}

fn compile_into(
    mut sources: SourceMap,
    root: FileId,
    sets: &[(String, String)],
    analysis: Option<&str>,
    mut diags: Diagnostics,
) -> Session {
    let overrides: Vec<SetOverride> = sets
        .iter()
        .map(|(name, value)| {
            let file = sources.add(format!("<--set {name}>"), Origin::Virtual(format!("--set {name}")), value.clone());
            SetOverride { name: name.clone(), file, analysis: analysis.map(str::to_string) }
        })
        .collect();
    let program = crate::sema::compile(&mut sources, root, &overrides, &mut diags);
    diags.suppress_lints_after_errors();
    Session { sources, diags, program, root: Some(root), progress: false }
}

/// A model's tree, equations and tapes.
pub struct Built {
    pub model: Model,
    pub system: System,
    pub tapes: Tapes,
}

/// Lowers, formulates and schedules model `index`.
pub fn build(program: &Program, index: usize) -> Result<Built, Diagnostics> {
    let model = model::lower(program, index)?;
    let system = formulate(&model);
    let tapes = Tapes::build(&system);
    Ok(Built { model, system, tapes })
}

/// Model-level facts `mbdc check --verbose` prints.
#[derive(Clone, Debug)]
pub struct ModelReport {
    pub name: String,
    pub space: hir::Space,
    pub bodies: usize,
    pub joints: usize,
    pub dof: usize,
    pub gruebler: i64,
    pub coordinates: usize,
    pub operations: usize,
}

/// Checks everything a run would need, without running: every model lowers and validates at
/// its default parameters, and every analysis' parameters and initial state give finite
/// equations with a non-singular mass matrix.
pub fn check(session: &mut Session) -> Vec<ModelReport> {
    let Some(program) = &session.program else { return Vec::new() };
    let mut reports = Vec::new();
    let mut built = Vec::new();
    let mut report_of = vec![usize::MAX; program.models.len()];
    for (i, hm) in program.models.iter().enumerate() {
        if !needs_equations(program, i) {
            built.push(None);
            continue;
        }
        match build(program, i) {
            Ok(b) => {
                report_of[i] = reports.len();
                reports.push(ModelReport {
                    name: hm.name.clone(),
                    space: hm.space,
                    bodies: hm.bodies.len(),
                    joints: hm.joints.len(),
                    dof: b.model.nu(),
                    gruebler: b.model.gruebler,
                    coordinates: b.model.nq(),
                    operations: b.tapes.dynamics.instrs().len(),
                });
                built.push(Some(b));
            }
            Err(d) => {
                session.diags.extend(d);
                built.push(None);
            }
        }
    }
    for (i, hm) in program.models.iter().enumerate() {
        let Some(b) = &built[i] else { continue };
        // (sets, start values, whether the analysis integrates the index-3 form)
        type Run<'r> = (&'r [hir::ParamSet], &'r [hir::InitialOverride], bool);
        let runs: Vec<Run> = {
            let mut v: Vec<Run> = program
                .analyses
                .iter()
                .filter(|a| a.model == i)
                .map(|a| {
                    let index3 = match &a.kind {
                        AnalysisKind::Simulate(sim) => sim.solver.method.is_implicit(),
                        AnalysisKind::Equilibrium(_)
                        | AnalysisKind::Modes(_)
                        | AnalysisKind::Linearize(_)
                        | AnalysisKind::Campbell(_)
                        | AnalysisKind::Floquet(_) => false,
                    };
                    (a.kind.sets(), a.kind.initial(), index3)
                })
                .collect();
            if v.is_empty() {
                v.push((&[], &[], false));
            }
            v
        };
        for (sets, initial, index3) in runs {
            match prepare(program, hm, b, sets, initial) {
                Ok(pr) => {
                    if let Some((active, _)) = &pr.assembly {
                        // Mobility: speeds less the independent constraint rows.
                        let rank = active.iter().filter(|a| **a).count();
                        reports[report_of[i]].dof = b.model.nu() - rank;
                    }
                    for w in pr.warnings.iter().cloned() {
                        session.diags.push(w);
                    }
                    if let Some(d) = initial_check(b, &pr, index3) {
                        session.diags.push(d);
                    }
                }
                Err(d) => session.diags.extend(d),
            }
        }
    }
    // Analyses whose set-up goes beyond the start state: equilibria are solved, integrators
    // checked against the model.
    if !session.diags.has_errors() {
        let session_ro: &Session = session;
        let mut more = Vec::new();
        for (ai, a) in program.analyses.iter().enumerate() {
            let Some(b) = &built[a.model] else { continue };
            let equilibrium_needed = match &a.kind {
                AnalysisKind::Equilibrium(_) => true,
                AnalysisKind::Modes(_) => {
                    if let Err(d) = modes(session_ro, ai) {
                        more.extend(d.list);
                    }
                    false
                }
                AnalysisKind::Linearize(_) | AnalysisKind::Campbell(_) => {
                    if let Err(d) = check_linear(session_ro, &built, ai) {
                        more.extend(d.list);
                    }
                    false
                }
                AnalysisKind::Floquet(_) => {
                    if let Err(d) = floquet_run(session_ro, &built, ai, true) {
                        more.extend(d.list);
                    }
                    false
                }
                AnalysisKind::Simulate(sim) => {
                    more.extend(large_output(a, sim, record_columns(b, &program.models[a.model], sim).len()));
                    if sim.solver.method.is_implicit() {
                        if let Some(d) = crate::solve::gen_alpha::unsupported(&b.system, &b.model, sim.solver.method.name()) {
                            more.push(d.also(a.span, "in this analysis"));
                            continue;
                        }
                    }
                    sim.start == hir::Start::Equilibrium
                }
            };
            if equilibrium_needed {
                let r = match &a.kind {
                    AnalysisKind::Equilibrium(_) => equilibrium(session_ro, &built, ai).map(|_| ()),
                    AnalysisKind::Simulate(sim) => start_equilibrium(program, &program.models[a.model], b, sim).map(|_| ()),
                    AnalysisKind::Modes(_) | AnalysisKind::Linearize(_) | AnalysisKind::Campbell(_) | AnalysisKind::Floquet(_) => Ok(()),
                };
                if let Err(d) = r {
                    let own_span = matches!(a.kind, AnalysisKind::Equilibrium(_));
                    more.extend(d.list.into_iter().map(|d| if own_span { d } else { d.also(a.span, "in this analysis") }));
                }
            }
        }
        // The same failure of one model reached from several analyses (an equilibrium start
        // shared by five runs) is reported once, with each analysis labelled.
        let mut merged: Vec<Diagnostic> = Vec::new();
        for d in more {
            let same = merged.iter_mut().find(|m| m.code == d.code && m.message == d.message && m.labels.first() == d.labels.first());
            match same {
                Some(m) => {
                    for l in d.labels.into_iter().skip(1) {
                        if !m.labels.contains(&l) {
                            m.labels.push(l);
                        }
                    }
                }
                None => merged.push(d),
            }
        }
        for d in merged {
            session.diags.push(d);
        }
    }
    session.diags.suppress_lints_after_errors();
    reports
}

/// The speeds of a steady state: the rates of the joints driven at a constant speed
/// (`driven = W t`, `speed = W`: a drive row whose Φ_t does not change with time) in the
/// assembled start `y0`, every other speed 0. The equilibrium of a model with a rotor driven
/// at constant speed is the relative equilibrium in the rotating frame (centrifugal
/// stiffening included), found by the same solve as `linearize`'s `about = equilibrium`;
/// without such drives (or with a drive whose rate varies: a positioning law) this is the
/// state at rest.
fn drive_speeds(b: &Built, y0: &[f64]) -> Vec<f64> {
    let nq = b.system.nq;
    let cons = &b.system.constraints;
    let mut u = vec![0.0; b.system.nu];
    for (i, s) in b.model.speeds.iter().enumerate() {
        // A drive's Φ_t is −ḟ(t): constant exactly when it does not involve the time.
        let constant = cons.rows.iter().enumerate().any(|(r, row)| {
            matches!(row.owner, crate::formulate::constraints::RowOwner::Drive(j) if j == s.joint)
                && !b.system.dag.depends_on(&[cons.phi_t[r]], |v| v == crate::eqn::Var::Time)
        });
        if constant {
            u[i] = y0[nq + i];
        }
    }
    u
}

/// The equilibrium start of a simulation (for `mbdc check`).
fn start_equilibrium(
    program: &Program,
    hm: &hir::Model,
    b: &Built,
    sim: &hir::Simulate,
) -> Result<crate::solve::equilibrium::Equilibrium, Diagnostics> {
    solve_equilibrium(program, hm, b, &sim.sets, &sim.initial, &Default::default()).map(|(_, _, eq)| eq)
}

/// The static equilibrium of a model from the start values of a run, with the evaluator
/// (interpreter, residual tapes added) and the prepared run it used.
fn solve_equilibrium(
    program: &Program,
    hm: &hir::Model,
    b: &Built,
    sets: &[hir::ParamSet],
    initial: &[hir::InitialOverride],
    settings: &crate::solve::equilibrium::Settings,
) -> Result<(Prepared, Dynamics, crate::solve::equilibrium::Equilibrium), Diagnostics> {
    let pr = prepare(program, hm, b, sets, initial)?;
    let mut tapes = b.tapes.clone();
    tapes.add_implicit(&b.model);
    let mut dy = Dynamics::new(&b.system, &tapes, Backend::Interp, &b.model.name, &pr.p).expect("the interpreter needs no compiler");
    pr.configure(&mut dy);
    let u = drive_speeds(b, &pr.y0);
    match crate::solve::equilibrium::solve_steady(&mut dy, &b.system, &b.model, &pr.y0[..b.system.nq], &u, settings) {
        Ok(eq) => Ok((pr, dy, eq)),
        Err(d) => Err(one(d)),
    }
}

/// A single diagnostic as a list.
fn one(d: Diagnostic) -> Diagnostics {
    let mut ds = Diagnostics::new();
    ds.push(d);
    ds
}

/// Parameters and the assembled initial state of a run.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub p: Vec<f64>,
    /// \[q; u\] on the constraint manifold.
    pub y0: Vec<f64>,
    /// Warnings of assembly (redundant constraints).
    pub warnings: Vec<Diagnostic>,
    /// Constraint rows in use (independent at the assembled configuration), and what assembly
    /// found; `None` without constraints.
    pub assembly: Option<(Vec<bool>, crate::solve::constrained::Assembly)>,
}

impl Prepared {
    /// Sets the assembled active rows on an evaluator of the same model.
    pub fn configure(&self, dy: &mut Dynamics) {
        if let (Some(c), Some((active, _))) = (dy.constrained.as_mut(), &self.assembly) {
            c.set_active(active.clone());
        }
    }
}

/// Parameter values and initial state for a run, validated and assembled.
pub fn prepare(
    program: &Program,
    hm: &hir::Model,
    b: &Built,
    sets: &[hir::ParamSet],
    initial: &[hir::InitialOverride],
) -> Result<Prepared, Diagnostics> {
    let p = model::param_values(&program.dag, &hm.params, sets).map_err(one)?;
    let v = model::validate(&program.dag, hm, &p);
    if v.has_errors() {
        return Err(v);
    }
    let st = model::initial_state(program, hm, &b.model, initial, &p).map_err(one)?;
    let mut y0 = st.q;
    y0.extend(st.u);
    let mut warnings = Vec::new();
    let mut assembly = None;
    if !b.system.constraints.is_empty() {
        let mut dy = Dynamics::new(&b.system, &b.tapes, Backend::Interp, &b.model.name, &p).expect("the interpreter needs no compiler");
        let (a, w) = crate::solve::constrained::assemble(&mut dy, &b.system, &b.model, &mut y0, &st.given_q, &st.given_u).map_err(one)?;
        warnings = w;
        let active = dy.constrained.as_ref().map(|c| c.active.clone()).unwrap_or_default();
        assembly = Some((active, a));
    }
    Ok(Prepared { p, y0, warnings, assembly })
}

/// The equations at the initial state: finite, with a positive definite mass matrix — or,
/// for a constrained model, a singular mass matrix whose motion the constraints fix (the
/// augmented matrix [[M, Gᵀ], [G, 0]] regular): such a model needs the index-3 form, which
/// the implicit integrators (`index3`) integrate and the explicit methods refuse (E0609).
fn initial_check(b: &Built, pr: &Prepared, index3: bool) -> Option<Diagnostic> {
    let (p, y0) = (&pr.p, &pr.y0);
    let mut dy = Dynamics::new(&b.system, &b.tapes, Backend::Interp, &b.model.name, p).ok()?;
    pr.configure(&mut dy);
    dy.arm_guards(&b.system, p, y0);
    let mut d = vec![0.0; y0.len()];
    let f = dy.rhs(0.0, y0, &mut d).err()?;
    if let crate::solve::dynamics::Fault::MassMatrix { pivot } = f {
        if dy.augmented_regular(0.0, y0) {
            if index3 {
                return None;
            }
            let j = &b.model.joints[b.model.speeds[pivot].joint];
            let null = null_motion(&mut dy, b, y0);
            return Some(
                Diagnostic::error(
                    Code::SolverUnsupported,
                    format!("model `{}` needs an index-3 solver: its mass matrix is singular (at speed `{}`), and only the constraints fix that motion", b.model.name, b.model.speeds[pivot].name),
                )
                .at(j.span, "this joint's motion meets no inertia, but the loop closures hold it")
                .note("the explicit integrators solve M u̇ = Q − Gᵀλ through M⁻¹; generalized-α solves the augmented equations [[M, Gᵀ], [G, 0]], which are regular here")
                .maybe_note(null)
                .hint("use `solver = gen_alpha(…)` (or `bdf`) for this model, or give the bodies the inertia they have"),
            );
        }
    }
    let mut diag = crate::solve::fault_diagnostic(&b.system, &b.model, &f, None);
    if let crate::solve::dynamics::Fault::MassMatrix { .. } = f {
        if let Some(null) = null_motion(&mut dy, b, y0) {
            diag = diag.note(null);
        }
    }
    Some(diag)
}

/// The speeds taking part in the motions without inertia, for E0506: the eigenvectors of M
/// (faer's symmetric eigensolver) whose eigenvalues are zero to working precision — or the
/// smallest one — name the motion no mass resists.
fn null_motion(dy: &mut Dynamics, b: &Built, y0: &[f64]) -> Option<String> {
    let n = b.model.nu();
    let packed = dy.mass_matrix(0.0, y0);
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| packed[crate::formulate::System::mass_index(i, j)]);
    let eig = m.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let s = eig.S().column_vector();
    let largest = (0..n).map(|i| s[i].abs()).fold(0.0, f64::max);
    let null: Vec<usize> = (0..n).filter(|&k| k == 0 || s[k] <= 1e-12 * largest).collect();
    let mut involved = vec![false; n];
    for &k in &null {
        let v = eig.U().col(k);
        let big = (0..n).map(|i| v[i].abs()).fold(0.0, f64::max);
        for i in 0..n {
            involved[i] |= v[i].abs() > 0.1 * big;
        }
    }
    let names: Vec<String> = (0..n).filter(|&i| involved[i]).map(|i| format!("`{}`", b.model.speeds[i].name)).collect();
    let dirs = if null.len() == 1 { "1 direction".to_string() } else { format!("{} directions", null.len()) };
    (!names.is_empty()).then(|| format!("no inertia resists motion in {dirs}, involving {}", names.join(", ")))
}

/// A finished simulation.
pub struct SimOutcome {
    pub trajectory: Trajectory,
    pub summary: Summary,
    pub csv: PathBuf,
    pub json: PathBuf,
    /// The `report { … }` of the analysis and the files it wrote.
    pub report: Option<(crate::post::report::SimReport, Vec<PathBuf>)>,
}

/// The report of a simulation's trajectory (`report { … }`), in memory.
pub fn sim_report(session: &Session, analysis: usize, tr: &Trajectory) -> Result<Option<crate::post::report::SimReport>, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Simulate(sim) = &a.kind else { return Ok(None) };
    let Some(r) = &sim.report else { return Ok(None) };
    let hm = &program.models[a.model];
    // Display unit → SI for a column: the output's scale (SI × scale = shown).
    let si = |col: &str| hm.outputs.iter().find(|o| o.columns().iter().any(|c| c == col)).map_or(1.0, |o| 1.0 / o.scale);
    crate::post::report::compute(&a.name, r, tr, si).map(Some).map_err(|msg| {
        one(Diagnostic::error(Code::BadDuration, format!("the report of `{}` cannot be made: {msg}", a.name))
            .at(r.span, "this report")
            .hint("record often enough and long enough: the window after `from` needs samples for several Welch segments"))
    })
}

/// Runs one analysis of a session in memory. `Err` holds the diagnostics of a run that could
/// not start; a run that stopped early returns `Ok` with a partial trajectory and its
/// diagnostic in `trajectory.error`.
pub fn simulate(
    session: &Session,
    built: &[Option<Built>],
    analysis: usize,
    backend: Backend,
) -> Result<(Trajectory, Summary), Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Simulate(sim) = &a.kind else {
        return Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a simulation", a.name)).at(a.span, "here")));
    };
    let hm = &program.models[a.model];
    // `ground_speed` in the analysis: the model built again with that speed on its runways.
    let variant;
    let b = match &sim.ground_speed {
        None => built[a.model].as_ref().expect("model built"),
        Some(gs) => {
            let mut p2 = program.clone();
            for r in &mut p2.models[a.model].runways {
                r.speed = gs.clone();
            }
            variant = build(&p2, a.model)?;
            &variant
        }
    };
    let gen_alpha = sim.solver.method.is_implicit();
    if gen_alpha {
        if let Some(d) = crate::solve::gen_alpha::unsupported(&b.system, &b.model, sim.solver.method.name()) {
            return Err(one(d.also(a.span, "in this analysis")));
        }
    }
    let pr = prepare(program, hm, b, &sim.sets, &sim.initial)?;
    if let Some(d) = initial_check(b, &pr, sim.solver.method.is_implicit()) {
        return Err(one(d));
    }
    let (p, mut y0) = (pr.p.clone(), pr.y0.clone());
    let implicit_tapes;
    let tapes = if gen_alpha || sim.start == hir::Start::Equilibrium {
        let mut t = b.tapes.clone();
        t.add_implicit(&b.model);
        implicit_tapes = t;
        &implicit_tapes
    } else {
        &b.tapes
    };
    let mut dy = Dynamics::new(&b.system, tapes, backend, &b.model.name, &p).map_err(|e| {
        use crate::backend::jit::JitError;
        let hint = match &e {
            JitError::RustcMissing(_) => {
                "install a Rust toolchain (rustc on PATH, or its path in $RUSTC), or run with `--backend interp`".to_string()
            }
            JitError::Io(_) => {
                "the cache directory is not writable: set MBDC_CACHE_DIR to a writable directory, or run with `--backend interp`"
                    .to_string()
            }
            JitError::CompileFailed(_) | JitError::LoadFailed(_) => {
                "this is a bug in mbdc's code generator: please report it with the model; `--backend interp` runs the same equations"
                    .to_string()
            }
            JitError::CacheRefused { path, problem } => problem.hint(path),
        };
        // A refused cache is not a failure of the back end but a decision not to trust it.
        let (code, message) = match &e {
            JitError::CacheRefused { .. } => (Code::JitCacheRefused, e.to_string()),
            _ => (Code::JitFailed, format!("the compiled back end is unavailable: {e}")),
        };
        one(Diagnostic::error(code, message).at(a.span, "in this analysis").hint(hint))
    })?;
    pr.configure(&mut dy);
    if sim.start == hir::Start::Equilibrium {
        let nq = b.system.nq;
        // At rest, but for driven joints turning at their rate: the steady state.
        let u = drive_speeds(b, &y0);
        let eq = crate::solve::equilibrium::solve_steady(&mut dy, &b.system, &b.model, &y0[..nq], &u, &Default::default()).map_err(one)?;
        y0[..nq].copy_from_slice(&eq.q);
        y0[nq..].copy_from_slice(&u);
        if !b.system.constraints.is_empty() {
            // Velocities of the drives at t = 0 (the rest state satisfies the loops).
            let (_, w) =
                crate::solve::constrained::assemble(&mut dy, &b.system, &b.model, &mut y0, &vec![true; nq], &vec![false; b.system.nu])
                    .map_err(one)?;
            let _ = w;
        }
    }
    let columns = record_columns(b, hm, sim);
    let settings = rk::Settings {
        method: sim.solver.method,
        control: crate::solve::StepControl {
            rtol: sim.solver.rtol,
            atol: sim.solver.atol,
            t_end: sim.duration,
            max_step: sim.solver.max_step.unwrap_or(sim.duration),
            first_step: sim.solver.first_step,
            max_steps: sim.solver.max_steps,
        },
    };
    let spec = RunSpec {
        settings,
        every: sim.record_every.unwrap_or(sim.duration / 1000.0),
        columns,
        params: p.clone(),
        progress: session.progress,
    };
    let start = std::time::Instant::now();
    let mut tr = if gen_alpha {
        let sv = &sim.solver;
        let max_step = sv.max_step.unwrap_or(sim.duration);
        let method = if sv.method == hir::Method::Bdf {
            crate::solve::Implicit::Bdf(crate::solve::bdf::Settings {
                step: sv.step,
                control: crate::solve::StepControl {
                    rtol: sv.rtol,
                    atol: sv.atol,
                    t_end: sim.duration,
                    max_step,
                    first_step: sv.first_step,
                    max_steps: sv.max_steps,
                },
            })
        } else {
            crate::solve::Implicit::GenAlpha(crate::solve::gen_alpha::Settings {
                rho_inf: sv.rho_inf,
                step: sv.step,
                control: crate::solve::StepControl {
                    rtol: sv.rtol,
                    atol: sv.atol,
                    t_end: sim.duration,
                    max_step,
                    first_step: sv.first_step,
                    max_steps: sv.max_steps,
                },
            })
        };
        crate::solve::simulate_implicit(&mut dy, &b.system, &b.model, &y0, &spec, &method)
    } else {
        crate::solve::simulate(&mut dy, &b.system, &b.model, &y0, &spec)
    };
    let wall = start.elapsed().as_secs_f64();
    stop_at_non_finite_output(&mut tr, &spec.columns, b, hm);
    tr.warnings = pr.warnings.clone();
    tr.warnings.extend(large_output(a, sim, spec.columns.len()));
    let constraints = match (&dy.constrained, &pr.assembly) {
        (Some(c), Some((_, a))) => Some(crate::post::ConstraintSummary {
            rows: c.nc,
            redundant: a.redundant.iter().map(|&r| crate::solve::constrained::row_name(&b.system.constraints, r)).collect(),
            assembly_iterations: a.iterations,
            max_position_drift: c.max_position_drift,
            max_velocity_drift: c.max_velocity_drift,
            position_tolerance: c.position_tol,
            velocity_tolerance: c.velocity_tol,
            projections: c.projections,
        }),
        _ => None,
    };
    let summary = Summary {
        analysis: a.name.clone(),
        model: hm.name.clone(),
        file: session.root.map(|r| session.sources.get(r).name.clone()).unwrap_or_default(),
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
        params: hm.params.iter().map(|pr| pr.name.clone()).zip(p.iter().copied()).collect(),
        energy: tr.energy.map(|(e0, e1)| EnergySummary {
            initial: e0,
            r#final: e1,
            max_drift: tr.energy_drift,
            nonconservative_work: tr.energy_balance.map(|b| b.0),
            balance_error: tr.energy_balance.map(|b| b.1),
        }),
        constraints,
        impacts: tr.stats.impacts.clone(),
        csv: format!("{}.csv", a.name),
    };
    Ok((tr, summary))
}

/// The result columns a simulation records (indices into `System::columns`): all, or the
/// components of the outputs of its `record` list.
fn record_columns(b: &Built, hm: &hir::Model, sim: &hir::Simulate) -> Vec<usize> {
    match &sim.record {
        None => (0..b.system.columns.len()).collect(),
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

/// Runs one analysis and writes `out_dir/NAME.csv` and `out_dir/NAME.json` (also for a run
/// that stopped early: its samples are kept and the summary says `partial`).
pub fn run_analysis(
    session: &Session,
    built: &[Option<Built>],
    analysis: usize,
    backend: Backend,
    out_dir: &Path,
) -> Result<SimOutcome, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let cannot_write = |e: std::io::Error| {
        one(Diagnostic::error(Code::OutputWriteFailed, format!("cannot write results to `{}`: {e}", out_dir.display()))
            .at(a.span, "results of this analysis")
            .hint("choose another directory with `-o DIR`, or remove what stands in the way"))
    };
    // The output directory is checked before the run: a long simulation must not end unable
    // to save what it computed.
    post::files::preflight(out_dir, &post::result_names(&a.name)).map_err(cannot_write)?;
    let (trajectory, summary) = simulate(session, built, analysis, backend)?;
    // A run that stopped early is written too: its summary says `"partial": true` and why.
    let report = sim_report(session, analysis, &trajectory)?;
    let mut batch = post::files::Batch::new(out_dir).map_err(cannot_write)?;
    let (csv, json) = post::write_results(&mut batch, &a.name, &trajectory, &summary).map_err(cannot_write)?;
    let report = match report {
        None => None,
        Some(r) => {
            let plot = matches!(&a.kind, AnalysisKind::Simulate(s) if s.report.as_ref().is_some_and(|r| r.plot));
            let files = post::report::write(&mut batch, &r, &trajectory, plot).map_err(cannot_write)?;
            Some((r, files))
        }
    };
    batch.commit().map_err(cannot_write)?;
    Ok(SimOutcome { trajectory, summary, csv, json, report })
}

/// Runs a modes analysis in memory: the body's mode set, or (with a rotation) the normal
/// modes of the rotating structure, with the modal kinetic energy by region.
pub fn modes(session: &Session, analysis: usize) -> Result<crate::post::modes::ModesReport, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Modes(ma) = &a.kind else {
        panic!("analysis {analysis} is not a modes analysis");
    };
    let hm = &program.models[a.model];
    let body = &hm.bodies[ma.body];
    let flex = body.flexible.as_ref().expect("checked by sema");
    crate::post::modes::report(&a.name, &hm.name, &body.name, flex, ma.count, ma.rotation.as_ref())
        .map_err(|msg| one(Diagnostic::error(Code::BadMesh, msg).at(a.span, "in this analysis").also(flex.mesh_span, "the mesh")))
}

/// Runs a linearize analysis in memory: the operating point (the static equilibrium, or the
/// start state as given), the exact linear model there and its eigenvalues.
pub fn linearize(session: &Session, built: &[Option<Built>], analysis: usize) -> Result<crate::post::linear::LinearReport, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Linearize(la) = &a.kind else {
        return Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a linearization", a.name)).at(a.span, "here")));
    };
    let b = built[a.model].as_ref().expect("model built");
    linear_model(session, built, analysis, la, &[], &LinearSetup::new(b, true))
}

/// What `mbdc check` verifies of a linearize or Campbell analysis: the linear model at the
/// start of the operating point's computation (a trajectory's start state rather than its
/// point at `time`; a Campbell diagram's first speed only), so the check of any model stays
/// bounded in time while the set-up errors are all found.
fn check_linear(session: &Session, built: &[Option<Built>], analysis: usize) -> Result<(), Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let b = built[a.model].as_ref().expect("model built");
    let mut setup = LinearSetup::new(b, true);
    setup.check_only = true;
    match &a.kind {
        AnalysisKind::Linearize(la) => linear_model(session, built, analysis, la, &[], &setup).map(|_| ()),
        AnalysisKind::Campbell(ca) => match ca.speeds.first() {
            Some(&v) => {
                let set = hir::ParamSet { param: ca.param, value: v, span: a.span };
                linear_model(session, built, analysis, &ca.linearize, &[set], &setup).map(|_| ())
            }
            None => Ok(()),
        },
        _ => Ok(()),
    }
}

/// Runs a campbell analysis: the linear model at every speed, modes tracked by MAC.
pub fn campbell(session: &Session, built: &[Option<Built>], analysis: usize) -> Result<crate::post::campbell::CampbellReport, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Campbell(ca) = &a.kind else {
        return Err(one(
            Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a Campbell diagram", a.name)).at(a.span, "here")
        ));
    };
    let setup = LinearSetup::new(built[a.model].as_ref().expect("model built"), true);
    let mut points = Vec::new();
    for &v in &ca.speeds {
        let set = hir::ParamSet { param: ca.param, value: v, span: a.span };
        let r = linear_model(session, built, analysis, &ca.linearize, &[set], &setup)?;
        points.push((program.dag.as_const(v).unwrap_or(f64::NAN), r));
    }
    Ok(crate::post::campbell::track(&a.name, &program.models[a.model].name, &ca.param_name, ca.speed_unit.clone(), points))
}

/// Everything a linear model of one model needs besides its state, built once per analysis
/// (a Campbell diagram linearizes at every speed with the same tapes): the model's tapes with
/// the residual form, the input and output Jacobians and the kinematic terms.
struct LinearSetup {
    tapes: crate::solve::dynamics::Tapes,
    outputs: Option<crate::backend::tape::Tape>,
    inputs: Option<crate::backend::tape::Tape>,
    kinematics: Option<crate::backend::tape::Tape>,
    curvature: Option<crate::backend::tape::Tape>,
    n_loads: usize,
    columns: Vec<crate::solve::linear::InputColumn>,
    /// For `mbdc check`: a trajectory's operating point is not integrated to (the start
    /// state stands in for it).
    check_only: bool,
}

impl LinearSetup {
    fn new(b: &Built, with_outputs: bool) -> LinearSetup {
        let mut tapes = b.tapes.clone();
        tapes.add_implicit(&b.model);
        let (columns, load_params) = crate::solve::linear::LinearTapes::columns_of(&b.model);
        LinearSetup {
            tapes,
            outputs: with_outputs.then(|| crate::formulate::implicit::output_jacobian_tape(&b.system, &load_params)),
            inputs: (!load_params.is_empty()).then(|| crate::formulate::implicit::input_jacobian_tape(&b.model, &load_params)),
            kinematics: moving_rotations(&b.system).then(|| crate::formulate::implicit::kinematic_tape(&b.system)),
            // Moving loops, and moving ball or free joints with any constraint rows, need the
            // rows' curvature.
            curvature: (b.system.constraints.rows.iter().any(|r| matches!(r.owner, crate::formulate::constraints::RowOwner::Loop(_)))
                || (moving_rotations(&b.system) && !b.system.constraints.is_empty()))
            .then(|| crate::formulate::implicit::curvature_tape(&b.system)),
            n_loads: load_params.len(),
            columns,
            check_only: false,
        }
    }

    fn view(&self) -> crate::solve::linear::LinearTapes<'_> {
        crate::solve::linear::LinearTapes {
            outputs: self.outputs.as_ref(),
            inputs: self.inputs.as_ref(),
            n_loads: self.n_loads,
            columns: self.columns.clone(),
            kinematics: self.kinematics.as_ref(),
            curvature: self.curvature.as_ref(),
        }
    }

    /// An interpreting evaluator of the model with these tapes, set up for a prepared run.
    fn dynamics(&self, b: &Built, pr: &Prepared) -> Dynamics {
        let mut dy =
            Dynamics::new(&b.system, &self.tapes, Backend::Interp, &b.model.name, &pr.p).expect("the interpreter needs no compiler");
        pr.configure(&mut dy);
        dy
    }
}

/// Does q̇ = N(q) u have N depending on q (ball and free joints)? Their linear models at
/// moving states need the kinematic terms.
fn moving_rotations(sys: &crate::formulate::System) -> bool {
    sys.dag.depends_on(&sys.qdot, |v| matches!(v, crate::eqn::Var::Q(_)))
}

/// Runs a floquet analysis: the periodic orbit, the Floquet modes and the multiblade model.
pub fn floquet(session: &Session, built: &[Option<Built>], analysis: usize) -> Result<crate::post::floquet::FloquetReport, Diagnostics> {
    floquet_run(session, built, analysis, false).map(|r| r.expect("a full run reports"))
}

/// A floquet analysis in full, or (`check_only`) its set-up: the start state, the period and
/// the blades, without the orbit (which `mbdc check` leaves to the run: it may take seconds).
fn floquet_run(
    session: &Session,
    built: &[Option<Built>],
    analysis: usize,
    check_only: bool,
) -> Result<Option<crate::post::floquet::FloquetReport>, Diagnostics> {
    use crate::solve::floquet::FloquetError;
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Floquet(fa) = &a.kind else {
        return Err(one(
            Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a Floquet analysis", a.name)).at(a.span, "here")
        ));
    };
    let hm = &program.models[a.model];
    let b = built[a.model].as_ref().expect("model built");
    let la = &fa.linearize;
    let in_analysis = |mut ds: Diagnostics| {
        ds.list = ds.list.into_iter().map(|d| if d.is_error() { d.also(a.span, "in this analysis") } else { d }).collect();
        ds
    };
    let pr = prepare(program, hm, b, &la.sets, &la.initial).map_err(in_analysis)?;
    let setup_tapes = LinearSetup::new(b, false);
    let mut dy = setup_tapes.dynamics(b, &pr);
    let model = &b.model;
    let rotor = fa.rotor.map(|j| {
        let tj = &model.joints[model.joint_of_hir[j]];
        (tj.q_offset, tj.u_offset)
    });
    let rotor_speed = rotor.map(|(_, u)| pr.y0[model.nq() + u]);
    let period = match (fa.period, rotor_speed) {
        (Some(t), _) => t,
        (None, Some(w)) if w != 0.0 => 2.0 * std::f64::consts::PI / w.abs(),
        _ => {
            return Err(one(Diagnostic::error(Code::NoRotor, "the rotor stands still: a rotor at rest has no period")
                .at(a.span, "this analysis")
                .hint("give the rotor a speed (`speed = W` with W ≠ 0), or write `period = T`")))
        }
    };
    let mut blades = Vec::new();
    for &hb in &fa.blades {
        let bi = model.body_of_hir[hb];
        let j = &model.joints[bi];
        let mut speeds: Vec<usize> = (j.u_offset..j.u_offset + j.kind.dof(model.space)).collect();
        if let Some(fi) = model.bodies[bi].flex {
            let f = &model.flexible[fi];
            speeds.extend(f.u_offset..f.u_offset + f.n);
        }
        blades.push(speeds);
    }
    let setup = crate::solve::floquet::Setup { period, steps: fa.steps, shoot: model.nq() == model.nu(), rotor, blades };
    let lt = setup_tapes.view();
    let result = if check_only {
        crate::solve::floquet::check(&mut dy, &b.system, &lt, &pr.y0, &setup).map(|_| None)
    } else {
        crate::solve::floquet::floquet(&mut dy, &b.system, &lt, &pr.y0, &setup).map(Some)
    };
    let f = result.map_err(|e| {
        let blade = |j: usize| fa.blades.get(j).map(|hb| hm.bodies[*hb].name.clone()).unwrap_or_default();
        one(match e {
            FloquetError::BladesDiffer(j) => Diagnostic::error(Code::BladesDiffer, format!("blade `{}` is not identical to blade `{}`", blade(j), blade(0)))
                .at(fa.blades_span.unwrap_or(a.span), "the blades of the multiblade transform")
                .note("the transform assumes blades with the same states and the same own mass matrix")
                .hint("give every blade the same mesh, modes, properties and joint; or leave out `blades` and read the Floquet modes"),
            FloquetError::BladeState(j) => Diagnostic::error(Code::BladesDiffer, format!("blade `{}` has no coordinates of its own", blade(j)))
                .at(fa.blades_span.unwrap_or(a.span), "the blades of the multiblade transform")
                .hint("a blade's states are its joint's free coordinates and its modal coordinates: make it flexible or free its joint"),
            FloquetError::NoOrbit(r) => Diagnostic::error(Code::NoPeriodicOrbit, "no periodic steady state found: shooting did not converge")
                .at(a.span, "this analysis")
                .note(format!("after 12 Newton iterations |x(T) − x(0)| = {r:.3e}"))
                .hint("start closer to the orbit (`initial …`), add damping, or check that the model is periodic with this period"),
            FloquetError::Integration(t, why) => Diagnostic::error(Code::NoPeriodicOrbit, format!("the integration over the period stopped near t = {t:.4} s"))
                .at(a.span, "this analysis")
                .note(why),
            FloquetError::Partition => Diagnostic::error(Code::NoPeriodicOrbit, "the independent coordinates change along the orbit")
                .at(a.span, "this analysis")
                .hint("the constraint rows' pivots moved: a closed loop passes near a singular position on this orbit"),
            FloquetError::Linear(_) => Diagnostic::error(Code::NotAnEquilibrium, "the linear model along the orbit cannot be formed")
                .at(a.span, "this analysis")
                .hint("periodic analyses run models whose active constraint rows are drives (closed loops moving along the orbit are not supported)"),
        })
    })?;
    Ok(f.map(|f| crate::post::floquet::report(&a.name, model, &f, period, rotor_speed)))
}

/// The linear model of a linearize (or Campbell) analysis, with extra parameter values.
fn linear_model(
    session: &Session,
    built: &[Option<Built>],
    analysis: usize,
    la: &hir::LinearizeAnalysis,
    extra: &[hir::ParamSet],
    setup: &LinearSetup,
) -> Result<crate::post::linear::LinearReport, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let mut sets = la.sets.clone();
    sets.extend(extra.iter().cloned());
    let hm = &program.models[a.model];
    let b = built[a.model].as_ref().expect("model built");
    let in_analysis = |mut ds: Diagnostics| {
        ds.list = ds.list.into_iter().map(|d| if d.is_error() { d.also(a.span, "in this analysis") } else { d }).collect();
        ds
    };
    let (mut dy, y) = match la.about {
        hir::Start::Equilibrium => {
            let settings = crate::solve::equilibrium::Settings { time: la.time, ..Default::default() };
            // Driven joints keep their rates: about a driven constant speed the operating point
            // is the steady state (a relative equilibrium), not the state at rest.
            let pr = prepare(program, hm, b, &sets, &la.initial).map_err(in_analysis)?;
            let nq = b.system.nq;
            let u = drive_speeds(b, &pr.y0);
            let mut dy = setup.dynamics(b, &pr);
            let eq = crate::solve::equilibrium::solve_steady(&mut dy, &b.system, &b.model, &pr.y0[..nq], &u, &settings)
                .map_err(|d| in_analysis(one(d)))?;
            let mut y = eq.q.clone();
            y.extend(u);
            (dy, y)
        }
        hir::Start::Given => {
            let pr = prepare(program, hm, b, &sets, &la.initial).map_err(in_analysis)?;
            let mut dy = setup.dynamics(b, &pr);
            if la.trajectory && la.time > 0.0 && !setup.check_only {
                // The motion from the start state up to the operating time (DOP853, tight).
                let settings = crate::solve::rk::Settings {
                    method: hir::Method::Dop853,
                    control: crate::solve::StepControl {
                        rtol: 1e-10,
                        atol: 1e-12,
                        t_end: la.time,
                        max_step: la.time,
                        first_step: None,
                        max_steps: 10_000_000,
                    },
                };
                let mut at = None;
                let (_, r) = crate::solve::rk::integrate(&mut dy, &pr.y0, &settings, &[la.time], |_, _, y| at = Some(y.to_vec()));
                match (r, at) {
                    (Ok(()), Some(y)) => (dy, y),
                    _ => {
                        return Err(one(Diagnostic::error(
                            Code::StepSizeTooSmall,
                            "the motion to the operating point could not be integrated",
                        )
                        .at(a.span, "this analysis")
                        .hint("check the model with a `simulate` analysis up to the same time")))
                    }
                }
            } else {
                (dy, pr.y0)
            }
        }
    };
    let tapes = setup.view();
    let lin = crate::solve::linear::linearize(&mut dy, &b.system, la.time, &y, &tapes).map_err(|e| {
        let msg = match e {
            crate::solve::linear::LinearError::Accelerations => {
                "the accelerations at the operating point cannot be found (the constraints are singular there)"
            }
            crate::solve::linear::LinearError::SingularMass => {
                "the mass matrix of the independent coordinates is singular at the operating point"
            }
            crate::solve::linear::LinearError::MovingLoop => {
                "a motion input cannot be linearized through a closed loop that moves: its rate and acceleration columns are formed only at rest or in open trees; linearize at rest, or load the joint with a `torque(…)`/`force(…)` input instead"
            }
            crate::solve::linear::LinearError::MovingRotation => {
                "a motion input cannot be linearized with moving ball or free joints and constraint rows: its rate and acceleration columns are formed only at rest or without constraints; linearize at rest, or use a `torque(…)`/`force(…)` input instead"
            }
            crate::solve::linear::LinearError::Eigen => "the eigenvalues of the linear model could not be computed",
        };
        one(Diagnostic::error(Code::NotAnEquilibrium, msg).at(a.span, "this analysis"))
    })?;
    // A linear model about a point that is not a steady state misleads: report it (a point
    // of a trajectory is not one by design).
    if !la.trajectory && lin.udot.iter().any(|v| v.abs() > 1e-6) {
        let worst = (0..lin.udot.len()).max_by(|i, j| lin.udot[*i].abs().total_cmp(&lin.udot[*j].abs())).unwrap_or(0);
        return Err(one(Diagnostic::error(
            Code::NotAnEquilibrium,
            "the operating point is not a steady state: the model accelerates there",
        )
        .at(a.span, "this analysis")
        .note(format!("`{}` accelerates at {:.4} {} per second", b.model.speeds[worst].name, lin.udot[worst], b.model.speeds[worst].unit))
        .hint("linearize about a static equilibrium (`about = equilibrium`, the default) or a state of constant speed")));
    }
    Ok(crate::post::linear::report(&a.name, &b.model, &b.system, la.time, &y, &lin))
}

/// Solves an equilibrium analysis in memory.
pub fn equilibrium(session: &Session, built: &[Option<Built>], analysis: usize) -> Result<crate::post::EquilibriumReport, Diagnostics> {
    let program = session.program.as_ref().expect("compiled program");
    let a = &program.analyses[analysis];
    let AnalysisKind::Equilibrium(eqa) = &a.kind else {
        return Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not an equilibrium", a.name)).at(a.span, "here")));
    };
    let hm = &program.models[a.model];
    let b = built[a.model].as_ref().expect("model built");
    let start = std::time::Instant::now();
    let settings = crate::solve::equilibrium::Settings { time: eqa.time, tolerance: eqa.tolerance, max_iterations: eqa.max_iterations };
    let (pr, mut dy, eq) = solve_equilibrium(program, hm, b, &eqa.sets, &eqa.initial, &settings).map_err(|mut ds| {
        ds.list = ds.list.into_iter().map(|d| if d.is_error() { d.also(a.span, "in this analysis") } else { d }).collect();
        ds
    })?;
    let sys = &b.system;
    let model = &b.model;
    let mut y = eq.q.clone();
    // The speeds of the steady state (driven joints at their rate).
    y.extend(drive_speeds(b, &pr.y0));
    let zeros = vec![0.0; sys.nu];
    let mut outs = vec![0.0; sys.columns.len()];
    dy.outputs_with(eqa.time, &y, &zeros, &eq.lambda, &mut outs);
    let var = |v: crate::eqn::Var| match v {
        crate::eqn::Var::Q(i) => eq.q[i as usize],
        crate::eqn::Var::P(i) => pr.p.get(i as usize).copied().unwrap_or(0.0),
        crate::eqn::Var::Time => eqa.time,
        crate::eqn::Var::Lambda(i) => eq.lambda[i as usize],
        _ => 0.0,
    };
    let coordinates = model
        .coordinates
        .iter()
        .zip(&eq.q)
        .map(|(c, v)| crate::post::Quantity { name: c.name.clone(), value: *v, unit: c.unit.clone() })
        .collect();
    let constraint_forces = sys
        .constraints
        .rows
        .iter()
        .zip(&eq.lambda)
        .map(|(r, l)| {
            // Rows of a length carry a force, rows of an angle or a direction a moment.
            let unit = if r.unit == "m" { "N" } else { "N*m" };
            // Drives report the force they apply (−λ); loop rows their multiplier; stops
            // their contact force (≥ 0).
            let value = if matches!(r.owner, crate::formulate::constraints::RowOwner::Drive(_)) { -l } else { *l };
            crate::post::Quantity { name: format!("{} ({})", r.element, r.what), value, unit: unit.into() }
        })
        .collect();
    let mut spring_forces = Vec::new();
    for (i, (name, len, force)) in sys.springs.iter().enumerate() {
        let v = sys.dag.eval(&[*len, *force], var);
        let rot =
            matches!(&model.springs[i].kind, crate::model::SpringKind::Joint { joint, .. } if model.joints[*joint].kind.is_rotational());
        spring_forces.push(crate::post::Quantity {
            name: format!("{name}.force"),
            value: v[1],
            unit: if rot { "N*m" } else { "N" }.into(),
        });
        spring_forces.push(crate::post::Quantity {
            name: format!("{name}.length"),
            value: v[0],
            unit: if rot { "rad" } else { "m" }.into(),
        });
    }
    let outputs = sys
        .columns
        .iter()
        .zip(&outs)
        .map(|(c, v)| crate::post::Quantity { name: c.name.clone(), value: *v, unit: c.unit.clone() })
        .collect();
    Ok(crate::post::EquilibriumReport {
        analysis: a.name.clone(),
        model: hm.name.clone(),
        file: session.root.map(|r| session.sources.get(r).name.clone()).unwrap_or_default(),
        status: crate::solve::Status::Ok,
        iterations: eq.iterations,
        residual: eq.residual,
        constraint_residual: eq.constraint_residual,
        stable: eq.stable,
        time: eqa.time,
        params: hm.params.iter().map(|pr| pr.name.clone()).zip(pr.p.iter().copied()).collect(),
        coordinates,
        constraint_forces,
        spring_forces,
        outputs,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Whether model `i` needs its equations of motion: it does unless it has flexible bodies and
/// only `modes` analyses use it (those need the finite-element models alone).
pub fn needs_equations(program: &Program, i: usize) -> bool {
    let flexible = program.models[i].bodies.iter().any(|b| b.flexible.is_some());
    !flexible || program.analyses.iter().any(|a| a.model == i && !matches!(a.kind, AnalysisKind::Modes(_)))
}

/// Builds every model of a compiled program (diagnostics of failures go to the session).
pub fn build_all(session: &mut Session) -> Vec<Option<Built>> {
    let Some(program) = &session.program else { return Vec::new() };
    let mut out = Vec::new();
    for i in 0..program.models.len() {
        if !needs_equations(program, i) {
            out.push(None);
            continue;
        }
        match build(program, i) {
            Ok(b) => out.push(Some(b)),
            Err(d) => {
                session.diags.extend(d);
                out.push(None);
            }
        }
    }
    session.diags.suppress_lints_after_errors();
    out
}

/// The text `mbdc eqs` prints for a model: emitted Rust, or the equation dump.
pub fn equations_text(b: &Built, rust: bool) -> String {
    if rust {
        return b.tapes.emit(&b.model.name);
    }
    let mut roots = Vec::new();
    let nu = b.system.nu;
    for i in 0..nu {
        for j in 0..=i {
            roots.push((format!("M[{i},{j}]"), b.system.mass[crate::formulate::System::mass_index(i, j)]));
        }
    }
    for (i, f) in b.system.qdot.iter().enumerate() {
        roots.push((format!("qdot[{i}]"), *f));
    }
    for (i, f) in b.system.udot.iter().enumerate() {
        roots.push((format!("udot[{i}]"), *f));
    }
    let cons = &b.system.constraints;
    for (r, n) in cons.phi.iter().enumerate() {
        roots.push((format!("phi[{r}]"), *n));
    }
    for r in 0..cons.len() {
        for k in 0..nu {
            roots.push((format!("G[{r},{k}]"), cons.jac_u[r * nu + k]));
        }
    }
    for (r, n) in cons.gamma.iter().enumerate() {
        roots.push((format!("gamma[{r}]"), *n));
    }
    for (c, n) in b.system.columns.iter().zip(&b.system.outputs) {
        roots.push((format!("y[{}]", c.name), *n));
    }
    let mut s = format!("# model {}: {} coordinates, {} speeds, {} parameters\n", b.model.name, b.system.nq, nu, b.system.np);
    for (r, row) in cons.rows.iter().enumerate() {
        s.push_str(&format!("# phi{r} = {} ({}) [{}]; lambda[{r}] its multiplier\n", row.element, row.what, row.unit));
    }
    for (i, c) in b.model.coordinates.iter().enumerate() {
        s.push_str(&format!("# q{i} = {} [{}]\n", c.name, c.unit));
    }
    for (i, c) in b.model.speeds.iter().enumerate() {
        s.push_str(&format!("# u{i} = {} [{}]\n", c.name, c.unit));
    }
    for (i, p) in b.model.params.iter().enumerate() {
        s.push_str(&format!("# p{i} = {} [{}]\n", p.name, p.dim.si_unit()));
    }
    s.push_str(&crate::eqn::print::dump(&b.system.dag, &roots));
    s
}
