//! # dem2d-engine
//!
//! The physics of dem2d: the soft-disc Discrete Element Method of Choi & Sah ("Calculation of
//! granular flow with DEM"), restated in the repository's `docs/model.md`, for discs of any radii in a
//! plane. Equation numbers (P*n*) refer to the paper.
//!
//! The engine knows no files: it is set up through [`World`]'s methods and read through its
//! accessors and [`StepSummary`]. All quantities are SI (m, kg, s, N, rad).
//!
//! A step is a list of stages (see [`world`]): walls move, the broad phase ([`broad_phase`],
//! the paper's linked-list cells P1) finds candidates, the Cundall–Strack law
//! ([`contact::cundall_strack`], P2–P15, P23–P25) gives contact forces with tangential history,
//! and the damped leapfrog ([`integrate`], P18–P20, P33–P34) moves the discs.
//!
//! ```
//! use dem2d_engine::*;
//! let steel = Material { name: "m".into(), density: 2500.0, k_n: 1e5, k_s: 1e5,
//!     friction: 0.45, cohesion: 0.0, damping: Damping::Ratio(0.1) };
//! let mut world = World::new(Params::default(), MaterialTable::new(vec![steel]).unwrap()).unwrap();
//! world.add_wall(Wall::fixed("floor", Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0), 0)).unwrap();
//! world.add_disc(DiscInit::at_rest(Vec2::new(0.0, 0.1), 0.005, 0)).unwrap();
//! for _ in 0..1000 { world.step().unwrap(); }
//! assert!(world.particles().position[0].y < 0.1);
//! ```

#![warn(missing_docs)]

pub mod boundary;
pub mod broad_phase;
pub mod cell_stress;
pub mod contact;
pub mod diagnose;
pub mod error;
pub mod integrate;
mod lanes;
pub mod material;
pub mod math;
pub mod params;
pub mod particles;
pub mod rng;
pub mod sources;
pub mod state;
mod stats;
pub mod summary;
mod sweep;
mod sweep_general;
mod sweep_images;
pub mod threads;
pub mod timestep;
pub mod tuner;
pub mod walls;
pub mod world;

pub use boundary::{Boundary, Image, Periodicity};
pub use broad_phase::BroadPhase;
pub use cell_stress::CellStress;
pub use contact::geometry::ArcGeometry;
pub use contact::model::{
    AdhesionModel, Interaction, MaterialModel, ModelChoice, ModelState, NormalModel, RollingModel,
    TangentialModel,
};
pub use contact::{ImagePairs, LawOptions, NormalForceMode};
pub use diagnose::EnergyWatch;
pub use error::{BlowUpKind, Diagnosis, EngineError};
pub use material::{Damping, Material, MaterialTable, PairCoeffs};
pub use math::{Aabb, Vec2};
pub use params::Params;
pub use particles::{DiscInit, DiscKind, MassModel, Particles};
pub use rng::Rng;
pub use sources::{Sink, SizeDistribution, Source, SourceState};
pub use state::{Fnv64, WorldState};
pub use summary::StepSummary;
pub use sweep::Kernels;
pub use threads::Threads;
pub use timestep::critical_time_step;
pub use tuner::Lanes;
pub use walls::{Arc, ArcSide, Servo, Wall, WallMotion, WallShape, Walls};
pub use world::{ContactView, Partner, World};
