//! One frame: the discs (anti-aliased, coloured on the viridis scale), the walls, and below the
//! scene a strip with the time, the disc count and the colour bar.

use crate::colormap::{scaled, viridis};
use crate::text::{stamp, width};
use crate::view::View;
use dem2d_output::{Snapshot, WallSegment};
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

    /// Frame size (px).
    pub fn size(&self) -> (u32, u32) {
        (self.view.width, self.view.height + self.strip_height())
    }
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

/// Draws the frame of `snap` with `walls`, each disc coloured by `values[i]` on the style's
/// scale.
pub fn draw_frame(
    style: &FrameStyle,
    snap: &Snapshot,
    walls: &[WallSegment],
    values: &[f64],
) -> Pixmap {
    let (w, h) = style.size();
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
    let time = format!("t = {:.*} s", style.time_decimals, snap.time);
    let count = format!("{} discs", snap.len());
    draw_strip(&mut pm, style, &[&time, &count]);
    pm
}

/// Draws `walls` as round-capped lines of width 2 × `text_scale` px in the ink colour.
pub fn draw_walls(pm: &mut Pixmap, view: &View, walls: &[WallSegment], text_scale: u32) {
    let stroke = Stroke {
        width: 2.0 * text_scale as f32,
        line_cap: LineCap::Round,
        ..Stroke::default()
    };
    for wall in walls {
        let mut pb = PathBuilder::new();
        let (ax, ay) = view.to_px(wall.p);
        let (bx, by) = view.to_px(wall.q);
        pb.move_to(ax, ay);
        pb.line_to(bx, by);
        if let Some(path) = pb.finish() {
            pm.stroke_path(&path, &paint(INK), &stroke, Transform::identity(), None);
        }
    }
}

/// The strip under the scene of a `style.size()` pixmap: up to two `lines` of text on the left
/// (a frame's time and disc count), the colour bar with the style's title and range on the
/// right.
pub fn draw_strip(pm: &mut Pixmap, style: &FrameStyle, lines: &[&str]) {
    let s = style.text_scale();
    let (w, _) = style.size();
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
