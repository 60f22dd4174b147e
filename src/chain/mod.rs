//! The chain model: beads on a line, neighbour contacts and their laws, optional walls and
//! precompression; the forces, the energy and the Jacobian as functions of the state, and
//! the builders.
//!
//! Nothing here knows about integrators or kernels. The loops that evaluate the forces fast
//! for every law and SIMD level ([`Chain::accelerations`], the fused steps of the methods)
//! are in [`crate::kernels`], which builds on this model. A method sees the chain through
//! [`Chain::accelerations`] (the hot loop), the invariants ([`Chain::energy`],
//! [`Chain::momentum`]) and the Jacobian ([`Chain::jacobian`]). A contact law is one file in
//! [`law`].
//!
//! Coordinates are *displacements* `u_i` from the initial (static) positions, never absolute
//! centres: overlaps are ~1e-3 of the spacing, so forming them from absolute positions would
//! lose three digits (docs/model.md). Beads are indexed from 0 in code and from 1 in every
//! file a user reads or writes.

mod builder;
mod damped;
mod energy;
pub use energy::combine_lanes;
pub mod forces;
mod jacobian;
pub mod law;
pub mod material;

pub use builder::{sphere_mass as builder_sphere_mass, ChainBuilder, DampingSpec, Segment};
pub use jacobian::Tridiagonal;
pub use law::ContactLaw;
pub use material::Material;

use crate::layout::PerBead;

/// A one-dimensional chain of beads with Hertz-type neighbour contacts.
#[derive(Debug, Clone)]
pub struct Chain {
    /// Bead masses, kg.
    pub mass: Vec<f64>,
    /// 1 / mass, kg^-1 (the kernel multiplies; placed for the kernels, `crate::state`).
    pub inv_mass: PerBead,
    /// Bead radii, m.
    pub radius: Vec<f64>,
    /// Stiffness of contact (i, i+1), `N - 1` entries, N m^-n.
    pub stiffness: PerBead,
    /// Static overlap of contact (i, i+1) at u = 0 (zero without precompression), m.
    pub rest_overlap: PerBead,
    /// Force law shared by every contact.
    pub law: ContactLaw,
    /// Static precompression force F0, N (0: beads just touching).
    pub precompression: f64,
    /// Rigid wall at the left (before bead 1), if any.
    pub left_wall: Option<Wall>,
    /// Rigid wall at the right (after bead N), if any.
    pub right_wall: Option<Wall>,
    /// Velocity-dependent damping of the contacts, if any (`None`: elastic contacts, the
    /// elastic kernels; docs/dissipation.md).
    pub damping: Option<law::Damping>,
}

/// A rigid flat wall touching an end bead, with the same contact law as the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Stiffness of the bead-wall contact, N m^-n.
    pub stiffness: f64,
    /// Static overlap with the wall at u = 0, m.
    pub rest_overlap: f64,
}

impl Chain {
    /// Number of beads.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// Chains have at least two beads (checked by the builder).
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    /// Constant external force on bead 1 (pushing right) that holds the precompression when
    /// there is no left wall; zero otherwise.
    pub fn left_external_force(&self) -> f64 {
        if self.left_wall.is_none() {
            self.precompression
        } else {
            0.0
        }
    }

    /// Constant external force on bead N (pushing left, so it enters with a minus sign) that
    /// holds the precompression when there is no right wall.
    pub fn right_external_force(&self) -> f64 {
        if self.right_wall.is_none() {
            self.precompression
        } else {
            0.0
        }
    }

    /// True when total momentum is an invariant (no walls; the two external end forces of a
    /// precompressed chain cancel).
    pub fn conserves_momentum(&self) -> bool {
        self.left_wall.is_none() && self.right_wall.is_none()
    }

    /// Overlap of contact `i` (between beads i and i+1, 0-based) for displacements `x`.
    #[inline]
    pub fn overlap(&self, x: &[f64], i: usize) -> f64 {
        self.rest_overlap[i] + x[i] - x[i + 1]
    }

    /// Total momentum `sum m_i v_i`, kg m/s.
    /// With a shorter `v`, the momentum of the leading beads.
    pub fn momentum(&self, v: &[f64]) -> f64 {
        let a = v.len().min(self.len());
        let (m, v) = (&self.mass[..a], &v[..a]);
        crate::dispatch!(crate::simd::level(), energy::lane_sum(a, |i| m[i] * v[i]))
    }

    /// True when some overlap among the contacts touching beads `0..active` (walls included)
    /// exceeds `limit` times the smaller radius, or is NaN: one branch-free pass, so the
    /// health check is cheap; [`Chain::largest_relative_overlap`] then says where.
    pub fn overlap_beyond(&self, x: &[f64], active: usize, limit: f64) -> bool {
        crate::dispatch!(
            crate::simd::level(),
            self.overlap_beyond_in(x, active, limit)
        )
    }

    #[inline(always)]
    fn overlap_beyond_in(&self, x: &[f64], active: usize, limit: f64) -> bool {
        let n = self.len();
        let m = active.min(n - 1);
        let (d0, xl, xr) = (&self.rest_overlap[..m], &x[..m], &x[1..m + 1]);
        let (rl, rr) = (&self.radius[..m], &self.radius[1..m + 1]);
        let mut bad = false;
        for i in 0..m {
            let d = (d0[i] + xl[i]) - xr[i];
            bad |= (d > limit * rl[i].min(rr[i])) | d.is_nan();
        }
        if let Some(w) = self.left_wall {
            let d = w.rest_overlap - x[0];
            bad |= (d > limit * self.radius[0]) | d.is_nan();
        }
        if let Some(w) = self.right_wall {
            let d = w.rest_overlap + x[n - 1];
            bad |= (d > limit * self.radius[n - 1]) | d.is_nan();
        }
        bad
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Largest overlap of any contact (walls included) relative to the smaller radius of the
    /// two bodies, with the contact's index (0-based; `usize::MAX` for the left wall, `N - 1`
    /// for the right wall). Used to detect unphysical states.
    /// Contacts beyond bead `active` (at rest at zero displacement) are not looked at.
    pub fn largest_relative_overlap(&self, x: &[f64], active: usize) -> (f64, usize) {
        let mut worst = (f64::NEG_INFINITY, 0usize);
        for i in 0..active.min(self.len() - 1) {
            let r = self.radius[i].min(self.radius[i + 1]);
            let rel = self.overlap(x, i) / r;
            // `!(rel <= worst)` also catches NaN, which must be reported, not hidden.
            if rel > worst.0 || rel.is_nan() {
                worst = (rel, i);
            }
        }
        if let Some(w) = self.left_wall {
            let rel = (w.rest_overlap - x[0]) / self.radius[0];
            if rel > worst.0 || rel.is_nan() {
                worst = (rel, usize::MAX);
            }
        }
        if let Some(w) = self.right_wall {
            let n = self.len();
            let rel = (w.rest_overlap + x[n - 1]) / self.radius[n - 1];
            if rel > worst.0 || rel.is_nan() {
                worst = (rel, n - 1);
            }
        }
        worst
    }
}
