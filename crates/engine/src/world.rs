//! The world: owns every array and runs one time step as a list of stages.
//!
//! One step (t_N → t_{N+1}):
//! 1. `move_walls`: wall end points at t_N, velocities at t_N − Δt/2.
//! 2. `update_broad_phase`: rebuild the candidate lists when something moved more than skin/2
//!    (every step with the paper's linked list), carrying the history over.
//! 3. `sweep`: for each disc in order, the contact law over its pairs and walls (P2–P15,
//!    P23–P25), its force sum in a fixed order and its damped leapfrog step (P18–P20,
//!    P33–P34), in parallel over blocks of discs (see [`crate::sweep`]).
//! 4. `sum_wall_forces`, clock, diagnosis (non-finite state, overlap beyond the limit).
//! 5. `apply_sinks`, `apply_sources`: remove and insert discs between steps.

use crate::boundary::Boundary;
use crate::broad_phase::neighbors::{CellMethod, NeighborBuilder};
use crate::broad_phase::periodic::PeriodicBuilder;
use crate::broad_phase::BroadPhase;
use crate::contact::cundall_strack::ContactCoeffs;
use crate::contact::image_pairs::ImagePairs;
use crate::contact::model::ModelState;
use crate::contact::store::{PairList, WallContactList};
use crate::contact::{LawOptions, NormalForceMode};
use crate::error::{BlowUpKind, Diagnosis, EngineError};
use crate::integrate;
use crate::material::MaterialTable;
use crate::math::Vec2;
use crate::params::Params;
use crate::particles::DiscKind;
use crate::particles::{DiscInit, Particles};
use crate::rng::Rng;
use crate::sources::{is_free, source_attempt, Sink, Source, SourceState};
use crate::state::WorldState;
use crate::stats::ChunkStats;
use crate::summary::StepSummary;
use crate::sweep::{
    chunk_work, cross_pairs, plan_blocks, sweep_block, Acc, BlockMut, BlockPlan, CrossBlock,
    CrossRead, DiscView, HeldLast, Kernels, Mono, SweepInput, SweepStats, DISC_CHUNK,
};
use crate::sweep_general::{
    alike_bodies, cross_block_general, sweep_general_block, GeneralBlock, GeneralCrossBlock,
    PairClass,
};
use crate::sweep_images::{image_pairs, image_pairs_general, ImageInput};
use crate::threads::{wait_until, Threads};
use crate::timestep::critical_time_step;
use crate::tuner::{Lanes, Tuner};
use crate::walls::{Wall, WallMotion, Walls};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Instant;

mod edit;
mod part;
pub use part::{Kinematics, CHUNK_DISCS};

/// Below this many chunks the sweep runs on the calling thread: waking the pool costs more than
/// it saves (measured: the paper's 1692-disc collapse ran 14 % slower on 2 threads). The
/// results are the same either way (see [`crate::sweep`]).
const MIN_PARALLEL_CHUNKS: usize = 4;

/// Blocks of the sweep per thread (the fast and the general sweep alike). The threads take the
/// blocks one at a time, so a thread
/// that a virtual machine's host slows down in some step (on this project's 2-core test machine
/// the two halves of a step's sweep differ by 11–25 % on average, at random from step to step:
/// lag-1 correlation 0.05) takes fewer; each cut adds the cross pairs of one block boundary,
/// computed with the sweep's own compiled law as a task of the blocks' region. Measured
/// (2026-12-15, dense 1e5, 2 threads, under `chrt -f`): the threads' busy fraction 0.93–0.94
/// with 4 blocks per thread against 0.86–0.88 with 1, the step 5–11 % shorter in three paired
/// runs, 2t/1t median 1.70 against 1.65 over eight paired runs of `--example scaling`
/// (1.45–2.17 and 1.54–1.98: the host's scatter). 8 per thread gained no more (busy 0.94–0.96,
/// but the cross pairs cost twice as much). The general sweep (contact models) kept one block
/// per thread, its cross pairs serial before them, up to commit 8851ccf; with its cuts as tasks
/// of the region too, Hertz–Mindlin dense 1e5 on two threads runs 1.13× faster (2t/1t 1.65 →
/// 1.91, 2026-12-15).
const BLOCKS_PER_THREAD: usize = 4;

/// Each block of the sweep takes this fraction of the work of the block before it
/// ([`plan_blocks`]): with 4 blocks per thread on two threads, 32 % of the work for the first
/// down to 2.6 % for the last. The threads take the blocks in order, so what a thread slowed
/// down by the host leaves for the other to wait for at the end is a small block, with the same
/// seven cuts (and cross pairs) as equal blocks. Measured (2026-12-15, dense 1e5, 2 threads,
/// under `chrt -f 10`; 2-thread worlds of each shape and a 1-thread world stepping in turn, 10
/// steps each, 60 rounds): the time of 10 steps with equal blocks over that with 0.7, median
/// per run, 1.016–1.106 in twelve runs (median 1.050; the same shape twice in one run read
/// 0.989–1.066, median 1.013); 0.75 and 0.8 with 5, 6 or 8 blocks per thread gained less.
const BLOCK_SHRINK: f64 = 0.7;

/// The positions the skin test measures displacements from (in a sheared cell those of the
/// last build carried along the affine flow, `x_affine`) and the walls' end points the law
/// uses (their effective ends `eff` in a periodic cell), for both sweeps.
fn sweep_frame<'a>(
    boundary: Option<&Boundary>,
    x_build: &'a [Vec2],
    x_affine: &'a [Vec2],
    eff: (&'a [Vec2], &'a [Vec2]),
    walls: &'a Walls,
) -> (&'a [Vec2], &'a [Vec2], &'a [Vec2]) {
    let x = if boundary.is_some_and(|b| b.sheared()) {
        x_affine
    } else {
        x_build
    };
    match boundary {
        Some(_) => (x, eff.0, eff.1),
        None => (x, &walls.p, &walls.q),
    }
}

/// The blocks of a sweep (`work`, in disc order) and the cross pairs of each cut between
/// them, in one parallel region: the cross pairs of cut k (the pairs of block k's rows reaching
/// block k + 1, which reach no further) are a task of their own, `cut(block k, block k + 1)`,
/// and `block(block k)` starts once the cuts on either side of it are done (their pairs read
/// its discs at the start of the step, the ones before it start its sums). The tasks are listed
/// so that both are always taken before the block — cut 0, cut 1, block 0, cut 2, block 1, … —
/// so a block waits at most for a cut another thread is computing, and the region needs no
/// phase of its own for the cuts. The same operations on the same values as cuts first, then
/// blocks: the same bits. Serves the fast sweep and the general one.
fn pipelined_sweep<B: Send>(
    pool: &Threads,
    work: Vec<B>,
    cut: impl Fn(&mut B, &mut B) + Sync,
    block: impl Fn(B) + Sync,
) {
    let blocks = work.len();
    let cuts = blocks - 1;
    let mut tasks = Vec::with_capacity(blocks + cuts);
    tasks.push(Task::Cut(0));
    for k in 0..blocks {
        if k + 1 < cuts {
            tasks.push(Task::Cut(k + 1));
        }
        tasks.push(Task::Block(k));
    }
    let done: Vec<AtomicBool> = (0..cuts).map(|_| AtomicBool::new(false)).collect();
    // A cut's task locks the two blocks it reads; a block's task waits for its cuts first, so
    // it finds its lock free and takes the block out of its slot.
    let slots: Vec<Mutex<Option<B>>> = work.into_iter().map(|b| Mutex::new(Some(b))).collect();
    pool.run(tasks.len(), |t| match tasks[t] {
        Task::Cut(k) => {
            if let (Ok(mut a), Ok(mut b)) = (slots[k].lock(), slots[k + 1].lock()) {
                if let (Some(a), Some(b)) = (a.as_mut(), b.as_mut()) {
                    cut(a, b);
                }
            }
            done[k].store(true, Ordering::Release);
        }
        Task::Block(k) => {
            let before = k.checked_sub(1).map(|c| &done[c]);
            let after = done.get(k);
            wait_until(|| {
                before.is_none_or(|c| c.load(Ordering::Acquire))
                    && after.is_none_or(|c| c.load(Ordering::Acquire))
            });
            let taken = slots[k].lock().ok().and_then(|mut b| b.take());
            if let Some(b) = taken {
                block(b);
            }
        }
    });
}

/// The cross pairs of a step's blocks (`plan`): the first cross pair of each block but the
/// last in the cuts' results (`starts`), their number, and whether they run as tasks of the
/// blocks' region ([`pipelined_sweep`]: a pool, several blocks, and each block's pairs
/// reaching only the next, so that the cuts write disjoint sums).
fn plan_cuts(plan: &[BlockPlan], pool: bool, starts: &mut Vec<usize>) -> (usize, bool) {
    starts.clear();
    let mut n_cross = 0;
    for b in &plan[..plan.len() - 1] {
        starts.push(n_cross);
        n_cross += b.cross_pairs;
    }
    let disjoint = (plan.windows(2)).all(|w| w[0].cross_reach <= w[1].discs.end);
    (n_cross, pool && plan.len() > 1 && disjoint)
}

/// A task of [`pipelined_sweep`]: the cross pairs of cut k (between blocks k and k + 1), or
/// block k.
#[derive(Clone, Copy)]
enum Task {
    Cut(usize),
    Block(usize),
}

/// Takes the first `n` elements off the front of a mutable slice.
fn take_front<'a, T>(s: &mut &'a mut [T], n: usize) -> &'a mut [T] {
    let (a, b) = std::mem::take(s).split_at_mut(n);
    *s = b;
    a
}

/// The other body of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// A disc, by index.
    Disc(usize),
    /// A wall, by index.
    Wall(usize),
}

/// One touching contact, for outputs and coarse-graining.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactView {
    /// Index of disc a.
    pub a: usize,
    /// The other body.
    pub b: Partner,
    /// Unit normal e from a towards b.
    pub normal: Vec2,
    /// Contact point: on a's surface along e (m).
    pub point: Vec2,
    /// Overlap δ (m).
    pub overlap: f64,
    /// Force on a during the last step (N); b receives −force.
    pub force: Vec2,
    /// Pure (rolling-resistance) torque on a during the last step (N·m), apart from the torque
    /// of the tangential force; a disc partner receives −torque. Zero for the linear law.
    pub torque: f64,
    /// Where b is seen from a (m): b's centre plus this is the image that touches a. Zero but
    /// across a periodic seam ([`crate::boundary`]).
    pub shift: Vec2,
}

/// The simulated system.
pub struct World {
    params: Params,
    materials: MaterialTable,
    particles: Particles,
    walls: Walls,
    pairs: PairList,
    wall_contacts: WallContactList,
    builder: NeighborBuilder,
    sources: Vec<Source>,
    source_state: Vec<SourceState>,
    sinks: Vec<Sink>,
    step: u64,
    next_id: u32,
    x_build: Vec<Vec2>,
    /// Bounding box of `x_build` (m), computed when first needed after `x_build` changed.
    build_box: Option<(Vec2, Vec2)>,
    wall_p_build: Vec<Vec2>,
    /// Wall end points at the last build (m): a rotating wall's far end moves more than its
    /// start.
    wall_q_build: Vec<Vec2>,
    /// The skin (m) of the last neighbour-list build.
    build_skin: f64,
    max_disp2: f64,
    needs_rebuild: bool,
    builds: u64,
    dt_checked: bool,
    pool: Option<Threads>,
    /// Per-disc sums of the forces as second disc (zero between steps).
    acc: Vec<Acc>,
    /// The cut of the discs into blocks, and the (builds, discs, blocks) it was made for.
    plan: Vec<BlockPlan>,
    plan_key: Option<(u64, usize, usize)>,
    /// Sweeps whose cross pairs ran as tasks of the blocks' parallel region.
    pipelined_sweeps: u64,
    /// The diagnosis limit × the smallest radius (m), computed with the plan.
    overlap_floor: f64,
    /// Overlaps of the cross pairs, and where each block's begin in that list.
    cross_overlap: Vec<f64>,
    cross_starts: Vec<usize>,
    /// Results of the general sweep's cross pairs (overlap and elastic energy, if touching).
    cross_general: Vec<Option<(f64, f64)>>,
    /// Sums per chunk of the sweep.
    stats: Vec<SweepStats>,
    /// Which compilation of the sweep runs (same results; see [`World::set_kernels`]).
    kernels: Kernels,
    /// Smallest radius present (m), for the too-fast check.
    r_min: f64,
    /// Disc–disc coefficients shared by every pair, if they are (see `uniform_coeffs`).
    uniform: Option<ContactCoeffs>,
    /// Whether, besides, every disc has the same radius, mass and inertia (see `all_alike`).
    alike: bool,
    /// With held discs (numbered after the free ones): the coefficients of two free discs and
    /// the held discs' [`HeldLast`], when all discs share one material and radius and the free
    /// ones one mass and inertia, so that the monodisperse compilation serves them (see
    /// `held_alike`).
    held_alike: Option<(ContactCoeffs, HeldLast)>,
    /// Whether the sweep may use its monodisperse compilation when `alike` (same bits).
    mono_path: bool,
    /// A part of a distributed world ([`World::make_part`]): the step leaves sinks and
    /// sources to the driver, which applies them after its ghost exchange.
    part_edits: bool,
    /// Whether the law runs in eight-lane groups where it can, and the timing behind `Auto`.
    lanes: Lanes,
    tuner: Tuner,
    /// Whether the general sweep runs (some pair has a model other than the linear law, or
    /// [`World::set_general_path`]).
    general: bool,
    /// Σ pure (rolling) torques on each disc as second body (N·m), general sweep only.
    acc_torque: Vec<f64>,
    /// The one disc–disc pair class of the general sweep when every disc has one material
    /// (see `general_class`); made again when the disc set changes.
    pair_class: Option<PairClass>,
    /// How far beyond touching an adhesive pair still interacts (m), added to the cut-off of
    /// the neighbour lists; 0 without adhesion.
    reach: f64,
    /// The periodic cell, when an axis is periodic ([`crate::boundary`]).
    boundary: Option<Boundary>,
    /// Pairs across a periodic seam, with their images and history.
    images: ImagePairs,
    periodic_builder: PeriodicBuilder,
    /// The step of the last neighbour-list build, and the Lees–Edwards offset s then (m, in
    /// [0, L_x)); the images use s + γ̇ L_y (t − t_build) until the next build.
    build_step: u64,
    build_offset: f64,
    /// 2 R_max + skin at the last build (m): the reach of a candidate pair.
    build_reach: f64,
    /// Lees–Edwards: the positions of the last build carried along the affine flow to the end
    /// of the step (scratch, refilled every step).
    x_affine: Vec<Vec2>,
    /// Per wall: whether it spans the periodic cell along x, along y (it is then an infinite
    /// line along that axis), and the end points the contact law and the broad phase use.
    wall_span: Vec<[bool; 2]>,
    wall_p_eff: Vec<Vec2>,
    wall_q_eff: Vec<Vec2>,
    /// External forces and torques by disc id (see `edit`).
    external: edit::External,
    /// Number of held (fixed or driven) discs, and of driven ones, counted when the disc set
    /// changes; with none, nothing of this module's handling of held discs runs.
    held: usize,
    driven: usize,
    /// Per wall: the force (N) and torque (N·m, about the wall's centre of rotation, or its
    /// start point for a translating wall) the free discs exerted in the last step on the discs
    /// it drives.
    driven_force: Vec<Vec2>,
    driven_torque: Vec<f64>,
    /// On a part ([`World::make_part`]), per disc, what each driven disc added to the skin
    /// test's displacement at its last placement: the largest of its squared displacement
    /// after the sweep's own step (from the sweep's origins) and where the wall put it (from
    /// its build position); empty in a serial world. A part's driver takes its owned discs'
    /// share of the serial maximum from it.
    driven_d2: Vec<f64>,
}

impl World {
    /// An empty world. Fails if a parameter is out of range or the thread pool cannot start.
    pub fn new(params: Params, materials: MaterialTable) -> Result<Self, EngineError> {
        params.validate().map_err(EngineError::InvalidInput)?;
        let threads = if params.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            params.threads
        };
        let pool = Threads::new(threads).map_err(EngineError::InvalidInput)?;
        let incremental = params.normal_force == NormalForceMode::Incremental;
        let general = materials.is_general();
        if general && incremental {
            return Err(EngineError::InvalidInput(
                "normal_force = \"incremental\" works with the linear contact law only; the \
                 materials use other contact models"
                    .into(),
            ));
        }
        if let Some(clamp) = materials.calibrated_for() {
            if clamp != params.no_tension {
                return Err(EngineError::InvalidInput(format!(
                    "the materials' restitutions were calibrated with no_tension = {clamp}, but \
                     the parameters say no_tension = {}",
                    params.no_tension
                )));
            }
        }
        let boundary = Boundary::new(&params.periodic, params.domain.as_ref());
        Ok(Self {
            params,
            materials,
            particles: Particles::default(),
            walls: Walls::default(),
            pairs: PairList {
                incremental,
                general,
                ..PairList::default()
            },
            wall_contacts: WallContactList {
                incremental,
                general,
                ..WallContactList::default()
            },
            builder: NeighborBuilder::default(),
            sources: Vec::new(),
            source_state: Vec::new(),
            sinks: Vec::new(),
            step: 0,
            next_id: 0,
            x_build: Vec::new(),
            build_box: None,
            wall_p_build: Vec::new(),
            wall_q_build: Vec::new(),
            build_skin: 0.0,
            max_disp2: 0.0,
            needs_rebuild: true,
            builds: 0,
            dt_checked: false,
            pool,
            acc: Vec::new(),
            plan: Vec::new(),
            plan_key: None,
            pipelined_sweeps: 0,
            overlap_floor: 0.0,
            cross_overlap: Vec::new(),
            cross_general: Vec::new(),
            cross_starts: Vec::new(),
            stats: Vec::new(),
            kernels: Kernels::best(),
            r_min: f64::INFINITY,
            uniform: None,
            alike: false,
            held_alike: None,
            mono_path: true,
            part_edits: false,
            lanes: Lanes::Auto,
            tuner: Tuner::default(),
            general,
            acc_torque: Vec::new(),
            pair_class: None,
            reach: 0.0,
            boundary,
            images: ImagePairs::default(),
            periodic_builder: PeriodicBuilder::default(),
            build_step: 0,
            build_offset: 0.0,
            build_reach: 0.0,
            x_affine: Vec::new(),
            wall_span: Vec::new(),
            wall_p_eff: Vec::new(),
            wall_q_eff: Vec::new(),
            external: edit::External::default(),
            held: 0,
            driven: 0,
            driven_force: Vec::new(),
            driven_torque: Vec::new(),
            driven_d2: Vec::new(),
        })
    }

    /// Runs the general sweep ([`crate::contact::model`]) even where the linear law's fast
    /// sweep applies, for tests and benchmarks; the linear law gives the same bits either way.
    /// It cannot be turned off while a pair uses another model. Refused with the incremental
    /// normal force.
    pub fn set_general_path(&mut self, on: bool) -> Result<(), EngineError> {
        if on && self.pairs.incremental {
            return Err(EngineError::InvalidInput(
                "the general contact sweep does not take the incremental normal force".into(),
            ));
        }
        let on = on || self.materials.is_general();
        if on != self.general {
            self.general = on;
            self.pairs.general = on;
            self.wall_contacts.general = on;
            // Give every candidate its (zero) slots now; the history proper is kept.
            let (np, nw) = (self.pairs.len(), self.wall_contacts.len());
            self.pairs.model = if on {
                vec![Default::default(); np]
            } else {
                Vec::new()
            };
            self.wall_contacts.model = if on {
                vec![Default::default(); nw]
            } else {
                Vec::new()
            };
            let ni = self.images.len();
            self.images.model = if on {
                vec![Default::default(); ni]
            } else {
                Vec::new()
            };
        }
        Ok(())
    }

    /// Whether the general sweep runs (see [`World::set_general_path`]).
    pub fn general_path(&self) -> bool {
        self.general
    }

    // ----- set-up -------------------------------------------------------------------------

    fn check_material(&self, m: usize, what: &str) -> Result<(), EngineError> {
        if m >= self.materials.len() {
            return Err(EngineError::InvalidInput(format!(
                "{what}: material index {m} does not exist ({} materials)",
                self.materials.len()
            )));
        }
        Ok(())
    }

    /// Reserves memory for `additional` more discs, so that adding many discs one by one does
    /// not over-allocate.
    pub fn reserve_discs(&mut self, additional: usize) {
        self.particles.reserve_exact(additional);
        self.x_build.reserve_exact(additional);
    }

    /// Adds a disc; returns its id. Mass and inertia follow from the mass model.
    pub fn add_disc(&mut self, d: DiscInit) -> Result<u32, EngineError> {
        self.add_disc_of_kind(d, DiscKind::Free)
    }

    /// Adds a fixed disc (it never moves; its velocity and spin are 0 whatever `d` says);
    /// returns its id.
    pub fn add_fixed_disc(&mut self, d: DiscInit) -> Result<u32, EngineError> {
        self.add_disc_of_kind(d, DiscKind::Fixed)
    }

    /// Adds a disc driven by wall `wall` (index): from now on it translates and rotates
    /// rigidly with the wall ([`DiscKind::Driven`], anchored at its position at t = 0). Only
    /// before the first step; returns its id.
    pub fn add_driven_disc(&mut self, d: DiscInit, wall: usize) -> Result<u32, EngineError> {
        if wall >= self.walls.len() {
            return Err(EngineError::InvalidInput(format!(
                "driven disc: wall index {wall} does not exist ({} walls)",
                self.walls.len()
            )));
        }
        if self.step != 0 {
            return Err(EngineError::InvalidInput(
                "driven discs can only be added before the first step".into(),
            ));
        }
        let kind = DiscKind::Driven {
            wall: wall as u16,
            anchor: d.position,
            theta0: 0.0,
        };
        self.add_disc_of_kind(d, kind)
    }

    fn add_disc_of_kind(&mut self, d: DiscInit, kind: DiscKind) -> Result<u32, EngineError> {
        if !(d.radius.is_finite() && d.radius > 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "disc radius {} m must be > 0",
                d.radius
            )));
        }
        if !(d.position.is_finite() && d.velocity.is_finite() && d.omega.is_finite()) {
            return Err(EngineError::InvalidInput(
                "disc position and velocity must be finite".into(),
            ));
        }
        self.check_material(d.material, "disc")?;
        let rho = self.materials.materials()[d.material].density;
        let (m, inertia) = self.params.mass_model.mass_inertia(d.radius, rho);
        let id = self.next_id;
        self.next_id = self.next_id.checked_add(1).ok_or_else(|| {
            EngineError::InvalidInput("more than 2^32 discs inserted over the run".into())
        })?;
        self.particles.push(id, &d, m, inertia, kind);
        self.x_build.push(d.position);
        self.build_box = None;
        self.r_min = self.r_min.min(d.radius);
        self.needs_rebuild = true;
        self.dt_checked = false;
        Ok(id)
    }

    /// The two points the skin test follows for wall `w` with end points `p`, `q` (m): the end
    /// points of a segment; the centre and the start point of an arc.
    fn skin_points(w: &Wall, p: Vec2, q: Vec2) -> (Vec2, Vec2) {
        match w.as_arc() {
            Some(a) => (a.centre, p),
            None => (p, q),
        }
    }

    /// Adds a wall (a segment or an arc, [`crate::walls::WallShape`]); returns its index.
    pub fn add_wall(&mut self, mut w: Wall) -> Result<usize, EngineError> {
        if let Some(a) = w.as_arc().copied() {
            let ok = a.centre.is_finite()
                && a.radius.is_finite()
                && a.radius > 0.0
                && a.start.is_finite()
                && a.span.is_finite()
                && a.span > 0.0
                && a.span <= std::f64::consts::TAU;
            if !ok {
                return Err(EngineError::InvalidInput(format!(
                    "arc '{}': centre, radius, start and span must be finite, the radius > 0 and \
                     0 < span ≤ 2π",
                    w.name
                )));
            }
            if matches!(w.motion, WallMotion::Servo(_)) {
                return Err(EngineError::InvalidInput(format!(
                    "arc '{}': a servo motion is for straight walls only",
                    w.name
                )));
            }
            if self.boundary.is_some() {
                return Err(EngineError::InvalidInput(format!(
                    "arc '{}': arcs are not supported in a periodic cell",
                    w.name
                )));
            }
            // The end points follow from the arc.
            (w.p, w.q) = (a.start_point(), a.end_point());
        } else if !(w.p.is_finite() && w.q.is_finite()) || w.p == w.q {
            return Err(EngineError::InvalidInput(format!(
                "wall '{}': end points must be finite and distinct",
                w.name
            )));
        }
        if self.walls.len() >= u16::MAX as usize {
            return Err(EngineError::InvalidInput(format!(
                "at most {} walls",
                u16::MAX
            )));
        }
        self.check_material(w.material, &format!("wall '{}'", w.name))?;
        let span = self.boundary.map_or([false; 2], |b| b.spans(w.p, w.q));
        self.wall_span.push(span);
        self.wall_p_eff.push(w.p);
        self.wall_q_eff.push(w.q);
        let (pb, qb) = Self::skin_points(&w, w.p, w.q);
        self.wall_p_build.push(pb);
        self.wall_q_build.push(qb);
        self.walls.push(w);
        self.needs_rebuild = true;
        self.dt_checked = false; // a servo's gain is checked with the time step
        Ok(self.walls.len() - 1)
    }

    fn check_source(&self, s: &Source) -> Result<(), EngineError> {
        s.size
            .validate()
            .map_err(|e| EngineError::InvalidInput(format!("source '{}': {e}", s.name)))?;
        self.check_material(s.material, &format!("source '{}'", s.name))?;
        if !(s.rate.is_finite() && s.rate >= 0.0) {
            return Err(EngineError::InvalidInput(format!(
                "source '{}': rate must be ≥ 0",
                s.name
            )));
        }
        Ok(())
    }

    /// Adds a source; returns its index.
    pub fn add_source(&mut self, s: Source) -> Result<usize, EngineError> {
        self.check_source(&s)?;
        let rng = Rng::seed_from_u64(
            self.params.seed
                ^ s.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ self.sources.len() as u64,
        );
        self.source_state.push(SourceState {
            owed: 0.0,
            inserted: 0,
            failed_attempts: 0,
            started: false,
            rng,
        });
        self.sources.push(s);
        self.dt_checked = false;
        Ok(self.sources.len() - 1)
    }

    /// Adds a sink; returns its index.
    pub fn add_sink(&mut self, s: Sink) -> usize {
        self.sinks.push(s);
        self.sinks.len() - 1
    }

    // ----- time step ----------------------------------------------------------------------

    /// Δt_critical = 2√(m_min/k_max) (P35) over the discs present and those the sources can
    /// insert (s); `None` when there are none.
    pub fn critical_time_step(&self) -> Option<f64> {
        let mut m_min = self.particles.min_mass();
        for s in &self.sources {
            let rho = self.materials.materials()[s.material].density;
            m_min = m_min.min(
                self.params
                    .mass_model
                    .mass_inertia(s.size.min_radius(), rho)
                    .0,
            );
        }
        let k = if self.materials.is_general() {
            let mut r_max = self.particles.max_radius();
            for s in &self.sources {
                r_max = r_max.max(s.size.max_radius());
            }
            self.materials
                .max_stiffness_for(r_max, self.params.max_overlap_ratio)
        } else {
            self.materials.max_stiffness()
        };
        m_min.is_finite().then(|| critical_time_step(m_min, k))
    }

    /// Refuses a Δt above Δt_critical.
    pub fn check_time_step(&self) -> Result<(), EngineError> {
        match self.critical_time_step() {
            Some(critical) if self.params.dt > critical => Err(EngineError::TimeStepTooLarge {
                dt: self.params.dt,
                critical,
            }),
            _ => {
                let (r_min, m_max) = self.radius_mass_range();
                let dt = self.params.dt;
                (self.walls.check_servos(&self.materials, r_min, m_max, dt))
                    .map_err(EngineError::InvalidInput)
            }
        }
    }

    /// The smallest radius (m) and the largest mass (kg) of the discs present and of those the
    /// sources can insert.
    fn radius_mass_range(&self) -> (f64, f64) {
        let p = &self.particles;
        let mut m_max = p.mass.iter().fold(0.0, |a: f64, &m| a.max(m));
        let mut r_min = self.r_min;
        for s in &self.sources {
            let rho = self.materials.materials()[s.material].density;
            let mass = |r| self.params.mass_model.mass_inertia(r, rho).0;
            m_max = m_max.max(mass(s.size.max_radius()));
            r_min = r_min.min(s.size.min_radius());
        }
        (r_min, m_max)
    }

    /// Chooses the compilation of the sweep: by default the widest the CPU has
    /// ([`Kernels::best`]). All give bit-identical results (a test asserts it); the choice is
    /// for benchmarks and tests. Asking for one the CPU lacks falls back to the best it has
    /// below it. Returns the one now used.
    pub fn set_kernels(&mut self, kernels: Kernels) -> Kernels {
        self.kernels = kernels.or_narrower();
        self.kernels
    }

    /// The compilation of the sweep in use.
    pub fn kernels(&self) -> Kernels {
        self.kernels
    }

    /// Whether the sweep may use its compilation for discs that are all alike (one material,
    /// radius and mass), which reads those once instead of per disc. On by default; it gives
    /// the same bits as the general sweep, and turning it off is for tests and benchmarks.
    pub fn set_monodisperse_path(&mut self, on: bool) {
        self.mono_path = on;
    }

    /// Whether the sweep computes the disc–disc law eight pairs at a time in AVX-512 lanes
    /// where it can (discs all alike, shared coefficients, normal force from the overlap, an
    /// AVX-512 CPU and the AVX-512 [`Kernels`]): [`Lanes::Auto`] (the default) times both ways
    /// every 100 sweeps and keeps the faster. Every choice gives the same bits; this only sets
    /// the speed, for tests and benchmarks.
    pub fn set_lanes(&mut self, lanes: Lanes) {
        self.lanes = lanes;
    }

    /// How many sweeps so far computed the cross pairs of their blocks' cuts as tasks of the
    /// blocks' parallel region (every sweep, fast or general, on more than one thread whose
    /// blocks' pairs reach only the next block; the others compute them first, block by
    /// block). Either way
    /// gives the same bits; this is for tests.
    pub fn pipelined_sweeps(&self) -> u64 {
        self.pipelined_sweeps
    }

    /// How many sweeps so far computed the law in lanes.
    pub fn lane_sweeps(&self) -> u64 {
        self.tuner.lane_sweeps
    }

    /// Whether the last step's sweep used the monodisperse compilation.
    pub fn monodisperse_path(&self) -> bool {
        self.mono_path && (self.alike || self.held_alike.is_some())
    }

    // ----- the step -----------------------------------------------------------------------

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), EngineError> {
        self.step_inner(false).map(|_| ())
    }

    /// Advances one time step and returns the summary of the state at its start, t_N.
    pub fn step_with_summary(&mut self) -> Result<StepSummary, EngineError> {
        self.step_inner(true)
    }

    fn step_inner(&mut self, want: bool) -> Result<StepSummary, EngineError> {
        if !self.dt_checked {
            self.check_time_step()?;
            self.dt_checked = true;
        }
        let dt = self.params.dt;
        let t = self.time();
        self.walls.move_to(t, dt);
        self.update_wall_ends();
        if self.driven > 0 {
            self.place_driven(t);
        }
        self.update_broad_phase()?;
        let law = LawOptions {
            normal: self.params.normal_force,
            no_tension: self.params.no_tension,
            dt,
        };
        let (pair_stats, wall_stats, disc_stats) = self.sweep(law, want);
        self.sum_wall_forces();
        // A servo wall senses the force on the discs it drives as well as its own. On a part
        // of a distributed world its force is summed over every part by the driver, which
        // then moves it (`World::servo_step_with`).
        // There the driver also places the driven discs at t + Δt, once their walls have moved.
        let servo_elsewhere = self.part_edits && self.walls.any_servo();
        if self.driven > 0 {
            self.sum_driven_forces();
            if !servo_elsewhere {
                self.walls.servo_step(dt, &self.driven_force);
                self.place_driven(t + dt);
            }
        } else if !servo_elsewhere {
            self.walls.servo_step(dt, &[]);
        }
        let summary = StepSummary {
            step: self.step,
            time: t,
            particles: self.particles.len(),
            contacts: pair_stats.contacts,
            wall_contacts: wall_stats.contacts,
            kinetic_energy: disc_stats.kinetic,
            rotational_energy: disc_stats.rotational,
            elastic_energy: pair_stats.elastic + wall_stats.elastic,
            potential_energy: disc_stats.potential,
            max_overlap_ratio: pair_stats
                .max_overlap_ratio
                .max(wall_stats.max_overlap_ratio),
            ..StepSummary::default()
        };
        self.step += 1;
        let cell = if want {
            self.cell_stress()
        } else {
            Default::default()
        };
        let summary = StepSummary {
            stress: cell.stress,
            granular_temperature: cell.granular_temperature,
            ..summary
        };
        self.update_build_box();
        self.diagnose(&pair_stats, &wall_stats, &disc_stats)?;
        if !self.part_edits {
            self.apply_sinks();
            self.apply_sources()?;
        }
        Ok(summary)
    }

    /// Puts every driven disc where its wall's motion carries it at time `t` (s), with the
    /// wall's velocity at that point at t − Δt/2 (the discs' half step) and its spin; on a
    /// periodic axis at the image nearest its position at the last build. Adds the displacement
    /// to the skin test.
    fn place_driven(&mut self, t: f64) {
        let dt = self.params.dt;
        let p = &mut self.particles;
        if self.part_edits {
            self.driven_d2.resize(p.len(), 0.0);
        }
        // The sweep's origins of displacements (`World::displacement_origins`).
        let affine =
            self.boundary.is_some_and(|b| b.sheared()) && self.x_affine.len() == self.x_build.len();
        for i in 0..p.len() {
            let DiscKind::Driven {
                wall,
                anchor,
                theta0,
            } = p.kind[i]
            else {
                continue;
            };
            let motion = &self.walls.walls[wall as usize].motion;
            let (mut x, _) = motion.end_points(anchor, anchor, t);
            let (omega, centre) = motion.spin(t);
            let v = motion.velocity(t - 0.5 * dt) + omega * (x - centre).perp();
            let xb = self.x_build[i];
            if let Some(b) = &self.boundary {
                if b.px {
                    x.x -= b.l.x * ((x.x - xb.x) / b.l.x).round();
                }
                if b.py && !b.sheared() {
                    x.y -= b.l.y * ((x.y - xb.y) / b.l.y).round();
                }
            }
            let (swept, placed) = (p.position[i], (x - xb).length_squared());
            if self.part_edits {
                let origin = if affine { self.x_affine[i] } else { xb };
                self.driven_d2[i] = (swept - origin).length_squared().max(placed);
            }
            p.position[i] = x;
            p.velocity[i] = v;
            p.omega[i] = omega;
            p.theta[i] = theta0 + omega * t;
            self.max_disp2 = self.max_disp2.max(placed);
        }
    }

    /// Sums, per wall, the force and torque of the last step's contacts on the discs it drives.
    fn sum_driven_forces(&mut self) {
        let nw = self.walls.len();
        let offset = self.image_offset();
        self.driven_force.clear();
        self.driven_force.resize(nw, Vec2::ZERO);
        self.driven_torque.clear();
        self.driven_torque.resize(nw, 0.0);
        let p = &self.particles;
        let walls = &self.walls;
        let (force, torque) = (&mut self.driven_force, &mut self.driven_torque);
        // The force `f` on disc `i` at its contact point `at`.
        let mut add = |i: usize, f: Vec2, at: Vec2| {
            if let DiscKind::Driven { wall, .. } = p.kind[i] {
                let w = wall as usize;
                let about = if walls.omega[w] != 0.0 {
                    walls.centre[w]
                } else {
                    walls.p[w]
                };
                force[w] += f;
                torque[w] += (at - about).perp_dot(f);
            }
        };
        let pairs = &self.pairs;
        for i in 0..pairs.discs() {
            for q in pairs.row(i) {
                let j = pairs.j[q] as usize;
                let f = pairs.state[q].force;
                if f == Vec2::ZERO {
                    continue;
                }
                // The contact point on the line of centres, at R_i from i.
                let d = p.position[j] - p.position[i];
                let at = p.position[i] + d * (p.radius[i] / (p.radius[i] + p.radius[j]));
                add(i, f, at);
                add(j, -f, at);
            }
        }
        if let Some(b) = &self.boundary {
            let img = &self.images;
            for k in 0..img.len() {
                let (i, j) = (img.i[k] as usize, img.j[k] as usize);
                let f = img.state[k].force;
                if f == Vec2::ZERO {
                    continue;
                }
                let xj = p.position[j] + b.shift(img.image[k], offset);
                let d = xj - p.position[i];
                let at_i = p.position[i] + d * (p.radius[i] / (p.radius[i] + p.radius[j]));
                add(i, f, at_i);
                add(j, -f, at_i + (p.position[j] - xj));
            }
        }
    }

    fn skin(&self) -> f64 {
        match self.params.broad_phase {
            BroadPhase::LinkedList => 0.0,
            BroadPhase::VerletCells { skin: Some(s) } => s,
            BroadPhase::VerletCells { skin: None } => 0.2 * self.particles.max_radius(),
        }
    }

    /// The wall end points the contact law and the broad phase use: the walls' own, but on a
    /// periodic cell a wall spanning it is stretched past its sides ([`Boundary::stretch`]).
    fn update_wall_ends(&mut self) {
        let Some(b) = &self.boundary else {
            return;
        };
        for k in 0..self.walls.len() {
            let (mut p, mut q) = (self.walls.p[k], self.walls.q[k]);
            b.stretch(self.wall_span[k], &mut p, &mut q);
            self.wall_p_eff[k] = p;
            self.wall_q_eff[k] = q;
        }
    }

    /// The end points of the walls as the contact law sees them (m).
    fn wall_ends(&self) -> (&[Vec2], &[Vec2]) {
        if self.boundary.is_some() {
            (&self.wall_p_eff, &self.wall_q_eff)
        } else {
            (&self.walls.p, &self.walls.q)
        }
    }

    /// The Lees–Edwards offset of the images now (m): the offset of the last build plus its
    /// drift since, so that no image jumps between builds.
    fn image_offset(&self) -> f64 {
        match &self.boundary {
            Some(b) if b.sheared() => {
                self.build_offset
                    + b.shear_speed * ((self.step - self.build_step) as f64 * self.params.dt)
            }
            _ => 0.0,
        }
    }

    /// Whether this step's broad phase rebuilds the lists: the disc set changed, the paper's
    /// linked list (every step), or a disc or a wall moved more than skin/2 since the last build.
    fn lists_stale(&self) -> bool {
        // The skin of the last build (the default skin scans the radii, so only at a build).
        let half2 = 0.25 * self.build_skin * self.build_skin;
        let linked = matches!(self.params.broad_phase, BroadPhase::LinkedList);
        let (wall_p, wall_q) = self.wall_ends();
        let walls_moved = (0..self.walls.len()).any(|k| {
            if let Some(arc) = &self.walls.arc[k] {
                // An arc's points move by at most |δC| + |δP − δC| (a translation of its
                // centre and a turn about it, the turn moving every point of the circle by
                // the same distance as the start point P); a whole circle only by |δC|.
                let dc = arc.centre - self.wall_p_build[k];
                let mut moved = dc.length();
                if !self.walls.walls[k].as_arc().is_some_and(|a| a.is_full()) {
                    moved += (arc.p - self.wall_q_build[k] - dc).length();
                }
                return moved * moved > half2;
            }
            (wall_p[k] - self.wall_p_build[k]).length_squared() > half2
                || (wall_q[k] - self.wall_q_build[k]).length_squared() > half2
        });
        // In a sheared cell the displacements are measured from the affine flow, which moves
        // two discs within reach (|Δy| ≤ 2 R_max + skin) apart by at most γ̇ (2 R_max + skin) t;
        // across the seam the images move with the same flow. The lists hold while
        // 2 max|δx| + γ̇ (2 R_max + skin) t stays within the skin.
        let moved = match &self.boundary {
            Some(b) if b.sheared() => {
                let t = (self.step - self.build_step) as f64 * self.params.dt;
                2.0 * self.max_disp2.sqrt() + b.shear_rate.abs() * self.build_reach * t
                    > self.build_skin
            }
            _ => self.max_disp2 > half2,
        };
        self.needs_rebuild || linked || moved || walls_moved
    }

    fn update_broad_phase(&mut self) -> Result<(), EngineError> {
        if !self.lists_stale() {
            return Ok(());
        }
        let linked = matches!(self.params.broad_phase, BroadPhase::LinkedList);
        let method = if linked {
            CellMethod::LinkedList
        } else {
            CellMethod::Grid
        };
        let skin = self.skin();
        self.build_skin = skin;
        if self.needs_rebuild {
            self.held = self.particles.held();
            self.driven = (self.particles.kind.iter())
                .filter(|k| matches!(k, DiscKind::Driven { .. }))
                .count();
        }
        if !linked
            && self.params.reorder_interval > 0
            && self
                .builds
                .is_multiple_of(self.params.reorder_interval as u64)
            && self.particles.len() > DISC_CHUNK
        {
            self.reorder_by_cell(skin);
        }
        // As the cell order, only where it pays: a small world keeps its discs' numbering.
        if self.needs_rebuild && self.held > 0 && self.particles.len() > DISC_CHUNK {
            self.number_held_last();
        }
        if self.needs_rebuild && self.materials.is_general() {
            self.reach = self.materials.reach(self.particles.max_radius());
        }
        // Candidates within R_i + R_j + skin, and the adhesive reach (0 without adhesion).
        let cut = skin + self.reach;
        if let Some(b) = self.boundary {
            // Bring the discs back into the cell with the offset of this build.
            let s = b.offset_at(self.time());
            let p = &mut self.particles;
            for (x, v) in p.position.iter_mut().zip(p.velocity.iter_mut()) {
                b.wrap(s, x, v);
            }
            self.build_offset = s;
            self.build_step = self.step;
            self.build_reach = 2.0 * self.particles.max_radius() + cut;
            let p = &self.particles;
            if let Err(e) = self.periodic_builder.build(
                &b,
                s,
                &p.position,
                &p.radius,
                cut,
                &mut self.pairs,
                &mut self.images,
                self.pool.as_ref(),
            ) {
                if p.position.iter().all(|x| x.is_finite()) {
                    return Err(EngineError::InvalidInput(e));
                }
                return Err(self.non_finite_diagnosis());
            }
        } else {
            let p = &self.particles;
            if !self.builder.build_pairs(
                method,
                &p.position,
                &p.radius,
                cut,
                &mut self.pairs,
                self.pool.as_ref(),
            ) {
                return Err(self.non_finite_diagnosis());
            }
        }
        let p = &self.particles;
        let (wall_p, wall_q) = if self.boundary.is_some() {
            (&self.wall_p_eff, &self.wall_q_eff)
        } else {
            (&self.walls.p, &self.walls.q)
        };
        self.builder.build_walls(
            &p.position,
            &p.radius,
            wall_p,
            wall_q,
            self.walls.any_arc.then_some(&self.walls.arc[..]),
            cut,
            &mut self.wall_contacts,
            self.pool.as_ref(),
        );
        if self.held > 0 {
            // Held discs never touch each other or a wall: those candidates are dropped.
            let kind = &self.particles.kind;
            let held = |i: usize, j: usize| kind[i].is_held() && kind[j].is_held();
            self.pairs.drop_pairs(held);
            self.images.drop_pairs(held);
            self.wall_contacts.drop_discs(|i| kind[i].is_held());
        }
        self.x_build.clear();
        self.x_build.extend_from_slice(&self.particles.position);
        self.build_box = None;
        self.wall_p_build.clear();
        let (wall_p, wall_q) = if self.boundary.is_some() {
            (&self.wall_p_eff, &self.wall_q_eff)
        } else {
            (&self.walls.p, &self.walls.q)
        };
        self.wall_p_build.extend_from_slice(wall_p);
        self.wall_q_build.clear();
        self.wall_q_build.extend_from_slice(wall_q);
        if self.walls.any_arc {
            for (k, arc) in self.walls.arc.iter().enumerate() {
                if let Some(arc) = arc {
                    (self.wall_p_build[k], self.wall_q_build[k]) = (arc.centre, arc.p);
                }
            }
        }
        self.max_disp2 = 0.0;
        if self.needs_rebuild {
            // The disc set may have changed (set-up, sources, sinks, restore).
            self.uniform = self.uniform_coeffs();
            self.alike = self.all_alike();
            self.held_alike = self.held_alike();
            self.pair_class = self.general_class();
        }
        self.needs_rebuild = false;
        self.builds += 1;
        Ok(())
    }

    /// Sorts the discs by cell (for locality), keeping every contact's history.
    fn reorder_by_cell(&mut self, skin: f64) {
        let Some(mut order) =
            self.builder
                .cell_order(&self.particles.position, &self.particles.radius, skin)
        else {
            return;
        };
        if self.held > 0 {
            // Held discs stay numbered last (see `number_held_last`).
            order = self.held_last(order);
        }
        self.apply_order(&order);
    }

    /// Renumbers the discs: new disc k is old disc `order[k]`; every contact's history kept.
    fn apply_order(&mut self, order: &[u32]) {
        if order.iter().enumerate().all(|(k, &o)| k as u32 == o) {
            return;
        }
        let mut map = vec![0u32; order.len()];
        for (new, &old) in order.iter().enumerate() {
            map[old as usize] = new as u32;
        }
        self.particles.permute(order);
        self.pairs.remap(&map, order.len());
        self.wall_contacts.remap(&map, order.len());
        self.images.remap(&map);
    }

    /// The disc–disc coefficients when every pair has the same: all discs of one material and,
    /// unless the damping is β alone, of one mass (monodisperse). Then the contact law needs no
    /// table look-up and no √m_eff per pair. O(N); called when the disc set changes.
    fn uniform_coeffs(&self) -> Option<ContactCoeffs> {
        let p = &self.particles;
        let (&mat, &m) = (p.material.first()?, p.mass.first()?);
        let pc = self.materials.pair(mat as usize, mat as usize);
        let same_mass = || p.mass.iter().all(|&x| x == m);
        // A held disc's contacts see the free disc's mass alone, so with ζ they differ.
        let held = || p.inv_mass.contains(&0.0);
        if p.material.iter().any(|&x| x != mat)
            || (pc.zeta_factor != 0.0 && (!same_mass() || held()))
        {
            return None;
        }
        let beta = if pc.zeta_factor == 0.0 {
            pc.beta
        } else {
            pc.beta_for(0.5 * m)
        };
        Some(pc.with_beta(beta))
    }

    /// The one disc–disc pair class when every disc has one material, with its effective
    /// bodies when, besides, the discs are all alike (one radius, mass and inertia). O(N);
    /// called when the disc set changes.
    fn general_class(&self) -> Option<PairClass> {
        let p = &self.particles;
        let &mat = p.material.first()?;
        if p.material.iter().any(|&m| m != mat) {
            return None;
        }
        let (pc, pm) = (
            *self.materials.pair(mat as usize, mat as usize),
            *self.materials.pair_model(mat as usize, mat as usize),
        );
        let alike = p.radius.iter().all(|&r| r == p.radius[0])
            && p.mass.iter().all(|&m| m == p.mass[0])
            && p.inv_inertia.iter().all(|&i| i == p.inv_inertia[0]);
        let bodies = alike.then(|| alike_bodies(p.radius[0], p.mass[0], p.inv_inertia[0]));
        Some(PairClass {
            pc,
            pm,
            bodies,
            reach: bodies.map_or(0.0, |b| pm.reach(b.r_eff)),
        })
    }

    /// Whether the coefficients are shared and every disc has the radius, mass and inertia of
    /// the first: the sweep then reads these once. O(N); called when the disc set changes.
    fn all_alike(&self) -> bool {
        let p = &self.particles;
        self.uniform.is_some()
            && p.radius.iter().all(|&r| r == p.radius[0])
            && p.mass.iter().all(|&m| m == p.mass[0])
            && p.inv_mass.iter().all(|&m| m == p.inv_mass[0])
            && p.inv_inertia.iter().all(|&i| i == p.inv_inertia[0])
    }

    /// With held discs numbered after every free one, when the discs share one material and
    /// radius and the free ones one mass and inertia: the coefficients of two free discs (as
    /// [`Self::uniform_coeffs`] gives them without held discs) and the held discs'
    /// [`HeldLast`] (a free–held pair's β sees the free disc's mass alone, as the general
    /// sweep's `reduced_mass`). Not in a Lees–Edwards cell, where the skin test measures held
    /// discs from the affine flow too. O(N); called when the disc set changes.
    fn held_alike(&self) -> Option<(ContactCoeffs, HeldLast)> {
        if self.held == 0 || self.boundary.is_some_and(|b| b.sheared()) {
            return None;
        }
        let p = &self.particles;
        let from = p.len() - self.held;
        if from == 0 || !self.held_numbered_last() {
            return None;
        }
        let (mat, r, m) = (p.material[0], p.radius[0], p.mass[0]);
        let (inv_m, inv_i) = (p.inv_mass[0], p.inv_inertia[0]);
        let alike = (0..p.len()).all(|i| {
            p.material[i] == mat
                && p.radius[i] == r
                && (i >= from
                    || (p.mass[i] == m && p.inv_mass[i] == inv_m && p.inv_inertia[i] == inv_i))
        });
        if !alike {
            return None;
        }
        let pc = self.materials.pair(mat as usize, mat as usize);
        let (free, held) = if pc.zeta_factor == 0.0 {
            (pc.beta, pc.beta)
        } else {
            (pc.beta_for(0.5 * m), pc.beta_for(m))
        };
        let coeffs = pc.with_beta(held);
        Some((pc.with_beta(free), HeldLast { from, coeffs }))
    }

    /// Numbers the held discs after every free disc (order kept within each), keeping every
    /// contact's history, so that the monodisperse compilation can serve them ([`HeldLast`]).
    fn number_held_last(&mut self) {
        if !self.held_numbered_last() {
            let order = self.held_last((0..self.particles.len() as u32).collect());
            self.apply_order(&order);
        }
    }

    /// `order` (disc indices) with the held discs moved after the free ones, each kept in
    /// its order.
    fn held_last(&self, order: Vec<u32>) -> Vec<u32> {
        let kind = &self.particles.kind;
        let (mut free, held): (Vec<u32>, Vec<u32>) = order
            .into_iter()
            .partition(|&i| !kind[i as usize].is_held());
        free.extend(held);
        free
    }

    /// Whether the held discs are exactly the last `self.held`.
    fn held_numbered_last(&self) -> bool {
        let kind = &self.particles.kind;
        let from = kind.len() - self.held;
        (0..kind.len()).all(|i| kind[i].is_held() == (i >= from))
    }

    /// The cut of the `n` discs into blocks for this build and thread count (made again only
    /// when these change); returns the number of chunks.
    fn update_plan(&mut self, n: usize) -> usize {
        let n_chunks = n.div_ceil(DISC_CHUNK);
        let (blocks, shrink) = match &self.pool {
            Some(pool) if n_chunks >= MIN_PARALLEL_CHUNKS => {
                (BLOCKS_PER_THREAD * pool.count(), BLOCK_SHRINK)
            }
            _ => (1, 1.0),
        };
        let key = (self.builds, n, blocks);
        if self.plan_key != Some(key) {
            let p = &self.particles;
            let (first, j) = (&self.pairs.first, &self.pairs.j);
            let work = if blocks > 1 {
                chunk_work(first, j, &p.position, &p.radius, self.pool.as_ref())
            } else {
                vec![0; n_chunks + 1]
            };
            self.plan = plan_blocks(first, j, n, blocks, shrink, &work);
            self.plan_key = Some(key);
            let r_min = self
                .particles
                .radius
                .iter()
                .fold(f64::INFINITY, |a, &r| a.min(r));
            self.overlap_floor = self.params.max_overlap_ratio * r_min;
        }
        n_chunks
    }

    /// Contact law, force sums and leapfrog in one sweep over the discs (see [`crate::sweep`]).
    /// Returns the sums over the pairs, the wall candidates and the discs.
    fn sweep(&mut self, law: LawOptions, want: bool) -> (ChunkStats, ChunkStats, ChunkStats) {
        let n = self.particles.len();
        if n == 0 {
            self.max_disp2 = 0.0;
            return Default::default();
        }
        if self.acc.len() != n {
            self.acc.clear();
            self.acc.resize(n, Acc::default());
        }
        if self.external.is_active() {
            self.external.preload(&self.particles, &mut self.acc);
        }
        let n_chunks = self.update_plan(n);
        // In a Lees–Edwards cell the skin test measures displacements from the affine flow
        // (γ̇ (y − y_mid) t, 0): the positions of the last build carried along it to t_{N+1}
        // (one pass over the discs, sheared cells only; the open path reads `x_build`).
        if let Some(b) = self.boundary.filter(|b| b.sheared()) {
            let a = b.shear_rate * ((self.step + 1 - self.build_step) as f64 * self.params.dt);
            let y_mid = 0.5 * (b.lo.y + b.hi.y);
            self.x_affine.clear();
            self.x_affine.extend(
                self.x_build
                    .iter()
                    .map(|x| Vec2::new(x.x + a * (x.y - y_mid), x.y)),
            );
        }
        if self.general {
            return self.sweep_general(law, want, n_chunks);
        }
        let (keep, kick) = integrate::factors(self.params.global_damping, self.params.dt);
        let offset = self.image_offset();
        let (x_build, wall_p, wall_q) = sweep_frame(
            self.boundary.as_ref(),
            &self.x_build,
            &self.x_affine,
            (&self.wall_p_eff, &self.wall_q_eff),
            &self.walls,
        );
        let p = &mut self.particles;
        // All alike, or all alike but the held discs (numbered last: disc 0 is free).
        let held_alike = self.held_alike.filter(|_| self.mono_path && !self.alike);
        let mono = (self.alike && self.mono_path || held_alike.is_some())
            .then(|| first_disc_mono(p, kick, self.params.gravity));
        let wc = &mut self.wall_contacts;
        let inp = SweepInput {
            radius: &p.radius,
            mass: &p.mass,
            inv_mass: &p.inv_mass,
            inv_inertia: &p.inv_inertia,
            material: &p.material,
            x_build,
            first: &self.pairs.first,
            j: &self.pairs.j,
            wall_first: &wc.first,
            wall: &wc.wall,
            wall_side: &wc.side,
            wall_p,
            wall_q,
            wall_velocity: &self.walls.velocity,
            wall_omega: &self.walls.omega,
            wall_centre: &self.walls.centre,
            wall_material: &self.walls.material,
            wall_arc: &self.walls.arc,
            arcs: self.walls.any_arc,
            table: &self.materials,
            law,
            overlap_limit: self.params.max_overlap_ratio,
            overlap_floor: self.overlap_floor,
            uniform: held_alike.map_or(self.uniform, |h| Some(h.0)),
            mono,
            held: held_alike.map(|h| h.1),
            lanes: false,
            gravity: self.params.gravity,
            keep,
            kick,
            dt: self.params.dt,
        };
        let incremental = self.pairs.incremental;
        let kernels = self.kernels;
        let lanes_apply = kernels == Kernels::Avx512 && inp.mono.is_some() && !incremental && !want;
        let inp = SweepInput {
            lanes: lanes_apply && self.tuner.next(self.lanes),
            ..inp
        };
        // Pairs across a periodic seam first: their forces start the discs' sums.
        let mut image_stats = ChunkStats::default();
        if let Some(b) = &self.boundary {
            let d = ImageInput::new(p, b, offset);
            image_pairs(
                &inp,
                &d,
                &mut self.images,
                &mut self.acc,
                want,
                &mut image_stats,
            );
        }
        // The cross pairs of every block but the last. When each block's pairs reach only the
        // next block (their accumulators are then disjoint), they are tasks of the blocks'
        // parallel region (`pipelined_sweep`); else they are computed first, in block order.
        let cross_plan = &self.plan[..self.plan.len() - 1];
        let (n_cross, pipelined) =
            plan_cuts(&self.plan, self.pool.is_some(), &mut self.cross_starts);
        self.cross_overlap.clear();
        self.cross_overlap.resize(n_cross, 0.0);
        let first = &self.pairs.first;
        let pool = self.pool.as_ref().filter(|_| self.plan.len() > 1);
        let started = Instant::now();
        if !pipelined {
            let read = CrossRead::whole(&p.position, &p.velocity, &p.omega);
            for (b, &at) in cross_plan.iter().zip(&self.cross_starts) {
                let r = first[b.cross_from] as usize..first[b.discs.end] as usize;
                let f_n = if incremental {
                    &mut self.pairs.f_n[r.clone()]
                } else {
                    &mut []
                };
                let block = CrossBlock {
                    plan: b,
                    pair_at: r.start,
                    pairs: &mut self.pairs.state[r],
                    pair_f_n: f_n,
                    acc: &mut self.acc[b.discs.end..],
                    overlap: &mut self.cross_overlap[at..at + b.cross_pairs],
                };
                cross_pairs(&inp, &read, block, kernels);
            }
        }
        self.stats.clear();
        self.stats.resize(n_chunks, SweepStats::default());
        let (mut x, mut v) = (&mut p.position[..], &mut p.velocity[..]);
        let (mut theta, mut omega) = (&mut p.theta[..], &mut p.omega[..]);
        let mut acc = &mut self.acc[..];
        let (mut pairs, mut pair_f_n) = (&mut self.pairs.state[..], &mut self.pairs.f_n[..]);
        let (mut walls, mut wall_f_n) = (&mut wc.state[..], &mut wc.f_n[..]);
        let mut stats = &mut self.stats[..];
        let mut overlaps = &mut self.cross_overlap[..];
        let mut work = Vec::with_capacity(self.plan.len());
        for plan in &self.plan {
            let d = plan.discs.clone();
            let n_pairs = (inp.first[d.end] - inp.first[d.start]) as usize;
            let n_walls = (inp.wall_first[d.end] - inp.wall_first[d.start]) as usize;
            work.push(BlockMut {
                plan: plan.clone(),
                x: take_front(&mut x, d.len()),
                v: take_front(&mut v, d.len()),
                theta: take_front(&mut theta, d.len()),
                omega: take_front(&mut omega, d.len()),
                acc: take_front(&mut acc, d.len()),
                pairs: take_front(&mut pairs, n_pairs),
                pair_f_n: take_front(&mut pair_f_n, if incremental { n_pairs } else { 0 }),
                walls: take_front(&mut walls, n_walls),
                wall_f_n: take_front(&mut wall_f_n, if incremental { n_walls } else { 0 }),
                cross_overlap: take_front(&mut overlaps, plan.cross_pairs),
                stats: take_front(&mut stats, d.len().div_ceil(DISC_CHUNK)),
            });
        }
        match pool {
            Some(pool) if pipelined => {
                let inp = &inp;
                let cut = |a: &mut BlockMut, b: &mut BlockMut| {
                    let (at, at_b) = (a.plan.discs.start, b.plan.discs.start);
                    let read = CrossRead::blocks(
                        DiscView::new(a.x, a.v, a.omega, at),
                        DiscView::new(b.x, b.v, b.omega, at_b),
                    );
                    let cut = CrossBlock {
                        plan: &a.plan,
                        pairs: a.pairs,
                        pair_at: inp.first[a.plan.discs.start] as usize,
                        pair_f_n: a.pair_f_n,
                        acc: b.acc,
                        overlap: a.cross_overlap,
                    };
                    cross_pairs(inp, &read, cut, kernels);
                };
                pipelined_sweep(pool, work, cut, |b| sweep_block(inp, b, want, kernels));
                self.pipelined_sweeps += 1;
            }
            Some(pool) => {
                // Each block is taken once, so its slot is full and its lock free.
                let slots: Vec<Mutex<Option<BlockMut>>> =
                    work.into_iter().map(|b| Mutex::new(Some(b))).collect();
                pool.run(slots.len(), |k| {
                    let block = slots[k].lock().ok().and_then(|mut b| b.take());
                    if let Some(b) = block {
                        sweep_block(&inp, b, want, kernels);
                    }
                });
            }
            None => work
                .into_iter()
                .for_each(|b| sweep_block(&inp, b, want, kernels)),
        }
        if lanes_apply {
            let seconds = started.elapsed().as_secs_f64();
            self.tuner.record(self.lanes, inp.lanes, seconds);
        }
        let mut total = SweepStats {
            pairs: image_stats,
            ..SweepStats::default()
        };
        for s in &self.stats {
            total.pairs = total.pairs.merge(&s.pairs);
            total.walls = total.walls.merge(&s.walls);
            total.discs = total.discs.merge(&s.discs);
        }
        self.max_disp2 = total.discs.max_disp2;
        (total.pairs, total.walls, total.discs)
    }

    /// The general sweep ([`crate::sweep_general`]) for any contact models, in blocks on the
    /// pool's threads as the fast sweep (the same bits for any thread count).
    fn sweep_general(
        &mut self,
        law: LawOptions,
        want: bool,
        n_chunks: usize,
    ) -> (ChunkStats, ChunkStats, ChunkStats) {
        let n = self.particles.len();
        if self.acc_torque.len() != n {
            self.acc_torque.clear();
            self.acc_torque.resize(n, 0.0);
        }
        let (keep, kick) = integrate::factors(self.params.global_damping, self.params.dt);
        let offset = self.image_offset();
        // Which candidates may hold records (kept by the last general step, else made anew).
        let pl = &mut self.pairs;
        pl.live.refresh(&pl.state, &pl.model, self.step);
        let (x_build, wall_p, wall_q) = sweep_frame(
            self.boundary.as_ref(),
            &self.x_build,
            &self.x_affine,
            (&self.wall_p_eff, &self.wall_q_eff),
            &self.walls,
        );
        let p = &mut self.particles;
        let class = self.pair_class.as_ref();
        // All alike (free, one radius, mass, inertia, material): the shared values.
        let mono =
            (self.alike && self.mono_path).then(|| first_disc_mono(p, kick, self.params.gravity));
        let wc = &mut self.wall_contacts;
        let inp = SweepInput {
            radius: &p.radius,
            mass: &p.mass,
            inv_mass: &p.inv_mass,
            inv_inertia: &p.inv_inertia,
            material: &p.material,
            x_build,
            first: &self.pairs.first,
            j: &self.pairs.j,
            wall_first: &wc.first,
            wall: &wc.wall,
            wall_side: &wc.side,
            wall_p,
            wall_q,
            wall_velocity: &self.walls.velocity,
            wall_omega: &self.walls.omega,
            wall_centre: &self.walls.centre,
            wall_material: &self.walls.material,
            wall_arc: &self.walls.arc,
            arcs: self.walls.any_arc,
            table: &self.materials,
            law,
            overlap_limit: self.params.max_overlap_ratio,
            overlap_floor: 0.0,
            uniform: None,
            mono,
            held: None,
            lanes: false,
            gravity: self.params.gravity,
            keep,
            kick,
            dt: self.params.dt,
        };
        // Pairs across a periodic seam first: their forces and pure torques start the sums.
        let mut image_stats = ChunkStats::default();
        if let Some(b) = &self.boundary {
            let d = ImageInput::new(p, b, offset);
            let acc = (&mut self.acc[..], &mut self.acc_torque[..]);
            image_pairs_general(&inp, &d, &mut self.images, acc, want, &mut image_stats);
        }
        // The cross pairs of every block but the last: tasks of the blocks' region when each
        // block's pairs reach only the next (`pipelined_sweep`), else first, in block order.
        let cross_plan = &self.plan[..self.plan.len() - 1];
        let (n_cross, pipelined) =
            plan_cuts(&self.plan, self.pool.is_some(), &mut self.cross_starts);
        self.cross_general.clear();
        self.cross_general.resize(n_cross, None);
        let first = &self.pairs.first;
        let pool = self.pool.as_ref().filter(|_| self.plan.len() > 1);
        let kernels = self.kernels;
        if !pipelined {
            let read = CrossRead::whole(&p.position, &p.velocity, &p.omega);
            let live = self.pairs.live.flags_mut();
            for (b, &at) in cross_plan.iter().zip(&self.cross_starts) {
                let r = first[b.cross_from] as usize..first[b.discs.end] as usize;
                let block = GeneralCrossBlock {
                    plan: b,
                    pair_at: r.start,
                    pairs: &mut self.pairs.state[r.clone()],
                    pair_model: &mut self.pairs.model[r.clone()],
                    pair_live: &mut live[r],
                    acc: &mut self.acc[b.discs.end..],
                    acc_torque: &mut self.acc_torque[b.discs.end..],
                    out: &mut self.cross_general[at..at + b.cross_pairs],
                };
                cross_block_general(&inp, class, &read, block, want, kernels);
            }
        }
        self.stats.clear();
        self.stats.resize(n_chunks, SweepStats::default());
        let (mut x, mut v) = (&mut p.position[..], &mut p.velocity[..]);
        let (mut theta, mut omega) = (&mut p.theta[..], &mut p.omega[..]);
        let (mut acc, mut acc_torque) = (&mut self.acc[..], &mut self.acc_torque[..]);
        let (mut pairs, mut pair_model) = (&mut self.pairs.state[..], &mut self.pairs.model[..]);
        let mut pair_live = self.pairs.live.flags_mut();
        let (mut walls, mut wall_model) = (&mut wc.state[..], &mut wc.model[..]);
        let mut stats = &mut self.stats[..];
        let mut crosses = &mut self.cross_general[..];
        let mut work = Vec::with_capacity(self.plan.len());
        for plan in &self.plan {
            let d = plan.discs.clone();
            let n_pairs = (inp.first[d.end] - inp.first[d.start]) as usize;
            let n_walls = (inp.wall_first[d.end] - inp.wall_first[d.start]) as usize;
            work.push(GeneralBlock {
                plan: plan.clone(),
                x: take_front(&mut x, d.len()),
                v: take_front(&mut v, d.len()),
                theta: take_front(&mut theta, d.len()),
                omega: take_front(&mut omega, d.len()),
                acc: take_front(&mut acc, d.len()),
                acc_torque: take_front(&mut acc_torque, d.len()),
                pairs: take_front(&mut pairs, n_pairs),
                pair_model: take_front(&mut pair_model, n_pairs),
                pair_live: take_front(&mut pair_live, n_pairs),
                walls: take_front(&mut walls, n_walls),
                wall_model: take_front(&mut wall_model, n_walls),
                cross: take_front(&mut crosses, plan.cross_pairs),
                stats: take_front(&mut stats, d.len().div_ceil(DISC_CHUNK)),
            });
        }
        match pool {
            Some(pool) if pipelined => {
                let inp = &inp;
                let cut = |a: &mut GeneralBlock, b: &mut GeneralBlock| {
                    let (at, at_b) = (a.plan.discs.start, b.plan.discs.start);
                    let read = CrossRead::blocks(
                        DiscView::new(a.x, a.v, a.omega, at),
                        DiscView::new(b.x, b.v, b.omega, at_b),
                    );
                    let cut = GeneralCrossBlock {
                        plan: &a.plan,
                        pair_at: inp.first[a.plan.discs.start] as usize,
                        pairs: a.pairs,
                        pair_model: a.pair_model,
                        pair_live: a.pair_live,
                        acc: b.acc,
                        acc_torque: b.acc_torque,
                        out: a.cross,
                    };
                    cross_block_general(inp, class, &read, cut, want, kernels);
                };
                let block = |b| sweep_general_block(inp, class, b, want, kernels);
                pipelined_sweep(pool, work, cut, block);
                self.pipelined_sweeps += 1;
            }
            Some(pool) => {
                // Each block is taken once, so its slot is full and its lock free.
                let slots: Vec<Mutex<Option<GeneralBlock>>> =
                    work.into_iter().map(|b| Mutex::new(Some(b))).collect();
                pool.run(slots.len(), |k| {
                    let block = slots[k].lock().ok().and_then(|mut b| b.take());
                    if let Some(b) = block {
                        sweep_general_block(&inp, class, b, want, kernels);
                    }
                });
            }
            None => work
                .into_iter()
                .for_each(|b| sweep_general_block(&inp, class, b, want, kernels)),
        }
        let mut total = SweepStats {
            pairs: image_stats,
            ..SweepStats::default()
        };
        for s in &self.stats {
            total.pairs = total.pairs.merge(&s.pairs);
            total.walls = total.walls.merge(&s.walls);
            total.discs = total.discs.merge(&s.discs);
        }
        self.max_disp2 = total.discs.max_disp2;
        // The flags are kept for the records as this sweep left them: valid for the next step
        // if it comes through here too.
        self.pairs.live.stamp(self.step + 1);
        (total.pairs, total.walls, total.discs)
    }

    fn sum_wall_forces(&mut self) {
        for f in &mut self.walls.force {
            *f = Vec2::ZERO;
        }
        let wc = &self.wall_contacts;
        for (s, &w) in wc.state.iter().zip(&wc.wall) {
            self.walls.force[w as usize] -= s.force;
        }
        if self.walls.any_arc {
            self.sum_arc_torques();
        }
    }

    /// The torque (N·m) on each arc wall about its centre. Within the span the normal force
    /// is radial, so only the tangential force F_s + D_s acts, at arm R: τ = −R (F_s + D_s) for
    /// a disc inside the circle (e × t = −1 with e the outward radius), +R (F_s + D_s) outside.
    /// At an end point P the whole force acts there: τ = (P − C) × F.
    fn sum_arc_torques(&mut self) {
        let walls = &mut self.walls;
        for t in &mut walls.torque {
            *t = 0.0;
        }
        let wc = &self.wall_contacts;
        let x = &self.particles.position;
        for k in 0..wc.len() {
            let w = wc.wall[k] as usize;
            let (Some(arc), s) = (&walls.arc[w], &wc.state[k]) else {
                continue;
            };
            if s.force == Vec2::ZERO {
                continue;
            }
            let xi = x[wc.disc[k] as usize];
            walls.torque[w] += if arc.within(xi) {
                let inside = (xi - arc.centre).length() < arc.radius;
                if inside {
                    -arc.radius * s.f_t
                } else {
                    arc.radius * s.f_t
                }
            } else {
                (arc.closest_point(xi) - arc.centre).perp_dot(-s.force)
            };
        }
    }

    fn non_finite_diagnosis(&self) -> EngineError {
        let p = &self.particles;
        let bad: Vec<usize> = (0..p.len())
            .filter(|&i| {
                !(p.position[i].is_finite() && p.velocity[i].is_finite() && p.omega[i].is_finite())
            })
            .take(8)
            .collect();
        let ratio = self
            .critical_time_step()
            .map_or(f64::NAN, |c| self.params.dt / c);
        EngineError::BlowUp(Box::new(Diagnosis {
            kind: BlowUpKind::NonFinite,
            step: self.step,
            time: self.time(),
            disc_ids: bad.iter().map(|&i| p.id[i]).collect(),
            positions: bad.iter().map(|&i| p.position[i]).collect(),
            value: f64::NAN,
            advice: format!(
                "Likely cause: the time step is too large for the stiffness (Δt = {:.3e} s is {ratio:.3} of \
                 Δt_critical); try {}",
                self.params.dt,
                crate::diagnose::smaller_safety_factor(ratio)
            ),
        }))
    }

    fn diagnose(
        &self,
        pairs: &ChunkStats,
        walls: &ChunkStats,
        discs: &ChunkStats,
    ) -> Result<(), EngineError> {
        if !discs.finite_check.is_finite() {
            return Err(self.non_finite_diagnosis());
        }
        let limit = self.params.max_overlap_ratio;
        let worst = if pairs.max_overlap_ratio >= walls.max_overlap_ratio {
            pairs
        } else {
            walls
        };
        if worst.max_overlap_ratio > limit {
            let p = &self.particles;
            let i = worst.worst;
            let ratio = self
                .critical_time_step()
                .map_or(f64::NAN, |c| self.params.dt / c);
            let kind = if worst.max_overlap_ratio >= 1.0
                && walls.max_overlap_ratio >= pairs.max_overlap_ratio
            {
                BlowUpKind::ThroughWall
            } else {
                BlowUpKind::Overlap
            };
            return Err(EngineError::BlowUp(Box::new(Diagnosis {
                kind,
                step: self.step,
                time: self.time(),
                disc_ids: vec![p.id[i]],
                positions: vec![p.position[i]],
                value: worst.max_overlap_ratio,
                advice: format!(
                    "overlaps are limited to {limit} of the radius. Likely causes: stiffness too low for the \
                     load or the impact speed (raise k_n), or Δt too large (Δt = {:.3e} s is {ratio:.3} of \
                     Δt_critical; try {})",
                    self.params.dt,
                    crate::diagnose::smaller_safety_factor(ratio)
                ),
            })));
        }
        if let Some((i, w)) = walls.crossed {
            let p = &self.particles;
            let ratio = self
                .critical_time_step()
                .map_or(f64::NAN, |c| self.params.dt / c);
            return Err(EngineError::BlowUp(Box::new(Diagnosis {
                kind: BlowUpKind::ThroughWall,
                step: self.step,
                time: self.time(),
                disc_ids: vec![p.id[i]],
                positions: vec![p.position[i]],
                value: f64::NAN,
                advice: format!(
                    "disc {} crossed wall '{}'. Likely causes: the wall is too soft for the load or \
                     the impact speed (raise its k_n), or Δt is too large (Δt = {:.3e} s is {ratio:.3} \
                     of Δt_critical; try {})",
                    p.id[i],
                    self.walls.walls[w].name,
                    self.params.dt,
                    crate::diagnose::smaller_safety_factor(ratio)
                ),
            })));
        }
        let r_min = self.r_min;
        let step_len = discs.max_speed2.sqrt() * self.params.dt;
        if step_len > 0.5 * r_min {
            let p = &self.particles;
            let i = (0..p.len())
                .max_by(|&a, &b| {
                    let (va, vb) = (
                        p.velocity[a].length_squared(),
                        p.velocity[b].length_squared(),
                    );
                    va.total_cmp(&vb)
                })
                .unwrap_or(0);
            let ratio = self
                .critical_time_step()
                .map_or(f64::NAN, |c| self.params.dt / c);
            return Err(EngineError::BlowUp(Box::new(Diagnosis {
                kind: BlowUpKind::TooFast,
                step: self.step,
                time: self.time(),
                disc_ids: vec![p.id[i]],
                positions: vec![p.position[i]],
                value: step_len / r_min,
                advice: format!(
                    "speed {:.3e} m/s × Δt = {:.3e} m per step; a disc may tunnel through a wall or a \
                     disc. Reduce Δt (now {ratio:.3} of Δt_critical; try {}) or check the velocities \
                     of sources and walls",
                    p.velocity[i].length(),
                    step_len,
                    crate::diagnose::smaller_safety_factor(ratio)
                ),
            })));
        }
        // Every disc is within √max_disp2 of where it was at the last build: if that box grown
        // by it lies in the domain, no disc left; otherwise look at each.
        let inside = |d: &crate::math::Aabb| {
            let Some((lo, hi)) = self.build_box else {
                return false; // not computed: look at each disc
            };
            let m = Vec2::splat(discs.max_disp2.sqrt());
            match &self.boundary {
                // Along a periodic axis nothing can leave.
                Some(b) => !b.outside(lo - m) && !b.outside(hi + m),
                None => d.contains(lo - m) && d.contains(hi + m),
            }
        };
        let escaped = self
            .params
            .domain
            .filter(|d| !self.particles.is_empty() && !inside(d));
        if let Some(domain) = escaped {
            let out = |x: Vec2| match &self.boundary {
                Some(b) => b.outside(x),
                None => !domain.contains(x),
            };
            if let Some(i) = self.particles.position.iter().position(|&x| out(x)) {
                let p = &self.particles;
                return Err(EngineError::BlowUp(Box::new(Diagnosis {
                    kind: BlowUpKind::OutsideDomain,
                    step: self.step,
                    time: self.time(),
                    disc_ids: vec![p.id[i]],
                    positions: vec![p.position[i]],
                    value: f64::NAN,
                    advice: "a disc escaped the walls: check that the walls close the domain, or reduce Δt \
                             so that discs cannot cross a wall in one step"
                        .into(),
                })));
            }
        }
        Ok(())
    }

    /// Computes the bounding box of the positions at the last build (m) if it is not known
    /// and a domain is to be checked (O(N), once per change of `x_build`).
    fn update_build_box(&mut self) {
        if self.build_box.is_none() && self.params.domain.is_some() {
            self.build_box = Some(self.x_build.iter().fold(
                (Vec2::splat(f64::INFINITY), Vec2::splat(f64::NEG_INFINITY)),
                |(lo, hi), &x| (lo.min(x), hi.max(x)),
            ));
        }
    }

    fn apply_sinks(&mut self) {
        if self.sinks.is_empty() {
            return;
        }
        let p = &self.particles;
        let in_sink = |x: Vec2| self.sinks.iter().any(|s| s.region.contains(x));
        // Most steps remove nothing: look before allocating.
        if !p.position.iter().any(|&x| in_sink(x)) {
            return;
        }
        let mut keep = vec![true; p.len()];
        for (i, &x) in p.position.iter().enumerate() {
            if let Some(s) = self.sinks.iter_mut().find(|s| s.region.contains(x)) {
                s.removed += 1;
                // Held discs have a finite mass too (their inverse mass is 0): counted alike.
                s.mass_removed += p.mass[i];
                keep[i] = false;
            }
        }
        self.retain_discs(&keep);
    }

    /// Keeps the discs with `keep[i]` (sinks, scripts): the contacts of the others are
    /// renumbered with their history, and the next step rebuilds the neighbour lists.
    pub(crate) fn retain_discs(&mut self, keep: &[bool]) {
        let mut map = vec![u32::MAX; keep.len()];
        let mut n = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                map[i] = n;
                n += 1;
            }
        }
        self.particles.retain(keep);
        self.pairs.remap(&map, n as usize);
        self.wall_contacts.remap(&map, n as usize);
        self.images.remap(&map);
        self.x_build.clear();
        self.x_build.extend_from_slice(&self.particles.position);
        self.build_box = None;
        self.needs_rebuild = true;
    }

    fn apply_sources(&mut self) -> Result<(), EngineError> {
        for k in 0..self.sources.len() {
            if !self.source_owes(k) {
                continue;
            }
            while self.source_due(k) {
                let s = &self.sources[k];
                let mut rng = self.source_state[k].rng.clone();
                let mut placed = None;
                for _ in 0..s.attempts.max(1) {
                    match source_attempt(s, &mut rng) {
                        Some((c, r)) if self.spot_free(c, r) => {
                            placed = Some((c, r));
                            break;
                        }
                        _ => {}
                    }
                }
                self.source_state[k].rng = rng;
                let Some((c, r)) = placed else {
                    self.source_state[k].failed_attempts += 1;
                    break;
                };
                self.insert_source_disc(k, c, r, true)?;
            }
        }
        Ok(())
    }

    /// Whether source `k` is active at the end of the step just taken; if so adds what it owes
    /// for the step (and its initial batch the first time).
    fn source_owes(&mut self, k: usize) -> bool {
        let t = self.time();
        let s = &self.sources[k];
        if t < s.start || t >= s.end {
            return false;
        }
        let st = &mut self.source_state[k];
        if !st.started {
            st.started = true;
            st.owed += s.initial as f64;
        }
        st.owed += s.rate * self.params.dt;
        true
    }

    /// Whether source `k` owes a disc now and may still insert one.
    fn source_due(&self, k: usize) -> bool {
        let (s, st) = (&self.sources[k], &self.source_state[k]);
        st.owed >= 1.0 && s.max_count.is_none_or(|m| st.inserted < m)
    }

    /// Whether a disc of radius `r` (m) centred at `c` overlaps no disc of this world and no
    /// wall.
    fn spot_free(&self, c: Vec2, r: f64) -> bool {
        let t = self.time();
        let p = &self.particles;
        let (wall_p, wall_q) = self.wall_ends();
        let near = |a: Vec2, b: Vec2| match &self.boundary {
            Some(bd) => bd.nearest(a, b, bd.offset_at(t)),
            None => b - a,
        };
        is_free(
            c,
            r,
            &p.position,
            &p.radius,
            wall_p,
            wall_q,
            &self.walls.arc,
            near,
        )
    }

    /// Counts a disc of radius `r` (m) at `c` placed by source `k` and gives it the next id;
    /// with `keep` adds it to this world's discs (last), else only the count and the id change
    /// (a part of a distributed world whose disc another part keeps). Either way the next step
    /// rebuilds the lists.
    fn insert_source_disc(
        &mut self,
        k: usize,
        c: Vec2,
        r: f64,
        keep: bool,
    ) -> Result<(), EngineError> {
        let s = &self.sources[k];
        let d = DiscInit {
            position: c,
            velocity: s.velocity,
            omega: s.omega,
            radius: r,
            material: s.material,
        };
        let id = self.next_id;
        let Some(next) = self.next_id.checked_add(1) else {
            // The same rule as `add_disc`: ids are never reused.
            return Err(EngineError::InvalidInput(format!(
                "source '{}': more than 2^32 discs inserted over the run (disc ids would repeat)",
                s.name
            )));
        };
        let st = &mut self.source_state[k];
        st.owed -= 1.0;
        st.inserted += 1;
        self.next_id = next;
        self.needs_rebuild = true;
        if keep {
            let rho = self.materials.materials()[d.material].density;
            let (m, inertia) = self.params.mass_model.mass_inertia(d.radius, rho);
            self.particles.push(id, &d, m, inertia, DiscKind::Free);
            self.x_build.push(d.position);
            self.build_box = None;
            self.r_min = self.r_min.min(d.radius);
        }
        Ok(())
    }

    // ----- checkpoints ----------------------------------------------------------------------

    /// Copies out the complete state (see [`crate::state`]): with the materials their
    /// contact-model properties, the choice of sub-models and the `[[interactions]]`
    /// overrides (from which [`World::from_state`] resolves the same table), and with every
    /// contact its history slots.
    pub fn to_state(&self) -> WorldState {
        WorldState {
            params: self.params.clone(),
            materials: self.materials.materials().to_vec(),
            material_models: self.materials.models().to_vec(),
            choice: self.materials.choice(),
            interactions: self.materials.interactions().to_vec(),
            particles: self.particles.clone(),
            walls: self.walls.walls.clone(),
            pairs: self.pairs.clone(),
            wall_contacts: self.wall_contacts.clone(),
            sources: self.sources.clone(),
            source_state: self.source_state.clone(),
            sinks: self.sinks.clone(),
            step: self.step,
            next_id: self.next_id,
            x_build: self.x_build.clone(),
            wall_p_build: self.wall_p_build.clone(),
            wall_q_build: self.wall_q_build.clone(),
            max_disp2: self.max_disp2,
            needs_rebuild: self.needs_rebuild,
            builds: self.builds,
            images: self.images.clone(),
            build_step: self.build_step,
        }
    }

    /// Restores a world from [`World::to_state`]; the thread count may differ. Fails if the
    /// state is inconsistent (array lengths, indices).
    pub fn from_state(s: WorldState) -> Result<Self, EngineError> {
        let bad = |what: &str| EngineError::InvalidInput(format!("inconsistent state: {what}"));
        if s.material_models.len() != s.materials.len() {
            return Err(bad("contact-model properties of the materials"));
        }
        let materials = MaterialTable::with_models(
            s.materials,
            s.material_models,
            s.choice,
            &s.interactions,
            s.params.no_tension,
        )
        .map_err(EngineError::InvalidInput)?;
        let mut world = World::new(s.params, materials)?;
        let n = s.particles.len();
        let p = &s.particles;
        let lens = [
            p.position.len(),
            p.velocity.len(),
            p.theta.len(),
            p.omega.len(),
            p.radius.len(),
            p.mass.len(),
            p.inv_mass.len(),
            p.inv_inertia.len(),
            p.material.len(),
            p.kind.len(),
            s.x_build.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(bad("disc arrays of different lengths"));
        }
        if p.material
            .iter()
            .any(|&m| m as usize >= world.materials.len())
        {
            return Err(bad("disc material index out of range"));
        }
        // Discs inserted after the last step have no rows yet (the next step rebuilds); a world
        // that never stepped has no rows at all.
        let rows_ok =
            |first: &[u32]| first.len() == n + 1 || (s.needs_rebuild && (first.len() <= n + 1));
        let csr_ok = |first: &[u32], len: usize| {
            first.windows(2).all(|w| w[0] <= w[1])
                && first.first().is_none_or(|&f| f == 0)
                && first.last().map_or(len == 0, |&l| l as usize == len)
        };
        let rows = s.pairs.first.len().saturating_sub(1);
        let pairs_ok = rows_ok(&s.pairs.first)
            && s.pairs.j.len() == s.pairs.state.len()
            && csr_ok(&s.pairs.first, s.pairs.j.len())
            && s.pairs.j.iter().all(|&j| (j as usize) < rows);
        let wall_rows = s.wall_contacts.first.len().saturating_sub(1);
        let walls_ok = rows_ok(&s.wall_contacts.first)
            && s.wall_contacts.wall.len() == s.wall_contacts.state.len()
            && s.wall_contacts.disc.len() == s.wall_contacts.state.len()
            && csr_ok(&s.wall_contacts.first, s.wall_contacts.wall.len())
            && s.wall_contacts
                .wall
                .iter()
                .all(|&w| (w as usize) < s.walls.len())
            && s.wall_contacts
                .disc
                .iter()
                .all(|&d| (d as usize) < wall_rows);
        if !pairs_ok {
            return Err(bad("contact list"));
        }
        if !walls_ok {
            return Err(bad("wall contact list"));
        }
        if s.source_state.len() != s.sources.len()
            || s.wall_p_build.len() != s.walls.len()
            || s.wall_q_build.len() != s.walls.len()
        {
            return Err(bad("sources or walls"));
        }
        for src in &s.sources {
            world.check_source(src)?;
        }
        let driven_ok = p.kind.iter().all(|k| match k {
            DiscKind::Driven { wall, .. } => (*wall as usize) < s.walls.len(),
            _ => true,
        });
        if !driven_ok {
            return Err(bad("driven disc of a wall that does not exist"));
        }
        for w in s.walls {
            world.add_wall(w)?;
        }
        world.held = s.particles.held();
        world.driven = (s.particles.kind.iter())
            .filter(|k| matches!(k, DiscKind::Driven { .. }))
            .count();
        world.r_min = s.particles.min_radius();
        world.particles = s.particles;
        let incremental = world.pairs.incremental;
        let f_n_ok = |len: usize, f_n: &[f64]| {
            if incremental {
                f_n.len() == len
            } else {
                f_n.is_empty()
            }
        };
        if !f_n_ok(s.pairs.j.len(), &s.pairs.f_n)
            || !f_n_ok(s.wall_contacts.wall.len(), &s.wall_contacts.f_n)
            || s.wall_contacts.side.len() != s.wall_contacts.wall.len()
        {
            return Err(bad("normal-force history or wall sides"));
        }
        // The general models' history slots: one per candidate, or none (a state of a world
        // with the linear law, e.g. an import into one with other models: new contacts).
        let general = world.general;
        let slots = |len: usize, model: Vec<ModelState>| match model.len() {
            _ if !general => Ok(Vec::new()),
            0 => Ok(vec![ModelState::default(); len]),
            l if l == len => Ok(model),
            _ => Err(bad("contact-model history slots")),
        };
        let (pair_model, wall_model, image_model) = (
            slots(s.pairs.j.len(), s.pairs.model)?,
            slots(s.wall_contacts.wall.len(), s.wall_contacts.model)?,
            slots(s.images.i.len(), s.images.model)?,
        );
        world.pairs = PairList {
            incremental,
            general,
            model: pair_model,
            ..s.pairs
        };
        world.wall_contacts = WallContactList {
            incremental,
            general,
            model: wall_model,
            ..s.wall_contacts
        };
        world.sources = s.sources;
        world.source_state = s.source_state;
        world.sinks = s.sinks;
        world.step = s.step;
        world.next_id = s.next_id;
        world.x_build = s.x_build;
        world.build_box = None;
        world.wall_p_build = s.wall_p_build;
        world.wall_q_build = s.wall_q_build;
        world.max_disp2 = s.max_disp2;
        world.needs_rebuild = s.needs_rebuild;
        world.builds = s.builds;
        let images_ok = s.images.j.len() == s.images.i.len()
            && s.images.image.len() == s.images.i.len()
            && s.images.state.len() == s.images.i.len()
            && (s.images.f_n.is_empty() || s.images.f_n.len() == s.images.i.len())
            && s.images
                .i
                .iter()
                .zip(&s.images.j)
                .all(|(&a, &b)| a < b && (b as usize) < n);
        if !images_ok || (world.boundary.is_none() && !s.images.i.is_empty()) {
            return Err(bad("periodic image pairs"));
        }
        if s.build_step > s.step {
            return Err(bad("build step after the current step"));
        }
        world.images = ImagePairs {
            model: image_model,
            ..s.images
        };
        world.build_step = s.build_step;
        if let Some(b) = world.boundary {
            world.build_offset = b.offset_at(s.build_step as f64 * world.params.dt);
        }
        world.walls.move_to(world.time(), world.params.dt);
        world.update_wall_ends();
        world.uniform = world.uniform_coeffs();
        world.alike = world.all_alike();
        if general {
            // As the last build made them (the next build keeps pairs within this reach).
            world.reach = world.materials.reach(world.particles.max_radius());
            world.pair_class = world.general_class();
        }
        // The discs are those of the last build (any change since sets `needs_rebuild`).
        world.build_skin = world.skin();
        // Rounded as the build rounds it: 2 R_max + (skin + reach).
        world.build_reach = 2.0 * world.particles.max_radius() + (world.build_skin + world.reach);
        Ok(world)
    }

    // ----- reading the state --------------------------------------------------------------

    /// Per wall, the force (N) the free discs exerted in the last step on the discs the wall
    /// drives, and its torque (N·m) about the wall's centre of rotation (its start point for a
    /// translating wall); empty when no disc is driven.
    pub fn driven_forces(&self) -> (&[Vec2], &[f64]) {
        (&self.driven_force, &self.driven_torque)
    }

    /// Current time t_N = N Δt (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.params.dt
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// The run's parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The materials.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    /// The discs, in the engine's order: by cell (reordered now and then for locality) and,
    /// in a world of more than 1024 discs with held ones, held discs after every free one.
    /// Identify a disc by its `id`, not by its index.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// Mutable access to the discs' dynamic state (positions, velocities) for set-up code.
    /// Forces a neighbour-list rebuild.
    pub fn particles_mut(&mut self) -> &mut Particles {
        self.needs_rebuild = true;
        &mut self.particles
    }

    /// The walls, with the force each received in the last step.
    pub fn walls(&self) -> &Walls {
        &self.walls
    }

    /// The sources and their state.
    pub fn sources(&self) -> impl Iterator<Item = (&Source, &SourceState)> {
        self.sources.iter().zip(&self.source_state)
    }

    /// The sinks and their counts.
    pub fn sinks(&self) -> &[Sink] {
        &self.sinks
    }

    /// Disc–disc candidates and their history.
    pub fn pairs(&self) -> &PairList {
        &self.pairs
    }

    /// Disc–wall candidates and their history.
    pub fn wall_contacts(&self) -> &WallContactList {
        &self.wall_contacts
    }

    /// Disc–disc candidates across a periodic seam, with their images and history.
    pub fn images(&self) -> &ImagePairs {
        &self.images
    }

    /// The periodic cell, if an axis is periodic.
    pub fn boundary(&self) -> Option<&Boundary> {
        self.boundary.as_ref()
    }

    /// The Lees–Edwards offset s of the images at the current step (m); 0 without shear. It
    /// equals γ̇ L_y t modulo L_x up to rounding (see [`crate::boundary`]).
    pub fn lees_edwards_offset(&self) -> f64 {
        self.image_offset()
    }

    /// Number of neighbour-list builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Calls `f` for every contact touching at the current positions, with the force of the
    /// last step (computed at the positions one step earlier).
    pub fn for_each_contact(&self, mut f: impl FnMut(ContactView)) {
        let p = &self.particles;
        // Discs i and j, j seen at x_j + shift, if they touch.
        let pair = |i: usize, j: usize, shift: Vec2, force: Vec2, torque: f64| {
            let d = p.position[j] + shift - p.position[i];
            let dist = d.length();
            let overlap = p.radius[i] + p.radius[j] - dist;
            (overlap > 0.0 && dist > 0.0).then(|| {
                let e = d / dist;
                ContactView {
                    a: i,
                    b: Partner::Disc(j),
                    normal: e,
                    point: p.position[i] + e * p.radius[i],
                    overlap,
                    force,
                    torque,
                    shift,
                }
            })
        };
        // Discs inserted since the last step have no rows yet: they touch nothing.
        for i in 0..self.pairs.discs().min(p.len()) {
            for k in self.pairs.row(i) {
                let j = self.pairs.j[k] as usize;
                let torque = self.pairs.model.get(k).map_or(0.0, |h| h.torque);
                if let Some(v) = pair(i, j, Vec2::ZERO, self.pairs.state[k].force, torque) {
                    f(v);
                }
            }
        }
        if let Some(b) = &self.boundary {
            let s = self.image_offset();
            let im = &self.images;
            for k in 0..im.len() {
                let (i, j) = (im.i[k] as usize, im.j[k] as usize);
                if i >= p.len() || j >= p.len() {
                    continue;
                }
                let shift = b.shift(im.image[k], s);
                let torque = im.model.get(k).map_or(0.0, |h| h.torque);
                if let Some(v) = pair(i, j, shift, im.state[k].force, torque) {
                    f(v);
                }
            }
        }
        let wc = &self.wall_contacts;
        let (wall_p, wall_q) = self.wall_ends();
        for k in 0..wc.len() {
            let i = wc.disc[k] as usize;
            let w = wc.wall[k] as usize;
            if i >= p.len() {
                continue;
            }
            let c = match &self.walls.arc[w] {
                Some(arc) => arc.closest_point(p.position[i]),
                None => crate::contact::geometry::closest_point_on_segment(
                    p.position[i],
                    wall_p[w],
                    wall_q[w],
                ),
            };
            let d = c - p.position[i];
            let dist = d.length();
            let overlap = p.radius[i] - dist;
            if overlap > 0.0 && dist > 0.0 {
                let e = d / dist;
                f(ContactView {
                    a: i,
                    b: Partner::Wall(w),
                    normal: e,
                    point: p.position[i] + e * p.radius[i],
                    overlap,
                    force: wc.state[k].force,
                    torque: wc.model.get(k).map_or(0.0, |h| h.torque),
                    shift: Vec2::ZERO,
                });
            }
        }
    }
}

/// The shared values of the monodisperse sweeps, taken from disc 0 (free whenever they apply),
/// with the leapfrog factor `kick` and gravity `g` (m/s²).
fn first_disc_mono(p: &Particles, kick: f64, g: Vec2) -> Mono {
    Mono::new(
        p.radius[0],
        p.mass[0],
        p.inv_mass[0],
        p.inv_inertia[0],
        p.material[0],
        kick,
        g,
    )
}
