//! # dem2d-bench
//!
//! The standard benchmark cases, built in code so that dem2d and LAMMPS
//! (`bench/lammps/*.in`) run the same discs: the paper's contact law with k_n = 1e5 N/m,
//! k_s = 1.5e5 N/m, β = 2e-5 s (c_n = 2, c_s = 3 N·s/m), tan φ = 0.45 between discs and 0.17 on
//! walls, α = 0.1 1/s, Δt = 1.6e-5 s, g = 9.8 m/s²; monodisperse discs d = 8 mm, ρ = 2650 kg/m³,
//! sphere mass (m = 7.1042e-4 kg) with disc inertia ½mr² (LAMMPS `fix nve/sphere disc`).
//!
//! - `dense`: a touching hexagonal lattice at rest on the floor between two side walls;
//! - `settling`: the same lattice with spacing 1.1 d and a seeded jitter of ±0.04 d, falling
//!   into a bed;
//! - `flowing`: the dense block against the left wall of a box four times as wide, collapsing;
//! - `shear`: the dense lattice (rows rounded up to an even number) filling a doubly periodic
//!   Lees–Edwards cell sheared at γ̇ = 1 1/s from the linear profile, without walls, gravity or
//!   global damping: the cost of the periodic cell against the same packing in the dense box.

use dem2d_engine::*;
use std::time::Instant;

/// Disc diameter d (m).
pub const DIAMETER: f64 = 0.008;

/// A benchmark case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// Touching hexagonal lattice at rest under gravity.
    Dense,
    /// Loose jittered lattice settling into a bed.
    Settling,
    /// Collapsing column flowing along the floor.
    Flowing,
    /// The dense lattice in a sheared Lees–Edwards cell.
    Shear,
}

/// Shear rate of the `shear` case (1/s).
pub const SHEAR_RATE: f64 = 1.0;

impl std::str::FromStr for Case {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "dense" => Ok(Case::Dense),
            "settling" => Ok(Case::Settling),
            "flowing" => Ok(Case::Flowing),
            "shear" => Ok(Case::Shear),
            _ => Err(format!(
                "unknown case '{s}': allowed are dense, settling, flowing, shear"
            )),
        }
    }
}

impl Case {
    /// The case's name.
    pub fn name(&self) -> &'static str {
        match self {
            Case::Dense => "dense",
            Case::Settling => "settling",
            Case::Flowing => "flowing",
            Case::Shear => "shear",
        }
    }
}

/// Lattice size (discs per row, rows) for a requested disc count: the standard table for 1e4,
/// 1e5 and 1e6, a near-square lattice otherwise.
pub fn lattice_size(particles: usize) -> (usize, usize) {
    match particles {
        10_000 => (100, 100),
        100_000 => (400, 250),
        1_000_000 => (1000, 1000),
        n => {
            let nx = (n as f64).sqrt().ceil().max(1.0) as usize;
            (nx, n.div_ceil(nx))
        }
    }
}

/// The standard step count for a case and size.
pub fn default_steps(case: Case, particles: usize) -> u64 {
    match (case, particles) {
        (Case::Settling, n) if n <= 10_000 => 20_000,
        (Case::Settling, n) if n <= 100_000 => 2_000,
        (_, n) if n <= 10_000 => 10_000,
        (_, n) if n <= 100_000 => 1_000,
        (_, n) if n <= 1_000_000 => 200,
        _ => 20,
    }
}

/// The benchmark's materials: discs (index 0) and walls (index 1).
pub fn materials() -> MaterialTable {
    let disc = Material {
        name: "glass".into(),
        density: 2650.0,
        k_n: 1e5,
        k_s: 1.5e5,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Beta(2e-5),
    };
    let wall = Material {
        name: "wall".into(),
        friction: 0.17,
        ..disc.clone()
    };
    MaterialTable::new(vec![disc, wall]).expect("benchmark materials are valid")
}

/// Builds the world of `case` with about `particles` discs on `threads` threads.
pub fn build(
    case: Case,
    particles: usize,
    threads: usize,
    seed: u64,
) -> Result<World, EngineError> {
    build_with(case, particles, threads, seed, materials())
}

/// The benchmark's materials with Hertz–Mindlin contacts (and EPSD rolling resistance with
/// μ_r = 0.1 if `rolling`): E = 5e7 Pa and ν = 0.25, which make the largest Hertz stiffness
/// the critical time step allows for (at the overlap limit) the linear k_s, 1.5e5 N/m, so that
/// the same Δt = 1.6e-5 s runs; restitution 0.6 (the linear β = 2e-5 s gives e ≈ 0.58).
pub fn hertz_materials(rolling: bool) -> MaterialTable {
    let base = materials();
    let model = MaterialModel {
        youngs_modulus: Some(5e7),
        poisson_ratio: Some(0.25),
        restitution: Some(0.6),
        rolling_friction: rolling.then_some(0.1),
        ..MaterialModel::default()
    };
    let mut m = base.materials().to_vec();
    for x in &mut m {
        x.damping = Damping::Ratio(0.0);
    }
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        rolling: if rolling {
            RollingModel::Epsd
        } else {
            RollingModel::None
        },
        ..ModelChoice::default()
    };
    MaterialTable::with_models(m, vec![model; 2], choice, &[], true)
        .expect("benchmark materials are valid")
}

/// [`build`] with the materials `table` (discs of material 0, walls of material 1).
pub fn build_with(
    case: Case,
    particles: usize,
    threads: usize,
    seed: u64,
    table: MaterialTable,
) -> Result<World, EngineError> {
    let (nx, nrows) = lattice_size(particles);
    if case == Case::Shear {
        return build_shear(nx, nrows + nrows % 2, threads, seed, table);
    }
    let d = DIAMETER;
    let r = 0.5 * d;
    let s = if case == Case::Settling { 1.1 * d } else { d };
    let params = Params {
        dt: 1.6e-5,
        gravity: Vec2::new(0.0, -9.8),
        global_damping: 0.1,
        mass_model: MassModel::SphereMassDiscInertia,
        threads,
        seed,
        ..Params::default()
    };
    let mut world = World::new(params, table)?;
    let x_right = match case {
        Case::Flowing => 4.0 * (nx as f64 + 0.5) * s,
        _ => (nx as f64 + 0.5) * s,
    };
    let height = (nrows as f64 + 4.0) * s;
    world.add_wall(Wall::fixed(
        "floor",
        Vec2::new(0.0, 0.0),
        Vec2::new(x_right, 0.0),
        1,
    ))?;
    world.add_wall(Wall::fixed(
        "left",
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, height),
        1,
    ))?;
    world.add_wall(Wall::fixed(
        "right",
        Vec2::new(x_right, 0.0),
        Vec2::new(x_right, height),
        1,
    ))?;
    world.reserve_discs(nx * nrows);
    let mut rng = Rng::seed_from_u64(seed);
    let row_height = s * 3f64.sqrt() / 2.0;
    for j in 0..nrows {
        for i in 0..nx {
            let mut p = Vec2::new(
                0.5 * s + i as f64 * s + if j % 2 == 1 { 0.5 * s } else { 0.0 },
                0.5 * s + j as f64 * row_height,
            );
            if case == Case::Settling {
                p += Vec2::new(
                    rng.range(-0.04 * d, 0.04 * d),
                    rng.range(-0.04 * d, 0.04 * d),
                );
            }
            world.add_disc(DiscInit::at_rest(p, r, 0))?;
        }
    }
    Ok(world)
}

/// The `shear` case: `nx` × `nrows` (even) touching discs on the hexagonal lattice, which
/// tiles the periodic cell nx d × nrows d √3/2 exactly.
fn build_shear(
    nx: usize,
    nrows: usize,
    threads: usize,
    seed: u64,
    table: MaterialTable,
) -> Result<World, EngineError> {
    let d = DIAMETER;
    let row_height = d * 3f64.sqrt() / 2.0;
    let size = Vec2::new(nx as f64 * d, nrows as f64 * row_height);
    let params = Params {
        dt: 1.6e-5,
        gravity: Vec2::ZERO,
        global_damping: 0.0,
        mass_model: MassModel::SphereMassDiscInertia,
        threads,
        seed,
        domain: Some(Aabb::from_corners(Vec2::ZERO, size)),
        periodic: Periodicity {
            x: true,
            y: true,
            shear_rate: SHEAR_RATE,
        },
        ..Params::default()
    };
    let mut world = World::new(params, table)?;
    world.reserve_discs(nx * nrows);
    let y_mid = 0.5 * size.y;
    for j in 0..nrows {
        for i in 0..nx {
            let p = Vec2::new(
                0.25 * d + i as f64 * d + if j % 2 == 1 { 0.5 * d } else { 0.0 },
                0.5 * row_height + j as f64 * row_height,
            );
            let v = Vec2::new(SHEAR_RATE * (p.y - y_mid), 0.0);
            world.add_disc(DiscInit {
                velocity: v,
                ..DiscInit::at_rest(p, 0.5 * d, 0)
            })?;
        }
    }
    Ok(world)
}

/// What a benchmark run measured.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// Case name.
    pub case: &'static str,
    /// Contact model ([`Model::name`]).
    pub model: &'static str,
    /// Discs.
    pub particles: usize,
    /// Threads (of each rank).
    pub threads: usize,
    /// Ranks (MPI processes; 1 without MPI).
    pub ranks: usize,
    /// Steps timed.
    pub steps: u64,
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    /// Particle-steps per second, all threads of all ranks.
    pub particle_steps_per_second: f64,
    /// CPU time of the timed steps, all threads (s), if the OS reports it: on a machine
    /// shared with other jobs, the figure to set against LAMMPS's loop time × its "% CPU use".
    pub cpu_seconds: Option<f64>,
    /// Translational kinetic energy at the end (J).
    pub kinetic_energy: f64,
    /// Disc–disc contacts at the end.
    pub contacts: usize,
    /// Disc–wall contacts at the end.
    pub wall_contacts: usize,
    /// Largest x of a disc centre at the end (m): the runout of the flowing case.
    pub runout: f64,
    /// Neighbour-list builds during the run.
    pub builds: u64,
    /// Peak resident memory of the process (bytes), if the OS reports it.
    pub peak_rss: Option<u64>,
    /// Which compilation of the sweep ran: "avx512", "avx2" or "portable".
    pub kernels: &'static str,
    /// Whether the sweep for discs all alike ran (else the general one).
    pub monodisperse: bool,
    /// Sweeps (of `steps`, and the untimed first) that computed the law in AVX-512 lanes.
    pub lane_sweeps: u64,
    /// FNV-1a hash of the bits of every disc's position, velocity, angle and angular velocity
    /// at the end: two runs with equal hashes ended in bit-identical states.
    pub state_hash: u64,
    /// The cell's mean stress σ_xx, σ_xy, σ_yy at the end (N/m, tension positive: contact
    /// virial plus the kinetic part about the imposed profile, [`World::cell_stress`]); only
    /// for a case with a domain box (`shear`).
    pub stress: Option<[f64; 3]>,
    /// Granular temperature at the end, ⟨|v − u(y)|²⟩/2 per disc (m²/s²).
    pub granular_temperature: f64,
}

/// FNV-1a over the bits of the discs' state (see [`BenchReport::state_hash`]).
pub fn state_hash(p: &dem2d_engine::Particles) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for i in 0..p.len() {
        let (x, v) = (p.position[i], p.velocity[i]);
        for c in [x.x, x.y, v.x, v.y, p.theta[i], p.omega[i]] {
            eat(c);
        }
    }
    h
}

/// Runs `steps` steps (the standard count if `None`) of `case` and times them. Set-up (building
/// the discs, the first neighbour-list build and force computation) is not timed.
pub fn run(
    case: Case,
    particles: usize,
    threads: usize,
    steps: Option<u64>,
) -> Result<BenchReport, String> {
    run_with(case, particles, threads, steps, &Sweep::default())
}

/// Which of the sweep's compilations a benchmark may use; all give the same bits, only the
/// speed differs.
#[derive(Debug, Clone, Copy)]
pub struct Sweep {
    /// The instruction set ([`World::set_kernels`]; default the widest the CPU has).
    pub kernels: Kernels,
    /// Whether the sweep for discs all alike may run ([`World::set_monodisperse_path`]).
    pub monodisperse: bool,
    /// Whether the law may run in AVX-512 lanes ([`World::set_lanes`]).
    pub lanes: Lanes,
}

impl Default for Sweep {
    fn default() -> Self {
        Self {
            kernels: Kernels::best(),
            monodisperse: true,
            lanes: Lanes::Auto,
        }
    }
}

/// The contact model a benchmark case runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Model {
    /// The paper's linear law ([`materials`]), on the fast sweep.
    #[default]
    Linear,
    /// Hertz–Mindlin with restitution ([`hertz_materials`] without rolling).
    HertzMindlin,
    /// Hertz–Mindlin with EPSD rolling resistance ([`hertz_materials`] with rolling).
    HertzMindlinEpsd,
}

impl Model {
    /// The case's materials with this model.
    pub fn materials(self) -> MaterialTable {
        match self {
            Model::Linear => materials(),
            Model::HertzMindlin => hertz_materials(false),
            Model::HertzMindlinEpsd => hertz_materials(true),
        }
    }

    /// The model's name in `dem2d bench --model`.
    pub fn name(self) -> &'static str {
        match self {
            Model::Linear => "linear",
            Model::HertzMindlin => "hertz_mindlin",
            Model::HertzMindlinEpsd => "hertz_mindlin_epsd",
        }
    }
}

/// [`run`] with the sweep's compilations chosen by `sweep` instead of the defaults.
pub fn run_with(
    case: Case,
    particles: usize,
    threads: usize,
    steps: Option<u64>,
    sweep: &Sweep,
) -> Result<BenchReport, String> {
    run_model(case, particles, threads, steps, sweep, Model::Linear)
}

/// [`run_with`] with the contact model `model`.
pub fn run_model(
    case: Case,
    particles: usize,
    threads: usize,
    steps: Option<u64>,
    sweep: &Sweep,
    model: Model,
) -> Result<BenchReport, String> {
    let mut world = world_for(case, particles, threads, sweep, model)?;
    let steps = steps.unwrap_or_else(|| default_steps(case, particles));
    // One untimed step builds the neighbour lists and computes the first forces, as LAMMPS's
    // `setup` does before its timed loop.
    world.step().map_err(|e| e.to_string())?;
    let cpu_start = cpu_seconds();
    let start = Instant::now();
    for _ in 1..steps {
        world.step().map_err(|e| e.to_string())?;
    }
    let last = world.step_with_summary().map_err(|e| e.to_string())?;
    let timed = Timed {
        steps,
        seconds: start.elapsed().as_secs_f64(),
        cpu_seconds: cpu_start.zip(cpu_seconds()).map(|(a, b)| b - a),
        threads,
        ranks: 1,
    };
    Ok(BenchReport::of(&world, case, model, &timed, &last))
}

/// The world of `case` with `particles` discs, `threads` threads, the contact model `model` and
/// the sweep's compilations chosen by `sweep`, before its first step.
pub fn world_for(
    case: Case,
    particles: usize,
    threads: usize,
    sweep: &Sweep,
    model: Model,
) -> Result<World, String> {
    let mut world =
        build_with(case, particles, threads, 1, model.materials()).map_err(|e| e.to_string())?;
    world.set_kernels(sweep.kernels);
    world.set_monodisperse_path(sweep.monodisperse);
    world.set_lanes(sweep.lanes);
    Ok(world)
}

/// What was timed: `steps` steps in `seconds` of wall time and `cpu_seconds` of CPU time, on
/// `ranks` processes of `threads` threads each.
#[derive(Debug, Clone, Copy)]
pub struct Timed {
    /// Steps timed.
    pub steps: u64,
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    /// CPU time of the timed steps, all threads of every rank (s), if the OS reports it.
    pub cpu_seconds: Option<f64>,
    /// Threads of each rank.
    pub threads: usize,
    /// Ranks (MPI processes; 1 without MPI).
    pub ranks: usize,
}

impl BenchReport {
    /// The report of a run of `case` that ended in `world` (the whole world), its last step's
    /// summary `last`, after the steps `timed`.
    pub fn of(
        world: &World,
        case: Case,
        model: Model,
        timed: &Timed,
        last: &dem2d_engine::StepSummary,
    ) -> BenchReport {
        let n = world.particles().len();
        let runout = world
            .particles()
            .position
            .iter()
            .map(|p| p.x)
            .fold(f64::NEG_INFINITY, f64::max);
        let cell = world.cell_stress();
        BenchReport {
            case: case.name(),
            model: model.name(),
            particles: n,
            threads: timed.threads,
            ranks: timed.ranks,
            steps: timed.steps,
            seconds: timed.seconds,
            particle_steps_per_second: n as f64 * timed.steps as f64 / timed.seconds,
            cpu_seconds: timed.cpu_seconds,
            kinetic_energy: last.kinetic_energy,
            contacts: last.contacts,
            wall_contacts: last.wall_contacts,
            runout,
            builds: world.builds(),
            peak_rss: peak_rss(),
            kernels: world.kernels().name(),
            monodisperse: world.monodisperse_path(),
            lane_sweeps: world.lane_sweeps(),
            state_hash: state_hash(world.particles()),
            stress: cell.stress,
            granular_temperature: cell.granular_temperature,
        }
    }
}

/// CPU time used so far by all threads of this process (s), from the scheduler's statistics
/// (/proc/self/task/*/schedstat, nanoseconds on a CPU) on Linux; `None` elsewhere.
pub fn cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let path = task.ok()?.path().join("schedstat");
        let text = std::fs::read_to_string(path).ok()?;
        ns += text.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

/// Peak resident set size of this process (bytes), from /proc/self/status on Linux.
pub fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "case: {}  discs: {}  steps: {}  threads: {}  wall_time_s: {:.4}  builds: {}  kernels: {}  sweep: {}  lane_sweeps: {}  model: {}",
            self.case,
            self.particles,
            self.steps,
            self.threads,
            self.seconds,
            self.builds,
            self.kernels,
            if self.monodisperse { "monodisperse" } else { "general" },
            self.lane_sweeps,
            self.model
        )?;
        if self.ranks > 1 {
            // A line of its own: scripts read the first line by position.
            writeln!(f, "ranks: {}", self.ranks)?;
        }
        writeln!(f, "kinetic_energy: {:.6e}", self.kinetic_energy)?;
        writeln!(f, "contacts: {}", self.contacts)?;
        writeln!(f, "wall_contacts: {}", self.wall_contacts)?;
        writeln!(f, "runout: {:.6e}", self.runout)?;
        writeln!(f, "state_hash: {:016x}", self.state_hash)?;
        if let Some([xx, xy, yy]) = self.stress {
            writeln!(f, "stress_xx: {xx:.10e}")?;
            writeln!(f, "stress_xy: {xy:.10e}")?;
            writeln!(f, "stress_yy: {yy:.10e}")?;
            writeln!(
                f,
                "granular_temperature: {:.10e}",
                self.granular_temperature
            )?;
        }
        if let Some(b) = self.peak_rss {
            writeln!(
                f,
                "peak_rss_bytes: {b}  bytes_per_disc: {:.1}",
                b as f64 / self.particles as f64
            )?;
        }
        if let Some(c) = self.cpu_seconds {
            writeln!(
                f,
                "cpu_time_s: {c:.4}  particle-steps/cpu-s: {:.6e}",
                self.particles as f64 * self.steps as f64 / c
            )?;
        }
        writeln!(
            f,
            "particle-steps/s/core: {:.6e}",
            self.particle_steps_per_second / (self.threads * self.ranks) as f64
        )?;
        write!(
            f,
            "particle-steps/s: {:.6e}",
            self.particle_steps_per_second
        )
    }
}
