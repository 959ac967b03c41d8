//! Item 3 of issue 13: a servo-controlled lid on a bed of discs holds the pressure asked of it.
//!
//! A box 10 discs wide holds 60 frictional discs (R = 5 mm, k_n = 1e5 N/m, ζ = 0.3) under
//! gravity; its lid is a servo wall pressing down with P = 300 N/m (about ten times the bed's
//! weight per width, 28 N/m), starting 1 mm above the top of the packing. The pressure the lid
//! measures, p = F_y / L, averaged over the last 0.05 s of a 0.25 s run, is within 1 % of P,
//! for the largest gain of the documented range, g_max = 2 r_min / (k_n Δt), and for
//! 0.01 g_max (the smallest gain recommended: slower, τ ≈ 10 ms here). Under shear (the lid
//! sliding along itself at 0.1 m/s, dragging the top discs by friction) every 0.01 s average
//! over the last 0.1 s stays within 2 % of P. A gain above g_max is refused with the limit.
//!
//! What it catches: a servo of the wrong sign runs away (the lid leaves or crushes the bed),
//! one that reads the force of the wrong wall or divides by the wrong length settles at
//! another pressure; an unstable law (the gain limit wrong by more than 2×) oscillates
//! with growing amplitude and fails the 1 % and 2 % bounds.

mod common;
use common::*;
use dem2d_engine::*;

const P: f64 = 300.0;
const WIDTH: f64 = 0.1;

/// The lid overhangs the box by its width on each side, so that sliding along itself it keeps
/// covering the bed: the pressure it holds is per unit of its own length (m).
const LID: f64 = 3.0 * WIDTH;

/// The bed with its servo lid; returns the world and Δt.
fn bed(gain_factor: f64, shear: f64) -> (World, f64) {
    let m = disc_mass(R);
    let dt = 0.1 * 2.0 * (m / K_N).sqrt();
    let params = Params {
        gravity: Vec2::new(0.0, -9.81),
        global_damping: 0.0,
        ..free_params(dt)
    };
    let mut world = World::new(params, table(0.3, 0.4, 0.0)).unwrap();
    let (lo, hi) = (Vec2::new(0.0, 0.0), Vec2::new(WIDTH, 0.2));
    world
        .add_wall(Wall::fixed("floor", lo, Vec2::new(hi.x, lo.y), 0))
        .unwrap();
    world
        .add_wall(Wall::fixed("left", Vec2::new(lo.x, hi.y), lo, 0))
        .unwrap();
    world
        .add_wall(Wall::fixed("right", Vec2::new(hi.x, lo.y), hi, 0))
        .unwrap();
    // Six rows of ten, every other row shifted by a quarter diameter (a loose packing that
    // settles under the lid), a slight gap between neighbours.
    let mut top: f64 = 0.0;
    for row in 0..6 {
        for k in 0..10 {
            let shift = if row % 2 == 1 { 0.5 * R } else { 0.0 };
            let x = Vec2::new(
                R * 1.001 + 2.0 * R * k as f64 * 0.999 + shift * 0.9,
                R + 2.0 * R * row as f64 * 0.999,
            );
            top = top.max(x.y + R);
            world.add_disc(disc(x, Vec2::ZERO, R)).unwrap();
        }
    }
    let g_max = max_gain(dt);
    let y = top + 0.001;
    world
        .add_wall(Wall {
            name: "lid".into(),
            p: Vec2::new(-WIDTH, y),
            q: Vec2::new(2.0 * WIDTH, y),
            material: 0,
            motion: WallMotion::Servo(Servo {
                pressure: 0.9 * P,
                direction: Vec2::new(0.0, -1.0),
                gain: gain_factor * g_max,
                max_speed: 0.1,
                tangential: Vec2::new(shear, 0.0),
                displacement: 0.0,
                speed: 0.0,
            }),
            shape: dem2d_engine::WallShape::Segment,
        })
        .unwrap();
    (world, dt)
}

/// Runs `t_end` seconds and returns the lid's pressure p = F_y / L at every step (N/m).
fn pressures(world: &mut World, t_end: f64, dt: f64) -> Vec<f64> {
    let n = (t_end / dt).round() as usize;
    (0..n)
        .map(|_| {
            world.step().unwrap();
            world.walls().force[3].y / LID
        })
        .collect()
}

/// g_max for these discs against the lid: β = 2ζ√(m/k_n) for a disc–wall contact.
fn max_gain(dt: f64) -> f64 {
    let beta = 2.0 * 0.3 * (disc_mass(R) / K_N).sqrt();
    Servo::max_gain(K_N, beta, R, dt)
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sets the lid's pressure and gain (a new servo on the state so far).
fn retune(world: World, pressure: f64, gain: f64) -> World {
    let mut s = world.to_state();
    let WallMotion::Servo(servo) = &mut s.walls[3].motion else {
        panic!("the lid is a servo");
    };
    servo.pressure = pressure;
    servo.gain = gain;
    World::from_state(s).unwrap()
}

#[test]
fn servo_lid_converges_to_its_pressure_at_both_ends_of_the_gain_range() {
    for (factor, time) in [(1.0, 0.1), (0.01, 1.6)] {
        // Settled at 0.9 P with the largest gain, then asked for P.
        let (mut world, dt) = bed(1.0, 0.0);
        let settle = pressures(&mut world, 0.15, dt);
        let before = mean(&settle[settle.len() - 1000..]);
        assert!((before / (0.9 * P) - 1.0).abs() < 0.01, "{before}");
        let mut world = retune(world, P, factor * max_gain(dt));
        let p = pressures(&mut world, time, dt);
        let last = &p[p.len() - (0.05 / dt) as usize..];
        let avg = mean(last);
        if let Ok(path) = std::env::var("SERVO_DUMP") {
            let text: Vec<String> = p.iter().map(|x| x.to_string()).collect();
            std::fs::write(format!("{path}_{factor}"), text.join("\n")).unwrap();
        }
        eprintln!("gain {factor} g_max: mean {avg} N/m over the last 0.05 s");
        assert!(
            (avg - P).abs() < 0.01 * P,
            "gain {factor} g_max: mean pressure {avg} N/m, asked {P}"
        );
    }
}

#[test]
fn servo_lid_holds_its_pressure_under_shear() {
    let (world, dt) = bed(0.5, 0.1);
    let mut world = retune(world, P, 0.5 * max_gain(dt));
    let p = pressures(&mut world, 0.3, dt);
    let window = (0.01 / dt) as usize;
    let tail = &p[p.len() - 10 * window..];
    for (k, w) in tail.chunks(window).enumerate() {
        let avg = mean(w);
        eprintln!("window {k}: {avg}");
        assert!(
            (avg - P).abs() < 0.02 * P,
            "window {k}: mean pressure {avg} N/m, asked {P} ± 2 %"
        );
    }
    // The lid has slid along itself by v t.
    let lid = &world.walls().p[3];
    assert!(
        (lid.x + WIDTH - 0.1 * (world.time() - dt)).abs() < 1e-12,
        "{lid}"
    );
}

#[test]
fn gain_above_the_stable_limit_is_refused() {
    let (mut world, dt) = bed(1.01, 0.0);
    let e = world.step().unwrap_err().to_string();
    let g_max = max_gain(dt);
    assert!(e.contains("servo wall 'lid': gain"), "{e}");
    let limit = e.split("= ").nth(1).unwrap().split(' ').next().unwrap();
    let limit: f64 = limit.parse().unwrap();
    assert!((limit / g_max - 1.0).abs() < 1e-12, "{e}");
}
