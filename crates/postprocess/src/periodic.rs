//! Periodic runs: the cell from the run's `run.toml`, and contacts across a periodic side.
//!
//! A run on a periodic domain (`[domain] periodic = ["x"]`, `["y"]` or both, with
//! `shear_rate` for Lees–Edwards) is coarse-grained on its cell ([`dem2d_fields::periodic`]):
//! the grid covers the cell once along its periodic axes and the kernel wraps across them, the
//! Lees–Edwards images shifted by the offset s = γ̇ L_y t (modulo L_x) at each snapshot's time.

use crate::PostError;
use dem2d_fields::{CgPartner, PeriodicCell, Vec2};
use dem2d_output::{ContactRecord, Snapshot};
use std::path::Path;

/// The periodic cell of the run in `dir`, from `[domain]` of its `run.toml` (with
/// [`PeriodicCell::lag`] = `[time] dt`); `None` when the run has no `run.toml`, no domain or
/// no periodic axis.
pub fn run_cell(dir: &Path) -> Result<Option<PeriodicCell>, PostError> {
    let path = dir.join(dem2d_output::names::RUN_TOML);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(None);
    };
    let bad = |what: String| PostError::Invalid(format!("{}: [domain] {what}", path.display()));
    let table: toml::Table = toml::from_str(&text)
        .map_err(|e| PostError::Invalid(format!("{}: {e}", path.display())))?;
    let Some(domain) = table.get("domain").and_then(|d| d.as_table()) else {
        return Ok(None);
    };
    let axes: Vec<&str> = match domain.get("periodic") {
        None => Vec::new(),
        Some(v) => v
            .as_array()
            .and_then(|a| a.iter().map(|x| x.as_str()).collect::<Option<Vec<_>>>())
            .ok_or_else(|| bad("periodic must be a list of \"x\" and \"y\"".into()))?,
    };
    let (x, y) = (axes.contains(&"x"), axes.contains(&"y"));
    if !(x || y) {
        return Ok(None);
    }
    let pair = |key: &str| -> Result<Vec2, PostError> {
        let v = domain
            .get(key)
            .and_then(|v| v.as_array())
            .filter(|a| a.len() == 2)
            .ok_or_else(|| bad(format!("{key} must be [x, y] (m)")))?;
        let num = |t: &toml::Value| {
            t.as_float()
                .or_else(|| t.as_integer().map(|i| i as f64))
                .ok_or_else(|| bad(format!("{key} must be [x, y] (m)")))
        };
        Ok(Vec2::new(num(&v[0])?, num(&v[1])?))
    };
    let shear_rate = match domain.get("shear_rate") {
        None => 0.0,
        Some(v) => v
            .as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(|| bad("shear_rate must be a number (1/s)".into()))?,
    };
    let mut cell = PeriodicCell::new(pair("min")?, pair("max")?, x, y, shear_rate)
        .map_err(|e| bad(e.to_string()))?;
    // A snapshot is labelled with the time of its step's start and holds the positions at its
    // end: the offset is taken one Δt later.
    cell.lag = table
        .get("time")
        .and_then(|t| t.get("dt"))
        .and_then(|v| v.as_float())
        .unwrap_or(0.0);
    Ok(Some(cell))
}

/// The coarse-graining partner of a saved disc–disc contact with disc b at index `j` of
/// `snap`: [`CgPartner::Image`] when the contact line ends at an image of b (a contact across
/// a periodic side, the line's second point farther from b's centre than the two radii),
/// [`CgPartner::Disc`] otherwise. Files written before seam contacts were saved with their
/// image end at b's centre; on a periodic cell those are taken at b's nearest image.
pub fn disc_partner(snap: &Snapshot, i: usize, j: usize, c: &ContactRecord) -> CgPartner {
    let shift = c.b_point - snap.position[j];
    if shift.length() > snap.radius[i] + snap.radius[j] {
        CgPartner::Image(j, shift)
    } else {
        CgPartner::Disc(j)
    }
}
