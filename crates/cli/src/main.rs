//! `dem2d`: runs, checks and renders soft-disc DEM scenarios.
//!
//! `main` parses the arguments (clap), dispatches to a subcommand in [`cmd`] and maps the
//! outcome to an exit code a script can rely on ([`ExitCode`]):
//! 0 success, 1 the run stopped on a physics check (blow-up), 2 bad input (scenario, flags),
//! 3 the output could not be written or another failure at run time, 130 interrupted
//! (Ctrl-C, SIGTERM) after writing a checkpoint.

mod args;
mod cmd;
mod progress;

use clap::Parser;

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
}

fn main() -> std::process::ExitCode {
    let cli = match args::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // Help and version go to stdout with 0; usage errors exit 2.
            let code = if e.use_stderr() {
                ExitCode::Input
            } else {
                ExitCode::Ok
            };
            let _ = e.print();
            return std::process::ExitCode::from(code as u8);
        }
    };
    let result = match cli.command {
        args::Command::Run(a) => cmd::run::run(&a),
        args::Command::Check(a) => cmd::check::check(&a),
        args::Command::Render(a) => cmd::render::render(&a),
        args::Command::Bench(a) => cmd::bench::bench(&a),
        args::Command::Fields(a) => cmd::fields::fields(&a),
        args::Command::Export(a) => cmd::export::export(&a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(f) => {
            let label = match f.code {
                ExitCode::PhysicsStop => "run stopped",
                ExitCode::Input => "input error",
                ExitCode::Interrupted => "interrupted",
                _ => "error",
            };
            eprintln!("dem2d: {label}: {:#}", f.error);
            std::process::ExitCode::from(f.code as u8)
        }
    }
}
