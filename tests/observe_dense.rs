//! Observers on the adaptive pairs' own interpolant. When every observer of a run reads it,
//! the pairs hand their steps whole (no sub-steps); the events the observers locate (first
//! peaks, onsets, contact releases and closings, largest overlaps, series samples) are those
//! of the step's quintic Hermite; with one observer that does not read it, the sub-steps come
//! back and the events stay the same. The diffsol solvers offer an interpolant drawn through
//! their steps' ends and hand their steps whole too.

mod common;

use common::*;
use granchain::chain::Chain;
use granchain::config::Config;
use granchain::error::RunError;
use granchain::integrators::diffsol_adapter::{self, DiffsolIntegrator, Solver};
use granchain::integrators::embedded::{Embedded, Options};
use granchain::integrators::{Counters, Integrator, MethodInfo, Scheme, METHODS};
use granchain::observe::{Observer, Observers, StepView};
use granchain::run::{run_with_observers, RunOutput};
use granchain::state::State;

/// An observer that does its own interpolation (as a user's might): it does not say it reads
/// the method's interpolant, so the pairs must hand it sub-steps.
struct OwnInterpolation;

impl Observer for OwnInterpolation {
    fn observe(&mut self, _chain: &Chain, _view: &StepView) -> Result<(), RunError> {
        Ok(())
    }
}

/// A pair with its interpolant hidden: the observers fall back on the cubic Hermite of the
/// states handed out, and the pair on its sub-steps (how every observer saw the pairs before
/// they offered their interpolant).
struct Hidden(Embedded);

impl Integrator for Hidden {
    fn info(&self) -> &'static MethodInfo {
        self.0.info()
    }
    fn start(&mut self, chain: &Chain, state: &State) -> Result<(), RunError> {
        self.0.start(chain, state)
    }
    fn active_len(&self) -> Option<usize> {
        self.0.active_len()
    }
    fn interpolated(&self) -> bool {
        self.0.interpolated()
    }
    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        counters: &mut Counters,
    ) -> Result<(), RunError> {
        self.0.step(chain, cur, next, t_max, counters)
    }
}

/// 1-based, as in a config (contact j joins beads j and j + 1).
const CONTACTS: [usize; 3] = [1, 21, 46];
const SERIES: [usize; 2] = [25, 40];

/// The N = 60 paper chain until the leading peak passes bead 50, with contacts and a series
/// observed.
fn config(method: &str, dt: f64, rtol: f64) -> Config {
    let mut cfg = Config::default();
    cfg.chain.beads = 60;
    cfg.stop.peak_passed_bead = Some(50);
    cfg.observe.snapshot_beads.clear();
    cfg.observe.series_beads = SERIES.to_vec();
    cfg.observe.series_interval = Some(2e-5);
    cfg.observe.contacts = CONTACTS.to_vec();
    cfg.integrator.method = method.into();
    cfg.integrator.dt = dt;
    cfg.integrator.rtol = rtol;
    cfg
}

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// Every observer reads the interpolant.
    Whole,
    /// One observer does not.
    Cut,
    /// The interpolant hidden.
    Cubic,
}

/// A run of `method`'s pair at rtol 1e-9, and the number of sub-steps it handed out.
fn run_pair(method: &str, mode: Mode) -> (RunOutput, u64) {
    let r = config(method, 1e-8, 1e-9).resolve().unwrap();
    let entry = METHODS.iter().find(|m| m.info.name == method).unwrap();
    let Scheme::EmbeddedPair(pair) = entry.scheme else {
        unreachable!()
    };
    let opts = Options {
        land_releases: method.ends_with("-release"),
        ..Options::default()
    };
    let engine = Embedded::new(entry.registered(), pair(), &r.settings, opts);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    let mut observers = Observers::new(&r.chain, &r.observe);
    if mode == Mode::Cut {
        observers.push(Box::new(OwnInterpolation));
    }
    let go = |m: &mut dyn Integrator| {
        run_with_observers(&r.chain, s0.clone(), m, r.stop, observers, None).unwrap()
    };
    if mode == Mode::Cubic {
        let mut m = Hidden(engine);
        let out = go(&mut m);
        (out, m.0.stats().substeps)
    } else {
        let mut m = engine;
        let out = go(&mut m);
        (out, m.stats().substeps)
    }
}

/// Differences of one run's located events from another's: first-peak times, first-peak
/// velocities, onsets (relative), release and closing times (relative to the run's length),
/// largest overlaps and their times (relative), series samples (m/s); and, of the given
/// `contacts` only, those whose counts of releases or closings differ (with what differs).
fn differences(
    a: &RunOutput,
    b: &RunOutput,
    contacts: &[usize],
) -> ([f64; 6], Vec<(usize, String)>) {
    let mut d = [0.0f64; 6];
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    for j in 1..49 {
        let (p, q) = (a.peaks.beads()[j], b.peaks.beads()[j]);
        let (pf, qf) = (p.first.unwrap(), q.first.unwrap());
        d[0] = d[0].max(rel(pf.time, qf.time));
        d[1] = d[1].max(rel(pf.velocity, qf.velocity));
        d[2] = d[2].max(rel(p.onset.unwrap(), q.onset.unwrap()));
    }
    let t_end = a.final_state.t.min(b.final_state.t);
    let mut counts = vec![];
    for &c in contacts {
        let (p, q) = (
            a.contacts.history(c).unwrap(),
            b.contacts.history(c).unwrap(),
        );
        let upto = |t: &[f64]| {
            t.iter()
                .copied()
                .filter(|&x| x < 0.999 * t_end)
                .collect::<Vec<_>>()
        };
        // A contact that starts touching (zero overlap) first closes when the precursor's
        // displacement leaves floating-point zero: not a time to compare.
        for (what, x, y) in [
            ("releases", &p.releases[..], &q.releases[..]),
            (
                "closings",
                &p.closings[1.min(p.closings.len())..],
                &q.closings[1.min(q.closings.len())..],
            ),
        ] {
            let (x, y) = (upto(x), upto(y));
            if x.len() != y.len() {
                counts.push((
                    c,
                    format!("contact {c} {what} {} against {}", x.len(), y.len()),
                ));
                continue;
            }
            for (x, y) in x.iter().zip(&y) {
                d[3] = d[3].max(((x - y) / t_end).abs());
            }
        }
        d[4] = d[4].max(rel(p.max_overlap, q.max_overlap));
        d[4] = d[4].max(rel(p.max_overlap_time, q.max_overlap_time));
    }
    let (s, r) = (a.series.as_ref().unwrap(), b.series.as_ref().unwrap());
    for i in 0..s.time.len().min(r.time.len()) {
        assert_eq!(s.time[i], r.time[i]);
        for k in 0..SERIES.len() {
            d[5] = d[5].max((s.velocity[i][k] - r.velocity[i][k]).abs());
        }
    }
    (d, counts)
}

/// A run whose events are located on the method's interpolant (`whole`) and one on the
/// cubics over sub-steps (`cut`), each against the reference.
struct Against {
    /// Errors of each kind of event (`WHAT`) on the interpolant and on the cubics, over the
    /// contacts the cubics count right.
    new: [f64; 6],
    old: [f64; 6],
    /// Contacts whose releases or closings are miscounted on the interpolant, on the cubics.
    counts_new: Vec<(usize, String)>,
    miscounted: Vec<(usize, String)>,
}

impl Against {
    fn print(&self) {
        for (k, what) in WHAT.iter().enumerate() {
            println!("    {what:24} {:.2e} / {:.2e}", self.new[k], self.old[k]);
        }
        println!(
            "    miscounted contact events: {:?} / {:?}",
            self.counts_new, self.miscounted
        );
    }
}

/// [`Against`] for `whole` and `cut`; a failure for every kind of event whose error on the
/// interpolant is more than twice the cubics' (or 1e-9 where theirs is smaller: rounding and
/// the reference's own error). Event times are compared where the cubics found the
/// reference's events too.
fn against_reference(
    name: &str,
    whole: &RunOutput,
    cut: &RunOutput,
    reference: &RunOutput,
    failures: &mut Vec<String>,
) -> Against {
    let (_, miscounted) = differences(cut, reference, &CONTACTS);
    let fair: Vec<usize> = CONTACTS
        .into_iter()
        .filter(|c| !miscounted.iter().any(|(m, _)| m == c))
        .collect();
    let (_, counts_new) = differences(whole, reference, &CONTACTS);
    let (new, _) = differences(whole, reference, &fair);
    let (old, _) = differences(cut, reference, &fair);
    for (k, (n, o)) in new.iter().zip(&old).enumerate() {
        if n.is_nan() || *n > (2.0 * o).max(1e-9) {
            failures.push(format!(
                "{name}: {} off by {n:.2e} on the interpolant, {o:.2e} on the cubics",
                WHAT[k]
            ));
        }
    }
    Against {
        new,
        old,
        counts_new,
        miscounted,
    }
}

const WHAT: [&str; 6] = [
    "first-peak times",
    "first-peak velocities",
    "onsets",
    "releases and closings",
    "largest overlaps",
    "series (m/s)",
];

/// Each pair at rtol 1e-9 against velocity Verlet at dt 2e-9 s (whose arrival times are
/// within about 1e-10 of converged).
///
/// - No sub-steps when every observer reads the interpolant; some with one that does not.
/// - With and without the sub-steps, the internal steps are the same and every event is
///   located on the same quintic (only the bracket around a root differs): equal to 1e-12,
///   a few thousand ulp for the roots' convergence.
/// - The contact events on the quintic are those of the reference, one for one. (On the
///   sub-steps they are not: a contact closed by the precursor, whose overlap grows by orders
///   of magnitude within one step, has interpolated overlaps of both signs inside the step.)
/// - Against the reference, the events on the quintic are at least as accurate as the
///   cubics' over the sub-steps, in every kind: within twice their error, or within 1e-9
///   (relative; m/s for the series) where theirs is smaller (rounding and the reference's
///   own error).
#[test]
fn pairs_observed_on_their_own_interpolant() {
    let reference = run_config(&config("velocity-verlet", 2e-9, 1e-9));
    let mut failures = vec![];
    let mut pairs = 0;
    for entry in METHODS {
        if !matches!(entry.scheme, Scheme::EmbeddedPair(_)) {
            continue;
        }
        pairs += 1;
        let name = entry.info.name;
        let (whole, sub_whole) = run_pair(name, Mode::Whole);
        let (cut, sub_cut) = run_pair(name, Mode::Cut);
        let (cubic, sub_cubic) = run_pair(name, Mode::Cubic);
        if sub_whole != 0 || sub_cut == 0 || sub_cubic != sub_cut {
            failures.push(format!(
                "{name}: sub-steps {sub_whole} (all read the interpolant), {sub_cut} (one does not), {sub_cubic} (hidden)"
            ));
        }
        // Contact events are not compared here: the inner points of a step across the
        // precursor (overlaps growing by orders of magnitude within the step) show sign
        // changes of the interpolated overlap that the step's ends do not (below).
        let (same, _) = differences(&whole, &cut, &[]);
        for (k, d) in same.iter().enumerate() {
            if d.is_nan() || *d > 1e-12 {
                failures.push(format!(
                    "{name}: {} with and without sub-steps differ by {d:.2e}",
                    WHAT[k]
                ));
            }
        }
        let a = against_reference(name, &whole, &cubic, &reference, &mut failures);
        if !a.counts_new.is_empty() {
            failures.push(format!(
                "{name}: contact events miscounted on the quintic {:?} (on the cubics {:?})",
                a.counts_new, a.miscounted
            ));
        }
        println!("{name:15} sub-steps {sub_cut}; against the reference, quintic / cubics:");
        a.print();
    }
    assert!(pairs >= 3, "dopri5, dop853 and rkn64 are registered");
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A diffsol solver at rtol 1e-9 with the built-in observers (`dense`: they read the
/// interpolant through the step's ends) or with one more that does not (the solver's default
/// sub-steps, the observers' cubics); with the adapter's own force evaluations and the
/// accepted steps.
fn run_diffsol(solver: Solver, dense: bool) -> (RunOutput, u64, u64) {
    // The config resolves the chain, observers and tolerances; the solver is built here.
    let r = config("tsit45", 1e-8, 1e-9).resolve().unwrap();
    let mut m = DiffsolIntegrator::new(solver, &r.settings);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    let mut observers = Observers::new(&r.chain, &r.observe);
    if !dense {
        observers.push(Box::new(OwnInterpolation));
    }
    let out = run_with_observers(&r.chain, s0, &mut m, r.stop, observers, None).unwrap();
    let steps = out.stats.counters.steps;
    (out, m.own_evaluations(), steps)
}

/// The diffsol solvers offer an interpolant drawn through the ends of each internal step
/// (Tsit45 the quintic Hermite through `x`, `v`, `a` at both, good to `h^6` on its long
/// steps; the implicit solvers the cubic of `v` through `v`, `a`) and hand their steps whole
/// when every observer reads it. Against velocity Verlet at dt 2e-9 s:
///
/// - one force evaluation of the adapter's per step (for the end's `a`), against
///   `default_substeps` per step when an observer does not read the interpolant;
/// - the events on the interpolant at least as accurate as the cubics' on the sub-steps
///   (within twice their error, or within 1e-9 where theirs is smaller), and no contact
///   miscounted against the reference that the sub-steps count right.
#[test]
fn diffsol_observed_on_an_interpolant_of_their_steps() {
    let reference = run_config(&config("velocity-verlet", 2e-9, 1e-9));
    let mut failures = vec![];
    for (solver, name) in [
        (Solver::Tsit45, "tsit45"),
        (Solver::Bdf, "bdf"),
        (Solver::TrBdf2, "tr-bdf2"),
        (Solver::Esdirk34, "esdirk34"),
    ] {
        let (whole, own_whole, steps_whole) = run_diffsol(solver, true);
        let (cut, own_cut, steps_cut) = run_diffsol(solver, false);
        let m = u64::from(diffsol_adapter::default_substeps(solver));
        // The driver stops once the peak has passed, possibly inside the last step's sub-steps.
        if own_whole != steps_whole || own_cut > m * steps_cut || own_cut <= m * (steps_cut - 1) {
            failures.push(format!(
                "{name}: adapter evaluations {own_whole} for {steps_whole} steps whole, {own_cut} for {steps_cut} steps cut ({m} sub-steps)"
            ));
        }
        let a = against_reference(name, &whole, &cut, &reference, &mut failures);
        // A solver may miscount by its own error (esdirk34 on contact 21 at rtol 1e-9, both
        // ways); the interpolant must not add a miscount.
        if a.counts_new.iter().any(|c| !a.miscounted.contains(c)) {
            failures.push(format!(
                "{name}: contact events miscounted on the interpolant {:?} (on the cubics {:?})",
                a.counts_new, a.miscounted
            ));
        }
        println!("{name:8} {m} sub-steps, adapter evaluations {own_whole} / {own_cut}; against the reference, interpolant / cubics:");
        a.print();
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
