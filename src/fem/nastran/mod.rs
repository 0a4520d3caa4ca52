//! NASTRAN bulk-data import: a `.bdf`/`.dat` deck read into typed cards ([`BulkData`]) and
//! converted to a [`crate::fem::Mesh`] in SI units ([`convert::to_mesh`]).
//!
//! Stages, one module each:
//! - [`fields`]: the card images — small-field (8 columns), large-field (`*`, 16 columns),
//!   free-field (commas), continuations, comments, tabs, `INCLUDE`, `BEGIN BULK`/`ENDDATA`,
//!   NASTRAN's real formats (`1.5+3`, `1.5D3`, `.5`);
//! - [`cards`]: the typed cards by id, duplicate ids rejected;
//! - [`sections`]: PBARL cross-section properties;
//! - [`coords`]: coordinate systems (CORD2R/C/S with reference chains) to the basic system;
//! - [`convert`]: the mesh in the basic system (the body frame), with every quantity converted
//!   from the deck's consistent units by its dimension.
//!
//! Errors never panic: every problem is a [`NastranError`] with the file, line and byte range
//! of the card's first line, a message and a hint. The kinds ([`ErrorKind`]) are independent
//! of the compiler's diagnostic codes; the caller maps them.

pub mod cards;
pub mod convert;
pub mod coords;
pub mod fields;
pub mod sections;

pub use cards::BulkData;
pub use convert::{to_mesh, Units};

use std::ops::Range;
use std::path::{Path, PathBuf};

/// Where a card starts: file (index into [`BulkData::files`]), line (1-based) and the byte
/// range of that line in the file's text.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Loc {
    pub file: usize,
    pub line: usize,
    pub span: Range<usize>,
}

/// A file read for the deck (the main file first, then included files in reading order).
#[derive(Clone, Debug, PartialEq)]
pub struct SourceFile {
    pub path: PathBuf,
    /// The file's text (invalid UTF-8 replaced), which the spans index.
    pub text: String,
}

/// What went wrong, for the caller's diagnostic codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A line that is not a card image (bad name, stray continuation, unclosed INCLUDE).
    Syntax,
    /// A field that does not hold what the card needs (integer, real, component code).
    Field,
    /// An INCLUDE that cannot be read or includes itself.
    Include,
    /// Two cards with one id.
    Duplicate,
    /// A reference to a card that is not in the deck.
    MissingReference,
    /// A coordinate system that is degenerate or defined in terms of itself.
    Coordinates,
    /// A value out of its physical range (negative area, zero length …).
    Value,
    /// A feature of a supported card that the import does not handle (pin flags, offsets,
    /// enforced displacements …).
    Unsupported,
    /// Several SPC sets and none chosen, or the chosen one missing.
    SpcSet,
}

impl ErrorKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorKind::Syntax => "syntax",
            ErrorKind::Field => "field",
            ErrorKind::Include => "include",
            ErrorKind::Duplicate => "duplicate",
            ErrorKind::MissingReference => "missing-reference",
            ErrorKind::Coordinates => "coordinates",
            ErrorKind::Value => "value",
            ErrorKind::Unsupported => "unsupported",
            ErrorKind::SpcSet => "spc-set",
        }
    }
}

/// One problem in a deck, located at the first line of the card to blame.
#[derive(Clone, Debug, PartialEq)]
pub struct NastranError {
    pub file: usize,
    pub line: usize,
    pub span: Range<usize>,
    pub kind: ErrorKind,
    pub message: String,
    pub hint: String,
}

impl NastranError {
    pub fn at(loc: &Loc, kind: ErrorKind, message: impl Into<String>, hint: impl Into<String>) -> NastranError {
        NastranError { file: loc.file, line: loc.line, span: loc.span.clone(), kind, message: message.into(), hint: hint.into() }
    }
}

impl std::fmt::Display for NastranError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

/// Reads a deck from a file (and the files it includes, relative to the including file).
pub fn read(path: &Path) -> Result<BulkData, Vec<NastranError>> {
    let raw = fields::read_deck(path, None)?;
    cards::build(raw)
}

/// Reads a deck from text; `path` names it and is the base of its INCLUDEs.
pub fn parse(path: &Path, text: &str) -> Result<BulkData, Vec<NastranError>> {
    let raw = fields::read_deck(path, Some(text))?;
    cards::build(raw)
}
