//! The contacts saved with each particle snapshot (`contacts_NNNNNN.vtp`) read back bit for bit,
//! one record per contact of `World::for_each_contact`, wall contacts included; and the masses
//! saved in the particle snapshot.

use dem2d_engine::*;
use dem2d_output::*;

/// A 0.06 m wide box holding 30 discs dropped in three rows onto the floor, squeezed between
/// the side walls.
fn packed_world() -> World {
    let m = Material {
        name: "glass".into(),
        density: 2500.0,
        k_n: 1e4,
        k_s: 1e4,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.3),
    };
    let params = Params {
        dt: 5e-5,
        gravity: Vec2::new(0.0, -9.81),
        ..Params::default()
    };
    let mut w = World::new(params, MaterialTable::new(vec![m]).unwrap()).unwrap();
    let (a, b, c, d) = (
        Vec2::new(0.0, 0.0),
        Vec2::new(0.06, 0.0),
        Vec2::new(0.06, 0.1),
        Vec2::new(0.0, 0.1),
    );
    w.add_wall(Wall::fixed("floor", a, b, 0)).unwrap();
    w.add_wall(Wall::fixed("right", b, c, 0)).unwrap();
    w.add_wall(Wall::fixed("left", d, a, 0)).unwrap();
    for row in 0..3 {
        for k in 0..10 {
            let x = 0.003 + 0.006 * k as f64 + if row % 2 == 1 { 0.0015 } else { 0.0 };
            let y = 0.0031 + 0.0058 * row as f64;
            let r = if (k + row) % 3 == 0 { 0.0032 } else { 0.0029 };
            w.add_disc(DiscInit::at_rest(Vec2::new(x, y), r, 0))
                .unwrap();
        }
    }
    w
}

fn same_bits(a: &ContactRecord, b: &ContactRecord) -> bool {
    let v = |p: Vec2| [p.x.to_bits(), p.y.to_bits()];
    a.i == b.i
        && a.j == b.j
        && a.wall == b.wall
        && v(a.a_point) == v(b.a_point)
        && v(a.b_point) == v(b.b_point)
        && v(a.force) == v(b.force)
        && a.normal_force.to_bits() == b.normal_force.to_bits()
        && a.overlap.to_bits() == b.overlap.to_bits()
}

#[test]
fn contacts_round_trip_bit_exact_with_wall_contacts() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut world = packed_world();
    let mut out = RunOutput::create(&dir, &world, "").unwrap();
    let mut expected = Vec::new();
    for steps in [1, 400, 2000] {
        let mut s = world.step_with_summary().unwrap();
        for _ in 1..steps {
            s = world.step_with_summary().unwrap();
        }
        out.record(&world, &s).unwrap();
        let mut count = 0;
        let mut walls = 0;
        world.for_each_contact(|c| {
            count += 1;
            walls += matches!(c.b, Partner::Wall(_)) as usize;
        });
        expected.push((
            s,
            contact_records(&world),
            count,
            walls,
            world.particles().clone(),
        ));
    }
    out.finish().unwrap();

    let pvd = read_pvd(&dir.join(run::names::CONTACTS_PVD)).unwrap();
    assert_eq!(pvd.len(), 3);
    let snaps = read_pvd(&dir.join(run::names::PARTICLES_PVD)).unwrap();
    for (k, (s, records, count, walls, particles)) in expected.iter().enumerate() {
        let (t, back) = read_contacts_at(&pvd[k].1).unwrap();
        assert_eq!(t.to_bits(), s.time.to_bits());
        assert_eq!(pvd[k].0, s.time);
        assert_eq!(back.len(), *count, "snapshot {k}");
        assert_eq!(records.len(), *count);
        let back_walls = back.iter().filter(|c| c.is_wall()).count();
        assert_eq!(back_walls, *walls);
        assert!(*walls > 0, "snapshot {k}: no wall contacts");
        assert!(back.iter().all(|c| c.overlap > 0.0));
        for (a, b) in records.iter().zip(&back) {
            assert!(same_bits(a, b), "{a:?} != {b:?}");
        }
        // The engine's own summary counts the same contacts.
        assert_eq!(back.len() - back_walls, s.contacts, "snapshot {k}");
        assert_eq!(back_walls, s.wall_contacts, "snapshot {k}");
        // Walls: the line ends on the wall, at distance radius − overlap from the centre.
        for c in back.iter().filter(|c| c.is_wall()) {
            let i = particles.index_of_id(c.i).unwrap();
            let d = (c.b_point - c.a_point).length();
            assert!((d - (particles.radius[i] - c.overlap)).abs() < 1e-12);
        }
        // The snapshot and its contacts together, masses included.
        let (snap, contacts) = read_snapshot_with_contacts(&snaps[k].1).unwrap();
        assert_eq!(contacts.unwrap().len(), *count);
        assert_eq!(snap.mass.len(), particles.len());
        for (a, b) in snap.mass.iter().zip(&particles.mass) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        println!(
            "snapshot {k}: t = {:.5} s, {} contacts ({} disc–disc, {} wall)",
            s.time,
            back.len(),
            back.len() - back_walls,
            back_walls
        );
    }
}

#[test]
fn new_run_removes_old_contact_files_and_names_match() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("contacts_000007.vtp"), b"old").unwrap();
    std::fs::write(dir.join("contacts_keep.vtp"), b"not ours").unwrap();
    let world = packed_world();
    let out = RunOutput::create(dir, &world, "").unwrap();
    out.finish().unwrap();
    assert!(!dir.join("contacts_000007.vtp").exists());
    assert!(dir.join("contacts_keep.vtp").exists());
    assert_eq!(read_pvd(&dir.join("contacts.pvd")).unwrap().len(), 0);
    assert_eq!(
        contacts_path_for(&dir.join("particles_000012.vtu")),
        Some(dir.join("contacts_000012.vtp"))
    );
    assert_eq!(contacts_path_for(&dir.join("frame_1.vtu")), None);
}
