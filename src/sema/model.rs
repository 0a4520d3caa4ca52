//! Elaboration of a `model`: declarations collected (with `for` expanded), then parameters,
//! constants, bodies, joints, spring-dampers and outputs evaluated — bodies lazily, so that a
//! joint may use a body declared below it.

use super::eval::{Cx, Elaborator, Lazy, Reported, R};
use super::hir::{self, BodyRef, InitialValue, JointKind, Mat3, Measure, PointRef, Space, Vec3};
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::eqn::{Dag, NodeId, Var};
use crate::source::Span;
use crate::syntax::ast::{self, Ident, Stmt, StmtKind};
use std::collections::{HashMap, HashSet};

pub use super::builtins::{builtin_name, BUILTIN_FUNCTIONS};

/// What a name declared in a model refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MName {
    Param(usize),
    Const(usize),
    Body(usize),
    Joint(usize),
    Spring(usize),
    Output(usize),
}

/// A declaration found while collecting, with the loop variables it was declared under.
#[derive(Clone, Debug)]
pub struct Decl<'a> {
    pub stmt: &'a Stmt,
    pub name: String,
    pub name_span: Span,
    pub env: Vec<(String, Value)>,
}

#[derive(Clone, Debug)]
pub struct Slot<'a, T> {
    pub decl: Decl<'a>,
    pub state: Lazy<T>,
}

/// A model being elaborated.
pub struct ModelState<'a> {
    pub module: usize,
    pub decl: &'a ast::ModelDecl,
    pub space: Space,
    pub in_progress: bool,
    pub names: HashMap<String, (MName, Span)>,
    /// Base names declared with an index (`link` for `link[i]`), with the index range.
    pub indexed: HashSet<String>,
    index_ranges: HashMap<String, (i64, i64)>,
    pub params: Vec<Slot<'a, (Dim, NodeId)>>,
    pub consts: Vec<Slot<'a, Value>>,
    pub bodies: Vec<Slot<'a, hir::Body>>,
    pub joints: Vec<Slot<'a, hir::Joint>>,
    pub joint_kinds: Vec<Option<JointKind>>,
    pub springs: Vec<Slot<'a, hir::SpringDamper>>,
    /// Springs written inside a joint block (`spring = …`), keyed by joint.
    pub joint_springs: HashMap<usize, usize>,
    pub outputs: Vec<Slot<'a, hir::Output>>,
    pub measures: Vec<Measure>,
    measure_index: HashMap<Measure, u32>,
    pub gravity: Option<(Vec3, Span)>,
    /// Errors reported before this model was elaborated (to tell whether it had any).
    errors_before: usize,
}

impl<'a> ModelState<'a> {
    pub fn index_range(&self, base: &str) -> Option<(i64, i64)> {
        self.index_ranges.get(base).copied()
    }

    pub fn into_hir(self) -> hir::Model {
        fn done<T: Clone>(v: &[Slot<T>]) -> Vec<T> {
            v.iter().filter_map(|s| if let Lazy::Done(x) = &s.state { Some(x.clone()) } else { None }).collect()
        }
        let params = self
            .params
            .iter()
            .map(|s| {
                let (dim, default) = match &s.state {
                    Lazy::Done(x) => *x,
                    _ => (Dim::NONE, Dag::ZERO),
                };
                hir::Param { name: s.decl.name.clone(), dim, default, span: s.decl.name_span }
            })
            .collect();
        let (gravity, given) = match self.gravity {
            Some((g, _)) => (g, true),
            None => ([Dag::ZERO; 3], false),
        };
        hir::Model {
            name: self.decl.name.name.clone(),
            span: self.decl.name.span,
            space: self.space,
            gravity,
            gravity_given: given,
            params,
            bodies: done(&self.bodies),
            joints: done(&self.joints),
            springs: done(&self.springs),
            outputs: done(&self.outputs),
            measures: self.measures,
        }
    }
}

/// The properties of a block, checked against the allowed keys.
pub struct Props<'a> {
    pub map: HashMap<&'a str, (&'a Ident, &'a ast::Expr)>,
}

impl<'a> Props<'a> {
    pub fn get(&self, k: &str) -> Option<(&'a Ident, &'a ast::Expr)> {
        self.map.get(k).copied()
    }
}

impl<'a> Elaborator<'a> {
    /// Collects `key = value` properties of a block (plus named call arguments), reporting
    /// unknown (E0206) and repeated (E0213) keys.
    pub fn props(&mut self, what: &str, stmts: &'a [Stmt], args: &'a [ast::Arg], allowed: &[&str]) -> Props<'a> {
        let mut map: HashMap<&'a str, (&'a Ident, &'a ast::Expr)> = HashMap::new();
        let mut entries: Vec<(&'a Ident, &'a ast::Expr)> = Vec::new();
        for a in args {
            if let Some(n) = &a.name {
                entries.push((n, &a.value));
            }
        }
        for s in stmts {
            if let StmtKind::Property { key, value } = &s.kind {
                entries.push((key, value));
            }
        }
        for (k, v) in entries {
            if !allowed.contains(&k.name.as_str()) {
                let hint = did_you_mean(&k.name, allowed.iter().copied()).map(|s| format!("did you mean `{s}`?"));
                self.error(
                    Diagnostic::error(Code::UnknownProperty, format!("{what} has no property `{}`", k.name))
                        .at(k.span, "unknown property")
                        .note(format!("properties of {what}: {}", allowed.join(", ")))
                        .maybe_hint(hint),
                );
                continue;
            }
            if let Some((first, _)) = map.get(k.name.as_str()) {
                let fs = first.span;
                self.error(
                    Diagnostic::error(Code::DuplicateProperty, format!("`{}` is given twice", k.name))
                        .at(k.span, "given again here")
                        .also(fs, "first given here"),
                );
                continue;
            }
            map.insert(k.name.as_str(), (k, v));
        }
        Props { map }
    }

    /// Index of the elaborated model for a `model` item (elaborating it on first use).
    pub fn model_index(&mut self, module: usize, item: usize) -> R<usize> {
        match self.model_items.get(&(module, item)) {
            Some(Lazy::Done(i)) => return Ok(*i),
            Some(Lazy::Failed) | Some(Lazy::Busy) => return Err(Reported),
            _ => {}
        }
        self.model_items.insert((module, item), Lazy::Busy);
        let modules = self.modules;
        let ast::Item::Model(decl) = &modules[module].ast.items[item] else { unreachable!() };
        let idx = self.models.len();
        self.models.push(ModelState {
            module,
            decl,
            space: Space::Spatial,
            in_progress: true,
            names: HashMap::new(),
            indexed: HashSet::new(),
            index_ranges: HashMap::new(),
            params: Vec::new(),
            consts: Vec::new(),
            bodies: Vec::new(),
            joints: Vec::new(),
            joint_kinds: Vec::new(),
            springs: Vec::new(),
            joint_springs: HashMap::new(),
            outputs: Vec::new(),
            measures: Vec::new(),
            measure_index: HashMap::new(),
            gravity: None,
            errors_before: self.diags.error_count(),
        });
        let saved_planar = self.planar;
        self.elaborate_model(idx, decl);
        self.planar = saved_planar;
        self.models[idx].in_progress = false;
        self.model_items.insert((module, item), Lazy::Done(idx));
        Ok(idx)
    }

    fn elaborate_model(&mut self, m: usize, decl: &'a ast::ModelDecl) {
        let module = self.models[m].module;
        let cx = Cx { module, model: Some(m), measure_model: None, env: Vec::new() };
        // The space decides how 2-vectors read, so it comes first.
        let mut gravity_expr = None;
        for s in &decl.body.stmts {
            if let StmtKind::Property { key, value } = &s.kind {
                match key.name.as_str() {
                    "space" => {
                        let word = match &value.kind {
                            ast::ExprKind::Path(p) if p.len() == 1 => Some(p[0].name.as_str()),
                            _ => None,
                        };
                        match word {
                            Some("planar") => self.models[m].space = Space::Planar,
                            Some("spatial") => self.models[m].space = Space::Spatial,
                            _ => {
                                self.error(
                                    Diagnostic::error(Code::TypeMismatch, "`space` is `planar` or `spatial`")
                                        .at(value.span, "not a space")
                                        .hint("write `space = planar` for a mechanism moving in the x–y plane"),
                                );
                            }
                        }
                    }
                    "gravity" => gravity_expr = Some((key, value)),
                    _ => {}
                }
            }
        }
        self.planar = self.models[m].space == Space::Planar;
        let _ = self.props("a model", &decl.body.stmts, &[], &["space", "gravity"]);
        // Parameters and constants first: loop bounds may use them.
        for s in &decl.body.stmts {
            match &s.kind {
                StmtKind::Param { name, .. } => {
                    let i = self.models[m].params.len();
                    if self.declare(m, &name.name, name.span, MName::Param(i)) {
                        let d = Decl { stmt: s, name: name.name.clone(), name_span: name.span, env: Vec::new() };
                        self.models[m].params.push(Slot { decl: d, state: Lazy::Todo });
                    }
                }
                StmtKind::Const { name, .. } => {
                    let i = self.models[m].consts.len();
                    if self.declare(m, &name.name, name.span, MName::Const(i)) {
                        let d = Decl { stmt: s, name: name.name.clone(), name_span: name.span, env: Vec::new() };
                        self.models[m].consts.push(Slot { decl: d, state: Lazy::Todo });
                    }
                }
                _ => {}
            }
        }
        self.collect(m, &decl.body.stmts, &cx, false);
        for i in 0..self.models[m].params.len() {
            let _ = self.param(m, i);
        }
        for i in 0..self.models[m].consts.len() {
            let _ = self.model_const(m, i);
        }
        if let Some((key, value)) = gravity_expr {
            if let Ok(v) = self.eval(value, &cx) {
                if let Ok(g) = self.expect_vec3(v, Dim::ACCELERATION, value.span, Some(key.span)) {
                    let planar = self.models[m].space == Space::Planar;
                    if planar && !self.dag.is_zero(g[2]) {
                        self.error(
                            Diagnostic::error(Code::NotPlanar, "gravity has a component out of the plane of a planar model")
                                .at(value.span, "z component not zero")
                                .hint("a planar model moves in the x–y plane: give gravity as `[0, -g0]`"),
                        );
                    } else if self.expect_static(&g, value.span, "gravity").is_ok() {
                        self.models[m].gravity = Some((g, value.span));
                    }
                }
            }
        }
        for i in 0..self.models[m].bodies.len() {
            let _ = self.body(m, i);
        }
        for i in 0..self.models[m].joints.len() {
            let _ = self.joint(m, i);
        }
        for i in 0..self.models[m].springs.len() {
            let _ = self.spring(m, i);
        }
        for i in 0..self.models[m].outputs.len() {
            let _ = self.output(m, i);
        }
        self.model_warnings(m);
    }

    /// Warnings about a finished model: no gravity (W0402), no outputs (W0203), unused
    /// parameters (W0201).
    fn model_warnings(&mut self, m: usize) {
        let st = &self.models[m];
        let (name, span) = (st.decl.name.name.clone(), st.decl.name.span);
        if st.gravity.is_none() && !st.bodies.is_empty() {
            self.diags.push(
                Diagnostic::warning(Code::NoGravity, format!("model `{name}` has no gravity: its bodies are weightless"))
                    .at(span, "no `gravity = …`")
                    .hint("write `gravity = [0, 0, -g0]` (with `use std::constants::g0`), or `gravity = [0, 0, 0] m/s^2` for free flight"),
            );
        }
        if st.outputs.is_empty() && !st.bodies.is_empty() {
            self.diags.push(
                Diagnostic::warning(Code::NoOutputs, format!("model `{name}` has no outputs: its results will hold only the time"))
                    .at(span, "no `output`")
                    .hint("add e.g. `output angle = coordinate(joint)` or `output tip = position(body.point)`"),
            );
        }
        // Parameters reached from any model element, directly or through other parameters.
        // (Not after errors: an element that failed does not count its parameters.)
        if self.diags.error_count() > st.errors_before {
            return;
        }
        let mut roots: Vec<NodeId> = Vec::new();
        let done = |s: &Lazy<_>| matches!(s, Lazy::Done(_));
        for b in st.bodies.iter().filter(|b| done(&b.state)) {
            if let Lazy::Done(b) = &b.state {
                roots.push(b.mass);
                roots.extend(b.inertia.iter().flatten());
                roots.extend(b.com);
                roots.extend(b.position);
                roots.extend(b.orientation.iter().flatten());
                roots.extend(b.points.iter().flat_map(|p| p.offset));
            }
        }
        for j in &st.joints {
            if let Lazy::Done(j) = &j.state {
                roots.extend(j.position);
                roots.extend(j.axis.iter().flatten());
                for v in [&j.initial, &j.rate].into_iter().flatten() {
                    roots.extend(crate::model::initial_nodes(&v.0));
                }
                roots.extend(j.velocity.iter().flat_map(|v| v.0));
            }
        }
        for s in &st.springs {
            if let Lazy::Done(s) = &s.state {
                roots.extend([s.stiffness, s.damping]);
                match &s.kind {
                    hir::SpringKind::PointToPoint { a, b, free_length } => {
                        roots.extend(a.offset);
                        roots.extend(b.offset);
                        roots.extend(free_length);
                    }
                    hir::SpringKind::Joint { offset, .. } => roots.push(*offset),
                }
            }
        }
        for o in &st.outputs {
            if let Lazy::Done(o) = &o.state {
                roots.extend(&o.components);
            }
        }
        if let Some((g, _)) = &st.gravity {
            roots.extend(g);
        }
        let defaults: Vec<Option<NodeId>> =
            st.params.iter().map(|p| if let Lazy::Done((_, d)) = p.state { Some(d) } else { None }).collect();
        let mut used = vec![false; defaults.len()];
        let mut frontier = roots;
        while !frontier.is_empty() {
            let mut next = Vec::new();
            for id in self.dag.cone(&frontier) {
                if let crate::eqn::Node::Var(Var::P(i)) = self.dag.node(id) {
                    let i = i as usize;
                    if !used[i] {
                        used[i] = true;
                        next.extend(defaults[i]);
                    }
                }
            }
            frontier = next;
        }
        for (i, u) in used.iter().enumerate() {
            if !u && defaults[i].is_some() {
                let p = &self.models[m].params[i].decl;
                let (pn, ps) = (p.name.clone(), p.name_span);
                self.diags.push(
                    Diagnostic::warning(Code::UnusedParameter, format!("parameter `{pn}` is never used in model `{name}`"))
                        .at(ps, "declared here")
                        .hint("remove it, or use it in the model"),
                );
            }
        }
    }

    /// Registers a model-level name; reports a duplicate (E0202).
    fn declare(&mut self, m: usize, name: &str, span: Span, what: MName) -> bool {
        if let Some((_, first)) = self.models[m].names.get(name) {
            let first = *first;
            self.error(
                Diagnostic::error(Code::DuplicateName, format!("`{name}` is declared twice in model `{}`", self.models[m].decl.name.name))
                    .at(span, "declared again here")
                    .also(first, "first declared here")
                    .hint("every parameter, body, joint, spring-damper and output of a model needs its own name"),
            );
            return false;
        }
        self.models[m].names.insert(name.to_string(), (what, span));
        self.warn_if_builtin(name, span);
        true
    }

    /// W0202: a declaration that hides a built-in value or function.
    pub fn warn_if_builtin(&mut self, name: &str, span: Span) {
        let what = if super::eval::BUILTIN_VALUES.contains(&name) {
            match name {
                "x" | "y" | "z" => format!("the `{name}` axis"),
                "t" => "the time `t`".to_string(),
                _ => format!("the built-in `{name}`"),
            }
        } else if BUILTIN_FUNCTIONS.contains(&name) {
            format!("the built-in function `{name}(…)`")
        } else {
            return;
        };
        self.diags.push(
            Diagnostic::warning(Code::ShadowsBuiltin, format!("`{name}` hides {what}"))
                .at(span, "declared here")
                .hint(format!("rename it (e.g. `{name}_1`) so that {what} stays usable")),
        );
    }

    /// Collects entity declarations, expanding `for` loops.
    fn collect(&mut self, m: usize, stmts: &'a [Stmt], cx: &Cx, in_loop: bool) {
        for s in stmts {
            match &s.kind {
                StmtKind::Param { name, .. } | StmtKind::Const { name, .. } if in_loop => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, format!("`{}` cannot be declared inside `for`", name.name))
                            .at(s.span, "declared in a loop")
                            .hint("declare parameters and constants at the top of the model"),
                    );
                }
                StmtKind::Param { .. } | StmtKind::Const { .. } | StmtKind::Property { .. } => {}
                StmtKind::Body { name, .. }
                | StmtKind::Joint { name, .. }
                | StmtKind::Spring { name, .. }
                | StmtKind::Output { name, .. } => {
                    let Ok(full) = self.decl_name(m, name, cx) else { continue };
                    let decl = Decl { stmt: s, name: full.clone(), name_span: name.span, env: cx.env.clone() };
                    let st = &mut self.models[m];
                    let what = match &s.kind {
                        StmtKind::Body { .. } => MName::Body(st.bodies.len()),
                        StmtKind::Joint { .. } => MName::Joint(st.joints.len()),
                        StmtKind::Spring { .. } => MName::Spring(st.springs.len()),
                        _ => MName::Output(st.outputs.len()),
                    };
                    if full == "ground" {
                        self.error(
                            Diagnostic::error(Code::DuplicateName, "`ground` is the fixed world frame and cannot be redeclared")
                                .at(name.span, "reserved name"),
                        );
                        continue;
                    }
                    if !self.declare(m, &full, name.span, what) {
                        continue;
                    }
                    let st = &mut self.models[m];
                    match &s.kind {
                        StmtKind::Body { .. } => st.bodies.push(Slot { decl, state: Lazy::Todo }),
                        StmtKind::Joint { kind, .. } => {
                            st.joint_kinds.push(joint_kind(&kind.name));
                            st.joints.push(Slot { decl, state: Lazy::Todo })
                        }
                        StmtKind::Spring { .. } => st.springs.push(Slot { decl, state: Lazy::Todo }),
                        _ => st.outputs.push(Slot { decl, state: Lazy::Todo }),
                    }
                }
                StmtKind::For { var, start, end, body } => {
                    let (Ok(a), Ok(b)) = (self.const_index(start, cx), self.const_index(end, cx)) else { continue };
                    if b - a > 100_000 {
                        self.error(
                            Diagnostic::error(Code::BadIndex, format!("loop of {} iterations", b - a))
                                .at(start.span.to(end.span), "too many iterations")
                                .note("loops are expanded at compile time; the limit is 100 000"),
                        );
                        continue;
                    }
                    for i in a..b {
                        let mut icx = cx.clone();
                        let n = self.dag.constant(i as f64);
                        icx.env.push((var.name.clone(), Value::Num(n, Dim::NONE)));
                        self.collect(m, &body.stmts, &icx, true);
                    }
                }
                StmtKind::Point { .. } => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "a `point` belongs inside a body block")
                            .at(s.span, "not inside a body")
                            .hint("write `point tip = [1, 0] m` inside `body … { }`; for a point on the ground use `ground @ [x, y, z] m`"),
                    );
                }
                StmtKind::Set { .. } | StmtKind::Initial { .. } | StmtKind::Record { .. } => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "`set`, `initial` and `record` belong in an analysis")
                            .at(s.span, "inside a model")
                            .hint("put them in `simulate NAME on MODEL { … }`"),
                    );
                }
            }
        }
    }

    fn decl_name(&mut self, m: usize, name: &ast::DeclName, cx: &Cx) -> R<String> {
        match &name.index {
            None => Ok(name.ident.name.clone()),
            Some(e) => {
                let i = self.const_index(e, cx)?;
                let st = &mut self.models[m];
                st.indexed.insert(name.ident.name.clone());
                let r = st.index_ranges.entry(name.ident.name.clone()).or_insert((i, i));
                r.0 = r.0.min(i);
                r.1 = r.1.max(i);
                Ok(format!("{}[{i}]", name.ident.name))
            }
        }
    }

    fn cx_for(&self, m: usize, env: &[(String, Value)]) -> Cx {
        Cx { module: self.models[m].module, model: Some(m), measure_model: None, env: env.to_vec() }
    }

    /// A name declared in model `m`.
    pub fn model_lookup(&mut self, m: usize, name: &str, span: Span) -> R<Option<Value>> {
        let Some((what, _)) = self.models[m].names.get(name).copied() else { return Ok(None) };
        Ok(Some(match what {
            MName::Param(i) => {
                let (dim, _) = self.param(m, i)?;
                Value::Num(self.dag.var(Var::P(i as u32)), dim)
            }
            MName::Const(i) => self.model_const(m, i)?,
            MName::Body(i) => Value::Entity(Entity::Body(BodyRef::Body(i))),
            MName::Joint(i) => Value::Entity(Entity::Joint(i)),
            MName::Spring(i) => Value::Entity(Entity::Spring(i)),
            MName::Output(i) => {
                let _ = span;
                Value::Entity(Entity::Output(i))
            }
        }))
    }

    fn cycle(&mut self, name: &str, span: Span) -> Reported {
        self.error(
            Diagnostic::error(Code::CyclicDefinition, format!("`{name}` depends on itself"))
                .at(span, "its definition refers back to it")
                .hint("break the cycle: give one of the definitions a value of its own"),
        )
    }

    /// Dimension and default of parameter `i`.
    pub fn param(&mut self, m: usize, i: usize) -> R<(Dim, NodeId)> {
        let slot = &self.models[m].params[i];
        match &slot.state {
            Lazy::Done(x) => return Ok(*x),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, s) = (slot.decl.name.clone(), slot.decl.name_span);
                return Err(self.cycle(&n, s));
            }
            Lazy::Todo => {}
        }
        let stmt = slot.decl.stmt;
        self.models[m].params[i].state = Lazy::Busy;
        let StmtKind::Param { value, ty, name } = &stmt.kind else { unreachable!() };
        if let (ast::ExprKind::Number { value: v, unit: None }, None) = (&value.kind, ty) {
            if *v == 0.0 {
                self.diags.push(
                    Diagnostic::warning(Code::UnitlessZero, format!("parameter `{}` is a bare 0, so it is dimensionless", name.name))
                        .at(value.span, "no unit")
                        .hint(format!("write `param {} = 0 m` (or the unit it should have) to give it a dimension", name.name)),
                );
            }
        }
        let cx = self.cx_for(m, &[]);
        let r = (|| {
            let v = self.eval(value, &cx)?;
            let v = self.check_annotation(v, ty.as_ref(), value.span)?;
            match v {
                Value::Num(n, d) => {
                    self.expect_static(&[n], value.span, "a parameter")?;
                    Ok((d, n))
                }
                other => Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, format!("a parameter is a scalar, found {}", other.describe()))
                        .at(value.span, "not a scalar")
                        .hint("declare one parameter per component, or use a `const` for vectors"),
                )),
            }
        })();
        self.models[m].params[i].state = match r {
            Ok(x) => Lazy::Done(x),
            Err(_) => Lazy::Failed,
        };
        r
    }

    fn model_const(&mut self, m: usize, i: usize) -> R<Value> {
        let slot = &self.models[m].consts[i];
        match &slot.state {
            Lazy::Done(x) => return Ok(x.clone()),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, s) = (slot.decl.name.clone(), slot.decl.name_span);
                return Err(self.cycle(&n, s));
            }
            Lazy::Todo => {}
        }
        let stmt = slot.decl.stmt;
        self.models[m].consts[i].state = Lazy::Busy;
        let StmtKind::Const { value, ty, .. } = &stmt.kind else { unreachable!() };
        let cx = self.cx_for(m, &[]);
        let r = (|| {
            let v = self.eval(value, &cx)?;
            let v = self.check_annotation(v, ty.as_ref(), value.span)?;
            let nodes = v.nodes();
            if self.dag.depends_on(&nodes, |_| true) {
                return Err(self.error(
                    Diagnostic::error(Code::NotConstant, "a `const` must not depend on parameters, time or the motion")
                        .at(value.span, "not a compile-time value")
                        .hint("declare it as a `param` if it should follow other parameters"),
                ));
            }
            Ok(v)
        })();
        self.models[m].consts[i].state = match &r {
            Ok(x) => Lazy::Done(x.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    /// The elaborated body `i` (elaborated on first use).
    pub fn body(&mut self, m: usize, i: usize) -> R<hir::Body> {
        let slot = &self.models[m].bodies[i];
        match &slot.state {
            Lazy::Done(x) => return Ok(x.clone()),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, s) = (slot.decl.name.clone(), slot.decl.name_span);
                return Err(self.cycle(&n, s));
            }
            Lazy::Todo => {}
        }
        let decl = slot.decl.clone();
        self.models[m].bodies[i].state = Lazy::Busy;
        let r = self.body_inner(m, &decl);
        self.models[m].bodies[i].state = match &r {
            Ok(x) => Lazy::Done(x.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    fn body_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::Body> {
        let StmtKind::Body { kind, body, .. } = &decl.stmt.kind else { unreachable!() };
        match kind.name.as_str() {
            "rigid" => {}
            "flexible" => {
                return Err(self.error(
                    Diagnostic::error(Code::UnknownKind, "flexible bodies are not supported by this version of mbdc")
                        .at(kind.span, "body kind")
                        .note("supported body kinds: rigid"),
                ));
            }
            other => {
                let hint = did_you_mean(other, ["rigid", "flexible"]).map(|s| format!("did you mean `{s}`?"));
                return Err(self.error(
                    Diagnostic::error(Code::UnknownKind, format!("unknown body kind `{other}`"))
                        .at(kind.span, "not a body kind")
                        .note("supported body kinds: rigid")
                        .maybe_hint(hint),
                ));
            }
        }
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        let planar = self.models[m].space == Space::Planar;
        let props = self.props("a rigid body", stmts, &[], &["mass", "inertia", "com", "at", "orientation", "shape"]);
        let cx = self.cx_for(m, &decl.env);
        let mut failed = false;
        let mut shape: Option<(NodeId, Mat3, Span)> = None;
        if let Some((sk, _)) = props.get("shape") {
            for key in ["mass", "inertia"] {
                if let Some((k, _)) = props.get(key) {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::DuplicateProperty,
                            format!("body `{}` gives its {key} twice: by `{key}` and by `shape`", decl.name),
                        )
                        .at(k.span, format!("`{key}` here"))
                        .also(sk.span, format!("the shape also sets the {key}"))
                        .hint(format!("remove `{key}`, or set mass and inertia without `shape`")),
                    ));
                }
            }
        }
        if let Some((k, e)) = props.get("shape") {
            match self.eval(e, &cx).and_then(|v| self.shape_record(v, e.span, k.span)) {
                Ok(s) => shape = Some(s),
                // The shape's own error explains the missing mass.
                Err(_) => return Err(Reported),
            }
        }
        let mass = match props.get("mass") {
            Some((k, e)) => self.eval(e, &cx).and_then(|v| self.expect_scalar(v, Dim::MASS, e.span, Some(k.span))).map(|n| (n, e.span)),
            None => match &shape {
                Some((n, _, sp)) => Ok((*n, *sp)),
                None => Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("body `{}` has no `mass`", decl.name))
                        .at(decl.name_span, "needs a mass")
                        .hint("add `mass = … kg`, or `shape = rod(length = …, mass = …)` from `std::shapes`"),
                )),
            },
        };
        let inertia = match props.get("inertia") {
            Some((k, e)) => self.eval(e, &cx).and_then(|v| self.inertia_value(v, planar, e.span, k.span)).map(|i| (i, Some(e.span))),
            None => Ok(match &shape {
                Some((_, i, sp)) => (*i, Some(*sp)),
                None => ([[Dag::ZERO; 3]; 3], None),
            }),
        };
        let vec_prop = |el: &mut Self, key: &str, dim: Dim| -> R<Option<(Vec3, Span)>> {
            match props.get(key) {
                Some((k, e)) => {
                    let v = el.eval(e, &cx)?;
                    Ok(Some((el.expect_vec3(v, dim, e.span, Some(k.span))?, e.span)))
                }
                None => Ok(None),
            }
        };
        let com = vec_prop(self, "com", Dim::LENGTH);
        let at = vec_prop(self, "at", Dim::LENGTH);
        let orientation = match props.get("orientation") {
            Some((k, e)) => self.eval(e, &cx).and_then(|v| self.rotation_value(v, planar, e.span, k.span)).map(|r| (r, Some(e.span))),
            None => Ok((identity(), None)),
        };
        let mut points = Vec::new();
        for s in stmts {
            if let StmtKind::Point { name, value } = &s.kind {
                let Ok(pname) = self.decl_name(m, name, &cx) else {
                    failed = true;
                    continue;
                };
                if points.iter().any(|p: &hir::NamedPoint| p.name == pname) || ["com", "origin"].contains(&pname.as_str()) {
                    self.error(
                        Diagnostic::error(Code::DuplicateName, format!("point `{pname}` is declared twice on body `{}`", decl.name))
                            .at(name.span, "again here"),
                    );
                    failed = true;
                    continue;
                }
                match self.eval(value, &cx).and_then(|v| self.expect_vec3(v, Dim::LENGTH, value.span, Some(name.span))) {
                    Ok(off) => {
                        if self.expect_static(&off, value.span, "a point").is_err() {
                            failed = true;
                        }
                        points.push(hir::NamedPoint { name: pname, offset: off, span: name.span })
                    }
                    Err(_) => failed = true,
                }
            } else if !matches!(s.kind, StmtKind::Property { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties and `point` declarations belong in a body block")
                        .at(s.span, "not allowed in a body"),
                );
                failed = true;
            }
        }
        let (Ok((mass, mass_span)), Ok((inertia, inertia_span)), Ok(com), Ok(at), Ok((orientation, orientation_span))) =
            (mass, inertia, com, at, orientation)
        else {
            return Err(Reported);
        };
        if failed {
            return Err(Reported);
        }
        // Each property where it was written: none may depend on time or the motion.
        let mut checks: Vec<(Vec<NodeId>, Span, &str)> = vec![(vec![mass], mass_span, "the mass of a body")];
        checks.push((inertia.iter().flatten().copied().collect(), inertia_span.unwrap_or(decl.name_span), "the inertia of a body"));
        if let Some((c, sp)) = com {
            checks.push((c.to_vec(), sp, "the centre of mass"));
        }
        if let Some((a, sp)) = at {
            checks.push((a.to_vec(), sp, "the position of a body"));
        }
        checks.push((
            orientation.iter().flatten().copied().collect(),
            orientation_span.unwrap_or(decl.name_span),
            "the orientation of a body",
        ));
        let mut dynamic = false;
        for (nodes, sp, what) in checks {
            dynamic |= self.expect_static(&nodes, sp, what).is_err();
        }
        if dynamic {
            return Err(Reported);
        }
        let com = com.map_or([Dag::ZERO; 3], |c| c.0);
        let position = at.map_or([Dag::ZERO; 3], |c| c.0);
        Ok(hir::Body {
            name: decl.name.clone(),
            span: decl.name_span,
            mass,
            mass_span,
            inertia,
            inertia_span,
            com,
            position,
            orientation,
            orientation_span,
            points,
        })
    }

    fn shape_record(&mut self, v: Value, span: Span, key: Span) -> R<(NodeId, Mat3, Span)> {
        let Value::Record(fields) = v else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("`shape` takes a record with `mass` and `inertia`, found {}", v.describe()))
                    .at(span, "not a record")
                    .also(key, "shape given here")
                    .hint("use a function of `std::shapes`, e.g. `shape = rod(length = 1 m, mass = 1 kg)`"),
            ));
        };
        let get = |n: &str| fields.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone());
        let (Some(mv), Some(iv)) = (get("mass"), get("inertia")) else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownField, "the `shape` record needs fields `mass` and `inertia`").at(span, "missing field"),
            ));
        };
        let mass = self.expect_scalar(mv, Dim::MASS, span, Some(key))?;
        let inertia = self.expect_mat3(iv, Dim::INERTIA, span, Some(key))?;
        Ok((mass, inertia, span))
    }

    fn inertia_value(&mut self, v: Value, planar: bool, span: Span, key: Span) -> R<Mat3> {
        match v {
            Value::Num(n, d) if planar => {
                self.expect_scalar(Value::Num(n, d), Dim::INERTIA, span, Some(key))?;
                let mut i = [[Dag::ZERO; 3]; 3];
                i[2][2] = n;
                Ok(i)
            }
            Value::Num(..) => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "a scalar inertia is for planar models")
                    .at(span, "one moment of inertia")
                    .also(key, "in a spatial model the inertia is a tensor")
                    .hint("give principal moments `[Ixx, Iyy, Izz] kg*m^2` or a full 3×3 tensor; or add `space = planar`"),
            )),
            Value::Vector(e, d) if e.len() == 3 => {
                self.expect_vec3(Value::Vector(e.clone(), d), Dim::INERTIA, span, Some(key))?;
                Ok([[e[0], Dag::ZERO, Dag::ZERO], [Dag::ZERO, e[1], Dag::ZERO], [Dag::ZERO, Dag::ZERO, e[2]]])
            }
            Value::Matrix(..) => self.expect_mat3(v, Dim::INERTIA, span, Some(key)),
            other => Err(self.error(
                Diagnostic::error(
                    Code::TypeMismatch,
                    format!("expected an inertia (scalar, principal moments or 3×3 tensor), found {}", other.describe()),
                )
                .at(span, "not an inertia")
                .also(key, "for this property"),
            )),
        }
    }

    /// A rotation: a 3×3 matrix, or (planar) an angle about z.
    pub fn rotation_value(&mut self, v: Value, planar: bool, span: Span, key: Span) -> R<Mat3> {
        match v {
            Value::Num(n, d) if planar => {
                self.expect_scalar(Value::Num(n, d), Dim::ANGLE, span, Some(key))?;
                Ok(super::builtins::rot_z(&mut self.dag, n))
            }
            Value::Matrix(..) => self.expect_mat3(v, Dim::NONE, span, Some(key)),
            other => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("expected a rotation, found {}", other.describe()))
                    .at(span, "not a rotation")
                    .also(key, "for this property")
                    .hint(if planar { "give an angle, e.g. `30 deg`" } else { "give a rotation matrix, e.g. `rotate_z(30 deg)`" }),
            )),
        }
    }

    /// World position of a point in the reference configuration.
    pub fn point_reference(&mut self, m: usize, p: PointRef) -> R<Vec3> {
        match p.body {
            BodyRef::Ground => Ok(p.offset),
            BodyRef::Body(i) => {
                let b = self.body(m, i)?;
                let rotated = super::builtins::mat_vec(&mut self.dag, &b.orientation, &p.offset);
                Ok([0, 1, 2].map(|k| self.dag.add(b.position[k], rotated[k])))
            }
        }
    }

    /// Fields of model elements: `body.tip`, `body.com`, `body.at`, `joint.rate`, `spring.force`, …
    pub fn entity_field(&mut self, ent: Entity, field: &Ident, _sv: Span, cx: &Cx) -> R<Value> {
        let f = field.name.as_str();
        let Some(m) = cx.model.or(cx.measure_model) else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownField, "model elements are only visible inside their model").at(field.span, "here"),
            ));
        };
        match ent {
            Entity::Body(BodyRef::Ground) => match f {
                "origin" => Ok(Value::Point(PointRef { body: BodyRef::Ground, offset: [Dag::ZERO; 3] })),
                _ => Err(self.error(
                    Diagnostic::error(Code::UnknownField, format!("the ground has no field `{f}`"))
                        .at(field.span, "unknown field")
                        .hint("a point on the ground is written `ground @ [x, y, z] m`"),
                )),
            },
            Entity::Body(BodyRef::Body(i)) => {
                let b = self.body(m, i)?;
                match f {
                    "com" => Ok(Value::Point(PointRef { body: BodyRef::Body(i), offset: b.com })),
                    "origin" => Ok(Value::Point(PointRef { body: BodyRef::Body(i), offset: [Dag::ZERO; 3] })),
                    "at" => {
                        let n = if self.models[m].space == Space::Planar { 2 } else { 3 };
                        Ok(Value::Vector(b.position[..n].to_vec(), Dim::LENGTH))
                    }
                    "mass" => Ok(Value::Num(b.mass, Dim::MASS)),
                    "orientation" => Ok(Value::Matrix(b.orientation.iter().map(|r| r.to_vec()).collect(), Dim::NONE)),
                    _ => match b.points.iter().find(|p| p.name == f) {
                        Some(p) => Ok(Value::Point(PointRef { body: BodyRef::Body(i), offset: p.offset })),
                        None => {
                            let mut names: Vec<&str> = b.points.iter().map(|p| p.name.as_str()).collect();
                            names.extend(["com", "origin", "at", "mass", "orientation"]);
                            let hint = did_you_mean(f, names.iter().copied()).map(|s| format!("did you mean `{s}`?"));
                            Err(self.error(
                                Diagnostic::error(Code::UnknownField, format!("body `{}` has no point or field `{f}`", b.name))
                                    .at(field.span, "unknown")
                                    .note(format!("points and fields: {}", names.join(", ")))
                                    .maybe_hint(hint),
                            ))
                        }
                    },
                }
            }
            Entity::Joint(j) => match f {
                "coordinate" | "angle" | "q" => self.measure_value(Measure::Coordinate { joint: j }, field.span, cx),
                "rate" => self.measure_value(Measure::Rate { joint: j }, field.span, cx),
                "spring" => {
                    self.joint(m, j)?;
                    match self.models[m].joint_springs.get(&j) {
                        Some(s) => Ok(Value::Entity(Entity::Spring(*s))),
                        None => Err(self.error(
                            Diagnostic::error(Code::UnknownField, "this joint has no spring")
                                .at(field.span, "no `spring = …` in the joint"),
                        )),
                    }
                }
                _ => Err(self.error(
                    Diagnostic::error(Code::UnknownField, format!("a joint has no field `{f}`"))
                        .at(field.span, "unknown field")
                        .hint("joint fields: coordinate, rate, spring"),
                )),
            },
            Entity::Spring(s) => match f {
                "force" => self.measure_value(Measure::SpringForce { spring: s }, field.span, cx),
                "length" => self.measure_value(Measure::SpringLength { spring: s }, field.span, cx),
                _ => Err(self.error(
                    Diagnostic::error(Code::UnknownField, format!("a spring-damper has no field `{f}`"))
                        .at(field.span, "unknown field")
                        .hint("fields: force, length"),
                )),
            },
            Entity::Output(_) => {
                Err(self
                    .error(Diagnostic::error(Code::UnknownField, format!("an output has no field `{f}`")).at(field.span, "unknown field")))
            }
        }
    }

    /// The value of a measurement (only in outputs).
    pub fn measure_value(&mut self, meas: Measure, span: Span, cx: &Cx) -> R<Value> {
        let Some(m) = cx.measure_model else {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, "measurements of the motion are only available in outputs")
                    .at(span, "measures the motion")
                    .hint("use it in `output NAME = …`"),
            ));
        };
        let dim = self.measure_dim(m, &meas, span)?;
        Ok(Value::Num(self.measure_var(m, meas), dim))
    }

    /// The placeholder node of a measurement.
    pub fn measure_var(&mut self, m: usize, meas: Measure) -> NodeId {
        let st = &mut self.models[m];
        let id = match st.measure_index.get(&meas) {
            Some(i) => *i,
            None => {
                let i = st.measures.len() as u32;
                st.measures.push(meas);
                st.measure_index.insert(meas, i);
                i
            }
        };
        self.dag.var(Var::Measure(id))
    }

    fn measure_dim(&mut self, m: usize, meas: &Measure, span: Span) -> R<Dim> {
        Ok(match meas {
            Measure::Coordinate { joint } | Measure::Rate { joint } => {
                let kind = self.models[m].joint_kinds[*joint];
                let rate = matches!(meas, Measure::Rate { .. });
                match kind {
                    Some(JointKind::Revolute) => {
                        if rate {
                            Dim::ANGULAR_VELOCITY
                        } else {
                            Dim::ANGLE
                        }
                    }
                    Some(JointKind::Prismatic) => {
                        if rate {
                            Dim::VELOCITY
                        } else {
                            Dim::LENGTH
                        }
                    }
                    Some(k) => {
                        let name = self.models[m].joints[*joint].decl.name.clone();
                        return Err(self.error(
                            Diagnostic::error(Code::WrongKind, format!("joint `{name}` ({}) has no single coordinate", k.name()))
                                .at(span, "coordinate of a multi-axis joint")
                                .hint("measure the child body instead: `position(body)`, `angular_velocity(body)`"),
                        ));
                    }
                    None => return Err(Reported),
                }
            }
            Measure::SpringForce { spring } | Measure::SpringLength { spring } => {
                let rotational = self.spring_is_rotational(m, *spring)?;
                let force = matches!(meas, Measure::SpringForce { .. });
                match (force, rotational) {
                    (true, false) => Dim::FORCE,
                    (true, true) => Dim::TORQUE,
                    (false, false) => Dim::LENGTH,
                    (false, true) => Dim::ANGLE,
                }
            }
            _ => unreachable!("dimension of vector measurements is set by their builtins"),
        })
    }

    fn spring_is_rotational(&mut self, m: usize, s: usize) -> R<bool> {
        let sp = self.spring(m, s)?;
        Ok(match sp.kind {
            hir::SpringKind::Joint { joint, .. } => self.models[m].joint_kinds[joint] == Some(JointKind::Revolute),
            _ => false,
        })
    }

    /// The elaborated joint `i`.
    pub fn joint(&mut self, m: usize, i: usize) -> R<hir::Joint> {
        let slot = &self.models[m].joints[i];
        match &slot.state {
            Lazy::Done(x) => return Ok(x.clone()),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, s) = (slot.decl.name.clone(), slot.decl.name_span);
                return Err(self.cycle(&n, s));
            }
            Lazy::Todo => {}
        }
        let decl = slot.decl.clone();
        self.models[m].joints[i].state = Lazy::Busy;
        let r = self.joint_inner(m, i, &decl);
        self.models[m].joints[i].state = match &r {
            Ok(x) => Lazy::Done(x.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    fn joint_inner(&mut self, m: usize, ji: usize, decl: &Decl<'a>) -> R<hir::Joint> {
        let StmtKind::Joint { kind, args, args_span, body, .. } = &decl.stmt.kind else { unreachable!() };
        let Some(jk) = self.models[m].joint_kinds[ji] else {
            let future = ["cylindrical", "universal", "planar", "screw"];
            let mut d = Diagnostic::error(Code::UnknownKind, format!("unknown joint kind `{}`", kind.name))
                .at(kind.span, "not a joint kind")
                .note("joint kinds: fixed, revolute, prismatic, spherical, free");
            if future.contains(&kind.name.as_str()) {
                d = Diagnostic::error(Code::UnknownKind, format!("`{}` joints are not supported by this version of mbdc", kind.name))
                    .at(kind.span, "unsupported joint kind")
                    .note("joint kinds: fixed, revolute, prismatic, spherical, free");
            } else if let Some(s) = did_you_mean(&kind.name, ["fixed", "revolute", "prismatic", "spherical", "free"]) {
                d = d.hint(format!("did you mean `{s}`?"));
            }
            return Err(self.error(d));
        };
        let planar = self.models[m].space == Space::Planar;
        let cx = self.cx_for(m, &decl.env);
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        for s in stmts {
            if !matches!(s.kind, StmtKind::Property { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties belong in a joint block").at(s.span, "not allowed in a joint"),
                );
            }
        }
        let allowed: &[&str] = match jk {
            JointKind::Fixed => &["at"],
            JointKind::Revolute | JointKind::Prismatic => &["at", "axis", "initial", "rate", "spring", "damper", "offset"],
            JointKind::Spherical => &["at", "initial", "rate"],
            JointKind::Free => &["initial", "rate", "velocity"],
        };
        let what = format!("a {} joint", jk.name());
        let props = self.props(&what, stmts, args, allowed);
        let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        if positional.len() != 2 {
            return Err(self.error(
                Diagnostic::error(
                    Code::BadArguments,
                    format!("a joint connects two bodies: `{}(parent, child, …)`, found {} bodies", jk.name(), positional.len()),
                )
                .at(*args_span, "expected parent and child")
                .hint("write e.g. `joint pivot: revolute(ground, arm, at = [0, 0] m)`"),
            ));
        }
        let mut ends = Vec::new();
        for a in &positional {
            let v = self.eval(&a.value, &cx)?;
            let r = match v {
                Value::Entity(Entity::Body(b)) => (b, None),
                Value::Point(p) => (p.body, Some(p)),
                other => {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("a joint connects bodies or points, found {}", other.describe()))
                            .at(a.value.span, "not a body")
                            .hint("name a body, `ground`, or a point such as `arm.tip`"),
                    ));
                }
            };
            ends.push((r, a.value.span));
        }
        let ((parent, ppoint), parent_span) = ends[0];
        let ((child, cpoint), child_span) = ends[1];
        if parent == child {
            return Err(self.error(
                Diagnostic::error(Code::SelfJoint, format!("joint `{}` connects `{}` to itself", decl.name, self.body_label(m, parent)))
                    .at(child_span, "same body")
                    .also(parent_span, "as this one"),
            ));
        }
        // The joint's position: `at`, else a point given as one end, else the child's origin.
        let mut candidates: Vec<(Vec3, Span)> = Vec::new();
        if let Some((k, e)) = props.get("at") {
            let v = self.eval(e, &cx)?;
            candidates.push((self.expect_vec3(v, Dim::LENGTH, e.span, Some(k.span))?, e.span));
        }
        for (pt, sp) in [(ppoint, parent_span), (cpoint, child_span)] {
            if let Some(p) = pt {
                candidates.push((self.point_reference(m, p)?, sp));
            }
        }
        let position = match candidates.first() {
            Some((p, _)) => *p,
            None => match (child, jk) {
                (BodyRef::Body(c), _) => self.body(m, c)?.position,
                (BodyRef::Ground, _) => match parent {
                    BodyRef::Body(p) => self.body(m, p)?.position,
                    BodyRef::Ground => [Dag::ZERO; 3],
                },
            },
        };
        for w in candidates.windows(2) {
            let diff: Vec<NodeId> = (0..3).map(|k| self.dag.sub(w[0].0[k], w[1].0[k])).collect();
            // Positions may depend on parameters: compare at their defaults.
            if let Some(dist) = self.eval_default_norm(m, &diff) {
                if dist > 1e-9 {
                    self.error(
                        Diagnostic::error(Code::JointPointsApart, format!("the points of joint `{}` are {dist:.4} m apart", decl.name))
                            .at(w[1].1, "this point")
                            .also(w[0].1, "is not at this one")
                            .hint("a joint joins two coincident points in the reference configuration; move a body or a point"),
                    );
                }
            }
        }
        let mut axis = None;
        let mut axis_span = None;
        if jk.is_single() {
            match props.get("axis") {
                Some((k, e)) => {
                    let v = self.eval(e, &cx)?;
                    let a = self.expect_vec3(v, Dim::NONE, e.span, Some(k.span))?;
                    self.expect_static(&a, e.span, "a joint axis")?;
                    axis = Some(a);
                    axis_span = Some(e.span);
                }
                None if jk == JointKind::Revolute => axis = Some([Dag::ZERO, Dag::ZERO, Dag::ONE]),
                None => {
                    return Err(self.error(
                        Diagnostic::error(Code::MissingProperty, format!("prismatic joint `{}` needs an `axis`", decl.name))
                            .at(decl.name_span, "no axis")
                            .hint("add e.g. `axis = [0, 1]` (the direction of sliding, world frame)"),
                    ));
                }
            }
        }
        let scalar_dims = |rate: bool| match (jk, rate) {
            (JointKind::Prismatic, false) => Dim::LENGTH,
            (JointKind::Prismatic, true) => Dim::VELOCITY,
            (_, false) => Dim::ANGLE,
            (_, true) => Dim::ANGULAR_VELOCITY,
        };
        let mut initial = None;
        if let Some((k, e)) = props.get("initial") {
            let v = self.eval(e, &cx)?;
            let iv = self.initial_value(jk, planar, false, v, e.span, k.span, scalar_dims(false))?;
            initial = Some((iv, e.span));
        }
        let mut rate = None;
        if let Some((k, e)) = props.get("rate") {
            let v = self.eval(e, &cx)?;
            let iv = self.initial_value(jk, planar, true, v, e.span, k.span, scalar_dims(true))?;
            rate = Some((iv, e.span));
        }
        let mut velocity = None;
        if let Some((k, e)) = props.get("velocity") {
            let v = self.eval(e, &cx)?;
            let vel = self.expect_vec3(v, Dim::VELOCITY, e.span, Some(k.span))?;
            self.expect_static(&vel, e.span, "a start value")?;
            velocity = Some((vel, e.span));
        }
        // Inline joint spring-damper.
        if props.get("spring").is_some() || props.get("damper").is_some() || props.get("offset").is_some() {
            let (kd, cd, od) = spring_dims(jk);
            let get = |el: &mut Self, key: &str, dim: Dim| -> R<Option<(NodeId, Span)>> {
                match props.get(key) {
                    Some((k, e)) => {
                        let v = el.eval(e, &cx)?;
                        let n = el.expect_scalar(v, dim, e.span, Some(k.span))?;
                        el.expect_static(&[n], e.span, "a spring coefficient")?;
                        Ok(Some((n, e.span)))
                    }
                    None => Ok(None),
                }
            };
            let k = get(self, "spring", kd)?;
            let c = get(self, "damper", cd)?;
            let o = get(self, "offset", od)?;
            if k.is_none() && c.is_none() {
                let (ok, _) = props.get("offset").expect("offset given");
                return Err(self.error(
                    Diagnostic::error(
                        Code::MissingProperty,
                        format!("joint `{}` has an `offset` but neither `spring` nor `damper`", decl.name),
                    )
                    .at(ok.span, "offset of what?")
                    .hint("add `spring = … N*m/rad` (or `N/m`), or remove the offset"),
                ));
            }
            let idx = self.models[m].springs.len();
            let sd = hir::SpringDamper {
                name: format!("{}.spring", decl.name),
                span: decl.name_span,
                kind: hir::SpringKind::Joint { joint: ji, offset: o.map_or(Dag::ZERO, |x| x.0) },
                stiffness: k.map_or(Dag::ZERO, |x| x.0),
                damping: c.map_or(Dag::ZERO, |x| x.0),
                stiffness_span: k.map(|x| x.1),
                damping_span: c.map(|x| x.1),
            };
            self.models[m].springs.push(Slot { decl: decl.clone(), state: Lazy::Done(sd) });
            self.models[m].joint_springs.insert(ji, idx);
        }
        Ok(hir::Joint {
            name: decl.name.clone(),
            span: decl.name_span,
            kind: jk,
            parent,
            child,
            parent_span,
            child_span,
            position,
            axis,
            axis_span,
            initial,
            rate,
            velocity,
        })
    }

    /// A start value of the right shape for the joint kind.
    #[allow(clippy::too_many_arguments)]
    pub fn initial_value(
        &mut self,
        jk: JointKind,
        planar: bool,
        rate: bool,
        v: Value,
        span: Span,
        key: Span,
        scalar_dim: Dim,
    ) -> R<InitialValue> {
        let iv = match (jk, planar, rate) {
            (JointKind::Revolute | JointKind::Prismatic, _, _) | (JointKind::Free, true, _) => {
                InitialValue::Scalar(self.expect_scalar(v, scalar_dim, span, Some(key))?)
            }
            (JointKind::Spherical | JointKind::Free, false, false) => InitialValue::Rotation(self.rotation_value(v, false, span, key)?),
            (JointKind::Spherical | JointKind::Free, false, true) => {
                InitialValue::Vector(self.expect_vec3(v, Dim::ANGULAR_VELOCITY, span, Some(key))?)
            }
            (JointKind::Spherical, true, _) | (JointKind::Fixed, _, _) => {
                return Err(self.error(
                    Diagnostic::error(Code::NotAllowedHere, format!("a {} joint has no start value here", jk.name()))
                        .at(span, "not applicable"),
                ));
            }
        };
        let nodes: Vec<NodeId> = match &iv {
            InitialValue::Scalar(n) => vec![*n],
            InitialValue::Rotation(r) => r.iter().flatten().copied().collect(),
            InitialValue::Vector(v) => v.to_vec(),
        };
        self.expect_static(&nodes, span, "a start value")?;
        Ok(iv)
    }

    /// |v| at the parameters' default values (`None` if a default cannot be evaluated yet).
    pub fn eval_default_norm(&mut self, m: usize, v: &[NodeId]) -> Option<f64> {
        let n = self.models[m].params.len();
        let mut p = vec![0.0; n];
        for i in 0..n {
            let (_, def) = match &self.models[m].params[i].state {
                Lazy::Done(x) => *x,
                _ => return None,
            };
            let pv = p.clone();
            p[i] = self.dag.eval(&[def], |var| if let Var::P(j) = var { pv[j as usize] } else { f64::NAN })[0];
        }
        let vals = self.dag.eval(v, |var| if let Var::P(j) = var { p[j as usize] } else { f64::NAN });
        Some(vals.iter().map(|x| x * x).sum::<f64>().sqrt())
    }

    fn body_label(&self, m: usize, b: BodyRef) -> String {
        match b {
            BodyRef::Ground => "ground".into(),
            BodyRef::Body(i) => self.models[m].bodies[i].decl.name.clone(),
        }
    }

    /// The elaborated spring-damper `i`.
    pub fn spring(&mut self, m: usize, i: usize) -> R<hir::SpringDamper> {
        let slot = &self.models[m].springs[i];
        match &slot.state {
            Lazy::Done(x) => return Ok(x.clone()),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, s) = (slot.decl.name.clone(), slot.decl.name_span);
                return Err(self.cycle(&n, s));
            }
            Lazy::Todo => {}
        }
        let decl = slot.decl.clone();
        self.models[m].springs[i].state = Lazy::Busy;
        let r = self.spring_inner(m, &decl);
        self.models[m].springs[i].state = match &r {
            Ok(x) => Lazy::Done(x.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    fn spring_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::SpringDamper> {
        let StmtKind::Spring { on, args, body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_for(m, &decl.env);
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        for s in stmts {
            if !matches!(s.kind, StmtKind::Property { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties belong in a spring-damper block")
                        .at(s.span, "not allowed here"),
                );
            }
        }
        let (kind, dims) = match on {
            Some(target) => {
                let v = self.eval(target, &cx)?;
                let Value::Entity(Entity::Joint(j)) = v else {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("`spring_damper … on` takes a joint, found {}", v.describe()))
                            .at(target.span, "not a joint"),
                    ));
                };
                let jk = self.models[m].joint_kinds[j];
                match jk {
                    Some(k) if k.is_single() => {}
                    Some(k) => {
                        return Err(self.error(
                            Diagnostic::error(
                                Code::UnsupportedJointForce,
                                format!("a spring-damper on a {} joint is not supported", k.name()),
                            )
                            .at(target.span, "multi-axis joint")
                            .hint(
                                "joint springs act on revolute and prismatic joints; connect points with `spring_damper s(a, b)` instead",
                            ),
                        ));
                    }
                    None => return Err(Reported),
                }
                let props = self.props("a joint spring-damper", stmts, args, &["k", "c", "offset"]);
                let (kd, cd, od) = spring_dims(jk.unwrap());
                let offset = self.opt_scalar(&props, "offset", od, &cx)?;
                (SpringDraft::Joint { joint: j, offset: offset.map_or(Dag::ZERO, |x| x.0) }, (props, kd, cd))
            }
            None => {
                let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
                if positional.len() != 2 {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, "a spring-damper connects two points: `spring_damper s(a, b) { … }`")
                            .at(decl.stmt.span, format!("{} points given", positional.len()))
                            .hint("or put it on a joint: `spring_damper s on joint_name { k = … }`"),
                    ));
                }
                let mut pts = Vec::new();
                for a in positional {
                    let v = self.eval(&a.value, &cx)?;
                    pts.push(match v {
                        Value::Point(p) => p,
                        Value::Entity(Entity::Body(b)) => PointRef { body: b, offset: [Dag::ZERO; 3] },
                        other => {
                            return Err(self.error(
                                Diagnostic::error(Code::WrongKind, format!("a spring-damper end is a point, found {}", other.describe()))
                                    .at(a.value.span, "not a point")
                                    .hint("name a point such as `arm.tip`, or `ground @ [x, y, z] m`"),
                            ));
                        }
                    });
                }
                if pts[0].body == pts[1].body {
                    return Err(self.error(
                        Diagnostic::error(Code::SelfJoint, "both ends of the spring-damper are on the same body")
                            .at(decl.stmt.span, "no relative motion"),
                    ));
                }
                let props = self.props("a spring-damper", stmts, args, &["k", "c", "length"]);
                let free = self.opt_scalar(&props, "length", Dim::LENGTH, &cx)?;
                (SpringDraft::Points { a: pts[0], b: pts[1], free_length: free.map(|x| x.0) }, (props, Dim::STIFFNESS, Dim::DAMPING))
            }
        };
        let (props, kd, cd) = dims;
        let k = self.opt_scalar(&props, "k", kd, &cx)?;
        let c = self.opt_scalar(&props, "c", cd, &cx)?;
        if k.is_none() && c.is_none() {
            self.error(
                Diagnostic::error(Code::MissingProperty, format!("spring-damper `{}` has neither `k` nor `c`", decl.name))
                    .at(decl.name_span, "no stiffness or damping")
                    .hint("add `k = … N/m` and/or `c = … N*s/m`"),
            );
            return Err(Reported);
        }
        let kind = match kind {
            SpringDraft::Joint { joint, offset } => hir::SpringKind::Joint { joint, offset },
            SpringDraft::Points { a, b, free_length } => hir::SpringKind::PointToPoint { a, b, free_length },
        };
        Ok(hir::SpringDamper {
            name: decl.name.clone(),
            span: decl.name_span,
            kind,
            stiffness: k.map_or(Dag::ZERO, |x| x.0),
            damping: c.map_or(Dag::ZERO, |x| x.0),
            stiffness_span: k.map(|x| x.1),
            damping_span: c.map(|x| x.1),
        })
    }

    fn opt_scalar(&mut self, props: &Props<'a>, key: &str, dim: Dim, cx: &Cx) -> R<Option<(NodeId, Span)>> {
        match props.get(key) {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                let n = self.expect_scalar(v, dim, e.span, Some(k.span))?;
                self.expect_static(&[n], e.span, "a spring-damper property")?;
                Ok(Some((n, e.span)))
            }
            None => Ok(None),
        }
    }

    /// The elaborated output `i`.
    pub fn output(&mut self, m: usize, i: usize) -> R<hir::Output> {
        let slot = &self.models[m].outputs[i];
        match &slot.state {
            Lazy::Done(x) => return Ok(x.clone()),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, s) = (slot.decl.name.clone(), slot.decl.name_span);
                return Err(self.cycle(&n, s));
            }
            Lazy::Todo => {}
        }
        let decl = slot.decl.clone();
        self.models[m].outputs[i].state = Lazy::Busy;
        let r = self.output_inner(m, &decl);
        self.models[m].outputs[i].state = match &r {
            Ok(x) => Lazy::Done(x.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    fn output_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::Output> {
        let StmtKind::Output { value, unit, .. } = &decl.stmt.kind else { unreachable!() };
        let mut cx = self.cx_for(m, &decl.env);
        cx.measure_model = Some(m);
        let v = self.eval(value, &cx)?;
        let (components, dim) = match v {
            Value::Num(n, d) => (vec![n], d),
            Value::Vector(e, d) if e.len() <= 3 => (e, d),
            Value::Bool(n) => (vec![n], Dim::NONE),
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, format!("an output is a number or a vector, found {}", other.describe()))
                        .at(value.span, "cannot be recorded")
                        .hint("measure something: `position(body.point).y`, `coordinate(joint)`, `energy()`, …"),
                ));
            }
        };
        let uses_energy = {
            let cone = self.dag.cone(&components);
            cone.iter().any(|id| {
                matches!(self.dag.node(*id), crate::eqn::Node::Var(Var::Measure(k))
                    if matches!(self.models[m].measures[k as usize], Measure::KineticEnergy | Measure::PotentialEnergy))
            })
        };
        let (unit_s, scale) = match unit {
            Some(u) => {
                let (factor, udim) = self.unit(u)?;
                if !udim.compatible(dim) {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::DimensionMismatch,
                            format!("cannot show {} in `{}`", dim.describe(), self.sources.snippet(u.span)),
                        )
                        .at(u.span, format!("this is {}", udim.describe()))
                        .also(value.span, format!("the output is {}", dim.describe())),
                    ));
                }
                (self.sources.snippet(u.span).to_string(), 1.0 / factor)
            }
            None if uses_energy && dim.compatible(Dim::ENERGY) => ("J".to_string(), 1.0),
            None => (dim.si_unit(), 1.0),
        };
        Ok(hir::Output { name: decl.name.clone(), span: decl.name_span, components, dim, unit: unit_s, scale })
    }
}

enum SpringDraft {
    Joint { joint: usize, offset: NodeId },
    Points { a: PointRef, b: PointRef, free_length: Option<NodeId> },
}

/// Dimensions of a joint spring's stiffness, damping and offset.
fn spring_dims(jk: JointKind) -> (Dim, Dim, Dim) {
    if jk == JointKind::Prismatic {
        (Dim::STIFFNESS, Dim::DAMPING, Dim::LENGTH)
    } else {
        let torque_per_rad = Dim { angle: -1, ..Dim::TORQUE };
        let damping = Dim { angle: -1, time: -1, ..Dim::TORQUE };
        (torque_per_rad, damping, Dim::ANGLE)
    }
}

fn joint_kind(name: &str) -> Option<JointKind> {
    Some(match name {
        "fixed" => JointKind::Fixed,
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        "spherical" => JointKind::Spherical,
        "free" => JointKind::Free,
        _ => return None,
    })
}

pub fn identity() -> Mat3 {
    [[Dag::ONE, Dag::ZERO, Dag::ZERO], [Dag::ZERO, Dag::ONE, Dag::ZERO], [Dag::ZERO, Dag::ZERO, Dag::ONE]]
}
