//! The adaptive embedded pairs sweep only the active region (beads ahead of the pulse with
//! x = v = a = 0 exactly, plus the beads each stage can set in motion). That must not change a
//! single bit: every pair, with and without release landing, is run through the driver with
//! the region and with the full sweep (`Options::full_sweep`), and the final state, the work
//! counters, the peak table of every bead, the contact records and the invariants must agree
//! bitwise. The skipping must also be real (the region at the end is well short of N).

mod common;
use common::*;
use granchain::chain::Chain;
use granchain::integrators::embedded::{Embedded, NystromPair, Options};
use granchain::integrators::{find, Integrator, Scheme, Settings, METHODS};
use granchain::observe::peaks::Peak;
use granchain::run::{run, Observe, RunOutput, Stop};
use granchain::state::State;

/// Every distinct embedded pair of the registry, without and with release landing.
fn pairs() -> Vec<(&'static str, NystromPair, bool)> {
    let mut distinct: Vec<(&'static str, NystromPair)> = Vec::new();
    for m in METHODS {
        if let Scheme::EmbeddedPair(p) = m.scheme {
            if !distinct.iter().any(|(_, q)| *q == p()) {
                distinct.push((m.info.name, p()));
            }
        }
    }
    assert!(
        distinct.len() >= 3,
        "dopri5, dop853 and rkn64 are registered"
    );
    distinct
        .into_iter()
        .flat_map(|(name, pair)| [(name, pair.clone(), false), (name, pair, true)])
        .collect()
}

fn go(
    chain: &Chain,
    name: &str,
    pair: &NystromPair,
    opts: Options,
    rtol: f64,
    bead: usize,
) -> (RunOutput, Option<usize>) {
    let entry = find(name).unwrap();
    let s = Settings {
        dt: 1e-8,
        rtol,
        atol: None,
    };
    let mut m = Embedded::new(&entry.info, pair.clone(), &s, opts);
    let obs = Observe {
        contacts: vec![0, 3, 10],
        snapshot_beads: vec![bead / 2],
        ..observe()
    };
    let stop = Stop {
        end_time: None,
        peak_passed_bead: Some(bead),
    };
    let out = run(chain, struck(chain, 1.0), &mut m, stop, &obs, None)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let active = m.active_len();
    (out, active)
}

/// The engine options: release landing, full sweep, stages as passes.
fn opts(land: bool, full: bool, passes: bool) -> Options {
    Options {
        land_releases: land,
        full_sweep: full,
        stage_passes: passes,
        ..Options::default()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn state_bits(s: &State) -> (u64, Vec<u64>, Vec<u64>, Vec<u64>) {
    (s.t.to_bits(), bits(&s.x), bits(&s.v), bits(&s.a))
}

fn peak_bits(p: Option<Peak>) -> Option<(u64, u64)> {
    p.map(|p| (p.time.to_bits(), p.velocity.to_bits()))
}

fn compare(name: &str, a: &RunOutput, b: &RunOutput) {
    assert_eq!(
        state_bits(&a.final_state),
        state_bits(&b.final_state),
        "{name}: final state"
    );
    assert_eq!(a.stats.counters, b.stats.counters, "{name}: counters");
    let (pa, pb) = (a.peaks.beads(), b.peaks.beads());
    assert_eq!(pa.len(), pb.len());
    for (i, (x, y)) in pa.iter().zip(pb).enumerate() {
        assert_eq!(peak_bits(x.first), peak_bits(y.first), "{name}: bead {i}");
        assert_eq!(
            peak_bits(x.largest),
            peak_bits(y.largest),
            "{name}: bead {i}"
        );
        assert_eq!(
            x.onset.map(f64::to_bits),
            y.onset.map(f64::to_bits),
            "{name}: bead {i}"
        );
    }
    assert_eq!(
        format!("{:?}", a.contacts),
        format!("{:?}", b.contacts),
        "{name}: contacts"
    );
    for (x, y) in [(&a.energy, &b.energy), (&a.momentum, &b.momentum)] {
        assert_eq!(x.final_.to_bits(), y.final_.to_bits(), "{name}: invariant");
        assert_eq!(
            x.max_relative_error.to_bits(),
            y.max_relative_error.to_bits(),
            "{name}: invariant error"
        );
    }
}

/// Paper chain, 120 beads, gamma 0.5 (releases and re-openings behind the pulse) and gamma 1,
/// until the peak passes bead 60: region and full sweep agree bitwise; the region at the end
/// is short of N (the doubly-exponential precursor underflows to exact zero within a few
/// dozen beads of the front, so well below 110 of 120).
#[test]
fn active_region_changes_no_bit() {
    for gamma in [0.5, 1.0] {
        let chain = paper_chain(120, gamma).build().unwrap();
        for (name, pair, land) in pairs() {
            let (fast, active) = go(&chain, name, &pair, opts(land, false, false), 1e-8, 60);
            let (full, none) = go(&chain, name, &pair, opts(land, true, false), 1e-8, 60);
            assert_eq!(none, None, "{name}: full sweep reports no region");
            compare(&format!("{name} gamma {gamma}"), &fast, &full);
            let active = active.unwrap();
            assert!(
                active < 110,
                "{name}: the region ahead of the pulse was skipped (active {active} of 120)"
            );
            println!(
                "{name:15} gamma {gamma}: {} evaluations, active {active} of 120",
                fast.stats.counters.force_evaluations
            );
        }
    }
}

/// On an elastic Hertz chain at AVX2 or AVX-512, the pairs' inner stages run in one pass
/// (positions summed in registers and fed to the force sweep) on sweeps of at least
/// `ONE_PASS_MIN_BEADS` beads; that must give the bits of the passes. The full sweep of a
/// 600-bead chain takes them; `Options::stage_passes` takes the passes.
#[test]
fn one_pass_stages_change_no_bit() {
    const { assert!(600 >= granchain::kernels::stage::ONE_PASS_MIN_BEADS) };
    for gamma in [0.5, 1.0] {
        let chain = paper_chain(600, gamma).build().unwrap();
        for (name, pair, land) in pairs() {
            let (one_pass, _) = go(&chain, name, &pair, opts(land, true, false), 1e-8, 40);
            let (passes, _) = go(&chain, name, &pair, opts(land, true, true), 1e-8, 40);
            compare(
                &format!("{name} gamma {gamma}, one pass"),
                &one_pass,
                &passes,
            );
        }
    }
}
