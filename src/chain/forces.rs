//! The force model: the force of one contact and the forces at the two ends of the chain.
//!
//! The loops that turn these into accelerations of every bead (the force kernel
//! `Chain::accelerations`, its prefix form, and the fused steps of the methods) are in
//! [`crate::kernels`], compiled for each law and SIMD level.

use super::law::Law;
use super::Chain;

impl Chain {
    /// Force of a contact of stiffness `stiffness` at overlap `d` (any sign; zero when open),
    /// N.
    pub fn contact_force(&self, stiffness: f64, d: f64) -> f64 {
        self.law.force(stiffness, d.max(0.0))
    }

    /// Force pushing bead 1 to the right from its left side (wall contact and/or the external
    /// force holding the precompression), for its displacement `x0`.
    #[inline(always)]
    pub(crate) fn left_boundary_force<L: Law>(&self, law: L, x0: f64) -> f64 {
        let mut f = self.left_external_force();
        if let Some(w) = self.left_wall {
            let d = (w.rest_overlap - x0).max(0.0);
            f += law.force(w.stiffness, d);
        }
        f
    }

    /// Force pushing bead N to the left from its right side, for its displacement `xn`.
    #[inline(always)]
    pub(crate) fn right_boundary_force<L: Law>(&self, law: L, xn: f64) -> f64 {
        let mut f = self.right_external_force();
        if let Some(w) = self.right_wall {
            let d = (w.rest_overlap + xn).max(0.0);
            f += law.force(w.stiffness, d);
        }
        f
    }

    /// The force of contact `i` (beads `i`, `i + 1`) from the displacements `x_l` and `x_r` of
    /// its two beads. `PRE`: the chain is precompressed (the static overlap is added).
    #[inline(always)]
    pub(crate) fn force_of<L: Law, const PRE: bool>(
        &self,
        law: L,
        i: usize,
        x_l: f64,
        x_r: f64,
    ) -> f64 {
        let mut d = x_l - x_r;
        if PRE {
            d += self.rest_overlap[i];
        }
        law.force(self.stiffness[i], d.max(0.0))
    }

    /// The force on the left side of bead `i`, from the displacements `x_left` of bead `i - 1`
    /// (ignored when `i == 0`) and `x_i` of bead `i`: the left boundary force for bead 0,
    /// contact `i - 1`'s force otherwise. The kernels that start at bead `i > 0` use it.
    #[inline(always)]
    pub(crate) fn force_left_of<L: Law, const PRE: bool>(
        &self,
        law: L,
        i: usize,
        x_left: f64,
        x_i: f64,
    ) -> f64 {
        if i == 0 {
            return self.left_boundary_force(law, x_i);
        }
        self.force_of::<L, PRE>(law, i - 1, x_left, x_i)
    }
}
