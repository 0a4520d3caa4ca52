//! Linearization about an operating point, and eigenanalysis of the linear model.
//!
//! At (t, q, u) with the consistent u̇ and λ, the exact Jacobians of the residual
//! r = M u̇ + c − Q + Gᵀλ (symbolic, `formulate::implicit`) give the tangent stiffness K (per
//! increment δx of the coordinates along the speeds' directions), damping C (gyroscopic,
//! velocity-product and damper terms) and M. With constraint rows active, the independent
//! speeds are chosen by coordinate partitioning (Gaussian elimination with column pivoting on
//! G: the pivot columns are dependent) and δx = Z δx_i, δu = Z δu_i with
//! Z = [1; −G_d⁻¹ G_i]; Zᵀ removes the multipliers. Then M_r δẍ + C_r δẋ + K_r δx = 0 with
//! M_r = Zᵀ M Z etc., and the first-order form ẋ = A x, x = [δx_i; δu_i],
//! A = [[0, 1], [−M_r⁻¹ K_r, −M_r⁻¹ C_r]]. Its eigenvalues λ give ω_n = |λ|, ζ = −Re λ/|λ|.
//!
//! The operating point must be an equilibrium of the linearized coordinates (a static one, or
//! a steady state such as a rotor at constant speed in its own frame); with rows other than
//! drives active, only points at rest are accepted (the velocity-level constraint then has no
//! curvature term).

#![allow(clippy::needless_range_loop)]

use super::dynamics::Dynamics;
use crate::formulate::System;
use nalgebra::DMatrix;

/// The linear model.
#[derive(Clone, Debug)]
pub struct Linear {
    /// Independent speeds (indices into the model's speeds) and the dependent ones.
    pub independent: Vec<usize>,
    pub dependent: Vec<usize>,
    /// Controller states: the last `nz` states of A (after the 2n mechanical ones).
    pub nz: usize,
    /// Reduced M, C, K (n × n, row-major) and A ((2n + nz) × (2n + nz)).
    pub m: Vec<f64>,
    pub c: Vec<f64>,
    pub k: Vec<f64>,
    pub a: Vec<f64>,
    /// Input matrix ((2n + nz) × inputs, row-major) of ẋ = A x + B w: w the inputs' increments
    /// \[N or N·m\].
    pub b: Vec<f64>,
    /// Output matrix (outputs × (2n + nz), row-major) of y = C x + D w: outputs in display units.
    pub c_out: Vec<f64>,
    /// Feedthrough (outputs × inputs, row-major): accelerations respond to loads at once.
    pub d: Vec<f64>,
    /// Generalized input matrix F (n × inputs, row-major) of M δẍ + C δẋ + K δx = F w.
    pub f: Vec<f64>,
    /// Largest |r| at the operating point with its accelerations \[N or N·m\].
    pub residual: f64,
    /// The accelerations at the operating point (zero at a steady state).
    pub udot: Vec<f64>,
    pub eigen: Vec<EigenMode>,
}

/// One eigenvalue (with Im ≥ 0 of a conjugate pair) and its shape.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EigenMode {
    pub real: f64,
    pub imag: f64,
    /// Undamped natural frequency |λ|/2π \[Hz\] and damped frequency Im λ/2π \[Hz\].
    pub natural_frequency_hz: f64,
    pub damped_frequency_hz: f64,
    /// −Re λ/|λ| (negative: unstable); `None` for a rigid-body mode.
    pub damping_ratio: Option<f64>,
    /// A rigid-body (neutral) mode: λ = 0 to the round-off of the spectrum (a free
    /// translation, an unrestrained rotation). Its frequency is reported as 0 and it has no
    /// damping ratio: the sign of a round-off λ ≈ ±1e-9 says nothing about stability.
    pub rigid: bool,
    /// Position part of the eigenvector, scaled so its largest entry is 1: (re, im) per
    /// independent coordinate.
    pub shape: Vec<(f64, f64)>,
}

#[derive(Clone, Debug)]
pub enum LinearError {
    /// The constrained accelerations could not be found (singular KKT).
    Accelerations,
    /// M_r is singular.
    SingularMass,
    /// Moving state with closed loops.
    MovingLoop,
    /// Moving state of a model whose q̇ = N(q) u has N depending on q (ball and free joints).
    MovingRotation,
    /// Controller states with a moving closed loop or a motion input.
    States,
    Eigen,
}

/// The tapes a linear model reads besides the model's own: the outputs' Jacobians
/// (`formulate::implicit::output_jacobian`) and the residual's input matrix ∂r/∂w
/// (`input_jacobian`; `None` without inputs).
pub struct LinearTapes<'t> {
    pub outputs: Option<&'t crate::backend::tape::Tape>,
    /// ∂r/∂w of the load inputs (nu × loads) and the outputs' Y_w over the same.
    pub inputs: Option<&'t crate::backend::tape::Tape>,
    pub n_loads: usize,
    /// The inputs in model order: each a column of B (`Load(k)`: the k-th load) or three
    /// (`Motion(joint)`: a driven tree joint's prescribed coordinate, its rate and its
    /// acceleration).
    pub columns: Vec<InputColumn>,
    /// `formulate::implicit::kinematic_terms`, for moving states of ball and free joints
    /// (`None`: such states are refused, `LinearError::MovingRotation`).
    pub kinematics: Option<&'t crate::backend::tape::Tape>,
    /// `formulate::implicit::curvature`, for moving states of closed loops (`None`:
    /// refused, `LinearError::MovingLoop`).
    pub curvature: Option<&'t crate::backend::tape::Tape>,
    /// `formulate::implicit::state_jacobian`, for models with controller states.
    pub states: Option<&'t crate::backend::tape::Tape>,
}

/// How one input enters the linear model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputColumn {
    Load(usize),
    Motion(usize),
}

impl LinearTapes<'_> {
    /// The inputs of a model, loads first counted for the tapes.
    pub fn columns_of(model: &crate::model::Model) -> (Vec<InputColumn>, Vec<usize>) {
        let mut cols = Vec::new();
        let mut load_params = Vec::new();
        for i in &model.inputs {
            match i.load {
                crate::model::inputs::InputLoad::Motion(j) => cols.push(InputColumn::Motion(j)),
                _ => {
                    cols.push(InputColumn::Load(load_params.len()));
                    load_params.push(i.param);
                }
            }
        }
        (cols, load_params)
    }
}

/// A matrix's entries row by row.
fn flat(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)])).collect()
}

/// N (nq × nu) and the kinematic term N⁺(D − Ṅ) (nu × nu) of the increments along the speeds
/// (`formulate::implicit::kinematic_terms`), at the input the dynamics holds.
fn kinematic_term(
    dy: &Dynamics,
    tape: &crate::backend::tape::Tape,
    nq: usize,
    nu: usize,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LinearError> {
    let kt = eval_tape(dy, tape);
    let blk = |b: usize| DMatrix::from_fn(nq, nu, |i, j| kt[b * nq * nu + i * nu + j]);
    let (nm, dm, ndot) = (blk(0), blk(1), blk(2));
    let bk = nm.clone().svd(true, true).solve(&(dm - ndot), 1e-12).map_err(|_| LinearError::SingularMass)?;
    Ok((nm, bk))
}

/// The output Jacobians Y_x, Y_u, Y_u̇ (outputs × nu) and Y_w (outputs × loads) at the input
/// the dynamics holds (`formulate::implicit::output_jacobian`).
fn output_jacobians(
    dy: &Dynamics,
    tape: &crate::backend::tape::Tape,
    nu: usize,
    nl: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let jy = eval_tape(dy, tape);
    let ny = jy.len() / (3 * nu + nl).max(1);
    let blk = |b: usize| DMatrix::from_fn(ny, nu, |i, j| jy[b * ny * nu + i * nu + j]);
    let yw = DMatrix::from_fn(ny, nl, |i, k| jy[3 * ny * nu + i * nl + k]);
    (blk(0), blk(1), blk(2), yw)
}

/// Evaluates one tape at the kernel input the dynamics holds.
fn eval_tape(dy: &Dynamics, tape: &crate::backend::tape::Tape) -> Vec<f64> {
    let mut work = vec![0.0; tape.n_slots()];
    tape.init_work(&mut work);
    let mut out = vec![0.0; tape.n_outputs()];
    tape.eval(dy.input(), &mut work, &mut out);
    out
}

/// Linearizes at (t, y) (y = \[q; u\]) with the implicit tapes built and the active rows set,
/// with the eigenvalues.
pub fn linearize(dy: &mut Dynamics, sys: &System, t: f64, y: &[f64], tapes: &LinearTapes) -> Result<Linear, LinearError> {
    let mut lin = matrices(dy, sys, t, y, tapes)?;
    let ns = 2 * lin.independent.len() + lin.nz;
    lin.eigen = eigen_modes(&DMatrix::from_row_slice(ns, ns, &lin.a), lin.independent.len())?;
    Ok(lin)
}

/// The linear model at (t, y) without its eigenvalues (`eigen` empty): for the many points of a
/// periodic orbit.
pub fn matrices(dy: &mut Dynamics, sys: &System, t: f64, y: &[f64], tapes: &LinearTapes) -> Result<Linear, LinearError> {
    let (nq, nu) = (sys.nq, sys.nu);
    let q = &y[..nq];
    let u = &y[nq..nq + nu];
    // Increments along the speeds, δq = N δx, change as δẋ = δu only where N is constant; a
    // moving ball or free joint (N(q): quaternions, child-axes velocities) adds the kinematic
    // term δẋ = δu + N⁺(D − Ṅ) δx (`formulate::implicit::kinematic_terms`), formed here for
    // models without active constraint rows.
    let kinematic = u.iter().any(|v| *v != 0.0) && sys.dag.depends_on(&sys.qdot, |v| matches!(v, crate::eqn::Var::Q(_)));
    if kinematic && tapes.kinematics.is_none() {
        return Err(LinearError::MovingRotation);
    }
    let (udot, lam) = operating_point(dy, sys, t, y)?;
    dy.set_input(t, q, u, &udot, &lam);
    let kr = dy.k_residual.expect("residual tapes built");
    let mut out = vec![0.0; nu + 2 * nu * nu];
    dy.eval_kernel(kr + 1, &mut out);
    let residual = out[..nu].iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let kfull = DMatrix::from_fn(nu, nu, |i, j| out[nu + i * nu + j]);
    let cfull = DMatrix::from_fn(nu, nu, |i, j| out[nu + nu * nu + i * nu + j]);
    let packed = dy.mass_matrix(t, y);
    let mfull = DMatrix::from_fn(nu, nu, |i, j| packed[System::mass_index(i, j)]);
    let (active_rows, g_rows, moving_loop) = constraint_rows(dy, sys, t, q, u, &udot, &lam);
    // A moving closed loop, or moving ball and free joints with active constraint rows, are
    // linearized with the constraints' curvature (below); with a motion input they are refused.
    let kkt = moving_loop || (kinematic && !active_rows.is_empty());
    if kkt && (tapes.curvature.is_none() || tapes.columns.iter().any(|c| matches!(c, InputColumn::Motion(_)))) {
        return Err(if moving_loop { LinearError::MovingLoop } else { LinearError::MovingRotation });
    }
    let (dependent, independent) = partition(&g_rows, nu);
    let n = independent.len();
    let z = tangent_basis(&g_rows, &dependent, &independent, nu)?;
    let zt = z.transpose();
    let mr = &zt * &mfull * &z;
    let cr = &zt * &cfull * &z;
    let krr = &zt * &kfull * &z;
    let mr = (&mr + mr.transpose()) * 0.5;
    let minv = mr.clone().cholesky().ok_or(LinearError::SingularMass)?.inverse();
    let mut a = state_matrix(&minv, &krr, &cr);
    if kinematic {
        let tape = tapes.kinematics.ok_or(LinearError::MovingRotation)?;
        dy.set_input(t, q, u, &udot, &lam);
        let (_, bk) = kinematic_term(dy, tape, nq, nu)?;
        // (No constraint rows: the states are all the speeds, Z = 1.)
        for i in 0..n {
            for j in 0..n {
                a[(i, j)] = bk[(independent[i], independent[j])];
            }
        }
    }
    if kkt && sys.nz > 0 {
        return Err(LinearError::States);
    }
    if kkt {
        let ctx =
            MovingLoop { t, q, u, udot: &udot, lam: &lam, active_rows: &active_rows, g_rows: &g_rows, dependent: &dependent, kinematic };
        return moving_loop_matrices(dy, sys, tapes, &ctx, &z, &mfull, &cfull, &kfull, residual);
    }
    let at = MovingLoop { t, q, u, udot: &udot, lam: &lam, active_rows: &active_rows, g_rows: &g_rows, dependent: &dependent, kinematic };
    let (fmat, motion_of) = input_matrix(dy, sys, tapes, &at, &zt, [&kfull, &cfull, &mfull])?;
    let nw = fmat.ncols();
    let b2 = &minv * &fmat;
    let mut bmat = DMatrix::<f64>::zeros(2 * n, nw);
    bmat.view_mut((n, 0), (n, nw)).copy_from(&b2);
    let (mut c_out, d_out) = output_matrices(dy, tapes, &at, &z, &a, &b2, &motion_of);
    if sys.nz > 0 {
        if motion_of.iter().any(|m| m.is_some()) {
            return Err(LinearError::States);
        }
        dy.set_input(t, q, u, &udot, &lam);
        (a, bmat, c_out) = with_states(dy, sys, tapes, &z, &minv, &mfull, a, bmat, c_out)?;
    }
    Ok(Linear {
        nz: sys.nz,
        independent,
        dependent,
        m: flat(&mr),
        c: flat(&cr),
        k: flat(&krr),
        a: flat(&a),
        b: flat(&bmat),
        c_out,
        d: d_out,
        f: flat(&fmat),
        residual,
        udot,
        eigen: Vec::new(),
    })
}

/// A, B and C (row-major, C's rows flattened) of a linear model with its controller states.
type WithStates = (DMatrix<f64>, DMatrix<f64>, Vec<f64>);

/// The linear model with the controller states z appended to the mechanical states
/// x = \[δx; δẋ\] (`formulate::implicit::state_jacobian` at the input the dynamics holds):
///
///   M_r δẍ + C_r δẋ + K_r δx = Zᵀ M U_z δz + F w,   δż = F_x Z δx + F_u Z δẋ + F_z δz,
///
/// (M U_z δz: the generalized load of a state increment, with U_z = ∂u̇/∂z of the
/// unconstrained accelerations and λ held), so A gains the column block
/// \[0; M_r⁻¹ Zᵀ M U_z\] and the row block \[F_x Z, F_u Z, F_z\]; B gains the rows F_w of the
/// load inputs the states' rates read directly (the wind of an `aero` element's inflow; zero
/// for a force or torque; a motion input's are zero, its drive entering through δx), and C the
/// columns Y_z + Y_u̇ Z A₂₃.
#[allow(clippy::too_many_arguments)]
fn with_states(
    dy: &mut Dynamics,
    sys: &System,
    tapes: &LinearTapes,
    z: &DMatrix<f64>,
    minv: &DMatrix<f64>,
    mfull: &DMatrix<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c_out: Vec<f64>,
) -> Result<WithStates, LinearError> {
    let (nz, nu, ny) = (sys.nz, sys.nu, sys.outputs.len());
    let n = z.ncols();
    let j = eval_tape(dy, tapes.states.ok_or(LinearError::States)?);
    let fx = DMatrix::from_fn(nz, nu, |i, k| j[i * nu + k]);
    let o = nz * nu;
    let fu = DMatrix::from_fn(nz, nu, |i, k| j[o + i * nu + k]);
    let o = 2 * nz * nu;
    let fz = DMatrix::from_fn(nz, nz, |i, k| j[o + i * nz + k]);
    let o = 2 * nz * nu + nz * nz;
    let uz = DMatrix::from_fn(nu, nz, |i, k| j[o + i * nz + k]);
    let o = 3 * nz * nu + nz * nz;
    let yz = DMatrix::from_fn(ny, nz, |i, k| j[o + i * nz + k]);
    let ns = 2 * n + nz;
    let mut full = DMatrix::<f64>::zeros(ns, ns);
    full.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&a);
    let a23 = minv * z.transpose() * mfull * &uz;
    full.view_mut((n, 2 * n), (n, nz)).copy_from(&a23);
    full.view_mut((2 * n, 0), (nz, n)).copy_from(&(&fx * z));
    full.view_mut((2 * n, n), (nz, n)).copy_from(&(&fu * z));
    full.view_mut((2 * n, 2 * n), (nz, nz)).copy_from(&fz);
    let nw = b.ncols();
    let mut bfull = DMatrix::<f64>::zeros(ns, nw);
    bfull.view_mut((0, 0), (2 * n, nw)).copy_from(&b);
    // F_w's columns are the load inputs; B has one column per load and three per motion.
    let nl = tapes.n_loads;
    let o = 3 * nz * nu + nz * nz + ny * nz;
    let mut col = 0;
    for c in &tapes.columns {
        match *c {
            InputColumn::Load(k) => {
                for i in 0..nz {
                    bfull[(2 * n + i, col)] = j[o + i * nl + k];
                }
                col += 1;
            }
            InputColumn::Motion(_) => col += 3,
        }
    }
    let Some(otape) = tapes.outputs else {
        return Ok((full, bfull, c_out));
    };
    let (_, _, yud, _) = output_jacobians(dy, otape, nu, tapes.n_loads);
    let cz = &yz + yud * z * &a23;
    // C's rows (2n each) gain the z columns at their end.
    let mut out = Vec::with_capacity(ny * ns);
    for i in 0..ny {
        out.extend_from_slice(&c_out[i * 2 * n..(i + 1) * 2 * n]);
        out.extend((0..nz).map(|k| cz[(i, k)]));
    }
    Ok((full, bfull, out))
}

/// Consistent accelerations and multipliers at (t, y); the multipliers padded to every row.
fn operating_point(dy: &mut Dynamics, sys: &System, t: f64, y: &[f64]) -> Result<(Vec<f64>, Vec<f64>), LinearError> {
    let (nq, nu) = (sys.nq, sys.nu);
    let (udot, lambda) = if dy.constrained.is_some() {
        dy.augmented_start(t, y).map_err(|_| LinearError::Accelerations)?
    } else {
        let mut d = vec![0.0; nq + nu + sys.nz];
        dy.rhs(t, y, &mut d).map_err(|_| LinearError::Accelerations)?;
        (d[nq..nq + nu].to_vec(), Vec::new())
    };
    let nl = sys.constraints.len();
    let mut lam = vec![0.0; nl];
    lam[..lambda.len().min(nl)].copy_from_slice(&lambda[..lambda.len().min(nl)]);
    Ok((udot, lam))
}

/// The active constraint rows, their G, and whether a loop (a row other than a drive) moves.
fn constraint_rows(
    dy: &mut Dynamics,
    sys: &System,
    t: f64,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    lam: &[f64],
) -> (Vec<usize>, Vec<Vec<f64>>, bool) {
    let (nq, nu) = (sys.nq, sys.nu);
    let Some(cst) = dy.constrained.as_ref() else {
        return (Vec::new(), Vec::new(), false);
    };
    let nc = cst.nc;
    let active = cst.active.clone();
    let mut pos = vec![0.0; nc + nc * nq + nc + nc * nu];
    dy.set_input(t, q, u, udot, lam);
    dy.eval_kernel(dy.k_accel + 1, &mut pos);
    let g0 = nc + nc * nq + nc;
    // A loop moving or accelerating: G(q) changes along the motion, so the linear model
    // needs the rows' curvature (G δu̇ + ∂(G u̇ − γ)/∂q δq + …), which this version does
    // not form; refused rather than approximated. (Drives and couplers are linear in the
    // tree coordinates: their rows have no curvature.)
    let moving = (u.iter().any(|v| *v != 0.0) || udot.iter().any(|v| v.abs() > 1e-6))
        && (0..nc).any(|r| {
            use crate::formulate::constraints::RowOwner;
            active[r] && !matches!(sys.constraints.rows[r].owner, RowOwner::Drive(_) | RowOwner::Coupler(_))
        });
    let active_rows: Vec<usize> = (0..nc).filter(|r| active[*r]).collect();
    let g_rows = active_rows.iter().map(|&r| pos[g0 + r * nu..g0 + (r + 1) * nu].to_vec()).collect();
    (active_rows, g_rows, moving)
}

/// Coordinate partitioning of the speeds by the rows of G (Gaussian elimination with column
/// pivoting): the dependent speeds, one per independent row, and the independent ones.
fn partition(g_rows: &[Vec<f64>], nu: usize) -> (Vec<usize>, Vec<usize>) {
    let mut g: Vec<Vec<f64>> = g_rows.to_vec();
    let mut dependent = Vec::new();
    let scale = g.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
    for r in 0..g.len() {
        let Some((c, v)) = (0..nu).filter(|c| !dependent.contains(c)).map(|c| (c, g[r][c])).max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        else {
            break;
        };
        if v.abs() <= 1e-10 * scale {
            continue; // a redundant row
        }
        dependent.push(c);
        for r2 in 0..g.len() {
            if r2 != r {
                let f = g[r2][c] / v;
                if f != 0.0 {
                    for cc in 0..nu {
                        g[r2][cc] -= f * g[r][cc];
                    }
                }
            }
        }
    }
    let independent = (0..nu).filter(|c| !dependent.contains(c)).collect();
    (dependent, independent)
}

/// Z, the speeds in terms of the independent ones: rows of independent speeds the identity,
/// of dependent ones −G_d⁻¹ G_i.
fn tangent_basis(g_rows: &[Vec<f64>], dependent: &[usize], independent: &[usize], nu: usize) -> Result<DMatrix<f64>, LinearError> {
    let n = independent.len();
    let mut z = DMatrix::<f64>::zeros(nu, n);
    for (k, &i) in independent.iter().enumerate() {
        z[(i, k)] = 1.0;
    }
    if !dependent.is_empty() {
        let rows: Vec<&Vec<f64>> = g_rows.iter().collect();
        let gd = DMatrix::from_fn(rows.len(), dependent.len(), |r, c| rows[r][dependent[c]]);
        let gi = DMatrix::from_fn(rows.len(), n, |r, c| rows[r][independent[c]]);
        // Least squares (redundant rows allowed): G_d X = −G_i.
        let sol = gd.clone().svd(true, true).solve(&(-gi), 1e-12).map_err(|_| LinearError::SingularMass)?;
        for (k, &d) in dependent.iter().enumerate() {
            for c in 0..n {
                z[(d, c)] = sol[(k, c)];
            }
        }
    }
    Ok(z)
}

/// A = [0 1; −M_r⁻¹K_r −M_r⁻¹C_r] of the reduced second-order system.
fn state_matrix(minv: &DMatrix<f64>, krr: &DMatrix<f64>, cr: &DMatrix<f64>) -> DMatrix<f64> {
    let n = minv.nrows();
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    let mk = -(minv * krr);
    let mc = -(minv * cr);
    for i in 0..n {
        for j in 0..n {
            a[(n + i, j)] = mk[(i, j)];
            a[(n + i, n + j)] = mc[(i, j)];
        }
    }
    a
}

/// A motion input's full-space z_p and the derivative order of its column (0: p, 1: ṗ, 2: p̈).
type MotionColumn = Option<(DMatrix<f64>, usize)>;

/// The input matrix F and, per column, its motion's z_p. A load w enters the residual:
/// M_r δẍ + C_r δẋ + K_r δx + Zᵀ R_w w = 0 with R_w = ∂r/∂w. A motion p of a driven
/// coordinate enters through its drive row: δq = Z δx + z_p p with G z_p = ∂Φ/∂p (zero on the
/// independent speeds), so the residual gains (K z_p) p + (C z_p) ṗ + (M z_p) p̈: three
/// columns. F = −Zᵀ[…] (`kcm`: the full K, C and M).
fn input_matrix(
    dy: &mut Dynamics,
    sys: &System,
    tapes: &LinearTapes,
    p: &MovingLoop,
    zt: &DMatrix<f64>,
    kcm: [&DMatrix<f64>; 3],
) -> Result<(DMatrix<f64>, Vec<MotionColumn>), LinearError> {
    let nu = sys.nu;
    let n = zt.nrows();
    let nl = tapes.n_loads;
    let mut f_load = DMatrix::<f64>::zeros(n, nl);
    if let (Some(tape), true) = (tapes.inputs, nl > 0) {
        dy.set_input(p.t, p.q, p.u, p.udot, p.lam);
        let rw = eval_tape(dy, tape);
        let rw = DMatrix::from_fn(nu, nl, |i, k| rw[i * nl + k]);
        f_load = -(zt * &rw);
    }
    let (g_rows, dependent) = (p.g_rows, p.dependent);
    let mut fcols: Vec<DMatrix<f64>> = Vec::new();
    let mut motion_of: Vec<MotionColumn> = Vec::new();
    for col in &tapes.columns {
        match *col {
            InputColumn::Load(k) => {
                fcols.push(f_load.columns(k, 1).into_owned());
                motion_of.push(None);
            }
            InputColumn::Motion(joint) => {
                let row = sys.constraints.rows.iter().position(|r| r.owner == crate::formulate::constraints::RowOwner::Drive(joint));
                let k = row.and_then(|r| p.active_rows.iter().position(|a| *a == r)).ok_or(LinearError::Accelerations)?;
                // G_d z_d = −∂Φ/∂p = e_k (the drive row is q − law(t) − p).
                let gd = DMatrix::from_fn(g_rows.len(), dependent.len(), |r, c| g_rows[r][dependent[c]]);
                let e = DMatrix::from_fn(g_rows.len(), 1, |r, _| if r == k { 1.0 } else { 0.0 });
                let zd = gd.svd(true, true).solve(&e, 1e-12).map_err(|_| LinearError::SingularMass)?;
                let mut zp = DMatrix::<f64>::zeros(nu, 1);
                for (c, &d) in dependent.iter().enumerate() {
                    zp[(d, 0)] = zd[(c, 0)];
                }
                for (order, mat) in kcm.into_iter().enumerate() {
                    fcols.push(-(zt * (mat * &zp)));
                    motion_of.push(Some((zp.clone(), order)));
                }
            }
        }
    }
    let mut fmat = DMatrix::<f64>::zeros(n, fcols.len());
    for (k, c) in fcols.iter().enumerate() {
        fmat.set_column(k, &c.column(0));
    }
    Ok((fmat, motion_of))
}

/// The output matrices C and D, row-major. δy = Y_x δq + Y_u δu + Y_u̇ δu̇ + Y_w w with
/// δq = Z x₁ (+ z_p p), δu = Z x₂ (+ z_p ṗ), δu̇ = Z (A₂₁ x₁ + A₂₂ x₂ + B₂ w) (+ z_p p̈):
/// C = [Y_x Z + Y_u̇ Z A₂₁, Y_u Z + Y_u̇ Z A₂₂], D = Y_u̇ Z B₂ + Y_w for loads, + Y_x z_p,
/// Y_u z_p, Y_u̇ z_p for motions.
fn output_matrices(
    dy: &mut Dynamics,
    tapes: &LinearTapes,
    p: &MovingLoop,
    z: &DMatrix<f64>,
    a: &DMatrix<f64>,
    b2: &DMatrix<f64>,
    motion_of: &[MotionColumn],
) -> (Vec<f64>, Vec<f64>) {
    let mut c_out = Vec::new();
    let mut d_out = Vec::new();
    let Some(tape) = tapes.outputs else {
        return (c_out, d_out);
    };
    let (nu, n, nl, nw) = (z.nrows(), z.ncols(), tapes.n_loads, b2.ncols());
    dy.set_input(p.t, p.q, p.u, p.udot, p.lam);
    let (yx, yu, yud, yw) = output_jacobians(dy, tape, nu, nl);
    let ny = yx.nrows();
    let a21 = a.view((n, 0), (n, n)).into_owned();
    let a22 = a.view((n, n), (n, n)).into_owned();
    let c1 = &yx * z + &yud * z * &a21;
    let c2 = &yu * z + &yud * z * &a22;
    let mut dm = &yud * z * b2;
    let mut k = 0;
    for col in &tapes.columns {
        match *col {
            InputColumn::Load(l) => {
                for i in 0..ny {
                    dm[(i, k)] += yw[(i, l)];
                }
                k += 1;
            }
            InputColumn::Motion(_) => {
                for _ in 0..3 {
                    let (zp, order) = motion_of[k].as_ref().expect("a motion column");
                    let y = [&yx, &yu, &yud][*order];
                    let extra = y * zp;
                    for i in 0..ny {
                        dm[(i, k)] += extra[(i, 0)];
                    }
                    k += 1;
                }
            }
        }
    }
    for i in 0..ny {
        for j in 0..n {
            c_out.push(c1[(i, j)]);
        }
        for j in 0..n {
            c_out.push(c2[(i, j)]);
        }
        for k in 0..nw {
            d_out.push(dm[(i, k)]);
        }
    }
    (c_out, d_out)
}

/// The operating point of the linearization and its constraint rows.
struct MovingLoop<'a> {
    t: f64,
    q: &'a [f64],
    u: &'a [f64],
    udot: &'a [f64],
    lam: &'a [f64],
    active_rows: &'a [usize],
    g_rows: &'a [Vec<f64>],
    dependent: &'a [usize],
    /// Ball or free joints move (q̇ = N(q) u with N depending on q).
    kinematic: bool,
}

/// The exact linear model of a closed loop at a moving state (q̇ = u). The linearized DAE
///
///   M δu̇ + C δu + K δq + Gᵀ δλ = −R_w w,   G δu̇ + A_u δu + A_q δq = 0,
///
/// (A_q, A_u the acceleration rows' curvature, `formulate::implicit::curvature`) is
/// reduced to the independent coordinates: consistent increments are δq = Z δx (positions on
/// the constraints) and δu = Z δẋ + Y δx, where Y = −E_d G_d⁻¹ H_q Z keeps the velocity rows
/// G u + Φ_t = 0 (H_q their derivative along q); the KKT system then gives δu̇ for each state
/// and input column, and its independent rows are A's second block row and B. M_r = ZᵀMZ is
/// reported with C_r = −M_r A₂₂ and K_r = −M_r A₂₁, the second-order form of the same A (at
/// rest they are the projections ZᵀCZ and ZᵀKZ).
#[allow(clippy::too_many_arguments)]
fn moving_loop_matrices(
    dy: &mut Dynamics,
    sys: &System,
    tapes: &LinearTapes,
    p: &MovingLoop,
    z: &DMatrix<f64>,
    mfull: &DMatrix<f64>,
    cfull: &DMatrix<f64>,
    kfull: &DMatrix<f64>,
    residual: f64,
) -> Result<Linear, LinearError> {
    let nu = sys.nu;
    let n = z.ncols();
    let na = p.active_rows.len();
    let independent: Vec<usize> = (0..nu).filter(|c| !p.dependent.contains(c)).collect();
    let Curvature { aq, au, hq, bk } = curvature(dy, sys, tapes, p)?;
    let g = DMatrix::from_fn(na, nu, |i, k| p.g_rows[i][k]);
    let y = velocity_correction(&g, &hq, z, p.dependent)?;
    // The KKT matrix [M Gᵀ; G 0] and the columns: n position states, n speed states, inputs.
    let m = nu + na;
    let mut kkt = DMatrix::<f64>::zeros(m, m);
    kkt.view_mut((0, 0), (nu, nu)).copy_from(mfull);
    kkt.view_mut((0, nu), (nu, na)).copy_from(&g.transpose());
    kkt.view_mut((nu, 0), (na, nu)).copy_from(&g);
    let lu = kkt.lu();
    let nl = tapes.n_loads;
    let rw = match (tapes.inputs, nl > 0) {
        (Some(tape), true) => {
            dy.set_input(p.t, p.q, p.u, p.udot, p.lam);
            let v = eval_tape(dy, tape);
            DMatrix::from_fn(nu, nl, |i, k| v[i * nl + k])
        }
        _ => DMatrix::<f64>::zeros(nu, 0),
    };
    let nw = nl;
    let mut rhs = DMatrix::<f64>::zeros(m, 2 * n + nw);
    let top_x = -(kfull * z + cfull * &y);
    let bot_x = -(&aq * z + &au * &y);
    let top_v = -(cfull * z);
    let bot_v = -(&au * z);
    rhs.view_mut((0, 0), (nu, n)).copy_from(&top_x);
    rhs.view_mut((nu, 0), (na, n)).copy_from(&bot_x);
    rhs.view_mut((0, n), (nu, n)).copy_from(&top_v);
    rhs.view_mut((nu, n), (na, n)).copy_from(&bot_v);
    rhs.view_mut((0, 2 * n), (nu, nw)).copy_from(&(-&rw));
    let sol = lu.solve(&rhs).ok_or(LinearError::Accelerations)?;
    let udot_cols = sol.rows(0, nu).into_owned(); // δu̇ per column
                                                  // δẋ_i = δu_i + (N⁺(D − Ṅ) Z δx + Y δx)_i: the top block row (Y vanishes on the
                                                  // independent speeds; the kinematic term only for moving ball and free joints).
    let top = &bk * z + &y;
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(i, j)] = top[(independent[i], j)];
        }
        for j in 0..2 * n {
            a[(n + i, j)] = udot_cols[(independent[i], j)];
        }
    }
    let mut bmat = DMatrix::<f64>::zeros(2 * n, nw);
    for i in 0..n {
        for k in 0..nw {
            bmat[(n + i, k)] = udot_cols[(independent[i], 2 * n + k)];
        }
    }
    let zt = z.transpose();
    let mr = &zt * mfull * z;
    let mr = (&mr + mr.transpose()) * 0.5;
    let a21 = a.view((n, 0), (n, n)).into_owned();
    let a22 = a.view((n, n), (n, n)).into_owned();
    let kr = -(&mr * &a21);
    let cr = -(&mr * &a22);
    let fmat = -(&zt * &rw);
    let (c_out, d_out) = moving_outputs(dy, tapes, p, z, &y, &udot_cols);
    Ok(Linear {
        nz: 0,
        independent,
        dependent: p.dependent.to_vec(),
        m: flat(&mr),
        c: flat(&cr),
        k: flat(&kr),
        a: flat(&a),
        b: flat(&bmat),
        c_out,
        d: d_out,
        f: flat(&fmat),
        residual,
        udot: p.udot.to_vec(),
        eigen: Vec::new(),
    })
}

/// The constraint rows' curvature at a moving state, per increment along the speeds.
struct Curvature {
    aq: DMatrix<f64>,
    au: DMatrix<f64>,
    hq: DMatrix<f64>,
    /// N⁺(D − Ṅ), the kinematic term of δẋ (zero unless ball or free joints move).
    bk: DMatrix<f64>,
}

/// A_q, A_u of the acceleration rows and H_q of the velocity rows at the active rows, with
/// the increments along the speeds δq = N δx (N = 1 unless ball or free joints move): the
/// curvature per increment is A_q N, H_q N, and δẋ = δu + N⁺(D − Ṅ) δx (as `matrices`).
fn curvature(dy: &mut Dynamics, sys: &System, tapes: &LinearTapes, p: &MovingLoop) -> Result<Curvature, LinearError> {
    let (nq, nu) = (sys.nq, sys.nu);
    let na = p.active_rows.len();
    let nc = sys.constraints.len();
    dy.set_input(p.t, p.q, p.u, p.udot, p.lam);
    let cv = eval_tape(dy, tapes.curvature.ok_or(LinearError::MovingLoop)?);
    let aq = DMatrix::from_fn(na, nq, |i, k| cv[p.active_rows[i] * nq + k]);
    let au = DMatrix::from_fn(na, nu, |i, k| cv[nc * nq + p.active_rows[i] * nu + k]);
    let hq = DMatrix::from_fn(na, nq, |i, k| cv[nc * nq + nc * nu + p.active_rows[i] * nq + k]);
    let (nmat, bk) = match (p.kinematic, tapes.kinematics) {
        (true, Some(tape)) => {
            dy.set_input(p.t, p.q, p.u, p.udot, p.lam);
            kinematic_term(dy, tape, nq, nu)?
        }
        (true, None) => return Err(LinearError::MovingRotation),
        (false, _) => (DMatrix::<f64>::identity(nq, nu), DMatrix::<f64>::zeros(nu, nu)),
    };
    Ok(Curvature { aq: &aq * &nmat, au, hq: &hq * &nmat, bk })
}

/// Y, the δx part of the dependent speeds that keeps the velocity rows:
/// δu_d = −G_d⁻¹ (G_i δẋ + H_q Z δx).
fn velocity_correction(g: &DMatrix<f64>, hq: &DMatrix<f64>, z: &DMatrix<f64>, dependent: &[usize]) -> Result<DMatrix<f64>, LinearError> {
    let (nu, n) = (z.nrows(), z.ncols());
    let mut y = DMatrix::<f64>::zeros(nu, n);
    if !dependent.is_empty() {
        let gd = DMatrix::from_fn(g.nrows(), dependent.len(), |r, c| g[(r, dependent[c])]);
        let sol = gd.svd(true, true).solve(&(-(hq * z)), 1e-12).map_err(|_| LinearError::SingularMass)?;
        for (k, &d) in dependent.iter().enumerate() {
            for c in 0..n {
                y[(d, c)] = sol[(k, c)];
            }
        }
    }
    Ok(y)
}

/// The output matrices C and D of a moving loop, row-major: δy = Y_x δq + Y_u δu + Y_u̇ δu̇ +
/// Y_w w, with δq = Z x₁, δu = Y x₁ + Z x₂ and δu̇ from the KKT solution's columns.
fn moving_outputs(
    dy: &mut Dynamics,
    tapes: &LinearTapes,
    p: &MovingLoop,
    z: &DMatrix<f64>,
    y: &DMatrix<f64>,
    udot_cols: &DMatrix<f64>,
) -> (Vec<f64>, Vec<f64>) {
    let mut c_out = Vec::new();
    let mut d_out = Vec::new();
    let Some(tape) = tapes.outputs else {
        return (c_out, d_out);
    };
    let (nu, n, nl) = (z.nrows(), z.ncols(), tapes.n_loads);
    let nw = udot_cols.ncols() - 2 * n;
    dy.set_input(p.t, p.q, p.u, p.udot, p.lam);
    let (yx, yu, yud, yw) = output_jacobians(dy, tape, nu, nl);
    let ny = yx.nrows();
    let c1 = &yx * z + &yu * y + &yud * udot_cols.columns(0, n);
    let c2 = &yu * z + &yud * udot_cols.columns(n, n);
    let dm = &yud * udot_cols.columns(2 * n, nw) + &yw;
    for i in 0..ny {
        c_out.extend((0..n).map(|j| c1[(i, j)]));
        c_out.extend((0..n).map(|j| c2[(i, j)]));
        d_out.extend((0..nw).map(|k| dm[(i, k)]));
    }
    (c_out, d_out)
}

/// A complex shape (re, im per coordinate) scaled so that its largest entry is 1 + 0i (a
/// zero shape stays zero).
pub fn unit_shape(shape: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let Some((br, bi)) = shape.iter().copied().max_by(|x, y| (x.0 * x.0 + x.1 * x.1).total_cmp(&(y.0 * y.0 + y.1 * y.1))) else {
        return shape;
    };
    let d = br * br + bi * bi;
    if d == 0.0 {
        return shape;
    }
    shape.iter().map(|(a, b)| ((a * br + b * bi) / d, (b * br - a * bi) / d)).collect()
}

/// Eigenvalues and position shapes of A (faer's real non-symmetric eigensolver), one per
/// conjugate pair, sorted by natural frequency.
pub fn eigen_modes(a: &DMatrix<f64>, n: usize) -> Result<Vec<EigenMode>, LinearError> {
    // (2n mechanical states, then any controller states.)
    let m = a.nrows();
    if m == 0 {
        return Ok(Vec::new());
    }
    let fa = faer::Mat::<f64>::from_fn(m, m, |i, j| a[(i, j)]);
    let e = fa.eigen().map_err(|_| LinearError::Eigen)?;
    let s = e.S().column_vector();
    let u = e.U();
    let mut out = Vec::new();
    let scale = (0..m).map(|i| s[i].norm()).fold(0.0f64, f64::max).max(1.0);
    // A rigid-body motion is a double zero eigenvalue of A (a Jordan block [[0, 1], [0, 0]]
    // when undamped): the eigensolver returns it perturbed by about √(ε‖A‖) (Wilkinson's
    // bound for a defective eigenvalue), i.e. ±1e-8 … 1e-6 rad/s, often real and positive.
    // Below that floor λ is zero to working precision.
    let rigid_tol = 1e-9 * scale + 100.0 * (f64::EPSILON * scale).sqrt();
    for k in 0..m {
        let (re, im) = (s[k].re, s[k].im);
        if im < -1e-12 * scale {
            continue;
        }
        let wn = (re * re + im * im).sqrt();
        let rigid = wn <= rigid_tol;
        let shape = unit_shape((0..n).map(|i| (u[(i, k)].re, u[(i, k)].im)).collect());
        out.push(EigenMode {
            real: re,
            imag: im.max(0.0),
            natural_frequency_hz: if rigid { 0.0 } else { wn / (2.0 * std::f64::consts::PI) },
            damped_frequency_hz: if rigid { 0.0 } else { im.max(0.0) / (2.0 * std::f64::consts::PI) },
            // (+ 0.0 turns a −0.0 of an undamped mode into 0.)
            damping_ratio: (!rigid).then_some(-re / wn + 0.0),
            rigid,
            shape,
        });
    }
    // A rigid-body motion without damping is a double zero eigenvalue (λ = 0 with a Jordan
    // block): one motion, not two modes. There are as many rigid motions as the nullity of
    // the stiffness block −M⁻¹K of A; the zero eigenvalues beyond that are dropped.
    let k_block = a.view((n, 0), (n, n)).clone_owned();
    let sv = k_block.singular_values();
    let smax = sv.iter().fold(0.0_f64, |m, v| m.max(*v));
    let motions = sv.iter().filter(|v| **v <= 1e-10 * smax.max(1e-300)).count();
    let mut kept = 0;
    out.retain(|m| {
        if !m.rigid {
            return true;
        }
        kept += 1;
        kept <= motions.max(1)
    });
    // The rigid modes first (they share f = 0), then by frequency.
    out.sort_by(|a, b| {
        b.rigid.cmp(&a.rigid).then(a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz)).then(a.real.total_cmp(&b.real))
    });
    Ok(out)
}
