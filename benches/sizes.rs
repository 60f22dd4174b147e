//! Per-bead cost against chain length, timed in alternation (benches/README.md, "No cliff").
//!
//! `cargo bench --bench sizes [-- ROUNDS]`: the kernel bench's closed chains at N = 256, 1000,
//! 1024, 4000, 4096, 4104, 8192 (the range the kernels' targets are set for) and every
//! fixed-step method (and the force kernel), each timed in
//! short bursts of about 200,000 bead-steps, the sizes and methods taken in turn, ROUNDS
//! times (default 600); each cell is the fastest burst. Prints ns per bead per evaluation and
//! the power-of-two sizes against their neighbours: `1024 / 1000` and `4096 / min(4000, 4104)`;
//! the square-root bound (the kernel bench's `bound/sqrt`) is one more case in the same turns,
//! and every cell gives its ratio to it.
//!
//! Why not criterion: a layout cliff is a ratio between neighbouring sizes, and on a shared or
//! virtual machine a slow spell (another tenant on the core's sibling, the hypervisor) lasts
//! seconds, so sizes benchmarked one after the other can differ by 1.3x and more for no reason
//! of their own (criterion's fastest sample is taken within one size's few seconds). Taken in
//! turn, every size sees the same spells, and the fastest burst of each is what the core does
//! undisturbed. Runs at the SIMD level `GRANCHAIN_SIMD` allows, which it prints.

use granchain::chain::Chain;
use granchain::integrators::{Counters, Integrator, Settings, METHODS};
use granchain::state::State;
use std::hint::black_box;
use std::time::Instant;

// The force-loop half of the bound is the kernel bench's alone.
#[allow(dead_code)]
#[path = "common/bound.rs"]
mod bound;

/// The power-of-two sizes and their neighbours, from 256 to 8192 beads.
const SIZES: [usize; 7] = [256, 1000, 1024, 4000, 4096, 4104, 8192];
/// Bead-steps per burst: long enough for the clock (tens of microseconds), short enough that
/// many bursts of every size fall in each quiet spell.
const BURST: usize = 200_000;

#[path = "common/closed_chain.rs"]
mod closed_chain;
use closed_chain::closed_chain;

/// One timed case: a method (or the force kernel, `method == None`) at one size.
struct Case {
    name: &'static str,
    evals: u32,
    n: usize,
    chain: Chain,
    method: Option<Box<dyn Integrator>>,
    cur: State,
    next: State,
    /// Fastest burst so far, seconds per bead-step.
    best: f64,
}

impl Case {
    fn burst(&mut self, counters: &mut Counters) {
        let reps = (BURST / self.n).max(1);
        let t = Instant::now();
        for _ in 0..reps {
            match &mut self.method {
                Some(m) => {
                    m.step(
                        &self.chain,
                        &self.cur,
                        &mut self.next,
                        f64::INFINITY,
                        counters,
                    )
                    .unwrap();
                    std::mem::swap(&mut self.cur, &mut self.next);
                }
                None => self
                    .chain
                    .accelerations(black_box(&self.cur.x), black_box(&mut self.next.a)),
            }
        }
        let per = t.elapsed().as_secs_f64() / (reps * self.n) as f64;
        self.best = self.best.min(per);
    }

    /// Fastest burst, ns per bead per evaluation.
    fn ns(&self) -> f64 {
        self.best * 1e9 / f64::from(self.evals)
    }
}

fn main() {
    let rounds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(600);
    let settings = Settings {
        dt: 1e-9,
        rtol: 1e-8,
        atol: None,
    };
    let mut cases = Vec::new();
    let methods = METHODS
        .iter()
        .filter(|m| !m.info.adaptive && !m.info.implicit);
    for (name, evals, entry) in std::iter::once(("force", 1, None))
        .chain(methods.map(|m| (m.info.name, m.info.evals_per_step, Some(m))))
    {
        for n in SIZES {
            let (chain, s0) = closed_chain(n);
            let method = entry.map(|e| {
                let mut m = (e.make)(&settings);
                m.start(&chain, &s0).unwrap();
                m
            });
            cases.push(Case {
                name,
                evals,
                n,
                chain,
                method,
                cur: s0.clone(),
                next: s0,
                best: f64::INFINITY,
            });
        }
    }
    let level = granchain::simd::level();
    let sqrts = bound::sqrts_per_iter(level) as usize;
    // The bound's burst: about BURST square roots.
    let calls = (BURST / sqrts).max(1);
    let mut sqrt_best = f64::INFINITY;
    let mut counters = Counters::default();
    for _ in 0..rounds {
        let t = Instant::now();
        for _ in 0..calls {
            black_box(bound::sqrt_chains(level, black_box(1.1)));
        }
        let per = t.elapsed().as_secs_f64() / (calls * sqrts) as f64;
        sqrt_best = sqrt_best.min(per);
        for c in &mut cases {
            c.burst(&mut counters);
        }
    }
    let bound_ns = sqrt_best * 1e9;
    println!(
        "SIMD level {}; {rounds} rounds; bound {bound_ns:.3} ns per sqrt; the fastest burst \
         of each, ns per bead per evaluation (ratio to the bound)",
        level.name()
    );
    let head: Vec<String> = SIZES.iter().map(|n| format!("N = {n}")).collect();
    println!(
        "| | {} | 1024 / 1000 | 4096 / neighbours |",
        head.join(" | ")
    );
    println!("|---|{}---|---|", "---|".repeat(SIZES.len()));
    let at = |n: usize| SIZES.iter().position(|&m| m == n).expect("a size of SIZES");
    for row in cases.chunks(SIZES.len()) {
        let ns: Vec<f64> = row.iter().map(Case::ns).collect();
        let cells: Vec<String> = ns
            .iter()
            .map(|v| format!("{v:.3} ({:.2}x)", v / bound_ns))
            .collect();
        println!(
            "| {} | {} | {:.3} | {:.3} |",
            row[0].name,
            cells.join(" | "),
            ns[at(1024)] / ns[at(1000)],
            ns[at(4096)] / ns[at(4000)].min(ns[at(4104)])
        );
    }
}
