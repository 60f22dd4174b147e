//! Progress of long library calls (suites, sweeps, reproductions), without a terminal.
//!
//! The library reports through this trait; the command line implements it with a progress
//! bar on a terminal, and library users pass [`Silent`] or their own implementation.

/// Receives the progress of a call made of many units of work (runs, jobs, figures).
///
/// Implementations must be cheap and thread-safe: parallel workers call [`Progress::advance`]
/// from several threads at once.
pub trait Progress: Sync {
    /// The call is about to do `total` units of work, described by `label`.
    fn start(&self, _total: u64, _label: &str) {}
    /// `units` more units are done.
    fn advance(&self, _units: u64) {}
    /// The call is done (or stopped); a display may clear itself.
    fn finish(&self) {}
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
