//! ParaView collections (`.pvd`): the list of snapshot files with their times, so that ParaView
//! opens a whole run as one time series. Rewritten (atomically) after every snapshot.

use crate::atomic::write_atomic;
use crate::error::OutputError;
use crate::num::fmt_f64;
use crate::vtk::escape;
use crate::xml::{tags, unescape};
use std::path::{Path, PathBuf};

/// The text of a collection listing `entries` as (time (s), file name relative to the pvd).
pub fn pvd_text(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        s.push_str(&format!(
            "<DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            fmt_f64(*t),
            escape(file)
        ));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// Writes the collection `path` atomically.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<(), OutputError> {
    write_atomic(path, pvd_text(entries).as_bytes())
}

/// Reads a collection: (time (s), path of the data set), the path joined to the pvd's directory,
/// in file order.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, PathBuf)>, OutputError> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for tag in tags(&text) {
        if tag.name != "DataSet" {
            continue;
        }
        let t = tag
            .attr("timestep")
            .ok_or_else(|| OutputError::format(path, "DataSet without timestep"))?;
        let t: f64 = t
            .parse()
            .map_err(|_| OutputError::format(path, format!("timestep '{t}' is not a number")))?;
        let file = tag
            .attr("file")
            .ok_or_else(|| OutputError::format(path, "DataSet without file"))?;
        out.push((t, dir.join(unescape(file))));
    }
    Ok(out)
}
