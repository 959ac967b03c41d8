//! The contact-model keys (issue 14): `[contact]` models, material properties and an
//! `[[interactions]]` override reach the engine's table for their pair class only; the default
//! scenario is the linear law on the fast sweep.

const BASE: &str = r#"
[time]
end = 0.01
safety_factor = 0.1

[[materials]]
name = "glass"
density = 2500.0
k_n = 1e5
friction = 0.5
youngs_modulus = 1e8
poisson_ratio = 0.25
restitution = 0.6
rolling_friction = 0.1

[[materials]]
name = "rubber"
density = 1200.0
k_n = 1e4
friction = 0.9
youngs_modulus = 1e7
poisson_ratio = 0.45
restitution = 0.8
rolling_friction = 0.3

[contact]
normal = "hertz"
tangential = "mindlin"
rolling = "epsd"

[[interactions]]
materials = ["rubber", "glass"]
friction = 0.2
rolling = "constant_torque"
restitution = 0.5

[[boxes]]
min = [0.0, 0.0]
max = [0.1, 0.1]
material = "glass"

[[discs]]
position = [0.02, 0.005]
radius = 0.005
material = "glass"

[[discs]]
position = [0.05, 0.005]
radius = 0.005
material = "rubber"
"#;

#[test]
fn an_interaction_overrides_its_pair_class_only() {
    let s = dem2d_scenario::parse_str(BASE, "models.toml", &[]).unwrap();
    let w = dem2d_scenario::build_world(&s).unwrap();
    assert!(w.general_path());
    let t = w.materials();
    use dem2d_engine::RollingModel::*;
    // glass–glass, rubber–rubber: their own friction, EPSD; glass–rubber: the override.
    for (a, b, friction, rolling, e) in [
        (0, 0, 0.5, Epsd, 0.6),
        (1, 1, 0.9, Epsd, 0.8),
        (0, 1, 0.2, ConstantTorque, 0.5),
        (1, 0, 0.2, ConstantTorque, 0.5),
    ] {
        assert_eq!(t.pair(a, b).friction, friction, "{a}-{b}");
        let pm = t.pair_model(a, b);
        assert_eq!(pm.choice.rolling, rolling, "{a}-{b}");
        assert_eq!(pm.restitution, Some(e), "{a}-{b}");
        assert_eq!(pm.choice.normal, dem2d_engine::NormalModel::Hertz);
    }
    // μ_r mixes as the smaller: 0.1.
    assert_eq!(t.pair_model(0, 1).mu_r, 0.1);
    // The resolved file names the models.
    let toml = dem2d_scenario::resolved_toml(&s);
    assert!(
        toml.contains("normal = \"hertz\"") && toml.contains("rolling = \"epsd\""),
        "{toml}"
    );
    // Δt_critical from the Hertz stiffness at the overlap limit (S_n = 2E*a), well below the
    // linear k_n's.
    let crit = s.dt_critical.unwrap();
    assert!(crit < 2.0 * (1e-3f64 / 1e5).sqrt(), "{crit}");
}

#[test]
fn the_default_scenario_is_the_linear_law_on_the_fast_sweep() {
    let text = BASE
        .replace(
            "normal = \"hertz\"\ntangential = \"mindlin\"\nrolling = \"epsd\"\n",
            "",
        )
        .replace("rolling = \"constant_torque\"\n", "")
        .replace("restitution = 0.6\n", "damping_ratio = 0.1\n")
        .replace("restitution = 0.8\n", "damping_ratio = 0.1\n")
        .replace("restitution = 0.5\n", "");
    let s = dem2d_scenario::parse_str(&text, "linear.toml", &[]).unwrap();
    let w = dem2d_scenario::build_world(&s).unwrap();
    assert!(!w.general_path());
    // The override still applies, on the fast sweep's table.
    assert_eq!(w.materials().pair(0, 1).friction, 0.2);
    assert_eq!(w.materials().pair(0, 0).friction, 0.5);
}

#[test]
fn hertz_pairs_need_no_k_n_but_the_linear_law_and_linear_history_refuse_its_absence() {
    // Hertz–Mindlin everywhere: k_n and k_s may be left out; the Hertz pairs' stiffness comes
    // from the moduli (E* of glass with itself: E / (2 (1 − ν²))).
    let no_k = BASE.replace("k_n = 1e5\n", "").replace("k_n = 1e4\n", "");
    let s = dem2d_scenario::parse_str(&no_k, "hertz.toml", &[]).unwrap();
    let w = dem2d_scenario::build_world(&s).unwrap();
    assert!(w.general_path());
    let e_star = 1e8 / (2.0 * (1.0 - 0.25 * 0.25));
    let pm = w.materials().pair_model(0, 0);
    assert!((pm.e_star - e_star).abs() < 1e-6 * e_star, "{}", pm.e_star);
    // The linear law needs k_n: refused at the material's key.
    let linear = no_k.replace("normal = \"hertz\"\n", "");
    let e = dem2d_scenario::parse_str(&linear, "linear.toml", &[]).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("materials[0].k_n") && msg.contains("missing"),
        "{msg}"
    );
    // So does a pair that chooses it in [[interactions]].
    let pair = no_k.replace(
        "rolling = \"constant_torque\"\n",
        "rolling = \"constant_torque\"\nnormal = \"linear\"\n",
    );
    let msg = dem2d_scenario::parse_str(&pair, "pair.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("k_n"), "{msg}");
    // A linear-history tangential spring needs k_s when k_n is not given.
    let lh = no_k.replace("tangential = \"mindlin\"\n", "");
    let msg = dem2d_scenario::parse_str(&lh, "lh.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("materials[0].k_s"), "{msg}");
    let with_ks = lh
        .replace("friction = 0.5\n", "friction = 0.5\nk_s = 2e5\n")
        .replace("friction = 0.9\n", "friction = 0.9\nk_s = 2e4\n");
    let s = dem2d_scenario::parse_str(&with_ks, "ks.toml", &[]).unwrap();
    let w = dem2d_scenario::build_world(&s).unwrap();
    assert_eq!(w.materials().pair(0, 0).k_s, 2e5);
}
