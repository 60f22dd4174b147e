//! The per-bead sweeps of the engine, compiled for the widest SIMD level: stage positions,
//! the error norm's sum of squares, the dense-output point and the sub-step estimate. Each
//! performs the same operations per bead, in the same order, as one pass per stage would, at
//! every SIMD level (tests/bitwise_adaptive_levels.rs compares the levels).
//!
//! # Straight-line sums
//!
//! The stage positions and the error norm first reduce a sum `sum_k w_k F_k` over the stage
//! rows to its [`Terms`] (the stages with a non-zero weight, in stage order), and the sweep is
//! compiled for each number of terms ([`by_len!`]): the loop over the terms is unrolled and
//! each bead is one straight line of loads, multiplies and adds. With the loop over the terms
//! inside the bead loop (a zero test and a reloaded row per term) these sweeps ran 1.35-1.6x
//! slower on 200-bead rows. The dense output keeps that form: its three sums per stage fill
//! the registers, and an unrolled line of twelve stages (DOP853) was not vectorised.

// The per-bead loops index several arrays of one length at once; plain indices keep them
// readable and vectorise as well as zips.
#![allow(clippy::needless_range_loop)]

use super::NystromPair;
use crate::kernels::stage::{self, Sum};

/// Calls `f::<K>(args)` (or `f::<K, EXTRA>(args)`) with `K` the number of terms, so that each
/// count has its own straight-line sweep (module docs).
macro_rules! by_len {
    ($len:expr, $f:ident($($arg:expr),*)) => {
        match $len {
            0 => $f::<0>($($arg),*),
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            8 => $f::<8>($($arg),*),
            9 => $f::<9>($($arg),*),
            10 => $f::<10>($($arg),*),
            11 => $f::<11>($($arg),*),
            12 => $f::<12>($($arg),*),
            13 => $f::<13>($($arg),*),
            14 => $f::<14>($($arg),*),
            15 => $f::<15>($($arg),*),
            16 => $f::<16>($($arg),*),
            _ => unreachable!("a sum has at most MAX_STAGES terms"),
        }
    };
    ($len:expr, $f:ident::<K, $extra:tt>($($arg:expr),*)) => {
        match $len {
            0 => $f::<0, $extra>($($arg),*),
            1 => $f::<1, $extra>($($arg),*),
            2 => $f::<2, $extra>($($arg),*),
            3 => $f::<3, $extra>($($arg),*),
            4 => $f::<4, $extra>($($arg),*),
            5 => $f::<5, $extra>($($arg),*),
            6 => $f::<6, $extra>($($arg),*),
            7 => $f::<7, $extra>($($arg),*),
            8 => $f::<8, $extra>($($arg),*),
            9 => $f::<9, $extra>($($arg),*),
            10 => $f::<10, $extra>($($arg),*),
            11 => $f::<11, $extra>($($arg),*),
            12 => $f::<12, $extra>($($arg),*),
            13 => $f::<13, $extra>($($arg),*),
            14 => $f::<14, $extra>($($arg),*),
            15 => $f::<15, $extra>($($arg),*),
            16 => $f::<16, $extra>($($arg),*),
            _ => unreachable!("a sum has at most MAX_STAGES terms"),
        }
    };
}

/// `out = x0 + ch v0 + h2 sum_k w_k F_k` over the stages `k < w.len()` held in `fs`
/// (stage-major, `n` per stage), for beads `0..out.len()`: `(x0 + ch v0) + h2 w_0 F_0`, then
/// `+ h2 w_k F_k` for every non-zero `h2 w_k`.
#[allow(clippy::too_many_arguments)]
pub(super) fn positions(
    x0: &[f64],
    v0: &[f64],
    fs: &[f64],
    n: usize,
    w: &[f64],
    ch: f64,
    h2: f64,
    out: &mut [f64],
) {
    let b = out.len();
    let mut ws = [0.0f64; MAX_STAGES];
    for (d, &wk) in ws.iter_mut().zip(w) {
        *d = h2 * wk;
    }
    let t = Terms::new(fs, n, b, &ws[..w.len()], true);
    let (x0, v0) = (&x0[..b], &v0[..b]);
    by_len!(t.len, line_at::<K, true>((x0, v0, ch), &t, out))
}

/// The non-zero terms `w_k F_k` of a sum over stage rows, in stage order: which stages, and
/// their weights. Marking them in a bit mask is all [`Terms::new`] does; the sweep compiled
/// for that count picks the rows ([`Terms::fixed`]), so a call costs a few compares, not
/// arrays of slices.
pub(super) struct Terms<'a> {
    fs: &'a [f64],
    n: usize,
    b: usize,
    w: &'a [f64],
    len: usize,
    /// Bit `k` set when stage `k` is a term.
    mask: u32,
}

impl<'a> Terms<'a> {
    /// The terms of `sum_k w_k F_k[..b]` over the stages `k < w.len()` in `fs` (stage-major,
    /// `n` per stage) with `w_k != 0`; with `keep_first`, stage 0's term whatever its weight.
    pub(super) fn new(fs: &'a [f64], n: usize, b: usize, w: &'a [f64], keep_first: bool) -> Self {
        let mut t = Terms {
            fs,
            n,
            b,
            w,
            len: 0,
            mask: 0,
        };
        for (k, &wk) in w.iter().enumerate() {
            if wk != 0.0 || (k == 0 && keep_first) {
                t.mask |= 1 << k;
            }
        }
        t.len = t.mask.count_ones() as usize;
        t
    }

    /// The stages of the terms, in order.
    fn stages(&self) -> impl Iterator<Item = usize> + '_ {
        // The set bits, lowest first: a sweep's set-up visits its terms only.
        let mut mask = self.mask;
        std::iter::from_fn(move || {
            (mask != 0).then(|| {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                k
            })
        })
    }

    /// These terms over the stages of both sums: the other sum's stages join with weight 0
    /// (an exact zero added, so the sum keeps its bits), and one sweep can form both.
    pub(super) fn with_stages_of(&self, other: &Terms) -> Self {
        let mask = self.mask | other.mask;
        Terms {
            mask,
            len: mask.count_ones() as usize,
            ..*self
        }
    }

    /// The weights of `other` (a sum over the same rows) at these terms' `K == self.len`
    /// stages, 0 where it has no term.
    #[inline(always)]
    fn weights_of<const K: usize>(&self, other: &Terms) -> [f64; K] {
        debug_assert_eq!(K, self.len);
        let mut ws = [0.0; K];
        for (m, k) in self.stages().take(K).enumerate() {
            if other.mask >> k & 1 == 1 {
                ws[m] = other.w[k];
            }
        }
        ws
    }

    /// The `K == self.len` terms' rows, each cut to the sweep's beads (so that its indices
    /// need no checks), and weights.
    #[inline(always)]
    fn fixed<const K: usize>(&self) -> ([&'a [f64]; K], [f64; K]) {
        debug_assert_eq!(K, self.len);
        let (mut rows, mut ws) = ([&self.fs[..0]; K], [0.0; K]);
        for (m, k) in self.stages().take(K).enumerate() {
            rows[m] = &self.fs[k * self.n..k * self.n + self.b];
            ws[m] = self.w.get(k).copied().unwrap_or(0.0);
        }
        (rows, ws)
    }
}

/// `y + w_0 F_0[j] + w_1 F_1[j] + ...` over `K` terms, added in order.
#[inline(always)]
fn term_sum<const K: usize>(mut y: f64, (rows, w): (&[&[f64]; K], &[f64; K]), j: usize) -> f64 {
    for k in 0..K {
        y += w[k] * rows[k][j];
    }
    y
}

/// Where a step-end sum starts at bead `j`: `y0_j + ch c0_j` for positions (`POS`), else
/// `y0_j`.
#[inline(always)]
fn start<const POS: bool>((y0, c0, ch): (&[f64], &[f64], f64), j: usize) -> f64 {
    if POS {
        y0[j] + ch * c0[j]
    } else {
        y0[j]
    }
}

/// [`line_k`] at the SIMD level. The level is dispatched per count of terms so that what the
/// dispatch compiles for the level is one call, which is always inlined into it (a body with
/// every count's sweep was not, and ran at the baseline level).
fn line_at<const K: usize, const POS: bool>(
    starts: (&[f64], &[f64], f64),
    t: &Terms,
    out: &mut [f64],
) {
    crate::dispatch!(crate::simd::level(), line_k::<K, POS>(starts, t, out))
}

/// `out = s + w_0 F_0 + ...` over the `K` terms, `s` the [`start`]: the positions
/// `(x0 + ch v0) + ...` (`POS`, the first term stage 0's) or `v0 + ...`.
#[inline(always)]
fn line_k<const K: usize, const POS: bool>(
    (y0, c0, ch): (&[f64], &[f64], f64),
    t: &Terms,
    out: &mut [f64],
) {
    let b = out.len();
    let (rows, w) = t.fixed::<K>();
    let starts = (&y0[..b], &c0[..b], ch);
    for j in 0..b {
        out[j] = term_sum(start::<POS>(starts, j), (&rows, &w), j);
    }
}

/// [`sumsq_k`] at the SIMD level (see [`line_at`]).
fn sumsq_at<const K: usize>(acc: &mut SumSq, ys: (&[f64], &[f64]), t: &Terms, tol: (f64, f64)) {
    crate::dispatch!(crate::simd::level(), sumsq_k::<K>(acc, ys, t, tol))
}

/// `(e_j / (atol + rtol max(|y0_j|, |y1_j|)))^2`, the weighted square of an error component.
#[inline(always)]
fn scaled_square(e: f64, y0: f64, y1: f64, (atol, rtol): (f64, f64)) -> f64 {
    // `f64::max`'s NaN rule costs a compare and a blend per vector; this select is one `max`
    // instruction and agrees with it unless the step's end is NaN (then the start's scale is
    // kept, as `f64::max` does; the start of a step is finite).
    let (a, b) = (y0.abs(), y1.abs());
    let q = e / (atol + rtol * if b > a { b } else { a });
    q * q
}

/// `w_0 F_0[j] + w_1 F_1[j] + ...` over `K` terms, added in order: an error estimate. It
/// differs from [`term_sum`] from 0 only in the sign of a zero sum, which its square does not
/// see, and saves an add.
#[inline(always)]
fn error_sum<const K: usize>((rows, w): (&[&[f64]; K], &[f64; K]), j: usize) -> f64 {
    if K == 0 {
        return 0.0;
    }
    let mut e = w[0] * rows[0][j];
    for k in 1..K {
        e += w[k] * rows[k][j];
    }
    e
}

/// Beads per chunk of the error norm's sweeps: the squares of a chunk are formed, then added
/// into their lanes ([`add_in_lanes`]).
pub(super) const CHUNK: usize = 256;

/// The error norm's sum of squares in its [`LANES`] lanes, and the scratch for one chunk's
/// squares (the engine's, at least [`CHUNK`] long: a buffer on the stack would be zeroed on
/// every call, a fixed cost that the short rows of an active region feel).
pub(super) struct SumSq<'a> {
    /// The lanes.
    pub lanes: [f64; LANES],
    squares: &'a mut [f64],
}

impl<'a> SumSq<'a> {
    /// Empty lanes over the scratch `squares` (at least [`CHUNK`] long).
    pub(super) fn new(squares: &'a mut [f64]) -> Self {
        assert!(squares.len() >= CHUNK, "the norm's scratch holds a chunk");
        SumSq {
            lanes: [0.0; LANES],
            squares,
        }
    }
}

/// `acc[i % LANES] += sq[i]`: a chunk's squares into their lanes (chunks start at multiples
/// of `LANES`, so bead `j` lands in lane `j % LANES` as in one pass).
#[inline(always)]
fn add_in_lanes(acc: &mut [f64; LANES], sq: &[f64]) {
    // Whole groups of `LANES` first: each lane still adds its squares in bead order (the
    // same bits), but the compiler keeps the lanes in registers and adds a group in two
    // vector adds; a loop over `i % LANES` ran as scalar adds through memory.
    let mut groups = sq.chunks_exact(LANES);
    let mut lanes = *acc;
    for g in &mut groups {
        for l in 0..LANES {
            lanes[l] += g[l];
        }
    }
    for (l, &q) in groups.remainder().iter().enumerate() {
        lanes[l] += q;
    }
    *acc = lanes;
}

/// `acc[j % LANES] += (e_j / (atol + rtol max(|y0_j|, |y1_j|)))^2` for `j < y0.len()`, with
/// `e_j = w_0 F_0[j] + ...` over the `K` terms ([`error_sum`]): one term of the error norm, the estimate
/// formed in registers.
#[inline(always)]
fn sumsq_k<const K: usize>(
    acc: &mut SumSq,
    (y0, y1): (&[f64], &[f64]),
    t: &Terms,
    tol: (f64, f64),
) {
    let b = y0.len();
    let (rows, w) = t.fixed::<K>();
    let y1 = &y1[..b];
    // The squares of a chunk first, one bead per iteration (which the loop vectoriser takes
    // along the beads for any `K`), then added into their lanes; chunks start at multiples
    // of `LANES`, so bead `j` lands in lane `j % LANES` as in one pass.
    let mut c0 = 0;
    while c0 < b {
        let m = (b - c0).min(CHUNK);
        let sq = &mut acc.squares[..m];
        for (i, q) in sq.iter_mut().enumerate() {
            let j = c0 + i;
            *q = scaled_square(error_sum((&rows, &w), j), y0[j], y1[j], tol);
        }
        add_in_lanes(&mut acc.lanes, sq);
        c0 += m;
    }
}

/// `acc[j % LANES] += (sum_k w_k F_k[j] / (atol + rtol max(|y0_j|, |y1_j|)))^2` for
/// `j < y0.len()`: one term of the error norm (module docs: the terms with `w_k != 0`, summed
/// in stage order).
pub(super) fn scaled_sumsq(
    acc: &mut SumSq,
    (y0, y1): (&[f64], &[f64]),
    t: &Terms,
    tol: (f64, f64),
) {
    by_len!(t.len, sumsq_at(acc, (y0, y1), t, tol))
}

/// [`end_sumsq_k`] at the SIMD level (see [`line_at`]).
fn end_sumsq_at<const K: usize, const POS: bool>(
    acc: &mut SumSq,
    starts: (&[f64], &[f64], f64),
    sums: (&Terms, &Terms),
    tol: (f64, f64),
    out: &mut [f64],
) {
    crate::dispatch!(
        crate::simd::level(),
        end_sumsq_k::<K, POS>(acc, starts, sums, tol, out)
    )
}

/// A step end and its error term in one sweep, for two sums over the `K` stages of `end`
/// (which holds the error's stages too, [`Terms::with_stages_of`]):
/// `out_j = s_j + w_0 F_0[j] + ...` with `s_j = y0_j + ch c0_j` (`POS`) or `y0_j`, and
/// `acc[j % LANES] += (e_j / (atol + rtol max(|y0_j|, |out_j|)))^2` with
/// `e_j = u_0 F_0[j] + ...`: per bead the operations of [`positions`] (or of `v0 + ...`)
/// and then of [`scaled_sumsq`], reading the stage rows once.
#[inline(always)]
fn end_sumsq_k<const K: usize, const POS: bool>(
    acc: &mut SumSq,
    (y0, c0, ch): (&[f64], &[f64], f64),
    (end, error): (&Terms, &Terms),
    tol: (f64, f64),
    out: &mut [f64],
) {
    let b = out.len();
    let (rows, w) = end.fixed::<K>();
    let u = end.weights_of::<K>(error);
    let starts = (&y0[..b], &c0[..b], ch);
    let y0 = starts.0;
    let mut c = 0;
    while c < b {
        let m = (b - c).min(CHUNK);
        let (sq, o) = (&mut acc.squares[..m], &mut out[c..c + m]);
        for (i, (q, o)) in sq.iter_mut().zip(o.iter_mut()).enumerate() {
            let j = c + i;
            let y = term_sum(start::<POS>(starts, j), (&rows, &w), j);
            *o = y;
            *q = scaled_square(error_sum((&rows, &u), j), y0[j], y, tol);
        }
        add_in_lanes(&mut acc.lanes, sq);
        c += m;
    }
}

/// `out = (y0 + ch c0) + sum_k w_k F_k` (`positions`; else `out = y0 + sum_k w_k F_k`) and
/// its error term `acc[j % LANES] += (sum_k u_k F_k[j] / (atol + rtol max(|y0_j|, |out_j|)))^2`
/// in one sweep over the stages of both sums ([`end_sumsq_k`]): a stage only one of them has
/// adds an exact zero to the other, which keeps the bits of two separate sweeps and reads the
/// rows once (dopri5's `v'` lacks a stage its error estimate has).
pub(super) fn end_and_sumsq(
    acc: &mut SumSq,
    (y0, c0, ch, positions): (&[f64], &[f64], f64, bool),
    (end, error): (&Terms, &Terms),
    tol: (f64, f64),
    out: &mut [f64],
) {
    let b = y0.len();
    let out = &mut out[..b];
    let starts = (y0, c0, ch);
    let both = end.with_stages_of(error);
    if positions {
        by_len!(
            both.len,
            end_sumsq_at::<K, true>(acc, starts, (&both, error), tol, out)
        )
    } else {
        by_len!(
            both.len,
            end_sumsq_at::<K, false>(acc, starts, (&both, error), tol, out)
        )
    }
}

/// `out = v0 + h sum_k w_k F_k` over the stages `k < w.len()` held in `fs` (stage-major, `n`
/// per stage), for beads `0..out.len()`: a stage velocity of an RK pair on a damped chain.
pub(super) fn velocities(v0: &[f64], fs: &[f64], n: usize, w: &[f64], h: f64, out: &mut [f64]) {
    let mut ws = [0.0f64; MAX_STAGES];
    let nw = w.len();
    for (d, &wk) in ws.iter_mut().zip(w) {
        *d = h * wk;
    }
    let ws = &ws[..nw];
    crate::dispatch!(crate::simd::level(), {
        out.copy_from_slice(v0);
        for (k, &wk) in ws.iter().enumerate() {
            if wk == 0.0 {
                continue;
            }
            let fk = &fs[k * n..k * n + out.len()];
            for (y, &f) in out.iter_mut().zip(fk) {
                *y += wk * f;
            }
        }
    })
}

/// [`positions`] as a [`Sum`] over beads `0..b` of `[x0, v0]` and the stage rows `fs` (each
/// `b` beads), for the one-pass stages: `(x0 + ch v0) + h2 w_0 F_0`, then `+ h2 w_k F_k` for
/// every non-zero `w_k`, the operations of [`positions`].
pub(super) fn positions_sum<'a>(
    [x0, v0]: [&'a [f64]; 2],
    fs: &[&'a [f64]],
    w: &[f64],
    ch: f64,
    h2: f64,
) -> Sum<'a> {
    let mut xs = Sum::plain(x0);
    xs.push(ch, v0);
    xs.push(h2 * w[0], fs[0]);
    for (k, &wk) in w.iter().enumerate().skip(1) {
        let wk = h2 * wk;
        if wk != 0.0 {
            xs.push(wk, fs[k]);
        }
    }
    xs
}

/// True when every inner stage of `pair` has a one-pass kernel (the shapes depend on the
/// pair's zeros only).
pub(super) fn one_pass_shapes(pair: &NystromPair) -> bool {
    let s = pair.stages();
    let fs = [&[][..]; MAX_STAGES];
    s <= MAX_STAGES
        && (1..s.saturating_sub(1)).all(|i| {
            pair.abar[i].len() + 2 <= stage::MAX_TERMS
                && stage::has_straight_line(
                    &positions_sum([&[], &[]], &fs, &pair.abar[i], 1.0, 1.0),
                    None,
                )
        })
}

/// The first `b` beads of each of the stages in `fs` (stage-major, `n` per stage), without
/// allocating.
pub(super) fn stage_rows(fs: &[f64], n: usize, b: usize) -> StageRows<'_> {
    let mut r = StageRows {
        items: [&[][..]; MAX_STAGES],
        len: fs.len() / n,
    };
    for (k, item) in r.items.iter_mut().enumerate().take(r.len) {
        *item = &fs[k * n..k * n + b];
    }
    r
}

/// Stage rows borrowed as slices (see [`stage_rows`]).
pub(super) struct StageRows<'a> {
    items: [&'a [f64]; MAX_STAGES],
    len: usize,
}

impl<'a> StageRows<'a> {
    pub(super) fn get(&self) -> &[&'a [f64]] {
        &self.items[..self.len]
    }
}

/// Most stages of a pair (DOP853 has 12).
pub(super) const MAX_STAGES: usize = 16;

/// [`dense_point`]'s sweep with the weights `(wx, wv, wa)` of each stage scaled by `h^2`,
/// `h`, 1, in blocks of `LANES` held in registers. With `linear = Some((v1, atol_v, theta))`,
/// a bead whose `|v0| + |v1| < atol_v` gets `a = (1 - theta) F_0 + theta F_last` instead (the
/// module docs of the engine say why), chosen in registers.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn dense_blocked(
    x0: &[f64],
    v0: &[f64],
    fs: &[f64],
    n: usize,
    ws: &[[f64; 3]],
    ch: f64,
    linear: Option<(&[f64], f64, f64)>,
    (nx, nv, na): (&mut [f64], &mut [f64], &mut [f64]),
) {
    let b = x0.len();
    let last = (ws.len() - 1) * n;
    let full = b - b % LANES;
    let mut c = 0;
    while c < full {
        let (mut ax, mut av, mut aa) = ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
        let (xb, vb, fb) = (&x0[c..c + LANES], &v0[c..c + LANES], &fs[c..c + LANES]);
        let [wx, wv, wa] = ws[0];
        for l in 0..LANES {
            ax[l] = xb[l] + ch * vb[l] + wx * fb[l];
            av[l] = vb[l] + wv * fb[l];
            aa[l] = wa * fb[l];
        }
        for (k, &[wx, wv, wa]) in ws.iter().enumerate().skip(1) {
            let fk = &fs[k * n + c..k * n + c + LANES];
            for l in 0..LANES {
                ax[l] += wx * fk[l];
                av[l] += wv * fk[l];
                aa[l] += wa * fk[l];
            }
        }
        if let Some((v1, atol_v, th)) = linear {
            let (v1, fl) = (&v1[c..c + LANES], &fs[last + c..last + c + LANES]);
            for l in 0..LANES {
                let lin = (1.0 - th) * fb[l] + th * fl[l];
                aa[l] = if vb[l].abs() + v1[l].abs() < atol_v {
                    lin
                } else {
                    aa[l]
                };
            }
        }
        nx[c..c + LANES].copy_from_slice(&ax);
        nv[c..c + LANES].copy_from_slice(&av);
        na[c..c + LANES].copy_from_slice(&aa);
        c += LANES;
    }
    for j in full..b {
        let [wx, wv, wa] = ws[0];
        let (mut x, mut v, mut a) = (
            x0[j] + ch * v0[j] + wx * fs[j],
            v0[j] + wv * fs[j],
            wa * fs[j],
        );
        for (k, &[wx, wv, wa]) in ws.iter().enumerate().skip(1) {
            let f = fs[k * n + j];
            x += wx * f;
            v += wv * f;
            a += wa * f;
        }
        if let Some((v1, atol_v, th)) = linear {
            if v0[j].abs() + v1[j].abs() < atol_v {
                a = (1.0 - th) * fs[j] + th * fs[last + j];
            }
        }
        nx[j] = x;
        nv[j] = v;
        na[j] = a;
    }
}

/// Lanes of the error norm's sum of squares.
pub(super) const LANES: usize = 8;

/// The weighted sum of squares of cubic - quintic Hermite at the step's midpoint (positions
/// and velocities as two components per bead, the error norm's weights), in lanes.
#[inline(always)]
pub(super) fn midpoint_sumsq(
    acc: &mut [f64; LANES],
    (xs0, vs0, a0): (&[f64], &[f64], &[f64]),
    (x1, v1, a1): (&[f64], &[f64], &[f64]),
    h: f64,
    (rtol, ax, av): (f64, f64, f64),
) {
    let ih = 1.0 / h;
    // A function, not a closure: a closure is not compiled with the caller's target features.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn q(
        x0: f64,
        v0: f64,
        a0: f64,
        x1: f64,
        v1: f64,
        a1: f64,
        (h, ih): (f64, f64),
        (rtol, ax, av): (f64, f64, f64),
    ) -> f64 {
        let dx = -h * (v0 - v1) / 32.0 - h * h * (a0 + a1) / 64.0;
        let vq = (1.875 * (x1 - x0) - 0.4375 * h * (v0 + v1) + 0.03125 * h * h * (a1 - a0)) * ih;
        let vc = 0.5 * (v0 + v1) + h * (a0 - a1) / 8.0;
        let sx = ax + rtol * x0.abs().max(x1.abs());
        let sv = av + rtol * v0.abs().max(v1.abs());
        // The quintic's velocity contains (x1 - x0) / h: on a very short step (a landing just
        // before a release) that is rounding noise, not interpolation error.
        let noise = 16.0 * f64::EPSILON * (x0.abs() + x1.abs()) * ih;
        let dv = ((vc - vq).abs() - noise).max(0.0);
        let (p, r) = (dx / sx, dv / sv);
        p * p + r * r
    }
    let tol = (rtol, ax, av);
    let len = xs0.len();
    let full = len - len % LANES;
    let mut c = 0;
    while c < full {
        let r = c..c + LANES;
        let (x0, v0, a0, x1, v1, a1) = (
            &xs0[r.clone()],
            &vs0[r.clone()],
            &a0[r.clone()],
            &x1[r.clone()],
            &v1[r.clone()],
            &a1[r],
        );
        for l in 0..LANES {
            acc[l] += q(x0[l], v0[l], a0[l], x1[l], v1[l], a1[l], (h, ih), tol);
        }
        c += LANES;
    }
    for j in full..len {
        acc[j % LANES] += q(xs0[j], vs0[j], a0[j], x1[j], v1[j], a1[j], (h, ih), tol);
    }
}
