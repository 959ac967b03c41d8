//! `dem2d bench`: times one of the standard cases of `dem2d-bench`, in this process or, with
//! `--ranks K`, over K MPI ranks (`bench_mpi`).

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
    #[cfg(feature = "mpi")]
    if dem2d_mpi::stepper::under_mpirun() {
        return super::bench_mpi::on_ranks(a, case, &sweep, model);
    }
    if a.grid.is_some() && a.ranks.is_none_or(|k| k < 2) {
        return Err(Failure::new(
            ExitCode::Input,
            anyhow::anyhow!(
                "--grid shares the cells among MPI ranks: give --ranks K (K ≥ 2) with it, in a \
                 dem2d built with --features mpi"
            ),
        ));
    }
    if let Some(k) = a.ranks.filter(|&k| k > 1) {
        return launch(k);
    }
    let r = dem2d_bench::run_model(case, a.particles, a.threads, a.steps, &sweep, model)
        .map_err(|e| Failure::new(ExitCode::PhysicsStop, anyhow::anyhow!(e)))?;
    // The report ends with the line `particle-steps/s: <number>` that scripts read.
    println!("{r}");
    Ok(())
}

/// `--ranks K` outside mpirun: runs this command again as `mpirun -np K` (oversubscribed when
/// K exceeds the cores; as root with Open MPI's `--allow-run-as-root`) and exits with its code.
#[cfg(feature = "mpi")]
fn launch(k: u32) -> Result<(), Failure> {
    let exe = std::env::current_exe()
        .map_err(|e| Failure::new(ExitCode::Runtime, anyhow::anyhow!("--ranks: {e}")))?;
    let mut cmd = std::process::Command::new("mpirun");
    cmd.arg("-np").arg(k.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    if k as usize > cores {
        cmd.arg("--oversubscribe");
    }
    if running_as_root() {
        cmd.arg("--allow-run-as-root");
    }
    cmd.arg(exe).args(std::env::args_os().skip(1));
    let status = cmd.status().map_err(|e| {
        Failure::new(
            ExitCode::Input,
            anyhow::anyhow!(
                "--ranks {k}: could not start mpirun ({e}); install Open MPI \
                 (apt-get install openmpi-bin) or run `mpirun -np {k} dem2d bench …` yourself"
            ),
        )
    })?;
    match status.code() {
        Some(0) => Ok(()),
        code => std::process::exit(code.unwrap_or(ExitCode::Runtime as i32)),
    }
}

/// Whether this process runs as root (Open MPI refuses it without a flag), from the effective
/// uid in /proc/self/status (false where that cannot be read).
#[cfg(feature = "mpi")]
fn running_as_root() -> bool {
    std::fs::read_to_string("/proc/self/status").is_ok_and(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("Uid:"))
            .and_then(|l| l.split_whitespace().nth(1).map(|e| e == "0"))
            .unwrap_or(false)
    })
}

/// `--ranks K` in a build without the feature `mpi`: refused, saying how to build one.
#[cfg(not(feature = "mpi"))]
fn launch(k: u32) -> Result<(), Failure> {
    Err(Failure::new(
        ExitCode::Input,
        anyhow::anyhow!(
            "--ranks {k}: this dem2d is built without MPI; build it with `cargo build --release \
             -p dem2d-cli --features mpi` (Open MPI and libclang: docs/mpi.md), or leave out \
             --ranks (threads: --threads N)"
        ),
    ))
}
