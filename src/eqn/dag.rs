//! The hash-consed expression DAG.
//!
//! Invariants:
//! - a node's operands always have smaller ids than the node, so ascending id order is a
//!   topological order (evaluation and differentiation walk it forwards);
//! - structurally equal nodes are the same node (hash-consing gives common-subexpression
//!   sharing for free);
//! - constructors fold constants and apply only simplifications that are exact in IEEE
//!   arithmetic for finite operands (`x + 0 → x`, `x * 1 → x`, `x * 0 → 0`, `--x → x`, …),
//!   and cancellations that return an operand exactly where IEEE would round,
//!   `(a + b) − a → b`, `(a − b) + b → a`: relative positions of bodies far from the origin
//!   keep their digits. `x * 0 → 0` drops a NaN or infinity in `x`; the solvers check every
//!   state and derivative for finiteness, so such values cannot pass unnoticed.

use super::field::TurbSimField;
use super::op::{select, BinOp, UnOp};
use super::table::PPoly;
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// A node of the DAG.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A leaf that is not a constant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// Time t \[s\].
    Time,
    /// Generalized coordinate q\[i\].
    Q(u32),
    /// Generalized speed u\[i\].
    U(u32),
    /// Controller state z\[i\] (`state` declarations: first-order states of the equations
    /// beside q and u, in the unit of the state's initial value, SI).
    Z(u32),
    /// Time derivative of a generalized speed, u̇\[i\] (only in outputs: accelerations).
    Ud(u32),
    /// Model parameter p\[i\].
    P(u32),
    /// Multiplier λ\[i\] of constraint row i (reactions in outputs, the static and implicit
    /// residuals) \[N, N·m, or the row's force unit\].
    Lambda(u32),
    /// A measurement placeholder (a component of a point position, a joint rate, …) written by
    /// the front end; the formulation substitutes it before any tape is built.
    Measure(u32),
}

/// What a node computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, as the bits of an `f64` (so that nodes can be hashed).
    Const(u64),
    Var(Var),
    Un(UnOp, NodeId),
    Bin(BinOp, NodeId, NodeId),
    /// `if c != 0 { a } else { b }`.
    Select(NodeId, NodeId, NodeId),
    /// The table `Dag::tables[k]` (a piecewise polynomial) at the operand.
    Table(u32, NodeId),
    /// The wind field `Dag::fields[f]` at (time, y, z): component and derivative bits
    /// `which` as `eqn::field::field_eval` reads them.
    Field {
        field: u16,
        which: u8,
        t: NodeId,
        y: NodeId,
        z: NodeId,
    },
}

// A field lookup's operands fit beside the others: nodes stay 16 bytes.
const _: () = assert!(std::mem::size_of::<Node>() == 16);

/// The arena of nodes.
#[derive(Clone, Debug)]
pub struct Dag {
    nodes: Vec<Node>,
    index: FxHashMap<Node, NodeId>,
    /// Tables read by `Node::Table` (shared, never mutated).
    tables: Vec<Arc<PPoly>>,
    /// Index of each table's derivative table, once made.
    table_derivative: FxHashMap<u32, u32>,
    /// Wind fields read by `Node::Field` (shared, never mutated).
    fields: Vec<Arc<TurbSimField>>,
}

impl Default for Dag {
    fn default() -> Self {
        Dag::new()
    }
}

impl Dag {
    /// A new DAG whose first two nodes are the constants 0 and 1.
    pub fn new() -> Dag {
        let mut d = Dag {
            nodes: Vec::new(),
            index: FxHashMap::default(),
            tables: Vec::new(),
            table_derivative: FxHashMap::default(),
            fields: Vec::new(),
        };
        d.intern(Node::Const(0f64.to_bits()));
        d.intern(Node::Const(1f64.to_bits()));
        d
    }

    pub const ZERO: NodeId = NodeId(0);
    pub const ONE: NodeId = NodeId(1);

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Room for `additional` more nodes without reallocating.
    pub fn reserve(&mut self, additional: usize) {
        self.nodes.reserve(additional);
        self.index.reserve(additional);
    }

    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id.index()]
    }

    fn intern(&mut self, n: Node) -> NodeId {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(n);
        self.index.insert(n, id);
        id
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: NodeId) -> Option<f64> {
        match self.nodes[id.index()] {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    pub fn is_zero(&self, id: NodeId) -> bool {
        self.as_const(id) == Some(0.0)
    }

    pub fn constant(&mut self, v: f64) -> NodeId {
        // -0.0 and 0.0 behave the same in every operation we fold to, except division by
        // zero; keep them apart so that folding stays exact.
        self.intern(Node::Const(v.to_bits()))
    }

    pub fn var(&mut self, v: Var) -> NodeId {
        self.intern(Node::Var(v))
    }

    pub fn un(&mut self, op: UnOp, a: NodeId) -> NodeId {
        if let Some(x) = self.as_const(a) {
            return self.constant(op.eval(x));
        }
        match (op, self.node(a)) {
            (UnOp::Neg, Node::Un(UnOp::Neg, x)) => return x,
            (UnOp::Neg, Node::Bin(BinOp::Sub, x, y)) => return self.bin(BinOp::Sub, y, x),
            (UnOp::Abs, Node::Un(UnOp::Neg, x)) => return self.un(UnOp::Abs, x),
            (UnOp::Cos, Node::Un(UnOp::Neg, x)) => return self.un(UnOp::Cos, x),
            (UnOp::Sin, Node::Un(UnOp::Neg, x)) => {
                let s = self.un(UnOp::Sin, x);
                return self.un(UnOp::Neg, s);
            }
            (UnOp::Abs, Node::Un(UnOp::Abs | UnOp::Sqrt | UnOp::Exp, _)) => return a,
            _ => {}
        }
        self.intern(Node::Un(op, a))
    }

    pub fn bin(&mut self, op: BinOp, a: NodeId, b: NodeId) -> NodeId {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            return self.constant(op.eval(x, y));
        }
        let folded = match op {
            BinOp::Add => self.fold_add(a, b, ca, cb),
            BinOp::Sub => self.fold_sub(a, b, ca, cb),
            BinOp::Mul => self.fold_mul(a, b, ca, cb),
            BinOp::Div => self.fold_div(a, b, ca, cb),
            BinOp::Pow => self.fold_pow(a, cb),
            _ => None,
        };
        if let Some(n) = folded {
            return n;
        }
        let (a, b) = if op.is_commutative() && b < a { (b, a) } else { (a, b) };
        self.intern(Node::Bin(op, a, b))
    }

    /// Folds `a + b`: zeros, negations and differences that cancel.
    fn fold_add(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> Option<NodeId> {
        if ca == Some(0.0) {
            return Some(b);
        }
        if cb == Some(0.0) {
            return Some(a);
        }
        if let Node::Un(UnOp::Neg, y) = self.node(b) {
            return Some(self.bin(BinOp::Sub, a, y));
        }
        if let Node::Un(UnOp::Neg, x) = self.node(a) {
            return Some(self.bin(BinOp::Sub, b, x));
        }
        // (x − y) + (y − x) → 0
        if let (Node::Bin(BinOp::Sub, x, y), Node::Bin(BinOp::Sub, z, w)) = (self.node(a), self.node(b)) {
            if x == w && y == z {
                return Some(Dag::ZERO);
            }
        }
        // (x − b) + b → x
        if let Node::Bin(BinOp::Sub, x, y) = self.node(a) {
            if y == b {
                return Some(x);
            }
        }
        if let Node::Bin(BinOp::Sub, x, y) = self.node(b) {
            if y == a {
                return Some(x);
            }
        }
        None
    }

    /// Folds `a - b`: zeros, `a - a`, negations and sums that cancel.
    fn fold_sub(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> Option<NodeId> {
        if cb == Some(0.0) {
            return Some(a);
        }
        if ca == Some(0.0) {
            return Some(self.un(UnOp::Neg, b));
        }
        if a == b {
            return Some(Dag::ZERO);
        }
        if let Node::Un(UnOp::Neg, y) = self.node(b) {
            return Some(self.bin(BinOp::Add, a, y));
        }
        // (x + y) − x → y, (x + y) − y → x
        if let Node::Bin(BinOp::Add, x, y) = self.node(a) {
            if x == b {
                return Some(y);
            }
            if y == b {
                return Some(x);
            }
        }
        None
    }

    /// Folds `a * b`: zeros, ±1, quotients that cancel, and negations pulled outwards.
    fn fold_mul(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> Option<NodeId> {
        if ca == Some(0.0) || cb == Some(0.0) {
            return Some(Dag::ZERO);
        }
        if ca == Some(1.0) {
            return Some(b);
        }
        if cb == Some(1.0) {
            return Some(a);
        }
        if ca == Some(-1.0) {
            return Some(self.un(UnOp::Neg, b));
        }
        if cb == Some(-1.0) {
            return Some(self.un(UnOp::Neg, a));
        }
        if let (Node::Un(UnOp::Neg, x), Node::Un(UnOp::Neg, y)) = (self.node(a), self.node(b)) {
            return Some(self.bin(BinOp::Mul, x, y));
        }
        // y (x / y) → x: the articulated-body projection D (U / D) of a pivot D.
        if let Node::Bin(BinOp::Div, x, y) = self.node(b) {
            if y == a {
                return Some(x);
            }
        }
        if let Node::Bin(BinOp::Div, x, y) = self.node(a) {
            if y == b {
                return Some(x);
            }
        }
        // Pull negations outwards so that `-x * y` and `x * -y` share one node.
        if let Node::Un(UnOp::Neg, x) = self.node(a) {
            let m = self.bin(BinOp::Mul, x, b);
            return Some(self.un(UnOp::Neg, m));
        }
        if let Node::Un(UnOp::Neg, y) = self.node(b) {
            let m = self.bin(BinOp::Mul, a, y);
            return Some(self.un(UnOp::Neg, m));
        }
        None
    }

    /// Folds `a / b`: 1, `a / a`, products that cancel, a zero numerator and negations.
    fn fold_div(&mut self, a: NodeId, b: NodeId, ca: Option<f64>, cb: Option<f64>) -> Option<NodeId> {
        if cb == Some(1.0) {
            return Some(a);
        }
        // x / x → 1 and (x y) / y → x, as 0 / x → 0 below: a zero divisor is a singular
        // pivot, which the solver detects from the pivots themselves, not from a NaN.
        if a == b {
            return Some(Dag::ONE);
        }
        if let Node::Bin(BinOp::Mul, x, y) = self.node(a) {
            if y == b {
                return Some(x);
            }
            if x == b {
                return Some(y);
            }
        }
        if ca == Some(0.0) && cb.is_none() {
            return Some(Dag::ZERO);
        }
        if cb == Some(-1.0) {
            return Some(self.un(UnOp::Neg, a));
        }
        if let Node::Un(UnOp::Neg, x) = self.node(a) {
            let d = self.bin(BinOp::Div, x, b);
            return Some(self.un(UnOp::Neg, d));
        }
        None
    }

    /// Folds `a ^ b` for a constant exponent: 0, 1, 1/2 and small integer powers.
    fn fold_pow(&mut self, a: NodeId, cb: Option<f64>) -> Option<NodeId> {
        if let Some(e) = cb {
            if e == 1.0 {
                return Some(a);
            }
            if e == 0.0 {
                return Some(Dag::ONE);
            }
            if e == 0.5 {
                return Some(self.un(UnOp::Sqrt, a));
            }
            if e.fract() == 0.0 && e.abs() <= 8.0 {
                let p = self.powi(a, e.abs() as u32);
                return Some(if e < 0.0 { self.bin(BinOp::Div, Dag::ONE, p) } else { p });
            }
        }
        None
    }

    /// `a^n` by repeated multiplication (left to right: ((a*a)*a)…, so that the emitted code and
    /// the interpreter agree exactly).
    pub fn powi(&mut self, a: NodeId, n: u32) -> NodeId {
        if n == 0 {
            return Dag::ONE;
        }
        let mut r = a;
        for _ in 1..n {
            r = self.mul(r, a);
        }
        r
    }

    pub fn select(&mut self, c: NodeId, a: NodeId, b: NodeId) -> NodeId {
        if let Some(cv) = self.as_const(c) {
            return if cv != 0.0 { a } else { b };
        }
        if a == b {
            return a;
        }
        self.intern(Node::Select(c, a, b))
    }

    /// Registers a table (the same `Arc` or an equal table gives the same index).
    pub fn table(&mut self, t: Arc<PPoly>) -> u32 {
        if let Some(k) = self.tables.iter().position(|x| Arc::ptr_eq(x, &t) || **x == *t) {
            return k as u32;
        }
        self.tables.push(t);
        (self.tables.len() - 1) as u32
    }

    /// The registered tables.
    pub fn tables(&self) -> &[Arc<PPoly>] {
        &self.tables
    }

    /// Table `k` at `x` (folded when `x` is constant).
    pub fn lookup(&mut self, k: u32, x: NodeId) -> NodeId {
        if let Some(v) = self.as_const(x) {
            return self.constant(self.tables[k as usize].eval(v));
        }
        self.intern(Node::Table(k, x))
    }

    /// The index of the derivative of table `k`.
    pub fn derivative_table(&mut self, k: u32) -> u32 {
        if let Some(&d) = self.table_derivative.get(&k) {
            return d;
        }
        let d = self.tables[k as usize].derivative();
        let id = self.table(Arc::new(d));
        self.table_derivative.insert(k, id);
        id
    }

    /// Registers a wind field (the same `Arc` or an equal field gives the same index).
    ///
    /// # Panics
    /// Past 65 536 distinct fields in one DAG (one per wind file a model reads).
    pub fn field(&mut self, f: Arc<TurbSimField>) -> u16 {
        if let Some(k) = self.fields.iter().position(|x| Arc::ptr_eq(x, &f) || **x == *f) {
            return k as u16;
        }
        assert!(self.fields.len() <= u16::MAX as usize, "more than 65 536 wind fields in one model");
        self.fields.push(f);
        (self.fields.len() - 1) as u16
    }

    /// The registered wind fields.
    pub fn fields(&self) -> &[Arc<TurbSimField>] {
        &self.fields
    }

    /// Field `f`'s component and derivative `which` (`eqn::field::field_eval`) at (t, y, z)
    /// (folded when all three are constant).
    pub fn field_lookup(&mut self, field: u16, which: u8, t: NodeId, y: NodeId, z: NodeId) -> NodeId {
        if let (Some(tv), Some(yv), Some(zv)) = (self.as_const(t), self.as_const(y), self.as_const(z)) {
            return self.constant(self.fields[field as usize].eval(which as u32, tv, yv, zv));
        }
        self.intern(Node::Field { field, which, t, y, z })
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Add, a, b)
    }
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Sub, a, b)
    }
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Mul, a, b)
    }
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Div, a, b)
    }
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.un(UnOp::Neg, a)
    }
    pub fn sin(&mut self, a: NodeId) -> NodeId {
        self.un(UnOp::Sin, a)
    }
    pub fn cos(&mut self, a: NodeId) -> NodeId {
        self.un(UnOp::Cos, a)
    }
    pub fn sqrt(&mut self, a: NodeId) -> NodeId {
        self.un(UnOp::Sqrt, a)
    }
    pub fn square(&mut self, a: NodeId) -> NodeId {
        self.mul(a, a)
    }

    /// Sum of many terms (left to right).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = NodeId>) -> NodeId {
        let mut acc = Dag::ZERO;
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// Ids of every node the roots depend on, roots included, in ascending (topological) order.
    pub fn cone(&self, roots: &[NodeId]) -> Vec<NodeId> {
        let mut mark = vec![false; self.nodes.len()];
        let mut stack: Vec<NodeId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if mark[id.index()] {
                continue;
            }
            mark[id.index()] = true;
            match self.nodes[id.index()] {
                Node::Un(_, a) => stack.push(a),
                Node::Bin(_, a, b) => {
                    stack.push(a);
                    stack.push(b);
                }
                Node::Select(c, a, b) => {
                    stack.push(c);
                    stack.push(a);
                    stack.push(b);
                }
                Node::Table(_, a) => stack.push(a),
                Node::Field { t, y, z, .. } => stack.extend([t, y, z]),
                _ => {}
            }
        }
        mark.iter().enumerate().filter(|(_, m)| **m).map(|(i, _)| NodeId(i as u32)).collect()
    }

    /// Does any node under `roots` satisfy `pred` on its variable?
    pub fn depends_on(&self, roots: &[NodeId], pred: impl Fn(Var) -> bool) -> bool {
        // A walk of the roots' cone only, with a visited set of its own size: the compiler asks
        // this of small expressions while the DAG grows with the model, and a pass over the
        // whole DAG each time would make elaboration quadratic in the model's size.
        let mut seen: rustc_hash::FxHashSet<NodeId> = rustc_hash::FxHashSet::default();
        let mut stack: Vec<NodeId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            match self.nodes[id.index()] {
                Node::Var(v) if pred(v) => return true,
                Node::Un(_, a) | Node::Table(_, a) => stack.push(a),
                Node::Bin(_, a, b) => stack.extend([a, b]),
                Node::Select(c, a, b) => stack.extend([c, a, b]),
                Node::Field { t, y, z, .. } => stack.extend([t, y, z]),
                _ => {}
            }
        }
        false
    }

    /// Evaluates roots numerically; `var` gives every variable's value.
    pub fn eval(&self, roots: &[NodeId], var: impl Fn(Var) -> f64) -> Vec<f64> {
        let cone = self.cone(roots);
        let mut val = FxHashMap::default();
        for &id in &cone {
            let v = match self.nodes[id.index()] {
                Node::Const(b) => f64::from_bits(b),
                Node::Var(v) => var(v),
                Node::Un(op, a) => op.eval(val[&a]),
                Node::Bin(op, a, b) => op.eval(val[&a], val[&b]),
                Node::Select(c, a, b) => select(val[&c], val[&a], val[&b]),
                Node::Table(k, a) => self.tables[k as usize].eval(val[&a]),
                Node::Field { field, which, t, y, z } => self.fields[field as usize].eval(which as u32, val[&t], val[&y], val[&z]),
            };
            val.insert(id, v);
        }
        roots.iter().map(|r| val[r]).collect()
    }

    /// Rebuilds roots with variables replaced: `map(v)` gives the replacement or `None` to keep
    /// the variable. Folding applies again, so substituting constants simplifies.
    pub fn substitute(&mut self, roots: &[NodeId], map: impl Fn(Var) -> Option<NodeId>) -> Vec<NodeId> {
        let nodes: Vec<(NodeId, Node)> = self.cone(roots).into_iter().map(|id| (id, self.node(id))).collect();
        self.rebuild(
            nodes,
            roots,
            |_, k| k,
            |_, f| f,
            |dag, n| match n {
                Node::Var(v) => map(v).unwrap_or_else(|| dag.var(v)),
                Node::Const(b) => dag.constant(f64::from_bits(b)),
                _ => unreachable!("leaves only"),
            },
        )
    }

    /// Copies roots from another DAG into this one.
    pub fn import(&mut self, other: &Dag, roots: &[NodeId]) -> Vec<NodeId> {
        let nodes: Vec<(NodeId, Node)> = other.cone(roots).into_iter().map(|id| (id, other.node(id))).collect();
        self.rebuild(
            nodes,
            roots,
            |dag, k| dag.table(other.tables[k as usize].clone()),
            |dag, f| dag.field(other.fields[f as usize].clone()),
            |dag, n| match n {
                Node::Var(v) => dag.var(v),
                Node::Const(b) => dag.constant(f64::from_bits(b)),
                _ => unreachable!("leaves only"),
            },
        )
    }

    /// Re-creates `nodes` (a topologically ordered cone, possibly of another DAG) in this DAG
    /// through the folding constructors; `leaf` makes each constant and variable, `table` maps
    /// a table index of the source DAG to one of this DAG, `field` a field index.
    fn rebuild(
        &mut self,
        nodes: Vec<(NodeId, Node)>,
        roots: &[NodeId],
        mut table: impl FnMut(&mut Dag, u32) -> u32,
        mut field: impl FnMut(&mut Dag, u16) -> u16,
        mut leaf: impl FnMut(&mut Dag, Node) -> NodeId,
    ) -> Vec<NodeId> {
        let mut new: FxHashMap<NodeId, NodeId> = FxHashMap::default();
        for (id, node) in nodes {
            let n = match node {
                Node::Const(_) | Node::Var(_) => leaf(self, node),
                Node::Un(op, a) => self.un(op, new[&a]),
                Node::Bin(op, a, b) => self.bin(op, new[&a], new[&b]),
                Node::Select(c, a, b) => self.select(new[&c], new[&a], new[&b]),
                Node::Table(k, a) => {
                    let k = table(self, k);
                    self.lookup(k, new[&a])
                }
                Node::Field { field: f, which, t, y, z } => {
                    let f = field(self, f);
                    self.field_lookup(f, which, new[&t], new[&y], new[&z])
                }
            };
            new.insert(id, n);
        }
        roots.iter().map(|r| new[r]).collect()
    }

    /// Number of distinct operation nodes (not leaves) under the roots: the work one
    /// evaluation does.
    pub fn op_count(&self, roots: &[NodeId]) -> usize {
        self.cone(roots).iter().filter(|id| !matches!(self.nodes[id.index()], Node::Const(_) | Node::Var(_))).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_shares_nodes() {
        let mut d = Dag::new();
        let x = d.var(Var::Q(0));
        let y = d.var(Var::Q(1));
        let a = d.add(x, y);
        let b = d.add(y, x);
        assert_eq!(a, b, "commutative operands are ordered");
        let s1 = d.sin(x);
        let s2 = d.sin(x);
        assert_eq!(s1, s2);
    }

    #[test]
    fn folding_is_exact() {
        let mut d = Dag::new();
        let x = d.var(Var::Q(0));
        let two = d.constant(2.0);
        let three = d.constant(3.0);
        let six = d.mul(two, three);
        assert_eq!(d.as_const(six), Some(6.0));
        let z = d.mul(x, Dag::ZERO);
        assert_eq!(z, Dag::ZERO);
        let nx = d.neg(x);
        assert_eq!(d.neg(nx), x);
        let sq = d.bin(BinOp::Pow, x, two);
        assert_eq!(d.node(sq), Node::Bin(BinOp::Mul, x, x));
        let xm = d.sub(x, x);
        assert_eq!(xm, Dag::ZERO);
        let y = d.var(Var::Q(1));
        let xy = d.add(x, y);
        assert_eq!(d.sub(xy, x), y, "(x + y) − x is y exactly");
        let xmy = d.sub(x, y);
        assert_eq!(d.add(xmy, y), x);
        let ymx = d.sub(y, x);
        assert_eq!(d.add(xmy, ymx), Dag::ZERO, "(x − y) + (y − x) is 0");
        assert_eq!(d.div(x, x), Dag::ONE);
        let x_y = d.mul(x, y);
        assert_eq!(d.div(x_y, y), x, "(x y) / y is x");
        assert_eq!(d.div(x_y, x), y);
        let x_over_y = d.div(x, y);
        assert_eq!(d.mul(y, x_over_y), x, "y (x / y) is x");
        assert_eq!(d.mul(x_over_y, y), x);
    }

    #[test]
    fn topological_order_and_eval() {
        let mut d = Dag::new();
        let x = d.var(Var::Q(0));
        let s = d.sin(x);
        let e = d.mul(s, s);
        for id in d.cone(&[e]) {
            if let Node::Un(_, a) = d.node(id) {
                assert!(a < id);
            }
        }
        let v = d.eval(&[e], |_| 0.5);
        assert_eq!(v[0], 0.5f64.sin() * 0.5f64.sin());
    }

    #[test]
    fn substitution_folds() {
        let mut d = Dag::new();
        let x = d.var(Var::Q(0));
        let y = d.var(Var::Q(1));
        let e = d.mul(x, y);
        let r = d.substitute(&[e], |v| if v == Var::Q(1) { Some(Dag::ONE) } else { None });
        assert_eq!(r[0], x);
    }
}
