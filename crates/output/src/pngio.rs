//! PNG encoding of RGB and RGBA buffers (the `png` crate), written atomically.

use crate::atomic::write_atomic;
use crate::error::OutputError;
use std::path::Path;

/// Encodes row-major 8-bit pixels (`channels` = 3 for RGB, 4 for RGBA) as PNG bytes.
pub fn png_bytes(width: u32, height: u32, channels: u8, data: &[u8]) -> Result<Vec<u8>, String> {
    let color = match channels {
        3 => png::ColorType::Rgb,
        4 => png::ColorType::Rgba,
        c => return Err(format!("{c} channels: expected 3 or 4")),
    };
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(color);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(data).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Writes `data` (RGB when `channels` = 3, RGBA when 4) to the PNG file `path`, atomically.
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    channels: u8,
    data: &[u8],
) -> Result<(), OutputError> {
    let bytes = png_bytes(width, height, channels, data).map_err(|message| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    })?;
    write_atomic(path, &bytes)
}
