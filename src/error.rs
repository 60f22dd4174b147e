//! Errors. User errors (bad input) and run failures are distinct types so the CLI can map them
//! to exit codes 2 and 1.

use thiserror::Error;

/// An invalid input value: names the key, the value and what is allowed.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{key} = {value}: {allowed}")]
pub struct InvalidValue {
    /// Dotted config key, e.g. `chain.gamma`.
    pub key: String,
    /// The offending value as written.
    pub value: String,
    /// What is allowed, with units.
    pub allowed: String,
}

/// A number as a user would write it (`1e-8`, not `0.00000001`).
pub fn num(x: f64) -> String {
    format!("{x:?}")
}

impl InvalidValue {
    /// An invalid value of `key`, with the text of what is allowed.
    pub fn new(key: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        InvalidValue {
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Every problem found in a configuration, reported together.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{}", format_list(.0))]
pub struct ConfigErrors(pub Vec<InvalidValue>);

fn format_list(v: &[InvalidValue]) -> String {
    v.iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The spacing of doubles at the time `t`, s: a step below half of it rounds to nothing
/// ([`RunError::TimeResolution`]).
pub fn time_spacing(t: f64) -> f64 {
    let a = t.abs();
    a.next_up() - a
}

/// The coarsest spacing of doubles a run may start at, as a fraction of the chain's collision
/// time scale `delta_max / v` (2^-30, about 9.3e-10). A step of a thousandth of that scale,
/// as fine as reference runs go, is then rounded by at most about 5e-7 of itself; on coarser
/// grids the rounding of the steps grows until methods drift or stall (docs/numerics.md §1).
pub const TIME_RESOLUTION: f64 = 1.0 / (1u64 << 30) as f64;

impl RunError {
    /// [`RunError::TimeResolution`] for a step of `method` at `time` that did not advance the
    /// time (no collision time scale: the run was not refused at its start).
    pub fn time_stalled(method: &str, time: f64) -> Self {
        RunError::TimeResolution {
            method: method.into(),
            time,
            spacing: time_spacing(time),
            scale: None,
        }
    }
}

/// The message of [`RunError::TimeResolution`].
fn time_resolution(method: &str, time: f64, spacing: f64, scale: Option<f64>) -> String {
    let advice = "times are absolute: start the run at or near t = 0";
    match scale {
        Some(scale) => format!(
            "a run from t = {time:e} s cannot resolve its steps: doubles there are {spacing:.3e} s \
             apart, more than {TIME_RESOLUTION:.1e} of the chain's collision time scale \
             ({scale:.3e} s); {advice}"
        ),
        None => format!(
            "integrator {method}: its step at t = {time:.6e} s does not advance the time \
             (doubles there are {spacing:.3e} s apart); {advice}, or, if the method is \
             adaptive, its step has shrunk below what the time resolves: try a larger rtol or \
             atol"
        ),
    }
}

/// A run that could not be completed: a numerical blow-up or a stop condition never met.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum RunError {
    #[error(
        "non-finite {quantity} at bead {bead} at t = {time:.6e} s (step {step}); \
         the method is unstable at this step size: try a smaller dt (or tighter rtol) or another method"
    )]
    /// A displacement, velocity or acceleration became NaN or infinite.
    NonFinite {
        /// Which quantity became non-finite.
        quantity: &'static str,
        /// The bead, counted from 1.
        bead: usize,
        /// Simulated time, s.
        time: f64,
        /// Step number.
        step: u64,
    },
    #[error(
        "overlap of {contact} reached {relative:.3e} of the bead radius at t = {time:.6e} s \
         (step {step}), beyond the {limit} allowed for Hertz contact (small strain); \
         try a smaller dt (or tighter rtol) or another method"
    )]
    /// A contact overlap grew beyond the small-strain limit of Hertz contact.
    Overlap {
        /// Which contact (two beads, or a bead and a wall).
        contact: String,
        /// Overlap relative to the bead radius, dimensionless.
        relative: f64,
        /// Largest relative overlap allowed, dimensionless.
        limit: f64,
        /// Simulated time, s.
        time: f64,
        /// Step number.
        step: u64,
    },
    #[error(
        "relative energy error {error:.3e} at t = {time:.6e} s (step {step}) exceeds the limit \
         {limit:.1e}; try a smaller dt (or tighter rtol) or another method, or raise \
         observe.energy_error_limit"
    )]
    /// The relative energy error exceeded its limit.
    EnergyDrift {
        /// Relative energy error, dimensionless.
        error: f64,
        /// Largest relative energy error allowed, dimensionless.
        limit: f64,
        /// Simulated time, s.
        time: f64,
        /// Step number.
        step: u64,
    },
    #[error(
        "the leading peak had not passed bead {bead} by t = {time:.6e} s; set stop.end_time, \
         or choose a bead the pulse reaches"
    )]
    /// The leading velocity peak never passed the stop bead before the end of the run.
    PeakNeverArrived {
        /// The stop bead, counted from 1.
        bead: usize,
        /// Simulated time at which the run ended, s.
        time: f64,
    },
    #[error(
        "integrator {method} failed at t = {time:.6e} s: {message}; try another rtol or atol, \
         or another method (e.g. velocity-verlet with a small dt)"
    )]
    /// The integrator itself reported a failure.
    Solver {
        /// Name of the method.
        method: String,
        /// Simulated time, s.
        time: f64,
        /// The solver's message.
        message: String,
    },
    #[error("{message}")]
    /// The stop condition cannot end a run: none given, or an end time beyond
    /// `MAX_END_TIME` (1e150 s, re-exported by `run`).
    InvalidStop {
        /// What is wrong and what is allowed.
        message: String,
    },
    #[error("{}", time_resolution(method, *time, *spacing, *scale))]
    /// The time cannot resolve the run's steps: a run started so far from t = 0 that doubles
    /// there are too far apart for the chain's collision time scale (`scale`, refused before
    /// the first step), or a step that did not advance the time (`scale` None: a run that
    /// went on to such times, or an adaptive step that shrank to nothing).
    TimeResolution {
        /// Name of the method.
        method: String,
        /// Simulated time, s.
        time: f64,
        /// The spacing of doubles at `time`, s.
        spacing: f64,
        /// The collision time scale the start time was checked against, s (see
        /// [`TIME_RESOLUTION`]).
        scale: Option<f64>,
    },
    #[error("interrupted at t = {time:.6e} s")]
    /// The run was interrupted (Ctrl-C) before it finished.
    Interrupted {
        /// Simulated time reached, s.
        time: f64,
    },
}
