//! The time series `timeseries.csv`: one header row, then one row per recorded step, flushed
//! after each row so that a crash keeps every row written so far.
//!
//! Columns: `time` (s), `step`, `particles`, `contacts`, `wall_contacts`, `kinetic_energy`,
//! `rotational_energy`, `elastic_energy`, `potential_energy`, `total_energy` (J),
//! `max_overlap_ratio` (dimensionless), then `force_x_<wall>`, `force_y_<wall>` (N) for each
//! wall, the force the discs exert on it, wall names sanitised by [`sanitize_names`].

use crate::error::OutputError;
use crate::num::fmt_f64;
use dem2d_engine::{StepSummary, Vec2};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The fixed columns, before the wall forces.
pub const BASE_COLUMNS: [&str; 11] = [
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
    let mut h: Vec<String> = BASE_COLUMNS.iter().map(|s| s.to_string()).collect();
    for n in names {
        h.push(format!("force_x_{n}"));
        h.push(format!("force_y_{n}"));
    }
    h
}

/// An open `timeseries.csv`.
#[derive(Debug)]
pub struct CsvWriter {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
    walls: usize,
}

impl CsvWriter {
    /// Creates (truncates) `path` and writes the header for walls named `names` (sanitised).
    pub fn create(path: &Path, names: &[String]) -> Result<Self, OutputError> {
        let f = std::fs::File::create(path).map_err(|e| OutputError::io(path, e))?;
        let mut w = Self {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            walls: names.len(),
        };
        let line = header(names).join(",");
        w.write_line(&line)?;
        Ok(w)
    }

    fn write_line(&mut self, line: &str) -> Result<(), OutputError> {
        writeln!(self.out, "{line}")
            .and_then(|_| self.out.flush())
            .map_err(|e| OutputError::io(&self.path, e))
    }

    /// Appends the row of `s` with the wall forces `forces` (N), and flushes.
    pub fn row(&mut self, s: &StepSummary, forces: &[Vec2]) -> Result<(), OutputError> {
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
        ];
        for f in forces {
            cells.push(fmt_f64(f.x));
            cells.push(fmt_f64(f.y));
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
    let mut lines = text.lines();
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
        let row: Result<Vec<f64>, _> = line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        let row = row.map_err(|e| OutputError::format(path, format!("line {}: {e}", k + 2)))?;
        if row.len() != header.len() {
            return Err(OutputError::format(
                path,
                format!(
                    "line {}: {} cells for {} columns",
                    k + 2,
                    row.len(),
                    header.len()
                ),
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_sanitised_and_unique() {
        let n = sanitize_names(&["left wall", "left-wall", "", "ok_1"]);
        assert_eq!(n, ["left_wall", "left_wall_2", "wall2", "ok_1"]);
    }
}
