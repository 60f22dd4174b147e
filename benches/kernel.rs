//! Criterion benchmarks of the hot loop. Throughput is in beads, so criterion's "elements/s"
//! reads as bead-steps per second and ns/iter divided by N is ns per bead-step.
//! See benches/README.md.

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use granchain::chain::{Chain, ChainBuilder, Material};
use granchain::integrators::{Counters, Settings, METHODS};
use granchain::state::State;
use std::hint::black_box;

const STEEL: Material = Material {
    youngs_modulus: 193e9,
    poisson_ratio: 0.3,
};
const SIZES: [usize; 4] = [64, 256, 4096, 65536];

/// A chain in which every contact is closed: precompressed by 1000 N, with a small random-like
/// velocity field so that the kernel does real work on every contact.
fn closed_chain(n: usize) -> (Chain, State) {
    let chain = ChainBuilder::alternating(n, 0.5, 0.025, 7900.0, STEEL)
        .precompression(1000.0)
        .build()
        .unwrap();
    let v: Vec<f64> = (0..n)
        .map(|i| 1e-3 * (((i * 7919) % 101) as f64 / 101.0 - 0.5))
        .collect();
    let s = State::at_rest_with_velocities(&chain, v);
    (chain, s)
}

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

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = force_kernel, kernel_steps, mid_run_steps, end_to_end
}

fn main() {
    // Criterion draws its charts with plotters, which this crate builds with ab_glyph: the
    // font must be registered or chart drawing panics.
    granchain::report::figure::register_font().expect("vendored font");
    benches();
    Criterion::default().configure_from_args().final_summary();
}
