//! The subcommands, one per file.

pub mod bench;
pub mod check;
pub mod export;
pub mod fields;
pub mod render;
pub mod run;

use crate::{ExitCode, Failure};

/// Loads and validates a scenario; any refusal is an input error (exit 2).
pub fn load(path: &std::path::Path, set: &[String]) -> Result<dem2d_scenario::Scenario, Failure> {
    dem2d_scenario::load(path, set).map_err(|e| Failure::new(ExitCode::Input, e))
}
