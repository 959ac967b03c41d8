//! [`Stepper`]: how a [`crate::Run`] advances its world and where the whole world is seen.
//!
//! A serial run steps a [`World`] in this process, which is also where the outputs are
//! written. A distributed run (`dem2d-mpi`) steps one rank's part of the world on every rank,
//! all ranks running the same [`crate::Run`] loop with the same schedule; only the rank that
//! [`writes`](Stepper::writes) has the output files, and it sees the whole world (gathered in
//! the serial order) when a record, a `[fields]` sample or a checkpoint is due. Every method
//! the loop calls on all ranks is a collective call there: the loop calls them at the same
//! steps on every rank because its schedule follows the step count alone.

use crate::run::engine_failure;
use crate::Failure;
use dem2d_engine::{StepSummary, World};

/// How a run's world advances (see the module documentation).
pub trait Stepper {
    /// Steps taken so far (the same on every rank).
    fn step_count(&self) -> u64;
    /// Simulated time t = steps × Δt (s).
    fn time(&self) -> f64;
    /// The time step Δt (s).
    fn dt(&self) -> f64;
    /// Number of discs in the whole world.
    fn particles(&self) -> usize;
    /// Whether this process writes the outputs (and runs the energy watch).
    fn writes(&self) -> bool;
    /// Advances one step (collective). A failure on any rank is returned on every rank.
    fn step(&mut self) -> Result<(), Failure>;
    /// Advances one step and returns, where the outputs are written, the summary of the state
    /// at its start with the serial run's bits (`None` on the other ranks; collective).
    fn step_with_summary(&mut self) -> Result<Option<StepSummary>, Failure>;
    /// The whole world as it is now, where the outputs are written (`None` on the other
    /// ranks; collective).
    fn whole(&mut self) -> Result<Option<&World>, Failure>;
    /// At a step boundary: whether any rank was asked to stop (`stop`), or a failure of one
    /// rank alone (`local`: an output that could not be written, the energy watch), which is
    /// then returned on every rank (collective).
    fn agree(&mut self, stop: bool, local: Option<Failure>) -> Result<bool, Failure>;
    /// The writing process's `x` on every rank (collective).
    fn broadcast(&mut self, x: f64) -> f64;
}

/// The serial run: the whole world in this process.
impl Stepper for World {
    fn step_count(&self) -> u64 {
        World::step_count(self)
    }

    fn time(&self) -> f64 {
        World::time(self)
    }

    fn dt(&self) -> f64 {
        self.params().dt
    }

    fn particles(&self) -> usize {
        World::particles(self).len()
    }

    fn writes(&self) -> bool {
        true
    }

    fn step(&mut self) -> Result<(), Failure> {
        World::step(self).map_err(engine_failure)
    }

    fn step_with_summary(&mut self) -> Result<Option<StepSummary>, Failure> {
        World::step_with_summary(self)
            .map(Some)
            .map_err(engine_failure)
    }

    fn whole(&mut self) -> Result<Option<&World>, Failure> {
        Ok(Some(self))
    }

    fn agree(&mut self, stop: bool, local: Option<Failure>) -> Result<bool, Failure> {
        local.map_or(Ok(stop), Err)
    }

    fn broadcast(&mut self, x: f64) -> f64 {
        x
    }
}
