//! `dem2d check`: validates a scenario, builds its world and prints what the run will use
//! ([`dem2d_driver::check::report`]).

use crate::args::CheckArgs;
use crate::{ExitCode, Failure};
use dem2d_scenario::Scenario;

/// Validates and prints the summary.
pub fn check(a: &CheckArgs) -> Result<(), Failure> {
    eprintln!("checking {} ...", a.scenario.display());
    let s = super::load(&a.scenario, &a.set)?;
    let world = dem2d_scenario::build_world(&s).map_err(|e| Failure::new(ExitCode::Input, e))?;
    let mut o = String::new();
    for (k, v) in dem2d_driver::check::report(&s, &world) {
        o.push_str(&format!("{k:<28}{v}\n"));
    }
    print!("{o}");
    print!("{}", size_report(&s));
    Ok(())
}

/// The run's estimated memory and output size, and whether the machine has room for them.
fn size_report(s: &Scenario) -> String {
    use dem2d_output::estimate::{human, run_size, snapshot_bytes, Room};
    let (discs, snaps) = (s.most_discs(), s.snapshots());
    let est = run_size(discs, snaps);
    let mut o = String::new();
    let mut line = |k: &str, v: String| o.push_str(&format!("{k:<28}{v}\n"));
    line(
        "estimated memory",
        format!("{} (at most {discs} discs)", human(est.memory)),
    );
    line(
        "estimated output",
        format!(
            "{} ({snaps} snapshots of ≈ {} each, dense packing)",
            human(est.disk),
            human(snapshot_bytes(discs))
        ),
    );
    let room = Room::of(std::path::Path::new(&s.output.dir));
    let free = |v: Option<u64>| v.map_or("unknown".to_string(), human);
    let verdict = match room.shortfall(&est) {
        None => "fits".to_string(),
        Some(why) => format!(
            "does NOT fit: the run {why} (raise output.interval, set output.vtu = false, or \
             shorten time.end)"
        ),
    };
    line(
        "free here",
        format!(
            "memory {}, disk {} at {}: {verdict}",
            free(room.memory),
            free(room.disk),
            s.output.dir
        ),
    );
    o
}
