//! The force, velocity-Verlet and kick-drift kernels of [`super::avx512`] at AVX2 width (four
//! beads per chunk), for CPUs without AVX-512 and for those on which 256-bit code runs faster.
//! Same operations, same bits (tests/bitwise_simd.rs).
//!
//! Written for both vendors' 256-bit cores: lane shifts are `vperm2f128` + `vshufpd` (no
//! cross-lane `vpermpd`, which is slower on AMD Zen 2-4), loads are unaligned but the rows
//! start on cache lines (`crate::layout`), masked loads only for the last chunk of a chain, and
//! no fused multiply-add (the bits must match the portable path on every CPU).

#![cfg(target_arch = "x86_64")]

use crate::chain::Chain;
use crate::state::State;
use std::arch::x86_64::*;

/// `k (d^+)^{3/2}` for the overlaps `d` of four contacts (`vmaxpd(d, 0)` is `0` for NaN `d`,
/// as `f64::max`).
#[inline(always)]
pub(super) unsafe fn hertz(k: __m256d, d: __m256d) -> __m256d {
    hertz_clamped(k, _mm256_max_pd(d, _mm256_setzero_pd()))
}

/// [`hertz`] after its `max`: `k d^{3/2}` for overlaps `d >= 0` (the staged sweeps form the
/// clamped overlaps of a chunk an iteration before its forces).
#[inline(always)]
pub(super) unsafe fn hertz_clamped(k: __m256d, d: __m256d) -> __m256d {
    _mm256_mul_pd(k, _mm256_mul_pd(d, _mm256_sqrt_pd(d)))
}

/// The overlaps `d` (positions' differences) of contacts `j..j+4` with the rest overlap added
/// when `PRE`, clamped at zero as [`hertz`] clamps them.
#[inline(always)]
pub(super) unsafe fn clamp_overlap<const PRE: bool>(
    d: __m256d,
    d0: *const f64,
    j: usize,
) -> __m256d {
    let mut d = d;
    if PRE {
        d = _mm256_add_pd(d, _mm256_loadu_pd(d0.add(j)));
    }
    _mm256_max_pd(d, _mm256_setzero_pd())
}

/// `[p_3, f_0, f_1, f_2]`: the contact forces on the left of the chunk's four beads, the
/// first one carried from the previous chunk `p`. Written as an in-lane shuffle across a
/// 128-bit swap (`vperm2f128` + `vshufpd`) rather than a cross-lane `vpermpd` and a blend:
/// fewer uops on the long-latency shuffle unit on AMD Zen 2-4, one cycle less on Intel.
#[inline(always)]
pub(super) unsafe fn shift_in(p: __m256d, f: __m256d) -> __m256d {
    let t = _mm256_permute2f128_pd::<0x21>(p, f); // [p_2, p_3, f_0, f_1]
    _mm256_shuffle_pd::<0b0101>(t, f) // [t_1, f_0, t_3, f_2]
}

/// `[x_1, x_2, x_3, y_0]`: a chunk shifted left by one bead, the last lane from the next
/// chunk `y` (the right-hand neighbours of the chunk's beads).
#[inline(always)]
pub(super) unsafe fn shift_out(x: __m256d, y: __m256d) -> __m256d {
    let t = _mm256_permute2f128_pd::<0x21>(x, y); // [x_2, x_3, y_0, y_1]
    _mm256_shuffle_pd::<0b0101>(x, t) // [x_1, t_0, x_3, t_2]
}

/// The kicked velocities `v + c0 a` (`v` itself unless `K0`) and drifted positions
/// `x + d0 (v + c0 a)` of beads `j..j+4`, computed once per chunk: the chunk's own, then
/// (shifted by one bead) the right-hand partners of the previous chunk.
#[inline(always)]
unsafe fn drift4<const K0: bool>(
    x: *const f64,
    v: *const f64,
    a: *const f64,
    c0: __m256d,
    d0: __m256d,
    j: usize,
) -> (__m256d, __m256d) {
    let mut vh = _mm256_loadu_pd(v.add(j));
    if K0 {
        vh = _mm256_add_pd(vh, _mm256_mul_pd(c0, _mm256_loadu_pd(a.add(j))));
    }
    (
        vh,
        _mm256_add_pd(_mm256_loadu_pd(x.add(j)), _mm256_mul_pd(d0, vh)),
    )
}

/// Lanes 0..3 of the per-contact row `p[j..j+3]` and 0 in lane 3: the last chunk of the
/// chain, whose bead `N - 1` has no contact on its right (the row has `N - 1` entries).
#[inline(always)]
pub(super) unsafe fn load3(p: *const f64, j: usize) -> __m256d {
    _mm256_maskload_pd(p.add(j), _mm256_setr_epi64x(-1, -1, -1, 0))
}

/// Lane 3 of `v`.
#[inline(always)]
pub(super) unsafe fn last(v: __m256d) -> f64 {
    _mm_cvtsd_f64(_mm_unpackhi_pd(
        _mm256_extractf128_pd::<1>(v),
        _mm256_extractf128_pd::<1>(v),
    ))
}

/// The force kernel over beads `0..m` (bit for bit [`super::forces`]' two passes, in one).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn accelerations<const PRE: bool>(
    chain: &Chain,
    x: &[f64],
    a: &mut [f64],
    m: usize,
) {
    let n = chain.len();
    let (mut f_prev, f_right) = super::ends(chain, x, a.len(), m);
    let (xp, ap) = (x.as_ptr(), a.as_mut_ptr());
    let (k, d0, inv_m) = (
        chain.stiffness.as_ptr(),
        chain.rest_overlap.as_ptr(),
        chain.inv_mass.as_ptr(),
    );
    let mut carry = _mm256_set1_pd(f_prev);
    // Chunks whose four beads all have a contact on their right.
    let vend = m.min(n - 1);
    let mut i = 0;
    while i + 4 <= vend {
        let mut dl = _mm256_sub_pd(_mm256_loadu_pd(xp.add(i)), _mm256_loadu_pd(xp.add(i + 1)));
        if PRE {
            dl = _mm256_add_pd(dl, _mm256_loadu_pd(d0.add(i)));
        }
        let f = hertz(_mm256_loadu_pd(k.add(i)), dl);
        let acc = _mm256_mul_pd(
            _mm256_sub_pd(shift_in(carry, f), f),
            _mm256_loadu_pd(inv_m.add(i)),
        );
        _mm256_storeu_pd(ap.add(i), acc);
        carry = f;
        i += 4;
    }
    if m == n && i + 4 == n {
        // The last four beads: three contacts and the right boundary force.
        let xl = _mm256_loadu_pd(xp.add(i));
        let mut dl = _mm256_sub_pd(xl, shift_out(xl, _mm256_setzero_pd()));
        if PRE {
            dl = _mm256_add_pd(dl, load3(d0, i));
        }
        let f = _mm256_blend_pd::<0b1000>(hertz(load3(k, i), dl), _mm256_set1_pd(f_right));
        let acc = _mm256_mul_pd(
            _mm256_sub_pd(shift_in(carry, f), f),
            _mm256_loadu_pd(inv_m.add(i)),
        );
        _mm256_storeu_pd(ap.add(i), acc);
        return;
    }
    if i > 0 {
        f_prev = last(carry);
    }
    while i < m {
        let f = if i + 1 < n {
            let mut d = x[i] - x[i + 1];
            if PRE {
                d += chain.rest_overlap[i];
            }
            let d = d.max(0.0);
            chain.stiffness[i] * (d * d.sqrt())
        } else {
            f_right
        };
        a[i] = (f_prev - f) * chain.inv_mass[i];
        f_prev = f;
        i += 1;
    }
}

/// One velocity-Verlet step over beads `lo..hi` (bit for bit [`super::velocity_verlet::step`]).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn velocity_verlet<const PRE: bool>(
    chain: &Chain,
    h: f64,
    cur: &State,
    next: &mut State,
    lo: usize,
    hi: usize,
) {
    let half_h = 0.5 * h;
    let kd = KickDrift {
        c0: half_h,
        d0: h,
        c1: half_h,
        d1: 0.0,
    };
    kick_drift_kick_drift::<PRE, true, true, false>(chain, kd, cur, next, lo, hi)
}

/// The coefficients of [`kick_drift_kick_drift`]: `K(c0) D(d0)`, forces, `K(c1) D(d1)`.
#[derive(Clone, Copy)]
pub(crate) struct KickDrift {
    pub c0: f64,
    pub d0: f64,
    pub c1: f64,
    pub d1: f64,
}

/// From `cur` into `next` over beads `lo..hi`: `v1 = v + c0 a` (`v` unless `K0`),
/// `x1 = x + d0 v1`, `a' = accelerations(x1)`, `v' = v1 + c1 a'` (`v1` unless `K1`),
/// `x' = x1 + d1 v'` (`x1` unless `D1`). Velocity Verlet is `K(h/2) D(h) F K(h/2)`; the
/// opening `K D` of a splitting step with its first stage is another instance, bit for bit
/// the opening pass followed by [`super::kick_drift::stage`]. Beads outside `lo..hi` of `cur`
/// must be exactly zero when `lo > 0` or `hi < N` (they are not written).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn kick_drift_kick_drift<
    const PRE: bool,
    const K0: bool,
    const K1: bool,
    const D1: bool,
>(
    chain: &Chain,
    kd: KickDrift,
    cur: &State,
    next: &mut State,
    lo: usize,
    hi: usize,
) {
    let n = chain.len();
    let KickDrift {
        c0,
        d0: dr0,
        c1,
        d1,
    } = kd;
    let kick0 = |i: usize| {
        if K0 {
            cur.v[i] + c0 * cur.a[i]
        } else {
            cur.v[i]
        }
    };
    let drift = |i: usize| cur.x[i] + dr0 * kick0(i);
    let (mut f_prev, f_right) = super::ends_drifted::<PRE>(chain, cur, next, lo, hi, drift);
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
    let (c0v, d0v) = (_mm256_set1_pd(c0), _mm256_set1_pd(dr0));
    let (c1v, d1v) = (_mm256_set1_pd(c1), _mm256_set1_pd(d1));
    // Chunk j's accelerations from its forces `f` and the previous chunk's `carry`, then its
    // closing kick and drift from its opening kick `vh` and drift `xl`, stored.
    let close = |j: usize, carry: __m256d, f: __m256d, vh: __m256d, xl: __m256d| {
        let acc = _mm256_mul_pd(
            _mm256_sub_pd(shift_in(carry, f), f),
            _mm256_loadu_pd(inv_m.add(j)),
        );
        let mut vv = vh;
        if K1 {
            vv = _mm256_add_pd(vh, _mm256_mul_pd(c1v, acc));
        }
        let mut xx = xl;
        if D1 {
            xx = _mm256_add_pd(xl, _mm256_mul_pd(d1v, vv));
        }
        _mm256_storeu_pd(xn.add(j), xx);
        _mm256_storeu_pd(an.add(j), acc);
        _mm256_storeu_pd(vn.add(j), vv);
    };
    let mut carry = _mm256_set1_pd(f_prev);
    let vend = hi.min(n - 1);
    let mut i = lo;
    // The half-kicked velocities and drifted positions of a chunk, computed once: the chunk's own,
    // then (shifted by one bead) its left neighbours' right-hand partners. Software-pipelined: the
    // long dependence chain from the loads through the square root to the stores would otherwise
    // fill the out-of-order window (its FP scheduler and registers) with waiting uops before the
    // square-root unit is kept busy, on AMD Zen 3 in particular. Near the ends of the sweep a loop
    // pipelined by one chunk runs (the square roots of chunk i + 4 are issued before the kick and
    // the stores of chunk i).
    //
    // The drifted positions of bead j..j+4 given that bead j + 4 exists; its chunk is whole only
    // if j + 8 <= n, else only its first lane is needed (and formed as the scalar tail does).
    let next_drift = |j: usize| {
        if j + 4 <= n {
            drift4::<K0>(x, v, a, c0v, d0v, j)
        } else {
            (_mm256_setzero_pd(), _mm256_set1_pd(drift(j)))
        }
    };
    // The clamped overlaps of contacts j..j+4 from the chunk's and the next chunk's drifted
    // positions, and the forces from them (`hertz`, in two parts for the staged loop).
    let overlap = |j: usize, xl: __m256d, xl_n: __m256d| {
        clamp_overlap::<PRE>(_mm256_sub_pd(xl, shift_out(xl, xl_n)), d0, j)
    };
    let force = |j: usize, d: __m256d| hertz_clamped(_mm256_loadu_pd(k.add(j)), d);
    let force4 = |j: usize, xl: __m256d, xl_n: __m256d| force(j, overlap(j, xl, xl_n));
    // The steady state, pipelined over four chunks: iteration i drifts chunk i + 16, forms the
    // overlaps of chunk i + 12, the forces of chunk i + 4 and kicks and stores chunk i, each from
    // values an earlier iteration made. No chain within an iteration runs from a load to a store;
    // the longest, the square root's, starts from a ready overlap, so the window holds few waiting
    // uops per chunk in flight. (Pipelined by one chunk, the sweep with its square root replaced by
    // a multiply took longer than the square roots alone take: the window, not an execution unit,
    // was the limit.) The pipeline leaves off up to five chunks before the end, where the one-chunk
    // loop takes over and forms its first chunks again.
    if i + 16 <= vend && i + 20 <= n {
        let (mut vh0, mut x0) = drift4::<K0>(x, v, a, c0v, d0v, i);
        let (mut vh1, mut x1) = drift4::<K0>(x, v, a, c0v, d0v, i + 4);
        let (mut vh2, mut x2) = drift4::<K0>(x, v, a, c0v, d0v, i + 8);
        let (mut vh3, mut x3) = drift4::<K0>(x, v, a, c0v, d0v, i + 12);
        let mut f0 = force(i, overlap(i, x0, x1));
        let mut d1 = overlap(i + 4, x1, x2);
        let mut d2 = overlap(i + 8, x2, x3);
        while i + 16 <= vend && i + 20 <= n {
            let (vh4, x4) = drift4::<K0>(x, v, a, c0v, d0v, i + 16);
            let d3 = overlap(i + 12, x3, x4);
            let f1 = force(i + 4, d1);
            close(i, carry, f0, vh0, x0);
            carry = f0;
            i += 4;
            (vh0, x0, f0) = (vh1, x1, f1);
            (vh1, x1, d1) = (vh2, x2, d2);
            (vh2, x2, d2) = (vh3, x3, d3);
            (vh3, x3) = (vh4, x4);
        }
    }
    if i + 4 <= vend {
        let (mut vh, mut xl) = drift4::<K0>(x, v, a, c0v, d0v, i);
        let (mut vh_n, mut xl_n) = next_drift(i + 4);
        let mut f = force4(i, xl, xl_n);
        loop {
            let more = i + 8 <= vend;
            let (mut vh_nn, mut xl_nn, mut f_n) = (vh_n, xl_n, f);
            if more {
                (vh_nn, xl_nn) = next_drift(i + 8);
                f_n = force4(i + 4, xl_n, xl_nn);
            }
            close(i, carry, f, vh, xl);
            carry = f;
            i += 4;
            if !more {
                break;
            }
            (vh, xl, f) = (vh_n, xl_n, f_n);
            (vh_n, xl_n) = (vh_nn, xl_nn);
        }
        // carry's lane 3 is the last force of the last chunk.
        f_prev = last(carry);
    }
    if hi == n && i + 4 == n {
        // The last four beads: three contacts and the right boundary force.
        let (vh, xl) = drift4::<K0>(x, v, a, c0v, d0v, i);
        let mut d = _mm256_sub_pd(xl, shift_out(xl, _mm256_setzero_pd()));
        if PRE {
            d = _mm256_add_pd(d, load3(d0, i));
        }
        let f = _mm256_blend_pd::<0b1000>(hertz(load3(k, i), d), _mm256_set1_pd(f_right));
        close(i, _mm256_set1_pd(f_prev), f, vh, xl);
        return;
    }
    while i < hi {
        let xi = drift(i);
        let f = if i + 1 < n {
            let mut d = xi - drift(i + 1);
            if PRE {
                d += chain.rest_overlap[i];
            }
            let d = d.max(0.0);
            chain.stiffness[i] * (d * d.sqrt())
        } else {
            f_right
        };
        let acc = (f_prev - f) * chain.inv_mass[i];
        let mut vi = kick0(i);
        if K1 {
            vi += c1 * acc;
        }
        next.x[i] = if D1 { xi + d1 * vi } else { xi };
        next.a[i] = acc;
        next.v[i] = vi;
        f_prev = f;
        i += 1;
    }
}

/// One in-place kick-drift stage over beads `0..hi` (bit for bit [`super::kick_drift::stage`]).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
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
    let (mut f_prev, f_right) = super::ends(chain, &s.x, s.a.len(), hi);
    let (x, v, a) = (s.x.as_mut_ptr(), s.v.as_mut_ptr(), s.a.as_mut_ptr());
    let (k, d0, inv_m) = (
        chain.stiffness.as_ptr(),
        chain.rest_overlap.as_ptr(),
        chain.inv_mass.as_ptr(),
    );
    let (kick, drift) = (c != 0.0, d != 0.0);
    let cv = _mm256_set1_pd(c);
    let dv = _mm256_set1_pd(d);
    let mut carry = _mm256_set1_pd(f_prev);
    // The clamped overlaps of contacts j..j+4 (positions before this stage's drift), and the
    // forces from them (`hertz`, in two parts for the staged loop).
    let overlap = |j: usize| {
        let d = _mm256_sub_pd(_mm256_loadu_pd(x.add(j)), _mm256_loadu_pd(x.add(j + 1)));
        clamp_overlap::<PRE>(d, d0, j)
    };
    let force = |j: usize, d: __m256d| hertz_clamped(_mm256_loadu_pd(k.add(j)), d);
    // Chunk j's accelerations from its forces `f` and the previous chunk's `carry`, stored,
    // and its kick and drift (`xl`: its positions before the drift) made.
    let kick_drift4 = |j: usize, carry: __m256d, f: __m256d, xl: __m256d| {
        let acc = _mm256_mul_pd(
            _mm256_sub_pd(shift_in(carry, f), f),
            _mm256_loadu_pd(inv_m.add(j)),
        );
        _mm256_storeu_pd(a.add(j), acc);
        if kick || drift {
            let mut vi = _mm256_loadu_pd(v.add(j));
            if kick {
                vi = _mm256_add_pd(vi, _mm256_mul_pd(cv, acc));
                _mm256_storeu_pd(v.add(j), vi);
            }
            if drift {
                _mm256_storeu_pd(x.add(j), _mm256_add_pd(xl, _mm256_mul_pd(dv, vi)));
            }
        }
    };
    let vend = hi.min(n - 1);
    let mut i = 0;
    // Pipelined as the velocity-Verlet sweep is: iteration i forms the overlaps of chunk i + 8, the
    // forces of chunk i + 4 and kicks and drifts chunk i. The overlaps read positions before this
    // stage drifts them (chunk i + 8 is drifted two iterations later), so the in-place update reads
    // what the loop below reads.
    if i + 12 <= vend {
        let mut f0 = force(i, overlap(i));
        let mut d1 = overlap(i + 4);
        while i + 12 <= vend {
            let d2 = overlap(i + 8);
            let f1 = force(i + 4, d1);
            kick_drift4(i, carry, f0, _mm256_loadu_pd(x.add(i)));
            carry = f0;
            i += 4;
            (f0, d1) = (f1, d2);
        }
    }
    while i + 4 <= vend {
        let f = force(i, overlap(i));
        kick_drift4(i, carry, f, _mm256_loadu_pd(x.add(i)));
        carry = f;
        i += 4;
    }
    if i > 0 {
        f_prev = last(carry);
    }
    while i < hi {
        let f = if i + 1 < n {
            let mut dl = s.x[i] - s.x[i + 1];
            if PRE {
                dl += chain.rest_overlap[i];
            }
            let dl = dl.max(0.0);
            chain.stiffness[i] * (dl * dl.sqrt())
        } else {
            f_right
        };
        let acc = (f_prev - f) * chain.inv_mass[i];
        s.a[i] = acc;
        if kick {
            s.v[i] += c * acc;
        }
        if drift {
            s.x[i] += d * s.v[i];
        }
        f_prev = f;
        i += 1;
    }
}
