//! Viscoelastic Hertz contact: `F = k (d^{3/2} + (3/2) A d^{1/2} d')`, the dissipative force
//! of two viscoelastic spheres in the quasi-static limit (Kuwabara & Kono, Jpn. J. Appl. Phys.
//! 26, 1230 (1987); Brilliantov, Spahn, Hertzsch & Pöschel, Phys. Rev. E 53, 5382 (1996)).
//!
//! The damping term is `A dF_el/dt = A (dF_el/dd) d'`: the elastic force with the strain rate
//! of the material's viscosity. `A` (s) is a material constant; from the two viscous constants
//! `eta_1`, `eta_2` of the dissipative stress (Brilliantov et al. 1996, eq. (19)):
//! `A = (1/3) (3 eta_2 - eta_1)^2 / (3 eta_2 + 2 eta_1) (1 - nu^2)(1 - 2 nu) / (E nu^2)`
//! ([`dissipative_constant`]).

use super::{Hertz, Law};

/// The viscoelastic damping of the Hertz law: damping coefficient `eta(d) = A (3/2) k d^{1/2}`
/// (N s/m), so that the damping force is `eta(d) d'`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viscoelastic;

impl Viscoelastic {
    /// `eta(d) = dF/dd' = A dF_el/dd` at overlap `d >= 0` for the dissipative constant `a`
    /// (s) and the stiffness `k`.
    #[inline(always)]
    pub fn viscosity(self, k: f64, a: f64, d: f64) -> f64 {
        a * Hertz.tangent(k, d)
    }

    /// `d eta / dd` at `d > 0` (unbounded as `d -> 0`): the overlap derivative of the damping
    /// force per unit overlap rate.
    #[inline(always)]
    pub fn viscosity_slope(self, k: f64, a: f64, d: f64) -> f64 {
        a * 0.75 * k / d.sqrt()
    }
}

/// The dissipative constant `A` (s) of Brilliantov et al. (1996), eq. (19), from the viscous
/// constants `eta1`, `eta2` (Pa s), Young's modulus `e` (Pa) and Poisson's ratio `nu`.
pub fn dissipative_constant(eta1: f64, eta2: f64, e: f64, nu: f64) -> f64 {
    let t = 3.0 * eta2 - eta1;
    (1.0 / 3.0) * t * t / (3.0 * eta2 + 2.0 * eta1) * (1.0 - nu * nu) * (1.0 - 2.0 * nu)
        / (e * nu * nu)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `eta = (3/2) A k sqrt(d)`, and its slope is its derivative (central differences).
    #[test]
    fn viscosity_is_a_times_the_hertz_tangent() {
        let (k, a, d) = (1.6e10, 2e-6, 3e-5);
        let eta = Viscoelastic.viscosity(k, a, d);
        assert!((eta / (1.5 * a * k * d.sqrt()) - 1.0).abs() < 1e-15);
        let h = 1e-4 * d;
        let slope =
            (Viscoelastic.viscosity(k, a, d + h) - Viscoelastic.viscosity(k, a, d - h)) / (2.0 * h);
        assert!((slope / Viscoelastic.viscosity_slope(k, a, d) - 1.0).abs() < 1e-7);
    }

    /// Equal viscosities `3 eta2 = eta1` give no dissipation; the constant scales linearly
    /// with the viscosities and inversely with the modulus.
    #[test]
    fn dissipative_constant_from_viscosities() {
        assert_eq!(dissipative_constant(3.0, 1.0, 1e9, 0.3), 0.0);
        let a1 = dissipative_constant(1.0, 2.0, 1e9, 0.3);
        let a2 = dissipative_constant(2.0, 4.0, 1e9, 0.3);
        assert!(a1 > 0.0 && (a2 / a1 - 2.0).abs() < 1e-14);
        let a3 = dissipative_constant(1.0, 2.0, 2e9, 0.3);
        assert!((a1 / a3 - 2.0).abs() < 1e-14);
    }
}
