//! `dem2d repose`: the dynamic angle of repose of a finished rotating-drum run
//! ([`dem2d_post::repose`]): printed, and written as `repose.csv`, `repose.png` and
//! `repose_frame.png` in the run's folder.

use crate::args::ReposeArgs;
use crate::{ExitCode, Failure};
use dem2d_post::repose::repose_on_run;
use dem2d_post::PostError;

/// Fits the free surface of every snapshot of the run in `a.dir` and prints the mean angle.
pub fn repose(a: &ReposeArgs) -> Result<(), Failure> {
    if let Some(t) = a.from {
        if !t.is_finite() {
            return Err(Failure::new(
                ExitCode::Input,
                anyhow::anyhow!("--from {t}: expected a finite time (s)"),
            ));
        }
    }
    let r = repose_on_run(&a.dir, a.from).map_err(|e| {
        let code = match e {
            PostError::Invalid(_) => ExitCode::Input,
            _ => ExitCode::Runtime,
        };
        Failure::new(code, anyhow::anyhow!("{e}"))
    })?;
    println!(
        "drum: centre ({:.4}, {:.4}) m, radius {:.4} m; {} snapshots fitted",
        r.drum.centre.x,
        r.drum.centre.y,
        r.drum.radius,
        r.series.len()
    );
    println!(
        "dynamic angle of repose: {:.2}° ± {:.2}° (mean and standard deviation over {} \
         snapshots at t ≥ {:.3} s)",
        r.mean, r.std, r.samples, r.from
    );
    println!(
        "wrote {}, {}, {}",
        r.csv.display(),
        r.plot.display(),
        r.frame.display()
    );
    Ok(())
}
