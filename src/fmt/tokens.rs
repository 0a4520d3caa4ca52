//! From the concrete syntax tree to a flat list of tokens, each with its role in the layout
//! and the number of line breaks that preceded it in the text.
//!
//! pest keeps every rule with its span but not the literal tokens of a rule (`{`, `=`, `,`)
//! nor comments: those are in the gaps between a rule's children. The walk reads each gap with
//! a small lexer, so every byte of the file is seen once, in order, and comments come out
//! where they were.

use crate::syntax::parser::Rule;
use pest::iterators::Pair;

/// A bracket's layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Bracket {
    /// Written against what precedes it: a call `f(x)`, an index `a[i]`, a parameter list.
    pub attached: bool,
    /// A space inside when on one line: the braces of a record `{ a = 1 }`.
    pub spaced: bool,
}

/// The role of a token in the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// A name, keyword, number, string or path.
    Word,
    /// A unit after a number, vector or parenthesis (its blanks removed: `kg*m^2`).
    Unit,
    /// `(`, `[` or a brace that is not a block.
    Open(Bracket),
    Close(Bracket),
    /// The braces of a statement block: one statement per line inside.
    BlockOpen,
    BlockClose,
    Comma,
    Semi,
    Colon,
    /// `::`
    PathSep,
    /// `..`
    Range,
    /// `.` of a field or an instance prefix.
    Dot,
    /// `=` of a declaration, property or named argument.
    Eq,
    /// A binary operator; `tight` for `^`, written without blanks (`x^2`).
    Infix {
        tight: bool,
    },
    /// `-` or `!` before an operand.
    Prefix,
    LineComment,
    BlockComment,
}

/// One token of the file.
#[derive(Clone, Debug)]
pub(super) struct Tok {
    pub text: String,
    pub kind: Kind,
    /// Line breaks in the text between the previous token (or comment) and this one.
    pub newlines_before: usize,
    /// The first token of a top-level item, a statement or an event action.
    pub stmt_start: bool,
    /// A `;` or `,` between statements: one statement per line makes it redundant.
    pub drop: bool,
}

/// The tokens of a parsed file, comments included, in text order.
pub(super) fn collect(text: &str, root: Pair<'_, Rule>) -> Vec<Tok> {
    let mut w = Walker { text, toks: Vec::new(), newlines: 0 };
    w.walk(root);
    w.toks
}

struct Walker<'t> {
    text: &'t str,
    toks: Vec<Tok>,
    /// Line breaks met since the last token.
    newlines: usize,
}

/// Rules printed as one token with their own text.
fn is_leaf(rule: Rule) -> bool {
    matches!(rule, Rule::ident | Rule::number | Rule::string | Rule::path | Rule::unit_expr | Rule::prop_key | Rule::entity_ann)
}

/// Rules made of brackets around their children, which may have none (`f()`, `{}`, `[]`).
fn is_bracketed(rule: Rule) -> bool {
    matches!(rule, Rule::call_args | Rule::params | Rule::block | Rule::when_body | Rule::record_lit | Rule::vector)
}

/// Rules whose children are statements: each starts a line.
fn holds_statements(rule: Rule) -> bool {
    matches!(rule, Rule::file | Rule::block | Rule::when_body)
}

impl<'t> Walker<'t> {
    fn push(&mut self, text: String, kind: Kind) {
        self.toks.push(Tok { text, kind, newlines_before: self.newlines, stmt_start: false, drop: false });
        self.newlines = 0;
    }

    fn walk(&mut self, pair: Pair<'t, Rule>) {
        let rule = pair.as_rule();
        let empty = pair.clone().into_inner().peek().is_none();
        if is_leaf(rule) || (empty && !is_bracketed(rule)) {
            self.leaf(pair);
            return;
        }
        let span = pair.as_span();
        let mut pos = span.start();
        for child in pair.into_inner() {
            let cs = child.as_span();
            self.gap(pos, cs.start(), rule);
            let first = self.toks.len();
            self.walk(child);
            if holds_statements(rule) {
                if let Some(t) = self.toks.get_mut(first) {
                    t.stmt_start = true;
                }
            }
            pos = cs.end();
        }
        self.gap(pos, span.end(), rule);
    }

    fn leaf(&mut self, pair: Pair<'t, Rule>) {
        let span = pair.as_span();
        let rule = pair.as_rule();
        if span.start() == span.end() {
            return; // EOI
        }
        if matches!(rule, Rule::lt | Rule::gt) {
            // `<` and `>` end with a look-ahead (`!"="`) after implicit blanks: their span
            // may hold the blanks and comments that follow them.
            self.push(span.as_str()[..1].to_string(), Kind::Infix { tight: false });
            self.gap(span.start() + 1, span.end(), rule);
            return;
        }
        let text = span.as_str();
        let kind = match rule {
            Rule::unit_expr => Kind::Unit,
            Rule::neg | Rule::not => Kind::Prefix,
            Rule::pow => Kind::Infix { tight: true },
            Rule::add
            | Rule::sub
            | Rule::mul
            | Rule::div
            | Rule::eq
            | Rule::ne
            | Rule::le
            | Rule::ge
            | Rule::and
            | Rule::or
            | Rule::at_op => Kind::Infix { tight: false },
            _ => Kind::Word,
        };
        // A unit never holds a line break (it must stand on its number's line): its blanks
        // are only spaces and tabs, and they carry no meaning.
        let text = if kind == Kind::Unit { text.chars().filter(|c| !matches!(c, ' ' | '\t')).collect() } else { text.to_string() };
        self.push(text, kind);
    }

    /// The literal tokens and comments of `parent` between byte `from` and byte `to`.
    fn gap(&mut self, from: usize, to: usize, parent: Rule) {
        let s = &self.text[from..to];
        let b = s.as_bytes();
        let mut i = 0;
        while i < b.len() {
            let rest = &s[i..];
            let c = b[i];
            if c == b'\n' {
                self.newlines += 1;
                i += 1;
            } else if matches!(c, b' ' | b'\t' | b'\r') {
                i += 1;
            } else if rest.starts_with('\u{FEFF}') {
                // A byte-order mark is white space but not a blank inside a quantity, like a
                // line break: past the file's start it ends a unit (`m<BOM>^2` is `(… m)^2`),
                // so it is laid out as the line break that means the same.
                if from + i > 0 {
                    self.newlines += 1;
                }
                i += '\u{FEFF}'.len_utf8();
            } else if rest.starts_with("//") {
                let len = rest.find('\n').unwrap_or(rest.len());
                self.push(rest[..len].trim_end().to_string(), Kind::LineComment);
                i += len;
            } else if let Some(body) = rest.strip_prefix("/*") {
                let len = body.find("*/").map_or(rest.len(), |k| k + 4);
                self.push(rest[..len].to_string(), Kind::BlockComment);
                i += len;
            } else {
                let (len, kind, drop) = punctuation(rest, parent);
                self.push(rest[..len].to_string(), kind);
                if drop {
                    if let Some(t) = self.toks.last_mut() {
                        t.drop = true;
                    }
                }
                i += len;
            }
        }
    }
}

/// The literal token at the start of `rest` in a rule `parent`: its length, role, and
/// whether it is a statement separator.
fn punctuation(rest: &str, parent: Rule) -> (usize, Kind, bool) {
    let attached = matches!(
        parent,
        Rule::call_args
            | Rule::params
            | Rule::fn_decl
            | Rule::index
            | Rule::decl_name
            | Rule::record_item
            | Rule::record_prefix
            | Rule::use_group
    );
    let bracket = Bracket { attached, spaced: matches!(parent, Rule::record_lit | Rule::if_expr | Rule::record_stmt) };
    let statements = matches!(parent, Rule::block | Rule::when_body);
    if rest.starts_with("::") {
        return (2, Kind::PathSep, false);
    }
    if rest.starts_with("..") {
        return (2, Kind::Range, false);
    }
    let c = rest.chars().next().unwrap_or(' ');
    let kind = match c {
        '{' if statements => Kind::BlockOpen,
        '}' if statements => Kind::BlockClose,
        '(' | '[' | '{' => Kind::Open(bracket),
        ')' | ']' | '}' => Kind::Close(bracket),
        ',' => Kind::Comma,
        ';' => Kind::Semi,
        ':' => Kind::Colon,
        '.' => Kind::Dot,
        '=' => Kind::Eq,
        // Not a literal of the grammar: kept as it is (the formatter's check of its output
        // would catch a change of meaning).
        _ => Kind::Word,
    };
    (c.len_utf8(), kind, statements && matches!(c, ',' | ';'))
}
