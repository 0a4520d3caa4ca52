//! Facts about one element or one expression of a file, for the language server's hover.
//!
//! The file is elaborated as `mbdc check` elaborates it (errors elsewhere do not matter: an
//! element that failed is simply not described); then an element is read from its
//! elaborated form, and an expression is evaluated where it stands — in the scope of the
//! element whose statement contains it (its loop variables and component instance
//! included), else of its model, else of its file. Its dimension therefore comes from the
//! same checks as every other expression's; nothing here checks units again.

use super::eval::{Cx, Elaborator, Lazy};
use super::hir::{self, BodyRef};
use super::model::{Decl, ModelState, Slot};
use super::units::Dim;
use super::value::Value;
use crate::diag::Diagnostics;
use crate::eqn::{NodeId, Var};
use crate::source::{FileId, SourceMap, Span};
use crate::syntax::ast;

/// What a hover shows about the element declared at a name and about an expression.
#[derive(Clone, Debug, Default)]
pub struct Probe {
    /// Lines about the element (`mass 2 kg`, `revolute joint: 1 degree of freedom`), empty when
    /// the name declares no elaborated element.
    pub element: Vec<String>,
    /// The expression's kind, dimension and, when it is known at compile time, its value
    /// (`a length (m) = 0.5 m`); `None` where it cannot be evaluated on its own.
    pub expression: Option<String>,
}

/// Elaborates the file `root` (already in `sources`, with the texts it uses) and describes
/// the element declared at `name` (the span of its name) and the expression `expr` (parsed
/// from the same text, so its spans name `root`).
pub fn probe(sources: &mut SourceMap, root: FileId, name: Option<Span>, expr: Option<&ast::Expr>) -> Probe {
    let mut diags = Diagnostics::new();
    let modules = super::load(sources, root, &mut diags);
    let mut out = Probe::default();
    if modules.is_empty() || diags.has_errors() {
        return out;
    }
    let mut el = Elaborator::new(&modules, sources);
    el.elaborate_all();
    if let Some(span) = name {
        out.element = element_facts(&el, span);
    }
    if let Some(e) = expr {
        out.expression = expression_facts(&mut el, e);
    }
    out
}

/// The facts of the element whose name is at `span`, in the first model that declares it.
fn element_facts(el: &Elaborator, span: Span) -> Vec<String> {
    for (m, ms) in el.models.iter().enumerate() {
        let hit = |decl: &Decl| decl.name_span == span;
        let mut lines = Vec::new();
        if let Some(i) = ms.params.iter().position(|s| hit(&s.decl)) {
            if let Lazy::Done((dim, _)) = &ms.params[i].state {
                let value = param_value(el, m, i, 0).map(|v| format!(" = {}", quantity(v, *dim))).unwrap_or_default();
                lines.push(format!("parameter: {}{value} (default)", dim.describe()));
            }
        } else if let Some(Lazy::Done(b)) = done(&ms.bodies, hit) {
            lines.extend(body_facts(el, b));
        } else if let Some(Lazy::Done(j)) = done(&ms.joints, hit) {
            lines.push(format!("{} joint: {} degree(s) of freedom", j.kind.name(), j.kind.dof(ms.space)));
            lines.push(format!("from `{}` to `{}`", body_name(ms, j.parent), body_name(ms, j.child)));
            lines.push(format!("at [{}] m (world)", vector(&j.position.map(|n| el.dag.as_const(n)))));
        } else if let Some(Lazy::Done(s)) = done(&ms.springs, hit) {
            lines.push(match &s.kind {
                hir::SpringKind::PointToPoint { .. } => "spring-damper between two points".to_string(),
                hir::SpringKind::Joint { .. } => "spring-damper on a joint's coordinate".to_string(),
            });
            if let Some(k) = el.dag.as_const(s.stiffness) {
                lines.push(format!("k = {k} (SI)"));
            }
            if let Some(c) = el.dag.as_const(s.damping) {
                lines.push(format!("c = {c} (SI)"));
            }
        } else if let Some(Lazy::Done(o)) = done(&ms.outputs, hit) {
            let n = o.components.len();
            let shape = if n == 1 { String::from("scalar") } else { format!("{n}-vector") };
            lines.push(format!("output: {shape}, {} [{}]", o.dim.describe(), o.unit));
        } else if let Some(Lazy::Done(i)) = done(&ms.inputs, hit) {
            lines.push(format!("input of the linear model: {}", i.dim.describe()));
        } else if let Some(Lazy::Done(c)) = done(&ms.contacts, hit) {
            let r = el.dag.as_const(c.radius).map(|r| quantity(r, Dim::LENGTH)).unwrap_or_else(|| "a parameter".into());
            lines.push(format!("contact on runway `{}`, radius {r}", ms.runways.get(c.runway).map_or("?", |s| s.decl.name.as_str())));
        } else if let Some(Lazy::Done(v)) = done(&ms.consts, hit) {
            lines.push(format!("constant: {}", value_facts(el, Some(m), v)));
        } else {
            continue;
        }
        lines.push(format!("in model `{}`", ms.display));
        return lines;
    }
    Vec::new()
}

/// The state of the slot whose declaration `hit` picks.
fn done<'s, 'a, T>(slots: &'s [Slot<'a, T>], hit: impl Fn(&Decl) -> bool) -> Option<&'s Lazy<T>> {
    slots.iter().find(|s| hit(&s.decl)).map(|s| &s.state)
}

fn body_facts(el: &Elaborator, b: &hir::Body) -> Vec<String> {
    let kind = if b.flexible.is_some() { "flexible body" } else { "rigid body" };
    let mass = el.dag.as_const(b.mass).map(|m| quantity(m, Dim::MASS)).unwrap_or_else(|| "set by parameters".into());
    let mut lines = vec![format!("{kind}: mass {mass}")];
    if let Some(f) = &b.flexible {
        let hz: Vec<String> = f.basis.frequencies.iter().take(3).map(|w| number(w / std::f64::consts::TAU)).collect();
        lines.push(format!("{} modes (first: {} Hz), {} mesh nodes", f.basis.frequencies.len(), hz.join(", "), f.mesh.nodes.len()));
    }
    let points: Vec<&str> = b.points.iter().map(|p| p.name.as_str()).collect();
    if !points.is_empty() {
        lines.push(format!("points: {}", points.join(", ")));
    }
    lines
}

fn body_name(ms: &ModelState, b: BodyRef) -> String {
    match b {
        BodyRef::Ground => "ground".into(),
        BodyRef::Body(i) => ms.bodies.get(i).map_or_else(|| "?".into(), |s| s.decl.name.clone()),
    }
}

/// The default of parameter `i` of model `m`, through the parameters it depends on.
fn param_value(el: &Elaborator, m: usize, i: usize, depth: usize) -> Option<f64> {
    let Lazy::Done((_, node)) = &el.models[m].params.get(i)?.state else { return None };
    evaluate(el, Some(m), *node, depth)
}

/// The value of a node at the parameters' defaults (`None`: it varies with time or state).
fn evaluate(el: &Elaborator, m: Option<usize>, node: NodeId, depth: usize) -> Option<f64> {
    if let Some(v) = el.dag.as_const(node) {
        return Some(v);
    }
    // Parameter defaults may name earlier parameters; a chain longer than this is a cycle,
    // which the elaborator has reported.
    if depth > 64 {
        return None;
    }
    let m = m?;
    let v = el.dag.eval(&[node], |var| match var {
        Var::P(j) => param_value(el, m, j as usize, depth + 1).unwrap_or(f64::NAN),
        _ => f64::NAN,
    })[0];
    v.is_finite().then_some(v)
}

/// Evaluates `e` in the scope of the innermost element statement that contains it.
fn expression_facts(el: &mut Elaborator, e: &ast::Expr) -> Option<String> {
    let (m, cx) = context(el, e.span)?;
    let v = el.eval(e, &cx).ok()?;
    Some(value_facts(el, m, &v))
}

/// The model and scope an expression at `span` is read in.
fn context(el: &Elaborator, span: Span) -> Option<(Option<usize>, Cx)> {
    let inside = |s: Span| s.file == span.file && s.start <= span.start && span.end <= s.end;
    let mut best: Option<(u32, usize, Decl)> = None;
    for (m, ms) in el.models.iter().enumerate() {
        let decls = ms
            .params
            .iter()
            .map(|s| &s.decl)
            .chain(ms.consts.iter().map(|s| &s.decl))
            .chain(ms.bodies.iter().map(|s| &s.decl))
            .chain(ms.joints.iter().map(|s| &s.decl))
            .chain(ms.springs.iter().map(|s| &s.decl))
            .chain(ms.outputs.iter().map(|s| &s.decl))
            .chain(ms.inputs.iter().map(|s| &s.decl))
            .chain(ms.runways.iter().map(|s| &s.decl))
            .chain(ms.contacts.iter().map(|s| &s.decl));
        for d in decls {
            let s = d.stmt.span;
            if inside(s) && best.as_ref().is_none_or(|(len, _, _)| s.end - s.start < *len) {
                best = Some((s.end - s.start, m, d.clone()));
            }
        }
    }
    if let Some((_, m, d)) = best {
        return Some((Some(m), el.cx_decl(m, &d)));
    }
    if let Some(m) = el.models.iter().position(|ms| inside(ms.decl.span)) {
        return Some((Some(m), Cx::model(el.models[m].module, m)));
    }
    let module = el.modules.iter().position(|md| md.file == span.file)?;
    Some((None, Cx::file(module)))
}

/// "a length (m) = 0.5 m", "a 3-vector (m) = [0, 1, 0] m", "a body".
fn value_facts(el: &Elaborator, m: Option<usize>, v: &Value) -> String {
    match v {
        Value::Num(n, d) => match evaluate(el, m, *n, 0) {
            Some(x) => format!("{} = {}", d.describe(), quantity(x, *d)),
            None => format!("{} (varies with time or state)", d.describe()),
        },
        Value::Vector(ns, d) => {
            let xs: Vec<Option<f64>> = ns.iter().map(|n| evaluate(el, m, *n, 0)).collect();
            if xs.iter().all(Option::is_some) {
                format!("{} = [{}] {}", v.describe(), vector(&xs), d.si_unit())
            } else {
                v.describe()
            }
        }
        _ => v.describe(),
    }
}

fn vector(xs: &[Option<f64>]) -> String {
    xs.iter().map(|x| x.map_or_else(|| "?".to_string(), number)).collect::<Vec<_>>().join(", ")
}

/// A value in SI with its unit: `0.5 m`, `2 kg`, `1.5` (dimensionless).
fn quantity(v: f64, d: Dim) -> String {
    if d == Dim::NONE {
        number(v)
    } else {
        format!("{} {}", number(v), d.si_unit())
    }
}

/// A number with 6 significant digits, in exponent form only when very large or small.
fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-4..1e7).contains(&v.abs()) {
        return format!("{v:e}");
    }
    let decimals = (5 - v.abs().log10().floor() as i32).clamp(0, 10) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
