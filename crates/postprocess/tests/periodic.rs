//! `dem2d fields` on a Lees–Edwards run: snapshots of a sheared layer written by `RunOutput`
//! with a `run.toml` naming the cell; the contacts across the seam are saved with the branch to
//! the image, the grid covers the cell once, and the cell-averaged contact stress equals the
//! engine's contact virial at the same instant.

use dem2d_engine::*;
use dem2d_fields::Kernel;
use dem2d_output::{read_contacts, RunOutput};
use dem2d_post::*;
use std::path::Path;

const D: f64 = 0.008;
const DT: f64 = 1e-5;

/// 24 × 16 discs on a hex lattice of spacing 1.1 d, random velocities about the linear
/// profile, sheared at γ̇ = 10 1/s.
fn sheared_layer() -> World {
    let (nx, rows) = (24, 16);
    let a = 1.1 * D;
    let h = a * 3f64.sqrt() / 2.0;
    let size = Vec2::new(nx as f64 * a, rows as f64 * h);
    let shear = 10.0;
    let params = Params {
        dt: DT,
        gravity: Vec2::ZERO,
        threads: 1,
        domain: Some(Aabb::from_corners(Vec2::ZERO, size)),
        periodic: Periodicity {
            x: true,
            y: true,
            shear_rate: shear,
        },
        ..Params::default()
    };
    let grain = Material {
        name: "grain".into(),
        density: 2650.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    };
    let mut world = World::new(params, MaterialTable::new(vec![grain]).unwrap()).unwrap();
    let mut rng = Rng::seed_from_u64(5);
    for j in 0..rows {
        for i in 0..nx {
            let p = Vec2::new(
                (0.25 + i as f64 + if j % 2 == 1 { 0.5 } else { 0.0 }) * a,
                (0.5 + j as f64) * h,
            );
            let v = Vec2::new(
                shear * (p.y - 0.5 * size.y) + 0.05 * rng.normal(),
                0.05 * rng.normal(),
            );
            world
                .add_disc(DiscInit {
                    velocity: v,
                    ..DiscInit::at_rest(p, 0.5 * D, 0)
                })
                .unwrap();
        }
    }
    world
}

/// Columns of a CSV by name.
fn csv_columns(path: &Path, names: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    // A profile CSV opens with a `#` line saying what was averaged.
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
fn fields_of_a_lees_edwards_run_wrap_across_the_seam() {
    let mut world = sheared_layer();
    let b = *world.boundary().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("shear");
    let toml = format!(
        "[time]\ndt = {DT:e}\n\n[domain]\nmin = [0.0, 0.0]\nmax = [{:?}, {:?}]\nperiodic = [\"x\", \"y\"]\nshear_rate = 10.0\n",
        b.hi.x, b.hi.y
    );
    let mut out = RunOutput::create(&dir, &world, &toml).unwrap();
    for _ in 0..2999 {
        world.step().unwrap();
    }
    let summary = world.step_with_summary().unwrap();
    out.record_snapshot(&world, &summary).unwrap();
    out.finish().unwrap();

    // The engine's contact virial at the snapshot's instant.
    let p = world.particles();
    let area = b.l.x * b.l.y;
    let mut virial = [0.0; 4];
    let mut seam = 0;
    world.for_each_contact(|c| {
        if let Partner::Disc(j) = c.b {
            let bv = p.position[j] + c.shift - p.position[c.a];
            seam += usize::from(c.shift != Vec2::ZERO);
            virial[0] += c.force.x * bv.x;
            virial[1] += c.force.x * bv.y;
            virial[2] += c.force.y * bv.x;
            virial[3] += c.force.y * bv.y;
        }
    });
    assert!(seam > 5, "{seam}");
    // Every saved contact line is a branch vector, across the seam too: no longer than the
    // two radii.
    let saved = read_contacts(&dir.join("contacts_000000.vtp")).unwrap();
    assert!(saved
        .iter()
        .all(|c| (c.b_point - c.a_point).length() <= D * (1.0 + 1e-12)));

    let cfg = PostFieldsConfig {
        width: Some(D),
        spacing: Some(0.25 * D),
        kernel: Kernel::Lucy,
        maps: false,
        ..PostFieldsConfig::default()
    };
    let report = fields_on_run(&dir, &cfg).unwrap();
    // The grid covers the cell once: nodes at lo + (k + ½) L/n.
    let g = report.grid;
    assert!((g.nx as f64 * g.spacing.x - b.l.x).abs() < 1e-12);
    assert!((g.ny as f64 * g.spacing.y - b.l.y).abs() < 1e-12);
    assert!((g.origin.y - 0.5 * g.spacing.y).abs() < 1e-15);
    let frame = &report.frames[0];
    let mass_err = (frame.mass_on_grid / frame.disc_mass - 1.0).abs();
    assert!(mass_err < 1e-7, "{mass_err}");

    let cols = csv_columns(
        &dir.join("fields/profile_y_000000.csv"),
        &["y", "vx", "cxx", "cxy", "cyx", "cyy"],
    );
    let mean = |c: &[f64]| c.iter().sum::<f64>() / c.len() as f64;
    // σᶜ = −Σ f ⊗ (x_a − x_b) / A = Σ f ⊗ b / A, [xx, xy, yx, yy], first index the force.
    let scale = virial.iter().map(|v| v.abs()).fold(0.0, f64::max) / area;
    for (k, col) in [(0, 2), (1, 3), (2, 4), (3, 5)] {
        let got = mean(&cols[col]);
        let want = virial[k] / area;
        let err = (got - want).abs() / scale;
        println!("contact stress [{k}]: fields {got:.9} engine {want:.9} N/m ({err:.1e})");
        assert!(err < 1e-6, "{k}: {got} {want}");
    }
    // The velocity profile: slope γ̇ within 2 % through the seam.
    let (ys, vx) = (&cols[0], &cols[1]);
    let (my, mv) = (mean(ys), mean(vx));
    let slope = ys
        .iter()
        .zip(vx)
        .map(|(y, v)| (y - my) * (v - mv))
        .sum::<f64>()
        / ys.iter().map(|y| (y - my) * (y - my)).sum::<f64>();
    println!("slope {slope:.4} 1/s");
    assert!((slope / 10.0 - 1.0).abs() < 0.02, "{slope}");
}
