//! `mesh = nastran("deck.bdf", length = …, mass = …, time = …, spc = N)`: a flexible body's
//! mesh from a NASTRAN bulk-data deck. The deck's files join the source map, so a problem in
//! a card is shown at its line with the deck's text, like a problem in the model.

use super::eval::{Elaborator, Reported, R};
use crate::diag::{Code, Diagnostic};
use crate::fem::nastran::{self, BulkData, ErrorKind, NastranError, SourceFile, Units};
use crate::fem::Mesh;
use crate::source::{FileId, Origin, Span};
use std::path::Path;

/// Reads a deck, with the files read (for the diagnostics) also when it fails: the files of
/// a deck read whole, or only the main file's text when reading stopped.
pub fn read_with_files(path: &Path) -> (Vec<SourceFile>, Result<BulkData, Vec<NastranError>>) {
    match nastran::read(path) {
        Ok(b) => (b.files.clone(), Ok(b)),
        Err(e) => {
            let text = std::fs::read(path).map(|b| String::from_utf8_lossy(&b).into_owned());
            let files = text.map(|text| vec![SourceFile { path: path.to_path_buf(), text }]).unwrap_or_default();
            (files, Err(e))
        }
    }
}

/// The diagnostic code of an import problem.
pub fn code(kind: ErrorKind) -> Code {
    match kind {
        ErrorKind::Syntax | ErrorKind::Field | ErrorKind::Include | ErrorKind::Duplicate => Code::BulkDataSyntax,
        ErrorKind::MissingReference | ErrorKind::SpcSet => Code::BulkDataReference,
        ErrorKind::Coordinates | ErrorKind::Value | ErrorKind::Unsupported => Code::BulkDataValue,
    }
}

/// Registers the deck's files in a source map (once per file) and returns their ids.
pub fn register(sources: &mut crate::source::SourceMap, files: &[SourceFile]) -> Vec<FileId> {
    files
        .iter()
        .map(|f| {
            let origin = Origin::Disk(f.path.clone());
            sources.find(&origin).unwrap_or_else(|| sources.add(f.path.display().to_string(), origin, f.text.clone()))
        })
        .collect()
}

impl Elaborator<'_> {
    fn register_deck(&mut self, files: &[SourceFile]) -> Vec<FileId> {
        files.iter().map(|f| self.register_source(f.path.display().to_string(), Origin::Disk(f.path.clone()), f.text.clone())).collect()
    }
}

/// The diagnostic of an import problem, at its card (`ids`: the deck's files in the source
/// map), with the model's `nastran(…)` call as the second label (`None`: the deck was given
/// on the command line; a problem of the whole deck is then shown at its first line).
pub fn diagnostic(e: &NastranError, ids: &[FileId], call: Option<Span>) -> Diagnostic {
    let d = Diagnostic::error(code(e.kind), e.message.clone());
    // Line 0: about the deck as a whole (its units, a chosen SPC set that is not there).
    let card = ids.get(e.file).filter(|_| e.line > 0).map(|&f| Span::new(f, e.span.start, e.span.end));
    let d = match (card, call) {
        (Some(c), Some(call)) => d.at(c, "this card").also(call, "imported here"),
        (Some(c), None) => d.at(c, "this card"),
        (None, Some(call)) => d.at(call, "in this deck"),
        (None, None) => match ids.first() {
            Some(&f) => d.at(Span::new(f, 0, 0), "in this deck"),
            None => d,
        },
    };
    if e.hint.is_empty() {
        d
    } else {
        d.hint(e.hint.clone())
    }
}

/// The first shell element whose matrices cannot be formed, as a diagnostic (without its
/// place): named by its nodes' GRID ids.
pub fn shell_check(mesh: &Mesh) -> Result<(), Diagnostic> {
    let bad = mesh.shell_errors();
    let Some((i, e)) = bad.first() else { return Ok(()) };
    let nodes: Vec<String> = mesh.shells[*i].nodes.iter().map(|&n| mesh.node_number(n).to_string()).collect();
    let more = if bad.len() > 1 { format!(" ({} more such elements)", bad.len() - 1) } else { String::new() };
    Err(Diagnostic::error(Code::BulkDataValue, format!("the shell element on GRIDs {}: {e}{more}", nodes.join(", ")))
        .hint("number a quadrilateral's nodes around it, keep it convex and nearly flat, and its thickness and material positive"))
}

/// The warning listing the cards the import leaves out, with their counts.
pub fn unsupported_warning(unsupported: &std::collections::BTreeMap<String, usize>, call: Span) -> Option<Diagnostic> {
    if unsupported.is_empty() {
        return None;
    }
    let list: Vec<String> = unsupported.iter().map(|(c, n)| format!("{c} ×{n}")).collect();
    Some(
        Diagnostic::warning(Code::UnsupportedCards, format!("cards not imported: {}", list.join(", ")))
            .at(call, "this deck")
            .hint("these cards add nothing to the mesh; remove them, or model what they describe in the .mbd file"),
    )
}

impl Elaborator<'_> {
    /// The mesh of a `nastran(…)` record (fields `file` (resolved path), `length`, `mass`,
    /// `time` (SI values of the deck's units) and optionally `spc`).
    pub(super) fn nastran_mesh(&mut self, file: &str, units: Units, spc: Option<u32>, span: Span) -> R<Mesh> {
        let (files, bulk) = read_with_files(Path::new(file));
        let ids = self.register_deck(&files);
        let bulk = match bulk {
            Ok(b) => b,
            Err(errors) => return Err(self.deck_errors(&errors, &ids, span)),
        };
        if let Some(w) = unsupported_warning(&bulk.unsupported, span) {
            self.diagnose(w);
        }
        let mesh = match nastran::to_mesh(&bulk, &units, spc) {
            Ok(m) => m,
            Err(errors) => return Err(self.deck_errors(&errors, &ids, span)),
        };
        if let Err(d) = shell_check(&mesh) {
            return Err(self.error(d.at(span, "in this deck")));
        }
        let n = mesh.elements.len() + mesh.rods.len() + mesh.shells.len() + mesh.springs.len();
        let limit = self.limits.mesh_elements;
        if n as u64 > limit {
            return Err(self.over_limit(
                "mesh_elements",
                limit,
                format!("the deck has {n} elements, more than the limit of {limit}"),
                span,
                "too many elements",
            ));
        }
        Ok(mesh)
    }

    fn deck_errors(&mut self, errors: &[NastranError], ids: &[FileId], span: Span) -> Reported {
        for e in errors {
            self.error(diagnostic(e, ids, Some(span)));
        }
        Reported
    }
}
