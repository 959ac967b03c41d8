//! NumPy arrays in and out. Out: new arrays (copies), so that nothing a script holds can
//! change the simulation or dangle when discs are inserted or removed. In: C-contiguous
//! float64 arrays, checked by the Python layer and again here (shape).

use dem2d_engine::Vec2;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// An (N, 2) float64 array of the vectors.
pub fn vec2s<'py>(py: Python<'py>, v: &[Vec2]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut flat = Vec::with_capacity(2 * v.len());
    for x in v {
        flat.push(x.x);
        flat.push(x.y);
    }
    PyArray1::from_vec(py, flat).reshape([v.len(), 2])
}

/// A 1-D array of the values.
pub fn values<'py, T: numpy::Element + Copy>(py: Python<'py>, v: &[T]) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_slice(py, v)
}

/// The rows of an (N, 2) float64 array named `what`, N = `n` when given.
pub fn read_vec2s(
    a: &PyReadonlyArray2<'_, f64>,
    n: Option<usize>,
    what: &str,
) -> PyResult<Vec<Vec2>> {
    let a = a.as_array();
    let shape = a.shape();
    if shape[1] != 2 || n.is_some_and(|n| shape[0] != n) {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape ({}, 2), got {shape:?}",
            n.map_or("N".to_string(), |n| n.to_string())
        )));
    }
    Ok((0..shape[0])
        .map(|i| Vec2::new(a[[i, 0]], a[[i, 1]]))
        .collect())
}

/// The values of a 1-D float64 array named `what`, of length `n` when given.
pub fn read_f64s(
    a: &PyReadonlyArray1<'_, f64>,
    n: Option<usize>,
    what: &str,
) -> PyResult<Vec<f64>> {
    let a = a.as_array();
    let len = a.len();
    if n.is_some_and(|n| len != n) {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape ({},), got ({len},)",
            n.unwrap_or(0)
        )));
    }
    Ok(a.iter().copied().collect())
}
