//! Errors of reading and writing checkpoints. Every message names the file or directory.

use dem2d_engine::EngineError;
use std::path::PathBuf;

/// Why a checkpoint could not be written, found or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The operating system refused a file operation (create, write, sync, rename, list,
    /// remove, read).
    #[error("{action} {}: {source}", .path.display())]
    Io {
        /// What was being done, e.g. "cannot create checkpoint file".
        action: &'static str,
        /// The file or directory concerned.
        path: PathBuf,
        /// The error of the operating system.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the magic bytes `DEM2DCKP`.
    #[error("{}: not a dem2d checkpoint (it does not start with the bytes DEM2DCKP)", .path.display())]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The file is a checkpoint of another format version.
    #[error(
        "{}: checkpoint format version {found}{}, this dem2d ({}) reads versions {} to {expected}",
        .path.display(),
        .writer.as_ref().map(|w| format!(" (written by dem2d {w})")).unwrap_or_default(),
        crate::DEM2D_VERSION,
        crate::format::OLDEST_READABLE_VERSION
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Format version in the file.
        found: u32,
        /// Newest format version this build reads.
        expected: u32,
        /// Version of dem2d that wrote the file, when it can be read.
        writer: Option<String>,
    },
    /// The file is shorter than its header says (an interrupted copy, a full disk).
    #[error("{}: truncated checkpoint: {detail}", .path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Sizes found and expected.
        detail: String,
    },
    /// The stored CRC-32 does not match the contents: the file is corrupted.
    #[error(
        "{}: corrupted checkpoint: CRC-32 mismatch (stored {stored:08x}, computed {computed:08x})",
        .path.display()
    )]
    Checksum {
        /// The file.
        path: PathBuf,
        /// CRC-32 stored at the end of the file.
        stored: u32,
        /// CRC-32 of the file's contents.
        computed: u32,
    },
    /// The checksum matches but the contents do not decode (a bug, or a crafted file).
    #[error("{}: malformed checkpoint: {detail}", .path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the field and byte offset.
        detail: String,
    },
    /// The state decodes but the engine refuses it (inconsistent arrays or indices).
    #[error("{}: the checkpoint does not give a valid world: {source}", .path.display())]
    Engine {
        /// The file.
        path: PathBuf,
        /// The engine's reason.
        #[source]
        source: EngineError,
    },
}
