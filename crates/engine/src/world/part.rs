//! Hooks for a driver that steps one part of a larger world: a rank of a domain decomposition
//! (the `dem2d-mpi` crate) holds the discs it owns plus ghost copies of their neighbours, in
//! the same relative order as the serial run's arrays, and steps them with the ordinary
//! [`World::step`]. The sweep then sums the forces on every owned disc in exactly the serial
//! order (see `crate::sweep`), so the owned discs end each step with the serial run's bits.
//!
//! What the driver needs beyond the ordinary accessors: to know before a step whether it
//! rebuilds the lists (the ghosts and owners change only then), to hand the world a new disc
//! set with its lists and history, to overwrite the ghosts' kinematics after a step, and to
//! set the skin test's displacement to the maximum over every rank. None of it runs in a
//! serial run.

use super::World;
use crate::broad_phase::BroadPhase;
use crate::contact::store::{PairList, WallContactList};
use crate::error::EngineError;
use crate::math::Vec2;
use crate::particles::{DiscKind, Particles};

/// Above this many discs a world reorders its discs by cell and numbers held discs last
/// (`World::step`, broad phase): a distributed driver, which renumbers the discs itself,
/// applies the same threshold to the whole world's count.
pub const CHUNK_DISCS: usize = crate::sweep::DISC_CHUNK;

/// The kinematic arrays of the discs, writable without invalidating the neighbour lists.
pub struct Kinematics<'a> {
    /// Centre positions (m).
    pub position: &'a mut [Vec2],
    /// Velocities at the half step (m/s).
    pub velocity: &'a mut [Vec2],
    /// Angles (rad).
    pub theta: &'a mut [f64],
    /// Angular velocities at the half step (rad/s).
    pub omega: &'a mut [f64],
}

impl World {
    /// Makes this world one part of a distributed world, before its first step: the skin is
    /// pinned to its present value (the default, 0.2 R_max, of the discs it holds now, which
    /// must be all of them) so that a part holding fewer discs keeps the whole world's skin,
    /// and the engine's own reordering by cell is turned off (the driver renumbers the discs
    /// of every part in the serial order). Returns the skin (m).
    pub fn make_part(&mut self) -> f64 {
        let skin = self.skin();
        if let BroadPhase::VerletCells { skin: s } = &mut self.params.broad_phase {
            *s = Some(skin);
        }
        self.params.reorder_interval = 0;
        skin
    }

    /// The skin (m) the next neighbour-list build uses.
    pub fn current_skin(&self) -> f64 {
        self.skin()
    }

    /// Whether the next step rebuilds the neighbour lists. Moves the walls (and driven discs)
    /// to the start of the step first, as the step itself does (which is idempotent).
    pub fn rebuild_due(&mut self) -> bool {
        let (t, dt) = (self.time(), self.params.dt);
        self.walls.move_to(t, dt);
        self.update_wall_ends();
        if self.driven > 0 {
            self.place_driven(t);
        }
        self.lists_stale()
    }

    /// The disc positions of the last neighbour-list build (m), in disc order.
    pub fn build_positions(&self) -> &[Vec2] {
        &self.x_build
    }

    /// The largest squared displacement since the last build (m²), as the last step found it
    /// over every disc this world holds.
    pub fn max_displacement2(&self) -> f64 {
        self.max_disp2
    }

    /// Sets the largest squared displacement since the last build (m²) that the skin test of
    /// the next step compares with (skin/2)²: a distributed driver sets the maximum over the
    /// discs every rank owns, so that every rank rebuilds at the serial run's steps.
    pub fn set_max_displacement2(&mut self, d2: f64) {
        self.max_disp2 = d2;
    }

    /// The positions, velocities, angles and spins, to overwrite the state of ghost discs
    /// between steps. The neighbour lists are kept: the caller answers for the skin test
    /// ([`World::set_max_displacement2`]).
    pub fn kinematics_mut(&mut self) -> Kinematics<'_> {
        let p = &mut self.particles;
        Kinematics {
            position: &mut p.position,
            velocity: &mut p.velocity,
            theta: &mut p.theta,
            omega: &mut p.omega,
        }
    }

    /// Replaces the discs with `particles`, their candidate lists and history with `pairs`
    /// and `wall_contacts` (rows in the new disc order, partners by new index) and the
    /// positions of the last build with `x_build`. With `rebuild` the next step rebuilds the
    /// lists, carrying the history over (the lists need hold only the candidates with
    /// history); without, the lists must be complete (a part cut from a world between
    /// builds). Fails, changing nothing, if the arrays do not fit together.
    pub fn replace_discs(
        &mut self,
        particles: Particles,
        mut pairs: PairList,
        mut wall_contacts: WallContactList,
        x_build: Vec<Vec2>,
        rebuild: bool,
    ) -> Result<(), EngineError> {
        let n = particles.len();
        let bad = |what: &str| EngineError::InvalidInput(format!("replace_discs: {what}"));
        if x_build.len() != n || particles.position.len() != n || particles.kind.len() != n {
            return Err(bad("disc arrays of different lengths"));
        }
        if pairs.first.len() != n + 1 || pairs.j.iter().any(|&j| j as usize >= n) {
            return Err(bad("pair rows do not match the discs"));
        }
        if wall_contacts.first.len() != n + 1
            || wall_contacts
                .wall
                .iter()
                .any(|&w| w as usize >= self.walls.len())
        {
            return Err(bad("wall contact rows do not match the discs or walls"));
        }
        (pairs.incremental, pairs.general) = (self.pairs.incremental, self.pairs.general);
        wall_contacts.incremental = self.wall_contacts.incremental;
        wall_contacts.general = self.wall_contacts.general;
        self.held = particles.held();
        self.driven = (particles.kind.iter())
            .filter(|k| matches!(k, DiscKind::Driven { .. }))
            .count();
        self.r_min = particles.min_radius();
        self.particles = particles;
        self.pairs = pairs;
        self.wall_contacts = wall_contacts;
        self.x_build = x_build;
        self.build_box = None;
        self.plan_key = None;
        self.needs_rebuild |= rebuild;
        // What a rebuild after a change of the disc set would find (see `update_broad_phase`).
        self.uniform = self.uniform_coeffs();
        self.alike = self.all_alike();
        self.held_alike = self.held_alike();
        self.pair_class = self.general_class();
        if self.materials.is_general() {
            self.reach = self.materials.reach(self.particles.max_radius());
        }
        Ok(())
    }
}
