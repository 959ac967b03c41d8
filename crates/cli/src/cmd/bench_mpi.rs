//! `dem2d bench` on the ranks of `mpirun` (the feature `mpi`): the case split by the domain
//! decomposition `dem2d run` uses ([`Distributed`]), timed on every rank; rank 0 prints the
//! report of the serial `dem2d bench` — same discs, steps and state hash — with the rate over
//! all ranks and per core over ranks × threads.

use crate::args::BenchArgs;
use crate::{ExitCode, Failure};
use dem2d_bench::{BenchReport, Case, Model, Sweep, Timed};
use dem2d_driver::Stepper;
use dem2d_mpi::comm::Comm;
use dem2d_mpi::stepper::Distributed;
use std::time::Instant;

/// Times `a`'s case on the ranks of this `mpirun` (collective: every rank calls it).
///
/// As the serial bench, the first step (the first build) is not timed; the last step, taken
/// again on the whole world gathered on rank 0 for its summary (kinetic energy, contacts), is
/// not timed either: the rate is over the `steps − 1` steps between them, and the state at the
/// end is the serial bench's after the same steps.
pub fn on_ranks(a: &BenchArgs, case: Case, sweep: &Sweep, model: Model) -> Result<(), Failure> {
    let Some(comm) = dem2d_mpi::mpi_comm::MpiComm::init() else {
        return Err(Failure::new(
            ExitCode::Runtime,
            anyhow::anyhow!("MPI could not be initialised"),
        ));
    };
    let ranks = comm.size();
    let rank0 = comm.rank() == 0;
    if let Some(k) = a.ranks.filter(|&k| k as usize != ranks) {
        // The same on every rank: said once, by rank 0, whose exit code mpirun passes on (a
        // rank exiting with another code first would end the job before rank 0 speaks).
        if !rank0 {
            return Ok(());
        }
        return Err(Failure::new(
            ExitCode::Input,
            anyhow::anyhow!(
                "--ranks {k}, but mpirun started {ranks} ranks: give mpirun -np {k}, or \
                 leave out --ranks under mpirun"
            ),
        ));
    }
    let input = |e: String| Failure::new(ExitCode::Input, anyhow::anyhow!(e));
    let grid: dem2d_mpi::Grid = match &a.grid {
        Some(g) => g
            .parse()
            .map_err(|e: String| input(format!("--grid: {e}")))?,
        None => dem2d_mpi::Grid::Auto,
    };
    let world =
        dem2d_bench::world_for(case, a.particles, a.threads, sweep, model).map_err(input)?;
    let steps = a
        .steps
        .unwrap_or_else(|| dem2d_bench::default_steps(case, a.particles))
        .max(2);
    let timed = Distributed::with_grid(comm, world, grid)
        .and_then(|d| measure(d, case, model, steps, a.threads, ranks));
    match timed {
        Ok(Some(report)) => {
            println!("{report}");
            Ok(())
        }
        Ok(None) => Ok(()),
        // Every failure is every rank's (the stepper agrees on it): rank 0 reports it.
        Err(_) if !rank0 => std::process::exit(0),
        Err(f) => Err(f),
    }
}

/// Steps the distributed world: one untimed step, `steps − 1` timed, the last with the
/// summary on rank 0. Returns rank 0's report (`None` on the other ranks).
fn measure<C: Comm>(
    mut d: Distributed<C>,
    case: Case,
    model: Model,
    steps: u64,
    threads: usize,
    ranks: usize,
) -> Result<Option<BenchReport>, Failure> {
    d.step()?;
    let cpu_start = dem2d_bench::cpu_seconds();
    let started = Instant::now();
    for _ in 1..steps {
        d.step()?;
    }
    let seconds = started.elapsed().as_secs_f64();
    let cpu = cpu_start
        .zip(dem2d_bench::cpu_seconds())
        .map(|(a, b)| b - a);
    // CPU time over every rank (NaN on any rank that cannot read its own: then none).
    let mut total = [cpu.unwrap_or(f64::NAN)];
    d.part().comm().all_sum(&mut total);
    let last = d.step_with_summary()?;
    d.agree(false, None)?;
    let (Some(last), Some(whole)) = (last, d.whole()?) else {
        return Ok(None);
    };
    let timed = Timed {
        steps: steps - 1,
        seconds,
        cpu_seconds: Some(total[0]).filter(|c| c.is_finite()),
        threads,
        ranks,
    };
    Ok(Some(BenchReport::of(whole, case, model, &timed, &last)))
}
