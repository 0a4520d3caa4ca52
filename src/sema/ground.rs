//! Elaboration of `runway` declarations (aircraft ground operations).
//!
//! ```text
//! runway strip {
//!     profile   = flat | table(DISTANCES, ELEVATIONS, periodic = false)
//!     features  = [step(at, height), ramp(start, length, height), cycloid_bump(start, length, height),
//!                  cycloid_ramp(start, length, height), one_cosine(start, length, height)]
//!     roughness = psd(s0 = …, length = …, n_min = …, n_max = …, waviness = 2, n0 = 0.1 /m, seed = 1)
//!     speed     = 30 kn | profile([0, 35, 55] s, [0, 170, 0] kn)
//!     direction = [1, 0, 0]          // along the track (world axes); default x
//!     origin    = [0, 0, 0] m        // station 0, elevation 0
//! }
//! ```
//!
//! Contacts, whose wheels roll on runways, are elaborated in [`super::contacts`].

use super::eval::{Args, CallArg, Cx, Elaborator, R};
use super::hir::{self, Feature, FeatureKind, GroundSpeed, Profile, Space};
use super::model::Decl;
use super::units::Dim;
use super::value::Value;
use crate::diag::{Code, Diagnostic};
use crate::eqn::{Dag, NodeId};
use crate::kinds::num::{dot, try_normalize};
use crate::source::Span;
use crate::syntax::ast::{self, Stmt, StmtKind};

/// Wave number \[cycle/m\] has the dimension 1/length.
const WAVENUMBER: Dim = Dim { length: -1, ..Dim::NONE };
const PSD_DISPLACEMENT: Dim = Dim { length: 3, ..Dim::NONE };

/// The callee name and arguments of `name(…)`.
/// The properties a runway accepts.
pub const RUNWAY_KEYS: &[&str] = &["profile", "features", "roughness", "speed", "direction", "origin", "cross_slope"];

/// The largest cross slope (ratio) not warned about (W0405): 5 %, past the 1–2 % runways drain
/// at.
pub const STEEP_CROSS_SLOPE: f64 = 0.05;

fn call_of(e: &ast::Expr) -> Option<(&str, Span, &[ast::Arg])> {
    match &e.kind {
        ast::ExprKind::Call { callee, args } => match &callee.kind {
            ast::ExprKind::Path(p) if p.len() == 1 => Some((p[0].name.as_str(), callee.span, args)),
            _ => None,
        },
        _ => None,
    }
}

impl<'a> Elaborator<'a> {
    /// The elaborated runway `i`.
    pub fn runway(&mut self, m: usize, i: usize) -> R<hir::Runway> {
        self.lazily(m, i, |st| &mut st.runways, |el, decl| el.runway_inner(m, decl))
    }

    /// Reports every statement of a block that is not a property (E0215).
    pub(super) fn only_properties(&mut self, stmts: &[Stmt], what: &str) {
        for s in stmts {
            if !matches!(s.kind, StmtKind::Property { .. } | StmtKind::If { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, format!("only properties belong in a {what} block"))
                        .at(s.span, "not allowed here"),
                );
            }
        }
    }

    /// Evaluates the arguments of a call into [`Args`].
    fn call_args(&mut self, fname: &str, args: &[ast::Arg], span: Span, cx: &Cx) -> R<Args> {
        let mut items = Vec::new();
        for a in args {
            let v = self.eval(&a.value, cx)?;
            items.push(CallArg { name: a.name.clone(), value: v, span: a.value.span });
        }
        Ok(Args::new(items, fname.to_string(), span))
    }

    /// A required scalar argument of a dimension.
    fn arg_scalar(&mut self, a: &mut Args, name: &str, pos: usize, dim: Dim) -> R<Option<(NodeId, Span)>> {
        let Some(v) = a.take(name, pos) else { return Ok(None) };
        let n = self.expect_scalar(v.value, dim, v.span, None)?;
        self.expect_static(&[n], v.span, &format!("`{name}` of `{}`", a.fname))?;
        Ok(Some((n, v.span)))
    }

    /// A constant vector of a dimension (distances, elevations, times, speeds).
    fn constant_list(&mut self, v: CallArg, dim: Dim, what: &str) -> R<Vec<f64>> {
        let Value::Vector(e, d) = v.value else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("{what} is a list of values, found {}", v.value.describe()))
                    .at(v.span, "not a list"),
            ));
        };
        if !d.compatible(dim) {
            return Err(self.dim_error(dim, d, v.span, None));
        }
        self.expect_constant(&e, v.span, what)
    }

    /// Values strictly increasing (E0416 otherwise).
    fn expect_increasing(&mut self, xs: &[f64], span: Span, what: &str, hint: &str) -> R<()> {
        if let Some(k) = (1..xs.len()).find(|&k| xs[k] <= xs[k - 1]) {
            return Err(self.error(
                Diagnostic::error(
                    Code::TableNotIncreasing,
                    format!("{what} do not increase: entry {} ({}) follows {}", k + 1, xs[k], xs[k - 1]),
                )
                .at(span, "not strictly increasing")
                .hint(hint.to_string()),
            ));
        }
        Ok(())
    }

    fn runway_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::Runway> {
        let StmtKind::Runway { body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
        self.only_properties(&body.stmts, "runway");
        let props = self.props_in("a runway", &body.stmts, &[], RUNWAY_KEYS, &cx);
        let planar = self.models[m].space == Space::Planar;
        // Up: against gravity (constant), else +y (planar) or +z.
        let mut up = if planar { [0.0, 1.0, 0.0] } else { [0.0, 0.0, 1.0] };
        if let Some((g, _)) = self.models[m].gravity {
            let gv: Vec<Option<f64>> = g.iter().map(|n| self.dag.as_const(*n)).collect();
            if let (Some(x), Some(y), Some(z)) = (gv[0], gv[1], gv[2]) {
                if let Some(u) = try_normalize([-x, -y, -z]) {
                    up = u;
                }
            }
        }
        let mut direction = [1.0, 0.0, 0.0];
        if let Some((k, e)) = props.get("direction") {
            let v = self.eval(e, &cx)?;
            let d = self.expect_vec3(v, Dim::NONE, e.span, Some(k.span))?;
            let d = self.expect_constant(&d, e.span, "a runway direction")?;
            let Some(d) = try_normalize([d[0], d[1], d[2]]) else {
                return Err(self.error(Diagnostic::error(Code::ZeroAxis, "the runway direction has zero length").at(e.span, "zero vector")));
            };
            direction = d;
        }
        let dot = dot(&direction, &up);
        if dot.abs() > 1e-9 {
            let span = props.get("direction").map_or(decl.name_span, |(_, e)| e.span);
            return Err(self.error(
                Diagnostic::error(Code::RunwayGeometry, format!("runway `{}` runs along [{:.4}, {:.4}, {:.4}], which is not level", decl.name, direction[0], direction[1], direction[2]))
                    .at(span, "not perpendicular to the vertical")
                    .note(format!("up (against gravity) is [{}, {}, {}]", up[0], up[1], up[2]))
                    .hint(if planar {
                        "give `direction` perpendicular to gravity: `[1, 0, 0]` for a side view, `[0, 0, 1]` for a front view (the track leaves the plane)"
                    } else {
                        "give `direction` perpendicular to gravity, e.g. `[1, 0, 0]`"
                    }),
            ));
        }
        let mut origin = [0.0; 3];
        if let Some((k, e)) = props.get("origin") {
            let v = self.eval(e, &cx)?;
            let o = self.expect_vec3(v, Dim::LENGTH, e.span, Some(k.span))?;
            let o = self.expect_constant(&o, e.span, "a runway origin")?;
            origin = [o[0], o[1], o[2]];
        }
        let profile = match props.get("profile") {
            None => Profile::Flat,
            Some((_, e)) => self.runway_profile(e, &cx)?,
        };
        let mut features = Vec::new();
        if let Some((_, e)) = props.get("features") {
            let ast::ExprKind::Vector { elems, unit: None } = &e.kind else {
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, "`features` is a list: `[step(at = 10 m, height = 2 cm), …]`")
                        .at(e.span, "not a list"),
                ));
            };
            for f in elems {
                if let Ok(f) = self.runway_feature(f, &cx) {
                    features.push(f);
                }
            }
        }
        let roughness = match props.get("roughness") {
            None => None,
            Some((_, e)) => Some(self.runway_roughness(e, &cx)?),
        };
        let speed = match props.get("speed") {
            None => GroundSpeed::Constant(Dag::ZERO),
            Some((k, e)) => self.ground_speed(e, k.span, &cx)?,
        };
        let cross_slope = match props.get("cross_slope") {
            None => Dag::ZERO,
            Some((k, e)) => self.runway_cross_slope(decl, planar, k.span, e, &cx)?,
        };
        Ok(hir::Runway {
            name: decl.name.clone(),
            span: decl.name_span,
            direction,
            up,
            origin,
            profile,
            features,
            roughness,
            speed,
            cross_slope,
        })
    }

    /// `cross_slope = c`: the transverse slope, the rise per unit distance to the left of the
    /// track (up × direction), dimensionless; constants or parameters. A planar model has no
    /// lateral direction (E0439); a slope steeper than [`STEEP_CROSS_SLOPE`] is W0405.
    fn runway_cross_slope(&mut self, decl: &Decl<'a>, planar: bool, key: Span, e: &ast::Expr, cx: &Cx) -> R<NodeId> {
        if planar {
            return Err(self.error(
                Diagnostic::error(Code::CrossSlopePlanar, format!("runway `{}` has a `cross_slope` in a planar model", decl.name))
                    .at(key, "no lateral direction in the plane")
                    .hint("a planar model's wheels sit in its plane: model the aircraft in space (`free` joint) to roll it on a transverse slope, or leave out `cross_slope`"),
            ));
        }
        let v = self.eval(e, cx)?;
        let c = match v {
            Value::Num(n, d) if d.is_dimensionless() => n,
            other => {
                return Err(self.error(
                    Diagnostic::error(
                        Code::DimensionMismatch,
                        format!("a cross slope is a ratio (rise over width), found {}", other.describe()),
                    )
                    .at(e.span, "not a dimensionless slope")
                    .hint("write the rise per metre across, e.g. `cross_slope = 0.015` for 1.5 %; for an angle θ write `tan(θ)`"),
                ));
            }
        };
        if let Some(x) = self.dag.as_const(c) {
            if !x.is_finite() {
                return Err(self
                    .error(Diagnostic::error(Code::CrossSlopePlanar, "the cross slope is not a finite number").at(e.span, "not finite")));
            }
            if x.abs() > STEEP_CROSS_SLOPE {
                self.error(
                    Diagnostic::warning(Code::SteepCrossSlope, format!("runway `{}` has a cross slope of {:.1} %", decl.name, 100.0 * x))
                        .at(e.span, "steeper than a runway's")
                        .note("runways drain at 1–2 % across (ICAO Annex 14, Vol. I, §3.1: transverse slopes); a value past 5 % is usually a percentage written as a ratio (`1.5` for 1.5 %)")
                        .hint("write the ratio: `cross_slope = 0.015` for 1.5 %"),
                );
            }
        }
        Ok(c)
    }

    fn runway_profile(&mut self, e: &ast::Expr, cx: &Cx) -> R<Profile> {
        if let ast::ExprKind::Path(p) = &e.kind {
            if p.len() == 1 && p[0].name == "flat" {
                return Ok(Profile::Flat);
            }
        }
        let Some(("table", fspan, args)) = call_of(e) else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "a runway profile is `flat` or `table(DISTANCES, ELEVATIONS)`")
                    .at(e.span, "not a profile")
                    .hint("e.g. `profile = table([0, 50, 100] m, [0, 1.5, 0] cm)`, or columns of a file: `table(csv_column(\"r.csv\", \"x\") * 1 ft, csv_column(\"r.csv\", \"h\") * 1 in)`"),
            ));
        };
        let mut a = self.call_args("table", args, fspan, cx)?;
        let (Some(xs), Some(ys)) = (a.take("distance", 0), a.take("elevation", 1)) else {
            return Err(self.error(Diagnostic::error(Code::BadArguments, "`table` needs distances and elevations").at(e.span, "missing")));
        };
        let periodic = match a.take("periodic", 2) {
            None => false,
            Some(v) => match v.value {
                Value::Bool(b) if self.dag.as_const(b).is_some() => self.dag.as_const(b) == Some(1.0),
                _ => {
                    return Err(
                        self.error(Diagnostic::error(Code::TypeMismatch, "`periodic` is `true` or `false`").at(v.span, "not a boolean"))
                    )
                }
            },
        };
        a.finish(self, &["distance".into(), "elevation".into(), "periodic".into()])?;
        let (xs_span, ys_span) = (xs.span, ys.span);
        let x = self.constant_list(xs, Dim::LENGTH, "the profile's distances")?;
        let y = self.constant_list(ys, Dim::LENGTH, "the profile's elevations")?;
        if x.len() != y.len() || x.len() < 2 {
            return Err(self.error(
                Diagnostic::error(
                    Code::LengthMismatch,
                    format!("a profile needs as many elevations as distances, at least 2 (found {} and {})", x.len(), y.len()),
                )
                .at(ys_span, "elevations")
                .also(xs_span, "distances"),
            ));
        }
        self.expect_increasing(&x, xs_span, "the runway profile's distances", "list the stations in order along the runway, each once")?;
        if periodic {
            let (first, last) = (y[0], y[y.len() - 1]);
            if x.len() < 3 || (first - last).abs() > 1e-9 * (1.0 + first.abs()) {
                return Err(self.error(
                    Diagnostic::error(
                        Code::RunwayGeometry,
                        format!("a periodic profile must end at the elevation it starts at ({first} m and {last} m)"),
                    )
                    .at(ys_span, "first and last elevations differ")
                    .hint("repeat the first elevation at the end: the last distance is one period from the first (at least 3 points)"),
                ));
            }
        }
        Ok(Profile::Table { distance: x, elevation: y, periodic })
    }

    fn runway_feature(&mut self, e: &ast::Expr, cx: &Cx) -> R<Feature> {
        let kinds = ["step", "ramp", "cycloid_bump", "cycloid_ramp", "one_cosine"];
        let Some((name, fspan, args)) = call_of(e) else {
            return Err(self.error(
                Diagnostic::error(
                    Code::TypeMismatch,
                    "a runway feature is a call such as `cycloid_bump(start = 40 m, length = 2 m, height = 10 cm)`",
                )
                .at(e.span, "not a feature")
                .note(format!("features: {}", kinds.join(", "))),
            ));
        };
        let kind = match name {
            "step" => FeatureKind::Step,
            "ramp" => FeatureKind::Ramp,
            "cycloid_bump" => FeatureKind::CycloidBump,
            "cycloid_ramp" => FeatureKind::CycloidRamp,
            "one_cosine" => FeatureKind::OneCosine,
            other => {
                let hint = crate::diag::did_you_mean(other, kinds.iter().copied()).map(|s| format!("did you mean `{s}`?"));
                return Err(self.error(
                    Diagnostic::error(Code::UnknownKind, format!("unknown runway feature `{other}`"))
                        .at(fspan, "unknown feature")
                        .note(format!("features: {}", kinds.join(", ")))
                        .maybe_hint(hint),
                ));
            }
        };
        let mut a = self.call_args(name, args, fspan, cx)?;
        let step = kind == FeatureKind::Step;
        let start = self.arg_scalar(&mut a, if step { "at" } else { "start" }, 0, Dim::LENGTH)?;
        let (length, height) = if step {
            (None, self.arg_scalar(&mut a, "height", 1, Dim::LENGTH)?)
        } else {
            (self.arg_scalar(&mut a, "length", 1, Dim::LENGTH)?, self.arg_scalar(&mut a, "height", 2, Dim::LENGTH)?)
        };
        let params: Vec<String> =
            if step { vec!["at".into(), "height".into()] } else { vec!["start".into(), "length".into(), "height".into()] };
        a.finish(self, &params)?;
        let (Some((start, _)), Some((height, _))) = (start, height) else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("`{name}` needs {}", params.join(", ")))
                    .at(e.span, "missing arguments")
                    .hint(if step {
                        "e.g. `step(at = 40 m, height = 2 cm)`"
                    } else {
                        "e.g. `cycloid_bump(start = 40 m, length = 2 m, height = 10 cm)`"
                    }),
            ));
        };
        let length = match length {
            Some((l, ls)) => {
                if self.dag.as_const(l).is_some_and(|v| v <= 0.0) {
                    return Err(self.error(
                        Diagnostic::error(Code::NegativeCoefficient, format!("the length of a `{name}` must be positive"))
                            .at(ls, "not positive"),
                    ));
                }
                l
            }
            None if step => Dag::ONE,
            None => {
                return Err(self.error(Diagnostic::error(Code::BadArguments, format!("`{name}` needs a `length`")).at(e.span, "no length")));
            }
        };
        Ok(Feature { kind, start, length, height })
    }

    fn runway_roughness(&mut self, e: &ast::Expr, cx: &Cx) -> R<crate::ground::roughness::RoughnessSpec> {
        use crate::ground::roughness::{Roughness, RoughnessSpec, ISO8608_REFERENCE_FREQUENCY, ISO8608_WAVINESS};
        let Some(("psd", fspan, args)) = call_of(e) else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "roughness is `psd(s0 = …, length = …, n_min = …, n_max = …)`")
                    .at(e.span, "not a roughness")
                    .hint("e.g. `roughness = psd(s0 = 16e-6 m^3, length = 2000 m, n_min = 0.01 /m, n_max = 2 /m, seed = 7)` (ISO 8608 class B)"),
            ));
        };
        let mut a = self.call_args("psd", args, fspan, cx)?;
        let num = |el: &mut Self, a: &mut Args, name: &str, pos: usize, dim: Dim| -> R<Option<f64>> {
            match el.arg_scalar(a, name, pos, dim)? {
                None => Ok(None),
                Some((n, sp)) => Ok(Some(el.expect_constant(&[n], sp, &format!("`{name}` of `psd`"))?[0])),
            }
        };
        let s0 = num(self, &mut a, "s0", 0, PSD_DISPLACEMENT)?;
        let length = num(self, &mut a, "length", 1, Dim::LENGTH)?;
        let n_min = num(self, &mut a, "n_min", 2, WAVENUMBER)?;
        let n_max = num(self, &mut a, "n_max", 3, WAVENUMBER)?;
        let waviness = num(self, &mut a, "waviness", 4, Dim::NONE)?.unwrap_or(ISO8608_WAVINESS);
        let n0 = num(self, &mut a, "n0", 5, WAVENUMBER)?.unwrap_or(ISO8608_REFERENCE_FREQUENCY);
        let seed = num(self, &mut a, "seed", 6, Dim::NONE)?.unwrap_or(1.0);
        a.finish(self, &["s0", "length", "n_min", "n_max", "waviness", "n0", "seed"].map(String::from))?;
        let (Some(s0), Some(length), Some(n_min), Some(n_max)) = (s0, length, n_min, n_max) else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "`psd` needs `s0`, `length`, `n_min` and `n_max`")
                    .at(e.span, "missing arguments")
                    .hint("s0: the PSD at n0 (m^3), length: the distance synthesized, n_min, n_max: the wave-number band (/m)"),
            ));
        };
        if seed < 0.0 || seed.fract() != 0.0 || seed > 9.0e15 {
            return Err(self.error(Diagnostic::error(Code::BadFunctionArgument, "`seed` is a whole number ≥ 0").at(e.span, "bad seed")));
        }
        let spec = RoughnessSpec { s0, n0, waviness, n_min, n_max, length, seed: seed as u64 };
        if let Err(err) = Roughness::new(spec) {
            return Err(
                self.error(Diagnostic::error(Code::BadFunctionArgument, format!("invalid roughness: {err}")).at(e.span, "this PSD"))
            );
        }
        let samples = length * 16.0 * n_max;
        if samples > 4.0e6 {
            return Err(self.error(
                Diagnostic::error(
                    Code::BadFunctionArgument,
                    format!("the roughness needs {samples:.0} samples (16 per shortest wavelength over its length)"),
                )
                .at(e.span, "too fine or too long")
                .hint("the limit is 4 million: shorten `length` or lower `n_max`"),
            ));
        }
        Ok(spec)
    }

    pub(super) fn ground_speed(&mut self, e: &ast::Expr, key: Span, cx: &Cx) -> R<GroundSpeed> {
        if let Some(("profile", fspan, args)) = call_of(e) {
            let mut a = self.call_args("profile", args, fspan, cx)?;
            let (Some(ts), Some(vs)) = (a.take("time", 0), a.take("speed", 1)) else {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, "`profile` needs times and speeds")
                        .at(e.span, "e.g. `profile([0, 35, 55] s, [0, 170, 0] kn)`"),
                ));
            };
            a.finish(self, &["time".into(), "speed".into()])?;
            let (ts_span, vs_span) = (ts.span, vs.span);
            let t = self.constant_list(ts, Dim::TIME, "the speed profile's times")?;
            let v = self.constant_list(vs, Dim::VELOCITY, "the speed profile's speeds")?;
            if t.len() != v.len() || t.is_empty() {
                return Err(self.error(
                    Diagnostic::error(
                        Code::LengthMismatch,
                        format!("a speed profile needs as many speeds as times (found {} and {})", t.len(), v.len()),
                    )
                    .at(vs_span, "speeds")
                    .also(ts_span, "times"),
                ));
            }
            if t[0] != 0.0 {
                return Err(self.error(
                    Diagnostic::error(Code::GroundSpeedBackwards, format!("a speed profile starts at t = 0 s, not {} s", t[0]))
                        .at(ts_span, "first time")
                        .hint("give the speed at 0 s first"),
                ));
            }
            if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
                return Err(self.error(
                    Diagnostic::error(
                        Code::GroundSpeedBackwards,
                        format!("the speed profile runs backwards in time: {} s follows {} s", t[k], t[k - 1]),
                    )
                    .at(ts_span, "times must increase")
                    .hint("list the times in increasing order, each once"),
                ));
            }
            if let Some(k) = v.iter().position(|x| *x < 0.0) {
                return Err(self.error(
                    Diagnostic::error(
                        Code::GroundSpeedBackwards,
                        format!("the ground speed {} m/s at {} s is negative: the runway would run backwards", v[k], t[k]),
                    )
                    .at(vs_span, "negative speed")
                    .hint("ground speeds are ≥ 0; turn the runway round with `direction` to roll the other way"),
                ));
            }
            return Ok(GroundSpeed::Profile { time: t, speed: v });
        }
        let v = self.eval(e, cx)?;
        let n = self.expect_scalar(v, Dim::VELOCITY, e.span, Some(key))?;
        self.expect_static(&[n], e.span, "the ground speed")?;
        if self.dag.as_const(n).is_some_and(|x| x < 0.0) {
            return Err(self.error(
                Diagnostic::error(Code::GroundSpeedBackwards, "the ground speed is negative: the runway would run backwards")
                    .at(e.span, "negative")
                    .hint("ground speeds are ≥ 0; turn the runway round with `direction` to roll the other way"),
            ));
        }
        Ok(GroundSpeed::Constant(n))
    }
}
