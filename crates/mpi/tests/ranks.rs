//! The decomposition on 1–4 ranks (threads of one process, `ThreadComm`) against the serial
//! run: the same state hash bit for bit, and in a hot dilute gas whose discs cross the slab
//! boundaries all the time, every disc owned by exactly one rank and the total momentum, summed
//! in the serial order, equal to the serial run's bits at every step.

use dem2d_engine::{DiscInit, DiscKind, MassModel, Params, Rng, Vec2, Wall, World};
use dem2d_mpi::comm::{Comm, ThreadComm};
use dem2d_mpi::{Balance, Grid, Part};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// Runs `make()` split over `ranks` threads for `steps` steps, calling `check(step, part)` on
/// every rank after every step; returns the whole world gathered on rank 0.
fn split_run(
    ranks: usize,
    steps: u64,
    make: impl Fn() -> World + Sync,
    check: impl Fn(u64, &Part<ThreadComm>) + Sync,
) -> World {
    split_run_balanced(Grid::Auto, ranks, steps, Balance::Count, make, check)
}

/// [`split_run`] with the cells shared by `grid` and cut by `balance`.
fn split_run_balanced(
    grid: Grid,
    ranks: usize,
    steps: u64,
    balance: Balance,
    make: impl Fn() -> World + Sync,
    check: impl Fn(u64, &Part<ThreadComm>) + Sync,
) -> World {
    split_run_with(
        grid,
        ranks,
        steps,
        |p| p.set_balance(balance),
        make,
        |_, _| {},
        check,
    )
}

/// [`split_run`] with the cells shared by `grid`, `setup` applied to every rank's part after
/// the split and `before(step, part)` on every rank before every step.
fn split_run_with(
    grid: Grid,
    ranks: usize,
    steps: u64,
    setup: impl Fn(&mut Part<ThreadComm>) + Sync,
    make: impl Fn() -> World + Sync,
    before: impl Fn(u64, &mut Part<ThreadComm>) + Sync,
    check: impl Fn(u64, &Part<ThreadComm>) + Sync,
) -> World {
    std::thread::scope(|s| {
        let handles: Vec<_> = ThreadComm::group(ranks)
            .into_iter()
            .map(|comm| {
                let (make, before, check, setup) = (&make, &before, &check, &setup);
                s.spawn(move || {
                    let mut part = Part::with_grid(comm, make(), grid).expect("split");
                    setup(&mut part);
                    for n in 0..steps {
                        before(n, &mut part);
                        part.step().unwrap_or_else(|e| panic!("step {n}: {e}"));
                        check(n, &part);
                    }
                    part.gather().expect("gather")
                })
            })
            .collect();
        let mut whole = None;
        for h in handles {
            if let Some(w) = h.join().expect("a rank panicked") {
                whole = Some(w);
            }
        }
        whole.expect("rank 0 returns the whole world")
    })
}

fn serial(steps: u64, make: impl Fn() -> World) -> World {
    let mut w = make();
    for _ in 0..steps {
        w.step().expect("serial step");
    }
    w
}

fn collapse() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/collapse.toml");
    let s = dem2d_driver::load(&path, &[]).expect("collapse.toml");
    dem2d_scenario::build_world(&s).expect("collapse world")
}

/// The paper's collapsing tower (1692 discs: above one chunk, so the discs are reordered by
/// cell every 20 builds and the slabs move with them) for 0.16 s, through the collapse of its
/// base at 0.13 s: the same state hash on 1–4 ranks as serially.
#[test]
fn collapse_matches_serial_on_1_to_4_ranks() {
    let steps = 10_000;
    let reference = serial(steps, collapse);
    assert!(
        reference.builds() > 40,
        "{} builds: too few to reorder",
        reference.builds()
    );
    for ranks in 1..=4 {
        let across = AtomicUsize::new(0);
        let whole = split_run(ranks, steps, collapse, |n, part| {
            if n % 100 == 99 {
                across.fetch_max(part.boundary_contacts(), Relaxed);
            }
        });
        let across = across.into_inner();
        // The most a rank had: 19 columns cross a boundary in the standing tower.
        assert!(
            ranks == 1 || across >= 19,
            "{ranks} ranks: {across} across slabs"
        );
        assert_eq!(whole.particles().len(), 1692);
        assert_eq!(
            format!("{:016x}", whole.state_hash()),
            format!("{:016x}", reference.state_hash()),
            "{ranks} ranks"
        );
        assert_eq!(whole.builds(), reference.builds(), "{ranks} ranks: builds");
    }
}

/// A settling bed of the benchmark (2500 discs falling 0.34 m into a bed on the floor, over
/// 0.24 s: the lists rebuilt and the discs reordered as they fall, the bed's contacts crossing
/// the slab boundaries): the same hash on 2 and 3 ranks as serially.
#[test]
fn settling_bed_matches_serial() {
    let make = || dem2d_bench::build(dem2d_bench::Case::Settling, 2500, 1, 1).expect("bed");
    let steps = 15_000;
    let reference = serial(steps, make);
    for ranks in [2, 3] {
        let across = AtomicUsize::new(0);
        let whole = split_run(ranks, steps, make, |n, part| {
            if n % 100 == 99 {
                across.fetch_max(part.boundary_contacts(), Relaxed);
            }
        });
        assert_eq!(whole.state_hash(), reference.state_hash(), "{ranks} ranks");
        let across = across.into_inner();
        // The most a rank had (a bed 50 discs wide has ~100 contacts across a boundary).
        assert!(across >= 40, "{ranks} ranks: {across} across slabs");
    }
}

/// The settling bed on 2 ranks with the slabs cut by work: the serial state hash, and while
/// the bed builds up (resting discs below, falling ones above) the lower rank owns fewer discs
/// than with equal counts.
#[test]
fn work_balanced_slabs_keep_the_serial_bits_and_move_the_cut() {
    let make = || dem2d_bench::build(dem2d_bench::Case::Settling, 2500, 1, 1).expect("bed");
    let steps = 6000;
    let reference = serial(steps, make);
    let owned = |balance| {
        let low = std::sync::Mutex::new(Vec::new());
        let whole = split_run_balanced(Grid::Slabs, 2, steps, balance, make, |n, part| {
            if part.rank() == 0 && n % 500 == 499 {
                low.lock().unwrap().push(part.owned_count());
            }
        });
        assert_eq!(whole.state_hash(), reference.state_hash(), "{balance:?}");
        low.into_inner().unwrap()
    };
    let (count, work) = (owned(Balance::Count), owned(Balance::Work));
    println!("rank 0 owns, by count: {count:?}; by work: {work:?}");
    let fewer = count
        .iter()
        .zip(&work)
        .filter(|(c, w)| (**w as f64) < 0.95 * **c as f64);
    assert!(
        fewer.count() >= 3,
        "the work cut should give the bed's rank fewer discs: {count:?} against {work:?}"
    );
}

/// `[mpi] balance = "time"`: a rank whose steps take longer per unit of modelled work gets
/// less of it at the next cut. Rank 0 is charged 2 ms more per step (a core 10–100 times
/// slower than rank 1's on this bed of 2500 discs, whose steps take tens of µs): cut every
/// build, it must end up owning under a fifth of the discs, where the work model alone gives
/// it 40–50 %; and the state is the serial one, the timings moving only the cuts.
#[test]
fn time_balanced_slabs_give_the_slower_rank_less() {
    let steps = 3000;
    let reference = serial(steps, bed);
    let owned = |balance: Balance| {
        let low = std::sync::Mutex::new(Vec::new());
        let setup = |p: &mut Part<ThreadComm>| {
            p.set_balance(balance);
            p.set_rebalance_every(Some(1));
        };
        let slow = |_: u64, p: &mut Part<ThreadComm>| {
            if p.rank() == 0 {
                p.charge_step_time(2e-3);
            }
        };
        let whole = split_run_with(Grid::Slabs, 2, steps, setup, bed, slow, |n, part| {
            if part.rank() == 0 && n % 500 == 499 {
                low.lock().unwrap().push(part.owned_count());
            }
        });
        assert_eq!(whole.state_hash(), reference.state_hash(), "{balance:?}");
        low.into_inner().unwrap()
    };
    let (work, time) = (owned(Balance::Work), owned(Balance::Time));
    println!("rank 0 of 2 owns, by work: {work:?}; by time with rank 0 slowed: {time:?}");
    let n = bed().particles().len();
    assert!(
        work.iter().all(|&w| w * 10 > n * 3),
        "by the model the lower rank owns 30 % or more: {work:?}"
    );
    assert!(
        time[2..].iter().all(|&t| t * 5 < n),
        "the slowed rank should own under a fifth once cut by time: {time:?}"
    );
}

/// How the slab boundaries moved in a run: per rebuild of rank 0, the count of builds before
/// it, whether the slabs were cut anew and how far (m) the boundaries moved; the largest
/// distance (m) of a boundary from its height after the split; the disc records written at
/// rebuilds with the rebuilds.
#[derive(Default)]
struct CutLog {
    builds: u64,
    heights: Vec<f64>,
    first: Vec<f64>,
    changes: Vec<(u64, bool, f64)>,
    recuts: u64,
    drift: f64,
    cell: f64,
    moved: u64,
    rebuilds: u64,
}

/// The benchmark's settling bed of 2500 discs.
fn bed() -> World {
    dem2d_bench::build(dem2d_bench::Case::Settling, 2500, 1, 1).expect("bed")
}

/// The settling bed of 2500 discs on 2 ranks for `steps` steps with `[mpi] rebalance_every`
/// = `every`: the gathered world and rank 0's [`CutLog`].
fn settling_cuts(every: Option<u64>, steps: u64) -> (World, CutLog) {
    let make = bed;
    let log = std::sync::Mutex::new(CutLog::default());
    let setup = |p: &mut Part<ThreadComm>| {
        p.set_rebalance_every(every);
        if p.rank() == 0 {
            let mut l = log.lock().unwrap();
            (l.heights, l.first) = (p.cut_heights(), p.cut_heights());
        }
    };
    let whole = split_run_with(
        Grid::Slabs,
        2,
        steps,
        setup,
        make,
        |_, _| {},
        |_, part| {
            if part.rank() != 0 {
                return;
            }
            let mut l = log.lock().unwrap();
            let (builds, heights) = (part.world().builds(), part.cut_heights());
            if builds > l.builds {
                // A rebuild of this step, the (builds − 1)-th: the cut is decided before it.
                let moved = (heights.iter().zip(&l.heights))
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let recut = part.timing.recuts > l.recuts;
                l.changes.push((builds - 1, recut, moved));
                (l.builds, l.recuts) = (builds, part.timing.recuts);
            }
            let drift = (heights.iter().zip(&l.first))
                .map(|(a, b)| (a - b).abs())
                .fold(l.drift, f64::max);
            (l.heights, l.drift) = (heights, drift);
            l.cell = l.cell.max(part.row_height());
            (l.moved, l.rebuilds) = (part.timing.moved, part.timing.rebuilds);
        },
    );
    (whole, log.into_inner().unwrap())
}

/// `[mpi] rebalance_every = 3`: the settling bed's slabs are cut anew exactly at the rebuilds
/// whose count of builds before them is a multiple of 3, and the boundary moves by whole rows
/// at some of those between the serial reorderings (every 20 builds, the default interval),
/// by less than half a row at the other reorderings (the new layout's row edge nearest to it)
/// and not at all at the other rebuilds, with the serial bits; and the discs moved at every
/// rebuild, the reorderings included, are only those that arrive at a rank (far fewer than
/// every disc at every rebuild or at every reordering).
#[test]
fn slabs_are_cut_at_the_rebalancing_interval() {
    let steps = 8000;
    let reference = serial(steps, bed);
    let (whole, log) = settling_cuts(Some(3), steps);
    assert_eq!(whole.state_hash(), reference.state_hash());
    let moved: Vec<(u64, bool, f64)> = (log.changes.iter())
        .filter(|c| c.2 > 0.0)
        .copied()
        .collect();
    println!(
        "{} rebuilds; the boundary moved at (build, cut anew, m): {moved:?}",
        log.changes.len()
    );
    assert!(log.changes.len() >= 60, "{} rebuilds", log.changes.len());
    for &(k, recut, by) in &log.changes {
        assert_eq!(recut, k % 3 == 0, "build {k}: cut anew {recut}");
        if !recut {
            let limit = if k % 20 == 0 { 0.5 * log.cell } else { 0.0 };
            assert!(
                by <= limit,
                "build {k}: the boundary moved {by} m without a cut"
            );
        }
    }
    let between = moved.iter().filter(|c| c.1 && c.0 % 20 != 0).count();
    assert!(
        between >= 2,
        "cut anew and moved between reorderings {between} times: {moved:?}"
    );
    // Rank 0 re-sending its ~1250 discs at every rebuild would be ≥ 1250 records a rebuild,
    // and at the reorderings alone (every 20 builds) ≥ 60.
    let per_rebuild = log.moved as f64 / log.rebuilds as f64;
    println!(
        "{} disc records at {} rebuilds on rank 0",
        log.moved, log.rebuilds
    );
    assert!(per_rebuild < 25.0, "{per_rebuild} records a rebuild");
}

/// `[mpi] rebalance_every = 0`: the slab boundary stays within one cell row of its first height
/// through every reordering (each puts it at the row edge nearest to it) while the bed
/// settles, with the serial bits; by default it follows the discs down by several rows.
#[test]
fn slabs_stay_put_with_rebalance_every_0() {
    let steps = 8000;
    let reference = serial(steps, bed);
    let (whole, fixed) = settling_cuts(Some(0), steps);
    assert_eq!(whole.state_hash(), reference.state_hash());
    let (whole, default) = settling_cuts(None, steps);
    assert_eq!(whole.state_hash(), reference.state_hash());
    let cell = fixed.cell;
    println!(
        "boundary drift: {:.4} m fixed, {:.4} m by default (cell {cell:.4} m)",
        fixed.drift, default.drift
    );
    assert!(
        fixed.drift <= 0.5 * cell,
        "fixed slabs drifted {} m",
        fixed.drift
    );
    assert!(
        default.drift > 1.5 * cell,
        "default cut moved only {} m",
        default.drift
    );
}

const GAS_DISCS: usize = 3000;

/// A hot dilute gas: 3000 discs of radius 4 mm at area fraction 0.15 in a closed 1 m box, no
/// gravity, random velocities of up to 6 m/s (about 100 disc radii per 1000 steps): discs
/// cross the slab boundaries every few steps and the lists are rebuilt every ~6 steps.
fn gas() -> World {
    let params = Params {
        dt: 1.6e-5,
        gravity: Vec2::ZERO,
        global_damping: 0.0,
        mass_model: MassModel::SphereMassDiscInertia,
        threads: 1,
        ..Params::default()
    };
    let mut w = World::new(params, dem2d_bench::materials()).expect("world");
    let l = 1.0;
    let corners = [(0.0, 0.0), (l, 0.0), (l, l), (0.0, l)];
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let wall = Wall::fixed("side", Vec2::new(a.0, a.1), Vec2::new(b.0, b.1), 1);
        w.add_wall(wall).expect("wall");
    }
    let mut rng = Rng::seed_from_u64(11);
    let side = (GAS_DISCS as f64).sqrt().ceil() as usize;
    let spacing = l / side as f64;
    for k in 0..GAS_DISCS {
        let (i, j) = (k % side, k / side);
        let x = Vec2::new((i as f64 + 0.5) * spacing, (j as f64 + 0.5) * spacing);
        let v = Vec2::new(rng.range(-6.0, 6.0), rng.range(-6.0, 6.0));
        w.add_disc(DiscInit {
            velocity: v,
            ..DiscInit::at_rest(x, 0.004, 0)
        })
        .expect("disc");
    }
    w
}

/// Σ m v over the discs in index order (kg m/s).
fn momentum(w: &World) -> Vec2 {
    let p = w.particles();
    (0..p.len()).fold(Vec2::ZERO, |s, i| s + p.mass[i] * p.velocity[i])
}

/// Every step on 4 ranks: the owned discs, gathered by serial index, are each of the 3000
/// exactly once, and their momentum summed in the serial order has the serial run's bits;
/// at the end the state hash is the serial one.
#[test]
fn hot_gas_loses_and_duplicates_nothing() {
    let steps = 1200;
    // The serial run's momentum at every step.
    let mut w = gas();
    let mut serial_p = Vec::new();
    for _ in 0..steps {
        w.step().expect("serial");
        serial_p.push(momentum(&w));
    }
    let rebuilds = w.builds();
    assert!(
        rebuilds > 100,
        "{rebuilds} builds: the gas should rebuild often"
    );
    let serial_p = &serial_p;
    let whole = split_run(4, steps, gas, |n, part| {
        let comm = part.comm();
        let mine = part.owned_count();
        assert!(
            mine > 0 && mine < GAS_DISCS,
            "step {n}: rank {} owns {mine}",
            comm.rank()
        );
        if let Some(total) = owned_momentum(part, n) {
            assert_eq!(total, serial_p[n as usize], "step {n}: momentum bits");
        }
    });
    assert_eq!(whole.state_hash(), w.state_hash());
}

/// A run checkpointed on 3 ranks (the state gathered on rank 0, written as an ordinary
/// checkpoint) and resumed from the file on 2 ranks ends in the straight serial run's state.
/// Step 3001 falls between two neighbour-list builds, so the resumed parts start from the
/// checkpoint's lists rather than a rebuild.
#[test]
fn checkpoint_on_3_ranks_resumes_on_2() {
    checkpoint_resume(3001, 2999, collapse);
}

/// Runs `make()` on 3 ranks for `first` steps, writes the gathered state as a checkpoint
/// (which must fall between two builds), resumes it from the file on 2 ranks for `second`
/// steps and asserts the straight serial run's state hash.
fn checkpoint_resume(first: u64, second: u64, make: impl Fn() -> World + Sync) {
    let reference = serial(first + second, &make);
    let mid = split_run(3, first, &make, |_, _| {});
    let dir = std::env::temp_dir().join(format!("dem2d-mpi-ckpt-{}-{first}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dem2d_checkpoint::write_checkpoint(&dir, &mid, 1).expect("write");
    let mut resumed = dem2d_checkpoint::load_world(&file, 1).expect("read");
    assert!(
        !resumed.rebuild_due(),
        "the checkpoint should fall between builds"
    );
    let load = || dem2d_checkpoint::load_world(&file, 1).expect("read");
    let whole = split_run(2, second, load, |_, _| {});
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(whole.step_count(), first + second);
    assert_eq!(whole.state_hash(), reference.state_hash());
}

/// The paper's cascade (`scenarios/cascade.toml`) with `extra` TOML appended, as `dem2d run`
/// reads it: an empty box whose inlet inserts 29 discs at t = 0 and 29/s after.
fn cascade_with(extra: &str) -> dem2d_scenario::Scenario {
    scenario_with("cascade.toml", extra, &[])
}

/// `scenarios/NAME` with `extra` TOML appended and the overrides `set` (`KEY=VALUE`), as
/// `dem2d run` reads it.
fn scenario_with(name: &str, extra: &str, set: &[&str]) -> dem2d_scenario::Scenario {
    static CALLS: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let text = std::fs::read_to_string(dir.join(name)).expect("read");
    let path = std::env::temp_dir().join(format!(
        "dem2d-mpi-{}-{}-{name}",
        std::process::id(),
        CALLS.fetch_add(1, Relaxed)
    ));
    std::fs::write(&path, format!("{text}\n{extra}")).expect("write");
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let s = dem2d_driver::load(&path, &set).expect(name);
    std::fs::remove_file(&path).ok();
    s
}

/// Asserts that `whole` (gathered from the ranks) has the serial run's state hash, disc count,
/// builds, and the serial counts of its sources and sinks (the sinks' mass sums bit for bit).
fn assert_same_edits(whole: &World, reference: &World, ranks: usize) {
    assert_eq!(
        format!("{:016x}", whole.state_hash()),
        format!("{:016x}", reference.state_hash()),
        "{ranks} ranks"
    );
    assert_eq!(whole.particles().len(), reference.particles().len());
    assert_eq!(whole.builds(), reference.builds(), "{ranks} ranks: builds");
    for ((_, a), (_, b)) in whole.sources().zip(reference.sources()) {
        assert_eq!(a, b, "{ranks} ranks: source state");
    }
    for (a, b) in whole.sinks().iter().zip(reference.sinks()) {
        assert_eq!(a.removed, b.removed, "{ranks} ranks: removed");
        assert_eq!(
            a.mass_removed.to_bits(),
            b.mass_removed.to_bits(),
            "{ranks} ranks"
        );
    }
}

/// The cascade for 0.3 s (18 750 steps; 29 discs at t = 0, then 29/s, 37 in all): every disc
/// placed by the rank owning its spot from the serial random stream and numbered as in the
/// serial run, so the state hash and the source's generator and counts are the serial ones on
/// 1–4 ranks; on 3 and 4 ranks more than one rank keeps inserted discs.
#[test]
fn cascade_sources_match_serial_on_1_to_4_ranks() {
    let steps = 18_750;
    let scenario = cascade_with("");
    let make = || dem2d_scenario::build_world(&scenario).expect("cascade world");
    let reference = serial(steps, make);
    let (_, st) = reference.sources().next().expect("the inlet");
    // N(t) = 29 + 29 t: 29 + ⌊29 × 0.3⌋ = 37 discs.
    assert_eq!(st.inserted, 37);
    assert_eq!(reference.particles().len(), 37);
    for ranks in 1..=4 {
        let holding = AtomicUsize::new(0);
        let whole = split_run(ranks, steps, make, |n, part| {
            if n + 1 == steps && part.owned_count() > 0 {
                holding.fetch_add(1, Relaxed);
            }
        });
        assert_same_edits(&whole, &reference, ranks);
        let holding = holding.into_inner();
        assert!(
            ranks < 3 || holding >= 2,
            "{ranks} ranks: discs on {holding}"
        );
    }
}

/// The cascade with a sink over plate 1 (x 0.25–0.40 m) for 0.5 s (31 250 steps): the discs
/// that slide into it are removed by their owner, counted in the serial order (the sink's
/// mass sum bit for bit) and the others renumbered as the serial arrays close up, while the
/// inlet goes on inserting: the serial state hash on 2 and 3 ranks.
#[test]
fn cascade_with_sink_matches_serial() {
    let steps = 31_250;
    let sink = "[[sinks]]\nname = \"plate\"\nregion = [[0.25, 1.30], [0.40, 1.60]]\n";
    let scenario = cascade_with(sink);
    let make = || dem2d_scenario::build_world(&scenario).expect("cascade world");
    let reference = serial(steps, make);
    let removed = reference.sinks()[0].removed;
    // 29 + ⌊29 × 0.5⌋ = 43 inserted; the initial batch has passed x = 0.25 m by 0.5 s.
    let (_, st) = reference.sources().next().expect("the inlet");
    assert_eq!(st.inserted, 43);
    assert!(removed >= 20, "removed {removed}");
    assert_eq!(reference.particles().len() as u64, 43 - removed);
    for ranks in [2, 3] {
        let whole = split_run(ranks, steps, make, |_, _| {});
        assert_same_edits(&whole, &reference, ranks);
    }
}

/// A second source filling the whole cascade box (300 discs of radius 20 mm, four times the
/// inlet's, so R_max and the default skin change; at t = 0, then 3000/s, 5
/// attempts each) for 3000 steps: its spots fall in every slab, far from most ranks' discs,
/// and many are taken, so only the reduction over every rank of each attempt's test keeps the
/// ranks drawing the serial stream (without it they disagree at once): the serial state hash
/// and source states on 2–4 ranks.
#[test]
fn crowded_sources_over_every_slab_match_serial() {
    let steps = 3000;
    let fill = "[[sources]]\nname = \"fill\"\nregion = [[0.02, 0.02], [0.98, 1.78]]\n\
                initial = 300\nrate = 3000.0\nvelocity = [0.0, 0.0]\nradius = 0.02\n\
                material = \"particle\"\nattempts = 5\n";
    let scenario = cascade_with(fill);
    let make = || dem2d_scenario::build_world(&scenario).expect("cascade world");
    let reference = serial(steps, make);
    let (_, fill) = reference.sources().nth(1).expect("the fill");
    assert!(fill.inserted >= 400, "{} inserted", fill.inserted);
    let failed: u64 = reference.sources().map(|(_, s)| s.failed_attempts).sum();
    assert!(failed > 0, "no placement failed: the test tests nothing");
    for ranks in 2..=4 {
        let whole = split_run(ranks, steps, make, |_, _| {});
        assert_same_edits(&whole, &reference, ranks);
    }
}

/// `scenarios/NAME` with the overrides `set` (`KEY=VALUE`, as `dem2d run --set`), as a world.
fn scenario_world(name: &str, set: &[&str]) -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let s = dem2d_driver::load(&path, &set).expect(name);
    dem2d_scenario::build_world(&s).expect(name)
}

/// Runs `make()` serially and on each of `ranks` for `steps` steps and asserts the serial
/// state hash, builds and count of pairs across a seam on each, at least `min_builds` builds,
/// and on each rank count at least `min_seam` contacts across a periodic seam between a disc
/// owned by one rank and its ghost on another (the most any rank had, every 50 steps).
fn periodic_matches_serial(
    ranks: &[usize],
    (steps, min_builds, min_seam): (u64, u64, usize),
    make: impl Fn() -> World + Sync,
) {
    let reference = serial(steps, &make);
    assert!(
        reference.builds() >= min_builds,
        "{} builds: too few",
        reference.builds()
    );
    let mut seams = Vec::new();
    for &k in ranks {
        let across = AtomicUsize::new(0);
        let whole = split_run(k, steps, &make, |n, part| {
            if n % 50 == 49 {
                across.fetch_max(part.seam_contacts().1, Relaxed);
            }
        });
        assert_eq!(
            format!("{:016x}", whole.state_hash()),
            format!("{:016x}", reference.state_hash()),
            "{k} ranks"
        );
        assert_eq!(whole.builds(), reference.builds(), "{k} ranks: builds");
        assert_eq!(whole.images().len(), reference.images().len(), "{k} ranks");
        seams.push(across.into_inner());
    }
    assert!(
        seams.iter().all(|&s| s >= min_seam),
        "seam contacts with ghosts: {seams:?}"
    );
}

/// The chute (`scenarios/chute.toml`: periodic along x, a floor of 50 glued grains, 968
/// polydisperse discs flowing down the 20° slope) for 0.05 s: the same hash on 2 and 3 ranks
/// as serially. The slabs are cut along y, so every slab holds its own contacts across the
/// x seam (the floor's grains touch across it from the start).
#[test]
fn periodic_chute_matches_serial() {
    let make = || scenario_world("chute.toml", &[]);
    periodic_matches_serial(&[2, 3], (20_000, 10, 0), make);
}

/// A doubly periodic cell: the homogeneous cooling gas (`scenarios/cooling.toml`: 2000 discs
/// at φ = 0.1 with T₀ ≈ 1 m²/s², above one chunk, so reordered by cell every 20 builds) for
/// 0.015 s, ~1.5 cm of flight: discs cross the y seam, and the ranks at the seam hold the
/// discs beyond it as ghosts. The same hash on 2–4 ranks as serially, and on 2 or more ranks
/// some contact across a seam joins a disc owned by one rank to one owned by another.
#[test]
fn doubly_periodic_gas_matches_serial() {
    let make = || scenario_world("cooling.toml", &[]);
    periodic_matches_serial(&[2, 3, 4], (10_000, 40, 1), make);
}

/// Lees–Edwards: the shear cell (`scenarios/shear.toml`: 1840 polydisperse discs at φ = 0.70
/// in a doubly periodic cell) sheared at 100 1/s for 10 000 steps (a strain of 2): the image
/// above moves at 9 m/s, the lists are rebuilt every few hundred steps by the affine skin test
/// with the whole world's R_max, and discs near the top and bottom move at up to ±4.5 m/s
/// along the seam between them. The
/// same hash on 2–4 ranks as serially, with tens of contacts across the seams between discs
/// of two ranks (23 at the most on each rank count, 2026-12-15).
#[test]
fn lees_edwards_shear_matches_serial() {
    let make = || scenario_world("shear.toml", &["domain.shear_rate=100"]);
    periodic_matches_serial(&[2, 3, 4], (10_000, 15, 10), make);
}

/// The Lees–Edwards cell of the test above checkpointed on 3 ranks after 4001 steps, between
/// two builds (so the parts start from the checkpoint's lists, the pairs across the seams
/// with their images and history among them), and resumed on 2 to 6000 steps: the straight
/// serial run's hash.
#[test]
fn lees_edwards_checkpoint_on_3_ranks_resumes_on_2() {
    let make = || scenario_world("shear.toml", &["domain.shear_rate=100"]);
    checkpoint_resume(4001, 1999, make);
}

/// The shear benchmark's cell (`dem2d bench --case shear`, 4900 monodisperse discs touching
/// in a Lees–Edwards cell at 1 1/s) for 1500 steps: the same hash on 3 ranks as serially.
#[test]
fn shear_bench_matches_serial() {
    let make = || dem2d_bench::build(dem2d_bench::Case::Shear, 5000, 1, 1).expect("shear");
    periodic_matches_serial(&[3], (1500, 2, 0), make);
}

/// The Lees–Edwards cell of `scenarios/shear.toml` at 100 1/s with Hertz–Mindlin contacts and
/// EPSD rolling resistance (E = 50 MPa, ν = 0.25, μ_r = 0.1): the general sweep, whose pairs
/// across a seam carry history slots (the rolling spring) from rank to rank. 6000 steps on 3
/// ranks: the serial hash and builds.
#[test]
fn lees_edwards_hertz_mindlin_rolling_matches_serial() {
    let set = [
        "domain.shear_rate=100",
        "contact.normal=hertz",
        "contact.tangential=mindlin",
        "contact.rolling=epsd",
        "materials[0].youngs_modulus=5e7",
        "materials[0].poisson_ratio=0.25",
        "materials[0].rolling_friction=0.1",
    ];
    let make = || scenario_world("shear.toml", &set);
    assert!(make().general_path(), "the general sweep should run");
    periodic_matches_serial(&[3], (6000, 8, 1), make);
}

/// A servo wall: the lid of `scenarios/press.toml` (wall 0, 0.3 m long, holding 1000 N/m)
/// comes down on a falling bed of 690 discs and presses it from 0.16 s on; its speed follows
/// from the force of every disc under it, summed over the ranks in the serial order. Over
/// 0.2 s, the same hash (which includes the servo's displacement and speed) and the same
/// servo state on 2 and 3 ranks as serially, the lid then pushed with most of the 300 N its
/// pressure asks for (297 N, 2026-12-15).
#[test]
fn servo_lid_matches_serial() {
    let make = || scenario_world("press.toml", &[]);
    let steps = 25_000;
    let reference = serial(steps, make);
    let lid = reference.walls();
    assert!(
        lid.force[0].y > 200.0,
        "the lid should press the bed: {:?}",
        lid.force[0]
    );
    for ranks in [2, 3] {
        let whole = split_run(ranks, steps, make, |_, _| {});
        assert_eq!(whole.state_hash(), reference.state_hash(), "{ranks} ranks");
        let (a, b) = (&whole.walls().walls[0].motion, &lid.walls[0].motion);
        assert_eq!(a, b, "{ranks} ranks: the servo's state");
    }
}

/// A settling bed of 2500 discs with Hertz–Mindlin contacts and EPSD rolling resistance
/// (`dem2d_bench::hertz_materials`) for 8000 steps on 3 ranks: reordered by cell at every 20th
/// build, so that pairs with a loaded rolling spring change order; each then has its spring
/// seen from the other disc, as the serial renumbering turns it. The serial hash (without the
/// turn the hash differs from 3000 steps on, checked by hand on 2026-12-15).
#[test]
fn rolling_springs_turn_with_the_serial_renumbering() {
    use dem2d_bench::{build_with, hertz_materials, Case};
    let make = || build_with(Case::Settling, 2500, 1, 1, hertz_materials(true)).expect("bed");
    periodic_matches_serial(&[3], (8000, 21, 0), make);
}

/// The touching contacts of the discs `part` owns (the rows it heads, and those across a
/// seam) that join a disc driven by a wall: the contacts whose forces a rough plate carries.
fn driven_contacts(part: &Part<ThreadComm>) -> usize {
    let (w, (_, owned)) = (part.world(), part.local_discs());
    let (pairs, kind) = (w.pairs(), &w.particles().kind);
    let driven = |i: usize| matches!(kind[i], DiscKind::Driven { .. });
    let rows = (0..pairs.discs()).filter(|&i| owned[i]);
    let ordinary = rows
        .flat_map(|i| pairs.row(i).map(move |q| (i, q)))
        .filter(|&(i, q)| {
            pairs.state[q].force != Vec2::ZERO && (driven(i) || driven(pairs.j[q] as usize))
        })
        .count();
    let im = w.images();
    let seam = (0..im.len())
        .filter(|&k| owned[im.i[k] as usize] && im.state[k].force != Vec2::ZERO)
        .filter(|&k| driven(im.i[k] as usize) || driven(im.j[k] as usize))
        .count();
    ordinary + seam
}

/// Runs `make()` serially and on each of `ranks` for `steps` steps: the serial state hash,
/// builds and servo states (every wall's motion) on each at the end, and every 10 steps the
/// skin test's displacement of the gathered world, which decides the next build (the driven
/// discs' share is not where they stand: the sweep moved them before their walls did).
/// Returns the serial world and, per rank count, how many ranks owned touching contacts with
/// driven discs at the end ([`driven_contacts`]).
fn servo_plate_matches_serial(
    grid: Grid,
    ranks: &[usize],
    steps: u64,
    make: impl Fn() -> World + Sync,
) -> (World, Vec<usize>) {
    let mut reference = make();
    let mut d2 = Vec::new();
    for n in 0..steps {
        if n.is_multiple_of(10) {
            d2.push(reference.max_displacement2().to_bits());
        }
        reference.step().expect("serial step");
    }
    let mut carrying = Vec::new();
    for &k in ranks {
        let on = AtomicUsize::new(0);
        let d2 = &d2;
        let gathered = |n: u64, part: &mut Part<ThreadComm>| {
            if n.is_multiple_of(10) {
                if let Some(w) = part.gather().expect("gather") {
                    let at = (w.max_displacement2().to_bits(), d2[(n / 10) as usize]);
                    assert_eq!(at.0, at.1, "{k} ranks, step {n}: skin-test displacement");
                }
            }
        };
        let whole = split_run_with(
            grid,
            k,
            steps,
            |_| {},
            &make,
            gathered,
            |n, part| {
                if n + 1 == steps && driven_contacts(part) > 0 {
                    on.fetch_add(1, Relaxed);
                }
            },
        );
        assert_eq!(
            format!("{:016x}", whole.state_hash()),
            format!("{:016x}", reference.state_hash()),
            "{k} ranks"
        );
        assert_eq!(whole.builds(), reference.builds(), "{k} ranks: builds");
        for (a, b) in whole.walls().walls.iter().zip(&reference.walls().walls) {
            assert_eq!(a.motion, b.motion, "{k} ranks: wall '{}'", a.name);
        }
        carrying.push(on.into_inner());
    }
    (reference, carrying)
}

/// A rough servo plate: `scenarios/plane_shear.toml` (periodic along x, 1160 discs, above one
/// chunk: reordered by cell, the 80 plate discs numbered last), whose lid drives a row of 40
/// discs and holds its pressure against the force on its discs, sliding at 1 m/s; here
/// 1000 N/m (80 N), so that it reaches the bed within 2.5 ms rather than 40 ms. For 8000
/// steps (20 ms) the lid compacts the bed through its discs alone (it touches none itself):
/// the same state hash and servo state on 2–4 ranks as serially, the force of the bed on the
/// plate summed over the ranks in the serial order (60 N at the end, 2026-12-15).
#[test]
fn rough_servo_plate_matches_serial() {
    let make = || scenario_world("plane_shear.toml", &["walls[0].motion.servo.pressure=1000"]);
    let (reference, _) = servo_plate_matches_serial(Grid::Auto, &[2, 3, 4], 8000, make);
    let carried = reference.driven_forces().0[0];
    assert_eq!(
        reference.walls().force[0],
        Vec2::ZERO,
        "the lid itself touches nothing"
    );
    assert!(
        carried.y > 20.0,
        "the bed should push the plate up: {carried:?}"
    );
}

/// A rough piston across every slab: `scenarios/press.toml` (690 discs falling into a box
/// under a servo lid) with a second servo wall upright at x = 4 mm driving a column of 20
/// discs (radius 2 mm, up to y = 8 cm) into the bed along +x at 1000 N/m (80 N). Below one
/// chunk the discs keep their numbering (the driven ones among the first). For 10 000 steps
/// (80 ms): the serial state hash and servo states on 2–4 ranks, with the plate's contacts
/// owned by at least two ranks (the slabs cut the column), so its force is summed from
/// several ranks in the serial order.
#[test]
fn rough_servo_piston_across_slabs_matches_serial() {
    let piston = "[[walls]]\nname = \"piston\"\np = [0.004, 0.0]\nq = [0.004, 0.08]\n\
                  material = \"glass\"\nmotion = { servo = { pressure = 1000.0, axis = \"+x\", \
                  max_speed = 0.5 } }\n\
                  [[lattices]]\nkind = \"square\"\norigin = [0.006, 0.002]\nnx = 1\nny = 20\n\
                  radius = 0.002\nmaterial = \"glass\"\nmoves_with = \"piston\"\n";
    let set = ["fills[0].region=[[0.012, 0.0], [0.2, 0.08]]"];
    let scenario = scenario_with("press.toml", piston, &set);
    let make = || dem2d_scenario::build_world(&scenario).expect("press with a piston");
    let (reference, carrying) = servo_plate_matches_serial(Grid::Slabs, &[2, 3, 4], 10_000, make);
    let carried = reference.driven_forces().0[1];
    assert!(
        carried.x < -0.2,
        "the bed should push the piston back: {carried:?}"
    );
    assert!(
        carrying.iter().all(|&r| r >= 2),
        "ranks owning plate contacts: {carrying:?}"
    );
}

/// Sources and sinks with held discs: the chute (`scenarios/chute.toml`: periodic along x,
/// its 50 glued grains the first discs, 968 flowing ones: 1018, below one chunk) with an inlet
/// above the layer (10 discs of radius 1 mm at t = 0, then 2000/s, falling at 0.5 m/s) and a
/// sink in the layer. The sink empties its region at once, the inlet brings the world above
/// one chunk some milliseconds later, and from then on the serial run numbers the glued
/// grains after every free disc at each build after a change of the disc set (the first time
/// every gid changes; then the inserted discs go before the grains), and reorders by cell
/// every 20 builds. For 19 900 steps (49.75 ms, the last insertion 100 steps before the
/// end): the serial state hash, builds, disc count, momentum bits, source states and sink
/// counts on 2 and 3 ranks.
#[test]
fn sources_and_sinks_with_held_discs_match_serial() {
    let extra = "[[sources]]\nname = \"inlet\"\nregion = [[0.002, 0.06], [0.098, 0.075]]\n\
                 initial = 10\nrate = 2000.0\nvelocity = [0.0, -0.5]\nradius = 0.001\n\
                 material = \"grain\"\nattempts = 20\n\
                 [[sinks]]\nname = \"hole\"\nregion = [[0.045, 0.02], [0.055, 0.025]]\n";
    let scenario = scenario_with("chute.toml", extra, &[]);
    let make = || dem2d_scenario::build_world(&scenario).expect("chute with an inlet");
    let steps = 19_900;
    let reference = serial(steps, make);
    let n = reference.particles().len();
    let (_, inlet) = reference.sources().next().expect("the inlet");
    // 10 + ⌊2000 × 0.04975⌋ = 109 inserted.
    assert_eq!(inlet.inserted, 109);
    let removed = reference.sinks()[0].removed;
    assert!(removed >= 5, "removed {removed}");
    assert_eq!(n as u64, 1018 + 109 - removed);
    assert!(n > 1024, "{n} discs: the world should be above one chunk");
    let held = reference.particles().kind.iter().map(|k| k.is_held());
    assert!(
        held.skip(n - 50).all(|h| h),
        "the glued grains should be numbered last"
    );
    for ranks in [2, 3] {
        let whole = split_run(ranks, steps, make, |_, _| {});
        assert_same_edits(&whole, &reference, ranks);
        assert_eq!(momentum(&whole), momentum(&reference), "{ranks} ranks");
    }
}

/// Held discs without reordering by cell: `scenarios/plane_shear.toml` (1160 discs, its 80
/// plate discs first) with the paper's linked list, rebuilt every step and never reordered:
/// the serial run numbers the plate discs after the free ones at its first build only. For
/// 1500 steps with the lid at 1000 N/m: the serial hash, builds and servo states on 2 and 3
/// ranks.
#[test]
fn held_discs_without_reordering_match_serial() {
    let set = [
        "walls[0].motion.servo.pressure=1000",
        "contact.broad_phase=\"linked-list\"",
    ];
    let make = || scenario_world("plane_shear.toml", &set);
    let first = make();
    assert!(
        first.particles().kind[0].is_held(),
        "the plates come first in the file"
    );
    let (reference, _) = servo_plate_matches_serial(Grid::Auto, &[2, 3], 1500, make);
    let n = reference.particles().len();
    assert!((reference.particles().kind[n - 80..].iter()).all(|k| k.is_held()));
}

/// External forces and torques by disc id on the collapsing tower (1692 discs, reordered by
/// cell: the forces follow the discs by id through the renumberings and from rank to rank):
/// from the start a push along +x of 0.3 m g on every third disc and a torque on every
/// fifth, from step 2500 on (set on every rank between steps) a pull along −x of 0.5 m g on
/// every other disc, the held ones among them. For 5000 steps: the serial state hash and the
/// bits of the total momentum on 2–4 ranks, which the forces change (more than 10 % of the
/// unforced run's in x).
#[test]
fn external_forces_match_serial() {
    let by_id = |n: usize, every: usize, fx: f64, torque: f64| {
        let w = collapse();
        let p = w.particles();
        let (mut f, mut t) = (vec![Vec2::ZERO; n], vec![0.0; n]);
        for i in 0..p.len() {
            let id = p.id[i] as usize;
            if id.is_multiple_of(every) {
                f[id] = Vec2::new(fx * 9.81 * p.mass[i], 0.0);
            }
            if id.is_multiple_of(5) {
                t[id] = torque * p.mass[i] * p.radius[i];
            }
        }
        (f, t)
    };
    let n = collapse().particles().len();
    let first = by_id(n, 3, 0.3, 2.0);
    let second = by_id(n, 2, -0.5, 0.0);
    let make = || {
        let mut w = collapse();
        w.set_external_forces_by_id(first.0.clone(), first.1.clone())
            .expect("forces");
        w
    };
    let (steps, change) = (5000, 2500);
    let mut reference = make();
    let mut free = collapse();
    for k in 0..steps {
        if k == change {
            (reference.set_external_forces_by_id(second.0.clone(), second.1.clone()))
                .expect("forces");
        }
        reference.step().expect("serial");
        free.step().expect("serial");
    }
    let (p, p_free) = (momentum(&reference), momentum(&free));
    assert!(
        (p.x - p_free.x).abs() > 0.1 * p_free.length(),
        "the forces should change the momentum: {p:?} against {p_free:?}"
    );
    for ranks in 2..=4 {
        let change_forces = |k: u64, part: &mut Part<ThreadComm>| {
            if k == change {
                let (f, t) = second.clone();
                part.set_external_forces_by_id(f, t).expect("forces");
            }
        };
        let whole = split_run_with(
            Grid::Auto,
            ranks,
            steps,
            |_| {},
            make,
            change_forces,
            |_, _| {},
        );
        assert_eq!(
            format!("{:016x}", whole.state_hash()),
            format!("{:016x}", reference.state_hash()),
            "{ranks} ranks"
        );
        assert_eq!(momentum(&whole), p, "{ranks} ranks: momentum bits");
        assert_eq!(
            whole.external_forces_by_id(),
            reference.external_forces_by_id()
        );
    }
}

/// A world's name, steps, maker, the grid it is cut by and the rank count.
type Case = (&'static str, u64, fn() -> World, Grid, usize);

/// A 2D grid of ranks: the tower (tall, so "auto" would cut slabs) on a 2 × 2 grid and the
/// settling bed on 2 × 1 (two column blocks) and 2 × 2 give the serial state hash and builds,
/// with contacts across the block boundaries; the grid's shape is the one asked for.
#[test]
fn grids_of_ranks_match_serial() {
    let two_by_two = Grid::Shape {
        columns: 2,
        rows: 2,
    };
    let two_by_one = Grid::Shape {
        columns: 2,
        rows: 1,
    };
    let cases: [Case; 3] = [
        ("tower", 10_000, collapse, two_by_two, 4),
        ("bed", 15_000, bed, two_by_one, 2),
        ("bed", 15_000, bed, two_by_two, 4),
    ];
    for (name, steps, make, grid, ranks) in cases {
        let reference = serial(steps, make);
        let across = AtomicUsize::new(0);
        let Grid::Shape { columns, rows } = grid else {
            unreachable!()
        };
        let whole = split_run_balanced(grid, ranks, steps, Balance::Count, make, |n, part| {
            assert_eq!(part.grid_shape(), (columns, rows), "{name}");
            if n % 100 == 99 {
                across.fetch_max(part.boundary_contacts(), Relaxed);
            }
        });
        assert_eq!(
            format!("{:016x}", whole.state_hash()),
            format!("{:016x}", reference.state_hash()),
            "{name} on {grid}"
        );
        assert_eq!(whole.builds(), reference.builds(), "{name} on {grid}");
        let across = across.into_inner();
        assert!(across >= 15, "{name} on {grid}: {across} contacts across");
    }
}

/// The hot gas on a staggered grid of 3 × 2 ranks (each slab's columns cut for its own discs)
/// and on the 2 × 2 grid "auto" picks for its square box: every disc owned exactly once and
/// the momentum's serial bits at every step, the serial hash at the end.
#[test]
fn hot_gas_on_grids_loses_and_duplicates_nothing() {
    let steps = 600;
    let mut w = gas();
    let mut serial_p = Vec::new();
    for _ in 0..steps {
        w.step().expect("serial");
        serial_p.push(momentum(&w));
    }
    let three_by_two = Grid::Shape {
        columns: 3,
        rows: 2,
    };
    for (grid, ranks, shape) in [(three_by_two, 6, (3, 2)), (Grid::Auto, 4, (2, 2))] {
        let staggered = AtomicUsize::new(0);
        let whole = split_run_balanced(grid, ranks, steps, Balance::Count, gas, |n, part| {
            assert_eq!(part.grid_shape(), shape);
            let c = part.column_cuts();
            if shape.0 > 1 && c[1] != c[shape.0 + 2] {
                staggered.fetch_add(1, Relaxed);
            }
            if let Some(total) = owned_momentum(part, n) {
                assert_eq!(
                    total, serial_p[n as usize],
                    "{grid}: step {n}: momentum bits"
                );
            }
        });
        assert_eq!(whole.state_hash(), w.state_hash(), "{grid}");
        assert!(
            staggered.into_inner() > 0,
            "{grid}: the slabs' column cuts never differed"
        );
    }
}

/// On rank 0: the owned discs of every rank, checked to be each of the gas's discs exactly
/// once at step `n`, and their momentum summed in the serial order (kg m/s); `None` on the
/// other ranks. A collective call.
fn owned_momentum(part: &Part<ThreadComm>, n: u64) -> Option<Vec2> {
    let comm = part.comm();
    let (gid, owned) = part.local_discs();
    let p = part.world().particles();
    let mut mine = Vec::new();
    for i in (0..gid.len()).filter(|&i| owned[i]) {
        let m = p.mass[i] * p.velocity[i];
        for x in [gid[i] as f64, m.x, m.y] {
            mine.extend_from_slice(&x.to_le_bytes());
        }
    }
    let mut send = vec![Vec::new(); comm.size()];
    send[0] = mine;
    let mut recv = vec![Vec::new(); comm.size()];
    comm.exchange(&mut send, &mut recv);
    if comm.rank() != 0 {
        return None;
    }
    let mut all: Vec<(u64, Vec2)> = Vec::new();
    for b in &recv {
        let f: Vec<f64> = b
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        all.extend(
            f.chunks_exact(3)
                .map(|t| (t[0] as u64, Vec2::new(t[1], t[2]))),
        );
    }
    all.sort_by_key(|e| e.0);
    assert_eq!(all.len(), GAS_DISCS, "step {n}: discs owned");
    assert!(
        all.iter().enumerate().all(|(k, e)| e.0 == k as u64),
        "step {n}: each serial index owned exactly once"
    );
    Some(all.iter().fold(Vec2::ZERO, |s, e| s + e.1))
}

/// What a grid saves: on the dense benchmark packing of 10 000 discs (a square) on 4 ranks,
/// the ghosts summed over the ranks after the first step are fewer on 2 × 2 than on 4 slabs
/// — three cuts of the width against two cuts of half of it each way, about 2/3 — with the
/// serial hash on both.
#[test]
fn a_grid_holds_fewer_ghosts_than_slabs() {
    let make = || dem2d_bench::build(dem2d_bench::Case::Dense, 10_000, 1, 1).expect("dense");
    let steps = 50;
    let reference = serial(steps, make);
    let ghosts = |grid| {
        let total = AtomicUsize::new(0);
        let whole = split_run_balanced(grid, 4, steps, Balance::Count, make, |n, part| {
            if n == 0 {
                let local = part.world().particles().len();
                total.fetch_add(local - part.owned_count(), Relaxed);
            }
        });
        assert_eq!(whole.state_hash(), reference.state_hash(), "{grid}");
        total.into_inner()
    };
    let (slabs, grid) = (ghosts(Grid::Slabs), ghosts(Grid::Auto));
    println!("ghosts over 4 ranks: {slabs} on slabs, {grid} on 2 × 2");
    assert!(
        (grid as f64) < 0.8 * slabs as f64 && (grid as f64) > 0.5 * slabs as f64,
        "2 × 2 should hold about 2/3 of the slabs' ghosts: {grid} against {slabs}"
    );
}

/// Periodic in y only (the cooling gas with `domain.periodic = ["y"]` between two walls at
/// x = 0 and x = 0.25 m): on a 2 × 2 grid the ranks at the y seam hold the discs across it
/// within their columns, with the serial bits.
#[test]
fn a_grid_across_a_y_seam_matches_serial() {
    let walls = "[[walls]]\nname = \"left\"\np = [0.0, 0.0]\nq = [0.0, 0.25]\n\
                 material = \"grain\"\n[[walls]]\nname = \"right\"\np = [0.25, 0.25]\n\
                 q = [0.25, 0.0]\nmaterial = \"grain\"\n";
    let scenario = scenario_with("cooling.toml", walls, &["domain.periodic=[\"y\"]"]);
    let make = || dem2d_scenario::build_world(&scenario).expect("cooling between walls");
    let steps = 6000;
    let reference = serial(steps, make);
    let grid = Grid::Shape {
        columns: 2,
        rows: 2,
    };
    let seam = AtomicUsize::new(0);
    let whole = split_run_balanced(grid, 4, steps, Balance::Count, make, |n, part| {
        if n % 50 == 49 {
            seam.fetch_max(part.seam_contacts().1, Relaxed);
        }
    });
    assert_eq!(
        format!("{:016x}", whole.state_hash()),
        format!("{:016x}", reference.state_hash())
    );
    assert_eq!(whole.images().len(), reference.images().len());
    assert!(
        seam.into_inner() >= 1,
        "no contact across the seam with a ghost"
    );
}

/// `[mpi] rebalance_every = 0` on two column blocks: discs of `scenarios/settle.toml` falling
/// under gravity tilted towards −x pile up on the left, so by default (cut anew at every
/// reordering, by count) the block boundary follows them leftwards by several columns, while
/// with `rebalance_every = 0` it stays within one column of its first abscissa; the serial
/// bits either way.
#[test]
fn column_cuts_stay_put_with_rebalance_every_0() {
    let steps = 20_000;
    let make = || scenario_world("settle.toml", &["contact.gravity=[-8.0, -6.0]"]);
    let reference = serial(steps, make);
    let grid = Grid::Shape {
        columns: 2,
        rows: 1,
    };
    // The largest distance (in columns) of the block boundary from its first abscissa.
    let drift = |every: Option<u64>| {
        let (first, drift) = (std::sync::Mutex::new(None), std::sync::Mutex::new(0.0f64));
        let whole = split_run_with(
            grid,
            2,
            steps,
            |p| p.set_rebalance_every(every),
            make,
            |_, _| {},
            |_, part| {
                if part.rank() != 0 {
                    return;
                }
                let x = part.column_cut_abscissae()[1];
                let x0 = *first.lock().unwrap().get_or_insert(x);
                let mut d = drift.lock().unwrap();
                *d = d.max((x - x0).abs() / part.row_height());
            },
        );
        assert_eq!(whole.state_hash(), reference.state_hash(), "{every:?}");
        drift.into_inner().unwrap()
    };
    let (fixed, default) = (drift(Some(0)), drift(None));
    println!("column cut drift: {fixed} columns kept, {default} by default");
    assert!(fixed <= 1.0, "the kept column cut drifted {fixed} columns");
    assert!(
        default >= 3.0,
        "by default the cut should follow the pile: {default} columns"
    );
}

/// A shape that does not make the rank count is refused on every rank with the reason.
#[test]
fn a_grid_that_does_not_fit_is_refused() {
    let refusal = |grid: Grid, ranks: usize, make: fn() -> World| {
        std::thread::scope(|s| {
            let handles: Vec<_> = (ThreadComm::group(ranks).into_iter())
                .map(|comm| s.spawn(move || Part::with_grid(comm, make(), grid).err()))
                .collect();
            let errors: Vec<String> = (handles.into_iter())
                .map(|h| h.join().unwrap().expect("refused").to_string())
                .collect();
            assert!(errors.windows(2).all(|w| w[0] == w[1]), "{errors:?}");
            errors[0].clone()
        })
    };
    let e = refusal(
        Grid::Shape {
            columns: 2,
            rows: 2,
        },
        3,
        bed,
    );
    assert!(e.contains("makes 4 ranks, but the run has 3"), "{e}");
}

/// Column blocks across a periodic x seam: the chute (periodic along x, a floor of glued grains
/// touching across the seam from the start) on 2 × 1 and 3 × 1 for 0.05 s, the doubly
/// periodic cooling gas on 2 × 2 for 10 000 steps, and the Lees–Edwards shear cell (strain 2
/// in 10 000 steps: the images across the y seam move by 9 m/s along x) on 2 × 1 and 2 × 2:
/// the serial hash, builds and seam pairs, with contacts across a seam between a disc and a
/// ghost of it on another rank.
#[test]
fn column_blocks_across_a_periodic_x_seam_match_serial() {
    let chute = || scenario_world("chute.toml", &[]);
    let cooling = || scenario_world("cooling.toml", &[]);
    let shear = || scenario_world("shear.toml", &[]);
    let shape = |columns, rows| Grid::Shape { columns, rows };
    let cases: [Case; 5] = [
        ("chute", 20_000, chute, shape(2, 1), 2),
        ("chute", 20_000, chute, shape(3, 1), 3),
        ("cooling", 10_000, cooling, shape(2, 2), 4),
        ("shear", 10_000, shear, shape(2, 1), 2),
        ("shear", 10_000, shear, shape(2, 2), 4),
    ];
    for (name, steps, make, grid, ranks) in cases {
        let reference = serial(steps, make);
        let seam = AtomicUsize::new(0);
        let whole = split_run_balanced(grid, ranks, steps, Balance::Count, make, |n, part| {
            if n % 50 == 49 {
                seam.fetch_max(part.seam_contacts().1, Relaxed);
            }
        });
        assert_eq!(
            format!("{:016x}", whole.state_hash()),
            format!("{:016x}", reference.state_hash()),
            "{name} on {grid}"
        );
        assert_eq!(whole.builds(), reference.builds(), "{name} on {grid}");
        assert_eq!(whole.images().len(), reference.images().len(), "{name}");
        let seam = seam.into_inner();
        assert!(seam >= 1, "{name} on {grid}: no seam contact with a ghost");
    }
}
