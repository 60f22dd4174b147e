//! `granchain sweep locate` on a small chain run for real: a crash inside a round and a crash
//! between rounds, then a re-run that finishes the locate with no evaluation repeated and the
//! same located values as an uninterrupted locate.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn granchain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granchain"))
}

/// An 80-bead chain (a few ms per run), a 7-point gamma grid, two targets.
fn spec(dir: &Path) -> PathBuf {
    let p = dir.join("locate.toml");
    std::fs::write(
        &p,
        "[base]\ninline = { chain = { beads = 80 }, integrator = { dt = 5e-8 }, stop = { peak_passed_bead = 70 } }\n\
         [[axis]]\nkey = \"chain.gamma\"\nstart = 0.2\nstop = 0.8\nstep = 0.1\n\
         [observables]\npeak_times = [60]\nmax_velocities = [11, 61]\nattenuation = [[11, 61]]\n\
         [[locate.target]]\nobservable = \"arrival_time_60\"\nfind = \"max\"\ntol = 1e-3\n\
         [[locate.target]]\nobservable = \"attenuation_11_61\"\nfind = \"min\"\ntol = 1e-3\n",
    )
    .unwrap();
    p
}

fn run(spec: &Path, out: &Path, env: &[(&str, &str)]) -> Output {
    let mut c = granchain();
    c.args([
        "sweep",
        "locate",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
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

/// Every task result of every round, by `round-NNN/tasks/NNNNN.json`, with its bytes (the
/// worker field names the process that ran it).
fn task_files(dir: &Path) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let Ok(rounds) = std::fs::read_dir(dir) else {
        return m;
    };
    for r in rounds.filter_map(|e| e.ok()) {
        let name = r.file_name().to_string_lossy().into_owned();
        if !name.starts_with("round-") {
            continue;
        }
        let Ok(tasks) = std::fs::read_dir(r.path().join("tasks")) else {
            continue;
        };
        for t in tasks.filter_map(|e| e.ok()) {
            let n = t.file_name().to_string_lossy().into_owned();
            if n.ends_with(".json") && !n.starts_with('.') {
                m.insert(
                    format!("{name}/tasks/{n}"),
                    std::fs::read_to_string(t.path()).unwrap(),
                );
            }
        }
    }
    m
}

/// `this call ran N task(s), found M done` of the summary line.
fn ran_and_found(out: &str) -> (usize, usize) {
    let s = out.split("this call ran ").nth(1).expect(out);
    let ran: usize = s.split(' ').next().unwrap().parse().unwrap();
    let found: usize = s
        .split("found ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    (ran, found)
}

#[test]
fn interrupted_locate_resumes_without_repeating_an_evaluation() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    // The reference: one uninterrupted locate.
    let reference = tmp.path().join("reference");
    let o = run(&spec, &reference, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let (total, found) = ran_and_found(&text(&o));
    assert_eq!(found, 0);
    assert_eq!(task_files(&reference).len(), total);
    let want = std::fs::read(reference.join("locate.csv")).unwrap();
    let csv = String::from_utf8_lossy(&want).into_owned();
    // Both targets have an interior extremum on this grid, refined past the grid.
    assert!(
        csv.contains(",maximum,") && csv.contains(",minimum,"),
        "{csv}"
    );
    assert!(
        total > 7 + 4,
        "{total} evaluations: the refinement must take some rounds"
    );

    let dir = tmp.path().join("crashed");
    // A crash inside the coarse round, after its 3rd result (2 workers: 3 or 4 written).
    let o = run(&spec, &dir, &[("GRANCHAIN_TEST_ABORT_AFTER", "3")]);
    assert!(!o.status.success(), "the hook must abort: {}", text(&o));
    let after_first = task_files(&dir).len();
    assert!((3..=4).contains(&after_first), "{after_first} results");
    // A crash between rounds: rounds 0-3 complete, round 4 never started.
    let o = run(
        &spec,
        &dir,
        &[("GRANCHAIN_TEST_LOCATE_ABORT_AT_ROUND", "4")],
    );
    assert!(!o.status.success(), "the hook must abort: {}", text(&o));
    assert!(
        !dir.join("locate.csv").exists(),
        "no result from a crashed locate"
    );
    assert!(!dir.join("round-004").exists());
    let before = task_files(&dir);
    assert!(before.len() > after_first && before.len() < total);

    let o = run(&spec, &dir, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let (ran, found) = ran_and_found(&text(&o));
    // Every evaluation made before the crashes was found, none ran again ...
    assert_eq!(found, before.len(), "{}", text(&o));
    assert_eq!(ran + found, total, "{}", text(&o));
    let after = task_files(&dir);
    assert_eq!(after.len(), total);
    for (name, bytes) in &before {
        // ... byte for byte, worker (pid) included: the file was not rewritten.
        assert_eq!(after.get(name), Some(bytes), "{name} was run again");
    }
    // And the located values are those of the uninterrupted locate, bit for bit.
    assert_eq!(std::fs::read(dir.join("locate.csv")).unwrap(), want);
}

/// Bad targets are input errors (exit 2) naming what is wrong, before anything runs.
#[test]
fn bad_targets_are_rejected_before_any_task_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let out = tmp.path().join("out");
    let mut c = granchain();
    let o = c
        .args(["sweep", "locate", spec.to_str().unwrap(), "--out"])
        .arg(&out)
        .args([
            "--observable",
            "arrival_time_61",
            "--find",
            "max",
            "--tol",
            "1e-3",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains(
            "arrival_time_61: not among the spec's observables; did you mean `arrival_time_60`?"
        ),
        "{}",
        text(&o)
    );
    let o = granchain()
        .args(["sweep", "locate", spec.to_str().unwrap(), "--out"])
        .arg(&out)
        .args([
            "--observable",
            "arrival_time_60",
            "--find",
            "top",
            "--tol",
            "1e-3",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("--find top: must be max, min or level=VALUE"),
        "{}",
        text(&o)
    );
    assert!(task_files(&out).is_empty());
}

/// The report's "Beyond the paper's grid" section takes its numbers from the committed located
/// data: re-derive the gamma of the largest arrival time at bead 200 (value and uncertainty)
/// from reports/huang2014/beyond/travel-time/locate.csv and find it in report.md.
#[test]
fn report_section_numbers_come_from_the_committed_locate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let csv = std::fs::read_to_string(root.join("reports/huang2014/beyond/travel-time/locate.csv"))
        .unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|c| *c == n).unwrap();
    let (obs, kind, x, u) = (col("observable"), col("kind"), col("x"), col("uncertainty"));
    let row: Vec<&str> = lines
        .map(|l| l.split(',').collect::<Vec<&str>>())
        .find(|r| r[obs] == "arrival_time_200" && r[kind] == "maximum")
        .expect("a located maximum of arrival_time_200");
    let x: f64 = row[x].parse().unwrap();
    let u: f64 = row[u].parse().unwrap();
    // Two significant digits of the uncertainty, the value to the same decimal.
    let d = (1.0 - u.log10().floor()) as usize;
    let cell = format!("| 200 | arrival (first peak) | {x:.d$} ± {u:.d$} | maximum |");
    let report = std::fs::read_to_string(root.join("reports/huang2014/report.md")).unwrap();
    assert!(report.contains(&cell), "report.md lacks `{cell}`");
    // And it is located: inside the paper's grid step around 0.6, to better than 1e-3.
    assert!((x - 0.6).abs() < 0.05 && u <= 1.1e-3, "{x} ± {u}");
}
