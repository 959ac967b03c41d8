//! # dem2d-checkpoint
//!
//! Checkpoint files of dem2d: the complete state of a run ([`WorldState`]: discs, contact
//! history, walls and their motion, sources with their random generators, sinks, clock and the
//! broad phase's bookkeeping) in a versioned, checksummed, little-endian binary format
//! (documented in `docs/restart.md` and [`format`]).
//!
//! - [`write_checkpoint`] writes `checkpoint_<step:012>.bin` atomically (temporary name, fsync,
//!   rename, fsync of the directory) and keeps the newest K files;
//! - [`latest_checkpoint`] finds the newest one in a directory;
//! - [`read_checkpoint`] decodes one, refusing with a message naming the file anything that is
//!   not a complete, uncorrupted checkpoint of this format version;
//! - [`load_world`] turns one into a [`World`] with the thread count of the resumed run.
//!
//! A world restored this way continues bit-identically to one that never stopped, whatever the
//! thread count (the engine's results do not depend on it).
//!
//! ```no_run
//! # fn main() -> Result<(), dem2d_checkpoint::CheckpointError> {
//! # let world: dem2d_engine::World = todo!();
//! use std::path::Path;
//! let dir = Path::new("run/checkpoints");
//! dem2d_checkpoint::write_checkpoint(dir, &world, 3)?;
//! if let Some(path) = dem2d_checkpoint::latest_checkpoint(dir)? {
//!     let resumed = dem2d_checkpoint::load_world(&path, 2)?;
//! #   let _ = resumed;
//! }
//! # Ok(()) }
//! ```

#![warn(missing_docs)]

mod crc;
mod error;
pub mod format;

pub use crc::crc32;
pub use error::CheckpointError;
pub use format::{decode_state, encode_state, DEM2D_VERSION, FORMAT_VERSION, MAGIC};

use dem2d_engine::{World, WorldState};
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Prefix of checkpoint file names.
const PREFIX: &str = "checkpoint_";
/// Suffix of checkpoint file names.
const SUFFIX: &str = ".bin";
/// Marks a temporary file (`.checkpoint_<step>.bin.tmp-<pid>`), ignored by
/// [`latest_checkpoint`].
const TMP_MARK: &str = ".tmp-";

/// The file name of the checkpoint of step `step`: `checkpoint_<step, 12 digits>.bin`.
pub fn checkpoint_file_name(step: u64) -> String {
    format!("{PREFIX}{step:012}{SUFFIX}")
}

/// The step of a checkpoint file name, `None` if `name` is not one.
fn step_of(name: &str) -> Option<u64> {
    let digits = name.strip_prefix(PREFIX)?.strip_suffix(SUFFIX)?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

fn io_error(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError {
    let path = path.to_path_buf();
    move |source| CheckpointError::Io {
        action,
        path,
        source,
    }
}

/// Writes the state of `world` to `dir/checkpoint_<step:012>.bin` and returns that path.
///
/// The file is written under a temporary name in the same directory, synced to disk, renamed
/// (atomically replacing a checkpoint of the same step), and the directory is synced, so a
/// crash at any instant leaves either no new file or a complete one. Then all but the newest
/// `keep` checkpoints in `dir` are deleted (`keep` = 0 is taken as 1: the file just written is
/// always kept), as are temporary files left by an interrupted write. `dir` must exist; one run
/// writes to it at a time.
pub fn write_checkpoint(
    dir: &Path,
    world: &World,
    keep: usize,
) -> Result<PathBuf, CheckpointError> {
    let bytes = encode_state(&world.to_state());
    let name = checkpoint_file_name(world.step_count());
    let path = dir.join(&name);
    let tmp = dir.join(format!(".{name}{TMP_MARK}{}", std::process::id()));
    if let Err(e) = write_synced(&tmp, &bytes) {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    if let Err(e) = fs::rename(&tmp, &path) {
        let _ = fs::remove_file(&tmp);
        return Err(io_error("cannot rename checkpoint into place at", &path)(e));
    }
    sync_dir(dir)?;
    prune(dir, keep.max(1))?;
    Ok(path)
}

/// Creates `path`, writes `bytes` and syncs the file to disk.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut f = File::create(path).map_err(io_error("cannot create checkpoint file", path))?;
    f.write_all(bytes)
        .map_err(io_error("cannot write checkpoint file", path))?;
    f.sync_all()
        .map_err(io_error("cannot sync checkpoint file to disk", path))?;
    Ok(())
}

/// Syncs a directory, so that a rename in it survives a crash (a no-op where directories
/// cannot be opened as files).
fn sync_dir(dir: &Path) -> Result<(), CheckpointError> {
    #[cfg(unix)]
    {
        File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(io_error("cannot sync checkpoint directory", dir))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Deletes all but the newest `keep` checkpoints and any stale temporary files.
fn prune(dir: &Path, keep: usize) -> Result<(), CheckpointError> {
    let all = list_checkpoints(dir)?;
    let excess = all.len().saturating_sub(keep);
    for (_, path) in &all[..excess] {
        fs::remove_file(path).map_err(io_error("cannot remove old checkpoint", path))?;
    }
    let entries = fs::read_dir(dir).map_err(io_error("cannot list checkpoint directory", dir))?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let stale = name
            .strip_prefix('.')
            .and_then(|n| n.split_once(TMP_MARK))
            .is_some_and(|(base, _)| step_of(base).is_some());
        if stale {
            let _ = fs::remove_file(entry.path());
        }
    }
    Ok(())
}

/// Every checkpoint file in `dir` as `(step, path)`, oldest first. Temporary files and other
/// names are ignored.
pub fn list_checkpoints(dir: &Path) -> Result<Vec<(u64, PathBuf)>, CheckpointError> {
    let entries = fs::read_dir(dir).map_err(io_error("cannot list checkpoint directory", dir))?;
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.map_err(io_error("cannot list checkpoint directory", dir))?;
        let name = entry.file_name();
        if let Some(step) = name.to_str().and_then(step_of) {
            found.push((step, entry.path()));
        }
    }
    found.sort();
    Ok(found)
}

/// The newest checkpoint (highest step) in `dir`, `None` if it holds none. Fails if `dir`
/// cannot be listed (it does not exist, is not a directory, or is not readable).
pub fn latest_checkpoint(dir: &Path) -> Result<Option<PathBuf>, CheckpointError> {
    Ok(list_checkpoints(dir)?.pop().map(|(_, p)| p))
}

/// Reads and decodes the checkpoint at `path` (see [`decode_state`] for what is refused).
pub fn read_checkpoint(path: &Path) -> Result<WorldState, CheckpointError> {
    let bytes = fs::read(path).map_err(io_error("cannot read checkpoint", path))?;
    decode_state(&bytes, path)
}

/// Reads the checkpoint at `path` and restores the world, running on `threads` worker threads
/// (1: serial, 0: all cores; the results do not depend on it).
pub fn load_world(path: &Path, threads: usize) -> Result<World, CheckpointError> {
    let mut state = read_checkpoint(path)?;
    state.params.threads = threads;
    World::from_state(state).map_err(|source| CheckpointError::Engine {
        path: path.to_path_buf(),
        source,
    })
}
