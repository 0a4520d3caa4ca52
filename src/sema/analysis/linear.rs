//! Elaboration of linear analyses: `linearize`, `campbell` and `floquet`.

use crate::diag::{Code, Diagnostic};
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{self, JointKind};
use crate::sema::units::Dim;
use crate::sema::value::{Entity, Value};
use crate::syntax::ast::{self, ExprKind, StmtKind};

impl<'a> Elaborator<'a> {
    pub(super) fn campbell_analysis(&mut self, m: usize, module: usize, a: &'a ast::AnalysisDecl) -> R<hir::CampbellAnalysis> {
        let cx = Cx::model(module, m);
        let linearize = self.linearize_analysis(m, module, a, &["rotor_speed", "speeds"])?;
        // (`linearize_analysis` checked the properties; here only the two of the diagram.)
        let find = |k: &str| {
            a.body.stmts.iter().find_map(|s| match &s.kind {
                StmtKind::Property { key, value } if key.name == k => Some((key, value)),
                _ => None,
            })
        };
        let Some((pk, pe)) = find("rotor_speed") else {
            return Err(self.error(
                Diagnostic::error(
                    Code::MissingProperty,
                    "a campbell analysis needs `rotor_speed`, the parameter that sets the rotor speed",
                )
                .at(a.name.span, "here")
                .hint("e.g. `rotor_speed = W` with `driven = W * t` on the rotor's joint"),
            ));
        };
        let ExprKind::Path(p) = &pe.kind else {
            return Err(
                self.error(Diagnostic::error(Code::TypeMismatch, "`rotor_speed` names a parameter of the model").at(pe.span, "not a name"))
            );
        };
        let name = p[0].name.clone();
        let idx = match self.models[m].names.get(&name) {
            Some((crate::sema::model::MName::Param(i), _)) => *i,
            _ => {
                return Err(self.error(
                    Diagnostic::error(Code::BadSetValue, format!("model `{}` has no parameter `{name}`", self.models[m].decl.name.name))
                        .at(pe.span, "not a parameter")
                        .also(pk.span, "the speed parameter"),
                ))
            }
        };
        let (dim, _) = self.param(m, idx)?;
        let Some((sk, se)) = find("speeds") else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, "a campbell analysis needs its `speeds`")
                    .at(a.name.span, "here")
                    .hint("e.g. `speeds = [0, 2, 4, 6, 8, 10, 12] rpm`"),
            ));
        };
        let v = self.eval(se, &cx)?;
        let (nodes, d) = match v {
            Value::Vector(n, d) => (n, d),
            Value::Num(n, d) => (vec![n], d),
            other => {
                let got = other.describe();
                return Err(
                    self.error(Diagnostic::error(Code::TypeMismatch, "`speeds` is a list of values").at(se.span, format!("this is {got}")))
                );
            }
        };
        if !d.compatible(dim) {
            return Err(self.dim_error(dim, d, se.span, Some(sk.span)));
        }
        let vals = self.expect_constant(&nodes, se.span, "the speeds of a Campbell diagram")?;
        if vals.is_empty() {
            return Err(self.error(Diagnostic::error(Code::BadFunctionArgument, "`speeds` is empty").at(se.span, "no speed")));
        }
        // The display unit: rpm when the speeds were written so, else SI.
        let src = self.sources.get(se.span.file).text[se.span.start as usize..se.span.end as usize].to_string();
        let unit = if src.contains("rpm") { ("rpm".to_string(), 60.0 / (2.0 * std::f64::consts::PI)) } else { (dim.si_unit(), 1.0) };
        Ok(hir::CampbellAnalysis { linearize, param: idx, param_name: name, speeds: nodes, speed_unit: unit })
    }

    pub(super) fn floquet_analysis(&mut self, m: usize, module: usize, a: &'a ast::AnalysisDecl) -> R<hir::FloquetAnalysis> {
        let cx = Cx::model(module, m);
        let mut linearize = self.linearize_analysis(m, module, a, &["rotor", "period", "steps", "blades"])?;
        linearize.about = hir::Start::Given;
        let find = |k: &str| {
            a.body.stmts.iter().find_map(|s| match &s.kind {
                StmtKind::Property { key, value } if key.name == k => Some((key, value)),
                _ => None,
            })
        };
        let mut out = hir::FloquetAnalysis { linearize, rotor: None, period: None, steps: 128, blades: Vec::new(), blades_span: None };
        if let Some((k, e)) = find("period") {
            let t = self.time_of(e, k.span, &cx, "the period")?;
            if t <= 0.0 || !t.is_finite() {
                return Err(self.error(Diagnostic::error(Code::BadDuration, "the period must be positive").at(e.span, "not a period")));
            }
            out.period = Some(t);
        }
        if let Some((_, e)) = find("rotor") {
            let v = self.eval(e, &cx)?;
            let Value::Entity(Entity::Joint(j)) = v else {
                return Err(self.error(
                    Diagnostic::error(Code::WrongKind, format!("`rotor` is the rotor's joint, found {}", v.describe()))
                        .at(e.span, "not a joint"),
                ));
            };
            let joint = self.joint(m, j)?;
            if joint.kind != JointKind::Revolute || joint.driven.is_none() {
                return Err(self.error(
                    Diagnostic::error(Code::NoRotor, format!("joint `{}` is not a rotor driven at constant speed", joint.name))
                        .at(e.span, "the rotor of this periodic analysis")
                        .also(
                            joint.span,
                            format!("a {} joint{}", joint.kind.name(), if joint.driven.is_none() { " that is not driven" } else { "" }),
                        )
                        .hint("drive the rotor's revolute joint at its speed: `speed = W` (the period is 2π/W)"),
                ));
            }
            out.rotor = Some(j);
        }
        if out.rotor.is_none() && out.period.is_none() {
            return Err(self.error(
                Diagnostic::error(Code::NoRotor, "a floquet analysis needs a rotor or a period")
                    .at(a.name.span, "no `rotor` and no `period`")
                    .hint(
                        "write `rotor = JOINT` (a revolute joint driven with `speed = W`) or, for a system periodic in time, `period = T`",
                    ),
            ));
        }
        if let Some((k, e)) = find("steps") {
            let v = self.eval(e, &cx)?;
            let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
            let n = self.expect_constant(&[n], e.span, "the number of steps")?[0];
            if n.fract() != 0.0 || !(8.0..=100_000.0).contains(&n) {
                return Err(self.error(
                    Diagnostic::error(Code::BadTolerance, "`steps` is a whole number from 8 to 100000").at(e.span, "not a step count"),
                ));
            }
            out.steps = n as usize;
        }
        if let Some((_, e)) = find("blades") {
            let ExprKind::Vector { elems: items, .. } = &e.kind else {
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, "`blades` is a list of bodies: `[b1, b2, b3]`").at(e.span, "not a list"),
                ));
            };
            for it in items {
                match self.eval(it, &cx)? {
                    Value::Entity(Entity::Body(hir::BodyRef::Body(b))) => out.blades.push(b),
                    other => {
                        return Err(self.error(
                            Diagnostic::error(Code::WrongKind, format!("a blade is a body, found {}", other.describe()))
                                .at(it.span, "not a body"),
                        ))
                    }
                }
            }
            if out.blades.len() < 3 {
                return Err(self.error(
                    Diagnostic::error(Code::BladesDiffer, format!("the multiblade transform needs three or more blades, found {}", out.blades.len()))
                        .at(e.span, "too few blades")
                        .hint("a one- or two-bladed rotor stays periodic in any frame: analyse it with the Floquet exponents alone (leave out `blades`)"),
                ));
            }
            if out.rotor.is_none() {
                return Err(self.error(
                    Diagnostic::error(Code::NoRotor, "the multiblade transform needs the rotor's azimuth")
                        .at(e.span, "blades without a rotor")
                        .hint("add `rotor = JOINT`, the rotor's driven revolute joint"),
                ));
            }
            out.blades_span = Some(e.span);
        }
        Ok(out)
    }

    pub(super) fn linearize_analysis(
        &mut self,
        m: usize,
        module: usize,
        a: &'a ast::AnalysisDecl,
        extra: &[&str],
    ) -> R<hir::LinearizeAnalysis> {
        let cx = Cx::model(module, m);
        let mut allowed = vec!["about", "time"];
        allowed.extend_from_slice(extra);
        let props = self.props("a linearize analysis", &a.body.stmts, &[], &allowed);
        let mut out = hir::LinearizeAnalysis {
            sets: Vec::new(),
            initial: Vec::new(),
            about: hir::Start::Equilibrium,
            turning: Vec::new(),
            steady: false,
            time: 0.0,
            trajectory: false,
        };
        if let Some((_, e)) = props.get("about") {
            match &e.kind {
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "equilibrium" => {}
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "steady" => out.steady = true,
                ExprKind::Call { callee, args } if super::simulate::steady_call(callee).is_some() => {
                    out.turning = self.turning_joints(m, args, &cx)?;
                    out.steady = super::simulate::steady_call(callee) == Some(true);
                }
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "given" => out.about = hir::Start::Given,
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "trajectory" => {
                    out.about = hir::Start::Given;
                    out.trajectory = true;
                }
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "`about` is `equilibrium`, `steady`, `given` or `trajectory`")
                            .at(e.span, "not an operating point")
                            .hint("`about = equilibrium` (the default) solves the static equilibrium first; `about = given` takes the start values as they are, e.g. a rotor at constant speed; `about = trajectory` with `time = T` linearizes the motion from the start values at time T; `about = steady(turning = J)` trims a freely turning rotor and its controller first"),
                    ))
                }
            }
        }
        if let Some((k, e)) = props.get("time") {
            out.time = self.time_of(e, k.span, &cx, "the time of an operating point")?;
        }
        let failed = self.sets_and_initials(m, a, &cx, &mut out.sets, &mut out.initial, ("a linearize analysis", "not allowed here", None));
        if failed {
            return Err(Reported);
        }
        Ok(out)
    }
}
