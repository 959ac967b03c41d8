//! The subcommands, one per file.

pub mod bench;
pub mod check;
pub mod export;
pub mod fields;
pub mod render;
pub mod repose;
pub mod run;

pub use dem2d_driver::load;
