//! Rolling resistance (issue 14): a disc rolling on a floor under the constant-torque model
//! stops after 3 v₀² / (4 μ_r g) and stays put; under EPSD a disc on a slope with
//! tan θ = 0.9 μ_r stays at rest and with 1.1 μ_r rolls.

mod common;

use common::{disc_mass, rel, K_N, R, RHO};
use dem2d_engine::*;

const G: f64 = 9.81;
const MU_R: f64 = 0.05;

fn table(rolling: RollingModel) -> MaterialTable {
    let m = Material {
        name: "m".into(),
        density: RHO,
        k_n: K_N,
        k_s: K_N,
        friction: 0.5,
        cohesion: 0.0,
        damping: Damping::Ratio(0.3),
    };
    let model = MaterialModel {
        rolling_friction: Some(MU_R),
        ..MaterialModel::default()
    };
    let choice = ModelChoice {
        rolling,
        ..ModelChoice::default()
    };
    MaterialTable::with_models(vec![m], vec![model], choice, &[], true).unwrap()
}

/// A disc resting on a floor at y = 0 under gravity of magnitude g tilted by θ (a slope of
/// angle θ), rolling without slip at v₀ along +x.
fn world(rolling: RollingModel, theta: f64, v0: f64) -> World {
    let params = Params {
        dt: 1e-5,
        gravity: Vec2::new(G * theta.sin(), -G * theta.cos()),
        broad_phase: BroadPhase::LinkedList,
        ..Params::default()
    };
    let mut w = World::new(params, table(rolling)).unwrap();
    w.add_wall(Wall::fixed(
        "floor",
        Vec2::new(-10.0, 0.0),
        Vec2::new(10.0, 0.0),
        0,
    ))
    .unwrap();
    // At the static overlap m g cos θ / k_n, so that the normal force starts steady.
    let delta = disc_mass(R) * G * theta.cos() / K_N;
    w.add_disc(DiscInit {
        position: Vec2::new(0.0, R - delta),
        velocity: Vec2::new(v0, 0.0),
        omega: -v0 / R,
        radius: R,
        material: 0,
    })
    .unwrap();
    w
}

#[test]
fn constant_torque_stops_a_rolling_disc_after_3_v0_squared_over_4_mu_r_g() {
    let v0 = 0.1;
    let mut w = world(RollingModel::ConstantTorque, 0.0, v0);
    // Rolling without slip, M = μ_r R m g: ¾ m v₀² = μ_r m g s (disc inertia ½ m R²).
    let expected = 3.0 * v0 * v0 / (4.0 * MU_R * G);
    let stop_time = v0 / (2.0 / 3.0 * MU_R * G);
    let steps = (1.5 * stop_time / 1e-5) as usize;
    for _ in 0..steps {
        w.step().unwrap();
    }
    let x_stop = w.particles().position[0].x;
    // 2 %: a torque μ_r F_n without R*, or a sphere's inertia, misses by far more.
    assert!(rel(x_stop, expected) < 0.02, "{x_stop} m vs {expected} m");
    // Then it neither rocks nor creeps: 0.2 s more moves it by less than 1e-9 m.
    let mut dx = 0.0f64;
    for _ in 0..20_000 {
        w.step().unwrap();
        dx = dx.max((w.particles().position[0].x - x_stop).abs());
    }
    assert!(dx < 1e-9, "moved {dx} m after stopping");
    assert!(
        w.particles().omega[0].abs() < 1e-6,
        "ω {}",
        w.particles().omega[0]
    );
}

/// Largest displacement along the slope over 1e5 steps after 2e4 steps of settling (m).
fn epsd_displacement(tan_ratio: f64) -> f64 {
    let theta = (tan_ratio * MU_R).atan();
    let mut w = world(RollingModel::Epsd, theta, 0.0);
    for _ in 0..20_000 {
        w.step().unwrap();
    }
    let x0 = w.particles().position[0].x;
    let mut dx = 0.0f64;
    for _ in 0..100_000 {
        w.step().unwrap();
        dx = dx.max((w.particles().position[0].x - x0).abs());
    }
    dx
}

#[test]
fn epsd_holds_a_disc_on_a_slope_below_mu_r_and_lets_it_roll_above() {
    let held = epsd_displacement(0.9);
    assert!(held < 1e-9, "tan θ = 0.9 μ_r: moved {held} m");
    // Above: it rolls, accelerating at about ⅔ g (sin θ − μ_r cos θ): millimetres in 1 s.
    let rolled = epsd_displacement(1.1);
    assert!(rolled > 1e-3, "tan θ = 1.1 μ_r: moved only {rolled} m");
}
