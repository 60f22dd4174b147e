//! The registry and the contract every method signs: names and docs, honest work counts,
//! `next.a` valid, exact time bookkeeping, the table-driven velocity Verlet bitwise equal to
//! the hand-fused one, and time reversibility exactly where it is claimed.

mod common;
use common::*;
use granchain::integrators::splitting::SplittingMethod;
use granchain::integrators::{
    find, velocity_verlet, Counters, Integrator, Scheme, StepControl, METHODS,
};
use granchain::state::State;

#[test]
fn names_unique_and_documented() {
    let mut names: Vec<&str> = METHODS.iter().map(|m| m.info.name).collect();
    for m in METHODS {
        let i = &m.info;
        assert!(
            !i.summary.trim().is_empty() && !i.citation.trim().is_empty(),
            "{}: docs",
            i.name
        );
        assert!(
            i.name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'),
            "{}: kebab-case",
            i.name
        );
        assert!(i.order >= 1, "{}: order", i.name);
        assert!(std::ptr::eq(find(i.name).unwrap(), m), "{}: find", i.name);
        if !i.adaptive && !i.implicit {
            assert!(
                i.evals_per_step >= 1,
                "{}: fixed-step methods state their evaluations",
                i.name
            );
        }
    }
    names.sort();
    let n = names.len();
    names.dedup();
    assert_eq!(names.len(), n, "duplicate method names");
    for expected in [
        "velocity-verlet",
        "leapfrog",
        "symplectic-euler",
        "forest-ruth",
        "pefrl",
        "yoshida6",
        "yoshida8",
        "rk4",
        "rkn4",
    ] {
        assert!(
            find(expected).is_ok(),
            "{expected} missing from the registry"
        );
    }
}

/// The facts the registry derives agree with the tables they come from, and every
/// fixed-step method carries its table (so the table-driven checks cannot skip it).
#[test]
fn derived_facts_follow_from_the_tables() {
    for m in METHODS {
        let i = &m.info;
        assert_eq!(
            i.adaptive,
            i.step_control.adaptive(),
            "{}: adaptive",
            i.name
        );
        match m.scheme {
            Scheme::Splitting(t) => {
                assert_eq!(i.evals_per_step, t().drifts.len() as u32, "{}", i.name)
            }
            Scheme::RungeKutta(t) => {
                assert_eq!(i.evals_per_step, t().stages() as u32, "{}", i.name)
            }
            Scheme::Nystrom(t) => assert_eq!(i.evals_per_step, t().stages() as u32, "{}", i.name),
            Scheme::EmbeddedPair(p) => {
                assert_eq!(i.order, p().order, "{}: order from the pair", i.name);
                assert_eq!(i.step_control, StepControl::Adaptive, "{}", i.name);
            }
            Scheme::Opaque => assert!(
                i.step_control != StepControl::Fixed,
                "{}: a fixed-step method must register its table",
                i.name
            ),
        }
        // The method reports the registered description, derived fields included.
        let made = (m.make)(&settings(1e-7));
        assert!(
            std::ptr::eq(made.info(), i),
            "{}: info() is the registry's",
            i.name
        );
    }
    // rk4-contact is driven by dt but its step sequence depends on the solution: it keeps
    // `adaptive` (study, advise, validation and the stability check treat it as before).
    let rc = find("rk4-contact").unwrap();
    assert_eq!(rc.info.step_control, StepControl::EventWindows);
    assert!(rc.info.adaptive && rc.info.evals_per_step == 0);
}

/// Every fixed-step method over 101 steps on a pulse in the paper chain (N = 16, dt = 1e-7):
/// `force_evaluations == evals_per_step * steps` exactly (so `granchain methods` tells the
/// truth), `next.a` is bitwise `accelerations(next.x)` after every step (the observers rely
/// on it), `t = n dt` exactly from the step counter, and a `t_max` that is not a multiple of
/// dt ends the run on `t_max` with one short step.
#[test]
fn work_counts_next_a_and_time() {
    let chain = paper_chain(16, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    let dt = 1e-7;
    let t_max = 100.5 * dt;
    let mut a = vec![0.0; chain.len()];
    for m in fixed_step_methods() {
        let name = m.info.name;
        let mut method = (m.make)(&settings(dt));
        method.start(&chain, &s0).unwrap();
        let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
        let mut c = Counters::default();
        while cur.t < t_max {
            method.step(&chain, &cur, &mut next, t_max, &mut c).unwrap();
            chain.accelerations(&next.x, &mut a);
            assert!(
                a[..] == next.a[..],
                "{name}: next.a is not accelerations(next.x) at step {}",
                c.steps
            );
            if c.steps <= 100 {
                assert_eq!(
                    next.t,
                    c.steps as f64 * dt,
                    "{name}: time at step {}",
                    c.steps
                );
            }
            std::mem::swap(&mut cur, &mut next);
        }
        assert_eq!(c.steps, 101, "{name}: steps");
        assert_eq!(cur.t, t_max, "{name}: must end exactly on t_max");
        assert_eq!(
            c.force_evaluations,
            m.info.evals_per_step as u64 * c.steps,
            "{name}: evaluations"
        );
        assert_eq!(
            (
                c.rejected_steps,
                c.jacobian_evaluations,
                c.lu_factorisations
            ),
            (0, 0, 0),
            "{name}"
        );
    }
}

/// The generic splitting engine with velocity Verlet's table performs the same floating-point
/// operations as the hand-fused velocity Verlet, so the two trajectories are bitwise equal:
/// 400 steps of 1e-7 s on the paper chain (N = 30) while the pulse forms (contacts closing,
/// the striker's contact releasing), t, x, v, a compared with `==` after every step.
#[test]
fn table_driven_velocity_verlet_is_bitwise_the_fused_one() {
    let chain = paper_chain(30, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    let dt = 1e-7;
    let mut fused = (velocity_verlet::ENTRY.make)(&settings(dt));
    let mut table: Box<dyn Integrator> = Box::new(SplittingMethod::new(
        &velocity_verlet::ENTRY.info,
        velocity_verlet::table(),
        dt,
    ));
    fused.start(&chain, &s0).unwrap();
    table.start(&chain, &s0).unwrap();
    let (mut a, mut b) = (s0.clone(), s0.clone());
    let (mut na, mut nb) = (State::zeros(chain.len()), State::zeros(chain.len()));
    let (mut ca, mut cb) = (Counters::default(), Counters::default());
    let t_max = 1.0;
    for step in 1..=400 {
        fused.step(&chain, &a, &mut na, t_max, &mut ca).unwrap();
        table.step(&chain, &b, &mut nb, t_max, &mut cb).unwrap();
        assert!(
            na == nb,
            "fused and table-driven velocity Verlet differ at step {step}"
        );
        std::mem::swap(&mut a, &mut na);
        std::mem::swap(&mut b, &mut nb);
    }
    assert_eq!(ca, cb);
    assert!(
        a.x.iter().any(|&x| x != 0.0) && a.v[0] < 0.9,
        "the test must exercise contacts"
    );
}

/// Time reversibility: from a mid-pulse state z (paper chain N = 16 after 300 steps of
/// 1e-7 s), run n = 300 steps of dt = 2e-6 s (0.03 T0), flip the velocities, run 300 more,
/// flip back; a symmetric method returns to z exactly in exact arithmetic (for any force
/// law), so only rounding is left: measured 1.5e-14 .. 5.4e-14 (relative, `state_error`);
/// asserted < 1e-12. Methods not flagged reversible miss by their local error accumulated
/// over 600 steps: measured RKN4 7.7e-8, RK4 2.8e-7, symplectic Euler 6e-2; asserted > 1e-9,
/// so a wrong flag in the registry fails one way or the other.
#[test]
fn reversible_exactly_where_claimed() {
    let chain = paper_chain(16, 0.5).build().unwrap();
    let vv = find("velocity-verlet").unwrap();
    let (z, _) = integrate_steps(&chain, &struck(&chain, 1.0), vv, 1e-7, 300, |_| {});
    let flip = |s: &State| {
        let mut s = s.clone();
        s.v.iter_mut().for_each(|v| *v = -*v);
        s
    };
    for m in fixed_step_methods() {
        let (fwd, _) = integrate_steps(&chain, &z, m, 2e-6, 300, |_| {});
        let (back, _) = integrate_steps(&chain, &flip(&fwd), m, 2e-6, 300, |_| {});
        let mut end = flip(&back);
        end.t = z.t;
        let e = state_error(&end, &z, 1.0);
        println!("{:18} reversibility defect {e:.2e}", m.info.name);
        if m.info.time_reversible {
            assert!(
                e < 1e-12,
                "{}: claimed reversible, returns with error {e:e}",
                m.info.name
            );
        } else {
            assert!(
                e > 1e-9,
                "{}: not flagged reversible, but returns to {e:e}",
                m.info.name
            );
        }
    }
}
