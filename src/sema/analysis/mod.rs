//! Elaboration of analyses (`simulate NAME on MODEL { … }`) and of `--set` overrides.

mod events;
mod linear;
mod modes;
mod simulate;
mod sweep;
mod sweep_eigen;
mod sweep_results;

use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::eqn::NodeId;
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{self, InitialValue, InitialWhich, JointKind, Space};
use crate::sema::units::Dim;
use crate::sema::value::{Entity, Value};
use crate::source::Span;
use crate::syntax::ast::{self, ExprKind, RecordItem, StmtKind};

/// Analysis kinds this version runs (the keywords of `analysis::REGISTRY`, which a test
/// keeps in step), and those it knows of but cannot run yet.
pub const SUPPORTED: &[&str] = &["simulate", "equilibrium", "modes", "linearize", "campbell", "floquet", "sweep"];
const PLANNED: &[&str] = &[];

/// A `--set NAME=VALUE` given on the command line (VALUE already registered as a file).
#[derive(Clone, Debug)]
pub struct SetOverride {
    pub name: String,
    pub file: crate::source::FileId,
    /// Only for this analysis (`--analysis NAME`); `None`: every analysis.
    pub analysis: Option<String>,
}

impl<'a> Elaborator<'a> {
    pub fn elaborate_analysis(&mut self, module: usize, _item: usize, a: &'a ast::AnalysisDecl) {
        let kind = a.kind.name.as_str();
        if kind == "sweep" {
            self.elaborate_sweep(module, a);
            return;
        }
        if kind == "performance" {
            // Steady rotor aerodynamics: on a `rotor` item, not on a model (sema::rotor).
            self.elaborate_performance(module, a);
            return;
        }
        if !SUPPORTED.contains(&kind) {
            let d = if PLANNED.contains(&kind) {
                Diagnostic::error(Code::UnknownAnalysis, format!("`{kind}` analyses are not supported by this version of mbdc"))
                    .at(a.kind.span, "unsupported analysis")
                    .note("supported analyses: simulate, equilibrium, modes, linearize, campbell, floquet, sweep, performance")
            } else {
                let mut all: Vec<&str> = SUPPORTED.to_vec();
                all.extend(PLANNED);
                Diagnostic::error(Code::UnknownAnalysis, format!("unknown analysis kind `{kind}`"))
                    .at(a.kind.span, "not an analysis")
                    .note("supported analyses: simulate, equilibrium, modes, linearize, campbell, floquet, sweep, performance")
                    .maybe_hint(did_you_mean(kind, all.iter().copied()).map(|s| format!("did you mean `{s}`?")))
            };
            self.error(d);
            return;
        }
        // A second analysis of the same name is E0202 from the file's scope; run only the first.
        if self.analyses.iter().any(|x| x.name == a.name.name) {
            return;
        }
        let Some((mm, mi)) = self.find_model(module, &a.model) else {
            let names = self.visible_models(module);
            let written: Vec<&str> = a.model.iter().map(|i| i.name.as_str()).collect();
            let written = written.join("::");
            let span = a.model[0].span.to(a.model[a.model.len() - 1].span);
            let hint = did_you_mean(&written, names.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
            self.error(
                Diagnostic::error(Code::UnknownModel, format!("no model named `{written}`"))
                    .at(span, "unknown model")
                    .maybe_hint(hint.or_else(|| (!names.is_empty()).then(|| format!("models visible here: {}", names.join(", "))))),
            );
            return;
        };
        let Ok(m) = self.model_variant(mm, mi, a.model_args.as_deref(), module) else { return };
        let saved = self.planar;
        self.planar = self.models[m].space == Space::Planar;
        let r = if kind == "equilibrium" {
            self.equilibrium(m, module, a).map(hir::AnalysisKind::Equilibrium)
        } else if kind == "modes" {
            self.modes_analysis(m, module, a).map(hir::AnalysisKind::Modes)
        } else if kind == "linearize" {
            self.linearize_analysis(m, module, a, &[]).map(hir::AnalysisKind::Linearize)
        } else if kind == "campbell" {
            self.campbell_analysis(m, module, a).map(hir::AnalysisKind::Campbell)
        } else if kind == "floquet" {
            self.floquet_analysis(m, module, a).map(hir::AnalysisKind::Floquet)
        } else {
            self.simulate(m, module, a).map(hir::AnalysisKind::Simulate)
        };
        self.planar = saved;
        if let Ok(kind) = r {
            self.analyses.push(hir::Analysis { name: a.name.name.clone(), span: a.name.span, model: m, kind });
        }
    }

    /// A constant time \[s\] of an analysis property.
    fn time_of(&mut self, e: &'a ast::Expr, key: Span, cx: &Cx, what: &str) -> R<f64> {
        let v = self.eval(e, cx)?;
        let n = self.expect_scalar(v, Dim::TIME, e.span, Some(key))?;
        Ok(self.expect_constant(&[n], e.span, what)?[0])
    }

    /// The `set` and `initial` statements of an analysis that holds nothing else but
    /// properties; other statements are reported with (the analysis, the label, a hint).
    /// True if any failed.
    fn sets_and_initials(
        &mut self,
        m: usize,
        a: &'a ast::AnalysisDecl,
        cx: &Cx,
        sets: &mut Vec<hir::ParamSet>,
        initial: &mut Vec<hir::InitialOverride>,
        not_allowed: (&str, &str, Option<&str>),
    ) -> bool {
        let mut failed = false;
        for s in &a.body.stmts {
            match &s.kind {
                StmtKind::Property { .. } => {}
                StmtKind::Set { name, value } => match self.param_set(m, &name.name, name.span, value, cx) {
                    Ok(ps) => sets.push(ps),
                    Err(_) => failed = true,
                },
                StmtKind::Initial { target, value } => match self.initial_override(m, target, value, cx) {
                    Ok(io) => initial.push(io),
                    Err(_) => failed = true,
                },
                _ => {
                    let (what, label, hint) = not_allowed;
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, format!("{what} holds properties, `set` and `initial`"))
                            .at(s.span, label)
                            .maybe_hint(hint.map(str::to_string)),
                    );
                    failed = true;
                }
            }
        }
        failed
    }

    fn equilibrium(&mut self, m: usize, module: usize, a: &'a ast::AnalysisDecl) -> R<hir::EquilibriumAnalysis> {
        let cx = Cx::model(module, m);
        let props = self.props("an equilibrium analysis", &a.body.stmts, &[], &["tolerance", "max_iterations", "time"]);
        let mut failed = false;
        let mut out = hir::EquilibriumAnalysis { sets: Vec::new(), initial: Vec::new(), tolerance: 1e-10, max_iterations: 50, time: 0.0 };
        if let Some((k, e)) = props.get("tolerance") {
            match self.tolerance(e, &cx, k.span) {
                Ok(v) => out.tolerance = v,
                Err(_) => failed = true,
            }
        }
        if let Some((k, e)) = props.get("max_iterations") {
            match self.positive_constant(e, &cx, Dim::NONE, k.span, "the iteration limit") {
                Ok(v) if v.fract() == 0.0 => out.max_iterations = v as usize,
                Ok(_) => {
                    self.error(Diagnostic::error(Code::BadTolerance, "`max_iterations` is a whole number").at(e.span, "not an integer"));
                    failed = true;
                }
                Err(_) => failed = true,
            }
        }
        if let Some((k, e)) = props.get("time") {
            out.time = self.time_of(e, k.span, &cx, "the time of an equilibrium")?;
        }
        failed |= self.sets_and_initials(
            m,
            a,
            &cx,
            &mut out.sets,
            &mut out.initial,
            (
                "an equilibrium analysis",
                "not allowed in an equilibrium analysis",
                Some("the result file holds every coordinate, output, constraint and spring force: no `record` needed"),
            ),
        );
        if failed {
            return Err(Reported);
        }
        Ok(out)
    }

    /// A positive compile-time value; a value that is not positive is `code` (E0407 for
    /// durations and sampling, E0408 for solver settings).
    fn positive_constant(&mut self, e: &ast::Expr, cx: &Cx, dim: Dim, key: Span, what: &str) -> R<f64> {
        let code = if what.contains("duration") || what.contains("sampling") { Code::BadDuration } else { Code::BadTolerance };
        let v = self.eval(e, cx)?;
        let n = self.expect_scalar(v, dim, e.span, Some(key))?;
        let x = self.expect_constant(&[n], e.span, what)?[0];
        if !(x > 0.0 && x.is_finite()) {
            let unit = if dim == Dim::NONE { String::new() } else { format!(" {}", dim.si_unit()) };
            return Err(self.error(
                Diagnostic::error(code, format!("{what} must be positive, found {}{unit}", crate::diag::num(x))).at(e.span, "not positive"),
            ));
        }
        Ok(x)
    }

    /// `--set swing0=20` for `param swing0 = 30 deg`: a bare number is read in SI units (here
    /// radians), which is almost never what the user meant, so the unit must be written.
    /// (A bare 0 is the same in every unit and is accepted.)
    fn bare_number_for_unit(&self, name: &str, value: &ast::Expr, span: Span, analysis: usize) -> Option<Diagnostic> {
        let v = value.bare_number().filter(|v| *v != 0.0)?;
        let m = self.analyses[analysis].model;
        let Some((crate::sema::model::MName::Param(i), _)) = self.models[m].names.get(name) else { return None };
        let stmt = self.models[m].params[*i].decl.stmt;
        let ast::StmtKind::Param { value: declared, ty, .. } = &stmt.kind else { return None };
        if !(declared.mentions_unit() || ty.as_ref().is_some_and(|t| t.unit.is_some())) {
            return None;
        }
        let decl_text = self.sources.text(declared.span.file).get(declared.span.range()).unwrap_or("");
        let unit = decl_text.trim_start_matches(|c: char| c.is_ascii_digit() || "+-._ eE".contains(c)).trim();
        let example = if unit.is_empty() || unit.contains(|c: char| !c.is_alphanumeric() && !"*/^ _".contains(c)) {
            "UNIT".to_string()
        } else {
            unit.to_string()
        };
        Some(
            Diagnostic::error(Code::BadSetValue, format!("`--set {name}={}` gives a number without a unit", crate::diag::num(v)))
                .at(span, "no unit")
                .also(declared.span, format!("`{name}` is declared with a unit here"))
                .note("a number without a unit would be read in SI units (radians for an angle, metres for a length), which is rarely what was meant")
                .hint(format!("write the unit: `--set '{name}={} {example}'`", crate::diag::num(v))),
        )
    }

    /// `set NAME = value` in an analysis, or a `--set` override.
    pub fn param_set(&mut self, m: usize, name: &str, name_span: Span, value: &ast::Expr, cx: &Cx) -> R<hir::ParamSet> {
        let idx = self.param_set_target(m, name, name_span)?;
        let (dim, _) = self.param(m, idx)?;
        let v = self.eval(value, cx)?;
        let n: NodeId = self.expect_scalar(v, dim, value.span, Some(name_span))?;
        self.expect_static(&[n], value.span, "a parameter value")?;
        Ok(hir::ParamSet { param: idx, value: n, span: value.span })
    }

    /// The parameter `name` of model `m` that a `set`, `--set` or sweep gives a value: E0309
    /// for a name that is not a parameter.
    pub(super) fn param_set_target(&mut self, m: usize, name: &str, name_span: Span) -> R<usize> {
        Ok(match self.models[m].names.get(name) {
            Some((crate::sema::model::MName::Param(i), _)) => *i,
            other => {
                let params: Vec<String> = self.models[m].params.iter().map(|p| p.decl.name.clone()).collect();
                let mut d =
                    Diagnostic::error(Code::BadSetValue, format!("model `{}` has no parameter `{name}`", self.models[m].decl.name.name))
                        .at(name_span, format!("`{name}` is not a parameter of this model"));
                d = match other {
                    Some(_) => d.note(format!("`{name}` is not a `param`; only parameters can be set")),
                    None => d.maybe_hint(did_you_mean(name, params.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"))),
                };
                if !params.is_empty() {
                    d = d.note(format!("parameters: {}", params.join(", ")));
                }
                return Err(self.error(d));
            }
        })
    }

    fn initial_override(&mut self, m: usize, target: &ast::Expr, value: &ast::Expr, cx: &Cx) -> R<hir::InitialOverride> {
        let (joint_expr, which) = match &target.kind {
            ExprKind::Field { base, field } if field.name == "rate" => (&**base, InitialWhich::Rate),
            ExprKind::Field { base, field } if field.name == "velocity" => (&**base, InitialWhich::Velocity),
            _ => (target, InitialWhich::Coordinate),
        };
        let v = self.eval(joint_expr, cx)?;
        let Value::Entity(Entity::Joint(j)) = v else {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`initial` sets a joint's start value, found {}", v.describe()))
                    .at(joint_expr.span, "not a joint")
                    .hint("write `initial pivot = 30 deg` or `initial pivot.rate = 1 rad/s`"),
            ));
        };
        let joint = self.joint(m, j)?;
        let planar = self.models[m].space == Space::Planar;
        let iv = self.eval(value, cx)?;
        let value_out = match which {
            InitialWhich::Velocity => {
                if joint.kind != JointKind::Free {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, "only free joints have a start `velocity`").at(target.span, "not a free joint"),
                    ));
                }
                let v3 = self.expect_vec3(iv, Dim::VELOCITY, value.span, Some(target.span))?;
                self.expect_static(&v3, value.span, "a start value")?;
                InitialValue::Vector(v3)
            }
            InitialWhich::Rate | InitialWhich::Coordinate => {
                if joint.kind == JointKind::Fixed {
                    return Err(
                        self.error(Diagnostic::error(Code::WrongKind, "a fixed joint has no start value").at(target.span, "fixed joint"))
                    );
                }
                let rate = which == InitialWhich::Rate;
                let sd = crate::sema::joints::initial_dim(joint.kind, rate);
                self.initial_value(joint.kind, planar, rate, iv, value.span, target.span, sd)?
            }
        };
        Ok(hir::InitialOverride { joint: j, which, value: value_out, span: value.span })
    }

    /// The outputs (indices) group `g` of model `m` names, groups in it expanded (`depth`:
    /// groups being expanded around it; 16 deep is a cycle, E0212).
    pub(crate) fn group_outputs(&mut self, m: usize, g: usize, depth: usize) -> R<Vec<usize>> {
        let group = self.models[m].groups[g].clone();
        if depth >= 16 {
            return Err(self.cycle(&group.name, group.span));
        }
        let prefix = self.prefix(m, group.cx.instance).to_string();
        Ok(self
            .record_items_in(m, group.items, &group.cx, &prefix, depth + 1)?
            .unwrap_or_else(|| (0..self.models[m].outputs.len()).collect()))
    }

    fn record_items(&mut self, m: usize, items: &[RecordItem], cx: &Cx) -> R<Option<Vec<usize>>> {
        self.record_items_in(m, items, cx, "", 0)
    }

    /// The outputs a `record` list (or a group's list, its names under `prefix`) names: `None`
    /// for every output.
    fn record_items_in(&mut self, m: usize, items: &[RecordItem], cx: &Cx, outer: &str, depth: usize) -> R<Option<Vec<usize>>> {
        let names: Vec<String> = self.models[m].outputs.iter().map(|o| o.decl.name.clone()).collect();
        let mut out = Vec::new();
        let mut failed = false;
        for it in items {
            match it {
                RecordItem::All(_) => return Ok(None),
                RecordItem::Name { prefix, name, index, span } => {
                    // `gear[0].stroke`: the output's full name.
                    let mut base = outer.to_string();
                    for (inst, idx) in prefix {
                        base.push_str(&inst.name);
                        if let Some(e) = idx {
                            let Ok(i) = self.const_index(e, cx) else { return Err(Reported) };
                            base.push_str(&format!("[{i}]"));
                        }
                        base.push('.');
                    }
                    base.push_str(&name.name);
                    if let (None, Some((crate::sema::model::MName::Group(g), _))) = (index, self.models[m].names.get(&base).copied()) {
                        match self.group_outputs(m, g, depth) {
                            Ok(v) => out.extend(v.into_iter().filter(|i| !out.contains(i)).collect::<Vec<_>>()),
                            Err(_) => failed = true,
                        }
                        continue;
                    }
                    let matches: Vec<usize> = match index {
                        None => names.iter().position(|n| *n == base).into_iter().collect(),
                        Some(None) => {
                            names.iter().enumerate().filter(|(_, n)| n.starts_with(&format!("{base}["))).map(|(i, _)| i).collect()
                        }
                        Some(Some(e)) => {
                            let Ok(i) = self.const_index(e, cx) else {
                                failed = true;
                                continue;
                            };
                            let full = format!("{base}[{i}]");
                            names.iter().position(|n| *n == full).into_iter().collect()
                        }
                    };
                    if matches.is_empty() {
                        let hint = did_you_mean(&base, names.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
                        let mut d = Diagnostic::error(
                            Code::UnknownOutput,
                            format!("model `{}` has no output `{}`", self.models[m].decl.name.name, self.sources.snippet(*span)),
                        )
                        .at(*span, "unknown output")
                        .maybe_hint(hint);
                        if !names.is_empty() {
                            d = d.note(format!("outputs: {}", names.join(", ")));
                        } else {
                            d = d.hint("declare it in the model: `output NAME = …`");
                        }
                        self.error(d);
                        failed = true;
                    }
                    for i in matches {
                        if !out.contains(&i) {
                            out.push(i);
                        }
                    }
                }
            }
        }
        if failed {
            Err(Reported)
        } else {
            Ok(Some(out))
        }
    }

    /// Applies `--set` overrides to the analyses that will run (all, or the one named by
    /// `--analysis`) whose models have the parameter; a parameter none of them has is E0309.
    /// Values are evaluated with the names of the model and of the root file.
    pub fn apply_overrides(&mut self, overrides: &[SetOverride]) {
        for o in overrides {
            let text = self.sources.text(o.file);
            let expr = match crate::syntax::parser::parse_expr(o.file, text) {
                Ok(e) => e,
                Err(mut d) => {
                    d.code = Code::BadSetValue;
                    d.message = format!("invalid value in `--set {}=…`: {}", o.name, d.message);
                    self.error(d);
                    continue;
                }
            };
            let span = Span::new(o.file, 0, text.len());
            let targets: Vec<usize> =
                (0..self.analyses.len()).filter(|&ai| o.analysis.as_ref().is_none_or(|n| *n == self.analyses[ai].name)).collect();
            let has = |el: &Self, ai: usize| {
                let m = el.analyses[ai].model;
                matches!(el.models[m].names.get(&o.name), Some((crate::sema::model::MName::Param(_), _)))
            };
            let applicable: Vec<usize> = targets.iter().copied().filter(|&ai| has(self, ai)).collect();
            if applicable.is_empty() {
                let mut models: Vec<usize> = targets.iter().map(|&ai| self.analyses[ai].model).collect();
                models.dedup();
                if models.is_empty() {
                    continue;
                }
                let mut all: Vec<String> = Vec::new();
                let mut d = Diagnostic::error(Code::BadSetValue, format!("no model that runs has a parameter `{}`", o.name))
                    .at(span, format!("value for `--set {}`", o.name));
                for m in models {
                    let params: Vec<String> = self.models[m].params.iter().map(|p| p.decl.name.clone()).collect();
                    let list = if params.is_empty() { "none".to_string() } else { params.join(", ") };
                    d = d.note(format!("parameters of model `{}`: {list}", self.models[m].decl.name.name));
                    all.extend(params);
                }
                let hint = did_you_mean(&o.name, all.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
                self.error(d.maybe_hint(hint));
                continue;
            }
            if let Some(d) = self.bare_number_for_unit(&o.name, &expr, span, applicable[0]) {
                self.error(d);
                continue;
            }
            for ai in applicable {
                let m = self.analyses[ai].model;
                let cx = Cx::model(0, m);
                let saved = self.planar;
                self.planar = self.models[m].space == Space::Planar;
                let r = self.param_set(m, &o.name, span, &expr, &cx);
                self.planar = saved;
                // A sweep runs its base analysis: the value is the base's.
                let ai = match &self.analyses[ai].kind {
                    hir::AnalysisKind::Sweep(s) => s.base,
                    _ => ai,
                };
                match r {
                    Ok(ps) => match &mut self.analyses[ai].kind {
                        hir::AnalysisKind::Simulate(sim) => sim.sets.push(ps),
                        hir::AnalysisKind::Equilibrium(eq) => eq.sets.push(ps),
                        // Finite-element data are constants; a parameter cannot change them.
                        hir::AnalysisKind::Modes(_) => {}
                        hir::AnalysisKind::Linearize(l) => l.sets.push(ps),
                        hir::AnalysisKind::Campbell(c) => c.linearize.sets.push(ps),
                        hir::AnalysisKind::Floquet(f) => f.linearize.sets.push(ps),
                        hir::AnalysisKind::Sweep(_) => {}
                    },
                    // One report per value is enough.
                    Err(_) => break,
                }
            }
        }
    }
}
