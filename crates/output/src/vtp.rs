//! Walls: VTK XML PolyData (`.vtp`), one line cell per wall (a polyline: two points for a
//! straight wall, [`ARC_CHORDS`] chords for a circular arc), binary appended data (raw, UInt64
//! headers), with cell data `wall_index`, `force` (N, the force the discs exert on the wall
//! during the last step, 3 components, z = 0) and `name` (a VTK string array, inline ASCII:
//! each name's bytes then a 0). Field data `TIME` (s).

use crate::vtk::{i64_bytes, vec3_bytes, Appended, VtkType};
use dem2d_engine::Vec2;

/// Chords of the polyline an arc wall is written as (a whole circle; fewer for a shorter arc,
/// at least 4).
pub const ARC_CHORDS: usize = 96;

/// One wall as written to, or read from, a `.vtp` file.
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
    /// The points of the wall's polyline (m), P first and Q last: `[p, q]` for a straight
    /// wall, more for an arc.
    pub points: Vec<Vec2>,
}

impl WallSegment {
    /// A straight wall from `p` to `q` (m) with the force `force` (N).
    pub fn straight(name: &str, p: Vec2, q: Vec2, force: Vec2) -> Self {
        Self {
            name: name.into(),
            p,
            q,
            force,
            points: vec![p, q],
        }
    }
}

/// Writes a `<Piece>` header, its `<Points>` and `<Lines>` for polylines (one line cell per
/// polyline, m), ending after `</Lines>`.
pub(crate) fn push_polylines(h: &mut String, a: &mut Appended, lines: &[&[Vec2]]) {
    let n = lines.len();
    let points: Vec<Vec2> = lines.iter().flat_map(|l| l.iter().copied()).collect();
    h.push_str(&format!(
        "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{n}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n",
        points.len()
    ));
    h.push_str(&a.array(VtkType::Float64, "Points", 3, &vec3_bytes(&points)));
    h.push_str("\n</Points>\n<Lines>\n");
    h.push_str(&a.array(
        VtkType::Int64,
        "connectivity",
        1,
        &i64_bytes((0..points.len()).map(|k| k as i64)),
    ));
    h.push('\n');
    let mut end = 0;
    let offsets: Vec<i64> = lines
        .iter()
        .map(|l| {
            end += l.len() as i64;
            end
        })
        .collect();
    h.push_str(&a.array(VtkType::Int64, "offsets", 1, &i64_bytes(offsets)));
    h.push_str("\n</Lines>\n");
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
    let lines: Vec<Vec<Vec2>> = walls
        .iter()
        .map(|w| {
            if w.points.len() >= 2 {
                w.points.clone()
            } else {
                vec![w.p, w.q]
            }
        })
        .collect();
    let lines: Vec<&[Vec2]> = lines.iter().map(Vec::as_slice).collect();
    push_polylines(&mut h, &mut a, &lines);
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
