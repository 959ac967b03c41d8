//! A disc on an inclined wall (α = 0, small ζ), released at rest at its
//! equilibrium overlap δ = m g cos θ / k_n.
//!
//! - Rolling without slip needs the friction F = m g sin θ · I/(I + mR²) ≤ tan φ_μ · m g cos θ:
//!   for the disc mass model (I = ½mR²) tan θ < 3 tan φ_μ and a = (2/3) g sin θ; for the sphere
//!   model (I = 2/5 mR²) tan θ < 3.5 tan φ_μ and a = (5/7) g sin θ.
//! - Above it the disc slides with a = g (sin θ − tan φ_μ cos θ).
//! - With cohesion c the sliding limit is F_s,max = F_n tan φ_μ + c (P14): sliding then has
//!   a = g sin θ − (tan φ_μ m g cos θ + c)/m, and a cohesion above m g sin θ/3 − tan φ_μ m g cos θ
//!   turns a sliding case into a rolling one.
//!
//! All within 1 %. The acceleration is the least-squares fit of s(t) = s₀ + v₀t + ½at² to the
//! displacement along the slope over 0.25 s (25 000 steps): the tangential spring rings at
//! ~2 kHz at the start and is damped by the contact dashpot within a few ms; fitting over the
//! whole run averages it out. The four regimes' accelerations differ from each other by 2 % to
//! 30 % at the chosen angles, and a sign error in v_s (P7) or in the torque (P15) makes the disc
//! spin the wrong way and slide at a ≈ g(sin θ − tan φ cos θ) instead of rolling; a friction
//! limit taken from the total normal force including the clamp, or a cohesion added twice, moves
//! a by more than 1 %.

mod common;
use common::*;
use dem2d_engine::*;

const G: f64 = 9.81;
const DT: f64 = 1e-5;
const STEPS: usize = 25_000;

/// Fitted acceleration along the slope (m/s²) and the mean slip speed over the second half of the
/// run, |v·d + ωR| (m/s), which is ~0 when rolling.
fn incline(theta_deg: f64, friction: f64, cohesion: f64, mass_model: MassModel) -> (f64, f64) {
    let theta = theta_deg.to_radians();
    let params = Params {
        gravity: Vec2::new(0.0, -G),
        mass_model,
        ..free_params(DT)
    };
    let mut world = World::new(params, table(0.1, friction, cohesion)).unwrap();
    // Down-slope direction d and the wall's upward normal n.
    let d = Vec2::new(theta.cos(), -theta.sin());
    let n = Vec2::new(theta.sin(), theta.cos());
    world
        .add_wall(Wall::fixed("slope", Vec2::ZERO, d * 2.0, 0))
        .unwrap();
    let m = mass_model.mass_inertia(R, RHO).0;
    let delta = m * G * theta.cos() / K_N;
    let x0 = d * 0.05 + n * (R - delta);
    world.add_disc(disc(x0, Vec2::ZERO, R)).unwrap();
    let mut t = Vec::with_capacity(STEPS / 10);
    let mut s = Vec::with_capacity(STEPS / 10);
    let mut slip = 0.0;
    let mut slip_n = 0;
    for k in 1..=STEPS {
        world.step().unwrap();
        let p = world.particles();
        if k % 10 == 0 {
            t.push(world.time());
            s.push((p.position[0] - x0).dot(d));
        }
        if k > STEPS / 2 {
            // Contact-point speed along the slope: v·d + ωR (ω < 0 rolls down to +x).
            slip += (p.velocity[0].dot(d) + p.omega[0] * R).abs();
            slip_n += 1;
        }
    }
    assert_eq!(
        world.step_with_summary().unwrap().wall_contacts,
        1,
        "the disc left the slope"
    );
    let (_, _, c2) = fit_quadratic(&t, &s);
    (2.0 * c2, slip / slip_n as f64)
}

fn check(label: &str, got: (f64, f64), expected: f64, rolling: bool) {
    println!(
        "{label}: a = {:.5} m/s² vs {expected:.5} ({:+.3} %), mean slip speed {:.2e} m/s",
        got.0,
        100.0 * (got.0 - expected) / expected,
        got.1
    );
    assert!(
        rel(got.0, expected) < 0.01,
        "{label}: a = {}, expected {expected}",
        got.0
    );
    if rolling {
        // Rolling: the contact point is at rest (to the ringing of the tangential spring).
        assert!(got.1 < 1e-4, "{label}: slips at {} m/s", got.1);
    } else {
        assert!(got.1 > 1e-2, "{label}: does not slip ({} m/s)", got.1);
    }
}

const DISC: MassModel = MassModel::Disc { thickness: 0.01 };

#[test]
fn disc_rolls_below_three_tan_phi() {
    // tan 30° = 0.577 < 3 · 0.3 = 0.9.
    let th = 30f64.to_radians();
    check(
        "disc, θ = 30°, tan φ = 0.3, rolls",
        incline(30.0, 0.3, 0.0, DISC),
        2.0 / 3.0 * G * th.sin(),
        true,
    );
}

#[test]
fn disc_slides_above_three_tan_phi() {
    // tan 45° = 1 > 0.9: slides with g(sin θ − tan φ cos θ) = 4.856 (rolling would be 4.624).
    let th = 45f64.to_radians();
    check(
        "disc, θ = 45°, tan φ = 0.3, slides",
        incline(45.0, 0.3, 0.0, DISC),
        G * (th.sin() - 0.3 * th.cos()),
        false,
    );
}

#[test]
fn sphere_rolls_below_three_and_a_half_tan_phi() {
    // The same 45° slope: tan 45° = 1 < 3.5 · 0.3 = 1.05, so the sphere model rolls where the
    // disc model slides, with (5/7) g sin θ = 4.955.
    let th = 45f64.to_radians();
    check(
        "sphere, θ = 45°, tan φ = 0.3, rolls",
        incline(45.0, 0.3, 0.0, MassModel::Sphere),
        5.0 / 7.0 * G * th.sin(),
        true,
    );
}

#[test]
fn sphere_slides_above_three_and_a_half_tan_phi() {
    // tan 50° = 1.19 > 1.05.
    let th = 50f64.to_radians();
    check(
        "sphere, θ = 50°, tan φ = 0.3, slides",
        incline(50.0, 0.3, 0.0, MassModel::Sphere),
        G * (th.sin() - 0.3 * th.cos()),
        false,
    );
}

/// θ = 30°, tan φ = 0.1: tan θ = 0.577 > 0.3, so the disc slides without cohesion. The cohesion
/// that makes it roll is c* = m g (sin θ/3 − tan φ cos θ).
#[test]
fn cohesion_moves_the_sliding_threshold() {
    let th = 30f64.to_radians();
    let mu = 0.1;
    let m = disc_mass(R);
    let c_star = m * G * (th.sin() / 3.0 - mu * th.cos());
    check(
        "disc, θ = 30°, tan φ = 0.1, c = 0, slides",
        incline(30.0, mu, 0.0, DISC),
        G * (th.sin() - mu * th.cos()),
        false,
    );
    // Half the needed cohesion: still slides, but with the limit F_n tan φ + c.
    let c = 0.5 * c_star;
    check(
        "disc, θ = 30°, tan φ = 0.1, c = c*/2, slides",
        incline(30.0, mu, c, DISC),
        G * th.sin() - (mu * m * G * th.cos() + c) / m,
        false,
    );
    // Twice the needed cohesion: rolls.
    check(
        "disc, θ = 30°, tan φ = 0.1, c = 2c*, rolls",
        incline(30.0, mu, 2.0 * c_star, DISC),
        2.0 / 3.0 * G * th.sin(),
        true,
    );
}
