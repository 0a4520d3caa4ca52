//! Evaluation of expressions: literals and units, vectors and matrices, fields, indices, calls
//! of user functions, `if`; the arithmetic with its dimension checks is in `arith`.

mod arith;

use super::eval::{Args, CallArg, Cx, Elaborator, Reported, BUILTIN_VALUES, R};
use super::units::{self, Dim};
use super::value::{is_bare_zero, unify, Callable, Value};
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::eqn::{Dag, NodeId};
use crate::source::Span;
use crate::syntax::ast::{self, Expr, ExprKind, Ident};

impl Elaborator<'_> {
    /// Evaluates an expression.
    pub fn eval(&mut self, e: &Expr, cx: &Cx) -> R<Value> {
        self.evaluation_steps += 1;
        if self.over_limit || self.evaluation_steps > self.limits.evaluation_steps {
            let limit = self.limits.evaluation_steps;
            return Err(self.over_limit(
                "evaluation_steps",
                limit,
                format!("compiling this model evaluates more than {limit} expressions"),
                e.span,
                "evaluation stopped here",
            ));
        }
        match &e.kind {
            ExprKind::Number { value, unit } => self.number(*value, unit.as_ref(), e.span, cx),
            ExprKind::Vector { elems, unit } => self.vector_expr(elems, unit.as_ref(), e.span, cx),
            ExprKind::Bool(b) => Ok(Value::Bool(if *b { Dag::ONE } else { Dag::ZERO })),
            ExprKind::Str(s) => Ok(Value::Str(s.clone())),
            ExprKind::Path(segs) => self.path(segs, cx),
            ExprKind::Unary { op, operand } => {
                let v = self.eval(operand, cx)?;
                self.unary(*op, v, operand.span, e.span)
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let a = self.eval(lhs, cx);
                let b = self.eval(rhs, cx);
                let (a, b) = (a?, b?);
                self.binary(*op, a, b, lhs.span, rhs.span)
            }
            ExprKind::Call { callee, args } => self.call(callee, args, cx, e.span),
            ExprKind::Field { base, field } => {
                let v = self.eval(base, cx)?;
                self.field(v, field, base.span, cx)
            }
            ExprKind::Index { base, index } => self.index(base, index, e.span, cx),
            ExprKind::If { cond, then, otherwise } => self.if_expr(cond, then, otherwise, cx),
            ExprKind::Record(fields) => self.record(fields, cx),
            ExprKind::Mesh(block) => self.mesh_block(block, e.span, cx),
        }
    }

    /// Evaluates a number literal, with its unit if it has one.
    fn number(&mut self, value: f64, unit: Option<&ast::UnitExpr>, span: Span, cx: &Cx) -> R<Value> {
        if !value.is_finite() {
            let (what, label) =
                if value.is_nan() { ("too small", "would be read as 0") } else { ("too large", "does not fit a 64-bit float") };
            return Err(self.error(
                Diagnostic::error(Code::BadNumber, format!("number literal is {what}"))
                    .at(span, label)
                    .note("64-bit floats hold magnitudes from about 1e-308 to 1e308"),
            ));
        }
        let (factor, dim) = match unit {
            Some(u) => {
                self.warn_unit_names(u, span, cx);
                self.unit(u).inspect_err(|_| self.hint_multiplication(u, cx))?
            }
            None => (1.0, Dim::NONE),
        };
        Ok(Value::Num(self.dag.constant(value * factor), dim))
    }

    /// Evaluates a vector literal, applying a unit written after it to every element.
    fn vector_expr(&mut self, elems: &[Expr], unit: Option<&ast::UnitExpr>, span: Span, cx: &Cx) -> R<Value> {
        let mut vals = Vec::new();
        let mut failed = false;
        for el in elems {
            match self.eval(el, cx) {
                Ok(v) => vals.push((v, el.span)),
                Err(_) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        if let Some(u) = unit {
            if let Some((v, sp)) = vals.iter().find(|(v, _)| !is_bare_zero(&self.dag, v) && v.dim().is_some_and(|d| !d.is_dimensionless()))
            {
                let d = v.dim().unwrap_or(Dim::NONE);
                return Err(self.error(
                    Diagnostic::error(
                        Code::DimensionMismatch,
                        "a unit after a vector applies to every element, but an element already has a unit",
                    )
                    .at(u.span, "unit for the whole vector")
                    .also(*sp, format!("this element is {}", d.describe()))
                    .hint("write units either on the elements or after the vector, not both"),
                ));
            }
        }
        let v = self.vector_literal(vals, span)?;
        match unit {
            None => Ok(v),
            Some(u) => {
                let (factor, dim) = self.unit(u)?;
                let f = self.dag.constant(factor);
                Ok(self.scale(v, f, dim))
            }
        }
    }

    /// Evaluates `base[index]`: an element declared in a `for` loop, or an element of a value.
    fn index(&mut self, base: &Expr, index: &Expr, span: Span, cx: &Cx) -> R<Value> {
        // `link[i]`: an element declared in a `for` loop (of this model or component, or of
        // an instance: `gear.link[i]`).
        let mut looped = None;
        if let Some(v) = self.indexed_local(base, index, cx)? {
            return Ok(v);
        }
        if let ExprKind::Path(segs) = &base.kind {
            let local = cx.env.iter().any(|(n, _)| *n == segs[0].name);
            if let (1, Some(m), false) = (segs.len(), cx.model, local) {
                let full = format!("{}{}", self.prefix(m, cx.instance), segs[0].name);
                if self.models[m].indexed.contains(&full) {
                    looped = Some(full);
                }
            }
        } else if let ExprKind::Field { .. } = &base.kind {
            looped = self.instance_indexed(base, cx)?;
        }
        if let (Some(base_name), Some(m)) = (looped, cx.model) {
            let i = self.const_index(index, cx)?;
            let name = format!("{base_name}[{i}]");
            return match self.model_lookup(m, &name, span)? {
                Some(v) => self.output_as_value(v, cx),
                None => {
                    let range = self.models[m].index_range(&base_name);
                    Err(self.error(
                        Diagnostic::error(Code::BadIndex, format!("there is no `{name}`"))
                            .at(index.span, format!("index {i} is out of range"))
                            .maybe_hint(range.map(|(lo, hi)| format!("`{base_name}` is declared for indices {lo}..={hi}"))),
                    ))
                }
            };
        }
        let v = self.eval(base, cx)?;
        let i = self.const_index(index, cx)?;
        self.index_value(v, i, base.span, index.span)
    }

    /// `n[i]`: a name declared with an index in a `mesh` block (a node), when `n` has such
    /// names among the local ones.
    fn indexed_local(&mut self, base: &Expr, index: &Expr, cx: &Cx) -> R<Option<Value>> {
        let ExprKind::Path(segs) = &base.kind else { return Ok(None) };
        let prefix = format!("{}[", segs[0].name);
        if segs.len() != 1 || cx.env.iter().any(|(n, _)| *n == segs[0].name) || !cx.env.iter().any(|(n, _)| n.starts_with(&prefix)) {
            return Ok(None);
        }
        let i = self.const_index(index, cx)?;
        let name = format!("{prefix}{i}]");
        match cx.env.iter().rev().find(|(n, _)| *n == name) {
            Some((_, v)) => Ok(Some(v.clone())),
            None => Err(self.error(
                Diagnostic::error(Code::UnknownMeshNode, format!("the mesh has no node `{name}`"))
                    .at(index.span, format!("index {i} is not declared"))
                    .hint("declare it before it is used: `node n[i] = …` in a `for` loop"),
            )),
        }
    }

    /// Evaluates `if`: only the taken branch when the condition is a constant, else both, joined by a select.
    fn if_expr(&mut self, cond: &Expr, then: &Expr, otherwise: &Expr, cx: &Cx) -> R<Value> {
        let c = self.eval(cond, cx)?;
        let Value::Bool(cn) = c else {
            return Err(self.error(
                Diagnostic::error(Code::NotBoolean, format!("the condition is {}, not a boolean", c.describe()))
                    .at(cond.span, "expected a comparison such as `t < 1 s`"),
            ));
        };
        if let Some(cv) = self.dag.as_const(cn) {
            return if cv != 0.0 { self.eval(then, cx) } else { self.eval(otherwise, cx) };
        }
        let a = self.eval(then, cx)?;
        let b = self.eval(otherwise, cx)?;
        self.select(cn, a, b, then.span, otherwise.span)
    }

    /// Evaluates a record literal, refusing a field given twice.
    fn record(&mut self, fields: &[(Ident, Expr)], cx: &Cx) -> R<Value> {
        let mut out: Vec<(String, Value)> = Vec::new();
        for (k, v) in fields {
            if out.iter().any(|(n, _)| *n == k.name) {
                return Err(self.error(
                    Diagnostic::error(Code::DuplicateProperty, format!("field `{}` given twice", k.name)).at(k.span, "again here"),
                ));
            }
            let v = self.eval(v, cx)?;
            out.push((k.name.clone(), v));
        }
        Ok(Value::Record(out))
    }

    /// Is `name` defined by the user where `cx` evaluates (a local, a model element, a file
    /// item or import)? Looks only; evaluates nothing.
    fn is_user_name(&self, name: &str, cx: &Cx) -> bool {
        cx.env.iter().any(|(n, _)| n == name)
            || cx.model.is_some_and(|m| self.models[m].names.contains_key(&format!("{}{name}", self.prefix(m, cx.instance))))
            || cx.model.zip(cx.instance).is_some_and(|(m, k)| self.models[m].instances[k].args.iter().any(|a| a.param.name.name == name))
            || self.scopes[cx.module].items.contains_key(name)
            || self.scopes[cx.module].imports.contains_key(name)
    }

    /// W0301: `3 m * h` reads `h` as the hour even when a parameter `h` exists. Only units
    /// that are also common names of quantities (h, g, L, K, …) are reported: `kg*m^2` next to
    /// a mass `m` is plainly the metre.
    fn warn_unit_names(&mut self, u: &ast::UnitExpr, whole: Span, cx: &Cx) {
        const SI: &[&str] = &["m", "s", "N", "Pa", "J", "W", "Hz", "rad", "bar"];
        for (i, f) in u.factors.iter().enumerate().skip(1) {
            let n = f.name.name.as_str();
            let si =
                n == "kg" || SI.contains(&n) || units::PREFIXES.iter().any(|(p, _)| n.strip_prefix(p).is_some_and(|r| SI.contains(&r)));
            if !si && self.is_user_name(n, cx) {
                let unit = f.name.name.clone();
                // The quantity as written up to the unit factor before this one.
                let before = Span { file: whole.file, start: whole.start, end: u.factors[i - 1].name.span.end };
                let quantity = self.sources.snippet(before).trim_end().trim_end_matches('(').trim_end().to_string();
                self.diagnose(
                    Diagnostic::warning(Code::UnitShadowsName, format!("`{unit}` is read as a unit here, not as your `{unit}`"))
                        .at(f.name.span, format!("the unit `{unit}`"))
                        .note("after a number, `*` and `/` followed by a unit name continue the unit")
                        .hint(format!("to multiply by the value `{unit}`, write `({quantity}) * {unit}`")),
                );
            }
        }
    }

    /// For an unknown first unit that is a visible name (`2 pi`), suggest multiplying.
    fn hint_multiplication(&mut self, u: &ast::UnitExpr, cx: &Cx) {
        let name = &u.factors[0].name.name;
        let known = self.is_user_name(name, cx) || BUILTIN_VALUES.contains(&name.as_str());
        if let (true, Some(d)) = (known, self.diags.list.last_mut()) {
            if d.code == Code::UnknownUnit {
                d.hints = vec![format!("to multiply by `{name}`, write `* {name}`")];
            }
        }
    }

    /// Factor and dimension of a unit expression (E0103 for unknown units).
    pub fn unit(&mut self, u: &ast::UnitExpr) -> R<(f64, Dim)> {
        let factors: Vec<(&str, i32)> = u.factors.iter().map(|f| (f.name.name.as_str(), f.exponent)).collect();
        match units::evaluate(&factors) {
            Ok(u) => Ok((u.factor, u.dim)),
            Err(units::UnitError::Unknown { index, suggestion }) => {
                let f = &u.factors[index];
                let mut d = Diagnostic::error(Code::UnknownUnit, format!("unknown unit `{}`", f.name.name))
                    .at(f.name.span, "not a unit mbdc knows");
                d = match suggestion {
                    Some(s) => d.hint(format!("did you mean `{s}`?")),
                    None => d.hint("see the unit table in docs/language.md"),
                };
                if (f.name.name.ends_with('g') && f.name.name != "kg") || f.name.name.starts_with("gram") {
                    d = d.note("masses are written in kg (or lb, slug); `g` alone is the unit of standard gravity, 9.80665 m/s^2");
                }
                if index == 0 {
                    d = d.note("a name right after a number is read as its unit; multiply explicitly with `*`");
                }
                Err(self.error(d))
            }
            Err(units::UnitError::Overflow) => {
                Err(self.error(Diagnostic::error(Code::BadPower, "unit exponent too large").at(u.span, "in this unit")))
            }
        }
    }

    fn vector_literal(&mut self, vals: Vec<(Value, Span)>, span: Span) -> R<Value> {
        if vals.is_empty() {
            return Err(self.error(Diagnostic::error(Code::LengthMismatch, "empty vector").at(span, "a vector needs at least one element")));
        }
        if vals.iter().all(|(v, _)| matches!(v, Value::Num(..))) {
            let mut dim: Option<(Dim, Span)> = None;
            let mut nodes = Vec::new();
            for (v, sp) in &vals {
                let Value::Num(n, d) = v else { unreachable!() };
                nodes.push(*n);
                if is_bare_zero(&self.dag, v) {
                    continue;
                }
                match dim {
                    None => dim = Some((*d, *sp)),
                    Some((d0, sp0)) if !d0.compatible(*d) => {
                        return Err(self.error(
                            Diagnostic::error(Code::DimensionMismatch, "vector elements have different dimensions")
                                .at(*sp, format!("this is {}", d.describe()))
                                .also(sp0, format!("this is {}", d0.describe()))
                                .hint("every element of a vector must have the same dimension"),
                        ));
                    }
                    _ => {}
                }
            }
            return Ok(Value::Vector(nodes, dim.map_or(Dim::NONE, |d| d.0)));
        }
        if vals.iter().all(|(v, _)| matches!(v, Value::Vector(..))) {
            let len = match &vals[0].0 {
                Value::Vector(v, _) => v.len(),
                _ => unreachable!(),
            };
            let mut rows = Vec::new();
            let mut dim: Option<Dim> = None;
            for (v, sp) in &vals {
                let Value::Vector(r, d) = v else { unreachable!() };
                if r.len() != len {
                    return Err(self.error(
                        Diagnostic::error(Code::LengthMismatch, "matrix rows have different lengths")
                            .at(*sp, format!("this row has {} elements, the first has {len}", r.len())),
                    ));
                }
                if !is_bare_zero(&self.dag, v) {
                    match dim {
                        None => dim = Some(*d),
                        Some(d0) if !d0.compatible(*d) => {
                            return Err(self.error(
                                Diagnostic::error(Code::DimensionMismatch, "matrix rows have different dimensions")
                                    .at(*sp, format!("this row is {}", d.describe())),
                            ));
                        }
                        _ => {}
                    }
                }
                rows.push(r.clone());
            }
            return Ok(Value::Matrix(rows, dim.unwrap_or(Dim::NONE)));
        }
        let (bad, sp) = vals.iter().find(|(v, _)| !matches!(v, Value::Num(..) | Value::Vector(..))).unwrap_or(&vals[0]);
        Err(self.error(
            Diagnostic::error(Code::TypeMismatch, format!("a vector element must be a number, found {}", bad.describe()))
                .at(*sp, "not a number"),
        ))
    }

    /// Multiplies every element by `f` and gives the result dimension `dim`.
    fn scale(&mut self, v: Value, f: NodeId, dim: Dim) -> Value {
        match v {
            Value::Num(n, _) => Value::Num(self.dag.mul(n, f), dim),
            Value::Vector(e, _) => Value::Vector(e.into_iter().map(|n| self.dag.mul(n, f)).collect(), dim),
            Value::Matrix(m, _) => Value::Matrix(m.into_iter().map(|r| r.into_iter().map(|n| self.dag.mul(n, f)).collect()).collect(), dim),
            other => other,
        }
    }

    fn map_nodes(&mut self, v: Value, mut f: impl FnMut(&mut Dag, NodeId) -> NodeId) -> Value {
        match v {
            Value::Num(n, d) => Value::Num(f(&mut self.dag, n), d),
            Value::Vector(e, d) => Value::Vector(e.into_iter().map(|n| f(&mut self.dag, n)).collect(), d),
            Value::Matrix(m, d) => Value::Matrix(m.into_iter().map(|r| r.into_iter().map(|n| f(&mut self.dag, n)).collect()).collect(), d),
            other => other,
        }
    }

    /// True while elaborating a planar model (2-vectors are then promoted to 3-D).
    pub fn current_planar(&self) -> bool {
        self.planar
    }

    fn select(&mut self, c: NodeId, a: Value, b: Value, sa: Span, sb: Span) -> R<Value> {
        let dim = unify(&self.dag, &a, &b).ok_or_else(|| self.mismatch(ast::BinOp::Eq, &a, &b, sa, sb))?;
        match (a, b) {
            (Value::Num(x, _), Value::Num(y, _)) => Ok(Value::Num(self.dag.select(c, x, y), dim)),
            (Value::Vector(x, _), Value::Vector(y, _)) if x.len() == y.len() => {
                Ok(Value::Vector(x.iter().zip(&y).map(|(p, q)| self.dag.select(c, *p, *q)).collect(), dim))
            }
            (a, b) => Err(self.error(
                Diagnostic::error(
                    Code::TypeMismatch,
                    "the branches of a time- or parameter-dependent `if` must be numbers or vectors of one size",
                )
                .at(sb, b.describe())
                .also(sa, a.describe()),
            )),
        }
    }

    /// A compile-time integer (loop bounds, indices).
    pub fn const_index(&mut self, e: &Expr, cx: &Cx) -> R<i64> {
        let v = self.eval(e, cx)?;
        let Value::Num(n, d) = v else {
            return Err(self.error(
                Diagnostic::error(Code::BadIndex, format!("an index must be an integer, found {}", v.describe()))
                    .at(e.span, "not an integer"),
            ));
        };
        if !d.is_dimensionless() {
            return Err(self.error(
                Diagnostic::error(Code::DimensionMismatch, format!("an index must be dimensionless, found {}", d.describe()))
                    .at(e.span, "has a unit"),
            ));
        }
        let Some(x) = self.dag.as_const(n) else {
            return Err(self.error(
                Diagnostic::error(Code::NotConstant, "an index or loop bound must be known at compile time")
                    .at(e.span, "depends on a parameter or on time")
                    .hint("use a `const` instead of a `param`"),
            ));
        };
        if x.fract() != 0.0 || x.abs() > 1e9 {
            return Err(self
                .error(Diagnostic::error(Code::BadIndex, format!("an index must be an integer, found {x}")).at(e.span, "not an integer")));
        }
        Ok(x as i64)
    }

    fn index_value(&mut self, v: Value, i: i64, sv: Span, si: Span) -> R<Value> {
        let len = match &v {
            Value::Vector(e, _) => e.len(),
            Value::Matrix(m, _) => m.len(),
            _ => {
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, format!("cannot index {}", v.describe())).at(sv, "not a vector or matrix"),
                ));
            }
        };
        if i < 0 || i as usize >= len {
            return Err(self.error(
                Diagnostic::error(Code::BadIndex, format!("index {i} is out of range for {} elements", len))
                    .at(si, "out of range")
                    .hint("indices start at 0"),
            ));
        }
        Ok(match v {
            Value::Vector(e, d) => Value::Num(e[i as usize], d),
            Value::Matrix(m, d) => Value::Vector(m[i as usize].clone(), d),
            _ => unreachable!(),
        })
    }

    fn field(&mut self, v: Value, field: &Ident, sv: Span, cx: &Cx) -> R<Value> {
        let f = field.name.as_str();
        match &v {
            Value::Vector(e, d) => {
                let i = match f {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    _ => {
                        return Err(self.error(
                            Diagnostic::error(Code::UnknownField, format!("a vector has no field `{f}`"))
                                .at(field.span, "unknown field")
                                .hint("vector components are `.x`, `.y`, `.z`"),
                        ));
                    }
                };
                if i >= e.len() {
                    return Err(self.error(
                        Diagnostic::error(Code::BadIndex, format!("a {}-vector has no `.{f}`", e.len())).at(field.span, "out of range"),
                    ));
                }
                Ok(Value::Num(e[i], *d))
            }
            Value::Record(fields) => match fields.iter().find(|(n, _)| n == f) {
                Some((_, v)) => Ok(v.clone()),
                None => {
                    let hint = did_you_mean(f, fields.iter().map(|(n, _)| n.as_str())).map(|s| format!("did you mean `{s}`?"));
                    let names: Vec<&str> = fields.iter().map(|(n, _)| n.as_str()).collect();
                    Err(self.error(
                        Diagnostic::error(Code::UnknownField, format!("the record has no field `{f}`"))
                            .at(field.span, "unknown field")
                            .note(format!("its fields are: {}", names.join(", ")))
                            .maybe_hint(hint),
                    ))
                }
            },
            Value::Entity(ent) => {
                let ent = *ent;
                self.entity_field(ent, field, sv, cx)
            }
            Value::Module(m, _) => {
                let m = *m;
                match self.module_item(m, f)? {
                    Some(v) => Ok(v),
                    None => Err(self.error(
                        Diagnostic::error(Code::UnknownName, format!("module has no item `{f}`"))
                            .at(field.span, "not found")
                            .hint("module items are written `module::item`"),
                    )),
                }
            }
            _ => Err(self.error(
                Diagnostic::error(Code::UnknownField, format!("{} has no fields", v.describe()))
                    .at(field.span, format!("`.{f}` on {}", v.describe())),
            )),
        }
    }

    fn call(&mut self, callee: &Expr, args: &[ast::Arg], cx: &Cx, span: Span) -> R<Value> {
        let f = self.eval(callee, cx)?;
        let Value::Func(func) = f else {
            return Err(self.error(
                Diagnostic::error(
                    Code::NotCallable,
                    format!("`{}` is {}, not a function", self.sources.snippet(callee.span), f.describe()),
                )
                .at(callee.span, "called here"),
            ));
        };
        let mut vals = Vec::new();
        let mut failed = false;
        for a in args {
            match self.eval(&a.value, cx) {
                Ok(v) => vals.push(CallArg { name: a.name.clone(), value: v, span: a.value.span }),
                Err(_) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        match func {
            Callable::Builtin(name) => self.call_builtin(name, vals, cx, span, callee.span),
            Callable::User { module, item } => self.call_user(module, item, vals, cx, span),
        }
    }

    fn call_user(&mut self, module: usize, item: usize, args: Vec<CallArg>, cx: &Cx, span: Span) -> R<Value> {
        let modules = self.modules;
        let ast::Item::Fn(f) = &modules[module].ast.items[item] else { unreachable!() };
        if self.call_stack.contains(&(module, item)) {
            return Err(self.error(
                Diagnostic::error(Code::CyclicDefinition, format!("function `{}` calls itself", f.name.name))
                    .at(span, "recursive call")
                    .also(f.name.span, "function defined here")
                    .note("the language is total: functions cannot recurse"),
            ));
        }
        let mut args = Args::new(args, f.name.name.clone(), span);
        let mut env: Vec<(String, Value)> = Vec::new();
        let mut failed = false;
        for (k, p) in f.params.iter().enumerate() {
            let v = match args.take(&p.name.name, k) {
                Some(a) => Some((a.value, a.span)),
                None => match &p.default {
                    Some(d) => {
                        let dcx = Cx { module, model: None, measure_model: cx.measure_model, env: env.clone(), instance: None };
                        match self.eval(d, &dcx) {
                            Ok(v) => Some((v, d.span)),
                            Err(_) => {
                                failed = true;
                                None
                            }
                        }
                    }
                    None => {
                        self.error(
                            Diagnostic::error(Code::BadArguments, format!("missing argument `{}` of `{}`", p.name.name, f.name.name))
                                .at(span, "in this call")
                                .also(p.name.span, "parameter declared here"),
                        );
                        failed = true;
                        None
                    }
                },
            };
            if let Some((v, sp)) = v {
                match self.check_annotation(v, p.ty.as_ref(), sp) {
                    Ok(v) => env.push((p.name.name.clone(), v)),
                    Err(_) => failed = true,
                }
            }
        }
        let names: Vec<String> = f.params.iter().map(|p| p.name.name.clone()).collect();
        args.finish(self, &names)?;
        if failed {
            return Err(Reported);
        }
        if self.call_stack.len() as u64 >= self.limits.call_depth {
            let limit = self.limits.call_depth;
            return Err(self.over_limit(
                "call_depth",
                limit,
                format!("functions call each other more than {limit} levels deep"),
                span,
                "this call is one level too deep",
            ));
        }
        self.call_stack.push((module, item));
        let bcx = Cx { module, model: None, measure_model: cx.measure_model, env, instance: None };
        let r = self.eval(&f.body, &bcx);
        self.call_stack.pop();
        r
    }

    /// Checks a value against a `: unit` annotation.
    pub fn check_annotation(&mut self, v: Value, ty: Option<&ast::TypeAnn>, span: Span) -> R<Value> {
        let Some(ty) = ty else { return Ok(v) };
        let dim = match &ty.unit {
            Some(u) => self.unit(u)?.1,
            None => Dim::NONE,
        };
        let ok_shape = if ty.vector { matches!(v, Value::Vector(..)) } else { matches!(v, Value::Num(..)) };
        if !ok_shape {
            let want = if ty.vector { "a vector" } else { "a scalar" };
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("expected {want}, found {}", v.describe()))
                    .at(span, "this value")
                    .also(ty.span, "declared here"),
            ));
        }
        if is_bare_zero(&self.dag, &v) {
            return Ok(match v {
                Value::Num(n, _) => Value::Num(n, dim),
                Value::Vector(e, _) => Value::Vector(e, dim),
                o => o,
            });
        }
        let vd = v.dim().unwrap_or(Dim::NONE);
        if !vd.compatible(dim) {
            return Err(self.error(
                Diagnostic::error(Code::DimensionMismatch, format!("expected {}, found {}", dim.describe(), vd.describe()))
                    .at(span, format!("this is {}", vd.describe()))
                    .also(ty.span, format!("{} expected here", dim.describe())),
            ));
        }
        Ok(v)
    }
}
