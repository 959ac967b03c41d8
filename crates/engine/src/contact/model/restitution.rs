//! Damping from a coefficient of restitution: the damping ratio ζ that gives a head-on impact
//! the restitution e, for the linear and the Hertz normal spring.
//!
//! The dashpot is c_n = 2ζ √(m* S_n) with S_n = dF/dδ the spring's stiffness (k_n, or
//! 2E*a for Hertz). For Hertz this is the Tsuji form (c_n ∝ δ^{1/4}), which makes the
//! restitution independent of the impact speed: in units where m* = 1, 4/3 E*√R* = 1 and
//! v₀ = 1 the impact is δ'' = −δ^{3/2} − 2ζ√(3/2) δ^{1/4} δ', and any other speed, mass or
//! modulus is this one rescaled. So e depends on ζ alone; it is computed here by integrating
//! that equation (classical Runge–Kutta, steps of 1e-3 of the unit time, about 3200 per impact) and inverting by bisection,
//! once per pair of materials at set-up. For the linear spring without the no-tension clamp
//! the inverse is exact, ζ = −ln e / √(π² + ln² e).

use std::sync::Mutex;

/// A calibration's inputs: the bits of e and of the power, and the clamp.
type Key = (u64, u64, bool);

/// The damping ratio ζ that gives restitution `e` (0 < e ≤ 1) to an impact on the spring
/// F = K δ^`power` (`power` 1: linear, 1.5: Hertz), with the total normal force clamped at ≥ 0
/// if `no_tension`.
pub fn zeta_for(e: f64, power: f64, no_tension: bool) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    // A pure function, remembered: a table of many pairs often repeats a restitution.
    static KNOWN: Mutex<Vec<(Key, f64)>> = Mutex::new(Vec::new());
    let key = (e.to_bits(), power.to_bits(), no_tension);
    if let Some(z) = KNOWN
        .lock()
        .ok()
        .and_then(|k| k.iter().find(|x| x.0 == key).map(|x| x.1))
    {
        return z;
    }
    let z = solve(e, power, no_tension);
    if let Ok(mut k) = KNOWN.lock() {
        k.push((key, z));
    }
    z
}

fn solve(e: f64, power: f64, no_tension: bool) -> f64 {
    let ln = e.ln();
    if power == 1.0 && !no_tension {
        return -ln / (std::f64::consts::PI.powi(2) + ln * ln).sqrt();
    }
    // e(ζ) decreases with ζ: bisection on [0, 20].
    let (mut lo, mut hi) = (0.0, 20.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if restitution_of(mid, power, no_tension) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The restitution of the dimensionless impact δ'' = −δ^p − 2ζ√p δ^{(p−1)/2} δ' from δ = 0,
/// δ' = 1: the speed when δ returns to 0 (or, with the clamp, the speed once the force has
/// fallen to zero for good, after which nothing slows the body down).
pub fn restitution_of(zeta: f64, power: f64, no_tension: bool) -> f64 {
    let damp = 2.0 * zeta * power.sqrt();
    let half = 0.5 * (power - 1.0);
    let acc = |x: f64, v: f64| {
        if x < 0.0 {
            return 0.0;
        }
        let f = x.powf(power) + damp * x.powf(half) * v;
        if no_tension && f < 0.0 {
            0.0
        } else {
            -f
        }
    };
    // Contact time ≈ 3.2 (Hertz) or π (linear) in these units: about 3200 steps of 1e-3,
    // more for an overdamped contact (the loop stops at 100 000).
    let h = 1e-3;
    let (mut x, mut v) = (0.0f64, 1.0f64);
    for _ in 0..100_000 {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let x_new = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let v_new = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x_new <= 0.0 && v_new < 0.0 {
            // The speed where δ crosses 0, interpolated within the step.
            let f = x / (x - x_new);
            return -(v + f * (v_new - v));
        }
        x = x_new;
        v = v_new;
    }
    -v.min(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_without_clamp_is_the_closed_form() {
        // e = exp(−ζπ/√(1−ζ²)) inverted; and the integrator agrees with it to 1e-4.
        for zeta in [0.05, 0.2, 0.5] {
            let e = (-zeta * std::f64::consts::PI / (1.0f64 - zeta * zeta).sqrt()).exp();
            assert!((zeta_for(e, 1.0, false) - zeta).abs() < 1e-12);
            assert!(
                (restitution_of(zeta, 1.0, false) - e).abs() < 1e-4,
                "ζ {zeta}: {} vs {e}",
                restitution_of(zeta, 1.0, false)
            );
        }
    }

    #[test]
    fn hertz_inverse_round_trips() {
        for e in [0.3, 0.7, 0.95] {
            let z = zeta_for(e, 1.5, true);
            assert!((restitution_of(z, 1.5, true) - e).abs() < 1e-9, "e {e}");
        }
        assert_eq!(zeta_for(1.0, 1.5, true), 0.0);
    }
}
