//! The time series `timeseries.csv`: one header row, then one row per recorded step, flushed
//! after each row so that a crash keeps every row written so far.
//!
//! The header is written atomically with the file; rows are appended (rewriting the file per
//! row would cost O(rows²)). A kill or a full disk can therefore leave a partial last line: a
//! line without its terminating newline is an interrupted write, and [`read_timeseries`] and
//! [`CsvWriter::resume`] drop it.
//!
//! Columns: `time` (s), `step`, `particles`, `contacts`, `wall_contacts`, `kinetic_energy`,
//! `rotational_energy`, `elastic_energy`, `potential_energy`, `total_energy` (J),
//! `max_overlap_ratio` (dimensionless), `stress_xx`, `stress_xy`, `stress_yy` (N/m, the
//! domain's mean stress, tension positive, NaN without a `[domain]`), `granular_temperature`
//! (m²/s²; both from [`dem2d_engine::cell_stress`]), then `force_x_<wall>`, `force_y_<wall>` (N) for each
//! wall, the force the discs exert on it, wall names sanitised by [`sanitize_names`]; then
//! `torque_<wall>` (N·m) for each arc wall (`[[arcs]]`, `[[drums]]`), the torque the discs exert
//! on it about its centre, counter-clockwise positive; then, for each wall that drives discs (`moves_with`), `force_x_<wall>_discs`, `force_y_<wall>_discs`
//! (N) and `torque_<wall>_discs` (N·m, about the wall's centre of rotation, or its start point
//! for a translating wall): what the free discs exert on the discs it drives; then, when the
//! run has sinks, `sink_removed` (discs removed by all sinks since t = 0, cumulative),
//! `sink_mass_removed` (their mass, kg), `sink_rate` (discs/s) and `sink_mass_rate` (kg/s):
//! the discharge over the output interval, (count − count at the row before) / (time − time
//! of the row before), NaN in the first row. The counts are those at the end of the step
//! that starts at the row's time.

use crate::atomic::write_atomic;
use crate::error::OutputError;
use crate::num::fmt_f64;
use dem2d_engine::{StepSummary, Vec2};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The fixed columns, before the wall forces.
pub const BASE_COLUMNS: [&str; 15] = [
    "time",
    "step",
    "particles",
    "contacts",
    "wall_contacts",
    "kinetic_energy",
    "rotational_energy",
    "elastic_energy",
    "potential_energy",
    "total_energy",
    "max_overlap_ratio",
    "stress_xx",
    "stress_xy",
    "stress_yy",
    "granular_temperature",
];

/// Column-safe wall names: ASCII letters, digits and `_` kept, anything else becomes `_`; an
/// empty name becomes `wall<k>`; a repeated name gets `_2`, `_3`, … appended.
pub fn sanitize_names<S: AsRef<str>>(names: &[S]) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for (k, n) in names.iter().enumerate() {
        let mut s: String = n
            .as_ref()
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if s.is_empty() {
            s = format!("wall{k}");
        }
        let base = s.clone();
        let mut i = 2;
        while out.contains(&s) {
            s = format!("{base}_{i}");
            i += 1;
        }
        out.push(s);
    }
    out
}

/// The header row for walls named `names` (already sanitised).
pub fn header(names: &[String]) -> Vec<String> {
    header_with_groups(names, &[])
}

/// The header row for walls named `names` and groups of driven discs named after the walls
/// `groups` that drive them (both sanitised).
pub fn header_with_groups(names: &[String], groups: &[String]) -> Vec<String> {
    header_full(names, &[], groups, false)
}

/// The columns of the sinks' discharge, after the driven groups' (when the run has sinks).
pub const SINK_COLUMNS: [&str; 4] = [
    "sink_removed",
    "sink_mass_removed",
    "sink_rate",
    "sink_mass_rate",
];

/// The header row for walls `names`, the torques of the arc walls `torques`, driven groups
/// `groups` (all sanitised) and, if `sinks`, the [`SINK_COLUMNS`].
pub fn header_full(
    names: &[String],
    torques: &[String],
    groups: &[String],
    sinks: bool,
) -> Vec<String> {
    let mut h: Vec<String> = BASE_COLUMNS.iter().map(|s| s.to_string()).collect();
    for n in names {
        h.push(format!("force_x_{n}"));
        h.push(format!("force_y_{n}"));
    }
    for n in torques {
        h.push(format!("torque_{n}"));
    }
    for g in groups {
        h.push(format!("force_x_{g}_discs"));
        h.push(format!("force_y_{g}_discs"));
        h.push(format!("torque_{g}_discs"));
    }
    if sinks {
        h.extend(SINK_COLUMNS.iter().map(|s| s.to_string()));
    }
    h
}

/// What the sinks of a run have removed so far, for a time-series row.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SinkTotals {
    /// Discs removed by all sinks since t = 0.
    pub removed: u64,
    /// Their mass (kg).
    pub mass: f64,
}

/// An open `timeseries.csv`.
#[derive(Debug)]
pub struct CsvWriter {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
    walls: usize,
    torques: usize,
    groups: usize,
    /// Whether the rows carry the [`SINK_COLUMNS`].
    sinks: bool,
    /// Time (s), count and mass (kg) of the sinks at the last row written or kept.
    sink_prev: Option<(f64, f64, f64)>,
}

impl CsvWriter {
    /// Creates (replaces) `path` holding the header for walls named `names` (sanitised),
    /// written atomically, and opens it for appending rows.
    pub fn create(path: &Path, names: &[String]) -> Result<Self, OutputError> {
        Self::create_with_groups(path, names, &[])
    }

    /// As [`Self::create`], with the columns of the driven groups of walls `groups`.
    pub fn create_with_groups(
        path: &Path,
        names: &[String],
        groups: &[String],
    ) -> Result<Self, OutputError> {
        Self::create_full(path, names, &[], groups, false)
    }

    /// As [`Self::create_with_groups`], with the torque columns of the arc walls `torques`
    /// and the [`SINK_COLUMNS`] if `sinks`.
    pub fn create_full(
        path: &Path,
        names: &[String],
        torques: &[String],
        groups: &[String],
        sinks: bool,
    ) -> Result<Self, OutputError> {
        let h = header_full(names, torques, groups, sinks);
        write_atomic(path, format!("{}\n", h.join(",")).as_bytes())?;
        Self::append(path, names.len(), torques.len(), groups.len(), sinks)
    }

    /// Opens an existing `path` with `walls` wall, `torques` torque and `groups` group columns
    /// (and the sink columns if `sinks`) for appending.
    fn append(
        path: &Path,
        walls: usize,
        torques: usize,
        groups: usize,
        sinks: bool,
    ) -> Result<Self, OutputError> {
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| OutputError::io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            walls,
            torques,
            groups,
            sinks,
            sink_prev: None,
        })
    }

    /// Reopens the time series `path` of a run being resumed: keeps the header (which must be
    /// the one for walls named `names`) and the complete rows whose time is at most `time`
    /// (s), dropping later rows and a partial last line, rewrites the file atomically with
    /// them (byte for byte as they were) and opens it for appending. Returns the writer and
    /// the rows kept, as numbers.
    pub fn resume(
        path: &Path,
        names: &[String],
        time: f64,
    ) -> Result<(Self, Vec<Vec<f64>>), OutputError> {
        Self::resume_with_groups(path, names, &[], time)
    }

    /// As [`Self::resume`], with the columns of the driven groups of walls `groups`.
    pub fn resume_with_groups(
        path: &Path,
        names: &[String],
        groups: &[String],
        time: f64,
    ) -> Result<(Self, Vec<Vec<f64>>), OutputError> {
        Self::resume_full(path, names, &[], groups, false, time)
    }

    /// As [`Self::resume_with_groups`], with the torque columns of the arc walls `torques` and
    /// the [`SINK_COLUMNS`] if `sinks`: the discharge rate of the next row is taken against
    /// the last row kept.
    pub fn resume_full(
        path: &Path,
        names: &[String],
        torques: &[String],
        groups: &[String],
        sinks: bool,
        time: f64,
    ) -> Result<(Self, Vec<Vec<f64>>), OutputError> {
        let text = std::fs::read_to_string(path).map_err(|e| OutputError::io(path, e))?;
        let header = header_full(names, torques, groups, sinks);
        let columns = header.len();
        let head = header.join(",");
        let mut lines = complete_lines(&text);
        match lines.next() {
            Some(h) if h.trim_end() == head => {}
            Some(h) => {
                return Err(OutputError::format(
                    path,
                    format!("header `{h}` does not match the run's walls (expected `{head}`)"),
                ))
            }
            None => return Err(OutputError::format(path, "empty file: no header row")),
        }
        let mut kept = format!("{head}\n");
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let row = parse_row(path, line, k + 2, columns)?;
            if row[0] > time {
                break;
            }
            kept.push_str(line);
            kept.push('\n');
            rows.push(row);
        }
        write_atomic(path, kept.as_bytes())?;
        let mut w = Self::append(path, names.len(), torques.len(), groups.len(), sinks)?;
        if sinks {
            let at = columns - SINK_COLUMNS.len();
            w.sink_prev = rows.last().map(|r| (r[0], r[at], r[at + 1]));
        }
        Ok((w, rows))
    }

    fn write_line(&mut self, line: &str) -> Result<(), OutputError> {
        writeln!(self.out, "{line}")
            .and_then(|_| self.out.flush())
            .map_err(|e| OutputError::io(&self.path, e))
    }

    /// Appends the row of `s` with the wall forces `forces` (N), and flushes.
    pub fn row(&mut self, s: &StepSummary, forces: &[Vec2]) -> Result<(), OutputError> {
        self.row_with_groups(s, forces, &[])
    }

    /// Appends the row of `s` with the wall forces `forces` (N) and each driven group's force
    /// (N) and torque (N·m), and flushes.
    pub fn row_with_groups(
        &mut self,
        s: &StepSummary,
        forces: &[Vec2],
        groups: &[(Vec2, f64)],
    ) -> Result<(), OutputError> {
        self.row_full(s, forces, &[], groups, None)
    }

    /// As [`Self::row_with_groups`], with the arc walls' torques `torques` (N·m) and what the
    /// sinks removed so far (required by a writer with sink columns, refused by one without).
    pub fn row_full(
        &mut self,
        s: &StepSummary,
        forces: &[Vec2],
        torques: &[f64],
        groups: &[(Vec2, f64)],
        sinks: Option<SinkTotals>,
    ) -> Result<(), OutputError> {
        if torques.len() != self.torques {
            return Err(OutputError::format(
                &self.path,
                format!(
                    "{} arc torques for {} torque columns",
                    torques.len(),
                    self.torques
                ),
            ));
        }
        if sinks.is_some() != self.sinks {
            return Err(OutputError::format(
                &self.path,
                format!(
                    "sink totals {} for a time series {} sink columns",
                    if sinks.is_some() { "given" } else { "missing" },
                    if self.sinks { "with" } else { "without" }
                ),
            ));
        }
        if groups.len() != self.groups {
            return Err(OutputError::format(
                &self.path,
                format!(
                    "{} driven groups for {} group columns",
                    groups.len(),
                    self.groups
                ),
            ));
        }
        if forces.len() != self.walls {
            return Err(OutputError::format(
                &self.path,
                format!(
                    "{} wall forces for {} wall columns",
                    forces.len(),
                    self.walls
                ),
            ));
        }
        let mut cells = vec![
            fmt_f64(s.time),
            s.step.to_string(),
            s.particles.to_string(),
            s.contacts.to_string(),
            s.wall_contacts.to_string(),
            fmt_f64(s.kinetic_energy),
            fmt_f64(s.rotational_energy),
            fmt_f64(s.elastic_energy),
            fmt_f64(s.potential_energy),
            fmt_f64(s.total_energy()),
            fmt_f64(s.max_overlap_ratio),
            fmt_f64(s.stress.map_or(f64::NAN, |t| t[0])),
            fmt_f64(s.stress.map_or(f64::NAN, |t| t[1])),
            fmt_f64(s.stress.map_or(f64::NAN, |t| t[2])),
            fmt_f64(s.granular_temperature),
        ];
        for f in forces {
            cells.push(fmt_f64(f.x));
            cells.push(fmt_f64(f.y));
        }
        for t in torques {
            cells.push(fmt_f64(*t));
        }
        for (f, t) in groups {
            cells.push(fmt_f64(f.x));
            cells.push(fmt_f64(f.y));
            cells.push(fmt_f64(*t));
        }
        if let Some(k) = sinks {
            let (n, m) = (k.removed as f64, k.mass);
            let (rate, mass_rate) = match self.sink_prev {
                Some((t0, n0, m0)) if s.time > t0 => {
                    ((n - n0) / (s.time - t0), (m - m0) / (s.time - t0))
                }
                _ => (f64::NAN, f64::NAN),
            };
            cells.push(k.removed.to_string());
            cells.push(fmt_f64(m));
            cells.push(fmt_f64(rate));
            cells.push(fmt_f64(mass_rate));
            self.sink_prev = Some((s.time, n, m));
        }
        let line = cells.join(",");
        self.write_line(&line)
    }

    /// Flushes the file.
    pub fn flush(&mut self) -> Result<(), OutputError> {
        self.out.flush().map_err(|e| OutputError::io(&self.path, e))
    }
}

/// Reads a time series: the header's column names and every row as numbers.
pub fn read_timeseries(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), OutputError> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io(path, e))?;
    let mut lines = complete_lines(&text);
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| OutputError::format(path, "empty file: no header row"))?
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        rows.push(parse_row(path, line, k + 2, header.len())?);
    }
    Ok((header, rows))
}

/// The lines of `text` that end with a newline (`\n` or `\r\n`, removed): a last line
/// without one is a row whose write was interrupted, and is left out.
fn complete_lines(text: &str) -> impl Iterator<Item = &str> {
    let complete = match text.rfind('\n') {
        Some(k) => &text[..k + 1],
        None => "",
    };
    complete.lines()
}

/// One row of numbers, line number `line` (1-based), which must have `columns` cells.
fn parse_row(
    path: &Path,
    text: &str,
    line: usize,
    columns: usize,
) -> Result<Vec<f64>, OutputError> {
    let row: Result<Vec<f64>, _> = text.split(',').map(|c| c.trim().parse::<f64>()).collect();
    let row = row.map_err(|e| OutputError::format(path, format!("line {line}: {e}")))?;
    if row.len() != columns {
        return Err(OutputError::format(
            path,
            format!("line {line}: {} cells for {columns} columns", row.len()),
        ));
    }
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_partial_last_line_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        let names = sanitize_names(&["w"]);
        let mut w = CsvWriter::create(&p, &names).unwrap();
        for k in 0..3 {
            let s = StepSummary {
                step: k,
                time: k as f64 * 0.5,
                ..StepSummary::default()
            };
            w.row(&s, &[Vec2::new(1.0, 2.0)]).unwrap();
        }
        drop(w);
        let full = std::fs::read_to_string(&p).unwrap();
        // A kill in the middle of the last row.
        std::fs::write(&p, &full[..full.len() - 5]).unwrap();
        assert_eq!(read_timeseries(&p).unwrap().1.len(), 2);
        // Resuming at t = 0.5 keeps rows 0 and 1, byte for byte, and appends after them.
        let (mut w, rows) = CsvWriter::resume(&p, &names, 0.5).unwrap();
        assert_eq!(rows.len(), 2);
        let s = StepSummary {
            step: 2,
            time: 1.0,
            ..StepSummary::default()
        };
        w.row(&s, &[Vec2::new(1.0, 2.0)]).unwrap();
        drop(w);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), full);
        // Another run's walls are refused.
        let e = CsvWriter::resume(&p, &sanitize_names(&["x"]), 1.0).unwrap_err();
        assert!(e.to_string().contains("does not match"), "{e}");
    }

    #[test]
    fn sink_columns_give_the_discharge_over_each_interval_and_resume() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        let names = sanitize_names(&["w"]);
        let mut w = CsvWriter::create_full(&p, &names, &[], &[], true).unwrap();
        let row = |w: &mut CsvWriter, k: u64, removed: u64| {
            let s = StepSummary {
                step: k,
                time: k as f64 * 0.5,
                ..StepSummary::default()
            };
            let t = SinkTotals {
                removed,
                mass: removed as f64 * 0.25,
            };
            w.row_full(&s, &[Vec2::ZERO], &[], &[], Some(t)).unwrap();
        };
        for (k, n) in [(0, 0), (1, 10), (2, 13)] {
            row(&mut w, k, n);
        }
        // A row without the totals is refused.
        assert!(w.row(&StepSummary::default(), &[Vec2::ZERO]).is_err());
        drop(w);
        let (h, rows) = read_timeseries(&p).unwrap();
        assert_eq!(&h[h.len() - 4..], SINK_COLUMNS);
        let r: Vec<&[f64]> = rows.iter().map(|r| &r[r.len() - 4..]).collect();
        assert!(r[0][2].is_nan() && r[0][3].is_nan());
        assert_eq!(r[1], [10.0, 2.5, 20.0, 5.0]);
        assert_eq!(r[2], [13.0, 3.25, 6.0, 1.5]);
        // Resumed after the row at 0.5 s, the next rate is taken against that row.
        let full = std::fs::read_to_string(&p).unwrap();
        let (mut w, kept) = CsvWriter::resume_full(&p, &names, &[], &[], true, 0.5).unwrap();
        assert_eq!(kept.len(), 2);
        row(&mut w, 2, 13);
        drop(w);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), full);
    }

    #[test]
    fn names_are_sanitised_and_unique() {
        let n = sanitize_names(&["left wall", "left-wall", "", "ok_1"]);
        assert_eq!(n, ["left_wall", "left_wall_2", "wall2", "ok_1"]);
    }
}
