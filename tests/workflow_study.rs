//! `granchain advise` and `granchain study` on a small chain: the recommendation meets its
//! tolerance when actually run, the honesty flag fires against a too-coarse reference, and the
//! CSV schema.
//!
//! Problem: the paper's alternating chain (gamma = 0.5, steel, 1 m/s striker), N = 40, stop
//! when the peak passes bead 30 (t_30 = 2.03 ms); observable: arrival time at bead 30.

use granchain::config::Config;
use granchain::integrators::{find, METHODS};
use granchain::progress::Silent;
use granchain::study::advise::{advise, AdviseOptions};
use granchain::study::grid::{self, GridOptions};
use granchain::study::observables::{error, Observable};
use granchain::study::problem::{measure, Problem, Setting};
use granchain::study::reference::{self, RefOptions, Reference};
use granchain::study::{problem_from, write};

fn small() -> granchain::config::Resolved {
    let mut c = Config::default();
    c.chain.beads = 40;
    c.stop.peak_passed_bead = Some(30);
    c.resolve().unwrap()
}

fn ref_options(method: &str, tol: f64, levels: usize) -> RefOptions {
    RefOptions {
        method: find(method).unwrap(),
        tol,
        max_levels: levels,
        max_evals: 20_000_000,
        start: None,
        primary: Some(Observable::Arrival),
    }
}

fn full_problem(r: &granchain::config::Resolved) -> Problem {
    let o = ref_options("rk4", 1e-12, 8);
    let probe = Problem {
        chain: r.chain.clone(),
        velocities: r.velocities.clone(),
        beads: vec![],
        end_time: 1.0,
        peak_threshold: 0.0,
        limits: r.observe.limits,
        h0: r.settings.dt,
    };
    let finder = Setting {
        method: o.method,
        knob: reference::start_knob(&probe, &o),
        atol: None,
    };
    problem_from(r, &[], &finder).unwrap()
}

fn converged(p: &Problem, tol: f64) -> Reference {
    let rf = reference::converge(p, &ref_options("rk4", tol, 8)).unwrap();
    assert!(rf.converged, "{}", rf.describe());
    rf
}

/// The advised setting, run on the full chain, meets the tolerance against a reference whose
/// own uncertainty is at most tol / 100 (so the check is decided by the method's error, not
/// the reference's). The check is one-sided by design: meeting the tolerance is the promise.
#[test]
fn advice_meets_its_tolerance() {
    let r = small();
    let p = full_problem(&r);
    let rf = converged(&p, 1e-9);
    let methods: Vec<_> = METHODS.iter().collect();
    for tol in [1e-4, 1e-7] {
        let o = AdviseOptions {
            tol,
            observable: Observable::Arrival,
            budget: None,
            methods: methods.clone(),
            reference: find("rk4").unwrap(),
            pilot_max_evals: 2e6,
        };
        let a = advise(&r, &o, &Silent).unwrap();
        assert!(a.feasible, "{}", a.message);
        assert!(rf.uncertainty_of(Observable::Arrival) <= tol / 100.0);
        let s = a.setting().expect("a recommendation");
        let m = measure(&p, &s).unwrap();
        let e = error(Observable::Arrival, &m.observed, &rf.observed, p.speed());
        println!(
            "tol {tol:e}: {} {:?} predicted {:.2e}, measured {e:.2e}, evals {} (predicted {:.3e})",
            s.name(),
            s.knob,
            a.predicted_error,
            m.counters.force_evaluations,
            a.predicted_force_evaluations
        );
        assert!(e <= tol, "{}: arrival error {e:e} > tol {tol:e}", a.message);
        // The prediction of the work is about right: within a factor 3 (adaptive step
        // counts of the full run are extrapolated from the pilot's, fixed-step ones exact
        // up to the end time, which is estimated from the pilots' speed).
        let ratio = m.counters.force_evaluations as f64 / a.predicted_force_evaluations;
        assert!((1.0 / 3.0..3.0).contains(&ratio), "evals ratio {ratio}");
    }
}

/// Against a deliberately coarse reference (velocity Verlet, 3 levels from dt = 1.1e-7 s,
/// arrival uncertainty ~1e-8), rk4's small errors (~1e-10 true) are below 10x the reference's
/// uncertainty and must be flagged; against the converged rk4 reference (uncertainty ~1e-13)
/// the same runs are not flagged, and the coarse reference's measured errors are far from
/// the true ones (they measure the reference's own error).
#[test]
fn flag_fires_against_a_coarse_reference() {
    let r = small();
    let p = full_problem(&r);
    let coarse = reference::converge(&p, &ref_options("velocity-verlet", 1e-3, 3)).unwrap();
    let good = converged(&p, 1e-11);
    let ua = coarse.uncertainty_of(Observable::Arrival);
    assert!(
        ua > 1e-10,
        "the coarse reference is not coarse: {}",
        coarse.describe()
    );
    let rk4 = find("rk4").unwrap();
    for dt in [1e-6, 5e-7] {
        let s = Setting::new(rk4, dt);
        let bad = grid::row(&p, &coarse, &s, false);
        let ok = grid::row(&p, &good, &s, false);
        println!(
            "rk4 dt {dt:e}: vs coarse {:.2e} (flag {}), vs converged {:.2e} (flag {})",
            bad.error(Observable::Arrival),
            bad.flagged(Observable::Arrival),
            ok.error(Observable::Arrival),
            ok.flagged(Observable::Arrival)
        );
        assert!(
            ok.error(Observable::Arrival) < ua,
            "rk4 should beat the coarse reference"
        );
        assert!(bad.flagged(Observable::Arrival));
        assert!(!ok.flagged(Observable::Arrival));
        assert!(
            !bad.flagged(Observable::Energy),
            "energy needs no reference"
        );
    }
}

/// study.csv: the documented header, one field per column, dt for fixed-step and rtol for
/// adaptive methods, booleans and numbers that parse.
#[test]
fn csv_schema() {
    let r = small();
    let p = full_problem(&r);
    let rf = reference::converge(&p, &ref_options("rk4", 1e-9, 4)).unwrap();
    let mut o = GridOptions::new(vec![
        find("velocity-verlet").unwrap(),
        find("tsit45").unwrap(),
    ]);
    o.max_points = 3;
    o.baseline = Some(Setting::new(find("velocity-verlet").unwrap(), 1e-8));
    let rows = grid::run(&p, &rf, &o, &Silent);
    assert_eq!(rows.len(), 7);
    let text = write::csv(&rows);
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(head, write::CSV_HEADER);
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let mut n = 0;
    for rec in rd.records() {
        let rec = rec.unwrap();
        assert_eq!(rec.len(), head.len());
        let adaptive: bool = rec[col("adaptive")].parse().unwrap();
        assert_eq!(rec[col("dt")].is_empty(), adaptive);
        assert_eq!(rec[col("rtol")].is_empty(), !adaptive);
        for c in ["arrival_flag", "peak_flag", "state_flag", "baseline"] {
            rec[col(c)].parse::<bool>().unwrap();
        }
        for c in [
            "arrival_error",
            "peak_error",
            "state_error",
            "energy_error",
            "cpu_seconds",
        ] {
            rec[col(c)].parse::<f64>().unwrap();
        }
        rec[col("force_evaluations")].parse::<u64>().unwrap();
        let st = &rec[col("status")];
        assert!(st == "ok" || st.starts_with("failed: "), "{st}");
        n += 1;
    }
    assert_eq!(n, rows.len());
}

/// `rk4-contact` steps at dt (with graded windows at the contact events it locates) and
/// ignores rtol, so it is refined by dt: along its study line the error must fall as dt is
/// halved, and advise, given only rk4-contact, recommends a dt that meets the tolerance when
/// run. Refined by rtol (the knob its `adaptive` flag used to select), every point of the line
/// would be the same run and advise would find no convergence (fitted order 0).
#[test]
fn rk4_contact_is_refined_by_dt_and_can_be_recommended() {
    use granchain::integrators::StepControl;
    use granchain::study::problem::{refined_by_rtol, Knob};
    for m in METHODS.iter() {
        assert_eq!(
            refined_by_rtol(m),
            m.info.step_control == StepControl::Adaptive,
            "{}",
            m.info.name
        );
    }
    let rk4c = find("rk4-contact").unwrap();
    assert!(rk4c.info.adaptive && !refined_by_rtol(rk4c));
    let r = small();
    let p = full_problem(&r);
    let rf = converged(&p, 1e-10);
    let mut o = GridOptions::new(vec![rk4c]);
    o.max_points = 4;
    let rows = grid::run(&p, &rf, &o, &Silent);
    let line: Vec<_> = rows.iter().filter(|r| !r.baseline).collect();
    assert!(line.len() >= 3, "{} points", line.len());
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        assert!(matches!(a.knob, Knob::Dt(_)) && matches!(b.knob, Knob::Dt(_)));
        println!(
            "rk4-contact {:?}: arrival error {:.2e}, evals {}",
            b.knob,
            b.error(Observable::Arrival),
            b.force_evaluations
        );
        assert!(
            b.force_evaluations > a.force_evaluations,
            "finer dt, more work"
        );
    }
    // The arrival errors of this non-smooth problem scatter about the power law (measured
    // 1.3e-7, 4.9e-9, 2.4e-9 at dt = 2.5, 1.26, 0.63 us: pairwise ratios 26 and 2), so the
    // check is on the least-squares slope over the line: at least 2, the order every method
    // of order >= 2 keeps across Hertz contact events (docs/order-on-hertz-contacts.md;
    // rk4-contact's own is >= 3.5, tests/methods_rk4_contact_order.rs). Refined by rtol the
    // line would be one run repeated, slope 0.
    let orders = grid::orders(&rows, Observable::Arrival, 1e-3);
    println!(
        "rk4-contact: dt order {:.2} over {} points",
        orders[0].dt_order, orders[0].points
    );
    assert!(orders[0].points >= 3, "{} usable points", orders[0].points);
    assert!(
        orders[0].dt_order >= 2.0,
        "dt order of rk4-contact {}",
        orders[0].dt_order
    );
    let tol = 1e-7;
    let a = advise(
        &r,
        &AdviseOptions {
            tol,
            observable: Observable::Arrival,
            budget: None,
            methods: vec![rk4c],
            reference: find("rk4").unwrap(),
            pilot_max_evals: 2e6,
        },
        &Silent,
    )
    .unwrap();
    assert!(a.feasible, "{}", a.message);
    assert_eq!(a.method, Some("rk4-contact"));
    assert!(a.dt.is_some() && a.rtol.is_none(), "{}", a.message);
    let s = a.setting().expect("a recommendation");
    let m = measure(&p, &s).unwrap();
    let e = error(Observable::Arrival, &m.observed, &rf.observed, p.speed());
    println!("{}: measured {e:.2e}", a.message);
    assert!(e <= tol, "{}: arrival error {e:e} > tol {tol:e}", a.message);
}

/// `advise` on a damped chain (viscoelastic Hertz, A = 2e-6 s, the small chain above):
/// only methods that run velocity-dependent forces are candidates, and the advised setting,
/// run on the full damped chain, meets the tolerance against a converged rk4 reference of the
/// same damped chain (rk4 runs a(x, v) as a general Runge-Kutta method).
#[test]
fn advice_on_a_damped_chain_meets_its_tolerance() {
    let mut c = Config::default();
    c.chain.beads = 40;
    c.stop.peak_passed_bead = Some(30);
    c.chain.dissipation.model = Some("viscoelastic".into());
    c.chain.dissipation.dissipative_constant = Some(2e-6);
    let r = c.resolve().unwrap();
    let p = full_problem(&r);
    let tol = 1e-6;
    let rf = converged(&p, 1e-10);
    assert!(rf.uncertainty_of(Observable::Arrival) <= tol / 100.0);
    let o = AdviseOptions {
        tol,
        observable: Observable::Arrival,
        budget: None,
        methods: METHODS.iter().collect(),
        reference: find("rk4").unwrap(),
        pilot_max_evals: 2e6,
    };
    let a = advise(&r, &o, &Silent).unwrap();
    assert!(a.feasible, "{}", a.message);
    assert!(
        a.candidates
            .iter()
            .all(|c| find(c.method).unwrap().info.velocity_forces),
        "a candidate cannot run velocity-dependent forces: {:?}",
        a.candidates.iter().map(|c| c.method).collect::<Vec<_>>()
    );
    let s = a.setting().expect("a recommendation");
    assert!(s.method.info.velocity_forces, "{}", s.name());
    let m = measure(&p, &s).unwrap();
    let e = error(Observable::Arrival, &m.observed, &rf.observed, p.speed());
    println!(
        "damped, tol {tol:e}: {} {:?} predicted {:.2e}, measured {e:.2e}",
        s.name(),
        s.knob,
        a.predicted_error
    );
    assert!(e <= tol, "{}: arrival error {e:e} > tol {tol:e}", a.message);
}

/// What the pilots cannot show is not promised. Below ten times the pilot reference's
/// uncertainty no pilot can verify a method meets the tolerance (the fit used to be followed
/// into rounding: `advise --tol 1e-20` on the paper chain recommended dopri5 at rtol 1e-30
/// with a predicted error of 5e-21); and an rtol the extrapolation asks for below 1e-13 cannot
/// be run (the pairs raise it to that, diffsol's solvers fail). Just above the floor dopri5,
/// whose arrival error falls as about rtol^0.7 on this chain, would need such an rtol.
#[test]
fn advice_below_what_the_pilots_verify_is_refused() {
    let r = small();
    let options = |tol: f64| AdviseOptions {
        tol,
        observable: Observable::Arrival,
        budget: None,
        methods: ["velocity-verlet", "pefrl", "dopri5"]
            .iter()
            .map(|m| find(m).unwrap())
            .collect(),
        reference: find("rk4").unwrap(),
        pilot_max_evals: 3e5,
    };
    let a = advise(&r, &options(1e-20), &Silent).unwrap();
    assert!(!a.feasible && a.method.is_none(), "{}", a.message);
    assert!(
        a.message
            .contains("below what the pilot reference can verify"),
        "{}",
        a.message
    );
    assert!(a
        .candidates
        .iter()
        .all(|c| c.problem.contains("1.0e-20 is below")));
    // The floor the message names, and a tolerance just above it.
    let floor: f64 = a
        .message
        .split(['(', ','])
        .nth(1)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let b = advise(&r, &options(1.5 * floor), &Silent).unwrap();
    for c in &b.candidates {
        assert!(
            !(c.problem.is_empty() && c.adaptive && c.setting < 1e-13),
            "{} recommended at rtol {:e}",
            c.method,
            c.setting
        );
    }
    let d = b.candidates.iter().find(|c| c.method == "dopri5").unwrap();
    assert!(
        d.problem.starts_with("needs rtol"),
        "dopri5: {:?}",
        d.problem
    );
}
