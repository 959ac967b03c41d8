//! `[domain] periodic`, `shear_rate`, `initial_profile`: the periodic cell, the checks that
//! only a periodic domain needs (walls across a seam, a cell too small for the cells of the
//! broad phase) and the random velocities of `velocity_spread`.

use dem2d_engine::{Aabb, Boundary, DiscInit, Periodicity, Rng, Vec2, Wall};

use crate::error::ScenarioError;
use crate::schema::DomainFile;

/// The validator's error maker, as a closure (key, what was wrong, what is allowed).
pub(crate) type Err<'a> = &'a dyn Fn(&str, String, &str) -> ScenarioError;

/// Parses `periodic`, `shear_rate` of `[domain]` (the cell is `cell`).
pub(crate) fn periodicity(
    err: Err,
    d: &DomainFile,
    cell: &Aabb,
) -> Result<Periodicity, ScenarioError> {
    let mut p = Periodicity::default();
    for axis in d.periodic.iter().flatten() {
        let slot = match axis.as_str() {
            "x" => &mut p.x,
            "y" => &mut p.y,
            other => {
                let hint = match other.to_ascii_lowercase().as_str() {
                    "x" | "horizontal" => " (did you mean \"x\"?)",
                    "y" | "vertical" => " (did you mean \"y\"?)",
                    _ => "",
                };
                return Err(err(
                    "domain.periodic",
                    format!("unknown axis \"{other}\"{hint}"),
                    "a list of axes: [\"x\"], [\"y\"] or [\"x\", \"y\"]",
                ));
            }
        };
        if *slot {
            return Err(err(
                "domain.periodic",
                format!("axis \"{axis}\" is listed twice"),
                "each axis once: [\"x\"], [\"y\"] or [\"x\", \"y\"]",
            ));
        }
        *slot = true;
    }
    if let Some(g) = d.shear_rate {
        if !g.is_finite() {
            return Err(err(
                "domain.shear_rate",
                format!("{g} 1/s"),
                "a finite shear rate γ̇ (1/s)",
            ));
        }
        if g != 0.0 && !(p.x && p.y) {
            return Err(err(
                "domain.shear_rate",
                format!(
                    "shear_rate = {g} 1/s (Lees–Edwards) with periodic = {:?}",
                    d.periodic.clone().unwrap_or_default()
                ),
                "a doubly periodic cell: periodic = [\"x\", \"y\"]",
            ));
        }
        p.shear_rate = g;
    }
    if d.initial_profile == Some(true) && p.shear_rate == 0.0 {
        return Err(err(
            "domain.initial_profile",
            "initial_profile = true without a shear rate".into(),
            "initial_profile with a Lees–Edwards cell (shear_rate ≠ 0)",
        ));
    }
    p.validate(Some(cell))
        .map_err(|e| err("domain.periodic", e, "see docs/scenario.md, [domain]"))?;
    Ok(p)
}

/// Refuses walls that cross a periodic side: along a periodic axis a wall must lie within the
/// cell, or span it (parallel to the axis with its ends on or past both sides: it is then an
/// infinite line, [`Boundary::spans`]).
pub(crate) fn check_walls(
    err: Err,
    b: &Boundary,
    walls: &[Wall],
    keys: &[String],
) -> Result<(), ScenarioError> {
    for (w, key) in walls.iter().zip(keys) {
        let span = b.spans(w.p, w.q);
        for (a, name) in [(0usize, "x"), (1, "y")] {
            if ![b.px, b.py][a] || span[a] {
                continue;
            }
            let tol = 1e-12 * b.l[a];
            let out = |v: f64| v < b.lo[a] - tol || v > b.hi[a] + tol;
            if out(w.p[a]) || out(w.q[a]) {
                return Err(err(
                    key,
                    format!(
                        "wall `{}` from ({}, {}) to ({}, {}) crosses the periodic side along {name} \
                         (the cell is {} to {} m)",
                        w.name, w.p.x, w.p.y, w.q.x, w.q.y, b.lo[a], b.hi[a]
                    ),
                    "walls inside the periodic cell, or walls parallel to the periodic axis \
                     spanning the whole cell (they are then infinite lines)",
                ));
            }
        }
    }
    Ok(())
}

/// Refuses a periodic cell with fewer than two broad-phase cells (2 R_max + skin) across a
/// periodic axis.
pub(crate) fn check_cell_size(
    err: Err,
    b: &Boundary,
    r_max: f64,
    skin: f64,
) -> Result<(), ScenarioError> {
    let c = 2.0 * r_max + skin;
    for (a, name) in [(0usize, "x"), (1, "y")] {
        if [b.px, b.py][a] && b.l[a] < 2.0 * c {
            return Err(err(
                "domain.max",
                format!(
                    "the periodic cell is {} m along {name}, less than two cells of 2 R_max + skin = {c} m",
                    b.l[a]
                ),
                &format!("a periodic side of at least {} m (two cells)", 2.0 * c),
            ));
        }
    }
    Ok(())
}

/// Adds Gaussian velocities of standard deviation `sigma` (m/s) per component to `discs`,
/// then removes their mean so that the entry has the momentum it had before (for equal
/// masses; the mean removed is the plain average of the drawn velocities).
pub(crate) fn add_velocity_spread(discs: &mut [DiscInit], sigma: f64, rng: &mut Rng) {
    if sigma == 0.0 || discs.is_empty() {
        return;
    }
    let drawn: Vec<Vec2> = discs
        .iter()
        .map(|_| Vec2::new(rng.normal(), rng.normal()) * sigma)
        .collect();
    let mean = drawn.iter().fold(Vec2::ZERO, |a, &v| a + v) / drawn.len() as f64;
    for (d, v) in discs.iter_mut().zip(drawn) {
        d.velocity += v - mean;
    }
}

/// Adds the Lees–Edwards profile u_x = γ̇ (y − y_mid) of the cell `b` to every disc.
pub(crate) fn add_shear_profile(discs: &mut [DiscInit], b: &Boundary) {
    let y_mid = 0.5 * (b.lo.y + b.hi.y);
    for d in discs {
        d.velocity.x += b.shear_rate * (d.position.y - y_mid);
    }
}
