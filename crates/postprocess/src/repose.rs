//! The dynamic angle of repose of a rotating drum, from a finished run's snapshots
//! (`dem2d repose DIR`).
//!
//! The drum is the run's closed arc wall (a `[[drums]]` entry, or an `[[arcs]]` whole circle),
//! found in `walls.vtp` as a polyline whose first and last points coincide: its centre C is
//! the mean of its points, its radius R their mean distance from C.
//!
//! The free surface of one snapshot: the middle 1.2 R of the drum's width, x ∈ C_x ± 0.6 R, is
//! cut into [`BINS`] columns; in each, the surface height is the highest top y + r of the
//! free discs (not fixed or driven) that touch another disc or a wall (a disc in flight does
//! not count) with their centre within 0.9 R of C (the lining, if any, is left out). A
//! least-squares line through the columns' (x, height) gives the slope s; the angle of repose
//! is atan s (degrees, positive when the surface rises towards +x, as in a drum turning
//! counter-clockwise). The run's angle is the mean over the snapshots from `from` on, with
//! their standard deviation.

use crate::PostError;
use dem2d_output::atomic::write_atomic;
use dem2d_output::plots::plot_time_lines;
use dem2d_output::{names, read_pvd, read_snapshot, Snapshot, Vec2, WallSegment};
use dem2d_render::frame::{draw_frame, FrameStyle};
use dem2d_render::view::View;
use dem2d_render::{color_values, ColorBy, RenderError, RunWalls};
use std::path::{Path, PathBuf};

/// Columns across the drum in which the surface height is taken.
pub const BINS: usize = 12;

/// A drum's circle (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrumCircle {
    /// Centre C (m).
    pub centre: Vec2,
    /// Radius R (m).
    pub radius: f64,
}

/// The drum among `walls`: the first closed polyline of at least 8 points (see the module
/// documentation).
pub fn drum_of(walls: &[WallSegment]) -> Option<DrumCircle> {
    walls.iter().find_map(|w| {
        let pts = &w.points;
        let n = pts.len();
        if n < 8 || (pts[0] - pts[n - 1]).length() > 1e-9 * (1.0 + pts[0].length()) {
            return None;
        }
        let ring = &pts[..n - 1];
        let centre = ring.iter().fold(Vec2::ZERO, |a, &p| a + p) / ring.len() as f64;
        let radius = ring.iter().map(|&p| (p - centre).length()).sum::<f64>() / ring.len() as f64;
        Some(DrumCircle { centre, radius })
    })
}

/// The fitted free surface of one snapshot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceFit {
    /// Slope dy/dx of the surface.
    pub slope: f64,
    /// Height of the surface line at x = C_x (m).
    pub height: f64,
    /// atan(slope) (degrees).
    pub angle: f64,
    /// Columns that held a disc.
    pub columns: usize,
}

/// Fits the free surface of `snap` in `drum` (see the module documentation); `None` with fewer
/// than half the columns occupied.
pub fn surface_fit(snap: &Snapshot, drum: &DrumCircle) -> Option<SurfaceFit> {
    let (c, r) = (drum.centre, drum.radius);
    let width = 1.2 * r / BINS as f64;
    let x0 = c.x - 0.6 * r;
    let mut top = [f64::NEG_INFINITY; BINS];
    for i in 0..snap.len() {
        let held = snap.fixed.get(i).is_some_and(|&f| f != 0);
        let touching = snap.contact_force.get(i).is_none_or(|&f| f > 0.0);
        let x = snap.position[i];
        if held || !touching || (x - c).length() > 0.9 * r {
            continue;
        }
        let k = ((x.x - x0) / width).floor();
        if !(0.0..BINS as f64).contains(&k) {
            continue;
        }
        let k = k as usize;
        top[k] = top[k].max(x.y + snap.radius[i]);
    }
    let pts: Vec<(f64, f64)> = (0..BINS)
        .filter(|&k| top[k].is_finite())
        .map(|k| (x0 + (k as f64 + 0.5) * width - c.x, top[k]))
        .collect();
    if pts.len() < BINS / 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    Some(SurfaceFit {
        slope,
        height: my - slope * mx,
        angle: slope.atan().to_degrees(),
        columns: pts.len(),
    })
}

/// What [`repose_on_run`] measured and wrote.
#[derive(Debug, Clone)]
pub struct ReposeReport {
    /// The drum.
    pub drum: DrumCircle,
    /// Time of each snapshot fitted (s) and its angle (degrees).
    pub series: Vec<(f64, f64)>,
    /// Start of the averaging (s).
    pub from: f64,
    /// Mean angle over the snapshots from `from` on (degrees).
    pub mean: f64,
    /// Their standard deviation (degrees).
    pub std: f64,
    /// Snapshots averaged.
    pub samples: usize,
    /// `repose.csv`: time (s), angle (degrees), slope, height (m).
    pub csv: PathBuf,
    /// `repose.png`: the angle against time.
    pub plot: PathBuf,
    /// `repose_frame.png`: the last snapshot with its fitted surface.
    pub frame: PathBuf,
}

/// Measures the angle of repose of the drum run in `dir` (every snapshot; the mean over those
/// at `from` (s) or later, by default the second half of the run) and writes `repose.csv`,
/// `repose.png` and `repose_frame.png` into `dir`.
pub fn repose_on_run(dir: &Path, from: Option<f64>) -> Result<ReposeReport, PostError> {
    let list = read_pvd(&dir.join(names::PARTICLES_PVD))?;
    let Some(&(t_end, _)) = list.last() else {
        return Err(PostError::Invalid(format!(
            "{}: the run has no particle snapshots",
            dir.display()
        )));
    };
    let walls = RunWalls::read(dir)?;
    let drum = drum_of(&walls.at(t_end)?).ok_or_else(|| {
        PostError::Invalid(format!(
            "{}: no drum (a closed arc wall) in the run's walls",
            dir.display()
        ))
    })?;
    let from = from.unwrap_or(0.5 * t_end);
    let mut series = Vec::new();
    let mut fits = Vec::new();
    let mut last = None;
    for (t, path) in &list {
        let snap = read_snapshot(path)?;
        if let Some(f) = surface_fit(&snap, &drum) {
            series.push((*t, f.angle));
            fits.push(f);
            last = Some((snap, f));
        }
    }
    let used: Vec<f64> = (series.iter())
        .filter(|(t, _)| *t >= from)
        .map(|s| s.1)
        .collect();
    if used.is_empty() {
        return Err(PostError::Invalid(format!(
            "{}: no snapshot at t ≥ {from} s with a free surface to fit",
            dir.display()
        )));
    }
    let n = used.len() as f64;
    let mean = used.iter().sum::<f64>() / n;
    let std = (used.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / n).sqrt();

    let csv = dir.join("repose.csv");
    let mut text = String::from("time,angle_deg,slope,height\n");
    for ((t, a), f) in series.iter().zip(&fits) {
        text.push_str(&format!("{t},{a},{},{}\n", f.slope, f.height));
    }
    write_atomic(&csv, text.as_bytes())?;

    let plot = dir.join("repose.png");
    let times: Vec<f64> = series.iter().map(|s| s.0).collect();
    let angles: Vec<f64> = series.iter().map(|s| s.1).collect();
    let means: Vec<f64> = times
        .iter()
        .map(|&t| if t >= from { mean } else { f64::NAN })
        .collect();
    // The plots' font has ASCII only.
    let caption = format!("angle of repose {mean:.1} deg, sd {std:.1} deg (t >= {from:.2} s)");
    let mean_label = format!("mean {mean:.1} deg");
    plot_time_lines(
        &plot,
        &caption,
        "angle (deg)",
        &times,
        &[("fit of the free surface", &angles), (&mean_label, &means)],
    )?;

    let frame = dir.join("repose_frame.png");
    if let Some((snap, f)) = last {
        let mut shown = walls.at(snap.time)?;
        // The fitted surface across the drum's width, drawn as one more wall.
        let (c, r) = (drum.centre, drum.radius);
        let half = 0.8 * r;
        let at = |dx: f64| Vec2::new(c.x + dx, f.height + f.slope * dx);
        shown.push(WallSegment::straight(
            "surface",
            at(-half),
            at(half),
            Vec2::ZERO,
        ));
        let lo = c - Vec2::splat(1.05 * r);
        let hi = c + Vec2::splat(1.05 * r);
        let values = color_values(&snap, ColorBy::Speed);
        let top = values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let style = FrameStyle {
            view: View::fit(lo, hi, 640),
            range: (0.0, if top > 0.0 { top } else { 1.0 }),
            title: "speed (m/s)".into(),
            time_decimals: 2,
            axes: true,
        };
        let pm = draw_frame(&style, &snap, &shown, &values, &[]);
        let bytes = pm.encode_png().map_err(|e| RenderError::Encode {
            path: frame.clone(),
            message: e.to_string(),
        })?;
        write_atomic(&frame, &bytes)?;
    }
    Ok(ReposeReport {
        drum,
        series,
        from,
        mean,
        std,
        samples: used.len(),
        csv,
        plot,
        frame,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot(position: Vec<Vec2>, radius: f64) -> Snapshot {
        let n = position.len();
        Snapshot {
            time: 0.0,
            id: (0..n as u32).collect(),
            position,
            velocity: vec![Vec2::ZERO; n],
            radius: vec![radius; n],
            omega: vec![0.0; n],
            material: vec![0; n],
            contact_force: vec![1.0; n],
            mass: Vec::new(),
            fixed: Vec::new(),
        }
    }

    #[test]
    fn a_bed_cut_at_a_known_slope_gives_its_angle() {
        // Discs on a square grid filling the drum below the line y = tan(30°) x.
        let drum = DrumCircle {
            centre: Vec2::new(0.1, 0.2),
            radius: 0.1,
        };
        let (r, slope) = (0.001, 30f64.to_radians().tan());
        let mut pts = Vec::new();
        for i in -50..=50 {
            for j in -50..=50 {
                let d = Vec2::new(i as f64, j as f64) * (2.0 * r);
                if d.length() < 0.09 && d.y + r <= slope * d.x {
                    pts.push(drum.centre + d);
                }
            }
        }
        let f = surface_fit(&snapshot(pts, r), &drum).unwrap();
        assert_eq!(f.columns, BINS);
        // The grid steps by one diameter: the tops follow the line within 2r.
        assert!((f.angle - 30.0).abs() < 1.0, "{}", f.angle);
        assert!((f.height - drum.centre.y).abs() < 2.0 * r, "{}", f.height);
    }

    #[test]
    fn the_drum_is_the_closed_polyline() {
        let (c, r) = (Vec2::new(-0.3, 0.5), 0.2);
        let points: Vec<Vec2> = (0..=96)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 96.0;
                c + r * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let floor = WallSegment::straight("floor", Vec2::ZERO, Vec2::X, Vec2::ZERO);
        let ring = WallSegment {
            name: "drum".into(),
            p: points[0],
            q: points[96],
            force: Vec2::ZERO,
            points,
        };
        let d = drum_of(&[floor, ring]).unwrap();
        assert!((d.centre - c).length() < 1e-12);
        assert!((d.radius - r).abs() < 1e-12);
    }
}
