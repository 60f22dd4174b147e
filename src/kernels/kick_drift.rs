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

/// The opening `K(c0) D(d0)` of a splitting step from `cur` into `next` fused with its first
/// stage (forces, `K(c1)`, `D(d1)`, each skipped as [`stage`] skips them; the opening kick
/// only when `kick0`), over beads `0..hi`, where the level has a hand-written kernel for the
/// chain's law: bit for bit the opening pass over the beads `cur` has in motion followed by
/// [`stage`] over `0..hi`. Beads of `cur` from the opening pass's end on must be exactly zero.
/// Returns false, having written nothing, where there is no such kernel (the caller then
/// makes the two passes).
#[allow(clippy::too_many_arguments)]
pub fn opening_stage(
    level: Level,
    chain: &Chain,
    cur: &State,
    next: &mut State,
    kick0: bool,
    (c0, d0): (f64, f64),
    (c1, d1): (f64, f64),
    hi: usize,
) -> bool {
    let kernel = Opening {
        chain,
        cur,
        next,
        kick0,
        c: [c0, d0, c1, d1],
        hi,
    };
    chain.law.run(level, chain.precompression != 0.0, kernel)
}

/// [`opening_stage`] as a [`Kernel`].
struct Opening<'a> {
    chain: &'a Chain,
    cur: &'a State,
    next: &'a mut State,
    kick0: bool,
    c: [f64; 4],
    hi: usize,
}

impl Kernel for Opening<'_> {
    type Output = bool;

    #[inline(always)]
    fn run<L: Law, const PRE: bool>(self, _law: L) -> bool {
        false
    }

    fn has_hertz_at(&self, level: Level) -> bool {
        level == Level::Avx2
    }

    #[cfg(target_arch = "x86_64")]
    unsafe fn hertz_at<const PRE: bool>(self, _level: Level) -> bool {
        use super::avx2::{kick_drift_kick_drift as kdkd, KickDrift};
        let Opening {
            chain,
            cur,
            next,
            kick0,
            c: [c0, d0, c1, d1],
            hi,
        } = self;
        let kd = KickDrift { c0, d0, c1, d1 };
        match (kick0, c1 != 0.0, d1 != 0.0) {
            (true, true, true) => kdkd::<PRE, true, true, true>(chain, kd, cur, next, 0, hi),
            (true, true, false) => kdkd::<PRE, true, true, false>(chain, kd, cur, next, 0, hi),
            (true, false, true) => kdkd::<PRE, true, false, true>(chain, kd, cur, next, 0, hi),
            (true, false, false) => kdkd::<PRE, true, false, false>(chain, kd, cur, next, 0, hi),
            (false, true, true) => kdkd::<PRE, false, true, true>(chain, kd, cur, next, 0, hi),
            (false, true, false) => kdkd::<PRE, false, true, false>(chain, kd, cur, next, 0, hi),
            (false, false, true) => kdkd::<PRE, false, false, true>(chain, kd, cur, next, 0, hi),
            (false, false, false) => kdkd::<PRE, false, false, false>(chain, kd, cur, next, 0, hi),
        }
        true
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
