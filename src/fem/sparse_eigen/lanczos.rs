//! The block Lanczos iteration of [`super`]: the basis, its expansion and restart, the choice
//! of shift, and the final check of every pair against K and M.

use super::{gram, mul, times, Eigen, EigenError, ShiftedFactor, SymMatrix};
use nalgebra::DMatrix;

/// Vectors per block: one solve serves this many right-hand sides (the factor is streamed
/// once), and eigenvalues of multiplicity up to this are found by the first block already.
const BLOCK: usize = 4;
/// Restarts before giving up (each adds at least one block).
const MAX_RESTARTS: usize = 200;
/// A new vector whose M-norm falls below this fraction of what it was before
/// orthogonalisation carries no new direction (round-off): it is replaced by a random one.
const DEPENDENT: f64 = 1e-12;

/// Deterministic pseudo-random numbers in [−½, ½) (a fixed linear congruential sequence, so
/// that results are reproducible run to run).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    fn block(&mut self, len: usize) -> Vec<f64> {
        (0..len).map(|_| self.next()).collect()
    }
}

/// What the iteration works with: the factor, M, and the M-orthonormal deflation vectors.
struct Problem<'a> {
    n: usize,
    m: &'a SymMatrix,
    factor: &'a ShiftedFactor,
    /// Deflation vectors Q (n × d, column-major, M-orthonormal) and M Q.
    q: Vec<f64>,
    mq: Vec<f64>,
    d: usize,
}

impl Problem<'_> {
    /// w −= Q (MQ)ᵀ w, twice.
    fn deflate(&self, w: &mut [f64], p: usize) {
        for _ in 0..2 {
            let h = gram(&self.mq, self.d, w, p, self.n);
            times(&self.q, self.d, &h, p, w, true);
        }
    }

    /// OP applied to the block whose M-products are `mv`: (K − σM)⁻¹ (M v), deflated.
    fn op(&self, mv: &[f64], p: usize) -> Vec<f64> {
        let mut w = mv.to_vec();
        self.factor.solve_block(&mut w, p);
        self.deflate(&mut w, p);
        w
    }

    /// M x for an n × p block.
    fn m_times(&self, x: &[f64], p: usize) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        mul(self.m, x, p, &mut out);
        out
    }
}

/// The Krylov basis: V (M-orthonormal columns), M V, and OP V for the first `expanded`
/// columns (the last block, `expanded..len`, is not expanded yet).
struct Basis {
    n: usize,
    v: Vec<f64>,
    mv: Vec<f64>,
    z: Vec<f64>,
    len: usize,
    expanded: usize,
}

impl Basis {
    /// w −= V (MV)ᵀ w, twice; returns the coefficients (len × p) removed.
    fn orthogonalise(&self, w: &mut [f64], p: usize) -> Vec<f64> {
        let mut total = vec![0.0; self.len * p];
        for _ in 0..2 {
            let h = gram(&self.mv[..self.n * self.len], self.len, w, p, self.n);
            times(&self.v[..self.n * self.len], self.len, &h, p, w, true);
            total.iter_mut().zip(&h).for_each(|(t, x)| *t += x);
        }
        total
    }

    /// Appends the columns of `w` (n × p), M-orthonormalised against the deflation vectors,
    /// the basis and each other; a column without a new direction is replaced by OP of a
    /// random vector (or dropped when that fails too: the space is exhausted). Returns how
    /// many columns were appended.
    fn append(&mut self, pb: &Problem, mut w: Vec<f64>, p: usize, rng: &mut Lcg) -> usize {
        let n = self.n;
        pb.deflate(&mut w, p);
        let h = self.orthogonalise(&mut w, p);
        let mw = pb.m_times(&w, p);
        let mut new_v: Vec<f64> = Vec::with_capacity(n * p);
        let mut new_mv: Vec<f64> = Vec::with_capacity(n * p);
        for c in 0..p {
            let (mut x, mut mx) = (w[c * n..(c + 1) * n].to_vec(), mw[c * n..(c + 1) * n].to_vec());
            // ‖z‖²_M before orthogonalisation = ‖h‖² + ‖w‖²_M (V is M-orthonormal, w ⊥ V).
            let mut before = (0..self.len).map(|r| h[c * self.len + r].powi(2)).sum::<f64>();
            let mut accepted = within_block(&new_v, &new_mv, &mut x, &mut mx, &mut before);
            for _ in 0..2 {
                if accepted {
                    break;
                }
                let r = rng.block(n);
                let mut y = pb.op(&pb.m_times(&r, 1), 1);
                let hy = self.orthogonalise(&mut y, 1);
                let my = pb.m_times(&y, 1);
                let (mut yy, mut myy) = (y, my);
                before = hy.iter().map(|x| x * x).sum();
                accepted = within_block(&new_v, &new_mv, &mut yy, &mut myy, &mut before);
                x = yy;
                mx = myy;
            }
            if accepted {
                new_v.extend_from_slice(&x);
                new_mv.extend_from_slice(&mx);
            }
        }
        let added = new_v.len() / n.max(1);
        self.v.extend_from_slice(&new_v);
        self.mv.extend_from_slice(&new_mv);
        self.len += added;
        added
    }
}

/// M-orthogonalises x (with M x in `mx`, updated linearly) twice against the block's accepted
/// columns and normalises it; `before` is ‖x‖²_M before any orthogonalisation less ‖x‖²_M
/// now (the parts removed so far). False when nothing is left of x but round-off.
fn within_block(v: &[f64], mv: &[f64], x: &mut [f64], mx: &mut [f64], before: &mut f64) -> bool {
    let n = x.len();
    let cols = v.len() / n.max(1);
    for pass in 0..2 {
        for a in 0..cols {
            let (va, mva) = (&v[a * n..(a + 1) * n], &mv[a * n..(a + 1) * n]);
            let c: f64 = mva.iter().zip(x.iter()).map(|(p, q)| p * q).sum();
            x.iter_mut().zip(va).for_each(|(xi, vi)| *xi -= c * vi);
            mx.iter_mut().zip(mva).for_each(|(xi, vi)| *xi -= c * vi);
            if pass == 0 {
                *before += c * c;
            }
        }
    }
    let norm2: f64 = x.iter().zip(mx.iter()).map(|(p, q)| p * q).sum();
    let reference = *before + norm2.max(0.0);
    if !(norm2 > DEPENDENT * DEPENDENT * reference && norm2.is_finite()) {
        return false;
    }
    let s = 1.0 / norm2.sqrt();
    x.iter_mut().for_each(|e| *e *= s);
    mx.iter_mut().for_each(|e| *e *= s);
    true
}

/// Ritz pairs of the expanded part: θ descending, eigenvectors (e × e column-major, same
/// order), and the residual estimates ‖OP y − θ y‖_M.
struct Ritz {
    theta: Vec<f64>,
    s: Vec<f64>,
    estimate: Vec<f64>,
}

fn rayleigh_ritz(b: &Basis) -> Ritz {
    let (n, e, last) = (b.n, b.expanded, b.len - b.expanded);
    let t = gram(&b.mv[..n * e], e, &b.z[..n * e], e, n);
    let t = DMatrix::from_fn(e, e, |i, j| 0.5 * (t[j * e + i] + t[i * e + j]));
    let eig = t.symmetric_eigen();
    let mut order: Vec<usize> = (0..e).collect();
    order.sort_by(|&a, &c| eig.eigenvalues[c].total_cmp(&eig.eigenvalues[a]));
    let theta: Vec<f64> = order.iter().map(|&o| eig.eigenvalues[o]).collect();
    let s: Vec<f64> = order.iter().flat_map(|&o| eig.eigenvectors.column(o).iter().copied().collect::<Vec<_>>()).collect();
    // OP V_e = V_e T + V_last C: the residual of y = V_e s is V_last C s.
    let c = gram(&b.mv[n * e..n * b.len], last, &b.z[..n * e], e, n);
    let cs = {
        let mut out = vec![0.0; last * e];
        times(&c, e, &s, e, &mut out, false);
        out
    };
    let estimate = (0..e).map(|i| cs[i * last..(i + 1) * last].iter().map(|x| x * x).sum::<f64>().sqrt()).collect();
    Ritz { theta, s, estimate }
}

/// Thick restart: the basis becomes the `keep` best Ritz vectors (expanded: their OP is
/// Z s) followed by the unexpanded last block.
fn restart(b: &mut Basis, ritz: &Ritz, keep: usize) {
    let (n, e) = (b.n, b.expanded);
    let s = &ritz.s[..e * keep];
    let rebuild = |x: &[f64], tail: &[f64]| {
        let mut out = vec![0.0; n * keep];
        times(&x[..n * e], e, s, keep, &mut out, false);
        out.extend_from_slice(tail);
        out
    };
    b.v = rebuild(&b.v, &b.v[n * e..n * b.len]);
    b.mv = rebuild(&b.mv, &b.mv[n * e..n * b.len]);
    b.z = rebuild(&b.z, &[]);
    b.len = keep + (b.len - e);
    b.expanded = keep;
}

/// Chooses σ (when the caller did not) and factors K − σM: σ = 0 when K factors; otherwise
/// (a free or partly free structure) σ = −10⁴ε·λ̂ with λ̂ = maxᵢ Σⱼ|Kᵢⱼ| / Mᵢᵢ the
/// Gershgorin bound of the largest eigenvalue — pivots 10⁴ times above the round-off of the
/// factorisation (ε·λ̂ relative), yet close enough to 0 that the lowest elastic modes stay
/// the dominant ones of OP — moved 100 times further down while the factorisation still
/// fails (twice at most).
///
/// Also returns the relative accuracy OP can have on the modes at λ ≈ 0 of a negative shift,
/// 100 ε λ̂/|σ| (the solves' error ε‖K − σM‖ amplified by ‖(K − σM)⁻¹‖ = 1/|σ| there), or 0.
fn factor(k: &SymMatrix, m: &SymMatrix, shift: Option<f64>) -> Result<(ShiftedFactor, f64), EigenError> {
    if let Some(s) = shift {
        return ShiftedFactor::new(k, m, s).map(|f| (f, 0.0)).map_err(|_| EigenError::NotPositive);
    }
    if let Ok(f) = ShiftedFactor::new(k, m, 0.0) {
        return Ok((f, 0.0));
    }
    let n = k.nrows();
    let mut bound: f64 = 0.0;
    for j in 0..n {
        let mjj = m.row_idx_of_col_raw(j).iter().zip(m.val_of_col(j)).find(|(&i, _)| i == j).map_or(0.0, |(_, &v)| v);
        if mjj > 0.0 {
            bound = bound.max(k.val_of_col(j).iter().map(|v| v.abs()).sum::<f64>() / mjj);
        }
    }
    if !(bound > 0.0 && bound.is_finite()) {
        return Err(EigenError::NotPositive);
    }
    let mut s = -1e4 * f64::EPSILON * bound;
    for _ in 0..3 {
        if let Ok(f) = ShiftedFactor::new(k, m, s) {
            return Ok((f, 100.0 * f64::EPSILON * bound / s.abs()));
        }
        s *= 100.0;
    }
    Err(EigenError::NotPositive)
}

/// Shape and finiteness of the input; `false` rejects it.
fn valid(k: &SymMatrix, m: &SymMatrix, deflate: &[Vec<f64>], shift: Option<f64>, tol: f64) -> bool {
    let n = k.nrows();
    k.ncols() == n
        && m.nrows() == n
        && m.ncols() == n
        && deflate.iter().all(|d| d.len() == n && d.iter().all(|x| x.is_finite()))
        && k.val().iter().chain(m.val()).all(|x| x.is_finite())
        && shift.is_none_or(f64::is_finite)
        && tol.is_finite()
        && tol > 0.0
}

/// The deflation vectors M-orthonormalised (twice), those with no M-norm left dropped.
fn deflation_basis(m: &SymMatrix, deflate: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>, usize) {
    let n = m.nrows();
    let (mut q, mut mq) = (Vec::new(), Vec::new());
    let mut d = 0;
    for v in deflate {
        let mut x = v.clone();
        for _ in 0..2 {
            let h = gram(&mq, d, &x, 1, n);
            times(&q, d, &h, 1, &mut x, true);
        }
        let mut mx = vec![0.0; n];
        mul(m, &x, 1, &mut mx);
        let norm2: f64 = x.iter().zip(&mx).map(|(a, b)| a * b).sum();
        let scale: f64 = v.iter().map(|a| a * a).sum::<f64>();
        if norm2 > 1e-24 * scale && norm2.is_finite() {
            let s = 1.0 / norm2.sqrt();
            q.extend(x.iter().map(|e| e * s));
            mq.extend(mx.iter().map(|e| e * s));
            d += 1;
        }
    }
    (q, mq, d)
}

/// The `count` lowest eigenpairs of K x = λ M x (K symmetric positive semi-definite, M
/// symmetric positive definite or semi-definite with K − σM definite), ascending, with
/// M-orthonormal vectors, by shift-invert block Lanczos (see [`super`]).
///
/// - `deflate`: vectors the result is M-orthogonal to (e.g. the rigid-body modes of a free
///   structure); they are projected out of the start block and of every Lanczos vector.
/// - `shift`: σ below the lowest wanted eigenvalue (K − σM positive definite), or `None`: 0
///   when K factors, otherwise a negative shift (see `factor`); the rigid modes of a free
///   structure, when not deflated, are then returned as eigenvalues ≈ 0.
/// - `tol`: every returned pair has relative residual ‖Kx − λMx‖ / max(‖Kx‖, |σ|‖Mx‖) < tol
///   (the second term: rigid modes, whose Kx is round-off; for an eigenvalue ≈ 0, |λ| ≤
///   10⁻³|σ|, the lowest non-zero eigenvalue returned stands for |σ| when larger), checked
///   on K and M at the end — or
///   a residual below the round-off of evaluating it, γ·‖|K||x| + |λ||M||x|‖ with
///   γ = mε/(1 − mε), m the most entries in a row plus two (Higham, *Accuracy and Stability
///   of Numerical Algorithms*, 2002, §3.5): a fine beam mesh (λ_max/λ₁ ≈ 10¹⁴) cannot show a
///   smaller one in double precision. With σ < 0 the modes at λ ≈ 0 are known only to the
///   accuracy of the solves there, 100 ε λ̂/|σ| relative (see `factor`), and the Lanczos
///   residuals of those modes are asked no more.
///
/// `iterations` counts the block solves. Errors: `NotPositive` when K − σM cannot be
/// factored ([`ShiftedFactor::new`] names the degree of freedom); `NotConverged` when the
/// residuals are not met after the restarts allowed, and `NotConverged { iterations: 0 }`
/// for input that cannot be used: K and M of different or non-square shapes, deflation
/// vectors of another length, non-finite entries, or `tol` not a positive number.
pub fn lowest_sparse(
    k: &SymMatrix,
    m: &SymMatrix,
    count: usize,
    shift: Option<f64>,
    deflate: &[Vec<f64>],
    tol: f64,
) -> Result<Eigen, EigenError> {
    if !valid(k, m, deflate, shift, tol) {
        return Err(EigenError::NotConverged { iterations: 0 });
    }
    let n = k.nrows();
    let (q, mq, d) = deflation_basis(m, deflate);
    let count = count.min(n - d);
    if count == 0 {
        return Ok(Eigen { values: vec![], vectors: vec![], iterations: 0 });
    }
    let (factor, zero_floor) = factor(k, m, shift)?;
    let sigma = factor.shift;
    let pb = Problem { n, m, factor: &factor, q, mq, d };
    let block = BLOCK.min(count);
    // Room for the wanted pairs, a guard of as many again (their convergence rate is the
    // ratio of θ_count to the first unwanted θ), and the block being expanded.
    let cap = (2 * count + 2 * block).max(count + 4 * block).min(n - d);
    let keep_max = (count + (cap - count) / 2).min(cap.saturating_sub(block)).max(count.min(cap));
    let mut rng = Lcg(0x9E37_79B9_7F4A_7C15);
    let mut b = Basis { n, v: Vec::new(), mv: Vec::new(), z: Vec::new(), len: 0, expanded: 0 };
    let start = pb.op(&pb.m_times(&rng.block(n * block), block), block);
    let mut solves = 1;
    b.append(&pb, start, block, &mut rng);
    let mut tol_inner = tol;
    let (mut probed, mut probes): (Option<Vec<usize>>, usize) = (None, 0);
    for _ in 0..MAX_RESTARTS {
        // Expand the last block until the basis holds `cap` vectors (or no new direction).
        while b.len > b.expanded {
            let (e, len) = (b.expanded, b.len);
            let w = pb.op(&b.mv[n * e..n * len], len - e);
            solves += 1;
            b.z.extend_from_slice(&w);
            b.expanded = len;
            b.append(&pb, w, len - e, &mut rng);
            if b.len >= cap {
                break;
            }
        }
        let ritz = rayleigh_ritz(&b);
        let e = b.expanded;
        // Modes at λ ≈ 0 (|λ| ≤ 10⁻³|σ|) converge only to the accuracy OP has there.
        let tol_of = |theta: f64| if (sigma + 1.0 / theta).abs() <= 1e-3 * sigma.abs() { tol_inner.max(zero_floor) } else { tol_inner };
        let ready = e >= count && (0..count).all(|i| ritz.theta[i] > 0.0 && ritz.estimate[i] <= tol_of(ritz.theta[i]) * ritz.theta[i]);
        if ready {
            // A block Krylov space holds at most `block` copies of an eigenvalue (in exact
            // arithmetic): when a cluster of the wanted values is that large, a fresh random
            // block probes for more copies (6 rigid modes of a free body, say), until the
            // clusters stop growing.
            let clusters = clusters(&ritz.theta[..count]);
            if clusters.iter().any(|&c| c >= block) && probed.as_ref() != Some(&clusters) && probes < 4 {
                probed = Some(clusters);
                probes += 1;
                let r = rng.block(n * block);
                let fresh = pb.op(&pb.m_times(&r, block), block);
                solves += 1;
                b.append(&pb, fresh, block, &mut rng);
                continue;
            }
            match finish(k, &pb, &b, &ritz, count, tol) {
                Some(mut eig) => {
                    eig.iterations = solves;
                    return Ok(eig);
                }
                // The Lanczos residuals measure OP's; K's may need a tighter one.
                None if tol_inner > 1e-15 => tol_inner *= 0.1,
                None => break,
            }
        }
        if b.len == b.expanded && b.len == n - d {
            // The whole space is spanned: the Ritz pairs are exact, so the check failed on
            // round-off alone.
            break;
        }
        restart(&mut b, &ritz, keep_max.min(e));
    }
    Err(EigenError::NotConverged { iterations: solves })
}

/// Sizes of the clusters of (descending) Ritz values: neighbours within 1e-6 relative.
fn clusters(theta: &[f64]) -> Vec<usize> {
    let mut sizes = Vec::new();
    let mut run = 0;
    for (i, &t) in theta.iter().enumerate() {
        if i > 0 && (theta[i - 1] - t).abs() <= 1e-6 * t.abs() {
            run += 1;
        } else {
            if run > 0 {
                sizes.push(run);
            }
            run = 1;
        }
    }
    if run > 0 {
        sizes.push(run);
    }
    sizes
}

/// The pairs from the wanted Ritz vectors after one more application of OP (Y = Z s, which
/// removes the components OP damps), with the Rayleigh–Ritz of (K − σM, M) on span Y:
/// Yᵀ(K − σM)Y = sᵀ Vᵀ M Z s = diag θ and Yᵀ M Y, so Y c with diag(θ) c = μ (YᵀMY) c, λ = σ + μ.
/// `None` when a pair misses the residual test of [`lowest_sparse`].
fn finish(k: &SymMatrix, pb: &Problem, b: &Basis, ritz: &Ritz, count: usize, tol: f64) -> Option<Eigen> {
    let (n, e) = (b.n, b.expanded);
    let mut y = vec![0.0; n * count];
    times(&b.z[..n * e], e, &ritz.s[..e * count], count, &mut y, false);
    let my = pb.m_times(&y, count);
    let g = gram(&y, count, &my, count, n);
    // Gy c = ν diag(θ) c with ν = 1/μ; c = D⁻¹u, D = diag(√θ): D⁻¹ Gy D⁻¹ u = ν u.
    let dinv: Vec<f64> = ritz.theta[..count].iter().map(|t| 1.0 / t.sqrt()).collect();
    let h = DMatrix::from_fn(count, count, |i, j| 0.5 * dinv[i] * dinv[j] * (g[j * count + i] + g[i * count + j]));
    let eig = h.symmetric_eigen();
    let mut order: Vec<usize> = (0..count).collect();
    order.sort_by(|&a, &c| eig.eigenvalues[c].total_cmp(&eig.eigenvalues[a]));
    let mut c = vec![0.0; count * count];
    let mut values = Vec::with_capacity(count);
    for (col, &o) in order.iter().enumerate() {
        let nu = eig.eigenvalues[o];
        if !(nu > 0.0 && nu.is_finite()) {
            return None;
        }
        for r in 0..count {
            c[col * count + r] = dinv[r] * eig.eigenvectors[(r, o)] / nu.sqrt();
        }
        values.push(pb.factor.shift + 1.0 / nu);
    }
    let mut x = vec![0.0; n * count];
    times(&y, count, &c, count, &mut x, false);
    let mut mx = vec![0.0; n * count];
    times(&my, count, &c, count, &mut mx, false);
    let mut kx = vec![0.0; n * count];
    mul(k, &x, count, &mut kx);
    let floor = RoundOff::new(k, pb.m);
    let sigma = pb.factor.shift.abs();
    // A zero eigenvalue (a rigid mode found with σ < 0) has no scale of its own: its residual
    // is measured on the scale of the lowest non-zero eigenvalue returned (or of σ).
    let zero = |l: f64| l.abs() <= 1e-3 * sigma;
    let reference = values.iter().copied().filter(|&l| !zero(l)).fold(f64::INFINITY, f64::min);
    let reference = if reference.is_finite() { reference.max(sigma) } else { sigma };
    for (i, &lambda) in values.iter().enumerate() {
        let cols = i * n..(i + 1) * n;
        let (xi, kxi, mxi) = (&x[cols.clone()], &kx[cols.clone()], &mx[cols]);
        let r = norm(kxi.iter().zip(mxi).map(|(a, b)| a - lambda * b));
        let weight = if zero(lambda) { reference } else { sigma };
        let scale = norm(kxi.iter().copied()).max(weight * norm(mxi.iter().copied()));
        if !(r < tol * scale || r <= floor.of(k, pb.m, xi, lambda)) {
            return None;
        }
    }
    let vectors = x.chunks(n).map(<[f64]>::to_vec).collect();
    Some(Eigen { values, vectors, iterations: 0 })
}

fn norm(v: impl Iterator<Item = f64>) -> f64 {
    v.map(|x| x * x).sum::<f64>().sqrt()
}

/// The round-off bound of a computed residual Kx − λMx: γ‖|K||x| + |λ||M||x|‖.
struct RoundOff {
    gamma: f64,
}

impl RoundOff {
    fn new(k: &SymMatrix, m: &SymMatrix) -> RoundOff {
        // Rows = columns (symmetric): the longest column is the longest row.
        let longest = |a: &SymMatrix| (0..a.ncols()).map(|j| a.row_idx_of_col_raw(j).len()).max().unwrap_or(0);
        let len = (longest(k) + longest(m) + 2) as f64;
        let u = len * f64::EPSILON;
        RoundOff { gamma: u / (1.0 - u).max(f64::EPSILON) }
    }

    fn of(&self, k: &SymMatrix, m: &SymMatrix, x: &[f64], lambda: f64) -> f64 {
        let n = x.len();
        let mut acc = vec![0.0; n];
        for (a, scale) in [(k, 1.0), (m, lambda.abs())] {
            for (j, &xj) in x.iter().enumerate() {
                let xj = xj.abs() * scale;
                for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                    acc[i] += v.abs() * xj;
                }
            }
        }
        self.gamma * norm(acc.into_iter())
    }
}
