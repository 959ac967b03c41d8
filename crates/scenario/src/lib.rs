//! # dem2d-scenario
//!
//! Scenario files of dem2d: TOML, read in two levels as the design asks —
//!
//! 1. [`schema::ScenarioFile`], the raw file (serde, unknown keys refused), after the
//!    `--set key=value` overrides are applied to the TOML value tree ([`load`]);
//! 2. [`Scenario`], validated, with every default filled in and the initial discs generated
//!    ([`validate`]), turned into an engine [`dem2d_engine::World`] by [`build_world`].
//!
//! Every refusal is a [`ScenarioError`] naming the file, the line and column, the key path
//! (`walls[2].p`), what was wrong and what is allowed. No input makes this crate panic.
//! The keys, their units (SI) and defaults are listed in `docs/scenario.md`.
//!
//! ```
//! let text = r#"
//! [time]
//! end = 0.01
//! [[materials]]
//! name = "glass"
//! density = 2500.0
//! k_n = 1e5
//! [[boxes]]
//! min = [0.0, 0.0]
//! max = [0.1, 0.1]
//! material = "glass"
//! [[discs]]
//! position = [0.05, 0.05]
//! radius = 0.005
//! material = "glass"
//! "#;
//! let s = dem2d_scenario::parse_str(text, "doc.toml", &["time.end=0.02".into()]).unwrap();
//! assert_eq!(s.end_time, 0.02);
//! let mut world = dem2d_scenario::build_world(&s).unwrap();
//! world.step().unwrap();
//! assert_eq!(world.walls().len(), 4);
//! ```

#![warn(missing_docs)]

mod build;
pub mod error;
pub mod load;
mod models;
pub mod paths;
mod periodic;
pub mod progress;
pub mod schema;
pub mod validate;

pub use build::{build_world, resolved_toml};
pub use error::{Origin, ScenarioError};
pub use progress::SetupProgress;
pub use schema::{MpiBalanceFile, MpiGridFile, ScenarioFile};
pub use validate::{
    read_final_state, FieldsSettings, FinalState, OutputSettings, Scenario, OVERLAP_TOLERANCE,
};

use std::path::Path;

/// Reads and validates the scenario file at `path`, applying the `--set key=value`
/// `overrides` in order.
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    load_with_progress(path, overrides, SetupProgress::default())
}

/// [`load`], reporting long set-up work (random fills, overlap checks of many discs) to
/// `progress` as it goes.
pub fn load_with_progress(
    path: &Path,
    overrides: &[String],
    progress: SetupProgress,
) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        file: file.clone(),
        origin: Origin::Unknown,
        key: String::new(),
        problem: format!("cannot read the file: {e}"),
        allowed: "a readable UTF-8 TOML file".into(),
    })?;
    let (raw, mut ctx) = load::read_file(&text, &file, overrides)?;
    ctx.progress = progress;
    validate::validate(&raw, ctx)
}

/// Validates scenario `text`; `file` names it in messages and gives the default output
/// folder `out/<file stem>`.
pub fn parse_str(text: &str, file: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let (raw, ctx) = load::read_file(text, file, overrides)?;
    validate::validate(&raw, ctx)
}
