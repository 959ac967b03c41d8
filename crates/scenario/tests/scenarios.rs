//! Reading, overrides, defaults and building of good scenarios.

use dem2d_scenario::{build_world, load, parse_str, resolved_toml, Origin};
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

const MINIMAL: &str = r#"
[time]
end = 0.01
[[materials]]
name = "glass"
density = 2500.0
k_n = 1e5
[[boxes]]
min = [0.0, 0.0]
max = [0.1, 0.1]
material = "glass"
[[discs]]
position = [0.05, 0.05]
radius = 0.005
material = "glass"
"#;

#[test]
fn shipped_scenarios_are_valid() {
    for name in ["smoke.toml", "collapse.toml", "cascade.toml"] {
        let s = load(&scenario(name), &[]).unwrap_or_else(|e| panic!("{e}"));
        build_world(&s).unwrap();
    }
}

#[test]
fn collapse_is_the_papers_tower() {
    let s = load(&scenario("collapse.toml"), &[]).unwrap();
    assert_eq!(s.discs.len(), 1691 + 1);
    assert_eq!(s.params.dt, 1.6e-5);
    assert_eq!(s.end_time, 30.0);
    assert_eq!(s.walls.len(), 4);
    // The dropped disc sits over the centre column, one diameter above the top.
    let top = s.discs[..].iter().map(|d| d.position.y).fold(0.0, f64::max);
    let drop = s.discs.iter().find(|d| d.position.y == top).unwrap();
    assert_eq!(drop.position.x, 0.0);
    let tower_top = s
        .discs
        .iter()
        .filter(|d| d.position.y < top)
        .map(|d| d.position.y)
        .fold(0.0, f64::max);
    assert!((top - tower_top - 0.02).abs() < 1e-12);
}

#[test]
fn cascade_follows_the_papers_counts() {
    let s = load(&scenario("cascade.toml"), &[]).unwrap();
    assert_eq!(s.walls.len(), 9);
    let src = &s.sources[0];
    for (t, n) in [(3.3, 125.0), (10.6, 324.0), (19.3, 582.0), (30.0, 900.0)] {
        let planned = src.initial as f64 + src.rate * t;
        assert!((planned - n).abs() / n < 0.1, "{t} s: {planned} vs {n}");
    }
    assert_eq!(src.velocity.x, 1.0);
}

#[test]
fn overrides_apply_before_validation() {
    let s = parse_str(
        MINIMAL,
        "m.toml",
        &[
            "time.end=2".into(),
            "materials[0].k_n=2e5".into(),
            "materials[0].name=\"steel\"".into(),
            "boxes[0].material=steel".into(),
            "discs[0].material=steel".into(),
            "output.interval=0.5".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.end_time, 2.0);
    assert_eq!(s.materials[0].k_n, 2e5);
    assert_eq!(s.output.interval, 0.5);
    // An override that breaks a rule is refused the same way, located at the override.
    let e = parse_str(MINIMAL, "m.toml", &["materials[0].k_n=-1".into()]).unwrap_err();
    assert_eq!(e.key, "materials[0].k_n");
    assert_eq!(e.origin, Origin::Override("materials[0].k_n=-1".into()));
    let e = parse_str(MINIMAL, "m.toml", &["time.dtt=1e-6".into()]).unwrap_err();
    assert!(e.to_string().contains("did you mean `dt`"), "{e}");
    let e = parse_str(MINIMAL, "m.toml", &["time.end".into()]).unwrap_err();
    assert!(e.to_string().contains("no `=`"), "{e}");
    let e = parse_str(MINIMAL, "m.toml", &["discs[5].radius=1".into()]).unwrap_err();
    assert!(e.to_string().contains("index 5 does not exist"), "{e}");
    // Setting dt replaces a safety factor.
    let s = parse_str(
        &MINIMAL.replace("end = 0.01", "end = 0.01\nsafety_factor = 0.2"),
        "m.toml",
        &["time.dt=1e-6".into()],
    )
    .unwrap();
    assert_eq!(s.params.dt, 1e-6);
}

#[test]
fn defaults_are_filled_and_round_trip() {
    let s = parse_str(MINIMAL, "dir/m.toml", &[]).unwrap();
    assert_eq!(s.output.dir, "out/m");
    let c = s.dt_critical.unwrap();
    assert!((s.params.dt - 0.1 * c).abs() < 1e-18);
    let text = resolved_toml(&s);
    for key in [
        "damping_ratio = 0.1",
        "friction = 0.5",
        "thickness = 0.01",
        "interval = 0.0001",
        "dt = ",
    ] {
        assert!(text.contains(key), "{key} missing in\n{text}");
    }
    // The resolved file reads back to the same scenario.
    let again = parse_str(&text, "run.toml", &[]).unwrap();
    assert_eq!(again.params, s.params);
    assert_eq!(again.discs, s.discs);
    assert_eq!(again.walls, s.walls);
    assert_eq!(again.materials, s.materials);
    assert_eq!(again.output.interval, s.output.interval);
}

#[test]
fn fills_and_lattices_are_deterministic_and_clear() {
    let text = format!(
        "{MINIMAL}
[[fills]]
region = [[0.0, 0.0], [0.1, 0.04]]
size = {{ uniform = {{ min = 0.002, max = 0.003 }} }}
fraction = 0.3
material = \"glass\"
[[lattices]]
kind = \"hex\"
origin = [0.01, 0.07]
nx = 5
ny = 2
radius = 0.002
spacing = 0.005
material = \"glass\"
jitter = 0.0002
"
    );
    let a = parse_str(&text, "f.toml", &[]).unwrap();
    let b = parse_str(&text, "f.toml", &[]).unwrap();
    assert_eq!(a.discs, b.discs);
    let covered: f64 = a
        .discs
        .iter()
        .zip(&a.disc_origin)
        .filter(|(_, o)| o.starts_with("fills"))
        .map(|(d, _)| std::f64::consts::PI * d.radius * d.radius)
        .sum();
    assert!((0.3 * 0.004..0.31 * 0.004).contains(&covered), "{covered}");
    let c = parse_str(&text, "f.toml", &["seed=7".into()]).unwrap();
    assert_ne!(a.discs, c.discs);
    let mut w = build_world(&a).unwrap();
    for _ in 0..100 {
        w.step().unwrap();
    }
}

#[test]
fn wall_motions_parse() {
    let text = format!(
        "{MINIMAL}
[[walls]]
p = [0.02, 0.09]
q = [0.08, 0.09]
material = \"glass\"
motion = {{ periodic = {{ amplitude = [0.001, 0.0], frequency = 5.0 }} }}
[[walls]]
p = [0.02, 0.08]
q = [0.08, 0.08]
material = \"glass\"
motion = {{ piecewise = [[0.0, 0.0, -0.1], [0.5, 0.0, 0.0]] }}
[[walls]]
p = [0.02, 0.07]
q = [0.08, 0.07]
material = \"glass\"
velocity = [0.01, 0.0]
"
    );
    let s = parse_str(&text, "w.toml", &[]).unwrap();
    assert_eq!(s.walls.len(), 7);
    assert_eq!(s.walls[0].name, "wall0");
    assert!(matches!(
        s.walls[0].motion,
        dem2d_engine::WallMotion::Periodic { .. }
    ));
    assert!(matches!(
        s.walls[1].motion,
        dem2d_engine::WallMotion::Piecewise(_)
    ));
    assert!(matches!(
        s.walls[2].motion,
        dem2d_engine::WallMotion::Constant(_)
    ));
    assert_eq!(s.walls[3].name, "box_bottom");
    let again = parse_str(&resolved_toml(&s), "run.toml", &[]).unwrap();
    assert_eq!(again.walls, s.walls);
}

#[test]
fn never_panics_on_odd_input() {
    let cases = [
        "",
        "seed = -1",
        "seed = 1e400",
        "[time]\nend = nan",
        "[time]\nend = inf\n[[materials]]\nname='a'\ndensity=1\nk_n=1",
        "[[materials]]\nname='a'\ndensity=1e308\nk_n=1e-308\n[time]\nend=1\n[[discs]]\nposition=[0,0]\nradius=1e-200\nmaterial='a'",
        "[[lattices]]\nkind='square'\norigin=[0,0]\nnx=100000\nny=100000\nradius=1\nmaterial='a'",
        "materials = 3",
        "[time]\nend = 1\nthreads = -2",
        "walls = [1, 2]",
        "[[materials]]\nname='a'\ndensity=1\nk_n=1\n[time]\nend=1\n[[fills]]\nregion=[[0,0],[1e9,1e9]]\nradius=1e-9\nfraction=0.5\nmaterial='a'",
        "\u{0}\u{ffff}",
    ];
    for c in cases {
        let r = std::panic::catch_unwind(|| parse_str(c, "odd.toml", &[]));
        let r = r.unwrap_or_else(|_| panic!("panicked on {c:?}"));
        assert!(r.is_err(), "accepted {c:?}");
    }
    for set in [
        "=",
        "[0]=1",
        "a.=1",
        "time..end=1",
        "seed.x=1",
        "time[0]=1",
        "materials[99999999999999999999]=1",
    ] {
        let r = std::panic::catch_unwind(|| parse_str(MINIMAL, "m.toml", &[set.to_string()]));
        assert!(
            r.unwrap_or_else(|_| panic!("panicked on {set:?}")).is_err(),
            "{set}"
        );
    }
}

#[test]
fn the_docs_example_is_valid() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenario.md"),
    )
    .unwrap();
    let start = doc.find("```toml\n").unwrap() + 8;
    let end = start + doc[start..].find("```").unwrap();
    let s = parse_str(&doc[start..end], "docs/scenario.md", &[]).unwrap_or_else(|e| panic!("{e}"));
    build_world(&s).unwrap();
}
