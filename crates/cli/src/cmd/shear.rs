//! `dem2d shear`: effective friction and inertial number of plane-shear runs
//! (`dem2d_post::flows::plane_shear`), and a plot of μ(I).

use crate::args::ShearArgs;
use crate::{ExitCode, Failure};
use dem2d_output::plots::{XyPlot, XySeries, XyStyle};
use dem2d_post::flows::{plane_shear, slope};

/// Prints μ, I, γ̇ and σ_yy of each run and, with `--plot`, draws μ against I with the
/// least-squares line μ_1 + b I.
pub fn shear(a: &ShearArgs) -> Result<(), Failure> {
    let (mut is, mut mus) = (Vec::new(), Vec::new());
    for dir in &a.dirs {
        let s = plane_shear(dir, &a.wall, a.from)
            .map_err(|e| Failure::new(ExitCode::Input, anyhow::anyhow!("{e}")))?;
        println!(
            "{}: t ≥ {:.4} s ({} rows, {} snapshots): σ_yy = {:.3} N/m (rows within ±{:.0} %), \
             σ_xy = {:.3} N/m, μ = {:.4} ± {:.4}, γ̇ = {:.4} 1/s (gap {:.4} m, d = {:.4e} m), I = {:.4e}",
            dir.display(),
            s.from,
            s.rows,
            s.snapshots,
            s.sigma_yy,
            100.0 * s.sigma_yy_spread,
            s.sigma_xy,
            s.mu,
            s.mu_error,
            s.shear_rate,
            s.gap,
            s.diameter,
            s.inertial
        );
        is.push(s.inertial);
        mus.push(s.mu);
    }
    if let Some(path) = &a.plot {
        let b = slope(&is, &mus);
        let mean_i = is.iter().sum::<f64>() / is.len() as f64;
        let mean_mu = mus.iter().sum::<f64>() / mus.len() as f64;
        let mu1 = mean_mu - b * mean_i;
        let (lo, hi) = is
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &i| (l.min(i), h.max(i)));
        let xs: Vec<f64> = (0..=40)
            .map(|k| lo * (hi / lo).powf(k as f64 / 40.0))
            .collect();
        let mut series = vec![XySeries {
            label: "dem2d".into(),
            x: is.clone(),
            y: mus.clone(),
            style: XyStyle::Points,
        }];
        if is.len() >= 2 && b.is_finite() {
            println!("μ(I) ≈ μ_1 + b I: μ_1 = {mu1:.4}, b = {b:.4}");
            series.push(XySeries {
                label: format!("{mu1:.3} + {b:.2} I"),
                y: xs.iter().map(|i| mu1 + b * i).collect(),
                x: xs,
                style: XyStyle::Thin,
            });
        }
        let plot = XyPlot {
            caption: "plane shear: effective friction".into(),
            x_desc: "inertial number I".into(),
            y_desc: "mu = -sigma_xy / sigma_yy".into(),
            log_x: true,
            series,
        };
        plot.write(path)
            .map_err(|e| Failure::new(ExitCode::Runtime, e))?;
        println!("plot: {}", path.display());
    }
    Ok(())
}
