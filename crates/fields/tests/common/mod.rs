//! Helpers shared by the integration tests: random disc sets and a settled packing built with
//! the engine. Every test file uses a subset, hence the `dead_code` allowance.
#![allow(dead_code)]

use dem2d_engine::*;
use dem2d_fields::{CgContact, Snapshot};

/// Mean disc radius of the tests (m).
pub const R: f64 = 0.005;
/// Disc material density (kg/m³).
pub const RHO_S: f64 = 2500.0;
/// Gravity (m/s²), downwards.
pub const G: f64 = 9.81;

/// `n` discs with centres uniform in [lo, hi], radii in [0.8R, 1.2R], mass of a 1 cm thick
/// disc, velocities `v` (or random when `v` is `None`, of scale 0.1 m/s).
pub fn random_discs(n: usize, lo: Vec2, hi: Vec2, v: Option<Vec2>, seed: u64) -> Snapshot {
    let mut rng = Rng::seed_from_u64(seed);
    let mut s = Snapshot::default();
    for _ in 0..n {
        let x = Vec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y));
        let r = rng.range(0.8 * R, 1.2 * R);
        let m = RHO_S * std::f64::consts::PI * r * r * 0.01;
        s.positions.push(x);
        s.radii.push(r);
        s.masses.push(m);
        s.velocities
            .push(v.unwrap_or_else(|| Vec2::new(0.1 * rng.normal(), 0.1 * rng.normal())));
    }
    s
}

/// A settled packing: box [0, width] × [0, ∞) with frictionless side walls and a frictional
/// floor, `cols × rows` discs (radii 0.8R..1.2R) dropped from a loose lattice and settled with
/// global damping until the kinetic energy per disc is below 1e-12 of m g R.
pub struct Packing {
    /// The settled world.
    pub world: World,
    /// Box width (m).
    pub width: f64,
    /// Height of the highest disc top (m).
    pub top: f64,
    /// Kinetic energy at the end (J).
    pub kinetic: f64,
    /// Steps taken.
    pub steps: u64,
}

pub fn settled_packing(cols: usize, rows: usize, seed: u64) -> Packing {
    let discs = Material {
        name: "glass".into(),
        density: RHO_S,
        k_n: 1e4,
        k_s: 1e4,
        friction: 0.45,
        cohesion: 0.0,
        damping: Damping::Ratio(0.3),
    };
    let walls = Material {
        name: "smooth".into(),
        friction: 0.0,
        ..discs.clone()
    };
    let table = MaterialTable::new(vec![discs, walls]).unwrap();
    let dt = 5e-5;
    let params = Params {
        dt,
        gravity: Vec2::new(0.0, -G),
        global_damping: 8.0,
        threads: 1,
        ..Params::default()
    };
    let mut world = World::new(params, table).unwrap();
    let pitch = 2.5 * R;
    let width = cols as f64 * pitch;
    let height = (rows as f64 + 2.0) * pitch;
    world
        .add_wall(Wall::fixed(
            "floor",
            Vec2::new(0.0, 0.0),
            Vec2::new(width, 0.0),
            1,
        ))
        .unwrap();
    world
        .add_wall(Wall::fixed(
            "left",
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, height),
            1,
        ))
        .unwrap();
    world
        .add_wall(Wall::fixed(
            "right",
            Vec2::new(width, 0.0),
            Vec2::new(width, height),
            1,
        ))
        .unwrap();
    let mut rng = Rng::seed_from_u64(seed);
    for j in 0..rows {
        for i in 0..cols {
            let x = Vec2::new(
                (i as f64 + 0.5) * pitch + rng.range(-0.1, 0.1) * R,
                (j as f64 + 0.5) * pitch + 0.2 * R,
            );
            let r = rng.range(0.8 * R, 1.2 * R);
            world.add_disc(DiscInit::at_rest(x, r, 0)).unwrap();
        }
    }
    let m_ref = RHO_S * std::f64::consts::PI * R * R * 0.01;
    let threshold = 1e-12 * m_ref * G * R * (cols * rows) as f64;
    let mut kinetic = f64::INFINITY;
    let mut steps = 0;
    while steps < 200_000 {
        let s = world.step_with_summary().unwrap();
        steps += 1;
        kinetic = s.kinetic_energy;
        if steps > 2000 && kinetic < threshold {
            break;
        }
        for _ in 0..49 {
            world.step().unwrap();
            steps += 1;
        }
    }
    let p = world.particles();
    let top = (0..p.len())
        .map(|i| p.position[i].y + p.radius[i])
        .fold(0.0, f64::max);
    Packing {
        world,
        width,
        top,
        kinetic,
        steps,
    }
}

/// Relative difference |a − b|/|b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Number of contacts of each kind in a contact list: (disc–disc, disc–boundary).
pub fn count_contacts(c: &[CgContact]) -> (usize, usize) {
    let d = c
        .iter()
        .filter(|c| matches!(c.partner, dem2d_fields::CgPartner::Disc(_)))
        .count();
    (d, c.len() - d)
}
