//! Determinism.
//!
//! 1. Two runs of the same set-up — a closed box with friction and damping, a source inserting
//!    discs of random radii, a sink removing some — give bit-identical positions, velocities,
//!    angles and spins after 4000 steps, and identical summaries every step. Any dependence on
//!    addresses, hash-map order, uninitialised or stale scratch memory, or an unseeded generator
//!    breaks it.
//! 2. The same run with 1, 2 and 3 threads is bit-identical too: the sweep cuts the discs into
//!    blocks, several per thread, computes the pairs that cross a cut first and sums every disc's
//!    forces in the same order whatever the cut (see the engine's `sweep` module), so the thread
//!    count cannot change any rounding. The test uses 12 000 discs (12 chunks of 1024, the
//!    parallel neighbour build and the reordering of discs along the cells) for 200 steps; a
//!    second set-up, a strip 3000 discs wide cut into 7 blocks, has pairs that reach past the
//!    next block.

mod common;
use common::*;
use dem2d_engine::*;

fn inlet_run() -> (StateBits, Vec<StepSummary>, u64, u64) {
    let params = Params {
        dt: 1.6e-5,
        gravity: Vec2::new(0.0, -9.81),
        global_damping: 0.1,
        no_tension: true,
        broad_phase: BroadPhase::VerletCells { skin: None },
        seed: 42,
        ..Params::default()
    };
    let mut world = World::new(params, table(0.1, 0.45, 0.0)).unwrap();
    add_box(&mut world, 0.2, 0.2);
    // A tilted guide plate across the middle.
    world
        .add_wall(Wall::fixed(
            "guide",
            Vec2::new(0.02, 0.12),
            Vec2::new(0.14, 0.08),
            0,
        ))
        .unwrap();
    world
        .add_source(Source {
            name: "inlet".into(),
            region: Aabb::from_corners(Vec2::new(0.01, 0.15), Vec2::new(0.12, 0.19)),
            rate: 20_000.0,
            initial: 40,
            start: 0.0,
            end: f64::INFINITY,
            max_count: Some(400),
            velocity: Vec2::new(1.0, -1.5),
            omega: 0.0,
            size: SizeDistribution::Uniform {
                min: 0.6 * R,
                max: 1.2 * R,
            },
            material: 0,
            attempts: 20,
            seed: 9,
        })
        .unwrap();
    world.add_sink(Sink {
        name: "corner".into(),
        region: Aabb::from_corners(Vec2::new(0.16, 0.0), Vec2::new(0.2, 0.04)),
        removed: 0,
        mass_removed: 0.0,
    });
    let mut summaries = Vec::new();
    for _ in 0..4000 {
        summaries.push(world.step_with_summary().unwrap());
    }
    let inserted = world.sources().map(|(_, s)| s.inserted).sum();
    let removed = world.sinks()[0].removed;
    (state_bits(&world), summaries, inserted, removed)
}

#[test]
fn two_runs_are_bit_identical() {
    let a = inlet_run();
    let b = inlet_run();
    let contacts: usize = a.1.iter().map(|s| s.contacts + s.wall_contacts).sum();
    println!(
        "discs {} (inserted {}, removed {}), contact-steps {contacts}",
        a.0.len(),
        a.2,
        a.3
    );
    assert!(a.2 >= 100, "the source should have inserted discs");
    assert!(contacts > 1000, "the discs should collide");
    assert_eq!(a.2, b.2);
    assert_eq!(a.3, b.3);
    assert!(a.1 == b.1, "summaries differ");
    assert!(a.0 == b.0, "states differ");
}

/// Polydisperse discs unless `alike` is given: then all of radius R, stepped with the
/// monodisperse sweep if `alike` is true and the general one if false.
fn big_run(
    threads: usize,
    nx: usize,
    ny: usize,
    kernels: Kernels,
    alike: Option<bool>,
) -> (StateBits, Vec<StepSummary>) {
    big_run_lanes(
        threads,
        nx,
        ny,
        kernels,
        alike,
        Lanes::Auto,
        NormalForceMode::Overlap,
    )
    .0
}

/// [`big_run`] that also returns how many sweeps ran their cross pairs as tasks of the blocks'
/// parallel region ([`World::pipelined_sweeps`]).
fn big_run_pipelined(threads: usize, nx: usize, ny: usize) -> ((StateBits, Vec<StepSummary>), u64) {
    let (run, _, pipelined) = big_run_lanes(
        threads,
        nx,
        ny,
        Kernels::best(),
        None,
        Lanes::Auto,
        NormalForceMode::Overlap,
    );
    (run, pipelined)
}

/// [`big_run`] with the law in AVX-512 lanes as `lanes` says; also returns the sweeps that
/// ran in lanes and those that ran their cross pairs in the blocks' region.
fn big_run_lanes(
    threads: usize,
    nx: usize,
    ny: usize,
    kernels: Kernels,
    alike: Option<bool>,
    lanes: Lanes,
    normal_force: NormalForceMode,
) -> ((StateBits, Vec<StepSummary>), u64, u64) {
    let (r_min, r_max) = (if alike.is_some() { R } else { 0.92 * R }, R);
    let dt = 0.1 * critical_time_step(disc_mass(r_min), K_N);
    let params = Params {
        dt,
        gravity: Vec2::new(0.0, -9.81),
        no_tension: true,
        broad_phase: BroadPhase::VerletCells { skin: None },
        threads,
        reorder_interval: 2,
        normal_force,
        ..Params::default()
    };
    let mut world = World::new(params, table(0.3, 0.45, 0.0)).unwrap();
    world.set_monodisperse_path(alike.unwrap_or(true));
    world.set_lanes(lanes);
    let used = world.set_kernels(kernels);
    assert!(
        used == kernels || !kernels.available(),
        "{used:?} for {kernels:?}"
    );
    // Pitch 1.92 R_max, the mean diameter: about half the lattice neighbours start overlapping
    // (by up to 4 % of R), so contacts exist from the first step.
    let pitch = 1.92 * r_max;
    add_box(
        &mut world,
        nx as f64 * pitch + r_max,
        ny as f64 * pitch + 5.0 * r_max,
    );
    let mut rng = dem2d_engine::Rng::seed_from_u64(5);
    // Inserted in a shuffled order (columns first, then rows), so the reordering along the cells
    // changes the arrays.
    for a in 0..nx {
        for b in 0..ny {
            let x = Vec2::new(r_max + a as f64 * pitch, r_max + b as f64 * pitch);
            let v = Vec2::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
            world
                .add_disc(DiscInit {
                    omega: rng.range(-10.0, 10.0),
                    ..disc(x, v, rng.range(r_min, r_max))
                })
                .unwrap();
        }
    }
    let mut summaries = Vec::new();
    summaries.push(world.step_with_summary().unwrap());
    assert_eq!(world.monodisperse_path(), alike == Some(true));
    // Summaries every 5th step only: the others take the sweep's fastest paths (the law in
    // lanes is only for steps without one).
    for k in 1..200 {
        if k % 5 == 0 {
            summaries.push(world.step_with_summary().unwrap());
        } else {
            world.step().unwrap();
        }
    }
    assert!(world.pairs().len() > 2 * 8192, "many pairs");
    let ids = &world.particles().id;
    assert!(
        ids.windows(2).any(|w| w[0] > w[1]),
        "the discs should have been reordered along the cells"
    );
    (
        (state_bits(&world), summaries),
        world.lane_sweeps(),
        world.pipelined_sweeps(),
    )
}

#[test]
fn one_two_and_three_threads_are_bit_identical() {
    let (serial, none) = big_run_pipelined(1, 120, 100);
    assert_eq!(none, 0, "one thread has no cross pairs");
    let last = serial.1.last().unwrap();
    println!(
        "{} discs, {} contacts and {} wall contacts at the last step",
        last.particles, last.contacts, last.wall_contacts
    );
    assert!(last.contacts > 10_000);
    for threads in [2, 3] {
        // Each block's pairs reach only the next block (rows of 120 discs): every sweep runs
        // them as tasks of the blocks' region.
        let (parallel, pipelined) = big_run_pipelined(threads, 120, 100);
        assert_eq!(
            pipelined, 200,
            "sweeps with the cross pairs in the blocks' region"
        );
        assert!(
            serial.1 == parallel.1,
            "summaries differ ({threads} threads)"
        );
        assert!(serial.0 == parallel.0, "states differ ({threads} threads)");
    }
}

#[test]
fn incremental_normal_force_is_bit_identical_on_three_threads() {
    // The normal-force history of the cross pairs is written by the parallel cross-pair tasks
    // (12 chunks, 12 blocks on 3 threads): a task writing another block's history, or none,
    // changes the bits.
    let run = |threads| {
        big_run_lanes(
            threads,
            120,
            100,
            Kernels::best(),
            None,
            Lanes::Auto,
            NormalForceMode::Incremental,
        )
        .0
    };
    let (serial, parallel) = (run(1), run(3));
    assert!(
        serial.1.last().unwrap().contacts > 2000,
        "the discs should touch"
    );
    assert!(serial.1 == parallel.1, "summaries differ");
    assert!(serial.0 == parallel.0, "states differ");
}

#[test]
fn pairs_reaching_past_the_next_block_keep_results_bit_identical() {
    // Rows of 3000 discs: blocks of one or two chunks (1024 discs) are thinner than the reach
    // of a disc's pairs along the disc order.
    let serial = big_run(1, 3000, 4, Kernels::best(), None);
    let (parallel, pipelined) = big_run_pipelined(7, 3000, 4);
    assert_eq!(
        pipelined, 0,
        "the cross pairs should run first, block by block"
    );
    let contacts = serial.1.last().unwrap().contacts;
    println!("{contacts} contacts at the last step");
    assert!(contacts > 2000, "the discs should touch");
    assert!(serial.1 == parallel.1, "summaries differ");
    assert!(serial.0 == parallel.0, "states differ");
}

/// The sweep compiled for `k` against the portable one, bit for bit; fails if the CPU lacks
/// `k` (the callers are ignored on such CPUs, see build.rs).
fn vector_sweep_matches_portable(k: Kernels) {
    assert!(
        k.available(),
        "{}: this CPU lacks it, but the test was built for one that has it",
        k.name()
    );
    let portable = big_run(2, 120, 100, Kernels::Portable, None);
    let vector = big_run(2, 120, 100, k, None);
    assert!(vector.1 == portable.1, "{k:?}: summaries differ");
    assert!(vector.0 == portable.0, "{k:?}: states differ");
}

#[test]
#[cfg_attr(not(dem2d_cpu_avx2), ignore = "needs a CPU with AVX2")]
fn avx2_and_portable_sweeps_are_bit_identical() {
    vector_sweep_matches_portable(Kernels::Avx2);
}

#[test]
#[cfg_attr(not(dem2d_cpu_avx512), ignore = "needs a CPU with AVX-512 F and VL")]
fn avx512_and_portable_sweeps_are_bit_identical() {
    vector_sweep_matches_portable(Kernels::Avx512);
}

#[test]
fn monodisperse_sweep_gives_the_general_sweeps_bits() {
    // Discs all of one radius: the sweep's monodisperse compilation (shared radius, mass and
    // inertia) against the general one, on one and on two threads.
    let general = big_run(1, 120, 100, Kernels::best(), Some(false));
    let contacts = general.1.last().unwrap().contacts;
    assert!(contacts > 10_000, "{contacts} contacts");
    for threads in [1, 2] {
        let mono = big_run(threads, 120, 100, Kernels::best(), Some(true));
        assert!(mono.1 == general.1, "summaries differ ({threads} threads)");
        assert!(mono.0 == general.0, "states differ ({threads} threads)");
    }
}

#[test]
#[cfg_attr(not(dem2d_cpu_avx512), ignore = "needs a CPU with AVX-512 F and VL")]
fn law_in_avx512_lanes_gives_the_pairwise_bits() {
    // Discs all alike on an AVX-512 CPU: the law eight pairs at a time against pair by pair
    // (and the portable sweep), on one and on two threads. Ignored on a CPU without AVX-512
    // (see build.rs), where the lanes cannot run.
    assert!(
        Kernels::Avx512.available(),
        "this CPU lacks AVX-512, but the test was built for one that has it"
    );
    let pairs = big_run_lanes(
        1,
        120,
        100,
        Kernels::Portable,
        Some(true),
        Lanes::Never,
        NormalForceMode::Overlap,
    );
    assert_eq!(pairs.1, 0);
    for threads in [1, 2] {
        let (lanes, ran, _) = big_run_lanes(
            threads,
            120,
            100,
            Kernels::Avx512,
            Some(true),
            Lanes::Always,
            NormalForceMode::Overlap,
        );
        println!("{threads} threads: {ran} sweeps in lanes");
        assert!(ran >= 150, "{ran} sweeps in lanes");
        assert!(
            lanes.1 == pairs.0 .1,
            "summaries differ ({threads} threads)"
        );
        assert!(lanes.0 == pairs.0 .0, "states differ ({threads} threads)");
    }
}
