//! The animated GIF: every frame quantised to one fixed 256-colour palette (a 6×6×6 colour
//! cube, 24 greys and 16 viridis samples) through a 32×32×32 lookup table, which is fast and
//! needs no per-frame palette search.

use crate::colormap::viridis;
use crate::error::RenderError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tiny_skia::Pixmap;

/// The fixed palette, RGB triples.
pub fn palette() -> Vec<[u8; 3]> {
    let mut p = Vec::with_capacity(256);
    for r in 0..6u32 {
        for g in 0..6u32 {
            for b in 0..6u32 {
                p.push([(r * 51) as u8, (g * 51) as u8, (b * 51) as u8]);
            }
        }
    }
    for k in 1..=24u32 {
        let v = (k * 255 / 25) as u8;
        p.push([v, v, v]);
    }
    for k in 0..16 {
        p.push(viridis(k as f64 / 15.0));
    }
    p
}

/// For each 5-bit-per-channel colour, the nearest palette entry.
fn lookup(palette: &[[u8; 3]]) -> Vec<u8> {
    let mut lut = vec![0u8; 32 * 32 * 32];
    for (k, entry) in lut.iter_mut().enumerate() {
        let c = [
            ((k >> 10) & 31) as i32 * 255 / 31,
            ((k >> 5) & 31) as i32 * 255 / 31,
            (k & 31) as i32 * 255 / 31,
        ];
        let mut best = (i32::MAX, 0);
        for (i, p) in palette.iter().enumerate() {
            let d: i32 = (0..3).map(|j| (c[j] - p[j] as i32).pow(2)).sum();
            if d < best.0 {
                best = (d, i);
            }
        }
        *entry = best.1 as u8;
    }
    lut
}

/// An animated GIF being written frame by frame (to a temporary name, renamed by
/// [`GifWriter::finish`]), looping, at a fixed frame rate.
pub struct GifWriter {
    path: PathBuf,
    tmp: PathBuf,
    enc: gif::Encoder<BufWriter<File>>,
    lut: Vec<u8>,
    size: (u32, u32),
    delay: u16,
}

impl GifWriter {
    /// Starts `path` for frames of `width` × `height` px shown at `fps` frames per second.
    pub fn create(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self, RenderError> {
        if width > u16::MAX as u32 || height > u16::MAX as u32 {
            return Err(encode_err(
                path,
                format!("{width} × {height} px is too large for a GIF"),
            ));
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp"));
        let file = File::create(&tmp).map_err(|e| RenderError::io(&tmp, e))?;
        let pal = palette();
        let flat: Vec<u8> = pal.iter().flatten().copied().collect();
        let mut enc = gif::Encoder::new(BufWriter::new(file), width as u16, height as u16, &flat)
            .map_err(|e| encode_err(path, e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| encode_err(path, e.to_string()))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            enc,
            lut: lookup(&pal),
            size: (width, height),
            delay: (100 / fps.max(1)).max(2) as u16,
        })
    }

    /// Appends one frame (opaque, of the size given at creation).
    pub fn add(&mut self, frame: &Pixmap) -> Result<(), RenderError> {
        if (frame.width(), frame.height()) != self.size {
            return Err(encode_err(&self.path, "frames of different sizes".into()));
        }
        let lut = &self.lut;
        let idx: Vec<u8> = frame
            .data()
            .chunks_exact(4)
            .map(|p| {
                lut[((p[0] as usize >> 3) << 10)
                    | ((p[1] as usize >> 3) << 5)
                    | (p[2] as usize >> 3)]
            })
            .collect();
        let mut f =
            gif::Frame::from_indexed_pixels(self.size.0 as u16, self.size.1 as u16, idx, None);
        f.delay = self.delay;
        self.enc
            .write_frame(&f)
            .map_err(|e| encode_err(&self.path, e.to_string()))
    }

    /// Writes the trailer and renames the file into place.
    pub fn finish(self) -> Result<PathBuf, RenderError> {
        let mut w = self
            .enc
            .into_inner()
            .map_err(|e| encode_err(&self.path, e.to_string()))?;
        w.flush().map_err(|e| RenderError::io(&self.tmp, e))?;
        drop(w);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| RenderError::io(&self.path, e))?;
        Ok(self.path)
    }
}

fn encode_err(path: &Path, message: String) -> RenderError {
    RenderError::Encode {
        path: path.to_path_buf(),
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_has_256_entries_with_black_and_white() {
        let p = palette();
        assert_eq!(p.len(), 256);
        let lut = lookup(&p);
        assert_eq!(p[lut[0] as usize], [0, 0, 0]);
        assert_eq!(p[lut[32 * 32 * 32 - 1] as usize], [255, 255, 255]);
    }
}
