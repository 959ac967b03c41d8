//! The exceptions: a refused scenario is a `ScenarioError` (a `ValueError`) carrying its file,
//! line, column and key; a run stopped by a physics check is `RunStopped` (a `RuntimeError`);
//! other bad input is `ValueError`, an output that cannot be written `OSError`.

use dem2d_driver::{ExitCode, Failure};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    dem2d,
    ScenarioError,
    PyValueError,
    "A scenario refused: attributes file, line, column (None when not in the file), key \
     (e.g. 'walls[2].p'), problem and allowed."
);
pyo3::create_exception!(
    dem2d,
    RunStopped,
    PyRuntimeError,
    "The run stopped on a physics check (blow-up diagnosis in the message); the simulation \
     keeps the state of the failing step."
);

/// A `ScenarioError` with its attributes.
pub fn scenario_error(py: Python<'_>, e: &dem2d_scenario::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let v = err.value(py);
    let _ = v.setattr("file", &e.file);
    let _ = v.setattr("line", e.line());
    let _ = v.setattr("column", e.column());
    let _ = v.setattr("key", &e.key);
    let _ = v.setattr("problem", &e.problem);
    let _ = v.setattr("allowed", &e.allowed);
    err
}

/// The Python exception of a driver failure.
pub fn failure(py: Python<'_>, f: Failure) -> PyErr {
    if let Some(e) = f.error.downcast_ref::<dem2d_scenario::ScenarioError>() {
        return scenario_error(py, e);
    }
    let m = format!("{:#}", f.error);
    match f.code {
        ExitCode::PhysicsStop => RunStopped::new_err(m),
        ExitCode::Runtime => PyOSError::new_err(m),
        _ => PyValueError::new_err(m),
    }
}

/// A `ValueError` from an engine refusal.
pub fn engine(e: dem2d_engine::EngineError) -> PyErr {
    PyValueError::new_err(e.to_string())
}
