//! The lowest eigenpairs of K x = λ M x for general sparse symmetric K, M (any node
//! numbering: imported decks, shells, frames), by shift-invert block Lanczos with thick
//! restart and full M-reorthogonalisation on one sparse Cholesky factorisation of K − σM.
//!
//! Why this method, next to the skyline subspace iteration of [`super::eigen`]: a general
//! mesh has no useful band, so the factorisation is faer's supernodal Cholesky with its
//! approximate-minimum-degree ordering; each solve with that factor streams the whole factor
//! through memory, so the solver asks for as few of them as it can — a Krylov space (every
//! solve adds new directions) rather than a subspace iteration (every solve refines the same
//! ones), and a block of vectors per solve so that one pass over the factor serves several
//! right-hand sides and repeated or close eigenvalues are found together.
//!
//! The method:
//! - the operator is OP = (K − σM)⁻¹ M, self-adjoint in the M inner product, with eigenvalues
//!   θ = 1/(λ − σ): the wanted λ nearest σ are the largest θ (Ericsson & Ruhe, *The spectral
//!   transformation Lanczos method*, Math. Comp. 35 (1980) 1251–1268);
//! - block Krylov expansion, every new block M-orthogonalised twice against the whole basis
//!   ("twice is enough": Giraud, Langou & Rozložník, Comput. Math. Appl. 50 (2005) 1069) and
//!   against the deflation vectors; the start block is OP applied to random vectors, so that
//!   the basis lies in the range of OP even for a singular M (Nour-Omid, Parlett, Ericsson &
//!   Jensen, *How to implement the spectral transformation*, Math. Comp. 48 (1987) 663–673);
//! - Rayleigh–Ritz on T = Vᵀ M (OP V) with OP V kept, and thick restart from the best Ritz
//!   vectors and the last block (Wu & Simon, *Thick-restart Lanczos method for large symmetric
//!   eigenvalue problems*, SIAM J. Matrix Anal. Appl. 22 (2000) 602–616);
//! - the returned vectors are the Ritz vectors after one more application of OP (which the
//!   kept OP V already holds), with a final Rayleigh–Ritz of the pencil (K − σM, M) on their
//!   span: Yᵀ(K − σM)Y = (OP-free) Ritz values and Yᵀ M Y, so no product with K enters the
//!   eigenvalues (a fine beam mesh's K x loses digits to cancellation, see
//!   [`super::beam::strain_energy`]);
//! - every returned pair is then checked against K and M themselves (see [`lowest_sparse`]).

use super::eigen::{Eigen, EigenError};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltError;
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat, Triplet};
use faer::{Accum, Conj, MatMut, MatRef, Par, Side};

/// A symmetric sparse matrix, both triangles stored (compressed columns, rows sorted).
pub type SymMatrix = SparseColMat<usize, f64>;

/// Why triplets do not make a matrix.
#[derive(Clone, Debug, PartialEq)]
pub enum TripletError {
    /// Entry `entry` (0-based) has a row or column ≥ n.
    OutOfRange { entry: usize, row: usize, col: usize, n: usize },
    /// Entry `entry` is NaN or infinite.
    NotFinite { entry: usize, row: usize, col: usize },
    /// The matrix does not fit in memory (or its indices overflow).
    TooLarge,
}

/// The symmetric n × n matrix of triplets (row, column, value): the entries on and below the
/// diagonal (row ≥ column) are read and mirrored; entries above the diagonal are ignored, so
/// pass both triangles of a symmetric matrix (as [`super::Mesh::assemble`] gives them) or
/// the lower one. Repeated entries add up.
pub fn sym_from_triplets(n: usize, t: &[(usize, usize, f64)]) -> Result<SymMatrix, TripletError> {
    let mut both = Vec::new();
    both.try_reserve_exact(2 * t.len()).map_err(|_| TripletError::TooLarge)?;
    for (entry, &(row, col, val)) in t.iter().enumerate() {
        if row >= n || col >= n {
            return Err(TripletError::OutOfRange { entry, row, col, n });
        }
        if !val.is_finite() {
            return Err(TripletError::NotFinite { entry, row, col });
        }
        if row >= col {
            both.push(Triplet::new(row, col, val));
            if row != col {
                both.push(Triplet::new(col, row, val));
            }
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &both).map_err(|_| TripletError::TooLarge)
}

/// K − σM is not positive definite: the pivot of degree of freedom `dof` (an index of K) is
/// not positive, or at most 64 ε of its diagonal entry (singular to working precision).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotDefinite {
    pub dof: usize,
}

/// The lower triangle of K − σM (rows sorted in every column).
fn shifted_lower(k: SparseColMatRef<'_, usize, f64>, m: SparseColMatRef<'_, usize, f64>, shift: f64) -> SymMatrix {
    let n = k.ncols();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut rows = Vec::new();
    let mut vals = Vec::new();
    // Dense accumulator: position of row i in the current column, or usize::MAX.
    let mut at = vec![usize::MAX; n];
    col_ptr.push(0);
    for j in 0..n {
        let start = rows.len();
        let parts = [(k, 1.0), (m, -shift)];
        for (a, scale) in parts {
            if scale == 0.0 {
                continue;
            }
            for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                if i < j {
                    continue;
                }
                if at[i] == usize::MAX {
                    at[i] = rows.len();
                    rows.push(i);
                    vals.push(scale * v);
                } else {
                    vals[at[i]] += scale * v;
                }
            }
        }
        // Sort the column's rows (K's and M's patterns interleave).
        let mut col: Vec<(usize, f64)> = rows[start..].iter().copied().zip(vals[start..].iter().copied()).collect();
        col.sort_unstable_by_key(|e| e.0);
        for (p, (i, v)) in col.into_iter().enumerate() {
            at[i] = usize::MAX;
            rows[start + p] = i;
            vals[start + p] = v;
        }
        // A column may be empty (a DOF with neither stiffness nor mass): keep its diagonal so
        // that the factorisation meets it as a zero pivot.
        if rows.len() == start {
            rows.push(j);
            vals.push(0.0);
        }
        col_ptr.push(rows.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, rows);
    SparseColMat::new(symbolic, vals)
}

/// The Cholesky factor of K − σM (faer supernodal or simplicial, AMD ordering, one thread),
/// reused for every solve.
pub struct ShiftedFactor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    /// σ \[rad²/s²\].
    pub shift: f64,
    /// The smallest pivot relative to its diagonal entry, minⱼ L_jj² / (K − σM)_jj: how near
    /// the matrix is to singular (1 for a diagonal matrix; ~h³/L³ for a clamped beam of
    /// elements h).
    pub smallest_pivot: f64,
}

impl ShiftedFactor {
    /// Factors K − σM; `Err` names the first degree of freedom whose pivot is not positive
    /// (degree of freedom 0 also when K and M are not square of one size, σ is not finite or
    /// the factor does not fit in memory).
    pub fn new(k: &SymMatrix, m: &SymMatrix, shift: f64) -> Result<ShiftedFactor, NotDefinite> {
        let n = k.nrows();
        if k.ncols() != n || m.nrows() != n || m.ncols() != n || !shift.is_finite() {
            return Err(NotDefinite { dof: 0 });
        }
        let a = shifted_lower(k.as_ref(), m.as_ref(), shift);
        let symbolic = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, Default::default())
            .map_err(|_| NotDefinite { dof: 0 })?;
        let mut values = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut mem = MemBuffer::try_new(req).map_err(|_| NotDefinite { dof: 0 })?;
        let forward: Option<Vec<usize>> = symbolic.perm().map(|p| p.arrays().0.to_vec());
        let original = |p: usize| forward.as_ref().and_then(|f| f.get(p).copied()).unwrap_or(p);
        let result = symbolic.factorize_numeric_llt(
            &mut values,
            a.as_ref(),
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LltError::NonPositivePivot { index }) = result {
            // The simplicial factorisation reports the column plus one, the supernodal one
            // the column itself (faer 0.23).
            let column = match symbolic.raw() {
                SymbolicCholeskyRaw::Simplicial(_) => index.saturating_sub(1),
                SymbolicCholeskyRaw::Supernodal(_) => index,
            };
            return Err(NotDefinite { dof: original(column) });
        }
        let mut factor = ShiftedFactor { symbolic, values, shift, smallest_pivot: 1.0 };
        let (column, ratio) = factor.smallest_pivot(&a);
        factor.smallest_pivot = ratio;
        // A matrix singular in exact arithmetic factors with round-off pivots of either
        // sign: a positive one must not pass for a stiffness.
        if ratio <= 64.0 * f64::EPSILON {
            return Err(NotDefinite { dof: original(column) });
        }
        Ok(factor)
    }

    /// The (permuted) column of the smallest pivot d = L_jj² relative to the diagonal entry
    /// of K − σM, and that ratio (0 for an empty column).
    fn smallest_pivot(&self, a: &SymMatrix) -> (usize, f64) {
        let perm = self.symbolic.perm().map(|p| p.arrays().0.to_vec());
        let ratio = |j: usize, l: f64| {
            let c = perm.as_ref().map_or(j, |p| p[j]);
            let diag = a.row_idx_of_col_raw(c).iter().zip(a.val_of_col(c)).find(|(&i, _)| i == c).map_or(0.0, |(_, &v)| v);
            if diag > 0.0 {
                l * l / diag
            } else {
                0.0
            }
        };
        let mut worst = (0, f64::INFINITY);
        let mut see = |j: usize, l: f64| {
            let r = ratio(j, l);
            if r < worst.1 {
                worst = (j, r);
            }
        };
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let ptr = s.col_ptr();
                (0..s.ncols()).for_each(|j| see(j, self.values[ptr[j]]));
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let (begin, end) = (s.supernode_begin(), s.supernode_end());
                let (vptr, rptr) = (s.col_ptr_for_val(), s.col_ptr_for_row_idx());
                for sn in 0..s.n_supernodes() {
                    let (c0, c1) = (begin[sn], end[sn]);
                    let ncols = c1 - c0;
                    let nrows = ncols + (rptr[sn + 1] - rptr[sn]);
                    let vals = &self.values[vptr[sn]..vptr[sn + 1]];
                    (0..ncols).for_each(|c| see(c0 + c, vals[c * nrows + c]));
                }
            }
        }
        worst
    }

    /// Number of rows.
    pub fn n(&self) -> usize {
        self.symbolic.nrows()
    }

    /// Entries of the factor L (its memory: 8 bytes each).
    pub fn factor_entries(&self) -> usize {
        self.values.len()
    }

    /// Overwrites the n × p column-major block `b` with (K − σM)⁻¹ b.
    pub fn solve_block(&self, b: &mut [f64], p: usize) {
        let n = self.n();
        let req = self.symbolic.solve_in_place_scratch::<f64>(p, Par::Seq);
        let mut mem = MemBuffer::new(req);
        let rhs = MatMut::from_column_major_slice_mut(b, n, p);
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut mem));
    }
}

/// out (n × p, column-major) = A x.
fn mul(a: &SymMatrix, x: &[f64], p: usize, out: &mut [f64]) {
    let n = a.nrows();
    sparse_dense_matmul(
        MatMut::from_column_major_slice_mut(out, n, p),
        Accum::Replace,
        a.as_ref(),
        MatRef::from_column_major_slice(x, n, p),
        1.0,
        Par::Seq,
    );
}

/// Aᵀ B (p × q, column-major) for column-major n × p and n × q blocks.
fn gram(a: &[f64], p: usize, b: &[f64], q: usize, n: usize) -> Vec<f64> {
    let mut g = vec![0.0; p * q];
    if n == 0 || p == 0 || q == 0 {
        return g;
    }
    let am = MatRef::from_column_major_slice(a, n, p);
    let bm = MatRef::from_column_major_slice(b, n, q);
    matmul(MatMut::from_column_major_slice_mut(&mut g, p, q), Accum::Replace, am.transpose(), bm, 1.0, Par::Seq);
    g
}

/// out (n × q) = Y (n × p) · C (p × q), all column-major; `acc`: out −= Y C instead.
fn times(y: &[f64], p: usize, c: &[f64], q: usize, out: &mut [f64], subtract: bool) {
    let n = out.len() / q.max(1);
    if n == 0 || q == 0 {
        return;
    }
    let mut om = MatMut::from_column_major_slice_mut(out, n, q);
    if p == 0 {
        if !subtract {
            om.fill(0.0);
        }
        return;
    }
    let ym = MatRef::from_column_major_slice(y, n, p);
    let cm = MatRef::from_column_major_slice(c, p, q);
    if subtract {
        matmul(om, Accum::Add, ym, cm, -1.0, Par::Seq);
    } else {
        matmul(om, Accum::Replace, ym, cm, 1.0, Par::Seq);
    }
}

mod lanczos;
pub use lanczos::lowest_sparse;
