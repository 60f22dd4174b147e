//! Energy of the chain.
//!
//! The potential of one contact is `V(d) = k d^{n+1} / (n+1)` for `d > 0` (`V' = F`). With a
//! static precompression F0 the energy is measured from the static equilibrium: each contact
//! contributes the Bregman form `V(d) - V(d0) - F0 (d - d0)`. Summed over all contacts (walls
//! included) the `F0 (d - d0)` terms are exactly the work of the end forces, so this is the
//! conserved total energy, zero at rest and never negative.

use super::law::{Hertz, Law, Power};
use super::{Chain, ContactLaw};

/// `sum f(i)` for `i in 0..m` with eight interleaved accumulators (term `i` into lane
/// `i % 8`) combined pairwise: the compiler can vectorise it (a plain running sum is a chain
/// of dependent adds, 4 cycles per term), and its rounding depends only on the terms, not on
/// the SIMD level or on trailing zero terms.
#[inline(always)]
pub(crate) fn lane_sum(m: usize, mut f: impl FnMut(usize) -> f64) -> f64 {
    let mut acc = [0.0f64; 8];
    let full = m / 8 * 8;
    let mut i = 0;
    while i < full {
        for (j, a) in acc.iter_mut().enumerate() {
            *a += f(i + j);
        }
        i += 8;
    }
    for (j, a) in acc.iter_mut().enumerate().take(m - full) {
        *a += f(full + j);
    }
    combine_lanes(&acc)
}

/// Eight lane sums combined pairwise in a fixed order (shared by every lane-summed
/// reduction, so that they all round alike).
#[inline(always)]
pub fn combine_lanes(acc: &[f64; 8]) -> f64 {
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
}

impl Chain {
    /// Potential energy stored in one contact of stiffness `k`, static overlap `d0`, at `d`;
    /// `inv_np1 = 1 / (n + 1)`. `PRE`: the chain is precompressed (Bregman form; for a
    /// contact with `d0 = 0` it reduces to `V(d)` exactly).
    #[inline(always)]
    fn contact_energy<L: Law, const PRE: bool>(
        law: L,
        inv_np1: f64,
        k: f64,
        d0: f64,
        d: f64,
    ) -> f64 {
        // k d^{n+1} / (n+1) = k d d^n / (n+1): for Hertz d^{5/2} = d * d * sqrt(d), no powf.
        let v = |d: f64| {
            let d = d.max(0.0);
            k * d * law.pow_n(d) * inv_np1
        };
        if PRE {
            v(d) - v(d0) - k * law.pow_n(d0.max(0.0)) * (d - d0)
        } else {
            v(d)
        }
    }

    /// Potential energy, J.
    pub fn potential_energy(&self, x: &[f64]) -> f64 {
        self.potential_energy_prefix(x, self.len())
    }

    /// Potential energy of the contacts that touch beads `0..active`, J: the whole potential
    /// energy when beads from `active` on are at rest at zero displacement (their contacts sit
    /// at the static overlap and contribute exactly zero).
    pub fn potential_energy_prefix(&self, x: &[f64], active: usize) -> f64 {
        let level = crate::simd::level();
        match (self.law, self.precompression != 0.0) {
            (ContactLaw::Hertz, false) => {
                crate::dispatch!(level, self.potential_prefix::<_, false>(Hertz, x, active))
            }
            (ContactLaw::Hertz, true) => {
                crate::dispatch!(level, self.potential_prefix::<_, true>(Hertz, x, active))
            }
            (ContactLaw::Power(p), false) => self.potential_prefix::<_, false>(Power(p), x, active),
            (ContactLaw::Power(p), true) => self.potential_prefix::<_, true>(Power(p), x, active),
        }
    }

    #[inline(always)]
    fn potential_prefix<L: Law, const PRE: bool>(&self, law: L, x: &[f64], active: usize) -> f64 {
        let n = self.len();
        let m = active.min(n - 1);
        let inv_np1 = 1.0 / (law.exponent() + 1.0);
        let (k, d0, xl, xr) = (
            &self.stiffness[..m],
            &self.rest_overlap[..m],
            &x[..m],
            &x[1..m + 1],
        );
        let mut e = lane_sum(m, |i| {
            Self::contact_energy::<L, PRE>(law, inv_np1, k[i], d0[i], (d0[i] + xl[i]) - xr[i])
        });
        // Walls: the Bregman form whenever the wall has a static overlap.
        let wall = |k: f64, d0: f64, d: f64| {
            if d0 == 0.0 {
                Self::contact_energy::<L, false>(law, inv_np1, k, d0, d)
            } else {
                Self::contact_energy::<L, true>(law, inv_np1, k, d0, d)
            }
        };
        if let Some(w) = self.left_wall {
            e += wall(w.stiffness, w.rest_overlap, w.rest_overlap - x[0]);
        }
        if let Some(w) = self.right_wall {
            e += wall(w.stiffness, w.rest_overlap, w.rest_overlap + x[n - 1]);
        }
        e
    }

    /// Kinetic energy, J.
    pub fn kinetic_energy(&self, v: &[f64]) -> f64 {
        let a = v.len().min(self.len());
        let (m, v) = (&self.mass[..a], &v[..a]);
        0.5 * crate::dispatch!(crate::simd::level(), lane_sum(a, |i| m[i] * v[i] * v[i]))
    }

    /// Total energy, J.
    pub fn energy(&self, x: &[f64], v: &[f64]) -> f64 {
        self.kinetic_energy(v) + self.potential_energy(x)
    }

    /// Total energy when beads `active..N` are at rest at zero displacement, J.
    pub fn energy_prefix(&self, x: &[f64], v: &[f64], active: usize) -> f64 {
        let a = active.min(self.len());
        self.kinetic_energy(&v[..a]) + self.potential_energy_prefix(x, a)
    }
}
