//! Kernel-width convergence: on a statistically homogeneous disordered packing the
//! coarse-grained density fluctuates less from node to node as the width grows past a few
//! diameters, while its mean stays the same.

mod common;

use common::*;
use dem2d_engine::Rng;
use dem2d_fields::*;

/// A jittered triangular lattice of 60 × 70 discs (pitch 1.05 d, jitter ±0.15 d), radii
/// 0.8R..1.2R, random velocities.
fn disordered_packing() -> (Snapshot, Vec2) {
    let mut rng = Rng::seed_from_u64(11);
    let d = 2.0 * R;
    let pitch = 1.05 * d;
    let dy = pitch * 3f64.sqrt() / 2.0;
    let (nx, ny) = (60, 70);
    let mut s = Snapshot::default();
    for j in 0..ny {
        for i in 0..nx {
            let shift = if j % 2 == 1 { 0.5 * pitch } else { 0.0 };
            let x = Vec2::new(
                i as f64 * pitch + shift + rng.range(-0.15, 0.15) * d,
                j as f64 * dy + rng.range(-0.15, 0.15) * d,
            );
            let r = rng.range(0.8 * R, 1.2 * R);
            s.positions.push(x);
            s.radii.push(r);
            s.masses.push(RHO_S * std::f64::consts::PI * r * r * 0.01);
            s.velocities
                .push(Vec2::new(0.1 * rng.normal(), 0.1 * rng.normal()));
        }
    }
    (s, Vec2::new(nx as f64 * pitch, ny as f64 * dy))
}

/// Mean and coefficient of variation of `v` over the nodes at least `margin` inside `size`.
fn stats(f: &Fields, v: &[f64], size: Vec2, margin: f64) -> (f64, f64) {
    let vals: Vec<f64> = (0..f.grid.len())
        .filter(|&k| {
            let x = f.grid.node_at(k);
            x.x >= margin && x.y >= margin && x.x <= size.x - margin && x.y <= size.y - margin
        })
        .map(|k| v[k])
        .collect();
    let n = vals.len() as f64;
    let mean = vals.iter().sum::<f64>() / n;
    let var = vals.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    (mean, var.sqrt() / mean)
}

#[test]
fn density_fluctuations_decrease_with_width() {
    let (s, size) = disordered_packing();
    let d = 2.0 * R;
    for kernel in [Kernel::Gaussian, Kernel::Lucy] {
        let margin = kernel.cutoff(4.0 * d) + d;
        let grid = Grid::covering(Vec2::ZERO, size, d / 2.0);
        let mut last_cv = (f64::INFINITY, f64::INFINITY);
        let mut means = Vec::new();
        let mut temps = Vec::new();
        for k in [1.0, 2.0, 4.0] {
            let mut cfg = CgConfig::new(grid, kernel, k * d);
            cfg.fields = Which {
                kinetic_stress: true,
                contact_stress: false,
                coordination: false,
            };
            let f = Coarse::from_input(&s.input(), &cfg).unwrap();
            let (m_rho, cv_rho) = stats(&f, &f.density, size, margin);
            let (m_nu, cv_nu) = stats(&f, &f.area_fraction, size, margin);
            let (m_t, cv_t) = stats(&f, f.temperature.as_ref().unwrap(), size, margin);
            println!(
                "{kernel:?} w = {k} d: ρ mean {m_rho:.5} kg/m² cv {:.3} %; ν mean {m_nu:.4} cv {:.3} %; T mean {m_t:.5} m²/s² cv {:.2} %",
                100.0 * cv_rho,
                100.0 * cv_nu,
                100.0 * cv_t
            );
            assert!(cv_rho < last_cv.0 && cv_nu < last_cv.1);
            last_cv = (cv_rho, cv_nu);
            means.push(m_rho);
            temps.push(m_t);
        }
        // The mean does not depend on the width (to the statistics of the window).
        for m in &means {
            assert!(rel(*m, means[2]) < 0.01);
        }
        // The velocities have variance 0.01 m²/s² per component: the field-point temperature
        // approaches it from below as more discs fall within the kernel.
        let err: Vec<f64> = temps.iter().map(|t| rel(*t, 0.01)).collect();
        assert!(
            err[0] > err[1] && err[1] > err[2] && err[2] < 0.05,
            "{err:?}"
        );
    }
}
