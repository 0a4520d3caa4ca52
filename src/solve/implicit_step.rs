//! The step loop of the implicit integrators (generalized-α and BDF2): the retry ladder of a
//! step whose Newton iteration does not converge, step reduction down to round-off, the
//! step-size control on the method's local error estimate, and the failure report. Each
//! method supplies its Newton solve, its error estimate and how it takes an accepted step.

use super::dynamics::Dynamics;
use super::gen_alpha::{Sample, Worst};
use super::rk::{Stats, StopReason};
use super::StepControl;

/// One implicit method stepping from its current point.
pub(super) trait Stepper {
    /// Newton's method for a step of `h` from `t` into the trial point; `fresh`: a new
    /// iteration matrix every iteration, `iters`: the most iterations. `Err`: the largest
    /// residual when it did not converge.
    fn attempt(&mut self, dy: &mut Dynamics, t: f64, h: f64, fresh: bool, iters: usize) -> Result<(), Worst>;

    /// The scaled local error of the converged trial step of `h` (1 = the tolerance) and the
    /// order of the method it was taken with.
    fn error(&self, dy: &Dynamics, h: f64) -> (f64, f64);

    /// Takes the trial step of `h` from `t`: the samples within it are delivered, then the
    /// trial point becomes the current one.
    #[allow(clippy::too_many_arguments)]
    fn accept(
        &mut self,
        dy: &mut Dynamics,
        t: f64,
        h: f64,
        samples: &[f64],
        next: &mut usize,
        t_end: f64,
        sample: &mut impl FnMut(&mut Dynamics, Sample),
    );

    /// The current state \[q; u\].
    fn state(&self) -> Vec<f64>;
}

/// The outcome of an implicit run: on an early stop, why, and for a step that did not
/// converge, its largest residual.
pub type Outcome = (Stats, Result<(), (StopReason, Option<Worst>)>);

/// The retry ladder of one step of `h`: modified Newton with 8 iterations; then half the step;
/// then a fresh matrix every iteration (12 iterations); then 25 iterations. Returns the step
/// last tried and, when even the last rung failed, its largest residual.
fn ladder(dy: &mut Dynamics, stepper: &mut impl Stepper, stats: &mut Stats, t: f64, h: f64) -> (f64, Result<(), Worst>) {
    let mut rung = 0;
    let mut h_try = h;
    loop {
        let (fresh, iters) = match rung {
            0 | 1 => (false, 8),
            2 => (true, 12),
            _ => (true, 25),
        };
        match stepper.attempt(dy, t, h_try, fresh, iters) {
            Ok(()) => return (h_try, Ok(())),
            Err(worst) => {
                stats.rejected_steps += 1;
                rung += 1;
                if rung == 1 {
                    h_try *= 0.5;
                }
                if rung > 3 {
                    return (h_try, Err(worst));
                }
            }
        }
    }
}

/// Steps from t = 0 (the samples at 0 already taken, `next` the first one left) to the end
/// time of `control`, with the fixed `step` or, when `None`, step-size control from the first
/// step `h`. `evals0`: the evaluation count at the start of the run.
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    dy: &mut Dynamics,
    stepper: &mut impl Stepper,
    control: &StepControl,
    step: Option<f64>,
    mut h: f64,
    samples: &[f64],
    mut next: usize,
    evals0: u64,
    mut sample: impl FnMut(&mut Dynamics, Sample),
) -> Outcome {
    let mut stats = Stats::default();
    let adaptive = step.is_none();
    let t_end = control.t_end;
    let mut t = 0.0;
    while t < t_end * (1.0 - 1e-14) {
        if stats.steps >= control.max_steps {
            stats.function_evaluations = dy.evals - evals0;
            let steps = stats.steps;
            return (stats, Err((StopReason::TooManySteps { t, steps }, None)));
        }
        let mut hs = h.min(t_end - t);
        // Do not leave a sliver of a step before the end.
        if t_end - t - hs < 1e-9 * hs {
            hs = t_end - t;
        }
        let (h_try, outcome) = ladder(dy, stepper, &mut stats, t, hs);
        if let Err(wr) = outcome {
            if adaptive && h_try > 1e-12 * t.max(1.0) {
                h = h_try * 0.25;
                continue;
            }
            stats.function_evaluations = dy.evals - evals0;
            return (stats, Err((StopReason::StepTooSmall { t, h: h_try, fault: None, y: stepper.state() }, Some(wr))));
        }
        if adaptive {
            let (err, order) = stepper.error(dy, h_try);
            let fac = (0.9 * err.max(1e-10).powf(-1.0 / (order + 1.0))).clamp(0.2, 2.0);
            if err > 1.0 {
                stats.rejected_steps += 1;
                h = h_try * fac;
                continue;
            }
            h = (h_try * fac).min(control.max_step);
        }
        let tnew = t + h_try;
        stepper.accept(dy, t, h_try, samples, &mut next, t_end, &mut sample);
        t = if (tnew - t_end).abs() < 1e-9 * h_try { t_end } else { tnew };
        stats.steps += 1;
        if let Some(fixed) = step {
            h = fixed;
        }
    }
    stats.function_evaluations = dy.evals - evals0;
    (stats, Ok(()))
}
