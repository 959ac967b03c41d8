//! Head-on disc–disc and disc–wall impacts against the analytic solution of a
//! linear spring–dashpot, δ(t) = (v₀/ω_d) e^{−ζω₀t} sin(ω_d t):
//! contact duration π/ω_d with ω_d = √(k_n/m_eff)·√(1−ζ²), restitution e = exp(−ζπ/√(1−ζ²)),
//! both within 1 % for ζ ∈ {0, 0.1, 0.3, 0.7}, with the no-tension clamp off; with the clamp on,
//! e is higher than the formula.
//!
//! Gravity and friction are off, so only the normal law acts. Δt is 1/8000 of the undamped
//! period 2π/ω₀, so a contact lasts about 4000 steps: counting the steps with overlap > 0 gives
//! the duration to ±1 step (0.03 %). The dashpot uses the half-step velocity v^{N−½} (P23), which
//! makes the discrete decay rate first-order in Δt: the error of e is about −ζ ω₀Δt |ln e|, which
//! is largest for ζ = 0.7 and was measured at −0.57 %, −0.44 %, −0.27 %, −0.13 % for 1/2000,
//! 1/4000, 1/8000, 1/16000 of the period (it halves with Δt: discretisation, not physics; the
//! phase of the first step of contact moves it by ~0.1 %). 1/8000 keeps it well inside the 1 %
//! tolerance.
//!
//! What the tolerances catch: m_eff = m instead of m/2 for two discs (or m/2 against a wall)
//! changes the duration by √2 (41 %); a β computed without the square root or with a factor of two
//! on ζ moves e(ζ = 0.3) from 0.372 to 0.138; a dashpot of the wrong sign gives e > 1; a damping
//! force taken from v^{N+½}·2 or dropped gives e = 1 for every ζ.

mod common;
use common::*;
use dem2d_engine::*;
use std::f64::consts::PI;

const ZETAS: [f64; 4] = [0.0, 0.1, 0.3, 0.7];
/// Approach speed (m/s): relative speed for two discs, disc speed against a wall.
const V0: f64 = 1.0;

/// Measured contact duration (s) and restitution of one head-on impact.
struct Impact {
    duration: f64,
    e: f64,
}

/// ω₀ = √(k_n/m_eff) and the Δt used (1/8000 of the undamped period).
fn omega0_dt(m_eff: f64) -> (f64, f64) {
    let w0 = (K_N / m_eff).sqrt();
    (w0, 2.0 * PI / w0 / 8000.0)
}

/// Runs an impact until the bodies have separated; `wall` chooses disc–wall over disc–disc.
fn impact(zeta: f64, wall: bool, no_tension: bool) -> Impact {
    let m = disc_mass(R);
    let m_eff = if wall { m } else { 0.5 * m };
    let (w0, dt) = omega0_dt(m_eff);
    let params = Params {
        no_tension,
        ..free_params(dt)
    };
    let mut world = World::new(params, table(zeta, 0.0, 0.0)).unwrap();
    // The bodies start 10.3 steps of travel apart (a partial first step of contact).
    let gap = 10.3 * V0 * dt;
    if wall {
        world
            .add_wall(Wall::fixed(
                "wall",
                Vec2::new(0.0, -1.0),
                Vec2::new(0.0, 1.0),
                0,
            ))
            .unwrap();
        world
            .add_disc(disc(Vec2::new(-R - gap, 0.0), Vec2::new(V0, 0.0), R))
            .unwrap();
    } else {
        let h = 0.5 * (R + R + gap);
        world
            .add_disc(disc(Vec2::new(-h, 0.0), Vec2::new(0.5 * V0, 0.0), R))
            .unwrap();
        world
            .add_disc(disc(Vec2::new(h, 0.0), Vec2::new(-0.5 * V0, 0.0), R))
            .unwrap();
    }
    let mut steps_in_contact = 0u64;
    let mut separated_for = 0;
    let max_steps = (20.0 * PI / w0 / dt) as u64;
    for _ in 0..max_steps {
        let s = world.step_with_summary().unwrap();
        if s.contacts + s.wall_contacts > 0 {
            steps_in_contact += 1;
        } else if steps_in_contact > 0 {
            separated_for += 1;
            if separated_for > 10 {
                break;
            }
        }
    }
    assert!(separated_for > 10, "the bodies never separated");
    let p = world.particles();
    // Velocities are half-step values, but after separation they are constant, hence exact.
    let v_after = if wall {
        -p.velocity[0].x
    } else {
        p.velocity[1].x - p.velocity[0].x
    };
    Impact {
        duration: steps_in_contact as f64 * dt,
        e: v_after / V0,
    }
}

fn expected_duration(zeta: f64, m_eff: f64) -> f64 {
    let w_d = (K_N / m_eff).sqrt() * (1.0 - zeta * zeta).sqrt();
    PI / w_d
}

fn check_clamp_off(wall: bool) {
    let m = disc_mass(R);
    let m_eff = if wall { m } else { 0.5 * m };
    for zeta in ZETAS {
        let got = impact(zeta, wall, false);
        let t_c = expected_duration(zeta, m_eff);
        let e = restitution(zeta);
        println!(
            "{} ζ = {zeta}: duration {:.6e} s vs {t_c:.6e} s ({:+.3} %), e = {:.5} vs {e:.5} ({:+.3} %)",
            if wall { "disc–wall" } else { "disc–disc" },
            got.duration,
            100.0 * (got.duration - t_c) / t_c,
            got.e,
            100.0 * (got.e - e) / e
        );
        assert!(
            rel(got.duration, t_c) < 0.01,
            "ζ = {zeta}: contact duration {} s, expected π/ω_d = {t_c} s",
            got.duration
        );
        assert!(
            rel(got.e, e) < 0.01,
            "ζ = {zeta}: restitution {}, expected {e}",
            got.e
        );
    }
}

/// Disc–disc: m_eff = m/2.
#[test]
fn disc_disc_duration_and_restitution() {
    check_clamp_off(false);
}

/// Disc–wall: m_eff = m (the wall has infinite mass).
#[test]
fn disc_wall_duration_and_restitution() {
    check_clamp_off(true);
}

/// With the clamp on, the dashpot cannot pull the bodies together at the end of the contact, so
/// they leave faster than the formula says. The test asks the measured e to exceed the formula by
/// more than the 1 % the clamp-off run achieves, i.e. the clamp must have acted; a clamp applied
/// to the spring force only, or not at all, fails. For ζ = 0 there is no dashpot and e = 1 either
/// way (checked within 1 %).
#[test]
fn clamp_raises_restitution() {
    for wall in [false, true] {
        for zeta in ZETAS {
            let got = impact(zeta, wall, true);
            let e = restitution(zeta);
            println!(
                "{} clamp on, ζ = {zeta}: e = {:.5} vs formula {e:.5}",
                if wall { "disc–wall" } else { "disc–disc" },
                got.e
            );
            if zeta == 0.0 {
                assert!(rel(got.e, 1.0) < 0.01, "ζ = 0: e = {}", got.e);
            } else {
                assert!(
                    got.e > 1.01 * e,
                    "ζ = {zeta}: with the clamp on e = {} should exceed the formula {e}",
                    got.e
                );
                assert!(got.e < 1.0, "ζ = {zeta}: e = {} ≥ 1 creates energy", got.e);
            }
        }
    }
}
