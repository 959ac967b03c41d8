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
        ..RenderOptions::default()
    };
    let report = render_run(&a.dir, &opts).map_err(|e| {
        let code = match e {
            RenderError::Invalid(_) | RenderError::Output(_) => ExitCode::Input,
            _ => ExitCode::Runtime,
        };
        Failure::new(code, e)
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
        let cfg = dem2d_post::PostFieldsConfig {
            every: a.every as usize,
            ..dem2d_post::PostFieldsConfig::default()
        };
        let maps = dem2d_post::fields_on_run(&a.dir, &cfg)
            .map_err(|e| Failure::new(ExitCode::Runtime, e))?;
        for f in &maps.frames {
            for p in [&f.pressure_png, &f.velocity_png].into_iter().flatten() {
                println!("wrote {}", p.display());
            }
        }
    }
    Ok(())
}
