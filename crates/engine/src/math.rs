//! Vector maths: `f64` throughout, 2D vectors from glam.

/// A 2D vector of `f64` (m, m/s or N depending on use).
pub type Vec2 = glam::DVec2;

/// An axis-aligned rectangle, `min` ≤ `max` component-wise (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower-left corner (m).
    pub min: Vec2,
    /// Upper-right corner (m).
    pub max: Vec2,
}

impl Aabb {
    /// A rectangle from two corners given in any order (m).
    pub fn from_corners(a: Vec2, b: Vec2) -> Self {
        Self {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// Whether `p` lies inside or on the boundary.
    #[inline]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Width and height (m).
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }
}

/// The smaller of two numbers in one instruction: no NaN handling (`b` if `b < a`, else `a`).
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of two numbers in one instruction: no NaN handling (`b` if `b > a`, else `a`).
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}
