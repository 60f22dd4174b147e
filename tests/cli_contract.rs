//! The command-line contract: file names, CSV columns, summary.json fields, exit codes.

use std::path::Path;
use std::process::Command;

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

fn small_config(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("small.toml");
    std::fs::write(
        &p,
        "[chain]\nbeads = 40\ngamma = 0.5\n[integrator]\ndt = 1e-7\n[stop]\npeak_passed_bead = 30\n\
         [observe]\nsnapshot_beads = [10]\nseries_beads = [5, 10]\nseries_interval = 1e-5\n",
    )
    .unwrap();
    p
}

/// `granchain run` of [`small_config`] into `DIR/out` with `extra` arguments; asserts success
/// and returns the output directory and stdout.
fn run_small(dir: &Path, extra: &[&str]) -> (std::path::PathBuf, String) {
    let cfg = small_config(dir);
    let out = dir.join("out");
    let r = granchain()
        .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    (out, String::from_utf8_lossy(&r.stdout).into_owned())
}

#[test]
fn run_writes_the_documented_files() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, _) = run_small(tmp.path(), &[]);
    let cfg = tmp.path().join("small.toml");
    let peaks = std::fs::read_to_string(out.join("peaks.csv")).unwrap();
    let mut lines = peaks.lines();
    assert_eq!(
        lines.next().unwrap(),
        "bead,time,velocity,max_time,max_velocity,onset_time"
    );
    assert_eq!(lines.count(), 40, "one row per bead");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "config", "method", "dt", "stats", "energy", "momentum", "peaks",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    for key in [
        "steps",
        "force_evaluations",
        "wall_seconds",
        "particle_steps_per_second",
        "rejected_steps",
    ] {
        assert!(s["stats"].get(key).is_some(), "stats lacks {key}");
    }
    for key in ["initial", "final", "max_relative_error"] {
        assert!(s["energy"].get(key).is_some(), "energy lacks {key}");
    }
    let p30 = &s["peaks"][29];
    assert_eq!(p30["bead"], 30);
    for key in ["time", "velocity", "max_time", "max_velocity"] {
        assert!(
            p30[key].as_f64().is_some_and(|x| x > 0.0),
            "peak of bead 30 lacks {key}"
        );
    }
    assert_eq!(s["config"]["chain"]["beads"], 40);
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(series.starts_with("time,v_5,v_10\n"));
    let snaps = std::fs::read_to_string(out.join("snapshots.csv")).unwrap();
    assert!(snaps
        .starts_with("trigger,trigger_value,time,bead,displacement,velocity\npeak_at_bead,10.0,"));
    // A resolved config that runs again as it is.
    assert!(out.join("config.toml").exists());
    // No temporary files left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let n = e.unwrap().file_name().into_string().unwrap();
        assert!(!n.starts_with('.'), "left {n}");
    }
    // Running again into the same directory is refused (exit 2) without --overwrite.
    let again = granchain()
        .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--overwrite"));
    let forced = granchain()
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--overwrite",
            "--dt",
            "5e-8",
            "--set",
            "chain.gamma=0.6",
        ])
        .output()
        .unwrap();
    assert!(forced.status.success());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["dt"], 5e-8);
    assert_eq!(s["config"]["chain"]["gamma"], 0.6);
}

#[test]
fn same_config_gives_identical_files() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small_config(tmp.path());
    for d in ["a", "b"] {
        let out = tmp.path().join(d);
        assert!(granchain()
            .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .status()
            .unwrap()
            .success());
    }
    for f in ["peaks.csv", "series.csv", "snapshots.csv"] {
        let a = std::fs::read(tmp.path().join("a").join(f)).unwrap();
        let b = std::fs::read(tmp.path().join("b").join(f)).unwrap();
        assert!(a == b, "{f} differs between identical runs");
    }
}

#[test]
fn bad_input_exits_2_with_the_key_named() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.toml");
    std::fs::write(&p, "[chain]\ngamma = -1.0\n").unwrap();
    let r = granchain()
        .args([
            "run",
            p.to_str().unwrap(),
            "--out",
            tmp.path().join("o").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("chain.gamma = -1.0: must be finite and > 0"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "no panic for a user error");
    assert!(
        !tmp.path().join("o").exists(),
        "nothing written for a rejected config"
    );
}

#[test]
fn methods_lists_the_registry() {
    let r = granchain().arg("methods").output().unwrap();
    assert!(r.status.success());
    let text = String::from_utf8(r.stdout).unwrap();
    for m in granchain::integrators::METHODS {
        assert!(text.contains(m.info.name), "{} missing", m.info.name);
    }
    assert!(text.lines().next().unwrap().contains("symplectic"));
}

#[test]
fn every_subcommand_has_help() {
    for sub in [
        "run",
        "methods",
        "validate",
        "reproduce",
        "study",
        "advise",
        "sweep",
        "report",
    ] {
        let r = granchain().args([sub, "--help"]).output().unwrap();
        assert!(r.status.success(), "{sub} --help");
    }
    let r = granchain().args(["run", "--help"]).output().unwrap();
    let t = String::from_utf8(r.stdout).unwrap();
    assert!(
        t.contains("--dt") && t.contains("seconds"),
        "run --help gives units"
    );
}

/// A tolerance below what double precision can meet: granchain's pairs run at 1e-13, and the
/// run's report says so (the config keeps the value given); a method that does not raise it,
/// and a pair at a tolerance it can meet, get no such remark.
#[test]
fn raised_rtol_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small_config(tmp.path());
    let report = |method: &str, rtol: &str| {
        let out = tmp.path().join(format!("out-{method}-{rtol}"));
        let r = granchain()
            .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .args(["--set", &format!("integrator.method=\"{method}\"")])
            .args(["--set", &format!("integrator.rtol={rtol}")])
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8_lossy(&r.stdout).into_owned()
    };
    let note = "(run at 1e-13, the smallest rtol the pair can meet in double precision)";
    let s = report("dopri5", "1e-30");
    assert!(s.contains(&format!("rtol 1e-30 {note}")), "{s}");
    assert!(!report("dopri5", "1e-12").contains(note));
    assert!(!report("velocity-verlet", "1e-30").contains(note));
}

/// A run that stops at its start (the leading peak is at bead 1 at t = 0) takes no step; its
/// report says so instead of a rate of 0 particle-steps/s and "inf ns per particle-step",
/// and summary.json keeps its fields.
#[test]
fn a_run_without_steps_reports_no_rate() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, s) = run_small(tmp.path(), &["--set", "stop.peak_passed_bead=1"]);
    assert!(
        s.contains("steps 0 (rejected 0)") && s.contains("(no steps)"),
        "{s}"
    );
    assert!(!s.contains("inf") && !s.contains("NaN"), "{s}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stats"]["steps"], 0, "{summary}");
    assert_eq!(
        summary["stats"]["particle_steps_per_second"], 0.0,
        "{summary}"
    );
}
