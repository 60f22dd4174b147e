//! Running tasks: in parallel ([`crate::jobs`]), each result written atomically as it
//! completes, tasks already done skipped (so an interrupted sweep resumes where it stopped and
//! no finished task runs twice). Each task is claimed first ([`claim`]), so several processes
//! may run one sweep directory at once: a task claimed by a live worker is left to it (and
//! waited for: every worker returns only when each of its tasks has a result or failed
//! here), one claimed by a dead worker is taken over.

use super::claim;
use super::dir::{self, TaskResult};
use super::plan::{Plan, Task};
use super::SweepError;
use crate::error::RunError;
use crate::progress::Progress;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// What a `run_tasks` call did.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Tasks selected to run.
    pub selected: usize,
    /// Selected tasks skipped because their result was already there.
    pub skipped: usize,
    /// Tasks run.
    pub ran: usize,
    /// Tasks whose run failed (recorded with `ok = false`).
    pub run_failed: Vec<usize>,
    /// Tasks not written: interrupted, or the result could not be written.
    pub not_written: Vec<(usize, String)>,
    /// Whether the call was interrupted (Ctrl-C).
    pub interrupted: bool,
    /// Wall-clock time of the whole call, s.
    pub wall_seconds: f64,
    /// Sum of the task runs' wall times (the CPU time of the sweep, near enough).
    pub task_seconds: f64,
}

/// Parse `--task`: `I`, `I-J` (inclusive) or comma-separated lists of those.
pub fn parse_selection(s: &str, n: usize) -> Result<Vec<usize>, SweepError> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || SweepError::BadTask {
            given: s.to_string(),
            part: part.to_string(),
            last: n.saturating_sub(1),
        };
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (
                a.trim().parse().map_err(|_| bad())?,
                b.trim().parse().map_err(|_| bad())?,
            ),
            None => {
                let a: usize = part.parse().map_err(|_| bad())?;
                (a, a)
            }
        };
        if a > b || b >= n {
            return Err(bad());
        }
        out.extend(a..=b);
    }
    if out.is_empty() {
        return Err(SweepError::NoTask {
            given: s.to_string(),
        });
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// Run the `selection` (all tasks if `None`) of `plan` into `dir` with `jobs` threads, one
/// unit of `progress` per task run.
pub fn run_tasks(
    plan: &Plan,
    dir: &Path,
    selection: Option<&[usize]>,
    jobs: Option<usize>,
    progress: &dyn Progress,
) -> Result<Outcome, SweepError> {
    dir::prepare(plan, dir)?;
    let tasks_dir = dir.join("tasks");
    std::fs::create_dir_all(&tasks_dir).map_err(|e| SweepError::Write {
        path: tasks_dir.clone(),
        message: e.to_string(),
    })?;
    let wall = Instant::now();
    let all: Vec<usize> = (0..plan.tasks.len()).collect();
    let selected = selection.unwrap_or(&all);
    let cols = &plan.observable_columns;
    let pending: Vec<&Task> = selected
        .iter()
        .map(|&i| &plan.tasks[i])
        .filter(|t| dir::read_result(dir, t.index, &t.hash, cols).is_none())
        .collect();
    let mut outcome = Outcome {
        selected: selected.len(),
        skipped: selected.len() - pending.len(),
        ..Outcome::default()
    };
    let worker = dir::worker_id();
    let abort_after: Option<usize> = std::env::var("GRANCHAIN_TEST_ABORT_AFTER")
        .ok()
        .and_then(|s| s.parse().ok());
    // Test hook: a line `TASK PID` appended here after each result is written, so a test can
    // count how often each task was completed across processes.
    let done_log = std::env::var_os("GRANCHAIN_TEST_DONE_LOG");
    let written = AtomicUsize::new(0);
    // (run failed, not written, task seconds, ran, done by another worker, claimed by another)
    type Log = (
        Vec<usize>,
        Vec<(usize, String)>,
        f64,
        usize,
        usize,
        Vec<usize>,
    );
    let log: Mutex<Log> = Mutex::new((Vec::new(), Vec::new(), 0.0, 0, 0, Vec::new()));
    let options = crate::jobs::Options {
        threads: jobs,
        label: "sweep",
    };
    // Once a result cannot be written (a full disk), no further task is started: its work
    // would be lost the same way. The tasks not started are listed as not written.
    let write_failed = std::sync::atomic::AtomicBool::new(false);
    let heartbeat = claim::Heartbeat::start();
    let mut round: Vec<&Task> = pending;
    loop {
        let finished = crate::jobs::run(&round, options, progress, |t| {
            if write_failed.load(Ordering::SeqCst) {
                log.lock().unwrap().1.push((
                    t.index,
                    "not started: an earlier result could not be written".into(),
                ));
                return;
            }
            let done = || dir::read_result(dir, t.index, &t.hash, cols).is_some();
            if done() {
                log.lock().unwrap().4 += 1;
                return;
            }
            let claim = match claim::try_claim(dir, t.index) {
                Err(e) => {
                    let p = claim::claim_path(dir, t.index);
                    log.lock().unwrap().1.push((
                        t.index,
                        format!("cannot claim the task {}: {e}", p.display()),
                    ));
                    return;
                }
                Ok(claim::Claimed::Other(_)) => {
                    log.lock().unwrap().5.push(t.index);
                    return;
                }
                Ok(claim::Claimed::Mine(c)) => c,
            };
            // Finished by another worker between the look above and the claim.
            if done() {
                claim::release(&claim);
                log.lock().unwrap().4 += 1;
                return;
            }
            heartbeat.hold(&claim);
            let r = run_one(plan, t, &worker);
            let mut g = log.lock().unwrap();
            // The claim taken over while this worker ran (it was silent past the heartbeat
            // timeout, and taken for dead): the other worker's result is the task's. The
            // check right before the rename is the one that counts; the heartbeat may have
            // seen it earlier, and then nothing is staged at all.
            let lost = |g: &mut Log| {
                eprintln!(
                    "task {}: the claim {} was taken over by another worker (the claim now: {}) \
                     while this one was silent for longer than the heartbeat timeout ({} s); this worker's \
                     result is discarded, the task's result is the other worker's",
                    t.index,
                    claim.path().display(),
                    claim.holder(),
                    claim::heartbeat_timeout().as_secs_f64()
                );
                if done() {
                    g.4 += 1;
                } else {
                    g.5.push(t.index); // wait for the other worker's result
                }
            };
            match r {
                None => g.1.push((t.index, "interrupted".into())),
                Some(_) if claim.lost() => lost(&mut g),
                Some(res) => {
                    let text = serde_json::to_string_pretty(&res).unwrap() + "\n";
                    let path = dir::task_path(dir, t.index);
                    match crate::output::write_atomic_if(&path, text.as_bytes(), || {
                        claim.still_mine()
                    }) {
                        Err(e) => {
                            write_failed.store(true, Ordering::SeqCst);
                            g.1.push((
                                t.index,
                                format!("cannot write the result {}: {e}", path.display()),
                            ))
                        }
                        Ok(false) => lost(&mut g),
                        Ok(true) => {
                            if let Some(p) = &done_log {
                                use std::io::Write;
                                if let Ok(mut f) = std::fs::OpenOptions::new()
                                    .append(true)
                                    .create(true)
                                    .open(p)
                                {
                                    // One write per line: `writeln!` on a file makes a
                                    // write per piece, which workers appending at once
                                    // interleave.
                                    let line = format!("{} {}\n", t.index, std::process::id());
                                    let _ = f.write_all(line.as_bytes());
                                }
                            }
                            g.2 += res.wall_seconds;
                            g.3 += 1;
                            if !res.ok {
                                g.0.push(t.index);
                            }
                            let n = written.fetch_add(1, Ordering::SeqCst) + 1;
                            if abort_after.is_some_and(|k| n >= k) {
                                // Test hook: simulate a crash right after the k-th result.
                                eprintln!("GRANCHAIN_TEST_ABORT_AFTER: aborting after {n} task(s)");
                                std::process::abort();
                            }
                        }
                    }
                }
            }
            drop(g);
            heartbeat.drop_claim(&claim);
            claim::release(&claim);
        })?;
        let mut g = log.lock().unwrap();
        // Tasks not started because of Ctrl-C.
        for (t, r) in round.iter().zip(&finished.results) {
            if r.is_none() {
                g.1.push((t.index, "interrupted".to_string()));
            }
        }
        let others = std::mem::take(&mut g.5);
        drop(g);
        if others.is_empty()
            || write_failed.load(Ordering::SeqCst)
            || crate::run::INTERRUPTED.load(Ordering::Relaxed)
        {
            break;
        }
        // Tasks another live worker is running: wait for their results, or for their
        // claims to go stale (the worker died) and run them here.
        std::thread::sleep(std::time::Duration::from_millis(200));
        round = others.iter().map(|&i| &plan.tasks[i]).collect();
    }
    drop(heartbeat);
    let (mut failed, mut not_written, secs, ran, by_others, _) = log.into_inner().unwrap();
    outcome.skipped += by_others;
    failed.sort_unstable();
    not_written.sort();
    outcome.run_failed = failed;
    outcome.interrupted = crate::run::INTERRUPTED.load(Ordering::Relaxed);
    outcome.not_written = not_written;
    outcome.task_seconds = secs;
    outcome.ran = ran;
    outcome.wall_seconds = wall.elapsed().as_secs_f64();
    Ok(outcome)
}

/// Run one task; `None` when interrupted (nothing is written then).
fn run_one(plan: &Plan, t: &Task, worker: &str) -> Option<TaskResult> {
    let obs = &plan.spec.file.observables;
    let start = Instant::now();
    let r = t.config.resolve().expect("checked by Plan::new");
    let out = crate::run::simulate(&r, None);
    let (ok, error, values) = match out {
        Ok(out) => (true, None, super::observables::values(obs, &out)),
        Err(RunError::Interrupted { .. }) => return None,
        Err(e) => (
            false,
            Some(e.to_string()),
            super::observables::nan_values(obs),
        ),
    };
    Some(TaskResult {
        task: t.index,
        hash: t.hash.clone(),
        ok,
        error,
        columns: plan.observable_columns.clone(),
        values: values.iter().map(|v| format!("{v:?}")).collect(),
        wall_seconds: start.elapsed().as_secs_f64(),
        worker: worker.to_string(),
    })
}
