//! `dem2d`: runs, checks, renders, coarse-grains (`fields`) and benchmarks soft-disc DEM
//! scenarios.
//!
//! `main` parses the arguments (clap), dispatches to a subcommand in [`cmd`] and maps the
//! outcome to an exit code a script can rely on ([`ExitCode`]; the run loop itself is the
//! library `dem2d-driver`):
//! 0 success, 1 the run stopped on a physics check (blow-up), 2 bad input (scenario, flags),
//! 3 the output could not be written or another failure at run time, 130 interrupted
//! (Ctrl-C, SIGTERM) after writing a checkpoint.

mod args;
mod cmd;

use clap::Parser;

pub use dem2d_driver::{ExitCode, Failure};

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
        args::Command::Discharge(a) => cmd::discharge::discharge(&a),
        args::Command::Shear(a) => cmd::shear::shear(&a),
        args::Command::Repose(a) => cmd::repose::repose(&a),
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
