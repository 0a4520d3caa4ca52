//! Semantic analysis: from parsed files to the elaborated [`hir::Program`].
//!
//! Stages inside: [`load`] reads the root file and every module it `use`s (stdlib modules are
//! embedded in the binary; relative files are read from disk; cycles are E0204); the
//! elaborator then resolves names, evaluates constants and functions, expands `for`, checks
//! dimensions and builds each model and analysis. Errors are collected, not thrown: an element
//! that fails is left out and elaboration goes on, so one run reports many problems.

pub mod aero;
pub mod aerodynamics;
pub mod airframe_aero;
pub mod analysis;
pub mod bodies;
pub mod builtins;
mod collect;
pub mod components;
pub mod contacts;
pub mod eval;
pub mod expect;
pub mod expr;
pub mod flexible;
pub mod ground;
pub mod hir;
pub mod inputs;
pub mod joints;
pub mod measures;
pub mod mesh_errors;
pub mod mesh_lang;
pub mod model;
pub mod nastran;
pub mod probe;
pub mod regions;
mod rotor;
pub mod states;
pub mod structure;
pub mod symmetry;
pub mod units;
pub mod value;

use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::source::{FileId, Origin, SourceMap, Span};
use crate::syntax::ast;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

pub use crate::source::STDLIB;

/// The stdlib modules' syntax trees, each parsed once per process when a file first `use`s it
/// (they are part of the binary; a model that uses only `std::shapes` does not pay for
/// parsing the other modules). Module k is parsed as `FileId(k)`, where every [`SourceMap`]
/// registers it.
fn stdlib_ast(file: FileId) -> Option<Arc<ast::File>> {
    type Tree = OnceLock<Option<Arc<ast::File>>>;
    static TREES: [Tree; STDLIB.len()] = [const { OnceLock::new() }; STDLIB.len()];
    let k = file.0 as usize;
    let (_, text) = STDLIB.get(k)?;
    TREES[k].get_or_init(|| crate::syntax::parser::parse_file(file, text).ok().map(Arc::new)).clone()
}

/// A parsed module of the program.
#[derive(Debug)]
pub struct Module {
    pub file: FileId,
    /// `std::shapes`, or the path of a user file.
    pub name: String,
    /// Shared: stdlib trees are parsed once per process.
    pub ast: Arc<ast::File>,
    /// For each item index that is a `use`: the module it loaded (`None` when it failed).
    pub uses: HashMap<usize, usize>,
}

/// Reads a model file from disk, refusing what is not an `.mbd` text (E0104, E0105).
pub fn read_source(path: &Path) -> Result<String, Diagnostic> {
    let bytes = crate::source::read_input_file(path).map_err(|e| {
        Diagnostic::error(Code::FileNotFound, format!("cannot read `{}`: {e}", path.display()))
            .hint("check the path; relative paths are resolved from the current directory")
    })?;
    text_from_bytes(&bytes, &path.display().to_string())
}

/// Checks that bytes are an `.mbd` text.
pub fn text_from_bytes(bytes: &[u8], name: &str) -> Result<String, Diagnostic> {
    if bytes.contains(&0) {
        return Err(Diagnostic::error(Code::NotText, format!("`{name}` is binary data, not an .mbd model"))
            .hint("mbdc reads .mbd model files: plain UTF-8 text"));
    }
    let text = String::from_utf8(bytes.to_vec()).map_err(|e| {
        Diagnostic::error(Code::NotText, format!("`{name}` is not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()))
            .hint("save the model as UTF-8")
    })?;
    if crate::syntax::parser::looks_like_mbdyn(&text) {
        return Err(Diagnostic::error(Code::MbdynDeck, format!("`{name}` is an MBDyn input file, not an mbdc model"))
            .note("MBDyn decks also use the .mbd extension; they start with `begin: data;`")
            .hint("run it with MBDyn, or describe the mechanism in the mbdc language (see docs/tutorial.md)"));
    }
    Ok(text)
}

/// Loads the root file and, transitively, every module it uses.
pub fn load(sources: &mut SourceMap, root: FileId, diags: &mut Diagnostics) -> Vec<Module> {
    let mut modules = Vec::new();
    let mut stack = Vec::new();
    let name = sources.get(root).name.clone();
    load_file(sources, root, name, &mut modules, &mut stack, diags);
    modules
}

fn load_file(
    sources: &mut SourceMap,
    file: FileId,
    name: String,
    modules: &mut Vec<Module>,
    stack: &mut Vec<(FileId, Span)>,
    diags: &mut Diagnostics,
) -> Option<usize> {
    let cached = match &sources.get(file).origin {
        Origin::Stdlib(m) if STDLIB.get(file.0 as usize).is_some_and(|(n, _)| n == m) => stdlib_ast(file),
        _ => None,
    };
    let ast = match cached {
        Some(a) => a,
        None => match crate::syntax::parser::parse_file(file, sources.text(file)) {
            Ok(a) => Arc::new(a),
            Err(d) => {
                diags.push(d);
                return None;
            }
        },
    };
    let idx = modules.len();
    modules.push(Module { file, name, ast: Arc::new(ast::File { items: Vec::new(), span: ast.span }), uses: HashMap::new() });
    let mut uses = HashMap::new();
    for (i, item) in ast.items.iter().enumerate() {
        let ast::Item::Use(u) = item else { continue };
        if let Some(m) = load_use(sources, file, u, modules, stack, diags) {
            uses.insert(i, m);
        }
    }
    modules[idx].ast = ast;
    modules[idx].uses = uses;
    Some(idx)
}

fn load_use(
    sources: &mut SourceMap,
    from: FileId,
    u: &ast::UseDecl,
    modules: &mut Vec<Module>,
    stack: &mut Vec<(FileId, Span)>,
    diags: &mut Diagnostics,
) -> Option<usize> {
    let (origin, display, text_span) = match &u.target {
        ast::UseTarget::File { path, span } => {
            let base = sources.base_dir(from).map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
            let full: PathBuf = base.join(path).components().filter(|c| !matches!(c, std::path::Component::CurDir)).collect();
            let canon = full.canonicalize().unwrap_or(full.clone());
            // Shown relative to the importing file's name as the user gave it (as rustc does),
            // not as the absolute path it resolves to.
            let shown_base = Path::new(&sources.get(from).name).parent().map(Path::to_path_buf).unwrap_or_default();
            let shown: PathBuf = shown_base.join(path).components().filter(|c| !matches!(c, std::path::Component::CurDir)).collect();
            (Origin::Disk(canon), shown.display().to_string(), *span)
        }
        ast::UseTarget::Path { segments, tail } => stdlib_target(segments, tail, diags)?,
    };
    if let Some(pos) = stack.iter().position(|(f, _)| sources.get(*f).origin == origin) {
        let mut chain: Vec<String> = stack[pos..].iter().map(|(f, _)| sources.get(*f).name.clone()).collect();
        chain.push(sources.get(from).name.clone());
        let mut d = Diagnostic::error(Code::ImportCycle, format!("modules import each other: {} → {}", chain.join(" → "), chain[0]))
            .at(text_span, "this import closes the cycle");
        for (_, sp) in &stack[pos..] {
            d = d.also(*sp, "imported here");
        }
        diags.push(d.hint("move what both files need into a third file that imports neither"));
        return None;
    }
    let registered = sources.find(&origin);
    if let Some(existing) = registered {
        if let Some(m) = modules.iter().position(|m| m.file == existing) {
            return Some(m);
        }
        if matches!(origin, Origin::Stdlib(_) | Origin::Disk(_)) {
            // Registered with every source map (stdlib), or registered before the load (an
            // editor's unsaved copy of the file, see `driver::load_buffer`): not yet loaded
            // by this program.
            stack.push((from, text_span));
            let r = load_file(sources, existing, display, modules, stack, diags);
            stack.pop();
            return r;
        }
    }
    let text = match &origin {
        Origin::Stdlib(m) => STDLIB.iter().find(|(n, _)| n == m).map(|(_, t)| t.to_string())?,
        Origin::Disk(p) => match read_source(p) {
            Ok(t) => t,
            Err(mut d) => {
                d.labels.push(crate::diag::Label { span: text_span, message: "imported here".into(), primary: true });
                if d.code == Code::FileNotFound {
                    let reason = d.message.rsplit_once("`: ").map(|(_, r)| format!(": {r}")).unwrap_or_default();
                    d.message = format!("cannot read imported file `{display}`{reason}");
                    d.hints = if p.exists() {
                        vec!["`use \"…\"` imports a model file: a regular UTF-8 text file".into()]
                    } else {
                        vec!["relative imports are resolved from the directory of the importing file".into()]
                    };
                }
                diags.push(d);
                return None;
            }
        },
        Origin::Virtual(_) => return None,
    };
    let file = sources.add(display.clone(), origin, text);
    stack.push((from, text_span));
    let r = load_file(sources, file, display, modules, stack, diags);
    stack.pop();
    r
}

/// The bundled module that `use std::…` names: the longest prefix that is one, then at most an item.
fn stdlib_target(segments: &[ast::Ident], tail: &ast::UseTail, diags: &mut Diagnostics) -> Option<(Origin, String, Span)> {
    let names: Vec<&str> = segments.iter().map(|s| s.name.as_str()).collect();
    let span = segments[0].span.to(segments[segments.len() - 1].span);
    if names[0] != "std" {
        diags.push(
            Diagnostic::error(Code::UnknownModule, format!("unknown module `{}`", names.join("::")))
                .at(span, "not a module")
                .hint("bundled modules start with `std::`; import a file with `use \"./file.mbd\"`"),
        );
        return None;
    }
    // The longest prefix that names a stdlib module; the rest names an item.
    let found = (1..=names.len()).rev().find(|k| STDLIB.iter().any(|(m, _)| *m == names[..*k].join("::")));
    let Some(k) = found else {
        let wanted = names[..names.len().min(2)].join("::");
        let hint = crate::diag::did_you_mean(&wanted, STDLIB.iter().map(|(m, _)| *m))
            .map(|s| format!("did you mean `{s}`?"))
            .unwrap_or_else(|| format!("bundled modules: {}", STDLIB.iter().map(|(m, _)| *m).collect::<Vec<_>>().join(", ")));
        diags.push(Diagnostic::error(Code::UnknownModule, format!("unknown module `{wanted}`")).at(span, "no such module").hint(hint));
        return None;
    };
    if k + 1 < names.len() || (k < names.len() && !matches!(tail, ast::UseTail::None)) {
        diags.push(
            Diagnostic::error(Code::UnknownModule, format!("`{}` is not a module", names[..k + 1].join("::")))
                .at(span, "cannot import from an item"),
        );
        return None;
    }
    let m = names[..k].join("::");
    Some((Origin::Stdlib(m.clone()), m, span))
}

/// Parses, loads and elaborates one model file. Diagnostics go to `diags`; the program is
/// returned only when there are no errors.
pub fn compile(
    sources: &mut SourceMap,
    root: FileId,
    overrides: &[analysis::SetOverride],
    diags: &mut Diagnostics,
) -> Option<hir::Program> {
    compile_timed(sources, root, overrides, diags, &mut crate::timings::Timings::default())
}

/// [`compile`], with the time spent parsing and elaborating added to `times`.
pub fn compile_timed(
    sources: &mut SourceMap,
    root: FileId,
    overrides: &[analysis::SetOverride],
    diags: &mut Diagnostics,
    times: &mut crate::timings::Timings,
) -> Option<hir::Program> {
    let start = std::time::Instant::now();
    let modules = load(sources, root, diags);
    times.parse += crate::timings::since(start);
    if modules.is_empty() {
        return None;
    }
    let start = std::time::Instant::now();
    let program = elaborate(&modules, sources, overrides, diags);
    times.check += crate::timings::since(start);
    program
}

/// Elaborates loaded modules into the program (`None` with errors).
fn elaborate(
    modules: &[Module],
    sources: &mut SourceMap,
    overrides: &[analysis::SetOverride],
    diags: &mut Diagnostics,
) -> Option<hir::Program> {
    let mut el = eval::Elaborator::new(modules, sources);
    el.elaborate_all();
    el.apply_overrides(overrides);
    let read = std::mem::take(&mut el.new_sources);
    let (program, d) = el.finish();
    // The files read while elaborating (decks), under the ids their diagnostics use.
    for (name, origin, text) in read {
        sources.add(name, origin, text);
    }
    diags.extend(d);
    if diags.has_errors() {
        None
    } else {
        Some(program)
    }
}
