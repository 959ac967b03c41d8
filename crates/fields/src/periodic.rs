//! Coarse-graining on a periodic cell, with or without Lees–Edwards shear.
//!
//! On a periodic axis the fields are periodic: a disc (or a contact's branch vector) near one
//! side contributes to the nodes near the other. [`PeriodicCell::unfold`] turns an input into
//! the discs, brought into the cell, plus their images within reach of the sides, and every
//! contact's branch plus its images near the cell; the coarse-graining then runs unchanged on
//! a grid that covers the cell exactly once ([`PeriodicCell::grid`]: along a periodic axis n
//! nodes at lo + (k + ½) L/n), so nothing is counted twice and the node sum of ρ times the cell
//! area is the discs' mass.
//!
//! Image (i_x, i_y) of a disc at x with velocity v lies at
//!
//! ```text
//!     x + (i_x L_x + i_y s, i_y L_y),   v + (i_y γ̇ L_y, 0)
//! ```
//!
//! with the Lees–Edwards offset s = γ̇ L_y t modulo L_x at the sample's time t (0 without
//! shear), as in the engine (`dem2d_engine::boundary`). A disc that lies outside the cell
//! (between neighbour-list builds the engine lets it stray by up to half the skin, its velocity
//! in that image's frame) is first brought back with the same rule. The kinetic stress about the
//! local mean ([`crate::Fluctuation::FieldPoint`], or `AtParticle`) then sees images moving with
//! the shear flow, so it holds no spurious γ̇ L_y jump across the seam.
//!
//! Contacts: a [`CgPartner::Image`] names the image explicitly (the engine's and the snapshot
//! files' seam contacts); a [`CgPartner::Disc`] partner is taken at its nearest image, which is
//! the touching one (a contact is shorter than 2 R_max, the cell at least two neighbour cells,
//! i.e. 4 R_max, across). A boundary point (a wall contact) moves with its disc.
//!
//! With [`crate::Normalisation::Discrete`] node sums are exact on a plain periodic cell; with a
//! Lees–Edwards offset that is not a multiple of the node spacing, the images across the y seam
//! are normalised on a shifted lattice and the node sum is exact only to the grid's quadrature
//! error (as with the continuous normalisation).

use crate::grid::Grid;
use crate::input::{CgContact, CgInput, CgPartner, Snapshot};
use crate::CgError;
use dem2d_engine::{Boundary, Vec2, World};
use std::collections::HashMap;

/// A periodic cell: the box [lo, hi) periodic along x, y or both, with a Lees–Edwards shear
/// rate on a doubly periodic cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicCell {
    /// Lower-left corner (m).
    pub lo: Vec2,
    /// Upper-right corner (m).
    pub hi: Vec2,
    /// Periodic along x.
    pub x: bool,
    /// Periodic along y.
    pub y: bool,
    /// Lees–Edwards shear rate γ̇ (1/s): the image above moves at +γ̇ L_y along x; 0 for a
    /// plain periodic cell.
    pub shear_rate: f64,
    /// How far the sample's positions are ahead of its time label (s): the offset is taken at
    /// t + `lag`. 0 for a live world ([`World::time`] is the time of its positions); Δt for
    /// dem2d's saved snapshots, which carry the time of the step's start (the time-series
    /// row's time) and the positions at its end.
    pub lag: f64,
}

/// Image indices (i_x, i_y).
type Img = (i64, i64);

impl PeriodicCell {
    /// A cell, checked: a positive finite size, at least one periodic axis, shear only on a
    /// doubly periodic cell.
    pub fn new(lo: Vec2, hi: Vec2, x: bool, y: bool, shear_rate: f64) -> Result<Self, CgError> {
        let c = Self {
            lo,
            hi,
            x,
            y,
            shear_rate,
            lag: 0.0,
        };
        c.validate()?;
        Ok(c)
    }

    /// The engine's periodic cell.
    pub fn of_boundary(b: &Boundary) -> Self {
        Self {
            lo: b.lo,
            hi: b.hi,
            x: b.px,
            y: b.py,
            shear_rate: b.shear_rate,
            lag: 0.0,
        }
    }

    /// The periodic cell of `world`, `None` when no axis is periodic.
    pub fn of_world(world: &World) -> Option<Self> {
        world.boundary().map(Self::of_boundary)
    }

    /// Checks the cell (see [`PeriodicCell::new`]).
    pub fn validate(&self) -> Result<(), CgError> {
        let l = self.size();
        if !(self.lo.is_finite() && l.is_finite() && l.x > 0.0 && l.y > 0.0) {
            return Err(CgError::Config(format!(
                "periodic cell from ({}, {}) to ({}, {}) m must have a positive, finite size",
                self.lo.x, self.lo.y, self.hi.x, self.hi.y
            )));
        }
        if !(self.x || self.y) {
            return Err(CgError::Config(
                "periodic cell with neither x nor y periodic".into(),
            ));
        }
        if !self.lag.is_finite() {
            return Err(CgError::Config(format!(
                "time lag {} s of the periodic cell must be finite",
                self.lag
            )));
        }
        if !self.shear_rate.is_finite() || (self.shear_rate != 0.0 && !(self.x && self.y)) {
            return Err(CgError::Config(format!(
                "shear rate {} 1/s of the periodic cell: must be finite, and non-zero only when both x and y are periodic",
                self.shear_rate
            )));
        }
        Ok(())
    }

    /// Side lengths L (m).
    pub fn size(&self) -> Vec2 {
        self.hi - self.lo
    }

    /// γ̇ L_y (m/s): the velocity of the image above relative to the cell.
    pub fn shear_speed(&self) -> f64 {
        self.shear_rate * self.size().y
    }

    /// The Lees–Edwards offset s at time `t` (s): γ̇ L_y t wrapped into [0, L_x) (m); 0 without
    /// shear. The same as `dem2d_engine::Boundary::offset_at`.
    pub fn offset_at(&self, t: f64) -> f64 {
        if self.shear_rate == 0.0 {
            return 0.0;
        }
        (self.shear_speed() * t).rem_euclid(self.size().x)
    }

    /// Displacement of image (i_x, i_y) for the offset `s` (m).
    fn shift(&self, (ix, iy): Img, s: f64) -> Vec2 {
        let l = self.size();
        Vec2::new(ix as f64 * l.x + iy as f64 * s, iy as f64 * l.y)
    }

    /// A grid of spacing about `spacing` (m) for this cell: along a periodic axis n =
    /// ⌈L/spacing⌉ nodes at lo + (k + ½) L/n (the cell exactly once, spacing L/n ≤ `spacing`);
    /// along a non-periodic axis the nodes of [`Grid::covering`] from `min` to `max` (m).
    pub fn grid(&self, min: Vec2, max: Vec2, spacing: f64) -> Grid {
        let mut g = Grid::covering(min, max, spacing);
        let l = self.size();
        let n = |l: f64| ((l / spacing - 1e-9).ceil().max(1.0)) as usize;
        if self.x {
            g.nx = n(l.x);
            g.spacing.x = l.x / g.nx as f64;
            g.origin.x = self.lo.x + 0.5 * g.spacing.x;
        }
        if self.y {
            g.ny = n(l.y);
            g.spacing.y = l.y / g.ny as f64;
            g.origin.y = self.lo.y + 0.5 * g.spacing.y;
        }
        g
    }

    /// Refuses a grid that reaches beyond the cell along a periodic axis (its nodes there would
    /// repeat others: fields integrated over the grid would count discs twice).
    pub fn check_grid(&self, g: &Grid) -> Result<(), CgError> {
        for (axis, periodic, o, h, n, lo, hi) in [
            (
                "x",
                self.x,
                g.origin.x,
                g.spacing.x,
                g.nx,
                self.lo.x,
                self.hi.x,
            ),
            (
                "y",
                self.y,
                g.origin.y,
                g.spacing.y,
                g.ny,
                self.lo.y,
                self.hi.y,
            ),
        ] {
            let last = o + (n as f64 - 1.0) * h;
            let tol = 1e-9 * (hi - lo);
            if periodic && (o < lo - tol || last >= hi - tol) {
                return Err(CgError::Config(format!(
                    "the grid's nodes along {axis} run from {o} to {last} m, beyond the periodic \
                     cell [{lo}, {hi}) m: along a periodic axis the grid must lie within the cell \
                     (PeriodicCell::grid builds one that covers it once)"
                )));
            }
        }
        Ok(())
    }

    /// Brings `x` (and `v`) into the cell with the offset `s`; returns the displacement added.
    fn wrap(&self, s: f64, x: &mut Vec2, v: &mut Vec2) -> Vec2 {
        let l = self.size();
        let x0 = *x;
        if self.y {
            let k = ((x.y - self.lo.y) / l.y).floor();
            if k != 0.0 {
                x.y -= k * l.y;
                x.x -= k * s;
                v.x -= k * self.shear_speed();
            }
        }
        if self.x {
            let k = ((x.x - self.lo.x) / l.x).floor();
            x.x -= k * l.x;
        }
        *x - x0
    }

    /// The image (i_x, i_y) that takes `from` nearest to `to` (minimum image), offset `s`.
    fn nearest_image(&self, from: Vec2, to: Vec2, s: f64) -> Img {
        let l = self.size();
        let mut d = to - from;
        let mut iy = 0;
        if self.y {
            iy = (d.y / l.y).round() as i64;
            d.y -= iy as f64 * l.y;
            d.x -= iy as f64 * s;
        }
        let ix = if self.x {
            (d.x / l.x).round() as i64
        } else {
            0
        };
        (ix, iy)
    }

    /// Whether the box [a, b] (corners in any order) comes within `reach` (m) of the cell along
    /// its periodic axes.
    fn near(&self, a: Vec2, b: Vec2, reach: f64) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        (!self.x || (hi.x >= self.lo.x - reach && lo.x <= self.hi.x + reach))
            && (!self.y || (hi.y >= self.lo.y - reach && lo.y <= self.hi.y + reach))
    }

    /// The discs of `input` brought into the cell, followed by their images that come within
    /// `cutoff` + the longest branch vector (m) of the cell, and every contact (each once per
    /// image of its branch that comes within `cutoff` of the cell) between those discs. Disc k
    /// of the input stays disc k. See the module documentation.
    pub fn unfold(&self, input: &CgInput, cutoff: f64) -> Result<Snapshot, CgError> {
        self.validate()?;
        let s = self.offset_at(input.time + self.lag);
        let n = input.len();
        let mut out = Snapshot {
            time: input.time,
            positions: input.positions.to_vec(),
            velocities: input.velocities.to_vec(),
            masses: input.masses.to_vec(),
            radii: input.radii.to_vec(),
            contacts: Vec::new(),
        };
        let moved: Vec<Vec2> = out
            .positions
            .iter_mut()
            .zip(out.velocities.iter_mut())
            .map(|(x, v)| self.wrap(s, x, v))
            .collect();
        // The contacts as (i, j, image of j seen from i's wrapped position, branch end).
        let mut branches = Vec::with_capacity(input.contacts.len());
        let mut longest: f64 = 0.0;
        for c in input.contacts {
            let a = out.positions[c.i];
            let (j, end) = match c.partner {
                CgPartner::Boundary(p) => (None, p + moved[c.i]),
                CgPartner::Disc(j) => {
                    let img = self.nearest_image(out.positions[j], a, s);
                    (Some((j, img)), out.positions[j] + self.shift(img, s))
                }
                CgPartner::Image(j, shift) => {
                    // The branch end as given (exact); the image only names the disc copy.
                    let q = input.positions[j] + shift + moved[c.i];
                    let img = self.nearest_image(out.positions[j], q, s);
                    let miss = (out.positions[j] + self.shift(img, s) - q).length();
                    if miss > 1e-3 * self.size().min_element() {
                        return Err(CgError::Input(format!(
                            "contact of discs {} and {j}: its image shift ({}, {}) m is not a \
                             displacement of the periodic cell at t = {} s (off by {miss} m)",
                            c.i, shift.x, shift.y, input.time
                        )));
                    }
                    (Some((j, img)), q)
                }
            };
            longest = longest.max((end - a).length());
            branches.push((c, j, end));
        }
        let reach = cutoff + longest * (1.0 + 1e-9) + 1e-12 * self.size().max_element();

        // Images of the discs within reach of the cell.
        let ys: &[i64] = if self.y { &[-1, 0, 1] } else { &[0] };
        let xs: &[i64] = if self.x { &[-2, -1, 0, 1, 2] } else { &[0] };
        let mut index: HashMap<(usize, Img), usize> = HashMap::new();
        for i in 0..n {
            index.insert((i, (0, 0)), i);
            let (x, v) = (out.positions[i], out.velocities[i]);
            for &iy in ys {
                for &ix in xs {
                    if (ix, iy) == (0, 0) {
                        continue;
                    }
                    let p = x + self.shift((ix, iy), s);
                    if self.near(p, p, reach) {
                        index.insert((i, (ix, iy)), out.positions.len());
                        out.positions.push(p);
                        out.velocities
                            .push(v + Vec2::new(iy as f64 * self.shear_speed(), 0.0));
                        out.masses.push(input.masses[i]);
                        out.radii.push(input.radii[i]);
                    }
                }
            }
        }

        // Each branch and its images near the cell.
        for (c, j, end) in branches {
            let a = out.positions[c.i];
            for &iy in ys {
                for &ix in xs {
                    let d = self.shift((ix, iy), s);
                    if !self.near(a + d, end + d, cutoff) {
                        continue;
                    }
                    let missing = || {
                        CgError::Input(format!(
                            "contact of disc {}: an image needed near the periodic cell is missing",
                            c.i
                        ))
                    };
                    let i2 = *index.get(&(c.i, (ix, iy))).ok_or_else(missing)?;
                    let partner = match j {
                        None => CgPartner::Boundary(end + d),
                        Some((j, (jx, jy))) => {
                            let j2 = *index.get(&(j, (jx + ix, jy + iy))).ok_or_else(missing)?;
                            // Zero but for rounding (or for an offset a rounding off the
                            // engine's): the branch ends exactly where it was given.
                            let rest = end + d - out.positions[j2];
                            if rest == Vec2::ZERO {
                                CgPartner::Disc(j2)
                            } else {
                                CgPartner::Image(j2, rest)
                            }
                        }
                    };
                    out.contacts.push(CgContact {
                        i: i2,
                        partner,
                        force: c.force,
                    });
                }
            }
        }
        Ok(out)
    }
}
