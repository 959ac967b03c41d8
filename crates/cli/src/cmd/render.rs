//! `dem2d render`: pictures of a run's output folder, by `dem2d-render`.

use crate::args::{ColorBy, RenderArgs};
use crate::{ExitCode, Failure};
use dem2d_render::{render_run, RenderError, RenderOptions};

/// Renders the run in `a.dir` and lists what was written.
pub fn render(a: &RenderArgs) -> Result<(), Failure> {
    if !a.dir.is_dir() {
        return Err(Failure::new(
            ExitCode::Input,
            anyhow::anyhow!(
                "{} is not a folder (give a run's output folder)",
                a.dir.display()
            ),
        ));
    }
    let pvd = a.dir.join(dem2d_output::names::PARTICLES_PVD);
    if !pvd.is_file() {
        return Err(Failure::new(
            ExitCode::Input,
            anyhow::anyhow!(
                "{} holds no run (no {}): give a run's output folder",
                a.dir.display(),
                dem2d_output::names::PARTICLES_PVD
            ),
        ));
    }
    let both = !a.gif && !a.mp4;
    let opts = RenderOptions {
        color_by: match a.color {
            ColorBy::Speed => dem2d_render::ColorBy::Speed,
            ColorBy::Id => dem2d_render::ColorBy::Id,
            ColorBy::Force => dem2d_render::ColorBy::ContactForce,
        },
        every: a.every as usize,
        width: a.width,
        times: a.times.clone(),
        montage: a.montage,
        gif: a.gif || both,
        mp4: a.mp4 || both,
        fps: a.fps,
        axes: !a.no_axes,
        regions: if a.regions {
            regions_of(&a.dir)?
        } else {
            Vec::new()
        },
        ..RenderOptions::default()
    };
    let report = render_run(&a.dir, &opts).map_err(|e| {
        let code = match e {
            RenderError::Invalid(_) | RenderError::Output(_) => ExitCode::Input,
            _ => ExitCode::Runtime,
        };
        // The message already holds its cause: printed once, not again by `{:#}`.
        Failure::new(code, anyhow::anyhow!("{e}"))
    })?;
    println!(
        "{} frames ({} × {} px) in {}",
        report.frames.len(),
        report.frame_size.0,
        report.frame_size.1,
        a.dir.join("frames").display()
    );
    for p in [&report.gif, &report.mp4, &report.montage]
        .into_iter()
        .flatten()
    {
        println!("wrote {}", p.display());
    }
    if let Some(why) = &report.mp4_skipped {
        if a.mp4 || both {
            println!("no MP4: {why}");
        }
    }
    if a.fields {
        // The snapshots just rendered, into the render's own folder: DIR/fields holds what the
        // run's [fields] wrote, and stays as it is.
        let out = a.dir.join("frames").join("fields");
        let cfg = dem2d_post::PostFieldsConfig {
            snapshots: Some(report.snapshots.clone()),
            out_dir: Some(out),
            ..dem2d_post::PostFieldsConfig::default()
        };
        let maps = dem2d_post::fields_on_run(&a.dir, &cfg).map_err(|e| {
            let code = match e {
                dem2d_post::PostError::Invalid(_) => ExitCode::Input,
                _ => ExitCode::Runtime,
            };
            Failure::new(code, anyhow::anyhow!("{e}"))
        })?;
        for f in &maps.frames {
            for p in [&f.pressure_png, &f.velocity_png].into_iter().flatten() {
                println!("wrote {}", p.display());
            }
        }
    }
    Ok(())
}

/// The domain box, the sources' and the sinks' regions of the run in `dir`, from its
/// `run.toml`.
fn regions_of(dir: &std::path::Path) -> Result<Vec<dem2d_render::Region>, Failure> {
    use dem2d_render::{Region, RegionKind};
    let toml = dir.join(dem2d_output::names::RUN_TOML);
    if !toml.is_file() {
        return Err(Failure::new(
            ExitCode::Input,
            anyhow::anyhow!(
                "--regions: {} does not exist (the regions are read from the run's resolved \
                 scenario)",
                toml.display()
            ),
        ));
    }
    let s = super::load(&toml, &[])?;
    let mut out = Vec::new();
    if let Some(d) = s.params.domain {
        out.push(Region {
            kind: RegionKind::Domain,
            label: "domain".into(),
            lo: d.min,
            hi: d.max,
        });
    }
    for src in &s.sources {
        out.push(Region {
            kind: RegionKind::Source,
            label: src.name.clone(),
            lo: src.region.min,
            hi: src.region.max,
        });
    }
    for sink in &s.sinks {
        out.push(Region {
            kind: RegionKind::Sink,
            label: sink.name.clone(),
            lo: sink.region.min,
            hi: sink.region.max,
        });
    }
    Ok(out)
}
