//! The one operation table.
//!
//! Every operation the equations use is defined here once: its numeric meaning (used by
//! constant folding and by the tape interpreter) and its Rust spelling (used by the emitter).
//! Both back ends therefore compute with the same IEEE operations in the same order, which is
//! what makes their results bit-identical. Integer powers are expanded into multiplications
//! by the DAG rather than left to `powi`, whose result depends on how LLVM expands it.

/// Operations of one operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum UnOp {
    Neg,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Abs,
    Exp,
    Ln,
    /// -1, 0 or 1 (0 at 0, unlike `f64::signum`).
    Sign,
    /// Logical not: 1 if the operand is 0, else 0.
    Not,
}

/// Operations of two operands. Comparisons and logic return 1.0 (true) or 0.0 (false).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    /// Real power `a^b` (`f64::powf`).
    Pow,
    Min,
    Max,
    /// `atan2(a, b)` = angle of the point (b, a).
    Atan2,
    Lt,
    Le,
    Eq,
    Ne,
    And,
    Or,
}

impl UnOp {
    pub const ALL: &'static [UnOp] = &[
        UnOp::Neg,
        UnOp::Sin,
        UnOp::Cos,
        UnOp::Tan,
        UnOp::Asin,
        UnOp::Acos,
        UnOp::Atan,
        UnOp::Sqrt,
        UnOp::Abs,
        UnOp::Exp,
        UnOp::Ln,
        UnOp::Sign,
        UnOp::Not,
    ];

    #[inline(always)]
    pub fn eval(self, x: f64) -> f64 {
        match self {
            UnOp::Neg => -x,
            UnOp::Sin => x.sin(),
            UnOp::Cos => x.cos(),
            UnOp::Tan => x.tan(),
            UnOp::Asin => x.asin(),
            UnOp::Acos => x.acos(),
            UnOp::Atan => x.atan(),
            UnOp::Sqrt => x.sqrt(),
            UnOp::Abs => x.abs(),
            UnOp::Exp => x.exp(),
            UnOp::Ln => x.ln(),
            UnOp::Sign => sign(x),
            UnOp::Not => bool_f64(x == 0.0),
        }
    }

    /// The Rust expression computing this op on the expression `a`.
    pub fn rust(self, a: &str) -> String {
        match self {
            UnOp::Neg => format!("-{a}"),
            UnOp::Sin => format!("{a}.sin()"),
            UnOp::Cos => format!("{a}.cos()"),
            UnOp::Tan => format!("{a}.tan()"),
            UnOp::Asin => format!("{a}.asin()"),
            UnOp::Acos => format!("{a}.acos()"),
            UnOp::Atan => format!("{a}.atan()"),
            UnOp::Sqrt => format!("{a}.sqrt()"),
            UnOp::Abs => format!("{a}.abs()"),
            UnOp::Exp => format!("{a}.exp()"),
            UnOp::Ln => format!("{a}.ln()"),
            UnOp::Sign => format!("sign({a})"),
            UnOp::Not => format!("b2f({a} == 0.0)"),
        }
    }

    /// Name in the equation dump.
    pub fn name(self) -> &'static str {
        match self {
            UnOp::Neg => "neg",
            UnOp::Sin => "sin",
            UnOp::Cos => "cos",
            UnOp::Tan => "tan",
            UnOp::Asin => "asin",
            UnOp::Acos => "acos",
            UnOp::Atan => "atan",
            UnOp::Sqrt => "sqrt",
            UnOp::Abs => "abs",
            UnOp::Exp => "exp",
            UnOp::Ln => "ln",
            UnOp::Sign => "sign",
            UnOp::Not => "not",
        }
    }
}

impl BinOp {
    pub const ALL: &'static [BinOp] = &[
        BinOp::Add,
        BinOp::Sub,
        BinOp::Mul,
        BinOp::Div,
        BinOp::Pow,
        BinOp::Min,
        BinOp::Max,
        BinOp::Atan2,
        BinOp::Lt,
        BinOp::Le,
        BinOp::Eq,
        BinOp::Ne,
        BinOp::And,
        BinOp::Or,
    ];

    #[inline(always)]
    pub fn eval(self, a: f64, b: f64) -> f64 {
        match self {
            BinOp::Add => a + b,
            BinOp::Sub => a - b,
            BinOp::Mul => a * b,
            BinOp::Div => a / b,
            BinOp::Pow => a.powf(b),
            BinOp::Min => a.min(b),
            BinOp::Max => a.max(b),
            BinOp::Atan2 => a.atan2(b),
            BinOp::Lt => bool_f64(a < b),
            BinOp::Le => bool_f64(a <= b),
            BinOp::Eq => bool_f64(a == b),
            BinOp::Ne => bool_f64(a != b),
            BinOp::And => bool_f64(a != 0.0 && b != 0.0),
            BinOp::Or => bool_f64(a != 0.0 || b != 0.0),
        }
    }

    pub fn rust(self, a: &str, b: &str) -> String {
        match self {
            BinOp::Add => format!("{a} + {b}"),
            BinOp::Sub => format!("{a} - {b}"),
            BinOp::Mul => format!("{a} * {b}"),
            BinOp::Div => format!("{a} / {b}"),
            BinOp::Pow => format!("{a}.powf({b})"),
            BinOp::Min => format!("{a}.min({b})"),
            BinOp::Max => format!("{a}.max({b})"),
            BinOp::Atan2 => format!("{a}.atan2({b})"),
            BinOp::Lt => format!("b2f({a} < {b})"),
            BinOp::Le => format!("b2f({a} <= {b})"),
            BinOp::Eq => format!("b2f({a} == {b})"),
            BinOp::Ne => format!("b2f({a} != {b})"),
            BinOp::And => format!("b2f({a} != 0.0 && {b} != 0.0)"),
            BinOp::Or => format!("b2f({a} != 0.0 || {b} != 0.0)"),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "pow",
            BinOp::Min => "min",
            BinOp::Max => "max",
            BinOp::Atan2 => "atan2",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::And => "&&",
            BinOp::Or => "||",
        }
    }

    /// Infix operators print as `a + b`; the others as `name(a, b)`.
    pub fn is_infix(self) -> bool {
        !matches!(self, BinOp::Pow | BinOp::Min | BinOp::Max | BinOp::Atan2)
    }

    pub fn is_commutative(self) -> bool {
        matches!(self, BinOp::Add | BinOp::Mul | BinOp::Min | BinOp::Max | BinOp::Eq | BinOp::Ne | BinOp::And | BinOp::Or)
    }
}

/// `if c then a else b`, with both branches evaluated (no branch in the tape).
#[inline(always)]
pub fn select(c: f64, a: f64, b: f64) -> f64 {
    if c != 0.0 {
        a
    } else {
        b
    }
}

#[inline(always)]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[inline(always)]
pub fn bool_f64(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// The helper functions the emitted code needs, spelled exactly like the ones above.
pub const RUST_PRELUDE: &str = "#[inline(always)]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[inline(always)]
fn b2f(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

#[inline(always)]
fn select(c: f64, a: f64, b: f64) -> f64 {
    if c != 0.0 {
        a
    } else {
        b
    }
}
";

include!("ppoly_eval.rs");

/// The source of [`ppoly_eval`], copied into the emitted code.
pub const PPOLY_SOURCE: &str = include_str!("ppoly_eval.rs");

include!("field_eval.rs");

/// The source of [`field_eval`], copied into the emitted code.
pub const FIELD_SOURCE: &str = include_str!("field_eval.rs");
