//! Criterion benchmarks of the hot loop. Throughput is in beads, so criterion's "elements/s"
//! reads as bead-steps per second and ns/iter divided by N is ns per bead-step.
//! See benches/README.md.

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use granchain::integrators::{Counters, Settings, METHODS};
use granchain::state::State;
use std::hint::black_box;

/// Chain lengths: powers of two and their neighbours (a layout cliff at power-of-two sizes
/// shows as a jump between 1000/1024 and 4000/4096/4104), and one size beyond L2.
const SIZES: [usize; 8] = [64, 256, 1000, 1024, 4000, 4096, 4104, 65536];

#[path = "common/closed_chain.rs"]
mod closed_chain;
use closed_chain::closed_chain;

fn force_kernel(c: &mut Criterion) {
    let mut g = c.benchmark_group("force");
    for n in SIZES {
        let (chain, s) = closed_chain(n);
        let mut a = vec![0.0; n];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| chain.accelerations(black_box(&s.x), black_box(&mut a)))
        });
    }
    g.finish();
}

/// One full step of every fixed-step method, on the closed chain.
fn kernel_steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("kernel");
    for m in METHODS
        .iter()
        .filter(|m| !m.info.adaptive && !m.info.implicit)
    {
        for n in SIZES {
            let (chain, s0) = closed_chain(n);
            let mut method = (m.make)(&Settings {
                dt: 1e-9,
                rtol: 1e-8,
                atol: None,
            });
            method.start(&chain, &s0).unwrap();
            let mut cur = s0.clone();
            let mut next = s0.clone();
            let mut counters = Counters::default();
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(m.info.name, n), &n, |b, _| {
                b.iter(|| {
                    method
                        .step(&chain, &cur, &mut next, f64::INFINITY, &mut counters)
                        .unwrap();
                    std::mem::swap(&mut cur, &mut next);
                })
            });
        }
    }
    g.finish();
}

/// One step of every fixed-step method on the paper chain (gamma 0.5, N 400) mid-run: the
/// state when the leading peak reaches bead 100, so about a quarter of the chain is quiet
/// ahead of the pulse (the active region) and the scattered tail is behind it.
fn mid_run_steps(c: &mut Criterion) {
    let mut cfg = granchain::config::Config::default();
    cfg.stop.peak_passed_bead = Some(100);
    let r = cfg.resolve().unwrap();
    let mut vv = (r.method.make)(&r.settings);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    let mid = granchain::run::run(&r.chain, s0, vv.as_mut(), r.stop, &r.observe, None)
        .unwrap()
        .final_state;
    let n = r.chain.len();
    let mut g = c.benchmark_group("midrun");
    g.throughput(Throughput::Elements(n as u64));
    for m in METHODS
        .iter()
        .filter(|m| !m.info.adaptive && !m.info.implicit)
    {
        let mut method = (m.make)(&Settings {
            dt: 1e-8,
            rtol: 1e-8,
            atol: None,
        });
        method.start(&r.chain, &mid).unwrap();
        let mut cur = mid.clone();
        let mut next = mid.clone();
        let mut counters = Counters::default();
        g.bench_with_input(BenchmarkId::new(m.info.name, n), &n, |b, _| {
            b.iter(|| {
                method
                    .step(&r.chain, &cur, &mut next, f64::INFINITY, &mut counters)
                    .unwrap();
                std::mem::swap(&mut cur, &mut next);
            })
        });
    }
    g.finish();
}

/// End to end: the paper chain (gamma = 0.5, N = 400) until the leading peak passes bead 200
/// with the paper's method, velocity Verlet at dt = 1e-8 s, observers included.
fn end_to_end(c: &mut Criterion) {
    let mut g = c.benchmark_group("e2e");
    g.sample_size(10);
    let r = granchain::config::Config::default().resolve().unwrap();
    g.bench_function("paper-chain/velocity-verlet/1e-8", |b| {
        b.iter(|| {
            let mut m = (r.method.make)(&r.settings);
            let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
            granchain::run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None).unwrap()
        })
    });
    // The bead-100 time-to-solution task: gamma = 1, N = 256, arrival time of
    // the leading peak at bead 100 to relative 1e-6 (reference 7.5823656528 ms, see
    // tests/methods_bead100.rs), peaks and invariants observed. One iteration is one whole run.
    for (method, dt, rtol) in granchain::tasks::BEAD100_SETTINGS {
        let cfg = granchain::tasks::bead100_config(method, dt, rtol);
        let r = cfg.resolve().unwrap();
        let label = if rtol > 0.0 {
            format!("rtol{rtol:e}")
        } else {
            format!("dt{dt:e}")
        };
        g.bench_function(format!("bead100/{method}/{label}"), |b| {
            b.iter(|| {
                let mut m = (r.method.make)(&r.settings);
                let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
                granchain::run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None).unwrap()
            })
        });
    }
    g.finish();
}

/// The square-root bound of the machine the benches run on, at the SIMD level the kernels use
/// (`GRANCHAIN_SIMD` caps both): every Hertz force evaluation needs one correctly rounded
/// `d * sqrt(d)` per contact, and the vector square root is the slowest unit in the loop, so
/// its throughput on positive data is a floor for ns per bead per evaluation.
///
/// - `bound/sqrt`: eight independent chains `y = sqrt(y) + 1` of vectors of the level's width
///   on positive normal numbers (the square root of 0 is cheaper on some CPUs); one iteration
///   is [`bound::SQRT_ROUNDS`] rounds, its throughput is in square roots.
/// - `bound/force-loop/4000`: the bare array loop `F_i = max(u_i - u_{i+1}, 0)^{3/2}` over
///   4000 closed contacts at the same width.
fn bound_group(c: &mut Criterion) {
    let level = granchain::simd::level();
    let mut g = c.benchmark_group("bound");
    g.throughput(Throughput::Elements(bound::sqrts_per_iter(level)));
    g.bench_function("sqrt", |b| {
        b.iter(|| bound::sqrt_chains(level, black_box(1.1)))
    });
    let n = 4000;
    let u: Vec<f64> = (0..n + 1).map(|i| -1.6e-5 * i as f64).collect();
    let mut f = vec![0.0; n];
    g.throughput(Throughput::Elements(n as u64));
    g.bench_with_input(BenchmarkId::new("force-loop", n), &n, |b, _| {
        b.iter(|| bound::force_loop(level, black_box(&u), black_box(&mut f)))
    });
    g.finish();
}

#[path = "common/bound.rs"]
mod bound;

/// After the run: every force and kernel bench measured in this invocation, per bead per
/// evaluation and as a ratio to this run's `bound/sqrt`: criterion's median estimates, and
/// the fastest of criterion's samples. On a shared or virtual machine another tenant's load
/// (an SMT sibling, the hypervisor) slows some samples and not others, so the median moves
/// from run to run while the fastest sample, of the kernel and of the bound alike, is what the
/// core does undisturbed; the two ratios side by side say how much the run was disturbed.
fn print_ratios(started: std::time::SystemTime) {
    use std::path::PathBuf;
    let root = std::env::var_os("CRITERION_HOME")
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("CARGO_TARGET_DIR").map(|d| PathBuf::from(d).join("criterion"))
        })
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/criterion"));
    // Median ns per iteration of `id`, if criterion wrote it during this run.
    let median = |id: &str| -> Option<f64> {
        let p = root.join(id).join("new/estimates.json");
        let fresh = std::fs::metadata(&p).ok()?.modified().ok()? >= started;
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).ok()?).ok()?;
        fresh
            .then(|| v["median"]["point_estimate"].as_f64())
            .flatten()
    };
    // Fastest sample (ns per iteration) of `id`, from criterion's raw samples of this run.
    let fastest = |id: &str| -> Option<f64> {
        let p = root.join(id).join("new/sample.json");
        let fresh = std::fs::metadata(&p).ok()?.modified().ok()? >= started;
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).ok()?).ok()?;
        let (iters, times) = (v["iters"].as_array()?, v["times"].as_array()?);
        let best = iters
            .iter()
            .zip(times)
            .filter_map(|(i, t)| Some(t.as_f64()? / i.as_f64()?))
            .fold(f64::INFINITY, f64::min);
        (fresh && best.is_finite()).then_some(best)
    };
    let level = granchain::simd::level();
    let sqrt_best = fastest("bound/sqrt").map(|t| t / bound::sqrts_per_iter(level) as f64);
    let (sqrt_ns, source) =
        match median("bound/sqrt").map(|t| t / bound::sqrts_per_iter(level) as f64) {
            Some(t) => (t, "bound/sqrt of this run"),
            // Filtered out: time it here (best of 200 iterations) so every run has a ratio.
            None => {
                let best = (0..200)
                    .map(|_| {
                        let t = std::time::Instant::now();
                        black_box(bound::sqrt_chains(level, black_box(1.1)));
                        t.elapsed().as_secs_f64() * 1e9
                    })
                    .fold(f64::INFINITY, f64::min);
                (
                    best / bound::sqrts_per_iter(level) as f64,
                    "timed after the run",
                )
            }
        };
    println!();
    println!(
        "SIMD level {}; bound: {sqrt_ns:.3} ns per sqrt ({source})",
        level.name()
    );
    if let Some(t) = median("bound/force-loop/4000") {
        println!(
            "bound/force-loop/4000: {:.3} ns per contact ({:.2}x)",
            t / 4000.0,
            t / 4000.0 / sqrt_ns
        );
    }
    if let Some(b) = sqrt_best {
        println!("fastest sample of bound/sqrt: {b:.3} ns per sqrt");
    }
    println!("| bench | ns/bead-step | evals | ns/bead/eval | / bound | fastest sample ns/bead/eval | / fastest bound |");
    println!("|---|---|---|---|---|---|---|");
    let row = |id: String, n: usize, evals: u32| {
        if let Some(t) = median(&id) {
            let per = t / n as f64;
            let pe = per / f64::from(evals);
            let best = match (fastest(&id), sqrt_best) {
                (Some(f), Some(b)) => {
                    let fe = f / n as f64 / f64::from(evals);
                    format!("{fe:.3} | {:.2}x", fe / b)
                }
                _ => "- | -".to_string(),
            };
            println!(
                "| {id} | {per:.3} | {evals} | {pe:.3} | {:.2}x | {best} |",
                pe / sqrt_ns
            );
        }
    };
    for n in SIZES {
        row(format!("force/{n}"), n, 1);
    }
    for m in METHODS
        .iter()
        .filter(|m| !m.info.adaptive && !m.info.implicit)
    {
        for n in SIZES {
            row(
                format!("kernel/{}/{n}", m.info.name),
                n,
                m.info.evals_per_step,
            );
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bound_group, force_kernel, kernel_steps, mid_run_steps, end_to_end
}

fn main() {
    // Criterion draws its charts with plotters, which this crate builds with ab_glyph: the
    // font must be registered or chart drawing panics.
    granchain::report::figure::register_font().expect("vendored font");
    let started = std::time::SystemTime::now();
    benches();
    Criterion::default().configure_from_args().final_summary();
    print_ratios(started);
}
