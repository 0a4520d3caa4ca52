//! `floquet`: the periodic orbit of a model with a rotor (by shooting), its monodromy matrix
//! from exact linearizations along the orbit, the Floquet modes and the multiblade model;
//! results in NAME.json and NAME.csv.

use super::compiled::{Compiled, Needs};
use super::linearize::linear_tapes;
use super::progress::FloquetBar;
use super::start::{built, prepare, residual_tapes};
use super::{in_analysis, one, written, Analysis, Command, Outcome, RunOptions};
use crate::backend::Backend;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::floquet::{self as report, FloquetReport};
use crate::sema::hir::{self, AnalysisKind};
use crate::solve::dynamics::Dynamics;
use crate::solve::floquet::{FloquetError, Setup, Stage};

/// The `floquet` kind.
pub struct Floquet;

impl Analysis for Floquet {
    fn keyword(&self) -> &'static str {
        "floquet"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim, Command::Linearize]
    }

    fn needs(&self, _a: &hir::Analysis) -> Needs {
        Needs { residual: true, linear: true, ..Needs::EQUATIONS }
    }

    /// The set-up: the start state, the period and the blades, without the orbit (which may
    /// take seconds).
    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic> {
        floquet_run(c, analysis, Run::Check).err().map(|d| d.list).unwrap_or_default()
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        let a = &c.program.analyses[analysis];
        written(
            a,
            &opts.output,
            || {
                let mut bar = FloquetBar::new(opts.progress, &a.name);
                let r = floquet_run(c, analysis, Run::Full(&mut |stage| bar.show(stage)));
                bar.finish();
                r?.ok_or_else(|| no_result(c, analysis))
            },
            |r| format!("{}: {} Floquet modes", r.analysis, r.modes.len()),
            report::table,
            report::write,
        )
    }
}

/// Runs a floquet analysis in memory: the periodic orbit, the Floquet modes and the
/// multiblade model.
pub fn floquet(c: &Compiled, analysis: usize) -> Result<FloquetReport, Diagnostics> {
    floquet_reporting(c, analysis, &mut |_| ())
}

/// [`floquet`], telling `report` where the run is as it goes (each shooting pass's steps over
/// the period, then the azimuth steps), as the command line's progress bar is told.
pub fn floquet_reporting(c: &Compiled, analysis: usize, report: &mut dyn FnMut(Stage)) -> Result<FloquetReport, Diagnostics> {
    floquet_run(c, analysis, Run::Full(report))?.ok_or_else(|| no_result(c, analysis))
}

/// E0799 for a full run that returned no report (a bug).
fn no_result(c: &Compiled, analysis: usize) -> Diagnostics {
    let a = &c.program.analyses[analysis];
    one(Diagnostic::error(Code::InternalError, "the Floquet analysis returned no result").at(a.span, "this analysis"))
}

/// How far a Floquet analysis runs.
enum Run<'r> {
    /// The set-up only (`mbdc check`).
    Check,
    /// In full, telling the reporter where it is (the orbit can take minutes).
    Full(&'r mut dyn FnMut(Stage)),
}

/// The diagnostic of a failed Floquet analysis.
fn floquet_error(a: &hir::Analysis, fa: &hir::FloquetAnalysis, hm: &hir::Model, e: FloquetError) -> Diagnostic {
    let blade = |j: usize| fa.blades.get(j).map(|hb| hm.bodies[*hb].name.clone()).unwrap_or_default();
    match e {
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
        FloquetError::Integration(t, why) => {
            Diagnostic::error(Code::MotionNotIntegrated, format!("the integration over the period stopped near t = {t:.4} s"))
                .at(a.span, "this analysis")
                .note(why)
        }
        FloquetError::Partition => Diagnostic::error(Code::NoPeriodicOrbit, "the independent coordinates change along the orbit")
            .at(a.span, "this analysis")
            .hint("the constraint rows' pivots moved: a closed loop passes near a singular position on this orbit"),
        FloquetError::Linear(_) => Diagnostic::error(Code::LinearizationFailed, "the linear model along the orbit cannot be formed")
            .at(a.span, "this analysis")
            .hint("periodic analyses run models whose active constraint rows are drives (closed loops moving along the orbit are not supported)"),
    }
}

/// A floquet analysis in full, or (`Run::Check`) its set-up: the start state, the period and
/// the blades, without the orbit (which `mbdc check` leaves to the run: it may take seconds).
fn floquet_run(c: &Compiled, analysis: usize, run: Run) -> Result<Option<FloquetReport>, Diagnostics> {
    let program = &c.program;
    let a = &program.analyses[analysis];
    let AnalysisKind::Floquet(fa) = &a.kind else {
        return Err(one(
            Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a Floquet analysis", a.name)).at(a.span, "here")
        ));
    };
    let hm = &program.models[a.model];
    let b = built(c, a)?;
    if let Some(s) = b.model.states.first() {
        return Err(one(Diagnostic::error(
            Code::StatesUnsupported,
            format!("a Floquet analysis of model `{}` with controller states is not supported yet", b.model.name),
        )
        .at(a.span, "this analysis")
        .also(s.span, "a controller state")
        .hint(
            "linearize at points of the orbit (`linearize` with `about = trajectory`), or leave the controller out of the periodic model",
        )));
    }
    let la = &fa.linearize;
    let pr = prepare(program, hm, b, &la.sets, &la.initial).map_err(|d| in_analysis(a, d))?;
    // The orbit's integrations are most of the run (DOP853 at rtol 1e-11: about 10⁴ evaluations
    // of the dynamics per period and Newton step), so a run compiles the tapes with Cranelift,
    // which computes the interpreter's bits (tests/backends.rs) about 5 times faster; `mbdc
    // check`, which forms only the start, and a target Cranelift cannot compile for, interpret.
    let tapes = residual_tapes(b)?;
    let compiled =
        if matches!(run, Run::Check) { None } else { Dynamics::new(&b.system, tapes, Backend::Cranelift, &b.model.name, &pr.p).ok() };
    let mut dy = match compiled {
        Some(mut d) => {
            pr.configure(&mut d);
            d
        }
        None => pr.interpreter(b, tapes),
    };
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
    // A blade's states: its joint's free speeds and its modal coordinates.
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
    let setup = Setup { period, steps: fa.steps, shoot: model.nq() == model.nu(), rotor, blades };
    let lt = linear_tapes(b, false)?;
    let result = match run {
        Run::Check => crate::solve::floquet::check(&mut dy, &b.system, &lt, &pr.y0, &setup).map(|_| None),
        Run::Full(report) => crate::solve::floquet::floquet(&mut dy, &b.system, &lt, &pr.y0, &setup, report).map(Some),
    };
    let f = result.map_err(|e| one(floquet_error(a, fa, hm, e)))?;
    Ok(f.map(|f| report::report(&a.name, model, &f, period, rotor_speed)))
}
