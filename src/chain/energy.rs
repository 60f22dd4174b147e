//! Energy of the chain.
//!
//! The potential `V(d)` of one contact comes from its law ([`super::law::Law::potential`],
//! `V' = F`; `k d^{n+1} / (n+1)` for a power law). With a
//! static precompression F0 the energy is measured from the static equilibrium: each contact
//! contributes the Bregman form `V(d) - V(d0) - F0 (d - d0)`. Summed over all contacts (walls
//! included) the `F0 (d - d0)` terms are exactly the work of the end forces, so this is the
//! conserved total energy, zero at rest and never negative.

use super::law::{Kernel, Law};
use super::Chain;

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

/// Potential energy stored in one contact of stiffness `k`, static overlap `d0`, at `d`.
/// `PRE`: the chain is precompressed (Bregman form; for a contact with `d0 = 0` it reduces to
/// `V(d)` exactly).
#[inline(always)]
fn contact_energy<L: Law, const PRE: bool>(law: L, k: f64, d0: f64, d: f64) -> f64 {
    let v = |d: f64| law.potential(k, d.max(0.0));
    if PRE {
        v(d) - v(d0) - law.force(k, d0.max(0.0)) * (d - d0)
    } else {
        v(d)
    }
}

/// The potential energy of the contacts touching beads `0..active`, as a [`Kernel`].
struct Potential<'a> {
    chain: &'a Chain,
    x: &'a [f64],
    active: usize,
}

impl Kernel for Potential<'_> {
    type Output = f64;

    #[inline(always)]
    fn run<L: Law, const PRE: bool>(self, law: L) -> f64 {
        let Potential { chain, x, active } = self;
        let n = chain.len();
        let m = active.min(n - 1);
        let (k, d0, xl, xr) = (
            &chain.stiffness[..m],
            &chain.rest_overlap[..m],
            &x[..m],
            &x[1..m + 1],
        );
        let mut e = lane_sum(m, |i| {
            contact_energy::<L, PRE>(law, k[i], d0[i], (d0[i] + xl[i]) - xr[i])
        });
        // Walls: the Bregman form whenever the wall has a static overlap.
        let wall = |k: f64, d0: f64, d: f64| {
            if d0 == 0.0 {
                contact_energy::<L, false>(law, k, d0, d)
            } else {
                contact_energy::<L, true>(law, k, d0, d)
            }
        };
        if let Some(w) = chain.left_wall {
            e += wall(w.stiffness, w.rest_overlap, w.rest_overlap - x[0]);
        }
        if let Some(w) = chain.right_wall {
            e += wall(w.stiffness, w.rest_overlap, w.rest_overlap + x[n - 1]);
        }
        e
    }
}

impl Chain {
    /// Potential energy, J.
    pub fn potential_energy(&self, x: &[f64]) -> f64 {
        self.potential_energy_prefix(x, self.len())
    }

    /// Potential energy of the contacts that touch beads `0..active`, J: the whole potential
    /// energy when beads from `active` on are at rest at zero displacement (their contacts sit
    /// at the static overlap and contribute exactly zero).
    pub fn potential_energy_prefix(&self, x: &[f64], active: usize) -> f64 {
        let kernel = Potential {
            chain: self,
            x,
            active,
        };
        self.law
            .run(crate::simd::level(), self.precompression != 0.0, kernel)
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
