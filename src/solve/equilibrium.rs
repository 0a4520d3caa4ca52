//! Static equilibrium: the configuration at rest where the applied loads balance.
//!
//! Unknowns are the coordinates q and the multipliers λ of the active constraint rows; the
//! equations are the static residual and the constraints,
//!
//!   r(t, q, 0, 0, λ) = −Q(t, q) + Gᵀ λ = 0,   Φ(q, t) = 0,
//!
//! solved by Newton's method with the exact Jacobian [[K, Gᵀ], [G, 0]] (K the symbolic tangent
//! stiffness of `formulate::implicit`) and a backtracking line search on the scaled residual
//! norm. Coordinates move by q ← q + N(q) Δu (Δu in the speeds' directions), so rotations
//! given by quaternions stay on the unit sphere. A Jacobian that is singular at the start is a
//! mechanism with a free rigid motion (no static equilibrium); a Newton iteration that no
//! longer reduces the residual stalls, and both are reported with the coordinate to blame.

// Index loops over several arrays at once read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::dense;
use super::dynamics::Dynamics;
use crate::diag::{Code, Diagnostic};
use crate::formulate::System;
use crate::model::Model;

/// Settings of an equilibrium solve.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Time at which the loads and drives are evaluated \[s\].
    pub time: f64,
    /// Relative tolerance on the step and the residual.
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { time: 0.0, tolerance: 1e-10, max_iterations: 50 }
    }
}

/// The equilibrium found.
#[derive(Clone, Debug)]
pub struct Equilibrium {
    pub q: Vec<f64>,
    /// Multipliers of all constraint rows (0 for inactive rows).
    pub lambda: Vec<f64>,
    pub iterations: usize,
    /// Largest |r| \[N or N·m\] and |Φ| at the solution.
    pub residual: f64,
    pub constraint_residual: f64,
    /// Whether the stiffness is positive definite on the motions the constraints allow
    /// (a stable equilibrium), from the reduced tangent stiffness.
    pub stable: bool,
}

struct Eval {
    r: Vec<f64>,
    k: Vec<f64>,
    phi: Vec<f64>,
    g: Vec<f64>,
}

fn evaluate(dy: &mut Dynamics, t: f64, q: &[f64], u: &[f64], lambda: &[f64], with_jacobian: bool) -> Eval {
    let (nq, nu) = (dy.nq, dy.nu);
    let zeros = vec![0.0; nu];
    dy.set_input(t, q, u, &zeros, lambda);
    let kr = dy.k_residual.expect("residual tapes built");
    let mut out = vec![0.0; if with_jacobian { nu + 2 * nu * nu } else { nu }];
    dy.eval_kernel(if with_jacobian { kr + 1 } else { kr }, &mut out);
    let r = out[..nu].to_vec();
    let k = if with_jacobian { out[nu..nu + nu * nu].to_vec() } else { Vec::new() };
    let (phi, g) = match dy.constrained.as_ref().map(|c| c.nc) {
        Some(nc) => {
            let mut pos = vec![0.0; nc + nc * nq + nc + nc * nu];
            dy.eval_kernel(dy.k_accel + 1, &mut pos);
            (pos[..nc].to_vec(), pos[nc + nc * nq + nc..].to_vec())
        }
        None => (Vec::new(), Vec::new()),
    };
    Eval { r, k, phi, g }
}

/// q + N(q) Δu: the coordinates moved along speed increments (quaternions renormalised).
fn advance(dy: &mut Dynamics, t: f64, q: &[f64], du: &[f64], out: &mut [f64]) {
    let (nq, nu) = (dy.nq, dy.nu);
    let mut y = q.to_vec();
    y.extend_from_slice(du);
    let qdot = dy.kinematic_rates(t, &y);
    for i in 0..nq {
        out[i] = q[i] + qdot[i];
    }
    let _ = nu;
    let mut full = out[..nq].to_vec();
    full.extend(vec![0.0; nu]);
    dy.normalize_quaternions(&mut full);
    out[..nq].copy_from_slice(&full[..nq]);
}

/// Solves for the static equilibrium from the (assembled) start coordinates `q0`.
///
/// Rigid stops (`stop = constraint`) are an active set: a stop the solution passes becomes an
/// equality row and the solve is repeated; a held stop whose multiplier pulls is released.
pub fn solve(dy: &mut Dynamics, sys: &System, model: &Model, q0: &[f64], s: &Settings) -> Result<Equilibrium, Diagnostic> {
    solve_steady(dy, sys, model, q0, &vec![0.0; sys.nu], s)
}

/// The steady state at the constant speeds `u` (zero but for driven joints' rates): the
/// coordinates where r(t, q, u, 0, λ) = 0, e.g. a rotor turning at a driven constant speed
/// with its blades deflected by the centrifugal loads (a relative equilibrium). With `u` = 0
/// this is the static equilibrium.
pub fn solve_steady(
    dy: &mut Dynamics,
    sys: &System,
    model: &Model,
    q0: &[f64],
    u: &[f64],
    s: &Settings,
) -> Result<Equilibrium, Diagnostic> {
    solve_turning(dy, sys, model, q0, u, &[], s)
}

/// [`solve_steady`] with the speeds `held` (indices) turning at their rate in `u` and their
/// coordinates left where they are: their own balance is dropped (the rotor of a turbine
/// turning freely at its start speed, whatever its torque balance), the other coordinates
/// find theirs.
pub fn solve_turning(
    dy: &mut Dynamics,
    sys: &System,
    model: &Model,
    q0: &[f64],
    u: &[f64],
    held: &[usize],
    s: &Settings,
) -> Result<Equilibrium, Diagnostic> {
    let mut q = q0.to_vec();
    let nc = sys.constraints.len();
    for _ in 0..=2 * nc {
        let eq = solve_once(dy, sys, model, &q, u, held, s)?;
        let Some(c) = dy.constrained.as_mut() else { return Ok(eq) };
        if !c.stops.iter().any(|x| x.is_some()) {
            return Ok(eq);
        }
        // Stop rows at the solution: q − hi or lo − q.
        let mut y = eq.q.clone();
        y.extend(vec![0.0; sys.nu]);
        let phi: Vec<f64> = (0..nc).map(|r| dy.row_value(s.time, &y, r)).collect();
        let c = dy.constrained.as_mut().expect("constrained");
        let mut act = c.active.clone();
        let mut changed = false;
        for r in 0..nc {
            if c.stops[r].is_none() || !c.hold[r] {
                continue;
            }
            if !act[r] && phi[r] > 1e-12 {
                act[r] = true;
                changed = true;
            } else if act[r] && eq.lambda[r] < 0.0 {
                act[r] = false;
                changed = true;
            }
        }
        if !changed {
            return Ok(eq);
        }
        c.set_active(act);
        q = eq.q;
        // Start the next solve from inside the limits where a stop was passed.
    }
    solve_once(dy, sys, model, &q, u, held, s)
}

/// The Newton matrix [[K, Gᵀ], [G, 0]] over the `active` rows and the right-hand side
/// −[r; Φ] at `e`.
fn newton_system(e: &Eval, active: &[usize], nu: usize, jac: &mut [f64], rhs: &mut [f64]) {
    let n = nu + active.len();
    jac.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..nu {
        for j in 0..nu {
            jac[i * n + j] = e.k[i * nu + j];
        }
    }
    for (p, &ri) in active.iter().enumerate() {
        for j in 0..nu {
            let gv = e.g[ri * nu + j];
            jac[(nu + p) * n + j] = gv;
            jac[j * n + nu + p] = gv;
        }
    }
    for i in 0..nu {
        rhs[i] = -e.r[i];
    }
    for (p, &ri) in active.iter().enumerate() {
        rhs[nu + p] = -e.phi[ri];
    }
}

fn solve_once(
    dy: &mut Dynamics,
    sys: &System,
    model: &Model,
    q0: &[f64],
    u: &[f64],
    held: &[usize],
    s: &Settings,
) -> Result<Equilibrium, Diagnostic> {
    let (nq, nu) = (sys.nq, sys.nu);
    let nc = sys.constraints.len();
    let active: Vec<usize> = match &dy.constrained {
        Some(c) => (0..nc).filter(|&i| c.active[i]).collect(),
        None => Vec::new(),
    };
    let na = active.len();
    let n = nu + na;
    let t = s.time;
    let mut q = q0.to_vec();
    let mut lambda = vec![0.0; nc];
    let mut e = evaluate(dy, t, &q, u, &lambda, true);
    let free_load = |e: &Eval| e.r.iter().enumerate().filter(|(i, _)| !held.contains(i)).fold(0.0_f64, |m, (_, v)| m.max(v.abs()));
    // Scales: the largest load at the start, but at least 1 N (a start already balanced to
    // round-off must not make round-off the scale), and the mechanism's size (1 m).
    let force_scale = free_load(&e).max(1.0);
    let merit = |e: &Eval| {
        // A trial where a load is not finite (a stiffening spring stepped past its asymptote:
        // an oleo's air volume below zero) is no improvement; `f64::max` would skip the NaN.
        if e.r.iter().chain(e.phi.iter()).any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let rf = free_load(e) / force_scale;
        let rp = active.iter().fold(0.0_f64, |m, &i| m.max(e.phi[i].abs()));
        rf.max(rp)
    };
    let mut jac = vec![0.0; n * n];
    let mut perm = vec![0; n];
    let mut rhs = vec![0.0; n];
    let mut step = vec![0.0; n];
    let mut trial = vec![0.0; nq];
    for it in 0..=s.max_iterations {
        let m0 = merit(&e);
        newton_system(&e, &active, nu, &mut jac, &mut rhs);
        // A held speed does not move: its row of the Newton matrix is Δu_k = 0.
        for &k in held {
            jac[k * n..(k + 1) * n].iter_mut().for_each(|x| *x = 0.0);
            jac[k * n + k] = 1.0;
            rhs[k] = 0.0;
        }
        let mut lu = jac.clone();
        // The E0607 of a free motion no load holds, for the step taken last.
        let unheld = |jac: &[f64], col: usize| {
            let free = free_direction(jac, n, nu);
            let speed = free.first().map_or(col.min(nu.saturating_sub(1)), |f| f.0);
            // Naming the direction says more than the joint when the joint has several
            // (a free body's translations and rotation) or the motion spans joints.
            let multi = free.len() > 1 || model.joints[model.speeds[speed].joint].nu > 1;
            let d = no_equilibrium(sys, model, speed, it);
            if multi {
                d.maybe_note(free_note(model, &free))
            } else {
                d
            }
        };
        let mut least_squares = None;
        if let Err(col) = dense::lu(&mut lu, n, &mut perm, 1e-12) {
            // A singular Newton matrix may still have a consistent step: a neutral motion no
            // load acts along (a free aircraft's lateral translation on frictionless tires)
            // is left where it is by the minimum-norm step. An unbalanced free motion has none.
            if !neutral_step(&jac, &rhs, n, 1e-12 * force_scale, &mut step) {
                // Unless the motion is neutral (no residual depends on it: its column is
                // zero) and only coupled to others through a load not yet balanced (a free
                // airframe drawn with its tires just touching: its body-axis fore-aft load
                // turns with the pitch while the weight is not carried yet). Then the
                // least-squares step, which leaves the neutral motion where it is, must
                // lower the residual, or the motion is reported as not held.
                let neutral = (0..nu).any(|j| (0..n).all(|i| jac[i * n + j] == 0.0));
                if !neutral || step.iter().all(|x| *x == 0.0) {
                    return Err(unheld(&jac, col));
                }
                least_squares = Some(col);
            }
        } else {
            dense::lu_solve(&lu, n, &perm, &rhs, &mut step);
        }
        let small = step[..nu].iter().zip(&q).all(|(d, qi)| d.abs() <= s.tolerance * (1.0 + qi.abs()));
        if small && m0 <= 1e3 * s.tolerance {
            let stable = if held.is_empty() {
                is_stable(&e.k, &e.g, &active, nu)
            } else {
                // The held speeds as constraint rows: stability on the motions they leave.
                let mut g = e.g.clone();
                let mut rows = active.clone();
                for &k in held {
                    rows.push(g.len() / nu);
                    g.extend((0..nu).map(|j| if j == k { 1.0 } else { 0.0 }));
                }
                is_stable(&e.k, &g, &rows, nu)
            };
            let residual = free_load(&e);
            let constraint_residual = active.iter().fold(0.0_f64, |m, &i| m.max(e.phi[i].abs()));
            return Ok(Equilibrium { q, lambda, iterations: it, residual, constraint_residual, stable });
        }
        if it == s.max_iterations {
            break;
        }
        // Backtracking line search on the scaled residual.
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let du: Vec<f64> = step[..nu].iter().map(|d| alpha * d).collect();
            advance(dy, t, &q, &du, &mut trial);
            let mut lam = lambda.clone();
            for (p, &ri) in active.iter().enumerate() {
                lam[ri] += alpha * step[nu + p];
            }
            let e2 = evaluate(dy, t, &trial, u, &lam, true);
            if merit(&e2) <= (1.0 - 1e-4 * alpha) * m0 || (small && least_squares.is_none() && merit(&e2) <= m0) {
                q.copy_from_slice(&trial);
                lambda = lam;
                e = e2;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(match least_squares {
                Some(col) => unheld(&jac, col),
                None => stalled(sys, model, &e, it + 1, force_scale),
            });
        }
    }
    Err(stalled(sys, model, &e, s.max_iterations, force_scale))
}

/// The minimum-norm solution of J x = b (n × n) by faer's SVD, if the system is consistent
/// (the residual of the least-squares solution below 1e-9 of |b|, or `abs_tol`: round-off
/// of the loads, 1e-12 of the largest load at the start).
fn neutral_step(jac: &[f64], b: &[f64], n: usize, abs_tol: f64, x: &mut [f64]) -> bool {
    let jm = faer::Mat::<f64>::from_fn(n, n, |i, j| jac[i * n + j]);
    let Ok(svd) = jm.svd() else { return false };
    let sv = svd.S().column_vector();
    let smax = (0..n).map(|i| sv[i]).fold(0.0_f64, f64::max);
    let (u, v) = (svd.U(), svd.V());
    x.iter_mut().for_each(|xi| *xi = 0.0);
    for k in 0..n {
        if sv[k] > 1e-12 * smax {
            let c: f64 = (0..n).map(|i| u[(i, k)] * b[i]).sum::<f64>() / sv[k];
            for i in 0..n {
                x[i] += c * v[(i, k)];
            }
        }
    }
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let res: f64 = (0..n).map(|i| ((0..n).map(|j| jac[i * n + j] * x[j]).sum::<f64>() - b[i]).powi(2)).sum::<f64>().sqrt();
    x.iter().all(|v| v.is_finite()) && res <= 1e-9 * bnorm + abs_tol
}

/// Positive semi-definiteness of K on the null space of the active constraint rows (its
/// eigenvalues, Zᵀ K Z with Z an orthonormal null-space basis from faer's SVD).
fn is_stable(k: &[f64], g: &[f64], active: &[usize], nu: usize) -> bool {
    // A speed no load depends on and no constraint holds (its row of K and its column of G
    // zero: a free fore-aft roll on frictionless tires) is neutral and left out.
    let neutral: Vec<usize> =
        (0..nu).filter(|&i| (0..nu).all(|j| k[i * nu + j] == 0.0) && active.iter().all(|&r| g[r * nu + i] == 0.0)).collect();
    if !neutral.is_empty() && neutral.len() < nu {
        let keep: Vec<usize> = (0..nu).filter(|i| !neutral.contains(i)).collect();
        let k2: Vec<f64> = keep.iter().flat_map(|&i| keep.iter().map(move |&j| k[i * nu + j])).collect();
        let g2: Vec<f64> = (0..g.len() / nu).flat_map(|r| keep.iter().map(move |&j| g[r * nu + j])).collect();
        return is_stable(&k2, &g2, active, keep.len());
    }
    let z: faer::Mat<f64> = if active.is_empty() {
        faer::Mat::identity(nu, nu)
    } else {
        let gm = faer::Mat::<f64>::from_fn(active.len(), nu, |i, j| g[active[i] * nu + j]);
        let Ok(svd) = gm.svd() else { return false };
        let sv = svd.S().column_vector();
        let rank = (0..sv.nrows()).filter(|&i| sv[i] > 1e-10 * sv[0].max(1e-300)).count();
        let v = svd.V();
        faer::Mat::from_fn(nu, nu - rank, |i, j| v[(i, rank + j)])
    };
    let km = faer::Mat::<f64>::from_fn(nu, nu, |i, j| 0.5 * (k[i * nu + j] + k[j * nu + i]));
    let red = z.transpose() * &km * &z;
    // Stable: no direction of negative stiffness. Neutral directions (zero stiffness, no load
    // along them: a free translation) do not count against it.
    let m = red.nrows();
    if m == 0 {
        return true;
    }
    let Ok(eig) = red.self_adjoint_eigenvalues(faer::Side::Lower) else { return false };
    let big = eig.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    eig.iter().all(|&l| l > -1e-9 * big) && eig.iter().any(|&l| l > 1e-9 * big)
}

/// The motion no load holds: the right singular vector of the Newton matrix (n × n) for its
/// smallest singular value, as (speed, component) for the speeds that take part (above 0.3
/// of the largest component), largest first.
fn free_direction(jac: &[f64], n: usize, nu: usize) -> Vec<(usize, f64)> {
    let jm = faer::Mat::<f64>::from_fn(n, n, |i, j| jac[i * n + j]);
    let Ok(svd) = jm.svd() else { return Vec::new() };
    let v = svd.V();
    // faer orders the singular values from the largest: the last column is the null motion.
    let k = n - 1;
    let big = (0..nu).map(|i| v[(i, k)].abs()).fold(0.0_f64, f64::max);
    if big == 0.0 {
        return Vec::new();
    }
    let mut out: Vec<(usize, f64)> = (0..nu).filter(|&i| v[(i, k)].abs() > 0.3 * big).map(|i| (i, v[(i, k)] / big)).collect();
    out.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    out
}

/// "the free motion is along `ride.vy`" for E0607.
fn free_note(model: &Model, free: &[(usize, f64)]) -> Option<String> {
    if free.is_empty() {
        return None;
    }
    let parts: Vec<String> = free
        .iter()
        .map(|&(i, c)| {
            if (c.abs() - 1.0).abs() < 1e-9 && free.len() == 1 {
                format!("`{}`", model.speeds[i].name)
            } else {
                format!("{c:+.3} `{}`", model.speeds[i].name)
            }
        })
        .collect();
    let contacts = if model.contacts.is_empty() {
        String::new()
    } else {
        "; a contact carries load only once its wheel touches the runway: a wheel drawn above it holds nothing at the start".to_string()
    };
    Some(format!("the free direction (no load resists it, and the unbalanced load pushes along it): {}{contacts}", parts.join(" ")))
}

fn no_equilibrium(sys: &System, model: &Model, speed: usize, it: usize) -> Diagnostic {
    if model.speeds.is_empty() {
        // Nothing moves, yet the constraints cannot be met: report it on the model.
        return Diagnostic::error(
            Code::NoEquilibrium,
            format!("model `{}` has no static equilibrium: its constraints cannot be met", model.name),
        )
        .at(model.span, "no coordinate can move")
        .hint("check the drives and loop-closing joints");
    }
    let j = &model.joints[model.speeds[speed.min(model.speeds.len() - 1)].joint];
    let _ = sys;
    let at = if it == 0 { "at the start configuration".to_string() } else { format!("after {it} Newton iterations") };
    let s = &model.speeds[speed.min(model.speeds.len() - 1)];
    let along = if j.nu > 1 { format!(" along `{}`", s.name) } else { String::new() };
    Diagnostic::error(Code::NoEquilibrium, format!("model `{}` has no static equilibrium: nothing holds joint `{}`{along} ({at})", model.name, j.name))
        .at(j.span, "this joint's motion meets no restoring load")
        .note("the stiffness matrix is singular: the mechanism has a free rigid motion (a joint without spring, stop or drive that gravity does not hold either, or a free body)")
        .hint("add a spring-damper or a drive on this joint, or start a simulation from the given state instead of `start = equilibrium`")
}

fn stalled(sys: &System, model: &Model, e: &Eval, it: usize, force_scale: f64) -> Diagnostic {
    let _ = sys;
    let Some(worst) = (0..e.r.len()).max_by(|&a, &b| e.r[a].abs().total_cmp(&e.r[b].abs())) else {
        return no_equilibrium(sys, model, 0, it);
    };
    let j = &model.joints[model.speeds[worst].joint];
    Diagnostic::error(
        Code::EquilibriumStalled,
        format!(
            "the equilibrium iteration of model `{}` stalled after {it} iterations: the load at joint `{}` is still {} (of {} at the start)",
            model.name,
            j.name,
            crate::diag::num(e.r[worst].abs()),
            crate::diag::num(force_scale)
        ),
    )
    .at(j.span, "unbalanced here")
    .note("Newton's method with line search could not reduce the residual further: the equilibrium may not exist near the start configuration (a load beyond what a spring can hold, a buckling-like snap)")
    .hint("start closer to the expected equilibrium (`initial` values), or check the loads and stiffnesses")
}
