//! A world restored from `to_state` continues bit-identically (the basis of checkpoints).
use dem2d_engine::*;

fn world(threads: usize) -> World {
    let m = Material {
        name: "m".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1.5e5,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    };
    let params = Params {
        dt: 2e-5,
        threads,
        seed: 42,
        ..Params::default()
    };
    let mut w = World::new(params, MaterialTable::new(vec![m]).unwrap()).unwrap();
    let (a, b, c, d) = (
        Vec2::new(0.0, 0.0),
        Vec2::new(0.3, 0.0),
        Vec2::new(0.3, 0.5),
        Vec2::new(0.0, 0.5),
    );
    for (n, p, q) in [("floor", a, b), ("right", b, c), ("left", d, a)] {
        w.add_wall(Wall::fixed(n, p, q, 0)).unwrap();
    }
    for k in 0..200 {
        let p = Vec2::new(
            0.01 + 0.0101 * (k % 25) as f64,
            0.01 + 0.0101 * (k / 25) as f64,
        );
        w.add_disc(DiscInit::at_rest(p, 0.005, 0)).unwrap();
    }
    w.add_source(Source {
        name: "inlet".into(),
        region: Aabb::from_corners(Vec2::new(0.02, 0.3), Vec2::new(0.28, 0.45)),
        rate: 2000.0,
        initial: 5,
        start: 0.0,
        end: f64::INFINITY,
        max_count: Some(300),
        velocity: Vec2::new(0.5, 0.0),
        omega: 0.0,
        size: SizeDistribution::Uniform {
            min: 0.003,
            max: 0.006,
        },
        material: 0,
        attempts: 20,
        seed: 7,
    })
    .unwrap();
    w
}

#[test]
fn resumed_run_is_bit_identical() {
    let mut straight = world(1);
    for _ in 0..4000 {
        straight.step().unwrap();
    }
    let mut first = world(1);
    for _ in 0..2000 {
        first.step().unwrap();
    }
    let mut resumed = World::from_state(first.to_state()).unwrap();
    drop(first);
    for _ in 0..2000 {
        resumed.step().unwrap();
    }
    let inserted: u64 = resumed.sources().map(|(_, s)| s.inserted).sum();
    assert!(
        inserted > 100,
        "the source must be active: {inserted} inserted"
    );
    let contacts = resumed.step_with_summary().unwrap().contacts;
    assert!(contacts > 50, "contacts must be active: {contacts}");
    straight.step().unwrap();
    assert_eq!(straight.state_hash(), resumed.state_hash());
    assert_eq!(straight.particles().position, resumed.particles().position);
}

#[test]
fn inconsistent_state_is_refused() {
    let mut w = world(1);
    w.step().unwrap();
    let mut s = w.to_state();
    s.pairs.j.push(u32::MAX);
    assert!(World::from_state(s).is_err());
}
