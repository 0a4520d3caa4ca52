//! The tape: a scheduled, slot-allocated list of operations, read by both back ends.
//!
//! Slots `0..n_inputs` hold the inputs `[t, q, u, u̇, p, λ]`, the next `consts.len()` slots the
//! constants, the rest temporaries. Temporaries are reused once their last reader has run, so
//! the work array stays small (and in cache). Instructions appear in topological order.

use crate::eqn::{BinOp, Dag, Node, NodeId, PPoly, TurbSimField, UnOp, Var};
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// Sizes of the input vector `[t | q (nq) | u (nu) | z (nz) | u̇ (nu) | p (np) | λ (nl)]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub struct Layout {
    pub nq: usize,
    pub nu: usize,
    pub np: usize,
    /// Constraint multipliers (rows of the constraint Jacobian).
    pub nl: usize,
    /// Controller states (`state` declarations).
    pub nz: usize,
}

impl Layout {
    pub fn n_inputs(&self) -> usize {
        1 + self.nq + 2 * self.nu + self.nz + self.np + self.nl
    }

    /// First slot of the parameters.
    pub fn p0(&self) -> usize {
        1 + self.nq + 2 * self.nu + self.nz
    }

    /// Input slot of a variable.
    pub fn slot(&self, v: Var) -> usize {
        match v {
            Var::Time => 0,
            Var::Q(i) => 1 + i as usize,
            Var::U(i) => 1 + self.nq + i as usize,
            Var::Z(i) => 1 + self.nq + self.nu + i as usize,
            Var::Ud(i) => 1 + self.nq + self.nu + self.nz + i as usize,
            Var::P(i) => self.p0() + i as usize,
            Var::Lambda(i) => self.p0() + self.np + i as usize,
            Var::Measure(_) => panic!("measurement placeholder reached the tape"),
        }
    }
}

/// The operation of an instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    Un(UnOp),
    Bin(BinOp),
    /// `if w[a] != 0 { w[b] } else { w[c] }`
    Select,
    /// `Tape::tables[k]` at `w[a]`.
    Table(u32),
    /// `Tape::fields[f]`'s component and derivative `which` (`eqn::field::field_eval`) at
    /// (t, y, z) = (`w[a]`, `w[b]`, `w[c]`).
    Field {
        field: u16,
        which: u8,
    },
}

/// `w[dst] = op(w[a], w[b], w[c])` (unused operands are 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Instr {
    pub op: Op,
    pub dst: u32,
    pub a: u32,
    pub b: u32,
    pub c: u32,
}

#[derive(Clone, Debug, PartialEq)]
///
/// Invariant (established by [`Tape::build`], the only constructor, and kept because the
/// fields are private): every operand, destination and output slot is below `n_slots`, and
/// every `Op::Table(k)` has `k < tables.len()`, every `Op::Field` a field below `fields.len()`. [`Tape::eval`]'s unchecked loop relies on it.
pub struct Tape {
    name: String,
    layout: Layout,
    consts: Vec<f64>,
    instrs: Vec<Instr>,
    /// Total number of slots (inputs + constants + temporaries).
    n_slots: usize,
    /// Slot of each output.
    outputs: Vec<u32>,
    /// The tables read by `Op::Table` (shared with the DAG).
    tables: Vec<Arc<PPoly>>,
    /// The wind fields read by `Op::Field` (shared with the DAG).
    fields: Vec<Arc<TurbSimField>>,
}

impl Tape {
    /// Schedules the cones of `roots` into a tape.
    pub fn build(name: &str, dag: &Dag, layout: Layout, roots: &[NodeId]) -> Tape {
        let cone = dag.cone(roots);
        let n_in = layout.n_inputs();
        let mut consts: Vec<f64> = Vec::new();
        let mut const_slot: FxHashMap<u64, u32> = FxHashMap::default();
        // Dense per-node tables (node ids are below `dag.len()`): the slot of every scheduled
        // node, and the index of the last instruction that reads it.
        const NONE: u32 = u32::MAX;
        let mut slot: Vec<u32> = vec![NONE; dag.len()];
        // Constants and inputs first.
        for &id in &cone {
            match dag.node(id) {
                Node::Const(bits) => {
                    slot[id.index()] = *const_slot.entry(bits).or_insert_with(|| {
                        consts.push(f64::from_bits(bits));
                        (n_in + consts.len() - 1) as u32
                    });
                }
                Node::Var(v) => slot[id.index()] = layout.slot(v) as u32,
                _ => {}
            }
        }
        let ops: Vec<NodeId> = cone.iter().copied().filter(|id| !matches!(dag.node(*id), Node::Const(_) | Node::Var(_))).collect();
        // Last use of every operation node (outputs live to the end).
        const FOREVER: usize = usize::MAX;
        let mut last_use: Vec<usize> = vec![0; dag.len()];
        for (i, &id) in ops.iter().enumerate() {
            for o in operands(dag.node(id)).into_iter().flatten() {
                last_use[o.index()] = i;
            }
        }
        for r in roots {
            last_use[r.index()] = FOREVER;
        }
        let base = (n_in + consts.len()) as u32;
        let mut free: Vec<u32> = Vec::new();
        let mut next = base;
        let mut instrs = Vec::with_capacity(ops.len());
        let mut tables: Vec<Arc<PPoly>> = Vec::new();
        let mut table_index: FxHashMap<u32, u32> = FxHashMap::default();
        let mut fields: Vec<Arc<TurbSimField>> = Vec::new();
        let mut field_index: FxHashMap<u16, u16> = FxHashMap::default();
        for (i, &id) in ops.iter().enumerate() {
            let node = dag.node(id);
            let (op, a, b, c) = match node {
                Node::Un(op, a) => (Op::Un(op), slot[a.index()], 0, 0),
                Node::Bin(op, a, b) => (Op::Bin(op), slot[a.index()], slot[b.index()], 0),
                Node::Select(c, a, b) => (Op::Select, slot[c.index()], slot[a.index()], slot[b.index()]),
                Node::Table(k, a) => {
                    let local = *table_index.entry(k).or_insert_with(|| {
                        tables.push(dag.tables()[k as usize].clone());
                        (tables.len() - 1) as u32
                    });
                    (Op::Table(local), slot[a.index()], 0, 0)
                }
                Node::Field { field, which, t, y, z } => {
                    let local = *field_index.entry(field).or_insert_with(|| {
                        fields.push(dag.fields()[field as usize].clone());
                        (fields.len() - 1) as u16
                    });
                    (Op::Field { field: local, which }, slot[t.index()], slot[y.index()], slot[z.index()])
                }
                _ => unreachable!(),
            };
            // Operation operands whose last use is this instruction free their slots (in node
            // order, once each), which the result may then take (reading before writing within
            // one instruction is safe).
            let mut dying = operands(node);
            dying.iter_mut().for_each(|o| {
                if o.is_some_and(|o| last_use[o.index()] != i || matches!(dag.node(o), Node::Const(_) | Node::Var(_))) {
                    *o = None;
                }
            });
            dying.sort();
            let mut prev = None;
            for o in dying.into_iter().flatten() {
                if prev != Some(o) {
                    free.push(slot[o.index()]);
                    prev = Some(o);
                }
            }
            let dst = match free.pop() {
                Some(s) => s,
                None => {
                    next += 1;
                    next - 1
                }
            };
            slot[id.index()] = dst;
            instrs.push(Instr { op, dst, a, b, c });
        }
        let outputs = roots.iter().map(|r| slot[r.index()]).collect();
        let t = Tape { name: name.to_string(), layout, consts, instrs, n_slots: next as usize, outputs, tables, fields };
        // Checked once here, in every build: `eval` relies on it without checks.
        assert!(t.slots_in_range(), "tape slot out of range");
        t
    }

    /// The invariant [`Tape::eval`] relies on: every operand, destination and output slot
    /// lies below `n_slots`, every table index below the number of tables, every field index
    /// below the number of fields.
    fn slots_in_range(&self) -> bool {
        let n = self.n_slots as u32;
        let (tables, fields) = (self.tables.len(), self.fields.len());
        self.instrs.iter().all(|i| {
            i.a < n
                && i.b < n
                && i.c < n
                && i.dst < n
                && !matches!(i.op, Op::Table(k) if k as usize >= tables)
                && !matches!(i.op, Op::Field { field, .. } if field as usize >= fields)
        }) && self.outputs.iter().all(|o| *o < n)
    }

    /// The tape's name (the function name in emitted code).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The input layout: slots `0..n_inputs` are t, q, u, p and the extra inputs.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Constants, in slots `n_inputs..n_inputs + consts.len()`.
    pub fn consts(&self) -> &[f64] {
        &self.consts
    }

    /// The instructions in evaluation order.
    pub fn instrs(&self) -> &[Instr] {
        &self.instrs
    }

    /// Total number of work slots (inputs + constants + temporaries).
    pub fn n_slots(&self) -> usize {
        self.n_slots
    }

    /// The slot of each output.
    pub fn output_slots(&self) -> &[u32] {
        &self.outputs
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The tables read by `Op::Table(k)`.
    pub fn tables(&self) -> &[Arc<PPoly>] {
        &self.tables
    }

    /// The wind fields read by `Op::Field { field, .. }`.
    pub fn fields(&self) -> &[Arc<TurbSimField>] {
        &self.fields
    }

    /// Slots `0..n_inputs` are inputs.
    pub fn n_inputs(&self) -> usize {
        self.layout.n_inputs()
    }

    /// Writes the constants into a work array (once, before the first evaluation).
    pub fn init_work(&self, work: &mut [f64]) {
        let n = self.n_inputs();
        work[n..n + self.consts.len()].copy_from_slice(&self.consts);
    }

    /// Evaluates the tape: `work` must have `n_slots` entries and have been initialised with
    /// [`Tape::init_work`]; `input` has `n_inputs` entries.
    #[inline]
    pub fn eval(&self, input: &[f64], work: &mut [f64], out: &mut [f64]) {
        let n = self.n_inputs();
        work[..n].copy_from_slice(&input[..n]);
        assert!(work.len() >= self.n_slots, "work array shorter than the tape's slots");
        let w = work.as_mut_ptr();
        for ins in &self.instrs {
            // SAFETY: the type's invariant (checked by `build`, the only constructor; the
            // fields are private) puts every operand and destination slot below `n_slots` and
            // every table index below `tables.len()`, and `work` holds at least `n_slots`
            // values (asserted above). Unchecked access keeps the interpreter's inner loop
            // free of bounds checks, its main cost after dispatch.
            unsafe {
                let a = *w.add(ins.a as usize);
                let v = match ins.op {
                    Op::Un(op) => op.eval(a),
                    Op::Bin(op) => op.eval(a, *w.add(ins.b as usize)),
                    Op::Select => crate::eqn::op::select(a, *w.add(ins.b as usize), *w.add(ins.c as usize)),
                    Op::Table(k) => self.tables.get_unchecked(k as usize).eval(a),
                    Op::Field { field, which } => {
                        self.fields.get_unchecked(field as usize).eval(which as u32, a, *w.add(ins.b as usize), *w.add(ins.c as usize))
                    }
                };
                *w.add(ins.dst as usize) = v;
            }
        }
        for (o, s) in out.iter_mut().zip(&self.outputs) {
            *o = work[*s as usize];
        }
    }
}

/// The operands of a node, `None`-padded to three (no allocation).
fn operands(n: Node) -> [Option<NodeId>; 3] {
    match n {
        Node::Un(_, a) => [Some(a), None, None],
        Node::Bin(_, a, b) => [Some(a), Some(b), None],
        Node::Select(c, a, b) => [Some(c), Some(a), Some(b)],
        Node::Table(_, a) => [Some(a), None, None],
        Node::Field { t, y, z, .. } => [Some(t), Some(y), Some(z)],
        _ => [None; 3],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tape_matches_dag_and_reuses_slots() {
        let mut d = Dag::new();
        let q = d.var(Var::Q(0));
        let u = d.var(Var::U(0));
        let s = d.sin(q);
        let c = d.cos(q);
        let a = d.mul(s, u);
        let b = d.mul(c, u);
        let e = d.add(a, b);
        let k = d.constant(3.0);
        let f = d.mul(e, k);
        let layout = Layout { nq: 1, nu: 1, np: 0, nl: 0, nz: 0 };
        let t = Tape::build("t", &d, layout, &[f, e]);
        let mut work = vec![0.0; t.n_slots];
        t.init_work(&mut work);
        let input = [0.0, 0.4, 2.0, 0.0];
        let mut out = [0.0; 2];
        t.eval(&input, &mut work, &mut out);
        let expect = d.eval(&[f, e], |v| match v {
            Var::Q(_) => 0.4,
            Var::U(_) => 2.0,
            _ => 0.0,
        });
        assert_eq!(out.to_vec(), expect);
        // 6 operations, but fewer temporaries thanks to reuse.
        assert_eq!(t.instrs.len(), 6);
        assert!(t.n_slots - t.n_inputs() - t.consts.len() < 6);
    }
}
