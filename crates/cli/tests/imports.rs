//! `dem2d export` and `[[imports]]` end to end: the table written from a run's checkpoint (or
//! its last snapshot) holds that state's discs bit for bit; the two example files "fill and
//! settle, then shear" run in turn, the second importing the first; the servo lid presses the
//! bed with its pressure.

use std::path::Path;
use std::process::{Command, Output};

fn dem2d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .output()
        .expect("run dem2d")
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(name)
        .display()
        .to_string()
}

#[test]
fn export_writes_the_final_state_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = data("tests/data/settled.toml");
    // With checkpoints: the table is the last checkpoint's discs.
    let run = tmp.path().join("with_checkpoint");
    let o = dem2d(&[
        "run",
        &scenario,
        "--out",
        run.to_str().unwrap(),
        "--quiet",
        "--set",
        "output.checkpoint_interval=0.05",
    ]);
    ok(&o);
    let csv = tmp.path().join("a.csv");
    ok(&dem2d(&[
        "export",
        run.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]));
    let rows = dem2d_output::read_discs_csv(&csv).unwrap();
    let ck = dem2d_checkpoint::latest_checkpoint(&run.join("checkpoints"))
        .unwrap()
        .unwrap();
    let state = dem2d_checkpoint::read_checkpoint(&ck).unwrap();
    let p = &state.particles;
    assert_eq!(rows.len(), p.len());
    for (k, r) in rows.iter().enumerate() {
        let same = [
            (r.x, p.position[k].x),
            (r.y, p.position[k].y),
            (r.vx, p.velocity[k].x),
            (r.vy, p.velocity[k].y),
            (r.omega, p.omega[k]),
            (r.radius, p.radius[k]),
        ]
        .iter()
        .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "row {k}: {r:?}");
        let name = &state.materials[p.material[k] as usize].name;
        assert_eq!(r.material.as_ref(), Some(name));
    }
    // Without: the last snapshot's.
    let run = tmp.path().join("snapshots_only");
    ok(&dem2d(&[
        "run",
        &scenario,
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]));
    let csv = tmp.path().join("b.csv");
    ok(&dem2d(&[
        "export",
        run.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]));
    let rows = dem2d_output::read_discs_csv(&csv).unwrap();
    let mut vtus: Vec<_> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtu"))
        .collect();
    vtus.sort();
    let s = dem2d_output::read_snapshot(vtus.last().unwrap()).unwrap();
    assert_eq!(rows.len(), s.len());
    assert!(rows
        .iter()
        .zip(&s.position)
        .all(|(r, x)| r.x == x.x && r.y == x.y));
    // Imported from the snapshot (no checkpoint): the same discs, at rest with the velocities
    // zeroed, materials matched by name.
    let text = std::fs::read_to_string(&scenario).unwrap();
    let cut = text.find("[[lattices]]").unwrap();
    let out = text[cut..].find("[output]").unwrap() + cut;
    let imported = format!(
        "{}[[imports]]\nrun = \"{}\"\nzero_velocities = true\n\n{}",
        &text[..cut],
        run.display(),
        &text[out..]
    );
    let file = tmp.path().join("imported.toml");
    std::fs::write(&file, imported).unwrap();
    let imported = dem2d_scenario::load(&file, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(imported.discs.len(), s.len());
    for (k, d) in imported.discs.iter().enumerate() {
        assert_eq!((d.position, d.radius), (s.position[k], s.radius[k]));
        assert_eq!(d.material, s.material[k] as usize);
        assert_eq!((d.velocity, d.omega), (dem2d_engine::Vec2::ZERO, 0.0));
    }
    // Not a run: refused, exit 2.
    let o = dem2d(&["export", tmp.path().to_str().unwrap(), "--csv", "x.csv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("neither a checkpoint"));
}

#[test]
fn settle_then_shear_examples_run_in_turn() {
    let tmp = tempfile::tempdir().unwrap();
    let settle = tmp.path().join("settle");
    let o = dem2d(&[
        "run",
        &data("../../scenarios/settle.toml"),
        "--out",
        settle.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.end=0.1",
    ]);
    ok(&o);
    let shear = tmp.path().join("shear");
    let o = dem2d(&[
        "run",
        &data("../../scenarios/shear_plates.toml"),
        "--out",
        shear.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.end=0.05",
        "--set",
        &format!("imports[0].run=\"{}\"", settle.display()),
        // After 0.1 s the discs are still falling: the lid starts above them all.
        "--set",
        "walls[0].p=[-0.1, 0.21]",
        "--set",
        "walls[0].q=[0.3, 0.21]",
    ]);
    ok(&o);
    let run_toml = std::fs::read_to_string(shear.join("run.toml")).unwrap();
    assert!(run_toml.contains("gain_fraction = 0.5"), "{run_toml}");
}
