//! Broad phase: which discs may touch (spec §2, paper §2.1.1, P1).
//!
//! Two cell structures find the candidates, and both give exactly the pairs closer than a
//! cut-off (tested against all pairs):
//! - [`LinkedCellList`], the paper's `head[cell]`/`next[disc]` linked list, own cell plus the
//!   8 around it: the reference implementation;
//! - [`CellGrid`], the same cells stored by a counting sort in flat arrays (no pointer chasing).
//!
//! [`neighbors`] turns either into the flat candidate lists of [`crate::contact::store`],
//! carrying each touching contact's history over from the previous list.

pub mod grid;
pub mod linked_list;
pub mod neighbors;
pub mod periodic;

pub use grid::CellGrid;
pub use linked_list::LinkedCellList;

use crate::math::Vec2;

/// Which cell structure the engine uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BroadPhase {
    /// The paper's linked list, rebuilt every step, cut-off R_i + R_j (no skin).
    LinkedList,
    /// Flat cell grid with a Verlet skin (m): candidates within R_i + R_j + skin, rebuilt when
    /// a disc or a wall has moved more than skin/2. `None` picks 0.2 R_max.
    VerletCells {
        /// Skin distance (m).
        skin: Option<f64>,
    },
}

impl Default for BroadPhase {
    fn default() -> Self {
        BroadPhase::VerletCells { skin: None }
    }
}

/// The square cell layout shared by both structures: side `cell` (m), `nx × ny` cells from
/// `origin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellLayout {
    /// Lower-left corner (m).
    pub origin: Vec2,
    /// Cell side C (m), ≥ the largest cut-off distance (P1: C > 2 R_max).
    pub cell: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
}

impl CellLayout {
    /// A layout covering every position with cells of side at least `min_cell` (m). The side
    /// grows when the box would need more than about four cells per disc (a disc far away
    /// must not allocate a huge grid). Returns `None` if a position is not finite.
    pub fn covering(positions: &[Vec2], min_cell: f64) -> Option<Self> {
        let (lo, hi) = Self::bounds(positions);
        Self::covering_box(lo, hi, positions.len(), min_cell)
    }

    /// The componentwise least and greatest of `positions` (m), both zero when there are none:
    /// the box [`CellLayout::covering`] lays its cells over.
    pub fn bounds(positions: &[Vec2]) -> (Vec2, Vec2) {
        let mut lo = Vec2::splat(f64::INFINITY);
        let mut hi = Vec2::splat(f64::NEG_INFINITY);
        for &p in positions {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if positions.is_empty() {
            return (Vec2::ZERO, Vec2::ZERO);
        }
        (lo, hi)
    }

    /// [`CellLayout::covering`] for `n` discs spanning the box `lo`–`hi` (m): the same layout
    /// from the box alone, so that the ranks of a distributed run, each holding a part of the
    /// discs, lay the serial run's cells from the reduced box and count.
    pub fn covering_box(lo: Vec2, hi: Vec2, n: usize, min_cell: f64) -> Option<Self> {
        if !(lo.is_finite() && hi.is_finite() && min_cell.is_finite() && min_cell > 0.0) {
            return None;
        }
        let size = hi - lo;
        let max_cells = 4 * n + 64;
        let mut cell = min_cell;
        loop {
            // `as usize` saturates for huge values; the sum must not overflow either.
            let nx = ((size.x / cell).floor() as usize).saturating_add(1);
            let ny = ((size.y / cell).floor() as usize).saturating_add(1);
            if nx.saturating_mul(ny) <= max_cells {
                return Some(Self {
                    origin: lo,
                    cell,
                    nx,
                    ny,
                });
            }
            cell *= 1.5;
        }
    }

    /// Cell coordinates of a position inside the layout.
    #[inline(always)]
    pub fn coords(&self, p: Vec2) -> (usize, usize) {
        let cx = (((p.x - self.origin.x) / self.cell) as usize).min(self.nx - 1);
        let cy = (((p.y - self.origin.y) / self.cell) as usize).min(self.ny - 1);
        (cx, cy)
    }

    /// Linear cell index, row-major in y.
    #[inline(always)]
    pub fn index(&self, p: Vec2) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.nx + cx
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// Calls `f` with every cell index in the 3 × 3 block around cell `(cx, cy)`.
    #[inline(always)]
    pub fn for_each_neighbor_cell(&self, cx: usize, cy: usize, mut f: impl FnMut(usize)) {
        let x0 = cx.saturating_sub(1);
        let x1 = (cx + 1).min(self.nx - 1);
        let y0 = cy.saturating_sub(1);
        let y1 = (cy + 1).min(self.ny - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                f(y * self.nx + x);
            }
        }
    }
}
