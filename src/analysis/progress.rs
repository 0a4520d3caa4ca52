//! Progress of the analyses that take seconds — a Campbell diagram's linear models, a Floquet
//! analysis' orbit and monodromy matrix, the compile of the equations by Cranelift or rustc:
//! a bar (or, for a step of unknown length, a spinner with the time elapsed) on stderr.
//!
//! Shown only when the run allows it (`RunOptions::progress`: not with `--quiet` or
//! `--message-format json`) and stderr is a terminal, so piped and logged output and the
//! JSON messages stay clean; the bar is removed when the work is done. (The integrators'
//! bar in simulated time is `solve::progress`.)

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
        }
    }
}
