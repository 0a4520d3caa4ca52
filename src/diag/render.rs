//! Rendering diagnostics: human text through codespan-reporting, or one JSON object per line.

use super::{Diagnostic, Severity};
use crate::source::SourceMap;
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor};

fn to_codespan(d: &Diagnostic) -> cs::Diagnostic<usize> {
    let severity = match d.severity {
        Severity::Error => cs::Severity::Error,
        Severity::Warning => cs::Severity::Warning,
        Severity::Note => cs::Severity::Note,
    };
    let labels = d
        .labels
        .iter()
        .map(|l| {
            let style = if l.primary { cs::LabelStyle::Primary } else { cs::LabelStyle::Secondary };
            cs::Label::new(style, l.span.file.0 as usize, l.span.range()).with_message(&l.message)
        })
        .collect();
    let mut notes: Vec<String> = d.notes.iter().map(|n| format!("note: {n}")).collect();
    notes.extend(d.hints.iter().map(|h| format!("help: {h}")));
    cs::Diagnostic::new(severity).with_code(d.code.as_str()).with_message(&d.message).with_labels(labels).with_notes(notes)
}

fn files(sources: &SourceMap) -> SimpleFiles<&str, &str> {
    let mut files = SimpleFiles::new();
    for i in 0..sources.len() {
        let f = sources.get(crate::source::FileId(i as u32));
        files.add(f.name.as_str(), f.text.as_str());
    }
    files
}

/// Renders diagnostics as text, without colour (for files, tests and snapshots).
pub fn to_string(sources: &SourceMap, diags: &[Diagnostic]) -> String {
    let files = files(sources);
    let mut out = termcolor::NoColor::new(Vec::<u8>::new());
    let config = term::Config::default();
    for d in diags {
        // Rendering only fails when a span lies outside its file: that is a bug, but we still
        // print the message rather than lose it.
        if term::emit(&mut out, &config, &files, &to_codespan(d)).is_err() {
            let _ = std::io::Write::write_fmt(&mut out, format_args!("{}[{}]: {}\n", sev(d), d.code, d.message));
        }
    }
    String::from_utf8_lossy(&out.into_inner()).into_owned()
}

fn sev(d: &Diagnostic) -> &'static str {
    match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
        Severity::Note => "note",
    }
}

/// Prints diagnostics to stderr, coloured when stderr is a terminal.
pub fn emit_stderr(sources: &SourceMap, diags: &[Diagnostic]) {
    use std::io::IsTerminal;
    let choice = if std::io::stderr().is_terminal() { termcolor::ColorChoice::Auto } else { termcolor::ColorChoice::Never };
    let stream = termcolor::StandardStream::stderr(choice);
    let mut lock = stream.lock();
    let files = files(sources);
    let config = term::Config::default();
    for d in diags {
        if term::emit(&mut lock, &config, &files, &to_codespan(d)).is_err() {
            eprintln!("{}[{}]: {}", sev(d), d.code, d.message);
        }
    }
}

/// The JSON form of one diagnostic (`mbdc check --message-format json`).
#[derive(serde::Serialize)]
pub struct JsonDiagnostic<'a> {
    pub code: &'static str,
    pub severity: Severity,
    pub message: &'a str,
    /// File of the primary span (absent when the diagnostic has no span).
    pub file: Option<&'a str>,
    /// 1-based line and column of the primary span's start.
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub end_line: Option<usize>,
    pub end_column: Option<usize>,
    pub label: Option<&'a str>,
    pub notes: &'a [String],
    pub hints: &'a [String],
}

/// One JSON object per line, one line per diagnostic.
pub fn to_json_lines(sources: &SourceMap, diags: &[Diagnostic]) -> String {
    let mut s = String::new();
    for d in diags {
        let primary = d.labels.iter().find(|l| l.primary).or(d.labels.first());
        let (file, line, column, end_line, end_column, label) = match primary {
            Some(l) => {
                let f = sources.get(l.span.file);
                let (line, col) = f.line_col(l.span.start as usize);
                let (el, ec) = f.line_col(l.span.end as usize);
                (Some(f.name.as_str()), Some(line), Some(col), Some(el), Some(ec), Some(l.message.as_str()))
            }
            None => (None, None, None, None, None, None),
        };
        let j = JsonDiagnostic {
            code: d.code.as_str(),
            severity: d.severity,
            message: &d.message,
            file,
            line,
            column,
            end_line,
            end_column,
            label,
            notes: &d.notes,
            hints: &d.hints,
        };
        s.push_str(&serde_json::to_string(&j).unwrap_or_default());
        s.push('\n');
    }
    s
}
