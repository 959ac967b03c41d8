//! Walls: VTK XML PolyData (`.vtp`), one line cell per wall, binary appended data (raw, UInt64
//! headers), with cell data `wall_index`, `force` (N, the force the discs exert on the wall
//! during the last step, 3 components, z = 0) and `name` (a VTK string array, inline ASCII:
//! each name's bytes then a 0). Field data `TIME` (s).

use crate::vtk::{i64_bytes, vec3_bytes, Appended, VtkType};
use dem2d_engine::Vec2;

/// One wall segment as written to, or read from, a `.vtp` file.
#[derive(Debug, Clone, PartialEq)]
pub struct WallSegment {
    /// The wall's name.
    pub name: String,
    /// Start point P (m).
    pub p: Vec2,
    /// End point Q (m).
    pub q: Vec2,
    /// Force the discs exert on the wall during the last step (N).
    pub force: Vec2,
}

/// Writes a `<Piece>` header and its `<Points>` and `<Lines>` for segments given as point pairs
/// (`points[2k]`→`points[2k+1]`, m): one line cell per segment, ending after `</Lines>`.
pub(crate) fn push_segments(h: &mut String, a: &mut Appended, points: &[Vec2]) {
    let n = points.len() / 2;
    h.push_str(&format!(
        "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{n}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n",
        2 * n
    ));
    h.push_str(&a.array(VtkType::Float64, "Points", 3, &vec3_bytes(points)));
    h.push_str("\n</Points>\n<Lines>\n");
    h.push_str(&a.array(
        VtkType::Int64,
        "connectivity",
        1,
        &i64_bytes((0..2 * n).map(|k| k as i64)),
    ));
    h.push('\n');
    h.push_str(&a.array(
        VtkType::Int64,
        "offsets",
        1,
        &i64_bytes((1..=n).map(|k| 2 * k as i64)),
    ));
    h.push_str("\n</Lines>\n");
}

/// The bytes of a `.vtp` file holding `walls` at time `time` (s).
pub fn vtp_bytes(walls: &[WallSegment], time: f64) -> Vec<u8> {
    let n = walls.len();
    let mut a = Appended::default();
    let mut h = String::from("<PolyData>\n<FieldData>\n");
    h.push_str(&a.field_f64("TIME", time));
    h.push_str("\n</FieldData>\n");
    let points: Vec<Vec2> = walls.iter().flat_map(|w| [w.p, w.q]).collect();
    push_segments(&mut h, &mut a, &points);
    h.push_str("<CellData>\n");
    h.push_str(
        &a.array(
            VtkType::UInt32,
            "wall_index",
            1,
            &(0..n as u32)
                .flat_map(u32::to_le_bytes)
                .collect::<Vec<u8>>(),
        ),
    );
    h.push('\n');
    let forces: Vec<Vec2> = walls.iter().map(|w| w.force).collect();
    h.push_str(&a.array(VtkType::Float64, "force", 3, &vec3_bytes(&forces)));
    h.push('\n');
    let codes: Vec<String> = walls
        .iter()
        .flat_map(|w| w.name.bytes().chain(std::iter::once(0)))
        .map(|b| b.to_string())
        .collect();
    h.push_str(&format!(
        "<DataArray type=\"String\" Name=\"name\" format=\"ascii\">\n{}\n</DataArray>\n",
        codes.join(" ")
    ));
    h.push_str("</CellData>\n</Piece>\n</PolyData>\n");
    a.finish("PolyData", &h)
}
