//! Syntax errors: what the grammar expected, in words, and what the text has instead.

use super::Rule;
use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};

/// Human names of grammar rules for "expected …" messages.
fn rule_name(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::expr | Rule::postfix_expr | Rule::expr_only => "an expression",
        Rule::ident | Rule::path => "a name",
        Rule::number | Rule::quantity => "a number",
        Rule::unit_expr | Rule::unit_factor | Rule::unit_factor_first | Rule::known_unit => "a unit",
        Rule::string => "a string",
        Rule::block => "`{`",
        Rule::call_args => "`(`",
        Rule::use_decl | Rule::kw_use => "`use`",
        Rule::const_decl | Rule::kw_const => "`const`",
        Rule::fn_decl | Rule::kw_fn => "`fn`",
        Rule::model_decl | Rule::kw_model => "`model`",
        Rule::analysis_decl => "an analysis such as `simulate NAME on MODEL`",
        Rule::param_decl => "`param`",
        Rule::body_decl => "`body`",
        Rule::joint_decl => "`joint`",
        Rule::spring_decl => "`spring_damper`",
        Rule::output_decl => "`output`",
        Rule::runway_decl => "`runway`",
        Rule::state_decl => "`state`",
        Rule::coupler_decl => "`coupler`",
        Rule::aero_decl => "`aero`",
        Rule::aerodynamics_decl => "`aerodynamics`",
        Rule::contact_decl => "`contact`",
        Rule::point_decl => "`point`",
        Rule::mesh_node => "`node`",
        Rule::mesh_element => "a mesh element such as `beam3d(a, b, …)`",
        Rule::for_stmt => "`for`",
        Rule::set_stmt => "`set`",
        Rule::initial_stmt => "`initial`",
        Rule::record_stmt => "`record`",
        Rule::when_stmt => "`when`",
        Rule::kw_stop => "`stop`",
        Rule::when_body => "the actions of an event `{ stop | record | set NAME = value }`",
        Rule::property => "a property `name = value`",
        Rule::decl_name => "a name",
        Rule::type_ann => "a unit",
        Rule::kw_on => "`on`",
        Rule::kw_in => "`in`",
        Rule::kw_else => "`else`",
        Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::pow => "an operator",
        Rule::EOI => "end of file",
        Rule::record_item => "an output name",
        Rule::arg | Rule::named_arg => "an argument",
        Rule::vector | Rule::vector_quantity => "a vector",
        _ => return None,
    })
}

pub(super) fn syntax_error(file: FileId, text: &str, e: pest::error::Error<Rule>) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<&str> = Vec::new();
    if let ErrorVariant::ParsingError { positives, .. } = &e.variant {
        for r in positives {
            if let Some(n) = rule_name(*r) {
                if !expected.contains(&n) {
                    expected.push(n);
                }
            }
        }
    }
    // Collapse the long list the parser produces at the start of a statement.
    let stmt_words = ["`param`", "`body`", "`joint`", "`spring_damper`", "`output`", "`point`", "`for`"];
    if stmt_words.iter().filter(|w| expected.contains(w)).count() >= 4 {
        expected.retain(|w| !stmt_words.contains(w) && !["`set`", "`initial`", "`record`", "`const`"].contains(w));
        expected.insert(0, "a statement (`body`, `joint`, `param`, `output`, … or `name = value`)");
    }
    let found = found_token(text, pos);
    let (end, found_desc) = match &found {
        Some(tok) => (pos + tok.len(), format!("`{tok}`")),
        None => (pos, "end of file".to_string()),
    };
    let message = if expected.is_empty() {
        format!("unexpected {found_desc}")
    } else {
        format!("expected {}, found {found_desc}", join_or(&expected))
    };
    let span = Span::new(file, pos, end.max(pos));
    // Declarations of the full language that this version does not read yet.
    const PLANNED: &[&str] = &["table", "material", "section", "force", "port"];
    let planned = |tok: &str, span: Span| {
        Diagnostic::error(Code::SyntaxError, format!("`{tok}` declarations are not supported by this version of mbdc"))
            .at(span, "not available yet")
            .note("this version reads: use, const, fn, model, param, body, joint, spring_damper, point, output, input, runway, contact, for, and the analyses simulate, equilibrium, modes, linearize, campbell")
    };
    if found.as_deref() == Some("component") && expected.iter().any(|e| e.starts_with("a statement")) {
        return Diagnostic::error(Code::SyntaxError, "a `component` is declared at file level, not inside a model")
            .at(span, "inside a block")
            .hint("declare `component NAME(…) { … }` beside the model and write `instance NAME = COMPONENT(…)` in it");
    }
    if let Some(tok) = found.as_deref().filter(|t| PLANNED.contains(t)) {
        if expected.iter().any(|e| e.starts_with("a statement") || e.contains("`model`") || e.contains("property")) {
            return planned(tok, span);
        }
    }
    // At file level `table T { … }` reads like an analysis `KIND NAME on MODEL`: the parser
    // stops at `{`; blame the word that starts the item.
    if expected.iter().any(|e| e.contains("`on`")) {
        let line_start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
        let line = &text[line_start..];
        let word: String = line.trim_start().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if word == "component" {
            return Diagnostic::error(Code::SyntaxError, message)
                .at(span, "unexpected here")
                .hint("a component lists its parameters in parentheses: `component Wheel(mount: body, r: m = 0.5 m) { … }`, or `component Wheel() { … }`");
        }
        if PLANNED.contains(&word.as_str()) {
            let start = line_start + (line.len() - line.trim_start().len());
            return planned(&word, Span::new(file, start, start + word.len()));
        }
    }
    if let Some(d) = misspelled_keyword(file, text, pos, expected.iter().any(|e| e.contains("`on`"))) {
        return d;
    }
    let mut d = Diagnostic::error(Code::SyntaxError, message).at(span, "unexpected here");
    if let Some(tok) = &found {
        if tok == "=" && expected.iter().any(|e| e.contains("operator")) {
            d = d.hint("use `==` to compare; `=` only gives a property its value");
        }
        if ["begin", "end", "set", "structural"].contains(&tok.as_str()) && text.contains("begin:") {
            d = d.hint("this looks like an MBDyn input file; mbdc reads the .mbd modelling language");
        }
    }
    d
}

/// Words that start an item at file level (an analysis starts with its kind, any name).
pub const ITEM_KEYWORDS: &[&str] = &["use", "const", "fn", "model", "component", "airfoil", "rotor"];
/// Words that start a statement in a model or component block (a property starts with its
/// name).
pub const MODEL_STATEMENT_KEYWORDS: &[&str] = &[
    "param",
    "const",
    "body",
    "joint",
    "spring_damper",
    "output",
    "input",
    "state",
    "coupler",
    "aero",
    "aerodynamics",
    "runway",
    "contact",
    "point",
    "instance",
    "group",
    "for",
    "if",
];
/// Words that start a statement in an analysis block.
pub const ANALYSIS_STATEMENT_KEYWORDS: &[&str] = &["set", "initial", "record", "report", "when"];

/// A syntax error just after a word that starts an item or a statement and is one or two
/// edits from a keyword: `modle Crane {` is read as an analysis of kind `modle` and fails at
/// `{` (expecting `on`); `bdy arm: rigid` is read as a property `bdy` and fails at `arm`.
/// Blame the word, not where the parser stopped.
fn misspelled_keyword(file: FileId, text: &str, pos: usize, expected_on: bool) -> Option<Diagnostic> {
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let line_start = text[..pos].rfind('\n').map_or(0, |i| i + 1);
    let (start, word, candidates) = if expected_on {
        // An item read as an analysis: its first word, at the start of its line.
        let line = &text[line_start..pos];
        let start = line_start + (line.len() - line.trim_start().len());
        let word: String = text[start..].chars().take_while(|&c| is_word(c)).collect();
        (start, word, ITEM_KEYWORDS.to_vec())
    } else {
        // A statement read as a property: the parser stops at its first word, or just after
        // it (`bdy arm` fails at `arm`).
        let at_word = text[pos..].starts_with(is_word);
        let before = if at_word { &text[..pos] } else { text[..pos].trim_end_matches([' ', '\t']) };
        let start = if at_word {
            pos
        } else {
            before.rfind(|c: char| !is_word(c)).map_or(0, |i| i + before[i..].chars().next().map_or(1, char::len_utf8))
        };
        let word: String = text[start..].chars().take_while(|&c| is_word(c)).collect();
        let lead = text[..start].trim_end_matches([' ', '\t']);
        if !(lead.is_empty() || lead.ends_with(['\n', '{', ';'])) {
            return None;
        }
        // (Inside a block the parser does not know which kind of block: any statement word.)
        let candidates = if brace_depth(&text[..start]) > 0 {
            MODEL_STATEMENT_KEYWORDS.iter().chain(ANALYSIS_STATEMENT_KEYWORDS).copied().collect()
        } else {
            ITEM_KEYWORDS.to_vec()
        };
        (start, word, candidates)
    };
    // Short words are near too many keywords (`f` is one edit from `if`) to be sure.
    if word.chars().count() < 3 || word.starts_with(|c: char| c.is_ascii_digit()) || candidates.contains(&word.as_str()) {
        return None;
    }
    let keyword = crate::diag::did_you_mean(&word, candidates.iter().copied())?;
    Some(
        Diagnostic::error(Code::SyntaxError, format!("unknown keyword `{word}`; did you mean `{keyword}`?"))
            .at(Span::new(file, start, start + word.len()), "not a keyword")
            .hint(format!("write `{keyword}`")),
    )
}

/// How many braces are open at the end of `text` (comments and strings skipped).
fn brace_depth(text: &str) -> usize {
    let mut depth = 0usize;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                chars.by_ref().find(|&c| c == '\n');
            }
            '"' => {
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '"' | '\n' => break,
                        _ => {}
                    }
                }
            }
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    depth
}

fn found_token(text: &str, pos: usize) -> Option<String> {
    let rest = text.get(pos..)?;
    let mut chars = rest.chars();
    let c = chars.next()?;
    if c.is_alphanumeric() || c == '_' {
        Some(rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.').collect())
    } else {
        Some(c.to_string())
    }
}

fn join_or(items: &[&str]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].to_string(),
        _ => format!("{} or {}", items[..items.len() - 1].join(", "), items[items.len() - 1]),
    }
}
