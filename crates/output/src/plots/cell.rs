//! Plots of the cell's state for periodic runs (written with the run's other plots):
//! - `temperature.png`: the granular temperature against time on log–log axes, with Haff's law
//!   T₀/(1 + t/τ)² for a freely cooling gas (τ from kinetic theory, [`HaffReference`]);
//! - `stress.png`: the cell's shear stress σ_xy and pressure P = −(σ_xx + σ_yy)/2 against time;
//! - `profile.png` (Lees–Edwards cells): the mean velocity u_x against y over the snapshots
//!   taken after a strain of 2 (the start-up), beside the imposed γ̇ (y − y_mid).

use super::{chart, draw, ticks, BLUE_, ORANGE_, RED_};

/// A log axis's label: only at 1, 2 and 5 times a power of ten (the rest stay unlabelled).
fn log_tick(v: f64) -> String {
    if v.is_nan() || v <= 0.0 {
        return String::new();
    }
    let e = v.log10().floor();
    let mag = 10f64.powf(e);
    let m = (v / mag).round();
    if (v / mag - m).abs() > 1e-6 || ![1.0, 2.0, 5.0].contains(&m) {
        return String::new();
    }
    if (-3.0..4.0).contains(&e) {
        format!("{:.*}", (-e).max(0.0) as usize, m * mag)
    } else {
        format!("{m}e{e}")
    }
}
use crate::error::OutputError;
use dem2d_engine::{StepSummary, World};
use plotters::prelude::*;
use std::path::Path;

/// Haff's law for the gas of a run: T(t) = T₀/(1 + t/τ)² with the 2D Enskog time
/// 1/τ = (1 − e²) n σ χ √(π T₀)/2, χ = (1 − 7φ/16)/(1 − φ)² (Henderson).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HaffReference {
    /// Initial granular temperature T₀ (m²/s²).
    pub t0: f64,
    /// Haff's time τ (s).
    pub tau: f64,
}

impl HaffReference {
    /// The reference for `world` when it is a free granular gas: a doubly periodic cell without
    /// shear, walls, gravity or sources, one material whose damping is a ratio ζ (so the
    /// restitution e = exp(−πζ/√(1 − ζ²)) does not depend on the masses). `None` otherwise.
    pub fn of(world: &World, t0: f64) -> Option<Self> {
        let b = world.boundary()?;
        let p = world.particles();
        let first = *p.material.first()?;
        let one_material = p.material.iter().all(|&m| m == first);
        if !(b.px && b.py)
            || b.sheared()
            || !world.walls().walls.is_empty()
            || world.params().gravity != dem2d_engine::Vec2::ZERO
            || world.sources().next().is_some()
            || !one_material
            || t0.is_nan()
            || t0 <= 0.0
        {
            return None;
        }
        let zeta = match world.materials().materials()[first as usize].damping {
            dem2d_engine::Damping::Ratio(z) if z < 1.0 => z,
            _ => return None,
        };
        let e = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        let area = b.l.x * b.l.y;
        let n = p.len() as f64 / area;
        let sigma = 2.0 * p.radius.iter().sum::<f64>() / p.len() as f64;
        let phi = p
            .radius
            .iter()
            .map(|r| std::f64::consts::PI * r * r)
            .sum::<f64>()
            / area;
        let chi = (1.0 - 7.0 * phi / 16.0) / (1.0 - phi).powi(2);
        let rate = (1.0 - e * e) * n * sigma * chi * (std::f64::consts::PI * t0).sqrt() / 2.0;
        Some(Self {
            t0,
            tau: 1.0 / rate,
        })
    }
}

/// What the cell plots collect while a run records.
#[derive(Debug, Clone, Default)]
pub struct CellPlots {
    /// Whether the run is periodic (else nothing is drawn).
    periodic: bool,
    time: Vec<f64>,
    temperature: Vec<f64>,
    shear: Vec<f64>,
    pressure: Vec<f64>,
    haff: Option<HaffReference>,
    /// Lees–Edwards: the velocity profile being summed.
    profile: Option<Profile>,
}

/// The binned mean velocity of a Lees–Edwards cell.
#[derive(Debug, Clone, Default)]
struct Profile {
    /// γ̇ (1/s).
    rate: f64,
    /// The cell's y range (m).
    lo: f64,
    hi: f64,
    /// Σ u_x (m/s) and the count per bin.
    sum: Vec<f64>,
    count: Vec<f64>,
}

/// Bins of the velocity profile.
const BINS: usize = 20;

impl CellPlots {
    /// Empty plots for `world` (nothing is collected unless it is periodic).
    pub fn new(world: &World) -> Self {
        let Some(b) = world.boundary() else {
            return Self::default();
        };
        Self {
            periodic: true,
            profile: b.sheared().then(|| Profile {
                rate: b.shear_rate,
                lo: b.lo.y,
                hi: b.hi.y,
                sum: vec![0.0; BINS],
                count: vec![0.0; BINS],
            }),
            ..Self::default()
        }
    }

    /// Adds the row of `s` and, in a sheared cell after a strain of 2, the discs' velocities.
    pub fn push(&mut self, world: &World, s: &StepSummary) {
        if !self.periodic {
            return;
        }
        if self.time.is_empty() {
            self.haff = HaffReference::of(world, s.granular_temperature);
        }
        self.time.push(s.time);
        self.temperature.push(s.granular_temperature);
        let [sxx, sxy, syy] = s.stress.unwrap_or([f64::NAN; 3]);
        self.shear.push(sxy);
        self.pressure.push(-0.5 * (sxx + syy));
        if let Some(Profile {
            rate,
            lo,
            hi,
            sum,
            count,
        }) = &mut self.profile
        {
            if s.time * rate.abs() < 2.0 {
                return;
            }
            let (ly, p) = (*hi - *lo, world.particles());
            for i in 0..p.len() {
                // A disc past the top or bottom (until the next build) is in the image above
                // or below, whose velocity differs by ±γ̇ L_y.
                let k = ((p.position[i].y - *lo) / ly).floor();
                let y = p.position[i].y - k * ly;
                let b = (((y - *lo) / ly * BINS as f64) as usize).min(BINS - 1);
                sum[b] += p.velocity[i].x - k * *rate * ly;
                count[b] += 1.0;
            }
        }
    }

    /// Writes the plots into `dir` (nothing for a run that is not periodic).
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        if !self.periodic || self.time.is_empty() {
            return Ok(());
        }
        self.plot_temperature(&dir.join("temperature.png"))?;
        draw(&dir.join("stress.png"), |root| {
            chart(
                root,
                "mean stress of the cell",
                "stress (N/m)",
                &self.time,
                &[
                    ("shear stress sigma_xy", &self.shear, BLUE_),
                    ("pressure P", &self.pressure, ORANGE_),
                ],
            )
        })?;
        if let Some(p) = &self.profile {
            self.plot_profile(&dir.join("profile.png"), p)?;
        }
        Ok(())
    }

    fn plot_temperature(&self, path: &Path) -> Result<(), OutputError> {
        let pts: Vec<(f64, f64)> = self
            .time
            .iter()
            .zip(&self.temperature)
            .filter(|(t, v)| **t > 0.0 && **v > 0.0 && v.is_finite())
            .map(|(t, v)| (*t, *v))
            .collect();
        if pts.len() < 2 {
            return Ok(());
        }
        let (t0, t1) = (pts[0].0, pts[pts.len() - 1].0);
        let (mut lo, mut hi) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
        if let Some(h) = self.haff {
            hi = hi.max(h.t0);
            lo = lo.min(h.t0 / (1.0 + t1 / h.tau).powi(2));
        }
        let haff = self.haff;
        draw(path, move |root| {
            let e = |e: DrawingAreaErrorKind<_>| format!("{e}");
            let mut c = ChartBuilder::on(root)
                .caption("granular temperature", ("sans-serif", 32))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(110)
                .build_cartesian_2d((t0..t1).log_scale(), (0.8 * lo..1.25 * hi).log_scale())
                .map_err(e)?;
            c.configure_mesh()
                .x_desc("time (s)")
                .y_desc("T = <|v - u|^2>/2 (m^2/s^2)")
                .label_style(("sans-serif", 18))
                .axis_desc_style(("sans-serif", 18))
                .x_label_formatter(&|v: &f64| log_tick(*v))
                .y_label_formatter(&|v: &f64| log_tick(*v))
                .draw()
                .map_err(e)?;
            c.draw_series(LineSeries::new(pts.iter().copied(), BLUE_.stroke_width(2)))
                .map_err(e)?
                .label("dem2d")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], BLUE_.stroke_width(3))
                });
            if let Some(h) = haff {
                let n = 200;
                let curve = (0..=n).map(|k| {
                    let t = t0 * (t1 / t0).powf(k as f64 / n as f64);
                    (t, h.t0 / (1.0 + t / h.tau).powi(2))
                });
                c.draw_series(LineSeries::new(curve, RED_.stroke_width(2)))
                    .map_err(e)?
                    .label(format!("Haff's law, Enskog tau = {:.4} s", h.tau))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], RED_.stroke_width(3))
                    });
            }
            c.configure_series_labels()
                .label_font(("sans-serif", 18))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerLeft)
                .draw()
                .map_err(e)?;
            Ok(())
        })
    }

    fn plot_profile(&self, path: &Path, p: &Profile) -> Result<(), OutputError> {
        let (rate, lo, hi, sum, count) = (p.rate, p.lo, p.hi, &p.sum, &p.count);
        let h = (hi - lo) / BINS as f64;
        let mid = 0.5 * (lo + hi);
        let pts: Vec<(f64, f64)> = (0..BINS)
            .filter(|&b| count[b] > 0.0)
            .map(|b| (sum[b] / count[b], lo + (b as f64 + 0.5) * h))
            .collect();
        if pts.is_empty() {
            return Ok(());
        }
        let umax = (rate * (hi - mid)).abs() * 1.15;
        draw(path, move |root| {
            let e = |e: DrawingAreaErrorKind<_>| format!("{e}");
            let mut c = ChartBuilder::on(root)
                .caption("mean velocity profile (strain >= 2)", ("sans-serif", 32))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(110)
                .build_cartesian_2d(-umax..umax, lo..hi)
                .map_err(e)?;
            c.configure_mesh()
                .x_desc("u_x (m/s)")
                .y_desc("y (m)")
                .label_style(("sans-serif", 18))
                .axis_desc_style(("sans-serif", 18))
                .x_label_formatter(&ticks(-umax, umax))
                .y_label_formatter(&ticks(lo, hi))
                .draw()
                .map_err(e)?;
            c.draw_series(
                pts.iter()
                    .map(|&(u, y)| Circle::new((u, y), 5, BLUE_.filled())),
            )
            .map_err(e)?
            .label("dem2d, bins of L_y/20")
            .legend(|(x, y)| Circle::new((x + 12, y), 5, BLUE_.filled()));
            let line = [(rate * (lo - mid), lo), (rate * (hi - mid), hi)];
            c.draw_series(LineSeries::new(line, RED_.stroke_width(2)))
                .map_err(e)?
                .label(format!("shear rate x (y - y_mid), {rate} 1/s"))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RED_.stroke_width(3)));
            c.configure_series_labels()
                .label_font(("sans-serif", 18))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(e)?;
            Ok(())
        })
    }
}
