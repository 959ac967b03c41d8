//! Writers: VTK XML ImageData (`.vti`) with the fields as point data, a ParaView `.pvd`
//! collection for a time series, and CSV profiles.
//!
//! Point-data arrays of a `.vti` (Float64): `number_density` (1/m²), `density` (kg/m²),
//! `area_fraction`, `momentum` (kg/(m·s), 3 components, z = 0), `velocity` (m/s, 3
//! components), `kinetic_stress`, `contact_stress`, `stress` (N/m, 9 components row-major
//! xx xy xz yx yy yz zx zy zz, the z row and column 0), `pressure` (N/m, positive in
//! compression), `temperature` (m²/s²), `coordination`; those not computed are left out.

use crate::fields::{Fields, Profile};
use crate::CgError;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How the arrays of a `.vti` are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    /// Raw little-endian binary in an appended block (compact, exact; the default).
    #[default]
    AppendedRaw,
    /// Decimal text inside each DataArray (readable, larger; 17 significant digits).
    Ascii,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CgError + '_ {
    move |source| CgError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// One named point-data array: components per node and the flat values.
struct Array {
    name: &'static str,
    components: usize,
    values: Vec<f64>,
}

fn tensor9(t: &[[f64; 4]]) -> Vec<f64> {
    t.iter()
        .flat_map(|s| [s[0], s[1], 0.0, s[2], s[3], 0.0, 0.0, 0.0, 0.0])
        .collect()
}

fn arrays(f: &Fields) -> Vec<Array> {
    let scalar = |name, v: &[f64]| Array {
        name,
        components: 1,
        values: v.to_vec(),
    };
    let vector = |name, v: &[dem2d_engine::Vec2]| Array {
        name,
        components: 3,
        values: v.iter().flat_map(|p| [p.x, p.y, 0.0]).collect(),
    };
    let mut out = vec![
        scalar("number_density", &f.number_density),
        scalar("density", &f.density),
        scalar("area_fraction", &f.area_fraction),
        vector("momentum", &f.momentum),
        vector("velocity", &f.velocity),
    ];
    if let Some(t) = &f.kinetic_stress {
        out.push(Array {
            name: "kinetic_stress",
            components: 9,
            values: tensor9(t),
        });
    }
    if let Some(t) = &f.contact_stress {
        out.push(Array {
            name: "contact_stress",
            components: 9,
            values: tensor9(t),
        });
    }
    if f.kinetic_stress.is_some() || f.contact_stress.is_some() {
        out.push(Array {
            name: "stress",
            components: 9,
            values: tensor9(&f.stress()),
        });
        out.push(scalar("pressure", &f.pressure()));
    }
    if let Some(t) = &f.temperature {
        out.push(scalar("temperature", t));
    }
    if let Some(z) = &f.coordination {
        out.push(scalar("coordination", z));
    }
    out
}

/// The `.vti` document for `f` as bytes.
pub fn vti_bytes(f: &Fields, encoding: Encoding) -> Vec<u8> {
    let g = &f.grid;
    let arrays = arrays(f);
    let extent = format!("0 {} 0 {} 0 0", g.nx - 1, g.ny - 1);
    let mut head = String::new();
    let _ = writeln!(head, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        head,
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    );
    let _ = writeln!(
        head,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{:e} {:e} 0\" Spacing=\"{:e} {:e} 1\">",
        g.origin.x, g.origin.y, g.spacing.x, g.spacing.y
    );
    let _ = writeln!(head, "    <FieldData>");
    let _ = writeln!(
        head,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray>",
        f.time
    );
    let _ = writeln!(head, "    </FieldData>");
    let _ = writeln!(head, "    <Piece Extent=\"{extent}\">");
    let tensors = if f.kinetic_stress.is_some() || f.contact_stress.is_some() {
        " Tensors=\"stress\""
    } else {
        ""
    };
    let _ = writeln!(
        head,
        "      <PointData Scalars=\"density\" Vectors=\"velocity\"{tensors}>"
    );
    let mut offset = 0usize;
    for a in &arrays {
        match encoding {
            Encoding::AppendedRaw => {
                let _ = writeln!(
                    head,
                    "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>",
                    a.name, a.components
                );
                offset += 8 + 8 * a.values.len();
            }
            Encoding::Ascii => {
                let _ = writeln!(
                    head,
                    "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">",
                    a.name, a.components
                );
                for row in a.values.chunks(a.components * 4) {
                    let line: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
                    let _ = writeln!(head, "          {}", line.join(" "));
                }
                let _ = writeln!(head, "        </DataArray>");
            }
        }
    }
    let _ = writeln!(head, "      </PointData>");
    let _ = writeln!(head, "      <CellData/>");
    let _ = writeln!(head, "    </Piece>");
    let _ = writeln!(head, "  </ImageData>");
    let mut out = head.into_bytes();
    if encoding == Encoding::AppendedRaw {
        out.extend_from_slice(b"  <AppendedData encoding=\"raw\">\n   _");
        for a in &arrays {
            out.extend_from_slice(&((8 * a.values.len()) as u64).to_le_bytes());
            for v in &a.values {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out.extend_from_slice(b"\n  </AppendedData>\n");
    }
    out.extend_from_slice(b"</VTKFile>\n");
    out
}

/// Writes `f` as a VTK ImageData file at `path`.
pub fn write_vti(path: &Path, f: &Fields, encoding: Encoding) -> Result<(), CgError> {
    std::fs::write(path, vti_bytes(f, encoding)).map_err(io_err(path))
}

/// A ParaView collection (`.pvd`) listing `.vti` files with their times.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PvdSeries {
    entries: Vec<(f64, String)>,
}

impl PvdSeries {
    /// An empty series.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a data set at `time` (s); `file` is relative to the `.pvd`'s folder.
    pub fn push(&mut self, time: f64, file: &str) {
        self.entries.push((time, file.to_string()));
    }

    /// Number of data sets.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The `.pvd` document.
    pub fn to_xml(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, f) in &self.entries {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
                xml_escape(f)
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }

    /// Writes the `.pvd` to `path`.
    pub fn write(&self, path: &Path) -> Result<(), CgError> {
        std::fs::write(path, self.to_xml()).map_err(io_err(path))
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The CSV header and rows of a profile. Columns: the coordinate (`y` or `x`, m),
/// `number_density` (1/m²), `density` (kg/m²), `area_fraction`, `vx`, `vy` (m/s), then if
/// computed the total stress `sxx,sxy,syx,syy` and `pressure` (N/m), the kinetic stress
/// `kxx,kxy,kyy`, the contact stress `cxx,cxy,cyx,cyy` (N/m), `temperature` (m²/s²),
/// `coordination`. The first line, before the column names, is a comment starting with `#`
/// that says what was averaged over ([`crate::Across::describe`]).
pub fn profile_csv(p: &Profile) -> String {
    let f = &p.fields;
    let mut cols: Vec<(&str, Vec<f64>)> = vec![
        (p.axis.name(), p.coordinate.clone()),
        ("number_density", f.number_density.clone()),
        ("density", f.density.clone()),
        ("area_fraction", f.area_fraction.clone()),
        ("vx", f.velocity.iter().map(|v| v.x).collect()),
        ("vy", f.velocity.iter().map(|v| v.y).collect()),
    ];
    if f.kinetic_stress.is_some() || f.contact_stress.is_some() {
        let s = f.stress();
        for (k, name) in ["sxx", "sxy", "syx", "syy"].into_iter().enumerate() {
            cols.push((name, s.iter().map(|t| t[k]).collect()));
        }
        cols.push(("pressure", f.pressure()));
    }
    if let Some(t) = &f.kinetic_stress {
        for (k, name) in [(0, "kxx"), (1, "kxy"), (3, "kyy")] {
            cols.push((name, t.iter().map(|s| s[k]).collect()));
        }
    }
    if let Some(t) = &f.contact_stress {
        for (k, name) in ["cxx", "cxy", "cyx", "cyy"].into_iter().enumerate() {
            cols.push((name, t.iter().map(|s| s[k]).collect()));
        }
    }
    if let Some(t) = &f.temperature {
        cols.push(("temperature", t.clone()));
    }
    if let Some(z) = &f.coordination {
        cols.push(("coordination", z.clone()));
    }
    let mut s = format!(
        "# profile in {}: {}\n",
        p.axis.name(),
        p.across.describe(p.axis)
    );
    let names: Vec<&str> = cols.iter().map(|c| c.0).collect();
    s.push_str(&names.join(","));
    s.push('\n');
    for r in 0..p.coordinate.len() {
        let row: Vec<String> = cols.iter().map(|c| format!("{:e}", c.1[r])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Writes [`profile_csv`] to `path`.
pub fn write_profile_csv(path: &Path, p: &Profile) -> Result<(), CgError> {
    let mut file = std::fs::File::create(path).map_err(io_err(path))?;
    file.write_all(profile_csv(p).as_bytes())
        .map_err(io_err(path))
}

/// `dir/name`, a small helper for the writers' callers.
pub(crate) fn join(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}
