//! The broad phase finds exactly the all-pairs set on random polydisperse
//! packings (property test, 256 cases, radius ratio up to 3, overlapping and coincident discs,
//! sometimes a far outlier that makes the cell layout grow its cells).
//!
//! Checked for the paper's linked list ([`LinkedCellList`], P1) and the flat [`CellGrid`], both
//! directly (own cell + 8 neighbours, cut-off R_i + R_j) and through
//! [`NeighborBuilder::build_pairs`] with skin 0 and skin > 0, against the O(M²) loop with the
//! same cut-off test. Any difference fails: a cell side below 2R_max + skin, a neighbour block
//! clipped wrongly at the border, an off-by-one in the cell index of a disc on a cell boundary,
//! a pair counted twice or with i > j. The builder's rows must be sorted (the force sums rely on
//! it for a fixed order).
//!
//! Then a World run with the linked list and with Verlet cells on a settling packing must see
//! the same contact count every step and bit-identical states: both give each disc's pairs in
//! ascending order and a non-touching candidate adds exactly +0 to the sums.

mod common;
use common::*;
use dem2d_engine::broad_phase::neighbors::{CellMethod, NeighborBuilder};
use dem2d_engine::broad_phase::{CellGrid, CellLayout, LinkedCellList};
use dem2d_engine::contact::PairList;
use dem2d_engine::*;
use proptest::prelude::*;
use std::collections::BTreeSet;

type Pairs = BTreeSet<(usize, usize)>;

fn brute_force(x: &[Vec2], r: &[f64], skin: f64) -> Pairs {
    let mut set = Pairs::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let cut = r[i] + r[j] + skin;
            if (x[j] - x[i]).length_squared() <= cut * cut {
                set.insert((i, j));
            }
        }
    }
    set
}

/// Pairs from a cell structure's `for_each_near`, cut-off R_i + R_j + skin.
fn from_cells(
    x: &[Vec2],
    r: &[f64],
    skin: f64,
    near: impl Fn(&CellLayout, Vec2, &mut dyn FnMut(usize)),
    layout: &CellLayout,
) -> Pairs {
    let mut set = Pairs::new();
    for i in 0..x.len() {
        near(layout, x[i], &mut |j| {
            let cut = r[i] + r[j] + skin;
            if j > i && (x[j] - x[i]).length_squared() <= cut * cut {
                assert!(set.insert((i, j)), "pair ({i}, {j}) visited twice");
            }
        });
    }
    set
}

fn from_builder(
    method: CellMethod,
    x: &[Vec2],
    r: &[f64],
    skin: f64,
    pool: Option<&dem2d_engine::Threads>,
) -> Pairs {
    let mut builder = NeighborBuilder::default();
    let mut pairs = PairList::default();
    assert!(builder.build_pairs(method, x, r, skin, &mut pairs, pool));
    assert_eq!(pairs.discs(), x.len());
    let mut set = Pairs::new();
    for i in 0..x.len() {
        let row = &pairs.j[pairs.row(i)];
        assert!(row.windows(2).all(|w| w[0] < w[1]), "row {i} not sorted");
        for &j in row {
            assert!(j as usize > i);
            set.insert((i, j as usize));
        }
    }
    set
}

/// A random packing: `n` discs with radii in [r_min, ratio·r_min] in a square box whose side
/// makes the packing fraction between ~3 % and ~200 % (dense cases overlap heavily); some discs
/// are copies of others at a tiny offset or at the same centre; optionally one far outlier.
#[derive(Debug, Clone)]
struct Packing {
    x: Vec<Vec2>,
    r: Vec<f64>,
}

fn packing() -> impl Strategy<Value = Packing> {
    (
        1usize..160,
        1e-3f64..1e-2,
        1.0f64..=3.0,
        0.5f64..8.0,
        prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 160),
        0usize..6,
        any::<bool>(),
        -1.0f64..1.0,
    )
        .prop_map(|(n, r_min, ratio, spread, u, copies, outlier, offset)| {
            let side = spread * r_min * (n as f64).sqrt() * 2.0;
            let origin = Vec2::splat(offset);
            let mut x: Vec<Vec2> = u[..n]
                .iter()
                .map(|&(a, b, _)| origin + Vec2::new(a, b) * side)
                .collect();
            let mut r: Vec<f64> = u[..n]
                .iter()
                .map(|&(_, _, c)| r_min * (1.0 + (ratio - 1.0) * c))
                .collect();
            for k in 0..copies.min(n) {
                let shift = if k % 2 == 0 { 0.0 } else { 1e-3 * r_min };
                x.push(x[k] + Vec2::new(shift, 0.0));
                r.push(r[k]);
            }
            if outlier {
                x.push(origin + Vec2::new(1e3 * side, -5e2 * side));
                r.push(r_min);
            }
            Packing { x, r }
        })
}

proptest! {
    // No failure file: proptest cannot locate src/ from an integration test and would warn;
    // a failure prints the shrunk case anyway.
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn cells_find_exactly_the_all_pairs_set(p in packing(), skin_frac in 0.0f64..1.0) {
        let (x, r) = (&p.x, &p.r);
        let r_max = r.iter().copied().fold(0.0, f64::max);
        for skin in [0.0, skin_frac * r_max] {
            let expected = brute_force(x, r, skin);
            let layout = CellLayout::covering(x, 2.0 * r_max + skin).unwrap();
            let mut linked = LinkedCellList::default();
            linked.build(&layout, x);
            let got = from_cells(x, r, skin, |l, q, f| linked.for_each_near(l, q, f), &layout);
            prop_assert_eq!(&got, &expected, "LinkedCellList, skin {}", skin);
            let mut grid = CellGrid::default();
            grid.build(&layout, x);
            let got = from_cells(x, r, skin, |l, q, f| grid.for_each_near(l, q, f), &layout);
            prop_assert_eq!(&got, &expected, "CellGrid, skin {}", skin);
            for method in [CellMethod::LinkedList, CellMethod::Grid] {
                let got = from_builder(method, x, r, skin, None);
                prop_assert_eq!(&got, &expected, "{:?}, skin {}", method, skin);
            }
        }
    }
}

/// The builder splits the rows into blocks of 4096 discs over a thread pool: with 10 000 discs
/// (three blocks) the parallel build must give the same list, entry for entry, as the serial one,
/// and both the all-pairs set.
#[test]
fn parallel_build_matches_serial_and_all_pairs() {
    let mut rng = dem2d_engine::Rng::seed_from_u64(11);
    let n = 10_000;
    let r_min = 1e-3;
    let side = 2.0 * r_min * (n as f64).sqrt() * 1.5;
    let x: Vec<Vec2> = (0..n)
        .map(|_| Vec2::new(rng.range(0.0, side), rng.range(0.0, side)))
        .collect();
    let r: Vec<f64> = (0..n).map(|_| rng.range(r_min, 3.0 * r_min)).collect();
    let pool = dem2d_engine::Threads::new(2).unwrap().unwrap();
    for skin in [0.0, 0.5 * r_min] {
        let expected = brute_force(&x, &r, skin);
        assert!(expected.len() > n, "the packing should be dense");
        for method in [CellMethod::LinkedList, CellMethod::Grid] {
            let mut serial = PairList::default();
            let mut parallel = PairList::default();
            assert!(NeighborBuilder::default().build_pairs(
                method,
                &x,
                &r,
                skin,
                &mut serial,
                None
            ));
            assert!(NeighborBuilder::default().build_pairs(
                method,
                &x,
                &r,
                skin,
                &mut parallel,
                Some(&pool)
            ));
            assert_eq!(serial.first, parallel.first);
            assert_eq!(serial.j, parallel.j);
            let got = from_builder(method, &x, &r, skin, Some(&pool));
            println!("{method:?}, skin {skin}: {} pairs", expected.len());
            assert_eq!(got, expected, "{method:?}, skin {skin}");
        }
    }
}

const STEPS: usize = 20_000;

/// A settling, polydisperse (radius ratio 3) packing run with the paper's linked list and with
/// Verlet cells: same contact counts every step, bit-identical states.
#[test]
fn world_linked_list_and_verlet_cells_agree() {
    let run = |broad_phase: BroadPhase| {
        let (r_min, r_max) = (0.5 * R, 1.5 * R);
        let dt = 0.2 * critical_time_step(disc_mass(r_min), K_N);
        let params = Params {
            gravity: Vec2::new(0.0, -9.81),
            no_tension: true,
            broad_phase,
            ..free_params(dt)
        };
        let mut world = World::new(params, table(0.3, 0.45, 0.0)).unwrap();
        add_box(&mut world, 0.12, 0.3);
        let mut rng = dem2d_engine::Rng::seed_from_u64(7);
        let pitch = 2.0 * r_max;
        for b in 0..20 {
            for a in 0..15 {
                let x = Vec2::new(
                    r_max + 0.0005 + a as f64 * pitch,
                    r_max + 0.0005 + b as f64 * pitch,
                );
                let v = Vec2::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2));
                world.add_disc(disc(x, v, rng.range(r_min, r_max))).unwrap();
            }
        }
        let mut counts = Vec::new();
        let mut states = Vec::new();
        for n in 0..STEPS {
            let s = world.step_with_summary().unwrap();
            counts.push((s.contacts, s.wall_contacts));
            if n % 1000 == 999 {
                states.push(state_bits(&world));
            }
        }
        (counts, states, world.builds())
    };
    let (c_ll, s_ll, b_ll) = run(BroadPhase::LinkedList);
    let (c_vc, s_vc, b_vc) = run(BroadPhase::VerletCells { skin: None });
    println!(
        "contacts at the end: {:?} (linked list) vs {:?} (Verlet); builds {b_ll} vs {b_vc}",
        c_ll.last(),
        c_vc.last()
    );
    assert!(
        c_ll.last().unwrap().0 > 200,
        "the packing should be in contact"
    );
    assert!(b_vc < b_ll / 5, "the Verlet list should rebuild rarely");
    for (n, (a, b)) in c_ll.iter().zip(&c_vc).enumerate() {
        assert_eq!(a, b, "contact counts differ at step {n}");
    }
    for (k, (a, b)) in s_ll.iter().zip(&s_vc).enumerate() {
        assert!(a == b, "states differ after {} steps", 1000 * (k + 1));
    }
}
