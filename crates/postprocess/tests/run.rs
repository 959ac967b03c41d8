//! `fields_on_run` on a run written by `RunOutput`: a packing settled under gravity in a box
//! with frictionless side walls, three snapshots saved with their contacts.

use dem2d_engine::*;
use dem2d_fields::{Kernel, Normalisation};
use dem2d_output::RunOutput;
use dem2d_post::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const R: f64 = 0.005;
const RHO_S: f64 = 2500.0;
const G: f64 = 9.81;

struct Run {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
    /// Total disc mass (kg).
    mass: f64,
    /// Highest disc top (m).
    top: f64,
}

/// 16 × 10 discs (radii 0.8R..1.2R) dropped into a box 16 × 2.5R wide and settled with global
/// damping, then three snapshots 20 steps apart.
fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let discs = Material {
            name: "glass".into(),
            density: RHO_S,
            k_n: 1e4,
            k_s: 1e4,
            friction: 0.45,
            cohesion: 0.0,
            damping: Damping::Ratio(0.3),
        };
        let smooth = Material {
            name: "smooth".into(),
            friction: 0.0,
            ..discs.clone()
        };
        let params = Params {
            dt: 5e-5,
            gravity: Vec2::new(0.0, -G),
            global_damping: 8.0,
            threads: 1,
            ..Params::default()
        };
        let mut world =
            World::new(params, MaterialTable::new(vec![discs, smooth]).unwrap()).unwrap();
        let (cols, rows) = (16, 10);
        let pitch = 2.5 * R;
        let width = cols as f64 * pitch;
        let height = (rows as f64 + 2.0) * pitch;
        for (name, p, q) in [
            ("floor", Vec2::new(0.0, 0.0), Vec2::new(width, 0.0)),
            ("left", Vec2::new(0.0, 0.0), Vec2::new(0.0, height)),
            ("right", Vec2::new(width, 0.0), Vec2::new(width, height)),
        ] {
            world.add_wall(Wall::fixed(name, p, q, 1)).unwrap();
        }
        let mut rng = Rng::seed_from_u64(7);
        for j in 0..rows {
            for i in 0..cols {
                let x = Vec2::new(
                    (i as f64 + 0.5) * pitch + rng.range(-0.1, 0.1) * R,
                    (j as f64 + 0.5) * pitch + 0.2 * R,
                );
                world
                    .add_disc(DiscInit::at_rest(x, rng.range(0.8 * R, 1.2 * R), 0))
                    .unwrap();
            }
        }
        let m_ref = RHO_S * std::f64::consts::PI * R * R * 0.01;
        let threshold = 1e-12 * m_ref * G * R * (cols * rows) as f64;
        let mut steps = 0;
        loop {
            let s = world.step_with_summary().unwrap();
            steps += 50;
            if (steps > 2000 && s.kinetic_energy < threshold) || steps > 200_000 {
                println!(
                    "settled in {steps} steps, kinetic energy {:.3e} J",
                    s.kinetic_energy
                );
                break;
            }
            for _ in 0..49 {
                world.step().unwrap();
            }
        }
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("settled");
        let mut out = RunOutput::create(&dir, &world, "").unwrap();
        for _ in 0..3 {
            let mut s = world.step_with_summary().unwrap();
            for _ in 1..20 {
                s = world.step_with_summary().unwrap();
            }
            out.record(&world, &s).unwrap();
        }
        out.finish().unwrap();
        let p = world.particles();
        let top = (0..p.len())
            .map(|i| p.position[i].y + p.radius[i])
            .fold(0.0, f64::max);
        Run {
            _tmp: tmp,
            dir,
            mass: p.mass.iter().sum(),
            top,
        }
    })
}

fn png_size(path: &Path) -> (u32, u32) {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut r = png::Decoder::new(f).read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    (info.width, info.height)
}

/// Columns of a CSV by name.
fn csv_columns(path: &Path, names: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    idx.iter()
        .map(|&k| rows.iter().map(|r| r[k]).collect())
        .collect()
}

#[test]
fn fields_maps_stress_and_mass_of_a_settled_run() {
    let run = run();
    let out = run.dir.join("post");
    let cfg = PostFieldsConfig {
        width: Some(R),
        kernel: Kernel::Gaussian,
        normalisation: Normalisation::Discrete,
        window: Window::All,
        out_dir: Some(out.clone()),
        ..PostFieldsConfig::default()
    };
    let rep = fields_on_run(&run.dir, &cfg).unwrap();
    if let Ok(keep) = std::env::var("DEM2D_POST_KEEP") {
        for f in ["pressure_000000.png", "velocity_000000.png"] {
            std::fs::copy(out.join(f), Path::new(&keep).join(f)).unwrap();
        }
    }
    println!(
        "grid {} × {} nodes, spacing {} m, w = {} m, {} samples, {} frames",
        rep.grid.nx,
        rep.grid.ny,
        rep.spacing,
        rep.width,
        rep.samples,
        rep.frames.len()
    );
    assert!(rep.contacts);
    assert_eq!(rep.samples, 3);
    assert_eq!(rep.frames.len(), 1);
    assert_eq!(rep.spacing, 0.5 * R);
    let f = &rep.frames[0];
    assert_eq!(f.snapshots, [0, 1, 2]);

    // files
    for name in [
        "fields_000000.vti",
        "fields.pvd",
        "profile_y.csv",
        "profile_y_000000.csv",
    ] {
        let p = out.join(name);
        assert!(p.metadata().unwrap().len() > 100, "{name}");
        assert!(rep.files.contains(&p), "{name} not reported");
    }
    for png in [
        f.pressure_png.as_ref().unwrap(),
        f.velocity_png.as_ref().unwrap(),
    ] {
        let (w, h) = png_size(png);
        println!("{}: {w} × {h} px", png.display());
        assert!(w >= 320 && h > 100);
    }
    assert_eq!(
        f.pressure_png.as_deref(),
        Some(out.join("pressure_000000.png").as_path())
    );

    // mass: discrete normalisation, the grid covering every kernel
    let rel_mass = (f.mass_on_grid / run.mass - 1.0).abs();
    println!(
        "mass on grid {:.9e} kg, discs {:.9e} kg (saved {:.9e}): relative {rel_mass:.2e}",
        f.mass_on_grid, run.mass, f.disc_mass
    );
    assert_eq!(f.disc_mass.to_bits(), run.mass.to_bits());
    assert!(rel_mass < 1e-6);

    // σ_yy at mid-depth against the weight above, −g ∫ρ̄ dy, from the run-averaged profile
    let cols = csv_columns(&out.join("profile_y.csv"), &["y", "density", "syy"]);
    let (ys, rho, syy) = (&cols[0], &cols[1], &cols[2]);
    let mut weight = vec![0.0; ys.len()];
    for j in (0..ys.len() - 1).rev() {
        weight[j] = weight[j + 1] + G * 0.5 * (rho[j] + rho[j + 1]) * (ys[j + 1] - ys[j]);
    }
    let mid = (0..ys.len())
        .min_by(|&a, &b| {
            (ys[a] - 0.5 * run.top)
                .abs()
                .total_cmp(&(ys[b] - 0.5 * run.top).abs())
        })
        .unwrap();
    let rel = |j: usize| (syy[j] + weight[j]).abs() / weight[j];
    println!(
        "mid-depth y = {:.4} m (top {:.4} m): σ_yy = {:.5} N/m, −weight above = {:.5} N/m, {:.3} %",
        ys[mid],
        run.top,
        syy[mid],
        -weight[mid],
        100.0 * rel(mid)
    );
    assert!(rel(mid) < 0.05);
    let c = Kernel::Gaussian.cutoff(R);
    let band: Vec<usize> = (0..ys.len())
        .filter(|&j| ys[j] > c + 2.0 * R && ys[j] < run.top - c - 2.0 * R)
        .collect();
    let worst = band.iter().map(|&j| rel(j)).fold(0.0, f64::max);
    println!(
        "{} rows in y ∈ [{:.4}, {:.4}] m: max deviation {:.3} %",
        band.len(),
        c + 2.0 * R,
        run.top - c - 2.0 * R,
        100.0 * worst
    );
    assert!(band.len() >= 10 && worst < 0.05);
    // pressure map scale: the deepest pressure is about the full weight
    assert!(f.max_pressure > 0.0);
}

/// Standard normal CDF Φ(z), by the complementary error function's series (|error| < 1.5e-7).
fn phi(z: f64) -> f64 {
    // Abramowitz & Stegun 7.1.26 for erf.
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-x * x).exp();
    if z >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

#[test]
fn profile_stress_is_the_weight_of_the_discs_above_per_unit_width() {
    // Between frictionless side walls the floor carries the weight, so −σ_yy(y) averaged over
    // the width W that the discs occupy is g Σ m_i [y_i > y] / W, smoothed as the kernel
    // smooths the disc centres: g Σ m_i Φ((y_i − y)/w) / W (Gaussian kernel, σ = w per axis).
    // Averaging over the whole grid instead (which reaches past the walls by the cut-off 3w on
    // each side) gives W/(W + 6w) of it, 13 % low here.
    let run = run();
    let out = run.dir.join("post-profile");
    let w = R;
    let cfg = PostFieldsConfig {
        width: Some(w),
        kernel: Kernel::Gaussian,
        window: Window::All,
        out_dir: Some(out.clone()),
        maps: false,
        ..PostFieldsConfig::default()
    };
    let rep = fields_on_run(&run.dir, &cfg).unwrap();
    let text = std::fs::read_to_string(out.join("profile_y.csv")).unwrap();
    let comment = text.lines().next().unwrap();
    println!("{comment}");
    let dem2d_fields::Across::Occupied { from, to } = rep.across else {
        panic!("default profile range: {:?}", rep.across);
    };
    let width = to - from;
    // the discs touch both side walls: the region they occupy is the walls' inner box, 0.2 m
    assert!((from - 0.0).abs() < 0.05 * R && (to - 16.0 * 2.5 * R).abs() < 0.05 * R);
    assert!(comment.contains("region the discs occupy"), "{comment}");
    assert!(comment.contains(&format!("{width:e}")), "{comment}");
    let snaps: Vec<_> = dem2d_output::read_pvd(&run.dir.join("particles.pvd"))
        .unwrap()
        .into_iter()
        .map(|(_, p)| dem2d_output::read_snapshot(&p).unwrap())
        .collect();
    let weight_above = |y: f64| {
        snaps
            .iter()
            .map(|s| {
                s.position
                    .iter()
                    .zip(&s.mass)
                    .map(|(p, m)| m * phi((p.y - y) / w))
                    .sum::<f64>()
            })
            .sum::<f64>()
            * G
            / (snaps.len() as f64 * width)
    };
    let cols = csv_columns(&out.join("profile_y.csv"), &["y", "syy"]);
    let (ys, syy) = (&cols[0], &cols[1]);
    let c = Kernel::Gaussian.cutoff(w);
    let mut worst: f64 = 0.0;
    let mut rows = 0;
    for j in 0..ys.len() {
        if ys[j] > c + 2.0 * R && ys[j] < run.top - c - 2.0 * R {
            let want = weight_above(ys[j]);
            let rel = (-syy[j] - want).abs() / want;
            if rows % 4 == 0 {
                println!(
                    "y = {:.4} m: −σ_yy = {:.5} N/m, weight above / W = {want:.5} N/m ({:+.2} %)",
                    ys[j],
                    -syy[j],
                    100.0 * (-syy[j] / want - 1.0)
                );
            }
            worst = worst.max(rel);
            rows += 1;
        }
    }
    println!("{rows} rows, largest deviation {:.3} %", 100.0 * worst);
    assert!(rows >= 10);
    assert!(worst < 0.02, "largest deviation {worst}");
    // the floor's force is the total weight (the side walls are frictionless)
    let floor_load = weight_above(-1.0) * width;
    assert!((floor_load / (run.mass * G) - 1.0).abs() < 1e-9);
}

#[test]
fn defaults_every_and_old_runs_without_contacts() {
    let run = run();
    let out = run.dir.join("post_defaults");
    let cfg = PostFieldsConfig {
        every: 2,
        out_dir: Some(out.clone()),
        map_size: 300,
        ..PostFieldsConfig::default()
    };
    let rep = fields_on_run(&run.dir, &cfg).unwrap();
    // default width: the mean diameter; spacing w/2; snapshots 0 and 2, one frame each
    assert!((rep.width / (2.0 * R) - 1.0).abs() < 0.1, "{}", rep.width);
    assert_eq!(rep.spacing, 0.5 * rep.width);
    assert_eq!(rep.frames.len(), 2);
    assert_eq!(rep.frames[1].snapshots, [2]);
    for (k, f) in rep.frames.iter().enumerate() {
        let rel = (f.mass_on_grid / run.mass - 1.0).abs();
        println!(
            "default frame {k}: t = {} s, mass relative error {rel:.2e} (continuous)",
            f.time
        );
        assert!(rel < 5e-4);
        assert!(out.join(format!("velocity_{k:06}.png")).exists());
        assert!(out.join(format!("fields_{k:06}.vti")).exists());
    }

    // An old run: no contacts files.
    let old = run.dir.parent().unwrap().join("old");
    std::fs::create_dir_all(&old).unwrap();
    for e in std::fs::read_dir(&run.dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if e.path().is_file() && !name.starts_with("contacts_") {
            std::fs::copy(e.path(), old.join(&name)).unwrap();
        }
    }
    let err = fields_on_run(&old, &PostFieldsConfig::default()).unwrap_err();
    assert!(err.to_string().contains("no contacts file"), "{err}");
    let rep = fields_on_run(
        &old,
        &PostFieldsConfig {
            require_contacts: false,
            maps: false,
            ..PostFieldsConfig::default()
        },
    )
    .unwrap();
    assert!(!rep.contacts);
    assert_eq!(rep.frames.len(), 3);
    assert!(rep.frames[0].pressure_png.is_none());
    assert!(old.join("fields/fields_000002.vti").exists());

    // bad options
    for bad in [
        PostFieldsConfig {
            every: 0,
            ..PostFieldsConfig::default()
        },
        PostFieldsConfig {
            width: Some(-1.0),
            ..PostFieldsConfig::default()
        },
        PostFieldsConfig {
            window: Window::Snapshots(0),
            ..PostFieldsConfig::default()
        },
    ] {
        assert!(matches!(
            fields_on_run(&run.dir, &bad),
            Err(PostError::Invalid(_))
        ));
    }
    assert_eq!("all".parse::<Window>(), Ok(Window::All));
    assert_eq!("4".parse::<Window>(), Ok(Window::Snapshots(4)));
    assert!("0".parse::<Window>().is_err());
    assert_eq!(parse_profile("none"), Ok(None));
}

#[test]
fn an_oversized_grid_is_refused_before_anything_is_allocated_or_written() {
    let run = run();
    for (spacing, what) in [
        (1e-5, "of memory"),
        (1e-8, "more nodes than one grid can hold"),
    ] {
        let out = run.dir.join(format!("huge-{spacing:e}"));
        let cfg = PostFieldsConfig {
            width: Some(R),
            spacing: Some(spacing),
            out_dir: Some(out.clone()),
            ..PostFieldsConfig::default()
        };
        let t = std::time::Instant::now();
        let err = fields_on_run(&run.dir, &cfg).unwrap_err().to_string();
        println!(
            "spacing {spacing:e} m ({:.3} s): {err}",
            t.elapsed().as_secs_f64()
        );
        assert!(matches!(
            fields_on_run(&run.dir, &cfg),
            Err(PostError::Invalid(_))
        ));
        assert!(err.contains("memory ≈") && err.contains("disk ≈"), "{err}");
        assert!(err.contains(what), "{err}");
        assert!(
            err.contains("--spacing") && err.contains("--force"),
            "{err}"
        );
        assert!(!out.exists(), "nothing is written");
    }
}

#[test]
fn the_estimate_covers_what_is_written() {
    let run = run();
    let out = run.dir.join("post-estimate");
    let cfg = PostFieldsConfig {
        width: Some(R),
        out_dir: Some(out.clone()),
        ..PostFieldsConfig::default()
    };
    let rep = fields_on_run(&run.dir, &cfg).unwrap();
    let written: u64 = rep.files.iter().map(|f| f.metadata().unwrap().len()).sum();
    let vti: u64 = rep
        .files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "vti"))
        .map(|f| f.metadata().unwrap().len())
        .sum();
    let nodes = rep.grid.len() as u64 * rep.frames.len() as u64;
    println!(
        "{} frames of {} nodes: written {written} B ({} B per node of .vti), estimated {}",
        rep.frames.len(),
        rep.grid.len(),
        vti / nodes,
        rep.estimate.describe()
    );
    assert!(written <= rep.estimate.disk);
    // the .vti files dominate large grids: their estimate is close (within 10 %)
    let per_node = dem2d_output::estimate::VTI_BYTES_PER_NODE;
    assert!(vti <= per_node * nodes && vti * 10 >= 9 * per_node * nodes);
}
