//! Particle sources (inlets) and sinks.
//!
//! A source inserts discs over time at a rate in a rectangular region, with a given velocity
//! and size distribution, only where a new disc overlaps no disc and no wall (the cascade's
//! inlet, paper §3.2). When the region is full the insertion waits and retries the next step;
//! the count of failed attempts is kept. A sink removes the discs whose centre enters its
//! region and counts them and their mass. Both act between steps; each source draws from its
//! own seeded generator, so runs repeat exactly.

use crate::contact::geometry::{distance_squared_to_segment, ArcGeometry};
use crate::math::{Aabb, Vec2};
use crate::rng::Rng;

/// Distribution of the radii of inserted discs (m).
#[derive(Debug, Clone, PartialEq)]
pub enum SizeDistribution {
    /// Every disc has this radius.
    Fixed(f64),
    /// Uniform in [min, max].
    Uniform {
        /// Smallest radius (m).
        min: f64,
        /// Largest radius (m).
        max: f64,
    },
    /// Normal with the given mean and standard deviation, truncated to [min, max] by redrawing.
    Normal {
        /// Mean radius (m).
        mean: f64,
        /// Standard deviation (m).
        std_dev: f64,
        /// Smallest radius (m).
        min: f64,
        /// Largest radius (m).
        max: f64,
    },
    /// Discrete radii with relative weights: `(radius (m), weight)`.
    Choice(Vec<(f64, f64)>),
}

impl SizeDistribution {
    /// Smallest radius that can be drawn (m).
    pub fn min_radius(&self) -> f64 {
        match self {
            SizeDistribution::Fixed(r) => *r,
            SizeDistribution::Uniform { min, .. } | SizeDistribution::Normal { min, .. } => *min,
            SizeDistribution::Choice(c) => c.iter().map(|x| x.0).fold(f64::INFINITY, f64::min),
        }
    }

    /// Largest radius that can be drawn (m).
    pub fn max_radius(&self) -> f64 {
        match self {
            SizeDistribution::Fixed(r) => *r,
            SizeDistribution::Uniform { max, .. } | SizeDistribution::Normal { max, .. } => *max,
            SizeDistribution::Choice(c) => c.iter().map(|x| x.0).fold(0.0, f64::max),
        }
    }

    /// Checks the parameters; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let ok = |r: f64| r.is_finite() && r > 0.0;
        match self {
            SizeDistribution::Fixed(r) if !ok(*r) => Err(format!("radius {r} m must be > 0")),
            SizeDistribution::Uniform { min, max } | SizeDistribution::Normal { min, max, .. }
                if !(ok(*min) && ok(*max) && min <= max) =>
            {
                Err(format!(
                    "radius range [{min}, {max}] m must have 0 < min ≤ max"
                ))
            }
            SizeDistribution::Normal { std_dev, .. }
                if !(std_dev.is_finite() && *std_dev >= 0.0) =>
            {
                Err(format!("standard deviation {std_dev} m must be ≥ 0"))
            }
            SizeDistribution::Choice(c)
                if c.is_empty() || c.iter().any(|&(r, w)| !(ok(r) && w.is_finite() && w > 0.0)) =>
            {
                Err("a choice of radii needs at least one (radius > 0, weight > 0)".into())
            }
            _ => Ok(()),
        }
    }

    /// Draws one radius (m).
    pub fn sample(&self, rng: &mut Rng) -> f64 {
        match self {
            SizeDistribution::Fixed(r) => *r,
            SizeDistribution::Uniform { min, max } => rng.range(*min, *max),
            SizeDistribution::Normal {
                mean,
                std_dev,
                min,
                max,
            } => {
                for _ in 0..64 {
                    let r = mean + std_dev * rng.normal();
                    if (*min..=*max).contains(&r) {
                        return r;
                    }
                }
                mean.clamp(*min, *max)
            }
            SizeDistribution::Choice(c) => {
                let total: f64 = c.iter().map(|x| x.1).sum();
                let mut u = rng.uniform() * total;
                for &(r, w) in c {
                    if u < w {
                        return r;
                    }
                    u -= w;
                }
                c[c.len() - 1].0
            }
        }
    }
}

/// An inlet: inserts discs in `region` at `rate` per second between `start` and `end`.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Name, for outputs.
    pub name: String,
    /// Where disc centres are placed (m); a disc lies wholly inside it.
    pub region: Aabb,
    /// Discs per second (1/s).
    pub rate: f64,
    /// Discs inserted at once at `start`, before the rate applies.
    pub initial: u32,
    /// Start time (s).
    pub start: f64,
    /// End time (s); `f64::INFINITY` for none.
    pub end: f64,
    /// Stop after this many discs in all (`None`: no limit).
    pub max_count: Option<u64>,
    /// Velocity of inserted discs (m/s).
    pub velocity: Vec2,
    /// Angular velocity of inserted discs (rad/s).
    pub omega: f64,
    /// Radii of inserted discs.
    pub size: SizeDistribution,
    /// Material index.
    pub material: usize,
    /// Random placements tried per disc and step before waiting for the next step.
    pub attempts: u32,
    /// Seed of this source's generator (combined with the world's seed).
    pub seed: u64,
}

/// Running state of a source.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceState {
    /// Discs owed but not yet placed (fractional part of rate × time).
    pub owed: f64,
    /// Discs inserted so far.
    pub inserted: u64,
    /// Placements that failed because the region was full.
    pub failed_attempts: u64,
    /// Whether the initial batch has been placed.
    pub started: bool,
    /// The source's generator.
    pub rng: Rng,
}

/// A sink: removes discs whose centre enters `region`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sink {
    /// Name, for outputs.
    pub name: String,
    /// Region (m).
    pub region: Aabb,
    /// Discs removed so far.
    pub removed: u64,
    /// Mass of the discs removed so far (kg; the discs' masses as the mass model gives them,
    /// per `contact.thickness` for the disc model), summed in the order of removal.
    pub mass_removed: f64,
}

impl Sink {
    /// A sink named `name` over `region` (m) that has removed nothing yet.
    pub fn new(name: impl Into<String>, region: Aabb) -> Self {
        Self {
            name: name.into(),
            region,
            removed: 0,
            mass_removed: 0.0,
        }
    }
}

/// Whether a disc of radius `r` at `p` would overlap any disc or wall (segments `wall_p[k]` →
/// `wall_q[k]`, or the arc `arcs[k]` where there is one); `near(p, x)` is the separation
/// x − p (the nearest image on a periodic cell).
#[allow(clippy::too_many_arguments)]
pub(crate) fn is_free(
    p: Vec2,
    r: f64,
    positions: &[Vec2],
    radius: &[f64],
    wall_p: &[Vec2],
    wall_q: &[Vec2],
    arcs: &[Option<ArcGeometry>],
    near: impl Fn(Vec2, Vec2) -> Vec2,
) -> bool {
    let discs_clear = positions.iter().zip(radius).all(|(&x, &rx)| {
        let c = r + rx;
        near(p, x).length_squared() >= c * c
    });
    discs_clear
        && wall_p.iter().zip(wall_q).zip(arcs).all(|((&a, &b), arc)| {
            let d2 = match arc {
                Some(arc) => (arc.closest_point(p) - p).length_squared(),
                None => distance_squared_to_segment(p, a, b),
            };
            d2 >= r * r
        })
}

/// A random centre for a disc of radius `r` wholly inside `region`; `None` if it cannot fit.
pub(crate) fn random_centre(region: &Aabb, r: f64, rng: &mut Rng) -> Option<Vec2> {
    let lo = region.min + Vec2::splat(r);
    let hi = region.max - Vec2::splat(r);
    if lo.x > hi.x || lo.y > hi.y {
        return None;
    }
    Some(Vec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y)))
}

/// One placement attempt of source `s`: a radius drawn from its distribution, then a centre
/// for it (`None` if the disc cannot fit in the region), both from `rng`.
pub(crate) fn source_attempt(s: &Source, rng: &mut Rng) -> Option<(Vec2, f64)> {
    let r = s.size.sample(rng);
    random_centre(&s.region, r, rng).map(|c| (c, r))
}
