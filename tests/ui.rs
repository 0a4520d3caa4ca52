//! Data-driven diagnostic tests.
//!
//! Every `tests/ui/<stage>/<case>.mbd` is checked like `mbdc check` does. Each line carrying
//! `//~ CODE` must receive a diagnostic with that code whose primary span starts on that line;
//! `//~? CODE` anywhere means "somewhere, possibly without a span in this file". Every error
//! reported must be annotated, so a case cannot pass by accident. Then the rendered text is an
//! insta snapshot (reviewed, never blindly accepted). Files starting with `_` are helpers
//! imported by cases.

use mbdc::diag::render;
use mbdc::driver;
use std::collections::BTreeMap;

#[test]
fn ui() {
    let failures = std::cell::RefCell::new(Vec::new());
    insta::glob!("ui/**/*.mbd", |path| {
        if path.file_name().unwrap().to_string_lossy().starts_with('_') {
            return;
        }
        let text = std::fs::read_to_string(path).unwrap();
        let mut expected: BTreeMap<(Option<usize>, String), usize> = BTreeMap::new();
        for (i, line) in text.lines().enumerate() {
            let Some(p) = line.find("//~") else { continue };
            let after = &line[p + 3..];
            let (anywhere, after) = match after.strip_prefix('?') {
                Some(a) => (true, a),
                None => (false, after),
            };
            for code in after.split_whitespace().filter(|w| w.len() == 5 && (w.starts_with('E') || w.starts_with('W'))) {
                *expected.entry((if anywhere { None } else { Some(i + 1) }, code.to_string())).or_default() += 1;
            }
        }
        assert!(!expected.is_empty(), "{}: no //~ annotation", path.display());
        let s = driver::check_file(path);
        let root = s.root;
        let mut unmatched = Vec::new();
        for d in &s.diags.list {
            let line = d.primary_span().filter(|sp| Some(sp.file) == root).map(|sp| s.sources.get(sp.file).line_col(sp.start as usize).0);
            let code = d.code.as_str().to_string();
            let key_line = (line, code.clone());
            let key_any = (None, code.clone());
            if let Some(n) = expected.get_mut(&key_line).filter(|n| **n > 0) {
                *n -= 1;
            } else if let Some(n) = expected.get_mut(&key_any).filter(|n| **n > 0) {
                *n -= 1;
            } else if d.is_error() {
                unmatched.push(format!("{code} at line {line:?}: {}", d.message));
            }
        }
        let missing: Vec<String> = expected.iter().filter(|(_, n)| **n > 0).map(|((l, c), _)| format!("{c} at line {l:?}")).collect();
        let rendered = render::to_string(&s.sources, &s.diags.list);
        if !(missing.is_empty() && unmatched.is_empty()) {
            failures.borrow_mut().push(format!(
                "{}:\nexpected but not reported: {missing:?}\nreported but not annotated: {unmatched:?}\n{rendered}",
                path.display()
            ));
            return;
        }
        // Paths in rendered output are relative to the repository so snapshots are stable.
        let root_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/");
        insta::assert_snapshot!(rendered.replace(root_dir, ""));
    });
    let f = failures.into_inner();
    assert!(f.is_empty(), "{} case(s) failed:\n\n{}", f.len(), f.join("\n\n"));
}
