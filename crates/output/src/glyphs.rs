//! Text as pixels from the embedded 8×8 bitmap font (`font8x8`), so that plots and frames need
//! no system fonts. Each character is 8 × 8 font pixels, scaled by an integer factor.

use font8x8::legacy::BASIC_LEGACY;

/// Width and height (px) of `text` drawn at integer `scale` (1: 8 px per character).
pub fn text_size(text: &str, scale: u32) -> (u32, u32) {
    let scale = scale.max(1);
    (8 * scale * text.chars().count() as u32, 8 * scale)
}

/// Calls `pixel(x, y)` for every lit pixel of `text` drawn at integer `scale`, with (x, y) in
/// pixels relative to the top-left corner of the text. Characters outside ASCII print as `?`.
pub fn for_each_pixel(text: &str, scale: u32, mut pixel: impl FnMut(i32, i32)) {
    let scale = scale.max(1) as i32;
    for (k, c) in text.chars().enumerate() {
        let code = if c.is_ascii() {
            c as usize
        } else {
            '?' as usize
        };
        let glyph = BASIC_LEGACY[code];
        let x0 = k as i32 * 8 * scale;
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for sy in 0..scale {
                        for sx in 0..scale {
                            pixel(x0 + col * scale + sx, row as i32 * scale + sy);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_pixels() {
        assert_eq!(text_size("ab", 2), (32, 16));
        let mut n = 0;
        let mut max_x = 0;
        for_each_pixel("T", 1, |x, _| {
            n += 1;
            max_x = max_x.max(x);
        });
        assert!(n > 5 && max_x < 8);
        let mut blank = 0;
        for_each_pixel(" ", 3, |_, _| blank += 1);
        assert_eq!(blank, 0);
    }
}
