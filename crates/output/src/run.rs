//! [`RunOutput`]: the files of one run in one directory, written as the run goes.

use crate::atomic::{temp_target, write_atomic};
use crate::contacts::{contact_records, contacts_vtp_bytes};
use crate::csv::{header_full, sanitize_names, CsvWriter, SinkTotals};
use crate::error::OutputError;
use crate::plots::{write_series_plots, CellPlots, Series};
use crate::pvd::{read_pvd, write_pvd};
use crate::vtp::{vtp_bytes, WallSegment, ARC_CHORDS};
use crate::vtu::{vtu_bytes, SnapshotData};
use dem2d_engine::{DiscKind, Partner, StepSummary, Vec2, World};
use std::path::{Path, PathBuf};

/// File names inside a run directory, for scripts and for `dem2d render`.
pub mod names {
    /// The resolved scenario.
    pub const RUN_TOML: &str = "run.toml";
    /// The time series.
    pub const TIMESERIES: &str = "timeseries.csv";
    /// The collection of particle snapshots.
    pub const PARTICLES_PVD: &str = "particles.pvd";
    /// The walls at t = 0.
    pub const WALLS_VTP: &str = "walls.vtp";
    /// The collection of wall snapshots (only when a wall moves).
    pub const WALLS_PVD: &str = "walls.pvd";
    /// The energy plot.
    pub const ENERGY_PNG: &str = "energy.png";
    /// The disc-count plot.
    pub const PARTICLES_PNG: &str = "particles.png";
    /// The collection of contact snapshots.
    pub const CONTACTS_PVD: &str = "contacts.pvd";

    /// The particle snapshot number `k`: `particles_NNNNNN.vtu`.
    pub fn particles_vtu(k: usize) -> String {
        format!("particles_{k:06}.vtu")
    }

    /// The contacts of particle snapshot number `k`: `contacts_NNNNNN.vtp`.
    pub fn contacts_vtp(k: usize) -> String {
        format!("contacts_{k:06}.vtp")
    }

    /// The wall snapshot number `k`: `walls_NNNNNN.vtp`.
    pub fn walls_vtp(k: usize) -> String {
        format!("walls_{k:06}.vtp")
    }
}

/// The walls of `world` in their current positions, with the force of the last step.
pub fn wall_segments(world: &World) -> Vec<WallSegment> {
    let w = world.walls();
    let t = world.time();
    (0..w.len())
        .map(|k| {
            let wall = &w.walls[k];
            let points = match wall.as_arc() {
                None => vec![w.p[k], w.q[k]],
                Some(a) => {
                    let chords = (ARC_CHORDS as f64 * a.span / std::f64::consts::TAU).ceil();
                    wall.polyline(t, (chords as usize).max(4))
                }
            };
            WallSegment {
                name: wall.name.clone(),
                p: w.p[k],
                q: w.q[k],
                force: w.force[k],
                points,
            }
        })
        .collect()
}

/// Per disc, the sum of the magnitudes of its contact forces (N) over disc–disc and disc–wall
/// contacts, from [`World::for_each_contact`].
pub fn contact_force_sums(world: &World) -> Vec<f64> {
    let n = world.particles().len();
    let mut sum = vec![0.0; n];
    world.for_each_contact(|c| {
        let f = c.force.length();
        if let Some(s) = sum.get_mut(c.a) {
            *s += f;
        }
        if let Partner::Disc(j) = c.b {
            if let Some(s) = sum.get_mut(j) {
                *s += f;
            }
        }
    });
    sum
}

/// The output files of one run, in one directory.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let mut world: dem2d_engine::World = unimplemented!();
/// use dem2d_output::RunOutput;
/// let mut out = RunOutput::create("out".as_ref(), &world, "[time]\nend = 1.0\n")?;
/// for _ in 0..10 {
///     let summary = world.step_with_summary()?;
///     out.record(&world, &summary)?;
/// }
/// out.finish()?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct RunOutput {
    dir: PathBuf,
    csv: CsvWriter,
    snapshots: Vec<(f64, String)>,
    contact_snapshots: Vec<(f64, String)>,
    wall_snapshots: Vec<(f64, String)>,
    walls_move: bool,
    series: Series,
    /// Temperature, stress and profile plots of a periodic run.
    cells: CellPlots,
    /// The walls that drive discs, in wall order: their groups' columns in the time series.
    drivers: Vec<usize>,
    /// The arc walls, in wall order: their torque columns in the time series.
    arcs: Vec<usize>,
}

/// The indices of the arc walls, ascending.
fn arc_walls(world: &World) -> Vec<usize> {
    let w = world.walls();
    (0..w.len())
        .filter(|&k| w.walls[k].as_arc().is_some())
        .collect()
}

/// The indices of the walls that drive at least one disc, ascending.
fn driving_walls(world: &World) -> Vec<usize> {
    let mut drives = vec![false; world.walls().len()];
    for k in &world.particles().kind {
        if let DiscKind::Driven { wall, .. } = k {
            drives[*wall as usize] = true;
        }
    }
    (0..drives.len()).filter(|&k| drives[k]).collect()
}

impl RunOutput {
    /// Creates `dir` (and its parents), writes `run.toml` (`resolved_toml` under a header
    /// comment naming the dem2d version) and `walls.vtp` (the walls at their initial
    /// positions), and opens `timeseries.csv` with its header row. Snapshot files
    /// (`particles_*.vtu`, `contacts_*.vtp`, `walls_*.vtp`) left in `dir` by an earlier run are removed.
    pub fn create(dir: &Path, world: &World, resolved_toml: &str) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        remove_old_snapshots(dir, 0)?;
        write_run_toml(dir, resolved_toml)?;
        let walls = wall_segments(world);
        write_atomic(
            &dir.join(names::WALLS_VTP),
            &vtp_bytes(&walls, world.time()),
        )?;
        let wall_names: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
        let wall_names = sanitize_names(&wall_names);
        let drivers = driving_walls(world);
        let groups: Vec<String> = drivers.iter().map(|&k| wall_names[k].clone()).collect();
        let sinks = !world.sinks().is_empty();
        let arcs = arc_walls(world);
        let torques: Vec<String> = arcs.iter().map(|&k| wall_names[k].clone()).collect();
        let csv = CsvWriter::create_full(
            &dir.join(names::TIMESERIES),
            &wall_names,
            &torques,
            &groups,
            sinks,
        )?;
        write_pvd(&dir.join(names::PARTICLES_PVD), &[])?;
        write_pvd(&dir.join(names::CONTACTS_PVD), &[])?;
        let walls_move = world.walls().any_moving();
        if walls_move {
            write_pvd(&dir.join(names::WALLS_PVD), &[])?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            csv,
            drivers,
            arcs,
            snapshots: Vec::new(),
            contact_snapshots: Vec::new(),
            wall_snapshots: Vec::new(),
            walls_move,
            series: Series::default(),
            cells: CellPlots::new(world),
        })
    }

    /// Reopens the directory `dir` of a run written by [`Self::create`] to continue it with
    /// `world`, restored from a checkpoint: keeps what the run had written up to time `time`
    /// (s) and drops the rest, so that the continued run appends without duplicating or losing
    /// a row or a frame.
    ///
    /// - `timeseries.csv`: the header (checked against the walls of `world`) and the complete
    ///   rows with a time at most `time` are kept, byte for byte; later rows and a partial last
    ///   line are dropped (rewritten atomically). A missing file (a run with `csv = false`) is
    ///   created anew;
    /// - `particles.pvd`, `contacts.pvd`, `walls.pvd`: the data sets with a time at most
    ///   `time` are kept and the collections rewritten; the snapshot files after them
    ///   (`particles_NNNNNN.vtu`, `contacts_NNNNNN.vtp`, `walls_NNNNNN.vtp`, by number) are
    ///   removed, and numbering continues after the last one kept;
    /// - temporary files of interrupted atomic writes (`.NAME.tmp`) are removed;
    /// - `run.toml` and `walls.vtp` are left as they are ([`Self::rewrite_run_toml`]).
    ///
    /// The plots' series restarts from the rows kept.
    pub fn resume(dir: &Path, world: &World, time: f64) -> Result<Self, OutputError> {
        if !dir.join(names::RUN_TOML).is_file() {
            return Err(OutputError::format(
                dir,
                format!("not a dem2d run directory (no {})", names::RUN_TOML),
            ));
        }
        remove_temporaries(dir)?;
        let walls = wall_segments(world);
        let wall_names: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
        let wall_names = sanitize_names(&wall_names);
        let drivers = driving_walls(world);
        let groups: Vec<String> = drivers.iter().map(|&k| wall_names[k].clone()).collect();
        let arcs = arc_walls(world);
        let torques: Vec<String> = arcs.iter().map(|&k| wall_names[k].clone()).collect();
        let csv_path = dir.join(names::TIMESERIES);
        let mut series = Series::default();
        let sinks = !world.sinks().is_empty();
        let csv = if csv_path.exists() {
            let (csv, rows) =
                CsvWriter::resume_full(&csv_path, &wall_names, &torques, &groups, sinks, time)?;
            let head = header_full(&wall_names, &torques, &groups, sinks);
            if let Some(s) = Series::from_table(&head, &rows) {
                series = s;
            }
            csv
        } else {
            CsvWriter::create_full(&csv_path, &wall_names, &torques, &groups, sinks)?
        };
        let snapshots = kept_entries(&dir.join(names::PARTICLES_PVD), time, usize::MAX)?;
        let n = snapshots.len();
        let contact_snapshots = kept_entries(&dir.join(names::CONTACTS_PVD), time, n)?;
        let walls_move = world.walls().any_moving();
        let wall_snapshots = if walls_move {
            kept_entries(&dir.join(names::WALLS_PVD), time, n)?
        } else {
            Vec::new()
        };
        remove_old_snapshots(dir, n)?;
        write_pvd(&dir.join(names::CONTACTS_PVD), &contact_snapshots)?;
        write_pvd(&dir.join(names::PARTICLES_PVD), &snapshots)?;
        if walls_move {
            write_pvd(&dir.join(names::WALLS_PVD), &wall_snapshots)?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            csv,
            snapshots,
            contact_snapshots,
            wall_snapshots,
            walls_move,
            series,
            cells: CellPlots::new(world),
            drivers,
            arcs,
        })
    }

    /// Rewrites `run.toml` (atomically) with `resolved_toml`, e.g. when a resumed run has a
    /// new `time.end`.
    pub fn rewrite_run_toml(&self, resolved_toml: &str) -> Result<(), OutputError> {
        write_run_toml(&self.dir, resolved_toml)
    }

    /// Time (s) of the last time-series row or snapshot written (or kept on resuming), if any.
    pub fn last_time(&self) -> Option<f64> {
        let row = self.series.time.last().copied();
        let snap = self.snapshots.last().map(|(t, _)| *t);
        match (row, snap) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }

    /// The run directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Number of particle snapshots written so far.
    pub fn snapshot_count(&self) -> usize {
        self.snapshots.len()
    }

    /// Records a time-series row and a particle snapshot: see [`Self::record_row`] and
    /// [`Self::record_snapshot`].
    pub fn record(&mut self, world: &World, summary: &StepSummary) -> Result<(), OutputError> {
        self.record_row(world, summary)?;
        self.record_snapshot(world, summary)
    }

    /// Appends one row to `timeseries.csv` (flushed): the counts and energies of `summary`
    /// (the state at `summary.time`) and the force on each wall during the last step
    /// (`world.walls().force`).
    pub fn record_row(&mut self, world: &World, summary: &StepSummary) -> Result<(), OutputError> {
        let (f, t) = world.driven_forces();
        let groups: Vec<(Vec2, f64)> = (self.drivers.iter())
            .map(|&k| {
                (
                    f.get(k).copied().unwrap_or(Vec2::ZERO),
                    t.get(k).copied().unwrap_or(0.0),
                )
            })
            .collect();
        let sinks = (!world.sinks().is_empty()).then(|| SinkTotals {
            removed: world.sinks().iter().map(|k| k.removed).sum(),
            mass: world.sinks().iter().map(|k| k.mass_removed).sum(),
        });
        let torques: Vec<f64> = self.arcs.iter().map(|&k| world.walls().torque[k]).collect();
        self.csv
            .row_full(summary, &world.walls().force, &torques, &groups, sinks)?;
        self.series.push(summary);
        self.cells.push(world, summary);
        Ok(())
    }

    /// Writes the particle snapshot `particles_NNNNNN.vtu` (NNNNNN counts snapshots from 0) of
    /// the discs of `world`, stamped with `TIME = summary.time` and `CYCLE = summary.step`,
    /// and its contacts `contacts_NNNNNN.vtp` (every touching contact of
    /// [`World::for_each_contact`], see [`crate::contacts`]), and rewrites `particles.pvd` and
    /// `contacts.pvd`; when a wall moves, also `walls_NNNNNN.vtp` and
    /// `walls.pvd`.
    ///
    /// After `World::step_with_summary` the discs are one step past `summary.time` (positions
    /// x^{N+1}, velocities v^{N+½}): the snapshot is labelled with the summary's time so that it
    /// lines up with the time-series row, one Δt early.
    pub fn record_snapshot(
        &mut self,
        world: &World,
        summary: &StepSummary,
    ) -> Result<(), OutputError> {
        let k = self.snapshots.len();
        let p = world.particles();
        let cf = contact_force_sums(world);
        let fixed: Vec<u8> = (p.kind.iter())
            .map(|k| match k {
                DiscKind::Free => 0,
                DiscKind::Fixed => 1,
                DiscKind::Driven { .. } => 2,
            })
            .collect();
        let data = SnapshotData {
            time: summary.time,
            step: summary.step,
            id: &p.id,
            position: &p.position,
            velocity: &p.velocity,
            radius: &p.radius,
            omega: &p.omega,
            material: &p.material,
            contact_force: &cf,
            mass: &p.mass,
            fixed: &fixed,
        };
        // The contacts first: a reader that sees the particle snapshot in the pvd finds its
        // contacts file complete.
        let name = names::contacts_vtp(k);
        write_atomic(
            &self.dir.join(&name),
            &contacts_vtp_bytes(&contact_records(world), summary.time, summary.step),
        )?;
        self.contact_snapshots.push((summary.time, name));
        write_pvd(&self.dir.join(names::CONTACTS_PVD), &self.contact_snapshots)?;
        let name = names::particles_vtu(k);
        write_atomic(&self.dir.join(&name), &vtu_bytes(&data))?;
        self.snapshots.push((summary.time, name));
        write_pvd(&self.dir.join(names::PARTICLES_PVD), &self.snapshots)?;
        if self.walls_move {
            let name = names::walls_vtp(k);
            write_atomic(
                &self.dir.join(&name),
                &vtp_bytes(&wall_segments(world), summary.time),
            )?;
            self.wall_snapshots.push((summary.time, name));
            write_pvd(&self.dir.join(names::WALLS_PVD), &self.wall_snapshots)?;
        }
        Ok(())
    }

    /// Flushes the time series and writes `energy.png` and `particles.png`, and for a
    /// periodic run `temperature.png`, `stress.png` and (Lees–Edwards) `profile.png`
    /// ([`CellPlots`]; after a resume they cover the rows recorded since).
    pub fn finish(mut self) -> Result<(), OutputError> {
        self.csv.flush()?;
        write_series_plots(&self.dir, &self.series)?;
        self.cells.write(&self.dir)
    }
}

/// Writes `run.toml`: `resolved_toml` under a header comment naming the dem2d version.
fn write_run_toml(dir: &Path, resolved_toml: &str) -> Result<(), OutputError> {
    let header = format!(
        "# dem2d {} — the fully resolved scenario of this run (defaults filled in).\n\
         # Run it again with: dem2d run {}\n\n",
        env!("CARGO_PKG_VERSION"),
        names::RUN_TOML
    );
    write_atomic(
        &dir.join(names::RUN_TOML),
        format!("{header}{resolved_toml}").as_bytes(),
    )
}

/// The number of a snapshot file of ours (`particles_NNNNNN.vtu`, `contacts_NNNNNN.vtp`,
/// `walls_NNNNNN.vtp`), `None` for other names.
fn snapshot_number(name: &str) -> Option<usize> {
    let digits = |prefix: &str, ext: &str| {
        name.strip_prefix(prefix)
            .and_then(|r| r.strip_suffix(ext))
            .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
    };
    digits("particles_", ".vtu")
        .or_else(|| digits("contacts_", ".vtp"))
        .or_else(|| digits("walls_", ".vtp"))
        .map(|d| d.parse().unwrap_or(usize::MAX))
}

/// Removes the snapshot files of ours numbered `from` or more from `dir`.
fn remove_old_snapshots(dir: &Path, from: usize) -> Result<(), OutputError> {
    let entries = std::fs::read_dir(dir).map_err(|e| OutputError::io(dir, e))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if snapshot_number(&name).is_some_and(|k| k >= from) {
            std::fs::remove_file(entry.path()).map_err(|e| OutputError::io(entry.path(), e))?;
        }
    }
    Ok(())
}

/// Removes the temporary files `.NAME.tmp` that an interrupted [`write_atomic`] of one of our
/// files left in `dir`.
fn remove_temporaries(dir: &Path) -> Result<(), OutputError> {
    let entries = std::fs::read_dir(dir).map_err(|e| OutputError::io(dir, e))?;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let ours = temp_target(&name).is_some_and(|n| {
            snapshot_number(n).is_some()
                || n.ends_with(".pvd")
                || [
                    names::RUN_TOML,
                    names::TIMESERIES,
                    names::WALLS_VTP,
                    names::ENERGY_PNG,
                    names::PARTICLES_PNG,
                ]
                .contains(&n)
        });
        if ours {
            std::fs::remove_file(entry.path()).map_err(|e| OutputError::io(entry.path(), e))?;
        }
    }
    Ok(())
}

/// The first data sets of the collection `pvd` (at most `limit`) with a time at most `time`
/// (s), as (time, file name); empty if the collection does not exist. The k-th must be the
/// snapshot numbered k, as [`RunOutput::record_snapshot`] writes them.
fn kept_entries(pvd: &Path, time: f64, limit: usize) -> Result<Vec<(f64, String)>, OutputError> {
    if !pvd.exists() {
        return Ok(Vec::new());
    }
    let mut kept = Vec::new();
    for (k, (t, path)) in read_pvd(pvd)?.into_iter().enumerate() {
        if t > time || k >= limit {
            break;
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if snapshot_number(&name) != Some(k) {
            return Err(OutputError::format(
                pvd,
                format!("data set {k} is `{name}`, not snapshot number {k}"),
            ));
        }
        kept.push((t, name));
    }
    Ok(kept)
}
