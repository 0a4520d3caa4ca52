//! The lowest eigenpairs of K x = λ M x for sparse symmetric K, M (M positive definite, K
//! positive semi-definite after deflation): shift-invert subspace iteration with Rayleigh–Ritz
//! (Bathe, *Finite Element Procedures*, 2014, §11.6).
//!
//! Why this method: the lowest modes of a fine beam mesh are far below λ_max (10¹⁴ λ₁ at 1000
//! elements), so a dense solver that factors M loses them to round-off (ε·λ_max); factoring
//! K − σM instead makes them the dominant ones. A block of vectors (rather than single-vector
//! Lanczos) finds repeated eigenvalues — every bending frequency of a beam with equal
//! stiffness in both planes is double. The factorisation is the skyline Cholesky of
//! [`super::skyline`]; the Rayleigh–Ritz problems are small and dense (nalgebra).

use super::skyline::Skyline;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use nalgebra::DMatrix;

/// Eigenpairs in ascending order.
#[derive(Clone, Debug)]
pub struct Eigen {
    /// λ = ω² \[rad²/s²\].
    pub values: Vec<f64>,
    /// M-orthonormal eigenvectors (xᵀ M x = 1).
    pub vectors: Vec<Vec<f64>>,
    /// Subspace iterations used.
    pub iterations: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum EigenError {
    /// K − σM is not positive definite: the structure is not held (a mechanism), or the shift
    /// is not below the spectrum.
    NotPositive,
    /// The subspace iteration did not converge.
    NotConverged { iterations: usize },
}

/// M-weighted dot product with `mx` = M x precomputed.
fn dotv(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// p × p product Aᵀ B of row-major n × p blocks (row-major result). A row-major n × p block
/// is a column-major p × n matrix, so this is A_cm B_cmᵀ on faer's vectorised kernel.
fn gram(a: &[f64], b: &[f64], p: usize) -> Vec<f64> {
    let n = a.len() / p;
    let am = MatRef::from_column_major_slice(a, p, n);
    let bm = MatRef::from_column_major_slice(b, p, n);
    let mut g = vec![0.0; p * p];
    let gm = MatMut::from_column_major_slice_mut(&mut g, p, p);
    matmul(gm, Accum::Replace, am, bm.transpose(), 1.0, Par::Seq);
    // Column-major p × p of A_cm B_cmᵀ is the transpose of the row-major Aᵀ B: symmetric use
    // only (callers symmetrise), but keep the layout right anyway.
    let mut out = vec![0.0; p * p];
    for r in 0..p {
        for c in 0..p {
            out[r * p + c] = g[c * p + r];
        }
    }
    out
}

/// Y Z for a row-major n × p block and a p × q row-major matrix, into `out` (n × q row-major):
/// out_cm (q × n) = Zᵀ (q × p) · Y_cm (p × n).
fn times(y: &[f64], p: usize, z: &[f64], q: usize, out: &mut [f64]) {
    let n = y.len() / p;
    let ym = MatRef::from_column_major_slice(y, p, n);
    // Row-major p × q Z is column-major q × p, i.e. Zᵀ.
    let zt = MatRef::from_column_major_slice(z, q, p);
    let om = MatMut::from_column_major_slice_mut(out, q, n);
    matmul(om, Accum::Replace, zt, ym, 1.0, Par::Seq);
}

/// The `count` lowest eigenpairs of K x = λ M x on the M-orthogonal complement of `deflate`
/// (e.g. the rigid-body modes of a free structure), with shift σ (K − σM must be positive
/// definite on the whole space). Relative convergence of the eigenvalues to `tol`.
pub fn lowest(k: &Skyline, m: &Skyline, count: usize, shift: f64, deflate: &[Vec<f64>], tol: f64) -> Result<Eigen, EigenError> {
    let n = k.n;
    let avail = n.saturating_sub(deflate.len());
    let count = count.min(avail);
    if count == 0 {
        return Ok(Eigen { values: vec![], vectors: vec![], iterations: 0 });
    }
    let p = avail.min((2 * count).max(count + 8));
    let factor = k.shifted(shift, m).cholesky().ok_or(EigenError::NotPositive)?;
    // M-orthonormal deflation basis, as (d, M d) pairs.
    let mut defl: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    let mut mv = vec![0.0; n];
    for d in deflate {
        let mut v = d.clone();
        for _ in 0..2 {
            for (q, mq) in &defl {
                let c = dotv(&v, mq);
                v.iter_mut().zip(q).for_each(|(x, y)| *x -= c * y);
            }
        }
        m.mul_block(&v, 1, &mut mv);
        let nrm = dotv(&v, &mv).sqrt();
        if nrm > 0.0 {
            v.iter_mut().for_each(|x| *x /= nrm);
            mv.iter_mut().for_each(|x| *x /= nrm);
            defl.push((v, mv.clone()));
        }
    }
    // Start block: deterministic pseudo-random vectors (a fixed linear congruential sequence,
    // so that results are reproducible run to run).
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut x: Vec<f64> = (0..n * p)
        .map(|_| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
        .collect();
    let mut mx = vec![0.0; n * p];
    m.mul_block(&x, p, &mut mx);
    let mut y = vec![0.0; n * p];
    let mut my = vec![0.0; n * p];
    let mut prev: Vec<f64> = vec![f64::INFINITY; p];
    let mut prev_delta: Vec<f64> = vec![f64::INFINITY; p];
    let max_iterations = 400;
    for it in 1..=max_iterations {
        // Y = A⁻¹ M X, deflated.
        y.copy_from_slice(&mx);
        factor.solve_block(&mut y, p);
        for (q, mq) in &defl {
            for c in 0..p {
                let s: f64 = (0..n).map(|i| y[i * p + c] * mq[i]).sum();
                for i in 0..n {
                    y[i * p + c] -= s * q[i];
                }
            }
        }
        // Rayleigh–Ritz on span(Y): Yᵀ A Y = Yᵀ M X (A d = −σ M d for the deflated null
        // vectors d, which are M-orthogonal to Y), and Yᵀ M Y.
        m.mul_block(&y, p, &mut my);
        let ka = gram(&y, &mx, p);
        let ma = gram(&y, &my, p);
        let ka = DMatrix::from_fn(p, p, |i, j| 0.5 * (ka[i * p + j] + ka[j * p + i]));
        let ma = DMatrix::from_fn(p, p, |i, j| 0.5 * (ma[i * p + j] + ma[j * p + i]));
        // Scale to unit diagonal for conditioning (the columns of Y differ by λ_p/λ_1).
        let d: Vec<f64> = (0..p).map(|i| 1.0 / ma[(i, i)].sqrt()).collect();
        let ka = DMatrix::from_fn(p, p, |i, j| d[i] * ka[(i, j)] * d[j]);
        let ma = DMatrix::from_fn(p, p, |i, j| d[i] * ma[(i, j)] * d[j]);
        let (z, values) = match ritz(&ka, &ma, count) {
            Some(r) => r,
            None => return Err(EigenError::NotConverged { iterations: it }),
        };
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        // Ritz vectors X = Y D Z (M-orthonormal), ascending; M X = (M Y) D Z.
        let zr: Vec<f64> = (0..p * p).map(|e| d[e / p] * z[(e / p, order[e % p])]).collect();
        times(&y, p, &zr, p, &mut x);
        times(&my, p, &zr, p, &mut mx);
        let mu: Vec<f64> = order.iter().map(|&o| values[o]).collect();
        // Error estimate: the change δ_k times the observed contraction δ_k/δ_{k−1} (the
        // iteration converges geometrically, so what is left after this step is about that).
        let delta: Vec<f64> = (0..p).map(|i| (mu[i] - prev[i]).abs()).collect();
        let converged =
            it > 2 && (0..count).all(|i| delta[i] * (delta[i] / prev_delta[i]).min(1.0) <= tol * mu[i].abs().max(f64::MIN_POSITIVE));
        prev = mu;
        prev_delta = delta;
        if converged {
            let values = prev[..count].iter().map(|&v| v + shift).collect();
            let vectors = (0..count).map(|c| (0..n).map(|i| x[i * p + c]).collect()).collect();
            return Ok(Eigen { values, vectors, iterations: it });
        }
    }
    Err(EigenError::NotConverged { iterations: max_iterations })
}

/// The Rayleigh–Ritz step on a block: the coefficients Z (p × p, columns M-orthonormal over
/// the block) and the Ritz values of the projected pencil (ka, ma), p × p each, ma scaled to
/// a unit diagonal.
///
/// Through the Cholesky factor of ma when it has one (Z = L⁻ᵀ W). When it has none — the
/// block holds directions of no mass: a subspace as large as the whole space, or a mesh with
/// massless degrees of freedom, where K⁻¹M has a null space — the directions whose M-norm
/// vanishes (ma's eigenvalues below 1e-12 of the largest) are left out: Z = V Λ^(−½) W on
/// ma's remaining eigenvectors V, and the columns past that rank repeat the first one with
/// the Ritz value +∞, so that they sort last and the next block spans the same subspace.
/// `None` when fewer than `count` directions have mass.
fn ritz(ka: &DMatrix<f64>, ma: &DMatrix<f64>, count: usize) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let p = ka.nrows();
    if let Some(chol) = ma.clone().cholesky() {
        let linv = chol.l().try_inverse()?;
        let c = &linv * ka * linv.transpose();
        let eig = ((&c + c.transpose()) * 0.5).symmetric_eigen();
        return Some((linv.transpose() * &eig.eigenvectors, eig.eigenvalues.iter().copied().collect()));
    }
    let me = ma.clone().symmetric_eigen();
    let largest = me.eigenvalues.iter().fold(0.0f64, |a, &b| a.max(b));
    let kept: Vec<usize> = (0..p).filter(|&i| me.eigenvalues[i] > 1e-12 * largest).collect();
    if kept.len() < count.max(1) {
        return None;
    }
    let t = DMatrix::from_fn(p, kept.len(), |i, j| me.eigenvectors[(i, kept[j])] / me.eigenvalues[kept[j]].sqrt());
    let c = t.transpose() * ka * &t;
    let eig = ((&c + c.transpose()) * 0.5).symmetric_eigen();
    let zk = &t * &eig.eigenvectors;
    let mut z = DMatrix::<f64>::zeros(p, p);
    for j in 0..p {
        z.set_column(j, &zk.column(if j < kept.len() { j } else { 0 }));
    }
    let values = (0..p).map(|j| if j < kept.len() { eig.eigenvalues[j] } else { f64::INFINITY }).collect();
    Some((z, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K = diag(1, 4, 9, 16), M = diag(1, 1, 1, 0): the pencil's finite eigenvalues are 1, 4
    /// and 9 (the massless fourth degree of freedom has none). Asked for 2 modes the block is
    /// as large as the space (4), and K⁻¹M has a null space: the Rayleigh–Ritz step leaves the
    /// massless direction out and returns 1 and 4 to round-off.
    #[test]
    fn a_block_as_large_as_a_space_with_a_massless_dof_gives_the_finite_modes() {
        let k = Skyline::from_triplets(4, &[(0, 0, 1.0), (1, 1, 4.0), (2, 2, 9.0), (3, 3, 16.0)]);
        let m = Skyline::from_triplets(4, &[(0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0), (3, 3, 0.0)]);
        let e = lowest(&k, &m, 2, 0.0, &[], 1e-12).unwrap_or_else(|e| panic!("{e:?}"));
        assert_eq!(e.values.len(), 2);
        assert!((e.values[0] - 1.0).abs() < 1e-12 && (e.values[1] - 4.0).abs() < 1e-12, "{:?}", e.values);
        // The vectors are M-normalised: unit entries on the first two degrees of freedom.
        assert!((e.vectors[0][0].abs() - 1.0).abs() < 1e-9 && (e.vectors[1][1].abs() - 1.0).abs() < 1e-9, "{:?}", e.vectors);
    }
}
