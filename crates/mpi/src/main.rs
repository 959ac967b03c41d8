//! `dem2d-mpi`: a dem2d run or benchmark split over MPI ranks (`mpirun -np K dem2d-mpi …`),
//! ending with the serial run's `state-hash` (docs/mpi.md).
//!
//! ```text
//! dem2d-mpi run SCENARIO [--set KEY=VALUE]… [--threads N] [--checkpoint DIR] [--from FILE]
//! dem2d-mpi bench --case dense|settling|flowing|shear --particles N [--steps S] [--threads N]
//! (either with --serial; either with --balance count|work|time, --rebalance-every N and
//! --grid auto|slabs|CxR, for a run over `[mpi] balance`, `[mpi] rebalance_every` and
//! `[mpi] grid`)
//! ```
//!
//! `--serial` runs the same steps on the undivided world without any decomposition: the
//! reference the ranks must match.
//!
//! `run` takes the steps `dem2d run` takes (to `time.end`, plus the step that records the state
//! at `time.end`) and prints `state-hash: …` as `dem2d run` does; it writes no outputs — the
//! run with outputs, checkpoints, energy watch and signals is `mpirun -np K dem2d run SCENARIO
//! --out DIR` with `dem2d` built with `--features mpi` (`--checkpoint DIR` writes the final state, gathered on rank 0, as a serial checkpoint into
//! DIR; `--from FILE` starts from such a checkpoint, written on any number of ranks or by
//! `dem2d run`, and steps on to the scenario's end).
//! `bench` prints the rate and the hash of the whole world's state. Exit codes: 0 done,
//! 1 a diagnosis (every rank stops), 2 bad input.

use dem2d_engine::World;
use dem2d_mpi::comm::{Comm, ThreadComm};
use dem2d_mpi::mpi_comm::MpiComm;
use dem2d_mpi::{Part, PartError, Timing};
use std::path::PathBuf;
use std::time::Instant;

struct Args {
    cmd: String,
    scenario: Option<PathBuf>,
    set: Vec<String>,
    threads: usize,
    case: String,
    particles: usize,
    steps: Option<u64>,
    checkpoint: Option<PathBuf>,
    from: Option<PathBuf>,
    serial: bool,
    balance: Option<dem2d_mpi::Balance>,
    rebalance_every: Option<u64>,
    grid: Option<dem2d_mpi::Grid>,
}

fn parse() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let cmd = it
        .next()
        .ok_or("give a command: run SCENARIO, or bench --case C")?;
    let mut a = Args {
        cmd,
        scenario: None,
        set: Vec::new(),
        threads: 1,
        case: "dense".into(),
        particles: 100_000,
        steps: None,
        checkpoint: None,
        from: None,
        serial: false,
        balance: None,
        rebalance_every: None,
        grid: None,
    };
    while let Some(x) = it.next() {
        let mut value = |what: &str| it.next().ok_or(format!("{x}: give {what}"));
        match x.as_str() {
            "--set" => a.set.push(value("KEY=VALUE")?),
            "--threads" => {
                a.threads = value("a thread count")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}; give a whole number ≥ 1"))?
            }
            "--case" => a.case = value("dense, settling, flowing or shear")?,
            "--particles" => {
                a.particles = value("a disc count")?
                    .parse()
                    .map_err(|e| format!("--particles: {e}; give a whole number"))?
            }
            "--steps" => {
                a.steps = Some(
                    value("a step count")?
                        .parse()
                        .map_err(|e| format!("--steps: {e}; give a whole number"))?,
                )
            }
            "--checkpoint" => a.checkpoint = Some(PathBuf::from(value("a folder")?)),
            "--from" => a.from = Some(PathBuf::from(value("a checkpoint file")?)),
            "--serial" => a.serial = true,
            "--balance" => {
                a.balance = Some(match value("count, work or time")?.as_str() {
                    "count" => dem2d_mpi::Balance::Count,
                    "work" => dem2d_mpi::Balance::Work,
                    "time" => dem2d_mpi::Balance::Time,
                    b => return Err(format!("--balance: '{b}'; give count, work or time")),
                })
            }
            "--rebalance-every" => {
                a.rebalance_every = Some(value("a build count")?.parse().map_err(|e| {
                    format!("--rebalance-every: {e}; give a whole number ≥ 0 (0: never)")
                })?)
            }
            "--grid" => a.grid = Some(value("auto, slabs or COLUMNSxROWS")?.parse()?),
            "--quiet" | "--force" => {}
            "--out" | "--resume" => {
                return Err(format!(
                    "{x}: dem2d-mpi writes no outputs; for a run with outputs, checkpoints and \
                     --resume use `mpirun -np K dem2d run …` with dem2d built by `cargo build \
                     --release -p dem2d-cli --features mpi` (docs/mpi.md)"
                ))
            }
            s if !s.starts_with('-') && a.scenario.is_none() => a.scenario = Some(s.into()),
            s => return Err(format!("unknown argument '{s}'")),
        }
    }
    Ok(a)
}

fn main() {
    if !dem2d_mpi::stepper::under_mpirun() {
        let comm = ThreadComm::group(1).pop().expect("one rank");
        return main_with(comm);
    }
    let Some(comm) = MpiComm::init() else {
        eprintln!("dem2d-mpi: MPI could not be initialised");
        std::process::exit(2);
    };
    main_with(comm)
}

fn main_with<C: Comm>(comm: C) {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            if comm.rank() == 0 {
                eprintln!("dem2d-mpi: {e}");
            }
            std::process::exit(2);
        }
    };
    let rank = comm.rank();
    let result = match args.cmd.as_str() {
        "run" => run(comm, &args),
        "bench" => bench(comm, &args),
        c => Err((2, format!("unknown command '{c}': run or bench"))),
    };
    if let Err((code, e)) = result {
        // Refusals of the input are the same on every rank: said once.
        if code != 2 || rank == 0 {
            eprintln!("dem2d-mpi: {e}");
        }
        std::process::exit(code);
    }
}

type Fail = (i32, String);

fn engine(e: impl std::fmt::Display) -> Fail {
    (2, e.to_string())
}

/// Steps `part` `steps` times; a failure on one rank stops every rank with its message.
fn advance<C: Comm>(part: &mut Part<C>, steps: u64) -> Result<(), Fail> {
    for _ in 0..steps {
        match part.step() {
            Ok(()) => {}
            Err(PartError::Elsewhere) => return Err((1, "stopped: another rank failed".into())),
            Err(e) => part.comm().abort(&e.to_string(), 1),
        }
    }
    Ok(())
}

fn finish<C: Comm>(
    part: &mut Part<C>,
    started: Instant,
    steps: u64,
    ckpt: Option<&PathBuf>,
) -> Result<(), Fail> {
    let seconds = started.elapsed().as_secs_f64();
    let size = part.comm().size();
    let owned = part.owned_count();
    let local = part.world().particles().len();
    let t = part.timing;
    // Every rank's phases (wall seconds over the timed steps), in one write so that the
    // ranks' lines do not interleave.
    let line = format!(
        "dem2d-mpi: rank {} of {size} ({}): {owned} discs owned, {} ghosts; engine steps {:.3} \
         s, reductions {:.3} s (waiting included), ghost exchange {:.3} s, redistribution {:.3} \
         s at {} rebuilds ({} disc records, {} cuts)\n",
        part.rank(),
        grid_name(part.grid_shape()),
        local - owned,
        t.step,
        t.reduce,
        t.ghosts,
        t.redistribute,
        t.rebuilds,
        t.moved,
        t.recuts
    );
    let _ = std::io::Write::write_all(&mut std::io::stderr(), line.as_bytes());
    if let Some(whole) = part.gather().map_err(engine)? {
        let how = format!(
            "on {size} ranks (rank 0 owns {owned} discs and holds {local}; spent {:.3} s \
             redistributing at {} rebuilds, {:.3} s exchanging ghosts)",
            t.redistribute, t.rebuilds, t.exchange
        );
        report(&whole, steps, seconds, &how, ckpt)?;
    }
    Ok(())
}

/// A grid's shape as the report names it: "slabs" or "C×R grid".
fn grid_name((columns, rows): (usize, usize)) -> String {
    if columns == 1 {
        format!("{rows} slab{}", if rows == 1 { "" } else { "s" })
    } else {
        format!("{columns}×{rows} grid")
    }
}

/// The reference: the same steps on the undivided world, without any rank (`--serial`).
fn serial(mut w: World, untimed: u64, steps: u64, ckpt: Option<&PathBuf>) -> Result<(), Fail> {
    let step = |w: &mut World| w.step().map_err(|e| (1, e.to_string()));
    for _ in 0..untimed {
        step(&mut w)?;
    }
    let started = Instant::now();
    for _ in 0..steps {
        step(&mut w)?;
    }
    let seconds = started.elapsed().as_secs_f64();
    report(&w, steps, seconds, "serially", ckpt)
}

/// Prints the rate and the hashes of the whole world `w` after `steps` timed steps; writes a
/// checkpoint into `ckpt` if given.
fn report(
    w: &World,
    steps: u64,
    seconds: f64,
    how: &str,
    ckpt: Option<&PathBuf>,
) -> Result<(), Fail> {
    let n = w.particles().len();
    eprintln!(
        "dem2d-mpi: {n} discs, {steps} steps {how} in {seconds:.3} s: {:.3e} particle-steps/s",
        n as f64 * steps as f64 / seconds,
    );
    if let Some(path) = ckpt {
        std::fs::create_dir_all(path).map_err(|e| (3, format!("{}: {e}", path.display())))?;
        let file =
            dem2d_checkpoint::write_checkpoint(path, w, 3).map_err(|e| (3, e.to_string()))?;
        eprintln!("dem2d-mpi: checkpoint {}", file.display());
    }
    println!("state-hash: {:016x}", w.state_hash());
    println!(
        "bench-hash: {:016x}",
        dem2d_bench::state_hash(w.particles())
    );
    Ok(())
}

fn run<C: Comm>(comm: C, a: &Args) -> Result<(), Fail> {
    let path = a
        .scenario
        .as_ref()
        .ok_or((2, "run: give a scenario file".to_string()))?;
    let mut scenario = dem2d_driver::load(path, &a.set).map_err(|f| (2, format!("{f:#}")))?;
    scenario.params.threads = a.threads;
    let world = match &a.from {
        Some(file) => dem2d_checkpoint::load_world(file, a.threads).map_err(engine)?,
        None => dem2d_scenario::build_world(&scenario).map_err(engine)?,
    };
    let steps = dem2d_mpi::run_steps(&scenario).saturating_sub(world.step_count());
    if a.serial {
        return serial(world, 0, steps, a.checkpoint.as_ref());
    }
    let grid = a.grid.unwrap_or(scenario.mpi_grid.into());
    let mut part = Part::with_grid(comm, world, grid).map_err(engine)?;
    part.set_balance(a.balance.unwrap_or(scenario.mpi_balance.into()));
    part.set_rebalance_every(a.rebalance_every.or(scenario.mpi_rebalance_every));
    let started = Instant::now();
    advance(&mut part, steps)?;
    finish(&mut part, started, steps, a.checkpoint.as_ref())
}

fn bench<C: Comm>(comm: C, a: &Args) -> Result<(), Fail> {
    let case: dem2d_bench::Case = a.case.parse().map_err(|e| (2, e))?;
    let world = dem2d_bench::build(case, a.particles, a.threads, 1).map_err(engine)?;
    let steps = a
        .steps
        .unwrap_or_else(|| dem2d_bench::default_steps(case, a.particles));
    if a.serial {
        return serial(world, 1, steps, None);
    }
    let mut part = Part::with_grid(comm, world, a.grid.unwrap_or_default()).map_err(engine)?;
    part.set_balance(a.balance.unwrap_or_default());
    part.set_rebalance_every(a.rebalance_every);
    // As `dem2d bench`: the first step (the first build) is not timed.
    advance(&mut part, 1)?;
    // The phases reported are those of the timed steps.
    part.timing = Timing::default();
    let started = Instant::now();
    advance(&mut part, steps)?;
    finish(&mut part, started, steps, None)
}
