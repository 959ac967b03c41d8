//! A plotters drawing backend over an RGB buffer whose text comes from the embedded 8×8 bitmap
//! font ([`crate::glyphs`]): plots need no system fonts and no font rasteriser.

use crate::glyphs;
use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// An RGB8 image that plotters draws on.
#[derive(Debug, Clone)]
pub(crate) struct RgbCanvas {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// Row-major RGB bytes, 3 per pixel.
    pub rgb: Vec<u8>,
}

impl RgbCanvas {
    /// A white canvas of `width` × `height` px.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            rgb: vec![255; (width * height * 3) as usize],
        }
    }
}

/// Integer scale of the 8 px font for a plotters font size (px).
fn font_scale(size: f64) -> u32 {
    ((size / 14.0).floor() as u32).max(1)
}

impl DrawingBackend for &mut RgbCanvas {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        (x, y): BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 {
            return Ok(());
        }
        let a = color.alpha.clamp(0.0, 1.0);
        let k = 3 * (y as usize * self.width as usize + x as usize);
        let (r, g, b) = color.rgb;
        for (c, v) in [r, g, b].into_iter().enumerate() {
            let old = self.rgb[k + c] as f64;
            self.rgb[k + c] = (old + (v as f64 - old) * a).round() as u8;
        }
        Ok(())
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let scale = font_scale(style.size());
        let (w, h) = glyphs::text_size(text, scale);
        let (w, h) = (w as i32, h as i32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let trans = style.transform();
        let mut pixels = Vec::new();
        glyphs::for_each_pixel(text, scale, |x, y| {
            let (x, y) = trans.transform(x + dx, y + dy);
            pixels.push((pos.0 + x, pos.1 + y));
        });
        for p in pixels {
            self.draw_pixel(p, color)?;
        }
        Ok(())
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        Ok(glyphs::text_size(text, font_scale(style.size())))
    }
}
