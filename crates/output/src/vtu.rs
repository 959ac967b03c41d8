//! Particle snapshots: VTK XML UnstructuredGrid (`.vtu`), one VTK_VERTEX cell per disc, binary
//! appended data (raw, UInt64 headers).
//!
//! Points: the disc centres (m), z = 0. Point data: `radius` (m), `velocity` (m/s, 3
//! components, z = 0), `angular_velocity` (rad/s), `material` (index), `id`, `speed` (m/s),
//! `contact_force` (N, the sum of the magnitudes of the contact forces on the disc) and `mass`
//! (kg, as the engine's mass model gives it; needed to coarse-grain the snapshot) and `fixed`
//! (0 a free disc, 1 a fixed one, 2 one driven by a wall's motion). Field
//! data: `TIME` (s) and `CYCLE` (step index).

use crate::vtk::{f64_bytes, i64_bytes, vec3_bytes, Appended, VtkType};
use dem2d_engine::Vec2;

/// VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// The disc data of one snapshot, borrowed from the engine's arrays or a [`crate::Snapshot`].
#[derive(Debug, Clone, Copy)]
pub struct SnapshotData<'a> {
    /// Time of the snapshot (s).
    pub time: f64,
    /// Step index.
    pub step: u64,
    /// Disc ids.
    pub id: &'a [u32],
    /// Centres (m).
    pub position: &'a [Vec2],
    /// Velocities (m/s).
    pub velocity: &'a [Vec2],
    /// Radii (m).
    pub radius: &'a [f64],
    /// Angular velocities (rad/s).
    pub omega: &'a [f64],
    /// Material indices.
    pub material: &'a [u16],
    /// Sum of contact-force magnitudes on each disc (N).
    pub contact_force: &'a [f64],
    /// Masses (kg).
    pub mass: &'a [f64],
    /// 0 free, 1 fixed, 2 driven by a wall, per disc.
    pub fixed: &'a [u8],
}

/// The bytes of a `.vtu` file holding `s`.
pub fn vtu_bytes(s: &SnapshotData<'_>) -> Vec<u8> {
    let n = s.id.len();
    let mut a = Appended::default();
    let mut h = String::new();
    h.push_str("<UnstructuredGrid>\n<FieldData>\n");
    h.push_str(&a.field_f64("TIME", s.time));
    h.push('\n');
    let cycle = a.array(VtkType::Int64, "CYCLE", 1, &(s.step as i64).to_le_bytes());
    h.push_str(&cycle.replacen("<DataArray ", "<DataArray NumberOfTuples=\"1\" ", 1));
    h.push_str("\n</FieldData>\n");
    h.push_str(&format!(
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n<Points>\n"
    ));
    h.push_str(&a.array(VtkType::Float64, "Points", 3, &vec3_bytes(s.position)));
    h.push_str("\n</Points>\n<Cells>\n");
    h.push_str(&a.array(
        VtkType::Int64,
        "connectivity",
        1,
        &i64_bytes((0..n).map(|k| k as i64)),
    ));
    h.push('\n');
    h.push_str(&a.array(
        VtkType::Int64,
        "offsets",
        1,
        &i64_bytes((1..=n).map(|k| k as i64)),
    ));
    h.push('\n');
    h.push_str(&a.array(VtkType::UInt8, "types", 1, &vec![VTK_VERTEX; n]));
    h.push_str("\n</Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    let speed: Vec<f64> = s.velocity.iter().map(|v| v.length()).collect();
    let arrays: [(VtkType, &str, usize, Vec<u8>); 9] = [
        (
            VtkType::Float64,
            "radius",
            1,
            f64_bytes(s.radius.iter().copied()),
        ),
        (VtkType::Float64, "velocity", 3, vec3_bytes(s.velocity)),
        (
            VtkType::Float64,
            "angular_velocity",
            1,
            f64_bytes(s.omega.iter().copied()),
        ),
        (
            VtkType::UInt16,
            "material",
            1,
            s.material.iter().flat_map(|m| m.to_le_bytes()).collect(),
        ),
        (
            VtkType::UInt32,
            "id",
            1,
            s.id.iter().flat_map(|m| m.to_le_bytes()).collect(),
        ),
        (VtkType::Float64, "speed", 1, f64_bytes(speed)),
        (
            VtkType::Float64,
            "contact_force",
            1,
            f64_bytes(s.contact_force.iter().copied()),
        ),
        (
            VtkType::Float64,
            "mass",
            1,
            f64_bytes(s.mass.iter().copied()),
        ),
        (VtkType::UInt8, "fixed", 1, s.fixed.to_vec()),
    ];
    for (ty, name, comps, bytes) in arrays {
        h.push_str(&a.array(ty, name, comps, &bytes));
        h.push('\n');
    }
    h.push_str("</PointData>\n</Piece>\n</UnstructuredGrid>\n");
    a.finish("UnstructuredGrid", &h)
}
