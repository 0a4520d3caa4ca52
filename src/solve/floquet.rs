//! Periodic systems: the periodic steady state by shooting, the linear periodic system along
//! it, Floquet analysis of the monodromy matrix, and the multiblade coordinate transform.
//!
//! - **Orbit.** The nonlinear model is integrated over one period T by DOP853 (rtol 1e-11) from
//!   the start state; the shooting iteration corrects the independent states x₀ by Newton on
//!   g(x₀) = x(T) − x₀ with the Jacobian Φ(T) − I (least squares, so that neutral directions
//!   such as a free azimuth do not stop it).
//! - **Monodromy.** Φ̇ = A(t) Φ, Φ(0) = I over the orbit by the fourth-order Magnus integrator
//!   (Blanes, Casas, Oteo, Ros 2009, Phys. Rep. 470, eq. 253): per step h with A at the two
//!   Gauss points, Ω = h/2 (A₁ + A₂) + √3 h²/12 [A₂, A₁], Φ ← exp(Ω) Φ. A(t) is the exact
//!   linearization of `linear::matrices` at the orbit's point.
//! - **Floquet exponents.** The multipliers μ = eig Φ(T) give λ = ln μ / T, whose imaginary
//!   part is known only up to kΩ (Ω = 2π/T). The ambiguity is resolved by the Floquet mode's
//!   harmonic content (Bottasso & Cacciola 2015, Wind Energy 18, "Model-independent periodic
//!   stability analysis of wind turbines"; Peters 1995): the periodic part
//!   p(t) = e^{−λt} Φ(t) v of the mode v is sampled at the N steps, its discrete Fourier
//!   harmonics over the coordinates are summed, and the dominant harmonic h* makes
//!   ω = Im λ + h* Ω the frequency that carries the response.
//! - **Multiblade coordinates** (Bir 2008, NREL/CP-500-42553, eqs. 1–16): blade j at azimuth
//!   ψ_j = ψ + 2π(j−1)/B, q_j = q₀ + Σ_k (q_ck cos kψ_j + q_sk sin kψ_j) (+ q_d (−1)^j for even B),
//!   q = T₁ z, q̇ = T₁ ż + Ω T₂ z with T₂ = ∂T₁/∂ψ, T₃ = ∂²T₁/∂ψ²; the state matrix in the
//!   non-rotating frame is A_NR = T⁻¹ (A T − Ṫ), T = [[T₁, 0], [Ω T₂, T₁]],
//!   Ṫ = Ω [[T₂, 0], [Ω T₃, T₂]]. Averaged over the azimuth steps it is the time-invariant
//!   model; its spread over the steps measures what the averaging leaves out (zero for an
//!   isotropic rotor).

#![allow(clippy::needless_range_loop)]

use super::dynamics::Dynamics;
use super::linear::{self, EigenMode, LinearTapes};
use crate::formulate::System;
use nalgebra::DMatrix;

/// What the periodic analysis needs to know.
pub struct Setup {
    pub period: f64,
    pub steps: usize,
    /// Shoot for the periodic state (q̇ = u models); otherwise the start state is taken as on
    /// the orbit.
    pub shoot: bool,
    /// The rotor's coordinate and speed index (azimuth ψ = q, Ω = u) for the multiblade
    /// transform, and the blades' speed indices (one list per blade, in azimuth order).
    pub rotor: Option<(usize, usize)>,
    pub blades: Vec<Vec<usize>>,
}

/// One Floquet mode (a multiplier with Im μ ≥ 0).
#[derive(Clone, Debug, serde::Serialize)]
pub struct FloquetMode {
    /// The multiplier μ and |μ| (> 1: unstable).
    pub multiplier: (f64, f64),
    pub modulus: f64,
    /// Re λ = ln|μ|/T \[1/s\] and the resolved frequency |Im λ + h Ω|/2π \[Hz\].
    pub growth_rate: f64,
    pub frequency_hz: f64,
    /// The principal frequency arg μ / (2π T) \[Hz\] and the harmonic h that resolved it.
    pub principal_frequency_hz: f64,
    pub harmonic: i64,
    /// −Re λ / |λ| with the resolved frequency.
    pub damping_ratio: f64,
    /// Position part of the mode at t = 0, largest entry 1: (re, im) per coordinate.
    pub shape: Vec<(f64, f64)>,
}

/// The multiblade transform's result.
#[derive(Clone, Debug)]
pub struct Mbc {
    /// Per independent coordinate of the non-rotating model: `None` for a coordinate kept as
    /// it is, or (blade-1 coordinate, component: 0 collective, 2k−1 cos kψ, 2k sin kψ, B−1
    /// differential).
    pub coordinates: Vec<Option<(usize, usize)>>,
    /// Azimuth-averaged A_NR (2n × 2n, row-major) and its largest deviation over the steps
    /// relative to its largest entry.
    pub a: Vec<f64>,
    pub variation: f64,
    pub eigen: Vec<EigenMode>,
}

pub struct Floquet {
    pub independent: Vec<usize>,
    /// Newton iterations of the shooting and the final |x(T) − x(0)| (∞-norm, SI).
    pub iterations: usize,
    pub orbit_residual: f64,
    /// The orbit's start state \[q; u\].
    pub y0: Vec<f64>,
    /// Φ(T), 2n × 2n row-major.
    pub monodromy: Vec<f64>,
    pub modes: Vec<FloquetMode>,
    /// Times of the azimuth steps \[s\] and A at each (row-major).
    pub times: Vec<f64>,
    pub a: Vec<Vec<f64>>,
    pub mbc: Option<Mbc>,
}

/// Where a Floquet run is, told to a progress display as the run goes. A run is passes over
/// the period — the first from the start state, one more after each Newton correction of the
/// shooting — and, once the orbit is found, the linear system at the azimuth steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// Pass `pass` (0: from the start state; k: after k corrections) over the period, at
    /// azimuth step `step` of `steps` in `phase`; `residual` is |x(T) − x(0)| after the
    /// previous pass (none for the first).
    Pass { pass: usize, phase: Phase, step: usize, steps: usize, residual: Option<f64> },
    /// The linear models at the azimuth steps of the orbit found: `step` of `steps` done.
    Azimuth { step: usize, steps: usize },
}

/// The two halves of a pass over the period.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The nonlinear model integrated over the period (steps whose end the integration passed).
    Orbit,
    /// The linear models at the two Gauss points of each step, and Φ advanced over it.
    Monodromy,
}

#[derive(Debug)]
pub enum FloquetError {
    Linear(linear::LinearError),
    /// The integration over the period stopped (time, reason).
    Integration(f64, String),
    /// Shooting did not converge: the residual after the iterations.
    NoOrbit(f64),
    /// The independent coordinates changed along the orbit.
    Partition,
    /// Blade j has no independent coordinate, or blade j differs from blade 1.
    BladeState(usize),
    BladesDiffer(usize),
}

impl From<linear::LinearError> for FloquetError {
    fn from(e: linear::LinearError) -> Self {
        FloquetError::Linear(e)
    }
}

/// The orbit's states at `times` (ascending, within [0, T]) from y0; `passed(t)` is told each
/// sample time reached.
fn orbit(
    dy: &mut Dynamics,
    y0: &[f64],
    period: f64,
    steps: usize,
    times: &[f64],
    mut passed: impl FnMut(f64),
) -> Result<Vec<Vec<f64>>, FloquetError> {
    let settings = super::rk::Settings {
        method: crate::kinds::Method::Dop853,
        control: super::StepControl {
            rtol: 1e-11,
            atol: 1e-12,
            t_end: period,
            max_step: period / steps as f64,
            first_step: None,
            max_steps: 10_000_000,
        },
    };
    let mut out = Vec::with_capacity(times.len());
    let (_, r) = super::rk::integrate(dy, y0, &settings, times, |_, t, y| {
        out.push(y.to_vec());
        passed(t);
    });
    if let Err(e) = r {
        return Err(FloquetError::Integration(out.len() as f64 * period / times.len().max(1) as f64, format!("{e:?}")));
    }
    Ok(out)
}

/// One pass over the orbit: Φ(T), Φ at the start of every step, the states at the step
/// starts (y₀ first) and the state at T.
struct Monodromy {
    phi: DMatrix<f64>,
    phis: Vec<DMatrix<f64>>,
    starts: Vec<Vec<f64>>,
    end: Vec<f64>,
}

/// Monodromy by Magnus-4 over the orbit, sampled at the Gauss points and the step starts;
/// `report` is told each step of both phases (`at`: the pass and the previous residual).
#[allow(clippy::too_many_arguments)]
fn monodromy(
    dy: &mut Dynamics,
    sys: &System,
    tapes: &LinearTapes,
    y0: &[f64],
    s: &Setup,
    independent: &[usize],
    at: (usize, Option<f64>),
    report: &mut dyn FnMut(Stage),
) -> Result<Monodromy, FloquetError> {
    let n = s.steps;
    let h = s.period / n as f64;
    let c = 3f64.sqrt() / 6.0;
    // Per step j: its start (from j = 1 on: y₀ is known), then its two Gauss points; then T.
    let mut times = Vec::with_capacity(3 * n);
    for j in 0..n {
        let t0 = j as f64 * h;
        if j > 0 {
            times.push(t0);
        }
        times.extend([t0 + (0.5 - c) * h, t0 + (0.5 + c) * h]);
    }
    times.push(s.period);
    let (pass, residual) = at;
    let stage = |phase, step| Stage::Pass { pass, phase, step, steps: n, residual };
    report(stage(Phase::Orbit, 0));
    // Step j ends at the sample 3j + 2 (its successor's start, or T).
    let mut reached = 0;
    let ys = orbit(dy, y0, s.period, n, &times, |_| {
        reached += 1;
        if reached % 3 == 0 {
            report(stage(Phase::Orbit, reached / 3));
        }
    })?;
    let end = ys.last().cloned().unwrap_or_else(|| y0.to_vec());
    // Indices: step 0's Gauss points at 0, 1; step j ≥ 1's start at 3j − 1, Gauss points at
    // 3j, 3j + 1.
    let gauss = |j: usize| if j == 0 { 0 } else { 3 * j };
    let mut starts = vec![y0.to_vec()];
    starts.extend((1..n).map(|j| ys[3 * j - 1].clone()));
    let m = 2 * independent.len();
    let mut phi = DMatrix::<f64>::identity(m, m);
    let mut phis = Vec::with_capacity(n);
    let mut a_of = |k: usize| -> Result<DMatrix<f64>, FloquetError> {
        let lin = linear::matrices(dy, sys, times[k], &ys[k], tapes)?;
        if lin.independent != independent {
            return Err(FloquetError::Partition);
        }
        Ok(DMatrix::from_row_slice(m, m, &lin.a))
    };
    for j in 0..n {
        phis.push(phi.clone());
        let a1 = a_of(gauss(j))?;
        let a2 = a_of(gauss(j) + 1)?;
        let comm = &a2 * &a1 - &a1 * &a2;
        let omega = (&a1 + &a2) * (0.5 * h) + comm * (3f64.sqrt() * h * h / 12.0);
        phi = omega.exp() * phi;
        report(stage(Phase::Monodromy, j + 1));
    }
    Ok(Monodromy { phi, phis, starts, end })
}

/// The independent coordinates at the start and, for the multiblade transform, the blades'
/// positions among them.
type Start = (Vec<usize>, Option<Vec<Vec<usize>>>);

/// The linear model at the start (its independent coordinates) and, for the multiblade
/// transform, the blades' positions among them, checked identical.
fn start(dy: &mut Dynamics, sys: &System, tapes: &LinearTapes, y0: &[f64], s: &Setup) -> Result<Start, FloquetError> {
    let lin0 = linear::matrices(dy, sys, 0.0, y0, tapes)?;
    let pos = match s.rotor {
        Some(_) if !s.blades.is_empty() => Some(blade_positions(&lin0.independent, &s.blades, &lin0.m)?),
        _ => None,
    };
    Ok((lin0.independent, pos))
}

/// What `mbdc check` verifies without the orbit: the linear model at the start and the blades.
pub fn check(dy: &mut Dynamics, sys: &System, tapes: &LinearTapes, y0: &[f64], s: &Setup) -> Result<(), FloquetError> {
    start(dy, sys, tapes, y0, s).map(|_| ())
}

/// Runs the periodic analysis from the start state `y0`, telling `report` where it is (for a
/// progress display: it does not change the run).
pub fn floquet(
    dy: &mut Dynamics,
    sys: &System,
    tapes: &LinearTapes,
    y0: &[f64],
    s: &Setup,
    report: &mut dyn FnMut(Stage),
) -> Result<Floquet, FloquetError> {
    let nq = sys.nq;
    let mut y0 = y0.to_vec();
    let (independent, blade_pos) = start(dy, sys, tapes, &y0, s)?;
    let n = independent.len();
    let mut iterations = 0;
    let mut previous = None;
    let (mono, residual) = loop {
        let mono = monodromy(dy, sys, tapes, &y0, s, &independent, (iterations, previous), report)?;
        let yend = &mono.end;
        let g: Vec<f64> =
            independent.iter().map(|&i| yend[i] - y0[i]).chain(independent.iter().map(|&i| yend[nq + i] - y0[nq + i])).collect();
        let res = g.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let scale = y0.iter().fold(1.0f64, |a, b| a.max(b.abs()));
        if !s.shoot || res <= 1e-9 * scale {
            break (mono, res);
        }
        if iterations == 12 {
            return Err(FloquetError::NoOrbit(res));
        }
        iterations += 1;
        previous = Some(res);
        let jac = &mono.phi - DMatrix::<f64>::identity(2 * n, 2 * n);
        let rhs = -DMatrix::from_column_slice(2 * n, 1, &g);
        let dx = jac.svd(true, true).solve(&rhs, 1e-10).map_err(|_| FloquetError::NoOrbit(res))?;
        for (k, &i) in independent.iter().enumerate() {
            y0[i] += dx[k];
            y0[nq + i] += dx[n + k];
        }
    };
    let modes = floquet_modes(&mono.phi, &mono.phis, s.period, n)?;
    // The linear periodic system at the azimuth steps (the starts of the Magnus steps).
    let h = s.period / s.steps as f64;
    let times: Vec<f64> = (0..s.steps).map(|j| j as f64 * h).collect();
    let mut a_steps = Vec::with_capacity(s.steps);
    report(Stage::Azimuth { step: 0, steps: s.steps });
    for (t, y) in times.iter().zip(&mono.starts) {
        a_steps.push(linear::matrices(dy, sys, *t, y, tapes)?.a);
        report(Stage::Azimuth { step: a_steps.len(), steps: s.steps });
    }
    let mbc = match (s.rotor, &blade_pos) {
        (Some((qr, ur)), Some(pos)) => Some(multiblade(&independent, pos, &mono.starts, &a_steps, qr, nq + ur)?),
        _ => None,
    };
    let phi = mono.phi;
    Ok(Floquet {
        independent,
        iterations,
        orbit_residual: residual,
        y0,
        monodromy: phi.transpose().as_slice().to_vec(),
        modes,
        times,
        a: a_steps,
        mbc,
    })
}

fn floquet_modes(phi: &DMatrix<f64>, phis: &[DMatrix<f64>], period: f64, n: usize) -> Result<Vec<FloquetMode>, FloquetError> {
    let m = 2 * n;
    if m == 0 {
        return Ok(Vec::new());
    }
    let fa = faer::Mat::<f64>::from_fn(m, m, |i, j| phi[(i, j)]);
    let e = fa.eigen().map_err(|_| FloquetError::Linear(linear::LinearError::Eigen))?;
    let (vals, vecs) = (e.S().column_vector(), e.U());
    let omega = 2.0 * std::f64::consts::PI / period;
    let steps = phis.len();
    let mut out = Vec::new();
    for k in 0..m {
        let (mr, mi) = (vals[k].re, vals[k].im);
        let modulus = (mr * mr + mi * mi).sqrt();
        if mi < -1e-12 * modulus.max(1e-300) {
            continue;
        }
        let sigma = modulus.ln() / period;
        let w0 = mi.atan2(mr) / period;
        let v: Vec<(f64, f64)> = (0..m).map(|i| (vecs[(i, k)].re, vecs[(i, k)].im)).collect();
        // Harmonic content of the periodic part of the positions p_j = e^{−λ t_j} Φ_j v.
        let mut energy = vec![0.0; steps];
        let mut p = vec![vec![(0.0, 0.0); n]; steps];
        for (j, pj) in phis.iter().enumerate() {
            let t = j as f64 * period / steps as f64;
            let (er, ei) = ((-sigma * t).exp() * (-w0 * t).cos(), (-sigma * t).exp() * (-w0 * t).sin());
            for i in 0..n {
                let (mut xr, mut xi) = (0.0, 0.0);
                for l in 0..m {
                    xr += pj[(i, l)] * v[l].0;
                    xi += pj[(i, l)] * v[l].1;
                }
                p[j][i] = (xr * er - xi * ei, xr * ei + xi * er);
            }
        }
        for (hk, e) in energy.iter_mut().enumerate() {
            for i in 0..n {
                let (mut sr, mut si) = (0.0, 0.0);
                for j in 0..steps {
                    let a = -2.0 * std::f64::consts::PI * (hk * j) as f64 / steps as f64;
                    sr += p[j][i].0 * a.cos() - p[j][i].1 * a.sin();
                    si += p[j][i].0 * a.sin() + p[j][i].1 * a.cos();
                }
                *e += sr * sr + si * si;
            }
        }
        let best = (0..steps).max_by(|a, b| energy[*a].total_cmp(&energy[*b])).unwrap_or(0);
        let harmonic = if best > steps / 2 { best as i64 - steps as i64 } else { best as i64 };
        let w = w0 + harmonic as f64 * omega;
        let lam = (sigma * sigma + w * w).sqrt();
        let shape = linear::unit_shape(v[..n].to_vec());
        out.push(FloquetMode {
            multiplier: (mr, mi.max(0.0)),
            modulus,
            growth_rate: sigma,
            frequency_hz: w.abs() / (2.0 * std::f64::consts::PI),
            principal_frequency_hz: w0 / (2.0 * std::f64::consts::PI),
            harmonic,
            damping_ratio: if lam > 0.0 { -sigma / lam + 0.0 } else { 0.0 },
            shape,
        });
    }
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz).then(a.growth_rate.total_cmp(&b.growth_rate)));
    Ok(out)
}

/// Reduced-coordinate positions of each blade's states, checked to be identical blades: the
/// same number of states and the same own mass matrix block (n × n row-major `m0`).
fn blade_positions(independent: &[usize], blades: &[Vec<usize>], m0: &[f64]) -> Result<Vec<Vec<usize>>, FloquetError> {
    let n = independent.len();
    // (A blade's prescribed coordinates, e.g. a pitch joint held by a drive, are not states.)
    let mut pos: Vec<Vec<usize>> = Vec::new();
    for (j, b) in blades.iter().enumerate() {
        let v: Vec<usize> = b.iter().filter_map(|s| independent.iter().position(|i| i == s)).collect();
        if v.is_empty() {
            return Err(FloquetError::BladeState(j));
        }
        pos.push(v);
    }
    let ns = pos[0].len();
    let block = |p: &[usize]| -> Vec<f64> { p.iter().flat_map(|&a| p.iter().map(move |&b| m0[a * n + b])).collect() };
    let b0 = block(&pos[0]);
    let big = b0.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
    for j in 1..blades.len() {
        if pos[j].len() != ns || block(&pos[j]).iter().zip(&b0).any(|(a, b)| (a - b).abs() > 1e-6 * big) {
            return Err(FloquetError::BladesDiffer(j));
        }
    }
    Ok(pos)
}

/// The multiblade transform of the A at the azimuth steps (`pos`: the blades' positions among
/// the independent coordinates, from `blade_positions`).
fn multiblade(
    independent: &[usize],
    pos: &[Vec<usize>],
    ys: &[Vec<f64>],
    a_steps: &[Vec<f64>],
    q_rotor: usize,
    u_rotor: usize,
) -> Result<Mbc, FloquetError> {
    let n = independent.len();
    let nb = pos.len();
    let ns = pos[0].len();
    // Columns of the non-rotating coordinates per blade state: collective, cos kψ and sin kψ
    // for k ≤ (B − 1)/2, and the differential for even B — B in all.
    let ncomp = nb;
    let mut coords: Vec<Option<(usize, usize)>> = vec![None; n];
    for s in 0..ns {
        for (c, j) in (0..ncomp).zip(0..nb) {
            coords[pos[j][s]] = Some((independent[pos[0][s]], c));
        }
    }
    // Column index of (state s, component c): the slot of blade c's s-th state.
    let col = |s: usize, c: usize| pos[c][s];
    let basis = |c: usize, psi: f64, j: usize, d: u32| -> f64 {
        // d-th derivative with respect to ψ of component c at blade j.
        if c == 0 {
            return if d == 0 { 1.0 } else { 0.0 };
        }
        if nb % 2 == 0 && c == nb - 1 {
            return if d == 0 {
                if j % 2 == 0 {
                    -1.0
                } else {
                    1.0
                }
            } else {
                0.0
            };
        }
        let k = c.div_ceil(2) as f64;
        let x = k * psi;
        let (cosd, sind) = match d % 4 {
            0 => (x.cos(), x.sin()),
            1 => (-x.sin(), x.cos()),
            2 => (-x.cos(), -x.sin()),
            _ => (x.sin(), -x.cos()),
        };
        let f = k.powi(d as i32);
        f * if c % 2 == 1 { cosd } else { sind }
    };
    let mut sum = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut each = Vec::with_capacity(a_steps.len());
    for (y, a) in ys.iter().zip(a_steps) {
        let (psi, w) = (y[q_rotor], y[u_rotor]);
        let mut t1 = DMatrix::<f64>::identity(n, n);
        let mut t2 = DMatrix::<f64>::zeros(n, n);
        let mut t3 = DMatrix::<f64>::zeros(n, n);
        for s in 0..ns {
            for j in 0..nb {
                let row = pos[j][s];
                let psi_j = psi + 2.0 * std::f64::consts::PI * j as f64 / nb as f64;
                for c in 0..ncomp {
                    t1[(row, col(s, c))] = basis(c, psi_j, j, 0);
                    t2[(row, col(s, c))] = basis(c, psi_j, j, 1);
                    t3[(row, col(s, c))] = basis(c, psi_j, j, 2);
                }
            }
        }
        let mut tt = DMatrix::<f64>::zeros(2 * n, 2 * n);
        let mut td = DMatrix::<f64>::zeros(2 * n, 2 * n);
        tt.view_mut((0, 0), (n, n)).copy_from(&t1);
        tt.view_mut((n, n), (n, n)).copy_from(&t1);
        tt.view_mut((n, 0), (n, n)).copy_from(&(&t2 * w));
        td.view_mut((0, 0), (n, n)).copy_from(&(&t2 * w));
        td.view_mut((n, n), (n, n)).copy_from(&(&t2 * w));
        td.view_mut((n, 0), (n, n)).copy_from(&(&t3 * (w * w)));
        let am = DMatrix::from_row_slice(2 * n, 2 * n, a);
        let tinv = tt.clone().try_inverse().ok_or(FloquetError::BladesDiffer(0))?;
        let anr = &tinv * (&am * &tt - &td);
        sum += &anr;
        each.push(anr);
    }
    let avg = sum / each.len() as f64;
    let big = avg.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
    let variation = each.iter().map(|m| (m - &avg).iter().fold(0.0f64, |a, b| a.max(b.abs()))).fold(0.0, f64::max) / big;
    let eigen = linear::eigen_modes(&avg, n)?;
    Ok(Mbc { coordinates: coords, a: avg.transpose().as_slice().to_vec(), variation, eigen })
}
