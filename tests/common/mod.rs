//! Helpers shared by the integration tests.
#![allow(dead_code)]

use mbdc::analysis::Compiled;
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
pub fn compile(path: &Path, sets: &[(&str, &str)]) -> Compiled {
    let sets: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    driver::compile(path, &sets, None).unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)))
}

/// Compiles a model given as text.
pub fn compile_text(text: &str) -> Compiled {
    driver::compile_text("test.mbd", text, &[]).unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)))
}

/// Runs the first analysis of a file in memory.
pub fn run(path: &Path, sets: &[(&str, &str)], backend: Backend) -> Trajectory {
    run_session(&compile(path, sets), backend)
}

pub fn run_session(s: &Compiled, backend: Backend) -> Trajectory {
    match mbdc::analysis::simulate(s, 0, backend) {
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

/// xorshift64*: a fixed, seeded sequence (no clock, no OS randomness).
pub struct Rng(pub u64);

impl Rng {
    /// The next number in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal sample (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (a, b) = (self.next().max(1e-300), self.next());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// Runs the `mbdc` binary with `args` from the repository root.
pub fn mbdc(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_mbdc")).args(args).current_dir(root()).output().expect("run mbdc")
}

/// A fresh scratch directory `mbdc-PREFIX-PID-NAME` under the system's temporary directory.
pub fn tmpdir(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The rows of a result table (header first) as cells: mbdc's CSV tables quote nothing.
pub fn rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path).unwrap().lines().map(|l| l.split(',').map(str::to_string).collect()).collect()
}

/// A table cell as a number.
pub fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: `{s}`"))
}

/// A sweep's envelope (`NAME_envelope.csv`: quantity, min, its case, max, its case) against
/// its table (`NAME.csv`, the case in the first column): each quantity's extremes are the
/// smallest and largest value of its column, with the case that has it.
pub fn assert_envelope_holds(table: &[Vec<String>], envelope: &[Vec<String>]) {
    let col = |name: &str| table[0].iter().position(|h| h.split(' ').next() == Some(name)).unwrap_or_else(|| panic!("{name}"));
    for e in &envelope[1..] {
        let c = col(e[0].split(' ').next().unwrap());
        let values: Vec<(f64, &str)> = table[1..].iter().map(|r| (num(&r[c]), r[0].as_str())).collect();
        let max = values.iter().cloned().fold((f64::MIN, ""), |a, b| if b.0 > a.0 { b } else { a });
        let min = values.iter().cloned().fold((f64::MAX, ""), |a, b| if b.0 < a.0 { b } else { a });
        assert_eq!((num(&e[3]), e[4].as_str()), max, "{e:?}");
        assert_eq!((num(&e[1]), e[2].as_str()), min, "{e:?}");
    }
}
