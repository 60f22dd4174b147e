//! The solitary wave of the monodisperse Hertz chain without precompression (docs/model.md).
//!
//! Long-wave theory: V. F. Nesterenko, J. Appl. Mech. Tech. Phys. 24, 733 (1983) and
//! *Dynamics of Heterogeneous Materials* (Springer 2001), ch. 1; the force form as printed by
//! C. Daraio, V. F. Nesterenko, E. B. Herbold and S. Jin, PRE 73, 026610 (2006). Spacing
//! `a = 2R`, strain `xi = -du/dx`, material constant `c^2 = k a^{5/2} / m`.
//!
//! The exact discrete wave (module [`discrete`]) is a one-parameter family whose
//! dimensionless ratios are pure numbers (docs/model.md).

use std::f64::consts::PI;

/// `c = sqrt(k a^{5/2} / m)`, m/s (docs/model.md): a material constant, not a sound speed.
pub fn c_from_chain(k: f64, a: f64, m: f64) -> f64 {
    (k * a.powf(2.5) / m).sqrt()
}

/// `c = sqrt(2E / (pi rho (1 - nu^2)))`, m/s (docs/model.md; equal to [`c_from_chain`] for
/// same-material spheres).
pub fn c_from_material(youngs_modulus: f64, poisson_ratio: f64, density: f64) -> f64 {
    (2.0 * youngs_modulus / (PI * density * (1.0 - poisson_ratio * poisson_ratio))).sqrt()
}

/// Speed from the peak strain, `V_s = (2/sqrt 5) c xi_m^{1/4}` (docs/model.md).
pub fn speed_from_peak_strain(c: f64, xi_m: f64) -> f64 {
    2.0 / 5f64.sqrt() * c * xi_m.powf(0.25)
}

/// Peak strain of the wave of speed `v_s`, `xi_m = (5 V_s^2 / (4 c^2))^2` (docs/model.md).
pub fn peak_strain_from_speed(c: f64, v_s: f64) -> f64 {
    let r = 5.0 * v_s * v_s / (4.0 * c * c);
    r * r
}

/// Speed from the peak particle velocity, `V_s = (4/5)^{2/5} c^{4/5} v_m^{1/5}`
/// (docs/model.md, using `v_m = V_s xi_m`).
pub fn speed_from_peak_velocity(c: f64, v_m: f64) -> f64 {
    0.8f64.powf(0.4) * c.powf(0.8) * v_m.powf(0.2)
}

/// Speed from the peak contact force, `V_s = (2/sqrt 5) k^{1/3} a m^{-1/2} F_m^{1/6}`
/// (docs/model.md; Daraio et al. 2006 print it as `0.6802 (2E/(a rho^{3/2}(1-nu^2)))^{1/3}
/// F_m^{1/6}`).
pub fn speed_from_peak_force(k: f64, a: f64, m: f64, f_m: f64) -> f64 {
    2.0 / 5f64.sqrt() * k.powf(1.0 / 3.0) * a / m.sqrt() * f_m.powf(1.0 / 6.0)
}

/// Exponent of `V_s ~ v_m^{1/5}` (docs/model.md; exact for the discrete chain too, by the
/// chain's scale invariance).
pub const VELOCITY_EXPONENT: f64 = 0.2;

/// Exponent of `V_s ~ F_m^{1/6}` (docs/model.md).
pub const FORCE_EXPONENT: f64 = 1.0 / 6.0;

/// Strain profile `xi(s) = xi_m cos^4(sqrt(10) s / (5a))` for `|s| <= 5 pi a/(2 sqrt 10)`,
/// zero outside (docs/model.md); `s = x - V_s t`.
pub fn strain_profile(s: f64, a: f64, xi_m: f64) -> f64 {
    let half = 0.5 * support_width() * a;
    if s.abs() > half {
        return 0.0;
    }
    let c = (10f64.sqrt() * s / (5.0 * a)).cos();
    xi_m * c * c * c * c
}

/// Width of the compact support in units of a: `5 pi / sqrt 10 = 4.967` (docs/model.md,
/// the "about five particle diameters" of the paper).
pub fn support_width() -> f64 {
    5.0 * PI / 10f64.sqrt()
}

/// Full width at half maximum of the cos^4 profile in units of a:
/// `sqrt(10) acos(2^{-1/4}) = 1.808` (docs/model.md). The velocity and strain profiles are
/// the same cos^4 (`v = V_s xi`).
pub fn fwhm() -> f64 {
    10f64.sqrt() * 2f64.powf(-0.25).acos()
}

/// `v_m / (nu_s delta_m) = 1` in the long-wave theory (the continuum relation `v = V xi`),
/// against 1.09250 for the exact wave (docs/model.md).
pub const VELOCITY_OVERLAP_RATIO: f64 = 1.0;

/// Constants of the exact discrete solitary wave (docs/model.md; computed with
/// velocity Verlet on a chain of N = 700, dt = 1e-3 and 5e-4 T0 agreeing to 8
/// digits; see also Chatterjee PRE 59, 5912 (1999), Ahnert and Pikovsky PRE 79, 026209
/// (2009), English and Pego Proc. AMS 133, 1763 (2005)). `nu_s` is the speed in particles
/// per unit time.
pub mod discrete {
    /// `nu_s / ((k/m)^{2/5} v_m^{1/5}) = 0.907470` (Nesterenko: 0.914610).
    pub const SPEED_PER_VELOCITY: f64 = 0.907470;
    /// `nu_s / ((k/m)^{1/2} delta_m^{1/4}) = 0.905516` (Nesterenko: 0.894427).
    pub const SPEED_PER_OVERLAP: f64 = 0.905516;
    /// `v_m / (nu_s delta_m) = 1.09250` (Nesterenko: 1).
    pub const VELOCITY_OVERLAP_RATIO: f64 = 1.09250;
    /// Velocity FWHM, particles (Nesterenko: 1.81). Three digits.
    pub const VELOCITY_FWHM: f64 = 1.58;
    /// Overlap FWHM, particles (Nesterenko: 1.81). Three digits.
    pub const OVERLAP_FWHM: f64 = 1.73;
    /// Extent at 1 % of the peak, velocity profile, particles.
    pub const VELOCITY_EXTENT_1PCT: f64 = 3.95;
    /// Extent at 1 % of the peak, overlap profile, particles.
    pub const OVERLAP_EXTENT_1PCT: f64 = 4.30;
    /// Wave energy `E_sw / (m v_m^2)`.
    pub const ENERGY: f64 = 1.0693;
    /// Wave momentum `P_sw / (m v_m)`.
    pub const MOMENTUM: f64 = 1.6700;
    /// Peak velocity of the wave a striker of equal mass launches, `v_m / v1` (docs/model.md;
    /// 4.3), independent of v1, E, R and rho by scaling.
    pub const STRIKER_AMPLITUDE: f64 = 0.6816315;
    /// Time between neighbouring peaks of that wave, in T0 (docs/model.md).
    pub const PEAK_SPACING_T0: f64 = 1.189756;
    /// Its peak overlap in L0 (docs/model.md).
    pub const PEAK_OVERLAP_L0: f64 = 0.742309;
    /// Its peak force in F0 (docs/model.md).
    pub const PEAK_FORCE_F0: f64 = 0.639554;

    /// Exact-wave speed in m/s for peak velocity `v_m`: `a * 0.907470 (k/m)^{2/5} v_m^{1/5}`.
    pub fn speed_from_peak_velocity(k: f64, a: f64, m: f64, v_m: f64) -> f64 {
        a * SPEED_PER_VELOCITY * (k / m).powf(0.4) * v_m.powf(0.2)
    }

    /// Exact-wave speed in m/s for peak overlap `delta_m`:
    /// `a * 0.905516 (k/m)^{1/2} delta_m^{1/4}`.
    pub fn speed_from_peak_overlap(k: f64, a: f64, m: f64, delta_m: f64) -> f64 {
        a * SPEED_PER_OVERLAP * (k / m).sqrt() * delta_m.powf(0.25)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: f64 = 193e9;
    const NU: f64 = 0.3;
    const RHO: f64 = 7.9e3;
    const M: f64 = 0.5170538;
    const K: f64 = 1.580810e10;
    const A: f64 = 0.05;

    /// docs/model.md: c = 4134.13 m/s, both forms (inputs to 7 digits: tolerance 2e-6).
    #[test]
    fn material_constant() {
        let c1 = c_from_material(E, NU, RHO);
        let c2 = c_from_chain(K, A, M);
        assert!((c1 / 4134.13 - 1.0).abs() < 2e-6, "c = {c1}");
        assert!((c2 / c1 - 1.0).abs() < 2e-6, "{c2} vs {c1}");
    }

    /// docs/model.md: the printed coefficients and speeds. 662.30 m/s at
    /// v_m = 0.6816 m/s, 715.06 m/s at 1 m/s, 649.08 m/s at F_m = 5170.7 N. Numbers print
    /// 5 digits: tolerance 2e-5 relative.
    #[test]
    fn printed_speeds() {
        let c = c_from_chain(K, A, M);
        assert!((0.8f64.powf(0.4) - 0.914610).abs() < 1e-6);
        assert!((speed_from_peak_velocity(c, 0.6816) / 662.30 - 1.0).abs() < 2e-5);
        assert!((speed_from_peak_velocity(c, 1.0) / 715.06 - 1.0).abs() < 2e-5);
        assert!((speed_from_peak_force(K, A, M, 5170.7) / 649.08 - 1.0).abs() < 2e-5);
        // Daraio's printed form, 0.6802 (2E/(a rho^{3/2} (1-nu^2)))^{1/3} F^{1/6}, agrees to
        // the rounding of 0.6802 (5e-5/0.68 = 7e-5).
        let daraio = 0.6802
            * (2.0 * E / (A * RHO.powf(1.5) * (1.0 - NU * NU))).powf(1.0 / 3.0)
            * 5170.7f64.powf(1.0 / 6.0);
        assert!((daraio / speed_from_peak_force(K, A, M, 5170.7) - 1.0).abs() < 1e-4);
    }

    /// Consistency of the long-wave relations: xi_m from V_s and back, and v_m = V_s xi_m
    /// gives back the velocity form.
    #[test]
    fn long_wave_relations() {
        let c = c_from_chain(K, A, M);
        let vs = 650.0;
        let xi = peak_strain_from_speed(c, vs);
        assert!((speed_from_peak_strain(c, xi) / vs - 1.0).abs() < 1e-14);
        assert!((speed_from_peak_velocity(c, vs * xi) / vs - 1.0).abs() < 1e-14);
        // Force form from the same strain: F_m = k (a xi)^{3/2}.
        let f = K * (A * xi).powf(1.5);
        assert!((speed_from_peak_force(K, A, M, f) / vs - 1.0).abs() < 1e-13);
    }

    /// docs/model.md: support 4.967 a, FWHM 1.808 a; the profile is cos^4 with its peak at
    /// s = 0, half maximum at s = FWHM/2, zero at the support edge.
    #[test]
    fn profile_and_width() {
        assert!((support_width() - 4.967).abs() < 5e-4);
        assert!((fwhm() - 1.808).abs() < 5e-4);
        assert_eq!(strain_profile(0.0, A, 2e-3), 2e-3);
        assert!((strain_profile(0.5 * fwhm() * A, A, 1.0) - 0.5).abs() < 1e-14);
        assert!(strain_profile(0.5 * support_width() * A * (1.0 - 1e-9), A, 1.0) < 1e-30);
        assert_eq!(strain_profile(2.6 * A, A, 1.0), 0.0);
    }

    /// docs/model.md: the exact wave at v_m = 0.68163 m/s runs at
    /// 657.13 m/s; exact/long-wave = 0.99219 (same v_m) and 1.01240 (same delta_m).
    #[test]
    fn discrete_constants() {
        assert!((discrete::SPEED_PER_VELOCITY / 0.914610 - 0.99219).abs() < 1e-5);
        assert!((discrete::SPEED_PER_OVERLAP / 0.894427 - 1.01240).abs() < 1e-5);
        let v = discrete::speed_from_peak_velocity(K, A, M, 0.68163);
        assert!((v / 657.13 - 1.0).abs() < 2e-5, "{v}");
        // Peak overlap 47.473 um gives the same speed through the overlap form.
        let v2 = discrete::speed_from_peak_overlap(K, A, M, 47.473e-6);
        assert!((v2 / 657.13 - 1.0).abs() < 3e-5, "{v2}");
        // And the three constants are consistent: v_m = 1.09250 nu delta_m.
        let nu = v / A;
        assert!((0.68163 / (nu * 47.473e-6) / discrete::VELOCITY_OVERLAP_RATIO - 1.0).abs() < 3e-5);
    }
}
