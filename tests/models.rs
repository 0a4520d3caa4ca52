//! Every bundled model and the standard library pass `mbdc check` without errors or warnings.

#[path = "common/mod.rs"]
mod common;

fn mbd_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            mbd_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "mbd") {
            out.push(p);
        }
    }
}

#[test]
fn bundled_models_check_clean() {
    let mut files = Vec::new();
    mbd_files(&common::root().join("models"), &mut files);
    mbd_files(&common::root().join("stdlib"), &mut files);
    assert!(files.len() >= 5);
    for f in files {
        let s = mbdc::driver::check_file(&f);
        assert!(s.diags.is_empty(), "{}:\n{}", f.display(), mbdc::diag::render::to_string(&s.sources, &s.diags.list));
    }
}

/// docs/diagnostics.md documents every code (what, why, example, fix).
#[test]
fn every_code_is_documented() {
    let doc = std::fs::read_to_string(common::root().join("docs/diagnostics.md")).expect("docs/diagnostics.md");
    for c in mbdc::Code::ALL {
        let heading = format!("## {} — {}", c.as_str(), c.title());
        assert!(doc.contains(&heading), "docs/diagnostics.md lacks `{heading}`");
    }
}

/// The analysis layer and the command line hold no `expect`, `unwrap` or panic on the state of
/// a compiled program: a missing piece of it is a diagnostic (E0799), not a crash.
#[test]
fn no_panics_on_compiled_program_state() {
    let mut files = vec![common::root().join("src/driver.rs"), common::root().join("src/main.rs")];
    for e in std::fs::read_dir(common::root().join("src/analysis")).unwrap().flatten() {
        // A module with files of its own (`analysis/sweep/`): its files.
        match std::fs::read_dir(e.path()) {
            Ok(dir) => files.extend(dir.flatten().map(|f| f.path())),
            Err(_) => files.push(e.path()),
        }
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        // Unit tests at the bottom of a file may unwrap.
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        for (i, line) in code.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for bad in [".expect(", ".unwrap()", "panic!(", "unreachable!("] {
                assert!(!code.contains(bad), "{}:{}: `{bad}` in {line}", f.display(), i + 1);
            }
        }
    }
}
