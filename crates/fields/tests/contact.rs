//! The contact stress: its grid integral is the sum −Σ f ⊗ b over the contacts (the
//! "virial" of the average-stress formula), exactly with the discrete normalisation; wall
//! contacts run from the disc centre to the wall point.

mod common;

use common::*;
use dem2d_fields::*;

fn tensor_integral(f: &Fields, t: &[[f64; 4]]) -> [f64; 4] {
    let mut s = [0.0; 4];
    for v in t {
        for c in 0..4 {
            s[c] += v[c] * f.grid.cell_area();
        }
    }
    s
}

/// Three discs in a row pressed against a wall on the left, with a tangential force too.
fn row_against_wall() -> Snapshot {
    let d = 2.0 * R;
    let positions = vec![
        Vec2::new(R, 0.0),
        Vec2::new(R + d, 0.0),
        Vec2::new(R + 2.0 * d, 0.001),
    ];
    let n = positions.len();
    let contacts = vec![
        CgContact {
            i: 0,
            partner: CgPartner::Boundary(Vec2::new(0.0, 0.0)),
            force: Vec2::new(2.0, 0.3),
        },
        CgContact {
            i: 0,
            partner: CgPartner::Disc(1),
            force: Vec2::new(-2.0, -0.1),
        },
        CgContact {
            i: 1,
            partner: CgPartner::Disc(2),
            force: Vec2::new(-1.5, 0.2),
        },
    ];
    Snapshot {
        time: 0.0,
        positions,
        velocities: vec![Vec2::ZERO; n],
        masses: vec![1e-3; n],
        radii: vec![R; n],
        contacts,
    }
}

fn expected_virial(s: &Snapshot) -> [f64; 4] {
    let mut v = [0.0; 4];
    for c in &s.contacts {
        let a = s.positions[c.i];
        let b = match c.partner {
            CgPartner::Disc(j) => s.positions[j],
            CgPartner::Image(j, shift) => s.positions[j] + shift,
            CgPartner::Boundary(p) => p,
        };
        let r = a - b;
        let t = [
            -c.force.x * r.x,
            -c.force.x * r.y,
            -c.force.y * r.x,
            -c.force.y * r.y,
        ];
        for k in 0..4 {
            v[k] += t[k];
        }
    }
    v
}

#[test]
fn contact_stress_integral_is_the_virial() {
    let s = row_against_wall();
    let want = expected_virial(&s);
    // A compressed row: σ_xx integrates to −F·b < 0 (compression negative).
    assert!(want[0] < 0.0);
    for kernel in [Kernel::Gaussian, Kernel::Lucy] {
        for (norm, tol) in [
            (Normalisation::Discrete, 1e-12),
            (Normalisation::Continuous, 1e-3),
        ] {
            let c = kernel.cutoff(R);
            let grid = Grid::covering(
                Vec2::splat(-c - 0.002),
                Vec2::new(6.0 * R + c, c) + 0.002,
                R / 4.0,
            );
            let mut cfg = CgConfig::new(grid, kernel, R);
            cfg.normalisation = norm;
            let f = Coarse::from_input(&s.input(), &cfg).unwrap();
            let got = tensor_integral(&f, f.contact_stress.as_ref().unwrap());
            let err = (0..4).map(|k| (got[k] - want[k]).abs()).fold(0.0, f64::max) / want[0].abs();
            println!("{kernel:?} {norm:?}: ∫σᶜ dA = {got:?} N·m, −Σf⊗b = {want:?} N·m, rel. error {err:.2e}");
            assert!(err < tol);
            // Coordination: disc 0 has 2 contacts (wall + disc), 1 has 2, 2 has 1.
            let z = f.coordination.as_ref().unwrap();
            let k0 = f.grid.index(
                ((s.positions[1].x - grid.origin.x) / grid.spacing.x).round() as usize,
                ((0.0 - grid.origin.y) / grid.spacing.y).round() as usize,
            );
            assert!(z[k0] > 1.0 && z[k0] < 2.0, "Z = {}", z[k0]);
        }
    }
}

#[test]
fn invalid_inputs_are_refused() {
    let mut s = row_against_wall();
    let grid = Grid::covering(Vec2::ZERO, Vec2::splat(0.1), 0.01);
    let cfg = CgConfig::new(grid, Kernel::Lucy, R);
    s.contacts[1].partner = CgPartner::Disc(7);
    assert!(matches!(
        Coarse::from_input(&s.input(), &cfg),
        Err(CgError::Input(_))
    ));
    let s = row_against_wall();
    let mut bad = cfg.clone();
    bad.width = 0.0;
    assert!(matches!(
        Coarse::from_input(&s.input(), &bad),
        Err(CgError::Config(_))
    ));
    let mut bad = cfg;
    bad.branch_points = 9;
    assert!(matches!(
        Coarse::from_input(&s.input(), &bad),
        Err(CgError::Config(_))
    ));
}
