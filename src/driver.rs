//! Loading a file for the command line and the tests: text → compiled program
//! ([`Session`]), the check of a file, and the equation listing of `mbdc eqs`. The analyses
//! themselves are in [`crate::analysis`].

pub use crate::analysis::compiled::{build, Built, Compiled, Failed, Needs, Session};
pub use crate::analysis::{check, Checked, ModelReport};
use crate::diag::{Diagnostic, Diagnostics};
use crate::sema::analysis::SetOverride;
use crate::source::{FileId, Origin, SourceMap};
use std::path::{Path, PathBuf};

/// Reads and compiles a model file; `sets` are `--set NAME=VALUE` pairs.
pub fn load(path: &Path, sets: &[(String, String)]) -> Result<Session, Failed> {
    load_for(path, sets, None)
}

/// Like [`load`], with the `--set` values meant for one analysis only.
pub fn load_for(path: &Path, sets: &[(String, String)], analysis: Option<&str>) -> Result<Session, Failed> {
    let mut sources = SourceMap::new();
    let mut diags = Diagnostics::new();
    let text = match crate::sema::read_source(path) {
        Ok(t) => t,
        Err(d) => {
            diags.push(d);
            return Err(Failed { sources, diags, root: None });
        }
    };
    let canon = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    let root = sources.add(path.display().to_string(), Origin::Disk(canon), text);
    compile_into(sources, root, sets, analysis, diags)
}

/// Compiles a text (tests, `--set` experiments) as if it were the file `name`.
pub fn load_text(name: &str, text: &str, sets: &[(String, String)]) -> Result<Session, Failed> {
    let mut sources = SourceMap::new();
    let root = sources.add(name, Origin::Virtual(name.to_string()), text);
    compile_into(sources, root, sets, None, Diagnostics::new())
}

/// The sources of an editor's buffer: `text` as the file `path`, and `open` (other unsaved
/// buffers, by path) registered first so that a `use` of one reads it instead of its copy
/// on disk. `Err`: the text is not an `.mbd` text (E0104, E0105) or is over the `source_bytes`
/// limit (E0219), as [`load`] would say.
pub fn buffer_sources(path: &Path, text: &str, open: &[(PathBuf, String)]) -> (SourceMap, Result<FileId, Diagnostic>) {
    let mut sources = SourceMap::new();
    let canon = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    let root_canon = canon(path);
    for (p, t) in open {
        let c = canon(p);
        if c != root_canon {
            sources.add(p.display().to_string(), Origin::Disk(c), t.clone());
        }
    }
    let name = path.display().to_string();
    let limit = crate::limits::get().source_bytes;
    if text.len() as u64 > limit {
        let d = Diagnostic::error(crate::diag::Code::SizeLimit, format!("`{name}` is larger than the limit of {limit} bytes"))
            .hint("split the model into modules (`use \"./part.mbd\"`), or raise the limit with `--limit source_bytes=N`");
        return (sources, Err(d));
    }
    let root = crate::sema::text_from_bytes(text.as_bytes(), &name).map(|t| sources.add(name, Origin::Disk(root_canon), t));
    (sources, root)
}

/// Compiles an editor's buffer as `mbdc check` does up to elaboration (see
/// [`buffer_sources`]).
pub fn load_buffer(path: &Path, text: &str, open: &[(PathBuf, String)]) -> Result<Session, Failed> {
    let (sources, root) = buffer_sources(path, text, open);
    let mut diags = Diagnostics::new();
    match root {
        Ok(root) => compile_into(sources, root, &[], None, diags),
        Err(d) => {
            diags.push(d);
            Err(Failed { sources, diags, root: None })
        }
    }
}

fn compile_into(
    mut sources: SourceMap,
    root: FileId,
    sets: &[(String, String)],
    analysis: Option<&str>,
    mut diags: Diagnostics,
) -> Result<Session, Failed> {
    let overrides: Vec<SetOverride> = sets
        .iter()
        .map(|(name, value)| {
            let file = sources.add(format!("<--set {name}>"), Origin::Virtual(format!("--set {name}")), value.clone());
            SetOverride { name: name.clone(), file, analysis: analysis.map(str::to_string) }
        })
        .collect();
    let mut timings = crate::timings::Timings::default();
    let program = crate::sema::compile_timed(&mut sources, root, &overrides, &mut diags, &mut timings);
    diags.suppress_lints_after_errors();
    match program {
        Some(program) if !diags.has_errors() => Ok(Session { sources, diags, root, program, timings }),
        _ => Err(Failed { sources, diags, root: Some(root) }),
    }
}

/// Reads, compiles and checks a file as `mbdc check` does.
pub fn check_file(path: &Path) -> Checked {
    match load(path, &[]) {
        Ok(s) => check(s),
        Err(f) => f.into(),
    }
}

/// Compiles and checks a text as if it were the file `name`.
pub fn check_text(name: &str, text: &str) -> Checked {
    match load_text(name, text, &[]) {
        Ok(s) => check(s),
        Err(f) => f.into(),
    }
}

/// Reads, compiles and builds a file for its analyses.
pub fn compile(path: &Path, sets: &[(String, String)], analysis: Option<&str>) -> Result<Compiled, Failed> {
    Compiled::build(load_for(path, sets, analysis)?)
}

/// Compiles and builds a text as if it were the file `name`.
pub fn compile_text(name: &str, text: &str, sets: &[(String, String)]) -> Result<Compiled, Failed> {
    Compiled::build(load_text(name, text, sets)?)
}

/// The text `mbdc eqs` prints for a model: emitted Rust, or the equation dump.
pub fn equations_text(b: &Built, rust: bool) -> String {
    if rust {
        return b.tapes.emit(&b.model.name);
    }
    let mut roots = Vec::new();
    let nu = b.system.nu;
    for i in 0..nu {
        for j in 0..=i {
            roots.push((format!("M[{i},{j}]"), b.system.mass[crate::formulate::System::mass_index(i, j)]));
        }
    }
    for (i, f) in b.system.qdot.iter().enumerate() {
        roots.push((format!("qdot[{i}]"), *f));
    }
    for (i, f) in b.system.udot.iter().enumerate() {
        roots.push((format!("udot[{i}]"), *f));
    }
    let cons = &b.system.constraints;
    for (r, n) in cons.phi.iter().enumerate() {
        roots.push((format!("phi[{r}]"), *n));
    }
    for r in 0..cons.len() {
        for k in 0..nu {
            roots.push((format!("G[{r},{k}]"), cons.jac_u[r * nu + k]));
        }
    }
    for (r, n) in cons.gamma.iter().enumerate() {
        roots.push((format!("gamma[{r}]"), *n));
    }
    for (c, n) in b.system.columns.iter().zip(&b.system.outputs) {
        roots.push((format!("y[{}]", c.name), *n));
    }
    let mut s = format!("# model {}: {} coordinates, {} speeds, {} parameters\n", b.model.name, b.system.nq, nu, b.system.np);
    for (r, row) in cons.rows.iter().enumerate() {
        s.push_str(&format!("# phi{r} = {} ({}) [{}]; lambda[{r}] its multiplier\n", row.element, row.what, row.unit));
    }
    for (i, c) in b.model.coordinates.iter().enumerate() {
        s.push_str(&format!("# q{i} = {} [{}]\n", c.name, c.unit));
    }
    for (i, c) in b.model.speeds.iter().enumerate() {
        s.push_str(&format!("# u{i} = {} [{}]\n", c.name, c.unit));
    }
    for (i, p) in b.model.params.iter().enumerate() {
        s.push_str(&format!("# p{i} = {} [{}]\n", p.name, p.dim.si_unit()));
    }
    s.push_str(&crate::eqn::print::dump(&b.system.dag, &roots));
    s
}
