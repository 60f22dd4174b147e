//! Closed-form and numerically exact results the validation suite compares runs against.
//!
//! Every function cites its source in the literature; the formulas and derived constants are
//! written out in docs/model.md. Nothing here integrates anything: these are the
//! *references*, independent of the integrators they judge.
//!
//! - [`two_body`]: the exact two-body Hertz collision.
//! - [`bca`]: the binary-collision approximation of Lindenberg and co-workers.
//! - [`nesterenko`]: Nesterenko's long-wave solitary wave and the constants of the exact
//!   discrete wave.
//! - [`restitution`]: the coefficient of restitution of damped collisions (the series of
//!   Ramírez et al. for viscoelastic Hertz, the damped oscillator for a linear dashpot), and
//!   [`restitution_reference`], granchain's own converged solution of the scaled collision
//!   where the series fails (one scalar ODE with its own stepper: the one exception to
//!   "nothing here integrates").

#![warn(missing_docs)]

pub mod bca;
pub mod nesterenko;
pub mod restitution;
pub mod restitution_reference;
pub mod two_body;

/// Natural time of a Hertz chain, `T0 = (m/k)^{2/5} v^{-1/5}` (docs/model.md): every time of
/// the struck chain is a pure number times T0.
pub fn natural_time(m: f64, k: f64, v: f64) -> f64 {
    (m / k).powf(0.4) * v.abs().powf(-0.2)
}

/// Natural length `L0 = v T0 = (m/k)^{2/5} v^{4/5}` (docs/model.md).
pub fn natural_length(m: f64, k: f64, v: f64) -> f64 {
    v.abs() * natural_time(m, k, v)
}

/// A generous time limit for the leading peak to reach bead `k`: ten times the time a
/// monodisperse wave of the chain's heaviest bead and softest contact would take, hopping one
/// bead every 1.19 (m/k)^{2/5} v^{-1/5} (docs/model.md, the Nesterenko wave).
pub fn peak_time_limit(chain: &crate::chain::Chain, k: usize, speed: f64) -> f64 {
    let m = chain.mass.iter().cloned().fold(0.0, f64::max);
    let kn = chain
        .stiffness
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let t0 = (m / kn).powf(0.4) * speed.abs().max(1e-300).powf(-0.2);
    10.0 * 1.19 * t0 * (k as f64 + 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/model.md: T0 = 6.395322e-5 s for the paper's heavy bead at 1 m/s.
    #[test]
    fn paper_natural_scales() {
        let (m, k) = (0.5170538, 1.580810e10);
        let t0 = natural_time(m, k, 1.0);
        // m and k are given to 7 digits; T0 ~ (m/k)^0.4 inherits ~4e-7 relative.
        assert!((t0 / 6.395322e-5 - 1.0).abs() < 1e-6, "T0 = {t0}");
        // Exact powers of two (docs/model.md): v = 32 halves T0 and multiplies L0 by 16.
        assert!((natural_time(m, k, 32.0) / t0 - 0.5).abs() < 1e-15);
        assert!((natural_length(m, k, 32.0) / natural_length(m, k, 1.0) - 16.0).abs() < 1e-13);
    }
}
