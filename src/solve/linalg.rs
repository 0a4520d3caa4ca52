//! Dense Cholesky factorisation of a packed symmetric matrix, in place, without allocation.
//!
//! The mass matrices of tree mechanisms are small (n ≤ a few dozen) and factored at every
//! stage of every step; faer's general routines pay a dispatch and workspace cost that
//! dominates at these sizes, so this one loop nest is written out here. Storage: lower
//! triangle row by row, entry (i, j), j ≤ i, at i(i+1)/2 + j.

/// Factors A = L Lᵀ in place. On failure returns the pivot at which A stopped being
/// (numerically) positive definite.
pub fn cholesky_packed(a: &mut [f64], n: usize) -> Result<(), usize> {
    for j in 0..n {
        let rj = j * (j + 1) / 2;
        let diag = a[rj + j];
        let mut s = diag;
        for k in 0..j {
            s -= a[rj + k] * a[rj + k];
        }
        // All digits of the pivot lost: the matrix is singular to working precision.
        if s.is_nan() || s <= 1e-14 * diag.abs() || s.is_infinite() {
            return Err(j);
        }
        let l = s.sqrt();
        a[rj + j] = l;
        for i in j + 1..n {
            let ri = i * (i + 1) / 2;
            let mut s = a[ri + j];
            for k in 0..j {
                s -= a[ri + k] * a[rj + k];
            }
            a[ri + j] = s / l;
        }
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place (b becomes x), with L from [`cholesky_packed`].
pub fn cholesky_solve_packed(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let ri = i * (i + 1) / 2;
        let mut s = b[i];
        for k in 0..i {
            s -= l[ri + k] * b[k];
        }
        b[i] = s / l[ri + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * (k + 1) / 2 + i] * b[k];
        }
        b[i] = s / l[i * (i + 1) / 2 + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_spd_system() {
        // A = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]]
        let full = [[4.0, 2.0, 0.4], [2.0, 5.0, 1.0], [0.4, 1.0, 3.0]];
        let mut a = vec![4.0, 2.0, 5.0, 0.4, 1.0, 3.0];
        cholesky_packed(&mut a, 3).unwrap();
        let mut b = vec![1.0, -2.0, 0.5];
        let b0 = b.clone();
        cholesky_solve_packed(&a, 3, &mut b);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| full[i][j] * b[j]).sum();
            assert!((r - b0[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn reports_singular_pivot() {
        let mut a = vec![1.0, 1.0, 1.0];
        assert_eq!(cholesky_packed(&mut a, 2), Err(1));
    }
}
