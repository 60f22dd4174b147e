//! A full disk, for real: a small tmpfs mounted for the test. Every writer fails with exit 1,
//! a message naming the file and the bytes, and leaves every file under its final name
//! complete (old or new, never partial) and no temporary file behind; a sweep re-run after
//! space is freed runs only the tasks without a result and collects the same bytes as a run
//! that never saw a full disk.
//!
//! Mounting needs root (CI runs as root). Where it is not allowed the tests are skipped with a
//! message, unless `GRANCHAIN_REQUIRE_TMPFS` or `CI` is set (.ci/run sets the first): then the
//! skip is a failure.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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

/// A tmpfs mounted on a temporary directory, unmounted on drop.
struct Tmpfs {
    dir: tempfile::TempDir,
}

impl Tmpfs {
    /// `None` (after printing why) where mounting is not allowed and not required.
    fn mount(test: &str, size: &str) -> Option<Tmpfs> {
        let dir = tempfile::tempdir().unwrap();
        let o = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .output();
        match o {
            Ok(o) if o.status.success() => Some(Tmpfs { dir }),
            other => {
                let why = match other {
                    Ok(o) => text(&o).trim().to_string(),
                    Err(e) => e.to_string(),
                };
                let required = std::env::var_os("GRANCHAIN_REQUIRE_TMPFS").is_some()
                    || std::env::var_os("CI").is_some();
                assert!(
                    !required,
                    "{test}: a tmpfs is required here (GRANCHAIN_REQUIRE_TMPFS or CI is set) but mounting failed: {why}"
                );
                eprintln!(
                    "SKIPPED {test}: cannot mount a tmpfs ({why}); run the tests as root to test a full disk"
                );
                None
            }
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn resize(&self, size: &str) {
        let st = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(self.path())
            .status()
            .unwrap();
        assert!(st.success(), "remount to {size}");
    }

    /// Fill the free space with a file; returns its path (remove it to free the space).
    fn fill(&self) -> PathBuf {
        use std::io::Write;
        let p = self.path().join("filler");
        let mut f = std::fs::File::create(&p).unwrap();
        let block = vec![0u8; 4096];
        while f.write_all(&block).is_ok() {}
        let _ = f.sync_all();
        p
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

/// Every entry of `dir` (temporary dot-files included) with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return BTreeMap::new();
    };
    rd.map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            (
                e.file_name().into_string().unwrap(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// A 200-bead run with a velocity series every microsecond to bead 150: about 1.3 MB of
/// results, five times a 256 KiB disk.
const RUN: &str = "[chain]\nbeads = 200\n[stop]\npeak_passed_bead = 150\n[observe]\n\
    series_beads = [1, 2, 3, 4]\nseries_interval = 1e-6\nsnapshot_beads = [50, 100]\n";

fn run(cfg: &Path, out: &Path, extra: &[&str]) -> Output {
    granchain()
        .args(["run", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap()
}

fn assert_disk_full_message(o: &Output, path_part: &str) {
    let e = text(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "a full disk is a run failure: {e}"
    );
    assert!(e.contains("No space left on device"), "{e}");
    assert!(e.contains(path_part), "the message names {path_part}: {e}");
    assert!(e.contains("bytes"), "the message says how many bytes: {e}");
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn run_results_on_a_full_disk_are_complete_old_or_complete_new() {
    let Some(fs) = Tmpfs::mount(
        "run_results_on_a_full_disk_are_complete_old_or_complete_new",
        "256k",
    ) else {
        return;
    };
    let work = tempfile::tempdir().unwrap();
    let cfg = work.path().join("c.toml");
    std::fs::write(&cfg, RUN).unwrap();

    // A new directory: the results do not fit; nothing is left under any name.
    let new = fs.path().join("new");
    let o = run(&cfg, &new, &[]);
    assert_disk_full_message(&o, &new.display().to_string());
    assert!(
        contents(&new).is_empty(),
        "a failed write leaves no file, not even a temporary one: {:?}",
        contents(&new).keys().collect::<Vec<_>>()
    );

    // Complete and old: a finished run, then --overwrite with another gamma on a full disk.
    fs.resize("16m");
    let _ = std::fs::remove_dir_all(&new);
    let old_dir = fs.path().join("old");
    let o = run(&cfg, &old_dir, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let old = contents(&old_dir);
    assert!(old.contains_key("summary.json") && old.contains_key("series.csv"));
    let filler = fs.fill();
    let o = run(&cfg, &old_dir, &["--overwrite", "--set", "chain.gamma=0.6"]);
    assert_disk_full_message(&o, &old_dir.display().to_string());
    assert_eq!(
        contents(&old_dir),
        old,
        "after a failed overwrite every file is the complete old one, and no temporary is left"
    );

    // Complete and new once there is space again.
    std::fs::remove_file(filler).unwrap();
    let o = run(&cfg, &old_dir, &["--overwrite", "--set", "chain.gamma=0.6"]);
    assert!(o.status.success(), "{}", text(&o));
    let now = contents(&old_dir);
    assert_eq!(
        now.keys().collect::<Vec<_>>(),
        old.keys().collect::<Vec<_>>()
    );
    assert_ne!(
        now["peaks.csv"], old["peaks.csv"],
        "gamma 0.6 has other peaks"
    );
}

/// A sweep of `n` small tasks (gamma axis on an 80-bead chain, a few ms each).
fn spec(dir: &Path, n: usize) -> PathBuf {
    let p = dir.join("spec.toml");
    std::fs::write(
        &p,
        format!(
            "[base]\ninline = {{ chain = {{ beads = 80 }}, integrator = {{ dt = 5e-8 }}, stop = {{ peak_passed_bead = 70 }} }}\n\
             [[axis]]\nkey = \"chain.gamma\"\nstart = 0.2\nstep = 0.02\nstop = {}\n\
             [observables]\npeak_times = [60]\nmax_velocities = [11, 61]\nattenuation = [[11, 61]]\n",
            0.2 + 0.02 * (n as f64 - 1.0)
        ),
    )
    .unwrap();
    p
}

fn sweep(args: &[&str]) -> Output {
    granchain().arg("sweep").args(args).output().unwrap()
}

#[test]
fn sweep_on_a_full_disk_resumes_without_running_a_task_twice() {
    let Some(fs) = Tmpfs::mount(
        "sweep_on_a_full_disk_resumes_without_running_a_task_twice",
        "64k",
    ) else {
        return;
    };
    let n = 30;
    let work = tempfile::tempdir().unwrap();
    let spec = spec(work.path(), n);
    let s = spec.to_str().unwrap();
    let reference = work.path().join("reference");
    let o = sweep(&[
        "run",
        s,
        "--out",
        reference.to_str().unwrap(),
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", text(&o));

    // 64 KiB hold the manifest and some of the 30 task files (a page each), not all.
    let dir = fs.path().join("sweep");
    let d = dir.to_str().unwrap();
    let o = sweep(&["run", s, "--out", d, "--jobs", "2"]);
    assert_disk_full_message(&o, "tasks/000");
    let tasks = dir.join("tasks");
    let before = contents(&tasks);
    assert!(
        !before.is_empty() && before.len() < n,
        "the premise: the disk filled part-way through the sweep ({} of {n} results written)",
        before.len()
    );
    assert!(
        before.keys().all(|k| !k.starts_with('.')),
        "no temporary file is left: {:?}",
        before.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &before {
        let v: serde_json::Value = serde_json::from_slice(bytes)
            .unwrap_or_else(|e| panic!("{name} is not a complete result: {e}"));
        assert_eq!(v["ok"], true, "{name}");
    }

    // Space freed: the re-run runs exactly the tasks without a result.
    fs.resize("16m");
    let o = sweep(&["run", s, "--out", d, "--jobs", "2"]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let k = before.len();
    assert!(
        out.contains(&format!("ran {}, skipped {k} already done", n - k)),
        "{out}"
    );
    let after = contents(&tasks);
    assert_eq!(after.len(), n);
    for (name, bytes) in &before {
        assert_eq!(&after[name], bytes, "{name} was run again");
    }
    for f in ["sweep.csv", "sweep.npy"] {
        assert_eq!(
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(reference.join(f)).unwrap(),
            "{f} differs from the sweep that never saw a full disk"
        );
    }

    // Collecting on a full disk: exit 1 naming the table, the old table complete.
    let csv = std::fs::read(dir.join("sweep.csv")).unwrap();
    std::fs::remove_file(dir.join("sweep.npy")).unwrap();
    let filler = fs.fill();
    let o = sweep(&["collect", d]);
    assert_disk_full_message(&o, "sweep.");
    assert_eq!(std::fs::read(dir.join("sweep.csv")).unwrap(), csv);
    assert!(contents(&dir).keys().all(|k| !k.starts_with('.')));
    std::fs::remove_file(filler).unwrap();
    let o = sweep(&["collect", d]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read(dir.join("sweep.npy")).unwrap(),
        std::fs::read(reference.join("sweep.npy")).unwrap()
    );
}

/// Copies of the three regression cases (stored references), shortened: `beads` beads, peaks
/// up to bead `to` (60 / 30: references of ~3 kB, one page each; 120 / 100: ~7 kB, two).
fn regression_cases(dir: &Path, beads: usize, to: usize) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases");
    for c in [
        "regression-paper-chain",
        "regression-paper-chain-gamma0.1",
        "regression-paper-chain-gamma1",
    ] {
        let t = std::fs::read_to_string(root.join(format!("{c}.toml"))).unwrap();
        let t = t
            .replace("beads = 400", &format!("beads = {beads}"))
            .replace(
                "peak_passed_bead = 200",
                &format!("peak_passed_bead = {to}"),
            )
            .replace("to_bead = 200", &format!("to_bead = {to}"));
        std::fs::write(dir.join(format!("{c}.toml")), t).unwrap();
    }
    dir.to_path_buf()
}

fn bless(cases: &Path, references: &Path, reports: &Path) -> Output {
    granchain()
        .args(["validate", "--bless", "--cases", cases.to_str().unwrap()])
        .args(["--references", references.to_str().unwrap()])
        .args(["--reports", reports.to_str().unwrap()])
        .output()
        .unwrap()
}

/// A reference's bytes without its `date` line (a bless after midnight is otherwise equal).
fn undated(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec())
        .unwrap()
        .lines()
        .filter(|l| !l.trim_start().starts_with("\"date\""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `validate --bless` rewriting stored references on a disk with room for one of them: exit
/// 1 naming the reference that did not fit and the ones rewritten before it; each reference
/// is the complete old or the complete new file, no temporary is left; after space is freed
/// the same command writes what a bless on a roomy disk writes.
#[test]
fn bless_on_a_full_disk_leaves_each_reference_complete_old_or_new() {
    let Some(fs) = Tmpfs::mount(
        "bless_on_a_full_disk_leaves_each_reference_complete_old_or_new",
        "256k",
    ) else {
        return;
    };
    let work = tempfile::tempdir().unwrap();
    let old_cases = regression_cases(&work.path().join("old"), 60, 30);
    let new_cases = regression_cases(&work.path().join("new"), 120, 100);
    let reports = work.path().join("reports");

    // What a bless on a roomy disk writes: the old references, then the new over them.
    let roomy = work.path().join("roomy");
    let o = bless(&old_cases, &roomy, &reports);
    assert!(o.status.success(), "{}", text(&o));
    let o = bless(&new_cases, &roomy, &reports);
    assert!(o.status.success(), "{}", text(&o));
    let expected = contents(&roomy);
    assert_eq!(expected.len(), 3);

    let refs = fs.path().join("reference");
    let o = bless(&old_cases, &refs, &reports);
    assert!(o.status.success(), "{}", text(&o));
    let old = contents(&refs);
    for (name, bytes) in &old {
        assert!(
            bytes.len() <= 4096 && expected[name].len() > 4096,
            "{name}: the premise: an old reference takes one page, a new one two"
        );
    }

    // Two free pages: the first new reference fits (and frees its old page), the second not.
    let filler = fs.fill();
    let f = std::fs::File::options().write(true).open(&filler).unwrap();
    let len = f.metadata().unwrap().len();
    f.set_len(len - 2 * 4096).unwrap();
    drop(f);
    let o = bless(&new_cases, &refs, &reports);
    assert_disk_full_message(&o, &refs.display().to_string());
    let now = contents(&refs);
    assert_eq!(
        now.keys().collect::<Vec<_>>(),
        old.keys().collect::<Vec<_>>(),
        "no temporary file is left, no reference is lost"
    );
    let mut rewritten = Vec::new();
    for (name, bytes) in &now {
        if undated(bytes) == undated(&expected[name]) {
            rewritten.push(refs.join(name).display().to_string());
        } else {
            assert_eq!(
                bytes, &old[name],
                "{name} is neither the old nor the new reference"
            );
        }
    }
    assert_eq!(rewritten.len(), 1, "the premise: one of the three fitted");
    let e = text(&o);
    assert!(
        e.contains(&format!(
            "stored references rewritten before: {}",
            rewritten[0]
        )),
        "the message says which reference was rewritten: {e}"
    );

    // Space freed: the same command finishes the bless.
    std::fs::remove_file(filler).unwrap();
    let o = bless(&new_cases, &refs, &reports);
    assert!(o.status.success(), "{}", text(&o));
    let now = contents(&refs);
    assert_eq!(now.len(), 3);
    for (name, bytes) in &now {
        assert_eq!(undated(bytes), undated(&expected[name]), "{name}");
    }
}

fn report_sweep(dir: &Path, y: &str, out: &Path) -> Output {
    granchain()
        .args([
            "report",
            "sweep",
            dir.to_str().unwrap(),
            "--x",
            "chain.gamma",
        ])
        .args(["--y", y, "--name", "figure", "--title", "gamma sweep"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap()
}

/// Free `pages` pages of the file `fill` wrote (a tmpfs allocates whole pages).
fn free_pages(filler: &Path, pages: u64) {
    let f = std::fs::File::options().write(true).open(filler).unwrap();
    let len = f.metadata().unwrap().len();
    f.set_len(len.saturating_sub(pages * 4096)).unwrap();
}

/// `report sweep` redrawing a figure (SVG + PNG) on a full disk, then on a disk with room for
/// the SVG only: exit 1 naming the file and the bytes, each file the complete old or the
/// complete new figure, no temporary left; once space is freed the same command draws what it
/// draws on a roomy disk, byte for byte.
#[test]
fn report_on_a_full_disk_leaves_each_figure_file_complete_old_or_new() {
    let Some(fs) = Tmpfs::mount(
        "report_on_a_full_disk_leaves_each_figure_file_complete_old_or_new",
        "16m",
    ) else {
        return;
    };
    let work = tempfile::tempdir().unwrap();
    let spec = spec(work.path(), 3);
    let dir = fs.path().join("sweep");
    let o = sweep(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let plots = dir.join("plots");
    let (old_y, new_y) = ("max_velocity_11", "attenuation_11_61");

    // The new figure as a roomy disk draws it.
    let roomy = work.path().join("plots");
    let o = report_sweep(&dir, new_y, &roomy);
    assert!(o.status.success(), "{}", text(&o));
    let expected = contents(&roomy);
    let o = report_sweep(&dir, old_y, &plots);
    assert!(o.status.success(), "{}", text(&o));
    let old = contents(&plots);
    assert_eq!(
        old.keys().collect::<Vec<_>>(),
        ["figure.png", "figure.svg"],
        "{:?}",
        old.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &old {
        assert_ne!(bytes, &expected[name], "the premise: {name} changes with y");
    }

    // No room at all: the SVG does not fit; both files are the old ones.
    let filler = fs.fill();
    let o = report_sweep(&dir, new_y, &plots);
    assert_disk_full_message(&o, &plots.join("figure.svg").display().to_string());
    assert_eq!(
        contents(&plots),
        old,
        "a failed report changed a file or left a temporary"
    );

    // Room for the new SVG (and a page), not for the PNG: the SVG is the new one, the PNG
    // the old one, and the message names the PNG.
    let svg_pages = expected["figure.svg"].len().div_ceil(4096) as u64;
    assert!(
        expected["figure.png"].len() as u64 > 4096 * (2 * svg_pages + 2),
        "the premise: the PNG needs more than the room left once the SVG is written"
    );
    free_pages(&filler, svg_pages + 1);
    let o = report_sweep(&dir, new_y, &plots);
    assert_disk_full_message(&o, &plots.join("figure.png").display().to_string());
    let now = contents(&plots);
    assert_eq!(
        now.len(),
        2,
        "a temporary is left: {:?}",
        now.keys().collect::<Vec<_>>()
    );
    assert_eq!(
        now["figure.svg"], expected["figure.svg"],
        "the SVG is the new one"
    );
    assert_eq!(
        now["figure.png"], old["figure.png"],
        "the PNG is the old one"
    );

    // Space freed: the same command draws the figure a roomy disk draws.
    std::fs::remove_file(filler).unwrap();
    let o = report_sweep(&dir, new_y, &plots);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(contents(&plots), expected);
}

/// `report study` redrawing a study directory's figure and table on a full disk: exit 1 (a
/// failure of the run, not bad input) naming the file and the bytes, every file as it was and
/// no temporary left; after space is freed the same command writes what it writes on a roomy
/// disk.
#[test]
fn report_study_on_a_full_disk_exits_1_and_leaves_the_directory_as_it_was() {
    let Some(fs) = Tmpfs::mount(
        "report_study_on_a_full_disk_exits_1_and_leaves_the_directory_as_it_was",
        "16m",
    ) else {
        return;
    };
    let work = tempfile::tempdir().unwrap();
    let cfg = work.path().join("small.toml");
    std::fs::write(&cfg, "[chain]\nbeads = 40\n[stop]\npeak_passed_bead = 30\n").unwrap();
    // A small study (two methods, four settings each, a coarse reference): well under 1 s.
    let study = |out: &Path| {
        let o = granchain()
            .args([
                "study",
                cfg.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .args(["--methods", "velocity-verlet,rk4", "--max-points", "4"])
            .args(["--ref-levels", "4", "--ref-tol", "1e-6"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
    };
    let redraw = |dir: &Path| {
        granchain()
            .args(["report", "study", dir.to_str().unwrap(), "--title", "small"])
            .output()
            .unwrap()
    };
    // One study (its CPU times are measured, so a second study would draw another figure),
    // redrawn on the tmpfs and, as copied, on a roomy disk.
    let dir = fs.path().join("study");
    study(&dir);
    let before = contents(&dir);
    let roomy = work.path().join("study");
    std::fs::create_dir(&roomy).unwrap();
    for (name, bytes) in &before {
        std::fs::write(roomy.join(name), bytes).unwrap();
    }
    let o = redraw(&roomy);
    assert!(o.status.success(), "{}", text(&o));
    let expected = contents(&roomy);
    assert!(expected.contains_key("which_method.md"));

    let filler = fs.fill();
    let o = redraw(&dir);
    assert_disk_full_message(&o, &dir.join("work_precision.svg").display().to_string());
    assert!(
        contents(&dir) == before,
        "a failed redraw changed a file or left a temporary: {:?}",
        contents(&dir).keys().collect::<Vec<_>>()
    );

    std::fs::remove_file(filler).unwrap();
    let o = redraw(&dir);
    assert!(o.status.success(), "{}", text(&o));
    let now = contents(&dir);
    for name in [
        "work_precision.svg",
        "work_precision.png",
        "which_method.md",
    ] {
        assert!(
            now[name] == expected[name],
            "{name} differs from a redraw on a roomy disk"
        );
    }
}

fn reproduce(out: &Path, dt: &str) -> Output {
    granchain()
        .args(["reproduce", "huang2014", "--method", "pefrl", "--dt", dt])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap()
}

/// `reproduce` on a full disk (the paper's study at a coarse pefrl step, 20 files, 3.3 MB):
/// exit 1 naming the file and the bytes; every file of the earlier reproduction complete and
/// old or complete and new, nothing else left (no temporaries); after space is freed the same
/// command finishes and writes what it writes on a roomy disk.
#[test]
fn reproduce_on_a_full_disk_leaves_each_file_complete_old_or_new_and_reruns() {
    let Some(fs) = Tmpfs::mount(
        "reproduce_on_a_full_disk_leaves_each_file_complete_old_or_new_and_reruns",
        "16m",
    ) else {
        return;
    };
    let work = tempfile::tempdir().unwrap();
    // What the new reproduction writes on a roomy disk, and an older one at another step.
    let roomy = work.path().join("roomy");
    let o = reproduce(&roomy, "2e-6");
    assert!(o.status.success(), "{}", text(&o));
    let expected = contents(&roomy);
    let out = fs.path().join("huang2014");
    let o = reproduce(&out, "3e-6");
    assert!(o.status.success(), "{}", text(&o));
    let old = contents(&out);
    assert_eq!(
        old.keys().collect::<Vec<_>>(),
        expected.keys().collect::<Vec<_>>(),
        "the premise: both reproductions write the same files"
    );
    assert!(
        old.iter().filter(|(k, v)| expected[*k] != **v).count() >= 10,
        "the premise: most files change with the step"
    );

    let filler = fs.fill();
    let o = reproduce(&out, "2e-6");
    assert_disk_full_message(&o, &out.display().to_string());
    let now = contents(&out);
    assert_eq!(
        now.keys().collect::<Vec<_>>(),
        old.keys().collect::<Vec<_>>(),
        "a failed reproduction left a temporary or lost a file"
    );
    for (name, bytes) in &now {
        assert!(
            bytes == &old[name] || bytes == &expected[name],
            "{name} is neither the old file nor the new one ({} bytes)",
            bytes.len()
        );
    }

    // Space freed: the same command finishes, with what a roomy disk gets.
    std::fs::remove_file(filler).unwrap();
    let o = reproduce(&out, "2e-6");
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(contents(&out), expected);
}
