//! The fast paths give the same bits as the portable one: every SIMD level of the force
//! kernel, the fused velocity-Verlet sweep, and the active-region skipping.

mod common;
use common::*;
use granchain::chain::{Chain, ChainBuilder};
use granchain::integrators::velocity_verlet::{Path, VelocityVerlet};
use granchain::integrators::{Counters, Integrator};
use granchain::run::{self, Stop};
use granchain::simd::Level;
use granchain::state::State;

/// Every bit of a state's displacements, velocities and accelerations.
fn bits(s: &State) -> Vec<u64> {
    s.x.iter()
        .chain(&s.v)
        .chain(&s.a)
        .map(|x| x.to_bits())
        .collect()
}

fn chains() -> Vec<(&'static str, Chain)> {
    vec![
        (
            "alternating",
            ChainBuilder::alternating(203, 0.5, R, RHO, STEEL)
                .build()
                .unwrap(),
        ),
        (
            "tapered+walls",
            ChainBuilder::tapered(77, 0.98, R, RHO, STEEL)
                .walls(true, true)
                .build()
                .unwrap(),
        ),
        (
            "precompressed",
            ChainBuilder::alternating(130, 0.3, R, RHO, STEEL)
                .precompression(200.0)
                .walls(false, true)
                .build()
                .unwrap(),
        ),
        (
            "power law 1.7",
            ChainBuilder::uniform(64, R, RHO, STEEL)
                .exponent(1.7)
                .build()
                .unwrap(),
        ),
        (
            "two beads",
            ChainBuilder::uniform(2, R, RHO, STEEL).build().unwrap(),
        ),
        // N a multiple of four: the hand-written AVX2 kernels form the last four beads (three
        // contacts and the right boundary) as one vector.
        (
            "alternating, N = 128",
            ChainBuilder::alternating(128, 0.5, R, RHO, STEEL)
                .build()
                .unwrap(),
        ),
        (
            "precompressed+walls, N = 132",
            ChainBuilder::alternating(132, 0.3, R, RHO, STEEL)
                .precompression(200.0)
                .walls(true, true)
                .build()
                .unwrap(),
        ),
        (
            "four beads, right wall",
            ChainBuilder::uniform(4, R, RHO, STEEL)
                .walls(false, true)
                .build()
                .unwrap(),
        ),
        (
            "eight beads",
            ChainBuilder::uniform(8, R, RHO, STEEL).build().unwrap(),
        ),
        // Long enough for the Runge-Kutta engines' one-pass stages (they take sweeps of at
        // least `ONE_PASS_MIN_BEADS` beads; the active region crosses it during a run).
        (
            "alternating, N = 601",
            ChainBuilder::alternating(601, 0.5, R, RHO, STEEL)
                .build()
                .unwrap(),
        ),
        (
            "precompressed+walls, N = 612",
            ChainBuilder::alternating(612, 0.3, R, RHO, STEEL)
                .precompression(200.0)
                .walls(true, true)
                .build()
                .unwrap(),
        ),
    ]
}

/// A state with every kind of contact: closed, open, and exactly touching.
fn messy_state(chain: &Chain) -> State {
    let n = chain.len();
    let x: Vec<f64> = (0..n)
        .map(|i| 1e-5 * (((i * 7919) % 13) as f64 - 6.0) * ((i % 3 != 0) as u8 as f64))
        .collect();
    let v: Vec<f64> = (0..n)
        .map(|i| 0.3 * (((i * 104729) % 17) as f64 / 17.0 - 0.5))
        .collect();
    let mut a = vec![0.0; n];
    chain.accelerations(&x, &mut a);
    State::new(0.0, &x, &v, &a)
}

#[test]
fn force_kernel_is_identical_at_every_level() {
    let levels = Level::supported();
    assert!(levels.contains(&Level::Portable));
    for (name, chain) in chains() {
        let s = messy_state(&chain);
        let mut reference = vec![0.0; chain.len()];
        chain.accelerations_at(Level::Portable, &s.x, &mut reference);
        for &l in &levels {
            let mut a = vec![1.0; chain.len()];
            chain.accelerations_at(l, &s.x, &mut a);
            for i in 0..a.len() {
                assert_eq!(
                    a[i].to_bits(),
                    reference[i].to_bits(),
                    "{name}, {}: bead {i}",
                    l.name()
                );
            }
        }
    }
}

fn steps(chain: &Chain, s0: &State, path: Path, n: usize, dt: f64) -> State {
    let mut m = VelocityVerlet::with_path(dt, path);
    m.start(chain, s0).unwrap();
    let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
    // A dirty spare buffer: the fast path must not trust what it has not written.
    next.x.fill(7.0);
    next.v.fill(7.0);
    next.a.fill(7.0);
    let mut c = Counters::default();
    for _ in 0..n {
        m.step(chain, &cur, &mut next, f64::INFINITY, &mut c)
            .unwrap();
        std::mem::swap(&mut cur, &mut next);
    }
    cur
}

/// Fused sweep (every level, with and without active-region skipping) == plain three passes.
#[test]
fn fused_velocity_verlet_is_bitwise_the_plain_one() {
    for (name, chain) in chains() {
        // Struck from rest, so the active region starts at one bead and grows.
        let n = chain.len();
        let mut v = vec![0.0; n];
        v[0] = 1.0;
        let s0 = State::at_rest_with_velocities(&chain, v);
        let messy = messy_state(&chain);
        // Struck from the right end: the quiet beads are a prefix, skipped as well.
        let mut v = vec![0.0; n];
        v[n - 1] = -1.0;
        let right = State::at_rest_with_velocities(&chain, v);
        for start in [&s0, &messy, &right] {
            let plain = steps(&chain, start, Path::Plain, 3000, 2e-8);
            for &l in &Level::supported() {
                for path in [Path::Fused(l), Path::FusedFull(l)] {
                    let got = steps(&chain, start, path, 3000, 2e-8);
                    for i in 0..n {
                        assert_eq!(
                            got.x[i].to_bits(),
                            plain.x[i].to_bits(),
                            "{name} {path:?} x[{i}]"
                        );
                        assert_eq!(
                            got.v[i].to_bits(),
                            plain.v[i].to_bits(),
                            "{name} {path:?} v[{i}]"
                        );
                        assert_eq!(
                            got.a[i].to_bits(),
                            plain.a[i].to_bits(),
                            "{name} {path:?} a[{i}]"
                        );
                    }
                }
            }
        }
    }
}

/// Skipping the quiet beads ahead of the pulse changes no observable: the whole peak table of
/// a paper-chain run is identical to the full sweep's, and the skipping really happens.
#[test]
fn active_region_changes_no_result() {
    let chain = ChainBuilder::alternating(120, 0.5, R, RHO, STEEL)
        .build()
        .unwrap();
    let mut v = vec![0.0; 120];
    v[0] = 1.0;
    let ob = observe();
    let stop = Stop {
        end_time: None,
        peak_passed_bead: Some(80),
    };
    let mut fast = VelocityVerlet::with_path(2e-8, Path::Fused(granchain::simd::level()));
    let mut full = VelocityVerlet::with_path(2e-8, Path::FusedFull(Level::Portable));
    let a = run::run(
        &chain,
        State::at_rest_with_velocities(&chain, v.clone()),
        &mut fast,
        stop,
        &ob,
        None,
    )
    .unwrap();
    let b = run::run(
        &chain,
        State::at_rest_with_velocities(&chain, v),
        &mut full,
        stop,
        &ob,
        None,
    )
    .unwrap();
    assert_eq!(a.peaks.beads(), b.peaks.beads());
    assert_eq!(a.final_state, b.final_state);
    assert_eq!(a.energy.max_relative_error, b.energy.max_relative_error);
    let active = fast.active_len().unwrap();
    assert!(
        active < 110,
        "the region ahead of the pulse was skipped (active {active} of 120)"
    );
}

/// Every splitting method: the fused in-place stages at every SIMD level, with and without
/// active-region skipping, give the bits of the portable full sweep; and the skipping is real.
#[test]
fn splitting_methods_fast_paths_are_bitwise_equal() {
    const STEPS: usize = 600;
    use granchain::integrators::splitting::{Splitting, SplittingMethod};
    use granchain::integrators::{
        forest_ruth, leapfrog, pefrl, symplectic_euler, yoshida6, yoshida8,
    };
    let tables: Vec<(&'static granchain::integrators::MethodInfo, Splitting)> = vec![
        (&forest_ruth::ENTRY.info, forest_ruth::table()),
        (&pefrl::ENTRY.info, pefrl::table()),
        (&yoshida6::ENTRY.info, yoshida6::table()),
        (&yoshida8::ENTRY.info, yoshida8::table()),
        (&leapfrog::ENTRY.info, leapfrog::table()),
        (&symplectic_euler::ENTRY.info, symplectic_euler::table()),
        (
            &granchain::integrators::velocity_verlet::ENTRY.info,
            granchain::integrators::velocity_verlet::table(),
        ),
    ];
    for (name, chain) in chains() {
        let n = chain.len();
        let mut v = vec![0.0; n];
        v[0] = 1.0;
        let s0 = State::at_rest_with_velocities(&chain, v);
        for (info, table) in &tables {
            let run = |level: Level, skip: bool| {
                let mut m = SplittingMethod::with_options(info, table.clone(), 1e-7, level, skip);
                m.start(&chain, &s0).unwrap();
                let (mut cur, mut next) = (s0.clone(), State::zeros(n));
                next.x.fill(3.0);
                next.a.fill(3.0);
                let mut c = Counters::default();
                for _ in 0..STEPS {
                    m.step(&chain, &cur, &mut next, f64::INFINITY, &mut c)
                        .unwrap();
                    std::mem::swap(&mut cur, &mut next);
                }
                (cur, m.active_len())
            };
            let (reference, _) = run(Level::Portable, false);
            // The textbook composition, one pass per kick, drift and force evaluation.
            let mut plain = s0.clone();
            for k in 0..STEPS {
                // The step clock's h: t_{k+1} - t_k with t_k = k dt (not dt itself).
                let h = (k + 1) as f64 * 1e-7 - k as f64 * 1e-7;
                let (kicks, drifts) = (&table.kicks, &table.drifts);
                for i in 0..drifts.len() {
                    if kicks[i] != 0.0 {
                        for b in 0..n {
                            plain.v[b] += kicks[i] * h * plain.a[b];
                        }
                    }
                    for b in 0..n {
                        plain.x[b] += drifts[i] * h * plain.v[b];
                    }
                    let x = plain.x.clone();
                    chain.accelerations(&x, &mut plain.a);
                }
                let c = kicks[drifts.len()] * h;
                if c != 0.0 {
                    for b in 0..n {
                        plain.v[b] += c * plain.a[b];
                    }
                }
            }
            assert_eq!(
                (&reference.x, &reference.v, &reference.a),
                (&plain.x, &plain.v, &plain.a),
                "{name} {}: engine vs textbook passes",
                info.name
            );
            for &l in &Level::supported() {
                for skip in [false, true] {
                    let (got, active) = run(l, skip);
                    assert_eq!(
                        got,
                        reference,
                        "{name} {} {} skip={skip}",
                        info.name,
                        l.name()
                    );
                    if skip && n > 100 && chain.precompression == 0.0 {
                        let a = active.unwrap();
                        assert!(
                            a < n,
                            "{name} {}: active region {a} of {n} after 600 steps",
                            info.name
                        );
                    }
                }
            }
        }
    }
}

/// The Runge-Kutta and Runge-Kutta-Nyström engines: sweeping only the active region (and the
/// prefix force kernel it uses) gives every bit of the full sweep, and the skipping is real.
#[test]
fn runge_kutta_engines_active_region_is_bitwise_the_full_sweep() {
    use granchain::integrators::butcher::{RkMethod, RknMethod};
    use granchain::integrators::{rk4, rkn4};
    const STEPS: usize = 600;
    for (name, chain) in chains() {
        let n = chain.len();
        let mut v = vec![0.0; n];
        v[0] = 1.0;
        let s0 = State::at_rest_with_velocities(&chain, v);
        let make = |which: usize, skip: bool| -> Box<dyn Integrator> {
            match which {
                0 => Box::new(RkMethod::with_options(
                    &rk4::ENTRY.info,
                    rk4::tableau(),
                    1e-7,
                    skip,
                )),
                _ => Box::new(RknMethod::with_options(
                    &rkn4::ENTRY.info,
                    rkn4::tableau(),
                    1e-7,
                    skip,
                )),
            }
        };
        for which in 0..2 {
            let run = |skip: bool| {
                let mut m = make(which, skip);
                m.start(&chain, &s0).unwrap();
                let (mut cur, mut next) = (s0.clone(), State::zeros(n));
                next.x.fill(3.0);
                next.v.fill(3.0);
                next.a.fill(3.0);
                let mut c = Counters::default();
                for _ in 0..STEPS {
                    m.step(&chain, &cur, &mut next, f64::INFINITY, &mut c)
                        .unwrap();
                    std::mem::swap(&mut cur, &mut next);
                }
                (cur, m.active_len())
            };
            let (full, _) = run(false);
            let (fast, active) = run(true);
            assert_eq!(bits(&fast), bits(&full), "{name} engine {which}");
            if n > 100 && chain.precompression == 0.0 {
                let a = active.unwrap();
                assert!(a < n, "{name} engine {which}: active {a} of {n}");
            }
        }
    }
}

/// The prefix force kernel (used on active regions) equals the full kernel bit for bit on the
/// beads it writes, for every prefix length, when the beads beyond are at rest at zero.
#[test]
fn prefix_force_kernel_is_bitwise_the_full_one() {
    for (name, chain) in chains() {
        let n = chain.len();
        let messy = messy_state(&chain);
        for m in (0..=n).filter(|m| *m < 20 || m % 7 == 0 || *m + 3 > n) {
            let mut x = messy.x.clone();
            x[m..].fill(0.0);
            let mut full = vec![0.0; n];
            chain.accelerations(&x, &mut full);
            let mut got = vec![f64::NAN; n];
            chain.accelerations_prefix(&x, &mut got, m);
            for i in 0..m.min(n) {
                assert_eq!(got[i].to_bits(), full[i].to_bits(), "{name} m {m} bead {i}");
            }
            // Beads beyond are left alone.
            assert!(
                got[m.min(n)..].iter().all(|a| a.is_nan()) || m >= n,
                "{name} m {m}"
            );
        }
    }
}

/// The Runge-Kutta engines' one-pass stage combinations give the bits of the textbook
/// passes (one pass per term, zero weights skipped; the RKN velocity adds every term).
// The textbook passes index several arrays per bead, as the engines used to.
#[allow(clippy::needless_range_loop)]
#[test]
fn runge_kutta_engines_are_bitwise_the_textbook_passes() {
    use granchain::integrators::butcher::{ButcherTableau, RkMethod, RknMethod};
    use granchain::integrators::{rk4, rkn4};
    const STEPS: usize = 300;
    let dt = 1e-7;
    // Some chains are long enough for the one-pass stages.
    let longest = chains().iter().map(|(_, c)| c.len()).max().unwrap();
    assert!(longest >= granchain::kernels::stage::ONE_PASS_MIN_BEADS);
    for (name, chain) in chains() {
        let n = chain.len();
        let messy = messy_state(&chain);
        let run = |mut m: Box<dyn Integrator>| {
            m.start(&chain, &messy).unwrap();
            let (mut cur, mut next) = (messy.clone(), State::zeros(n));
            let mut c = Counters::default();
            for _ in 0..STEPS {
                m.step(&chain, &cur, &mut next, f64::INFINITY, &mut c)
                    .unwrap();
                std::mem::swap(&mut cur, &mut next);
            }
            cur
        };
        // Runge-Kutta 4 on (x, v)' = (v, a(x)), one pass per stage at AVX2 and AVX-512, and
        // Kutta's 3/8 rule, whose full rows have no one-pass kernel (the passes at every level).
        let three_eighths = ButcherTableau::explicit(
            vec![
                vec![],
                vec![1.0 / 3.0],
                vec![-1.0 / 3.0, 1.0],
                vec![1.0, -1.0, 1.0],
            ],
            vec![1.0 / 8.0, 3.0 / 8.0, 3.0 / 8.0, 1.0 / 8.0],
        );
        for tab in [rk4::tableau(), three_eighths] {
            let st = tab.b.len();
            let mut p = messy.clone();
            let (mut vs, mut fs) = (vec![vec![0.0; n]; st], vec![vec![0.0; n]; st]);
            for k in 0..STEPS {
                let h = (k + 1) as f64 * dt - k as f64 * dt;
                let mut x = vec![0.0; n];
                for i in 1..st {
                    for j in 0..n {
                        x[j] = p.x[j] + h * tab.a[i][0] * p.v[j];
                        vs[i][j] = p.v[j] + h * tab.a[i][0] * p.a[j];
                    }
                    for q in 1..i {
                        let w = h * tab.a[i][q];
                        if w != 0.0 {
                            for j in 0..n {
                                x[j] += w * vs[q][j];
                                vs[i][j] += w * fs[q][j];
                            }
                        }
                    }
                    chain.accelerations(&x, &mut fs[i]);
                }
                let mut v = vec![0.0; n];
                for j in 0..n {
                    x[j] = p.x[j] + h * tab.b[0] * p.v[j];
                    v[j] = p.v[j] + h * tab.b[0] * p.a[j];
                }
                for q in 1..st {
                    let w = h * tab.b[q];
                    if w != 0.0 {
                        for j in 0..n {
                            x[j] += w * vs[q][j];
                            v[j] += w * fs[q][j];
                        }
                    }
                }
                chain.accelerations(&x, &mut p.a);
                p.x.copy_from_slice(&x);
                p.v.copy_from_slice(&v);
            }
            let got = run(Box::new(RkMethod::new(&rk4::ENTRY.info, tab.clone(), dt)));
            assert_eq!(
                bits(&got),
                bits(&p),
                "{name}: Runge-Kutta engine vs textbook passes, tableau {:?}",
                tab.a
            );
        }
        // Runge-Kutta-Nystrom 4.
        let tab = rkn4::tableau();
        let st = tab.b.len();
        let mut p = messy.clone();
        let mut fs = vec![vec![0.0; n]; st];
        for k in 0..STEPS {
            let h = (k + 1) as f64 * dt - k as f64 * dt;
            let h2 = h * h;
            let mut x = vec![0.0; n];
            for i in 1..st {
                for j in 0..n {
                    x[j] = p.x[j] + tab.c[i] * h * p.v[j] + h2 * tab.abar[i][0] * p.a[j];
                }
                for q in 1..i {
                    let w = h2 * tab.abar[i][q];
                    if w != 0.0 {
                        for j in 0..n {
                            x[j] += w * fs[q][j];
                        }
                    }
                }
                chain.accelerations(&x, &mut fs[i]);
            }
            let mut v = vec![0.0; n];
            for j in 0..n {
                x[j] = p.x[j] + h * p.v[j] + h2 * tab.bbar[0] * p.a[j];
                v[j] = p.v[j] + h * tab.b[0] * p.a[j];
            }
            for q in 1..st {
                let (wa, wb) = (h2 * tab.bbar[q], h * tab.b[q]);
                for j in 0..n {
                    if wa != 0.0 {
                        x[j] += wa * fs[q][j];
                    }
                    v[j] += wb * fs[q][j];
                }
            }
            chain.accelerations(&x, &mut p.a);
            p.x.copy_from_slice(&x);
            p.v.copy_from_slice(&v);
        }
        let got = run(Box::new(RknMethod::new(
            &rkn4::ENTRY.info,
            rkn4::tableau(),
            dt,
        )));
        assert_eq!(
            bits(&got),
            bits(&p),
            "{name}: rkn4 engine vs textbook passes"
        );
    }
}

/// A pulse launched from the right end: velocity Verlet skips the quiet beads on its left (a
/// prefix), and the whole run is bitwise the full sweep's.
#[test]
fn quiet_prefix_is_skipped_without_changing_a_bit() {
    let chain = ChainBuilder::alternating(120, 0.5, R, RHO, STEEL)
        .build()
        .unwrap();
    let mut v = vec![0.0; 120];
    v[119] = -1.0;
    let s0 = State::at_rest_with_velocities(&chain, v);
    let mut fast = VelocityVerlet::with_path(1e-7, Path::Fused(granchain::simd::level()));
    let mut full = VelocityVerlet::with_path(1e-7, Path::FusedFull(Level::Portable));
    for m in [&mut fast, &mut full] {
        m.start(&chain, &s0).unwrap();
    }
    let (mut a, mut a_next) = (s0.clone(), State::zeros(120));
    let (mut b, mut b_next) = (s0.clone(), State::zeros(120));
    let mut c = Counters::default();
    // 3 ms: the pulse (about 13 beads per ms) covers some 40 beads.
    for _ in 0..30_000 {
        fast.step(&chain, &a, &mut a_next, f64::INFINITY, &mut c)
            .unwrap();
        full.step(&chain, &b, &mut b_next, f64::INFINITY, &mut c)
            .unwrap();
        std::mem::swap(&mut a, &mut a_next);
        std::mem::swap(&mut b, &mut b_next);
    }
    assert_eq!(bits(&a), bits(&b));
    // The pulse has moved (bead 90 is in motion) but has not reached the left part.
    assert!(a.v[90] != 0.0, "the pulse did not travel");
    let q = fast.quiet_len();
    assert!(q > 10 && q < 90, "quiet prefix {q} beads");
}

// ---------------------------------------------------------------------------------------
// Coverage: which levels ran, and the AVX-512 kernel where the CPU has none.

/// The levels the CPU has, read here from the CPU itself (not from `Level::supported`, the
/// code under test): CI fails when one of them is not among the levels the tests compare.
#[test]
fn every_level_the_cpu_has_is_compared() {
    let mut has = vec![Level::Portable];
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx2") {
            has.push(Level::Avx2);
        }
        if is_x86_feature_detected!("avx512f") {
            has.push(Level::Avx512);
        }
    }
    let compared = Level::supported();
    let all = [Level::Portable, Level::Avx2, Level::Avx512];
    let names = |ls: &[Level]| ls.iter().map(|l| l.name()).collect::<Vec<_>>().join(", ");
    let missing: Vec<Level> = all.into_iter().filter(|l| !compared.contains(l)).collect();
    println!(
        "SIMD levels compared bit for bit with portable on this CPU: {}; not run here: {}{}",
        names(&compared),
        if missing.is_empty() {
            "none".into()
        } else {
            names(&missing)
        },
        if missing.contains(&Level::Avx512) {
            " (the AVX-512 kernel's lane operations are checked by the portable model in \
             avx512_lane_model_is_bitwise_portable; QEMU 7.2's TCG has no AVX-512)"
        } else {
            ""
        }
    );
    for l in &has {
        assert!(
            compared.contains(l),
            "the CPU has {} but the tests do not compare it",
            l.name()
        );
    }
}

/// A lane-by-lane model of the AVX-512 Hertz force kernel (`accelerations` in
/// src/kernels/avx512.rs), written with plain arrays: chunks of eight beads, masked loads that
/// read 0.0 outside the mask, `max(d, 0)`, `k (d sqrt d)`, the right boundary force moved
/// into the last bead's lane, the previous chunk's contact force shifted in from the left
/// (`valignq` by 7: lane 0 takes lane 7 of the carry), `(f_left - f) / m` as `(fl - f) *
/// (1/m)`. It runs everywhere; on this machine (no AVX-512) it stands in for the kernel and
/// must equal the portable path bit for bit, and on an AVX-512 machine it must also equal the
/// real kernel, so a wrong shift or mask in either shows on one of them.
fn avx512_model_accelerations(chain: &Chain, x: &[f64], a: &mut [f64]) {
    let n = chain.len();
    let pre = chain.precompression > 0.0;
    let hertz = |k: f64, d: f64| {
        let d = d.max(0.0);
        k * (d * d.sqrt())
    };
    let mut f_left = chain.left_external_force();
    if let Some(w) = chain.left_wall {
        f_left += hertz(w.stiffness, (w.rest_overlap - x[0]).max(0.0));
    }
    let mut f_right = chain.right_external_force();
    if let Some(w) = chain.right_wall {
        f_right += hertz(w.stiffness, (w.rest_overlap + x[n - 1]).max(0.0));
    }
    let load = |src: &[f64], at: usize, lanes: usize| -> [f64; 8] {
        let mut v = [0.0; 8];
        for (j, v) in v.iter_mut().enumerate().take(lanes) {
            *v = src[at + j];
        }
        v
    };
    let mut carry = [f_left; 8];
    let mut i = 0;
    while i < n {
        let r = (n - i).min(8);
        let rc = r.min(n - 1 - i); // lanes with a contact on their right
        let (xl, xr) = (load(x, i, r), load(x, i + 1, rc));
        let k = load(&chain.stiffness, i, rc);
        let d0 = load(&chain.rest_overlap, i, rc);
        let inv_m = load(&chain.inv_mass, i, r);
        let mut f = [0.0; 8];
        for j in 0..8 {
            let mut d = xl[j] - xr[j];
            if pre {
                d += d0[j];
            }
            f[j] = hertz(k[j], d);
        }
        if i + r == n {
            f[n - 1 - i] = f_right;
        }
        let mut fl = [0.0; 8];
        fl[0] = carry[7];
        fl[1..].copy_from_slice(&f[..7]);
        for j in 0..r {
            a[i + j] = (fl[j] - f[j]) * inv_m[j];
        }
        carry = f;
        i += 8;
    }
}

#[test]
fn avx512_lane_model_is_bitwise_portable() {
    let mut compared_with_kernel = false;
    for (name, chain) in chains() {
        if chain.law != granchain::chain::ContactLaw::Hertz {
            continue; // the hand-written kernel is the Hertz law's only
        }
        let s = messy_state(&chain);
        let mut reference = vec![0.0; chain.len()];
        chain.accelerations_at(Level::Portable, &s.x, &mut reference);
        let mut model = vec![1.0; chain.len()];
        avx512_model_accelerations(&chain, &s.x, &mut model);
        for i in 0..model.len() {
            assert_eq!(
                model[i].to_bits(),
                reference[i].to_bits(),
                "{name}: bead {i}"
            );
        }
        if Level::supported().contains(&Level::Avx512) {
            let mut real = vec![1.0; chain.len()];
            chain.accelerations_at(Level::Avx512, &s.x, &mut real);
            assert_eq!(
                real.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                model.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "{name}: AVX-512 kernel against its model"
            );
            compared_with_kernel = true;
        }
    }
    println!(
        "AVX-512 lane model: equal to portable on every Hertz chain; {}",
        if compared_with_kernel {
            "equal to the real AVX-512 kernel"
        } else {
            "the real AVX-512 kernel did not run (no AVX-512 on this CPU)"
        }
    );
}

/// The model is sensitive to the lane shift it stands for: shifting in lane 6 of the carry
/// instead of lane 7 (an off-by-one of `valignq`) changes the accelerations.
#[test]
fn avx512_lane_model_catches_an_off_by_one_shift() {
    let chain = ChainBuilder::alternating(203, 0.5, R, RHO, STEEL)
        .build()
        .unwrap();
    let s = messy_state(&chain);
    let mut reference = vec![0.0; chain.len()];
    chain.accelerations_at(Level::Portable, &s.x, &mut reference);
    // The same chunk loop with the wrong carry lane, written out for beads 8 (lane 0 of the
    // second chunk) only: its left force must be contact 7's, not contact 6's.
    let f = |i: usize| {
        let d = (s.x[i] - s.x[i + 1]).max(0.0);
        chain.stiffness[i] * (d * d.sqrt())
    };
    let wrong = (f(6) - f(8)) * chain.inv_mass[8];
    let right = (f(7) - f(8)) * chain.inv_mass[8];
    assert_eq!(right.to_bits(), reference[8].to_bits());
    assert_ne!(
        wrong.to_bits(),
        reference[8].to_bits(),
        "messy state: contacts 6 and 7 differ"
    );
}
