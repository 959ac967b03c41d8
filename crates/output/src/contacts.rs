//! Contacts of a snapshot: VTK XML PolyData (`contacts_NNNNNN.vtp`), one line cell per touching
//! contact, binary appended data (raw, UInt64 headers), written beside each particle snapshot
//! so that the contact stress can be coarse-grained afterwards (`dem2d fields`).
//!
//! Each cell is a line of two points of its own: disc a's centre, then disc b's centre (across
//! a periodic side: the centre of b's image that touches a) or, for a wall contact, the point
//! of the wall closest to a's centre (`point − overlap·normal` of the engine's
//! [`ContactView`](dem2d_engine::ContactView): the wall surface at the contact).
//! Cell data:
//! - `i` (Int64): the id of disc a;
//! - `j` (Int64): the id of disc b, or −1 for a wall;
//! - `wall` (Int64): the wall index, or −1 for a disc;
//! - `force` (Float64 × 3, z = 0): the force on a during the last step (N); b receives −force;
//! - `normal_force` (Float64): the normal component −force·e (N), e the unit normal from a
//!   towards b: positive when the contact pushes a and b apart, negative under cohesion;
//! - `overlap` (Float64): δ (m);
//! - `rolling_torque` (Float64): the pure (rolling-resistance) torque on a during the last
//!   step (N·m), apart from the tangential force's; b receives −torque; 0 for the linear law
//!   (and in files written before it existed, when read back).
//!
//! Field data `TIME` (s) and `CYCLE` (step index), as in the particle snapshot.

use crate::vtk::{f64_bytes, i64_bytes, vec3_bytes, Appended, VtkType};
use crate::vtp::push_segments;
use dem2d_engine::{Partner, Vec2, World};

/// One contact as written to, or read from, a `contacts_NNNNNN.vtp` file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRecord {
    /// Id of disc a (the disc the force acts on).
    pub i: u32,
    /// Id of disc b, or `None` for a wall contact.
    pub j: Option<u32>,
    /// Index of the wall, or `None` for a disc–disc contact.
    pub wall: Option<usize>,
    /// Centre of disc a (m), the line's first point.
    pub a_point: Vec2,
    /// Centre of disc b, or the wall point closest to a's centre (m), the line's second point.
    /// For a contact across a periodic side, the centre of the image of b that touches a
    /// (x_b + the contact's image shift), so that b_point − a_point is the branch vector.
    pub b_point: Vec2,
    /// Force on disc a during the last step (N); the partner receives −force.
    pub force: Vec2,
    /// Normal component −force·e (N), e the unit normal from a towards b; positive in
    /// compression.
    pub normal_force: f64,
    /// Overlap δ (m).
    pub overlap: f64,
    /// Pure (rolling-resistance) torque on disc a during the last step (N·m); the partner
    /// receives −torque.
    pub rolling_torque: f64,
}

impl ContactRecord {
    /// Whether the partner is a wall.
    pub fn is_wall(&self) -> bool {
        self.wall.is_some()
    }
}

/// The touching contacts of `world` ([`World::for_each_contact`]) as records, in the engine's
/// order: disc–disc contacts, then disc–wall contacts.
pub fn contact_records(world: &World) -> Vec<ContactRecord> {
    let p = world.particles();
    let mut out = Vec::new();
    world.for_each_contact(|c| {
        let (j, wall, b_point) = match c.b {
            // Across a periodic side: the image of b that touches a (x_b + shift).
            Partner::Disc(j) => (Some(p.id[j]), None, p.position[j] + c.shift),
            Partner::Wall(w) => (None, Some(w), c.point - c.normal * c.overlap),
        };
        out.push(ContactRecord {
            i: p.id[c.a],
            j,
            wall,
            a_point: p.position[c.a],
            b_point,
            force: c.force,
            normal_force: -c.force.dot(c.normal),
            overlap: c.overlap,
            rolling_torque: c.torque,
        });
    });
    out
}

/// The bytes of a `contacts_NNNNNN.vtp` file holding `contacts` at time `time` (s), step `step`.
pub fn contacts_vtp_bytes(contacts: &[ContactRecord], time: f64, step: u64) -> Vec<u8> {
    let mut a = Appended::default();
    let mut h = String::from("<PolyData>\n<FieldData>\n");
    h.push_str(&a.field_f64("TIME", time));
    h.push('\n');
    let cycle = a.array(VtkType::Int64, "CYCLE", 1, &(step as i64).to_le_bytes());
    h.push_str(&cycle.replacen("<DataArray ", "<DataArray NumberOfTuples=\"1\" ", 1));
    h.push_str("\n</FieldData>\n");
    let points: Vec<Vec2> = contacts
        .iter()
        .flat_map(|c| [c.a_point, c.b_point])
        .collect();
    push_segments(&mut h, &mut a, &points);
    h.push_str("<CellData Scalars=\"normal_force\" Vectors=\"force\">\n");
    let forces: Vec<Vec2> = contacts.iter().map(|c| c.force).collect();
    let arrays: [(VtkType, &str, usize, Vec<u8>); 7] = [
        (
            VtkType::Int64,
            "i",
            1,
            i64_bytes(contacts.iter().map(|c| c.i as i64)),
        ),
        (
            VtkType::Int64,
            "j",
            1,
            i64_bytes(contacts.iter().map(|c| c.j.map_or(-1, |j| j as i64))),
        ),
        (
            VtkType::Int64,
            "wall",
            1,
            i64_bytes(contacts.iter().map(|c| c.wall.map_or(-1, |w| w as i64))),
        ),
        (VtkType::Float64, "force", 3, vec3_bytes(&forces)),
        (
            VtkType::Float64,
            "normal_force",
            1,
            f64_bytes(contacts.iter().map(|c| c.normal_force)),
        ),
        (
            VtkType::Float64,
            "overlap",
            1,
            f64_bytes(contacts.iter().map(|c| c.overlap)),
        ),
        (
            VtkType::Float64,
            "rolling_torque",
            1,
            f64_bytes(contacts.iter().map(|c| c.rolling_torque)),
        ),
    ];
    for (ty, name, comps, bytes) in arrays {
        h.push_str(&a.array(ty, name, comps, &bytes));
        h.push('\n');
    }
    h.push_str("</CellData>\n</Piece>\n</PolyData>\n");
    a.finish("PolyData", &h)
}
