//! The paper's cells stored flat: a counting sort of the discs by cell, so that the discs of
//! cell `c` are `items[start[c]..start[c+1]]` in ascending index order. Same cells and same
//! candidates as the linked list, without pointer chasing.

use super::CellLayout;
use crate::math::Vec2;

/// Discs sorted by cell.
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    /// Offsets into `items` per cell (len = cells + 1).
    pub start: Vec<u32>,
    /// Disc indices grouped by cell.
    pub items: Vec<u32>,
    /// Cell of each disc.
    pub cell_of: Vec<u32>,
}

impl CellGrid {
    /// Sorts the discs into the cells of `layout`.
    pub fn build(&mut self, layout: &CellLayout, positions: &[Vec2]) {
        let n_cells = layout.cells();
        self.start.clear();
        self.start.resize(n_cells + 1, 0);
        self.cell_of.clear();
        self.cell_of
            .extend(positions.iter().map(|&p| layout.index(p) as u32));
        for &c in &self.cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.start[c + 1] += self.start[c];
        }
        self.items.clear();
        self.items.resize(positions.len(), 0);
        let mut fill: Vec<u32> = self.start[..n_cells].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }

    /// Calls `f(j)` for every disc `j` in the cell of `p` and the 8 cells around it.
    #[inline]
    pub fn for_each_near(&self, layout: &CellLayout, p: Vec2, mut f: impl FnMut(usize)) {
        let (cx, cy) = layout.coords(p);
        layout.for_each_neighbor_cell(cx, cy, |c| {
            for &j in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                f(j as usize);
            }
        });
    }
}
