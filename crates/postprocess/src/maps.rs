//! PNG maps of a grid field: each pixel coloured on the viridis scale by the bilinear
//! interpolation of the node values, nodes with too little material left blank, the walls (and
//! for the speed, velocity arrows) drawn on top, axes with ticks in metres, and under them the
//! strip of `dem2d render` (time, a note, the colour bar).

use dem2d_fields::{Grid, Vec2};
use dem2d_output::WallSegment;
use dem2d_render::colormap::scaled;
use dem2d_render::frame::{draw_strip, draw_walls, with_axes, FrameStyle, BACKGROUND};
use dem2d_render::view::View;
use tiny_skia::{
    Color, LineCap, Paint, PathBuilder, Pixmap, PremultipliedColorU8, Stroke, Transform,
};

/// Narrowest scene (px), so that the colour bar stays legible.
pub const MIN_MAP_WIDTH: u32 = 320;

/// One map to draw.
#[derive(Debug, Clone)]
pub struct MapSpec<'a> {
    /// The grid of `values`.
    pub grid: &'a Grid,
    /// One value per node (x fastest, as in [`Grid::index`]).
    pub values: &'a [f64],
    /// Per node: whether the node holds material and is drawn (blank otherwise).
    pub shown: &'a [bool],
    /// The box drawn (m): the run's walls and discs.
    pub lo: Vec2,
    /// Upper-right corner of the box drawn (m).
    pub hi: Vec2,
    /// Walls drawn on top.
    pub walls: &'a [WallSegment],
    /// The colour bar's title, with the unit.
    pub title: &'a str,
    /// Up to two lines of text on the left of the strip.
    pub lines: [&'a str; 2],
    /// Colour scale; `None`: from the shown values (see [`auto_range`]).
    pub range: Option<(f64, f64)>,
    /// Length of the longer side of the scene (px).
    pub size: u32,
    /// Decimals of time stamps (kept for the style; the caller formats `lines`).
    pub time_decimals: usize,
    /// Velocity per node (m/s), drawn as arrows over the map at nodes about 32 px apart,
    /// scaled so that the top of the colour range is 0.9 of that distance; `None`: no arrows.
    pub arrows: Option<&'a [Vec2]>,
}

/// The colour scale of `values` over the `shown` nodes: (min(0, lowest), highest); a scale
/// of zero length becomes (lo, lo + 1).
pub fn auto_range(values: &[f64], shown: &[bool]) -> (f64, f64) {
    let mut lo = 0.0_f64;
    let mut hi = f64::NEG_INFINITY;
    for (v, s) in values.iter().zip(shown) {
        if *s && v.is_finite() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        (lo, lo + 1.0)
    } else {
        (lo, hi)
    }
}

/// The scene width (px) for a box `lo..hi` whose longer side is drawn `size` px long.
fn scene_width(lo: Vec2, hi: Vec2, size: u32) -> u32 {
    let d = hi - lo;
    if d.x >= d.y || d.y.is_nan() || d.y <= 0.0 {
        size.max(MIN_MAP_WIDTH)
    } else {
        ((size as f64 * d.x / d.y).round() as u32).max(MIN_MAP_WIDTH)
    }
}

/// Value at `p` (m) by bilinear interpolation over the shown nodes of the cell holding `p`,
/// weights renormalised; `None` outside the grid or where shown nodes carry less than half the
/// weight.
fn sample(grid: &Grid, values: &[f64], shown: &[bool], p: Vec2) -> Option<f64> {
    let gx = (p.x - grid.origin.x) / grid.spacing.x;
    let gy = (p.y - grid.origin.y) / grid.spacing.y;
    let (mx, my) = ((grid.nx - 1) as f64, (grid.ny - 1) as f64);
    if !(gx >= 0.0 && gy >= 0.0 && gx <= mx && gy <= my) {
        return None;
    }
    let i0 = (gx.floor() as usize).min(grid.nx.saturating_sub(2));
    let j0 = (gy.floor() as usize).min(grid.ny.saturating_sub(2));
    let (tx, ty) = (gx - i0 as f64, gy - j0 as f64);
    let mut sum = 0.0;
    let mut weight = 0.0;
    for (di, wx) in [(0, 1.0 - tx), (1, tx)] {
        for (dj, wy) in [(0, 1.0 - ty), (1, ty)] {
            let (i, j) = (i0 + di, j0 + dj);
            if i >= grid.nx || j >= grid.ny {
                continue;
            }
            let k = grid.index(i, j);
            let w = wx * wy;
            if shown[k] && w > 0.0 {
                sum += w * values[k];
                weight += w;
            }
        }
    }
    (weight >= 0.5).then(|| sum / weight)
}

/// Draws the map; returns the picture and the colour scale used.
pub fn draw_map(spec: &MapSpec<'_>) -> (Pixmap, (f64, f64)) {
    let range = spec
        .range
        .unwrap_or_else(|| auto_range(spec.values, spec.shown));
    let view = View::fit(spec.lo, spec.hi, scene_width(spec.lo, spec.hi, spec.size));
    let style = FrameStyle {
        view,
        range,
        title: spec.title.to_string(),
        time_decimals: spec.time_decimals,
        axes: true,
    };
    let (w, h) = style.inner_size();
    let mut pm = Pixmap::new(w, h).expect("map size > 0");
    pm.fill(Color::from_rgba8(
        BACKGROUND[0],
        BACKGROUND[1],
        BACKGROUND[2],
        255,
    ));
    let px = pm.pixels_mut();
    for py in 0..view.height {
        let y = view.max.y - (py as f64 + 0.5) / view.scale;
        for pxx in 0..view.width {
            let x = view.min.x + (pxx as f64 + 0.5) / view.scale;
            if let Some(v) = sample(spec.grid, spec.values, spec.shown, Vec2::new(x, y)) {
                let c = scaled(v, range);
                px[(py * w + pxx) as usize] =
                    PremultipliedColorU8::from_rgba(c[0], c[1], c[2], 255).expect("opaque");
            }
        }
    }
    draw_walls(&mut pm, &view, spec.walls, style.text_scale());
    if let Some(v) = spec.arrows {
        draw_arrows(&mut pm, &view, spec, v, range.1, style.text_scale());
    }
    draw_strip(&mut pm, &style, &spec.lines);
    (with_axes(&style, pm), range)
}

/// Arrows of the velocity `v` at the shown nodes of every k-th row and column (k such that
/// they are about 32 px apart), a speed of `top` (m/s) drawn 0.9 × that distance long.
fn draw_arrows(pm: &mut Pixmap, view: &View, spec: &MapSpec<'_>, v: &[Vec2], top: f64, s: u32) {
    let g = spec.grid;
    let node_px = g.spacing.x * view.scale;
    if !(node_px > 0.0 && top > 0.0) || v.len() != g.len() {
        return;
    }
    let every = ((32.0 * s as f64 / node_px).ceil() as usize).max(1);
    let length = 0.9 * every as f64 * node_px / top;
    let mut paint = Paint::default();
    paint.set_color_rgba8(255, 255, 255, 230);
    paint.anti_alias = true;
    let stroke = Stroke {
        width: 1.2 * s as f32,
        line_cap: LineCap::Round,
        ..Stroke::default()
    };
    let half = every / 2;
    for j in (half..g.ny).step_by(every) {
        for i in (half..g.nx).step_by(every) {
            let k = g.index(i, j);
            if !spec.shown[k] {
                continue;
            }
            let vel = v[k];
            let len = vel.length() * length;
            if !(len.is_finite() && len >= 2.0 * s as f64) {
                continue;
            }
            let (x, y) = view.to_px(g.node(i, j));
            let d = vel / vel.length();
            let (dx, dy) = ((d.x * len) as f32, (-d.y * len) as f32);
            let (tx, ty) = (x + 0.5 * dx, y + 0.5 * dy);
            let (bx, by) = (x - 0.5 * dx, y - 0.5 * dy);
            let head = (0.35 * len as f32).min(6.0 * s as f32);
            let (ux, uy) = (dx / len as f32, dy / len as f32);
            let mut pb = PathBuilder::new();
            pb.move_to(bx, by);
            pb.line_to(tx, ty);
            pb.move_to(tx - head * (ux - 0.5 * uy), ty - head * (uy + 0.5 * ux));
            pb.line_to(tx, ty);
            pb.line_to(tx - head * (ux + 0.5 * uy), ty - head * (uy - 0.5 * ux));
            if let Some(path) = pb.finish() {
                pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_interpolate_and_blank_outside() {
        let g = Grid::new(Vec2::ZERO, Vec2::splat(1.0), 3, 2);
        let values = [0.0, 1.0, 2.0, 10.0, 11.0, 12.0];
        let all = [true; 6];
        let v = sample(&g, &values, &all, Vec2::new(0.5, 0.5)).unwrap();
        assert!((v - 5.5).abs() < 1e-12);
        assert_eq!(sample(&g, &values, &all, Vec2::new(2.0, 1.0)), Some(12.0));
        assert_eq!(sample(&g, &values, &all, Vec2::new(-0.1, 0.5)), None);
        let mut some = all;
        some[0] = false;
        some[1] = false;
        some[3] = false;
        assert_eq!(sample(&g, &values, &some, Vec2::new(0.1, 0.1)), None);
        assert_eq!(auto_range(&values, &some), (0.0, 12.0));
        assert_eq!(auto_range(&[3.0], &[true]), (0.0, 3.0));
        assert_eq!(auto_range(&[-2.0], &[true]), (-2.0, -1.0));
    }

    #[test]
    fn draws_a_map_with_the_strip() {
        let g = Grid::new(Vec2::ZERO, Vec2::splat(0.01), 11, 21);
        let values: Vec<f64> = (0..g.len()).map(|k| g.node_at(k).y).collect();
        let shown = vec![true; g.len()];
        let spec = MapSpec {
            grid: &g,
            values: &values,
            shown: &shown,
            lo: Vec2::ZERO,
            hi: Vec2::new(0.1, 0.2),
            walls: &[],
            title: "y (m)",
            lines: ["t = 0 s", ""],
            range: None,
            size: 400,
            time_decimals: 3,
            arrows: None,
        };
        let (pm, range) = draw_map(&spec);
        assert_eq!(range, (0.0, 0.2));
        let (left, _) = FrameStyle {
            view: View::fit(spec.lo, spec.hi, MIN_MAP_WIDTH),
            range,
            title: String::new(),
            time_decimals: 3,
            axes: true,
        }
        .axes_margins();
        assert_eq!(pm.width(), MIN_MAP_WIDTH + left);
        assert!(pm.height() > 400);
        // top of the scene is the high end of the scale, the bottom the low end
        let at = |x: u32, y: u32| pm.pixel(x, y).unwrap();
        let mid = left + MIN_MAP_WIDTH / 2;
        let top = at(mid, 20);
        let bottom = at(mid, 380);
        assert!(top.green() > bottom.green());
    }
}
