//! Elaboration of `contact` declarations: a tire on a runway (aircraft ground operations).
//!
//! ```text
//! contact tire: wheel(BODY_OR_POINT, RUNWAY) {
//!     radius = 0.6 m, stiffness = 2e7 N/m, damping = 0 N*s/m    // or force = f(deflection, deflection_rate)
//!     restitution = 0.3                                          // impulsive touch-down
//!     friction = coulomb(slip, mu = 0.8)                         // μ over the slip ratio (std::tire)
//!     axle = [0, 1, 0], side_friction = 5 * slip_angle / 1 rad   // side force (spatial)
//! }
//! ```

use super::eval::{Cx, Elaborator, R};
use super::hir::{self, BodyRef, Measure, PointRef, Space};
use super::model::{Decl, Props};
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{Code, Diagnostic};
use crate::eqn::{Dag, NodeId};
use crate::kinds::num::try_normalize;
use crate::source::Span;
use crate::syntax::ast::{self, Stmt, StmtKind};

impl<'a> Elaborator<'a> {
    /// The elaborated contact `i`.
    pub fn contact(&mut self, m: usize, i: usize) -> R<hir::Contact> {
        self.lazily(m, i, |st| &mut st.contacts, |el, decl| el.contact_inner(m, i, decl))
    }

    fn contact_inner(&mut self, m: usize, ci: usize, decl: &Decl<'a>) -> R<hir::Contact> {
        let StmtKind::Contact { kind, args, args_span, body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        self.only_properties(stmts, "contact");
        let (wheel, runway) = self.contact_ends(m, decl, kind, args, *args_span, &cx)?;
        let props = self.props_in("a contact", stmts, &[], CONTACT_KEYS, &cx);
        let vertical = match props.get("along") {
            None => false,
            Some((_, e)) => match &e.kind {
                ast::ExprKind::Path(p) if p.len() == 1 && p[0].name == "normal" => false,
                ast::ExprKind::Path(p) if p.len() == 1 && p[0].name == "vertical" => true,
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "`along` is `normal` or `vertical`")
                            .at(e.span, "not a direction")
                            .hint("`normal`: the force along the runway's normal (default); `vertical`: along the vertical through the wheel centre, as seeds 000 and 001"),
                    ))
                }
            },
        };
        let scalar = |el: &mut Self, key: &str, dim: Dim| -> R<Option<(NodeId, Span)>> {
            let Some((k, e)) = props.get(key) else { return Ok(None) };
            let v = el.eval(e, &cx)?;
            let n = el.expect_scalar(v, dim, e.span, Some(k.span))?;
            el.expect_static(&[n], e.span, &format!("a contact's `{key}`"))?;
            if el.dag.as_const(n).is_some_and(|x| x < 0.0) {
                return Err(el.error(
                    Diagnostic::error(Code::NegativeCoefficient, format!("`{key}` of contact `{}` is negative", decl.name))
                        .at(e.span, "negative"),
                ));
            }
            Ok(Some((n, e.span)))
        };
        let radius = scalar(self, "radius", Dim::LENGTH)?.map_or(Dag::ZERO, |x| x.0);
        let stiffness = scalar(self, "stiffness", Dim::STIFFNESS)?;
        let damping = scalar(self, "damping", Dim::DAMPING)?;
        let law = self.contact_law(m, ci, &props, stiffness, damping, &cx)?;
        let restitution = self.contact_restitution(&props, &cx)?;
        if law.is_none() && restitution.is_none() {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("contact `{}` has neither a force law nor a restitution", decl.name))
                    .at(decl.name_span, "no `stiffness`, `force` or `restitution`")
                    .hint("give the tire's `stiffness` (and `damping`) or `force = …` for a compliant contact, `restitution` for an impulsive one, or both"),
            ));
        }
        let friction =
            self.contact_friction(m, decl, &props, law, "friction", ("slip", Measure::ContactSlip { contact: ci }, Dim::NONE), &cx)?;
        let axle = self.contact_axle(m, decl, &props, &cx)?;
        let side = ("slip_angle", Measure::ContactSlipAngle { contact: ci }, Dim::ANGLE);
        let side_friction = self.contact_friction(m, decl, &props, law, "side_friction", side, &cx)?;
        let rolling_resistance = scalar(self, "rolling_resistance", Dim::NONE)?;
        let low_speed = scalar(self, "low_speed", Dim::VELOCITY)?;
        let needs_friction: &[&str] = if side_friction.is_some() { &["rolling_resistance"] } else { &["rolling_resistance", "low_speed"] };
        if friction.is_none() {
            if let Some((k, _)) = needs_friction.iter().find_map(|k| props.get(k)) {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("contact `{}` has `{}` but no `friction`", decl.name, k.name))
                        .at(k.span, "needs a friction law")
                        .hint("give the tire's friction coefficient over the slip ratio, e.g. `friction = coulomb(slip, mu = 0.8)` (use std::tire::coulomb)"),
                ));
            }
        }
        let low_speed = match low_speed {
            Some((n, sp)) if self.dag.as_const(n) == Some(0.0) => {
                return Err(self.error(
                    Diagnostic::error(Code::NegativeCoefficient, format!("`low_speed` of contact `{}` is zero", decl.name))
                        .at(sp, "must be positive")
                        .hint("the slip ratio is taken over max(forward speed, low_speed); 1 m/s is MF-Tyre's VXLOW"),
                ))
            }
            Some((n, _)) => n,
            None => self.dag.constant(DEFAULT_LOW_SPEED),
        };
        let rolling_resistance = rolling_resistance.map_or(Dag::ZERO, |x| x.0);
        Ok(hir::Contact {
            name: decl.name.clone(),
            span: decl.name_span,
            wheel,
            runway,
            radius,
            law,
            restitution,
            vertical,
            friction,
            rolling_resistance,
            low_speed,
            axle,
            side_friction,
        })
    }

    /// A friction coefficient of `key = …` (`friction`: μ(κ) over `slip`, the longitudinal
    /// slip ratio; `side_friction`: μ_y(α) over `slip_angle`), an expression of its slip, `t`,
    /// parameters and joint states; it needs a force law (the normal force it multiplies).
    #[allow(clippy::too_many_arguments)]
    fn contact_friction(
        &mut self,
        m: usize,
        decl: &Decl<'a>,
        props: &Props<'a>,
        law: Option<NodeId>,
        key: &str,
        (local, measure, dim): (&str, Measure, Dim),
        cx: &Cx,
    ) -> R<Option<NodeId>> {
        let Some((k, e)) = props.get(key) else { return Ok(None) };
        if law.is_none() {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("contact `{}` has `{key}` but no force law", decl.name))
                    .at(k.span, "friction needs the normal force")
                    .hint("a rigid contact's normal force is an impulse only; give the tire's `stiffness` or `force = …`"),
            ));
        }
        let slip = self.measure_var(m, measure);
        let slip_var = crate::eqn::Var::Measure(self.models[m].measure_index[&measure]);
        let mut lcx = cx.clone();
        lcx.measure_model = Some(m);
        lcx.env.push((local.into(), Value::Num(slip, dim)));
        let v = self.eval(e, &lcx)?;
        let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
        let measures = self.models[m].measures.clone();
        let ok = !self.dag.depends_on(&[n], |v| match v {
            crate::eqn::Var::Measure(k) => {
                let mk = measures[k as usize];
                !(mk == measure || matches!(mk, Measure::Coordinate { .. } | Measure::Rate { .. }))
            }
            _ => false,
        });
        if !ok {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, format!("a friction coefficient may depend only on `{local}` and joint states"))
                    .at(e.span, "uses another measurement of the motion")
                    .hint(format!("write μ over `{local}`, e.g. `coulomb({local}, mu = 0.8)` or `magic_formula({local}, b = 10, c = 1.9, d = 1, e = 0.97)` from std::tire")),
            ));
        }
        if !self.dag.depends_on(&[n], |v| v == slip_var) {
            self.error(
                Diagnostic::warning(
                    Code::FrictionWithoutSlip,
                    format!("the `{key}` of contact `{}` does not depend on `{local}`", decl.name),
                )
                .at(e.span, "the same force whichever way the tire slides")
                .hint(format!("friction opposes the sliding: write `coulomb({local}, mu = …)` (std::tire) for a constant coefficient")),
            );
            return Ok(Some(n));
        }
        // A law that pulls the tire along its slip feeds energy in: check it where it is a
        // number, at a sliding slip of −1 (a locked wheel) and +1.
        for kappa in [-1.0, 1.0] {
            let at = self.dag.constant(kappa);
            let x = self.dag.substitute(&[n], |v| (v == slip_var).then_some(at))[0];
            if let Some(mu) = self.dag.as_const(x) {
                if mu * kappa < 0.0 || !mu.is_finite() {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::NegativeCoefficient,
                            format!(
                                "the friction coefficient of contact `{}` is {mu} at {local} {kappa}: it pushes the sliding tire along",
                                decl.name
                            ),
                        )
                        .at(e.span, "friction of the wrong sign")
                        .hint(if local == "slip" {
                            "μ(κ) has the sign of the slip ratio κ: it opposes the sliding (a locked wheel, κ = −1, is dragged back)"
                        } else {
                            "μ_y(α) has the sign of the slip angle α: it opposes the sliding (a tire sliding to its left, α > 0, is pushed right)"
                        }),
                    ));
                }
            }
        }
        Ok(Some(n))
    }

    /// The wheel's spin axis `axle = [x, y, z]` in its body's axes (a unit vector; spatial
    /// models only), and the side friction that needs it.
    fn contact_axle(&mut self, m: usize, decl: &Decl<'a>, props: &Props<'a>, cx: &Cx) -> R<Option<[f64; 3]>> {
        let Some((k, e)) = props.get("axle") else {
            if let Some((k, _)) = props.get("side_friction") {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("contact `{}` has `side_friction` but no `axle`", decl.name))
                        .at(k.span, "the side force needs the wheel's heading")
                        .hint("give the wheel's spin axis in its body's axes, e.g. `axle = [0, 1, 0]` (pointing to the wheel's left)"),
                ));
            }
            return Ok(None);
        };
        if self.models[m].space == Space::Planar {
            return Err(self.error(
                Diagnostic::error(Code::NotPlanar, format!("contact `{}` gives an `axle` in a planar model", decl.name))
                    .at(k.span, "the axle of a planar wheel is z")
                    .hint("in a planar model the wheel turns about z and the tire has no side force: leave out `axle` and `side_friction`"),
            ));
        }
        let v = self.eval(e, cx)?;
        let a = self.expect_vec3(v, Dim::NONE, e.span, Some(k.span))?;
        let a = self.expect_constant(&a, e.span, "a wheel's axle")?;
        match try_normalize([a[0], a[1], a[2]]) {
            Some(a) => Ok(Some(a)),
            None => Err(self.error(Diagnostic::error(Code::ZeroAxis, "the axle of a wheel has zero length").at(e.span, "zero vector"))),
        }
    }

    /// The wheel centre and the runway of `wheel(centre, runway)`: a point off the ground, and a runway of the model.
    fn contact_ends(
        &mut self,
        m: usize,
        decl: &Decl<'a>,
        kind: &ast::Ident,
        args: &[ast::Arg],
        args_span: Span,
        cx: &Cx,
    ) -> R<(PointRef, usize)> {
        if kind.name != "wheel" {
            return Err(self.error(
                Diagnostic::error(Code::UnknownKind, format!("unknown contact kind `{}`", kind.name))
                    .at(kind.span, "unknown kind")
                    .hint("write `contact NAME: wheel(BODY_OR_POINT, RUNWAY) { … }` (a point contact is a wheel of radius 0)"),
            ));
        }
        let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        if positional.len() != 2 || args.iter().any(|a| a.name.is_some()) {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "`wheel(…)` takes the wheel centre and the runway")
                    .at(args_span, "e.g. `wheel(gear_l, strip)` or `wheel(gear_l.axle, strip)`"),
            ));
        }
        let wheel = match self.eval(&positional[0].value, cx)? {
            Value::Point(p) => p,
            Value::Entity(Entity::Body(b)) => PointRef { body: b, offset: [Dag::ZERO; 3] },
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::WrongKind, format!("the wheel centre is a body or a point, found {}", other.describe()))
                        .at(positional[0].value.span, "not a point"),
                ))
            }
        };
        if wheel.body == BodyRef::Ground {
            return Err(self.error(
                Diagnostic::error(
                    Code::ContactUnreachable,
                    format!("contact `{}` is on the ground, which cannot reach the runway", decl.name),
                )
                .at(positional[0].value.span, "a point of the ground")
                .hint("put the wheel on the body that carries it (the gear's wheel body)"),
            ));
        }
        let runway = match self.eval(&positional[1].value, cx)? {
            Value::Entity(Entity::Runway(r)) => r,
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::WrongKind, format!("the second argument of `wheel` is a runway, found {}", other.describe()))
                        .at(positional[1].value.span, "not a runway")
                        .hint("declare `runway NAME { … }` in the model and name it here"),
                ))
            }
        };
        self.runway(m, runway)?;
        Ok((wheel, runway))
    }

    /// The contact's force law: `force = …` in the deflection and its rate, or the linear `stiffness` and `damping`.
    fn contact_law(
        &mut self,
        m: usize,
        ci: usize,
        props: &Props<'a>,
        stiffness: Option<(NodeId, Span)>,
        damping: Option<(NodeId, Span)>,
        cx: &Cx,
    ) -> R<Option<NodeId>> {
        let delta = self.measure_var(m, Measure::ContactDeflection { contact: ci });
        let rate = self.measure_var(m, Measure::ContactDeflectionRate { contact: ci });
        let law = match props.get("force") {
            Some((k, e)) => {
                if let Some((_, sp)) = stiffness.or(damping) {
                    return Err(self.error(
                        Diagnostic::error(Code::DuplicateProperty, "give either `force = …` or `stiffness`/`damping`, not both")
                            .at(k.span, "a force law")
                            .also(sp, "and a linear coefficient"),
                    ));
                }
                let mut lcx = cx.clone();
                lcx.measure_model = Some(m);
                lcx.env.push(("deflection".into(), Value::Num(delta, Dim::LENGTH)));
                lcx.env.push(("deflection_rate".into(), Value::Num(rate, Dim::VELOCITY)));
                let v = self.eval(e, &lcx)?;
                let n = self.expect_scalar(v, Dim::FORCE, e.span, Some(k.span))?;
                let measures = self.models[m].measures.clone();
                let ok = !self.dag.depends_on(&[n], |v| match v {
                    crate::eqn::Var::Measure(k) => !matches!(
                        measures[k as usize],
                        Measure::Coordinate { .. }
                            | Measure::Rate { .. }
                            | Measure::ContactDeflection { .. }
                            | Measure::ContactDeflectionRate { .. }
                    ),
                    _ => false,
                });
                if !ok {
                    return Err(self.error(
                        Diagnostic::error(Code::StateDependent, "a tire force may depend only on `deflection`, `deflection_rate` and joint states")
                            .at(e.span, "uses another measurement of the motion")
                            .hint("write it with `deflection` (m), `deflection_rate` (m/s), `t` and parameters, e.g. `interpolate(deflection, [0, 0.1, 0.2] m, [0, 80, 250] kN)`"),
                    ));
                }
                Some(n)
            }
            None if stiffness.is_some() || damping.is_some() => {
                let k = stiffness.map_or(Dag::ZERO, |x| x.0);
                let c = damping.map_or(Dag::ZERO, |x| x.0);
                let kd = self.dag.mul(k, delta);
                let cr = self.dag.mul(c, rate);
                Some(self.dag.add(kd, cr))
            }
            None => None,
        };
        Ok(law)
    }

    /// The contact's coefficient of restitution, if given: a constant in [0, 1].
    fn contact_restitution(&mut self, props: &Props<'a>, cx: &Cx) -> R<Option<f64>> {
        let restitution = match props.get("restitution") {
            None => None,
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
                let x = self.expect_constant(&[n], e.span, "a coefficient of restitution")?[0];
                if !(0.0..=1.0).contains(&x) {
                    return Err(self.error(
                        Diagnostic::error(Code::NegativeCoefficient, format!("the coefficient of restitution {x} is outside [0, 1]"))
                            .at(e.span, "not in [0, 1]")
                            .hint("0: the wheel does not rebound (plastic impact); 1: it rebounds at its arrival speed (elastic)"),
                    ));
                }
                Some(x)
            }
        };
        Ok(restitution)
    }
}

/// The properties a contact accepts.
pub const CONTACT_KEYS: &[&str] = &[
    "radius",
    "stiffness",
    "damping",
    "force",
    "restitution",
    "along",
    "friction",
    "rolling_resistance",
    "low_speed",
    "axle",
    "side_friction",
];

/// The default `low_speed` \[m/s\]: MF-Tyre's VXLOW (1 m/s).
const DEFAULT_LOW_SPEED: f64 = 1.0;

/// Fields of a contact: `force` \[N\], `deflection` \[m\], `station` \[m\], `elevation` \[m\],
/// `slip` \[1\] and `drag` \[N\].
pub(super) fn contact_field(el: &mut Elaborator, ci: usize, field: &ast::Ident, cx: &Cx) -> R<Value> {
    match field.name.as_str() {
        "force" => el.measure_value(Measure::ContactForce { contact: ci }, field.span, cx),
        "deflection" => el.measure_value(Measure::ContactDeflection { contact: ci }, field.span, cx),
        "station" => el.measure_value(Measure::ContactStation { contact: ci }, field.span, cx),
        "elevation" => el.measure_value(Measure::ContactElevation { contact: ci }, field.span, cx),
        "slip" => el.measure_value(Measure::ContactSlip { contact: ci }, field.span, cx),
        "drag" => el.measure_value(Measure::ContactDrag { contact: ci }, field.span, cx),
        "slip_angle" => el.measure_value(Measure::ContactSlipAngle { contact: ci }, field.span, cx),
        "side_force" => el.measure_value(Measure::ContactSideForce { contact: ci }, field.span, cx),
        f => Err(el.error(
            Diagnostic::error(Code::UnknownField, format!("a contact has no field `{f}`"))
                .at(field.span, "unknown field")
                .hint("contact fields: force, deflection, station, elevation, slip, drag, slip_angle, side_force"),
        )),
    }
}
