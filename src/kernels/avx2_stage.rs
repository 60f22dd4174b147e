//! The one-pass Runge-Kutta stage of [`super::stage`] at AVX2 width (four beads per chunk),
//! also used at the AVX-512 level: the sweep is bound by the rows it streams, not by its
//! arithmetic. Same operations and order as the passes, so the same bits.

#![cfg(target_arch = "x86_64")]

use super::avx2::{clamp_overlap, hertz, hertz_clamped, last, load3, shift_in, shift_out};
use super::stage::{StageOut, Sum, MAX_INNER, MAX_TERMS};
use crate::chain::law::Hertz;
use crate::chain::Chain;
use std::arch::x86_64::*;

/// A [`Sum`] as raw row pointers and broadcast weights.
struct Lanes {
    first: *const f64,
    base: *const f64,
    w: [__m256d; MAX_TERMS],
    rows: [*const f64; MAX_TERMS],
    iw: [__m256d; MAX_INNER],
    irows: [*const f64; MAX_INNER],
}

impl Lanes {
    /// No sum: the velocity lanes of a stage that stores no `v'` (never read).
    #[inline(always)]
    unsafe fn empty() -> Self {
        Lanes {
            first: std::ptr::null(),
            base: std::ptr::null(),
            w: [_mm256_setzero_pd(); MAX_TERMS],
            rows: [std::ptr::null(); MAX_TERMS],
            iw: [_mm256_setzero_pd(); MAX_INNER],
            irows: [std::ptr::null(); MAX_INNER],
        }
    }

    #[inline(always)]
    unsafe fn new(s: &Sum) -> Self {
        let mut l = Lanes {
            first: s.first.as_ptr(),
            base: s.base.map_or(std::ptr::null(), |b| b.as_ptr()),
            ..Lanes::empty()
        };
        for (t, &(w, row, _)) in s.terms[..s.len].iter().enumerate() {
            l.w[t] = _mm256_set1_pd(w);
            l.rows[t] = row.as_ptr();
        }
        for (u, &(w, row)) in s.inner[..s.inner_len].iter().enumerate() {
            l.iw[u] = _mm256_set1_pd(w);
            l.irows[u] = row.as_ptr();
        }
        l
    }

    /// The sum over beads `j..j+4` ([`Sum::at`]'s operations, lane by lane), for a sum of
    /// `NT` terms whose nested terms have one inner term each where `MASK` has a bit: a
    /// straight line of operations (loops over a sum's terms cost twice the sweep). With it,
    /// the rows it loaded: the row of term 0 (plain sums) or the base row (nested sums), and
    /// term t's row (plain sums) or its inner row (nested sums, where `MASK` has bit t; zero
    /// elsewhere).
    #[inline(always)]
    unsafe fn at4_rows<const NESTED: bool, const NT: usize, const MASK: u32>(
        &self,
        j: usize,
    ) -> (__m256d, __m256d, [__m256d; NT]) {
        let mut loaded = [_mm256_setzero_pd(); NT];
        let mut acc = _mm256_loadu_pd(self.first.add(j));
        if NESTED {
            let base = _mm256_loadu_pd(self.base.add(j));
            let mut u = 0;
            for (t, l) in loaded.iter_mut().enumerate() {
                let mut s = base;
                if (MASK >> t) & 1 == 1 {
                    let r = _mm256_loadu_pd(self.irows[u].add(j));
                    *l = r;
                    s = _mm256_add_pd(s, _mm256_mul_pd(self.iw[u], r));
                    u += 1;
                }
                acc = _mm256_add_pd(acc, _mm256_mul_pd(self.w[t], s));
            }
            (acc, base, loaded)
        } else {
            for (t, l) in loaded.iter_mut().enumerate() {
                let r = _mm256_loadu_pd(self.rows[t].add(j));
                *l = r;
                acc = _mm256_add_pd(acc, _mm256_mul_pd(self.w[t], r));
            }
            let first = loaded.first().copied().unwrap_or(_mm256_setzero_pd());
            (acc, first, loaded)
        }
    }

    /// The plain sum of `NV` terms over beads `j..j+4`, taking its first row from
    /// `shared_first` and term t's row from `shared[t + 1]` (rows another sum has loaded,
    /// [`Self::at4_rows`]) where `SHARE` says they are the same rows ([`shares_rows`]).
    #[inline(always)]
    unsafe fn at4_sharing<const NV: usize, const SHARE: bool, const NT: usize>(
        &self,
        j: usize,
        shared_first: __m256d,
        shared: &[__m256d; NT],
    ) -> __m256d {
        let mut acc = if SHARE {
            shared_first
        } else {
            _mm256_loadu_pd(self.first.add(j))
        };
        for t in 0..NV {
            let r = if SHARE && t + 1 < NT {
                shared[t + 1]
            } else {
                _mm256_loadu_pd(self.rows[t].add(j))
            };
            acc = _mm256_add_pd(acc, _mm256_mul_pd(self.w[t], r));
        }
        acc
    }
}

/// True when the velocity sum `vs` starts from the row of the position sum `xs`'s term 0 (its
/// base row when nested), and its term t reads the row that term t + 1 of `xs` reads (its row,
/// or its inner row when nested), for every t with t + 1 < `xs.len`: as a step end's `x'` and
/// `v'` both read `v` and the stage accelerations. The sweep then loads each such row once for
/// both sums.
fn shares_rows(xs: &Sum, vs: &Sum) -> bool {
    let first = match xs.base {
        Some(b) => b.as_ptr(),
        None if xs.len > 0 => xs.terms[0].1.as_ptr(),
        None => return false,
    };
    if vs.first.as_ptr() != first {
        return false;
    }
    let mut inner = 0;
    let mut xrows = [std::ptr::null(); MAX_TERMS];
    for (t, row) in xrows.iter_mut().enumerate().take(xs.len) {
        let n_inner = xs.inner_of(t).len();
        *row = match xs.base {
            None => xs.terms[t].1.as_ptr(),
            Some(_) if n_inner == 1 => xs.inner[inner].1.as_ptr(),
            Some(_) => std::ptr::null(),
        };
        inner += n_inner;
    }
    (0..vs.len)
        .filter(|t| t + 1 < xs.len)
        .all(|t| !xrows[t + 1].is_null() && vs.terms[t].1.as_ptr() == xrows[t + 1])
}

/// [`Chain::stage`] (`NESTED`: `xs` is a nested sum), bit for bit the passes: the sum into a
/// row, then [`super::avx2::accelerations`] on it. `NT`, `MASK`: the shape of `xs` (see
/// [`Lanes::at4_rows`]), `NV`: the number of terms of the velocity sum (0: none).
///
/// # Safety
/// The CPU must support AVX2; the shapes are those [`Chain::stage`] checks.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn stage<
    const PRE: bool,
    const NESTED: bool,
    const NT: usize,
    const MASK: u32,
    const NV: usize,
>(
    chain: &Chain,
    xs: &Sum,
    out: StageOut,
    a: &mut [f64],
    m: usize,
) {
    if NV > 0 && out.v.as_ref().is_some_and(|(vs, _)| shares_rows(xs, vs)) {
        stage_sharing::<PRE, NESTED, NT, MASK, NV, true>(chain, xs, out, a, m)
    } else {
        stage_sharing::<PRE, NESTED, NT, MASK, NV, false>(chain, xs, out, a, m)
    }
}

/// [`stage`], the velocity sum's rows taken from the position sum's loads when `SHARE`.
///
/// # Safety
/// As [`stage`]; `SHARE` only when [`shares_rows`].
#[target_feature(enable = "avx2")]
unsafe fn stage_sharing<
    const PRE: bool,
    const NESTED: bool,
    const NT: usize,
    const MASK: u32,
    const NV: usize,
    const SHARE: bool,
>(
    chain: &Chain,
    xs: &Sum,
    out: StageOut,
    a: &mut [f64],
    m: usize,
) {
    let n = chain.len();
    assert!(chain.stiffness.len() + 1 >= n && chain.rest_overlap.len() + 1 >= n);
    assert!(chain.inv_mass.len() >= n && a.len() >= m);
    let StageOut {
        x,
        store_x,
        sum_past_m,
        v,
    } = out;
    let lx = Lanes::new(xs);
    let (vs, vl, vp) = match v {
        Some((s, row)) => (Some(s), Lanes::new(s), row.as_mut_ptr()),
        None => (None, Lanes::empty(), std::ptr::null_mut()),
    };
    let (xp, ap) = (x.as_mut_ptr(), a.as_mut_ptr());
    let (k, d0, inv_m) = (
        chain.stiffness.as_ptr(),
        chain.rest_overlap.as_ptr(),
        chain.inv_mass.as_ptr(),
    );
    // The boundary forces from the stage positions, as the force kernel takes them.
    let mut f_prev = chain.left_boundary_force(Hertz, xs.at(0));
    let f_right = if m == n {
        chain.right_boundary_force(Hertz, xs.at(n - 1))
    } else {
        0.0
    };
    // Bead m, the right-hand partner of the last contact swept, when m < N.
    let x_m = if m == n {
        0.0
    } else if sum_past_m {
        xs.at(m)
    } else {
        *xp.add(m)
    };
    let sweep = Sweep::<PRE, NESTED, NT, MASK, NV, SHARE> {
        xs,
        lx,
        xp,
        ap,
        k,
        d0,
        inv_m,
        m,
        x_m,
        store_x,
        vl,
        vp,
    };
    let vend = m.min(n - 1);
    let mut i = 0;
    // The steady state, pipelined over four chunks as the velocity-Verlet sweep: iteration i
    // sums the positions of chunk i + 16, forms the overlaps of chunk i + 12, the forces of
    // chunk i + 4 and the accelerations of chunk i, each from values an earlier iteration
    // made. It leaves off up to five chunks before the end, where the loop below takes over
    // from its first two chunks.
    let mut seed = None;
    if i + 16 <= vend && i + 20 <= m {
        let mut carry = _mm256_set1_pd(f_prev);
        let mut x0 = sweep.sum4(i);
        let mut x1 = sweep.sum4(i + 4);
        let mut x2 = sweep.sum4(i + 8);
        let mut x3 = sweep.sum4(i + 12);
        let mut f0 = sweep.force_of(i, sweep.overlap4(i, x0, x1));
        let mut d1 = sweep.overlap4(i + 4, x1, x2);
        let mut d2 = sweep.overlap4(i + 8, x2, x3);
        while i + 16 <= vend && i + 20 <= m {
            let x4 = sweep.sum4(i + 16);
            let d3 = sweep.overlap4(i + 12, x3, x4);
            let f1 = sweep.force_of(i + 4, d1);
            sweep.finish(i, carry, f0, x0);
            carry = f0;
            i += 4;
            (x0, f0) = (x1, f1);
            (x1, d1) = (x2, d2);
            (x2, d2) = (x3, d3);
            x3 = x4;
        }
        f_prev = last(carry);
        // The loop ran: i + 12 <= vend, and chunk i + 4 is whole (as `ahead` would form it).
        seed = Some((x0, x1, f0));
    }
    if i + 4 <= vend {
        // Software-pipelined by one chunk, as the velocity-Verlet sweep: the next chunk's
        // positions and square roots are issued before this chunk's differences and stores.
        let mut carry = _mm256_set1_pd(f_prev);
        let (mut xl, mut xn, mut f) = seed.unwrap_or_else(|| {
            let (xl, xn) = (sweep.sum4(i), sweep.ahead(i + 4));
            (xl, xn, sweep.force4(i, xl, xn))
        });
        loop {
            let more = i + 8 <= vend;
            let (mut xnn, mut f_n) = (xn, f);
            if more {
                // i + 8 <= vend <= m: chunk i + 4 is whole, and so was `xn`.
                xnn = sweep.ahead(i + 8);
                f_n = sweep.force4(i + 4, xn, xnn);
            }
            sweep.finish(i, carry, f, xl);
            carry = f;
            i += 4;
            if !more {
                break;
            }
            (xl, xn, f) = (xn, xnn, f_n);
        }
        f_prev = last(carry);
    }
    if m == n && i + 4 == n {
        // The last four beads: three contacts and the right boundary force.
        let xl = sweep.sum4(i);
        let mut d = _mm256_sub_pd(xl, shift_out(xl, _mm256_setzero_pd()));
        if PRE {
            d = _mm256_add_pd(d, load3(d0, i));
        }
        let f = _mm256_blend_pd::<0b1000>(hertz(load3(k, i), d), _mm256_set1_pd(f_right));
        sweep.finish(i, _mm256_set1_pd(f_prev), f, xl);
        return;
    }
    while i < m {
        let xi = xs.at(i);
        let f = if i + 1 < n {
            let xr = if i + 1 < m { xs.at(i + 1) } else { x_m };
            let mut d = xi - xr;
            if PRE {
                d += chain.rest_overlap[i];
            }
            let d = d.max(0.0);
            chain.stiffness[i] * (d * d.sqrt())
        } else {
            f_right
        };
        if store_x {
            *xp.add(i) = xi;
        }
        if let Some(s) = vs {
            *vp.add(i) = s.at(i);
        }
        *ap.add(i) = (f_prev - f) * chain.inv_mass[i];
        f_prev = f;
        i += 1;
    }
}

/// What the sweep of [`stage`] reads and writes, with its per-chunk steps (functions rather
/// than closures, so that they are inlined into the AVX2 code).
struct Sweep<
    'a,
    const PRE: bool,
    const NESTED: bool,
    const NT: usize,
    const MASK: u32,
    const NV: usize,
    const SHARE: bool,
> {
    xs: &'a Sum<'a>,
    lx: Lanes,
    xp: *mut f64,
    ap: *mut f64,
    k: *const f64,
    d0: *const f64,
    inv_m: *const f64,
    m: usize,
    x_m: f64,
    store_x: bool,
    /// The velocity sum (`NV > 0`), stored into `vp`.
    vl: Lanes,
    vp: *mut f64,
}

impl<
        const PRE: bool,
        const NESTED: bool,
        const NT: usize,
        const MASK: u32,
        const NV: usize,
        const SHARE: bool,
    > Sweep<'_, PRE, NESTED, NT, MASK, NV, SHARE>
{
    /// The positions of beads j..j+4 (a whole chunk in 0..m), and the velocity sum there
    /// stored: it does not depend on the stage's forces, so it is formed with the positions
    /// from the rows they load (`SHARE`) rather than a chunk's forces later.
    #[inline(always)]
    unsafe fn sum4(&self, j: usize) -> __m256d {
        let (xl, first, loaded) = self.lx.at4_rows::<NESTED, NT, MASK>(j);
        if NV > 0 {
            let vv = self.vl.at4_sharing::<NV, SHARE, NT>(j, first, &loaded);
            _mm256_storeu_pd(self.vp.add(j), vv);
        }
        xl
    }

    /// The positions of beads j..j+4 given that bead j exists: whole when the chunk lies in
    /// 0..m, else only lane 0 is used (bead m, when m < N, is `x_m`).
    #[inline(always)]
    unsafe fn ahead(&self, j: usize) -> __m256d {
        if j + 4 <= self.m {
            self.sum4(j)
        } else if j < self.m {
            _mm256_set1_pd(self.xs.at(j))
        } else {
            _mm256_set1_pd(self.x_m)
        }
    }

    /// The forces of contacts j..j+4 from the positions of the chunk and of the next.
    #[inline(always)]
    unsafe fn force4(&self, j: usize, xl: __m256d, xr: __m256d) -> __m256d {
        self.force_of(j, self.overlap4(j, xl, xr))
    }

    /// [`Self::force4`] in two parts, for the pipelined sweep: the clamped overlaps, ...
    #[inline(always)]
    unsafe fn overlap4(&self, j: usize, xl: __m256d, xr: __m256d) -> __m256d {
        clamp_overlap::<PRE>(_mm256_sub_pd(xl, shift_out(xl, xr)), self.d0, j)
    }

    /// ... and the forces from them.
    #[inline(always)]
    unsafe fn force_of(&self, j: usize, d: __m256d) -> __m256d {
        hertz_clamped(_mm256_loadu_pd(self.k.add(j)), d)
    }

    /// Chunk j's accelerations from its forces `f` and the previous chunk's `carry`, stored,
    /// and its positions `xl` when they are stored (the step end's `x'`; its `v'` went out
    /// with [`Self::sum4`]).
    #[inline(always)]
    unsafe fn finish(&self, j: usize, carry: __m256d, f: __m256d, xl: __m256d) {
        let acc = _mm256_mul_pd(
            _mm256_sub_pd(shift_in(carry, f), f),
            _mm256_loadu_pd(self.inv_m.add(j)),
        );
        if self.store_x {
            _mm256_storeu_pd(self.xp.add(j), xl);
        }
        _mm256_storeu_pd(self.ap.add(j), acc);
    }
}
