//! The observables a study compares, and their errors.
//!
//! - `arrival`: largest relative error of the first-peak (arrival) time over the measured
//!   beads, `max_j |t_j - t_j,ref| / t_j,ref`;
//! - `peak`: largest relative error of the first-peak velocity, `max_j |v_j - v_j,ref| / v_j,ref`;
//! - `state`: final state at the common end time, `max|x - x_ref| / max|x_ref| +
//!   max|v - v_ref| / v1` (v1 the largest initial speed), as in `tests/methods_order_smooth.rs`;
//! - `energy`: the run's largest relative energy error `max |E(t) - E0| / E0`. Energy is
//!   conserved exactly, so this needs no reference and is never flagged.
//!
//! A bead whose peak a run missed makes its error infinite. The quantities are read from a run
//! with [`crate::measure`].

use super::problem::Observed;
use crate::measure;
use crate::run::RunOutput;
use serde::Serialize;

/// What a study compares of one run: arrival time and velocity of `beads` (0-based), the final
/// state and the largest energy error.
pub fn observed(out: &RunOutput, beads: &[usize]) -> Observed {
    Observed {
        arrival: beads
            .iter()
            .map(|&b| measure::arrival_time(out, b + 1))
            .collect(),
        peak: beads
            .iter()
            .map(|&b| measure::arrival_velocity(out, b + 1))
            .collect(),
        x: out.final_state.x.to_vec(),
        v: out.final_state.v.to_vec(),
        energy_error: measure::energy_error(out),
    }
}

/// What `advise` is asked to meet and what a study reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// Arrival (first-peak) time of the measured beads.
    Arrival,
    /// First-peak velocity of the measured beads.
    Peak,
    /// Final state (displacements and velocities) at the common end time.
    State,
    /// Largest relative energy error over the run.
    Energy,
}

impl Observable {
    /// Every observable, in index order.
    pub const ALL: [Observable; 4] = [
        Observable::Arrival,
        Observable::Peak,
        Observable::State,
        Observable::Energy,
    ];

    /// The name used in reports and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Observable::Arrival => "arrival",
            Observable::Peak => "peak",
            Observable::State => "state",
            Observable::Energy => "energy",
        }
    }

    /// Index into per-observable arrays.
    pub fn index(&self) -> usize {
        *self as usize
    }

    /// Whether the error is measured against the reference (and so can be flagged).
    pub fn needs_reference(&self) -> bool {
        !matches!(self, Observable::Energy)
    }
}

fn max_rel(a: &[f64], r: &[f64]) -> f64 {
    a.iter()
        .zip(r)
        .map(|(a, r)| {
            let e = ((a - r) / r).abs();
            if e.is_nan() {
                f64::INFINITY
            } else {
                e
            }
        })
        .fold(0.0, f64::max)
}

/// The difference between two final states, relative to the reference's displacement scale
/// and the velocity scale `v_scale` ([`measure::state_difference`]); infinite if not a number.
pub fn state_difference(run: &Observed, reference: &Observed, v_scale: f64) -> f64 {
    let e = measure::state_difference(&run.x, &run.v, &reference.x, &reference.v, v_scale);
    if e.is_nan() {
        f64::INFINITY
    } else {
        e
    }
}

/// Error of `run` in observable `o` against `reference`.
pub fn error(o: Observable, run: &Observed, reference: &Observed, v_scale: f64) -> f64 {
    match o {
        Observable::Arrival => max_rel(&run.arrival, &reference.arrival),
        Observable::Peak => max_rel(&run.peak, &reference.peak),
        Observable::State => state_difference(run, reference, v_scale),
        Observable::Energy => run.energy_error,
    }
}

/// All four errors, indexed by [`Observable::index`].
pub fn errors(run: &Observed, reference: &Observed, v_scale: f64) -> [f64; 4] {
    Observable::ALL.map(|o| error(o, run, reference, v_scale))
}
