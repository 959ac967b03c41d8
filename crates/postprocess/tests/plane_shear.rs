//! Issue 13, plane shear: `scenarios/plane_shear.toml`, narrowed to a cell of 20 plate discs
//! (4 cm) and 15 rows of free discs, at two plate speeds.
//!
//! Every step of the steady window (the second half of each run) adds the force the discs
//! exert on the top plate, its wall's and its driven discs' (`World::driven_forces`), so that
//! σ_yy and σ_xy are true time averages, independent of the servo's own reading; every 250th
//! step adds the free discs of the core (the middle half of the gap,
//! [`dem2d_post::flows::core_of`]) to the least-squares fit of v_x(y) that gives γ̇.
//!
//! Measured (2026-12-15): at U = 0.3 m/s (0.5 s, window 0.25–0.5 s) γ̇ = 18.8 1/s,
//! I = 8.3e-3, σ_yy = 101.2 N/m, μ = 0.257; at U = 6 m/s (0.6 s, window 0.3–0.6 s)
//! γ̇ = 213 1/s, I = 9.1e-2, σ_yy within 2 % of P, μ = 0.285.
//!
//! The bounds:
//! - σ_yy within 2 % of P = 100 N/m (the issue's). The servo's law makes the time average of
//!   the force it reads P − Δs/(g T) for a net lid displacement Δs over the window T: windows
//!   shorter than 0.3 s at U = 6 m/s missed by 4–5 % (the gap breathes by a fraction of a
//!   diameter). A servo that read only its wall's contacts (none here: the driven discs stand
//!   between the wall and the bed) would crush the bed.
//! - μ against da Cruz et al., Phys. Rev. E 72, 021309 (2005), 2D plane shear of discs with
//!   contact friction 0.4 between rough walls: μ(I) ≈ μ_min + b I, μ_min ≈ 0.25–0.26, b ≈ 1.1.
//!   At the slow end (I < 0.01, where b I < 0.01) μ within 0.04 of 0.26 (15 %: a 14-diameter gap
//!   between plates of touching discs is not their cell). At the fast end this small cell
//!   rises less than theirs (0.285 against 0.36 at I = 0.09): the bound there is only that μ
//!   lies between 0.26 and 0.26 + 1.1 I + 0.05. A contact law that lost its friction (μ ≈ 0.1)
//!   or the stress of the wall alone (0 here) falls outside both.
//! - μ larger at the faster end by more than 0.015 (measured 0.028).

use dem2d_engine::Vec2;
use dem2d_post::flows::{core_of, slope};
use std::path::Path;

struct Shear {
    shear_rate: f64,
    inertial: f64,
    sigma_yy: f64,
    mu: f64,
}

/// Runs the narrowed cell with the plate sliding at `speed` (m/s) for `end` (s).
fn shear(speed: f64, end: f64) -> Shear {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/plane_shear.toml");
    let set: Vec<String> = [
        "domain.max=[0.04, 0.06]",
        "walls[0].p=[0.0, 0.0336]",
        "walls[0].q=[0.04, 0.0336]",
        "lattices[0].nx=20",
        "lattices[1].nx=20",
        "lattices[1].origin=[0.001, 0.0326]",
        "lattices[2].nx=18",
        "lattices[2].ny=15",
        "output.interval=0.01",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        format!("walls[0].motion.servo.tangential={speed}"),
        format!("time.end={end}"),
    ])
    .collect();
    let s = dem2d_scenario::load(&path, &set).unwrap_or_else(|e| panic!("{e}"));
    let mut w = dem2d_scenario::build_world(&s).unwrap();
    let steps = s.steps();
    let (length, rho_2d) = (0.04, 2500.0 * 0.002);
    let (mut f, mut n) = (Vec2::ZERO, 0usize);
    let (mut ys, mut vs) = (Vec::new(), Vec::new());
    let kind: Vec<u8> = (w.particles().kind.iter())
        .map(|k| match k {
            dem2d_engine::DiscKind::Free => 0,
            dem2d_engine::DiscKind::Fixed => 1,
            dem2d_engine::DiscKind::Driven { .. } => 2,
        })
        .collect();
    let d = {
        let p = w.particles();
        let free: Vec<f64> = (0..p.len())
            .filter(|&i| kind[i] == 0)
            .map(|i| 2.0 * p.radius[i])
            .collect();
        free.iter().sum::<f64>() / free.len() as f64
    };
    for k in 0..steps {
        w.step().unwrap();
        if k < steps / 2 {
            continue;
        }
        f += w.walls().force[0] + w.driven_forces().0[0];
        n += 1;
        if k % 250 == 0 {
            let p = w.particles();
            let y: Vec<f64> = p.position.iter().map(|x| x.y).collect();
            let vx: Vec<f64> = p.velocity.iter().map(|v| v.x).collect();
            core_of(&y, &vx, &kind, &mut ys, &mut vs).unwrap();
        }
    }
    let f = f / n as f64;
    let sigma_yy = f.y / length;
    let shear_rate = slope(&ys, &vs);
    let r = Shear {
        shear_rate,
        inertial: shear_rate * d / (sigma_yy / rho_2d).sqrt(),
        sigma_yy,
        mu: -f.x / f.y,
    };
    eprintln!(
        "U = {speed} m/s: γ̇ = {:.3} 1/s, I = {:.4e}, σ_yy = {:.3} N/m, μ = {:.4}",
        r.shear_rate, r.inertial, r.sigma_yy, r.mu
    );
    r
}

#[test]
fn the_servo_holds_its_pressure_and_mu_rises_with_the_inertial_number() {
    let slow = shear(0.3, 0.5);
    let fast = shear(6.0, 0.6);
    for r in [&slow, &fast] {
        assert!(
            (r.sigma_yy / 100.0 - 1.0).abs() < 0.02,
            "σ_yy = {} N/m against P = 100",
            r.sigma_yy
        );
    }
    assert!(
        slow.inertial < 1.5e-2 && fast.inertial > 5e-2,
        "I: {} {}",
        slow.inertial,
        fast.inertial
    );
    assert!(
        (slow.mu - 0.26).abs() < 0.04,
        "μ = {} at I = {}",
        slow.mu,
        slow.inertial
    );
    let top = 0.26 + 1.1 * fast.inertial + 0.05;
    assert!(
        fast.mu > 0.26 && fast.mu < top,
        "μ = {} at I = {}",
        fast.mu,
        fast.inertial
    );
    assert!(fast.mu > slow.mu + 0.015, "μ: {} then {}", slow.mu, fast.mu);
}
