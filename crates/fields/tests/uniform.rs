//! Uniform motion: every disc moving at the same u gives the velocity field u and no kinetic
//! stress, through the world path and for both fluctuation definitions and kernels.

mod common;

use common::*;
use dem2d_engine::{Damping, DiscInit, Material, MaterialTable, Params, World};
use dem2d_fields::*;

fn world_in_uniform_motion(u: Vec2) -> World {
    let m = Material {
        name: "m".into(),
        density: RHO_S,
        k_n: 1e4,
        k_s: 1e4,
        friction: 0.4,
        cohesion: 0.0,
        damping: Damping::Ratio(0.2),
    };
    let params = Params {
        dt: 1e-5,
        gravity: Vec2::ZERO,
        // Random centres overlap a lot; only the velocities matter here.
        max_overlap_ratio: 100.0,
        ..Params::default()
    };
    let mut world = World::new(params, MaterialTable::new(vec![m]).unwrap()).unwrap();
    let s = random_discs(200, Vec2::new(0.0, 0.0), Vec2::new(0.15, 0.1), None, 5);
    for (&x, &r) in s.positions.iter().zip(&s.radii) {
        world.add_disc(DiscInit::at_rest(x, r, 0)).unwrap();
    }
    world.step().unwrap();
    assert!(count_contacts(&contacts_of_world(&world)).0 > 50);
    for v in world.particles_mut().velocity.iter_mut() {
        *v = u;
    }
    world
}

#[test]
fn uniform_motion_gives_velocity_u_and_no_kinetic_stress() {
    let u = Vec2::new(0.73, -1.9);
    let world = world_in_uniform_motion(u);
    let grid = Grid::covering(Vec2::new(-0.03, -0.03), Vec2::new(0.18, 0.13), 0.002);
    for kernel in [Kernel::Gaussian, Kernel::Lucy] {
        for fluct in [Fluctuation::FieldPoint, Fluctuation::AtParticle] {
            let mut cfg = CgConfig::new(grid, kernel, 0.006);
            cfg.fluctuation = fluct;
            let f = Coarse::from_world(&world, &cfg).unwrap();
            let mut dv: f64 = 0.0;
            let mut nodes = 0;
            for k in 0..grid.len() {
                if f.density[k] > 0.0 {
                    dv = dv.max((f.velocity[k] - u).length());
                    nodes += 1;
                }
            }
            let sk = f.kinetic_stress.as_ref().unwrap();
            let smax = sk.iter().flatten().fold(0.0f64, |a, &b| a.max(b.abs()));
            let tmax = f
                .temperature
                .as_ref()
                .unwrap()
                .iter()
                .fold(0.0f64, |a, &b| a.max(b.abs()));
            let scale = f.density.iter().fold(0.0f64, |a, &b| a.max(b)) * u.length_squared();
            println!(
                "{kernel:?} {fluct:?}: {nodes} nodes with ρ > 0, max |V − u| = {dv:.2e} m/s, max |σᵏ| = {smax:.2e} N/m (ρu² = {scale:.2e} N/m), max T = {tmax:.2e} m²/s²"
            );
            assert!(nodes > grid.len() / 2);
            assert!(dv < 1e-12);
            assert!(smax < 1e-12);
            assert!(tmax < 1e-12);
        }
    }
}

#[test]
fn time_average_measures_fluctuations_from_the_mean_velocity() {
    // Two samples, all discs at u1 then at u2: V̄ = (u1 + u2)/2 and
    // σ̄ᵏ = −ρ (u1 − u2) ⊗ (u1 − u2) / 4 (each sample deviates by ±(u1 − u2)/2).
    let (u1, u2) = (Vec2::new(1.0, 0.5), Vec2::new(-0.2, 0.9));
    let grid = Grid::covering(Vec2::new(-0.03, -0.03), Vec2::new(0.13, 0.13), 0.004);
    let cfg = CgConfig::new(grid, Kernel::Lucy, 0.006);
    let mut avg = TimeAverage::new();
    for (t, u) in [(0.0, u1), (0.1, u2)] {
        let mut s = random_discs(100, Vec2::ZERO, Vec2::splat(0.1), Some(u), 9);
        s.time = t;
        avg.add(&Coarse::from_input(&s.input(), &cfg).unwrap())
            .unwrap();
    }
    let f = avg.mean().unwrap();
    assert_eq!(f.samples, 2);
    assert!((f.time - 0.05).abs() < 1e-15);
    let d = u1 - u2;
    let sk = f.kinetic_stress.as_ref().unwrap();
    let mut worst: f64 = 0.0;
    for (k, sk) in sk.iter().enumerate() {
        let r = f.density[k];
        if r <= 0.0 {
            continue;
        }
        assert!((f.velocity[k] - (u1 + u2) * 0.5).length() < 1e-12);
        let expect = [
            -r * d.x * d.x / 4.0,
            -r * d.x * d.y / 4.0,
            -r * d.y * d.x / 4.0,
            -r * d.y * d.y / 4.0,
        ];
        for c in 0..4 {
            worst = worst.max((sk[c] - expect[c]).abs());
        }
    }
    println!("max |σ̄ᵏ − (−ρ Δu⊗Δu/4)| = {worst:.2e} N/m");
    assert!(worst < 1e-12);
}
