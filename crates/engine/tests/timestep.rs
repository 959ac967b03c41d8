//! A Δt above Δt_critical = 2√(m_min/k_max) (P35) is refused with
//! [`EngineError::TimeStepTooLarge`], whose message contains the critical value as it prints it;
//! a Δt below is accepted.
//!
//! The expected Δt_critical is computed here from the definition: m_min is the smallest disc
//! mass, k_max the largest of k_n and k_s over the material pairs (here k_s = 1.5 k_n, so taking
//! k_n by mistake is off by 22 %; taking the largest mass, 2.25× the smallest, off by 50 %; a
//! missing factor 2 off by 50 %). Checking 1.01 and 0.99 of the expected value pins it to 1 %
//! from both sides. The critical value must also cover discs a source will insert, and be
//! re-checked when a smaller disc is added after the run started.

mod common;
use common::*;
use dem2d_engine::*;

fn materials() -> MaterialTable {
    MaterialTable::new(vec![Material {
        k_s: 1.5 * K_N,
        ..material(0.1, 0.45, 0.0)
    }])
    .unwrap()
}

/// Δt_critical for the smallest radius `r_min`, from (P35) with k = max(k_n, k_s).
fn expected_critical(r_min: f64) -> f64 {
    2.0 * (disc_mass(r_min) / (1.5 * K_N)).sqrt()
}

fn world_with(dt: f64, radii: &[f64]) -> World {
    let params = Params {
        dt,
        gravity: Vec2::new(0.0, -9.81),
        ..Params::default()
    };
    let mut world = World::new(params, materials()).unwrap();
    for (k, &r) in radii.iter().enumerate() {
        world
            .add_disc(DiscInit::at_rest(Vec2::new(k as f64 * 0.1, 0.0), r, 0))
            .unwrap();
    }
    world
}

#[test]
fn too_large_time_step_is_refused_with_the_critical_value() {
    let radii = [0.006, 0.004, 0.005];
    let crit = expected_critical(0.004);
    let mut world = world_with(1.01 * crit, &radii);
    let err = world.step().unwrap_err();
    let msg = err.to_string();
    println!("expected Δt_critical = {crit:.6e} s; message: {msg}");
    match err {
        EngineError::TimeStepTooLarge { dt, critical } => {
            assert_eq!(dt, 1.01 * crit);
            assert!(rel(critical, crit) < 1e-12, "critical {critical} vs {crit}");
            assert!(
                msg.contains(&format!("{critical:.6e}")),
                "the message does not contain Δt_critical = {critical:.6e}: {msg}"
            );
            assert!(msg.contains(&format!("{crit:.6e}")));
        }
        other => panic!("expected TimeStepTooLarge, got {other:?}"),
    }
    assert_eq!(world.step_count(), 0, "a refused step must not advance");
    assert!(rel(world.critical_time_step().unwrap(), crit) < 1e-12);

    let mut ok = world_with(0.99 * crit, &radii);
    for _ in 0..10 {
        ok.step().unwrap();
    }
    assert_eq!(ok.step_count(), 10);
}

#[test]
fn a_smaller_disc_added_later_is_checked() {
    let crit_big = expected_critical(0.005);
    let dt = 0.9 * crit_big;
    let mut world = world_with(dt, &[0.005]);
    world.step().unwrap();
    // A disc half the radius has a quarter of the mass: Δt_critical halves, below dt.
    world
        .add_disc(DiscInit::at_rest(Vec2::new(1.0, 0.0), 0.0025, 0))
        .unwrap();
    match world.step() {
        Err(EngineError::TimeStepTooLarge { critical, .. }) => {
            assert!(rel(critical, expected_critical(0.0025)) < 1e-12)
        }
        other => panic!("expected TimeStepTooLarge, got {other:?}"),
    }
}

#[test]
fn sources_smallest_disc_counts() {
    let crit_big = expected_critical(0.005);
    let mut world = world_with(0.9 * crit_big, &[0.005]);
    world
        .add_source(Source {
            name: "inlet".into(),
            region: Aabb::from_corners(Vec2::new(0.5, 0.5), Vec2::new(0.6, 0.6)),
            rate: 10.0,
            initial: 0,
            start: 0.0,
            end: f64::INFINITY,
            max_count: None,
            velocity: Vec2::ZERO,
            omega: 0.0,
            size: SizeDistribution::Uniform {
                min: 0.0025,
                max: 0.005,
            },
            material: 0,
            attempts: 10,
            seed: 1,
        })
        .unwrap();
    let crit = expected_critical(0.0025);
    assert!(rel(world.critical_time_step().unwrap(), crit) < 1e-12);
    assert!(matches!(
        world.step(),
        Err(EngineError::TimeStepTooLarge { .. })
    ));
}
