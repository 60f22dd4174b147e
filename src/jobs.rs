//! The one parallel job runner: a list of independent jobs on N threads, results in input
//! order whatever the thread count, progress reported through [`Progress`], and no new job
//! started once Ctrl-C has been seen ([`crate::run::INTERRUPTED`]).
//!
//! Each job's result depends only on the job, so the results are the same for any number of
//! threads (timings aside). Validation, the study's dt/rtol grid, advise's pilots and
//! parameter sweeps run through [`run`] (or [`run_all`]); the reproductions, whose runs differ
//! in length by orders of magnitude, through [`run_by_cost`].

use crate::progress::Progress;
use std::cell::Cell;
use std::sync::atomic::Ordering;
use std::sync::Mutex;
use thiserror::Error;

/// How to run a list of jobs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options<'a> {
    /// Worker threads; `None`: the current rayon pool (one thread per core by default).
    pub threads: Option<usize>,
    /// What the progress display calls the work.
    pub label: &'a str,
}

/// The runner could not start.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum JobsError {
    /// The worker threads could not be created.
    #[error("cannot start threads: {0}")]
    Threads(String),
}

/// The results of a run of jobs, in the order of the jobs.
#[derive(Debug)]
pub struct Finished<R> {
    /// One entry per job: `None` for a job not started because of Ctrl-C.
    pub results: Vec<Option<R>>,
    /// Ctrl-C was seen while the jobs ran (some results may be missing).
    pub interrupted: bool,
}

impl<R> Finished<R> {
    /// The results of the jobs that ran, in job order.
    pub fn completed(self) -> impl Iterator<Item = R> {
        self.results.into_iter().flatten()
    }
}

/// Run `work` on every job, on `options.threads` threads, one job at a time per thread.
/// `progress` is told the number of jobs and advanced by one as each finishes.
pub fn run<J, R, F>(
    jobs: &[J],
    options: Options,
    progress: &dyn Progress,
    work: F,
) -> Result<Finished<R>, JobsError>
where
    J: Sync,
    R: Send,
    F: Fn(&J) -> R + Sync,
{
    use rayon::prelude::*;
    progress.start(jobs.len() as u64, options.label);
    let go = || -> Vec<Option<R>> {
        jobs.par_iter()
            .with_max_len(1)
            .map(|j| {
                if crate::run::INTERRUPTED.load(Ordering::Relaxed) {
                    return None;
                }
                let r = work(j);
                progress.advance(1);
                Some(r)
            })
            .collect()
    };
    let results = match options.threads {
        None => go(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| JobsError::Threads(e.to_string()))?
            .install(go),
    };
    progress.finish();
    Ok(Finished {
        results,
        interrupted: crate::run::INTERRUPTED.load(Ordering::Relaxed),
    })
}

/// [`run`] on the current pool, for jobs whose results are all needed: a job not started
/// because of Ctrl-C is run anyway (its run then stops at once with
/// [`crate::error::RunError::Interrupted`], which the caller reports as such).
pub fn run_all<J, R, F>(jobs: &[J], label: &str, progress: &dyn Progress, work: F) -> Vec<R>
where
    J: Sync,
    R: Send,
    F: Fn(&J) -> R + Sync,
{
    use rayon::prelude::*;
    progress.start(jobs.len() as u64, label);
    let out = jobs
        .par_iter()
        .with_max_len(1)
        .map(|j| {
            let r = work(j);
            progress.advance(1);
            r
        })
        .collect();
    progress.finish();
    out
}

/// The worker threads could not be started.
#[derive(Debug, Clone)]
pub struct PoolError {
    /// The thread count asked for (`None`: one per core).
    pub threads: Option<usize>,
    /// The thread pool's error.
    pub message: String,
}

/// Run `work` on every job on `threads` threads (default one per core), longest (`cost`)
/// first (so that a long job does not start last and keep one thread busy alone), with
/// progress counted in 10 000 units shared out by cost, and return the results in the order of `jobs`; the first failed job (in that order)
/// is the error. `work` gets a callback for the fraction of its job done; `progress` hears
/// the total under `label`.
pub fn run_by_cost<J, R, E>(
    jobs: &[J],
    cost: impl Fn(&J) -> f64,
    threads: Option<usize>,
    label: &str,
    progress: &dyn Progress,
    work: impl Fn(&J, &dyn Fn(f64)) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E>
where
    J: Sync,
    R: Send,
    E: Send + From<PoolError>,
{
    const UNITS: f64 = 10_000.0;
    let costs: Vec<f64> = jobs.iter().map(&cost).collect();
    let total: f64 = costs.iter().sum();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let results: Mutex<Vec<Option<Result<R, E>>>> = Mutex::new(Vec::new());
    results.lock().unwrap().resize_with(jobs.len(), || None);
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| PoolError {
        threads,
        message: e.to_string(),
    })?;
    progress.start(UNITS as u64, label);
    pool.scope_fifo(|s| {
        for &i in &order {
            let (job, results, work) = (&jobs[i], &results, &work);
            let units = (UNITS * costs[i] / total).round() as u64;
            s.spawn_fifo(move |_| {
                let done = Cell::new(0u64);
                let tick = |f: f64| {
                    let u = (f * units as f64) as u64;
                    if u > done.get() {
                        progress.advance(u - done.get());
                        done.set(u);
                    }
                };
                let r = work(job, &tick);
                progress.advance(units.saturating_sub(done.get()));
                results.lock().unwrap()[i] = Some(r);
            });
        }
    });
    progress.finish();
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}
