//! Elaboration of `modes` analyses.

use crate::diag::{Code, Diagnostic};
use crate::sema::eval::{Cx, Elaborator, R};
use crate::sema::hir::{self};
use crate::sema::units::Dim;
use crate::sema::value::Value;
use crate::syntax::ast::{self, StmtKind};

impl<'a> Elaborator<'a> {
    pub(super) fn modes_analysis(&mut self, m: usize, module: usize, a: &'a ast::AnalysisDecl) -> R<hir::ModesAnalysis> {
        let cx = Cx::model(module, m);
        let props = self.props("a modes analysis", &a.body.stmts, &[], &["body", "count", "rotation", "axis"]);
        for s in &a.body.stmts {
            if !matches!(s.kind, StmtKind::Property { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "a modes analysis holds properties only").at(s.span, "not allowed here"),
                );
                return Err(crate::sema::eval::Reported);
            }
        }
        // The flexible bodies of the model, elaborated.
        let nb = self.models[m].bodies.len();
        let mut flexible = Vec::new();
        let mut broken = false;
        for b in 0..nb {
            match self.body(m, b) {
                Ok(body) if body.flexible.is_some() => flexible.push((b, body.name.clone())),
                Ok(_) => {}
                // Already reported; the analysis cannot say more.
                Err(_) => broken = true,
            }
        }
        if broken {
            return Err(crate::sema::eval::Reported);
        }
        let body = match props.get("body") {
            Some((_, e)) => {
                let v = self.eval(e, &cx)?;
                match v {
                    Value::Entity(crate::sema::value::Entity::Body(hir::BodyRef::Body(b))) if flexible.iter().any(|f| f.0 == b) => b,
                    _ => {
                        return Err(self.error(
                            Diagnostic::error(Code::WrongKind, "`body` of a modes analysis is a flexible body")
                                .at(e.span, "not a flexible body")
                                .note(format!(
                                    "flexible bodies of this model: {}",
                                    flexible.iter().map(|f| f.1.as_str()).collect::<Vec<_>>().join(", ")
                                )),
                        ))
                    }
                }
            }
            None => match flexible.as_slice() {
                [(b, _)] => *b,
                [] => {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, "a modes analysis needs a flexible body, and this model has none")
                            .at(a.name.span, "here"),
                    ))
                }
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::MissingProperty, "this model has several flexible bodies: say which with `body = …`")
                            .at(a.name.span, "here")
                            .note(format!("flexible bodies: {}", flexible.iter().map(|f| f.1.as_str()).collect::<Vec<_>>().join(", "))),
                    ))
                }
            },
        };
        let count = match props.get("count") {
            Some((k, e)) => {
                let v = self.positive_constant(e, &cx, Dim::NONE, k.span, "the number of modes")?;
                if v.fract() != 0.0 {
                    return Err(
                        self.error(Diagnostic::error(Code::BadFunctionArgument, "`count` is a whole number").at(e.span, "not an integer"))
                    );
                }
                Some(v as usize)
            }
            None => None,
        };
        let rotation = match props.get("rotation") {
            Some((_, e)) => {
                let v = self.eval(e, &cx)?;
                let arg = crate::sema::eval::CallArg { name: None, value: v, span: e.span };
                let (w, _) = self.angular_frequency(&arg)?;
                let axis = match props.get("axis") {
                    Some((k, ax)) => {
                        let v = self.eval(ax, &cx)?;
                        let p = self.expect_vec3(v, Dim::NONE, ax.span, Some(k.span))?;
                        let c = self.expect_constant(&p, ax.span, "the rotation axis")?;
                        let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                        if n == 0.0 {
                            return Err(
                                self.error(Diagnostic::error(Code::ZeroAxis, "the rotation axis has zero length").at(ax.span, "here"))
                            );
                        }
                        [c[0] / n, c[1] / n, c[2] / n]
                    }
                    None => [0.0, 0.0, 1.0],
                };
                Some(crate::fem::modal::Rotation { speed: w, axis })
            }
            None => None,
        };
        Ok(hir::ModesAnalysis { body, count, rotation })
    }
}
