//! The general contact models across a periodic seam: a Hertz head-on impact of two equal
//! discs through the seam of a periodic cell gives the analytic maximum overlap, and the same
//! bits as the same impact away from any seam with the second disc shifted by the period; an
//! EPSD rolling spring across the seam keeps its history through the rebuilds; a JKR pair
//! parts across the seam at the pull-off gap. And a renumbering of the discs that flips a
//! pair's order turns its rolling spring (the dimer test).

mod common;

use common::{disc_mass, rel, R, RHO};
use dem2d_engine::contact::model::SLOT_ROLLING;
use dem2d_engine::*;

/// Young's modulus (Pa) and Poisson ratio of the test material.
const E: f64 = 1e8;
const NU: f64 = 0.3;

/// The test material (its k_n, k_s and damping are not read by Hertz–Mindlin).
fn material() -> Material {
    Material {
        name: "hertz".into(),
        density: RHO,
        k_n: 1.0,
        k_s: 1.0,
        friction: 0.5,
        cohesion: 0.0,
        damping: Damping::Ratio(0.0),
    }
}

/// Hertz–Mindlin with `rolling` and `adhesion` on the test material (E, ν and `extra`).
fn hm_table(rolling: RollingModel, adhesion: AdhesionModel, extra: MaterialModel) -> MaterialTable {
    let model = MaterialModel {
        youngs_modulus: Some(E),
        poisson_ratio: Some(NU),
        ..extra
    };
    let choice = ModelChoice {
        normal: NormalModel::Hertz,
        tangential: TangentialModel::Mindlin,
        rolling,
        adhesion,
    };
    MaterialTable::with_models(vec![material()], vec![model], choice, &[], false).unwrap()
}

/// Without adhesion, μ_r = 0.2.
fn hertz_table(rolling: RollingModel) -> MaterialTable {
    let extra = MaterialModel {
        rolling_friction: Some(0.2),
        ..MaterialModel::default()
    };
    hm_table(rolling, AdhesionModel::None, extra)
}

/// The cell [2, 3) × [0, 1) m, periodic along x. Its coordinates lie in [2, 4) with their
/// images, one binade: a position and its image by L = 1 m round alike, which is what lets
/// the seam's impact give the bits of the shifted one.
fn params(dt: f64, periodic: bool) -> Params {
    Params {
        dt,
        gravity: Vec2::ZERO,
        global_damping: 0.0,
        no_tension: false,
        threads: 1,
        domain: periodic.then(|| Aabb::from_corners(Vec2::new(2.0, 0.0), Vec2::new(3.0, 1.0))),
        periodic: Periodicity {
            x: periodic,
            y: false,
            shear_rate: 0.0,
        },
        ..Params::default()
    }
}

fn disc(x: f64, v: f64) -> DiscInit {
    DiscInit {
        position: Vec2::new(x, 0.5),
        velocity: Vec2::new(v, 0.0),
        omega: 0.0,
        radius: R,
        material: 0,
    }
}

/// The pair a, b — each (x (m), v_x (m/s)), b at the left side of the cell — in the periodic
/// cell and in the open domain with b at its image b + L (parameters `p(periodic)`).
fn seam_and_away(
    p: impl Fn(bool) -> Params,
    table: impl Fn() -> MaterialTable,
    a: (f64, f64),
    b: (f64, f64),
) -> (World, World) {
    let mut seam = World::new(p(true), table()).unwrap();
    seam.add_disc(disc(a.0, a.1)).unwrap();
    seam.add_disc(disc(b.0, b.1)).unwrap();
    let mut away = World::new(p(false), table()).unwrap();
    away.add_disc(disc(a.0, a.1)).unwrap();
    away.add_disc(disc(b.0 + 1.0, b.1)).unwrap();
    (seam, away)
}

/// Steps both worlds of [`seam_and_away`] and asserts the same bits, b seen at its image.
fn step_both(seam: &mut World, away: &mut World) {
    seam.step().unwrap();
    away.step().unwrap();
    let (ps, pa) = (seam.particles(), away.particles());
    assert_eq!(ps.position[0], pa.position[0]);
    assert_eq!(ps.position[1] + Vec2::new(1.0, 0.0), pa.position[1]);
    assert_eq!(ps.velocity, pa.velocity);
}

#[test]
fn hertz_impact_across_the_seam_matches_the_analytic_overlap_and_the_shifted_impact_bit_for_bit() {
    let (v, dt, gap) = (1.0, 2e-7, 1e-6);
    // Disc a at the right side of the cell moving right, disc b at the left side moving left:
    // they meet at the seam x = 3 ≡ 2. Away from the seam: b at its image, b + L.
    let (xa, xb) = (3.0 - R - gap, 2.0 + R + gap);
    let table = || hertz_table(RollingModel::None);
    let (mut seam, mut away) =
        seam_and_away(|p| params(dt, p), table, (xa, 0.5 * v), (xb, -0.5 * v));
    let (mut delta_max, mut touched, mut crossed_seam) = (0.0f64, false, false);
    for _ in 0..100_000 {
        step_both(&mut seam, &mut away);
        let pa = away.particles();
        crossed_seam |= !seam.images().is_empty() && seam.pairs().is_empty();
        let overlap = 2.0 * R - (pa.position[1].x - pa.position[0].x);
        if overlap > 0.0 {
            touched = true;
            delta_max = delta_max.max(overlap);
        } else if touched {
            break;
        }
    }
    assert!(
        touched && crossed_seam,
        "the pair never met across the seam"
    );
    // δ_max = (15 m* v² / (16 E* √R*))^{2/5}, m* = m/2, R* = R/2, E* = E / (2 (1 − ν²)).
    let (m_eff, r_eff, e_star) = (0.5 * disc_mass(R), 0.5 * R, E / (2.0 * (1.0 - NU * NU)));
    let delta = (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4);
    // 1 %: E instead of E* or R instead of R* moves δ_max by > 20 %; a force of the wrong
    // sign across the seam never stops the discs.
    assert!(rel(delta_max, delta) < 0.01, "δ_max {delta_max} vs {delta}");
    // Elastic, undamped: they part at the speed they met.
    let u = &seam.particles().velocity;
    assert!(rel(u[0].x - u[1].x, -v) < 0.01, "{u:?}");
}

#[test]
fn rolling_spring_across_the_seam_keeps_its_history_and_holds_the_pair() {
    // Two touching discs across the seam, one spun: the EPSD spring loads, its torque on the
    // first body opposes ω_a − ω_b, and the slot survives the rebuilds of the lists (forced
    // every step by the paper's linked list).
    let dt = 1e-6;
    let p = Params {
        broad_phase: BroadPhase::LinkedList,
        ..params(dt, true)
    };
    let mut w = World::new(p, hertz_table(RollingModel::Epsd)).unwrap();
    let overlap = 1e-5;
    w.add_disc(DiscInit {
        omega: 1.0,
        ..disc(3.0 - R + 0.5 * overlap, 0.0)
    })
    .unwrap();
    w.add_disc(disc(2.0 + R - 0.5 * overlap, 0.0)).unwrap();
    w.step().unwrap();
    assert_eq!(w.images().len(), 1);
    let m0 = w.images().model[0].slots[SLOT_ROLLING];
    assert!(m0 < 0.0, "the spring opposes ω_a − ω_b > 0: {m0}");
    for _ in 0..20 {
        w.step().unwrap();
    }
    let m = w.images().model[0].slots[SLOT_ROLLING];
    assert!(
        m < m0,
        "the spring kept loading across rebuilds: {m0} then {m}"
    );
    // The pure torque on each disc is the spring's, with opposite signs.
    assert_eq!(w.images().model[0].torque.signum(), -1.0);
}

/// A JKR-bonded pair of discs turning as a dimer among 1098 idle discs (more than one chunk, so
/// that the broad phase reorders the discs by cell), one disc spun against the other so that
/// the EPSD rolling spring is loaded. As the dimer turns, the cell order of its two discs flips
/// every half turn; with the reordering at every build the spring must be seen from the new
/// first disc each time (its torque's sign turned) to give the run without reordering.
fn dimer(reorder: u32) -> Vec<(f64, f64)> {
    let extra = MaterialModel {
        restitution: Some(0.5),
        rolling_friction: Some(0.2),
        surface_energy: Some(0.2),
        ..MaterialModel::default()
    };
    let table = hm_table(RollingModel::Epsd, AdhesionModel::Jkr, extra);
    let p = Params {
        reorder_interval: reorder,
        ..params(1e-5, false)
    };
    let mut w = World::new(p, table).unwrap();
    // Idle discs on a grid around the origin, the dimer at its centre (0.5, 0.5).
    for k in 0..1098 {
        let (ix, iy) = (k % 33, k / 33);
        let x = Vec2::new(0.3 + 0.012 * ix as f64, 0.3 + 0.012 * iy as f64);
        if (x - Vec2::splat(0.5)).length() > 0.03 {
            w.add_disc(DiscInit {
                position: x,
                velocity: Vec2::ZERO,
                omega: 0.0,
                radius: R,
                material: 0,
            })
            .unwrap();
        }
    }
    let omega = 10.0; // rad/s, the dimer's turn
    let half = R - 5e-8; // the discs overlap by 1e-7 m: the bond forms at once
    for (sign, spin) in [(1.0, 5.0), (-1.0, 0.0)] {
        let r = Vec2::new(sign * half, 0.0);
        w.add_disc(DiscInit {
            position: Vec2::splat(0.5) + r,
            velocity: Vec2::new(-omega * r.y, omega * r.x),
            omega: omega + spin,
            radius: R,
            material: 0,
        })
        .unwrap();
    }
    let n = w.particles().len();
    let ids = [n as u32 - 2, n as u32 - 1];
    // Opposite torques ±T on the two discs, held by the rolling spring alone (the tangential
    // force turns both discs the same way).
    let mut torque = vec![0.0; n];
    (torque[n - 2], torque[n - 1]) = (TORQUE, -TORQUE);
    w.set_external_forces(&vec![Vec2::ZERO; n], Some(&torque))
        .unwrap();
    let mut out = Vec::new();
    let mut order = Vec::new();
    for k in 0..70_000 {
        w.step().unwrap();
        if k % 1000 == 0 {
            let p = w.particles();
            let at = |id| p.id.iter().position(|&x| x == id).unwrap();
            let (a, b) = (at(ids[0]), at(ids[1]));
            out.push((p.omega[a], p.omega[b]));
            order.push(a < b);
            assert!(
                (p.position[a] - p.position[b]).length() < 2.0 * R,
                "the bond broke"
            );
        }
    }
    // The spring holds the torque: |M_k| = T at rest (on the first disc, whichever it is).
    let m = (w.pairs().model.iter())
        .map(|h| h.slots[SLOT_ROLLING])
        .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
    assert!(rel(m.abs(), TORQUE) < 0.05, "M_k {m} vs T {TORQUE}");
    if reorder > 0 {
        let flips = order.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(flips >= 2, "the pair's order flipped {flips} times");
    }
    out
}

/// The torque on each disc of the dimer (N·m), below the rolling limit μ_r R* F (≈ 5e-6 N·m
/// at the JKR contact's equilibrium).
const TORQUE: f64 = 2e-6;

#[test]
fn reordering_the_discs_turns_a_rolling_spring_seen_from_its_other_disc() {
    let (plain, reordered) = (dimer(0), dimer(1));
    // The spring brought the spins together from 15 and 10 rad/s.
    let (a, b) = *plain.last().unwrap();
    assert!((a - b).abs() < 1e-3, "spins {a}, {b}");
    for (k, (p, q)) in plain.iter().zip(&reordered).enumerate() {
        // Different numbering, different order of nothing but independent discs: the dimer's
        // spins agree to round-off (a spring of the wrong sign after a flip changes them by
        // rad/s).
        assert!(
            (p.0 - q.0).abs() < 1e-9 && (p.1 - q.1).abs() < 1e-9,
            "sample {k}: {p:?} vs {q:?}"
        );
    }
}

/// Without rolling resistance, with `adhesion`.
fn adhesive_table(adhesion: AdhesionModel, extra: MaterialModel) -> MaterialTable {
    hm_table(RollingModel::None, adhesion, extra)
}

/// Two discs overlapping by `overlap` (m) across the seam pull apart at `v` (m/s), step by
/// step with the bits of the same pair in the open domain; returns the gap (m) at the start of
/// the last step in which they still attracted each other.
fn part_across_the_seam(table: impl Fn() -> MaterialTable, v: f64, dt: f64, overlap: f64) -> f64 {
    let (xa, xb) = (3.0 - R + 0.5 * overlap, 2.0 + R - 0.5 * overlap);
    // A skin of 0.1 mm, below the bridge's reach.
    let params = |periodic| Params {
        broad_phase: BroadPhase::VerletCells { skin: Some(1e-4) },
        ..params(dt, periodic)
    };
    let (mut seam, mut away) = seam_and_away(params, table, (xa, -0.5 * v), (xb, 0.5 * v));
    let mut last_bonded = None;
    // The force of a step is computed at the positions before it.
    let mut gap_before = -overlap;
    for _ in 0..2_000_000 {
        step_both(&mut seam, &mut away);
        let pa = away.particles();
        let gap = (pa.position[1].x - pa.position[0].x) - 2.0 * R;
        let bonded = (seam.images().state.first()).is_some_and(|s| s.force != Vec2::ZERO);
        if bonded {
            last_bonded = Some(gap_before);
        } else if last_bonded.is_some() && gap > 0.0 {
            return last_bonded.unwrap_or(0.0);
        }
        gap_before = gap;
    }
    panic!("the discs never parted (last bonded at gap {last_bonded:?})");
}

#[test]
fn jkr_pair_across_the_seam_parts_at_the_pull_off_gap_with_the_bits_of_the_shifted_pair() {
    // The bond (its slot carried by the image pair) holds across a gap until the JKR pull-off
    // overlap δ_c = −(3/4) c (c R*/4)^{1/3}, c = 2√(πγ/E*).
    let gamma = 0.05;
    let extra = MaterialModel {
        surface_energy: Some(gamma),
        ..MaterialModel::default()
    };
    let gap = part_across_the_seam(
        || adhesive_table(AdhesionModel::Jkr, extra),
        0.5,
        4e-9,
        1e-7,
    );
    let (r_eff, e_star) = (0.5 * R, E / (2.0 * (1.0 - NU * NU)));
    let c = 2.0 * (std::f64::consts::PI * gamma / e_star).sqrt();
    let delta_c = -0.75 * c * (c * r_eff / 4.0).cbrt();
    // 1 %: a bond dropped at δ = 0, or a pull-off of the wrong R*, parts elsewhere.
    assert!(
        rel(-gap, delta_c) < 0.01,
        "parted at gap {gap}, δ_c {delta_c}"
    );
}

#[test]
fn liquid_bridge_across_the_seam_holds_beyond_the_skin_to_its_rupture_distance() {
    // A bridge of V = 1e-9 m³ ruptures at s_c = V^{1/3} = 1 mm, ten skins: the periodic broad
    // phase must keep the pair within R_a + R_b + skin + s_c, as the open one does.
    let extra = MaterialModel {
        liquid_volume: Some(1e-9),
        surface_tension: Some(0.072),
        ..MaterialModel::default()
    };
    let gap = part_across_the_seam(
        || adhesive_table(AdhesionModel::Capillary, extra),
        1.0,
        2e-7,
        1e-7,
    );
    // Within one step's travel (v Δt = 2e-7 m) below s_c.
    assert!(gap < 1e-3 && gap > 1e-3 - 3e-7, "parted at gap {gap}");
}
