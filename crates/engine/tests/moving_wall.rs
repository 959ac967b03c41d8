//! A wall moving at constant V into a disc at rest (no gravity, clamp off).
//! In the wall's frame the disc arrives at V and leaves at eV, so it leaves with (1 + e)V,
//! within 1 %; e = exp(−ζπ/√(1−ζ²)) with m_eff = m. Also: the impulse the engine reports on the
//! wall, Σ F_wall Δt, is −m (1 + e) V (momentum balance of the contact).
//!
//! What the tolerance catches: a dashpot that ignores the wall's velocity (v_n from the disc's
//! absolute velocity) is off by c_n V = 2ζ√(k_n m)·V, 60 % of the peak spring force for
//! ζ = 0.3, during the whole contact; a wall velocity of the wrong sign doubles that error; a
//! Verlet list that is not rebuilt when a wall moves would miss the contact once the wall has
//! moved more than the skin: both broad phases are run. The impulse check (1e-9) catches a
//! wall force that is not the exact opposite of the disc's contact force, or that is summed over
//! stale candidates.

mod common;
use common::*;
use dem2d_engine::*;
use std::f64::consts::PI;

const V: f64 = 0.5;

fn hit(zeta: f64, broad_phase: BroadPhase) -> (f64, f64) {
    let m = disc_mass(R);
    let dt = 2.0 * PI * (m / K_N).sqrt() / 2000.0;
    let params = Params {
        broad_phase,
        ..free_params(dt)
    };
    let mut world = World::new(params, table(zeta, 0.0, 0.0)).unwrap();
    // The wall starts 0.2 R to the left of the disc's surface and moves right.
    let x_wall = -1.2 * R;
    world
        .add_wall(Wall {
            name: "piston".into(),
            p: Vec2::new(x_wall, -0.1),
            q: Vec2::new(x_wall, 0.1),
            material: 0,
            motion: WallMotion::Constant(Vec2::new(V, 0.0)),
            shape: dem2d_engine::WallShape::Segment,
        })
        .unwrap();
    world.add_disc(disc(Vec2::ZERO, Vec2::ZERO, R)).unwrap();
    let mut impulse = Vec2::ZERO;
    let mut touched = false;
    for _ in 0..200_000 {
        let s = world.step_with_summary().unwrap();
        impulse += world.walls().force[0] * dt;
        if s.wall_contacts > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched, "the wall never reached the disc");
    (world.particles().velocity[0].x, impulse.x / m)
}

#[test]
fn disc_leaves_with_one_plus_e_times_v() {
    for bp in [
        BroadPhase::LinkedList,
        BroadPhase::VerletCells { skin: None },
    ] {
        for zeta in [0.0, 0.3] {
            let (v, impulse) = hit(zeta, bp);
            let expected = (1.0 + restitution(zeta)) * V;
            println!(
                "{bp:?}, ζ = {zeta}: v = {v:.6} m/s vs (1+e)V = {expected:.6} ({:+.3} %); wall impulse/m = {impulse:.6}",
                100.0 * (v - expected) / expected
            );
            assert!(
                rel(v, expected) < 0.01,
                "ζ = {zeta}: v = {v}, expected {expected}"
            );
            // The wall receives the opposite of the disc's momentum change (no other force).
            assert!(
                rel(-impulse, v) < 1e-9,
                "wall impulse {impulse} vs disc {v}"
            );
        }
    }
}
