//! A run checkpointed at step T, read back and continued to 2T is bit-identical to a run
//! straight to 2T — with contacts and friction, a source inserting, a sink removing, a wall in
//! piecewise motion and one oscillating — on the same and on a different thread count.

mod common;
use common::*;
use dem2d_checkpoint::*;
use dem2d_engine::*;

const T: u64 = 2000;

fn assert_same(a: &World, b: &World) {
    assert_eq!(a.step_count(), b.step_count());
    assert_eq!(a.state_hash(), b.state_hash());
    let (pa, pb) = (a.particles(), b.particles());
    assert_eq!(pa.id, pb.id);
    let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
        v.iter().map(|x| (x.x.to_bits(), x.y.to_bits())).collect()
    };
    assert_eq!(bits(&pa.position), bits(&pb.position));
    assert_eq!(bits(&pa.velocity), bits(&pb.velocity));
    let fbits = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
    assert_eq!(fbits(&pa.omega), fbits(&pb.omega));
    assert_eq!(fbits(&pa.theta), fbits(&pb.theta));
    assert_eq!(bits(&a.walls().p), bits(&b.walls().p));
    assert_eq!(bits(&a.walls().force), bits(&b.walls().force));
    // The complete state, field by field, through the encoding (but the thread count).
    let (mut sa, mut sb) = (a.to_state(), b.to_state());
    sa.params.threads = 0;
    sb.params.threads = 0;
    let (ea, eb) = (encode_state(&sa), encode_state(&sb));
    if let Some(k) = ea.iter().zip(&eb).position(|(x, y)| x != y) {
        panic!(
            "encoded states differ from byte {k} (lengths {}, {})",
            ea.len(),
            eb.len()
        );
    }
    assert_eq!(ea.len(), eb.len());
}

#[test]
fn resumed_run_is_bit_identical() {
    let mut straight = world(200, 1);
    for _ in 0..2 * T {
        straight.step().unwrap();
    }

    let dir = temp_dir();
    let mut first = world(200, 1);
    for _ in 0..T {
        first.step().unwrap();
    }
    assert!(
        has_friction_history(&first),
        "friction history must cross T"
    );
    let path = write_checkpoint(dir.path(), &first, 2).unwrap();
    assert_eq!(
        path.file_name().unwrap().to_str().unwrap(),
        "checkpoint_000000002000.bin"
    );
    assert_eq!(latest_checkpoint(dir.path()).unwrap(), Some(path.clone()));
    let inserted_at_t: u64 = first.sources().map(|(_, s)| s.inserted).sum();
    drop(first);

    for threads in [1, 2] {
        let mut resumed = load_world(&path, threads).unwrap();
        assert_eq!(resumed.step_count(), T);
        assert_eq!(resumed.params().threads, threads);
        for _ in 0..T {
            resumed.step().unwrap();
        }
        assert_same(&straight, &resumed);
    }

    // The test is only meaningful if everything was active across the checkpoint.
    let inserted: u64 = straight.sources().map(|(_, s)| s.inserted).sum();
    assert!(
        inserted_at_t > 20 && inserted > inserted_at_t,
        "the source must insert before and after T: {inserted_at_t}, {inserted}"
    );
    let s = straight.step_with_summary().unwrap();
    assert!(s.contacts > 50, "contacts must be active: {}", s.contacts);
    assert!(s.wall_contacts > 5, "wall contacts: {}", s.wall_contacts);
    let paddle = &straight.walls().walls[3];
    assert!(matches!(paddle.motion, WallMotion::Piecewise(_)));
    assert_ne!(
        straight.walls().p[3],
        paddle.p,
        "the paddle must have moved"
    );
}

#[test]
fn checkpoint_of_a_fresh_world_and_of_one_just_after_insertion() {
    // Step 0 (nothing built yet) and a state where the source has just added discs that have
    // no rows in the contact lists yet (needs_rebuild).
    let mut w = world(30, 1);
    let dir = temp_dir();
    let p0 = write_checkpoint(dir.path(), &w, 5).unwrap();
    let mut r0 = load_world(&p0, 1).unwrap();
    w.step().unwrap();
    r0.step().unwrap();
    assert_same(&w, &r0);
    assert!(w.to_state().needs_rebuild, "the source just inserted discs");
    let p1 = write_checkpoint(dir.path(), &w, 5).unwrap();
    let mut r1 = load_world(&p1, 1).unwrap();
    for _ in 0..500 {
        w.step().unwrap();
        r1.step().unwrap();
    }
    assert_same(&w, &r1);
}

/// Encoding, decoding and encoding again gives the same bytes, for every variant of every enum
/// of the state (the first run only has some of them).
#[test]
fn every_variant_round_trips() {
    let mut w = world(100, 1);
    for _ in 0..3000 {
        w.step().unwrap();
    }
    let base = w.to_state();
    let check = |s: &WorldState| {
        let bytes = encode_state(s);
        let back = decode_state(&bytes, &fake_path()).unwrap();
        assert!(encode_state(&back) == bytes);
        back
    };
    check(&base);

    let mut s = base.clone();
    s.params.normal_force = NormalForceMode::Incremental;
    s.params.mass_model = MassModel::Sphere;
    s.params.broad_phase = BroadPhase::LinkedList;
    s.params.domain = None;
    s.params.no_tension = false;
    s.params.threads = 7;
    s.walls[0].motion = WallMotion::Constant(Vec2::new(-0.0, 1e-300));
    s.walls[1].motion = WallMotion::Piecewise(vec![]);
    s.sources[0].size = SizeDistribution::Fixed(0.004);
    s.sources[0].max_count = None;
    s.materials[0].name = "verre — ünïcode".into();
    s.max_disp2 = f64::NAN;
    let back = check(&s);
    assert_eq!(back.params, s.params);
    assert_eq!(back.walls, s.walls);
    assert_eq!(back.sources, s.sources);
    assert_eq!(back.materials, s.materials);
    assert_eq!(back.max_disp2.to_bits(), f64::NAN.to_bits());

    s.params.mass_model = MassModel::SphereMassDiscInertia;
    s.params.broad_phase = BroadPhase::VerletCells { skin: Some(0.001) };
    s.sources[0].size = SizeDistribution::Normal {
        mean: 0.004,
        std_dev: 0.001,
        min: 0.002,
        max: 0.006,
    };
    let back = check(&s);
    assert_eq!(back.params, s.params);
    assert_eq!(back.sources, s.sources);

    s.sources[0].size = SizeDistribution::Choice(vec![(0.003, 1.0), (0.005, 2.5)]);
    let back = check(&s);
    assert_eq!(back.sources, s.sources);
    assert_eq!(back.source_state, s.source_state);
    assert_eq!(back.sinks, s.sinks);
    assert_eq!(back.step, s.step);
    assert_eq!(back.builds, s.builds);
    assert_eq!(back.next_id, s.next_id);
    assert_eq!(back.pairs.first, s.pairs.first);
    assert_eq!(back.pairs.j, s.pairs.j);
    assert_eq!(back.pairs.state, s.pairs.state);
    assert_eq!(back.wall_contacts.state, s.wall_contacts.state);
    assert_eq!(back.wall_contacts.disc, s.wall_contacts.disc);
    assert_eq!(back.wall_contacts.wall, s.wall_contacts.wall);
    assert_eq!(back.wall_contacts.side, s.wall_contacts.side);
    assert!(!s.wall_contacts.side.is_empty());
    assert_eq!(back.particles.material, s.particles.material);
}

/// A dense sheared layer in a Lees–Edwards cell: 12 × 12 discs of 5 mm on a square lattice of
/// 10.1 mm, jittered along x, frictional, on the shear profile with random velocities.
fn sheared(threads: usize) -> World {
    let params = Params {
        dt: 2e-6,
        gravity: Vec2::ZERO,
        threads,
        domain: Some(Aabb::from_corners(Vec2::ZERO, Vec2::splat(0.1212))),
        periodic: Periodicity {
            x: true,
            y: true,
            shear_rate: 50.0,
        },
        ..Params::default()
    };
    let mat = Material {
        name: "grain".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.5,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    };
    let mut w = World::new(params, MaterialTable::new(vec![mat]).unwrap()).unwrap();
    let mut rng = Rng::seed_from_u64(9);
    for i in 0..12 {
        for j in 0..12 {
            let y = 0.00505 + 0.0101 * j as f64;
            let x = 0.00505 + 0.0101 * i as f64 + rng.range(-5e-5, 5e-5);
            let v = Vec2::new(
                50.0 * (y - 0.0606) + rng.range(-0.3, 0.3),
                rng.range(-0.3, 0.3),
            );
            w.add_disc(DiscInit {
                position: Vec2::new(x, y),
                velocity: v,
                omega: 0.0,
                radius: 0.005,
                material: 0,
            })
            .unwrap();
        }
    }
    w
}

#[test]
fn a_sheared_lees_edwards_run_resumes_bit_identically() {
    let mut straight = sheared(1);
    for _ in 0..2 * T {
        straight.step().unwrap();
    }
    // The offset has moved on and contacts across the sheared seam carry history.
    assert!(straight.lees_edwards_offset() > 0.0);
    let dir = temp_dir();
    let mut first = sheared(1);
    for _ in 0..T {
        first.step().unwrap();
    }
    assert!(
        first.images().state.iter().any(|s| s.f_s != 0.0),
        "friction history across a seam must cross T"
    );
    let path = write_checkpoint(dir.path(), &first, 2).unwrap();
    for threads in [1, 2] {
        let mut resumed = load_world(&path, threads).unwrap();
        assert_eq!(resumed.images(), first.images());
        for _ in 0..T {
            resumed.step().unwrap();
        }
        assert_same(&straight, &resumed);
    }
}
