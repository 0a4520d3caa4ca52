//! Elaboration of `input` declarations: loads that are inputs of the linear model.
//!
//! ```text
//! input NAME = torque(JOINT)                      // revolute, screw: along the coordinate
//! input NAME = force(JOINT)                       // prismatic
//! input NAME = force(POINT, [x, y, z], frame = B) // along a direction (world axes by default)
//! input NAME = torque(POINT | BODY, [x, y, z], frame = B)
//! ```
//!
//! with an optional block `{ value = … }` (zero by default): an expression of parameters, `t`
//! and joint coordinates and rates, like a joint load. Simulations apply the value; `linearize`
//! adds a column of B and D per input (the increment of the value).

use super::eval::{Cx, Elaborator, R};
use super::hir::{self, BodyRef, InputTarget, JointKind, PointRef, Space};
use super::model::Decl;
use super::units::Dim;
use super::value::{Entity, Value};
use crate::diag::{Code, Diagnostic};
use crate::eqn::{Dag, NodeId};
use crate::source::Span;
use crate::syntax::ast::{self, Stmt, StmtKind};

impl<'a> Elaborator<'a> {
    /// The elaborated input `i`.
    pub fn input(&mut self, m: usize, i: usize) -> R<hir::Input> {
        self.lazily(m, i, |st| &mut st.inputs, |el, decl| el.input_inner(m, decl))
    }

    fn input_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::Input> {
        let StmtKind::Input { target, body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        self.only_properties(stmts, "input");
        let target_span = target.span;
        let (word, args) = self.input_load(target)?;
        let is_force = word == "force";
        let mut dim = if is_force { Dim::FORCE } else { Dim::TORQUE };
        let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        let frame = self.input_frame(word, args, &cx)?;
        let Some(first) = positional.first() else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("`{word}(…)` needs what it acts on"))
                    .at(target.span, "no arguments")
                    .hint(INPUT_HINT),
            ));
        };
        let on = self.eval(&first.value, &cx)?;
        let planar = self.models[m].space == Space::Planar;
        let target = match on {
            Value::Entity(Entity::Contact(c)) if word == "elevation" => {
                if positional.len() > 1 || args.iter().any(|a| a.name.is_some()) {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, "`elevation(CONTACT)` takes only the contact")
                            .at(target.span, "extra arguments"),
                    ));
                }
                self.contact(m, c)?;
                dim = Dim::LENGTH;
                InputTarget::Elevation(c)
            }
            _ if word == "elevation" => {
                return Err(self.error(
                    Diagnostic::error(
                        Code::WrongKind,
                        format!("`elevation(…)` raises the runway under a contact, found {}", on.describe()),
                    )
                    .at(first.value.span, "not a contact")
                    .hint("name a `contact`: `input bump = elevation(tire_l)`"),
                ))
            }
            Value::Entity(Entity::Joint(j)) => {
                if positional.len() > 1 || args.iter().any(|a| a.name.is_some()) {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::BadArguments,
                            format!("`{word}(JOINT)` acts along the joint's coordinate: it takes no direction"),
                        )
                        .at(target.span, "extra arguments"),
                    ));
                }
                self.joint_input(m, word, j, first.value.span, target.span, &mut dim)?
            }
            Value::Point(_) | Value::Entity(Entity::Body(_)) if word != "motion" => {
                let point = match on {
                    Value::Point(p) => p,
                    Value::Entity(Entity::Body(b)) => PointRef { body: b, offset: [Dag::ZERO; 3] },
                    _ => unreachable!(),
                };
                let load = PointLoad { word, point, frame, at: first.value.span, target: target.span };
                self.point_input(load, &positional, planar, &cx)?
            }
            other => {
                return Err(self.error(
                    Diagnostic::error(
                        Code::WrongKind,
                        format!("`{word}(…)` acts on a joint, a body or a point, found {}", other.describe()),
                    )
                    .at(first.value.span, "nothing to load")
                    .hint(INPUT_HINT),
                ))
            }
        };
        // A load's value may follow the state like a joint load; a motion's adds to a drive
        // law, so it is read without measurements (a function of `t` and parameters).
        let motion = matches!(target, InputTarget::Motion(_));
        let value = self.input_value(m, stmts, motion, dim, &cx)?;
        // A motion enters with its rate and acceleration, an elevation with its rate (the
        // tire's deflection rate): their values cannot follow a controller state, whose rate
        // those derivatives do not carry.
        if matches!(target, InputTarget::Motion(_) | InputTarget::Elevation(_))
            && self.dag.depends_on(&[value], |v| matches!(v, crate::eqn::Var::Z(_)))
        {
            let span = body.as_ref().map_or(target_span, |b| b.span);
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, "a motion or elevation input cannot follow a controller state")
                    .at(span, "its value reads a `state`")
                    .hint("apply the controller through a load: `input NAME = torque(JOINT) { value = … }` or a joint's `torque = …`"),
            ));
        }
        Ok(hir::Input { name: decl.name.clone(), span: decl.name_span, target, value, dim })
    }

    /// The load an input names (`force`, `torque`, `motion` or `elevation`) and its arguments.
    fn input_load(&mut self, target: &'a ast::Expr) -> R<(&'a str, &'a [ast::Arg])> {
        Ok(match &target.kind {
            ast::ExprKind::Call { callee, args } => match &callee.kind {
                ast::ExprKind::Path(p) if p.len() == 1 && ["force", "torque", "motion", "elevation"].contains(&p[0].name.as_str()) => {
                    (p[0].name.as_str(), &args[..])
                }
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, "an input is a `force(…)`, a `torque(…)` or a `motion(…)`")
                            .at(callee.span, "not `force` or `torque`")
                            .hint(INPUT_HINT),
                    ))
                }
            },
            _ => {
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, "an input is a `force(…)`, a `torque(…)` or a `motion(…)`")
                        .at(target.span, "not a load")
                        .hint(INPUT_HINT),
                ))
            }
        })
    }

    /// `frame = BODY`: the axes an input's direction is given in (world axes by default).
    fn input_frame(&mut self, word: &str, args: &[ast::Arg], cx: &Cx) -> R<BodyRef> {
        let mut frame = BodyRef::Ground;
        for a in args.iter().filter(|a| a.name.is_some()) {
            let n = a.name.as_ref().unwrap();
            if n.name != "frame" {
                return Err(self.error(
                    Diagnostic::error(Code::UnknownProperty, format!("`{word}(…)` of an input takes no argument `{}`", n.name))
                        .at(n.span, "unknown argument")
                        .hint("the only named argument is `frame = BODY`: the axes the direction is given in"),
                ));
            }
            match self.eval(&a.value, cx)? {
                Value::Entity(Entity::Body(b)) => frame = b,
                other => {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("`frame` is a body, found {}", other.describe()))
                            .at(a.value.span, "not a body"),
                    ))
                }
            }
        }
        Ok(frame)
    }

    /// An input along the coordinate of joint `j` (`at`: where the joint is named): a load
    /// (`torque`, `force`) on a joint free to move, or a `motion` of a driven one; sets `dim`
    /// for a motion.
    fn joint_input(&mut self, m: usize, word: &str, j: usize, at: Span, target_span: Span, dim: &mut Dim) -> R<InputTarget> {
        let Some(jk) = self.models[m].joint_kinds[j] else { return Err(super::eval::Reported) };
        if word == "motion" {
            let joint = self.joint(m, j)?;
            if !matches!(jk, JointKind::Revolute | JointKind::Prismatic | JointKind::Screw) || joint.driven.is_none() {
                return Err(self.error(
                    Diagnostic::error(Code::UnsupportedJointForce, format!("`motion({})` needs a driven joint", joint.name))
                        .at(at, "this joint's coordinate is not prescribed")
                        .also(joint.span, format!("a {} joint{}", jk.name(), if joint.driven.is_none() { " without a drive" } else { "" }))
                        .hint("a motion input adds to a drive law (`driven = …` or `speed = …` on a revolute, prismatic or screw joint); load a free joint with `torque(JOINT)` or `force(JOINT)`"),
                ));
            }
            *dim = if jk == JointKind::Prismatic { Dim::LENGTH } else { Dim::ANGLE };
            Ok(InputTarget::Motion(j))
        } else {
            let right = match jk {
            JointKind::Revolute | JointKind::Screw => "torque",
            JointKind::Prismatic => "force",
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::UnsupportedJointForce, format!("an input on a {} joint is not supported", other.name()))
                        .at(at, format!("a {} joint", other.name()))
                        .hint("inputs act along the coordinate of revolute, screw and prismatic joints; load a point with `force(POINT, [x, y, z])`"),
                ))
            }
        };
            if right != word {
                return Err(self.error(
                    Diagnostic::error(Code::DimensionMismatch, format!("the load along a {} joint's coordinate is a `{right}`", jk.name()))
                        .at(target_span, format!("write `{right}(…)`")),
                ));
            }
            if let Some((_, ds)) = self.joint(m, j)?.driven {
                return Err(self.error(
                    Diagnostic::error(Code::UnsupportedJointForce, "an input on a driven joint cannot move it")
                        .at(at, "this joint's motion is prescribed")
                        .also(ds, "the drive")
                        .hint("remove the drive (and give the joint a spring), or load a joint that is free to move"),
                ));
            }
            Ok(InputTarget::Joint(j))
        }
    }

    /// An input at a point (or a body's origin): a force along, or a torque about, a
    /// direction (in a planar model a torque is about z by default).
    fn point_input(&mut self, load: PointLoad, positional: &[&ast::Arg], planar: bool, cx: &Cx) -> R<InputTarget> {
        let PointLoad { word, point, frame, .. } = load;
        let is_force = word == "force";
        if point.body == BodyRef::Ground {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("a {word} input on the ground does nothing"))
                    .at(load.at, "a point of the ground")
                    .hint("put the input on a body"),
            ));
        }
        let dir = match positional.get(1) {
            Some(a) => {
                let v = self.eval(&a.value, cx)?;
                let d = self.expect_vec3(v, Dim::NONE, a.value.span, None)?;
                self.expect_static(&d, a.value.span, "the direction of an input")?;
                let zero = d.iter().all(|x| self.dag.as_const(*x) == Some(0.0));
                if zero {
                    return Err(self.error(
                        Diagnostic::error(Code::ZeroAxis, "the direction of an input is the zero vector").at(a.value.span, "zero"),
                    ));
                }
                crate::kinds::sym::normalize(&mut self.dag, &d)
            }
            None if planar && !is_force => [Dag::ZERO, Dag::ZERO, Dag::ONE],
            None => {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, format!("`{word}(POINT, DIRECTION)` needs a direction"))
                        .at(load.target, "no direction")
                        .hint(if is_force { "e.g. `force(wing.tip, [0, 0, 1])`" } else { "e.g. `torque(hub, [1, 0, 0])`" }),
                ))
            }
        };
        if positional.len() > 2 {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("`{word}(POINT, DIRECTION)` takes two arguments"))
                    .at(load.target, "too many"),
            ));
        }
        Ok(if is_force { InputTarget::Force { point, direction: dir, frame } } else { InputTarget::Torque { point, axis: dir, frame } })
    }

    /// The nominal value of an input (`value = …`, zero by default). A load's value may follow
    /// the state like a joint load; a motion's adds to a drive law, so it is read without
    /// measurements (a function of `t` and parameters).
    fn input_value(&mut self, m: usize, stmts: &'a [Stmt], motion: bool, dim: Dim, cx: &Cx) -> R<NodeId> {
        let props = self.props_in("an input", stmts, &[], &["value"], cx);
        Ok(match props.get("value") {
            None => Dag::ZERO,
            Some((k, e)) => {
                let mut lcx = cx.clone();
                lcx.measure_model = (!motion).then_some(m);
                let v = self.eval(e, &lcx)?;
                let n = self.expect_scalar(v, dim, e.span, Some(k.span))?;
                if !motion {
                    self.expect_joint_state_only(m, n, e.span)?;
                }
                n
            }
        })
    }
}

/// What an input names, for its messages.
const INPUT_HINT: &str = "write `torque(JOINT)`, `force(JOINT)`, `force(POINT, [x, y, z])`, `torque(BODY, [x, y, z])`, `motion(DRIVEN_JOINT)` or `elevation(CONTACT)`";

/// A load at a point, as written: `force` or `torque`, the point, the axes of its direction,
/// and where the point and the whole load are written.
struct PointLoad<'w> {
    word: &'w str,
    point: PointRef,
    frame: BodyRef,
    at: Span,
    target: Span,
}
