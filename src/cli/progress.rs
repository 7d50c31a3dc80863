//! Progress on stderr: a bar when stderr is a terminal and `--quiet` was not
//! given; nothing otherwise (a log or a pipe gets no control characters).

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress report that may be silent.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar of `len` steps labelled `what`, drawn only when `shown`.
    pub fn new(shown: bool, len: u64, what: &str) -> Progress {
        let bar = if shown && std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{msg:>10} [{bar:30}] {pos}/{len} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            bar
        } else {
            ProgressBar::hidden()
        };
        bar.set_message(what.to_string());
        Progress { bar }
    }

    /// Moves to step `pos` of the bar.
    pub fn set(&self, pos: usize) {
        self.bar.set_position(pos as u64);
    }

    /// Advances the bar by one step (from any thread).
    pub fn step(&self) {
        self.bar.inc(1);
    }

    /// Relabels the bar and starts it over with `len` steps.
    pub fn restart(&self, len: u64, what: &str) {
        self.bar.set_length(len);
        self.bar.set_position(0);
        self.bar.set_message(what.to_string());
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
