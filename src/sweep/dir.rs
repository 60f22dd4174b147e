//! The sweep directory:
//! - `sweep.json`: the manifest (axes, columns, every task's config hash and axis values);
//! - `spec.toml`: the spec with its base config inlined (what SLURM jobs run);
//! - `tasks/NNNNN.json`: one result per task, written atomically when the task ends;
//! - `sweep.csv`, `sweep.npy`: the collected results (`granchain sweep collect DIR`);
//! - `slurm/`: job scripts, the submission record and the jobs' logs.

use super::plan::{Manifest, Plan};
use super::SweepError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One task's result file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaskResult {
    /// Index of the task in the plan, from 0.
    pub task: usize,
    /// Config hash; must match the manifest's.
    pub hash: String,
    /// False when the run failed (blow-up, energy drift, ...): a result, not a missing task.
    pub ok: bool,
    /// The run's error message when `ok` is false.
    pub error: Option<String>,
    /// Names of the observable columns, in the order of `values`.
    pub columns: Vec<String>,
    /// Observable values, each written with Rust's shortest round-trip formatting, so the
    /// collected numbers are the computed ones bit for bit.
    pub values: Vec<String>,
    /// Wall-clock time of the run, s (kept here, not collected).
    pub wall_seconds: f64,
    /// Process that ran it (`pid@host`, plus the SLURM job when there is one).
    pub worker: String,
}

/// Path of the sweep manifest, `<dir>/sweep.json`.
pub fn manifest_path(dir: &Path) -> PathBuf {
    dir.join("sweep.json")
}

/// Path of the result file of task `task`, `<dir>/tasks/NNNNN.json`.
pub fn task_path(dir: &Path, task: usize) -> PathBuf {
    dir.join("tasks").join(format!("{task:05}.json"))
}

/// Read the sweep manifest of `dir`.
pub fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    let p = manifest_path(dir);
    let text = std::fs::read_to_string(&p).map_err(|e| SweepError::NotASweep {
        path: p.clone(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| SweepError::Manifest {
        path: p.clone(),
        message: e.to_string(),
    })
}

/// Create the directory for `plan` or check that it belongs to the same sweep.
pub fn prepare(plan: &Plan, dir: &Path) -> Result<(), SweepError> {
    let m = plan.manifest();
    let mp = manifest_path(dir);
    if mp.exists() {
        let old = read_manifest(dir)?;
        if old.tasks != m.tasks || old.columns != m.columns {
            let differ = old
                .tasks
                .iter()
                .zip(&m.tasks)
                .find(|(a, b)| a != b)
                .map(|(a, _)| format!("task {} differs", a.task))
                .unwrap_or_else(|| {
                    format!(
                        "{} tasks there, {} in the spec",
                        old.tasks.len(),
                        m.tasks.len()
                    )
                });
            return Err(SweepError::OtherSweep {
                dir: dir.to_path_buf(),
                differ,
            });
        }
        return Ok(());
    }
    let w = |p: PathBuf, text: String| {
        crate::output::write_atomic(&p, text.as_bytes()).map_err(|e| SweepError::Write {
            path: p.clone(),
            message: e.to_string(),
        })
    };
    w(dir.join("spec.toml"), plan.spec.self_contained())?;
    // The manifest last: its presence marks a prepared directory.
    w(mp, serde_json::to_string_pretty(&m).unwrap() + "\n")
}

/// A task's result if it is complete and belongs to this sweep (`None` if absent or torn).
pub fn read_result(dir: &Path, task: usize, hash: &str, columns: &[String]) -> Option<TaskResult> {
    let text = std::fs::read_to_string(task_path(dir, task)).ok()?;
    let r: TaskResult = serde_json::from_str(&text).ok()?;
    (r.task == task && r.hash == hash && r.columns == columns && r.values.len() == columns.len())
        .then_some(r)
}

/// Who is running: `pid@host` and the SLURM job id if any.
pub fn worker_id() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "?".into());
    let mut w = format!("{}@{host}", std::process::id());
    if let Ok(j) = std::env::var("SLURM_JOB_ID") {
        w += &format!(" slurm job {j}");
        if let Ok(a) = std::env::var("SLURM_ARRAY_TASK_ID") {
            w += &format!(" array index {a}");
        }
    }
    w
}
