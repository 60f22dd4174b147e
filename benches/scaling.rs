//! Time to solution against chain length and distance travelled (benches/README.md).
//!
//! `cargo bench --bench scaling [-- MAX_DISTANCE]`: the bead-100 task's chain (gamma 1, striker
//! 1 m/s) at N = 400, 4000, 40000, 10^6 beads, run until the leading peak passes bead 200,
//! 2000, 20000 (distances up to MAX_DISTANCE, default 2000, and below N), with velocity
//! Verlet and PEFRL at the bead-100 task's settings for relative 1e-6 in the arrival time
//! (`granchain::tasks::BEAD100_SETTINGS`), peaks and invariants observed. Prints one markdown
//! row per run, then the memory per bead from the peak resident set of this process.
//!
//! The explicit methods sweep only the active region (the beads the pulse has set in motion),
//! so the cost grows with the distance travelled and not with N.

use granchain::state::State;
use std::time::Instant;

/// Peak resident set of this process, bytes (Linux; 0 elsewhere).
fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

fn main() {
    // `cargo bench` passes `--bench`; the first number is the largest distance.
    let max_distance: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2000);
    let settings = granchain::tasks::BEAD100_SETTINGS;
    let methods = ["velocity-verlet", "pefrl"];
    println!(
        "SIMD level {}; settings of the bead-100 task (relative 1e-6 in the arrival time there)",
        granchain::simd::level().name()
    );
    println!("| N | to bead | method | dt | steps | force evaluations | wall s | ns per eval per active bead |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut rss = Vec::new();
    for n in [400usize, 4000, 40_000, 1_000_000] {
        for d in [200usize, 2000, 20_000] {
            if d >= n || d > max_distance {
                continue;
            }
            for m in methods {
                let &(_, dt, rtol) = settings.iter().find(|s| s.0 == m).expect("task setting");
                let mut cfg = granchain::tasks::bead100_config(m, dt, rtol);
                cfg.chain.beads = n;
                cfg.stop.peak_passed_bead = Some(d);
                let r = cfg.resolve().expect("config");
                let mut method = (r.method.make)(&r.settings);
                let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
                let t = Instant::now();
                let out =
                    granchain::run::run(&r.chain, s0, method.as_mut(), r.stop, &r.observe, None)
                        .expect("run");
                let wall = t.elapsed().as_secs_f64();
                let c = out.stats.counters;
                // The active region grows about linearly to the front at bead ~d (plus the
                // precursor), so on average about d/2 beads are swept per evaluation.
                let per = wall * 1e9 / (c.force_evaluations as f64 * (d as f64 / 2.0));
                println!(
                    "| {n} | {d} | {m} | {dt:e} | {} | {} | {wall:.3} | {per:.2} |",
                    c.steps, c.force_evaluations
                );
            }
        }
        rss.push((n, peak_rss()));
    }
    println!();
    println!("| N | peak resident set (MB) |");
    println!("|---|---|");
    for (n, b) in &rss {
        println!("| {n} | {:.1} |", *b as f64 / 1e6);
    }
    if let (Some(&(n0, b0)), Some(&(n1, b1))) = (rss.get(rss.len().saturating_sub(2)), rss.last()) {
        if n1 > n0 && b1 > b0 {
            println!(
                "memory per bead (from N = {n0} to {n1}): {:.0} bytes",
                (b1 - b0) as f64 / (n1 - n0) as f64
            );
        }
    }
}
