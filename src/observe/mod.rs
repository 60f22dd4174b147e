//! Observers: what a run records, the same for every method.
//!
//! Call contract: [`Observer::start`] once with the initial state, [`Observer::observe`] after
//! every accepted step with a [`StepView`] of the step's two ends, [`Observer::finish`] once
//! with the final state. Between the ends of a step an observer interpolates with the cubic
//! Hermite polynomial of each bead's velocity (derivative: acceleration) or displacement
//! (derivative: velocity), which every method supports because every method leaves `a` valid;
//! so no observable is quantised to the step grid.

pub mod contacts;
pub mod invariants;
pub mod peaks;
pub mod profiles;
pub mod series;

/// Kept so observer code can keep writing `hermite::`; the module lives in `numerics`.
pub use crate::numerics::hermite;

use crate::chain::Chain;
use crate::state::State;

/// The two ends of one accepted step.
#[derive(Clone, Copy)]
pub struct StepView<'a> {
    pub prev: &'a State,
    pub cur: &'a State,
    /// Index of this step (1 for the first).
    pub step: u64,
    /// Beads from this index on have x = v = a = 0 exactly at both ends of the step
    /// ([`crate::integrators::Integrator::active_len`]); observers may skip them.
    pub active: usize,
}

impl StepView<'_> {
    /// Step size, s.
    pub fn h(&self) -> f64 {
        self.cur.t - self.prev.t
    }
    /// Velocity of bead `i` at `t` inside the step (cubic Hermite).
    pub fn velocity_at(&self, i: usize, t: f64) -> f64 {
        let h = self.h();
        let th = if h > 0.0 { (t - self.prev.t) / h } else { 1.0 };
        hermite::value(
            self.prev.v[i],
            self.prev.a[i],
            self.cur.v[i],
            self.cur.a[i],
            h,
            th,
        )
    }
    /// Displacement of bead `i` at `t` inside the step (cubic Hermite).
    pub fn displacement_at(&self, i: usize, t: f64) -> f64 {
        let h = self.h();
        let th = if h > 0.0 { (t - self.prev.t) / h } else { 1.0 };
        hermite::value(
            self.prev.x[i],
            self.prev.v[i],
            self.cur.x[i],
            self.cur.v[i],
            h,
            th,
        )
    }
}

/// Something that watches a run.
pub trait Observer {
    fn start(&mut self, _chain: &Chain, _state: &State) {}
    fn observe(&mut self, chain: &Chain, view: &StepView);
    fn finish(&mut self, _chain: &Chain, _state: &State) {}
}
