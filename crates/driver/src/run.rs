//! [`Run`]: a world stepping to the end of its scenario while it records a time-series row
//! and a snapshot every `output.interval` of simulated time, a checkpoint every
//! `output.checkpoint_interval` (and at the end), and `[fields]` samples.
//!
//! A run stops cleanly — outputs flushed and closed — at the end ([`Stop::Done`]), when asked
//! ([`Stop::Interrupted`]), on a blow-up (a [`Failure`] with [`ExitCode::PhysicsStop`], the
//! last good checkpoint kept) and when an output cannot be written ([`ExitCode::Runtime`],
//! naming the file). A run may also have no output folder (the Python module's
//! `Simulation(out=None)`): it then steps and watches the energy exactly as with one, so that
//! both end in the same state.
//!
//! `Run` is generic over its [`Stepper`]: the whole [`World`] in this process (the default),
//! or one rank's part of a distributed world (`dem2d-mpi`), every rank running the same loop
//! and the writing rank seeing the whole world when an output is due.

use crate::fields::RunFields;
use crate::progress::Progress;
use crate::schedule::first_due;
use crate::stepper::Stepper;
use crate::{ExitCode, Failure};
use anyhow::anyhow;
use dem2d_checkpoint::CheckpointError;
use dem2d_engine::{EnergyWatch, EngineError, StepSummary, World};
use dem2d_output::{names, OutputError, RunOutput};
use dem2d_scenario::Scenario;
use std::path::{Path, PathBuf};

/// Steps between progress updates.
const PROGRESS_EVERY: u64 = 256;

/// Tolerance of the [`EnergyWatch`] fed with every summary the run takes.
pub const ENERGY_TOLERANCE: f64 = 0.05;

/// The folder of a run directory holding its checkpoints.
pub const CHECKPOINTS: &str = "checkpoints";

/// How a run is opened.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Print nothing but warnings (no start line, no notes).
    pub quiet: bool,
    /// Let a new run overwrite a folder that holds a run (`--force`).
    pub force: bool,
}

/// How the stepping ended, when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The target step (or the end of the scenario) was reached.
    Done,
    /// The caller's stop request was seen after a step.
    Interrupted,
}

/// The open files of a run with an output folder.
struct Files {
    out: RunOutput,
    dir: PathBuf,
    fields: RunFields,
}

/// A run ready to step: the scenario, the world (through its [`Stepper`]), its open outputs
/// and their schedule.
pub struct Run<S: Stepper = World> {
    scenario: Scenario,
    stepper: S,
    /// The open files, where this process writes them.
    files: Option<Files>,
    /// The output folder (known on every rank of a distributed run; written by one).
    dir: Option<PathBuf>,
    /// The newest checkpoint written, or the one resumed from.
    checkpoint: Option<PathBuf>,
    /// The next record is due at `k_next × output.interval`.
    k_next: u64,
    /// The checkpoint interval (s) and the next k due.
    ckpt_next: Option<(f64, u64)>,
    /// The `[fields]` sampling interval (s) and the next k due (as [`RunFields`] samples).
    fields_next: Option<(f64, u64)>,
    /// Time of the last record (s).
    last_record: f64,
    watch: EnergyWatch,
}

impl Run {
    /// A fresh run of `scenario`, writing into `dir` (none: no files at all). A folder that
    /// holds a run is refused (exit 2, naming it and what it holds) unless `opts.force`.
    pub fn create(
        scenario: Scenario,
        dir: Option<&Path>,
        opts: &RunOptions,
    ) -> Result<Self, Failure> {
        Self::create_with(scenario, dir, opts, |w, _| Ok(w))
    }

    /// `--resume DIR`: the scenario of DIR/run.toml (with `--set time.end=…` only), the world
    /// of the newest readable checkpoint in DIR/checkpoints, the outputs cut back to it. A
    /// `time.end` before that checkpoint is refused with the checkpoint's time.
    pub fn resume(dir: &Path, set: &[String], opts: &RunOptions) -> Result<Self, Failure> {
        Self::resume_with(dir, set, opts, true, |w, _| Ok(w))
    }

    /// A run of `scenario` continuing from `world` (restored from a checkpoint file), without
    /// an output folder. Refuses a world whose Δt is not the scenario's.
    pub fn from_world(scenario: Scenario, world: World, origin: &Path) -> Result<Self, Failure> {
        check_dt(&scenario, &world, Path::new(scenario.file()), origin)?;
        Ok(Self::assemble(
            scenario,
            world,
            None,
            None,
            Some(origin.to_path_buf()),
            false,
            EnergyWatch::new(ENERGY_TOLERANCE),
        ))
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.stepper
    }

    /// The world, to change it between steps (velocities, discs, external forces). The energy
    /// watch starts afresh, since such a change may add energy.
    pub fn world_mut(&mut self) -> &mut World {
        self.watch = EnergyWatch::new(ENERGY_TOLERANCE);
        &mut self.stepper
    }

    /// Writes a checkpoint into DIR/checkpoints (created if needed), keeping the newest
    /// `output.checkpoint_keep`; returns its path. Fails (exit 3) if it cannot be written, and
    /// (exit 2) for a run without an output folder.
    pub fn write_checkpoint(&mut self) -> Result<PathBuf, Failure> {
        self.checkpoint_now()?
            .ok_or_else(|| Failure::input("no checkpoint was written"))
    }
}

impl<S: Stepper> Run<S> {
    /// [`Run::create`] over any stepper: the world built from `scenario` is handed to `split`
    /// with the scenario (one rank's part of it, on a distributed run; a refusal there stops the run before any
    /// file is written), then the output files are opened where the whole world is seen (one
    /// process; a refusal there is returned on every rank).
    pub fn create_with(
        scenario: Scenario,
        dir: Option<&Path>,
        opts: &RunOptions,
        split: impl FnOnce(World, &Scenario) -> Result<S, Failure>,
    ) -> Result<Self, Failure> {
        let world =
            dem2d_scenario::build_world(&scenario).map_err(|e| Failure::new(ExitCode::Input, e))?;
        let mut stepper = split(world, &scenario)?;
        let opened = match dir {
            Some(dir) => (stepper.whole()?).map(|w| create_files(&scenario, w, dir, opts)),
            None => None,
        };
        let (files, refused) = match opened {
            Some(Ok(f)) => (Some(f), None),
            Some(Err(e)) => (None, Some(e)),
            None => (None, None),
        };
        stepper.agree(false, refused)?;
        let fields = scenario.fields.is_some() && dir.is_some();
        let dir = dir.map(Path::to_path_buf);
        let watch = EnergyWatch::new(ENERGY_TOLERANCE);
        Ok(Self::assemble(
            scenario, stepper, files, dir, None, fields, watch,
        ))
    }

    /// [`Run::resume`] over any stepper: every process reads the scenario and the checkpoint;
    /// the outputs are cut back where `writes` (the process that will see the whole world:
    /// known here, before the split); the world is then handed to `split`.
    pub fn resume_with(
        dir: &Path,
        set: &[String],
        opts: &RunOptions,
        writes: bool,
        split: impl FnOnce(World, &Scenario) -> Result<S, Failure>,
    ) -> Result<Self, Failure> {
        let run_toml = dir.join(names::RUN_TOML);
        if let Some(bad) = set
            .iter()
            .find(|s| s.split_once('=').map(|(k, _)| k.trim()) != Some("time.end"))
        {
            return Err(Failure::input(format!(
                "--set {bad}: with --resume only `--set time.end=…` may be given (the run \
                 continues with the scenario of {} and the state of its checkpoint)",
                run_toml.display()
            )));
        }
        if !run_toml.is_file() {
            return Err(Failure::input(format!(
                "{}: not a dem2d run folder (no {})",
                dir.display(),
                names::RUN_TOML
            )));
        }
        let scenario = crate::load(&run_toml, set)?;
        let ck_dir = dir.join(CHECKPOINTS);
        let found = if ck_dir.is_dir() {
            dem2d_checkpoint::list_checkpoints(&ck_dir).map_err(Failure::input)?
        } else {
            Vec::new()
        };
        if found.is_empty() {
            return Err(Failure::input(format!(
                "{}: no checkpoint to resume from (the run had no output.checkpoint_interval \
                 and was not interrupted); run it again from the start with: dem2d run {} \
                 --out {} --force",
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
                    if writes {
                        eprintln!("dem2d: warning: {e}; trying an older checkpoint");
                    }
                    last_error = Some(e);
                }
            }
        }
        let Some((world, path)) = restored else {
            let e = last_error.map_or_else(|| "no checkpoint".to_string(), |e| e.to_string());
            return Err(Failure::input(format!(
                "no checkpoint of this run could be read; the oldest: {e}"
            )));
        };
        check_dt(&scenario, &world, &run_toml, &path)?;
        let s = world.step_count();
        // The checkpoint at the end of a run follows the record step at t_end: one step past.
        if s > scenario.steps() + 1 {
            return Err(Failure::input(format!(
                "--set time.end={}: the newest checkpoint {} is at t = {} s (step {s}), later \
                 than the new end; give time.end ≥ {} s (outputs and run.toml left unchanged)",
                scenario.end_time,
                path.display(),
                world.time(),
                world.time()
            )));
        }
        let opened = if writes {
            Some(reopen_files(dir, set, &scenario, &world, opts))
        } else {
            None
        };
        if writes && !opts.quiet {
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
        let (files, refused) = match opened {
            Some(Ok(f)) => (Some(f), None),
            Some(Err(e)) => (None, Some(e)),
            None => (None, None),
        };
        let watch = watch_of(files.as_ref(), &world);
        let mut stepper = split(world, &scenario)?;
        stepper.agree(false, refused)?;
        let dir = Some(dir.to_path_buf());
        Ok(Self::assemble(
            scenario,
            stepper,
            files,
            dir,
            Some(path),
            false,
            watch,
        ))
    }

    /// `fields`: whether `[fields]` is sampled (a fresh run with an output folder); `watch`
    /// the energy watch, fed with the rows of a resumed run.
    fn assemble(
        scenario: Scenario,
        mut stepper: S,
        files: Option<Files>,
        dir: Option<PathBuf>,
        checkpoint: Option<PathBuf>,
        fields: bool,
        watch: EnergyWatch,
    ) -> Self {
        let start = stepper.step_count();
        let dt = stepper.dt();
        let o = &scenario.output;
        // Records at the first step at or after each k × interval (k = 0, 1, …), within Δt/2;
        // checkpoints likewise at k × checkpoint_interval (k = 1, 2, …), right after that step.
        let k_next = first_due(start, dt, o.interval, 0);
        let ckpt_next = o
            .checkpoint_interval
            .filter(|_| dir.is_some())
            .map(|c| (c, first_due(start, dt, c, 1)));
        let fields_next = (scenario.fields.as_ref())
            .filter(|_| fields)
            .map(|f| (f.interval, 0));
        // Every rank follows the writer's record of the run so far (the outputs resumed).
        let last_record = stepper.broadcast(
            files
                .as_ref()
                .and_then(|f| f.out.last_time())
                .unwrap_or(f64::NEG_INFINITY),
        );
        Self {
            scenario,
            stepper,
            files,
            dir,
            checkpoint,
            k_next,
            ckpt_next,
            fields_next,
            last_record,
            watch,
        }
    }

    /// The scenario (for a resumed run: that of run.toml with the `--set` given).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// How the world advances (the world itself, on a serial run).
    pub fn stepper(&self) -> &S {
        &self.stepper
    }

    /// The whole world as it is now where the outputs are written, `None` on the other ranks
    /// of a distributed run (a collective call there: every rank must make it).
    pub fn whole(&mut self) -> Result<Option<&World>, Failure> {
        self.stepper.whole()
    }

    /// The output folder, if the run writes one (on every rank of a distributed run).
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The newest checkpoint written or resumed from.
    pub fn checkpoint(&self) -> Option<&Path> {
        self.checkpoint.as_deref()
    }

    /// The step count at the scenario's `time.end`.
    pub fn end_step(&self) -> u64 {
        self.scenario.steps()
    }

    /// Steps until the world has taken `target` steps, recording, checkpointing and sampling
    /// fields as due. `stop` is asked after every step (a `true` on any rank ends the stepping
    /// on every rank with [`Stop::Interrupted`]); `progress` is updated every 256 steps.
    pub fn advance(
        &mut self,
        target: u64,
        stop: &mut dyn FnMut() -> bool,
        progress: &mut Progress,
    ) -> Result<Stop, Failure> {
        let dt = self.stepper.dt();
        let half = 0.5 * dt;
        let interval = self.scenario.output.interval;
        while self.stepper.step_count() < target {
            let n = self.stepper.step_count();
            let t = self.stepper.time();
            // A failure of this process alone (outputs, energy watch), told to every rank at
            // the end of the step; what is due after it is skipped here, but every collective
            // call is still made.
            let mut local = None;
            if t + half >= self.k_next as f64 * interval {
                local = self.record()?;
                self.last_record = t;
                while self.k_next as f64 * interval <= t + half {
                    self.k_next += 1;
                }
            } else {
                self.stepper.step()?;
            }
            if let Some((every, k)) = self.fields_next {
                // As RunFields::after_step decides, so that the whole world is gathered only
                // when a sample is due.
                let t1 = self.stepper.time();
                if t1 + half >= k as f64 * every {
                    let w = self.stepper.whole()?;
                    if let (None, Some(f), Some(w)) = (&local, &mut self.files, w) {
                        local = f.fields.after_step(w).err();
                    }
                    let mut k = k;
                    while k as f64 * every <= t1 + half {
                        k += 1;
                    }
                    self.fields_next = Some((every, k));
                }
            }
            if let Some((c, k)) = self.ckpt_next {
                if t + half >= k as f64 * c {
                    if let Err(e) = self.save(local.is_none())? {
                        local = Some(e);
                    }
                    let mut k = k;
                    while k as f64 * c <= t + half {
                        k += 1;
                    }
                    self.ckpt_next = Some((c, k));
                }
            }
            if n.is_multiple_of(PROGRESS_EVERY) {
                progress.update(n, self.stepper.time(), self.stepper.particles());
            }
            if self.stepper.agree(stop(), local)? {
                return Ok(Stop::Interrupted);
            }
        }
        Ok(Stop::Done)
    }

    /// Steps to the scenario's end as `dem2d run` does: [`Run::advance`] to `time.end`, then
    /// the state at `time.end` recorded (one more step, whose start is `time.end`) unless it
    /// just was, and a checkpoint of the end when the run keeps checkpoints (so that it can be
    /// extended with `--resume --set time.end=…`).
    pub fn complete(
        &mut self,
        stop: &mut dyn FnMut() -> bool,
        progress: &mut Progress,
    ) -> Result<Stop, Failure> {
        let steps = self.end_step();
        if self.advance(steps, stop, progress)? == Stop::Interrupted {
            return Ok(Stop::Interrupted);
        }
        let half = 0.5 * self.stepper.dt();
        let mut local = None;
        if self.last_record + half < self.scenario.end_time && self.stepper.step_count() <= steps {
            let t = self.stepper.time();
            local = self.record()?;
            self.last_record = t;
        }
        if self.ckpt_next.is_some() {
            if let Err(e) = self.save(local.is_none())? {
                local = Some(e);
            }
        }
        self.stepper.agree(false, local)?;
        Ok(Stop::Done)
    }

    /// One step that also returns the summary at its start, recorded as a row (and a
    /// snapshot) when the run has files, and checked by the energy watch (not while external
    /// forces are set: they may supply energy). The outer error is every rank's; the inner
    /// one this process's alone.
    fn record(&mut self) -> Result<Option<Failure>, Failure> {
        let summary = self.stepper.step_with_summary()?;
        let (Some(summary), Some(world)) = (summary, self.stepper.whole()?) else {
            return Ok(None);
        };
        if let Some(f) = &mut self.files {
            let res = if self.scenario.output.vtu {
                f.out.record(world, &summary)
            } else {
                f.out.record_row(world, &summary)
            };
            if let Err(e) = res {
                return Ok(Some(output_failure(e)));
            }
        }
        if world.has_external_forces() {
            self.watch = EnergyWatch::new(ENERGY_TOLERANCE);
            return Ok(None);
        }
        Ok(self
            .watch
            .check(world, &summary)
            .err()
            .map(|d| engine_failure(EngineError::BlowUp(d))))
    }

    /// Writes a checkpoint into DIR/checkpoints (created if needed) where the outputs are
    /// written, keeping the newest `output.checkpoint_keep`; returns its path there (`None` on
    /// the other ranks; a collective call). Fails on every rank (exit 3) if it cannot be
    /// written, and (exit 2) for a run without an output folder.
    pub fn checkpoint_now(&mut self) -> Result<Option<PathBuf>, Failure> {
        let (path, local) = match self.save(true)? {
            Ok(p) => (p, None),
            Err(e) => (None, Some(e)),
        };
        self.stepper.agree(false, local)?;
        Ok(path)
    }

    /// The whole world gathered (collective) and, where the outputs are written and `write`,
    /// its checkpoint written; the inner error is this process's alone.
    fn save(&mut self, write: bool) -> Result<Result<Option<PathBuf>, Failure>, Failure> {
        let Some(dir) = &self.dir else {
            return Err(Failure::input(
                "this run has no output folder to write checkpoints into",
            ));
        };
        let dir = dir.join(CHECKPOINTS);
        let keep = self.scenario.output.checkpoint_keep;
        let Some(world) = self.stepper.whole()? else {
            return Ok(Ok(None));
        };
        if !write {
            return Ok(Ok(None));
        }
        let written = std::fs::create_dir_all(&dir)
            .map_err(|source| CheckpointError::Io {
                action: "cannot create checkpoint folder",
                path: dir.clone(),
                source,
            })
            .and_then(|()| dem2d_checkpoint::write_checkpoint(&dir, world, keep))
            .map_err(|e| {
                // The message holds its cause already: no source chain repeated by `{:#}`.
                Failure::new(
                    ExitCode::Runtime,
                    anyhow!("the checkpoint could not be written; the run stopped: {e}"),
                )
            });
        if let Ok(path) = &written {
            self.checkpoint = Some(path.clone());
        }
        Ok(written.map(Some))
    }

    /// Closes the outputs: the last fields frame, the plots (if `output.plots`), the CSV
    /// removed unless `output.csv`. Both are closed even if one fails; the first failure is
    /// returned.
    pub fn close(self) -> Result<(), Failure> {
        let Some(f) = self.files else {
            return Ok(());
        };
        let fields = f.fields.finish();
        let out = finish_output(f.out, &f.dir, &self.scenario).map_err(output_failure);
        fields.and(out)
    }

    /// Adds to a failure of this run what was kept and how to go on.
    pub fn explain(&self, f: Failure) -> Failure {
        let dir = self
            .dir()
            .map_or_else(|| "memory".to_string(), |d| d.display().to_string());
        let kept = match &self.checkpoint {
            Some(p) => format!("the last good checkpoint is {}", p.display()),
            None => {
                "no checkpoint was written (set output.checkpoint_interval to keep some)".into()
            }
        };
        let more = match f.code {
            ExitCode::PhysicsStop if self.files.is_some() => format!(
                "\n  {kept}; the rows and snapshots up to the last recorded step are in {dir} \
                 (docs/blowup.md explains the message)"
            ),
            ExitCode::Runtime if self.checkpoint.is_some() && self.files.is_some() => format!(
                "\n  {kept}; once the output can be written, continue with: dem2d run --resume \
                 {dir}"
            ),
            _ => return f,
        };
        Failure::new(f.code, anyhow!("{:#}{more}", f.error))
    }
}

/// The outputs of `dir` cut back to the checkpoint of `world` (`--resume`), run.toml rewritten
/// when `set` changes the end, and the `[fields]` recorder (off for a resumed run).
fn reopen_files(
    dir: &Path,
    set: &[String],
    scenario: &Scenario,
    world: &World,
    opts: &RunOptions,
) -> Result<Files, Failure> {
    let s = world.step_count();
    // The checkpoint of step S follows the row of step S − 1 at the latest: keep up to it.
    let cut = if s == 0 {
        f64::NEG_INFINITY
    } else {
        (s - 1) as f64 * world.params().dt
    };
    let out = RunOutput::resume(dir, world, cut).map_err(output_failure)?;
    if !set.is_empty() {
        out.rewrite_run_toml(&dem2d_scenario::resolved_toml(scenario))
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
        RunFields::new(&without, dir, opts.quiet)?
    } else {
        RunFields::new(scenario, dir, opts.quiet)?
    };
    Ok(Files {
        out,
        dir: dir.to_path_buf(),
        fields,
    })
}

/// An energy watch fed with the rows kept in DIR/timeseries.csv of `files` (none for a fresh
/// run), so that a resumed run judges the energy against the same history as one that never
/// stopped. `world`: the whole world resumed.
fn watch_of(files: Option<&Files>, world: &World) -> EnergyWatch {
    let mut watch = EnergyWatch::new(ENERGY_TOLERANCE);
    let Some(f) = files else { return watch };
    if world.step_count() == 0 {
        return watch;
    }
    let Ok((header, rows)) = dem2d_output::read_timeseries(&f.dir.join(names::TIMESERIES)) else {
        return watch;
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
        return watch;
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
    watch
}

/// Opens the files of a new run in `dir`.
fn create_files(
    scenario: &Scenario,
    world: &World,
    dir: &Path,
    opts: &RunOptions,
) -> Result<Files, Failure> {
    if !opts.force {
        if let Some(held) = crate::run_folder_contents(dir) {
            return Err(Failure::input(format!(
                "{} holds a run ({held}); a new run would overwrite it: give --force to \
                 overwrite it, another --out folder, or continue it with dem2d run --resume {}",
                dir.display(),
                dir.display()
            )));
        }
    }
    let resolved = dem2d_scenario::resolved_toml(scenario);
    let out = RunOutput::create(dir, world, &resolved).map_err(output_failure)?;
    // Checkpoints of an earlier run in this folder would be resumed instead of this one's.
    clear_checkpoints(&dir.join(CHECKPOINTS))?;
    // `[fields]`: coarse-grained fields into DIR/fields (a no-op without the section).
    let fields = RunFields::new(scenario, dir, opts.quiet)?;
    Ok(Files {
        out,
        dir: dir.to_path_buf(),
        fields,
    })
}

fn check_dt(scenario: &Scenario, world: &World, toml: &Path, ck: &Path) -> Result<(), Failure> {
    if world.params().dt.to_bits() != scenario.params.dt.to_bits() {
        return Err(Failure::input(format!(
            "{}: Δt = {:e} s, but the checkpoint {} has Δt = {:e} s: the scenario is not this \
             run's",
            toml.display(),
            scenario.params.dt,
            ck.display(),
            world.params().dt
        )));
    }
    Ok(())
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

fn finish_output(out: RunOutput, dir: &Path, s: &Scenario) -> Result<(), OutputError> {
    if s.output.plots {
        out.finish()?;
    } else {
        drop(out);
    }
    if !s.output.csv {
        let _ = std::fs::remove_file(dir.join(names::TIMESERIES));
    }
    Ok(())
}

/// An output error: exit 3.
pub fn output_failure(e: OutputError) -> Failure {
    Failure::new(
        ExitCode::Runtime,
        anyhow!("output could not be written; the run stopped: {e}"),
    )
}

/// An engine error: a blow-up exits 1, anything else 2.
pub fn engine_failure(e: EngineError) -> Failure {
    let code = match e {
        EngineError::BlowUp(_) => ExitCode::PhysicsStop,
        _ => ExitCode::Input,
    };
    Failure::new(code, e)
}
