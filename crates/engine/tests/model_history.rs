//! Contact models in a packing (issue 14): every history slot survives a forced neighbour
//! rebuild bit for bit, and the general sweep run with the linear law gives the fast sweep's
//! bits.

mod common;

use common::{add_box, material, state_bits, R, RHO};
use dem2d_engine::*;
use std::collections::HashMap;

/// 60 discs of radius R on a square lattice falling into a 0.1 m box, alternating in radius
/// (R, 0.8 R) so that no special case of the sweep applies.
fn pack(w: &mut World) {
    add_box(w, 0.1, 0.2);
    for k in 0..60 {
        let (i, j) = (k % 8, k / 8);
        let r = if k % 2 == 0 { R } else { 0.8 * R };
        let x = Vec2::new(0.008 + 0.0115 * i as f64, 0.006 + 0.0112 * j as f64);
        let v = Vec2::new(0.05 * ((k * 7 % 5) as f64 - 2.0), 0.0);
        w.add_disc(DiscInit {
            position: x,
            velocity: v,
            omega: 0.0,
            radius: r,
            material: 0,
        })
        .unwrap();
    }
}

fn hertz_world() -> World {
    let m = Material {
        name: "wet".into(),
        density: RHO,
        k_n: 1.0,
        k_s: 1.0,
        friction: 0.4,
        cohesion: 0.0,
        damping: Damping::Ratio(0.0),
    };
    let model = MaterialModel {
        youngs_modulus: Some(1e7),
        poisson_ratio: Some(0.3),
        restitution: Some(0.5),
        rolling_friction: Some(0.1),
        liquid_volume: Some(1e-10),
        surface_tension: Some(0.072),
        ..MaterialModel::default()
    };
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        rolling: RollingModel::Epsd,
        adhesion: AdhesionModel::Capillary,
    };
    let table = MaterialTable::with_models(vec![m], vec![model], choice, &[], true).unwrap();
    let params = Params {
        dt: 2e-6,
        ..Params::default()
    };
    let mut w = World::new(params, table).unwrap();
    pack(&mut w);
    w
}

/// Every disc–disc candidate's tangential spring and slots, keyed by the discs' ids.
fn slots(w: &World) -> HashMap<(u32, u32), (u64, [u64; 4])> {
    let (p, l) = (w.particles(), w.pairs());
    let mut out = HashMap::new();
    for i in 0..l.discs() {
        for k in l.row(i) {
            let j = l.j[k] as usize;
            let h = l.model[k].slots.map(f64::to_bits);
            if l.state[k].f_s != 0.0 || h.iter().any(|&b| b != 0) {
                let key = (p.id[i].min(p.id[j]), p.id[i].max(p.id[j]));
                out.insert(key, (l.state[k].f_s.to_bits(), h));
            }
        }
    }
    out
}

#[test]
fn every_history_slot_is_bit_identical_across_a_forced_rebuild() {
    let (mut a, mut b) = (hertz_world(), hertz_world());
    for _ in 0..15_000 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let before = slots(&b);
    // Every kind of slot is in use: Mindlin radius, rolling spring, bridge bond.
    for s in 0..3 {
        assert!(before.values().any(|h| h.1[s] != 0), "slot {s} unused");
    }
    let builds = b.builds();
    b.particles_mut(); // forces a rebuild at the next step
    for _ in 0..200 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert!(b.builds() > builds);
    assert_eq!(slots(&a), slots(&b), "history changed by the rebuild");
    assert_eq!(state_bits(&a), state_bits(&b));
}

/// An empty world of the paper's linear law, Δt = 1e-5 s.
fn linear_world() -> World {
    let params = Params {
        dt: 1e-5,
        ..Params::default()
    };
    World::new(
        params,
        MaterialTable::new(vec![material(0.3, 0.5, 0.01)]).unwrap(),
    )
    .unwrap()
}

#[test]
fn the_general_sweep_gives_the_fast_sweeps_bits_for_the_linear_law() {
    let make = |general: bool, mono: bool| {
        let mut w = linear_world();
        if mono {
            add_box(&mut w, 0.1, 0.2);
            for k in 0..60 {
                let x = Vec2::new(
                    0.008 + 0.0115 * (k % 8) as f64,
                    0.006 + 0.0112 * (k / 8) as f64,
                );
                w.add_disc(DiscInit::at_rest(x, R, 0)).unwrap();
            }
        } else {
            pack(&mut w);
        }
        w.set_general_path(general).unwrap();
        w
    };
    for mono in [false, true] {
        let (mut fast, mut general) = (make(false, mono), make(true, mono));
        assert!(general.general_path() && !fast.general_path());
        for _ in 0..20_000 {
            fast.step().unwrap();
            general.step().unwrap();
        }
        assert_eq!(fast.monodisperse_path(), mono);
        assert!(fast.pairs().state.iter().any(|s| s.f_s != 0.0));
        assert_eq!(state_bits(&fast), state_bits(&general), "mono {mono}");
        assert_eq!(fast.state_hash(), general.state_hash());
    }
}

/// The general sweep skips the records of candidates whose flag says they are clear
/// (`LiveFlags`); steps through the fast sweep write the records without the flags. A run that
/// switches between the two sweeps every 100 steps, while contacts form and break, must give
/// the bits of the general sweep throughout (a stale flag would leave the tangential spring of
/// a pair that separated in place, and the debug build asserts on the first such skip).
#[test]
fn switching_between_the_sweeps_keeps_the_general_sweeps_bits() {
    let make = || {
        let mut w = linear_world();
        pack(&mut w);
        w.set_general_path(true).unwrap();
        w
    };
    let (mut general, mut switched) = (make(), make());
    let mut partings = 0usize;
    // Ends with 50 steps of the general sweep.
    for k in 0..20_050 {
        if k % 100 == 0 {
            switched.set_general_path(k % 200 == 0).unwrap();
        }
        let touching = |w: &World| w.pairs().state.iter().filter(|s| s.f_s != 0.0).count();
        let before = touching(&general);
        general.step().unwrap();
        switched.step().unwrap();
        partings += before.saturating_sub(touching(&general));
    }
    // Contacts did part while the sweeps took turns.
    assert!(partings > 100, "{partings} partings");
    assert!(switched.general_path());
    assert_eq!(state_bits(&general), state_bits(&switched));
    assert_eq!(general.state_hash(), switched.state_hash());
}
