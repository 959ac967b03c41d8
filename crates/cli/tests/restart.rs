//! Long runs that survive, through the built `dem2d` binary: checkpoints and
//! `--resume` (bit-identical to a run that never stopped), the `state-hash:` line, SIGTERM,
//! SIGKILL at random instants, unwritable and full output folders, blow-up diagnosis.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn dem2d(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .output()
        .expect("run dem2d")
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dem2d"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn dem2d")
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
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The `state-hash: <16 hex>` line of a run's stdout.
fn state_hash(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("state-hash: "))
        .unwrap_or_else(|| panic!("no state-hash line\n{}", text(o)));
    assert_eq!(line.len(), 16, "{line}");
    assert!(line.bytes().all(|b| b.is_ascii_hexdigit()), "{line}");
    line.to_string()
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Asserts two run folders hold the same time series (row by row), collections and snapshots.
fn assert_same_outputs(a: &Path, b: &Path) {
    let ta = String::from_utf8(read(&a.join("timeseries.csv"))).unwrap();
    let tb = String::from_utf8(read(&b.join("timeseries.csv"))).unwrap();
    let (la, lb): (Vec<&str>, Vec<&str>) = (ta.lines().collect(), tb.lines().collect());
    for (k, (x, y)) in la.iter().zip(&lb).enumerate() {
        assert_eq!(x, y, "timeseries.csv line {} differs", k + 1);
    }
    assert_eq!(la.len(), lb.len(), "timeseries.csv: row counts differ");
    for pvd in ["particles.pvd", "contacts.pvd"] {
        assert_eq!(read(&a.join(pvd)), read(&b.join(pvd)), "{pvd} differs");
        for (_, f) in dem2d_output::read_pvd(&a.join(pvd)).unwrap() {
            let name = f.file_name().unwrap();
            assert_eq!(read(&f), read(&b.join(name)), "{name:?} differs");
        }
    }
}

fn smoke_run(dir: &Path, extra: &[&str]) -> Output {
    let s = scenario("smoke.toml");
    let mut args = vec!["run", s.as_str(), "--out", p(dir), "--quiet"];
    args.extend_from_slice(extra);
    dem2d(&args)
}

#[test]
fn resumed_run_is_bit_identical_to_a_straight_one() {
    // smoke.toml: 60 discs settling in a box (contacts with friction history) while a source
    // inserts discs (its generator's state crosses the checkpoint). T = 0.1 s, 2T = 0.2 s.
    let root = tempfile::tempdir().unwrap();
    let straight = root.path().join("straight");
    let o = smoke_run(&straight, &["--set", "output.checkpoint_interval=0.1"]);
    assert!(o.status.success(), "{}", text(&o));
    let hash = state_hash(&o);

    // Run to T, then extend to 2T from the checkpoint written at the end.
    let ext = root.path().join("extended");
    let o = smoke_run(
        &ext,
        &[
            "--set",
            "output.checkpoint_interval=0.1",
            "--set",
            "time.end=0.1",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_ne!(state_hash(&o), hash);
    let s = dem2d_output::read_timeseries(&ext.join("timeseries.csv")).unwrap();
    let inserted_at_t = s.1.last().unwrap()[2];
    let first_hash = state_hash(&o);
    let o = dem2d(&[
        "run",
        "--resume",
        p(&ext),
        "--set",
        "time.end=0.2",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(state_hash(&o), hash, "{}", text(&o));
    assert_same_outputs(&straight, &ext);
    // The run was meaningful: discs inserted after T, contacts across T.
    let (h, rows) = dem2d_output::read_timeseries(&straight.join("timeseries.csv")).unwrap();
    let c = h.iter().position(|x| x == "contacts").unwrap();
    assert!(rows.last().unwrap()[2] > inserted_at_t);
    assert!(rows.iter().all(|r| r[0] < 0.09 || r[c] > 0.0));
    // run.toml now says the new end, so that a second resume continues to 0.2 s.
    let toml = String::from_utf8(read(&ext.join("run.toml"))).unwrap();
    assert!(toml.contains("end = 0.2"), "{toml}");
    assert_ne!(first_hash, hash);

    // A run that died after T (here: its newest checkpoint and a partial row removed by
    // hand, later rows and frames left behind) resumes from T, drops what followed T and
    // ends identical again.
    let crashed = root.path().join("crashed");
    let o = smoke_run(
        &crashed,
        &[
            "--set",
            "output.checkpoint_interval=0.1",
            "--set",
            "output.checkpoint_keep=5",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let cks = dem2d_checkpoint::list_checkpoints(&crashed.join("checkpoints")).unwrap();
    assert!(cks.len() >= 2, "{cks:?}");
    for (_, ck) in &cks[1..] {
        std::fs::remove_file(ck).unwrap();
    }
    let csv = crashed.join("timeseries.csv");
    let mut t = read(&csv);
    t.extend_from_slice(b"0.21,99");
    std::fs::write(&csv, t).unwrap();
    std::fs::write(crashed.join(".particles_000007.vtu.tmp"), b"<VTKFi").unwrap();
    let o = dem2d(&["run", "--resume", p(&crashed), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(state_hash(&o), hash);
    assert_same_outputs(&straight, &crashed);
    assert!(!crashed.join(".particles_000007.vtu.tmp").exists());
}

/// The newest checkpoint of a run folder, decoded, with the thread count cleared.
fn final_state(dir: &Path) -> dem2d_engine::WorldState {
    let ck = dem2d_checkpoint::latest_checkpoint(&dir.join("checkpoints"))
        .unwrap()
        .unwrap_or_else(|| panic!("no checkpoint in {}", dir.display()));
    let mut s = dem2d_checkpoint::read_checkpoint(&ck).unwrap();
    s.params.threads = 0;
    s
}

#[test]
fn resumed_run_with_contact_models_is_bit_identical_to_a_straight_one() {
    // tests/data/hertz_jkr.toml: Hertz–Mindlin, EPSD rolling resistance, restitutions, and JKR
    // between two of its materials through [[interactions]]. T = 0.1 s, 2T = 0.2 s.
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hertz_jkr.toml");
    let run = |dir: &Path, extra: &[&str]| {
        let mut args = vec!["run", p(&data), "--out", p(dir), "--quiet"];
        args.extend_from_slice(&["--set", "output.checkpoint_interval=0.1"]);
        args.extend_from_slice(extra);
        dem2d(&args)
    };
    let root = tempfile::tempdir().unwrap();
    let straight = root.path().join("straight");
    let o = run(&straight, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let hash = state_hash(&o);
    let ext = root.path().join("extended");
    let o = run(&ext, &["--set", "time.end=0.1"]);
    assert!(o.status.success(), "{}", text(&o));
    let at_t = final_state(&ext);
    // History slots cross T: Mindlin radii, rolling springs and JKR bonds.
    let used = |slot: usize| {
        at_t.pairs
            .model
            .iter()
            .filter(|h| h.slots[slot] != 0.0)
            .count()
    };
    assert!(
        used(0) > 10 && used(1) > 10 && used(2) > 0,
        "slots in use at T: {} {} {}",
        used(0),
        used(1),
        used(2)
    );
    let o = dem2d(&[
        "run",
        "--resume",
        p(&ext),
        "--set",
        "time.end=0.2",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(state_hash(&o), hash, "{}", text(&o));
    assert_same_outputs(&straight, &ext);
    // Every history slot of every contact, through the final checkpoints.
    let (a, b) = (final_state(&straight), final_state(&ext));
    assert_eq!(
        dem2d_checkpoint::encode_state(&a),
        dem2d_checkpoint::encode_state(&b),
        "the final states differ"
    );
    assert!(!a.pairs.model.is_empty() && a.pairs.model == b.pairs.model);
    assert_eq!(a.wall_contacts.model, b.wall_contacts.model);
}

#[test]
fn resume_refuses_what_it_cannot_do() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let o = smoke_run(&dir, &["--set", "time.end=0.01"]);
    assert!(o.status.success(), "{}", text(&o));
    // No checkpoint_interval, not interrupted: nothing to resume from.
    let o = dem2d(&["run", "--resume", p(&dir)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no checkpoint to resume from"),
        "{}",
        text(&o)
    );
    // Only time.end may be overridden.
    let o = dem2d(&["run", "--resume", p(&dir), "--set", "materials[0].k_n=1e6"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("only `--set time.end=…` may be given"),
        "{}",
        text(&o)
    );
    // Not a run folder.
    let o = dem2d(&["run", "--resume", p(root.path())]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a dem2d run folder"));
    // A scenario and --resume exclude each other.
    let o = dem2d(&["run", &scenario("smoke.toml"), "--resume", p(&dir)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // A corrupted newest checkpoint is reported and an older one used (a new run into the
    // folder of the first one: --force).
    let o = smoke_run(
        &dir,
        &[
            "--force",
            "--set",
            "time.end=0.04",
            "--set",
            "output.checkpoint_interval=0.02",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let hash = state_hash(&o);
    let cks = dem2d_checkpoint::list_checkpoints(&dir.join("checkpoints")).unwrap();
    let newest = &cks.last().unwrap().1;
    let mut bytes = read(newest);
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    std::fs::write(newest, bytes).unwrap();
    let o = dem2d(&["run", "--resume", p(&dir), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("corrupted checkpoint") && e.contains("older"),
        "{e}"
    );
    assert_eq!(state_hash(&o), hash);
}

/// Every file a run left in `dir` parses: the time series, the collections and every data
/// set they list, every snapshot and contacts file, the walls, run.toml, the checkpoints.
/// Temporary files of writes in progress (`.NAME.tmp`) are the only other names allowed.
fn assert_every_file_parses(dir: &Path) {
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let ctx = || format!("{}", path.display());
        if name.starts_with('.') {
            assert!(name.ends_with(".tmp"), "stray file {}", ctx());
            continue;
        }
        seen += 1;
        match name.as_str() {
            "checkpoints" => {
                for (_, ck) in dem2d_checkpoint::list_checkpoints(&path).unwrap() {
                    dem2d_checkpoint::read_checkpoint(&ck).unwrap();
                }
            }
            "timeseries.csv" => {
                dem2d_output::read_timeseries(&path).unwrap();
            }
            "run.toml" => {
                dem2d_scenario::load(&path, &[]).unwrap();
            }
            "walls.vtp" => {
                dem2d_output::read_walls(&path).unwrap();
            }
            n if n.ends_with(".pvd") => {
                for (_, f) in dem2d_output::read_pvd(&path).unwrap() {
                    if n == "particles.pvd" {
                        dem2d_output::read_snapshot(&f).unwrap_or_else(|e| panic!("{e}"));
                    } else {
                        dem2d_output::read_contacts(&f).unwrap_or_else(|e| panic!("{e}"));
                    }
                }
            }
            n if n.ends_with(".vtu") => {
                dem2d_output::read_snapshot(&path).unwrap_or_else(|e| panic!("{e}"));
            }
            n if n.starts_with("contacts_") => {
                dem2d_output::read_contacts(&path).unwrap_or_else(|e| panic!("{e}"));
            }
            n if n.ends_with(".png") => {
                let b = read(&path);
                assert!(b.starts_with(b"\x89PNG"), "{}", ctx());
            }
            _ => panic!("unexpected file {}", ctx()),
        }
    }
    assert!(seen > 0, "{} is empty", dir.display());
}

/// Waits up to `limit` for `child`; kills it on time-out.
fn wait(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stdout = Vec::new();
            let mut stderr = Vec::new();
            child
                .stdout
                .take()
                .unwrap()
                .read_to_end(&mut stdout)
                .unwrap();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_end(&mut stderr)
                .unwrap();
            return Output {
                status,
                stdout,
                stderr,
            };
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("dem2d did not stop within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(ok.success(), "kill {sig} failed");
}

/// Rows in the time series so far.
fn rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("timeseries.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn sigterm_stops_cleanly_and_the_run_resumes() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let s = scenario("smoke.toml");
    let args = [
        "run",
        s.as_str(),
        "--out",
        p(&dir),
        "--set",
        "time.end=3",
        "--set",
        "output.interval=0.01",
    ];
    let child = spawn(&args);
    let start = Instant::now();
    while rows(&dir) < 5 {
        assert!(start.elapsed() < Duration::from_secs(60), "no rows");
        std::thread::sleep(Duration::from_millis(5));
    }
    signal(&child, "-TERM");
    let o = wait(child, Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(&format!("dem2d run --resume {}", dir.display())),
        "{e}"
    );
    state_hash(&o);
    assert_every_file_parses(&dir);
    let cks = dem2d_checkpoint::list_checkpoints(&dir.join("checkpoints")).unwrap();
    assert_eq!(cks.len(), 1, "{e}");
    assert!(
        dir.join("energy.png").exists(),
        "outputs closed: plots written"
    );
    let (_, rows_at_stop) = dem2d_output::read_timeseries(&dir.join("timeseries.csv")).unwrap();
    assert!(rows_at_stop.last().unwrap()[0] < 3.0, "stopped early");

    // Resumed to an end shortly after the stop, it matches a straight run to that end.
    let end = format!("time.end={}", rows_at_stop.last().unwrap()[0] + 0.05);
    let o = dem2d(&["run", "--resume", p(&dir), "--set", &end, "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    let hash = state_hash(&o);
    let straight = root.path().join("straight");
    let o = dem2d(&[
        "run",
        s.as_str(),
        "--out",
        p(&straight),
        "--quiet",
        "--set",
        &end,
        "--set",
        "output.interval=0.01",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(state_hash(&o), hash);
    assert_same_outputs(&straight, &dir);
}

#[test]
fn a_second_interrupt_exits_at_once() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let s = scenario("smoke.toml");
    // Two interrupts in a row: the process exits with 130 whether the second one arrives
    // before the run stopped on the first or not, and leaves readable files.
    let child = spawn(&["run", s.as_str(), "--out", p(&dir), "--set", "time.end=3"]);
    let start = Instant::now();
    while rows(&dir) < 2 {
        assert!(start.elapsed() < Duration::from_secs(60), "no rows");
        std::thread::sleep(Duration::from_millis(5));
    }
    signal(&child, "-INT");
    signal(&child, "-INT");
    let o = wait(child, Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert_every_file_parses(&dir);
}

/// A small deterministic generator (SplitMix64) for the kill instants.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

#[test]
fn sigkill_at_random_instants_leaves_every_file_readable() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let s = scenario("smoke.toml");
    let common = [
        "--quiet",
        "--set",
        "time.end=0.4",
        "--set",
        "output.interval=0.005",
        "--set",
        "output.checkpoint_interval=0.01",
    ];
    // The run that is never killed, first: its duration sets the kill instants (a fixed range
    // of delays would, on a fast machine, land after most runs had finished).
    let straight = root.path().join("straight");
    let mut a = vec!["run", s.as_str(), "--out", p(&straight)];
    a.extend_from_slice(&common);
    let started = std::time::Instant::now();
    let o2 = dem2d(&a);
    let duration_ms = started.elapsed().as_millis() as u64;
    assert!(o2.status.success(), "{}", text(&o2));
    let mut rng = Rng(5);
    let mut resumed = 0;
    for _ in 0..6 {
        let has_checkpoint = dem2d_checkpoint::latest_checkpoint(&dir.join("checkpoints"))
            .ok()
            .flatten()
            .is_some();
        let args: Vec<&str> = if has_checkpoint {
            resumed += 1;
            vec!["run", "--resume", p(&dir), "--quiet"]
        } else {
            // A kill before the first checkpoint leaves a run without one: start it again.
            let mut a = vec!["run", s.as_str(), "--out", p(&dir), "--force"];
            a.extend_from_slice(&common);
            a
        };
        let child = spawn(&args);
        // Anywhere from 5 % to 95 % of a whole run's duration.
        let delay = (duration_ms / 20 + rng.next() % (duration_ms * 9 / 10).max(1)).max(1);
        std::thread::sleep(Duration::from_millis(delay));
        signal(&child, "-KILL");
        let o = wait(child, Duration::from_secs(60));
        eprintln!(
            "killed after {delay} ms ({}): {} rows",
            if has_checkpoint { "resumed" } else { "fresh" },
            rows(&dir)
        );
        if o.status.success() {
            // It finished before the kill: start again for the next instant.
            std::fs::remove_dir_all(&dir).unwrap();
            continue;
        }
        if dir.exists() {
            assert_every_file_parses(&dir);
        }
    }
    assert!(resumed > 0, "no kill left a checkpoint");
    // Finish the run and compare it with one that was never killed.
    let o = if dem2d_checkpoint::latest_checkpoint(&dir.join("checkpoints"))
        .ok()
        .flatten()
        .is_some()
    {
        dem2d(&["run", "--resume", p(&dir), "--quiet"])
    } else {
        let mut a = vec!["run", s.as_str(), "--out", p(&dir), "--force"];
        a.extend_from_slice(&common);
        dem2d(&a)
    };
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(state_hash(&o), state_hash(&o2));
    assert_same_outputs(&straight, &dir);
    assert_every_file_parses(&dir);
}

#[test]
fn unwritable_output_folder_exits_3_naming_it() {
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("a_file");
    std::fs::write(&file, b"not a folder").unwrap();
    let dir = file.join("run");
    let o = smoke_run(&dir, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains(p(&dir)), "{e}");
    assert!(e.contains("output could not be written"), "{e}");
}

/// Unmounts the tmpfs when dropped.
struct Mount(PathBuf);

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn full_disk_stops_the_run_cleanly() {
    let root = tempfile::tempdir().unwrap();
    let mnt = root.path().join("tiny");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", p(&mnt)])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    }
    let _guard = Mount(mnt.clone());
    let dir = mnt.join("run");
    // The estimate at the start refuses a run that cannot fit (exit 2, nothing written) ...
    let o = smoke_run(&dir, &["--set", "output.checkpoint_interval=0.05"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("of disk") && e.contains("--force"), "{e}");
    assert!(!dir.join("timeseries.csv").exists());
    // ... and with --force the disk fills during the run, which stops cleanly.
    let o = smoke_run(
        &dir,
        &["--set", "output.checkpoint_interval=0.05", "--force"],
    );
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("No space left on device"), "{e}");
    assert!(e.contains(p(&dir)), "the message names the file: {e}");
    state_hash(&o);
    // What was written before is intact.
    assert_every_file_parses(&dir);
    assert!(rows(&dir) > 0, "{e}");
}

fn blow_up(dir: &Path, toml: Option<&str>, extra: &[&str]) -> (Output, String) {
    let file = dir.join("scenario.toml");
    let s = match toml {
        Some(t) => {
            std::fs::write(&file, t).unwrap();
            file.display().to_string()
        }
        None => scenario("smoke.toml"),
    };
    let out = dir.join("run");
    let mut args = vec!["run", s.as_str(), "--out", p(&out), "--quiet"];
    args.extend_from_slice(extra);
    let o = dem2d(&args);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    (o, e)
}

#[test]
fn time_step_above_critical_is_refused_before_the_run() {
    let root = tempfile::tempdir().unwrap();
    let (o, e) = blow_up(root.path(), None, &["--set", "time.dt=1e-3"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(e.contains("Δt_critical"), "{e}");
    assert!(e.contains("`time.dt`"), "{e}");
    assert!(
        !root.path().join("run").exists(),
        "refused before writing anything"
    );
}

#[test]
fn overlap_blow_up_keeps_the_last_good_checkpoint() {
    let root = tempfile::tempdir().unwrap();
    let (o, e) = blow_up(
        root.path(),
        None,
        &[
            "--set",
            "materials[0].k_n=1",
            "--set",
            "materials[0].k_s=1",
            "--set",
            "time.dt=1e-4",
            "--set",
            "output.checkpoint_interval=0.01",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    for want in [
        "run stopped at step",
        "overlap of",
        "; disc ",
        " m. ",
        "raise k_n",
        "the last good checkpoint is",
    ] {
        assert!(e.contains(want), "no {want:?} in: {e}");
    }
    state_hash(&o);
    let dir = root.path().join("run");
    assert_every_file_parses(&dir);
    // The checkpoint is of a step before the blow-up and resumes (to the same blow-up).
    let ck = dem2d_checkpoint::latest_checkpoint(&dir.join("checkpoints"))
        .unwrap()
        .unwrap();
    assert!(e.contains(p(&ck)), "{e}");
    let o2 = dem2d(&["run", "--resume", p(&dir), "--quiet"]);
    assert_eq!(o2.status.code(), Some(1), "{}", text(&o2));
    let stop = |e: &str| e.lines().next().unwrap().to_string();
    assert_eq!(stop(&String::from_utf8_lossy(&o2.stderr)), stop(&e));
}

/// A column of 20 discs whose energy grows with nothing to supply it (the file says how).
const RISING: &str = include_str!("data/rising.toml");

#[test]
fn rising_energy_is_diagnosed() {
    let root = tempfile::tempdir().unwrap();
    let (o, e) = blow_up(root.path(), Some(RISING), &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    for want in [
        "the total energy rose by",
        "with no source of energy",
        "of Δt_critical",
        "try a safety factor of",
        "in use)",
        "the last good checkpoint is",
    ] {
        assert!(e.contains(want), "no {want:?} in: {e}");
    }
    assert_every_file_parses(&root.path().join("run"));
}
