//! What coarse-graining reads: the discs and their contacts, either borrowed from a running
//! [`World`] or from saved snapshot data.

use crate::CgError;
use dem2d_engine::{Partner, Vec2, World};

/// The second body of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CgPartner {
    /// Another disc, by index into the input arrays. Its branch vector runs centre to centre.
    Disc(usize),
    /// A wall or any other external body; the force on the disc acts at this point (m), and
    /// the branch runs from the disc centre to it. dem2d uses the point of the wall closest to
    /// the disc centre (the wall's surface at the contact).
    Boundary(Vec2),
    /// Disc j (index into the input arrays) seen at its image x_j + shift (shift in m): a
    /// contact across a periodic side, the branch vector running to the image. On a
    /// [`crate::PeriodicCell`] the shift must be one of the cell's image displacements.
    Image(usize, Vec2),
}

/// One contact, listed once (not once per body).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgContact {
    /// Index of disc i.
    pub i: usize,
    /// The other body.
    pub partner: CgPartner,
    /// Force on disc i from the partner (N); the partner receives −force.
    pub force: Vec2,
}

/// Borrowed disc arrays and contacts of one instant. All slices of disc data have one entry
/// per disc.
#[derive(Debug, Clone, Copy)]
pub struct CgInput<'a> {
    /// Time of the sample (s); only carried to the output.
    pub time: f64,
    /// Centre positions (m).
    pub positions: &'a [Vec2],
    /// Velocities (m/s).
    pub velocities: &'a [Vec2],
    /// Masses (kg).
    pub masses: &'a [f64],
    /// Radii (m); used for the area fraction πR².
    pub radii: &'a [f64],
    /// Contacts; each pair or disc–wall contact once.
    pub contacts: &'a [CgContact],
}

impl CgInput<'_> {
    /// Number of discs.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no discs.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Checks that the arrays agree in length, values are finite and contact indices exist.
    pub fn validate(&self) -> Result<(), CgError> {
        let n = self.positions.len();
        for (name, len) in [
            ("velocities", self.velocities.len()),
            ("masses", self.masses.len()),
            ("radii", self.radii.len()),
        ] {
            if len != n {
                return Err(CgError::Input(format!(
                    "{name} has {len} entries but positions has {n}"
                )));
            }
        }
        if let Some(i) = (0..n).find(|&i| {
            !(self.positions[i].is_finite()
                && self.velocities[i].is_finite()
                && self.masses[i].is_finite()
                && self.masses[i] >= 0.0
                && self.radii[i].is_finite()
                && self.radii[i] >= 0.0)
        }) {
            return Err(CgError::Input(format!(
                "disc {i}: position, velocity, mass and radius must be finite (mass, radius ≥ 0)"
            )));
        }
        for (k, c) in self.contacts.iter().enumerate() {
            let ok = c.i < n
                && c.force.is_finite()
                && match c.partner {
                    CgPartner::Disc(j) => j < n && j != c.i,
                    CgPartner::Image(j, shift) => j < n && shift.is_finite(),
                    CgPartner::Boundary(p) => p.is_finite(),
                };
            if !ok {
                return Err(CgError::Input(format!(
                    "contact {k}: disc index out of range ({n} discs), self-contact or non-finite value"
                )));
            }
        }
        Ok(())
    }
}

/// Owned disc arrays and contacts of one instant: what a saved snapshot must provide.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Time (s).
    pub time: f64,
    /// Centre positions (m).
    pub positions: Vec<Vec2>,
    /// Velocities (m/s).
    pub velocities: Vec<Vec2>,
    /// Masses (kg).
    pub masses: Vec<f64>,
    /// Radii (m).
    pub radii: Vec<f64>,
    /// Contacts, each once.
    pub contacts: Vec<CgContact>,
}

impl Snapshot {
    /// Borrows the arrays.
    pub fn input(&self) -> CgInput<'_> {
        CgInput {
            time: self.time,
            positions: &self.positions,
            velocities: &self.velocities,
            masses: &self.masses,
            radii: &self.radii,
            contacts: &self.contacts,
        }
    }

    /// Copies the state of `world`: positions x^{N+1}, the half-step velocities v^{N+½}, and
    /// the contacts touching at x^{N+1} with the force of the last step
    /// ([`World::for_each_contact`]). See [`contacts_of_world`].
    pub fn from_world(world: &World) -> Self {
        let p = world.particles();
        Self {
            time: world.time(),
            positions: p.position.clone(),
            velocities: p.velocity.clone(),
            masses: p.mass.clone(),
            radii: p.radius.clone(),
            contacts: contacts_of_world(world),
        }
    }
}

/// The contacts of `world` as [`CgContact`]s. A disc–wall contact acts at the wall's point
/// closest to the disc centre, `point − overlap·normal` of the [`dem2d_engine::ContactView`];
/// a contact across a periodic side is a [`CgPartner::Image`] with the engine's image shift.
pub fn contacts_of_world(world: &World) -> Vec<CgContact> {
    let mut out = Vec::new();
    world.for_each_contact(|c| {
        let partner = match c.b {
            Partner::Disc(j) if c.shift != Vec2::ZERO => CgPartner::Image(j, c.shift),
            Partner::Disc(j) => CgPartner::Disc(j),
            Partner::Wall(_) => CgPartner::Boundary(c.point - c.normal * c.overlap),
        };
        out.push(CgContact {
            i: c.a,
            partner,
            force: c.force,
        });
    });
    out
}
