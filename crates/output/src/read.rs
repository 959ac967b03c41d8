//! Readers for the files this crate writes: particle snapshots (`.vtu`), walls (`.vtp`) and the
//! generic appended-data layout under them. Used by the tests and by `dem2d render`.

use crate::contacts::ContactRecord;
use crate::error::OutputError;
use crate::vtp::WallSegment;
use crate::xml::tags;
use dem2d_engine::Vec2;
use std::path::Path;

/// One particle snapshot read back from a `.vtu` file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Time (s), the `TIME` field data.
    pub time: f64,
    /// Disc ids.
    pub id: Vec<u32>,
    /// Centres (m).
    pub position: Vec<Vec2>,
    /// Velocities (m/s).
    pub velocity: Vec<Vec2>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Angular velocities (rad/s).
    pub omega: Vec<f64>,
    /// Material indices.
    pub material: Vec<u16>,
    /// Sum of the contact-force magnitudes on each disc (N).
    pub contact_force: Vec<f64>,
    /// Masses (kg); empty when read from a file written before masses were saved.
    pub mass: Vec<f64>,
    /// 0 free, 1 fixed, 2 driven by a wall; empty when read from a file written without it.
    pub fixed: Vec<u8>,
}

impl Snapshot {
    /// Number of discs.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether there are no discs.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Speed |v| of each disc (m/s).
    pub fn speed(&self) -> Vec<f64> {
        self.velocity.iter().map(|v| v.length()).collect()
    }
}

/// One data array of a VTK XML file.
#[derive(Debug, Clone)]
struct Array {
    /// Enclosing element: `Points`, `PointData`, `CellData`, `FieldData`, `Cells`, `Lines`.
    section: String,
    name: String,
    ty: String,
    comps: usize,
    /// Raw little-endian bytes (appended arrays) or the ASCII text (inline arrays).
    bytes: Vec<u8>,
}

/// The data arrays of a VTK XML file written with appended raw data and UInt64 headers.
struct VtkFile {
    path: std::path::PathBuf,
    arrays: Vec<Array>,
}

impl VtkFile {
    fn read(path: &Path) -> Result<Self, OutputError> {
        let bytes = std::fs::read(path).map_err(|e| OutputError::io(path, e))?;
        let err = |m: &str| OutputError::format(path, m.to_string());
        let marker = b"<AppendedData";
        let app = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap_or(bytes.len());
        let header = std::str::from_utf8(&bytes[..app]).map_err(|_| err("header is not UTF-8"))?;
        if !header.contains("header_type=\"UInt64\"") {
            return Err(err("expected header_type=\"UInt64\""));
        }
        if !header.contains("byte_order=\"LittleEndian\"") {
            return Err(err("expected byte_order=\"LittleEndian\""));
        }
        let blob: &[u8] = if app < bytes.len() {
            let rest = &bytes[app..];
            let gt = rest
                .iter()
                .position(|&b| b == b'>')
                .ok_or_else(|| err("unterminated AppendedData"))?;
            if !std::str::from_utf8(&rest[..gt])
                .unwrap_or("")
                .contains("encoding=\"raw\"")
            {
                return Err(err("expected AppendedData encoding=\"raw\""));
            }
            let us = rest[gt..]
                .iter()
                .position(|&b| b == b'_')
                .ok_or_else(|| err("no '_' in AppendedData"))?;
            &rest[gt + us + 1..]
        } else {
            &[]
        };
        let mut stack: Vec<&str> = Vec::new();
        let mut arrays = Vec::new();
        for tag in tags(header) {
            if tag.end {
                stack.pop();
                continue;
            }
            if tag.name == "DataArray" {
                let section = stack.last().copied().unwrap_or("").to_string();
                let name = tag.attr("Name").unwrap_or("").to_string();
                let ty = tag.attr("type").unwrap_or("").to_string();
                let comps = tag
                    .attr("NumberOfComponents")
                    .map_or(Ok(1), str::parse)
                    .map_err(|_| err("bad NumberOfComponents"))?;
                let data = match tag.attr("format") {
                    Some("appended") => {
                        let off: usize = tag
                            .attr("offset")
                            .and_then(|o| o.parse().ok())
                            .ok_or_else(|| err("appended DataArray without offset"))?;
                        let len_bytes = blob
                            .get(off..off + 8)
                            .ok_or_else(|| err("offset past the end of the appended data"))?;
                        let len = u64::from_le_bytes(len_bytes.try_into().unwrap()) as usize;
                        blob.get(off + 8..off + 8 + len)
                            .ok_or_else(|| err("array runs past the end of the appended data"))?
                            .to_vec()
                    }
                    Some("ascii") if !tag.empty => {
                        let text = &header[tag.after..];
                        let end = text.find("</DataArray>").unwrap_or(text.len());
                        text.as_bytes()[..end].to_vec()
                    }
                    _ => Vec::new(),
                };
                arrays.push(Array {
                    section,
                    name,
                    ty,
                    comps,
                    bytes: data,
                });
            }
            if !tag.empty {
                stack.push(tag.name);
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            arrays,
        })
    }

    fn find(&self, section: &str, name: &str) -> Result<&Array, OutputError> {
        self.arrays
            .iter()
            .find(|a| a.section == section && (a.name == name || name.is_empty()))
            .ok_or_else(|| {
                OutputError::format(&self.path, format!("no array '{name}' in <{section}>"))
            })
    }

    /// A Float64 array with `comps` components, flattened.
    fn f64s(&self, section: &str, name: &str, comps: usize) -> Result<Vec<f64>, OutputError> {
        let a = self.find(section, name)?;
        if a.ty != "Float64" || a.comps != comps || a.bytes.len() % 8 != 0 {
            return Err(OutputError::format(
                &self.path,
                format!("array '{name}': expected Float64 × {comps}"),
            ));
        }
        Ok(a.bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect())
    }

    /// 2D vectors from a Float64 × 3 array (z dropped).
    fn vec2s(&self, section: &str, name: &str) -> Result<Vec<Vec2>, OutputError> {
        Ok(self
            .f64s(section, name, 3)?
            .chunks_exact(3)
            .map(|c| Vec2::new(c[0], c[1]))
            .collect())
    }

    /// An unsigned integer array of any width, as u64.
    fn uints(&self, section: &str, name: &str) -> Result<Vec<u64>, OutputError> {
        let a = self.find(section, name)?;
        let w = match a.ty.as_str() {
            "UInt8" => 1,
            "UInt16" => 2,
            "UInt32" => 4,
            "UInt64" | "Int64" => 8,
            _ => {
                return Err(OutputError::format(
                    &self.path,
                    format!("array '{name}': expected an integer type, found {}", a.ty),
                ))
            }
        };
        Ok(a.bytes
            .chunks_exact(w)
            .map(|c| {
                let mut b = [0u8; 8];
                b[..w].copy_from_slice(c);
                u64::from_le_bytes(b)
            })
            .collect())
    }

    /// An Int64 array.
    fn i64s(&self, section: &str, name: &str) -> Result<Vec<i64>, OutputError> {
        let a = self.find(section, name)?;
        if a.ty != "Int64" || a.comps != 1 || a.bytes.len() % 8 != 0 {
            return Err(OutputError::format(
                &self.path,
                format!("array '{name}': expected Int64 × 1"),
            ));
        }
        Ok(a.bytes
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect())
    }

    fn time(&self) -> Result<f64, OutputError> {
        self.f64s("FieldData", "TIME", 1)?
            .first()
            .copied()
            .ok_or_else(|| OutputError::format(&self.path, "empty TIME"))
    }
}

/// Reads a particle snapshot written by [`crate::RunOutput::record`].
pub fn read_snapshot(path: &Path) -> Result<Snapshot, OutputError> {
    let f = VtkFile::read(path)?;
    let s = Snapshot {
        time: f.time()?,
        id: f
            .uints("PointData", "id")?
            .into_iter()
            .map(|x| x as u32)
            .collect(),
        position: f.vec2s("Points", "")?,
        velocity: f.vec2s("PointData", "velocity")?,
        radius: f.f64s("PointData", "radius", 1)?,
        omega: f.f64s("PointData", "angular_velocity", 1)?,
        material: f
            .uints("PointData", "material")?
            .into_iter()
            .map(|x| x as u16)
            .collect(),
        contact_force: f.f64s("PointData", "contact_force", 1)?,
        mass: if f.find("PointData", "mass").is_ok() {
            f.f64s("PointData", "mass", 1)?
        } else {
            Vec::new()
        },
        fixed: if f.find("PointData", "fixed").is_ok() {
            (f.uints("PointData", "fixed")?.into_iter())
                .map(|x| x as u8)
                .collect()
        } else {
            Vec::new()
        },
    };
    let n = s.id.len();
    let lens = [
        s.position.len(),
        s.velocity.len(),
        s.radius.len(),
        s.omega.len(),
        s.material.len(),
        s.contact_force.len(),
    ];
    if lens.iter().any(|&l| l != n)
        || !(s.mass.is_empty() || s.mass.len() == n)
        || !(s.fixed.is_empty() || s.fixed.len() == n)
    {
        return Err(OutputError::format(
            path,
            format!(
                "arrays of different lengths: {n} ids, others {lens:?}, {} masses",
                s.mass.len()
            ),
        ));
    }
    Ok(s)
}

/// Reads the walls of a `.vtp` file written by this crate; also returns its `TIME` (s).
pub fn read_walls_at(path: &Path) -> Result<(f64, Vec<WallSegment>), OutputError> {
    let f = VtkFile::read(path)?;
    let pts = f.vec2s("Points", "")?;
    // One polyline per wall; files without offsets hold one segment per wall.
    let offsets: Vec<usize> = match f.i64s("Lines", "offsets") {
        Ok(o) => o.iter().map(|&x| x.max(0) as usize).collect(),
        Err(_) => (1..=pts.len() / 2).map(|k| 2 * k).collect(),
    };
    let mut lines = Vec::with_capacity(offsets.len());
    let mut start = 0;
    for &end in &offsets {
        if end < start + 2 || end > pts.len() {
            return Err(OutputError::format(
                path,
                format!(
                    "a wall's polyline from point {start} to {end} of {}",
                    pts.len()
                ),
            ));
        }
        lines.push(pts[start..end].to_vec());
        start = end;
    }
    let n = lines.len();
    let forces = f
        .vec2s("CellData", "force")
        .unwrap_or_else(|_| vec![Vec2::ZERO; n]);
    let names: Vec<String> = match f.find("CellData", "name") {
        Ok(a) => {
            let codes: Vec<u8> = std::str::from_utf8(&a.bytes)
                .unwrap_or("")
                .split_ascii_whitespace()
                .filter_map(|c| c.parse().ok())
                .collect();
            codes
                .split(|&b| b == 0)
                .map(|s| String::from_utf8_lossy(s).into_owned())
                .collect()
        }
        Err(_) => Vec::new(),
    };
    let walls = (lines.into_iter().enumerate())
        .map(|(k, points)| WallSegment {
            name: names.get(k).cloned().unwrap_or_else(|| format!("wall{k}")),
            p: points[0],
            q: points[points.len() - 1],
            force: forces.get(k).copied().unwrap_or(Vec2::ZERO),
            points,
        })
        .collect();
    Ok((f.time().unwrap_or(0.0), walls))
}

/// Reads the walls of a `.vtp` file written by this crate.
pub fn read_walls(path: &Path) -> Result<Vec<WallSegment>, OutputError> {
    read_walls_at(path).map(|(_, w)| w)
}

/// Reads the contacts of a `contacts_NNNNNN.vtp` file written by [`crate::RunOutput::record`];
/// also returns its `TIME` (s).
pub fn read_contacts_at(path: &Path) -> Result<(f64, Vec<ContactRecord>), OutputError> {
    let f = VtkFile::read(path)?;
    let bad = |m: String| OutputError::format(path, m);
    let pts = f.vec2s("Points", "")?;
    let i = f.i64s("CellData", "i")?;
    let n = i.len();
    let j = f.i64s("CellData", "j")?;
    let wall = f.i64s("CellData", "wall")?;
    let force = f.vec2s("CellData", "force")?;
    let normal_force = f.f64s("CellData", "normal_force", 1)?;
    let overlap = f.f64s("CellData", "overlap", 1)?;
    // Absent from files written before it existed: no rolling resistance.
    let rolling_torque = f
        .f64s("CellData", "rolling_torque", 1)
        .unwrap_or_else(|_| vec![0.0; n]);
    let lens = [
        j.len(),
        wall.len(),
        force.len(),
        normal_force.len(),
        overlap.len(),
        rolling_torque.len(),
    ];
    if pts.len() != 2 * n || lens.iter().any(|&l| l != n) {
        return Err(bad(format!(
            "{n} contacts but {} points and cell arrays of lengths {lens:?}",
            pts.len()
        )));
    }
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let id = |v: i64, what: &str| {
            u32::try_from(v).map_err(|_| bad(format!("contact {k}: {what} = {v} is not a disc id")))
        };
        let (j, wall) = match (j[k], wall[k]) {
            (jj, -1) => (Some(id(jj, "j")?), None),
            (-1, w) if w >= 0 => (None, Some(w as usize)),
            (jj, w) => {
                return Err(bad(format!(
                    "contact {k}: j = {jj}, wall = {w}: exactly one must be −1"
                )))
            }
        };
        out.push(ContactRecord {
            i: id(i[k], "i")?,
            j,
            wall,
            a_point: pts[2 * k],
            b_point: pts[2 * k + 1],
            force: force[k],
            normal_force: normal_force[k],
            overlap: overlap[k],
            rolling_torque: rolling_torque[k],
        });
    }
    Ok((f.time()?, out))
}

/// Reads the contacts of a `contacts_NNNNNN.vtp` file written by [`crate::RunOutput::record`].
pub fn read_contacts(path: &Path) -> Result<Vec<ContactRecord>, OutputError> {
    read_contacts_at(path).map(|(_, c)| c)
}

/// The contacts file that goes with the particle snapshot `vtu`: `particles_NNNNNN.vtu` →
/// `contacts_NNNNNN.vtp` in the same directory; `None` if the name is not of that form.
pub fn contacts_path_for(vtu: &Path) -> Option<std::path::PathBuf> {
    let name = vtu.file_name()?.to_str()?;
    let digits = name.strip_prefix("particles_")?.strip_suffix(".vtu")?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some(vtu.with_file_name(format!("contacts_{digits}.vtp")))
}

/// Reads the particle snapshot `vtu` and its contacts (the `contacts_NNNNNN.vtp` beside it,
/// see [`contacts_path_for`]). The contacts are `None` when that file does not exist (a run
/// written before contacts were saved); a contacts file with another `TIME` than the snapshot
/// is an error.
pub fn read_snapshot_with_contacts(
    vtu: &Path,
) -> Result<(Snapshot, Option<Vec<ContactRecord>>), OutputError> {
    let snap = read_snapshot(vtu)?;
    let Some(path) = contacts_path_for(vtu).filter(|p| p.exists()) else {
        return Ok((snap, None));
    };
    let (t, contacts) = read_contacts_at(&path)?;
    if t.to_bits() != snap.time.to_bits() {
        return Err(OutputError::format(
            &path,
            format!("TIME = {t} s but the particle snapshot has {} s", snap.time),
        ));
    }
    Ok((snap, Some(contacts)))
}
