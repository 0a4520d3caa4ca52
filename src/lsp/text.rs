//! A document's text: byte offsets ↔ LSP positions (lines and UTF-16 code units), and a
//! syntax tree for a text that does not parse yet.

use crate::source::FileId;
use crate::syntax::ast;
use lsp_types::{Position, Range};

/// A text with its line starts.
pub struct Text<'t> {
    pub text: &'t str,
    /// Byte offset of the start of each line (line 0 starts at 0).
    starts: Vec<usize>,
}

impl<'t> Text<'t> {
    pub fn new(text: &'t str) -> Text<'t> {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Text { text, starts }
    }

    /// The position of a byte offset (clamped to the text, moved back to a character
    /// boundary): its line and its column in UTF-16 code units, as LSP counts them.
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let character = self.text[start..offset].encode_utf16().count();
        Position { line: line as u32, character: character as u32 }
    }

    pub fn range(&self, start: usize, end: usize) -> Range {
        Range { start: self.position(start), end: self.position(end.max(start)) }
    }

    /// The byte offset of a position; a column past the line's end is its end, a line past
    /// the text's end is the text's end.
    pub fn offset(&self, p: Position) -> usize {
        let Some(&start) = self.starts.get(p.line as usize) else { return self.text.len() };
        let end = self.starts.get(p.line as usize + 1).map_or(self.text.len(), |&e| e - 1);
        let mut units = 0u32;
        for (i, c) in self.text[start..end].char_indices() {
            if units >= p.character {
                return start + i;
            }
            units += c.len_utf16() as u32;
        }
        end
    }

    /// The byte range of the name (letters, digits, `_`) around an offset.
    pub fn word_at(&self, offset: usize) -> Option<(usize, usize)> {
        let is_word = |c: char| c.is_alphanumeric() || c == '_';
        let offset = self.offset(self.position(offset));
        let start = self.text[..offset].char_indices().rev().take_while(|(_, c)| is_word(*c)).last().map_or(offset, |(i, _)| i);
        let end = offset + self.text[offset..].char_indices().take_while(|(_, c)| is_word(*c)).last().map_or(0, |(i, c)| i + c.len_utf8());
        (start < end).then_some((start, end))
    }
}

/// How many times [`recover`] edits a text before it gives up.
const RECOVERY_TRIES: usize = 12;

/// A syntax tree for `text`, which an editor's buffer often is only nearly: where it does
/// not parse, the line to blame is blanked (its bytes become spaces, so every other offset
/// stays) or a closing brace is appended, and the text is parsed again, a bounded number of
/// times. `None`: no tree even so (features then answer nothing; diagnostics still come
/// from the text itself).
pub fn recover(file: FileId, text: &str) -> Option<(ast::File, String)> {
    let mut t = text.to_string();
    for _ in 0..RECOVERY_TRIES {
        let err = match crate::syntax::parser::parse_file(file, &t) {
            Ok(f) => return Some((f, t)),
            Err(d) => d,
        };
        let at = err.primary_span().map_or(t.len(), |s| s.start as usize).min(t.len());
        if t[at..].trim().is_empty() {
            t.push_str("\n}");
            continue;
        }
        let line = line_to_blame(&t, at);
        blank_line(&mut t, line);
    }
    None
}

/// The start of the line a syntax error at `at` is blamed on: its own, or, when the error is
/// at a closing bracket that starts its line, the last line before it with text (where the
/// half-typed statement is).
fn line_to_blame(t: &str, at: usize) -> usize {
    let start = t[..at].rfind('\n').map_or(0, |i| i + 1);
    let first = t[start..at].trim().is_empty() && t[at..].starts_with(['}', ')', ']']);
    if !first {
        return start;
    }
    let mut end = start.saturating_sub(1);
    loop {
        let s = t[..end].rfind('\n').map_or(0, |i| i + 1);
        if !t[s..end].trim().is_empty() || s == 0 {
            return s;
        }
        end = s - 1;
    }
}

/// Replaces every byte of the line starting at `start` with a space (the line ends stay).
fn blank_line(t: &mut String, start: usize) {
    let end = t[start..].find('\n').map_or(t.len(), |i| start + i);
    let blank = " ".repeat(end - start);
    t.replace_range(start..end, &blank);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_utf16_units() {
        // `é` is 2 bytes and 1 unit; `𝜃` is 4 bytes and 2 units.
        let s = "a\né𝜃x\n";
        let t = Text::new(s);
        let x = s.find('x').unwrap();
        assert_eq!(t.position(x), Position { line: 1, character: 3 });
        assert_eq!(t.offset(Position { line: 1, character: 3 }), x);
        assert_eq!(t.offset(Position { line: 1, character: 99 }), s.len() - 1, "past the line's end: its end");
        assert_eq!(t.offset(Position { line: 9, character: 0 }), s.len());
        // Inside a multi-byte character: back to its start.
        assert_eq!(t.position(s.find('𝜃').unwrap() + 1), Position { line: 1, character: 1 });
    }

    #[test]
    fn a_half_typed_line_is_blanked() {
        let text = "model M {\n  body b: rigid { mass = 1 kg }\n  joint j: revolute(ground, b) {\n    ax\n  }\n}\n";
        let (f, t) = recover(FileId(0), text).expect("recovered");
        assert_eq!(t.len(), text.len());
        assert!(!t.contains("ax\n"));
        assert_eq!(f.items.len(), 1);
        let text = "model M {\n  body b: rigid { mass = 1 kg }\n  param L = \n";
        assert!(recover(FileId(0), text).is_some());
    }
}
