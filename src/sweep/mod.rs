//! Parameter sweeps: `granchain sweep plan|run|collect|submit`.
//!
//! A spec ([`spec`]) names a base run config, axes over its keys and the observables to
//! collect; [`plan`] turns it into checked tasks (every value validated exactly as
//! `granchain run --set` would); [`exec`] runs them on a rayon pool into a sweep directory
//! ([`dir`]), one atomic result file per task, skipping tasks already done; [`collect`] merges
//! them into CSV and NPY in task order; [`slurm`] runs the same tasks as a SLURM job array;
//! [`plot`] draws a collected observable against an axis (`granchain report sweep`);
//! [`locate`] refines extrema and level crossings along an axis, each round a sweep
//! ([`locate_run`], `granchain sweep locate`).
//! The command line only parses flags and prints; everything here takes plain options.

pub mod claim;
pub mod collect;
pub mod dir;
pub mod exec;
pub mod hash;
pub mod locate;
pub mod locate_run;
pub mod observables;
pub mod plan;
pub mod plot;
pub mod slurm;
pub mod spec;

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a sweep could not be planned, run, collected or plotted.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum SweepError {
    /// A spec (or its base config) that cannot be read.
    #[error("{path}: cannot read: {message}")]
    Read {
        /// The file, as named in messages.
        path: String,
        /// The I/O error.
        message: String,
    },
    /// A spec with syntax or axis problems (all of them, one a line).
    #[error("{path}: {}", .problems.join("\n"))]
    Spec {
        /// The spec file.
        path: String,
        /// What is wrong.
        problems: Vec<String>,
    },
    /// Task configs that do not check (at most 20, then a count).
    #[error("{path}: the sweep was not started:\n{}", .problems.join("\n"))]
    Tasks {
        /// The spec file.
        path: String,
        /// What is wrong, naming task and axis values.
        problems: Vec<String>,
    },
    /// A directory without a readable manifest.
    #[error(
        "{}: cannot read: {message} (not a sweep directory? `granchain sweep run SPEC --out DIR` creates one)",
        .path.display()
    )]
    NotASweep {
        /// The manifest path.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// A manifest that does not parse.
    #[error("{}: {message}", .path.display())]
    Manifest {
        /// The manifest path.
        path: PathBuf,
        /// The parse error.
        message: String,
    },
    /// The directory belongs to another sweep.
    #[error(
        "{} holds another sweep ({differ}, or other columns): choose another --out, or delete it to start over",
        .dir.display()
    )]
    OtherSweep {
        /// The sweep directory.
        dir: PathBuf,
        /// The first difference found.
        differ: String,
    },
    /// A file that could not be written.
    #[error("{}: {message}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// A `--task` selection that is not `I` or `I-J`, or out of range.
    #[error("--task {given}: `{part}` is not I or I-J (tasks are 0..={last})")]
    BadTask {
        /// The whole selection.
        given: String,
        /// The offending part.
        part: String,
        /// The last task index.
        last: usize,
    },
    /// An empty `--task` selection.
    #[error("--task {given}: no task given")]
    NoTask {
        /// The selection.
        given: String,
    },
    /// The worker threads could not start.
    #[error(transparent)]
    Jobs(#[from] crate::jobs::JobsError),
    /// A task result holds a value that is not a number.
    #[error("{}: value {value} is not a number", .path.display())]
    NotANumber {
        /// The task result file.
        path: PathBuf,
        /// The value.
        value: String,
    },
    /// Tasks without a result.
    #[error(
        "{}: {} of {total} task(s) have no result yet: {}; run the sweep again (`granchain sweep run` skips the tasks already done) or `granchain sweep submit --slurm --retry-failed`",
        .dir.display(),
        .missing.len(),
        collect::list(.missing)
    )]
    Incomplete {
        /// The sweep directory.
        dir: PathBuf,
        /// The tasks without a result.
        missing: Vec<usize>,
        /// All tasks.
        total: usize,
    },
    /// A CSV or NPY encoding or decoding error.
    #[error("{0}")]
    Table(String),
    /// No collected `sweep.csv` to plot.
    #[error("{}: {message} (run `granchain sweep collect {}` first)", .path.display(), .dir.display())]
    NotCollected {
        /// The CSV path.
        path: PathBuf,
        /// The sweep directory.
        dir: PathBuf,
        /// The read error.
        message: String,
    },
    /// A plotted column that the collected CSV does not have.
    #[error(
        "{}: no column `{name}`; {}columns: {}",
        .path.display(),
        .closest.as_ref().map(|s| format!("did you mean `{s}`? ")).unwrap_or_default(),
        .columns.join(", ")
    )]
    NoColumn {
        /// The CSV path.
        path: PathBuf,
        /// The column asked for.
        name: String,
        /// The closest column, if one is close.
        closest: Option<String>,
        /// Every column.
        columns: Vec<String>,
    },
    /// A figure that could not be drawn or written.
    #[error("{0}")]
    Figure(String),
}

/// Read a spec and check every task of it.
pub fn load_plan(spec: &Path) -> Result<plan::Plan, SweepError> {
    load_plan_forced(spec, false)
}

/// [`load_plan`], with `force` (the command line's `--force`) setting the spec's
/// `sweep.force`: the stability and run-length refusals are skipped, and the directory's
/// `spec.toml` (what SLURM jobs run) says so too.
pub fn load_plan_forced(spec: &Path, force: bool) -> Result<plan::Plan, SweepError> {
    let mut s = spec::Spec::load(spec)?;
    s.file.sweep.force |= force;
    plan::Plan::new(s)
}

/// The sweep directory: `out`, else the spec's `sweep.out`, else `out/sweeps/<spec stem>`.
pub fn out_dir(plan: &plan::Plan, spec: &Path, out: &Option<PathBuf>) -> PathBuf {
    out.clone()
        .or_else(|| plan.spec.file.sweep.out.clone())
        .unwrap_or_else(|| {
            PathBuf::from("out")
                .join("sweeps")
                .join(spec.file_stem().unwrap_or_default())
        })
}
