//! A world that exercises every part of the state a checkpoint must carry: friction and
//! contacts, fixed walls, a wall with piecewise motion and one oscillating, a source inserting
//! discs of random radii, a sink removing some.
//!
//! Every test file uses a subset, hence the `dead_code` allowance.
#![allow(dead_code)]

use dem2d_engine::*;
use std::path::PathBuf;

/// A world of `discs` discs on a lattice in a box, plus the moving walls, source and sink.
pub fn world(discs: usize, threads: usize) -> World {
    let m = Material {
        name: "glass".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1.5e5,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    };
    let steel = Material {
        name: "steel".into(),
        density: 7800.0,
        k_n: 2e5,
        k_s: 2e5,
        friction: 0.3,
        cohesion: 0.01,
        damping: Damping::Beta(2e-5),
    };
    let params = Params {
        dt: 2e-5,
        threads,
        seed: 42,
        global_damping: 0.05,
        domain: Some(Aabb::from_corners(
            Vec2::new(-0.1, -0.1),
            Vec2::new(0.4, 0.6),
        )),
        ..Params::default()
    };
    let mut w = World::new(params, MaterialTable::new(vec![m, steel]).unwrap()).unwrap();
    let (a, b, c, d) = (
        Vec2::new(0.0, 0.0),
        Vec2::new(0.3, 0.0),
        Vec2::new(0.3, 0.5),
        Vec2::new(0.0, 0.5),
    );
    for (n, p, q) in [("floor", a, b), ("right", b, c), ("left", d, a)] {
        w.add_wall(Wall::fixed(n, p, q, 1)).unwrap();
    }
    // A paddle sweeping right then left through the falling discs.
    w.add_wall(Wall {
        name: "paddle".into(),
        p: Vec2::new(0.05, 0.22),
        q: Vec2::new(0.12, 0.2),
        material: 1,
        motion: WallMotion::Piecewise(vec![
            (0.005, Vec2::new(0.4, 0.0)),
            (0.03, Vec2::new(-0.4, 0.0)),
            (0.055, Vec2::new(0.0, 0.1)),
        ]),
        shape: dem2d_engine::WallShape::Segment,
    })
    .unwrap();
    w.add_wall(Wall {
        name: "shaker".into(),
        p: Vec2::new(0.2, 0.15),
        q: Vec2::new(0.27, 0.15),
        material: 1,
        motion: WallMotion::Periodic {
            amplitude: Vec2::new(0.0, 0.004),
            frequency: 40.0,
            phase: 0.3,
        },
        shape: dem2d_engine::WallShape::Segment,
    })
    .unwrap();
    for k in 0..discs {
        let p = Vec2::new(0.01 + 0.01 * (k % 25) as f64, 0.01 + 0.01 * (k / 25) as f64);
        // Scrambled velocities, so that discs collide obliquely and friction builds history.
        let v = Vec2::new(
            0.01 * ((k * 37 % 11) as f64 - 5.0),
            0.01 * ((k * 53 % 7) as f64 - 3.0),
        );
        w.add_disc(DiscInit {
            position: p,
            velocity: v,
            omega: 0.0,
            radius: 0.005,
            material: 0,
        })
        .unwrap();
    }
    w.add_source(Source {
        name: "inlet".into(),
        region: Aabb::from_corners(Vec2::new(0.02, 0.3), Vec2::new(0.28, 0.45)),
        rate: 2000.0,
        initial: 5,
        start: 0.0,
        end: f64::INFINITY,
        max_count: Some(300),
        velocity: Vec2::new(0.5, -0.5),
        omega: 1.0,
        size: SizeDistribution::Uniform {
            min: 0.003,
            max: 0.006,
        },
        material: 0,
        attempts: 20,
        seed: 7,
    })
    .unwrap();
    w.add_sink(Sink {
        name: "corner".into(),
        region: Aabb::from_corners(Vec2::new(0.26, 0.0), Vec2::new(0.3, 0.03)),
        removed: 0,
        mass_removed: 0.0,
    });
    w
}

/// Whether some disc–disc contact carries a tangential spring force.
pub fn has_friction_history(w: &World) -> bool {
    w.pairs().state.iter().any(|s| s.f_s != 0.0)
}

/// A fresh empty directory under the system's temporary directory, removed when dropped.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("dem2d-checkpoint-test")
        .tempdir()
        .unwrap()
}

/// A small valid checkpoint file's bytes: 100 discs after 3000 steps (contacts, a source, walls).
pub fn small_checkpoint() -> Vec<u8> {
    let mut w = world(100, 1);
    for _ in 0..3000 {
        w.step().unwrap();
    }
    assert!(has_friction_history(&w));
    assert!(w.wall_contacts().state.iter().any(|s| s.f_s != 0.0));
    dem2d_checkpoint::encode_state(&w.to_state())
}

/// A path used only to name a file in messages.
pub fn fake_path() -> PathBuf {
    PathBuf::from("/nowhere/checkpoint_000000003000.bin")
}
