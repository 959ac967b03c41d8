//! `dem2d run`: opens a [`Run`] (a fresh one from a scenario file, or `--resume DIR` from its
//! newest checkpoint), steps it to the end and reports. The run loop — outputs, checkpoints,
//! fields, energy watch, progress — is the library `dem2d-driver`.
//!
//! Every run ends by printing `state-hash: <16 hex digits>` ([`dem2d_engine::World::state_hash`])
//! on stdout, whatever the outcome. The run stops cleanly — outputs flushed and closed — at the
//! end, on a blow-up (exit 1, the diagnosis printed, the last good checkpoint kept), when an
//! output cannot be written (exit 3, naming the file) and on SIGINT/SIGTERM/SIGHUP (exit 130,
//! after writing a checkpoint; a second signal exits at once).
//!
//! Built with the feature `mpi` and started by `mpirun -np K`, the same command runs the same
//! [`Run`] loop on every rank over the domain decomposition of `dem2d-mpi`
//! (`dem2d_mpi::stepper::Distributed`): rank 0 writes the serial run's files, prints and
//! exits with the run's code; the other ranks step their parts in silence (docs/mpi.md).

use crate::args::RunArgs;
use crate::{ExitCode, Failure};
use anyhow::anyhow;
use dem2d_driver::{interrupt, Progress, Run, RunOptions, Stepper, Stop};
use dem2d_engine::World;
use dem2d_scenario::Scenario;
use std::path::PathBuf;

/// Runs the scenario, or resumes a run with `--resume` (under `mpirun`, on every rank, when
/// built with the feature `mpi`).
pub fn run(a: &RunArgs) -> Result<(), Failure> {
    #[cfg(feature = "mpi")]
    if dem2d_mpi::stepper::under_mpirun() {
        return distributed(a);
    }
    drive(a, true, None, |w, _| Ok(w))
}

/// `dem2d run` on one rank of `mpirun`. Every failure is every rank's (the driver's loop
/// agrees on it), so rank 0 alone reports it and exits with its code; the other ranks exit
/// with 0 after MPI is finalised (when the run is dropped), so that mpirun, which aborts the
/// job when a rank exits with another code, lets rank 0 finish its report.
#[cfg(feature = "mpi")]
fn distributed(a: &RunArgs) -> Result<(), Failure> {
    use dem2d_mpi::comm::Comm;
    let Some(comm) = dem2d_mpi::mpi_comm::MpiComm::init() else {
        return Err(Failure::new(
            ExitCode::Runtime,
            anyhow!("MPI could not be initialised"),
        ));
    };
    let writes = comm.rank() == 0;
    let ranks = comm.size();
    let result = drive(a, writes, Some(ranks), move |w, sc| {
        dem2d_mpi::stepper::Distributed::for_scenario(comm, w, sc)
    });
    match result {
        Err(_) if !writes => std::process::exit(0),
        r => r,
    }
}

/// The run on this process: the whole world (`split` = `Ok`), or this rank's part of it.
/// `writes`: whether this process writes the outputs and prints; `ranks`: the number of
/// ranks of a distributed run (named in the hint to resume).
fn drive<S: Stepper>(
    a: &RunArgs,
    writes: bool,
    ranks: Option<usize>,
    split: impl FnOnce(World, &Scenario) -> Result<S, Failure>,
) -> Result<(), Failure> {
    let mut walls = 0;
    // A refusal of rank 0 alone (the room on its disk) stops every rank before any file is
    // written: it is told to every rank once the parts are made.
    let refusal = std::cell::Cell::new(None);
    let split = |w: World, sc: &Scenario| {
        walls = w.walls().len();
        let mut s = split(w, sc)?;
        s.agree(false, refusal.take())?;
        Ok(s)
    };
    let opts = RunOptions {
        quiet: a.quiet,
        force: a.force,
    };
    let mut r = match (&a.resume, &a.scenario) {
        (Some(dir), _) => Run::resume_with(dir, &a.set, &opts, writes, split)?,
        (None, Some(path)) => {
            let scenario = dem2d_driver::load_reporting(path, &a.set, a.quiet || !writes)?;
            let dir: PathBuf = a
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(&scenario.output.dir));
            // Sizes before they are spent: refuse what the machine has no room for.
            let est = dem2d_output::estimate::run_size(scenario.most_discs(), scenario.snapshots());
            let room = (writes && !a.force)
                .then(|| dem2d_output::estimate::Room::of(&dir).shortfall(&est))
                .flatten();
            if let Some(why) = room {
                refusal.set(Some(Failure::new(
                    ExitCode::Input,
                    anyhow!(
                        "{}: the run {why} (estimated {}: at most {} discs, {} snapshots); raise \
                         output.interval, set output.vtu = false, write elsewhere with --out, \
                         or --force to go ahead anyway",
                        path.display(),
                        est.describe(),
                        scenario.most_discs(),
                        scenario.snapshots()
                    ),
                )));
            }
            let r = Run::create_with(scenario, Some(&dir), &opts, split)?;
            if writes && !a.quiet {
                let (w, s) = (r.stepper(), r.scenario());
                eprintln!(
                    "dem2d run {}: {} discs, {} walls, Δt = {:.4e} s, {} steps to t = {} s, \
                     output to {} (estimated {})",
                    path.display(),
                    w.particles(),
                    walls,
                    s.params.dt,
                    s.steps(),
                    s.end_time,
                    dir.display(),
                    est.describe()
                );
            }
            r
        }
        (None, None) => {
            return Err(Failure::new(
                ExitCode::Input,
                anyhow!("give a scenario file, or --resume DIR"),
            ))
        }
    };
    interrupt::install(writes);
    let steps = r.end_step();
    let end_time = r.scenario().end_time;
    let dir = r.dir().map(PathBuf::from).unwrap_or_default();
    let mut progress = Progress::new(steps, end_time, a.quiet || !writes);
    let result = r.complete(&mut interrupt::requested, &mut progress);
    // The whole world's (gathered on rank 0 of a distributed run).
    let hash = r.whole().ok().flatten().map(|w| w.state_hash());
    let print_hash = || {
        if let Some(hash) = hash {
            println!("state-hash: {hash:016x}");
        }
    };
    match result {
        Ok(Stop::Done) => {
            progress.finish(steps, end_time, r.stepper().particles());
            let closed = r.close();
            print_hash();
            closed?;
            if writes && !a.quiet {
                eprintln!("outputs in {}", dir.display());
            }
            Ok(())
        }
        Ok(Stop::Interrupted) => {
            progress.abandon();
            let saved = r.checkpoint_now();
            let (step, time) = (r.stepper().step_count(), r.stepper().time());
            let closed = r.close();
            print_hash();
            let saved = saved?.unwrap_or_default();
            closed?;
            let resume = match ranks {
                Some(k) => format!(
                    "mpirun -np {k} dem2d run --resume {0} (on any number of ranks, or \
                     serial: dem2d run --resume {0})",
                    dir.display()
                ),
                None => format!("dem2d run --resume {}", dir.display()),
            };
            Err(Failure::new(
                ExitCode::Interrupted,
                anyhow!(
                    "stopped at step {step} (t = {time:.6e} s) on request; checkpoint {}, \
                     outputs flushed and closed.\nResume with: {resume}",
                    saved.display(),
                ),
            ))
        }
        Err(f) => {
            progress.abandon();
            // Keep what was written valid (csv flushed, pvd closed, plots of the part run).
            let f = r.explain(f);
            let _ = r.close();
            print_hash();
            Err(f)
        }
    }
}
