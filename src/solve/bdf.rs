//! A stiffly accurate implicit method: variable-step BDF2 (backward differentiation, order 2,
//! started by one backward-Euler step) for the index-3 constrained equations of motion.
//!
//! With the step h_n, ω = h_n/h_{n−1} and the variable-step coefficients
//! a₀ = (1 + 2ω)/((1 + ω) h), a₁ = −(1 + ω)/h, a₂ = ω²/((1 + ω) h) (Hairer & Wanner,
//! *Solving ODEs II*, §III.5), the derivatives at t_{n+1} are replaced by
//!
//!   u_{n+1} = a₀ q_{n+1} + a₁ q_n + a₂ q_{n−1},   u̇_{n+1} = a₀ u_{n+1} + a₁ u_n + a₂ u_{n−1},
//!
//! and Newton's method solves r(t_{n+1}, q, u, u̇, λ) = 0, Φ(q, t_{n+1}) = 0 for (q, λ) with
//! the exact matrix [[M + C/a₀ + K/a₀², Gᵀ], [G, 0]] (residual rows scaled by 1/a₀², the
//! multiplier by a₀², so the matrix stays well conditioned as h → 0; Petzold's scaling for
//! index-3 BDF, Brenan, Campbell & Petzold 1996, §5.4). BDF1 and BDF2 are L-stable and
//! stiffly accurate: the stiff components are damped out, the constraints hold at every
//! step. The local error of q is estimated from the distance to the Taylor predictor
//! q_n + h u_n + ½ h² u̇_n: for BDF2 the leading terms give LTE ≈ (4/7) (q_{n+1} − q_pred)
//! (error constants 2/9 of BDF2 and 1/6 of the predictor), for the Euler start the distance
//! itself. Like generalized-α it needs q̇ = u (E0609 otherwise) and uses the same retry ladder
//! and failure report (E0610).

// Index loops over several arrays at once read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::dense;
use super::dynamics::Dynamics;
use super::events::Watch;
use super::gen_alpha::{active_rows, consistent_start, PointRef, Sample, Work, Worst};
use super::implicit_step::{self, Outcome, Stepper};
use super::rk::{Stats, StopReason};
use super::StepControl;
use crate::formulate::System;

/// Settings of a BDF run.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Fixed step \[s\], or `None` for step-size control.
    pub step: Option<f64>,
    /// Tolerances, end time and step limits.
    pub control: StepControl,
}

#[derive(Clone)]
struct Point {
    q: Vec<f64>,
    u: Vec<f64>,
    udot: Vec<f64>,
    lambda: Vec<f64>,
}

impl Point {
    fn point(&self) -> PointRef<'_> {
        PointRef { q: &self.q, u: &self.u, udot: &self.udot, lambda: &self.lambda }
    }
}

/// Integrates from the consistent state `y0`; `sample` as for generalized-α.
pub fn integrate(
    dy: &mut Dynamics,
    sys: &System,
    y0: &[f64],
    s: &Settings,
    samples: &[f64],
    watch: &mut Watch,
    mut sample: impl FnMut(&mut Dynamics, Sample),
) -> Outcome {
    let (nq, nu) = (sys.nq, sys.nu);
    let nc = sys.constraints.len();
    let active = active_rows(dy, nc);
    let evals0 = dy.evals;
    let (udot0, lambda0) = match consistent_start(dy, 0.0, y0) {
        Ok(v) => v,
        Err(f) => return (Stats::default(), Err((StopReason::InitialFault(f), None))),
    };
    let cur = Point { q: y0[..nq].to_vec(), u: y0[nq..].to_vec(), udot: udot0, lambda: lambda0 };
    watch.arm(dy, 0.0, y0, Some((&cur.udot, &cur.lambda)));
    let mut next = 0;
    while next < samples.len() && samples[next] <= 0.0 {
        sample(dy, Sample { t: 0.0, y: y0, udot: &cur.udot, lambda: &cur.lambda });
        next += 1;
    }
    let c = &s.control;
    // The Euler start is first order: begin small when the step is controlled.
    let h = s.step.or(c.first_step).unwrap_or((c.t_end * 1e-4).min(c.max_step)).min(c.max_step);
    let mut stepper =
        Bdf { sys, w: Work::new(sys, nu + active.len()), active, prev: cur.clone(), trial: cur.clone(), cur, h_prev: None, control: c };
    implicit_step::run(dy, &mut stepper, c, s.step, h, samples, next, evals0, watch, sample)
}

/// A BDF run: the current point, the point before it and the step that led from it (none
/// before the first step), and the trial step; the three buffers rotate, so no step
/// allocates.
struct Bdf<'a> {
    sys: &'a System,
    active: Vec<usize>,
    cur: Point,
    prev: Point,
    h_prev: Option<f64>,
    trial: Point,
    w: Work,
    control: &'a StepControl,
}

impl Stepper for Bdf<'_> {
    fn attempt(&mut self, dy: &mut Dynamics, t: f64, h: f64, fresh: bool, iters: usize) -> Result<(), Worst> {
        let before = self.h_prev.map(|hp| (&self.prev, hp));
        step(dy, self.sys, &self.active, t, h, &self.cur, before, &mut self.trial, &mut self.w, fresh, iters, self.control)
    }

    /// The distance to the Taylor predictor, times 4/7 for BDF2; order 1 for the Euler start.
    fn error(&self, _dy: &Dynamics, h: f64) -> (f64, f64) {
        let (nq, s, cur, trial) = (self.sys.nq, self.control, &self.cur, &self.trial);
        let order = if self.h_prev.is_some() { 2.0 } else { 1.0 };
        let factor = if self.h_prev.is_some() { 4.0 / 7.0 } else { 1.0 };
        let mut e2 = 0.0;
        for i in 0..nq {
            let pred = cur.q[i] + h * cur.u[i] + 0.5 * h * h * cur.udot[i];
            let e = factor * (trial.q[i] - pred);
            let sc = s.atol + s.rtol * trial.q[i].abs().max(cur.q[i].abs());
            e2 += (e / sc) * (e / sc);
        }
        ((e2 / nq.max(1) as f64).sqrt(), order)
    }

    fn accept(
        &mut self,
        dy: &mut Dynamics,
        t: f64,
        h: f64,
        samples: &[f64],
        next: &mut usize,
        t_end: f64,
        sample: &mut impl FnMut(&mut Dynamics, Sample),
    ) {
        self.w.sample_between(dy, t, h, self.cur.point(), self.trial.point(), samples, next, t_end, sample);
        std::mem::swap(&mut self.prev, &mut self.cur);
        std::mem::swap(&mut self.cur, &mut self.trial);
        self.h_prev = Some(h);
    }

    fn state(&self) -> Vec<f64> {
        self.cur.q.iter().chain(&self.cur.u).copied().collect()
    }

    fn parts(&mut self) -> (&mut Work, PointRef<'_>, PointRef<'_>) {
        (&mut self.w, self.cur.point(), self.trial.point())
    }

    /// The history before an event does not carry over the jump: restart with backward
    /// Euler, as at t = 0.
    fn restart(&mut self, dy: &mut Dynamics, t: f64, y: &[f64]) -> Result<(), super::dynamics::Fault> {
        let nq = self.sys.nq;
        let (udot, lambda) = consistent_start(dy, t, y)?;
        self.cur.q.copy_from_slice(&y[..nq]);
        self.cur.u.copy_from_slice(&y[nq..]);
        self.cur.udot = udot;
        self.cur.lambda = lambda;
        self.h_prev = None;
        Ok(())
    }
}

/// One BDF step of size h from `cur` (and `prev`, the point before, reached with step
/// `h_prev`; none: backward Euler) into `out`.
#[allow(clippy::too_many_arguments)]
fn step(
    dy: &mut Dynamics,
    sys: &System,
    active: &[usize],
    t: f64,
    h: f64,
    cur: &Point,
    prev: Option<(&Point, f64)>,
    out: &mut Point,
    w: &mut Work,
    fresh: bool,
    iters: usize,
    s: &StepControl,
) -> Result<(), Worst> {
    let (nq, nu) = (sys.nq, sys.nu);
    let n = nu + active.len();
    let (a0, a1, a2) = match prev {
        Some((_, hp)) => {
            let om = h / hp;
            ((1.0 + 2.0 * om) / ((1.0 + om) * h), -(1.0 + om) / h, om * om / ((1.0 + om) * h))
        }
        None => (1.0 / h, -1.0 / h, 0.0),
    };
    let tn = t + h;
    // History parts of u and u̇: u = a0 q + hist_q, u̇ = a0 u + hist_u.
    let hist = |i: usize, cur_v: &[f64], prev_v: Option<&[f64]>| a1 * cur_v[i] + prev_v.map_or(0.0, |p| a2 * p[i]);
    let hq: Vec<f64> = (0..nq).map(|i| hist(i, &cur.q, prev.map(|p| p.0.q.as_slice()))).collect();
    let hu: Vec<f64> = (0..nu).map(|i| hist(i, &cur.u, prev.map(|p| p.0.u.as_slice()))).collect();
    // Predictor.
    for i in 0..nq {
        out.q[i] = cur.q[i] + h * cur.u[i] + 0.5 * h * h * cur.udot[i];
    }
    out.lambda.copy_from_slice(&cur.lambda);
    let mut worst = Worst { index: Ok(0), value: f64::INFINITY };
    let mut last_dnorm = f64::INFINITY;
    for it in 0..iters {
        for i in 0..nu {
            out.u[i] = a0 * out.q[i] + hq[i];
            out.udot[i] = a0 * out.u[i] + hu[i];
        }
        dy.set_input(tn, &out.q, &out.u, &out.udot, &out.lambda);
        let build = it == 0 || fresh;
        w.evaluate(dy, build);
        let scale = 1.0 / (a0 * a0);
        for i in 0..nu {
            w.rhs[i] = -w.out[i] * scale;
        }
        for (p, &ri) in active.iter().enumerate() {
            w.rhs[nu + p] = -w.pos[ri];
        }
        if w.rhs.iter().any(|v| !v.is_finite()) {
            return Err(Worst { index: Ok(0), value: f64::NAN });
        }
        if build && w.factor(dy, active, 1.0 / a0, scale).is_err() {
            return Err(worst);
        }
        dense::lu_solve(&w.jac, n, &w.perm, &w.rhs, &mut w.dx);
        for i in 0..nq {
            out.q[i] += w.dx[i];
        }
        // The multiplier unknown is λ/a0².
        for (p, &ri) in active.iter().enumerate() {
            out.lambda[ri] += w.dx[nu + p] * a0 * a0;
        }
        let mut e2 = 0.0;
        for i in 0..nq {
            let sc = s.atol + s.rtol * out.q[i].abs();
            e2 += (w.dx[i] / sc) * (w.dx[i] / sc);
        }
        let dnorm = (e2 / nq.max(1) as f64).sqrt();
        worst = w.worst(nu, active);
        // At the round-off floor of the equations the increments stop shrinking.
        let done = super::gen_alpha::newton_converged(it, dnorm, last_dnorm);
        last_dnorm = dnorm;
        if done {
            for i in 0..nu {
                out.u[i] = a0 * out.q[i] + hq[i];
                out.udot[i] = a0 * out.u[i] + hu[i];
            }
            return Ok(());
        }
    }
    Err(worst)
}
