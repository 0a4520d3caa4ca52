//! What a file declares and where, read from its syntax tree: every declaration with its
//! name's span (for go-to-definition, hover and document symbols), the blocks with their kind
//! (for completion of keys), the property keys, and the expressions with the item they
//! stand in. Names are resolved as the language scopes them (§1, §12, §19): local names
//! (loop variables, function and component parameters) first, then the elements of the
//! enclosing model or component (an analysis sees its model's), then the file's items.

use super::docs::Block;
use crate::kinds::JointKind;
use crate::source::Span;
use crate::syntax::ast::{self, Expr, ExprKind, Ident, Item, Stmt, StmtKind};

/// The kind of a declaration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Const,
    Fn,
    Model,
    Component,
    Analysis,
    Airfoil,
    Rotor,
    Param,
    Body,
    Joint,
    Spring,
    Output,
    Input,
    State,
    Coupler,
    Aero,
    Aerodynamics,
    Runway,
    Contact,
    Point,
    Instance,
    Group,
    Event,
    /// A loop variable, or a parameter of a function, component or model.
    Local,
    /// A name a `use` brings in (its target is in another module).
    Import,
}

impl Kind {
    pub fn word(self) -> &'static str {
        match self {
            Kind::Const => "const",
            Kind::Fn => "fn",
            Kind::Model => "model",
            Kind::Component => "component",
            Kind::Analysis => "analysis",
            Kind::Airfoil => "airfoil",
            Kind::Rotor => "rotor",
            Kind::Param => "param",
            Kind::Body => "body",
            Kind::Joint => "joint",
            Kind::Spring => "spring_damper",
            Kind::Output => "output",
            Kind::Input => "input",
            Kind::State => "state",
            Kind::Coupler => "coupler",
            Kind::Aero => "aero",
            Kind::Aerodynamics => "aerodynamics",
            Kind::Runway => "runway",
            Kind::Contact => "contact",
            Kind::Point => "point",
            Kind::Instance => "instance",
            Kind::Group => "group",
            Kind::Event => "event",
            Kind::Local => "local",
            Kind::Import => "use",
        }
    }
}

/// One declaration.
#[derive(Clone, Debug)]
pub struct Def {
    pub name: String,
    pub kind: Kind,
    pub name_span: Span,
    /// The whole declaration.
    pub span: Span,
    /// What kind of it: `revolute`, `rigid`, an analysis' kind, a parameter's unit.
    pub detail: String,
    /// The declaration it is part of (an element's model, a point's body).
    pub parent: Option<usize>,
    /// The top-level item it stands in.
    pub item: usize,
    /// Where a local name is visible.
    pub scope: Option<Span>,
    /// For a `use` name: the module path or file, and the item named (`None`: the module).
    pub import: Option<(ast::UseTarget, Option<String>)>,
}

/// The declarations, keys and blocks of one file.
pub struct Index<'f> {
    pub file: &'f ast::File,
    pub defs: Vec<Def>,
    /// Property keys with the block they stand in.
    pub keys: Vec<(&'f Ident, Block)>,
    /// Blocks (their braces' span) with their kind and item.
    pub blocks: Vec<(Span, Block, usize)>,
    /// Expressions that are not part of another expression, with their item.
    pub roots: Vec<(&'f Expr, usize)>,
    /// Names that refer to elements without being expressions (`set NAME`, record items).
    pub names: Vec<(&'f Ident, usize)>,
}

impl<'f> Index<'f> {
    pub fn new(file: &'f ast::File) -> Index<'f> {
        let mut ix = Index { file, defs: Vec::new(), keys: Vec::new(), blocks: Vec::new(), roots: Vec::new(), names: Vec::new() };
        for (i, item) in file.items.iter().enumerate() {
            ix.item(i, item);
        }
        ix
    }

    fn def(&mut self, name: &Ident, kind: Kind, span: Span, detail: impl Into<String>, parent: Option<usize>, item: usize) -> usize {
        self.defs.push(Def {
            name: name.name.clone(),
            kind,
            name_span: name.span,
            span,
            detail: detail.into(),
            parent,
            item,
            scope: None,
            import: None,
        });
        self.defs.len() - 1
    }

    fn local(&mut self, name: &Ident, scope: Span, detail: String, item: usize) {
        let d = self.def(name, Kind::Local, name.span, detail, None, item);
        self.defs[d].scope = Some(scope);
    }

    fn params(&mut self, params: &'f [ast::FnParam], scope: Span, item: usize) {
        for p in params {
            let ty = p.ty.as_ref().map_or(String::new(), type_text);
            self.local(&p.name, scope, ty, item);
            if let Some(d) = &p.default {
                self.roots.push((d, item));
            }
        }
    }

    fn item(&mut self, i: usize, item: &'f Item) {
        match item {
            Item::Use(u) => self.use_names(i, u),
            Item::Const(c) => {
                self.def(&c.name, Kind::Const, c.span, c.ty.as_ref().map_or(String::new(), type_text), None, i);
                self.roots.push((&c.value, i));
            }
            Item::Fn(f) => {
                self.def(&f.name, Kind::Fn, f.span, "", None, i);
                self.params(&f.params, f.span, i);
                self.roots.push((&f.body, i));
            }
            Item::Model(m) => {
                let d = self.def(&m.name, Kind::Model, m.span, "", None, i);
                self.params(&m.params, m.span, i);
                self.blocks.push((m.body.span, Block::Model, i));
                self.stmts(&m.body.stmts, i, d, Block::Model);
            }
            Item::Component(c) => {
                let d = self.def(&c.name, Kind::Component, c.span, "", None, i);
                self.params(&c.params, c.span, i);
                self.blocks.push((c.body.span, Block::Component, i));
                self.stmts(&c.body.stmts, i, d, Block::Component);
            }
            Item::Airfoil(a) => {
                let d = self.def(&a.name, Kind::Airfoil, a.span, "", None, i);
                self.blocks.push((a.body.span, Block::Airfoil, i));
                self.stmts(&a.body.stmts, i, d, Block::Airfoil);
            }
            Item::Rotor(r) => {
                let d = self.def(&r.name, Kind::Rotor, r.span, "", None, i);
                self.blocks.push((r.body.span, Block::Rotor, i));
                self.stmts(&r.body.stmts, i, d, Block::Rotor);
            }
            Item::Analysis(a) => {
                let on = a.model.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join("::");
                let d = self.def(&a.name, Kind::Analysis, a.span, format!("{} on {on}", a.kind.name), None, i);
                for arg in a.model_args.iter().flatten() {
                    self.roots.push((&arg.value, i));
                }
                let kind =
                    crate::sema::analysis::SUPPORTED.iter().chain(&["performance"]).find(|k| **k == a.kind.name).copied().unwrap_or("");
                self.blocks.push((a.body.span, Block::Analysis(kind), i));
                self.stmts(&a.body.stmts, i, d, Block::Analysis(kind));
            }
        }
    }

    fn use_names(&mut self, i: usize, u: &'f ast::UseDecl) {
        let add = |ix: &mut Index<'f>, name: &Ident, item: Option<String>| {
            let d = ix.def(name, Kind::Import, u.span, "", None, i);
            ix.defs[d].import = Some((u.target.clone(), item));
        };
        match &u.target {
            ast::UseTarget::File { .. } => {
                if let Some(a) = &u.alias {
                    add(self, a, None);
                }
            }
            ast::UseTarget::Path { segments, tail } => match tail {
                ast::UseTail::Group(names) => {
                    for n in names {
                        add(self, n, Some(n.name.clone()));
                    }
                }
                ast::UseTail::Glob(_) => {}
                ast::UseTail::None => {
                    let last = &segments[segments.len() - 1];
                    let shown = u.alias.as_ref().unwrap_or(last);
                    // `use std::shapes` names the module; `use std::shapes::rod` an item.
                    let item = crate::source::STDLIB
                        .iter()
                        .all(|(m, _)| *m != segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join("::"))
                        .then(|| last.name.clone());
                    add(self, shown, item);
                }
            },
        }
    }

    fn stmts(&mut self, stmts: &'f [Stmt], item: usize, parent: usize, block: Block) {
        for s in stmts {
            self.stmt(s, item, parent, block);
        }
    }

    fn block(&mut self, b: &'f ast::Block, kind: Block, item: usize, parent: usize) {
        self.blocks.push((b.span, kind, item));
        self.stmts(&b.stmts, item, parent, kind);
    }

    fn args(&mut self, args: &'f [ast::Arg], item: usize, block: Block) {
        for a in args {
            if let Some(n) = &a.name {
                self.keys.push((n, block));
            }
            self.roots.push((&a.value, item));
        }
    }

    fn decl(&mut self, name: &'f ast::DeclName, kind: Kind, s: &Stmt, detail: String, parent: usize, item: usize) -> usize {
        if let Some(ix) = &name.index {
            self.roots.push((ix, item));
        }
        self.def(&name.ident, kind, s.span, detail, Some(parent), item)
    }

    fn stmt(&mut self, s: &'f Stmt, item: usize, parent: usize, block: Block) {
        match &s.kind {
            StmtKind::Param { name, ty, value } | StmtKind::Const { name, ty, value } => {
                let kind = if matches!(s.kind, StmtKind::Param { .. }) { Kind::Param } else { Kind::Const };
                self.def(name, kind, s.span, ty.as_ref().map_or(String::new(), type_text), Some(parent), item);
                self.roots.push((value, item));
            }
            StmtKind::Body { name, kind, body } => {
                let d = self.decl(name, Kind::Body, s, kind.name.clone(), parent, item);
                let b = if kind.name == "flexible" { Block::FlexibleBody } else { Block::RigidBody };
                if let Some(body) = body {
                    self.block(body, b, item, d);
                }
            }
            StmtKind::Joint { name, kind, args, body, .. } => {
                let d = self.decl(name, Kind::Joint, s, kind.name.clone(), parent, item);
                let b = JointKind::from_name(&kind.name).map_or(Block::UnknownJoint, Block::Joint);
                self.args(args, item, b);
                if let Some(body) = body {
                    self.block(body, b, item, d);
                }
            }
            StmtKind::Spring { name, on, args, body } => {
                let d =
                    self.decl(name, Kind::Spring, s, if on.is_some() { "on a joint" } else { "between two points" }.into(), parent, item);
                let b = if on.is_some() { Block::JointSpring } else { Block::Spring };
                if let Some(on) = on {
                    self.roots.push((on, item));
                }
                self.args(args, item, b);
                if let Some(body) = body {
                    self.block(body, b, item, d);
                }
            }
            StmtKind::Output { name, value, unit } => {
                let unit = unit.as_ref().map_or(String::new(), unit_text);
                self.decl(name, Kind::Output, s, unit, parent, item);
                self.roots.push((value, item));
            }
            StmtKind::Input { name, target, body } => {
                let d = self.decl(name, Kind::Input, s, String::new(), parent, item);
                self.roots.push((target, item));
                if let Some(body) = body {
                    self.block(body, Block::Input, item, d);
                }
            }
            StmtKind::State { name, body } => {
                let d = self.decl(name, Kind::State, s, String::new(), parent, item);
                self.block(body, Block::State, item, d);
            }
            StmtKind::Coupler { name, args, body } => {
                let d = self.decl(name, Kind::Coupler, s, String::new(), parent, item);
                self.args(args, item, Block::Coupler);
                self.block(body, Block::Coupler, item, d);
            }
            StmtKind::Aero { name, args, body } => {
                let d = self.decl(name, Kind::Aero, s, String::new(), parent, item);
                self.args(args, item, Block::Aero);
                self.block(body, Block::Aero, item, d);
            }
            StmtKind::Aerodynamics { name, args, body } => {
                let d = self.decl(name, Kind::Aerodynamics, s, String::new(), parent, item);
                self.args(args, item, Block::Aerodynamics);
                self.block(body, Block::Aerodynamics, item, d);
            }
            StmtKind::Runway { name, body } => {
                let d = self.decl(name, Kind::Runway, s, String::new(), parent, item);
                self.block(body, Block::Runway, item, d);
            }
            StmtKind::Contact { name, kind, args, body, .. } => {
                let d = self.decl(name, Kind::Contact, s, kind.name.clone(), parent, item);
                self.args(args, item, Block::Contact);
                if let Some(body) = body {
                    self.block(body, Block::Contact, item, d);
                }
            }
            StmtKind::Point { name, value, body } => {
                let d = self.decl(name, Kind::Point, s, String::new(), parent, item);
                self.roots.push((value, item));
                if let Some(body) = body {
                    self.block(body, Block::NodePoint, item, d);
                }
            }
            StmtKind::Instance { name, component, args, .. } => {
                let path = component.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join("::");
                self.decl(name, Kind::Instance, s, path, parent, item);
                for a in args {
                    self.roots.push((&a.value, item));
                }
            }
            StmtKind::Group { name, items } => {
                self.decl(name, Kind::Group, s, String::new(), parent, item);
                self.record_items(items, item);
            }
            StmtKind::If { cond, then, otherwise } => {
                self.roots.push((cond, item));
                self.stmts(&then.stmts, item, parent, block);
                if let Some(o) = otherwise {
                    self.stmts(&o.stmts, item, parent, block);
                }
            }
            StmtKind::For { var, start, end, body } => {
                self.roots.push((start, item));
                self.roots.push((end, item));
                self.local(var, body.span, "loop variable".into(), item);
                self.stmts(&body.stmts, item, parent, block);
            }
            StmtKind::Set { name, value } => {
                self.names.push((name, item));
                self.roots.push((value, item));
            }
            StmtKind::Initial { target, value } => {
                self.roots.push((target, item));
                self.roots.push((value, item));
            }
            StmtKind::Record { every, items } => {
                if let Some(e) = every {
                    self.roots.push((e, item));
                }
                self.record_items(items.as_deref().unwrap_or(&[]), item);
            }
            StmtKind::Report { body } => self.block(body, Block::Report, item, parent),
            StmtKind::When { name, condition, actions } => {
                if let Some(n) = name {
                    self.def(n, Kind::Event, s.span, String::new(), Some(parent), item);
                }
                self.roots.push((condition, item));
                for a in actions {
                    if let ast::WhenAction::Set { name, value, .. } = a {
                        self.names.push((name, item));
                        self.roots.push((value, item));
                    }
                }
            }
            StmtKind::Property { key, value } => {
                self.keys.push((key, block));
                self.roots.push((value, item));
            }
            // Only inside `mesh { … }`, whose expressions `children` reaches.
            StmtKind::Node { value, .. } => self.roots.push((value, item)),
            StmtKind::MeshElement { args, .. } => {
                for a in args {
                    self.roots.push((&a.value, item));
                }
            }
        }
    }

    fn record_items(&mut self, items: &'f [ast::RecordItem], item: usize) {
        for r in items {
            if let ast::RecordItem::Name { prefix, name, index, .. } = r {
                match prefix.first() {
                    Some((p, _)) => self.names.push((p, item)),
                    None => self.names.push((name, item)),
                }
                if let Some(Some(e)) = index {
                    self.roots.push((e, item));
                }
            }
        }
    }

    /// The top-level item whose elements a name in `item` sees: the item itself, or for an
    /// analysis the model it runs (when that model is in this file).
    pub fn element_item(&self, item: usize) -> usize {
        if let Some(Item::Analysis(a)) = self.file.items.get(item) {
            if a.model.len() == 1 {
                let name = &a.model[0].name;
                if let Some(d) = self.defs.iter().find(|d| d.parent.is_none() && d.kind == Kind::Model && d.name == *name) {
                    return d.item;
                }
            }
        }
        item
    }

    /// The declaration a name at `offset` in `item` refers to, in this file.
    pub fn resolve(&self, name: &str, offset: usize, item: usize) -> Option<usize> {
        let visible = |s: Span| s.start as usize <= offset && offset <= s.end as usize;
        let local = self
            .defs
            .iter()
            .enumerate()
            .filter(|(_, d)| d.kind == Kind::Local && d.name == name && d.scope.is_some_and(visible))
            .min_by_key(|(_, d)| d.scope.map_or(u32::MAX, |s| s.end - s.start));
        if let Some((i, _)) = local {
            return Some(i);
        }
        let owner = self.element_item(item);
        let element = self
            .defs
            .iter()
            .position(|d| d.item == owner && d.parent.is_some() && d.name == name && d.kind != Kind::Event && !self.is_body_point(d));
        element.or_else(|| self.defs.iter().position(|d| d.parent.is_none() && d.kind != Kind::Local && d.name == name))
    }

    /// A point declared inside a body's block (named `body.point`, not by itself).
    fn is_body_point(&self, d: &Def) -> bool {
        d.kind == Kind::Point && d.parent.is_some_and(|p| self.defs[p].kind == Kind::Body)
    }

    /// The declaration `base.field` refers to: a body's point, or an instance's element
    /// (when its component is in this file).
    pub fn resolve_field(&self, base: usize, field: &str) -> Option<usize> {
        let b = &self.defs[base];
        match b.kind {
            Kind::Body => self.defs.iter().position(|d| d.parent == Some(base) && d.name == field),
            Kind::Instance => {
                let comp = self.defs.iter().find(|d| d.parent.is_none() && d.kind == Kind::Component && d.name == b.detail)?;
                self.defs.iter().position(|d| d.item == comp.item && d.parent.is_some() && d.name == field)
            }
            _ => None,
        }
    }

    /// The top-level item that contains `offset`.
    pub fn item_at(&self, offset: usize) -> Option<usize> {
        self.file.items.iter().position(|it| contains(item_span(it), offset))
    }

    /// The innermost block around `offset`.
    pub fn block_at(&self, offset: usize) -> Option<(Block, usize)> {
        self.blocks
            .iter()
            .filter(|(s, _, _)| s.start as usize <= offset && offset < s.end as usize)
            .min_by_key(|(s, _, _)| s.end - s.start)
            .map(|(_, b, i)| (*b, *i))
    }

    /// The smallest expression around `offset`, with its item.
    pub fn expr_at(&self, offset: usize) -> Option<(&'f Expr, usize)> {
        let mut best: Option<(&'f Expr, usize)> = None;
        for (root, item) in &self.roots {
            if let Some(e) = smallest(root, offset) {
                if best.is_none_or(|(b, _)| e.span.end - e.span.start < b.span.end - b.span.start) {
                    best = Some((e, *item));
                }
            }
        }
        best
    }

    /// The smallest vector with a unit around `offset` (`[0, -9.81, 0] m/s^2`): the unit of
    /// its bare numbers.
    pub fn united_vector_at(&self, offset: usize) -> Option<&'f Expr> {
        fn walk<'a>(e: &'a Expr, offset: usize, best: &mut Option<&'a Expr>) {
            if !contains(e.span, offset) {
                return;
            }
            if matches!(e.kind, ExprKind::Vector { unit: Some(_), .. }) {
                *best = Some(e);
            }
            for c in children(e) {
                walk(c, offset, best);
            }
        }
        let mut best = None;
        for (root, _) in &self.roots {
            walk(root, offset, &mut best);
        }
        best
    }

    /// The names visible at `offset` in `item` (for completion), without repeats.
    pub fn visible(&self, offset: usize, item: Option<usize>) -> Vec<&Def> {
        let owner = item.map(|i| self.element_item(i));
        let mut out: Vec<&Def> = Vec::new();
        for d in &self.defs {
            let ok = match d.kind {
                Kind::Local => d.scope.is_some_and(|s| contains(s, offset)),
                Kind::Event => false,
                _ if d.parent.is_none() => true,
                _ => Some(d.item) == owner && !self.is_body_point(d),
            };
            if ok && !out.iter().any(|o| o.name == d.name) {
                out.push(d);
            }
        }
        out
    }
}

fn contains(s: Span, offset: usize) -> bool {
    s.start as usize <= offset && offset <= s.end as usize
}

pub fn item_span(it: &Item) -> Span {
    match it {
        Item::Use(u) => u.span,
        Item::Const(c) => c.span,
        Item::Fn(f) => f.span,
        Item::Model(m) => m.span,
        Item::Component(c) => c.span,
        Item::Analysis(a) => a.span,
        Item::Airfoil(a) | Item::Rotor(a) => a.span,
    }
}

/// The smallest sub-expression of `e` whose span holds `offset`.
pub fn smallest(e: &Expr, offset: usize) -> Option<&Expr> {
    if !contains(e.span, offset) {
        return None;
    }
    let inner = children(e).into_iter().find_map(|c| smallest(c, offset));
    Some(inner.unwrap_or(e))
}

/// The direct sub-expressions of an expression.
pub fn children(e: &Expr) -> Vec<&Expr> {
    match &e.kind {
        ExprKind::Number { .. } | ExprKind::Bool(_) | ExprKind::Str(_) | ExprKind::Path(_) => Vec::new(),
        ExprKind::Vector { elems, .. } => elems.iter().collect(),
        ExprKind::Unary { operand, .. } => vec![operand],
        ExprKind::Binary { lhs, rhs, .. } => vec![lhs, rhs],
        ExprKind::Call { callee, args } => std::iter::once(&**callee).chain(args.iter().map(|a| &a.value)).collect(),
        ExprKind::Field { base, .. } => vec![base],
        ExprKind::Index { base, index } => vec![base, index],
        ExprKind::If { cond, then, otherwise } => vec![cond, then, otherwise],
        ExprKind::Record(fields) => fields.iter().map(|(_, v)| v).collect(),
        ExprKind::Mesh(block) => {
            let mut out = Vec::new();
            mesh_exprs(&block.stmts, &mut out);
            out
        }
    }
}

/// The expressions of the statements of a `mesh { … }` block, nested ones included.
fn mesh_exprs<'e>(stmts: &'e [Stmt], out: &mut Vec<&'e Expr>) {
    for s in stmts {
        match &s.kind {
            StmtKind::Node { name, value } => {
                out.extend(name.index.as_deref());
                out.push(value);
            }
            StmtKind::MeshElement { args, .. } => out.extend(args.iter().map(|a| &a.value)),
            StmtKind::Set { value, .. } => out.push(value),
            StmtKind::For { start, end, body, .. } => {
                out.push(start);
                out.push(end);
                mesh_exprs(&body.stmts, out);
            }
            StmtKind::If { cond, then, otherwise } => {
                out.push(cond);
                mesh_exprs(&then.stmts, out);
                if let Some(o) = otherwise {
                    mesh_exprs(&o.stmts, out);
                }
            }
            _ => {}
        }
    }
}

/// A type annotation as written: `m`, `[N/m]`, `body`.
fn type_text(t: &ast::TypeAnn) -> String {
    if let Some(e) = t.element {
        return e.word().into();
    }
    let unit = t.unit.as_ref().map_or("1".to_string(), unit_text);
    if t.vector {
        format!("[{unit}]")
    } else {
        unit
    }
}

/// A unit as written, from its factors: `N*m/rad`.
pub fn unit_text(u: &ast::UnitExpr) -> String {
    let mut num = Vec::new();
    let mut den = Vec::new();
    for f in &u.factors {
        let (list, e) = if f.exponent < 0 { (&mut den, -f.exponent) } else { (&mut num, f.exponent) };
        list.push(if e == 1 { f.name.name.clone() } else { format!("{}^{e}", f.name.name) });
    }
    let n = if num.is_empty() { "1".to_string() } else { num.join("*") };
    match den.len() {
        0 => n,
        1 => format!("{n}/{}", den[0]),
        _ => format!("{n}/({})", den.join("*")),
    }
}
