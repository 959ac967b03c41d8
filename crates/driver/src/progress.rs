//! Progress of a run on stderr: an indicatif bar on a terminal (simulated time, steps per
//! second, disc count, time left), plain lines every few seconds otherwise, nothing with
//! `--quiet`.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How often plain progress lines are printed when stderr is not a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(5);

enum Mode {
    Quiet,
    Bar(ProgressBar),
    Lines { last: Instant },
}

/// Reports a run's progress.
pub struct Progress {
    mode: Mode,
    start: Instant,
    steps: u64,
    end_time: f64,
}

impl Progress {
    /// A reporter for a run of `steps` steps to `end_time` (s).
    pub fn new(steps: u64, end_time: f64, quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "{bar:30.cyan/blue} {percent:>3}% {msg} | {per_sec} | {eta} left",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            Mode::Bar(bar)
        } else {
            Mode::Lines {
                last: Instant::now(),
            }
        };
        Self {
            mode,
            start: Instant::now(),
            steps,
            end_time,
        }
    }

    /// Reports that `step` steps are done at simulated time `time` (s) with `discs` discs.
    pub fn update(&mut self, step: u64, time: f64, discs: usize) {
        match &mut self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => {
                bar.set_position(step);
                bar.set_message(format!(
                    "t = {time:.4} / {:.4} s, {discs} discs",
                    self.end_time
                ));
            }
            Mode::Lines { last } => {
                if last.elapsed() >= LINE_INTERVAL {
                    *last = Instant::now();
                    eprintln!("{}", self.line(step, time, discs));
                }
            }
        }
    }

    fn line(&self, step: u64, time: f64, discs: usize) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        let rate = if elapsed > 0.0 {
            step as f64 / elapsed
        } else {
            0.0
        };
        let left = if rate > 0.0 {
            (self.steps.saturating_sub(step)) as f64 / rate
        } else {
            f64::NAN
        };
        format!(
            "t = {time:.4} / {:.4} s ({:.0}%), {rate:.0} steps/s, {discs} discs, {left:.0} s left",
            self.end_time,
            100.0 * step as f64 / self.steps.max(1) as f64
        )
    }

    /// Ends the report with a summary line.
    pub fn finish(self, step: u64, time: f64, discs: usize) {
        let elapsed = self.start.elapsed().as_secs_f64();
        match self.mode {
            Mode::Quiet => return,
            Mode::Bar(bar) => bar.finish_and_clear(),
            Mode::Lines { .. } => {}
        }
        eprintln!(
            "done: t = {time:.4} s, {step} steps in {elapsed:.1} s ({:.0} steps/s), {discs} discs",
            if elapsed > 0.0 {
                step as f64 / elapsed
            } else {
                0.0
            }
        );
    }

    /// Removes the bar (before an error message).
    pub fn abandon(self) {
        if let Mode::Bar(bar) = self.mode {
            bar.abandon();
        }
    }
}
