//! The exact two-body Hertz collision (docs/model.md).
//!
//! Sphere 1 (mass `m1`, velocity `v`) hits sphere 2 (mass `m2`, at rest); contact force
//! `k delta^{3/2}`. The relative coordinate obeys `mu delta'' = -k delta^{3/2}` with
//! `mu = m1 m2 / (m1 + m2)`; the energy integral gives the maximum overlap and the contact
//! time in closed form. Sources: H. Hertz, J. reine angew. Math. 92, 156 (1882);
//! L. D. Landau and E. M. Lifshitz, *Theory of Elasticity*, §9; K. L. Johnson, *Contact
//! Mechanics* (CUP 1985), ch. 11.

/// `I = integral_0^1 dx / sqrt(1 - x^{5/2}) = sqrt(pi) Gamma(7/5) / Gamma(9/10)`
/// (docs/model.md; the Gamma form evaluated to 18 digits, and checked by quadrature below).
/// The digits are written as the source prints them; f64 keeps the first 17.
#[allow(clippy::excessive_precision)]
pub const HERTZ_I: f64 = 1.471_637_592_162_352_328_7;

/// `2 I = 2.9432751843247046574` (docs/model.md): `t_c = 2 I delta_max / v`.
#[allow(clippy::excessive_precision)]
pub const TWO_I: f64 = 2.943_275_184_324_704_657_4;

/// Reduced mass `mu = m1 m2 / (m1 + m2)`, kg (docs/model.md).
pub fn reduced_mass(m1: f64, m2: f64) -> f64 {
    m1 * m2 / (m1 + m2)
}

/// Final velocities `(v1', v2')` of the elastic collision (docs/model.md):
/// `v1' = (m1 - m2)/(m1 + m2) v`, `v2' = 2 m1/(m1 + m2) v`. The Hertz collision is exactly
/// elastic, so these follow from momentum and energy alone, for any force law.
pub fn final_velocities(m1: f64, m2: f64, v: f64) -> (f64, f64) {
    ((m1 - m2) / (m1 + m2) * v, 2.0 * m1 / (m1 + m2) * v)
}

/// Velocity ratio of the struck to the striking sphere, `v2'/v = 2/(1 + s)`, `s = m2/m1`
/// (docs/model.md; the formula the paper quotes for the BCA).
pub fn velocity_ratio(s: f64) -> f64 {
    2.0 / (1.0 + s)
}

/// Rebound ratio of the striker, `v1'/v = (1 - s)/(1 + s)`, `s = m2/m1` (docs/model.md).
pub fn rebound_ratio(s: f64) -> f64 {
    (1.0 - s) / (1.0 + s)
}

/// Maximum overlap `delta_max = (5 mu v^2 / (4 k))^{2/5}`, m (docs/model.md: the energy
/// integral `(1/2) mu v^2 = (2/5) k delta_max^{5/2}`).
pub fn max_overlap(mu: f64, k: f64, v: f64) -> f64 {
    (5.0 * mu * v * v / (4.0 * k)).powf(0.4)
}

/// Peak contact force `k delta_max^{3/2}`, N (docs/model.md).
pub fn peak_force(mu: f64, k: f64, v: f64) -> f64 {
    let d = max_overlap(mu, k, v);
    k * d * d.sqrt()
}

/// Contact duration `t_c = 2 I delta_max / v`, s (docs/model.md: compression and symmetric
/// restitution, each `I delta_max / v`).
pub fn contact_duration(mu: f64, k: f64, v: f64) -> f64 {
    TWO_I * max_overlap(mu, k, v) / v.abs()
}

/// Time from first contact to maximum compression, `t_c / 2 = I delta_max / v`, s
/// (docs/model.md).
pub fn time_to_max_compression(mu: f64, k: f64, v: f64) -> f64 {
    HERTZ_I * max_overlap(mu, k, v) / v.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: f64 = 0.5170538; // the paper's heavy bead (docs/model.md), kg
    const K: f64 = 1.580810e10; // its contact stiffness (docs/model.md), N m^-3/2

    /// I by quadrature, independent of the stored digits. With x = 1 - u^2 the integrand
    /// 2u / sqrt(1 - (1 - u^2)^{5/2}) is smooth on [0, 1] (limit 2/sqrt(5/2) at u = 0), so
    /// composite Simpson with 2000 panels is accurate to ~1e-13 (error ~ h^4 f''''/180).
    #[test]
    fn hertz_integral_by_quadrature() {
        let f = |u: f64| {
            if u == 0.0 {
                2.0 / 2.5f64.sqrt()
            } else {
                2.0 * u / (1.0 - (1.0 - u * u).powf(2.5)).sqrt()
            }
        };
        let n = 2000;
        let h = 1.0 / n as f64;
        let mut s = f(0.0) + f(1.0);
        for i in 1..n {
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
        }
        let i = s * h / 3.0;
        assert!((i - HERTZ_I).abs() < 1e-11, "I = {i}");
        assert_eq!(2.0 * HERTZ_I, TWO_I);
    }

    /// docs/model.md: two heavy spheres at 1 m/s: delta_max = 52.99 um (5.29925e-5 m),
    /// peak force 6098.2 N, t_c = 155.97 us (1.559715e-4 s). The inputs carry 7 digits, so
    /// the derived numbers agree to the 5-6 digits docs/model.md prints (tolerance 1e-5).
    #[test]
    fn paper_two_body_numbers() {
        let mu = reduced_mass(M, M);
        assert!((mu - 0.2585269).abs() < 1e-7);
        let d = max_overlap(mu, K, 1.0);
        assert!((d / 5.29925e-5 - 1.0).abs() < 1e-5, "delta_max = {d}");
        assert!((peak_force(mu, K, 1.0) / 6098.2 - 1.0).abs() < 1e-5);
        let tc = contact_duration(mu, K, 1.0);
        assert!((tc / 1.559715e-4 - 1.0).abs() < 1e-5, "t_c = {tc}");
        assert!((time_to_max_compression(mu, K, 1.0) - tc / 2.0).abs() < 1e-18);
        // docs/model.md: delta_max = 0.828614 L0, t_c = 2.438838 T0.
        let t0 = crate::theory::natural_time(M, K, 1.0);
        assert!((tc / t0 / 2.438838 - 1.0).abs() < 1e-6);
        assert!((d / t0 / 0.828614 - 1.0).abs() < 1e-6);
    }

    /// Scalings (docs/model.md): t_c ~ v^{-1/5}, delta_max ~ v^{4/5}.
    #[test]
    fn scalings() {
        let mu = reduced_mass(M, 0.3 * M);
        let r = contact_duration(mu, K, 32.0) / contact_duration(mu, K, 1.0);
        assert!((r - 0.5).abs() < 1e-14);
        let r = max_overlap(mu, K, 32.0) / max_overlap(mu, K, 1.0);
        assert!((r - 16.0).abs() < 1e-12);
    }

    /// Momentum and energy of the final velocities equal the initial ones; equal masses
    /// exchange velocities; the relative velocity after separation is exactly -v.
    #[test]
    fn elastic_final_velocities() {
        for s in [0.1, 0.5, 1.0, 2.0, 7.0] {
            let (m1, m2, v) = (M, s * M, 1.3);
            let (a, b) = final_velocities(m1, m2, v);
            assert!((m1 * a + m2 * b - m1 * v).abs() < 1e-14);
            assert!((m1 * a * a + m2 * b * b - m1 * v * v).abs() < 1e-13);
            assert!((b - a - v).abs() < 1e-14);
            assert!((b / v - velocity_ratio(s)).abs() < 1e-15);
            assert!((a / v - rebound_ratio(s)).abs() < 1e-15);
        }
        assert_eq!(final_velocities(M, M, 1.0), (0.0, 1.0));
    }
}
