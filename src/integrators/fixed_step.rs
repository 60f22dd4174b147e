//! The fixed-step harness: everything a fixed-step method does besides its scheme.
//!
//! [`FixedStep`] owns the exact step clock ([`StepClock`]: `t = t0 + n dt`, the last step
//! shortened to land on the end time), the active region ([`ActiveRegion`]: beads ahead of
//! the pulse that are exactly zero) and the work counters, and starts them from the first
//! state it sees (in [`Integrator::start`], or in the first `step` if `start` was not called).
//! A method file supplies only a [`FixedScheme`] (one step of size `h`) and its
//! `MethodInfo`. The scheme's `advance` is called once per step, so the harness adds no
//! indirection inside the per-bead loops.

use super::active::ActiveRegion;
use super::{Counters, Integrator, MethodInfo, StepClock};
use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;

/// One step of a fixed-step scheme.
pub trait FixedScheme: Send {
    /// Allocate scratch for a chain of `n` beads (called when the harness starts a run; must
    /// make `advance` allocation-free).
    fn prepare(&mut self, _n: usize) {}

    /// Whether the scheme sweeps only the active region, so that beads from
    /// `region.active` on are exactly zero in the state it produced (reported to the
    /// observers through [`Integrator::active_len`]).
    fn tracks_active(&self) -> bool;

    /// Advance `cur` by `h` into `next` (`x`, `v` and `a = accelerations(x)` valid on
    /// return; the harness sets `next.t`), keeping `region` up to date. Returns the force
    /// evaluations spent. Must not allocate.
    fn advance(
        &mut self,
        chain: &Chain,
        h: f64,
        cur: &State,
        next: &mut State,
        region: &mut ActiveRegion,
    ) -> u64;
}

/// A fixed-step method: a [`FixedScheme`] driven by the step clock, with its active region
/// and counters.
pub struct FixedStep<S> {
    info: &'static MethodInfo,
    dt: f64,
    clock: Option<StepClock>,
    region: ActiveRegion,
    /// The method's own step.
    pub scheme: S,
}

impl<S: FixedScheme> FixedStep<S> {
    /// The method `info` stepping `scheme` with step `dt`.
    pub fn with_scheme(info: &'static MethodInfo, dt: f64, scheme: S) -> Self {
        FixedStep {
            info,
            dt,
            clock: None,
            region: ActiveRegion::default(),
            scheme,
        }
    }

    /// The active region after the last step.
    pub fn region(&self) -> &ActiveRegion {
        &self.region
    }
}

impl<S: FixedScheme> Integrator for FixedStep<S> {
    fn info(&self) -> &'static MethodInfo {
        self.info
    }

    fn start(&mut self, chain: &Chain, state: &State) -> Result<(), RunError> {
        self.clock = Some(StepClock::new(state.t, self.dt));
        self.region = ActiveRegion::start(state);
        self.scheme.prepare(chain.len());
        Ok(())
    }

    fn active_len(&self) -> Option<usize> {
        self.scheme.tracks_active().then_some(self.region.active)
    }

    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        counters: &mut Counters,
    ) -> Result<(), RunError> {
        if self.clock.is_none() {
            self.start(chain, cur)?;
        }
        let clock = self.clock.as_mut().expect("started above");
        let (h, t_new) = clock.next_step(cur.t, t_max);
        let evaluations = self.scheme.advance(chain, h, cur, next, &mut self.region);
        next.t = t_new;
        counters.steps += 1;
        counters.force_evaluations += evaluations;
        Ok(())
    }
}
