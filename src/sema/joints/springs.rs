//! Elaboration of spring-dampers: on a joint's coordinate or between two points.

use super::{spring_dims, spring_on_drive};
use crate::diag::{Code, Diagnostic};
use crate::eqn::{Dag, NodeId};
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{self, PointRef};
use crate::sema::model::{Decl, Props};
use crate::sema::units::Dim;
use crate::sema::value::{Entity, Value};
use crate::source::Span;
use crate::syntax::ast::{self, Stmt, StmtKind};

impl<'a> Elaborator<'a> {
    /// The elaborated spring-damper `i`.
    pub fn spring(&mut self, m: usize, i: usize) -> R<hir::SpringDamper> {
        self.lazily(m, i, |st| &mut st.springs, |el, decl| el.spring_inner(m, decl))
    }

    fn spring_inner(&mut self, m: usize, decl: &Decl<'a>) -> R<hir::SpringDamper> {
        let StmtKind::Spring { on, args, body, .. } = &decl.stmt.kind else { unreachable!() };
        let cx = self.cx_decl(m, decl);
        let stmts: &'a [Stmt] = body.as_ref().map_or(&[], |b| &b.stmts);
        for s in stmts {
            if !matches!(s.kind, StmtKind::Property { .. } | StmtKind::If { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "only properties belong in a spring-damper block")
                        .at(s.span, "not allowed here"),
                );
            }
        }
        let (kind, dims) = match on {
            Some(target) => self.joint_spring(m, decl, target, stmts, args, &cx)?,
            None => self.point_spring(decl, stmts, args, &cx)?,
        };
        let (props, kd, cd) = dims;
        let k = self.opt_scalar(&props, "k", kd, &cx)?;
        let c = self.opt_scalar(&props, "c", cd, &cx)?;
        let law = match &kind {
            SpringDraft::Joint { law, .. } => *law,
            _ => None,
        };
        if k.is_none() && c.is_none() && law.is_none() {
            self.error(
                Diagnostic::error(Code::MissingProperty, format!("spring-damper `{}` has neither `k` nor `c`", decl.name))
                    .at(decl.name_span, "no stiffness or damping")
                    .hint("add `k = … N/m` and/or `c = … N*s/m`"),
            );
            return Err(Reported);
        }
        let kind = match kind {
            SpringDraft::Joint { joint, offset, .. } => hir::SpringKind::Joint { joint, offset },
            SpringDraft::Points { a, b, free_length } => hir::SpringKind::PointToPoint { a, b, free_length },
        };
        Ok(hir::SpringDamper {
            name: decl.name.clone(),
            span: decl.name_span,
            kind,
            stiffness: k.map_or(Dag::ZERO, |x| x.0),
            damping: c.map_or(Dag::ZERO, |x| x.0),
            stiffness_span: k.map(|x| x.1),
            damping_span: c.map(|x| x.1),
            law,
        })
    }

    /// The draft of `spring_damper … on joint`, with its properties and the dimensions of `k` and `c`.
    fn joint_spring(
        &mut self,
        m: usize,
        decl: &Decl<'a>,
        target: &ast::Expr,
        stmts: &'a [Stmt],
        args: &'a [ast::Arg],
        cx: &Cx,
    ) -> R<(SpringDraft, (Props<'a>, Dim, Dim))> {
        let v = self.eval(target, cx)?;
        let Value::Entity(Entity::Joint(j)) = v else {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`spring_damper … on` takes a joint, found {}", v.describe()))
                    .at(target.span, "not a joint"),
            ));
        };
        let jk = self.models[m].joint_kinds[j];
        match jk {
            Some(k) if k.is_single() => {}
            Some(k) => {
                return Err(self.error(
                    Diagnostic::error(Code::UnsupportedJointForce, format!("a spring-damper on a {} joint is not supported", k.name()))
                        .at(target.span, format!("a {} joint", k.name()))
                        .hint("joint springs act on revolute and prismatic joints; connect points with `spring_damper s(a, b)` instead"),
                ));
            }
            None => return Err(Reported),
        }
        if let Some((_, ds)) = self.joint(m, j)?.driven {
            self.diagnose(spring_on_drive(&decl.name, decl.name_span, ds));
        }
        let props = self.props_in("a joint spring-damper", stmts, args, &["k", "c", "offset", "torque", "force"], cx);
        let (kd, cd, od) = spring_dims(jk.unwrap());
        let offset = self.opt_scalar(&props, "offset", od, cx)?;
        let law = self.force_law(m, j, jk.unwrap(), &props, cx)?;
        Ok((SpringDraft::Joint { joint: j, offset: offset.map_or(Dag::ZERO, |x| x.0), law }, (props, kd, cd)))
    }

    /// The draft of `spring_damper s(a, b)` between two points, with its properties and the dimensions of `k` and `c`.
    fn point_spring(
        &mut self,
        decl: &Decl<'a>,
        stmts: &'a [Stmt],
        args: &'a [ast::Arg],
        cx: &Cx,
    ) -> R<(SpringDraft, (Props<'a>, Dim, Dim))> {
        let positional: Vec<&ast::Arg> = args.iter().filter(|a| a.name.is_none()).collect();
        if positional.len() != 2 {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "a spring-damper connects two points: `spring_damper s(a, b) { … }`")
                    .at(decl.stmt.span, format!("{} points given", positional.len()))
                    .hint("or put it on a joint: `spring_damper s on joint_name { k = … }`"),
            ));
        }
        let mut pts = Vec::new();
        for a in positional {
            let v = self.eval(&a.value, cx)?;
            pts.push(match v {
                Value::Point(p) => p,
                Value::Entity(Entity::Body(b)) => PointRef { body: b, offset: [Dag::ZERO; 3] },
                other => {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("a spring-damper end is a point, found {}", other.describe()))
                            .at(a.value.span, "not a point")
                            .hint("name a point such as `arm.tip`, or `ground @ [x, y, z] m`"),
                    ));
                }
            });
        }
        if pts[0].body == pts[1].body {
            return Err(self.error(
                Diagnostic::error(Code::SelfJoint, "both ends of the spring-damper are on the same body")
                    .at(decl.stmt.span, "no relative motion"),
            ));
        }
        let props = self.props_in("a spring-damper", stmts, args, &["k", "c", "length"], cx);
        let free = self.opt_scalar(&props, "length", Dim::LENGTH, cx)?;
        Ok((SpringDraft::Points { a: pts[0], b: pts[1], free_length: free.map(|x| x.0) }, (props, Dim::STIFFNESS, Dim::DAMPING)))
    }

    fn opt_scalar(&mut self, props: &Props<'a>, key: &str, dim: Dim, cx: &Cx) -> R<Option<(NodeId, Span)>> {
        match props.get(key) {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                let n = self.expect_scalar(v, dim, e.span, Some(k.span))?;
                self.expect_static(&[n], e.span, "a spring-damper property")?;
                Ok(Some((n, e.span)))
            }
            None => Ok(None),
        }
    }
}

/// A spring-damper before its `k` and `c` are read: on a joint or between two points.
enum SpringDraft {
    Joint { joint: usize, offset: NodeId, law: Option<NodeId> },
    Points { a: PointRef, b: PointRef, free_length: Option<NodeId> },
}
