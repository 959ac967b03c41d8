//! Coarse-graining kernels φ(r) in 2D, normalised so that ∫ φ dA = 1 over the plane.
//!
//! Both kernels are radial with a finite cut-off radius c and are given by a width w (m), the
//! standard deviation of one Cartesian component of the untruncated kernel:
//!
//! - [`Kernel::Gaussian`]: φ(r) = A exp(−r²/(2w²)) for r < c = 3w, 0 beyond, with
//!   A = 1 / (2πw² (1 − e^{−c²/(2w²)})) = 1 / (2πw² (1 − e^{−4.5})), the normalisation over the
//!   cut-off disc (so the truncated kernel still integrates to exactly 1).
//! - [`Kernel::Lucy`]: Lucy's polynomial φ(r) = A (1 − 6s² + 8s³ − 3s⁴), s = r/c, for r < c,
//!   0 beyond, with the 2D normalisation A = 5/(πc²). Its per-component standard deviation is
//!   c √(5/56), so the cut-off is c = √(56/5) w ≈ 3.347 w: both kernels smooth over the same
//!   length for the same w. φ, φ′ and φ″ vanish at c.

use std::f64::consts::PI;

/// Ratio of the Gaussian's cut-off radius to its width, c/w.
pub const GAUSSIAN_CUTOFF_PER_WIDTH: f64 = 3.0;

/// Ratio of Lucy's cut-off radius to the width, c/w = √(56/5), so that the per-component
/// standard deviation equals w.
pub const LUCY_CUTOFF_PER_WIDTH: f64 = 3.346_640_106_136_302; // sqrt(11.2)

/// The kernel's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// Gaussian with cut-off at 3w, normalised over the cut-off disc.
    #[default]
    Gaussian,
    /// Lucy's quartic polynomial, cut-off √(56/5) w.
    Lucy,
}

impl Kernel {
    /// Cut-off radius c (m) for the width `w` (m).
    pub fn cutoff(self, w: f64) -> f64 {
        match self {
            Kernel::Gaussian => GAUSSIAN_CUTOFF_PER_WIDTH * w,
            Kernel::Lucy => LUCY_CUTOFF_PER_WIDTH * w,
        }
    }

    /// Name as used in configuration and file headers: `gaussian` or `lucy`.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Gaussian => "gaussian",
            Kernel::Lucy => "lucy",
        }
    }

    /// Parses [`Kernel::name`] (case-insensitive; `gauss` is accepted too).
    pub fn from_name(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "gaussian" | "gauss" => Some(Kernel::Gaussian),
            "lucy" => Some(Kernel::Lucy),
            _ => None,
        }
    }

    /// The kernel of width `w` (m) ready for evaluation.
    pub fn with_width(self, w: f64) -> PreparedKernel {
        let c = self.cutoff(w);
        let a = match self {
            Kernel::Gaussian => {
                let x = c * c / (2.0 * w * w);
                1.0 / (2.0 * PI * w * w * (-(-x).exp_m1()))
            }
            Kernel::Lucy => 5.0 / (PI * c * c),
        };
        PreparedKernel {
            kind: self,
            cutoff: c,
            cutoff2: c * c,
            inv_cutoff: 1.0 / c,
            inv_2w2: 1.0 / (2.0 * w * w),
            amplitude: a,
        }
    }
}

/// A kernel with its width fixed: the constants needed to evaluate φ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedKernel {
    kind: Kernel,
    cutoff: f64,
    cutoff2: f64,
    inv_cutoff: f64,
    inv_2w2: f64,
    amplitude: f64,
}

impl PreparedKernel {
    /// Cut-off radius c (m).
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// The shape.
    pub fn kind(&self) -> Kernel {
        self.kind
    }

    /// φ(0), the peak value (1/m²).
    pub fn peak(&self) -> f64 {
        self.amplitude
    }

    /// φ at squared distance `r2` (m²), in 1/m²; 0 at and beyond the cut-off.
    #[inline]
    pub fn eval_r2(&self, r2: f64) -> f64 {
        if r2 >= self.cutoff2 {
            return 0.0;
        }
        match self.kind {
            Kernel::Gaussian => self.amplitude * (-r2 * self.inv_2w2).exp(),
            Kernel::Lucy => {
                let s = r2.sqrt() * self.inv_cutoff;
                let s2 = s * s;
                self.amplitude * (1.0 + s2 * (-6.0 + s * (8.0 - 3.0 * s)))
            }
        }
    }

    /// φ at distance `r` (m), in 1/m².
    pub fn eval(&self, r: f64) -> f64 {
        self.eval_r2(r * r)
    }
}

/// Gauss–Legendre nodes and weights on [0, 1] for `n` = 1..=6 points (weights sum to 1).
pub(crate) fn gauss_legendre_01(n: usize) -> Vec<(f64, f64)> {
    // Nodes and weights on [−1, 1], positive half; symmetric.
    let table: &[(f64, f64)] = match n {
        1 => &[(0.0, 2.0)],
        2 => &[(0.577_350_269_189_625_8, 1.0)],
        3 => &[
            (0.0, 0.888_888_888_888_889),
            (0.774_596_669_241_483_4, 0.555_555_555_555_555_6),
        ],
        4 => &[
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ],
        5 => &[
            (0.0, 0.568_888_888_888_888_9),
            (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
            (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        ],
        _ => &[
            (0.238_619_186_083_196_9, 0.467_913_934_572_691),
            (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
            (0.932_469_514_203_152, 0.171_324_492_379_170_3),
        ],
    };
    let mut out = Vec::with_capacity(n);
    for &(x, w) in table {
        if x == 0.0 {
            out.push((0.5, 0.5 * w));
        } else {
            out.push((0.5 * (1.0 - x), 0.5 * w));
            out.push((0.5 * (1.0 + x), 0.5 * w));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ φ dA by the radial integral with a fine midpoint rule.
    fn radial_integral(k: &PreparedKernel) -> f64 {
        let n = 200_000;
        let h = k.cutoff() / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * h;
                2.0 * PI * r * k.eval(r) * h
            })
            .sum()
    }

    #[test]
    fn kernels_are_normalised_in_2d() {
        for kind in [Kernel::Gaussian, Kernel::Lucy] {
            let k = kind.with_width(0.013);
            let i = radial_integral(&k);
            assert!((i - 1.0).abs() < 1e-9, "{kind:?}: {i}");
        }
    }

    #[test]
    fn lucy_standard_deviation_is_the_width() {
        let w = 0.02;
        let k = Kernel::Lucy.with_width(w);
        let n = 200_000;
        let h = k.cutoff() / n as f64;
        let r2: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * h;
                r * r * 2.0 * PI * r * k.eval(r) * h
            })
            .sum();
        assert!(((r2 / 2.0).sqrt() / w - 1.0).abs() < 1e-8);
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        for n in 1..=6 {
            let q = gauss_legendre_01(n);
            assert_eq!(q.len(), n);
            for p in 0..(2 * n) {
                let s: f64 = q.iter().map(|&(x, w)| w * x.powi(p as i32)).sum();
                assert!((s - 1.0 / (p as f64 + 1.0)).abs() < 1e-14, "n {n} p {p}");
            }
        }
    }
}
