//! `dem2d.Simulation`: a [`Run`] of the run driver, stepped with the GIL released, its state
//! read as NumPy arrays (copies) and changed between steps.

use crate::arrays::{read_f64s, read_vec2s, values, vec2s};
use crate::errors::{engine, failure};
use crate::scenario::Scenario;
use dem2d_driver::{Progress, Run, RunOptions, Stop};
use dem2d_engine::{DiscInit, Partner, Vec2, World};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How often a long `run` or `step` looks for Ctrl-C (wall-clock time).
const SIGNAL_CHECK: Duration = Duration::from_millis(50);

/// A simulation of a scenario, stepped by the same driver as `dem2d run`: with `out`, it
/// writes the same files into that folder.
#[pyclass(module = "dem2d")]
pub struct Simulation {
    run: Option<Run>,
}

impl Simulation {
    fn run_ref(&self) -> PyResult<&Run> {
        self.run
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation is closed"))
    }

    fn run_mut(&mut self) -> PyResult<&mut Run> {
        self.run
            .as_mut()
            .ok_or_else(|| PyRuntimeError::new_err("the simulation is closed"))
    }

    fn world(&self) -> PyResult<&World> {
        Ok(self.run_ref()?.world())
    }

    /// Steps to `target` steps (`complete`: to the scenario's end as `dem2d run` does) with
    /// the GIL released, looking for Ctrl-C every [`SIGNAL_CHECK`]; a signal's exception
    /// (KeyboardInterrupt) is raised after the step in progress, the state consistent.
    fn drive(&mut self, py: Python<'_>, target: Option<u64>, progress: bool) -> PyResult<()> {
        let run = self.run_mut()?;
        let steps = target.unwrap_or_else(|| run.end_step());
        let end_time = steps as f64 * run.world().params().dt;
        let mut signal: Option<PyErr> = None;
        let result = py.detach(|| {
            let mut bar = Progress::new(steps, end_time, !progress);
            let mut last = Instant::now();
            let mut stop = || {
                if last.elapsed() < SIGNAL_CHECK {
                    return false;
                }
                last = Instant::now();
                match Python::attach(|py| py.check_signals()) {
                    Ok(()) => false,
                    Err(e) => {
                        signal = Some(e);
                        true
                    }
                }
            };
            let r = match target {
                Some(t) => run.advance(t, &mut stop, &mut bar),
                None => run.complete(&mut stop, &mut bar),
            };
            match &r {
                Ok(Stop::Done) => {
                    let w = run.world();
                    bar.finish(w.step_count(), w.time(), w.particles().len());
                }
                _ => bar.abandon(),
            }
            r
        });
        match result {
            Ok(Stop::Done) => Ok(()),
            Ok(Stop::Interrupted) => {
                Err(signal.unwrap_or_else(|| PyRuntimeError::new_err("the run was interrupted")))
            }
            Err(f) => {
                let f = self.run_ref()?.explain(f);
                Err(failure(py, f))
            }
        }
    }

    fn material_index(&self, material: &Bound<'_, PyAny>) -> PyResult<usize> {
        let run = self.run_ref()?;
        let names: Vec<&str> = run
            .scenario()
            .materials
            .iter()
            .map(|m| m.name.as_str())
            .collect();
        if let Ok(name) = material.extract::<String>() {
            return names.iter().position(|&n| n == name).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "material '{name}' is not in the scenario (materials: {})",
                    names.join(", ")
                ))
            });
        }
        let k: usize = material
            .extract()
            .map_err(|_| PyValueError::new_err("material: give a material name or index"))?;
        if k >= names.len() {
            return Err(PyValueError::new_err(format!(
                "material index {k}: the scenario has {} materials",
                names.len()
            )));
        }
        Ok(k)
    }
}

#[pymethods]
impl Simulation {
    /// A simulation of `scenario` at t = 0. With `out`, the run's files are written into that
    /// folder as by `dem2d run SCENARIO --out DIR` (a folder holding a run is refused unless
    /// `force`); without, nothing is written. `quiet=False` prints the notes `dem2d run`
    /// prints.
    #[new]
    #[pyo3(signature = (scenario, out = None, force = false, quiet = true))]
    fn new(
        py: Python<'_>,
        scenario: &Scenario,
        out: Option<PathBuf>,
        force: bool,
        quiet: bool,
    ) -> PyResult<Self> {
        let opts = RunOptions { quiet, force };
        let run = Run::create(scenario.inner.clone(), out.as_deref(), &opts)
            .map_err(|f| failure(py, f))?;
        Ok(Self { run: Some(run) })
    }

    /// Continues a run: `path` a run folder (as `dem2d run --resume DIR`: its run.toml and
    /// newest readable checkpoint, outputs cut back and appended to; `end` sets `time.end`
    /// (s)), or a checkpoint file written by `Simulation.checkpoint` (with `scenario`, or the
    /// run.toml of the run folder it lies in; no files written).
    #[staticmethod]
    #[pyo3(signature = (path, scenario = None, end = None, quiet = true))]
    fn resume(
        py: Python<'_>,
        path: PathBuf,
        scenario: Option<&Scenario>,
        end: Option<f64>,
        quiet: bool,
    ) -> PyResult<Self> {
        let opts = RunOptions {
            quiet,
            force: false,
        };
        if path.is_dir() {
            if scenario.is_some() {
                return Err(PyValueError::new_err(
                    "resume of a run folder uses its run.toml: give no scenario",
                ));
            }
            let set: Vec<String> = end.map(|e| format!("time.end={e:?}")).into_iter().collect();
            let run = Run::resume(&path, &set, &opts).map_err(|f| failure(py, f))?;
            return Ok(Self { run: Some(run) });
        }
        let state = dem2d_checkpoint::read_checkpoint(&path)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let mut sc = match scenario {
            Some(s) => s.clone(),
            None => {
                let toml = path
                    .parent()
                    .and_then(Path::parent)
                    .map(|d| d.join(dem2d_output::names::RUN_TOML))
                    .filter(|p| p.is_file())
                    .ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "{}: no run.toml found for this checkpoint: give scenario=",
                            path.display()
                        ))
                    })?;
                Scenario::from_file(py, &toml)?
            }
        };
        if let Some(e) = end {
            sc.inner.end_time = e;
        }
        let mut state = state;
        state.params.threads = sc.inner.params.threads;
        let world = World::from_state(state).map_err(engine)?;
        let run = Run::from_world(sc.inner, world, &path).map_err(|f| failure(py, f))?;
        Ok(Self { run: Some(run) })
    }

    /// Steps to `until` (s; the first step at or after it), or with `until=None` to the
    /// scenario's `time.end` exactly as `dem2d run` does (the state at `time.end` recorded by
    /// one more step, and a checkpoint of the end when the scenario keeps checkpoints).
    /// Outputs, checkpoints and fields are written as they fall due. The GIL is released while
    /// stepping; Ctrl-C raises KeyboardInterrupt after the step in progress.
    #[pyo3(signature = (until = None, progress = false))]
    fn run(&mut self, py: Python<'_>, until: Option<f64>, progress: bool) -> PyResult<()> {
        let target = match until {
            None => None,
            Some(t) => {
                if !t.is_finite() {
                    return Err(PyValueError::new_err(format!(
                        "until = {t} s: expected a finite time"
                    )));
                }
                let dt = self.world()?.params().dt;
                let n = (t / dt - 1e-9).ceil();
                Some(if n > 0.0 { n as u64 } else { 0 })
            }
        };
        self.drive(py, target, progress)
    }

    /// Takes `n` steps (outputs as due), the GIL released.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let target = self.world()?.step_count() + n;
        self.drive(py, Some(target), false)
    }

    /// Simulated time t = N Δt (s).
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.world()?.time())
    }

    /// Steps taken, N.
    #[getter]
    fn step_count(&self) -> PyResult<u64> {
        Ok(self.world()?.step_count())
    }

    /// Time step Δt (s).
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.world()?.params().dt)
    }

    /// The scenario's `time.end` (s).
    #[getter]
    fn end_time(&self) -> PyResult<f64> {
        Ok(self.run_ref()?.scenario().end_time)
    }

    /// The output folder, or None.
    #[getter]
    fn out(&self) -> PyResult<Option<PathBuf>> {
        Ok(self.run_ref()?.dir().map(PathBuf::from))
    }

    /// Number of discs.
    fn __len__(&self) -> PyResult<usize> {
        Ok(self.world()?.particles().len())
    }

    /// The hash of the complete state, 16 hex digits: the `state-hash:` line of `dem2d run`.
    fn state_hash(&self) -> PyResult<String> {
        Ok(format!("{:016x}", self.world()?.state_hash()))
    }

    /// The time-series row of the current state, as `timeseries.csv` would record it now:
    /// time (s), step, particles, contacts, wall_contacts, kinetic_energy,
    /// rotational_energy, elastic_energy, potential_energy, total_energy (J),
    /// max_overlap_ratio, stress_xx, stress_xy, stress_yy (N/m, the domain's mean stress,
    /// NaN without a `[domain]`), granular_temperature (m²/s²), sink_removed and
    /// sink_mass_removed (discs and kg removed by the sinks since t = 0), wall_forces
    /// {name: (fx, fy)} (N, of the last step) and wall_torques {name: torque} (N·m, about each
    /// wall's centre; arcs). Computed on a copy of the world stepped once; the simulation is
    /// not changed.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let w = self.world()?;
        let mut state = w.to_state();
        state.params.threads = 1;
        let mut copy = World::from_state(state).map_err(engine)?;
        if w.has_external_forces() {
            let (f, t): (Vec<Vec2>, Vec<f64>) = w
                .particles()
                .id
                .iter()
                .map(|&id| w.external_force(id))
                .unzip();
            copy.set_external_forces(&f, Some(&t)).map_err(engine)?;
        }
        let s = copy
            .step_with_summary()
            .map_err(|e| failure(py, dem2d_driver::run::engine_failure(e)))?;
        let d = PyDict::new(py);
        d.set_item("time", w.time())?;
        d.set_item("step", w.step_count())?;
        d.set_item("particles", w.particles().len())?;
        d.set_item("contacts", s.contacts)?;
        d.set_item("wall_contacts", s.wall_contacts)?;
        d.set_item("kinetic_energy", s.kinetic_energy)?;
        d.set_item("rotational_energy", s.rotational_energy)?;
        d.set_item("elastic_energy", s.elastic_energy)?;
        d.set_item("potential_energy", s.potential_energy)?;
        d.set_item("total_energy", s.total_energy())?;
        d.set_item("max_overlap_ratio", s.max_overlap_ratio)?;
        let stress = s.stress.unwrap_or([f64::NAN; 3]);
        d.set_item("stress_xx", stress[0])?;
        d.set_item("stress_xy", stress[1])?;
        d.set_item("stress_yy", stress[2])?;
        d.set_item("granular_temperature", s.granular_temperature)?;
        let sinks = w.sinks();
        d.set_item("sink_removed", sinks.iter().map(|k| k.removed).sum::<u64>())?;
        d.set_item(
            "sink_mass_removed",
            sinks.iter().map(|k| k.mass_removed).sum::<f64>(),
        )?;
        let forces = PyDict::new(py);
        let torques = PyDict::new(py);
        let walls = w.walls();
        for (k, wall) in walls.walls.iter().enumerate() {
            forces.set_item(&wall.name, (walls.force[k].x, walls.force[k].y))?;
            torques.set_item(&wall.name, walls.torque[k])?;
        }
        d.set_item("wall_forces", forces)?;
        d.set_item("wall_torques", torques)?;
        Ok(d)
    }

    /// Disc centres (m), shape (N, 2), float64; a copy.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        vec2s(py, &self.world()?.particles().position)
    }

    /// Disc velocities (m/s), shape (N, 2), float64; a copy.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        vec2s(py, &self.world()?.particles().velocity)
    }

    /// Spins ω (rad/s), shape (N,), float64; a copy.
    #[getter]
    fn omega<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(values(py, &self.world()?.particles().omega))
    }

    /// Rotation angles θ (rad), shape (N,), float64; a copy.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(values(py, &self.world()?.particles().theta))
    }

    /// Radii (m), shape (N,), float64; a copy.
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(values(py, &self.world()?.particles().radius))
    }

    /// Masses (kg), shape (N,), float64; a copy.
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(values(py, &self.world()?.particles().mass))
    }

    /// Disc ids, shape (N,), uint32; a copy. Ids are stable over a run (never reused); the
    /// order of the discs may change at any step.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        Ok(values(py, &self.world()?.particles().id))
    }

    /// Material index of each disc, shape (N,), uint16; a copy.
    #[getter]
    fn materials<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u16>>> {
        Ok(values(py, &self.world()?.particles().material))
    }

    /// Sum of the contact forces (discs and walls) on each disc during the last step (N),
    /// shape (N, 2), float64; without gravity and external forces. Zero for discs added since.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let w = self.world()?;
        let mut f = vec![Vec2::ZERO; w.particles().len()];
        w.for_each_contact(|c| {
            f[c.a] += c.force;
            if let Partner::Disc(b) = c.b {
                f[b] -= c.force;
            }
        });
        vec2s(py, &f)
    }

    /// The touching contacts as arrays (copies), M contacts: `i`, `j` (disc indices, `j` = -1
    /// for a wall), `id_i`, `id_j` (ids, -1 for a wall), `wall` (wall index or -1), `normal`
    /// (M, 2) unit vector from i towards j, `force` (M, 2) on i (N), `normal_force` (M,)
    /// compression-positive −force·normal (N), `tangential_force` (M,) force·t with
    /// t = (−n_y, n_x) (N), `overlap` (M,) (m), `point` (M, 2) contact point on i's surface
    /// (m), `branch` (M, 2): x_j − x_i for a disc pair, point − x_i for a wall (m).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let w = self.world()?;
        let p = w.particles();
        let (mut i, mut j, mut id_i, mut id_j, mut wall) = (vec![], vec![], vec![], vec![], vec![]);
        let (mut normal, mut force, mut point, mut branch) = (vec![], vec![], vec![], vec![]);
        let (mut f_n, mut f_t, mut overlap) = (vec![], vec![], vec![]);
        w.for_each_contact(|c| {
            i.push(c.a as i64);
            id_i.push(p.id[c.a] as i64);
            match c.b {
                Partner::Disc(b) => {
                    j.push(b as i64);
                    id_j.push(p.id[b] as i64);
                    wall.push(-1i64);
                    branch.push(p.position[b] - p.position[c.a]);
                }
                Partner::Wall(k) => {
                    j.push(-1);
                    id_j.push(-1);
                    wall.push(k as i64);
                    branch.push(c.point - p.position[c.a]);
                }
            }
            normal.push(c.normal);
            force.push(c.force);
            point.push(c.point);
            f_n.push(-c.force.dot(c.normal));
            f_t.push(c.force.dot(Vec2::new(-c.normal.y, c.normal.x)));
            overlap.push(c.overlap);
        });
        let d = PyDict::new(py);
        d.set_item("i", values(py, &i))?;
        d.set_item("j", values(py, &j))?;
        d.set_item("id_i", values(py, &id_i))?;
        d.set_item("id_j", values(py, &id_j))?;
        d.set_item("wall", values(py, &wall))?;
        d.set_item("normal", vec2s(py, &normal)?)?;
        d.set_item("force", vec2s(py, &force)?)?;
        d.set_item("normal_force", values(py, &f_n))?;
        d.set_item("tangential_force", values(py, &f_t))?;
        d.set_item("overlap", values(py, &overlap))?;
        d.set_item("point", vec2s(py, &point)?)?;
        d.set_item("branch", vec2s(py, &branch)?)?;
        Ok(d)
    }

    /// Sets every disc's velocity (m/s) from an (N, 2) float64 array, in the order of
    /// `positions`. No neighbour-list rebuild.
    fn set_velocities(&mut self, v: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let n = self.world()?.particles().len();
        let v = read_vec2s(&v, Some(n), "velocities")?;
        self.run_mut()?
            .world_mut()
            .set_velocities(&v)
            .map_err(engine)
    }

    /// Sets every disc's spin ω (rad/s) from an (N,) float64 array. No neighbour-list rebuild.
    fn set_omega(&mut self, omega: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let n = self.world()?.particles().len();
        let omega = read_f64s(&omega, Some(n), "omega")?;
        self.run_mut()?
            .world_mut()
            .set_spins(&omega)
            .map_err(engine)
    }

    /// Adds discs at `positions` (K, 2) with `radii` (K,) (m) of `material` (name or index),
    /// at rest or with `velocities` (K, 2) (m/s); returns their ids (uint32). Refused with
    /// nothing added (ValueError) if one overlaps a disc or a wall by more than `tolerance` ×
    /// the smaller radius.
    #[pyo3(signature = (positions, radii, material, velocities = None, tolerance = 1e-3))]
    fn add_discs<'py>(
        &mut self,
        py: Python<'py>,
        positions: PyReadonlyArray2<'_, f64>,
        radii: PyReadonlyArray1<'_, f64>,
        material: &Bound<'_, PyAny>,
        velocities: Option<PyReadonlyArray2<'_, f64>>,
        tolerance: f64,
    ) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let x = read_vec2s(&positions, None, "positions")?;
        let r = read_f64s(&radii, Some(x.len()), "radii")?;
        let v = match &velocities {
            Some(v) => read_vec2s(v, Some(x.len()), "velocities")?,
            None => vec![Vec2::ZERO; x.len()],
        };
        let m = self.material_index(material)?;
        let discs: Vec<DiscInit> = (0..x.len())
            .map(|k| DiscInit {
                position: x[k],
                velocity: v[k],
                omega: 0.0,
                radius: r[k],
                material: m,
            })
            .collect();
        let ids = self
            .run_mut()?
            .world_mut()
            .add_discs(&discs, tolerance)
            .map_err(engine)?;
        Ok(values(py, &ids))
    }

    /// Removes the discs with these ids; returns how many were removed. Refused with nothing
    /// removed (ValueError) if an id is not present.
    fn remove_discs(&mut self, ids: Vec<u32>) -> PyResult<usize> {
        self.run_mut()?
            .world_mut()
            .remove_discs(&ids)
            .map_err(engine)
    }

    /// Sets an external force (N) on every disc from an (N, 2) float64 array, and a torque
    /// (N m) from an (N,) one, in the order of `positions`; they act in every step from the
    /// next, following each disc by id, until changed or cleared. Not saved in checkpoints.
    #[pyo3(signature = (forces, torques = None))]
    fn set_external_forces(
        &mut self,
        forces: PyReadonlyArray2<'_, f64>,
        torques: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<()> {
        let n = self.world()?.particles().len();
        let f = read_vec2s(&forces, Some(n), "forces")?;
        let t = match &torques {
            Some(t) => Some(read_f64s(t, Some(n), "torques")?),
            None => None,
        };
        self.run_mut()?
            .world_mut()
            .set_external_forces(&f, t.as_deref())
            .map_err(engine)
    }

    /// Removes every external force and torque.
    fn clear_external_forces(&mut self) -> PyResult<()> {
        self.run_mut()?.world_mut().clear_external_forces();
        Ok(())
    }

    /// Writes a checkpoint of the complete state to the file `path` (the format of
    /// DIR/checkpoints; `Simulation.resume(path, scenario)` continues bit-identically).
    fn checkpoint(&self, path: PathBuf) -> PyResult<()> {
        let bytes = dem2d_checkpoint::encode_state(&self.world()?.to_state());
        dem2d_output::atomic::write_atomic(&path, &bytes)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))
    }

    /// Coarse-grained fields of the current state (docs/fields.md) on a grid of `spacing`
    /// (m, default width/2) over `region` ((xmin, ymin, xmax, ymax), m; default the discs'
    /// bounding box grown by the kernel's reach), kernel `gaussian` or `lucy` of width
    /// `width` (m). Returns x (nx,), y (ny,) node coordinates and fields of shape (ny, nx):
    /// density (kg/m²), number_density, area_fraction, velocity (ny, nx, 2), stress
    /// (ny, nx, 2, 2) (N/m, tension positive), pressure (N/m).
    #[pyo3(signature = (width, spacing = None, kernel = "gaussian", region = None))]
    fn fields<'py>(
        &self,
        py: Python<'py>,
        width: f64,
        spacing: Option<f64>,
        kernel: &str,
        region: Option<(f64, f64, f64, f64)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::files::live_fields(py, self.world()?, width, spacing, kernel, region)
    }

    /// Closes the outputs (last fields frame, plots); the simulation cannot step afterwards.
    fn close(&mut self, py: Python<'_>) -> PyResult<()> {
        match self.run.take() {
            Some(r) => r.close().map_err(|f| failure(py, f)),
            None => Ok(()),
        }
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(
        &mut self,
        py: Python<'_>,
        _args: &Bound<'_, pyo3::types::PyTuple>,
    ) -> PyResult<bool> {
        self.close(py)?;
        Ok(false)
    }

    fn __repr__(&self) -> String {
        match &self.run {
            Some(r) => format!(
                "Simulation(t={} s, step {}, {} discs{})",
                r.world().time(),
                r.world().step_count(),
                r.world().particles().len(),
                r.dir()
                    .map_or(String::new(), |d| format!(", out='{}'", d.display()))
            ),
            None => "Simulation(closed)".into(),
        }
    }
}
