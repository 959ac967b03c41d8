//! `dem2d check`: validates a scenario, builds its world and prints what the run will use
//! ([`dem2d_driver::check::report`]).

use crate::args::CheckArgs;
use crate::{ExitCode, Failure};

/// Validates and prints the summary.
pub fn check(a: &CheckArgs) -> Result<(), Failure> {
    let s = super::load(&a.scenario, &a.set)?;
    let world = dem2d_scenario::build_world(&s).map_err(|e| Failure::new(ExitCode::Input, e))?;
    let mut o = String::new();
    for (k, v) in dem2d_driver::check::report(&s, &world) {
        o.push_str(&format!("{k:<28}{v}\n"));
    }
    print!("{o}");
    Ok(())
}
