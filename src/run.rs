//! The driver: one loop, any method, every observer, the stop conditions and health checks.

use crate::chain::Chain;
use crate::error::RunError;
use crate::integrators::{Counters, Integrator};
use crate::observe::contacts::Contacts;
use crate::observe::invariants::{check_state, InvariantSummary, Invariants, Limits};
use crate::observe::peaks::Peaks;
use crate::observe::profiles::Profiles;
use crate::observe::series::Series;
use crate::observe::{Observer, StepView};
use crate::state::State;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set by a Ctrl-C handler; the driver stops at the next check with [`RunError::Interrupted`].
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// When a run stops.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stop {
    /// Stop at this time, s. With `peak_passed_bead` it is the limit by which the peak must
    /// have arrived.
    pub end_time: Option<f64>,
    /// Stop as soon as the leading peak has passed this bead (0-based).
    pub peak_passed_bead: Option<usize>,
}

/// What to record besides peaks and invariants.
#[derive(Debug, Clone, Default)]
pub struct Observe {
    /// Absolute peak threshold, m/s.
    pub peak_threshold: f64,
    /// Snapshot when the leading peak reaches these beads (0-based).
    pub snapshot_beads: Vec<usize>,
    /// Snapshots at these times, s.
    pub snapshot_times: Vec<f64>,
    /// Sample these beads (0-based) every `series_interval` seconds.
    pub series_beads: Vec<usize>,
    /// Sampling interval of the series, s; `None` records no series.
    pub series_interval: Option<f64>,
    /// Contacts to follow (0-based: contact i is between beads i and i+1).
    pub contacts: Vec<usize>,
    /// Sample energy and momentum every this many steps.
    pub invariants_every: u64,
    /// Health limits: the run stops with an error beyond them.
    pub limits: Limits,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// [`Stop::end_time`] was reached.
    EndTime,
    /// The leading peak passed [`Stop::peak_passed_bead`].
    PeakPassedBead,
}

/// Cost of a run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RunStats {
    /// Steps, rejected steps and evaluations, counted for every method alike.
    #[serde(flatten)]
    pub counters: Counters,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Beads times accepted steps per wall second.
    pub particle_steps_per_second: f64,
}

/// Everything a run produced: what [`simulate`] and [`run`] return.
pub struct RunOutput {
    /// Cost: steps, force evaluations, wall time.
    pub stats: RunStats,
    /// Which stop condition ended the run.
    pub stop_reason: StopReason,
    /// The state at the end of the run.
    pub final_state: State,
    /// First and largest velocity peak of every bead ([`Peaks::first`], [`Peaks::beads`]).
    pub peaks: Peaks,
    /// Snapshots of the whole chain ([`Observe::snapshot_beads`], [`Observe::snapshot_times`]).
    pub profiles: Profiles,
    /// Velocity time series of chosen beads, if [`Observe::series_interval`] was set.
    pub series: Option<Series>,
    /// Closings, releases and largest overlap of the contacts in [`Observe::contacts`].
    pub contacts: Contacts,
    /// Total energy: initial, final and the largest relative error sampled.
    pub energy: InvariantSummary,
    /// Total momentum: initial, final and the largest relative error sampled.
    pub momentum: InvariantSummary,
}

/// A generous time limit for the leading peak to reach bead `k`: ten times the time a
/// monodisperse wave of the chain's heaviest bead and softest contact would take, hopping one
/// bead every 1.19 (m/k)^{2/5} v^{-1/5} (docs/model.md, the Nesterenko wave).
pub fn peak_time_limit(chain: &Chain, k: usize, speed: f64) -> f64 {
    let m = chain.mass.iter().cloned().fold(0.0, f64::max);
    let kn = chain
        .stiffness
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let t0 = (m / kn).powf(0.4) * speed.abs().max(1e-300).powf(-0.2);
    10.0 * 1.19 * t0 * (k as f64 + 2.0)
}

/// Run a checked config ([`crate::config::Config::resolve`]): build its method, start from its
/// initial state (beads at rest at their positions, with the config's velocities) and [`run`]
/// it with the observers it asks for; `progress` as for [`run`]. This is the one way every caller (command line, validation, study, sweeps,
/// reproductions, benchmarks) runs a chain.
pub fn simulate(
    resolved: &crate::config::Resolved,
    progress: Option<&dyn Fn(f64)>,
) -> Result<RunOutput, RunError> {
    let mut method = (resolved.method.make)(&resolved.settings);
    let initial = State::at_rest_with_velocities(&resolved.chain, resolved.velocities.clone());
    run(
        &resolved.chain,
        initial,
        method.as_mut(),
        resolved.stop,
        &resolved.observe,
        progress,
    )
}

/// Run `method` on `chain` from `initial` until `stop`, with the observers `observe` asks for.
/// `progress` gets a fraction in [0, 1] now and then.
pub fn run(
    chain: &Chain,
    initial: State,
    method: &mut dyn Integrator,
    stop: Stop,
    observe: &Observe,
    progress: Option<&dyn Fn(f64)>,
) -> Result<RunOutput, RunError> {
    let n = chain.len();
    let wall = Instant::now();
    let max_speed = initial.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let t_max = match (stop.end_time, stop.peak_passed_bead) {
        (Some(t), _) => t,
        (None, Some(k)) => initial.t + peak_time_limit(chain, k, max_speed),
        (None, None) => {
            return Err(RunError::Solver {
                method: method.info().name.into(),
                time: initial.t,
                message: "no stop condition: set stop.end_time or stop.peak_passed_bead".into(),
            })
        }
    };

    let mut peaks = Peaks::new(n, observe.peak_threshold);
    let mut profiles = Profiles::new(&observe.snapshot_beads, &observe.snapshot_times);
    let mut series = observe
        .series_interval
        .map(|dt| Series::new(observe.series_beads.clone(), dt));
    let mut contacts = Contacts::new(&observe.contacts);
    let mut invariants = Invariants::new(observe.invariants_every, observe.limits);
    let mut counters = Counters::default();

    check_state(chain, &initial, 0, &observe.limits, n)?;
    peaks.start(chain, &initial);
    profiles.start(&initial, &peaks);
    if let Some(s) = series.as_mut() {
        s.start(&initial);
    }
    contacts.start(chain, &initial);
    invariants.start(chain, &initial);
    method.start(chain, &initial)?;

    let mut cur = initial;
    let mut next = State::zeros(n);
    let reason;
    loop {
        if let Some(k) = stop.peak_passed_bead {
            if peaks.first(k).is_some() {
                reason = StopReason::PeakPassedBead;
                break;
            }
        }
        if cur.t >= t_max {
            if let Some(k) = stop.peak_passed_bead {
                if stop.end_time.is_none() {
                    return Err(RunError::PeakNeverArrived {
                        bead: k + 1,
                        time: cur.t,
                    });
                }
            }
            reason = StopReason::EndTime;
            break;
        }
        method.step(chain, &cur, &mut next, t_max, &mut counters)?;
        let active = method.active_len().unwrap_or(n).min(n);
        let view = StepView {
            prev: &cur,
            cur: &next,
            step: counters.steps,
            active,
        };
        peaks.observe(chain, &view);
        profiles.observe(&view, &peaks);
        if let Some(s) = series.as_mut() {
            s.observe(&view);
        }
        contacts.observe(chain, &view);
        std::mem::swap(&mut cur, &mut next);
        // Every `every` accepted steps, at the step's end (not at an observer sub-step: that
        // is an interpolant, not a state of the method).
        if counters.steps % invariants.every == 0 && !method.interpolated() {
            invariants.sample(chain, &cur, counters.steps, active)?;
        }
        if counters.steps % 1024 == 0 {
            if INTERRUPTED.load(Ordering::Relaxed) {
                return Err(RunError::Interrupted { time: cur.t });
            }
            if let Some(p) = progress {
                let f = match stop.peak_passed_bead {
                    Some(k) => peaks.front() as f64 / (k + 1) as f64,
                    None => cur.t / t_max,
                };
                p(f.clamp(0.0, 1.0));
            }
        }
    }
    invariants.sample(chain, &cur, counters.steps, n)?;
    let wall_seconds = wall.elapsed().as_secs_f64();
    Ok(RunOutput {
        stats: RunStats {
            counters,
            wall_seconds,
            particle_steps_per_second: n as f64 * counters.steps as f64 / wall_seconds.max(1e-12),
        },
        stop_reason: reason,
        final_state: cur,
        peaks,
        profiles,
        series,
        contacts,
        energy: invariants.energy,
        momentum: invariants.momentum,
    })
}
