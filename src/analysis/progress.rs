//! Progress of the analyses that take seconds — a Campbell diagram's linear models, a Floquet
//! analysis' passes over the period (the shooting iterations, each integrating the period and
//! forming the monodromy matrix step by step), the build of a model's equations (the command
//! line's), the compile of the equations by Cranelift or rustc: a bar (or, for a step of unknown length, a spinner with the time elapsed) on stderr.
//!
//! Shown only when the run allows it (`RunOptions::progress`: not with `--quiet` or
//! `--message-format json`) and stderr is a terminal, so piped and logged output and the
//! JSON messages stay clean; the bar is removed when the work is done. (The integrators'
//! bar in simulated time is `solve::progress`.)

use crate::solve::floquet::{Phase, Stage};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// A bar over a known number of steps, or a spinner for one step of unknown length.
pub struct Steps {
    bar: Option<ProgressBar>,
}

impl Steps {
    /// A bar over `n` steps labelled `label` (a spinner when `n` is 0), drawn only when
    /// `wanted` and stderr is a terminal.
    pub fn new(wanted: bool, n: usize, label: &str) -> Steps {
        if !(wanted && std::io::stderr().is_terminal()) {
            return Steps { bar: None };
        }
        let bar = if n == 0 {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("{spinner} {prefix} ({elapsed})") {
                bar.set_style(style);
            }
            bar
        } else {
            let bar = ProgressBar::with_draw_target(Some(n as u64), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("{spinner} {prefix}: [{bar:30}] {pos}/{len} ({elapsed}, ETA {eta})") {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        };
        bar.set_prefix(label.to_string());
        // The spinner turns while a long step (one linear model, the shooting) runs.
        bar.enable_steady_tick(Duration::from_millis(120));
        Steps { bar: Some(bar) }
    }

    /// A spinner for one step of unknown length.
    pub fn spinner(wanted: bool, label: &str) -> Steps {
        Steps::new(wanted, 0, label)
    }

    /// Whether anything is drawn.
    #[cfg(test)]
    pub fn is_visible(&self) -> bool {
        self.bar.is_some()
    }

    /// One step done.
    pub fn step(&mut self) {
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    /// Removes the bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

/// The bar of a Floquet run: a pass over the period per shooting iteration, each counted in
/// azimuth steps (the integration passing them, then the monodromy matrix advanced over
/// them), its ETA that of the pass; then the linear models at the azimuth steps.
pub struct FloquetBar {
    bar: Option<ProgressBar>,
    /// The pass and phase shown, to restart the ETA when a new one begins.
    shown: Option<(Option<usize>, Option<Phase>)>,
}

impl FloquetBar {
    /// A bar for Floquet analysis `name`, drawn only when `wanted` and stderr is a terminal.
    pub fn new(wanted: bool, name: &str) -> FloquetBar {
        if !(wanted && std::io::stderr().is_terminal()) {
            return FloquetBar { bar: None, shown: None };
        }
        let bar = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {prefix}: {msg} [{bar:30}] {pos}/{len} steps ({elapsed}, ETA {eta})") {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(name.to_string());
        bar.enable_steady_tick(Duration::from_millis(120));
        FloquetBar { bar: Some(bar), shown: None }
    }

    /// Whether anything is drawn.
    #[cfg(test)]
    pub fn is_visible(&self) -> bool {
        self.bar.is_some()
    }

    /// Shows where the run is.
    pub fn show(&mut self, stage: Stage) {
        let Some(b) = &self.bar else { return };
        let place = floquet_place(&stage);
        let key = match stage {
            Stage::Pass { pass, phase, .. } => (Some(pass), Some(phase)),
            Stage::Azimuth { .. } => (None, None),
        };
        if self.shown != Some(key) {
            // A new pass or phase: its own length, position and rate.
            self.shown = Some(key);
            b.set_length(place.len);
            b.set_position(place.pos);
            b.reset_eta();
            b.set_message(place.label);
        } else {
            b.set_position(place.pos);
        }
    }

    /// Removes the bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

impl Drop for FloquetBar {
    fn drop(&mut self) {
        self.finish();
    }
}

/// What the Floquet bar shows for a stage: its label, position and length.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    pub label: String,
    pub pos: u64,
    pub len: u64,
}

impl Place {
    /// How far through its pass (or the azimuth steps) the run is, in [0, 1].
    #[cfg(test)]
    pub fn fraction(&self) -> f64 {
        if self.len == 0 {
            1.0
        } else {
            self.pos as f64 / self.len as f64
        }
    }
}

/// The bar's place for `stage`: a pass is 2N steps (N of the integration, then N of the
/// monodromy matrix), the azimuth steps N.
pub fn floquet_place(stage: &Stage) -> Place {
    match *stage {
        Stage::Pass { pass, phase, step, steps, residual } => {
            let (what, pos) = match phase {
                Phase::Orbit => ("integrating the period", step),
                Phase::Monodromy => ("monodromy matrix", steps + step),
            };
            let after = residual.map(|r| format!(", |x(T) − x(0)| = {r:.2e} before")).unwrap_or_default();
            Place { label: format!("shooting pass {}{after}: {what}", pass + 1), pos: pos as u64, len: 2 * steps as u64 }
        }
        Stage::Azimuth { step, steps } => {
            Place { label: "orbit found: linear models at the azimuth steps".to_string(), pos: step as u64, len: steps as u64 }
        }
    }
}

impl Drop for Steps {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Not wanted (`--quiet`, JSON messages): nothing is drawn, whatever stderr is.
    #[test]
    fn unwanted_progress_is_hidden() {
        let mut s = Steps::new(false, 3, "campbell");
        assert!(!s.is_visible());
        s.step();
        s.finish();
        assert!(!Steps::spinner(false, "floquet").is_visible());
    }

    /// Wanted, but stderr is not a terminal (a test's stderr is captured or piped): hidden.
    #[test]
    fn progress_off_a_terminal_is_hidden() {
        if !std::io::stderr().is_terminal() {
            assert!(!Steps::new(true, 3, "campbell").is_visible());
            assert!(!FloquetBar::new(true, "floquet").is_visible());
        }
        let mut hidden = FloquetBar::new(false, "floquet");
        assert!(!hidden.is_visible());
        hidden.show(Stage::Azimuth { step: 1, steps: 2 });
    }

    /// The stages of a run of two passes over a period of 4 steps, in the order
    /// `solve::floquet` tells them: within each pass, and over the azimuth steps, the bar's
    /// fraction rises from 0 to 1 without going back, and the label names the pass.
    #[test]
    fn floquet_bar_rises_through_each_pass() {
        let n = 4;
        let mut stages = Vec::new();
        for (pass, residual) in [(0, None), (1, Some(3.5e-4))] {
            stages.extend((0..=n).map(|step| Stage::Pass { pass, phase: Phase::Orbit, step, steps: n, residual }));
            stages.extend((1..=n).map(|step| Stage::Pass { pass, phase: Phase::Monodromy, step, steps: n, residual }));
        }
        stages.extend((0..=n).map(|step| Stage::Azimuth { step, steps: n }));
        let places: Vec<Place> = stages.iter().map(floquet_place).collect();
        // Three runs of rising fractions: pass 1, pass 2, the azimuth steps.
        let mut runs: Vec<Vec<f64>> = Vec::new();
        for (k, p) in places.iter().enumerate() {
            let f = p.fraction();
            match runs.last_mut() {
                Some(run) if k > 0 && f >= *run.last().unwrap_or(&0.0) && places[k - 1].len == p.len && f > 0.0 => run.push(f),
                _ => runs.push(vec![f]),
            }
        }
        assert_eq!(runs.len(), 3, "{places:?}");
        for run in &runs {
            assert_eq!(run.first(), Some(&0.0));
            assert_eq!(run.last(), Some(&1.0));
            assert!(run.windows(2).all(|w| w[1] > w[0]), "{run:?}");
        }
        assert_eq!(places[0].label, "shooting pass 1: integrating the period");
        assert_eq!(places[n + 1].label, "shooting pass 1: monodromy matrix");
        assert_eq!(places[2 * n + 1].label, "shooting pass 2, |x(T) − x(0)| = 3.50e-4 before: integrating the period");
        assert_eq!(places[2 * n + 1].len, 2 * n as u64);
    }
}
