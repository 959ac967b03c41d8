//! Stage "compute forces": the contact law over every candidate pair and disc–wall candidate.
//!
//! Reads positions, half-step velocities, radii, masses and materials; writes each candidate's
//! history and last-step force in the contact stores. A candidate that does not touch has its
//! history reset to 0 (the contact is dropped at separation). Each candidate is written by
//! exactly one task, so the work splits over threads without changing any result.

use crate::contact::cundall_strack::{contact_force, elastic_energy, ContactCoeffs, LawOptions};
use crate::contact::geometry::{closest_point_on_segment, tangent};
use crate::contact::store::{side_of, ContactState};
use crate::material::MaterialTable;
use crate::math::Vec2;

/// Sums over a chunk of work, combined in chunk order (deterministic).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChunkStats {
    pub contacts: usize,
    pub elastic: f64,
    pub max_overlap_ratio: f64,
    /// Index of the body with the largest overlap ratio (disc, or wall candidate).
    pub worst: usize,
    pub kinetic: f64,
    pub rotational: f64,
    pub potential: f64,
    pub max_disp2: f64,
    pub max_speed2: f64,
    /// Bounding box of the new positions (m).
    pub lo: Vec2,
    pub hi: Vec2,
    /// A disc (index) whose centre crossed a wall (index).
    pub crossed: Option<(usize, usize)>,
    pub finite_check: f64,
}

impl Default for ChunkStats {
    fn default() -> Self {
        Self {
            contacts: 0,
            elastic: 0.0,
            max_overlap_ratio: 0.0,
            worst: 0,
            kinetic: 0.0,
            rotational: 0.0,
            potential: 0.0,
            max_disp2: 0.0,
            max_speed2: 0.0,
            lo: Vec2::splat(f64::INFINITY),
            hi: Vec2::splat(f64::NEG_INFINITY),
            crossed: None,
            finite_check: 0.0,
        }
    }
}

impl ChunkStats {
    pub fn merge(mut self, o: &ChunkStats) -> Self {
        self.contacts += o.contacts;
        self.elastic += o.elastic;
        if o.max_overlap_ratio > self.max_overlap_ratio {
            self.max_overlap_ratio = o.max_overlap_ratio;
            self.worst = o.worst;
        }
        self.kinetic += o.kinetic;
        self.rotational += o.rotational;
        self.potential += o.potential;
        self.max_disp2 = self.max_disp2.max(o.max_disp2);
        self.max_speed2 = self.max_speed2.max(o.max_speed2);
        self.crossed = self.crossed.or(o.crossed);
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
        self.finite_check += o.finite_check;
        self
    }
}

/// What the pair kernel reads.
pub(crate) struct PairInput<'a> {
    pub first: &'a [u32],
    pub j: &'a [u32],
    pub position: &'a [Vec2],
    pub velocity: &'a [Vec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub material: &'a [u16],
    pub table: &'a MaterialTable,
    pub law: LawOptions,
    /// Overlap ratios above this are always recorded (the diagnosis limit).
    pub overlap_limit: f64,
    /// The coefficients when they are the same for every pair (one material, damping by β).
    pub uniform: Option<ContactCoeffs>,
}

/// Disc–disc law for the pairs `p0..p0 + states.len()` (P2–P15, P23–P25).
///
/// `f_n` holds the chunk's normal-force history in incremental mode and is empty otherwise.
pub(crate) fn pair_chunk(
    inp: &PairInput,
    p0: usize,
    states: &mut [ContactState],
    f_n: &mut [f64],
    want: bool,
) -> ChunkStats {
    // Four copies of the loop: with and without the summary's sums, with and without the
    // normal-force history; the branches are resolved at compile time.
    match (want, f_n.is_empty()) {
        (true, true) => pair_rows::<true, false>(inp, p0, states, f_n),
        (true, false) => pair_rows::<true, true>(inp, p0, states, f_n),
        (false, true) => pair_rows::<false, false>(inp, p0, states, f_n),
        (false, false) => pair_rows::<false, true>(inp, p0, states, f_n),
    }
}

#[inline(always)]
fn pair_rows<const WANT: bool, const INCREMENTAL: bool>(
    inp: &PairInput,
    p0: usize,
    states: &mut [ContactState],
    f_n: &mut [f64],
) -> ChunkStats {
    let incremental = INCREMENTAL;
    let want = WANT;
    let mut st = ChunkStats::default();
    if states.is_empty() {
        return st;
    }
    let p1 = p0 + states.len();
    let first = inp.first;
    let mut i = first.partition_point(|&f| (f as usize) <= p0) - 1;
    let mut p = p0;
    while p < p1 {
        let end = (first[i + 1] as usize).min(p1);
        let row = p..end;
        p = end;
        let disc = i;
        i += 1;
        if row.is_empty() {
            continue;
        }
        // Disc i's data, loaded once per row.
        let (x_i, v_i, r_i) = (inp.position[disc], inp.velocity[disc], inp.radius[disc]);
        let (w_r_i, m_i, mat_i) = (inp.omega[disc] * r_i, inp.mass[disc], inp.material[disc]);
        let js = &inp.j[row.clone()];
        let local = row.start - p0..row.end - p0;
        let ss = &mut states[local.clone()];
        let fns = if incremental {
            &mut f_n[local]
        } else {
            &mut [][..]
        };
        for (k, (&j, s)) in js.iter().zip(ss.iter_mut()).enumerate() {
            let j = j as usize;
            let r_j = inp.radius[j];
            let d = inp.position[j] - x_i;
            let dist2 = d.length_squared();
            let touch = r_i + r_j;
            if dist2 >= touch * touch {
                *s = ContactState::default(); // separated: history dropped
                if incremental {
                    fns[k] = 0.0;
                }
                continue;
            }
            let dist = dist2.sqrt();
            let e = d * (1.0 / dist); // (P3), from i to j
            let t = tangent(e); // (P4)
            let overlap = touch - dist;
            let dv = v_i - inp.velocity[j];
            let v_n = dv.dot(e); // (P6)
            let v_s = dv.dot(t) - (w_r_i + inp.omega[j] * r_j); // (P7)
            let pc = inp.table.pair(mat_i as usize, inp.material[j] as usize);
            let c = match inp.uniform {
                Some(c) => c,
                None => {
                    let beta = if pc.zeta_factor == 0.0 {
                        pc.beta
                    } else {
                        let m_j = inp.mass[j];
                        pc.beta_for(m_i * m_j / (m_i + m_j))
                    };
                    pc.with_beta(beta)
                }
            };
            let mut spring_n = if incremental { fns[k] } else { 0.0 };
            let f = contact_force(overlap, v_n, v_s, &c, &inp.law, &mut s.f_s, &mut spring_n);
            if incremental {
                fns[k] = spring_n;
            }
            s.force = -f.normal * e - f.tangential * t;
            s.f_t = f.tangential;
            // Overlap beyond the diagnosis limit, or every overlap when a summary is wanted.
            let r_min = r_i.min(r_j);
            if want || overlap > inp.overlap_limit * r_min {
                let ratio = overlap / r_min;
                if ratio > st.max_overlap_ratio {
                    st.max_overlap_ratio = ratio;
                    st.worst = disc;
                }
            }
            if want {
                st.contacts += 1;
                st.elastic += elastic_energy(overlap, s.f_s, pc.k_n, pc.k_s);
            }
        }
    }
    st
}

/// What the wall kernel reads.
pub(crate) struct WallInput<'a> {
    pub disc: &'a [u32],
    pub side: &'a [i8],
    pub wall: &'a [u16],
    pub position: &'a [Vec2],
    pub velocity: &'a [Vec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub material: &'a [u16],
    pub wall_p: &'a [Vec2],
    pub wall_q: &'a [Vec2],
    pub wall_velocity: &'a [Vec2],
    pub wall_material: &'a [u16],
    pub table: &'a MaterialTable,
    pub law: LawOptions,
}

/// Disc–wall law for every wall candidate: the wall is body b with its velocity, no rotation and
/// infinite mass (spec §3, "Decision — walls").
pub(crate) fn wall_contacts(
    inp: &WallInput,
    states: &mut [ContactState],
    f_n: &mut [f64],
    want: bool,
) -> ChunkStats {
    let incremental = !f_n.is_empty();
    let mut st = ChunkStats::default();
    for (p, s) in states.iter_mut().enumerate() {
        let i = inp.disc[p] as usize;
        let w = inp.wall[p] as usize;
        let r = inp.radius[i];
        let x = inp.position[i];
        let (a, b) = (inp.wall_p[w], inp.wall_q[w]);
        let d = closest_point_on_segment(x, a, b) - x;
        let dist2 = d.length_squared();
        if dist2 >= r * r {
            *s = ContactState::default();
            if incremental {
                f_n[p] = 0.0;
            }
            continue;
        }
        // The centre changed sides of the wall within the segment: the disc passed through.
        let side = side_of(x, a, b);
        let along = (x - a).dot(b - a);
        if st.crossed.is_none()
            && inp.side[p] != 0
            && side != 0
            && side != inp.side[p]
            && along > 0.0
            && along < (b - a).length_squared()
        {
            st.crossed = Some((i, w));
        }
        let dist = dist2.sqrt();
        let overlap = r - dist;
        let ratio = overlap / r;
        if ratio > st.max_overlap_ratio {
            st.max_overlap_ratio = ratio;
            st.worst = i;
        }
        if dist == 0.0 {
            // Centre on the wall: no normal direction. Reported as a full overlap (ratio 1).
            *s = ContactState::default();
            continue;
        }
        let e = d / dist; // from the disc towards the wall
        let t = tangent(e);
        let dv = inp.velocity[i] - inp.wall_velocity[w];
        let v_n = dv.dot(e);
        let v_s = dv.dot(t) - inp.omega[i] * r;
        let pc = inp
            .table
            .pair(inp.material[i] as usize, inp.wall_material[w] as usize);
        let c = pc.with_beta(pc.beta_for(inp.mass[i]));
        let mut spring_n = if incremental { f_n[p] } else { 0.0 };
        let f = contact_force(overlap, v_n, v_s, &c, &inp.law, &mut s.f_s, &mut spring_n);
        if incremental {
            f_n[p] = spring_n;
        }
        s.force = -f.normal * e - f.tangential * t;
        s.f_t = f.tangential;
        if want {
            st.contacts += 1;
            st.elastic += elastic_energy(overlap, s.f_s, pc.k_n, pc.k_s);
        }
    }
    st
}
