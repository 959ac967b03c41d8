//! Item 2 of issue 13 for curved walls: circular arcs and rotating drums.
//!
//! - A single frictional disc released at the bottom of a drum of radius R_d turning at ω ends
//!   rolling on the moving wall without slip: its centre still, its spin ω_d = ω R_d / R (the
//!   contact point moving with the wall, ω × r there). Global damping α (the paper's form, on
//!   translation and spin) damps the rolling pendulum's swing; holding the spin against it
//!   takes a torque α I ω_d, i.e. a tangential force F = α I ω_d / R, which the disc balances
//!   by sitting up the wall at sin θ = F / (m g). The drum's wall force is then the disc's
//!   weight (the disc's centre at rest: no damping force on it), asserted within 1e-6.
//! - A disc touching an arc gets the same force as against the straight wall tangent to the
//!   arc at the contact point, at the same overlap and velocities (1e-12 relative).
//! - A disc on the wrong side of a one-sided arc stops the run (a disc through a wall).
//! - A disc driven by a drum comes back to where it started after one revolution (1e-12).

mod common;
use common::*;
use dem2d_engine::*;
use std::f64::consts::TAU;

/// A drum of radius `rd` about `c`, turning at `omega`, touched from inside.
fn drum(c: Vec2, rd: f64, omega: f64) -> Wall {
    let arc = Arc {
        centre: c,
        radius: rd,
        start: 0.0,
        span: TAU,
        side: ArcSide::Inside,
    };
    let motion = WallMotion::Rotation {
        centre: c,
        omega,
        translation: Box::new(WallMotion::Fixed),
    };
    Wall::arc("drum", arc, 0, motion)
}

#[test]
fn a_disc_in_a_turning_drum_rolls_at_the_bottom_without_slip() {
    let (rd, omega, alpha, g) = (0.1, 0.5, 10.0, 9.81);
    let dt = 1e-5;
    let params = Params {
        gravity: Vec2::new(0.0, -g),
        global_damping: alpha,
        ..free_params(dt)
    };
    let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
    let c = Vec2::ZERO;
    world.add_wall(drum(c, rd, omega)).unwrap();
    // Released at rest at the bottom, just touching.
    let m = disc_mass(R);
    world
        .add_disc(disc(Vec2::new(0.0, -(rd - R)), Vec2::ZERO, R))
        .unwrap();
    // 4 s: the swing (period ≈ 0.76 s) decays as exp(−αt/2) or faster.
    for _ in 0..400_000 {
        world.step().unwrap();
    }
    let p = world.particles();
    let (x, v, w) = (p.position[0], p.velocity[0], p.omega[0]);
    let u = omega * rd; // the wall's speed
    let spin = omega * rd / R;
    assert!(
        (w - spin).abs() < 1e-2 * spin,
        "spin {w} rad/s against ω R_d / R = {spin} rad/s"
    );
    assert!(v.length() < 1e-6 * u, "centre moving at {v} m/s");
    // Rolling without slip: the disc's contact point moves with the wall there, ω × r.
    let e = (x - c).normalize();
    let contact = x + e * R;
    let v_disc = v + w * (e * R).perp();
    let v_wall = omega * (contact - c).perp();
    assert!(
        (v_disc - v_wall).length() < 1e-3 * u,
        "contact point {v_disc} against the wall's {v_wall}"
    );
    // At the bottom, up the wall by sin θ = α I ω_d / (R m g) = α ω_d R / (2 g).
    let inertia = 0.5 * m * R * R;
    let sin_theta = alpha * inertia * w / (R * m * g);
    let theta = (x.x / (x - c).length()).asin();
    assert!(x.y < 0.0 && theta > 0.0, "{x}");
    assert!(
        (theta - sin_theta.asin()).abs() < 1e-2 * sin_theta.asin(),
        "θ = {theta} rad against {}",
        sin_theta.asin()
    );
    // The drum carries the disc's weight.
    let f = world.walls().force[0];
    let weight = Vec2::new(0.0, -m * g);
    assert!(
        (f - weight).length() < 1e-6 * m * g,
        "drum force {f} N against the weight {weight} N"
    );
    // Its torque about the centre: the disc pushes back on the wall with the tangential force
    // F = α I ω_d / R at arm R_d, against the turn: τ = −F R_d.
    let torque = world.walls().torque[0];
    let want = -alpha * inertia * w / R * rd;
    assert!(
        (torque - want).abs() < 1e-3 * want.abs(),
        "drum torque {torque} N·m against {want} N·m"
    );
}

#[test]
fn an_arc_pushes_as_its_tangent_wall_at_the_same_overlap() {
    // One step from the same overlap δ, normal and velocities: the law sees the same contact,
    // so the forces agree to round-off. Inside and outside, whole circles and a partial arc,
    // the contact point anywhere on the circle.
    // The overlap is a difference of lengths of the order of the coordinates: a centre at the
    // origin and δ = 1e-4 m keep its round-off near 1e-13 of δ.
    let c = Vec2::ZERO;
    let delta = 1e-4;
    let (v, w) = (Vec2::new(-0.02, 0.004), -3.0);
    for (side, rd, ang, span) in [
        (ArcSide::Inside, 0.1, -0.927, TAU),
        (ArcSide::Outside, 0.05, 0.7, TAU),
        (ArcSide::Inside, 0.2, 2.5, 1.0),
        (ArcSide::Outside, 0.03, -2.9, 0.5),
    ] {
        let u = Vec2::new(f64::cos(ang), f64::sin(ang));
        // The disc's centre R − δ from the circle, on the touched side.
        let l = match side {
            ArcSide::Inside => rd - (R - delta),
            ArcSide::Outside => rd + (R - delta),
        };
        let x = c + u * l;
        let arc = Arc {
            centre: c,
            radius: rd,
            start: ang - 0.5 * span,
            span,
            side,
        };
        let touch = c + u * rd;
        let t = u.perp() * 0.05;
        let run = |wall: Wall| {
            let params = Params {
                gravity: Vec2::new(0.0, -9.81),
                ..free_params(1e-5)
            };
            let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
            world.add_wall(wall).unwrap();
            world
                .add_disc(DiscInit {
                    position: x,
                    velocity: v,
                    omega: w,
                    radius: R,
                    material: 0,
                })
                .unwrap();
            world.step().unwrap();
            let p = world.particles();
            (world.walls().force[0], p.velocity[0], p.omega[0])
        };
        let (fa, va, wa) = run(Wall::arc("arc", arc, 0, WallMotion::Fixed));
        let (fs, vs, ws) = run(Wall::fixed("line", touch - t, touch + t, 0));
        // k_n δ = 10 N, with the dashpots' share.
        assert!((fa.length() - 10.0).abs() < 3.0, "{fa}");
        assert!(
            (fa - fs).length() < 1e-12 * fs.length(),
            "{side:?}: arc {fa} N against tangent wall {fs} N"
        );
        assert!((va - vs).length() < 1e-12 * vs.length(), "{va} {vs}");
        assert!((wa - ws).abs() < 1e-12 * ws.abs(), "{wa} {ws}");
    }
}

#[test]
fn a_disc_through_a_one_sided_arc_stops_the_run() {
    let mut world = World::new(free_params(1e-5), table(0.3, 0.5, 0.0)).unwrap();
    world.add_wall(drum(Vec2::ZERO, 0.1, 0.0)).unwrap();
    // Centre just outside the drum, touching its wall from the wrong side.
    world
        .add_disc(disc(Vec2::new(0.1 + 0.5 * R, 0.0), Vec2::ZERO, R))
        .unwrap();
    let err = world.step().unwrap_err();
    match err {
        EngineError::BlowUp(d) => {
            assert_eq!(d.kind, BlowUpKind::ThroughWall, "{d:?}");
        }
        e => panic!("expected a diagnosis, got {e}"),
    }
}

#[test]
fn a_disc_driven_by_a_drum_is_back_after_one_revolution() {
    let dt = 1e-5;
    let steps = 20_000u64;
    let omega = TAU / (steps as f64 * dt);
    let params = Params {
        gravity: Vec2::new(0.0, -9.81),
        ..free_params(dt)
    };
    let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
    let c = Vec2::new(0.02, 0.01);
    let rd = 0.1;
    let k = world.add_wall(drum(c, rd, omega)).unwrap();
    let starts: Vec<Vec2> = (0..12)
        .map(|j| {
            let a = TAU * j as f64 / 12.0;
            c + rd * Vec2::new(a.cos(), a.sin())
        })
        .collect();
    for &x in &starts {
        world
            .add_driven_disc(DiscInit::at_rest(x, 0.004, 0), k)
            .unwrap();
    }
    // A free disc inside, falling onto the lining.
    world
        .add_disc(disc(c + Vec2::new(0.0, -0.05), Vec2::ZERO, R))
        .unwrap();
    let mut quarter = None;
    for s in 1..=steps {
        world.step().unwrap();
        if s == steps / 4 {
            quarter = Some(world.particles().position[0]);
        }
    }
    let p = world.particles();
    for (j, &x) in starts.iter().enumerate() {
        let i = p.id.iter().position(|&id| id == j as u32).unwrap();
        assert!(
            (p.position[i] - x).length() < 1e-12 * rd,
            "lining disc {j} at {} after one revolution, started at {x}",
            p.position[i]
        );
        assert!((p.omega[i] - omega).abs() < 1e-12 * omega);
    }
    // A quarter turn on, the first (started at angle 0) stood at 90°, to round-off.
    let q = quarter.unwrap();
    assert!((q - (c + Vec2::new(0.0, rd))).length() < 1e-12 * rd, "{q}");
}

/// A drum full of discs (more than two chunks of the wall build, so that its rows are found on
/// both threads) steps to the same bits on one and two threads, with the same wall candidates,
/// sides and histories at every rebuild (the linked-list broad phase rebuilds every step).
#[test]
fn a_full_drum_is_the_same_on_one_and_two_threads() {
    let (rd, dt) = (0.55, 2e-5);
    let run = |threads: usize| {
        let params = Params {
            // Strong gravity: the lower half of the ring stays pressed against the rim.
            gravity: Vec2::new(0.0, -1000.0),
            threads,
            ..free_params(dt)
        };
        let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
        world.add_wall(drum(Vec2::ZERO, rd, 2.0)).unwrap();
        // A hexagonal lattice 1.1 d apart filling the drum, and a ring of discs against its
        // rim pressed into it by 0.005 R (so that the turning wall drags them from the start),
        // added among the lattice's so that every chunk of the wall build has candidates.
        let a = 2.2 * R;
        let rows = (2.0 * rd / (a * 0.866)) as i32;
        let mut lattice = Vec::new();
        for r in -rows / 2..=rows / 2 {
            let y = r as f64 * a * 0.866;
            let shift = if r % 2 == 0 { 0.0 } else { 0.5 * a };
            for c in -(rd / a) as i32 - 1..=(rd / a) as i32 + 1 {
                let x = c as f64 * a + shift;
                if (x * x + y * y).sqrt() < rd - 3.5 * R {
                    lattice.push(Vec2::new(x, y));
                }
            }
        }
        let ring = rd - 0.995 * R;
        let k = (TAU * ring / a) as usize;
        let mut rim = (0..k).map(|m| {
            let phi = TAU * m as f64 / k as f64;
            Vec2::new(ring * phi.cos(), ring * phi.sin())
        });
        let every = lattice.len() / k;
        for (l, &x) in lattice.iter().enumerate() {
            if l % every == 0 {
                if let Some(x) = rim.next() {
                    world.add_disc(disc(x, Vec2::ZERO, R)).unwrap();
                }
            }
            world.add_disc(disc(x, Vec2::ZERO, R)).unwrap();
        }
        for x in rim {
            world.add_disc(disc(x, Vec2::ZERO, R)).unwrap();
        }
        for _ in 0..300 {
            world.step().unwrap();
        }
        let wc = world.wall_contacts();
        let lists = (
            wc.first.clone(),
            wc.wall.clone(),
            wc.disc.clone(),
            wc.side.clone(),
            wc.state.iter().map(|s| s.f_s.to_bits()).collect::<Vec<_>>(),
        );
        (
            world.particles().len(),
            state_bits(&world),
            lists,
            world.builds(),
        )
    };
    let (n, bits_1, lists_1, builds) = run(1);
    assert!(
        n > 8192,
        "{n} discs: the wall build must have more than two chunks"
    );
    assert!(builds >= 300, "{builds} builds");
    let touching = lists_1.4.iter().filter(|&&f| f != 0).count();
    assert!(touching > 50, "{touching} wall contacts with history");
    let (_, bits_2, lists_2, _) = run(2);
    assert!(bits_1 == bits_2, "the discs differ on two threads");
    assert!(
        lists_1 == lists_2,
        "the wall candidates differ on two threads"
    );
}
