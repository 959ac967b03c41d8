//! The general sweep: stages "compute forces" and "integrate" for any contact models
//! ([`crate::contact::model`]), used when some pair of materials has a model other than the
//! paper's linear law (the linear law keeps its fused fast sweep, [`crate::sweep`]).
//!
//! Same order of operations as the fast sweep: one pass over the discs in index order; disc i's
//! row of pairs (i, j > i), each pair's force summed for i and its reaction added to `acc[j]`,
//! then i's wall candidates, then the leapfrog of disc i with
//! `((acc + row sum) + wall sum) + m g` and torque `((acc.t + row) + walls) R + pure torques`.
//! Pure (rolling) torques are summed apart, in `acc_torque`. It runs on one thread (the cut
//! into blocks of the fast sweep is not done here).
//!
//! Each contact's law goes through one function per geometry: [`pair_law_model`] (disc–disc,
//! the role of `sweep::pair_law` for any model) and [`wall_law_model`], both computing the
//! kinematics once ([`crate::contact::model::kinematics`]) and calling
//! [`crate::contact::model::model_law`] with the pair's resolved model.

use crate::contact::model::kinematics::{disc_disc, disc_wall, DiscMotion};
use crate::contact::model::law::ContactBodies;
use crate::contact::model::{model_law, ModelState};
use crate::contact::store::ContactState;
use crate::integrate::{advance, DiscMass};
use crate::math::Vec2;
use crate::stats::ChunkStats;
use crate::sweep::{wall_closest_point, wall_crossed, Acc, Body, SweepInput, SweepStats};

/// The whole system's mutable arrays for the general sweep.
pub(crate) struct GeneralMut<'a> {
    pub x: &'a mut [Vec2],
    pub v: &'a mut [Vec2],
    pub theta: &'a mut [f64],
    pub omega: &'a mut [f64],
    pub acc: &'a mut [Acc],
    /// Σ pure torques on each disc as second body of its pairs (N·m), zero between steps.
    pub acc_torque: &'a mut [f64],
    pub pairs: &'a mut [ContactState],
    pub pair_model: &'a mut [ModelState],
    pub walls: &'a mut [ContactState],
    pub wall_model: &'a mut [ModelState],
}

/// The law of any model for one disc–disc candidate, a first (its inverse moment of inertia
/// `inv_i_a`, 1/(kg m²)) and b (index `b`, radius `r_b`) second at `x_b`, moving at `v_b`
/// with spin `w_b` (as given: a caller with an image shifts them first). Writes the pair's
/// state (tangential spring, force on a, F_s + D_s) and history slots `h` (with the pure torque
/// on a). Returns the overlap δ (m; negative across an adhesive gap), or `None` when the discs
/// do not interact (history dropped).
#[inline]
#[allow(clippy::too_many_arguments)]
// The entry for a pass over pairs with an image offset (periodic boundaries), which shifts
// the second disc first; the sweep itself calls `pair_law_energy`.
#[allow(dead_code)]
pub(crate) fn pair_law_model(
    inp: &SweepInput,
    a: &Body,
    inv_i_a: f64,
    x_b: Vec2,
    v_b: Vec2,
    w_b: f64,
    r_b: f64,
    b: usize,
    s: &mut ContactState,
    h: &mut ModelState,
) -> Option<f64> {
    pair_law_energy(inp, a, inv_i_a, x_b, v_b, w_b, r_b, b, s, h).map(|x| x.0)
}

/// [`pair_law_model`], returning also the energy stored in the contact's springs (J).
#[inline]
#[allow(clippy::too_many_arguments)]
fn pair_law_energy(
    inp: &SweepInput,
    a: &Body,
    inv_i_a: f64,
    x_b: Vec2,
    v_b: Vec2,
    w_b: f64,
    r_b: f64,
    b: usize,
    s: &mut ContactState,
    h: &mut ModelState,
) -> Option<(f64, f64)> {
    let mat_b = inp.material[b] as usize;
    let pm = inp.table.pair_model(a.mat as usize, mat_b);
    let r_eff = a.r * r_b / (a.r + r_b);
    let da = DiscMotion {
        x: a.x,
        v: a.v,
        w_r: a.w_r,
        r: a.r,
    };
    let db = DiscMotion {
        x: x_b,
        v: v_b,
        w_r: w_b * r_b,
        r: r_b,
    };
    let hit = disc_disc(&da, &db, Vec2::ZERO, Vec2::ZERO, pm.reach(r_eff)).and_then(|k| {
        let pc = inp.table.pair(a.mat as usize, mat_b);
        let m_b = inp.mass[b];
        let (i_a, i_b) = (1.0 / inv_i_a, 1.0 / inp.inv_inertia[b]);
        let bodies = ContactBodies {
            m_eff: a.m * m_b / (a.m + m_b),
            r_eff,
            i_eff: i_a * i_b / (i_a + i_b),
        };
        let f = model_law(
            pc,
            pm,
            &k,
            &bodies,
            inp.law.no_tension,
            inp.dt,
            &mut s.f_s,
            h,
        )?;
        s.force = -f.normal * k.e - f.tangential * k.t; // (P15)
        s.f_t = f.tangential;
        Some((k.overlap, f.elastic))
    });
    if hit.is_none() {
        *s = ContactState::default();
        *h = ModelState::default();
    }
    hit
}

/// The law of any model for wall candidate `q` of disc `i` (a): the wall is a body of infinite
/// radius and mass that does not spin. Returns the force on the disc, F_s + D_s and the pure
/// torque when they interact; records a disc through the wall in `st`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn wall_law_model(
    inp: &SweepInput,
    st: &mut ChunkStats,
    a: &Body,
    inv_i_a: f64,
    i: usize,
    q: usize,
    s: &mut ContactState,
    h: &mut ModelState,
) -> Option<(Vec2, f64, f64, f64)> {
    let w = inp.wall[q] as usize;
    let at = wall_closest_point(inp, w, a.x);
    let pm = inp
        .table
        .pair_model(a.mat as usize, inp.wall_material[w] as usize);
    let da = DiscMotion {
        x: a.x,
        v: a.v,
        w_r: a.w_r,
        r: a.r,
    };
    let mut v_wall = inp.wall_velocity[w];
    if inp.wall_omega[w] != 0.0 {
        // A rotating wall: ω × r at the closest point of the wall, as `sweep::wall_law`.
        let d = at - a.x;
        v_wall += inp.wall_omega[w] * (a.x + d - inp.wall_centre[w]).perp();
    }
    let hit = disc_wall(&da, at, v_wall, pm.reach(a.r)).and_then(|k| {
        if k.overlap > 0.0 {
            // A disc through the wall (see `sweep::wall_crossed`).
            if st.crossed.is_none() && wall_crossed(inp, q, w, a.x) {
                st.crossed = Some((i, w));
            }
            let ratio = k.overlap / a.r;
            if ratio > st.max_overlap_ratio {
                st.max_overlap_ratio = ratio;
                st.worst = i;
            }
        }
        let pc = inp
            .table
            .pair(a.mat as usize, inp.wall_material[w] as usize);
        let bodies = ContactBodies {
            m_eff: a.m,
            r_eff: a.r,
            i_eff: 1.0 / inv_i_a,
        };
        let f = model_law(
            pc,
            pm,
            &k,
            &bodies,
            inp.law.no_tension,
            inp.dt,
            &mut s.f_s,
            h,
        )?;
        s.force = -f.normal * k.e - f.tangential * k.t;
        s.f_t = f.tangential;
        Some((s.force, s.f_t, f.torque, f.elastic))
    });
    if hit.is_none() {
        *s = ContactState::default();
        *h = ModelState::default();
    }
    hit
}

/// Sweeps every disc in order with the general law (`WANT`: also the summary's sums).
pub(crate) fn sweep_general(inp: &SweepInput, m: GeneralMut, want: bool) -> SweepStats {
    if want {
        sweep::<true>(inp, m)
    } else {
        sweep::<false>(inp, m)
    }
}

fn sweep<const WANT: bool>(inp: &SweepInput, m: GeneralMut) -> SweepStats {
    let n = m.x.len();
    let mut st = SweepStats::default();
    for i in 0..n {
        let r = inp.radius[i];
        let inv_i = inp.inv_inertia[i];
        let a = Body {
            x: m.x[i],
            v: m.v[i],
            w_r: m.omega[i] * r,
            r,
            m: inp.mass[i],
            inv_m: inp.inv_mass[i],
            mat: inp.material[i],
        };
        let (mut f_row, mut t_row, mut m_row) = (Vec2::ZERO, 0.0, 0.0);
        for p in inp.first[i] as usize..inp.first[i + 1] as usize {
            let j = inp.j[p] as usize;
            let (s, h) = (&mut m.pairs[p], &mut m.pair_model[p]);
            let (x_b, v_b, w_b, r_b) = (m.x[j], m.v[j], m.omega[j], inp.radius[j]);
            if let Some((overlap, elastic)) =
                pair_law_energy(inp, &a, inv_i, x_b, v_b, w_b, r_b, j, s, h)
            {
                f_row += s.force;
                t_row += s.f_t;
                m_row += h.torque;
                let acc = &mut m.acc[j];
                acc.f -= s.force;
                acc.t += s.f_t;
                m.acc_torque[j] -= h.torque;
                if overlap > 0.0 {
                    let ratio = overlap / r.min(r_b);
                    if ratio > st.pairs.max_overlap_ratio {
                        st.pairs.max_overlap_ratio = ratio;
                        st.pairs.worst = i;
                    }
                }
                if WANT {
                    st.pairs.contacts += 1;
                    st.pairs.elastic += elastic;
                }
            }
        }
        let (mut f_wall, mut t_wall, mut m_wall) = (Vec2::ZERO, 0.0, 0.0);
        for q in inp.wall_first[i] as usize..inp.wall_first[i + 1] as usize {
            let (s, h) = (&mut m.walls[q], &mut m.wall_model[q]);
            if let Some((f, t, torque, elastic)) =
                wall_law_model(inp, &mut st.walls, &a, inv_i, i, q, s, h)
            {
                f_wall += f;
                t_wall += t;
                m_wall += torque;
                if WANT {
                    st.walls.contacts += 1;
                    st.walls.elastic += elastic;
                }
            }
        }
        let sum = std::mem::take(&mut m.acc[i]);
        let pure = std::mem::take(&mut m.acc_torque[i]);
        let force = ((sum.f + f_row) + f_wall) + inp.gravity * a.m;
        let torque = ((sum.t + t_row) + t_wall) * r; // (P15)
                                                     // Added only when present, so that the linear law gives the fast sweep's bits.
        let torque = if pure != 0.0 || m_row != 0.0 || m_wall != 0.0 {
            torque + ((pure + m_row) + m_wall)
        } else {
            torque
        };
        advance::<WANT>(
            inp,
            i,
            &DiscMass::of(inp, i),
            force,
            torque,
            &mut m.x[i],
            &mut m.v[i],
            &mut m.theta[i],
            &mut m.omega[i],
            &mut st.discs,
        );
    }
    st
}
