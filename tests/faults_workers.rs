//! Three `sweep run` processes on one sweep directory, two of them killed (SIGKILL) at random
//! moments while they hold a task: every task is completed exactly once (a test hook logs each
//! completion with its process), the dead workers' claims are taken over by the survivor, no
//! claim is left behind, and the collected files equal a one-worker run byte for byte.

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

/// 24 tasks on a 300-bead chain, tens of ms each: long enough that a kill lands inside one.
fn spec(dir: &Path) -> PathBuf {
    let p = dir.join("spec.toml");
    std::fs::write(
        &p,
        "[base]\ninline = { chain = { beads = 300 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 250 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nstart = 0.3\nstep = 0.05\nstop = 0.85\n\
         [[axis]]\nkey = \"initial.striker_velocity\"\nvalues = [0.5, 2.0]\n\
         [observables]\npeak_times = [200]\nmax_velocities = [21, 201]\nattenuation = [[21, 201]]\n",
    )
    .unwrap();
    p
}

/// The claims in the sweep directory: task file name -> its content (`host pid start`).
fn claims(dir: &Path) -> BTreeMap<String, String> {
    let Ok(rd) = std::fs::read_dir(dir.join("tasks")) else {
        return BTreeMap::new();
    };
    rd.filter_map(|e| e.ok())
        .map(|e| e.file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".claim"))
        .filter_map(|n| {
            let t = std::fs::read_to_string(dir.join("tasks").join(&n)).ok()?;
            Some((n, t))
        })
        .collect()
}

fn holds_claim(dir: &Path, pid: u32) -> bool {
    claims(dir)
        .values()
        .any(|c| c.split_whitespace().nth(1) == Some(&pid.to_string()))
}

#[test]
fn three_workers_with_kills_complete_each_task_once() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let s = spec.to_str().unwrap();
    let n = 24;

    let reference = tmp.path().join("reference");
    let t0 = Instant::now();
    let o = granchain()
        .args(["sweep", "run", s, "--out", reference.to_str().unwrap()])
        .args(["--jobs", "1"])
        .output()
        .unwrap();
    let single = t0.elapsed();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let dir = tmp.path().join("shared");
    let done_log = tmp.path().join("done.log");
    let spawn = || -> Child {
        granchain()
            .args([
                "sweep",
                "run",
                s,
                "--out",
                dir.to_str().unwrap(),
                "--jobs",
                "1",
            ])
            .env("GRANCHAIN_TEST_DONE_LOG", &done_log)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let mut workers: Vec<Child> = (0..3).map(|_| spawn()).collect();

    // Kill workers 0 and 1 at seeded random moments within the first half of what one worker
    // alone needs (three share the work), each only while it holds a claim.
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
        | 1;
    let mut rng = seed;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let start = Instant::now();
    let mut orphaned = 0;
    for (k, w) in workers.iter_mut().take(2).enumerate() {
        let at = single.mul_f64(0.05 + 0.25 * next() + 0.1 * k as f64);
        std::thread::sleep(at.saturating_sub(start.elapsed()));
        let pid = w.id();
        let deadline = Instant::now() + Duration::from_secs(20);
        while !holds_claim(&dir, pid) {
            assert!(
                w.try_wait().unwrap().is_none(),
                "seed {seed}: worker {k} ended before it could be killed: the test's premise failed"
            );
            assert!(
                Instant::now() < deadline,
                "seed {seed}: worker {k} never held a claim"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        w.kill().unwrap();
        let st = w.wait().unwrap();
        assert_eq!(
            st.signal(),
            Some(9),
            "seed {seed}: worker {k} must die of the kill, not end by itself ({st})"
        );
        if holds_claim(&dir, pid) {
            orphaned += 1;
        }
        eprintln!(
            "seed {seed}: killed worker {k} (pid {pid}) at {:?}",
            start.elapsed()
        );
    }
    assert!(
        orphaned > 0,
        "seed {seed}: no kill left a claim of a dead worker, so no take-over was tested"
    );

    let survivor = workers.pop().unwrap().wait_with_output().unwrap();
    let out = String::from_utf8_lossy(&survivor.stdout).into_owned()
        + &String::from_utf8_lossy(&survivor.stderr);
    assert!(survivor.status.success(), "seed {seed}: {out}");

    // Each task completed exactly once, by whichever worker.
    let log = std::fs::read_to_string(&done_log).unwrap();
    let mut count = vec![0; n];
    for l in log.lines() {
        let t: usize = l.split_whitespace().next().unwrap().parse().unwrap();
        count[t] += 1;
    }
    assert!(
        count.iter().all(|&c| c == 1),
        "seed {seed}: completions per task {count:?}\n{log}"
    );
    assert!(
        claims(&dir).is_empty(),
        "seed {seed}: claims left behind: {:?}",
        claims(&dir)
    );
    for f in ["sweep.csv", "sweep.npy"] {
        assert_eq!(
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
            "seed {seed}: {f} differs from the one-worker run"
        );
    }
}

/// A worker killed while staging a result leaves its claim and its temporary result file
/// (`tasks/.NNNNN.json.tmpPID-HOST`) behind. The worker that takes the stale claim over removes
/// that file, runs the task once, and collects the same table as a run that saw no kill. The
/// dead worker is stood in for by a pid that cannot exist on this host (pid_max is at most
/// 2^22 on Linux), its half-written result by the first bytes of a real one.
#[test]
fn taking_over_a_dead_workers_claim_removes_its_temporary_result() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(
        &spec,
        "[base]\ninline = { chain = { beads = 60 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 50 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nvalues = [0.3, 0.5, 0.7]\n\
         [observables]\npeak_times = [40]\nmax_velocities = [11, 41]\nattenuation = [[11, 41]]\n",
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let dir = tmp.path().join("sweep");
    let d = dir.to_str().unwrap();
    let run = || {
        let o = granchain()
            .args(["sweep", "run", s, "--out", d, "--jobs", "1"])
            .output()
            .unwrap();
        let out =
            String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{out}");
        out
    };
    run();
    let reference = std::fs::read(dir.join("sweep.csv")).unwrap();
    let tasks = dir.join("tasks");
    let result = tasks.join("00001.json");
    let bytes = std::fs::read(&result).unwrap();
    std::fs::remove_file(&result).unwrap();
    std::fs::remove_file(dir.join("sweep.csv")).unwrap();

    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    let dead = 4_194_305u32;
    std::fs::write(
        tasks.join("00001.claim"),
        format!("{} {dead} 1\n", host.trim()),
    )
    .unwrap();
    let partial = tasks.join(format!(".00001.json.tmp{dead}-{}", host.trim()));
    std::fs::write(&partial, &bytes[..bytes.len() / 2]).unwrap();
    // Another worker's temporary of another task is not the dead worker's to lose.
    let other = tasks.join(format!(".00002.json.tmp4194306-{}", host.trim()));
    std::fs::write(&other, b"{").unwrap();

    let out = run();
    assert!(out.contains("ran 1, skipped 2 already done"), "{out}");
    assert!(
        !partial.exists(),
        "the dead worker's temporary result is left behind"
    );
    assert!(other.exists(), "a temporary of another task was removed");
    std::fs::remove_file(&other).unwrap();
    let left: Vec<String> = std::fs::read_dir(&tasks)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.') || n.ends_with(".claim"))
        .collect();
    assert!(left.is_empty(), "left in tasks/: {left:?}");
    assert_eq!(
        std::fs::read(dir.join("sweep.csv")).unwrap(),
        reference,
        "sweep.csv differs from the run that saw no kill"
    );
}

fn signal(pid: u32, sig: &str) {
    let st = Command::new("kill")
        .args([sig, &pid.to_string()])
        .status()
        .unwrap();
    assert!(st.success(), "kill {sig} {pid}");
}

/// A worker on "another host" (its claims carry the host name `GRANCHAIN_HOST_NAME` gives
/// it, so the other worker judges them by their heartbeat, not by their pid) is stopped
/// (SIGSTOP) in the middle of a task: alive, but silent. A second worker takes the claim over
/// once it is older than the heartbeat timeout (1 s here), runs the task and commits it. The
/// first worker, continued (SIGCONT) after that, finishes its run but finds the claim not its
/// own any more: it discards its result and says so, and does not touch the committed one.
/// Every task is completed once, and the collected files equal a one-worker run byte for
/// byte.
#[test]
fn a_hung_worker_taken_over_does_not_commit_when_it_wakes() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    // Three tasks of a few hundred ms each (a 600-bead chain): a stop lands inside one.
    std::fs::write(
        &spec,
        "[base]\ninline = { chain = { beads = 600 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 500 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nvalues = [0.3, 0.5, 0.7]\n\
         [observables]\npeak_times = [400]\nmax_velocities = [21, 401]\nattenuation = [[21, 401]]\n",
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let n = 3;
    let reference = tmp.path().join("reference");
    let o = granchain()
        .args(["sweep", "run", s, "--out", reference.to_str().unwrap()])
        .args(["--jobs", "1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let dir = tmp.path().join("shared");
    let d = dir.to_str().unwrap();
    let done_log = tmp.path().join("done.log");
    let spawn = |host: Option<&str>| -> Child {
        let mut c = granchain();
        c.args(["sweep", "run", s, "--out", d, "--jobs", "1"])
            .env("GRANCHAIN_TEST_DONE_LOG", &done_log)
            .env("GRANCHAIN_CLAIM_TIMEOUT", "1")
            .env_remove("GRANCHAIN_HOST_NAME")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        if let Some(h) = host {
            c.env("GRANCHAIN_HOST_NAME", h);
        }
        c.spawn().unwrap()
    };
    let hung = spawn(Some("hung-host"));
    let pid = hung.id();

    // Stop it while it holds the claim of a task without a result (not between its commit
    // and its release).
    let deadline = Instant::now() + Duration::from_secs(30);
    let task = loop {
        assert!(Instant::now() < deadline, "the worker never held a claim");
        let held = claims(&dir).into_iter().find(|(_, c)| {
            c.starts_with("hung-host ") && c.split_whitespace().nth(1) == Some(&pid.to_string())
        });
        if let Some((name, _)) = held {
            // Past the claim's write and sync (ms on a loaded disk) and into the run.
            std::thread::sleep(Duration::from_millis(100));
            signal(pid, "-STOP");
            let task: usize = name.trim_end_matches(".claim").parse().unwrap();
            let claimed = claims(&dir).contains_key(&name);
            if claimed && !dir.join("tasks").join(format!("{task:05}.json")).exists() {
                break task;
            }
            signal(pid, "-CONT"); // caught between commit and release: try the next task
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let stopped_at = Instant::now();

    // The second worker (this host) runs the other tasks, waits for the claim to go stale,
    // takes it over and commits the task.
    let taker = spawn(None).wait_with_output().unwrap();
    let taker_out = String::from_utf8_lossy(&taker.stdout).into_owned()
        + &String::from_utf8_lossy(&taker.stderr);
    assert!(taker.status.success(), "{taker_out}");
    assert!(
        stopped_at.elapsed() > Duration::from_secs(1),
        "the take-over came before the heartbeat timeout"
    );
    let result = dir.join("tasks").join(format!("{task:05}.json"));
    let committed = std::fs::read(&result).expect("the taken-over task has a result");

    signal(pid, "-CONT");
    let hung = hung.wait_with_output().unwrap();
    let hung_err = String::from_utf8_lossy(&hung.stderr).into_owned();
    let hung_out = String::from_utf8_lossy(&hung.stdout).into_owned() + &hung_err;
    assert!(hung.status.success(), "{hung_out}");
    assert!(
        hung_err.contains(&format!("task {task}: the claim"))
            && hung_err.contains("was taken over by another worker")
            && hung_err.contains("result is discarded"),
        "the woken worker says it discarded its result: {hung_out}"
    );
    assert_eq!(
        std::fs::read(&result).unwrap(),
        committed,
        "the woken worker overwrote the committed result"
    );

    // Each task completed once; the taken-over one by the second worker.
    let log = std::fs::read_to_string(&done_log).unwrap();
    let mut count = vec![0; n];
    for l in log.lines() {
        let mut f = l.split_whitespace();
        let t: usize = f.next().unwrap().parse().unwrap();
        count[t] += 1;
        if t == task {
            assert_ne!(f.next(), Some(pid.to_string().as_str()), "{log}");
        }
    }
    assert!(
        count.iter().all(|&c| c == 1),
        "completions {count:?}\n{log}"
    );
    let left: Vec<String> = std::fs::read_dir(dir.join("tasks"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.') || n.ends_with(".claim"))
        .collect();
    assert!(left.is_empty(), "left in tasks/: {left:?}");
    let o = granchain().args(["sweep", "collect", d]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["sweep.csv", "sweep.npy"] {
        assert_eq!(
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
            "{f} differs from the one-worker run"
        );
    }
}
