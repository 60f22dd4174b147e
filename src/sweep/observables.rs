//! Per-task observables, computed from a run's output with the names and definitions of
//! [`crate::measure::Quantity`]. Column names:
//! - `arrival_time_J` (s), `arrival_velocity_J` (m/s): the first (leading-pulse) peak of bead J;
//! - `max_velocity_J` (m/s): the largest velocity peak of bead J over the run;
//! - `largest_time_J` (s): the time of that largest peak;
//! - `attenuation_J1_J2`: `max_velocity_J2 / max_velocity_J1` (1 = no decay);
//! - `energy_error`, `momentum_error`: largest relative errors over the run;
//! - `steps`, `rejected_steps`, `force_evaluations`, `end_time` (s): run statistics.
//!
//! A bead without a peak gives NaN. Wall-clock time is kept in each task's result file but is
//! not a collected column, so collected files are bit-identical across machines and workers.

use super::spec::Observables;
use crate::measure::Quantity;
use crate::run::RunOutput;

/// The quantities a spec asks for, in column order.
pub fn quantities(o: &Observables) -> Vec<Quantity> {
    let mut q = Vec::new();
    q.extend(o.peak_times.iter().map(|&j| Quantity::ArrivalTime(j)));
    q.extend(
        o.peak_velocities
            .iter()
            .map(|&j| Quantity::ArrivalVelocity(j)),
    );
    q.extend(
        o.max_velocities
            .iter()
            .map(|&j| Quantity::LargestVelocity(j)),
    );
    q.extend(o.largest_times.iter().map(|&j| Quantity::LargestTime(j)));
    q.extend(
        o.attenuation
            .iter()
            .map(|&[a, b]| Quantity::Attenuation(a, b)),
    );
    if o.energy_error {
        q.push(Quantity::EnergyError);
        q.push(Quantity::MomentumError);
    }
    if o.stats {
        q.extend(Quantity::COST);
    }
    q
}

/// Column names in order.
pub fn columns(o: &Observables) -> Vec<String> {
    quantities(o).iter().map(Quantity::name).collect()
}

/// Values in the order of [`columns`].
pub fn values(o: &Observables, out: &RunOutput) -> Vec<f64> {
    quantities(o).iter().map(|q| q.of(out)).collect()
}

/// NaN for every column (a task whose run failed).
pub fn nan_values(o: &Observables) -> Vec<f64> {
    vec![f64::NAN; quantities(o).len()]
}
