//! A progress bar on stderr for long runs (indicatif): shown only when stderr is a terminal,
//! not with `--quiet`, and only once a run has taken more than a second, so that short runs
//! and piped or logged output stay clean.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Progress of a run in simulated time.
pub struct Progress {
    enabled: bool,
    t_end: f64,
    start: Instant,
    bar: Option<ProgressBar>,
    last: Instant,
}

impl Progress {
    /// `wanted`: the caller allows a bar (not `--quiet`); it appears only on a terminal.
    pub fn new(wanted: bool, t_end: f64, label: &str) -> Progress {
        let enabled = wanted && std::io::stderr().is_terminal();
        let _ = label;
        Progress { enabled, t_end, start: Instant::now(), bar: None, last: Instant::now() }
    }

    /// A bar that never shows.
    pub fn hidden() -> Progress {
        Progress::new(false, 1.0, "")
    }

    /// Reports simulated time `t` \[s\].
    pub fn update(&mut self, t: f64) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if now.duration_since(self.last) < Duration::from_millis(50) {
            return;
        }
        self.last = now;
        if self.bar.is_none() {
            if now.duration_since(self.start) < Duration::from_secs(1) {
                return;
            }
            let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:40} {msg} (eta {eta})")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            let frac = if self.t_end > 0.0 { (t / self.t_end).clamp(0.0, 1.0) } else { 1.0 };
            b.set_position((frac * 1000.0) as u64);
            b.set_message(format!("t = {t:.4} s of {} s", self.t_end));
        }
    }

    /// Removes the bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}
