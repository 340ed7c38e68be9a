//! A progress bar for long commands: on a terminal only, and only once the command has
//! run for two seconds (short commands print nothing extra).

use std::io::IsTerminal;
use std::time::Instant;

/// Counts finished items of `len`, drawn on standard error when it is a terminal.
pub struct Progress {
    bar: indicatif::ProgressBar,
    started: Instant,
    shown: bool,
}

impl Progress {
    /// A bar for `len` items, called `unit` ("episodes", "problems").
    pub fn new(len: u64, unit: &str) -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(Some(len), indicatif::ProgressDrawTarget::hidden());
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{bar:30}} {{pos}}/{{len}} {unit} {{elapsed}} (eta {{eta}})"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self { bar, started: Instant::now(), shown: false }
    }

    /// One more item done.
    pub fn inc(&mut self) {
        self.bar.inc(1);
        if !self.shown && std::io::stderr().is_terminal() && self.started.elapsed().as_secs_f64() > 2.0 {
            self.bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.shown = true;
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
