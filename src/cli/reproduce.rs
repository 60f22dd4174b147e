//! `granchain reproduce PAPER`: the flags, a progress bar, and the library's
//! [`crate::reproduce::reproduce`] mapped to exit codes.

use super::failure::Failure;
use super::progress::Bar;
use super::run::MethodArgs;
use crate::reproduce::{reproduce, ReproduceError, ReproduceOptions};
use clap::Args;
use std::path::PathBuf;

/// `granchain reproduce PAPER [--out DIR] [--method NAME --dt DT] [--jobs N]`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// The study to reproduce (one of: huang2014).
    pub paper: String,
    /// Output directory [default: reports/<paper>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub method: MethodArgs,
    /// Number of worker threads [default: one per core].
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
}

/// The `reproduce` subcommand: exit 2 for bad input, 130 for Ctrl-C, 1 for a failed run.
pub fn command(a: ReproduceArgs) -> Result<(), Failure> {
    let mut opts = ReproduceOptions::new(a.paper);
    if let Some(out) = a.out {
        opts.out = out;
    }
    opts.method = a.method.method;
    opts.dt = a.method.dt;
    opts.rtol = a.method.rtol;
    opts.atol = a.method.atol;
    opts.jobs = a.jobs;
    match reproduce(&opts, &Bar::new()) {
        Ok(summary) => {
            super::say(&summary.to_string());
            Ok(())
        }
        Err(e) => Err(Failure {
            code: if e.is_input() {
                2
            } else if matches!(e, ReproduceError::Interrupted { .. }) {
                130
            } else {
                1
            },
            message: e.to_string(),
        }),
    }
}
