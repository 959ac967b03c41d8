//! The viridis colour map (perceptually uniform, readable in grey and by colour-blind viewers),
//! from its ten samples at 0, 1/9, …, 1, linearly interpolated.

/// Viridis at k/9, k = 0..9 (sRGB).
const VIRIDIS: [[u8; 3]; 10] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x28, 0x78],
    [0x3e, 0x49, 0x89],
    [0x31, 0x68, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x1f, 0x9e, 0x89],
    [0x35, 0xb7, 0x79],
    [0x6e, 0xce, 0x58],
    [0xb5, 0xde, 0x2b],
    [0xfd, 0xe7, 0x25],
];

/// The colour of `s` ∈ [0, 1] (clamped; NaN gives the low end).
pub fn viridis(s: f64) -> [u8; 3] {
    let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, 1.0) };
    let x = s * 9.0;
    let k = (x.floor() as usize).min(8);
    let f = x - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mut out = [0; 3];
    for c in 0..3 {
        out[c] = (a[c] as f64 + (b[c] as f64 - a[c] as f64) * f).round() as u8;
    }
    out
}

/// The colour of `v` on the scale `lo..hi`.
pub fn scaled(v: f64, (lo, hi): (f64, f64)) -> [u8; 3] {
    let d = hi - lo;
    viridis(if d > 0.0 { (v - lo) / d } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_clamping() {
        assert_eq!(viridis(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(viridis(1.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(scaled(2.0, (0.0, 4.0)), viridis(0.5));
    }
}
