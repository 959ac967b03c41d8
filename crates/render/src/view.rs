//! The fixed view box of a run and the map from metres to pixels (y up in the world, down in
//! the picture).

use dem2d_output::Vec2;

/// A view box (m) drawn into a scene of `width` × `height` px.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Lower-left corner (m).
    pub min: Vec2,
    /// Upper-right corner (m).
    pub max: Vec2,
    /// Scene width (px).
    pub width: u32,
    /// Scene height (px).
    pub height: u32,
    /// Pixels per metre.
    pub scale: f64,
}

impl View {
    /// The view of the box `lo..hi` (m) with a 3 % margin, `width` px wide; the height keeps
    /// the aspect ratio (at least 16 px, at most 8 × the width). A degenerate box becomes a
    /// 1 m square around its centre.
    pub fn fit(lo: Vec2, hi: Vec2, width: u32) -> Self {
        let (mut lo, mut hi) = (lo, hi);
        if !(lo.is_finite() && hi.is_finite()) || hi.x < lo.x || hi.y < lo.y {
            lo = Vec2::new(-0.5, -0.5);
            hi = Vec2::new(0.5, 0.5);
        }
        let c = 0.5 * (lo + hi);
        let mut size = hi - lo;
        let big = size.x.max(size.y);
        let big = if big > 0.0 { big } else { 1.0 };
        size = size.max(Vec2::splat(1e-3 * big));
        let margin = 0.03 * big;
        let size = size + Vec2::splat(2.0 * margin);
        let min = c - 0.5 * size;
        let max = c + 0.5 * size;
        let scale = width as f64 / size.x;
        let height = ((size.y * scale).round() as u32).clamp(16, 8 * width.max(2));
        Self {
            min,
            max,
            width,
            height,
            scale,
        }
    }

    /// Pixel coordinates of the point `p` (m).
    pub fn to_px(&self, p: Vec2) -> (f32, f32) {
        (
            ((p.x - self.min.x) * self.scale) as f32,
            ((self.max.y - p.y) * self.scale) as f32,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_corners() {
        let v = View::fit(Vec2::new(0.0, 0.0), Vec2::new(2.0, 1.0), 212);
        let (x, y) = v.to_px(Vec2::new(0.0, 0.0));
        assert!((x - 6.0).abs() < 1e-3 && (y as f64 - (v.height as f64 - 6.0)).abs() < 1.0);
        assert_eq!(v.height, 112);
    }
}
