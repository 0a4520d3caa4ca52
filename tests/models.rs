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
        let mut s = mbdc::driver::load(&f, &[]);
        if !s.diags.has_errors() {
            mbdc::driver::check(&mut s);
        }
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
