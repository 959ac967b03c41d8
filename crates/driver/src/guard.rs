//! A new run never overwrites an earlier one unless asked: what a folder holds of a run.

use dem2d_output::names;
use std::path::Path;

/// What of a dem2d run the folder `dir` holds, in words ("run.toml, timeseries.csv,
/// 12 particle snapshots, 3 checkpoints"), or `None` when it holds none of a run's files
/// (missing, empty, or only other files).
pub fn run_folder_contents(dir: &Path) -> Option<String> {
    let mut held = Vec::new();
    for name in [names::RUN_TOML, names::TIMESERIES, names::PARTICLES_PVD] {
        if dir.join(name).is_file() {
            held.push(name.to_string());
        }
    }
    let count = |d: &Path, pred: &dyn Fn(&str) -> bool| {
        std::fs::read_dir(d).map_or(0, |it| {
            it.filter_map(Result::ok)
                .filter(|e| e.file_name().to_str().is_some_and(pred))
                .count()
        })
    };
    let snapshots = count(dir, &|n| n.starts_with("particles_") && n.ends_with(".vtu"));
    if snapshots > 0 {
        held.push(format!("{snapshots} particle snapshots"));
    }
    let checkpoints =
        dem2d_checkpoint::list_checkpoints(&dir.join(crate::CHECKPOINTS)).map_or(0, |v| v.len());
    if checkpoints > 0 {
        held.push(format!("{checkpoints} checkpoints"));
    }
    let fields = count(&dir.join("fields"), &|_| true);
    if fields > 0 {
        held.push(format!("{fields} files in fields/"));
    }
    (!held.is_empty()).then(|| held.join(", "))
}

#[cfg(test)]
mod tests {
    use super::run_folder_contents;

    #[test]
    fn names_what_a_folder_holds() {
        let d = tempfile::tempdir().unwrap();
        assert_eq!(run_folder_contents(&d.path().join("missing")), None);
        assert_eq!(run_folder_contents(d.path()), None);
        std::fs::write(d.path().join("notes.txt"), "mine").unwrap();
        assert_eq!(run_folder_contents(d.path()), None);
        std::fs::write(d.path().join("run.toml"), "").unwrap();
        std::fs::write(d.path().join("particles_000000.vtu"), "").unwrap();
        std::fs::write(d.path().join("particles_000001.vtu"), "").unwrap();
        assert_eq!(
            run_folder_contents(d.path()).as_deref(),
            Some("run.toml, 2 particle snapshots")
        );
    }
}
