//! Wall-clock time by stage, for `--timings`: where a command spends its time.

use std::time::Instant;

/// Seconds spent in each stage of a command. A stage a command does not run stays 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timings {
    /// Reading and parsing the file and the modules it uses \[s\].
    #[serde(rename = "parse_s")]
    pub parse: f64,
    /// Names, units and elaboration into the program \[s\].
    #[serde(rename = "check_s")]
    pub check: f64,
    /// Lowering, formulation and tape scheduling of the models \[s\].
    #[serde(rename = "build_s")]
    pub build: f64,
    /// Compiling, or loading from the cache, the compiled equations (`--backend cranelift` or `rustc`) \[s\].
    #[serde(rename = "compile_s")]
    pub compile: f64,
    /// The analysis itself: integration, equilibrium, linear models \[s\].
    #[serde(rename = "solve_s")]
    pub solve: f64,
    /// Writing the result files \[s\] (not in the JSON summary, which is one of them).
    #[serde(skip)]
    pub write: f64,
}

impl Timings {
    /// The file-level stages of `self` with the run-level stages of `run`.
    pub fn with_run(self, run: &Timings) -> Timings {
        Timings { compile: run.compile, solve: run.solve, write: run.write, ..self }
    }

    /// The breakdown as a line: `parse 0.4 ms, check 1.2 ms, …` (stages that took no time
    /// left out), with the total.
    pub fn line(&self) -> String {
        let stages = [
            ("parse", self.parse),
            ("check", self.check),
            ("build", self.build),
            ("compile", self.compile),
            ("solve", self.solve),
            ("write", self.write),
        ];
        let total: f64 = stages.iter().map(|s| s.1).sum();
        let shown: Vec<String> = stages.iter().filter(|s| s.1 > 0.0).map(|(n, t)| format!("{n} {}", ms(*t))).collect();
        format!("{} (total {})", shown.join(", "), ms(total))
    }
}

/// Seconds as milliseconds for a human.
fn ms(t: f64) -> String {
    format!("{:.3} ms", t * 1e3)
}

/// Seconds since `start`.
pub fn since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}
