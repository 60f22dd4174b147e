//! The runs of a reproduction in parallel: every job is independent and deterministic, so
//! the results (returned in the jobs' order) do not depend on the thread count.
//!
//! Jobs start longest first (by a relative cost the paper gives), so that a long job does not
//! start last and keep one thread busy alone. Progress is counted in 10 000 units shared out
//! by cost.

use crate::progress::Progress;
use std::cell::Cell;
use std::sync::Mutex;

/// The worker threads could not be started.
#[derive(Debug, Clone)]
pub struct PoolError {
    /// The thread count asked for (`None`: one per core).
    pub threads: Option<usize>,
    /// The thread pool's error.
    pub message: String,
}

/// Run `work` on every job on `threads` threads (default one per core), longest (`cost`)
/// first, and return the results in the order of `jobs`; the first failed job (in that order)
/// is the error. `work` gets a callback for the fraction of its job done; `progress` hears
/// the total under `label`.
pub fn run_jobs<J, R, E>(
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
