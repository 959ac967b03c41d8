//! The decomposition on 1–4 ranks (threads of one process, `ThreadComm`) against the serial
//! run: the same state hash bit for bit, and in a hot dilute gas whose discs cross the slab
//! boundaries all the time, every disc owned by exactly one rank and the total momentum, summed
//! in the serial order, equal to the serial run's bits at every step.

use dem2d_engine::{DiscInit, MassModel, Params, Rng, Vec2, Wall, World};
use dem2d_mpi::comm::{Comm, ThreadComm};
use dem2d_mpi::Part;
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
    std::thread::scope(|s| {
        let handles: Vec<_> = ThreadComm::group(ranks)
            .into_iter()
            .map(|comm| {
                let (make, check) = (&make, &check);
                s.spawn(move || {
                    let mut part = Part::new(comm, make()).expect("split");
                    for n in 0..steps {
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
            return;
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
        let total = all.iter().fold(Vec2::ZERO, |s, e| s + e.1);
        assert_eq!(total, serial_p[n as usize], "step {n}: momentum bits");
    });
    assert_eq!(whole.state_hash(), w.state_hash());
}

/// A run checkpointed on 3 ranks (the state gathered on rank 0, written as an ordinary
/// checkpoint) and resumed from the file on 2 ranks ends in the straight serial run's state.
/// Step 3001 falls between two neighbour-list builds, so the resumed parts start from the
/// checkpoint's lists rather than a rebuild.
#[test]
fn checkpoint_on_3_ranks_resumes_on_2() {
    let (first, second) = (3001, 2999);
    let reference = serial(first + second, collapse);
    let mid = split_run(3, first, collapse, |_, _| {});
    let dir = std::env::temp_dir().join(format!("dem2d-mpi-ckpt-{}", std::process::id()));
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
