//! The state derivative of a compiled model: y = \[q; u\], ẏ = \[N(q) u; M(q)⁻¹ Q(t, q, u)\].
//!
//! The dynamics tape computes u̇ directly (by the articulated-body algorithm on the DAG, see
//! `formulate::aba`) together with its pivots, which are checked here against M's diagonal.
//! [`Dynamics`] owns the kernels and all scratch, sized once: evaluating a derivative never
//! allocates.

use crate::backend::tape::Tape;
use crate::backend::{jit, Backend, Compiled, Interpreted, Kernel};
pub use crate::formulate::Guard;
use crate::formulate::System;

/// Why a derivative could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// Component `index` of ẏ is not finite.
    NonFinite { index: usize },
    /// The length of spring-damper guard `guard` (index in `System::guards`) fell to zero.
    SpringCollapsed { guard: usize },
    /// The mass matrix is singular to working precision: the articulated-body pivot of speed
    /// `pivot` is not above 1e-14 of M's diagonal entry.
    MassMatrix { pivot: usize },
    /// The active constraint rows became dependent (G M⁻¹ Gᵀ singular at `row`): the mechanism
    /// reached a singular position, e.g. a toggle or lock-up.
    Constraints { row: usize },
}

/// The tapes of a system (scheduled by `analysis::compiled`, the one builder).
#[derive(Clone, Debug)]
pub struct Tapes {
    /// \[u̇ (nu) | q̇ (nq) | articulated-body pivots (nu) | guarded lengths\], and for a
    /// model with constraint rows also \[M (lower triangle) | G | γ\] (fused: one pass).
    pub dynamics: Tape,
    pub outputs: Tape,
    /// Kinetic and potential energy, for run summaries.
    pub energy: Tape,
    /// The lower triangle of M, row-major (diagnostics and later analyses).
    pub mass: Tape,
    /// Tapes of the constraint rows, when there are any.
    pub constraints: Option<ConstraintTapes>,
    /// Residual-form tapes for the implicit integrators and equilibrium (built when an
    /// analysis of the model needs them, `analysis::compiled`).
    pub implicit: Option<ImplicitTapes>,
}

/// The residual r(t, q, u, u̇, λ) and its Jacobians (see `formulate::implicit`).
#[derive(Clone, Debug)]
pub struct ImplicitTapes {
    /// \[r (nu)\].
    pub residual: Tape,
    /// \[r (nu) | K (nu × nu) | C (nu × nu)\].
    pub jacobian: Tape,
}

/// Tapes of the constraint rows (nc rows; see `formulate::constraints`).
#[derive(Clone, Debug)]
pub struct ConstraintTapes {
    /// \[G (nc × nu, row-major) | γ (nc)\]: the acceleration level, every derivative.
    pub acceleration: Tape,
    /// \[Φ (nc) | Φ_q (nc × nq) | Φ_t (nc) | G (nc × nu)\]: assembly and projection.
    pub position: Tape,
}

impl Tapes {
    /// All tapes, in kernel order.
    pub fn all(&self) -> Vec<&Tape> {
        let mut v = vec![&self.dynamics, &self.outputs, &self.energy, &self.mass];
        if let Some(c) = &self.constraints {
            v.push(&c.acceleration);
            v.push(&c.position);
        }
        if let Some(i) = &self.implicit {
            v.push(&i.residual);
            v.push(&i.jacobian);
        }
        v
    }

    /// The emitted Rust of all tapes (what `mbdc eqs` prints).
    pub fn emit(&self, model_name: &str) -> String {
        crate::backend::emit::emit(model_name, &self.all())
    }
}

/// Evaluations between refreshes of the diagonal of M used to screen the pivots.
const SCALE_REFRESH: u32 = 64;

pub struct Dynamics {
    pub nq: usize,
    pub nu: usize,
    pub backend: Backend,
    kernels: Vec<Box<dyn Kernel>>,
    input: Vec<f64>,
    work: Vec<Vec<f64>>,
    buf: Vec<f64>,
    pub quaternions: Vec<usize>,
    /// Number of derivative evaluations.
    pub evals: u64,
    n_mass: usize,
    /// M's diagonal at the last refresh (every [`SCALE_REFRESH`] evaluations): the cheap
    /// first test of the pivots. \[kg, kg·m or kg·m² per speed\].
    diag_scale: Vec<f64>,
    /// Evaluations until the next refresh of `diag_scale`.
    until_refresh: u32,
    /// Scratch for M, lower triangle packed.
    mass_buf: Vec<f64>,
    /// Smallest admissible length of each guarded spring (set by [`Dynamics::arm_guards`];
    /// −∞ for springs that need no guard).
    guard_min: Vec<f64>,
    /// Constraint solution state (`None` for an unconstrained tree).
    pub constrained: Option<super::constrained::Constrained>,
    /// Kernel index of the constraint tapes (acceleration; position follows).
    pub(super) k_accel: usize,
    /// Kernel index of the residual tape (jacobian follows), when built.
    pub(super) k_residual: Option<usize>,
    /// q̇ = u for every coordinate (no quaternions, no body-axis speeds).
    pub identity_kinematics: bool,
}

/// Kernel indices (the optional constraint and residual kernels follow, see
/// [`Dynamics::k_accel`] and [`Dynamics::k_residual`]).
const K_DYNAMICS: usize = 0;
const K_OUTPUTS: usize = 1;
const K_ENERGY: usize = 2;
const K_MASS: usize = 3;

impl Dynamics {
    /// Builds the evaluator; the compiled back ends compile here (rustc: or load from the
    /// cache).
    pub fn new(sys: &System, tapes: &Tapes, backend: Backend, model_name: &str, p: &[f64]) -> Result<Dynamics, jit::JitError> {
        match backend {
            Backend::Interp => Ok(Dynamics::interpreted(sys, tapes, p)),
            Backend::Cranelift => {
                let code = crate::backend::cranelift::compile(&tapes.all())?;
                let mut ks = Vec::new();
                for t in tapes.all() {
                    ks.push(Box::new(Compiled::cranelift(code.clone(), t)?) as Box<dyn Kernel>);
                }
                Ok(Dynamics::with_kernels(sys, tapes, backend, ks, p))
            }
            Backend::Rustc => {
                let lib = jit::compile(&tapes.emit(model_name))?;
                let mut ks = Vec::new();
                for t in tapes.all() {
                    ks.push(Box::new(Compiled::new(lib.clone(), t)?) as Box<dyn Kernel>);
                }
                Ok(Dynamics::with_kernels(sys, tapes, backend, ks, p))
            }
        }
    }

    /// An interpreting evaluator (which needs no compiler, so it cannot fail to start).
    pub fn interpreted(sys: &System, tapes: &Tapes, p: &[f64]) -> Dynamics {
        let kernels = tapes.all().into_iter().map(|t| Box::new(Interpreted(t.clone())) as Box<dyn Kernel>).collect();
        Dynamics::with_kernels(sys, tapes, Backend::Interp, kernels, p)
    }

    /// The evaluator over kernels of `tapes.all()`, in that order.
    fn with_kernels(sys: &System, tapes: &Tapes, backend: Backend, kernels: Vec<Box<dyn Kernel>>, p: &[f64]) -> Dynamics {
        let work = kernels
            .iter()
            .map(|k| {
                let mut w = vec![0.0; k.work_len()];
                k.init_work(&mut w);
                w
            })
            .collect();
        let layout = *tapes.dynamics.layout();
        let mut input = vec![0.0; layout.n_inputs()];
        let p0 = 1 + layout.nq + 2 * layout.nu;
        input[p0..p0 + p.len()].copy_from_slice(p);
        let n_mass = sys.nu * (sys.nu + 1) / 2;
        let nbuf = kernels.iter().map(|k| k.n_outputs()).max().unwrap_or(0);
        Dynamics {
            nq: sys.nq,
            nu: sys.nu,
            backend,
            kernels,
            input,
            work,
            buf: vec![0.0; nbuf],
            quaternions: sys.quaternions.clone(),
            evals: 0,
            n_mass,
            diag_scale: vec![0.0; sys.nu],
            until_refresh: 0,
            mass_buf: vec![0.0; n_mass],
            guard_min: vec![f64::NEG_INFINITY; sys.guards.len()],
            constrained: (!sys.constraints.is_empty()).then(|| super::constrained::Constrained::new(sys)),
            k_accel: 4,
            k_residual: tapes.implicit.as_ref().map(|_| if tapes.constraints.is_some() { 6 } else { 4 }),
            identity_kinematics: super::gen_alpha::identity_kinematics(sys),
        }
    }

    /// Sets the whole input: time, coordinates, speeds, their derivatives and the multipliers.
    pub(super) fn set_input(&mut self, t: f64, q: &[f64], u: &[f64], udot: &[f64], lambda: &[f64]) {
        let (nq, nu) = (self.nq, self.nu);
        self.input[0] = t;
        self.input[1..1 + nq].copy_from_slice(q);
        self.input[1 + nq..1 + nq + nu].copy_from_slice(u);
        self.input[1 + nq + nu..1 + nq + 2 * nu].copy_from_slice(udot);
        let l0 = self.input.len() - lambda.len();
        self.input[l0..].copy_from_slice(lambda);
    }

    /// Sets parameter `i` to `value` for every later evaluation (an event's `set`). Nothing
    /// is precomputed from the parameters but the screen of the mass matrix's pivots, which
    /// is refreshed at the next evaluation.
    pub fn set_param(&mut self, i: usize, value: f64) {
        let p0 = 1 + self.nq + 2 * self.nu;
        self.input[p0 + i] = value;
        self.until_refresh = 0;
    }

    /// The input vector as last set (t, q, u, u̇, p, λ).
    pub(super) fn input(&self) -> &[f64] {
        &self.input
    }

    /// Offsets in the dynamics output of M and of \[G | γ\] (constrained models).
    pub(super) fn fused_offsets(&self) -> (usize, usize) {
        let m0 = 2 * self.nu + self.nq + self.guard_min.len();
        (m0, m0 + self.n_mass)
    }

    /// The output of the last dynamics evaluation.
    pub(super) fn fused_buffer(&self) -> &[f64] {
        &self.buf
    }

    /// q̇ = N(q) u at (t, y), without checks.
    pub(super) fn kinematic_rates(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        let (nq, nu) = (self.nq, self.nu);
        self.set_state(t, y);
        self.kernels[K_DYNAMICS].eval(&self.input, &mut self.work[K_DYNAMICS], &mut self.buf);
        self.buf[nu..nu + nq].to_vec()
    }

    /// Evaluates kernel `k` at the state in `input` into `out`.
    pub(super) fn eval_kernel(&mut self, k: usize, out: &mut [f64]) {
        self.kernels[k].eval(&self.input, &mut self.work[k], out);
    }

    /// Sets the guard thresholds from the start state: zero length for every point-to-point
    /// spring, and 1e-6 of the start length for those whose free length or damping is not zero.
    /// A spring already at zero length fails at once.
    pub fn arm_guards(&mut self, sys: &System, p: &[f64], y0: &[f64]) {
        let nq = sys.nq;
        let var = |v: crate::eqn::Var| match v {
            crate::eqn::Var::Q(i) => y0[i as usize],
            crate::eqn::Var::U(i) => y0[nq + i as usize],
            crate::eqn::Var::P(i) => p.get(i as usize).copied().unwrap_or(0.0),
            _ => 0.0,
        };
        for (k, g) in sys.guards.iter().enumerate() {
            let v = sys.dag.eval(&[g.node, g.active], var);
            // At zero length the direction d/ℓ is 0/0 for every spring; a free length or damping
            // also makes the force jump there, so those stop a little before.
            self.guard_min[k] = if v[1] != 0.0 { 1e-6 * v[0] } else { 0.0 };
        }
    }

    pub(super) fn set_state(&mut self, t: f64, y: &[f64]) {
        let (nq, nu) = (self.nq, self.nu);
        self.input[0] = t;
        self.input[1..1 + nq + nu].copy_from_slice(&y[..nq + nu]);
    }

    /// ẏ at (t, y).
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Fault> {
        self.evals += 1;
        self.set_state(t, y);
        let (nq, nu) = (self.nq, self.nu);
        self.kernels[K_DYNAMICS].eval(&self.input, &mut self.work[K_DYNAMICS], &mut self.buf);
        let lengths = &self.buf[2 * nu + nq..2 * nu + nq + self.guard_min.len()];
        if let Some(guard) = lengths.iter().zip(&self.guard_min).position(|(l, m)| l.is_nan() || *l <= *m) {
            return Err(Fault::SpringCollapsed { guard });
        }
        if let Some(pivot) = self.singular_pivot() {
            return Err(Fault::MassMatrix { pivot });
        }
        dy[..nq].copy_from_slice(&self.buf[nu..nu + nq]);
        dy[nq..nq + nu].copy_from_slice(&self.buf[..nu]);
        if self.constrained.is_some() {
            self.constrain_accelerations(&mut dy[nq..nq + nu])?;
        }
        if let Some(index) = dy[..nq + nu].iter().position(|v| !v.is_finite()) {
            return Err(Fault::NonFinite { index });
        }
        Ok(())
    }

    /// The first speed whose articulated-body pivot (in `buf`, state set) has lost all its
    /// digits, p ≤ 1e-14 M_kk: M is singular to working precision there.
    ///
    /// M's diagonal is not part of the dynamics tape (for a chain it would nearly double it);
    /// a pivot is first compared with 1e-8 of M's diagonal from the last refresh, and only a
    /// pivot that small is tested exactly, against M evaluated at this state. The refresh
    /// every [`SCALE_REFRESH`] evaluations keeps the first test valid unless M_kk grows
    /// a million-fold in between.
    fn singular_pivot(&mut self) -> Option<usize> {
        let (nq, nu) = (self.nq, self.nu);
        if self.until_refresh == 0 {
            self.eval_mass();
            for k in 0..nu {
                self.diag_scale[k] = self.mass_buf[System::mass_index(k, k)].abs();
            }
            self.until_refresh = SCALE_REFRESH;
        }
        self.until_refresh -= 1;
        let pivots = &self.buf[nu + nq..2 * nu + nq];
        let bad = |p: f64| p.is_nan() || p <= 0.0 || p.is_infinite();
        if let Some(k) = pivots.iter().position(|&p| bad(p)) {
            return Some(k);
        }
        if !pivots.iter().zip(&self.diag_scale).any(|(p, d)| *p <= 1e-8 * d) {
            return None;
        }
        let pivots: Vec<f64> = pivots.to_vec(); // rare path: M is near-singular
        self.eval_mass();
        (0..nu).find(|&k| pivots[k] <= 1e-14 * self.mass_buf[System::mass_index(k, k)].abs())
    }

    /// M at the state in `input`, into `mass_buf`.
    pub(super) fn eval_mass(&mut self) {
        self.kernels[K_MASS].eval(&self.input, &mut self.work[K_MASS], &mut self.mass_buf);
    }

    /// M at the state in `input`, lower triangle packed (after [`Dynamics::eval_mass`]).
    pub(super) fn mass_packed(&self) -> &[f64] {
        &self.mass_buf
    }

    /// The mass matrix at (t, y), lower triangle packed.
    pub fn mass_matrix(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        self.set_state(t, y);
        let mut m = vec![0.0; self.n_mass];
        self.kernels[K_MASS].eval(&self.input, &mut self.work[K_MASS], &mut m);
        m
    }

    /// Outputs at (t, y) with u̇ = `udot` (needed only for acceleration outputs) and the
    /// multipliers of the last derivative evaluation (reactions).
    pub fn outputs(&mut self, t: f64, y: &[f64], udot: &[f64], out: &mut [f64]) {
        self.set_state(t, y);
        let (nq, nu) = (self.nq, self.nu);
        self.input[1 + nq + nu..1 + nq + 2 * nu].copy_from_slice(udot);
        if let Some(c) = &self.constrained {
            let l0 = self.input.len() - c.lambda.len();
            self.input[l0..].copy_from_slice(&c.lambda);
        }
        self.kernels[K_OUTPUTS].eval(&self.input, &mut self.work[K_OUTPUTS], out);
    }

    /// Outputs at (t, y) with the given u̇ and multipliers.
    pub fn outputs_with(&mut self, t: f64, y: &[f64], udot: &[f64], lambda: &[f64], out: &mut [f64]) {
        let nq = self.nq;
        self.set_input(t, &y[..nq], &y[nq..], udot, lambda);
        self.kernels[K_OUTPUTS].eval(&self.input, &mut self.work[K_OUTPUTS], out);
    }

    /// Kinetic and potential energy at (t, y) \[J\].
    pub fn energy(&mut self, t: f64, y: &[f64]) -> (f64, f64) {
        self.set_state(t, y);
        let mut e = [0.0; 2];
        self.kernels[K_ENERGY].eval(&self.input, &mut self.work[K_ENERGY], &mut e);
        (e[0], e[1])
    }

    /// After each accepted step: brings quaternions back to unit length and the state back
    /// onto the constraint manifold (projection, when the drift exceeds the tolerance).
    /// Returns whether `y` changed.
    pub fn normalize(&mut self, t: f64, y: &mut [f64]) -> Result<bool, Fault> {
        let mut changed = self.normalize_quaternions(y);
        if self.constrained.is_some() {
            changed |= self.project(t, y)?;
        }
        Ok(changed)
    }

    /// Brings quaternions back to unit length; whether any changed.
    pub fn normalize_quaternions(&self, y: &mut [f64]) -> bool {
        let changed = !self.quaternions.is_empty();
        for &o in &self.quaternions {
            let n = (y[o] * y[o] + y[o + 1] * y[o + 1] + y[o + 2] * y[o + 2] + y[o + 3] * y[o + 3]).sqrt();
            if n > 0.0 {
                for v in &mut y[o..o + 4] {
                    *v /= n;
                }
            }
        }
        changed
    }
}
