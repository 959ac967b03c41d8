//! Changes between steps (`World::set_velocities`, `add_discs`, `remove_discs`,
//! `set_external_forces`): against the leapfrog's exact solution under a constant force, and
//! for what they must leave alone (neighbour lists, a refused change, other discs' history).
use dem2d_engine::*;

fn glass() -> MaterialTable {
    MaterialTable::new(vec![Material {
        name: "glass".into(),
        density: 2500.0,
        k_n: 1e5,
        k_s: 1e5,
        friction: 0.5,
        cohesion: 0.0,
        damping: Damping::Ratio(0.1),
    }])
    .unwrap()
}

fn params(gravity: Vec2) -> Params {
    Params {
        gravity,
        broad_phase: BroadPhase::VerletCells { skin: None },
        ..Params::default()
    }
}

/// A pile of discs settling on a floor: contacts with tangential history.
fn pile() -> World {
    let mut w = World::new(params(Vec2::new(0.0, -9.81)), glass()).unwrap();
    w.add_wall(Wall::fixed(
        "floor",
        Vec2::new(-1.0, 0.0),
        Vec2::new(1.0, 0.0),
        0,
    ))
    .unwrap();
    for k in 0..40 {
        let (i, j) = (k % 10, k / 10);
        let x = Vec2::new(
            -0.05 + 0.0101 * i as f64 + 0.003 * (j % 2) as f64,
            0.005 + 0.0099 * j as f64,
        );
        w.add_disc(DiscInit::at_rest(x, 0.005, 0)).unwrap();
    }
    for _ in 0..3000 {
        w.step().unwrap();
    }
    w
}

#[test]
fn a_constant_force_from_rest_gives_f_t2_over_2m() {
    // No gravity, no contacts: one disc under F and a torque T. The leapfrog holds velocities
    // at half steps; "at rest at t = 0" is v(−Δt/2) = −a Δt/2, and then x_n = a (nΔt)²/2
    // exactly (up to rounding), as θ_n = (T/I)(nΔt)²/2.
    let mut w = World::new(params(Vec2::ZERO), glass()).unwrap();
    let id = w.add_disc(DiscInit::at_rest(Vec2::ZERO, 0.01, 0)).unwrap();
    let (m, inv_i) = (w.particles().mass[0], w.particles().inv_inertia[0]);
    let (f, torque) = (Vec2::new(2e-3, -5e-4), 3e-6);
    let dt = w.params().dt;
    let a = f / m;
    let alpha = torque * inv_i;
    w.set_velocities(&[-0.5 * dt * a]).unwrap();
    w.set_spins(&[-0.5 * dt * alpha]).unwrap();
    w.set_external_forces(&[f], Some(&[torque])).unwrap();
    assert_eq!(w.external_force(id), (f, torque));
    let n = 20_000;
    for _ in 0..n {
        w.step().unwrap();
    }
    let t = w.time();
    let want = 0.5 * a * t * t;
    let x = w.particles().position[0];
    for (got, want) in [
        (x.x, want.x),
        (x.y, want.y),
        (w.particles().theta[0], 0.5 * alpha * t * t),
    ] {
        assert!(
            ((got - want) / want).abs() < 1e-9,
            "got {got:e}, want {want:e} at t = {t} s"
        );
    }
    // Cleared: the disc coasts at its last velocity.
    w.clear_external_forces();
    assert!(!w.has_external_forces());
    let v = w.particles().velocity[0];
    w.step().unwrap();
    assert_eq!(w.particles().velocity[0], v);
}

#[test]
fn external_forces_follow_their_disc_by_id() {
    // Two free discs; the force is on the second. After the first is removed (the second
    // becomes index 0), the force still acts on it, and not on a disc added later.
    let mut w = World::new(params(Vec2::ZERO), glass()).unwrap();
    let a = w
        .add_disc(DiscInit::at_rest(Vec2::new(0.0, 0.0), 0.01, 0))
        .unwrap();
    let b = w
        .add_disc(DiscInit::at_rest(Vec2::new(0.1, 0.0), 0.01, 0))
        .unwrap();
    w.set_external_forces(&[Vec2::ZERO, Vec2::new(1e-3, 0.0)], None)
        .unwrap();
    w.step().unwrap();
    assert_eq!(w.remove_discs(&[a]).unwrap(), 1);
    let c = w
        .add_discs(&[DiscInit::at_rest(Vec2::new(0.5, 0.0), 0.01, 0)], 1e-3)
        .unwrap()[0];
    let v0 = w.particles().velocity[0].x;
    w.step().unwrap();
    let p = w.particles();
    assert_eq!(p.id[0], b);
    let dv = Vec2::new(1e-3, 0.0).x * w.params().dt / p.mass[0];
    assert!((p.velocity[0].x - v0 - dv).abs() < 1e-15 * dv.max(1.0));
    assert_eq!(p.id[1], c);
    assert_eq!(p.velocity[1], Vec2::ZERO);
}

#[test]
fn setting_velocities_does_not_rebuild_the_neighbour_lists() {
    let mut w = pile();
    w.step().unwrap();
    let builds = w.builds();
    let v: Vec<Vec2> = w.particles().velocity.iter().map(|&v| v * 0.5).collect();
    w.set_velocities(&v).unwrap();
    let omega = vec![0.0; w.particles().len()];
    w.set_spins(&omega).unwrap();
    w.step().unwrap();
    assert_eq!(w.builds(), builds, "a rebuild after setting velocities");
    // Refusals change nothing.
    let h = w.state_hash();
    assert!(w.set_velocities(&v[1..]).is_err());
    let mut bad = v.clone();
    bad[3].y = f64::NAN;
    assert!(w.set_velocities(&bad).is_err());
    assert!(w.set_spins(&[1.0]).is_err());
    assert_eq!(w.state_hash(), h);
}

#[test]
fn add_discs_refuses_overlaps_and_changes_nothing() {
    let mut w = pile();
    let h = w.state_hash();
    let n = w.particles().len();
    let top = {
        let p = w.particles();
        (0..p.len())
            .max_by(|&i, &j| p.position[i].y.total_cmp(&p.position[j].y))
            .unwrap()
    };
    let x0 = w.particles().position[top];
    let r = 0.005;
    // Far above the pile: fine alone, but with a second one overlapping the top disc the
    // whole call is refused.
    let free = DiscInit::at_rest(Vec2::new(0.0, 0.5), r, 0);
    let on_disc = DiscInit::at_rest(x0 + Vec2::new(1.5 * r, 0.0), r, 0);
    let e = w.add_discs(&[free, on_disc], 1e-3).unwrap_err();
    assert!(e.to_string().contains("new disc 1"), "{e}");
    // Two new discs on each other, and one through the floor.
    let twin = DiscInit::at_rest(Vec2::new(0.003, 0.5), r, 0);
    assert!(w.add_discs(&[free, twin], 1e-3).is_err());
    let low = DiscInit::at_rest(Vec2::new(0.5, 0.002), r, 0);
    let e = w.add_discs(&[low], 1e-3).unwrap_err();
    assert!(e.to_string().contains("floor"), "{e}");
    assert_eq!(w.particles().len(), n);
    assert_eq!(w.state_hash(), h);
    // Touching the top disc from above within the tolerance is accepted (overlap 1e-4 of
    // the radius).
    let touching = DiscInit::at_rest(x0 + Vec2::new(0.0, 2.0 * r * (1.0 - 0.5e-4)), r, 0);
    let ids = w.add_discs(&[free, touching], 1e-3).unwrap();
    assert_eq!(ids.len(), 2);
    assert_eq!(w.particles().len(), n + 2);
    w.step().unwrap();
}

#[test]
fn removing_discs_keeps_the_others_history() {
    // Removing discs by id must give the state a sink would: compare with a copy of the world
    // whose sink takes the top row of the pile (rows are 1 cm apart; the discs move less).
    let mut a = pile();
    let region = Aabb {
        min: Vec2::new(-1.0, 0.03),
        max: Vec2::new(1.0, 1.0),
    };
    let mut b = World::from_state(a.to_state()).unwrap();
    b.add_sink(Sink {
        name: "top".into(),
        region,
        removed: 0,
        mass_removed: 0.0,
    });
    // The sink acts at the end of a step: step both, then remove from `a` by id.
    a.step().unwrap();
    b.step().unwrap();
    let p = a.particles();
    let ids: Vec<u32> = (0..p.len())
        .filter(|&i| region.contains(p.position[i]))
        .map(|i| p.id[i])
        .collect();
    assert_eq!(ids.len(), 10, "{ids:?}");
    let n = p.len();
    assert!(a.remove_discs(&[10_000]).is_err(), "unknown id accepted");
    assert_eq!(
        a.particles().len(),
        n,
        "a refused removal removed something"
    );
    let mut twice = ids.clone();
    twice.push(ids[0]);
    assert_eq!(a.remove_discs(&twice).unwrap(), 10);
    assert_eq!(a.particles().len(), b.particles().len());
    assert_eq!(a.particles().id, b.particles().id);
    for _ in 0..500 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(a.particles().position, b.particles().position);
    assert_eq!(a.particles().velocity, b.particles().velocity);
    // The remaining contacts kept their friction history.
    assert!(a.pairs().state.iter().any(|s| s.f_s != 0.0));
}
