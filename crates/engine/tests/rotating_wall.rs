//! Item 2 of issue 13 for straight walls: a wall turning rigidly at ω about a centre moves at
//! ω × r at every point, and the contact law uses that velocity.
//!
//! A frictional disc rests on a long floor that turns slowly about a centre far below it
//! (h = 100 m, ω = −1e-3 rad/s): under the disc the floor moves along x at U = −ω h =
//! 0.1 m/s (ω × r with r = (0, h)) while tilting by only 3e-5 rad over the test. Friction drags the disc
//! until its contact point moves with the floor; the impulse J then gives v = J/m and
//! ω_d R = J R²/I = 2 J/m (a disc, I = m R²/2), so v + ω_d R = U: v = U/3, ω_d R = 2U/3. After
//! the slip (U/(3 μ g) = 7 ms) and the decay of the tangential spring, the test asserts these
//! within 1e-3 of U, and the disc's contact point velocity against ω × r there within 1e-3.
//!
//! What it catches: a law that ignores the rotation sees a floor at rest and the disc never
//! moves (error 100 %); ω × r of the wrong sign reverses it; taken about another point (the
//! wall's start point, 1 m to the side) it has no part along x; a lever arm off by R (the
//! disc's centre instead of the contact point) is off by 5e-5 relative, below the tolerance,
//! and is checked by the unit test of `WallMotion::end_points` in `walls.rs`.

mod common;
use common::*;
use dem2d_engine::*;

#[test]
fn disc_on_a_rotating_floor_moves_at_omega_cross_r() {
    let (h, omega) = (100.0, -1e-3);
    let u = -omega * h; // ω × (0, h) along x
    let dt = 1e-5;
    let params = Params {
        gravity: Vec2::new(0.0, -9.81),
        ..free_params(dt)
    };
    let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
    let centre = Vec2::new(0.0, -h);
    let mut floor = Wall::fixed("floor", Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0), 0);
    floor.motion = WallMotion::Rotation {
        centre,
        omega,
        translation: Box::new(WallMotion::Fixed),
    };
    world.add_wall(floor).unwrap();
    // Resting at the static overlap m g / k_n.
    let m = disc_mass(R);
    let y0 = R - m * 9.81 / K_N;
    world
        .add_disc(disc(Vec2::new(0.0, y0), Vec2::ZERO, R))
        .unwrap();
    for _ in 0..3000 {
        world.step().unwrap();
    }
    let p = world.particles();
    let (x, v, w) = (p.position[0], p.velocity[0], p.omega[0]);
    // The disc's velocity at its contact point, x + (0, −R): v + ω_d × (0, −R).
    let v_contact = v + w * Vec2::new(0.0, -R).perp();
    // The floor's velocity there: ω × (x_c − C) (the centre does not move).
    let x_c = x - Vec2::new(0.0, R);
    let v_floor = omega * (x_c - centre).perp();
    assert!((v_floor.x - u).abs() < 1e-6 * u, "{v_floor}");
    assert!(
        (v_contact - v_floor).length() < 1e-3 * u,
        "contact point {v_contact} against the floor's ω × r {v_floor}"
    );
    assert!(
        (v.x - u / 3.0).abs() < 1e-3 * u,
        "v = {v}, U/3 = {}",
        u / 3.0
    );
    assert!(
        (w * R - 2.0 * u / 3.0).abs() < 1e-3 * u,
        "ω_d R = {}, 2U/3 = {}",
        w * R,
        2.0 * u / 3.0
    );
    // The wall's end points turned about the centre by ω t at the start of the last step.
    let t = world.time() - dt;
    let q = world.walls().q[0] - centre;
    let angle = q.y.atan2(q.x) - (h.atan2(1.0));
    assert!(
        (angle - omega * t).abs() < 1e-12,
        "{angle} against {}",
        omega * t
    );
}

/// A wall turning about its own start point moves only at its far end: the neighbour list
/// must be rebuilt when that end has moved half the skin, or a disc in its path is never a
/// candidate and the wall passes through it. No gravity: the disc is hit only by the wall.
#[test]
fn wall_turning_about_its_start_point_hits_a_disc_in_its_path() {
    let dt = 1e-5;
    let params = Params {
        broad_phase: BroadPhase::VerletCells { skin: None },
        ..free_params(dt)
    };
    let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
    // A 5 cm arm along +x turning counter-clockwise at 2 rad/s about its start (the origin);
    // a disc at rest 3 cm out, 45° up the arm's path.
    let mut arm = Wall::fixed("arm", Vec2::ZERO, Vec2::new(0.05, 0.0), 0);
    arm.motion = WallMotion::Rotation {
        centre: Vec2::ZERO,
        omega: 2.0,
        translation: Box::new(WallMotion::Fixed),
    };
    world.add_wall(arm).unwrap();
    let at = Vec2::new(0.03, 0.03);
    world.add_disc(disc(at, Vec2::ZERO, R)).unwrap();
    // The arm reaches the disc after (π/4 − R/0.042) / 2 ≈ 0.33 s; run 0.5 s.
    let mut hit = false;
    for _ in 0..50_000 {
        world.step().unwrap();
        hit |= world.walls().force[0] != Vec2::ZERO;
    }
    assert!(hit, "the arm never touched the disc");
    let v = world.particles().velocity[0];
    // Pushed along the arm's motion at that point: ω × r, up and to the left.
    assert!(v.length() > 0.02 && v.x < 0.0 && v.y > 0.0, "{v}");
}
