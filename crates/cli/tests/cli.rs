//! Runs the built `dem2d` binary: smoke run, check, --set, bad input, and both examples of the
//! paper for a short simulated time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dem2d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .output()
        .expect("run dem2d")
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
        .display()
        .to_string()
}

fn text(o: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The time-series rows as (header, rows of numbers).
fn series(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let t = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = t.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn last_snapshot(dir: &Path) -> dem2d_output::Snapshot {
    let mut vtus: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtu"))
        .collect();
    vtus.sort();
    dem2d_output::read_snapshot(vtus.last().unwrap()).unwrap()
}

#[test]
fn smoke_run_writes_every_output() {
    let out = tempfile::tempdir().unwrap();
    let o = dem2d(&[
        "run",
        &scenario("smoke.toml"),
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // Not a terminal: plain progress lines, ending with the summary.
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("done: t = 0.2000 s"),
        "{}",
        text(&o)
    );
    for f in [
        "run.toml",
        "timeseries.csv",
        "particles.pvd",
        "walls.vtp",
        "energy.png",
        "particles.png",
    ] {
        assert!(out.path().join(f).is_file(), "{f} missing");
    }
    let (h, rows) = series(out.path());
    for c in [
        "time",
        "particles",
        "contacts",
        "kinetic_energy",
        "rotational_energy",
        "elastic_energy",
        "max_overlap_ratio",
    ] {
        col(&h, c);
    }
    // Rows at 0, 0.02, …, 0.2 s.
    assert_eq!(rows.len(), 11);
    let t = col(&h, "time");
    assert_eq!(rows[0][t], 0.0);
    assert!((rows[10][t] - 0.2).abs() < 2e-5);
    // 60 lattice discs + 2 initial + 50/s × 0.2 s from the source (the 12th is due at 0.2 s,
    // the last row is within Δt/2 of it).
    let n = col(&h, "particles");
    assert!(
        (71..=72).contains(&(rows[10][n] as usize)),
        "{}",
        rows[10][n]
    );
    let snap = last_snapshot(out.path());
    assert!((71..=73).contains(&snap.id.len()));
    // run.toml runs again to the same result.
    let again = tempfile::tempdir().unwrap();
    let o = dem2d(&[
        "run",
        out.path().join("run.toml").to_str().unwrap(),
        "--out",
        again.path().to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(o.stderr.is_empty(), "--quiet printed: {}", text(&o));
    assert_eq!(
        std::fs::read_to_string(out.path().join("timeseries.csv")).unwrap(),
        std::fs::read_to_string(again.path().join("timeseries.csv")).unwrap()
    );
}

#[test]
fn check_prints_what_the_run_uses() {
    let o = dem2d(&["check", &scenario("collapse.toml")]);
    assert!(o.status.success(), "{}", text(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for want in [
        "initial discs               1692",
        "1.9635e-3 to 1.9635e-3",
        "1.600000e-5",
        "Δt_critical (s)             2.288228e-4",
        "Δt / Δt_critical            0.0699",
        "ζ = 0.1000, e = 0.7292",
        "cell size (m)               1.1000e-2",
    ] {
        assert!(s.contains(want), "missing {want:?} in\n{s}");
    }
    // the sizes: 1692 discs, snapshots at 0, 0.1, …, 30 s
    use dem2d_output::estimate::{human, run_size};
    let est = run_size(1692, 301);
    for want in [
        format!(
            "estimated memory            {} (at most 1692 discs)",
            human(est.memory)
        ),
        format!(
            "estimated output            {} (301 snapshots",
            human(est.disk)
        ),
    ] {
        assert!(s.contains(&want), "missing {want:?} in\n{s}");
    }
    assert!(s.contains("free here") && s.contains(": fits"), "{s}");
}

#[test]
fn set_overrides_and_refuses() {
    let o = dem2d(&[
        "check",
        &scenario("smoke.toml"),
        "--set",
        "time.end=2",
        "--set",
        "materials[0].k_n=2e5",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("to t = 2 s"),
        "{}",
        text(&o)
    );
    let o = dem2d(&["check", &scenario("smoke.toml"), "--set", "time.dt=1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("`time.dt`") && e.contains("Δt_critical"), "{e}");
    let o = dem2d(&["run", &scenario("smoke.toml"), "--set", "time.ned=1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("did you mean `end`"),
        "{}",
        text(&o)
    );
}

#[test]
fn bad_input_exits_2() {
    let bad =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenario/tests/bad/negative_radius.toml");
    let o = dem2d(&["run", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("negative_radius.toml:19:1: `discs[0].radius`"),
        "{e}"
    );
    assert_eq!(
        dem2d(&["check", "/no/such/file.toml"]).status.code(),
        Some(2)
    );
    assert_eq!(dem2d(&["run"]).status.code(), Some(2));
    assert_eq!(dem2d(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(dem2d(&["--version"]).status.code(), Some(0));
}

#[test]
fn blow_up_exits_1() {
    // Soft springs under a fast impact: the overlap limit stops the run.
    let out = tempfile::tempdir().unwrap();
    let o = dem2d(&[
        "run",
        &scenario("smoke.toml"),
        "--out",
        out.path().to_str().unwrap(),
        "--quiet",
        "--set",
        "materials[0].k_n=1",
        "--set",
        "materials[0].k_s=1",
        "--set",
        "time.dt=1e-4",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("run stopped"),
        "{}",
        text(&o)
    );
    // What was written up to the stop is readable.
    assert!(!series(out.path()).1.is_empty());
}

#[test]
fn collapse_runs_briefly() {
    // 1 s: the drop, the tower's failure and the pile settling on the floor.
    let out = tempfile::tempdir().unwrap();
    let o = dem2d(&[
        "run",
        &scenario("collapse.toml"),
        "--out",
        out.path().to_str().unwrap(),
        "--quiet",
        "--set",
        "time.end=1",
        "--set",
        "output.interval=0.05",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = series(out.path());
    assert_eq!(rows.len(), 21);
    let (n, ke, total, ov) = (
        col(&h, "particles"),
        col(&h, "kinetic_energy"),
        col(&h, "total_energy"),
        col(&h, "max_overlap_ratio"),
    );
    // No energy is created: the total (kinetic + rotational + elastic + potential) never
    // rises above its start, the potential energy of the tower, m g Σ y ≈ 14.5 J.
    let e0 = rows[0][total];
    assert!((e0 - 14.497).abs() < 0.01, "{e0}");
    for r in &rows {
        assert_eq!(r[n] as usize, 1692);
        assert!(
            r[total] <= e0 * (1.0 + 1e-4),
            "total energy {} > {e0}",
            r[total]
        );
        assert!(r[ke] >= 0.0 && r[ke] < e0, "kinetic {}", r[ke]);
        assert!(r[ov] < 0.1, "overlap ratio {}", r[ov]);
    }
    // At 1 s the discs lie on the floor, which carries their weight.
    let m = 2500.0 * std::f64::consts::PI * 0.005f64.powi(2) * 0.01;
    let w = 1692.0 * m * 9.8;
    let fy = col(&h, "force_y_box_bottom");
    let last = rows.last().unwrap();
    assert!(
        (-last[fy] - w).abs() < 0.2 * w,
        "floor force {} vs weight {w}",
        last[fy]
    );
    assert!(last[ke] < 0.01 * e0);
    let snap = last_snapshot(out.path());
    assert_eq!(snap.id.len(), 1692);
    for (p, r) in snap.position.iter().zip(&snap.radius) {
        assert!(
            p.x - r > -0.5 - 1e-3
                && p.x + r < 0.5 + 1e-3
                && p.y - r > -1e-3
                && p.y + r < 1.0 + 1e-3,
            "{p:?}"
        );
    }
}

#[test]
fn cascade_inflow_follows_29_plus_29t() {
    let out = tempfile::tempdir().unwrap();
    let o = dem2d(&[
        "run",
        &scenario("cascade.toml"),
        "--out",
        out.path().to_str().unwrap(),
        "--quiet",
        "--set",
        "time.end=1",
        "--set",
        "output.interval=0.25",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = series(out.path());
    let (t, n, ke) = (
        col(&h, "time"),
        col(&h, "particles"),
        col(&h, "kinetic_energy"),
    );
    assert_eq!(rows.len(), 5);
    for r in &rows[1..] {
        let want = 29.0 + 29.0 * r[t];
        assert!(
            (r[n] - want).abs() <= 3.0,
            "t = {}: {} discs, want {want}",
            r[t],
            r[n]
        );
        // Bounded by what the inflow brings: each disc enters with ½ m (1 m/s)² and a potential
        // energy m g y below the inlet's top, y ≤ 1.74 m.
        let m = 2500.0 * std::f64::consts::PI * 0.005f64.powi(2) * 0.01;
        assert!(r[ke] < r[n] * m * (0.5 + 9.8 * 1.74), "kinetic {}", r[ke]);
        assert!(
            r[col(&h, "total_energy")] <= r[n] * m * (0.5 + 9.8 * 1.74),
            "total"
        );
    }
    let snap = last_snapshot(out.path());
    for (p, r) in snap.position.iter().zip(&snap.radius) {
        assert!(
            p.x - r > -1e-3 && p.x + r < 1.0 + 1e-3 && p.y - r > -1e-3 && p.y + r < 1.8 + 1e-3,
            "{p:?}"
        );
    }
}

/// `dem2d bench` keeps the interface scripts rely on: `--particles 1e4`, a last line
/// `particle-steps/s: <number>`, and the dense lattice's contact count (a touching hexagonal
/// lattice of 100 × 100 discs has 3·100·100 − 3·100 − 2·100 + 1 = 29 501 neighbour pairs, and
/// under gravity nearly all of them are pressed into contact within 500 steps).
#[test]
fn bench_prints_the_rate_last() {
    let o = dem2d(&[
        "bench",
        "--case",
        "dense",
        "--particles",
        "1e4",
        "--steps",
        "500",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let last = out.lines().last().unwrap_or("");
    let rate: f64 = last
        .strip_prefix("particle-steps/s: ")
        .unwrap_or_else(|| panic!("last line is {last:?}"))
        .parse()
        .unwrap();
    assert!(rate > 0.0);
    let contacts: usize = out
        .lines()
        .find_map(|l| l.strip_prefix("contacts: "))
        .unwrap()
        .parse()
        .unwrap();
    assert!((20_000..=29_501).contains(&contacts), "{contacts} contacts");
    let bad = dem2d(&["bench", "--case", "dense", "--particles", "lots"]);
    assert_eq!(bad.status.code(), Some(2));
    let none = dem2d(&["bench", "--particles", "1e3", "--ranks", "0"]);
    assert_eq!(none.status.code(), Some(2), "{}", text(&none));
    // A grid of ranks without ranks: refused, saying what it needs.
    let alone = dem2d(&["bench", "--particles", "1e3", "--grid", "2x2"]);
    assert_eq!(alone.status.code(), Some(2), "{}", text(&alone));
    assert!(
        String::from_utf8_lossy(&alone.stderr).contains("give --ranks K"),
        "{}",
        text(&alone)
    );
    if !cfg!(feature = "mpi") {
        // Ranks need the MPI build: refused, saying how to make one.
        let o = dem2d(&["bench", "--particles", "1e3", "--ranks", "2"]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("--ranks 2") && err.contains("--features mpi"),
            "{err}"
        );
    }
}

#[test]
fn bench_refuses_more_discs_than_memory_holds() {
    let est = dem2d_output::estimate::engine_size(1_000_000_000);
    let free =
        dem2d_output::estimate::available_memory().expect("this test needs /proc/meminfo (Linux)");
    assert!(
        free < est.memory,
        "this machine has {free} B free: 1e9 discs would fit, the refusal cannot be tested"
    );
    let t = std::time::Instant::now();
    let o = dem2d(&["bench", "--case", "dense", "--particles", "1e9"]);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{:.2} s: {err}", t.elapsed().as_secs_f64());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(err.contains("needs ≈ 280.0 GB of memory"), "{err}");
    assert!(err.contains("--force"), "{err}");
    assert!(
        t.elapsed().as_secs_f64() < 5.0,
        "refused before building the world"
    );
}

#[test]
fn help_names_every_command_and_usage_shows_options_as_optional() {
    let o = dem2d(&["--help"]);
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    let first = help.lines().next().unwrap();
    for cmd in ["run", "check", "render", "fields", "bench"] {
        assert!(first.contains(cmd), "{cmd} not named in {first:?}");
    }
    let o = dem2d(&["run", "x.toml", "--out", "y", "--bogus"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("Usage: dem2d run SCENARIO [--out DIR]"),
        "{err}"
    );
    assert!(!err.contains("--out <OUT>"), "{err}");
}

#[test]
fn render_of_a_folder_without_a_run_says_so_once() {
    let tmp = tempfile::tempdir().unwrap();
    let o = dem2d(&["render", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("holds no run (no particles.pvd)"), "{err}");
}

#[test]
fn discharge_and_shear_refuse_what_they_cannot_measure() {
    // A run with a sink in a corner no disc reaches: its time series has the sink columns.
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().to_str().unwrap();
    let o = dem2d(&[
        "run",
        &scenario("smoke.toml"),
        "--out",
        dir,
        "--set",
        "sinks=[{ name = \"corner\", region = [[0.0, 0.0], [0.002, 0.002]] }]",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (h, rows) = series(out.path());
    let n = col(&h, "sink_removed");
    assert_eq!(
        &h[n..],
        [
            "sink_removed",
            "sink_mass_removed",
            "sink_rate",
            "sink_mass_rate"
        ]
    );
    assert!(rows[0][n + 2].is_nan());
    // Too few discs removed for a rate, or none: refused with the reason, exit 2.
    let o = dem2d(&["discharge", dir]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("too few to measure a rate"),
        "{}",
        text(&o)
    );
    // One outlet width per folder.
    let o = dem2d(&["discharge", dir, dir, "--outlets", "0.01"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("1 widths for 2 run folders"),
        "{}",
        text(&o)
    );
    // No wall of that name, and a run without sinks.
    let o = dem2d(&["shear", dir, "--wall", "nowhere"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no wall named `nowhere`"), "{}", text(&o));
    let plain = tempfile::tempdir().unwrap();
    let p = plain.path().to_str().unwrap();
    assert!(dem2d(&["run", &scenario("smoke.toml"), "--out", p])
        .status
        .success());
    let o = dem2d(&["discharge", p]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("has no [[sinks]]"), "{}", text(&o));
}
