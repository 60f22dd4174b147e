//! diffsol's solvers behind the `Integrator` trait: physics, work
//! counters and agreement with velocity Verlet.

use granchain::chain::{Chain, ChainBuilder, Material};
use granchain::integrators::diffsol_adapter::{DiffsolIntegrator, Solver};
use granchain::integrators::{self, Counters, Integrator, MethodInfo, Settings};
use granchain::run::{run, Observe, RunOutput, Stop};
use granchain::state::State;

const STEEL: Material = Material {
    youngs_modulus: 193e9,
    poisson_ratio: 0.3,
};
const R: f64 = 0.025;
const RHO: f64 = 7900.0;
const SOLVERS: [(Solver, &str); 4] = [
    (Solver::Bdf, "bdf"),
    (Solver::TrBdf2, "tr-bdf2"),
    (Solver::Esdirk34, "esdirk34"),
    (Solver::Tsit45, "tsit45"),
];

fn settings(rtol: f64) -> Settings {
    Settings {
        dt: 1e-8,
        rtol,
        atol: None,
    }
}

fn paper_chain(n: usize) -> Chain {
    ChainBuilder::alternating(n, 0.5, R, RHO, STEEL)
        .build()
        .unwrap()
}

fn striker(chain: &Chain) -> State {
    let mut v = vec![0.0; chain.len()];
    v[0] = 1.0;
    State::at_rest_with_velocities(chain, v)
}

fn observe() -> Observe {
    Observe {
        peak_threshold: 1e-3,
        invariants_every: 1,
        invariants_interval: None,
        contacts: vec![0],
        ..Default::default()
    }
}

fn run_with(chain: &Chain, m: &mut dyn Integrator, stop: Stop) -> RunOutput {
    run(chain, striker(chain), m, stop, &observe(), None).unwrap()
}

fn verlet(dt: f64) -> Box<dyn Integrator> {
    (integrators::find("velocity-verlet").unwrap().make)(&Settings {
        dt,
        rtol: 1e-8,
        atol: None,
    })
}

/// The N = 100 paper chain up to the leading peak passing bead 50 (0-based 49).
const SMALL_N: usize = 100;
const SMALL_LAST: usize = 49;
fn small_stop() -> Stop {
    Stop {
        end_time: None,
        peak_passed_bead: Some(SMALL_LAST),
    }
}

/// First-peak times and velocities of beads 0..=SMALL_LAST from velocity Verlet at dt = 2e-9
/// s, computed once. Its own error, from dt = 4e-9 vs 2e-9 and second order (Richardson), is
/// about 1e-10 relative in arrival times (the N = 400 run: 5e-11 at bead 200).
fn small_reference() -> &'static (Vec<f64>, Vec<f64>) {
    static REF: std::sync::OnceLock<(Vec<f64>, Vec<f64>)> = std::sync::OnceLock::new();
    REF.get_or_init(|| {
        let chain = paper_chain(SMALL_N);
        let out = run_with(&chain, verlet(2e-9).as_mut(), small_stop());
        let p = |j: usize| out.peaks.first(j).unwrap();
        (
            (0..=SMALL_LAST).map(|j| p(j).time).collect(),
            (0..=SMALL_LAST).map(|j| p(j).velocity).collect(),
        )
    })
}

/// Largest absolute error of the first-peak times and velocities of beads 2..=50.
fn peak_errors(out: &RunOutput) -> (f64, f64) {
    let (rt, rv) = small_reference();
    let mut e = (0.0f64, 0.0f64);
    for j in 1..=SMALL_LAST {
        let p = out.peaks.first(j).unwrap();
        e.0 = e.0.max((p.time - rt[j]).abs());
        e.1 = e.1.max((p.velocity - rv[j]).abs());
    }
    e
}

#[test]
fn registered_with_their_properties() {
    for (_, name) in SOLVERS {
        let e = integrators::find(name).unwrap();
        assert!(
            e.info.adaptive && !e.info.symplectic && !e.info.time_reversible,
            "{name}"
        );
        assert_eq!(e.info.implicit, name != "tsit45", "{name}");
        let m = (e.make)(&settings(1e-8));
        assert_eq!(m.info().name, name);
    }
}

/// Two-body collision (docs/model.md, two-body collision): masses m and s m, striker at v = 1 m/s. After the contact
/// v2 = 2 v / (1 + s), v1 = (1 - s) v / (1 + s); the contact lasts t_c = 2.943275 delta_max / v
/// with delta_max = (5 mu v^2 / (4 k))^{2/5} (2.943275 to the 20 digits of docs/model.md, whose
/// 7 digits alone are 6e-8 off).
///
/// Tolerance: each accepted step keeps its local error below rtol in the weighted RMS norm over
/// the 4 states, so one component's error is below 2 (= sqrt 4) rtol of its scale (|y| or the
/// atol scale, delta_max and v here, atol = rtol delta_max). Errors of successive steps add at
/// most linearly in this neutrally stable problem, so the velocities are within
/// 2 * steps * rtol * v and the release time within 2 * steps * rtol * delta_max / |v_rel|
/// (overlap error over the rate at which it opens, v).
/// The contacts observer finds the release on the Hermite cubic of the overlap, exact to
/// O(h^4) d'''' there, where d'' = -(k/mu) d^{3/2} -> 0: negligible.
#[test]
fn two_body_collision() {
    let rtol = 1e-10;
    let m = builder_mass();
    for s in [0.1, 1.0, 10.0] {
        let chain = ChainBuilder::explicit(vec![m, s * m], vec![R; 2], vec![STEEL; 2])
            .build()
            .unwrap();
        let mu = m * s * m / (m + s * m);
        let k = chain.stiffness[0];
        let delta_max = (5.0 * mu / (4.0 * k)).powf(0.4);
        let t_c = 2.943_275_184_324_704_7 * delta_max;
        for (solver, name) in SOLVERS {
            let mut i = DiffsolIntegrator::new(solver, &settings(rtol));
            let out = run_with(
                &chain,
                &mut i,
                Stop {
                    end_time: Some(1.5 * t_c),
                    peak_passed_bead: None,
                },
            );
            let steps = out.stats.counters.steps as f64;
            let tol_v = 2.0 * steps * rtol;
            let v = &out.final_state.v;
            let (v1, v2) = ((1.0 - s) / (1.0 + s), 2.0 / (1.0 + s));
            assert!(
                (v[1] - v2).abs() <= tol_v,
                "{name} s {s}: v2 {} vs {v2}, tol {tol_v:.1e}",
                v[1]
            );
            assert!(
                (v[0] - v1).abs() <= tol_v,
                "{name} s {s}: v1 {} vs {v1}, tol {tol_v:.1e}",
                v[0]
            );
            let h = &out.contacts.histories[0];
            assert_eq!(h.releases.len(), 1, "{name} s {s}: one release");
            let tol_t = 2.0 * steps * rtol * delta_max;
            assert!(
                (h.releases[0] - t_c).abs() <= tol_t,
                "{name} s {s}: contact time {} vs {t_c}, tol {tol_t:.1e}",
                h.releases[0]
            );
            println!(
                "{name} s {s}: steps {steps} dv2 {:.1e} dt_c/t_c {:.1e} (tol {:.1e}, {:.1e})",
                v[1] - v2,
                (h.releases[0] - t_c) / t_c,
                tol_v,
                tol_t / t_c
            );
        }
    }
}

fn builder_mass() -> f64 {
    granchain::chain::builder_sphere_mass(RHO, R)
}

/// Momentum is a linear invariant, kept exactly by every Runge-Kutta and multistep formula
/// (the accelerations sum to zero with the masses), so only round-off changes it: about one
/// rounding of each bead's momentum m v per force evaluation, adding as a random walk. The
/// measured level is below 1e-14 relative (2.5e-14 at N = 400, 11 000 steps); the bound is
/// 2 eps sqrt(N * force evaluations), the random-walk size with a factor 2.
#[test]
fn momentum_is_conserved_to_round_off() {
    let chain = paper_chain(SMALL_N);
    for (solver, name) in SOLVERS {
        let mut i = DiffsolIntegrator::new(solver, &settings(1e-8));
        let out = run_with(&chain, &mut i, small_stop());
        let evals = out.stats.counters.force_evaluations as f64;
        let bound = 2.0 * f64::EPSILON * (SMALL_N as f64 * evals).sqrt();
        let e = out.momentum.max_relative_error;
        println!("{name}: momentum error {e:.1e}, bound {bound:.1e}");
        assert!(e <= bound, "{name}: momentum error {e:.2e} > {bound:.2e}");
    }
}

/// The counters against diffsol's own statistics, and the identities that the methods' structure
/// fixes:
/// - every counter is diffsol's (steps, error-test + Newton failures, Jacobians, setups) or
///   diffsol's right-hand-side calls plus the adapter's one evaluation per step handed out:
///   one per accepted step, since the built-in observers read the adapter's interpolant and
///   the steps are handed whole (`default_substeps` per step when an observer does not:
///   tests/observe_dense.rs);
/// - implicit methods: each Newton iteration is one rhs call, plus 2 for the initial step-size
///   estimate, so rhs calls = Newton iterations + 2; each Jacobian is built from 3 products
///   with the 3 colours of the tridiagonal pattern, plus one probe product at the start, so
///   Jacobian-vector products = 3 J + 1 (a sparsity probe that missed the contacts, pitfall 2 of
///   docs/numerics.md, would give 1 colour); Jacobians and LU setups > 0, LU >= Jacobians;
/// - tsit45: 7 stages with first-same-as-last, so 6 rhs calls per attempt (accepted or
///   rejected) plus 2 for the initial step, no Newton iteration, no Jacobian, no LU.
#[test]
fn statistics_identities() {
    let chain = paper_chain(SMALL_N);
    for (solver, name) in SOLVERS {
        let mut i = DiffsolIntegrator::new(solver, &settings(1e-8));
        let out = run_with(&chain, &mut i, small_stop());
        let c = out.stats.counters;
        let s = i.solver_stats();
        println!("{name}: {c:?}\n  {s:?}");
        assert!(c.steps > 0 && c.force_evaluations > 0, "{name}");
        assert_eq!(c.steps, s.steps, "{name}");
        assert_eq!(
            c.rejected_steps,
            s.error_test_failures + s.newton_failures,
            "{name}"
        );
        // One evaluation per step, each handed whole.
        assert_eq!(i.own_evaluations(), c.steps, "{name}: adapter evaluations");
        assert_eq!(
            c.force_evaluations,
            s.rhs_calls + i.own_evaluations(),
            "{name}"
        );
        assert_eq!(c.jacobian_evaluations, s.jacobian_evaluations, "{name}");
        assert_eq!(c.lu_factorisations, s.linear_solver_setups, "{name}");
        if solver == Solver::Tsit45 {
            assert_eq!(s.rhs_calls, 6 * (c.steps + c.rejected_steps) + 2, "{name}");
            assert_eq!(
                (
                    s.newton_iterations,
                    c.jacobian_evaluations,
                    c.lu_factorisations
                ),
                (0, 0, 0),
                "{name}"
            );
            assert!(
                c.rejected_steps > 0,
                "{name}: contact onsets reject steps at rtol 1e-8"
            );
        } else {
            assert_eq!(s.rhs_calls, s.newton_iterations + 2, "{name}");
            assert_eq!(
                s.jac_muls,
                3 * s.jacobian_evaluations + 1,
                "{name}: 3 colours"
            );
            assert!(
                c.jacobian_evaluations > 0 && c.lu_factorisations >= c.jacobian_evaluations,
                "{name}"
            );
        }
    }
}

/// BDF on the N = 100 paper chain against velocity Verlet at dt = 2e-9 s (error ~3e-13 s):
/// the first-peak times of beads 2..50 converge as rtol falls. Measured largest errors:
/// 2.7e-8 s (rtol 1e-6), 5.4e-10 s (1e-8), 3.1e-11 s (1e-10), i.e. a factor 50 and 17 per
/// two decades; asserted: at least a factor 10 per two decades, and at rtol 1e-10 within
/// 1e-10 s, 3e-8 of the bead-50 arrival (3.48 ms).
#[test]
fn bdf_agrees_with_fine_verlet_on_a_short_chain() {
    let chain = paper_chain(SMALL_N);
    let mut errs = vec![];
    for rtol in [1e-6, 1e-8, 1e-10] {
        let mut i = DiffsolIntegrator::new(Solver::Bdf, &settings(rtol));
        let out = run_with(&chain, &mut i, small_stop());
        let (et, ev) = peak_errors(&out);
        println!("bdf rtol {rtol:e}: max |t - t_ref| {et:.2e} s, max |v - v_ref| {ev:.2e} m/s");
        errs.push(et);
    }
    assert!(
        errs[1] <= errs[0] / 10.0 && errs[2] <= errs[1] / 10.0,
        "{errs:?}"
    );
    assert!(errs[2] <= 1e-10, "{errs:?}");
}

/// Tsit45's steps are long enough that the observers' Hermite cubic on (v, a) over a whole step
/// dominates the peak-time error; handing over 4 sub-steps from the dense output must cut it
/// (measured: 5.0e-9 s -> 1.9e-10 s at rtol 1e-8, the cubic's error falling as m^-3), to within
/// twice the error of peaks located on the dense output itself (2.1e-10 s). Asserted: at
/// least a factor 5.
#[test]
fn tsit45_substeps_reduce_the_interpolation_error() {
    let chain = paper_chain(SMALL_N);
    let e = |m: u32| {
        let mut i = DiffsolIntegrator::with_substeps(Solver::Tsit45, &settings(1e-8), m);
        peak_errors(&run_with(&chain, &mut i, small_stop())).0
    };
    let (e1, e4) = (e(1), e(4));
    println!("tsit45 rtol 1e-8: peak-time error {e1:.2e} s (m = 1), {e4:.2e} s (m = 4)");
    assert!(e4 <= e1 / 5.0, "m = 1: {e1:.2e}, m = 4: {e4:.2e}");
}

/// A diffsol failure becomes a `RunError::Solver` naming the method and the time.
#[test]
fn solver_errors_are_mapped() {
    let chain = paper_chain(10);
    // A step-size floor above every step the problem allows is not reachable through Settings;
    // a stop time before the start is: diffsol refuses it.
    let mut i = DiffsolIntegrator::new(Solver::Bdf, &settings(1e-8));
    let s0 = striker(&chain);
    i.start(&chain, &s0).unwrap();
    let mut next = State::zeros(chain.len());
    let mut c = Counters::default();
    let e = i.step(&chain, &s0, &mut next, -1.0, &mut c).unwrap_err();
    match e {
        granchain::error::RunError::Solver { method, time, .. } => {
            assert_eq!(method, "bdf");
            assert_eq!(time, 0.0);
        }
        other => panic!("{other:?}"),
    }
}

/// Slow (about 35 s in release, most of it the reference): the paper chain (gamma 0.5,
/// N = 400, striker 1 m/s), time at which the leading peak reaches bead 200, BDF against
/// velocity Verlet at dt = 1e-9 s (15.2444235 ms; its own error, from dt = 2e-9 and second
/// order, is 5e-11 relative).
///
/// Measured relative errors of BDF: 8.3e-6 (rtol 1e-8), 1.24e-7 (1e-10), 1.35e-8 (1e-11),
/// 1.4e-9 (1e-12): proportional to rtol below 1e-10. So rtol 1e-10 does NOT reach the required
/// 1e-7 on this chain (the weighted RMS norm over 800 states holds the few beads of the pulse
/// loosely, docs/numerics.md, tolerances); rtol 1e-11 does. Asserted: rtol 1e-10 within 2e-7, rtol
/// 1e-11 within 1e-7, and the error falling at least 5-fold from 1e-10 to 1e-11.
#[test]
#[ignore = "slow: ~35 s (velocity Verlet at dt = 1e-9 on N = 400)"]
fn bdf_paper_chain_arrival_at_bead_200() {
    let chain = paper_chain(400);
    let stop = Stop {
        end_time: None,
        peak_passed_bead: Some(199),
    };
    let t_ref = run_with(&chain, verlet(1e-9).as_mut(), stop)
        .peaks
        .first(199)
        .unwrap()
        .time;
    let rel = |rtol: f64| {
        let mut i = DiffsolIntegrator::new(Solver::Bdf, &settings(rtol));
        let t = run_with(&chain, &mut i, stop)
            .peaks
            .first(199)
            .unwrap()
            .time;
        let e = t / t_ref - 1.0;
        println!(
            "bdf rtol {rtol:e}: t_200 = {t:.12e} s, reference {t_ref:.12e} s, relative {e:+.2e}"
        );
        e.abs()
    };
    let (e10, e11) = (rel(1e-10), rel(1e-11));
    assert!(e10 <= 2e-7, "rtol 1e-10: {e10:.2e}");
    assert!(e11 <= 1e-7, "rtol 1e-11: {e11:.2e}");
    assert!(e11 <= e10 / 5.0, "{e10:.2e} -> {e11:.2e}");
}

/// Study behind `default_substeps` (about 10 s): largest first-peak time and velocity errors
/// of beads 2..50 on the N = 100 chain for 1, 2, 3 and 4 sub-steps per internal step.
#[test]
#[ignore = "study: prints the table of diffsol_adapter::default_substeps (~10 s)"]
fn substep_study() {
    let chain = paper_chain(SMALL_N);
    for (solver, name) in SOLVERS {
        for rtol in [1e-6, 1e-8, 1e-10] {
            for m in [1, 2, 3, 4] {
                let mut i = DiffsolIntegrator::with_substeps(solver, &settings(rtol), m);
                let out = run_with(&chain, &mut i, small_stop());
                let (et, ev) = peak_errors(&out);
                let c = out.stats.counters;
                println!(
                    "{name:9} rtol {rtol:.0e} m {m}: max|t - t_ref| {et:.2e} s, max|v - v_ref| {ev:.2e} m/s, steps {}, force evaluations {}",
                    c.steps, c.force_evaluations
                );
            }
        }
    }
}

/// The smooth problem of tests/methods_order_smooth.rs: the paper's chain, N = 8, precompressed
/// by F0 = 1000 N, bead 1 struck at 0.01 m/s, to T = 0.4 ms; every contact stays closed (the
/// dynamic overlap change is ~2.4e-7 m against d0 = 1.59e-5 m), so the right-hand side is
/// analytic and a method's classical order is observable.
const SMOOTH_F0: f64 = 1000.0;
const SMOOTH_V1: f64 = 0.01;
const SMOOTH_T: f64 = 4e-4;

fn smooth_chain() -> Chain {
    ChainBuilder::alternating(8, 0.5, R, RHO, STEEL)
        .precompression(SMOOTH_F0)
        .build()
        .unwrap()
}

/// Integrate `m` from the struck smooth chain to SMOOTH_T exactly (the last step is cut to
/// land on it); the final state and the counters.
fn smooth_run(chain: &Chain, m: &mut dyn Integrator) -> (State, Counters) {
    let mut v = vec![0.0; chain.len()];
    v[0] = SMOOTH_V1;
    let mut cur = State::at_rest_with_velocities(chain, v);
    let mut next = State::zeros(chain.len());
    let mut c = Counters::default();
    m.start(chain, &cur).unwrap();
    while cur.t < SMOOTH_T {
        m.step(chain, &cur, &mut next, SMOOTH_T, &mut c).unwrap();
        std::mem::swap(&mut cur, &mut next);
    }
    assert!(
        (cur.t - SMOOTH_T).abs() <= 1e-12 * SMOOTH_T,
        "ended at {}",
        cur.t
    );
    (cur, c)
}

/// `max|x - x_ref| / max|x_ref| + max|v - v_ref| / v1`, as in tests/methods_order_smooth.rs.
fn smooth_error(s: &State, r: &State) -> f64 {
    let max = |a: &[f64]| a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let d = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
    };
    d(&s.x, &r.x) / max(&r.x) + d(&s.v, &r.v) / SMOOTH_V1
}

/// Least-squares slope of ln y against ln x.
fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    granchain::numerics::fit::log_log_slope(x, y)
}

/// The rtol levels of the order measurement: the short CI set, or the long study.
fn measure_diffsol_orders(rtols: &[f64]) -> Vec<(&'static MethodInfo, f64, String)> {
    let chain = smooth_chain();
    // Reference: Yoshida 8 at dt = 2e-8 s (20 000 steps), which tests/methods_order_smooth.rs
    // checks against RK4 at 5e-9 s to < 2e-13; the smallest error entering a fit below is
    // asserted to be 30x above that (6e-12).
    let y8 = integrators::find("yoshida8").unwrap();
    let (reference, _) = smooth_run(
        &chain,
        (y8.make)(&Settings {
            dt: 2e-8,
            rtol: 1e-8,
            atol: None,
        })
        .as_mut(),
    );
    let mut out = Vec::new();
    // The diffsol methods, from the registry: adaptive (steps chosen by an error estimate)
    // with an opaque scheme (their order is not derived from a table granchain holds, so it
    // is measured here; the embedded pairs' orders follow from their tableaus,
    // tests/methods_adaptive_tableaus.rs).
    for m in integrators::METHODS.iter().filter(|m| {
        m.info.step_control == integrators::StepControl::Adaptive
            && matches!(m.scheme, integrators::Scheme::Opaque)
    }) {
        let mut work = Vec::new();
        let mut errs = Vec::new();
        let mut line = String::new();
        for &rtol in rtols {
            let (s, c) = smooth_run(&chain, (m.make)(&settings(rtol)).as_mut());
            let e = smooth_error(&s, &reference);
            // Work: force evaluations of the solver's steps (diffsol's rhs calls, counted
            // with the observers' one evaluation per sub-step, which is proportional to the
            // steps). The effective step T / steps gives the same slopes to within 0.1 here.
            work.push(c.force_evaluations as f64);
            errs.push(e);
            line += &format!(
                " rtol {rtol:.0e}: e {e:.2e} ({} evals, {} steps);",
                c.force_evaluations, c.steps
            );
        }
        let fit: Vec<usize> = (0..errs.len()).filter(|&i| errs[i] > 6e-12).collect();
        let w: Vec<f64> = fit.iter().map(|&i| work[i]).collect();
        let e: Vec<f64> = fit.iter().map(|&i| errs[i]).collect();
        let p = if fit.len() >= 3 {
            -loglog_slope(&w, &e)
        } else {
            f64::NAN
        };
        out.push((&m.info, p, line));
    }
    out
}

/// The claimed (registry) order of each diffsol method, measured on a smooth problem.
///
/// What "order" means for an adaptive method: the step is chosen, not set, so there is no
/// dt to refine. Refining rtol, a method of order p that holds its local error near rtol
/// takes steps h ~ rtol^{1/(p+1)} and reaches a global error ~ h^p; so error against work
/// (force evaluations ~ T / h) falls with slope -p, whatever the controller's constants.
/// That slope, fitted over the rtol levels whose error is above the reference's floor, is
/// the observed order. It is a lower estimate for the implicit methods: their work also
/// counts Newton iterations, which grow slowly as rtol falls, and the variable-order BDF
/// (claimed 5, its largest order) spends part of the run at lower orders while it builds
/// its history.
///
/// Band: the observed order must be at least claim - 1 (a method that lost one order, e.g.
/// a wrong coefficient in an embedded error estimate that makes it of order p - 1, fails);
/// for a method that varies its order (the registry's `variable_order`: BDF) at least 3 (its
/// lowest orders 1-2 used throughout would fail).
/// It is not bounded above: a controller that takes smaller steps than needed shows a
/// higher slope over a finite rtol range.
///
/// Measured (rtol 1e-4 .. 1e-10, the ignored study; the CI set 1e-5 .. 1e-8 within 0.3):
/// bdf 6.1 (claim 5), tr-bdf2 2.04 (2), esdirk34 3.04 (3), tsit45 6.1 (claim 5: the pair
/// propagates its fifth-order solution, and its error falls about as rtol while its steps grow
/// only as rtol^{-1/6}). The errors run from 1e-2 down to 5e-10, all above the reference's
/// floor.
#[test]
fn diffsol_orders_measured_on_a_smooth_chain() {
    let rows = measure_diffsol_orders(&[1e-5, 1e-6, 1e-7, 1e-8]);
    check_orders(&rows);
}

/// The same over rtol 1e-4 .. 1e-10 (seven levels), for the table in the closing notes.
#[test]
#[ignore = "study: ~30 s, seven rtol levels per diffsol method"]
fn diffsol_orders_study() {
    let rows = measure_diffsol_orders(&[1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]);
    check_orders(&rows);
}

/// The observed order a method that varies its order (`MethodInfo::variable_order`) must
/// reach (the band in the docs of `diffsol_orders_measured_on_a_smooth_chain`): its lowest
/// orders 1-2 used throughout would fail.
const VARIABLE_ORDER_FLOOR: f64 = 3.0;

fn check_orders(rows: &[(&'static MethodInfo, f64, String)]) {
    assert!(
        rows.len() >= 4,
        "the registry lost diffsol methods: {}",
        rows.len()
    );
    let mut failures = Vec::new();
    for (info, p, line) in rows {
        let (name, claim) = (info.name, info.order);
        println!("{name}: claimed {claim}, observed {p:.2};{line}");
        let floor = if info.variable_order {
            VARIABLE_ORDER_FLOOR
        } else {
            claim as f64 - 1.0
        };
        if !(p.is_finite() && *p >= floor) {
            failures.push(format!(
                "{name}: observed order {p:.2} < {floor} (claim {claim})"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
