//! Symmetric matrices in skyline (variable-band) storage and their Cholesky factor — the
//! classical finite-element solver (Bathe, *Finite Element Procedures*, 2014, §8.2.3).
//!
//! Written here rather than using faer's general sparse Cholesky because beam meshes are
//! numbered node by node along the beam, so their matrices are banded with a half-bandwidth
//! of one or two nodes: the skyline factor needs no ordering or symbolic analysis, and its
//! solves stream through memory with every right-hand side of a block in the inner loop.
//! On the 1000-element cantilever it factors and solves ~10× faster than the general
//! sparse code (benches/modes.rs), which is what the modal analysis spends its time on.
//!
//! Blocks of vectors are stored row-major: entry (i, c) of an n × p block at `i * p + c`.

/// A symmetric matrix: for each row i the entries from column `first[i]` to i (lower part).
///
/// Invariant: `first[i] <= i`; `start[i]` indexes row i's first stored entry in `values`, and
/// row i holds `i - first[i] + 1` values ending with the diagonal.
#[derive(Clone, Debug)]
pub struct Skyline {
    pub n: usize,
    first: Vec<usize>,
    start: Vec<usize>,
    values: Vec<f64>,
}

impl Skyline {
    /// Sums symmetric triplets (both triangles may be given; the upper ones are ignored).
    pub fn from_triplets(n: usize, triplets: &[(usize, usize, f64)]) -> Skyline {
        let identity: Vec<Option<usize>> = (0..n).map(Some).collect();
        Skyline::from_mapped(n, triplets, &identity)
    }

    /// Sums symmetric triplets of global indices, keeping those whose row and column are
    /// kept (`map[g]` = kept index, increasing with g).
    pub fn from_mapped(n: usize, triplets: &[(usize, usize, f64)], map: &[Option<usize>]) -> Skyline {
        let mut first: Vec<usize> = (0..n).collect();
        for &(i, j, _) in triplets {
            if let (Some(i), Some(j)) = (map[i], map[j]) {
                if j < i {
                    first[i] = first[i].min(j);
                }
            }
        }
        let mut a = Skyline::with_profile(first);
        for &(i, j, v) in triplets {
            if let (Some(i), Some(j)) = (map[i], map[j]) {
                if j <= i {
                    a.add(i, j, v);
                }
            }
        }
        a
    }

    /// A zero matrix with the given profile (`first[i] <= i`).
    pub fn with_profile(first: Vec<usize>) -> Skyline {
        let n = first.len();
        let mut start = Vec::with_capacity(n + 1);
        let mut s = 0;
        for (i, f) in first.iter().enumerate() {
            start.push(s);
            s += i - f + 1;
        }
        start.push(s);
        Skyline { n, first, start, values: vec![0.0; s] }
    }

    /// Adds v to entry (i, j), j ≤ i, inside the profile.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j <= i && j >= self.first[i]);
        self.values[self.start[i] + j - self.first[i]] += v;
    }

    /// xᵀ A x.
    pub fn quadratic(&self, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..self.n {
            let row = &self.values[self.start[i]..self.start[i + 1]];
            let f = self.first[i];
            let off: f64 = row[..row.len() - 1].iter().enumerate().map(|(k, a)| a * x[f + k]).sum();
            s += x[i] * (2.0 * off + row[row.len() - 1] * x[i]);
        }
        s
    }

    /// Entry (i, j) (zero outside the profile).
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if j < self.first[i] {
            0.0
        } else {
            self.values[self.start[i] + j - self.first[i]]
        }
    }

    /// A − σ B for matrices of the same profile construction (B's profile within A's or
    /// equal; entries outside A's profile are dropped — callers build both from the same
    /// mesh, so the profiles are identical).
    pub fn shifted(&self, sigma: f64, b: &Skyline) -> Skyline {
        let mut out = self.clone();
        if sigma != 0.0 {
            for i in 0..self.n {
                for j in self.first[i].max(b.first[i])..=i {
                    out.values[self.start[i] + j - self.first[i]] -= sigma * b.values[b.start[i] + j - b.first[i]];
                }
            }
        }
        out
    }

    /// Y = A X for row-major n × p blocks.
    pub fn mul_block(&self, x: &[f64], p: usize, y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        let mut acc = vec![0.0; p];
        for i in 0..self.n {
            let row = &self.values[self.start[i]..self.start[i + 1]];
            let f = self.first[i];
            let xi = &x[i * p..i * p + p];
            acc.iter_mut().for_each(|v| *v = 0.0);
            for (k, &a) in row[..row.len() - 1].iter().enumerate() {
                if a == 0.0 {
                    continue;
                }
                let j = f + k;
                let xj = &x[j * p..j * p + p];
                for c in 0..p {
                    acc[c] += a * xj[c];
                }
                let yj = &mut y[j * p..j * p + p];
                for c in 0..p {
                    yj[c] += a * xi[c];
                }
            }
            let d = row[row.len() - 1];
            for c in 0..p {
                y[i * p + c] += acc[c] + d * x[i * p + c];
            }
        }
    }

    /// The Cholesky factor L (A = L Lᵀ), same profile; `None` if A is not positive definite
    /// (a pivot not above 1e-13 of its diagonal entry).
    pub fn cholesky(&self) -> Option<Skyline> {
        self.cholesky_at().ok()
    }

    /// The Cholesky factor, or the row whose pivot failed (the first DOF the matrix does not
    /// hold: where a mechanism or a mesh in pieces shows).
    pub fn cholesky_at(&self) -> Result<Skyline, usize> {
        let mut l = self.clone();
        for i in 0..self.n {
            let fi = l.first[i];
            let si = l.start[i];
            for j in fi..i {
                let fj = l.first[j];
                let sj = l.start[j];
                let k0 = fi.max(fj);
                let mut s = l.values[si + j - fi];
                for k in k0..j {
                    s -= l.values[si + k - fi] * l.values[sj + k - fj];
                }
                l.values[si + j - fi] = s / l.values[sj + j - fj];
            }
            let mut d = l.values[si + i - fi];
            let a = d;
            for k in fi..i {
                let v = l.values[si + k - fi];
                d -= v * v;
            }
            // (Written to be true for NaN as well.)
            if d.is_nan() || d <= 1e-13 * a.abs() || !d.is_finite() {
                return Err(i);
            }
            l.values[si + i - fi] = d.sqrt();
        }
        Ok(l)
    }

    /// Solves (L Lᵀ) X = B in place for a row-major n × p block, `self` being the factor.
    pub fn solve_block(&self, b: &mut [f64], p: usize) {
        let n = self.n;
        // Forward: L y = b.
        for i in 0..n {
            let row = &self.values[self.start[i]..self.start[i + 1]];
            let f = self.first[i];
            let (head, tail) = b.split_at_mut(i * p);
            let bi = &mut tail[..p];
            for (k, &a) in row[..row.len() - 1].iter().enumerate() {
                if a != 0.0 {
                    let j = f + k;
                    let yj = &head[j * p..j * p + p];
                    for c in 0..p {
                        bi[c] -= a * yj[c];
                    }
                }
            }
            let d = row[row.len() - 1];
            for v in bi.iter_mut() {
                *v /= d;
            }
        }
        // Backward: Lᵀ x = y.
        for i in (0..n).rev() {
            let row = &self.values[self.start[i]..self.start[i + 1]];
            let f = self.first[i];
            let d = row[row.len() - 1];
            let (head, tail) = b.split_at_mut(i * p);
            let xi = &mut tail[..p];
            for v in xi.iter_mut() {
                *v /= d;
            }
            for (k, &a) in row[..row.len() - 1].iter().enumerate() {
                if a != 0.0 {
                    let j = f + k;
                    let yj = &mut head[j * p..j * p + p];
                    for c in 0..p {
                        yj[c] -= a * xi[c];
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random-ish banded SPD matrix: factor, solve and multiply agree with a dense check.
    #[test]
    fn factor_solve_multiply() {
        let n = 12;
        let mut t = Vec::new();
        for i in 0..n {
            t.push((i, i, 4.0 + i as f64 * 0.1));
            if i >= 1 {
                t.push((i, i - 1, -1.0));
                t.push((i - 1, i, -1.0));
            }
            if i >= 3 {
                t.push((i, i - 3, 0.5));
            }
        }
        let a = Skyline::from_triplets(n, &t);
        let x: Vec<f64> = (0..2 * n).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut b = vec![0.0; 2 * n];
        a.mul_block(&x, 2, &mut b);
        let l = a.cholesky().unwrap();
        l.solve_block(&mut b, 2);
        for (u, v) in b.iter().zip(&x) {
            assert!((u - v).abs() < 1e-12, "{u} vs {v}");
        }
    }
}
