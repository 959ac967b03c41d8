//! Stage "integrate": sums each disc's forces in a fixed order and advances it by the leapfrog
//! scheme with global damping (P18–P20 with P26–P34 in their corrected form, spec §4–5):
//!
//! ```text
//!     v^{N+½} = [ v^{N−½}(1 − αΔt/2) + (ΣF + ΣD)^N Δt/m ] / (1 + αΔt/2)
//!     ω^{N+½} = [ ω^{N−½}(1 − αΔt/2) + (ΣM)^N Δt/I ] / (1 + αΔt/2)
//!     x^{N+1} = x^N + v^{N+½} Δt,  θ^{N+1} = θ^N + ω^{N+½} Δt
//! ```
//!
//! Called by the sweep ([`crate::sweep`]) for each disc once all its forces are summed.

use crate::math::{fmax, Vec2};
use crate::stats::ChunkStats;
use crate::sweep::SweepInput;

/// Factors of the damped leapfrog update for α (1/s) and Δt (s): (1 − αΔt/2)/(1 + αΔt/2) and
/// Δt/(1 + αΔt/2).
pub fn factors(alpha: f64, dt: f64) -> (f64, f64) {
    let h = 0.5 * alpha * dt;
    ((1.0 - h) / (1.0 + h), dt / (1.0 + h))
}

/// A disc's mass terms as the leapfrog uses them.
pub(crate) struct DiscMass {
    /// m (kg).
    pub m: f64,
    /// 1/I (1/(kg m²)).
    pub inv_inertia: f64,
    /// Δt/(1 + αΔt/2) × 1/m (s/kg).
    pub kick_m: f64,
    /// Δt/(1 + αΔt/2) × 1/I (s/(kg m²)).
    pub kick_i: f64,
}

impl DiscMass {
    /// Disc `i`'s, from the per-disc arrays.
    #[inline(always)]
    pub fn of(inp: &SweepInput, i: usize) -> Self {
        let inv_inertia = inp.inv_inertia[i];
        Self {
            m: inp.mass[i],
            inv_inertia,
            kick_m: inp.kick * inp.inv_mass[i],
            kick_i: inp.kick * inv_inertia,
        }
    }
}

/// Advances disc `i` (mass terms `b`) under its total force (N) and torque (N·m), adding to
/// its chunk's sums.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn advance<const WANT: bool>(
    inp: &SweepInput,
    i: usize,
    b: &DiscMass,
    force: Vec2,
    torque: f64,
    x: &mut Vec2,
    v: &mut Vec2,
    theta: &mut f64,
    omega: &mut f64,
    st: &mut ChunkStats,
) {
    let v_old = *v;
    let w_old = *omega;
    let v_new = v_old * inp.keep + force * b.kick_m; // (P18, P33)
    let w_new = w_old * inp.keep + torque * b.kick_i; // (P19, P34)
                                                      // A held disc (zero inverse mass) is no part of the system's energies.
    if WANT && b.kick_m != 0.0 {
        let m = b.m;
        let v_mid = 0.5 * (v_old + v_new); // (P28)
        let w_mid = 0.5 * (w_old + w_new);
        st.kinetic += 0.5 * m * v_mid.length_squared();
        st.rotational += 0.5 * w_mid * w_mid / b.inv_inertia;
        st.potential -= m * inp.gravity.dot(*x);
    }
    let x_new = *x + v_new * inp.dt; // (P20)
    *v = v_new;
    *omega = w_new;
    *x = x_new;
    *theta += w_new * inp.dt;
    // The displacement since the last build (in a Lees–Edwards cell `x_build` has been moved
    // along the affine flow: see `World::sweep`).
    let disp2 = (x_new - inp.x_build[i]).length_squared();
    // Plain comparisons (one instruction each): a NaN is caught by `finite_check` instead.
    st.max_disp2 = fmax(st.max_disp2, disp2);
    st.max_speed2 = fmax(st.max_speed2, v_new.length_squared());
    // NaN or ∞ in x (hence in v) or ω makes this sum non-finite.
    st.finite_check += disp2 + w_new;
}
