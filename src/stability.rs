//! A-priori estimate of the largest stable fixed time step.
//!
//! Linearised about the largest overlap the run can reach, the chain is a set of springs of
//! tangent stiffness `K = n k d^{n-1}`; by Gershgorin its highest angular frequency is at most
//! `omega = sqrt(4 K_max / m_min)`. Velocity Verlet is stable for `h omega < 2`; the other
//! explicit methods of granchain have stability intervals between about 1.6 and 2.8 in the
//! same units. The largest overlap is estimated from the striker: the two-body collision of
//! the fastest bead with its neighbour, `d_max = ((n+1) mu v^2 / (2k))^{1/(n+1)}`, plus the
//! static overlap of the precompression.

use crate::chain::Chain;
use crate::integrators::{MethodEntry, Scheme};

/// The estimated highest angular frequency of the chain during the run, rad/s.
pub fn omega_max(chain: &Chain, velocities: &[f64]) -> f64 {
    let n_exp = chain.law.exponent();
    let v = velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let m_min = chain.mass.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut k_max: f64 = 0.0;
    let contacts = chain.stiffness.iter().zip(&chain.rest_overlap).enumerate();
    for (i, (&k, &d0)) in contacts {
        let (m1, m2) = (chain.mass[i], chain.mass[i + 1]);
        let mu = m1 * m2 / (m1 + m2);
        let d = ((n_exp + 1.0) * mu * v * v / (2.0 * k)).powf(1.0 / (n_exp + 1.0)) + d0;
        k_max = k_max.max(n_exp * k * d.powf(n_exp - 1.0));
    }
    for w in chain.left_wall.iter().chain(chain.right_wall.iter()) {
        let d = ((n_exp + 1.0) * m_min * v * v / (2.0 * w.stiffness)).powf(1.0 / (n_exp + 1.0))
            + w.rest_overlap;
        k_max = k_max.max(n_exp * w.stiffness * d.powf(n_exp - 1.0));
    }
    (4.0 * k_max / m_min).sqrt()
}

/// The largest fixed step granchain runs without `--force`: twice velocity Verlet's limit
/// `2 / omega`.
pub fn dt_refusal_limit(chain: &Chain, velocities: &[f64]) -> f64 {
    4.0 / omega_max(chain, velocities)
}

/// The largest fixed step `method` runs without `--force`: twice its own stability interval,
/// `2 z / omega` with `z` from [`stability_interval`] (`4 / omega` for velocity Verlet, as
/// [`dt_refusal_limit`]); `4 / omega` for a method without a readable table.
pub fn dt_refusal_limit_for(method: &MethodEntry, chain: &Chain, velocities: &[f64]) -> f64 {
    let z = stability_interval(&method.scheme).unwrap_or(2.0);
    2.0 * z / omega_max(chain, velocities)
}

/// The one-step map of `scheme` with step `h = z` on the harmonic oscillator `x'' = -x`, as
/// the 2x2 matrix taking `(x, v)` to `(x', v')`, from the coefficient table (the methods'
/// engines apply the same formulas to the chain); `None` for a table-less or adaptive scheme.
pub fn oscillator_map(scheme: &Scheme, z: f64) -> Option<[[f64; 2]; 2]> {
    // The map of one basis vector: (x, v) -> (x', v').
    let step: Box<dyn Fn(f64, f64) -> (f64, f64)> = match scheme {
        Scheme::Splitting(t) => {
            let t = t();
            Box::new(move |mut x: f64, mut v: f64| {
                for (i, &a) in t.drifts.iter().enumerate() {
                    v -= t.kicks[i] * z * x;
                    x += a * z * v;
                }
                v -= t.kicks[t.drifts.len()] * z * x;
                (x, v)
            })
        }
        Scheme::RungeKutta(t) => {
            let t = t();
            Box::new(move |x: f64, v: f64| {
                // Stage i: X_i = x + z sum a_ij V_j, V_i = v + z sum a_ij A_j, A_i = -X_i.
                let s = t.stages();
                let (mut xs, mut vs) = (vec![0.0; s], vec![0.0; s]);
                for i in 0..s {
                    let (mut xi, mut vi) = (x, v);
                    for (j, &a) in t.a[i].iter().enumerate() {
                        xi += z * a * vs[j];
                        vi -= z * a * xs[j];
                    }
                    xs[i] = xi;
                    vs[i] = vi;
                }
                let (mut x1, mut v1) = (x, v);
                for i in 0..s {
                    x1 += z * t.b[i] * vs[i];
                    v1 -= z * t.b[i] * xs[i];
                }
                (x1, v1)
            })
        }
        Scheme::Nystrom(t) => {
            let t = t();
            Box::new(move |x: f64, v: f64| {
                // X_i = x + c_i z v + z^2 sum abar_ij F_j, F_i = -X_i.
                let s = t.stages();
                let mut fs = vec![0.0; s];
                for i in 0..s {
                    let mut xi = x + t.c[i] * z * v;
                    for (j, &a) in t.abar[i].iter().enumerate() {
                        xi += z * z * a * fs[j];
                    }
                    fs[i] = -xi;
                }
                let (mut x1, mut v1) = (x + z * v, v);
                for ((&bb, &b), &f) in t.bbar.iter().zip(&t.b).zip(&fs) {
                    x1 += z * z * bb * f;
                    v1 += z * b * f;
                }
                (x1, v1)
            })
        }
        Scheme::EmbeddedPair(_) | Scheme::Opaque => return None,
    };
    let (a, c) = step(1.0, 0.0);
    let (b, d) = step(0.0, 1.0);
    Some([[a, b], [c, d]])
}

/// Spectral radius of a real 2x2 matrix (of [`oscillator_map`]: above 1, the step grows).
pub fn spectral_radius(m: [[f64; 2]; 2]) -> f64 {
    let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        (tr / 2.0 + r).abs().max((tr / 2.0 - r).abs())
    } else {
        // Complex pair: |lambda|^2 = det.
        det.sqrt()
    }
}

/// The linear stability interval of a fixed-step method: the largest `z = h omega` such that
/// its step on the harmonic oscillator has spectral radius at most 1 for every step in
/// `(0, z]` (a symplectic map has determinant 1 and is stable while `|trace| < 2`; RK4's
/// map shrinks below `2 sqrt 2`). 2 for velocity Verlet, `2 sqrt 2` for classical RK4, about
/// 1.57 for Forest-Ruth and 0.8 for Yoshida's eighth-order composition, whose inner substeps
/// reach 2.45 h. A composition may be stable again beyond a band of instability (yoshida6
/// at 1.1 z); `z` is where the first band begins. `None` for adaptive and table-less methods.
pub fn stability_interval(scheme: &Scheme) -> Option<f64> {
    let unstable = |z: f64| spectral_radius(oscillator_map(scheme, z).unwrap()) > 1.0 + 1e-9;
    oscillator_map(scheme, 0.0)?;
    // Scan for the first instability, then bisect it to 1e-6.
    let dz = 1e-3;
    let mut z = dz;
    while z < 20.0 && !unstable(z) {
        z += dz;
    }
    let (mut lo, mut hi) = (z - dz, z);
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::integrators::METHODS;

    fn interval(name: &str) -> f64 {
        let m = METHODS.iter().find(|m| m.info.name == name).unwrap();
        stability_interval(&m.scheme).unwrap()
    }

    /// The intervals that theory gives in closed form: velocity Verlet and leapfrog
    /// `|1 - z^2/2| <= 1`, so 2; classical RK4's stability polynomial on the imaginary axis,
    /// `|1 - y^2/2 + y^4/24|^2 + |y - y^3/6|^2 <= 1`, so `2 sqrt 2`; symplectic Euler, whose
    /// map has trace `2 - z^2`, 2. Each to the bisection's 1e-6.
    #[test]
    fn intervals_match_their_closed_forms() {
        for (name, z) in [
            ("velocity-verlet", 2.0),
            ("leapfrog", 2.0),
            ("symplectic-euler", 2.0),
            ("rk4", 8f64.sqrt()),
        ] {
            let got = interval(name);
            assert!((got - z).abs() < 2e-6, "{name}: {got} vs {z}");
        }
    }

    /// Every fixed-step method with a table has an interval, positive and below 20, and its
    /// map at half the interval is stable (spectral radius 1 within rounding for the
    /// symplectic ones, whose determinant is 1).
    #[test]
    fn every_fixed_step_table_has_an_interval() {
        for m in METHODS.iter().filter(|m| !m.info.adaptive) {
            let Some(z) = stability_interval(&m.scheme) else {
                continue;
            };
            assert!(z > 0.1 && z < 19.0, "{}: {z}", m.info.name);
            let map = oscillator_map(&m.scheme, 0.5 * z).unwrap();
            let det = map[0][0] * map[1][1] - map[0][1] * map[1][0];
            if m.info.symplectic {
                assert!((det - 1.0).abs() < 1e-12, "{}: det {det}", m.info.name);
            }
            assert!(spectral_radius(map) <= 1.0 + 1e-9, "{}", m.info.name);
        }
    }

    /// For the paper chain omega_max = sqrt(4 * 1.5 k d^{1/2} / m), m the light bead and d the
    /// heavy-light two-body overlap (52.99 um (2/3)^{2/5}): 4.96e4 rad/s, so velocity
    /// Verlet's refusal limit is 8.1e-5 s, 8.1e3 times the paper's dt.
    #[test]
    fn paper_chain_estimate() {
        let r = Config::default().resolve().unwrap();
        let w = omega_max(&r.chain, &r.velocities);
        let k = 1.580810e10;
        let m = 0.5170538 * 0.5; // the light bead is the smallest mass
        let d: f64 = 52.99e-6 * (2.0f64 / 3.0).powf(0.4); // mu of heavy-light is m/3, not m/2
        let expect = (4.0 * 1.5 * k * d.sqrt() / m).sqrt();
        assert!((w / expect - 1.0).abs() < 2e-3, "{w} vs {expect}");
    }
}
