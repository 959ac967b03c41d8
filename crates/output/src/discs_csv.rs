//! Disc tables as CSV: what `dem2d export` writes and `[[imports]] csv = "FILE"` reads.
//!
//! ```text
//! # dem2d discs: x, y, radius (m), vx, vy (m/s), omega (rad/s), material (name), fixed (0/1)
//! x,y,radius,vx,vy,omega,material
//! 0.005,0.00499,0.005,0,-0.0001,0.2,glass
//! ```
//!
//! Lines starting with `#` and blank lines are skipped; the first other line is the header.
//! Columns may come in any order: `x`, `y`, `radius` are required; `vx`, `vy`, `omega`
//! (default 0), `material` (a material name; empty: the import's default) and `fixed` (`0`,
//! `1`, `false`, `true`; default 0) are optional; any other column is refused. Numbers are
//! written in Rust's shortest form that reads back to the same bits, so a table written and
//! read again gives identical discs. Every refusal names the file, the line (row) and the
//! column.

use crate::atomic::write_atomic;
use std::path::{Path, PathBuf};

/// One disc of a table.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscRow {
    /// Centre (m).
    pub x: f64,
    /// Centre (m).
    pub y: f64,
    /// Radius (m), > 0.
    pub radius: f64,
    /// Velocity (m/s).
    pub vx: f64,
    /// Velocity (m/s).
    pub vy: f64,
    /// Angular velocity (rad/s), counter-clockwise.
    pub omega: f64,
    /// Material name; `None` when the table has no `material` column or the cell is empty.
    pub material: Option<String>,
    /// Whether the disc is fixed (never moves).
    pub fixed: bool,
    /// The line of the file it was read from (1-based; 0 for a row not read from a file).
    pub line: usize,
}

/// Why a disc table was refused: the file, the line (1-based, 0 for the file as a whole), the
/// column (name, when known) and what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}{}: {problem}", .path.display(),
    if *.line > 0 { format!(", line {}", .line) } else { String::new() },
    .column.as_ref().map(|c| format!(", column `{c}`")).unwrap_or_default())]
pub struct CsvError {
    /// The file.
    pub path: PathBuf,
    /// The line (row) of the file, 1-based; 0 when the problem is not on one line.
    pub line: usize,
    /// The column's name, when the problem is in one.
    pub column: Option<String>,
    /// What was wrong and what is allowed.
    pub problem: String,
}

/// The columns a table may have, in the order [`write_discs_csv`] writes them.
pub const COLUMNS: [&str; 8] = ["x", "y", "radius", "vx", "vy", "omega", "material", "fixed"];

/// Writes `rows` to `path` atomically; the `fixed` column only when some disc is fixed. Fails
/// on an I/O error, or on a material name that a CSV cell cannot hold (`,`, `"`, a line
/// break, or leading or trailing spaces).
pub fn write_discs_csv(path: &Path, rows: &[DiscRow]) -> Result<(), crate::OutputError> {
    let any_fixed = rows.iter().any(|r| r.fixed);
    let mut s = String::from(
        "# dem2d discs: x, y, radius (m), vx, vy (m/s), omega (rad/s), material (name)",
    );
    s.push_str(if any_fixed { ", fixed (0/1)\n" } else { "\n" });
    s.push_str("x,y,radius,vx,vy,omega,material");
    s.push_str(if any_fixed { ",fixed\n" } else { "\n" });
    for r in rows {
        let name = r.material.as_deref().unwrap_or("");
        if name.contains([',', '"', '\n', '\r']) || name.trim() != name {
            return Err(crate::OutputError::format(
                path,
                format!("material name {name:?} cannot be written to a CSV cell"),
            ));
        }
        s.push_str(&format!(
            "{},{},{},{},{},{},{name}",
            r.x, r.y, r.radius, r.vx, r.vy, r.omega
        ));
        if any_fixed {
            s.push_str(if r.fixed { ",1" } else { ",0" });
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// Reads a disc table (see the module docs for what is refused).
pub fn read_discs_csv(path: &Path) -> Result<Vec<DiscRow>, CsvError> {
    let err = |line: usize, column: Option<&str>, problem: String| CsvError {
        path: path.to_path_buf(),
        line,
        column: column.map(str::to_string),
        problem,
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| err(0, None, format!("cannot read the file: {e}")))?;
    parse_discs_csv(&text).map_err(|(line, column, problem)| err(line, column.as_deref(), problem))
}

type ParseError = (usize, Option<String>, String);

/// Parses a disc table; errors are (line, column, problem).
pub fn parse_discs_csv(text: &str) -> Result<Vec<DiscRow>, (usize, Option<String>, String)> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l))
        .filter(|(_, l)| !(l.trim().is_empty() || l.trim_start().starts_with('#')));
    let Some((header_line, header)) = lines.next() else {
        return Err((
            0,
            None,
            "no header line: expected columns x, y, radius and optionally vx, vy, omega, \
             material, fixed"
                .into(),
        ));
    };
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let mut index = [None; COLUMNS.len()];
    for (k, name) in names.iter().enumerate() {
        let Some(c) = COLUMNS.iter().position(|c| c == name) else {
            return Err((
                header_line,
                Some(name.clone()),
                format!("unknown column; allowed: {}", COLUMNS.join(", ")),
            ));
        };
        if index[c].is_some() {
            return Err((header_line, Some(name.clone()), "column given twice".into()));
        }
        index[c] = Some(k);
    }
    for required in ["x", "y", "radius"] {
        let c = COLUMNS.iter().position(|c| *c == required).unwrap_or(0);
        if index[c].is_none() {
            return Err((
                header_line,
                Some(required.to_string()),
                format!(
                    "missing column `{required}` in the header `{header}`: x, y and radius \
                     are required"
                ),
            ));
        }
    }
    let mut rows = Vec::new();
    for (line, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err((
                line,
                None,
                format!(
                    "{} cells, the header has {} columns",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        let number = |c: usize, default: f64| -> Result<f64, ParseError> {
            let Some(k) = index[c] else {
                return Ok(default);
            };
            let cell = cells[k];
            let col = Some(COLUMNS[c].to_string());
            let x: f64 = cell
                .parse()
                .map_err(|_| (line, col.clone(), format!("`{cell}` is not a number")))?;
            if !x.is_finite() {
                return Err((line, col, format!("`{cell}` is not a finite number")));
            }
            Ok(x)
        };
        let radius = number(2, f64::NAN)?;
        if radius <= 0.0 {
            return Err((
                line,
                Some("radius".into()),
                format!("radius {radius} m is not > 0"),
            ));
        }
        let material = index[6]
            .map(|k| cells[k])
            .filter(|c| !c.is_empty())
            .map(str::to_string);
        let fixed = match index[7].map(|k| cells[k]) {
            None | Some("") | Some("0") | Some("false") => false,
            Some("1") | Some("true") => true,
            Some(other) => {
                return Err((
                    line,
                    Some("fixed".into()),
                    format!("`{other}` is not 0, 1, false or true"),
                ))
            }
        };
        rows.push(DiscRow {
            x: number(0, f64::NAN)?,
            y: number(1, f64::NAN)?,
            radius,
            vx: number(3, 0.0)?,
            vy: number(4, 0.0)?,
            omega: number(5, 0.0)?,
            material,
            fixed,
            line,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(text: &str) -> (usize, Option<String>, String) {
        parse_discs_csv(text).unwrap_err()
    }

    #[test]
    fn bad_tables_name_line_and_column() {
        let (l, c, p) = problem("# c\nx,y\n0,0\n");
        assert_eq!((l, c.as_deref()), (2, Some("radius")), "{p}");
        let (l, c, p) = problem("x,y,radius\n0,0,0.1\n0,abc,0.1\n");
        assert_eq!((l, c.as_deref()), (3, Some("y")), "{p}");
        assert!(p.contains("`abc` is not a number"));
        let (l, c, p) = problem("x,y,radius\n0,NaN,0.1\n");
        assert_eq!((l, c.as_deref()), (2, Some("y")), "{p}");
        assert!(p.contains("not a finite number"));
        let (l, c, p) = problem("x,y,radius\n0,0,-0.1\n");
        assert_eq!((l, c.as_deref()), (2, Some("radius")), "{p}");
        let (l, c, _) = problem("x,y,radius,colour\n");
        assert_eq!((l, c.as_deref()), (1, Some("colour")));
        let (l, c, p) = problem("x,y,radius\n0,0\n");
        assert_eq!((l, c), (2, None), "{p}");
        let (l, c, _) = problem("x,y,radius,fixed\n0,0,1,yes\n");
        assert_eq!((l, c.as_deref()), (2, Some("fixed")));
        assert_eq!(problem("# only a comment\n").0, 0);
    }

    #[test]
    fn columns_in_any_order_with_defaults() {
        let rows = parse_discs_csv("radius, y ,x,material\n0.5,2,1,\n0.25,4,3,steel\n").unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[0].x, rows[0].y, rows[0].radius), (1.0, 2.0, 0.5));
        assert_eq!(
            (rows[0].vx, rows[0].omega, rows[0].fixed),
            (0.0, 0.0, false)
        );
        assert_eq!(rows[0].material, None);
        assert_eq!(rows[1].material.as_deref(), Some("steel"));
    }
}
