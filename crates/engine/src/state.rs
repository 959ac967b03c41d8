//! The complete state of a [`World`] as plain data, for checkpoints, and a hash of it.
//!
//! [`World::to_state`] copies out everything that determines the future of a run — discs in
//! their current order, contact history, the broad phase's bookkeeping (so that the next
//! rebuild and reordering happen at the same steps), walls, sources with their generators,
//! sinks, clock — and [`World::from_state`] restores it, so that a run resumed from a state is
//! bit-identical to one that never stopped. The outer layers serialise it; the engine knows no
//! files.

use crate::contact::image_pairs::ImagePairs;
use crate::contact::model::{Interaction, MaterialModel, ModelChoice};
use crate::contact::store::{PairList, WallContactList};
use crate::material::Material;
use crate::math::Vec2;
use crate::params::Params;
use crate::particles::Particles;
use crate::sources::{Sink, Source, SourceState};
use crate::walls::Wall;
use crate::world::World;

/// Everything a [`World`] holds, as plain data.
#[derive(Debug, Clone)]
pub struct WorldState {
    /// Run parameters.
    pub params: Params,
    /// Materials in index order.
    pub materials: Vec<Material>,
    /// The materials' contact-model properties (moduli, restitution, …), in index order (all
    /// default for the linear law).
    pub material_models: Vec<MaterialModel>,
    /// The run-wide choice of contact sub-models.
    pub choice: ModelChoice,
    /// The `[[interactions]]` overrides of chosen pairs of materials.
    pub interactions: Vec<Interaction>,
    /// Discs.
    pub particles: Particles,
    /// Walls as given (their current position follows from the time).
    pub walls: Vec<Wall>,
    /// Disc–disc candidates with history.
    pub pairs: PairList,
    /// Disc–wall candidates with history.
    pub wall_contacts: WallContactList,
    /// Sources.
    pub sources: Vec<Source>,
    /// Their running state and generators.
    pub source_state: Vec<SourceState>,
    /// Sinks with their counts.
    pub sinks: Vec<Sink>,
    /// Steps taken.
    pub step: u64,
    /// Next disc id.
    pub next_id: u32,
    /// Disc positions at the last neighbour-list build (m).
    pub x_build: Vec<Vec2>,
    /// Wall start points at the last build (m).
    pub wall_p_build: Vec<Vec2>,
    /// Wall end points at the last build (m).
    pub wall_q_build: Vec<Vec2>,
    /// Largest squared displacement since the last build (m²).
    pub max_disp2: f64,
    /// Whether the next step must rebuild the lists.
    pub needs_rebuild: bool,
    /// Number of builds so far (drives the reordering schedule).
    pub builds: u64,
    /// Pairs across a periodic seam with their images and history (empty without one).
    pub images: ImagePairs,
    /// The step of the last neighbour-list build (it fixes the Lees–Edwards offset of the
    /// images until the next build).
    pub build_step: u64,
}

/// FNV-1a, 64 bit: a fixed, documented hash (std's `DefaultHasher` may change between Rust
/// releases, which would break comparing hashes of runs made with different builds).
#[derive(Debug, Clone, Copy)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// Adds bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Adds a u64, little-endian.
    pub fn u64(&mut self, x: u64) {
        self.write(&x.to_le_bytes());
    }
    /// Adds an f64 by its bits.
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    /// The hash.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl World {
    /// A hash of the complete dynamic state: step, time, every disc's id, position, velocity,
    /// angle and spin, every contact's history, the sources' generators and counts. Equal
    /// hashes mean (with overwhelming probability) bit-identical runs.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv64::default();
        h.u64(self.step_count());
        h.f64(self.time());
        let p = self.particles();
        h.u64(p.len() as u64);
        for i in 0..p.len() {
            h.u64(p.id[i] as u64);
            h.f64(p.position[i].x);
            h.f64(p.position[i].y);
            h.f64(p.velocity[i].x);
            h.f64(p.velocity[i].y);
            h.f64(p.theta[i]);
            h.f64(p.omega[i]);
            h.f64(p.radius[i]);
        }
        let pairs = self.pairs();
        for (k, &j) in pairs.j.iter().enumerate() {
            let f_n = pairs.f_n.get(k).copied().unwrap_or(0.0);
            if pairs.state[k].f_s != 0.0 || f_n != 0.0 {
                h.u64(j as u64);
                h.f64(pairs.state[k].f_s);
                h.f64(f_n);
            }
        }
        let wc = self.wall_contacts();
        for k in 0..wc.len() {
            let f_n = wc.f_n.get(k).copied().unwrap_or(0.0);
            if wc.state[k].f_s != 0.0 || f_n != 0.0 {
                h.u64(wc.disc[k] as u64);
                h.u64(wc.wall[k] as u64);
                h.f64(wc.state[k].f_s);
                h.f64(f_n);
            }
        }
        // Pairs across a periodic seam (none in an open domain, whose hashes stay as they were).
        let im = self.images();
        for k in 0..im.len() {
            let f_n = im.f_n.get(k).copied().unwrap_or(0.0);
            if im.state[k].f_s != 0.0 || f_n != 0.0 {
                h.u64(im.i[k] as u64);
                h.u64(im.j[k] as u64);
                h.f64(im.state[k].f_s);
                h.f64(f_n);
            }
        }
        for (_, st) in self.sources() {
            for x in st.rng.state() {
                h.u64(x);
            }
            h.u64(st.inserted);
            h.f64(st.owed);
        }
        for s in self.sinks() {
            h.u64(s.removed);
            // Only once a disc was removed, so that the hash of a run without removals is
            // unchanged.
            if s.removed > 0 {
                h.f64(s.mass_removed);
            }
        }
        // Held discs only, so that the hash of a run without one is unchanged.
        for (i, k) in p.kind.iter().enumerate() {
            match k {
                crate::particles::DiscKind::Free => {}
                crate::particles::DiscKind::Fixed => h.u64(i as u64),
                crate::particles::DiscKind::Driven { wall, .. } => {
                    h.u64(i as u64);
                    h.u64(*wall as u64 + 1);
                }
            }
        }
        // Servo walls only, so that the hash of a run without one is unchanged.
        for w in &self.walls().walls {
            if let crate::walls::WallMotion::Servo(s) = &w.motion {
                h.f64(s.displacement);
                h.f64(s.speed);
            }
        }
        h.finish()
    }
}
