//! Symbolic differentiation on the DAG (forward mode).
//!
//! [`directional`] builds, for each root r, the node dr = Σ_v (∂r/∂v)·tangent(v) — the
//! directional derivative along the tangent assigned to each variable. With tangent 1 for one
//! variable and 0 for the others it is a partial derivative ([`partial`]); with the tangents
//! q̇, u̇ and 1 for t it is the total time derivative ([`time_derivative`]). One pass over the
//! cone of the roots serves all of them, and hash-consing keeps the result shared.

use super::dag::{Dag, Node, NodeId, Var};
use super::op::{BinOp, UnOp};
use rustc_hash::FxHashMap;

/// Directional derivatives of `roots`; `tangent(v)` is the direction's component along the
/// variable `v` (`None` means zero).
pub fn directional(dag: &mut Dag, roots: &[NodeId], tangent: impl Fn(Var) -> Option<NodeId>) -> Vec<NodeId> {
    let cone = dag.cone(roots);
    let mut d: FxHashMap<NodeId, NodeId> = FxHashMap::default();
    for &id in &cone {
        let dn = match dag.node(id) {
            Node::Const(_) => Dag::ZERO,
            Node::Var(v) => tangent(v).unwrap_or(Dag::ZERO),
            Node::Un(op, a) => {
                let da = d[&a];
                if da == Dag::ZERO {
                    Dag::ZERO
                } else {
                    let f = un_factor(dag, op, a, id);
                    dag.mul(f, da)
                }
            }
            Node::Bin(op, a, b) => {
                let (da, db) = (d[&a], d[&b]);
                if da == Dag::ZERO && db == Dag::ZERO {
                    Dag::ZERO
                } else {
                    bin_derivative(dag, op, a, b, da, db, id)
                }
            }
            Node::Select(c, a, b) => {
                let (da, db) = (d[&a], d[&b]);
                dag.select(c, da, db)
            }
            Node::Table(k, a) => {
                let da = d[&a];
                if da == Dag::ZERO {
                    Dag::ZERO
                } else {
                    let dk = dag.derivative_table(k);
                    let f = dag.lookup(dk, a);
                    dag.mul(f, da)
                }
            }
            Node::Field { field, which, t, y, z } => {
                // The interpolant is linear in each of t, y, z within a cell: its derivative
                // in a variable is the lookup with that bit set, and a second derivative in
                // the same variable is zero.
                let mut terms = Vec::new();
                for (bit, v) in [(super::field::D_T, t), (super::field::D_Y, y), (super::field::D_Z, z)] {
                    let dv = d[&v];
                    let mask = which as u32 / 3;
                    if dv != Dag::ZERO && mask & bit == 0 {
                        let w = (which as u32 + 3 * bit) as u8;
                        let f = dag.field_lookup(field, w, t, y, z);
                        terms.push(dag.mul(f, dv));
                    }
                }
                dag.sum(terms)
            }
        };
        d.insert(id, dn);
    }
    roots.iter().map(|r| d[r]).collect()
}

/// ∂r/∂v for each root.
pub fn partial(dag: &mut Dag, roots: &[NodeId], v: Var) -> Vec<NodeId> {
    directional(dag, roots, |w| if w == v { Some(Dag::ONE) } else { None })
}

/// d/dt of each root along the motion: q̇ from `qdot`, u̇ as the variables `Ud` when
/// `with_udot`, ∂/∂t for explicit time.
pub fn time_derivative(dag: &mut Dag, roots: &[NodeId], qdot: &[NodeId], with_udot: bool) -> Vec<NodeId> {
    let mut ud = Vec::new();
    if with_udot {
        // Create the u̇ leaves first so that the closure below only reads.
        let n = max_u_index(dag, roots);
        for i in 0..n {
            ud.push(dag.var(Var::Ud(i as u32)));
        }
    }
    let qdot = qdot.to_vec();
    directional(dag, roots, move |v| match v {
        Var::Time => Some(Dag::ONE),
        Var::Q(i) => qdot.get(i as usize).copied(),
        Var::U(i) if with_udot => ud.get(i as usize).copied(),
        _ => None,
    })
}

fn max_u_index(dag: &Dag, roots: &[NodeId]) -> usize {
    dag.cone(roots)
        .iter()
        .filter_map(|&id| match dag.node(id) {
            Node::Var(Var::U(i)) => Some(i as usize + 1),
            _ => None,
        })
        .max()
        .unwrap_or(0)
}

/// f'(a) for y = f(a) (`y` is the node itself, reused where f' is expressed through f).
fn un_factor(dag: &mut Dag, op: UnOp, a: NodeId, y: NodeId) -> NodeId {
    match op {
        UnOp::Neg => dag.constant(-1.0),
        UnOp::Sin => dag.cos(a),
        UnOp::Cos => {
            let s = dag.sin(a);
            dag.neg(s)
        }
        UnOp::Tan => {
            let y2 = dag.square(y);
            dag.add(Dag::ONE, y2)
        }
        UnOp::Asin | UnOp::Acos => {
            let a2 = dag.square(a);
            let r = dag.sub(Dag::ONE, a2);
            let s = dag.sqrt(r);
            let inv = dag.div(Dag::ONE, s);
            if op == UnOp::Asin {
                inv
            } else {
                dag.neg(inv)
            }
        }
        UnOp::Atan => {
            let a2 = dag.square(a);
            let den = dag.add(Dag::ONE, a2);
            dag.div(Dag::ONE, den)
        }
        UnOp::Sqrt => {
            let two = dag.constant(2.0);
            let den = dag.mul(two, y);
            dag.div(Dag::ONE, den)
        }
        UnOp::Abs => dag.un(UnOp::Sign, a),
        UnOp::Exp => y,
        UnOp::Ln => dag.div(Dag::ONE, a),
        UnOp::Sign | UnOp::Not => Dag::ZERO,
    }
}

fn bin_derivative(dag: &mut Dag, op: BinOp, a: NodeId, b: NodeId, da: NodeId, db: NodeId, y: NodeId) -> NodeId {
    match op {
        BinOp::Add => dag.add(da, db),
        BinOp::Sub => dag.sub(da, db),
        BinOp::Mul => {
            let t1 = dag.mul(da, b);
            let t2 = dag.mul(a, db);
            dag.add(t1, t2)
        }
        BinOp::Div => {
            // (da - y db) / b
            let t = dag.mul(y, db);
            let n = dag.sub(da, t);
            dag.div(n, b)
        }
        BinOp::Pow => {
            // y = a^b: dy = b a^(b-1) da + y ln(a) db
            let mut out = Dag::ZERO;
            if da != Dag::ZERO {
                let bm1 = dag.sub(b, Dag::ONE);
                let p = dag.bin(BinOp::Pow, a, bm1);
                let f = dag.mul(b, p);
                out = dag.mul(f, da);
            }
            if db != Dag::ZERO {
                let l = dag.un(UnOp::Ln, a);
                let f = dag.mul(y, l);
                let t = dag.mul(f, db);
                out = dag.add(out, t);
            }
            out
        }
        BinOp::Min | BinOp::Max => {
            let c = if op == BinOp::Min { dag.bin(BinOp::Le, a, b) } else { dag.bin(BinOp::Le, b, a) };
            dag.select(c, da, db)
        }
        BinOp::Atan2 => {
            // y = atan2(a, b): dy = (b da - a db) / (a² + b²)
            let t1 = dag.mul(b, da);
            let t2 = dag.mul(a, db);
            let n = dag.sub(t1, t2);
            let a2 = dag.square(a);
            let b2 = dag.square(b);
            let den = dag.add(a2, b2);
            dag.div(n, den)
        }
        BinOp::Lt | BinOp::Le | BinOp::Eq | BinOp::Ne | BinOp::And | BinOp::Or => Dag::ZERO,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central finite difference of a DAG expression in one variable.
    fn fd(dag: &Dag, e: NodeId, x0: f64) -> f64 {
        let h = 1e-6;
        let f = |x: f64| dag.eval(&[e], |_| x)[0];
        (f(x0 + h) - f(x0 - h)) / (2.0 * h)
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let mut d = Dag::new();
        let x = d.var(Var::Q(0));
        let s = d.sin(x);
        let c = d.cos(x);
        let sq = d.sqrt(x);
        let e1 = d.mul(s, sq);
        let e2 = d.div(c, x);
        let e3 = d.bin(BinOp::Atan2, s, x);
        let two = d.constant(2.5);
        let e4 = d.bin(BinOp::Pow, x, two);
        let e5 = d.un(UnOp::Tan, x);
        let half = d.constant(0.5);
        let hs = d.mul(half, s);
        let e6 = d.un(UnOp::Asin, hs);
        let roots = [e1, e2, e3, e4, e5, e6];
        let ds = partial(&mut d, &roots, Var::Q(0));
        for (r, dr) in roots.iter().zip(&ds) {
            let exact = d.eval(&[*dr], |_| 0.7)[0];
            let approx = fd(&d, *r, 0.7);
            assert!((exact - approx).abs() < 1e-7 * (1.0 + exact.abs()), "{exact} vs {approx}");
        }
    }

    #[test]
    fn time_derivative_uses_qdot() {
        let mut d = Dag::new();
        let q = d.var(Var::Q(0));
        let u = d.var(Var::U(0));
        let s = d.sin(q);
        // d/dt sin(q) with q̇ = u is cos(q) u
        let r = time_derivative(&mut d, &[s], &[u], false)[0];
        let v = d.eval(&[r], |v| match v {
            Var::Q(_) => 0.3,
            Var::U(_) => 2.0,
            _ => 0.0,
        })[0];
        assert!((v - 0.3f64.cos() * 2.0).abs() < 1e-15);
    }
}
