//! Text stamped on frames with the embedded 8×8 bitmap font (no system fonts).

use dem2d_output::glyphs;
use tiny_skia::{Pixmap, PremultipliedColorU8};

/// Draws `text` with its top-left corner at (`x`, `y`) px, `scale` px per font pixel, opaque
/// `rgb`.
pub fn stamp(pixmap: &mut Pixmap, x: i32, y: i32, text: &str, scale: u32, rgb: [u8; 3]) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let c = PremultipliedColorU8::from_rgba(rgb[0], rgb[1], rgb[2], 255).expect("opaque");
    let px = pixmap.pixels_mut();
    glyphs::for_each_pixel(text, scale, |dx, dy| {
        let (px_x, px_y) = (x + dx, y + dy);
        if px_x >= 0 && px_y >= 0 && px_x < w && px_y < h {
            px[(px_y * w + px_x) as usize] = c;
        }
    });
}

/// Width (px) of `text` at `scale`.
pub fn width(text: &str, scale: u32) -> i32 {
    glyphs::text_size(text, scale).0 as i32
}
