//! Small dense linear algebra on caller-owned buffers, for the per-step solves of constrained
//! and implicit integration (systems of a few to a few dozen unknowns).
//!
//! Written here rather than taken from faer or nalgebra because these run inside every
//! derivative evaluation and Newton iteration: they work in place on preallocated row-major
//! slices and never allocate, which the dynamic-size types of both crates do on creation.
//! System-size problems (FE models, eigenanalysis) use faer.

// Index loops over several arrays at once read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

/// In-place Cholesky factorisation A = L Lᵀ of the symmetric positive definite n × n row-major
/// `a` (lower triangle read; L written there). `Err(k)`: the pivot of row k is not positive
/// (not above `tol` times the largest diagonal entry).
pub fn cholesky(a: &mut [f64], n: usize, tol: f64) -> Result<(), usize> {
    let scale = (0..n).map(|i| a[i * n + i].abs()).fold(0.0, f64::max);
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= tol * scale {
            return Err(j);
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place (`l` from [`cholesky`]).
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// In-place LU factorisation with partial pivoting of the n × n row-major `a`; `perm[i]` is
/// the original row in position i. `Err(k)`: no usable pivot in column k (below `tol` times
/// the column's largest original entry).
pub fn lu(a: &mut [f64], n: usize, perm: &mut [usize], tol: f64) -> Result<(), usize> {
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    for k in 0..n {
        let (mut best, mut at) = (0.0, k);
        for i in k..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                at = i;
            }
        }
        let col_scale = (0..n).map(|i| a[i * n + k].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        if best.is_nan() || best <= tol * col_scale {
            return Err(k);
        }
        if at != k {
            for j in 0..n {
                a.swap(k * n + j, at * n + j);
            }
            perm.swap(k, at);
        }
        let d = a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] / d;
            a[i * n + k] = f;
            if f != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
            }
        }
    }
    Ok(())
}

/// Solves A x = b with the factors of [`lu`]; `x` receives the solution, `b` is read.
pub fn lu_solve(a: &[f64], n: usize, perm: &[usize], b: &[f64], x: &mut [f64]) {
    for i in 0..n {
        let mut s = b[perm[i]];
        for k in 0..i {
            s -= a[i * n + k] * x[k];
        }
        x[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= a[i * n + k] * x[k];
        }
        x[i] = s / a[i * n + i];
    }
}

/// Rank-revealing elimination of the rows of the m × n row-major `j`, in order: a row is
/// independent when what is left of it after removing its components along the earlier
/// independent rows (modified Gram–Schmidt, done twice for stability) is above `rtol` of its
/// own norm. Rows in order make the verdict explainable: a redundant row repeats the rows
/// before it. Returns the independence flag per row.
pub fn independent_rows(j: &[f64], m: usize, n: usize, rtol: f64) -> Vec<bool> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut keep = vec![false; m];
    for r in 0..m {
        let mut v = j[r * n..(r + 1) * n].to_vec();
        let norm0 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm0 == 0.0 {
            continue;
        }
        for _ in 0..2 {
            for b in &basis {
                let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > rtol * norm0 {
            v.iter_mut().for_each(|x| *x /= norm);
            basis.push(v);
            keep[r] = true;
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_spd_system() {
        // A = [[4, 2, 0], [2, 5, 1], [0, 1, 3]], x = [1, -2, 3] → b = A x.
        let a0 = [4.0, 2.0, 0.0, 2.0, 5.0, 1.0, 0.0, 1.0, 3.0];
        let x = [1.0, -2.0, 3.0];
        let mut b: Vec<f64> = (0..3).map(|i| (0..3).map(|k| a0[i * 3 + k] * x[k]).sum()).collect();
        let mut a = a0;
        cholesky(&mut a, 3, 1e-14).unwrap();
        cholesky_solve(&a, 3, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
        let mut s = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(cholesky(&mut s, 2, 1e-14), Err(1));
    }

    #[test]
    fn lu_solves_a_general_system_and_finds_singular_ones() {
        let a0 = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [2.0, -1.0, 0.5];
        let b: Vec<f64> = (0..3).map(|i| (0..3).map(|k| a0[i * 3 + k] * x[k]).sum()).collect();
        let mut a = a0;
        let mut perm = [0; 3];
        lu(&mut a, 3, &mut perm, 1e-14).unwrap();
        let mut out = [0.0; 3];
        lu_solve(&a, 3, &perm, &b, &mut out);
        for i in 0..3 {
            assert!((out[i] - x[i]).abs() < 1e-14);
        }
        let mut s = [1.0, 2.0, 2.0, 4.0];
        assert!(lu(&mut s, 2, &mut [0; 2], 1e-12).is_err());
    }

    #[test]
    fn dependent_rows_are_named_in_order() {
        // Row 2 = row 0 + row 1; row 3 is zero; row 4 is new.
        let j = [1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(independent_rows(&j, 5, 3, 1e-9), vec![true, true, false, false, true]);
    }
}
