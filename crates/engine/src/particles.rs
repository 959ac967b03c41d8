//! Disc state as a structure of arrays (spec §1, §4).
//!
//! Velocities and angular velocities live at half steps (leapfrog, P18–P20): after step N the
//! arrays hold x^{N+1}, θ^{N+1}, v^{N+½}, ω^{N+½}. Every array has one entry per disc, in the
//! same order; the order may change when discs are removed or reordered for locality, the `id`
//! never does.

use crate::math::Vec2;

/// How a disc's mass and moment of inertia follow from its radius and density (spec §1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MassModel {
    /// A disc of the given thickness t (m): m = ρπR²t, I = ½mR². The default.
    Disc {
        /// Thickness t (m).
        thickness: f64,
    },
    /// A sphere: m = 4/3 πR³ρ, I = 2/5 mR² (what LAMMPS uses for finite-size particles).
    Sphere,
    /// Sphere mass m = 4/3 πR³ρ with disc inertia I = ½mR² (LAMMPS `fix nve/sphere disc`).
    SphereMassDiscInertia,
}

impl MassModel {
    /// Mass (kg) and moment of inertia (kg·m²) of a disc of radius `r` (m), density `rho` (kg/m³).
    pub fn mass_inertia(&self, r: f64, rho: f64) -> (f64, f64) {
        use std::f64::consts::PI;
        match *self {
            MassModel::Disc { thickness } => {
                let m = rho * PI * r * r * thickness;
                (m, 0.5 * m * r * r)
            }
            MassModel::Sphere => {
                let m = 4.0 / 3.0 * PI * r * r * r * rho;
                (m, 0.4 * m * r * r)
            }
            MassModel::SphereMassDiscInertia => {
                let m = 4.0 / 3.0 * PI * r * r * r * rho;
                (m, 0.5 * m * r * r)
            }
        }
    }
}

/// What is needed to add one disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscInit {
    /// Centre position (m).
    pub position: Vec2,
    /// Velocity (m/s), taken as v^{−½}.
    pub velocity: Vec2,
    /// Angular velocity, counter-clockwise positive (rad/s).
    pub omega: f64,
    /// Radius (m), > 0.
    pub radius: f64,
    /// Index into the material table.
    pub material: usize,
}

impl DiscInit {
    /// A disc at rest.
    pub fn at_rest(position: Vec2, radius: f64, material: usize) -> Self {
        Self {
            position,
            velocity: Vec2::ZERO,
            omega: 0.0,
            radius,
            material,
        }
    }
}

/// How a disc moves: free under its forces (the default), fixed in place, or carried rigidly by
/// a wall's motion. Fixed and driven ("held") discs are bodies of infinite mass for the contact
/// law and the integrator: their inverse mass and inertia are 0, and contacts between two held
/// discs, or between a held disc and a wall, are never computed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DiscKind {
    /// Moves under its forces.
    #[default]
    Free,
    /// Never moves: position, angle, velocity and spin stay as they were given (velocity and
    /// spin 0).
    Fixed,
    /// Translates and rotates rigidly with wall `wall`: at time t its centre is where the wall's
    /// motion takes the point `anchor` (m, the centre at t = 0 in the wall's initial frame), its
    /// angle `theta0` (rad) plus the wall's rotation since t = 0, its velocity the wall's at that
    /// point (v + ω × r, m/s) and its spin the wall's ω (rad/s).
    Driven {
        /// Index of the wall.
        wall: u16,
        /// Centre at t = 0 (m), carried by the wall's motion.
        anchor: Vec2,
        /// Angle at t = 0 (rad).
        theta0: f64,
    },
}

impl DiscKind {
    /// Whether the disc is fixed or driven (does not move under its forces).
    pub fn is_held(&self) -> bool {
        !matches!(self, DiscKind::Free)
    }
}

/// The discs, one entry per disc in each array.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Stable identifier, unique over the run.
    pub id: Vec<u32>,
    /// Centre position x (m).
    pub position: Vec<Vec2>,
    /// Velocity v at the half step (m/s).
    pub velocity: Vec<Vec2>,
    /// Angle θ, counter-clockwise (rad).
    pub theta: Vec<f64>,
    /// Angular velocity ω at the half step (rad/s).
    pub omega: Vec<f64>,
    /// Radius R (m).
    pub radius: Vec<f64>,
    /// Mass m (kg).
    pub mass: Vec<f64>,
    /// 1/m (1/kg).
    pub inv_mass: Vec<f64>,
    /// 1/I (1/(kg·m²)).
    pub inv_inertia: Vec<f64>,
    /// Material index.
    pub material: Vec<u16>,
    /// Free, fixed or driven by a wall; a held disc has `inv_mass` and `inv_inertia` 0.
    pub kind: Vec<DiscKind>,
}

impl Particles {
    /// Number of discs.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether there are no discs.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Reserves room for `additional` more discs in every array (exactly, no doubling).
    pub fn reserve_exact(&mut self, additional: usize) {
        self.id.reserve_exact(additional);
        self.position.reserve_exact(additional);
        self.velocity.reserve_exact(additional);
        self.theta.reserve_exact(additional);
        self.omega.reserve_exact(additional);
        self.radius.reserve_exact(additional);
        self.mass.reserve_exact(additional);
        self.inv_mass.reserve_exact(additional);
        self.inv_inertia.reserve_exact(additional);
        self.material.reserve_exact(additional);
        self.kind.reserve_exact(additional);
    }

    /// Appends a disc with precomputed mass and inertia; a held `kind` (fixed or driven) gets
    /// zero inverse mass and inertia, and starts at rest.
    pub(crate) fn push(&mut self, id: u32, d: &DiscInit, mass: f64, inertia: f64, kind: DiscKind) {
        let held = kind.is_held();
        self.id.push(id);
        self.position.push(d.position);
        self.velocity
            .push(if held { Vec2::ZERO } else { d.velocity });
        self.theta.push(0.0);
        self.omega.push(if held { 0.0 } else { d.omega });
        self.radius.push(d.radius);
        self.mass.push(mass);
        self.inv_mass.push(if held { 0.0 } else { 1.0 / mass });
        self.inv_inertia
            .push(if held { 0.0 } else { 1.0 / inertia });
        self.material.push(d.material as u16);
        self.kind.push(kind);
    }

    /// Keeps the discs with `keep[i]`, preserving order.
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        fn retain_vec<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            for i in 0..v.len() {
                if keep[i] {
                    v[k] = v[i];
                    k += 1;
                }
            }
            v.truncate(k);
        }
        retain_vec(&mut self.id, keep);
        retain_vec(&mut self.position, keep);
        retain_vec(&mut self.velocity, keep);
        retain_vec(&mut self.theta, keep);
        retain_vec(&mut self.omega, keep);
        retain_vec(&mut self.radius, keep);
        retain_vec(&mut self.mass, keep);
        retain_vec(&mut self.inv_mass, keep);
        retain_vec(&mut self.inv_inertia, keep);
        retain_vec(&mut self.material, keep);
        retain_vec(&mut self.kind, keep);
    }

    /// Reorders every array so that new index `k` holds old disc `order[k]`.
    pub(crate) fn permute(&mut self, order: &[u32]) {
        fn permute_vec<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let out: Vec<T> = order.iter().map(|&o| v[o as usize]).collect();
            *v = out;
        }
        permute_vec(&mut self.id, order);
        permute_vec(&mut self.position, order);
        permute_vec(&mut self.velocity, order);
        permute_vec(&mut self.theta, order);
        permute_vec(&mut self.omega, order);
        permute_vec(&mut self.radius, order);
        permute_vec(&mut self.mass, order);
        permute_vec(&mut self.inv_mass, order);
        permute_vec(&mut self.inv_inertia, order);
        permute_vec(&mut self.material, order);
        permute_vec(&mut self.kind, order);
    }

    /// Largest radius (m), 0 when empty.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius (m), +∞ when empty.
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Smallest mass of a free disc (kg), +∞ when there is none: a held disc is a body of
    /// infinite mass, so its contacts oscillate with the free disc's mass (as at a wall).
    pub fn min_mass(&self) -> f64 {
        (self.mass.iter().zip(&self.inv_mass))
            .filter(|(_, &inv)| inv != 0.0)
            .map(|(&m, _)| m)
            .fold(f64::INFINITY, f64::min)
    }

    /// Number of held (fixed or driven) discs.
    pub fn held(&self) -> usize {
        self.kind.iter().filter(|k| k.is_held()).count()
    }

    /// Index of the disc with identifier `id`, by linear search.
    pub fn index_of_id(&self, id: u32) -> Option<usize> {
        self.id.iter().position(|&x| x == id)
    }
}
