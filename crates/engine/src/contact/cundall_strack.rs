//! The Cundall–Strack force–displacement law of the paper (§2.2, §2.4), as a pure function of
//! one contact's kinematics, coefficients and history.
//!
//! Inputs are the overlap δ, the normal and tangential relative velocities v_n (P6) and v_s (P7)
//! at the half step, the pair's coefficients and the contact's history (tangential force F_s and,
//! in incremental mode, normal force F_n). Output is the total normal force F_n + D_n
//! (compression positive) and the total tangential force F_s + D_s along +t; the caller turns
//! them into vectors: f_a = −(F_n + D_n) e − (F_s + D_s) t, f_b = −f_a,
//! M_a += (F_s + D_s) R_a, M_b += (F_s + D_s) R_b (P15).

use crate::math::fmax;

/// How the normal spring force is computed (spec §3, "Decision — normal force").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalForceMode {
    /// F_n = k_n δ from the current overlap. The default: no drift.
    #[default]
    Overlap,
    /// The paper's literal increments: F_n^N = F_n^{N−1} + k_n v_n Δt (P10, P13), from 0 at the
    /// first step of contact.
    Incremental,
}

/// Options of the law that hold for every contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawOptions {
    /// Normal-force mode.
    pub normal: NormalForceMode,
    /// Clamp the total normal force F_n + D_n at ≥ 0 (no tension). Default on.
    pub no_tension: bool,
    /// Time step Δt (s).
    pub dt: f64,
}

/// Coefficients of one contact, after the pair rule and the effective mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactCoeffs {
    /// Normal stiffness k_n (N/m).
    pub k_n: f64,
    /// Tangential stiffness k_s (N/m).
    pub k_s: f64,
    /// Normal damping c_n = β k_n (N·s/m) (P25).
    pub c_n: f64,
    /// Tangential damping c_s = β k_s (N·s/m) (P25).
    pub c_s: f64,
    /// tan φ_μ.
    pub friction: f64,
    /// Cohesion c (N).
    pub cohesion: f64,
}

/// Result of the law for one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// F_n + D_n (N), compression positive.
    pub normal: f64,
    /// F_s + D_s (N), along +t.
    pub tangential: f64,
    /// Whether the contact slides (P14).
    pub sliding: bool,
}

/// Applies the law to one touching contact (δ ≥ 0), updating its history in place.
///
/// `f_s` is the tangential spring force carried from the last step (0 for a new contact);
/// `f_n` the normal spring force carried in incremental mode (ignored otherwise). The
/// coefficients must be physical (stiffness > 0, friction and cohesion ≥ 0), as those of a
/// validated [`crate::Material`] are.
#[inline(always)]
pub fn contact_force(
    overlap: f64,
    v_n: f64,
    v_s: f64,
    c: &ContactCoeffs,
    opts: &LawOptions,
    f_s: &mut f64,
    f_n: &mut f64,
) -> ContactForce {
    match opts.normal {
        NormalForceMode::Overlap => {
            law::<false>(overlap, v_n, v_s, c, opts.no_tension, opts.dt, f_s, f_n)
        }
        NormalForceMode::Incremental => {
            law::<true>(overlap, v_n, v_s, c, opts.no_tension, opts.dt, f_s, f_n)
        }
    }
}

/// [`contact_force`] with the normal-force mode fixed at compile time (`INC`: incremental), for
/// loops that know it; Δt in s. The coefficients must be those of validated materials
/// (stiffness > 0, friction and cohesion ≥ 0), as every [`ContactCoeffs`] the engine makes is:
/// the sliding limit is then ≥ 0 without a clamp.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn law<const INC: bool>(
    overlap: f64,
    v_n: f64,
    v_s: f64,
    c: &ContactCoeffs,
    no_tension: bool,
    dt: f64,
    f_s: &mut f64,
    f_n: &mut f64,
) -> ContactForce {
    // Normal spring: (P10, P13) literally, or k_n δ.
    let spring_n = if INC {
        *f_n += v_n * (c.k_n * dt); // ΔF_n = k_n Δn, Δn = v_n Δt (P8, P10, P13)
        *f_n
    } else {
        c.k_n * overlap
    };
    // Normal dashpot (P23).
    let mut normal = spring_n + c.c_n * v_n;
    if no_tension && normal < 0.0 {
        normal = 0.0;
    }
    // Tangential spring: ΔF_s = k_s v_s Δt (P9, P12, P13).
    let trial = *f_s + v_s * (c.k_s * dt);
    // Sliding limit (P14): |F_s| ≤ F_n tan φ_μ + c, with F_n ≥ 0 (k_n δ is, for δ > 0).
    let pressing = if INC { fmax(spring_n, 0.0) } else { spring_n };
    let limit = pressing * c.friction + c.cohesion;
    if trial.abs() > limit {
        *f_s = limit.copysign(trial);
        // Sliding: no tangential viscous damping, only friction dissipates (spec §5).
        ContactForce {
            normal,
            tangential: *f_s,
            sliding: true,
        }
    } else {
        *f_s = trial;
        ContactForce {
            normal,
            tangential: trial + c.c_s * v_s,
            sliding: false,
        } // (P24)
    }
}

/// Elastic energy stored in a contact: ½ k_n δ² + ½ F_s² / k_s (J, per unit thickness of the
/// model's plane: the disc's thickness is in its mass, not in the springs).
#[inline(always)]
pub fn elastic_energy(overlap: f64, f_s: f64, k_n: f64, k_s: f64) -> f64 {
    0.5 * k_n * overlap * overlap + 0.5 * f_s * f_s / k_s
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: ContactCoeffs = ContactCoeffs {
        k_n: 1e5,
        k_s: 1.5e5,
        c_n: 2.0,
        c_s: 3.0,
        friction: 0.45,
        cohesion: 0.0,
    };
    const O: LawOptions = LawOptions {
        normal: NormalForceMode::Overlap,
        no_tension: true,
        dt: 1e-5,
    };

    #[test]
    fn sticking_contact_accumulates_tangential_spring() {
        let (mut f_s, mut f_n) = (0.0, 0.0);
        let r = contact_force(1e-4, 0.0, 0.1, &C, &O, &mut f_s, &mut f_n);
        assert_eq!(r.normal, 10.0); // k_n δ
        assert!((f_s - 1.5e5 * 0.1 * 1e-5).abs() < 1e-12);
        assert!((r.tangential - (f_s + 3.0 * 0.1)).abs() < 1e-12);
        assert!(!r.sliding);
    }

    #[test]
    fn sliding_clamps_at_coulomb_plus_cohesion_without_damping() {
        let mut c = C;
        c.cohesion = 0.5;
        let (mut f_s, mut f_n) = (-100.0, 0.0);
        let r = contact_force(1e-4, 0.0, -1.0, &c, &O, &mut f_s, &mut f_n);
        assert!(r.sliding);
        assert!((f_s + (10.0 * 0.45 + 0.5)).abs() < 1e-12);
        assert_eq!(r.tangential, f_s);
    }

    #[test]
    fn no_tension_clamp_and_incremental_mode() {
        let (mut f_s, mut f_n) = (0.0, 0.0);
        // Separating fast: damping would pull.
        let r = contact_force(1e-6, -10.0, 0.0, &C, &O, &mut f_s, &mut f_n);
        assert_eq!(r.normal, 0.0);
        let o = LawOptions {
            no_tension: false,
            ..O
        };
        let r = contact_force(1e-6, -10.0, 0.0, &C, &o, &mut f_s, &mut f_n);
        assert!((r.normal - (0.1 - 20.0)).abs() < 1e-12);
        let inc = LawOptions {
            normal: NormalForceMode::Incremental,
            ..O
        };
        let mut f_n = 0.0;
        contact_force(1e-4, 1.0, 0.0, &C, &inc, &mut f_s, &mut f_n);
        contact_force(1e-4, 1.0, 0.0, &C, &inc, &mut f_s, &mut f_n);
        assert!((f_n - 2.0 * 1e5 * 1e-5).abs() < 1e-12);
    }
}
