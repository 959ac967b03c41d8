//! The paper's linked-list cell method (§2.1.1, P1): `head[cell]` is the last disc put in a
//! cell, `next[disc]` the disc put there before it, −1 ends a list. The reference broad phase.

use super::CellLayout;
use crate::math::Vec2;

/// Cell linked lists over a [`CellLayout`].
#[derive(Debug, Clone, Default)]
pub struct LinkedCellList {
    /// First disc of each cell's list, −1 for an empty cell.
    pub head: Vec<i32>,
    /// Next disc in the same cell's list, −1 at the end.
    pub next: Vec<i32>,
}

impl LinkedCellList {
    /// Puts every disc in the list of the cell holding its centre.
    pub fn build(&mut self, layout: &CellLayout, positions: &[Vec2]) {
        self.head.clear();
        self.head.resize(layout.cells(), -1);
        self.next.clear();
        self.next.resize(positions.len(), -1);
        for (i, &p) in positions.iter().enumerate() {
            let c = layout.index(p);
            self.next[i] = self.head[c];
            self.head[c] = i as i32;
        }
    }

    /// Calls `f(j)` for every disc `j` in the cell of disc `i` and the 8 cells around it.
    #[inline]
    pub fn for_each_near(&self, layout: &CellLayout, p: Vec2, mut f: impl FnMut(usize)) {
        let (cx, cy) = layout.coords(p);
        layout.for_each_neighbor_cell(cx, cy, |c| {
            let mut k = self.head[c];
            while k >= 0 {
                f(k as usize);
                k = self.next[k as usize];
            }
        });
    }
}
