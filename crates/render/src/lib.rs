//! # dem2d-render
//!
//! `dem2d render DIR`: pictures of a run from its output files (see `dem2d-output`).
//! [`render_run`] reads `DIR/particles.pvd`, the snapshots it lists and the walls
//! (`DIR/walls.pvd` when the walls move, else `DIR/walls.vtp`), and writes
//! - one PNG per selected snapshot, `DIR/frames/frame_NNNNNN.png` (NNNNNN: the snapshot's
//!   number), discs coloured on the viridis scale by speed, id or contact force, with the walls,
//!   axes with ticks in metres, the time, the disc count and a colour bar; the view box is
//!   fixed for the whole run (the box of the walls, of the regions asked for and of every
//!   disc in the rendered snapshots);
//! - `DIR/animation.gif`, quantised to a fixed palette;
//! - `DIR/animation.mp4` when `ffmpeg` is on the PATH (skipped otherwise, and said so in the
//!   report);
//! - optionally `DIR/montage.png`, the selected frames side by side.
//!
//! ```no_run
//! use dem2d_render::{render_run, RenderOptions};
//! let opts = RenderOptions { times: Some(vec![3.3, 10.6, 19.3, 30.0]), montage: true,
//!     ..RenderOptions::default() };
//! let report = render_run("out/cascade".as_ref(), &opts).unwrap();
//! println!("{} frames, montage {:?}", report.frames.len(), report.montage);
//! ```

#![warn(missing_docs)]

pub mod colormap;
pub mod error;
pub mod frame;
pub mod gif;
pub mod montage;
pub mod mp4;
pub mod options;
pub mod select;
pub mod text;
pub mod view;

pub use error::RenderError;
pub use options::{ColorBy, Region, RegionKind, RenderOptions, RenderReport};

use dem2d_output::{
    names, read_pvd, read_snapshot, read_walls, read_walls_at, Snapshot, Vec2, WallSegment,
};
use frame::{draw_frame, FrameStyle};
use std::path::{Path, PathBuf};
use view::View;

/// Most frames a montage takes.
pub const MAX_MONTAGE_FRAMES: usize = 24;

/// The per-disc values that `mode` colours by.
pub fn color_values(snap: &Snapshot, mode: ColorBy) -> Vec<f64> {
    match mode {
        ColorBy::Speed => snap.speed(),
        ColorBy::Id => snap.id.iter().map(|&i| i as f64).collect(),
        ColorBy::ContactForce => snap.contact_force.clone(),
    }
}

/// The walls of a run: fixed (one set) or moving (one set per wall snapshot, with times).
#[derive(Debug, Clone)]
pub enum RunWalls {
    /// `walls.vtp`: the walls never move (empty when the run has no walls file).
    Fixed(Vec<WallSegment>),
    /// `walls.pvd`: the wall snapshots (time (s), file).
    Moving(Vec<(f64, PathBuf)>),
}

impl RunWalls {
    /// The walls of the run in `dir`: `walls.pvd` when it lists snapshots, else `walls.vtp`.
    pub fn read(dir: &Path) -> Result<Self, RenderError> {
        let pvd = dir.join(names::WALLS_PVD);
        if pvd.exists() {
            let list = read_pvd(&pvd)?;
            if !list.is_empty() {
                return Ok(RunWalls::Moving(list));
            }
        }
        let vtp = dir.join(names::WALLS_VTP);
        Ok(RunWalls::Fixed(if vtp.exists() {
            read_walls(&vtp)?
        } else {
            Vec::new()
        }))
    }

    /// The walls at the wall snapshot nearest to `t` (s).
    pub fn at(&self, t: f64) -> Result<Vec<WallSegment>, RenderError> {
        match self {
            RunWalls::Fixed(w) => Ok(w.clone()),
            RunWalls::Moving(list) => {
                let best = list
                    .iter()
                    .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
                    .expect("non-empty");
                Ok(read_walls_at(&best.1)?.1)
            }
        }
    }
}

/// Grows the box (`lo`, `hi`) to hold `walls`.
pub fn grow_walls(lo: &mut Vec2, hi: &mut Vec2, walls: &[WallSegment]) {
    for w in walls {
        for &p in w.points.iter().chain([&w.p, &w.q]) {
            *lo = lo.min(p);
            *hi = hi.max(p);
        }
    }
}

/// The top of the colour scale for one frame's `values`: the largest finite value, or for
/// contact forces (where a few impacts dwarf the rest) the 99th percentile.
fn scale_top(mut values: Vec<f64>, mode: ColorBy) -> f64 {
    values.retain(|v| v.is_finite());
    if values.is_empty() {
        return 0.0;
    }
    if mode == ColorBy::ContactForce {
        let k = ((values.len() - 1) as f64 * 0.99).round() as usize;
        let (_, v, _) = values.select_nth_unstable_by(k, f64::total_cmp);
        *v
    } else {
        values.into_iter().fold(0.0, f64::max)
    }
}

/// Decimals for time stamps of frames at the sorted `times` (s): enough to tell them apart
/// (1 to 6; 3 for a single frame).
pub fn time_decimals(times: &[f64]) -> usize {
    let mut d = f64::INFINITY;
    for w in times.windows(2) {
        let g = (w[1] - w[0]).abs();
        if g > 0.0 {
            d = d.min(g);
        }
    }
    if d.is_finite() {
        ((-d.log10()).ceil().max(0.0) as usize + 1).clamp(1, 6)
    } else {
        3
    }
}

/// Removes `frame_*.png` from `frames` (left by an earlier render).
fn clear_frames(frames: &Path) -> Result<(), RenderError> {
    if let Ok(entries) = std::fs::read_dir(frames) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("frame_") && name.ends_with(".png") {
                std::fs::remove_file(e.path()).map_err(|err| RenderError::io(e.path(), err))?;
            }
        }
    }
    Ok(())
}

fn png_bytes(pm: &tiny_skia::Pixmap, path: &Path) -> Result<Vec<u8>, RenderError> {
    pm.encode_png().map_err(|e| RenderError::Encode {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Renders the run in `dir` as described in the crate documentation.
pub fn render_run(dir: &Path, opts: &RenderOptions) -> Result<RenderReport, RenderError> {
    if !(64..=16384).contains(&opts.width) {
        return Err(RenderError::Invalid(format!(
            "width {} px: expected 64 to 16384",
            opts.width
        )));
    }
    if let Some((lo, hi)) = opts.range {
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(RenderError::Invalid(format!(
                "colour range {lo}..{hi}: expected finite numbers, lower < upper"
            )));
        }
    }
    let pvd = dir.join(names::PARTICLES_PVD);
    let list = read_pvd(&pvd)?;
    if list.is_empty() {
        return Err(RenderError::Invalid(format!(
            "{}: no snapshots to render",
            pvd.display()
        )));
    }
    let times: Vec<f64> = list.iter().map(|e| e.0).collect();
    let selected = select::select(&times, opts.every, opts.times.as_deref());
    if opts.montage && selected.len() > MAX_MONTAGE_FRAMES {
        return Err(RenderError::Invalid(format!(
            "a montage of {} frames is too wide (at most {MAX_MONTAGE_FRAMES}): choose frames \
             with --times or --every",
            selected.len()
        )));
    }
    let walls = RunWalls::read(dir)?;

    // pass 1: the view box and the colour range
    let mut lo = Vec2::splat(f64::INFINITY);
    let mut hi = Vec2::splat(f64::NEG_INFINITY);
    if let RunWalls::Fixed(w) = &walls {
        grow_walls(&mut lo, &mut hi, w);
    }
    for r in &opts.regions {
        lo = lo.min(r.lo);
        hi = hi.max(r.hi);
    }
    // The view holds the walls, the regions and every disc of the rendered snapshots (discs
    // that left through an outlet stay in the picture).
    let mut vmax: f64 = 0.0;
    for &k in &selected {
        if let RunWalls::Moving(_) = walls {
            let w = walls.at(times[k])?;
            grow_walls(&mut lo, &mut hi, &w);
        }
        let snap = read_snapshot(&list[k].1)?;
        if opts.range.is_none() {
            vmax = vmax.max(scale_top(color_values(&snap, opts.color_by), opts.color_by));
        }
        for (p, r) in snap.position.iter().zip(&snap.radius) {
            if p.is_finite() && r.is_finite() {
                lo = lo.min(*p - Vec2::splat(*r));
                hi = hi.max(*p + Vec2::splat(*r));
            }
        }
    }
    let range = opts
        .range
        .unwrap_or((0.0, if vmax > 0.0 { vmax } else { 1.0 }));
    let sel_times: Vec<f64> = selected.iter().map(|&k| times[k]).collect();
    let mut sorted = sel_times.clone();
    sorted.sort_by(f64::total_cmp);
    let style = FrameStyle {
        view: View::fit(lo, hi, opts.width),
        range,
        title: opts.color_by.title().to_string(),
        time_decimals: time_decimals(&sorted),
        axes: opts.axes,
    };
    let (fw, fh) = style.size();

    // pass 2: the frames
    let frames_dir = dir.join("frames");
    std::fs::create_dir_all(&frames_dir).map_err(|e| RenderError::io(&frames_dir, e))?;
    clear_frames(&frames_dir)?;
    let mut gif = if opts.gif {
        Some(gif::GifWriter::create(
            &dir.join("animation.gif"),
            fw,
            fh,
            opts.fps,
        )?)
    } else {
        None
    };
    let mut frames = Vec::with_capacity(selected.len());
    let mut kept = Vec::new();
    for &k in &selected {
        let snap = read_snapshot(&list[k].1)?;
        let w = walls.at(times[k])?;
        let values = color_values(&snap, opts.color_by);
        let pm = draw_frame(&style, &snap, &w, &values, &opts.regions);
        let path = frames_dir.join(format!("frame_{k:06}.png"));
        dem2d_output::atomic::write_atomic(&path, &png_bytes(&pm, &path)?)?;
        if let Some(g) = gif.as_mut() {
            g.add(&pm)?;
        }
        if opts.montage {
            kept.push(pm);
        }
        frames.push(path);
    }
    let gif = gif.map(|g| g.finish()).transpose()?;
    let montage = if opts.montage {
        let path = dir.join("montage.png");
        let pm = montage::montage(&kept)
            .ok_or_else(|| RenderError::Invalid("montage: no frames".into()))?;
        dem2d_output::atomic::write_atomic(&path, &png_bytes(&pm, &path)?)?;
        Some(path)
    } else {
        None
    };
    let (mp4, mp4_skipped) = if !opts.mp4 {
        (None, Some("not asked for".to_string()))
    } else {
        match mp4::find_ffmpeg() {
            None => (None, Some("ffmpeg is not on the PATH".to_string())),
            Some(ff) => {
                let out = dir.join("animation.mp4");
                match mp4::write_mp4(&ff, &frames, opts.fps, &out) {
                    Ok(()) => (Some(out), None),
                    Err(why) => (None, Some(why)),
                }
            }
        }
    };
    Ok(RenderReport {
        frames,
        times: sel_times,
        snapshots: selected,
        frame_size: (fw, fh),
        color_range: range,
        gif,
        mp4,
        mp4_skipped,
        montage,
    })
}
