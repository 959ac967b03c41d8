//! The outcome kinds of a run and the exit codes `dem2d` maps them to.

/// Exit codes of `dem2d`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitCode {
    /// Success.
    Ok = 0,
    /// The run stopped because the physics became unphysical (blow-up diagnosis).
    PhysicsStop = 1,
    /// Bad input: the scenario file, a `--set` override or a flag.
    Input = 2,
    /// Output could not be written, or another failure while running.
    Runtime = 3,
    /// The run was interrupted (SIGINT, SIGTERM, SIGHUP) and stopped cleanly after writing a
    /// checkpoint; `dem2d run --resume DIR` continues it.
    Interrupted = 130,
}

/// An error with the exit code it maps to.
#[derive(Debug)]
pub struct Failure {
    /// Exit code.
    pub code: ExitCode,
    /// What went wrong.
    pub error: anyhow::Error,
}

impl Failure {
    /// A failure of kind `code`.
    pub fn new(code: ExitCode, error: impl Into<anyhow::Error>) -> Self {
        Self {
            code,
            error: error.into(),
        }
    }

    /// An input error (exit 2) with message `m`.
    pub fn input(m: impl std::fmt::Display) -> Self {
        Self::new(ExitCode::Input, anyhow::anyhow!("{m}"))
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:#}", self.error)
    }
}
