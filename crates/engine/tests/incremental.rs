//! The literal incremental normal force (P10, P13),
//! F_n^N = F_n^{N−1} + k_n v_n Δt from 0 at the first step of contact, and the default
//! F_n = k_n δ give peak forces within 1 % in a head-on impact.
//!
//! The two differ only by the first step's partial overlap (the increments start from the
//! overlap the step crossed into, at most v Δt ≈ 1e-3 of δ_max with Δt = 1/2000 of the period),
//! so they agree to ~0.1 %. For ζ = 0 the peak is also checked against the analytic
//! k_n δ_max = k_n v₀/ω₀ = v₀ √(k_n m_eff). A doubled increment (v_n counted for both discs), an
//! increment of the wrong sign (tension instead of compression), or incremental history not reset
//! between contacts (checked by a second impact of the same pair) fail by far more than 1 %.

mod common;
use common::*;
use dem2d_engine::*;
use std::f64::consts::PI;

const V0: f64 = 1.0;

/// Peak |force| over the candidates during the run, for the first and the second impact (the
/// discs are sent back towards each other after the first).
fn peak_forces(zeta: f64, mode: NormalForceMode) -> [f64; 2] {
    let m = disc_mass(R);
    let m_eff = 0.5 * m;
    let w0 = (K_N / m_eff).sqrt();
    let dt = 2.0 * PI / w0 / 2000.0;
    let params = Params {
        normal_force: mode,
        ..free_params(dt)
    };
    let mut world = World::new(params, table(zeta, 0.0, 0.0)).unwrap();
    // 10.74 steps of travel apart: the first step of contact has a partial overlap, where the
    // two modes differ.
    let h = R + 5.37 * V0 * dt;
    world
        .add_disc(disc(Vec2::new(-h, 0.0), Vec2::new(0.5 * V0, 0.0), R))
        .unwrap();
    world
        .add_disc(disc(Vec2::new(h, 0.0), Vec2::new(-0.5 * V0, 0.0), R))
        .unwrap();
    let mut peaks = [0.0f64; 2];
    for peak in &mut peaks {
        let mut touched = false;
        for _ in 0..100_000 {
            let s = world.step_with_summary().unwrap();
            for st in &world.pairs().state {
                *peak = peak.max(st.force.length());
            }
            if s.contacts > 0 {
                touched = true;
            } else if touched {
                break;
            }
        }
        assert!(touched);
        // Send the discs back at each other at the same approach speed.
        let p = world.particles_mut();
        p.velocity[0] = Vec2::new(0.5 * V0, 0.0);
        p.velocity[1] = Vec2::new(-0.5 * V0, 0.0);
    }
    peaks
}

#[test]
fn incremental_and_overlap_peak_forces_agree() {
    let m_eff = 0.5 * disc_mass(R);
    for zeta in [0.0, 0.3] {
        let overlap = peak_forces(zeta, NormalForceMode::Overlap);
        let incremental = peak_forces(zeta, NormalForceMode::Incremental);
        println!(
            "ζ = {zeta}: peak force overlap {:.6} N, incremental {:.6} N ({:+.3} %); second impact {:.6} N vs {:.6} N",
            overlap[0],
            incremental[0],
            100.0 * (incremental[0] - overlap[0]) / overlap[0],
            overlap[1],
            incremental[1]
        );
        for k in 0..2 {
            assert!(
                rel(incremental[k], overlap[k]) < 0.01,
                "ζ = {zeta}, impact {k}: incremental {} N vs overlap {} N",
                incremental[k],
                overlap[k]
            );
        }
        if zeta == 0.0 {
            let analytic = V0 * (K_N * m_eff).sqrt();
            println!("ζ = 0: analytic peak {analytic:.6} N");
            assert!(rel(overlap[0], analytic) < 0.01);
            assert!(rel(incremental[0], analytic) < 0.01);
        }
    }
}
