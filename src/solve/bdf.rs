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
use super::gen_alpha::{Sample, Worst};
use super::rk::{Stats, StopReason};
use crate::formulate::System;

/// Settings of a BDF run.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Fixed step \[s\], or `None` for step-size control.
    pub step: Option<f64>,
    pub rtol: f64,
    pub atol: f64,
    pub t_end: f64,
    pub max_step: f64,
    pub first_step: Option<f64>,
    pub max_steps: u64,
}

#[derive(Clone)]
struct Point {
    q: Vec<f64>,
    u: Vec<f64>,
    udot: Vec<f64>,
    lambda: Vec<f64>,
}

struct Work {
    jac: Vec<f64>,
    perm: Vec<usize>,
    rhs: Vec<f64>,
    dx: Vec<f64>,
    out: Vec<f64>,
    pos: Vec<f64>,
    mass: Vec<f64>,
}

/// Integrates from the consistent state `y0`; `sample` as for generalized-α.
pub fn integrate(
    dy: &mut Dynamics,
    sys: &System,
    y0: &[f64],
    s: &Settings,
    samples: &[f64],
    mut sample: impl FnMut(&mut Dynamics, Sample),
) -> (Stats, Result<(), (StopReason, Option<Worst>)>) {
    let (nq, nu) = (sys.nq, sys.nu);
    let nc = sys.constraints.len();
    let active: Vec<usize> = match &dy.constrained {
        Some(c) => (0..nc).filter(|&i| c.active[i]).collect(),
        None => Vec::new(),
    };
    let n = nu + active.len();
    let mut stats = Stats::default();
    let evals0 = dy.evals;
    let mut ydot = vec![0.0; nq + nu];
    if let Err(f) = dy.rhs(0.0, y0, &mut ydot) {
        return (stats, Err((StopReason::InitialFault(f), None)));
    }
    let lambda0 = dy.constrained.as_ref().map(|c| c.lambda.clone()).unwrap_or_default();
    let mut cur = Point { q: y0[..nq].to_vec(), u: y0[nq..].to_vec(), udot: ydot[nq..].to_vec(), lambda: lambda0 };
    let mut prev: Option<(Point, f64)> = None; // the point before, and the step that led to cur
    let mut w = Work {
        jac: vec![0.0; n * n],
        perm: vec![0; n],
        rhs: vec![0.0; n],
        dx: vec![0.0; n],
        out: vec![0.0; nu + 2 * nu * nu],
        pos: vec![0.0; nc + nc * nq + nc + nc * nu],
        mass: vec![0.0; nu * (nu + 1) / 2],
    };
    let mut next = 0;
    while next < samples.len() && samples[next] <= 0.0 {
        let y: Vec<f64> = cur.q.iter().chain(&cur.u).copied().collect();
        sample(dy, Sample { t: 0.0, y: &y, udot: &cur.udot, lambda: &cur.lambda });
        next += 1;
    }
    let adaptive = s.step.is_none();
    // The Euler start is first order: begin small when the step is controlled.
    let mut h = s.step.or(s.first_step).unwrap_or((s.t_end * 1e-4).min(s.max_step)).min(s.max_step);
    let mut t = 0.0;
    let mut trial = cur.clone();
    let mut ys = vec![0.0; nq + nu];
    let mut uds = vec![0.0; nu];
    let mut ls = vec![0.0; nc];
    while t < s.t_end * (1.0 - 1e-14) {
        if stats.steps >= s.max_steps {
            stats.function_evaluations = dy.evals - evals0;
            return (stats, Err((StopReason::TooManySteps { t, steps: stats.steps }, None)));
        }
        let mut hs = h.min(s.t_end - t);
        if s.t_end - t - hs < 1e-9 * hs {
            hs = s.t_end - t;
        }
        let mut rung = 0;
        let mut h_try = hs;
        let outcome = loop {
            let (fresh, iters) = match rung {
                0 | 1 => (false, 8),
                2 => (true, 12),
                _ => (true, 25),
            };
            match step(dy, sys, &active, t, h_try, &cur, prev.as_ref(), &mut trial, &mut w, fresh, iters, s) {
                Ok(()) => break Ok(()),
                Err(worst) => {
                    stats.rejected_steps += 1;
                    rung += 1;
                    if rung == 1 {
                        h_try *= 0.5;
                    }
                    if rung > 3 {
                        break Err(worst);
                    }
                }
            }
        };
        if let Err(wr) = outcome {
            if adaptive && h_try > 1e-12 * t.max(1.0) {
                h = h_try * 0.25;
                continue;
            }
            stats.function_evaluations = dy.evals - evals0;
            let y: Vec<f64> = cur.q.iter().chain(&cur.u).copied().collect();
            return (stats, Err((StopReason::StepTooSmall { t, h: h_try, fault: None, y }, Some(wr))));
        }
        if adaptive {
            let order = if prev.is_some() { 2.0 } else { 1.0 };
            let factor = if prev.is_some() { 4.0 / 7.0 } else { 1.0 };
            let mut e2 = 0.0;
            for i in 0..nq {
                let pred = cur.q[i] + h_try * cur.u[i] + 0.5 * h_try * h_try * cur.udot[i];
                let e = factor * (trial.q[i] - pred);
                let sc = s.atol + s.rtol * trial.q[i].abs().max(cur.q[i].abs());
                e2 += (e / sc) * (e / sc);
            }
            let err = (e2 / nq.max(1) as f64).sqrt();
            let fac = (0.9 * err.max(1e-10).powf(-1.0 / (order + 1.0))).clamp(0.2, 2.0);
            if err > 1.0 {
                stats.rejected_steps += 1;
                h = h_try * fac;
                continue;
            }
            h = (h_try * fac).min(s.max_step);
        }
        let tnew = t + h_try;
        while next < samples.len() && samples[next] <= tnew * (1.0 + 1e-14) {
            let ts = samples[next].min(tnew);
            let th = (ts - t) / h_try;
            let (h00, h10, h01, h11) = (
                2.0 * th.powi(3) - 3.0 * th * th + 1.0,
                th.powi(3) - 2.0 * th * th + th,
                -2.0 * th.powi(3) + 3.0 * th * th,
                th.powi(3) - th * th,
            );
            for i in 0..nq {
                ys[i] = h00 * cur.q[i] + h10 * h_try * cur.u[i] + h01 * trial.q[i] + h11 * h_try * trial.u[i];
            }
            for i in 0..nu {
                ys[nq + i] = (1.0 - th) * cur.u[i] + th * trial.u[i];
                uds[i] = (1.0 - th) * cur.udot[i] + th * trial.udot[i];
            }
            for i in 0..nc {
                ls[i] = (1.0 - th) * cur.lambda[i] + th * trial.lambda[i];
            }
            sample(dy, Sample { t: ts, y: &ys, udot: &uds, lambda: &ls });
            next += 1;
        }
        let old = std::mem::replace(&mut cur, trial.clone());
        prev = Some((old, h_try));
        t = if (tnew - s.t_end).abs() < 1e-9 * h_try { s.t_end } else { tnew };
        if t == s.t_end {
            while next < samples.len() && samples[next] <= s.t_end * (1.0 + 1e-12) {
                let y: Vec<f64> = cur.q.iter().chain(&cur.u).copied().collect();
                sample(dy, Sample { t: samples[next], y: &y, udot: &cur.udot, lambda: &cur.lambda });
                next += 1;
            }
        }
        stats.steps += 1;
        if !adaptive {
            h = s.step.expect("fixed step");
        }
    }
    stats.function_evaluations = dy.evals - evals0;
    (stats, Ok(()))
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
    prev: Option<&(Point, f64)>,
    out: &mut Point,
    w: &mut Work,
    fresh: bool,
    iters: usize,
    s: &Settings,
) -> Result<(), Worst> {
    let (nq, nu) = (sys.nq, sys.nu);
    let nc = sys.constraints.len();
    let n = nu + active.len();
    let (a0, a1, a2) = match prev {
        Some((_, hp)) => {
            let om = h / hp;
            ((1.0 + 2.0 * om) / ((1.0 + om) * h), -(1.0 + om) / h, om * om / ((1.0 + om) * h))
        }
        None => (1.0 / h, -1.0 / h, 0.0),
    };
    let tn = t + h;
    let kr = dy.k_residual.expect("residual tapes built");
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
    for it in 0..iters {
        for i in 0..nu {
            out.u[i] = a0 * out.q[i] + hq[i];
            out.udot[i] = a0 * out.u[i] + hu[i];
        }
        dy.evals += 1;
        dy.set_input(tn, &out.q, &out.u, &out.udot, &out.lambda);
        let build = it == 0 || fresh;
        if build {
            dy.eval_kernel(kr + 1, &mut w.out);
        } else {
            dy.eval_kernel(kr, &mut w.out[..nu]);
        }
        if nc > 0 {
            dy.eval_kernel(dy.k_accel + 1, &mut w.pos);
        }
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
        if build {
            dy.eval_mass_into(&mut w.mass);
            let kk = &w.out[nu..nu + nu * nu];
            let cc = &w.out[nu + nu * nu..nu + 2 * nu * nu];
            for i in 0..nu {
                for j in 0..nu {
                    w.jac[i * n + j] = w.mass[System::mass_index(i, j)] + cc[i * nu + j] / a0 + kk[i * nu + j] * scale;
                }
            }
            let g0 = nc + nc * nq + nc;
            for (p, &ri) in active.iter().enumerate() {
                for j in 0..nu {
                    let gv = w.pos[g0 + ri * nu + j];
                    w.jac[(nu + p) * n + j] = gv;
                    w.jac[j * n + nu + p] = gv;
                }
                for q2 in 0..active.len() {
                    w.jac[(nu + p) * n + nu + q2] = 0.0;
                }
            }
            if dense::lu(&mut w.jac, n, &mut w.perm, 1e-14).is_err() {
                return Err(worst);
            }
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
        let (wi, wv) = (0..nu)
            .map(|i| (Ok(i), w.out[i].abs()))
            .chain(active.iter().map(|&ri| (Err(ri), w.pos[ri].abs())))
            .fold((Ok(0), 0.0), |m, x| if x.1 > m.1 { x } else { m });
        worst = Worst { index: wi, value: wv };
        if dnorm <= 1e-3 {
            for i in 0..nu {
                out.u[i] = a0 * out.q[i] + hq[i];
                out.udot[i] = a0 * out.u[i] + hu[i];
            }
            return Ok(());
        }
    }
    Err(worst)
}
