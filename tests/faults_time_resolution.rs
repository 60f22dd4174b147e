//! Times are absolute doubles: far from t = 0 their spacing outgrows a step. A run that starts
//! there is refused before its first step, a step that does not advance the time stops the
//! run, and an adaptive pair whose step shrinks below what the time resolves says so. Before
//! these checks such runs stepped without end (rk4-contact, fixed steps of zero length),
//! blamed the step size ("try a smaller dt"), or drifted silently (with the pairs and
//! diffsol's solvers from t = 1e9 s bead 1 ended 6e-4 to 7e-2 relative away from where the
//! same run from t = 0 put it).

mod common;
use common::*;
use granchain::chain::Chain;
use granchain::error::{time_spacing, RunError, TIME_RESOLUTION};
use granchain::integrators::scales::CollisionScales;
use granchain::integrators::{
    Counters, Integrator, MethodInfo, Scheme, Settings, StepControl, METHODS,
};
use granchain::run::{run, Observe, RunOutput, Stop};
use granchain::state::State;

fn settings_for(info: &MethodInfo) -> Settings {
    Settings {
        // A method stepping in event windows takes dt as its step, the others as their step
        // or first step.
        dt: if info.step_control == StepControl::EventWindows {
            2e-7
        } else {
            1e-7
        },
        rtol: 1e-8,
        atol: None,
    }
}

fn run_from(chain: &Chain, t0: f64, method: &mut dyn Integrator) -> Result<RunOutput, RunError> {
    let mut s0 = struck(chain, 1.0);
    s0.t = t0;
    let stop = Stop {
        end_time: Some(t0 + 5e-4),
        peak_passed_bead: None,
    };
    run(chain, s0, method, stop, &Observe::default(), None)
}

/// Every method refuses a start at t = 1e6 s (doubles 1.2e-10 s apart, 2.2e-6 of this chain's
/// collision time scale of 5.3e-5 s, against the 9.3e-10 allowed), naming the time and the
/// spacing; and runs from t = 1 s, where the spacing is 2.2e-16 s, to the same end state as
/// from t = 0. The time's rounding perturbs each step of 1e-7 s there by at most 2.2e-9 of
/// itself (the fixed-step clock forms t0 + n dt and steps by the differences), and the end
/// states must agree to 1e-6 relative: from t = 1e9 s they differed by up to 7e-2.
#[test]
fn a_start_far_from_zero_is_refused_and_one_near_it_is_not() {
    let chain = paper_chain(20, 0.5).build().unwrap();
    let scale = CollisionScales::of(&chain, &struck(&chain, 1.0)).time();
    assert!(time_spacing(1e6) > TIME_RESOLUTION * scale);
    assert!(time_spacing(1.0) < TIME_RESOLUTION * scale);
    for m in METHODS {
        let name = m.info.name;
        let s = settings_for(&m.info);
        match run_from(&chain, 1e6, (m.make)(&s).as_mut()) {
            Err(e @ RunError::TimeResolution { scale: Some(_), .. }) => {
                let msg = e.to_string();
                assert!(
                    msg.contains("t = 1e6 s")
                        && msg.contains("1.164e-10 s")
                        && msg.contains("t = 0"),
                    "{name}: {msg}"
                );
            }
            other => panic!("{name}: a start at t = 1e6 s gave {:?}", other.err()),
        }
        let from_zero = run_from(&chain, 0.0, (m.make)(&s).as_mut())
            .unwrap_or_else(|e| panic!("{name} from t = 0: {e}"));
        let from_one = run_from(&chain, 1.0, (m.make)(&s).as_mut())
            .unwrap_or_else(|e| panic!("{name} from t = 1 s: {e}"));
        assert_eq!(from_one.final_state.t, 1.0 + 5e-4, "{name}");
        let (a, b) = (&from_zero.final_state, &from_one.final_state);
        let x_scale = a.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let v_scale = a.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..chain.len() {
            assert!(
                (a.x[i] - b.x[i]).abs() <= 1e-6 * x_scale
                    && (a.v[i] - b.v[i]).abs() <= 1e-6 * v_scale,
                "{name}: bead {} ends at x {:e}, v {:e} from t = 1 s, x {:e}, v {:e} from t = 0",
                i + 1,
                b.x[i],
                b.v[i],
                a.x[i],
                a.v[i]
            );
        }
    }
}

/// A method (here a stand-in) whose step leaves the time where it was stops the run with the
/// time and the spacing there: the driver looped for ever on such steps, since `t_max` was
/// never reached.
#[test]
fn a_step_that_does_not_advance_the_time_stops_the_run() {
    struct Stuck;
    static INFO: MethodInfo = MethodInfo {
        name: "stuck",
        summary: "a step that leaves the time unchanged",
        order: 1,
        ..MethodInfo::DERIVED
    };
    impl Integrator for Stuck {
        fn info(&self) -> &'static MethodInfo {
            &INFO
        }
        fn step(
            &mut self,
            _: &Chain,
            cur: &State,
            next: &mut State,
            _: f64,
            c: &mut Counters,
        ) -> Result<(), RunError> {
            next.copy_from(cur);
            c.steps += 1;
            Ok(())
        }
    }
    let chain = paper_chain(20, 0.5).build().unwrap();
    match run_from(&chain, 0.25, &mut Stuck) {
        Err(e @ RunError::TimeResolution { scale: None, .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("stuck") && msg.contains("t = 2.500000e-1 s"),
                "{msg}"
            );
        }
        other => panic!("a stuck step gave {:?}", other.err()),
    }
}

/// An embedded pair stepped directly (no driver, so no start check) from t = 1e12 s, where
/// doubles are 1.2e-4 s apart, more than twice the collision time scale (5.3e-5 s): the
/// controller shrinks a first step of 1e-3 s until `t + h == t`, and must then fail with the
/// time and the spacing. It used to accept the last rejected attempt and go on.
#[test]
fn a_pair_whose_step_falls_below_the_time_resolution_fails() {
    let chain = paper_chain(20, 0.5).build().unwrap();
    let mut s0 = struck(&chain, 1.0);
    s0.t = 1e12;
    for m in METHODS
        .iter()
        .filter(|m| matches!(m.scheme, Scheme::EmbeddedPair(_)))
    {
        let name = m.info.name;
        let s = Settings {
            dt: 1e-3,
            rtol: 1e-8,
            atol: None,
        };
        let mut meth = (m.make)(&s);
        meth.start(&chain, &s0).unwrap();
        let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
        let mut c = Counters::default();
        let mut failed = None;
        for _ in 0..1000 {
            if let Err(e) = meth.step(&chain, &cur, &mut next, 1e12 + 1.0, &mut c) {
                failed = Some(e);
                break;
            }
            std::mem::swap(&mut cur, &mut next);
        }
        match failed {
            Some(RunError::TimeResolution {
                time,
                spacing,
                scale: None,
                ..
            }) => {
                assert_eq!(spacing, time_spacing(time), "{name}");
                assert!(time >= 1e12 && spacing > 1e-4, "{name}: {time} {spacing}");
            }
            other => panic!("{name}: 1000 steps from t = 1e12 s gave {other:?}"),
        }
    }
}
