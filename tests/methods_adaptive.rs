//! granchain's own adaptive methods: the embedded pairs (dopri5, dopri5-release, dop853, dop853-release, rkn64) and
//! rk4-contact: honest work counts, two-body collision, agreement with velocity Verlet.

mod common;
use common::*;
use granchain::chain::{Chain, ChainBuilder};
use granchain::config::Config;
use granchain::error::RunError;
use granchain::integrators::embedded::{Embedded, NystromPair, Options};
use granchain::integrators::rk4_contact::Rk4Contact;
use granchain::integrators::{
    find, Counters, Integrator, MethodEntry, Scheme, Settings, StepControl, METHODS,
};
use granchain::run::{run, Observe, RunOutput, Stop};
use granchain::state::State;

/// granchain's own adaptive methods, from the registry: the embedded pairs and the methods
/// stepping in event windows (so a new one is picked up without an edit here).
fn own_adaptive() -> Vec<&'static MethodEntry> {
    METHODS
        .iter()
        .filter(|m| {
            matches!(m.scheme, Scheme::EmbeddedPair(_))
                || m.info.step_control == StepControl::EventWindows
        })
        .collect()
}

fn event_windows(name: &str) -> bool {
    find(name).unwrap().info.step_control == StepControl::EventWindows
}

fn settings_for(name: &str, rtol: f64) -> Settings {
    Settings {
        // A method stepping in event windows (rk4-contact) takes dt as its step; the pairs
        // take it as the first step.
        dt: if event_windows(name) { 2e-7 } else { 1e-8 },
        rtol,
        atol: None,
    }
}

/// accepted + rejected = attempted, and evaluations = (s - 1) accepted + (s - 1 or s - 2)
/// rejected, exactly (+ one per observer sub-step with `substep_forces`; none by default: an
/// inner point's `a` is the interpolant's); `next.a` = accelerations(next.x) bitwise after
/// every step end handed out (and every inner point with `substep_forces`); time strictly
/// increasing and ending on t_max.
#[test]
fn counts_add_up() {
    let chain = paper_chain(40, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    let t_max = 1.5e-3; // the pulse passes ~20 beads: releases and reclosings in the tail
    let mut a = vec![0.0; chain.len()];
    // Every distinct pair of the registry, with and without landing on releases and with and
    // without a force evaluation per inner sub-step point.
    let mut pairs: Vec<(&str, NystromPair)> = Vec::new();
    for m in METHODS {
        if let Scheme::EmbeddedPair(p) = m.scheme {
            if !pairs.iter().any(|(_, q)| *q == p()) {
                pairs.push((m.info.name, p()));
            }
        }
    }
    assert!(pairs.len() >= 3, "dopri5, dop853 and rkn64 are registered");
    let runs = pairs.iter().flat_map(|(name, pair)| {
        [(false, false), (true, false), (false, true), (true, true)]
            .map(|(land, forces)| (*name, pair.clone(), land, forces))
    });
    for (name, pair, land, forces) in runs {
        let entry = find(name).unwrap();
        let opts = Options {
            land_releases: land,
            substep_forces: forces,
            ..Options::default()
        };
        let mut m = Embedded::new(&entry.info, pair.clone(), &settings_for(name, 1e-9), opts);
        m.start(&chain, &s0).unwrap();
        let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
        let mut c = Counters::default();
        let mut handed = 0u64;
        while cur.t < t_max {
            m.step(&chain, &cur, &mut next, t_max, &mut c).unwrap();
            assert!(next.t > cur.t && next.t <= t_max, "{name}: time");
            if forces || !m.interpolated() {
                chain.accelerations(&next.x, &mut a);
                assert_eq!(a[..], next.a[..], "{name}: next.a");
            }
            std::mem::swap(&mut cur, &mut next);
            handed += 1;
        }
        assert_eq!(cur.t, t_max);
        let st = m.stats();
        let attempts = st.accepted + st.error_rejections + st.landings;
        assert_eq!(c.steps, st.accepted, "{name}: accepted");
        assert_eq!(
            c.rejected_steps,
            st.error_rejections + st.landings,
            "{name}"
        );
        assert_eq!(c.steps + c.rejected_steps, attempts, "{name}: attempts");
        assert_eq!(
            handed,
            st.accepted + st.substeps,
            "{name}: steps handed out"
        );
        // A landing discards an attempt that was complete (it passed the error test and its last
        // stage was evaluated): it costs what an accepted attempt costs.
        let sub = if forces { st.substeps } else { 0 };
        assert_eq!(st.substep_evaluations, sub, "{name}: sub-step evaluations");
        let want = pair.evaluations(st.accepted + st.landings, st.error_rejections) + sub;
        assert_eq!(c.force_evaluations, want, "{name}: evaluations");
        assert!(st.substeps > 0, "{name}: the test should see sub-steps");
        assert!(
            c.rejected_steps > 0,
            "{name}: the test should see rejections"
        );
        if land {
            assert!(st.landings > 0, "{name}: the test should see landings");
        }
        println!(
            "{name:15} forces {forces:5} accepted {} rejected {} (landings {}) sub-steps {} evaluations {}",
            c.steps, c.rejected_steps, st.landings, st.substeps, c.force_evaluations
        );
    }
    // rk4-contact: 4 evaluations per produced step; produced = handed out + discarded by
    // rollbacks and Newton corrections (rejected) + still queued (look-ahead) at the end.
    let mut m = Rk4Contact::new(2e-7, 0.3);
    m.start(&chain, &s0).unwrap();
    let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
    let mut c = Counters::default();
    while cur.t < t_max {
        m.step(&chain, &cur, &mut next, t_max, &mut c).unwrap();
        assert!(next.t > cur.t, "rk4-contact: time");
        chain.accelerations(&next.x, &mut a);
        assert_eq!(a[..], next.a[..], "rk4-contact: next.a");
        std::mem::swap(&mut cur, &mut next);
    }
    assert_eq!(cur.t, t_max);
    let produced = c.steps + c.rejected_steps + m.queued() as u64;
    assert_eq!(c.force_evaluations, 4 * produced);
    assert!(
        m.rollbacks > 0 && m.events > 0,
        "rk4-contact: events expected"
    );
    println!(
        "rk4-contact     handed {} rejected {} queued {} events {} evaluations {}",
        c.steps,
        c.rejected_steps,
        m.queued(),
        m.events,
        c.force_evaluations
    );
}

/// Two-body collision (docs/model.md, two-body collision), s in {0.1, 1, 10}: v2'/v to 1e-6, t_c to 1e-4,
/// delta_max to 1e-6 (the criteria of tests/physics_two_body.rs) at rtol 1e-9 (rk4-contact at
/// h = 2e-7 s, the step plain rk4 needs there with margin).
#[test]
fn two_body_new_methods() {
    let m = granchain::chain::builder_sphere_mass(DENSITY, RADIUS);
    let mut failures = vec![];
    for entry in own_adaptive() {
        let name = entry.info.name;
        for s in [0.1, 1.0, 10.0] {
            let chain = ChainBuilder::explicit(vec![m, s * m], vec![RADIUS; 2], vec![STEEL; 2])
                .build()
                .unwrap();
            let k = chain.stiffness[0];
            let mu = s * m / (1.0 + s);
            let d_max = (5.0 * mu / (4.0 * k)).powf(0.4);
            let t_c = 2.943_275_184_324_704_7 * d_max;
            let observe = Observe {
                contacts: vec![0],
                invariants_every: 16,
                invariants_interval: None,
                ..Default::default()
            };
            let stop = Stop {
                end_time: Some(1.2 * t_c),
                peak_passed_bead: None,
            };
            let mut meth = (find(name).unwrap().make)(&settings_for(name, 1e-9));
            let out = run(
                &chain,
                struck(&chain, 1.0),
                meth.as_mut(),
                stop,
                &observe,
                None,
            )
            .unwrap();
            let h = &out.contacts.histories[0];
            assert_eq!(h.releases.len(), 1, "{name} s {s}: {:?}", h.releases);
            let e_v = out.final_state.v[1] / (2.0 / (1.0 + s)) - 1.0;
            let e_t = (h.releases[0] - h.closings[0]) / t_c - 1.0;
            let e_d = h.max_overlap / d_max - 1.0;
            println!("{name:15} s {s:4}: v2 {e_v:+.1e} t_c {e_t:+.1e} d_max {e_d:+.1e}");
            if e_v.abs() > 1e-6 || e_t.abs() > 1e-4 || e_d.abs() > 1e-6 {
                failures.push(format!("{name} s {s}: {e_v:e} {e_t:e} {e_d:e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Arrival of the leading peak at bead 50 of the N = 60 paper chain (tests/methods_agreement.rs, fast
/// variant), against velocity Verlet at dt = 1e-9 s (error ~5e-11 relative): within 1e-7 at
/// rtol 1e-9 (rk4-contact: h = 1e-7 s, rk4's "finest tested" step there).
#[test]
fn arrival_agrees_bead_50() {
    let arrival = |method: &str, dt: f64, rtol: f64| {
        let mut cfg = Config::default();
        cfg.chain.beads = 60;
        cfg.stop.peak_passed_bead = Some(50);
        cfg.observe.snapshot_beads.clear();
        cfg.observe.series_beads.clear();
        cfg.observe.series_interval = None;
        cfg.integrator.method = method.into();
        cfg.integrator.dt = dt;
        cfg.integrator.rtol = rtol;
        let out = run_config(&cfg);
        out.peaks.first(49).unwrap().time
    };
    let t_ref = arrival("velocity-verlet", 1e-9, 1e-9);
    let mut failures = vec![];
    for entry in own_adaptive() {
        let name = entry.info.name;
        let dt = if event_windows(name) { 1e-7 } else { 1e-8 };
        let t = arrival(name, dt, 1e-9);
        let rel = (t - t_ref) / t_ref;
        println!("{name:15} t_50 = {t:.12e}  rel {rel:+.2e}");
        if rel.abs() > 1e-7 {
            failures.push(format!("{name}: {rel:e}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// `method` on `chain` struck at 1 m/s until `end_time`, default observers.
fn struck_until(
    chain: &Chain,
    method: &mut dyn Integrator,
    end_time: f64,
) -> Result<RunOutput, RunError> {
    let stop = Stop {
        end_time: Some(end_time),
        peak_passed_bead: None,
    };
    run(
        chain,
        struck(chain, 1.0),
        method,
        stop,
        &Observe::default(),
        None,
    )
}

/// A first step absurdly long for the contacts (dt = end time = 1e150 s) overflows the
/// stages, and the error norm comes out NaN. The controller must reject such an attempt and
/// shrink the step: it used to keep the step (a NaN norm gave the largest factor, capped at 1
/// after a rejection) and retake the same attempt for ever, and DOP853's combined norm read
/// NaN as zero and accepted it. So each pair must come back (a worker thread with a deadline,
/// the hang's symptom) and not fail on a non-finite state at its first step.
#[test]
fn overflowing_first_step_is_rejected() {
    for m in METHODS
        .iter()
        .filter(|m| matches!(m.scheme, Scheme::EmbeddedPair(_)))
    {
        let (name, make) = (m.info.name, m.make);
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let chain = paper_chain(20, 1.0).build().unwrap();
            let s = Settings {
                dt: 1e150,
                rtol: 1e-6,
                atol: None,
            };
            let r = struck_until(&chain, make(&s).as_mut(), 1e150);
            let _ = tx.send(r.err());
        });
        let err = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .unwrap_or_else(|_| panic!("{name}: no return within 60 s from a 1e150 s first step"));
        assert!(
            !matches!(err, Some(RunError::NonFinite { step: 1, .. })),
            "{name} accepted an overflowed first step: {err:?}"
        );
    }
}

/// An end time no run can reach is refused at once, by every method, with the bound in the
/// message: a free-flying chain could otherwise only creep towards it (steps are capped where
/// their square stays finite), and a run to 1e160 s took seconds to minutes.
#[test]
fn an_unreachable_end_time_is_refused() {
    use granchain::run::MAX_END_TIME;
    let chain = paper_chain(20, 1.0).build().unwrap();
    for m in METHODS.iter() {
        let s = Settings {
            dt: 1e-6,
            rtol: 1e-6,
            atol: None,
        };
        let mut meth = (m.make)(&s);
        for end in [1e160, f64::INFINITY, f64::NAN] {
            match struck_until(&chain, meth.as_mut(), end) {
                Err(RunError::InvalidStop { message }) => assert!(
                    message.contains("stop.end_time")
                        && message.contains(&format!("{MAX_END_TIME:e}")),
                    "{}: {message}",
                    m.info.name
                ),
                other => panic!("{}: end_time {end}: {:?}", m.info.name, other.err()),
            }
        }
    }
}
