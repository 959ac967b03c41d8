//! Long set-up work is reported as it goes: a fill of many discs reports its count rising to
//! the total, and the overlap check of a large lattice does too.

use dem2d_scenario::progress::REPORT_EVERY;
use dem2d_scenario::{load_with_progress, SetupProgress};
use std::sync::{Arc, Mutex};

const SCENARIO: &str = "
seed = 3
[time]
end = 0.01
[[materials]]
name = \"m\"
density = 2500.0
k_n = 1e5
friction = 0.3
damping_ratio = 0.1
[[boxes]]
name = \"box\"
min = [0.0, 0.0]
max = [2.0, 1.0]
material = \"m\"
[[lattices]]
kind = \"square\"
origin = [0.0025, 0.0025]
nx = 200
ny = 200
radius = 0.002
spacing = 0.005
material = \"m\"
[[fills]]
region = [[1.05, 0.0], [2.0, 1.0]]
count = 40000
radius = 0.0015
material = \"m\"
";

#[test]
fn fills_and_checks_report_their_progress() {
    let dir = std::env::temp_dir().join(format!("dem2d-progress-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("big.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let seen: Arc<Mutex<Vec<(String, u64, u64)>>> = Arc::default();
    let sink = seen.clone();
    let progress = SetupProgress::new(move |what, done, total| {
        sink.lock().unwrap().push((what.to_string(), done, total));
    });
    let s = load_with_progress(&file, &[], progress).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.discs.len(), 80_000);
    let seen = seen.lock().unwrap();
    let of = |what: &str| -> Vec<(u64, u64)> {
        seen.iter()
            .filter(|r| r.0 == what)
            .map(|r| (r.1, r.2))
            .collect()
    };
    // 40 000 lattice discs checked: one report at 32 768, one at the end.
    assert_eq!(
        of("checking the initial discs"),
        vec![(REPORT_EVERY, 40_000), (40_000, 40_000)]
    );
    assert_eq!(
        of("placing fills[0]"),
        vec![(REPORT_EVERY, 40_000), (40_000, 40_000)]
    );
    // Without a reporter the same scenario gives the same discs.
    let quiet = dem2d_scenario::load(&file, &[]).unwrap();
    assert_eq!(quiet.discs, s.discs);
    std::fs::remove_dir_all(&dir).ok();
}
