//! The broad phase of a periodic (or Lees–Edwards) cell: a cell grid that wraps across the
//! periodic sides, finding the ordinary pairs (j > i, no image) and the pairs across a seam
//! (j > i with the image of j that is within reach), each with the history carried over from
//! the previous lists, whichever of the two lists the pair was in.
//!
//! Along a periodic axis the cells divide the cell side L exactly (n = ⌊L / C_min⌋ ≥ 2 cells of
//! side L/n ≥ C_min); along an open axis they cover the discs as [`super::CellLayout`] does. For
//! disc i in cell (c_x, c_y), the rows c_y − 1 … c_y + 1 are visited (wrapped, with their image
//! i_y); in a row of image i_y ≠ 0 of a sheared cell the columns are those around
//! x_i − i_y s, since that row's discs are seen displaced by i_y s (so three columns still cover
//! the reach). A column index k outside 0 … n_x − 1 is the image ⌊k / n_x⌋ of column k mod n_x.

use crate::boundary::{Boundary, Image};
use crate::contact::image_pairs::ImagePairs;
use crate::contact::model::ModelState;
use crate::contact::store::{ContactState, PairList};
use crate::math::Vec2;
use crate::threads::{map_items, Threads};

/// Discs per task of a parallel build.
const BUILD_CHUNK: usize = 4096;

/// The cells of a periodic build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicLayout {
    /// Lower-left corner (m).
    pub lo: Vec2,
    /// Cell sides (m).
    pub cell: Vec2,
    /// Cells along x and y.
    pub n: [usize; 2],
    /// Periodic along x and y.
    pub periodic: [bool; 2],
}

impl PeriodicLayout {
    /// Cells of side at least `min_cell` (m) over the periodic cell of `b` and, along an open
    /// axis, over the discs. `Err` names the axis whose cell holds fewer than two cells.
    pub fn new(b: &Boundary, positions: &[Vec2], min_cell: f64) -> Result<Self, String> {
        let (mut lo, mut hi) = (Vec2::splat(f64::INFINITY), Vec2::splat(f64::NEG_INFINITY));
        for &p in positions {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if positions.is_empty() {
            (lo, hi) = (b.lo, b.lo);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err("a disc position is not finite".into());
        }
        let periodic = [b.px, b.py];
        let mut out = Self {
            lo,
            cell: Vec2::splat(min_cell),
            n: [1, 1],
            periodic,
        };
        let max_cells = 4 * positions.len() + 64;
        for a in 0..2 {
            if periodic[a] {
                let l = b.l[a];
                let n = (l / min_cell).floor();
                if n.is_nan() || n < 2.0 {
                    return Err(format!(
                        "the periodic cell is {l} m along {}, less than two cells of {min_cell} m \
                         (2 R_max + skin): make the cell at least {} m",
                        ["x", "y"][a],
                        2.0 * min_cell
                    ));
                }
                let n = (n as usize).min(max_cells);
                out.n[a] = n;
                out.cell[a] = l / n as f64;
                out.lo[a] = b.lo[a];
            }
        }
        // Open axes: cells of side min_cell, grown if the grid would be too large.
        for a in 0..2 {
            if !periodic[a] {
                let extent = hi[a] - lo[a];
                let mut cell = min_cell;
                loop {
                    let n = ((extent / cell).floor() as usize).saturating_add(1);
                    if n.saturating_mul(out.n[1 - a]) <= max_cells.max(out.n[1 - a]) {
                        out.n[a] = n;
                        out.cell[a] = cell;
                        break;
                    }
                    cell *= 1.5;
                }
            }
        }
        Ok(out)
    }

    /// Cell coordinates of a position (clamped into the grid).
    #[inline]
    fn coords(&self, p: Vec2) -> [usize; 2] {
        let c = |a: usize| {
            let k = ((p[a] - self.lo[a]) / self.cell[a]).floor();
            (k.max(0.0) as usize).min(self.n[a] - 1)
        };
        [c(0), c(1)]
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1]
    }
}

/// Discs sorted by cell (counting sort) on a [`PeriodicLayout`].
#[derive(Debug, Clone, Default)]
pub struct PeriodicGrid {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl PeriodicGrid {
    fn build(&mut self, layout: &PeriodicLayout, positions: &[Vec2]) {
        let n_cells = layout.cells();
        self.start.clear();
        self.start.resize(n_cells + 1, 0);
        let cell_of: Vec<u32> = positions
            .iter()
            .map(|&p| {
                let [cx, cy] = layout.coords(p);
                (cy * layout.n[0] + cx) as u32
            })
            .collect();
        for &c in &cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.start[c + 1] += self.start[c];
        }
        self.items.clear();
        self.items.resize(positions.len(), 0);
        let mut fill: Vec<u32> = self.start[..n_cells].to_vec();
        for (i, &c) in cell_of.iter().enumerate() {
            self.items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }

    /// Calls `f(j, image)` for every disc j in the cells around `p` on `layout`, each with the
    /// image in which it lies next to p (offset `s`, m).
    pub fn for_each_near(
        &self,
        layout: &PeriodicLayout,
        b: &Boundary,
        s: f64,
        p: Vec2,
        mut f: impl FnMut(usize, Image),
    ) {
        let [cx, cy] = layout.coords(p);
        let [nx, ny] = [layout.n[0] as i64, layout.n[1] as i64];
        for dy in -1i64..=1 {
            let mut ty = cy as i64 + dy;
            let mut iy = 0i64;
            if layout.periodic[1] {
                iy = ty.div_euclid(ny);
                ty = ty.rem_euclid(ny);
            } else if ty < 0 || ty >= ny {
                continue;
            }
            // The columns around x − i_y s in this row's own coordinates.
            let k_mid = if iy != 0 && b.sheared() {
                ((p.x - iy as f64 * s - layout.lo.x) / layout.cell.x).floor() as i64
            } else {
                cx as i64
            };
            for k in k_mid - 1..=k_mid + 1 {
                let (tx, ix) = if layout.periodic[0] {
                    (k.rem_euclid(nx), k.div_euclid(nx))
                } else if k < 0 || k >= nx {
                    continue;
                } else {
                    (k, 0)
                };
                let c = (ty * nx + tx) as usize;
                let img = [ix as i8, iy as i8];
                for &j in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    f(j as usize, img);
                }
            }
        }
    }
}

/// Scratch space of periodic builds.
#[derive(Debug, Clone, Default)]
pub struct PeriodicBuilder {
    /// The layout of the last build.
    pub layout: Option<PeriodicLayout>,
    grid: PeriodicGrid,
}

/// The rows of a block of discs.
struct Block {
    lengths: Vec<u32>,
    j: Vec<u32>,
    f_s: Vec<f64>,
    f_n: Vec<f64>,
    model: Vec<ModelState>,
    images: ImagePairs,
}

/// What a build reads.
struct Ctx<'a> {
    layout: &'a PeriodicLayout,
    grid: &'a PeriodicGrid,
    b: &'a Boundary,
    s: f64,
    positions: &'a [Vec2],
    radius: &'a [f64],
    skin: f64,
    old: &'a PairList,
    old_images: &'a ImagePairs,
    incremental: bool,
    /// Whether the lists keep the general models' history slots.
    general: bool,
}

impl Ctx<'_> {
    /// The springs (F_s, F_n) and the history slots of the contact (i, j), i < j, in the old
    /// lists, or zeros.
    fn history(&self, i: usize, j: u32) -> (f64, f64, ModelState) {
        let old = self.old;
        let keep_n = |f_n: &[f64], k: usize| f_n.get(k).copied().unwrap_or(0.0);
        let keep_h =
            |h: &[ModelState], k: usize| h.get(k).map_or_else(Default::default, |h| h.history());
        if i < old.discs() {
            let row = old.row(i);
            let js = &old.j[row.clone()];
            let k = js.partition_point(|&x| x < j);
            if k < js.len() && js[k] == j {
                let p = row.start + k;
                return (old.state[p].f_s, keep_n(&old.f_n, p), keep_h(&old.model, p));
            }
        }
        match self.old_images.find(i as u32, j) {
            Some(k) => (
                self.old_images.state[k].f_s,
                keep_n(&self.old_images.f_n, k),
                keep_h(&self.old_images.model, k),
            ),
            None => (0.0, 0.0, ModelState::default()),
        }
    }

    fn rows(&self, range: std::ops::Range<usize>) -> Block {
        let mut out = Block {
            lengths: Vec::with_capacity(range.len()),
            j: Vec::with_capacity(range.len() * 4),
            f_s: Vec::with_capacity(range.len() * 4),
            f_n: Vec::new(),
            model: Vec::new(),
            images: ImagePairs::default(),
        };
        let mut row: Vec<u32> = Vec::with_capacity(32);
        let mut across: Vec<(u32, Image)> = Vec::with_capacity(8);
        for i in range {
            let (p, r) = (self.positions[i], self.radius[i]);
            row.clear();
            across.clear();
            self.grid
                .for_each_near(self.layout, self.b, self.s, p, |j, img| {
                    if j <= i {
                        return;
                    }
                    let cut = r + self.radius[j] + self.skin;
                    let d = self.positions[j] + self.b.shift(img, self.s) - p;
                    if d.length_squared() <= cut * cut {
                        if img == [0, 0] {
                            row.push(j as u32);
                        } else {
                            across.push((j as u32, img));
                        }
                    }
                });
            row.sort_unstable();
            across.sort_unstable();
            for &j in &row {
                let (f_s, f_n, h) = self.history(i, j);
                out.j.push(j);
                out.f_s.push(f_s);
                if self.incremental {
                    out.f_n.push(f_n);
                }
                if self.general {
                    out.model.push(h);
                }
            }
            out.lengths.push(row.len() as u32);
            for &(j, img) in &across {
                let (f_s, f_n, h) = self.history(i, j);
                let state = ContactState {
                    f_s,
                    ..ContactState::default()
                };
                let (f_n, h) = (self.incremental.then_some(f_n), self.general.then_some(h));
                out.images.push(i as u32, j, img, state, f_n, h);
            }
        }
        out
    }
}

impl PeriodicBuilder {
    /// Rebuilds `pairs` (no image) and `images` (across a seam) with every pair closer than
    /// R_i + R_j + `skin` in some image, on the cell of `b` with offset `s` (m). The positions
    /// must lie in the cell (brought back by [`Boundary::wrap`]). `Err` when a position is not
    /// finite or the cell is too small.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        &mut self,
        b: &Boundary,
        s: f64,
        positions: &[Vec2],
        radius: &[f64],
        skin: f64,
        pairs: &mut PairList,
        images: &mut ImagePairs,
        pool: Option<&Threads>,
    ) -> Result<(), String> {
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let min_cell = (2.0 * r_max + skin).max(f64::MIN_POSITIVE);
        let layout = PeriodicLayout::new(b, positions, min_cell)?;
        self.layout = Some(layout);
        self.grid.build(&layout, positions);
        let n = positions.len();
        let (incremental, general) = (pairs.incremental, pairs.general);
        let ctx = Ctx {
            layout: &layout,
            grid: &self.grid,
            b,
            s,
            positions,
            radius,
            skin,
            old: pairs,
            old_images: images,
            incremental,
            general,
        };
        let n_chunks = n.div_ceil(BUILD_CHUNK);
        let rows = |k: usize| ctx.rows(k * BUILD_CHUNK..((k + 1) * BUILD_CHUNK).min(n));
        let parts = map_items(pool, n_chunks, rows);
        let mut next = PairList {
            incremental,
            general,
            ..PairList::default()
        };
        let mut next_images = ImagePairs::default();
        next.first.reserve_exact(n + 1);
        next.first.push(0);
        for part in parts {
            for &len in &part.lengths {
                let last = *next.first.last().unwrap_or(&0);
                next.first.push(last + len);
            }
            next.j.extend_from_slice(&part.j);
            next.state.extend(part.f_s.iter().map(|&f_s| ContactState {
                f_s,
                ..ContactState::default()
            }));
            next.f_n.extend_from_slice(&part.f_n);
            next.model.extend_from_slice(&part.model);
            let im = part.images;
            next_images.i.extend_from_slice(&im.i);
            next_images.j.extend_from_slice(&im.j);
            next_images.image.extend_from_slice(&im.image);
            next_images.state.extend_from_slice(&im.state);
            next_images.f_n.extend_from_slice(&im.f_n);
            next_images.model.extend_from_slice(&im.model);
        }
        *pairs = next;
        *images = next_images;
        Ok(())
    }
}
