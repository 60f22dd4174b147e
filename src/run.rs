//! The driver: one loop, any method, every observer, the stop conditions and health checks.

use crate::chain::Chain;
use crate::error::RunError;
use crate::integrators::{Counters, Integrator};
use crate::observe::contacts::Contacts;
use crate::observe::invariants::{InvariantSummary, Invariants};
use crate::observe::peaks::Peaks;
use crate::observe::profiles::Profiles;
use crate::observe::series::Series;
use crate::observe::{Observer, Observers, StepView};
use crate::state::State;
use serde::Serialize;
use std::any::Any;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

pub use crate::observe::Observe;

/// Set by a Ctrl-C handler; the driver stops at the next check with [`RunError::Interrupted`].
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// When a run stops; built by the config, which the driver sits above.
pub use crate::config::{Stop, MAX_END_TIME};

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// It reached `stop.end_time`.
    EndTime,
    /// The leading peak passed `stop.peak_passed_bead`.
    PeakPassedBead,
}

/// Cost of a run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RunStats {
    /// Steps, rejected steps and force evaluations.
    #[serde(flatten)]
    pub counters: Counters,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Beads times accepted steps per wall second.
    pub particle_steps_per_second: f64,
}

/// Everything a run produced.
pub struct RunOutput {
    /// Cost of the run.
    pub stats: RunStats,
    /// Why it ended.
    pub stop_reason: StopReason,
    /// The state at the end.
    pub final_state: State,
    /// Velocity peaks of every bead.
    pub peaks: Peaks,
    /// Snapshots of the whole chain.
    pub profiles: Profiles,
    /// Time series of chosen beads, if asked for.
    pub series: Option<Series>,
    /// Histories of chosen contacts.
    pub contacts: Contacts,
    /// Energy over the run.
    pub energy: InvariantSummary,
    /// Momentum over the run.
    pub momentum: InvariantSummary,
    /// Observers without a field of their own (added to the set with [`Observers::push`] or
    /// registered after these fields were fixed); find one with [`RunOutput::observer`].
    pub other_observers: Vec<Box<dyn Observer>>,
}

impl RunOutput {
    /// The observer of type `T`, whether it has a field of its own or not.
    pub fn observer<T: Observer>(&self) -> Option<&T> {
        self.observers()
            .find_map(|o| (o as &dyn Any).downcast_ref::<T>())
    }

    /// Every observer that may have a result file, in the order the files are written: peaks,
    /// series, snapshots, contacts, then the others.
    pub fn observers(&self) -> impl Iterator<Item = &dyn Observer> {
        let fields: [Option<&dyn Observer>; 4] = [
            Some(&self.peaks),
            self.series.as_ref().map(|s| s as &dyn Observer),
            Some(&self.profiles),
            Some(&self.contacts),
        ];
        fields
            .into_iter()
            .flatten()
            .chain(self.other_observers.iter().map(|o| o.as_ref()))
    }
}

pub use crate::theory::peak_time_limit;

/// Run a checked config: build its method, start from its initial state (beads at rest at
/// their positions, with the config's velocities) and [`run`] it with the observers it asks
/// for. This is the one way every caller (command line, validation, study, sweeps,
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
    let observers = Observers::new(chain, observe);
    run_with_observers(chain, initial, method, stop, observers, progress)
}

/// [`run`] with a set of observers built by the caller (e.g. [`Observers::new`] plus one of
/// its own, [`Observers::push`]).
pub fn run_with_observers(
    chain: &Chain,
    initial: State,
    method: &mut dyn Integrator,
    stop: Stop,
    mut observers: Observers,
    progress: Option<&dyn Fn(f64)>,
) -> Result<RunOutput, RunError> {
    let n = chain.len();
    if chain.is_damped() && !method.info().velocity_forces {
        return Err(RunError::Solver {
            method: method.info().name.into(),
            time: initial.t,
            message: format!(
                "cannot run velocity-dependent (damped) contact forces; methods that can: {}",
                crate::integrators::velocity_force_methods().join(", ")
            ),
        });
    }
    let wall = Instant::now();
    let max_speed = initial.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let t_max = match (stop.end_time, stop.peak_passed_bead) {
        (Some(t), _) if t.is_nan() || t > MAX_END_TIME => {
            return Err(RunError::InvalidStop {
                message: format!(
                    "stop.end_time = {} s: allowed are times up to {MAX_END_TIME:e} s, the \
                     latest end a run can reach (a step of more than about 1e154 s overflows \
                     its square)",
                    crate::error::num(t)
                ),
            })
        }
        (Some(t), _) => t,
        (None, Some(k)) => initial.t + peak_time_limit(chain, k, max_speed),
        (None, None) => {
            return Err(RunError::InvalidStop {
                message: "no stop condition: set stop.end_time or stop.peak_passed_bead".into(),
            })
        }
    };
    if n >= 2 {
        // Near t = 0 the grid of doubles is far finer than any step; a run started far from
        // it would round its steps (fixed-step ones to nothing, adaptive ones into a drift of
        // the time against the state).
        let scale = crate::integrators::scales::CollisionScales::of(chain, &initial).time();
        let spacing = crate::error::time_spacing(initial.t);
        if spacing > crate::error::TIME_RESOLUTION * scale {
            return Err(RunError::TimeResolution {
                method: method.info().name.into(),
                time: initial.t,
                spacing,
                scale: Some(scale),
            });
        }
    }
    let mut counters = Counters::default();

    observers.start(chain, &initial)?;
    method.start(chain, &initial)?;
    method.set_dense_observers(observers.read_dense_output());

    let mut cur = initial;
    let mut next = State::zeros(n);
    let reason;
    loop {
        if let Some(k) = stop.peak_passed_bead {
            if observers.peaks.first(k).is_some() {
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
        if next.t <= cur.t {
            // Left alone, the loop would step for ever without reaching `t_max` (or the
            // health checks would blame the step size for what the time's rounding does).
            return Err(RunError::time_stalled(method.info().name, cur.t));
        }
        let view = StepView {
            prev: &cur,
            cur: &next,
            step: counters.steps,
            active: method.active_len().unwrap_or(n).min(n),
            interpolated: method.interpolated(),
            dense: method.dense_output(),
        };
        observers.observe(chain, &view)?;
        std::mem::swap(&mut cur, &mut next);
        if counters.steps % 1024 == 0 {
            if INTERRUPTED.load(Ordering::Relaxed) {
                return Err(RunError::Interrupted { time: cur.t });
            }
            if let Some(p) = progress {
                let f = match stop.peak_passed_bead {
                    Some(k) => observers.peaks.front() as f64 / (k + 1) as f64,
                    None => cur.t / t_max,
                };
                p(f.clamp(0.0, 1.0));
            }
        }
    }
    observers.finish(chain, &cur, counters.steps)?;
    let wall_seconds = wall.elapsed().as_secs_f64();
    let profiles = observers.take::<Profiles>().unwrap_or_default();
    let series = observers.take::<Series>();
    let contacts = observers.take::<Contacts>().unwrap_or_default();
    let invariants = observers
        .take::<Invariants>()
        .unwrap_or_else(|| Invariants::new(1, Default::default()));
    let (peaks, other_observers) = observers.into_parts();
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
        other_observers,
    })
}
