//! The coefficient of restitution of damped two-body collisions (docs/dissipation.md §2).
//!
//! Two spheres of reduced mass `m_eff` collide at relative speed `v`; the overlap obeys
//! `m_eff xi'' + F(xi, xi') = 0` while they touch, and the coefficient of restitution is
//! `epsilon = -xi'(end) / v`.
//!
//! **Viscoelastic Hertz**, `F = k (xi^{3/2} + (3/2) A xi^{1/2} xi')`. With
//! `T = (m_eff/k)^{2/5} v^{-1/5}` and `xi = v T x`, `t = T tau`, the equation becomes
//! `x'' + x^{3/2} + (3/2) beta x^{1/2} x' = 0`, `x(0) = 0`, `x'(0) = 1`, with the one
//! dimensionless number `beta = A / T = A (k/m_eff)^{2/5} v^{1/5}`: epsilon is a function of
//! beta alone. Ramírez, Pöschel, Brilliantov & Schwager, Phys. Rev. E 60, 4465 (1999) expand
//! it as `epsilon = 1 - C1 (A alpha^{2/5}) v^{1/5} + C2 (A alpha^{2/5})^2 v^{2/5} - ...`
//! with `C1 = 1.15345`, `C2 = 0.79827`. The first-order energy loss along the elastic
//! trajectory gives the beta coefficient in closed form,
//! `c1 = (3/5) (5/4)^{3/5} sqrt(pi) Gamma(3/5) / Gamma(21/10) = (3/2) C1` exactly, so
//! `A alpha^{2/5} v^{1/5} = (3/2) beta`, i.e. **`alpha = (3/2)^{5/2} k / m_eff`**
//! ([`alpha`]; the derivation is in docs/dissipation.md §2.1). The series integrates the
//! contact until `xi = 0` (the tensile rule, [`ContactEnd::Overlap`]); with the force clipped
//! at zero ([`ContactEnd::Force`]) the contact ends earlier and epsilon departs from the
//! series beyond its first-order term (granchain's reference finds the difference growing as
//! about `beta^{2.4}`: 2e-8 at beta = 1e-3, 5e-6 at 1e-2; Schwager & Pöschel, Phys. Rev. E
//! 78, 051304 (2008), treat this rule), so that rule is checked against the reference
//! ([`super::restitution_reference`]).
//!
//! **Linear dashpot on a linear spring** (`n = 1`), `F = k xi + c xi'`: a damped harmonic
//! oscillator with `omega0 = sqrt(k/m_eff)`, `zeta = c / (2 sqrt(k m_eff))`,
//! `omega = omega0 sqrt(1 - zeta^2)`, `xi = (v/omega) e^{-zeta omega0 t} sin(omega t)`. Its
//! restitution is closed form under both end-of-contact rules ([`dashpot_linear`]): until
//! `xi = 0`, `epsilon = exp(-zeta pi / sqrt(1 - zeta^2))`; until `F = 0` (force clipped), the
//! contact ends at `omega t_e = pi/2 - atan((2 zeta^2 - 1) / (2 zeta sqrt(1 - zeta^2)))`
//! (Schwager & Pöschel, Granular Matter 9, 465 (2007), derive the same), where
//! `epsilon = -xi'(t_e)/v`.

use crate::chain::law::ContactEnd;

/// `C1` of Ramírez et al. (1999).
pub const C1: f64 = 1.15345;
/// `C2` of Ramírez et al. (1999).
pub const C2: f64 = 0.79827;

/// The first-order coefficient in `beta`, `c1 = (3/2) C1`, from its closed form
/// `(3/5) (5/4)^{3/5} sqrt(pi) Gamma(3/5) / Gamma(21/10)` (docs/dissipation.md §2.1):
/// 1.7301733...
pub const C1_BETA: f64 = 1.730_173_287_142_932;

/// `alpha = (3/2)^{5/2} k / m_eff`, s^-2 m^{-1/2}: the constant of the Ramírez et al. series
/// for contact stiffness `k` (N m^{-3/2}) and reduced mass `m_eff` (kg).
pub fn alpha(k: f64, m_eff: f64) -> f64 {
    1.5f64.powf(2.5) * k / m_eff
}

/// The dimensionless damping `beta = A (k/m_eff)^{2/5} v^{1/5}` of a viscoelastic collision
/// at relative speed `v`.
pub fn beta(a: f64, k: f64, m_eff: f64, v: f64) -> f64 {
    a * (k / m_eff).powf(0.4) * v.abs().powf(0.2)
}

/// The expansion variable of Ramírez et al., `A alpha^{2/5} v^{1/5} = (3/2) beta`.
pub fn series_variable(a: f64, k: f64, m_eff: f64, v: f64) -> f64 {
    a * alpha(k, m_eff).powf(0.4) * v.abs().powf(0.2)
}

/// The series of Ramírez et al. to second order, `1 - C1 x + C2 x^2`, in
/// `x = A alpha^{2/5} v^{1/5}` ([`series_variable`]).
pub fn series(x: f64) -> f64 {
    1.0 - C1 * x + C2 * x * x
}

/// A bound on the truncation error of [`series`] (tensile rule) for `x <= 0.3`:
/// `|C3| x^3` with `|C3| <= C3_BOUND`. The bound is measured, not derived from the series:
/// granchain's converged reference ([`super::restitution_reference`], converged to 1e-10)
/// gives the third coefficient `(epsilon - series(x)) / x^3` between -0.524 (x -> 0) and
/// -0.436 (x = 0.3), monotone in x (docs/dissipation.md §2.2); 0.6 covers it with margin.
pub const C3_BOUND: f64 = 0.6;

/// [`C3_BOUND`] `x^3`: the truncation error of [`series`] at `x`.
pub fn series_truncation_bound(x: f64) -> f64 {
    C3_BOUND * x.powi(3)
}

/// The exact restitution of a linear spring (`k`, N/m) with a linear dashpot (`c`, N s/m)
/// between reduced mass `m_eff`, under the end-of-contact rule `end` (independent of the
/// impact speed). `None` for an overdamped contact (`zeta >= 1`), which never rebounds under
/// the overlap rule.
pub fn dashpot_linear(k: f64, c: f64, m_eff: f64, end: ContactEnd) -> Option<f64> {
    let w0 = (k / m_eff).sqrt();
    let zeta = c / (2.0 * (k * m_eff).sqrt());
    if zeta >= 1.0 {
        return None;
    }
    let s = (1.0 - zeta * zeta).sqrt();
    let w = w0 * s;
    let theta = match end {
        ContactEnd::Overlap => std::f64::consts::PI,
        ContactEnd::Force => {
            std::f64::consts::FRAC_PI_2 - ((2.0 * zeta * zeta - 1.0) / (2.0 * zeta * s)).atan()
        }
    };
    let t = theta / w;
    // xi'(t) / v = e^{-zeta w0 t} (cos(w t) - (zeta w0 / w) sin(w t)).
    let rate = (-zeta * w0 * t).exp() * (theta.cos() - zeta / s * theta.sin());
    Some(-rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `c1 = (3/2) C1`: the closed form of docs/dissipation.md §2.1 against the printed C1, and
    /// the Gamma-function value against a direct quadrature of `3 x_m^{3/2} int_0^1 sqrt(u)
    /// sqrt(1 - u^{5/2}) du`.
    #[test]
    fn first_coefficient_is_three_halves_c1() {
        assert!(
            (C1_BETA / (1.5 * C1) - 1.0).abs() < 5e-6,
            "{}",
            C1_BETA / C1
        );
        // Midpoint rule in w = u^{5/2}-free form: integrate in u with the substitution
        // u = 1 - s^2 near the end (sqrt singularity) by brute force on a fine grid.
        let n = 2_000_000;
        let mut sum = 0.0;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            sum += u.sqrt() * (1.0 - u.powf(2.5)).max(0.0).sqrt();
        }
        let integral = sum / n as f64;
        let xm = 1.25f64.powf(0.4);
        let c1 = 3.0 * xm.powf(1.5) * integral;
        assert!((c1 / C1_BETA - 1.0).abs() < 1e-6, "{c1}");
    }

    /// The damped oscillator: no damping gives 1 under both rules; the force rule ends the
    /// contact earlier, with a larger rebound velocity than the overlap rule at the same
    /// damping (the tensile phase it skips only decelerates).
    #[test]
    fn linear_dashpot_limits() {
        let (k, m) = (1e6, 0.5);
        for end in [ContactEnd::Force, ContactEnd::Overlap] {
            let e = dashpot_linear(k, 1e-9, m, end).unwrap();
            assert!((e - 1.0).abs() < 1e-9, "{end:?}: {e}");
        }
        let c = 0.2 * 2.0 * (k * m).sqrt();
        let ef = dashpot_linear(k, c, m, ContactEnd::Force).unwrap();
        let eo = dashpot_linear(k, c, m, ContactEnd::Overlap).unwrap();
        assert!(ef > eo && eo > 0.0, "{ef} {eo}");
        let exact = (-0.2 * std::f64::consts::PI / (1.0f64 - 0.04).sqrt()).exp();
        assert!((eo - exact).abs() < 1e-15);
    }
}
