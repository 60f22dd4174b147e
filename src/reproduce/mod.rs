//! Reproductions of published studies: rerun every simulation of a paper, redraw its figures,
//! write the data behind them and test each of its claims with a stated measure and criterion.
//!
//! The parts every paper shares live here: [`claim`] (a claim, its test and its verdict),
//! [`checks`] (self-checks of a reproduction against reruns), [`crate::jobs::run_by_cost`] (the runs in
//! parallel, deterministically) and [`files`] (CSV, figures and the report in one directory).
//! A paper is one folder (e.g. [`huang2014`]) plus one line in [`PAPERS`]; [`reproduce`] looks
//! the name up and runs it.

#![warn(missing_docs)]

pub mod checks;
pub mod claim;
pub mod files;

pub use claim::Claim;

use crate::config::Config;
use crate::error::{ConfigErrors, InvalidValue, RunError};
use crate::progress::Progress;
use std::fmt;
use std::path::PathBuf;
use std::time::Instant;
use thiserror::Error;

/// A reproducible paper: its registry entry.
pub struct Paper {
    /// The name `granchain reproduce NAME` takes, also the default output folder
    /// `reports/NAME`.
    pub name: &'static str,
    /// The paper's title.
    pub title: &'static str,
    /// Authors, journal, volume, page, year and DOI.
    pub citation: &'static str,
    /// Runs the reproduction and writes its files into `opts.out`.
    pub run: fn(&ReproduceOptions, &dyn Progress) -> Result<Reproduced, ReproduceError>,
}

/// Declares each paper's module (`src/reproduce/NAME/mod.rs`, which defines `PAPER`) and
/// lists it in [`PAPERS`].
macro_rules! papers {
    ($($name:ident),* $(,)?) => {
        $(pub mod $name;)*
        /// Every paper [`reproduce`] knows, in registry order.
        pub static PAPERS: &[Paper] = &[$($name::PAPER),*];
    };
}

// The registry: a new paper is a folder src/reproduce/NAME/ and one line here.
papers! {
    huang2014,
}

/// What to reproduce, where, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOptions {
    /// The paper's name in [`PAPERS`].
    pub paper: String,
    /// Output directory (the command line's default is `reports/<paper>`).
    pub out: PathBuf,
    /// Integration method instead of the paper's (see `granchain methods`).
    pub method: Option<String>,
    /// Time step, s, instead of the paper's (fixed-step methods).
    pub dt: Option<f64>,
    /// Relative tolerance (adaptive methods).
    pub rtol: Option<f64>,
    /// Absolute tolerance on displacements, m (adaptive methods).
    pub atol: Option<f64>,
    /// Worker threads (default: one per core); must be >= 1.
    pub jobs: Option<usize>,
}

impl ReproduceOptions {
    /// The paper's own settings, written to `reports/<paper>`.
    pub fn new(paper: impl Into<String>) -> Self {
        let paper = paper.into();
        ReproduceOptions {
            out: PathBuf::from("reports").join(&paper),
            paper,
            method: None,
            dt: None,
            rtol: None,
            atol: None,
            jobs: None,
        }
    }

    /// `base` with the method settings of these options in place of its own.
    pub fn apply_method(&self, base: &mut Config) {
        base.integrator
            .override_with(self.method.as_deref(), self.dt, self.rtol, self.atol);
    }

    /// A paper's base config with these options' method settings, checked.
    pub fn base_config(&self, mut base: Config) -> Result<Config, ReproduceError> {
        self.apply_method(&mut base);
        base.resolve().map_err(ReproduceError::Config)?;
        Ok(base)
    }
}

/// What a paper's run function hands back.
#[derive(Debug, Clone)]
pub struct Reproduced {
    /// Every tested claim with its verdict, in the paper's order.
    pub claims: Vec<Claim>,
    /// The names of the files written, in the order they were written.
    pub files: Vec<String>,
}

/// The outcome of [`reproduce`]: the claims, the files and the wall time. Its [`Display`]
/// is the command line's summary (one line per claim, then the files).
///
/// [`Display`]: fmt::Display
#[derive(Debug, Clone)]
pub struct ReproduceSummary {
    /// Every tested claim with its verdict.
    pub claims: Vec<Claim>,
    /// The names of the files written into `out`.
    pub files: Vec<String>,
    /// The output directory.
    pub out: PathBuf,
    /// Wall time of the reproduction, s.
    pub wall_seconds: f64,
}

impl fmt::Display for ReproduceSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in &self.claims {
            writeln!(f, "{:<3} {:<15} {}", c.id, c.verdict(), c.claim)?;
        }
        writeln!(
            f,
            "wrote {} files to {} in {:.1} s",
            self.files.len(),
            self.out.display(),
            self.wall_seconds
        )
    }
}

/// Why a reproduction did not complete.
#[derive(Debug, Error)]
pub enum ReproduceError {
    /// Bad input: no paper of that name.
    #[error(
        "unknown paper \"{name}\"; {}known: {}",
        suggestion.as_ref().map(|s| format!("did you mean `{s}`? ")).unwrap_or_default(),
        known.join(", ")
    )]
    UnknownPaper {
        /// The name asked for.
        name: String,
        /// The closest known name, if any is close.
        suggestion: Option<String>,
        /// Every known name.
        known: Vec<String>,
    },
    /// Bad input: zero worker threads.
    #[error("--jobs = 0: must be >= 1 (worker threads)")]
    ZeroJobs,
    /// Bad input: the paper's config with the method options is invalid.
    #[error("{0}")]
    Config(ConfigErrors),
    /// A failed run: the paper's plan is inconsistent (each problem named).
    #[error("{}", problems.join("; "))]
    Plan {
        /// What is wrong with the plan.
        problems: Vec<String>,
    },
    /// A failed run: the method of a plan's base config is unknown.
    #[error("{0}")]
    Method(InvalidValue),
    /// A failed run: one job's config does not resolve.
    #[error("{job}: {errors}")]
    JobConfig {
        /// The job, e.g. `main run, gamma 0.5`.
        job: String,
        /// What is wrong with its config.
        errors: ConfigErrors,
    },
    /// A failed run: one job's simulation failed.
    #[error("{job}: {error}")]
    Run {
        /// The job, e.g. `main run, gamma 0.5`.
        job: String,
        /// Why it failed.
        error: RunError,
    },
    /// A failed run: the worker threads could not be started.
    #[error("cannot start {threads:?} threads: {message}")]
    Threads {
        /// The thread count asked for.
        threads: Option<usize>,
        /// The thread pool's error.
        message: String,
    },
    /// A failed run: a file could not be written.
    #[error("{}: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The system's error.
        message: String,
    },
    /// A failed run: a figure could not be drawn or written (the message names the file).
    #[error("{0}")]
    Figure(String),
    /// Stopped by Ctrl-C ([`crate::run::INTERRUPTED`]); files are written only after every
    /// run has finished.
    #[error("interrupted by Ctrl-C; nothing was written to {}", out.display())]
    Interrupted {
        /// The output directory.
        out: PathBuf,
    },
}

impl ReproduceError {
    /// True for bad input (unknown paper, zero threads, an invalid method setting), as
    /// opposed to a failed run or an interruption.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            ReproduceError::UnknownPaper { .. }
                | ReproduceError::ZeroJobs
                | ReproduceError::Config(_)
        )
    }
}

impl From<crate::jobs::PoolError> for ReproduceError {
    fn from(e: crate::jobs::PoolError) -> Self {
        ReproduceError::Threads {
            threads: e.threads,
            message: e.message,
        }
    }
}

/// The registry entry of the paper called `name`; an unknown name suggests the closest.
pub fn find_paper(name: &str) -> Result<&'static Paper, ReproduceError> {
    PAPERS.iter().find(|p| p.name == name).ok_or_else(|| {
        let names: Vec<&str> = PAPERS.iter().map(|p| p.name).collect();
        ReproduceError::UnknownPaper {
            name: name.to_string(),
            suggestion: crate::suggest::closest(name, &names).map(|s| s.to_string()),
            known: names.iter().map(|s| s.to_string()).collect(),
        }
    })
}

/// Reproduce the paper `opts.paper`: run it, write its files into `opts.out` and return the
/// verdicts. `progress` hears about the runs.
pub fn reproduce(
    opts: &ReproduceOptions,
    progress: &dyn Progress,
) -> Result<ReproduceSummary, ReproduceError> {
    let paper = find_paper(&opts.paper)?;
    if opts.jobs == Some(0) {
        return Err(ReproduceError::ZeroJobs);
    }
    let t0 = Instant::now();
    let done = (paper.run)(opts, progress);
    if crate::run::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
        // A reproduction writes its files only after every run has finished.
        return Err(ReproduceError::Interrupted {
            out: opts.out.clone(),
        });
    }
    let done = done?;
    Ok(ReproduceSummary {
        claims: done.claims,
        files: done.files,
        out: opts.out.clone(),
        wall_seconds: t0.elapsed().as_secs_f64(),
    })
}

// ------------------------------------------------------------------------------------------
// The command-line adapter.
