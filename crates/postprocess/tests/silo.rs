//! Issue 13, silo: the discharge of `scenarios/silo.toml`, narrowed to 20 diameters (4 cm)
//! with its outlet of 7 d (1.4 cm), is steady and does not depend on the fill height above 1.2
//! silo widths.
//!
//! Two fills settle for 0.6 s (the gate opens then) to beds of about 1.6 and 2.6 widths; the
//! cumulative count of the sink is sampled every 100 steps and
//! [`dem2d_post::flows::discharge`] takes the middle half of each discharge (25–75 % of the
//! discs removed) and its quarters. Measured (2026-12-15): tall bed 1070 discs (1055 removed),
//! 882 discs/s, quarters 945, 871, 910, 815 (largest deviation 7.6 %: a slow decline as this
//! narrow silo, 2.9 outlets wide, empties); short bed 663 discs (651 removed), 828 discs/s,
//! 6.1 % below the tall one's, quarters within 5.6 %. The bounds: the quarters within 10 % (the
//! issue's), the two rates within 10 % (the statistical error of a rate over the middle half of
//! the short bed, some 330 discs in arches of a few discs, is about ±5 %: the bound is twice
//! it). What they catch: a sink that counts a disc twice or misses some, a count of the wrong
//! mass, a rate that depends on the load above the outlet, a discharge that clogs or
//! accelerates.

use dem2d_post::flows::{discharge, Discharge};
use std::path::Path;
use std::sync::OnceLock;

/// Runs the narrowed silo with a fill region up to `top` (m) and returns its discharge.
fn silo(top: f64, end: f64) -> Discharge {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/silo.toml");
    let set: Vec<String> = [
        "walls[0].p=[-0.02, 0.0]",
        "walls[0].q=[-0.02, 0.36]",
        "walls[1].p=[0.02, 0.0]",
        "walls[1].q=[0.02, 0.36]",
        "walls[2].p=[-0.02, 0.0]",
        "walls[3].q=[0.02, 0.0]",
        "walls[4].motion={ piecewise = [[0.6, 0.5, 0.0], [0.8, 0.0, 0.0]] }",
        "walls[5].p=[-0.02, -0.1]",
        "walls[5].q=[0.02, -0.1]",
        "sinks[0].region=[[-0.02, -0.09], [0.02, -0.01]]",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        format!("fills[0].region=[[-0.02, 0.005], [0.02, {top}]]"),
        format!("time.end={end}"),
    ])
    .collect();
    let s = dem2d_scenario::load(&path, &set).unwrap_or_else(|e| panic!("{e}"));
    let mut w = dem2d_scenario::build_world(&s).unwrap();
    let (n0, m0) = (w.particles().len(), w.particles().mass.iter().sum::<f64>());
    let steps = s.steps();
    let (mut time, mut removed, mut mass) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..steps {
        w.step().unwrap();
        if k % 100 == 0 {
            time.push(w.time());
            removed.push(w.sinks()[0].removed as f64);
            mass.push(w.sinks()[0].mass_removed);
        }
    }
    let d = discharge(&time, &removed, &mass).unwrap();
    eprintln!("fill to {top} m: {n0} discs in the silo, {d:?}");
    // Every disc that left went through the sink, whose mass it counted.
    assert_eq!(w.particles().len() as u64 + w.sinks()[0].removed, n0 as u64);
    let m1: f64 = w.particles().mass.iter().sum::<f64>() + w.sinks()[0].mass_removed;
    assert!((m1 - m0).abs() < 1e-9 * m0, "{m0} {m1}");
    d
}

/// The bed of about 2.6 widths (fill region 22 cm high at φ = 0.38, settled at φ ≈ 0.82).
fn tall() -> &'static Discharge {
    static TALL: OnceLock<Discharge> = OnceLock::new();
    TALL.get_or_init(|| silo(0.2275, 2.3))
}

#[test]
fn the_discharge_rate_is_steady_over_the_middle_half() {
    let d = tall();
    eprintln!("tall: {d:?}");
    assert!(d.total > 1000.0, "{d:?}");
    assert!(
        d.spread < 0.10,
        "quarters {:?} against {}",
        d.quarters,
        d.rate
    );
    // The mass rate is the count rate times the mean mass (1.58e-5 kg) within 2 %.
    let m = d.mass_rate / d.rate;
    assert!((m / 1.578e-5 - 1.0).abs() < 0.02, "{m}");
}

#[test]
fn the_discharge_rate_does_not_depend_on_the_fill_height() {
    // About 1.6 widths (fill region 13.7 cm high).
    let short = silo(0.142, 1.9);
    let d = tall();
    assert!(short.total > 600.0, "{short:?}");
    let diff = (short.rate - d.rate).abs() / d.rate;
    assert!(diff < 0.10, "short {short:?} against tall {d:?}");
}
