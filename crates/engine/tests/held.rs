//! Fixed and driven discs: bodies of infinite mass that never move under their forces (fixed) or
//! follow a wall's motion exactly (driven); contacts among them are never computed.

mod common;

use common::*;
use dem2d_engine::*;

/// A floor of `n` touching fixed discs of radius R along x from x = R, centres at y = R.
fn fixed_floor(world: &mut World, n: usize) {
    for k in 0..n {
        let x = Vec2::new(R + 2.0 * R * k as f64, R);
        world.add_fixed_disc(DiscInit::at_rest(x, R, 0)).unwrap();
    }
}

fn gravity_params(dt: f64, gravity: Vec2) -> Params {
    Params {
        gravity,
        broad_phase: BroadPhase::VerletCells { skin: None },
        ..free_params(dt)
    }
}

#[test]
fn fixed_discs_do_not_move_under_load_and_do_not_touch_each_other() {
    let dt = 2e-5;
    let mut world = World::new(
        gravity_params(dt, Vec2::new(0.0, -9.81)),
        table(0.3, 0.5, 0.0),
    )
    .unwrap();
    fixed_floor(&mut world, 12);
    // A heap of free discs dropped on the floor, two layers of five.
    for layer in 0..2 {
        for k in 0..5 {
            let x = Vec2::new(
                4.0 * R + 4.0 * R * k as f64 + 2.0 * R * layer as f64,
                3.2 * R + 2.5 * R * layer as f64,
            );
            world.add_disc(DiscInit::at_rest(x, R, 0)).unwrap();
        }
    }
    let before: Vec<[u64; 2]> = (0..12)
        .map(|i| {
            let x = world.particles().position[i];
            [x.x.to_bits(), x.y.to_bits()]
        })
        .collect();
    let mut loaded = false;
    for step in 0..100_000 {
        let s = if step % 1000 == 0 {
            Some(world.step_with_summary().unwrap())
        } else {
            world.step().unwrap();
            None
        };
        if let Some(s) = s {
            // Contacts counted: free–fixed and free–free only (11 floor pairs touch but are
            // never computed).
            assert!(s.contacts <= 10 * 6, "{} contacts", s.contacts);
            loaded |= s.contacts >= 10;
        }
    }
    assert!(loaded, "the heap never rested on the floor");
    let p = world.particles();
    for (i, b) in before.iter().enumerate() {
        let x = p.position[p.index_of_id(i as u32).unwrap()];
        assert_eq!([x.x.to_bits(), x.y.to_bits()], *b, "fixed disc {i} moved");
    }
    // No candidate pair joins two fixed discs.
    let held = |i: usize| p.kind[i].is_held();
    for i in 0..world.pairs().discs() {
        for q in world.pairs().row(i) {
            assert!(!(held(i) && held(world.pairs().j[q] as usize)));
        }
    }
    // The free discs rest on the floor: y above the floor's top, all within the floor's span.
    for i in 0..p.len() {
        if !held(i) {
            assert!(p.position[i].y > 2.0 * R && p.velocity[i].length() < 1e-6);
        }
    }
}

#[test]
fn a_fixed_disc_is_an_infinite_mass_for_the_damping_and_the_time_step() {
    // A free disc bouncing on one fixed disc rebounds with the restitution of ζ for the
    // free disc's mass (as on a wall), not for the reduced mass of two free discs.
    let zeta = 0.3;
    let dt = 1e-6;
    let mut world = World::new(free_params(dt), table(zeta, 0.0, 0.0)).unwrap();
    world
        .add_fixed_disc(DiscInit::at_rest(Vec2::ZERO, R, 0))
        .unwrap();
    let v0 = 0.1;
    world
        .add_disc(disc(Vec2::new(0.0, 2.0 * R + 1e-6), Vec2::new(0.0, -v0), R))
        .unwrap();
    for _ in 0..4000 {
        world.step().unwrap();
    }
    let p = world.particles();
    let e = p.velocity[1].y / v0;
    assert!(rel(e, restitution(zeta)) < 3e-3, "e = {e}");
    assert_eq!(p.position[0], Vec2::ZERO);
    // Δt_critical from the free disc's mass alone.
    let m = disc_mass(R);
    let expected = critical_time_step(m, K_N);
    assert_eq!(world.critical_time_step(), Some(expected));
}

#[test]
fn driven_discs_follow_a_rotating_wall_for_one_revolution() {
    let dt = 1e-5;
    let omega = std::f64::consts::TAU; // one revolution per second
    let mut world = World::new(free_params(dt), table(0.3, 0.5, 0.0)).unwrap();
    let centre = Vec2::new(0.01, -0.02);
    let wall = world
        .add_wall(Wall {
            motion: WallMotion::Rotation {
                centre,
                omega,
                translation: Box::new(WallMotion::Fixed),
            },
            ..Wall::fixed("rotor", Vec2::new(0.2, 0.0), Vec2::new(0.3, 0.0), 0)
        })
        .unwrap();
    let start = [Vec2::new(0.1, 0.0), Vec2::new(0.1 + 2.0 * R, 0.0)];
    for x in start {
        world
            .add_driven_disc(DiscInit::at_rest(x, R, 0), wall)
            .unwrap();
    }
    // A free disc in the path of the driven ones, which pushes it aside.
    world
        .add_disc(DiscInit::at_rest(Vec2::new(0.01, 0.1 - 0.02), R, 0))
        .unwrap();
    let steps = 100_000; // t = 1 s: one revolution
    let mut pushed = false;
    for k in 0..steps {
        world.step().unwrap();
        let t = (k + 1) as f64 * dt;
        let (s, c) = (omega * t).sin_cos();
        let p = world.particles();
        for (i, x0) in start.iter().enumerate() {
            let r = *x0 - centre;
            let want = centre + Vec2::new(c * r.x - s * r.y, s * r.x + c * r.y);
            assert!((p.position[i] - want).length() <= 1e-12 * want.length());
            assert_eq!(p.omega[i], omega);
        }
        pushed |= p.velocity[2].length() > 0.0;
    }
    assert!(pushed, "the free disc was never touched");
    let p = world.particles();
    for (i, x0) in start.iter().enumerate() {
        assert!((p.position[i] - *x0).length() <= 1e-12 * x0.length());
    }
}

/// A disc in the pocket of two fixed floor discs with gravity tilted by `slope` (rad) down +x;
/// returns its displacement (m) over 1e5 steps after 2e4 steps of settling.
fn pocket_creep(slope: f64) -> f64 {
    let dt = 2e-5;
    let g = 9.81 * Vec2::new(slope.sin(), -slope.cos());
    let mut world = World::new(gravity_params(dt, g), table(0.3, 0.5, 0.0)).unwrap();
    fixed_floor(&mut world, 40);
    let x = Vec2::new(4.0 * R, R + 3f64.sqrt() * R);
    let id = world.add_disc(DiscInit::at_rest(x, R, 0)).unwrap();
    for _ in 0..20_000 {
        world.step().unwrap();
    }
    let at = |w: &World| w.particles().position[w.particles().index_of_id(id).unwrap()];
    let settled = at(&world);
    for _ in 0..100_000 {
        world.step().unwrap();
    }
    (at(&world) - settled).length()
}

#[test]
fn a_disc_on_a_rough_floor_stays_below_its_repose_angle_and_rolls_above() {
    // The pocket holds a disc until the line of gravity through its centre passes outside
    // the downhill support: 30° for equal touching discs.
    let creep = pocket_creep(20f64.to_radians());
    assert!(creep < 1e-9, "creep {creep} m at 20°");
    let rolled = pocket_creep(35f64.to_radians());
    assert!(rolled > 10.0 * R, "moved only {rolled} m at 35°");
}

#[test]
fn the_force_on_a_driven_group_is_the_weight_it_carries() {
    let dt = 2e-5;
    let mut world = World::new(
        gravity_params(dt, Vec2::new(0.0, -9.81)),
        table(0.3, 0.5, 0.0),
    )
    .unwrap();
    let wall = world
        .add_wall(Wall::fixed(
            "plate",
            Vec2::new(0.0, 0.0),
            Vec2::new(0.1, 0.0),
            0,
        ))
        .unwrap();
    for k in 0..2 {
        let x = Vec2::new(0.05 + 2.0 * R * k as f64, R);
        world
            .add_driven_disc(DiscInit::at_rest(x, R, 0), wall)
            .unwrap();
    }
    let x = Vec2::new(0.05 + R, R + 3f64.sqrt() * R);
    world.add_disc(DiscInit::at_rest(x, R, 0)).unwrap();
    for _ in 0..50_000 {
        world.step().unwrap();
    }
    let (f, _) = world.driven_forces();
    let weight = disc_mass(R) * 9.81;
    assert!(f[wall].x.abs() < 1e-9 * weight, "{:?}", f[wall]);
    assert!(
        rel(-f[wall].y, weight) < 1e-6,
        "{:?} against {weight}",
        f[wall]
    );
    // The plate itself is touched by no disc: driven discs do not touch their wall.
    assert_eq!(world.walls().force[wall], Vec2::ZERO);
}

/// A floor of 150 fixed discs under 1350 free discs of the same size (10 % held: enough discs
/// for the engine to number the held ones last), stepped `steps` times on the monodisperse
/// compilation (`mono`) or the general sweep; the final state.
fn heap_on_a_fixed_floor(damping: Damping, mono: bool, steps: usize) -> (World, bool, usize) {
    heap_with(damping, mono, steps, |_| {})
}

/// [`heap_on_a_fixed_floor`], with `set` applied to the world before the discs are added.
fn heap_with(
    damping: Damping,
    mono: bool,
    steps: usize,
    set: impl FnOnce(&mut World),
) -> (World, bool, usize) {
    let dt = 2e-5;
    let m = Material {
        damping,
        ..material(0.0, 0.5, 0.0)
    };
    let table = MaterialTable::new(vec![m]).unwrap();
    let mut world = World::new(gravity_params(dt, Vec2::new(0.0, -9.81)), table).unwrap();
    world.set_monodisperse_path(mono);
    set(&mut world);
    for k in 0..1350 {
        let (row, col) = (k / 135, k % 135);
        let x = Vec2::new(
            3.0 * R + 2.2 * R * col as f64 + R * (row % 2) as f64,
            3.3 * R + 2.2 * R * row as f64,
        );
        world.add_disc(DiscInit::at_rest(x, R, 0)).unwrap();
    }
    fixed_floor(&mut world, 150);
    world.step().unwrap();
    let used = world.monodisperse_path();
    for _ in 2..steps {
        world.step().unwrap();
    }
    let contacts = world.step_with_summary().unwrap().contacts;
    (world, used, contacts)
}

#[test]
fn held_discs_keep_the_monodisperse_compilation_with_the_general_sweeps_physics() {
    // With β damping every pair has the same coefficients: the same bits both ways.
    let (a, used, contacts) = heap_on_a_fixed_floor(Damping::Beta(2e-5), true, 10_000);
    let (b, _, _) = heap_on_a_fixed_floor(Damping::Beta(2e-5), false, 10_000);
    assert!(
        used,
        "the monodisperse compilation was not used with fixed discs"
    );
    assert!(
        contacts > 150,
        "the heap did not settle on the floor: {contacts} contacts"
    );
    assert_eq!(a.state_hash(), b.state_hash());
    // With ζ a free–fixed pair's dashpot sees the free disc's mass alone (β larger by √2
    // than between two free discs): the compilations agree to rounding (β of two free discs
    // from 0.5 m rather than m·m/(m + m)), and a wrong held β (that of two free discs) would
    // change the settled heap by far more than 1e-9 m.
    let (a, used, _) = heap_on_a_fixed_floor(Damping::Ratio(0.3), true, 10_000);
    let (b, _, _) = heap_on_a_fixed_floor(Damping::Ratio(0.3), false, 10_000);
    assert!(used);
    let (pa, pb) = (a.particles(), b.particles());
    let mut worst: f64 = 0.0;
    for i in 0..pa.len() {
        assert_eq!(pa.id[i], pb.id[i]);
        worst = worst.max((pa.position[i] - pb.position[i]).length());
    }
    assert!(
        worst < 1e-9,
        "monodisperse and general sweeps differ by {worst:e} m"
    );
    // The fixed discs did not move on either path.
    for i in 0..pa.len() {
        if pa.inv_mass[i] == 0.0 {
            assert_eq!(pa.velocity[i], Vec2::ZERO);
        }
    }
}

#[test]
#[cfg_attr(not(dem2d_cpu_avx512), ignore = "needs a CPU with AVX-512 F and VL")]
fn held_discs_with_the_law_in_avx512_lanes_give_the_pairwise_bits() {
    // Groups of free rows take the lanes, a pair with a held partner with the free–held
    // coefficients in its lane (with ζ they differ from the free–free ones by √2 in β, so a
    // lane with the wrong ones would change the bits): the same bits as the portable sweep.
    assert!(Kernels::Avx512.available());
    let damping = Damping::Ratio(0.3);
    let (pairwise, _, _) = heap_with(damping, true, 3000, |w| {
        w.set_kernels(Kernels::Portable);
        w.set_lanes(Lanes::Never);
    });
    let (lanes, used, _) = heap_with(damping, true, 3000, |w| {
        w.set_kernels(Kernels::Avx512);
        w.set_lanes(Lanes::Always);
    });
    assert!(used);
    assert!(lanes.lane_sweeps() > 0, "the lanes never ran");
    assert_eq!(lanes.state_hash(), pairwise.state_hash());
}
