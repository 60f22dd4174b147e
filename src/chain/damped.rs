//! The velocity-dependent path: forces, accelerations and dissipated power of a chain whose
//! contacts are damped ([`super::law::Damping`]).
//!
//! A chain without damping never comes here: [`Chain::accelerations_xv`] is then
//! [`Chain::accelerations`] itself, so an elastic run is bit for bit what it was. A damped
//! chain's loops are written once over the elastic law (the [`Kernel`] dispatch of
//! [`super::law`], the generic copy compiled for the SIMD level; no hand-written kernel), in
//! the layout of the elastic force kernel: contact forces into `a` as a scratch row, then the
//! differences `(f_{i-1} - f_i) / m_i` back to front.

use super::law::{damped_force, ContactEnd, Damping, DampingModel, Kernel, Law};
use super::Chain;

/// The damped force kernel over contacts `0..m` (`m = N - 1` plus the right boundary when
/// `full`).
struct DampedForces<'a> {
    chain: &'a Chain,
    damping: &'a Damping,
    x: &'a [f64],
    v: &'a [f64],
    a: &'a mut [f64],
    m: usize,
}

impl Kernel for DampedForces<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Law, const PRE: bool>(self, law: L) {
        let DampedForces {
            chain,
            damping,
            x,
            v,
            a,
            m,
        } = self;
        let n = chain.len();
        let full = m >= n;
        let mc = if full { n - 1 } else { m };
        let (model, end) = (damping.model, damping.end);
        let k = &chain.stiffness[..mc];
        let c = &damping.coefficient[..mc];
        let d0 = &chain.rest_overlap[..mc];
        let (xl, xr) = (&x[..mc], &x[1..mc + 1]);
        let (vl, vr) = (&v[..mc], &v[1..mc + 1]);
        let f_left = left_force(chain, damping, law, x[0], v[0]);
        for i in 0..mc {
            let mut d = xl[i] - xr[i];
            if PRE {
                d += d0[i];
            }
            a[i] = damped_force(model, end, law, k[i], c[i], d, vl[i] - vr[i]);
        }
        let inv_m = &chain.inv_mass;
        if full {
            let f_right = right_force(chain, damping, law, x[n - 1], v[n - 1]);
            a[n - 1] = (a[n - 2] - f_right) * inv_m[n - 1];
            for i in (1..n - 1).rev() {
                a[i] = (a[i - 1] - a[i]) * inv_m[i];
            }
        } else {
            for i in (1..m).rev() {
                a[i] = (a[i - 1] - a[i]) * inv_m[i];
            }
        }
        a[0] = (f_left - a[0]) * inv_m[0];
    }
}

/// Force on bead 1 from its left: the external precompression force and the damped wall.
#[inline(always)]
fn left_force<L: Law>(chain: &Chain, damping: &Damping, law: L, x0: f64, v0: f64) -> f64 {
    let mut f = chain.left_external_force();
    if let Some(w) = chain.left_wall {
        // Overlap w.d0 - x0, rate -v0.
        f += damping.force(
            law,
            w.stiffness,
            damping.left_wall,
            w.rest_overlap - x0,
            -v0,
        );
    }
    f
}

/// Force on bead N from its right.
#[inline(always)]
fn right_force<L: Law>(chain: &Chain, damping: &Damping, law: L, xn: f64, vn: f64) -> f64 {
    let mut f = chain.right_external_force();
    if let Some(w) = chain.right_wall {
        f += damping.force(
            law,
            w.stiffness,
            damping.right_wall,
            w.rest_overlap + xn,
            vn,
        );
    }
    f
}

/// Power dissipated by one contact, `(F - F_el) d' >= 0` (zero when open).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn contact_power<L: Law>(
    model: DampingModel,
    end: ContactEnd,
    law: L,
    k: f64,
    coeff: f64,
    d: f64,
    rate: f64,
) -> f64 {
    if d.is_nan() || d <= 0.0 {
        return 0.0;
    }
    let f = damped_force(model, end, law, k, coeff, d, rate);
    (f - law.force(k, d)) * rate
}

/// The dissipated power of every contact: `out[0]` the left wall, `out[i + 1]` contact `i`,
/// `out[N]` the right wall.
struct Powers<'a> {
    chain: &'a Chain,
    damping: &'a Damping,
    x: &'a [f64],
    v: &'a [f64],
    out: &'a mut [f64],
}

impl Kernel for Powers<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Law, const PRE: bool>(self, law: L) {
        let Powers {
            chain,
            damping,
            x,
            v,
            out,
        } = self;
        let n = chain.len();
        let (model, end) = (damping.model, damping.end);
        out[0] = chain.left_wall.map_or(0.0, |w| {
            contact_power(
                model,
                end,
                law,
                w.stiffness,
                damping.left_wall,
                w.rest_overlap - x[0],
                -v[0],
            )
        });
        for i in 0..n - 1 {
            let mut d = x[i] - x[i + 1];
            if PRE {
                d += chain.rest_overlap[i];
            }
            out[i + 1] = contact_power(
                model,
                end,
                law,
                chain.stiffness[i],
                damping.coefficient[i],
                d,
                v[i] - v[i + 1],
            );
        }
        out[n] = chain.right_wall.map_or(0.0, |w| {
            contact_power(
                model,
                end,
                law,
                w.stiffness,
                damping.right_wall,
                w.rest_overlap + x[n - 1],
                v[n - 1],
            )
        });
    }
}

impl Chain {
    /// Whether the contacts are damped (the forces depend on the velocities).
    pub fn is_damped(&self) -> bool {
        self.damping.is_some()
    }

    /// Accelerations `a = M^{-1} F(x, v)`. Without damping this is
    /// [`Chain::accelerations`] (`v` unused), bit for bit.
    pub fn accelerations_xv(&self, x: &[f64], v: &[f64], a: &mut [f64]) {
        match &self.damping {
            None => self.accelerations(x, a),
            Some(d) => self.damped_prefix(d, x, v, a, self.len()),
        }
    }

    /// `a[0..m] = accelerations_xv(x, v)[0..m]` when beads `m..N` are at rest at zero
    /// displacement (the prefix form of [`Chain::accelerations_prefix`], same contract).
    pub fn accelerations_xv_prefix(&self, x: &[f64], v: &[f64], a: &mut [f64], m: usize) {
        match &self.damping {
            None => self.accelerations_prefix(x, a, m),
            Some(_) if m == 0 => {}
            Some(d) => self.damped_prefix(d, x, v, a, m.min(self.len())),
        }
    }

    fn damped_prefix(&self, damping: &Damping, x: &[f64], v: &[f64], a: &mut [f64], m: usize) {
        let n = self.len();
        assert!(x.len() == n && v.len() == n && a.len() == n);
        assert!(damping.coefficient.len() + 1 == n);
        let kernel = DampedForces {
            chain: self,
            damping,
            x,
            v,
            a,
            m,
        };
        self.law
            .run(crate::simd::level(), self.precompression != 0.0, kernel)
    }

    /// The power dissipated by each contact at `(x, v)`, W: `out[0]` the left wall,
    /// `out[i + 1]` contact `i` (beads `i`, `i + 1`), `out[N]` the right wall (`N + 1`
    /// entries; all zero without damping).
    pub fn dissipation_powers(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let n = self.len();
        assert!(out.len() == n + 1 && x.len() == n && v.len() == n);
        let Some(damping) = &self.damping else {
            out.fill(0.0);
            return;
        };
        let kernel = Powers {
            chain: self,
            damping,
            x,
            v,
            out,
        };
        self.law
            .run(crate::simd::level(), self.precompression != 0.0, kernel)
    }
}

#[cfg(test)]
mod tests {
    use crate::chain::law::{ContactEnd, Damping, DampingModel};
    use crate::chain::{ChainBuilder, Material};

    fn chain(model: DampingModel, coeff: f64) -> crate::chain::Chain {
        let steel = Material {
            youngs_modulus: 193e9,
            poisson_ratio: 0.3,
        };
        let mut c = ChainBuilder::uniform(6, 0.025, 7900.0, steel)
            .precompression(10.0)
            .build()
            .unwrap();
        c.damping = Some(Damping {
            model,
            end: ContactEnd::Force,
            coefficient: vec![coeff; 5],
            left_wall: 0.0,
            right_wall: 0.0,
        });
        c
    }

    /// At zero velocities the damped forces are the elastic ones; the prefix form agrees with
    /// the full one on its beads; contact forces cancel pairwise (sum m a = external forces).
    #[test]
    fn damped_kernel_agrees_with_elastic_at_rest_and_conserves_momentum() {
        let c = chain(DampingModel::Viscoelastic, 1e-5);
        let x = [1e-6, -2e-6, 0.5e-6, 0.0, 1e-6, 0.0];
        let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
        c.accelerations_xv(&x, &[0.0; 6], &mut a);
        c.accelerations(&x, &mut b);
        for i in 0..6 {
            assert!((a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0), "{i}");
        }
        let v = [0.3, -0.1, 0.2, 0.05, -0.4, 0.1];
        c.accelerations_xv(&x, &v, &mut a);
        let p: f64 = (0..6).map(|i| c.mass[i] * a[i]).sum();
        let scale: f64 = (0..6).map(|i| (c.mass[i] * a[i]).abs()).sum();
        assert!(p.abs() < 1e-12 * scale, "{p} vs {scale}");
        let mut pre = [0.0; 6];
        let (xp, vp) = (
            [1e-6, -2e-6, 0.0, 0.0, 0.0, 0.0],
            [0.3, -0.1, 0.0, 0.0, 0.0, 0.0],
        );
        c.accelerations_xv(&xp, &vp, &mut a);
        c.accelerations_xv_prefix(&xp, &vp, &mut pre, 2);
        assert_eq!(&a[..2], &pre[..2]);
    }

    /// The dissipated power is non-negative for any state, both models, both rules.
    #[test]
    fn dissipated_power_is_never_negative() {
        for model in [DampingModel::Viscoelastic, DampingModel::Dashpot] {
            for end in [ContactEnd::Force, ContactEnd::Overlap] {
                let mut c = chain(
                    model,
                    if model == DampingModel::Dashpot {
                        50.0
                    } else {
                        1e-5
                    },
                );
                c.damping.as_mut().unwrap().end = end;
                let mut out = [0.0; 7];
                for s in 0..50 {
                    let f = |j: usize| ((s * 7 + j * 13) % 17) as f64 / 17.0 - 0.5;
                    let x: Vec<f64> = (0..6).map(|j| 4e-6 * f(j)).collect();
                    let v: Vec<f64> = (0..6).map(|j| 2.0 * f(j + 3)).collect();
                    c.dissipation_powers(&x, &v, &mut out);
                    assert!(out.iter().all(|&p| p >= 0.0), "{model:?} {end:?}: {out:?}");
                }
            }
        }
    }
}
