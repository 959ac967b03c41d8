//! `dem2d discharge`: the discharge rate of runs with sinks (a silo), and Beverloo's law
//! fitted over their outlet widths (`dem2d_post::flows`).

use crate::args::DischargeArgs;
use crate::{ExitCode, Failure};
use dem2d_output::plots::{XyPlot, XySeries, XyStyle};
use dem2d_post::flows::{beverloo_fit, discharge_of_run};

fn post(e: impl std::fmt::Display) -> Failure {
    Failure::new(ExitCode::Input, anyhow::anyhow!("{e}"))
}

/// Prints each run's rate over the middle half of its discharge and its quarters, draws
/// `DIR/discharge.png`, and with `--outlets` fits Beverloo's law.
pub fn discharge(a: &DischargeArgs) -> Result<(), Failure> {
    if !a.outlets.is_empty() && a.outlets.len() != a.dirs.len() {
        return Err(Failure::input(format!(
            "--outlets: {} widths for {} run folders; give one outlet width (m) per folder, in \
             the same order",
            a.outlets.len(),
            a.dirs.len()
        )));
    }
    let mut mass_rates = Vec::new();
    for dir in &a.dirs {
        let (d, time, removed) = discharge_of_run(dir).map_err(post)?;
        println!(
            "{}: {} discs removed; middle half (25–75 %) from {:.4} to {:.4} s: {:.2} discs/s, \
             {:.6e} kg/s; quarters {:.1}, {:.1}, {:.1}, {:.1} discs/s (largest deviation {:.1} %)",
            dir.display(),
            d.total,
            d.marks[0],
            d.marks[4],
            d.rate,
            d.mass_rate,
            d.quarters[0],
            d.quarters[1],
            d.quarters[2],
            d.quarters[3],
            100.0 * d.spread
        );
        let line_t = vec![d.marks[0], d.marks[4]];
        let line_n = vec![0.25 * d.total, 0.75 * d.total];
        let plot = XyPlot {
            caption: format!("discharge: {:.1} discs/s over the middle half", d.rate),
            x_desc: "time (s)".into(),
            y_desc: "discs removed".into(),
            log_x: false,
            series: vec![
                XySeries {
                    label: "sink_removed".into(),
                    x: time,
                    y: removed,
                    style: XyStyle::Line,
                },
                XySeries {
                    label: format!("{:.1} discs/s", d.rate),
                    x: line_t,
                    y: line_n,
                    style: XyStyle::Thin,
                },
            ],
        };
        let png = dir.join("discharge.png");
        plot.write(&png)
            .map_err(|e| Failure::new(ExitCode::Runtime, e))?;
        mass_rates.push(d.mass_rate);
    }
    if a.outlets.is_empty() {
        return Ok(());
    }
    let (Some(d), Some(rho)) = (a.diameter, a.density) else {
        return Err(Failure::input(
            "--outlets needs --diameter d (m, the mean disc diameter) and --density ρ_2D \
             (kg/m², the packing's mass per unit area: area fraction × density × thickness)",
        ));
    };
    let b = beverloo_fit(&a.outlets, &mass_rates, d, rho, a.gravity).map_err(post)?;
    println!(
        "Beverloo 2D, W = C ρ_2D √g (D − k d)^(3/2) over {} outlets: C = {:.3}, k = {:.3} \
         (largest deviation of a run from the fit {:.1} %)",
        a.outlets.len(),
        b.c,
        b.k,
        100.0 * b.worst
    );
    if let Some(path) = &a.plot {
        let y: Vec<f64> = mass_rates.iter().map(|w| w.powf(2.0 / 3.0)).collect();
        let s = (b.c * rho * a.gravity.sqrt()).powf(2.0 / 3.0);
        let lo = b.k * d;
        let hi = a.outlets.iter().copied().fold(0.0, f64::max);
        let plot = XyPlot {
            caption: format!("Beverloo: C = {:.2}, k = {:.2}", b.c, b.k),
            x_desc: "outlet width D (m)".into(),
            y_desc: "W^(2/3) (kg/s)^(2/3)".into(),
            log_x: false,
            series: vec![
                XySeries {
                    label: "measured".into(),
                    x: a.outlets.clone(),
                    y,
                    style: XyStyle::Points,
                },
                XySeries {
                    label: "fit".into(),
                    x: vec![lo, hi],
                    y: vec![0.0, s * (hi - lo)],
                    style: XyStyle::Thin,
                },
            ],
        };
        plot.write(path)
            .map_err(|e| Failure::new(ExitCode::Runtime, e))?;
        println!("plot: {}", path.display());
    }
    Ok(())
}
