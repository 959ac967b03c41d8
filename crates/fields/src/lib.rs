//! # dem2d-fields
//!
//! Continuum fields from the discs of dem2d by coarse-graining, after Goldhirsch (2010) and
//! Weinhart et al. (2012), in 2D: number and mass density, area fraction, momentum and
//! velocity, kinetic and contact stress, granular temperature and coordination number on a
//! regular grid; averages over time windows and along an axis (profiles); VTK ImageData
//! (`.vti`, `.pvd`) and CSV output. The formulas and the sign convention (σ tension-positive,
//! compression negative) are in [`coarse`] and `docs/fields.md`.
//!
//! All quantities are SI and 2D: densities per unit area (kg/m²), stresses as force per
//! length (N/m).
//!
//! ```
//! use dem2d_fields::*;
//! let positions = [Vec2::new(0.0, 0.0), Vec2::new(0.01, 0.0)];
//! let velocities = [Vec2::new(1.0, 0.0); 2];
//! let (masses, radii) = ([1e-3; 2], [0.005; 2]);
//! let input = CgInput { time: 0.0, positions: &positions, velocities: &velocities,
//!     masses: &masses, radii: &radii, contacts: &[] };
//! let grid = Grid::covering(Vec2::new(-0.05, -0.05), Vec2::new(0.06, 0.05), 0.001);
//! let f = Coarse::from_input(&input, &CgConfig::new(grid, Kernel::Lucy, 0.005)).unwrap();
//! let mass = f.integral(&f.density); // kg
//! assert!((mass / 2e-3 - 1.0).abs() < 1e-6);
//! assert!((f.velocity[grid.index(50, 50)].x - 1.0).abs() < 1e-12); // node (0, 0) m
//! ```

#![warn(missing_docs)]

pub mod coarse;
pub mod fields;
pub mod grid;
pub mod input;
pub mod kernel;
pub mod periodic;
pub mod run;
pub mod vti;

pub use coarse::{CgConfig, Coarse, Fluctuation, Normalisation, Which};
pub use dem2d_engine::Vec2;
pub use fields::{Across, Axis, Fields, Profile, TimeAverage};
pub use grid::Grid;
pub use input::{contacts_of_world, CgContact, CgInput, CgPartner, Snapshot};
pub use kernel::{Kernel, PreparedKernel};
pub use periodic::PeriodicCell;
pub use run::{run_on_snapshots, run_on_snapshots_with, FieldsRecorder, RunConfig, RunSummary};
pub use vti::{profile_csv, vti_bytes, write_profile_csv, write_vti, Encoding, PvdSeries};

/// Errors of coarse-graining and its writers.
#[derive(Debug, thiserror::Error)]
pub enum CgError {
    /// The configuration is out of range; the message names the value.
    #[error("invalid coarse-graining configuration: {0}")]
    Config(String),
    /// The disc or contact data are inconsistent.
    #[error("invalid coarse-graining input: {0}")]
    Input(String),
    /// A snapshot could not be read.
    #[error("cannot read snapshot: {0}")]
    Snapshot(Box<dyn std::error::Error + Send + Sync>),
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}
