//! Hand-written AVX-512 single-pass kernels for the Hertz law: the force kernel (whole chain
//! or prefix), the fused velocity-Verlet step and the fused kick-drift stage of the splitting
//! methods.
//!
//! Why by hand: the blocked portable kernels ([`super::velocity_verlet`],
//! [`super::kick_drift`]) make separate passes over a block (drift, contact forces, kick).
//! The force pass is bound by the square root unit and the other passes by loads and stores;
//! run one after the other they add up.
//! Here one loop does everything for eight beads at a time, so the square roots of one chunk
//! overlap the loads, stores and multiplies of the others. The contact force `f_{i-1}` that
//! bead `i` needs from the previous chunk is carried in a register and shifted in with
//! `valignq` (the loop-carried dependence that keeps the compiler from vectorising the plain
//! single-pass loop).
//!
//! Bit-identity: the same IEEE operations in the same order as the portable code (no fused
//! multiply-add, correctly rounded `vsqrtpd`), and `vmaxpd(d, 0)` returns `0` for NaN `d` as
//! `f64::max` does; tests/bitwise_simd.rs compares every bit against the portable path.

#![cfg(target_arch = "x86_64")]

use crate::chain::Chain;
use crate::state::State;
use std::arch::x86_64::*;

/// `[carry_7, f_0, .., f_6]`: the contact forces on the left of beads `i..i+8`.
#[inline(always)]
unsafe fn shift_in(f: __m512d, carry: __m512d) -> __m512d {
    _mm512_castsi512_pd(_mm512_alignr_epi64::<7>(
        _mm512_castpd_si512(f),
        _mm512_castpd_si512(carry),
    ))
}

/// `k (d^+)^{3/2}` for the overlaps `d` of eight contacts.
#[inline(always)]
unsafe fn hertz(k: __m512d, d: __m512d) -> __m512d {
    let d = _mm512_max_pd(d, _mm512_setzero_pd());
    _mm512_mul_pd(k, _mm512_mul_pd(d, _mm512_sqrt_pd(d)))
}

/// The mask of the first `r` lanes, `r <= 8`.
#[inline(always)]
fn lanes(r: usize) -> __mmask8 {
    ((1u32 << r) - 1) as __mmask8
}

/// One velocity-Verlet step over beads `0..hi` (see [`super::velocity_verlet::step`], whose results
/// this reproduces bit for bit). Beads `hi..N` of `cur` must be exactly zero when `hi < N`.
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn velocity_verlet<const PRE: bool>(
    chain: &Chain,
    h: f64,
    cur: &State,
    next: &mut State,
    lo: usize,
    hi: usize,
) {
    let n = chain.len();
    let (f_left, f_right) = super::vv_ends::<PRE>(chain, h, cur, next, lo, hi);
    let half_h = 0.5 * h;
    let (x, v, a) = (cur.x.as_ptr(), cur.v.as_ptr(), cur.a.as_ptr());
    let (xn, vn, an) = (
        next.x.as_mut_ptr(),
        next.v.as_mut_ptr(),
        next.a.as_mut_ptr(),
    );
    let (k, d0, inv_m) = (
        chain.stiffness.as_ptr(),
        chain.rest_overlap.as_ptr(),
        chain.inv_mass.as_ptr(),
    );
    let hv = _mm512_set1_pd(h);
    let hh = _mm512_set1_pd(half_h);
    let mut carry = _mm512_set1_pd(f_left);
    // Chunk i..i+8 needs contacts i..i+8, i.e. beads up to i+8 < N, all below hi.
    let vend = hi.min(n - 1);
    let mut i = lo;
    // Half-kicked velocities and drifted positions of the current chunk, carried from the
    // previous iteration, which formed them as its "next" chunk.
    let drift8 = |i: usize, m: __mmask8| {
        let vh = _mm512_add_pd(
            _mm512_maskz_loadu_pd(m, v.add(i)),
            _mm512_mul_pd(hh, _mm512_maskz_loadu_pd(m, a.add(i))),
        );
        (
            vh,
            _mm512_add_pd(_mm512_maskz_loadu_pd(m, x.add(i)), _mm512_mul_pd(hv, vh)),
        )
    };
    let (mut vh, mut xl) = if i + 8 <= vend {
        drift8(i, 0xff)
    } else {
        (_mm512_setzero_pd(), _mm512_setzero_pd())
    };
    while i + 8 <= vend {
        // Bead i+8 exists (i + 8 <= vend < N); lanes from N on are masked to zero.
        let (vh_next, xl_next) = drift8(i + 8, lanes((n - i - 8).min(8)));
        // Beads i+1..i+9: [xl_1 .. xl_7, next_0].
        let xr = _mm512_castsi512_pd(_mm512_alignr_epi64::<1>(
            _mm512_castpd_si512(xl_next),
            _mm512_castpd_si512(xl),
        ));
        let mut d = _mm512_sub_pd(xl, xr);
        if PRE {
            d = _mm512_add_pd(d, _mm512_loadu_pd(d0.add(i)));
        }
        let f = hertz(_mm512_loadu_pd(k.add(i)), d);
        let fl = shift_in(f, carry);
        let acc = _mm512_mul_pd(_mm512_sub_pd(fl, f), _mm512_loadu_pd(inv_m.add(i)));
        _mm512_storeu_pd(xn.add(i), xl);
        _mm512_storeu_pd(an.add(i), acc);
        _mm512_storeu_pd(vn.add(i), _mm512_add_pd(vh, _mm512_mul_pd(hh, acc)));
        carry = f;
        (vh, xl) = (vh_next, xl_next);
        i += 8;
    }
    // The remaining 1..=8 beads as one masked chunk; the last bead of the chain takes the
    // right boundary force in place of a contact.
    if i < hi {
        let r = hi - i;
        let m = lanes(r);
        let mc = lanes(r.min(n - 1 - i)); // lanes with a contact on their right
        let vh = _mm512_add_pd(
            _mm512_maskz_loadu_pd(m, v.add(i)),
            _mm512_mul_pd(hh, _mm512_maskz_loadu_pd(m, a.add(i))),
        );
        let xl = _mm512_add_pd(_mm512_maskz_loadu_pd(m, x.add(i)), _mm512_mul_pd(hv, vh));
        let vh1 = _mm512_add_pd(
            _mm512_maskz_loadu_pd(mc, v.add(i + 1)),
            _mm512_mul_pd(hh, _mm512_maskz_loadu_pd(mc, a.add(i + 1))),
        );
        let xr = _mm512_add_pd(
            _mm512_maskz_loadu_pd(mc, x.add(i + 1)),
            _mm512_mul_pd(hv, vh1),
        );
        let mut d = _mm512_sub_pd(xl, xr);
        if PRE {
            d = _mm512_add_pd(d, _mm512_maskz_loadu_pd(mc, d0.add(i)));
        }
        let mut f = hertz(_mm512_maskz_loadu_pd(mc, k.add(i)), d);
        if hi == n {
            f = _mm512_mask_mov_pd(f, 1 << (n - 1 - i), _mm512_set1_pd(f_right));
        }
        let fl = shift_in(f, carry);
        let acc = _mm512_mul_pd(_mm512_sub_pd(fl, f), _mm512_maskz_loadu_pd(m, inv_m.add(i)));
        _mm512_mask_storeu_pd(xn.add(i), m, xl);
        _mm512_mask_storeu_pd(an.add(i), m, acc);
        _mm512_mask_storeu_pd(vn.add(i), m, _mm512_add_pd(vh, _mm512_mul_pd(hh, acc)));
    }
}

/// One in-place kick-drift stage over beads `0..hi` (see [`super::kick_drift::stage`], whose
/// results this reproduces bit for bit): `a = accelerations(x)`, `v += c a` unless `c == 0`,
/// `x += d v` unless `d == 0`.
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn kick_drift_stage<const PRE: bool>(
    chain: &Chain,
    s: &mut State,
    c: f64,
    d: f64,
    hi: usize,
) {
    let n = chain.len();
    assert!(s.v.len() == n && s.a.len() == n);
    // Boundary forces from the displacements before this stage's drift.
    let (f_left, f_right) = super::ends(chain, &s.x, s.a.len(), hi);
    let (x, v, a) = (s.x.as_mut_ptr(), s.v.as_mut_ptr(), s.a.as_mut_ptr());
    let (k, d0, inv_m) = (
        chain.stiffness.as_ptr(),
        chain.rest_overlap.as_ptr(),
        chain.inv_mass.as_ptr(),
    );
    let (kick, drift) = (c != 0.0, d != 0.0);
    let cv = _mm512_set1_pd(c);
    let dv = _mm512_set1_pd(d);
    let mut carry = _mm512_set1_pd(f_left);
    let vend = hi.min(n - 1);
    let mut i = 0;
    while i + 8 <= vend {
        // x[i+8] is read here before the next chunk drifts it: contacts see the old x.
        let xl = _mm512_loadu_pd(x.add(i));
        let mut dl = _mm512_sub_pd(xl, _mm512_loadu_pd(x.add(i + 1)));
        if PRE {
            dl = _mm512_add_pd(dl, _mm512_loadu_pd(d0.add(i)));
        }
        let f = hertz(_mm512_loadu_pd(k.add(i)), dl);
        let fl = shift_in(f, carry);
        let acc = _mm512_mul_pd(_mm512_sub_pd(fl, f), _mm512_loadu_pd(inv_m.add(i)));
        _mm512_storeu_pd(a.add(i), acc);
        let mut vi = _mm512_loadu_pd(v.add(i));
        if kick {
            vi = _mm512_add_pd(vi, _mm512_mul_pd(cv, acc));
            _mm512_storeu_pd(v.add(i), vi);
        }
        if drift {
            _mm512_storeu_pd(x.add(i), _mm512_add_pd(xl, _mm512_mul_pd(dv, vi)));
        }
        carry = f;
        i += 8;
    }
    if i < hi {
        let r = hi - i;
        let m = lanes(r);
        let mc = lanes(r.min(n - 1 - i));
        let xl = _mm512_maskz_loadu_pd(m, x.add(i));
        let mut dl = _mm512_sub_pd(xl, _mm512_maskz_loadu_pd(mc, x.add(i + 1)));
        if PRE {
            dl = _mm512_add_pd(dl, _mm512_maskz_loadu_pd(mc, d0.add(i)));
        }
        let mut f = hertz(_mm512_maskz_loadu_pd(mc, k.add(i)), dl);
        if hi == n {
            f = _mm512_mask_mov_pd(f, 1 << (n - 1 - i), _mm512_set1_pd(f_right));
        }
        let fl = shift_in(f, carry);
        let acc = _mm512_mul_pd(_mm512_sub_pd(fl, f), _mm512_maskz_loadu_pd(m, inv_m.add(i)));
        _mm512_mask_storeu_pd(a.add(i), m, acc);
        let mut vi = _mm512_maskz_loadu_pd(m, v.add(i));
        if kick {
            vi = _mm512_add_pd(vi, _mm512_mul_pd(cv, acc));
            _mm512_mask_storeu_pd(v.add(i), m, vi);
        }
        if drift {
            _mm512_mask_storeu_pd(x.add(i), m, _mm512_add_pd(xl, _mm512_mul_pd(dv, vi)));
        }
    }
}

/// `a[0..m] = accelerations(x)[0..m]`, bit for bit the portable kernels: for `m = N` the whole
/// force kernel, for `m < N` its prefix (beads `m..N` of `x` zero; contact `m - 1` sees bead
/// `m`).
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn accelerations<const PRE: bool>(
    chain: &Chain,
    x: &[f64],
    a: &mut [f64],
    m: usize,
) {
    let n = chain.len();
    let (f_left, f_right) = super::ends(chain, x, a.len(), m);
    let (xp, ap) = (x.as_ptr(), a.as_mut_ptr());
    let (k, d0, inv_m) = (
        chain.stiffness.as_ptr(),
        chain.rest_overlap.as_ptr(),
        chain.inv_mass.as_ptr(),
    );
    let mut carry = _mm512_set1_pd(f_left);
    let mut i = 0;
    while i < m {
        let r = (m - i).min(8);
        let mk = lanes(r);
        let mc = lanes(r.min(n - 1 - i)); // lanes with a contact on their right
        let mut dl = _mm512_sub_pd(
            _mm512_maskz_loadu_pd(mk, xp.add(i)),
            _mm512_maskz_loadu_pd(mc, xp.add(i + 1)),
        );
        if PRE {
            dl = _mm512_add_pd(dl, _mm512_maskz_loadu_pd(mc, d0.add(i)));
        }
        let mut f = hertz(_mm512_maskz_loadu_pd(mc, k.add(i)), dl);
        if i + r == n {
            f = _mm512_mask_mov_pd(f, 1 << (n - 1 - i), _mm512_set1_pd(f_right));
        }
        let fl = shift_in(f, carry);
        let acc = _mm512_mul_pd(
            _mm512_sub_pd(fl, f),
            _mm512_maskz_loadu_pd(mk, inv_m.add(i)),
        );
        _mm512_mask_storeu_pd(ap.add(i), mk, acc);
        carry = f;
        i += 8;
    }
}
