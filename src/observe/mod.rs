//! Observers: what a run records, the same for every method.
//!
//! Call contract: [`Observer::start`] once with the initial state, [`Observer::observe`] after
//! every accepted step with a [`StepView`] of the step's two ends, [`Observer::finish`] once
//! with the final state. Between the ends of a step an observer interpolates with the cubic
//! Hermite polynomial of each bead's velocity (derivative: acceleration) or displacement
//! (derivative: velocity), which every method supports because every method leaves `a` valid;
//! so no observable is quantised to the step grid. A method with an interpolant of its own
//! (the adaptive pairs' quintic Hermite, [`dense`]) offers it in the view, and the view's
//! `*_at` functions and the event locators of the built-in observers use it instead.
//!
//! The driver ([`crate::run::run`]) holds the observers of a run in an [`Observers`] set: the
//! [`Peaks`] observer, which the stop condition and progress read, and every observer of
//! [`REGISTRY`] that the run's [`Observe`] settings ask for. A new observer is one file with
//! its type, its [`Observer`] impl (including its result file, if any) and a `register`
//! function, plus one line in [`REGISTRY`]; [`crate::output::write_run`] writes its file with
//! the others.

pub mod contacts;
pub mod dense;
pub mod invariants;
pub mod peaks;
pub mod profiles;
pub mod series;

/// Kept so observer code can keep writing `hermite::`; the module lives in `numerics`.
pub use crate::numerics::hermite;
pub use dense::{BeadMotion, DenseOutput, Quantity};

use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;
use invariants::Limits;
use peaks::Peaks;
use std::any::Any;
use std::io::Write;

/// What a run records besides peaks and invariants.
#[derive(Debug, Clone, Default)]
pub struct Observe {
    /// Absolute peak threshold, m/s.
    pub peak_threshold: f64,
    /// Snapshot when the leading peak reaches these beads (0-based).
    pub snapshot_beads: Vec<usize>,
    /// Snapshots at these times, s.
    pub snapshot_times: Vec<f64>,
    /// Sample these beads (0-based) every `series_interval` seconds.
    pub series_beads: Vec<usize>,
    /// Sampling interval of the time series, s; `None`: no series.
    pub series_interval: Option<f64>,
    /// Contacts to follow (0-based: contact i is between beads i and i+1).
    pub contacts: Vec<usize>,
    /// Sample energy and momentum every this many steps.
    pub invariants_every: u64,
    /// Sample them by time instead: at the end of the first accepted step at or after each
    /// multiple of this interval, s (`invariants_every` is then not used).
    pub invariants_interval: Option<f64>,
    /// Health limits beyond which a run is stopped.
    pub limits: Limits,
}

/// The two ends of one accepted step.
#[derive(Clone, Copy)]
pub struct StepView<'a> {
    /// State at the start of the step.
    pub prev: &'a State,
    /// State at the end of the step.
    pub cur: &'a State,
    /// Index of this step (1 for the first).
    pub step: u64,
    /// Beads from this index on have x = v = a = 0 exactly at both ends of the step
    /// ([`crate::integrators::Integrator::active_len`]); observers may skip them.
    pub active: usize,
    /// `cur` is an observer sub-step of the method (an interpolant inside a longer step,
    /// [`crate::integrators::Integrator::interpolated`]), not a state the method computed.
    pub interpolated: bool,
    /// The method's own interpolant of the internal step containing this one, if it has one
    /// ([`crate::integrators::Integrator::dense_output`]).
    pub dense: Option<&'a dyn DenseOutput>,
}

impl StepView<'_> {
    /// Step size, s.
    pub fn h(&self) -> f64 {
        self.cur.t - self.prev.t
    }
    /// The method's motion of bead `i` over its internal step, with this step's ends in its
    /// `theta`; `None` when the method has no interpolant of its own.
    pub fn motion(&self, i: usize) -> Option<(BeadMotion, f64, f64)> {
        self.dense.map(|d| {
            let m = d.bead(i);
            (m, m.theta(self.prev.t), m.theta(self.cur.t))
        })
    }

    /// Velocity of bead `i` at `t` inside the step (the method's interpolant, or the cubic
    /// Hermite of the two ends).
    pub fn velocity_at(&self, i: usize, t: f64) -> f64 {
        if let Some(d) = self.dense {
            let m = d.bead(i);
            return m.velocity(m.theta(t));
        }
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
    /// Displacement of bead `i` at `t` inside the step (the method's interpolant, or the
    /// cubic Hermite of the two ends).
    pub fn displacement_at(&self, i: usize, t: f64) -> f64 {
        if let Some(d) = self.dense {
            let m = d.bead(i);
            return m.displacement(m.theta(t));
        }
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

/// Something that watches a run. `Any` so that a finished run can hand back each observer by
/// its type ([`Observers::take`], [`crate::run::RunOutput::observer`]); `Send + Sync` so that
/// a finished run can be handed between threads.
///
/// `observe` is called once per accepted step through dynamic dispatch: an observer does its
/// per-bead work inside one call, and allocates only when it records something.
pub trait Observer: Any + Send + Sync {
    /// Once, before the first step, with the initial state. An error stops the run.
    fn start(&mut self, _chain: &Chain, _state: &State) -> Result<(), RunError> {
        Ok(())
    }
    /// After every accepted step. An error stops the run.
    fn observe(&mut self, chain: &Chain, view: &StepView) -> Result<(), RunError>;
    /// Whether this observer looks inside a step only through [`StepView`]'s interpolating
    /// functions and event locators ([`StepView::velocity_at`], [`StepView::motion`], ...),
    /// which use the method's own interpolant when it has one. When every observer of a run
    /// does, a method may hand its steps whole instead of cutting them into sub-steps for the
    /// cubic ([`crate::integrators::Integrator::set_dense_observers`]). Asked after
    /// [`Observer::start`]; `false` unless said.
    fn reads_dense_output(&self) -> bool {
        false
    }
    /// Once, when the run has reached its stop, with the final state and the number of
    /// accepted steps. An error stops the run.
    fn finish(&mut self, _chain: &Chain, _state: &State, _steps: u64) -> Result<(), RunError> {
        Ok(())
    }
    /// Name of the result file this observer writes into a run's directory, or `None` when it
    /// has nothing to write.
    fn file_name(&self) -> Option<&'static str> {
        None
    }
    /// Write the result file named by [`Observer::file_name`].
    fn write(&self, _w: &mut dyn Write) -> std::io::Result<()> {
        Ok(())
    }
}

/// Builds an observer from a run's settings, or `None` when the settings do not ask for it.
pub type Register = fn(&Chain, &Observe) -> Option<Box<dyn Observer>>;

/// Every observer a run can have besides [`Peaks`], in the order their files are written.
pub const REGISTRY: &[Register] = &[
    series::register,
    profiles::register,
    contacts::register,
    invariants::register,
];

/// The observers of one run: [`Peaks`] (always: the stop condition and progress read the
/// leading pulse) and any others, called in order.
pub struct Observers {
    /// Velocity peaks of every bead.
    pub peaks: Peaks,
    others: Vec<Box<dyn Observer>>,
}

impl Observers {
    /// Peaks and every registered observer that `observe` asks for.
    pub fn new(chain: &Chain, observe: &Observe) -> Self {
        Observers {
            peaks: Peaks::new(chain.len(), observe.peak_threshold),
            others: REGISTRY
                .iter()
                .filter_map(|register| register(chain, observe))
                .collect(),
        }
    }

    /// Add an observer (called after the ones already held).
    pub fn push(&mut self, observer: Box<dyn Observer>) {
        self.others.push(observer);
    }

    /// [`Observer::start`] of every observer.
    pub fn start(&mut self, chain: &Chain, state: &State) -> Result<(), RunError> {
        self.peaks.start(chain, state)?;
        self.others
            .iter_mut()
            .try_for_each(|o| o.start(chain, state))
    }

    /// Whether every observer reads the method's interpolant ([`Observer::reads_dense_output`]).
    pub fn read_dense_output(&self) -> bool {
        self.peaks.reads_dense_output() && self.others.iter().all(|o| o.reads_dense_output())
    }

    /// [`Observer::observe`] of every observer.
    #[inline]
    pub fn observe(&mut self, chain: &Chain, view: &StepView) -> Result<(), RunError> {
        self.peaks.observe(chain, view)?;
        for o in &mut self.others {
            o.observe(chain, view)?;
        }
        Ok(())
    }

    /// [`Observer::finish`] of every observer.
    pub fn finish(&mut self, chain: &Chain, state: &State, steps: u64) -> Result<(), RunError> {
        self.peaks.finish(chain, state, steps)?;
        self.others
            .iter_mut()
            .try_for_each(|o| o.finish(chain, state, steps))
    }

    /// Remove and return the first held observer of type `T` (not [`Peaks`]).
    pub fn take<T: Observer>(&mut self) -> Option<T> {
        let i = self
            .others
            .iter()
            .position(|o| (o.as_ref() as &dyn Any).is::<T>())?;
        let o: Box<dyn Any> = self.others.remove(i);
        o.downcast::<T>().ok().map(|b| *b)
    }

    /// Split into the peaks and the other observers.
    pub fn into_parts(self) -> (Peaks, Vec<Box<dyn Observer>>) {
        (self.peaks, self.others)
    }
}

/// Stream rows as CSV with the given header into `w` (the format of every CSV result file).
pub fn write_csv<R: serde::Serialize>(
    w: &mut dyn Write,
    header: &[&str],
    rows: impl IntoIterator<Item = R>,
) -> std::io::Result<()> {
    let mut c = csv::WriterBuilder::new().has_headers(false).from_writer(w);
    c.write_record(header)?;
    for r in rows {
        c.serialize(r)?;
    }
    c.flush()
}
