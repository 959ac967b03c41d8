//! Run-wide parameters of the engine.

use crate::boundary::Periodicity;
use crate::broad_phase::BroadPhase;
use crate::contact::NormalForceMode;
use crate::math::{Aabb, Vec2};
use crate::particles::MassModel;

/// Parameters that hold for the whole run. All SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Time step Δt (s); must not exceed Δt_critical (P35).
    pub dt: f64,
    /// Gravitational acceleration g (m/s²); the paper uses (0, −9.8).
    pub gravity: Vec2,
    /// Global damping coefficient α (1/s), C = αm, C* = αI (P26, P27, P32).
    pub global_damping: f64,
    /// Normal-force mode of the contact law.
    pub normal_force: NormalForceMode,
    /// Clamp the total normal contact force at ≥ 0 (no tension).
    pub no_tension: bool,
    /// How disc mass and inertia follow from radius and density.
    pub mass_model: MassModel,
    /// Broad-phase method.
    pub broad_phase: BroadPhase,
    /// Worker threads (1: serial; 0: all cores). Results do not depend on it.
    pub threads: usize,
    /// Seed of the run's random generators (sources).
    pub seed: u64,
    /// A run stops when an overlap exceeds this fraction of the smaller radius.
    pub max_overlap_ratio: f64,
    /// A run stops when a disc centre leaves this box (m); `None`: no check. Along a periodic
    /// axis it is the periodic cell instead.
    pub domain: Option<Aabb>,
    /// Periodic axes of the domain and the Lees–Edwards shear rate ([`crate::boundary`]).
    pub periodic: Periodicity,
    /// Discs are reordered along the cells every this many neighbour-list builds (0: never),
    /// for memory locality. Changes the order of the arrays, never the physics.
    pub reorder_interval: u32,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            dt: 1e-5,
            gravity: Vec2::new(0.0, -9.81),
            global_damping: 0.0,
            normal_force: NormalForceMode::Overlap,
            no_tension: true,
            mass_model: MassModel::Disc { thickness: 0.01 },
            broad_phase: BroadPhase::default(),
            threads: 1,
            seed: 0,
            max_overlap_ratio: 0.5,
            domain: None,
            periodic: Periodicity::default(),
            reorder_interval: 20,
        }
    }
}

impl Params {
    /// Checks that every value is in range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(format!("dt = {} s must be a finite number > 0", self.dt));
        }
        if !self.gravity.is_finite() {
            return Err("gravity must be finite".into());
        }
        if !(self.global_damping.is_finite() && self.global_damping >= 0.0) {
            return Err(format!(
                "global_damping α = {} 1/s must be ≥ 0",
                self.global_damping
            ));
        }
        if self.global_damping * self.dt >= 2.0 {
            return Err(format!(
                "global_damping α = {} 1/s with Δt = {} s: αΔt must be < 2 for (P33)",
                self.global_damping, self.dt
            ));
        }
        if let MassModel::Disc { thickness } = self.mass_model {
            if !(thickness.is_finite() && thickness > 0.0) {
                return Err(format!("disc thickness {thickness} m must be > 0"));
            }
        }
        if let BroadPhase::VerletCells { skin: Some(s) } = self.broad_phase {
            if !(s.is_finite() && s >= 0.0) {
                return Err(format!("skin {s} m must be ≥ 0"));
            }
        }
        if self.threads > 1024 {
            return Err(format!(
                "threads = {} must be at most 1024 (0: all cores)",
                self.threads
            ));
        }
        if self.max_overlap_ratio.is_nan() || self.max_overlap_ratio <= 0.0 {
            return Err(format!(
                "max_overlap_ratio {} must be > 0",
                self.max_overlap_ratio
            ));
        }
        self.periodic.validate(self.domain.as_ref())?;
        Ok(())
    }
}
