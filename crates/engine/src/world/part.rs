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
use crate::contact::image_pairs::ImagePairs;
use crate::contact::store::{PairList, WallContactList};
use crate::error::EngineError;
use crate::math::Vec2;
use crate::particles::{DiscKind, Particles};
use crate::sources::source_attempt;
use crate::walls::WallMotion;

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
        self.part_edits = true;
        skin
    }

    /// Pins the skin (m) of the next builds: a distributed driver sets the whole world's
    /// default skin, 0.2 R_max over every rank's discs, when sources or sinks change R_max.
    pub fn pin_skin(&mut self, skin: f64) {
        if let BroadPhase::VerletCells { skin: s } = &mut self.params.broad_phase {
            *s = Some(skin);
        }
    }

    /// On a part ([`World::make_part`], whose steps insert nothing), the sources' insertions
    /// at the end of the step just taken, drawn from the same generators as in a serial run.
    /// For each disc owed, all of its placement attempts are drawn at once and marked 1.0
    /// where the spot is taken (by a disc of this part, a disc inserted by another part in
    /// this call, or a wall) or cannot fit, 0.0 where free; `agree` must replace the marks by
    /// their maximum over every part (a collective call), so that every part takes the first
    /// attempt that is free in the whole world, as the serial run does, and leaves the
    /// generator where the serial run leaves it. `keep(x)` says whether this part keeps the
    /// disc placed at `x` (appended to its discs); every part counts it and gives it the next
    /// id. Returns the number of discs inserted (over every part), in the order of the serial
    /// run's indices.
    pub fn insert_from_sources(
        &mut self,
        mut agree: impl FnMut(&mut [f64]),
        mut keep: impl FnMut(Vec2) -> bool,
    ) -> Result<usize, EngineError> {
        let mut elsewhere: Vec<(Vec2, f64)> = Vec::new();
        let mut inserted = 0;
        for k in 0..self.sources.len() {
            let owes = self.source_owes(k);
            while owes && self.source_due(k) {
                let (s, st) = (&self.sources[k], &self.source_state[k]);
                let mut rng = st.rng.clone();
                let attempts = s.attempts.max(1) as usize;
                let mut tries = Vec::with_capacity(attempts);
                let mut taken = vec![1.0; attempts];
                for mark in taken.iter_mut() {
                    let c = source_attempt(s, &mut rng);
                    if let Some((c, r)) = c {
                        let clear = elsewhere
                            .iter()
                            .all(|&(x, rx)| (x - c).length_squared() >= (r + rx) * (r + rx));
                        if clear && self.spot_free(c, r) {
                            *mark = 0.0;
                        }
                    }
                    tries.push((c, rng.clone()));
                }
                agree(&mut taken);
                let Some(a) = taken.iter().position(|&m| m == 0.0) else {
                    let st = &mut self.source_state[k];
                    st.rng = rng;
                    st.failed_attempts += 1;
                    break;
                };
                let (c, r) = tries[a].0.ok_or_else(|| {
                    EngineError::InvalidInput(
                        "insert_from_sources: the parts disagree on a placement".into(),
                    )
                })?;
                self.source_state[k].rng = tries.swap_remove(a).1;
                let kept = keep(c);
                if !kept {
                    elsewhere.push((c, r));
                }
                self.insert_source_disc(k, c, r, kept)?;
                inserted += 1;
            }
        }
        Ok(inserted)
    }

    /// On a part, what the sinks removed at the end of the step just taken: keeps the discs
    /// with `keep[i]` (their contacts renumbered with their history) and adds `removed`, the
    /// (sink index, mass (kg)) of every disc removed over every part in the serial order, to
    /// the sinks' counts. The next step rebuilds the lists. Fails, changing nothing, on a
    /// `keep` of the wrong length or a sink index out of range.
    pub fn remove_discs_counted(
        &mut self,
        keep: &[bool],
        removed: &[(usize, f64)],
    ) -> Result<(), EngineError> {
        if keep.len() != self.particles.len() || removed.iter().any(|r| r.0 >= self.sinks.len()) {
            return Err(EngineError::InvalidInput(
                "remove_discs_counted: keep does not match the discs or a sink is out of range"
                    .into(),
            ));
        }
        for &(k, m) in removed {
            self.sinks[k].removed += 1;
            self.sinks[k].mass_removed += m;
        }
        self.retain_discs(keep);
        Ok(())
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

    /// On a part, per disc, what each driven disc added to the skin test's displacement (m²)
    /// when the last step placed it: the larger of its squared displacement after the sweep
    /// (from [`World::displacement_origins`]) and at the place its wall carried it to (from
    /// its build position) — its share of the serial run's largest displacement, which no
    /// position shows once it is placed. Empty before the first placement and after a new
    /// disc set; other discs' entries are meaningless.
    pub fn driven_displacement2(&self) -> &[f64] {
        &self.driven_d2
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
        self.driven_d2.clear();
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

    /// Renumbers the discs as the serial reordering by cell does: new disc k is old disc
    /// `order[k]` (a permutation), every candidate and its history kept (a pair whose order
    /// flips has its history seen from the other disc, as in a serial run), the positions of
    /// the last build permuted alike. Fails, changing nothing, if `order` is not a
    /// permutation of the discs.
    pub fn renumber_discs(&mut self, order: &[u32]) -> Result<(), EngineError> {
        let n = self.particles.len();
        let mut seen = vec![false; n];
        let permutation = order.len() == n
            && order
                .iter()
                .all(|&o| (o as usize) < n && !std::mem::replace(&mut seen[o as usize], true));
        if !permutation {
            return Err(EngineError::InvalidInput(
                "renumber_discs: the order is not a permutation of the discs".into(),
            ));
        }
        if self.x_build.len() == n {
            self.x_build = order.iter().map(|&o| self.x_build[o as usize]).collect();
        }
        self.apply_order(order);
        Ok(())
    }

    /// Replaces the pairs across a periodic seam with `images` (discs by index in the present
    /// disc order, i < j, sorted by (i, j); normal springs only in incremental mode, history
    /// slots only on the general path, as the ordinary lists keep them): after
    /// [`World::replace_discs`] on a periodic cell, whose next build carries their history
    /// over by the pair of discs as the serial build does. Fails, changing nothing, if they do
    /// not fit the discs.
    pub fn set_image_pairs(&mut self, images: ImagePairs) -> Result<(), EngineError> {
        let (n, m) = (self.particles.len(), images.len());
        let sorted =
            (1..m).all(|k| (images.i[k - 1], images.j[k - 1]) < (images.i[k], images.j[k]));
        let fits = images.j.len() == m
            && images.image.len() == m
            && images.state.len() == m
            && images.f_n.len() == if self.pairs.incremental { m } else { 0 }
            && images.model.len() == if self.pairs.general { m } else { 0 }
            && (images.i.iter().zip(&images.j)).all(|(&i, &j)| i < j && (j as usize) < n)
            && (self.boundary.is_some() || m == 0);
        if !(fits && sorted) {
            return Err(EngineError::InvalidInput(
                "set_image_pairs: the image pairs do not fit the discs or the cell".into(),
            ));
        }
        self.images = images;
        Ok(())
    }

    /// The positions the skin test measures displacements from (m), in disc order: those of
    /// the last build, in a Lees–Edwards cell carried along the affine flow to the present
    /// step (as the last step computed them; the build positions before any step).
    pub fn displacement_origins(&self) -> &[Vec2] {
        let sheared = self.boundary.is_some_and(|b| b.sheared());
        if sheared && self.x_affine.len() == self.x_build.len() {
            &self.x_affine
        } else {
            &self.x_build
        }
    }

    /// Sets the reach of a candidate pair at the last build, 2 R_max + skin (+ the adhesive
    /// reach), from the whole world's largest radius `r_max` (m): the skin test of a
    /// Lees–Edwards cell bounds the drift of two discs within reach by it, so a part holding
    /// smaller discs than the whole world must test with the whole world's value. Call it
    /// after every step that built the lists.
    pub fn pin_build_reach(&mut self, r_max: f64) {
        self.build_reach = 2.0 * r_max + (self.build_skin + self.reach);
    }

    /// On a part whose world has servo walls, moves them at the end of the step just taken
    /// (which left them where they were: [`World::make_part`]) from `force[k]`, the force (N)
    /// on wall `k` summed over every part in the serial order, and `carried[k]`, the force (N)
    /// the discs exert on the discs wall `k` drives, summed likewise (empty: no driven discs);
    /// the entries of other walls are ignored. Then puts the driven discs where their walls
    /// carry them at the end of the step, as the serial step does after its servos. Fails,
    /// moving nothing, if `force` has not one entry per wall or `carried` is neither empty nor
    /// one per wall.
    pub fn servo_step_with(&mut self, force: &[Vec2], carried: &[Vec2]) -> Result<(), EngineError> {
        let nw = self.walls.len();
        if force.len() != nw || !(carried.is_empty() || carried.len() == nw) {
            return Err(EngineError::InvalidInput(
                "servo_step_with: one force (and none or one carried force) per wall is needed"
                    .into(),
            ));
        }
        for (k, w) in self.walls.walls.iter().enumerate() {
            if matches!(w.motion, WallMotion::Servo(_)) {
                self.walls.force[k] = force[k];
            }
        }
        let dt = self.params.dt;
        self.walls.servo_step(dt, carried);
        if self.driven > 0 {
            // At t + Δt with t the time of the step's start, as the step computes it (which
            // need not be the bits of the time after it, (N + 1) Δt).
            let t = self.step.saturating_sub(1) as f64 * dt;
            self.place_driven(t + dt);
        }
        Ok(())
    }

    /// Whether the disc set changed since the last neighbour-list build (set-up, sources,
    /// sinks, a restore, a new disc set from [`World::replace_discs`] with `rebuild`): then the
    /// next build of a serial world of more than [`CHUNK_DISCS`] discs numbers its held discs
    /// after the free ones.
    pub fn disc_set_changed(&self) -> bool {
        self.needs_rebuild
    }

    /// On a part, numbers the held discs after the free ones now (order kept within each,
    /// every contact's history and the build positions kept), as a serial build does when the
    /// disc set has changed: a distributed driver calls it at such a build of a whole world
    /// of more than [`CHUNK_DISCS`] discs, whatever the part's own count. Returns the order
    /// applied (new disc k is old disc `order[k]`), or `None` if the held discs were last
    /// already.
    pub fn number_held_last_now(&mut self) -> Option<Vec<u32>> {
        self.held = self.particles.held();
        if self.held == 0 || self.held_numbered_last() {
            return None;
        }
        let order = self.held_last((0..self.particles.len() as u32).collect());
        if self.x_build.len() == order.len() {
            self.x_build = order.iter().map(|&o| self.x_build[o as usize]).collect();
        }
        self.apply_order(&order);
        self.build_box = None;
        self.plan_key = None;
        Some(order)
    }
}
