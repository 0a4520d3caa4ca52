//! The elaborator: scopes, name resolution and evaluation of expressions to [`Value`]s.
//!
//! Constants and model elements are evaluated lazily, on first use, so declarations may come
//! in any order; a definition reached again while it is being evaluated is a cycle (E0212).

use super::hir::{self, BodyRef};
use super::model::ModelState;
use super::units::{self, Dim};
use super::value::{Callable, Entity, Value};
use super::Module;
use crate::diag::{did_you_mean, Code, Diagnostic, Diagnostics};
use crate::eqn::{Dag, Var};
use crate::source::{SourceMap, Span};
use crate::syntax::ast::{self, Ident};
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
    Component(usize),
    Analysis(usize),
    Airfoil(usize),
    Rotor(usize),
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
    /// Local names: loop variables, function parameters, a component's parameters.
    pub env: Vec<(String, Value)>,
    /// Inside a component instance (an index into the model's `instances`), whose prefix
    /// (`main_l.`, `gear[1].wheel.`) makes a name `x` the model element `main_l.x`.
    pub instance: Option<usize>,
}

impl Cx {
    pub fn file(module: usize) -> Cx {
        Cx { module, model: None, measure_model: None, env: Vec::new(), instance: None }
    }

    /// The top level of model `model` (defined in `module`).
    pub fn model(module: usize, model: usize) -> Cx {
        Cx { module, model: Some(model), measure_model: None, env: Vec::new(), instance: None }
    }
}

pub struct Elaborator<'a> {
    pub modules: &'a [Module],
    pub sources: &'a SourceMap,
    pub dag: Dag,
    pub diags: Diagnostics,
    pub scopes: Vec<ModScope>,
    consts: HashMap<(usize, usize), Lazy<Value>>,
    pub(super) call_stack: Vec<(usize, usize)>,
    pub models: Vec<ModelState<'a>>,
    /// The elaborated model of each (module, item, compile-time arguments): one per variant.
    pub model_items: HashMap<(usize, usize, String), Lazy<usize>>,
    /// The component instance whose elements are being elaborated: (model, instance).
    pub(super) current_instance: Option<(usize, usize)>,
    /// Components being expanded (module, item), innermost last: one seen again is recursion.
    pub(super) component_stack: Vec<(usize, usize)>,
    pub analyses: Vec<hir::Analysis>,
    /// Elaborated `rotor` items, and the index of each (module, item) in it (`None`: failed).
    pub rotors: Vec<hir::Rotor>,
    pub(super) rotor_items: HashMap<(usize, usize), Option<usize>>,
    /// Elaborated `airfoil` items (`None`: failed).
    pub(super) airfoil_items: HashMap<(usize, usize), Option<crate::aero::Polar>>,
    pub performances: Vec<hir::Performance>,
    /// Set while a planar model is elaborated: 2-vectors then get z = 0.
    pub planar: bool,
    /// The size limits in force, and what this compilation has used of them.
    pub limits: crate::limits::Limits,
    pub(super) evaluation_steps: u64,
    pub(super) loop_expansion: u64,
    /// Set once a limit is passed: the evaluation stops everywhere, with one diagnostic.
    pub(super) over_limit: bool,
    /// Candidate names compared for "did you mean" so far.
    suggestion_work: u64,
    /// Files read during elaboration (bulk-data decks) whose text diagnostics show: they get
    /// the ids after the source map's, and join it when elaboration ends.
    pub new_sources: Vec<(String, crate::source::Origin, String)>,
    /// Meshes written in the language (`mesh { … }`), by the id of the record standing for each.
    pub(super) lang_meshes: Vec<super::mesh_lang::LangMesh>,
}

/// Errors after which unknown names get no "did you mean" suggestion.
const SUGGESTED_ERRORS: usize = 20;
/// Candidate names compared, over all suggestions of one compilation (about 0.1 s of work).
const SUGGESTION_WORK: u64 = 200_000;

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
            current_instance: None,
            component_stack: Vec::new(),
            analyses: Vec::new(),
            rotors: Vec::new(),
            rotor_items: HashMap::new(),
            airfoil_items: HashMap::new(),
            performances: Vec::new(),
            planar: false,
            limits: crate::limits::get(),
            evaluation_steps: 0,
            loop_expansion: 0,
            over_limit: false,
            suggestion_work: 0,
            new_sources: Vec::new(),
            lang_meshes: Vec::new(),
        };
        for m in 0..modules.len() {
            let s = el.build_scope(m);
            el.scopes.push(s);
        }
        el
    }

    /// The id a file read during elaboration gets (the same for the same origin).
    pub fn register_source(&mut self, name: String, origin: crate::source::Origin, text: String) -> crate::source::FileId {
        if let Some(id) = self.sources.find(&origin) {
            return id;
        }
        let base = self.sources.len();
        if let Some(k) = self.new_sources.iter().position(|(_, o, _)| *o == origin) {
            return crate::source::FileId((base + k) as u32);
        }
        self.new_sources.push((name, origin, text));
        crate::source::FileId((base + self.new_sources.len() - 1) as u32)
    }

    pub fn error(&mut self, d: Diagnostic) -> Reported {
        self.diagnose(d);
        Reported
    }

    /// Adds a diagnostic; inside a component instance, with a label at each instantiation
    /// that led there (innermost first), so that an error in a component's text says which
    /// of its uses it is about.
    pub fn diagnose(&mut self, mut d: Diagnostic) {
        let mut at = self.current_instance;
        while let Some((m, k)) = at {
            let inst = &self.models[m].instances[k];
            d = d.also(inst.span, format!("in `{}`, an instance of component `{}`", inst.name, inst.component));
            at = inst.parent.map(|p| (m, p));
        }
        self.diags.push(d);
    }

    /// The name prefix of the elements of `instance` in model `m` (empty for the model itself).
    pub fn prefix(&self, m: usize, instance: Option<usize>) -> &str {
        instance.map_or("", |k| self.models[m].instances[k].prefix.as_str())
    }

    /// Reports that the limit `name` (of value `value`) is passed at `span`, once per
    /// compilation; the elaboration then stops (every later evaluation fails quietly).
    pub fn over_limit(&mut self, name: &str, value: u64, message: String, span: Span, label: &str) -> Reported {
        if !self.over_limit {
            self.over_limit = true;
            let (note, hint) = crate::limits::advice(name, value);
            self.diagnose(Diagnostic::error(Code::SizeLimit, message).at(span, label).note(note).hint(hint));
        }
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
                ast::Item::Component(c) => (&c.name, ItemRef::Component(i)),
                ast::Item::Analysis(a) => (&a.name, ItemRef::Analysis(i)),
                ast::Item::Airfoil(a) => (&a.name, ItemRef::Airfoil(i)),
                ast::Item::Rotor(r) => (&r.name, ItemRef::Rotor(i)),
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
                self.diagnose(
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
                ast::Item::Rotor(_) => {
                    let _ = self.rotor_index(0, i);
                }
                ast::Item::Airfoil(_) => {
                    let _ = self.airfoil(0, i);
                }
                _ => {}
            }
        }
        // Sweeps last: they run the analyses declared anywhere in the file.
        for sweeps in [false, true] {
            for (i, item) in root.ast.items.iter().enumerate() {
                if let ast::Item::Analysis(a) = item {
                    if (a.kind.name == "sweep") == sweeps {
                        self.elaborate_analysis(0, i, a);
                    }
                }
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
        let rotors = std::mem::take(&mut self.rotors);
        let performances = std::mem::take(&mut self.performances);
        let program = hir::Program { dag: self.dag, models, analyses: self.analyses, rotors, performances };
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
        let r = self.eval(&c.value, &Cx::file(module)).and_then(|v| self.check_annotation(v, c.ty.as_ref(), c.value.span)).and_then(|v| {
            if self.dag.depends_on(&v.nodes(), |_| true) {
                return Err(self.error(
                    Diagnostic::error(Code::NotConstant, "a `const` must be known when the model is compiled")
                        .at(c.value.span, "depends on time")
                        .hint("use `t` in outputs only"),
                ));
            }
            Ok(v)
        });
        self.consts.insert(
            (module, item),
            match &r {
                Ok(v) => Lazy::Done(v.clone()),
                Err(_) => Lazy::Failed,
            },
        );
        r
    }

    pub(super) fn module_item(&mut self, module: usize, name: &str) -> R<Option<Value>> {
        let Some((r, _)) = self.scopes[module].items.get(name).copied() else { return Ok(None) };
        Ok(Some(match r {
            ItemRef::Const(i) => self.const_value(module, i)?,
            ItemRef::Fn(i) => Value::Func(Callable::User { module, item: i }),
            ItemRef::Model(_) | ItemRef::Component(_) | ItemRef::Analysis(_) | ItemRef::Airfoil(_) | ItemRef::Rotor(_) => return Ok(None),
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
        self.find_item(module, path, |r| if let ItemRef::Model(i) = r { Some(i) } else { None })
    }

    /// Rotor items visible from a module, for `performance … on ROTOR`.
    pub fn find_rotor(&self, module: usize, path: &[Ident]) -> Option<(usize, usize)> {
        self.find_item(module, path, |r| if let ItemRef::Rotor(i) = r { Some(i) } else { None })
    }

    /// Airfoil items visible from a module, for a rotor's `airfoils = […]`.
    pub fn find_airfoil(&self, module: usize, path: &[Ident]) -> Option<(usize, usize)> {
        self.find_item(module, path, |r| if let ItemRef::Airfoil(i) = r { Some(i) } else { None })
    }

    /// Component items visible from a module, for `instance NAME = COMPONENT(…)`.
    pub fn find_component(&self, module: usize, path: &[Ident]) -> Option<(usize, usize)> {
        self.find_item(module, path, |r| if let ItemRef::Component(i) = r { Some(i) } else { None })
    }

    /// The item `path` names from `module` (its own, imported, glob-imported, or `alias::Name`)
    /// if `want` accepts its kind: (module, item).
    fn find_item(&self, module: usize, path: &[Ident], want: impl Fn(ItemRef) -> Option<usize>) -> Option<(usize, usize)> {
        if path.len() == 2 {
            // `alias::Model` through `use "./file.mbd" as alias` or `use std::m`.
            return match self.scopes[module].imports.get(&path[0].name) {
                Some(Import::Module(m)) => self.scopes[*m].items.get(&path[1].name).and_then(|(r, _)| want(*r)).map(|i| (*m, i)),
                _ => None,
            };
        }
        if path.len() != 1 {
            return None;
        }
        let name = path[0].name.as_str();
        let find = |m: usize| self.scopes[m].items.get(name).and_then(|(r, _)| want(*r)).map(|i| (m, i));
        if let Some(r) = find(module) {
            return Some(r);
        }
        if let Some(Import::Item { module: m, name: n, .. }) = self.scopes[module].imports.get(name) {
            if let Some(i) = self.scopes[*m].items.get(n).and_then(|(r, _)| want(*r)) {
                return Some((*m, i));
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
    fn visible_names<'s>(&'s self, cx: &'s Cx) -> Vec<&'s str> {
        let mut v: Vec<&str> = cx.env.iter().map(|(n, _)| n.as_str()).collect();
        if let Some(m) = cx.model {
            // Inside an instance, its own elements without the prefix.
            let prefix = self.prefix(m, cx.instance);
            let own = self.models[m].names.keys().filter_map(move |n| n.strip_prefix(prefix));
            v.extend(own.filter(|n| !n.contains('.')));
            if let Some(k) = cx.instance {
                v.extend(self.models[m].instances[k].args.iter().map(|a| a.param.name.name.as_str()));
            }
        }
        let s = &self.scopes[cx.module];
        v.extend(s.items.keys().map(String::as_str));
        v.extend(s.imports.keys().map(String::as_str));
        for g in &s.globs {
            v.extend(self.scopes[*g].items.keys().map(String::as_str));
        }
        v.extend(BUILTIN_VALUES.iter().copied());
        v.extend(super::model::BUILTIN_FUNCTIONS.iter().copied());
        v
    }

    fn lookup(&mut self, id: &Ident, cx: &Cx) -> R<Value> {
        let name = id.name.as_str();
        if let Some((_, v)) = cx.env.iter().rev().find(|(n, _)| n == name) {
            return Ok(v.clone());
        }
        if let Some(v) = self.instance_parameter(name, cx) {
            return v;
        }
        if let Some(m) = cx.model {
            // Inside a component instance only its own elements are visible (and the ground):
            // the parent's reach it through the component's parameters.
            let found = match cx.instance {
                None => self.model_lookup(m, name, id.span)?,
                Some(_) => {
                    let full = format!("{}{name}", self.prefix(m, cx.instance));
                    self.model_lookup(m, &full, id.span)?
                }
            };
            if let Some(v) = found {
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
        // Suggestions cost a pass over every visible name: a text with thousands of unknown
        // names gets them for the first errors only, so checking it stays linear.
        let suggestion = if self.diags.error_count() < SUGGESTED_ERRORS && self.suggestion_work < SUGGESTION_WORK {
            let names = self.visible_names(cx);
            let work = names.len() as u64;
            let s = did_you_mean(name, names).map(str::to_string);
            self.suggestion_work += work;
            s
        } else {
            None
        };
        let mut d = Diagnostic::error(Code::UnknownName, format!("unknown name `{name}`")).at(id.span, "not found in this scope");
        if let Some(s) = suggestion {
            d = d.hint(format!("did you mean `{s}`?"));
        } else if units::lookup(name).is_some() {
            d = d.hint(format!("`{name}` is a unit: write it right after a number, e.g. `1 {name}`"));
        } else if name == "force" || name == "length" {
            d = d.hint(format!("a spring-damper's {name} is the field `NAME.{name}` (for a joint spring: `JOINT.spring.{name}`)"));
        } else if name == "g" {
            d = d.hint("standard gravity is `g0` in `std::constants` (add `use std::constants::g0`)");
        }
        Err(self.error(d))
    }

    /// In an output, another output stands for its value (in SI, whatever its `as` unit).
    pub(super) fn output_as_value(&mut self, v: Value, cx: &Cx) -> R<Value> {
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

    pub(super) fn path(&mut self, segs: &[Ident], cx: &Cx) -> R<Value> {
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
            self.diags.pop_if(|last| last.code == Code::UnknownName && last.primary_span() == Some(first.span));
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
