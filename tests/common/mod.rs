//! Helpers shared by the integration tests: the paper's beads, the registry's fixed-step
//! methods, a bare integration loop and the least-squares order fit.
#![allow(dead_code)]

pub mod slurm;

use granchain::chain::{Chain, ChainBuilder, Material};
use granchain::config::Config;
use granchain::integrators;
use granchain::integrators::{Counters, MethodEntry, Settings, METHODS};
use granchain::run::{self, Observe, RunOutput, Stop};
use granchain::state::State;

/// The paper's steel (docs/model.md).
pub const STEEL: Material = Material {
    youngs_modulus: 193e9,
    poisson_ratio: 0.3,
};
pub const RADIUS: f64 = 0.025;
pub const DENSITY: f64 = 7900.0;
pub const R: f64 = RADIUS;
pub const RHO: f64 = DENSITY;

/// The paper's alternating chain of `n` beads (odd heavy, even light).
pub fn paper_chain(n: usize, gamma: f64) -> ChainBuilder {
    ChainBuilder::alternating(n, gamma, RADIUS, DENSITY, STEEL)
}

/// Every fixed-step explicit method of the registry. Adaptive and implicit entries (added by
/// the diffsol work) have their own tests.
pub fn fixed_step_methods() -> impl Iterator<Item = &'static MethodEntry> {
    METHODS
        .iter()
        .filter(|m| !m.info.adaptive && !m.info.implicit)
}

/// Every method whose step `dt` sets (the registry's `step_control`: fixed steps, and
/// `rk4-contact`'s event windows, which take steps of exactly `dt` away from contact events),
/// without an implicit solve. The tests of order, momentum and of the smooth chain take these:
/// `rk4-contact` is `adaptive` in the registry's derived flag (its step sequence depends on the
/// solution), which is no reason to leave it out of the tests of a method that `dt` drives.
pub fn dt_driven_methods() -> impl Iterator<Item = &'static MethodEntry> {
    METHODS.iter().filter(|m| {
        m.info.step_control != granchain::integrators::StepControl::Adaptive && !m.info.implicit
    })
}

pub fn settings(dt: f64) -> Settings {
    Settings {
        dt,
        rtol: 1e-8,
        atol: None,
    }
}

/// A state at t = 0, zero displacement, bead 1 moving at `v1`.
pub fn struck(chain: &Chain, v1: f64) -> State {
    let mut v = vec![0.0; chain.len()];
    v[0] = v1;
    State::at_rest_with_velocities(chain, v)
}

/// Integrate with `method` at step `dt` from `s0` for `steps` steps (end time `steps * dt`,
/// reached exactly by the step clock), calling `each(state)` after every step.
pub fn integrate_steps(
    chain: &Chain,
    s0: &State,
    method: &MethodEntry,
    dt: f64,
    steps: u64,
    mut each: impl FnMut(&State),
) -> (State, Counters) {
    let mut m = (method.make)(&settings(dt));
    m.start(chain, s0).unwrap();
    let t_end = s0.t + steps as f64 * dt;
    let mut cur = s0.clone();
    let mut next = State::zeros(chain.len());
    let mut c = Counters::default();
    while cur.t < t_end {
        m.step(chain, &cur, &mut next, t_end, &mut c).unwrap();
        std::mem::swap(&mut cur, &mut next);
        each(&cur);
    }
    (cur, c)
}

/// Relative distance of two states: `max|dx| / max|x_ref| + max|dv| / v_scale`.
pub fn state_error(s: &State, r: &State, v_scale: f64) -> f64 {
    let max = |a: &[f64]| a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dx =
        s.x.iter()
            .zip(&r.x)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let dv =
        s.v.iter()
            .zip(&r.v)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    dx / max(&r.x) + dv / v_scale
}

/// Least-squares slope of `log e` against `log dt`, using the actual dt values.
pub fn lsq_slope(dts: &[f64], errs: &[f64]) -> f64 {
    granchain::numerics::fit::log_log_slope(dts, errs)
}

/// Orders between neighbouring dt values, `ln(e_i/e_{i+1}) / ln(dt_i/dt_{i+1})`.
pub fn pairwise_orders(dts: &[f64], errs: &[f64]) -> Vec<f64> {
    (0..dts.len() - 1)
        .map(|i| (errs[i] / errs[i + 1]).ln() / (dts[i] / dts[i + 1]).ln())
        .collect()
}

/// `count` step sizes from `hi` down to `lo`, geometric.
pub fn geometric(hi: f64, lo: f64, count: usize) -> Vec<f64> {
    let r = (lo / hi).powf(1.0 / (count - 1) as f64);
    (0..count).map(|i| hi * r.powi(i as i32)).collect()
}

/// Run a config through the library (the same path as `granchain run`).
pub fn run_config(cfg: &Config) -> RunOutput {
    let r = cfg
        .resolve()
        .unwrap_or_else(|e| panic!("config invalid: {e}"));
    let mut m = (r.method.make)(&r.settings);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None)
        .unwrap_or_else(|e| panic!("run failed: {e}"))
}

/// Run a chain with a named method at fixed dt until `t_end`.
pub fn run_chain(
    chain: &Chain,
    v0: Vec<f64>,
    method: &str,
    dt: f64,
    t_end: f64,
    observe: Observe,
) -> RunOutput {
    let entry = integrators::find(method).unwrap();
    let mut m = (entry.make)(&Settings {
        dt,
        rtol: 1e-8,
        atol: None,
    });
    let s0 = State::at_rest_with_velocities(chain, v0);
    run::run(
        chain,
        s0,
        m.as_mut(),
        Stop {
            end_time: Some(t_end),
            peak_passed_bead: None,
        },
        &observe,
        None,
    )
    .unwrap_or_else(|e| panic!("run failed: {e}"))
}

/// Two steel beads of the paper's radius, masses m and s*m.
pub fn two_body(s: f64) -> Chain {
    let m = granchain::chain::builder_sphere_mass(RHO, R);
    ChainBuilder::explicit(vec![m, s * m], vec![R; 2], vec![STEEL; 2])
        .build()
        .unwrap()
}

/// Observe defaults for tests: threshold 1e-3 m/s, invariants every step.
pub fn observe() -> Observe {
    Observe {
        peak_threshold: 1e-3,
        invariants_every: 1,
        invariants_interval: None,
        ..Default::default()
    }
}

pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Integrate with the registered method `name` to `t_end` in whole steps of about `dt`
/// (adjusted so the step clock lands exactly on `t_end`).
pub fn run_to(chain: &Chain, s0: &State, name: &str, dt: f64, t_end: f64) -> State {
    let steps = (t_end / dt).round() as u64;
    let entry = granchain::integrators::find(name).unwrap();
    integrate_steps(chain, s0, entry, t_end / steps as f64, steps, |_| {}).0
}
