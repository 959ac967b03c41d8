//! The node-sum integral of the coarse-grained mass density over a grid that covers the discs
//! with a margin beyond the kernel's cut-off equals the total disc mass.

mod common;

use common::*;
use dem2d_fields::*;

fn mass_error(kernel: Kernel, width: f64, spacing: f64, norm: Normalisation) -> f64 {
    let s = random_discs(300, Vec2::new(0.0, 0.0), Vec2::new(0.1, 0.08), None, 7);
    let total: f64 = s.masses.iter().sum();
    let c = kernel.cutoff(width);
    let grid = Grid::covering(
        Vec2::new(-c - 0.003, -c - 0.004),
        Vec2::new(0.1 + c + 0.002, 0.08 + c + 0.001),
        spacing,
    );
    let mut cfg = CgConfig::new(grid, kernel, width);
    cfg.normalisation = norm;
    cfg.fields = Which {
        kinetic_stress: false,
        contact_stress: false,
        coordination: false,
    };
    let f = Coarse::from_input(&s.input(), &cfg).unwrap();
    let m = f.integral(&f.density);
    let e = rel(m, total);
    println!(
        "{kernel:?} {norm:?} w = {width} m, h = {spacing} m: ∫ρ dA = {m:.12e} kg, Σm = {total:.12e} kg, rel. error {e:.2e}"
    );
    e
}

#[test]
fn mass_integral_equals_total_mass_lucy() {
    for h in [R / 2.0, R / 4.0] {
        assert!(mass_error(Kernel::Lucy, R, h, Normalisation::Continuous) < 1e-6);
    }
    assert!(mass_error(Kernel::Lucy, 2.0 * R, R / 2.0, Normalisation::Continuous) < 1e-6);
}

/// The Gaussian jumps from e^{−4.5}·φ(0) to 0 at its cut-off, so the node sum of one disc's
/// kernel has a lattice error of order 1e-4 that does not shrink steadily with the spacing;
/// it averages out over random disc positions (the mean over a random offset is exact) to
/// about 1e-6 for 300 discs. With [`Normalisation::Discrete`] the sum is exact (test below).
#[test]
fn mass_integral_gaussian_continuous_is_close() {
    for h in [R / 2.0, R / 4.0, R / 8.0] {
        assert!(mass_error(Kernel::Gaussian, R, h, Normalisation::Continuous) < 1e-5);
        assert!(mass_error(Kernel::Gaussian, 2.0 * R, h, Normalisation::Continuous) < 5e-5);
    }
}

#[test]
fn mass_integral_is_exact_with_discrete_normalisation() {
    for kernel in [Kernel::Gaussian, Kernel::Lucy] {
        for (w, h) in [(R, R / 2.0), (2.0 * R, R / 3.0), (0.7 * R, 0.4 * R)] {
            assert!(mass_error(kernel, w, h, Normalisation::Discrete) < 1e-12);
        }
    }
}
