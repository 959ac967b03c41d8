//! The error of the scenario crate: where in which file, which key, what was wrong and what is
//! allowed.

use std::fmt;

/// Where a key's value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A line and column (both 1-based) of the scenario file.
    File {
        /// Line, from 1.
        line: usize,
        /// Column, from 1 (characters, not bytes).
        column: usize,
    },
    /// A `--set` override given on the command line (its text).
    Override(String),
    /// No location is known (the file could not be read, or the error is about the whole file).
    Unknown,
}

/// A refused scenario: the file, the location, the key path (e.g. `walls[2].p`), what was
/// wrong and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    /// The scenario file as named by the user.
    pub file: String,
    /// Where the offending key is.
    pub origin: Origin,
    /// Key path, TOML style: `time.dt`, `walls[2].p`; empty when no key applies.
    pub key: String,
    /// What was wrong.
    pub problem: String,
    /// What is allowed instead; may be empty.
    pub allowed: String,
}

impl ScenarioError {
    /// Line of the offending key (1-based), if it is in the file.
    pub fn line(&self) -> Option<usize> {
        match self.origin {
            Origin::File { line, .. } => Some(line),
            _ => None,
        }
    }

    /// Column of the offending key (1-based), if it is in the file.
    pub fn column(&self) -> Option<usize> {
        match self.origin {
            Origin::File { column, .. } => Some(column),
            _ => None,
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        match &self.origin {
            Origin::File { line, column } => write!(f, ":{line}:{column}")?,
            Origin::Override(text) => write!(f, " (--set {text})")?,
            Origin::Unknown => {}
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.problem)?;
        } else {
            write!(f, ": `{}`: {}", self.key, self.problem)?;
        }
        if !self.allowed.is_empty() {
            write!(f, "; allowed: {}", self.allowed)?;
        }
        Ok(())
    }
}
