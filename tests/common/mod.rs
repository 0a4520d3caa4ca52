//! Helpers shared by the integration tests.
#![allow(dead_code)]

use mbdc::backend::Backend;
use mbdc::driver;
use mbdc::solve::Trajectory;
use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A bundled model file.
pub fn model(rel: &str) -> PathBuf {
    root().join("models").join(rel)
}

/// Compiles a file; panics with the rendered diagnostics if it has errors.
pub fn compile(path: &Path, sets: &[(&str, &str)]) -> (driver::Session, Vec<Option<driver::Built>>) {
    let sets: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    let mut s = driver::load(path, &sets);
    let built = if s.diags.has_errors() { Vec::new() } else { driver::build_all(&mut s) };
    if s.diags.has_errors() {
        panic!("{}", mbdc::diag::render::to_string(&s.sources, &s.diags.list));
    }
    (s, built)
}

/// Compiles a model given as text.
pub fn compile_text(text: &str) -> (driver::Session, Vec<Option<driver::Built>>) {
    let mut s = driver::load_text("test.mbd", text, &[]);
    let built = if s.diags.has_errors() { Vec::new() } else { driver::build_all(&mut s) };
    if s.diags.has_errors() {
        panic!("{}", mbdc::diag::render::to_string(&s.sources, &s.diags.list));
    }
    (s, built)
}

/// Runs the first analysis of a file in memory.
pub fn run(path: &Path, sets: &[(&str, &str)], backend: Backend) -> Trajectory {
    let (s, built) = compile(path, sets);
    run_session(&s, &built, backend)
}

pub fn run_session(s: &driver::Session, built: &[Option<driver::Built>], backend: Backend) -> Trajectory {
    match driver::simulate(s, built, 0, backend) {
        Ok((tr, _)) => {
            if let Some(e) = &tr.error {
                panic!("run stopped: {}", mbdc::diag::render::to_string(&s.sources, std::slice::from_ref(e)));
            }
            tr
        }
        Err(d) => panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)),
    }
}

/// A column of a trajectory, by name.
pub fn col(tr: &Trajectory, name: &str) -> Vec<f64> {
    tr.column(name).unwrap_or_else(|| panic!("no column {name}; columns: {:?}", tr.columns))
}

/// Is rustc available for the compiled back end?
pub fn have_rustc() -> bool {
    std::process::Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success())
}
