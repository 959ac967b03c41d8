//! The general sweep in blocks (issue 14): a Hertz–Mindlin bed with EPSD rolling resistance
//! gives the same bits on one and two threads (its cross pairs tasks of the blocks' region),
//! and the sweep compiled for the one pair class of a single material gives the bits of the
//! choice read per contact (the same discs split
//! between two materials with equal properties, which mix to the same coefficients) — also
//! when the discs do not roll but their contacts with the walls do (an `[[interactions]]`
//! override), where the compiled sweep adds only the walls' pure torques.

mod common;

use common::{state_bits, RHO};
use dem2d_engine::*;

/// 4500 discs (five chunks of the sweep, so two threads cut them into five blocks) of radius
/// 2 mm on a jittered lattice above the floor of a 0.5 m wide box; with `split`, every other
/// disc is of material 1, a copy of material 0 under another name; `wall_rolling`: the
/// discs' pairs with the walls (material 2) take that rolling model instead.
fn bed(
    threads: usize,
    split: bool,
    rolling: RollingModel,
    wall_rolling: Option<RollingModel>,
) -> World {
    let m = Material {
        name: "glass".into(),
        density: RHO,
        k_n: 1.0,
        k_s: 1.0,
        friction: 0.4,
        cohesion: 0.0,
        damping: Damping::Ratio(0.0),
    };
    let copy = Material {
        name: "glass2".into(),
        ..m.clone()
    };
    let wall = Material {
        name: "wall".into(),
        friction: 0.2,
        ..m.clone()
    };
    let model = MaterialModel {
        youngs_modulus: Some(5e7),
        poisson_ratio: Some(0.25),
        restitution: Some(0.6),
        rolling_friction: Some(0.1),
        ..MaterialModel::default()
    };
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        rolling,
        ..ModelChoice::default()
    };
    let overrides: Vec<Interaction> = [0, 1]
        .into_iter()
        .filter(|_| wall_rolling.is_some())
        .map(|mat| Interaction {
            materials: [mat, 2],
            rolling: wall_rolling,
            ..Interaction::default()
        })
        .collect();
    let table = MaterialTable::with_models(
        vec![m, copy, wall],
        vec![model; 3],
        choice,
        &overrides,
        true,
    )
    .unwrap();
    let params = Params {
        dt: 5e-6,
        threads,
        ..Params::default()
    };
    let mut w = World::new(params, table).unwrap();
    let (width, r) = (0.5, 0.002);
    for (p, q) in [
        ((0.0, 0.0), (width, 0.0)),
        ((0.0, 0.0), (0.0, 1.0)),
        ((width, 0.0), (width, 1.0)),
    ] {
        w.add_wall(Wall::fixed(
            "w",
            Vec2::new(p.0, p.1),
            Vec2::new(q.0, q.1),
            2,
        ))
        .unwrap();
    }
    let mut rng = Rng::seed_from_u64(3);
    for k in 0..4500 {
        let (i, j) = (k % 110, k / 110);
        let x = Vec2::new(
            0.006 + 0.0041 * i as f64 + rng.range(-4e-5, 4e-5),
            0.003 + 0.00405 * j as f64 + rng.range(-4e-5, 4e-5),
        );
        let mat = if split { k % 2 } else { 0 };
        w.add_disc(DiscInit {
            velocity: Vec2::new(rng.range(-0.1, 0.1), 0.0),
            ..DiscInit::at_rest(x, r, mat)
        })
        .unwrap();
    }
    w
}

#[test]
fn hertz_bed_is_the_same_on_one_and_two_threads_and_with_the_choice_per_contact() {
    let cases = [
        (RollingModel::Epsd, None),
        (RollingModel::None, None),
        (RollingModel::None, Some(RollingModel::ConstantTorque)),
    ];
    for (rolling, wall_rolling) in cases {
        let mut runs: Vec<World> = [(1, false), (2, false), (1, true), (2, true)]
            .into_iter()
            .map(|(t, split)| bed(t, split, rolling, wall_rolling))
            .collect();
        for step in 0..3000 {
            for w in &mut runs {
                if step % 500 == 0 {
                    w.step_with_summary().unwrap();
                } else {
                    w.step().unwrap();
                }
            }
        }
        let first = &runs[0];
        // The bed has formed: many contacts, some with a rolling spring loaded.
        let touching = first.pairs().state.iter().filter(|s| s.force != Vec2::ZERO);
        let touching = touching.count();
        assert!(touching > 300, "{rolling:?}: {touching} contacts");
        // The contacts' view reports the rolling torques of the last step.
        let (mut listed, mut with_torque) = (0usize, 0usize);
        first.for_each_contact(|c| {
            listed += 1;
            with_torque += (c.torque != 0.0) as usize;
        });
        assert!(listed > 300, "{listed}");
        // The floor's contacts: the rolling torque of the last step where the walls roll.
        let wc = first.wall_contacts();
        let wall_torques = wc.model.iter().filter(|h| h.torque != 0.0).count();
        if rolling == RollingModel::Epsd {
            assert!(first.pairs().model.iter().any(|h| h.slots[1] != 0.0));
            assert!(with_torque > listed / 10, "{with_torque} of {listed}");
        } else if wall_rolling.is_some() {
            // Only the walls' contacts (about 110 discs on the floor) have a pure torque.
            assert!(first.pairs().model.iter().all(|h| h.torque == 0.0));
            assert!(
                wall_torques > 20,
                "{wall_torques} wall contacts with a torque"
            );
        } else {
            assert_eq!(with_torque, 0);
            assert_eq!(wall_torques, 0);
        }
        for (k, w) in runs.iter().enumerate().skip(1) {
            let case = format!("{rolling:?}, walls {wall_rolling:?}, run {k}");
            // Two threads: every step's cross pairs were tasks of the blocks' region.
            let pipelined = if k % 2 == 1 { 3000 } else { 0 };
            assert_eq!(w.pipelined_sweeps(), pipelined, "{case}");
            assert_eq!(state_bits(first), state_bits(w), "{case}");
            assert_eq!(first.pairs().model, w.pairs().model, "{case}");
            assert_eq!(wc.model, w.wall_contacts().model, "{case}");
        }
    }
}
