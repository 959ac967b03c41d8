//! Continuum fields by coarse-graining (docs/fields.md):
//!
//! - `dem2d fields DIR`: [`fields`], on a finished run, through [`dem2d_post::fields_on_run`];
//! - `[fields]` in a scenario: [`RunFields`], the hook `dem2d run` calls after every step,
//!   feeding a [`dem2d_fields::FieldsRecorder`] every `fields.interval` of simulated time.

use crate::args::FieldsArgs;
use crate::{ExitCode, Failure};
use dem2d_engine::World;
use dem2d_fields::{
    Axis, CgConfig, CgError, FieldsRecorder, Grid, Kernel, PeriodicCell, RunConfig, Vec2,
};
use dem2d_post::{fields_on_run, parse_profile, PostError, PostFieldsConfig, Window};
use dem2d_scenario::schema::{FieldsKernelFile, FieldsProfileFile};
use std::path::{Path, PathBuf};

/// `dem2d fields DIR ...`.
pub fn fields(a: &FieldsArgs) -> Result<(), Failure> {
    let input = |m: String| Failure::new(ExitCode::Input, anyhow::anyhow!(m));
    let kernel = Kernel::from_name(&a.kernel).ok_or_else(|| {
        input(format!(
            "--kernel '{}': expected gaussian or lucy",
            a.kernel
        ))
    })?;
    let window: Window = a.window.parse().map_err(|e| input(format!("--{e}")))?;
    let profile = parse_profile(&a.profile).map_err(|e| input(format!("--{e}")))?;
    for (name, v) in [("--width", a.width), ("--spacing", a.spacing)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(input(format!("{name} {v}: expected a length > 0 (m)")));
            }
        }
    }
    if !a.dir.join(dem2d_output::names::PARTICLES_PVD).is_file() {
        return Err(input(format!(
            "{}: not a run folder (no {} in it)",
            a.dir.display(),
            dem2d_output::names::PARTICLES_PVD
        )));
    }
    let cfg = PostFieldsConfig {
        width: a.width,
        spacing: a.spacing,
        kernel,
        window,
        every: a.every as usize,
        profile,
        out_dir: a.out.clone(),
        maps: !a.no_maps,
        ..PostFieldsConfig::default()
    };
    let out_dir = a.out.clone().unwrap_or_else(|| a.dir.join("fields"));
    let report = fields_on_run(&a.dir, &cfg).map_err(|e| post_failure(e, &out_dir))?;

    let g = &report.grid;
    println!(
        "dem2d fields {}: {} snapshots, {} frames; {} kernel, w = {:.4} mm, spacing {:.4} mm, grid {} × {} \
         nodes from ({:.4}, {:.4}) m{}",
        a.dir.display(),
        report.samples,
        report.frames.len(),
        report.kernel.name(),
        1e3 * report.width,
        1e3 * report.spacing,
        g.nx,
        g.ny,
        g.origin.x,
        g.origin.y,
        if report.contacts {
            ""
        } else {
            "; no contacts saved: no contact stress"
        }
    );
    let mut worst: f64 = 0.0;
    if !a.quiet {
        println!(
            "{:>5} {:>10} {:>9} {:>14} {:>14} {:>10} {:>12} {:>10}",
            "frame",
            "t (s)",
            "snapshots",
            "mass grid (kg)",
            "mass discs(kg)",
            "rel. diff",
            "max P (N/m)",
            "max |V|"
        );
    }
    for (k, f) in report.frames.iter().enumerate() {
        let rel = if f.disc_mass > 0.0 {
            (f.mass_on_grid - f.disc_mass) / f.disc_mass
        } else {
            0.0
        };
        worst = worst.max(rel.abs());
        if !a.quiet {
            println!(
                "{k:>5} {:>10.4} {:>9} {:>14.6e} {:>14.6e} {:>10.2e} {:>12.4e} {:>10.4e}",
                f.time,
                f.snapshots.len(),
                f.mass_on_grid,
                f.disc_mass,
                rel,
                f.max_pressure,
                f.max_speed
            );
        }
    }
    println!("mass on grid vs disc mass: largest relative difference {worst:.2e}");
    if !a.quiet {
        for f in &report.files {
            println!("wrote {}", f.display());
        }
    }
    println!(
        "{} files in {}",
        report.files.len(),
        report.out_dir.display()
    );
    Ok(())
}

/// Exit 2 for a bad option or a run folder that cannot be read or holds too little, 3 for
/// output that cannot be written (an I/O error under the output folder, a picture that cannot
/// be encoded).
fn post_failure(e: PostError, out_dir: &Path) -> Failure {
    use dem2d_output::OutputError;
    use dem2d_render::RenderError;
    let io_in_out = |p: &Path| p.starts_with(out_dir);
    let code = match &e {
        PostError::Invalid(_) => ExitCode::Input,
        PostError::Fields(CgError::Io { .. }) => ExitCode::Runtime,
        PostError::Fields(_) => ExitCode::Input,
        PostError::Output(OutputError::Io { path, .. })
        | PostError::Render(RenderError::Output(OutputError::Io { path, .. })) => {
            if io_in_out(path) {
                ExitCode::Runtime
            } else {
                ExitCode::Input
            }
        }
        PostError::Output(OutputError::Plot { .. }) => ExitCode::Runtime,
        PostError::Output(_) => ExitCode::Input,
        PostError::Render(RenderError::Output(_) | RenderError::Invalid(_)) => ExitCode::Input,
        PostError::Render(_) => ExitCode::Runtime,
    };
    // The message already holds its cause: no source chain repeated by `{:#}`.
    Failure::new(code, anyhow::anyhow!("{e}"))
}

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
        let cfg = RunConfig {
            profile,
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
