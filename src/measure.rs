//! One measurement vocabulary: from a finished run to numbers.
//!
//! Sweep columns (`crate::sweep`), study errors (`crate::study`), validation cases
//! (`crate::validation`) and paper reproductions read a run through these functions, so a
//! quantity has one definition (docs/definitions.md) and one name. Beads and contacts are
//! 1-based here, as in every name a user writes (`arrival_time_12`, `bead = 12` in a case
//! file). A quantity a run does not have (a bead the pulse never reached) is NaN, or `None`
//! where the caller needs to say why.
//!
//! The functions read a run through [`PeakRecord`], which a [`RunOutput`] implements and which
//! a stored result (a reproduction keeps only the peaks it needs) can implement in a few lines.

use crate::observe::contacts::ContactHistory;
use crate::observe::peaks::{BeadPeaks, Peak, Peaks};
use crate::observe::series::Series;
use crate::run::RunOutput;
use serde::Serialize;

/// The velocity peaks of a finished run, bead by bead.
pub trait PeakRecord {
    /// Number of beads.
    fn bead_count(&self) -> usize;
    /// First peak above the threshold (the leading pulse's arrival) of bead `j` (1-based);
    /// `None` if it never came or `j` is not a bead.
    fn first_peak(&self, j: usize) -> Option<Peak>;
    /// Largest velocity peak over the run of bead `j` (1-based).
    fn largest_peak(&self, j: usize) -> Option<Peak>;
}

impl PeakRecord for [BeadPeaks] {
    fn bead_count(&self) -> usize {
        self.len()
    }
    fn first_peak(&self, j: usize) -> Option<Peak> {
        j.checked_sub(1)
            .and_then(|i| self.get(i))
            .and_then(|b| b.first)
    }
    fn largest_peak(&self, j: usize) -> Option<Peak> {
        j.checked_sub(1)
            .and_then(|i| self.get(i))
            .and_then(|b| b.largest)
    }
}

impl PeakRecord for Peaks {
    fn bead_count(&self) -> usize {
        self.beads().len()
    }
    fn first_peak(&self, j: usize) -> Option<Peak> {
        self.beads().first_peak(j)
    }
    fn largest_peak(&self, j: usize) -> Option<Peak> {
        self.beads().largest_peak(j)
    }
}

impl PeakRecord for RunOutput {
    fn bead_count(&self) -> usize {
        self.peaks.bead_count()
    }
    fn first_peak(&self, j: usize) -> Option<Peak> {
        self.peaks.first_peak(j)
    }
    fn largest_peak(&self, j: usize) -> Option<Peak> {
        self.peaks.largest_peak(j)
    }
}

// ------------------------------------------------------------------------------------------
// Peaks and the pulse

/// Arrival time of the leading pulse at bead `j`: the time of its first peak, s; NaN if none.
pub fn arrival_time(r: &(impl PeakRecord + ?Sized), j: usize) -> f64 {
    r.first_peak(j).map_or(f64::NAN, |p| p.time)
}

/// Arrival velocity of bead `j`: the velocity of its first peak, m/s; NaN if none.
pub fn arrival_velocity(r: &(impl PeakRecord + ?Sized), j: usize) -> f64 {
    r.first_peak(j).map_or(f64::NAN, |p| p.velocity)
}

/// Velocity of the largest peak of bead `j` over the run, m/s; NaN if none.
pub fn largest_velocity(r: &(impl PeakRecord + ?Sized), j: usize) -> f64 {
    r.largest_peak(j).map_or(f64::NAN, |p| p.velocity)
}

/// Time of the largest peak of bead `j` over the run, s; NaN if none.
pub fn largest_time(r: &(impl PeakRecord + ?Sized), j: usize) -> f64 {
    r.largest_peak(j).map_or(f64::NAN, |p| p.time)
}

/// Attenuation from bead `a` to bead `b`: `largest_velocity(b) / largest_velocity(a)`
/// (1 = no decay).
pub fn attenuation(r: &(impl PeakRecord + ?Sized), a: usize, b: usize) -> f64 {
    largest_velocity(r, b) / largest_velocity(r, a)
}

/// Relative loss of the leading pulse's amplitude over `per` beads, from the arrival
/// velocities at beads `a < b`: `1 - (v_b / v_a)^(per / (b - a))`.
pub fn arrival_loss_per(r: &(impl PeakRecord + ?Sized), a: usize, b: usize, per: f64) -> f64 {
    1.0 - (arrival_velocity(r, b) / arrival_velocity(r, a)).powf(per / (b - a) as f64)
}

/// Pulse speed across the pair (j, j+1) from the arrival times, m/s: `spacing / (t_{j+1} - t_j)`
/// (`spacing`: distance between the two beads' centres, m).
pub fn pair_speed(r: &(impl PeakRecord + ?Sized), j: usize, spacing: f64) -> f64 {
    spacing / (arrival_time(r, j + 1) - arrival_time(r, j))
}

/// The bead the leading pulse had reached at time `t`: the largest j with arrival time
/// `t_j <= t`; 0 before bead 1.
pub fn front_at(r: &(impl PeakRecord + ?Sized), t: f64) -> usize {
    (1..=r.bead_count())
        .rev()
        .find(|&j| arrival_time(r, j) <= t)
        .unwrap_or(0)
}

/// First peaks of beads `from..=to`; `Err(j)` names the first bead without one.
pub fn first_peaks(
    r: &(impl PeakRecord + ?Sized),
    from: usize,
    to: usize,
) -> Result<Vec<Peak>, usize> {
    (from..=to).map(|j| r.first_peak(j).ok_or(j)).collect()
}

/// The pulse's rate in beads per second over beads `from..=to`: one over the least-squares
/// slope of arrival time against bead index; `Err(j)` names the first bead without a peak.
pub fn pulse_rate(r: &(impl PeakRecord + ?Sized), from: usize, to: usize) -> Result<f64, usize> {
    let p = first_peaks(r, from, to)?;
    let js: Vec<f64> = (from..=to).map(|j| j as f64).collect();
    let ts: Vec<f64> = p.iter().map(|p| p.time).collect();
    Ok(1.0 / least_squares_slope(&js, &ts))
}

/// Mean arrival velocity over beads `from..=to`, m/s; `Err(j)` names the first bead without a
/// peak.
pub fn mean_arrival_velocity(
    r: &(impl PeakRecord + ?Sized),
    from: usize,
    to: usize,
) -> Result<f64, usize> {
    let p = first_peaks(r, from, to)?;
    Ok(p.iter().map(|p| p.velocity).sum::<f64>() / p.len() as f64)
}

pub use crate::numerics::fit::least_squares_slope;

// ------------------------------------------------------------------------------------------
// Width

/// Why a pulse width could not be measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WidthError {
    /// The bead is not one of the series' beads.
    #[error("bead not in the series")]
    NotSampled,
    /// The bead has no first peak.
    #[error("bead {bead} had no peak")]
    NoPeak {
        /// 1-based bead.
        bead: usize,
    },
    /// The first peak comes after the series ends.
    #[error("peak after the last sample")]
    PeakAfterSeries,
    /// The velocity stays above half the peak at one end of the series.
    #[error("the velocity of bead {bead} does not fall to half its peak inside the series")]
    NotContained {
        /// 1-based bead.
        bead: usize,
    },
}

/// Full width at half maximum of bead `j`'s velocity in time, s: the time around its first
/// peak during which the velocity is at least half the first peak's velocity, crossings by
/// linear interpolation between the series' samples.
pub fn velocity_fwhm(
    r: &(impl PeakRecord + ?Sized),
    series: &Series,
    j: usize,
) -> Result<f64, WidthError> {
    let v = series
        .column(j.wrapping_sub(1))
        .ok_or(WidthError::NotSampled)?;
    let peak = r.first_peak(j).ok_or(WidthError::NoPeak { bead: j })?;
    let t = &series.time;
    let i = t
        .iter()
        .position(|&x| x >= peak.time)
        .ok_or(WidthError::PeakAfterSeries)?;
    let half = 0.5 * peak.velocity;
    let mut l = i;
    while l > 0 && v[l] >= half {
        l -= 1;
    }
    let mut r = i;
    while r + 1 < v.len() && v[r] >= half {
        r += 1;
    }
    if v[l] >= half || v[r] >= half {
        return Err(WidthError::NotContained { bead: j });
    }
    let cross = |a: usize, b: usize| t[a] + (half - v[a]) / (v[b] - v[a]) * (t[b] - t[a]);
    Ok(cross(r - 1, r) - cross(l, l + 1))
}

/// Time a sampled velocity `v` (at times `t`) spends at or above `fraction` of its largest
/// sample, contiguous around that sample, crossings by linear interpolation, s; NaN if it does
/// not fall below that level on both sides inside the samples.
pub fn time_above_fraction_of_max(t: &[f64], v: &[f64], fraction: f64) -> f64 {
    let (k, vmax) =
        v.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |m, (i, &x)| if x > m.1 { (i, x) } else { m },
        );
    let thr = fraction * vmax;
    let mut lo = k;
    while lo > 0 && v[lo - 1] >= thr {
        lo -= 1;
    }
    let mut hi = k;
    while hi + 1 < v.len() && v[hi + 1] >= thr {
        hi += 1;
    }
    if lo == 0 || hi + 1 == v.len() {
        return f64::NAN;
    }
    let left = t[lo - 1] + (t[lo] - t[lo - 1]) * (thr - v[lo - 1]) / (v[lo] - v[lo - 1]);
    let right = t[hi] + (t[hi + 1] - t[hi]) * (v[hi] - thr) / (v[hi] - v[hi + 1]);
    right - left
}

// ------------------------------------------------------------------------------------------
// Contacts

/// First release minus first closing of a contact, s; `None` if it did not both close and
/// release.
pub fn contact_duration(h: &ContactHistory) -> Option<f64> {
    match (h.closings.first(), h.releases.first()) {
        (Some(&c), Some(&r)) => Some(r - c),
        _ => None,
    }
}

/// The history of `contact` (1-based) in a run, if it was followed.
pub fn contact(out: &RunOutput, contact: usize) -> Option<&ContactHistory> {
    out.contacts.history(contact)
}

// ------------------------------------------------------------------------------------------
// Conservation, final state and cost

/// Largest relative energy error over the run.
pub fn energy_error(out: &RunOutput) -> f64 {
    out.energy.max_relative_error
}

/// Largest relative momentum error over the run.
pub fn momentum_error(out: &RunOutput) -> f64 {
    out.momentum.max_relative_error
}

/// Difference between two states, `max|x - x_ref| / max|x_ref| + max|v - v_ref| / v_scale`;
/// the displacement scale is kept above zero.
pub fn state_difference(x: &[f64], v: &[f64], x_ref: &[f64], v_ref: &[f64], v_scale: f64) -> f64 {
    let xs = x_ref.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dx = x
        .iter()
        .zip(x_ref)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let dv = v
        .iter()
        .zip(v_ref)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    dx / xs.max(f64::MIN_POSITIVE) + dv / v_scale
}

/// What a run cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cost {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Force evaluations.
    pub force_evaluations: u64,
    /// Time the run ended at, s.
    pub end_time: f64,
}

/// The cost counters of a run.
pub fn cost(out: &RunOutput) -> Cost {
    let c = &out.stats.counters;
    Cost {
        steps: c.steps,
        rejected_steps: c.rejected_steps,
        force_evaluations: c.force_evaluations,
        end_time: out.final_state.t,
    }
}

// ------------------------------------------------------------------------------------------
// Named quantities

/// A scalar quantity of one run, by the name users write (sweep spec observables and the
/// columns of collected sweep files).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// `arrival_time_J`: [`arrival_time`] of bead J, s.
    ArrivalTime(usize),
    /// `arrival_velocity_J`: [`arrival_velocity`] of bead J, m/s.
    ArrivalVelocity(usize),
    /// `max_velocity_J`: [`largest_velocity`] of bead J, m/s.
    LargestVelocity(usize),
    /// `largest_time_J`: [`largest_time`] of bead J, s.
    LargestTime(usize),
    /// `attenuation_A_B`: [`attenuation`] from bead A to bead B.
    Attenuation(usize, usize),
    /// `energy_error`: [`energy_error`].
    EnergyError,
    /// `momentum_error`: [`momentum_error`].
    MomentumError,
    /// `steps`: accepted steps.
    Steps,
    /// `rejected_steps`.
    RejectedSteps,
    /// `force_evaluations`.
    ForceEvaluations,
    /// `end_time`: time the run ended at, s.
    EndTime,
}

impl Quantity {
    /// The cost counters, in the order of their columns.
    pub const COST: [Quantity; 4] = [
        Quantity::Steps,
        Quantity::RejectedSteps,
        Quantity::ForceEvaluations,
        Quantity::EndTime,
    ];

    /// The name users write.
    pub fn name(&self) -> String {
        match *self {
            Quantity::ArrivalTime(j) => format!("arrival_time_{j}"),
            Quantity::ArrivalVelocity(j) => format!("arrival_velocity_{j}"),
            Quantity::LargestVelocity(j) => format!("max_velocity_{j}"),
            Quantity::LargestTime(j) => format!("largest_time_{j}"),
            Quantity::Attenuation(a, b) => format!("attenuation_{a}_{b}"),
            Quantity::EnergyError => "energy_error".into(),
            Quantity::MomentumError => "momentum_error".into(),
            Quantity::Steps => "steps".into(),
            Quantity::RejectedSteps => "rejected_steps".into(),
            Quantity::ForceEvaluations => "force_evaluations".into(),
            Quantity::EndTime => "end_time".into(),
        }
    }

    /// The quantity a name stands for, if any.
    pub fn parse(name: &str) -> Option<Quantity> {
        let fixed = [
            Quantity::EnergyError,
            Quantity::MomentumError,
            Quantity::Steps,
            Quantity::RejectedSteps,
            Quantity::ForceEvaluations,
            Quantity::EndTime,
        ];
        if let Some(q) = fixed.into_iter().find(|q| q.name() == name) {
            return Some(q);
        }
        let bead = |rest: &str| rest.parse::<usize>().ok().filter(|&j| j >= 1);
        if let Some(rest) = name.strip_prefix("arrival_time_") {
            return bead(rest).map(Quantity::ArrivalTime);
        }
        if let Some(rest) = name.strip_prefix("arrival_velocity_") {
            return bead(rest).map(Quantity::ArrivalVelocity);
        }
        if let Some(rest) = name.strip_prefix("max_velocity_") {
            return bead(rest).map(Quantity::LargestVelocity);
        }
        if let Some(rest) = name.strip_prefix("largest_time_") {
            return bead(rest).map(Quantity::LargestTime);
        }
        let (a, b) = name.strip_prefix("attenuation_")?.split_once('_')?;
        Some(Quantity::Attenuation(bead(a)?, bead(b)?))
    }

    /// Its value in `out`.
    pub fn of(&self, out: &RunOutput) -> f64 {
        match *self {
            Quantity::ArrivalTime(j) => arrival_time(out, j),
            Quantity::ArrivalVelocity(j) => arrival_velocity(out, j),
            Quantity::LargestVelocity(j) => largest_velocity(out, j),
            Quantity::LargestTime(j) => largest_time(out, j),
            Quantity::Attenuation(a, b) => attenuation(out, a, b),
            Quantity::EnergyError => energy_error(out),
            Quantity::MomentumError => momentum_error(out),
            Quantity::Steps => out.stats.counters.steps as f64,
            Quantity::RejectedSteps => out.stats.counters.rejected_steps as f64,
            Quantity::ForceEvaluations => out.stats.counters.force_evaluations as f64,
            Quantity::EndTime => out.final_state.t,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for q in [
            Quantity::ArrivalTime(12),
            Quantity::ArrivalVelocity(1),
            Quantity::LargestVelocity(40),
            Quantity::LargestTime(40),
            Quantity::Attenuation(10, 30),
            Quantity::EnergyError,
            Quantity::MomentumError,
            Quantity::Steps,
            Quantity::RejectedSteps,
            Quantity::ForceEvaluations,
            Quantity::EndTime,
        ] {
            assert_eq!(Quantity::parse(&q.name()), Some(q), "{}", q.name());
        }
        assert_eq!(Quantity::parse("arrival_time_0"), None);
        assert_eq!(Quantity::parse("attenuation_3"), None);
        assert_eq!(Quantity::parse("speed"), None);
    }

    #[test]
    fn slope_of_a_line() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y = [3.0, 5.0, 7.0, 9.0];
        assert_eq!(least_squares_slope(&x, &y), 2.0);
    }

    #[test]
    fn peaks_by_one_based_bead() {
        let p = Peak {
            time: 1.0,
            velocity: 2.0,
        };
        let beads = [
            BeadPeaks {
                first: Some(p),
                largest: Some(p),
                onset: None,
            },
            BeadPeaks::default(),
        ];
        assert_eq!(arrival_time(&beads[..], 1), 1.0);
        assert!(arrival_time(&beads[..], 2).is_nan());
        assert!(arrival_time(&beads[..], 0).is_nan());
        assert!(arrival_time(&beads[..], 3).is_nan());
        assert_eq!(first_peaks(&beads[..], 1, 2), Err(2));
        assert_eq!(front_at(&beads[..], 1.5), 1);
    }
}
