//! The steady state of a model with a controller (`start = steady(turning = J)`, `about =
//! steady(turning = J)`): every speed constant — the turning rotor's included, which is
//! solved for — every controller state constant, the structure in balance and the inflow of
//! every `aero` element steady. It is the operating point aeroelastic codes trim to
//! (OpenFAST's steady-state solve, HAWCStab2's operational data): for a turbine under its
//! controller, the rotor speed, the pitch, the generator torque and the deflections for a
//! wind speed.
//!
//! The solve is nested. The outer unknowns are few: the speeds of the turning joints and the
//! controller states (`state` declarations, not the inflow states); the outer equations are
//! the turning joints' accelerations and the controller states' rates, u̇ᵢ = 0 and ż = 0.
//! Each evaluation of them solves, for those speeds and states, the inner problem that
//! `equilibrium(turning = …)` solves — the deflected steady state with the rotor held at its
//! speed (Newton on the static residual with the exact tangent) — with the inflow states set
//! to their steady values before and after it (two passes: the deflection changes the inflow
//! only slightly). The outer Jacobian is taken by forward differences and the Newton step
//! solved in the least-squares sense (SVD), which leaves alone a controller state that
//! nothing at the point depends on (an integrator held at its limit: the pitch integral
//! below rated wind). A first attempt that iterated on all the states at once stalled on the
//! 5-MW rotor: the weak tangential induction of the root stations made that Jacobian
//! ill-conditioned, which the inner solves keep out of the outer one.

use super::compiled::Built;
use super::start::{steady_inflow_at, steady_speeds};
use crate::diag::{Code, Diagnostic};
use crate::solve::dynamics::Dynamics;
use crate::solve::equilibrium::{self, Settings};
use nalgebra::{DMatrix, DVector};

/// The largest number of outer Newton iterations.
const MAX_ITERATIONS: usize = 40;

/// The steady state: y = \[q; u; z\], with the iterations it took.
#[derive(Clone, Debug)]
pub struct Steady {
    pub y: Vec<f64>,
    pub iterations: usize,
}

/// The outer problem: which speeds and states are unknowns, and the state they live in.
struct Trim<'a> {
    b: &'a Built,
    settings: Settings,
    /// Indices of the turning joints' speeds in u.
    held: Vec<usize>,
    /// Indices of the controller states in z.
    controller: Vec<usize>,
    /// The current state: the start of every inner solve (its coordinates the last solution's).
    base: Vec<f64>,
}

impl Trim<'_> {
    fn unknowns(&self, y: &[f64]) -> Vec<f64> {
        let (nq, nu) = (self.b.system.nq, self.b.system.nu);
        self.held.iter().map(|&i| y[nq + i]).chain(self.controller.iter().map(|&k| y[nq + nu + k])).collect()
    }

    /// The state for the unknowns `x`, with the structure and inflow in their steady state, and
    /// the outer residual there: the turning joints' accelerations, the controller states'
    /// rates.
    fn evaluate(&self, dy: &mut Dynamics, x: &[f64]) -> Result<(Vec<f64>, Vec<f64>), Diagnostic> {
        let b = self.b;
        let (nq, nu) = (b.system.nq, b.system.nu);
        let off = nq + nu;
        let h = self.held.len();
        let mut y = self.base.clone();
        for (k, &i) in self.held.iter().enumerate() {
            y[nq + i] = x[k];
        }
        for (k, &z) in self.controller.iter().enumerate() {
            y[off + z] = x[h + k];
        }
        let t = self.settings.time;
        for _ in 0..2 {
            if !b.system.constraints.is_empty() {
                // The speeds the constraints tie to the turning joints (a gearbox's) follow them.
                let given: Vec<bool> = (0..nu).map(|i| self.held.contains(&i)).collect();
                crate::solve::constrained::assemble(dy, &b.system, &b.model, &mut y, &vec![true; nq], &given)?;
            }
            self.inflow(dy, &mut y)?;
            dy.hold_states(&y[off..]);
            let u = y[nq..off].to_vec();
            let eq = equilibrium::solve_turning(dy, &b.system, &b.model, &y[..nq], &u, &self.held, &self.settings)?;
            y[..nq].copy_from_slice(&eq.q);
        }
        self.inflow(dy, &mut y)?;
        let mut f = vec![0.0; y.len()];
        dy.rhs(t, &y, &mut f).map_err(|e| crate::solve::fault_diagnostic(&b.system, &b.model, &e, Some(t)))?;
        let r = self.held.iter().map(|&i| f[nq + i]).chain(self.controller.iter().map(|&k| f[off + k])).collect();
        Ok((y, r))
    }

    /// The inflow states at their steady values for the motion in `y`, found from zero
    /// induction as at the start of a run (`start::steady_inflow`): from the previous values
    /// the iteration can end on another root of a station's momentum balance (a root station's
    /// weak tangential induction has two), which the steady BEM solution does not take.
    fn inflow(&self, dy: &mut Dynamics, y: &mut [f64]) -> Result<(), Diagnostic> {
        let off = self.b.system.nq + self.b.system.nu;
        for a in &self.b.model.aeros {
            y[off + a.z_offset..off + a.z_offset + a.state_count()].iter_mut().for_each(|v| *v = 0.0);
        }
        steady_inflow_at(dy, self.b, self.settings.time, y, |_| true)
    }

    /// The controller states set, one at a time, where their own rate vanishes with the rest
    /// of the state `y` held (a Gauss–Seidel pass over the states, by bracketing and the
    /// Illinois false-position method): a lag or filter state lands on its target, a state
    /// that does not depend on itself (an integrator) is left. This keeps the rate limits out
    /// of the Newton iteration: a lag 3° off its target with a 10 ms time constant is at its
    /// rate limit, where its rate no longer depends on anything and the Newton step cannot
    /// move it.
    fn relax_states(&self, dy: &mut Dynamics, y: &mut [f64], bounds: &[(f64, f64)]) -> Result<(), Diagnostic> {
        let b = self.b;
        let off = b.system.nq + b.system.nu;
        let t = self.settings.time;
        let mut f = vec![0.0; y.len()];
        let mut rate = |dy: &mut Dynamics, y: &[f64], i: usize| -> Result<f64, Diagnostic> {
            dy.rhs(t, y, &mut f).map_err(|e| crate::solve::fault_diagnostic(&b.system, &b.model, &e, Some(t)))?;
            Ok(f[i])
        };
        for _ in 0..2 {
            for (c, &k) in self.controller.iter().enumerate() {
                let i = off + k;
                let (lo_z, hi_z) = bounds[self.held.len() + c];
                let (z0, g0) = (y[i], rate(dy, y, i)?);
                if g0 == 0.0 {
                    continue;
                }
                // Bracket: steps growing fourfold in the direction the rate drives the state,
                // within its limits, until the rate changes sign.
                let mut step = 1e-3 * z0.abs().max(1e-3) * g0.signum();
                let (mut a, mut ga) = (z0, g0);
                let mut bracket = None;
                for _ in 0..40 {
                    let z = (a + step).clamp(lo_z, hi_z);
                    y[i] = z;
                    let g = rate(dy, y, i)?;
                    if g * g0 < 0.0 {
                        bracket = Some((a, ga, z, g));
                        break;
                    }
                    if z == a || g == 0.0 {
                        break;
                    }
                    (a, ga) = (z, g);
                    step *= 4.0;
                }
                let Some((mut lo, mut glo, mut hi, mut ghi)) = bracket else {
                    y[i] = z0;
                    continue;
                };
                let mut side = 0;
                for _ in 0..100 {
                    let z = (lo * ghi - hi * glo) / (ghi - glo);
                    y[i] = z;
                    let g = rate(dy, y, i)?;
                    if g == 0.0 || (hi - lo).abs() <= 1e-14 * z.abs().max(1e-12) {
                        break;
                    }
                    if g.signum() == glo.signum() {
                        (lo, glo) = (z, g);
                        if side == -1 {
                            ghi *= 0.5;
                        }
                        side = -1;
                    } else {
                        (hi, ghi) = (z, g);
                        if side == 1 {
                            glo *= 0.5;
                        }
                        side = 1;
                    }
                }
            }
        }
        Ok(())
    }

    /// What the residual row `i` is, for the diagnostics.
    fn row_name(&self, i: usize, r: f64) -> String {
        let model = &self.b.model;
        let h = self.held.len();
        if i < h {
            let s = &model.speeds[self.held[i]];
            format!("`{}` accelerates at {} {} per second", s.name, crate::diag::num(r), s.unit)
        } else {
            format!("state `{}` changes at {} (SI) per second", model.states[self.controller[i - h]].name, crate::diag::num(r))
        }
    }
}

/// The steady state from the prepared start `y0` (assembled, its inflow steady), with the
/// joints `turning` free to find their speed. `dy` evaluates the model with its residual form.
pub fn trim(dy: &mut Dynamics, b: &Built, y0: &[f64], turning: &[usize], settings: &Settings) -> Result<Steady, Diagnostic> {
    let (_, held) = steady_speeds(b, y0, turning);
    let inflow: Vec<std::ops::Range<usize>> = b.model.aeros.iter().map(|a| a.z_offset..a.z_offset + a.state_count()).collect();
    let controller: Vec<usize> = (0..b.model.states.len()).filter(|k| !inflow.iter().any(|r| r.contains(k))).collect();
    let mut trim = Trim { b, settings: *settings, held, controller, base: y0.to_vec() };
    let mut x = trim.unknowns(y0);
    let n = x.len();
    // The controller states' anti-windup limits: the steady state lies within them (an
    // integrator pushed past its limit would give a command the limits clip).
    let limit = |node: Option<crate::eqn::NodeId>, dy: &Dynamics, none: f64| {
        node.map_or(none, |n| {
            b.system.dag.eval(&[n], |v| match v {
                crate::eqn::Var::P(i) => dy.param(i as usize),
                _ => 0.0,
            })[0]
        })
    };
    let h = trim.held.len();
    let bounds: Vec<(f64, f64)> = (0..n)
        .map(|j| match j.checked_sub(h) {
            Some(k) => {
                let s = &b.model.states[trim.controller[k]];
                (limit(s.min, dy, f64::NEG_INFINITY), limit(s.max, dy, f64::INFINITY))
            }
            None => (f64::NEG_INFINITY, f64::INFINITY),
        })
        .collect();
    // Typical sizes of the unknowns: their start values, at least 1e-3 (SI).
    let typical: Vec<f64> = x.iter().map(|v| v.abs().max(1e-3)).collect();
    let (mut y, mut r) = trim.evaluate(dy, &x)?;
    trim.base.clone_from(&y);
    let mut scale = vec![1.0; n];
    for it in 0..MAX_ITERATIONS {
        // The fast controller states onto their targets, then the state for them.
        trim.relax_states(dy, &mut y, &bounds)?;
        x = trim.unknowns(&y);
        // A state within round-off of a limit is on it (the hold tests the limit exactly).
        for j in h..n {
            for bound in [bounds[j].0, bounds[j].1] {
                if bound.is_finite() && (x[j] - bound).abs() <= 1e-12 * typical[j] {
                    x[j] = bound;
                }
            }
        }
        (y, r) = trim.evaluate(dy, &x)?;
        trim.base.clone_from(&y);
        // A state held at an anti-windup limit (there, its rate pushing outward is zero) stays:
        // its steady value is the limit. Moving it off would release the hold, so neither its
        // column nor its step is taken.
        let held: Vec<bool> = (0..n).map(|j| j >= h && r[j] == 0.0 && (x[j] == bounds[j].0 || x[j] == bounds[j].1)).collect();
        // The Jacobian by forward differences, each column from the current steady structure.
        let mut jac = DMatrix::<f64>::zeros(n, n);
        for j in (0..n).filter(|&j| !held[j]) {
            let step = 1e-5 * x[j].abs().max(typical[j]);
            let mut xp = x.clone();
            xp[j] += step;
            let (_, rp) = trim.evaluate(dy, &xp)?;
            for i in 0..n {
                jac[(i, j)] = (rp[i] - r[i]) / step;
            }
        }
        // Rows scaled by what a relative change of the unknowns does to them: |rᵢ|/scaleᵢ is
        // then the relative error of the unknowns that row stands for.
        for i in 0..n {
            let s = (0..n).map(|j| (jac[(i, j)] * x[j].abs().max(typical[j])).abs()).fold(0.0, f64::max);
            scale[i] = if s > 0.0 { s } else { 1.0 };
        }
        let merit = |r: &[f64]| r.iter().zip(&scale).map(|(v, s)| (v / s).abs()).fold(0.0, f64::max);
        let m0 = merit(&r);
        if m0 < 1e-10 {
            dy.hold_states(&y[b.system.nq + b.system.nu..]);
            return Ok(Steady { y, iterations: it });
        }
        let cols: Vec<f64> = (0..n).map(|j| x[j].abs().max(typical[j])).collect();
        let a = DMatrix::from_fn(n, n, |i, j| jac[(i, j)] * cols[j] / scale[i]);
        let rhs = DVector::from_fn(n, |i, _| -r[i] / scale[i]);
        let svd = a.svd(true, true);
        let tol = 1e-12 * svd.singular_values.max();
        let Ok(xi) = svd.solve(&rhs, tol) else { break };
        let dx: Vec<f64> = (0..n).map(|j| if held[j] { 0.0 } else { xi[j] * cols[j] }).collect();
        // Backtracking on the scaled residual.
        let mut lambda = 1.0;
        loop {
            let xt: Vec<f64> = (0..n).map(|j| (x[j] + lambda * dx[j]).clamp(bounds[j].0, bounds[j].1)).collect();
            match trim.evaluate(dy, &xt) {
                Ok((yt, rt)) if merit(&rt) < m0 => {
                    (y, r) = (yt, rt);
                    trim.base.clone_from(&y);
                    break;
                }
                _ if lambda > 1e-4 => lambda *= 0.5,
                // At the round-off floor of the inner solves a step no longer gains.
                _ if m0 < 1e-8 => {
                    dy.hold_states(&y[b.system.nq + b.system.nu..]);
                    return Ok(Steady { y, iterations: it });
                }
                _ => return Err(not_found(&trim, &r, "Newton's method no longer reduces the residual")),
            }
        }
    }
    let merit = r.iter().zip(&scale).map(|(v, s)| (v / s).abs()).fold(0.0, f64::max);
    if merit < 1e-8 {
        dy.hold_states(&y[b.system.nq + b.system.nu..]);
        return Ok(Steady { y, iterations: MAX_ITERATIONS });
    }
    Err(not_found(&trim, &r, &format!("{MAX_ITERATIONS} iterations did not converge")))
}

fn not_found(trim: &Trim, r: &[f64], why: &str) -> Diagnostic {
    let mut d = Diagnostic::error(Code::SteadyNotFound, format!("the steady state was not found: {why}"));
    let worst = (0..r.len()).max_by(|&i, &j| r[i].abs().total_cmp(&r[j].abs()));
    if let Some(i) = worst {
        d = d.note(format!("where it stopped, {}", trim.row_name(i, r[i])));
    }
    d.hint("start nearer the operating point (the rotor's start rate, the controller's initial values), or start with `equilibrium(turning = …)`, which holds the rotor speed and the controller states at their start values")
}
