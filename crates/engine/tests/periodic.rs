//! Periodic and Lees–Edwards boundaries (crate::boundary): discs crossing a periodic side, the
//! force of a contact across a seam, conservation in a periodic gas, and the broad phase
//! against an all-pairs minimum-image search.

mod common;

use common::*;
use dem2d_engine::broad_phase::periodic::PeriodicBuilder;
use dem2d_engine::contact::store::PairList;
use dem2d_engine::*;
use proptest::prelude::{any, prop_assert, prop_assert_eq, prop_assume, proptest, ProptestConfig};

/// L = 0.1 m square cell [0, 0.1]², periodic along the given axes, with shear rate γ̇.
fn periodic_params(dt: f64, x: bool, y: bool, shear_rate: f64) -> Params {
    Params {
        domain: Some(Aabb::from_corners(Vec2::ZERO, Vec2::splat(0.1))),
        periodic: Periodicity { x, y, shear_rate },
        broad_phase: BroadPhase::VerletCells { skin: None },
        ..free_params(dt)
    }
}

const L: f64 = 0.1;

#[test]
fn a_disc_leaving_through_a_periodic_side_comes_back_at_x_minus_l_with_its_velocity() {
    let dt = 1e-5;
    let mut w = World::new(periodic_params(dt, true, false, 0.0), table(0.1, 0.5, 0.0)).unwrap();
    let v = Vec2::new(3.0, 0.25);
    let x0 = Vec2::new(0.097, 0.05);
    w.add_disc(disc(x0, v, R)).unwrap();
    let mut crossed = false;
    for n in 1..=400u32 {
        w.step().unwrap();
        let x = w.particles().position[0];
        let free = x0 + v * (n as f64 * dt);
        // Before the next neighbour-list build the disc may be past the side by < skin/2;
        // at a build it is brought back to x − L.
        if x.x < 0.05 {
            crossed = true;
            assert!(
                (x - (free - Vec2::new(L, 0.0))).length() < 1e-12,
                "{x} vs {free}"
            );
        } else {
            assert!((x - free).length() < 1e-12);
            assert!(
                x.x - L < 0.5 * 0.2 * R,
                "past the side by more than skin/2: {x}"
            );
        }
        assert_eq!(
            w.particles().velocity[0],
            v,
            "the velocity is kept bit for bit"
        );
    }
    assert!(crossed, "the disc never came back");
}

#[test]
fn a_disc_crossing_a_sheared_side_gets_the_lees_edwards_shift() {
    // γ̇ = 20 1/s on L = 0.1 m: the image above moves at γ̇ L = 2 m/s.
    let dt = 1e-5;
    let gamma = 20.0;
    let mut w = World::new(periodic_params(dt, true, true, gamma), table(0.1, 0.5, 0.0)).unwrap();
    let v = Vec2::new(0.5, 2.0);
    w.add_disc(disc(Vec2::new(0.05, 0.099), v, R)).unwrap();
    let mut back = false;
    for _ in 0..200 {
        w.step().unwrap();
        let p = w.particles();
        if p.position[0].y < 0.05 {
            // Came back through the bottom: v_x − γ̇ L_y, x − s(t_build).
            back = true;
            assert_eq!(p.velocity[0].y, v.y);
            assert!((p.velocity[0].x - (v.x - gamma * L)).abs() < 1e-12);
        }
    }
    assert!(back);
    let b = *w.boundary().unwrap();
    // The offset is γ̇ L_y t modulo L_x.
    let t = w.time();
    assert!((w.lees_edwards_offset().rem_euclid(L) - (gamma * L * t).rem_euclid(L)).abs() < 1e-12);
    assert_eq!(b.shear_speed, gamma * L);
}

/// Steps a pair a/b for `steps` steps and returns (x_a, v_a, ω_a, x_b, v_b, ω_b).
fn run_pair(mut w: World, steps: usize) -> [Vec2; 4] {
    for _ in 0..steps {
        w.step().unwrap();
    }
    let p = w.particles();
    [p.position[0], p.velocity[0], p.position[1], p.velocity[1]]
}

#[test]
fn a_contact_across_the_seam_feels_what_it_feels_inside_the_cell() {
    // Discs touching across x = 0 (a near 0, b near L), sliding and spinning, against the same
    // pair shifted into the middle of an open box. 300 steps: loading, sliding, history.
    let dt = 2e-6;
    let (va, vb) = (Vec2::new(-0.02, 0.3), Vec2::new(0.05, -0.2));
    let a = |shift: f64| disc(Vec2::new(0.0042 + shift, 0.05), va, R);
    let b = |shift: f64| disc(Vec2::new(L - 0.0054 + shift, 0.0497), vb, R);
    let mut per = World::new(periodic_params(dt, true, true, 0.0), table(0.1, 0.3, 0.0)).unwrap();
    per.add_disc(DiscInit {
        omega: 5.0,
        ..a(0.0)
    })
    .unwrap();
    per.add_disc(b(0.0)).unwrap();
    let mut open = World::new(free_params(dt), table(0.1, 0.3, 0.0)).unwrap();
    open.add_disc(DiscInit {
        omega: 5.0,
        ..a(0.05)
    })
    .unwrap();
    open.add_disc(b(0.05 - L)).unwrap();
    let [xa, va1, xb, vb1] = run_pair(per, 300);
    let [ya, wa1, yb, wb1] = run_pair(open, 300);
    assert!(va1 != va, "the discs interacted");
    let close = |p: Vec2, q: Vec2| (p - q).length() <= 1e-12 * q.length().max(1e-3);
    assert!(close(va1, wa1), "{va1} vs {wa1}");
    assert!(close(vb1, wb1), "{vb1} vs {wb1}");
    // Positions agree modulo the shift into the box.
    let da = xa - (ya - Vec2::new(0.05, 0.0));
    let db = xb - (yb - Vec2::new(0.05 - L, 0.0));
    for d in [da, db] {
        let d = Vec2::new(d.x - (d.x / L).round() * L, d.y);
        assert!(d.length() < 1e-13, "{d}");
    }
}

#[test]
fn a_contact_across_the_sheared_seam_sees_the_image_velocity() {
    // a near the top, b near the bottom seen above a at x_b + s with v_b + γ̇ L; against a
    // pair in an open box with b placed and moving as that image.
    let dt = 2e-6;
    let gamma = 10.0;
    let xa = Vec2::new(0.05, L - 0.004);
    let xb = Vec2::new(0.0505, 0.0055);
    let v0 = Vec2::ZERO;
    let mut per = World::new(periodic_params(dt, true, true, gamma), table(0.1, 0.3, 0.0)).unwrap();
    per.add_disc(disc(xa, v0, R)).unwrap();
    per.add_disc(disc(xb, v0, R)).unwrap();
    let mut open = World::new(free_params(dt), table(0.1, 0.3, 0.0)).unwrap();
    open.add_disc(disc(xa, v0, R)).unwrap();
    // At t = 0 the offset is 0: the image is at x_b + (0, L), moving at (γ̇ L, 0).
    open.add_disc(disc(xb + Vec2::new(0.0, L), Vec2::new(gamma * L, 0.0), R))
        .unwrap();
    for _ in 0..50 {
        per.step().unwrap();
        open.step().unwrap();
    }
    let (p, q) = (per.particles(), open.particles());
    let close = |a: Vec2, b: Vec2| (a - b).length() <= 1e-12 * b.length().max(1e-3);
    assert!(p.velocity[0] != v0);
    assert!(
        close(p.velocity[0], q.velocity[0]),
        "{} vs {}",
        p.velocity[0],
        q.velocity[0]
    );
    assert!(close(
        p.velocity[1] + Vec2::new(gamma * L, 0.0),
        q.velocity[1]
    ));
    assert!(close(
        p.position[1] + Vec2::new(per.lees_edwards_offset(), L),
        q.position[1]
    ));
}

#[test]
fn an_elastic_gas_in_a_periodic_cell_conserves_energy_and_momentum() {
    // 30 frictionless elastic discs at an area fraction of 0.24, random velocities of zero
    // mean (1 m/s), 1e5 steps of 0.0036 Δt_critical (each disc crosses a side about once).
    let mut rng = Rng::seed_from_u64(3);
    let params = periodic_params(1e-6, true, true, 0.0);
    let mut w = World::new(params, table(0.0, 0.0, 0.0)).unwrap();
    let mut placed: Vec<Vec2> = Vec::new();
    let mut vs: Vec<Vec2> = Vec::new();
    while placed.len() < 30 {
        let p = Vec2::new(rng.range(0.0, L), rng.range(0.0, L));
        let b = w.boundary().copied().unwrap();
        if placed
            .iter()
            .all(|&q| b.nearest(p, q, 0.0).length() > 2.0 * R)
        {
            placed.push(p);
            vs.push(Vec2::new(rng.normal(), rng.normal()));
        }
    }
    let mean = vs.iter().fold(Vec2::ZERO, |a, &v| a + v) / vs.len() as f64;
    for (p, v) in placed.iter().zip(&vs) {
        w.add_disc(disc(*p, *v - mean, R)).unwrap();
    }
    let momentum = |w: &World| {
        let p = w.particles();
        (0..p.len()).fold(Vec2::ZERO, |a, i| a + p.velocity[i] * p.mass[i])
    };
    let scale: f64 = {
        let p = w.particles();
        (0..p.len())
            .map(|i| p.mass[i] * p.velocity[i].length())
            .sum()
    };
    let s0 = w.step_with_summary().unwrap();
    let p0 = momentum(&w);
    let mut across = 0;
    for k in 0..100_000 {
        w.step().unwrap();
        if k % 100 == 0 {
            w.for_each_contact(|c| across += (c.shift != Vec2::ZERO) as usize);
        }
    }
    assert!(across > 0, "no contact across a seam was ever seen");
    let s1 = w.step_with_summary().unwrap();
    let drift = rel(s1.total_energy(), s0.total_energy());
    assert!(drift < 1e-3, "energy drift {drift:e}");
    let dp = (momentum(&w) - p0).length();
    assert!(
        dp < 1e-12 * scale,
        "momentum changed by {dp:e} (scale {scale:e})"
    );
    // Pairs across the seams did occur.
    assert!(w.builds() > 10);
}

/// All pairs (i < j) within R_i + R_j + skin under the minimum image, with that image's
/// separation.
fn brute_force(b: &Boundary, s: f64, x: &[Vec2], r: &[f64], skin: f64) -> Vec<(u32, u32, Vec2)> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let d = b.nearest(x[i], x[j], s);
            let cut = r[i] + r[j] + skin;
            if d.length_squared() <= cut * cut {
                out.push((i as u32, j as u32, d));
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn periodic_broad_phase_finds_exactly_the_minimum_image_pairs(
        seed in 0u64..1_000_000,
        n in 2usize..300,
        axes in 0usize..3,
        sheared in any::<bool>(),
        offset_kind in 0usize..4,
        lx in 0.04f64..0.2,
        ly in 0.04f64..0.2,
    ) {
        let (px, py) = match axes { 0 => (true, false), 1 => (false, true), _ => (true, true) };
        let shear = if sheared && px && py { 3.0 } else { 0.0 };
        let cell = Aabb::from_corners(Vec2::new(-0.01, 0.02), Vec2::new(-0.01 + lx, 0.02 + ly));
        let b = Boundary::new(&Periodicity { x: px, y: py, shear_rate: shear }, Some(&cell)).unwrap();
        // Offsets near 0, L_x/2 and L_x, and one anywhere.
        let s = if shear == 0.0 { 0.0 } else {
            [1e-9, 0.5 * lx, lx - 1e-9, 0.37 * lx][offset_kind]
        };
        let mut rng = Rng::seed_from_u64(seed);
        let r: Vec<f64> = (0..n).map(|_| rng.range(0.002, 0.005)).collect();
        let skin = 0.001;
        // Positions in the cell along periodic axes, anywhere in a box 3 × larger along open ones.
        let x: Vec<Vec2> = (0..n).map(|_| {
            let ax = if px { rng.range(cell.min.x, cell.max.x) } else { rng.range(-0.1, 0.2) };
            let ay = if py { rng.range(cell.min.y, cell.max.y) } else { rng.range(-0.1, 0.2) };
            Vec2::new(ax, ay)
        }).collect();
        // Cells need 2 (2 R_max + skin) across each periodic axis.
        let c = 2.0 * 0.005 + skin;
        prop_assume!((!px || lx >= 2.0 * c) && (!py || ly >= 2.0 * c));
        let mut pairs = PairList::default();
        let mut images = ImagePairs::default();
        PeriodicBuilder::default()
            .build(&b, s, &x, &r, skin, &mut pairs, &mut images, None)
            .unwrap();
        let mut found: Vec<(u32, u32, Vec2)> = Vec::new();
        for i in 0..n {
            for k in pairs.row(i) {
                let j = pairs.j[k];
                found.push((i as u32, j, x[j as usize] - x[i]));
            }
        }
        for k in 0..images.len() {
            let (i, j) = (images.i[k], images.j[k]);
            prop_assert!(images.image[k] != [0, 0]);
            found.push((i, j, x[j as usize] + b.shift(images.image[k], s) - x[i as usize]));
        }
        found.sort_by_key(|e| (e.0, e.1));
        let want = brute_force(&b, s, &x, &r, skin);
        prop_assert_eq!(found.len(), want.len(), "pair counts");
        for (f, w) in found.iter().zip(&want) {
            prop_assert_eq!((f.0, f.1), (w.0, w.1));
            prop_assert!((f.2 - w.2).length() < 1e-12, "separation {} vs {}", f.2, w.2);
        }
    }
}

#[test]
fn a_sheared_cell_with_the_affine_skin_test_misses_no_contact() {
    // A dense layer sheared fast (γ̇ L_y = 5 m/s) with random velocities: at every step, the
    // touching pairs found by an all-pairs minimum-image search are exactly those the lists
    // report (the skin test measures displacements from the affine flow).
    let dt = 2e-6;
    let gamma = 50.0;
    let mut w = World::new(periodic_params(dt, true, true, gamma), table(0.1, 0.5, 0.0)).unwrap();
    let mut rng = Rng::seed_from_u64(5);
    for i in 0..9 {
        for j in 0..9 {
            let p = Vec2::new(0.0056 + 0.0111 * i as f64, 0.0056 + 0.0111 * j as f64);
            let v = Vec2::new(
                gamma * (p.y - 0.05) + rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
            );
            w.add_disc(disc(p, v, R)).unwrap();
        }
    }
    let mut touching_steps = 0;
    for _ in 0..3000 {
        w.step().unwrap();
        let b = *w.boundary().unwrap();
        let s = w.lees_edwards_offset();
        let p = w.particles();
        let mut brute = 0;
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                if b.nearest(p.position[i], p.position[j], s).length() < 2.0 * R {
                    brute += 1;
                }
            }
        }
        let mut listed = 0;
        w.for_each_contact(|c| listed += matches!(c.b, Partner::Disc(_)) as usize);
        assert_eq!(listed, brute, "step {}", w.step_count());
        touching_steps += brute;
    }
    assert!(
        touching_steps > 1000,
        "the discs collided ({touching_steps} contact-steps)"
    );
    assert!(w.builds() > 3);
}
