//! Elaboration of `rotor` items (blades, stations, airfoils, BEM switches) and of
//! `performance NAME on ROTOR { … }` analyses.

use super::aero::{PERFORMANCE_KEYS, ROTOR_KEYS};
use super::eval::{Cx, Elaborator, Reported, R};
use super::hir;
use super::units::Dim;
use crate::aero::{self, OperatingPoint, Options, Polar, Station};
use crate::diag::{did_you_mean, num, Code, Diagnostic};
use crate::source::Span;
use crate::syntax::ast::{self, ExprKind};

const DENSITY: Dim = Dim { length: -3, mass: 1, ..Dim::NONE };

impl<'a> Elaborator<'a> {
    pub(super) fn elaborate_rotor(&mut self, module: usize, decl: &'a ast::AeroDecl) -> R<aero::Rotor> {
        let cx = Cx::file(module);
        let what = format!("rotor `{}`", decl.name.name);
        self.aero_only_properties(&decl.body, "a rotor")?;
        let props = self.props(&what, &decl.body.stmts, &[], ROTOR_KEYS);
        let required = ["blades", "hub_radius", "tip_radius", "air_density", "span", "chord", "twist", "airfoil", "airfoils"];
        let missing: Vec<&str> = required.iter().copied().filter(|k| props.get(k).is_none()).collect();
        if !missing.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("{what} has no {}", missing.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")))
                    .at(decl.name.span, "incomplete rotor")
                    .hint("a rotor needs `blades`, `hub_radius`, `tip_radius`, `air_density`, the stations' `span`, `chord`, `twist` and `airfoil`, and its `airfoils`"),
            ));
        }
        let get = |k: &str| props.get(k).unwrap();
        let (k, e) = get("blades");
        let blades = self.aero_constant(e, &cx, Dim::NONE, k.span, "the number of blades")?;
        if !((1.0..=100.0).contains(&blades) && blades.fract() == 0.0) {
            return Err(self.bad_rotor(e.span, format!("a rotor has a whole, positive number of blades, not {}", num(blades))));
        }
        let scalar = |el: &mut Self, key: &str, dim: Dim| -> R<f64> {
            let (k, e) = get(key);
            let v = el.aero_constant(e, &cx, dim, k.span, &format!("`{key}`"))?;
            Ok(v)
        };
        let hub_radius = scalar(self, "hub_radius", Dim::LENGTH)?;
        let tip_radius = scalar(self, "tip_radius", Dim::LENGTH)?;
        let air_density = scalar(self, "air_density", DENSITY)?;
        let precone = match props.get("precone") {
            Some((k, e)) => self.aero_constant(e, &cx, Dim::ANGLE, k.span, "`precone`")?,
            None => 0.0,
        };
        if !(hub_radius > 0.0 && tip_radius > hub_radius) {
            let span = get("tip_radius").1.span;
            return Err(self.bad_rotor(
                span,
                format!(
                    "the tip radius ({} m) must exceed the hub radius ({} m), which must be positive",
                    num(tip_radius),
                    num(hub_radius)
                ),
            ));
        }
        if !(air_density > 0.0 && air_density.is_finite()) {
            return Err(
                self.bad_rotor(get("air_density").1.span, format!("the air density must be positive, not {} kg/m^3", num(air_density)))
            );
        }
        if precone.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(self
                .bad_rotor(get("precone").1.span, format!("a precone of {}° lays the blades along the shaft", num(precone.to_degrees()))));
        }
        let mut options = Options::default();
        for (key, slot) in [
            ("tip_loss", &mut options.tip_loss),
            ("hub_loss", &mut options.hub_loss),
            ("tangential_induction", &mut options.tangential_induction),
            ("drag_in_induction", &mut options.drag_in_induction),
        ] {
            if let Some((k, e)) = props.get(key) {
                *slot = self.flag(e, &cx, k.span)?;
            }
        }
        let polars = self.rotor_airfoils(module, get("airfoils").1)?;
        let stations = self.stations(&cx, &props, hub_radius, tip_radius, polars.len())?;
        Ok(aero::Rotor { blades: blades as usize, hub_radius, tip_radius, precone, air_density, stations, polars, options })
    }

    fn bad_rotor(&mut self, span: Span, message: String) -> Reported {
        self.error(Diagnostic::error(Code::BadRotor, message).at(span, "here"))
    }

    /// The stations: `span`, `chord`, `twist` and `airfoil` lists of one length, spans
    /// increasing within the blade, chords positive, ids naming one of the `count` airfoils.
    fn stations(&mut self, cx: &Cx, props: &super::model::Props<'a>, hub: f64, tip: f64, count: usize) -> R<Vec<Station>> {
        let mut cols = Vec::new();
        for (key, dim) in [("span", Dim::LENGTH), ("chord", Dim::LENGTH), ("twist", Dim::ANGLE), ("airfoil", Dim::NONE)] {
            let (k, e) = props.get(key).unwrap();
            cols.push((self.aero_list(e, cx, dim, k.span, &format!("`{key}`"))?, e.span));
        }
        let n = cols[0].0.len();
        for (c, span) in &cols[1..] {
            if c.len() != n {
                return Err(self.error(
                    Diagnostic::error(Code::LengthMismatch, format!("the rotor has {n} stations in `span` but {} values here", c.len()))
                        .at(*span, format!("{} values", c.len()))
                        .also(cols[0].1, format!("{n} stations")),
                ));
            }
        }
        let ((span, span_at), (chord, chord_at), (twist, _), (ids, ids_at)) =
            (cols[0].clone(), cols[1].clone(), cols[2].clone(), cols[3].clone());
        if n < 2 {
            return Err(self.error(Diagnostic::error(Code::LengthMismatch, "a rotor needs at least two stations").at(span_at, "too few")));
        }
        let length = tip - hub;
        let mut out = Vec::new();
        for i in 0..n {
            if i > 0 && span[i] <= span[i - 1] {
                return Err(self.error(
                    Diagnostic::error(
                        Code::SpanNotIncreasing,
                        format!("station {} ({} m) does not lie beyond station {} ({} m)", i + 1, num(span[i]), i, num(span[i - 1])),
                    )
                    .at(span_at, "spans from the blade root")
                    .hint("list the stations from root to tip"),
                ));
            }
            if span[i] < 0.0 || span[i] > length * (1.0 + 1e-12) {
                return Err(self.error(
                    Diagnostic::error(
                        Code::BladeStation,
                        format!(
                            "station {} at span {} m lies outside the blade (0 to {} m from the root)",
                            i + 1,
                            num(span[i]),
                            num(length)
                        ),
                    )
                    .at(span_at, "spans from the blade root")
                    .note(format!("the blade runs from the hub radius {} m to the tip radius {} m", num(hub), num(tip)))
                    .hint("spans are measured from the blade root, not from the rotor axis (AeroDyn's BlSpn)"),
                ));
            }
            if !(chord[i] > 0.0 && chord[i].is_finite()) {
                return Err(self.error(
                    Diagnostic::error(
                        Code::BladeStation,
                        format!("station {} has a chord of {} m; chords must be positive", i + 1, num(chord[i])),
                    )
                    .at(chord_at, "chords"),
                ));
            }
            let id = ids[i];
            if !((1.0..=count as f64).contains(&id) && id.fract() == 0.0) {
                return Err(self.error(
                    Diagnostic::error(Code::UnknownAirfoil, format!("station {} refers to airfoil {} of {count}", i + 1, num(id)))
                        .at(ids_at, "airfoil ids")
                        .note("airfoil ids count from 1 in the order of `airfoils` (AeroDyn's BlAFID)")
                        .hint(format!("use an id from 1 to {count}, or add the airfoil to `airfoils`")),
                ));
            }
            out.push(Station { span: span[i], chord: chord[i], twist: twist[i], airfoil: id as usize - 1 });
        }
        Ok(out)
    }

    /// `airfoils = [A, B, …]`: the polars of the airfoil items named, in order.
    fn rotor_airfoils(&mut self, module: usize, e: &'a ast::Expr) -> R<Vec<Polar>> {
        let ExprKind::Vector { elems, unit: None } = &e.kind else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "`airfoils` is a list of airfoil names")
                    .at(e.span, "not a list of names")
                    .hint("e.g. `airfoils = [Cylinder1, DU40_A17, NACA64_A17]`, each declared as `airfoil NAME { … }`"),
            ));
        };
        if elems.is_empty() {
            return Err(self.error(Diagnostic::error(Code::LengthMismatch, "a rotor needs at least one airfoil").at(e.span, "empty")));
        }
        let mut polars = Vec::new();
        let mut failed = false;
        for el in elems {
            let ExprKind::Path(path) = &el.kind else {
                self.error(Diagnostic::error(Code::TypeMismatch, "`airfoils` lists airfoil names").at(el.span, "not a name"));
                failed = true;
                continue;
            };
            match self.find_airfoil(module, path) {
                Some((m, i)) => match self.airfoil(m, i) {
                    Ok(p) => polars.push(p),
                    Err(_) => failed = true,
                },
                None => {
                    let written: Vec<&str> = path.iter().map(|p| p.name.as_str()).collect();
                    let written = written.join("::");
                    let names = self.visible_airfoils(module);
                    self.error(
                        Diagnostic::error(Code::UnknownName, format!("no airfoil named `{written}`"))
                            .at(el.span, "not an airfoil")
                            .maybe_hint(did_you_mean(&written, names.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?")))
                            .note("declare it as `airfoil NAME { alpha = …, cl = …, cd = …, cm = … }`"),
                    );
                    failed = true;
                }
            }
        }
        if failed {
            return Err(Reported);
        }
        Ok(polars)
    }

    /// The rotor items declared in a module (for did-you-mean hints).
    pub(super) fn visible_rotors(&self, module: usize) -> Vec<String> {
        let modules = self.modules;
        modules[module]
            .ast
            .items
            .iter()
            .filter_map(|it| if let ast::Item::Rotor(r) = it { Some(r.name.name.clone()) } else { None })
            .collect()
    }

    /// The airfoil items declared in a module.
    fn visible_airfoils(&self, module: usize) -> Vec<String> {
        let modules = self.modules;
        modules[module]
            .ast
            .items
            .iter()
            .filter_map(|it| if let ast::Item::Airfoil(a) = it { Some(a.name.name.clone()) } else { None })
            .collect()
    }

    /// `performance NAME on ROTOR { wind = […] m/s, rotor_speed = …, pitch = …, stations = … }`.
    pub fn elaborate_performance(&mut self, module: usize, a: &'a ast::AnalysisDecl) {
        if self.performances.iter().any(|p| p.name == a.name.name) {
            return;
        }
        let Some((m, i)) = self.find_rotor(module, &a.model) else {
            let written: Vec<&str> = a.model.iter().map(|i| i.name.as_str()).collect();
            let written = written.join("::");
            let span = a.model[0].span.to(a.model[a.model.len() - 1].span);
            let rotors = self.visible_rotors(module);
            let hint = did_you_mean(&written, rotors.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?"));
            self.error(
                Diagnostic::error(Code::UnknownModel, format!("no rotor named `{written}`"))
                    .at(span, "unknown rotor")
                    .note("a performance analysis runs on a `rotor NAME { … }` item")
                    .maybe_hint(hint),
            );
            return;
        };
        if let Some(args) = &a.model_args {
            let span = args.first().map_or(a.model[0].span, |x| x.value.span);
            self.error(Diagnostic::error(Code::BadArguments, "a rotor takes no arguments").at(span, "remove the arguments"));
            return;
        }
        let Ok(rotor) = self.rotor_index(m, i) else { return };
        if let Ok(p) = self.performance_points(module, a) {
            let (points, stations) = p;
            self.performances.push(hir::Performance { name: a.name.name.clone(), span: a.name.span, rotor, points, stations });
        }
    }

    fn performance_points(&mut self, module: usize, a: &'a ast::AnalysisDecl) -> R<(Vec<OperatingPoint>, bool)> {
        let cx = Cx::file(module);
        self.aero_only_properties(&a.body, "a performance analysis")?;
        let props = self.props("a performance analysis", &a.body.stmts, &[], PERFORMANCE_KEYS);
        let (Some(wind), Some(speed)) = (props.get("wind"), props.get("rotor_speed")) else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, "a performance analysis needs `wind` and `rotor_speed`")
                    .at(a.name.span, "incomplete analysis")
                    .hint("e.g. `wind = [4, 8, 12] m/s, rotor_speed = 12.1 rpm, pitch = 0 deg`"),
            ));
        };
        let winds = self.aero_list(wind.1, &cx, Dim::VELOCITY, wind.0.span, "`wind`")?;
        let speeds = self.aero_list(speed.1, &cx, Dim::ANGULAR_VELOCITY, speed.0.span, "`rotor_speed`")?;
        let pitches = match props.get("pitch") {
            Some((k, e)) => (self.aero_list(e, &cx, Dim::ANGLE, k.span, "`pitch`")?, Some(e.span)),
            None => (vec![0.0], None),
        };
        let stations = match props.get("stations") {
            Some((k, e)) => self.flag(e, &cx, k.span)?,
            None => false,
        };
        // Lists of one value hold for every point; the others give one value per point.
        let n = winds.len().max(speeds.len()).max(pitches.0.len());
        let pick = |el: &mut Self, v: &[f64], span: Option<Span>, what: &str| -> R<Vec<f64>> {
            if v.len() == 1 {
                return Ok(vec![v[0]; n]);
            }
            if v.len() == n {
                return Ok(v.to_vec());
            }
            Err(el.error(
                Diagnostic::error(Code::LengthMismatch, format!("`{what}` has {} values for {n} operating points", v.len()))
                    .at(span.unwrap_or(a.name.span), format!("{} values", v.len()))
                    .hint("give one value for every operating point, or one per operating point in each list"),
            ))
        };
        let winds = pick(self, &winds, Some(wind.1.span), "wind")?;
        let speeds = pick(self, &speeds, Some(speed.1.span), "rotor_speed")?;
        let pitches = pick(self, &pitches.0, pitches.1, "pitch")?;
        let mut points = Vec::new();
        for (k, ((&w, &s), &pitch)) in winds.iter().zip(&speeds).zip(&pitches).enumerate() {
            let (w_ok, s_ok) = (w > 0.0 && w.is_finite(), s > 0.0 && s.is_finite());
            if !(w_ok && s_ok) {
                let (span, what) = if !w_ok {
                    (wind.1.span, format!("a wind speed of {} m/s", num(w)))
                } else {
                    (speed.1.span, format!("a rotor speed of {} rpm", num(s * 30.0 / std::f64::consts::PI)))
                };
                return Err(self.error(
                    Diagnostic::error(Code::BadOperatingPoint, format!("operating point {} has {what}; both must be positive", k + 1))
                        .at(span, "not positive")
                        .note("the steady BEM solution is for a turbine rotor turning in wind blowing onto it"),
                ));
            }
            points.push(OperatingPoint { wind: w, rotor_speed: s, pitch });
        }
        if points.is_empty() {
            return Err(self.error(Diagnostic::error(Code::LengthMismatch, "`wind` has no values").at(wind.1.span, "empty")));
        }
        Ok((points, stations))
    }
}
