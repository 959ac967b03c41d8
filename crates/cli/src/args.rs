//! Command-line arguments (clap derive).

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// dem2d: a 2D soft-disc DEM simulator (Cundall–Strack contacts, Choi & Sah).
///
/// Exit codes: 0 success; 1 the run stopped on a physics check (blow-up); 2 bad input
/// (scenario file, --set, flags); 3 output could not be written; 130 interrupted (Ctrl-C,
/// SIGTERM) after writing a checkpoint.
#[derive(Debug, Parser)]
#[command(
    name = "dem2d",
    version,
    about = "dem2d: a 2D soft-disc DEM simulator (Cundall–Strack contacts, after Choi & Sah). \
             Commands: run, check, render, fields, bench, export, discharge, shear, repose (docs/cli.md).",
    long_about = None,
    after_help = "Exit codes: 0 success; 1 the run stopped on a physics check (blow-up); 2 bad \
                  input (scenario file, --set, flags); 3 output could not be written; 130 \
                  interrupted (Ctrl-C, SIGTERM) after writing a checkpoint."
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario, writing its outputs (timeseries.csv, .vtu/.pvd snapshots, plots, run.toml).
    Run(RunArgs),
    /// Validate a scenario and print what the run will use (discs, masses, Δt, damping, cells).
    Check(CheckArgs),
    /// Turn a run's output folder into PNG frames and an animated GIF (MP4 with ffmpeg).
    Render(RenderArgs),
    /// Time a standard benchmark case (dense, settling, flowing, shear).
    Bench(BenchArgs),
    /// Coarse-grain a finished run into continuum fields (.vti, CSV profiles, PNG maps).
    Fields(FieldsArgs),
    /// Write a finished run's final discs as a CSV table ([[imports]] csv = "FILE" reads it).
    Export(ExportArgs),
    /// A silo's discharge rate from its sinks (runs with [[sinks]]); a Beverloo fit over outlets.
    Discharge(DischargeArgs),
    /// Effective friction μ and inertial number I of plane-shear runs; a μ(I) plot.
    Shear(ShearArgs),
    /// Measure the dynamic angle of repose of a finished rotating-drum run.
    Repose(ReposeArgs),
}

/// `dem2d discharge`.
#[derive(Debug, Args)]
#[command(
    override_usage = "dem2d discharge DIR... [--outlets D1,D2,... --diameter d --density RHO2D \
                      [--gravity g] [--plot FILE]]"
)]
pub struct DischargeArgs {
    /// Output folders of runs with sinks (timeseries.csv with `sink_removed`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The outlet width of each run, in the order of the folders (m): fits Beverloo's law.
    #[arg(long, value_delimiter = ',', value_name = "D1,D2,...")]
    pub outlets: Vec<f64>,
    /// Mean disc diameter d (m), for the fit's k.
    #[arg(long, value_name = "d")]
    pub diameter: Option<f64>,
    /// Bulk density of the packing ρ_2D = φ ρ × thickness (kg/m²), for the fit's C.
    #[arg(long, value_name = "RHO2D")]
    pub density: Option<f64>,
    /// Gravity g (m/s²).
    #[arg(long, default_value_t = 9.81)]
    pub gravity: f64,
    /// Where to draw the fit (PNG): W^{2/3} against D.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// `dem2d shear`.
#[derive(Debug, Args)]
#[command(override_usage = "dem2d shear DIR... [--wall NAME] [--from T] [--plot FILE]")]
pub struct ShearArgs {
    /// Output folders of plane-shear runs (fixed bottom plate, top plate driven by a wall).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The wall that drives the top plate.
    #[arg(long, default_value = "lid")]
    pub wall: String,
    /// Start of the steady window (s); default: the second half of each run.
    #[arg(long, value_name = "T")]
    pub from: Option<f64>,
    /// Where to draw μ against I (PNG, log axis of I), with the line μ_1 + b I fitted.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// `dem2d repose`.
#[derive(Debug, Args)]
pub struct ReposeArgs {
    /// A drum run's output folder (its snapshots and walls).
    pub dir: PathBuf,
    /// Average the angle over the snapshots from this time on (s); default the second half
    /// of the run.
    #[arg(long, value_name = "T")]
    pub from: Option<f64>,
}

/// `dem2d export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A run's output folder: its newest checkpoint is read, else its newest snapshot.
    pub dir: PathBuf,
    /// The CSV file to write (columns x, y, radius, vx, vy, omega, material).
    #[arg(long, value_name = "FILE")]
    pub csv: PathBuf,
}

/// `dem2d run`.
#[derive(Debug, Args)]
#[command(
    override_usage = "dem2d run SCENARIO [--out DIR] [--set KEY=VALUE]... [--quiet]\n       \
                            dem2d run --resume DIR [--set time.end=T] [--quiet]"
)]
pub struct RunArgs {
    /// Scenario file (TOML; keys in docs/scenario.md).
    #[arg(required_unless_present = "resume")]
    pub scenario: Option<PathBuf>,
    /// Output folder (default: the scenario's output.dir, else out/<scenario name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run in DIR from its newest checkpoint (DIR/checkpoints), with DIR/run.toml
    /// as the scenario; only --set time.end=… may be given with it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "out"])]
    pub resume: Option<PathBuf>,
    /// Override a key, e.g. --set time.end=2 --set materials[0].k_n=2e5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress bar or progress lines.
    #[arg(long, short)]
    pub quiet: bool,
    /// Let a new run overwrite the output folder of an earlier run (refused otherwise, exit 2).
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
}

/// `dem2d check`.
#[derive(Debug, Args)]
#[command(override_usage = "dem2d check SCENARIO [--set KEY=VALUE]...")]
pub struct CheckArgs {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Override a key, as for `run` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Disc colouring of `dem2d render`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorBy {
    /// Speed |v|.
    Speed,
    /// Disc id.
    Id,
    /// Sum of contact force magnitudes.
    Force,
}

/// `dem2d render`.
#[derive(Debug, Args)]
#[command(override_usage = "dem2d render DIR [OPTIONS]")]
pub struct RenderArgs {
    /// A run's output folder.
    pub dir: PathBuf,
    /// Disc colouring.
    #[arg(long, value_enum, default_value_t = ColorBy::Speed)]
    pub color: ColorBy,
    /// Render every N-th snapshot (ignored with --times).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub every: u32,
    /// Render only the snapshots nearest to these times (s), e.g. --times 3.3,10.6,19.3,30.
    #[arg(long, value_delimiter = ',')]
    pub times: Option<Vec<f64>>,
    /// Also write montage.png, the rendered frames side by side.
    #[arg(long)]
    pub montage: bool,
    /// Frame width (px).
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Frames per second of the GIF and MP4.
    #[arg(long, default_value_t = 10)]
    pub fps: u32,
    /// Write the animated GIF (with neither --gif nor --mp4: both, MP4 only if ffmpeg is found).
    #[arg(long)]
    pub gif: bool,
    /// Write the MP4 (needs ffmpeg on the PATH).
    #[arg(long)]
    pub mp4: bool,
    /// Also draw maps of the coarse-grained pressure and velocity of every rendered snapshot
    /// into DIR/frames/fields/ (never DIR/fields/, which holds what a run's [fields] wrote),
    /// with the defaults of `dem2d fields`; that command has all the options.
    #[arg(long)]
    pub fields: bool,
    /// Also draw the domain box, the sources' and the sinks' regions (from DIR/run.toml).
    #[arg(long)]
    pub regions: bool,
    /// No axes (ticks in metres) around the scene.
    #[arg(long)]
    pub no_axes: bool,
}

/// `dem2d bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Case: dense, settling, flowing or shear (the dense lattice in a Lees–Edwards cell).
    #[arg(long, default_value = "dense")]
    pub case: String,
    /// Number of discs (`1e5` and `100000` both work; refused when the estimated memory
    /// exceeds what is free, unless --force).
    #[arg(long, default_value = "1e4", value_parser = parse_count)]
    pub particles: usize,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Steps to time (default: the case's standard count).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Go ahead even when the estimated memory exceeds what the machine has free.
    #[arg(long)]
    pub force: bool,
    /// Use the portable (SSE2) sweep even on a CPU with AVX2 (same as `--kernels portable`).
    #[arg(long, conflicts_with = "kernels")]
    pub portable: bool,
    /// Which compilation of the sweep to run: best (the widest the CPU has), avx512, avx2 or
    /// portable. All give the same results; one the CPU lacks falls back to the next below it.
    #[arg(long, value_enum, default_value_t = KernelsArg::Best)]
    pub kernels: KernelsArg,
    /// Run the general sweep even though the case's discs are all alike (the monodisperse
    /// sweep reads one radius and mass instead of each disc's; same results).
    #[arg(long)]
    pub general_sweep: bool,
    /// Whether the contact law may run eight pairs at a time in AVX-512 lanes (discs all
    /// alike, AVX-512 kernels): auto (time both ways every 100 steps, keep the faster), never or
    /// always. Same results.
    #[arg(long, value_enum, default_value_t = LanesArg::Auto)]
    pub lanes: LanesArg,
    /// Contact model of the case: linear (the paper's law, fast sweep), hertz_mindlin
    /// (Hertz normal, Mindlin tangential, restitution 0.6; general sweep) or
    /// hertz_mindlin_epsd (the same with EPSD rolling resistance, μ_r = 0.1) (docs/perf.md).
    #[arg(long, value_enum, default_value_t = ModelArg::Linear)]
    pub model: ModelArg,
    /// MPI ranks: the case split over K processes by the domain decomposition of `dem2d run`
    /// under mpirun (docs/mpi.md); `dem2d bench --ranks K …` starts `mpirun -np K dem2d bench
    /// --ranks K …` itself. Needs a dem2d built with `--features mpi`. The rate per core is
    /// over ranks × threads; the hashes are the serial run's.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub ranks: Option<u32>,
    /// With --ranks: how the cells are shared among the ranks, as `[mpi] grid` (docs/mpi.md):
    /// auto (the shape of fewest ghosts, default), slabs, or COLUMNSxROWS (e.g. 2x2).
    #[arg(long, value_name = "auto|slabs|CxR")]
    pub grid: Option<String>,
}

/// `--model` of `dem2d bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// The paper's linear spring–dashpot.
    Linear,
    /// Hertz–Mindlin with restitution.
    #[value(name = "hertz_mindlin")]
    HertzMindlin,
    /// Hertz–Mindlin with EPSD rolling resistance.
    #[value(name = "hertz_mindlin_epsd")]
    HertzMindlinEpsd,
}

/// `--lanes` of `dem2d bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LanesArg {
    /// Time both ways now and then and keep the faster.
    Auto,
    /// Pair by pair.
    Never,
    /// In lanes wherever they apply.
    Always,
}

/// `--kernels` of `dem2d bench`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum KernelsArg {
    /// The widest the CPU has.
    Best,
    /// AVX-512 F and VL.
    Avx512,
    /// AVX2.
    Avx2,
    /// The portable build (SSE2 on x86-64).
    Portable,
}

/// `dem2d fields` (docs/fields.md, "Fields from a finished run").
#[derive(Debug, Args)]
#[command(override_usage = "dem2d fields DIR [OPTIONS]")]
pub struct FieldsArgs {
    /// A finished run's output folder (holding particles.pvd and contacts_NNNNNN.vtp).
    pub dir: PathBuf,
    /// Kernel width w (m) [default: the mean disc diameter].
    #[arg(long, allow_hyphen_values = true)]
    pub width: Option<f64>,
    /// Grid spacing (m) [default: w/2].
    #[arg(long, allow_hyphen_values = true)]
    pub spacing: Option<f64>,
    /// Kernel: gaussian or lucy.
    #[arg(long, default_value = "gaussian")]
    pub kernel: String,
    /// Snapshots averaged into one frame: a number ≥ 1, or `all`.
    #[arg(long, default_value = "1")]
    pub window: String,
    /// Use every N-th snapshot (0, N, 2N, … of particles.pvd).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub every: u32,
    /// Profiles along y (fields of y averaged along x), x, or none.
    #[arg(long, default_value = "y")]
    pub profile: String,
    /// Output folder [default: DIR/fields].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw the pressure and velocity PNG maps.
    #[arg(long)]
    pub no_maps: bool,
    /// Average the profiles over the nodes with the other coordinate in LO,HI (m) [default:
    /// the region the discs occupy, integrated across the grid].
    #[arg(
        long,
        value_name = "LO,HI",
        value_delimiter = ',',
        num_args = 1,
        allow_hyphen_values = true
    )]
    pub region: Option<Vec<f64>>,
    /// One colour range per map instead of one shared by every frame.
    #[arg(long)]
    pub per_frame_range: bool,
    /// No velocity arrows over the speed maps.
    #[arg(long)]
    pub no_arrows: bool,
    /// Go ahead even when the estimated memory or disk exceeds what the machine has free.
    #[arg(long)]
    pub force: bool,
    /// Print only the summary line, not every frame and file.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A disc count written as an integer or in scientific notation (`1e5`).
fn parse_count(s: &str) -> Result<usize, String> {
    if let Ok(n) = s.parse::<usize>() {
        return Ok(n);
    }
    match s.parse::<f64>() {
        Ok(x) if (1.0..=1e9).contains(&x) && x.fract() == 0.0 => Ok(x as usize),
        _ => Err(format!(
            "'{s}' is not a disc count: give a whole number from 1 to 1e9"
        )),
    }
}
