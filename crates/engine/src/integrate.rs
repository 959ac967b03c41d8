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
    for k in 0..x.len() {
        let i = i0 + k;
        let r = inp.radius[i];
        let m = inp.mass[i];
        // ΣF: gravity, then contacts as first disc, as second disc, then walls; fixed order.
        let mut f = inp.gravity * m;
        let mut torque = 0.0;
        for p in inp.pair_first[i] as usize..inp.pair_first[i + 1] as usize {
            let s = &inp.pair_state[p];
            f += s.force;
            torque += s.f_t;
        }
        for q in inp.rev_first[i] as usize..inp.rev_first[i + 1] as usize {
            let s = &inp.pair_state[inp.rev_pair[q] as usize];
            f -= s.force;
            torque += s.f_t;
        }
        for p in inp.wall_first[i] as usize..inp.wall_first[i + 1] as usize {
            let s = &inp.wall_state[p];
            f += s.force;
            torque += s.f_t;
        }
        torque *= r; // ΣM = Σ (F_s + D_s) R (P15)
        let v_old = v[k];
        let w_old = omega[k];
        let v_new = v_old * inp.keep + f * (inp.kick * inp.inv_mass[i]); // (P18, P33)
        let w_new = w_old * inp.keep + torque * (inp.kick * inp.inv_inertia[i]); // (P19, P34)
        if want {
            let v_mid = 0.5 * (v_old + v_new); // (P28)
            let w_mid = 0.5 * (w_old + w_new);
            st.kinetic += 0.5 * m * v_mid.length_squared();
            st.rotational += 0.5 * w_mid * w_mid / inp.inv_inertia[i];
            st.potential -= m * inp.gravity.dot(x[k]);
        }
        let x_new = x[k] + v_new * inp.dt; // (P20)
        v[k] = v_new;
        omega[k] = w_new;
        x[k] = x_new;
        theta[k] += w_new * inp.dt;
        st.max_disp2 = st.max_disp2.max((x_new - inp.x_build[i]).length_squared());
        st.finite_check += x_new.x + x_new.y + v_new.x + v_new.y + w_new;
    }
    st
}
