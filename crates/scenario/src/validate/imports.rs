//! `[[imports]]`: discs from the final state of an earlier dem2d run or from a CSV table.
//!
//! A run's final state is its newest checkpoint (`DIR/checkpoints/`, written at the end of
//! every run with `output.checkpoint_interval`): positions, velocities, angles, spins, radii,
//! materials (by name), ids, and the contact history. Without a checkpoint it is its newest
//! snapshot (`DIR/particles_NNNNNN.vtu`, materials named by `DIR/run.toml`), which has no
//! angles and no history. Materials are matched to this scenario's by name.
//!
//! The first import, when it is a run read from a checkpoint with the same normal-force mode,
//! also carries the contact history ([`ImportHistory`]): disc–disc springs always (remapped
//! when `region` drops discs), disc–wall springs and the broad phase's bookkeeping only when
//! nothing else changes — no disc dropped, no other initial disc, and walls identical to the
//! run's (names, end points, materials, all fixed). Then the continued run is bit-identical to
//! the run that never stopped, given the same physics.
//!
//! Imported discs are checked as other initial discs are, but with the overlap relaxed to
//! `overlap_tolerance` of the smaller radius (default `contact.max_overlap_ratio`, the limit
//! the run that made them was held to), since settled discs overlap by design.

use super::{Grid, V};
use crate::error::ScenarioError;
use crate::schema::ImportFile;
use dem2d_checkpoint::{latest_checkpoint, read_checkpoint};
use dem2d_engine::contact::store::{PairList, WallContactList};
use dem2d_engine::{Aabb, DiscInit, DiscKind, NormalForceMode, Vec2, Wall, WorldState};
use std::path::Path;

/// The contact history and bookkeeping carried from a checkpoint (see the module docs).
#[derive(Debug, Clone)]
pub struct ImportHistory {
    /// Number of imported discs the rows cover (the first discs of the world).
    pub discs: usize,
    /// Their ids and angles (rad).
    pub id: Vec<u32>,
    /// Angles (rad).
    pub theta: Vec<f64>,
    /// The run's next disc id.
    pub next_id: u32,
    /// Disc–disc candidates with history.
    pub pairs: PairList,
    /// Disc–wall candidates with history and the rest of the bookkeeping, when the state is
    /// carried whole (see [`Carried`]).
    pub carried: Option<Carried>,
}

/// What a checkpoint import carries when nothing but the discs' source changes.
#[derive(Debug, Clone)]
pub struct Carried {
    /// Disc–wall candidates with history.
    pub wall_contacts: WallContactList,
    /// Disc positions at the last build (m), shifted.
    pub x_build: Vec<Vec2>,
    /// Wall end points at the last build (m).
    pub wall_p_build: Vec<Vec2>,
    /// Wall end points at the last build (m).
    pub wall_q_build: Vec<Vec2>,
    /// Largest squared displacement since the last build (m²).
    pub max_disp2: f64,
    /// Whether the next step must rebuild.
    pub needs_rebuild: bool,
    /// Builds so far.
    pub builds: u64,
}

/// The discs of one import, before their checks.
pub(crate) struct Imported {
    pub discs: Vec<DiscInit>,
    /// Which of them are fixed (a `fixed` column of 1, or a fixed disc of the run).
    pub fixed: Vec<bool>,
    /// Where each disc comes from, for messages: a file's line, or a run's disc id.
    pub labels: Vec<String>,
    /// The fraction of the smaller radius two of them, or one and a wall, may overlap.
    pub tolerance: f64,
    /// The full checkpoint state, for the history of the first import.
    state: Option<(WorldState, Vec<u32>, Vec2)>,
}

/// Reads import `i` (files, materials by name, shift, region, velocities).
pub(crate) fn read_import(
    v: &V<'_>,
    i: usize,
    imp: &ImportFile,
    max_overlap_ratio: f64,
) -> Result<Imported, ScenarioError> {
    let key = |k: &str| format!("imports[{i}].{k}");
    let shift = v.pair(&key("shift"), imp.shift.unwrap_or([0.0, 0.0]))?;
    let region = imp
        .region
        .map(|r| v.region(&key("region"), r))
        .transpose()?;
    let tolerance = imp.overlap_tolerance.unwrap_or(max_overlap_ratio);
    if !(tolerance.is_finite() && (0.0..=max_overlap_ratio).contains(&tolerance)) {
        return Err(v.err(
            &key("overlap_tolerance"),
            format!("{tolerance} is outside [0, max_overlap_ratio = {max_overlap_ratio}]"),
            "a fraction of the smaller radius from 0 to contact.max_overlap_ratio (a larger \
             overlap would stop the run at its first step)",
        ));
    }
    let default_material = imp
        .material
        .as_ref()
        .map(|m| v.material(&key("material"), m))
        .transpose()?;
    let (mut discs, mut labels, state, mut fixed) = match (&imp.run, &imp.csv) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(v.err(
                &format!("imports[{i}]"),
                format!(
                    "{} given",
                    if imp.run.is_some() {
                        "both `run` and `csv` are"
                    } else {
                        "neither `run` nor `csv` is"
                    }
                ),
                "one of `run = \"DIR\"` (a dem2d run's output folder) or `csv = \"FILE\"`",
            ))
        }
        (Some(dir), None) => {
            if imp.material.is_some() {
                return Err(v.err(
                    &key("material"),
                    "a run's discs have their own materials".into(),
                    "`material` only with `csv` (the material of rows without one)",
                ));
            }
            read_run(v, &key("run"), Path::new(dir))?
        }
        (None, Some(file)) => {
            let (discs, labels, fixed) =
                read_csv(v, &key("csv"), Path::new(file), default_material)?;
            (discs, labels, None, fixed)
        }
    };
    let zero = imp.zero_velocities.unwrap_or(false);
    let mut keep = Vec::with_capacity(discs.len());
    for d in &mut discs {
        d.position += shift;
        if zero {
            d.velocity = Vec2::ZERO;
            d.omega = 0.0;
        }
        keep.push(region.is_none_or(|r| r.contains(d.position)));
    }
    let mut map = vec![u32::MAX; discs.len()];
    let mut n = 0u32;
    for (k, &kp) in keep.iter().enumerate() {
        if kp {
            map[k] = n;
            n += 1;
        }
    }
    let mut it = keep.iter();
    discs.retain(|_| *it.next().unwrap_or(&false));
    let mut it = keep.iter();
    labels.retain(|_| *it.next().unwrap_or(&false));
    let mut it = keep.iter();
    fixed.retain(|_| *it.next().unwrap_or(&false));
    if discs.is_empty() {
        return Err(v.err(
            &key(if region.is_some() { "region" } else { "run" }),
            "no disc to import".into(),
            "a run or table with discs, and a region containing some of their centres",
        ));
    }
    Ok(Imported {
        discs,
        fixed,
        labels,
        tolerance,
        state: state.map(|s| (s, map, shift)),
    })
}

/// The discs of a run's final state: its newest checkpoint, else its newest snapshot.
type RunDiscs = (Vec<DiscInit>, Vec<String>, Option<WorldState>, Vec<bool>);

/// The final state of a finished dem2d run, as [`read_final_state`] finds it.
#[derive(Debug, Clone)]
pub struct FinalState {
    /// The file read: the newest checkpoint, else the newest snapshot.
    pub source: std::path::PathBuf,
    /// The run's material names, in index order.
    pub materials: Vec<String>,
    /// The discs, their materials as indices into `materials`, with their ids.
    pub discs: Vec<(u32, DiscInit)>,
    /// The complete state, when read from a checkpoint.
    pub state: Option<WorldState>,
    /// Per disc: 0 free, 1 fixed, 2 driven by a wall (all 0 from a snapshot written without
    /// the `fixed` array).
    pub fixed: Vec<u8>,
}

/// The final state of the run in output folder `dir`: its newest checkpoint
/// (`checkpoints/`), else its newest snapshot (`particles_NNNNNN.vtu`, with the material
/// names of `run.toml`). Fails with a message naming the file and what was wrong.
pub fn read_final_state(dir: &Path) -> Result<FinalState, String> {
    if !dir.is_dir() {
        return Err(format!("`{}` is not a directory", dir.display()));
    }
    let ck_dir = dir.join("checkpoints");
    let newest = if ck_dir.is_dir() {
        latest_checkpoint(&ck_dir).map_err(|e| e.to_string())?
    } else {
        None
    };
    if let Some(path) = newest {
        let state = read_checkpoint(&path).map_err(|e| e.to_string())?;
        let p = &state.particles;
        let discs = (0..p.len())
            .map(|k| {
                let d = DiscInit {
                    position: p.position[k],
                    velocity: p.velocity[k],
                    omega: p.omega[k],
                    radius: p.radius[k],
                    material: p.material[k] as usize,
                };
                (p.id[k], d)
            })
            .collect();
        let fixed = (p.kind.iter())
            .map(|k| match k {
                DiscKind::Free => 0,
                DiscKind::Fixed => 1,
                DiscKind::Driven { .. } => 2,
            })
            .collect();
        return Ok(FinalState {
            source: path,
            materials: state.materials.iter().map(|m| m.name.clone()).collect(),
            discs,
            state: Some(state),
            fixed,
        });
    }
    let snapshot = newest_snapshot(dir).ok_or_else(|| {
        format!(
            "`{}` has neither a checkpoint (checkpoints/) nor a snapshot (particles_*.vtu)",
            dir.display()
        )
    })?;
    let s = dem2d_output::read_snapshot(&snapshot).map_err(|e| e.to_string())?;
    let materials = run_material_names(&dir.join("run.toml"))?;
    let mut discs = Vec::with_capacity(s.len());
    for k in 0..s.len() {
        let m = s.material[k] as usize;
        if m >= materials.len() {
            return Err(format!(
                "{}: disc {} has material index {m}, but run.toml names {} materials",
                snapshot.display(),
                s.id[k],
                materials.len()
            ));
        }
        let d = DiscInit {
            position: s.position[k],
            velocity: s.velocity[k],
            omega: s.omega[k],
            radius: s.radius[k],
            material: m,
        };
        discs.push((s.id[k], d));
    }
    let fixed = if s.fixed.is_empty() {
        vec![0; s.len()]
    } else {
        s.fixed.clone()
    };
    Ok(FinalState {
        source: snapshot,
        materials,
        discs,
        state: None,
        fixed,
    })
}

fn read_run(v: &V<'_>, key: &str, dir: &Path) -> Result<RunDiscs, ScenarioError> {
    let f = read_final_state(dir).map_err(|problem| {
        v.err(
            key,
            problem,
            "the output folder of a finished dem2d run (with checkpoints/ or particles_*.vtu)",
        )
    })?;
    let map = material_map(v, key, &f.materials, &f.source)?;
    let mut discs = Vec::with_capacity(f.discs.len());
    let mut labels = Vec::with_capacity(f.discs.len());
    for (k, (id, d)) in f.discs.iter().enumerate() {
        if f.fixed[k] == 2 {
            return Err(v.err(
                key,
                format!(
                    "disc id {id} of {} moves with a wall: driven discs are not imported",
                    f.source.display()
                ),
                "a run without `moves_with` discs (fixed and free discs are imported)",
            ));
        }
        discs.push(DiscInit {
            material: map[d.material],
            ..*d
        });
        labels.push(format!("disc id {id} of {}", f.source.display()));
    }
    let fixed = f.fixed.iter().map(|&k| k == 1).collect();
    Ok((discs, labels, f.state, fixed))
}

/// The snapshot with the highest number in `dir`.
fn newest_snapshot(dir: &Path) -> Option<std::path::PathBuf> {
    let mut best: Option<(u64, std::path::PathBuf)> = None;
    for e in std::fs::read_dir(dir).ok()?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(k) = name
            .strip_prefix("particles_")
            .and_then(|n| n.strip_suffix(".vtu"))
            .and_then(|n| n.parse::<u64>().ok())
        else {
            continue;
        };
        if best.as_ref().is_none_or(|(b, _)| k > *b) {
            best = Some((k, e.path()));
        }
    }
    best.map(|(_, p)| p)
}

/// The material names of a run, in index order, from its `run.toml`.
fn run_material_names(path: &Path) -> Result<Vec<String>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        format!(
            "{}: cannot read it to name the materials: {e}",
            path.display()
        )
    })?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let names = table
        .get("materials")
        .and_then(|m| m.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|m| m.get("name").and_then(|n| n.as_str()).map(str::to_string))
                .collect::<Vec<_>>()
        })
        .unwrap_or_default();
    if names.is_empty() {
        return Err(format!("{}: no [[materials]] with names", path.display()));
    }
    Ok(names)
}

/// This scenario's material index for each of the run's material `names`.
fn material_map(
    v: &V<'_>,
    key: &str,
    names: &[String],
    source: &Path,
) -> Result<Vec<usize>, ScenarioError> {
    names
        .iter()
        .map(|n| {
            v.names.iter().position(|m| m == n).ok_or_else(|| {
                v.err(
                    key,
                    format!(
                        "material `{n}` of {} is not defined in this scenario",
                        source.display()
                    ),
                    "a [[materials]] entry of the same name for every material of the run",
                )
            })
        })
        .collect()
}

/// The discs of a CSV table, their labels (file and line) and which are fixed.
type CsvDiscs = (Vec<DiscInit>, Vec<String>, Vec<bool>);

fn read_csv(
    v: &V<'_>,
    key: &str,
    path: &Path,
    default_material: Option<usize>,
) -> Result<CsvDiscs, ScenarioError> {
    let rows = dem2d_output::read_discs_csv(path).map_err(|e| {
        v.err(
            key,
            e.to_string(),
            "a CSV table with columns x, y, radius (m) and optionally vx, vy (m/s), omega \
             (rad/s), material (a name), fixed (0/1); finite numbers, radius > 0",
        )
    })?;
    let mut discs = Vec::with_capacity(rows.len());
    for r in &rows {
        let row = || format!("{}, line {}", path.display(), r.line);
        let material = match (&r.material, default_material) {
            (Some(name), _) => v.names.iter().position(|m| m == name).ok_or_else(|| {
                v.err(
                    key,
                    format!("{}, column `material`: unknown material `{name}`", row()),
                    "the name of a [[materials]] entry",
                )
            })?,
            (None, Some(m)) => m,
            (None, None) => {
                return Err(v.err(
                    key,
                    format!(
                        "{}: no material (no `material` column or an empty cell)",
                        row()
                    ),
                    "a `material` column, or `material = \"NAME\"` in the [[imports]] entry",
                ))
            }
        };
        discs.push(DiscInit {
            position: Vec2::new(r.x, r.y),
            velocity: Vec2::new(r.vx, r.vy),
            omega: r.omega,
            radius: r.radius,
            material,
        });
    }
    let labels = (rows.iter())
        .map(|r| format!("{} line {}", path.display(), r.line))
        .collect();
    let fixed = rows.iter().map(|r| r.fixed).collect();
    Ok((discs, labels, fixed))
}

/// Checks the imported discs `range` of `discs` against each other (through `grid`, which
/// holds the discs before them), the walls and the bound, with the import's tolerance.
#[allow(clippy::too_many_arguments)]
pub(crate) fn check_imported(
    v: &V<'_>,
    key: &str,
    discs: &[DiscInit],
    range: std::ops::Range<usize>,
    labels: &[String],
    tolerance: f64,
    grid: &mut Grid,
    walls: &[Wall],
    bound: Option<Aabb>,
    bound_name: &str,
) -> Result<(), ScenarioError> {
    let first = range.start;
    let allowed = format!(
        "imported discs overlapping each other or a wall by at most overlap_tolerance = \
         {tolerance} of the smaller radius, inside {bound_name}"
    );
    for k in range {
        let d = &discs[k];
        let at = |d: &DiscInit| format!("({}, {})", d.position.x, d.position.y);
        for w in walls {
            let dist = super::arcs::distance_squared_to_wall(d.position, w).sqrt();
            if dist < d.radius * (1.0 - tolerance) {
                return Err(v.err(
                    key,
                    format!(
                        "imported disc ({}) at {} with radius {} m crosses wall `{}` (centre \
                         {dist:.4e} m from it)",
                        labels[k - first],
                        at(d),
                        d.radius,
                        w.name
                    ),
                    &allowed,
                ));
            }
        }
        if let Some(b) = bound {
            let m = d.radius * (1.0 - tolerance);
            let tol = 1e-9 * (b.size().x + b.size().y);
            let p = d.position;
            let inside = p.x - m >= b.min.x - tol
                && p.x + m <= b.max.x + tol
                && p.y - m >= b.min.y - tol
                && p.y + m <= b.max.y + tol;
            if !inside {
                return Err(v.err(
                    key,
                    format!(
                        "imported disc ({}) at {} with radius {} m is outside {bound_name}",
                        labels[k - first],
                        at(d),
                        d.radius
                    ),
                    &allowed,
                ));
            }
        }
        let mut clash = None;
        grid.near(d.position, |j| {
            let o = &discs[j];
            let overlap = d.radius + o.radius - (d.position - o.position).length();
            let limit = if j >= first {
                tolerance
            } else {
                super::OVERLAP_TOLERANCE
            };
            if overlap > limit * d.radius.min(o.radius) {
                clash = Some((j, overlap));
                false
            } else {
                true
            }
        });
        if let Some((j, overlap)) = clash {
            let o = &discs[j];
            return Err(v.err(
                key,
                format!(
                    "imported disc ({}) at {} overlaps {} at {} by {overlap:.4e} m ({:.4} of the \
                     smaller radius)",
                    labels[k - first],
                    at(d),
                    if j >= first {
                        format!("imported disc ({})", labels[j - first])
                    } else {
                        format!("disc {j}")
                    },
                    at(o),
                    overlap / d.radius.min(o.radius)
                ),
                &allowed,
            ));
        }
        grid.insert(k, d.position);
    }
    Ok(())
}

/// The history of the first import, if it is a checkpoint's (see the module docs). `pure`:
/// no disc dropped, no other initial disc; `walls` and `mode` are this scenario's.
pub(crate) fn history(
    imported: &mut Imported,
    others: bool,
    walls: &[Wall],
    material_names: &[String],
    mode: NormalForceMode,
) -> Option<ImportHistory> {
    let (state, map, shift) = imported.state.take()?;
    if state.params.normal_force != mode {
        return None;
    }
    let n = imported.discs.len();
    let dropped = map.len() != n;
    let keep = |k: usize| map[k] != u32::MAX;
    let p = &state.particles;
    let id: Vec<u32> = (0..p.len()).filter(|&k| keep(k)).map(|k| p.id[k]).collect();
    let theta: Vec<f64> = (0..p.len())
        .filter(|&k| keep(k))
        .map(|k| p.theta[k])
        .collect();
    let pairs = remap_pairs(&state.pairs, &map, n)?;
    let same_walls = walls.len() == state.walls.len()
        && walls.iter().zip(&state.walls).all(|(a, b)| {
            a.name == b.name
                && a.p == b.p
                && a.q == b.q
                && a.motion.is_fixed()
                && b.motion.is_fixed()
                && material_names.get(a.material)
                    == state.materials.get(b.material).map(|m| &m.name)
        });
    let carried = (!dropped && !others && same_walls && shift == Vec2::ZERO).then(|| Carried {
        wall_contacts: state.wall_contacts.clone(),
        x_build: state.x_build.clone(),
        wall_p_build: state.wall_p_build.clone(),
        wall_q_build: state.wall_q_build.clone(),
        max_disp2: state.max_disp2,
        needs_rebuild: state.needs_rebuild,
        builds: state.builds,
    });
    Some(ImportHistory {
        discs: n,
        id,
        theta,
        next_id: state.next_id,
        pairs,
        carried,
    })
}

/// The pair list of the discs kept by `map` (old → new index, `u32::MAX` dropped; order
/// kept), `None` when its rows do not cover the discs (a checkpoint taken before any step).
fn remap_pairs(pairs: &PairList, map: &[u32], n: usize) -> Option<PairList> {
    if pairs.discs() != map.len() {
        return None;
    }
    let mut out = PairList {
        first: vec![0],
        j: Vec::new(),
        state: Vec::new(),
        f_n: Vec::new(),
        incremental: pairs.incremental,
        // The contact models' history slots, when the run kept them (the world that takes
        // the pairs keeps them if it has such models, `World::from_state`).
        model: Vec::new(),
        general: pairs.general && pairs.model.len() == pairs.j.len(),
        live: Default::default(),
    };
    for i in 0..pairs.discs() {
        if map[i] == u32::MAX {
            continue;
        }
        for k in pairs.row(i) {
            let j = map[pairs.j[k] as usize];
            if j != u32::MAX {
                out.j.push(j);
                out.state.push(pairs.state[k]);
                if pairs.incremental {
                    out.f_n.push(pairs.f_n[k]);
                }
                if out.general {
                    out.model.push(pairs.model[k]);
                }
            }
        }
        out.first.push(out.j.len() as u32);
    }
    (out.discs() == n).then_some(out)
}
