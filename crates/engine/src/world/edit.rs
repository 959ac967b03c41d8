//! Changes to a world between steps, for scripts that drive a run (the Python module): set
//! velocities and spins, add and remove discs, and external per-disc forces and torques.
//!
//! Each does no more than it must: velocities and spins change nothing the neighbour lists
//! depend on (the lists hold the candidates within the skin of the positions at the last
//! build, and the skin check measures displacement), so setting them forces no rebuild; adding
//! or removing discs does, as sources and sinks do. A refused change changes nothing.
//!
//! External forces are kept by disc id (so that they follow a disc when the discs are
//! reordered, or others inserted or removed) and act in every step until changed or
//! cleared: the sweep starts each disc's force sum from its accumulator, so they are loaded
//! into it before the sweep ([`External::preload`]), and a world without them runs exactly as
//! before. They are not part of checkpoints.

use super::World;
use crate::contact::geometry::closest_point_on_segment;
use crate::error::EngineError;
use crate::math::Vec2;
use crate::particles::{DiscInit, Particles};
use crate::sweep::Acc;
use std::collections::HashMap;

/// External forces and torques by disc id.
#[derive(Debug, Clone, Default)]
pub(crate) struct External {
    /// Force (N) on the disc with id k, for k < len (zero beyond).
    force: Vec<Vec2>,
    /// Torque (N m) on the disc with id k.
    torque: Vec<f64>,
}

impl External {
    /// Whether any force or torque is set.
    pub(crate) fn is_active(&self) -> bool {
        !self.force.is_empty()
    }

    /// Adds each disc's force, and its torque over its radius (the accumulator's tangential
    /// sum is multiplied by R in the sweep), to its accumulator `acc[i]` (zero between steps).
    pub(crate) fn preload(&self, p: &Particles, acc: &mut [Acc]) {
        for (i, a) in acc.iter_mut().enumerate() {
            let id = p.id[i] as usize;
            if id < self.force.len() {
                a.f += self.force[id];
                a.t += self.torque[id] / p.radius[i];
            }
        }
    }
}

fn invalid(m: String) -> EngineError {
    EngineError::InvalidInput(m)
}

impl World {
    /// Sets every disc's velocity (m/s), in disc order ([`World::particles`]). No neighbour
    /// rebuild. Refused (nothing changed) if the length is not the disc count or a value is
    /// not finite.
    pub fn set_velocities(&mut self, v: &[Vec2]) -> Result<(), EngineError> {
        let n = self.particles.len();
        if v.len() != n {
            return Err(invalid(format!(
                "{} velocities given for {n} discs",
                v.len()
            )));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "velocity of disc {i} (id {}) is not finite: {:?}",
                self.particles.id[i], v[i]
            )));
        }
        self.particles.velocity.copy_from_slice(v);
        Ok(())
    }

    /// Sets every disc's spin ω (rad/s), in disc order. No neighbour rebuild. Refused as
    /// [`World::set_velocities`] is.
    pub fn set_spins(&mut self, omega: &[f64]) -> Result<(), EngineError> {
        let n = self.particles.len();
        if omega.len() != n {
            return Err(invalid(format!(
                "{} spins given for {n} discs",
                omega.len()
            )));
        }
        if let Some(i) = omega.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "spin of disc {i} (id {}) is not finite: {}",
                self.particles.id[i], omega[i]
            )));
        }
        self.particles.omega.copy_from_slice(omega);
        Ok(())
    }

    /// Adds discs; returns their ids. Refused, with nothing added, if one is invalid (radius,
    /// finite values, material) or overlaps an existing disc, another new one or a wall by
    /// more than `tolerance` × the smaller radius (the overlap r_a + r_b − distance).
    /// The next step rebuilds the neighbour lists.
    pub fn add_discs(
        &mut self,
        discs: &[DiscInit],
        tolerance: f64,
    ) -> Result<Vec<u32>, EngineError> {
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(invalid(format!(
                "overlap tolerance {tolerance} must be finite and ≥ 0"
            )));
        }
        for (k, d) in discs.iter().enumerate() {
            if !(d.radius.is_finite() && d.radius > 0.0) {
                return Err(invalid(format!(
                    "new disc {k}: radius {} m must be > 0",
                    d.radius
                )));
            }
            if !(d.position.is_finite() && d.velocity.is_finite() && d.omega.is_finite()) {
                return Err(invalid(format!(
                    "new disc {k}: position, velocity and spin must be finite"
                )));
            }
            self.check_material(d.material, &format!("new disc {k}"))?;
        }
        if (self.next_id as u64) + discs.len() as u64 > u32::MAX as u64 + 1 {
            return Err(invalid("more than 2^32 discs inserted over the run".into()));
        }
        self.check_new_overlaps(discs, tolerance)?;
        self.reserve_discs(discs.len());
        discs.iter().map(|&d| self.add_disc(d)).collect()
    }

    /// The overlap test of [`World::add_discs`]: the new discs hashed in square cells of the
    /// largest diameter, each existing disc and each new one looked up in the 3 × 3 cells
    /// around it (O(N + k)); each wall against each new disc.
    fn check_new_overlaps(&self, discs: &[DiscInit], tolerance: f64) -> Result<(), EngineError> {
        if discs.is_empty() {
            return Ok(());
        }
        let p = &self.particles;
        if let Some(b) = &self.boundary {
            // On a periodic cell by the nearest image, all pairs (scripts add few discs).
            let s = self.image_offset();
            let all =
                (0..p.len()).map(|i| (p.position[i], p.radius[i], format!("disc id {}", p.id[i])));
            let mut earlier: Vec<(Vec2, f64, String)> = all.collect();
            for (k, d) in discs.iter().enumerate() {
                for (x, r, what) in &earlier {
                    let overlap = r + d.radius - b.nearest(d.position, *x, s).length();
                    if overlap > tolerance * r.min(d.radius) {
                        return Err(invalid(format!(
                            "new disc {k} at ({}, {}) m overlaps {what} by {overlap:.3e} m (nearest \
                             periodic image), more than the tolerance {tolerance} × the smaller \
                             radius; nothing was added",
                            d.position.x, d.position.y
                        )));
                    }
                }
                earlier.push((d.position, d.radius, format!("new disc {k}")));
            }
        }
        let r_max = discs
            .iter()
            .map(|d| d.radius)
            .fold(p.max_radius(), f64::max);
        let cell = 2.0 * r_max;
        let key = |x: Vec2| ((x.x / cell).floor() as i64, (x.y / cell).floor() as i64);
        let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (k, d) in discs.iter().enumerate() {
            grid.entry(key(d.position)).or_default().push(k);
        }
        let too_deep = |x: Vec2, r: f64, d: &DiscInit| {
            let overlap = r + d.radius - (d.position - x).length();
            (overlap > tolerance * r.min(d.radius)).then_some(overlap)
        };
        let near = |x: Vec2| {
            let (cx, cy) = key(x);
            (-1..=1).flat_map(move |dx| (-1..=1).map(move |dy| (cx + dx, cy + dy)))
        };
        for i in 0..p.len() {
            for c in near(p.position[i]) {
                for &k in grid.get(&c).into_iter().flatten() {
                    if let Some(o) = too_deep(p.position[i], p.radius[i], &discs[k]) {
                        return Err(invalid(format!(
                            "new disc {k} at ({}, {}) m overlaps disc id {} by {o:.3e} m, more \
                             than the tolerance {tolerance} × the smaller radius; nothing was \
                             added",
                            discs[k].position.x, discs[k].position.y, p.id[i]
                        )));
                    }
                }
            }
        }
        for (a, da) in discs.iter().enumerate() {
            for c in near(da.position) {
                for &b in grid.get(&c).into_iter().flatten() {
                    if b <= a {
                        continue;
                    }
                    if let Some(o) = too_deep(da.position, da.radius, &discs[b]) {
                        return Err(invalid(format!(
                            "new discs {a} and {b} overlap by {o:.3e} m, more than the \
                             tolerance {tolerance} × the smaller radius; nothing was added"
                        )));
                    }
                }
            }
        }
        for (k, d) in discs.iter().enumerate() {
            for w in 0..self.walls.len() {
                let c = match &self.walls.arc[w] {
                    Some(arc) => arc.closest_point(d.position),
                    None => closest_point_on_segment(d.position, self.walls.p[w], self.walls.q[w]),
                };
                let overlap = d.radius - (c - d.position).length();
                if overlap > tolerance * d.radius {
                    return Err(invalid(format!(
                        "new disc {k} at ({}, {}) m overlaps wall '{}' by {overlap:.3e} m, more \
                         than the tolerance {tolerance} × its radius; nothing was added",
                        d.position.x, d.position.y, self.walls.walls[w].name
                    )));
                }
            }
        }
        Ok(())
    }

    /// Removes the discs with these ids (repeats allowed); returns how many were removed.
    /// Refused, with nothing removed, if an id is not present. The contacts of the others
    /// keep their history (remapped as sinks do); the next step rebuilds the neighbour lists.
    pub fn remove_discs(&mut self, ids: &[u32]) -> Result<usize, EngineError> {
        let p = &self.particles;
        let index: HashMap<u32, usize> = p.id.iter().enumerate().map(|(i, &id)| (id, i)).collect();
        let mut keep = vec![true; p.len()];
        for &id in ids {
            let Some(&i) = index.get(&id) else {
                return Err(invalid(format!(
                    "no disc with id {id} (nothing was removed)"
                )));
            };
            keep[i] = false;
        }
        let removed = keep.iter().filter(|&&k| !k).count();
        if removed == 0 {
            return Ok(0);
        }
        self.retain_discs(&keep);
        self.r_min = self.particles.min_radius();
        Ok(removed)
    }

    /// Sets an external force (N) and torque (N m) on every disc, in disc order, acting in
    /// every step from the next until changed or cleared ([`World::clear_external_forces`]);
    /// `torque` `None` means none. They follow each disc by id. Refused (nothing changed) for
    /// a wrong length or a value that is not finite. Not saved in checkpoints.
    pub fn set_external_forces(
        &mut self,
        force: &[Vec2],
        torque: Option<&[f64]>,
    ) -> Result<(), EngineError> {
        let p = &self.particles;
        let n = p.len();
        if force.len() != n || torque.is_some_and(|t| t.len() != n) {
            return Err(invalid(format!(
                "{} forces and {} torques given for {n} discs",
                force.len(),
                torque.map_or(n, <[f64]>::len)
            )));
        }
        if let Some(i) = force.iter().position(|f| !f.is_finite()) {
            return Err(invalid(format!(
                "external force on disc {i} (id {}) is not finite: {:?}",
                p.id[i], force[i]
            )));
        }
        if let Some(i) = torque.and_then(|t| t.iter().position(|x| !x.is_finite())) {
            return Err(invalid(format!(
                "external torque on disc {i} (id {}) is not finite",
                p.id[i]
            )));
        }
        if n == 0 {
            self.external = External::default();
            return Ok(());
        }
        let len = p.id.iter().map(|&id| id as usize + 1).max().unwrap_or(0);
        let mut ext = External {
            force: vec![Vec2::ZERO; len],
            torque: vec![0.0; len],
        };
        for i in 0..n {
            let id = p.id[i] as usize;
            ext.force[id] = force[i];
            ext.torque[id] = torque.map_or(0.0, |t| t[i]);
        }
        self.external = ext;
        Ok(())
    }

    /// Removes every external force and torque.
    pub fn clear_external_forces(&mut self) {
        self.external = External::default();
    }

    /// Sets the external forces (N) and torques (N m) by disc id: the disc with id k gets
    /// `force[k]` and `torque[k]` (none for ids beyond them), whichever discs this world holds
    /// now or later; acting from the next step as [`World::set_external_forces`]. For a part
    /// of a distributed world, which holds some of the discs and receives others as they
    /// migrate: every part takes the whole table. Empty arrays clear them. Refused (nothing
    /// changed) if the lengths differ or a value is not finite.
    pub fn set_external_forces_by_id(
        &mut self,
        force: Vec<Vec2>,
        torque: Vec<f64>,
    ) -> Result<(), EngineError> {
        if force.len() != torque.len() {
            return Err(invalid(format!(
                "{} external forces and {} torques by id",
                force.len(),
                torque.len()
            )));
        }
        let bad = (0..force.len()).find(|&k| !(force[k].is_finite() && torque[k].is_finite()));
        if let Some(k) = bad {
            return Err(invalid(format!(
                "external force or torque on disc id {k} is not finite: {:?}, {}",
                force[k], torque[k]
            )));
        }
        self.external = External { force, torque };
        Ok(())
    }

    /// The external forces (N) and torques (N m) by disc id (empty when none are set; zero for
    /// ids beyond them).
    pub fn external_forces_by_id(&self) -> (&[Vec2], &[f64]) {
        (&self.external.force, &self.external.torque)
    }

    /// Whether external forces or torques are set.
    pub fn has_external_forces(&self) -> bool {
        self.external.is_active()
    }

    /// The external force (N) and torque (N m) on the disc with id `id`.
    pub fn external_force(&self, id: u32) -> (Vec2, f64) {
        let k = id as usize;
        if k < self.external.force.len() {
            (self.external.force[k], self.external.torque[k])
        } else {
            (Vec2::ZERO, 0.0)
        }
    }
}
