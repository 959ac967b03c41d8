//! Which snapshots become frames.

/// Indices into `times` (s, the snapshots' times in file order) to render: every `every`-th
/// one (the last always included), or, for each of `wanted` (s), the snapshot nearest to it.
pub fn select(times: &[f64], every: usize, wanted: Option<&[f64]>) -> Vec<usize> {
    if times.is_empty() {
        return Vec::new();
    }
    match wanted {
        Some(w) => w
            .iter()
            .map(|&t| {
                let mut best = 0;
                for (k, &s) in times.iter().enumerate() {
                    if (s - t).abs() < (times[best] - t).abs() {
                        best = k;
                    }
                }
                best
            })
            .collect(),
        None => {
            let every = every.max(1);
            let mut v: Vec<usize> = (0..times.len()).step_by(every).collect();
            if v.last() != Some(&(times.len() - 1)) {
                v.push(times.len() - 1);
            }
            v
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_nth_keeps_the_last() {
        let t: Vec<f64> = (0..10).map(|k| k as f64).collect();
        assert_eq!(select(&t, 4, None), [0, 4, 8, 9]);
        assert_eq!(select(&t, 1, None).len(), 10);
        assert_eq!(select(&t, 0, None).len(), 10);
        assert!(select(&[], 1, None).is_empty());
    }

    #[test]
    fn nearest_times() {
        let t: Vec<f64> = (0..=30).map(|k| k as f64 * 0.5).collect();
        assert_eq!(
            select(&t, 1, Some(&[3.3, 10.6, 100.0, -1.0])),
            [7, 21, 30, 0]
        );
    }
}
