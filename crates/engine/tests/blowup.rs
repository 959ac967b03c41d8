//! Each blow-up the engine diagnoses, provoked on purpose: the run stops with the right kind,
//! the disc involved and advice that names the fix.
use dem2d_engine::*;

fn material(k_n: f64) -> MaterialTable {
    MaterialTable::new(vec![Material {
        name: "m".into(),
        density: 2500.0,
        k_n,
        k_s: k_n,
        friction: 0.3,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    }])
    .unwrap()
}

fn run_until_error(w: &mut World, steps: usize) -> Diagnosis {
    for _ in 0..steps {
        if let Err(e) = w.step() {
            match e {
                EngineError::BlowUp(d) => return *d,
                other => panic!("expected a blow-up, got {other}"),
            }
        }
    }
    panic!("no blow-up in {steps} steps");
}

#[test]
fn non_finite_velocity_is_diagnosed_with_the_disc() {
    let mut w = World::new(Params::default(), material(1e5)).unwrap();
    w.add_disc(DiscInit::at_rest(Vec2::new(0.0, 0.0), 0.005, 0))
        .unwrap();
    let id = w
        .add_disc(DiscInit::at_rest(Vec2::new(0.1, 0.0), 0.005, 0))
        .unwrap();
    w.particles_mut().velocity[1].x = f64::NAN;
    let d = run_until_error(&mut w, 2);
    assert_eq!(d.kind, BlowUpKind::NonFinite);
    assert_eq!(d.disc_ids, vec![id]);
    assert!(d.to_string().contains("safety factor"), "{d}");
}

#[test]
fn runaway_overlap_between_soft_discs() {
    // k_n = 10 N/m: two discs meeting at 1 m/s overlap by v√(m_eff/k) ≈ 10 mm ≫ R/2.
    let params = Params {
        dt: 1e-5,
        gravity: Vec2::ZERO,
        ..Params::default()
    };
    let mut w = World::new(params, material(10.0)).unwrap();
    let r = 0.005;
    w.add_disc(DiscInit {
        velocity: Vec2::new(0.5, 0.0),
        ..DiscInit::at_rest(Vec2::new(-r, 0.0), r, 0)
    })
    .unwrap();
    w.add_disc(DiscInit {
        velocity: Vec2::new(-0.5, 0.0),
        ..DiscInit::at_rest(Vec2::new(r, 0.0), r, 0)
    })
    .unwrap();
    let d = run_until_error(&mut w, 100_000);
    assert_eq!(d.kind, BlowUpKind::Overlap);
    assert!(
        d.value > 0.5 && d.value < 0.6,
        "stopped as soon as the limit was passed: {}",
        d.value
    );
    assert!(d.advice.contains("k_n"), "{}", d.advice);
}

#[test]
fn disc_through_a_soft_wall() {
    // Overlap limit lifted so that only the side check can stop the run.
    let params = Params {
        dt: 1e-5,
        gravity: Vec2::ZERO,
        max_overlap_ratio: 100.0,
        ..Params::default()
    };
    let mut w = World::new(params, material(1.0)).unwrap();
    w.add_wall(Wall::fixed(
        "membrane",
        Vec2::new(0.0, -1.0),
        Vec2::new(0.0, 1.0),
        0,
    ))
    .unwrap();
    let id = w
        .add_disc(DiscInit {
            velocity: Vec2::new(1.0, 0.0),
            ..DiscInit::at_rest(Vec2::new(-0.006, 0.0), 0.005, 0)
        })
        .unwrap();
    let d = run_until_error(&mut w, 100_000);
    assert_eq!(d.kind, BlowUpKind::ThroughWall);
    assert_eq!(d.disc_ids, vec![id]);
    assert!(
        d.positions[0].x > 0.0 && d.positions[0].x < 2e-5,
        "caught on crossing: {:?}",
        d.positions
    );
    assert!(d.advice.contains("membrane"), "{}", d.advice);
}

#[test]
fn disc_too_fast_for_the_time_step() {
    // 300 m/s × 1e-5 s = 3 mm per step > R/2 = 2.5 mm.
    let params = Params {
        dt: 1e-5,
        gravity: Vec2::ZERO,
        ..Params::default()
    };
    let mut w = World::new(params, material(1e5)).unwrap();
    w.add_disc(DiscInit {
        velocity: Vec2::new(300.0, 0.0),
        ..DiscInit::at_rest(Vec2::ZERO, 0.005, 0)
    })
    .unwrap();
    let d = run_until_error(&mut w, 2);
    assert_eq!(d.kind, BlowUpKind::TooFast);
    assert!(
        (d.value - 0.6).abs() < 1e-9,
        "3 mm / 5 mm = 0.6, got {}",
        d.value
    );
}

#[test]
fn disc_outside_the_domain() {
    let domain = Aabb::from_corners(Vec2::new(-0.1, -0.1), Vec2::new(0.1, 0.1));
    let params = Params {
        dt: 1e-5,
        domain: Some(domain),
        ..Params::default()
    };
    let mut w = World::new(params, material(1e5)).unwrap();
    // A resting row far from the domain's edge, and one disc falling out of it, so that the
    // escape is found by looking at each disc (the box of the discs grown by their largest
    // displacement crosses the edge) and at the first step the disc is out.
    for k in 0..50 {
        let x = Vec2::new(-0.05 + 0.002 * k as f64, 0.05);
        w.add_disc(DiscInit::at_rest(x, 0.0005, 0)).unwrap();
    }
    w.add_disc(DiscInit::at_rest(Vec2::new(0.0, -0.0995), 0.005, 0))
        .unwrap();
    let lowest = |w: &World| {
        w.particles()
            .position
            .iter()
            .map(|x| x.y)
            .fold(1.0, f64::min)
    };
    let (d, y_before) = loop {
        let y_before = lowest(&w);
        match w.step() {
            Ok(()) => assert!(w.step_count() < 100_000, "no blow-up"),
            Err(EngineError::BlowUp(d)) => break (*d, y_before),
            Err(e) => panic!("expected a blow-up, got {e}"),
        }
    };
    assert_eq!(d.kind, BlowUpKind::OutsideDomain);
    assert!(d.positions[0].y < -0.1, "{:?}", d.positions);
    // Caught at the step that took it out: before that step it was inside.
    assert!(y_before >= -0.1, "{y_before}");
}

#[test]
fn energy_rising_when_the_time_step_is_unstable() {
    // Δt = 0.99 Δt_critical on a packed column: the contact springs (m_eff = m/2, several per
    // disc) are beyond the stability limit, so the energy grows without bound.
    let mut probe = World::new(Params::default(), material(1e5)).unwrap();
    probe
        .add_disc(DiscInit::at_rest(Vec2::ZERO, 0.005, 0))
        .unwrap();
    let dt = 0.99 * probe.critical_time_step().unwrap();
    let params = Params {
        dt,
        max_overlap_ratio: 1e9,
        ..Params::default()
    };
    let mut w = World::new(params, material(1e5)).unwrap();
    w.add_wall(Wall::fixed(
        "floor",
        Vec2::new(-1.0, 0.0),
        Vec2::new(1.0, 0.0),
        0,
    ))
    .unwrap();
    for k in 0..20 {
        w.add_disc(DiscInit::at_rest(
            Vec2::new(0.0, 0.005 + 0.00999 * k as f64),
            0.005,
            0,
        ))
        .unwrap();
    }
    let mut watch = EnergyWatch::new(0.05);
    for _ in 0..10_000 {
        let s = match w.step_with_summary() {
            Ok(s) => s,
            Err(e) => panic!("the engine's own checks fired first: {e}"),
        };
        if let Err(d) = watch.check(&w, &s) {
            assert_eq!(d.kind, BlowUpKind::EnergyRising);
            assert!(d.advice.contains("safety factor"), "{}", d.advice);
            return;
        }
    }
    panic!("the energy watch never fired");
}

#[test]
fn energy_watch_is_quiet_on_a_stable_damped_run() {
    let params = Params {
        dt: 1e-5,
        ..Params::default()
    };
    let mut w = World::new(params, material(1e5)).unwrap();
    w.add_wall(Wall::fixed(
        "floor",
        Vec2::new(-1.0, 0.0),
        Vec2::new(1.0, 0.0),
        0,
    ))
    .unwrap();
    for k in 0..20 {
        w.add_disc(DiscInit::at_rest(
            Vec2::new(0.0003 * k as f64, 0.006 + 0.011 * k as f64),
            0.005,
            0,
        ))
        .unwrap();
    }
    let mut watch = EnergyWatch::new(0.05);
    for _ in 0..20_000 {
        let s = w.step_with_summary().unwrap();
        watch.check(&w, &s).unwrap();
    }
}
