//! Without damping and without friction, the total energy (kinetic +
//! rotational + elastic in contacts + gravitational potential, [`StepSummary::total_energy`]) of
//! 200 discs bouncing in a box under gravity drifts by less than 1e-3 relative over 100 000 steps.
//! (With friction the tangential spring's energy is dropped when a contact opens, so the case is
//! frictionless on purpose.)
//!
//! Δt is 0.05 of Δt_critical = 2√(m_min/k) (P35): the stiffest oscillator present, two of the
//! smallest discs on one spring, has ω Δt = 0.05·2·√2 ≈ 0.14, for which the leapfrog's energy
//! error within a contact is ~(ωΔt)²/8 ≈ 0.25 % of that contact's energy and does not accumulate.
//! The floor is at y = 0, so the reference energy is the discs' mechanical energy above the floor
//! (about 0.5 J), not inflated by an arbitrary offset of the potential.
//!
//! What the tolerance catches: the contacts hold up to 3 % of the energy at times (measured and
//! printed), so a missing ½ or a factor of two in the elastic energy breaks the 1e-3 bound; a
//! potential of the wrong sign changes E by twice the potential energy lost in the fall (tens of
//! per cent); a force that is not the gradient of ½ k_n δ², or one evaluated at positions of
//! another step than x^N, pumps or drains energy at every one of the thousands of bounces.
//! The measured drift is printed (about 4e-4 at worst, inside contacts; 4e-5 at the end).

mod common;
use common::*;
use dem2d_engine::*;

const N: usize = 200;
const STEPS: usize = 100_000;

#[test]
fn energy_is_conserved_without_dissipation() {
    let mut rng = Rng::seed_from_u64(2);
    let (r_min, r_max) = (0.8 * R, 1.2 * R);
    let dt = 0.05 * critical_time_step(disc_mass(r_min), K_N);
    let params = Params {
        gravity: Vec2::new(0.0, -9.81),
        broad_phase: BroadPhase::VerletCells { skin: None },
        ..free_params(dt)
    };
    let mut world = World::new(params, table(0.0, 0.0, 0.0)).unwrap();
    let (w, h) = (0.2, 0.3);
    add_box(&mut world, w, h);
    // A 14 × 15 lattice (first 200 sites) with random velocities up to 0.5 m/s.
    let pitch = 2.0 * r_max + 0.002;
    let mut placed = 0;
    'fill: for b in 0..15 {
        for a in 0..14 {
            if placed == N {
                break 'fill;
            }
            let x = Vec2::new(0.01 + a as f64 * pitch, 0.02 + b as f64 * pitch);
            let v = Vec2::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
            world.add_disc(disc(x, v, rng.range(r_min, r_max))).unwrap();
            placed += 1;
        }
    }
    assert_eq!(world.particles().len(), N);
    let e0 = world.step_with_summary().unwrap().total_energy();
    let mut worst = 0.0f64;
    let mut contacts = 0usize;
    let mut max_elastic = 0.0f64;
    for n in 1..STEPS {
        if n % 50 == 0 {
            let s = world.step_with_summary().unwrap();
            worst = worst.max((s.total_energy() - e0).abs() / e0);
            contacts += s.contacts + s.wall_contacts;
            max_elastic = max_elastic.max(s.elastic_energy / e0);
        } else {
            world.step().unwrap();
        }
    }
    let end = world.step_with_summary().unwrap();
    println!(
        "Δt = {dt:.3e} s (0.05 Δt_crit), E0 = {e0:.6} J, E_end = {:.6} J, worst |ΔE|/E0 = {worst:.3e}, \
         sampled contacts {contacts}, largest elastic share {max_elastic:.3e}",
        end.total_energy()
    );
    assert!(
        contacts > 1000,
        "too few contacts to test anything: {contacts}"
    );
    assert!(worst < 1e-3, "energy drift {worst:.3e} relative");
}

/// The elastic term on its own: one disc resting on the floor in equilibrium has
/// δ = m g / k_n and stores ½ k_n δ², which the summary must report within 1e-9 relative (a
/// missing ½ or F²/k instead of ½F²/k is off by a factor of two).
#[test]
fn elastic_energy_of_a_resting_disc() {
    let m = disc_mass(R);
    let g = 9.81;
    let delta = m * g / K_N;
    let params = Params {
        gravity: Vec2::new(0.0, -g),
        ..free_params(1e-6)
    };
    let mut world = World::new(params, table(0.0, 0.0, 0.0)).unwrap();
    world
        .add_wall(Wall::fixed(
            "floor",
            Vec2::new(-1.0, 0.0),
            Vec2::new(1.0, 0.0),
            0,
        ))
        .unwrap();
    world
        .add_disc(disc(Vec2::new(0.0, R - delta), Vec2::ZERO, R))
        .unwrap();
    let s = world.step_with_summary().unwrap();
    let expected = 0.5 * K_N * delta * delta;
    println!(
        "elastic energy {:.9e} J vs {expected:.9e} J",
        s.elastic_energy
    );
    assert!(rel(s.elastic_energy, expected) < 1e-9);
    assert_eq!(s.wall_contacts, 1);
    // In equilibrium the disc does not move: v^{½} = 0 to round-off.
    assert!(world.particles().velocity[0].length() < 1e-12);
}
