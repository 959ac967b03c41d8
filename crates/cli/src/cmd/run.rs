//! `dem2d run`: load, validate, build the world (or restore it from a checkpoint with
//! `--resume`), step to the end, recording a time-series row and a snapshot every
//! `output.interval` of simulated time and a checkpoint every `output.checkpoint_interval`.
//!
//! Every run ends by printing `state-hash: <16 hex digits>` ([`World::state_hash`]) on stdout,
//! whatever the outcome. The run stops cleanly — outputs flushed and closed — at the end, on a
//! blow-up (exit 1, the diagnosis printed, the last good checkpoint kept), when an output cannot
//! be written (exit 3, naming the file) and on SIGINT/SIGTERM/SIGHUP (exit 130, after writing a
//! checkpoint; a second signal exits at once).

use crate::args::RunArgs;
use crate::progress::Progress;
use crate::{ExitCode, Failure};
use anyhow::anyhow;
use dem2d_checkpoint::CheckpointError;
use dem2d_engine::{EnergyWatch, EngineError, StepSummary, World};
use dem2d_output::{names, OutputError, RunOutput};
use dem2d_scenario::{OutputSettings, Scenario};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Steps between progress updates.
const PROGRESS_EVERY: u64 = 256;

/// Tolerance of the [`EnergyWatch`] fed with every summary the run takes.
pub const ENERGY_TOLERANCE: f64 = 0.05;

/// The folder of a run directory holding its checkpoints.
pub const CHECKPOINTS: &str = "checkpoints";

/// Set by the first SIGINT/SIGTERM/SIGHUP; the run loop stops at the end of the step.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// A run ready to step: the scenario, the world, its open outputs.
struct Run {
    scenario: Scenario,
    world: World,
    out: RunOutput,
    dir: PathBuf,
    fields: super::fields::RunFields,
    /// The newest checkpoint written, or the one resumed from.
    checkpoint: Option<PathBuf>,
}

/// How the stepping ended, when it did not fail.
enum Stop {
    Done,
    Interrupted,
}

/// Runs the scenario, or resumes a run with `--resume`.
pub fn run(a: &RunArgs) -> Result<(), Failure> {
    let r = match (&a.resume, &a.scenario) {
        (Some(dir), _) => open_resumed(a, dir)?,
        (None, Some(path)) => open_new(a, path)?,
        (None, None) => {
            return Err(Failure::new(
                ExitCode::Input,
                anyhow!("give a scenario file, or --resume DIR"),
            ))
        }
    };
    install_interrupt_handler();
    let Run {
        scenario,
        mut world,
        mut out,
        dir,
        mut fields,
        mut checkpoint,
    } = r;
    let o = &scenario.output;
    let checkpoints = dir.join(CHECKPOINTS);
    let keep = o.checkpoint_keep;
    let steps = scenario.steps();
    let dt = world.params().dt;
    let half = 0.5 * dt;
    let start = world.step_count();
    let interval = o.interval;
    // Records at the first step at or after each k × interval (k = 0, 1, …), within Δt/2;
    // checkpoints likewise at k × checkpoint_interval (k = 1, 2, …), right after that step.
    let mut k_next = first_due(start, dt, interval, 0);
    let mut ckpt_next = o
        .checkpoint_interval
        .map(|c| (c, first_due(start, dt, c, 1)));
    let mut last_record = out.last_time().unwrap_or(f64::NEG_INFINITY);
    let mut watch = EnergyWatch::new(ENERGY_TOLERANCE);
    if start > 0 {
        feed_past_rows(&mut watch, &world, &dir);
    }
    let mut progress = Progress::new(steps, scenario.end_time, a.quiet);
    let result = (|| -> Result<Stop, Failure> {
        for n in start..steps {
            let t = world.time();
            if t + half >= k_next as f64 * interval {
                record(&mut world, &mut out, o, &mut watch)?;
                last_record = t;
                while k_next as f64 * interval <= t + half {
                    k_next += 1;
                }
            } else {
                world.step().map_err(engine_failure)?;
            }
            fields.after_step(&world)?;
            if let Some((c, k)) = &mut ckpt_next {
                if t + half >= *k as f64 * *c {
                    checkpoint = Some(save_checkpoint(&checkpoints, &world, keep)?);
                    while *k as f64 * *c <= t + half {
                        *k += 1;
                    }
                }
            }
            if n % PROGRESS_EVERY == 0 {
                progress.update(n, world.time(), world.particles().len());
            }
            if INTERRUPTED.load(Ordering::SeqCst) {
                return Ok(Stop::Interrupted);
            }
        }
        // The state at t_end, unless just recorded (one more step, whose start is t_end).
        if last_record + half < scenario.end_time && world.step_count() <= steps {
            record(&mut world, &mut out, o, &mut watch)?;
        }
        // A checkpoint of the end, so that the run can be extended (--resume --set time.end=…).
        if ckpt_next.is_some() {
            checkpoint = Some(save_checkpoint(&checkpoints, &world, keep)?);
        }
        Ok(Stop::Done)
    })();
    let hash = world.state_hash();
    match result {
        Ok(Stop::Done) => {
            progress.finish(steps, scenario.end_time, world.particles().len());
            let closed = fields
                .finish()
                .and_then(|()| finish(out, &dir, o).map_err(output_failure));
            println!("state-hash: {hash:016x}");
            closed?;
            if !a.quiet {
                eprintln!("outputs in {}", dir.display());
            }
            Ok(())
        }
        Ok(Stop::Interrupted) => {
            progress.abandon();
            let saved = save_checkpoint(&checkpoints, &world, keep);
            let _ = fields.finish();
            let closed = finish(out, &dir, o);
            println!("state-hash: {hash:016x}");
            let saved = saved?;
            closed.map_err(output_failure)?;
            Err(Failure::new(
                ExitCode::Interrupted,
                anyhow!(
                    "stopped at step {} (t = {:.6e} s) on request; checkpoint {}, outputs flushed \
                     and closed.\nResume with: dem2d run --resume {}",
                    world.step_count(),
                    world.time(),
                    saved.display(),
                    dir.display()
                ),
            ))
        }
        Err(f) => {
            progress.abandon();
            // Keep what was written valid (csv flushed, pvd closed, plots of the part run).
            let _ = finish(out, &dir, o);
            let _ = fields.finish();
            println!("state-hash: {hash:016x}");
            Err(explain_stop(f, checkpoint.as_deref(), &dir))
        }
    }
}

/// A fresh run of the scenario file `path`.
fn open_new(a: &RunArgs, path: &Path) -> Result<Run, Failure> {
    let scenario = super::load(path, &a.set)?;
    let world =
        dem2d_scenario::build_world(&scenario).map_err(|e| Failure::new(ExitCode::Input, e))?;
    let dir: PathBuf = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(&scenario.output.dir));
    let resolved = dem2d_scenario::resolved_toml(&scenario);
    let out = RunOutput::create(&dir, &world, &resolved).map_err(output_failure)?;
    // Checkpoints of an earlier run in this folder would be resumed instead of this one's.
    clear_checkpoints(&dir.join(CHECKPOINTS))?;
    // `[fields]`: coarse-grained fields into DIR/fields (a no-op without the section).
    let fields = super::fields::RunFields::new(&scenario, &dir, a.quiet)?;
    if !a.quiet {
        eprintln!(
            "dem2d run {}: {} discs, {} walls, Δt = {:.4e} s, {} steps to t = {} s, output to {}",
            path.display(),
            world.particles().len(),
            world.walls().len(),
            scenario.params.dt,
            scenario.steps(),
            scenario.end_time,
            dir.display()
        );
    }
    Ok(Run {
        scenario,
        world,
        out,
        dir,
        fields,
        checkpoint: None,
    })
}

/// `--resume DIR`: the scenario of DIR/run.toml (with `--set time.end=…` only), the world of
/// the newest readable checkpoint in DIR/checkpoints, the outputs cut back to it.
fn open_resumed(a: &RunArgs, dir: &Path) -> Result<Run, Failure> {
    let input = |e: anyhow::Error| Failure::new(ExitCode::Input, e);
    let run_toml = dir.join(names::RUN_TOML);
    if let Some(bad) = a
        .set
        .iter()
        .find(|s| s.split_once('=').map(|(k, _)| k.trim()) != Some("time.end"))
    {
        return Err(input(anyhow!(
            "--set {bad}: with --resume only `--set time.end=…` may be given (the run continues \
             with the scenario of {} and the state of its checkpoint)",
            run_toml.display()
        )));
    }
    if !run_toml.is_file() {
        return Err(input(anyhow!(
            "{}: not a dem2d run folder (no {})",
            dir.display(),
            names::RUN_TOML
        )));
    }
    let scenario = super::load(&run_toml, &a.set)?;
    let ck_dir = dir.join(CHECKPOINTS);
    let found = if ck_dir.is_dir() {
        dem2d_checkpoint::list_checkpoints(&ck_dir).map_err(|e| input(anyhow!("{e}")))?
    } else {
        Vec::new()
    };
    if found.is_empty() {
        return Err(input(anyhow!(
            "{}: no checkpoint to resume from (the run had no output.checkpoint_interval and \
             was not interrupted); run it again from the start with: dem2d run {} --out {}",
            ck_dir.display(),
            run_toml.display(),
            dir.display()
        )));
    }
    // The newest checkpoint that reads; a corrupted one is reported and an older one tried.
    let mut last_error = None;
    let mut restored = None;
    for (_, path) in found.iter().rev() {
        match dem2d_checkpoint::load_world(path, scenario.params.threads) {
            Ok(w) => {
                restored = Some((w, path.clone()));
                break;
            }
            Err(e) => {
                eprintln!("dem2d: warning: {e}; trying an older checkpoint");
                last_error = Some(e);
            }
        }
    }
    let Some((world, path)) = restored else {
        let e = last_error.map_or_else(|| "no checkpoint".to_string(), |e| e.to_string());
        return Err(input(anyhow!(
            "no checkpoint of this run could be read; the oldest: {e}"
        )));
    };
    if world.params().dt.to_bits() != scenario.params.dt.to_bits() {
        return Err(input(anyhow!(
            "{}: Δt = {:e} s, but the checkpoint {} has Δt = {:e} s: run.toml is not this run's",
            run_toml.display(),
            scenario.params.dt,
            path.display(),
            world.params().dt
        )));
    }
    let s = world.step_count();
    // The checkpoint of step S follows the row of step S − 1 at the latest: keep up to it.
    let cut = if s == 0 {
        f64::NEG_INFINITY
    } else {
        (s - 1) as f64 * world.params().dt
    };
    let out = RunOutput::resume(dir, &world, cut).map_err(output_failure)?;
    if !a.set.is_empty() {
        out.rewrite_run_toml(&dem2d_scenario::resolved_toml(&scenario))
            .map_err(output_failure)?;
    }
    // The fields recorder would start DIR/fields afresh, losing the part already run.
    let fields = if scenario.fields.is_some() {
        eprintln!(
            "dem2d: warning: [fields] is not recorded by a resumed run; compute the fields \
             afterwards with `dem2d fields {}`",
            dir.display()
        );
        let mut without = scenario.clone();
        without.fields = None;
        super::fields::RunFields::new(&without, dir, a.quiet)?
    } else {
        super::fields::RunFields::new(&scenario, dir, a.quiet)?
    };
    if !a.quiet {
        eprintln!(
            "dem2d run --resume {}: from {} (step {s}, t = {:.6e} s), {} discs, to t = {} s \
             ({} steps)",
            dir.display(),
            path.display(),
            world.time(),
            world.particles().len(),
            scenario.end_time,
            scenario.steps().saturating_sub(s)
        );
    }
    Ok(Run {
        scenario,
        world,
        out,
        dir: dir.to_path_buf(),
        fields,
        checkpoint: Some(path),
    })
}

/// The smallest k ≥ `k_min` with k × `interval` beyond the last step before `start`
/// (t_{start−1} + Δt/2): the next event of a schedule when resuming at step `start`.
fn first_due(start: u64, dt: f64, interval: f64, k_min: u64) -> u64 {
    if start == 0 {
        return k_min;
    }
    let past = (start - 1) as f64 * dt + 0.5 * dt;
    let mut k = ((past / interval).floor().max(0.0) as u64).max(k_min);
    while k > k_min && (k - 1) as f64 * interval > past {
        k -= 1;
    }
    while k as f64 * interval <= past {
        k += 1;
    }
    k
}

/// Feeds the rows kept in DIR/timeseries.csv to the energy watch, so that a resumed run judges
/// the energy against the same history as one that never stopped.
fn feed_past_rows(watch: &mut EnergyWatch, world: &World, dir: &Path) {
    let Ok((header, rows)) = dem2d_output::read_timeseries(&dir.join(names::TIMESERIES)) else {
        return;
    };
    let col = |name: &str| header.iter().position(|h| h == name);
    let cols = [
        "time",
        "step",
        "kinetic_energy",
        "rotational_energy",
        "elastic_energy",
        "potential_energy",
    ]
    .map(col);
    let [Some(t), Some(st), Some(k), Some(r), Some(e), Some(p)] = cols else {
        return;
    };
    for row in rows {
        let s = StepSummary {
            time: row[t],
            step: row[st] as u64,
            kinetic_energy: row[k],
            rotational_energy: row[r],
            elastic_energy: row[e],
            potential_energy: row[p],
            ..StepSummary::default()
        };
        let _ = watch.check(world, &s);
    }
}

/// One step that also returns the summary at its start, recorded as a row (and a snapshot)
/// and checked by the energy watch.
fn record(
    world: &mut World,
    out: &mut RunOutput,
    o: &OutputSettings,
    watch: &mut EnergyWatch,
) -> Result<(), Failure> {
    let summary = world.step_with_summary().map_err(engine_failure)?;
    let res = if o.vtu {
        out.record(world, &summary)
    } else {
        out.record_row(world, &summary)
    };
    res.map_err(output_failure)?;
    watch
        .check(world, &summary)
        .map_err(|d| engine_failure(EngineError::BlowUp(d)))
}

/// Writes a checkpoint into `dir` (created if needed), keeping the newest `keep`.
fn save_checkpoint(dir: &Path, world: &World, keep: usize) -> Result<PathBuf, Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|source| CheckpointError::Io {
            action: "cannot create checkpoint folder",
            path: dir.to_path_buf(),
            source,
        })
        .and_then(|()| dem2d_checkpoint::write_checkpoint(dir, world, keep))
        .map_err(|e| {
            // The message holds its cause already: no source chain repeated by `{:#}`.
            Failure::new(
                ExitCode::Runtime,
                anyhow!("the checkpoint could not be written; the run stopped: {e}"),
            )
        })
}

/// Removes the checkpoints of an earlier run from `dir`.
fn clear_checkpoints(dir: &Path) -> Result<(), Failure> {
    if !dir.is_dir() {
        return Ok(());
    }
    let found =
        dem2d_checkpoint::list_checkpoints(dir).map_err(|e| Failure::new(ExitCode::Runtime, e))?;
    for (_, path) in found {
        std::fs::remove_file(&path).map_err(|e| {
            Failure::new(
                ExitCode::Runtime,
                anyhow!("cannot remove old checkpoint {}: {e}", path.display()),
            )
        })?;
    }
    Ok(())
}

/// Adds to a failure what was kept and how to go on.
fn explain_stop(f: Failure, checkpoint: Option<&Path>, dir: &Path) -> Failure {
    let kept = match checkpoint {
        Some(p) => format!("the last good checkpoint is {}", p.display()),
        None => "no checkpoint was written (set output.checkpoint_interval to keep some)".into(),
    };
    let more = match f.code {
        ExitCode::PhysicsStop => format!(
            "\n  {kept}; the rows and snapshots up to the last recorded step are in {} \
             (docs/blowup.md explains the message)",
            dir.display()
        ),
        ExitCode::Runtime if checkpoint.is_some() => format!(
            "\n  {kept}; once the output can be written, continue with: dem2d run --resume {}",
            dir.display()
        ),
        _ => return f,
    };
    Failure::new(f.code, anyhow!("{:#}{more}", f.error))
}

fn finish(out: RunOutput, dir: &Path, o: &OutputSettings) -> Result<(), OutputError> {
    if o.plots {
        out.finish()?;
    } else {
        drop(out);
    }
    if !o.csv {
        let _ = std::fs::remove_file(dir.join(names::TIMESERIES));
    }
    Ok(())
}

/// SIGINT, SIGTERM and SIGHUP: the first asks the run loop to stop after the current step,
/// the second exits at once (exit 130; every file but a partial last CSV line is intact).
fn install_interrupt_handler() {
    let set = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            eprintln!("\ndem2d: second interrupt: exiting at once");
            std::process::exit(ExitCode::Interrupted as i32);
        }
        eprintln!(
            "\ndem2d: interrupt: stopping after this step and writing a checkpoint \
             (interrupt again to exit at once)"
        );
    });
    if let Err(e) = set {
        eprintln!("dem2d: warning: Ctrl-C and SIGTERM will not stop the run cleanly: {e}");
    }
}

fn output_failure(e: OutputError) -> Failure {
    Failure::new(
        ExitCode::Runtime,
        anyhow!("output could not be written; the run stopped: {e}"),
    )
}

fn engine_failure(e: EngineError) -> Failure {
    let code = match e {
        EngineError::BlowUp(_) => ExitCode::PhysicsStop,
        _ => ExitCode::Input,
    };
    Failure::new(code, e)
}
