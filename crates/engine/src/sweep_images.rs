//! The pairs across a periodic seam ([`crate::contact::image_pairs`]), computed before the
//! sweep on one thread, in list order: the second disc is seen at its image (position shifted
//! by Δ, velocity by the Lees–Edwards speed, [`crate::boundary`]) and the pair goes through the
//! same law as every other ([`crate::sweep::pair_law`]). Both forces go into the discs'
//! accumulators, which the sweep adds first to each disc's sum: every sum is still made in the
//! same order for any number of threads.
//!
//! These pairs are a thin layer along the seams (a fraction ~ 4 (2R + skin)/L of all pairs per
//! periodic axis), so one thread suffices.

use crate::boundary::Boundary;
use crate::contact::image_pairs::ImagePairs;
use crate::math::Vec2;
use crate::stats::ChunkStats;
use crate::sweep::{pair_law, pair_stats, Acc, Body, SweepInput, NO_COEFFS};

/// The disc state the pass reads (positions, velocities, spins at t_N).
pub(crate) struct ImageInput<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    pub omega: &'a [f64],
    /// The cell and the offset s (m) of the images now.
    pub boundary: &'a Boundary,
    pub offset: f64,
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
        let (i, j) = (images.i[k] as usize, images.j[k] as usize);
        let img = images.image[k];
        let r = inp.radius[i];
        let a = Body {
            x: d.x[i],
            v: d.v[i],
            w_r: d.omega[i] * r,
            r,
            m: inp.mass[i],
            inv_m: inp.inv_mass[i],
            mat: inp.material[i],
        };
        let x_b = d.x[j] + d.boundary.shift(img, d.offset);
        let v_b = d.v[j] + d.boundary.velocity_shift(img);
        let (w_b, r_b) = (d.omega[j], inp.radius[j]);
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
