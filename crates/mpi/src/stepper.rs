//! [`Distributed`]: the [`Stepper`] of a [`dem2d_driver::Run`] on one rank of a distributed
//! world, so that `mpirun -np K dem2d run SCENARIO --out DIR` runs the serial driver's loop —
//! outputs, `[fields]`, energy watch, checkpoints, stop requests — on every rank and writes
//! the serial run's files, bit for bit, from rank 0 (docs/mpi.md, "Outputs").
//!
//! Every output reads the whole world, which rank 0 gathers in the serial order when one is
//! due ([`Part::gather`]). A time-series row also needs the summary of the step, whose energies
//! the sweep sums at the whole-step velocity in fixed chunks of serial indices: rather than
//! re-create those sums from per-rank pieces, rank 0 gathers the world at the start of a
//! recorded step and takes that step on the gathered world too, as the serial run takes it —
//! the summary, the wall forces, the contacts and the snapshot then *are* the serial run's.
//! The cost is one serial step of the whole world on rank 0 per record, beside the gather
//! itself (O(N) on rank 0 either way).

use crate::comm::Comm;
use crate::{Part, PartError};
use dem2d_driver::run::engine_failure;
use dem2d_driver::{ExitCode, Failure, Stepper};
use dem2d_engine::{StepSummary, World};

/// One rank's part of a distributed run, as a [`Stepper`]: rank 0 writes the outputs.
pub struct Distributed<C: Comm> {
    part: Part<C>,
    /// The whole world gathered on rank 0 (`None` on the others, and when not gathered).
    whole: Option<World>,
    /// The step `whole` stands at (kept on every rank alike, so that every rank knows
    /// whether the next [`Stepper::whole`] gathers).
    whole_at: Option<u64>,
    /// A failure on this rank alone (a gather or a step of the gathered world), told to every
    /// rank at the next [`Stepper::agree`].
    pending: Option<Failure>,
}

/// Whether a process manager (mpirun, srun) started this process: Open MPI, PMI and PMIx set
/// one of these. Without one a binary runs as a single rank and does not initialise MPI (a
/// singleton `MPI_Init` starts a daemon, which fails in some containers).
pub fn under_mpirun() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
}

/// A refusal of the decomposition or an engine error as a run's failure.
pub fn part_failure(e: PartError) -> Failure {
    match e {
        PartError::Engine(e) => engine_failure(e),
        PartError::Elsewhere => Failure::new(
            ExitCode::PhysicsStop,
            anyhow::anyhow!("another rank stopped the run"),
        ),
        PartError::Unsupported(s) => Failure::input(s),
    }
}

fn exit_code(c: u8) -> ExitCode {
    match c {
        0 => ExitCode::Ok,
        1 => ExitCode::PhysicsStop,
        2 => ExitCode::Input,
        130 => ExitCode::Interrupted,
        _ => ExitCode::Runtime,
    }
}

impl<C: Comm> Distributed<C> {
    /// Splits `world`, the whole world as every rank built it, keeping this rank's part
    /// ([`Part::new`]; refusals are input errors, the same on every rank).
    pub fn new(comm: C, world: World) -> Result<Self, Failure> {
        Self::with_grid(comm, world, crate::Grid::Auto)
    }

    /// [`Distributed::new`] with the cells shared by `grid` ([`Part::with_grid`]).
    pub fn with_grid(comm: C, world: World, grid: crate::Grid) -> Result<Self, Failure> {
        Ok(Self {
            part: Part::with_grid(comm, world, grid).map_err(part_failure)?,
            whole: None,
            whole_at: None,
            pending: None,
        })
    }

    /// [`Distributed::new`] with the scenario's choices for the decomposition (`[mpi]`).
    pub fn for_scenario(
        comm: C,
        world: World,
        scenario: &dem2d_scenario::Scenario,
    ) -> Result<Self, Failure> {
        let mut d = Self::with_grid(comm, world, scenario.mpi_grid.into())?;
        d.part.set_balance(scenario.mpi_balance.into());
        d.part.set_rebalance_every(scenario.mpi_rebalance_every);
        Ok(d)
    }

    /// This rank's part.
    pub fn part(&self) -> &Part<C> {
        &self.part
    }

    /// Tells every rank the failures of the ranks that have one (collective): every rank
    /// returns the lowest such rank's, with its exit code and message.
    fn shared_failure(&mut self, mine: Option<Failure>) -> Failure {
        let comm = self.part.comm();
        let size = comm.size();
        let bytes = mine.map_or_else(Vec::new, |f| {
            let mut b = vec![f.code as u8];
            b.extend_from_slice(format!("{:#}", f.error).as_bytes());
            b
        });
        let mut send = vec![bytes; size];
        let mut recv = vec![Vec::new(); size];
        comm.exchange(&mut send, &mut recv);
        let Some((rank, b)) = recv.iter().enumerate().find(|(_, b)| !b.is_empty()) else {
            return Failure::new(
                ExitCode::Runtime,
                anyhow::anyhow!("a rank failed without a message (internal error)"),
            );
        };
        let text = String::from_utf8_lossy(&b[1..]);
        let text = if rank == 0 {
            text.into_owned()
        } else {
            format!("{text}\n  (found on rank {rank} of {size})")
        };
        Failure::new(exit_code(b[0]), anyhow::anyhow!("{text}"))
    }

    /// The whole world gathered on rank 0 now (collective); a failure there alone is kept
    /// for the next [`Stepper::agree`].
    fn gather(&mut self) -> Option<World> {
        match self.part.gather() {
            Ok(w) => w,
            Err(e) => {
                self.pending = Some(part_failure(e));
                None
            }
        }
    }
}

impl<C: Comm> Stepper for Distributed<C> {
    fn step_count(&self) -> u64 {
        self.part.world().step_count()
    }

    fn time(&self) -> f64 {
        self.part.world().time()
    }

    fn dt(&self) -> f64 {
        self.part.world().params().dt
    }

    fn particles(&self) -> usize {
        self.part.global_count()
    }

    fn writes(&self) -> bool {
        self.part.comm().rank() == 0
    }

    fn step(&mut self) -> Result<(), Failure> {
        self.whole = None;
        self.whole_at = None;
        match self.part.step() {
            Ok(()) => Ok(()),
            Err(e) => {
                let mine = match e {
                    PartError::Elsewhere => None,
                    e => Some(part_failure(e)),
                };
                Err(self.shared_failure(mine))
            }
        }
    }

    fn step_with_summary(&mut self) -> Result<Option<StepSummary>, Failure> {
        let n = self.step_count();
        let before = if self.whole_at == Some(n) {
            self.whole.take()
        } else {
            self.gather()
        };
        self.step()?;
        self.whole_at = Some(self.step_count());
        // Rank 0 takes the same step on the gathered world: the serial step, with its summary.
        let Some(mut w) = before else {
            return Ok(None);
        };
        match w.step_with_summary() {
            Ok(s) => {
                self.whole = Some(w);
                Ok(Some(s))
            }
            Err(e) => {
                self.pending = Some(engine_failure(e));
                Ok(None)
            }
        }
    }

    fn whole(&mut self) -> Result<Option<&World>, Failure> {
        let n = self.step_count();
        if self.whole_at != Some(n) {
            self.whole = self.gather();
            self.whole_at = Some(n);
        }
        Ok(self.whole.as_ref())
    }

    fn agree(&mut self, stop: bool, local: Option<Failure>) -> Result<bool, Failure> {
        let local = local.or_else(|| self.pending.take());
        let mut m = [
            f64::from(u8::from(stop)),
            f64::from(u8::from(local.is_some())),
        ];
        self.part.comm().all_max(&mut m);
        if m[1] > 0.0 {
            return Err(self.shared_failure(local));
        }
        Ok(m[0] > 0.0)
    }

    fn broadcast(&mut self, x: f64) -> f64 {
        let mut m = [if self.writes() { x } else { f64::NEG_INFINITY }];
        self.part.comm().all_max(&mut m);
        m[0]
    }
}
