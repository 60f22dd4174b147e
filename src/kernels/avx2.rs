//! The velocity-Verlet and kick-drift kernels of [`super::avx512`] at AVX2 width (four beads
//! per chunk), for
//! CPUs without AVX-512 and for those on which 256-bit code runs faster. Same operations, same
//! bits (tests/bitwise_simd.rs).

#![cfg(target_arch = "x86_64")]

use crate::chain::Chain;
use crate::state::State;
use std::arch::x86_64::*;

/// `k (d^+)^{3/2}` for the overlaps `d` of four contacts (`vmaxpd(d, 0)` is `0` for NaN `d`,
/// as `f64::max`).
#[inline(always)]
unsafe fn hertz(k: __m256d, d: __m256d) -> __m256d {
    let d = _mm256_max_pd(d, _mm256_setzero_pd());
    _mm256_mul_pd(k, _mm256_mul_pd(d, _mm256_sqrt_pd(d)))
}

/// `[f_3, f_0, f_1, f_2]`: rotated so that lanes 1..3 hold the left-hand forces of beads
/// 1..3 of the chunk, and lane 0 the previous chunk's last force once blended in.
#[inline(always)]
unsafe fn rotate(f: __m256d) -> __m256d {
    _mm256_permute4x64_pd::<0b10_01_00_11>(f)
}

/// One velocity-Verlet step over beads `0..hi` (bit for bit [`super::velocity_verlet::step`]).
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
    let n = chain.len();
    let (mut f_prev, f_right) = super::vv_ends::<PRE>(chain, h, cur, next, lo, hi);
    let half_h = 0.5 * h;
    let drift = |i: usize| cur.x[i] + h * (cur.v[i] + half_h * cur.a[i]);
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
    let hv = _mm256_set1_pd(h);
    let hh = _mm256_set1_pd(half_h);
    let mut prev_rot = _mm256_set1_pd(f_prev);
    let vend = hi.min(n - 1);
    let mut i = lo;
    while i + 4 <= vend {
        let vh = _mm256_add_pd(
            _mm256_loadu_pd(v.add(i)),
            _mm256_mul_pd(hh, _mm256_loadu_pd(a.add(i))),
        );
        let xl = _mm256_add_pd(_mm256_loadu_pd(x.add(i)), _mm256_mul_pd(hv, vh));
        let vh1 = _mm256_add_pd(
            _mm256_loadu_pd(v.add(i + 1)),
            _mm256_mul_pd(hh, _mm256_loadu_pd(a.add(i + 1))),
        );
        let xr = _mm256_add_pd(_mm256_loadu_pd(x.add(i + 1)), _mm256_mul_pd(hv, vh1));
        let mut d = _mm256_sub_pd(xl, xr);
        if PRE {
            d = _mm256_add_pd(d, _mm256_loadu_pd(d0.add(i)));
        }
        let f = hertz(_mm256_loadu_pd(k.add(i)), d);
        let rot = rotate(f);
        let fl = _mm256_blend_pd::<0b0001>(rot, prev_rot);
        let acc = _mm256_mul_pd(_mm256_sub_pd(fl, f), _mm256_loadu_pd(inv_m.add(i)));
        _mm256_storeu_pd(xn.add(i), xl);
        _mm256_storeu_pd(an.add(i), acc);
        _mm256_storeu_pd(vn.add(i), _mm256_add_pd(vh, _mm256_mul_pd(hh, acc)));
        prev_rot = rot;
        i += 4;
    }
    if i > lo {
        // prev_rot's lane 0 is the last force of the last chunk.
        f_prev = _mm256_cvtsd_f64(prev_rot);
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
        next.x[i] = xi;
        next.a[i] = acc;
        next.v[i] = (cur.v[i] + half_h * cur.a[i]) + half_h * acc;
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
    let mut prev_rot = _mm256_set1_pd(f_prev);
    let vend = hi.min(n - 1);
    let mut i = 0;
    while i + 4 <= vend {
        let xl = _mm256_loadu_pd(x.add(i));
        let mut dl = _mm256_sub_pd(xl, _mm256_loadu_pd(x.add(i + 1)));
        if PRE {
            dl = _mm256_add_pd(dl, _mm256_loadu_pd(d0.add(i)));
        }
        let f = hertz(_mm256_loadu_pd(k.add(i)), dl);
        let rot = rotate(f);
        let fl = _mm256_blend_pd::<0b0001>(rot, prev_rot);
        let acc = _mm256_mul_pd(_mm256_sub_pd(fl, f), _mm256_loadu_pd(inv_m.add(i)));
        _mm256_storeu_pd(a.add(i), acc);
        if kick || drift {
            let mut vi = _mm256_loadu_pd(v.add(i));
            if kick {
                vi = _mm256_add_pd(vi, _mm256_mul_pd(cv, acc));
                _mm256_storeu_pd(v.add(i), vi);
            }
            if drift {
                _mm256_storeu_pd(x.add(i), _mm256_add_pd(xl, _mm256_mul_pd(dv, vi)));
            }
        }
        prev_rot = rot;
        i += 4;
    }
    if i > 0 {
        f_prev = _mm256_cvtsd_f64(prev_rot);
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
