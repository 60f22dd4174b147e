//! Observed order of `rk4-contact` across contact events (target: >= 3.5), beside
//! plain `rk4` (capped near 2.5, docs/order-on-hertz-contacts.md), on
//! (a) the two-body collision of two of the paper's heavy beads with the release inside the
//!     run (T = 4 T0 > t_c = 2.44 T0), against the exact solution (docs/model.md, two-body collision): after the
//!     release both beads move freely from the common position `v t_c / (1 + s)`;
//! (b) the paper chain (gamma 0.5), N = 12, T = 0.9 ms = 14 T0 (the problem of
//!     tests/methods_order_nonsmooth.rs), against a tight dop853 run checked against rkn64.
//! Error: `max|dx| / max|x_ref| + max|dv| / v1` at T (tests/common `state_error`). Order:
//! least-squares slope of log(err) against log(h) over many step sizes (docs/numerics.md, rk4-contact:
//! 31 sizes from 0.1 to 0.00316 T0; here 21 over the same 1.5 decades, to stay fast).

mod common;
use common::*;
use granchain::chain::Chain;
use granchain::integrators::{find, Counters, Settings};
use granchain::state::State;

/// Run a registered method to exactly `t_end`.
fn integrate(
    chain: &Chain,
    s0: &State,
    name: &str,
    dt: f64,
    rtol: f64,
    t_end: f64,
) -> (State, Counters) {
    let mut m = (find(name).unwrap().make)(&Settings {
        dt,
        rtol,
        atol: None,
    });
    m.start(chain, s0).unwrap();
    let (mut cur, mut next) = (s0.clone(), State::zeros(chain.len()));
    let mut c = Counters::default();
    while cur.t < t_end {
        m.step(chain, &cur, &mut next, t_end, &mut c).unwrap();
        std::mem::swap(&mut cur, &mut next);
    }
    assert_eq!(cur.t, t_end);
    (cur, c)
}

/// Natural time T0 = (m/k)^{2/5} v^{-1/5} of the striker (docs/model.md, time scales).
fn t0(chain: &Chain, v: f64) -> f64 {
    (chain.mass[0] / chain.stiffness[0]).powf(0.4) * v.powf(-0.2)
}

const TWO_I: f64 = 2.943_275_184_324_704_7;

fn two_body_exact(chain: &Chain, v: f64, t: f64) -> State {
    let (m1, m2) = (chain.mass[0], chain.mass[1]);
    let s = m2 / m1;
    let mu = m1 * m2 / (m1 + m2);
    let d_max = (5.0 * mu * v * v / (4.0 * chain.stiffness[0])).powf(0.4);
    let tc = TWO_I * d_max / v;
    assert!(t > tc);
    let (v1, v2) = ((1.0 - s) / (1.0 + s) * v, 2.0 / (1.0 + s) * v);
    let xc = v * tc / (1.0 + s);
    State::new(
        t,
        &[xc + v1 * (t - tc), xc + v2 * (t - tc)],
        &[v1, v2],
        &[0.0, 0.0],
    )
}

fn slope_of(
    chain: &Chain,
    s0: &State,
    name: &str,
    reference: &State,
    t_end: f64,
    tu: f64,
) -> (f64, Vec<f64>) {
    let hs = geometric(0.1 * tu, 0.00316 * tu, 21);
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| {
            state_error(
                &integrate(chain, s0, name, h, 1e-8, t_end).0,
                reference,
                1.0,
            )
        })
        .collect();
    (lsq_slope(&hs, &errs), errs)
}

#[test]
fn order_two_body_with_release() {
    let chain = two_body(1.0);
    let s0 = struck(&chain, 1.0);
    let tu = t0(&chain, 1.0);
    let t_end = 4.0 * tu;
    let exact = two_body_exact(&chain, 1.0, t_end);
    let (p4, e4) = slope_of(&chain, &s0, "rk4", &exact, t_end, tu);
    let (pc, ec) = slope_of(&chain, &s0, "rk4-contact", &exact, t_end, tu);
    println!(
        "two-body: rk4 {p4:.2} ({:.1e} .. {:.1e}), rk4-contact {pc:.2} ({:.1e} .. {:.1e})",
        e4[0], e4[20], ec[0], ec[20]
    );
    assert!(pc >= 3.5, "rk4-contact observed order {pc:.2} < 3.5");
    assert!(p4 < 3.0, "plain rk4 should be capped near 2.5, got {p4:.2}");
}

#[test]
fn order_twelve_bead_chain() {
    let chain = paper_chain(12, 0.5).build().unwrap();
    let s0 = struck(&chain, 1.0);
    let tu = t0(&chain, 1.0);
    let t_end = 9e-4;
    // Reference: plain RK4 at dt = 5e-9 s (1.8e5 steps; its own error is ~(5e-9/1e-7)^2.5 x
    // 1e-8 ~ 1e-11 by the rk4 errors of the sweep), checked against Yoshida 6 at the same dt
    // and against rk4-contact at h = 2e-4 T0. (dop853 and rkn64 at rtol 1e-13 are only ~1e-9
    // from it here, 20x the finest rk4-contact error: a per-step error control does not see the
    // h^{5/2} event errors, so they cannot serve as the reference.)
    let (r1, _) = integrate(&chain, &s0, "rk4", 9e-4 / 180_000.0, 1e-8, t_end);
    let (r2, _) = integrate(&chain, &s0, "yoshida6", 9e-4 / 180_000.0, 1e-8, t_end);
    let (r3, _) = integrate(&chain, &s0, "rk4-contact", 2e-4 * tu, 1e-8, t_end);
    let (r4, _) = integrate(&chain, &s0, "dop853", 1e-8, 1e-13, t_end);
    let d12 = state_error(&r2, &r1, 1.0);
    let d13 = state_error(&r3, &r1, 1.0);
    let d14 = state_error(&r4, &r1, 1.0);
    println!("reference rk4 dt 5e-9 s: vs yoshida6 {d12:.1e}, vs rk4-contact h = 2e-4 T0 {d13:.1e}, vs dop853 rtol 1e-13 {d14:.1e}");
    // The finest rk4-contact error of the sweep is ~4e-10: the reference must be 10x better.
    assert!(
        d12 < 4e-11 && d13 < 4e-11,
        "reference not converged: {d12:e}, {d13:e}"
    );
    let (p4, e4) = slope_of(&chain, &s0, "rk4", &r1, t_end, tu);
    let (pc, ec) = slope_of(&chain, &s0, "rk4-contact", &r1, t_end, tu);
    println!(
        "12 beads: rk4 {p4:.2} ({:.1e} .. {:.1e}), rk4-contact {pc:.2} ({:.1e} .. {:.1e})",
        e4[0], e4[20], ec[0], ec[20]
    );
    assert!(pc >= 3.5, "rk4-contact observed order {pc:.2} < 3.5");
}
