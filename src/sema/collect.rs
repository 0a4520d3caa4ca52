//! Collecting the declarations of a model: `for` loops, `if` statements and component
//! instances expanded, every element registered under its full name (its slot evaluated
//! later, lazily).

use super::components::Level;
use super::eval::{Cx, Elaborator, Lazy};
use super::hir::JointKind;
use super::model::{Decl, Group, MName, Slot};
use super::units::Dim;
use super::value::Value;
use crate::diag::{Code, Diagnostic};
use crate::syntax::ast::{self, Stmt, StmtKind};

impl<'a> Elaborator<'a> {
    /// Registers a `const` of a model or component (at the top of its block) as a model slot.
    pub(super) fn declare_const(&mut self, m: usize, s: &'a Stmt, cx: &Cx) {
        let StmtKind::Const { name, .. } = &s.kind else { return };
        let i = self.models[m].consts.len();
        let full = format!("{}{}", self.prefix(m, cx.instance), name.name);
        if self.declare(m, &full, name.span, MName::Const(i)) {
            let d = Decl { stmt: s, name: full, name_span: name.span, env: cx.env.clone(), module: cx.module, instance: cx.instance };
            self.models[m].consts.push(Slot { decl: d, state: Lazy::Todo });
        }
    }

    /// Collects entity declarations, expanding `for` loops, `if` statements and component
    /// instances.
    pub(super) fn collect(&mut self, m: usize, stmts: &'a [Stmt], cx: &Cx, level: Level) {
        for s in stmts {
            if self.misplaced(s, level) {
                continue;
            }
            match &s.kind {
                StmtKind::Param { .. } | StmtKind::Const { .. } | StmtKind::Property { .. } => {}
                StmtKind::Instance { .. } => self.instantiate(m, s, cx),
                StmtKind::Group { name, items } => {
                    let Ok(full) = self.decl_name(m, name, cx) else { continue };
                    let k = self.models[m].groups.len();
                    if self.declare(m, &full, name.ident.span, MName::Group(k)) {
                        self.models[m].groups.push(Group { name: full, span: name.ident.span, items, cx: cx.clone() });
                    }
                }
                StmtKind::If { cond, then, otherwise } => {
                    let Ok(taken) = self.static_condition(cond, cx) else { continue };
                    let block = if taken { Some(then) } else { otherwise.as_ref() };
                    if let Some(b) = block {
                        self.collect(m, &b.stmts, cx, Level::Nested);
                    }
                }
                StmtKind::Body { name, .. }
                | StmtKind::Joint { name, .. }
                | StmtKind::Spring { name, .. }
                | StmtKind::Output { name, .. }
                | StmtKind::Input { name, .. }
                | StmtKind::Runway { name, .. }
                | StmtKind::State { name, .. }
                | StmtKind::Coupler { name, .. }
                | StmtKind::Aero { name, .. }
                | StmtKind::Aerodynamics { name, .. }
                | StmtKind::Contact { name, .. } => self.declare_element(m, s, name, cx),
                StmtKind::For { var, start, end, body } => {
                    if !self.expand_loop(m, var, start, end, body, cx) {
                        return;
                    }
                }
                StmtKind::Point { .. } => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "a `point` belongs inside a body block")
                            .at(s.span, "not inside a body")
                            .hint("write `point tip = [1, 0] m` inside `body … { }`; for a point on the ground use `ground @ [x, y, z] m`"),
                    );
                }
                StmtKind::Set { .. } | StmtKind::Initial { .. } | StmtKind::Record { .. } | StmtKind::Report { .. } => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "`set`, `initial`, `record` and `report` belong in an analysis")
                            .at(s.span, "inside a model")
                            .hint("put them in `simulate NAME on MODEL { … }`"),
                    );
                }
                StmtKind::Node { .. } | StmtKind::MeshElement { .. } => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "nodes and elements belong in a `mesh { … }` block")
                            .at(s.span, "inside a model")
                            .hint(
                                "write `const frame = mesh { node a = …; beam3d(a, b, …) }` and use it as a flexible body's `mesh = frame`",
                            ),
                    );
                }
                StmtKind::When { .. } => {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "an event `when …` belongs in a `simulate` analysis")
                            .at(s.span, "inside a model")
                            .hint("put it in `simulate NAME on MODEL { … }`: events act on one run"),
                    );
                }
            }
        }
    }

    /// Reports a parameter, constant or property where it cannot be (in a loop, a condition
    /// or a component); true if it was one.
    fn misplaced(&mut self, s: &Stmt, level: Level) -> bool {
        match &s.kind {
            StmtKind::Param { name, .. } | StmtKind::Const { name, .. } if level == Level::Nested => {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, format!("`{}` cannot be declared inside `for` or `if`", name.name))
                        .at(s.span, "declared in a loop or a condition")
                        .hint("declare parameters and constants at the top of the model or component"),
                );
            }
            StmtKind::Param { name, .. } if level == Level::Component => {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, format!("a component cannot declare the parameter `{}`", name.name))
                        .at(s.span, "`param` in a component")
                        .hint("make it a parameter of the component, `component NAME(…, k: N/m = …)`, and pass the model's `param` to it"),
                );
            }
            StmtKind::Property { key, .. } if level == Level::Component => {
                self.error(
                    Diagnostic::error(Code::UnknownProperty, format!("a component has no property `{}`", key.name))
                        .at(key.span, "property of a component")
                        .hint("`space` and `gravity` belong to the model; a component's values are its parameters"),
                );
            }
            StmtKind::Property { key, .. } if level == Level::Nested => {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, format!("`{}` cannot be given inside `for` or `if`", key.name))
                        .at(key.span, "a model property in a loop or a condition")
                        .hint("give `space` and `gravity` once, at the top of the model"),
                );
            }
            _ => return false,
        }
        true
    }

    /// Registers a body, joint, spring-damper, output, input, runway or contact under its
    /// full name.
    fn declare_element(&mut self, m: usize, s: &'a Stmt, name: &ast::DeclName, cx: &Cx) {
        if self.shadows_parameter(m, &name.ident, cx) {
            return;
        }
        let Ok(full) = self.decl_name(m, name, cx) else { return };
        let decl =
            Decl { stmt: s, name: full.clone(), name_span: name.span, env: cx.env.clone(), module: cx.module, instance: cx.instance };
        let st = &mut self.models[m];
        let what = match &s.kind {
            StmtKind::Body { .. } => MName::Body(st.bodies.len()),
            StmtKind::Joint { .. } => MName::Joint(st.joints.len()),
            StmtKind::Spring { .. } => MName::Spring(st.springs.len()),
            StmtKind::Input { .. } => MName::Input(st.inputs.len()),
            StmtKind::Runway { .. } => MName::Runway(st.runways.len()),
            StmtKind::State { .. } => MName::State(st.states.len()),
            StmtKind::Coupler { .. } => MName::Coupler(st.couplers.len()),
            StmtKind::Aero { .. } => MName::Aero(st.aeros.len()),
            StmtKind::Aerodynamics { .. } => MName::Airframe(st.airframes.len()),
            StmtKind::Contact { .. } => MName::Contact(st.contacts.len()),
            _ => MName::Output(st.outputs.len()),
        };
        if full == "ground" {
            self.error(
                Diagnostic::error(Code::DuplicateName, "`ground` is the fixed world frame and cannot be redeclared")
                    .at(name.span, "reserved name"),
            );
            return;
        }
        if !self.declare(m, &full, name.span, what) {
            return;
        }
        let st = &mut self.models[m];
        match &s.kind {
            StmtKind::Body { .. } => st.bodies.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::Joint { kind, .. } => {
                st.joint_kinds.push(JointKind::from_name(&kind.name));
                st.joints.push(Slot { decl, state: Lazy::Todo })
            }
            StmtKind::Spring { .. } => st.springs.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::Input { .. } => st.inputs.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::Runway { .. } => st.runways.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::State { .. } => {
                st.state_heads.push(Slot { decl: decl.clone(), state: Lazy::Todo });
                st.states.push(Slot { decl, state: Lazy::Todo })
            }
            StmtKind::Contact { .. } => st.contacts.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::Coupler { .. } => st.couplers.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::Aero { .. } => st.aeros.push(Slot { decl, state: Lazy::Todo }),
            StmtKind::Aerodynamics { .. } => st.airframes.push(Slot { decl, state: Lazy::Todo }),
            _ => st.outputs.push(Slot { decl, state: Lazy::Todo }),
        }
    }

    /// Expands `for var in start..end { body }`; false when the expansion limit is passed
    /// (elaboration stops).
    fn expand_loop(&mut self, m: usize, var: &ast::Ident, start: &ast::Expr, end: &ast::Expr, body: &'a ast::Block, cx: &Cx) -> bool {
        let (Ok(a), Ok(b)) = (self.const_index(start, cx), self.const_index(end, cx)) else { return true };
        // Loops are expanded here: all of them together (nested loops multiply)
        // are bounded, so no text expands without end.
        // Each iteration costs its statements (at least one).
        let count = (b.saturating_sub(a).max(0) as u64).saturating_mul(body.stmts.len().max(1) as u64);
        let limit = self.limits.loop_expansion;
        if self.over_limit || self.loop_expansion.saturating_add(count) > limit {
            self.over_limit(
                "loop_expansion",
                limit,
                format!("the `for` loops of this compilation expand to more than {limit} statements"),
                start.span.to(end.span),
                "this loop passes the limit",
            );
            return false;
        }
        self.loop_expansion += count;
        for i in a..b {
            if self.over_limit {
                break;
            }
            let mut icx = cx.clone();
            let n = self.dag.constant(i as f64);
            icx.env.push((var.name.clone(), Value::Num(n, Dim::NONE)));
            self.collect(m, &body.stmts, &icx, Level::Nested);
        }
        true
    }
}
