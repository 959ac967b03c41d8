//! The Python module `dem2d._dem2d` (wrapped by the pure-Python package `dem2d`, see
//! `python/dem2d/__init__.py` and docs/python.md): scenarios, simulations stepped by the
//! run driver of `dem2d run` (`dem2d-driver`), the state as NumPy arrays (copies), changes
//! between steps, checkpoints, and the readers of a run folder.

mod arrays;
mod errors;
mod files;
mod scenario;
mod simulation;

use pyo3::prelude::*;

/// The compiled part of the `dem2d` package.
#[pymodule]
fn _dem2d(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("RunStopped", py.get_type::<errors::RunStopped>())?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_function(wrap_pyfunction!(files::read_timeseries, m)?)?;
    m.add_function(wrap_pyfunction!(files::read_snapshot, m)?)?;
    m.add_function(wrap_pyfunction!(files::snapshot_list, m)?)?;
    m.add_function(wrap_pyfunction!(files::fields, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
