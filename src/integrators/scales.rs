//! Scales of a chain's first collision and the default absolute tolerances made from them,
//! shared by every adaptive method (diffsol's solvers, the embedded pairs) and by the
//! collision time scale of `rk4-contact`.
//!
//! `delta_max` is the maximum overlap of the two-body collision of the fastest bead with its
//! neighbour, `delta_max = ((n+1) mu v^2 / (2 k))^{1/(n+1)}` for the contact law
//! `F = k delta^n` (docs/model.md, two-body collision); `delta_max / v` is the collision's own
//! time scale. The default displacement tolerance is `rtol * delta_max` and the velocity
//! tolerance `atol_x / (delta_max / v)`, so both halves of the state are held to the same
//! fraction of their natural scale (docs/numerics.md, tolerances).

use super::Settings;
use crate::chain::Chain;
use crate::state::State;

/// Scales of the chain's first collision, from which the default tolerances are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionScales {
    /// Largest initial speed, m/s (1 m/s when every bead is at rest).
    pub speed: f64,
    /// Two-body maximum overlap of the fastest bead with its neighbour, m.
    pub delta_max: f64,
}

impl CollisionScales {
    /// From the fastest bead of `state` and its right neighbour (left one for the last bead).
    pub fn of(chain: &Chain, state: &State) -> Self {
        let (i, speed) = state
            .v
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |(bi, bv), (i, &v)| {
                if v.abs() > bv {
                    (i, v.abs())
                } else {
                    (bi, bv)
                }
            });
        let speed = if speed > 0.0 { speed } else { 1.0 };
        let (j, c) = if i + 1 < chain.len() {
            (i + 1, i)
        } else {
            (i - 1, i - 1)
        };
        let (m1, m2) = (chain.mass[i], chain.mass[j]);
        let mu = m1 * m2 / (m1 + m2);
        let n = chain.law.exponent();
        let k = chain.stiffness[c];
        let delta_max = ((n + 1.0) * mu * speed * speed / (2.0 * k)).powf(1.0 / (n + 1.0));
        CollisionScales { speed, delta_max }
    }

    /// Time scale `delta_max / v` of the collision, s.
    pub fn time(&self) -> f64 {
        self.delta_max / self.speed
    }
}

/// The absolute tolerances (displacement, velocity) used for `settings` on this chain.
pub fn tolerances(chain: &Chain, state: &State, settings: &Settings) -> (f64, f64) {
    let sc = CollisionScales::of(chain, state);
    let atol_x = settings.atol.unwrap_or(settings.rtol * sc.delta_max);
    (atol_x, atol_x / sc.time())
}
