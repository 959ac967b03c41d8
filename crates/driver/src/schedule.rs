//! When outputs are due: at the first step at or after each k × interval (within Δt/2).

/// The smallest k ≥ `k_min` with k × `interval` beyond the last step before `start`
/// (t_{start−1} + Δt/2): the next event of a schedule when resuming at step `start`.
pub(crate) fn first_due(start: u64, dt: f64, interval: f64, k_min: u64) -> u64 {
    if start == 0 {
        return k_min;
    }
    let past = (start - 1) as f64 * dt + 0.5 * dt;
    let mut k = ((past / interval).floor().max(0.0) as u64).max(k_min);
    while k > k_min && (k - 1) as f64 * interval > past {
        k -= 1;
    }
    while k as f64 * interval <= past {
        k += 1;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::first_due;

    #[test]
    fn resuming_continues_the_schedule() {
        // Δt = 0.01, interval 0.1: a run resumed at step 25 (t = 0.25) last passed 0.245.
        assert_eq!(first_due(0, 0.01, 0.1, 0), 0);
        assert_eq!(first_due(25, 0.01, 0.1, 0), 3);
        // Step 11 follows t_10 = 0.1, which recorded k = 1.
        assert_eq!(first_due(11, 0.01, 0.1, 0), 2);
        assert_eq!(first_due(10, 0.01, 0.1, 1), 1);
    }
}
