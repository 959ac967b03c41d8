//! The subcommands, one per file.

pub mod bench;
#[cfg(feature = "mpi")]
pub mod bench_mpi;
pub mod check;
pub mod discharge;
pub mod export;
pub mod fields;
pub mod render;
pub mod repose;
pub mod run;
pub mod shear;

pub use dem2d_driver::load;
