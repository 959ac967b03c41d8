//! Periodic and Lees–Edwards cells from scenario files: Haff's law in `scenarios/cooling.toml`,
//! steady simple shear (linear profile, uniform shear stress, Bagnold scaling), and the
//! refusals of bad `[domain]` input.

use dem2d_engine::{Partner, Vec2, World};
use dem2d_scenario::{build_world, load, parse_str};
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

/// Least-squares line y ≈ a + b x; returns (a, b).
fn line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

#[test]
fn homogeneous_cooling_follows_haffs_law() {
    // T(t) = T₀/(1 + t/τ)² with 1/τ = (1 − e²) n σ χ √(π T₀) / 2 (2D Enskog), χ the contact
    // value of the pair distribution (Henderson). 1/√T is then linear in t with slope
    // 1/(τ √T₀): fitted over 0 < t < 2τ. The test runs to 2τ ≈ 0.16 s.
    let s = load(&scenario("cooling.toml"), &["time.end=0.17".into()]).unwrap();
    let mut w = build_world(&s).unwrap();
    let cell = s.params.domain.unwrap().size();
    let p = w.particles();
    let n = p.len() as f64 / (cell.x * cell.y);
    let sigma = 2.0 * p.radius[0];
    let phi = p
        .radius
        .iter()
        .map(|r| std::f64::consts::PI * r * r)
        .sum::<f64>()
        / (cell.x * cell.y);
    let chi = (1.0 - 7.0 * phi / 16.0) / (1.0 - phi).powi(2);
    let e: f64 = 0.9;
    let first = w.step_with_summary().unwrap();
    let t0 = first.granular_temperature;
    assert!(
        (t0 - 1.0).abs() < 0.1,
        "T₀ = {t0} (σ = 1 m/s per component)"
    );
    let tau = 2.0 / ((1.0 - e * e) * n * sigma * chi * (std::f64::consts::PI * t0).sqrt());
    let (mut ts, mut ys) = (vec![0.0], vec![1.0 / t0.sqrt()]);
    let every = (0.002 / s.params.dt).round() as u64;
    while w.time() < 2.0 * tau {
        for _ in 1..every {
            w.step().unwrap();
        }
        let sm = w.step_with_summary().unwrap();
        ts.push(sm.time);
        ys.push(1.0 / sm.granular_temperature.sqrt());
    }
    let (a, b) = line(&ts, &ys);
    let tau_fit = a / b;
    println!(
        "τ: Enskog {tau:.5} s, fitted {tau_fit:.5} s (φ = {phi:.4}, χ = {chi:.4}, T₀ = {t0:.4})"
    );
    // 10 % would also catch a factor of 2 in the collision rate or a missing (1 − e²).
    assert!(
        (tau_fit / tau - 1.0).abs() < 0.10,
        "fitted τ = {tau_fit} s, Haff/Enskog τ = {tau} s"
    );
    // The line fits: no clustering yet (residuals below 2 % of 1/√T).
    for (t, y) in ts.iter().zip(&ys) {
        assert!(((a + b * t) - y).abs() < 0.02 * y, "at t = {t}");
    }
}

/// A sheared layer: `nx` × `ny` hexagonal sites of polydisperse discs at an area fraction of
/// 0.70, γ̇ = `rate` (1/s), k_n = 2.5e4 N/m (γ̇ √(m/k_n) ≤ 2.5e-3: rigid), no gravity.
fn shear_text(rate: f64, nx: u32, ny: u32, end: f64) -> String {
    let s = 0.0022803;
    let (lx, ly) = (nx as f64 * s, ny as f64 * s * 3f64.sqrt() / 2.0);
    format!(
        r#"
seed = 11
[time]
end = {end}
dt = 4e-6
[[materials]]
name = "grain"
density = 2500.0
k_n = 2.5e4
k_s = 2.5e4
friction = 0.5
damping_ratio = 0.1
[contact]
gravity = [0.0, 0.0]
thickness = 0.002
[domain]
min = [0.0, 0.0]
max = [{lx}, {ly}]
periodic = ["x", "y"]
shear_rate = {rate}
initial_profile = true
[[lattices]]
kind = "hex"
origin = [0.0005, 0.001]
nx = {nx}
ny = {ny}
spacing = {s}
size = {{ uniform = {{ min = 0.0009, max = 0.0011 }} }}
material = "grain"
velocity_spread = {spread}
seed = 2
[output]
interval = 0.01
"#,
        spread = 0.001 * rate
    )
}

/// Time averages over the steady state of a sheared layer, binned in y.
struct ShearStats {
    /// Bin centres (m) and the mean u_x in each (m/s).
    y: Vec<f64>,
    u: Vec<f64>,
    /// Slope of u_x against y fitted over every disc of every sample (1/s).
    slope: f64,
    /// σ_xy per bin per block of samples (N/m), and the cell's σ_xy and P per sample.
    sxy_blocks: Vec<Vec<f64>>,
    shear: Vec<f64>,
    pressure: Vec<f64>,
}

/// Runs to strain `warm`, then samples every 20 steps until strain `until`.
fn shear_run(rate: f64, warm: f64, until: f64, bins: usize, blocks: usize) -> ShearStats {
    let s = parse_str(&shear_text(rate, 20, 24, until / rate), "shear.toml", &[]).unwrap();
    let mut w = build_world(&s).unwrap();
    let cell = s.params.domain.unwrap();
    let (lo, l) = (cell.min, cell.size());
    let area = l.x * l.y;
    while w.time() * rate < warm {
        w.step().unwrap();
    }
    let samples_total = ((until - warm) / rate / s.params.dt / 20.0) as usize;
    let per_block = samples_total / blocks;
    let mut u_sum = vec![0.0; bins];
    let mut fit = [0.0f64; 5]; // n, Σy, Σu, Σyu, Σy²
    let mut u_n = vec![0.0; bins];
    let mut sxy_blocks = vec![vec![0.0; bins]; blocks];
    let (mut shear, mut pressure) = (Vec::new(), Vec::new());
    let h = l.y / bins as f64;
    let bin_of = |y: f64| ((((y - lo.y) / h).floor() as i64).rem_euclid(bins as i64)) as usize;
    for k in 0..per_block * blocks {
        for _ in 0..19 {
            w.step().unwrap();
        }
        let sm = w.step_with_summary().unwrap();
        let [sxx, sxy, syy] = sm.stress.unwrap();
        shear.push(sxy);
        pressure.push(-0.5 * (sxx + syy));
        let block = &mut sxy_blocks[k / per_block];
        per_bin_shear_stress(&w, lo.y, h, bins, rate, &mut |b, v| {
            block[b] += v / (area / bins as f64) / per_block as f64
        });
        let p = w.particles();
        for i in 0..p.len() {
            // A disc past the top or bottom (until the next neighbour-list build) is in the
            // image above or below, whose velocity is shifted by ±γ̇ L_y.
            let k = ((p.position[i].y - lo.y) / l.y).floor();
            let b = bin_of(p.position[i].y);
            let (y, u) = (p.position[i].y - k * l.y, p.velocity[i].x - k * rate * l.y);
            u_sum[b] += u;
            u_n[b] += 1.0;
            for (f, x) in fit.iter_mut().zip([1.0, y, u, y * u, y * y]) {
                *f += x;
            }
        }
    }
    ShearStats {
        y: (0..bins).map(|b| lo.y + (b as f64 + 0.5) * h).collect(),
        u: u_sum.iter().zip(&u_n).map(|(s, n)| s / n).collect(),
        slope: {
            let [n, sy, su, syu, syy] = fit;
            (syu - sy * su / n) / (syy - sy * sy / n)
        },
        sxy_blocks,
        shear,
        pressure,
    }
}

/// Adds each bin's share of Σ f_x b_y (contacts, split along the branch by the length in each
/// bin) − Σ m v′_x v′_y (discs) to `add(bin, value)`.
fn per_bin_shear_stress(
    w: &World,
    y0: f64,
    h: f64,
    bins: usize,
    rate: f64,
    add: &mut impl FnMut(usize, f64),
) {
    let p = w.particles();
    let y_mid = y0 + 0.5 * h * bins as f64;
    let bin_of = |y: f64| ((((y - y0) / h).floor() as i64).rem_euclid(bins as i64)) as usize;
    for i in 0..p.len() {
        let v = p.velocity[i] - Vec2::new(rate * (p.position[i].y - y_mid), 0.0);
        add(bin_of(p.position[i].y), -p.mass[i] * v.x * v.y);
    }
    w.for_each_contact(|c| {
        let a = p.position[c.a];
        let b = match c.b {
            Partner::Disc(j) => p.position[j] + c.shift,
            Partner::Wall(_) => return,
        };
        let d = b - a;
        let total = 0.5 * (c.force.x * d.y + c.force.y * d.x);
        // Eight points along the branch share the contribution.
        for q in 0..8 {
            let y = a.y + d.y * (q as f64 + 0.5) / 8.0;
            add(bin_of(y), total / 8.0);
        }
    });
}

#[test]
fn steady_simple_shear_is_linear_uniform_and_bagnold() {
    let mut shear_at = Vec::new();
    let mut pressure_at = Vec::new();
    let rates = [10.0, 31.6227766, 100.0];
    for (k, &rate) in rates.iter().enumerate() {
        // Strain 2 to reach the steady state, then strain 2 to 8 sampled.
        let st = shear_run(rate, 2.0, 8.0, 8, 6);
        println!("γ̇ = {rate}: slope of u_x(y) {:.4} 1/s", st.slope);
        if k == 0 {
            // The mean velocity profile: linear with slope γ̇ within 2 % (fit over the cell).
            let slope = st.slope;
            let (_, bins_slope) = line(&st.y, &st.u);
            println!("γ̇ = {rate}: profile slope {slope:.4} 1/s (from bin means {bins_slope:.4})");
            assert!(
                (slope / rate - 1.0).abs() < 0.02,
                "slope {slope} for γ̇ = {rate}"
            );
            // σ_xy uniform across y: each bin's mean within 3 standard errors (from the
            // blocks) of the mean of all bins.
            let bins = st.sxy_blocks[0].len();
            let nb = st.sxy_blocks.len() as f64;
            let mean_bin: Vec<f64> = (0..bins)
                .map(|b| st.sxy_blocks.iter().map(|blk| blk[b]).sum::<f64>() / nb)
                .collect();
            let all = mean_bin.iter().sum::<f64>() / bins as f64;
            for b in 0..bins {
                let var = st
                    .sxy_blocks
                    .iter()
                    .map(|blk| (blk[b] - mean_bin[b]).powi(2))
                    .sum::<f64>()
                    / (nb - 1.0);
                let se = (var / nb).sqrt();
                println!("bin {b}: σ_xy = {:.4e} ± {se:.1e} N/m", mean_bin[b]);
                assert!(
                    (mean_bin[b] - all).abs() < 3.0 * se.max(0.02 * all.abs()),
                    "bin {b}: σ_xy = {} ± {se}, cell mean {all}",
                    mean_bin[b]
                );
            }
            // The bins add up to the cell's stress (same definition, other bookkeeping).
            let cell = st.shear.iter().sum::<f64>() / st.shear.len() as f64;
            assert!((all - cell).abs() < 1e-9 * cell.abs(), "{all} vs {cell}");
            // The layer above drags the one below along +x: σ_xy = η γ̇ > 0 (tension positive).
            assert!(cell > 0.0, "σ_xy = {cell}");
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        shear_at.push(mean(&st.shear));
        pressure_at.push(mean(&st.pressure));
    }
    let lr: Vec<f64> = rates.iter().map(|r: &f64| r.ln()).collect();
    let (_, n_shear) = line(&lr, &shear_at.iter().map(|s| s.ln()).collect::<Vec<_>>());
    let (_, n_p) = line(&lr, &pressure_at.iter().map(|s| s.ln()).collect::<Vec<_>>());
    println!("σ_xy {shear_at:?} P {pressure_at:?}: exponents {n_shear:.3}, {n_p:.3}");
    assert!((n_shear - 2.0).abs() < 0.1, "σ_xy ∝ γ̇^{n_shear}");
    assert!((n_p - 2.0).abs() < 0.1, "P ∝ γ̇^{n_p}");
}

/// Loads `text` and returns the error message (the scenario must be refused).
fn refused(text: &str) -> String {
    match parse_str(text, "bad.toml", &[]) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const BASE: &str = r#"
[time]
end = 0.01
[[materials]]
name = "glass"
density = 2500.0
k_n = 1e5
[contact]
gravity = [0.0, 0.0]
"#;

#[test]
fn bad_periodic_input_is_refused_with_file_line_and_key() {
    let domain = |extra: &str| {
        format!("{BASE}[domain]\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]\n{extra}\n[[discs]]\nposition = [0.05, 0.05]\nradius = 0.005\nmaterial = \"glass\"\n")
    };
    // A wall crossing the seam.
    let m = refused(&format!(
        "{}[[walls]]\nname = \"plate\"\np = [0.05, 0.02]\nq = [0.15, 0.02]\nmaterial = \"glass\"\n",
        domain("periodic = [\"x\"]")
    ));
    assert!(
        m.contains("bad.toml:")
            && m.contains("walls[0]")
            && m.contains("crosses the periodic side"),
        "{m}"
    );
    // A wall spanning the cell is accepted (an infinite line).
    parse_str(
        &format!(
            "{}[[walls]]\nname = \"floor\"\np = [0.0, 0.001]\nq = [0.1, 0.001]\nmaterial = \"glass\"\n",
            domain("periodic = [\"x\"]")
        ),
        "ok.toml",
        &[],
    )
    .unwrap();
    // Shear without both axes.
    let m = refused(&domain("periodic = [\"x\"]\nshear_rate = 5.0"));
    assert!(
        m.contains("domain.shear_rate") && m.contains("doubly periodic"),
        "{m}"
    );
    // An unknown axis, with a hint.
    let m = refused(&domain("periodic = [\"X\"]"));
    assert!(
        m.contains("domain.periodic") && m.contains("did you mean \"x\""),
        "{m}"
    );
    // A cell smaller than two cells of 2 R_max + skin.
    let small = format!(
        "{BASE}[domain]\nmin = [0.0, 0.0]\nmax = [0.02, 0.1]\nperiodic = [\"x\"]\n[[discs]]\nposition = [0.01, 0.05]\nradius = 0.005\nmaterial = \"glass\"\n"
    );
    let m = refused(&small);
    assert!(
        m.contains("domain.max") && m.contains("less than two cells"),
        "{m}"
    );
    // A disc outside the periodic cell at the start.
    let out = format!(
        "{BASE}[domain]\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]\nperiodic = [\"x\", \"y\"]\n[[discs]]\nposition = [0.12, 0.05]\nradius = 0.005\nmaterial = \"glass\"\n"
    );
    let m = refused(&out);
    assert!(m.contains("discs[0]") && m.contains("outside"), "{m}");
    // Two discs overlapping across the seam.
    let seam = format!(
        "{BASE}[domain]\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]\nperiodic = [\"x\"]\n[[discs]]\nposition = [0.002, 0.05]\nradius = 0.005\nmaterial = \"glass\"\n[[discs]]\nposition = [0.097, 0.05]\nradius = 0.005\nmaterial = \"glass\"\n"
    );
    let m = refused(&seam);
    assert!(m.contains("overlaps"), "{m}");
    // initial_profile without shear.
    let m = refused(&domain("periodic = [\"x\", \"y\"]\ninitial_profile = true"));
    assert!(m.contains("domain.initial_profile"), "{m}");
}

#[test]
fn shipped_periodic_scenarios_are_valid() {
    for name in ["cooling.toml", "shear.toml"] {
        let s = load(&scenario(name), &[]).unwrap_or_else(|e| panic!("{e}"));
        let w = build_world(&s).unwrap();
        assert!(w.boundary().is_some(), "{name}");
    }
    // velocity_spread: zero mean, the requested spread.
    let s = load(&scenario("cooling.toml"), &[]).unwrap();
    let n = s.discs.len() as f64;
    let mean = s.discs.iter().fold(Vec2::ZERO, |a, d| a + d.velocity) / n;
    assert!(mean.length() < 1e-12, "{mean}");
    let var = s
        .discs
        .iter()
        .map(|d| d.velocity.x * d.velocity.x)
        .sum::<f64>()
        / n;
    assert!((var.sqrt() - 1.0).abs() < 0.05, "σ_x = {}", var.sqrt());
}
