//! The in-process compiled back end: each tape is translated to machine code with Cranelift,
//! inside mbdc, in a fraction of a second and without a Rust toolchain.
//!
//! The translation computes exactly what the interpreter computes. Every IEEE operation the
//! hardware does exactly (add, subtract, multiply, divide, square root, negation, absolute
//! value, comparisons, selections) becomes the one instruction; every other operation
//! (trigonometric and exponential functions, powers, min, max, tables) calls an `extern "C"`
//! wrapper around the interpreter's own op table, [`UnOp::eval`] and [`BinOp::eval`], so the
//! very same library code runs. Cranelift neither fuses a multiply and an add nor reorders
//! floating-point arithmetic, and constants enter as their bits: the results match the
//! interpreter's to the last bit (tested in `tests/backends.rs`).
//!
//! A tape is one straight line of code, so each value lives in a register (or a spill slot)
//! from its definition to its last use, and only what crosses a chunk boundary goes through
//! the work array. Long tapes are cut into functions of [`CHUNK`] instructions: the register
//! allocator's time grows faster than linearly with the length of one function, and the
//! chunks keep the whole compile linear in the tape's length.
//!
//! Nothing is cached: compiling is fast enough to do on every run.

use super::jit::{EntryPoint, JitError};
use super::tape::{Instr, Op, Tape};
use crate::eqn::{BinOp, PPoly, TurbSimField, UnOp};
use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{types, AbiParam, FuncRef, InstBuilder, MemFlags, Signature, UserFuncName, Value};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module};
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// Instructions (and output copies) per generated function. The compile time per instruction
/// grows with the function's length: the 81-link four-bar's tapes (38 000 operations, 46 000
/// outputs) compiled in 3.2 s with functions of 1000, 1.7 s with 300, 1.0 s with 150 and
/// 0.9–1.4 s with 75 or 40, the solve time unchanged within the noise (docs/performance.md).
pub const CHUNK: usize = 150;

/// Machine code of a set of tapes, alive as long as this value.
pub struct Code {
    /// Owns the executable memory; `None` only while dropping.
    module: Option<JITModule>,
    entries: FxHashMap<String, EntryPoint>,
    /// The tables whose addresses the code holds.
    _tables: Vec<Arc<PPoly>>,
    /// The wind fields whose addresses the code holds.
    _fields: Vec<Arc<TurbSimField>>,
}

impl Code {
    /// The entry point of tape `name` (same signature as the rustc build's `mbdc_<name>`).
    pub fn entry(&self, name: &str) -> Result<EntryPoint, JitError> {
        self.entries.get(name).copied().ok_or_else(|| JitError::Codegen(format!("no compiled tape `{name}`")))
    }
}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: the entry points handed out by `entry` are held only by kernels that
            // also hold this value (an `Arc`), so none is used after this point.
            unsafe { m.free_memory() }
        }
    }
}

// SAFETY: after `finalize_definitions` the module is never used again except to be freed
// on drop; the machine code and the tables it reads are immutable, so calling the entry
// points from several threads is as safe as calling any pure function.
unsafe impl Send for Code {}
unsafe impl Sync for Code {}

/// The wrappers the generated code calls: each is the interpreter's own operation.
mod calls {
    use crate::eqn::{BinOp, PPoly, TurbSimField, UnOp};

    macro_rules! unary {
        ($($name:ident = $op:expr;)*) => {$(
            pub extern "C" fn $name(x: f64) -> f64 {
                $op.eval(x)
            }
        )*};
    }
    macro_rules! binary {
        ($($name:ident = $op:expr;)*) => {$(
            pub extern "C" fn $name(a: f64, b: f64) -> f64 {
                $op.eval(a, b)
            }
        )*};
    }
    unary! {
        sin = UnOp::Sin; cos = UnOp::Cos; tan = UnOp::Tan; asin = UnOp::Asin; acos = UnOp::Acos;
        atan = UnOp::Atan; exp = UnOp::Exp; ln = UnOp::Ln;
    }
    binary! { pow = BinOp::Pow; min = BinOp::Min; max = BinOp::Max; atan2 = BinOp::Atan2; }

    /// `Op::Table`: the table's value at `x`, as the interpreter evaluates it.
    ///
    /// # Safety
    /// `t` points to a live `PPoly` (the generated code passes the address of a table that
    /// [`super::Code`] keeps alive).
    pub unsafe extern "C" fn table(t: *const PPoly, x: f64) -> f64 {
        (*t).eval(x)
    }

    /// `Op::Field`: the wind field's value (or derivative) `which` at (t, y, z), as the
    /// interpreter evaluates it.
    ///
    /// # Safety
    /// `f` points to a live `TurbSimField` (the generated code passes the address of a field
    /// that [`super::Code`] keeps alive).
    pub unsafe extern "C" fn field(f: *const TurbSimField, which: u32, t: f64, y: f64, z: f64) -> f64 {
        (*f).eval(which, t, y, z)
    }
}

/// The arity of a wrapper that takes a table's address and one value.
const TABLE_CALL: usize = 0;
/// The arity of a wrapper that takes a field's address, `which` (i32) and three values.
const FIELD_CALL: usize = 5;

/// The symbol and address of the wrapper of an operation that is a call, and its arity.
fn callee(op: Op) -> Option<(&'static str, *const u8, usize)> {
    let un = |n, f: extern "C" fn(f64) -> f64| Some((n, f as *const u8, 1));
    let bin = |n, f: extern "C" fn(f64, f64) -> f64| Some((n, f as *const u8, 2));
    match op {
        Op::Un(UnOp::Sin) => un("mbdc_sin", calls::sin),
        Op::Un(UnOp::Cos) => un("mbdc_cos", calls::cos),
        Op::Un(UnOp::Tan) => un("mbdc_tan", calls::tan),
        Op::Un(UnOp::Asin) => un("mbdc_asin", calls::asin),
        Op::Un(UnOp::Acos) => un("mbdc_acos", calls::acos),
        Op::Un(UnOp::Atan) => un("mbdc_atan", calls::atan),
        Op::Un(UnOp::Exp) => un("mbdc_exp", calls::exp),
        Op::Un(UnOp::Ln) => un("mbdc_ln", calls::ln),
        Op::Bin(BinOp::Pow) => bin("mbdc_pow", calls::pow),
        Op::Bin(BinOp::Min) => bin("mbdc_min", calls::min),
        Op::Bin(BinOp::Max) => bin("mbdc_max", calls::max),
        Op::Bin(BinOp::Atan2) => bin("mbdc_atan2", calls::atan2),
        Op::Table(_) => Some(("mbdc_table", calls::table as *const u8, TABLE_CALL)),
        Op::Field { .. } => Some(("mbdc_field", calls::field as *const u8, FIELD_CALL)),
        _ => None,
    }
}

/// Every operation that is a call (one entry per symbol).
fn all_callees() -> Vec<(&'static str, *const u8, usize)> {
    let ops = UnOp::ALL
        .iter()
        .map(|o| Op::Un(*o))
        .chain(BinOp::ALL.iter().map(|o| Op::Bin(*o)))
        .chain([Op::Table(0), Op::Field { field: 0, which: 0 }]);
    ops.filter_map(callee).collect()
}

/// The target of the host processor, or why Cranelift cannot generate code for it.
fn host_isa() -> Result<cranelift_codegen::isa::OwnedTargetIsa, JitError> {
    let mut flags = settings::builder();
    let set = |f: &mut settings::Builder, k: &str, v: &str| f.set(k, v).map_err(|e| JitError::Codegen(format!("setting {k}: {e}")));
    // Long-range relocations (the code and mbdc's wrappers may lie far apart), and no
    // position-independent code (the JIT links in place).
    set(&mut flags, "use_colocated_libcalls", "false")?;
    set(&mut flags, "is_pic", "false")?;
    set(&mut flags, "opt_level", "speed")?;
    // The IR verifier is for mbdc's own tests; a release build trusts the translation.
    set(&mut flags, "enable_verifier", if cfg!(debug_assertions) { "true" } else { "false" })?;
    let isa = cranelift_native::builder().map_err(|m| JitError::Unsupported(m.to_string()))?;
    isa.finish(settings::Flags::new(flags)).map_err(|e| JitError::Unsupported(e.to_string()))
}

/// Compiles `tapes` to machine code in this process.
pub fn compile(tapes: &[&Tape]) -> Result<Arc<Code>, JitError> {
    let mut builder = JITBuilder::with_isa(host_isa()?, cranelift_module::default_libcall_names());
    for (name, addr, _) in all_callees() {
        builder.symbol(name, addr);
    }
    let mut module = JITModule::new(builder);
    let cg = |e: cranelift_module::ModuleError| JitError::Codegen(e.to_string());
    let ptr = module.target_config().pointer_type();
    let mut imports = FxHashMap::default();
    for (name, _, arity) in all_callees() {
        let mut sig = module.make_signature();
        if arity == TABLE_CALL {
            sig.params.push(AbiParam::new(ptr));
            sig.params.push(AbiParam::new(types::F64));
        } else if arity == FIELD_CALL {
            sig.params.push(AbiParam::new(ptr));
            sig.params.push(AbiParam::new(types::I32));
            (0..3).for_each(|_| sig.params.push(AbiParam::new(types::F64)));
        } else {
            (0..arity).for_each(|_| sig.params.push(AbiParam::new(types::F64)));
        }
        sig.returns.push(AbiParam::new(types::F64));
        imports.insert(name, module.declare_function(name, Linkage::Import, &sig).map_err(cg)?);
    }
    let mut tables = Vec::new();
    let mut fields = Vec::new();
    let mut entry_ids = Vec::new();
    let mut cx = Translator { module: &mut module, imports: &imports, fcx: FunctionBuilderContext::new(), ptr };
    for t in tapes {
        tables.extend(t.tables().iter().cloned());
        fields.extend(t.fields().iter().cloned());
        entry_ids.push((t.name().to_string(), cx.tape(t)?));
    }
    module.finalize_definitions().map_err(cg)?;
    let mut entries = FxHashMap::default();
    for (name, id) in entry_ids {
        let f = module.get_finalized_function(id);
        // SAFETY: `id` was defined by `Translator::entry` with the signature
        // (input: *const f64, work: *mut f64, out: *mut f64), that of `EntryPoint`, in the
        // platform's default calling convention, which `extern "C"` is.
        entries.insert(name, unsafe { std::mem::transmute::<*const u8, EntryPoint>(f) });
    }
    Ok(Arc::new(Code { module: Some(module), entries, _tables: tables, _fields: fields }))
}

/// Translates tapes into functions of one module.
struct Translator<'m> {
    module: &'m mut JITModule,
    imports: &'m FxHashMap<&'static str, FuncId>,
    fcx: FunctionBuilderContext,
    ptr: types::Type,
}

/// A Cranelift error as the back end's error (a failure of the translation).
fn codegen(e: cranelift_module::ModuleError) -> JitError {
    JitError::Codegen(e.to_string())
}

/// Trusted loads and stores: the slices are aligned f64 arrays long enough for every slot.
fn mem() -> MemFlags {
    MemFlags::trusted()
}

impl Translator<'_> {
    fn signature(&self, n_pointers: usize) -> Signature {
        let mut sig = self.module.make_signature();
        (0..n_pointers).for_each(|_| sig.params.push(AbiParam::new(self.ptr)));
        sig
    }

    /// The chunk functions of one tape and its entry point, which calls them in order and
    /// then copies the outputs.
    fn tape(&mut self, t: &Tape) -> Result<FuncId, JitError> {
        let cg = |e: cranelift_module::ModuleError| JitError::Codegen(format!("tape `{}`: {e}", t.name()));
        // Loads and stores address slots by a 32-bit byte offset.
        if 8 * t.n_slots().max(t.n_outputs()) > i32::MAX as usize {
            return Err(JitError::Codegen(format!("tape `{}` has too many slots ({}) for 32-bit offsets", t.name(), t.n_slots())));
        }
        // Last instruction reading each slot (outputs: read after the last instruction), so
        // that a chunk stores only the values that a later chunk or the outputs read.
        let n = t.instrs().len();
        let mut last_read = vec![0usize; t.n_slots()];
        for (k, ins) in t.instrs().iter().enumerate() {
            for s in operands(ins) {
                last_read[s as usize] = k;
            }
        }
        for &s in t.output_slots() {
            last_read[s as usize] = n;
        }
        let mut chunks = Vec::new();
        let mut values: Vec<Option<Value>> = vec![None; t.n_slots()];
        for (k, ch) in t.instrs().chunks(CHUNK).enumerate() {
            let id = self.module.declare_anonymous_function(&self.signature(2)).map_err(cg)?;
            self.chunk(t, ch, ((k + 1) * CHUNK).min(n), &last_read, &mut values, id)?;
            chunks.push(id);
        }
        let id = self.module.declare_anonymous_function(&self.signature(3)).map_err(cg)?;
        self.entry(t, &chunks, id)?;
        Ok(id)
    }

    /// `w[dst] = op(…)` for the instructions `ins` (ending before instruction `end`), with
    /// the values in registers and the work array read and written at the boundaries only.
    fn chunk(
        &mut self,
        t: &Tape,
        ins: &[Instr],
        end: usize,
        last_read: &[usize],
        values: &mut [Option<Value>],
        id: FuncId,
    ) -> Result<(), JitError> {
        let mut ctx = self.module.make_context();
        ctx.func.signature = self.signature(2);
        ctx.func.name = UserFuncName::user(0, id.as_u32());
        let mut touched: Vec<u32> = Vec::new();
        let mut defined: Vec<u32> = Vec::new();
        {
            let mut b = FunctionBuilder::new(&mut ctx.func, &mut self.fcx);
            let block = b.create_block();
            b.append_block_params_for_function_params(block);
            b.switch_to_block(block);
            let (pi, pw) = (b.block_params(block)[0], b.block_params(block)[1]);
            let mut refs: FxHashMap<&'static str, FuncRef> = FxHashMap::default();
            for ins in ins {
                let mut arg = |b: &mut FunctionBuilder, s: u32| -> Value {
                    if let Some(v) = values[s as usize] {
                        return v;
                    }
                    let v = slot_value(b, t, s as usize, pi, pw);
                    values[s as usize] = Some(v);
                    touched.push(s);
                    v
                };
                let a = arg(&mut b, ins.a);
                let v = match ins.op {
                    Op::Un(op) => match callee(ins.op) {
                        Some((name, ..)) => {
                            let f = func_ref(self.module, self.imports, &mut refs, &mut b, name);
                            call(&mut b, f, &[a])
                        }
                        None => unary(&mut b, op, a),
                    },
                    Op::Bin(op) => {
                        let c = arg(&mut b, ins.b);
                        match callee(ins.op) {
                            Some((name, ..)) => {
                                let f = func_ref(self.module, self.imports, &mut refs, &mut b, name);
                                call(&mut b, f, &[a, c])
                            }
                            None => binary(&mut b, op, a, c),
                        }
                    }
                    Op::Select => {
                        let (x, y) = (arg(&mut b, ins.b), arg(&mut b, ins.c));
                        let zero = b.ins().f64const(0.0);
                        let cond = b.ins().fcmp(FloatCC::NotEqual, a, zero);
                        b.ins().select(cond, x, y)
                    }
                    Op::Table(k) => {
                        let f = func_ref(self.module, self.imports, &mut refs, &mut b, "mbdc_table");
                        let table: &PPoly = &t.tables()[k as usize];
                        let p = b.ins().iconst(self.ptr, table as *const PPoly as i64);
                        call(&mut b, f, &[p, a])
                    }
                    Op::Field { field, which } => {
                        let (y, z) = (arg(&mut b, ins.b), arg(&mut b, ins.c));
                        let f = func_ref(self.module, self.imports, &mut refs, &mut b, "mbdc_field");
                        let data: &TurbSimField = &t.fields()[field as usize];
                        let p = b.ins().iconst(self.ptr, data as *const TurbSimField as i64);
                        let w = b.ins().iconst(types::I32, which as i64);
                        call(&mut b, f, &[p, w, a, y, z])
                    }
                };
                if values[ins.dst as usize].is_none() {
                    touched.push(ins.dst);
                }
                values[ins.dst as usize] = Some(v);
                defined.push(ins.dst);
            }
            // Values a later chunk or the outputs read go to the work array.
            defined.sort_unstable();
            defined.dedup();
            for &s in &defined {
                if last_read[s as usize] >= end {
                    let v = values[s as usize].expect("a defined slot has a value");
                    b.ins().store(mem(), v, pw, (8 * s as usize) as i32);
                }
            }
            b.ins().return_(&[]);
            b.seal_all_blocks();
            b.finalize();
        }
        for s in touched {
            values[s as usize] = None;
        }
        self.module.define_function(id, &mut ctx).map_err(codegen)?;
        self.module.clear_context(&mut ctx);
        Ok(())
    }

    /// The tape's entry point: `chunk_0(i, w); …; copy_0(i, w, o); …`, where the copies
    /// write `o[k]` = slot k, [`CHUNK`] outputs per function (Jacobians have thousands).
    fn entry(&mut self, t: &Tape, chunks: &[FuncId], id: FuncId) -> Result<(), JitError> {
        let mut copies = Vec::new();
        for (k, outs) in t.output_slots().chunks(CHUNK).enumerate() {
            let f = self.module.declare_anonymous_function(&self.signature(3)).map_err(codegen)?;
            self.define(f, 3, |b, _, p| {
                for (j, &s) in outs.iter().enumerate() {
                    let v = slot_value(b, t, s as usize, p[0], p[1]);
                    b.ins().store(mem(), v, p[2], (8 * (k * CHUNK + j)) as i32);
                }
            })?;
            copies.push(f);
        }
        self.define(id, 3, |b, module, p| {
            let calls: Vec<_> = chunks.iter().map(|c| (*c, 2)).chain(copies.iter().map(|c| (*c, 3))).collect();
            for (c, n) in calls {
                let f = module.declare_func_in_func(c, b.func);
                b.ins().call(f, &p[..n]);
            }
        })
    }

    /// Defines function `id` of `n` pointer parameters and one block, whose body `body`
    /// emits given the parameters.
    fn define(&mut self, id: FuncId, n: usize, body: impl FnOnce(&mut FunctionBuilder, &mut JITModule, &[Value])) -> Result<(), JitError> {
        let mut ctx = self.module.make_context();
        ctx.func.signature = self.signature(n);
        ctx.func.name = UserFuncName::user(0, id.as_u32());
        {
            let module = &mut *self.module;
            let mut b = FunctionBuilder::new(&mut ctx.func, &mut self.fcx);
            let block = b.create_block();
            b.append_block_params_for_function_params(block);
            b.switch_to_block(block);
            let p = b.block_params(block).to_vec();
            body(&mut b, module, &p);
            b.ins().return_(&[]);
            b.seal_all_blocks();
            b.finalize();
        }
        self.module.define_function(id, &mut ctx).map_err(codegen)?;
        self.module.clear_context(&mut ctx);
        Ok(())
    }
}

/// The value of slot `s` read fresh: an input from `i`, a constant, a temporary from `w`.
fn slot_value(b: &mut FunctionBuilder, t: &Tape, s: usize, i: Value, w: Value) -> Value {
    let (n_in, n_const) = (t.n_inputs(), t.consts().len());
    if s < n_in {
        b.ins().load(types::F64, mem(), i, (8 * s) as i32)
    } else if s < n_in + n_const {
        b.ins().f64const(t.consts()[s - n_in])
    } else {
        b.ins().load(types::F64, mem(), w, (8 * s) as i32)
    }
}

/// The reference to the wrapper `name` in the function being built (declared once per function).
fn func_ref(
    module: &mut JITModule,
    imports: &FxHashMap<&'static str, FuncId>,
    refs: &mut FxHashMap<&'static str, FuncRef>,
    b: &mut FunctionBuilder,
    name: &'static str,
) -> FuncRef {
    *refs.entry(name).or_insert_with(|| module.declare_func_in_func(imports[name], b.func))
}

/// The slots an instruction reads.
fn operands(ins: &Instr) -> impl Iterator<Item = u32> {
    let n = match ins.op {
        Op::Un(_) | Op::Table(_) => 1,
        Op::Bin(_) => 2,
        Op::Select | Op::Field { .. } => 3,
    };
    [ins.a, ins.b, ins.c].into_iter().take(n)
}

fn call(b: &mut FunctionBuilder, f: FuncRef, args: &[Value]) -> Value {
    let inst = b.ins().call(f, args);
    b.inst_results(inst)[0]
}

/// 1.0 where `cond` holds, else 0.0 (`bool_f64` of the op table).
fn b2f(b: &mut FunctionBuilder, cond: Value) -> Value {
    let (one, zero) = (b.ins().f64const(1.0), b.ins().f64const(0.0));
    b.ins().select(cond, one, zero)
}

/// The unary operations done by one instruction (as `UnOp::eval` defines them).
fn unary(b: &mut FunctionBuilder, op: UnOp, a: Value) -> Value {
    match op {
        UnOp::Neg => b.ins().fneg(a),
        UnOp::Abs => b.ins().fabs(a),
        UnOp::Sqrt => b.ins().sqrt(a),
        UnOp::Sign => {
            // 1 above 0, -1 below, else (0, -0 and NaN) +0: `op::sign`.
            let zero = b.ins().f64const(0.0);
            let (one, minus_one) = (b.ins().f64const(1.0), b.ins().f64const(-1.0));
            let gt = b.ins().fcmp(FloatCC::GreaterThan, a, zero);
            let lt = b.ins().fcmp(FloatCC::LessThan, a, zero);
            let neg = b.ins().select(lt, minus_one, zero);
            b.ins().select(gt, one, neg)
        }
        UnOp::Not => {
            let zero = b.ins().f64const(0.0);
            let eq = b.ins().fcmp(FloatCC::Equal, a, zero);
            b2f(b, eq)
        }
        _ => unreachable!("{op:?} is a call"),
    }
}

/// The binary operations done by one instruction. Comparisons are IEEE's: ordered for
/// `<`, `<=`, `==` (false with a NaN), unordered for `!=` (true with a NaN), as in Rust.
fn binary(b: &mut FunctionBuilder, op: BinOp, x: Value, y: Value) -> Value {
    let cmp = |b: &mut FunctionBuilder, cc| {
        let c = b.ins().fcmp(cc, x, y);
        b2f(b, c)
    };
    match op {
        BinOp::Add => b.ins().fadd(x, y),
        BinOp::Sub => b.ins().fsub(x, y),
        BinOp::Mul => b.ins().fmul(x, y),
        BinOp::Div => b.ins().fdiv(x, y),
        BinOp::Lt => cmp(b, FloatCC::LessThan),
        BinOp::Le => cmp(b, FloatCC::LessThanOrEqual),
        BinOp::Eq => cmp(b, FloatCC::Equal),
        BinOp::Ne => cmp(b, FloatCC::NotEqual),
        BinOp::And | BinOp::Or => {
            let zero = b.ins().f64const(0.0);
            let xa = b.ins().fcmp(FloatCC::NotEqual, x, zero);
            let ya = b.ins().fcmp(FloatCC::NotEqual, y, zero);
            let c = if op == BinOp::And { b.ins().band(xa, ya) } else { b.ins().bor(xa, ya) };
            b2f(b, c)
        }
        _ => unreachable!("{op:?} is a call"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::tape::Layout;
    use crate::eqn::{Dag, Var};

    /// Interpreter and Cranelift on the same tape and inputs: the same bits (two NaNs count
    /// as equal, their sign and payload being unspecified by IEEE 754).
    fn assert_same(t: &Tape, inputs: &[Vec<f64>]) {
        let code = compile(&[t]).unwrap();
        let entry = code.entry(t.name()).unwrap();
        let mut wi = vec![0.0; t.n_slots()];
        let mut wc = vec![0.0; t.n_slots()];
        t.init_work(&mut wi);
        let (mut oi, mut oc) = (vec![0.0; t.n_outputs()], vec![0.0; t.n_outputs()]);
        for x in inputs {
            t.eval(x, &mut wi, &mut oi);
            // SAFETY: the arrays have the tape's input, slot and output lengths.
            unsafe { entry(x.as_ptr(), wc.as_mut_ptr(), oc.as_mut_ptr()) };
            for (k, (a, c)) in oi.iter().zip(&oc).enumerate() {
                assert!(a.to_bits() == c.to_bits() || (a.is_nan() && c.is_nan()), "output {k} at {x:?}: {a:e} vs {c:e}");
            }
        }
    }

    /// Every unary and binary operation, selection and a table, on the values where
    /// implementations differ: signed zeros, infinities, NaN, the edges of asin and ln.
    #[test]
    fn every_operation_matches_the_interpreter_on_special_values() {
        let mut d = Dag::new();
        let (x, y) = (d.var(Var::Q(0)), d.var(Var::Q(1)));
        let table = d.table(Arc::new(PPoly::natural_spline(&[-1.0, 0.0, 0.5, 2.0], &[1.0, -2.0, 0.25, 3.0])));
        let mut roots: Vec<_> = UnOp::ALL.iter().map(|op| d.un(*op, x)).collect();
        roots.extend(BinOp::ALL.iter().map(|op| d.bin(*op, x, y)));
        roots.push(d.select(x, y, x));
        roots.push(d.lookup(table, x));
        let t = Tape::build("ops", &d, Layout { nq: 2, nu: 0, np: 0, nl: 0, nz: 0 }, &roots);
        let specials = [0.0, -0.0, 1.0, -1.0, 0.5, -2.5, 3.7, 1e300, -1e-310, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let inputs: Vec<Vec<f64>> = specials.iter().flat_map(|a| specials.iter().map(move |b| vec![0.0, *a, *b])).collect();
        assert_same(&t, &inputs);
    }

    /// A tape several chunks long whose values cross the chunk boundaries (each term reads
    /// the one before and one from about a chunk earlier), with constants and outputs that
    /// are inputs or constants themselves.
    #[test]
    fn long_tapes_split_into_chunks_compute_the_same() {
        let mut d = Dag::new();
        let x = d.var(Var::Q(0));
        let mut terms = vec![x];
        for k in 1..3 * CHUNK {
            // Factors below 1.1 and mostly below 1: the terms stay finite (about 5 at most).
            let c = d.constant(0.5 + (k % 7) as f64 * 0.1);
            let far = terms[k.saturating_sub(CHUNK + 7)];
            let m = d.mul(terms[k - 1], c);
            let s = d.sin(far);
            terms.push(d.add(m, s));
        }
        let half = d.constant(0.5);
        let roots = [terms[3 * CHUNK - 1], terms[CHUNK], x, half];
        let t = Tape::build("long", &d, Layout { nq: 1, nu: 0, np: 0, nl: 0, nz: 0 }, &roots);
        assert!(t.instrs().len() > 2 * CHUNK);
        assert_same(&t, &[vec![0.0, 0.3], vec![0.0, -1.7], vec![0.0, 1e-9]]);
    }
}
