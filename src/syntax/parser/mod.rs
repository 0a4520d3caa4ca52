//! From text to [`ast::File`]: the pest grammar `grammar/mbd.pest` plus a Pratt parser for
//! operator precedence. Syntax errors become `E0101` diagnostics that say what was expected
//! and what was found.

mod errors;
pub use errors::{ANALYSIS_STATEMENT_KEYWORDS, ITEM_KEYWORDS, MODEL_STATEMENT_KEYWORDS};
mod expr;

use super::ast::*;
use crate::diag::Diagnostic;
use crate::source::{FileId, Span};
use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};
use pest::Parser;
use std::sync::OnceLock;

use errors::syntax_error;

#[derive(pest_derive::Parser)]
#[grammar = "../grammar/mbd.pest"]
struct MbdParser;

fn pratt() -> &'static PrattParser<Rule> {
    static P: OnceLock<PrattParser<Rule>> = OnceLock::new();
    P.get_or_init(|| {
        PrattParser::new()
            .op(Op::infix(Rule::at_op, Assoc::Left))
            .op(Op::infix(Rule::or, Assoc::Left))
            .op(Op::infix(Rule::and, Assoc::Left))
            .op(Op::infix(Rule::eq, Assoc::Left)
                | Op::infix(Rule::ne, Assoc::Left)
                | Op::infix(Rule::lt, Assoc::Left)
                | Op::infix(Rule::le, Assoc::Left)
                | Op::infix(Rule::gt, Assoc::Left)
                | Op::infix(Rule::ge, Assoc::Left))
            .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
            .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
            .op(Op::prefix(Rule::neg) | Op::prefix(Rule::not))
            .op(Op::infix(Rule::pow, Assoc::Right))
    })
}

/// Parses a whole file.
pub fn parse_file(file: FileId, text: &str) -> Result<File, Diagnostic> {
    super::nesting::check(file, text)?;
    let mut pairs = MbdParser::parse(Rule::file, text).map_err(|e| syntax_error(file, text, e))?;
    let root = pairs.next().expect("file rule");
    let cx = Cx::new(file, text);
    let span = cx.span(&root);
    let mut items = Vec::new();
    for p in root.into_inner() {
        match p.as_rule() {
            Rule::use_decl => items.push(Item::Use(cx.use_decl(p))),
            Rule::const_decl => {
                let (name, ty, value, span) = cx.named_value(p);
                items.push(Item::Const(ConstDecl { name, ty, value, span }))
            }
            Rule::fn_decl => items.push(Item::Fn(cx.fn_decl(p))),
            Rule::model_decl | Rule::component_decl => {
                let span = cx.span(&p);
                let rule = p.as_rule();
                let mut it = p.into_inner();
                it.next(); // kw_model, kw_component
                let name = cx.ident(it.next().unwrap());
                let mut params = Vec::new();
                let mut body = None;
                for q in it {
                    match q.as_rule() {
                        Rule::params => params = q.into_inner().map(|f| cx.fn_param(f)).collect(),
                        _ => body = Some(cx.block(q)),
                    }
                }
                let body = body.unwrap();
                items.push(if rule == Rule::model_decl {
                    Item::Model(ModelDecl { name, params, body, span })
                } else {
                    Item::Component(ComponentDecl { name, params, body, span })
                })
            }
            Rule::airfoil_decl | Rule::rotor_decl => {
                let span = cx.span(&p);
                let rule = p.as_rule();
                let mut it = p.into_inner();
                it.next(); // kw_airfoil, kw_rotor
                let name = cx.ident(it.next().unwrap());
                let body = cx.block(it.next().unwrap());
                let decl = AeroDecl { name, body, span };
                items.push(if rule == Rule::airfoil_decl { Item::Airfoil(decl) } else { Item::Rotor(decl) })
            }
            Rule::analysis_decl => {
                let span = cx.span(&p);
                let mut it = p.into_inner();
                let kind = cx.ident(it.next().unwrap());
                let name = cx.ident(it.next().unwrap());
                it.next(); // kw_on
                let model = it.next().unwrap().into_inner().map(|i| cx.ident(i)).collect();
                let mut q = it.next().unwrap();
                let mut model_args = None;
                if q.as_rule() == Rule::call_args {
                    model_args = Some(cx.args(q));
                    q = it.next().unwrap();
                }
                let body = cx.block(q);
                items.push(Item::Analysis(AnalysisDecl { kind, name, model, model_args, body, span }))
            }
            Rule::EOI => {}
            r => unreachable!("unexpected top-level rule {r:?}"),
        }
    }
    Ok(File { items, span })
}

/// The concrete syntax tree of a whole file, as pest produced it: every rule with its text
/// (comments and blanks are not in it). The formatter prints from it, so that numbers,
/// units and parentheses keep the spelling the user chose.
pub fn parse_tree(file: FileId, text: &str) -> Result<Pair<'_, Rule>, Diagnostic> {
    super::nesting::check(file, text)?;
    let mut pairs = MbdParser::parse(Rule::file, text).map_err(|e| syntax_error(file, text, e))?;
    Ok(pairs.next().expect("file rule"))
}

/// Parses a single expression (a `--set` value).
pub fn parse_expr(file: FileId, text: &str) -> Result<Expr, Diagnostic> {
    super::nesting::check(file, text)?;
    let mut pairs = MbdParser::parse(Rule::expr_only, text).map_err(|e| syntax_error(file, text, e))?;
    let root = pairs.next().expect("expr_only rule");
    let cx = Cx::new(file, text);
    let e = root.into_inner().next().expect("expr");
    Ok(cx.expr(e))
}

/// Is this text an MBDyn input file? MBDyn decks (which also use `.mbd`) begin with
/// `begin: data;` after `#` comments.
pub fn looks_like_mbdyn(text: &str) -> bool {
    for line in text.lines() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let lower = l.to_ascii_lowercase();
        if let Some(rest) = lower.strip_prefix("begin") {
            return rest.trim_start().starts_with(':');
        }
        return false;
    }
    false
}

struct Cx {
    file: FileId,
    /// `token_end[i]`: the end of the last byte before `i` that is not a blank or comment.
    token_end: Vec<u32>,
}

/// For every byte position of `text` (and its end), the end of the last token byte before it:
/// one forward pass that knows comments and string literals, so trimming a span is a lookup.
fn token_ends(text: &str) -> Vec<u32> {
    let b = text.as_bytes();
    let mut trivia = vec![false; b.len()];
    let mut i = 0;
    while i < b.len() {
        let rest = &b[i..];
        let j = if matches!(b[i], b' ' | b'\t' | b'\r' | b'\n') {
            i + 1
        } else if rest.starts_with("\u{FEFF}".as_bytes()) {
            i + 3
        } else if rest.starts_with(b"//") {
            rest.iter().position(|&c| c == b'\n').map_or(b.len(), |k| i + k)
        } else if rest.starts_with(b"/*") {
            text[i + 2..].find("*/").map_or(b.len(), |k| i + 2 + k + 2)
        } else if b[i] == b'"' {
            // A string literal is one token, `//` inside it included.
            let mut k = i + 1;
            while k < b.len() && b[k] != b'"' && b[k] != b'\n' {
                k += if b[k] == b'\\' { 2 } else { 1 };
            }
            i = (k + 1).min(b.len());
            continue;
        } else {
            i += 1;
            continue;
        };
        trivia[i..j].iter_mut().for_each(|t| *t = true);
        i = j;
    }
    let mut out = Vec::with_capacity(b.len() + 1);
    out.push(0u32);
    for (k, &t) in trivia.iter().enumerate() {
        let prev = out[k];
        out.push(if t { prev } else { k as u32 + 1 });
    }
    out
}

impl Cx {
    fn new(file: FileId, text: &str) -> Cx {
        Cx { file, token_end: token_ends(text) }
    }

    /// The span of a pair, without the blanks and comments pest leaves at its end when the
    /// rule finishes with an optional or repeated part.
    fn span(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        let end = (self.token_end[s.end()] as usize).max(s.start());
        Span::new(self.file, s.start(), end)
    }

    fn ident(&self, p: Pair<Rule>) -> Ident {
        Ident { name: p.as_str().to_string(), span: self.span(&p) }
    }

    fn use_decl(&self, p: Pair<Rule>) -> UseDecl {
        let span = self.span(&p);
        let mut it = p.into_inner();
        it.next(); // kw_use
        let t = it.next().unwrap();
        let target = match t.as_rule() {
            Rule::string => {
                let span = self.span(&t);
                UseTarget::File { path: unescape(t.into_inner().next().unwrap().as_str()), span }
            }
            Rule::use_path => {
                let mut segments = Vec::new();
                let mut tail = UseTail::None;
                for q in t.into_inner() {
                    match q.as_rule() {
                        Rule::ident => segments.push(self.ident(q)),
                        Rule::use_glob => tail = UseTail::Glob(self.span(&q)),
                        Rule::use_group => tail = UseTail::Group(q.into_inner().map(|i| self.ident(i)).collect()),
                        _ => unreachable!(),
                    }
                }
                UseTarget::Path { segments, tail }
            }
            _ => unreachable!(),
        };
        let mut alias = None;
        for q in it {
            if q.as_rule() == Rule::ident {
                alias = Some(self.ident(q));
            }
        }
        UseDecl { target, alias, span }
    }

    /// `const`/`param` declarations: keyword, name, optional type, value.
    fn named_value(&self, p: Pair<Rule>) -> (Ident, Option<TypeAnn>, Expr, Span) {
        let span = self.span(&p);
        let mut it = p.into_inner();
        it.next(); // keyword
        let name = self.ident(it.next().unwrap());
        let mut ty = None;
        let mut value = None;
        for q in it {
            match q.as_rule() {
                Rule::type_ann => ty = Some(self.type_ann(q)),
                Rule::expr => value = Some(self.expr(q)),
                _ => unreachable!(),
            }
        }
        (name, ty, value.unwrap(), span)
    }

    fn type_ann(&self, p: Pair<Rule>) -> TypeAnn {
        let span = self.span(&p);
        let inner = p.into_inner().next().unwrap();
        match inner.as_rule() {
            Rule::entity_ann => {
                let element = match inner.as_str() {
                    "body" => ElementAnn::Body,
                    "point" => ElementAnn::Point,
                    "joint" => ElementAnn::Joint,
                    _ => ElementAnn::Runway,
                };
                TypeAnn { unit: None, vector: false, element: Some(element), span }
            }
            Rule::one_ann => TypeAnn { unit: None, vector: false, element: None, span },
            Rule::unit_expr => TypeAnn { unit: Some(self.unit_expr(inner)), vector: false, element: None, span },
            Rule::vector_ann => {
                let q = inner.into_inner().next().unwrap();
                let unit = if q.as_rule() == Rule::unit_expr { Some(self.unit_expr(q)) } else { None };
                TypeAnn { unit, vector: true, element: None, span }
            }
            _ => unreachable!(),
        }
    }

    /// One parameter of a function, component or model: name, optional type, optional default.
    fn fn_param(&self, q: Pair<Rule>) -> FnParam {
        let mut pi = q.into_inner();
        let name = self.ident(pi.next().unwrap());
        let mut ty = None;
        let mut default = None;
        for r in pi {
            match r.as_rule() {
                Rule::type_ann => ty = Some(self.type_ann(r)),
                Rule::expr => default = Some(self.expr(r)),
                _ => unreachable!(),
            }
        }
        FnParam { name, ty, default }
    }

    fn fn_decl(&self, p: Pair<Rule>) -> FnDecl {
        let span = self.span(&p);
        let mut it = p.into_inner();
        it.next(); // kw_fn
        let name = self.ident(it.next().unwrap());
        let mut params = Vec::new();
        let mut body = None;
        for q in it {
            match q.as_rule() {
                Rule::fn_param => params.push(self.fn_param(q)),
                Rule::expr => body = Some(self.expr(q)),
                _ => unreachable!(),
            }
        }
        FnDecl { name, params, body: body.unwrap(), span }
    }

    fn block(&self, p: Pair<Rule>) -> Block {
        let span = self.span(&p);
        let stmts = p.into_inner().map(|s| self.stmt(s)).collect();
        Block { stmts, span }
    }

    fn decl_name(&self, p: Pair<Rule>) -> DeclName {
        let span = self.span(&p);
        let mut it = p.into_inner();
        let ident = self.ident(it.next().unwrap());
        let index = it.next().map(|e| Box::new(self.expr(e)));
        DeclName { ident, index, span }
    }

    fn args(&self, p: Pair<Rule>) -> Vec<Arg> {
        p.into_inner()
            .map(|a| {
                let span = self.span(&a);
                let inner = a.into_inner().next().unwrap();
                match inner.as_rule() {
                    Rule::named_arg => {
                        let mut it = inner.into_inner();
                        let name = self.ident(it.next().unwrap());
                        let value = self.expr(it.next().unwrap());
                        Arg { name: Some(name), value, span }
                    }
                    _ => Arg { name: None, value: self.expr(inner), span },
                }
            })
            .collect()
    }

    fn stmt(&self, p: Pair<Rule>) -> Stmt {
        let span = self.span(&p);
        let rule = p.as_rule();
        let kind = match rule {
            Rule::param_decl | Rule::const_decl => {
                let (name, ty, value, _) = self.named_value(p);
                if rule == Rule::param_decl {
                    StmtKind::Param { name, ty, value }
                } else {
                    StmtKind::Const { name, ty, value }
                }
            }
            Rule::body_decl
            | Rule::joint_decl
            | Rule::contact_decl
            | Rule::spring_decl
            | Rule::output_decl
            | Rule::input_decl
            | Rule::runway_decl
            | Rule::state_decl
            | Rule::coupler_decl
            | Rule::aero_decl
            | Rule::aerodynamics_decl
            | Rule::point_decl => self.element_decl(p),
            Rule::report_stmt => {
                let mut it = p.into_inner();
                it.next();
                let body = self.block(it.next().unwrap());
                StmtKind::Report { body }
            }
            Rule::for_stmt => {
                let mut it = p.into_inner();
                it.next();
                let var = self.ident(it.next().unwrap());
                it.next(); // kw_in
                let start = self.expr(it.next().unwrap());
                let end = self.expr(it.next().unwrap());
                let body = self.block(it.next().unwrap());
                StmtKind::For { var, start, end, body }
            }
            Rule::set_stmt => {
                let mut it = p.into_inner();
                it.next();
                let name = self.ident(it.next().unwrap());
                let value = self.expr(it.next().unwrap());
                StmtKind::Set { name, value }
            }
            Rule::initial_stmt => {
                let mut it = p.into_inner();
                it.next();
                let target = self.expr(it.next().unwrap());
                let value = self.expr(it.next().unwrap());
                StmtKind::Initial { target, value }
            }
            Rule::record_stmt => self.record_stmt(p),
            Rule::instance_decl => {
                let mut it = p.into_inner();
                it.next(); // kw_instance
                let name = self.decl_name(it.next().unwrap());
                let component = it.next().unwrap().into_inner().map(|i| self.ident(i)).collect();
                let a = it.next().unwrap();
                let args_span = self.span(&a);
                let args = self.args(a);
                StmtKind::Instance { name, component, args, args_span }
            }
            Rule::if_stmt => self.if_stmt(p),
            Rule::mesh_node => {
                let mut it = p.into_inner();
                it.next(); // kw_node
                let name = self.decl_name(it.next().unwrap());
                let value = self.expr(it.next().unwrap());
                StmtKind::Node { name, value }
            }
            Rule::mesh_element => {
                let mut it = p.into_inner();
                let kind = self.ident(it.next().unwrap());
                let a = it.next().unwrap();
                let args_span = self.span(&a);
                let args = self.args(a);
                StmtKind::MeshElement { kind, args, args_span }
            }
            Rule::group_decl => {
                let mut it = p.into_inner();
                it.next(); // kw_group
                let name = self.decl_name(it.next().unwrap());
                let items = it.map(|q| self.record_item(q)).collect();
                StmtKind::Group { name, items }
            }
            Rule::when_stmt => self.when_stmt(p),
            Rule::property => {
                let mut it = p.into_inner();
                let key = self.ident(it.next().unwrap());
                let value = self.expr(it.next().unwrap());
                StmtKind::Property { key, value }
            }
            r => unreachable!("unexpected statement rule {r:?}"),
        };
        Stmt { kind, span }
    }

    /// Builds the statement of an element declaration: a body, joint, contact, spring-damper, output, input, runway or point.
    fn element_decl(&self, p: Pair<Rule>) -> StmtKind {
        match p.as_rule() {
            Rule::body_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let kind = self.ident(it.next().unwrap());
                let body = it.next().map(|b| self.block(b));
                StmtKind::Body { name, kind, body }
            }
            Rule::joint_decl | Rule::contact_decl => {
                // `joint NAME: kind(args) { … }` and `contact NAME: kind(args) { … }`.
                let rule = p.as_rule();
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let kind = self.ident(it.next().unwrap());
                let a = it.next().unwrap();
                let args_span = self.span(&a);
                let args = self.args(a);
                let body = it.next().map(|b| self.block(b));
                if rule == Rule::joint_decl {
                    StmtKind::Joint { name, kind, args, args_span, body }
                } else {
                    StmtKind::Contact { name, kind, args, args_span, body }
                }
            }
            Rule::spring_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let t = it.next().unwrap();
                let (on, args) = match t.as_rule() {
                    Rule::spring_on => {
                        let e = t.into_inner().nth(1).unwrap();
                        (Some(self.expr(e)), Vec::new())
                    }
                    _ => (None, self.args(t)),
                };
                let body = it.next().map(|b| self.block(b));
                StmtKind::Spring { name, on, args, body }
            }
            Rule::output_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let value = self.expr(it.next().unwrap());
                let mut unit = None;
                for q in it {
                    if q.as_rule() == Rule::unit_expr {
                        unit = Some(self.unit_expr(q));
                    }
                }
                StmtKind::Output { name, value, unit }
            }
            Rule::input_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let target = self.expr(it.next().unwrap());
                let body = it.next().map(|b| self.block(b));
                StmtKind::Input { name, target, body }
            }
            Rule::state_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let body = self.block(it.next().unwrap());
                StmtKind::State { name, body }
            }
            Rule::coupler_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let args = self.args(it.next().unwrap());
                let body = self.block(it.next().unwrap());
                StmtKind::Coupler { name, args, body }
            }
            Rule::aero_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let args = self.args(it.next().unwrap());
                let body = self.block(it.next().unwrap());
                StmtKind::Aero { name, args, body }
            }
            Rule::aerodynamics_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let args = self.args(it.next().unwrap());
                let body = self.block(it.next().unwrap());
                StmtKind::Aerodynamics { name, args, body }
            }
            Rule::runway_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let body = self.block(it.next().unwrap());
                StmtKind::Runway { name, body }
            }
            Rule::point_decl => {
                let mut it = p.into_inner();
                it.next();
                let name = self.decl_name(it.next().unwrap());
                let value = self.expr(it.next().unwrap());
                let body = it.next().map(|b| self.block(b));
                StmtKind::Point { name, value, body }
            }
            r => unreachable!("unexpected declaration rule {r:?}"),
        }
    }

    /// Builds `when [NAME:] CONDITION { stop | record | set NAME = expr }`.
    fn when_stmt(&self, p: Pair<Rule>) -> StmtKind {
        let mut name = None;
        let mut condition = None;
        let mut actions = Vec::new();
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::kw_when => {}
                Rule::ident => name = Some(self.ident(q)),
                Rule::expr => condition = Some(self.expr(q)),
                Rule::when_body => {
                    for a in q.into_inner() {
                        let span = self.span(&a);
                        actions.push(match a.as_rule() {
                            Rule::kw_stop => WhenAction::Stop(span),
                            Rule::kw_record => WhenAction::Record(span),
                            Rule::set_stmt => {
                                let mut it = a.into_inner();
                                it.next();
                                let name = self.ident(it.next().unwrap());
                                let value = self.expr(it.next().unwrap());
                                WhenAction::Set { name, value, span }
                            }
                            r => unreachable!("unexpected event action {r:?}"),
                        });
                    }
                }
                r => unreachable!("unexpected rule in `when` {r:?}"),
            }
        }
        StmtKind::When { name, condition: condition.unwrap(), actions }
    }

    /// Builds `record [every …] [{ … }]`: `items` is `Some` once braces are written, even empty.
    fn record_stmt(&self, p: Pair<Rule>) -> StmtKind {
        let mut every = None;
        let mut items: Option<Vec<RecordItem>> = None;
        let mut saw_brace = false;
        let text = p.as_str();
        if text.contains('{') {
            saw_brace = true;
        }
        for q in p.into_inner() {
            match q.as_rule() {
                Rule::kw_record | Rule::kw_every => {}
                Rule::expr => every = Some(self.expr(q)),
                Rule::record_item => items.get_or_insert_with(Vec::new).push(self.record_item(q)),
                _ => unreachable!(),
            }
        }
        if saw_brace && items.is_none() {
            items = Some(Vec::new());
        }
        StmtKind::Record { every, items }
    }

    fn record_item(&self, p: Pair<Rule>) -> RecordItem {
        let span = self.span(&p);
        let mut it = p.into_inner().peekable();
        if it.peek().is_some_and(|q| q.as_rule() == Rule::star) {
            return RecordItem::All(span);
        }
        let mut prefix = Vec::new();
        while it.peek().is_some_and(|q| q.as_rule() == Rule::record_prefix) {
            let mut pi = it.next().unwrap().into_inner();
            let ident = self.ident(pi.next().unwrap());
            prefix.push((ident, pi.next().map(|e| self.expr(e))));
        }
        let name = self.ident(it.next().unwrap());
        let index = it.next().map(|q| if q.as_rule() == Rule::star { None } else { Some(self.expr(q)) });
        RecordItem::Name { prefix, name, index, span }
    }

    /// `if cond { … } [else { … } | else if …]`.
    fn if_stmt(&self, p: Pair<Rule>) -> StmtKind {
        let mut it = p.into_inner();
        it.next(); // kw_if
        let cond = self.expr(it.next().unwrap());
        let then = self.block(it.next().unwrap());
        let mut otherwise = None;
        for q in it {
            match q.as_rule() {
                Rule::kw_else => {}
                Rule::block => otherwise = Some(self.block(q)),
                _ => {
                    // `else if …`: one nested statement in the else branch.
                    let span = self.span(&q);
                    let kind = self.if_stmt(q);
                    otherwise = Some(Block { stmts: vec![Stmt { kind, span }], span });
                }
            }
        }
        StmtKind::If { cond, then, otherwise }
    }
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars();
    while let Some(c) = it.next() {
        if c == '\\' {
            match it.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some(o) => out.push(o),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::Code;

    fn parse(s: &str) -> File {
        parse_file(FileId(0), s).unwrap_or_else(|d| panic!("{}", d.message))
    }

    #[test]
    fn spans_end_at_the_last_token() {
        let text = "const a = \"x // y\" // note\n/* c */ const b = 2 m /* c */\n";
        let ends = token_ends(text);
        let close = text.find("\" //").unwrap() + 1;
        assert_eq!(ends[text.find("/* c */ const").unwrap()] as usize, close, "the string is one token");
        let f = parse(text);
        let Item::Const(b) = &f.items[1] else { panic!() };
        assert_eq!(&text[b.span.start as usize..b.span.end as usize], "const b = 2 m");
    }

    #[test]
    fn reserved_words_are_whole_words() {
        for kw in [
            "use",
            "const",
            "fn",
            "model",
            "param",
            "body",
            "joint",
            "spring_damper",
            "output",
            "point",
            "for",
            "in",
            "if",
            "else",
            "set",
            "record",
            "every",
            "on",
            "as",
            "true",
            "false",
        ] {
            assert!(parse_file(FileId(0), &format!("const {kw} = 1")).is_err(), "`{kw}` is reserved");
        }
        // Prefixes and extensions of reserved words are names; `initial` is a property name.
        for name in ["mode", "models", "format", "input", "iff", "onset", "asin", "settle", "truest", "u", "initial", "f", "_in"] {
            assert!(parse_file(FileId(0), &format!("const {name} = 1")).is_ok(), "`{name}` is a name");
        }
        // A unit ends at a reserved word, but `in` (the inch) is a unit.
        let f = parse("const a = 2 in");
        let Item::Const(c) = &f.items[0] else { panic!() };
        assert!(matches!(&c.value.kind, ExprKind::Number { unit: Some(_), .. }));
    }

    #[test]
    fn quantities_and_units() {
        let f = parse("const a = 9.81 m/s^2\nconst b = [0, -1] kg*m^2\nconst c = 2 m * x");
        let Item::Const(c) = &f.items[0] else { panic!() };
        let ExprKind::Number { value, unit: Some(u) } = &c.value.kind else { panic!("{:?}", c.value) };
        assert_eq!(*value, 9.81);
        assert_eq!(u.factors.len(), 2);
        assert_eq!(u.factors[1].exponent, -2);
        let Item::Const(c) = &f.items[2] else { panic!() };
        assert!(matches!(c.value.kind, ExprKind::Binary { op: BinOp::Mul, .. }));
    }

    #[test]
    fn unit_does_not_cross_lines() {
        let f = parse("model M { mass = 2\n m = 3 }");
        let Item::Model(m) = &f.items[0] else { panic!() };
        assert_eq!(m.body.stmts.len(), 2);
    }

    #[test]
    fn precedence() {
        let f = parse("const a = -2^2 + 3 * 4");
        let Item::Const(c) = &f.items[0] else { panic!() };
        let ExprKind::Binary { op: BinOp::Add, lhs, .. } = &c.value.kind else { panic!() };
        assert!(matches!(lhs.kind, ExprKind::Unary { op: UnOp::Neg, .. }));
    }

    #[test]
    fn ranges_and_indices() {
        let f = parse("model M { for i in 0..3 { body link[i]: rigid { mass = 1 kg } } }");
        let Item::Model(m) = &f.items[0] else { panic!() };
        assert!(matches!(m.body.stmts[0].kind, StmtKind::For { .. }));
    }

    #[test]
    fn syntax_error_says_what_was_expected() {
        let d = parse_file(FileId(0), "model M { mass = }").unwrap_err();
        assert_eq!(d.code, Code::SyntaxError);
        assert!(d.message.contains("expected"), "{}", d.message);
    }

    #[test]
    fn mbdyn_is_recognised() {
        assert!(looks_like_mbdyn("# comment\nbegin: data;\n"));
        assert!(!looks_like_mbdyn("model M {}"));
    }
}
