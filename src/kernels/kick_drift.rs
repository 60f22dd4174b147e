//! The fused kick-drift stage of the splitting methods: forces, kick and drift of a block of
//! beads in one pass, so the block stays in L1.

use super::BLOCK;
use crate::chain::law::{Kernel, Law};
use crate::chain::Chain;
use crate::simd::Level;
use crate::state::State;

/// One fused stage of a splitting method, in place, over beads `0..hi`:
/// `a = accelerations(x)`, then `v += c a` (skipped when `c == 0`), then `x += d v`
/// (skipped when `d == 0`), compiled for `level`. Bitwise the same as the three separate
/// passes. Beads `hi..N` must be at rest at zero displacement with zero acceleration (they
/// are left as they are). `f`: scratch of at least [`BLOCK`]` + 1` entries.
#[allow(clippy::too_many_arguments)]
pub fn stage(level: Level, chain: &Chain, s: &mut State, c: f64, d: f64, hi: usize, f: &mut [f64]) {
    let kernel = Stage {
        chain,
        s,
        c,
        d,
        hi,
        f,
    };
    chain.law.run(level, chain.precompression != 0.0, kernel)
}

/// [`stage`] as a [`Kernel`].
struct Stage<'a> {
    chain: &'a Chain,
    s: &'a mut State,
    c: f64,
    d: f64,
    hi: usize,
    f: &'a mut [f64],
}

impl Kernel for Stage<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Law, const PRE: bool>(self, law: L) {
        let Stage {
            chain,
            s,
            c,
            d,
            hi,
            f,
        } = self;
        blocked::<L, PRE>(chain, law, s, c, d, hi, f)
    }

    fn has_hertz_at(&self, level: Level) -> bool {
        level == Level::Avx512 || level == Level::Avx2
    }

    #[cfg(target_arch = "x86_64")]
    unsafe fn hertz_at<const PRE: bool>(self, level: Level) {
        let Stage {
            chain, s, c, d, hi, ..
        } = self;
        if level == Level::Avx512 {
            super::avx512::kick_drift_stage::<PRE>(chain, s, c, d, hi)
        } else {
            super::avx2::kick_drift_stage::<PRE>(chain, s, c, d, hi)
        }
    }
}

/// The portable stage, block by block.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn blocked<L: Law, const PRE: bool>(
    chain: &Chain,
    law: L,
    s: &mut State,
    c: f64,
    d: f64,
    hi: usize,
    f: &mut [f64],
) {
    let n = chain.len();
    let (x, v, a) = (&mut s.x[..n], &mut s.v[..n], &mut s.a[..n]);
    let f = &mut f[..BLOCK + 1];
    // Boundary forces from the displacements before this stage's drift.
    let mut f_prev = chain.left_boundary_force(law, x[0]);
    let f_right = chain.right_boundary_force(law, x[n - 1]);
    let mut b = 0;
    while b < hi {
        let e = (b + BLOCK).min(hi);
        // Contacts b..ce use x[b..=ce], not yet drifted: bead e belongs to the next block,
        // and contact b-1 is carried in f_prev (bead b-1 has been drifted already).
        let ce = e.min(n - 1);
        let m = ce - b;
        f[0] = f_prev;
        {
            let (xl, xr) = (&x[b..ce], &x[b + 1..ce + 1]);
            let k = &chain.stiffness[b..ce];
            let d0 = &chain.rest_overlap[b..ce];
            let fo = &mut f[1..m + 1];
            for i in 0..m {
                let mut dl = xl[i] - xr[i];
                if PRE {
                    dl += d0[i];
                }
                fo[i] = law.force(k[i], dl.max(0.0));
            }
        }
        if e == n {
            f[n - b] = f_right;
        }
        let len = e - b;
        let inv_m = &chain.inv_mass[b..e];
        let (fl, fr) = (&f[..len], &f[1..len + 1]);
        let (xb, vb, ab) = (&mut x[b..e], &mut v[b..e], &mut a[b..e]);
        for i in 0..len {
            ab[i] = (fl[i] - fr[i]) * inv_m[i];
        }
        if c != 0.0 {
            for i in 0..len {
                vb[i] += c * ab[i];
            }
        }
        if d != 0.0 {
            for i in 0..len {
                xb[i] += d * vb[i];
            }
        }
        f_prev = f[len];
        b = e;
    }
}
