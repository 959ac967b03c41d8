//! The `[fields]` hook of a run: [`RunFields`] samples the world every `fields.interval` of
//! simulated time into a [`dem2d_fields::FieldsRecorder`] writing `DIR/fields/`
//! (docs/fields.md).

use crate::{ExitCode, Failure};
use dem2d_engine::World;
use dem2d_fields::{
    Across, Axis, CgConfig, CgError, FieldsRecorder, Grid, Kernel, PeriodicCell, RunConfig, Vec2,
};
use dem2d_scenario::schema::{FieldsKernelFile, FieldsProfileFile};
use std::path::{Path, PathBuf};

/// The `[fields]` hook of `dem2d run`: samples the world every `fields.interval` of simulated
/// time (at the first step ending at or after k × interval) into a [`FieldsRecorder`] writing
/// `DIR/fields/`. Does nothing when the scenario has no (enabled) `[fields]`.
pub struct RunFields {
    inner: Option<Active>,
}

struct Active {
    recorder: FieldsRecorder,
    interval: f64,
    half_dt: f64,
    k_next: u64,
    dir: PathBuf,
    quiet: bool,
}

impl RunFields {
    /// Prepares the recorder for `scenario`'s `[fields]` over `world`, writing into
    /// `run_dir/fields` (stale frames of an earlier run there are removed).
    pub fn new(
        scenario: &dem2d_scenario::Scenario,
        run_dir: &Path,
        quiet: bool,
    ) -> Result<Self, Failure> {
        let Some(s) = &scenario.fields else {
            return Ok(Self { inner: None });
        };
        let kernel = match s.kernel {
            FieldsKernelFile::Gaussian => Kernel::Gaussian,
            FieldsKernelFile::Lucy => Kernel::Lucy,
        };
        let c = Vec2::splat(kernel.cutoff(s.width));
        // On a periodic domain the grid covers the cell once along its periodic axes and the
        // kernel wraps across them (dem2d_fields::periodic).
        let cell =
            dem2d_engine::Boundary::new(&scenario.params.periodic, scenario.params.domain.as_ref())
                .map(|b| PeriodicCell::of_boundary(&b));
        let grid = match &cell {
            Some(cell) => cell.grid(s.region.min - c, s.region.max + c, s.spacing),
            None => Grid::covering(s.region.min - c, s.region.max + c, s.spacing),
        };
        let (nx, ny) = (grid.nx, grid.ny);
        let profile = match s.profile {
            FieldsProfileFile::Y => Some(Axis::Y),
            FieldsProfileFile::X => Some(Axis::X),
            FieldsProfileFile::None => None,
        };
        // Profiles average over the region the discs occupy, `fields.region` (by default the
        // box of the walls, the initial discs and the sources' regions).
        // Along a periodic axis the grid covers the cell exactly once: average over all of it.
        let periodic_across = cell.as_ref().is_some_and(|c| match profile {
            Some(Axis::X) => c.y,
            _ => c.x,
        });
        let across = match profile {
            _ if periodic_across => Across::Grid,
            Some(Axis::X) => Across::Occupied {
                from: s.region.min.y,
                to: s.region.max.y,
            },
            _ => Across::Occupied {
                from: s.region.min.x,
                to: s.region.max.x,
            },
        };
        let cfg = RunConfig {
            profile,
            across,
            ..RunConfig::new(
                CgConfig {
                    periodic: cell,
                    ..CgConfig::new(grid, kernel, s.width)
                },
                s.window as usize,
            )
        };
        let dir = run_dir.join("fields");
        dem2d_post::clear_old(&dir).map_err(|e| Failure::new(ExitCode::Runtime, e))?;
        let recorder = FieldsRecorder::new(cfg, &dir).map_err(recorder_failure)?;
        if !quiet {
            eprintln!(
                "fields: {} kernel, w = {} m, grid {} × {} nodes of {} m, a sample every {} s, \
                 {} per frame, into {}",
                kernel.name(),
                s.width,
                nx,
                ny,
                s.spacing,
                s.interval,
                s.window,
                dir.display()
            );
        }
        Ok(Self {
            inner: Some(Active {
                recorder,
                interval: s.interval,
                half_dt: 0.5 * scenario.params.dt,
                k_next: 0,
                dir,
                quiet,
            }),
        })
    }

    /// Call after every step: samples `world` when a sample is due.
    pub fn after_step(&mut self, world: &World) -> Result<(), Failure> {
        let Some(a) = &mut self.inner else {
            return Ok(());
        };
        let t = world.time();
        if t + a.half_dt >= a.k_next as f64 * a.interval {
            a.recorder.add_world(world).map_err(recorder_failure)?;
            while a.k_next as f64 * a.interval <= t + a.half_dt {
                a.k_next += 1;
            }
        }
        Ok(())
    }

    /// Writes the last frame, `fields.pvd` and the run-averaged profile.
    pub fn finish(self) -> Result<(), Failure> {
        let Some(a) = self.inner else {
            return Ok(());
        };
        let summary = a.recorder.finish().map_err(recorder_failure)?;
        if !a.quiet {
            eprintln!(
                "fields: {} samples, {} frames, {} files in {}",
                summary.samples,
                summary.frames,
                summary.files.len(),
                a.dir.display()
            );
        }
        Ok(())
    }
}

fn recorder_failure(e: CgError) -> Failure {
    let code = match e {
        CgError::Io { .. } => ExitCode::Runtime,
        _ => ExitCode::Input,
    };
    Failure::new(code, anyhow::anyhow!("fields: {e}"))
}
