//! Joint stops: `limits = [lo, hi]` as a one-sided spring-damper or as a rigid constraint
//! with restitution.

use super::spring_dims;
use crate::diag::{Code, Diagnostic};
use crate::eqn::{BinOp, Dag, NodeId};
use crate::sema::eval::{Cx, Elaborator, Lazy, R};
use crate::sema::hir::{self, JointKind, Measure};
use crate::sema::model::{Decl, Props, Slot};
use crate::sema::units::Dim;
use crate::sema::value::Value;
use crate::syntax::ast;

impl<'a> Elaborator<'a> {
    /// `limits = [lo, hi]`: stops at the ends of the joint's travel, as a stiff one-sided
    /// spring-damper `J.stop` (k = `stop_stiffness`, c = `stop_damping`): beyond `hi` the load
    /// is max(0, k (q − hi) + c q̇), beyond `lo` min(0, k (q − lo) + c q̇), zero in between
    /// (the clipping keeps a stop from pulling the joint back as it leaves).
    pub(super) fn joint_stop(
        &mut self,
        m: usize,
        ji: usize,
        jk: JointKind,
        decl: &Decl<'a>,
        props: &Props<'a>,
        cx: &Cx,
    ) -> R<Option<hir::StopConstraint>> {
        let Some((lk, le)) = props.get("limits") else {
            for key in ["stop_stiffness", "stop_damping", "stop", "restitution"] {
                if let Some((k, _)) = props.get(key) {
                    return Err(self.error(
                        Diagnostic::error(Code::MissingProperty, format!("`{key}` without `limits`"))
                            .at(k.span, "a stop needs the joint's limits")
                            .hint("add `limits = [lo, hi]` in the joint's units"),
                    ));
                }
            }
            return Ok(None);
        };
        let as_constraint = self.stop_kind(props)?;
        let lim = self.stop_limits(jk, lk, le, cx)?;
        if as_constraint {
            return self.constraint_stop(&lim, lk, props, cx).map(Some);
        }
        let (stiffness, damping) = self.stop_gains(jk, decl, lk, props, cx)?;
        let law = self.stop_law(m, ji, stiffness, damping, &lim);
        let sd = hir::SpringDamper {
            name: format!("{}.stop", decl.name),
            span: lk.span,
            kind: hir::SpringKind::Joint { joint: ji, offset: Dag::ZERO },
            stiffness: Dag::ZERO,
            damping: Dag::ZERO,
            stiffness_span: None,
            damping_span: None,
            law: Some(law),
        };
        self.models[m].springs.push(Slot { decl: decl.clone(), state: Lazy::Done(sd) });
        Ok(None)
    }

    /// Whether `stop` asks for a rigid constraint rather than the default spring.
    fn stop_kind(&mut self, props: &Props<'a>) -> R<bool> {
        let mut as_constraint = false;
        if let Some((_, e)) = props.get("stop") {
            let is = |name: &str| matches!(&e.kind, ast::ExprKind::Path(p) if p.len() == 1 && p[0].name == name);
            if is("constraint") {
                as_constraint = true;
            } else if !is("spring") {
                return Err(
                    self.error(Diagnostic::error(Code::TypeMismatch, "`stop` is `spring` or `constraint`").at(e.span, "not a stop kind"))
                );
            }
        }
        Ok(as_constraint)
    }

    /// The joint's `limits`: a constant pair [lo, hi] in its coordinate's units, lo below hi.
    fn stop_limits(&mut self, jk: JointKind, lk: &ast::Ident, le: &ast::Expr, cx: &Cx) -> R<Vec<NodeId>> {
        let coord = if jk == JointKind::Prismatic { Dim::LENGTH } else { Dim::ANGLE };
        let v = self.eval(le, cx)?;
        let (lim, d) = match v {
            Value::Vector(e, d) if e.len() == 2 => (e, d),
            other => {
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, format!("`limits` is a pair [lo, hi], found {}", other.describe()))
                        .at(le.span, "not a pair")
                        .also(lk.span, "here"),
                ));
            }
        };
        if !d.compatible(coord) {
            return Err(self.error(
                Diagnostic::error(
                    Code::DimensionMismatch,
                    format!("the limits of a {} joint are {}, found {}", jk.name(), coord.describe(), d.describe()),
                )
                .at(le.span, format!("this is {}", d.describe())),
            ));
        }
        self.expect_static(&lim, le.span, "joint limits")?;
        if let (Some(lo), Some(hi)) = (self.dag.as_const(lim[0]), self.dag.as_const(lim[1])) {
            if lo >= hi {
                return Err(self.error(
                    Diagnostic::error(Code::NegativeCoefficient, "joint limits are [lo, hi] with lo below hi")
                        .at(le.span, "the lower limit is not below the upper one")
                        .hint("write the smaller limit first, e.g. `limits = [-30, 30] deg`"),
                ));
            }
        }
        Ok(lim)
    }

    /// The rigid stop of `stop = constraint`, with its coefficient of restitution (0 unless given).
    fn constraint_stop(&mut self, lim: &[NodeId], lk: &ast::Ident, props: &Props<'a>, cx: &Cx) -> R<hir::StopConstraint> {
        for key in ["stop_stiffness", "stop_damping"] {
            if let Some((k, _)) = props.get(key) {
                return Err(self.error(
                    Diagnostic::error(Code::NotAllowedHere, format!("`{key}` belongs to a spring stop, not to `stop = constraint`"))
                        .at(k.span, "a constraint stop is rigid")
                        .hint("remove it, or write `stop = spring`"),
                ));
            }
        }
        let restitution = match props.get("restitution") {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                let n = self.expect_scalar(v, Dim::NONE, e.span, Some(k.span))?;
                let x = self.expect_constant(&[n], e.span, "a coefficient of restitution")?[0];
                if !(0.0..=1.0).contains(&x) {
                    return Err(self.error(
                        Diagnostic::error(Code::NegativeCoefficient, format!("a coefficient of restitution lies in [0, 1], found {x}"))
                            .at(e.span, "out of range")
                            .hint("0: the joint stays at the stop; 1: it bounces back at the speed it came"),
                    ));
                }
                x
            }
            None => 0.0,
        };
        Ok(hir::StopConstraint { lo: lim[0], hi: lim[1], restitution, span: lk.span })
    }

    /// The stiffness and damping of a spring stop; `restitution` belongs to a constraint stop.
    fn stop_gains(&mut self, jk: JointKind, decl: &Decl<'a>, lk: &ast::Ident, props: &Props<'a>, cx: &Cx) -> R<(NodeId, NodeId)> {
        let (kd, cd) = if jk == JointKind::Prismatic {
            (Dim::STIFFNESS, Dim::DAMPING)
        } else {
            let (k, c, _) = spring_dims(jk);
            (k, c)
        };
        if let Some((k, _)) = props.get("restitution") {
            return Err(self.error(
                Diagnostic::error(Code::NotAllowedHere, "`restitution` belongs to `stop = constraint`")
                    .at(k.span, "a spring stop's rebound follows from its damping")
                    .hint("write `stop = constraint` for an impact with restitution, or use `stop_damping`"),
            ));
        }
        let stiffness = match props.get("stop_stiffness") {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                self.expect_scalar(v, kd, e.span, Some(k.span))?
            }
            None => {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, format!("joint `{}` has `limits` but no `stop_stiffness`", decl.name))
                        .at(lk.span, "how stiff are the stops?")
                        .hint(if jk == JointKind::Prismatic {
                            "add e.g. `stop_stiffness = 1e7 N/m`"
                        } else {
                            "add e.g. `stop_stiffness = 1e6 N*m/rad`"
                        }),
                ));
            }
        };
        let damping = match props.get("stop_damping") {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                self.expect_scalar(v, cd, e.span, Some(k.span))?
            }
            None => Dag::ZERO,
        };
        Ok((stiffness, damping))
    }

    /// The force law of both spring stops: each pushes back, only while the joint is past it.
    fn stop_law(&mut self, m: usize, ji: usize, stiffness: NodeId, damping: NodeId, lim: &[NodeId]) -> NodeId {
        let q = self.measure_var(m, Measure::Coordinate { joint: ji });
        let u = self.measure_var(m, Measure::Rate { joint: ji });
        let side = |el: &mut Self, bound: NodeId, upper: bool| {
            let pen = el.dag.sub(q, bound);
            let kp = el.dag.mul(stiffness, pen);
            let cu = el.dag.mul(damping, u);
            let f = el.dag.add(kp, cu);
            let (inside, clipped) = if upper {
                (el.dag.bin(BinOp::Lt, bound, q), el.dag.bin(BinOp::Max, f, Dag::ZERO))
            } else {
                (el.dag.bin(BinOp::Lt, q, bound), el.dag.bin(BinOp::Min, f, Dag::ZERO))
            };
            el.dag.select(inside, clipped, Dag::ZERO)
        };
        let hi = side(self, lim[1], true);
        let lo = side(self, lim[0], false);
        self.dag.add(hi, lo)
    }
}
