//! Reading a run folder (time series, snapshots), coarse-grained fields of a finished run
//! (`dem2d fields`) and of a live simulation.

use crate::arrays::{values, vec2s};
use dem2d_engine::{Vec2, World};
use dem2d_fields::{CgConfig, Coarse, Fields, Grid, Kernel};
use dem2d_post::{fields_on_run, PostFieldsConfig, Window};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

fn read_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The time series of a run folder: (column names, rows as an (R, C) float64 array).
#[pyfunction]
pub fn read_timeseries<'py>(
    py: Python<'py>,
    dir: PathBuf,
) -> PyResult<(Vec<String>, Bound<'py, numpy::PyArray2<f64>>)> {
    let path = dir.join(dem2d_output::names::TIMESERIES);
    let (header, rows) = dem2d_output::read_timeseries(&path).map_err(read_error)?;
    let c = header.len();
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    let a = PyArray1::from_vec(py, flat).reshape([rows.len(), c])?;
    Ok((header, a))
}

/// The particle snapshots of a run folder, from particles.pvd: [(time (s), path)].
#[pyfunction]
pub fn snapshot_list(dir: PathBuf) -> PyResult<Vec<(f64, PathBuf)>> {
    let pvd = dir.join(dem2d_output::names::PARTICLES_PVD);
    dem2d_output::read_pvd(&pvd).map_err(read_error)
}

/// One snapshot (`particles_NNNNNN.vtu`) as arrays: time (s), ids, positions (N, 2) (m),
/// velocities (N, 2) (m/s), radii (m), omega (rad/s), materials, masses (kg),
/// contact_force (sum of contact-force magnitudes, N).
#[pyfunction]
pub fn read_snapshot<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let s = dem2d_output::read_snapshot(&path).map_err(read_error)?;
    let d = PyDict::new(py);
    d.set_item("time", s.time)?;
    d.set_item("ids", values(py, &s.id))?;
    d.set_item("positions", vec2s(py, &s.position)?)?;
    d.set_item("velocities", vec2s(py, &s.velocity)?)?;
    d.set_item("radii", values(py, &s.radius))?;
    d.set_item("omega", values(py, &s.omega))?;
    d.set_item("materials", values(py, &s.material))?;
    d.set_item("masses", values(py, &s.mass))?;
    d.set_item("contact_force", values(py, &s.contact_force))?;
    Ok(d)
}

fn kernel_of(name: &str) -> PyResult<Kernel> {
    Kernel::from_name(name).ok_or_else(|| {
        PyValueError::new_err(format!("kernel '{name}': expected 'gaussian' or 'lucy'"))
    })
}

/// `dem2d fields DIR`: coarse-grains a finished run's snapshots into DIR/fields (or `out`);
/// returns what was done: out_dir, width and spacing (m), kernel, grid (origin, spacing,
/// nx, ny), samples, contacts, frames [{time, snapshots, mass_on_grid, disc_mass,
/// max_pressure, max_speed}], files.
#[pyfunction]
#[pyo3(signature = (dir, width = None, spacing = None, kernel = "gaussian", window = 1, every = 1, out = None, maps = false))]
#[allow(clippy::too_many_arguments)]
pub fn fields<'py>(
    py: Python<'py>,
    dir: PathBuf,
    width: Option<f64>,
    spacing: Option<f64>,
    kernel: &str,
    window: usize,
    every: usize,
    out: Option<PathBuf>,
    maps: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = PostFieldsConfig {
        width,
        spacing,
        kernel: kernel_of(kernel)?,
        window: if window == 0 {
            Window::All
        } else {
            Window::Snapshots(window)
        },
        every,
        out_dir: out,
        maps,
        ..PostFieldsConfig::default()
    };
    let r = py
        .detach(|| fields_on_run(&dir, &cfg))
        .map_err(|e| match e {
            dem2d_post::PostError::Invalid(_) => PyValueError::new_err(e.to_string()),
            _ => PyOSError::new_err(e.to_string()),
        })?;
    let d = PyDict::new(py);
    d.set_item("out_dir", &r.out_dir)?;
    d.set_item("width", r.width)?;
    d.set_item("spacing", r.spacing)?;
    d.set_item("kernel", r.kernel.name())?;
    let g = PyDict::new(py);
    g.set_item("origin", (r.grid.origin.x, r.grid.origin.y))?;
    g.set_item("spacing", (r.grid.spacing.x, r.grid.spacing.y))?;
    g.set_item("nx", r.grid.nx)?;
    g.set_item("ny", r.grid.ny)?;
    d.set_item("grid", g)?;
    d.set_item("samples", r.samples)?;
    d.set_item("contacts", r.contacts)?;
    let frames = pyo3::types::PyList::empty(py);
    for f in &r.frames {
        let x = PyDict::new(py);
        x.set_item("time", f.time)?;
        x.set_item("snapshots", f.snapshots.clone())?;
        x.set_item("mass_on_grid", f.mass_on_grid)?;
        x.set_item("disc_mass", f.disc_mass)?;
        x.set_item("max_pressure", f.max_pressure)?;
        x.set_item("max_speed", f.max_speed)?;
        frames.append(x)?;
    }
    d.set_item("frames", frames)?;
    d.set_item("files", r.files.clone())?;
    Ok(d)
}

/// An (ny, nx, …) array of per-node values `k = j·nx + i`.
fn grid_array<'py>(
    py: Python<'py>,
    g: &Grid,
    flat: Vec<f64>,
    tail: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let mut shape = vec![g.ny, g.nx];
    shape.extend_from_slice(tail);
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}

/// Fields of a world, as `Simulation.fields` returns them.
pub fn live_fields<'py>(
    py: Python<'py>,
    world: &World,
    width: f64,
    spacing: Option<f64>,
    kernel: &str,
    region: Option<(f64, f64, f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let kernel = kernel_of(kernel)?;
    if !(width.is_finite() && width > 0.0) {
        return Err(PyValueError::new_err(format!(
            "width {width} m: expected a length > 0"
        )));
    }
    let spacing = spacing.unwrap_or(0.5 * width);
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(PyValueError::new_err(format!(
            "spacing {spacing} m: expected a length > 0"
        )));
    }
    let c = Vec2::splat(kernel.cutoff(width));
    let (lo, hi) = match region {
        Some((x0, y0, x1, y1)) => (Vec2::new(x0, y0), Vec2::new(x1, y1)),
        None => {
            let p = &world.particles().position;
            if p.is_empty() {
                return Err(PyValueError::new_err("no discs: give region="));
            }
            let lo = p.iter().fold(Vec2::splat(f64::INFINITY), |a, &x| a.min(x));
            let hi = p
                .iter()
                .fold(Vec2::splat(f64::NEG_INFINITY), |a, &x| a.max(x));
            (lo - c, hi + c)
        }
    };
    if !(lo.is_finite() && hi.is_finite() && hi.x > lo.x && hi.y > lo.y) {
        return Err(PyValueError::new_err(
            "region: expected finite (xmin, ymin, xmax, ymax) with xmin < xmax, ymin < ymax",
        ));
    }
    let nodes = ((hi.x - lo.x) / spacing + 1.0) * ((hi.y - lo.y) / spacing + 1.0);
    if nodes > 2.0e7 {
        return Err(PyValueError::new_err(format!(
            "a grid of {nodes:.3e} nodes (spacing {spacing} m): at most 2e7; give a larger \
             spacing or a smaller region"
        )));
    }
    let grid = Grid::covering(lo, hi, spacing);
    let cfg = CgConfig::new(grid, kernel, width);
    let f: Fields = py
        .detach(|| Coarse::from_world(world, &cfg))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let g = &f.grid;
    let d = PyDict::new(py);
    let xs: Vec<f64> = (0..g.nx).map(|i| g.node(i, 0).x).collect();
    let ys: Vec<f64> = (0..g.ny).map(|j| g.node(0, j).y).collect();
    d.set_item("x", values(py, &xs))?;
    d.set_item("y", values(py, &ys))?;
    d.set_item("time", f.time)?;
    d.set_item("density", grid_array(py, g, f.density.clone(), &[])?)?;
    d.set_item(
        "number_density",
        grid_array(py, g, f.number_density.clone(), &[])?,
    )?;
    d.set_item(
        "area_fraction",
        grid_array(py, g, f.area_fraction.clone(), &[])?,
    )?;
    let v: Vec<f64> = f.velocity.iter().flat_map(|v| [v.x, v.y]).collect();
    d.set_item("velocity", grid_array(py, g, v, &[2])?)?;
    let s: Vec<f64> = f.stress().iter().flat_map(|s| *s).collect();
    d.set_item("stress", grid_array(py, g, s, &[2, 2])?)?;
    d.set_item("pressure", grid_array(py, g, f.pressure(), &[])?)?;
    Ok(d)
}
