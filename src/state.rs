//! The state of a chain at one instant: named fields, never a positional pair.

use crate::chain::Chain;

/// Displacements, velocities and accelerations of every bead at time `t`.
///
/// `a` is always `chain.accelerations(x)` (`chain.accelerations_xv(x, v)` on a damped chain): every method leaves it valid at the end of a step,
/// so observers can interpolate between steps with cubic Hermite polynomials.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Displacement of each bead from its initial position, m.
    pub x: Vec<f64>,
    /// Velocity of each bead, m/s.
    pub v: Vec<f64>,
    /// Acceleration of each bead, m/s^2.
    pub a: Vec<f64>,
}

impl State {
    /// A state at t = 0 with zero displacement and the given velocities; `a` is evaluated.
    pub fn at_rest_with_velocities(chain: &Chain, v: Vec<f64>) -> Self {
        let n = chain.len();
        assert_eq!(v.len(), n);
        let x = vec![0.0; n];
        let mut a = vec![0.0; n];
        // a(x, v): the elastic kernel itself unless the contacts are damped.
        chain.accelerations_xv(&x, &v, &mut a);
        State { t: 0.0, x, v, a }
    }

    /// A zero state of `n` beads (scratch buffers).
    pub fn zeros(n: usize) -> Self {
        State {
            t: 0.0,
            x: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
        }
    }

    /// Copy every field of `other` into `self` without allocating.
    pub fn copy_from(&mut self, other: &State) {
        self.t = other.t;
        self.x.copy_from_slice(&other.x);
        self.v.copy_from_slice(&other.v);
        self.a.copy_from_slice(&other.a);
    }
}
