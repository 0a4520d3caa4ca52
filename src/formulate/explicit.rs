//! The explicit ODE u̇ = M⁻¹ Q, solved on the DAG.
//!
//! M is factored by Cholesky as expressions, so the factorisation and the two triangular
//! solves become part of the tape: both back ends run them with the same operations, the
//! compiled code has them fully unrolled, and constant folding drops every structurally zero
//! entry. The speeds are factored in reverse order (children before parents): for a tree in
//! parent-first numbering this is the LᵀL factorisation, which produces no fill-in
//! (Featherstone 2008, §6.5), so branched mechanisms stay sparse.

use crate::eqn::{Dag, NodeId};

/// u̇ and, for the solver's positive-definiteness check, the Cholesky pivots (before the square
/// root) and the diagonal of M they came from, in speed order.
pub struct Solved {
    pub udot: Vec<NodeId>,
    pub pivots: Vec<NodeId>,
    pub diagonal: Vec<NodeId>,
}

/// Solves M u̇ = Q; `mass` is the lower triangle of M, row-major.
pub fn solve(dag: &mut Dag, n: usize, mass: &[NodeId], force: &[NodeId]) -> Solved {
    // Reversed index: row r of the factored matrix is speed n-1-r.
    let m = |i: usize, j: usize| {
        let (a, b) = (n - 1 - i, n - 1 - j);
        let (r, c) = if a >= b { (a, b) } else { (b, a) };
        mass[r * (r + 1) / 2 + c]
    };
    let mut l = vec![Dag::ZERO; n * n];
    let mut pivots = vec![Dag::ZERO; n];
    let mut inv = vec![Dag::ZERO; n];
    for j in 0..n {
        let terms: Vec<NodeId> = (0..j).map(|k| dag.square(l[j * n + k])).collect();
        let s = dag.sum(terms);
        let p = dag.sub(m(j, j), s);
        pivots[n - 1 - j] = p;
        let ljj = dag.sqrt(p);
        l[j * n + j] = ljj;
        inv[j] = dag.div(Dag::ONE, ljj);
        for i in j + 1..n {
            let terms: Vec<NodeId> = (0..j).map(|k| dag.mul(l[i * n + k], l[j * n + k])).collect();
            let s = dag.sum(terms);
            let d = dag.sub(m(i, j), s);
            l[i * n + j] = dag.mul(d, inv[j]);
        }
    }
    // L y = b, then Lᵀ x = y.
    let mut y = vec![Dag::ZERO; n];
    for i in 0..n {
        let terms: Vec<NodeId> = (0..i).map(|k| dag.mul(l[i * n + k], y[k])).collect();
        let s = dag.sum(terms);
        let d = dag.sub(force[n - 1 - i], s);
        y[i] = dag.mul(d, inv[i]);
    }
    let mut x = vec![Dag::ZERO; n];
    for i in (0..n).rev() {
        let terms: Vec<NodeId> = (i + 1..n).map(|k| dag.mul(l[k * n + i], x[k])).collect();
        let s = dag.sum(terms);
        let d = dag.sub(y[i], s);
        x[i] = dag.mul(d, inv[i]);
    }
    let udot = (0..n).map(|i| x[n - 1 - i]).collect();
    let diagonal = (0..n).map(|i| mass[i * (i + 1) / 2 + i]).collect();
    Solved { udot, pivots, diagonal }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eqn::Var;

    #[test]
    fn solves_a_symmetric_positive_definite_system() {
        // M = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]] with entries as variables.
        let mut d = Dag::new();
        let vals = [4.0, 2.0, 5.0, 0.4, 1.0, 3.0];
        let mass: Vec<NodeId> = (0..6).map(|i| d.var(Var::P(i))).collect();
        let b = [1.0, -2.0, 0.5];
        let force: Vec<NodeId> = b.iter().map(|v| d.constant(*v)).collect();
        let s = solve(&mut d, 3, &mass, &force);
        let x = d.eval(&s.udot, |v| if let Var::P(i) = v { vals[i as usize] } else { 0.0 });
        let full = [[4.0, 2.0, 0.4], [2.0, 5.0, 1.0], [0.4, 1.0, 3.0]];
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| full[i][j] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-14);
        }
        let p = d.eval(&s.pivots, |v| if let Var::P(i) = v { vals[i as usize] } else { 0.0 });
        assert!(p.iter().all(|v| *v > 0.0));
    }

    #[test]
    fn block_diagonal_matrices_stay_sparse() {
        // Two independent bodies: M = diag-blocks; no operation couples them.
        let mut d = Dag::new();
        let a = d.var(Var::P(0));
        let c = d.var(Var::P(1));
        let mass = vec![a, Dag::ZERO, c];
        let f0 = d.var(Var::P(2));
        let f1 = d.var(Var::P(3));
        let s = solve(&mut d, 2, &mass, &[f0, f1]);
        assert!(!d.depends_on(&[s.udot[0]], |v| v == Var::P(1) || v == Var::P(3)));
    }
}
