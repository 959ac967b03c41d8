//! The parts shared by the VTK XML writers: data arrays stored as binary appended data, raw
//! encoding, little-endian, each block preceded by its length in bytes as a UInt64
//! (`version="1.0"`, `header_type="UInt64"`).

use dem2d_engine::Vec2;
use std::fmt::Write;

/// The scalar types the writers use, with their VTK names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum VtkType {
    /// 64-bit float.
    Float64,
    /// 64-bit signed integer.
    Int64,
    /// 32-bit unsigned integer.
    UInt32,
    /// 16-bit unsigned integer.
    UInt16,
    /// 8-bit unsigned integer.
    UInt8,
}

impl VtkType {
    /// The `type` attribute.
    pub(crate) fn name(self) -> &'static str {
        match self {
            VtkType::Float64 => "Float64",
            VtkType::Int64 => "Int64",
            VtkType::UInt32 => "UInt32",
            VtkType::UInt16 => "UInt16",
            VtkType::UInt8 => "UInt8",
        }
    }
}

/// The appended-data section being built, and the XML tags that refer into it.
#[derive(Debug, Default)]
pub(crate) struct Appended {
    blob: Vec<u8>,
}

impl Appended {
    /// Appends one array's bytes (with its UInt64 length header) and returns the
    /// `<DataArray …/>` tag that points at it.
    pub(crate) fn array(&mut self, ty: VtkType, name: &str, comps: usize, bytes: &[u8]) -> String {
        let offset = self.blob.len();
        self.blob
            .extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        self.blob.extend_from_slice(bytes);
        let mut tag = format!("<DataArray type=\"{}\"", ty.name());
        if !name.is_empty() {
            let _ = write!(tag, " Name=\"{}\"", escape(name));
        }
        if comps != 1 {
            let _ = write!(tag, " NumberOfComponents=\"{comps}\"");
        }
        let _ = write!(tag, " format=\"appended\" offset=\"{offset}\"/>");
        tag
    }

    /// A one-tuple Float64 field-data array (e.g. `TIME`).
    pub(crate) fn field_f64(&mut self, name: &str, value: f64) -> String {
        let tag = self.array(VtkType::Float64, name, 1, &value.to_le_bytes());
        tag.replacen("<DataArray ", "<DataArray NumberOfTuples=\"1\" ", 1)
    }

    /// The whole file: `header` (everything inside `<VTKFile>` before the appended data),
    /// then the appended section.
    pub(crate) fn finish(self, file_type: &str, header: &str) -> Vec<u8> {
        let mut out = Vec::with_capacity(header.len() + self.blob.len() + 256);
        out.extend_from_slice(
            format!(
                "<?xml version=\"1.0\"?>\n<VTKFile type=\"{file_type}\" version=\"1.0\" \
                 byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
            )
            .as_bytes(),
        );
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(b"<AppendedData encoding=\"raw\">\n_");
        out.extend_from_slice(&self.blob);
        out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
        out
    }
}

/// XML attribute escaping.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Little-endian bytes of `f64`s.
pub(crate) fn f64_bytes(v: impl IntoIterator<Item = f64>) -> Vec<u8> {
    v.into_iter().flat_map(f64::to_le_bytes).collect()
}

/// Little-endian bytes of 2D vectors as 3-component (x, y, 0) tuples.
pub(crate) fn vec3_bytes(v: &[Vec2]) -> Vec<u8> {
    f64_bytes(v.iter().flat_map(|p| [p.x, p.y, 0.0]))
}

/// Little-endian bytes of `i64`s.
pub(crate) fn i64_bytes(v: impl IntoIterator<Item = i64>) -> Vec<u8> {
    v.into_iter().flat_map(i64::to_le_bytes).collect()
}
