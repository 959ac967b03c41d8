//! Adhesion (issue 14): DMT pull-off 4πγR*, JKR pull-off 3πγR* with its hysteresis (the
//! contact lost at the pull-off overlap, formed only at δ = 0), the capillary bridge against
//! Willett's formula up to its rupture distance; and a disc hanging under a ceiling by DMT
//! adhesion, held below the pull-off force and dropped above it.

use dem2d_engine::contact::model::law::{capillary_force, jkr_pulloff_overlap, ContactBodies};
use dem2d_engine::contact::model::{model_law, Kinematics, ModelState};
use dem2d_engine::*;
use std::f64::consts::PI;

const E: f64 = 1e8;
const NU: f64 = 0.3;
const R: f64 = 0.005;
const GAMMA: f64 = 0.05;

fn table(normal: NormalModel, adhesion: AdhesionModel) -> MaterialTable {
    let m = Material {
        name: "m".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.5,
        cohesion: 0.0,
        damping: Damping::Ratio(0.0),
    };
    let model = MaterialModel {
        youngs_modulus: Some(E),
        poisson_ratio: Some(NU),
        surface_energy: Some(GAMMA),
        liquid_volume: Some(1e-10),
        surface_tension: Some(0.072),
        contact_angle: Some(0.2),
        ..MaterialModel::default()
    };
    let choice = ModelChoice {
        normal,
        adhesion,
        ..ModelChoice::default()
    };
    MaterialTable::with_models(vec![m], vec![model], choice, &[], true).unwrap()
}

const BODIES: ContactBodies = ContactBodies {
    m_eff: 1e-3,
    r_eff: R,
    i_eff: 1e-8,
};

fn kin(overlap: f64) -> Kinematics {
    Kinematics {
        overlap,
        e: Vec2::new(0.0, -1.0),
        t: Vec2::new(-1.0, 0.0),
        point: Vec2::ZERO,
        v_n: 0.0,
        v_s: 0.0,
        w_rel: 0.0,
    }
}

/// The normal force along a path of overlaps, quasi-statically (None where not in contact).
fn path(
    t: &MaterialTable,
    deltas: impl Iterator<Item = f64>,
    h: &mut ModelState,
) -> Vec<(f64, Option<f64>)> {
    let (pc, pm) = (t.pair(0, 0), t.pair_model(0, 0));
    let mut f_s = 0.0;
    deltas
        .map(|d| {
            let f = model_law(pc, pm, &kin(d), &BODIES, true, 1e-6, &mut f_s, h).map(|f| f.normal);
            if f.is_none() {
                *h = ModelState::default();
            }
            (d, f)
        })
        .collect()
}

#[test]
fn dmt_pull_off_is_4_pi_gamma_r() {
    let t = table(NormalModel::Hertz, AdhesionModel::Dmt);
    let mut h = ModelState::default();
    // Unloading from 1e-6 m to −1e-7 m in 1e-10 m steps.
    let f = path(&t, (0..11_000).map(|k| 1e-6 - k as f64 * 1e-10), &mut h);
    let min = f.iter().filter_map(|p| p.1).fold(f64::INFINITY, f64::min);
    let expected = -4.0 * PI * GAMMA * R;
    assert!(
        (min - expected).abs() < 0.01 * expected.abs(),
        "{min} vs {expected}"
    );
    // Nothing across a gap.
    assert!(f.iter().all(|&(d, f)| (d < 0.0) == f.is_none()));
}

#[test]
fn jkr_pull_off_is_3_pi_gamma_r_and_the_contact_holds_to_the_pull_off_overlap() {
    let t = table(NormalModel::Hertz, AdhesionModel::Jkr);
    let pm = t.pair_model(0, 0);
    let dc = jkr_pulloff_overlap(pm, R);
    assert!(dc < 0.0);
    let mut h = ModelState::default();
    // Approach from a gap of 2|δ_c|: no force until δ = 0 (the contact forms at touching).
    let n = 40_000;
    let step = 4.0 * dc.abs() / n as f64;
    let approach = path(&t, (0..=n).map(|k| 2.0 * dc + k as f64 * step), &mut h);
    for &(d, f) in &approach {
        assert_eq!(f.is_some(), d >= 0.0, "approach at δ = {d}: {f:?}");
    }
    // Back out to 2 δ_c: the most tensile force is −3πγR*, the contact lost at δ_c, not at 0.
    let retreat = path(
        &t,
        (0..=n).map(|k| 2.0 * dc.abs() - k as f64 * step),
        &mut h,
    );
    let min = retreat
        .iter()
        .filter_map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let expected = -3.0 * PI * GAMMA * R;
    assert!(
        (min - expected).abs() < 0.01 * expected.abs(),
        "{min} vs {expected}"
    );
    let lost = retreat.iter().find(|p| p.1.is_none()).unwrap().0;
    assert!(lost < 0.0, "lost at δ = {lost}");
    assert!(
        (lost - dc).abs() <= step * 1.0001,
        "lost at {lost}, δ_c {dc}"
    );
}

#[test]
fn capillary_force_follows_willett_up_to_the_rupture_distance() {
    let t = table(NormalModel::Linear, AdhesionModel::Capillary);
    let pm = *t.pair_model(0, 0);
    let s_c = pm.rupture_distance();
    // (1 + θ/2) V^{1/3}, θ = 0.2, V = 1e-10 m³.
    assert!((s_c - 1.1 * 1e-10f64.cbrt()).abs() < 1e-15);
    let mut h = ModelState::default();
    // A bridge forms at contact, then the gap opens to 1.5 s_c.
    let n = 3000;
    let f = path(
        &t,
        std::iter::once(1e-9).chain((0..=n).map(|k| -1.5 * s_c * k as f64 / n as f64)),
        &mut h,
    );
    for &(d, force) in &f[1..] {
        let gap = -d;
        if gap < s_c * (1.0 - 1e-9) {
            // Willett et al. (2000) with R = 2R*: F = 2πRσ cos θ / (1 + 2.1 ŝ + 10 ŝ²).
            let r = 2.0 * R;
            let sh = 0.5 * gap * (r / 1e-10f64).sqrt();
            let expected = 2.0 * PI * r * 0.072 * 0.2f64.cos() / (1.0 + 2.1 * sh + 10.0 * sh * sh);
            let got = -force.expect("bridge holds");
            assert!(
                (got - expected).abs() < 0.01 * expected,
                "gap {gap}: {got} vs {expected}"
            );
            assert_eq!(got, capillary_force(&pm, R, gap));
        } else if gap > s_c * (1.0 + 1e-9) {
            assert!(force.is_none(), "bridge past rupture at gap {gap}");
        }
    }
    // No bridge forms across a gap without a contact first.
    let mut h = ModelState::default();
    assert!(path(&t, std::iter::once(-0.1 * s_c), &mut h)[0].1.is_none());
}

/// A disc under a ceiling at y = 0, held by DMT adhesion against gravity of `g` (m/s²);
/// returns how far it has fallen after 0.2 s (m).
fn hanging(g: f64) -> f64 {
    let params = Params {
        dt: 1e-6,
        gravity: Vec2::new(0.0, -g),
        broad_phase: BroadPhase::LinkedList,
        ..Params::default()
    };
    let mut t = table(NormalModel::Linear, AdhesionModel::Dmt);
    // Critically damped-ish contact so that it settles.
    t = {
        let mut m = t.materials().to_vec();
        m[0].damping = Damping::Ratio(0.5);
        MaterialTable::with_models(m, t.models().to_vec(), t.pair_model(0, 0).choice, &[], true)
            .unwrap()
    };
    let mut w = World::new(params, t).unwrap();
    w.add_wall(Wall::fixed(
        "ceiling",
        Vec2::new(1.0, 0.0),
        Vec2::new(-1.0, 0.0),
        0,
    ))
    .unwrap();
    // At the static overlap where k_n δ = F_pull-off − m g, if there is one.
    let m = 2500.0 * PI * R * R * 0.01;
    let delta = ((4.0 * PI * GAMMA * R - m * g) / 1e5).max(1e-12);
    w.add_disc(DiscInit::at_rest(Vec2::new(0.0, -R + delta), R, 0))
        .unwrap();
    let y0 = w.particles().position[0].y;
    for _ in 0..200_000 {
        w.step().unwrap();
    }
    y0 - w.particles().position[0].y
}

#[test]
fn a_disc_hangs_by_dmt_adhesion_below_the_pull_off_force_and_falls_above() {
    // Pull-off against a wall: 4πγR (R* = R); the disc's weight m g equals it at g_c.
    let m = 2500.0 * PI * R * R * 0.01;
    let g_c = 4.0 * PI * GAMMA * R / m;
    assert!(hanging(0.95 * g_c) < 1e-5);
    assert!(hanging(1.05 * g_c) > 1e-3);
}

/// The normal force (N) and the energy the summary counts (J) of a bonded contact at overlap
/// `delta` (m), quasi-statically (no damping, no tangential spring).
fn force_and_energy(t: &MaterialTable, delta: f64) -> (f64, f64) {
    let (pc, pm) = (t.pair(0, 0), t.pair_model(0, 0));
    let mut h = ModelState {
        slots: [0.0, 0.0, 1.0, 0.0], // bonded (JKR, capillary)
        torque: 0.0,
    };
    let mut f_s = 0.0;
    let f = model_law(pc, pm, &kin(delta), &BODIES, false, 1e-6, &mut f_s, &mut h).unwrap();
    (f.normal, f.elastic)
}

#[test]
fn the_summary_counts_the_adhesive_potential_whose_slope_is_the_force() {
    // dU/dδ = F (compression positive) along the whole bonded range, by central differences:
    // the energy is the potential of the force, adhesion included, so that the summary's total
    // energy is conserved by an undamped adhesive contact (leaving out −F_adh δ, or the
    // bridge's work across the gap, breaks this by the whole adhesive force).
    let jkr = table(NormalModel::Hertz, AdhesionModel::Jkr);
    let d_c = jkr_pulloff_overlap(jkr.pair_model(0, 0), R);
    let s_c = table(NormalModel::Linear, AdhesionModel::Capillary)
        .pair_model(0, 0)
        .rupture_distance();
    let cases = [
        (
            NormalModel::Hertz,
            AdhesionModel::Dmt,
            vec![1e-7, 1e-6, 1e-5],
        ),
        (
            NormalModel::Hertz,
            AdhesionModel::Jkr,
            vec![1e-6, 1e-7, 0.5 * d_c, 0.9 * d_c],
        ),
        (
            NormalModel::Linear,
            AdhesionModel::Capillary,
            vec![1e-6, -1e-5, -0.5 * s_c],
        ),
    ];
    for (normal, adhesion, deltas) in cases {
        let t = table(normal, adhesion);
        for d in deltas {
            let h = 1e-4 * d.abs();
            let (f, _) = force_and_energy(&t, d);
            let slope = (force_and_energy(&t, d + h).1 - force_and_energy(&t, d - h).1) / (2.0 * h);
            assert!(
                (slope - f).abs() < 1e-4 * f.abs(),
                "{adhesion:?} at δ = {d}: dU/dδ {slope} vs F {f}"
            );
        }
    }
    // The bridge's potential vanishes at its rupture distance (no jump when it breaks).
    let t = table(NormalModel::Linear, AdhesionModel::Capillary);
    let u0 = force_and_energy(&t, 0.0).1;
    let u_end = force_and_energy(&t, -(1.0 - 1e-9) * s_c).1;
    assert!(
        u0 < 0.0 && u_end.abs() < 1e-6 * u0.abs(),
        "U(0) {u0}, U(s_c) {u_end}"
    );
    // JKR: a contact releases 0.3 E* c² a₀² as it forms at δ = 0 and loses 0.2 E* c² a_c² as it
    // breaks at pull-off; both are losses, so the total energy never rises at these events.
    let u = |d: f64| force_and_energy(&jkr, d).1;
    assert!(
        u(0.0) < 0.0 && u(0.999 * d_c) > 0.0,
        "{} {}",
        u(0.0),
        u(0.999 * d_c)
    );
}
