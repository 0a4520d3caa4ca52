//! Components, model variants and conditional structure.
//!
//! A `component NAME(params) { … }` is expanded where it is instantiated
//! (`instance main_l = Gear(k = …)`): its elements join the model under the prefix `main_l.`,
//! with the component's parameters bound to the arguments' values and its text read in the
//! component's own module. The result is exactly the model written out by hand with those
//! names: nothing of a component survives elaboration but the names.
//!
//! A `model NAME(args) { … }` is elaborated once per distinct set of argument values
//! (`simulate s on NAME(modes = 2)`), and `if CONDITION { … }` statements keep their
//! statements only when the compile-time condition holds.

use super::eval::Lazy;
use super::eval::{CallArg, Cx, Elaborator, Reported, R};
use super::model::{Instance, InstanceArg, MName};
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::source::Span;
use crate::syntax::ast::{self, ElementAnn, Ident, Stmt, StmtKind};

/// A model's compile-time arguments as an analysis chose them.
pub struct ModelArguments {
    /// Each argument's name and value (the model's constants).
    pub env: Vec<(String, Value)>,
    /// Text equal for equal argument values: the variant's identity.
    pub key: String,
    /// `Aircraft`, or `Aircraft(modes = 2)` when the values are not the defaults.
    pub display: String,
}

/// Where `collect` reads statements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// The top level of a model (its parameters and constants are registered before).
    Top,
    /// The top level of a component (its constants registered before; no `param`).
    Component,
    /// Inside a `for` loop or an `if` statement.
    Nested,
}

impl<'a> Elaborator<'a> {
    /// `instance NAME = Component(args)` in model `m`: declares the instance, matches its
    /// arguments to the component's parameters (their values are read on first use) and
    /// collects the component's elements under its prefix.
    pub(super) fn instantiate(&mut self, m: usize, s: &'a Stmt, cx: &Cx) {
        let StmtKind::Instance { name, component, args, args_span } = &s.kind else { return };
        let Ok(full) = self.decl_name(m, name, cx) else { return };
        let Some((cm, ci)) = self.find_component(cx.module, component) else {
            self.unknown_component(component, cx.module);
            return;
        };
        let modules = self.modules;
        let ast::Item::Component(c) = &modules[cm].ast.items[ci] else { unreachable!() };
        if self.component_stack.contains(&(cm, ci)) {
            self.error(
                Diagnostic::error(Code::CyclicDefinition, format!("component `{}` contains itself", c.name.name))
                    .at(name.span, "instantiated inside its own definition")
                    .also(c.name.span, "component defined here")
                    .hint("a component may contain instances of other components, never (through them) of itself"),
            );
            return;
        }
        let Ok(bound) = self.match_arguments(&c.params, args, &format!("component `{}`", c.name.name), *args_span, cx) else { return };
        let k = self.models[m].instances.len();
        if !self.declare_instance(m, &full, name.span, k) {
            return;
        }
        let cost = c.body.stmts.len().max(1) as u64;
        if self.over_limit || self.loop_expansion.saturating_add(cost) > self.limits.loop_expansion {
            let limit = self.limits.loop_expansion;
            self.over_limit(
                "loop_expansion",
                limit,
                format!("the loops and component instances of this compilation expand to more than {limit} statements"),
                name.span,
                "this instance passes the limit",
            );
            return;
        }
        self.loop_expansion += cost;
        self.models[m].instances.push(Instance {
            name: full.clone(),
            prefix: format!("{full}."),
            component: c.name.name.clone(),
            span: name.span,
            parent: cx.instance,
            module: cm,
            args: bound,
        });
        let icx = Cx { module: cm, model: Some(m), measure_model: None, env: Vec::new(), instance: Some(k) };
        let saved = self.current_instance.replace((m, k));
        self.component_stack.push((cm, ci));
        for st in &c.body.stmts {
            if let StmtKind::Const { .. } = st.kind {
                self.declare_const(m, st, &icx);
            }
        }
        self.collect(m, &c.body.stmts, &icx, Level::Component);
        self.component_stack.pop();
        self.current_instance = saved;
    }

    /// Matches the arguments of an instance to the component's parameters, by name or
    /// position (E0209 for a missing, unknown or extra argument); nothing is evaluated yet.
    fn match_arguments(
        &mut self,
        params: &'a [ast::FnParam],
        args: &'a [ast::Arg],
        what: &str,
        span: Span,
        cx: &Cx,
    ) -> R<Vec<InstanceArg<'a>>> {
        let mut used = vec![false; args.len()];
        let mut out = Vec::new();
        let mut failed = false;
        for (k, p) in params.iter().enumerate() {
            let by_name = args.iter().position(|a| a.name.as_ref().is_some_and(|n| n.name == p.name.name));
            let by_position = args.iter().enumerate().filter(|(_, a)| a.name.is_none()).nth(k).map(|(i, _)| i);
            let given = by_name.or(by_position);
            if let Some(i) = given {
                used[i] = true;
            } else if p.default.is_none() {
                self.error(
                    Diagnostic::error(Code::BadArguments, format!("missing argument `{}` of {what}", p.name.name))
                        .at(span, "in these arguments")
                        .also(p.name.span, "parameter declared here without a default")
                        .hint(format!("give it: `{} = …`", p.name.name)),
                );
                failed = true;
                continue;
            }
            out.push(InstanceArg { param: p, given: given.map(|i| (&args[i].value, cx.clone())), state: Lazy::Todo });
        }
        let names: Vec<&str> = params.iter().map(|p| p.name.name.as_str()).collect();
        for (a, _) in args.iter().zip(&used).filter(|(_, u)| !**u) {
            failed = true;
            let d = match &a.name {
                Some(n) => Diagnostic::error(Code::BadArguments, format!("{what} has no parameter `{}`", n.name))
                    .at(n.span, "unknown parameter")
                    .note(format!("parameters: {}", names.join(", ")))
                    .maybe_hint(did_you_mean(&n.name, names.iter().copied()).map(|s| format!("did you mean `{s}`?"))),
                None => Diagnostic::error(Code::BadArguments, format!("too many arguments for {what}"))
                    .at(a.span, "extra argument")
                    .note(format!("parameters: {}", names.join(", "))),
            };
            self.error(d);
        }
        if failed {
            Err(Reported)
        } else {
            Ok(out)
        }
    }

    /// The value of parameter `i` of instance `k` (read on first use, checked against the
    /// parameter's annotation; a parameter whose argument needs itself is E0212).
    pub(super) fn instance_arg(&mut self, m: usize, k: usize, i: usize) -> R<Value> {
        let arg = &self.models[m].instances[k].args[i];
        match &arg.state {
            Lazy::Done(v) => return Ok(v.clone()),
            Lazy::Failed => return Err(Reported),
            Lazy::Busy => {
                let (n, sp) = (arg.param.name.name.clone(), arg.param.name.span);
                return Err(self.cycle(&n, sp));
            }
            Lazy::Todo => {}
        }
        let (param, given) = (arg.param, arg.given.clone());
        self.models[m].instances[k].args[i].state = Lazy::Busy;
        let inst = &self.models[m].instances[k];
        let what = format!("component `{}`", inst.component);
        let r = match given {
            Some((e, pcx)) => {
                // Read where the instance is written: its diagnostics belong to the parent.
                // An argument may be a quantity of the motion (`input = rate(shaft)` of a
                // controller): where the component uses it, the checks of that place apply
                // (a geometry or a mass must be static, a joint load may read only joint
                // states, …), as if the expression were written there.
                let saved = std::mem::replace(&mut self.current_instance, pcx.instance.map(|p| (m, p)));
                let acx = Cx { measure_model: Some(m), ..pcx.clone() };
                let v = self.eval(e, &acx).and_then(|v| self.check_parameter(v, param, e.span, &what));
                self.current_instance = saved;
                v
            }
            None => {
                let d = param.default.as_ref().expect("matched: a parameter without an argument has a default");
                let dcx = Cx { module: inst.module, model: Some(m), measure_model: None, env: Vec::new(), instance: Some(k) };
                let saved = self.current_instance.replace((m, k));
                let v = self.eval(d, &dcx).and_then(|v| self.check_parameter(v, param, d.span, &what));
                self.current_instance = saved;
                v
            }
        };
        self.models[m].instances[k].args[i].state = match &r {
            Ok(v) => Lazy::Done(v.clone()),
            Err(_) => Lazy::Failed,
        };
        r
    }

    /// A parameter of the instance `cx` is in, by name.
    pub(super) fn instance_parameter(&mut self, name: &str, cx: &Cx) -> Option<R<Value>> {
        let (m, k) = (cx.model?, cx.instance?);
        let i = self.models[m].instances[k].args.iter().position(|a| a.param.name.name == name)?;
        Some(self.instance_arg(m, k, i))
    }

    /// Reads every argument of every instance of model `m` (an argument no element uses is
    /// still checked).
    pub(super) fn check_instance_arguments(&mut self, m: usize) {
        for k in 0..self.models[m].instances.len() {
            for i in 0..self.models[m].instances[k].args.len() {
                let _ = self.instance_arg(m, k, i);
            }
        }
    }

    /// E0202 for an element of a component named like one of the component's parameters
    /// (the parameter would hide it).
    pub(super) fn shadows_parameter(&mut self, m: usize, name: &Ident, cx: &Cx) -> bool {
        let Some(k) = cx.instance else { return false };
        let inst = &self.models[m].instances[k];
        let Some(p) = inst.args.iter().find(|a| a.param.name.name == name.name).map(|a| a.param.name.span) else { return false };
        let comp = inst.component.clone();
        self.error(
            Diagnostic::error(Code::DuplicateName, format!("`{}` is a parameter of component `{comp}`", name.name))
                .at(name.span, "declared again here")
                .also(p, "the parameter")
                .hint("rename the element or the parameter"),
        );
        true
    }

    /// Registers an instance's name (E0202 when it is taken).
    fn declare_instance(&mut self, m: usize, full: &str, span: Span, k: usize) -> bool {
        if let Some((_, first)) = self.models[m].names.get(full) {
            let first = *first;
            self.error(
                Diagnostic::error(Code::DuplicateName, format!("`{full}` is declared twice in model `{}`", self.models[m].decl.name.name))
                    .at(span, "declared again here")
                    .also(first, "first declared here")
                    .hint("every instance, body, joint, spring-damper and output of a model needs its own name"),
            );
            return false;
        }
        self.models[m].names.insert(full.to_string(), (MName::Instance(k), span));
        true
    }

    fn unknown_component(&mut self, path: &[Ident], module: usize) {
        let written: Vec<&str> = path.iter().map(|i| i.name.as_str()).collect();
        let written = written.join("::");
        let span = path[0].span.to(path[path.len() - 1].span);
        let mut d = Diagnostic::error(Code::UnknownName, format!("no component named `{written}`")).at(span, "unknown component");
        if self.find_model(module, path).is_some() {
            d = d.note(format!("`{written}` is a model; only a `component` can be instantiated"));
        } else {
            let names = self.visible_components(module);
            d = d.maybe_hint(
                did_you_mean(&written, names.iter().map(|s| s.as_str()))
                    .map(|s| format!("did you mean `{s}`?"))
                    .or_else(|| (!names.is_empty()).then(|| format!("components visible here: {}", names.join(", ")))),
            );
        }
        self.error(d);
    }

    /// Components declared in or imported by a module.
    fn visible_components(&self, module: usize) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        let s = &self.scopes[module];
        let span = Span::new(crate::source::FileId(0), 0, 0);
        let mut consider = |m: usize, n: &str, shown: String| {
            if self.find_component(m, &[Ident { name: n.to_string(), span }]).is_some() {
                names.push(shown);
            }
        };
        for n in s.items.keys() {
            consider(module, n, n.clone());
        }
        for n in s.imports.keys() {
            consider(module, n, n.clone());
        }
        for g in &s.globs {
            for n in self.scopes[*g].items.keys() {
                consider(*g, n, n.clone());
            }
        }
        names.sort();
        names.dedup();
        names
    }

    /// Binds the parameters of a component or model to the arguments: by name or position,
    /// defaults (read in `module`, seeing the parameters before them) for those not given.
    /// Missing, unknown and ill-typed arguments are reported.
    pub(super) fn bind_parameters(
        &mut self,
        params: &'a [ast::FnParam],
        args: Vec<CallArg>,
        what: &str,
        span: Span,
        module: usize,
    ) -> R<Vec<(String, Value)>> {
        // (`Args` quotes the name it reports.)
        let bare = what.split('`').nth(1).unwrap_or(what).to_string();
        let mut args = super::eval::Args::new(args, bare, span);
        let mut env: Vec<(String, Value)> = Vec::new();
        let mut failed = false;
        for (k, p) in params.iter().enumerate() {
            let given = match args.take(&p.name.name, k) {
                Some(a) => Some((a.value, a.span)),
                None => match &p.default {
                    Some(d) => {
                        let dcx = Cx { module, model: None, measure_model: None, env: env.clone(), instance: None };
                        self.eval(d, &dcx).ok().map(|v| (v, d.span))
                    }
                    None => {
                        self.error(
                            Diagnostic::error(Code::BadArguments, format!("missing argument `{}` of {what}", p.name.name))
                                .at(span, "in these arguments")
                                .also(p.name.span, "parameter declared here without a default")
                                .hint(format!("give it: `{} = …`", p.name.name)),
                        );
                        None
                    }
                },
            };
            let Some((v, sp)) = given else {
                failed = true;
                continue;
            };
            match self.check_parameter(v, p, sp, what) {
                Ok(v) => env.push((p.name.name.clone(), v)),
                Err(_) => failed = true,
            }
        }
        let names: Vec<String> = params.iter().map(|p| p.name.name.clone()).collect();
        args.finish(self, &names)?;
        if failed {
            Err(Reported)
        } else {
            Ok(env)
        }
    }

    /// Checks an argument against its parameter's annotation: a dimension, or the kind of
    /// model element of a port (E0220).
    fn check_parameter(&mut self, v: Value, p: &ast::FnParam, span: Span, what: &str) -> R<Value> {
        let Some(ann) = p.ty.as_ref().and_then(|t| t.element) else {
            return self.check_annotation(v, p.ty.as_ref(), span);
        };
        let fits = match ann {
            ElementAnn::Body => matches!(v, Value::Entity(Entity::Body(_))),
            ElementAnn::Point => matches!(v, Value::Point(_)),
            ElementAnn::Joint => matches!(v, Value::Entity(Entity::Joint(_))),
            ElementAnn::Runway => matches!(v, Value::Entity(Entity::Runway(_))),
        };
        if fits {
            return Ok(v);
        }
        let hint = match (ann, &v) {
            (ElementAnn::Point, Value::Entity(Entity::Body(_))) => {
                "a point is written `BODY @ [x, y, z] m`, or `BODY.origin` for the body's origin".to_string()
            }
            (ElementAnn::Body, Value::Point(_)) => "pass the body itself; its points are written `BODY @ [x, y, z] m`".to_string(),
            _ => format!("pass a {} of the model", ann.word()),
        };
        let ty_span = p.ty.as_ref().map_or(p.name.span, |t| t.span);
        Err(self.error(
            Diagnostic::error(
                Code::PortMismatch,
                format!("`{}` of {what} connects to a {}, found {}", p.name.name, ann.word(), v.describe()),
            )
            .at(span, format!("{} given here", v.describe()))
            .also(ty_span, format!("a {} expected here", ann.word()))
            .hint(hint),
        ))
    }

    /// The compile-time arguments of a model (for an analysis `on NAME(args)`, or the
    /// defaults): their values, a key that tells variants apart, and the display name.
    pub(super) fn model_arguments(
        &mut self,
        decl: &'a ast::ModelDecl,
        module: usize,
        args: Option<&'a [ast::Arg]>,
        from: usize,
    ) -> R<ModelArguments> {
        if decl.params.is_empty() && args.is_none() {
            return Ok(ModelArguments { env: Vec::new(), key: String::new(), display: decl.name.name.clone() });
        }
        for p in &decl.params {
            if p.default.is_none() {
                return Err(self.error(
                    Diagnostic::error(
                        Code::BadArguments,
                        format!("argument `{}` of model `{}` has no default", p.name.name, decl.name.name),
                    )
                    .at(p.name.span, "no default")
                    .note("a model is checked and listed with its default arguments; analyses choose others")
                    .hint(format!("give it a default: `{} = …`", p.name.name)),
                ));
            }
        }
        let vals = self.evaluated_arguments(decl, args, from)?;
        let span = args.and_then(|a| a.first().map(|x| x.span.to(a[a.len() - 1].span))).unwrap_or(decl.name.span);
        self.bound_arguments(decl, module, vals, span, args.is_some())
    }

    /// The arguments written after a model's name (`Aircraft(modes = 2)`), evaluated, each
    /// named (a positional one by the model's argument in its place), with its text shown in
    /// the variant's name.
    pub(super) fn evaluated_arguments(
        &mut self,
        decl: &'a ast::ModelDecl,
        args: Option<&'a [ast::Arg]>,
        from: usize,
    ) -> R<Vec<(CallArg, String)>> {
        let cx = Cx::file(from);
        let mut vals = Vec::new();
        for (i, a) in args.unwrap_or(&[]).iter().enumerate() {
            let v = self.eval(&a.value, &cx)?;
            let name = a.name.clone().or_else(|| decl.params.get(i).map(|p| Ident { name: p.name.name.clone(), span: a.value.span }));
            vals.push((CallArg { name, value: v, span: a.value.span }, self.sources.snippet(a.value.span).to_string()));
        }
        Ok(vals)
    }

    /// A model's arguments bound from evaluated values (each with its text for the variant's
    /// name); `given`: arguments were written, so the defaults' key is compared.
    pub(super) fn bound_arguments(
        &mut self,
        decl: &'a ast::ModelDecl,
        module: usize,
        vals: Vec<(CallArg, String)>,
        span: Span,
        given: bool,
    ) -> R<ModelArguments> {
        let texts: Vec<(Option<String>, String)> = vals.iter().map(|(a, t)| (a.name.as_ref().map(|n| n.name.clone()), t.clone())).collect();
        let what = format!("model `{}`", decl.name.name);
        let env = self.bind_parameters(&decl.params, vals.into_iter().map(|(a, _)| a).collect(), &what, span, module)?;
        let mut key = String::new();
        let mut shown = Vec::new();
        for ((name, v), p) in env.iter().zip(&decl.params) {
            let text = self.argument_key(v, p.name.span)?;
            key.push_str(&format!("{name}={text};"));
            if let Some((_, t)) = texts.iter().find(|(n, _)| n.as_deref() == Some(name.as_str())) {
                shown.push(format!("{name} = {t}"));
            }
        }
        // (Without arguments the key is the defaults' own: no second evaluation.)
        let defaults = if given { self.model_arguments_default_key(decl, module)? } else { key.clone() };
        let display = if key == defaults { decl.name.name.clone() } else { format!("{}({})", decl.name.name, shown.join(", ")) };
        Ok(ModelArguments { env, key, display })
    }

    /// The variant key of a model's default arguments.
    fn model_arguments_default_key(&mut self, decl: &'a ast::ModelDecl, module: usize) -> R<String> {
        let what = format!("model `{}`", decl.name.name);
        let env = self.bind_parameters(&decl.params, Vec::new(), &what, decl.name.span, module)?;
        let mut key = String::new();
        for ((name, v), p) in env.iter().zip(&decl.params) {
            let text = self.argument_key(v, p.name.span)?;
            key.push_str(&format!("{name}={text};"));
        }
        Ok(key)
    }

    /// A model argument's value as text that two equal values share: numbers to the bit.
    /// Arguments must be known at compile time (E0305).
    fn argument_key(&mut self, v: &Value, span: Span) -> R<String> {
        let nodes = v.nodes();
        let consts = self.expect_constant(&nodes, span, "a model argument")?;
        let bits: Vec<String> = consts.iter().map(|x| format!("{:x}", x.to_bits())).collect();
        Ok(match v {
            Value::Str(s) => format!("{s:?}"),
            _ => format!("{}[{}]{}", v.describe(), bits.join(","), v.dim().unwrap_or(Dim::NONE).si_unit()),
        })
    }

    /// The condition of an `if` statement: a boolean known at compile time (E0305 otherwise).
    pub(super) fn static_condition(&mut self, cond: &ast::Expr, cx: &Cx) -> R<bool> {
        let v = self.eval(cond, cx)?;
        let Value::Bool(n) = v else {
            return Err(self.error(
                Diagnostic::error(Code::NotBoolean, format!("the condition is {}, not a boolean", v.describe()))
                    .at(cond.span, "expected a comparison such as `i == 0`"),
            ));
        };
        match self.dag.as_const(n) {
            Some(c) => Ok(c != 0.0),
            None => Err(self.error(
                Diagnostic::error(Code::NotConstant, "the condition of an `if` statement must be known when the model is compiled")
                    .at(cond.span, "depends on a parameter, on time or on the motion")
                    .hint("use constants, loop variables and component arguments here; for a value that changes write `if c { a } else { b }` as the value")),
            ),
        }
    }

    /// `INSTANCE.name`: an element (or parameter) of a component instance.
    pub(super) fn instance_field(&mut self, m: usize, k: usize, field: &Ident, cx: &Cx) -> R<Value> {
        if let Some(i) = self.models[m].instances[k].args.iter().position(|a| a.param.name.name == field.name) {
            return self.instance_arg(m, k, i);
        }
        let inst = &self.models[m].instances[k];
        let full = format!("{}{}", inst.prefix, field.name);
        if let Some(v) = self.model_lookup(m, &full, field.span)? {
            return self.output_as_value(v, cx);
        }
        let inst = &self.models[m].instances[k];
        let (iname, comp, prefix) = (inst.name.clone(), inst.component.clone(), inst.prefix.clone());
        let own: Vec<String> = self.models[m]
            .names
            .keys()
            .filter_map(|n| n.strip_prefix(prefix.as_str()))
            .filter(|n| !n.contains('.'))
            .map(str::to_string)
            .chain(self.models[m].instances[k].args.iter().map(|a| a.param.name.name.clone()))
            .collect();
        let indexed = self.models[m].indexed.contains(&full);
        Err(self.error(
            Diagnostic::error(Code::UnknownField, format!("instance `{iname}` of component `{comp}` has no `{}`", field.name))
                .at(field.span, "not in the component")
                .maybe_hint(if indexed {
                    Some(format!("`{}` is declared in a loop: write `{iname}.{}[i]`", field.name, field.name))
                } else {
                    did_you_mean(&field.name, own.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"))
                }),
        ))
    }

    /// `INSTANCE.name[i]` for an element declared in a loop of a component: its full name,
    /// if `base` is such a field.
    pub(super) fn instance_indexed(&mut self, base: &ast::Expr, cx: &Cx) -> R<Option<String>> {
        let ast::ExprKind::Field { base: inner, field } = &base.kind else { return Ok(None) };
        let Some(m) = cx.model.or(cx.measure_model) else { return Ok(None) };
        let v = self.eval(inner, cx)?;
        let Value::Entity(Entity::Instance(k)) = v else { return Ok(None) };
        let full = format!("{}{}", self.models[m].instances[k].prefix, field.name);
        Ok(self.models[m].indexed.contains(&full).then_some(full))
    }
}
