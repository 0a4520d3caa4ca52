//! Elaboration of bodies (mass properties, pose, points), of fields of model elements
//! (`body.tip`, `joint.rate`, `spring.force`) and of measurement placeholders.

use super::eval::{Cx, Elaborator, Reported, R};
use super::hir::{self, BodyRef, JointKind, Mat3, Measure, PointRef, Space, Vec3};
use super::model::{Decl, Props};
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::eqn::{Dag, NodeId, Var};
use crate::kinds::sym::{identity, mat_vec, rot_z};
use crate::source::Span;
use crate::syntax::ast::{Ident, Stmt, StmtKind};

impl<'a> Elaborator<'a> {
    /// The elaborated body `i` (elaborated on first use).
    pub fn body(&mut self, m: usize, i: usize) -> R<hir::Body> {
        self.lazily(m, i, |st| &mut st.bodies, |el, decl| el.body_inner(m, decl))
    }

    fn body_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::Body> {
        let StmtKind::Body { kind, body, .. } = &decl.stmt.kind else { unreachable!() };
        match kind.name.as_str() {
            "rigid" => {}
            "flexible" => {
                let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
                return self.flexible_body(m, decl, stmts);
            }
            other => {
                let hint = did_you_mean(other, ["rigid", "flexible"]).map(|s| format!("did you mean `{s}`?"));
                return Err(self.error(
                    Diagnostic::error(Code::UnknownKind, format!("unknown body kind `{other}`"))
                        .at(kind.span, "not a body kind")
                        .note("supported body kinds: rigid, flexible")
                        .maybe_hint(hint),
                ));
            }
        }
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        let planar = self.models[m].space == Space::Planar;
        let cx = self.cx_decl(m, decl);
        let props = self.props_in("a rigid body", stmts, &[], &["mass", "inertia", "com", "at", "orientation", "shape"], &cx);
        let shape = self.body_shape(decl, &props, &cx)?;
        let mass = match props.get("mass") {
            Some((k, e)) => self.eval(e, &cx).and_then(|v| self.expect_scalar(v, Dim::MASS, e.span, Some(k.span))).map(|n| (n, e.span)),
            None => match &shape {
                Some((n, _, sp)) => Ok((*n, *sp)),
                None => Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("body `{}` has no `mass`", decl.name))
                        .at(decl.name_span, "needs a mass")
                        .hint("add `mass = … kg`, or `shape = rod(length = …, mass = …)` from `std::shapes`"),
                )),
            },
        };
        let inertia = match props.get("inertia") {
            Some((k, e)) => self.eval(e, &cx).and_then(|v| self.inertia_value(v, planar, e.span, k.span)).map(|i| (i, Some(e.span))),
            None => Ok(match &shape {
                Some((_, i, sp)) => (*i, Some(*sp)),
                None => ([[Dag::ZERO; 3]; 3], None),
            }),
        };
        let vec_prop = |el: &mut Self, key: &str, dim: Dim| -> R<Option<(Vec3, Span)>> {
            match props.get(key) {
                Some((k, e)) => {
                    let v = el.eval(e, &cx)?;
                    Ok(Some((el.expect_vec3(v, dim, e.span, Some(k.span))?, e.span)))
                }
                None => Ok(None),
            }
        };
        let com = vec_prop(self, "com", Dim::LENGTH);
        let at = vec_prop(self, "at", Dim::LENGTH);
        let orientation = match props.get("orientation") {
            Some((k, e)) => self.eval(e, &cx).and_then(|v| self.rotation_value(v, planar, e.span, k.span)).map(|r| (r, Some(e.span))),
            None => Ok((identity(), None)),
        };
        let (points, failed) = self.rigid_points(m, decl, stmts, &cx);
        let (Ok((mass, mass_span)), Ok((inertia, inertia_span)), Ok(com), Ok(at), Ok((orientation, orientation_span))) =
            (mass, inertia, com, at, orientation)
        else {
            return Err(Reported);
        };
        if failed {
            return Err(Reported);
        }
        self.rigid_body_static(decl, (mass, mass_span), (&inertia, inertia_span), com, at, (&orientation, orientation_span))?;
        let com = com.map_or([Dag::ZERO; 3], |c| c.0);
        let position = at.map_or([Dag::ZERO; 3], |c| c.0);
        Ok(hir::Body {
            name: decl.name.clone(),
            span: decl.name_span,
            mass,
            mass_span,
            inertia,
            inertia_span,
            com,
            position,
            orientation,
            orientation_span,
            points,
            flexible: None,
        })
    }

    /// `shape = …`: the mass and inertia of a standard shape (`None` when not given); a body
    /// may not give them twice.
    fn body_shape(&mut self, decl: &Decl<'a>, props: &Props<'a>, cx: &Cx) -> R<Option<(NodeId, Mat3, Span)>> {
        let mut shape: Option<(NodeId, Mat3, Span)> = None;
        if let Some((sk, _)) = props.get("shape") {
            for key in ["mass", "inertia"] {
                if let Some((k, _)) = props.get(key) {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::DuplicateProperty,
                            format!("body `{}` gives its {key} twice: by `{key}` and by `shape`", decl.name),
                        )
                        .at(k.span, format!("`{key}` here"))
                        .also(sk.span, format!("the shape also sets the {key}"))
                        .hint(format!("remove `{key}`, or set mass and inertia without `shape`")),
                    ));
                }
            }
        }
        if let Some((k, e)) = props.get("shape") {
            match self.eval(e, cx).and_then(|v| self.shape_record(v, e.span, k.span)) {
                Ok(s) => shape = Some(s),
                // The shape's own error explains the missing mass.
                Err(_) => return Err(Reported),
            }
        }
        Ok(shape)
    }

    /// The points of a rigid body (body-frame offsets), and whether any of them, or any other
    /// statement of the block, failed.
    fn rigid_points(&mut self, m: usize, decl: &Decl<'a>, stmts: &'a [Stmt], cx: &Cx) -> (Vec<hir::NamedPoint>, bool) {
        let mut failed = false;
        let mut points = Vec::new();
        for s in stmts {
            if let StmtKind::Point { name, value, body } = &s.kind {
                if let Some(b) = body {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "only a node of a flexible body carries a lumped mass")
                            .at(b.span, "properties of a point")
                            .hint("give a rigid body's mass in the body itself"),
                    );
                    failed = true;
                }
                let Ok(pname) = self.point_name(m, name, cx) else {
                    failed = true;
                    continue;
                };
                if ["com", "origin"].contains(&pname.as_str()) {
                    self.error(
                        Diagnostic::error(Code::DuplicateName, format!("`{pname}` is a reserved point of every body"))
                            .at(name.span, "reserved name")
                            .hint(format!("`{}.{pname}` already exists; give this point another name", decl.name)),
                    );
                    failed = true;
                    continue;
                }
                if points.iter().any(|p: &hir::NamedPoint| p.name == pname) {
                    self.error(
                        Diagnostic::error(Code::DuplicateName, format!("point `{pname}` is declared twice on body `{}`", decl.name))
                            .at(name.span, "again here"),
                    );
                    failed = true;
                    continue;
                }
                match self.eval(value, cx).and_then(|v| self.expect_vec3(v, Dim::LENGTH, value.span, Some(name.span))) {
                    Ok(off) => {
                        if self.expect_static(&off, value.span, "a point").is_err() {
                            failed = true;
                        }
                        points.push(hir::NamedPoint { name: pname, offset: off, span: name.span, node: None })
                    }
                    Err(_) => failed = true,
                }
            } else if !matches!(s.kind, StmtKind::Property { .. } | StmtKind::If { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties and `point` declarations belong in a body block")
                        .at(s.span, "not allowed in a body"),
                );
                failed = true;
            }
        }
        (points, failed)
    }

    /// Each property of a rigid body where it was written: none may depend on time or the
    /// motion.
    fn rigid_body_static(
        &mut self,
        decl: &Decl<'a>,
        (mass, mass_span): (NodeId, Span),
        (inertia, inertia_span): (&Mat3, Option<Span>),
        com: Option<(Vec3, Span)>,
        at: Option<(Vec3, Span)>,
        (orientation, orientation_span): (&Mat3, Option<Span>),
    ) -> R<()> {
        let mut checks: Vec<(Vec<NodeId>, Span, &str)> = vec![(vec![mass], mass_span, "the mass of a body")];
        checks.push((inertia.iter().flatten().copied().collect(), inertia_span.unwrap_or(decl.name_span), "the inertia of a body"));
        if let Some((c, sp)) = com {
            checks.push((c.to_vec(), sp, "the centre of mass"));
        }
        if let Some((a, sp)) = at {
            checks.push((a.to_vec(), sp, "the position of a body"));
        }
        checks.push((
            orientation.iter().flatten().copied().collect(),
            orientation_span.unwrap_or(decl.name_span),
            "the orientation of a body",
        ));
        let mut dynamic = false;
        for (nodes, sp, what) in checks {
            dynamic |= self.expect_static(&nodes, sp, what).is_err();
        }
        if dynamic {
            return Err(Reported);
        }
        Ok(())
    }

    fn shape_record(&mut self, v: Value, span: Span, key: Span) -> R<(NodeId, Mat3, Span)> {
        let Value::Record(fields) = v else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("`shape` takes a record with `mass` and `inertia`, found {}", v.describe()))
                    .at(span, "not a record")
                    .also(key, "shape given here")
                    .hint("use a function of `std::shapes`, e.g. `shape = rod(length = 1 m, mass = 1 kg)`"),
            ));
        };
        let get = |n: &str| fields.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone());
        let (Some(mv), Some(iv)) = (get("mass"), get("inertia")) else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownField, "the `shape` record needs fields `mass` and `inertia`").at(span, "missing field"),
            ));
        };
        let mass = self.expect_scalar(mv, Dim::MASS, span, Some(key))?;
        let inertia = self.expect_mat3(iv, Dim::INERTIA, span, Some(key))?;
        Ok((mass, inertia, span))
    }

    pub fn inertia_value(&mut self, v: Value, planar: bool, span: Span, key: Span) -> R<Mat3> {
        match v {
            Value::Num(n, d) if planar => {
                self.expect_scalar(Value::Num(n, d), Dim::INERTIA, span, Some(key))?;
                let mut i = [[Dag::ZERO; 3]; 3];
                i[2][2] = n;
                Ok(i)
            }
            Value::Num(..) => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "a scalar inertia is for planar models")
                    .at(span, "one moment of inertia")
                    .also(key, "in a spatial model the inertia is a tensor")
                    .hint("give principal moments `[Ixx, Iyy, Izz] kg*m^2` or a full 3×3 tensor; or add `space = planar`"),
            )),
            Value::Vector(e, d) if e.len() == 3 => {
                self.expect_vec3(Value::Vector(e.clone(), d), Dim::INERTIA, span, Some(key))?;
                Ok([[e[0], Dag::ZERO, Dag::ZERO], [Dag::ZERO, e[1], Dag::ZERO], [Dag::ZERO, Dag::ZERO, e[2]]])
            }
            Value::Matrix(..) => self.expect_mat3(v, Dim::INERTIA, span, Some(key)),
            other => Err(self.error(
                Diagnostic::error(
                    Code::TypeMismatch,
                    format!("expected an inertia (scalar, principal moments or 3×3 tensor), found {}", other.describe()),
                )
                .at(span, "not an inertia")
                .also(key, "for this property"),
            )),
        }
    }

    /// A rotation: a 3×3 matrix, or (planar) an angle about z.
    pub fn rotation_value(&mut self, v: Value, planar: bool, span: Span, key: Span) -> R<Mat3> {
        match v {
            Value::Num(n, d) if planar => {
                self.expect_scalar(Value::Num(n, d), Dim::ANGLE, span, Some(key))?;
                Ok(rot_z(&mut self.dag, n))
            }
            Value::Matrix(..) => self.expect_mat3(v, Dim::NONE, span, Some(key)),
            other => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("expected a rotation, found {}", other.describe()))
                    .at(span, "not a rotation")
                    .also(key, "for this property")
                    .hint(if planar { "give an angle, e.g. `30 deg`" } else { "give a rotation matrix, e.g. `rotate_z(30 deg)`" }),
            )),
        }
    }

    /// World position of a point in the reference configuration.
    pub fn point_reference(&mut self, m: usize, p: PointRef) -> R<Vec3> {
        match p.body {
            BodyRef::Ground => Ok(p.offset),
            BodyRef::Body(i) => {
                let b = self.body(m, i)?;
                let rotated = mat_vec(&mut self.dag, &b.orientation, &p.offset);
                Ok([0, 1, 2].map(|k| self.dag.add(b.position[k], rotated[k])))
            }
        }
    }

    /// Fields of model elements: `body.tip`, `body.com`, `body.at`, `joint.rate`, `spring.force`, …
    pub fn entity_field(&mut self, ent: Entity, field: &Ident, _sv: Span, cx: &Cx) -> R<Value> {
        let f = field.name.as_str();
        let Some(m) = cx.model.or(cx.measure_model) else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownField, "model elements are only visible inside their model").at(field.span, "here"),
            ));
        };
        match ent {
            Entity::Instance(k) => self.instance_field(m, k, field, cx),
            Entity::Body(BodyRef::Ground) => match f {
                "origin" => Ok(Value::Point(PointRef { body: BodyRef::Ground, offset: [Dag::ZERO; 3] })),
                _ => Err(self.error(
                    Diagnostic::error(Code::UnknownField, format!("the ground has no field `{f}`"))
                        .at(field.span, "unknown field")
                        .hint("a point on the ground is written `ground @ [x, y, z] m`"),
                )),
            },
            Entity::Body(BodyRef::Body(i)) => {
                let b = self.body(m, i)?;
                match f {
                    "com" => Ok(Value::Point(PointRef { body: BodyRef::Body(i), offset: b.com })),
                    "origin" => Ok(Value::Point(PointRef { body: BodyRef::Body(i), offset: [Dag::ZERO; 3] })),
                    "at" => {
                        let n = if self.models[m].space == Space::Planar { 2 } else { 3 };
                        Ok(Value::Vector(b.position[..n].to_vec(), Dim::LENGTH))
                    }
                    "mass" => Ok(Value::Num(b.mass, Dim::MASS)),
                    "orientation" => Ok(Value::Matrix(b.orientation.iter().map(|r| r.to_vec()).collect(), Dim::NONE)),
                    _ => match b.points.iter().find(|p| p.name == f) {
                        Some(p) => Ok(Value::Point(PointRef { body: BodyRef::Body(i), offset: p.offset })),
                        None => {
                            let mut names: Vec<&str> = b.points.iter().map(|p| p.name.as_str()).collect();
                            names.extend(["com", "origin", "at", "mass", "orientation"]);
                            let hint = did_you_mean(f, names.iter().copied()).map(|s| format!("did you mean `{s}`?"));
                            Err(self.error(
                                Diagnostic::error(Code::UnknownField, format!("body `{}` has no point or field `{f}`", b.name))
                                    .at(field.span, "unknown")
                                    .note(format!("points and fields: {}", names.join(", ")))
                                    .maybe_hint(hint),
                            ))
                        }
                    },
                }
            }
            Entity::Joint(j) => match f {
                "coordinate" | "angle" | "q" => self.measure_value(Measure::Coordinate { joint: j }, field.span, cx),
                "rate" => self.measure_value(Measure::Rate { joint: j }, field.span, cx),
                "spring" => {
                    self.joint(m, j)?;
                    match self.models[m].joint_springs.get(&j) {
                        Some(s) => Ok(Value::Entity(Entity::Spring(*s))),
                        None => Err(self.error(
                            Diagnostic::error(Code::UnknownField, "this joint has no spring")
                                .at(field.span, "no `spring = …` in the joint"),
                        )),
                    }
                }
                _ => Err(self.error(
                    Diagnostic::error(Code::UnknownField, format!("a joint has no field `{f}`"))
                        .at(field.span, "unknown field")
                        .hint("joint fields: coordinate, rate, spring"),
                )),
            },
            Entity::Spring(s) => match f {
                "force" => self.measure_value(Measure::SpringForce { spring: s }, field.span, cx),
                "length" => self.measure_value(Measure::SpringLength { spring: s }, field.span, cx),
                _ => Err(self.error(
                    Diagnostic::error(Code::UnknownField, format!("a spring-damper has no field `{f}`"))
                        .at(field.span, "unknown field")
                        .hint("fields: force, length"),
                )),
            },
            Entity::Contact(c) => super::contacts::contact_field(self, c, field, cx),
            Entity::Coupler(c) => self.coupler_field(m, c, field, cx),
            Entity::Aero(a) => self.aero_field(m, a, field, cx),
            Entity::Airframe(a) => self.airframe_field(m, a, field, cx),
            Entity::Runway(_) => Err(self.error(
                Diagnostic::error(Code::UnknownField, format!("a runway has no field `{f}`"))
                    .at(field.span, "unknown field")
                    .hint("measure a contact instead: `tire.force`, `tire.deflection`"),
            )),
            Entity::Output(_) => {
                Err(self
                    .error(Diagnostic::error(Code::UnknownField, format!("an output has no field `{f}`")).at(field.span, "unknown field")))
            }
        }
    }

    /// The value of a measurement (only in outputs).
    pub fn measure_value(&mut self, meas: Measure, span: Span, cx: &Cx) -> R<Value> {
        let Some(m) = cx.measure_model else {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, "measurements of the motion are only available in outputs")
                    .at(span, "measures the motion")
                    .hint("use it in `output NAME = …`"),
            ));
        };
        let dim = self.measure_dim(m, &meas, span)?;
        Ok(Value::Num(self.measure_var(m, meas), dim))
    }

    /// The placeholder node of a measurement.
    pub fn measure_var(&mut self, m: usize, meas: Measure) -> NodeId {
        let st = &mut self.models[m];
        let id = match st.measure_index.get(&meas) {
            Some(i) => *i,
            None => {
                let i = st.measures.len() as u32;
                st.measures.push(meas);
                st.measure_index.insert(meas, i);
                i
            }
        };
        self.dag.var(Var::Measure(id))
    }

    fn measure_dim(&mut self, m: usize, meas: &Measure, span: Span) -> R<Dim> {
        Ok(match meas {
            Measure::Coordinate { joint } | Measure::Rate { joint } => {
                let kind = self.models[m].joint_kinds[*joint];
                let rate = matches!(meas, Measure::Rate { .. });
                match kind {
                    Some(JointKind::Revolute | JointKind::Screw) => {
                        if rate {
                            Dim::ANGULAR_VELOCITY
                        } else {
                            Dim::ANGLE
                        }
                    }
                    Some(JointKind::Prismatic) => {
                        if rate {
                            Dim::VELOCITY
                        } else {
                            Dim::LENGTH
                        }
                    }
                    Some(k) => {
                        let name = self.models[m].joints[*joint].decl.name.clone();
                        return Err(self.error(
                            Diagnostic::error(Code::WrongKind, format!("joint `{name}` ({}) has no single coordinate", k.name()))
                                .at(span, "coordinate of a multi-axis joint")
                                .hint("measure the child body instead: `position(body)`, `angular_velocity(body)`"),
                        ));
                    }
                    None => return Err(Reported),
                }
            }
            Measure::SpringForce { spring } | Measure::SpringLength { spring } => {
                let rotational = self.spring_is_rotational(m, *spring)?;
                let force = matches!(meas, Measure::SpringForce { .. });
                match (force, rotational) {
                    (true, false) => Dim::FORCE,
                    (true, true) => Dim::TORQUE,
                    (false, false) => Dim::LENGTH,
                    (false, true) => Dim::ANGLE,
                }
            }
            Measure::CouplerLoad { coupler } => {
                let out = self.coupler(m, *coupler)?.output;
                if self.models[m].joint_kinds[out].is_some_and(|k| k.is_rotational()) {
                    Dim::TORQUE
                } else {
                    Dim::FORCE
                }
            }
            Measure::Aero { quantity, .. } => match quantity {
                hir::AeroQuantity::Thrust => Dim::FORCE,
                hir::AeroQuantity::Torque => Dim::TORQUE,
                hir::AeroQuantity::Power => Dim::POWER,
                hir::AeroQuantity::WindSpeed => Dim::VELOCITY,
            },
            Measure::Airframe { field, .. } => super::airframe_aero::field_dim(*field),
            Measure::ContactDeflection { .. } => Dim::LENGTH,
            Measure::ContactDeflectionRate { .. } => Dim::VELOCITY,
            Measure::ContactForce { .. } | Measure::ContactDrag { .. } | Measure::ContactSideForce { .. } => Dim::FORCE,
            Measure::ContactSlip { .. } => Dim::NONE,
            Measure::ContactSlipAngle { .. } => Dim::ANGLE,
            Measure::ContactStation { .. } | Measure::ContactElevation { .. } => Dim::LENGTH,
            _ => unreachable!("dimension of vector measurements is set by their builtins"),
        })
    }

    fn spring_is_rotational(&mut self, m: usize, s: usize) -> R<bool> {
        let sp = self.spring(m, s)?;
        Ok(match sp.kind {
            hir::SpringKind::Joint { joint, .. } => self.models[m].joint_kinds[joint].is_some_and(|k| k.is_rotational()),
            _ => false,
        })
    }
}
