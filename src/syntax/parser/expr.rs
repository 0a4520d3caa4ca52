//! Expressions and units: the Pratt parser over operators, postfix calls, fields and
//! indices, primaries and number literals.

use super::{pratt, unescape, Cx, Rule};
use crate::syntax::ast::*;
use pest::iterators::{Pair, Pairs};

impl Cx {
    pub(super) fn unit_expr(&self, p: Pair<Rule>) -> UnitExpr {
        let span = self.span(&p);
        let mut factors = Vec::new();
        self.unit_into(p, 1, &mut factors);
        UnitExpr { factors, span }
    }

    /// Flattens a unit expression into a product of powers; `sign` is -1 under a division.
    fn unit_into(&self, p: Pair<Rule>, sign: i32, out: &mut Vec<UnitFactor>) {
        let mut divide = false;
        let mut it = p.into_inner().peekable();
        while let Some(q) = it.next() {
            match q.as_rule() {
                Rule::unit_op => divide = q.as_str() == "/",
                Rule::unit_factor_first | Rule::unit_factor => {
                    let s = if divide { -sign } else { sign };
                    let inner: Vec<Pair<Rule>> = q.into_inner().collect();
                    if inner[0].as_rule() == Rule::unit_group {
                        self.unit_into(inner[0].clone(), s, out);
                    } else {
                        self.unit_atom(inner, s, out);
                    }
                }
                // Inside a group the first unit and its exponent stand bare.
                Rule::known_unit | Rule::unit_name => {
                    let s = if divide { -sign } else { sign };
                    let mut inner = vec![q];
                    if it.peek().is_some_and(|n| n.as_rule() == Rule::unit_exponent) {
                        inner.push(it.next().unwrap());
                    }
                    self.unit_atom(inner, s, out);
                }
                Rule::unit_exponent => {}
                r => unreachable!("unit rule {r:?}"),
            }
        }
    }

    /// A unit name with its optional exponent.
    fn unit_atom(&self, pairs: Vec<Pair<Rule>>, sign: i32, out: &mut Vec<UnitFactor>) {
        let mut it = pairs.into_iter();
        let name = self.ident(it.next().unwrap());
        let exponent = it.next();
        let exponent = match exponent {
            Some(e) => e.into_inner().next().unwrap().as_str().parse::<i32>().unwrap_or(i32::MAX),
            None => 1,
        };
        out.push(UnitFactor { name, exponent: exponent.saturating_mul(sign) });
    }

    pub(super) fn expr(&self, p: Pair<Rule>) -> Expr {
        debug_assert_eq!(p.as_rule(), Rule::expr);
        self.pratt_expr(p.into_inner())
    }

    fn pratt_expr(&self, pairs: Pairs<Rule>) -> Expr {
        pratt()
            .map_primary(|p| self.postfix_expr(p))
            .map_prefix(|op, rhs| {
                let span = self.span(&op).to(rhs.span);
                let op = if op.as_rule() == Rule::neg { UnOp::Neg } else { UnOp::Not };
                Expr { kind: ExprKind::Unary { op, operand: Box::new(rhs) }, span }
            })
            .map_infix(|lhs, op, rhs| {
                let op = match op.as_rule() {
                    Rule::add => BinOp::Add,
                    Rule::sub => BinOp::Sub,
                    Rule::mul => BinOp::Mul,
                    Rule::div => BinOp::Div,
                    Rule::pow => BinOp::Pow,
                    Rule::eq => BinOp::Eq,
                    Rule::ne => BinOp::Ne,
                    Rule::lt => BinOp::Lt,
                    Rule::le => BinOp::Le,
                    Rule::gt => BinOp::Gt,
                    Rule::ge => BinOp::Ge,
                    Rule::and => BinOp::And,
                    Rule::or => BinOp::Or,
                    Rule::at_op => BinOp::At,
                    r => unreachable!("infix {r:?}"),
                };
                let span = lhs.span.to(rhs.span);
                Expr { kind: ExprKind::Binary { op, lhs: Box::new(lhs), rhs: Box::new(rhs) }, span }
            })
            .parse(pairs)
    }

    fn postfix_expr(&self, p: Pair<Rule>) -> Expr {
        debug_assert_eq!(p.as_rule(), Rule::postfix_expr);
        let mut it = p.into_inner();
        let mut e = self.primary(it.next().unwrap());
        for q in it {
            let qspan = self.span(&q);
            let span = e.span.to(qspan);
            e = match q.as_rule() {
                Rule::field => {
                    let field = self.ident(q.into_inner().next().unwrap());
                    Expr { kind: ExprKind::Field { base: Box::new(e), field }, span }
                }
                Rule::index => {
                    let index = self.expr(q.into_inner().next().unwrap());
                    Expr { kind: ExprKind::Index { base: Box::new(e), index: Box::new(index) }, span }
                }
                Rule::call_args => {
                    let args = self.args(q);
                    Expr { kind: ExprKind::Call { callee: Box::new(e), args }, span }
                }
                r => unreachable!("postfix {r:?}"),
            };
        }
        e
    }

    fn primary(&self, p: Pair<Rule>) -> Expr {
        let span = self.span(&p);
        let kind = match p.as_rule() {
            Rule::paren_quantity => {
                let mut it = p.into_inner();
                let inner = it.next().unwrap();
                let e = self.expr(inner.into_inner().next().unwrap());
                return match it.next() {
                    None => e,
                    Some(u) => {
                        // `(expr) unit` is `expr × 1 unit`.
                        let unit = self.unit_expr(u);
                        let one = Expr { kind: ExprKind::Number { value: 1.0, unit: Some(unit.clone()) }, span: unit.span };
                        Expr { kind: ExprKind::Binary { op: BinOp::Mul, lhs: Box::new(e), rhs: Box::new(one) }, span }
                    }
                };
            }
            Rule::quantity => {
                let mut it = p.into_inner();
                let n = it.next().unwrap();
                let value = parse_number(n.as_str());
                let unit = it.next().map(|u| self.unit_expr(u));
                ExprKind::Number { value, unit }
            }
            Rule::vector_quantity => {
                let mut it = p.into_inner();
                let v = it.next().unwrap();
                let elems = v.into_inner().map(|e| self.expr(e)).collect();
                let unit = it.next().map(|u| self.unit_expr(u));
                ExprKind::Vector { elems, unit }
            }
            Rule::boolean => ExprKind::Bool(p.as_str() == "true"),
            Rule::string => ExprKind::Str(unescape(p.into_inner().next().unwrap().as_str())),
            Rule::path => ExprKind::Path(p.into_inner().map(|i| self.ident(i)).collect()),
            Rule::record_lit => {
                let fields = p
                    .into_inner()
                    .map(|f| {
                        let mut it = f.into_inner();
                        let k = self.ident(it.next().unwrap());
                        let v = self.expr(it.next().unwrap());
                        (k, v)
                    })
                    .collect();
                ExprKind::Record(fields)
            }
            Rule::mesh_expr => {
                let mut it = p.into_inner();
                it.next(); // kw_mesh
                ExprKind::Mesh(self.block(it.next().unwrap()))
            }
            Rule::if_expr => {
                let mut it = p.into_inner();
                it.next(); // kw_if
                let cond = self.expr(it.next().unwrap());
                let then = self.expr(it.next().unwrap());
                it.next(); // kw_else
                let o = it.next().unwrap();
                let otherwise = if o.as_rule() == Rule::if_expr {
                    let sp = self.span(&o);
                    let mut e = self.primary(o);
                    e.span = sp;
                    e
                } else {
                    self.expr(o)
                };
                ExprKind::If { cond: Box::new(cond), then: Box::new(then), otherwise: Box::new(otherwise) }
            }
            r => unreachable!("primary {r:?}"),
        };
        Expr { kind, span }
    }
}

/// Parses a number literal; `_` separators are ignored. A literal too large for an `f64`
/// becomes infinity and one so small that it would read as 0 becomes NaN; `sema` reports both
/// (E0102).
fn parse_number(s: &str) -> f64 {
    let clean: String = s.chars().filter(|c| *c != '_').collect();
    let v = clean.parse::<f64>().unwrap_or(f64::NAN);
    let mantissa = clean.split(['e', 'E']).next().unwrap_or("");
    if v == 0.0 && mantissa.chars().any(|c| c.is_ascii_digit() && c != '0') {
        return f64::NAN;
    }
    v
}
