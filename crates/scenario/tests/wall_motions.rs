//! Rotating and servo walls from a scenario file: the motions they give, the servo gain
//! resolved from its fraction of the stable limit, and `run.toml` giving the same walls back.

use dem2d_engine::{Servo, Vec2, WallMotion};
use dem2d_scenario::{build_world, parse_str, resolved_toml};

const TEXT: &str = r#"
[time]
end = 0.01
safety_factor = 0.1
[[materials]]
name = "glass"
density = 2500.0
k_n = 1e5
damping_ratio = 0.3
[[boxes]]
min = [0.0, 0.0]
max = [0.1, 0.1]
material = "glass"
[[discs]]
position = [0.05, 0.02]
radius = 0.005
material = "glass"
[[discs]]
position = [0.02, 0.02]
radius = 0.004
material = "glass"
[[walls]]
name = "paddle"
p = [0.03, 0.06]
q = [0.07, 0.06]
material = "glass"
motion = { rotation = { centre = [0.05, 0.06], omega = 2.0 }, periodic = { amplitude = [0.01, 0.0], frequency = 1.0 } }
[[walls]]
name = "lid"
p = [0.0, 0.09]
q = [0.1, 0.09]
material = "glass"
motion = { servo = { pressure = 50.0, axis = "-y", max_speed = 0.05, tangential = 0.2 } }
"#;

#[test]
fn rotation_and_servo_walls_parse_and_resolve() {
    let s = parse_str(TEXT, "w.toml", &[]).unwrap();
    let WallMotion::Rotation {
        centre,
        omega,
        translation,
    } = &s.walls[0].motion
    else {
        panic!("{:?}", s.walls[0].motion)
    };
    assert_eq!((*centre, *omega), (Vec2::new(0.05, 0.06), 2.0));
    assert!(matches!(**translation, WallMotion::Periodic { .. }));
    let WallMotion::Servo(servo) = &s.walls[1].motion else {
        panic!("{:?}", s.walls[1].motion)
    };
    assert_eq!(servo.direction, Vec2::new(0.0, -1.0));
    assert_eq!(servo.tangential, Vec2::new(0.2, 0.0));
    // Half of g_max = 2 r_min / (k_n (Δt + 2β)) with the heavier disc's β = 2ζ√(m/k_n).
    let m = s.mass_of(0.005, 0);
    let beta = 2.0 * 0.3 * (m / 1e5).sqrt();
    let g_max = Servo::max_gain(1e5, beta, 0.004, s.params.dt);
    assert!(
        (servo.gain / (0.5 * g_max) - 1.0).abs() < 1e-12,
        "{}",
        servo.gain
    );
    // run.toml gives the same walls, and the engine accepts the gain.
    let again = parse_str(&resolved_toml(&s), "run.toml", &[]).unwrap();
    assert_eq!(again.walls, s.walls);
    let mut world = build_world(&s).unwrap();
    for _ in 0..100 {
        world.step().unwrap();
    }
    // The lid has advanced into the box (nothing touches it yet) and slid along itself.
    let lid = world.walls().p[1];
    assert!(lid.y < 0.09 && lid.x > 0.0, "{lid}");
}

#[test]
fn the_largest_gain_is_accepted_and_one_above_refused() {
    let s = parse_str(TEXT, "w.toml", &[]).unwrap();
    let WallMotion::Servo(servo) = &s.walls[1].motion else {
        panic!()
    };
    let g_max = 2.0 * servo.gain;
    for (factor, ok) in [(1.0 - 1e-9, true), (1.0 + 1e-9, false)] {
        let text = TEXT.replace(
            "max_speed = 0.05,",
            &format!("max_speed = 0.05, gain = {:e},", factor * g_max),
        );
        let r = parse_str(&text, "w.toml", &[]);
        assert_eq!(
            r.is_ok(),
            ok,
            "{factor}: {:?}",
            r.err().map(|e| e.to_string())
        );
    }
}
