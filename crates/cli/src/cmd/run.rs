//! `dem2d run`: load, validate, build the world, step to the end, recording a time-series
//! row and a snapshot every `output.interval` of simulated time.

use crate::args::RunArgs;
use crate::progress::Progress;
use crate::{ExitCode, Failure};
use dem2d_engine::{EngineError, World};
use dem2d_output::RunOutput;
use std::path::PathBuf;

/// Steps between progress updates.
const PROGRESS_EVERY: u64 = 256;

/// Runs the scenario.
pub fn run(a: &RunArgs) -> Result<(), Failure> {
    let scenario = super::load(&a.scenario, &a.set)?;
    let mut world =
        dem2d_scenario::build_world(&scenario).map_err(|e| Failure::new(ExitCode::Input, e))?;
    let dir: PathBuf = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(&scenario.output.dir));
    let resolved = dem2d_scenario::resolved_toml(&scenario);
    let out_err = |e: dem2d_output::OutputError| Failure::new(ExitCode::Runtime, e);
    let mut out = RunOutput::create(&dir, &world, &resolved).map_err(out_err)?;
    let steps = scenario.steps();
    let dt = scenario.params.dt;
    let interval = scenario.output.interval;
    if !a.quiet {
        eprintln!(
            "dem2d run {}: {} discs, {} walls, Δt = {:.4e} s, {steps} steps to t = {} s, output to {}",
            a.scenario.display(),
            world.particles().len(),
            world.walls().len(),
            dt,
            scenario.end_time,
            dir.display()
        );
    }
    let mut progress = Progress::new(steps, scenario.end_time, a.quiet);
    // Records at the first step at or after each k × interval (k = 0, 1, …), within Δt/2.
    let mut k_next: u64 = 0;
    let mut last_record = f64::NEG_INFINITY;
    let result = (|| -> Result<(), Failure> {
        for n in 0..steps {
            let t = world.time();
            if t + 0.5 * dt >= k_next as f64 * interval {
                record(&mut world, &mut out, &scenario.output)?;
                last_record = t;
                while k_next as f64 * interval <= t + 0.5 * dt {
                    k_next += 1;
                }
            } else {
                world.step().map_err(engine_failure)?;
            }
            if n % PROGRESS_EVERY == 0 {
                progress.update(n, world.time(), world.particles().len());
            }
        }
        // The state at t_end, unless just recorded (one more step, whose start is t_end).
        if last_record + 0.5 * dt < scenario.end_time {
            record(&mut world, &mut out, &scenario.output)?;
        }
        Ok(())
    })();
    match result {
        Ok(()) => {
            progress.finish(steps, scenario.end_time, world.particles().len());
            finish(out, &dir, &scenario.output).map_err(out_err)?;
            if !a.quiet {
                eprintln!("outputs in {}", dir.display());
            }
            Ok(())
        }
        Err(f) => {
            progress.abandon();
            // Keep what was written valid (csv flushed, pvd closed, plots of the part run).
            let _ = finish(out, &dir, &scenario.output);
            Err(f)
        }
    }
}

/// One step that also returns the summary at its start, recorded as a row and a snapshot.
fn record(
    world: &mut World,
    out: &mut RunOutput,
    o: &dem2d_scenario::OutputSettings,
) -> Result<(), Failure> {
    let summary = world.step_with_summary().map_err(engine_failure)?;
    let res = if o.vtu {
        out.record(world, &summary)
    } else {
        out.record_row(world, &summary)
    };
    res.map_err(|e| Failure::new(ExitCode::Runtime, e))
}

fn finish(
    out: RunOutput,
    dir: &std::path::Path,
    o: &dem2d_scenario::OutputSettings,
) -> Result<(), dem2d_output::OutputError> {
    if o.plots {
        out.finish()?;
    } else {
        drop(out);
    }
    if !o.csv {
        let _ = std::fs::remove_file(dir.join(dem2d_output::names::TIMESERIES));
    }
    Ok(())
}

fn engine_failure(e: EngineError) -> Failure {
    let code = match e {
        EngineError::BlowUp(_) => ExitCode::PhysicsStop,
        _ => ExitCode::Input,
    };
    Failure::new(code, e)
}
