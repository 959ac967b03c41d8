//! Selected frames side by side in one picture (for the README figures).

use tiny_skia::{Color, Pixmap, PixmapPaint, Transform};

/// Gap between frames (px).
pub const GAP: u32 = 8;

/// The frames left to right on white, `GAP` px apart, top-aligned.
pub fn montage(frames: &[Pixmap]) -> Option<Pixmap> {
    let w: u32 =
        frames.iter().map(|f| f.width()).sum::<u32>() + GAP * frames.len().saturating_sub(1) as u32;
    let h = frames.iter().map(|f| f.height()).max()?;
    let mut out = Pixmap::new(w, h)?;
    out.fill(Color::WHITE);
    let mut x = 0;
    for f in frames {
        out.draw_pixmap(
            x as i32,
            0,
            f.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
        x += f.width() + GAP;
    }
    Some(out)
}
