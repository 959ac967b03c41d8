//! Picks, by timing, between the sweep's two ways of running the disc–disc law where both
//! apply: pair by pair, or eight pairs at a time in AVX-512 lanes (`crate::lanes`). Both give
//! the same bits, so the choice changes only the speed; which is faster depends on the packing
//! (lanes win where the scalar law's branches mispredict, as in loose or falling packings, and
//! lose a little in dense, steady ones), so it is measured rather than guessed.

/// Whether the sweep computes the disc–disc law in eight-lane groups where it can (discs all
/// alike, shared coefficients, normal force from the overlap, an AVX-512 CPU). Every choice gives
/// the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lanes {
    /// Time both ways every so often and use the faster (the default).
    Auto,
    /// Pair by pair always.
    Never,
    /// In lanes wherever they apply.
    Always,
}

/// Steps between two rounds of trials (each round times [`TRIALS`] steps of each way).
const PERIOD: u64 = 100;
/// Steps of each way per round, alternated.
const TRIALS: u64 = 3;

/// The timing state of [`Lanes::Auto`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Tuner {
    /// Sweeps timed in this round and since the last round.
    sweeps: u64,
    /// The quickest trial of this round (s): pair by pair, in lanes.
    seconds: [f64; 2],
    /// The faster way at the last round.
    lanes: bool,
    /// Sweeps that ran in lanes (for reports).
    pub lane_sweeps: u64,
}

impl Tuner {
    /// Whether the next sweep should run in lanes.
    pub fn next(&self, mode: Lanes) -> bool {
        match mode {
            Lanes::Never => false,
            Lanes::Always => true,
            Lanes::Auto => {
                let phase = self.sweeps % PERIOD;
                if phase < 2 * TRIALS {
                    phase % 2 == 1
                } else {
                    self.lanes
                }
            }
        }
    }

    /// Records a sweep that took `seconds` and ran in lanes or not.
    pub fn record(&mut self, mode: Lanes, lanes: bool, seconds: f64) {
        if lanes {
            self.lane_sweeps += 1;
        }
        if mode != Lanes::Auto {
            return;
        }
        let phase = self.sweeps % PERIOD;
        if phase < 2 * TRIALS {
            if phase == 0 {
                self.seconds = [f64::INFINITY; 2];
            }
            // The quicker trial of each way: one interrupted by the machine does not count.
            let s = &mut self.seconds[usize::from(lanes)];
            *s = s.min(seconds);
            if phase == 2 * TRIALS - 1 {
                self.lanes = self.seconds[1] < self.seconds[0];
            }
        }
        self.sweeps += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_alternates_its_trials_then_keeps_the_faster_way() {
        let mut t = Tuner::default();
        // Trials alternate, pair by pair first; lanes take half the time.
        let mut ways = Vec::new();
        for _ in 0..2 * TRIALS {
            let lanes = t.next(Lanes::Auto);
            ways.push(lanes);
            t.record(Lanes::Auto, lanes, if lanes { 1.0 } else { 2.0 });
        }
        assert_eq!(ways, [false, true, false, true, false, true]);
        for _ in 2 * TRIALS..PERIOD {
            assert!(t.next(Lanes::Auto));
            t.record(Lanes::Auto, true, 5.0); // outside a round: not compared
        }
        // Next round: now lanes are slower.
        for _ in 0..2 * TRIALS {
            let lanes = t.next(Lanes::Auto);
            t.record(Lanes::Auto, lanes, if lanes { 3.0 } else { 2.0 });
        }
        assert!(!t.next(Lanes::Auto));
        assert_eq!(t.lane_sweeps, PERIOD - 2 * TRIALS + 2 * TRIALS);
        for _ in 2 * TRIALS..PERIOD {
            t.record(Lanes::Auto, false, 1.0);
        }
        // One slow lanes trial (the machine busy) does not decide: the quicker of each way does.
        for k in 0..2 * TRIALS {
            let lanes = t.next(Lanes::Auto);
            let s = if lanes { 1.0 } else { 2.0 } + if k == 1 { 10.0 } else { 0.0 };
            t.record(Lanes::Auto, lanes, s);
        }
        assert!(t.next(Lanes::Auto), "lanes: 1 s (and one 11 s) against 2 s");
        assert!(t.next(Lanes::Always) && !t.next(Lanes::Never));
    }
}
