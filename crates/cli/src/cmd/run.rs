//! `dem2d run`: opens a [`Run`] (a fresh one from a scenario file, or `--resume DIR` from its
//! newest checkpoint), steps it to the end and reports. The run loop — outputs, checkpoints,
//! fields, energy watch, progress — is the library `dem2d-driver`.
//!
//! Every run ends by printing `state-hash: <16 hex digits>` ([`dem2d_engine::World::state_hash`])
//! on stdout, whatever the outcome. The run stops cleanly — outputs flushed and closed — at the
//! end, on a blow-up (exit 1, the diagnosis printed, the last good checkpoint kept), when an
//! output cannot be written (exit 3, naming the file) and on SIGINT/SIGTERM/SIGHUP (exit 130,
//! after writing a checkpoint; a second signal exits at once).

use crate::args::RunArgs;
use crate::{ExitCode, Failure};
use anyhow::anyhow;
use dem2d_driver::{interrupt, Progress, Run, RunOptions, Stop};
use std::path::PathBuf;

/// Runs the scenario, or resumes a run with `--resume`.
pub fn run(a: &RunArgs) -> Result<(), Failure> {
    let opts = RunOptions {
        quiet: a.quiet,
        force: a.force,
    };
    let mut r = match (&a.resume, &a.scenario) {
        (Some(dir), _) => Run::resume(dir, &a.set, &opts)?,
        (None, Some(path)) => {
            let scenario = dem2d_driver::load_reporting(path, &a.set, a.quiet)?;
            let dir: PathBuf = a
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(&scenario.output.dir));
            // Sizes before they are spent: refuse what the machine has no room for.
            let est = dem2d_output::estimate::run_size(scenario.most_discs(), scenario.snapshots());
            if let Some(why) = dem2d_output::estimate::Room::of(&dir).shortfall(&est) {
                if !a.force {
                    return Err(Failure::new(
                        ExitCode::Input,
                        anyhow!(
                            "{}: the run {why} (estimated {}: at most {} discs, {} snapshots); \
                             raise output.interval, set output.vtu = false, write elsewhere with \
                             --out, or --force to go ahead anyway",
                            path.display(),
                            est.describe(),
                            scenario.most_discs(),
                            scenario.snapshots()
                        ),
                    ));
                }
            }
            let r = Run::create(scenario, Some(&dir), &opts)?;
            if !a.quiet {
                let (w, s) = (r.world(), r.scenario());
                eprintln!(
                    "dem2d run {}: {} discs, {} walls, Δt = {:.4e} s, {} steps to t = {} s, \
                     output to {} (estimated {})",
                    path.display(),
                    w.particles().len(),
                    w.walls().len(),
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
    interrupt::install();
    let steps = r.end_step();
    let end_time = r.scenario().end_time;
    let dir = r.dir().map(PathBuf::from).unwrap_or_default();
    let mut progress = Progress::new(steps, end_time, a.quiet);
    let result = r.complete(&mut interrupt::requested, &mut progress);
    let hash = r.world().state_hash();
    match result {
        Ok(Stop::Done) => {
            progress.finish(steps, end_time, r.world().particles().len());
            let closed = r.close();
            println!("state-hash: {hash:016x}");
            closed?;
            if !a.quiet {
                eprintln!("outputs in {}", dir.display());
            }
            Ok(())
        }
        Ok(Stop::Interrupted) => {
            progress.abandon();
            let saved = r.write_checkpoint();
            let (step, time) = (r.world().step_count(), r.world().time());
            let closed = r.close();
            println!("state-hash: {hash:016x}");
            let saved = saved?;
            closed?;
            Err(Failure::new(
                ExitCode::Interrupted,
                anyhow!(
                    "stopped at step {step} (t = {time:.6e} s) on request; checkpoint {}, \
                     outputs flushed and closed.\nResume with: dem2d run --resume {}",
                    saved.display(),
                    dir.display()
                ),
            ))
        }
        Err(f) => {
            progress.abandon();
            // Keep what was written valid (csv flushed, pvd closed, plots of the part run).
            let f = r.explain(f);
            let _ = r.close();
            println!("state-hash: {hash:016x}");
            Err(f)
        }
    }
}
