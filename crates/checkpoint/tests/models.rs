//! Checkpoints with the general contact models (format version 4): a Hertz–Mindlin run with
//! EPSD rolling resistance and, for the pair class of two materials, JKR adhesion through an
//! `[[interactions]]` override, checkpointed at step T and resumed on 1 and 2 threads, ends at
//! 2T bit-identical to the run that never stopped — positions, velocities, spins, state hash,
//! and every history slot of every contact (compared through the encoded state); and a
//! Lees–Edwards cell sheared with Hertz–Mindlin, whose pairs across the seams keep their slots.

mod common;
use common::temp_dir;
use dem2d_checkpoint::*;
use dem2d_engine::contact::model::{SLOT_BOND, SLOT_RADIUS, SLOT_ROLLING};
use dem2d_engine::*;

const R: f64 = 0.004;

fn material(name: &str, density: f64) -> Material {
    Material {
        name: name.into(),
        density,
        k_n: 1.0, // not read by Hertz
        k_s: 1.0,
        friction: 0.4,
        cohesion: 0.0,
        damping: Damping::Ratio(0.0), // replaced by the restitution
    }
}

fn model(e: f64) -> MaterialModel {
    MaterialModel {
        youngs_modulus: Some(e),
        poisson_ratio: Some(0.3),
        restitution: Some(0.6),
        rolling_friction: Some(0.1),
        ..MaterialModel::default()
    }
}

/// Hertz–Mindlin with EPSD rolling for every pair; JKR (γ = 0.05 J/m²) between the two
/// materials only.
fn table(rolling: RollingModel, jkr: bool) -> MaterialTable {
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        rolling,
        adhesion: AdhesionModel::None,
    };
    let over = Interaction {
        materials: [0, 1],
        adhesion: Some(AdhesionModel::Jkr),
        model: MaterialModel {
            surface_energy: Some(0.05),
            ..MaterialModel::default()
        },
        ..Interaction::default()
    };
    let overs: &[Interaction] = if jkr { &[over] } else { &[] };
    MaterialTable::with_models(
        vec![material("glass", 2500.0), material("steel", 7800.0)],
        vec![model(1e8), model(2e8)],
        choice,
        overs,
        true,
    )
    .unwrap()
}

/// A small pseudo-random number in [−1, 1) from `k` (no generator needed).
fn jitter(k: usize) -> f64 {
    let x = (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 11;
    2.0 * (x as f64 / (1u64 << 53) as f64) - 1.0
}

/// `nx × ny` discs of alternating materials on a compressed square lattice (spacing 1.98 R)
/// with random velocities and spins, in a box with a floor (open domain), under gravity; more
/// than four chunks of discs, so that two threads cut the sweep into blocks.
fn box_world(nx: usize, ny: usize, threads: usize) -> World {
    let params = Params {
        dt: 2e-6,
        threads,
        ..Params::default()
    };
    let mut w = World::new(params, table(RollingModel::Epsd, true)).unwrap();
    let (width, height) = (nx as f64 * 2.0 * R, ny as f64 * 2.0 * R);
    let c = [
        Vec2::new(0.0, 0.0),
        Vec2::new(width, 0.0),
        Vec2::new(width, height * 2.0),
        Vec2::new(0.0, height * 2.0),
    ];
    for k in 0..4 {
        w.add_wall(Wall::fixed(&format!("w{k}"), c[k], c[(k + 1) % 4], 0))
            .unwrap();
    }
    let s = 1.98 * R;
    for iy in 0..ny {
        for ix in 0..nx {
            let k = iy * nx + ix;
            w.add_disc(DiscInit {
                position: Vec2::new(R + ix as f64 * s, R * 0.995 + iy as f64 * s),
                velocity: Vec2::new(0.05 * jitter(3 * k), 0.05 * jitter(3 * k + 1)),
                omega: 20.0 * jitter(3 * k + 2),
                radius: R,
                material: ((ix + iy) % 2) as u16 as usize,
            })
            .unwrap();
        }
    }
    w
}

/// Asserts equal state hashes, disc arrays and encoded states (which hold every contact's
/// history slots), but for the thread count.
fn assert_same(a: &World, b: &World) {
    assert_eq!(a.step_count(), b.step_count());
    assert_eq!(a.state_hash(), b.state_hash());
    let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
        v.iter().map(|x| (x.x.to_bits(), x.y.to_bits())).collect()
    };
    let (pa, pb) = (a.particles(), b.particles());
    assert_eq!(bits(&pa.position), bits(&pb.position));
    assert_eq!(bits(&pa.velocity), bits(&pb.velocity));
    let slots = |w: &World| -> Vec<u64> {
        (w.pairs().model.iter())
            .chain(&w.wall_contacts().model)
            .chain(&w.images().model)
            .flat_map(|h| h.slots.iter().chain([&h.torque]).map(|x| x.to_bits()))
            .collect()
    };
    assert_eq!(slots(a), slots(b), "history slots differ");
    let (mut sa, mut sb) = (a.to_state(), b.to_state());
    sa.params.threads = 0;
    sb.params.threads = 0;
    let (ea, eb) = (encode_state(&sa), encode_state(&sb));
    if let Some(k) = ea.iter().zip(&eb).position(|(x, y)| x != y) {
        panic!("encoded states differ from byte {k}");
    }
    assert_eq!(ea.len(), eb.len());
}

/// Counts the contacts whose history slots are in use: (Mindlin radius, rolling spring, JKR
/// bond) of the pairs, and the wall contacts with a rolling spring.
fn slots_in_use(w: &World) -> (usize, usize, usize, usize) {
    let m = &w.pairs().model;
    let n = |slot: usize| m.iter().filter(|h| h.slots[slot] != 0.0).count();
    let walls = (w.wall_contacts().model.iter())
        .filter(|h| h.slots[SLOT_ROLLING] != 0.0)
        .count();
    (n(SLOT_RADIUS), n(SLOT_ROLLING), n(SLOT_BOND), walls)
}

fn resume_matches(mut make: impl FnMut(usize) -> World, t: u64) {
    let mut straight = make(1);
    for _ in 0..2 * t {
        straight.step().unwrap();
    }
    let mut first = make(1);
    for _ in 0..t {
        first.step().unwrap();
    }
    let dir = temp_dir();
    let path = write_checkpoint(dir.path(), &first, 2).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 4);
    for threads in [1, 2] {
        let mut resumed = load_world(&path, threads).unwrap();
        assert!(resumed.general_path());
        assert_eq!(
            resumed.materials().interactions(),
            first.materials().interactions()
        );
        for _ in 0..t {
            resumed.step().unwrap();
        }
        assert_same(&straight, &resumed);
    }
}

#[test]
fn hertz_mindlin_epsd_jkr_run_resumes_bit_identically_on_one_and_two_threads() {
    // 70 × 70 = 4900 discs: five chunks, so that two threads sweep in blocks.
    let make = |threads| box_world(70, 70, threads);
    let t = 150;
    let mut probe = make(1);
    for _ in 0..t {
        probe.step().unwrap();
    }
    // Every kind of slot crosses the checkpoint: Mindlin radii, rolling springs (pairs and
    // walls) and JKR bonds of the glass–steel pairs.
    let (radius, rolling, bond, walls) = slots_in_use(&probe);
    assert!(
        radius > 1000 && rolling > 1000 && bond > 1000 && walls > 10,
        "slots in use at T: radius {radius}, rolling {rolling}, bond {bond}, wall rolling {walls}"
    );
    resume_matches(make, t);
}

/// A Lees–Edwards cell (γ̇ = 50 1/s) of 30 × 30 discs at an area fraction ≈ 0.78 with
/// Hertz–Mindlin and constant-torque rolling resistance, no gravity.
fn sheared_world(threads: usize) -> World {
    let n = 30;
    let s = 2.01 * R;
    let l = n as f64 * s;
    let params = Params {
        dt: 2e-6,
        threads,
        gravity: Vec2::ZERO,
        domain: Some(Aabb::from_corners(Vec2::ZERO, Vec2::splat(l))),
        periodic: Periodicity {
            x: true,
            y: true,
            shear_rate: 50.0,
        },
        ..Params::default()
    };
    let mut w = World::new(params, table(RollingModel::ConstantTorque, false)).unwrap();
    for iy in 0..n {
        for ix in 0..n {
            let k = iy * n + ix;
            let y = (iy as f64 + 0.5) * s;
            w.add_disc(DiscInit {
                position: Vec2::new((ix as f64 + 0.5) * s, y),
                velocity: Vec2::new(
                    50.0 * (y - 0.5 * l) + 0.1 * jitter(2 * k),
                    0.1 * jitter(2 * k + 1),
                ),
                omega: 0.0,
                radius: R,
                material: (k % 2) as u16 as usize,
            })
            .unwrap();
        }
    }
    w
}

#[test]
fn lees_edwards_shear_with_hertz_mindlin_resumes_bit_identically() {
    let t = 1500;
    let mut probe = sheared_world(1);
    for _ in 0..t {
        probe.step().unwrap();
    }
    // Contacts across the seams carry their Mindlin radius through the checkpoint.
    let im = probe.images();
    let held = im
        .model
        .iter()
        .filter(|h| h.slots[SLOT_RADIUS] > 0.0)
        .count();
    assert!(
        im.len() > 20 && held > 0,
        "{} image pairs, {held} touching",
        im.len()
    );
    resume_matches(sheared_world, t);
}
