//! Files on disk: names, keeping the newest K, finding the newest, and clear errors when the
//! directory cannot be written or listed.

mod common;
use common::*;
use dem2d_checkpoint::*;
use std::fs;

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn keeps_the_newest_k() {
    let dir = temp_dir();
    assert_eq!(latest_checkpoint(dir.path()).unwrap(), None);
    // Files that are not checkpoints are never touched; a stale temporary file is removed.
    fs::write(dir.path().join("series.csv"), "t\n").unwrap();
    fs::write(dir.path().join("checkpoint_notes.bin"), "x").unwrap();
    fs::write(
        dir.path().join(".checkpoint_000000000001.bin.tmp-99999"),
        "half",
    )
    .unwrap();
    let mut w = world(30, 1);
    let mut written = Vec::new();
    for _ in 0..7 {
        for _ in 0..150 {
            w.step().unwrap();
        }
        written.push(write_checkpoint(dir.path(), &w, 3).unwrap());
    }
    assert_eq!(
        names(dir.path()),
        [
            "checkpoint_000000000750.bin",
            "checkpoint_000000000900.bin",
            "checkpoint_000000001050.bin",
            "checkpoint_notes.bin",
            "series.csv"
        ]
    );
    assert_eq!(
        latest_checkpoint(dir.path()).unwrap().as_ref(),
        written.last()
    );
    let steps: Vec<u64> = list_checkpoints(dir.path())
        .unwrap()
        .into_iter()
        .map(|(s, _)| s)
        .collect();
    assert_eq!(steps, [750, 900, 1050]);
    // keep = 0 still keeps the file just written; the same step again replaces it.
    write_checkpoint(dir.path(), &w, 0).unwrap();
    write_checkpoint(dir.path(), &w, 0).unwrap();
    assert_eq!(
        names(dir.path()),
        [
            "checkpoint_000000001050.bin",
            "checkpoint_notes.bin",
            "series.csv"
        ]
    );
    let back = load_world(&written[6], 1).unwrap();
    assert_eq!(back.state_hash(), w.state_hash());
}

#[test]
fn newest_is_by_step_not_by_name() {
    // Steps beyond 12 digits sort by number.
    let dir = temp_dir();
    for name in [
        "checkpoint_999999999999.bin",
        "checkpoint_1000000000000.bin",
        "checkpoint_000000000005.bin",
    ] {
        fs::write(dir.path().join(name), "").unwrap();
    }
    let latest = latest_checkpoint(dir.path()).unwrap().unwrap();
    assert!(latest.ends_with("checkpoint_1000000000000.bin"));
    assert_eq!(checkpoint_file_name(42), "checkpoint_000000000042.bin");
}

#[test]
fn unwritable_directory_gives_a_clear_error() {
    // A directory whose parent is a regular file cannot be written, even by root.
    let dir = temp_dir();
    let file = dir.path().join("not_a_dir");
    fs::write(&file, "x").unwrap();
    let bad = file.join("checkpoints");
    let w = world(10, 1);
    let err = write_checkpoint(&bad, &w, 3).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, CheckpointError::Io { .. }), "{msg}");
    assert!(
        msg.starts_with(&format!(
            "cannot create checkpoint file {}/.checkpoint_000000000000.bin.tmp-",
            bad.display()
        )),
        "{msg}"
    );
    assert!(msg.contains("ot a directory"), "{msg}");
    assert_eq!(names(dir.path()), ["not_a_dir"]);
    // Listing fails clearly too, as does a missing directory.
    let msg = latest_checkpoint(&bad).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!(
            "cannot list checkpoint directory {}",
            bad.display()
        )),
        "{msg}"
    );
    let missing = dir.path().join("missing");
    let msg = latest_checkpoint(&missing).unwrap_err().to_string();
    assert!(msg.contains("No such file or directory"), "{msg}");
    let msg = write_checkpoint(&missing, &w, 3).unwrap_err().to_string();
    assert!(msg.contains("No such file or directory"), "{msg}");
}
