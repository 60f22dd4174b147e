//! Robustness through the binary: user errors exit 2 without a panic, blow-ups exit 1 naming
//! time, bead and quantity and leave nothing under the final names, a run killed at any moment
//! leaves no partial file under a final name, and Ctrl-C exits 130 saying what was written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn no_panic(o: &Output) {
    let e = stderr(o);
    assert!(
        !e.contains("panicked") && !e.contains("stack backtrace") && !e.contains("RUST_BACKTRACE"),
        "a user error must not panic:\n{e}"
    );
}

/// Files under final names (not the dot-named temporaries) in `dir`.
fn final_files(dir: &Path) -> Vec<String> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return vec![];
    };
    let mut v: Vec<String> = rd
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

/// Every argument mistake of every subcommand: exit 2, a message naming what is wrong, no
/// panic, nothing written.
#[test]
fn argument_errors_exit_2_without_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = write(
        tmp.path(),
        "c.toml",
        "[chain]\nbeads = 20\n[stop]\npeak_passed_bead = 20\n",
    );
    let c = cfg.to_str().unwrap();
    let out = tmp.path().join("o");
    let o = out.to_str().unwrap();
    let ro = tmp.path().join("file-not-dir");
    std::fs::write(&ro, "").unwrap();
    let ro_out = ro.join("sub");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["run", "missing.toml"], "missing.toml: cannot read"),
        (vec!["run", c, "--out", o, "--dt", "nan"], "integrator.dt = NaN: must be finite and > 0 (s)"),
        (vec!["run", c, "--out", o, "--dt", "-1e-8"], "integrator.dt = -1e-8: must be finite and > 0 (s)"),
        (vec!["run", c, "--out", o, "--dt", "abc"], "invalid value 'abc' for '--dt <SECONDS>'"),
        (vec!["run", c, "--out", o, "--rtol", "-0.5"], "integrator.rtol = -0.5: must lie in (0, 1)"),
        (vec!["run", c, "--out", o, "--atol", "inf"], "integrator.atol = inf: must be finite and > 0 (m)"),
        (vec!["run", c, "--out", o, "--method", "verlet"], "integrator.method = \"verlet\": unknown method"),
        (vec!["run", c, "--out", o, "--set", "chain.beads=-3"], "chain.beads = -3: invalid value: integer `-3`, expected usize (from --set); allowed: an integer >= 2 (number of beads)"),
        (vec!["run", c, "--out", o, "--set", "chain.gama=0.5"], "chain.gama = 0.5: unknown key; did you mean `chain.gamma`?"),
        (vec!["run", c, "--out", o, "--set", "gamma"], "--set = \"gamma\": expected KEY=VALUE"),
        (vec!["run", c, "--out", o, "--set", "a.b.c=1"], "the key must be SECTION.KEY"),
        (vec!["run", c, "--out", ro_out.to_str().unwrap()], "cannot write to the output directory"),
        (vec!["run", c, "--out", o, "--dt", "1e-3"], "integrator.dt = 0.001: far above the stability limit"),
        (vec!["run"], "the following required arguments were not provided"),
        (vec!["methods", "extra"], "unexpected argument 'extra'"),
        (vec!["reproduce", "huang2015"], "unknown paper \"huang2015\"; did you mean `huang2014`?"),
        (vec!["reproduce", "huang2014", "--jobs", "0", "--out", o], "--jobs = 0: must be >= 1 (worker threads)"),
        (vec!["reproduce", "huang2014", "--dt", "0", "--out", o], "integrator.dt = 0.0: must be finite and > 0 (s)"),
        (vec!["validate", "--method", "rk5", "--reports", o], "--method rk5: no such method"),
        (vec!["validate", "--cases", "/nonexistent", "--reports", o], "/nonexistent: cannot list cases"),
        (vec!["frobnicate"], "unrecognized subcommand 'frobnicate'"),
    ];
    for (args, want) in cases {
        let r = granchain().args(&args).output().unwrap();
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(
            stderr(&r).contains(want),
            "{args:?}: want {want:?} in\n{}",
            stderr(&r)
        );
        no_panic(&r);
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// Output that nobody reads (a closed pipe) is dropped, not a panic (exit 0).
#[test]
fn closed_stdout_is_not_a_panic() {
    let mut child = granchain()
        .arg("methods")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let r = child.wait_with_output().unwrap();
    no_panic(&r);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
}

const SMALL: &str = "[chain]\nbeads = 20\n[stop]\nend_time = 1e-3\npeak_passed_bead = 20\n";

/// Run the 20-bead chain with `args`; assert exit 1, the message parts and that nothing was
/// left under a final name (neither a new directory nor files in an existing one).
fn blow_up(args: &[&str], want: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = write(tmp.path(), "s.toml", SMALL);
    for existing in [false, true] {
        let out = tmp.path().join(format!("out-{existing}"));
        if existing {
            std::fs::create_dir(&out).unwrap();
        }
        let r = granchain()
            .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .args(args)
            .output()
            .unwrap();
        let e = stderr(&r);
        assert_eq!(r.status.code(), Some(1), "{args:?}: {e}");
        for w in want {
            assert!(e.contains(w), "{args:?}: want {w:?} in\n{e}");
        }
        no_panic(&r);
        assert_eq!(
            out.exists(),
            existing,
            "a failed run leaves the directory as it was"
        );
        assert!(final_files(&out).is_empty(), "{:?}", final_files(&out));
        assert!(std::fs::read_dir(tmp.path().join(&out)).map_or(0, |d| d.count()) == 0);
    }
}

/// Velocity Verlet at dt = 1e-4 s, 1.2 times its stability limit 2/omega_max = 8.06e-5 s
/// (stability.rs) but accepted with --force, grows exponentially; sampled every 1000 steps
/// the state has overflowed to NaN by the first check (t = 0.1 s).
#[test]
fn nan_blow_up_is_named() {
    blow_up(
        &[
            "--force",
            "--dt",
            "1e-4",
            "--set",
            "observe.invariants_every=1000",
            "--set",
            "stop.end_time=1.0",
        ],
        &[
            "run failed: non-finite velocity at bead 1 at t = 1.000000e-1 s (step 1000)",
            "try a smaller dt",
            "or another method",
        ],
    );
}

/// dt = 2e-4 s, 5 steps to t = 1e-3 s: the striker passes through its neighbour, an overlap
/// of 3e10 radii, far beyond the 0.1 R limit of Hertz contact, caught at the final check.
#[test]
fn overlap_blow_up_is_named() {
    blow_up(
        &[
            "--force",
            "--dt",
            "2e-4",
            "--set",
            "observe.invariants_every=100",
        ],
        &[
            "run failed: overlap of contact 1-2 reached",
            "of the bead radius at t = 1.000000e-3 s (step 5), beyond the 0.1 allowed",
            "try a smaller dt",
        ],
    );
}

/// dt = 3e-5 s passes the a-priori check (refused above 8.06e-5 s) but its largest energy
/// error, measured 9.1e-3 relative (4.8e-4 at dt = 5e-6 s, 1.9e-3 at 1e-5 s: the dt^2 of
/// velocity Verlet), is far above a limit of 1e-3: stopped as an energy drift, without --force.
#[test]
fn energy_blow_up_is_named() {
    blow_up(
        &["--dt", "3e-5", "--set", "observe.energy_error_limit=1e-3"],
        &[
            "run failed: relative energy error",
            "exceeds the limit 1.0e-3",
            "try a smaller dt",
        ],
    );
}

/// A config big enough that writing its results takes a noticeable share of the run:
/// 20 000 beads, 30 snapshots (600 000 rows) and a series.
const BIG: &str = "[chain]\nbeads = 20000\n[integrator]\ndt = 2e-7\n[stop]\nend_time = 3e-4\n\
    peak_passed_bead = 20000\n[observe]\nseries_beads = [1, 2, 3, 10]\nseries_interval = 1e-7\n\
    snapshot_times = [1e-5, 2e-5, 3e-5, 4e-5, 5e-5, 6e-5, 7e-5, 8e-5, 9e-5, 1e-4, 1.1e-4, 1.2e-4, \
    1.3e-4, 1.4e-4, 1.5e-4, 1.6e-4, 1.7e-4, 1.8e-4, 1.9e-4, 2e-4, 2.1e-4, 2.2e-4, 2.3e-4, 2.4e-4, \
    2.5e-4, 2.6e-4, 2.7e-4, 2.8e-4, 2.9e-4, 3e-4]\n";

/// Kill (SIGKILL) the run at spread-out moments, most of them inside the writing phase; every
/// file under a final name must be byte-identical to the same file of a complete run (runs are
/// deterministic, tests/cli_contract.rs), so a partial file cannot pass.
#[test]
fn killed_run_leaves_no_partial_file() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = write(tmp.path(), "big.toml", BIG);
    let reference = tmp.path().join("reference");
    let t0 = Instant::now();
    let r = granchain()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            reference.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let total = t0.elapsed();
    assert!(r.status.success(), "{}", stderr(&r));
    let names = final_files(&reference);
    assert_eq!(
        names,
        [
            "config.toml",
            "peaks.csv",
            "series.csv",
            "snapshots.csv",
            "summary.json"
        ]
    );
    // summary.json carries the wall time of its run; everything else is deterministic.
    let comparable = |name: &str, bytes: Vec<u8>| -> Vec<u8> {
        if name != "summary.json" {
            return bytes;
        }
        let mut v: serde_json::Value = serde_json::from_slice(&bytes)
            .unwrap_or_else(|e| panic!("summary.json does not parse: {e}"));
        v.as_object_mut().unwrap().remove("stats");
        serde_json::to_vec(&v).unwrap()
    };
    let want: Vec<Vec<u8>> = names
        .iter()
        .map(|n| comparable(n, std::fs::read(reference.join(n)).unwrap()))
        .collect();
    // The run reports its wall time; what is left of the process's life is start-up and
    // writing. Kill times sweep [0.3, 1.1] x total with a seeded jitter (printed on failure).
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
    // Kill at `f` x the run's duration; check every file present; say whether the kill came
    // before any file (-1), inside the writing phase (0) or after the last (+1).
    let kill_at = |k: usize, f: f64| -> i32 {
        let out = tmp.path().join(format!("k{k}"));
        let mut child = granchain()
            .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(total.mul_f64(f));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        let have = final_files(&out);
        for n in &have {
            let i = names
                .iter()
                .position(|m| m == n)
                .unwrap_or_else(|| panic!("unexpected {n}"));
            let got = comparable(n, std::fs::read(out.join(n)).unwrap());
            assert!(
                got == want[i],
                "seed {seed}, kill {k} at {f:.2} x {total:?}: {n} has {} bytes, complete {}",
                got.len(),
                want[i].len()
            );
        }
        // summary.json is written last: its presence means every other file is there.
        if have.iter().any(|n| n == "summary.json") {
            assert_eq!(have, names, "seed {seed}: summary.json without the rest");
        }
        // The files are staged under temporary names (`.NAME.tmpPID-HOST`) and renamed only when
        // all are written, so a kill inside the writing phase leaves temporaries and no final
        // file (or, between two renames, some final files): both count as inside.
        let staged = std::fs::read_dir(&out)
            .map(|rd| {
                rd.filter(|e| {
                    let n = e.as_ref().unwrap().file_name().into_string().unwrap();
                    n.starts_with('.') && n.contains(".tmp")
                })
                .count()
            })
            .unwrap_or(0);
        match have.len() {
            0 if staged == 0 => -1,
            n if n < names.len() => 0,
            _ => 1,
        }
    };
    let kills = 12;
    let mut partial_dirs = 0;
    // The earliest kill that found every file and the latest that found none bracket the
    // writing phase.
    let (mut before, mut after) = (0.0f64, 2.0f64);
    for k in 0..kills {
        let f = 0.3 + 0.8 * (k as f64 + next()) / kills as f64;
        match kill_at(k, f) {
            -1 => before = before.max(f),
            0 => partial_dirs += 1,
            _ => after = after.min(f),
        }
    }
    // The premise of the test is kills inside the writing phase (a kill before or after it
    // tests nothing about partial files): when too few landed there, aim at the bracket,
    // bisecting it, until two have (at most 24 more kills).
    let mut extra = 0;
    while partial_dirs < 2 && extra < 24 {
        let f = 0.5 * (before + after.min(1.3)) + 0.02 * (next() - 0.5);
        match kill_at(kills + extra, f) {
            -1 => before = f,
            0 => partial_dirs += 1,
            _ => after = f,
        }
        extra += 1;
    }
    eprintln!(
        "seed {seed}: {partial_dirs} of {} kills landed inside the writing phase",
        kills + extra
    );
    assert!(
        partial_dirs >= 2,
        "seed {seed}: only {partial_dirs} of {} kills landed inside the writing phase \
         (between {before:.3} and {after:.3} x {total:?}): the test did not test partial files",
        kills + extra
    );
}

/// Ctrl-C (SIGINT) mid-run: exit 130, the message says nothing was written and where, and the
/// output directory is not left behind.
#[test]
fn ctrl_c_exits_130_and_says_what_was_written() {
    let tmp = tempfile::tempdir().unwrap();
    // ~1e10 particle-steps: minutes of work, certainly still running when interrupted.
    let cfg = write(
        tmp.path(),
        "long.toml",
        "[chain]\nbeads = 10000\n[integrator]\ndt = 1e-9\n[stop]\npeak_passed_bead = 9000\n",
    );
    let out = tmp.path().join("out");
    let child = granchain()
        .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let r = child.wait_with_output().unwrap();
    let e = stderr(&r);
    assert_eq!(r.status.code(), Some(130), "{e}");
    assert!(e.contains("interrupted at t = "), "{e}");
    assert!(
        e.contains(&format!("nothing was written to {}", out.display())),
        "{e}"
    );
    no_panic(&r);
    assert!(
        !out.exists(),
        "an interrupted run leaves no output directory"
    );
}

/// Peak resident memory (VmHWM) of this process, bytes.
fn vm_hwm() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let l = s.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    l.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() * 1024.0
}

/// Scale: chains of 5e5 and 1e6 beads run 3000 velocity-Verlet steps and write their results;
/// the growth of the peak resident memory between them is the memory per bead. Linear in N
/// means the slope is a constant of the data layout: measured 248 B per bead here (about 31 f64:
/// chain 5, two states 6, peak observer and table, scratch; the binary, 1e6 to 2e6 beads: 195 B). The bound of 400 B per bead
/// is `cli::BYTES_PER_BEAD`, the figure the memory check uses. Takes ~6 s in release.
#[test]
#[ignore]
fn million_beads_memory_is_linear() {
    use granchain::config::Config;
    let tmp = tempfile::tempdir().unwrap();
    let mut hwm = Vec::new();
    let sizes = [500_000usize, 1_000_000];
    for &n in &sizes {
        let mut c = Config::default();
        c.chain.beads = n;
        c.stop.end_time = Some(3000.0 * c.integrator.dt);
        c.stop.peak_passed_bead = Some(n);
        c.observe.series_beads = vec![1, n];
        c.observe.series_interval = Some(1e-7);
        let r = c.resolve().unwrap();
        let mut m = (r.method.make)(&r.settings);
        let init = granchain::state::State::at_rest_with_velocities(&r.chain, r.velocities.clone());
        let out =
            granchain::run::run(&r.chain, init, m.as_mut(), r.stop, &r.observe, None).unwrap();
        assert_eq!(out.stats.counters.steps, 3000);
        granchain::output::write_run(&tmp.path().join(n.to_string()), &c, &r.method.info, &out)
            .unwrap();
        drop(out);
        hwm.push(vm_hwm());
    }
    let per_bead = (hwm[1] - hwm[0]) / (sizes[1] - sizes[0]) as f64;
    eprintln!(
        "peak RSS {:.1} MB at N = 5e5, {:.1} MB at N = 1e6: {per_bead:.0} B per bead",
        hwm[0] / 1e6,
        hwm[1] / 1e6
    );
    assert!(
        per_bead > 0.0 && per_bead < granchain::preflight::BYTES_PER_BEAD,
        "{per_bead} B per bead"
    );
}
