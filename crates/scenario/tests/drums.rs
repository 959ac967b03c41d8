//! `[[arcs]]` and `[[drums]]` from a scenario file: the walls they make, the lining discs of a
//! rough drum following it exactly, the discs a drum accepts and refuses, the drum's force and
//! `run.toml` giving the same walls back.

use dem2d_engine::{ArcSide, DiscKind, Vec2, WallMotion};
use dem2d_scenario::{build_world, parse_str, resolved_toml};
use std::f64::consts::TAU;

const DRUM: &str = r#"
[time]
end = 0.01
dt = 1e-5
[[materials]]
name = "glass"
density = 2500.0
k_n = 1e5
damping_ratio = 0.3
[contact]
gravity = [0.0, -9.81]
global_damping = 10.0
[[drums]]
centre = [0.02, 0.01]
radius = 0.05
omega = 2.0
material = "glass"
roughness = "discs"
lining_radius = 0.002
[[discs]]
position = [0.02, -0.025]
radius = 0.005
material = "glass"
[[arcs]]
name = "bump"
centre = [0.02, 0.03]
radius = 0.01
start = 180.0
end = 360.0
side = "outside"
material = "glass"
"#;

#[test]
fn a_drum_is_a_turning_whole_circle_lined_with_driven_discs() {
    let s = parse_str(DRUM, "d.toml", &[]).unwrap();
    assert_eq!(s.walls.len(), 2);
    let bump = s.walls[0].as_arc().unwrap();
    assert_eq!(bump.side, ArcSide::Outside);
    assert!((bump.start - std::f64::consts::PI).abs() < 1e-15);
    assert!((bump.span - std::f64::consts::PI).abs() < 1e-15);
    let drum = s.walls[1].as_arc().unwrap();
    assert!(drum.is_full() && drum.side == ArcSide::Inside);
    assert_eq!(s.walls[1].name, "drum");
    assert!(matches!(
        s.walls[1].motion,
        WallMotion::Rotation { omega, .. } if omega == 2.0
    ));
    // ⌊π R / r_l⌋ = ⌊π 0.05 / 0.002⌋ = 78 lining discs, after the one [[discs]] entry.
    assert_eq!(s.discs.len(), 1 + 78);
    let world = build_world(&s).unwrap();
    let kind = &world.particles().kind;
    let driven = kind
        .iter()
        .filter(|k| matches!(k, DiscKind::Driven { wall: 1, .. }))
        .count();
    assert_eq!(driven, 78);
    // The resolved file gives the same walls and discs back.
    let again = parse_str(&resolved_toml(&s), "run.toml", &[]).unwrap();
    assert_eq!(again.walls, s.walls);
    assert_eq!(again.discs, s.discs);
}

#[test]
fn lining_discs_are_back_after_one_revolution() {
    // ω = 2π / (steps Δt): one revolution in 2000 steps.
    let omega = TAU / (2000.0 * 1e-5);
    let text = DRUM.replace("omega = 2.0", &format!("omega = {omega}"));
    let s = parse_str(&text, "d.toml", &[]).unwrap();
    let mut world = build_world(&s).unwrap();
    let start: Vec<Vec2> = world.particles().position.clone();
    for _ in 0..2000 {
        world.step().unwrap();
    }
    let p = world.particles();
    let mut checked = 0;
    for i in 0..p.len() {
        if !matches!(p.kind[i], DiscKind::Driven { .. }) {
            continue;
        }
        let j = p.id[i] as usize;
        assert!(
            (p.position[i] - start[j]).length() < 1e-12 * 0.05,
            "lining disc {j} at {} after one revolution, started at {}",
            p.position[i],
            start[j]
        );
        checked += 1;
    }
    assert_eq!(checked, 78);
}

#[test]
fn the_drum_carries_a_resting_disc_and_reports_its_force_and_torque() {
    // A smooth drum at rest under one disc: after the bounce has died out the drum's wall
    // force is the disc's weight.
    let text = DRUM
        .replace("roughness = \"discs\"\nlining_radius = 0.002\n", "")
        .replace("omega = 2.0", "omega = 0.0")
        .replace("end = 0.01", "end = 2.0");
    let s = parse_str(&text, "d.toml", &[]).unwrap();
    let mut world = build_world(&s).unwrap();
    for _ in 0..100_000 {
        world.step().unwrap();
    }
    let m = world.particles().mass[0];
    let f = world.walls().force[1];
    assert!(
        (f - Vec2::new(0.0, -m * 9.81)).length() < 1e-6 * m * 9.81,
        "{f} N against the weight {} N",
        m * 9.81
    );
    assert!(world.walls().torque[1].abs() < 1e-9 * m * 9.81 * 0.05);
}

#[test]
fn discs_outside_a_drum_are_refused() {
    let text = DRUM.replace("position = [0.02, -0.025]", "position = [0.02, 0.07]");
    let e = parse_str(&text, "d.toml", &[]).unwrap_err();
    let msg = e.to_string();
    assert_eq!(e.key, "discs[0].position", "{msg}");
    assert!(msg.contains("outside drum `drum`"), "{msg}");
    assert!(e.line().is_some(), "{msg}");
    // Inside the drum's square but outside its circle.
    let text = DRUM.replace("position = [0.02, -0.025]", "position = [0.06, -0.03]");
    let e = parse_str(&text, "d.toml", &[]).unwrap_err();
    assert!(e.to_string().contains("outside drum"), "{e}");
}

#[test]
fn a_fill_in_a_drum_stays_inside_it() {
    let text = format!(
        "{}\n[[fills]]\nregion = [[-0.03, -0.04], [0.07, 0.0]]\ncount = 60\n\
         radius = 0.002\nmaterial = \"glass\"\n",
        DRUM.replace(
            "[[discs]]\nposition = [0.02, -0.025]\nradius = 0.005\nmaterial = \"glass\"\n",
            ""
        )
    );
    let s = parse_str(&text, "d.toml", &[]).unwrap();
    let c = Vec2::new(0.02, 0.01);
    let free: Vec<_> = s.discs.iter().skip(78).collect();
    assert_eq!(free.len(), 60);
    for d in free {
        assert!((d.position - c).length() + d.radius <= 0.05 * (1.0 + 1e-12));
    }
}
