//! The SLURM backend: a job-array script in the sweep directory, each array index running a
//! chunk of tasks through `granchain sweep run --task`; `sbatch` to submit, `squeue` to
//! follow, `scontrol` (or `sacct` where accounting is on) for the final state of each index.
//! A task counts as done only when its result file is there and valid: a job that "COMPLETED"
//! without writing it is still a failed task.
//!
//! Why an index failed is read, in order of trust, from the controller (`scontrol`, which
//! keeps an ended job for `MinJobAge`, 300 s by default), from `sacct` where accounting is on,
//! from the states recorded in `slurm/submissions.json` when `--wait` saw the job end, and
//! from what the index left behind: the status line its script writes to the log when
//! granchain dies (killed by a signal, non-zero exit), slurmstepd's `*** ... CANCELLED ...`
//! line, and the claim files of tasks started and never finished. sacct shows an exit code
//! above 128 less 128 (137, granchain killed by SIGKILL, reads `9:0`); the script's status
//! line in the log says which of the two it was.

use super::collect::{self, list};
use super::dir;
use super::plan::Plan;
use super::SweepError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Options of `sweep submit --slurm`.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// SLURM partition (`sbatch --partition`).
    pub partition: Option<String>,
    /// Time limit per array index (`sbatch --time`).
    pub time: Option<String>,
    /// At most this many array indices running at once.
    pub array_max: Option<usize>,
    /// Tasks run by each array index.
    pub tasks_per_job: usize,
    /// Follow the job until it ends, then list failed tasks and collect.
    pub wait: bool,
    /// With `wait`: give up following after this long, s (the job keeps running).
    pub wait_timeout: Option<f64>,
    /// Resubmit the tasks of earlier submissions that have no result.
    pub retry_failed: bool,
    /// Write the job script but do not submit it.
    pub script_only: bool,
}

/// Why a submission was refused (bad input: exit 2) or failed (exit 1).
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SubmitError {
    /// The sweep directory cannot be prepared or read (input).
    #[error(transparent)]
    Directory(SweepError),
    /// An earlier job of this sweep is still queued or running (input).
    #[error(
        "{}: job {job} (submission {number}) is still queued or running; wait for it (`squeue -j {job}`) before submitting again",
        .dir.display()
    )]
    Busy {
        /// The sweep directory.
        dir: PathBuf,
        /// The job id.
        job: String,
        /// The submission number.
        number: usize,
    },
    /// Submitted before, with tasks missing, and `--retry-failed` not given (input).
    #[error(
        "{}: submitted before (job {job}), and {} task(s) have no result: {}\n{report}pass --retry-failed to resubmit only those",
        .dir.display(),
        .pending.len(),
        list(.pending)
    )]
    SubmittedBefore {
        /// The sweep directory.
        dir: PathBuf,
        /// The earlier job id (`?` if unknown).
        job: String,
        /// Tasks without a result.
        pending: Vec<usize>,
        /// Which submission ran each, and its log.
        report: String,
    },
    /// Collecting the results failed.
    #[error(transparent)]
    Collect(SweepError),
    /// A SLURM command could not run or failed, or the wait timed out.
    #[error("{0}")]
    Slurm(String),
    /// A file could not be written.
    #[error("{0}")]
    Write(String),
    /// The job ended with tasks that wrote no result.
    #[error(
        "job {job} ended with {} task(s) without a result, in {indices} array index(es):\n{report}resubmit exactly those (tasks with a result are never run again) with\n  granchain sweep submit SPEC --slurm --out {} --retry-failed --wait",
        .failed.len(),
        .dir.display()
    )]
    TasksFailed {
        /// The sweep directory.
        dir: PathBuf,
        /// The job id.
        job: String,
        /// Tasks without a result.
        failed: Vec<usize>,
        /// Array indices (of this or earlier submissions) that held them.
        indices: usize,
        /// Each failed index: its state, the tasks it held and lost, why, and its log.
        report: String,
    },
}

/// The final state of one array index, as SLURM gave it.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct IndexState {
    /// `JobState` of scontrol or `State` of sacct: COMPLETED, FAILED, CANCELLED, TIMEOUT, ...
    /// (sacct's `CANCELLED by UID` is kept as `CANCELLED`, the word scontrol gives).
    pub state: String,
    /// `ExitCode`, `code:signal` (the batch script's exit code, the signal that ended it).
    pub exit: String,
    /// The state came from `sacct`, whose exit codes above 128 are shown less 128 (a script
    /// that exits 137 reads `9:0`): such a code is ambiguous until the log says which it was.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub from_sacct: bool,
}

/// States an index does not leave again (anything else is still pending, running, or on its
/// way to one of these).
const FINAL_STATES: [&str; 9] = [
    "BOOT_FAIL",
    "CANCELLED",
    "COMPLETED",
    "DEADLINE",
    "FAILED",
    "NODE_FAIL",
    "OUT_OF_MEMORY",
    "PREEMPTED",
    "TIMEOUT",
];

impl IndexState {
    fn code_signal(&self) -> (i64, i64) {
        let (code, signal) = self.exit.split_once(':').unwrap_or((&self.exit, "0"));
        (code.parse().unwrap_or(0), signal.parse().unwrap_or(0))
    }

    /// Whether the index has ended (its state will not change).
    pub fn is_final(&self) -> bool {
        FINAL_STATES.contains(&self.state.split_whitespace().next().unwrap_or(""))
    }

    /// This state with the exit code that the job script's status line in the log (`granchain
    /// (pid P) killed by signal S` or `exited with code C`) shows, where sacct's code could be
    /// either of two (see [`IndexState::from_sacct`]) and the log's agrees with one of them.
    pub fn resolved_by_log(&self, log_line: Option<&str>) -> IndexState {
        let (code, signal) = self.code_signal();
        if !self.from_sacct || signal != 0 || code == 0 {
            return self.clone();
        }
        let number_after = |key: &str| -> Option<i64> {
            let rest = log_line?.split(key).nth(1)?;
            rest.split(|c: char| !c.is_ascii_digit())
                .next()?
                .parse()
                .ok()
        };
        let script_code = number_after("killed by signal ")
            .map(|s| 128 + s)
            .or_else(|| number_after("exited with code "));
        match script_code {
            Some(c) if c == code || c == code + 128 => IndexState {
                state: self.state.clone(),
                exit: format!("{c}:0"),
                from_sacct: false,
            },
            _ => self.clone(),
        }
    }

    /// The state in words: `FAILED, exit code 137 (granchain killed by signal 9)`.
    pub fn describe(&self) -> String {
        let (code, signal) = self.code_signal();
        let how = if signal != 0 {
            format!("ended by signal {signal}")
        } else if self.from_sacct && code > 0 {
            format!(
                "exit code {code} or {} (sacct shows codes above 128 less 128; {} would be granchain killed by signal {code})",
                code + 128,
                code + 128
            )
        } else if code > 128 {
            // The script runs granchain as a child and exits with its status: 128 + signal.
            format!(
                "exit code {code} (granchain killed by signal {})",
                code - 128
            )
        } else {
            format!("exit code {code}")
        };
        let hint = match self.state.split_whitespace().next().unwrap_or("") {
            "CANCELLED" => " (scancel, or the job was preempted)",
            "TIMEOUT" => " (it reached its --time limit)",
            "OUT_OF_MEMORY" => " (it exceeded its memory limit)",
            "NODE_FAIL" => " (its node failed)",
            "COMPLETED" => " (yet results are missing: read the log)",
            _ => "",
        };
        format!("{}, {how}{hint}", self.state)
    }
}

/// One `sbatch` of the sweep, recorded in `slurm/submissions.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Submission {
    /// Submission number, from 1.
    pub number: usize,
    /// SLURM job id, once submitted (`None` for a script only).
    pub job_id: Option<String>,
    /// Path of the job script.
    pub script: PathBuf,
    /// Tasks run by each array index.
    pub chunks: Vec<Vec<usize>>,
    /// Final state of each array index, recorded when `--wait` saw the job end (the controller
    /// forgets an ended job after `MinJobAge`, and without accounting `sacct` knows nothing).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub final_states: BTreeMap<usize, IndexState>,
}

fn submissions_path(dir: &Path) -> PathBuf {
    dir.join("slurm").join("submissions.json")
}

/// The submissions recorded in `dir` (none when the file is missing or unreadable).
pub fn read_submissions(dir: &Path) -> Vec<Submission> {
    std::fs::read_to_string(submissions_path(dir))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default()
}

fn write_submissions(dir: &Path, subs: &[Submission]) -> Result<(), SubmitError> {
    let p = submissions_path(dir);
    crate::output::write_atomic(
        &p,
        (serde_json::to_string_pretty(subs).unwrap() + "\n").as_bytes(),
    )
    .map_err(|e| SubmitError::Write(format!("{}: {e}", p.display())))
}

/// Log file of array index `idx` of job `job`.
pub fn log_path(dir: &Path, job: &str, idx: usize) -> PathBuf {
    dir.join("slurm")
        .join("logs")
        .join(format!("slurm-{job}_{idx}.out"))
}

fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The job-array script.
pub fn script(
    plan: &Plan,
    dir: &Path,
    number: usize,
    chunks: &[Vec<usize>],
    o: &Options,
) -> String {
    let dir = absolute(dir);
    let exe = std::env::current_exe()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| "granchain".into());
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("sweep");
    let n = chunks.len();
    let mut s = String::new();
    s += "#!/bin/bash\n";
    s += &format!(
        "# granchain sweep, submission {number}: {} task(s) of {} in {n} array index(es).\n",
        chunks.iter().map(Vec::len).sum::<usize>(),
        plan.tasks.len()
    );
    s += "# Written by `granchain sweep submit --slurm`; edit freely and submit by hand with\n";
    s += &format!(
        "#   sbatch {}\n",
        dir.join("slurm").join(format!("job-{number}.sh")).display()
    );
    s += "# Array index i runs the tasks in CHUNKS[i] through `granchain sweep run --task`.\n";
    s += "# Each task writes tasks/NNNNN.json atomically and tasks already done are skipped, so\n";
    s += "# resubmitting (all of it, or some indices with --array=...) never runs a task twice.\n";
    s += "# Afterwards: granchain sweep collect DIR  (DIR below).\n";
    s += &format!("#SBATCH --job-name=granchain-{name}\n");
    let throttle = o.array_max.map(|m| format!("%{m}")).unwrap_or_default();
    s += &format!("#SBATCH --array=0-{}{throttle}\n", n - 1);
    s += &format!(
        "#SBATCH --output={}\n",
        dir.join("slurm")
            .join("logs")
            .join("slurm-%A_%a.out")
            .display()
    );
    s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
    if let Some(t) = &o.time {
        s += &format!("#SBATCH --time={t}\n");
    }
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    s += "set -euo pipefail\n";
    s += "# The granchain binary (must be reachable from the compute nodes) and the sweep directory\n";
    s += "# (on a shared file system).\n";
    s += &format!("GRANCHAIN=${{GRANCHAIN:-{}}}\n", quote(&exe));
    s += &format!("DIR={}\n", quote(&dir.display().to_string()));
    s += "CHUNKS=(\n";
    for c in chunks {
        s += &format!("    \"{}\"\n", list(c));
    }
    s += ")\n";
    s += "echo \"granchain sweep: array index $SLURM_ARRAY_TASK_ID on $(hostname): tasks ${CHUNKS[$SLURM_ARRAY_TASK_ID]}\"\n";
    // A submission forced past the run-length or stability refusals runs forced too, even when
    // the directory's spec.toml was written before without `force`.
    let force = if plan.spec.file.sweep.force {
        " --force"
    } else {
        ""
    };
    s += "# granchain runs as a child, not exec'd, so that when it dies (kill -9, the OOM killer) this\n";
    s += "# script says so in the log and removes the task claims it left, which a worker on another\n";
    s += "# node could not tell from a live one before the claim heartbeat timeout.\n";
    s += &format!("\"$GRANCHAIN\" sweep run \"$DIR/spec.toml\" --out \"$DIR\" --jobs 1{force} --task \"${{CHUNKS[$SLURM_ARRAY_TASK_ID]}}\" &\n");
    s += r#"pid=$!
rc=0
wait "$pid" || rc=$?
if [ "$rc" -ne 0 ]; then
    host=$(cat /proc/sys/kernel/hostname)
    left=
    for c in "$DIR"/tasks/*.claim; do
        [ -e "$c" ] || continue
        read -r h p _ < "$c" || continue
        if [ "$h" = "$host" ] && [ "$p" = "$pid" ]; then
            rm -f "$c"
            t=${c##*/}
            left="$left $((10#${t%.claim}))"
        fi
    done
    if [ "$rc" -gt 128 ]; then why="killed by signal $((rc - 128))"; else why="exited with code $rc"; fi
    echo "granchain sweep: array index $SLURM_ARRAY_TASK_ID: granchain (pid $pid) $why; task(s) left unfinished:${left:- none}" >&2
fi
exit "$rc"
"#;
    s
}

fn run_cmd(cmd: &str, args: &[&str]) -> Result<String, String> {
    let out = Command::new(cmd)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run `{cmd}`: {e} (is SLURM installed and on PATH?)"))?;
    if !out.status.success() {
        return Err(format!(
            "`{cmd} {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Is any part of `job` still queued or running?
fn active(job: &str) -> Result<bool, String> {
    let out = Command::new("squeue")
        .args(["-h", "-j", job, "-o", "%i %T"])
        .output()
        .map_err(|e| format!("cannot run `squeue`: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        // A job that left the controller's memory is no longer active.
        if err.contains("Invalid job id") {
            return Ok(false);
        }
        return Err(format!("`squeue -j {job}` failed: {}", err.trim()));
    }
    Ok(!String::from_utf8_lossy(&out.stdout).trim().is_empty())
}

/// Test hook: with this variable set, the final states of array indices are read as they are
/// once the controller has forgotten the job (after `MinJobAge`): `scontrol` is not asked, so
/// the states come from `sacct`, else from those recorded in `slurm/submissions.json`.
pub const SKIP_SCONTROL_ENV: &str = "GRANCHAIN_TEST_SLURM_SKIP_SCONTROL";

/// The indices in a SLURM index list: `3`, `4-6,9`, with a throttle `%2` at the end.
fn index_list(list: &str) -> Vec<usize> {
    let list = list.split('%').next().unwrap_or("");
    let mut v = Vec::new();
    for part in list.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                if let (Ok(a), Ok(b)) = (a.parse::<usize>(), b.parse::<usize>()) {
                    v.extend(a..=b);
                }
            }
            None => v.extend(part.parse::<usize>()),
        }
    }
    v
}

/// The indices' states in `scontrol -o show job JOB` output: one line per array index.
pub fn parse_scontrol(text: &str) -> BTreeMap<usize, IndexState> {
    let mut m = BTreeMap::new();
    for line in text.lines() {
        let field = |k: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(k))
                .map(str::to_string)
        };
        // Indices not started are one record (`ArrayTaskId=2-3`): while pending they have no
        // state of their own yet, and once that record has ended (the array cancelled before
        // they started) its state is theirs.
        if let (Some(ids), Some(state)) = (field("ArrayTaskId="), field("JobState=")) {
            let exit = field("ExitCode=").unwrap_or_default();
            let st = IndexState {
                state,
                exit,
                from_sacct: false,
            };
            let ids = index_list(&ids);
            if ids.len() == 1 || st.is_final() {
                for i in ids {
                    m.insert(i, st.clone());
                }
            }
        }
    }
    m
}

/// The array indices of job `job` in a sacct `JobID` without its step: `41_3` is index 3 of
/// job 41, and the record of indices not started, `41_[4-6,9%2]`, stands for 4, 5, 6 and 9
/// (`%2` is the throttle). `None` for another job's line.
fn sacct_indices(id: &str, job: &str) -> Option<Vec<usize>> {
    let (j, idx) = id.split_once('_')?;
    if j != job {
        return None;
    }
    let idx = idx
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .unwrap_or(idx);
    Some(index_list(idx))
}

/// The states of the `indices` array indices of job `job` in the output of
/// `sacct -j JOB -n -P -o JobID,State,ExitCode` (`--parsable2`: `|`-separated, no header,
/// steps included). Each index has its allocation line (`41_3`), which gives the state
/// (`CANCELLED by 0` taken as `CANCELLED`), and, once it ran, its batch step (`41_3.batch`),
/// whose exit code is the script's: the allocation line of a cancelled index says `0:0`, its
/// batch step `0:15`, as scontrol's `ExitCode` does. Other steps (`.extern`, `.0` of an srun)
/// are not the script's and are left out. An array cancelled before slurmctld split it has one
/// line `41`, the state of every index without a line of its own; only a `CANCELLED` line is
/// read so. Array index tasks run under job ids of their own, and the last one to start takes
/// the array's id: for a moment after the array ends, slurmdbd may list that task as the bare
/// `41` with its own state (seen: `41|COMPLETED|0:0` while the others had no line yet), which
/// says nothing of the other indices, so those stay unknown and are asked for again.
pub fn parse_sacct(text: &str, job: &str, indices: usize) -> BTreeMap<usize, IndexState> {
    let mut m: BTreeMap<usize, IndexState> = BTreeMap::new();
    let mut batch: BTreeMap<usize, String> = BTreeMap::new();
    let mut whole: Option<IndexState> = None;
    for line in text.lines() {
        let f: Vec<&str> = line.trim().split('|').collect();
        if f.len() != 3 {
            continue;
        }
        let (id, step) = match f[0].split_once('.') {
            Some((id, step)) => (id, Some(step)),
            None => (f[0], None),
        };
        let st = IndexState {
            state: f[1].split_whitespace().next().unwrap_or("").to_string(),
            exit: f[2].to_string(),
            from_sacct: true,
        };
        match (sacct_indices(id, job), step) {
            (None, None) if id == job && st.state == "CANCELLED" => whole = Some(st),
            (Some(ids), None) => {
                for i in ids {
                    m.insert(i, st.clone());
                }
            }
            (Some(ids), Some("batch")) => {
                for i in ids {
                    batch.insert(i, st.exit.clone());
                }
            }
            _ => {}
        }
    }
    for (i, exit) in batch {
        if let Some(st) = m.get_mut(&i) {
            st.exit = exit;
        }
    }
    if let Some(st) = whole {
        for i in 0..indices {
            m.entry(i).or_insert_with(|| st.clone());
        }
    }
    m
}

/// Final state of each of the `indices` array indices of `job`: `scontrol show job` while the
/// controller knows the job, else `sacct` where accounting is on (empty where neither answers).
fn states(job: &str, indices: usize) -> BTreeMap<usize, IndexState> {
    if std::env::var_os(SKIP_SCONTROL_ENV).is_none() {
        if let Ok(t) = run_cmd("scontrol", &["-o", "show", "job", job]) {
            let m = parse_scontrol(&t);
            if !m.is_empty() {
                return m;
            }
        }
    }
    // slurmctld sends an index's end to slurmdbd a moment after it ends: until then sacct may
    // still say RUNNING, or list only the task that carries the array's own id, as a bare
    // job (parse_sacct). Asked again for up to 60 s while it has some record of the job but
    // not yet the end of every index; an empty answer (accounting off, or no record) is not
    // waited for.
    let t0 = Instant::now();
    loop {
        let Ok(t) = run_cmd(
            "sacct",
            &["-j", job, "-n", "-P", "-o", "JobID,State,ExitCode"],
        ) else {
            return BTreeMap::new();
        };
        let m = parse_sacct(&t, job, indices);
        let settled = m.len() >= indices && m.values().all(IndexState::is_final);
        if settled || t.trim().is_empty() || t0.elapsed() > Duration::from_secs(60) {
            return m;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Follow `job` until nothing of it is queued or running.
fn follow(job: &str, timeout: Option<f64>, log: &dyn Fn(&str)) -> Result<(), String> {
    let t0 = Instant::now();
    let mut last = String::new();
    loop {
        if !active(job)? {
            return Ok(());
        }
        if let Ok(t) = run_cmd("squeue", &["-h", "-j", job, "-o", "%T"]) {
            let mut counts: BTreeMap<String, usize> = BTreeMap::new();
            for l in t.lines() {
                *counts.entry(l.trim().to_string()).or_default() += 1;
            }
            let now = counts
                .iter()
                .map(|(k, v)| format!("{v} {k}"))
                .collect::<Vec<_>>()
                .join(", ");
            if now != last {
                log(&format!("job {job}: {now}\n"));
                last = now;
            }
        }
        if crate::run::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
            // Ctrl-C (or the Python layer's KeyboardInterrupt) ends the wait, not the job: on a
            // cluster the array is usually meant to go on without the login shell.
            return Err(format!(
                "interrupted while waiting for job {job}; it keeps running: follow it with `squeue -j {job}` or cancel it with `scancel {job}`"
            ));
        }
        if timeout.is_some_and(|s| t0.elapsed().as_secs_f64() > s) {
            return Err(format!(
                "job {job} still active after {:.0} s (--wait-timeout); it keeps running: follow it with `squeue -j {job}`",
                t0.elapsed().as_secs_f64()
            ));
        }
        std::thread::sleep(Duration::from_millis(250));
    }
}

/// The last line of a log that says why its index ended: the script's own status line
/// (granchain killed or exiting non-zero), slurmstepd's `*** JOB ... CANCELLED ... ***`, an
/// error or a panic. Only the end of a long log is read.
fn log_reason(log: &Path) -> Option<String> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = std::fs::File::open(log).ok()?;
    let len = f.metadata().ok()?.len();
    f.seek(SeekFrom::Start(len.saturating_sub(64 * 1024)))
        .ok()?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).ok()?;
    let text = String::from_utf8_lossy(&bytes);
    // Most telling first: the script's own line, then slurmstepd's (a cancel or time limit
    // also makes granchain print its "interrupted" error, which says less).
    let tests: [&dyn Fn(&str) -> bool; 3] = [
        &|l| l.starts_with("granchain sweep: array index") && l.contains("granchain (pid"),
        &|l| l.contains("***"),
        &|l| l.contains("error") || l.contains("panicked"),
    ];
    let line = tests
        .iter()
        .find_map(|t| text.lines().rev().map(str::trim).find(|l| t(l)))?;
    let mut line = line.to_string();
    if line.len() > 300 {
        let mut cut = 300;
        while !line.is_char_boundary(cut) {
            cut -= 1;
        }
        line.truncate(cut);
        line += "...";
    }
    Some(line)
}

/// A claim left by a worker that started task `task` and did not finish it.
fn claim_left(dir: &Path, task: usize) -> Option<String> {
    let p = super::claim::claim_path(dir, task);
    let c = std::fs::read_to_string(&p).ok()?;
    let f: Vec<&str> = c.split_whitespace().collect();
    Some(match (f.first(), f.get(1)) {
        (Some(host), Some(pid)) => format!(
            "task {task} was started by pid {pid} on {host} and not finished (claim {} left)",
            p.display()
        ),
        _ => format!("task {task}: unreadable claim {} left", p.display()),
    })
}

/// The array indices that held the tasks in `missing` (each task's latest submission), one
/// line each: its state, the tasks it held, those without a result, why, and its log (last on
/// the line). Returns the text and the number of indices.
fn report(dir: &Path, missing: &[usize], subs: &[Submission]) -> (String, usize) {
    let mut groups: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    let mut never = Vec::new();
    for &t in missing {
        let hit = subs.iter().enumerate().rev().find_map(|(k, sub)| {
            sub.job_id.as_ref()?;
            Some((k, sub.chunks.iter().position(|c| c.contains(&t))?))
        });
        match hit {
            Some(key) => groups.entry(key).or_default().push(t),
            None => never.push(t),
        }
    }
    let mut live: BTreeMap<usize, BTreeMap<usize, IndexState>> = BTreeMap::new();
    let mut s = String::new();
    for ((k, idx), lost) in &groups {
        let sub = &subs[*k];
        let job = sub.job_id.as_deref().unwrap_or("?");
        let now = live
            .entry(*k)
            .or_insert_with(|| states(job, sub.chunks.len()));
        let log = log_path(dir, job, *idx);
        let reason = log_reason(&log);
        let source = |st: &IndexState| if st.from_sacct { " (from sacct)" } else { "" };
        let state = match (now.get(idx), sub.final_states.get(idx)) {
            (Some(st), _) => format!(
                "{}{}",
                st.resolved_by_log(reason.as_deref()).describe(),
                source(st)
            ),
            (None, Some(st)) => format!(
                "{}{} (recorded when the job ended)",
                st.resolved_by_log(reason.as_deref()).describe(),
                source(st)
            ),
            (None, None) => format!(
                "state unknown (SLURM no longer knows job {job}, and accounting is off or has no record)"
            ),
        };
        let mut why: Vec<String> = lost.iter().filter_map(|&t| claim_left(dir, t)).collect();
        match reason {
            Some(l) => why.push(format!("the log says \"{l}\"")),
            None if !log.exists() => why.push("no log: the index never started".into()),
            None => {}
        }
        s += &format!(
            "  array index {idx} of job {job}: {state}; held tasks {}, without a result: {}{}; log {}\n",
            list(&sub.chunks[*idx]),
            list(lost),
            why.iter().map(|w| format!("; {w}")).collect::<String>(),
            log.display()
        );
    }
    if !never.is_empty() {
        s += &format!("  tasks {}: never submitted\n", list(&never));
    }
    (s, groups.len())
}

/// The array indices that held the tasks in `missing`, one line each (see `report`).
pub fn failure_report(dir: &Path, missing: &[usize], subs: &[Submission]) -> String {
    report(dir, missing, subs).0
}

/// `sweep submit --slurm`: returns the text to print. With `wait`, the text so far and the
/// job's progress go to `log` while the job runs.
pub fn submit(
    plan: &Plan,
    dir: &Path,
    o: &Options,
    log: &dyn Fn(&str),
) -> Result<String, SubmitError> {
    dir::prepare(plan, dir).map_err(SubmitError::Directory)?;
    let m = dir::read_manifest(dir).map_err(SubmitError::Directory)?;
    let mut subs = read_submissions(dir);
    let mut out = String::new();
    let pending = collect::missing(dir, &m);
    if pending.is_empty() {
        let (_, paths) = collect::collect(dir).map_err(SubmitError::Collect)?;
        return Ok(format!(
            "all {} task(s) are done; collected {}\n",
            m.tasks.len(),
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if let Some(last) = subs.last() {
        if let Some(j) = &last.job_id {
            if active(j).map_err(SubmitError::Slurm)? {
                return Err(SubmitError::Busy {
                    dir: dir.to_path_buf(),
                    job: j.clone(),
                    number: last.number,
                });
            }
        }
        if !o.retry_failed {
            return Err(SubmitError::SubmittedBefore {
                dir: dir.to_path_buf(),
                job: last.job_id.as_deref().unwrap_or("?").to_string(),
                report: failure_report(dir, &pending, &subs),
                pending,
            });
        }
        out += &format!(
            "resubmitting only the {} task(s) without a result ({}); they were in\n{}",
            pending.len(),
            list(&pending),
            failure_report(dir, &pending, &subs)
        );
    }
    let k = o.tasks_per_job.max(1);
    let chunks: Vec<Vec<usize>> = pending.chunks(k).map(|c| c.to_vec()).collect();
    let number = subs.len() + 1;
    let script_path = dir.join("slurm").join(format!("job-{number}.sh"));
    std::fs::create_dir_all(dir.join("slurm").join("logs"))
        .map_err(|e| SubmitError::Write(format!("{}: {e}", dir.display())))?;
    let text = script(plan, dir, number, &chunks, o);
    crate::output::write_atomic(&script_path, text.as_bytes())
        .map_err(|e| SubmitError::Write(format!("{}: {e}", script_path.display())))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&script_path, std::fs::Permissions::from_mode(0o755));
    }
    out += &format!("wrote {}\n", script_path.display());
    if o.script_only {
        out += &format!(
            "not submitted (--script-only): sbatch {}\n",
            script_path.display()
        );
        return Ok(out);
    }
    let sp = script_path.display().to_string();
    let id = run_cmd("sbatch", &["--parsable", &sp]).map_err(SubmitError::Slurm)?;
    let job = id.trim().split(';').next().unwrap_or("").to_string();
    subs.push(Submission {
        number,
        job_id: Some(job.clone()),
        script: script_path.clone(),
        chunks: chunks.clone(),
        final_states: BTreeMap::new(),
    });
    write_submissions(dir, &subs)?;
    out += &format!(
        "submitted job {job}: {} task(s) in {} array index(es) of up to {k}\n",
        pending.len(),
        chunks.len()
    );
    if !o.wait {
        out += &format!(
            "follow it with `squeue -j {job}`, then `granchain sweep collect {}`\n",
            dir.display()
        );
        return Ok(out);
    }
    log(&out);
    out.clear();
    follow(&job, o.wait_timeout, log).map_err(SubmitError::Slurm)?;
    // Kept for later reports (and `--retry-failed`), after the controller has forgotten the job.
    if let Some(last) = subs.last_mut() {
        last.final_states = states(&job, chunks.len());
    }
    write_submissions(dir, &subs)?;
    let still = collect::missing(dir, &m);
    if !still.is_empty() {
        let (report, indices) = report(dir, &still, &subs);
        return Err(SubmitError::TasksFailed {
            dir: dir.to_path_buf(),
            job,
            failed: still,
            indices,
            report,
        });
    }
    let (_, paths) = collect::collect(dir).map_err(SubmitError::Collect)?;
    out += &format!(
        "job {job} done: all {} task(s) have results; collected {}\n",
        m.tasks.len(),
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(out)
}
