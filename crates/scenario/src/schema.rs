//! The raw scenario file, as written: every section and key, with serde. Unknown keys are
//! refused (`deny_unknown_fields`); values are checked later, in [`crate::validate`].
//! `Option` fields are the ones with a default; [`crate::validate`] fills them in, and the
//! filled-in file is what `run.toml` shows. Units are SI throughout.

use serde::{Deserialize, Serialize};

/// Whole numbers (counts, seeds, sizes) that may also be written as integral floats, e.g.
/// `count = 1e6`: a float with a fraction, below 0, above 2⁵³ or beyond the type is refused.
mod whole {
    use serde::de::{self, Deserializer, Visitor};
    use std::fmt;

    struct Whole;

    impl Visitor<'_> for Whole {
        type Value = u64;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a whole number ≥ 0 (an integer, or a float such as 1e6 with no fraction)")
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
            Ok(v)
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
            u64::try_from(v).map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
        }

        fn visit_f64<E: de::Error>(self, v: f64) -> Result<u64, E> {
            if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v <= 9_007_199_254_740_992.0 {
                Ok(v as u64)
            } else {
                Err(E::invalid_value(de::Unexpected::Float(v), &self))
            }
        }
    }

    fn of<'de, D: Deserializer<'de>, T: TryFrom<u64>>(d: D) -> Result<T, D::Error> {
        let v = d.deserialize_any(Whole)?;
        T::try_from(v).map_err(|_| {
            de::Error::invalid_value(de::Unexpected::Unsigned(v), &"a smaller whole number")
        })
    }

    /// A `u32`.
    pub fn u32<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
        of(d)
    }

    /// An optional `u32`.
    pub fn opt_u32<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u32>, D::Error> {
        of(d).map(Some)
    }

    /// An optional `u64`.
    pub fn opt_u64<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
        of(d).map(Some)
    }

    /// An optional `usize`.
    pub fn opt_usize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
        of(d).map(Some)
    }
}

/// A point or vector `[x, y]` (m, m/s, m/s² … as the key says).
pub type Pair = [f64; 2];

/// A rectangle given by two opposite corners `[[x0, y0], [x1, y1]]` (m), in any order.
pub type Region = [Pair; 2];

/// The whole file.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Seed of every random choice of the run (fills, jitter, sources). Default 0.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub seed: Option<u64>,
    /// Optional box outside which a disc stops the run.
    pub domain: Option<DomainFile>,
    /// The contact model, mass model, gravity, broad phase.
    pub contact: Option<ContactFile>,
    /// End time, time step, threads.
    pub time: Option<TimeFile>,
    /// Snapshots and time series.
    pub output: Option<OutputFile>,
    /// Coarse-grained continuum fields computed during the run.
    pub fields: Option<FieldsFile>,
    /// How a run under `mpirun` splits the domain among the ranks.
    pub mpi: Option<MpiFile>,
    /// Materials, referred to by name.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub materials: Vec<MaterialFile>,
    /// Straight walls (segments).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<WallFile>,
    /// Rectangular boxes of four walls.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boxes: Vec<BoxFile>,
    /// Circular-arc walls.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub arcs: Vec<ArcFile>,
    /// Rotating drums: whole circles touched from inside.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub drums: Vec<DrumFile>,
    /// Single discs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub discs: Vec<DiscFile>,
    /// Blocks of discs on a square or hexagonal lattice.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lattices: Vec<LatticeFile>,
    /// Random non-overlapping fills of a rectangle.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fills: Vec<FillFile>,
    /// Inlets inserting discs during the run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sources: Vec<SourceFile>,
    /// Regions removing the discs that enter them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sinks: Vec<SinkFile>,
    /// Overrides of the contact model or coefficients for one pair of materials.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interactions: Vec<InteractionFile>,
    /// Discs taken from an earlier run or a CSV table (before every other initial disc).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub imports: Vec<ImportFile>,
}

/// `[[imports]]`: the discs of a finished run's final state (`run = "DIR"`) or of a CSV table
/// (`csv = "FILE"`); paths relative to the working directory.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ImportFile {
    /// A dem2d run's output folder: its newest checkpoint, else its newest snapshot.
    pub run: Option<String>,
    /// A CSV table of discs (columns x, y, radius; vx, vy, omega, material, fixed optional).
    pub csv: Option<String>,
    /// Displacement added to every imported centre (m). Default [0, 0].
    pub shift: Option<Pair>,
    /// Keep only the discs whose centre (after the shift) lies in this rectangle (m).
    pub region: Option<Region>,
    /// Set every imported velocity and spin to 0. Default false.
    pub zero_velocities: Option<bool>,
    /// Overlap allowed between imported discs, and with walls, as a fraction of the smaller
    /// radius. Default `contact.max_overlap_ratio`.
    pub overlap_tolerance: Option<f64>,
    /// Material of the CSV rows without one. Required when the table has no `material` column.
    pub material: Option<String>,
}

/// `[domain]`: the run stops when a disc centre leaves this box; along a periodic axis the box
/// is the periodic cell.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DomainFile {
    /// Lower-left corner (m).
    pub min: Pair,
    /// Upper-right corner (m).
    pub max: Pair,
    /// Periodic axes: `[]` (default), `["x"]`, `["y"]` or `["x", "y"]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<Vec<String>>,
    /// Lees–Edwards shear rate γ̇ (1/s) of a doubly periodic cell. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_rate: Option<f64>,
    /// Start the discs on the shear profile u_x = γ̇ (y − y_mid) (added to their velocity).
    /// Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_profile: Option<bool>,
}

/// `[[materials]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Name, used by walls and discs.
    pub name: String,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Normal stiffness k_n (N/m). Required unless every pair's normal model is `"hertz"`
    /// (then the stiffnesses come from the moduli).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_n: Option<f64>,
    /// Tangential stiffness k_s (N/m). Default: k_n. Required with `tangential =
    /// "linear_history"` when `k_n` is not given.
    pub k_s: Option<f64>,
    /// Friction coefficient tan φ_μ. Default 0.5.
    pub friction: Option<f64>,
    /// Cohesion c (N). Default 0.
    pub cohesion: Option<f64>,
    /// Damping ratio ζ of the contact dashpot (fraction of critical). Default 0.1 unless
    /// `beta` is given.
    pub damping_ratio: Option<f64>,
    /// β (s): c_n = β k_n, c_s = β k_s (P25). Excludes `damping_ratio`.
    pub beta: Option<f64>,
    /// Young's modulus E (Pa), for `normal = "hertz"` and `tangential = "mindlin"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Poisson ratio ν in (−1, 0.5), with `youngs_modulus`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
    /// Coefficient of restitution e in (0, 1]. Excludes `damping_ratio` and `beta`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Rolling friction μ_r, for a rolling model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rolling_friction: Option<f64>,
    /// Rolling damping η_r of `rolling = "epsd"`. Default 0.3.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rolling_damping: Option<f64>,
    /// Surface energy γ (J/m²), for `adhesion = "dmt"` or `"jkr"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface_energy: Option<f64>,
    /// Liquid bridge volume V (m³), for `adhesion = "capillary"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub liquid_volume: Option<f64>,
    /// Surface tension σ of the liquid (N/m), for `adhesion = "capillary"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface_tension: Option<f64>,
    /// Contact angle θ of the liquid (rad), for `adhesion = "capillary"`. Default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_angle: Option<f64>,
}

/// `[[interactions]]`: one pair of materials with its own models or coefficients.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InteractionFile {
    /// The two materials, by name (the same name twice for a material with itself).
    pub materials: [String; 2],
    /// Normal model of the pair.
    pub normal: Option<NormalModelFile>,
    /// Tangential model of the pair.
    pub tangential: Option<TangentialModelFile>,
    /// Rolling model of the pair.
    pub rolling: Option<RollingModelFile>,
    /// Adhesion model of the pair.
    pub adhesion: Option<AdhesionModelFile>,
    /// k_n (N/m).
    pub k_n: Option<f64>,
    /// k_s (N/m).
    pub k_s: Option<f64>,
    /// tan φ_μ.
    pub friction: Option<f64>,
    /// Cohesion c (N).
    pub cohesion: Option<f64>,
    /// Damping ratio ζ.
    pub damping_ratio: Option<f64>,
    /// β (s).
    pub beta: Option<f64>,
    /// Restitution e.
    pub restitution: Option<f64>,
    /// μ_r.
    pub rolling_friction: Option<f64>,
    /// η_r.
    pub rolling_damping: Option<f64>,
    /// γ (J/m²).
    pub surface_energy: Option<f64>,
    /// V (m³).
    pub liquid_volume: Option<f64>,
    /// σ (N/m).
    pub surface_tension: Option<f64>,
    /// θ (rad).
    pub contact_angle: Option<f64>,
}

/// Normal contact model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalModelFile {
    /// F = k_n δ.
    Linear,
    /// F = 4/3 E* √R* δ^{3/2}.
    Hertz,
}

/// Tangential contact model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialModelFile {
    /// Spring k_s with history.
    LinearHistory,
    /// Spring 8 G* a.
    Mindlin,
}

/// Rolling-resistance model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RollingModelFile {
    /// None.
    None,
    /// M = μ_r R* F_n.
    ConstantTorque,
    /// Elastic–plastic spring–dashpot.
    Epsd,
}

/// Adhesion model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AdhesionModelFile {
    /// Constant cohesion only.
    None,
    /// DMT.
    Dmt,
    /// JKR.
    Jkr,
    /// Liquid bridge.
    Capillary,
}

/// Normal-force mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalForceFile {
    /// F_n = k_n δ.
    Overlap,
    /// The paper's increments (P10, P13).
    Incremental,
}

/// Mass model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MassModelFile {
    /// m = ρπR²t, I = ½mR².
    Disc,
    /// m = 4/3 πR³ρ, I = 2/5 mR².
    Sphere,
    /// Sphere mass, disc inertia.
    SphereDiscInertia,
}

/// Broad phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BroadPhaseFile {
    /// Cell grid with a Verlet skin.
    Verlet,
    /// The paper's linked list, rebuilt every step.
    LinkedList,
}

/// `[contact]`: contact law, mass model, gravity, global damping, broad phase.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactFile {
    /// `"overlap"` (default) or `"incremental"`.
    pub normal_force: Option<NormalForceFile>,
    /// Clamp the normal force at ≥ 0. Default true.
    pub no_tension: Option<bool>,
    /// `"disc"` (default), `"sphere"` or `"sphere-disc-inertia"`.
    pub mass_model: Option<MassModelFile>,
    /// Disc thickness t (m) of the disc mass model. Default: 2 × the largest radius.
    pub thickness: Option<f64>,
    /// Global damping α (1/s). Default 0.
    pub global_damping: Option<f64>,
    /// Gravity (m/s²). Default [0, −9.81].
    pub gravity: Option<Pair>,
    /// `"verlet"` (default) or `"linked-list"`.
    pub broad_phase: Option<BroadPhaseFile>,
    /// Verlet skin (m). Default 0.2 × the largest radius.
    pub skin: Option<f64>,
    /// The run stops when an overlap exceeds this fraction of the smaller radius. Default 0.5.
    pub max_overlap_ratio: Option<f64>,
    /// Normal model of every pair: `"linear"` (default) or `"hertz"`.
    pub normal: Option<NormalModelFile>,
    /// Tangential model: `"linear_history"` (default) or `"mindlin"`.
    pub tangential: Option<TangentialModelFile>,
    /// Rolling model: `"none"` (default), `"constant_torque"` or `"epsd"`.
    pub rolling: Option<RollingModelFile>,
    /// Adhesion model: `"none"` (default), `"dmt"`, `"jkr"` or `"capillary"`.
    pub adhesion: Option<AdhesionModelFile>,
}

/// `[time]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimeFile {
    /// End of the run (s). Required.
    pub end: Option<f64>,
    /// Time step Δt (s). Excludes `safety_factor`.
    pub dt: Option<f64>,
    /// Δt = safety_factor × Δt_critical. Default 0.1 when `dt` is not given.
    pub safety_factor: Option<f64>,
    /// Worker threads (0: all cores). Default 1.
    #[serde(default, deserialize_with = "whole::opt_usize")]
    pub threads: Option<usize>,
}

/// `[output]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    /// Simulated time between snapshots and time-series rows (s). Default time.end / 100.
    pub interval: Option<f64>,
    /// Write VTK snapshots. Default true.
    pub vtu: Option<bool>,
    /// Write the time series. Default true.
    pub csv: Option<bool>,
    /// Write PNG plots. Default true.
    pub plots: Option<bool>,
    /// Output folder. Default `out/<scenario file stem>`.
    pub dir: Option<String>,
    /// Simulated time between checkpoints (s), written to `<dir>/checkpoints/`. Default: none.
    pub checkpoint_interval: Option<f64>,
    /// Checkpoints kept (the newest ones). Default 3.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub checkpoint_keep: Option<u64>,
}

/// `[mpi]`: the domain decomposition of a run under `mpirun` (ignored by a serial run).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MpiFile {
    /// How the slabs are cut at each reordering by cell: `"count"` (equal disc counts,
    /// default), `"work"` (equal work by the sweep's cost model) or `"time"` (the cost model
    /// scaled by each rank's measured time per unit of it).
    pub balance: Option<MpiBalanceFile>,
    /// Every how many neighbour-list builds the slabs are cut anew (a whole number ≥ 0; 0:
    /// never after the first cut). Default: at the serial run's reorderings by cell.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub rebalance_every: Option<u64>,
    /// How the ranks share the domain: `"auto"` (default: the grid of least ghost area),
    /// `"slabs"` (whole cell rows) or `[columns, rows]` (a grid of that shape).
    pub grid: Option<MpiGridFile>,
}

/// `[mpi] grid`: `"auto"`, `"slabs"` or `[columns, rows]` (whole numbers ≥ 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MpiGridFile {
    /// The shape of least ghost area for the rank count.
    #[default]
    Auto,
    /// Slabs of whole cell rows.
    Slabs,
    /// `[columns, rows]`.
    Shape([u64; 2]),
}

impl Serialize for MpiGridFile {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            MpiGridFile::Auto => s.serialize_str("auto"),
            MpiGridFile::Slabs => s.serialize_str("slabs"),
            MpiGridFile::Shape(shape) => shape.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for MpiGridFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, SeqAccess, Visitor};
        struct GridVisitor;
        const EXPECTED: &str =
            "\"auto\", \"slabs\" or [columns, rows] (two whole numbers ≥ 1, e.g. [2, 3])";
        impl<'de> Visitor<'de> for GridVisitor {
            type Value = MpiGridFile;

            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(EXPECTED)
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "auto" => Ok(MpiGridFile::Auto),
                    "slabs" => Ok(MpiGridFile::Slabs),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut shape = [0u64; 2];
                for (k, slot) in shape.iter_mut().enumerate() {
                    let v: i64 = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(k, &self))?;
                    if v < 1 {
                        return Err(de::Error::invalid_value(de::Unexpected::Signed(v), &self));
                    }
                    *slot = v as u64;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(MpiGridFile::Shape(shape))
            }
        }
        d.deserialize_any(GridVisitor)
    }
}

/// `[mpi] balance`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MpiBalanceFile {
    /// Equal disc counts.
    #[default]
    Count,
    /// Equal work: a disc, its candidate pairs and its touching pairs weighted by their cost.
    Work,
    /// Equal measured time: the cost model scaled on each rank by the engine's time per unit
    /// of modelled work since the last cut.
    Time,
}

/// Coarse-graining kernel of `[fields]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldsKernelFile {
    /// Gaussian cut off at 3 w.
    Gaussian,
    /// Lucy's quartic polynomial, cut off at √(56/5) w.
    Lucy,
}

/// Profile axis of `[fields]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldsProfileFile {
    /// Fields of y, averaged along x (`profile_y*.csv`).
    Y,
    /// Fields of x, averaged along y (`profile_x*.csv`).
    X,
    /// No profiles.
    None,
}

/// `[fields]`: coarse-grained continuum fields (dem2d-fields) sampled during the run and
/// written to `<output dir>/fields/`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FieldsFile {
    /// Compute the fields. Default true (when the section is present).
    pub enabled: Option<bool>,
    /// `"gaussian"` (default) or `"lucy"`.
    pub kernel: Option<FieldsKernelFile>,
    /// Kernel width w (m). Default: the mean diameter of the initial discs (else 2 × the
    /// largest radius a source inserts).
    pub width: Option<f64>,
    /// Grid spacing (m). Default w/2.
    pub spacing: Option<f64>,
    /// Simulated time between samples (s). Default `output.interval`.
    pub interval: Option<f64>,
    /// Samples averaged into one output frame. Default 1.
    #[serde(default, deserialize_with = "whole::opt_u32")]
    pub window: Option<u32>,
    /// `"y"` (default), `"x"` or `"none"`.
    pub profile: Option<FieldsProfileFile>,
    /// Rectangle the grid covers, grown by the kernel's cut-off on every side (m). Default:
    /// the box of the walls, the initial discs and the sources' regions.
    pub region: Option<Region>,
}

/// A wall's prescribed motion: at most one translation (`constant`, `piecewise`, `periodic`),
/// optionally with a `rotation` about a centre it carries; or a `servo` alone.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotionFile {
    /// `constant = [vx, vy]` (m/s).
    pub constant: Option<Pair>,
    /// `piecewise = [[t, vx, vy], ...]`: from t (s) on, velocity (vx, vy) (m/s).
    pub piecewise: Option<Vec<[f64; 3]>>,
    /// `periodic = { amplitude = [ax, ay], frequency = f, phase = φ }`:
    /// d(t) = A (sin(2πft + φ) − sin φ).
    pub periodic: Option<PeriodicFile>,
    /// `rotation = { centre = [x, y], omega = ω }`: rigid rotation about the centre, which
    /// moves with the translation if one is given.
    pub rotation: Option<RotationFile>,
    /// `servo = { pressure, axis, gain | gain_fraction, max_speed, tangential }`: pressure
    /// control along an axis; excludes every other motion.
    pub servo: Option<ServoFile>,
}

/// `periodic = { amplitude = [ax, ay], frequency = f, phase = φ }`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicFile {
    /// Amplitude (m).
    pub amplitude: Pair,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Phase (rad). Default 0.
    pub phase: Option<f64>,
}

/// `rotation = { centre = [x, y], omega = ω }`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RotationFile {
    /// Centre of rotation at t = 0 (m).
    pub centre: Pair,
    /// Angular velocity (rad/s), counter-clockwise positive.
    pub omega: f64,
}

/// The direction in which a servo wall advances into the bed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub enum AxisFile {
    /// +x.
    #[serde(rename = "x", alias = "+x")]
    PlusX,
    /// −x.
    #[serde(rename = "-x")]
    MinusX,
    /// +y.
    #[serde(rename = "y", alias = "+y")]
    PlusY,
    /// −y.
    #[serde(rename = "-y")]
    MinusY,
}

/// `servo = { pressure = P, axis = "-y", gain = g, max_speed = v, tangential = u }`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ServoFile {
    /// Pressure to hold: force per unit length of the wall (N/m), > 0.
    pub pressure: f64,
    /// Direction in which the wall advances into the bed: "x", "-x", "y" or "-y".
    pub axis: AxisFile,
    /// Gain g (m²/(N·s)); excludes `gain_fraction`.
    pub gain: Option<f64>,
    /// Gain as a fraction of the stable limit g_max, in (0, 1]. Default 0.5 (when `gain` is
    /// not given).
    pub gain_fraction: Option<f64>,
    /// Largest servo speed (m/s), > 0.
    pub max_speed: f64,
    /// Constant speed along the wall, from p towards q (m/s). Default 0.
    pub tangential: Option<f64>,
}

/// `[[walls]]`: a segment from p to q.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WallFile {
    /// Name in the outputs. Default `wall<index>`.
    pub name: Option<String>,
    /// Start point (m).
    pub p: Pair,
    /// End point (m).
    pub q: Pair,
    /// Material name.
    pub material: String,
    /// Constant velocity (m/s); excludes `motion`.
    pub velocity: Option<Pair>,
    /// Prescribed motion; excludes `velocity`.
    pub motion: Option<MotionFile>,
}

/// `[[boxes]]`: four walls `<name>_bottom`, `_right`, `_top`, `_left`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BoxFile {
    /// Prefix of the four wall names. Default `box` (then `box<index>` after the first).
    pub name: Option<String>,
    /// Lower-left inner corner (m).
    pub min: Pair,
    /// Upper-right inner corner (m).
    pub max: Pair,
    /// Material name.
    pub material: String,
}

/// The side of an arc the discs touch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ArcSideFile {
    /// From inside the circle.
    Inside,
    /// From outside the circle.
    Outside,
}

/// `[[arcs]]`: a circular arc from angle `start` to `end` (degrees, counter-clockwise).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ArcFile {
    /// Name in the outputs. Default `arc<index>`.
    pub name: Option<String>,
    /// Centre (m).
    pub centre: Pair,
    /// Radius (m), > 0.
    pub radius: f64,
    /// Start angle (degrees, counter-clockwise from +x). Default 0.
    pub start: Option<f64>,
    /// End angle (degrees), start < end ≤ start + 360. Default start + 360 (a whole circle).
    pub end: Option<f64>,
    /// The side the discs touch. Default `inside`.
    pub side: Option<ArcSideFile>,
    /// Material name.
    pub material: String,
    /// Constant velocity (m/s); excludes `motion`.
    pub velocity: Option<Pair>,
    /// Prescribed motion (as for `[[walls]]`, no servo); excludes `velocity`.
    pub motion: Option<MotionFile>,
}

/// A drum's wall: smooth, or lined with driven discs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RoughnessFile {
    /// The bare circular wall.
    Smooth,
    /// Lined with discs that turn rigidly with the drum.
    Discs,
}

/// `[[drums]]`: a whole circle touched from inside, rotating at `omega` about its centre.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DrumFile {
    /// Name in the outputs. Default `drum` (then `drum<index>` after the first).
    pub name: Option<String>,
    /// Centre (m).
    pub centre: Pair,
    /// Inner radius (m), > 0.
    pub radius: f64,
    /// Angular velocity (rad/s), counter-clockwise positive. Default 0.
    pub omega: Option<f64>,
    /// Material name of the wall.
    pub material: String,
    /// `smooth` (default) or `discs`: lined with driven discs.
    pub roughness: Option<RoughnessFile>,
    /// Radius of the lining discs (m); required with `roughness = "discs"`.
    pub lining_radius: Option<f64>,
    /// Material of the lining discs. Default the drum's material.
    pub lining_material: Option<String>,
}

/// A distribution of radii (m).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum SizeFile {
    /// `{ fixed = R }`.
    Fixed(f64),
    /// `{ uniform = { min, max } }`.
    Uniform {
        /// Smallest radius (m).
        min: f64,
        /// Largest radius (m).
        max: f64,
    },
    /// `{ normal = { mean, std_dev, min, max } }`, truncated to [min, max].
    Normal {
        /// Mean (m).
        mean: f64,
        /// Standard deviation (m).
        std_dev: f64,
        /// Smallest radius (m).
        min: f64,
        /// Largest radius (m).
        max: f64,
    },
    /// `{ choice = [[R, weight], ...] }`.
    Choice(Vec<Pair>),
}

/// `[[discs]]`: one disc.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DiscFile {
    /// Centre (m).
    pub position: Pair,
    /// Velocity (m/s). Default [0, 0].
    pub velocity: Option<Pair>,
    /// Angular velocity, counter-clockwise (rad/s). Default 0.
    pub omega: Option<f64>,
    /// Radius (m).
    pub radius: f64,
    /// Material name.
    pub material: String,
    /// `true`: the discs never move (a rough floor or wall of glued grains). Default false;
    /// excludes `moves_with`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed: Option<bool>,
    /// Name of a wall whose motion (translation, rotation, servo) the discs follow rigidly.
    /// Default none; excludes `fixed = true`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves_with: Option<String>,
}

/// Lattice kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LatticeKind {
    /// Rows and columns `spacing` apart.
    Square,
    /// Rows √3/2 × spacing apart, odd rows shifted by spacing/2.
    Hex,
}

/// `[[lattices]]`: a block of nx × ny discs.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeFile {
    /// `"square"` or `"hex"`.
    pub kind: LatticeKind,
    /// Centre of the lower-left disc (m).
    pub origin: Pair,
    /// Discs per row.
    #[serde(deserialize_with = "whole::u32")]
    pub nx: u32,
    /// Rows.
    #[serde(deserialize_with = "whole::u32")]
    pub ny: u32,
    /// Centre distance of neighbours (m). Default 2 × radius (required with `size`).
    pub spacing: Option<f64>,
    /// Radius (m); excludes `size`.
    pub radius: Option<f64>,
    /// Size distribution of the discs on the sites; excludes `radius`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<SizeFile>,
    /// Material name.
    pub material: String,
    /// Each centre moves by a uniform random amount in [−jitter, jitter] per axis (m). Default 0.
    pub jitter: Option<f64>,
    /// Velocity of every disc (m/s). Default [0, 0].
    pub velocity: Option<Pair>,
    /// Standard deviation σ of a random Gaussian velocity per component (m/s), made zero-mean
    /// over the entry after drawing. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_spread: Option<f64>,
    /// Seed of the jitter, the sizes and the velocities (combined with the file's seed).
    /// Default: the lattice's index.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub seed: Option<u64>,
    /// `true`: the discs never move (a rough floor or wall of glued grains). Default false;
    /// excludes `moves_with`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed: Option<bool>,
    /// Name of a wall whose motion (translation, rotation, servo) the discs follow rigidly.
    /// Default none; excludes `fixed = true`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves_with: Option<String>,
}

/// `[[fills]]`: random non-overlapping discs in a rectangle.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FillFile {
    /// The rectangle; each disc lies wholly inside (m).
    pub region: Region,
    /// Radius (m); excludes `size`.
    pub radius: Option<f64>,
    /// Size distribution; excludes `radius`.
    pub size: Option<SizeFile>,
    /// Number of discs; excludes `fraction`.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub count: Option<u64>,
    /// Area fraction of the rectangle to cover; excludes `count`.
    pub fraction: Option<f64>,
    /// Material name.
    pub material: String,
    /// Velocity of every disc (m/s). Default [0, 0].
    pub velocity: Option<Pair>,
    /// Standard deviation σ of a random Gaussian velocity per component (m/s), made zero-mean
    /// over the entry after drawing. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_spread: Option<f64>,
    /// Seed (combined with the file's seed). Default: the fill's index.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub seed: Option<u64>,
    /// Random placements tried per disc before giving up. Default 1000.
    #[serde(default, deserialize_with = "whole::opt_u32")]
    pub attempts: Option<u32>,
    /// `true`: the discs never move (a rough floor or wall of glued grains). Default false;
    /// excludes `moves_with`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed: Option<bool>,
    /// Name of a wall whose motion (translation, rotation, servo) the discs follow rigidly.
    /// Default none; excludes `fixed = true`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moves_with: Option<String>,
}

/// `[[sources]]`: an inlet.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SourceFile {
    /// Name. Default `source<index>`.
    pub name: Option<String>,
    /// Where disc centres are placed; each disc lies wholly inside (m).
    pub region: Region,
    /// Discs per second (1/s).
    pub rate: f64,
    /// Discs inserted at once at `start`. Default 0.
    #[serde(default, deserialize_with = "whole::opt_u32")]
    pub initial: Option<u32>,
    /// Start time (s). Default 0.
    pub start: Option<f64>,
    /// End time (s). Default inf.
    pub end: Option<f64>,
    /// Stop after this many discs. Default: no limit.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub max_count: Option<u64>,
    /// Velocity of inserted discs (m/s). Default [0, 0].
    pub velocity: Option<Pair>,
    /// Angular velocity of inserted discs (rad/s). Default 0.
    pub omega: Option<f64>,
    /// Radius (m); excludes `size`.
    pub radius: Option<f64>,
    /// Size distribution; excludes `radius`.
    pub size: Option<SizeFile>,
    /// Material name.
    pub material: String,
    /// Random placements tried per disc and step. Default 20.
    #[serde(default, deserialize_with = "whole::opt_u32")]
    pub attempts: Option<u32>,
    /// Seed (combined with the file's seed). Default: the source's index.
    #[serde(default, deserialize_with = "whole::opt_u64")]
    pub seed: Option<u64>,
}

/// `[[sinks]]`: discs whose centre enters `region` are removed.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SinkFile {
    /// Name. Default `sink<index>`.
    pub name: Option<String>,
    /// The rectangle (m).
    pub region: Region,
}
