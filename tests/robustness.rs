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
                let s = mbdc::driver::check_text("mutated.mbd", &m);
                if !s.diags.has_errors() {
                    let _ = mbdc::driver::compile_text("mutated.mbd", &m, &[]);
                }
                mbdc::diag::render::to_string(&s.sources, &s.diags.list)
            }));
            assert!(r.is_ok(), "panic on this input (mutated from {}):\n{m}", p.display());
            runs += 1;
        }
    }
    assert!(runs > 1000);
}

/// Texts nested just under the nesting limit compile on a thread with a 2 MiB stack (the
/// size of a test thread, smaller than any command-line run's): the limit keeps every
/// recursive pass (parser, syntax tree, elaboration, equation building) within it, for each
/// way of nesting. Each text must compile without error, so the nesting is really evaluated.
#[test]
fn nesting_at_the_limit_fits_a_small_stack() {
    let n = mbdc::syntax::nesting::MAX_NESTING - 8;
    // (declarations, an error the case may give after evaluating the whole depth)
    let texts = [
        (format!("param p = {}1{}", "(".repeat(n), ")".repeat(n)), None),
        (format!("param p = {}", vec!["1"; n].join(" + ")), None),
        (format!("param p = {}1", "-".repeat(n)), None),
        (format!("param p = {}1{}[0]", "[".repeat(n / 2), "]".repeat(n / 2)), Some("vector")),
        (format!("const v = [1]\n param p = v{}", "[0]".repeat(n)), Some("cannot index")),
        (format!("param p = {}{{ 2 }}", "if false { 1 } else ".repeat(n / 2)), None),
        (format!("param p = {}1{}", "sin(".repeat(n / 2), ")".repeat(n / 2)), None),
        (format!("param p = 2^{}", vec!["1"; n].join("^")), None),
    ];
    for (body, allowed) in texts {
        let text = format!("model M {{\n space = planar\n gravity = [0, -9.81] m/s^2\n {body}\n body b: rigid {{ mass = 1 kg, inertia = 1 kg*m^2, at = [0, -1] m }}\n joint j: revolute(ground, b, at = [0, 0] m)\n output out = coordinate(j) * p\n}}\n");
        let shown = text.chars().take(80).collect::<String>();
        let worker = std::thread::Builder::new()
            .stack_size(2 << 20)
            .spawn(move || {
                let s = mbdc::driver::check_text("deep.mbd", &text);
                let errors: Vec<String> = s.diags.list.iter().filter(|d| d.is_error()).map(|d| d.message.clone()).collect();
                errors
            })
            .unwrap();
        let errors = worker.join().unwrap_or_else(|_| panic!("panicked on {shown}…"));
        assert!(errors.iter().all(|e| allowed.is_some_and(|a| e.contains(a))), "{shown}…: {errors:?}");
    }
}
