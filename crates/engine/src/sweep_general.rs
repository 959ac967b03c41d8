//! The general sweep: stages "compute forces" and "integrate" for any contact models
//! ([`crate::contact::model`]), used when some pair of materials has a model other than the
//! paper's linear law (the linear law keeps its fused fast sweep, [`crate::sweep`]).
//!
//! Same order of operations as the fast sweep: one pass over the discs in index order; disc i's
//! row of pairs (i, j > i), each pair's force summed for i and its reaction added to `acc[j]`,
//! then i's wall candidates, then the leapfrog of disc i with
//! `((acc + row sum) + wall sum) + m g` and torque `((acc.t + row) + walls) R + pure torques`.
//! Pure (rolling) torques are summed apart, in `acc_torque`.
//!
//! Threads as in the fast sweep: the discs are cut into blocks of whole chunks, shrinking in
//! work; the pairs of a block's rows whose second disc lies in the next block ("cross pairs")
//! are computed by a task of their own before either block ([`cross_block_general`]), in row
//! order, and each block's sweep reads a cross pair's stored result. Every sum is made in the
//! same order for any cut, so the results are bit-identical for any number of threads.
//!
//! Each contact's law goes through one function per geometry: [`pair_law_model`] (disc–disc,
//! the role of `sweep::pair_law` for any model) and [`wall_law_model`], both computing the
//! kinematics once ([`crate::contact::model::kinematics`]) and calling
//! [`crate::contact::model::law::model_law_for`] with the pair's resolved model. When every
//! disc has one material (one disc–disc pair class, [`PairClass`]) and its sub-models are one
//! of the common choices, the sweep is compiled for that choice (no branch on the model kind and
//! no table look-up per contact; with discs all alike, not even the effective mass and radius
//! per contact); otherwise the choice is read per contact from the pair's table entry.

use crate::contact::model::kinematics::{disc_disc, disc_wall, DiscMotion};
use crate::contact::model::law::{choice_code, model_law_for, ContactBodies, DYNAMIC};
use crate::contact::model::{
    AdhesionModel, ModelChoice, ModelState, NormalModel, PairModel, RollingModel, TangentialModel,
};
use crate::contact::store::ContactState;
use crate::integrate::{advance, DiscMass};
use crate::material::PairCoeffs;
use crate::math::Vec2;
use crate::stats::ChunkStats;
use crate::sweep::{
    cross_tail, wall_closest_point, wall_crossed, Acc, BlockPlan, Body, CrossRead, Kernels,
    SweepInput, SweepStats, DISC_CHUNK, NO_MONO,
};
use std::ops::Range;

/// The disc–disc pair class when every disc has one material, resolved once per sweep: the
/// pair's coefficients and model, and the effective bodies when the discs are all alike.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairClass {
    /// Linear coefficients, friction and cohesion of the pair.
    pub pc: PairCoeffs,
    /// Sub-models and their coefficients.
    pub pm: PairModel,
    /// m*, R*, I* of every pair (discs all alike: one radius, mass and inertia), else `None`.
    pub bodies: Option<ContactBodies>,
    /// How far beyond touching the pair interacts (m), at `bodies`' R* (with `bodies` only).
    pub reach: f64,
}

/// One block's mutable arrays, indexed from the block's first disc, pair and wall candidate.
pub(crate) struct GeneralBlock<'a> {
    pub plan: BlockPlan,
    pub x: &'a mut [Vec2],
    pub v: &'a mut [Vec2],
    pub theta: &'a mut [f64],
    pub omega: &'a mut [f64],
    pub acc: &'a mut [Acc],
    /// Σ pure torques on each disc as second body of its pairs (N·m), zero between steps.
    pub acc_torque: &'a mut [f64],
    pub pairs: &'a mut [ContactState],
    pub pair_model: &'a mut [ModelState],
    /// The pairs' [`crate::contact::store::LiveFlags`].
    pub pair_live: &'a mut [u8],
    pub walls: &'a mut [ContactState],
    pub wall_model: &'a mut [ModelState],
    /// The block's cross pairs' results, in row order: overlap (m) and elastic energy (J)
    /// when they interact (written by [`cross_block_general`] first).
    pub cross: &'a mut [Option<(f64, f64)>],
    /// One entry per chunk of the block.
    pub stats: &'a mut [SweepStats],
}

/// What one block's cross pairs write in the general sweep: the records of its cross rows'
/// pairs, the sums of the discs they reach, and their results.
pub(crate) struct GeneralCrossBlock<'a> {
    pub plan: &'a BlockPlan,
    /// Pair records from pair `pair_at` on (at most the first pair of row `plan.cross_from`).
    pub pairs: &'a mut [ContactState],
    pub pair_model: &'a mut [ModelState],
    /// The pairs' [`crate::contact::store::LiveFlags`], from the same pair on.
    pub pair_live: &'a mut [u8],
    /// The index in the pair list of `pairs[0]`.
    pub pair_at: usize,
    /// Accumulators (force and pure torque) from disc `plan.discs.end` on, at least to
    /// `plan.cross_reach`.
    pub acc: &'a mut [Acc],
    pub acc_torque: &'a mut [f64],
    /// Out: each cross pair's result in row order (`plan.cross_pairs` of them).
    pub out: &'a mut [Option<(f64, f64)>],
}

/// The law of any model for one disc–disc candidate, a first (its inverse moment of inertia
/// `inv_i_a`, 1/(kg m²)) and b (index `b`, radius `r_b`) second at `x_b`, moving at `v_b`
/// with spin `w_b` (as given: a caller with an image shifts them first). Writes the pair's
/// state (tangential spring, force on a, F_s + D_s) and history slots `h` (with the pure torque
/// on a). Returns the overlap δ (m; negative across an adhesive gap), or `None` when the discs
/// do not interact (history dropped).
/// Also returns the energy stored in the contact's springs (J). The entry of the pass over
/// the pairs across a periodic seam (`crate::sweep_images`), which shifts the second disc to
/// its image first; the sweep itself calls `pair_law_energy`.
#[inline]
#[allow(clippy::too_many_arguments)]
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
) -> Option<(f64, f64)> {
    // No flags for the pairs across a seam: a set flag makes the law test the records.
    let mut live = 1;
    pair_law_energy::<DYNAMIC>(
        inp, None, a, inv_i_a, x_b, v_b, w_b, r_b, b, s, h, &mut live,
    )
}

/// [`pair_law_model`], returning also the energy stored in the contact's springs (J), with
/// the choice of sub-models `CODE` ([`choice_code`], or [`DYNAMIC`]); with a `class` its
/// coefficients and bodies are used instead of the table's (`CODE` must then be its choice's
/// code or [`DYNAMIC`]). `live`: the candidate's flag ([`crate::contact::store::LiveFlags`]):
/// with the discs out of range and the flag clear the records are left unread.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_law_energy<const CODE: u8>(
    inp: &SweepInput,
    class: Option<&PairClass>,
    a: &Body,
    inv_i_a: f64,
    x_b: Vec2,
    v_b: Vec2,
    w_b: f64,
    r_b: f64,
    b: usize,
    s: &mut ContactState,
    h: &mut ModelState,
    live: &mut u8,
) -> Option<(f64, f64)> {
    let (pc, pm) = match class {
        Some(c) => (&c.pc, &c.pm),
        None => {
            let mat_b = inp.material[b] as usize;
            (
                inp.table.pair(a.mat as usize, mat_b),
                inp.table.pair_model(a.mat as usize, mat_b),
            )
        }
    };
    let alike = class.and_then(|c| c.bodies.map(|b| (b, c.reach)));
    let (r_eff, reach) = match alike {
        Some((b, reach)) => (b.r_eff, reach),
        None => {
            let r_eff = a.r * r_b / (a.r + r_b);
            let reach = if CODE == DYNAMIC {
                pm.reach(r_eff)
            } else {
                match const { crate::contact::model::law::choice_of_code(CODE).adhesion } {
                    AdhesionModel::None | AdhesionModel::Dmt => 0.0,
                    _ => pm.reach(r_eff),
                }
            };
            (r_eff, reach)
        }
    };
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
    // Straight-line code, no closure: the law inlines into the sweep's compilation.
    let Some(k) = disc_disc(&da, &db, Vec2::ZERO, Vec2::ZERO, reach) else {
        if *live != 0 {
            clear(s, h);
            *live = 0;
        } else {
            debug_assert!(s.is_clear() && h.is_clear(), "a clear flag on a set record");
        }
        return None;
    };
    *live = 1;
    let bodies = match alike {
        Some((b, _)) => b,
        None => {
            let m_b = inp.mass[b];
            let (i_a, i_b) = (1.0 / inv_i_a, 1.0 / inp.inv_inertia[b]);
            ContactBodies {
                m_eff: a.m * m_b / (a.m + m_b),
                r_eff,
                i_eff: i_a * i_b / (i_a + i_b),
            }
        }
    };
    let no_tension = inp.law.no_tension;
    let Some(f) = model_law_for::<CODE>(pc, pm, &k, &bodies, no_tension, inp.dt, &mut s.f_s, h)
    else {
        clear(s, h);
        *live = 0;
        return None;
    };
    s.force = -f.normal * k.e - f.tangential * k.t; // (P15)
    s.f_t = f.tangential;
    Some((k.overlap, f.elastic))
}

/// The effective bodies of a pair of discs alike: radius `r` (m), mass `m` (kg), inverse
/// moment of inertia `inv_i` (1/(kg m²)), with the same operations as per contact (same bits).
pub(crate) fn alike_bodies(r: f64, m: f64, inv_i: f64) -> ContactBodies {
    let i = 1.0 / inv_i;
    ContactBodies {
        m_eff: m * m / (m + m),
        r_eff: r * r / (r + r),
        i_eff: i * i / (i + i),
    }
}

/// The law of any model for wall candidate `q` of disc `i` (a): the wall is a body of infinite
/// radius and mass that does not spin. Returns the force on the disc, F_s + D_s and the pure
/// torque when they interact; records a disc through the wall in `st`.
#[inline(always)]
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
            st.note_ratio(k.overlap / a.r, i);
        }
        let pc = inp
            .table
            .pair(a.mat as usize, inp.wall_material[w] as usize);
        let bodies = ContactBodies {
            m_eff: a.m,
            r_eff: a.r,
            i_eff: 1.0 / inv_i_a,
        };
        let f = model_law_for::<DYNAMIC>(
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
        clear(s, h);
    }
    hit
}

/// Drops a candidate's state and history (the bodies apart), storing only when some bit is
/// set: most candidates stay apart step after step, and their 72 bytes are then read, not
/// written back (the store would double the traffic). The same bits either way, since a state
/// whose bits are all zero is the default one (+0.0 everywhere).
#[inline(always)]
fn clear(s: &mut ContactState, h: &mut ModelState) {
    // Both tested (no short cut): one branch.
    if !s.is_clear() | !h.is_clear() {
        *s = ContactState::default();
        *h = ModelState::default();
    }
}

/// Computes block `b`'s cross pairs in row order (the discs as `d` reads them: the state at
/// the start of the step), storing their records and results and adding their reactions to
/// their second disc's sums, in the compilation the block's sweep uses (`kernels`, and the
/// class's choice of sub-models): the same bits as the sweep would compute for these pairs.
/// Blocks whose cross pairs reach only the next block write disjoint sums and may run in
/// parallel (see the fast sweep's [`crate::sweep::cross_pairs`]).
pub(crate) fn cross_block_general(
    inp: &SweepInput,
    class: Option<&PairClass>,
    d: &CrossRead,
    b: GeneralCrossBlock,
    want: bool,
    kernels: Kernels,
) {
    match kernels {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `cross_general_avx2` needs only that the CPU supports AVX2; a world sets
        // `Kernels::Avx2` only after `Kernels::Avx2.available()` returned true on this machine
        // (`World::new`, `World::set_kernels`).
        Kernels::Avx2 => unsafe { cross_general_avx2(inp, class, d, b, want) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, with `Kernels::Avx512.available()` (AVX-512 F and VL detected).
        Kernels::Avx512 => unsafe { cross_general_avx512(inp, class, d, b, want) },
        _ => cross_choice(inp, class, d, b, want),
    }
}

/// [`cross_choice`] compiled with AVX-512 F and VL enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
fn cross_general_avx512(
    inp: &SweepInput,
    class: Option<&PairClass>,
    d: &CrossRead,
    b: GeneralCrossBlock,
    want: bool,
) {
    cross_choice(inp, class, d, b, want);
}

/// [`cross_choice`] compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cross_general_avx2(
    inp: &SweepInput,
    class: Option<&PairClass>,
    d: &CrossRead,
    b: GeneralCrossBlock,
    want: bool,
) {
    cross_choice(inp, class, d, b, want);
}

/// The cross pairs compiled for the class's choice of sub-models, as [`general_choice`] picks
/// the sweep's.
#[inline(always)]
fn cross_choice(
    inp: &SweepInput,
    class: Option<&PairClass>,
    d: &CrossRead,
    b: GeneralCrossBlock,
    want: bool,
) {
    let code = match (class, want) {
        (Some(c), false) => choice_code(c.pm.choice),
        _ => DYNAMIC,
    };
    match code {
        HM => cross_rows::<HM>(inp, class, d, b),
        HM_CT => cross_rows::<HM_CT>(inp, class, d, b),
        HM_EPSD => cross_rows::<HM_EPSD>(inp, class, d, b),
        HL => cross_rows::<HL>(inp, class, d, b),
        HL_CT => cross_rows::<HL_CT>(inp, class, d, b),
        HL_EPSD => cross_rows::<HL_EPSD>(inp, class, d, b),
        _ => cross_rows::<DYNAMIC>(inp, class, d, b),
    }
}

/// The cross pairs of one block's rows, in row order, with the choice `CODE`.
#[inline(always)]
fn cross_rows<const CODE: u8>(
    inp: &SweepInput,
    class: Option<&PairClass>,
    d: &CrossRead,
    b: GeneralCrossBlock,
) {
    let plan = b.plan;
    let end = plan.discs.end;
    let p_base = b.pair_at;
    let mut k = 0;
    for i in plan.cross_from..end {
        let tail = cross_tail(inp, i, end);
        if tail.is_empty() {
            continue;
        }
        let r = inp.radius[i];
        let a = Body {
            x: d.x[i - d.at],
            v: d.v[i - d.at],
            w_r: d.omega[i - d.at] * r,
            r,
            m: inp.mass[i],
            inv_m: inp.inv_mass[i],
            mat: inp.material[i],
        };
        let inv_i = inp.inv_inertia[i];
        for p in tail {
            let j = inp.j[p] as usize;
            let q = p - p_base;
            let (s, h) = (&mut b.pairs[q], &mut b.pair_model[q]);
            let live = &mut b.pair_live[q];
            let l = j - d.at_b;
            let (x_b, v_b, w_b, r_b) = (d.x_b[l], d.v_b[l], d.omega_b[l], inp.radius[j]);
            let hit =
                pair_law_energy::<CODE>(inp, class, &a, inv_i, x_b, v_b, w_b, r_b, j, s, h, live);
            if hit.is_some() {
                let acc = &mut b.acc[j - end];
                acc.f -= s.force;
                acc.t += s.f_t;
                b.acc_torque[j - end] -= h.torque;
            }
            b.out[k] = hit;
            k += 1;
        }
    }
}

/// The compile-time choices of the sweep: the common models of one pair class. Any other
/// choice (adhesion, several materials) runs with the choice read per contact.
const HM: u8 = choice_code(ModelChoice {
    normal: NormalModel::Hertz,
    tangential: TangentialModel::Mindlin,
    rolling: RollingModel::None,
    adhesion: AdhesionModel::None,
});
const HM_CT: u8 = choice_code(ModelChoice {
    rolling: RollingModel::ConstantTorque,
    ..choice_of(HM)
});
const HM_EPSD: u8 = choice_code(ModelChoice {
    rolling: RollingModel::Epsd,
    ..choice_of(HM)
});
const HL: u8 = choice_code(ModelChoice {
    tangential: TangentialModel::LinearHistory,
    ..choice_of(HM)
});
const HL_CT: u8 = choice_code(ModelChoice {
    rolling: RollingModel::ConstantTorque,
    ..choice_of(HL)
});
const HL_EPSD: u8 = choice_code(ModelChoice {
    rolling: RollingModel::Epsd,
    ..choice_of(HL)
});

const fn choice_of(code: u8) -> ModelChoice {
    crate::contact::model::law::choice_of_code(code)
}

/// Sweeps one block with the general law (`want`: also the summary's sums); `class`: the one
/// disc–disc pair class, if every disc has one material. `kernels`: the compilation, as for
/// the fast sweep (only ever one that is [`Kernels::available`]; all give the same bits).
pub(crate) fn sweep_general_block(
    inp: &SweepInput,
    class: Option<&PairClass>,
    b: GeneralBlock,
    want: bool,
    kernels: Kernels,
) {
    match kernels {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `general_avx2` needs only that the CPU supports AVX2; a world sets
        // `Kernels::Avx2` only after `Kernels::Avx2.available()` (`is_x86_feature_detected!`)
        // returned true on this machine (`World::new`, `World::set_kernels`).
        Kernels::Avx2 => unsafe { general_avx2(inp, class, b, want) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, with `Kernels::Avx512.available()` (AVX-512 F and VL detected).
        Kernels::Avx512 => unsafe { general_avx512(inp, class, b, want) },
        _ => general_choice(inp, class, b, want),
    }
}

/// [`general_choice`] compiled with AVX-512 F and VL enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
fn general_avx512(inp: &SweepInput, class: Option<&PairClass>, b: GeneralBlock, want: bool) {
    general_choice(inp, class, b, want);
}

/// [`general_choice`] compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn general_avx2(inp: &SweepInput, class: Option<&PairClass>, b: GeneralBlock, want: bool) {
    general_choice(inp, class, b, want);
}

/// The sweep compiled for the class's choice of sub-models where it is one of the common ones.
#[inline(always)]
fn general_choice(inp: &SweepInput, class: Option<&PairClass>, b: GeneralBlock, want: bool) {
    // The summary's steps (rare) read the choice per contact: the same bits.
    let code = match (class, want) {
        (Some(c), false) => choice_code(c.pm.choice),
        _ => DYNAMIC,
    };
    // Discs all alike (`inp.mono`, with the class's effective bodies): no per-disc loads.
    let mono = inp.mono.is_some() && class.is_some_and(|c| c.bodies.is_some());
    match (want, code) {
        (true, _) => sweep::<true, DYNAMIC, false>(inp, class, b),
        (false, HM) => sweep_mono::<HM>(mono, inp, class, b),
        (false, HM_CT) => sweep_mono::<HM_CT>(mono, inp, class, b),
        (false, HM_EPSD) => sweep_mono::<HM_EPSD>(mono, inp, class, b),
        (false, HL) => sweep_mono::<HL>(mono, inp, class, b),
        (false, HL_CT) => sweep_mono::<HL_CT>(mono, inp, class, b),
        (false, HL_EPSD) => sweep_mono::<HL_EPSD>(mono, inp, class, b),
        (false, _) => sweep::<false, DYNAMIC, false>(inp, class, b),
    }
}

/// The sweep for the choice `CODE` (not the summary's), compiled for discs all alike or not.
#[inline(always)]
fn sweep_mono<const CODE: u8>(
    mono: bool,
    inp: &SweepInput,
    class: Option<&PairClass>,
    b: GeneralBlock,
) {
    if mono {
        sweep::<false, CODE, true>(inp, class, b)
    } else {
        sweep::<false, CODE, false>(inp, class, b)
    }
}

/// The sweep of one block. `MONO`: the discs are all alike (`inp.mono` set, free, one radius,
/// mass, inertia and material; the class's bodies), so their shared values replace the per-disc
/// arrays — the same values, so the same bits.
#[inline(always)]
fn sweep<const WANT: bool, const CODE: u8, const MONO: bool>(
    inp: &SweepInput,
    class: Option<&PairClass>,
    b: GeneralBlock,
) {
    let mono = inp.mono.unwrap_or(NO_MONO);
    // Without rolling resistance the law leaves the pure torque +0.0 after every contact, and
    // x − (+0.0) and x + (+0.0) are x: its sums can be left out (the same bits).
    let rolls = CODE == DYNAMIC
        || !matches!(
            crate::contact::model::law::choice_of_code(CODE).rolling,
            RollingModel::None
        );
    let Range { start: i0, end: i1 } = b.plan.discs.clone();
    let nd = i1 - i0;
    let (x, v) = (&mut b.x[..nd], &mut b.v[..nd]);
    let (theta, omega) = (&mut b.theta[..nd], &mut b.omega[..nd]);
    let (acc, acc_torque) = (&mut b.acc[..nd], &mut b.acc_torque[..nd]);
    let first = &inp.first[i0..=i1];
    let wall_first = &inp.wall_first[i0..=i1];
    let (p_base, w_base) = (first[0] as usize, wall_first[0] as usize);
    let cross_from = b.plan.cross_from - i0;
    let mut next_cross = 0usize;
    for (c, out) in b.stats.iter_mut().enumerate() {
        let (c0, c1) = (c * DISC_CHUNK, ((c + 1) * DISC_CHUNK).min(nd));
        // The chunk's sums apart (not one `SweepStats`): only the walls' are handed out of
        // line, the others can stay in registers.
        let (mut st_pairs, mut st_walls) = (ChunkStats::default(), ChunkStats::default());
        let mut st_discs = ChunkStats::default();
        // The overlap of `st_pairs`' largest ratio, with `MONO` (see `RowSums::add`).
        let mut best = 0.0;
        for li in c0..c1 {
            let i = i0 + li;
            let r = if MONO { mono.r } else { inp.radius[i] };
            let inv_i = if MONO {
                mono.inv_inertia
            } else {
                inp.inv_inertia[i]
            };
            let a = Body {
                x: x[li],
                v: v[li],
                w_r: omega[li] * r,
                r,
                m: if MONO { mono.m } else { inp.mass[i] },
                inv_m: if MONO { 1.0 } else { inp.inv_mass[i] }, // never read with MONO
                mat: if MONO { mono.mat } else { inp.material[i] },
            };
            let mut row = RowSums::default();
            let (p0, p1) = (first[li] as usize, first[li + 1] as usize);
            let js = &inp.j[p0..p1];
            let states = &mut b.pairs[p0 - p_base..p1 - p_base];
            let models = &mut b.pair_model[p0 - p_base..p1 - p_base];
            let lives = &mut b.pair_live[p0 - p_base..p1 - p_base];
            // The row's pairs within the block, then (j sorted) those computed before.
            let n_in = if li >= cross_from {
                js.partition_point(|&j| (j as usize) < i1)
            } else {
                js.len()
            };
            // Zipped, not indexed: no bounds check per candidate on its records and flag.
            let records = states
                .iter_mut()
                .zip(models.iter_mut())
                .zip(lives.iter_mut());
            for (k, (&j, ((s, h), live))) in js.iter().zip(records).enumerate() {
                let j = j as usize;
                let r_b = if MONO { mono.r } else { inp.radius[j] };
                let hit = if k < n_in {
                    let lj = j - i0;
                    let (x_b, v_b, w_b) = (x[lj], v[lj], omega[lj]);
                    let hit = pair_law_energy::<CODE>(
                        inp, class, &a, inv_i, x_b, v_b, w_b, r_b, j, s, h, live,
                    );
                    if hit.is_some() {
                        let acc = &mut acc[lj];
                        acc.f -= s.force;
                        acc.t += s.f_t;
                        if rolls {
                            acc_torque[lj] -= h.torque;
                        }
                    }
                    hit
                } else {
                    next_cross += 1;
                    b.cross[next_cross - 1]
                };
                row.add::<WANT, MONO>(&mut st_pairs, &mut best, hit, s, h, rolls, r.min(r_b), i);
            }
            let RowSums {
                f: f_row,
                t: t_row,
                m: m_row,
            } = row;
            let (w0, w1) = (
                wall_first[li] as usize - w_base,
                wall_first[li + 1] as usize - w_base,
            );
            let (f_wall, t_wall, m_wall) = if w0 == w1 {
                (Vec2::ZERO, 0.0, 0.0)
            } else {
                let (s, h) = (&mut b.walls[w0..w1], &mut b.wall_model[w0..w1]);
                wall_sums::<WANT>(inp, &mut st_walls, &a, inv_i, i, w0 + w_base, s, h)
            };
            let sum = std::mem::take(&mut acc[li]);
            let weight = if MONO { mono.weight } else { inp.gravity * a.m };
            let force = ((sum.f + f_row) + f_wall) + weight;
            let torque = ((sum.t + t_row) + t_wall) * r; // (P15)

            // Pure torques added only when present, so that the linear law gives the fast
            // sweep's bits.
            let torque = if rolls {
                let pure = std::mem::take(&mut acc_torque[li]);
                if pure != 0.0 || m_row != 0.0 || m_wall != 0.0 {
                    torque + ((pure + m_row) + m_wall)
                } else {
                    torque
                }
            } else {
                // Without rolling every disc–disc pure torque is +0.0, so `acc_torque` stays
                // all +0.0 (nothing to take) and m_row is +0.0: ((±0 + 0) + m_wall) is m_wall
                // whenever m_wall != 0 (the walls may roll: their pairs read the table).
                debug_assert!(acc_torque[li] == 0.0, "a pure torque without rolling");
                if m_wall != 0.0 {
                    torque + m_wall
                } else {
                    torque
                }
            };
            advance::<WANT>(
                inp,
                i,
                &if MONO {
                    mono.disc_mass()
                } else {
                    DiscMass::of(inp, i)
                },
                force,
                torque,
                &mut x[li],
                &mut v[li],
                &mut theta[li],
                &mut omega[li],
                &mut st_discs,
            );
        }
        *out = SweepStats {
            pairs: st_pairs,
            walls: st_walls,
            discs: st_discs,
        };
    }
}

/// The sums of one disc's row of pairs: force and F_s + D_s on the disc (N), pure torque
/// (N·m).
#[derive(Default)]
struct RowSums {
    f: Vec2,
    t: f64,
    m: f64,
}

impl RowSums {
    /// Adds a pair's result `hit` (its records `s`, `h`) for disc `i`, and its overlap
    /// relative to `r_min` (m, the smaller radius) to the chunk's record `st`; `MONO`: `r_min`
    /// is the same for every pair, and `best` the overlap (m) of `st`'s largest ratio (0 for
    /// none).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add<const WANT: bool, const MONO: bool>(
        &mut self,
        st: &mut ChunkStats,
        best: &mut f64,
        hit: Option<(f64, f64)>,
        s: &ContactState,
        h: &ModelState,
        rolls: bool,
        r_min: f64,
        i: usize,
    ) {
        let Some((overlap, elastic)) = hit else {
            return;
        };
        self.f += s.force;
        self.t += s.f_t;
        if rolls {
            self.m += h.torque;
        } else {
            // Every disc–disc pure torque is +0.0 without rolling (the cross pairs' too: one
            // pair class), so the sum stays +0.0.
            debug_assert!(h.torque.to_bits() == 0, "a pure torque without rolling");
        }
        if MONO {
            // One radius: the ratio fl(δ / r) is a non-decreasing function of δ, so it can
            // only be a new largest when δ exceeds the overlap `best` of the largest so far
            // (kept with fl(best / r) = the largest ratio): the division is left out for the
            // others, with the same largest ratio and disc (the first of equal ratios).
            if overlap > *best {
                st.note_ratio(overlap / r_min, i);
                *best = overlap;
            }
            if WANT {
                st.contacts += 1;
                st.elastic += elastic;
            }
        } else {
            st.note_pair(overlap, r_min, i, elastic, WANT);
        }
    }
}

/// The wall candidates of disc `i` (a), the first at `q0` in the list, with their records `s`,
/// `h`: the sums of their forces on the disc, of F_s + D_s and of pure torques. Out of line:
/// few discs have wall candidates, and the sweep's loop keeps its registers.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn wall_sums<const WANT: bool>(
    inp: &SweepInput,
    st: &mut ChunkStats,
    a: &Body,
    inv_i: f64,
    i: usize,
    q0: usize,
    s: &mut [ContactState],
    h: &mut [ModelState],
) -> (Vec2, f64, f64) {
    let (mut f_wall, mut t_wall, mut m_wall) = (Vec2::ZERO, 0.0, 0.0);
    for (k, (s, h)) in s.iter_mut().zip(h.iter_mut()).enumerate() {
        if let Some((f, t, torque, elastic)) = wall_law_model(inp, st, a, inv_i, i, q0 + k, s, h) {
            f_wall += f;
            t_wall += t;
            m_wall += torque;
            if WANT {
                st.contacts += 1;
                st.elastic += elastic;
            }
        }
    }
    (f_wall, t_wall, m_wall)
}
