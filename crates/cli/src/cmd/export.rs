//! `dem2d export`: the final state of a finished run as a CSV table of discs, the format
//! `[[imports]] csv = "FILE"` reads (columns x, y, radius, vx, vy, omega, material, and fixed when a disc is fixed or driven).

use crate::args::ExportArgs;
use crate::{ExitCode, Failure};
use dem2d_output::{write_discs_csv, DiscRow};

/// Writes the discs of the run in `a.dir` (newest checkpoint, else newest snapshot) to
/// `a.csv` and says what was read and written.
pub fn export(a: &ExportArgs) -> Result<(), Failure> {
    let f = dem2d_scenario::read_final_state(&a.dir)
        .map_err(|e| Failure::new(ExitCode::Input, anyhow::anyhow!("{e}")))?;
    let rows: Vec<DiscRow> = f
        .discs
        .iter()
        .zip(&f.fixed)
        .map(|((_, d), &fixed)| DiscRow {
            x: d.position.x,
            y: d.position.y,
            radius: d.radius,
            vx: d.velocity.x,
            vy: d.velocity.y,
            omega: d.omega,
            material: f.materials.get(d.material).cloned(),
            fixed: fixed != 0, // a driven disc is written as fixed, where it is now
            line: 0,
        })
        .collect();
    write_discs_csv(&a.csv, &rows).map_err(|e| Failure::new(ExitCode::Runtime, e))?;
    println!(
        "{} discs from {} written to {}",
        rows.len(),
        f.source.display(),
        a.csv.display()
    );
    Ok(())
}
