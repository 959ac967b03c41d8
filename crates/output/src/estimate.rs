//! Memory and disk a job will take, estimated before it starts, and whether the machine has
//! room for it.
//!
//! The sizes are those of the files this crate writes (see [`vtu`](crate::vtu),
//! [`contacts`](crate::contacts)) and of the engine's arrays, so that a command can print them
//! and refuse a job that would run the machine out of memory or fill the disk:
//!
//! ```
//! use dem2d_output::estimate::{run_size, Room};
//! let est = run_size(5_000_000, 101);
//! // 5e6 discs, 101 snapshots: tens of GB on disk
//! assert!(est.disk > 50_000_000_000);
//! let room = Room { memory: Some(8 << 30), disk: Some(20 << 30) };
//! let short = room.shortfall(&est).unwrap();
//! assert!(short.contains("disk"));
//! ```

use std::path::Path;

/// Bytes of a particle snapshot (`particles_NNNNNN.vtu`) per disc: position, velocity (3 ×
/// 8 B each), connectivity and offset (2 × 8 B), cell type (1 B), radius, ω, speed, contact
/// force, mass (5 × 8 B), material (2 B), id (4 B).
pub const VTU_BYTES_PER_DISC: u64 = 111;

/// Bytes of a contacts file (`contacts_NNNNNN.vtp`) per touching contact: two points (48 B),
/// connectivity and offset (24 B), i, j, wall (24 B), force (24 B), normal force and overlap
/// (16 B).
pub const VTP_BYTES_PER_CONTACT: u64 = 136;

/// Touching contacts per disc assumed by the estimates: 2, a dense packing (coordination
/// number 4). Loose or flying discs have fewer, so the estimate is an upper figure for them.
pub const CONTACTS_PER_DISC: u64 = 2;

/// Bytes of a file's XML header and of its line in a `.pvd` collection (an upper figure).
pub const FILE_OVERHEAD: u64 = 4096;

/// Resident memory of the engine per disc (B): 280 measured at 10⁶ discs (peak resident set of
/// `dem2d bench --case dense`, 274 at 10⁷), the disc arrays, candidate lists and contact
/// histories.
pub const ENGINE_BYTES_PER_DISC: u64 = 280;

/// Memory per disc held while a snapshot is written (B): the file's bytes and its contacts'
/// records, built in memory before the file is written.
pub const WRITE_BYTES_PER_DISC: u64 =
    VTU_BYTES_PER_DISC + CONTACTS_PER_DISC * (VTP_BYTES_PER_CONTACT + 72) + 8 * 8;

/// Values per node of the coarse-grained fields (number density, density, area fraction,
/// momentum and velocity (2 each), kinetic and contact stress (4 each), temperature,
/// coordination).
pub const FIELD_VALUES_PER_NODE: u64 = 17;

/// Copies of the fields held at once while coarse-graining (B per node = 8 × values ×
/// copies): the sample being computed, its window's running sum, the run's running sum for the
/// profiles, the frame being written and its file's bytes, and the temporaries of its stress
/// and maps. 8 matches the peak resident memory of `dem2d fields` on the collapse tower
/// (45 582 nodes, 3 frames: 54 MB measured, 70 MB estimated with [`PROGRAM_BYTES`]; 31 frames
/// of 45 796 nodes: 108 MB measured, 113 MB estimated; 2026-12-14).
pub const FIELD_COPIES: u64 = 8;

/// Memory of the program itself, before any disc or node (B): 9 MB resident measured for a
/// run of 899 discs, rounded up.
pub const PROGRAM_BYTES: u64 = 16_000_000;

/// Bytes per node of a `.vti` frame: density, number density, area fraction, velocity (3
/// components), momentum (3), stress, kinetic and contact stress (9 each), pressure,
/// temperature, coordination, as Float64.
pub const VTI_BYTES_PER_NODE: u64 = 8 * 40;

/// Bytes kept per node and frame for the maps drawn after every frame is known (pressure,
/// speed, velocity (2), shown mask).
pub const MAP_BYTES_PER_NODE: u64 = 4 * 8 + 1;

/// Bytes of one PNG map (an upper figure for 800 px maps).
pub const PNG_MAP_BYTES: u64 = 1 << 20;

/// Memory and disk a job takes (B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Estimate {
    /// Peak memory (B).
    pub memory: u64,
    /// Bytes written to disk.
    pub disk: u64,
}

impl Estimate {
    /// Both sizes in a short line, e.g. `memory ≈ 1.2 GB, disk ≈ 60 GB`.
    pub fn describe(&self) -> String {
        format!(
            "memory ≈ {}, disk ≈ {}",
            human(self.memory),
            human(self.disk)
        )
    }
}

/// Bytes of one particle snapshot and its contacts file for `discs` discs (dense packing,
/// [`CONTACTS_PER_DISC`]).
pub fn snapshot_bytes(discs: u64) -> u64 {
    discs
        .saturating_mul(VTU_BYTES_PER_DISC + CONTACTS_PER_DISC * VTP_BYTES_PER_CONTACT)
        .saturating_add(2 * FILE_OVERHEAD)
}

/// A run of at most `discs` discs writing `snapshots` snapshots: the engine's memory and the
/// buffers of a snapshot being written; the snapshots on disk (the time series, plots and
/// walls are small beside them and counted as one overhead each).
pub fn run_size(discs: u64, snapshots: u64) -> Estimate {
    Estimate {
        memory: discs
            .saturating_mul(ENGINE_BYTES_PER_DISC + WRITE_BYTES_PER_DISC)
            .saturating_add(PROGRAM_BYTES),
        disk: snapshots
            .saturating_mul(snapshot_bytes(discs))
            .saturating_add(4 * FILE_OVERHEAD),
    }
}

/// The engine alone stepping `discs` discs (a benchmark: nothing written).
pub fn engine_size(discs: u64) -> Estimate {
    Estimate {
        memory: discs
            .saturating_mul(ENGINE_BYTES_PER_DISC)
            .saturating_add(PROGRAM_BYTES),
        disk: 0,
    }
}

/// Coarse-graining onto a grid of `nodes` nodes, writing `frames` frames (`.vti`, profiles,
/// and with `maps` two PNG maps each, whose values are kept until the last frame so that all
/// maps share one colour range). Snapshots are read one at a time: their discs are not
/// counted.
pub fn fields_size(nodes: u64, frames: u64, maps: bool) -> Estimate {
    let per_frame_disk = nodes
        .saturating_mul(VTI_BYTES_PER_NODE)
        .saturating_add(FILE_OVERHEAD)
        .saturating_add(if maps { 2 * PNG_MAP_BYTES } else { 0 });
    let kept = if maps {
        nodes
            .saturating_mul(MAP_BYTES_PER_NODE)
            .saturating_mul(frames)
    } else {
        0
    };
    Estimate {
        memory: nodes
            .saturating_mul(8 * FIELD_VALUES_PER_NODE * FIELD_COPIES)
            .saturating_add(kept)
            .saturating_add(PROGRAM_BYTES),
        disk: frames.saturating_mul(per_frame_disk),
    }
}

/// What the machine has free (B); `None` where it could not be told.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Room {
    /// Available memory (`MemAvailable` of `/proc/meminfo`).
    pub memory: Option<u64>,
    /// Free space for an unprivileged user on the file system of the output folder
    /// (`df -Pk`).
    pub disk: Option<u64>,
}

impl Room {
    /// The free memory and the free disk space where `dir` would be written (its nearest
    /// existing ancestor's file system).
    pub fn of(dir: &Path) -> Self {
        Self {
            memory: available_memory(),
            disk: available_disk(dir),
        }
    }

    /// `None` when `est` fits; otherwise what does not fit, e.g. `needs ≈ 75 GB of disk,
    /// 20 GB free`.
    pub fn shortfall(&self, est: &Estimate) -> Option<String> {
        let mut short = Vec::new();
        if let Some(m) = self.memory {
            if est.memory > m {
                short.push(format!(
                    "needs ≈ {} of memory, {} available",
                    human(est.memory),
                    human(m)
                ));
            }
        }
        if let Some(d) = self.disk {
            if est.disk > d {
                short.push(format!(
                    "needs ≈ {} of disk, {} free",
                    human(est.disk),
                    human(d)
                ));
            }
        }
        (!short.is_empty()).then(|| short.join(" and "))
    }
}

/// Available memory (B) from `/proc/meminfo` (`MemAvailable`); `None` where there is none.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_meminfo(&text)
}

/// `MemAvailable` (B) of the text of `/proc/meminfo`.
fn parse_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// Free disk space (B) for an unprivileged user on the file system holding `dir` or, when it
/// does not exist yet, its nearest existing ancestor; from `df -Pk`. `None` when `df` is
/// missing or its output cannot be read.
pub fn available_disk(dir: &Path) -> Option<u64> {
    let abs = if dir.is_absolute() {
        dir.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(dir)
    };
    let existing = abs.ancestors().find(|p| p.exists())?;
    let out = std::process::Command::new("df")
        .arg("-Pk")
        .arg(existing)
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    parse_df(&String::from_utf8_lossy(&out.stdout))
}

/// The available column (B) of `df -Pk` output (header line, then one line per file system).
fn parse_df(text: &str) -> Option<u64> {
    let line = text.lines().nth(1)?;
    let kb: u64 = line.split_whitespace().nth(3)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// A byte count with a decimal unit: `512 B`, `1.5 kB`, `16.8 GB`, `2.0 PB`.
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 6] = ["kB", "MB", "GB", "TB", "PB", "EB"];
    if bytes < 1000 {
        return format!("{bytes} B");
    }
    let mut v = bytes as f64 / 1000.0;
    let mut k = 0;
    while v >= 999.95 && k + 1 < UNITS.len() {
        v /= 1000.0;
        k += 1;
    }
    format!("{v:.1} {}", UNITS[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn human_units() {
        assert_eq!(human(0), "0 B");
        assert_eq!(human(999), "999 B");
        assert_eq!(human(1500), "1.5 kB");
        assert_eq!(human(16_800_000_000), "16.8 GB");
        assert_eq!(human(999_990_000), "1.0 GB");
        assert_eq!(human(u64::MAX), "18.4 EB");
    }

    #[test]
    fn reads_meminfo_and_df() {
        let mem = "MemTotal:       16000000 kB\nMemFree:  100 kB\nMemAvailable:    8000000 kB\n";
        assert_eq!(parse_meminfo(mem), Some(8_192_000_000));
        assert_eq!(parse_meminfo("MemTotal: 1 kB\n"), None);
        let df = "Filesystem 1024-blocks Used Available Capacity Mounted on\n\
                  /dev/sda1 100000000 20000000 75000000 22% /\n";
        assert_eq!(parse_df(df), Some(76_800_000_000));
        assert_eq!(parse_df("header only\n"), None);
    }

    #[test]
    fn sizes_scale_and_saturate() {
        // the 5e6-disc fill with 101 snapshots: about 60 GB of particle files alone
        let est = run_size(5_000_000, 101);
        let vtu_only = 5_000_000 * 101 * VTU_BYTES_PER_DISC;
        assert!(est.disk > vtu_only && est.disk < 4 * vtu_only);
        assert_eq!(engine_size(1_000_000).memory, 280_000_000 + PROGRAM_BYTES);
        assert_eq!(run_size(u64::MAX, u64::MAX).disk, u64::MAX);
        let small = fields_size(1000, 2, true);
        let big = fields_size(2000, 2, true);
        assert!(big.memory > small.memory && big.disk > small.disk);
        assert!(fields_size(1000, 2, false).disk < small.disk);
    }

    #[test]
    fn shortfall_names_what_does_not_fit() {
        let est = Estimate {
            memory: 2_000,
            disk: 5_000_000,
        };
        let room = Room {
            memory: Some(1_000),
            disk: Some(10_000_000),
        };
        let s = room.shortfall(&est).unwrap();
        assert!(s.contains("2.0 kB of memory, 1.0 kB available"), "{s}");
        assert!(!s.contains("disk"));
        let unknown = Room::default();
        assert_eq!(unknown.shortfall(&est), None);
        let roomy = Room {
            memory: Some(1 << 40),
            disk: Some(1 << 40),
        };
        assert_eq!(roomy.shortfall(&est), None);
    }

    #[test]
    fn this_machine_reports_room() {
        // on Linux both are known; elsewhere the check is skipped and says nothing
        if cfg!(target_os = "linux") {
            let r = Room::of(Path::new("some/folder/not/made/yet"));
            assert!(r.memory.is_some_and(|m| m > 0));
            assert!(r.disk.is_some());
        }
    }
}
