//! SIGINT, SIGTERM and SIGHUP for a process running one [`crate::Run`] at a time (the `dem2d`
//! command): the first asks the run loop to stop after the current step, the second exits at
//! once (exit 130; every file but a partial last CSV line is intact).

use crate::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first signal.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Whether a signal asked the run to stop.
pub fn requested() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Installs the handler; a failure to install it is printed as a warning (the run then cannot
/// be stopped cleanly, but runs). `announce`: whether the first signal is acknowledged on
/// stderr (false on the ranks of a distributed run other than rank 0, which all receive the
/// signal `mpirun` forwards: one acknowledgement is enough).
pub fn install(announce: bool) {
    let set = ctrlc::set_handler(move || {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            if announce {
                eprintln!("\ndem2d: second interrupt: exiting at once");
            }
            std::process::exit(ExitCode::Interrupted as i32);
        }
        if !announce {
            return;
        }
        eprintln!(
            "\ndem2d: interrupt: stopping after this step and writing a checkpoint \
             (interrupt again to exit at once)"
        );
    });
    if let Err(e) = set {
        eprintln!("dem2d: warning: Ctrl-C and SIGTERM will not stop the run cleanly: {e}");
    }
}
