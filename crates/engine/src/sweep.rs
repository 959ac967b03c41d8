//! Stages "compute forces" and "integrate", fused into one sweep over the discs.
//!
//! Disc i's candidate pairs (i, j > i) are its row of the pair list, and every pair (h, i) with
//! h < i lies in an earlier row. So once row i and disc i's wall candidates are done, every
//! force on disc i is known: the sweep advances disc i right away (P18–P20, P33–P34) and never
//! reads it again in this step. Each disc's data is loaded once per step and the pair forces
//! are summed while they are in registers.
//!
//! The force of a pair on its second disc j goes into an accumulator `acc[j]`, in row order
//! (ascending i); the first disc sums its row in the row's order. Disc i's total is
//! `((acc[i] + row sum) + wall sum) + m g`, each partial sum starting from zero.
//!
//! Threads: the discs are cut into blocks of whole chunks (a chunk is `DISC_CHUNK` discs).
//! Pairs whose second disc lies in a later block ("cross pairs") are computed first, in row
//! order, and their forces added to `acc[j]`; their first disc lies in an earlier block, so in
//! row order they come before every contribution from j's own block. When each block's cross
//! pairs reach only the next block (the usual case: a block is far longer than a row's reach),
//! the blocks' cross pairs write disjoint accumulators: each cut's are a task of the blocks'
//! parallel region, and a block starts once the cuts on either side of it are done (the world's
//! `pipelined_sweep`); otherwise they are computed first, block by block on one thread. The
//! blocks sweep in parallel, taken one at a time by the threads (the later the smaller), reading
//! a cross pair's stored force instead of computing it. Every sum is thus made in the same order
//! for any cut, one block being the serial sweep, and the results are bit-identical for any
//! number of threads.

use std::ops::Range;

use crate::contact::cundall_strack::{
    contact_force, elastic_energy, law, ContactCoeffs, LawOptions,
};
use crate::contact::geometry::{closest_point_on_segment, tangent, ArcGeometry};
use crate::contact::store::{side_of, ContactState};
use crate::integrate::{advance, DiscMass};
use crate::lanes::LaneLaw;
use crate::material::MaterialTable;
use crate::math::{fmin, Vec2};
use crate::stats::ChunkStats;
use crate::threads::{map_items, Threads};

/// Discs per chunk: the unit of the per-chunk sums and of the cut into blocks. Fixed, so that
/// sums do not depend on the thread count.
pub(crate) const DISC_CHUNK: usize = 1024;

/// Forces on a disc as the second disc of its pairs, summed in row order (N, and N for the
/// tangential force whose torque is R·Σ).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Acc {
    /// Σ −force of the pairs (h, i), h < i (N).
    pub f: Vec2,
    /// Σ (F_s + D_s) of those pairs (N).
    pub t: f64,
}

/// The sums of one chunk: its pairs (rows), its wall candidates and its discs.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SweepStats {
    pub pairs: ChunkStats,
    pub walls: ChunkStats,
    pub discs: ChunkStats,
}

/// What the sweep reads and does not change.
pub(crate) struct SweepInput<'a> {
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub material: &'a [u16],
    pub x_build: &'a [Vec2],
    /// Pair list rows and second discs.
    pub first: &'a [u32],
    pub j: &'a [u32],
    /// Wall candidates: rows, wall index, side at appearance.
    pub wall_first: &'a [u32],
    pub wall: &'a [u16],
    pub wall_side: &'a [i8],
    pub wall_p: &'a [Vec2],
    pub wall_q: &'a [Vec2],
    pub wall_velocity: &'a [Vec2],
    /// Angular velocity (rad/s) and centre of rotation (m) of each wall (see `walls.rs`).
    pub wall_omega: &'a [f64],
    pub wall_centre: &'a [Vec2],
    pub wall_material: &'a [u16],
    /// The geometry of each arc wall (`None` for a segment), read only when `arcs` is set.
    pub wall_arc: &'a [Option<ArcGeometry>],
    /// Whether any wall is an arc.
    pub arcs: bool,
    pub table: &'a MaterialTable,
    pub law: LawOptions,
    /// Overlap ratios above this are always recorded (the diagnosis limit).
    pub overlap_limit: f64,
    /// `overlap_limit` × the smallest radius (m): a pair whose overlap is below this cannot be
    /// past the limit, so its ratio need not be computed.
    pub overlap_floor: f64,
    /// The disc–disc coefficients when they are the same for every pair.
    pub uniform: Option<ContactCoeffs>,
    /// The discs' shared size and mass when they are all alike (and `uniform` is set); with
    /// `held_uniform`, the free discs' (held discs then only share the radius and material).
    pub mono: Option<Mono>,
    /// With `mono`, when some discs are held (fixed or driven) and numbered after every free
    /// disc: see [`HeldLast`].
    pub held: Option<HeldLast>,
    /// Whether the AVX-512 compilation may compute the law in eight-lane groups where it
    /// applies ([`crate::lanes`]; same bits either way).
    pub lanes: bool,
    pub gravity: Vec2,
    /// (1 − αΔt/2)/(1 + αΔt/2)
    pub keep: f64,
    /// Δt/(1 + αΔt/2)
    pub kick: f64,
    pub dt: f64,
}

/// Held (fixed or driven) discs numbered after every free disc, all of one radius and material
/// with the free ones: the monodisperse compilation then serves them. A free disc's partners
/// (sorted) are its free ones, then its held ones; a held disc has none after it (held discs
/// never touch each other), and the sweep neither advances it (a fixed disc stays, a driven
/// one is placed by its wall) nor reads its sums.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HeldLast {
    /// Index of the first held disc.
    pub from: usize,
    /// The coefficients of a free and a held disc: the dashpots see the free disc's mass
    /// alone, as a wall's (`uniform` holds those of two free discs).
    pub coeffs: ContactCoeffs,
}

/// How a block is cut, fixed between neighbour-list builds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct BlockPlan {
    /// The block's discs (whole chunks).
    pub discs: Range<usize>,
    /// First row of the block that has a pair reaching a later block (`discs.end` if none).
    pub cross_from: usize,
    /// How many cross pairs the block's rows have.
    pub cross_pairs: usize,
    /// One past the last disc a cross pair of the block reaches (`discs.end` if none).
    pub cross_reach: usize,
}

/// What every disc shares when all are alike (one radius, one mass, one material): the sweep
/// then reads these instead of the per-disc arrays. Each value is the one the general sweep
/// computes per disc, so both give the same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mono {
    /// Radius R (m).
    pub r: f64,
    /// Mass m (kg).
    pub m: f64,
    /// 1/I (1/(kg m²)).
    pub inv_inertia: f64,
    /// Material index.
    pub mat: u16,
    /// Δt/(1 + αΔt/2) × 1/m (s/kg), the leapfrog's factor on the force.
    pub kick_m: f64,
    /// Δt/(1 + αΔt/2) × 1/I (s/(kg m²)), its factor on the torque.
    pub kick_i: f64,
    /// m g (N).
    pub weight: Vec2,
}

impl Mono {
    /// The shared values for discs of radius `r`, mass `m`, inverse mass and inertia
    /// `inv_m`, `inv_i` and material `mat`, with the leapfrog factor `kick` and gravity `g`.
    pub fn new(r: f64, m: f64, inv_m: f64, inv_i: f64, mat: u16, kick: f64, g: Vec2) -> Self {
        Self {
            r,
            m,
            inv_inertia: inv_i,
            mat,
            kick_m: kick * inv_m,
            kick_i: kick * inv_i,
            weight: g * m,
        }
    }

    /// The mass terms of the leapfrog, as [`DiscMass::of`] gives them for each disc.
    #[inline(always)]
    pub fn disc_mass(&self) -> DiscMass {
        DiscMass {
            m: self.m,
            inv_inertia: self.inv_inertia,
            kick_m: self.kick_m,
            kick_i: self.kick_i,
        }
    }
}

/// Placeholder where the discs are not all alike (never read).
pub(crate) const NO_MONO: Mono = Mono {
    r: 0.0,
    m: 0.0,
    inv_inertia: 0.0,
    mat: 0,
    kick_m: 0.0,
    kick_i: 0.0,
    weight: Vec2::ZERO,
};

/// Relative cost of the sweep's parts, in units of a candidate pair that does not touch
/// (about 20 instructions): a disc (row set-up, walls, leapfrog, about 100 instructions) and
/// the extra of a touching pair. The law adds about 95 instructions, but with its square root
/// and division it overlaps with other work; 2 is the weight that timed the two blocks of the
/// dense case equal on two threads (5 made the touching block 10 % faster, 0 10 % slower).
const WORK_DISC: u64 = 5;
const WORK_TOUCHING: u64 = 2;

/// The work of the sweep up to each chunk (len = chunks + 1), from the candidates, the discs
/// and which candidates touch now (`x`, `radius`): a block of touching discs costs several
/// times a block of falling ones. Each chunk's work on `pool`'s threads (whole numbers: the
/// same sums whatever the thread count).
pub(crate) fn chunk_work(
    first: &[u32],
    j: &[u32],
    x: &[Vec2],
    radius: &[f64],
    pool: Option<&Threads>,
) -> Vec<u64> {
    let n = x.len();
    let chunks = n.div_ceil(DISC_CHUNK);
    let one = |c: usize| -> u64 {
        (c * DISC_CHUNK..((c + 1) * DISC_CHUNK).min(n))
            .map(|i| {
                let row = first[i] as usize..first[i + 1] as usize;
                let touching = j[row.clone()]
                    .iter()
                    .filter(|&&b| {
                        let touch = radius[i] + radius[b as usize];
                        (x[b as usize] - x[i]).length_squared() < touch * touch
                    })
                    .count() as u64;
                WORK_DISC + row.len() as u64 + WORK_TOUCHING * touching
            })
            .sum()
    };
    let sums = map_items(pool, chunks, one);
    let mut work = Vec::with_capacity(chunks + 1);
    work.push(0);
    let mut sum = 0;
    for s in sums {
        sum += s;
        work.push(sum);
    }
    work
}

/// Cuts `n` discs into at most `blocks` blocks of whole chunks, block b (from 0) taking a share
/// of the work (`work`, from [`chunk_work`]) proportional to `shrink`^b — about equal shares
/// with `shrink` = 1, each block smaller than the one before below 1 — and finds each block's
/// first row with a cross pair. Threads take the blocks in order, so with shrinking blocks the
/// last ones taken are the smallest: a thread the host slowed down leaves the other less to
/// wait for at the end (guided self-scheduling), for the same number of cuts.
pub(crate) fn plan_blocks(
    first: &[u32],
    j: &[u32],
    n: usize,
    blocks: usize,
    shrink: f64,
    work: &[u64],
) -> Vec<BlockPlan> {
    let chunks = n.div_ceil(DISC_CHUNK);
    let blocks = blocks.clamp(1, chunks.max(1));
    let work = |c: usize| work[c] as usize;
    let total = work(chunks);
    // The work before block b's start, as a fraction of the total.
    let weights: Vec<f64> = (0..blocks).map(|b| shrink.powi(b as i32)).collect();
    let all: f64 = weights.iter().sum();
    let mut before = 0.0;
    let mut cuts = vec![0usize];
    for w in &weights[..blocks - 1] {
        before += w;
        let target = (total as f64 * (before / all)) as usize;
        // First chunk boundary at or past the target, after the previous cut.
        let prev = *cuts.last().unwrap_or(&0);
        let c = (prev + 1..chunks)
            .find(|&c| work(c) >= target)
            .unwrap_or(chunks);
        if c < chunks {
            cuts.push(c);
        }
    }
    cuts.push(chunks);
    cuts.dedup();
    cuts.windows(2)
        .map(|w| {
            let discs = (w[0] * DISC_CHUNK).min(n)..(w[1] * DISC_CHUNK).min(n);
            let end = discs.end;
            let cross_from = discs
                .clone()
                .find(|&i| {
                    let (a, b) = (first[i] as usize, first[i + 1] as usize);
                    b > a && j[b - 1] as usize >= end
                })
                .unwrap_or(end);
            let (mut cross_pairs, mut cross_reach) = (0, end);
            for i in cross_from..end {
                let js = &j[first[i] as usize..first[i + 1] as usize];
                let n_in = js.partition_point(|&b| (b as usize) < end);
                cross_pairs += js.len() - n_in;
                cross_reach = js
                    .last()
                    .map_or(cross_reach, |&b| cross_reach.max(b as usize + 1));
            }
            BlockPlan {
                discs,
                cross_from,
                cross_pairs,
                cross_reach,
            }
        })
        .collect()
}

/// A disc as the law sees it.
#[derive(Clone, Copy)]
pub(crate) struct Body {
    pub x: Vec2,
    pub v: Vec2,
    /// ω R (m/s).
    pub w_r: f64,
    pub r: f64,
    pub m: f64,
    /// 1/m (1/kg): 0 for a held (fixed or driven) disc. Read only without shared coefficients.
    pub inv_m: f64,
    pub mat: u16,
}

/// The mass the dashpots of a pair see (kg): m_a m_b/(m_a + m_b), or the free disc's mass when
/// the other is held (inverse mass 0: a body of infinite mass, as a wall).
#[inline(always)]
pub(crate) fn reduced_mass(m_a: f64, inv_a: f64, m_b: f64, inv_b: f64) -> f64 {
    if inv_b == 0.0 {
        m_a
    } else if inv_a == 0.0 {
        m_b
    } else {
        m_a * m_b / (m_a + m_b)
    }
}

/// The disc–disc law (P2–P15, P23–P25) for one candidate, a first and b (radius `r_b`) second;
/// writes the pair's history and force. Returns the overlap δ (m), or −1 when the discs do not
/// touch (history dropped). `INC`: incremental normal force; `UNI`: the coefficients are
/// `uni` for every pair (`inp.uniform`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_law<const INC: bool, const UNI: bool>(
    inp: &SweepInput,
    uni: &ContactCoeffs,
    a: &Body,
    x_b: Vec2,
    v_b: Vec2,
    w_b: f64,
    r_b: f64,
    b: usize,
    s: &mut ContactState,
    f_n: &mut f64,
) -> f64 {
    let d = x_b - a.x;
    let dist2 = d.length_squared();
    let touch = a.r + r_b;
    if dist2 >= touch * touch {
        *s = ContactState::default(); // separated: history dropped
        if INC {
            *f_n = 0.0;
        }
        return -1.0;
    }
    let [dist, inv] = distance(dist2);
    let e = d * inv; // (P3), from a to b
    let t = tangent(e); // (P4)
    let overlap = touch - dist; // (P2)
    let dv = a.v - v_b;
    let v_n = dv.dot(e); // (P6)
    let v_s = dv.dot(t) - (a.w_r + w_b * r_b); // (P7)
    let c = if UNI {
        *uni
    } else {
        let pc = inp.table.pair(a.mat as usize, inp.material[b] as usize);
        let beta = if pc.zeta_factor == 0.0 {
            pc.beta
        } else {
            pc.beta_for(reduced_mass(a.m, a.inv_m, inp.mass[b], inp.inv_mass[b]))
        };
        pc.with_beta(beta)
    };
    let mut spring_n = if INC { *f_n } else { 0.0 };
    let f = law::<INC>(
        overlap,
        v_n,
        v_s,
        &c,
        inp.law.no_tension,
        inp.dt,
        &mut s.f_s,
        &mut spring_n,
    );
    if INC {
        *f_n = spring_n;
    }
    s.force = -f.normal * e - f.tangential * t; // (P15)
    s.f_t = f.tangential;
    overlap
}

/// The distance |x_b − x_a| and its inverse (m, 1/m) from its square. The inverse is |d|/|d|²
/// rather than 1/|d|, so that the square root and the division need not wait for each other.
#[inline(always)]
fn distance(dist2: f64) -> [f64; 2] {
    let dist = dist2.sqrt();
    [dist, dist * (1.0 / dist2)]
}

/// Adds a touching pair (b of radius `r_b` second) to its chunk's sums.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_stats<const WANT: bool>(
    inp: &SweepInput,
    st: &mut ChunkStats,
    a: &Body,
    b: usize,
    r_b: f64,
    overlap: f64,
    f_s: f64,
    disc: usize,
) {
    if WANT {
        overlap_record_all(st, a.r, r_b, overlap, disc);
    } else {
        overlap_record(inp, st, a.r, r_b, overlap, disc);
    }
    if WANT {
        let (k_n, k_s) = match inp.uniform {
            Some(c) => (c.k_n, c.k_s),
            None => {
                let pc = inp.table.pair(a.mat as usize, inp.material[b] as usize);
                (pc.k_n, pc.k_s)
            }
        };
        st.contacts += 1;
        st.elastic += elastic_energy(overlap, f_s, k_n, k_s);
    }
}

/// Records a pair's overlap ratio (discs of radii `r_a`, `r_b`; `disc` the first) if it is past
/// the diagnosis limit and the largest so far.
#[inline(always)]
fn overlap_record(
    inp: &SweepInput,
    st: &mut ChunkStats,
    r_a: f64,
    r_b: f64,
    overlap: f64,
    disc: usize,
) {
    if overlap > inp.overlap_floor {
        let r_min = fmin(r_a, r_b);
        let ratio = overlap / r_min;
        if ratio > st.max_overlap_ratio && overlap > inp.overlap_limit * r_min {
            st.max_overlap_ratio = ratio;
            st.worst = disc;
        }
    }
}

/// Records a pair's overlap ratio if it is the largest so far (summary steps).
#[inline(always)]
fn overlap_record_all(st: &mut ChunkStats, r_a: f64, r_b: f64, overlap: f64, disc: usize) {
    st.note_ratio(overlap / fmin(r_a, r_b), disc);
}

/// Placeholder coefficients where none are shared (never used for a force).
pub(crate) const NO_COEFFS: ContactCoeffs = ContactCoeffs {
    k_n: 0.0,
    k_s: 0.0,
    c_n: 0.0,
    c_s: 0.0,
    friction: 0.0,
    cohesion: 0.0,
};

/// The closest point of wall `w` to `x` (m): the one place where the shape of a wall matters
/// to the law (a segment, or an arc when any wall is one).
#[inline(always)]
pub(crate) fn wall_closest_point(inp: &SweepInput, w: usize, x: Vec2) -> Vec2 {
    if inp.arcs {
        if let Some(arc) = &inp.wall_arc[w] {
            return arc.closest_point(x);
        }
    }
    closest_point_on_segment(x, inp.wall_p[w], inp.wall_q[w])
}

/// Whether a disc centred at `x` touching wall `w` (candidate `q`) has passed through it: for a
/// segment, its centre changed sides within the segment since the candidate appeared; for an
/// arc (one-sided), its centre lies on the untouched side of the circle within the span.
#[inline(always)]
pub(crate) fn wall_crossed(inp: &SweepInput, q: usize, w: usize, x: Vec2) -> bool {
    if inp.arcs {
        if let Some(arc) = &inp.wall_arc[w] {
            return arc.side(x) < 0 && arc.within(x);
        }
    }
    let (p, pq) = (inp.wall_p[w], inp.wall_q[w]);
    let side = side_of(x, p, pq);
    let along = (x - p).dot(pq - p);
    let was = inp.wall_side[q];
    was != 0 && side != 0 && side != was && along > 0.0 && along < (pq - p).length_squared()
}

/// The disc–wall law for candidate `q` of disc `i`: the wall is body b with its velocity (plus
/// ω × r at the contact point for a rotating wall) and infinite mass (spec §3, "Decision — walls"). Returns the force on the disc and
/// F_s + D_s when touching.
#[inline(always)]
fn wall_law<const WANT: bool, const INC: bool>(
    inp: &SweepInput,
    st: &mut ChunkStats,
    a: &Body,
    i: usize,
    q: usize,
    s: &mut ContactState,
    f_n: &mut f64,
) -> Option<(Vec2, f64)> {
    let w = inp.wall[q] as usize;
    let d = wall_closest_point(inp, w, a.x) - a.x;
    let dist2 = d.length_squared();
    if dist2 >= a.r * a.r {
        *s = ContactState::default();
        if INC {
            *f_n = 0.0;
        }
        return None;
    }
    if st.crossed.is_none() && wall_crossed(inp, q, w, a.x) {
        st.crossed = Some((i, w));
    }
    let dist = dist2.sqrt();
    let overlap = a.r - dist;
    st.note_ratio(overlap / a.r, i);
    if dist == 0.0 {
        // Centre on the wall: no normal direction. Reported as a full overlap (ratio 1).
        *s = ContactState::default();
        return None;
    }
    let e = d / dist; // from the disc towards the wall
    let t = tangent(e);
    let mut v_wall = inp.wall_velocity[w];
    if inp.wall_omega[w] != 0.0 {
        // A rotating wall: ω × r at the contact point a.x + d, the closest point of the wall.
        v_wall += inp.wall_omega[w] * (a.x + d - inp.wall_centre[w]).perp();
    }
    let dv = a.v - v_wall;
    let v_n = dv.dot(e);
    let v_s = dv.dot(t) - a.w_r;
    let pc = inp
        .table
        .pair(a.mat as usize, inp.wall_material[w] as usize);
    let c = pc.with_beta(pc.beta_for(a.m));
    let mut spring_n = if INC { *f_n } else { 0.0 };
    let f = contact_force(overlap, v_n, v_s, &c, &inp.law, &mut s.f_s, &mut spring_n);
    if INC {
        *f_n = spring_n;
    }
    s.force = -f.normal * e - f.tangential * t;
    s.f_t = f.tangential;
    if WANT {
        st.contacts += 1;
        st.elastic += elastic_energy(overlap, s.f_s, pc.k_n, pc.k_s);
    }
    Some((s.force, s.f_t))
}

/// The discs as the cross pairs read them (the state at the start of the step): their first
/// discs in `x`, `v`, `omega` from disc `at` on, their second discs in `x_b`, `v_b`, `omega_b`
/// from disc `at_b` on (the whole arrays from 0, or the two blocks' own views).
pub(crate) struct CrossRead<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    pub omega: &'a [f64],
    pub at: usize,
    pub x_b: &'a [Vec2],
    pub v_b: &'a [Vec2],
    pub omega_b: &'a [f64],
    pub at_b: usize,
}

/// One block's view of its discs' positions, velocities and spins, from disc `at` on.
pub(crate) struct DiscView<'a> {
    pub x: &'a [Vec2],
    pub v: &'a [Vec2],
    pub omega: &'a [f64],
    pub at: usize,
}

impl<'a> DiscView<'a> {
    /// The view of `x`, `v`, `omega` (from disc `at` on).
    pub fn new(x: &'a [Vec2], v: &'a [Vec2], omega: &'a [f64], at: usize) -> Self {
        Self { x, v, omega, at }
    }
}

impl<'a> CrossRead<'a> {
    /// The whole arrays, for the cross pairs of any block.
    pub fn whole(x: &'a [Vec2], v: &'a [Vec2], omega: &'a [f64]) -> Self {
        Self::blocks(DiscView::new(x, v, omega, 0), DiscView::new(x, v, omega, 0))
    }

    /// Two consecutive blocks' own views: the first disc of a pair in `a`, the second in `b`.
    pub fn blocks(a: DiscView<'a>, b: DiscView<'a>) -> Self {
        Self {
            x: a.x,
            v: a.v,
            omega: a.omega,
            at: a.at,
            x_b: b.x,
            v_b: b.v,
            omega_b: b.omega,
            at_b: b.at,
        }
    }
}

/// The pairs of disc `i`'s row whose second disc is at or past `end` (the next block's): the
/// tail of the sorted row.
#[inline(always)]
pub(crate) fn cross_tail(inp: &SweepInput, i: usize, end: usize) -> std::ops::Range<usize> {
    let row = inp.first[i] as usize..inp.first[i + 1] as usize;
    let js = &inp.j[row.clone()];
    row.start + js.partition_point(|&j| (j as usize) < end)..row.end
}

/// What one block's cross pairs write: the states of its cross rows' pairs, the accumulators
/// of the discs they reach, and their overlaps.
pub(crate) struct CrossBlock<'a> {
    pub plan: &'a BlockPlan,
    /// Pair states from pair `pair_at` on (at most the first pair of row `plan.cross_from`).
    pub pairs: &'a mut [ContactState],
    /// The index in the pair list of `pairs[0]`.
    pub pair_at: usize,
    /// Normal-force history from the same pair on (incremental mode), else empty.
    pub pair_f_n: &'a mut [f64],
    /// Accumulators from disc `plan.discs.end` on, at least to `plan.cross_reach`.
    pub acc: &'a mut [Acc],
    /// Out: the overlap of each cross pair (−1 when not touching), in row order
    /// (`plan.cross_pairs` of them).
    pub overlap: &'a mut [f64],
}

/// Computes block `b`'s cross pairs in row order, storing their forces and adding them to their
/// second disc's accumulator. The law is the sweep's own compilation for this world (shared
/// coefficients, discs all alike, held discs), in the same instruction set (`kernels`): the
/// same bits as the sweep would compute for these pairs, at its speed. Blocks whose cross
/// pairs reach only the next block write disjoint accumulators and may run in parallel; a disc
/// that two blocks reach must have them run in block order (its sum is made in row order).
pub(crate) fn cross_pairs(inp: &SweepInput, d: &CrossRead, b: CrossBlock, kernels: Kernels) {
    match kernels {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `cross_pairs_avx2` needs only that the CPU supports AVX2; a world sets
        // `Kernels::Avx2` only after `Kernels::Avx2.available()` returned true on this machine
        // (`World::new`, `World::set_kernels`).
        Kernels::Avx2 => unsafe { cross_pairs_avx2(inp, d, b) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, with `Kernels::Avx512.available()` (AVX-512 F and VL detected).
        Kernels::Avx512 => unsafe { cross_pairs_avx512(inp, d, b) },
        _ => cross_pairs_generic(inp, d, b),
    }
}

/// [`cross_pairs_generic`] compiled with AVX-512 F and VL enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
fn cross_pairs_avx512(inp: &SweepInput, d: &CrossRead, b: CrossBlock) {
    cross_pairs_generic(inp, d, b);
}

/// [`cross_pairs_generic`] compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cross_pairs_avx2(inp: &SweepInput, d: &CrossRead, b: CrossBlock) {
    cross_pairs_generic(inp, d, b);
}

/// The cross pairs in the compilation the sweep uses (see [`sweep_block_generic`]).
#[inline(always)]
fn cross_pairs_generic(inp: &SweepInput, d: &CrossRead, b: CrossBlock) {
    let inc = !b.pair_f_n.is_empty();
    match (
        inc,
        inp.uniform.is_some(),
        inp.mono.is_some(),
        inp.held.is_some(),
    ) {
        (false, false, _, _) => cross_rows::<false, false, false, false>(inp, d, b),
        (false, true, false, _) => cross_rows::<false, true, false, false>(inp, d, b),
        (false, true, true, false) => cross_rows::<false, true, true, false>(inp, d, b),
        (false, true, true, true) => cross_rows::<false, true, true, true>(inp, d, b),
        (true, false, _, _) => cross_rows::<true, false, false, false>(inp, d, b),
        (true, true, false, _) => cross_rows::<true, true, false, false>(inp, d, b),
        (true, true, true, false) => cross_rows::<true, true, true, false>(inp, d, b),
        (true, true, true, true) => cross_rows::<true, true, true, true>(inp, d, b),
    }
}

/// The cross pairs of one block's rows, in row order (the `sweep`'s const parameters).
#[inline(always)]
fn cross_rows<const INC: bool, const UNI: bool, const MONO: bool, const HELD: bool>(
    inp: &SweepInput,
    d: &CrossRead,
    b: CrossBlock,
) {
    let plan = b.plan;
    let end = plan.discs.end;
    let p_base = b.pair_at;
    let uni = inp.uniform.unwrap_or(NO_COEFFS);
    let mono = inp.mono.unwrap_or(NO_MONO);
    let (held_from, held_uni) = inp
        .held
        .map_or((usize::MAX, NO_COEFFS), |h| (h.from, h.coeffs));
    let mut dummy = 0.0;
    let mut k = 0;
    for i in plan.cross_from..end {
        let tail = cross_tail(inp, i, end);
        if tail.is_empty() {
            continue;
        }
        let r = if MONO { mono.r } else { inp.radius[i] };
        let a = Body {
            x: d.x[i - d.at],
            v: d.v[i - d.at],
            w_r: d.omega[i - d.at] * r,
            r,
            m: if MONO { mono.m } else { inp.mass[i] },
            inv_m: if UNI { 1.0 } else { inp.inv_mass[i] },
            mat: if MONO { mono.mat } else { inp.material[i] },
        };
        for p in tail {
            let j = inp.j[p] as usize;
            let f_n = if INC {
                &mut b.pair_f_n[p - p_base]
            } else {
                &mut dummy
            };
            let s = &mut b.pairs[p - p_base];
            let r_b = if MONO { mono.r } else { inp.radius[j] };
            let l = j - d.at_b;
            let (x_b, v_b, w_b) = (d.x_b[l], d.v_b[l], d.omega_b[l]);
            let c = if HELD && j >= held_from {
                &held_uni
            } else {
                &uni
            };
            let overlap = pair_law::<INC, UNI>(inp, c, &a, x_b, v_b, w_b, r_b, j, s, f_n);
            if overlap >= 0.0 {
                let acc = &mut b.acc[j - end];
                acc.f -= s.force;
                acc.t += s.f_t;
            }
            b.overlap[k] = overlap;
            k += 1;
        }
    }
}

/// One block's mutable arrays, indexed from the block's first disc, pair and wall candidate.
pub(crate) struct BlockMut<'a> {
    pub plan: BlockPlan,
    pub x: &'a mut [Vec2],
    pub v: &'a mut [Vec2],
    pub theta: &'a mut [f64],
    pub omega: &'a mut [f64],
    pub acc: &'a mut [Acc],
    pub pairs: &'a mut [ContactState],
    /// Normal-force history (incremental mode), else empty.
    pub pair_f_n: &'a mut [f64],
    pub walls: &'a mut [ContactState],
    /// Normal-force history of the wall candidates (incremental mode), else empty.
    pub wall_f_n: &'a mut [f64],
    /// The block's cross-pair overlaps, in row order (written by [`cross_pairs`] first).
    pub cross_overlap: &'a mut [f64],
    /// One entry per chunk of the block.
    pub stats: &'a mut [SweepStats],
}

/// Which compilation of the sweep runs. All give bit-identical results: the same operations in
/// the same order (Rust never fuses a multiply and an add on its own, and IEEE 754 fixes the
/// result of every operation used); the wider instruction sets only bring more and wider
/// registers, so fewer values are spilled to memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernels {
    /// The instruction set the crate was compiled for (SSE2 on a default x86-64 build).
    Portable,
    /// AVX2 (x86-64 CPUs since 2013).
    Avx2,
    /// AVX-512 F and VL: 32 vector registers (x86-64 server CPUs since 2017).
    Avx512,
}

impl Kernels {
    /// Whether this CPU can run them.
    pub fn available(self) -> bool {
        match self {
            Kernels::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Kernels::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Kernels::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// These if this CPU can run them, else the widest narrower ones it can.
    pub fn or_narrower(self) -> Self {
        let order = [Kernels::Avx512, Kernels::Avx2, Kernels::Portable];
        let from = order.iter().position(|&k| k == self).unwrap_or(0);
        order[from..]
            .iter()
            .copied()
            .find(|k| k.available())
            .unwrap_or(Kernels::Portable)
    }

    /// The fastest this CPU can run (the default of a world).
    pub fn best() -> Self {
        Kernels::Avx512.or_narrower()
    }

    /// "portable", "avx2" or "avx512".
    pub fn name(self) -> &'static str {
        match self {
            Kernels::Portable => "portable",
            Kernels::Avx2 => "avx2",
            Kernels::Avx512 => "avx512",
        }
    }
}

/// Sweeps one block: contact law, force sums and leapfrog for each of its discs in order, with
/// the `kernels` compilation (only ever one that is [`Kernels::available`]; see [`Kernels`] for
/// why all give the same bits).
pub(crate) fn sweep_block(inp: &SweepInput, b: BlockMut, want: bool, kernels: Kernels) {
    match kernels {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `sweep_block_avx2` needs only that the CPU supports AVX2; a world sets
        // `Kernels::Avx2` only after `Kernels::Avx2.available()` (`is_x86_feature_detected!`)
        // returned true on this machine (`World::new`, `World::set_kernels`).
        Kernels::Avx2 => unsafe { sweep_block_avx2(inp, b, want) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above, with `Kernels::Avx512.available()` (AVX-512 F and VL detected).
        Kernels::Avx512 => unsafe { sweep_block_avx512(inp, b, want) },
        _ => sweep_block_portable(inp, b, want),
    }
}

/// [`sweep_block_portable`] compiled with AVX-512 F and VL enabled, with the eight-lane law
/// where it applies.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
fn sweep_block_avx512(inp: &SweepInput, b: BlockMut, want: bool) {
    if inp.lanes {
        sweep_block_generic::<true>(inp, b, want);
    } else {
        sweep_block_generic::<false>(inp, b, want);
    }
}

/// [`sweep_block_portable`] compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sweep_block_avx2(inp: &SweepInput, b: BlockMut, want: bool) {
    sweep_block_generic::<false>(inp, b, want);
}

/// The sweep for the instruction set the crate was compiled for.
#[inline(always)]
fn sweep_block_portable(inp: &SweepInput, b: BlockMut, want: bool) {
    sweep_block_generic::<false>(inp, b, want);
}

/// The sweep's compile-time cases; `LANES` only from [`sweep_block_avx512`].
#[inline(always)]
fn sweep_block_generic<const LANES: bool>(inp: &SweepInput, b: BlockMut, want: bool) {
    // The monodisperse case only exists with shared coefficients (one material).
    // The monodisperse case with held discs only exists with `mono` set.
    let shape = match (inp.uniform.is_some(), inp.mono.is_some(), inp.held) {
        (false, _, _) => 0,
        (true, false, _) => 1,
        (true, true, None) => 2,
        (true, true, Some(_)) => 3,
    };
    match (want, !b.pair_f_n.is_empty(), shape) {
        (false, false, 0) => sweep::<false, false, false, false, false, false>(inp, b),
        (false, false, 1) => sweep::<false, false, true, false, false, false>(inp, b),
        (false, false, 2) => sweep::<false, false, true, true, LANES, false>(inp, b),
        (false, false, _) => sweep::<false, false, true, true, LANES, true>(inp, b),
        (false, true, 0) => sweep::<false, true, false, false, false, false>(inp, b),
        (false, true, 1) => sweep::<false, true, true, false, false, false>(inp, b),
        (false, true, 2) => sweep::<false, true, true, true, false, false>(inp, b),
        (false, true, _) => sweep::<false, true, true, true, false, true>(inp, b),
        (true, false, 0) => sweep::<true, false, false, false, false, false>(inp, b),
        (true, false, 1) => sweep::<true, false, true, false, false, false>(inp, b),
        (true, false, 2) => sweep::<true, false, true, true, false, false>(inp, b),
        (true, false, _) => sweep::<true, false, true, true, false, true>(inp, b),
        (true, true, 0) => sweep::<true, true, false, false, false, false>(inp, b),
        (true, true, 1) => sweep::<true, true, true, false, false, false>(inp, b),
        (true, true, 2) => sweep::<true, true, true, true, false, false>(inp, b),
        (true, true, _) => sweep::<true, true, true, true, false, true>(inp, b),
    }
}

/// How many of a row's partners `js` (sorted) lie in the block, which ends at disc `end`; only a
/// `cross_row` has partners past it.
#[inline(always)]
fn in_block(js: &[u32], cross_row: bool, end: usize) -> usize {
    if cross_row {
        js.partition_point(|&j| (j as usize) < end)
    } else {
        js.len()
    }
}

/// Discs per group of the eight-lane sweep, and the most pairs such a group may have.
const GROUP: usize = 32;
const GROUP_PAIRS: usize = 256;
/// The most pairs a row of such a group may have.
const ROW_PAIRS: usize = 16;

/// `UNI`: shared contact coefficients (`inp.uniform`); `MONO`: discs all alike (`inp.mono`,
/// only with `UNI`), so no per-disc radius, mass or material is read. `LANES`: groups of
/// [`GROUP`] rows have their pairs' law computed eight at a time ([`crate::lanes`]); only in
/// the AVX-512 compilation, with `UNI`, `MONO`, not `INC` and not `WANT`. `HELD` (only with
/// `MONO`): the discs from `inp.held` on are held ([`HeldLast`]); with `LANES`, only groups of
/// free rows with free partners go to the lanes.
#[inline(always)]
fn sweep<
    const WANT: bool,
    const INC: bool,
    const UNI: bool,
    const MONO: bool,
    const LANES: bool,
    const HELD: bool,
>(
    inp: &SweepInput,
    b: BlockMut,
) {
    let Range { start: i0, end: i1 } = b.plan.discs.clone();
    let nd = i1 - i0;
    // Block-local views of exactly `nd` discs: one bounds check then covers them all.
    let (x, v) = (&mut b.x[..nd], &mut b.v[..nd]);
    let (theta, omega, acc) = (&mut b.theta[..nd], &mut b.omega[..nd], &mut b.acc[..nd]);
    let (radius, mass, material) = (
        &inp.radius[i0..i1],
        &inp.mass[i0..i1],
        &inp.material[i0..i1],
    );
    let first = &inp.first[i0..=i1];
    let wall_first = &inp.wall_first[i0..=i1];
    let (p_base, w_base) = (first[0] as usize, wall_first[0] as usize);
    let cross_from = b.plan.cross_from - i0;
    let mut next_cross = 0usize;
    let mut dummy = 0.0;
    let uni = inp.uniform.unwrap_or(NO_COEFFS);
    let mono = inp.mono.unwrap_or(NO_MONO);
    let radius_of = |l: usize| if MONO { mono.r } else { radius[l] };
    let (held_from, held_uni) = inp
        .held
        .map_or((usize::MAX, NO_COEFFS), |h| (h.from, h.coeffs));
    let mass_of = |l: usize| {
        if MONO {
            mono.disc_mass()
        } else {
            DiscMass::of(inp, i0 + l)
        }
    };
    let lane_law_of = |c: &ContactCoeffs| LaneLaw {
        r: mono.r,
        touch: mono.r + mono.r,
        touch2: (mono.r + mono.r) * (mono.r + mono.r),
        k_n: c.k_n,
        c_n: c.c_n,
        ks_dt: c.k_s * inp.dt,
        c_s: c.c_s,
        friction: c.friction,
        cohesion: c.cohesion,
        no_tension: inp.law.no_tension,
        overlap_floor: inp.overlap_floor,
    };
    let (lane_law, held_lane_law) = (lane_law_of(&uni), lane_law_of(&held_uni));
    let lanes = LANES && UNI && MONO && !INC && !WANT;
    let mut rows = [0u32; GROUP_PAIRS + ROW_PAIRS];
    let mut overlaps = [0.0f64; GROUP_PAIRS];
    let (mut out_x, mut out_y, mut out_t) =
        ([0.0; GROUP_PAIRS], [0.0; GROUP_PAIRS], [0.0; GROUP_PAIRS]);
    for (c, out) in b.stats.iter_mut().enumerate() {
        let (c0, c1) = (c * DISC_CHUNK, ((c + 1) * DISC_CHUNK).min(nd));
        let mut st = SweepStats::default();
        let mut li = c0;
        while li < c1 {
            // A group of rows without cross pairs whose pairs fit the buffers: the law for all
            // its pairs in lanes, then the sums and the leapfrog disc by disc.
            if lanes
                && li + GROUP <= c1
                && li + GROUP <= cross_from
                && (!HELD || i0 + li + GROUP <= held_from)
            {
                let (p0, p1) = (first[li] as usize, first[li + GROUP] as usize);
                let longest = first[li..=li + GROUP]
                    .windows(2)
                    .fold(0, |l, w| l.max(w[1] - w[0]));
                // With held discs, a pair with a held partner takes the held coefficients in
                // its lane (the rows are free: the group ends before the first held disc).
                if p1 - p0 <= GROUP_PAIRS && longest as usize <= ROW_PAIRS {
                    let np = p1 - p0;
                    // Pair k's first disc: each row writes its index over ROW_PAIRS slots from
                    // its first pair on; the next row overwrites the slots past its own pairs.
                    for g in 0..GROUP {
                        let at = first[li + g] as usize - p0;
                        rows[at..at + ROW_PAIRS].fill((li + g) as u32);
                    }
                    let js = &inp.j[p0..p1];
                    let states = &mut b.pairs[p0 - p_base..p1 - p_base];
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: `lanes` is only true in the LANES compilation, which only
                    // `sweep_block_avx512` calls, and that only once AVX-512 F and VL were
                    // detected on this CPU (see `sweep_block`).
                    let (touching, past_floor) = unsafe {
                        crate::lanes::pairs::<HELD>(
                            &lane_law,
                            (
                                &held_lane_law,
                                if HELD { held_from as u32 } else { u32::MAX },
                            ),
                            x,
                            v,
                            omega,
                            js,
                            &rows[..np],
                            i0,
                            states,
                            &mut overlaps[..np],
                            [&mut out_x[..np], &mut out_y[..np], &mut out_t[..np]],
                        )
                    };
                    // Never reached: `LANES` is x86-64 only.
                    #[cfg(not(target_arch = "x86_64"))]
                    let (touching, past_floor) = (true, true);
                    // Row sums and reactions in pair (= row) order, as the scalar sweep adds
                    // them. A pair not touching has a zero force, and adding +0 changes no sum
                    // here: each starts at +0, so none is ever −0 (x + y and x − y give −0 in
                    // round-to-nearest only from −0 and ∓0), and s + 0 = s for every other s. So
                    // without a touching pair in the group there is nothing to add.
                    let mut f_rows = [Vec2::ZERO; GROUP];
                    let mut t_rows = [0.0f64; GROUP];
                    if touching {
                        for k in 0..np {
                            let g = rows[k] as usize - li;
                            let f = Vec2::new(out_x[k], out_y[k]);
                            f_rows[g] += f;
                            t_rows[g] += out_t[k];
                            let a = &mut acc[js[k] as usize - i0];
                            a.f -= f;
                            a.t += out_t[k];
                        }
                    }
                    if past_floor {
                        for (&row, &overlap) in rows[..np].iter().zip(&overlaps[..np]) {
                            let i = i0 + row as usize;
                            overlap_record(inp, &mut st.pairs, mono.r, mono.r, overlap, i);
                        }
                    }
                    for g in 0..GROUP {
                        let l = li + g;
                        let r = mono.r;
                        let a = Body {
                            x: x[l],
                            v: v[l],
                            w_r: omega[l] * r,
                            r,
                            m: mono.m,
                            inv_m: 1.0, // never read: shared coefficients
                            mat: mono.mat,
                        };
                        let walls =
                            wall_first[l] as usize - w_base..wall_first[l + 1] as usize - w_base;
                        let (f_wall, t_wall) = disc_walls::<WANT, INC>(
                            inp,
                            &mut st.walls,
                            &a,
                            i0 + l,
                            walls,
                            w_base,
                            b.walls,
                            b.wall_f_n,
                        );
                        let sum = std::mem::take(&mut acc[l]);
                        let force = ((sum.f + f_rows[g]) + f_wall) + mono.weight;
                        let torque = ((sum.t + t_rows[g]) + t_wall) * r; // (P15)
                        advance::<WANT>(
                            inp,
                            i0 + l,
                            &mass_of(l),
                            force,
                            torque,
                            &mut x[l],
                            &mut v[l],
                            &mut theta[l],
                            &mut omega[l],
                            &mut st.discs,
                        );
                    }
                    li += GROUP;
                    continue;
                }
            }
            if HELD && i0 + li >= held_from {
                // A held disc: no partner after it, not advanced, its sums never read.
                acc[li] = Acc::default();
                li += 1;
                continue;
            }
            let i = i0 + li;
            let r = radius_of(li);
            let a = Body {
                x: x[li],
                v: v[li],
                w_r: omega[li] * r,
                r,
                m: if MONO { mono.m } else { mass[li] },
                inv_m: if UNI { 1.0 } else { inp.inv_mass[i] },
                mat: if MONO { mono.mat } else { material[li] },
            };
            // Row i: forces summed in the row's order, their reactions added to acc[j].
            let (mut f_row, mut t_row) = (Vec2::ZERO, 0.0);
            let (p0, p1) = (first[li] as usize, first[li + 1] as usize);
            let js = &inp.j[p0..p1];
            let states = &mut b.pairs[p0 - p_base..p1 - p_base];
            let f_ns = if INC {
                &mut b.pair_f_n[p0 - p_base..p1 - p_base]
            } else {
                &mut [][..]
            };
            // The row's pairs within the block, then (j sorted) those computed before the sweep.
            let n_in = in_block(js, li >= cross_from, i1);
            let (in_js, cross_js) = js.split_at(n_in);
            let (in_states, cross_states) = states.split_at_mut(n_in);
            // One pair of the row within the block, with coefficients `$c`.
            macro_rules! in_block_pair {
                ($k:expr, $j:expr, $s:expr, $c:expr) => {
                    let (k, j, s) = ($k, $j as usize, $s);
                    let lj = j - i0;
                    let (x_b, v_b, w_b, r_b) = (x[lj], v[lj], omega[lj], radius_of(lj));
                    let f_n = if INC { &mut f_ns[k] } else { &mut dummy };
                    let overlap = pair_law::<INC, UNI>(inp, $c, &a, x_b, v_b, w_b, r_b, j, s, f_n);
                    if overlap >= 0.0 {
                        f_row += s.force;
                        t_row += s.f_t;
                        let acc = &mut acc[lj];
                        acc.f -= s.force;
                        acc.t += s.f_t;
                        pair_stats::<WANT>(inp, &mut st.pairs, &a, j, r_b, overlap, s.f_s, i);
                    }
                };
            }
            if HELD {
                // Free partners with the shared coefficients, then held ones with theirs.
                let n_free = in_js.partition_point(|&j| (j as usize) < held_from);
                let (free_js, held_js) = in_js.split_at(n_free);
                let (free_states, held_states) = in_states.split_at_mut(n_free);
                for (k, (&j, s)) in free_js.iter().zip(free_states.iter_mut()).enumerate() {
                    in_block_pair!(k, j, s, &uni);
                }
                for (k, (&j, s)) in held_js.iter().zip(held_states.iter_mut()).enumerate() {
                    in_block_pair!(n_free + k, j, s, &held_uni);
                }
            } else {
                for (k, (&j, s)) in in_js.iter().zip(in_states.iter_mut()).enumerate() {
                    in_block_pair!(k, j, s, &uni);
                }
            }
            for (&j, s) in cross_js.iter().zip(cross_states.iter()) {
                let overlap = b.cross_overlap[next_cross];
                next_cross += 1;
                if overlap >= 0.0 {
                    f_row += s.force;
                    t_row += s.f_t;
                    let j = j as usize;
                    let r_b = if MONO { mono.r } else { inp.radius[j] };
                    pair_stats::<WANT>(inp, &mut st.pairs, &a, j, r_b, overlap, s.f_s, i);
                }
            }
            // Disc i's wall candidates.
            let walls = wall_first[li] as usize - w_base..wall_first[li + 1] as usize - w_base;
            let (f_wall, t_wall) = disc_walls::<WANT, INC>(
                inp,
                &mut st.walls,
                &a,
                i,
                walls,
                w_base,
                b.walls,
                b.wall_f_n,
            );
            // Every force on disc i is known: advance it.
            let sum = std::mem::take(&mut acc[li]);
            let weight = if MONO { mono.weight } else { inp.gravity * a.m };
            let force = ((sum.f + f_row) + f_wall) + weight;
            let torque = ((sum.t + t_row) + t_wall) * r; // ΣM = Σ (F_s + D_s) R (P15)
            advance::<WANT>(
                inp,
                i,
                &mass_of(li),
                force,
                torque,
                &mut x[li],
                &mut v[li],
                &mut theta[li],
                &mut omega[li],
                &mut st.discs,
            );
            li += 1;
        }
        *out = st;
    }
}

/// Disc `i`'s wall candidates (`walls`, block-local; `w_base` the block's first): their forces
/// and F_s + D_s summed in order.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn disc_walls<const WANT: bool, const INC: bool>(
    inp: &SweepInput,
    st: &mut ChunkStats,
    a: &Body,
    i: usize,
    walls: Range<usize>,
    w_base: usize,
    states: &mut [ContactState],
    f_ns: &mut [f64],
) -> (Vec2, f64) {
    let (mut f_wall, mut t_wall) = (Vec2::ZERO, 0.0);
    let mut dummy = 0.0;
    for lq in walls {
        let f_n = if INC { &mut f_ns[lq] } else { &mut dummy };
        let s = &mut states[lq];
        if let Some((f, t)) = wall_law::<WANT, INC>(inp, st, a, i, lq + w_base, s, f_n) {
            f_wall += f;
            t_wall += t;
        }
    }
    (f_wall, t_wall)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CSR list where disc i pairs with i + 1 and i + `reach`.
    fn list(n: usize, reach: usize) -> (Vec<u32>, Vec<u32>) {
        let (mut first, mut j) = (vec![0u32], Vec::new());
        for i in 0..n {
            for k in [i + 1, i + reach] {
                if k < n {
                    j.push(k as u32);
                }
            }
            first.push(j.len() as u32);
        }
        (first, j)
    }

    #[test]
    fn blocks_are_whole_chunks_cover_all_discs_and_find_cross_rows() {
        let n = 10 * DISC_CHUNK + 17;
        let (first, j) = list(n, 1500);
        // Discs 1 m apart on a line, radius 0.6 m: i and i + 1 touch, i and i + 1500 do not.
        let x: Vec<Vec2> = (0..n).map(|i| Vec2::new(i as f64, 0.0)).collect();
        let work = chunk_work(&first, &j, &x, &vec![0.6; n], None);
        for blocks in [1, 2, 3, 7, 64] {
            let plan = plan_blocks(&first, &j, n, blocks, 1.0, &work);
            assert!(plan.len() <= blocks.min(11));
            assert_eq!(plan[0].discs.start, 0);
            assert_eq!(plan.last().unwrap().discs.end, n);
            for w in plan.windows(2) {
                assert_eq!(w[0].discs.end, w[1].discs.start);
                assert_eq!(w[0].discs.end % DISC_CHUNK, 0, "cuts at whole chunks");
            }
            for b in &plan {
                // The first row with a partner (i + 1 or i + 1500, below n) past the block.
                let e = b.discs.end;
                let reaches = |i: usize| [i + 1, i + 1500].iter().any(|&k| k < n && k >= e);
                let expected = b.discs.clone().find(|&i| reaches(i)).unwrap_or(e);
                assert_eq!(b.cross_from, expected, "{blocks} blocks: {b:?}");
            }
        }
        // Two blocks split the work about evenly.
        let plan = plan_blocks(&first, &j, n, 2, 1.0, &work);
        assert_eq!(plan.len(), 2);
        let (a, b) = (plan[0].discs.len(), plan[1].discs.len());
        assert!(a.abs_diff(b) <= DISC_CHUNK, "{a} vs {b}");
    }

    #[test]
    fn shrinking_blocks_take_geometric_shares_of_the_work() {
        // 100 chunks of equal work (no pair touches): with 8 blocks and shrink 0.7, block b
        // takes 0.7^b / Σ_k 0.7^k of it (31.8 % down to 2.6 %), cut at whole chunks.
        let n = 100 * DISC_CHUNK;
        let (first, j) = list(n, 1500);
        let x: Vec<Vec2> = (0..n).map(|i| Vec2::new(2.0 * i as f64, 0.0)).collect();
        let work = chunk_work(&first, &j, &x, &vec![0.6; n], None);
        let plan = plan_blocks(&first, &j, n, 8, 0.7, &work);
        assert_eq!(plan.len(), 8, "{plan:?}");
        let all: f64 = (0..8).map(|b| 0.7f64.powi(b)).sum();
        let mut before = 0.0;
        for (b, p) in plan.iter().enumerate() {
            // The cut is the first chunk boundary at or past the target: at most a chunk late.
            let start = (before / all * 100.0f64).ceil() as usize * DISC_CHUNK;
            assert_eq!(p.discs.start, start, "block {b}: {plan:?}");
            before += 0.7f64.powi(b as i32);
        }
        let len = |b: usize| plan[b].discs.len() / DISC_CHUNK;
        assert_eq!((len(0), len(7)), (32, 2), "{plan:?}");
        assert!(plan
            .windows(2)
            .all(|w| w[1].discs.len() <= w[0].discs.len()));
        // Shrink 1 cuts as equal shares.
        let equal = plan_blocks(&first, &j, n, 4, 1.0, &work);
        let starts: Vec<usize> = equal.iter().map(|b| b.discs.start / DISC_CHUNK).collect();
        assert_eq!(starts, [0, 25, 50, 75]);
    }

    #[test]
    fn touching_pairs_weigh_more_than_candidates() {
        // 64 chunks; in the first 16 the discs touch their next neighbour, in the rest they are
        // 2 m apart (radius 0.6 m) with the same candidates.
        let n = 64 * DISC_CHUNK;
        let (first, j) = list(n, 1500);
        let x: Vec<Vec2> = (0..n)
            .map(|i| {
                let s = if i < 16 * DISC_CHUNK { 1.0 } else { 2.0 };
                Vec2::new(i as f64 * s, 0.0)
            })
            .collect();
        let work = chunk_work(&first, &j, &x, &vec![0.6; n], None);
        let per_disc = |c: usize| (work[c + 1] - work[c]) as f64 / DISC_CHUNK as f64;
        // A touching chunk: disc + 2 candidates + 1 touching; a falling one: disc + 2.
        let (d, t) = (WORK_DISC as f64, WORK_TOUCHING as f64);
        assert!(
            (per_disc(0) - (d + 2.0 + t)).abs() < 1e-9,
            "{}",
            per_disc(0)
        );
        assert!((per_disc(40) - (d + 2.0)).abs() < 1e-9, "{}", per_disc(40));
        // Half the work lies in fewer than half the discs: the first block is shorter, cut at
        // the first chunk boundary at or past half the work.
        let plan = plan_blocks(&first, &j, n, 2, 1.0, &work);
        assert_eq!(plan.len(), 2);
        assert!(plan[0].discs.len() < plan[1].discs.len(), "{plan:?}");
        let half = work[64] / 2;
        let cut = plan[0].discs.end / DISC_CHUNK;
        assert!(work[cut] >= half && work[cut - 1] < half, "{plan:?}");
    }
}
