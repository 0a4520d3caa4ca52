//! Constrained motion on the explicit integrators: accelerations from the index-1 equations
//! with multipliers, projection onto the constraint manifold after each step, and assembly of
//! the initial state (positions and velocities) with a rank check of the constraint Jacobian
//! (in `assembly`).
//!
//! With u̇_f = M⁻¹Q the unconstrained accelerations (articulated-body algorithm), the
//! constrained ones solve M u̇ = Q − Gᵀλ, G u̇ = γ:
//!
//!   (G M⁻¹ Gᵀ) λ = G u̇_f − γ,   u̇ = u̇_f − M⁻¹ Gᵀ λ,
//!
//! over the independent rows found at assembly (redundant rows carry λ = 0). The
//! acceleration-level (index-1) equations let positions and velocities drift off Φ = 0 and
//! Φ̇ = 0 by the integration error; after each accepted step the state is projected back
//! (minimum-norm Newton corrections, Eich 1993; Hairer & Wanner, *Solving ODEs II*, §VII.2)
//! when the drift exceeds the tolerance, and the largest drift is reported.

// Index loops over several arrays at once read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

mod assembly;

pub use assembly::{assemble, Assembly};

use super::dense;
use super::dynamics::{Dynamics, Fault};
use crate::formulate::constraints::Constraints;
use crate::formulate::System;

/// Numbers of the constraint solution, carried by [`Dynamics`].
#[derive(Clone, Debug)]
pub struct Constrained {
    pub nc: usize,
    /// Rows taking part (independent at assembly); set with [`Constrained::set_active`].
    pub active: Vec<bool>,
    /// Indices of the active rows.
    rows: Vec<usize>,
    /// Multipliers of the last derivative evaluation (0 for inactive rows).
    pub lambda: Vec<f64>,
    /// Position drift |Φ|∞ and velocity drift |Φ̇|∞ above which a step is projected.
    pub position_tol: f64,
    pub velocity_tol: f64,
    /// Largest |Φ|∞ and |Φ̇|∞ met after a step, before projection.
    pub max_position_drift: f64,
    pub max_velocity_drift: f64,
    /// Number of projections.
    pub projections: u64,
    /// Per row: the coefficient of restitution of a unilateral row (stop or contact; `None`:
    /// an equality row).
    pub stops: Vec<Option<f64>>,
    /// Per row: a unilateral row that holds after an impact without rebound (stops, rigid
    /// contacts); the others (compliant contacts) only take the impulse.
    pub hold: Vec<bool>,
    /// Per row: a non-holding unilateral row is armed while its wheel is off the runway
    /// (Φ < 0); the touch-down impact disarms it until the next lift-off.
    pub armed: Vec<bool>,
    /// Impacts at stops and contacts during the run.
    pub impacts: u64,
    /// The rows of the last impact with their impulse \[N·s or N·m·s; positive pushing back
    /// out of the runway or stop: −Λ, the constraint impulse being −GᵀΛ\] and their approach
    /// rate Φ̇⁻ \[m/s or rad/s\].
    pub last_impacts: Vec<(usize, f64, f64)>,
    /// The held rows of the last impact and their impulses Λ.
    pub last_held: Vec<(usize, f64)>,
    /// What each row holds (e.g. "y position").
    pub row_whats: Vec<String>,
    /// The element (joint or contact) of each row.
    pub row_names: Vec<String>,
    /// Conditioning of the constraint rows since the last [`Dynamics::take_conditioning`]: the
    /// smallest pivot ratio of the Cholesky factor of G M⁻¹ Gᵀ, ℓ_pp² / max (G M⁻¹ Gᵀ)_pp —
    /// the part of row p (in the kinetic-energy metric) independent of the rows before it,
    /// relative to the largest that row has been in the run (1: orthogonal and at full
    /// length, 0: dependent, or vanished: a row whose Jacobian goes to zero, as the
    /// horizontal rows of a parallelogram's coupler with its cranks lined up) — and its row.
    pub min_pivot_ratio: f64,
    pub min_pivot_row: usize,
    /// The smallest pivot ratio over the whole run.
    pub run_min_pivot_ratio: f64,
    /// Whether any row is a stop.
    any_stop: bool,
    diag: Vec<f64>,
    /// Per row: the largest (G M⁻¹ Gᵀ)_rr met, the reference of its pivot ratio.
    ref_diag: Vec<f64>,
    acc: Vec<f64>,
    pos: Vec<f64>,
    m: Vec<f64>,
    y: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Constrained {
    /// Sets the rows taking part.
    pub fn set_active(&mut self, active: Vec<bool>) {
        self.rows = (0..active.len()).filter(|&i| active[i]).collect();
        self.active = active;
    }

    pub fn new(sys: &System) -> Constrained {
        let (nc, nq, nu) = (sys.constraints.len(), sys.nq, sys.nu);
        // Stop rows start inactive: they take part only while a joint rests on its stop.
        let is_stop: Vec<bool> = sys.constraints.rows.iter().map(|r| r.owner.is_unilateral()).collect();
        Constrained {
            nc,
            active: is_stop.iter().map(|s| !s).collect(),
            rows: (0..nc).filter(|&i| !is_stop[i]).collect(),
            lambda: vec![0.0; nc],
            position_tol: 1e-10,
            velocity_tol: 1e-10,
            max_position_drift: 0.0,
            max_velocity_drift: 0.0,
            projections: 0,
            stops: sys.constraints.rows.iter().map(|r| r.owner.is_unilateral().then_some(r.restitution)).collect(),
            hold: sys.constraints.rows.iter().map(|r| r.hold).collect(),
            armed: sys.constraints.rows.iter().map(|r| r.hold).collect(),
            impacts: 0,
            last_impacts: Vec::new(),
            last_held: Vec::new(),
            row_whats: sys.constraints.rows.iter().map(|r| r.what.clone()).collect(),
            row_names: sys.constraints.rows.iter().map(|r| r.element.clone()).collect(),
            min_pivot_ratio: 1.0,
            min_pivot_row: 0,
            run_min_pivot_ratio: 1.0,
            any_stop: is_stop.iter().any(|s| *s),
            diag: vec![0.0; nc],
            ref_diag: vec![0.0; nc],
            acc: vec![0.0; nc * nu + nc],
            pos: vec![0.0; nc + nc * nq + nc + nc * nu],
            m: vec![0.0; nu * nu],
            y: vec![0.0; nu * nc],
            a: vec![0.0; nc * nc],
            b: vec![0.0; nc.max(nq).max(nu)],
        }
    }
}

/// Slices of the position tape's output.
struct PositionLevel<'a> {
    phi: &'a [f64],
    jac_q: &'a [f64],
    phi_t: &'a [f64],
    jac_u: &'a [f64],
}

fn split(pos: &[f64], nc: usize, nq: usize, nu: usize) -> PositionLevel<'_> {
    let (phi, rest) = pos.split_at(nc);
    let (jac_q, rest) = rest.split_at(nc * nq);
    let (phi_t, rest) = rest.split_at(nc);
    PositionLevel { phi, jac_q, phi_t, jac_u: &rest[..nc * nu] }
}

/// Minimum-norm correction x = −Jᵀ (J Jᵀ)⁻¹ r over the active rows of J (m × n), with weights:
/// x = −W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ r, `winv` the diagonal of W⁻¹. Returns the row that made J W⁻¹ Jᵀ
/// singular, if one did.
fn min_norm_step(j: &[f64], r: &[f64], active: &[bool], n: usize, winv: &[f64], x: &mut [f64]) -> Result<(), usize> {
    let rows: Vec<usize> = (0..active.len()).filter(|&i| active[i]).collect();
    let na = rows.len();
    let mut a = vec![0.0; na * na];
    for (p, &ri) in rows.iter().enumerate() {
        for (q, &rk) in rows.iter().enumerate().take(p + 1) {
            let s: f64 = (0..n).map(|c| j[ri * n + c] * winv[c] * j[rk * n + c]).sum();
            a[p * na + q] = s;
            a[q * na + p] = s;
        }
    }
    dense::cholesky(&mut a, na, 1e-13).map_err(|k| rows[k])?;
    let mut mu: Vec<f64> = rows.iter().map(|&i| r[i]).collect();
    dense::cholesky_solve(&a, na, &mut mu);
    for (c, xc) in x.iter_mut().enumerate().take(n) {
        *xc = -winv[c] * rows.iter().zip(&mu).map(|(&ri, m)| j[ri * n + c] * m).sum::<f64>();
    }
    Ok(())
}

impl Dynamics {
    /// Turns the unconstrained accelerations `udot` (state in `input`) into the constrained
    /// ones and stores the multipliers.
    pub(super) fn constrain_accelerations(&mut self, udot: &mut [f64]) -> Result<(), Fault> {
        let nu = self.nu;
        let mut c = self.constrained.take().expect("constrained model");
        let r = (|| {
            let nc = c.nc;
            // The dynamics tape of a constrained model also computes M and [G | γ] (one
            // pass shares the kinematics and the trigonometry).
            let (m0, a0) = self.fused_offsets();
            let n_mass = nu * (nu + 1) / 2;
            c.acc.copy_from_slice(&self.fused_buffer()[a0..a0 + nc * nu + nc]);
            let packed = &self.fused_buffer()[m0..m0 + n_mass];
            for i in 0..nu {
                for j in 0..=i {
                    let v = packed[System::mass_index(i, j)];
                    c.m[i * nu + j] = v;
                    c.m[j * nu + i] = v;
                }
            }
            dense::cholesky(&mut c.m, nu, 1e-14).map_err(|pivot| Fault::MassMatrix { pivot })?;
            let rows = std::mem::take(&mut c.rows);
            let na = rows.len();
            // Y = M⁻¹ Gᵀ, column by column (stored row p = column p).
            for (p, &ri) in rows.iter().enumerate() {
                let col = &mut c.y[p * nu..(p + 1) * nu];
                col.copy_from_slice(&c.acc[ri * nu..(ri + 1) * nu]);
                dense::cholesky_solve(&c.m, nu, col);
            }
            for (p, &ri) in rows.iter().enumerate() {
                let g = &c.acc[ri * nu..(ri + 1) * nu];
                for q in 0..na {
                    c.a[p * na + q] = (0..nu).map(|k| g[k] * c.y[q * nu + k]).sum();
                }
                c.b[p] = (0..nu).map(|k| g[k] * udot[k]).sum::<f64>() - c.acc[nc * nu + ri];
            }
            for (p, &ri) in rows.iter().enumerate() {
                c.diag[p] = c.a[p * na + p];
                c.ref_diag[ri] = c.ref_diag[ri].max(c.diag[p]);
            }
            let factored = dense::cholesky(&mut c.a[..na * na], na, 1e-13);
            if let Err(k) = factored {
                let row = rows[k];
                c.rows = rows;
                c.min_pivot_ratio = 0.0;
                c.min_pivot_row = row;
                return Err(Fault::Constraints { row });
            }
            // The factor's pivots measure how far the rows are from dependent (a singular
            // configuration: a toggle, links lined up), at no extra cost.
            for p in 0..na {
                let l = c.a[p * na + p];
                let reference = c.ref_diag[rows[p]];
                let ratio = if reference > 0.0 { l * l / reference } else { 1.0 };
                if ratio < c.min_pivot_ratio {
                    c.min_pivot_ratio = ratio;
                    c.min_pivot_row = rows[p];
                }
            }
            dense::cholesky_solve(&c.a[..na * na], na, &mut c.b[..na]);
            c.lambda.iter_mut().for_each(|l| *l = 0.0);
            for (p, &ri) in rows.iter().enumerate() {
                c.lambda[ri] = c.b[p];
                for (k, a) in udot.iter_mut().enumerate().take(nu) {
                    *a -= c.y[p * nu + k] * c.b[p];
                }
            }
            c.rows = rows;
            Ok(())
        })();
        self.constrained = Some(c);
        r
    }

    /// Projects (t, y) onto Φ = 0 and Φ̇ = 0 when the drift exceeds the tolerances.
    pub(super) fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, Fault> {
        let (nq, nu) = (self.nq, self.nu);
        let mut c = self.constrained.take().expect("constrained model");
        let mut changed = false;
        // The position buffer is lent to the closure and given back whatever it returns: a
        // failed projection (dependent rows at a singular configuration) used to leave it
        // empty, and the retried step then indexed past its end.
        let mut pos = std::mem::take(&mut c.pos);
        let r = (|| {
            let nc = c.nc;
            let ones = vec![1.0; nq.max(nu)];
            let mut dq = vec![0.0; nq];
            for it in 0..4 {
                self.set_state(t, y);
                self.eval_kernel(self.k_accel + 1, &mut pos);
                let lv = split(&pos, nc, nq, nu);
                let drift = (0..nc).filter(|&i| c.active[i]).map(|i| lv.phi[i].abs()).fold(0.0, f64::max);
                if it == 0 {
                    c.max_position_drift = c.max_position_drift.max(drift);
                }
                if drift <= c.position_tol * if it == 0 { 1.0 } else { 1e-2 } {
                    break;
                }
                min_norm_step(lv.jac_q, lv.phi, &c.active, nq, &ones, &mut dq).map_err(|row| Fault::Constraints { row })?;
                y[..nq].iter_mut().zip(&dq).for_each(|(q, d)| *q += d);
                self.normalize_quaternions(y);
                changed = true;
            }
            // Velocities at the (projected) positions: G u + Φ_t = 0.
            self.set_state(t, y);
            self.eval_kernel(self.k_accel + 1, &mut pos);
            let lv = split(&pos, nc, nq, nu);
            let res: Vec<f64> = (0..nc).map(|i| (0..nu).map(|k| lv.jac_u[i * nu + k] * y[nq + k]).sum::<f64>() + lv.phi_t[i]).collect();
            let drift = (0..nc).filter(|&i| c.active[i]).map(|i| res[i].abs()).fold(0.0, f64::max);
            c.max_velocity_drift = c.max_velocity_drift.max(drift);
            if drift > c.velocity_tol {
                let mut du = vec![0.0; nu];
                min_norm_step(lv.jac_u, &res, &c.active, nu, &ones, &mut du).map_err(|row| Fault::Constraints { row })?;
                y[nq..nq + nu].iter_mut().zip(&du).for_each(|(u, d)| *u += d);
                changed = true;
            }
            if changed {
                c.projections += 1;
            }
            Ok(())
        })();
        c.pos = pos;
        self.constrained = Some(c);
        r.map(|_| changed)
    }

    /// Whether [[M, Gᵀ], [G, 0]] over the active rows is regular at (t, y).
    pub fn augmented_regular(&mut self, t: f64, y: &[f64]) -> bool {
        let Some(c) = self.constrained.as_ref() else { return false };
        let rows = c.rows.clone();
        let (nq, nu, nc) = (self.nq, self.nu, c.nc);
        let pos = self.position_level(t, y);
        let g = &split(&pos, nc, nq, nu).jac_u.to_vec();
        self.set_state(t, y);
        self.eval_mass();
        let packed = self.mass_packed().to_vec();
        let n = nu + rows.len();
        let mut a = vec![0.0; n * n];
        for i in 0..nu {
            for j in 0..nu {
                a[i * n + j] = packed[System::mass_index(i, j)];
            }
        }
        for (p, &r) in rows.iter().enumerate() {
            for k in 0..nu {
                a[(nu + p) * n + k] = g[r * nu + k];
                a[k * n + nu + p] = g[r * nu + k];
            }
        }
        let mut perm = vec![0; n];
        dense::lu(&mut a, n, &mut perm, 1e-10).is_ok()
    }

    /// Consistent u̇ and λ at (t, y) from the augmented equations [[M, Gᵀ], [G, 0]] [u̇; λ] =
    /// [Q − c; γ], with Q − c = −r(t, q, u, 0, 0) from the residual tape: the start of the
    /// implicit integrators where M alone is singular.
    pub fn augmented_start(&mut self, t: f64, y: &[f64]) -> Result<(Vec<f64>, Vec<f64>), Fault> {
        let (nq, nu) = (self.nq, self.nu);
        let Some(c) = self.constrained.as_ref() else { return Err(Fault::MassMatrix { pivot: 0 }) };
        let (nc, rows) = (c.nc, c.rows.clone());
        let kr = self.k_residual.ok_or(Fault::MassMatrix { pivot: 0 })?;
        let zeros_u = vec![0.0; nu];
        let zeros_l = vec![0.0; nc];
        self.set_state(t, y);
        self.set_input(t, &y[..nq], &y[nq..nq + nu], &zeros_u, &zeros_l);
        let mut r0 = vec![0.0; nu];
        self.eval_kernel(kr, &mut r0);
        let mut acc = vec![0.0; nc * nu + nc];
        self.eval_kernel(self.k_accel, &mut acc);
        self.eval_mass();
        let packed = self.mass_packed().to_vec();
        let n = nu + rows.len();
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        for i in 0..nu {
            for j in 0..nu {
                a[i * n + j] = packed[System::mass_index(i, j)];
            }
            b[i] = -r0[i];
        }
        for (p, &r) in rows.iter().enumerate() {
            for k in 0..nu {
                a[(nu + p) * n + k] = acc[r * nu + k];
                a[k * n + nu + p] = acc[r * nu + k];
            }
            b[nu + p] = acc[nc * nu + r];
        }
        let mut perm = vec![0; n];
        dense::lu(&mut a, n, &mut perm, 1e-12).map_err(|k| Fault::MassMatrix { pivot: k.min(nu.saturating_sub(1)) })?;
        let mut x = vec![0.0; n];
        dense::lu_solve(&a, n, &perm, &b, &mut x);
        let mut lambda = vec![0.0; nc];
        for (p, &r) in rows.iter().enumerate() {
            lambda[r] = x[nu + p];
        }
        Ok((x[..nu].to_vec(), lambda))
    }

    /// The smallest pivot ratio of G M⁻¹ Gᵀ (and its row) met by the derivative evaluations
    /// since the last call; starts the next interval. `None` without constraint rows.
    pub fn take_conditioning(&mut self) -> Option<(f64, usize)> {
        let c = self.constrained.as_mut()?;
        let r = (c.min_pivot_ratio, c.min_pivot_row);
        c.run_min_pivot_ratio = c.run_min_pivot_ratio.min(r.0);
        c.min_pivot_ratio = 1.0;
        Some(r)
    }

    /// Whether the model has stop rows (unilateral constraints).
    pub fn has_stops(&self) -> bool {
        self.constrained.as_ref().is_some_and(|c| c.any_stop)
    }

    /// The first inactive, armed unilateral row that (t, y) violates (Φ > 0), if any; arms
    /// the contact rows whose wheel is off the runway at (t, y).
    pub fn stop_crossed(&mut self, t: f64, y: &[f64]) -> Option<usize> {
        if !self.constrained.as_ref()?.any_stop {
            return None;
        }
        let pos = self.position_level(t, y);
        let c = self.constrained.as_ref()?;
        let hit = (0..c.nc)
            .filter(|&r| c.stops[r].is_some() && !c.active[r] && c.armed[r])
            .max_by(|&a, &b| pos[a].total_cmp(&pos[b]))
            .filter(|&r| pos[r] > 0.0);
        if hit.is_none() {
            self.arm_contacts_at(&pos);
        }
        hit
    }

    /// Arms the contact rows whose wheel is off the runway at (t, y) (call at the start of a
    /// run: a wheel starting on the runway is in compliant contact, not at an impact).
    pub fn arm_contacts(&mut self, t: f64, y: &[f64]) {
        if self.constrained.as_ref().is_some_and(|c| c.any_stop) {
            let pos = self.position_level(t, y);
            self.arm_contacts_at(&pos);
        }
    }

    fn arm_contacts_at(&mut self, pos: &[f64]) {
        let Some(c) = self.constrained.as_mut() else { return };
        for r in 0..c.nc {
            if c.stops[r].is_some() && !c.hold[r] && pos[r] < 0.0 {
                c.armed[r] = true;
            }
        }
    }

    /// Φ̇ of row `r` at (t, y): G u + Φ_t.
    pub fn row_rate(&mut self, t: f64, y: &[f64], r: usize) -> f64 {
        let (nq, nu) = (self.nq, self.nu);
        let pos = self.position_level(t, y);
        let nc = self.constrained.as_ref().map_or(0, |c| c.nc);
        let lv = split(&pos, nc, nq, nu);
        (0..nu).map(|k| lv.jac_u[r * nu + k] * y[nq + k]).sum::<f64>() + lv.phi_t[r]
    }

    /// The name of the element of constraint row `r`.
    pub fn row_element(&self, r: usize) -> String {
        self.constrained.as_ref().and_then(|c| c.row_names.get(r).cloned()).unwrap_or_default()
    }

    /// The held rows of the last impact: (element, what, Λ).
    pub fn last_held_impulses(&self) -> Vec<(String, String, f64)> {
        let Some(c) = self.constrained.as_ref() else { return Vec::new() };
        c.last_held.iter().map(|&(r, l)| (c.row_names[r].clone(), c.row_whats[r].clone(), l)).collect()
    }

    /// The rows that took part in the last impact: (row, impulse, approach rate).
    pub fn last_impacts(&self) -> Vec<(usize, f64, f64)> {
        self.constrained.as_ref().map(|c| c.last_impacts.clone()).unwrap_or_default()
    }

    /// Φ of row `r` at (t, y).
    pub fn row_value(&mut self, t: f64, y: &[f64], r: usize) -> f64 {
        self.position_level(t, y)[r]
    }

    /// The impact of a joint arriving at stop row `row` (or a wheel touching down on contact
    /// row `row`) at (t, y): a generalized impulse along the impacting rows and the active
    /// rows (the impulse–momentum balance M Δu = Gᵀ Λ, seed 000 eqs. 34–40, with
    /// G u⁺ = −e G u⁻ for each impacting row and G u⁺ = −Φ_t for the held ones: Newton's
    /// restitution with the other constraints kept). Every other armed unilateral row at the
    /// same instant (|Φ| ≤ 1e-9) and approaching takes part in the same solve: simultaneous
    /// impacts (both gears of a level drop) are one impact, not a sequence. A stop (or rigid
    /// contact) with e = 0, or a rebound slower than 1e-6, then holds: its row becomes active;
    /// a compliant contact is disarmed until its wheel leaves the runway.
    pub fn impact(&mut self, t: f64, y: &mut [f64], row: usize) -> Result<(), Fault> {
        let (nq, nu) = (self.nq, self.nu);
        let pos = self.position_level(t, y);
        let mut c = self.constrained.take().expect("constrained model");
        let r = (|| {
            let nc = c.nc;
            let lv = split(&pos, nc, nq, nu);
            let gu = |i: usize| (0..nu).map(|k| lv.jac_u[i * nu + k] * y[nq + k]).sum::<f64>() + lv.phi_t[i];
            let mut hits = vec![row];
            for r in 0..nc {
                if r != row && c.stops[r].is_some() && !c.active[r] && c.armed[r] && lv.phi[r].abs() <= 1e-9 && gu(r) > 0.0 {
                    hits.push(r);
                }
            }
            let mut rows: Vec<usize> = c.rows.clone();
            rows.extend(&hits);
            let na = rows.len();
            self.set_state(t, y);
            self.eval_mass();
            let packed = self.mass_packed().to_vec();
            let mut m = vec![0.0; nu * nu];
            for i in 0..nu {
                for j in 0..=i {
                    let v = packed[System::mass_index(i, j)];
                    m[i * nu + j] = v;
                    m[j * nu + i] = v;
                }
            }
            dense::cholesky(&mut m, nu, 1e-14).map_err(|pivot| Fault::MassMatrix { pivot })?;
            let approach: Vec<f64> = rows.iter().map(|&r| gu(r)).collect();
            let mut ycols = vec![0.0; na * nu];
            for (p, &ri) in rows.iter().enumerate() {
                let col = &mut ycols[p * nu..(p + 1) * nu];
                col.copy_from_slice(&lv.jac_u[ri * nu..(ri + 1) * nu]);
                dense::cholesky_solve(&m, nu, col);
            }
            let mut a = vec![0.0; na * na];
            let mut b = vec![0.0; na];
            for (p, &ri) in rows.iter().enumerate() {
                for q in 0..na {
                    a[p * na + q] = (0..nu).map(|k| lv.jac_u[ri * nu + k] * ycols[q * nu + k]).sum();
                }
                let target = if hits.contains(&ri) { -c.stops[ri].unwrap_or(0.0) * approach[p] } else { 0.0 };
                b[p] = target - approach[p];
            }
            dense::cholesky(&mut a, na, 1e-13).map_err(|k| Fault::Constraints { row: rows[k] })?;
            dense::cholesky_solve(&a, na, &mut b);
            for (p, _) in rows.iter().enumerate() {
                for k in 0..nu {
                    y[nq + k] += ycols[p * nu + k] * b[p];
                }
            }
            c.impacts += 1;
            let first_hit = na - hits.len();
            c.last_impacts = hits.iter().enumerate().map(|(k, &r)| (r, -b[first_hit + k], approach[first_hit + k])).collect();
            c.last_held = rows[..first_hit].iter().zip(&b).map(|(&r, &l)| (r, l)).collect();
            let mut act = c.active.clone();
            for (k, &r) in hits.iter().enumerate() {
                let e = c.stops[r].unwrap_or(0.0);
                if !c.hold[r] {
                    // A compliant contact: its tire takes the load from here on.
                    c.armed[r] = false;
                } else if e * approach[first_hit + k].abs() < 1e-6 {
                    act[r] = true;
                }
            }
            c.set_active(act);
            Ok(())
        })();
        self.constrained = Some(c);
        r
    }

    /// Releases the active stop rows whose multiplier pulls the joint back onto the stop
    /// (λ < 0 after the last derivative evaluation); whether any was released.
    pub fn release_stops(&mut self) -> bool {
        let Some(c) = self.constrained.as_mut() else { return false };
        if !c.any_stop {
            return false;
        }
        let mut act = c.active.clone();
        let mut changed = false;
        for r in 0..c.nc {
            if c.stops[r].is_some() && c.hold[r] && act[r] && c.lambda[r] < 0.0 {
                act[r] = false;
                changed = true;
            }
        }
        if changed {
            c.set_active(act);
        }
        changed
    }

    /// Largest |Φ| of the active rows at (t, y).
    pub fn constraint_violation(&mut self, t: f64, y: &[f64]) -> f64 {
        let pos = self.position_level(t, y);
        let c = self.constrained.as_ref().expect("constrained model");
        (0..c.nc).filter(|&i| c.active[i]).map(|i| pos[i].abs()).fold(0.0, f64::max)
    }

    /// The position-level quantities at (t, y): Φ, Φ_q, Φ_t, G.
    fn position_level(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        let c = self.constrained.as_ref().expect("constrained model");
        let mut pos = vec![0.0; c.pos.len()];
        self.set_state(t, y);
        self.eval_kernel(self.k_accel + 1, &mut pos);
        pos
    }
}

/// Describes a row: "`elbow` (x position)".
pub fn row_name(c: &Constraints, r: usize) -> String {
    format!("`{}` ({})", c.rows[r].element, c.rows[r].what)
}
