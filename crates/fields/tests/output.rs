//! Writers: the `.vti` (appended raw and ascii) reads back, the `.pvd` lists the frames, the
//! CSV profile has its columns, and `run_on_snapshots` writes the expected files.

mod common;

use common::*;
use dem2d_fields::*;
use std::path::PathBuf;

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sample(t: f64, seed: u64) -> Snapshot {
    let mut s = random_discs(80, Vec2::ZERO, Vec2::new(0.08, 0.05), None, seed);
    s.time = t;
    s.contacts.push(CgContact {
        i: 0,
        partner: CgPartner::Disc(1),
        force: Vec2::new(0.1, -0.2),
    });
    s
}

fn config() -> CgConfig {
    CgConfig::new(
        Grid::covering(Vec2::new(-0.01, -0.01), Vec2::new(0.09, 0.06), 0.004),
        Kernel::Gaussian,
        0.004,
    )
}

/// Reads the appended raw array called `name` back from a `.vti`.
fn read_appended(bytes: &[u8], name: &str) -> Vec<f64> {
    let text = String::from_utf8_lossy(bytes);
    let tag = format!("Name=\"{name}\"");
    let at = text.find(&tag).unwrap();
    let rest = &text[at..];
    let off_at = rest.find("offset=\"").unwrap() + 8;
    let offset: usize = rest[off_at..rest[off_at..].find('"').unwrap() + off_at]
        .parse()
        .unwrap();
    let start = bytes.windows(4).position(|w| w == b"   _").unwrap() + 4 + offset;
    let len = u64::from_le_bytes(bytes[start..start + 8].try_into().unwrap()) as usize;
    bytes[start + 8..start + 8 + len]
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn vti_appended_raw_reads_back() {
    let s = sample(0.5, 1);
    let f = Coarse::from_input(&s.input(), &config()).unwrap();
    let bytes = vti_bytes(&f, Encoding::AppendedRaw);
    assert_eq!(read_appended(&bytes, "density"), f.density);
    let v = read_appended(&bytes, "velocity");
    assert_eq!(v.len(), 3 * f.grid.len());
    assert_eq!(v[3 * 7 + 1], f.velocity[7].y);
    let st = read_appended(&bytes, "stress");
    let total = f.stress();
    assert_eq!(st[9 * 11 + 3], total[11][2]);
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.contains(&format!(
        "WholeExtent=\"0 {} 0 {} 0 0\"",
        f.grid.nx - 1,
        f.grid.ny - 1
    )));
    assert!(text.ends_with("</VTKFile>\n"));
}

#[test]
fn vti_ascii_holds_every_value() {
    let s = sample(0.5, 2);
    let f = Coarse::from_input(&s.input(), &config()).unwrap();
    let text = String::from_utf8(vti_bytes(&f, Encoding::Ascii)).unwrap();
    let at = text.find("Name=\"density\"").unwrap();
    let body = &text[text[at..].find('>').unwrap() + at + 1..];
    let body = &body[..body.find("</DataArray>").unwrap()];
    let vals: Vec<f64> = body
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(vals, f.density);
}

#[test]
fn run_on_snapshots_writes_frames_series_and_profiles() {
    let dir = out_dir("run");
    let snaps: Vec<Snapshot> = (0..5).map(|k| sample(0.1 * k as f64, 10 + k)).collect();
    let cfg = RunConfig::new(config(), 2);
    let summary = run_on_snapshots(
        snaps
            .clone()
            .into_iter()
            .map(Ok::<_, std::convert::Infallible>),
        &cfg,
        &dir,
    )
    .unwrap();
    assert_eq!(summary.samples, 5);
    assert_eq!(summary.frames, 3);
    for name in [
        "fields_000000.vti",
        "fields_000002.vti",
        "fields.pvd",
        "profile_y_000001.csv",
        "profile_y.csv",
    ] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    let pvd = std::fs::read_to_string(dir.join("fields.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3);
    assert!(pvd.contains("file=\"fields_000001.vti\""));
    // Frame 1 averages samples 2 and 3.
    let mut avg = TimeAverage::new();
    for s in &snaps[2..4] {
        avg.add(&Coarse::from_input(&s.input(), &cfg.cg).unwrap())
            .unwrap();
    }
    let want = avg.mean().unwrap();
    let bytes = std::fs::read(dir.join("fields_000001.vti")).unwrap();
    let got = read_appended(&bytes, "density");
    for (a, b) in got.iter().zip(&want.density) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0));
    }
    // The run-averaged profile: header and one row per grid row.
    let csv = std::fs::read_to_string(dir.join("profile_y.csv")).unwrap();
    let mut lines = csv.lines();
    let comment = lines.next().unwrap();
    assert_eq!(
        comment,
        "# profile in y: averaged along x over every node of the grid"
    );
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("y,number_density,density,area_fraction,vx,vy,sxx,sxy,syx,syy,pressure")
    );
    assert!(header.ends_with("temperature,coordination"));
    assert_eq!(lines.count(), cfg.cg.grid.ny);
}

#[test]
fn snapshot_errors_stop_the_run() {
    let dir = out_dir("err");
    let items: Vec<Result<Snapshot, std::io::Error>> = vec![
        Ok(sample(0.0, 1)),
        Err(std::io::Error::other("truncated file")),
    ];
    let err = run_on_snapshots(items, &RunConfig::new(config(), 1), &dir).unwrap_err();
    assert!(matches!(err, CgError::Snapshot(_)));
    assert!(err.to_string().contains("truncated file"));
}

#[test]
fn profile_averages_rows() {
    let s = sample(0.0, 4);
    let f = Coarse::from_input(&s.input(), &config()).unwrap();
    let p = f.profile(Axis::Y);
    let g = f.grid;
    assert_eq!(p.coordinate.len(), g.ny);
    let j = g.ny / 2;
    let mean: f64 = (0..g.nx).map(|i| f.density[g.index(i, j)]).sum::<f64>() / g.nx as f64;
    assert!((p.fields.density[j] - mean).abs() < 1e-12 * mean);
    let px = f.profile(Axis::X);
    assert_eq!(px.coordinate.len(), g.nx);
    // Mass is conserved by the profile: ∫ρ̄ dy · width = ∫ρ dA.
    let width = g.nx as f64 * g.spacing.x;
    let m_prof: f64 = p.fields.density.iter().sum::<f64>() * g.spacing.y * width;
    assert!(rel(m_prof, f.integral(&f.density)) < 1e-12);
}

#[test]
fn occupied_profile_is_the_integral_over_the_region_width() {
    let s = sample(0.0, 4);
    let f = Coarse::from_input(&s.input(), &config()).unwrap();
    let g = f.grid;
    let (from, to) = (
        g.origin.x + 2.0 * g.spacing.x,
        g.origin.x + 5.5 * g.spacing.x,
    );
    let p = f.profile_across(Axis::Y, Across::Occupied { from, to });
    let j = g.ny / 2;
    let sum: f64 = (0..g.nx).map(|i| f.density[g.index(i, j)]).sum();
    let want = sum * g.spacing.x / (to - from);
    assert!(rel(p.fields.density[j], want) < 1e-12);
    // the mass per height times the region's width is the mass on the grid
    let m_prof: f64 = p.fields.density.iter().sum::<f64>() * g.spacing.y * (to - from);
    assert!(rel(m_prof, f.integral(&f.density)) < 1e-12);
    // nodes in a band: their plain mean
    let q = f.profile_across(Axis::Y, Across::Nodes { from, to });
    let mean: f64 = (2..=5).map(|i| f.density[g.index(i, j)]).sum::<f64>() / 4.0;
    assert!(rel(q.fields.density[j], mean) < 1e-12);
    let head = profile_csv(&p);
    assert!(
        head.starts_with("# profile in y: averaged along x over the region the discs occupy"),
        "{head}"
    );
}
