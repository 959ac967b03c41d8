//! Hertz normal force and restitution damping (issue 14): impacts on a wall and between equal
//! discs against the analytic Hertz solution, and the restitution against impact speed.

mod common;

use common::{disc, disc_mass, free_params, rel, R, RHO};
use dem2d_engine::*;

/// Young's modulus (Pa) and Poisson ratio of the test material.
const E: f64 = 1e8;
const NU: f64 = 0.3;

fn material(damping: Damping) -> Material {
    Material {
        name: "hertz".into(),
        density: RHO,
        k_n: 1.0, // not used by Hertz
        k_s: 1.0,
        friction: 0.5,
        cohesion: 0.0,
        damping,
    }
}

/// One Hertz material with restitution `e` (or none: no damping), calibrated for `no_tension`.
fn hertz_table(e: Option<f64>, no_tension: bool) -> MaterialTable {
    let model = MaterialModel {
        youngs_modulus: Some(E),
        poisson_ratio: Some(NU),
        restitution: e,
        ..MaterialModel::default()
    };
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        ..ModelChoice::default()
    };
    MaterialTable::with_models(
        vec![material(Damping::Ratio(0.0))],
        vec![model],
        choice,
        &[],
        no_tension,
    )
    .unwrap()
}

/// E* of two bodies of the test material: E / (2 (1 − ν²)).
fn e_star() -> f64 {
    E / (2.0 * (1.0 - NU * NU))
}

/// What one impact gave: largest overlap (m), largest normal force (N), contact duration (s),
/// speed after / speed before.
struct Impact {
    delta_max: f64,
    force_max: f64,
    duration: f64,
    restitution: f64,
}

/// A disc at `v` (m/s) onto a floor, or two equal discs at ±v/2 (`pair`).
fn impact(table: MaterialTable, v: f64, pair: bool, dt: f64, no_tension: bool) -> Impact {
    let params = Params {
        no_tension,
        ..free_params(dt)
    };
    let mut w = World::new(params, table).unwrap();
    let gap = 1e-6;
    if pair {
        w.add_disc(disc(Vec2::new(-R - gap, 0.0), Vec2::new(0.5 * v, 0.0), R))
            .unwrap();
        w.add_disc(disc(Vec2::new(R + gap, 0.0), Vec2::new(-0.5 * v, 0.0), R))
            .unwrap();
    } else {
        w.add_wall(Wall::fixed(
            "floor",
            Vec2::new(-1.0, 0.0),
            Vec2::new(1.0, 0.0),
            0,
        ))
        .unwrap();
        w.add_disc(disc(Vec2::new(0.0, R + gap), Vec2::new(0.0, -v), R))
            .unwrap();
    }
    assert!(w.general_path());
    let (mut delta_max, mut force_max, mut steps_in) = (0.0f64, 0.0f64, 0u64);
    let mut touched = false;
    for _ in 0..2_000_000 {
        w.step().unwrap();
        let p = w.particles();
        let overlap = if pair {
            2.0 * R - (p.position[1] - p.position[0]).length()
        } else {
            R - p.position[0].y
        };
        // The force of the step just taken was computed at the positions one step earlier.
        let force = if pair {
            w.pairs().state.first().map_or(0.0, |s| s.force.length())
        } else {
            w.wall_contacts()
                .state
                .first()
                .map_or(0.0, |s| s.force.length())
        };
        force_max = force_max.max(force);
        if overlap > 0.0 {
            touched = true;
            steps_in += 1;
            delta_max = delta_max.max(overlap);
        } else if touched {
            break;
        }
    }
    let p = w.particles();
    let v_after = if pair {
        (p.velocity[1].x - p.velocity[0].x).abs()
    } else {
        p.velocity[0].y
    };
    Impact {
        delta_max,
        force_max,
        duration: steps_in as f64 * dt,
        restitution: v_after / v,
    }
}

/// δ_max = (15 m* v² / (16 E* √R*))^{2/5}, F_max = 4/3 E* √R* δ_max^{3/2}, t = 2.9432 δ_max / v.
fn hertz_solution(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> (f64, f64, f64) {
    let delta = (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4);
    let force = 4.0 / 3.0 * e_star * r_eff.sqrt() * delta.powf(1.5);
    (delta, force, 2.9432 * delta / v)
}

#[test]
fn hertz_impact_on_a_wall_and_between_equal_discs_matches_the_analytic_solution() {
    let m = disc_mass(R);
    let v = 1.0;
    // Against a wall of the same material: m* = m, R* = R; between equal discs m/2, R/2.
    for (pair, m_eff, r_eff) in [(false, m, R), (true, 0.5 * m, 0.5 * R)] {
        let got = impact(hertz_table(None, false), v, pair, 2e-7, false);
        let (delta, force, duration) = hertz_solution(m_eff, r_eff, e_star(), v);
        // 1 %: a wrong E* mixing (E instead of E*: ×2.2 in stiffness) or R* moves δ_max by
        // > 20 %, a δ instead of δ^{3/2} changes the duration by far more.
        assert!(
            rel(got.delta_max, delta) < 0.01,
            "pair {pair}: δ_max {} vs {delta}",
            got.delta_max
        );
        assert!(
            rel(got.force_max, force) < 0.01,
            "pair {pair}: F_max {} vs {force}",
            got.force_max
        );
        assert!(
            rel(got.duration, duration) < 0.01,
            "pair {pair}: t_c {} vs {duration}",
            got.duration
        );
        // e = 1 without damping (energy conserved to the step's accuracy).
        assert!(
            (got.restitution - 1.0).abs() < 0.01,
            "pair {pair}: e {}",
            got.restitution
        );
    }
}

#[test]
fn restitution_is_the_given_value_and_flat_over_two_decades_of_speed() {
    for no_tension in [true, false] {
        for target in [0.5, 0.8] {
            let mut seen = Vec::new();
            for v in [0.05, 0.5, 5.0] {
                let got = impact(
                    hertz_table(Some(target), no_tension),
                    v,
                    false,
                    2e-7,
                    no_tension,
                );
                // 1 %: a linear-law ζ on the Hertz spring gives e off by several %, and a
                // damping not ∝ δ^{1/4} makes e drift by > 5 % over the two decades.
                assert!(
                    rel(got.restitution, target) < 0.01,
                    "clamp {no_tension}, e {target}, v {v}: {}",
                    got.restitution
                );
                seen.push(got.restitution);
            }
            let (lo, hi) = seen
                .iter()
                .fold((f64::MAX, 0.0f64), |(l, h), &e| (l.min(e), h.max(e)));
            assert!((hi - lo) / target < 0.01, "not flat: {seen:?}");
        }
    }
}

#[test]
fn a_time_step_above_the_hertz_critical_step_is_refused() {
    let mut w = World::new(free_params(1e-3), hertz_table(None, false)).unwrap();
    w.add_disc(disc(Vec2::ZERO, Vec2::ZERO, R)).unwrap();
    // S_n = 2E*a at a = R √(max_overlap_ratio), with E* of a disc on a wall and R* = R.
    let k = 2.0 * e_star() * R * Params::default().max_overlap_ratio.sqrt();
    let critical = 2.0 * (disc_mass(R) / k).sqrt();
    assert!(rel(w.critical_time_step().unwrap(), critical) < 1e-12);
    match w.step() {
        Err(EngineError::TimeStepTooLarge { critical: c, .. }) => {
            assert!(rel(c, critical) < 1e-12)
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}
