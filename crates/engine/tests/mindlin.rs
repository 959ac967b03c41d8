//! Mindlin tangential spring (issue 14), on the law alone at a fixed normal overlap: the
//! stiffness 8 G* a up to the Coulomb limit, no dissipation over an elastic cycle, and no
//! ratchet of the tangential force over a normal unloading–reloading cycle.

use dem2d_engine::contact::model::law::ContactBodies;
use dem2d_engine::contact::model::{model_law, Kinematics, ModelState};
use dem2d_engine::*;

const E: f64 = 1e8;
const NU: f64 = 0.3;
const R: f64 = 0.005;
const DT: f64 = 1e-6;

fn table(friction: f64) -> MaterialTable {
    let m = Material {
        name: "m".into(),
        density: 2500.0,
        k_n: 1.0,
        k_s: 1.0,
        friction,
        cohesion: 0.0,
        damping: Damping::Ratio(0.0),
    };
    let model = MaterialModel {
        youngs_modulus: Some(E),
        poisson_ratio: Some(NU),
        ..MaterialModel::default()
    };
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        ..ModelChoice::default()
    };
    MaterialTable::with_models(vec![m], vec![model], choice, &[], true).unwrap()
}

fn kin(overlap: f64, v_s: f64) -> Kinematics {
    Kinematics {
        overlap,
        e: Vec2::new(0.0, -1.0),
        t: Vec2::new(-1.0, 0.0),
        point: Vec2::ZERO,
        v_n: 0.0,
        v_s,
        w_rel: 0.0,
    }
}

const BODIES: ContactBodies = ContactBodies {
    m_eff: 2e-3,
    r_eff: R,
    i_eff: 2.5e-8,
};

/// Steps the law `n` times at overlap δ and tangential speed v_s; returns the last tangential
/// force.
fn drive(
    t: &MaterialTable,
    delta: f64,
    v_s: f64,
    n: usize,
    f_s: &mut f64,
    h: &mut ModelState,
) -> f64 {
    let (pc, pm) = (t.pair(0, 0), t.pair_model(0, 0));
    let mut last = 0.0;
    for _ in 0..n {
        last = model_law(pc, pm, &kin(delta, v_s), &BODIES, true, DT, f_s, h)
            .unwrap()
            .tangential;
    }
    last
}

#[test]
fn tangential_stiffness_is_8_g_star_a_up_to_the_coulomb_limit() {
    let t = table(0.5);
    let delta = 1e-5;
    let a = (R * delta).sqrt();
    // G* of two bodies of the material: G / (2 (2 − ν)), G = E / (2 (1 + ν)).
    let g_star = E / (2.0 * (1.0 + NU)) / (2.0 * (2.0 - NU));
    let k_t = 8.0 * g_star * a;
    let f_n = 4.0 / 3.0 * (E / (2.0 * (1.0 - NU * NU))) * a * delta;
    let (mut f_s, mut h) = (0.0, ModelState::default());
    let v_s = 1e-3;
    let mut s = 0.0;
    for step in 1..=20_000 {
        let f = drive(&t, delta, v_s, 1, &mut f_s, &mut h);
        s += v_s * DT;
        let elastic = k_t * s;
        if elastic < 0.99 * 0.5 * f_n {
            // 1 %: a k_t of 2(1−ν)/(2−ν) × k_n (a common mistake) is off by 20 %.
            assert!(
                (f - elastic).abs() < 0.01 * elastic + 1e-15,
                "step {step}: {f} vs {elastic}"
            );
        } else if elastic > 0.5 * f_n {
            assert!((f - 0.5 * f_n).abs() < 1e-9 * f_n, "past the limit: {f}");
        }
    }
    assert!(k_t * s > 0.5 * f_n, "the test must reach the limit");
}

#[test]
fn an_elastic_cycle_dissipates_nothing() {
    let t = table(0.5);
    let delta = 1e-5;
    let (mut f_s, mut h) = (0.0, ModelState::default());
    // Out and back below the limit; the work ∮ F ds (trapezoid, exact for a linear spring).
    let (v, n) = (1e-3, 2000);
    let mut work = 0.0;
    let mut last = 0.0;
    for dir in [1.0, -1.0] {
        for _ in 0..n {
            let f = drive(&t, delta, dir * v, 1, &mut f_s, &mut h);
            work += 0.5 * (f + last) * dir * v * DT;
            last = f;
        }
    }
    let peak = drive(&t, delta, 0.0, 1, &mut f_s.clone(), &mut h.clone());
    assert!(f_s.abs() < 1e-12, "F_s back to {f_s}");
    assert!(peak.abs() < 1e-12);
    // Against the energy stored at the turn, ½ k_t s² ≈ 4e-9 J: below 1e-6 of it.
    let stored = 0.5
        * 8.0
        * (E / (2.0 * 1.3) / (2.0 * 1.7))
        * (R * delta).sqrt()
        * (v * DT * n as f64).powi(2);
    assert!(
        work.abs() < 1e-6 * stored,
        "work {work} J vs stored {stored} J"
    );
}

#[test]
fn normal_unloading_and_reloading_does_not_ratchet_the_tangential_force() {
    let t = table(0.5);
    let (mut f_s, mut h) = (0.0, ModelState::default());
    let d0 = 1e-5;
    drive(&t, d0, 1e-3, 500, &mut f_s, &mut h);
    let before = f_s;
    // Unload to δ/4 (a halves: F_s halves) and reload, at a fixed tangential displacement.
    for k in 0..=100 {
        drive(
            &t,
            d0 * (1.0 - 0.75 * k as f64 / 100.0),
            0.0,
            1,
            &mut f_s,
            &mut h,
        );
    }
    assert!(
        (f_s - 0.5 * before).abs() < 1e-12 * before,
        "{f_s} vs {before}"
    );
    for k in 0..=100 {
        drive(
            &t,
            d0 * (0.25 + 0.75 * k as f64 / 100.0),
            0.0,
            1,
            &mut f_s,
            &mut h,
        );
    }
    // Rescaled on unloading only: back at δ it carries half, not more than before.
    assert!(f_s <= before, "ratchet: {f_s} > {before}");
    assert!((f_s - 0.5 * before).abs() < 1e-12 * before);
}
