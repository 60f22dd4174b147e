//! The state of a chain at one instant: named fields, never a positional pair.
//!
//! Its rows are [`PerBead`] arrays, each placed in its own slot of the page layout the
//! kernels rely on ([`crate::layout`]).

use crate::chain::Chain;
use crate::layout::slot::{A as A_SLOT, V as V_SLOT, X as X_SLOT};
pub use crate::layout::PerBead;

/// Displacements, velocities and accelerations of every bead at time `t`.
///
/// `a` is always `chain.accelerations(x)` (`chain.accelerations_xv(x, v)` on a damped chain): every method leaves it valid at the end of a step,
/// so observers can interpolate between steps with cubic Hermite polynomials.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, s.
    pub t: f64,
    /// Displacement of each bead from its initial position, m.
    pub x: PerBead,
    /// Velocity of each bead, m/s.
    pub v: PerBead,
    /// Acceleration of each bead, m/s^2.
    pub a: PerBead,
}

impl State {
    /// A state from its values, each row placed in its slot (module docs).
    pub fn new(t: f64, x: &[f64], v: &[f64], a: &[f64]) -> Self {
        assert!(x.len() == v.len() && v.len() == a.len());
        State {
            t,
            x: PerBead::from_slice(x, X_SLOT),
            v: PerBead::from_slice(v, V_SLOT),
            a: PerBead::from_slice(a, A_SLOT),
        }
    }

    /// A state at t = 0 with zero displacement and the given velocities; `a` is evaluated.
    pub fn at_rest_with_velocities(chain: &Chain, v: Vec<f64>) -> Self {
        let n = chain.len();
        assert_eq!(v.len(), n);
        let mut s = State::zeros(n);
        s.v.copy_from_slice(&v);
        // a(x, v): the elastic kernel itself unless the contacts are damped.
        chain.accelerations_xv(&s.x, &s.v, &mut s.a);
        s
    }

    /// A zero state of `n` beads (scratch buffers).
    pub fn zeros(n: usize) -> Self {
        State {
            t: 0.0,
            x: PerBead::zeros(n, X_SLOT),
            v: PerBead::zeros(n, V_SLOT),
            a: PerBead::zeros(n, A_SLOT),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{PAGE, SLOT_STRIDE};

    /// Every row starts at its slot's page offset, whatever the length and allocator placement
    /// (what the kernels' speed at power-of-two lengths relies on), and holds its values.
    #[test]
    fn rows_start_at_their_slot_offset() {
        for n in [1, 7, 64, 1000, 1024, 4096, 4104, 70000] {
            let s = State::zeros(n);
            let c = s.clone();
            for (r, slot) in [
                (&s.x, 0),
                (&s.v, 1),
                (&s.a, 2),
                (&c.x, 0),
                (&c.v, 1),
                (&c.a, 2),
            ] {
                assert_eq!(r.len(), n);
                assert_eq!(
                    r.as_ptr() as usize % PAGE,
                    slot * SLOT_STRIDE,
                    "n {n} slot {slot}"
                );
            }
        }
        let v: Vec<f64> = (0..4096).map(|i| i as f64).collect();
        let r = PerBead::from_slice(&v, 4);
        assert_eq!(r.slot(), 1);
        assert_eq!(&r[..], &v[..]);
        assert_eq!(r.clone().into_vec(), v);
    }
}
