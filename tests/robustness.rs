//! No input makes mbdc panic: seeded random edits of every bundled model and diagnostic case
//! (characters deleted, duplicated, swapped, replaced by punctuation) go through the whole
//! front end, lowering, validation and equation building. Each must end in diagnostics or a
//! built model, never a panic.

#[path = "common/mod.rs"]
mod common;

use std::panic::{catch_unwind, AssertUnwindSafe};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "mbd") {
            out.push(p);
        }
    }
}

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut c: Vec<char> = text.chars().collect();
    const PUNCT: &[char] = &['{', '}', '(', ')', '[', ']', '=', ',', '.', '@', '*', '/', '^', '-', '0', '"', 'm', ' ', '\n', ':'];
    for _ in 0..1 + rng.below(6) {
        if c.is_empty() {
            break;
        }
        let i = rng.below(c.len());
        match rng.below(4) {
            0 => {
                c.remove(i);
            }
            1 => {
                let ch = c[i];
                c.insert(i, ch);
            }
            2 => {
                let j = rng.below(c.len());
                c.swap(i, j);
            }
            _ => c[i] = PUNCT[rng.below(PUNCT.len())],
        }
    }
    c.into_iter().collect()
}

#[test]
fn mutated_models_never_panic() {
    let mut paths = Vec::new();
    files(&common::root().join("models"), &mut paths);
    files(&common::root().join("tests/ui"), &mut paths);
    files(&common::root().join("docs/diagnostics/examples"), &mut paths);
    let mut rng = Rng(0x5DEECE66D);
    let mut runs = 0;
    for p in &paths {
        let text = std::fs::read_to_string(p).unwrap();
        for _ in 0..60 {
            let m = mutate(&mut rng, &text);
            let r = catch_unwind(AssertUnwindSafe(|| {
                let mut s = mbdc::driver::load_text("mutated.mbd", &m, &[]);
                if !s.diags.has_errors() {
                    mbdc::driver::check(&mut s);
                    let _ = mbdc::driver::build_all(&mut s);
                }
                mbdc::diag::render::to_string(&s.sources, &s.diags.list)
            }));
            assert!(r.is_ok(), "panic on this input (mutated from {}):\n{m}", p.display());
            runs += 1;
        }
    }
    assert!(runs > 1000);
}
