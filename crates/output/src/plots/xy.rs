//! A general chart of lines and points, y against x, for the analyses of finished runs
//! (`dem2d discharge`, `dem2d shear`).

use super::{draw, ticks, BLUE_, GREEN_, ORANGE_, RED_};
use crate::error::OutputError;
use plotters::prelude::*;
use std::path::Path;

/// How one series of an [`XyPlot`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XyStyle {
    /// A line through the points.
    Line,
    /// A thin line (a reference or a fit).
    Thin,
    /// A filled circle at each point.
    Points,
}

/// One series of an [`XyPlot`]: its label, points and style.
#[derive(Debug, Clone, PartialEq)]
pub struct XySeries {
    /// Legend entry.
    pub label: String,
    /// Abscissae (the unit of the plot's x axis).
    pub x: Vec<f64>,
    /// Ordinates (the unit of the plot's y axis).
    pub y: Vec<f64>,
    /// How it is drawn.
    pub style: XyStyle,
}

/// A chart of y against x; non-finite points are left out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct XyPlot {
    /// Caption above the chart.
    pub caption: String,
    /// Label of the x axis (with its unit).
    pub x_desc: String,
    /// Label of the y axis (with its unit).
    pub y_desc: String,
    /// A logarithmic x axis (only the points with x > 0 are drawn).
    pub log_x: bool,
    /// The series, drawn in order, coloured blue, orange, green, red, then again.
    pub series: Vec<XySeries>,
}

fn span(v: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite() && (!log || *x > 0.0)) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return if log { (0.1, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = 0.08 * (b - a).max(0.5);
        return (10f64.powf(a - pad), 10f64.powf(b + pad));
    }
    let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

impl XyPlot {
    /// Draws the chart into the PNG `path`.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        let colours = [BLUE_, ORANGE_, GREEN_, RED_];
        let (x0, x1) = span(self.series.iter().flat_map(|s| s.x.clone()), self.log_x);
        let (y0, y1) = span(self.series.iter().flat_map(|s| s.y.clone()), false);
        let ok = |x: f64, y: f64| x.is_finite() && y.is_finite() && (!self.log_x || x > 0.0);
        draw(path, |root| {
            let e = |e: DrawingAreaErrorKind<std::convert::Infallible>| e.to_string();
            let mut b = ChartBuilder::on(root);
            b.caption(&self.caption, ("sans-serif", 32))
                .margin(16)
                .x_label_area_size(44)
                .y_label_area_size(110);
            // The two coordinate kinds are different types: one closure per kind.
            macro_rules! body {
                ($c:expr, $xfmt:expr) => {{
                    let mut c = $c;
                    c.configure_mesh()
                        .x_desc(self.x_desc.as_str())
                        .y_desc(self.y_desc.as_str())
                        .label_style(("sans-serif", 18))
                        .axis_desc_style(("sans-serif", 18))
                        .x_label_formatter($xfmt)
                        .y_label_formatter(&ticks(y0, y1))
                        .draw()
                        .map_err(e)?;
                    for (k, s) in self.series.iter().enumerate() {
                        let colour = colours[k % colours.len()];
                        let pts: Vec<(f64, f64)> = (s.x.iter().zip(&s.y))
                            .filter(|(x, y)| ok(**x, **y))
                            .map(|(x, y)| (*x, *y))
                            .collect();
                        let drawn = match s.style {
                            XyStyle::Line => c
                                .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                                .map_err(e)?,
                            XyStyle::Thin => c
                                .draw_series(LineSeries::new(pts, colour.stroke_width(1)))
                                .map_err(e)?,
                            XyStyle::Points => c
                                .draw_series(
                                    pts.into_iter().map(|p| Circle::new(p, 6, colour.filled())),
                                )
                                .map_err(e)?,
                        };
                        drawn.label(s.label.as_str()).legend(move |(lx, ly)| {
                            PathElement::new(vec![(lx, ly), (lx + 24, ly)], colour.stroke_width(3))
                        });
                    }
                    c.configure_series_labels()
                        .label_font(("sans-serif", 18))
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK)
                        .position(SeriesLabelPosition::UpperLeft)
                        .draw()
                        .map_err(e)?;
                }};
            }
            if self.log_x {
                let c = b
                    .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                    .map_err(e)?;
                body!(c, &|v: &f64| format!("{v:.0e}"));
            } else {
                let c = b.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
                body!(c, &ticks(x0, x1));
            }
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_lines_and_points_on_linear_and_log_axes() {
        let dir = tempfile::tempdir().unwrap();
        for log_x in [false, true] {
            let p = XyPlot {
                caption: "test".into(),
                x_desc: "x".into(),
                y_desc: "y".into(),
                log_x,
                series: vec![
                    XySeries {
                        label: "line".into(),
                        x: vec![0.001, 0.01, 0.1],
                        y: vec![0.3, 0.35, f64::NAN],
                        style: XyStyle::Line,
                    },
                    XySeries {
                        label: "points".into(),
                        x: vec![0.002, 0.05],
                        y: vec![0.31, 0.4],
                        style: XyStyle::Points,
                    },
                ],
            };
            let path = dir.path().join(format!("p{log_x}.png"));
            p.write(&path).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        }
    }
}
