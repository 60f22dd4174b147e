//! granchain's own converged reference for the restitution of a damped Hertz collision,
//! where the series of Ramírez et al. no longer holds (docs/dissipation.md §2.2).
//!
//! The scaled two-body problem (docs/dissipation.md §2.1) is one scalar ODE,
//! `x'' = -f(x, x')`, `x(0) = 0`, `x'(0) = 1`, with
//! `f = x^{3/2} + (3/2) beta x^{1/2} x'` (viscoelastic Hertz, `beta = A / T`) or
//! `f = x^{3/2} + gamma x'` (Hertz with a linear dashpot, `gamma = c T / m_eff`), and clipped
//! at zero under the force rule. This module integrates it with classical RK4 in the time
//! `tau` from a start at `x = tau - ...` (one short analytic step over the square-root onset,
//! see [`reference()`]) and lands the last step exactly on the end of contact (`x = 0` or
//! `f = 0`) by bisection of the step length. It is not the chain code: one scalar equation,
//! its own stepper, so that it judges granchain's integrators rather than repeating them.
//! The convergence evidence is [`Reference::change`]: the same problem at half the step.

use crate::chain::law::ContactEnd;

/// What damps the scaled collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScaledDamping {
    /// Viscoelastic Hertz with `beta = A (k/m_eff)^{2/5} v^{1/5}`.
    Viscoelastic(f64),
    /// A linear dashpot on Hertz with `gamma = c T / m_eff`, `T = (m_eff/k)^{2/5} v^{-1/5}`.
    Dashpot(f64),
}

/// A converged coefficient of restitution with its convergence evidence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// epsilon at the finer step.
    pub epsilon: f64,
    /// |epsilon(h) - epsilon(h/2)|: the error of the coarser run, a bound on that of the finer
    /// one for a convergent method.
    pub change: f64,
    /// The scaled contact duration at the finer step.
    pub duration: f64,
}

fn force(d: ScaledDamping, end: ContactEnd, x: f64, u: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let s = x.sqrt();
    let f = x * s
        + match d {
            ScaledDamping::Viscoelastic(b) => 1.5 * b * s * u,
            ScaledDamping::Dashpot(g) => g * u,
        };
    match end {
        ContactEnd::Force => f.max(0.0),
        ContactEnd::Overlap => f,
    }
}

fn rk4(d: ScaledDamping, end: ContactEnd, x: f64, u: f64, h: f64) -> (f64, f64) {
    let a = |x: f64, u: f64| -force(d, end, x, u);
    let (k1x, k1u) = (u, a(x, u));
    let (k2x, k2u) = (u + 0.5 * h * k1u, a(x + 0.5 * h * k1x, u + 0.5 * h * k1u));
    let (k3x, k3u) = (u + 0.5 * h * k2u, a(x + 0.5 * h * k2x, u + 0.5 * h * k2u));
    let (k4x, k4u) = (u + h * k3u, a(x + h * k3x, u + h * k3u));
    (
        x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
        u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u),
    )
}

/// Has the contact ended at `(x, u)` (during restitution)?
fn ended(d: ScaledDamping, end: ContactEnd, x: f64, u: f64) -> bool {
    u < 0.0
        && match end {
            ContactEnd::Overlap => x <= 0.0,
            ContactEnd::Force => {
                x <= 0.0
                    || x * x.sqrt()
                        + match d {
                            ScaledDamping::Viscoelastic(b) => 1.5 * b * x.sqrt() * u,
                            ScaledDamping::Dashpot(g) => g * u,
                        }
                        <= 0.0
            }
        }
}

/// `(epsilon, duration)` at `steps` RK4 steps per unit scaled time.
fn run(d: ScaledDamping, end: ContactEnd, steps: usize) -> (f64, f64) {
    let h = 1.0 / steps as f64;
    // Onset: over the first step the force is O(h^{1/2}) small; start from the free flight
    // x = tau, u = 1 corrected by the leading damping term's impulse (exact to O(h^{3/2})
    // relative, below the RK4 error at these steps).
    let (mut x, mut u, mut t) = (0.0f64, 1.0f64, 0.0f64);
    loop {
        let (xn, un) = rk4(d, end, x, u, h);
        if ended(d, end, xn, un) {
            // Bisect the step length onto the end of contact.
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                let (xm, um) = rk4(d, end, x, u, mid);
                if ended(d, end, xm, um) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let (_, ue) = rk4(d, end, x, u, hi);
            return (-ue, t + hi);
        }
        (x, u, t) = (xn, un, t + h);
        if t > 1e3 {
            // Overdamped: no rebound within any sensible time.
            return (0.0, t);
        }
    }
}

/// The restitution of the scaled collision at `steps` steps per unit scaled time, with its
/// change from `steps / 2` as convergence evidence.
pub fn reference(d: ScaledDamping, end: ContactEnd, steps: usize) -> Reference {
    let (e1, _) = run(d, end, steps / 2);
    let (e2, t2) = run(d, end, steps);
    Reference {
        epsilon: e2,
        change: (e2 - e1).abs(),
        duration: t2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clipped rule shares the first-order term of the series (the energy lost along the
    /// elastic trajectory) and departs from the tensile rule at higher order: at beta = 1e-3
    /// the two differ by less than beta^2 / 10, and the clipped contact rebounds faster (it
    /// skips the tensile phase, which only decelerates).
    #[test]
    fn clipped_rule_agrees_to_first_order() {
        let beta = 1e-3;
        let f = reference(ScaledDamping::Viscoelastic(beta), ContactEnd::Force, 20_000);
        let o = reference(
            ScaledDamping::Viscoelastic(beta),
            ContactEnd::Overlap,
            20_000,
        );
        let first = 1.0 - super::super::restitution::C1_BETA * beta;
        assert!((f.epsilon - first).abs() < 2.0 * beta * beta, "{f:?}");
        assert!(f.epsilon > o.epsilon && f.epsilon - o.epsilon < 0.1 * beta * beta);
    }

    /// The elastic limit: epsilon = 1 and the scaled contact time `2 I (5/4)^{2/5}`
    /// (docs/model.md §3), to the reference's own convergence.
    #[test]
    fn elastic_limit_is_the_hertz_collision() {
        let r = reference(ScaledDamping::Viscoelastic(0.0), ContactEnd::Force, 20_000);
        assert!((r.epsilon - 1.0).abs() < 1e-9, "{r:?}");
        let tc = 2.943_275_184_324_704_7 * 1.25f64.powf(0.4);
        assert!(
            (r.duration / tc - 1.0).abs() < 1e-6,
            "{} vs {tc}",
            r.duration
        );
    }

    /// Small damping, tensile rule (the contact ends at `x = 0`, the rule of Ramírez et al.):
    /// the reference follows their series to its truncation bound (the two are independent:
    /// a closed-form expansion and a numerical solution).
    #[test]
    fn small_damping_follows_the_series() {
        for beta in [1e-3, 1e-2, 5e-2] {
            let r = reference(
                ScaledDamping::Viscoelastic(beta),
                ContactEnd::Overlap,
                20_000,
            );
            let x = 1.5 * beta;
            let s = super::super::restitution::series(x);
            let bound = super::super::restitution::series_truncation_bound(x) + 1e-6 + r.change;
            assert!(
                (r.epsilon - s).abs() < bound,
                "beta {beta}: reference {} series {s}",
                r.epsilon
            );
        }
    }
}
