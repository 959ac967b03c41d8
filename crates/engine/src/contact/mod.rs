//! Narrow phase and contact law: geometry of a contact (P2–P4), the Cundall–Strack
//! force–displacement law (P5–P15, P23–P25), and the flat stores of contact history.

pub mod cundall_strack;
pub mod geometry;
pub mod image_pairs;
pub mod model;
pub mod store;

pub use cundall_strack::{ContactForce, LawOptions, NormalForceMode};
pub use image_pairs::ImagePairs;
pub use store::{PairList, WallContactList};
