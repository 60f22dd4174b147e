//! The splittings on velocity-dependent forces: kicks that solve `v' = a(x, v)` at fixed `x`.
//!
//! A splitting alternates drifts `x += d h v` (exact for any force) with kicks, which for
//! `x'' = a(x)` are exact too (`v += c h a(x)`). With damped contacts the kick is the flow of
//! `v' = a(x, v)` at fixed `x`, no longer a single evaluation. granchain approximates each kick
//! of weight `tau = c h` with the **trapezoidal rule in `v` only**,
//!
//! ```text
//! v_new = v + (tau / 2) (a(x, v) + a(x, v_new)),
//! ```
//!
//! solved by fixed-point iteration from the explicit-Euler guess `v + tau a(x, v)`. The
//! trapezoidal rule is symmetric (its adjoint is itself) and second order, so velocity
//! Verlet built from two such half kicks around an exact drift stays symmetric and second
//! order, and `x` is still advanced by the exact drift. The composition orders of the higher
//! splittings rest on exact sub-flows, which a trapezoidal kick is not: their order on a
//! damped chain drops to 2 (docs/dissipation.md §4 has the argument and the measured orders).
//! With no damping, none of this runs: the elastic kernels do the step.
//!
//! The iteration contracts with the factor `(tau/2) |da/dv|`, the step over the damping time
//! (about `h / T0` times the dimensionless damping, far below 1 at any stable step); it stops
//! when an iterate repeats the previous one to the last bit or after [`MAX_ITERATIONS`], and
//! every force evaluation is counted.

use crate::chain::Chain;
use crate::state::State;

/// Iterations of one trapezoidal kick at most (the contraction factor is below 1e-2 at any
/// step the stability limit allows, so 1e-16 is reached in a handful).
pub const MAX_ITERATIONS: usize = 40;

/// Scratch vectors of the damped splitting step (allocated once, in [`DampedScratch::ensure`]).
#[derive(Debug, Default, Clone)]
pub struct DampedScratch {
    a0: Vec<f64>,
    a1: Vec<f64>,
    v_start: Vec<f64>,
}

impl DampedScratch {
    /// Make room for `n` beads (allocates only when `n` changes).
    pub fn ensure(&mut self, n: usize) {
        if self.a0.len() != n {
            self.a0 = vec![0.0; n];
            self.a1 = vec![0.0; n];
            self.v_start = vec![0.0; n];
        }
    }
}

/// One trapezoidal kick of weight `tau` on `v` at positions `x`, with `a0 = a(x, v)` on entry.
/// Returns the force evaluations spent.
fn kick(chain: &Chain, x: &[f64], v: &mut [f64], tau: f64, s: &mut DampedScratch) -> u64 {
    let half = 0.5 * tau;
    s.v_start.copy_from_slice(v);
    for (vi, &a) in v.iter_mut().zip(&s.a0) {
        *vi += tau * a;
    }
    let mut evals = 0;
    for _ in 0..MAX_ITERATIONS {
        chain.accelerations_xv(x, v, &mut s.a1);
        evals += 1;
        let mut same = true;
        for (((vi, &v0), &a0), &a1) in v.iter_mut().zip(&s.v_start).zip(&s.a0).zip(&s.a1) {
            let new = v0 + half * (a0 + a1);
            same &= new == *vi;
            *vi = new;
        }
        if same {
            break;
        }
    }
    evals
}

/// One step of the splitting `(kicks, drifts)` (the tables of [`super::splitting`]) on a
/// damped chain, every bead swept: `next.x`, `next.v` and `next.a = a(next.x, next.v)` on
/// return; `cur.a = a(cur.x, cur.v)` on entry. Returns the force evaluations spent.
pub fn damped_splitting_step(
    chain: &Chain,
    kicks: &[f64],
    drifts: &[f64],
    h: f64,
    cur: &State,
    next: &mut State,
    s: &mut DampedScratch,
) -> u64 {
    let n = chain.len();
    s.ensure(n);
    next.x.copy_from_slice(&cur.x);
    next.v.copy_from_slice(&cur.v);
    s.a0.copy_from_slice(&cur.a);
    // `a0` holds a(x, v) of the current (x, v) while `fresh`.
    let mut fresh = true;
    let mut evals = 0;
    for (i, &c) in kicks.iter().enumerate() {
        if c != 0.0 {
            if !fresh {
                chain.accelerations_xv(&next.x, &next.v, &mut s.a0);
                evals += 1;
            }
            evals += kick(chain, &next.x, &mut next.v, c * h, s);
            fresh = false;
        }
        if let Some(&d) = drifts.get(i) {
            let dh = d * h;
            for (x, &v) in next.x.iter_mut().zip(&next.v) {
                *x += dh * v;
            }
            fresh = false;
        }
    }
    chain.accelerations_xv(&next.x, &next.v, &mut next.a);
    evals + 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::law::{ContactEnd, DampingModel};
    use crate::chain::{ChainBuilder, Material};

    /// Two damped beads in a long contact: the trapezoidal kick is a symmetric map, so a
    /// kick of `tau` followed by one of `-tau` returns to the start (to the iteration's
    /// rounding), which the explicit-Euler guess alone would miss by `O(tau^2)`.
    #[test]
    fn trapezoidal_kick_is_symmetric() {
        let steel = Material {
            youngs_modulus: 193e9,
            poisson_ratio: 0.3,
        };
        let chain = ChainBuilder::uniform(3, 0.025, 7900.0, steel)
            .precompression(100.0)
            .damping(DampingModel::Viscoelastic, ContactEnd::Force, vec![1e-4])
            .build()
            .unwrap();
        let x = vec![1e-6, 0.0, -1e-6];
        let v0 = vec![0.5, -0.2, 0.1];
        let mut v = v0.clone();
        let mut s = DampedScratch::default();
        s.ensure(3);
        let tau = 2e-6;
        chain.accelerations_xv(&x, &v, &mut s.a0);
        kick(&chain, &x, &mut v, tau, &mut s);
        let moved = (0..3).map(|i| (v[i] - v0[i]).abs()).fold(0.0, f64::max);
        chain.accelerations_xv(&x, &v, &mut s.a0);
        kick(&chain, &x, &mut v, -tau, &mut s);
        let back = (0..3).map(|i| (v[i] - v0[i]).abs()).fold(0.0, f64::max);
        assert!(moved > 1e-3, "the kick did something: {moved}");
        // Rounding of a handful of additions of O(1) velocities.
        assert!(back < 1e-14, "not symmetric: {back:e}");
    }
}
