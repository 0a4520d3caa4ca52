//! The elaborator: scopes, name resolution and evaluation of expressions to [`Value`]s.
//!
//! Constants and model elements are evaluated lazily, on first use, so declarations may come
//! in any order; a definition reached again while it is being evaluated is a cycle (E0212).

use super::hir::{self, BodyRef, PointRef};
use super::model::ModelState;
use super::units::{self, Dim};
use super::value::{is_bare_zero, unify, Callable, Entity, Value};
use super::Module;
use crate::diag::{did_you_mean, Code, Diagnostic, Diagnostics};
use crate::eqn::{BinOp, Dag, NodeId, UnOp, Var};
use crate::source::{SourceMap, Span};
use crate::syntax::ast::{self, Expr, ExprKind, Ident};
use std::collections::HashMap;

/// "A diagnostic has been reported": the caller skips what it was building.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reported;

pub type R<T> = Result<T, Reported>;

/// State of a lazily evaluated definition.
#[derive(Clone, Debug)]
pub enum Lazy<T> {
    Todo,
    Busy,
    Done(T),
    Failed,
}

/// What a top-level name of a module refers to.
#[derive(Clone, Copy, Debug)]
pub enum ItemRef {
    Const(usize),
    Fn(usize),
    Model(usize),
    Analysis(usize),
}

/// What a `use` brought into a module's scope.
#[derive(Clone, Debug)]
pub enum Import {
    Module(usize),
    Item { module: usize, name: String, span: Span },
}

#[derive(Clone, Debug, Default)]
pub struct ModScope {
    pub items: HashMap<String, (ItemRef, Span)>,
    pub imports: HashMap<String, Import>,
    pub globs: Vec<usize>,
}

/// Where an expression is evaluated.
#[derive(Clone, Debug)]
pub struct Cx {
    /// Module whose names are visible.
    pub module: usize,
    /// Model whose names are visible (`None` in functions and file-level constants).
    pub model: Option<usize>,
    /// Model that measurement functions (`position`, `rate`, …) refer to; `None` where they
    /// are not allowed (everything but outputs).
    pub measure_model: Option<usize>,
    /// Local names: loop variables, function parameters.
    pub env: Vec<(String, Value)>,
}

impl Cx {
    pub fn file(module: usize) -> Cx {
        Cx { module, model: None, measure_model: None, env: Vec::new() }
    }
}

pub struct Elaborator<'a> {
    pub modules: &'a [Module],
    pub sources: &'a SourceMap,
    pub dag: Dag,
    pub diags: Diagnostics,
    pub scopes: Vec<ModScope>,
    consts: HashMap<(usize, usize), Lazy<Value>>,
    call_stack: Vec<(usize, usize)>,
    pub models: Vec<ModelState<'a>>,
    pub model_items: HashMap<(usize, usize), Lazy<usize>>,
    pub analyses: Vec<hir::Analysis>,
    /// Set while a planar model is elaborated: 2-vectors then get z = 0.
    pub planar: bool,
}

/// Names that are always visible (unless a user definition shadows them).
pub const BUILTIN_VALUES: &[&str] = &["pi", "x", "y", "z", "t", "ground", "true", "false"];

impl<'a> Elaborator<'a> {
    pub fn new(modules: &'a [Module], sources: &'a SourceMap) -> Elaborator<'a> {
        let mut el = Elaborator {
            modules,
            sources,
            dag: Dag::new(),
            diags: Diagnostics::new(),
            scopes: Vec::new(),
            consts: HashMap::new(),
            call_stack: Vec::new(),
            models: Vec::new(),
            model_items: HashMap::new(),
            analyses: Vec::new(),
            planar: false,
        };
        for m in 0..modules.len() {
            let s = el.build_scope(m);
            el.scopes.push(s);
        }
        el
    }

    pub fn error(&mut self, d: Diagnostic) -> Reported {
        self.diags.push(d);
        Reported
    }

    fn build_scope(&mut self, m: usize) -> ModScope {
        let module = &self.modules[m];
        let mut scope = ModScope::default();
        let mut pending_builtin_warnings = Vec::new();
        for (i, item) in module.ast.items.iter().enumerate() {
            let (name, r) = match item {
                ast::Item::Const(c) => (&c.name, ItemRef::Const(i)),
                ast::Item::Fn(f) => (&f.name, ItemRef::Fn(i)),
                ast::Item::Model(md) => (&md.name, ItemRef::Model(i)),
                ast::Item::Analysis(a) => (&a.name, ItemRef::Analysis(i)),
                ast::Item::Use(u) => {
                    let Some(&target) = module.uses.get(&i) else { continue };
                    match &u.target {
                        ast::UseTarget::File { .. } => match &u.alias {
                            Some(a) => {
                                scope.imports.insert(a.name.clone(), Import::Module(target));
                            }
                            None => scope.globs.push(target),
                        },
                        ast::UseTarget::Path { segments, tail } => {
                            let module_depth = self.modules[target].name.split("::").count();
                            match tail {
                                ast::UseTail::Glob(_) => scope.globs.push(target),
                                ast::UseTail::Group(names) => {
                                    for n in names {
                                        scope
                                            .imports
                                            .insert(n.name.clone(), Import::Item { module: target, name: n.name.clone(), span: n.span });
                                    }
                                }
                                ast::UseTail::None if segments.len() > module_depth => {
                                    let last = &segments[segments.len() - 1];
                                    let key = u.alias.as_ref().unwrap_or(last).name.clone();
                                    scope.imports.insert(key, Import::Item { module: target, name: last.name.clone(), span: last.span });
                                }
                                ast::UseTail::None => {
                                    let last = &segments[segments.len() - 1];
                                    let key = u.alias.as_ref().unwrap_or(last).name.clone();
                                    scope.imports.insert(key, Import::Module(target));
                                }
                            }
                        }
                    }
                    continue;
                }
            };
            if matches!(r, ItemRef::Const(_) | ItemRef::Fn(_)) {
                pending_builtin_warnings.push((name.name.clone(), name.span));
            }
            if let Some((_, first)) = scope.items.get(&name.name) {
                let first = *first;
                self.diags.push(
                    Diagnostic::error(Code::DuplicateName, format!("`{}` is defined twice", name.name))
                        .at(name.span, "defined again here")
                        .also(first, "first defined here")
                        .hint("rename one of the two"),
                );
                continue;
            }
            scope.items.insert(name.name.clone(), (r, name.span));
        }
        for (n, sp) in pending_builtin_warnings {
            self.warn_if_builtin(&n, sp);
        }
        scope
    }

    /// Elaborates every model and analysis of the root module (and the models they use).
    pub fn elaborate_all(&mut self) {
        // Imported items named in `use … ::{a, b}` must exist.
        for m in 0..self.modules.len() {
            let imports: Vec<Import> = self.scopes[m].imports.values().cloned().collect();
            for imp in imports {
                if let Import::Item { module, name, span } = imp {
                    if !self.scopes[module].items.contains_key(&name) {
                        let cands: Vec<String> = self.scopes[module].items.keys().cloned().collect();
                        let hint = did_you_mean(&name, cands.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
                        let mname = self.modules[module].name.clone();
                        self.error(
                            Diagnostic::error(Code::UnknownName, format!("module `{mname}` has no item `{name}`"))
                                .at(span, "not found in the module")
                                .maybe_hint(hint),
                        );
                    }
                }
            }
        }
        let root = &self.modules[0];
        for (i, item) in root.ast.items.iter().enumerate() {
            match item {
                ast::Item::Model(_) => {
                    let _ = self.model_index(0, i);
                }
                ast::Item::Const(_) => {
                    let _ = self.const_value(0, i);
                }
                _ => {}
            }
        }
        for (i, item) in root.ast.items.iter().enumerate() {
            if let ast::Item::Analysis(a) = item {
                self.elaborate_analysis(0, i, a);
            }
        }
    }

    /// The finished program and the diagnostics.
    pub fn finish(mut self) -> (hir::Program, Diagnostics) {
        let mut models = Vec::new();
        let states = std::mem::take(&mut self.models);
        for st in states {
            models.push(st.into_hir());
        }
        let program = hir::Program { dag: self.dag, models, analyses: self.analyses };
        (program, self.diags)
    }

    // ---------------------------------------------------------------- names

    /// Value of a file-level constant.
    pub fn const_value(&mut self, module: usize, item: usize) -> R<Value> {
        match self.consts.get(&(module, item)) {
            Some(Lazy::Done(v)) => return Ok(v.clone()),
            Some(Lazy::Failed) => return Err(Reported),
            Some(Lazy::Busy) => {
                let ast::Item::Const(c) = &self.modules[module].ast.items[item] else { unreachable!() };
                let (n, sp) = (c.name.name.clone(), c.name.span);
                return Err(self.error(
                    Diagnostic::error(Code::CyclicDefinition, format!("`{n}` depends on itself"))
                        .at(sp, "this definition refers back to itself")
                        .hint("break the cycle: give one of the definitions a value of its own"),
                ));
            }
            _ => {}
        }
        self.consts.insert((module, item), Lazy::Busy);
        let ast::Item::Const(c) = &self.modules[module].ast.items[item] else { unreachable!() };
        let r = self.eval(&c.value, &Cx::file(module)).and_then(|v| self.check_annotation(v, c.ty.as_ref(), c.value.span));
        self.consts.insert(
            (module, item),
            match &r {
                Ok(v) => Lazy::Done(v.clone()),
                Err(_) => Lazy::Failed,
            },
        );
        r
    }

    fn module_item(&mut self, module: usize, name: &str) -> R<Option<Value>> {
        let Some((r, _)) = self.scopes[module].items.get(name).copied() else { return Ok(None) };
        Ok(Some(match r {
            ItemRef::Const(i) => self.const_value(module, i)?,
            ItemRef::Fn(i) => Value::Func(Callable::User { module, item: i }),
            ItemRef::Model(_) | ItemRef::Analysis(_) => return Ok(None),
        }))
    }

    /// Looks a name up in a module: its items, its imports, its glob imports.
    fn module_lookup(&mut self, module: usize, name: &str) -> R<Option<Value>> {
        if let Some(v) = self.module_item(module, name)? {
            return Ok(Some(v));
        }
        match self.scopes[module].imports.get(name).cloned() {
            Some(Import::Module(m)) => return Ok(Some(Value::Module(m, self.modules[m].file))),
            Some(Import::Item { module: m, name: n, .. }) => return self.module_item(m, &n),
            None => {}
        }
        for g in self.scopes[module].globs.clone() {
            if let Some(v) = self.module_item(g, name)? {
                return Ok(Some(v));
            }
        }
        Ok(None)
    }

    /// Model items (`model`) visible from a module, for `simulate … on MODEL`.
    pub fn find_model(&self, module: usize, path: &[Ident]) -> Option<(usize, usize)> {
        if path.len() == 2 {
            // `alias::Model` through `use "./file.mbd" as alias` or `use std::m`.
            return match self.scopes[module].imports.get(&path[0].name) {
                Some(Import::Module(m)) => match self.scopes[*m].items.get(&path[1].name) {
                    Some((ItemRef::Model(i), _)) => Some((*m, *i)),
                    _ => None,
                },
                _ => None,
            };
        }
        let name = path.last()?.name.as_str();
        let find = |m: usize| match self.scopes[m].items.get(name) {
            Some((ItemRef::Model(i), _)) => Some((m, *i)),
            _ => None,
        };
        if let Some(r) = find(module) {
            return Some(r);
        }
        if let Some(Import::Item { module: m, name: n, .. }) = self.scopes[module].imports.get(name) {
            if let Some((ItemRef::Model(i), _)) = self.scopes[*m].items.get(n) {
                return Some((*m, *i));
            }
        }
        self.scopes[module].globs.iter().find_map(|g| find(*g))
    }

    /// Names of the models visible from a module (its own, imported and glob-imported).
    pub fn visible_models(&self, module: usize) -> Vec<String> {
        let is_model = |m: usize, n: &str| matches!(self.scopes[m].items.get(n), Some((ItemRef::Model(_), _)));
        let mut names: Vec<String> = Vec::new();
        for (n, (r, _)) in &self.scopes[module].items {
            if matches!(r, ItemRef::Model(_)) {
                names.push(n.clone());
            }
        }
        for (k, imp) in &self.scopes[module].imports {
            match imp {
                Import::Item { module: m, name, .. } if is_model(*m, name) => names.push(k.clone()),
                Import::Module(m) => {
                    for (n, (r, _)) in &self.scopes[*m].items {
                        if matches!(r, ItemRef::Model(_)) {
                            names.push(format!("{k}::{n}"));
                        }
                    }
                }
                _ => {}
            }
        }
        for g in &self.scopes[module].globs {
            for (n, (r, _)) in &self.scopes[*g].items {
                if matches!(r, ItemRef::Model(_)) {
                    names.push(n.clone());
                }
            }
        }
        names.sort();
        names.dedup();
        names
    }

    /// Every name visible from a context, for did-you-mean suggestions.
    fn visible_names(&self, cx: &Cx) -> Vec<String> {
        let mut v: Vec<String> = cx.env.iter().map(|(n, _)| n.clone()).collect();
        if let Some(m) = cx.model {
            v.extend(self.models[m].names.keys().cloned());
        }
        let s = &self.scopes[cx.module];
        v.extend(s.items.keys().cloned());
        v.extend(s.imports.keys().cloned());
        for g in &s.globs {
            v.extend(self.scopes[*g].items.keys().cloned());
        }
        v.extend(BUILTIN_VALUES.iter().map(|s| s.to_string()));
        v.extend(super::model::BUILTIN_FUNCTIONS.iter().map(|s| s.to_string()));
        v
    }

    fn lookup(&mut self, id: &Ident, cx: &Cx) -> R<Value> {
        let name = id.name.as_str();
        if let Some((_, v)) = cx.env.iter().rev().find(|(n, _)| n == name) {
            return Ok(v.clone());
        }
        if let Some(m) = cx.model {
            if let Some(v) = self.model_lookup(m, name, id.span)? {
                return self.output_as_value(v, cx);
            }
        }
        if let Some(v) = self.module_lookup(cx.module, name)? {
            return Ok(v);
        }
        if let Some(v) = self.builtin_value(name, cx) {
            return Ok(v);
        }
        if super::model::BUILTIN_FUNCTIONS.contains(&name) {
            return Ok(Value::Func(Callable::Builtin(super::model::builtin_name(name))));
        }
        let names = self.visible_names(cx);
        let mut d = Diagnostic::error(Code::UnknownName, format!("unknown name `{name}`")).at(id.span, "not found in this scope");
        if let Some(s) = did_you_mean(name, names.iter().map(|s| s.as_str())) {
            d = d.hint(format!("did you mean `{s}`?"));
        } else if units::lookup(name).is_some() {
            d = d.hint(format!("`{name}` is a unit: write it right after a number, e.g. `1 {name}`"));
        } else if name == "g" {
            d = d.hint("standard gravity is `g0` in `std::constants` (add `use std::constants::g0`)");
        }
        Err(self.error(d))
    }

    /// In an output, another output stands for its value (in SI, whatever its `as` unit).
    fn output_as_value(&mut self, v: Value, cx: &Cx) -> R<Value> {
        match (&v, cx.measure_model) {
            (Value::Entity(Entity::Output(o)), Some(m)) => {
                let out = self.output(m, *o)?;
                Ok(if out.components.len() == 1 { Value::Num(out.components[0], out.dim) } else { Value::Vector(out.components, out.dim) })
            }
            _ => Ok(v),
        }
    }

    fn builtin_value(&mut self, name: &str, cx: &Cx) -> Option<Value> {
        Some(match name {
            "pi" => Value::Num(self.dag.constant(std::f64::consts::PI), Dim::NONE),
            "x" => Value::Vector(vec![Dag::ONE, Dag::ZERO, Dag::ZERO], Dim::NONE),
            "y" => Value::Vector(vec![Dag::ZERO, Dag::ONE, Dag::ZERO], Dim::NONE),
            "z" => Value::Vector(vec![Dag::ZERO, Dag::ZERO, Dag::ONE], Dim::NONE),
            "t" => Value::Num(self.dag.var(Var::Time), Dim::TIME),
            "ground" if cx.model.is_some() => Value::Entity(Entity::Body(BodyRef::Ground)),
            _ => return None,
        })
    }

    fn path(&mut self, segs: &[Ident], cx: &Cx) -> R<Value> {
        if segs.len() == 1 {
            return self.lookup(&segs[0], cx);
        }
        // `alias::item`, `std::module::item`.
        let first = &segs[0];
        let mut module = match self.lookup(first, cx) {
            Ok(Value::Module(m, _)) => Some(m),
            _ => None,
        };
        if module.is_none() {
            // Drop the error the failed lookup reported; the full path is reported instead.
            if let Some(last) = self.diags.list.last() {
                if last.code == Code::UnknownName && last.primary_span() == Some(first.span) {
                    self.diags.list.pop();
                }
            }
        }
        let mut rest = &segs[1..];
        if module.is_none() {
            for k in (1..segs.len()).rev() {
                let name: Vec<&str> = segs[..k].iter().map(|s| s.name.as_str()).collect();
                let name = name.join("::");
                if let Some(m) = self.modules.iter().position(|m| m.name == name) {
                    module = Some(m);
                    rest = &segs[k..];
                    break;
                }
            }
        }
        let span = segs[0].span.to(segs[segs.len() - 1].span);
        let Some(m) = module else {
            let name: Vec<&str> = segs[..segs.len() - 1].iter().map(|s| s.name.as_str()).collect();
            let name = name.join("::");
            let hint = if name.starts_with("std") {
                format!("add `use {name}` at the top of the file")
            } else {
                "import a module with `use std::…` or `use \"./file.mbd\" as name`".into()
            };
            return Err(self.error(
                Diagnostic::error(Code::UnknownModule, format!("unknown module `{name}`"))
                    .at(span, "no module of this name is imported")
                    .hint(hint),
            ));
        };
        if rest.len() != 1 {
            return Err(self.error(Diagnostic::error(Code::UnknownName, "nested module paths are not supported").at(span, "here")));
        }
        let item = &rest[0];
        match self.module_item(m, &item.name)? {
            Some(v) => Ok(v),
            None => {
                let cands: Vec<String> = self.scopes[m].items.keys().cloned().collect();
                let hint = did_you_mean(&item.name, cands.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
                let mname = self.modules[m].name.clone();
                Err(self.error(
                    Diagnostic::error(Code::UnknownName, format!("module `{mname}` has no item `{}`", item.name))
                        .at(item.span, "not found in the module")
                        .maybe_hint(hint),
                ))
            }
        }
    }

    // ---------------------------------------------------------------- expressions

    /// Evaluates an expression.
    pub fn eval(&mut self, e: &Expr, cx: &Cx) -> R<Value> {
        match &e.kind {
            ExprKind::Number { value, unit } => {
                if !value.is_finite() {
                    return Err(self.error(
                        Diagnostic::error(Code::BadNumber, "number literal is too large").at(e.span, "does not fit a 64-bit float"),
                    ));
                }
                let (factor, dim) = match unit {
                    Some(u) => {
                        self.warn_unit_names(u, e.span, cx);
                        self.unit(u).inspect_err(|_| self.hint_multiplication(u, cx))?
                    }
                    None => (1.0, Dim::NONE),
                };
                Ok(Value::Num(self.dag.constant(value * factor), dim))
            }
            ExprKind::Vector { elems, unit } => {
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
                    if let Some((v, sp)) =
                        vals.iter().find(|(v, _)| !is_bare_zero(&self.dag, v) && v.dim().is_some_and(|d| !d.is_dimensionless()))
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
                let v = self.vector_literal(vals, e.span)?;
                match unit {
                    None => Ok(v),
                    Some(u) => {
                        let (factor, dim) = self.unit(u)?;
                        let f = self.dag.constant(factor);
                        Ok(self.scale(v, f, dim))
                    }
                }
            }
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
            ExprKind::Index { base, index } => {
                // `link[i]`: an element declared in a `for` loop.
                if let ExprKind::Path(segs) = &base.kind {
                    let local = cx.env.iter().any(|(n, _)| *n == segs[0].name);
                    if let (1, Some(m), false) = (segs.len(), cx.model, local) {
                        if self.models[m].indexed.contains(&segs[0].name) {
                            let i = self.const_index(index, cx)?;
                            let name = format!("{}[{i}]", segs[0].name);
                            return match self.model_lookup(m, &name, e.span)? {
                                Some(v) => self.output_as_value(v, cx),
                                None => {
                                    let range = self.models[m].index_range(&segs[0].name);
                                    Err(self.error(
                                        Diagnostic::error(Code::BadIndex, format!("there is no `{name}`"))
                                            .at(index.span, format!("index {i} is out of range"))
                                            .maybe_hint(
                                                range.map(|(lo, hi)| format!("`{}` is declared for indices {lo}..={hi}", segs[0].name)),
                                            ),
                                    ))
                                }
                            };
                        }
                    }
                }
                let v = self.eval(base, cx)?;
                let i = self.const_index(index, cx)?;
                self.index_value(v, i, base.span, index.span)
            }
            ExprKind::If { cond, then, otherwise } => {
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
            ExprKind::Record(fields) => {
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
        }
    }

    /// Is `name` defined by the user where `cx` evaluates (a local, a model element, a file
    /// item or import)? Looks only; evaluates nothing.
    fn is_user_name(&self, name: &str, cx: &Cx) -> bool {
        cx.env.iter().any(|(n, _)| n == name)
            || cx.model.is_some_and(|m| self.models[m].names.contains_key(name))
            || self.scopes[cx.module].items.contains_key(name)
            || self.scopes[cx.module].imports.contains_key(name)
    }

    /// W0301: `3 m * h` reads `h` as the hour even when a parameter `h` exists. Only units
    /// that are also common names of quantities (h, g, L, K, …) are reported: `kg*m^2` next to
    /// a mass `m` is plainly the metre.
    fn warn_unit_names(&mut self, u: &ast::UnitExpr, whole: Span, cx: &Cx) {
        const SI: &[&str] = &["m", "s", "N", "Pa", "J", "W", "Hz", "rad", "bar"];
        for f in u.factors.iter().skip(1) {
            let n = f.name.name.as_str();
            let si =
                n == "kg" || SI.contains(&n) || units::PREFIXES.iter().any(|(p, _)| n.strip_prefix(p).is_some_and(|r| SI.contains(&r)));
            if !si && self.is_user_name(n, cx) {
                let unit = f.name.name.clone();
                let before = Span { file: whole.file, start: whole.start, end: f.name.span.start };
                let quantity = self.sources.snippet(before).trim_end().trim_end_matches(['*', '/']).trim_end().to_string();
                self.diags.push(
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

    fn unary(&mut self, op: ast::UnOp, v: Value, span: Span, whole: Span) -> R<Value> {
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

    fn mismatch(&mut self, op: ast::BinOp, a: &Value, b: &Value, sa: Span, sb: Span) -> Reported {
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
            B::Add | B::Sub => {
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
            B::Mul => {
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
            B::Div => {
                let Value::Num(y, db) = b else { return Err(self.type_error(op, &a, &b, sa, sb)) };
                let Some(da) = a.dim() else { return Err(self.type_error(op, &a, &b, sa, sb)) };
                if self.dag.as_const(y) == Some(0.0) {
                    return Err(self.error(Diagnostic::error(Code::NonFinite, "division by zero").at(sb, "this is zero")));
                }
                let dim = da
                    .per(db)
                    .ok_or_else(|| self.error(Diagnostic::error(Code::BadPower, "dimension exponent overflow").at(sa.to(sb), "here")))?;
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
            B::Pow => {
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
                        let dcx = Cx { module, model: None, measure_model: cx.measure_model, env: env.clone() };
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
        self.call_stack.push((module, item));
        let bcx = Cx { module, model: None, measure_model: cx.measure_model, env };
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

    // ---------------------------------------------------------------- expectations

    /// A scalar of the given dimension. `key` is the span of the property name, shown as the
    /// reason for the expectation.
    pub fn expect_scalar(&mut self, v: Value, dim: Dim, span: Span, key: Option<Span>) -> R<NodeId> {
        match v {
            Value::Num(n, d) => {
                if d.compatible(dim) || is_bare_zero(&self.dag, &Value::Num(n, d)) {
                    Ok(n)
                } else {
                    Err(self.dim_error(dim, d, span, key))
                }
            }
            other => Err(self.shape_error("a scalar", &other, span, key, dim)),
        }
    }

    pub fn dim_error(&mut self, want: Dim, got: Dim, span: Span, key: Option<Span>) -> Reported {
        let mut d = Diagnostic::error(Code::DimensionMismatch, format!("expected {}, found {}", want.describe(), got.describe()))
            .at(span, format!("this is {}", got.describe()));
        if let Some(k) = key {
            d = d.also(k, format!("{} is expected here", want.describe()));
        }
        if got.is_dimensionless() && !want.is_dimensionless() {
            d = d.hint(format!("add a unit, e.g. `{}`", want.si_unit()));
        } else {
            d = d.hint("check the unit of the value");
        }
        self.error(d)
    }

    fn shape_error(&mut self, want: &str, got: &Value, span: Span, key: Option<Span>, dim: Dim) -> Reported {
        let mut d = Diagnostic::error(Code::TypeMismatch, format!("expected {want} ({}), found {}", dim.si_unit(), got.describe()))
            .at(span, "this value");
        if let Some(k) = key {
            d = d.also(k, format!("{want} is expected here"));
        }
        self.error(d)
    }

    /// A 3-vector of the given dimension; in a planar model a 2-vector gets z = 0.
    pub fn expect_vec3(&mut self, v: Value, dim: Dim, span: Span, key: Option<Span>) -> R<[NodeId; 3]> {
        let planar = self.current_planar();
        match v {
            Value::Vector(e, d) => {
                if !(d.compatible(dim) || is_bare_zero(&self.dag, &Value::Vector(e.clone(), d))) {
                    return Err(self.dim_error(dim, d, span, key));
                }
                match (e.len(), planar) {
                    (3, _) => Ok([e[0], e[1], e[2]]),
                    (2, true) => Ok([e[0], e[1], Dag::ZERO]),
                    (n, _) => {
                        let want = if planar { "2 (or 3) components in a planar model" } else { "3 components" };
                        let mut dg = Diagnostic::error(Code::LengthMismatch, format!("expected a vector of {want}, found {n}"))
                            .at(span, format!("{n} components"));
                        if n == 2 && !planar {
                            dg = dg.hint("2-vectors are for planar models: add `space = planar` to the model, or give z");
                        }
                        if let Some(k) = key {
                            dg = dg.also(k, "for this property");
                        }
                        Err(self.error(dg))
                    }
                }
            }
            other => Err(self.shape_error("a vector", &other, span, key, dim)),
        }
    }

    /// A 3×3 matrix of the given dimension.
    pub fn expect_mat3(&mut self, v: Value, dim: Dim, span: Span, key: Option<Span>) -> R<[[NodeId; 3]; 3]> {
        match v {
            Value::Matrix(m, d) => {
                if !(d.compatible(dim) || is_bare_zero(&self.dag, &Value::Matrix(m.clone(), d))) {
                    return Err(self.dim_error(dim, d, span, key));
                }
                if m.len() != 3 || m.iter().any(|r| r.len() != 3) {
                    return Err(self.error(
                        Diagnostic::error(Code::LengthMismatch, format!("expected a 3×3 matrix, found {}×{}", m.len(), m[0].len()))
                            .at(span, "wrong size"),
                    ));
                }
                Ok([[m[0][0], m[0][1], m[0][2]], [m[1][0], m[1][1], m[1][2]], [m[2][0], m[2][1], m[2][2]]])
            }
            other => Err(self.shape_error("a 3×3 matrix", &other, span, key, dim)),
        }
    }

    /// Fails with E0310 when a value depends on time or on the motion.
    pub fn expect_static(&mut self, nodes: &[NodeId], span: Span, what: &str) -> R<()> {
        if self.dag.depends_on(nodes, |v| !matches!(v, Var::P(_))) {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, format!("{what} must not depend on time or on the motion"))
                    .at(span, "depends on `t` or on a measurement")
                    .hint("only outputs may use `t`, `position(…)`, `rate(…)` and the other measurements"),
            ));
        }
        Ok(())
    }

    /// Fails with E0305 when a value depends on anything but constants.
    pub fn expect_constant(&mut self, nodes: &[NodeId], span: Span, what: &str) -> R<Vec<f64>> {
        let mut out = Vec::new();
        for n in nodes {
            match self.dag.as_const(*n) {
                Some(v) => out.push(v),
                None => {
                    return Err(self.error(
                        Diagnostic::error(Code::NotConstant, format!("{what} must be known when the model is compiled"))
                            .at(span, "depends on a parameter, on time or on the motion")
                            .hint("use a number or a `const`"),
                    ));
                }
            }
        }
        Ok(out)
    }
}

/// An evaluated call argument.
#[derive(Clone, Debug)]
pub struct CallArg {
    pub name: Option<Ident>,
    pub value: Value,
    pub span: Span,
}

/// Matches call arguments to parameters by position and name.
pub struct Args {
    /// Each argument with its position among the positional arguments (`None` if named).
    items: Vec<(Option<usize>, Option<CallArg>)>,
    pub fname: String,
    pub span: Span,
}

impl Args {
    pub fn new(items: Vec<CallArg>, fname: String, span: Span) -> Args {
        let mut pos = 0;
        let items = items
            .into_iter()
            .map(|a| {
                let p = if a.name.is_none() {
                    pos += 1;
                    Some(pos - 1)
                } else {
                    None
                };
                (p, Some(a))
            })
            .collect();
        Args { items, fname, span }
    }

    /// The argument for parameter `name` at position `pos`: a named argument, else the
    /// `pos`-th positional one.
    pub fn take(&mut self, name: &str, pos: usize) -> Option<CallArg> {
        if let Some(i) = self.items.iter().position(|(_, a)| a.as_ref().is_some_and(|a| a.name.as_ref().is_some_and(|n| n.name == name))) {
            return self.items[i].1.take();
        }
        self.items.iter_mut().find(|(p, a)| *p == Some(pos) && a.is_some()).and_then(|(_, a)| a.take())
    }

    pub fn has_remaining(&self) -> bool {
        self.items.iter().any(|(_, a)| a.is_some())
    }

    /// Reports arguments that matched no parameter.
    pub fn finish(self, el: &mut Elaborator, params: &[String]) -> R<()> {
        let mut bad = false;
        for a in self.items.into_iter().filter_map(|(_, a)| a) {
            bad = true;
            match &a.name {
                Some(n) => {
                    let hint = did_you_mean(&n.name, params.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
                    el.error(
                        Diagnostic::error(Code::BadArguments, format!("`{}` has no parameter `{}`", self.fname, n.name))
                            .at(n.span, "unknown parameter")
                            .note(format!("parameters: {}", params.join(", ")))
                            .maybe_hint(hint),
                    );
                }
                None => {
                    el.error(
                        Diagnostic::error(Code::BadArguments, format!("too many arguments for `{}`", self.fname))
                            .at(a.span, "extra argument")
                            .note(format!("parameters: {}", params.join(", "))),
                    );
                }
            }
        }
        if bad {
            Err(Reported)
        } else {
            Ok(())
        }
    }
}
