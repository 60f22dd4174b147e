//! Velocity peaks of every bead: the leading pulse's arrival and the largest maximum.
//!
//! Definitions (documented in the README and in every report):
//! - a *velocity peak* of bead j is a local maximum of `v_j(t)`: a step on which the
//!   acceleration changes from `> 0` to `<= 0`; its time and value are the maximum of the
//!   step's cubic Hermite interpolant (or of the method's own interpolant, where it has one:
//!   the adaptive pairs' quintic Hermite), not the nearest step. A bead that starts moving with
//!   `a <= 0` (the striker) has a peak at t0.
//! - the *first peak* is the first such maximum whose value exceeds the threshold
//!   (`observe.peak_threshold` times the largest initial speed): the leading pulse. Its time is
//!   the pulse's *arrival* at bead j (the paper's "time to reach amplitude").
//! - the *largest peak* is the largest local maximum over the whole run. The two differ where
//!   the leading pulse breaks up (gamma near 0.6) or a light bead's velocity has two humps
//!   (gamma 0.2-0.3); docs/definitions.md.
//! - the *onset* is when `v_j` first rises through the threshold (linear interpolation
//!   between the step's ends, or the method's own interpolant).
//!
//! Result file: `peaks.csv`, one [`PeakRow`] per bead.

use super::{hermite, Observer, Quantity, StepView};
use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;
use serde::Serialize;

/// A velocity maximum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// s
    pub time: f64,
    /// m/s
    pub velocity: f64,
}

/// What is known of one bead's peaks.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BeadPeaks {
    /// The first peak above the threshold: the leading pulse's arrival.
    pub first: Option<Peak>,
    /// The largest peak over the run.
    pub largest: Option<Peak>,
    /// When the velocity first rose through the threshold, s.
    pub onset: Option<f64>,
}

/// One row of `peaks.csv` and of `summary.json`'s `peaks`.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct PeakRow {
    /// 1-based bead index.
    pub bead: usize,
    /// Time of the first peak (the pulse's arrival), s; NaN if none.
    pub time: f64,
    /// Velocity at the first peak, m/s.
    pub velocity: f64,
    /// Time of the largest peak over the run, s.
    pub max_time: f64,
    /// Velocity at the largest peak, m/s.
    pub max_velocity: f64,
    /// When the bead's velocity first rose through the threshold, s.
    pub onset_time: f64,
}

/// Columns of `peaks.csv`, the fields of [`PeakRow`].
pub const PEAK_COLUMNS: [&str; 6] = [
    "bead",
    "time",
    "velocity",
    "max_time",
    "max_velocity",
    "onset_time",
];

/// Whether bead `i` has a peak at the initial state: it starts moving faster than `threshold`
/// with `a <= 0` (the striker).
#[inline(always)]
pub fn peak_at_start(s: &State, i: usize, threshold: f64) -> bool {
    s.a[i] <= 0.0 && s.v[i] > threshold
}

/// The velocity maximum inside a step from `t0` of length `h` whose velocity goes from `v0` to
/// `v1` and acceleration from `a0 > 0` to `a1 <= 0`: the maximum of the cubic Hermite
/// interpolant.
#[inline(always)]
pub fn maximum_in_step(t0: f64, h: f64, v0: f64, a0: f64, v1: f64, a1: f64) -> Peak {
    let (th, vmax) = hermite::maximum(v0, a0, v1, a1, h);
    Peak {
        time: t0 + th * h,
        velocity: vmax,
    }
}

/// The velocity maximum of bead `i` inside the step, whose acceleration falls from `> 0` to
/// `<= 0` across it: the maximum of the method's interpolant, or of the cubic Hermite.
#[inline]
pub fn maximum_of(view: &StepView, i: usize) -> Peak {
    let (p, c) = (view.prev, view.cur);
    match view.motion(i) {
        Some((m, lo, hi)) => {
            let (th, velocity) = m.velocity_maximum(lo, hi);
            Peak {
                time: m.t0 + th * m.h,
                velocity,
            }
        }
        None => maximum_in_step(p.t, view.h(), p.v[i], p.a[i], c.v[i], c.a[i]),
    }
}

/// When the velocity of bead `i` rises through `thr` inside the step (below it at the start,
/// not at the end): on the method's interpolant, or linearly between the ends.
#[inline]
pub fn rise_through(view: &StepView, i: usize, thr: f64) -> f64 {
    let (p, c) = (view.prev, view.cur);
    match view.motion(i) {
        Some((m, lo, hi)) => m.t0 + m.rising_through(Quantity::Velocity, thr, lo, hi) * m.h,
        None => p.t + view.h() * (thr - p.v[i]) / (c.v[i] - p.v[i]),
    }
}

/// The velocity peak of bead `i` inside the step, if its acceleration falls through zero there.
#[inline]
pub fn peak_in_step(view: &StepView, i: usize) -> Option<Peak> {
    let (p, c) = (view.prev, view.cur);
    (p.a[i] > 0.0 && c.a[i] <= 0.0).then(|| maximum_of(view, i))
}

/// Peak observer for every bead.
#[derive(Debug, Clone)]
pub struct Peaks {
    threshold: f64,
    beads: Vec<BeadPeaks>,
    /// Number of beads (from bead 0 on) whose first peak is known, if contiguous; used to
    /// report progress and the leading-peak stop cheaply.
    front: usize,
}

impl Peaks {
    /// `threshold`: absolute velocity threshold, m/s.
    pub fn new(n: usize, threshold: f64) -> Self {
        Peaks {
            threshold,
            beads: vec![BeadPeaks::default(); n],
            front: 0,
        }
    }

    /// What is known of every bead's peaks, bead 0 first.
    pub fn beads(&self) -> &[BeadPeaks] {
        &self.beads
    }

    /// First peak of bead `i` (0-based), if it has been seen.
    pub fn first(&self, i: usize) -> Option<Peak> {
        self.beads[i].first
    }

    /// Highest 0-based bead index up to which every bead has its first peak, plus one.
    pub fn front(&self) -> usize {
        self.front
    }

    /// The peak table, one row per bead; beads without a peak get NaN (written `NaN` in CSV
    /// and `null` in JSON).
    pub fn rows(&self) -> Vec<PeakRow> {
        self.row_iter().collect()
    }

    fn row_iter(&self) -> impl Iterator<Item = PeakRow> + '_ {
        self.beads.iter().enumerate().map(|(i, b)| PeakRow {
            bead: i + 1,
            time: b.first.map_or(f64::NAN, |p| p.time),
            velocity: b.first.map_or(f64::NAN, |p| p.velocity),
            max_time: b.largest.map_or(f64::NAN, |p| p.time),
            max_velocity: b.largest.map_or(f64::NAN, |p| p.velocity),
            onset_time: b.onset.unwrap_or(f64::NAN),
        })
    }

    /// The table back from its rows (the inverse of [`Peaks::rows`]: NaN is "no peak"), for
    /// callers that keep a finished run's peaks as columns only and write them later (the
    /// Python package hands them to numpy and rebuilds the table for `save`).
    pub fn from_rows(threshold: f64, rows: impl IntoIterator<Item = PeakRow>) -> Peaks {
        let peak = |time: f64, velocity: f64| (!time.is_nan()).then_some(Peak { time, velocity });
        let beads = rows
            .into_iter()
            .map(|r| BeadPeaks {
                first: peak(r.time, r.velocity),
                largest: peak(r.max_time, r.max_velocity),
                onset: (!r.onset_time.is_nan()).then_some(r.onset_time),
            })
            .collect();
        let mut p = Peaks {
            threshold,
            beads,
            front: 0,
        };
        p.advance_front();
        p
    }

    fn record(&mut self, i: usize, p: Peak) {
        let b = &mut self.beads[i];
        if b.first.is_none() && p.velocity > self.threshold {
            b.first = Some(p);
        }
        if b.largest.is_none_or(|l| p.velocity > l.velocity) {
            b.largest = Some(p);
        }
    }

    fn advance_front(&mut self) {
        while self.front < self.beads.len() && self.beads[self.front].first.is_some() {
            self.front += 1;
        }
    }
}

impl Observer for Peaks {
    fn start(&mut self, _chain: &Chain, s: &State) -> Result<(), RunError> {
        for i in 0..s.v.len() {
            if peak_at_start(s, i, self.threshold) {
                self.record(
                    i,
                    Peak {
                        time: s.t,
                        velocity: s.v[i],
                    },
                );
                self.beads[i].onset = Some(s.t);
            }
        }
        self.advance_front();
        Ok(())
    }

    fn observe(&mut self, _chain: &Chain, view: &StepView) -> Result<(), RunError> {
        // One dispatch per step: the whole scan is compiled for the widest SIMD level.
        crate::dispatch!(crate::simd::level(), self.scan(view));
        self.advance_front();
        Ok(())
    }

    fn reads_dense_output(&self) -> bool {
        true
    }

    fn file_name(&self) -> Option<&'static str> {
        Some("peaks.csv")
    }

    fn write(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        super::write_csv(w, &PEAK_COLUMNS, self.row_iter())
    }
}

impl Peaks {
    #[inline(always)]
    fn scan(&mut self, view: &StepView) {
        let (p, c) = (view.prev, view.cur);
        let thr = self.threshold;
        let m = view.active.min(c.v.len());
        let (a0, a1, v0, v1) = (&p.a[..m], &c.a[..m], &p.v[..m], &c.v[..m]);
        // Events are rare: test blocks of beads branch-free (vectorised) and look at single
        // beads only in a block that has one.
        const B: usize = 32;
        let mut start = 0;
        while start < m {
            let end = (start + B).min(m);
            let r = start..end;
            if any_event(thr, &a0[r.clone()], &a1[r.clone()], &v0[r.clone()], &v1[r]) {
                for i in start..end {
                    if a0[i] > 0.0 && a1[i] <= 0.0 {
                        self.record(i, maximum_of(view, i));
                    }
                    if v0[i] < thr && v1[i] >= thr && self.beads[i].onset.is_none() {
                        self.beads[i].onset = Some(rise_through(view, i, thr));
                    }
                }
            }
            start = end;
        }
    }
}

/// Whether some bead of a block has a peak (`a` from `> 0` to `<= 0`) or an onset (`v`
/// rising through `thr`) in the step: a branch-free OR over the block, which vectorises.
#[inline(always)]
fn any_event(thr: f64, a0: &[f64], a1: &[f64], v0: &[f64], v1: &[f64]) -> bool {
    a0.iter()
        .zip(a1)
        .zip(v0.iter().zip(v1))
        .fold(false, |any, ((&a0, &a1), (&v0, &v1))| {
            any | ((a0 > 0.0) & (a1 <= 0.0)) | ((v0 < thr) & (v1 >= thr))
        })
}
