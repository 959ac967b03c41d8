//! Progress of long set-up work — random fills and the overlap checks of many initial discs —
//! for a front end to show while a large scenario is validated.

use std::fmt;
use std::sync::Arc;

/// How many units of work (discs placed or checked) pass between two reports.
pub const REPORT_EVERY: u64 = 1 << 15;

/// Receives reports of long set-up work: `(what, done, total)`, e.g.
/// `("placing fills[0]", 65536, 5000000)`; `total` is 0 when it is not known in advance. It
/// is called every [`REPORT_EVERY`] units of work, and once more when a piece of work ends
/// (`done == total`); the default reports nothing.
#[derive(Clone, Default)]
pub struct SetupProgress(Option<Arc<ReportFn>>);

/// The receiver of [`SetupProgress`] reports: `(what, done, total)`.
type ReportFn = dyn Fn(&str, u64, u64) + Send + Sync;

impl SetupProgress {
    /// A reporter calling `f(what, done, total)`.
    pub fn new(f: impl Fn(&str, u64, u64) + Send + Sync + 'static) -> Self {
        Self(Some(Arc::new(f)))
    }

    /// Whether reports go anywhere.
    pub fn is_active(&self) -> bool {
        self.0.is_some()
    }

    /// Reports `done` of `total` when `done` is a multiple of [`REPORT_EVERY`] or the end;
    /// `what` is formatted only then.
    pub(crate) fn tick(&self, what: impl FnOnce() -> String, done: u64, total: u64) {
        if let Some(f) = &self.0 {
            if done.is_multiple_of(REPORT_EVERY) || (total > 0 && done == total) {
                f(&what(), done, total);
            }
        }
    }
}

impl fmt::Debug for SetupProgress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.is_active() {
            "SetupProgress(active)"
        } else {
            "SetupProgress(none)"
        })
    }
}
