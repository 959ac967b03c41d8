//! The per-pair table (issue 14): mixing rules, an `[[interactions]]` override that changes
//! one pair class only, and the refusals of a model that lacks a parameter.

use dem2d_engine::*;

fn mat(name: &str, k_n: f64, friction: f64) -> Material {
    Material {
        name: name.into(),
        density: 2500.0,
        k_n,
        k_s: k_n,
        friction,
        cohesion: 0.0,
        damping: Damping::Ratio(0.2),
    }
}

fn elastic(e: f64, nu: f64) -> MaterialModel {
    MaterialModel {
        youngs_modulus: Some(e),
        poisson_ratio: Some(nu),
        rolling_friction: Some(0.2),
        ..MaterialModel::default()
    }
}

#[test]
fn an_override_changes_its_pair_class_only() {
    let mats = vec![mat("a", 1e5, 0.5), mat("b", 3e5, 0.3)];
    let models = vec![elastic(1e8, 0.3), elastic(2e8, 0.25)];
    let over = Interaction {
        materials: [1, 0],
        friction: Some(0.05),
        k_n: Some(7e4),
        rolling: Some(RollingModel::ConstantTorque),
        ..Interaction::default()
    };
    let t =
        MaterialTable::with_models(mats, models, ModelChoice::default(), &[over], true).unwrap();
    // a–a and b–b: their own values; a–b (both orders): the override.
    assert_eq!(t.pair(0, 0).friction, 0.5);
    assert_eq!(t.pair(1, 1).friction, 0.3);
    assert_eq!(t.pair(0, 1).friction, 0.05);
    assert_eq!(t.pair(1, 0).friction, 0.05);
    assert_eq!(t.pair(0, 0).k_n, 1e5);
    assert!((t.pair(1, 1).k_n - 3e5).abs() < 1e-9);
    assert_eq!(t.pair(0, 1).k_n, 7e4);
    // ζ's factor follows the overridden stiffness: 2ζ/√k_n.
    assert!((t.pair(0, 1).zeta_factor - 2.0 * 0.2 / 7e4f64.sqrt()).abs() < 1e-15);
    for (a, b, rolling) in [
        (0, 0, RollingModel::None),
        (1, 1, RollingModel::None),
        (0, 1, RollingModel::ConstantTorque),
    ] {
        assert_eq!(t.pair_model(a, b).choice.rolling, rolling, "{a}-{b}");
    }
    assert!(t.is_general());
    // E* of a–b: 1 / ((1 − 0.09)/1e8 + (1 − 0.0625)/2e8).
    let e_star = 1.0 / (0.91 / 1e8 + 0.9375 / 2e8);
    assert!((t.pair_model(0, 1).e_star - e_star).abs() < 1e-6 * e_star);
}

#[test]
fn a_model_without_its_parameters_is_refused_with_the_materials_and_key() {
    let mats = || vec![mat("glass", 1e5, 0.5), mat("steel", 1e5, 0.5)];
    let hertz = ModelChoice {
        normal: NormalModel::Hertz,
        ..ModelChoice::default()
    };
    let models = vec![elastic(1e8, 0.3), MaterialModel::default()];
    let err = MaterialTable::with_models(mats(), models, hertz, &[], true).unwrap_err();
    assert!(
        err.contains("'steel'") && err.contains("youngs_modulus"),
        "{err}"
    );
    let jkr = ModelChoice {
        adhesion: AdhesionModel::Jkr,
        ..ModelChoice::default()
    };
    let models = vec![elastic(1e8, 0.3), elastic(1e8, 0.3)];
    let err = MaterialTable::with_models(mats(), models.clone(), jkr, &[], true).unwrap_err();
    assert!(err.contains("surface_energy"), "{err}");
    let bad = MaterialModel {
        poisson_ratio: Some(0.5),
        ..elastic(1e8, 0.3)
    };
    let err = MaterialTable::with_models(mats(), vec![bad, bad], hertz, &[], true).unwrap_err();
    assert!(
        err.contains("poisson_ratio") && err.contains("−1 and 0.5"),
        "{err}"
    );
    let mut one = models.clone();
    one[0].restitution = Some(0.5);
    let err = MaterialTable::with_models(mats(), one, hertz, &[], true).unwrap_err();
    assert!(err.contains("restitution"), "{err}");
}
