//! Builds the candidate lists of [`crate::contact::store`] from a cell structure, carrying
//! each contact's history over from the previous lists (sorted rows merged in one pass).

use super::{CellGrid, CellLayout, LinkedCellList};
use crate::contact::geometry::{distance_squared_to_segment, ArcGeometry};
use crate::contact::model::{ModelState, HISTORY_SLOTS};
use crate::contact::store::{side_of, ContactState, PairList, WallContactList};
use crate::math::Vec2;
use crate::threads::{map_items, Threads};
use std::ops::Range;

/// Scratch space of the broad phase, kept between builds so that steady state allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct NeighborBuilder {
    /// Cell layout of the last build.
    pub layout: Option<CellLayout>,
    grid: CellGrid,
    linked: LinkedCellList,
    next_walls: WallContactList,
}

/// Which cell structure enumerates the candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellMethod {
    /// The paper's linked lists.
    LinkedList,
    /// The counting-sorted grid.
    Grid,
}

/// Discs per task of a parallel build.
const BUILD_CHUNK: usize = 4096;

/// The candidate rows of a block of consecutive discs.
struct RowBlock {
    lengths: Vec<u32>,
    j: Vec<u32>,
    /// Only the springs are carried (forces are outputs of the next step): 8 bytes a pair
    /// instead of a whole `ContactState`, which keeps the build's peak memory low.
    f_s: Vec<f64>,
    f_n: Vec<f64>,
    /// The general models' history slots (empty unless the list keeps them).
    slots: Vec<[f64; HISTORY_SLOTS]>,
}

/// What building one block of rows reads.
struct RowContext<'a> {
    method: CellMethod,
    layout: &'a CellLayout,
    grid: &'a CellGrid,
    linked: &'a LinkedCellList,
    positions: &'a [Vec2],
    radius: &'a [f64],
    skin: f64,
    old: &'a PairList,
    incremental: bool,
    general: bool,
}

impl RowContext<'_> {
    /// Rows of discs `range`: partners j > i within R_i + R_j + skin, sorted, with the history
    /// of the old list merged in (both rows sorted by j).
    fn rows(&self, range: std::ops::Range<usize>) -> RowBlock {
        let (positions, radius, skin, old) = (self.positions, self.radius, self.skin, self.old);
        let mut block = RowBlock {
            lengths: Vec::with_capacity(range.len()),
            j: Vec::with_capacity(range.len() * 4),
            f_s: Vec::with_capacity(range.len() * 4),
            f_n: Vec::new(),
            slots: Vec::new(),
        };
        let mut row: Vec<u32> = Vec::with_capacity(32);
        let old_rows = old.discs();
        for i in range {
            let (p_i, r_i) = (positions[i], radius[i]);
            row.clear();
            let mut visit = |j: usize| {
                if j > i {
                    let cut = r_i + radius[j] + skin;
                    if (positions[j] - p_i).length_squared() <= cut * cut {
                        row.push(j as u32);
                    }
                }
            };
            match self.method {
                CellMethod::Grid => self.grid.for_each_near(self.layout, p_i, &mut visit),
                CellMethod::LinkedList => self.linked.for_each_near(self.layout, p_i, &mut visit),
            }
            row.sort_unstable();
            let old_row = if i < old_rows { old.row(i) } else { 0..0 };
            let mut q = old_row.start;
            for &j in &row {
                while q < old_row.end && old.j[q] < j {
                    q += 1;
                }
                let hit = q < old_row.end && old.j[q] == j;
                block.j.push(j);
                block.f_s.push(if hit { old.state[q].f_s } else { 0.0 });
                if self.incremental {
                    let keep = hit && old.incremental;
                    block.f_n.push(if keep { old.f_n[q] } else { 0.0 });
                }
                if self.general {
                    let kept = if hit { old.model.get(q) } else { None };
                    block
                        .slots
                        .push(kept.map_or([0.0; HISTORY_SLOTS], |h| h.slots));
                }
            }
            block.lengths.push(row.len() as u32);
        }
        block
    }
}

impl NeighborBuilder {
    /// Rebuilds `pairs` with every pair closer than R_i + R_j + `skin`. Returns `false` (and
    /// leaves `pairs` alone) if a position is not finite.
    #[allow(clippy::too_many_arguments)]
    pub fn build_pairs(
        &mut self,
        method: CellMethod,
        positions: &[Vec2],
        radius: &[f64],
        skin: f64,
        pairs: &mut PairList,
        pool: Option<&Threads>,
    ) -> bool {
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let min_cell = (2.0 * r_max + skin).max(f64::MIN_POSITIVE);
        let Some(layout) = CellLayout::covering(positions, min_cell) else {
            return false;
        };
        self.layout = Some(layout);
        match method {
            CellMethod::Grid => self.grid.build(&layout, positions),
            CellMethod::LinkedList => self.linked.build(&layout, positions),
        }
        let n = positions.len();
        let ctx = RowContext {
            method,
            layout: &layout,
            grid: &self.grid,
            linked: &self.linked,
            positions,
            radius,
            skin,
            old: pairs,
            incremental: pairs.incremental,
            general: pairs.general,
        };
        let n_chunks = n.div_ceil(BUILD_CHUNK);
        let rows = |k: usize| ctx.rows(k * BUILD_CHUNK..((k + 1) * BUILD_CHUNK).min(n));
        let parts = map_items(pool, n_chunks, rows);
        // Concatenate the blocks in disc order (the same list whatever the thread count),
        // freeing the old list first and each block once copied, so that the peak memory is
        // about one list, not three.
        let total: usize = parts.iter().map(|p| p.j.len()).sum();
        let (incremental, general) = (pairs.incremental, pairs.general);
        *pairs = PairList {
            incremental,
            general,
            ..PairList::default()
        };
        pairs.first.reserve_exact(n + 1);
        pairs.j.reserve_exact(total);
        pairs.state.reserve_exact(total);
        if incremental {
            pairs.f_n.reserve_exact(total);
        }
        if general {
            pairs.model.reserve_exact(total);
        }
        pairs.first.push(0);
        for part in parts {
            for &len in &part.lengths {
                let last = *pairs.first.last().unwrap_or(&0);
                pairs.first.push(last + len);
            }
            pairs.j.extend_from_slice(&part.j);
            pairs.state.extend(part.f_s.iter().map(|&f_s| ContactState {
                f_s,
                ..ContactState::default()
            }));
            pairs.f_n.extend_from_slice(&part.f_n);
            pairs.model.extend(
                part.slots
                    .iter()
                    .map(|&slots| ModelState { slots, torque: 0.0 }),
            );
        }
        true
    }

    /// The disc indices sorted by cell (row-major cells, ascending index within a cell): the
    /// order that keeps neighbours close in memory. `None` if a position is not finite.
    pub fn cell_order(
        &mut self,
        positions: &[Vec2],
        radius: &[f64],
        skin: f64,
    ) -> Option<Vec<u32>> {
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let layout = CellLayout::covering(positions, (2.0 * r_max + skin).max(f64::MIN_POSITIVE))?;
        self.grid.build(&layout, positions);
        Some(self.grid.items.clone())
    }

    /// Rebuilds `walls` with every disc–wall pair closer than R + `skin`: wall k is the segment
    /// `wall_p[k]` → `wall_q[k]`, or the arc `arcs[k]` where `arcs` is given and holds one. On
    /// `pool`'s threads in chunks of discs, each disc's row from its old one alone; the rows are
    /// joined in disc order, so the list is the same whatever the thread count.
    #[allow(clippy::too_many_arguments)]
    pub fn build_walls(
        &mut self,
        positions: &[Vec2],
        radius: &[f64],
        wall_p: &[Vec2],
        wall_q: &[Vec2],
        arcs: Option<&[Option<ArcGeometry>]>,
        skin: f64,
        walls: &mut WallContactList,
        pool: Option<&Threads>,
    ) {
        let geometry = WallGeometry {
            positions,
            radius,
            wall_p,
            wall_q,
            arcs,
            skin,
        };
        let next = &mut self.next_walls;
        next.first.clear();
        next.first.push(0);
        next.wall.clear();
        next.disc.clear();
        next.state.clear();
        next.side.clear();
        next.f_n.clear();
        next.model.clear();
        next.incremental = walls.incremental;
        next.general = walls.general;
        let n = positions.len();
        let n_chunks = n.div_ceil(BUILD_CHUNK);
        let chunk = |k: usize| k * BUILD_CHUNK..((k + 1) * BUILD_CHUNK).min(n);
        if pool.is_some() && n_chunks > 1 {
            let parts = map_items(pool, n_chunks, |k| {
                let mut part = WallContactList {
                    incremental: walls.incremental,
                    general: walls.general,
                    ..WallContactList::default()
                };
                geometry.push_rows(chunk(k), walls, &mut part);
                part
            });
            for part in parts {
                let at = next.wall.len() as u32;
                next.first.extend(part.first.iter().map(|&e| at + e));
                next.wall.extend_from_slice(&part.wall);
                next.disc.extend_from_slice(&part.disc);
                next.state.extend_from_slice(&part.state);
                next.side.extend_from_slice(&part.side);
                next.f_n.extend_from_slice(&part.f_n);
                next.model.extend_from_slice(&part.model);
            }
        } else {
            geometry.push_rows(0..n, walls, next);
        }
        std::mem::swap(walls, next);
    }
}

/// What the wall candidates are found from: the discs (m), the walls' segments or arcs, and
/// the skin (m).
struct WallGeometry<'a> {
    positions: &'a [Vec2],
    radius: &'a [f64],
    wall_p: &'a [Vec2],
    wall_q: &'a [Vec2],
    arcs: Option<&'a [Option<ArcGeometry>]>,
    skin: f64,
}

impl WallGeometry<'_> {
    /// Appends the rows of discs `discs` to `next` (each row's end to `next.first`, counted
    /// from `next`'s own start), each candidate with the history it had in `walls`.
    fn push_rows(&self, discs: Range<usize>, walls: &WallContactList, next: &mut WallContactList) {
        let (positions, wall_p, wall_q) = (self.positions, self.wall_p, self.wall_q);
        let old_rows = walls.first.len().saturating_sub(1);
        for i in discs {
            let old = if i < old_rows { walls.row(i) } else { 0..0 };
            let mut q = old.start;
            let cut = self.radius[i] + self.skin;
            for w in 0..wall_p.len() {
                let arc = self.arcs.and_then(|a| a[w].as_ref());
                let far = match arc {
                    // The annulus R ± cut first: most discs of a drum are far from its rim.
                    Some(a) => {
                        !a.near_circle(positions[i], cut)
                            || (a.closest_point(positions[i]) - positions[i]).length_squared()
                                > cut * cut
                    }
                    None => {
                        distance_squared_to_segment(positions[i], wall_p[w], wall_q[w]) > cut * cut
                    }
                };
                if far {
                    continue;
                }
                let w = w as u16;
                while q < old.end && walls.wall[q] < w {
                    q += 1;
                }
                let hit = q < old.end && walls.wall[q] == w;
                next.wall.push(w);
                next.disc.push(i as u32);
                next.state.push(if hit {
                    walls.state[q].history()
                } else {
                    ContactState::default()
                });
                if next.incremental {
                    let keep = hit && walls.incremental;
                    next.f_n.push(if keep { walls.f_n[q] } else { 0.0 });
                }
                if next.general {
                    let kept = if hit { walls.model.get(q) } else { None };
                    next.model
                        .push(kept.map_or_else(Default::default, |h| h.history()));
                }
                let w = w as usize;
                next.side.push(if hit && walls.side[q] != 0 {
                    walls.side[q]
                } else if let Some(a) = arc {
                    a.side(positions[i])
                } else {
                    side_of(positions[i], wall_p[w], wall_q[w])
                });
            }
            next.first.push(next.wall.len() as u32);
        }
    }
}
