//! The fused velocity-Verlet step: drift, contact forces and kick of a block of beads in one
//! pass (the block stays in L1), over the active region `lo..hi` of the method.

use super::BLOCK;
use crate::chain::law::{Kernel, Law};
use crate::chain::Chain;
use crate::simd::Level;
use crate::state::State;

/// One velocity-Verlet step of size `h` from `cur` into `next` over beads `lo..hi`, compiled
/// for `level`: `v_half = v + h/2 a`, `x' = x + h v_half`, `a' = accelerations(x')`,
/// `v' = v_half + h/2 a'`, bit for bit the three separate passes. Beads `0..lo` and `hi..N`
/// of `cur` must be exactly zero when `lo > 0` or `hi < N` (they are not written), and
/// `lo < hi` unless both are 0. `f`: scratch of at least [`BLOCK`]` + 1` entries.
#[allow(clippy::too_many_arguments)]
pub fn step(
    level: Level,
    chain: &Chain,
    h: f64,
    cur: &State,
    next: &mut State,
    lo: usize,
    hi: usize,
    f: &mut [f64],
) {
    let kernel = Step {
        chain,
        h,
        cur,
        next,
        lo,
        hi,
        f,
    };
    chain.law.run(level, chain.precompression != 0.0, kernel)
}

/// [`step`] as a [`Kernel`].
struct Step<'a> {
    chain: &'a Chain,
    h: f64,
    cur: &'a State,
    next: &'a mut State,
    lo: usize,
    hi: usize,
    f: &'a mut [f64],
}

impl Kernel for Step<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Law, const PRE: bool>(self, law: L) {
        let Step {
            chain,
            h,
            cur,
            next,
            lo,
            hi,
            f,
        } = self;
        blocked::<L, PRE>(chain, law, h, cur, next, lo, hi, f)
    }

    fn has_hertz_at(&self, level: Level) -> bool {
        level == Level::Avx512 || level == Level::Avx2
    }

    #[cfg(target_arch = "x86_64")]
    unsafe fn hertz_at<const PRE: bool>(self, level: Level) {
        let Step {
            chain,
            h,
            cur,
            next,
            lo,
            hi,
            ..
        } = self;
        if level == Level::Avx512 {
            super::avx512::velocity_verlet::<PRE>(chain, h, cur, next, lo, hi)
        } else {
            super::avx2::velocity_verlet::<PRE>(chain, h, cur, next, lo, hi)
        }
    }
}

/// The portable step, block by block.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn blocked<L: Law, const PRE: bool>(
    chain: &Chain,
    law: L,
    h: f64,
    cur: &State,
    next: &mut State,
    lo: usize,
    hi: usize,
    f: &mut [f64],
) {
    let n = chain.len();
    let half_h = 0.5 * h;
    let (x, v, a) = (&cur.x[..n], &cur.v[..n], &cur.a[..n]);
    let (xn, vn, an) = (&mut next.x[..n], &mut next.v[..n], &mut next.a[..n]);
    let f = &mut f[..BLOCK + 1];
    let mut f_prev = 0.0;
    let mut b = lo;
    while b < hi {
        let e = (b + BLOCK).min(hi); // beads b..e are updated
        let xe = (e + 1).min(n); // drift b..xe: contact e-1 needs bead e
        for (((xo, &xi), &vi), &ai) in xn[b..xe]
            .iter_mut()
            .zip(&x[b..xe])
            .zip(&v[b..xe])
            .zip(&a[b..xe])
        {
            *xo = xi + h * (vi + half_h * ai);
        }
        if b == lo {
            // The left boundary, or contact lo-1 between two beads at rest (drifted exactly as
            // the full step would).
            let l = lo.max(1) - 1;
            let xl = x[l] + h * (v[l] + half_h * a[l]);
            f_prev = chain.force_left_of::<L, PRE>(law, lo, xl, xn[lo]);
        }
        f[0] = f_prev;
        let ce = e.min(n - 1); // contacts b..ce
        let m = ce - b;
        {
            let (xl, xr) = (&xn[b..ce], &xn[b + 1..ce + 1]);
            let k = &chain.stiffness[b..ce];
            let d0 = &chain.rest_overlap[b..ce];
            let fo = &mut f[1..m + 1];
            for i in 0..m {
                let mut d = xl[i] - xr[i];
                if PRE {
                    d += d0[i];
                }
                fo[i] = law.force(k[i], d.max(0.0));
            }
        }
        if e == n {
            f[n - b] = chain.right_boundary_force(law, xn[n - 1]);
        }
        let len = e - b;
        let inv_m = &chain.inv_mass[b..e];
        let (fl, fr) = (&f[..len], &f[1..len + 1]);
        let (vo, ao) = (&mut vn[b..e], &mut an[b..e]);
        let (vi, ai) = (&v[b..e], &a[b..e]);
        for i in 0..len {
            let acc = (fl[i] - fr[i]) * inv_m[i];
            ao[i] = acc;
            vo[i] = (vi[i] + half_h * ai[i]) + half_h * acc;
        }
        f_prev = f[len];
        b = e;
    }
}
