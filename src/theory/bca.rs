//! The binary-collision approximation (BCA) of Lindenberg and co-workers (docs/model.md).
//!
//! The pulse is treated as a succession of independent two-body collisions: bead k, carrying
//! the pulse with velocity `v_k`, hits bead k+1 at rest and leaves it with
//! `v_{k+1} = 2 v_k / (1 + s_k)`, `s_k = m_{k+1}/m_k` ([`super::two_body::velocity_ratio`]).
//! Sources: A. Rosas and K. Lindenberg, PRE 69, 037601 (2004); U. Harbola, A. Rosas,
//! M. Esposito and K. Lindenberg, PRE 80, 031303 (2009) (tapered chains, where they report
//! quantitative agreement); the paper (Huang et al. 2014) quotes the velocity rule for its
//! alternating chain and finds qualitative agreement at gamma = 0.8, 0.5 and disagreement at
//! gamma = 0.1.

use super::two_body::{time_to_max_compression, velocity_ratio};

/// Peak velocity of every bead predicted by the BCA for masses `m` (bead 1 first), bead 1
/// struck at `v1`: `v_{k+1} = v_k * 2/(1 + m_{k+1}/m_k)` (docs/model.md).
pub fn peak_velocities(m: &[f64], v1: f64) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    if m.is_empty() {
        return v;
    }
    v.push(v1);
    for k in 1..m.len() {
        let prev = v[k - 1];
        v.push(prev * velocity_ratio(m[k] / m[k - 1]));
    }
    v
}

/// Jump factor at the heavy -> light interface of the paper's alternating chain,
/// `2/(1 + gamma)` (docs/model.md, "jump up").
pub fn alternating_up_factor(gamma: f64) -> f64 {
    velocity_ratio(gamma)
}

/// Jump factor at the light -> heavy interface, `2 gamma/(1 + gamma)` (docs/model.md,
/// "jump down"; s = 1/gamma).
pub fn alternating_down_factor(gamma: f64) -> f64 {
    velocity_ratio(1.0 / gamma)
}

/// BCA peak of bead `j` (1-based) of the alternating chain (odd beads heavy, even light,
/// bead 1 struck at `v1`), in closed form (docs/model.md):
/// heavy `v_{2i+1} = v1 [4 gamma/(1+gamma)^2]^i`,
/// light `v_{2i} = v1 [2/(1+gamma)] [4 gamma/(1+gamma)^2]^{i-1}`.
pub fn alternating_peak(gamma: f64, v1: f64, j: usize) -> f64 {
    assert!(j >= 1, "beads are numbered from 1");
    let period = 4.0 * gamma / ((1.0 + gamma) * (1.0 + gamma));
    if j % 2 == 1 {
        v1 * period.powi(((j - 1) / 2) as i32)
    } else {
        v1 * alternating_up_factor(gamma) * period.powi((j / 2 - 1) as i32)
    }
}

/// BCA peaks of beads 1..=n of the alternating chain (odd beads heavy, even light, mass
/// ratio `gamma`), bead 1 at `v1`, by the recursion `v_{k+1} = v_k * 2 / (1 + s_k)` with
/// `s_k = gamma` into a light bead and `1/gamma` into a heavy one.
///
/// The same rule as [`peak_velocities`], evaluated as `(v_k * 2) / (1 + s)` rather than
/// `v_k * (2 / (1 + s))`: the two round differently in the last bit, and the published
/// reproduction data (reports/huang2014, the `bca_velocity` column) were written with this
/// order, so the reproduction keeps it to stay byte-identical.
pub fn alternating_peaks(gamma: f64, n: usize, v1: f64) -> Vec<f64> {
    let mut v = vec![v1; n];
    for k in 1..n {
        let s = if k % 2 == 1 { gamma } else { 1.0 / gamma }; // bead k+1 (1-based) even = light
        v[k] = v[k - 1] * 2.0 / (1.0 + s);
    }
    v
}

/// BCA peaks of a tapered chain of equal-density spheres whose radii shrink by `q` per bead
/// (mass ratio `s = q^3` at every contact): `v_k = v1 (2/(1 + q^3))^{k-1}` (docs/model.md;
/// Harbola et al., PRE 80, 031303 (2009)).
pub fn tapered_peak(q: f64, v1: f64, k: usize) -> f64 {
    assert!(k >= 1, "beads are numbered from 1");
    v1 * velocity_ratio(q * q * q).powi(k as i32 - 1)
}

/// BCA time for the pulse to cross contact k, taken as the two-body time to maximum
/// compression `I delta_max / v_k` with the contact's reduced mass and stiffness.
///
/// Caveat: the timing convention of the BCA papers could not be confirmed;
/// with this convention the monodisperse BCA speed is 641.1 m/s, 2.4 % below the exact
/// 657.1 m/s. The suite therefore makes no timing check on it.
pub fn hop_time(mu: f64, k: f64, v: f64) -> f64 {
    time_to_max_compression(mu, k, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/model.md (the BCA table): factors and the BCA heavy peak at particle 51 (v1 = 1 m/s):
    /// 0.733 (gamma 0.8), 0.0526 (0.5), about 1e-12 (0.1). The table prints 3-4 digits.
    #[test]
    fn alternating_table() {
        let rows = [
            (0.8, 1.1111, 0.8889, 0.98765, 0.733),
            (0.5, 1.3333, 0.6667, 0.88889, 0.0526),
        ];
        for (g, up, down, per, p51) in rows {
            assert!((alternating_up_factor(g) - up).abs() < 1e-4);
            assert!((alternating_down_factor(g) - down).abs() < 1e-4);
            assert!((alternating_up_factor(g) * alternating_down_factor(g) - per).abs() < 1e-5);
            let v51 = alternating_peak(g, 1.0, 51);
            assert!((v51 / p51 - 1.0).abs() < 2e-3, "gamma {g}: {v51}");
        }
        let v51 = alternating_peak(0.1, 1.0, 51);
        assert!(v51 > 0.5e-12 && v51 < 2e-12, "{v51}");
    }

    /// The closed form agrees with the general recursion on the alternating masses.
    #[test]
    fn closed_form_matches_recursion() {
        for g in [0.1, 0.5, 0.8, 1.0] {
            let m: Vec<f64> = (0..60).map(|i| if i % 2 == 0 { 1.0 } else { g }).collect();
            let v = peak_velocities(&m, 0.7);
            for (i, vi) in v.iter().enumerate() {
                let c = alternating_peak(g, 0.7, i + 1);
                assert!((vi / c - 1.0).abs() < 1e-12, "gamma {g} bead {}", i + 1);
            }
        }
        let q: f64 = 0.9;
        let m: Vec<f64> = (0..20).map(|i| q.powi(3 * i)).collect();
        let v = peak_velocities(&m, 1.0);
        for (i, vi) in v.iter().enumerate() {
            assert!((vi / tapered_peak(q, 1.0, i + 1) - 1.0).abs() < 1e-12);
        }
    }

    /// The alternating recursion agrees with the closed form to rounding.
    #[test]
    fn alternating_peaks_match_closed_form() {
        for g in [0.1, 0.5, 0.8, 1.0] {
            let v = alternating_peaks(g, 60, 0.9);
            for (i, vi) in v.iter().enumerate() {
                let c = alternating_peak(g, 0.9, i + 1);
                assert!((vi / c - 1.0).abs() < 1e-12, "gamma {g} bead {}", i + 1);
            }
        }
        assert!(alternating_peaks(0.5, 0, 1.0).is_empty());
    }

    /// docs/model.md: tau = I delta_max / v1 = 1.2194 T0 = 77.99 us, 2R/tau = 641.1 m/s
    /// for the monodisperse paper chain.
    #[test]
    fn monodisperse_hop_time() {
        let (m, k) = (0.5170538, 1.580810e10);
        let tau = hop_time(m / 2.0, k, 1.0);
        assert!((tau / 77.99e-6 - 1.0).abs() < 1e-3, "tau = {tau}");
        assert!((0.05 / tau / 641.1 - 1.0).abs() < 1e-3);
    }
}
