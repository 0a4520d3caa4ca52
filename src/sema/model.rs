//! Elaboration of a `model`: declarations collected (with `for` expanded), then parameters,
//! constants, bodies, joints, spring-dampers and outputs evaluated — bodies lazily, so that a
//! joint may use a body declared below it.

use super::components::Level;
use super::eval::{Cx, Elaborator, Lazy, Reported, R};
use super::hir::{self, BodyRef, JointKind, Measure, Space, Vec3};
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
    Input(usize),
    Runway(usize),
    Contact(usize),
    State(usize),
    Coupler(usize),
    Aero(usize),
    Airframe(usize),
    Instance(usize),
    Group(usize),
}

/// `group NAME = [...]` of a model or component: its full name, its items and where they
/// are read (the instance whose outputs they name).
#[derive(Clone, Debug)]
pub struct Group<'a> {
    pub name: String,
    pub span: Span,
    pub items: &'a [ast::RecordItem],
    pub cx: Cx,
}

/// A declaration found while collecting, with the loop variables (and component parameters)
/// it was declared under and the scope its text is read in.
#[derive(Clone, Debug)]
pub struct Decl<'a> {
    pub stmt: &'a Stmt,
    /// The full name: `link[2]`, `main_l.strut`.
    pub name: String,
    pub name_span: Span,
    pub env: Vec<(String, Value)>,
    /// The module whose items the text sees (a component's own module).
    pub module: usize,
    /// The component instance it belongs to (`None` in the model itself).
    pub instance: Option<usize>,
}

/// One `instance NAME = Component(…)` of a model (nested instances included).
///
/// Invariant: every element it declares is named `prefix` + its name in the component.
#[derive(Clone, Debug)]
pub struct Instance<'a> {
    /// `main_l`, `gear[1].wheel`.
    pub name: String,
    /// `main_l.`: the prefix of its elements' names.
    pub prefix: String,
    /// The component's name.
    pub component: String,
    /// The instance's name where it is instantiated.
    pub span: Span,
    /// The instance it is declared in.
    pub parent: Option<usize>,
    /// The component's module.
    pub module: usize,
    /// The component's parameters, each bound to its argument (evaluated on first use, so
    /// that an argument may name an element declared anywhere in the parent).
    pub args: Vec<InstanceArg<'a>>,
}

/// A component parameter of an instance and the value it is bound to.
#[derive(Clone, Debug)]
pub struct InstanceArg<'a> {
    pub param: &'a ast::FnParam,
    /// The argument written at the instance (read where the instance is written), or `None`
    /// for the parameter's default (read in the component's scope).
    pub given: Option<(&'a ast::Expr, Cx)>,
    pub state: Lazy<Value>,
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
    /// The name in results and messages: `Aircraft`, or `Aircraft(modes = 2)` for a variant.
    pub display: String,
    /// The model's compile-time arguments with their values (defaults or the analysis's).
    pub args: Vec<(String, Value)>,
    pub instances: Vec<Instance<'a>>,
    pub groups: Vec<Group<'a>>,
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
    pub inputs: Vec<Slot<'a, hir::Input>>,
    pub runways: Vec<Slot<'a, hir::Runway>>,
    pub contacts: Vec<Slot<'a, hir::Contact>>,
    /// Controller states: their dimension and start value (what their names need), then the
    /// whole declaration.
    pub state_heads: Vec<Slot<'a, (Dim, NodeId)>>,
    pub states: Vec<Slot<'a, hir::State>>,
    pub couplers: Vec<Slot<'a, hir::Coupler>>,
    pub aeros: Vec<Slot<'a, hir::Aero>>,
    pub airframes: Vec<Slot<'a, hir::Airframe>>,
    pub measures: Vec<Measure>,
    pub(super) measure_index: HashMap<Measure, u32>,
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
        let (gravity, given, gravity_span) = match self.gravity {
            Some((g, sp)) => (g, true, Some(sp)),
            None => ([Dag::ZERO; 3], false, None),
        };
        hir::Model {
            name: self.display.clone(),
            span: self.decl.name.span,
            space: self.space,
            gravity,
            gravity_given: given,
            gravity_span,
            params,
            bodies: done(&self.bodies),
            joints: done(&self.joints),
            springs: done(&self.springs),
            outputs: done(&self.outputs),
            inputs: done(&self.inputs),
            runways: done(&self.runways),
            contacts: done(&self.contacts),
            states: done(&self.states),
            couplers: done(&self.couplers),
            aeros: done(&self.aeros),
            airframes: done(&self.airframes),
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
    /// unknown (E0206) and repeated (E0213) keys. (For analysis blocks, whose callers refuse
    /// every statement but properties.)
    pub fn props(&mut self, what: &str, stmts: &'a [Stmt], args: &'a [ast::Arg], allowed: &[&str]) -> Props<'a> {
        self.props_where(what, stmts, args, allowed, None)
    }

    /// [`Self::props`] of an element's block, read in `cx`: properties inside `if` statements
    /// count when their compile-time condition holds.
    pub fn props_in(&mut self, what: &str, stmts: &'a [Stmt], args: &'a [ast::Arg], allowed: &[&str], cx: &Cx) -> Props<'a> {
        self.props_where(what, stmts, args, allowed, Some(cx))
    }

    fn props_where(&mut self, what: &str, stmts: &'a [Stmt], args: &'a [ast::Arg], allowed: &[&str], cx: Option<&Cx>) -> Props<'a> {
        let mut map: HashMap<&'a str, (&'a Ident, &'a ast::Expr)> = HashMap::new();
        let mut entries: Vec<(&'a Ident, &'a ast::Expr)> = Vec::new();
        for a in args {
            if let Some(n) = &a.name {
                entries.push((n, &a.value));
            }
        }
        self.property_entries(what, stmts, cx, false, &mut entries);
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

    /// The `key = value` statements of a block, with those of the taken branches of `if`
    /// statements (when `cx` is given); other statements inside an `if` are refused (E0215).
    fn property_entries(
        &mut self,
        what: &str,
        stmts: &'a [Stmt],
        cx: Option<&Cx>,
        nested: bool,
        out: &mut Vec<(&'a Ident, &'a ast::Expr)>,
    ) {
        for s in stmts {
            match &s.kind {
                StmtKind::Property { key, value } => out.push((key, value)),
                StmtKind::If { cond, then, otherwise } => {
                    let Some(cx) = cx else { continue };
                    let Ok(taken) = self.static_condition(cond, cx) else { continue };
                    if let Some(b) = if taken { Some(then) } else { otherwise.as_ref() } {
                        self.property_entries(what, &b.stmts, Some(cx), true, out);
                    }
                }
                _ if nested => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, format!("inside {what}, an `if` holds properties only"))
                            .at(s.span, "not a property")
                            .hint("put the `if` around the whole declaration, at the level of the model or component"),
                    );
                }
                _ => {}
            }
        }
    }

    /// Index of the elaborated model for a `model` item with its default arguments
    /// (elaborating it on first use).
    pub fn model_index(&mut self, module: usize, item: usize) -> R<usize> {
        self.model_variant(module, item, None, module)
    }

    /// Index of the elaborated model for a `model` item with compile-time arguments `args`
    /// (written in module `from`; `None`: the defaults). One elaboration per distinct set of
    /// argument values.
    pub fn model_variant(&mut self, module: usize, item: usize, args: Option<&'a [ast::Arg]>, from: usize) -> R<usize> {
        let modules = self.modules;
        let ast::Item::Model(decl) = &modules[module].ast.items[item] else { unreachable!() };
        let bound = self.model_arguments(decl, module, args, from)?;
        self.model_variant_bound(module, item, bound)
    }

    /// The model variant of item `item` of `module` with its arguments bound (elaborated once
    /// per distinct set of values: a sweep over a compile-time argument asks for each value).
    pub(super) fn model_variant_bound(&mut self, module: usize, item: usize, bound: super::components::ModelArguments) -> R<usize> {
        let modules = self.modules;
        let ast::Item::Model(decl) = &modules[module].ast.items[item] else { unreachable!() };
        let super::components::ModelArguments { env, key, display } = bound;
        match self.model_items.get(&(module, item, key.clone())) {
            Some(Lazy::Done(i)) => return Ok(*i),
            Some(Lazy::Failed) | Some(Lazy::Busy) => return Err(Reported),
            _ => {}
        }
        self.model_items.insert((module, item, key.clone()), Lazy::Busy);
        let idx = self.models.len();
        self.models.push(ModelState {
            module,
            decl,
            display,
            args: env,
            instances: Vec::new(),
            groups: Vec::new(),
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
            inputs: Vec::new(),
            runways: Vec::new(),
            contacts: Vec::new(),
            state_heads: Vec::new(),
            states: Vec::new(),
            couplers: Vec::new(),
            aeros: Vec::new(),
            airframes: Vec::new(),
            measures: Vec::new(),
            measure_index: HashMap::new(),
            gravity: None,
            errors_before: self.diags.error_count(),
        });
        let saved_planar = self.planar;
        let saved_instance = self.current_instance.take();
        self.elaborate_model(idx, decl);
        self.current_instance = saved_instance;
        self.planar = saved_planar;
        self.models[idx].in_progress = false;
        self.model_items.insert((module, item, key), Lazy::Done(idx));
        Ok(idx)
    }

    fn elaborate_model(&mut self, m: usize, decl: &'a ast::ModelDecl) {
        let module = self.models[m].module;
        let mut cx = Cx::model(module, m);
        cx.env = self.models[m].args.clone();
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
                        let d =
                            Decl { stmt: s, name: name.name.clone(), name_span: name.span, env: cx.env.clone(), module, instance: None };
                        self.models[m].params.push(Slot { decl: d, state: Lazy::Todo });
                    }
                }
                StmtKind::Const { .. } => self.declare_const(m, s, &cx),
                _ => {}
            }
        }
        self.collect(m, &decl.body.stmts, &cx, Level::Top);
        self.check_instance_arguments(m);
        for i in 0..self.models[m].params.len() {
            let _ = self.param(m, i);
        }
        for i in 0..self.models[m].consts.len() {
            let _ = self.model_const(m, i);
        }
        if let Some((key, value)) = gravity_expr {
            if let Ok(v) = self.eval(value, &cx) {
                if let Ok(g) = self.expect_vec3(v, Dim::ACCELERATION, value.span, Some(key.span)) {
                    if self.expect_static(&g, value.span, "gravity").is_ok() {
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
        for i in 0..self.models[m].inputs.len() {
            let _ = self.input(m, i);
        }
        for i in 0..self.models[m].runways.len() {
            let _ = self.runway(m, i);
        }
        for i in 0..self.models[m].contacts.len() {
            let _ = self.contact(m, i);
        }
        for i in 0..self.models[m].states.len() {
            let _ = self.state(m, i);
        }
        for i in 0..self.models[m].couplers.len() {
            let _ = self.coupler(m, i);
        }
        for i in 0..self.models[m].aeros.len() {
            let _ = self.aero(m, i);
        }
        for i in 0..self.models[m].airframes.len() {
            let _ = self.airframe(m, i);
        }
        // Every group names outputs that exist (checked once, used or not).
        for g in 0..self.models[m].groups.len() {
            let _ = self.group_outputs(m, g, 0);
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
                    .hint(if st.space == Space::Planar {
                        "write `gravity = [0, -g0]` (with `use std::constants::g0`), or `gravity = [0, 0] m/s^2` for free flight"
                    } else {
                        "write `gravity = [0, 0, -g0]` (with `use std::constants::g0`), or `gravity = [0, 0, 0] m/s^2` for free flight"
                    }),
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
        let defaults: Vec<Option<NodeId>> =
            st.params.iter().map(|p| if let Lazy::Done((_, d)) = p.state { Some(d) } else { None }).collect();
        let mut used = vec![false; defaults.len()];
        let mut frontier = self.parameter_roots(m);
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
        // A model with compile-time arguments may use a parameter only in the branches of an
        // `if` that another variant keeps: the text of its conditional statements counts.
        let decl = self.models[m].decl;
        let mut conditional = Vec::new();
        if !decl.params.is_empty() {
            fn collect(stmts: &[ast::Stmt], out: &mut Vec<crate::source::Span>) {
                for s in stmts {
                    match &s.kind {
                        StmtKind::If { .. } => out.push(s.span),
                        StmtKind::For { body, .. } => collect(&body.stmts, out),
                        _ => {}
                    }
                }
            }
            collect(&decl.body.stmts, &mut conditional);
        }
        let word = |text: &str, w: &str| {
            text.match_indices(w).any(|(k, _)| {
                let before = text[..k].chars().next_back().is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
                let after = text[k + w.len()..].chars().next().is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
                before && after
            })
        };
        for (i, u) in used.iter().enumerate() {
            if !u && defaults[i].is_some() {
                let p = &self.models[m].params[i].decl;
                let (pn, ps) = (p.name.clone(), p.name_span);
                if conditional.iter().any(|sp| word(self.sources.snippet(*sp), &pn)) {
                    continue;
                }
                self.diags.push(
                    Diagnostic::warning(Code::UnusedParameter, format!("parameter `{pn}` is never used in model `{name}`"))
                        .at(ps, "declared here")
                        .hint("remove it, or use it in the model"),
                );
            }
        }
    }

    /// The nodes of model `m`'s elaborated elements whose cones hold the parameters they use.
    fn parameter_roots(&self, m: usize) -> Vec<NodeId> {
        let st = &self.models[m];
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
                    roots.extend(v.0.nodes());
                }
                roots.extend(j.velocity.iter().flat_map(|v| v.0));
                // Cylindrical and planar start slides and their rates.
                roots.extend([&j.slide, &j.slide_rate].into_iter().flatten().flat_map(|s| s.0.iter().copied()));
                roots.extend(j.driven.map(|d| d.0));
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
                roots.extend(s.law);
            }
        }
        for o in &st.outputs {
            if let Lazy::Done(o) = &o.state {
                roots.extend(&o.components);
            }
        }
        for i in &st.inputs {
            if let Lazy::Done(i) = &i.state {
                roots.push(i.value);
                match &i.target {
                    hir::InputTarget::Joint(_) | hir::InputTarget::Motion(_) | hir::InputTarget::Elevation(_) => {}
                    hir::InputTarget::Force { point, direction: d, .. } | hir::InputTarget::Torque { point, axis: d, .. } => {
                        roots.extend(point.offset);
                        roots.extend(d);
                    }
                }
            }
        }
        if let Some((g, _)) = &st.gravity {
            roots.extend(g);
        }
        for r in &st.runways {
            if let Lazy::Done(r) = &r.state {
                roots.extend(r.features.iter().flat_map(|f| [f.start, f.length, f.height]));
                roots.push(r.cross_slope);
                if let hir::GroundSpeed::Constant(v) = r.speed {
                    roots.push(v);
                }
            }
        }
        for c in &st.contacts {
            if let Lazy::Done(c) = &c.state {
                roots.push(c.radius);
                roots.extend(c.law);
                roots.extend(c.friction);
                roots.extend(c.side_friction);
                roots.extend([c.rolling_resistance, c.low_speed]);
                roots.extend(c.wheel.offset);
            }
        }
        for z in &st.states {
            if let Lazy::Done(z) = &z.state {
                roots.extend([z.initial, z.derivative]);
                roots.extend([z.min, z.max, z.rate_limit].into_iter().flatten());
            }
        }
        for c in &st.couplers {
            if let Lazy::Done(c) = &c.state {
                roots.push(c.ratio);
            }
        }
        for a in &st.aeros {
            if let Lazy::Done(a) = &a.state {
                roots.extend(a.wind);
                roots.push(a.shear);
                roots.extend(a.reference_height);
            }
        }
        for a in &st.airframes {
            if let Lazy::Done(a) = &a.state {
                roots.extend([a.area, a.chord, a.density, a.cl, a.cd, a.cm]);
                roots.extend(a.wind);
                roots.extend(a.at.offset);
            }
        }
        roots
    }

    /// Registers a model-level name; reports a duplicate (E0202).
    pub(super) fn declare(&mut self, m: usize, name: &str, span: Span, what: MName) -> bool {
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
        self.diagnose(
            Diagnostic::warning(Code::ShadowsBuiltin, format!("`{name}` hides {what}"))
                .at(span, "declared here")
                .hint(format!("rename it (e.g. `{name}_1`) so that {what} stays usable")),
        );
    }

    /// The full name of a declaration: with its index (`link[2]`) and its instance's prefix.
    pub(super) fn decl_name(&mut self, m: usize, name: &ast::DeclName, cx: &Cx) -> R<String> {
        let base = format!("{}{}", self.prefix(m, cx.instance), name.ident.name);
        match &name.index {
            None => Ok(base),
            Some(e) => {
                let i = self.const_index(e, cx)?;
                let st = &mut self.models[m];
                st.indexed.insert(base.clone());
                let r = st.index_ranges.entry(base.clone()).or_insert((i, i));
                r.0 = r.0.min(i);
                r.1 = r.1.max(i);
                Ok(format!("{base}[{i}]"))
            }
        }
    }

    /// The name of a point in its body: with its index, without the instance's prefix (a
    /// point belongs to its body, `main_l.axle.hub`).
    pub(super) fn point_name(&mut self, m: usize, name: &ast::DeclName, cx: &Cx) -> R<String> {
        let full = self.decl_name(m, name, cx)?;
        Ok(full.strip_prefix(self.prefix(m, cx.instance)).map(str::to_string).unwrap_or(full))
    }

    /// Where a declaration's text is evaluated: its module, loop variables and instance.
    pub(super) fn cx_decl(&self, m: usize, decl: &Decl) -> Cx {
        Cx { module: decl.module, model: Some(m), measure_model: None, env: decl.env.clone(), instance: decl.instance }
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
            MName::Runway(i) => Value::Entity(Entity::Runway(i)),
            MName::Contact(i) => Value::Entity(Entity::Contact(i)),
            MName::State(i) => return self.state_value(m, i).map(Some),
            MName::Instance(i) => Value::Entity(Entity::Instance(i)),
            MName::Group(_) => {
                return Err(self.error(
                    Diagnostic::error(Code::WrongKind, format!("group `{name}` is not a value"))
                        .at(span, "a group of outputs")
                        .hint("a group names outputs for `record { … }` lists and report `signals`"),
                ))
            }
            MName::Coupler(i) => Value::Entity(Entity::Coupler(i)),
            MName::Aero(i) => Value::Entity(Entity::Aero(i)),
            MName::Airframe(i) => Value::Entity(Entity::Airframe(i)),
            MName::Input(_) => {
                return Err(self.error(
                    Diagnostic::error(Code::WrongKind, format!("input `{name}` is not a value"))
                        .at(span, "an input is a load of the model")
                        .hint("give its value with `value = …` in the input's block; use a `param` for a number used in several places"),
                ))
            }
        }))
    }

    pub(super) fn cycle(&mut self, name: &str, span: Span) -> Reported {
        self.error(
            Diagnostic::error(Code::CyclicDefinition, format!("`{name}` depends on itself"))
                .at(span, "its definition refers back to it")
                .hint("break the cycle: give one of the definitions a value of its own"),
        )
    }

    /// Evaluates slot `i` of a model's list on first use, remembering the result; a slot
    /// reached again while it is being evaluated is a cycle (E0212).
    pub(super) fn lazily<T: Clone>(
        &mut self,
        m: usize,
        i: usize,
        list: for<'s> fn(&'s mut ModelState<'a>) -> &'s mut Vec<Slot<'a, T>>,
        compute: impl FnOnce(&mut Self, &Decl<'a>) -> R<T>,
    ) -> R<T> {
        let slot = &list(&mut self.models[m])[i];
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
        list(&mut self.models[m])[i].state = Lazy::Busy;
        // Diagnostics of an element of a component instance name the instance.
        let saved = std::mem::replace(&mut self.current_instance, decl.instance.map(|k| (m, k)));
        let r = compute(self, &decl);
        self.current_instance = saved;
        list(&mut self.models[m])[i].state = match &r {
            Ok(x) => Lazy::Done(x.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    /// Dimension and default of parameter `i`.
    pub fn param(&mut self, m: usize, i: usize) -> R<(Dim, NodeId)> {
        self.lazily(m, i, |st| &mut st.params, |el, decl| el.param_inner(m, decl))
    }

    fn param_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<(Dim, NodeId)> {
        let stmt = decl.stmt;
        let StmtKind::Param { value, ty, name } = &stmt.kind else { unreachable!() };
        let literal = match &value.kind {
            ast::ExprKind::Unary { op: ast::UnOp::Neg, operand } => &operand.kind,
            k => k,
        };
        if let (ast::ExprKind::Number { value: v, unit: None }, None) = (literal, ty) {
            if *v == 0.0 {
                self.diagnose(
                    Diagnostic::warning(Code::UnitlessZero, format!("parameter `{}` is a bare 0, so it is dimensionless", name.name))
                        .at(value.span, "no unit")
                        .hint(format!("write `param {} = 0 m` (or the unit it should have) to give it a dimension", name.name)),
                );
            }
        }
        let cx = self.cx_decl(m, decl);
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
    }

    fn model_const(&mut self, m: usize, i: usize) -> R<Value> {
        self.lazily(m, i, |st| &mut st.consts, |el, decl| el.model_const_inner(m, decl))
    }

    fn model_const_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<Value> {
        let StmtKind::Const { value, ty, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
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
    }
}
