//! Time series of chosen beads at a fixed sampling interval (the paper's Fig. 3), interpolated
//! to the sample times, so the interval need not be a multiple of the step.
//!
//! Result file: `series.csv`, columns `time` and `v_J` for each sampled bead J (1-based).

use super::{Observe, Observer, StepView};
use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;

/// Time-series observer.
#[derive(Debug, Clone)]
pub struct Series {
    /// 0-based bead indices.
    pub beads: Vec<usize>,
    /// Sampling interval, s.
    pub interval: f64,
    /// Time of the first sample, s.
    start_time: f64,
    /// Index of the next sample to take.
    next_sample: u64,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// `velocity[k][j]`: velocity of `beads[j]` at `time[k]`, m/s.
    pub velocity: Vec<Vec<f64>>,
}

/// Registration: a series when the settings give a sampling interval.
pub fn register(_chain: &Chain, o: &Observe) -> Option<Box<dyn Observer>> {
    o.series_interval
        .map(|dt| Box::new(Series::new(o.series_beads.clone(), dt)) as Box<dyn Observer>)
}

impl Series {
    /// Sample `beads` (0-based) every `interval` seconds from the start.
    pub fn new(beads: Vec<usize>, interval: f64) -> Self {
        Series {
            beads,
            interval,
            start_time: 0.0,
            next_sample: 0,
            time: Vec::new(),
            velocity: Vec::new(),
        }
    }

    fn next_time(&self) -> f64 {
        self.start_time + self.next_sample as f64 * self.interval
    }

    /// The velocity samples of one bead (0-based), at [`Series::time`], if it is sampled.
    pub fn column(&self, bead: usize) -> Option<Vec<f64>> {
        let c = self.beads.iter().position(|&b| b == bead)?;
        Some(self.velocity.iter().map(|row| row[c]).collect())
    }
}

impl Observer for Series {
    fn start(&mut self, _chain: &Chain, s: &State) -> Result<(), RunError> {
        self.start_time = s.t;
        self.time.push(s.t);
        self.velocity
            .push(self.beads.iter().map(|&i| s.v[i]).collect());
        self.next_sample = 1;
        Ok(())
    }

    fn observe(&mut self, _chain: &Chain, view: &StepView) -> Result<(), RunError> {
        loop {
            let t = self.next_time();
            if t > view.cur.t {
                break;
            }
            self.time.push(t);
            self.velocity
                .push(self.beads.iter().map(|&i| view.velocity_at(i, t)).collect());
            self.next_sample += 1;
        }
        Ok(())
    }

    fn reads_dense_output(&self) -> bool {
        true
    }

    fn file_name(&self) -> Option<&'static str> {
        Some("series.csv")
    }

    fn write(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let mut header = vec!["time".to_string()];
        header.extend(self.beads.iter().map(|b| format!("v_{}", b + 1)));
        let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        let rows = self.time.iter().zip(&self.velocity).map(|(t, v)| {
            let mut r = vec![*t];
            r.extend(v);
            r
        });
        super::write_csv(w, &h, rows)
    }
}
