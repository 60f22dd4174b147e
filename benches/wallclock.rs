//! Adaptive against fixed step in wall time, at one accuracy (benches/README.md).
//!
//! `cargo bench --bench wallclock [-- TOL]`: the paper chain (N 400, striker 1 m/s) at
//! gamma = 1 and 0.5, run until the leading peak passes bead 200; the observable is the arrival
//! time at bead 200, against a reference from rk4 at dt 1e-8 (checked against dt 2e-8). For
//! each method, a grid of settings (dt in steps of 2^(1/4), rtol in steps of 10^(1/4)); the
//! cheapest setting whose relative error is within TOL (default 1e-8) *and stays within it at
//! the next two finer settings* (the arrival error of a non-smooth run is not monotone in the
//! setting, and one lucky cancellation must not pick the winner). Wall time: the fastest of
//! seven runs of `granchain::run::run`, peaks and invariants observed, as the command line runs
//! it, taken in rounds over every method and gamma so that a slow spell of the machine (on a
//! shared or virtual machine they last seconds) falls on all of them alike rather than on one.
//! Prints one markdown row per method and gamma, then the best fixed-step and the best
//! adaptive method of each gamma.

use granchain::measure::arrival_time;
use granchain::state::State;
use std::time::Instant;

const BEAD: usize = 200;
/// Timed runs of each method's setting (module docs).
const ROUNDS: usize = 7;

/// One run: (arrival time at BEAD, force evaluations, steps, rejected steps, wall seconds).
fn run(method: &str, gamma: f64, dt: f64, rtol: f64) -> (f64, u64, u64, u64, f64) {
    let mut cfg = granchain::tasks::bead100_config(method, dt, rtol);
    cfg.chain.kind = granchain::config::ChainKind::Alternating { gamma };
    cfg.chain.beads = 400;
    cfg.stop.peak_passed_bead = Some(BEAD);
    let r = cfg.resolve().expect("config");
    let mut m = (r.method.make)(&r.settings);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    let t = Instant::now();
    let out = granchain::run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None).expect("run");
    let wall = t.elapsed().as_secs_f64();
    let c = out.stats.counters;
    (
        arrival_time(&out, BEAD),
        c.force_evaluations,
        c.steps,
        c.rejected_steps,
        wall,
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
    let mut rows = Vec::new();
    for gamma in [1.0, 0.5] {
        let reference = run("rk4", gamma, 1e-8, 0.0).0;
        let check = run("rk4", gamma, 2e-8, 0.0).0;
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
                let r = run(m, gamma, dt, rtol);
                let err = ((r.0 - reference) / reference).abs();
                results.push((dt, rtol, err, r));
                let k = results.len();
                if k >= 3 && results[k - 3..].iter().all(|x| x.2 <= tol) {
                    found = Some(results[k - 3]);
                    break;
                }
            }
            rows.push((
                gamma,
                m,
                found.map(|(dt, rtol, err, r)| (dt, rtol, err, r, f64::INFINITY)),
            ));
        }
    }
    for _ in 0..ROUNDS {
        for (gamma, m, found) in rows.iter_mut() {
            if let Some((dt, rtol, _, _, wall)) = found {
                *wall = wall.min(run(m, *gamma, *dt, *rtol).4);
            }
        }
    }
    let mut best: Vec<(f64, bool, &str, f64)> = Vec::new();
    for (gamma, m, found) in &rows {
        match found {
            Some((dt, rtol, err, (_, evals, steps, rejected, _), wall)) => {
                let setting = if *rtol > 0.0 {
                    format!("rtol {rtol:.2e}")
                } else {
                    format!("dt {dt:.2e}")
                };
                println!(
                    "| {gamma} | {m} | {setting} | {err:.1e} | {evals} | {steps} ({rejected}) | {:.2} | {:.3} |",
                    wall * 1e3,
                    wall * 1e6 / *evals as f64
                );
                let is_adaptive = adaptive.contains(m);
                match best
                    .iter_mut()
                    .find(|b| b.0 == *gamma && b.1 == is_adaptive)
                {
                    Some(b) if b.3 <= *wall => {}
                    Some(b) => *b = (*gamma, is_adaptive, m, *wall),
                    None => best.push((*gamma, is_adaptive, m, *wall)),
                }
            }
            None => println!("| {gamma} | {m} | not reached on the grid | | | | | |"),
        }
    }
    for gamma in [1.0, 0.5] {
        let pick = |a: bool| best.iter().find(|b| b.0 == gamma && b.1 == a);
        if let (Some(f), Some(a)) = (pick(false), pick(true)) {
            println!(
                "gamma {gamma}: best fixed-step {} {:.2} ms, best adaptive {} {:.2} ms ({:.2}x)",
                f.2,
                f.3 * 1e3,
                a.2,
                a.3 * 1e3,
                a.3 / f.3
            );
        }
    }
}
