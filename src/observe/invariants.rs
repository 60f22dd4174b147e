//! Energy and momentum over the run, and the health checks that stop a run that has blown up.
//!
//! Sampled every `every` steps at a state the method computed (and at the first and last
//! state): the energy costs as much as a force evaluation, so sampling every step would double
//! the cost of velocity Verlet. The largest error is therefore the largest over the samples;
//! at the default interval of 16 steps a pulse takes thousands of steps to cross one contact,
//! so the sampled maximum is close to the true one.
//!
//! Or sampled by time (`interval`): at the end of the first accepted step at or after each
//! multiple of the interval. The adaptive methods sample so by default, every half collision
//! time (`delta_max / 2v`, [`crate::integrators::scales`]): their steps shrink with the
//! tolerance, and a per-step sample (as costly as one of the five or so evaluations of a step)
//! would add a quarter to their cost at the tolerances where they are meant to win, while the
//! energy error, an accumulated drift, changes on the scale of a collision.
//!
//! No result file: the summaries go to `summary.json`.

use super::{Observe, Observer, StepView};
use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;
use serde::Serialize;

/// Limits beyond which a run is stopped as unphysical.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    /// Largest overlap allowed, as a fraction of the smaller radius of the contact.
    pub overlap: f64,
    /// Largest relative energy error allowed.
    pub energy_error: f64,
}

impl Default for Limits {
    fn default() -> Self {
        // Hertz theory assumes small strain: contact radius sqrt(R delta) << R. At delta = 0.1 R
        // the contact radius is already 0.32 R, far outside the theory; the paper's overlaps
        // are 2e-3 R. A relative energy error of 1e-2 means the trajectory is meaningless.
        Limits {
            overlap: 0.1,
            energy_error: 1e-2,
        }
    }
}

/// One conserved quantity over a run.
#[derive(Debug, Clone, Serialize)]
pub struct InvariantSummary {
    /// Value at the initial state.
    pub initial: f64,
    /// Value at the last sample.
    #[serde(rename = "final")]
    pub final_: f64,
    /// Largest relative error over the samples. On a damped chain, of the energy balance
    /// `K + U + D` against the initial energy (`D` the dissipated energy).
    pub max_relative_error: f64,
    /// Energy dissipated by the damped contacts up to the last sample, J (damped chains only;
    /// `initial` and `final` are then the mechanical energy `K + U`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dissipated: Option<f64>,
    /// The same per contact, J: the left wall first, then contact j (beads j, j+1) at entry
    /// j, the right wall last (`N + 1` entries; damped chains only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dissipated_per_contact: Option<Vec<f64>>,
}

/// Energy and momentum observer, with the run's health checks.
#[derive(Debug, Clone)]
pub struct Invariants {
    /// Sample every this many accepted steps (when `interval` is `None`).
    pub every: u64,
    /// Sample at the first accepted step ending at or after each multiple of this, s.
    pub interval: Option<f64>,
    /// Time of the next sample by `interval`.
    next_sample: f64,
    limits: Limits,
    initial_energy: f64,
    initial_momentum: f64,
    /// Scale for momentum errors: the larger of |P0| and sum m|v0|, so that a chain with zero
    /// net momentum still gets a relative measure.
    momentum_scale: f64,
    /// Energy summary.
    pub energy: InvariantSummary,
    /// Momentum summary.
    pub momentum: InvariantSummary,
    /// The dissipated energy of a damped chain (`None` for an elastic one).
    dissipation: Option<Dissipated>,
}

/// The work of the damping forces, accumulated every step by Simpson's rule on the step's
/// cubic Hermite interpolant (docs/dissipation.md §3): `D += h/6 (P0 + 4 P_mid + P1)` per
/// contact, with the power `P = (F - F_el) d'` at the step's ends and at its midpoint
/// `x_mid = (x0 + x1)/2 + h (v0 - v1)/8`, `v_mid = (v0 + v1)/2 + h (a0 - a1)/8`. Fourth order
/// where the power is smooth, so the balance `K + U + D - E0` measures the method's error,
/// not the quadrature's (the power has kinks where a contact opens or its force is clipped;
/// their cost is O(h^2) per event).
#[derive(Debug, Clone)]
struct Dissipated {
    per_contact: Vec<f64>,
    total: f64,
    p_start: Vec<f64>,
    p_mid: Vec<f64>,
    p_end: Vec<f64>,
    x_mid: Vec<f64>,
    v_mid: Vec<f64>,
}

impl Dissipated {
    fn new(chain: &Chain, s: &State) -> Self {
        let n = chain.len();
        let mut d = Dissipated {
            per_contact: vec![0.0; n + 1],
            total: 0.0,
            p_start: vec![0.0; n + 1],
            p_mid: vec![0.0; n + 1],
            p_end: vec![0.0; n + 1],
            x_mid: vec![0.0; n],
            v_mid: vec![0.0; n],
        };
        chain.dissipation_powers(&s.x, &s.v, &mut d.p_start);
        d
    }

    fn step(&mut self, chain: &Chain, prev: &State, cur: &State) {
        let h = cur.t - prev.t;
        let q = 0.125 * h;
        for i in 0..chain.len() {
            self.x_mid[i] = 0.5 * (prev.x[i] + cur.x[i]) + q * (prev.v[i] - cur.v[i]);
            self.v_mid[i] = 0.5 * (prev.v[i] + cur.v[i]) + q * (prev.a[i] - cur.a[i]);
        }
        chain.dissipation_powers(&self.x_mid, &self.v_mid, &mut self.p_mid);
        chain.dissipation_powers(&cur.x, &cur.v, &mut self.p_end);
        let w = h / 6.0;
        let mut total = 0.0;
        for j in 0..self.per_contact.len() {
            self.per_contact[j] += w * (self.p_start[j] + 4.0 * self.p_mid[j] + self.p_end[j]);
            total += self.per_contact[j];
        }
        self.total = total;
        std::mem::swap(&mut self.p_start, &mut self.p_end);
    }
}

/// The first multiple of `d` after `t`: the time of the next sample by interval.
fn next_multiple(t: f64, d: f64) -> f64 {
    ((t / d).floor() + 1.0) * d
}

/// Registration: invariants and health checks are part of every run.
pub fn register(_chain: &Chain, o: &Observe) -> Option<Box<dyn Observer>> {
    let mut inv = Invariants::new(o.invariants_every, o.limits);
    inv.interval = o.invariants_interval.filter(|d| d.is_finite() && *d > 0.0);
    Some(Box::new(inv))
}

impl Invariants {
    /// Sample every `every` steps (at least 1); stop a run beyond `limits`.
    pub fn new(every: u64, limits: Limits) -> Self {
        let z = InvariantSummary {
            initial: 0.0,
            final_: 0.0,
            max_relative_error: 0.0,
            dissipated: None,
            dissipated_per_contact: None,
        };
        Invariants {
            every: every.max(1),
            interval: None,
            next_sample: 0.0,
            limits,
            initial_energy: 0.0,
            initial_momentum: 0.0,
            momentum_scale: 1.0,
            energy: z.clone(),
            momentum: z,
            dissipation: None,
        }
    }

    /// Record the initial energy and momentum.
    pub fn begin(&mut self, chain: &Chain, s: &State) {
        if let Some(d) = self.interval {
            self.next_sample = next_multiple(s.t, d);
        }
        self.initial_energy = chain.energy(&s.x, &s.v);
        self.initial_momentum = chain.momentum(&s.v);
        let abs_p: f64 = chain.mass.iter().zip(&s.v).map(|(m, v)| m * v.abs()).sum();
        self.momentum_scale = self
            .initial_momentum
            .abs()
            .max(abs_p)
            .max(f64::MIN_POSITIVE);
        self.energy.initial = self.initial_energy;
        self.energy.final_ = self.initial_energy;
        self.momentum.initial = self.initial_momentum;
        self.momentum.final_ = self.initial_momentum;
        if chain.is_damped() {
            self.dissipation = Some(Dissipated::new(chain, s));
            self.energy.dissipated = Some(0.0);
        }
    }

    /// The energy dissipated so far, J (zero on an elastic chain).
    pub fn dissipated(&self) -> f64 {
        self.dissipation.as_ref().map_or(0.0, |d| d.total)
    }

    /// Sample the invariants and check the state; `step` is the accepted-step count.
    /// `active`: beads from there on are at rest at zero displacement.
    pub fn sample(
        &mut self,
        chain: &Chain,
        s: &State,
        step: u64,
        active: usize,
    ) -> Result<(), RunError> {
        let a = active.min(s.v.len());
        check_state(chain, s, step, &self.limits, a)?;
        let e = chain.energy_prefix(&s.x, &s.v, a);
        let p = chain.momentum(&s.v[..a]);
        // The balance K + U + D on a damped chain (D = 0 and `e` itself when elastic).
        let balance = match &self.dissipation {
            None => e,
            Some(d) => {
                self.energy.dissipated = Some(d.total);
                e + d.total
            }
        };
        let de = if self.initial_energy != 0.0 {
            ((balance - self.initial_energy) / self.initial_energy).abs()
        } else {
            (balance - self.initial_energy).abs()
        };
        let dp = ((p - self.initial_momentum) / self.momentum_scale).abs();
        self.energy.final_ = e;
        self.momentum.final_ = p;
        self.energy.max_relative_error = self.energy.max_relative_error.max(de);
        self.momentum.max_relative_error = self.momentum.max_relative_error.max(dp);
        if de > self.limits.energy_error {
            return Err(RunError::EnergyDrift {
                error: de,
                limit: self.limits.energy_error,
                time: s.t,
                step,
            });
        }
        Ok(())
    }
}

impl Observer for Invariants {
    /// Checks the initial state, then records its energy and momentum.
    fn start(&mut self, chain: &Chain, s: &State) -> Result<(), RunError> {
        check_state(chain, s, 0, &self.limits, s.v.len())?;
        self.begin(chain, s);
        Ok(())
    }

    /// Every `every` accepted steps, at the step's end (not at an observer sub-step: that is
    /// an interpolant, not a state of the method).
    #[inline]
    fn observe(&mut self, chain: &Chain, view: &StepView) -> Result<(), RunError> {
        if let Some(d) = &mut self.dissipation {
            d.step(chain, view.prev, view.cur);
        }
        if view.interpolated {
            return Ok(());
        }
        let due = match self.interval {
            None => view.step.is_multiple_of(self.every),
            Some(_) => view.cur.t >= self.next_sample,
        };
        if due {
            if let Some(d) = self.interval {
                // One sample per step at most.
                self.next_sample = next_multiple(view.cur.t, d);
            }
            self.sample(chain, view.cur, view.step, view.active)?;
        }
        Ok(())
    }

    /// An elastic chain's invariants are sampled at step ends only. A damped chain's
    /// dissipated energy is summed over the steps handed out, from their two ends; it wants
    /// the sub-steps.
    fn reads_dense_output(&self) -> bool {
        self.dissipation.is_none()
    }

    /// A last sample of the whole chain.
    fn finish(&mut self, chain: &Chain, s: &State, steps: u64) -> Result<(), RunError> {
        if let Some(d) = &self.dissipation {
            self.energy.dissipated_per_contact = Some(d.per_contact.clone());
        }
        self.sample(chain, s, steps, s.v.len())
    }
}

/// Stop a run whose state is not finite or whose overlaps are beyond physical sense. Beads
/// `active..N` are known to be exactly zero and are not looked at.
pub fn check_state(
    chain: &Chain,
    s: &State,
    step: u64,
    limits: &Limits,
    active: usize,
) -> Result<(), RunError> {
    for (quantity, vals) in [
        ("velocity", &s.v),
        ("displacement", &s.x),
        ("acceleration", &s.a),
    ] {
        // One branch-free (vectorised) pass, and the position only when something is wrong.
        if !all_finite(&vals[..active]) {
            let i = vals.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return Err(RunError::NonFinite {
                quantity,
                bead: i + 1,
                time: s.t,
                step,
            });
        }
    }
    if !chain.overlap_beyond(&s.x, active, limits.overlap) {
        return Ok(());
    }
    let (rel, c) = chain.largest_relative_overlap(&s.x, active);
    if rel > limits.overlap || rel.is_nan() {
        let n = chain.len();
        let contact = match c {
            usize::MAX => "the left wall contact (bead 1)".to_string(),
            c if c == n - 1 => format!("the right wall contact (bead {n})"),
            c => format!("contact {}-{}", c + 1, c + 2),
        };
        return Err(RunError::Overlap {
            contact,
            relative: rel,
            limit: limits.overlap,
            time: s.t,
            step,
        });
    }
    Ok(())
}

fn all_finite(v: &[f64]) -> bool {
    crate::dispatch!(
        crate::simd::level(),
        v.iter().fold(true, |ok, x| ok & x.is_finite())
    )
}
