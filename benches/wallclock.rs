//! Adaptive against fixed step in wall time, at one accuracy (benches/README.md).
//!
//! `cargo bench --bench wallclock [-- TOL]`: the paper chain (N 400, striker 1 m/s) at
//! gamma = 1 and 0.5, run until the leading peak passes bead 200; the observable is the arrival
//! time at bead 200, against a reference from rk4 at dt 1e-8 (checked against dt 2e-8). For
//! each method, a grid of settings (dt in steps of 2^(1/4), rtol in steps of 10^(1/4)); the
//! cheapest setting whose relative error is within TOL (default 1e-8) *and stays within it at
//! the next two finer settings* (the arrival error of a non-smooth run is not monotone in the
//! setting, and one lucky cancellation must not pick the winner). Wall time: the fastest of
//! five runs of `granchain::run::run`, peaks and invariants observed, as the command line runs
//! it. Prints one markdown row per method and gamma.

use granchain::measure::arrival_time;
use granchain::state::State;
use std::time::Instant;

const BEAD: usize = 200;

/// The fastest of `reps` runs: (arrival time at BEAD, force evaluations, steps, rejected steps, wall seconds).
fn run(method: &str, gamma: f64, dt: f64, rtol: f64, reps: usize) -> (f64, u64, u64, u64, f64) {
    let mut cfg = granchain::tasks::bead100_config(method, dt, rtol);
    cfg.chain.kind = granchain::config::ChainKind::Alternating { gamma };
    cfg.chain.beads = 400;
    cfg.stop.peak_passed_bead = Some(BEAD);
    let r = cfg.resolve().expect("config");
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps {
        let mut m = (r.method.make)(&r.settings);
        let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
        let t = Instant::now();
        let out =
            granchain::run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None).expect("run");
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(out);
    }
    let out = last.expect("ran");
    let c = out.stats.counters;
    (
        arrival_time(&out, BEAD),
        c.force_evaluations,
        c.steps,
        c.rejected_steps,
        best,
    )
}

fn main() {
    let tol: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1e-8);
    let fixed = [
        "pefrl-velocity",
        "rkn4",
        "forest-ruth",
        "pefrl",
        "mclachlan-sb3a",
        "rk4",
    ];
    let adaptive = ["rkn64", "dopri5", "dop853"];
    println!(
        "SIMD level {}; arrival time at bead {BEAD}, relative error <= {tol:e}",
        granchain::simd::level().name()
    );
    println!("| gamma | method | setting | error | force evaluations | steps (rejected) | wall ms | us per evaluation |");
    println!("|---|---|---|---|---|---|---|---|");
    for gamma in [1.0, 0.5] {
        let reference = run("rk4", gamma, 1e-8, 0.0, 1).0;
        let check = run("rk4", gamma, 2e-8, 0.0, 1).0;
        assert!(
            ((check - reference) / reference).abs() < tol / 100.0,
            "reference not converged: {reference} vs {check}"
        );
        let grids: Vec<(&str, Vec<(f64, f64)>)> = fixed
            .iter()
            .map(|&m| {
                let g = (0..16)
                    .map(|k| (4e-6 * 2f64.powf(-k as f64 / 4.0), 0.0))
                    .collect();
                (m, g)
            })
            .chain(adaptive.iter().map(|&m| {
                let g = (0..16)
                    .map(|k| (1e-6, 1e-8 * 10f64.powf(-k as f64 / 4.0)))
                    .collect();
                (m, g)
            }))
            .collect();
        for (m, grid) in grids {
            let mut results = Vec::new();
            let mut found = None;
            for &(dt, rtol) in &grid {
                let r = run(m, gamma, dt, rtol, 5);
                let err = ((r.0 - reference) / reference).abs();
                results.push((dt, rtol, err, r));
                let k = results.len();
                if k >= 3 && results[k - 3..].iter().all(|x| x.2 <= tol) {
                    found = Some(results[k - 3]);
                    break;
                }
            }
            match found {
                Some((dt, rtol, err, (_, evals, steps, rejected, wall))) => {
                    let setting = if rtol > 0.0 {
                        format!("rtol {rtol:.2e}")
                    } else {
                        format!("dt {dt:.2e}")
                    };
                    println!(
                        "| {gamma} | {m} | {setting} | {err:.1e} | {evals} | {steps} ({rejected}) | {:.2} | {:.3} |",
                        wall * 1e3,
                        wall * 1e6 / evals as f64
                    );
                }
                None => println!("| {gamma} | {m} | not reached on the grid | | | | | |"),
            }
        }
    }
}
