//! `granchain sweep submit --slurm` on a real SLURM cluster (not a mock): a 16-task sweep as a
//! job array, followed to the end, collected, and compared byte for byte with `sweep run`; then
//! a lost result is listed with its log and resubmitted alone with `--retry-failed`. And a job
//! array hit by the faults of a real cluster: one running array index cancelled (`scancel
//! JOB_IDX`) and one task's process killed with SIGKILL; `--wait` must name both indices with
//! their SLURM state and log, `--retry-failed` must run exactly the tasks they lost (counted,
//! each once), and the collected table must equal the local run's byte for byte.
//!
//! Needs a running cluster whose `SLURM_CONF` is exported: `.ci/run` starts one with
//! `.ci/slurm-up.sh` (Debian's slurm-wlm + munge, one node on 127.0.0.1) and stops it at exit
//! with `.ci/slurm-down.sh`, even when a test fails. With `CI` or `GRANCHAIN_REQUIRE_SLURM`
//! set, a missing cluster is a failure; otherwise the test is skipped with a message.

mod common;

use common::slurm::{have_cluster, have_cluster_with_accounting};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

/// The tests share the cluster's two CPUs; one at a time keeps each one's timing its own.
static CLUSTER: Mutex<()> = Mutex::new(());

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

/// `granchain sweep run SPEC --out DIR --jobs 2`: the local run a SLURM run is compared with.
fn local_sweep(spec: &str, out: &Path) -> Output {
    granchain()
        .args([
            "sweep",
            "run",
            spec,
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "2",
        ])
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn spec(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("spec.toml");
    // 16 tasks: 8 mass ratios x 2 striker speeds on a 120-bead chain (about 50 ms each).
    std::fs::write(
        &p,
        "[base]\ninline = { chain = { beads = 120 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 100 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nstart = 0.3\nstop = 0.65\nstep = 0.05\n\
         [[axis]]\nkey = \"initial.striker_velocity\"\nvalues = [0.5, 1.0]\n\
         [observables]\npeak_times = [100]\nmax_velocities = [21, 99]\nattenuation = [[21, 99]]\n",
    )
    .unwrap();
    p
}

#[test]
fn slurm_job_array_matches_local_sweep() {
    if !have_cluster("slurm_job_array_matches_local_sweep") {
        return;
    }
    let _one = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let s = spec.to_str().unwrap();
    let local = tmp.path().join("local");
    let t0 = Instant::now();
    let o = local_sweep(s, &local);
    let t_local = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", text(&o));

    let remote = tmp.path().join("slurm");
    let r = remote.to_str().unwrap();
    let submit = |extra: &[&str]| {
        let mut c = granchain();
        c.args([
            "sweep",
            "submit",
            s,
            "--slurm",
            "--out",
            r,
            "--tasks-per-job",
            "4",
        ]);
        c.args(["--wait", "--wait-timeout", "240"]);
        c.args(extra);
        c.output().unwrap()
    };
    let t0 = Instant::now();
    let o = submit(&[]);
    let t_slurm = t0.elapsed().as_secs_f64();
    println!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
    println!("16 tasks: local sweep run --jobs 2 {t_local:.2} s wall, SLURM submit --wait {t_slurm:.2} s wall");
    let same = |what: &str| {
        for f in ["sweep.csv", "sweep.npy"] {
            assert_eq!(
                std::fs::read(local.join(f)).unwrap(),
                std::fs::read(remote.join(f)).unwrap(),
                "{what}: {f} differs between sweep run and SLURM"
            );
        }
    };
    same("first submission");
    // Every result was written by a SLURM array task, not by the submitting process.
    for i in 0..16 {
        let t = std::fs::read_to_string(remote.join("tasks").join(format!("{i:05}.json"))).unwrap();
        assert!(
            t.contains("slurm job"),
            "task {i} did not run under SLURM: {t}"
        );
    }
    let script = std::fs::read_to_string(remote.join("slurm/job-1.sh")).unwrap();
    assert!(
        script.contains("#SBATCH --array=0-3"),
        "16 tasks / 4 per index: {script}"
    );

    // Lose two results: a plain resubmission is refused and lists them with their logs;
    // --retry-failed runs only those two.
    for i in [5, 14] {
        std::fs::remove_file(remote.join("tasks").join(format!("{i:05}.json"))).unwrap();
    }
    let o = granchain()
        .args(["sweep", "submit", s, "--slurm", "--out", r])
        .output()
        .unwrap();
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    for (task, idx) in [(5, 1), (14, 3)] {
        let line = index_line(&msg, idx);
        assert!(
            line.contains(&format!("without a result: {task};")),
            "{line}"
        );
        assert!(line.contains("COMPLETED"), "{line}");
        let log = line.rsplit("; log ").next().unwrap();
        assert!(Path::new(log).exists(), "log {log} missing: {line}");
    }
    let o = submit(&["--retry-failed"]);
    println!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
    let script = std::fs::read_to_string(remote.join("slurm/job-2.sh")).unwrap();
    assert!(
        script.contains("#SBATCH --array=0-0") && script.contains("\"5,14\""),
        "{script}"
    );
    same("after --retry-failed");
}

/// Cancels our job (only it: the cluster may be shared) when the test fails midway.
struct CancelOnPanic(String);

impl Drop for CancelOnPanic {
    fn drop(&mut self) {
        if std::thread::panicking() {
            let _ = Command::new("scancel").arg(&self.0).status();
        }
    }
}

/// The report line of array index `idx` in a `submit` message.
fn index_line(msg: &str, idx: usize) -> &str {
    msg.lines()
        .find(|l| {
            l.trim_start()
                .starts_with(&format!("array index {idx} of job"))
        })
        .unwrap_or_else(|| panic!("array index {idx} not listed: {msg}"))
}

/// Poll `f` every 20 ms until it answers, for at most `secs` seconds.
fn wait_for<T>(what: &str, secs: u64, mut f: impl FnMut() -> Option<T>) -> T {
    let t0 = Instant::now();
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(secs),
            "timed out after {secs} s waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The pid in task `task`'s claim file (`host pid start`), if its process is alive.
fn claim_pid(dir: &Path, task: usize) -> Option<u32> {
    let c = std::fs::read_to_string(dir.join("tasks").join(format!("{task:05}.claim"))).ok()?;
    let pid: u32 = c.split_whitespace().nth(1)?.parse().ok()?;
    Path::new(&format!("/proc/{pid}")).exists().then_some(pid)
}

fn result_path(dir: &Path, task: usize) -> PathBuf {
    dir.join("tasks").join(format!("{task:05}.json"))
}

/// How often each task's result was written, from the `GRANCHAIN_TEST_DONE_LOG` lines
/// (`TASK PID`, one per completed run, whatever process or array index ran it).
fn completions(log: &Path, tasks: usize) -> Vec<usize> {
    let mut n = vec![0; tasks];
    for l in std::fs::read_to_string(log).unwrap_or_default().lines() {
        let t: usize = l.split_whitespace().next().unwrap().parse().unwrap();
        n[t] += 1;
    }
    n
}

#[test]
fn killed_array_tasks_are_reported_and_only_they_rerun() {
    if !have_cluster("killed_array_tasks_are_reported_and_only_they_rerun") {
        return;
    }
    cancel_and_kill_then_retry(false);
}

/// The same faults, with the index states read as they are once the controller has forgotten
/// the job (after `MinJobAge`, 300 s by default): `scontrol` is not asked (the test hook
/// `GRANCHAIN_TEST_SLURM_SKIP_SCONTROL`), so `--wait`'s report and the states it records come
/// from `sacct` (accounting through slurmdbd, as `.ci/slurm-up.sh` sets it up). sacct's own
/// forms must not show: the cancelled index's allocation line says `CANCELLED by 0` and `0:0`
/// (its batch step has the signal, 15), and the killed index's exit code 137 reads `9:0`.
#[test]
fn sacct_gives_the_states_once_the_controller_forgets_the_job() {
    if !have_cluster_with_accounting("sacct_gives_the_states_once_the_controller_forgets_the_job") {
        return;
    }
    cancel_and_kill_then_retry(true);
}

/// A job array of 8 tasks, 2 per index: index 0 cancelled while it runs a task, the process of
/// a task of index 1 killed; checks the report of `--wait`, then that `--retry-failed` runs
/// exactly the lost tasks. With `skip_scontrol`, the states come from `sacct`.
fn cancel_and_kill_then_retry(skip_scontrol: bool) {
    let _one = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    // 8 tasks of about 0.7 s of CPU each (600 beads), 2 per array index: long enough to be
    // caught running, short enough for a test.
    std::fs::write(
        &spec,
        "[base]\ninline = { chain = { beads = 600 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 580 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nvalues = [0.3, 0.4, 0.5, 0.6]\n\
         [[axis]]\nkey = \"initial.striker_velocity\"\nvalues = [0.5, 1.0]\n\
         [observables]\npeak_times = [580]\nmax_velocities = [21, 579]\nattenuation = [[21, 579]]\n",
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let chunks: [Vec<usize>; 4] = [vec![0, 1], vec![2, 3], vec![4, 5], vec![6, 7]];
    let local = tmp.path().join("local");
    let o = local_sweep(s, &local);
    assert!(o.status.success(), "{}", text(&o));

    let remote = tmp.path().join("slurm");
    let r = remote.to_str().unwrap();
    // Inherited by the array tasks (sbatch exports the environment): each completed run adds a
    // line, so the test counts how often every task ran.
    let done_log = tmp.path().join("done.log");
    let submit_cmd = |extra: &[&str], out: &Path| {
        let mut c = granchain();
        c.args([
            "sweep",
            "submit",
            s,
            "--slurm",
            "--out",
            r,
            "--tasks-per-job",
            "2",
        ]);
        c.args(["--wait", "--wait-timeout", "120"]);
        c.args(extra);
        c.env("GRANCHAIN_TEST_DONE_LOG", &done_log);
        if skip_scontrol {
            c.env(granchain::sweep::slurm::SKIP_SCONTROL_ENV, "1");
        } else {
            c.env_remove(granchain::sweep::slurm::SKIP_SCONTROL_ENV);
        }
        c.stdout(Stdio::from(
            std::fs::File::create(out.with_extension("out")).unwrap(),
        ));
        c.stderr(Stdio::from(
            std::fs::File::create(out.with_extension("err")).unwrap(),
        ));
        c
    };
    let first = tmp.path().join("first");
    let mut child = submit_cmd(&[], &first).spawn().unwrap();
    let err_log = first.with_extension("err");
    let job: String = wait_for("sbatch's job id", 60, || {
        let t = std::fs::read_to_string(&err_log).ok()?;
        let rest = t.split("submitted job ").nth(1)?;
        Some(rest.split(':').next()?.to_string())
    });
    let _cancel = CancelOnPanic(job.clone());

    // Array index 0: cancelled while it runs one of its tasks.
    let (cancelled_at, _) = wait_for("array index 0 to start a task", 120, || {
        chunks[0]
            .iter()
            .find_map(|&t| claim_pid(&remote, t).map(|p| (t, p)))
    });
    let o = Command::new("scancel")
        .arg(format!("{job}_0"))
        .output()
        .unwrap();
    assert!(o.status.success(), "scancel {job}_0: {}", text(&o));
    // Array index 1: the process running its task, found through the claim, killed (SIGKILL).
    let (killed_at, pid) = wait_for("array index 1 to start a task", 120, || {
        chunks[1]
            .iter()
            .find_map(|&t| claim_pid(&remote, t).map(|p| (t, p)))
    });
    let o = Command::new("kill")
        .args(["-9", &pid.to_string()])
        .output()
        .unwrap();
    assert!(o.status.success(), "kill -9 {pid}: {}", text(&o));

    let status = wait_for("submit --wait to return", 180, || child.try_wait().unwrap());
    let msg = format!(
        "{}{}",
        std::fs::read_to_string(first.with_extension("out")).unwrap(),
        std::fs::read_to_string(&err_log).unwrap()
    );
    println!("{msg}");
    assert_eq!(status.code(), Some(1), "{msg}");

    // Lost: the running task of each hit index and the ones after it in its chunk.
    let lost: Vec<usize> = chunks[0]
        .iter()
        .filter(|&&t| t >= cancelled_at)
        .chain(chunks[1].iter().filter(|&&t| t >= killed_at))
        .copied()
        .collect();
    for t in 0..8 {
        assert_eq!(
            result_path(&remote, t).exists(),
            !lost.contains(&t),
            "task {t}: lost tasks should be {lost:?} (cancelled at {cancelled_at}, killed at {killed_at}): {msg}"
        );
    }
    let list = granchain::sweep::collect::list;
    // The same words whichever of scontrol and sacct gave the state: scancel's SIGTERM ended
    // the cancelled index's script, and the killed granchain's status 137 is what its script
    // exited with.
    let source = if skip_scontrol { " (from sacct)" } else { "" };
    for (idx, state, why) in [
        (
            0,
            format!("CANCELLED, ended by signal 15 (scancel, or the job was preempted){source};"),
            String::new(),
        ),
        (
            1,
            format!("FAILED, exit code 137 (granchain killed by signal 9){source};"),
            format!("granchain (pid {pid}) killed by signal 9"),
        ),
    ] {
        let line = index_line(&msg, idx);
        assert!(
            line.contains(&format!("array index {idx} of job {job}: {state}")),
            "index {idx} should be {state}: {line}"
        );
        assert!(line.contains(&why), "index {idx}: no `{why}`: {line}");
        let held = list(&chunks[idx]);
        assert!(line.contains(&format!("held tasks {held},")), "{line}");
        let mine: Vec<usize> = lost
            .iter()
            .copied()
            .filter(|t| chunks[idx].contains(t))
            .collect();
        assert!(
            line.contains(&format!("without a result: {};", list(&mine))),
            "{line}"
        );
        let log = line.rsplit("; log ").next().unwrap();
        assert_eq!(
            Path::new(log),
            remote
                .join("slurm/logs")
                .join(format!("slurm-{job}_{idx}.out")),
            "{line}"
        );
        assert!(Path::new(log).exists(), "{line}");
    }
    for idx in [2, 3] {
        assert!(
            !msg.contains(&format!("array index {idx} of job")),
            "index {idx} finished its tasks and is not a failure: {msg}"
        );
    }
    // The states --wait recorded for later reports: every index's, from the source it read.
    let subs = granchain::sweep::slurm::read_submissions(&remote);
    let recorded = &subs[0].final_states;
    assert_eq!(recorded.len(), 4, "{recorded:?}");
    for (idx, state) in [
        (0, "CANCELLED"),
        (1, "FAILED"),
        (2, "COMPLETED"),
        (3, "COMPLETED"),
    ] {
        assert_eq!(recorded[&idx].state, state, "{recorded:?}");
        assert_eq!(recorded[&idx].from_sacct, skip_scontrol, "{recorded:?}");
    }
    let runs = completions(&done_log, 8);
    for (t, &n) in runs.iter().enumerate() {
        assert_eq!(
            n,
            usize::from(!lost.contains(&t)),
            "task {t} runs: {runs:?}"
        );
    }
    let mtime = |t: usize| {
        std::fs::metadata(result_path(&remote, t))
            .unwrap()
            .modified()
            .unwrap()
    };
    let kept: Vec<(usize, SystemTime)> = (0..8)
        .filter(|t| !lost.contains(t))
        .map(|t| (t, mtime(t)))
        .collect();

    // The retry resubmits exactly the lost tasks and runs each of them once.
    let retry = tmp.path().join("retry");
    let mut child = submit_cmd(&["--retry-failed"], &retry).spawn().unwrap();
    let status = wait_for("submit --retry-failed --wait to return", 180, || {
        child.try_wait().unwrap()
    });
    let msg = format!(
        "{}{}",
        std::fs::read_to_string(retry.with_extension("out")).unwrap(),
        std::fs::read_to_string(retry.with_extension("err")).unwrap()
    );
    println!("{msg}");
    assert!(status.success(), "{msg}");
    assert!(
        msg.contains(&format!("resubmitting only the {} task(s)", lost.len())),
        "{msg}"
    );
    // The retry's report of where the lost tasks were reads the states again, from the same
    // source.
    for (idx, state) in [
        (0, "CANCELLED, ended by signal 15"),
        (1, "FAILED, exit code 137"),
    ] {
        let line = index_line(&msg, idx);
        assert!(line.contains(state), "{line}");
        assert_eq!(line.contains("(from sacct)"), skip_scontrol, "{line}");
    }
    let script = std::fs::read_to_string(remote.join("slurm/job-2.sh")).unwrap();
    let held: Vec<usize> = script
        .lines()
        .skip_while(|l| !l.starts_with("CHUNKS=("))
        .skip(1)
        .take_while(|l| !l.starts_with(')'))
        .flat_map(|l| {
            let l = l.trim().trim_matches('"').to_string();
            l.split(',')
                .flat_map(|p| match p.split_once('-') {
                    Some((a, b)) => (a.parse().unwrap()..=b.parse().unwrap()).collect::<Vec<_>>(),
                    None => vec![p.parse().unwrap()],
                })
                .collect::<Vec<usize>>()
        })
        .collect();
    assert_eq!(
        held, lost,
        "the retry's array holds exactly the lost tasks: {script}"
    );
    let runs = completions(&done_log, 8);
    assert_eq!(
        runs,
        vec![1; 8],
        "every task completed exactly once over both submissions"
    );
    for (t, m) in kept {
        assert_eq!(
            mtime(t),
            m,
            "task {t} was done and must not have been rewritten"
        );
    }
    let o = granchain().args(["sweep", "collect", r]).output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
    for f in ["sweep.csv", "sweep.npy"] {
        assert_eq!(
            std::fs::read(local.join(f)).unwrap(),
            std::fs::read(remote.join(f)).unwrap(),
            "{f} differs between the local sweep run and the retried SLURM array"
        );
    }
}

/// Needs no cluster: the report of a job SLURM no longer knows comes from the states `--wait`
/// recorded when it ended, the most telling line of each log (slurmstepd's time-limit line,
/// not granchain's "interrupted" after it), the claim a dead worker left, and, for an index
/// that never started, the missing log; a task in no submission is said to be never submitted.
#[test]
fn failure_report_from_recorded_states_logs_and_claims() {
    use granchain::sweep::slurm::{failure_report, log_path, IndexState, Submission};
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    std::fs::create_dir_all(dir.join("tasks")).unwrap();
    std::fs::create_dir_all(dir.join("slurm/logs")).unwrap();
    // No controller knows this job: scontrol and sacct answer nothing for it.
    let job = "999999999";
    let state = |state: &str, exit: &str| IndexState {
        state: state.into(),
        exit: exit.into(),
        from_sacct: false,
    };
    let sub = Submission {
        number: 1,
        job_id: Some(job.into()),
        script: dir.join("slurm/job-1.sh"),
        chunks: vec![vec![0, 1], vec![2, 3], vec![4, 5]],
        final_states: [(0, state("TIMEOUT", "0:15")), (1, state("FAILED", "137:0"))].into(),
    };
    std::fs::write(
        log_path(dir, job, 0),
        "granchain sweep: array index 0 on n1: tasks 0-1\n\
         slurmstepd: error: *** JOB 1000000000 ON n1 CANCELLED AT 2026-01-01T00:00:00 DUE TO TIME LIMIT ***\n\
         error: interrupted: 1 task(s) not finished\n",
    )
    .unwrap();
    std::fs::write(
        log_path(dir, job, 1),
        "granchain sweep: array index 1 on n2: tasks 2-3\n",
    )
    .unwrap();
    std::fs::write(dir.join("tasks/00003.claim"), "n2 4242 777\n").unwrap();
    let r = failure_report(dir, &[1, 3, 4, 5, 9], &[sub]);
    println!("{r}");
    let l0 = index_line(&r, 0);
    assert!(
        l0.contains("TIMEOUT, ended by signal 15 (it reached its --time limit) (recorded when the job ended)"),
        "{l0}"
    );
    assert!(l0.contains("held tasks 0-1, without a result: 1;"), "{l0}");
    assert!(l0.contains("DUE TO TIME LIMIT ***\""), "{l0}");
    assert!(!l0.contains("interrupted"), "{l0}");
    assert!(
        l0.ends_with(&format!("; log {}", log_path(dir, job, 0).display())),
        "{l0}"
    );
    let l1 = index_line(&r, 1);
    assert!(
        l1.contains("FAILED, exit code 137 (granchain killed by signal 9)"),
        "{l1}"
    );
    assert!(l1.contains("without a result: 3;"), "{l1}");
    assert!(
        l1.contains("task 3 was started by pid 4242 on n2 and not finished"),
        "{l1}"
    );
    let l2 = index_line(&r, 2);
    assert!(l2.contains("state unknown"), "{l2}");
    assert!(l2.contains("without a result: 4-5;"), "{l2}");
    assert!(l2.contains("no log: the index never started"), "{l2}");
    assert!(r.contains("tasks 9: never submitted"), "{r}");
}

/// `sacct -j JOB -n -P -o JobID,State,ExitCode` as Debian bookworm's SLURM 22.05.8 printed it on
/// the one-node cluster of `.ci/slurm-up.sh` (slurmdbd into MariaDB 10.11), for a 4-index array
/// whose scripts did: 0 `exit 0`; 1 `sleep 30`, cancelled with `scancel JOB_1`; 2 `exit 137`;
/// 3 `kill -9 $$`. `scontrol -o show job` said for the same indices: COMPLETED 0:0, CANCELLED
/// 0:15, FAILED 137:0, FAILED 0:9.
const SACCT_FAULTS: &str = "\
2_0|COMPLETED|0:0
2_0.batch|COMPLETED|0:0
2_1|CANCELLED by 0|0:0
2_1.batch|CANCELLED|0:15
2_2|FAILED|9:0
2_2.batch|FAILED|9:0
2_3|FAILED|0:9
2_3.batch|CANCELLED|0:9
";

/// The same sacct, for a 2-index array with `--time=1` whose index 0 slept past it (scontrol:
/// TIMEOUT 0:15), and for a 4-index array held (`sbatch --hold`) for a minute, then cancelled
/// whole with `scancel JOB` before any index started (scontrol: one record, `ArrayTaskId=0-3`,
/// CANCELLED 0:0).
const SACCT_TIMEOUT_AND_UNSTARTED: &str = "\
6_0|TIMEOUT|0:0
6_0.batch|CANCELLED|0:15
6_1|COMPLETED|0:0
6_1.batch|COMPLETED|0:0
7_[0-3]|CANCELLED by 0|0:0
";

/// The same held 4-index array cancelled a second after `sbatch`: sacct has one line for the
/// whole job, and `scontrol -o show job` one record, cut here after `ExitCode`.
const SACCT_CANCELLED_AT_ONCE: &str = "9|CANCELLED by 0|0:0\n";
const SCONTROL_CANCELLED_AT_ONCE: &str = "JobId=9 ArrayJobId=9 ArrayTaskId=0-3 JobName=j.sh UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=0 Nice=0 Account=root QOS=normal JobState=CANCELLED Reason=JobHeldUser Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:0\n";
/// The same record before the `scancel`: pending indices have no state of their own.
const SCONTROL_HELD: &str = "JobId=9 ArrayJobId=9 ArrayTaskId=0-3 JobName=j.sh UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=0 Nice=0 Account=root QOS=normal JobState=PENDING Reason=JobHeldUser Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:0\n";

/// The same sacct for the job array of `sacct_gives_the_states_once_the_controller_forgets_the_job`
/// (job 37; 8 tasks, 2 per index): index 0 cancelled with `scancel 37_0`, granchain of index 1
/// killed with `kill -9` (its script's log: `granchain (pid 28232) killed by signal 9`).
const SACCT_GRANCHAIN_ARRAY: &str = "\
37_0|CANCELLED by 0|0:0
37_0.batch|CANCELLED|0:15
37_1|FAILED|9:0
37_1.batch|FAILED|9:0
37_2|COMPLETED|0:0
37_2.batch|COMPLETED|0:0
37_3|COMPLETED|0:0
37_3.batch|COMPLETED|0:0
";

/// Needs no cluster: the parser of sacct's output gives, from the real output above, the
/// state and exit code scontrol gave for the same index (the allocation line's state, the
/// batch step's exit code), except where sacct loses information (an exit code above 128
/// shown less 128), which it marks so that the report says both and the log decides.
#[test]
fn sacct_output_parses_to_the_states_scontrol_gives() {
    use granchain::sweep::slurm::{parse_sacct, parse_scontrol, IndexState};
    use std::collections::BTreeMap;
    let m = parse_sacct(SACCT_FAULTS, "2", 4);
    let st = |state: &str, exit: &str| IndexState {
        state: state.into(),
        exit: exit.into(),
        from_sacct: true,
    };
    // Seen on this cluster for a few seconds after an array (job 153, 4 indices: 0 cancelled,
    // 1 killed) ended: only the task that carries the array's own id, listed as a bare job.
    // It says nothing of indices 0-2, so nothing is read from it (and `states` asks again),
    // where reading it as the whole array had reported every index COMPLETED.
    let transient = "153|COMPLETED|0:0\n153.batch|COMPLETED|0:0\n";
    assert!(parse_sacct(transient, "153", 4).is_empty());
    assert_eq!(
        m,
        [
            (0, st("COMPLETED", "0:0")),
            (1, st("CANCELLED", "0:15")),
            (2, st("FAILED", "9:0")),
            (3, st("FAILED", "0:9")),
        ]
        .into()
    );
    assert_eq!(
        m[&1].describe(),
        "CANCELLED, ended by signal 15 (scancel, or the job was preempted)"
    );
    assert_eq!(m[&3].describe(), "FAILED, ended by signal 9");
    // 9:0 is exit code 9 or 137: said as both until the log says which.
    assert_eq!(
        m[&2].describe(),
        "FAILED, exit code 9 or 137 (sacct shows codes above 128 less 128; 137 would be granchain killed by signal 9)"
    );
    let killed = "granchain sweep: array index 2: granchain (pid 5120) killed by signal 9; task(s) left unfinished: 5";
    assert_eq!(
        m[&2].resolved_by_log(Some(killed)).describe(),
        "FAILED, exit code 137 (granchain killed by signal 9)"
    );
    let exited = "granchain sweep: array index 2: granchain (pid 5120) exited with code 9; task(s) left unfinished: none";
    assert_eq!(
        m[&2].resolved_by_log(Some(exited)).describe(),
        "FAILED, exit code 9"
    );
    // A log that names another code, or none, leaves it ambiguous; a signal needs no log.
    let other = killed.replace("signal 9", "signal 15");
    assert_eq!(m[&2].resolved_by_log(Some(&other)), m[&2]);
    assert_eq!(m[&2].resolved_by_log(None), m[&2]);
    assert_eq!(m[&3].resolved_by_log(Some(killed)), m[&3]);

    let m = parse_sacct(SACCT_GRANCHAIN_ARRAY, "37", 4);
    assert_eq!(m[&0], st("CANCELLED", "0:15"));
    assert_eq!(
        m[&1]
            .resolved_by_log(Some(
                "granchain sweep: array index 1: granchain (pid 28232) killed by signal 9; task(s) left unfinished: 2"
            ))
            .describe(),
        "FAILED, exit code 137 (granchain killed by signal 9)"
    );
    assert_eq!(m[&2], st("COMPLETED", "0:0"));
    assert_eq!(m[&3], st("COMPLETED", "0:0"));
    assert_eq!(parse_sacct(SACCT_GRANCHAIN_ARRAY, "36", 4), BTreeMap::new());

    let m = parse_sacct(SACCT_TIMEOUT_AND_UNSTARTED, "6", 2);
    assert_eq!(
        m,
        [(0, st("TIMEOUT", "0:15")), (1, st("COMPLETED", "0:0"))].into(),
        "job 7's lines are not job 6's"
    );
    assert_eq!(
        m[&0].describe(),
        "TIMEOUT, ended by signal 15 (it reached its --time limit)"
    );
    // The unstarted indices' one record is each index's state.
    let m = parse_sacct(SACCT_TIMEOUT_AND_UNSTARTED, "7", 4);
    assert_eq!(m, (0..4).map(|i| (i, st("CANCELLED", "0:0"))).collect());
    assert!(m.values().all(IndexState::is_final));
    let m = parse_sacct(SACCT_CANCELLED_AT_ONCE, "9", 4);
    assert_eq!(m, (0..4).map(|i| (i, st("CANCELLED", "0:0"))).collect());
    // And scontrol's one record of the unstarted indices is each one's state once it ended,
    // none while it is pending.
    let m = parse_scontrol(SCONTROL_CANCELLED_AT_ONCE);
    let cancelled = IndexState {
        from_sacct: false,
        ..st("CANCELLED", "0:0")
    };
    assert_eq!(m, (0..4).map(|i| (i, cancelled.clone())).collect());
    assert!(parse_scontrol(SCONTROL_HELD).is_empty());
}
