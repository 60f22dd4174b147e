//! The hot loops: the force kernel and the fused steps of the explicit methods, for every
//! contact law and SIMD level.
//!
//! The chain model ([`crate::chain`]) says what the forces are; this module evaluates them
//! fast. Each kernel is written once, generic over the law ([`crate::chain::law::Law`]) and
//! the precompression, and the law registry ([`crate::chain::law`]) picks the copy for the
//! chain's law and the SIMD level ([`crate::simd`]). For the Hertz law the widest levels
//! use hand-written single-pass kernels (`avx512`, `avx2`) that give the same bits.
//!
//! - [`forces`]: `Chain::accelerations` (`a = M^{-1} F(x)`), at a chosen level, and on a
//!   prefix of the chain (the active region of the explicit methods).
//! - [`velocity_verlet`]: one velocity-Verlet step (drift, forces, kick) in one blocked pass.
//! - [`kick_drift`]: one in-place kick-drift stage of a splitting method in one blocked pass,
//!   and (AVX2) a step's opening kick and drift fused with its first stage.
//! - [`stage`]: one Runge-Kutta(-Nyström) stage, positions formed in registers, in one pass.
//! - `avx512`, `avx2`, `avx2_stage` (crate-internal): the hand-written Hertz kernels of the
//!   families above.
//!
//! Contract of every kernel: no allocation, flat slices, overlaps clamped with `max(d, 0)`
//! (branch-free), no fused multiply-add, and the same IEEE operations in the same order at
//! every level, so every level gives the same bits (tests/bitwise_simd.rs).

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx2_stage;
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;
pub mod forces;
pub mod kick_drift;
pub mod stage;
pub mod velocity_verlet;

use crate::chain::law::Hertz;
use crate::chain::Chain;
use crate::state::State;

/// Beads per block of the fused kernels: the block's slices and its forces stay in L1.
/// The scratch row the fused kernels take holds `BLOCK + 1` contact forces.
pub const BLOCK: usize = 256;

/// Shape checks of a hand-written velocity-Verlet kernel over beads `lo..hi` (which index raw
/// pointers after them) and its two end forces, from the drifted displacements: the force on
/// the left of bead `lo` and, when `hi = N`, the right boundary force.
#[inline(always)]
pub(crate) fn vv_ends<const PRE: bool>(
    chain: &Chain,
    h: f64,
    cur: &State,
    next: &State,
    lo: usize,
    hi: usize,
) -> (f64, f64) {
    let half_h = 0.5 * h;
    let drift = |i: usize| cur.x[i] + h * (cur.v[i] + half_h * cur.a[i]);
    ends_drifted::<PRE>(chain, cur, next, lo, hi, drift)
}

/// [`vv_ends`] for any opening kick and drift: `drift(i)` is bead i's drifted displacement.
#[inline(always)]
pub(crate) fn ends_drifted<const PRE: bool>(
    chain: &Chain,
    cur: &State,
    next: &State,
    lo: usize,
    hi: usize,
    drift: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let n = chain.len();
    assert!(hi <= n && n >= 1 && (lo < hi || (lo == 0 && hi == 0)));
    assert!(cur.x.len() == n && cur.v.len() == n && cur.a.len() == n);
    assert!(next.x.len() == n && next.v.len() == n && next.a.len() == n);
    assert!(chain.stiffness.len() + 1 >= n && chain.rest_overlap.len() + 1 >= n);
    assert!(chain.inv_mass.len() >= n);
    // Contact lo-1 sits between two beads at rest when lo > 0, drifted exactly as the full
    // step drifts them.
    let f_left = chain.force_left_of::<_, PRE>(Hertz, lo, drift(lo.max(1) - 1), drift(lo));
    let f_right = if hi == n {
        chain.right_boundary_force(Hertz, drift(n - 1))
    } else {
        0.0
    };
    (f_left, f_right)
}

/// Shape checks of a hand-written kernel over beads `0..m` of displacements `x` (with `a`
/// and, for stages, `v` of the same length) and its two end forces from `x` as it is.
#[inline(always)]
pub(crate) fn ends(chain: &Chain, x: &[f64], a_len: usize, m: usize) -> (f64, f64) {
    let n = chain.len();
    assert!(m <= n && n >= 1 && x.len() == n && a_len >= m);
    assert!(chain.stiffness.len() + 1 >= n && chain.rest_overlap.len() + 1 >= n);
    assert!(chain.inv_mass.len() >= n);
    (
        chain.left_boundary_force(Hertz, x[0]),
        chain.right_boundary_force(Hertz, x[n - 1]),
    )
}
