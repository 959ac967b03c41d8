//! The error type of the render crate.

use std::path::PathBuf;

/// What can go wrong when rendering a run.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A run file could not be read.
    #[error(transparent)]
    Output(#[from] dem2d_output::OutputError),
    /// A picture or directory could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The run directory holds nothing to draw, or an option is out of range.
    #[error("{0}")]
    Invalid(String),
    /// A picture could not be encoded.
    #[error("{path}: {message}")]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl RenderError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RenderError::Io {
            path: path.into(),
            source,
        }
    }
}
