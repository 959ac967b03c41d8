//! Global damping in the corrected form of (P33, P34),
//! v^{N+½} = [v^{N−½}(1 − αΔt/2) + ΣF Δt/m] / (1 + αΔt/2).
//!
//! - A free disc (no gravity, no contact) keeps v_N = v₀ q^N with q = (1 − αΔt/2)/(1 + αΔt/2),
//!   and ω the same, to round-off (1e-12 relative after 1000 steps).
//! - Under gravity the fixed point of the update is v = g Δt/(1 + αΔt/2) / (1 − q) = g/α exactly;
//!   after 30 time constants the velocity equals g/α within 1e-6.
//!
//! With αΔt = 1e-3 the explicit form q = 1 − αΔt differs from the corrected one by (αΔt)²/2 per
//! step, 5e-4 relative after 1000 steps; the paper's misprinted braces (dividing only the force
//! term by 1 + αΔt/2) give q = 1 − αΔt/2, off by 40 % after 1000 steps; damping the rotation with
//! C = αm instead of C* = αI, or not at all, fails the ω check. The terminal-velocity check catches
//! a force term not divided by 1 + αΔt/2 (terminal velocity g/α·(1 + αΔt/2), off by 5e-4).

mod common;
use common::*;
use dem2d_engine::*;

const ALPHA: f64 = 10.0;
const DT: f64 = 1e-4;

fn free_disc(gravity: Vec2, v0: Vec2, w0: f64) -> World {
    let params = Params {
        gravity,
        global_damping: ALPHA,
        ..free_params(DT)
    };
    let mut world = World::new(params, table(0.1, 0.5, 0.0)).unwrap();
    world
        .add_disc(DiscInit {
            omega: w0,
            ..disc(Vec2::ZERO, v0, R)
        })
        .unwrap();
    world
}

#[test]
fn free_disc_decays_geometrically() {
    let v0 = Vec2::new(0.7, -0.3);
    let w0 = 25.0;
    let mut world = free_disc(Vec2::ZERO, v0, w0);
    let h = 0.5 * ALPHA * DT;
    let q = (1.0 - h) / (1.0 + h);
    let n = 1000;
    for _ in 0..n {
        world.step().unwrap();
    }
    let p = world.particles();
    let f = q.powi(n);
    let (vx, vy, w) = (v0.x * f, v0.y * f, w0 * f);
    println!(
        "after {n} steps: v = ({:.15e}, {:.15e}) vs ({vx:.15e}, {vy:.15e}); ω = {:.15e} vs {w:.15e}",
        p.velocity[0].x, p.velocity[0].y, p.omega[0]
    );
    assert!(rel(p.velocity[0].x, vx) < 1e-12);
    assert!(rel(p.velocity[0].y, vy) < 1e-12);
    assert!(rel(p.omega[0], w) < 1e-12);
    // The position is the sum of the half-step velocities: x = v₀Δt q(1 − q^N)/(1 − q).
    let x = v0 * (DT * q * (1.0 - f) / (1.0 - q));
    assert!((p.position[0] - x).length() < 1e-12 * x.length());
}

#[test]
fn terminal_velocity_is_g_over_alpha() {
    let g = 9.81;
    let mut world = free_disc(Vec2::new(0.0, -g), Vec2::ZERO, 0.0);
    // 30 time constants 1/α: e^{−30} ≈ 1e-13 of the initial difference is left.
    let n = (30.0 / ALPHA / DT) as usize;
    for _ in 0..n {
        world.step().unwrap();
    }
    let v = world.particles().velocity[0];
    let terminal = g / ALPHA;
    println!(
        "terminal velocity after {n} steps: {:.12} m/s vs g/α = {terminal:.12}",
        -v.y
    );
    assert!(rel(-v.y, terminal) < 1e-6);
    assert_eq!(v.x, 0.0);
}
