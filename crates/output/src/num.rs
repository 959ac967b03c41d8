//! Text form of numbers in the CSV and XML files: the shortest form that reads back to the
//! same `f64` bit for bit.

/// `x` as the shortest decimal that parses back to exactly `x`; scientific notation for very
/// small or large magnitudes so that rows stay short.
pub(crate) fn fmt_f64(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || x.is_nan() || x.is_infinite() || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips() {
        for x in [
            0.0,
            1.0,
            -2.5,
            1.6e-5,
            1e-300,
            6.02e23,
            0.1 + 0.2,
            f64::MIN_POSITIVE,
        ] {
            let s = fmt_f64(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(fmt_f64(1.6e-5), "1.6e-5");
        assert_eq!(fmt_f64(3.3), "3.3");
    }
}
