//! `mbdc view`: a `simulate` analysis run with the body poses recorded, drawn as a
//! self-contained HTML page that animates the model (docs/viewer.md).
//!
//! The stages: the model is built with the viewer's columns appended to its outputs
//! ([`columns`]: poses from the tree's kinematics, modal coordinates, runway travel) and
//! simulated as `mbdc sim` would; the recorded rows and the model's geometry become plain
//! numbers ([`data::ViewData`]); the page ([`page`]) embeds them as JSON beside the viewer's
//! script and the bundled three.js, so it opens offline.

pub mod columns;
pub mod data;
pub mod page;

use crate::analysis::{cannot_write, compiled, Compiled, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::sema::hir::AnalysisKind;
use std::path::PathBuf;

/// A written page.
pub struct ViewOutcome {
    pub analysis: String,
    pub page: PathBuf,
    /// Frames in the page, and samples the run recorded.
    pub frames: usize,
    pub recorded: usize,
    /// Why the run stopped early (the page shows its samples up to there).
    pub error: Option<Diagnostic>,
    pub warnings: Vec<Diagnostic>,
}

impl ViewOutcome {
    /// The line `mbdc view` prints.
    pub fn summary(&self) -> String {
        let sub =
            if self.frames < self.recorded { format!(" (subsampled from {} recorded samples)", self.recorded) } else { String::new() };
        let partial = if self.error.is_some() { ", stopped early" } else { "" };
        format!("{}: 3-D view of {} frames{sub}{partial} -> {}", self.analysis, self.frames, self.page.display())
    }
}

/// The page's file name for analysis `name`.
pub fn page_name(name: &str) -> String {
    format!("{name}_view.html")
}

/// E0504 (without a hint, which depends on the command) when analysis `analysis` has no
/// motion to view: it is not a `simulate` analysis.
pub fn not_viewable(c: &Compiled, analysis: usize) -> Option<Diagnostic> {
    let a = &c.program.analyses[analysis];
    if matches!(a.kind, AnalysisKind::Simulate(_)) {
        return None;
    }
    let kind = crate::analysis::registry::of(&a.kind).keyword();
    Some(
        Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a simulation: there is no motion to view", a.name))
            .at(a.span, format!("a `{kind}` analysis")),
    )
}

/// Runs simulation `analysis` of `c` with the poses recorded and writes `DIR/NAME_view.html`.
/// `Err`: the analysis is not a simulation, the run could not start or the page could not
/// be written; a run that stopped early writes its page and returns its error in the outcome.
pub fn run(c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<ViewOutcome, Diagnostics> {
    let a = &c.program.analyses[analysis];
    if let Some(d) = not_viewable(c, analysis) {
        let mut ds = Diagnostics::new();
        ds.push(d.hint("view a `simulate` analysis: `mbdc view FILE --analysis NAME`"));
        return Err(ds);
    }
    let name = page_name(&a.name);
    crate::post::files::preflight(&opts.output, std::slice::from_ref(&name)).map_err(|e| cannot_write(a, &opts.output, e))?;
    let (b, tr, p) = crate::analysis::simulate::simulate_extra_columns(c, analysis, opts.backend, opts.progress, |program, i, needs| {
        let b = compiled::build_with_columns(program, i, needs, columns::pose_columns)?;
        // The viewer's columns are the last ones.
        let first = b.system.columns.len() - columns::offsets(&b.model).width;
        Ok((b, first))
    })?;
    if tr.times.is_empty() {
        let mut d = Diagnostics::new();
        d.push(tr.error.clone().unwrap_or_else(|| Diagnostic::error(Code::InternalError, "the run recorded no sample".to_string())));
        return Err(d);
    }
    let view = data::extract(&b, &c.program.models[a.model], &c.program.dag, &tr, &p, &a.name).map_err(|e| {
        let mut d = Diagnostics::new();
        d.push(
            Diagnostic::error(Code::InternalError, format!("the 3-D view of `{}` cannot be made: {e}", a.name)).at(a.span, "this analysis"),
        );
        d
    })?;
    let html = page::html(&view).map_err(|e| cannot_write(a, &opts.output, e))?;
    let mut batch = crate::post::files::Batch::new(&opts.output).map_err(|e| cannot_write(a, &opts.output, e))?;
    let path = batch.write(&opts.output.join(&name), html.as_bytes()).map_err(|e| cannot_write(a, &opts.output, e))?;
    batch.commit().map_err(|e| cannot_write(a, &opts.output, e))?;
    Ok(ViewOutcome {
        analysis: a.name.clone(),
        page: path,
        frames: view.times.len(),
        recorded: view.recorded,
        error: tr.error.clone(),
        warnings: tr.warnings.clone(),
    })
}
