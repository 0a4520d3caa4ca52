//! Diagnostics as you type: a buffer is compiled as `mbdc check` compiles a file up to
//! elaboration (parse, modules, names, units, elaboration), and every diagnostic is turned
//! into an LSP one — its code, severity, the range of its primary label in UTF-16 positions,
//! its message with notes and hints, and its other labels as related information.

use super::text::Text;
use crate::diag::{Diagnostic, Severity};
use crate::source::{FileId, Origin, SourceMap};
use lsp_types::{DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Range, Url};
use std::path::{Path, PathBuf};

/// The diagnostics of the buffer `text` of the file `path`, with `open` the other buffers.
pub fn check(uri: &Url, path: &Path, text: &str, open: &[(PathBuf, String)]) -> Vec<lsp_types::Diagnostic> {
    let (sources, root, diags) = match crate::driver::load_buffer(path, text, open) {
        Ok(s) => (s.sources, Some(s.root), s.diags),
        Err(f) => (f.sources, f.root, f.diags),
    };
    let mut out: Vec<lsp_types::Diagnostic> = diags.list.iter().map(|d| convert(d, &sources, root, uri)).collect();
    if diags.dropped_errors > 0 {
        out.push(lsp_types::Diagnostic {
            severity: Some(DiagnosticSeverity::ERROR),
            source: Some("mbdc".into()),
            message: format!("{} more errors not shown", diags.dropped_errors),
            ..Default::default()
        });
    }
    out
}

/// One diagnostic of the root file `root` (shown in the document `uri`). A diagnostic whose
/// place is in another file (an imported module) is shown at its label in this file (the
/// `use` that imports it) or at the start, naming that file.
fn convert(d: &Diagnostic, sources: &SourceMap, root: Option<FileId>, uri: &Url) -> lsp_types::Diagnostic {
    let primary = d.labels.iter().find(|l| l.primary).or(d.labels.first());
    let in_root = |f: FileId| Some(f) == root;
    let here = primary.filter(|l| in_root(l.span.file)).or_else(|| d.labels.iter().find(|l| in_root(l.span.file)));
    let range = match (here, root) {
        (Some(l), Some(r)) => Text::new(sources.text(r)).range(l.span.start as usize, l.span.end as usize),
        _ => Range::default(),
    };
    let mut message = d.message.clone();
    if let Some(p) = primary.filter(|l| !in_root(l.span.file)) {
        message = format!("in `{}`: {message}", sources.get(p.span.file).name);
    }
    for n in &d.notes {
        message.push_str(&format!("\nnote: {n}"));
    }
    for h in &d.hints {
        message.push_str(&format!("\nhelp: {h}"));
    }
    let related: Vec<DiagnosticRelatedInformation> = d
        .labels
        .iter()
        .filter(|l| Some(*l) != here || !in_root(l.span.file))
        .filter_map(|l| {
            let location = location(sources, l.span, root, uri)?;
            Some(DiagnosticRelatedInformation {
                location,
                message: if l.message.is_empty() { d.message.clone() } else { l.message.clone() },
            })
        })
        .collect();
    lsp_types::Diagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
            Severity::Note => DiagnosticSeverity::INFORMATION,
        }),
        code: Some(NumberOrString::String(d.code.as_str().into())),
        source: Some("mbdc".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Default::default()
    }
}

/// The location of a span: in the document itself, or in a file on disk (`None` for text
/// that is in no file: a bundled module, a `--set` value).
pub fn location(sources: &SourceMap, span: crate::source::Span, root: Option<FileId>, uri: &Url) -> Option<Location> {
    if span.file.0 as usize >= sources.len() {
        return None;
    }
    let f = sources.get(span.file);
    let uri = if Some(span.file) == root {
        uri.clone()
    } else {
        match &f.origin {
            Origin::Disk(p) => Url::from_file_path(p).ok()?,
            _ => return None,
        }
    };
    Some(Location { uri, range: Text::new(&f.text).range(span.start as usize, span.end as usize) })
}
