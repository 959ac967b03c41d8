//! Progress of long set-up work (a random fill of millions of discs, their overlap checks) on
//! stderr: nothing for the first [`DELAY`], then an indicatif bar on a terminal or a plain
//! line every [`LINE_INTERVAL`] otherwise; the bar is cleared when the work is done.

use dem2d_scenario::SetupProgress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Set-up work shorter than this shows nothing.
pub const DELAY: Duration = Duration::from_secs(1);

/// How often a plain progress line is printed when stderr is not a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// The reporter's state, dropped (and its bar cleared) with the last clone of the reporter.
struct Shown {
    start: Instant,
    terminal: bool,
    bar: Option<ProgressBar>,
    what: String,
    last_line: Option<Instant>,
}

impl Shown {
    fn report(&mut self, what: &str, done: u64, total: u64) {
        let now = Instant::now();
        if now - self.start < DELAY {
            return;
        }
        if !self.terminal {
            if self.last_line.is_none_or(|t| now - t >= LINE_INTERVAL) {
                self.last_line = Some(now);
                eprintln!(
                    "set-up: {}, {:.0} s",
                    describe(what, done, total),
                    (now - self.start).as_secs_f64()
                );
            }
            return;
        }
        let bar = self.bar.get_or_insert_with(|| {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("set-up {spinner} {msg} [{elapsed}]")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            bar
        });
        if self.what != what {
            self.what = what.to_string();
        }
        bar.set_message(describe(what, done, total));
        bar.tick();
    }
}

impl Drop for Shown {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// `what: done of total discs (p %)`, or `what: done discs` when the total is not known.
fn describe(what: &str, done: u64, total: u64) -> String {
    if total > 0 {
        format!(
            "{what}: {done} of {total} discs ({:.0} %)",
            100.0 * done as f64 / total as f64
        )
    } else {
        format!("{what}: {done} discs")
    }
}

/// The reporter for set-up work on stderr (none when `quiet`).
pub fn reporter(quiet: bool) -> SetupProgress {
    if quiet {
        return SetupProgress::default();
    }
    let shown = Mutex::new(Shown {
        start: Instant::now(),
        terminal: std::io::stderr().is_terminal(),
        bar: None,
        what: String::new(),
        last_line: None,
    });
    SetupProgress::new(move |what, done, total| {
        if let Ok(mut s) = shown.lock() {
            s.report(what, done, total);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::describe;

    #[test]
    fn describes_known_and_unknown_totals() {
        assert_eq!(
            describe("placing fills[0]", 250, 1000),
            "placing fills[0]: 250 of 1000 discs (25 %)"
        );
        assert_eq!(
            describe("placing fills[1]", 7, 0),
            "placing fills[1]: 7 discs"
        );
    }
}
