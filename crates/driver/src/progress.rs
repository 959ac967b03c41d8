//! Progress of a run on stderr: an indicatif bar on a terminal (simulated time, steps per
//! second, disc count, time left), plain lines every few seconds otherwise, nothing when quiet.
//!
//! The time left is estimated from recent progress weighted by disc count ([`time_left`]):
//! a step costs about in proportion to the discs, so the rate is measured in disc-steps per
//! second over the last [`WINDOW`] of wall-clock time, and the work left is the steps left
//! times the discs expected over them (the disc count extrapolated along its recent trend, as
//! in a run whose source keeps inserting discs).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::VecDeque;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How often plain progress lines are printed when stderr is not a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// The span of wall-clock time over which the rate is measured.
pub const WINDOW: Duration = Duration::from_secs(20);

enum Mode {
    Quiet,
    Bar(ProgressBar),
    Lines { last: Instant },
}

/// One progress report: wall-clock seconds since the start, steps done, discs present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Wall-clock time since the reporter started (s).
    pub seconds: f64,
    /// Steps done.
    pub step: u64,
    /// Discs present.
    pub discs: usize,
}

/// Reports a run's progress.
pub struct Progress {
    mode: Mode,
    start: Instant,
    steps: u64,
    end_time: f64,
    /// Recent samples, oldest first, spanning about [`WINDOW`].
    recent: VecDeque<Sample>,
    /// Steps done when the reporter started (a resumed run starts past 0).
    first_step: Option<u64>,
}

impl Progress {
    /// A reporter for a run of `steps` steps to `end_time` (s).
    pub fn new(steps: u64, end_time: f64, quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg}")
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
            recent: VecDeque::new(),
            first_step: None,
        }
    }

    /// A reporter that prints nothing.
    pub fn quiet() -> Self {
        Self::new(0, 0.0, true)
    }

    /// Reports that `step` steps are done at simulated time `time` (s) with `discs` discs.
    pub fn update(&mut self, step: u64, time: f64, discs: usize) {
        if matches!(self.mode, Mode::Quiet) {
            return;
        }
        let now = Sample {
            seconds: self.start.elapsed().as_secs_f64(),
            step,
            discs,
        };
        self.first_step.get_or_insert(step);
        self.recent.push_back(now);
        // Keep one sample older than the window, so that the window is always spanned.
        while self.recent.len() > 2 && now.seconds - self.recent[1].seconds > WINDOW.as_secs_f64() {
            self.recent.pop_front();
        }
        let left = time_left(self.recent.make_contiguous(), self.steps);
        let rate = self.rate();
        let left = left.map_or_else(|| "?".to_string(), format_seconds);
        match &mut self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => {
                bar.set_position(step);
                bar.set_message(format!(
                    "t = {time:.4} / {:.4} s, {discs} discs | {rate:.0} steps/s | {left} left",
                    self.end_time
                ));
            }
            Mode::Lines { last } => {
                if last.elapsed() >= LINE_INTERVAL {
                    *last = Instant::now();
                    eprintln!(
                        "t = {time:.4} / {:.4} s ({:.0}%), {rate:.0} steps/s, {discs} discs, \
                         {left} left",
                        self.end_time,
                        100.0 * step as f64 / self.steps.max(1) as f64
                    );
                }
            }
        }
    }

    /// Recent steps per second.
    fn rate(&self) -> f64 {
        match (self.recent.front(), self.recent.back()) {
            (Some(a), Some(b)) if b.seconds > a.seconds => {
                (b.step - a.step) as f64 / (b.seconds - a.seconds)
            }
            _ => 0.0,
        }
    }

    /// Ends the report with a summary line.
    pub fn finish(self, step: u64, time: f64, discs: usize) {
        let elapsed = self.start.elapsed().as_secs_f64();
        match self.mode {
            Mode::Quiet => return,
            Mode::Bar(bar) => bar.finish_and_clear(),
            Mode::Lines { .. } => {}
        }
        let done = step.saturating_sub(self.first_step.unwrap_or(0));
        eprintln!(
            "done: t = {time:.4} s, {done} steps in {elapsed:.1} s ({:.0} steps/s), {discs} discs",
            if elapsed > 0.0 {
                done as f64 / elapsed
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

/// "1 h 02 min", "3 min 05 s", "12 s".
fn format_seconds(s: f64) -> String {
    let s = s.round() as u64;
    if s >= 3600 {
        format!("{} h {:02} min", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        format!("{s} s")
    }
}

/// Seconds left to reach `total` steps, from `recent` samples (oldest first): the work done
/// between the first and the last sample in disc-steps (trapezoid rule) over the wall-clock
/// time it took gives the rate; the work left is the steps left times the mean disc count
/// expected over them, the count extrapolated linearly along its trend between the samples
/// (never below zero). `None` until two samples span some time and some work.
pub fn time_left(recent: &[Sample], total: u64) -> Option<f64> {
    let (a, b) = (recent.first()?, recent.last()?);
    if b.seconds <= a.seconds || b.step <= a.step {
        return None;
    }
    let work: f64 = recent
        .windows(2)
        .map(|w| (w[1].step - w[0].step) as f64 * 0.5 * (w[0].discs + w[1].discs) as f64)
        .sum();
    // One disc at least: an empty world still costs something per step.
    let rate = work.max((b.step - a.step) as f64) / (b.seconds - a.seconds);
    let left = total.saturating_sub(b.step) as f64;
    let growth = (b.discs as f64 - a.discs as f64) / (b.step - a.step) as f64;
    let d0 = (b.discs as f64).max(1.0);
    let d1 = d0 + growth * left;
    let remaining = if d1 >= 0.0 {
        left * 0.5 * (d0 + d1)
    } else {
        // The count reaches zero after d0 / |growth| steps.
        0.5 * d0 * (d0 / -growth)
    };
    Some(remaining.max(left) / rate)
}

#[cfg(test)]
mod tests {
    use super::{format_seconds, time_left, Sample};

    /// A run whose cost per step is 1 µs per disc and whose discs grow from 100 by one every
    /// 10 steps (a source), sampled every 256 steps over the last 20 s.
    fn cascade(total: u64, at: u64) -> (Vec<Sample>, f64) {
        let discs = |s: u64| 100 + s as usize / 10;
        let cost = |s: u64| 1e-6 * discs(s) as f64;
        let mut t = 0.0;
        let mut samples = Vec::new();
        for s in 0..total {
            if s % 256 == 0 && s <= at {
                samples.push(Sample {
                    seconds: t,
                    step: s,
                    discs: discs(s),
                });
            }
            t += cost(s);
        }
        let t_at = samples.last().unwrap().seconds;
        let first = samples
            .iter()
            .position(|x| t_at - x.seconds <= 20.0)
            .unwrap();
        (samples[first.saturating_sub(1)..].to_vec(), t - t_at)
    }

    #[test]
    fn growing_runs_are_estimated_from_the_disc_trend() {
        let total = 2_000_000;
        for at in [200_000, 1_000_000, 1_800_000] {
            let (samples, truth) = cascade(total, at);
            let est = time_left(&samples, total).unwrap();
            assert!(
                (est - truth).abs() < 0.02 * truth,
                "at step {at}: estimated {est:.2} s, true {truth:.2} s"
            );
            // The steps-only estimate the bar used to give is far off early in such a run.
            let (a, b) = (samples.first().unwrap(), samples.last().unwrap());
            let naive =
                (total - b.step) as f64 * (b.seconds - a.seconds) / (b.step - a.step) as f64;
            if at == 200_000 {
                assert!(naive < 0.5 * truth, "{naive} vs {truth}");
            }
        }
    }

    #[test]
    fn steady_and_shrinking_runs() {
        // 1000 discs, 1 ms per step: 10 000 steps left take 10 s.
        let s = |k: u64, d: usize| Sample {
            seconds: k as f64 * 1e-3,
            step: k,
            discs: d,
        };
        let est = time_left(&[s(0, 1000), s(5000, 1000)], 15_000).unwrap();
        assert!((est - 10.0).abs() < 1e-9, "{est}");
        // A sink empties the world: the work left ends with the discs (then one disc-step per
        // step; 666 s if the count stayed at 500).
        let est = time_left(&[s(0, 1000), s(1000, 500)], 1_000_000).unwrap();
        assert!(est.is_finite() && est < 2.0, "{est}");
        assert_eq!(time_left(&[s(0, 10)], 100), None);
        assert_eq!(format_seconds(3725.0), "1 h 02 min");
        assert_eq!(format_seconds(185.0), "3 min 05 s");
    }
}
