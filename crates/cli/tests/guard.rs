//! Nothing of a run is overwritten without being asked: a new run into a folder holding a run
//! is refused (exit 2) unless `--force`; `--resume --set time.end=T` with T before the newest
//! checkpoint is refused with the checkpoint's time.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

fn dem2d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .output()
        .expect("run dem2d")
}

fn smoke() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/smoke.toml")
        .display()
        .to_string()
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Every file under `dir` with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn a_second_run_into_a_run_folder_is_refused_unless_forced() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let d = dir.to_str().unwrap();
    let s = smoke();
    let args = [
        "run",
        s.as_str(),
        "--out",
        d,
        "--quiet",
        "--set",
        "time.end=0.05",
        "--set",
        "output.checkpoint_interval=0.02",
    ];
    let o = dem2d(&args);
    assert!(o.status.success(), "{}", text(&o));
    let before = files(&dir);
    assert!(
        before.keys().any(|k| k.starts_with("checkpoints")),
        "{before:?}"
    );

    let o = dem2d(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(d) && e.contains("holds a run") && e.contains("run.toml"),
        "{e}"
    );
    assert!(e.contains("checkpoints") && e.contains("--force"), "{e}");
    assert!(o.stdout.is_empty(), "{}", text(&o));
    assert_eq!(files(&dir), before, "a refused run changed the folder");

    // --force overwrites: a shorter run leaves fewer rows and its own checkpoints.
    let mut forced = args.to_vec();
    forced.extend_from_slice(&["--force", "--set", "time.end=0.03"]);
    let o = dem2d(&forced);
    assert!(o.status.success(), "{}", text(&o));
    let after = files(&dir);
    assert_ne!(after["timeseries.csv"], before["timeseries.csv"]);
    let toml = String::from_utf8(after["run.toml"].clone()).unwrap();
    assert!(toml.contains("end = 0.03"), "{toml}");

    // A folder with only other files in it is not a run: no --force needed.
    let other = root.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let o = dem2d(&[
        "run",
        s.as_str(),
        "--out",
        other.to_str().unwrap(),
        "--quiet",
        "--set",
        "time.end=0.01",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(other.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn resume_to_an_end_before_the_newest_checkpoint_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let d = dir.to_str().unwrap();
    let s = smoke();
    let o = dem2d(&[
        "run",
        s.as_str(),
        "--out",
        d,
        "--quiet",
        "--set",
        "time.end=0.06",
        "--set",
        "output.checkpoint_interval=0.02",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let before = files(&dir);
    let newest = dem2d_checkpoint::list_checkpoints(&dir.join("checkpoints"))
        .unwrap()
        .pop()
        .unwrap();
    let world = dem2d_checkpoint::load_world(&newest.1, 1).unwrap();
    let t_ck = world.time();
    assert!(t_ck >= 0.06, "{t_ck}");

    let o = dem2d(&["run", "--resume", d, "--set", "time.end=0.03", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains(&format!("t = {t_ck} s")), "{e}");
    assert!(
        e.contains("time.end=0.03") && e.contains("later than the new end"),
        "{e}"
    );
    assert_eq!(files(&dir), before, "a refused resume changed the folder");

    // The same end as the run's (its end checkpoint is one record step past it) is accepted,
    // and so is a later one.
    let o = dem2d(&["run", "--resume", d, "--set", "time.end=0.06", "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = dem2d(&["run", "--resume", d, "--set", "time.end=0.08", "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
}
