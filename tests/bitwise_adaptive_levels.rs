//! The adaptive pairs' sweeps (stage positions, error norm, dense output) are compiled for the
//! SIMD level the process runs at, which `GRANCHAIN_SIMD` caps once per process; the level
//! must not change a bit. So each pair, with and without release landing, runs the paper
//! chain as a user would, once at every level the CPU has, and every CSV it writes (the peak
//! table of every bead, from the dense-output points; the velocity series; the snapshots)
//! and the counters, invariants and peaks of summary.json must be byte for byte the same.

use granchain::simd::Level;
use std::path::Path;
use std::process::Command;

const METHODS: [&str; 5] = [
    "rkn64",
    "dopri5",
    "dop853",
    "dopri5-release",
    "dop853-release",
];

fn run(cfg: &Path, method: &str, level: &str, out: &Path) {
    let r = Command::new(env!("CARGO_BIN_EXE_granchain"))
        .env("GRANCHAIN_SIMD", level)
        .args(["run", cfg.to_str().unwrap(), "--method", method])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "{method} at {level}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
}

/// What of a run must not depend on the level: every CSV, and summary.json without its wall
/// times.
fn results(dir: &Path) -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    files.sort();
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let stats = summary["stats"]
        .as_object_mut()
        .expect("summary.json has stats");
    for wall in ["wall_seconds", "particle_steps_per_second"] {
        assert!(
            stats.remove(wall).is_some(),
            "summary.json stats has {wall}"
        );
    }
    for key in ["stats", "end_time", "energy", "momentum", "peaks"] {
        files.push((key.to_string(), summary[key].to_string()));
    }
    files
}

#[test]
fn every_simd_level_gives_the_adaptive_pairs_the_same_bits() {
    let levels: Vec<&str> = Level::supported().iter().map(|l| l.name()).collect();
    assert!(
        levels.contains(&"portable"),
        "the portable level always runs"
    );
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("chain.toml");
    std::fs::write(
        &cfg,
        "[chain]\nkind = \"alternating\"\ngamma = 0.5\nbeads = 120\n[integrator]\nrtol = 1e-9\n\
         [stop]\npeak_passed_bead = 60\n[observe]\nsnapshot_beads = [30]\nseries_beads = [10, 40]\n\
         series_interval = 1e-6\n",
    )
    .unwrap();
    for method in METHODS {
        let mut reference: Option<(&str, Vec<(String, String)>)> = None;
        for &level in &levels {
            let out = tmp.path().join(format!("{method}-{level}"));
            run(&cfg, method, level, &out);
            let got = results(&out);
            assert!(
                got.len() >= 6,
                "{method}: peaks, series and snapshots written"
            );
            match &reference {
                None => reference = Some((level, got)),
                Some((first, want)) => {
                    for (w, g) in want.iter().zip(&got) {
                        assert!(
                            w == g,
                            "{method}: {} differs between {first} and {level}",
                            w.0
                        );
                    }
                }
            }
        }
    }
}
