//! Snapshots of the whole chain: when the leading peak reaches chosen beads (the paper's
//! Fig. 2) or at chosen times. Values are interpolated to the exact instant.
//!
//! The leading peak's arrival at a chosen bead is the first peak above the threshold, found
//! with the same test as [`super::peaks`] for the few chosen beads only.
//!
//! Result file: `snapshots.csv`, one row per snapshot and bead.

use super::peaks::{peak_at_start, peak_in_step};
use super::{Observe, Observer, StepView};
use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;
use serde::Serialize;

/// What triggered a snapshot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// The leading peak reached this bead (1-based).
    PeakAtBead(usize),
    /// A chosen time.
    Time,
}

/// The chain at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// Why it was taken.
    pub trigger: Trigger,
    /// s
    pub time: f64,
    /// Displacement of every bead, m.
    pub x: Vec<f64>,
    /// Velocity of every bead, m/s.
    pub v: Vec<f64>,
}

/// Snapshot observer.
#[derive(Debug, Clone, Default)]
pub struct Profiles {
    /// Absolute peak threshold of the leading pulse, m/s.
    threshold: f64,
    pending_beads: Vec<usize>,
    pending_times: Vec<f64>,
    /// Snapshots taken, in the order they were taken.
    pub snapshots: Vec<Snapshot>,
}

/// Registration: snapshots are always recorded (none when none are asked for).
pub fn register(_chain: &Chain, o: &Observe) -> Option<Box<dyn Observer>> {
    Some(Box::new(
        Profiles::new(&o.snapshot_beads, &o.snapshot_times).with_threshold(o.peak_threshold),
    ))
}

impl Profiles {
    /// `beads`: 0-based; `times`: s. The leading peak's threshold is 0 m/s; see
    /// [`Profiles::with_threshold`].
    pub fn new(beads: &[usize], times: &[f64]) -> Self {
        let mut t = times.to_vec();
        t.sort_by(|a, b| b.total_cmp(a)); // popped from the back: earliest first
        Profiles {
            threshold: 0.0,
            pending_beads: beads.to_vec(),
            pending_times: t,
            snapshots: Vec::new(),
        }
    }

    /// The same, with the leading pulse's absolute peak threshold, m/s (the run's
    /// `peak_threshold`).
    pub fn with_threshold(mut self, threshold: f64) -> Self {
        self.threshold = threshold;
        self
    }

    fn take(view: &StepView, trigger: Trigger, t: f64) -> Snapshot {
        let n = view.cur.v.len();
        Snapshot {
            trigger,
            time: t,
            x: (0..n).map(|i| view.displacement_at(i, t)).collect(),
            v: (0..n).map(|i| view.velocity_at(i, t)).collect(),
        }
    }
}

impl Observer for Profiles {
    fn reads_dense_output(&self) -> bool {
        true
    }

    fn start(&mut self, _chain: &Chain, s: &State) -> Result<(), RunError> {
        while self.pending_times.last().is_some_and(|&t| t <= s.t) {
            let t = self.pending_times.pop().unwrap();
            self.snapshots.push(Snapshot {
                trigger: Trigger::Time,
                time: t,
                x: s.x.to_vec(),
                v: s.v.to_vec(),
            });
        }
        let mut k = 0;
        while k < self.pending_beads.len() {
            let b = self.pending_beads[k];
            if peak_at_start(s, b, self.threshold) {
                self.snapshots.push(Snapshot {
                    trigger: Trigger::PeakAtBead(b + 1),
                    time: s.t,
                    x: s.x.to_vec(),
                    v: s.v.to_vec(),
                });
                self.pending_beads.remove(k);
            } else {
                k += 1;
            }
        }
        Ok(())
    }

    fn observe(&mut self, _chain: &Chain, view: &StepView) -> Result<(), RunError> {
        if self.pending_beads.is_empty() && self.pending_times.is_empty() {
            return Ok(());
        }
        while self.pending_times.last().is_some_and(|&t| t <= view.cur.t) {
            let t = self.pending_times.pop().unwrap();
            let s = Self::take(view, Trigger::Time, t);
            self.snapshots.push(s);
        }
        let mut k = 0;
        while k < self.pending_beads.len() {
            let b = self.pending_beads[k];
            match peak_in_step(view, b) {
                Some(p) if p.velocity > self.threshold => {
                    let s = Self::take(view, Trigger::PeakAtBead(b + 1), p.time);
                    self.snapshots.push(s);
                    self.pending_beads.remove(k);
                }
                _ => k += 1,
            }
        }
        Ok(())
    }

    fn file_name(&self) -> Option<&'static str> {
        (!self.snapshots.is_empty()).then_some("snapshots.csv")
    }

    fn write(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let rows = self.snapshots.iter().flat_map(|s| {
            let (kind, at) = match s.trigger {
                Trigger::PeakAtBead(b) => ("peak_at_bead", b as f64),
                Trigger::Time => ("time", s.time),
            };
            (0..s.v.len()).map(move |i| (kind, at, s.time, i + 1, s.x[i], s.v[i]))
        });
        super::write_csv(
            w,
            &[
                "trigger",
                "trigger_value",
                "time",
                "bead",
                "displacement",
                "velocity",
            ],
            rows,
        )
    }
}
