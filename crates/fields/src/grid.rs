//! The regular grid on which fields are evaluated (point values at the nodes).

use crate::CgError;
use dem2d_engine::Vec2;

/// A regular grid of `nx × ny` nodes: node (i, j) is at `origin + (i·spacing.x, j·spacing.y)`.
/// Node values are stored with x fastest, index `j·nx + i` (the VTK ImageData order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Position of node (0, 0) (m).
    pub origin: Vec2,
    /// Node spacing along x and y (m), > 0.
    pub spacing: Vec2,
    /// Number of nodes along x, ≥ 1.
    pub nx: usize,
    /// Number of nodes along y, ≥ 1.
    pub ny: usize,
}

impl Grid {
    /// A grid with the given origin (m), spacing (m) and node counts.
    pub fn new(origin: Vec2, spacing: Vec2, nx: usize, ny: usize) -> Self {
        Self {
            origin,
            spacing,
            nx,
            ny,
        }
    }

    /// The grid of square cells of side `spacing` (m) whose nodes cover the rectangle
    /// [`min`, `max`] (m): the first node is at `min`, the last at or just beyond `max`.
    pub fn covering(min: Vec2, max: Vec2, spacing: f64) -> Self {
        let size = (max - min).max(Vec2::ZERO);
        let n = |l: f64| ((l / spacing - 1e-9).ceil().max(0.0) as usize) + 1;
        Self {
            origin: min,
            spacing: Vec2::splat(spacing),
            nx: n(size.x),
            ny: n(size.y),
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Position of node (i, j) (m).
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> Vec2 {
        self.origin + Vec2::new(i as f64 * self.spacing.x, j as f64 * self.spacing.y)
    }

    /// Position of the node with linear index `k` (m).
    pub fn node_at(&self, k: usize) -> Vec2 {
        self.node(k % self.nx, k / self.nx)
    }

    /// Linear index of node (i, j).
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// Area of one grid cell dx·dy (m²), the weight of a node in the node-sum integral.
    pub fn cell_area(&self) -> f64 {
        self.spacing.x * self.spacing.y
    }

    /// x coordinates of the node columns (m).
    pub fn xs(&self) -> Vec<f64> {
        (0..self.nx)
            .map(|i| self.origin.x + i as f64 * self.spacing.x)
            .collect()
    }

    /// y coordinates of the node rows (m).
    pub fn ys(&self) -> Vec<f64> {
        (0..self.ny)
            .map(|j| self.origin.y + j as f64 * self.spacing.y)
            .collect()
    }

    /// Checks that the grid is usable.
    pub fn validate(&self) -> Result<(), CgError> {
        if !self.origin.is_finite() {
            return Err(CgError::Config("grid origin must be finite".into()));
        }
        if !(self.spacing.is_finite() && self.spacing.x > 0.0 && self.spacing.y > 0.0) {
            return Err(CgError::Config(format!(
                "grid spacing ({}, {}) m must be > 0",
                self.spacing.x, self.spacing.y
            )));
        }
        if self.nx == 0 || self.ny == 0 {
            return Err(CgError::Config(format!(
                "grid must have at least 1 × 1 nodes, got {} × {}",
                self.nx, self.ny
            )));
        }
        if self.nx.checked_mul(self.ny).is_none_or(|n| n > 200_000_000) {
            return Err(CgError::Config(format!(
                "grid of {} × {} nodes is too large",
                self.nx, self.ny
            )));
        }
        Ok(())
    }
}
