//! Stage "integrate": sums each disc's forces in a fixed order and advances it by the leapfrog
//! scheme with global damping (P18–P20 with P26–P34 in their corrected form, spec §4–5):
//!
//! ```text
//!     v^{N+½} = [ v^{N−½}(1 − αΔt/2) + (ΣF + ΣD)^N Δt/m ] / (1 + αΔt/2)
//!     ω^{N+½} = [ ω^{N−½}(1 − αΔt/2) + (ΣM)^N Δt/I ] / (1 + αΔt/2)
//!     x^{N+1} = x^N + v^{N+½} Δt,  θ^{N+1} = θ^N + ω^{N+½} Δt
//! ```
//!
//! Reads the contact stores' last forces; writes x, θ, v, ω of its own discs only.

use crate::contact::store::ContactState;
use crate::forces::ChunkStats;
use crate::math::Vec2;

/// What the integrator reads.
pub(crate) struct IntegrateInput<'a> {
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub pair_first: &'a [u32],
    pub pair_state: &'a [ContactState],
    pub rev_first: &'a [u32],
    pub rev_pair: &'a [u32],
    pub wall_first: &'a [u32],
    pub wall_state: &'a [ContactState],
    pub x_build: &'a [Vec2],
    pub gravity: Vec2,
    /// (1 − αΔt/2)/(1 + αΔt/2)
    pub keep: f64,
    /// Δt/(1 + αΔt/2)
    pub kick: f64,
    pub dt: f64,
}

impl IntegrateInput<'_> {
    /// Factors of the damped leapfrog update for α (1/s) and Δt (s).
    pub fn factors(alpha: f64, dt: f64) -> (f64, f64) {
        let h = 0.5 * alpha * dt;
        ((1.0 - h) / (1.0 + h), dt / (1.0 + h))
    }
}

/// Advances discs `i0..i0 + x.len()`.
pub(crate) fn integrate_chunk(
    inp: &IntegrateInput,
    i0: usize,
    x: &mut [Vec2],
    v: &mut [Vec2],
    theta: &mut [f64],
    omega: &mut [f64],
    want: bool,
) -> ChunkStats {
    let mut st = ChunkStats::default();
    let n = x.len();
    let radius = &inp.radius[i0..i0 + n];
    let mass = &inp.mass[i0..i0 + n];
    let inv_mass = &inp.inv_mass[i0..i0 + n];
    let inv_inertia = &inp.inv_inertia[i0..i0 + n];
    let x_build = &inp.x_build[i0..i0 + n];
    let pair_first = &inp.pair_first[i0..i0 + n + 1];
    let rev_first = &inp.rev_first[i0..i0 + n + 1];
    let wall_first = &inp.wall_first[i0..i0 + n + 1];
    for k in 0..n {
        let m = mass[k];
        // ΣF: gravity, then contacts as first disc, as second disc, then walls; fixed order.
        let mut f = inp.gravity * m;
        let mut torque = 0.0;
        for s in &inp.pair_state[pair_first[k] as usize..pair_first[k + 1] as usize] {
            f += s.force;
            torque += s.f_t;
        }
        for &q in &inp.rev_pair[rev_first[k] as usize..rev_first[k + 1] as usize] {
            let s = &inp.pair_state[q as usize];
            f -= s.force;
            torque += s.f_t;
        }
        for s in &inp.wall_state[wall_first[k] as usize..wall_first[k + 1] as usize] {
            f += s.force;
            torque += s.f_t;
        }
        torque *= radius[k]; // ΣM = Σ (F_s + D_s) R (P15)
        let v_old = v[k];
        let w_old = omega[k];
        let v_new = v_old * inp.keep + f * (inp.kick * inv_mass[k]); // (P18, P33)
        let w_new = w_old * inp.keep + torque * (inp.kick * inv_inertia[k]); // (P19, P34)
        if want {
            let v_mid = 0.5 * (v_old + v_new); // (P28)
            let w_mid = 0.5 * (w_old + w_new);
            st.kinetic += 0.5 * m * v_mid.length_squared();
            st.rotational += 0.5 * w_mid * w_mid / inv_inertia[k];
            st.potential -= m * inp.gravity.dot(x[k]);
        }
        let x_new = x[k] + v_new * inp.dt; // (P20)
        v[k] = v_new;
        omega[k] = w_new;
        x[k] = x_new;
        theta[k] += w_new * inp.dt;
        let disp2 = (x_new - x_build[k]).length_squared();
        st.max_disp2 = st.max_disp2.max(disp2);
        st.max_speed2 = st.max_speed2.max(v_new.length_squared());
        st.lo = st.lo.min(x_new);
        st.hi = st.hi.max(x_new);
        // NaN or ∞ in x (hence in v) or ω makes this sum non-finite.
        st.finite_check += disp2 + w_new;
    }
    st
}
