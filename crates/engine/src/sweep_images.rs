//! The pairs across a periodic seam ([`crate::contact::image_pairs`]), computed before the
//! sweep on one thread, in list order: the second disc is seen at its image (position shifted
//! by Δ, velocity by the Lees–Edwards speed, [`crate::boundary`]) and the pair goes through the
//! same law as every other ([`crate::sweep::pair_law`]). Both forces go into the discs'
//! accumulators, which the sweep adds first to each disc's sum: every sum is still made in the
//! same order for any number of threads.
//!
//! With the general contact models ([`image_pairs_general`]) the pair goes through the general
//! law ([`crate::sweep_general::pair_law_model`]) with its own history slots, and its pure
//! (rolling) torque goes into the discs' accumulators of pure torques.
//!
//! These pairs are a thin layer along the seams (a fraction ~ 4 (2R + skin)/L of all pairs per
//! periodic axis), so one thread suffices.

use crate::boundary::Boundary;
use crate::contact::image_pairs::ImagePairs;
use crate::math::Vec2;
use crate::particles::Particles;
use crate::stats::ChunkStats;
use crate::sweep::{pair_law, pair_stats, Acc, Body, SweepInput, NO_COEFFS};
use crate::sweep_general::pair_law_model;

/// The disc state the pass reads (positions, velocities, spins at t_N).
pub(crate) struct ImageInput<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    pub omega: &'a [f64],
    /// The cell and the offset s (m) of the images now.
    pub boundary: &'a Boundary,
    pub offset: f64,
}

impl<'a> ImageInput<'a> {
    /// The discs of `p` in the cell `boundary` with the images' offset `offset` (m).
    pub fn new(p: &'a Particles, boundary: &'a Boundary, offset: f64) -> Self {
        Self {
            x: &p.position,
            v: &p.velocity,
            omega: &p.omega,
            boundary,
            offset,
        }
    }

    /// Image pair `k`'s discs i and j, i as the law's first body, and j's image: position (m),
    /// velocity (m/s), spin (rad/s) and radius (m).
    #[inline(always)]
    fn pair(
        &self,
        inp: &SweepInput,
        images: &ImagePairs,
        k: usize,
    ) -> (usize, usize, Body, Vec2, Vec2, f64, f64) {
        let (i, j) = (images.i[k] as usize, images.j[k] as usize);
        let img = images.image[k];
        let r = inp.radius[i];
        let a = Body {
            x: self.x[i],
            v: self.v[i],
            w_r: self.omega[i] * r,
            r,
            m: inp.mass[i],
            inv_m: inp.inv_mass[i],
            mat: inp.material[i],
        };
        let x_b = self.x[j] + self.boundary.shift(img, self.offset);
        let v_b = self.v[j] + self.boundary.velocity_shift(img);
        (i, j, a, x_b, v_b, self.omega[j], inp.radius[j])
    }
}

/// Computes every image pair's force, stores it with the pair and adds it to both discs'
/// accumulators; the pairs' contacts, energies and overlaps go into `st`.
pub(crate) fn image_pairs(
    inp: &SweepInput,
    d: &ImageInput,
    images: &mut ImagePairs,
    acc: &mut [Acc],
    want: bool,
    st: &mut ChunkStats,
) {
    let incremental = !images.f_n.is_empty();
    let uni = inp.uniform.unwrap_or(NO_COEFFS);
    let mut dummy = 0.0;
    for k in 0..images.len() {
        let (i, j, a, x_b, v_b, w_b, r_b) = d.pair(inp, images, k);
        let s = &mut images.state[k];
        let f_n = if incremental {
            &mut images.f_n[k]
        } else {
            &mut dummy
        };
        // With held discs the shared coefficients are not those of every pair: the table.
        let overlap = match (incremental, inp.uniform.is_some() && inp.held.is_none()) {
            (false, true) => pair_law::<false, true>(inp, &uni, &a, x_b, v_b, w_b, r_b, j, s, f_n),
            (false, false) => {
                pair_law::<false, false>(inp, &uni, &a, x_b, v_b, w_b, r_b, j, s, f_n)
            }
            (true, true) => pair_law::<true, true>(inp, &uni, &a, x_b, v_b, w_b, r_b, j, s, f_n),
            (true, false) => pair_law::<true, false>(inp, &uni, &a, x_b, v_b, w_b, r_b, j, s, f_n),
        };
        if overlap >= 0.0 {
            acc[i].f += s.force;
            acc[i].t += s.f_t;
            acc[j].f -= s.force;
            acc[j].t += s.f_t;
            if want {
                pair_stats::<true>(inp, st, &a, j, r_b, overlap, s.f_s, i);
            } else {
                pair_stats::<false>(inp, st, &a, j, r_b, overlap, s.f_s, i);
            }
        }
    }
}

/// [`image_pairs`] for the general contact models: every pair's law with its model and
/// history slots (`images.model`), its pure torque added to `acc_torque` (on i, and its
/// opposite on j); the pairs' contacts, stored energies and overlaps go into `st` as the
/// general sweep records them.
pub(crate) fn image_pairs_general(
    inp: &SweepInput,
    d: &ImageInput,
    images: &mut ImagePairs,
    (acc, acc_torque): (&mut [Acc], &mut [f64]),
    want: bool,
    st: &mut ChunkStats,
) {
    for k in 0..images.len() {
        let (i, j, a, x_b, v_b, w_b, r_b) = d.pair(inp, images, k);
        let r = a.r;
        let (s, h) = (&mut images.state[k], &mut images.model[k]);
        let inv_i = inp.inv_inertia[i];
        let Some((overlap, elastic)) = pair_law_model(inp, &a, inv_i, x_b, v_b, w_b, r_b, j, s, h)
        else {
            continue;
        };
        acc[i].f += s.force;
        acc[i].t += s.f_t;
        acc_torque[i] += h.torque;
        acc[j].f -= s.force;
        acc[j].t += s.f_t;
        acc_torque[j] -= h.torque;
        st.note_pair(overlap, r.min(r_b), i, elastic, want);
    }
}
