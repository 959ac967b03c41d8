//! Analyses of two flows from the files of finished runs: a silo's discharge through a sink
//! (`dem2d discharge`) and plane shear between rough plates (`dem2d shear`).
//!
//! **Discharge.** From the cumulative count of discs a run's sinks removed (`sink_removed` in
//! `timeseries.csv`, see `dem2d_output::csv`), [`discharge`] takes the middle half of the
//! discharge, from 25 % to 75 % of the discs removed by the end, and its four quarters (each
//! an eighth of the discs): the rate over each quarter and over the half, discs/s and kg/s,
//! the crossing times interpolated linearly between rows. [`beverloo_fit`] fits Beverloo's
//! law in 2D, W = C ρ_2D √g (D − k d)^{3/2}, to the mass rates W (kg/s) of several outlet
//! widths D (m): W^{2/3} is linear in D, so a least-squares line gives k d (its root) and C
//! (from its slope).
//!
//! **Plane shear.** From the force the discs exert on the top plate (its wall and the discs it
//! drives: `force_x_<wall>`, `force_y_<wall>`, `force_x_<wall>_discs`, `force_y_<wall>_discs`)
//! per unit length of the plate, σ_yy = F_y / L and σ_xy = F_x / L (N/m), averaged over the
//! rows of a steady window, [`plane_shear`] gives μ = −σ_xy/σ_yy, and from the snapshots of that
//! window the shear rate γ̇ (1/s): the least-squares slope of v_x against y over the free discs
//! of the core (the middle half of the gap between the plates, whose positions are the mean
//! heights of the fixed and of the driven discs in each snapshot). The inertial number is
//! I = γ̇ d / √(σ_yy/ρ_2D), d the mean diameter of the free discs and ρ_2D the density (kg/m³)
//! times `contact.thickness` (m), the masses per unit area of the disc mass model.

use crate::PostError;
use dem2d_output::{names, read_pvd, read_snapshot, read_timeseries};
use std::path::Path;

/// The middle half of a discharge and its four quarters (see the module's documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Discharge {
    /// Discs removed by the end of the series.
    pub total: f64,
    /// Times (s) at which 25, 37.5, 50, 62.5 and 75 % of `total` had been removed.
    pub marks: [f64; 5],
    /// Rate over each quarter of the middle half (discs/s).
    pub quarters: [f64; 4],
    /// Rate over the middle half (discs/s).
    pub rate: f64,
    /// Mass rate over the middle half (kg/s); NaN without masses.
    pub mass_rate: f64,
    /// Largest |quarter − rate| / rate.
    pub spread: f64,
}

/// The time at which the non-decreasing `count(t)` first reaches `level`, interpolated
/// linearly between the samples.
fn crossing(time: &[f64], count: &[f64], level: f64) -> Option<f64> {
    let k = count.iter().position(|&c| c >= level)?;
    if k == 0 {
        return Some(time[0]);
    }
    let (c0, c1) = (count[k - 1], count[k]);
    let (t0, t1) = (time[k - 1], time[k]);
    Some(if c1 > c0 {
        t0 + (level - c0) / (c1 - c0) * (t1 - t0)
    } else {
        t1
    })
}

/// Linear interpolation of `y(x)` at `x0` (x increasing), clamped to the ends.
fn interpolate(x: &[f64], y: &[f64], x0: f64) -> f64 {
    let k = x.partition_point(|&v| v < x0);
    if k == 0 {
        return y[0];
    }
    if k >= x.len() {
        return y[x.len() - 1];
    }
    let (a, b) = (x[k - 1], x[k]);
    if b > a {
        y[k - 1] + (x0 - a) / (b - a) * (y[k] - y[k - 1])
    } else {
        y[k]
    }
}

/// The discharge of a series of times (s, increasing), cumulative counts removed and their
/// cumulative mass (kg; empty: no mass rate). Refused when fewer than 16 discs were removed
/// (the quarters would hold two discs each) or the arrays differ in length.
pub fn discharge(time: &[f64], removed: &[f64], mass: &[f64]) -> Result<Discharge, PostError> {
    if time.len() != removed.len() || !(mass.is_empty() || mass.len() == time.len()) {
        return Err(PostError::Invalid(
            "discharge: times, counts and masses differ in length".into(),
        ));
    }
    let total = removed.iter().copied().fold(0.0, f64::max);
    if total.is_nan() || total < 16.0 {
        return Err(PostError::Invalid(format!(
            "discharge: {total} discs removed, too few to measure a rate (at least 16)"
        )));
    }
    let mut marks = [0.0; 5];
    for (k, m) in marks.iter_mut().enumerate() {
        let level = total * (0.25 + 0.125 * k as f64);
        *m = crossing(time, removed, level).ok_or_else(|| {
            PostError::Invalid(format!("discharge: the count never reaches {level}"))
        })?;
    }
    let mut quarters = [0.0; 4];
    for k in 0..4 {
        quarters[k] = total * 0.125 / (marks[k + 1] - marks[k]);
    }
    let rate = total * 0.5 / (marks[4] - marks[0]);
    let mass_rate = if mass.is_empty() {
        f64::NAN
    } else {
        (interpolate(time, mass, marks[4]) - interpolate(time, mass, marks[0]))
            / (marks[4] - marks[0])
    };
    let spread = quarters
        .iter()
        .map(|q| (q - rate).abs() / rate)
        .fold(0.0, f64::max);
    Ok(Discharge {
        total,
        marks,
        quarters,
        rate,
        mass_rate,
        spread,
    })
}

/// A column of a time series by name.
fn column(
    header: &[String],
    rows: &[Vec<f64>],
    name: &str,
    file: &Path,
) -> Result<Vec<f64>, PostError> {
    let k = header.iter().position(|h| h == name).ok_or_else(|| {
        PostError::Invalid(format!(
            "{}: no column `{name}` (columns: {})",
            file.display(),
            header.join(", ")
        ))
    })?;
    Ok(rows.iter().map(|r| r[k]).collect())
}

/// The discharge of the run in `dir`, from the sink columns of its `timeseries.csv`; also
/// returns the time (s) and count columns.
pub fn discharge_of_run(dir: &Path) -> Result<(Discharge, Vec<f64>, Vec<f64>), PostError> {
    let file = dir.join(names::TIMESERIES);
    let (header, rows) = read_timeseries(&file)?;
    let time = column(&header, &rows, "time", &file)?;
    let removed = column(&header, &rows, "sink_removed", &file).map_err(|_| {
        PostError::Invalid(format!(
            "{}: no `sink_removed` column: the run has no [[sinks]] (or was written before \
             sinks were counted)",
            file.display()
        ))
    })?;
    let mass = column(&header, &rows, "sink_mass_removed", &file)?;
    Ok((discharge(&time, &removed, &mass)?, time, removed))
}

/// Beverloo's law fitted to mass rates: W = C ρ_2D √g (D − k d)^{3/2}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beverloo {
    /// The dimensionless prefactor C.
    pub c: f64,
    /// The empty-annulus width k (in disc diameters).
    pub k: f64,
    /// Largest relative deviation of a measured rate from the fit.
    pub worst: f64,
}

/// Fits [`Beverloo`] to outlet widths `widths` (m) and mass rates `rates` (kg/s), for discs of
/// mean diameter `d` (m), bulk density `rho_2d` (kg/m², mass per unit area of the packing) and
/// gravity `g` (m/s²). Needs two widths at least, and positive rates.
pub fn beverloo_fit(
    widths: &[f64],
    rates: &[f64],
    d: f64,
    rho_2d: f64,
    g: f64,
) -> Result<Beverloo, PostError> {
    let n = widths.len();
    if n < 2 || rates.len() != n || rates.iter().any(|&w| w.is_nan() || w <= 0.0) {
        return Err(PostError::Invalid(
            "Beverloo fit: give at least two outlet widths, each with a positive mass rate".into(),
        ));
    }
    if !(d > 0.0 && rho_2d > 0.0 && g > 0.0) {
        return Err(PostError::Invalid(
            "Beverloo fit: the diameter, density and gravity must be > 0".into(),
        ));
    }
    // W^{2/3} = s (D − k d), s = (C ρ_2D √g)^{2/3}.
    let y: Vec<f64> = rates.iter().map(|w| w.powf(2.0 / 3.0)).collect();
    let mx = widths.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxy: f64 = (0..n).map(|i| (widths[i] - mx) * (y[i] - my)).sum();
    let sxx: f64 = widths.iter().map(|x| (x - mx).powi(2)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return Err(PostError::Invalid(
            "Beverloo fit: the outlet widths must differ".into(),
        ));
    }
    let s = sxy / sxx;
    let root = mx - my / s;
    let c = s.powf(1.5) / (rho_2d * g.sqrt());
    let worst = (0..n)
        .map(|i| {
            let fit = c * rho_2d * g.sqrt() * (widths[i] - root).max(0.0).powf(1.5);
            (rates[i] - fit).abs() / rates[i]
        })
        .fold(0.0, f64::max);
    Ok(Beverloo {
        c,
        k: root / d,
        worst,
    })
}

/// The least-squares slope of `v` against `y` (1/s for m/s against m); NaN for fewer than two
/// distinct heights.
pub fn slope(y: &[f64], v: &[f64]) -> f64 {
    let n = y.len().min(v.len());
    if n < 2 {
        return f64::NAN;
    }
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let mv = v[..n].iter().sum::<f64>() / n as f64;
    let syv: f64 = (0..n).map(|i| (y[i] - my) * (v[i] - mv)).sum();
    let syy: f64 = (0..n).map(|i| (y[i] - my).powi(2)).sum();
    syv / syy
}

/// The core of a plane-shear snapshot: the heights `y` (m), velocities `vx` (m/s) of the free
/// discs (kind 0) in the middle half of the gap between the mean height of the fixed discs
/// (kind 1) and that of the driven ones (kind 2), appended to `out_y`, `out_v`. Returns the
/// gap (m), or `None` without both plates.
pub fn core_of(
    y: &[f64],
    vx: &[f64],
    kind: &[u8],
    out_y: &mut Vec<f64>,
    out_v: &mut Vec<f64>,
) -> Option<f64> {
    let mean = |k: u8| {
        let (s, n) = (y.iter().zip(kind))
            .filter(|(_, &t)| t == k)
            .fold((0.0, 0usize), |(s, n), (y, _)| (s + y, n + 1));
        (n > 0).then(|| s / n as f64)
    };
    let (lo, hi) = (mean(1)?, mean(2)?);
    let gap = hi - lo;
    let (a, b) = (lo + 0.25 * gap, hi - 0.25 * gap);
    for i in 0..y.len().min(vx.len()).min(kind.len()) {
        if kind[i] == 0 && y[i] >= a && y[i] <= b {
            out_y.push(y[i]);
            out_v.push(vx[i]);
        }
    }
    Some(gap)
}

/// Steady plane shear, as measured by [`plane_shear`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneShear {
    /// Start of the window averaged (s).
    pub from: f64,
    /// Rows of the time series averaged.
    pub rows: usize,
    /// Snapshots whose core gave the shear rate.
    pub snapshots: usize,
    /// Mean normal stress on the top plate σ_yy (N/m, compression positive).
    pub sigma_yy: f64,
    /// Largest |σ_yy(row) − σ_yy| / σ_yy over the rows (the servo's hold).
    pub sigma_yy_spread: f64,
    /// Mean shear stress on the top plate σ_xy (N/m, sign of the drag on the plate).
    pub sigma_xy: f64,
    /// Effective friction μ = −σ_xy/σ_yy (the ratio of the mean stresses).
    pub mu: f64,
    /// Statistical error of μ: the standard deviation of the rows' ratios −σ_xy/σ_yy over √rows
    /// (the rows are taken as independent, as they are when the output interval is much
    /// longer than the force's correlation time).
    pub mu_error: f64,
    /// Shear rate of the core (1/s).
    pub shear_rate: f64,
    /// Mean gap between the plates (m).
    pub gap: f64,
    /// Mean diameter of the free discs (m).
    pub diameter: f64,
    /// Inertial number I = γ̇ d / √(σ_yy/ρ_2D).
    pub inertial: f64,
    /// The rows' times (s) and σ_yy (N/m), for a plot.
    pub series: (Vec<f64>, Vec<f64>),
}

/// Reads `key` as a number from the TOML table `t` by a dotted path.
fn toml_number(t: &toml::Table, path: &[&str]) -> Option<f64> {
    let mut v: &toml::Value = t.get(path[0])?;
    for k in &path[1..] {
        v = v.get(*k)?;
    }
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Plane shear of the run in `dir` whose top plate is the wall `wall` (with the discs it
/// drives), averaged over the rows and snapshots at t ≥ `from` (s; `None`: the second half of
/// the run). The plate's length, the density and `contact.thickness` come from `run.toml`.
pub fn plane_shear(dir: &Path, wall: &str, from: Option<f64>) -> Result<PlaneShear, PostError> {
    let toml_path = dir.join(names::RUN_TOML);
    let text = std::fs::read_to_string(&toml_path)
        .map_err(|e| PostError::Invalid(format!("{}: {e}", toml_path.display())))?;
    let run: toml::Table = text
        .parse()
        .map_err(|e| PostError::Invalid(format!("{}: {e}", toml_path.display())))?;
    let bad = |what: &str| PostError::Invalid(format!("{}: {what}", toml_path.display()));
    let w = (run.get("walls").and_then(|w| w.as_array()))
        .and_then(|walls| {
            (walls.iter()).find(|w| w.get("name").and_then(|n| n.as_str()) == Some(wall))
        })
        .ok_or_else(|| bad(&format!("no wall named `{wall}` among its [[walls]]")))?;
    let point = |k: &str| -> Option<[f64; 2]> {
        let a = w.get(k)?.as_array()?;
        let f = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        Some([f(a.first()?)?, f(a.get(1)?)?])
    };
    let (p, q) = (point("p"), point("q"));
    let (Some(p), Some(q)) = (p, q) else {
        return Err(bad(&format!("wall `{wall}` without p and q")));
    };
    let length = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
    let density = run
        .get("materials")
        .and_then(|m| m.as_array())
        .and_then(|m| m.first())
        .and_then(|m| m.get("density"))
        .and_then(|v| v.as_float())
        .ok_or_else(|| bad("no materials[0].density"))?;
    let thickness =
        toml_number(&run, &["contact", "thickness"]).ok_or_else(|| bad("no contact.thickness"))?;
    let rho_2d = density * thickness;

    let file = dir.join(names::TIMESERIES);
    let (header, rows) = read_timeseries(&file)?;
    let time = column(&header, &rows, "time", &file)?;
    let fx = column(&header, &rows, &format!("force_x_{wall}"), &file)?;
    let fy = column(&header, &rows, &format!("force_y_{wall}"), &file)?;
    let gx = column(&header, &rows, &format!("force_x_{wall}_discs"), &file)
        .unwrap_or_else(|_| vec![0.0; time.len()]);
    let gy = column(&header, &rows, &format!("force_y_{wall}_discs"), &file)
        .unwrap_or_else(|_| vec![0.0; time.len()]);
    let end = time.last().copied().unwrap_or(0.0);
    let from = from.unwrap_or(0.5 * end);
    let keep: Vec<usize> = (0..time.len()).filter(|&k| time[k] >= from).collect();
    if keep.len() < 2 {
        return Err(PostError::Invalid(format!(
            "{}: fewer than two rows at t ≥ {from} s",
            file.display()
        )));
    }
    let syy: Vec<f64> = keep.iter().map(|&k| (fy[k] + gy[k]) / length).collect();
    let sxy: Vec<f64> = keep.iter().map(|&k| (fx[k] + gx[k]) / length).collect();
    let n = keep.len() as f64;
    let sigma_yy = syy.iter().sum::<f64>() / n;
    let sigma_xy = sxy.iter().sum::<f64>() / n;
    let ratios: Vec<f64> = (0..syy.len()).map(|k| -sxy[k] / syy[k]).collect();
    let mean_ratio = ratios.iter().sum::<f64>() / n;
    let var = ratios.iter().map(|r| (r - mean_ratio).powi(2)).sum::<f64>() / (n - 1.0);
    let mu_error = (var / n).sqrt();
    let sigma_yy_spread = syy
        .iter()
        .map(|s| (s - sigma_yy).abs() / sigma_yy)
        .fold(0.0, f64::max);

    let pvd = dir.join(names::PARTICLES_PVD);
    let entries = read_pvd(&pvd)?;
    let (mut ys, mut vs) = (Vec::new(), Vec::new());
    let (mut gaps, mut snapshots) = (0.0, 0usize);
    let (mut dsum, mut dn) = (0.0, 0usize);
    for (t, name) in entries {
        if t < from {
            continue;
        }
        let s = read_snapshot(&name)?;
        if s.fixed.len() != s.len() {
            return Err(PostError::Invalid(format!(
                "{}: no `fixed` array: the plates cannot be told from the discs",
                name.display()
            )));
        }
        let y: Vec<f64> = s.position.iter().map(|p| p.y).collect();
        let vx: Vec<f64> = s.velocity.iter().map(|v| v.x).collect();
        if let Some(g) = core_of(&y, &vx, &s.fixed, &mut ys, &mut vs) {
            gaps += g;
            snapshots += 1;
        }
        for (r, k) in s.radius.iter().zip(&s.fixed) {
            if *k == 0 {
                dsum += 2.0 * r;
                dn += 1;
            }
        }
    }
    if snapshots == 0 || dn == 0 {
        return Err(PostError::Invalid(format!(
            "{}: no snapshot at t ≥ {from} s with both plates (fixed and driven discs)",
            pvd.display()
        )));
    }
    let shear_rate = slope(&ys, &vs);
    let diameter = dsum / dn as f64;
    let inertial = shear_rate.abs() * diameter / (sigma_yy / rho_2d).sqrt();
    Ok(PlaneShear {
        from,
        rows: keep.len(),
        snapshots,
        sigma_yy,
        sigma_yy_spread,
        sigma_xy,
        mu: -sigma_xy / sigma_yy,
        mu_error,
        shear_rate,
        gap: gaps / snapshots as f64,
        diameter,
        inertial,
        series: (keep.iter().map(|&k| time[k]).collect(), syy),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_discharge_has_equal_quarters() {
        // 100 discs/s from t = 1 s, 0.01 kg each, sampled every 0.05 s, 400 discs in all.
        let time: Vec<f64> = (0..200).map(|k| k as f64 * 0.05).collect();
        let removed: Vec<f64> = time
            .iter()
            .map(|&t| (100.0 * (t - 1.0)).clamp(0.0, 400.0))
            .collect();
        let mass: Vec<f64> = removed.iter().map(|n| 0.01 * n).collect();
        let d = discharge(&time, &removed, &mass).unwrap();
        assert!((d.rate - 100.0).abs() < 1e-9, "{d:?}");
        assert!((d.mass_rate - 1.0).abs() < 1e-9);
        assert!(d.spread < 1e-9);
        assert!((d.marks[0] - 2.0).abs() < 1e-9 && (d.marks[4] - 4.0).abs() < 1e-9);
        // A flow slowing to half speed in its second half shows in the quarters.
        let slow: Vec<f64> = time
            .iter()
            .map(|&t| {
                if t < 3.0 {
                    (100.0 * (t - 1.0)).max(0.0)
                } else {
                    (200.0 + 50.0 * (t - 3.0)).min(400.0)
                }
            })
            .collect();
        let d = discharge(&time, &slow, &[]).unwrap();
        assert!(d.spread > 0.3, "{d:?}");
        assert!(d.mass_rate.is_nan());
        assert!(discharge(&time, &vec![3.0; 200], &[]).is_err());
    }

    #[test]
    fn beverloo_recovers_its_parameters() {
        let (c, k, d, rho, g) = (0.7f64, 1.4f64, 0.002f64, 4.0f64, 9.81f64);
        let widths = [0.010, 0.012, 0.016, 0.020];
        let rates: Vec<f64> = widths
            .iter()
            .map(|w| c * rho * g.sqrt() * (w - k * d).powf(1.5))
            .collect();
        let b = beverloo_fit(&widths, &rates, d, rho, g).unwrap();
        assert!((b.c - c).abs() < 1e-9 && (b.k - k).abs() < 1e-9, "{b:?}");
        assert!(beverloo_fit(&widths[..1], &rates[..1], d, rho, g).is_err());
    }

    #[test]
    fn the_core_is_the_middle_half_of_the_gap() {
        // Plates at y = 0 and 1; free discs at 0.1, 0.3, 0.5, 0.7, 0.9 moving at v = 2y.
        let y = [0.0, 1.0, 0.1, 0.3, 0.5, 0.7, 0.9];
        let kind = [1, 2, 0, 0, 0, 0, 0];
        let vx: Vec<f64> = y.iter().map(|y| 2.0 * y).collect();
        let (mut cy, mut cv) = (Vec::new(), Vec::new());
        assert_eq!(core_of(&y, &vx, &kind, &mut cy, &mut cv), Some(1.0));
        assert_eq!(cy, [0.3, 0.5, 0.7]);
        assert!((slope(&cy, &cv) - 2.0).abs() < 1e-12);
    }
}
