//! Fields over a run: sampling during a simulation or over saved snapshots, averaging over
//! windows of samples, and writing the `.vti` series and CSV profiles.
//!
//! Files written into the output folder (prefix `fields` by default):
//! - `fields_NNNNNN.vti`: one frame per window of `window` samples (the last window may hold
//!   fewer), time = mean sample time;
//! - `fields.pvd`: the ParaView collection of the frames;
//! - `profile_y_NNNNNN.csv`: the frame's profile, when a profile axis is set;
//! - `profile_y.csv`: the profile of the average over every sample of the run.

use crate::coarse::{CgConfig, Coarse};
use crate::fields::{Across, Axis, Fields, TimeAverage};
use crate::input::{CgInput, Snapshot};
use crate::vti::{join, write_profile_csv, write_vti, Encoding, PvdSeries};
use crate::CgError;
use dem2d_engine::World;
use std::path::{Path, PathBuf};

/// What to compute and write over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// The coarse-graining.
    pub cg: CgConfig,
    /// Samples averaged into one output frame, ≥ 1 (1: a frame per sample).
    pub window: usize,
    /// Write a `.vti` per frame and the `.pvd`.
    pub write_vti: bool,
    /// Encoding of the `.vti` files.
    pub encoding: Encoding,
    /// Write profiles along this axis ([`Axis::Y`]: `profile_y*.csv`, fields of y averaged
    /// along x); `None`: no profiles.
    pub profile: Option<Axis>,
    /// What the profiles average over across their axis (default [`Across::Grid`]).
    pub across: Across,
    /// File name prefix of the frames and the `.pvd` (default `fields`).
    pub prefix: String,
}

impl RunConfig {
    /// A frame per `window` samples, `.vti` (appended raw) and y profiles.
    pub fn new(cg: CgConfig, window: usize) -> Self {
        Self {
            cg,
            window,
            write_vti: true,
            encoding: Encoding::AppendedRaw,
            profile: Some(Axis::Y),
            across: Across::Grid,
            prefix: "fields".into(),
        }
    }
}

/// What a run of the recorder wrote.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunSummary {
    /// Samples coarse-grained.
    pub samples: usize,
    /// Frames (windows) written.
    pub frames: usize,
    /// Every file written, in order.
    pub files: Vec<PathBuf>,
}

/// Coarse-grains samples one at a time and writes a frame whenever a window is full. Use it
/// inside a run (call [`FieldsRecorder::add_world`] every `interval` steps) or over saved
/// snapshots ([`run_on_snapshots`]); call [`FieldsRecorder::finish`] at the end.
pub struct FieldsRecorder {
    cfg: RunConfig,
    dir: PathBuf,
    window: TimeAverage,
    total: TimeAverage,
    pvd: PvdSeries,
    summary: RunSummary,
}

impl FieldsRecorder {
    /// Validates `cfg` and creates the output folder `dir` if needed.
    pub fn new(cfg: RunConfig, dir: &Path) -> Result<Self, CgError> {
        cfg.cg.validate()?;
        if cfg.window == 0 {
            return Err(CgError::Config(
                "averaging window must be ≥ 1 sample".into(),
            ));
        }
        if cfg.prefix.is_empty() || cfg.prefix.contains(['/', '\\']) {
            return Err(CgError::Config(format!(
                "file prefix '{}' must be a non-empty file name",
                cfg.prefix
            )));
        }
        std::fs::create_dir_all(dir).map_err(|source| CgError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        Ok(Self {
            cfg,
            dir: dir.to_path_buf(),
            window: TimeAverage::new(),
            total: TimeAverage::new(),
            pvd: PvdSeries::new(),
            summary: RunSummary::default(),
        })
    }

    /// Coarse-grains one sample.
    pub fn add(&mut self, input: &CgInput) -> Result<(), CgError> {
        self.add_with(input, &mut |_, _| {})
    }

    /// As [`FieldsRecorder::add`], and when the sample completes a window calls
    /// `on_frame(k, &frame)` with the frame's number k (from 0) and its time-averaged fields,
    /// after the frame's files are written (for pictures of the frames, say).
    pub fn add_with(
        &mut self,
        input: &CgInput,
        on_frame: &mut dyn FnMut(usize, &Fields),
    ) -> Result<(), CgError> {
        let f = Coarse::from_input(input, &self.cfg.cg)?;
        self.window.add(&f)?;
        if self.cfg.profile.is_some() {
            self.total.add(&f)?;
        }
        self.summary.samples += 1;
        if self.window.len() >= self.cfg.window {
            self.flush(on_frame)?;
        }
        Ok(())
    }

    /// Coarse-grains the current state of `world`.
    pub fn add_world(&mut self, world: &World) -> Result<(), CgError> {
        self.add(&Snapshot::from_world(world).input())
    }

    fn flush(&mut self, on_frame: &mut dyn FnMut(usize, &Fields)) -> Result<(), CgError> {
        let Some(f) = self.window.mean() else {
            return Ok(());
        };
        self.window.clear();
        let k = self.summary.frames;
        if self.cfg.write_vti {
            let name = format!("{}_{k:06}.vti", self.cfg.prefix);
            let path = join(&self.dir, &name);
            write_vti(&path, &f, self.cfg.encoding)?;
            self.pvd.push(f.time, &name);
            self.summary.files.push(path);
        }
        if let Some(axis) = self.cfg.profile {
            let path = join(&self.dir, &format!("profile_{}_{k:06}.csv", axis.name()));
            write_profile_csv(&path, &f.profile_across(axis, self.cfg.across))?;
            self.summary.files.push(path);
        }
        self.summary.frames += 1;
        on_frame(k, &f);
        Ok(())
    }

    /// Writes the last, possibly partial, window, the `.pvd` and the run-averaged profile.
    pub fn finish(self) -> Result<RunSummary, CgError> {
        self.finish_with(&mut |_, _| {})
    }

    /// As [`FieldsRecorder::finish`], calling `on_frame` for the last window's frame (see
    /// [`FieldsRecorder::add_with`]).
    pub fn finish_with(
        mut self,
        on_frame: &mut dyn FnMut(usize, &Fields),
    ) -> Result<RunSummary, CgError> {
        self.flush(on_frame)?;
        if self.cfg.write_vti && !self.pvd.is_empty() {
            let path = join(&self.dir, &format!("{}.pvd", self.cfg.prefix));
            self.pvd.write(&path)?;
            self.summary.files.push(path);
        }
        if let (Some(axis), Some(f)) = (self.cfg.profile, self.total.mean()) {
            let path = join(&self.dir, &format!("profile_{}.csv", axis.name()));
            write_profile_csv(&path, &f.profile_across(axis, self.cfg.across))?;
            self.summary.files.push(path);
        }
        Ok(self.summary)
    }
}

/// Coarse-grains saved snapshots in order and writes the frames, the `.pvd` and the profiles
/// into `out_dir` (see the module docs). A snapshot that fails to load stops the run with
/// [`CgError::Snapshot`].
///
/// ```no_run
/// # use dem2d_fields::*;
/// # fn load() -> Vec<Snapshot> { vec![] }
/// let grid = Grid::covering(Vec2::new(-0.05, -0.05), Vec2::new(0.25, 0.95), 0.0025);
/// let cfg = RunConfig::new(CgConfig::new(grid, Kernel::Gaussian, 0.005), 10);
/// let snaps = load().into_iter().map(Ok::<_, std::convert::Infallible>);
/// let summary = run_on_snapshots(snaps, &cfg, std::path::Path::new("out/fields")).unwrap();
/// println!("{} frames", summary.frames);
/// ```
pub fn run_on_snapshots<I, E>(
    snapshots: I,
    cfg: &RunConfig,
    out_dir: &Path,
) -> Result<RunSummary, CgError>
where
    I: IntoIterator<Item = Result<Snapshot, E>>,
    E: Into<Box<dyn std::error::Error + Send + Sync>>,
{
    run_on_snapshots_with(snapshots, cfg, out_dir, |_, _| {})
}

/// As [`run_on_snapshots`], calling `on_frame(k, &frame)` with each frame's number k (from 0)
/// and its time-averaged fields once the frame's files are written (see
/// [`FieldsRecorder::add_with`]).
pub fn run_on_snapshots_with<I, E, F>(
    snapshots: I,
    cfg: &RunConfig,
    out_dir: &Path,
    mut on_frame: F,
) -> Result<RunSummary, CgError>
where
    I: IntoIterator<Item = Result<Snapshot, E>>,
    E: Into<Box<dyn std::error::Error + Send + Sync>>,
    F: FnMut(usize, &Fields),
{
    let mut rec = FieldsRecorder::new(cfg.clone(), out_dir)?;
    for s in snapshots {
        let s = s.map_err(|e| CgError::Snapshot(e.into()))?;
        rec.add_with(&s.input(), &mut on_frame)?;
    }
    rec.finish_with(&mut on_frame)
}
