//! The serial run driver (`dem2d_driver::Run`) over the decomposition on 2 and 3 ranks
//! (threads of one process, `ThreadComm`): the output folder — time series, snapshots,
//! contacts, `[fields]`, plots, periodic checkpoints — byte for byte the serial run's; a stop
//! request seen on rank 0 alone stopping every rank at the same step with a checkpoint that
//! resumes on another number of ranks; the energy watch (rank 0's alone) and a diagnosis found
//! on any rank stopping every rank with the serial run's message and files.

use dem2d_driver::{ExitCode, Failure, Progress, Run, RunOptions, Stop};
use dem2d_engine::World;
use dem2d_mpi::comm::{Comm, ThreadComm};
use dem2d_mpi::stepper::Distributed;
use dem2d_scenario::Scenario;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const OPTS: RunOptions = RunOptions {
    quiet: true,
    force: true,
};

fn scenario(name: &str, set: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    dem2d_driver::load(&path, &set).expect("scenario")
}

/// How a run ended, as every rank must see it: the outcome (exit code and first line of the
/// message of a failure), the step it ended at and the state hash (rank 0's).
#[derive(Debug, Clone, PartialEq)]
struct End {
    outcome: Result<Stop, (ExitCode, String)>,
    step: u64,
    hash: Option<u64>,
    /// The rank a failure was found on, when not rank 0 (the message's last line).
    found_on: Option<String>,
}

/// Completes `run` as `dem2d run` does (a checkpoint when interrupted; outputs closed).
fn finish<S: dem2d_driver::Stepper>(mut run: Run<S>, stop: &mut dyn FnMut() -> bool) -> End {
    let mut progress = Progress::new(run.end_step(), run.scenario().end_time, true);
    let outcome = run.complete(stop, &mut progress);
    let hash = run.whole().expect("whole").map(|w| w.state_hash());
    let step = run.stepper().step_count();
    if let Ok(Stop::Interrupted) = outcome {
        run.checkpoint_now().expect("checkpoint");
    }
    let mut found_on = None;
    let outcome = outcome.map_err(|f| {
        let f = run.explain(f);
        let text = format!("{:#}", f.error);
        found_on = (text.lines())
            .find(|l| l.contains("(found on rank"))
            .map(|l| l.trim().to_string());
        (f.code, text.lines().next().unwrap_or("").to_string())
    });
    run.close().expect("close");
    End {
        outcome,
        step,
        hash,
        found_on,
    }
}

type Split = Box<dyn FnOnce(World, &Scenario) -> Result<Distributed<ThreadComm>, Failure>>;

/// `open(writes, split)` on `ranks` threads, each completed by [`finish`] (`stop_at`: rank 0
/// alone asks to stop once that many steps are taken); every rank's end, rank 0's first.
fn on_ranks<F>(ranks: usize, stop_at: Option<u64>, open: F) -> Vec<End>
where
    F: Fn(bool, Split) -> Result<Run<Distributed<ThreadComm>>, Failure> + Sync,
{
    std::thread::scope(|s| {
        let handles: Vec<_> = ThreadComm::group(ranks)
            .into_iter()
            .map(|comm| {
                let open = &open;
                s.spawn(move || {
                    let rank = comm.rank();
                    let split: Split =
                        Box::new(move |w, sc| Distributed::for_scenario(comm, w, sc));
                    let run = open(rank == 0, split).unwrap_or_else(|f| panic!("rank {rank}: {f}"));
                    finish(run, &mut stopper(stop_at.filter(|_| rank == 0)))
                })
            })
            .collect();
        (handles.into_iter())
            .map(|h| h.join().expect("a rank panicked"))
            .collect()
    })
}

/// A stop request once `stop_at` steps are taken (it is asked once after every step).
fn stopper(stop_at: Option<u64>) -> impl FnMut() -> bool {
    let mut calls = 0;
    move || {
        calls += 1;
        stop_at.is_some_and(|k| calls >= k)
    }
}

/// Every file under `dir` (relative path → bytes).
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).expect("read_dir") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let rel = p.strip_prefix(dir).expect("under dir").to_path_buf();
                out.insert(rel, std::fs::read(&p).expect("read"));
            }
        }
    }
    out
}

/// The two folders hold the same files, byte for byte; returns how many.
fn assert_same_folder(serial: &Path, split: &Path, what: &str) -> usize {
    let (a, b) = (files(serial), files(split));
    let names = |m: &BTreeMap<PathBuf, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "{what}: the files differ");
    let differ: Vec<_> = (a.iter())
        .filter(|(name, bytes)| *bytes != &b[*name])
        .map(|(name, _)| name.display().to_string())
        .collect();
    assert!(differ.is_empty(), "{what}: {} differ", differ.join(", "));
    a.len()
}

/// Every rank ended as the serial run did (rank 0 with its state hash, the others without).
fn assert_same_end(serial: &End, ends: &[End], what: &str) {
    for (rank, e) in ends.iter().enumerate() {
        let want = End {
            hash: serial.hash.filter(|_| rank == 0),
            found_on: e.found_on.clone(),
            ..serial.clone()
        };
        assert_eq!(e, &want, "{what}: rank {rank}");
    }
}

/// The collapse with `[fields]` (a scenario file of its own, in `dir`).
fn collapse_with_fields(dir: &Path, set: &[&str]) -> Scenario {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/collapse.toml");
    let text = std::fs::read_to_string(base).expect("collapse.toml");
    let file = dir.join("collapse_fields.toml");
    let fields = "\n[fields]\nwidth = 0.01\ninterval = 0.02\nwindow = 2\n";
    std::fs::write(&file, text + fields).expect("write scenario");
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    dem2d_driver::load(&file, &set).expect("scenario")
}

/// The tower through the first 0.12 s (7501 steps: the drop lands and the base starts to
/// give way) with a row and a snapshot every 0.02 s, a checkpoint every 0.05 s and `[fields]`
/// sampled every 0.02 s: on 2 and 3 ranks every file of the output folder is the serial
/// run's, and every rank ends at the serial step with rank 0 holding the serial state.
#[test]
fn outputs_are_the_serial_runs_on_2_and_3_ranks() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let root = tmp.path();
    let sc = collapse_with_fields(
        root,
        &[
            "time.end=0.12",
            "output.interval=0.02",
            "output.checkpoint_interval=0.05",
        ],
    );
    let serial_dir = root.join("serial");
    let run = Run::create(sc.clone(), Some(&serial_dir), &OPTS).expect("serial run");
    let serial = finish(run, &mut stopper(None));
    assert_eq!(serial.outcome, Ok(Stop::Done));
    assert_eq!(serial.step, 7501);
    for ranks in [2, 3] {
        let dir = root.join(format!("ranks{ranks}"));
        let ends = on_ranks(ranks, None, |_, split| {
            Run::create_with(sc.clone(), Some(&dir), &OPTS, split)
        });
        assert_same_end(&serial, &ends, &format!("{ranks} ranks"));
        let n = assert_same_folder(&serial_dir, &dir, &format!("{ranks} ranks"));
        // run.toml, timeseries.csv, 7 snapshots of discs and of contacts with their .pvd,
        // walls.vtp, 2 plots, 3 checkpoints (0.05 s, 0.1 s, the end), and in fields/ 4 frames,
        // 4 profiles, the run's profile and fields.pvd.
        assert_eq!(n, 34, "{ranks} ranks");
        assert!(dir.join("fields").is_dir() && dir.join("checkpoints").is_dir());
    }
}

/// A stop request seen on rank 0 alone after step 2000 stops all 3 ranks at that step; the
/// checkpoint written then (gathered, the serial format) resumes on 2 ranks, and the folder
/// ends byte for byte as a serial run stopped and resumed at the same step, in the state of
/// a run that never stopped.
#[test]
fn a_stop_on_rank_0_stops_every_rank_and_resumes_on_another_count() {
    let root = tempfile::tempdir().expect("tempdir");
    let sc = scenario(
        "collapse.toml",
        &[
            "time.end=0.08",
            "output.interval=0.02",
            "output.plots=false",
        ],
    );
    let straight = Run::create(sc.clone(), None, &OPTS).expect("straight run");
    let straight = finish(straight, &mut stopper(None));
    let serial_dir = root.path().join("serial");
    let run = Run::create(sc.clone(), Some(&serial_dir), &OPTS).expect("serial run");
    let stopped = finish(run, &mut stopper(Some(2000)));
    assert_eq!(
        (stopped.outcome.clone(), stopped.step),
        (Ok(Stop::Interrupted), 2000)
    );
    let run = Run::resume(&serial_dir, &[], &OPTS).expect("serial resume");
    let serial = finish(run, &mut stopper(None));
    assert_eq!(serial.hash, straight.hash);
    let dir = root.path().join("split");
    let ends = on_ranks(3, Some(2000), |_, split| {
        Run::create_with(sc.clone(), Some(&dir), &OPTS, split)
    });
    assert_same_end(&stopped, &ends, "stopped on 3 ranks");
    let ends = on_ranks(2, None, |writes, split| {
        Run::resume_with(&dir, &[], &OPTS, writes, split)
    });
    assert_same_end(&serial, &ends, "resumed on 2 ranks");
    assert_same_folder(&serial_dir, &dir, "stopped on 3 ranks, resumed on 2");
}

/// A column of 20 undamped discs with Δt at its stability limit: the energy grows with
/// nothing to supply it (the scenario of crates/cli/tests/restart.rs).
const RISING: &str = include_str!("../../cli/tests/data/rising.toml");

/// The serial run of `sc` stops with exit code 1 and a message containing `want`; on 2 and 3
/// ranks every rank stops at the same step with the same code and message, and the folder
/// holds the serial run's files. `last`: the failure is found on the last rank (said on every
/// rank), else on rank 0.
fn assert_stops_as_serial(root: &Path, sc: &Scenario, want: &str, last: bool) {
    let serial_dir = root.join("serial");
    let run = Run::create(sc.clone(), Some(&serial_dir), &OPTS).expect("serial run");
    let serial = finish(run, &mut stopper(None));
    let Err((code, message)) = &serial.outcome else {
        panic!("the serial run did not stop: {serial:?}");
    };
    assert_eq!(*code, ExitCode::PhysicsStop);
    assert!(message.contains(want), "{message}");
    for ranks in [2, 3] {
        let dir = root.join(format!("ranks{ranks}"));
        let ends = on_ranks(ranks, None, |_, split| {
            Run::create_with(sc.clone(), Some(&dir), &OPTS, split)
        });
        assert_same_end(&serial, &ends, &format!("{ranks} ranks"));
        let note = format!("(found on rank {} of {ranks})", ranks - 1);
        for e in &ends {
            assert_eq!(e.found_on, last.then(|| note.clone()), "{ranks} ranks");
        }
        assert_same_folder(&serial_dir, &dir, &format!("{ranks} ranks"));
    }
}

/// The energy watch, which runs on rank 0 alone (it reads the summary of the gathered
/// world): on 2 and 3 ranks it stops every rank at the serial step with the serial message,
/// and the folder holds the serial run's files up to the stop.
#[test]
fn the_energy_watch_on_rank_0_stops_every_rank() {
    let root = tempfile::tempdir().expect("tempdir");
    let file = root.path().join("rising.toml");
    std::fs::write(&file, RISING).expect("write scenario");
    let sc = dem2d_driver::load(&file, &[]).expect("scenario");
    assert_stops_as_serial(root.path(), &sc, "the total energy rose by", false);
}

/// A diagnosis of the engine (a runaway overlap of soft discs under a fast impact), found by
/// the rank owning the disc — on slabs (`mpi.grid = "slabs"`) rank 0, owning the floor, and
/// with gravity upwards the last rank, owning the lid: every rank stops at the serial step with the serial message (rank 0
/// prints it), and the rows written up to the stop are the serial run's.
#[test]
fn a_diagnosis_on_any_rank_stops_every_rank() {
    for (up, last) in [("-9.8", false), ("9.8", true)] {
        let root = tempfile::tempdir().expect("tempdir");
        let gravity = format!("contact.gravity=[0.0, {up}]");
        let sc = scenario(
            "smoke.toml",
            &[
                "materials[0].k_n=1",
                "materials[0].k_s=1",
                "time.dt=1e-4",
                "mpi.grid=\"slabs\"",
                &gravity,
            ],
        );
        assert_stops_as_serial(root.path(), &sc, "run stopped at step", last);
    }
}
