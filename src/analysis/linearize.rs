//! `linearize`: the exact linear model (M, C, K and A, B, C, D) about an operating point — the
//! static or steady equilibrium, the start state, or a point of the trajectory — with its
//! eigenvalues; results in NAME.json, NAME_A.csv and NAME.m. Campbell diagrams and Floquet
//! analyses build on the same linear model.

use super::compiled::{Built, Compiled, Needs};
use super::start::{built, prepare_with, residual_tapes, steady_speeds, Prepared};
use super::{in_analysis, one, written, Analysis, Command, Outcome, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::linear::{self as report, LinearReport};
use crate::sema::hir::{self, AnalysisKind};
use crate::solve::dynamics::Dynamics;
use crate::solve::linear::{LinearError, LinearTapes};

/// The `linearize` kind.
pub struct Linearize;

impl Analysis for Linearize {
    fn keyword(&self) -> &'static str {
        "linearize"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim, Command::Linearize]
    }

    fn needs(&self, _a: &hir::Analysis) -> Needs {
        Needs { residual: true, linear: true, ..Needs::EQUATIONS }
    }

    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic> {
        let a = &c.program.analyses[analysis];
        let AnalysisKind::Linearize(la) = &a.kind else { return Vec::new() };
        linear_model(c, a, la, &[], Mode::Check).err().map(|d| d.list).unwrap_or_default()
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        let a = &c.program.analyses[analysis];
        written(
            a,
            &opts.output,
            || linearize(c, analysis),
            |r| format!("{}: {} states", r.analysis, r.states.len()),
            report::table,
            report::write,
        )
    }
}

/// How far a linear model is computed.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    /// In full.
    Run,
    /// What `mbdc check` verifies: a trajectory's operating point is not integrated to (the
    /// start state stands in for it), so the check of any model stays bounded in time while
    /// the set-up errors are all found.
    Check,
}

/// Runs a linearize analysis in memory: the operating point (the static equilibrium, or the
/// start state as given), the exact linear model there and its eigenvalues.
pub fn linearize(c: &Compiled, analysis: usize) -> Result<LinearReport, Diagnostics> {
    let a = &c.program.analyses[analysis];
    let AnalysisKind::Linearize(la) = &a.kind else {
        return Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a linearization", a.name)).at(a.span, "here")));
    };
    linear_model(c, a, la, &[], Mode::Run)
}

/// The Jacobian tapes of a model built for linear analyses (an internal error otherwise).
pub(super) fn linear_tapes(b: &Built, with_outputs: bool) -> Result<LinearTapes<'_>, Diagnostics> {
    b.linear_tapes(with_outputs).ok_or_else(|| {
        one(Diagnostic::error(Code::InternalError, format!("model `{}` was built without its linear-model equations", b.model.name))
            .hint("this is a bug in mbdc: an analysis did not state that it needs them; please report it with the model"))
    })
}

/// The operating point of a linear model: the steady state (`about = equilibrium`), or the
/// start state, or (for a `trajectory` point at `time` > 0) the motion integrated there.
fn operating_point(
    c: &Compiled,
    a: &hir::Analysis,
    la: &hir::LinearizeAnalysis,
    sets: &[hir::ParamSet],
    fixed: &[(usize, f64)],
    mode: Mode,
) -> Result<(Dynamics, Vec<f64>), Diagnostics> {
    let hm = &c.program.models[a.model];
    let b = built(c, a)?;
    let pr: Prepared = prepare_with(&c.program, hm, b, sets, fixed, &la.initial).map_err(|d| in_analysis(a, d))?;
    let mut dy = pr.interpreter(b, residual_tapes(b)?);
    match la.about {
        hir::Start::Equilibrium => {
            let settings = crate::solve::equilibrium::Settings { time: la.time, ..Default::default() };
            // Driven joints keep their rates: about a driven constant speed the operating point
            // is the steady state (a relative equilibrium), not the state at rest.
            let (nq, nu) = (b.system.nq, b.system.nu);
            if la.steady {
                // The controller's trim: the turning joints' speeds and the states solved for.
                let found = super::steady::trim(&mut dy, b, &pr.y0, &la.turning, &settings).map_err(|d| in_analysis(a, one(d)))?;
                return Ok((dy, found.y));
            }
            let (u, held) = steady_speeds(b, &pr.y0, &la.turning);
            let eq = crate::solve::equilibrium::solve_turning(&mut dy, &b.system, &b.model, &pr.y0[..nq], &u, &held, &settings)
                .map_err(|d| in_analysis(a, one(d)))?;
            let mut y = eq.q;
            y.extend(u);
            y.extend(&pr.y0[nq + nu..]);
            Ok((dy, y))
        }
        hir::Start::Given if la.trajectory && la.time > 0.0 && mode == Mode::Run => {
            // The motion from the start state up to the operating time (DOP853, tight).
            let control = crate::solve::StepControl {
                rtol: 1e-10,
                atol: 1e-12,
                t_end: la.time,
                max_step: la.time,
                first_step: None,
                max_steps: 10_000_000,
            };
            let settings = crate::solve::rk::Settings { method: crate::kinds::Method::Dop853, control };
            let mut at = None;
            let (_, r) = crate::solve::rk::integrate(&mut dy, &pr.y0, &settings, &[la.time], |_, _, y| at = Some(y.to_vec()));
            match (r, at) {
                (Ok(()), Some(y)) => Ok((dy, y)),
                (r, _) => {
                    let why = match r {
                        Err(e) => format!("the motion stopped: {}", crate::solve::stop_diagnostic(&b.system, &b.model, &e).message),
                        Ok(()) => format!("the integration ended without reaching t = {} s", la.time),
                    };
                    Err(one(Diagnostic::error(Code::MotionNotIntegrated, "the motion to the operating point could not be integrated")
                        .at(a.span, "this analysis")
                        .note(why)
                        .hint("check the model with a `simulate` analysis up to the same time")))
                }
            }
        }
        hir::Start::Given => Ok((dy, pr.y0)),
    }
}

/// The diagnostic of a linear model that cannot be formed.
pub(super) fn linear_error(a: &hir::Analysis, e: LinearError) -> Diagnostic {
    let (code, msg) = match e {
        LinearError::Accelerations => {
            (Code::LinearizationFailed, "the accelerations at the operating point cannot be found (the constraints are singular there)")
        }
        LinearError::SingularMass => (Code::LinearizationFailed, "the mass matrix of the independent coordinates is singular at the operating point"),
        LinearError::MovingLoop => (
            Code::InputNotLinearizable,
            "a motion input cannot be linearized through a closed loop that moves: its rate and acceleration columns are formed only at rest or in open trees; linearize at rest, or load the joint with a `torque(…)`/`force(…)` input instead",
        ),
        LinearError::MovingRotation => (
            Code::InputNotLinearizable,
            "a motion input cannot be linearized with moving ball or free joints and constraint rows: its rate and acceleration columns are formed only at rest or without constraints; linearize at rest, or use a `torque(…)`/`force(…)` input instead",
        ),
        LinearError::Eigen => (Code::LinearizationFailed, "the eigenvalues of the linear model could not be computed"),
        LinearError::States => (
            Code::LinearizationFailed,
            "a model with controller states is linearized at rest or in open trees, without motion inputs: a moving closed loop or a motion input with `state` declarations is not supported yet",
        ),
    };
    Diagnostic::error(code, msg).at(a.span, "this analysis")
}

/// The linear model of a linearize (or Campbell) analysis `a` with its settings `la` and
/// extra parameter values.
pub(super) fn linear_model(
    c: &Compiled,
    a: &hir::Analysis,
    la: &hir::LinearizeAnalysis,
    extra: &[hir::ParamSet],
    mode: Mode,
) -> Result<LinearReport, Diagnostics> {
    linear_model_with(c, a, la, extra, &[], mode)
}

/// [`linear_model`] with parameters fixed to numbers (a sweep's case: `(parameter, value)`,
/// SI), which take precedence over the sets.
pub(super) fn linear_model_with(
    c: &Compiled,
    a: &hir::Analysis,
    la: &hir::LinearizeAnalysis,
    extra: &[hir::ParamSet],
    fixed: &[(usize, f64)],
    mode: Mode,
) -> Result<LinearReport, Diagnostics> {
    let mut sets = la.sets.clone();
    sets.extend(extra.iter().cloned());
    let b = built(c, a)?;
    let (mut dy, y) = operating_point(c, a, la, &sets, fixed, mode)?;
    let tapes = linear_tapes(b, true)?;
    let lin = crate::solve::linear::linearize(&mut dy, &b.system, la.time, &y, &tapes).map_err(|e| one(linear_error(a, e)))?;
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
    Ok(report::report(&a.name, &b.model, &b.system, la.time, &y, &lin))
}
