//! # dem2d-output
//!
//! The files of a dem2d run, in one directory (names in [`names`]):
//! - `run.toml`: the fully resolved scenario, under a comment naming the dem2d version;
//! - `timeseries.csv`: one row per recorded step (columns in [`csv`]);
//! - `particles_NNNNNN.vtu`: particle snapshots, VTK XML unstructured grids with binary
//!   appended data (raw, UInt64 headers; fields in [`vtu`]), and `particles.pvd`, their
//!   collection, so that ParaView opens the run as one time series;
//! - `contacts_NNNNNN.vtp`: with each particle snapshot, its touching contacts as VTK XML
//!   poly-data lines (disc ids, wall index, force, normal force, overlap; see [`contacts`]),
//!   and `contacts.pvd`, their collection;
//! - `walls.vtp`: the walls as VTK XML poly-data lines (and, when a wall moves,
//!   `walls_NNNNNN.vtp` with `walls.pvd`);
//! - `energy.png`, `particles.png`: plots of the time series ([`plots`]);
//! - disc tables as CSV ([`discs_csv`]), written by `dem2d export` and read by imports.
//!
//! Every file but the CSV is written to a temporary name and renamed, and the pvd is rewritten
//! after each snapshot, so a run that stops at any point leaves valid files. The CSV is
//! created atomically with its header and then appended to, a row at a time (flushed): a kill
//! can leave a partial last line, which the reader drops ([`csv`]). [`RunOutput::resume`]
//! reopens a run's directory to continue it from a checkpoint. All quantities are SI (m, s,
//! kg, N, J, rad).
//!
//! The readers ([`read_snapshot`], [`read_contacts`], [`read_snapshot_with_contacts`],
//! [`read_pvd`], [`read_walls`], [`read_timeseries`]) read these files back, for tests,
//! `dem2d render` and `dem2d fields`.

#![warn(missing_docs)]

pub mod atomic;
pub mod contacts;
pub mod csv;
pub mod discs_csv;
pub mod error;
pub mod glyphs;
pub mod plots;
pub mod pngio;
pub mod pvd;
pub mod read;
pub mod run;
pub mod vtp;
pub mod vtu;

mod num;
mod vtk;
mod xml;

pub use contacts::{contact_records, ContactRecord};
pub use csv::read_timeseries;
pub use dem2d_engine::Vec2;
pub use discs_csv::{read_discs_csv, write_discs_csv, CsvError, DiscRow};
pub use error::OutputError;
pub use plots::write_plots;
pub use pvd::read_pvd;
pub use read::{
    contacts_path_for, read_contacts, read_contacts_at, read_snapshot, read_snapshot_with_contacts,
    read_walls, read_walls_at, Snapshot,
};
pub use run::{names, RunOutput};
pub use vtp::WallSegment;
