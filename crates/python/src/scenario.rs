//! `dem2d.Scenario`: a scenario file's text, the `--set` overrides applied to it, and the
//! validated scenario they give.

use crate::errors::scenario_error;
use pyo3::exceptions::{PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A validated scenario (docs/scenario.md). Every change is validated at once: a refused one
/// raises `ScenarioError` and leaves the scenario as it was.
#[pyclass(module = "dem2d")]
#[derive(Clone)]
pub struct Scenario {
    text: String,
    file: String,
    overrides: Vec<String>,
    pub(crate) inner: dem2d_scenario::Scenario,
}

impl Scenario {
    fn parse(py: Python<'_>, text: String, file: String, overrides: Vec<String>) -> PyResult<Self> {
        let inner = dem2d_scenario::parse_str(&text, &file, &overrides)
            .map_err(|e| scenario_error(py, &e))?;
        Ok(Self {
            text,
            file,
            overrides,
            inner,
        })
    }

    /// The scenario of a run folder's run.toml.
    pub(crate) fn from_file(py: Python<'_>, path: &std::path::Path) -> PyResult<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| PyOSError::new_err(format!("{}: cannot read: {e}", path.display())))?;
        Self::parse(py, text, path.display().to_string(), Vec::new())
    }
}

/// A Python value as the text of a `--set key=value` override.
fn toml_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.str()?.to_string());
    }
    if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        return Ok(if x.is_nan() {
            "nan".into()
        } else if x.is_infinite() {
            if x > 0.0 { "inf" } else { "-inf" }.into()
        } else {
            format!("{x:?}")
        });
    }
    if v.is_instance_of::<PyString>() {
        return v.extract::<String>();
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<String>> = v.try_iter()?.map(|x| toml_text(&x?)).collect();
        return Ok(format!("[{}]", items?.join(", ")));
    }
    // NumPy scalars and anything else that converts to a float.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format!("{x:?}"));
    }
    Err(PyTypeError::new_err(format!(
        "a scenario value must be a bool, int, float, str or list of them, not {}",
        v.get_type().name()?
    )))
}

#[pymethods]
impl Scenario {
    /// Reads and validates the scenario file at `path`.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            let err = dem2d_scenario::ScenarioError {
                file: path.display().to_string(),
                origin: dem2d_scenario::Origin::Unknown,
                key: String::new(),
                problem: format!("cannot read the file: {e}"),
                allowed: "a readable UTF-8 TOML file".into(),
            };
            scenario_error(py, &err)
        })?;
        Self::parse(py, text, path.display().to_string(), Vec::new())
    }

    /// Validates scenario `text`; `name` names it in messages and gives the default output
    /// folder `out/<name without extension>`.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>.toml"))]
    fn from_toml(py: Python<'_>, text: String, name: &str) -> PyResult<Self> {
        Self::parse(py, text, name.to_string(), Vec::new())
    }

    /// Overrides a key as `dem2d run --set key=value` does (e.g. `set("time.end", 0.5)`,
    /// `set("materials[0].friction", 0.3)`); the value is a bool, number, string (TOML text,
    /// as after `=` on the command line) or list.
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut overrides = self.overrides.clone();
        overrides.push(format!("{key}={}", toml_text(value)?));
        *self = Self::parse(py, self.text.clone(), self.file.clone(), overrides)?;
        Ok(())
    }

    /// What `dem2d check` reports, as a dict: numbers under plain keys (`discs`, `walls`,
    /// `materials`, `sources`, `dt` (s), `dt_critical` (s or None), `safety_factor`, `steps`,
    /// `end_time` (s), `output_interval` (s)), and the printed lines under `report`
    /// (label → text).
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner;
        let world = dem2d_scenario::build_world(s).map_err(|e| scenario_error(py, &e))?;
        let d = PyDict::new(py);
        d.set_item("file", s.file())?;
        d.set_item("discs", s.discs.len())?;
        d.set_item("walls", s.walls.len())?;
        d.set_item("materials", s.materials.len())?;
        d.set_item("sources", s.sources.len())?;
        d.set_item("sinks", s.sinks.len())?;
        d.set_item("dt", s.params.dt)?;
        d.set_item("dt_critical", s.dt_critical)?;
        d.set_item("safety_factor", s.safety_factor)?;
        d.set_item("steps", s.steps())?;
        d.set_item("end_time", s.end_time)?;
        d.set_item("output_interval", s.output.interval)?;
        let report = PyDict::new(py);
        let mut last = String::new();
        for (k, v) in dem2d_driver::check::report(s, &world) {
            // Sub-lines and notes are keyed under the line above them.
            let key = if k.trim().is_empty() {
                format!("{last} (note)")
            } else if k.starts_with("  ") {
                format!("{last} / {}", k.trim())
            } else {
                last = k.clone();
                k
            };
            report.set_item(key, v)?;
        }
        d.set_item("report", report)?;
        Ok(d)
    }

    /// The overrides applied so far, as `key=value` texts.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// The file name given (or `name` of `from_toml`).
    #[getter]
    fn file(&self) -> String {
        self.file.clone()
    }

    /// End of the run, `time.end` (s).
    #[getter]
    fn end_time(&self) -> f64 {
        self.inner.end_time
    }

    /// Time step Δt (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.params.dt
    }

    /// Steps to `time.end`.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    /// The material names, in file order (their index is what `Simulation.add_discs` and the
    /// `materials` array use).
    #[getter]
    fn material_names(&self) -> Vec<String> {
        self.inner
            .materials
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }

    /// The resolved scenario as TOML (every default filled in; what run.toml holds).
    fn to_toml(&self) -> String {
        dem2d_scenario::resolved_toml(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario('{}', {} discs, {} walls, dt={:e} s, end={} s{})",
            self.file,
            self.inner.discs.len(),
            self.inner.walls.len(),
            self.inner.params.dt,
            self.inner.end_time,
            if self.overrides.is_empty() {
                String::new()
            } else {
                format!(", set {}", self.overrides.join(" "))
            }
        )
    }
}
