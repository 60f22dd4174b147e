//! `granchain sweep submit --slurm` on a real SLURM cluster (not a mock): a 16-task sweep as a
//! job array, followed to the end, collected, and compared byte for byte with `sweep run`; then
//! a lost result is listed with its log and resubmitted alone with `--retry-failed`.
//!
//! Needs a running cluster whose `SLURM_CONF` is exported: `.ci/run` starts one with
//! `.ci/slurm-up.sh` (Debian's slurm-wlm + munge, one node on 127.0.0.1) and stops it at exit
//! with `.ci/slurm-down.sh`, even when a test fails. With `CI` or `GRANCHAIN_REQUIRE_SLURM`
//! set, a missing cluster is a failure; otherwise the test is skipped with a message.

use std::path::Path;
use std::process::{Command, Output};
use std::time::Instant;

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `Err(why)` when no cluster answers.
fn cluster() -> Result<(), String> {
    let o = Command::new("sinfo")
        .args(["-h", "-o", "%a %D"])
        .output()
        .map_err(|e| format!("`sinfo` not found ({e})"))?;
    let t = text(&o);
    if !o.status.success() || !t.contains("up") {
        return Err(format!(
            "`sinfo` finds no partition that is up: {}",
            t.trim()
        ));
    }
    Ok(())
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
    if let Err(why) = cluster() {
        let required = std::env::var_os("CI").is_some()
            || std::env::var_os("GRANCHAIN_REQUIRE_SLURM").is_some();
        assert!(
            !required,
            "SLURM is required here (CI or GRANCHAIN_REQUIRE_SLURM is set) but {why}; \
             .ci/run starts a cluster with .ci/slurm-up.sh"
        );
        eprintln!(
            "SKIPPED slurm_job_array_matches_local_sweep: {why}. To run it: \
             sudo .ci/slurm-up.sh && export SLURM_CONF=/tmp/granchain-slurm/slurm.conf \
             (stop with .ci/slurm-down.sh)"
        );
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let s = spec.to_str().unwrap();
    let local = tmp.path().join("local");
    let t0 = Instant::now();
    let o = granchain()
        .args([
            "sweep",
            "run",
            s,
            "--out",
            local.to_str().unwrap(),
            "--jobs",
            "2",
        ])
        .output()
        .unwrap();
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
        let line = msg
            .lines()
            .find(|l| l.contains(&format!("task {task}:")))
            .unwrap_or_else(|| panic!("task {task} not listed: {msg}"));
        assert!(line.contains(&format!("array index {idx}")), "{line}");
        let log = line.rsplit("log ").next().unwrap();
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
