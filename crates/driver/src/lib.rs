//! # dem2d-driver
//!
//! What a run does between time steps, for every front end of dem2d (the `dem2d` command and
//! the Python module): a [`Run`] owns the scenario, the [`dem2d_engine::World`] and the open
//! outputs, and steps the world while it
//!
//! - records a time-series row and a snapshot every `output.interval` of simulated time,
//!   checked by an [`dem2d_engine::EnergyWatch`];
//! - writes a checkpoint every `output.checkpoint_interval` (and at the end);
//! - samples `[fields]` into coarse-grained fields;
//! - stops cleanly when asked (a signal, Ctrl-C in Python) and reports progress.
//!
//! Every refusal is a [`Failure`] carrying the [`ExitCode`] that `dem2d` exits with. The
//! crate prints only progress and the notes a run prints on stderr (nothing with `quiet`).

#![warn(missing_docs)]

pub mod check;
mod failure;
pub mod fields;
mod guard;
pub mod interrupt;
pub mod progress;
pub mod run;
mod schedule;
pub mod setup;
pub mod stepper;

pub use failure::{ExitCode, Failure};
pub use guard::run_folder_contents;
pub use progress::Progress;
pub use run::{Run, RunOptions, Stop, CHECKPOINTS, ENERGY_TOLERANCE};
pub use stepper::Stepper;

/// Loads and validates a scenario file with `--set` overrides; any refusal is an input
/// error (exit 2).
pub fn load(path: &std::path::Path, set: &[String]) -> Result<dem2d_scenario::Scenario, Failure> {
    load_reporting(path, set, false)
}

/// [`load`], showing the progress of long set-up work on stderr unless `quiet`
/// ([`setup::reporter`]).
pub fn load_reporting(
    path: &std::path::Path,
    set: &[String],
    quiet: bool,
) -> Result<dem2d_scenario::Scenario, Failure> {
    dem2d_scenario::load_with_progress(path, set, setup::reporter(quiet))
        .map_err(|e| Failure::new(ExitCode::Input, e))
}
