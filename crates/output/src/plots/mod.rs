//! PNG plots of the time series, drawn with plotters on [`backend::RgbCanvas`]:
//! - `energy.png`: total energy and its gravitational potential part (top panel), kinetic,
//!   rotational and elastic energy (bottom panel), in J against time (s);
//! - `particles.png`: disc count and contact count against time (s);
//!
//! and [`XyPlot`], a general chart for the analyses of finished runs.

mod backend;
mod cell;
mod xy;

pub use cell::{CellPlots, HaffReference};
pub use xy::{XyPlot, XySeries, XyStyle};

use crate::csv::read_timeseries;
use crate::error::OutputError;
use crate::pngio::write_png;
use backend::RgbCanvas;
use dem2d_engine::StepSummary;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Width and height of each plot (px).
pub const PLOT_SIZE: (u32, u32) = (1000, 700);

/// The columns that the plots show, one entry per time-series row.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Time (s).
    pub time: Vec<f64>,
    /// Translational kinetic energy (J).
    pub kinetic: Vec<f64>,
    /// Rotational kinetic energy (J).
    pub rotational: Vec<f64>,
    /// Elastic energy (J).
    pub elastic: Vec<f64>,
    /// Gravitational potential energy −Σ m g·x (J), zero at the origin.
    pub potential: Vec<f64>,
    /// Total energy: kinetic + rotational + elastic + potential (J).
    pub total: Vec<f64>,
    /// Disc count.
    pub particles: Vec<f64>,
    /// Disc–disc plus disc–wall contacts.
    pub contacts: Vec<f64>,
}

impl Series {
    /// Appends the row of `s`.
    pub fn push(&mut self, s: &StepSummary) {
        self.time.push(s.time);
        self.kinetic.push(s.kinetic_energy);
        self.rotational.push(s.rotational_energy);
        self.elastic.push(s.elastic_energy);
        self.potential.push(s.potential_energy);
        self.total.push(s.total_energy());
        self.particles.push(s.particles as f64);
        self.contacts.push((s.contacts + s.wall_contacts) as f64);
    }

    /// The series from a time series read by [`read_timeseries`]; `None` if a column is missing.
    pub fn from_table(header: &[String], rows: &[Vec<f64>]) -> Option<Self> {
        let col = |name: &str| -> Option<Vec<f64>> {
            let k = header.iter().position(|h| h == name)?;
            Some(rows.iter().map(|r| r[k]).collect())
        };
        let contacts = col("contacts")?;
        let total = col("total_energy")?;
        // A time series without the column (none is written so) gives the remainder.
        let (kinetic, rotational, elastic) = (
            col("kinetic_energy")?,
            col("rotational_energy")?,
            col("elastic_energy")?,
        );
        let potential = col("potential_energy").unwrap_or_else(|| {
            (0..total.len())
                .map(|k| total[k] - kinetic[k] - rotational[k] - elastic[k])
                .collect()
        });
        let wall = col("wall_contacts").unwrap_or_else(|| vec![0.0; contacts.len()]);
        Some(Self {
            time: col("time")?,
            kinetic,
            rotational,
            elastic,
            potential,
            total,
            particles: col("particles")?,
            contacts: contacts.iter().zip(&wall).map(|(a, b)| a + b).collect(),
        })
    }
}

/// Tick labels for an axis spanning `lo..hi`: one format for the whole axis, scientific for
/// very large or small magnitudes, otherwise as many decimals as the span needs.
pub(crate) fn ticks(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let m = lo.abs().max(hi.abs());
    let sci = !(1e-2..1e5).contains(&m);
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let decimals = (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize;
    move |v: &f64| {
        if *v == 0.0 {
            "0".into()
        } else if sci {
            format!("{v:.2e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

/// A finite range covering every finite value of `ys`, padded by 5 %; `(-1, 1)` around a
/// constant.
fn range(ys: &[&[f64]]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in ys.iter().flat_map(|y| y.iter()).filter(|v| v.is_finite()) {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// One chart of `lines` (label, values, colour) against `x` on `area`.
pub(crate) fn chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    y_desc: &str,
    x: &[f64],
    lines: &[(&str, &[f64], RGBColor)],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (x0, x1) = range(&[x]);
    let x0 = if x.first().is_some_and(|&t| t >= 0.0) {
        x0.max(0.0)
    } else {
        x0
    };
    let ys: Vec<&[f64]> = lines.iter().map(|l| l.1).collect();
    let (y0, y1) = range(&ys);
    let mut c = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 32))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(110)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_desc)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 18))
        .x_label_formatter(&ticks(x0, x1))
        .y_label_formatter(&ticks(y0, y1))
        .draw()
        .map_err(e)?;
    for &(label, y, color) in lines {
        let pts = x
            .iter()
            .zip(y)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (*a, *b));
        c.draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map_err(e)?
            .label(label)
            .legend(move |(lx, ly)| {
                PathElement::new(vec![(lx, ly), (lx + 24, ly)], color.stroke_width(3))
            });
    }
    c.configure_series_labels()
        .label_font(("sans-serif", 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    Ok(())
}

pub(crate) fn draw(
    path: &Path,
    f: impl FnOnce(&DrawingArea<&mut RgbCanvas, Shift>) -> Result<(), String>,
) -> Result<(), OutputError> {
    let mut canvas = RgbCanvas::new(PLOT_SIZE.0, PLOT_SIZE.1);
    {
        let root = (&mut canvas).into_drawing_area();
        let _ = root.fill(&WHITE);
        f(&root).map_err(|message| OutputError::Plot {
            path: path.to_path_buf(),
            message,
        })?;
    }
    write_png(path, canvas.width, canvas.height, 3, &canvas.rgb)
}

/// Colours of the lines.
pub(crate) const BLUE_: RGBColor = RGBColor(31, 119, 180);
pub(crate) const ORANGE_: RGBColor = RGBColor(255, 127, 14);
pub(crate) const GREEN_: RGBColor = RGBColor(44, 160, 44);
pub(crate) const RED_: RGBColor = RGBColor(214, 39, 40);
const PURPLE_: RGBColor = RGBColor(148, 103, 189);

/// Writes a plot of `lines` (label, values) against time `x` (s) to `path` (PNG), with the
/// caption `caption` and the y-axis description `y_desc`.
pub fn plot_time_lines(
    path: &Path,
    caption: &str,
    y_desc: &str,
    x: &[f64],
    lines: &[(&str, &[f64])],
) -> Result<(), OutputError> {
    let colours = [BLUE_, ORANGE_, GREEN_, RED_, PURPLE_];
    let lines: Vec<(&str, &[f64], RGBColor)> = (lines.iter().enumerate())
        .map(|(k, &(l, y))| (l, y, colours[k % colours.len()]))
        .collect();
    draw(path, |root| chart(root, caption, y_desc, x, &lines))
}

/// Writes `energy.png`-style plot of `s` to `path`.
pub fn plot_energy(path: &Path, s: &Series) -> Result<(), OutputError> {
    draw(path, |root| {
        let (top, bottom) = root.split_vertically(PLOT_SIZE.1 / 2);
        chart(
            &top,
            "total energy and its gravitational potential part",
            "energy (J)",
            &s.time,
            &[
                ("total", &s.total, RED_),
                ("potential", &s.potential, PURPLE_),
            ],
        )?;
        chart(
            &bottom,
            "kinetic, rotational and elastic energy",
            "energy (J)",
            &s.time,
            &[
                ("kinetic", &s.kinetic, BLUE_),
                ("rotational", &s.rotational, ORANGE_),
                ("elastic", &s.elastic, GREEN_),
            ],
        )
    })
}

/// Writes the `particles.png`-style plot of `s` to `path`.
pub fn plot_particles(path: &Path, s: &Series) -> Result<(), OutputError> {
    draw(path, |root| {
        chart(
            root,
            "discs and contacts",
            "count",
            &s.time,
            &[
                ("discs", &s.particles, BLUE_),
                ("contacts", &s.contacts, ORANGE_),
            ],
        )
    })
}

/// Reads `DIR/timeseries.csv` and writes `DIR/energy.png` and `DIR/particles.png`.
pub fn write_plots(dir: &Path) -> Result<(), OutputError> {
    let csv = dir.join("timeseries.csv");
    let (header, rows) = read_timeseries(&csv)?;
    let s = Series::from_table(&header, &rows)
        .ok_or_else(|| OutputError::format(&csv, "a column the plots need is missing"))?;
    write_series_plots(dir, &s)
}

/// Writes `DIR/energy.png` and `DIR/particles.png` from `s`.
pub fn write_series_plots(dir: &Path, s: &Series) -> Result<(), OutputError> {
    plot_energy(&dir.join("energy.png"), s)?;
    plot_particles(&dir.join("particles.png"), s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(with_potential: bool) -> (Vec<String>, Vec<Vec<f64>>) {
        let mut header: Vec<String> = [
            "time",
            "particles",
            "contacts",
            "kinetic_energy",
            "rotational_energy",
            "elastic_energy",
        ]
        .map(String::from)
        .to_vec();
        if with_potential {
            header.push("potential_energy".into());
        }
        header.push("total_energy".into());
        let rows = (0..20)
            .map(|k| {
                let t = k as f64 * 0.1;
                let (ke, re, ee, pe) = (0.5 * t, 0.1 * t, 0.01, -2.0 * t);
                let mut r = vec![t, 10.0, 5.0, ke, re, ee];
                if with_potential {
                    r.push(pe);
                }
                r.push(ke + re + ee + pe);
                r
            })
            .collect();
        (header, rows)
    }

    #[test]
    fn energy_plot_shows_the_potential_energy() {
        let (h, rows) = table(true);
        let s = Series::from_table(&h, &rows).unwrap();
        assert_eq!(s.potential[10], -2.0);
        // an older series without the column: the remainder of the total
        let (h0, rows0) = table(false);
        let s0 = Series::from_table(&h0, &rows0).unwrap();
        for (a, b) in s0.potential.iter().zip(&s.potential) {
            assert!((a - b).abs() < 1e-12);
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("energy.png");
        plot_energy(&path, &s).unwrap();
        let f = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
        let mut r = png::Decoder::new(f).read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        let ch = info.color_type.samples();
        let purple = buf[..info.buffer_size()]
            .chunks(ch)
            .filter(|p| p[..3] == [PURPLE_.0, PURPLE_.1, PURPLE_.2])
            .count();
        assert!(
            purple > 200,
            "{purple} pixels of the potential energy's line"
        );
    }
}
