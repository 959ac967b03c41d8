//! `dem2d bench`: times one of the standard cases of `dem2d-bench`.

use crate::args::BenchArgs;
use crate::{ExitCode, Failure};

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
    let r = dem2d_bench::run(case, a.particles, a.threads, a.steps)
        .map_err(|e| Failure::new(ExitCode::PhysicsStop, anyhow::anyhow!(e)))?;
    println!("case                      {}", r.case);
    println!("particles                 {}", r.particles);
    println!("threads                   {}", r.threads);
    println!("steps                     {}", r.steps);
    println!("seconds                   {:.3}", r.seconds);
    println!(
        "particle-steps per second {:.4e}",
        r.particle_steps_per_second
    );
    println!(
        "contacts (disc, wall)     {} {}",
        r.contacts, r.wall_contacts
    );
    println!("kinetic energy (J)        {:.6e}", r.kinetic_energy);
    println!("runout (m)                {:.6}", r.runout);
    println!("neighbour-list builds     {}", r.builds);
    if let Some(rss) = r.peak_rss {
        println!("peak RSS (MiB)            {:.1}", rss as f64 / 1048576.0);
    }
    Ok(())
}
