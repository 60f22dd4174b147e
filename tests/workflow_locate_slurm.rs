//! `granchain sweep locate --slurm` on a real SLURM cluster (not a mock): every round of the
//! locator submitted as one job array and waited for, and the result compared byte for byte
//! with the same locate run locally.
//!
//! What may differ between the two and is not compared: the task result files name the
//! process that wrote them (`worker`: a SLURM job and array index against a local thread),
//! and the SLURM directory holds the job scripts and logs. `locate.json` leaves out which
//! tasks a call ran and found done, so `locate.json`, `locate.csv` and `grid.csv` must be
//! identical: the results are bit-identical wherever a task runs, and the locator chooses
//! its rounds from those results only.
//!
//! Needs a running cluster whose `SLURM_CONF` is exported (`.ci/run` starts one with
//! `.ci/slurm-up.sh`). With `CI` or `GRANCHAIN_REQUIRE_SLURM` set, a missing cluster is a
//! failure; otherwise the test is skipped with a message.

mod common;

use common::slurm::have_cluster;
use std::path::{Path, PathBuf};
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

/// An 80-bead chain (a few ms per run), a 7-point gamma grid on which both targets have an
/// interior extremum (as in workflow_locate.rs), at a tolerance that takes a handful of rounds.
fn spec(dir: &Path) -> PathBuf {
    let p = dir.join("locate.toml");
    std::fs::write(
        &p,
        "[base]\ninline = { chain = { beads = 80 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 70 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nstart = 0.2\nstop = 0.8\nstep = 0.1\n\
         [observables]\npeak_times = [60]\nmax_velocities = [11, 61]\nattenuation = [[11, 61]]\n\
         [[locate.target]]\nobservable = \"arrival_time_60\"\nfind = \"max\"\ntol = 5e-3\n\
         [[locate.target]]\nobservable = \"attenuation_11_61\"\nfind = \"min\"\ntol = 5e-3\n",
    )
    .unwrap();
    p
}

fn rounds(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("round-"))
        })
        .collect();
    v.sort();
    v
}

#[test]
fn slurm_locate_matches_local_locate() {
    if !have_cluster("slurm_locate_matches_local_locate") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let s = spec.to_str().unwrap();
    let local = tmp.path().join("local");
    let t0 = Instant::now();
    let o = granchain()
        .args(["sweep", "locate", s, "--out"])
        .arg(&local)
        .args(["--jobs", "2"])
        .output()
        .unwrap();
    let t_local = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", text(&o));

    let remote = tmp.path().join("slurm");
    let t0 = Instant::now();
    let o = granchain()
        .args(["sweep", "locate", s, "--out"])
        .arg(&remote)
        .args(["--slurm", "--tasks-per-job", "2"])
        .output()
        .unwrap();
    let t_slurm = t0.elapsed().as_secs_f64();
    println!("{}", text(&o));
    assert!(o.status.success(), "{}", text(&o));
    let n = rounds(&remote).len();
    println!("{n} rounds: local locate --jobs 2 {t_local:.2} s wall, --slurm {t_slurm:.2} s wall");
    for f in ["locate.json", "locate.csv", "grid.csv"] {
        assert_eq!(
            std::fs::read_to_string(local.join(f)).unwrap(),
            std::fs::read_to_string(remote.join(f)).unwrap(),
            "{f} differs between the local and the SLURM locate"
        );
    }
    // Both located something past the grid (a maximum and a minimum), in the same rounds.
    let csv = std::fs::read_to_string(remote.join("locate.csv")).unwrap();
    assert!(
        csv.contains(",maximum,") && csv.contains(",minimum,"),
        "{csv}"
    );
    assert_eq!(n, rounds(&local).len());
    assert!(n >= 3, "{n} rounds: grid, refinement and fine check");
    // One job array per round, and every result written by a SLURM array task.
    for r in rounds(&remote) {
        let scripts: Vec<_> = std::fs::read_dir(r.join("slurm"))
            .unwrap_or_else(|e| panic!("{}: no slurm directory ({e})", r.display()))
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".sh"))
            .collect();
        assert_eq!(scripts.len(), 1, "{}: one job array per round", r.display());
        for t in std::fs::read_dir(r.join("tasks")).unwrap() {
            let t = t.unwrap();
            let name = t.file_name().to_string_lossy().into_owned();
            if name.ends_with(".json") && !name.starts_with('.') {
                let body = std::fs::read_to_string(t.path()).unwrap();
                assert!(
                    body.contains("slurm job"),
                    "{}/{name} did not run under SLURM: {body}",
                    r.display()
                );
            }
        }
    }
    // A second call finds every round done: nothing is submitted again.
    let o = granchain()
        .args(["sweep", "locate", s, "--out"])
        .arg(&remote)
        .args(["--slurm"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("this call ran 0 task(s)"), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(local.join("locate.json")).unwrap(),
        std::fs::read_to_string(remote.join("locate.json")).unwrap()
    );
}
