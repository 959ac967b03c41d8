//! # dem2d-post
//!
//! Post-processing of a finished dem2d run, from the files `dem2d-output` wrote: continuum
//! fields by coarse-graining (`dem2d-fields`) of the saved particle snapshots and their
//! contacts, and PNG maps of them. This is what `dem2d fields DIR` runs.
//!
//! [`fields_on_run`] reads `DIR/particles.pvd`, every `every`-th snapshot it lists with its
//! masses and its contacts (`contacts_NNNNNN.vtp`), builds a [`dem2d_fields::Snapshot`] of
//! each, and calls [`dem2d_fields::run_on_snapshots_with`], which writes into `DIR/fields`:
//! - `fields_NNNNNN.vti` (one frame per window of snapshots) and `fields.pvd`;
//! - `profile_y_NNNNNN.csv` and `profile_y.csv` (the run average) when a profile axis is set;
//!
//! and for every frame this crate draws
//! - `pressure_NNNNNN.png`: the pressure P = −(σ_xx + σ_yy)/2 (N/m, positive in compression);
//! - `velocity_NNNNNN.png`: the speed |V| of the coarse-grained velocity (m/s);
//!
//! each a viridis map of the grid field, blank where the mass density is below
//! [`PostFieldsConfig::mask_fraction`] of its maximum, with the walls and a colour bar
//! (dem2d-render's colour map, walls and strip).
//!
//! The grid covers the walls and the discs of the chosen snapshots, grown by the kernel's
//! cut-off on every side, so that no disc's kernel is cut off by the grid's edge.
//!
//! ```no_run
//! use dem2d_post::{fields_on_run, PostFieldsConfig, Window};
//! let cfg = PostFieldsConfig { window: Window::Snapshots(10), ..PostFieldsConfig::default() };
//! let report = fields_on_run("runs/collapse".as_ref(), &cfg).unwrap();
//! println!("{} frames from {} snapshots in {}", report.frames.len(), report.samples,
//!     report.out_dir.display());
//! ```

#![warn(missing_docs)]

pub mod flows;
pub mod maps;
pub mod periodic;
pub mod repose;

use dem2d_fields::{
    run_on_snapshots_with, Across, Axis, CgConfig, CgContact, CgError, CgPartner, Encoding, Fields,
    Fluctuation, Grid, Kernel, Normalisation, RunConfig, Vec2, Which,
};
use dem2d_output::estimate::{fields_size, Estimate, Room};
use dem2d_output::{
    names, read_pvd, read_snapshot, read_snapshot_with_contacts, ContactRecord, OutputError,
    Snapshot,
};
use dem2d_render::{grow_walls, RenderError, RunWalls};
use maps::{draw_map, MapSpec};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// What can go wrong in post-processing.
#[derive(Debug, thiserror::Error)]
pub enum PostError {
    /// A run file could not be read.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Coarse-graining failed, or its files could not be written.
    #[error(transparent)]
    Fields(#[from] CgError),
    /// A map could not be drawn or written, or the walls could not be read.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The run holds nothing to process, lacks data, or an option is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// How many snapshots go into one output frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    /// Consecutive groups of this many (chosen) snapshots, ≥ 1; the last may hold fewer.
    Snapshots(usize),
    /// Every chosen snapshot in one frame.
    All,
}

impl FromStr for Window {
    type Err = String;

    /// `all`, or a number of snapshots ≥ 1.
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("all") {
            return Ok(Window::All);
        }
        match s.parse::<usize>() {
            Ok(n) if n >= 1 => Ok(Window::Snapshots(n)),
            _ => Err(format!(
                "window '{s}': expected a number of snapshots ≥ 1 or 'all'"
            )),
        }
    }
}

/// Parses a profile axis: `y`, `x` or `none`.
pub fn parse_profile(s: &str) -> Result<Option<Axis>, String> {
    match s.to_ascii_lowercase().as_str() {
        "y" => Ok(Some(Axis::Y)),
        "x" => Ok(Some(Axis::X)),
        "none" | "off" => Ok(None),
        _ => Err(format!("profile axis '{s}': expected y, x or none")),
    }
}

/// What [`fields_on_run`] computes and draws.
#[derive(Debug, Clone, PartialEq)]
pub struct PostFieldsConfig {
    /// Kernel width w (m); `None`: the mean disc diameter over the chosen snapshots.
    pub width: Option<f64>,
    /// Grid spacing (m); `None`: w/2.
    pub spacing: Option<f64>,
    /// Kernel shape (default Gaussian).
    pub kernel: Kernel,
    /// Snapshots per output frame (default 1: a frame per snapshot).
    pub window: Window,
    /// Use every N-th snapshot (0, N, 2N, … of `particles.pvd`), N ≥ 1 (default 1).
    pub every: usize,
    /// Profiles along this axis (default [`Axis::Y`]: fields of y averaged along x).
    pub profile: Option<Axis>,
    /// Normalisation of the kernel on the grid (default continuous).
    pub normalisation: Normalisation,
    /// Reference velocity of the kinetic stress (default the field point's).
    pub fluctuation: Fluctuation,
    /// Encoding of the `.vti` files (default appended raw).
    pub encoding: Encoding,
    /// Output folder; `None`: `DIR/fields`.
    pub out_dir: Option<PathBuf>,
    /// Draw `pressure_NNNNNN.png` and `velocity_NNNNNN.png` (default true).
    pub maps: bool,
    /// Longer side of a map's scene (px), 64..=8192 (default 800).
    pub map_size: u32,
    /// Nodes whose mass density is below this fraction of the frame's maximum are left blank
    /// in the maps, in [0, 1) (default 0.2).
    pub mask_fraction: f64,
    /// Fixed pressure scale of the maps (N/m); `None`: from 0 (or the lowest value) to the
    /// highest over every frame (over each frame with `per_frame_range`).
    pub pressure_range: Option<(f64, f64)>,
    /// Fixed speed scale of the maps (m/s); `None`: 0 to the highest over every frame (over
    /// each frame with `per_frame_range`).
    pub velocity_range: Option<(f64, f64)>,
    /// Snapshots to use, as numbers in `particles.pvd` (each at most once, in this order);
    /// `None`: every `every`-th.
    pub snapshots: Option<Vec<usize>>,
    /// Range (m) of the other coordinate that profiles average over, as nodes in it; `None`:
    /// the region the discs occupy (their extent over the chosen snapshots), integrated across
    /// the grid ([`dem2d_fields::Across::Occupied`]).
    pub region: Option<(f64, f64)>,
    /// One colour range per frame instead of one shared by every frame of the run (default
    /// false: shared, so that frames compare).
    pub per_frame_range: bool,
    /// Draw the coarse-grained velocity as arrows over the speed map (default true).
    pub arrows: bool,
    /// Go ahead even when the estimated memory or disk exceeds what the machine has free.
    pub force: bool,
    /// Fail when a snapshot has no contacts file (a run written before contacts were saved);
    /// when false such runs give densities, velocity, kinetic stress and temperature only
    /// (default true).
    pub require_contacts: bool,
}

impl Default for PostFieldsConfig {
    fn default() -> Self {
        Self {
            width: None,
            spacing: None,
            kernel: Kernel::Gaussian,
            window: Window::Snapshots(1),
            every: 1,
            profile: Some(Axis::Y),
            normalisation: Normalisation::Continuous,
            fluctuation: Fluctuation::FieldPoint,
            encoding: Encoding::AppendedRaw,
            out_dir: None,
            maps: true,
            map_size: 800,
            mask_fraction: 0.2,
            pressure_range: None,
            velocity_range: None,
            snapshots: None,
            region: None,
            per_frame_range: false,
            arrows: true,
            force: false,
            require_contacts: true,
        }
    }
}

impl PostFieldsConfig {
    /// Checks the values that do not depend on the run.
    pub fn validate(&self) -> Result<(), PostError> {
        let bad = |m: String| Err(PostError::Invalid(m));
        for (name, v) in [("width", self.width), ("spacing", self.spacing)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return bad(format!("{name} {v} m: expected a length > 0"));
                }
            }
        }
        if self.every == 0 {
            return bad("every: expected N ≥ 1".into());
        }
        if self.window == Window::Snapshots(0) {
            return bad("window: expected ≥ 1 snapshot".into());
        }
        if !(64..=8192).contains(&self.map_size) {
            return bad(format!(
                "map size {} px: expected 64 to 8192",
                self.map_size
            ));
        }
        if !(0.0..1.0).contains(&self.mask_fraction) {
            return bad(format!(
                "mask fraction {}: expected 0 ≤ f < 1",
                self.mask_fraction
            ));
        }
        for (name, r) in [
            ("pressure", self.pressure_range),
            ("velocity", self.velocity_range),
        ] {
            if let Some((lo, hi)) = r {
                if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                    return bad(format!(
                        "{name} range {lo}..{hi}: expected finite numbers, lower < upper"
                    ));
                }
            }
        }
        if let Some((a, b)) = self.region {
            if !(a.is_finite() && b.is_finite() && b > a) {
                return bad(format!(
                    "region {a}..{b} m: expected finite numbers, lower < upper"
                ));
            }
        }
        Ok(())
    }
}

/// One output frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    /// Time of the frame (s): the mean of its snapshots' times.
    pub time: f64,
    /// Snapshots averaged (numbers in `particles.pvd`).
    pub snapshots: Vec<usize>,
    /// Node-sum integral of the mass density Σρ dx dy (kg).
    pub mass_on_grid: f64,
    /// Mean over the frame's snapshots of the total disc mass (kg).
    pub disc_mass: f64,
    /// Largest pressure over the nodes drawn (N/m).
    pub max_pressure: f64,
    /// Largest speed |V| over the nodes drawn (m/s).
    pub max_speed: f64,
    /// The pressure map, when drawn.
    pub pressure_png: Option<PathBuf>,
    /// The velocity map, when drawn.
    pub velocity_png: Option<PathBuf>,
}

/// What [`fields_on_run`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct PostReport {
    /// The output folder.
    pub out_dir: PathBuf,
    /// Kernel width used (m).
    pub width: f64,
    /// Grid spacing used (m).
    pub spacing: f64,
    /// Kernel used.
    pub kernel: Kernel,
    /// The grid.
    pub grid: Grid,
    /// Snapshots coarse-grained.
    pub samples: usize,
    /// Whether contact stress and coordination were computed (every snapshot had contacts).
    pub contacts: bool,
    /// The frames, in order.
    pub frames: Vec<FrameReport>,
    /// Every file written (`.vti`, `.pvd`, CSV, PNG), in order.
    pub files: Vec<PathBuf>,
    /// The memory and disk estimated before starting.
    pub estimate: Estimate,
    /// What the profiles averaged over.
    pub across: Across,
    /// The colour ranges of the maps (pressure, speed), when shared by every frame.
    pub shared_ranges: Option<((f64, f64), (f64, f64))>,
}

/// Converts a snapshot read from a run and its contacts into coarse-graining input: disc ids
/// become indices into the snapshot's arrays, a wall contact acts at the wall point saved as
/// the contact line's second point. Fails when the snapshot has no masses (written before
/// masses were saved) or a contact names a disc the snapshot does not hold.
pub fn cg_snapshot(
    snap: &Snapshot,
    contacts: &[ContactRecord],
) -> Result<dem2d_fields::Snapshot, String> {
    if snap.mass.len() != snap.len() {
        return Err(format!(
            "snapshot at t = {} s has no disc masses (written by an older dem2d): run it again",
            snap.time
        ));
    }
    let index: HashMap<u32, usize> = snap.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    let find = |id: u32| {
        index.get(&id).copied().ok_or_else(|| {
            format!(
                "snapshot at t = {} s: a contact names disc id {id}, not in the snapshot",
                snap.time
            )
        })
    };
    let mut cg = Vec::with_capacity(contacts.len());
    for c in contacts {
        let partner = match c.j {
            Some(j) => periodic::disc_partner(snap, find(c.i)?, find(j)?, c),
            None => CgPartner::Boundary(c.b_point),
        };
        cg.push(CgContact {
            i: find(c.i)?,
            partner,
            force: c.force,
        });
    }
    Ok(dem2d_fields::Snapshot {
        time: snap.time,
        positions: snap.position.clone(),
        velocities: snap.velocity.clone(),
        masses: snap.mass.clone(),
        radii: snap.radius.clone(),
        contacts: cg,
    })
}

/// Removes the numbered files an earlier fields run left in `out` (`fields_NNNNNN.vti`, the
/// profiles, the PNG maps; our names only), so that a frame count that shrank leaves no stale
/// frames. Used by `fields_on_run` and by the in-run recorder of the CLI.
pub fn clear_old(out: &Path) -> Result<(), PostError> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    let numbered = |name: &str, prefix: &str, ext: &str| {
        name.strip_prefix(prefix)
            .and_then(|r| r.strip_suffix(ext))
            .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if numbered(&name, "fields_", ".vti")
            || numbered(&name, "profile_x_", ".csv")
            || numbered(&name, "profile_y_", ".csv")
            || numbered(&name, "pressure_", ".png")
            || numbered(&name, "velocity_", ".png")
        {
            std::fs::remove_file(e.path()).map_err(|source| CgError::Io {
                path: e.path(),
                source,
            })?;
        }
    }
    Ok(())
}

/// Coarse-grains the finished run in `dir` and draws maps of the fields: see the crate
/// documentation for what is read and written. [`prepare`] then [`Prepared::run`].
pub fn fields_on_run(dir: &Path, cfg: &PostFieldsConfig) -> Result<PostReport, PostError> {
    prepare(dir, cfg)?.run()
}

/// A fields job read, checked and sized, not yet run: what [`prepare`] returns, so that the
/// caller can show the grid and the estimate before the work starts.
#[derive(Debug, Clone)]
pub struct Prepared {
    dir: PathBuf,
    cfg: PostFieldsConfig,
    list: Vec<(f64, PathBuf)>,
    chosen: Vec<usize>,
    walls: RunWalls,
    lo: Vec2,
    hi: Vec2,
    contacts: bool,
    width: f64,
    spacing: f64,
    window: usize,
    /// The grid the fields will be computed on.
    pub grid: Grid,
    /// What the profiles will average over.
    pub across: Across,
    /// Frames that will be written.
    pub frames: usize,
    /// Snapshots that will be coarse-grained.
    pub samples: usize,
    /// The memory and disk the job will take.
    pub estimate: Estimate,
    /// The output folder.
    pub out_dir: PathBuf,
    /// The run's periodic cell, if its domain is periodic.
    cell: Option<dem2d_fields::PeriodicCell>,
}

/// Reads the run in `dir` (its snapshots' extent, masses and contacts files), chooses the
/// kernel width, spacing and grid, and estimates the memory and disk: refuses, before anything
/// is allocated or written, a job that exceeds what the machine has free (unless
/// [`PostFieldsConfig::force`]).
pub fn prepare(dir: &Path, cfg: &PostFieldsConfig) -> Result<Prepared, PostError> {
    cfg.validate()?;
    let pvd = dir.join(names::PARTICLES_PVD);
    let list = read_pvd(&pvd)?;
    let chosen: Vec<usize> = match &cfg.snapshots {
        Some(pick) => {
            let mut seen = vec![false; list.len()];
            let mut v = Vec::with_capacity(pick.len());
            for &k in pick {
                if k >= list.len() {
                    return Err(PostError::Invalid(format!(
                        "snapshot {k}: {} lists {} (0 to {})",
                        pvd.display(),
                        list.len(),
                        list.len().saturating_sub(1)
                    )));
                }
                if !std::mem::replace(&mut seen[k], true) {
                    v.push(k);
                }
            }
            v
        }
        None => (0..list.len()).step_by(cfg.every).collect(),
    };
    if chosen.is_empty() {
        return Err(PostError::Invalid(format!(
            "{}: no snapshots to coarse-grain",
            pvd.display()
        )));
    }
    let walls = RunWalls::read(dir)?;

    // Pass 1: the box (walls and discs), the mean diameter, and whether contacts were saved.
    let mut lo = Vec2::splat(f64::INFINITY);
    let mut hi = Vec2::splat(f64::NEG_INFINITY);
    if let RunWalls::Fixed(w) = &walls {
        grow_walls(&mut lo, &mut hi, w);
    }
    let (mut diam_sum, mut discs) = (0.0, 0usize);
    let mut disc_lo = Vec2::splat(f64::INFINITY);
    let mut disc_hi = Vec2::splat(f64::NEG_INFINITY);
    let mut contacts = true;
    for &k in &chosen {
        let path = &list[k].1;
        let snap = read_snapshot(path)?;
        if snap.mass.len() != snap.len() {
            return Err(PostError::Invalid(format!(
                "{}: no disc masses (written by an older dem2d): run the scenario again",
                path.display()
            )));
        }
        for (p, r) in snap.position.iter().zip(&snap.radius) {
            disc_lo = disc_lo.min(*p - Vec2::splat(*r));
            disc_hi = disc_hi.max(*p + Vec2::splat(*r));
            diam_sum += 2.0 * r;
            discs += 1;
        }
        if let RunWalls::Moving(_) = walls {
            grow_walls(&mut lo, &mut hi, &walls.at(list[k].0)?);
        }
        let has = dem2d_output::contacts_path_for(path).is_some_and(|c| c.exists());
        if !has && cfg.require_contacts {
            return Err(PostError::Invalid(format!(
                "{}: no contacts file beside it (written by an older dem2d): run the scenario \
                 again, or coarse-grain without contact stress",
                path.display()
            )));
        }
        contacts &= has;
    }
    lo = lo.min(disc_lo);
    hi = hi.max(disc_hi);
    if discs == 0 && cfg.width.is_none() {
        return Err(PostError::Invalid(
            "the chosen snapshots hold no discs: give the kernel width".into(),
        ));
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(PostError::Invalid(
            "the run has neither walls nor discs: nothing to put a grid on".into(),
        ));
    }
    let width = cfg.width.unwrap_or(diam_sum / discs.max(1) as f64);
    let spacing = cfg.spacing.unwrap_or(0.5 * width);
    let c = cfg.kernel.cutoff(width);
    let cell = periodic::run_cell(dir)?;
    let window = match cfg.window {
        Window::Snapshots(n) => n,
        Window::All => chosen.len(),
    };
    let frames = chosen.len().div_ceil(window);
    // The size before anything is allocated: nodes × (fields kept + files written).
    let span = hi - lo + Vec2::splat(2.0 * c);
    let (nx, ny) = (
        (span.x / spacing).ceil() + 1.0,
        (span.y / spacing).ceil() + 1.0,
    );
    let nodes = nx * ny;
    let estimate = fields_size(nodes.min(u64::MAX as f64) as u64, frames as u64, cfg.maps);
    let out_dir = cfg.out_dir.clone().unwrap_or_else(|| dir.join("fields"));
    let fits_index = nodes < (u32::MAX as f64) * 16.0;
    let short = Room::of(&out_dir).shortfall(&estimate);
    if !fits_index || (short.is_some() && !cfg.force) {
        let why = match (&short, fits_index) {
            (_, false) => "it has more nodes than one grid can hold (--force does not help)".into(),
            (Some(s), true) => format!("it {s}"),
            (None, true) => unreachable!("refused only when too big"),
        };
        return Err(PostError::Invalid(format!(
            "a grid of {nx:.0} × {ny:.0} nodes (spacing {spacing:e} m over {:.4} × {:.4} m) for \
             {frames} frames: {}; {why}. Give a larger --spacing (the grid shrinks with its \
             square), fewer frames (--every, --window), --no-maps, or --force to go ahead anyway",
            span.x,
            span.y,
            estimate.describe()
        )));
    }
    let grid = match &cell {
        Some(cell) => cell.grid(lo - Vec2::splat(c), hi + Vec2::splat(c), spacing),
        None => Grid::covering(lo - Vec2::splat(c), hi + Vec2::splat(c), spacing),
    };
    // Along a periodic axis the grid covers the cell exactly once: the profile averages over it.
    let periodic_across = |profile: Option<Axis>| {
        cell.as_ref().is_some_and(|c| match profile {
            Some(Axis::X) => c.y,
            _ => c.x,
        })
    };
    let across = match (cfg.region, cfg.profile) {
        (Some((from, to)), _) => Across::Nodes { from, to },
        (None, profile) if periodic_across(profile) => Across::Grid,
        (None, Some(Axis::X)) if disc_lo.is_finite() => Across::Occupied {
            from: disc_lo.y,
            to: disc_hi.y,
        },
        (None, _) if disc_lo.is_finite() => Across::Occupied {
            from: disc_lo.x,
            to: disc_hi.x,
        },
        _ => Across::Grid,
    };
    Ok(Prepared {
        dir: dir.to_path_buf(),
        cfg: cfg.clone(),
        samples: chosen.len(),
        list,
        chosen,
        walls,
        lo,
        hi,
        contacts,
        width,
        spacing,
        window,
        grid,
        across,
        frames,
        estimate,
        out_dir,
        cell,
    })
}

impl Prepared {
    /// Coarse-grains the snapshots, writes the files and draws the maps.
    pub fn run(self) -> Result<PostReport, PostError> {
        let Prepared {
            dir,
            cfg,
            list,
            chosen,
            walls,
            lo,
            hi,
            contacts,
            width,
            spacing,
            window,
            grid,
            across,
            estimate,
            out_dir,
            cell,
            ..
        } = self;
        let (cfg, _dir) = (&cfg, dir.as_path());
        let cg = CgConfig {
            fields: Which {
                kinetic_stress: true,
                contact_stress: contacts,
                coordination: contacts,
            },
            fluctuation: cfg.fluctuation,
            normalisation: cfg.normalisation,
            periodic: cell,
            ..CgConfig::new(grid, cfg.kernel, width)
        };
        let run_cfg = RunConfig {
            encoding: cfg.encoding,
            profile: cfg.profile,
            across,
            ..RunConfig::new(cg, window)
        };
        run_cfg.cg.validate()?;
        std::fs::create_dir_all(&out_dir).map_err(|source| CgError::Io {
            path: out_dir.clone(),
            source,
        })?;
        clear_old(&out_dir)?;

        // Pass 2: coarse-grain, drawing each frame as it is written.
        let mut disc_masses = Vec::with_capacity(chosen.len());
        let snapshots = chosen.iter().map(|&k| -> Result<_, PostError> {
            let (snap, saved) = read_snapshot_with_contacts(&list[k].1)?;
            let saved = if contacts {
                saved.unwrap_or_default()
            } else {
                Vec::new()
            };
            disc_masses.push(snap.mass.iter().sum::<f64>());
            cg_snapshot(&snap, &saved).map_err(PostError::Invalid)
        });
        let times: Vec<f64> = chosen.iter().map(|&k| list[k].0).collect();
        let mut sorted = times.clone();
        sorted.sort_by(f64::total_cmp);
        let decimals = dem2d_render::time_decimals(&sorted);
        let mut frames: Vec<FrameReport> = Vec::new();
        // What the maps need of each frame, kept until the last frame so that every map can share
        // one colour range (counted in the estimate).
        let mut kept: Vec<MapData> = Vec::new();
        let mut on_frame = |k: usize, f: &Fields| {
            let rho_max = f.density.iter().copied().fold(0.0, f64::max);
            let shown: Vec<bool> = f
                .density
                .iter()
                .map(|&r| r > cfg.mask_fraction * rho_max && r > 0.0)
                .collect();
            let pressure = f.pressure();
            let speed: Vec<f64> = f.velocity.iter().map(|v| v.length()).collect();
            let max_over = |v: &[f64]| {
                v.iter()
                    .zip(&shown)
                    .filter(|(_, s)| **s)
                    .map(|(v, _)| *v)
                    .fold(0.0, f64::max)
            };
            let first = k * window;
            let last = ((k + 1) * window).min(chosen.len());
            frames.push(FrameReport {
                time: f.time,
                snapshots: chosen[first..last].to_vec(),
                mass_on_grid: f.integral(&f.density),
                disc_mass: 0.0,
                max_pressure: max_over(&pressure),
                max_speed: max_over(&speed),
                pressure_png: None,
                velocity_png: None,
            });
            if cfg.maps {
                kept.push(MapData {
                    time: f.time,
                    grid: f.grid,
                    pressure,
                    speed,
                    velocity: f.velocity.clone(),
                    shown,
                });
            }
        };
        let summary = run_on_snapshots_with(snapshots, &run_cfg, &out_dir, &mut on_frame)?;
        let shared_ranges = (cfg.maps && !cfg.per_frame_range && !kept.is_empty()).then(|| {
            let (mut p, mut v) = ((0.0_f64, f64::NEG_INFINITY), (0.0_f64, f64::NEG_INFINITY));
            for d in &kept {
                let (plo, phi) = maps::auto_range(&d.pressure, &d.shown);
                let (vlo, vhi) = maps::auto_range(&d.speed, &d.shown);
                p = (p.0.min(plo), p.1.max(phi));
                v = (v.0.min(vlo), v.1.max(vhi));
            }
            (p, v)
        });
        for (k, d) in kept.iter().enumerate() {
            let w = walls.at(d.time)?;
            let time = format!("t = {:.*} s", decimals, d.time);
            let note = format!("{} w={:.3} mm", cfg.kernel.name(), 1e3 * width);
            for (name, values, title, given, shared) in [
                (
                    "pressure",
                    &d.pressure,
                    "pressure (N/m)",
                    cfg.pressure_range,
                    shared_ranges.map(|r| r.0),
                ),
                (
                    "velocity",
                    &d.speed,
                    "speed |V| (m/s)",
                    cfg.velocity_range,
                    shared_ranges.map(|r| r.1),
                ),
            ] {
                let spec = MapSpec {
                    grid: &d.grid,
                    values,
                    shown: &d.shown,
                    lo,
                    hi,
                    walls: &w,
                    title,
                    lines: [&time, &note],
                    range: given.or(shared),
                    size: cfg.map_size,
                    time_decimals: decimals,
                    arrows: (name == "velocity" && cfg.arrows).then_some(d.velocity.as_slice()),
                };
                let (pm, _) = draw_map(&spec);
                let path = out_dir.join(format!("{name}_{k:06}.png"));
                let bytes = pm.encode_png().map_err(|e| RenderError::Encode {
                    path: path.clone(),
                    message: e.to_string(),
                })?;
                dem2d_output::atomic::write_atomic(&path, &bytes)?;
                if name == "pressure" {
                    frames[k].pressure_png = Some(path);
                } else {
                    frames[k].velocity_png = Some(path);
                }
            }
        }
        let mut files = summary.files;
        for f in frames.iter_mut() {
            let k0 = chosen
                .iter()
                .position(|&k| k == f.snapshots[0])
                .unwrap_or(0);
            let n = f.snapshots.len().max(1);
            f.disc_mass = disc_masses[k0..k0 + n].iter().sum::<f64>() / n as f64;
            files.extend(f.pressure_png.iter().cloned());
            files.extend(f.velocity_png.iter().cloned());
        }
        Ok(PostReport {
            out_dir,
            width,
            spacing,
            kernel: cfg.kernel,
            grid,
            samples: summary.samples,
            contacts,
            frames,
            files,
            estimate,
            across,
            shared_ranges,
        })
    }
}

/// The node values of one frame that its maps draw.
struct MapData {
    time: f64,
    grid: Grid,
    pressure: Vec<f64>,
    speed: Vec<f64>,
    velocity: Vec<Vec2>,
    shown: Vec<bool>,
}
