//! Validation: the raw [`ScenarioFile`] → a [`Scenario`] with every default filled in, the
//! initial discs generated (lattices, random fills), and every value checked before the run:
//! radii, masses and stiffnesses > 0, material names, Δt ≤ Δt_critical, initial discs neither
//! overlapping (beyond 1e-3 of the smaller radius) nor crossing a wall nor outside the walls,
//! walls not degenerate.

use crate::error::ScenarioError;
use crate::load::{did_you_mean, Context};
use crate::periodic;
use crate::schema::*;
use arcs::distance_squared_to_wall;
use dem2d_engine::{
    critical_time_step, Aabb, Boundary, BroadPhase, Damping, DiscInit, EngineError, Interaction,
    MassModel, Material, MaterialModel, MaterialTable, ModelChoice, NormalForceMode, Params, Rng,
    Sink, SizeDistribution, Source, Vec2, Wall, WallMotion, WallShape,
};
use rustc_hash::FxHashMap;
use std::sync::Arc;

mod arcs;
mod imports;
mod motion;

pub use imports::{read_final_state, Carried, FinalState, ImportHistory};

/// Overlap allowed between initial discs, and between an initial disc and a wall, as a
/// fraction of the smaller radius.
pub const OVERLAP_TOLERANCE: f64 = 1e-3;

/// Most discs a scenario may create before the run (lattices and fills together).
pub const MAX_INITIAL_DISCS: u64 = 20_000_000;

/// Default `output.checkpoint_keep`.
pub const DEFAULT_CHECKPOINT_KEEP: u64 = 3;

/// Largest `output.checkpoint_keep`.
pub const MAX_CHECKPOINT_KEEP: u64 = 1_000_000;

/// Default [`Source::attempts`].
pub const DEFAULT_SOURCE_ATTEMPTS: u32 = 20;

/// Most placements tried per disc of a fill (`fills[i].attempts`): a jammed fill stops after
/// this many tries, bounding the time validation takes.
pub const MAX_FILL_ATTEMPTS: u32 = 100_000;

/// Default placements tried per disc of a fill.
pub const DEFAULT_FILL_ATTEMPTS: u32 = 1000;

/// Output settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSettings {
    /// Simulated time between snapshots and time-series rows (s).
    pub interval: f64,
    /// Write VTK snapshots.
    pub vtu: bool,
    /// Write the time series CSV.
    pub csv: bool,
    /// Write PNG plots.
    pub plots: bool,
    /// Output folder, as given (relative to the working directory).
    pub dir: String,
    /// Simulated time between checkpoints (s); `None`: no periodic checkpoints.
    pub checkpoint_interval: Option<f64>,
    /// Checkpoints kept (≥ 1).
    pub checkpoint_keep: usize,
}

/// `[fields]` settings, every default resolved (see `docs/scenario.md`).
#[derive(Debug, Clone, PartialEq)]
pub struct FieldsSettings {
    /// Kernel shape.
    pub kernel: FieldsKernelFile,
    /// Kernel width w (m).
    pub width: f64,
    /// Grid spacing (m).
    pub spacing: f64,
    /// Simulated time between samples (s).
    pub interval: f64,
    /// Samples per output frame, ≥ 1.
    pub window: u32,
    /// Profile axis (`Y`: fields of y averaged along x), or none.
    pub profile: FieldsProfileFile,
    /// Rectangle the grid covers before it is grown by the kernel's cut-off (m).
    pub region: Aabb,
}

/// Most grid nodes `[fields]` may ask for.
pub const MAX_FIELD_NODES: f64 = 2.0e7;

/// A validated scenario: what [`crate::build_world`] turns into a [`dem2d_engine::World`].
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Engine parameters (Δt resolved).
    pub params: Params,
    /// Materials, in file order.
    pub materials: Vec<Material>,
    /// Their contact-model properties (moduli, restitution, …), in the same order.
    pub material_models: Vec<MaterialModel>,
    /// The sub-models of every pair (`[contact]`).
    pub choice: ModelChoice,
    /// The `[[interactions]]` overrides.
    pub interactions: Vec<Interaction>,
    /// Walls, boxes expanded (boxes after the `[[walls]]`).
    pub walls: Vec<Wall>,
    /// Initial discs: `[[discs]]`, then `[[lattices]]`, then `[[fills]]`.
    pub discs: Vec<DiscInit>,
    /// Which entry of the file made each initial disc, e.g. `lattices[0]`.
    pub disc_origin: Vec<Arc<str>>,
    /// How each of `discs` moves: free, fixed, or with a wall (`fixed`, `moves_with`).
    pub disc_hold: Vec<Hold>,
    /// The contact history carried by the first `[[imports]]` entry from a checkpoint, for
    /// its discs (the first of `discs`).
    pub import_history: Option<ImportHistory>,
    /// Sources.
    pub sources: Vec<Source>,
    /// Sinks.
    pub sinks: Vec<Sink>,
    /// End of the run (s).
    pub end_time: f64,
    /// Δt_critical = 2√(m_min/k_max) (s) over the initial discs and what sources insert;
    /// `None` when there are neither.
    pub dt_critical: Option<f64>,
    /// The safety factor Δt / Δt_critical, as given or as implied.
    pub safety_factor: Option<f64>,
    /// Outputs.
    pub output: OutputSettings,
    /// Continuum fields sampled during the run (`[fields]`); `None` when absent or disabled.
    pub fields: Option<FieldsSettings>,
    /// How a run under `mpirun` cuts the domain (`[mpi] balance`).
    pub mpi_balance: MpiBalanceFile,
    /// Every how many neighbour-list builds a run under `mpirun` cuts its slabs anew
    /// (`[mpi] rebalance_every`; 0 never after the first cut; `None`: at the serial run's
    /// reorderings by cell).
    pub mpi_rebalance_every: Option<u64>,
    /// How a run under `mpirun` shares the domain among the ranks (`[mpi] grid`).
    pub mpi_grid: MpiGridFile,
    /// The file with every default filled in (what `run.toml` holds).
    pub resolved: ScenarioFile,
    pub(crate) ctx: Context,
}

impl Scenario {
    /// Number of time steps to reach `end_time`.
    pub fn steps(&self) -> u64 {
        let n = (self.end_time / self.params.dt - 1e-9).ceil();
        if n.is_finite() && n > 0.0 {
            n as u64
        } else {
            0
        }
    }

    /// Most discs the run can hold at once: the initial discs plus everything the sources can
    /// insert before `end_time` (their `max_count`, else `initial` + `rate` × the time they are
    /// active); sinks are not subtracted. For size estimates
    /// (`dem2d_output::estimate::run_size`).
    pub fn most_discs(&self) -> u64 {
        let mut n = self.discs.len() as f64;
        for s in &self.sources {
            let active = (s.end.min(self.end_time) - s.start).max(0.0);
            let by_rate = s.initial as f64 + (s.rate * active).ceil();
            n += match s.max_count {
                Some(m) => by_rate.min(m as f64),
                None => by_rate,
            };
        }
        if n.is_finite() {
            n.min(u64::MAX as f64) as u64
        } else {
            u64::MAX
        }
    }

    /// Particle snapshots the run writes: one at t = 0 and one every `output.interval` up to
    /// `end_time`, or none when `output.vtu` is off.
    pub fn snapshots(&self) -> u64 {
        if !self.output.vtu {
            return 0;
        }
        let n = (self.end_time / self.output.interval).floor() + 1.0;
        if n.is_finite() && n > 0.0 {
            n.min(u64::MAX as f64) as u64
        } else {
            0
        }
    }

    /// The scenario file's name as given.
    pub fn file(&self) -> &str {
        &self.ctx.file
    }

    /// The wall names, in engine order.
    pub fn wall_names(&self) -> Vec<String> {
        self.walls.iter().map(|w| w.name.clone()).collect()
    }

    /// Mass (kg) of a disc of radius `r` (m) and material index `m` under the mass model.
    pub fn mass_of(&self, r: f64, m: usize) -> f64 {
        self.params
            .mass_model
            .mass_inertia(r, self.materials[m].density)
            .0
    }

    pub(crate) fn error(&self, key: &str, problem: String, allowed: &str) -> ScenarioError {
        self.ctx.error(key, problem, allowed)
    }
}

/// How a disc of the scenario moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Under its forces.
    Free,
    /// Never (`fixed = true`).
    Fixed,
    /// Rigidly with the wall of this index (`moves_with = "NAME"`).
    With(usize),
}

/// The `fixed` and `moves_with` keys of entry `entry` (e.g. `discs[3]`); `moving` names a key
/// of the entry that gives the discs a velocity, if any (refused for held discs).
fn hold_of(
    v: &V,
    entry: &str,
    fixed: Option<bool>,
    moves_with: &Option<String>,
    walls: &[Wall],
    moving: Option<&str>,
) -> Result<Hold, ScenarioError> {
    let hold = match (fixed.unwrap_or(false), moves_with) {
        (true, Some(_)) => {
            return Err(v.err(
                &format!("{entry}.moves_with"),
                "both `fixed = true` and `moves_with` are given".into(),
                "one of `fixed = true` (never move) or `moves_with = \"WALL\"`",
            ))
        }
        (true, None) => Hold::Fixed,
        (false, None) => Hold::Free,
        (false, Some(name)) => match walls.iter().position(|w| &w.name == name) {
            Some(k) => Hold::With(k),
            None => {
                let names: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
                return Err(v.err(
                    &format!("{entry}.moves_with"),
                    format!("no wall is named `{name}`"),
                    &if names.is_empty() {
                        "the name of a wall ([[walls]] has none)".to_string()
                    } else {
                        format!("the name of a wall: {}", names.join(", "))
                    },
                ));
            }
        },
    };
    if let (Some(key), true) = (moving, hold != Hold::Free) {
        return Err(v.err(
            &format!("{entry}.{key}"),
            "a fixed or driven disc is given a velocity".into(),
            "no velocity for discs with `fixed = true` or `moves_with` (theirs is the wall's, or 0)",
        ));
    }
    Ok(hold)
}

fn finite(v: f64) -> bool {
    v.is_finite()
}

fn vec(p: Pair) -> Vec2 {
    Vec2::new(p[0], p[1])
}

pub(crate) struct V<'a> {
    ctx: &'a Context,
    names: Vec<String>,
}

impl V<'_> {
    pub(crate) fn err(&self, key: &str, problem: String, allowed: &str) -> ScenarioError {
        self.ctx.error(key, problem, allowed)
    }

    pub(crate) fn positive(&self, key: &str, v: f64, unit: &str) -> Result<f64, ScenarioError> {
        if finite(v) && v > 0.0 {
            Ok(v)
        } else {
            let problem = if finite(v) {
                format!("{v} {unit} is not > 0")
            } else {
                format!("{v} is not a finite number")
            };
            Err(self.err(key, problem, &format!("a finite number > 0 ({unit})")))
        }
    }

    pub(crate) fn non_negative(&self, key: &str, v: f64, unit: &str) -> Result<f64, ScenarioError> {
        if finite(v) && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v} {unit} is negative or not finite"),
                &format!("a finite number ≥ 0 ({unit})"),
            ))
        }
    }

    fn pair(&self, key: &str, p: Pair) -> Result<Vec2, ScenarioError> {
        if finite(p[0]) && finite(p[1]) {
            Ok(vec(p))
        } else {
            Err(self.err(
                key,
                format!("[{}, {}] is not finite", p[0], p[1]),
                "two finite numbers [x, y]",
            ))
        }
    }

    fn region(&self, key: &str, r: Region) -> Result<Aabb, ScenarioError> {
        let a = self.pair(key, r[0])?;
        let b = self.pair(key, r[1])?;
        let bx = Aabb::from_corners(a, b);
        let s = bx.size();
        if s.x > 0.0 && s.y > 0.0 {
            Ok(bx)
        } else {
            Err(self.err(
                key,
                format!(
                    "the rectangle [[{}, {}], [{}, {}]] has no area",
                    a.x, a.y, b.x, b.y
                ),
                "two opposite corners [[x0, y0], [x1, y1]] with x0 ≠ x1 and y0 ≠ y1 (m)",
            ))
        }
    }

    pub(crate) fn material(&self, key: &str, name: &str) -> Result<usize, ScenarioError> {
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            let known: Vec<&str> = self.names.iter().map(String::as_str).collect();
            self.err(
                key,
                format!("unknown material `{name}`{}", did_you_mean(name, &known)),
                &format!(
                    "the name of a [[materials]] entry: {}",
                    known
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
    }

    fn size(
        &self,
        key: &str,
        radius: Option<f64>,
        size: &Option<SizeFile>,
    ) -> Result<(SizeDistribution, SizeFile), ScenarioError> {
        let file = match (radius, size) {
            (Some(_), Some(_)) => {
                return Err(self.err(
                    &format!("{key}.size"),
                    "both `radius` and `size` are given".into(),
                    "one of them: `radius = R` or `size = { uniform = { min, max } }` …",
                ))
            }
            (None, None) => {
                return Err(self.err(
                    &format!("{key}.radius"),
                    "neither `radius` nor `size` is given".into(),
                    "`radius = R` (m) or a size distribution `size = { fixed = R }`, \
                     `{ uniform = { min, max } }`, `{ normal = { mean, std_dev, min, max } }`, \
                     `{ choice = [[R, weight], ...] }`",
                ))
            }
            (Some(r), None) => {
                self.positive(&format!("{key}.radius"), r, "m")?;
                SizeFile::Fixed(r)
            }
            (None, Some(s)) => s.clone(),
        };
        let dist = match &file {
            SizeFile::Fixed(r) => SizeDistribution::Fixed(*r),
            SizeFile::Uniform { min, max } => SizeDistribution::Uniform {
                min: *min,
                max: *max,
            },
            SizeFile::Normal {
                mean,
                std_dev,
                min,
                max,
            } => SizeDistribution::Normal {
                mean: *mean,
                std_dev: *std_dev,
                min: *min,
                max: *max,
            },
            SizeFile::Choice(c) => {
                SizeDistribution::Choice(c.iter().map(|p| (p[0], p[1])).collect())
            }
        };
        dist.validate().map_err(|e| {
            self.err(
                &format!("{key}.size"),
                e,
                "radii finite and > 0 (m), min ≤ max, std_dev ≥ 0, weights > 0",
            )
        })?;
        Ok((dist, file))
    }
}

/// Uniform hash grid of disc indices, for overlap checks and random fills.
struct Grid {
    cell: f64,
    cells: FxHashMap<(i64, i64), Vec<u32>>,
    /// The periodic cell: queries also look at the images of the point.
    boundary: Option<Boundary>,
}

impl Grid {
    fn new(cell: f64) -> Self {
        Self {
            cell: if cell.is_finite() && cell > 0.0 {
                cell
            } else {
                1.0
            },
            cells: FxHashMap::default(),
            boundary: None,
        }
    }
    /// The separation b − a (m): the nearest image on a periodic cell (offset 0 at the start).
    fn sep(&self, a: Vec2, b: Vec2) -> Vec2 {
        match &self.boundary {
            Some(bd) => bd.nearest(a, b, 0.0),
            None => b - a,
        }
    }
    fn key(&self, p: Vec2) -> (i64, i64) {
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }
    fn insert(&mut self, i: usize, p: Vec2) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push(i as u32);
    }
    fn near(&self, p: Vec2, mut f: impl FnMut(usize) -> bool) -> bool {
        let Some(b) = self.boundary else {
            return self.near_one(p, &mut f);
        };
        // The point and its images (discs are in the cell, so one image along each axis
        // suffices); each disc is met once per image, and the callers measure by `sep`.
        let xs = if b.px {
            vec![-b.l.x, 0.0, b.l.x]
        } else {
            vec![0.0]
        };
        let ys = if b.py {
            vec![-b.l.y, 0.0, b.l.y]
        } else {
            vec![0.0]
        };
        for &dy in &ys {
            for &dx in &xs {
                if !self.near_one(p + Vec2::new(dx, dy), &mut f) {
                    return false;
                }
            }
        }
        true
    }
    fn near_one(&self, p: Vec2, f: &mut impl FnMut(usize) -> bool) -> bool {
        let (cx, cy) = self.key(p);
        for dy in -1..=1i64 {
            for dx in -1..=1i64 {
                let k = (cx.saturating_add(dx), cy.saturating_add(dy));
                if let Some(v) = self.cells.get(&k) {
                    for &i in v {
                        if !f(i as usize) {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }
}

fn mix_seed(file_seed: u64, own: u64, salt: u64) -> u64 {
    file_seed ^ own.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ salt.wrapping_mul(0xBF58_476D_1CE4_E5B9)
}

/// Checks `raw` and fills in its defaults.
pub fn validate(raw: &ScenarioFile, ctx: Context) -> Result<Scenario, ScenarioError> {
    let mut v = V {
        ctx: &ctx,
        names: Vec::new(),
    };
    let mut res = raw.clone();
    let seed = raw.seed.unwrap_or(0);
    res.seed = Some(seed);

    // ----- materials -----
    if raw.materials.is_empty() {
        return Err(v.err(
            "materials",
            "no material is defined".into(),
            "at least one [[materials]] table with name, density, k_n",
        ));
    }
    let mut materials = Vec::new();
    let mut material_models = Vec::new();
    for (i, m) in raw.materials.iter().enumerate() {
        let key = |k: &str| format!("materials[{i}].{k}");
        if m.name.trim().is_empty() {
            return Err(v.err(&key("name"), "the name is empty".into(), "a non-empty name"));
        }
        if v.names.contains(&m.name) {
            return Err(v.err(
                &key("name"),
                format!("material `{}` is defined twice", m.name),
                "a name not used by another material",
            ));
        }
        v.names.push(m.name.clone());
        let density = v.positive(&key("density"), m.density, "kg/m³")?;
        let (k_n, k_s) = stiffnesses(&v, raw, i, m)?;
        let friction = v.non_negative(&key("friction"), m.friction.unwrap_or(0.5), "")?;
        let cohesion = v.non_negative(&key("cohesion"), m.cohesion.unwrap_or(0.0), "N")?;
        if m.restitution.is_some() && (m.damping_ratio.is_some() || m.beta.is_some()) {
            return Err(v.err(
                &key("restitution"),
                "`restitution` is given with `damping_ratio` or `beta`".into(),
                "one of `restitution` e in (0, 1], `damping_ratio` ζ in [0, 1) or `beta` β ≥ 0 (s)",
            ));
        }
        let damping = match (m.damping_ratio, m.beta) {
            (Some(_), Some(_)) => {
                return Err(v.err(
                    &key("beta"),
                    "both `damping_ratio` and `beta` are given".into(),
                    "one of them: `damping_ratio` ζ in [0, 1) or `beta` β ≥ 0 (s)",
                ))
            }
            (None, Some(b)) => Damping::Beta(v.non_negative(&key("beta"), b, "s")?),
            (z, None) => {
                // With a restitution the damping ratio is calibrated from it (below).
                let z = z.unwrap_or(if m.restitution.is_some() { 0.0 } else { 0.1 });
                if !(finite(z) && (0.0..1.0).contains(&z)) {
                    return Err(v.err(
                        &key("damping_ratio"),
                        format!("ζ = {z} is outside [0, 1)"),
                        "0 ≤ ζ < 1 (1 is critical damping)",
                    ));
                }
                Damping::Ratio(z)
            }
        };
        let mat = Material {
            name: m.name.clone(),
            density,
            k_n,
            k_s,
            friction,
            cohesion,
            damping,
        };
        mat.validate()
            .map_err(|e| v.err(&format!("materials[{i}]"), e, ""))?;
        let r = &mut res.materials[i];
        r.k_s = Some(k_s);
        r.friction = Some(friction);
        r.cohesion = Some(cohesion);
        match damping {
            _ if m.restitution.is_some() => {}
            Damping::Beta(b) => r.beta = Some(b),
            Damping::Ratio(z) => r.damping_ratio = Some(z),
        }
        material_models.push(crate::models::material_model(&v, i, m)?);
        materials.push(mat);
    }
    let c = raw.contact.clone().unwrap_or_default();
    let choice = crate::models::choice(&c);
    let interactions = crate::models::interactions(&v, raw)?;
    let table = MaterialTable::with_models(
        materials.clone(),
        material_models.clone(),
        choice,
        &interactions,
        c.no_tension.unwrap_or(true),
    )
    .map_err(|e| {
        let key = if raw.interactions.is_empty() {
            "materials"
        } else {
            "interactions"
        };
        v.err(key, e, "see docs/scenario.md, \"Contact models\"")
    })?;

    // ----- contact (thickness and skin need the radii; see below) -----
    let normal_force = c.normal_force.unwrap_or(NormalForceFile::Overlap);
    if normal_force == NormalForceFile::Incremental && table.is_general() {
        // The paper's increments ΔF_n = k_n v_n Δt integrate a linear spring. The other
        // models' elastic forces are functions of the overlap (Hertz, JKR), which the overlap
        // form evaluates exactly; increments of a non-linear spring would drift from it and
        // make the contact store or lose energy over a load cycle.
        return Err(v.err(
            "contact.normal_force",
            "\"incremental\" integrates the paper's linear spring; with the contact models \
             chosen here (normal, tangential, rolling or adhesion other than the linear law's) \
             the normal force is computed from the overlap"
                .into(),
            "\"overlap\" (the default), or the linear law everywhere",
        ));
    }
    let no_tension = c.no_tension.unwrap_or(true);
    let mass_kind = c.mass_model.unwrap_or(MassModelFile::Disc);
    let global_damping = v.non_negative(
        "contact.global_damping",
        c.global_damping.unwrap_or(0.0),
        "1/s",
    )?;
    let gravity = v.pair("contact.gravity", c.gravity.unwrap_or([0.0, -9.81]))?;
    let broad = c.broad_phase.unwrap_or(BroadPhaseFile::Verlet);
    let max_overlap_ratio = v.positive(
        "contact.max_overlap_ratio",
        c.max_overlap_ratio.unwrap_or(0.5),
        "",
    )?;
    if let Some(t) = c.thickness {
        v.positive("contact.thickness", t, "m")?;
        if mass_kind != MassModelFile::Disc {
            return Err(v.err(
                "contact.thickness",
                "a thickness is only used by mass_model = \"disc\"".into(),
                "remove `thickness`, or set mass_model = \"disc\"",
            ));
        }
    }
    if let Some(s) = c.skin {
        v.non_negative("contact.skin", s, "m")?;
        if broad == BroadPhaseFile::LinkedList {
            return Err(v.err(
                "contact.skin",
                "the linked list has no skin".into(),
                "remove `skin`, or set broad_phase = \"verlet\"",
            ));
        }
    }

    // ----- time -----
    let t = raw.time.clone().unwrap_or_default();
    let Some(end) = t.end else {
        return Err(v.err(
            "time.end",
            "the end time is missing".into(),
            "`[time]` with `end = T` (s), T > 0",
        ));
    };
    let end_time = v.positive("time.end", end, "s")?;
    if t.dt.is_some() && t.safety_factor.is_some() {
        return Err(v.err(
            "time.safety_factor",
            "both `dt` and `safety_factor` are given".into(),
            "one of them: `dt` (s) or `safety_factor` (Δt = factor × Δt_critical)",
        ));
    }
    if let Some(dt) = t.dt {
        v.positive("time.dt", dt, "s")?;
    }
    if let Some(f) = t.safety_factor {
        if !(finite(f) && f > 0.0 && f <= 1.0) {
            return Err(v.err(
                "time.safety_factor",
                format!("{f} is outside (0, 1]"),
                "0 < factor ≤ 1; 0.1 to 0.2 is usual",
            ));
        }
    }
    let threads = t.threads.unwrap_or(1);
    if threads > 1024 {
        return Err(v.err(
            "time.threads",
            format!("{threads} threads"),
            "0 (all cores) to 1024",
        ));
    }

    // ----- walls and boxes -----
    let mut walls: Vec<Wall> = Vec::new();
    let mut wall_keys: Vec<String> = Vec::new();
    let mut servos: Vec<motion::PendingServo> = Vec::new();
    for (i, w) in raw.walls.iter().enumerate() {
        let key = |k: &str| format!("walls[{i}].{k}");
        let p = v.pair(&key("p"), w.p)?;
        let q = v.pair(&key("q"), w.q)?;
        if (p - q).length() <= 1e-12 * (1.0 + p.length()) {
            return Err(v.err(
                &key("q"),
                format!("the wall is degenerate: p = q = [{}, {}]", p.x, p.y),
                "two distinct end points p ≠ q (m)",
            ));
        }
        let material = v.material(&key("material"), &w.material)?;
        let motion = match (&w.velocity, &w.motion) {
            (Some(_), Some(_)) => {
                return Err(v.err(
                    &key("motion"),
                    "both `velocity` and `motion` are given".into(),
                    "one of them",
                ))
            }
            (Some(vel), None) => {
                let u = v.pair(&key("velocity"), *vel)?;
                if u == Vec2::ZERO {
                    WallMotion::Fixed
                } else {
                    WallMotion::Constant(u)
                }
            }
            (None, None) => WallMotion::Fixed,
            (None, Some(m)) => {
                let mut pending = None;
                let motion = motion::motion(&v, &key("motion"), m, p, q, &mut pending)?;
                if let Some((key, fraction)) = pending {
                    servos.push(motion::PendingServo {
                        wall: walls.len(),
                        key,
                        fraction,
                    });
                    let servo = res.walls[i].motion.as_mut().and_then(|m| m.servo.as_mut());
                    if let Some(s) = servo {
                        s.gain_fraction = fraction;
                        s.tangential = Some(s.tangential.unwrap_or(0.0));
                    }
                }
                motion
            }
        };
        let name = w.name.clone().unwrap_or_else(|| format!("wall{i}"));
        res.walls[i].name = Some(name.clone());
        if w.velocity.is_none() && w.motion.is_none() {
            res.walls[i].velocity = Some([0.0, 0.0]);
        }
        walls.push(Wall {
            name,
            p,
            q,
            material,
            motion,
            shape: WallShape::Segment,
        });
        wall_keys.push(format!("walls[{i}]"));
    }
    for (i, b) in raw.boxes.iter().enumerate() {
        let key = |k: &str| format!("boxes[{i}].{k}");
        let lo = v.pair(&key("min"), b.min)?;
        let hi = v.pair(&key("max"), b.max)?;
        if !(hi.x > lo.x && hi.y > lo.y) {
            return Err(v.err(
                &key("max"),
                format!(
                    "max = [{}, {}] is not above and right of min = [{}, {}]",
                    hi.x, hi.y, lo.x, lo.y
                ),
                "max.x > min.x and max.y > min.y (m)",
            ));
        }
        let material = v.material(&key("material"), &b.material)?;
        let name = b.name.clone().unwrap_or_else(|| {
            if i == 0 {
                "box".into()
            } else {
                format!("box{i}")
            }
        });
        res.boxes[i].name = Some(name.clone());
        let corners = [
            ("bottom", lo, Vec2::new(hi.x, lo.y)),
            ("right", Vec2::new(hi.x, lo.y), hi),
            ("top", hi, Vec2::new(lo.x, hi.y)),
            ("left", Vec2::new(lo.x, hi.y), lo),
        ];
        for (side, p, q) in corners {
            walls.push(Wall::fixed(&format!("{name}_{side}"), p, q, material));
            wall_keys.push(format!("boxes[{i}]"));
        }
    }
    arcs::arcs(&v, &raw.arcs, &mut res, &mut walls, &mut wall_keys)?;
    let drums = arcs::drums(&v, &raw.drums, &mut res, &mut walls, &mut wall_keys)?;
    for (k, w) in walls.iter().enumerate() {
        if let Some(j) = walls[..k].iter().position(|o| o.name == w.name) {
            return Err(v.err(
                &format!("{}.name", wall_keys[k]),
                format!(
                    "wall name `{}` is used twice (also by {})",
                    w.name, wall_keys[j]
                ),
                "unique wall names (each wall's force is reported by name)",
            ));
        }
    }

    // ----- imported discs (checked once the bound is known) -----
    let mut imported = Vec::new();
    for (i, imp) in raw.imports.iter().enumerate() {
        imported.push(imports::read_import(&v, i, imp, max_overlap_ratio)?);
        let r = &mut res.imports[i];
        r.shift = Some(imp.shift.unwrap_or([0.0, 0.0]));
        r.zero_velocities = Some(imp.zero_velocities.unwrap_or(false));
        r.overlap_tolerance = Some(imported[i].tolerance);
    }

    // ----- the radii of everything, for thickness, skin and grids -----
    let mut r_max: f64 = 0.0;
    for d in imported.iter().flat_map(|imp| &imp.discs) {
        r_max = r_max.max(d.radius);
    }
    for (i, d) in raw.discs.iter().enumerate() {
        r_max = r_max.max(v.positive(&format!("discs[{i}].radius"), d.radius, "m")?);
    }
    let mut lattice_sizes = Vec::new();
    for (i, l) in raw.lattices.iter().enumerate() {
        let (dist, _) = v.size(&format!("lattices[{i}]"), l.radius, &l.size)?;
        r_max = r_max.max(dist.max_radius());
        lattice_sizes.push(dist);
    }
    let mut fill_sizes = Vec::new();
    for (i, f) in raw.fills.iter().enumerate() {
        let (dist, file) = v.size(&format!("fills[{i}]"), f.radius, &f.size)?;
        r_max = r_max.max(dist.max_radius());
        res.fills[i].radius = None;
        res.fills[i].size = Some(file);
        fill_sizes.push(dist);
    }
    let mut source_sizes = Vec::new();
    for (i, s) in raw.sources.iter().enumerate() {
        let (dist, file) = v.size(&format!("sources[{i}]"), s.radius, &s.size)?;
        r_max = r_max.max(dist.max_radius());
        res.sources[i].radius = None;
        res.sources[i].size = Some(file);
        source_sizes.push(dist);
    }
    let thickness = c
        .thickness
        .unwrap_or(if r_max > 0.0 { 2.0 * r_max } else { 0.01 });
    let mass_model = match mass_kind {
        MassModelFile::Disc => MassModel::Disc { thickness },
        MassModelFile::Sphere => MassModel::Sphere,
        MassModelFile::SphereDiscInertia => MassModel::SphereMassDiscInertia,
    };
    let broad_phase = match broad {
        BroadPhaseFile::LinkedList => BroadPhase::LinkedList,
        BroadPhaseFile::Verlet => BroadPhase::VerletCells {
            skin: Some(c.skin.unwrap_or(0.2 * r_max)),
        },
    };
    let domain = match &raw.domain {
        None => None,
        Some(d) => {
            let lo = v.pair("domain.min", d.min)?;
            let hi = v.pair("domain.max", d.max)?;
            if !(hi.x > lo.x && hi.y > lo.y) {
                return Err(v.err(
                    "domain.max",
                    "max is not above and right of min".into(),
                    "max.x > min.x and max.y > min.y (m)",
                ));
            }
            Some(Aabb { min: lo, max: hi })
        }
    };
    let periodicity = match (&raw.domain, &domain) {
        (Some(d), Some(cell)) => periodic::periodicity(&|k, w, a| v.err(k, w, a), d, cell)?,
        _ => Default::default(),
    };
    let boundary = Boundary::new(&periodicity, domain.as_ref());
    // Along a periodic axis a disc needs only its centre in the cell.
    let per = boundary.map_or([false; 2], |b| [b.px, b.py]);
    if let (Some(_), Some(k)) = (&boundary, walls.iter().position(|w| w.as_arc().is_some())) {
        return Err(v.err(
            &wall_keys[k],
            "an arc or drum in a periodic cell".into(),
            "straight [[walls]] only when [domain] is periodic",
        ));
    }
    if let Some(b) = &boundary {
        periodic::check_walls(&|k, w, a| v.err(k, w, a), b, &walls, &wall_keys)?;
        let skin = match broad_phase {
            BroadPhase::VerletCells { skin } => skin.unwrap_or(0.2 * r_max),
            BroadPhase::LinkedList => 0.0,
        };
        periodic::check_cell_size(&|k, w, a| v.err(k, w, a), b, r_max, skin)?;
    }
    // Discs must lie within this box: the domain if given, else the walls' bounding box when
    // it has an area.
    let bound = domain.or_else(|| {
        let mut it = walls.iter().flat_map(arcs::extent);
        let first = it.next()?;
        let (lo, hi) = it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        let s = hi - lo;
        (s.x > 0.0 && s.y > 0.0).then_some(Aabb { min: lo, max: hi })
    });
    let bound_name = if domain.is_some() {
        "the domain"
    } else {
        "the walls' bounding box"
    };

    // ----- initial discs -----
    let mut discs: Vec<DiscInit> = Vec::new();
    let mut origin: Vec<Arc<str>> = Vec::new();
    let mut import_ranges = Vec::new();
    for (i, imp) in imported.iter().enumerate() {
        let start = discs.len();
        discs.extend_from_slice(&imp.discs);
        origin.resize(discs.len(), Arc::from(format!("imports[{i}]")));
        import_ranges.push(start..discs.len());
    }
    let n_imported = discs.len();
    let mut hold: Vec<Hold> = (imported.iter().flat_map(|imp| &imp.fixed))
        .map(|&f| if f { Hold::Fixed } else { Hold::Free })
        .collect();
    for (i, d) in raw.discs.iter().enumerate() {
        let moving = match (d.velocity, d.omega) {
            (Some(_), _) => Some("velocity"),
            (None, Some(_)) => Some("omega"),
            _ => None,
        };
        let h = hold_of(
            &v,
            &format!("discs[{i}]"),
            d.fixed,
            &d.moves_with,
            &walls,
            moving,
        )?;
        hold.push(h);
        let key = |k: &str| format!("discs[{i}].{k}");
        let position = v.pair(&key("position"), d.position)?;
        let velocity = v.pair(&key("velocity"), d.velocity.unwrap_or([0.0, 0.0]))?;
        let omega = d.omega.unwrap_or(0.0);
        if !finite(omega) {
            return Err(v.err(
                &key("omega"),
                format!("{omega} rad/s"),
                "a finite number (rad/s)",
            ));
        }
        let material = v.material(&key("material"), &d.material)?;
        res.discs[i].velocity = Some([velocity.x, velocity.y]);
        res.discs[i].omega = Some(omega);
        discs.push(DiscInit {
            position,
            velocity,
            omega,
            radius: d.radius,
            material,
        });
        origin.push(Arc::from(format!("discs[{i}]")));
    }
    // The drums' lining discs, driven by their drum.
    for d in &drums {
        let lining = d.lining_discs();
        hold.resize(discs.len() + lining.len(), Hold::With(d.wall));
        origin.resize(discs.len() + lining.len(), Arc::from(d.key.as_str()));
        discs.extend(lining);
    }
    let mut total: u64 = discs.len() as u64;
    for (i, l) in raw.lattices.iter().enumerate() {
        let lattice_origin: Arc<str> = Arc::from(format!("lattices[{i}]"));
        let key = |k: &str| format!("lattices[{i}].{k}");
        let moving = match (l.velocity, l.velocity_spread) {
            (Some(_), _) => Some("velocity"),
            (None, Some(_)) => Some("velocity_spread"),
            _ => None,
        };
        let h = hold_of(
            &v,
            &format!("lattices[{i}]"),
            l.fixed,
            &l.moves_with,
            &walls,
            moving,
        )?;
        let o = v.pair(&key("origin"), l.origin)?;
        if l.nx == 0 || l.ny == 0 {
            let k = if l.nx == 0 { "nx" } else { "ny" };
            return Err(v.err(&key(k), "0 discs".into(), "a whole number ≥ 1"));
        }
        total += l.nx as u64 * l.ny as u64;
        if total > MAX_INITIAL_DISCS {
            return Err(v.err(
                &key("nx"),
                format!("{} × {} discs is too many", l.nx, l.ny),
                &format!("at most {MAX_INITIAL_DISCS} initial discs in all"),
            ));
        }
        let size = &lattice_sizes[i];
        let spacing = v.positive(
            &key("spacing"),
            l.spacing.unwrap_or(2.0 * size.max_radius()),
            "m",
        )?;
        let spread = v.non_negative(
            &key("velocity_spread"),
            l.velocity_spread.unwrap_or(0.0),
            "m/s",
        )?;
        let jitter = v.non_negative(&key("jitter"), l.jitter.unwrap_or(0.0), "m")?;
        let velocity = v.pair(&key("velocity"), l.velocity.unwrap_or([0.0, 0.0]))?;
        let material = v.material(&key("material"), &l.material)?;
        let lseed = l.seed.unwrap_or(i as u64);
        // Refused before its discs are generated (a typo in nx must not allocate millions of
        // discs only to find the first outside): the lattice's extent must lie in the bound.
        let (row, shift) = match l.kind {
            LatticeKind::Square => (spacing, 0.0),
            LatticeKind::Hex => (spacing * 3f64.sqrt() / 2.0, spacing / 2.0),
        };
        // Checked on the nominal centres, allowing for a jitter towards the inside, so that
        // this refuses only lattices the check of every disc below would refuse too.
        let reach = (size.max_radius() - jitter / (1.0 - OVERLAP_TOLERANCE)).max(0.0);
        let shifted = if l.ny > 1 { shift } else { 0.0 };
        let lo = o;
        let hi = o + Vec2::new(
            (l.nx - 1) as f64 * spacing + shifted,
            (l.ny - 1) as f64 * row,
        );
        if let Some(b) = bound {
            if !(inside(b, lo, reach, per) && inside(b, hi, reach, per)) {
                return Err(v.err(
                    &key("nx"),
                    format!(
                        "the lattice of {} × {} discs spans from ({}, {}) to ({}, {}) m, \
                         reaching outside {bound_name}",
                        l.nx, l.ny, lo.x, lo.y, hi.x, hi.y
                    ),
                    "fewer discs per row or column, a smaller spacing, or another origin",
                ));
            }
        }
        let r = &mut res.lattices[i];
        r.spacing = Some(spacing);
        r.jitter = Some(jitter);
        r.velocity = Some([velocity.x, velocity.y]);
        r.seed = Some(lseed);
        let mut rng = Rng::seed_from_u64(mix_seed(seed, lseed, 1 + i as u64));
        let first = discs.len();
        for jy in 0..l.ny {
            for ix in 0..l.nx {
                let mut p = o + Vec2::new(
                    ix as f64 * spacing + if jy % 2 == 1 { shift } else { 0.0 },
                    jy as f64 * row,
                );
                if jitter > 0.0 {
                    p += Vec2::new(rng.range(-jitter, jitter), rng.range(-jitter, jitter));
                }
                discs.push(DiscInit {
                    position: p,
                    velocity,
                    omega: 0.0,
                    radius: size.sample(&mut rng),
                    material,
                });
                origin.push(lattice_origin.clone());
            }
        }
        if spread > 0.0 {
            // A stream of its own, so that the positions do not depend on the spread.
            let mut vel = Rng::seed_from_u64(mix_seed(seed, lseed, 5000 + i as u64));
            periodic::add_velocity_spread(&mut discs[first..], spread, &mut vel);
            res.lattices[i].velocity_spread = Some(spread);
        }
        hold.resize(discs.len(), h);
    }

    // Overlaps among the discs so far, and with walls, and the bound.
    let cell = 2.0 * r_max.max(f64::MIN_POSITIVE);
    let mut grid = Grid::new(cell);
    grid.boundary = boundary;
    for (i, range) in import_ranges.iter().enumerate() {
        let key = format!("imports[{i}]");
        let tol = imported[i].tolerance;
        imports::check_imported(
            &v,
            &key,
            &discs,
            range.clone(),
            &imported[i].labels,
            tol,
            &mut grid,
            &walls,
            bound,
            bound_name,
        )?;
    }
    let to_check = (discs.len() - n_imported) as u64;
    for k in n_imported..discs.len() {
        let around = Around {
            walls: &walls,
            drums: &drums,
            hold: hold[k],
        };
        check_disc(&v, &discs, &origin, &grid, k, &around, bound, bound_name)?;
        grid.insert(k, discs[k].position);
        let done = (k + 1 - n_imported) as u64;
        ctx.progress
            .tick(|| "checking the initial discs".into(), done, to_check);
    }

    // Random fills: sequential placement avoiding every disc and wall so far.
    for (i, f) in raw.fills.iter().enumerate() {
        let fill_origin: Arc<str> = Arc::from(format!("fills[{i}]"));
        let moving = match (f.velocity, f.velocity_spread) {
            (Some(_), _) => Some("velocity"),
            (None, Some(_)) => Some("velocity_spread"),
            _ => None,
        };
        let h = hold_of(
            &v,
            &format!("fills[{i}]"),
            f.fixed,
            &f.moves_with,
            &walls,
            moving,
        )?;
        let key = |k: &str| format!("fills[{i}].{k}");
        let region = v.region(&key("region"), f.region)?;
        let material = v.material(&key("material"), &f.material)?;
        let velocity = v.pair(&key("velocity"), f.velocity.unwrap_or([0.0, 0.0]))?;
        let attempts = f.attempts.unwrap_or(DEFAULT_FILL_ATTEMPTS);
        if attempts == 0 || attempts > MAX_FILL_ATTEMPTS {
            return Err(v.err(
                &key("attempts"),
                format!("{attempts} attempts"),
                &format!("a whole number from 1 to {MAX_FILL_ATTEMPTS}"),
            ));
        }
        let fseed = f.seed.unwrap_or(i as u64);
        let spread = v.non_negative(
            &key("velocity_spread"),
            f.velocity_spread.unwrap_or(0.0),
            "m/s",
        )?;
        let first = discs.len();
        let area = region.size().x * region.size().y;
        let (count, target_area) = match (f.count, f.fraction) {
            (Some(_), Some(_)) => {
                return Err(v.err(
                    &key("fraction"),
                    "both `count` and `fraction` are given".into(),
                    "one of them",
                ))
            }
            (None, None) => {
                return Err(v.err(
                    &key("count"),
                    "neither `count` nor `fraction` is given".into(),
                    "`count = N` discs or `fraction = φ` of the area (0 < φ ≤ 0.8)",
                ))
            }
            (Some(n), None) => {
                if n == 0 || total + n > MAX_INITIAL_DISCS {
                    return Err(v.err(
                        &key("count"),
                        format!("{n} discs"),
                        &format!("1 to {} discs", MAX_INITIAL_DISCS - total),
                    ));
                }
                (Some(n), f64::INFINITY)
            }
            (None, Some(phi)) => {
                if !(finite(phi) && phi > 0.0 && phi <= 0.8) {
                    return Err(v.err(
                        &key("fraction"),
                        format!("area fraction {phi}"),
                        "0 < fraction ≤ 0.8 (a random fill reaches about 0.47 with the default \
                         attempts, 0.53 with attempts = 100000)",
                    ));
                }
                // At least this many discs are needed (every disc at the largest radius).
                let r = fill_sizes[i].max_radius();
                let least = phi * area / (std::f64::consts::PI * r * r);
                if least.is_nan() || least > (MAX_INITIAL_DISCS - total) as f64 {
                    return Err(v.err(
                        &key("fraction"),
                        format!("the fill needs at least {least:.3e} discs"),
                        &format!("at most {MAX_INITIAL_DISCS} initial discs in all"),
                    ));
                }
                (None, phi * area)
            }
        };
        let r = &mut res.fills[i];
        r.velocity = Some([velocity.x, velocity.y]);
        r.seed = Some(fseed);
        r.attempts = Some(attempts);
        let dist = &fill_sizes[i];
        if 2.0 * dist.max_radius() > region.size().x.min(region.size().y) {
            return Err(v.err(
                &key("region"),
                format!(
                    "a disc of radius {} m does not fit in the region",
                    dist.max_radius()
                ),
                "a region at least one largest diameter wide and high",
            ));
        }
        let mut rng = Rng::seed_from_u64(mix_seed(seed, fseed, 1000 + i as u64));
        let mut placed: u64 = 0;
        let mut covered = 0.0;
        loop {
            let done = match count {
                Some(n) => placed >= n,
                None => covered >= target_area,
            };
            if done {
                break;
            }
            if total >= MAX_INITIAL_DISCS {
                return Err(v.err(
                    &key("fraction"),
                    "the fill needs too many discs".into(),
                    &format!("at most {MAX_INITIAL_DISCS} initial discs in all"),
                ));
            }
            let radius = dist.sample(&mut rng);
            let mut lo = region.min + Vec2::splat(radius);
            let mut hi = region.max - Vec2::splat(radius);
            // A region spanning a periodic cell has no sides along that axis.
            if let Some(b) = &boundary {
                for a in 0..2 {
                    if per[a] && region.min[a] <= b.lo[a] && region.max[a] >= b.hi[a] {
                        (lo[a], hi[a]) = (b.lo[a], b.hi[a]);
                    }
                }
            }
            let mut ok = None;
            for _ in 0..attempts {
                let p = Vec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y));
                let clear_discs = grid.near(p, |j| {
                    let s = discs[j].radius + radius;
                    grid.sep(p, discs[j].position).length_squared() >= s * s
                });
                let clear_walls = walls
                    .iter()
                    .all(|w| distance_squared_to_wall(p, w) >= radius * radius)
                    && drums.iter().all(|d| d.holds(p, radius, 0.0));
                if clear_discs && clear_walls {
                    ok = Some(p);
                    break;
                }
            }
            let Some(p) = ok else {
                let what = match count {
                    Some(n) => format!("placed only {placed} of {n} discs"),
                    None => format!(
                        "reached an area fraction of only {:.3} of {:.3}",
                        covered / area,
                        target_area / area
                    ),
                };
                return Err(v.err(
                    &key(if count.is_some() { "count" } else { "fraction" }),
                    format!("{what}: no free place found in {attempts} random tries"),
                    "fewer discs, a larger region, or more `attempts` (a random fill reaches an \
                     area fraction of about 0.47 with the default 1000, 0.53 with 100000; for a \
                     denser packing use a lattice, or let gravity compact a looser fill)",
                ));
            };
            let k = discs.len();
            discs.push(DiscInit {
                position: p,
                velocity,
                omega: 0.0,
                radius,
                material,
            });
            origin.push(fill_origin.clone());
            hold.push(h);
            if let Some(b) = bound {
                if !inside(b, p, radius, per) {
                    return Err(v.err(
                        &key("region"),
                        format!("the region reaches outside {bound_name}"),
                        "a region inside the walls (or the [domain])",
                    ));
                }
            }
            grid.insert(k, p);
            placed += 1;
            total += 1;
            covered += std::f64::consts::PI * radius * radius;
            match count {
                Some(n) => ctx
                    .progress
                    .tick(|| format!("placing fills[{i}]"), placed, n),
                None => ctx.progress.tick(
                    || {
                        format!(
                            "placing fills[{i}]: area fraction {:.3} of {:.3}",
                            covered / area,
                            target_area / area
                        )
                    },
                    placed,
                    0,
                ),
            }
        }
        if count.is_none() {
            res.fills[i].fraction = Some(target_area / area);
        }
        if spread > 0.0 {
            let mut vel = Rng::seed_from_u64(mix_seed(seed, fseed, 6000 + i as u64));
            periodic::add_velocity_spread(&mut discs[first..], spread, &mut vel);
            res.fills[i].velocity_spread = Some(spread);
        }
    }
    if let (Some(b), Some(d)) = (&boundary, &raw.domain) {
        if d.initial_profile == Some(true) {
            periodic::add_shear_profile(&mut discs, b);
        }
    }

    let import_history = imported.first_mut().and_then(|imp| {
        let others = discs.len() > imp.discs.len();
        let mode = match normal_force {
            NormalForceFile::Overlap => NormalForceMode::Overlap,
            NormalForceFile::Incremental => NormalForceMode::Incremental,
        };
        imports::history(imp, others, &walls, &v.names, mode)
    });

    // ----- sources and sinks -----
    let mut sources = Vec::new();
    for (i, s) in raw.sources.iter().enumerate() {
        let key = |k: &str| format!("sources[{i}].{k}");
        let region = v.region(&key("region"), s.region)?;
        let rate = v.non_negative(&key("rate"), s.rate, "1/s")?;
        let start = v.non_negative(&key("start"), s.start.unwrap_or(0.0), "s")?;
        let end = s.end.unwrap_or(f64::INFINITY);
        if end.is_nan() || end <= start {
            return Err(v.err(
                &key("end"),
                format!("end = {end} s is not after start = {start} s"),
                "end > start (s), or no `end` for a source that never stops",
            ));
        }
        let velocity = v.pair(&key("velocity"), s.velocity.unwrap_or([0.0, 0.0]))?;
        let omega = s.omega.unwrap_or(0.0);
        if !finite(omega) {
            return Err(v.err(
                &key("omega"),
                format!("{omega} rad/s"),
                "a finite number (rad/s)",
            ));
        }
        let material = v.material(&key("material"), &s.material)?;
        let attempts = s.attempts.unwrap_or(DEFAULT_SOURCE_ATTEMPTS);
        if attempts == 0 {
            return Err(v.err(&key("attempts"), "0 attempts".into(), "a whole number ≥ 1"));
        }
        let size = source_sizes[i].clone();
        if 2.0 * size.max_radius() > region.size().x.min(region.size().y) {
            return Err(v.err(
                &key("region"),
                format!(
                    "a disc of radius {} m does not fit in the region",
                    size.max_radius()
                ),
                "a region at least one largest diameter wide and high",
            ));
        }
        if let Some(b) = bound {
            if !(inside(b, region.min, 0.0, per) && inside(b, region.max, 0.0, per)) {
                return Err(v.err(
                    &key("region"),
                    format!("the region reaches outside {bound_name}"),
                    "a region inside the walls (or the [domain])",
                ));
            }
        }
        // Discs inserted anywhere in the region must be inside every drum: its corners are.
        let corners = [
            region.min,
            Vec2::new(region.max.x, region.min.y),
            region.max,
            Vec2::new(region.min.x, region.max.y),
        ];
        if let Some(d) = drums
            .iter()
            .find(|d| !corners.iter().all(|&c| d.holds(c, 0.0, 0.0)))
        {
            return Err(v.err(
                &key("region"),
                format!(
                    "the region reaches outside drum `{}` (centre ({}, {}), radius {} m)",
                    walls[d.wall].name, d.centre.x, d.centre.y, d.radius
                ),
                "a region whose four corners lie inside every drum",
            ));
        }
        let name = s.name.clone().unwrap_or_else(|| format!("source{i}"));
        let sseed = s.seed.unwrap_or(i as u64);
        let r = &mut res.sources[i];
        r.name = Some(name.clone());
        r.initial = Some(s.initial.unwrap_or(0));
        r.start = Some(start);
        r.end = Some(end);
        r.velocity = Some([velocity.x, velocity.y]);
        r.omega = Some(omega);
        r.attempts = Some(attempts);
        r.seed = Some(sseed);
        sources.push(Source {
            name,
            region,
            rate,
            initial: s.initial.unwrap_or(0),
            start,
            end,
            max_count: s.max_count,
            velocity,
            omega,
            size,
            material,
            attempts,
            seed: sseed,
        });
    }
    let mut sinks = Vec::new();
    for (i, s) in raw.sinks.iter().enumerate() {
        let region = v.region(&format!("sinks[{i}].region"), s.region)?;
        let name = s.name.clone().unwrap_or_else(|| format!("sink{i}"));
        res.sinks[i].name = Some(name.clone());
        sinks.push(Sink {
            name,
            region,
            removed: 0,
            mass_removed: 0.0,
        });
    }

    // ----- masses and the time step -----
    let mut m_min = f64::INFINITY;
    let (mut m_max, mut r_min) = (0.0f64, f64::INFINITY);
    for (k, d) in discs.iter().enumerate() {
        let (m, inertia) = mass_model.mass_inertia(d.radius, materials[d.material].density);
        if !(finite(m) && m > 0.0 && finite(inertia) && inertia > 0.0) {
            return Err(v.err(
                &format!("{}.radius", origin[k]),
                format!(
                    "the disc's mass {m} kg (radius {} m, density {} kg/m³) is not a finite number > 0",
                    d.radius, materials[d.material].density
                ),
                "a radius and density giving a mass > 0",
            ));
        }
        m_min = m_min.min(m);
        m_max = m_max.max(m);
        r_min = r_min.min(d.radius);
    }
    for (i, s) in sources.iter().enumerate() {
        let (m, _) = mass_model.mass_inertia(s.size.min_radius(), materials[s.material].density);
        if !(finite(m) && m > 0.0) {
            return Err(v.err(
                &format!("sources[{i}].size"),
                format!("the smallest disc's mass {m} kg is not a finite number > 0"),
                "radii and density giving a mass > 0",
            ));
        }
        m_min = m_min.min(m);
        let big = s.size.max_radius();
        m_max = m_max.max(
            mass_model
                .mass_inertia(big, materials[s.material].density)
                .0,
        );
        r_min = r_min.min(s.size.min_radius());
    }
    let k_max = if table.is_general() {
        let r_max = discs
            .iter()
            .map(|d| d.radius)
            .chain(sources.iter().map(|s| s.size.max_radius()))
            .fold(0.0, f64::max);
        table.max_stiffness_for(r_max, max_overlap_ratio)
    } else {
        table.max_stiffness()
    };
    let dt_critical = m_min.is_finite().then(|| critical_time_step(m_min, k_max));
    let (dt, factor) = match (t.dt, t.safety_factor, dt_critical) {
        (Some(dt), _, crit) => (dt, crit.map(|c| dt / c)),
        (None, f, Some(crit)) => {
            let f = f.unwrap_or(0.1);
            (f * crit, Some(f))
        }
        (None, _, None) => return Err(v.err(
            "time.dt",
            "there are no discs and no sources, so Δt_critical is undefined and Δt must be given"
                .into(),
            "`dt = Δt` (s)",
        )),
    };
    if let Some(crit) = dt_critical {
        if dt > crit {
            return Err(v.err(
                "time.dt",
                EngineError::TimeStepTooLarge { dt, critical: crit }.to_string(),
                &format!("Δt ≤ Δt_critical = {crit:.6e} s"),
            ));
        }
    }
    motion::resolve_servo_gains(&v, &mut walls, &servos, &table, r_min, m_max, dt)?;
    if global_damping * dt >= 2.0 {
        return Err(v.err(
            "contact.global_damping",
            format!("α = {global_damping} 1/s with Δt = {dt} s gives αΔt ≥ 2"),
            "αΔt < 2 (P33)",
        ));
    }
    res.time = Some(TimeFile {
        end: Some(end_time),
        dt: Some(dt),
        safety_factor: None,
        threads: Some(threads),
    });
    res.contact = Some(ContactFile {
        normal_force: Some(normal_force),
        no_tension: Some(no_tension),
        mass_model: Some(mass_kind),
        thickness: (mass_kind == MassModelFile::Disc).then_some(thickness),
        global_damping: Some(global_damping),
        gravity: Some([gravity.x, gravity.y]),
        broad_phase: Some(broad),
        skin: match broad_phase {
            BroadPhase::VerletCells { skin } => skin,
            BroadPhase::LinkedList => None,
        },
        max_overlap_ratio: Some(max_overlap_ratio),
        normal: Some(c.normal.unwrap_or(NormalModelFile::Linear)),
        tangential: Some(c.tangential.unwrap_or(TangentialModelFile::LinearHistory)),
        rolling: Some(c.rolling.unwrap_or(RollingModelFile::None)),
        adhesion: Some(c.adhesion.unwrap_or(AdhesionModelFile::None)),
    });

    // ----- output -----
    let o = raw.output.clone().unwrap_or_default();
    let interval = v.positive(
        "output.interval",
        o.interval.unwrap_or(end_time / 100.0),
        "s",
    )?;
    let dir = o.dir.clone().unwrap_or_else(|| {
        let stem = std::path::Path::new(&ctx.file)
            .file_stem()
            .map_or("run".to_string(), |s| s.to_string_lossy().into_owned());
        format!("out/{stem}")
    });
    let checkpoint_interval = match o.checkpoint_interval {
        Some(c) => Some(v.positive("output.checkpoint_interval", c, "s")?),
        None => None,
    };
    let checkpoint_keep = o.checkpoint_keep.unwrap_or(DEFAULT_CHECKPOINT_KEEP);
    if !(1..=MAX_CHECKPOINT_KEEP).contains(&checkpoint_keep) {
        return Err(v.err(
            "output.checkpoint_keep",
            format!("{checkpoint_keep} checkpoints"),
            &format!("a whole number from 1 to {MAX_CHECKPOINT_KEEP}"),
        ));
    }
    let output = OutputSettings {
        interval,
        vtu: o.vtu.unwrap_or(true),
        csv: o.csv.unwrap_or(true),
        plots: o.plots.unwrap_or(true),
        dir: dir.clone(),
        checkpoint_interval,
        checkpoint_keep: checkpoint_keep as usize,
    };
    res.output = Some(OutputFile {
        interval: Some(interval),
        vtu: Some(output.vtu),
        csv: Some(output.csv),
        plots: Some(output.plots),
        dir: Some(dir),
        checkpoint_interval,
        checkpoint_keep: Some(checkpoint_keep),
    });

    let fields = fields_settings(&v, raw, &mut res, &walls, &discs, &sources, interval)?;

    let params = Params {
        dt,
        gravity,
        global_damping,
        normal_force: match normal_force {
            NormalForceFile::Overlap => NormalForceMode::Overlap,
            NormalForceFile::Incremental => NormalForceMode::Incremental,
        },
        no_tension,
        mass_model,
        broad_phase,
        threads,
        seed,
        max_overlap_ratio,
        domain,
        periodic: periodicity,
        ..Params::default()
    };
    params
        .validate()
        .map_err(|e| v.err("contact", e, "see docs/scenario.md"))?;
    drop(v);
    let mpi_balance = raw.mpi.as_ref().and_then(|m| m.balance).unwrap_or_default();
    let mpi_rebalance_every = raw.mpi.as_ref().and_then(|m| m.rebalance_every);
    let mpi_grid = raw.mpi.as_ref().and_then(|m| m.grid).unwrap_or_default();
    res.mpi = Some(MpiFile {
        balance: Some(mpi_balance),
        rebalance_every: mpi_rebalance_every,
        grid: Some(mpi_grid),
    });
    Ok(Scenario {
        params,
        materials,
        material_models,
        choice,
        interactions,
        walls,
        discs,
        disc_origin: origin,
        disc_hold: hold,
        import_history,
        sources,
        sinks,
        end_time,
        dt_critical,
        safety_factor: factor,
        output,
        fields,
        mpi_balance,
        mpi_rebalance_every,
        mpi_grid,
        resolved: res,
        ctx,
    })
}

/// Whether a disc at `p` of radius `r` lies inside `b`; along a periodic axis (`per`) only its
/// centre must.
fn inside(b: Aabb, p: Vec2, r: f64, per: [bool; 2]) -> bool {
    let m = r * (1.0 - OVERLAP_TOLERANCE);
    let tol = 1e-9 * (b.size().x + b.size().y);
    let (mx, my) = (if per[0] { 0.0 } else { m }, if per[1] { 0.0 } else { m });
    p.x - mx >= b.min.x - tol
        && p.x + mx <= b.max.x + tol
        && p.y - my >= b.min.y - tol
        && p.y + my <= b.max.y + tol
}

/// What a disc is checked against besides the other discs: the walls, the drums, and how the
/// disc itself moves (a drum's lining disc sits on its drum's wall).
struct Around<'a> {
    walls: &'a [Wall],
    drums: &'a [arcs::Drum],
    hold: Hold,
}

#[allow(clippy::too_many_arguments)]
fn check_disc(
    v: &V<'_>,
    discs: &[DiscInit],
    origin: &[Arc<str>],
    grid: &Grid,
    k: usize,
    around: &Around<'_>,
    bound: Option<Aabb>,
    bound_name: &str,
) -> Result<(), ScenarioError> {
    let walls = around.walls;
    let d = &discs[k];
    let key = match &*origin[k] {
        o if o.starts_with("discs[") => format!("{o}.position"),
        o if o.starts_with("lattices[") => format!("{o}.origin"),
        o => o.to_string(),
    };
    let which = |j: usize| {
        if origin[j].starts_with("discs[") {
            origin[j].to_string()
        } else {
            let first = origin.iter().position(|o| *o == origin[j]).unwrap_or(j);
            format!("disc {} of {}", j - first, origin[j])
        }
    };
    let lining_of =
        |w: usize| around.hold == Hold::With(w) && around.drums.iter().any(|dr| dr.wall == w);
    for (iw, w) in walls.iter().enumerate() {
        if lining_of(iw) {
            continue;
        }
        let dist = distance_squared_to_wall(d.position, w).sqrt();
        if dist < d.radius * (1.0 - OVERLAP_TOLERANCE) {
            return Err(v.err(
                &key,
                format!(
                    "{} at ({}, {}) with radius {} m crosses wall `{}` (centre {:.4e} m from it)",
                    which(k),
                    d.position.x,
                    d.position.y,
                    d.radius,
                    w.name,
                    dist
                ),
                &format!("discs at least (1 − {OVERLAP_TOLERANCE}) × radius from every wall"),
            ));
        }
    }
    for dr in around.drums {
        if !lining_of(dr.wall) && !dr.holds(d.position, d.radius, OVERLAP_TOLERANCE) {
            return Err(v.err(
                &key,
                format!(
                    "{} at ({}, {}) with radius {} m is outside drum `{}` (centre ({}, {}), \
                     radius {} m)",
                    which(k),
                    d.position.x,
                    d.position.y,
                    d.radius,
                    walls[dr.wall].name,
                    dr.centre.x,
                    dr.centre.y,
                    dr.radius
                ),
                &format!("discs wholly inside every drum ({})", dr.key),
            ));
        }
    }
    // A lining disc straddles its drum's wall, which bounds the domain.
    let lining = around.drums.iter().any(|dr| lining_of(dr.wall));
    if let (Some(b), false) = (bound, lining) {
        let per = grid.boundary.map_or([false; 2], |b| [b.px, b.py]);
        if !inside(b, d.position, d.radius, per) {
            return Err(v.err(
                &key,
                format!(
                    "{} at ({}, {}) with radius {} m is outside {bound_name} [{}, {}] × [{}, {}]",
                    which(k),
                    d.position.x,
                    d.position.y,
                    d.radius,
                    b.min.x,
                    b.max.x,
                    b.min.y,
                    b.max.y
                ),
                "discs wholly inside the walls (or the [domain])",
            ));
        }
    }
    let mut clash = None;
    grid.near(d.position, |j| {
        let o = &discs[j];
        let overlap = d.radius + o.radius - grid.sep(d.position, o.position).length();
        if overlap > OVERLAP_TOLERANCE * d.radius.min(o.radius) {
            clash = Some((j, overlap));
            false
        } else {
            true
        }
    });
    if let Some((j, overlap)) = clash {
        let o = &discs[j];
        return Err(v.err(
            &key,
            format!(
                "{} at ({}, {}) overlaps {} at ({}, {}) by {:.4e} m ({:.3} of the smaller radius)",
                which(k),
                d.position.x,
                d.position.y,
                which(j),
                o.position.x,
                o.position.y,
                overlap,
                overlap / d.radius.min(o.radius)
            ),
            &format!("initial overlaps up to {OVERLAP_TOLERANCE} of the smaller radius"),
        ));
    }
    Ok(())
}

/// Checks `[fields]` and fills in its defaults; `None` when the section is absent or
/// `enabled = false`.
fn fields_settings(
    v: &V<'_>,
    raw: &ScenarioFile,
    res: &mut ScenarioFile,
    walls: &[Wall],
    discs: &[DiscInit],
    sources: &[Source],
    output_interval: f64,
) -> Result<Option<FieldsSettings>, ScenarioError> {
    let Some(f) = raw.fields.clone() else {
        return Ok(None);
    };
    let enabled = f.enabled.unwrap_or(true);
    let kernel = f.kernel.unwrap_or(FieldsKernelFile::Gaussian);
    let width = match f.width {
        Some(w) => v.positive("fields.width", w, "m")?,
        None if !discs.is_empty() => {
            2.0 * discs.iter().map(|d| d.radius).sum::<f64>() / discs.len() as f64
        }
        None => match sources.iter().map(|s| s.size.max_radius()).reduce(f64::max) {
            Some(r) => 2.0 * r,
            None => {
                return Err(v.err(
                    "fields.width",
                    "no width is given and there are no discs to take it from".into(),
                    "`width = w` (m), a finite number > 0, e.g. the mean disc diameter",
                ))
            }
        },
    };
    let spacing = match f.spacing {
        Some(h) => {
            let h = v.positive("fields.spacing", h, "m")?;
            if h > width {
                return Err(v.err(
                    "fields.spacing",
                    format!("{h} m is larger than the kernel width {width} m"),
                    "0 < spacing ≤ width (m); width/2 or finer is advised",
                ));
            }
            h
        }
        None => 0.5 * width,
    };
    let interval = v.positive(
        "fields.interval",
        f.interval.unwrap_or(output_interval),
        "s",
    )?;
    let window = f.window.unwrap_or(1);
    if window == 0 {
        return Err(v.err(
            "fields.window",
            "0 samples per frame".into(),
            "a whole number of samples ≥ 1 (1: a frame per sample)",
        ));
    }
    let profile = f.profile.unwrap_or(FieldsProfileFile::Y);
    let region = match f.region {
        Some(r) => v.region("fields.region", r)?,
        None => {
            let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
            let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
            for w in walls {
                lo = lo.min(w.p.min(w.q));
                hi = hi.max(w.p.max(w.q));
            }
            for d in discs {
                let r = Vec2::new(d.radius, d.radius);
                lo = lo.min(d.position - r);
                hi = hi.max(d.position + r);
            }
            for s in sources {
                lo = lo.min(s.region.min);
                hi = hi.max(s.region.max);
            }
            if !(lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite()) {
                return Err(v.err(
                    "fields.region",
                    "no region is given and there are no walls, discs or sources to put the \
                     grid on"
                        .into(),
                    "`region = [[x0, y0], [x1, y1]]` (m)",
                ));
            }
            Aabb { min: lo, max: hi }
        }
    };
    // The largest cut-off (Lucy's, √(56/5) w) bounds the grid from above.
    let c = 3.35 * width;
    let size = region.size();
    let nodes = ((size.x + 2.0 * c) / spacing + 2.0) * ((size.y + 2.0 * c) / spacing + 2.0);
    if nodes.is_nan() || nodes > MAX_FIELD_NODES {
        return Err(v.err(
            "fields.spacing",
            format!(
                "a grid of spacing {spacing} m over {} × {} m (grown by the cut-off) has \
                 {nodes:.3e} nodes",
                size.x, size.y
            ),
            &format!(
                "at most {MAX_FIELD_NODES:.0e} nodes: a coarser spacing, a smaller width or \
                 a smaller `region`"
            ),
        ));
    }
    res.fields = Some(FieldsFile {
        enabled: Some(enabled),
        kernel: Some(kernel),
        width: Some(width),
        spacing: Some(spacing),
        interval: Some(interval),
        window: Some(window),
        profile: Some(profile),
        region: Some([[region.min.x, region.min.y], [region.max.x, region.max.y]]),
    });
    Ok(enabled.then_some(FieldsSettings {
        kernel,
        width,
        spacing,
        interval,
        window,
        profile,
        region,
    }))
}

/// k_n and k_s (N/m) of material `i`. Without `k_n`, every pair must be Hertzian (`[contact]
/// normal = "hertz"` and no `[[interactions]]` entry choosing `"linear"`): the linear
/// coefficients are then read only where no modulus applies — k_s by a `linear_history`
/// tangential spring, so it must be given there, and the servo walls' gain bound — and k_n
/// stands in as E × 1 m, stiffer than a Hertz contact of any disc smaller than 1 m
/// (S_n = 2E*a ≤ E R), so a bound computed from it errs on the stable side.
fn stiffnesses(
    v: &V,
    raw: &ScenarioFile,
    i: usize,
    m: &crate::schema::MaterialFile,
) -> Result<(f64, f64), ScenarioError> {
    let key = |k: &str| format!("materials[{i}].{k}");
    if let Some(k_n) = m.k_n {
        let k_n = v.positive(&key("k_n"), k_n, "N/m")?;
        let k_s = v.positive(&key("k_s"), m.k_s.unwrap_or(k_n), "N/m")?;
        return Ok((k_n, k_s));
    }
    let c = raw.contact.clone().unwrap_or_default();
    let choice = crate::models::choice(&c);
    // The choice of each [[interactions]] entry, its unset keys from [contact].
    let pair_choice = |o: &crate::schema::InteractionFile| {
        crate::models::choice(&ContactFile {
            normal: o.normal.or(c.normal),
            tangential: o.tangential.or(c.tangential),
            ..ContactFile::default()
        })
    };
    let hertz = dem2d_engine::NormalModel::Hertz;
    if choice.normal != hertz
        || raw
            .interactions
            .iter()
            .any(|o| pair_choice(o).normal != hertz)
    {
        return Err(v.err(
            &key("k_n"),
            "k_n is missing: the linear normal model needs it".into(),
            "a normal stiffness k_n > 0 (N/m), or normal = \"hertz\" in [contact] (and in every \
             [[interactions]] entry) so that the stiffnesses come from youngs_modulus and \
             poisson_ratio",
        ));
    }
    let Some(e) = m.youngs_modulus else {
        return Err(v.err(
            &key("youngs_modulus"),
            "normal = \"hertz\" needs the Young's modulus, which is missing".into(),
            "youngs_modulus E > 0 (Pa) and poisson_ratio ν in (−1, 0.5)",
        ));
    };
    // E (Pa) × 1 m.
    let k_n = v.positive(&key("youngs_modulus"), e, "Pa")?;
    let linear = dem2d_engine::TangentialModel::LinearHistory;
    let tangential_linear = choice.tangential == linear
        || raw
            .interactions
            .iter()
            .any(|o| pair_choice(o).tangential == linear);
    let k_s =
        match m.k_s {
            Some(k) => v.positive(&key("k_s"), k, "N/m")?,
            None if tangential_linear => return Err(v.err(
                &key("k_s"),
                "k_s is missing: tangential = \"linear_history\" needs it when k_n is not given"
                    .into(),
                "a tangential stiffness k_s > 0 (N/m), or tangential = \"mindlin\"",
            )),
            None => k_n,
        };
    Ok((k_n, k_s))
}
