//! Source files and spans.
//!
//! Every piece of text `mbdc` reads (a model file, an imported module, a bundled `std::`
//! module, a `--set` value typed on the command line) is registered in the [`SourceMap`]
//! and gets a [`FileId`]. A [`Span`] is a byte range in one file; it is `Copy` and carried
//! by every AST node so that any later stage can point back at the text.

use std::path::{Path, PathBuf};

/// Index of a file in the [`SourceMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(pub u32);

/// A byte range `start..end` in one source file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Span {
        Span { file, start: start as u32, end: end as u32 }
    }

    /// The smallest span covering both `self` and `other` (same file assumed).
    pub fn to(self, other: Span) -> Span {
        if self.file != other.file {
            return self;
        }
        Span { file: self.file, start: self.start.min(other.start), end: self.end.max(other.end) }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// Where a source file came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A file on disk (the path as given, and its canonical form when it exists).
    Disk(PathBuf),
    /// A module of the bundled standard library, e.g. `std::shapes`.
    Stdlib(String),
    /// Text that did not come from a file (a `--set` value, a test string).
    Virtual(String),
}

/// One registered source text.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// Name shown in diagnostics (a path, `std::shapes`, or `<--set>`).
    pub name: String,
    pub origin: Origin,
    pub text: String,
    /// Byte offset of the start of each line (line 0 starts at 0).
    line_starts: Vec<usize>,
}

impl SourceFile {
    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let line = match self.line_starts.binary_search(&offset) {
            Ok(l) => l,
            Err(l) => l - 1,
        };
        let start = self.line_starts[line];
        let col = self.text[start..offset.min(self.text.len())].chars().count();
        (line + 1, col + 1)
    }
}

/// The bundled standard library: module path → source text. It lives with the source map,
/// which registers these texts first in every compilation.
pub const STDLIB: &[(&str, &str)] = &[
    ("std::constants", include_str!("../stdlib/std/constants.mbd")),
    ("std::shapes", include_str!("../stdlib/std/shapes.mbd")),
    ("std::sections", include_str!("../stdlib/std/sections.mbd")),
    ("std::gear", include_str!("../stdlib/std/gear.mbd")),
    ("std::wheel", include_str!("../stdlib/std/wheel.mbd")),
    ("std::rotor", include_str!("../stdlib/std/rotor.mbd")),
    ("std::tire", include_str!("../stdlib/std/tire.mbd")),
    ("std::control", include_str!("../stdlib/std/control.mbd")),
    ("std::wind", include_str!("../stdlib/std/wind.mbd")),
    ("std::turbine", include_str!("../stdlib/std/turbine.mbd")),
];

/// All source texts of one compilation.
///
/// Invariant: the bundled standard library modules are registered first, module k of
/// [`STDLIB`] at `FileId(k)`, so their parsed syntax trees (whose spans name the
/// file) can be parsed once per process and shared by every compilation.
#[derive(Clone, Debug)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl Default for SourceMap {
    fn default() -> SourceMap {
        SourceMap::new()
    }
}

impl SourceMap {
    pub fn new() -> SourceMap {
        let mut map = SourceMap { files: Vec::new() };
        for (module, text) in STDLIB {
            map.add(*module, Origin::Stdlib(module.to_string()), *text);
        }
        map
    }

    /// Registers a text and returns its id.
    pub fn add(&mut self, name: impl Into<String>, origin: Origin, text: impl Into<String>) -> FileId {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        self.files.push(SourceFile { name: name.into(), origin, text, line_starts });
        FileId(self.files.len() as u32 - 1)
    }

    /// Finds a file that was already registered from this origin.
    pub fn find(&self, origin: &Origin) -> Option<FileId> {
        self.files.iter().position(|f| &f.origin == origin).map(|i| FileId(i as u32))
    }

    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn text(&self, id: FileId) -> &str {
        &self.files[id.0 as usize].text
    }

    /// The text a span covers.
    pub fn snippet(&self, span: Span) -> &str {
        let t = self.text(span.file);
        t.get(span.range()).unwrap_or("")
    }

    pub fn len(&self) -> usize {
        self.files.len()
    }

    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// The directory relative imports of a file are resolved against.
    pub fn base_dir(&self, id: FileId) -> Option<&Path> {
        match &self.get(id).origin {
            Origin::Disk(p) => p.parent(),
            _ => None,
        }
    }
}

/// Reads a whole file that `mbdc` takes as input (a model, a module, a CSV table), refusing
/// what is not a regular file (a device such as `/dev/zero`, a directory, a pipe that never
/// ends) and what is larger than the `source_bytes` limit, so a wrong path cannot exhaust
/// memory. The error text completes "cannot read `PATH`: …".
pub fn read_input_file(path: &Path) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind, Read};
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "a directory" } else { "not a regular file" };
        return Err(Error::new(ErrorKind::InvalidInput, format!("it is {what}")));
    }
    let limit = crate::limits::get().source_bytes;
    let too_large = || {
        Error::new(ErrorKind::InvalidData, format!("it is larger than the limit of {limit} bytes (raise it with `--limit source_bytes=N`)"))
    };
    if meta.len() > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        let mut sm = SourceMap::new();
        let f = sm.add("a", Origin::Virtual("a".into()), "ab\ncd\n");
        assert_eq!(sm.get(f).line_col(0), (1, 1));
        assert_eq!(sm.get(f).line_col(4), (2, 2));
        assert_eq!(sm.get(f).line_col(6), (3, 1));
    }
}
