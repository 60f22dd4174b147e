//! Failures of a command and their exit codes: 1 a run failed, 2 bad input, 130 Ctrl-C.

use crate::config::LoadError;

/// A failure with its exit code.
pub struct Failure {
    /// The process exit code.
    pub code: i32,
    /// What `main` prints after `error: `.
    pub message: String,
}

impl Failure {
    /// Bad input (exit 2).
    pub fn input(m: impl ToString) -> Self {
        Failure {
            code: 2,
            message: m.to_string(),
        }
    }
    /// A run that failed (exit 1).
    pub fn run(m: impl ToString) -> Self {
        Failure {
            code: 1,
            message: m.to_string(),
        }
    }
}

impl From<LoadError> for Failure {
    fn from(e: LoadError) -> Self {
        Failure::input(e)
    }
}

/// The failure of a command stopped by Ctrl-C (exit 130), saying what was written.
pub fn interrupted(what: &str) -> Failure {
    Failure {
        code: 130,
        message: format!("interrupted by Ctrl-C; {what}"),
    }
}
