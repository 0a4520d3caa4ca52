//! Hover, go to definition, completion and document symbols, read from a document's syntax
//! tree (recovered when the text is half-typed, [`super::text::recover`]) and, for values and
//! dimensions, from its elaboration ([`crate::sema::probe`]).

use super::docs::{self, Block};
use super::index::{Def, Index, Kind};
use super::text::{self, Text};
use crate::source::{FileId, Span, STDLIB};
use crate::syntax::ast::{self, ExprKind, Item};
use lsp_types::{
    CompletionItem, CompletionItemKind, DocumentSymbol, Hover, HoverContents, Location, MarkupContent, MarkupKind, Position, SymbolKind,
    Url,
};
use std::path::{Path, PathBuf};

/// A document as the features see it: its text, its path and the other open buffers.
pub struct Doc<'d> {
    pub uri: &'d Url,
    pub path: &'d Path,
    pub text: &'d str,
    pub open: &'d [(PathBuf, String)],
}

/// The document's syntax tree (recovered) under the file id the compiler gives it.
struct Parsed {
    file: ast::File,
    /// The text the tree was parsed from (the document with blanked lines).
    text: String,
    root: FileId,
}

fn parse(doc: &Doc) -> Option<Parsed> {
    let (_, root) = crate::driver::buffer_sources(doc.path, doc.text, doc.open);
    let root = root.ok()?;
    let (file, text) = text::recover(root, doc.text)?;
    Some(Parsed { file, text, root })
}

/// What is under the cursor.
enum Hit<'f> {
    /// The name of a declaration.
    Decl(usize),
    /// A name that refers to a declaration, in the expression `expr` (when it is one).
    Ref(usize, Option<&'f ast::Expr>),
    /// A property key in a block.
    Key(&'f ast::Ident, Block),
    /// A name declared in another module (`use`d), by its import.
    Foreign(usize, String),
}

fn hit<'f>(ix: &Index<'f>, offset: usize) -> Option<Hit<'f>> {
    let on = |s: Span| s.start as usize <= offset && offset <= s.end as usize;
    if let Some(d) = ix.defs.iter().position(|d| on(d.name_span)) {
        return Some(Hit::Decl(d));
    }
    if let Some((k, b)) = ix.keys.iter().find(|(k, _)| on(k.span)) {
        return Some(Hit::Key(k, *b));
    }
    let item = ix.item_at(offset)?;
    if let Some((name, item)) = ix.names.iter().find(|(n, _)| on(n.span)) {
        return ix.resolve(&name.name, offset, *item).map(|d| Hit::Ref(d, None));
    }
    // Names in item headers that are not expressions: `on MODEL`, `= Component(…)`.
    let header: Option<&ast::Ident> = match &ix.file.items[item] {
        Item::Analysis(a) => a.model.last().filter(|m| on(m.span)),
        _ => None,
    };
    if let Some(h) = header {
        return ix.resolve(&h.name, offset, item).map(|d| Hit::Ref(d, None));
    }
    // The component after `instance NAME =`.
    if let Some(d) = ix.defs.iter().position(|d| d.kind == Kind::Instance && on(d.span) && offset > d.name_span.end as usize) {
        let comp = &ix.defs[d].detail;
        let c = ix.defs.iter().position(|c| c.parent.is_none() && c.kind == Kind::Component && c.name == *comp);
        if let Some(c) = c.filter(|_| ix.expr_at(offset).is_none()) {
            return Some(Hit::Ref(c, None));
        }
    }
    let (e, item) = ix.expr_at(offset)?;
    match &e.kind {
        ExprKind::Path(segs) => {
            let k = segs.iter().position(|s| on(s.span))?;
            let first = ix.resolve(&segs[0].name, offset, item)?;
            if k == 0 {
                return Some(Hit::Ref(first, Some(e)));
            }
            (ix.defs[first].kind == Kind::Import).then(|| Hit::Foreign(first, segs[k].name.clone()))
        }
        ExprKind::Field { base, field } if on(field.span) => {
            let ExprKind::Path(segs) = &base.kind else { return None };
            let b = ix.resolve(&segs.last()?.name, offset, item)?;
            ix.resolve_field(b, &field.name).map(|d| Hit::Ref(d, Some(e)))
        }
        _ => None,
    }
}

// ------------------------------------------------------------------ hover

/// The hover text at `pos`.
pub fn hover(doc: &Doc, pos: Position) -> Option<Hover> {
    let t = Text::new(doc.text);
    let offset = t.offset(pos);
    let p = parse(doc);
    let ix = p.as_ref().map(|p| Index::new(&p.file));
    let found = ix.as_ref().and_then(|ix| hit(ix, offset));
    let mut md = String::new();
    let mut range = None;
    match (found, &ix, &p) {
        (Some(Hit::Decl(d)), Some(ix), Some(p)) => {
            let def = &ix.defs[d];
            range = Some(def.name_span);
            let value = value_of(ix, d);
            md = describe(doc, p, def, Some(def.name_span), value);
        }
        (Some(Hit::Ref(d, e)), Some(ix), Some(p)) => {
            let def = &ix.defs[d];
            range = e.map(|e| e.span);
            let expr = e.or_else(|| value_of(ix, d));
            md = describe(doc, p, def, Some(def.name_span), expr);
        }
        (Some(Hit::Key(k, b)), _, _) => {
            range = Some(k.span);
            let what = docs::key_doc(b, &k.name).unwrap_or("not a property of this block");
            md = format!("**`{}`** — {what}\n\nproperty of {}; its keys: {}", k.name, b.describe(), b.keys().join(", "));
        }
        (Some(Hit::Foreign(d, name)), Some(ix), _) => {
            md = foreign_doc(doc, &ix.defs[d], Some(&name)).unwrap_or_default();
        }
        _ => {}
    }
    if md.is_empty() {
        if let Some((s, e)) = t.word_at(offset) {
            let w = &doc.text[s..e];
            if let Some(k) = crate::kinds::JointKind::from_name(w) {
                md = docs::joint_kind_doc(k, "spatial");
            } else if let Some(d) = docs::keyword_doc(w) {
                md = format!("**`{w}`** — {d}");
            } else if crate::sema::builtins::BUILTIN_FUNCTIONS.contains(&w) || crate::sema::eval::BUILTIN_VALUES.contains(&w) {
                md = format!("**`{w}`** — built in (§6 of the language reference)");
            }
            if !md.is_empty() {
                range = Some(Span::new(FileId(0), s, e));
            }
        }
    }
    if md.is_empty() {
        // An expression: its kind, dimension and value where it is known.
        let (ix, p) = (ix.as_ref()?, p.as_ref()?);
        let (mut e, _) = ix.expr_at(offset)?;
        // A bare number in a vector with a unit is read with the vector (`[0, -9.81, 0] m/s^2`).
        if matches!(e.kind, ExprKind::Number { unit: None, .. }) {
            e = ix.united_vector_at(offset).unwrap_or(e);
        }
        md = format!("```mbd\n{}\n```\n{}", snippet(&p.text, e.span), probe(doc, p, None, Some(e)).expression?);
        range = Some(e.span);
    }
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent { kind: MarkupKind::Markdown, value: md }),
        range: range.map(|s| t.range(s.start as usize, s.end as usize)),
    })
}

/// The expression that gives a declaration its value (a parameter's or a constant's).
fn value_of<'f>(ix: &Index<'f>, d: usize) -> Option<&'f ast::Expr> {
    let def = &ix.defs[d];
    if !matches!(def.kind, Kind::Param | Kind::Const) {
        return None;
    }
    ix.roots.iter().find(|(e, _)| def.span.start <= e.span.start && e.span.end <= def.span.end).map(|(e, _)| *e)
}

fn probe(doc: &Doc, p: &Parsed, name: Option<Span>, expr: Option<&ast::Expr>) -> crate::sema::probe::Probe {
    let (mut sources, root) = crate::driver::buffer_sources(doc.path, &p.text, doc.open);
    match root {
        Ok(root) if root == p.root => crate::sema::probe::probe(&mut sources, root, name, expr),
        _ => Default::default(),
    }
}

/// A declaration's header line, its doc comment, and the facts the elaboration gives.
fn describe(doc: &Doc, p: &Parsed, def: &Def, name: Option<Span>, expr: Option<&ast::Expr>) -> String {
    if def.kind == Kind::Import {
        return foreign_doc(doc, def, None).unwrap_or_else(|| format!("```mbd\n{}\n```", snippet(&p.text, def.span)));
    }
    let header = if def.kind == Kind::Local {
        let what = if def.detail == "loop variable" { "loop variable".to_string() } else { format!("parameter: {}", def.detail) };
        format!("{} ({what})", def.name)
    } else {
        snippet(&p.text, def.span)
    };
    let mut md = format!("```mbd\n{header}\n```\n");
    let comment = doc_comment(&p.text, def.span.start as usize);
    if !comment.is_empty() {
        md.push_str(&comment);
        md.push_str("\n\n");
    }
    let facts = probe(doc, p, name, expr);
    for l in &facts.element {
        md.push_str(&format!("- {l}\n"));
    }
    if facts.element.is_empty() {
        if let Some(x) = facts.expression {
            md.push_str(&format!("- {x}\n"));
        }
    }
    md
}

/// The first line of a declaration, up to its block.
fn snippet(text: &str, span: Span) -> String {
    let s = text.get(span.start as usize..span.end as usize).unwrap_or("");
    let line = s.lines().next().unwrap_or("");
    line.trim_end().trim_end_matches('{').trim_end().chars().take(200).collect()
}

/// The `///` lines just above the line of `offset`.
fn doc_comment(text: &str, offset: usize) -> String {
    let start = text[..offset.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let mut lines: Vec<&str> = Vec::new();
    for l in text[..start].lines().rev() {
        match l.trim_start().strip_prefix("///") {
            Some(c) => lines.push(c.strip_prefix(' ').unwrap_or(c)),
            None => break,
        }
    }
    lines.reverse();
    lines.join("\n")
}

/// The module a `use` names: its text, and its location on disk when it is a file.
fn imported(doc: &Doc, target: &ast::UseTarget) -> Option<(String, Option<Url>)> {
    match target {
        ast::UseTarget::File { path, .. } => {
            let full = doc.path.parent().unwrap_or(Path::new(".")).join(path);
            let canon = full.canonicalize().unwrap_or(full.clone());
            let open = doc.open.iter().find(|(p, _)| p.canonicalize().unwrap_or(p.clone()) == canon).map(|(_, t)| t.clone());
            let text = match open {
                Some(t) => t,
                None => crate::sema::read_source(&canon).ok()?,
            };
            Some((text, Url::from_file_path(&canon).ok()))
        }
        ast::UseTarget::Path { segments, .. } => {
            let names: Vec<&str> = segments.iter().map(|s| s.name.as_str()).collect();
            (1..=names.len())
                .rev()
                .find_map(|k| STDLIB.iter().find(|(m, _)| *m == names[..k].join("::")).map(|(_, t)| (t.to_string(), None)))
        }
    }
}

/// The declaration of `item` (or the imported name itself) in the module of a `use`.
fn foreign(doc: &Doc, import: &Def, item: Option<&str>, parsed: &mut Option<ast::File>) -> Option<(Option<Url>, String, usize)> {
    let (target, named) = import.import.as_ref()?;
    let name = item.or(named.as_deref())?;
    let (text, url) = imported(doc, target)?;
    let (file, _) = text::recover(FileId(0), &text)?;
    *parsed = Some(file);
    let ix = Index::new(parsed.as_ref()?);
    let d = ix.defs.iter().position(|d| d.parent.is_none() && d.kind != Kind::Local && d.kind != Kind::Import && d.name == name)?;
    Some((url, text, d))
}

fn foreign_doc(doc: &Doc, import: &Def, item: Option<&str>) -> Option<String> {
    let mut parsed = None;
    let (_, text, d) = foreign(doc, import, item, &mut parsed)?;
    let ix = Index::new(parsed.as_ref()?);
    let def = &ix.defs[d];
    let module = match &import.import.as_ref()?.0 {
        ast::UseTarget::File { path, .. } => path.clone(),
        ast::UseTarget::Path { segments, .. } => segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join("::"),
    };
    let comment = doc_comment(&text, def.span.start as usize);
    Some(format!("```mbd\n{}\n```\nfrom `{module}`\n\n{comment}", snippet(&text, def.span)))
}

// ------------------------------------------------------------------ definition

/// Where the name at `pos` is declared.
pub fn definition(doc: &Doc, pos: Position) -> Option<Location> {
    let t = Text::new(doc.text);
    let offset = t.offset(pos);
    let p = parse(doc)?;
    let ix = Index::new(&p.file);
    let (d, item) = match hit(&ix, offset)? {
        Hit::Decl(d) | Hit::Ref(d, _) => (d, None),
        Hit::Foreign(d, name) => (d, Some(name)),
        Hit::Key(..) => return None,
    };
    let def = &ix.defs[d];
    if def.kind == Kind::Import {
        let mut parsed = None;
        let (url, text, fd) = foreign(doc, def, item.as_deref(), &mut parsed)?;
        let fix = Index::new(parsed.as_ref()?);
        let s = fix.defs[fd].name_span;
        return Some(Location { uri: url?, range: Text::new(&text).range(s.start as usize, s.end as usize) });
    }
    Some(Location { uri: doc.uri.clone(), range: t.range(def.name_span.start as usize, def.name_span.end as usize) })
}

// ------------------------------------------------------------------ completion

/// What may be written at `pos`: the keys of the enclosing block and the statements that
/// start there, a joint's or body's kind after `:`, a body's points or an instance's
/// elements after `.`, and otherwise the names in scope and the built-ins.
pub fn completion(doc: &Doc, pos: Position) -> Vec<CompletionItem> {
    let t = Text::new(doc.text);
    let offset = t.offset(pos);
    let line_start = doc.text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let before = &doc.text[line_start..offset];
    let typed = before.trim_end_matches(|c: char| c.is_alphanumeric() || c == '_');
    let lead = typed.trim_end();
    let p = parse(doc);
    let ix = p.as_ref().map(|p| Index::new(&p.file));
    let block = ix.as_ref().and_then(|ix| ix.block_at(offset));
    let item = ix.as_ref().and_then(|ix| ix.item_at(offset));
    let mut out = Vec::new();
    let kw = |w: &str| CompletionItem {
        label: w.into(),
        kind: Some(CompletionItemKind::KEYWORD),
        detail: docs::keyword_doc(w).map(str::to_string),
        ..Default::default()
    };
    // After `joint NAME:`, `body NAME:`, `contact NAME:`: the kinds.
    let words: Vec<&str> = lead.split_whitespace().collect();
    if lead.ends_with(':') && words.len() == 2 {
        match words[0] {
            "joint" => {
                for k in crate::kinds::JointKind::ALL {
                    out.push(CompletionItem {
                        label: k.name().into(),
                        kind: Some(CompletionItemKind::ENUM_MEMBER),
                        detail: Some(docs::joint_kind_doc(k, "spatial")),
                        ..Default::default()
                    });
                }
            }
            "body" => out.extend(["rigid", "flexible"].map(kw)),
            "contact" => out.push(kw("wheel")),
            _ => {}
        }
        return out;
    }
    // After `NAME.`: a body's points, an instance's elements.
    if let (Some(base), Some(ix)) = (typed.strip_suffix('.'), &ix) {
        let name: String =
            base.chars().rev().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<Vec<_>>().into_iter().rev().collect();
        if let Some(d) = item.and_then(|i| ix.resolve(&name, offset, i)) {
            let parent = &ix.defs[d];
            let members: Vec<&Def> = match parent.kind {
                Kind::Body => ix.defs.iter().filter(|c| c.parent == Some(d)).collect(),
                Kind::Instance => {
                    let comp = ix.defs.iter().find(|c| c.parent.is_none() && c.kind == Kind::Component && c.name == parent.detail);
                    comp.map(|c| ix.defs.iter().filter(|e| e.item == c.item && e.parent.is_some()).collect()).unwrap_or_default()
                }
                _ => Vec::new(),
            };
            out.extend(members.into_iter().map(name_item));
        }
        return out;
    }
    // Inside brackets on the line (`revolute(ground, `, `[L, `) an expression is written.
    let depth = before.chars().fold(0i32, |d, c| match c {
        '(' | '[' => d + 1,
        ')' | ']' => d - 1,
        _ => d,
    });
    let statement_start = depth <= 0 && (lead.is_empty() || lead.ends_with(['{', ';', ',']));
    if statement_start {
        match block {
            Some((b, _)) => {
                for k in b.keys() {
                    out.push(CompletionItem {
                        label: (*k).into(),
                        kind: Some(CompletionItemKind::PROPERTY),
                        detail: docs::key_doc(b, k).map(str::to_string),
                        insert_text: Some(format!("{k} = ")),
                        ..Default::default()
                    });
                }
                match b {
                    Block::Model | Block::Component => out.extend(docs::STATEMENTS.iter().map(|w| kw(w))),
                    Block::Analysis(_) => out.extend(docs::ANALYSIS_STATEMENTS.iter().map(|w| kw(w))),
                    _ => {}
                }
                return out;
            }
            None if lead.is_empty() => {
                out.extend(docs::ITEMS.iter().map(|w| kw(w)));
                out.extend(crate::sema::analysis::SUPPORTED.iter().map(|w| kw(w)));
                return out;
            }
            None => {}
        }
    }
    // An expression: the names in scope, then the built-ins.
    if let Some(ix) = &ix {
        out.extend(ix.visible(offset, item).into_iter().filter(|d| d.kind != Kind::Analysis).map(name_item));
    }
    for f in crate::sema::builtins::BUILTIN_FUNCTIONS {
        out.push(CompletionItem {
            label: (*f).into(),
            kind: Some(CompletionItemKind::FUNCTION),
            detail: Some("built-in function".into()),
            ..Default::default()
        });
    }
    for v in crate::sema::eval::BUILTIN_VALUES {
        out.push(CompletionItem {
            label: (*v).into(),
            kind: Some(CompletionItemKind::CONSTANT),
            detail: Some("built-in value".into()),
            ..Default::default()
        });
    }
    out
}

fn name_item(d: &Def) -> CompletionItem {
    let kind = match d.kind {
        Kind::Fn => CompletionItemKind::FUNCTION,
        Kind::Const => CompletionItemKind::CONSTANT,
        Kind::Param | Kind::Local => CompletionItemKind::VARIABLE,
        Kind::Model | Kind::Component => CompletionItemKind::CLASS,
        Kind::Import => CompletionItemKind::MODULE,
        _ => CompletionItemKind::FIELD,
    };
    let detail = if d.detail.is_empty() { d.kind.word().to_string() } else { format!("{} {}", d.kind.word(), d.detail) };
    CompletionItem { label: d.name.clone(), kind: Some(kind), detail: Some(detail), ..Default::default() }
}

// ------------------------------------------------------------------ symbols

/// The document's declarations, nested: items, their elements, a body's points.
pub fn symbols(doc: &Doc) -> Vec<DocumentSymbol> {
    let t = Text::new(doc.text);
    let Some(p) = parse(doc) else { return Vec::new() };
    let ix = Index::new(&p.file);
    let tops: Vec<usize> =
        (0..ix.defs.len()).filter(|&i| ix.defs[i].parent.is_none() && !matches!(ix.defs[i].kind, Kind::Local | Kind::Import)).collect();
    tops.into_iter().map(|i| symbol(&ix, &t, i, 0)).collect()
}

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written; it is `None`.
fn symbol(ix: &Index, t: &Text, i: usize, depth: usize) -> DocumentSymbol {
    let d = &ix.defs[i];
    let children: Vec<DocumentSymbol> = if depth < 8 {
        (0..ix.defs.len()).filter(|&c| ix.defs[c].parent == Some(i)).map(|c| symbol(ix, t, c, depth + 1)).collect()
    } else {
        Vec::new()
    };
    let kind = match d.kind {
        Kind::Model | Kind::Component | Kind::Rotor => SymbolKind::CLASS,
        Kind::Airfoil => SymbolKind::STRUCT,
        Kind::Analysis => SymbolKind::EVENT,
        Kind::Fn => SymbolKind::FUNCTION,
        Kind::Const => SymbolKind::CONSTANT,
        Kind::Param | Kind::State => SymbolKind::VARIABLE,
        Kind::Body => SymbolKind::OBJECT,
        Kind::Joint | Kind::Spring | Kind::Contact | Kind::Coupler | Kind::Aero | Kind::Aerodynamics => SymbolKind::STRUCT,
        Kind::Output | Kind::Input | Kind::Group => SymbolKind::FIELD,
        Kind::Point | Kind::Runway | Kind::Instance => SymbolKind::PROPERTY,
        Kind::Event => SymbolKind::EVENT,
        Kind::Local | Kind::Import => SymbolKind::VARIABLE,
    };
    let range = t.range(d.span.start as usize, d.span.end as usize);
    let mut selection = t.range(d.name_span.start as usize, d.name_span.end as usize);
    if selection.start < range.start || selection.end > range.end {
        selection = range;
    }
    DocumentSymbol {
        name: d.name.clone(),
        detail: (!d.detail.is_empty()).then(|| format!("{} {}", d.kind.word(), d.detail)).or(Some(d.kind.word().into())),
        kind,
        tags: None,
        deprecated: None,
        range,
        selection_range: selection,
        children: (!children.is_empty()).then_some(children),
    }
}
