//! `dem2d bench`: times one of the standard cases of `dem2d-bench`.

use crate::args::{BenchArgs, KernelsArg, LanesArg, ModelArg};
use crate::{ExitCode, Failure};
use dem2d_engine::{Kernels, Lanes};

/// Runs the benchmark and prints its report.
pub fn bench(a: &BenchArgs) -> Result<(), Failure> {
    let case: dem2d_bench::Case = a
        .case
        .parse()
        .map_err(|e: String| Failure::new(ExitCode::Input, anyhow::anyhow!(e)))?;
    if a.particles == 0 {
        return Err(Failure::new(
            ExitCode::Input,
            anyhow::anyhow!("--particles must be ≥ 1"),
        ));
    }
    // The memory before any is allocated: refuse what the machine cannot hold.
    let est = dem2d_output::estimate::engine_size(a.particles as u64);
    let room = dem2d_output::estimate::Room {
        memory: dem2d_output::estimate::available_memory(),
        disk: None,
    };
    if let Some(short) = room.shortfall(&est) {
        if !a.force {
            return Err(Failure::new(
                ExitCode::Input,
                anyhow::anyhow!(
                    "--particles {}: the world {short} ({} B per disc): give fewer discs, or \
                     --force to go ahead anyway",
                    a.particles,
                    dem2d_output::estimate::ENGINE_BYTES_PER_DISC
                ),
            ));
        }
        eprintln!("warning: --force: the world {short}");
    }
    let kernels = match (a.portable, a.kernels) {
        (true, _) | (_, KernelsArg::Portable) => Kernels::Portable,
        (_, KernelsArg::Best) => Kernels::best(),
        (_, KernelsArg::Avx512) => Kernels::Avx512,
        (_, KernelsArg::Avx2) => Kernels::Avx2,
    };
    let sweep = dem2d_bench::Sweep {
        kernels,
        monodisperse: !a.general_sweep,
        lanes: match a.lanes {
            LanesArg::Auto => Lanes::Auto,
            LanesArg::Never => Lanes::Never,
            LanesArg::Always => Lanes::Always,
        },
    };
    let model = match a.model {
        ModelArg::Linear => dem2d_bench::Model::Linear,
        ModelArg::HertzMindlin => dem2d_bench::Model::HertzMindlin,
        ModelArg::HertzMindlinEpsd => dem2d_bench::Model::HertzMindlinEpsd,
    };
    let r = dem2d_bench::run_model(case, a.particles, a.threads, a.steps, &sweep, model)
        .map_err(|e| Failure::new(ExitCode::PhysicsStop, anyhow::anyhow!(e)))?;
    // The report ends with the line `particle-steps/s: <number>` that scripts read.
    println!("{r}");
    Ok(())
}
