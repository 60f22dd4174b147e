//! `granchain sweep`: resumption after a crash or Ctrl-C (same collected result, no task run
//! twice), independence of the collected files from the number of workers, and bad specs
//! rejected before any task runs, naming the axis and the value.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

/// A sweep of `n` small tasks (gamma axis on an 80-bead chain, a few ms each).
fn spec(dir: &Path, n: usize) -> PathBuf {
    let p = dir.join("spec.toml");
    std::fs::write(
        &p,
        format!(
            "[base]\ninline = {{ chain = {{ beads = 80 }}, integrator = {{ dt = 5e-8 }}, stop = {{ peak_passed_bead = 70 }} }}\n\
             [[axis]]\nkey = \"chain.gamma\"\nstart = 0.2\nstep = 0.02\nstop = {}\n\
             [[axis]]\nkey = \"integrator.method\"\nvalues = [\"velocity-verlet\"]\n\
             [observables]\npeak_times = [60]\nmax_velocities = [11, 61]\nattenuation = [[11, 61]]\n",
            0.2 + 0.02 * (n as f64 - 1.0)
        ),
    )
    .unwrap();
    p
}

fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = granchain();
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Every task file's bytes, by name.
fn task_files(dir: &Path) -> BTreeMap<String, String> {
    let Ok(rd) = std::fs::read_dir(dir.join("tasks")) else {
        return BTreeMap::new();
    };
    rd.filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json") && !n.starts_with('.'))
        .map(|n| {
            let t = std::fs::read_to_string(dir.join("tasks").join(&n)).unwrap();
            (n, t)
        })
        .collect()
}

fn worker(json: &str) -> String {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    v["worker"].as_str().unwrap().to_string()
}

fn pid_of(worker: &str) -> u32 {
    worker.split('@').next().unwrap().parse().unwrap()
}

/// The reference: the same spec run in one go with one worker.
fn reference(tmp: &Path, spec: &Path) -> (Vec<u8>, Vec<u8>) {
    let d = tmp.join("reference");
    let o = run(
        &[
            "sweep",
            "run",
            spec.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "--jobs",
            "1",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    (
        std::fs::read(d.join("sweep.csv")).unwrap(),
        std::fs::read(d.join("sweep.npy")).unwrap(),
    )
}

/// After the interruption: the files written before it are untouched, the re-run ran exactly
/// the others, and the collected files equal an uninterrupted one-worker run byte for byte.
fn check_resumed(tmp: &Path, spec: &Path, dir: &Path, n: usize, before: &BTreeMap<String, String>) {
    let d = dir.to_str().unwrap();
    let o = run(
        &[
            "sweep",
            "run",
            spec.to_str().unwrap(),
            "--out",
            d,
            "--jobs",
            "2",
        ],
        &[],
    );
    let out = text(&o);
    println!("re-run:\n{out}");
    assert!(o.status.success(), "{out}");
    let k = before.len();
    assert!(
        out.contains(&format!("ran {}, skipped {k} already done", n - k)),
        "the re-run must run only the {} missing tasks: {out}",
        n - k
    );
    let after = task_files(dir);
    assert_eq!(after.len(), n);
    let pids: std::collections::BTreeSet<u32> = after
        .iter()
        .filter(|(name, _)| !before.contains_key(*name))
        .map(|(_, t)| pid_of(&worker(t)))
        .collect();
    assert_eq!(
        pids.len(),
        1,
        "the new results come from the one re-run: {pids:?}"
    );
    for (name, t) in before {
        assert_eq!(
            &after[name], t,
            "{name} was rewritten: a finished task ran twice"
        );
        assert!(!pids.contains(&pid_of(&worker(t))));
    }
    let (csv, npy) = reference(tmp, spec);
    assert_eq!(
        std::fs::read(dir.join("sweep.csv")).unwrap(),
        csv,
        "sweep.csv differs"
    );
    assert_eq!(
        std::fs::read(dir.join("sweep.npy")).unwrap(),
        npy,
        "sweep.npy differs"
    );
    println!(
        "collected files identical to an uninterrupted run: sweep.csv {} bytes, sweep.npy {} bytes",
        csv.len(),
        npy.len()
    );
}

/// A crash (abort right after the 7th result, 2 workers) then a re-run.
#[test]
fn crashed_sweep_resumes_without_rerunning_tasks() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 24;
    let spec = spec(tmp.path(), n);
    let dir = tmp.path().join("sweep");
    let d = dir.to_str().unwrap();
    let o = run(
        &[
            "sweep",
            "run",
            spec.to_str().unwrap(),
            "--out",
            d,
            "--jobs",
            "2",
        ],
        &[("GRANCHAIN_TEST_ABORT_AFTER", "7")],
    );
    assert!(
        !o.status.success(),
        "the hook must abort the sweep: {}",
        text(&o)
    );
    assert!(
        !dir.join("sweep.csv").exists(),
        "an aborted sweep is not collected"
    );
    let before = task_files(&dir);
    println!(
        "crashed after {} of {n} results ({}); re-running",
        before.len(),
        text(&o).trim()
    );
    // 7 written by the hook's count; the other worker may finish one more before the abort.
    assert!((7..=8).contains(&before.len()), "{} results", before.len());
    check_resumed(tmp.path(), &spec, &dir, n, &before);
}

/// Ctrl-C (SIGINT) mid-way: exit code 130, runs in flight are dropped, then a re-run.
#[test]
fn interrupted_sweep_resumes_without_rerunning_tasks() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 48;
    let spec = spec(tmp.path(), n);
    let dir = tmp.path().join("sweep");
    let child = granchain()
        .args([
            "sweep",
            "run",
            spec.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--jobs",
            "2",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut child = child;
    // A sweep that fails or hangs must fail the test, not hang it: the three results
    // normally come within seconds; two minutes allows a loaded 2-core machine.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while task_files(&dir).len() < 3 {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the sweep ended ({st}) before three results were written");
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            panic!("no three results within 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let k = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    let before = task_files(&dir);
    println!(
        "interrupted after {} of {n} results: {}",
        before.len(),
        text(&o).trim()
    );
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(
        before.len() < n,
        "the interrupt came too late to test anything"
    );
    check_resumed(tmp.path(), &spec, &dir, n, &before);
}

/// The collected files do not depend on the number of workers or on the order tasks ran in
/// (tasks run one at a time in reverse order via --task, then collected).
#[test]
fn collected_files_do_not_depend_on_workers_or_order() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 10;
    let spec = spec(tmp.path(), n);
    let (csv, npy) = reference(tmp.path(), &spec);
    let s = spec.to_str().unwrap();
    let d2 = tmp.path().join("two");
    assert!(run(
        &[
            "sweep",
            "run",
            s,
            "--out",
            d2.to_str().unwrap(),
            "--jobs",
            "2"
        ],
        &[]
    )
    .status
    .success());
    let d3 = tmp.path().join("reversed");
    for i in (0..n).rev() {
        let o = run(
            &[
                "sweep",
                "run",
                s,
                "--out",
                d3.to_str().unwrap(),
                "--task",
                &i.to_string(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", text(&o));
    }
    assert!(!d3.join("sweep.csv").exists(), "--task does not collect");
    let o = run(&["sweep", "collect", d3.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", text(&o));
    for d in [&d2, &d3] {
        assert_eq!(std::fs::read(d.join("sweep.csv")).unwrap(), csv);
        assert_eq!(std::fs::read(d.join("sweep.npy")).unwrap(), npy);
    }
    // The CSV holds n rows with a measured (finite, positive) attenuation in each. (Not
    // bounded by 1: bead 11 is inside the formation zone, where the pulse is still forming.)
    let t = String::from_utf8(csv).unwrap();
    let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
    let a = header
        .iter()
        .position(|h| *h == "attenuation_11_61")
        .unwrap();
    assert_eq!(t.lines().count(), n + 1);
    for l in t.lines().skip(1) {
        let x: f64 = l.split(',').nth(a).unwrap().parse().unwrap();
        assert!(x.is_finite() && x > 0.0, "{l}");
    }
    // The NPY header names a float64 array of n rows by the CSV's columns.
    let head = String::from_utf8_lossy(&npy[..128.min(npy.len())]).into_owned();
    assert!(
        head.contains("'descr': '<f8'") && head.contains(&format!("({n}, {}", header.len())),
        "{head}"
    );
}

/// Each bad spec fails with exit code 2 before any task runs (no sweep directory), and the
/// message names the axis and the offending value.
#[test]
fn bad_specs_are_rejected_before_any_task_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let base = "[base]\ninline = { chain = { beads = 40 }, integrator = { dt = 1e-7 }, stop = { peak_passed_bead = 30 } }\n";
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "unknown key",
            "[[axis]]\nkey = \"chain.gama\"\nvalues = [0.3, 0.4]\n",
            &["chain.gama", "0.3", "did you mean `chain.gamma`"],
        ),
        (
            "empty range",
            "[[axis]]\nkey = \"chain.gamma\"\nstart = 1.0\nstop = 0.5\nstep = 0.1\n",
            &["axis chain.gamma", "empty range"],
        ),
        (
            "invalid value",
            "[[axis]]\nkey = \"chain.gamma\"\nvalues = [0.5, -0.2]\n",
            &[
                "axis chain.gamma, value -0.2 (task 1)",
                "must be finite and > 0",
            ],
        ),
        (
            "unknown method",
            "[[axis]]\nkey = \"integrator.method\"\nvalues = [\"velocity-verlet\", \"verlet-9\"]\n",
            &[
                "axis integrator.method, value \"verlet-9\"",
                "unknown method",
            ],
        ),
        (
            "unstable dt",
            "[[axis]]\nkey = \"integrator.dt\"\nvalues = [1e-7, 1e-3]\n",
            &["axis integrator.dt, value 0.001", "stability limit"],
        ),
        (
            "wrong type",
            "[[axis]]\nkey = \"chain.beads\"\nvalues = [40, 40.5]\n",
            &["chain.beads = 40.5"],
        ),
    ];
    for (what, axis, needles) in cases {
        let p = tmp.path().join("bad.toml");
        std::fs::write(&p, format!("{base}{axis}")).unwrap();
        let out = tmp.path().join(format!("out-{}", what.replace(' ', "-")));
        for sub in ["plan", "run"] {
            let mut args = vec!["sweep", sub, p.to_str().unwrap()];
            if sub == "run" {
                args.extend(["--out", out.to_str().unwrap()]);
            }
            let o = run(&args, &[]);
            let msg = text(&o);
            assert_eq!(o.status.code(), Some(2), "{what}: {msg}");
            for n in *needles {
                assert!(msg.contains(n), "{what}: `{n}` missing from: {msg}");
            }
        }
        assert!(!out.exists(), "{what}: the sweep directory was created");
    }
}
