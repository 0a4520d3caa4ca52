//! A lexical pre-scan that bounds how deeply a text can nest before the parser sees it.
//!
//! The parser, the AST and every later pass over expressions are recursive, so a text that
//! nests without bound (thousands of parentheses, a sum of thousands of terms, a chain of
//! `else if`, `x[0][0]…`) would overflow the stack. This scan measures, at every token, an
//! upper bound of the depth of the syntax tree at that point and rejects the text (E0107)
//! once it passes [`MAX_NESTING`]:
//!
//! depth = open brackets + Σ over the open brackets (and the file level) of the operators met
//! at that level since its last separator.
//!
//! Operators are the prefix and infix operators, `if`, a field access `.` and a call or index
//! bracket that follows an operand (each adds one level to the tree). Separators start a
//! sibling subtree, so they reset their level's count: `,` `;` a lone `=` (a property or
//! argument value), a lone `:` (a declaration's kind or a type), and the reserved words that
//! begin a statement or an item. The bound is conservative (a unit's `*` counts too) and
//! generous for real models, whose deepest expressions are a few tens of levels.
//!
//! The scan also rejects characters that are no part of the language outside comments and
//! strings (`#`, `$`, `` ` ``, `~`, `?`, `'`, `|` or `&` not doubled), with a hint for the
//! likely intent, so the parser's messages stay about grammar.

use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};

/// The deepest nesting a text may have (brackets plus operators along one path of the tree).
pub const MAX_NESTING: usize = 256;

/// Reserved words that begin a statement or an item: a new sibling of whatever came before.
const STATEMENT_WORDS: &[&str] =
    &["param", "const", "body", "joint", "spring_damper", "output", "point", "for", "set", "initial", "record", "fn", "model", "use"];

/// Checks the nesting bound and the character set. `Ok` means the parser may run.
pub fn check(file: FileId, text: &str) -> Result<(), Diagnostic> {
    let b = text.as_bytes();
    // Operators met at each open level since its last separator; `levels[0]` is the file.
    let mut levels: Vec<usize> = vec![0];
    let mut sum = 0usize;
    // Whether the previous token ended an operand (so `(`/`[` after it is a call or index).
    let mut after_operand = false;
    let mut i = 0;
    while i < b.len() {
        if let Some((next, string)) = skip_trivia(b, i) {
            i = next;
            if string {
                after_operand = true;
            }
            continue;
        }
        let c = b[i];
        let start = i;
        let t = if c.is_ascii_digit() {
            number(b, start)
        } else if c.is_ascii_alphabetic() || c == b'_' || c >= 0x80 {
            word(text, start)
        } else {
            punctuation(file, text, start, after_operand, &mut levels, &mut sum)?
        };
        i = t.end;
        if t.reset {
            sum -= std::mem::take(levels.last_mut().expect("file level"));
        }
        *levels.last_mut().expect("file level") += t.ops;
        sum += t.ops;
        if levels.len() - 1 + sum > MAX_NESTING {
            return Err(too_deep(file, text, start, i));
        }
        after_operand = t.operand;
    }
    Ok(())
}

/// What one token does to the count: its end, its operators, whether it separates and ends an operand.
struct Token {
    end: usize,
    ops: usize,
    reset: bool,
    operand: bool,
}

/// Skips whitespace, a comment or a string at `i`: its end and whether it was a string (an operand).
fn skip_trivia(b: &[u8], mut i: usize) -> Option<(usize, bool)> {
    match b[i] {
        b' ' | b'\t' | b'\r' | b'\n' => Some((i + 1, false)),
        b'/' if b.get(i + 1) == Some(&b'/') => {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            Some((i, false))
        }
        b'/' if b.get(i + 1) == Some(&b'*') => {
            i += 2;
            while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                i += 1;
            }
            Some(((i + 2).min(b.len()), false))
        }
        b'"' => {
            i += 1;
            while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            Some(((i + 1).min(b.len()), true))
        }
        _ => None,
    }
}

/// A number literal at `start`, with its exponent and unit letters: an operand.
fn number(b: &[u8], start: usize) -> Token {
    let mut i = start + 1;
    while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || (b[i] == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))) {
        // An exponent's sign belongs to the number: `1e-7`.
        if (b[i] == b'e' || b[i] == b'E') && matches!(b.get(i + 1), Some(b'+' | b'-')) {
            i += 1;
        }
        i += 1;
    }
    Token { end: i, ops: 0, reset: false, operand: true }
}

/// A word at `start`: `if` is an operator, a statement word a separator, any other an operand.
fn word(text: &str, start: usize) -> Token {
    let b = text.as_bytes();
    let mut i = start;
    while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] >= 0x80) {
        i += 1;
    }
    let word = &text[start..i];
    let mut t = Token { end: i, ops: 0, reset: false, operand: false };
    if word == "if" {
        t.ops = 1;
    } else if STATEMENT_WORDS.contains(&word) {
        t.reset = true;
    } else {
        t.operand = true;
    }
    t
}

/// A bracket (opening or closing a level), separator or operator at `start`; else a stray character.
fn punctuation(
    file: FileId,
    text: &str,
    start: usize,
    after_operand: bool,
    levels: &mut Vec<usize>,
    sum: &mut usize,
) -> Result<Token, Diagnostic> {
    let b = text.as_bytes();
    let c = b[start];
    let mut i = start + 1;
    let mut ops = 0;
    let mut reset = false;
    let mut operand = false;
    match c {
        b'(' | b'[' | b'{' => {
            if after_operand && c != b'{' {
                // A call or an index: one more level around the operand before it.
                *levels.last_mut().expect("file level") += 1;
                *sum += 1;
            }
            levels.push(0);
        }
        b')' | b']' | b'}' => {
            if levels.len() > 1 {
                *sum -= levels.pop().expect("open level");
            }
            operand = c != b'}';
        }
        b',' | b';' => reset = true,
        b'=' | b'<' | b'>' | b'!' => {
            if b.get(i) == Some(&b'=') {
                i += 1;
                ops = 1;
            } else if c == b'=' {
                reset = true;
            } else {
                ops = 1;
            }
        }
        b':' => {
            if b.get(i) == Some(&b':') {
                i += 1;
                operand = false;
            } else {
                reset = true;
            }
        }
        b'.' => {
            if b.get(i) == Some(&b'.') {
                // `..` of a range: a separator between the two bounds.
                i += 1;
                reset = true;
            } else {
                ops = 1;
            }
        }
        b'&' | b'|' if b.get(i) == Some(&c) => {
            i += 1;
            ops = 1;
        }
        b'+' | b'-' | b'*' | b'/' | b'^' | b'@' => ops = 1,
        _ => return Err(stray_character(file, text, start)),
    }
    Ok(Token { end: i, ops, reset, operand })
}

fn too_deep(file: FileId, text: &str, start: usize, end: usize) -> Diagnostic {
    let end = end.max(start + 1).min(text.len());
    let end = (end..=text.len()).find(|&e| text.is_char_boundary(e)).unwrap_or(text.len());
    Diagnostic::error(Code::NestingTooDeep, format!("the text nests more than {MAX_NESTING} levels deep here"))
        .at(Span::new(file, start, end), "too deeply nested")
        .note(format!(
            "mbdc reads expressions of at most {MAX_NESTING} levels of brackets and operators along one path (a sum of n terms is n levels deep); the bound keeps the compiler's memory bounded"
        ))
        .hint("name the parts: split the expression into `const`s or `param`s, or give long lists as vectors")
}

fn stray_character(file: FileId, text: &str, at: usize) -> Diagnostic {
    let ch = text[at..].chars().next().unwrap_or('?');
    let span = Span::new(file, at, at + ch.len_utf8());
    let d = Diagnostic::error(Code::SyntaxError, format!("`{ch}` is not part of the .mbd language")).at(span, "unexpected character");
    match ch {
        '#' if text[..at].ends_with('r') => d
            .note("raw identifiers (`r#name`) do not exist in .mbd: reserved words such as `fn`, `if` or `for` cannot be names")
            .hint("choose another name, e.g. `fn_value`"),
        '#' => d.hint("comments start with `//` (or `/* … */`)"),
        '&' | '|' => d.hint(format!("the logical operators are `{ch}{ch}`")),
        '\'' => d.hint("strings are written in double quotes: \"…\""),
        _ => d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn depth_ok(text: &str) -> bool {
        check(FileId(0), text).is_ok()
    }

    #[test]
    fn real_models_pass() {
        assert!(depth_ok(
            "model M { param a = (1 + 2) * 3 m/s^2\n body b: rigid { mass = 1 kg, at = [0, -a * 1 s^2] }\n output x = sin(a * 2)[0].y }"
        ));
        let many_statements: String = (0..5000)
            .map(|i| format!("joint j{i}: revolute(a, b, at = [0, 0] m) {{ initial = 1 deg }}\ncontact c{i}: wheel(b, r)\n"))
            .collect();
        assert!(depth_ok(&format!("model M {{ {many_statements} }}")));
        let long_table: String = (0..100_000).map(|i| format!("-{i}.5e-3, ")).collect();
        assert!(depth_ok(&format!("model M {{ const t = [{long_table}] m }}")));
        assert!(depth_ok(&"model M {}\n".repeat(50_000)));
        assert!(depth_ok("model M { for i in 0..10 { body b[i]: rigid {} } }"));
    }

    #[test]
    fn deep_texts_are_refused_at_the_limit() {
        let at = |n: usize| format!("model M {{ param p = {}1{} }}", "(".repeat(n), ")".repeat(n));
        assert!(depth_ok(&at(MAX_NESTING - 2)));
        assert!(!depth_ok(&at(MAX_NESTING + 1)));
        for deep in [
            format!("model M {{ param p = {} }}", vec!["1"; 300].join("+")),
            format!("model M {{ param p = {}1 }}", "-".repeat(300)),
            format!("model M {{ param p = x{} }}", "[0]".repeat(300)),
            format!("model M {{ param p = x{} }}", ".b".repeat(300)),
            format!("model M {{ param p = {}{{ 2 }} }}", "if c { 1 } else ".repeat(300)),
            format!("model M {{ param p = {}1{} }}", "f(".repeat(300), ")".repeat(300)),
            format!("model M {{ param p = a{} }}", "\n+ a".repeat(300)),
            format!("model M {{ param p = {}1 }}", "1 + input + ".repeat(200)),
        ] {
            let d = check(FileId(0), &deep).unwrap_err();
            assert_eq!(d.code, Code::NestingTooDeep, "{deep:.60}");
        }
    }

    #[test]
    fn stray_characters_are_named() {
        let d = check(FileId(0), "model M { output r#fn = 1 }").unwrap_err();
        assert!(d.message.contains("`#`"), "{}", d.message);
        assert!(d.notes.iter().any(|n| n.contains("raw identifiers")), "{:?}", d.notes);
        assert!(depth_ok("model M { const s = \"a # b\" // # comment\n /* # */ }"));
    }
}
