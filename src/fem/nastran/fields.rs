//! Card images to cards: the fields of each card, its continuations joined (MSC Nastran
//! Quick Reference Guide, "Bulk Data Entry Format": small field, large field, free field).
//!
//! - Small field: name in columns 1–8, eight data fields of 8 columns, columns 73–80 the
//!   continuation marker. Large field: a `*` after the name, four data fields of 16 columns,
//!   continued by a line starting with `*`. Free field: fields separated by commas (a `*`
//!   after the name: four data fields per line as in large field).
//! - A continuation line starts with `+`, `*` or a blank first field and follows the line it
//!   continues; when both lines carry markers they must agree (sorted decks).
//! - `$` starts a comment; tabs advance to the next multiple of 8 columns; text before a
//!   `BEGIN BULK` line of the main file (executive and case control) is skipped; `ENDDATA`
//!   ends the deck; columns past 80 of a fixed-field line are ignored.
//! - `INCLUDE 'file'` reads another file (relative to the including file); the quoted name may
//!   continue over several lines. Missing files and include cycles are errors.
//!
//! Each physical line fills its share of the card's fields (8, or 4 in large field) before
//! the next line's fields follow, so field numbers are those of the QRG whatever the format.

use super::cards::IdItem;
use super::{ErrorKind, Loc, NastranError, SourceFile};
use crate::fem::Dofs;
use std::path::{Path, PathBuf};

/// One card: its name (upper case, without `*`) and data fields (trimmed, upper case; the
/// QRG's fields 2–9 of each line in order, blank as "").
#[derive(Clone, Debug, PartialEq)]
pub struct RawCard {
    pub name: String,
    pub fields: Vec<String>,
    pub loc: Loc,
}

/// The cards of a deck and the texts of its files.
#[derive(Clone, Debug, Default)]
pub struct RawDeck {
    pub files: Vec<SourceFile>,
    pub cards: Vec<RawCard>,
}

/// A card being read: the fields so far and how many the lines read so far account for.
struct Pending {
    card: RawCard,
    filled: usize,
    marker: String,
}

struct Reader {
    deck: RawDeck,
    errors: Vec<NastranError>,
    /// Canonical paths of the files being read (include cycles).
    stack: Vec<PathBuf>,
    ended: bool,
}

/// Reads the deck at `path` (its text given, or read from the file) and its INCLUDEs.
pub fn read_deck(path: &Path, text: Option<&str>) -> Result<RawDeck, Vec<NastranError>> {
    let mut r = Reader { deck: RawDeck::default(), errors: Vec::new(), stack: Vec::new(), ended: false };
    let text = match text {
        Some(t) => t.to_string(),
        None => match std::fs::read(path) {
            Ok(b) => String::from_utf8_lossy(&b).into_owned(),
            Err(e) => {
                let loc = Loc::default();
                let msg = format!("cannot read the deck `{}`: {e}", path.display());
                return Err(vec![NastranError::at(&loc, ErrorKind::Include, msg, "check the file name")]);
            }
        },
    };
    r.read_file(path, text, true);
    if r.errors.is_empty() {
        Ok(r.deck)
    } else {
        Err(r.errors)
    }
}

/// Tab stops every 8 columns; characters outside ASCII become `?` (never valid in a field).
fn expand(line: &str) -> String {
    let mut out = String::with_capacity(line.len() + 8);
    for ch in line.chars() {
        if ch == '\t' {
            let n = 8 - out.len() % 8;
            out.extend(std::iter::repeat_n(' ', n));
        } else if ch.is_ascii() {
            out.push(ch);
        } else {
            out.push('?');
        }
    }
    out
}

/// Columns `start .. start + len` of an ASCII line, trimmed.
fn column(line: &str, start: usize, len: usize) -> &str {
    let end = (start + len).min(line.len());
    if start >= end {
        ""
    } else {
        line[start..end].trim()
    }
}

/// A line split into (first field, data fields, continuation marker, fields per line).
fn split(line: &str) -> (String, Vec<String>, String, usize) {
    if line.contains(',') {
        let mut tokens: Vec<String> = line.split(',').map(|t| t.trim().to_ascii_uppercase()).collect();
        let first = tokens.remove(0);
        let per = if first.ends_with('*') || first.starts_with('*') { 4 } else { 8 };
        let mut marker = String::new();
        if tokens.len() == per + 1 {
            marker = tokens.pop().unwrap_or_default();
        }
        let per = per.max(tokens.len());
        return (first, tokens, marker, per);
    }
    let first = column(line, 0, 8).to_ascii_uppercase();
    let (per, width) = if first.ends_with('*') || first.starts_with('*') { (4, 16) } else { (8, 8) };
    let data = (0..per).map(|k| column(line, 8 + k * width, width).to_ascii_uppercase()).collect();
    let marker = column(line, 72, 8).to_ascii_uppercase();
    (first, data, marker, per)
}

/// A card name: a letter, then letters and digits.
fn is_name(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|ch| ch.is_ascii_alphabetic()) && c.all(|ch| ch.is_ascii_alphanumeric())
}

/// Byte ranges of the lines of a text (without the line ends).
fn line_ranges(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, b) in text.bytes().enumerate() {
        if b == b'\n' {
            let end = if i > start && text.as_bytes()[i - 1] == b'\r' { i - 1 } else { i };
            out.push(start..end);
            start = i + 1;
        }
    }
    if start < text.len() {
        out.push(start..text.len());
    }
    out
}

fn strip_marker(m: &str) -> &str {
    m.trim_start_matches(['+', '*'])
}

impl Reader {
    fn read_file(&mut self, path: &Path, text: String, main: bool) {
        let file = self.deck.files.len();
        self.deck.files.push(SourceFile { path: path.to_path_buf(), text: String::new() });
        self.stack.push(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()));
        let lines = line_ranges(&text);
        let mut first = 0;
        if main {
            let begin = lines.iter().position(|r| {
                let l = text[r.clone()].trim_start().to_ascii_uppercase();
                l.starts_with("BEGIN") && l.contains("BULK")
            });
            first = begin.map_or(0, |i| i + 1);
        }
        let mut pending: Option<Pending> = None;
        let mut i = first;
        while i < lines.len() && !self.ended {
            let range = lines[i].clone();
            let loc = Loc { file, line: i + 1, span: range.clone() };
            let raw = &text[range];
            let content = raw.split('$').next().unwrap_or("");
            if content.trim().is_empty() {
                i += 1;
                continue;
            }
            let upper = content.trim_start().to_ascii_uppercase();
            if upper.starts_with("ENDDATA") {
                self.ended = true;
                break;
            }
            if upper.starts_with("INCLUDE") {
                self.finish(&mut pending);
                i = self.include(path, &text, &lines, i, loc);
                continue;
            }
            self.card_line(&expand(content), loc, &mut pending);
            i += 1;
        }
        self.finish(&mut pending);
        self.deck.files[file].text = text;
        self.stack.pop();
    }

    fn finish(&mut self, pending: &mut Option<Pending>) {
        if let Some(p) = pending.take() {
            let mut card = p.card;
            while card.fields.last().is_some_and(|f| f.is_empty()) {
                card.fields.pop();
            }
            self.deck.cards.push(card);
        }
    }

    fn card_line(&mut self, line: &str, loc: Loc, pending: &mut Option<Pending>) {
        let (first, data, marker, per) = split(line);
        let continuation = first.is_empty() || first.starts_with('+') || first.starts_with('*');
        if continuation {
            let Some(p) = pending.as_mut() else {
                let msg = "a continuation line with no card before it".to_string();
                let hint = "continuation lines (blank, `+` or `*` first field) must follow the card they continue";
                self.errors.push(NastranError::at(&loc, ErrorKind::Syntax, msg, hint));
                return;
            };
            let (mine, theirs) = (strip_marker(&first), strip_marker(&p.marker));
            if !mine.is_empty() && !theirs.is_empty() && mine != theirs {
                let msg = format!("continuation marker `{first}` does not match `{}` of the line before", p.marker);
                let hint = "the deck must be sorted: each continuation follows its parent line with the same marker";
                self.errors.push(NastranError::at(&loc, ErrorKind::Syntax, msg, hint));
                return;
            }
            p.card.fields.resize(p.filled, String::new());
            p.card.fields.extend(data);
            p.filled += per;
            p.marker = marker;
            return;
        }
        self.finish(pending);
        let name = first.trim_end_matches('*').to_string();
        if !is_name(&name) {
            let msg = format!("`{first}` is not a card name");
            self.errors.push(NastranError::at(&loc, ErrorKind::Syntax, msg, "a bulk-data card starts with its name in columns 1–8"));
            return;
        }
        *pending = Some(Pending { card: RawCard { name, fields: data, loc }, filled: per, marker });
    }

    /// Reads `INCLUDE 'name'` starting at line `i` (the name possibly over several lines),
    /// then the file; returns the next line to read.
    fn include(&mut self, path: &Path, text: &str, lines: &[std::ops::Range<usize>], i: usize, loc: Loc) -> usize {
        let content = |k: usize| text[lines[k].clone()].split('$').next().unwrap_or("").to_string();
        let first = content(i);
        let rest = first.trim_start()[7..].trim().to_string();
        let mut next = i + 1;
        let name = if let Some(q) = rest.strip_prefix('\'').or_else(|| rest.strip_prefix('"')) {
            let quote = rest.as_bytes()[0] as char;
            let mut name = q.to_string();
            while !name.contains(quote) {
                if next >= lines.len() {
                    let hint = "close the file name with a quote";
                    self.errors.push(NastranError::at(&loc, ErrorKind::Syntax, "unclosed INCLUDE file name", hint));
                    return next;
                }
                name.push_str(content(next).trim());
                next += 1;
            }
            name.split(quote).next().unwrap_or("").to_string()
        } else {
            rest.split_whitespace().next().unwrap_or("").to_string()
        };
        if name.is_empty() {
            self.errors.push(NastranError::at(&loc, ErrorKind::Syntax, "INCLUDE without a file name", "write INCLUDE 'file.bdf'"));
            return next;
        }
        let target = path.parent().unwrap_or(Path::new("")).join(&name);
        let canonical = std::fs::canonicalize(&target).unwrap_or_else(|_| target.clone());
        if self.stack.contains(&canonical) {
            let msg = format!("INCLUDE '{name}' includes a file that is already being read (an include cycle)");
            self.errors.push(NastranError::at(&loc, ErrorKind::Include, msg, "remove the INCLUDE that closes the cycle"));
            return next;
        }
        match std::fs::read(&target) {
            Ok(bytes) => self.read_file(&target, String::from_utf8_lossy(&bytes).into_owned(), false),
            Err(e) => {
                let msg = format!("cannot read the included file `{}`: {e}", target.display());
                let hint = "INCLUDE paths are relative to the file that includes them";
                self.errors.push(NastranError::at(&loc, ErrorKind::Include, msg, hint));
            }
        }
        next
    }
}

/// An integer field (`12`, `-1`, `+3`).
pub fn parse_int(s: &str) -> Option<i64> {
    let digits = s.strip_prefix(['+', '-']).unwrap_or(s);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// A real field in NASTRAN's forms: `1.5`, `1.5E3`, `1.5D3`, `1.5+3`, `1.5-3`, `.5`, `1.`,
/// and integers (`7`). None for anything else or an infinite value.
pub fn parse_real(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    if b.is_empty() || !b.iter().any(u8::is_ascii_digit) {
        return None;
    }
    let mut t = String::with_capacity(s.len() + 1);
    for (i, &c) in b.iter().enumerate() {
        match c {
            b'0'..=b'9' | b'.' => t.push(c as char),
            b'E' | b'D' | b'e' | b'd' => t.push('E'),
            b'+' | b'-' => {
                // A sign after the mantissa without E is the exponent's (1.5+3 = 1.5E+3).
                if i > 0 && !matches!(b[i - 1], b'E' | b'D' | b'e' | b'd') {
                    t.push('E');
                }
                t.push(c as char);
            }
            _ => return None,
        }
    }
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A field written as a real (not an integer): `1.`, `2.5`, `1+3`.
pub fn is_real(s: &str) -> bool {
    parse_int(s).is_none() && parse_real(s).is_some()
}

/// The QRG field number (2–9) and line of data field `i`, for messages.
fn field_name(i: usize) -> String {
    if i < 8 {
        format!("field {}", i + 2)
    } else {
        format!("field {} of continuation {}", i % 8 + 2, i / 8)
    }
}

pub(super) type R<T> = Result<T, NastranError>;

/// Typed access to a card's fields.
impl RawCard {
    pub fn raw(&self, i: usize) -> &str {
        self.fields.get(i).map_or("", String::as_str)
    }

    pub fn err(&self, kind: ErrorKind, message: impl Into<String>, hint: impl Into<String>) -> NastranError {
        NastranError::at(&self.loc, kind, message, hint)
    }

    pub(super) fn bad(&self, i: usize, what: &str, expects: &str) -> NastranError {
        let msg = format!("{} {} ({what}) expects {expects}, found `{}`", self.name, field_name(i), self.raw(i));
        self.err(ErrorKind::Field, msg, format!("see the {} card in the NASTRAN Quick Reference Guide", self.name))
    }

    pub fn int_or(&self, i: usize, what: &str, default: i64) -> R<i64> {
        match self.raw(i) {
            "" => Ok(default),
            s => parse_int(s).ok_or_else(|| self.bad(i, what, "an integer")),
        }
    }

    /// A positive id (required).
    pub fn id(&self, i: usize, what: &str) -> R<u32> {
        match self.opt_id(i, what)? {
            Some(v) => Ok(v),
            None => Err(self.bad(i, what, "a positive integer id")),
        }
    }

    /// A positive id, or None when blank or 0.
    pub fn opt_id(&self, i: usize, what: &str) -> R<Option<u32>> {
        let v = self.int_or(i, what, 0)?;
        match u32::try_from(v) {
            Ok(0) => Ok(None),
            Ok(v) => Ok(Some(v)),
            Err(_) => Err(self.bad(i, what, "a positive integer id")),
        }
    }

    pub fn real_or(&self, i: usize, what: &str, default: f64) -> R<f64> {
        Ok(self.opt_real(i, what)?.unwrap_or(default))
    }

    pub fn opt_real(&self, i: usize, what: &str) -> R<Option<f64>> {
        match self.raw(i) {
            "" => Ok(None),
            s => parse_real(s).map(Some).ok_or_else(|| self.bad(i, what, "a real number")),
        }
    }

    pub fn reals<const N: usize>(&self, start: usize, what: &str) -> R<[f64; N]> {
        let mut out = [0.0; N];
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.real_or(start + k, what, 0.0)?;
        }
        Ok(out)
    }

    pub fn dofs(&self, i: usize, what: &str) -> R<Dofs> {
        let s = self.raw(i);
        if s.starts_with(['+', '-']) {
            return Err(self.bad(i, what, "component digits 1–6"));
        }
        Dofs::from_digits(s).ok_or_else(|| self.bad(i, what, "component digits 1–6"))
    }

    /// A single component 1–6.
    pub fn component(&self, i: usize, what: &str) -> R<u8> {
        match self.int_or(i, what, 0)? {
            c @ 1..=6 => Ok(c as u8),
            _ => Err(self.bad(i, what, "one component digit 1–6 (scalar points are not supported)")),
        }
    }

    /// Ids from field `start` on, with `id THRU id` ranges; blanks skipped.
    pub fn id_list(&self, start: usize, what: &str) -> R<Vec<IdItem>> {
        let mut out = Vec::new();
        let mut i = start;
        while i < self.fields.len() {
            if self.raw(i).is_empty() {
                i += 1;
                continue;
            }
            let a = self.id(i, what)?;
            if self.raw(i + 1) == "THRU" {
                let b = self.id(i + 2, what)?;
                if b < a {
                    return Err(self.err(
                        ErrorKind::Field,
                        format!("{} `{a} THRU {b}`: the range is empty", self.name),
                        "write the smaller id first",
                    ));
                }
                out.push(IdItem::Thru(a, b));
                i += 3;
            } else {
                out.push(IdItem::One(a));
                i += 1;
            }
        }
        Ok(out)
    }
}

impl RawCard {
    pub(super) fn bad_offt(&self, id: u32) -> NastranError {
        let msg = format!("{} {id}: OFFT `{}` is not supported", self.name, self.raw(7));
        self.err(ErrorKind::Unsupported, msg, "OFFT must start with G (vector in GA's displacement system) or B (basic)")
    }
}
