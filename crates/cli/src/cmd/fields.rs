//! Continuum fields by coarse-graining (docs/fields.md):
//!
//! - `dem2d fields DIR`: [`fields`], on a finished run, through [`dem2d_post::fields_on_run`];
//! - `[fields]` in a scenario: `dem2d_driver::fields::RunFields`, the hook a run calls after
//!   every step.

use crate::args::FieldsArgs;
use crate::{ExitCode, Failure};
use dem2d_fields::{CgError, Kernel};
use dem2d_post::{fields_on_run, parse_profile, PostError, PostFieldsConfig, Window};
use std::path::Path;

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
