//! Arithmetic on values: negation and `not`, `+ - * / ^` with their dimension checks,
//! comparisons, `and`/`or` and `body @ offset`.

use crate::diag::{Code, Diagnostic};
use crate::eqn::{BinOp, Dag, NodeId, UnOp};
use crate::sema::eval::{Elaborator, Reported, R};
use crate::sema::hir::PointRef;
use crate::sema::units::Dim;
use crate::sema::value::{unify, Entity, Value};
use crate::source::Span;
use crate::syntax::ast;

impl Elaborator<'_> {
    pub(super) fn unary(&mut self, op: ast::UnOp, v: Value, span: Span, whole: Span) -> R<Value> {
        match (op, &v) {
            (ast::UnOp::Neg, Value::Num(..) | Value::Vector(..) | Value::Matrix(..)) => Ok(self.map_nodes(v, |d, n| d.neg(n))),
            (ast::UnOp::Not, Value::Bool(n)) => Ok(Value::Bool(self.dag.un(UnOp::Not, *n))),
            _ => {
                let what = if op == ast::UnOp::Neg { "negate" } else { "apply `!` to" };
                Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, format!("cannot {what} {}", v.describe()))
                        .at(span, "this value")
                        .also(whole, "in this expression"),
                ))
            }
        }
    }

    pub(super) fn mismatch(&mut self, op: ast::BinOp, a: &Value, b: &Value, sa: Span, sb: Span) -> Reported {
        let (da, db) = (a.dim().unwrap_or(Dim::NONE), b.dim().unwrap_or(Dim::NONE));
        self.error(
            Diagnostic::error(
                Code::DimensionMismatch,
                format!("cannot apply `{}` to {} and {}", op.symbol(), da.describe(), db.describe()),
            )
            .at(sb, format!("this is {}", db.describe()))
            .also(sa, format!("this is {}", da.describe()))
            .hint("both sides of `+`, `-` and comparisons must have the same dimension; check the units"),
        )
    }

    fn type_error(&mut self, op: ast::BinOp, a: &Value, b: &Value, sa: Span, sb: Span) -> Reported {
        self.error(
            Diagnostic::error(Code::TypeMismatch, format!("cannot apply `{}` to {} and {}", op.symbol(), a.describe(), b.describe()))
                .at(sb, b.describe())
                .also(sa, a.describe()),
        )
    }

    pub fn binary(&mut self, op: ast::BinOp, a: Value, b: Value, sa: Span, sb: Span) -> R<Value> {
        use ast::BinOp as B;
        match op {
            B::Add | B::Sub => self.add_sub(op, a, b, sa, sb),
            B::Mul => self.mul(op, a, b, sa, sb),
            B::Div => self.div(op, a, b, sa, sb),
            B::Pow => self.pow(op, a, b, sa, sb),
            B::Eq | B::Ne | B::Lt | B::Le | B::Gt | B::Ge => {
                let (Value::Num(x, _), Value::Num(y, _)) = (&a, &b) else { return Err(self.type_error(op, &a, &b, sa, sb)) };
                unify(&self.dag, &a, &b).ok_or_else(|| self.mismatch(op, &a, &b, sa, sb))?;
                let (x, y) = (*x, *y);
                let n = match op {
                    B::Eq => self.dag.bin(BinOp::Eq, x, y),
                    B::Ne => self.dag.bin(BinOp::Ne, x, y),
                    B::Lt => self.dag.bin(BinOp::Lt, x, y),
                    B::Le => self.dag.bin(BinOp::Le, x, y),
                    B::Gt => self.dag.bin(BinOp::Lt, y, x),
                    _ => self.dag.bin(BinOp::Le, y, x),
                };
                Ok(Value::Bool(n))
            }
            B::And | B::Or => {
                let (Value::Bool(x), Value::Bool(y)) = (&a, &b) else {
                    let (bad, sp) = if matches!(a, Value::Bool(_)) { (&b, sb) } else { (&a, sa) };
                    return Err(self.error(
                        Diagnostic::error(Code::NotBoolean, format!("`{}` needs booleans, found {}", op.symbol(), bad.describe()))
                            .at(sp, "not a boolean"),
                    ));
                };
                let bop = if op == B::And { BinOp::And } else { BinOp::Or };
                Ok(Value::Bool(self.dag.bin(bop, *x, *y)))
            }
            B::At => {
                let Value::Entity(Entity::Body(body)) = a else {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("`@` needs a body on its left, found {}", a.describe()))
                            .at(sa, "not a body"),
                    ));
                };
                let offset = self.expect_vec3(b, Dim::LENGTH, sb, None)?;
                Ok(Value::Point(PointRef { body, offset }))
            }
        }
    }

    /// `a + b` and `a - b`: numbers, vectors of one length or matrices of one size, in one dimension.
    fn add_sub(&mut self, op: ast::BinOp, a: Value, b: Value, sa: Span, sb: Span) -> R<Value> {
        use ast::BinOp as B;
        let bop = if op == B::Add { BinOp::Add } else { BinOp::Sub };
        let dim = match (&a, &b) {
            (Value::Num(..), Value::Num(..)) | (Value::Vector(..), Value::Vector(..)) | (Value::Matrix(..), Value::Matrix(..)) => {
                unify(&self.dag, &a, &b).ok_or_else(|| self.mismatch(op, &a, &b, sa, sb))?
            }
            _ => return Err(self.type_error(op, &a, &b, sa, sb)),
        };
        match (a, b) {
            (Value::Num(x, _), Value::Num(y, _)) => Ok(Value::Num(self.dag.bin(bop, x, y), dim)),
            (Value::Vector(x, _), Value::Vector(y, _)) => {
                let (x, y) = self.same_len(x, y, sa, sb)?;
                Ok(Value::Vector(x.iter().zip(&y).map(|(p, q)| self.dag.bin(bop, *p, *q)).collect(), dim))
            }
            (Value::Matrix(x, _), Value::Matrix(y, _)) => {
                if x.len() != y.len() || x[0].len() != y[0].len() {
                    return Err(self.error(
                        Diagnostic::error(Code::LengthMismatch, "matrices of different sizes")
                            .at(sb, "this matrix")
                            .also(sa, "and this one"),
                    ));
                }
                let m = x.iter().zip(&y).map(|(r, s)| r.iter().zip(s).map(|(p, q)| self.dag.bin(bop, *p, *q)).collect()).collect();
                Ok(Value::Matrix(m, dim))
            }
            _ => unreachable!(),
        }
    }

    /// `a * b`: scaling, matrix times vector and matrix times matrix, multiplying the dimensions.
    fn mul(&mut self, op: ast::BinOp, a: Value, b: Value, sa: Span, sb: Span) -> R<Value> {
        let (Some(da), Some(db)) = (a.dim(), b.dim()) else { return Err(self.type_error(op, &a, &b, sa, sb)) };
        let dim = da
            .times(db)
            .ok_or_else(|| self.error(Diagnostic::error(Code::BadPower, "dimension exponent overflow").at(sa.to(sb), "here")))?;
        match (a, b) {
            (Value::Num(x, _), Value::Num(y, _)) => Ok(Value::Num(self.dag.mul(x, y), dim)),
            (Value::Num(s, _), v @ (Value::Vector(..) | Value::Matrix(..)))
            | (v @ (Value::Vector(..) | Value::Matrix(..)), Value::Num(s, _)) => Ok(self.scale(v, s, dim)),
            (Value::Matrix(m, _), Value::Vector(v, _)) => {
                if m[0].len() != v.len() {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::LengthMismatch,
                            format!("cannot multiply a {}×{} matrix by a {}-vector", m.len(), m[0].len(), v.len()),
                        )
                        .at(sb, "this vector")
                        .also(sa, "this matrix"),
                    ));
                }
                let out = m
                    .iter()
                    .map(|row| {
                        let terms: Vec<NodeId> = row.iter().zip(&v).map(|(p, q)| self.dag.mul(*p, *q)).collect();
                        self.dag.sum(terms)
                    })
                    .collect();
                Ok(Value::Vector(out, dim))
            }
            (Value::Matrix(x, _), Value::Matrix(y, _)) => {
                if x[0].len() != y.len() {
                    return Err(self.error(
                        Diagnostic::error(Code::LengthMismatch, "matrix sizes do not match for a product")
                            .at(sb, "this matrix")
                            .also(sa, "and this one"),
                    ));
                }
                let cols = y[0].len();
                let mut out = Vec::new();
                for row in &x {
                    let mut r = Vec::new();
                    for j in 0..cols {
                        let terms: Vec<NodeId> = row.iter().zip(&y).map(|(p, yrow)| self.dag.mul(*p, yrow[j])).collect();
                        r.push(self.dag.sum(terms));
                    }
                    out.push(r);
                }
                Ok(Value::Matrix(out, dim))
            }
            (a @ Value::Vector(..), b @ Value::Vector(..)) => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "cannot multiply two vectors with `*`")
                    .at(sa.to(sb), "vector * vector")
                    .also(sb, b.describe())
                    .also(sa, a.describe())
                    .hint("use `dot(a, b)` or `cross(a, b)`"),
            )),
            (a, b) => Err(self.type_error(op, &a, &b, sa, sb)),
        }
    }

    /// `a / b`: a number, vector or matrix divided by a number that is not a constant zero.
    fn div(&mut self, op: ast::BinOp, a: Value, b: Value, sa: Span, sb: Span) -> R<Value> {
        let Value::Num(y, db) = b else { return Err(self.type_error(op, &a, &b, sa, sb)) };
        let Some(da) = a.dim() else { return Err(self.type_error(op, &a, &b, sa, sb)) };
        if self.dag.as_const(y) == Some(0.0) {
            return Err(self.error(Diagnostic::error(Code::NonFinite, "division by zero").at(sb, "this is zero")));
        }
        let dim =
            da.per(db).ok_or_else(|| self.error(Diagnostic::error(Code::BadPower, "dimension exponent overflow").at(sa.to(sb), "here")))?;
        Ok(match a {
            Value::Num(x, _) => Value::Num(self.dag.div(x, y), dim),
            v => {
                let mut v = self.map_nodes(v, |d, n| d.div(n, y));
                if let Value::Vector(_, d) | Value::Matrix(_, d) = &mut v {
                    *d = dim;
                }
                v
            }
        })
    }

    /// `a ^ b`: a dimensionless exponent, and a constant one when the base has a unit.
    fn pow(&mut self, op: ast::BinOp, a: Value, b: Value, sa: Span, sb: Span) -> R<Value> {
        let (Value::Num(x, da), Value::Num(e, de)) = (&a, &b) else { return Err(self.type_error(op, &a, &b, sa, sb)) };
        if !de.is_dimensionless() {
            return Err(self.error(
                Diagnostic::error(Code::BadPower, format!("an exponent must be dimensionless, found {}", de.describe()))
                    .at(sb, "exponent with a unit"),
            ));
        }
        if da.is_dimensionless() {
            return Ok(Value::Num(self.dag.bin(BinOp::Pow, *x, *e), *da));
        }
        let Some(ev) = self.dag.as_const(*e) else {
            return Err(self.error(
                Diagnostic::error(Code::BadPower, "the power of a quantity with a unit must be a constant")
                    .at(sb, "this exponent is not known at compile time")
                    .also(sa, format!("base is {}", da.describe())),
            ));
        };
        let dim = if ev.fract() == 0.0 {
            da.powi(ev as i32)
        } else if (ev * 2.0).fract() == 0.0 {
            da.root(2).and_then(|r| r.powi((ev * 2.0) as i32))
        } else {
            None
        };
        let Some(dim) = dim else {
            return Err(self.error(
                Diagnostic::error(Code::BadPower, format!("{} cannot be raised to the power {ev}", da.describe()))
                    .at(sb, "the result would have fractional units")
                    .also(sa, "this quantity"),
            ));
        };
        Ok(Value::Num(self.dag.bin(BinOp::Pow, *x, *e), dim))
    }

    fn same_len(&mut self, x: Vec<NodeId>, y: Vec<NodeId>, sa: Span, sb: Span) -> R<(Vec<NodeId>, Vec<NodeId>)> {
        if x.len() == y.len() {
            return Ok((x, y));
        }
        // A planar 2-vector meets a 3-vector: pad with zero.
        let planar = self.current_planar();
        if planar && x.len().max(y.len()) == 3 && x.len().min(y.len()) == 2 {
            let pad = |mut v: Vec<NodeId>| {
                v.resize(3, Dag::ZERO);
                v
            };
            return Ok((pad(x), pad(y)));
        }
        Err(self.error(
            Diagnostic::error(Code::LengthMismatch, format!("vectors of different lengths ({} and {})", x.len(), y.len()))
                .at(sb, format!("{} elements", y.len()))
                .also(sa, format!("{} elements", x.len())),
        ))
    }
}
