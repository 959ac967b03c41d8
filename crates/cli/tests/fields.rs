//! `dem2d fields DIR` and `[fields]` in a scenario, on the built binary, with a small packing
//! settling under gravity (tests/data/settled.toml: 60 discs in a box).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dem2d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .output()
        .expect("run dem2d")
}

fn settled() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/settled.toml")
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

fn run(out: &Path, set: &[&str]) {
    let mut args = vec!["run", "--quiet", "--out", out.to_str().unwrap()];
    let owned = settled();
    args.push(&owned);
    for s in set {
        args.extend(["--set", s]);
    }
    let o = dem2d(&args);
    assert!(o.status.success(), "{}", text(&o));
}

/// Total disc mass of the last snapshot of the run in `dir` (no discs enter or leave).
fn disc_mass(dir: &Path) -> f64 {
    let mut vtus: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtu"))
        .collect();
    vtus.sort();
    let s = dem2d_output::read_snapshot(vtus.last().unwrap()).unwrap();
    assert_eq!(s.mass.len(), 60);
    s.mass.iter().sum()
}

/// An attribute `name="..."` of the first tag that has it, as numbers.
fn attr(xml: &str, name: &str) -> Vec<f64> {
    let key = format!(" {name}=\"");
    let start = xml.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
    let end = start + xml[start..].find('"').unwrap();
    xml[start..end]
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect()
}

/// Σρ dx dy of a frame from its y profile: Σ_rows ρ̄(y) dy × (nx dx), ρ̄ the mean along x
/// over the width averaged across, which the profile's first line states: the region the
/// discs occupy, `(integral across the grid / W m)`.
fn mass_from_profile(vti: &Path, csv: &Path) -> f64 {
    let xml = String::from_utf8_lossy(&std::fs::read(vti).unwrap()).into_owned();
    let spacing = attr(&xml, "Spacing");
    let t = std::fs::read_to_string(csv).unwrap();
    let mut lines = t.lines();
    let comment = lines.next().unwrap();
    let width: f64 = comment
        .split("integral across the grid / ")
        .nth(1)
        .unwrap_or_else(|| panic!("no width in {comment}"))
        .trim_end_matches(" m)")
        .parse()
        .unwrap();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "density").unwrap();
    let sum: f64 = lines
        .map(|l| l.split(',').nth(col).unwrap().parse::<f64>().unwrap())
        .sum();
    sum * spacing[1] * width
}

#[test]
fn fields_on_a_finished_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run(&dir, &[]);
    let mass = disc_mass(&dir);
    // 60 discs of R = 4 mm, ρ = 2500 kg/m³, t = 2R: m = ρπR²·2R each.
    let expected = 60.0 * 2500.0 * std::f64::consts::PI * 0.004f64.powi(2) * 0.008;
    assert!(
        (mass - expected).abs() < 1e-12 * expected,
        "{mass} vs {expected}"
    );

    // Lucy, w = the mean diameter (the default), one frame of all three snapshots.
    let o = dem2d(&[
        "fields",
        dir.to_str().unwrap(),
        "--kernel",
        "lucy",
        "--window",
        "all",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(stdout.contains("3 snapshots, 1 frames"), "{stdout}");
    assert!(stdout.contains("lucy kernel, w = 8.0000 mm"), "{stdout}");
    let worst: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("mass on grid vs disc mass: largest relative difference "))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!(worst < 1e-5, "mass on grid vs discs: {worst}");
    let f = dir.join("fields");
    for name in [
        "fields_000000.vti",
        "fields.pvd",
        "profile_y.csv",
        "profile_y_000000.csv",
        "pressure_000000.png",
        "velocity_000000.png",
    ] {
        assert!(f.join(name).is_file(), "missing {name}\n{stdout}");
        assert!(stdout.contains(&format!("wrote {}", f.join(name).display())));
    }
    let on_grid = mass_from_profile(&f.join("fields_000000.vti"), &f.join("profile_y.csv"));
    let rel = (on_grid - mass) / mass;
    assert!(
        rel.abs() < 1e-5,
        "Σρ dA = {on_grid} kg vs {mass} kg ({rel:e})"
    );
    let png = std::fs::read(f.join("pressure_000000.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");

    // Every snapshot its own frame, no maps, no profiles, another folder.
    let out2 = tmp.path().join("f2");
    let o = dem2d(&[
        "fields",
        dir.to_str().unwrap(),
        "--width",
        "0.005",
        "--spacing",
        "0.002",
        "--profile",
        "none",
        "--no-maps",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("3 snapshots, 3 frames"));
    for k in 0..3 {
        assert!(out2.join(format!("fields_{k:06}.vti")).is_file());
        assert!(!out2.join(format!("pressure_{k:06}.png")).exists());
    }
    assert!(!out2.join("profile_y.csv").exists());

    // Bad options: exit 2, naming the option.
    for (args, needle) in [
        (vec!["--kernel", "cubic"], "--kernel 'cubic'"),
        (vec!["--window", "0"], "--window '0'"),
        (vec!["--profile", "z"], "--profile axis 'z'"),
        (vec!["--width", "-1"], "--width -1"),
        (vec!["--every", "0"], "--every"),
    ] {
        let mut a = vec!["fields", dir.to_str().unwrap()];
        a.extend(args);
        let o = dem2d(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}\n{}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{}",
            text(&o)
        );
    }
    let o = dem2d(&["fields", tmp.path().join("nothing").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a run folder"));
    // An output folder that cannot be created: exit 3.
    let blocked = dir.join("run.toml").join("fields");
    let o = dem2d(&[
        "fields",
        dir.to_str().unwrap(),
        "--out",
        blocked.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
}

#[test]
fn fields_during_a_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    // [fields] made by the overrides: a sample every 0.01 s (11 over 0.1 s), 3 per frame.
    run(
        &dir,
        &[
            "fields.kernel=lucy",
            "fields.width=0.006",
            "fields.interval=0.01",
            "fields.window=3",
        ],
    );
    let f = dir.join("fields");
    let mut vtis: Vec<String> = std::fs::read_dir(&f)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".vti"))
        .collect();
    vtis.sort();
    assert_eq!(
        vtis,
        [
            "fields_000000.vti",
            "fields_000001.vti",
            "fields_000002.vti",
            "fields_000003.vti"
        ]
    );
    let pvd = std::fs::read_to_string(f.join("fields.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4, "{pvd}");
    for k in 0..4 {
        assert!(f.join(format!("profile_y_{k:06}.csv")).is_file());
    }
    // Mass on the grid (the run-averaged profile) against the discs'.
    let mass = disc_mass(&dir);
    let on_grid = mass_from_profile(&f.join("fields_000000.vti"), &f.join("profile_y.csv"));
    let rel = (on_grid - mass) / mass;
    assert!(
        rel.abs() < 1e-5,
        "Σρ dA = {on_grid} kg vs {mass} kg ({rel:e})"
    );
    // The resolved section is in run.toml, defaults filled in.
    let resolved = std::fs::read_to_string(dir.join("run.toml")).unwrap();
    for line in [
        "[fields]",
        "enabled = true",
        "kernel = \"lucy\"",
        "width = 0.006",
        "spacing = 0.003",
        "window = 3",
        "profile = \"y\"",
    ] {
        assert!(resolved.contains(line), "{line} not in\n{resolved}");
    }

    // enabled = false: no fields folder.
    let off = tmp.path().join("off");
    run(&off, &["fields.enabled=false"]);
    assert!(!off.join("fields").exists());
}

#[test]
fn bad_fields_keys_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(settled()).unwrap();
    // (what follows `[fields]` at the end of the file, the key, part of the message)
    let lines = base.lines().count();
    let cases = [
        (
            "window = 0",
            "fields.window",
            "allowed: a whole number of samples ≥ 1",
        ),
        ("width = -0.01", "fields.width", "is not > 0"),
        (
            "spacing = 0.02",
            "fields.spacing",
            "larger than the kernel width",
        ),
        ("spacing = 1e-7", "fields.spacing", "nodes"),
        (
            "interval = 0.0",
            "fields.interval",
            "allowed: a finite number > 0 (s)",
        ),
        (
            "kernel = \"cubic\"",
            "fields.kernel",
            "allowed: `gaussian`, `lucy`",
        ),
        (
            "profile = \"z\"",
            "fields.profile",
            "allowed: `y`, `x`, `none`",
        ),
        (
            "region = [[0.0, 0.0], [0.0, 0.1]]",
            "fields.region",
            "has no area",
        ),
        ("grid = 0.001", "fields.grid", "unknown key `grid`"),
    ];
    for (i, (entry, key, needle)) in cases.iter().enumerate() {
        let path = tmp.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, format!("{base}\n[fields]\n{entry}\n")).unwrap();
        for cmd in ["check", "run"] {
            let out = tmp.path().join(format!("out{i}"));
            let o = if cmd == "check" {
                dem2d(&[cmd, path.to_str().unwrap()])
            } else {
                dem2d(&[cmd, path.to_str().unwrap(), "--out", out.to_str().unwrap()])
            };
            assert_eq!(o.status.code(), Some(2), "{entry}\n{}", text(&o));
            let err = String::from_utf8_lossy(&o.stderr);
            let at = format!("bad{i}.toml:{}:", lines + 3);
            assert!(err.contains(&at), "{entry}: expected {at}\n{err}");
            assert!(err.contains(&format!("`{key}`")), "{entry}\n{err}");
            assert!(err.contains(needle), "{entry}: expected {needle}\n{err}");
        }
    }
    // The same through --set names the override.
    let o = dem2d(&["check", &settled(), "--set", "fields.window=0"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("(--set fields.window=0): `fields.window`"),
        "{err}"
    );
}

/// `dem2d render DIR --fields` draws the coarse-grained maps of the rendered snapshots into
/// DIR/frames/fields: one pressure and one velocity map per snapshot, each a PNG.
#[test]
fn render_draws_field_maps() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run(&dir, &[]);
    let o = dem2d(&["render", dir.to_str().unwrap(), "--fields", "--gif"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let maps: Vec<&str> = out
        .lines()
        .filter(|l| l.contains("/frames/fields/pressure_"))
        .collect();
    let snapshots = dem2d_output::read_pvd(&dir.join("particles.pvd"))
        .unwrap()
        .len();
    assert_eq!(maps.len(), snapshots, "{out}");
    for l in maps {
        let path = l.trim_start_matches("wrote ");
        let img = std::fs::read(path).unwrap();
        assert_eq!(&img[1..4], b"PNG", "{path}");
    }
}

/// Every file under `dir` with its bytes, sorted by path.
fn contents(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect();
    v.sort();
    v
}

/// A run's `[fields]` output survives `render --fields`, which draws only the snapshots that
/// `--times` picks, into the render's own folder.
#[test]
fn render_fields_leaves_the_runs_fields_and_honours_times() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run(&dir, &["fields.interval=0.01", "fields.window=5"]);
    let fields = dir.join("fields");
    let before = contents(&fields);
    assert!(
        before.iter().any(|(p, _)| p.ends_with("fields_000001.vti")),
        "the run wrote its fields: {before:?}"
    );
    let o = dem2d(&[
        "render",
        dir.to_str().unwrap(),
        "--fields",
        "--times",
        "0,0.1",
        "--gif",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let after = contents(&fields);
    assert_eq!(
        before.iter().map(|f| &f.0).collect::<Vec<_>>(),
        after.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert!(before == after, "DIR/fields changed");
    let maps = dir.join("frames").join("fields");
    let mut names: Vec<String> = contents(&maps)
        .into_iter()
        .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "pressure_000000.png",
            "pressure_000001.png",
            "velocity_000000.png",
            "velocity_000001.png"
        ]
    );
    // the two frames are the first and the last of the run's three snapshots
    let pvd = std::fs::read_to_string(maps.join("fields.pvd")).unwrap();
    let times = dem2d_output::read_pvd(&dir.join("particles.pvd")).unwrap();
    assert_eq!(times.len(), 3);
    assert_eq!(pvd.matches("<DataSet").count(), 2, "{pvd}");
    for t in [times[0].0, times[2].0] {
        assert!(pvd.contains(&format!("timestep=\"{t:e}\"")), "{t}: {pvd}");
    }
}

/// `dem2d fields` refuses a grid too big for the machine before allocating it, with the
/// estimate and the options that reduce it, and writes nothing.
#[test]
fn fields_refuses_an_oversized_grid() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run(&dir, &[]);
    let out = tmp.path().join("huge");
    let t = std::time::Instant::now();
    let o = dem2d(&[
        "fields",
        dir.to_str().unwrap(),
        "--spacing",
        "1e-6",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{:.2} s: {err}", t.elapsed().as_secs_f64());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(err.contains("memory ≈") && err.contains("disk ≈"), "{err}");
    assert!(
        err.contains("--spacing") && err.contains("--force"),
        "{err}"
    );
    assert!(!out.exists());
}
