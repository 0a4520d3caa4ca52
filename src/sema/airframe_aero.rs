//! Elaboration of `aerodynamics NAME(BODY_OR_POINT) { … }`: the lift, drag and pitching
//! moment of an airframe from coefficient laws over the angle of attack, at a reference point
//! (the loads are built in `formulate::airframe_aero`; the body is checked in lowering, where
//! it is known to be rigid).
//!
//! ```text
//! aerodynamics wing(centre.reference) {
//!     area = 120 m^2, chord = 8 m, density = 1.225 kg/m^3
//!     cl = 0.3 + 5.5 * alpha / 1 rad        // or spline(alpha, [...] deg, [...])
//!     cd = 0.02, cm = -0.05
//!     wind = [0, 0, 0] m/s, runway = rwy     // the air is still over the runway
//! }
//! ```

use super::eval::{Cx, Elaborator, R};
use super::hir::{self, AirframeField, BodyRef, Measure, PointRef, Space};
use super::model::{Decl, Props};
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::eqn::{Dag, NodeId, Var};
use crate::kinds::num::try_normalize;
use crate::syntax::ast::{self, Stmt, StmtKind};

/// The keys of an `aerodynamics` block.
pub const AIRFRAME_KEYS: &[&str] = &["area", "chord", "density", "cl", "cd", "cm", "wind", "runway", "forward", "up"];

/// ISA sea-level air density \[kg/m³\] (ISO 2533:1975), the default `density`.
pub const SEA_LEVEL_DENSITY: f64 = 1.225;

/// The fields of an `aerodynamics` element in outputs.
const FIELDS: &[(&str, AirframeField)] = &[
    ("lift", AirframeField::Lift),
    ("drag", AirframeField::Drag),
    ("moment", AirframeField::Moment),
    ("alpha", AirframeField::Alpha),
    ("q", AirframeField::DynamicPressure),
    ("airspeed", AirframeField::Airspeed),
];

/// Mass per volume.
const DENSITY: Dim = Dim { length: -3, mass: 1, ..Dim::NONE };
/// Force per area.
pub const PRESSURE: Dim = Dim { length: -1, mass: 1, time: -2, ..Dim::NONE };
const AREA: Dim = Dim { length: 2, ..Dim::NONE };

/// The dimension of a field.
pub fn field_dim(f: AirframeField) -> Dim {
    match f {
        AirframeField::Lift | AirframeField::Drag => Dim::FORCE,
        AirframeField::Moment => Dim::TORQUE,
        AirframeField::Alpha => Dim::ANGLE,
        AirframeField::DynamicPressure => PRESSURE,
        AirframeField::Airspeed => Dim::VELOCITY,
        AirframeField::Force(_) => Dim::FORCE,
    }
}

impl<'a> Elaborator<'a> {
    /// The elaborated `aerodynamics` element `i`.
    pub fn airframe(&mut self, m: usize, i: usize) -> R<hir::Airframe> {
        self.lazily(m, i, |st| &mut st.airframes, |el, decl| el.airframe_inner(m, i, decl))
    }

    fn airframe_inner(&mut self, m: usize, i: usize, decl: &Decl<'a>) -> R<hir::Airframe> {
        let StmtKind::Aerodynamics { args, body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
        let stmts: &'a [Stmt] = &body.stmts;
        self.only_properties(stmts, "aerodynamics");
        let at = self.airframe_reference(decl, args, &cx)?;
        let props = self.props_in("an aerodynamics element", stmts, &[], AIRFRAME_KEYS, &cx);
        let positive = |el: &mut Self, key: &str, dim: Dim, required: bool, default: Option<f64>| -> R<NodeId> {
            let Some((k, e)) = props.get(key) else {
                if let Some(d) = default {
                    return Ok(el.dag.constant(d));
                }
                if required {
                    return Err(el.error(
                        Diagnostic::error(Code::MissingProperty, format!("aerodynamics element `{}` has no `{key}`", decl.name))
                            .at(decl.name_span, format!("`{key}` missing"))
                            .hint(match key {
                                "area" => "give the reference area S of the coefficients: `area = 120 m^2` (the wing area)",
                                _ => "give the reference chord c of the moment coefficient: `chord = 8 m` (the mean aerodynamic chord)",
                            }),
                    ));
                }
                return Ok(Dag::ZERO);
            };
            let v = el.eval(e, &cx)?;
            let n = el.expect_scalar(v, dim, e.span, Some(k.span))?;
            if key == "density" {
                if el.dag.depends_on(&[n], |v| !matches!(v, Var::P(_) | Var::Time)) {
                    return Err(el.error(
                        Diagnostic::error(Code::StateDependent, "the air density must not depend on the motion")
                            .at(e.span, "depends on a state or a measurement")
                            .hint("the density is a function of time and parameters (an altitude schedule is a `param` or a table of `t`)"),
                    ));
                }
            } else {
                el.expect_static(&[n], e.span, &format!("an aerodynamics element's `{key}`"))?;
            }
            if let Some(x) = el.dag.as_const(n) {
                if !(x > 0.0 && x.is_finite()) {
                    return Err(el.error(
                        Diagnostic::error(Code::AirframeReference, format!("`{key}` of aerodynamics element `{}` is {x}", decl.name))
                            .at(e.span, "must be positive")
                            .hint(
                                "the coefficients are per ½ρV²·S (and ·c for the moment): the area, the chord and the density are positive",
                            ),
                    ));
                }
            }
            Ok(n)
        };
        let area = positive(self, "area", AREA, true, None)?;
        let chord = positive(self, "chord", Dim::LENGTH, props.get("cm").is_some(), None)?;
        let density = positive(self, "density", DENSITY, false, Some(SEA_LEVEL_DENSITY))?;
        let alpha = self.measure_var(m, Measure::Airframe { element: i, field: AirframeField::Alpha });
        let cl = self.airframe_coefficient(m, i, decl, &props, "cl", alpha, &cx)?;
        let cd = self.airframe_coefficient(m, i, decl, &props, "cd", alpha, &cx)?;
        let cm = self.airframe_coefficient(m, i, decl, &props, "cm", alpha, &cx)?;
        if props.get("cl").is_none() && props.get("cd").is_none() && props.get("cm").is_none() {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("aerodynamics element `{}` has no coefficients", decl.name))
                    .at(decl.name_span, "no `cl`, `cd` or `cm`")
                    .hint("give the lift coefficient over the angle of attack, e.g. `cl = 0.3 + 5.5 * alpha / 1 rad` or `cl = spline(alpha, [-4, 0, 8, 12] deg, [-0.1, 0.3, 1.1, 1.3])`"),
            ));
        }
        let wind = match props.get("wind") {
            None => [Dag::ZERO; 3],
            Some((k, e)) => {
                let v = self.eval(e, &cx)?;
                let w = self.expect_vec3(v, Dim::VELOCITY, e.span, Some(k.span))?;
                if self.dag.depends_on(&w, |v| !matches!(v, Var::P(_) | Var::Time)) {
                    return Err(self.error(
                        Diagnostic::error(Code::StateDependent, "the wind must not depend on the motion")
                            .at(e.span, "depends on a state or a measurement")
                            .hint("the wind is the air's velocity over the ground, a function of time and parameters: e.g. `wind = [-10 m/s, 0 m/s, 0 m/s]` (a headwind)"),
                    ));
                }
                w
            }
        };
        let runway = match props.get("runway") {
            None => None,
            Some((k, e)) => match self.eval(e, &cx)? {
                Value::Entity(Entity::Runway(r)) => {
                    self.runway(m, r)?;
                    Some(r)
                }
                other => {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::WrongKind,
                            format!("`runway` of an aerodynamics element is a runway, found {}", other.describe()),
                        )
                        .at(e.span, "not a runway")
                        .also(k.span, "the air is still over this runway")
                        .hint("name the runway the aircraft rolls on: the air moves with it at the ground speed"),
                    ))
                }
            },
        };
        let (forward, up) = self.airframe_axes(m, decl, &props, &cx)?;
        Ok(hir::Airframe { name: decl.name.clone(), span: decl.name_span, at, area, chord, density, cl, cd, cm, wind, runway, forward, up })
    }

    /// The reference point: a body (its origin) or a point of a body, not of the ground.
    fn airframe_reference(&mut self, decl: &Decl<'a>, args: &'a [ast::Arg], cx: &Cx) -> R<PointRef> {
        let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        if positional.len() != 1 || args.iter().any(|a| a.name.is_some()) {
            let span = args.first().map_or(decl.name_span, |a| a.value.span.to(args[args.len() - 1].value.span));
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "`aerodynamics NAME(…)` takes the reference point")
                    .at(span, "e.g. `aerodynamics wing(airframe)` or `aerodynamics wing(airframe.mac_quarter)`"),
            ));
        }
        let e = &positional[0].value;
        let at = match self.eval(e, cx)? {
            Value::Point(p) => p,
            Value::Entity(Entity::Body(b)) => PointRef { body: b, offset: [Dag::ZERO; 3] },
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::WrongKind, format!("the reference point is a body or a point, found {}", other.describe()))
                        .at(e.span, "not a point"),
                ))
            }
        };
        if at.body == BodyRef::Ground {
            return Err(self.error(
                Diagnostic::error(Code::AirframeBody, format!("aerodynamics element `{}` is on the ground", decl.name))
                    .at(e.span, "a point of the ground")
                    .hint("put the reference point on the airframe body the loads act on"),
            ));
        }
        Ok(at)
    }

    /// A coefficient law `key = …` over `alpha`, joint states, states, `t` and parameters
    /// (zero when not given); for `cl`, W0404 when it falls with α at α = 0.
    #[allow(clippy::too_many_arguments)]
    fn airframe_coefficient(
        &mut self,
        m: usize,
        i: usize,
        decl: &Decl<'a>,
        props: &Props<'a>,
        key: &str,
        alpha: NodeId,
        cx: &Cx,
    ) -> R<NodeId> {
        let Some((k, e)) = props.get(key) else { return Ok(Dag::ZERO) };
        let me = Measure::Airframe { element: i, field: AirframeField::Alpha };
        let alpha_var = Var::Measure(self.models[m].measure_index[&me]);
        let mut lcx = cx.clone();
        lcx.measure_model = Some(m);
        lcx.env.push(("alpha".into(), Value::Num(alpha, Dim::ANGLE)));
        let v = self.eval(e, &lcx)?;
        let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
        let measures = self.models[m].measures.clone();
        let ok = !self.dag.depends_on(&[n], |v| match v {
            Var::Measure(k) => {
                let mk = measures[k as usize];
                !(mk == me || matches!(mk, Measure::Coordinate { .. } | Measure::Rate { .. }))
            }
            _ => false,
        });
        if !ok {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, "an aerodynamic coefficient may depend only on `alpha`, joint states and states")
                    .at(e.span, "uses another measurement of the motion")
                    .hint("write the coefficient over the angle of attack `alpha` (a flap setting as a `param` or a joint coordinate), e.g. `cl = spline(alpha, [-4, 0, 8, 12] deg, [-0.1, 0.3, 1.1, 1.3])`"),
            ));
        }
        if key == "cl" && self.dag.depends_on(&[n], |v| v == alpha_var) {
            // The lift-curve slope at α = 0, where it is a number (a table, a linear law with
            // constant coefficients): a lift that falls as α grows makes the airframe
            // statically unstable in heave and is a mistyped table more often than not. (A
            // zero slope is not warned about: an even law such as C_L0 cos α is deliberate.)
            let slope = crate::eqn::deriv::partial(&mut self.dag, &[n], alpha_var)[0];
            let slope = self.dag.substitute(&[slope], |v| (v == alpha_var).then_some(Dag::ZERO))[0];
            if let Some(s) = self.dag.as_const(slope) {
                if s < 0.0 {
                    self.error(
                        Diagnostic::warning(
                            Code::LiftNotIncreasing,
                            format!(
                                "the lift coefficient of aerodynamics element `{}` falls as the angle of attack grows at α = 0 (dCL/dα = {s} /rad)",
                                decl.name
                            ),
                        )
                        .at(e.span, "lift falls as α grows")
                        .hint("below the stall the lift rises with α (thin-airfoil theory: 2π per radian): check the order of the table's values or the sign of the slope"),
                    );
                }
            }
        }
        Ok(n)
    }

    /// The airframe's forward and up axes in the body's axes: given, or x and the model's up
    /// (z; y in a planar model).
    fn airframe_axes(&mut self, m: usize, decl: &Decl<'a>, props: &Props<'a>, cx: &Cx) -> R<([f64; 3], [f64; 3])> {
        let planar = self.models[m].space == Space::Planar;
        let axis = |el: &mut Self, key: &str, default: [f64; 3]| -> R<([f64; 3], Option<crate::source::Span>)> {
            let Some((k, e)) = props.get(key) else { return Ok((default, None)) };
            let v = el.eval(e, cx)?;
            let a = el.expect_vec3(v, Dim::NONE, e.span, Some(k.span))?;
            let a = el.expect_constant(&a, e.span, "an airframe axis")?;
            match try_normalize([a[0], a[1], a[2]]) {
                Some(a) => Ok((a, Some(e.span))),
                None => Err(el.error(
                    Diagnostic::error(Code::AirframeAxes, format!("the `{key}` axis of aerodynamics element `{}` is zero", decl.name))
                        .at(e.span, "zero vector"),
                )),
            }
        };
        let (forward, fs) = axis(self, "forward", [1.0, 0.0, 0.0])?;
        let (up, us) = axis(self, "up", if planar { [0.0, 1.0, 0.0] } else { [0.0, 0.0, 1.0] })?;
        let dot = forward[0] * up[0] + forward[1] * up[1] + forward[2] * up[2];
        if dot.abs() > 1e-9 {
            let span = us.or(fs).unwrap_or(decl.name_span);
            return Err(self.error(
                Diagnostic::error(
                    Code::AirframeAxes,
                    format!("the `forward` and `up` axes of aerodynamics element `{}` are not perpendicular", decl.name),
                )
                .at(span, format!("forward · up = {dot}"))
                .hint("forward is the airframe's reference line (α = 0 along it), up the direction of positive lift at α = 0: perpendicular body axes"),
            ));
        }
        if planar && (forward[2] != 0.0 || up[2] != 0.0) {
            return Err(self.error(
                Diagnostic::error(Code::AirframeAxes, format!("the axes of aerodynamics element `{}` leave the plane", decl.name))
                    .at(us.or(fs).unwrap_or(decl.name_span), "a z component in a planar model")
                    .hint("in a planar model forward and up lie in the x–y plane; the pitch axis is z"),
            ));
        }
        Ok((forward, up))
    }

    /// `NAME.lift`, `.drag`, `.moment`, `.alpha`, `.q`, `.airspeed` of an aerodynamics element.
    pub fn airframe_field(&mut self, m: usize, a: usize, field: &ast::Ident, cx: &Cx) -> R<Value> {
        let _ = self.airframe(m, a)?;
        if field.name == "force" {
            return self.measure_vector(cx, field.span, Dim::FORCE, false, |comp| Measure::Airframe {
                element: a,
                field: AirframeField::Force(comp),
            });
        }
        let Some((_, f)) = FIELDS.iter().find(|(n, _)| *n == field.name) else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownField, format!("an aerodynamics element has no field `{}`", field.name))
                    .at(field.span, "unknown field")
                    .maybe_hint(did_you_mean(&field.name, FIELDS.iter().map(|(n, _)| *n)).map(|s| format!("did you mean `{s}`?")))
                    .note("its fields are `lift`, `drag` (N), `moment` (N·m, nose-up), `alpha` (rad), `q` (Pa), `airspeed` (m/s) and `force` (N, world axes)"),
            ));
        };
        self.measure_value(Measure::Airframe { element: a, field: *f }, field.span, cx)
    }
}
