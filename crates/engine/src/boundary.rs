//! Periodic and Lees–Edwards boundaries: the one rule by which a pair's separation and relative
//! velocity follow from the image of the second disc.
//!
//! The periodic cell is the domain box [lo, hi) with sides L = hi − lo. A disc leaving through a
//! periodic side is brought back at the next neighbour-list build (LAMMPS's "remap at
//! reneighbouring"): between builds a disc may lie outside the cell by at most half the skin, and
//! every pair keeps the image it was found with, so no separation ever jumps.
//!
//! A contact across a seam is a pair (i, j) with an **image** (i_x, i_y): the second disc is seen
//! at x_j + Δ(i_x, i_y) with
//!
//! ```text
//!     Δ = (i_x L_x + i_y s(t), i_y L_y)          (s = 0 without shear)
//!     v_j seen by i = v_j + (i_y γ̇ L_y, 0)
//! ```
//!
//! With Lees–Edwards shear at rate γ̇ (doubly periodic cell), the image above (i_y = +1) is
//! displaced along x by the offset s(t) = γ̇ L_y t (kept modulo L_x) and moves at +γ̇ L_y. A disc
//! crossing the top (bottom) side comes back at the bottom (top) with x shifted by ∓s and v_x by
//! ∓γ̇ L_y. Between builds the offset drifts continuously from its value at the build (wrapped
//! once, there), so the images of a list never jump either.

use crate::math::{Aabb, Vec2};

/// Which axes of the domain are periodic, and the Lees–Edwards shear rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Periodicity {
    /// The domain is periodic along x.
    pub x: bool,
    /// The domain is periodic along y.
    pub y: bool,
    /// Lees–Edwards shear rate γ̇ (1/s): the image above moves at +γ̇ L_y along x. Needs both
    /// axes periodic; 0 for a plain periodic cell.
    pub shear_rate: f64,
}

impl Periodicity {
    /// Whether any axis is periodic.
    pub fn any(&self) -> bool {
        self.x || self.y
    }

    /// Checks the combination against the domain box; the message names the key.
    pub fn validate(&self, domain: Option<&Aabb>) -> Result<(), String> {
        if !self.shear_rate.is_finite() {
            return Err(format!(
                "shear_rate = {} 1/s must be finite",
                self.shear_rate
            ));
        }
        if self.shear_rate != 0.0 && !(self.x && self.y) {
            return Err(format!(
                "shear_rate = {} 1/s (Lees–Edwards) needs a doubly periodic domain, periodic = [\"x\", \"y\"]",
                self.shear_rate
            ));
        }
        if self.any() {
            let Some(d) = domain else {
                return Err("periodic boundaries need the domain box (domain.min, domain.max): it is the periodic cell".into());
            };
            let l = d.size();
            if !(l.x > 0.0 && l.y > 0.0 && l.is_finite()) {
                return Err(format!(
                    "the periodic cell must have a positive, finite size (got {} × {} m)",
                    l.x, l.y
                ));
            }
        }
        Ok(())
    }
}

/// An image of a disc: how many cells along x and y it is shifted.
pub type Image = [i8; 2];

/// The periodic cell with the Lees–Edwards offset of the last neighbour-list build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundary {
    /// Lower-left corner of the cell (m).
    pub lo: Vec2,
    /// Upper-right corner (m).
    pub hi: Vec2,
    /// Side lengths L (m).
    pub l: Vec2,
    /// Periodic along x, along y.
    pub px: bool,
    /// Periodic along y.
    pub py: bool,
    /// γ̇ (1/s).
    pub shear_rate: f64,
    /// γ̇ L_y (m/s): the speed of the image above relative to the cell.
    pub shear_speed: f64,
}

impl Boundary {
    /// The boundary of a periodic domain, `None` when no axis is periodic (or no domain).
    pub fn new(p: &Periodicity, domain: Option<&Aabb>) -> Option<Self> {
        let d = domain?;
        if !p.any() {
            return None;
        }
        let l = d.size();
        Some(Self {
            lo: d.min,
            hi: d.max,
            l,
            px: p.x,
            py: p.y,
            shear_rate: p.shear_rate,
            shear_speed: p.shear_rate * l.y,
        })
    }

    /// Whether the cell is sheared (Lees–Edwards).
    #[inline]
    pub fn sheared(&self) -> bool {
        self.shear_speed != 0.0
    }

    /// The offset s at time `t` (s), wrapped into [0, L_x) (m).
    pub fn offset_at(&self, t: f64) -> f64 {
        if !self.sheared() {
            return 0.0;
        }
        (self.shear_speed * t).rem_euclid(self.l.x)
    }

    /// The displacement Δ of image `img` (m) for the offset `s` (m).
    #[inline(always)]
    pub fn shift(&self, img: Image, s: f64) -> Vec2 {
        let (ix, iy) = (img[0] as f64, img[1] as f64);
        Vec2::new(ix * self.l.x + iy * s, iy * self.l.y)
    }

    /// The velocity of image `img` relative to the disc it copies (m/s).
    #[inline(always)]
    pub fn velocity_shift(&self, img: Image) -> Vec2 {
        Vec2::new(img[1] as f64 * self.shear_speed, 0.0)
    }

    /// Brings a disc back into the cell with the offset `s` of this build (m): x, v changed in
    /// place. Returns whether it moved.
    pub fn wrap(&self, s: f64, x: &mut Vec2, v: &mut Vec2) -> bool {
        let mut moved = false;
        if self.py {
            let k = ((x.y - self.lo.y) / self.l.y).floor();
            if k != 0.0 {
                x.y = wrap_into(x.y - k * self.l.y, self.lo.y, self.hi.y);
                // The disc was in image k: its position and velocity there were x_cell + k s,
                // v_cell + k γ̇ L_y.
                x.x -= k * s;
                v.x -= k * self.shear_speed;
                moved = true;
            }
        }
        if self.px {
            let k = ((x.x - self.lo.x) / self.l.x).floor();
            if k != 0.0 {
                x.x = wrap_into(x.x - k * self.l.x, self.lo.x, self.hi.x);
                moved = true;
            }
        }
        moved
    }

    /// The separation x_b − x_a of the nearest images (minimum image; m), for checks outside
    /// the hot path (placement of new discs, tests). With shear the offset is `s`.
    pub fn nearest(&self, a: Vec2, b: Vec2, s: f64) -> Vec2 {
        let mut d = b - a;
        if self.py {
            let k = (d.y / self.l.y).round();
            d.y -= k * self.l.y;
            d.x -= k * s;
        }
        if self.px {
            d.x -= (d.x / self.l.x).round() * self.l.x;
        }
        d
    }

    /// Whether the segment p→q spans the cell along x, along y: parallel to a periodic axis with
    /// its ends on or beyond both sides. Such a wall is an infinite line along that axis (a
    /// floor under a periodic chute, a plate of a sheared layer).
    pub fn spans(&self, p: Vec2, q: Vec2) -> [bool; 2] {
        let along = |a: usize| {
            let o = 1 - a;
            [self.px, self.py][a]
                && p[o] == q[o]
                && p[a].min(q[a]) <= self.lo[a]
                && p[a].max(q[a]) >= self.hi[a]
        };
        [along(0), along(1)]
    }

    /// The end points a spanning wall (`span` from [`Boundary::spans`]) is given in place of p
    /// and q: stretched one cell length past both sides, so that a disc anywhere within reach
    /// of the cell sees a straight line.
    pub fn stretch(&self, span: [bool; 2], p: &mut Vec2, q: &mut Vec2) {
        for a in 0..2 {
            if span[a] {
                let (lo, hi) = (self.lo[a] - self.l[a], self.hi[a] + self.l[a]);
                if p[a] <= q[a] {
                    (p[a], q[a]) = (lo, hi);
                } else {
                    (p[a], q[a]) = (hi, lo);
                }
            }
        }
    }

    /// Whether `x` is outside the domain along a non-periodic axis.
    #[inline]
    pub fn outside(&self, x: Vec2) -> bool {
        let within = |v: f64, lo: f64, hi: f64| v >= lo && v <= hi;
        !(self.px || within(x.x, self.lo.x, self.hi.x))
            || !(self.py || within(x.y, self.lo.y, self.hi.y))
    }
}

/// `v` (already within a rounding error of [lo, hi)) forced into [lo, hi).
#[inline]
fn wrap_into(v: f64, lo: f64, hi: f64) -> f64 {
    if v >= hi {
        // x − k L rounded up to hi: the disc is at lo.
        lo
    } else if v < lo {
        lo
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(shear: f64) -> Boundary {
        let p = Periodicity {
            x: true,
            y: true,
            shear_rate: shear,
        };
        let d = Aabb::from_corners(Vec2::new(-1.0, 0.0), Vec2::new(3.0, 2.0));
        Boundary::new(&p, Some(&d)).unwrap()
    }

    #[test]
    fn wrap_brings_discs_back_with_the_lees_edwards_shift() {
        let b = cell(0.5); // L = (4, 2): image above moves at 1 m/s
        let s = 1.25;
        let (mut x, mut v) = (Vec2::new(3.5, 1.0), Vec2::new(0.1, 0.2));
        assert!(b.wrap(s, &mut x, &mut v));
        assert_eq!((x, v), (Vec2::new(-0.5, 1.0), Vec2::new(0.1, 0.2)));
        // Through the top: x − s, v_x − γ̇ L_y, then wrapped along x.
        let (mut x, mut v) = (Vec2::new(0.0, 2.25), Vec2::new(0.0, 0.0));
        assert!(b.wrap(s, &mut x, &mut v));
        assert_eq!(x, Vec2::new(-1.25 + 4.0, 0.25));
        assert_eq!(v, Vec2::new(-1.0, 0.0));
        // Through the bottom: + s, + γ̇ L_y.
        let (mut x, mut v) = (Vec2::new(0.0, -0.5), Vec2::new(0.0, 0.0));
        assert!(b.wrap(s, &mut x, &mut v));
        assert_eq!((x, v), (Vec2::new(1.25, 1.5), Vec2::new(1.0, 0.0)));
        let (mut x, mut v) = (Vec2::new(0.0, 0.5), Vec2::ZERO);
        assert!(!b.wrap(s, &mut x, &mut v));
    }

    #[test]
    fn images_and_nearest_agree() {
        let b = cell(0.5);
        let s = 0.75;
        let a = Vec2::new(0.0, 1.9);
        let j = Vec2::new(-0.6, 0.05); // seen above a at x + s
        let d = b.nearest(a, j, s);
        let img = [0i8, 1];
        assert!((j + b.shift(img, s) - a - d).length() < 1e-15);
        assert_eq!(b.velocity_shift(img), Vec2::new(1.0, 0.0));
        assert_eq!(b.offset_at(10.0), 10.0 % 4.0);
    }

    #[test]
    fn shear_needs_both_axes_and_a_domain() {
        let d = Aabb::from_corners(Vec2::ZERO, Vec2::ONE);
        let only_x = Periodicity {
            x: true,
            y: false,
            shear_rate: 1.0,
        };
        assert!(only_x.validate(Some(&d)).unwrap_err().contains("doubly"));
        let no_domain = Periodicity {
            x: true,
            ..Default::default()
        };
        assert!(no_domain.validate(None).unwrap_err().contains("domain"));
    }
}
