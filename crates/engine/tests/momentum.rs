//! Linear momentum of an isolated set of colliding discs (no walls, no
//! gravity, no global damping) is conserved to round-off, 1e-12 relative, with friction and
//! contact damping on.
//!
//! Every contact force is applied as +f to one disc and −f to the other (the same `f64` values),
//! so Σ m v changes only by rounding: v ← v + f·(Δt/m) rounds each velocity to ~1e-16 of its size,
//! and over 5000 steps that random walk stays near 1e-14 of |P|. The velocities are the
//! leapfrog's half-step values v^{N+½}; the momentum is exact for them (P18 with equal and
//! opposite forces). Any asymmetry would show as an error of the order of an impulse over |P|,
//! 1e-3 or more: a pair's force missing from its second disc's sum (the sweep's accumulator of
//! the −f side, or a pair crossing a block cut counted twice or not at all), the tangential force
//! applied with the same
//! sign to both discs, or a force computed separately for each disc of a pair with that disc's
//! own mass in the dashpot instead of m_eff.

mod common;
use common::*;
use dem2d_engine::*;

fn momentum(world: &World) -> (Vec2, f64) {
    let p = world.particles();
    let mut sum = Vec2::ZERO;
    let mut scale = 0.0;
    for i in 0..p.len() {
        sum += p.velocity[i] * p.mass[i];
        scale += p.mass[i] * p.velocity[i].length();
    }
    (sum, scale)
}

#[test]
fn isolated_collisions_conserve_momentum() {
    let mut rng = Rng::seed_from_u64(3);
    // Polydisperse discs with their own critical step: safety factor 0.05.
    let (r_min, r_max) = (0.7 * R, 1.3 * R);
    let dt = 0.05 * critical_time_step(disc_mass(r_min), K_N);
    let params = free_params(dt);
    let mut world = World::new(params, table(0.3, 0.5, 0.0)).unwrap();
    // An 8 × 8 lattice with gaps of 0.1 R, random velocities around a common drift (so that |P|
    // is of the order of Σ m|v| and the relative test is meaningful) plus an inward part of up
    // to 1 m/s, so that the cluster implodes and every disc collides many times.
    let drift = Vec2::new(0.3, -0.2);
    let pitch = 2.0 * r_max + 0.1 * R;
    let centre = Vec2::splat(3.5 * pitch);
    for a in 0..8 {
        for b in 0..8 {
            let x = Vec2::new(a as f64, b as f64) * pitch;
            let v = drift
                + Vec2::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5))
                + (centre - x) / (3.5 * pitch);
            world.add_disc(disc(x, v, rng.range(r_min, r_max))).unwrap();
        }
    }
    let (p0, scale0) = momentum(&world);
    let ke0: f64 = {
        let p = world.particles();
        (0..p.len())
            .map(|i| 0.5 * p.mass[i] * p.velocity[i].length_squared())
            .sum()
    };
    let mut contact_steps = 0usize;
    let mut worst = 0.0f64;
    for _ in 0..5000 {
        let s = world.step_with_summary().unwrap();
        contact_steps += s.contacts;
        let (p, _) = momentum(&world);
        worst = worst.max((p - p0).length() / p0.length());
    }
    let end = world.step_with_summary().unwrap();
    println!(
        "|P0| = {:.6e}, Σm|v| = {scale0:.6e}, worst |ΔP|/|P0| = {worst:.3e}, \
         contact-steps {contact_steps}, rotational energy at end {:.3e} J, KE {:.3e} J",
        p0.length(),
        end.rotational_energy,
        end.kinetic_energy
    );
    // The test is only worth something if the discs really collided, with friction acting
    // (spins were 0 at the start) and damping acting (kinetic energy lost).
    assert!(contact_steps > 20_000, "too few contacts: {contact_steps}");
    assert!(end.rotational_energy > 0.0);
    assert!(end.kinetic_energy + end.rotational_energy < 0.9 * ke0);
    assert!(worst < 1e-12, "momentum drift {worst:.3e} relative");
}
