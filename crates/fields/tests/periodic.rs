//! Coarse-graining on periodic and Lees–Edwards cells (`dem2d_fields::periodic`): no dip of
//! the density at the sides, the discs' mass on the grid, equality with an explicit tiling of
//! images, and, on a sheared dense layer, the linear velocity profile across the seam and the
//! cell-averaged stress against the engine's `cell_stress` (the time series' columns).

mod common;

use common::random_discs;
use dem2d_engine::*;
use dem2d_fields::*;

const D: f64 = 0.008;

/// A square lattice gas: pitch `a`, `nx × ny` discs offset so that columns and rows lie close
/// to the sides, in the cell [0, nx a) × [0, ny a).
fn lattice_gas(a: f64, nx: usize, ny: usize) -> Snapshot {
    let mut s = Snapshot::default();
    for j in 0..ny {
        for i in 0..nx {
            s.positions
                .push(Vec2::new((i as f64 + 0.07) * a, (j as f64 + 0.93) * a));
            s.velocities.push(Vec2::ZERO);
            s.masses.push(1e-3);
            s.radii.push(0.3 * a);
        }
    }
    s
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn a_uniform_periodic_gas_has_uniform_density_across_the_sides() {
    let a = 0.01;
    let (nx, ny) = (20, 10);
    let s = lattice_gas(a, nx, ny);
    let expected = 1e-3 / (a * a); // kg/m²
    let total: f64 = s.masses.iter().sum();
    for shear in [0.0, 2.0] {
        // t = 0.37 s: offset s = γ̇ L_y t mod L_x = 0.74 m mod 0.2 m = 0.14 m, not a multiple of a.
        let snap = Snapshot {
            time: 0.37,
            ..s.clone()
        };
        let cell = PeriodicCell::new(
            Vec2::ZERO,
            Vec2::new(nx as f64 * a, ny as f64 * a),
            true,
            true,
            shear,
        )
        .unwrap();
        let grid = cell.grid(Vec2::ZERO, cell.hi, 0.25 * a);
        assert_eq!((grid.nx, grid.ny), (80, 40));
        for norm in [Normalisation::Continuous, Normalisation::Discrete] {
            let mut cfg = CgConfig::new(grid, Kernel::Lucy, 2.0 * a);
            cfg.normalisation = norm;
            cfg.periodic = Some(cell);
            let f = Coarse::from_input(&snap.input(), &cfg).unwrap();
            let worst = f
                .density
                .iter()
                .map(|&r| rel(r, expected))
                .fold(0.0, f64::max);
            let mass = rel(f.integral(&f.density), total);
            println!("γ̇ = {shear}, {norm:?}: max |ρ/ρ₀ − 1| = {worst:.2e}, mass {mass:.2e}");
            // Every node, the side rows and columns included, within 2e-5 of m/a² (the Lucy
            // kernel's lattice ripple at w = 2a); without wrapping the side nodes get about half.
            assert!(worst < 2e-5, "{worst}");
            assert!(mass < 1e-8, "{mass}");
            if norm == Normalisation::Discrete && shear == 0.0 {
                assert!(mass < 1e-13, "{mass}");
            }
        }
    }
    // The same grid without the cell: the nodes next to a side see about half the discs.
    let cell = PeriodicCell::new(Vec2::ZERO, Vec2::new(0.2, 0.1), true, true, 0.0).unwrap();
    let cfg = CgConfig::new(
        cell.grid(Vec2::ZERO, cell.hi, 0.25 * a),
        Kernel::Lucy,
        2.0 * a,
    );
    let f = Coarse::from_input(&s.input(), &cfg).unwrap();
    assert!(f.density[0] < 0.6 * expected, "{}", f.density[0] / expected);
}

/// Discs and contacts of the input tiled by hand over the images (−2..2) × (−1..1) of the cell,
/// every disc first brought into the cell: the reference for the unfolded input.
fn tiled(s: &Snapshot, cell: &PeriodicCell) -> Snapshot {
    let l = cell.size();
    let off = cell.offset_at(s.time);
    let u = cell.shear_speed();
    let mut out = Snapshot {
        time: s.time,
        ..Snapshot::default()
    };
    for iy in -1..=1 {
        for ix in -2..=2 {
            for k in 0..s.positions.len() {
                let (mut x, mut v) = (s.positions[k], s.velocities[k]);
                let ky = ((x.y - cell.lo.y) / l.y).floor();
                x.y -= ky * l.y;
                x.x -= ky * off;
                v.x -= ky * u;
                x.x -= ((x.x - cell.lo.x) / l.x).floor() * l.x;
                let (fx, fy) = (ix as f64, iy as f64);
                out.positions
                    .push(x + Vec2::new(fx * l.x + fy * off, fy * l.y));
                out.velocities.push(v + Vec2::new(fy * u, 0.0));
                out.masses.push(s.masses[k]);
                out.radii.push(s.radii[k]);
            }
        }
    }
    out
}

#[test]
fn unfolding_equals_an_explicit_tiling_of_images() {
    let l = Vec2::new(0.2, 0.1);
    // Random discs, some up to 1 mm outside the cell (as between neighbour-list builds).
    let s = Snapshot {
        time: 0.123,
        ..random_discs(300, Vec2::splat(-0.001), l + Vec2::splat(0.001), None, 11)
    };
    for shear in [0.0, 3.0] {
        let cell = PeriodicCell::new(Vec2::ZERO, l, true, true, shear).unwrap();
        let grid = cell.grid(Vec2::ZERO, l, 0.0025);
        let mut cfg = CgConfig::new(grid, Kernel::Gaussian, 0.005);
        cfg.fields.contact_stress = false;
        cfg.fields.coordination = false;
        let reference = Coarse::from_input(&tiled(&s, &cell).input(), &cfg).unwrap();
        cfg.periodic = Some(cell);
        let f = Coarse::from_input(&s.input(), &cfg).unwrap();
        let scale = reference.density.iter().copied().fold(0.0, f64::max);
        let kscale = reference.kinetic_stress.as_ref().unwrap()[0][0]
            .abs()
            .max(1e-30);
        for k in 0..grid.len() {
            assert!((f.density[k] - reference.density[k]).abs() <= 1e-12 * scale);
            assert!((f.velocity[k] - reference.velocity[k]).length() <= 1e-9);
            let (a, b) = (
                f.kinetic_stress.as_ref().unwrap()[k],
                reference.kinetic_stress.as_ref().unwrap()[k],
            );
            for c in 0..4 {
                assert!((a[c] - b[c]).abs() <= 1e-9 * kscale, "{k} {c} {a:?} {b:?}");
            }
        }
    }
}

#[test]
fn a_grid_beyond_the_cell_is_refused() {
    let cell = PeriodicCell::new(Vec2::ZERO, Vec2::new(0.2, 0.1), true, false, 0.0).unwrap();
    let mut cfg = CgConfig::new(
        Grid::covering(Vec2::splat(-0.02), Vec2::new(0.22, 0.12), 0.0025),
        Kernel::Lucy,
        0.005,
    );
    cfg.periodic = Some(cell);
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("along x") && e.contains("periodic"), "{e}");
    // Along the non-periodic y the grid may reach past the cell.
    cfg.grid = cell.grid(Vec2::splat(-0.02), Vec2::new(0.22, 0.12), 0.0025);
    cfg.validate().unwrap();
    let e = PeriodicCell::new(Vec2::ZERO, Vec2::ONE, true, false, 1.0).unwrap_err();
    assert!(e.to_string().contains("both x and y"), "{e}");
}

/// A layer of discs (d = 8 mm) on a hex lattice of spacing 1.1 d (area fraction 0.75), 24 × 16,
/// with random velocities of 0.05 m/s about the linear profile, in a Lees–Edwards cell sheared
/// at γ̇ = 10 1/s, after `steps` steps.
fn sheared_layer(steps: u64) -> World {
    let (nx, rows) = (24, 16);
    let a = 1.1 * D;
    let h = a * 3f64.sqrt() / 2.0;
    let size = Vec2::new(nx as f64 * a, rows as f64 * h);
    let shear = 10.0;
    let params = Params {
        dt: 1e-5,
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
    for _ in 0..steps {
        world.step().unwrap();
    }
    world
}

#[test]
fn lees_edwards_shear_profile_and_stress_across_the_seam() {
    let world = sheared_layer(3000);
    let b = *world.boundary().unwrap();
    let shear = b.shear_rate;
    let p = world.particles();
    let mut seam = 0;
    world.for_each_contact(|c| seam += usize::from(c.shift != Vec2::ZERO));
    let outside = (0..p.len())
        .filter(|&i| {
            let x = p.position[i];
            x.x < b.lo.x || x.x >= b.hi.x || x.y < b.lo.y || x.y >= b.hi.y
        })
        .count();
    let s = world.lees_edwards_offset();
    println!("offset {s:.5} m, {seam} seam contacts, {outside} discs outside the cell");
    assert!(seam > 5 && s > 0.01);

    let cell = PeriodicCell::of_world(&world).unwrap();
    let grid = cell.grid(b.lo, b.hi, 0.25 * D);
    let cfg = CgConfig::new(grid, Kernel::Lucy, D);
    // from_world takes the world's cell by itself.
    let f = Coarse::from_world(&world, &cfg).unwrap();
    let explicit = Coarse::from_input(
        &Snapshot::from_world(&world).input(),
        &CgConfig {
            periodic: Some(cell),
            ..cfg.clone()
        },
    )
    .unwrap();
    assert_eq!(f.density, explicit.density);

    let mass: f64 = p.mass.iter().sum();
    let mass_err = rel(f.integral(&f.density), mass);
    // σ_xy averaged over the cell (the symmetric part, as the time series) against the
    // engine's cell stress at the same instant.
    let area = b.l.x * b.l.y;
    let sigma = f.stress();
    let mean = |c: usize| sigma.iter().map(|t| t[c]).sum::<f64>() * grid.cell_area() / area;
    let fields_xy = 0.5 * (mean(1) + mean(2));
    let cs = world.cell_stress().stress.unwrap();
    // The engine's contact virial Σ f ⊗ (x_b + shift − x_a) / A: xx, xy (symmetric), yy.
    let mut virial = [0.0; 3];
    world.for_each_contact(|c| {
        if let Partner::Disc(j) = c.b {
            let bv = p.position[j] + c.shift - p.position[c.a];
            virial[0] += c.force.x * bv.x;
            virial[1] += 0.5 * (c.force.x * bv.y + c.force.y * bv.x);
            virial[2] += c.force.y * bv.y;
        }
    });
    let virial = virial.map(|v| v / area);
    let virial_xy = virial[1] * area;
    let contact = f.contact_stress.as_ref().unwrap();
    let contact_xy =
        contact.iter().map(|t| 0.5 * (t[1] + t[2])).sum::<f64>() * grid.cell_area() / area;
    println!(
        "mass {mass_err:.2e}; σ_xy fields {fields_xy:.9} (contact {contact_xy:.9}), cell {:.9} N/m, rel {:.2e}; σ_xx {:.6} vs {:.6}, σ_yy {:.6} vs {:.6}",
        cs[1],
        rel(fields_xy, cs[1]),
        mean(0),
        cs[0],
        mean(3),
        cs[2]
    );
    assert!(mass_err < 1e-7, "{mass_err}");
    // The contact part is the engine's contact virial, across the seam included.
    assert!(rel(contact_xy, virial_xy / area) < 1e-7);
    let kinetic_xy = f
        .kinetic_stress
        .as_ref()
        .unwrap()
        .iter()
        .map(|t| 0.5 * (t[1] + t[2]))
        .sum::<f64>()
        * grid.cell_area()
        / area;
    // The total differs from the time series' by the kinetic part's reference velocity only:
    // the local mean over the kernel here, the imposed profile γ̇ (y − y_mid) there.
    let kinetic_cell = cs[1] - virial_xy / area;
    assert!((fields_xy - cs[1]).abs() <= (kinetic_cell - kinetic_xy).abs() + 1e-6 * cs[1].abs());
    assert!(rel(fields_xy, cs[1]) < 5e-3);
    // Every component of the contact part equals the engine's virial.
    let cmean = |c: usize| contact.iter().map(|t| t[c]).sum::<f64>() * grid.cell_area() / area;
    for (got, want) in [(cmean(0), virial[0]), (cmean(3), virial[2])] {
        assert!(rel(got, want) < 1e-7, "{got} {want}");
    }

    // The velocity profile V_x(y), averaged along x, is linear with slope γ̇ through the seam.
    let prof = f.profile(Axis::Y);
    let ys = &prof.coordinate;
    let vx: Vec<f64> = prof.fields.velocity.iter().map(|v| v.x).collect();
    let n = ys.len() as f64;
    let (my, mv) = (ys.iter().sum::<f64>() / n, vx.iter().sum::<f64>() / n);
    let slope = ys
        .iter()
        .zip(&vx)
        .map(|(y, v)| (y - my) * (v - mv))
        .sum::<f64>()
        / ys.iter().map(|y| (y - my) * (y - my)).sum::<f64>();
    let y_mid = 0.5 * (b.lo.y + b.hi.y);
    let seam_dev = [0, ys.len() - 1]
        .iter()
        .map(|&k| (vx[k] - shear * (ys[k] - y_mid)).abs())
        .fold(0.0, f64::max)
        / (0.5 * shear * b.l.y);
    println!(
        "slope {slope:.5} 1/s (γ̇ = {shear}), seam rows off the profile by {seam_dev:.2e} of γ̇ L_y/2"
    );
    assert!(rel(slope, shear) < 0.02, "{slope}");
    assert!(seam_dev < 0.05, "{seam_dev}");
    // Temperature about the local mean, not about zero: comparable to the discs' own
    // fluctuation about the profile, far below (γ̇ L_y)²/12.
    let t_cell = world.cell_stress().granular_temperature;
    let t_mean = prof
        .fields
        .temperature
        .as_ref()
        .unwrap()
        .iter()
        .sum::<f64>()
        / n;
    println!("T fields {t_mean:.3e}, cell {t_cell:.3e} m²/s²");
    assert!(t_mean < 2.0 * t_cell && t_mean > 0.3 * t_cell);
}
