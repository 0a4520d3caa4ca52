//! Elaboration of `aero NAME(blade, …) { rotor = ROTOR, hub = HUB, wind = … }`: a rotor's
//! blade-element momentum aerodynamics attached to the blades of a model (the loads and the
//! inflow states are built in `formulate::aero`; the geometry is checked in lowering, where the
//! blades' frames and meshes are known).

use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::eqn::{Dag, Var};
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{self, AeroQuantity, BodyRef};
use crate::sema::model::Decl;
use crate::sema::units::Dim;
use crate::sema::value::{Entity, Value};
use crate::syntax::ast::{self, ExprKind, Stmt, StmtKind};

/// The keys of an `aero` block.
pub const AERO_KEYS: &[&str] = &[
    "rotor",
    "hub",
    "wind",
    "turbulence",
    "shear",
    "reference_height",
    "wind_input",
    "start",
    "tower_base",
    "tower_top",
    "tower_diameter",
    "tower_heights",
    "skewed_wake",
];

/// The tower keys, `tower_base` first (it decides whether there is a tower).
const TOWER_KEYS: [&str; 4] = ["tower_base", "tower_top", "tower_diameter", "tower_heights"];

/// The fields of an `aero` element in outputs.
const FIELDS: &[(&str, AeroQuantity)] = &[
    ("thrust", AeroQuantity::Thrust),
    ("torque", AeroQuantity::Torque),
    ("power", AeroQuantity::Power),
    ("wind", AeroQuantity::WindSpeed),
];

impl<'a> Elaborator<'a> {
    /// The elaborated `aero` element `i`.
    pub fn aero(&mut self, m: usize, i: usize) -> R<hir::Aero> {
        self.lazily(m, i, |st| &mut st.aeros, |el, decl| el.aero_inner(m, decl))
    }

    fn aero_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::Aero> {
        let StmtKind::Aero { args, body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
        let stmts: &'a [Stmt] = &body.stmts;
        for s in stmts {
            if !matches!(s.kind, StmtKind::Property { .. } | StmtKind::If { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties belong in an aero block").at(s.span, "not allowed here"),
                );
            }
        }
        let props = self.props_in("an aero element", stmts, &[], AERO_KEYS, &cx);
        let Some((_, rotor_expr)) = props.get("rotor") else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("aero element `{}` has no `rotor`", decl.name))
                    .at(decl.name_span, "rotor missing")
                    .hint("name the `rotor NAME { … }` item whose blades, stations and airfoils these blades carry: `rotor = NAME`"),
            ));
        };
        let rotor = self.aero_rotor(decl.module, rotor_expr)?;
        let blade_count = self.rotors[rotor].rotor.blades;
        // The blades: bodies, one per rotor blade.
        let positional: Vec<&'a ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        if positional.len() != blade_count {
            let span = args.first().map_or(decl.name_span, |a| a.value.span.to(args[args.len() - 1].value.span));
            return Err(self.error(
                Diagnostic::error(
                    Code::AeroBlades,
                    format!(
                        "rotor `{}` has {blade_count} blades, aero element `{}` names {}",
                        self.rotors[rotor].name,
                        decl.name,
                        positional.len()
                    ),
                )
                .at(span, format!("{} bodies", positional.len()))
                .also(rotor_expr.span, "the rotor")
                .hint("name the blade bodies in azimuth order: `aero air(blade[0], blade[1], blade[2]) { … }`"),
            ));
        }
        let mut blades = Vec::new();
        for a in &positional {
            let b = self.aero_body(&a.value, &cx, "a blade")?;
            if let Some((_, first)) = blades.iter().find(|(x, _)| *x == b) {
                return Err(self.error(
                    Diagnostic::error(Code::AeroBlades, "the same body is named twice as a blade")
                        .at(a.value.span, "named again")
                        .also(*first, "first named here"),
                ));
            }
            blades.push((b, a.value.span));
        }
        let Some((_, hub_expr)) = props.get("hub") else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("aero element `{}` has no `hub`", decl.name))
                    .at(decl.name_span, "hub missing")
                    .hint("`hub = BODY`: the body whose origin is the rotor apex and whose x axis is the shaft, pointing downwind"),
            ));
        };
        let hub = self.aero_body(hub_expr, &cx, "the hub")?;
        if let Some((_, bs)) = blades.iter().find(|(b, _)| *b == hub) {
            return Err(self.error(
                Diagnostic::error(Code::AeroBlades, "the hub is also named as a blade").at(hub_expr.span, "the hub").also(*bs, "a blade"),
            ));
        }
        let turbulence = match props.get("turbulence") {
            Some((k, e)) => Some(self.turbulence_file(decl.module, k, e)?),
            None => None,
        };
        if let (Some(_), Some((k, _))) = (&turbulence, props.get("shear")) {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "`shear` and `turbulence` do not go together")
                    .at(k.span, "shear")
                    .hint("a TurbSim field carries its own shear profile: leave `shear` out"),
            ));
        }
        let wind = match props.get("wind") {
            Some((wind_key, wind_expr)) => {
                let v = self.eval(wind_expr, &cx)?;
                let wind = self.expect_vec3(v, Dim::VELOCITY, wind_expr.span, Some(wind_key.span))?;
                if self.dag.depends_on(&wind, |v| !matches!(v, Var::P(_) | Var::Time)) {
                    return Err(self.error(
                        Diagnostic::error(Code::StateDependent, "the wind must not depend on the motion")
                            .at(wind_expr.span, "depends on a state or a measurement")
                            .hint("the free-stream wind is a function of time and parameters: e.g. `wind = [u_hub + std::wind::eog(t, …), 0, 0]`"),
                    ));
                }
                wind
            }
            // A turbulent field is the whole free stream unless `wind` adds to it.
            None if turbulence.is_some() => [Dag::ZERO; 3],
            None => {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("aero element `{}` has no `wind`", decl.name))
                        .at(decl.name_span, "wind missing")
                        .hint(
                            "`wind = [11.4, 0, 0] m/s`: the free-stream velocity at the reference height, world axes; it may vary with `t`",
                        ),
                ))
            }
        };
        let shear = match props.get("shear") {
            Some((k, e)) => {
                let v = self.eval(e, &cx)?;
                let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
                self.expect_static(&[n], e.span, "a shear exponent")?;
                n
            }
            None => Dag::ZERO,
        };
        let reference_height = match props.get("reference_height") {
            Some((k, e)) => {
                let v = self.eval(e, &cx)?;
                let n = self.expect_scalar(v, Dim::LENGTH, e.span, Some(k.span))?;
                self.expect_static(&[n], e.span, "a reference height")?;
                Some(n)
            }
            None => None,
        };
        let wind_input = match props.get("wind_input") {
            Some((k, e)) => self.flag(e, &cx, k.span)?,
            None => false,
        };
        let steady_start = match props.get("start") {
            None => true,
            Some((k, e)) => match &e.kind {
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "steady" => true,
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "zero" => false,
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "`start` is `steady` or `zero`")
                            .at(e.span, "not `steady` or `zero`")
                            .also(k.span, "the inflow states' start")
                            .hint("`steady`: the induction of the steady blade-element momentum solution at the start (default); `zero`: no induction"),
                    ))
                }
            },
        };
        let tower = self.aero_tower(decl, &props, &cx)?;
        let skewed_wake = match props.get("skewed_wake") {
            None => false,
            Some((k, e)) => match &e.kind {
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "pitt_peters" => true,
                ExprKind::Path(p) if p.len() == 1 && p[0].name == "none" => false,
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "`skewed_wake` is `pitt_peters` or `none`")
                            .at(e.span, "not `pitt_peters` or `none`")
                            .also(k.span, "the skewed-wake correction")
                            .hint("`pitt_peters`: the axial induction of yawed inflow corrected as AeroDyn's SkewMod = 2; `none`: no correction (default)"),
                    ))
                }
            },
        };
        Ok(hir::Aero {
            name: decl.name.clone(),
            span: decl.name_span,
            rotor,
            blades,
            hub: (hub, hub_expr.span),
            wind,
            shear,
            reference_height,
            turbulence,
            wind_input,
            steady_start,
            tower,
            skewed_wake,
        })
    }

    /// The tower of `tower_base`, `tower_top`, `tower_diameter` and `tower_heights`: all or
    /// none of the first three, numbers known when the model is compiled.
    fn aero_tower(&mut self, decl: &Decl<'a>, props: &crate::sema::model::Props<'a>, cx: &Cx) -> R<Option<crate::aero::Tower>> {
        let given: Vec<&str> = TOWER_KEYS.iter().copied().filter(|k| props.get(k).is_some()).collect();
        if given.is_empty() {
            return Ok(None);
        }
        let hint = "a tower is `tower_base = [x, y, z] m`, `tower_top = [x, y, z] m` (world points on its axis) and \
                    `tower_diameter = D m`, or diameters at `tower_heights` (distances from the base along the axis)";
        for k in &TOWER_KEYS[..3] {
            if props.get(k).is_none() {
                let Some((first, _)) = props.get(given[0]) else { return Err(Reported) };
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("aero element `{}` has `{}` but no `{k}`", decl.name, given[0]))
                        .at(first.span, "a tower property")
                        .also(decl.name_span, format!("`{k}` missing"))
                        .hint(hint),
                ));
            }
        }
        let point = |el: &mut Self, key: &str| -> R<[f64; 3]> {
            let Some((k, e)) = props.get(key) else { return Err(Reported) };
            let v = el.eval(e, cx)?;
            let n = el.expect_vec3(v, Dim::LENGTH, e.span, Some(k.span))?;
            let c = el.expect_constant(&n, e.span, "a point of the tower")?;
            Ok([c[0], c[1], c[2]])
        };
        let base = point(self, "tower_base")?;
        let top = point(self, "tower_top")?;
        let Some((dk, de)) = props.get("tower_diameter") else { return Err(Reported) };
        let diameters = self.aero_list(de, cx, Dim::LENGTH, dk.span, "a tower diameter")?;
        let heights = match props.get("tower_heights") {
            Some((k, e)) => Some(self.aero_list(e, cx, Dim::LENGTH, k.span, "a tower height")?),
            None => None,
        };
        use crate::aero::TowerError as T;
        let num = crate::diag::num;
        match crate::aero::Tower::new(base, top, heights, diameters) {
            Ok(t) => Ok(Some(t)),
            Err(err) => {
                let (key, msg) = match err {
                    T::ZeroLength => ("tower_top", "the tower's top is its base: the axis has no length".to_string()),
                    T::Lengths { diameters, heights: 0 } => (
                        "tower_diameter",
                        format!("{diameters} tower diameters need as many `tower_heights`, the distances from the base they are given at"),
                    ),
                    T::Lengths { diameters, heights } => {
                        ("tower_heights", format!("{heights} tower heights for {diameters} diameters: give one height per diameter"))
                    }
                    T::NotIncreasing { index } => (
                        "tower_heights",
                        format!("tower height {} is not above the one before it: heights increase from the base", index + 1),
                    ),
                    T::OutsideTower { index, height, length } => (
                        "tower_heights",
                        format!(
                            "tower height {} is {} m, off the tower, whose axis runs 0 … {} m from the base",
                            index + 1,
                            num(height),
                            num(length)
                        ),
                    ),
                    T::Diameter { index, value } => {
                        ("tower_diameter", format!("tower diameter {} is {}: a diameter is positive", index + 1, num(value)))
                    }
                };
                let span = props.get(key).map_or(decl.name_span, |(_, e)| e.span);
                Err(self.error(
                    Diagnostic::error(Code::TowerGeometry, msg).at(span, "here").also(decl.name_span, "the aero element").hint(hint),
                ))
            }
        }
    }

    /// A TurbSim full-field file named by `turbulence = "FILE"`, relative to the model's file.
    fn turbulence_file(&mut self, module: usize, key: &ast::Ident, e: &'a ast::Expr) -> R<std::sync::Arc<crate::wind::TurbSimField>> {
        let cx = Cx::file(module);
        let Value::Str(file) = self.eval(e, &cx)? else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "`turbulence` names a file")
                    .at(e.span, "not a string")
                    .also(key.span, "full-field turbulence")
                    .hint("e.g. `turbulence = \"wind/12ms.bts\"`, a TurbSim binary full-field file"),
            ));
        };
        let here = &self.sources.get(self.modules[module].file).name;
        let path = std::path::Path::new(here).parent().unwrap_or(std::path::Path::new(".")).join(&file);
        match crate::wind::read(&path) {
            Ok(f) => Ok(std::sync::Arc::new(f)),
            Err(err @ (crate::wind::TurbSimError::NotFound { .. } | crate::wind::TurbSimError::Io { .. })) => {
                Err(self.error(Diagnostic::error(Code::FileNotFound, err.to_string()).at(e.span, "this file")))
            }
            Err(err) => Err(self.error(
                Diagnostic::error(Code::BadWindFile, err.to_string())
                    .at(e.span, "this file")
                    .hint("TurbSim writes it with WrBLFF = True (a `.bts` file, header id 7 or 8)"),
            )),
        }
    }

    /// The index in `rotors` of the rotor an aero block names.
    fn aero_rotor(&mut self, module: usize, e: &'a ast::Expr) -> R<usize> {
        let ExprKind::Path(path) = &e.kind else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "`rotor` names a rotor item")
                    .at(e.span, "not a name")
                    .hint("e.g. `rotor = NREL5MW`, declared as `rotor NREL5MW { … }` in this file or a used one"),
            ));
        };
        match self.find_rotor(module, path) {
            Some((rm, ri)) => self.rotor_index(rm, ri),
            None => {
                let written: Vec<&str> = path.iter().map(|p| p.name.as_str()).collect();
                let written = written.join("::");
                let names = self.visible_rotors(module);
                Err(self.error(
                    Diagnostic::error(Code::UnknownName, format!("no rotor named `{written}`"))
                        .at(e.span, "not a rotor")
                        .maybe_hint(did_you_mean(&written, names.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?")))
                        .note("declare it as `rotor NAME { blades = …, span = …, chord = …, … }`, here or in a `use`d file"),
                ))
            }
        }
    }

    /// A body named in an aero block (a blade or the hub).
    fn aero_body(&mut self, e: &'a ast::Expr, cx: &Cx, what: &str) -> R<BodyRef> {
        match self.eval(e, cx)? {
            Value::Entity(Entity::Body(b @ BodyRef::Body(_))) => Ok(b),
            other => Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("{what} of an aero element is a body, found {}", other.describe()))
                    .at(e.span, "not a body"),
            )),
        }
    }

    /// `NAME.thrust`, `.torque`, `.power`, `.wind` of an aero element.
    pub fn aero_field(&mut self, m: usize, a: usize, field: &ast::Ident, cx: &Cx) -> R<Value> {
        let _ = self.aero(m, a)?;
        let Some((_, quantity)) = FIELDS.iter().find(|(n, _)| *n == field.name) else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownField, format!("an aero element has no field `{}`", field.name))
                    .at(field.span, "unknown field")
                    .maybe_hint(did_you_mean(&field.name, FIELDS.iter().map(|(n, _)| *n)).map(|s| format!("did you mean `{s}`?")))
                    .note("its fields are `thrust` (N), `torque` (N·m about the hub's x axis), `power` (W) and `wind` (m/s)"),
            ));
        };
        self.measure_value(hir::Measure::Aero { aero: a, quantity: *quantity }, field.span, cx)
    }
}
