//! One frame: the discs (anti-aliased, coloured on the viridis scale), the walls, axes with
//! ticks in metres along the scene's left and lower edges, and below them a strip with the
//! time, the disc count and the colour bar.

use crate::colormap::{scaled, viridis};
use crate::options::{Region, RegionKind};
use crate::text::{stamp, width};
use crate::view::View;
use dem2d_output::{Snapshot, Vec2, WallSegment};
use tiny_skia::{Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// Background colour of frames.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of walls and text.
pub const INK: [u8; 3] = [20, 20, 20];

/// How a frame looks, the same for every frame of a run.
#[derive(Debug, Clone)]
pub struct FrameStyle {
    /// The view box and scene size.
    pub view: View,
    /// Colour scale (lower, upper).
    pub range: (f64, f64),
    /// The colour bar's title.
    pub title: String,
    /// Decimals of the time stamp.
    pub time_decimals: usize,
    /// Draw axes with ticks in metres left of and under the scene.
    pub axes: bool,
}

impl FrameStyle {
    /// Integer text scale for the frame width.
    pub fn text_scale(&self) -> u32 {
        (self.view.width / 400).max(1)
    }

    /// Height of the strip under the scene (px); scene + strip is even (for video encoders).
    pub fn strip_height(&self) -> u32 {
        let s = self.text_scale();
        let h = 4 * (4 * s) + 2 * 8 * s + 10 * s;
        h + (self.view.height + h) % 2
    }

    /// Size (px) of the scene and the strip under it, without the axes' margins.
    pub fn inner_size(&self) -> (u32, u32) {
        (self.view.width, self.view.height + self.strip_height())
    }

    /// Margins (px) left of and under the scene for the axes' ticks and labels (0, 0 without
    /// axes); the frame's height stays even.
    pub fn axes_margins(&self) -> (u32, u32) {
        let (left, top, bottom) = self.margins();
        (left, top + bottom)
    }

    /// Margins (px) left of, above (for the y axis's unit) and under the scene.
    fn margins(&self) -> (u32, u32, u32) {
        if !self.axes {
            return (0, 0, 0);
        }
        let s = self.text_scale();
        let ticks = Ticks::of(self.view.min.y, self.view.max.y, self.view.height, s);
        let label_w = ticks
            .labels()
            .iter()
            .map(|l| width(l, s))
            .max()
            .unwrap_or(0)
            .max(width("y (m)", s)) as u32;
        let left = label_w + 10 * s;
        let bottom = 8 * s + 10 * s;
        let top = 8 * s + 4 * s;
        (left, top, bottom)
    }

    /// Frame size (px): the scene, the axes' margins and the strip.
    pub fn size(&self) -> (u32, u32) {
        let (w, h) = self.inner_size();
        let (l, b) = self.axes_margins();
        (w + l, h + b)
    }
}

/// Tick positions along one axis from `lo` to `hi` (m): a step of 1, 2 or 5 × 10ᵏ m giving a
/// label every ~100 px or more of `pixels`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Tick values (m), ascending, within `lo..=hi`.
    pub values: Vec<f64>,
    /// The step (m).
    pub step: f64,
}

impl Ticks {
    /// Ticks for the range `lo..hi` (m) drawn `pixels` px long at text scale `scale`.
    pub fn of(lo: f64, hi: f64, pixels: u32, scale: u32) -> Self {
        let span = hi - lo;
        if !(span.is_finite() && span > 0.0) {
            return Self {
                values: Vec::new(),
                step: 1.0,
            };
        }
        let most = ((pixels / (60 * scale.max(1))).max(2)) as f64;
        let raw = span / most;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        let values = (first..=last).map(|k| k as f64 * step).collect();
        Self { values, step }
    }

    /// Decimals the step needs.
    pub fn decimals(&self) -> usize {
        (-self.step.log10().floor()).max(0.0) as usize
    }

    /// The labels, with the decimals of the step.
    pub fn labels(&self) -> Vec<String> {
        let d = self.decimals();
        self.values
            .iter()
            .map(|v| {
                let v = if v.abs() < 0.5 * self.step { 0.0 } else { *v };
                format!("{v:.d$}")
            })
            .collect()
    }
}

/// The frame of `style.size()` made from `inner` (the scene and its strip, `inner_size()`):
/// the scene shifted right by the left margin, axes with ticks in metres drawn along its left
/// and lower edges, the strip under the axes' labels. Without axes, `inner` itself.
pub fn with_axes(style: &FrameStyle, inner: Pixmap) -> Pixmap {
    if !style.axes {
        return inner;
    }
    let (w, h) = style.size();
    let (left, top, bottom) = style.margins();
    let view = &style.view;
    let s = style.text_scale();
    let mut pm = Pixmap::new(w, h).expect("frame size > 0");
    pm.fill(Color::from_rgba8(
        BACKGROUND[0],
        BACKGROUND[1],
        BACKGROUND[2],
        255,
    ));
    let copy = |pm: &mut Pixmap, y0: u32, rows: u32, to_y: u32| {
        let src = inner.pixels();
        let iw = inner.width();
        let dst = pm.pixels_mut();
        for r in 0..rows {
            for x in 0..iw {
                dst[((to_y + r) * w + left + x) as usize] = src[((y0 + r) * iw + x) as usize];
            }
        }
    };
    copy(&mut pm, 0, view.height, top);
    copy(
        &mut pm,
        view.height,
        inner.height() - view.height,
        top + view.height + bottom,
    );
    // the axes: lines along the scene's left and lower edges, ticks outwards, labels
    let ink = |pm: &mut Pixmap, x: i32, y: i32, rw: i32, rh: i32| {
        if let Some(r) = Rect::from_xywh(x as f32, y as f32, rw as f32, rh as f32) {
            let mut p = paint(INK);
            p.anti_alias = false;
            pm.fill_rect(r, &p, Transform::identity(), None);
        }
    };
    let t = s as i32;
    let (l, y_top) = (left as i32, top as i32);
    let hgt = y_top + view.height as i32;
    ink(&mut pm, l - t, y_top, t, view.height as i32 + t);
    ink(&mut pm, l - t, hgt, view.width as i32 + t, t);
    let tick = 4 * t;
    let xt = Ticks::of(view.min.x, view.max.x, view.width, s);
    let mut last_end = i32::MIN;
    for (v, label) in xt.values.iter().zip(xt.labels()) {
        let (px, _) = view.to_px(dem2d_output::Vec2::new(*v, view.min.y));
        let x = l + px.round() as i32;
        ink(&mut pm, x - t / 2, hgt, t.max(1), tick);
        let lw = width(&label, s);
        let x0 = (x - lw / 2).max(0);
        if x0 > last_end + 4 * t {
            stamp(&mut pm, x0, hgt + tick + 2 * t, &label, s, INK);
            last_end = x0 + lw;
        }
    }
    let unit = "x (m)";
    let uw = width(unit, s);
    if l + view.width as i32 - uw > last_end + 4 * t {
        stamp(
            &mut pm,
            l + view.width as i32 - uw,
            hgt + tick + 2 * t,
            unit,
            s,
            [110, 110, 110],
        );
    }
    let yt = Ticks::of(view.min.y, view.max.y, view.height, s);
    for (v, label) in yt.values.iter().zip(yt.labels()) {
        let (_, py) = view.to_px(dem2d_output::Vec2::new(view.min.x, *v));
        let y = y_top + py.round() as i32;
        ink(&mut pm, l - t - tick, y - t / 2, tick, t.max(1));
        let lw = width(&label, s);
        let y0 = (y - 4 * t).clamp(y_top, hgt - 8 * t);
        stamp(&mut pm, l - t - tick - 2 * t - lw, y0, &label, s, INK);
    }
    stamp(&mut pm, 2 * t, 2 * t, "y (m)", s, [110, 110, 110]);
    pm
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

/// Formats a value of the colour bar.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-2..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
    }
}

/// Draws the frame of `snap` with `walls` and `regions`, each disc coloured by `values[i]` on
/// the style's scale.
pub fn draw_frame(
    style: &FrameStyle,
    snap: &Snapshot,
    walls: &[WallSegment],
    values: &[f64],
    regions: &[Region],
) -> Pixmap {
    let (w, h) = style.inner_size();
    let view = &style.view;
    let mut pm = Pixmap::new(w, h).expect("frame size > 0");
    pm.fill(Color::from_rgba8(
        BACKGROUND[0],
        BACKGROUND[1],
        BACKGROUND[2],
        255,
    ));
    // discs
    for i in 0..snap.len() {
        let (x, y) = view.to_px(snap.position[i]);
        let r = ((snap.radius[i] * view.scale) as f32).max(0.5);
        if x + r < 0.0 || y + r < 0.0 || x - r > w as f32 || y - r > view.height as f32 {
            continue;
        }
        let Some(path) = PathBuilder::from_circle(x, y, r) else {
            continue;
        };
        let rgb = scaled(values.get(i).copied().unwrap_or(0.0), style.range);
        pm.fill_path(
            &path,
            &paint(rgb),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
        if r >= 4.0 {
            let dark = rgb.map(|c| (c as f32 * 0.55) as u8);
            let stroke = Stroke {
                width: (0.08 * r).max(0.75),
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint(dark), &stroke, Transform::identity(), None);
        }
    }
    draw_walls(&mut pm, view, walls, style.text_scale());
    draw_regions(&mut pm, view, regions, style.text_scale());
    let time = format!("t = {:.*} s", style.time_decimals, snap.time);
    let count = format!("{} discs", snap.len());
    draw_strip(&mut pm, style, &[&time, &count]);
    with_axes(style, pm)
}

/// Draws `regions` as dashed rectangle outlines (domain grey, sources green, sinks red) with
/// their labels inside the upper-left corner.
pub fn draw_regions(pm: &mut Pixmap, view: &View, regions: &[Region], text_scale: u32) {
    for r in regions {
        let rgb = match r.kind {
            RegionKind::Domain => [120, 120, 120],
            RegionKind::Source => [0, 150, 60],
            RegionKind::Sink => [200, 30, 30],
        };
        let (x0, y1) = view.to_px(r.lo);
        let (x1, y0) = view.to_px(r.hi);
        let Some(rect) = Rect::from_ltrb(x0, y0, x1.max(x0 + 1.0), y1.max(y0 + 1.0)) else {
            continue;
        };
        let t = text_scale as f32;
        let stroke = Stroke {
            width: 1.5 * t,
            dash: tiny_skia::StrokeDash::new(vec![6.0 * t, 4.0 * t], 0.0),
            ..Stroke::default()
        };
        let path = PathBuilder::from_rect(rect);
        pm.stroke_path(&path, &paint(rgb), &stroke, Transform::identity(), None);
        stamp(
            pm,
            (x0 + 3.0 * t) as i32,
            (y0 + 3.0 * t) as i32,
            &r.label,
            text_scale,
            rgb,
        );
    }
}

/// Draws `walls` (straight, or arcs as polylines) as round-capped lines of width 2 × `text_scale` px in the ink colour.
pub fn draw_walls(pm: &mut Pixmap, view: &View, walls: &[WallSegment], text_scale: u32) {
    let stroke = Stroke {
        width: 2.0 * text_scale as f32,
        line_cap: LineCap::Round,
        ..Stroke::default()
    };
    for wall in walls {
        // The wall's polyline: its two end points, or the chords of an arc.
        let mut pb = PathBuilder::new();
        let pts: Vec<Vec2> = if wall.points.len() >= 2 {
            wall.points.clone()
        } else {
            vec![wall.p, wall.q]
        };
        let (ax, ay) = view.to_px(pts[0]);
        pb.move_to(ax, ay);
        for &p in &pts[1..] {
            let (bx, by) = view.to_px(p);
            pb.line_to(bx, by);
        }
        if let Some(path) = pb.finish() {
            pm.stroke_path(&path, &paint(INK), &stroke, Transform::identity(), None);
        }
    }
}

/// The strip under the scene of a `style.inner_size()` pixmap: up to two `lines` of text on
/// the left (a frame's time and disc count), the colour bar with the style's title and range on
/// the right.
pub fn draw_strip(pm: &mut Pixmap, style: &FrameStyle, lines: &[&str]) {
    let s = style.text_scale();
    let (w, _) = style.inner_size();
    let pad = (4 * s) as i32;
    let text_h = (8 * s) as i32;
    let top = style.view.height as i32;
    if let Some(line) = Rect::from_xywh(0.0, top as f32, w as f32, s as f32) {
        pm.fill_rect(line, &paint([200, 200, 200]), Transform::identity(), None);
    }
    let y0 = top + pad;
    for (k, line) in lines.iter().take(2).enumerate() {
        stamp(
            pm,
            pad,
            y0 + (k as i32 + 1) * pad + k as i32 * text_h,
            line,
            s,
            INK,
        );
    }
    // colour bar
    let bar_x0 = (w as i32 / 2).max(pad);
    let bar_x1 = w as i32 - 2 * pad;
    if bar_x1 - bar_x0 < 16 {
        return;
    }
    stamp(pm, bar_x0, y0, &style.title, s, INK);
    let bar_y = y0 + text_h + pad / 2;
    let bar_h = (10 * s) as i32;
    let n = bar_x1 - bar_x0;
    for k in 0..n {
        let rgb = viridis(k as f64 / (n - 1).max(1) as f64);
        if let Some(r) = Rect::from_xywh((bar_x0 + k) as f32, bar_y as f32, 1.0, bar_h as f32) {
            let mut p = paint(rgb);
            p.anti_alias = false;
            pm.fill_rect(r, &p, Transform::identity(), None);
        }
    }
    let label_y = bar_y + bar_h + pad / 2;
    let lo = fmt_value(style.range.0);
    let hi = fmt_value(style.range.1);
    stamp(pm, bar_x0, label_y, &lo, s, INK);
    stamp(pm, bar_x1 - width(&hi, s), label_y, &hi, s, INK);
}
