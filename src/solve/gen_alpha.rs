//! Generalized-α for the index-3 constrained equations of motion.
//!
//! Chung & Hulbert (1993), in the form of Arnold & Brüls (2007, *Multibody Syst. Dyn.* 18,
//! 185–202) for constrained systems: with the true accelerations u̇ and the algorithmic
//! accelerations a,
//!
//!   r(t_{n+1}, q_{n+1}, u_{n+1}, u̇_{n+1}, λ_{n+1}) = 0,   Φ(q_{n+1}, t_{n+1}) = 0,
//!   (1 − α_m) a_{n+1} + α_m a_n = (1 − α_f) u̇_{n+1} + α_f u̇_n,
//!   u_{n+1} = u_n + h (1 − γ) a_n + h γ a_{n+1},
//!   q_{n+1} = q_n + h u_n + h² (½ − β) a_n + h² β a_{n+1},
//!
//! α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ + α_f − α_m, β = ¼ (γ + ½)²: second
//! order, unconditionally stable for linear problems, spectral radius ρ∞ at h ω → ∞.
//! Newton's method solves for (u̇_{n+1}, λ_{n+1}) with the exact iteration matrix
//!
//!   [ M + γ' C + β' K   Gᵀ ]    γ' = h γ c, β' = h² β c, c = (1 − α_f)/(1 − α_m),
//!   [ G                 0  ]
//!
//! (M, C, K symbolic, `formulate::implicit`; the constraint rows are scaled by 1/β' so that
//! the matrix stays well conditioned as h → 0, Bottasso, Bauchau & Cardona 2007). The
//! iteration matrix is factorised once per step (modified Newton); a step that does not
//! converge climbs a retry ladder: half the step, then a fresh matrix every iteration, then
//! more iterations; then the run stops with E0610 naming time, step and the coordinate or
//! constraint with the largest residual. Step-size control, when no fixed step is given,
//! uses the local error estimate h² |β − 1/6| |u̇_{n+1} − u̇_n| of the positions (the leading
//! term of q's truncation error for these second-order schemes, Géradin & Cardona 2001,
//! §5.4) against rtol/atol. The method needs q̇ = u (every coordinate its own speed): models
//! with quaternions (spherical and free joints) are refused with E0609.

// Index loops over several arrays at once read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::dense;
use super::dynamics::Dynamics;
use super::events::Watch;
use super::implicit_step::{self, Outcome, Stepper};
use super::rk::{Stats, StopReason};
use super::StepControl;
use crate::diag::{Code, Diagnostic};
use crate::eqn::{Node, Var};
use crate::formulate::System;
use crate::model::Model;

/// Settings of a generalized-α run.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Spectral radius at h ω → ∞ \[1\]: 1 no numerical damping, 0 the most.
    pub rho_inf: f64,
    /// Fixed step \[s\], or `None` for step-size control.
    pub step: Option<f64>,
    /// Tolerances, end time and step limits.
    pub control: StepControl,
}

/// The coefficients of the method for a given ρ∞.
#[derive(Clone, Copy, Debug)]
pub struct Coefficients {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub gamma: f64,
    pub beta: f64,
}

impl Coefficients {
    pub fn new(rho_inf: f64) -> Coefficients {
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 + alpha_f - alpha_m;
        let beta = 0.25 * (gamma + 0.5) * (gamma + 0.5);
        Coefficients { alpha_m, alpha_f, gamma, beta }
    }
}

/// Whether q̇ = u (every coordinate the integral of its own speed).
pub fn identity_kinematics(sys: &System) -> bool {
    sys.nq == sys.nu && sys.qdot.iter().enumerate().all(|(i, &n)| matches!(sys.dag.node(n), Node::Var(Var::U(k)) if k as usize == i))
}

/// Why an implicit method (`method`: its name) cannot run a model (E0609), if it cannot:
/// BDF needs q̇ = u; generalized-α runs every model.
pub fn unsupported(sys: &System, model: &Model, method: &str) -> Option<Diagnostic> {
    if let Some(s) = model.states.first() {
        return Some(
            Diagnostic::error(
                Code::SolverUnsupported,
                format!("{method} cannot integrate model `{}`: it has controller states", model.name),
            )
            .at(s.span, "a first-order state")
            .note("the implicit integrators are written for the second-order equations M u̇ = Q; controller states are first-order")
            .hint("use `solver = dop853` (or dopri5)"),
        );
    }
    if let Some(row) = sys.constraints.rows.iter().find(|r| r.owner.is_unilateral()) {
        let contact = matches!(row.owner, crate::formulate::constraints::RowOwner::Contact(_));
        return Some(
            Diagnostic::error(
                Code::SolverUnsupported,
                if contact {
                    format!(
                        "{method} cannot integrate model `{}`: contact `{}` has a touch-down impact (`restitution`)",
                        model.name, row.element
                    )
                } else {
                    format!(
                        "{method} cannot integrate model `{}`: joint `{}` has rigid stops (`stop = constraint`)",
                        model.name, row.element
                    )
                },
            )
            .at(row.span, "unilateral constraints with impacts")
            .note("in this version impacts are located and applied by the explicit integrators only")
            .hint(if contact {
                "use `solver = dop853` (or dopri5), or leave out `restitution` (a compliant tire only)"
            } else {
                "use `solver = dop853` (or dopri5), or make the stops stiff springs (`stop = spring`, the default)"
            }),
        );
    }
    if method == "gen_alpha" {
        return None;
    }
    let identity =
        sys.nq == sys.nu && sys.qdot.iter().enumerate().all(|(i, &n)| matches!(sys.dag.node(n), Node::Var(Var::U(k)) if k as usize == i));
    if identity {
        return None;
    }
    let j = model.joints.iter().find(|j| j.nq != j.nu || matches!(j.kind, crate::kinds::JointKind::Free)).or(model.joints.first())?;
    Some(
        Diagnostic::error(
            Code::SolverUnsupported,
            format!(
                "{method} cannot integrate model `{}`: joint `{}` ({}) has coordinates that are not the integrals of its speeds",
                model.name,
                j.name,
                j.kind.name()
            ),
        )
        .at(j.span, "its rotation is a quaternion (or its speeds are in body axes)")
        .note("this BDF integrates q̇ = u: its history of coordinates has no meaning for quaternions or body-axis speeds")
        .hint("use `solver = gen_alpha` (it updates rotations on their manifold) or `solver = dop853` for this model"),
    )
}

/// One recorded state: t, q, u, u̇, λ.
pub struct Sample<'a> {
    pub t: f64,
    pub y: &'a [f64],
    pub udot: &'a [f64],
    pub lambda: &'a [f64],
}

struct State {
    q: Vec<f64>,
    u: Vec<f64>,
    udot: Vec<f64>,
    a: Vec<f64>,
    lambda: Vec<f64>,
}

impl State {
    fn point(&self) -> PointRef<'_> {
        PointRef { q: &self.q, u: &self.u, udot: &self.udot, lambda: &self.lambda }
    }
}

/// The largest residual of a failed step: a speed (`Ok`) or a constraint row (`Err`).
#[derive(Clone, Copy, Debug)]
pub struct Worst {
    pub index: Result<usize, usize>,
    pub value: f64,
}

/// Scratch of the implicit integrators (generalized-α and BDF), sized once per run.
pub(super) struct Work {
    pub jac: Vec<f64>,
    pub perm: Vec<usize>,
    pub rhs: Vec<f64>,
    pub dx: Vec<f64>,
    /// \[r | K | C\] from the residual tapes.
    pub out: Vec<f64>,
    /// \[Φ | Φ_q | Φ_t | G\] from the position tape.
    pub pos: Vec<f64>,
    pub mass: Vec<f64>,
    /// The interpolated sample: state, u̇, λ.
    ys: Vec<f64>,
    uds: Vec<f64>,
    ls: Vec<f64>,
}

/// The active constraint rows of a run.
pub(super) fn active_rows(dy: &Dynamics, nc: usize) -> Vec<usize> {
    match &dy.constrained {
        Some(c) => (0..nc).filter(|&i| c.active[i]).collect(),
        None => Vec::new(),
    }
}

/// A point of an implicit integration.
#[derive(Clone, Copy)]
pub(super) struct PointRef<'a> {
    pub q: &'a [f64],
    pub u: &'a [f64],
    pub udot: &'a [f64],
    pub lambda: &'a [f64],
}

impl Work {
    pub(super) fn new(sys: &System, n: usize) -> Work {
        let (nq, nu, nc) = (sys.nq, sys.nu, sys.constraints.len());
        Work {
            jac: vec![0.0; n * n],
            perm: vec![0; n],
            rhs: vec![0.0; n],
            dx: vec![0.0; n],
            out: vec![0.0; nu + 2 * nu * nu],
            pos: vec![0.0; nc + nc * nq + nc + nc * nu],
            mass: vec![0.0; nu * (nu + 1) / 2],
            ys: vec![0.0; nq + nu],
            uds: vec![0.0; nu],
            ls: vec![0.0; nc],
        }
    }

    /// Evaluates r (with `jacobian`: and K, C) and, with constraints, the position level at
    /// the input already set in `dy`.
    pub(super) fn evaluate(&mut self, dy: &mut Dynamics, jacobian: bool) {
        let nu = dy.nu;
        let kr = dy.k_residual.expect("residual tapes built");
        dy.evals += 1;
        if jacobian {
            dy.eval_kernel(kr + 1, &mut self.out);
        } else {
            dy.eval_kernel(kr, &mut self.out[..nu]);
        }
        if !self.pos.is_empty() {
            dy.eval_kernel(dy.k_accel + 1, &mut self.pos);
        }
    }

    /// Factorises the Newton matrix [[M + cc C + ck K, Gᵀ], [G, 0]] over the `active` rows
    /// (M at the input set in `dy`, K and C from the last [`Work::evaluate`] with the
    /// Jacobian); `Err` when it is singular.
    pub(super) fn factor(&mut self, dy: &mut Dynamics, active: &[usize], cc: f64, ck: f64) -> Result<(), ()> {
        let (nq, nu) = (dy.nq, dy.nu);
        let nc = self.ls.len();
        let n = nu + active.len();
        dy.eval_mass_into(&mut self.mass);
        let kk = &self.out[nu..nu + nu * nu];
        let cm = &self.out[nu + nu * nu..nu + 2 * nu * nu];
        for i in 0..nu {
            for j in 0..nu {
                self.jac[i * n + j] = self.mass[System::mass_index(i, j)] + cc * cm[i * nu + j] + ck * kk[i * nu + j];
            }
        }
        let g0 = nc + nc * nq + nc;
        for (p, &ri) in active.iter().enumerate() {
            for j in 0..nu {
                let gv = self.pos[g0 + ri * nu + j];
                self.jac[(nu + p) * n + j] = gv;
                self.jac[j * n + nu + p] = gv;
            }
            for q2 in 0..active.len() {
                self.jac[(nu + p) * n + nu + q2] = 0.0;
            }
        }
        dense::lu(&mut self.jac, n, &mut self.perm, 1e-14).map_err(|_| ())
    }

    /// The equation with the largest residual in the last evaluation.
    pub(super) fn worst(&self, nu: usize, active: &[usize]) -> Worst {
        let (index, value) = (0..nu)
            .map(|i| (Ok(i), self.out[i].abs()))
            .chain(active.iter().map(|&ri| (Err(ri), self.pos[ri].abs())))
            .fold((Ok(0), 0.0), |m, x| if x.1 > m.1 { x } else { m });
        Worst { index, value }
    }

    /// The state between the points `a` (at t) and `b` (at t + h) at time `ts`, into the
    /// sample buffers: as [`Work::sample_between`] interpolates.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn interpolate(&mut self, dy: &mut Dynamics, t: f64, h: f64, a: PointRef, b: PointRef, ts: f64) {
        let qd0 = coordinate_rates(dy, t, a.q, a.u);
        let qd1 = coordinate_rates(dy, t + h, b.q, b.u);
        self.interpolate_with(dy, t, h, a, b, ts, &qd0, &qd1);
    }

    /// The interpolated state at `ts` from the coordinate rates at both ends.
    #[allow(clippy::too_many_arguments)]
    fn interpolate_with(&mut self, dy: &Dynamics, t: f64, h: f64, a: PointRef, b: PointRef, ts: f64, qd0: &[f64], qd1: &[f64]) {
        let (nq, nu, nc) = (a.q.len(), a.u.len(), a.lambda.len());
        let th = ((ts - t) / h).min(1.0);
        let (h00, h10, h01, h11) = (
            2.0 * th.powi(3) - 3.0 * th * th + 1.0,
            th.powi(3) - 2.0 * th * th + th,
            -2.0 * th.powi(3) + 3.0 * th * th,
            th.powi(3) - th * th,
        );
        for i in 0..nq {
            self.ys[i] = h00 * a.q[i] + h10 * h * qd0[i] + h01 * b.q[i] + h11 * h * qd1[i];
        }
        dy.normalize_quaternions(&mut self.ys);
        for i in 0..nu {
            self.ys[nq + i] = (1.0 - th) * a.u[i] + th * b.u[i];
            self.uds[i] = (1.0 - th) * a.udot[i] + th * b.udot[i];
        }
        for i in 0..nc {
            self.ls[i] = (1.0 - th) * a.lambda[i] + th * b.lambda[i];
        }
    }

    /// The interpolated state, u̇ and λ (after [`Work::interpolate`]).
    pub(super) fn interpolated(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.ys, &self.uds, &self.ls)
    }

    /// Calls `sample` at each of `samples[*next..]` in (t, t + h] (and, when t + h is the end
    /// time `t_end`, at any left at it by round-off): cubic Hermite interpolation of q from the
    /// rates q̇ = N(q) u at both ends, linear of u, u̇ and λ.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn sample_between(
        &mut self,
        dy: &mut Dynamics,
        t: f64,
        h: f64,
        a: PointRef,
        b: PointRef,
        samples: &[f64],
        next: &mut usize,
        t_end: f64,
        sample: &mut impl FnMut(&mut Dynamics, Sample),
    ) {
        let tnew = t + h;
        let within = |ts: f64| ts <= tnew * (1.0 + 1e-14) || ((tnew - t_end).abs() < 1e-9 * h && ts <= t_end * (1.0 + 1e-12));
        if *next >= samples.len() || !within(samples[*next]) {
            return;
        }
        let qd0 = coordinate_rates(dy, t, a.q, a.u);
        let qd1 = coordinate_rates(dy, tnew, b.q, b.u);
        while *next < samples.len() && within(samples[*next]) {
            let ts = samples[*next];
            self.interpolate_with(dy, t, h, a, b, ts, &qd0, &qd1);
            sample(dy, Sample { t: ts, y: &self.ys, udot: &self.uds, lambda: &self.ls });
            *next += 1;
        }
    }
}

/// Consistent start of an implicit run at (t, y0) (t = 0, or an event's time): u̇ and λ of the index-1 equations, or,
/// where M is singular and the constraints fix the motion, of the augmented equations.
pub(super) fn consistent_start(dy: &mut Dynamics, t: f64, y0: &[f64]) -> Result<(Vec<f64>, Vec<f64>), super::dynamics::Fault> {
    let nq = dy.nq;
    let mut ydot = vec![0.0; y0.len()];
    match dy.rhs(t, y0, &mut ydot) {
        Ok(()) => Ok((ydot[nq..].to_vec(), dy.constrained.as_ref().map(|c| c.lambda.clone()).unwrap_or_default())),
        Err(super::dynamics::Fault::MassMatrix { .. }) if dy.constrained.is_some() => dy.augmented_start(t, y0),
        Err(f) => Err(f),
    }
}

/// Integrates from the consistent state `y0` (positions and velocities on the constraints).
/// `sample` is called at each of `samples` (cubic Hermite interpolation of q, linear of u, u̇
/// and λ between steps).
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
    let st = State { q: y0[..nq].to_vec(), u: y0[nq..].to_vec(), udot: udot0.clone(), a: udot0, lambda: lambda0 };
    watch.arm(dy, 0.0, y0, Some((&st.udot, &st.lambda)));
    let mut next = 0;
    while next < samples.len() && samples[next] <= 0.0 {
        sample(dy, Sample { t: 0.0, y: y0, udot: &st.udot, lambda: &st.lambda });
        next += 1;
    }
    let c = &s.control;
    let h = s.step.or(c.first_step).unwrap_or((c.t_end * 1e-3).min(c.max_step)).min(c.max_step);
    let trial = State { q: st.q.clone(), u: st.u.clone(), udot: st.udot.clone(), a: st.a.clone(), lambda: st.lambda.clone() };
    let mut stepper =
        GenAlpha { sys, co: Coefficients::new(s.rho_inf), w: Work::new(sys, nu + active.len()), active, st, trial, control: c };
    implicit_step::run(dy, &mut stepper, c, s.step, h, samples, next, evals0, watch, sample)
}

/// A generalized-α run: the current state and the trial step from it.
struct GenAlpha<'a> {
    sys: &'a System,
    active: Vec<usize>,
    co: Coefficients,
    st: State,
    trial: State,
    w: Work,
    control: &'a StepControl,
}

impl Stepper for GenAlpha<'_> {
    fn attempt(&mut self, dy: &mut Dynamics, t: f64, h: f64, fresh: bool, iters: usize) -> Result<(), Worst> {
        step(dy, self.sys, &self.active, &self.co, t, h, &self.st, &mut self.trial, &mut self.w, fresh, iters, self.control)
    }

    /// The local error estimate h² |β − 1/6| |u̇_{n+1} − u̇_n| of the positions; second order.
    fn error(&self, dy: &Dynamics, h: f64) -> (f64, f64) {
        let (nu, s, st, trial) = (self.sys.nu, self.control, &self.st, &self.trial);
        let c = (self.co.beta - 1.0 / 6.0).abs().max(1.0 / 24.0);
        let mut e2 = 0.0;
        for i in 0..nu {
            let e = h * h * c * (trial.udot[i] - st.udot[i]);
            let sc = s.atol + s.rtol * if dy.identity_kinematics { trial.q[i].abs().max(st.q[i].abs()) } else { 1.0 };
            e2 += (e / sc) * (e / sc);
        }
        ((e2 / nu.max(1) as f64).sqrt(), 2.0)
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
        self.w.sample_between(dy, t, h, self.st.point(), self.trial.point(), samples, next, t_end, sample);
        std::mem::swap(&mut self.st, &mut self.trial);
    }

    fn state(&self) -> Vec<f64> {
        self.st.q.iter().chain(&self.st.u).copied().collect()
    }

    fn parts(&mut self) -> (&mut Work, PointRef<'_>, PointRef<'_>) {
        (&mut self.w, self.st.point(), self.trial.point())
    }

    /// The algorithmic acceleration restarts at the true one (as at t = 0).
    fn restart(&mut self, dy: &mut Dynamics, t: f64, y: &[f64]) -> Result<(), super::dynamics::Fault> {
        let nq = self.sys.nq;
        let (udot, lambda) = consistent_start(dy, t, y)?;
        self.st.q.copy_from_slice(&y[..nq]);
        self.st.u.copy_from_slice(&y[nq..]);
        self.st.a.copy_from_slice(&udot);
        self.st.udot = udot;
        self.st.lambda = lambda;
        Ok(())
    }
}

/// q̇ = N(q) u.
fn coordinate_rates(dy: &mut Dynamics, t: f64, q: &[f64], u: &[f64]) -> Vec<f64> {
    if dy.identity_kinematics {
        return u.to_vec();
    }
    let y: Vec<f64> = q.iter().chain(u).copied().collect();
    dy.kinematic_rates(t, &y)
}

/// q_{n+1} from the increment Δ = h u_n + h² (½ − β) a_n + h² β a_{n+1} in the speeds'
/// directions: q_n + Δ when q̇ = u; otherwise the midpoint rule on the coordinates'
/// manifold, q_n + N(q_m) Δ with q_m = q_n + ½ N(q_n) Δ (quaternions renormalised), which
/// keeps the update second order for rotations whose speeds are body-axis angular
/// velocities (spherical and free joints) or translations in body axes (free joints).
#[allow(clippy::too_many_arguments)]
fn position_update(dy: &mut Dynamics, t: f64, q0: &[f64], u0: &[f64], a0: &[f64], a1: &[f64], h: f64, co: &Coefficients, out: &mut [f64]) {
    let nu = u0.len();
    let increment = |i: usize| h * u0[i] + h * h * (0.5 - co.beta) * a0[i] + h * h * co.beta * a1[i];
    if dy.identity_kinematics {
        // The common case, inside every Newton iteration: no scratch needed.
        for i in 0..nu {
            out[i] = q0[i] + increment(i);
        }
        return;
    }
    let delta: Vec<f64> = (0..nu).map(increment).collect();
    let nq = q0.len();
    let n0 = coordinate_rates(dy, t, q0, &delta);
    let mut ym: Vec<f64> = (0..nq).map(|i| q0[i] + 0.5 * n0[i]).collect();
    ym.extend(vec![0.0; nu]);
    dy.normalize_quaternions(&mut ym);
    let nm = coordinate_rates(dy, t, &ym[..nq], &delta);
    let mut y1: Vec<f64> = (0..nq).map(|i| q0[i] + nm[i]).collect();
    y1.extend(vec![0.0; nu]);
    dy.normalize_quaternions(&mut y1);
    out.copy_from_slice(&y1[..nq]);
}

/// Newton on (u̇_{n+1}, λ_{n+1}) for one step of size h from `st` into `out`.
#[allow(clippy::too_many_arguments)]
fn step(
    dy: &mut Dynamics,
    sys: &System,
    active: &[usize],
    co: &Coefficients,
    t: f64,
    h: f64,
    st: &State,
    out: &mut State,
    w: &mut Work,
    fresh: bool,
    iters: usize,
    s: &StepControl,
) -> Result<(), Worst> {
    let nu = sys.nu;
    let n = nu + active.len();
    let c = (1.0 - co.alpha_f) / (1.0 - co.alpha_m);
    let gp = h * co.gamma * c;
    let bp = h * h * co.beta * c;
    let tn = t + h;
    // Predictor: the same true acceleration and multipliers.
    out.udot.copy_from_slice(&st.udot);
    out.lambda.copy_from_slice(&st.lambda);
    let mut worst = Worst { index: Ok(0), value: f64::INFINITY };
    let mut last_dnorm = f64::INFINITY;
    for it in 0..iters {
        for i in 0..nu {
            out.a[i] = (co.alpha_f * st.udot[i] - co.alpha_m * st.a[i] + (1.0 - co.alpha_f) * out.udot[i]) / (1.0 - co.alpha_m);
            out.u[i] = st.u[i] + h * (1.0 - co.gamma) * st.a[i] + h * co.gamma * out.a[i];
        }
        position_update(dy, tn, &st.q, &st.u, &st.a, &out.a, h, co, &mut out.q);
        dy.set_input(tn, &out.q, &out.u, &out.udot, &out.lambda);
        let build = it == 0 || fresh;
        w.evaluate(dy, build);
        // Residual vector: r and Φ/β'.
        for i in 0..nu {
            w.rhs[i] = -w.out[i];
        }
        for (p, &ri) in active.iter().enumerate() {
            w.rhs[nu + p] = -w.pos[ri] / bp;
        }
        if w.rhs.iter().any(|v| !v.is_finite()) {
            return Err(Worst { index: Ok(0), value: f64::NAN });
        }
        if build && w.factor(dy, active, gp, bp).is_err() {
            return Err(worst);
        }
        dense::lu_solve(&w.jac, n, &w.perm, &w.rhs, &mut w.dx);
        for i in 0..nu {
            out.udot[i] += w.dx[i];
        }
        for (p, &ri) in active.iter().enumerate() {
            out.lambda[ri] += w.dx[nu + p];
        }
        // Convergence on the position increment β' Δu̇ and the constraint residual.
        let mut e2 = 0.0;
        for i in 0..nu {
            let dq = bp * w.dx[i];
            let sc = s.atol + s.rtol * if dy.identity_kinematics { out.q[i].abs() } else { 1.0 };
            e2 += (dq / sc) * (dq / sc);
        }
        let dnorm = (e2 / nu.max(1) as f64).sqrt();
        worst = w.worst(nu, active);
        // The increments cannot fall below the round-off of the equations: ε times the size
        // of their terms (positions of the joint points, inertial and constraint loads)
        // carried through the iteration matrix, e.g. 1e-15 rad for the squeezer's 7 cm
        // geometry. Tight tolerances on coordinates near zero (scale atol alone: 1e-13)
        // ask 1e-3 of that for convergence, below the floor; an increment within a tenth of
        // the tolerance that no longer halves is that floor, and further iterations cannot
        // improve the solution (Hairer & Wanner, Solving ODEs II, §IV.8: convergence is
        // judged by the rate of the increments).
        let done = newton_converged(it, dnorm, last_dnorm);
        last_dnorm = dnorm;
        if done {
            // Final update of the kinematic variables with the converged u̇.
            for i in 0..nu {
                out.a[i] = (co.alpha_f * st.udot[i] - co.alpha_m * st.a[i] + (1.0 - co.alpha_f) * out.udot[i]) / (1.0 - co.alpha_m);
                out.u[i] = st.u[i] + h * (1.0 - co.gamma) * st.a[i] + h * co.gamma * out.a[i];
            }
            position_update(dy, tn, &st.q, &st.u, &st.a, &out.a, h, co, &mut out.q);
            return Ok(());
        }
    }
    Err(worst)
}

/// Whether a Newton iteration of an implicit step has converged: the scaled increment norm
/// `dnorm` (1 = the tolerance) below 1e-3, or, from the second iteration on, within a tenth
/// of the tolerance and no longer halving (`last`: the previous norm) — the round-off floor
/// of the equations, which further iterations cannot pass. Shared by gen-α and BDF2.
pub(super) fn newton_converged(it: usize, dnorm: f64, last: f64) -> bool {
    dnorm <= 1e-3 || (it >= 1 && dnorm <= 0.1 && dnorm > 0.5 * last)
}

/// E0610: the step could not converge even at the last rung of the ladder.
/// `adaptive`: the run had step-size control (no fixed `step`).
pub fn newton_failure(sys: &System, model: &Model, method: &str, adaptive: bool, t: f64, h: f64, worst: &Worst) -> Diagnostic {
    let (what, span) = match worst.index {
        Ok(i) if i < model.speeds.len() => {
            (format!("the equation of motion of `{}`", model.speeds[i].name), model.joints[model.speeds[i].joint].span)
        }
        Ok(_) => ("the equations of motion".to_string(), model.span),
        Err(r) => (format!("constraint {}", super::constrained::row_name(&sys.constraints, r)), sys.constraints.rows[r].span),
    };
    Diagnostic::error(Code::NewtonFailed, format!("the {method} step at t = {t:.6} s (h = {h:.3e} s) did not converge: {what} has the largest residual, {}", crate::diag::num(worst.value)))
        .at(span, "largest residual here")
        .note(if adaptive {
            "tried: half the step, a fresh iteration matrix every iteration, 25 iterations, and smaller steps down to 1e-12 s; the samples up to this time are kept and the result is marked partial"
        } else {
            "tried: half the step, a fresh iteration matrix every iteration, 25 iterations; the samples up to this time are kept and the result is marked partial"
        })
        .hint(if adaptive {
            // Step control already went down to round-off: a smaller step is no remedy.
            "look for a load that changes abruptly or grows without bound here, or a configuration where the constraints lose rank; if `rtol`/`atol` ask for more digits than the coordinates have (below 1e-14 relative), loosen them"
        } else {
            "use a smaller `step` (or none, for step-size control), or look for a load that changes abruptly here"
        })
}

impl Dynamics {
    /// M at the state in `input`, lower triangle packed, into `out`.
    pub(super) fn eval_mass_into(&mut self, out: &mut [f64]) {
        self.eval_mass();
        out.copy_from_slice(self.mass_packed());
    }
}
