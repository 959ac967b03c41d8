//! Writes a small run with the engine and reads every file back.

use dem2d_engine::*;
use dem2d_output::*;
use std::path::Path;

fn material() -> Material {
    Material {
        name: "glass".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    }
}

/// A 0.1 m box with 12 discs falling and moving sideways.
fn small_world(moving_lid: bool) -> World {
    let params = Params {
        dt: 1e-5,
        ..Params::default()
    };
    let mut w = World::new(params, MaterialTable::new(vec![material()]).unwrap()).unwrap();
    let (a, b, c, d) = (
        Vec2::new(0.0, 0.0),
        Vec2::new(0.1, 0.0),
        Vec2::new(0.1, 0.1),
        Vec2::new(0.0, 0.1),
    );
    w.add_wall(Wall::fixed("floor", a, b, 0)).unwrap();
    w.add_wall(Wall::fixed("right wall", b, c, 0)).unwrap();
    let mut lid = Wall::fixed("lid", c, d, 0);
    if moving_lid {
        lid.motion = WallMotion::Constant(Vec2::new(0.0, -0.1));
    }
    w.add_wall(lid).unwrap();
    w.add_wall(Wall::fixed("left", d, a, 0)).unwrap();
    for k in 0..12 {
        let x = 0.01 + 0.0075 * k as f64;
        let y = if k % 2 == 0 { 0.004 } else { 0.02 };
        w.add_disc(DiscInit {
            position: Vec2::new(x, y),
            velocity: Vec2::new(0.1 * k as f64, -0.05),
            omega: 0.5 * k as f64,
            radius: 0.004,
            material: 0,
        })
        .unwrap();
    }
    w
}

fn decode_png(path: &Path) -> (u32, u32) {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut r = png::Decoder::new(f).read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    (info.width, info.height)
}

#[test]
fn snapshots_csv_pvd_and_plots_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut world = small_world(false);
    let mut out = RunOutput::create(&dir, &world, "seed = 1\n").unwrap();
    let mut expected = Vec::new();
    for steps in [2, 200, 200] {
        // the first record is two steps in: the discs on the floor are pressing on it
        let mut s = world.step_with_summary().unwrap();
        for _ in 1..steps {
            s = world.step_with_summary().unwrap();
        }
        out.record(&world, &s).unwrap();
        let p = world.particles().clone();
        let cf = run::contact_force_sums(&world);
        expected.push((s, p, cf));
    }
    assert_eq!(out.snapshot_count(), 3);
    out.finish().unwrap();

    // run.toml
    let toml = std::fs::read_to_string(dir.join("run.toml")).unwrap();
    assert!(toml.starts_with(&format!("# dem2d {}", env!("CARGO_PKG_VERSION"))));
    assert!(toml.ends_with("seed = 1\n"));

    // pvd
    let pvd = read_pvd(&dir.join("particles.pvd")).unwrap();
    assert_eq!(pvd.len(), 3);
    for (k, (t, file)) in pvd.iter().enumerate() {
        assert_eq!(t.to_bits(), expected[k].0.time.to_bits());
        assert_eq!(file, &dir.join(format!("particles_{k:06}.vtu")));
        assert!(file.exists());
    }

    // snapshots, bit-exact
    let mut any_force = false;
    for (k, (_, file)) in pvd.iter().enumerate() {
        let snap = read_snapshot(file).unwrap();
        let (s, p, cf) = &expected[k];
        assert_eq!(snap.len(), 12);
        assert_eq!(snap.time.to_bits(), s.time.to_bits());
        assert_eq!(snap.id, p.id);
        assert_eq!(snap.material, p.material);
        #[allow(clippy::needless_range_loop)]
        for i in 0..12 {
            assert_eq!(snap.position[i].x.to_bits(), p.position[i].x.to_bits());
            assert_eq!(snap.position[i].y.to_bits(), p.position[i].y.to_bits());
            assert_eq!(snap.velocity[i].x.to_bits(), p.velocity[i].x.to_bits());
            assert_eq!(snap.velocity[i].y.to_bits(), p.velocity[i].y.to_bits());
            assert_eq!(snap.radius[i].to_bits(), p.radius[i].to_bits());
            assert_eq!(snap.omega[i].to_bits(), p.omega[i].to_bits());
            assert_eq!(snap.contact_force[i].to_bits(), cf[i].to_bits());
        }
        any_force |= snap.contact_force.iter().any(|&f| f > 0.0);
    }
    assert!(any_force, "the discs on the floor touch it");

    // CSV
    let (header, rows) = read_timeseries(&dir.join("timeseries.csv")).unwrap();
    for col in [
        "time",
        "step",
        "particles",
        "contacts",
        "wall_contacts",
        "kinetic_energy",
        "rotational_energy",
        "elastic_energy",
        "potential_energy",
        "total_energy",
        "max_overlap_ratio",
        "force_x_floor",
        "force_y_floor",
        "force_x_right_wall",
        "force_y_right_wall",
        "force_x_lid",
        "force_y_left",
    ] {
        assert!(
            header.iter().any(|h| h == col),
            "column {col} in {header:?}"
        );
    }
    assert_eq!(header.len(), 15 + 8);
    assert_eq!(rows.len(), 3);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    for (row, (s, _, _)) in rows.iter().zip(&expected) {
        assert_eq!(row[col("time")].to_bits(), s.time.to_bits());
        assert_eq!(row[col("particles")], 12.0);
        assert_eq!(
            row[col("kinetic_energy")].to_bits(),
            s.kinetic_energy.to_bits()
        );
        assert_eq!(
            row[col("total_energy")].to_bits(),
            s.total_energy().to_bits()
        );
        assert_eq!(
            row[col("granular_temperature")].to_bits(),
            s.granular_temperature.to_bits()
        );
        let stress = s.stress.unwrap_or([f64::NAN; 3]);
        for (k, c) in ["stress_xx", "stress_xy", "stress_yy"].iter().enumerate() {
            assert_eq!(row[col(c)].to_bits(), stress[k].to_bits(), "{c}");
        }
    }
    assert!(
        rows[0][col("force_y_floor")] < 0.0,
        "discs push the floor down"
    );

    // walls
    let walls = read_walls(&dir.join("walls.vtp")).unwrap();
    assert_eq!(walls.len(), 4);
    assert_eq!(walls[1].name, "right wall");
    assert_eq!(walls[1].p, Vec2::new(0.1, 0.0));
    assert_eq!(walls[1].q, Vec2::new(0.1, 0.1));
    assert!(!dir.join("walls.pvd").exists());

    // plots
    for png in ["energy.png", "particles.png"] {
        let (w, h) = decode_png(&dir.join(png));
        assert_eq!((w, h), plots::PLOT_SIZE);
    }

    // no temporary files left
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "{name}");
    }
}

#[test]
fn moving_walls_get_their_own_snapshots() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut world = small_world(true);
    let mut out = RunOutput::create(dir, &world, "").unwrap();
    for _ in 0..2 {
        for _ in 0..100 {
            world.step().unwrap();
        }
        let s = world.step_with_summary().unwrap();
        out.record(&world, &s).unwrap();
    }
    let wpvd = read_pvd(&dir.join("walls.pvd")).unwrap();
    assert_eq!(wpvd.len(), 2);
    let (t, walls) = read_walls_at(&wpvd[1].1).unwrap();
    assert!(t > 0.0);
    assert!(walls[2].p.y < 0.1, "the lid moved down");
    assert_eq!(walls[2].p.y, world.walls().p[2].y);
    // a second run in the same directory replaces the old snapshots
    let world = small_world(false);
    let out = RunOutput::create(dir, &world, "").unwrap();
    assert!(!dir.join("particles_000001.vtu").exists());
    assert!(read_pvd(&dir.join("particles.pvd")).unwrap().is_empty());
    out.finish().unwrap();
    assert!(dir.join("energy.png").exists());
}

#[test]
fn empty_world_writes_valid_files() {
    let tmp = tempfile::tempdir().unwrap();
    let mut world = World::new(
        Params::default(),
        MaterialTable::new(vec![material()]).unwrap(),
    )
    .unwrap();
    let mut out = RunOutput::create(tmp.path(), &world, "").unwrap();
    let s = world.step_with_summary().unwrap();
    out.record(&world, &s).unwrap();
    out.finish().unwrap();
    let snap = read_snapshot(&tmp.path().join("particles_000000.vtu")).unwrap();
    assert!(snap.is_empty());
    assert!(read_walls(&tmp.path().join("walls.vtp"))
        .unwrap()
        .is_empty());
}

/// Records `n` steps (a row and a snapshot each) into `out`.
fn record_steps(w: &mut World, out: &mut RunOutput, n: usize) {
    for _ in 0..n {
        let s = w.step_with_summary().unwrap();
        out.record(w, &s).unwrap();
    }
}

#[test]
fn resume_cuts_back_and_continues_the_numbering() {
    // With a moving wall: walls_NNNNNN.vtp and walls.pvd are cut back too.
    let dir = tempfile::tempdir().unwrap();
    let straight = dir.path().join("straight");
    let mut w = small_world(true);
    let mut out = RunOutput::create(&straight, &w, "").unwrap();
    record_steps(&mut w, &mut out, 6);
    out.finish().unwrap();

    // Written to 6, resumed with the state after step 3 (times 0, 1, 2 Δt kept).
    let cut = dir.path().join("cut");
    let mut w = small_world(true);
    let mut out = RunOutput::create(&cut, &w, "").unwrap();
    record_steps(&mut w, &mut out, 3);
    let state = w.to_state();
    record_steps(&mut w, &mut out, 3);
    drop(out);
    std::fs::write(cut.join(".particles_000006.vtu.tmp"), b"partial").unwrap();
    let mut w = World::from_state(state).unwrap();
    let mut out = RunOutput::resume(&cut, &w, 2.0 * w.params().dt).unwrap();
    assert_eq!(out.snapshot_count(), 3);
    assert_eq!(out.last_time(), Some(2.0 * w.params().dt));
    assert!(!cut.join("particles_000003.vtu").exists());
    assert!(!cut.join("walls_000005.vtp").exists());
    assert!(!cut.join(".particles_000006.vtu.tmp").exists());
    record_steps(&mut w, &mut out, 3);
    out.finish().unwrap();
    for f in [
        "timeseries.csv",
        "particles.pvd",
        "contacts.pvd",
        "walls.pvd",
        "particles_000005.vtu",
        "contacts_000004.vtp",
        "walls_000003.vtp",
    ] {
        assert_eq!(
            std::fs::read(straight.join(f)).unwrap(),
            std::fs::read(cut.join(f)).unwrap(),
            "{f}"
        );
    }
    // Not a run folder.
    let e = RunOutput::resume(dir.path(), &w, 0.0).unwrap_err();
    assert!(e.to_string().contains("not a dem2d run directory"), "{e}");
}

#[test]
fn arcs_are_written_as_polylines_with_their_torque_in_the_time_series() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let params = Params {
        dt: 1e-5,
        ..Params::default()
    };
    let mut world = World::new(params, MaterialTable::new(vec![material()]).unwrap()).unwrap();
    let c = Vec2::new(0.05, 0.05);
    let drum = Arc {
        centre: c,
        radius: 0.05,
        start: 0.0,
        span: std::f64::consts::TAU,
        side: ArcSide::Inside,
    };
    let turning = WallMotion::Rotation {
        centre: c,
        omega: 2.0,
        translation: Box::new(WallMotion::Fixed),
    };
    world.add_wall(Wall::arc("drum", drum, 0, turning)).unwrap();
    let bowl = Arc {
        centre: Vec2::new(0.2, 0.1),
        radius: 0.04,
        start: std::f64::consts::PI,
        span: std::f64::consts::PI,
        side: ArcSide::Inside,
    };
    world
        .add_wall(Wall::arc("bowl", bowl, 0, WallMotion::Fixed))
        .unwrap();
    world
        .add_wall(Wall::fixed(
            "floor",
            Vec2::new(0.15, 0.0),
            Vec2::new(0.25, 0.0),
            0,
        ))
        .unwrap();
    world
        .add_disc(DiscInit::at_rest(Vec2::new(0.05, 0.01), 0.005, 0))
        .unwrap();
    let mut out = RunOutput::create(dir, &world, "").unwrap();
    let s = world.step_with_summary().unwrap();
    out.record(&world, &s).unwrap();
    out.finish().unwrap();
    let walls = read_walls(&dir.join("walls.vtp")).unwrap();
    assert_eq!(walls.len(), 3);
    // The drum: a closed polyline of 96 chords on its circle; the half bowl 48; the floor 1.
    assert_eq!(walls[0].points.len(), 97);
    assert_eq!(walls[1].points.len(), 49);
    assert_eq!(walls[2].points.len(), 2);
    for p in &walls[0].points {
        assert!(((*p - c).length() - 0.05).abs() < 1e-15);
    }
    assert!((walls[1].points[24] - Vec2::new(0.2, 0.06)).length() < 1e-15);
    assert_eq!(walls[2].p, Vec2::new(0.15, 0.0));
    let (header, rows) = read_timeseries(&dir.join("timeseries.csv")).unwrap();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert!(header.contains(&"torque_drum".to_string()));
    assert!(header.contains(&"torque_bowl".to_string()));
    assert!(!header.contains(&"torque_floor".to_string()));
    assert_eq!(rows[0][col("torque_drum")], world.walls().torque[0]);
    assert_eq!(rows[0][col("force_y_drum")], world.walls().force[0].y);
}
