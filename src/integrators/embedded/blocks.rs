//! The per-bead sweeps of the engine, in blocks of `LANES` beads held in registers and
//! compiled for the widest SIMD level: stage positions, the error norm's sum of squares, the
//! dense-output point and the sub-step estimate. Each performs the same operations per bead,
//! in the same order, as the plain one-pass-per-stage loops (bitwise; tests/bitwise_simd.rs).

// The per-bead loops index several arrays of one length at once; plain indices keep them
// readable and vectorise as well as zips.
#![allow(clippy::needless_range_loop)]

use super::NystromPair;
use crate::kernels::stage::{self, Sum};

/// `out = x0 + ch v0 + h2 sum_k w_k F_k` over the stages `k < w.len()` held in `fs`
/// (stage-major, `n` per stage), for beads `0..out.len()`.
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
    let mut ws = [0.0f64; MAX_STAGES];
    let nw = w.len();
    for (d, &wk) in ws.iter_mut().zip(w) {
        *d = h2 * wk;
    }
    crate::dispatch!(
        crate::simd::level(),
        positions_blocked(x0, v0, fs, n, &ws[..nw], ch, out)
    )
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
/// every non-zero `w_k`, the operations of [`positions_blocked`].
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

/// [`positions`] with the weights scaled by `h^2`, one pass over the beads in blocks of
/// `LANES` held in registers (the same operations per bead, in the same order, as one pass
/// per stage: `x0 + ch v0 + w_0 F_0`, then `+ w_k F_k` for every non-zero `w_k`).
#[inline(always)]
pub(super) fn positions_blocked(
    x0: &[f64],
    v0: &[f64],
    fs: &[f64],
    n: usize,
    ws: &[f64],
    ch: f64,
    out: &mut [f64],
) {
    let b = out.len();
    let full = b - b % LANES;
    let mut c = 0;
    while c < full {
        let mut acc = [0.0f64; LANES];
        let (xb, vb, fb) = (&x0[c..c + LANES], &v0[c..c + LANES], &fs[c..c + LANES]);
        for l in 0..LANES {
            acc[l] = xb[l] + ch * vb[l] + ws[0] * fb[l];
        }
        for (k, &wk) in ws.iter().enumerate().skip(1) {
            if wk == 0.0 {
                continue;
            }
            let fk = &fs[k * n + c..k * n + c + LANES];
            for l in 0..LANES {
                acc[l] += wk * fk[l];
            }
        }
        out[c..c + LANES].copy_from_slice(&acc);
        c += LANES;
    }
    for j in full..b {
        let mut y = x0[j] + ch * v0[j] + ws[0] * fs[j];
        for (k, &wk) in ws.iter().enumerate().skip(1) {
            if wk != 0.0 {
                y += wk * fs[k * n + j];
            }
        }
        out[j] = y;
    }
}

/// `acc[j % LANES] += (sum_k w_k F_k[j] / (atol + rtol max(|y0_j|, |y1_j|)))^2` for
/// `j < y0.len()`: one term of the error norm, in one pass with the estimate in registers
/// (the same operations per bead as accumulating the estimate stage by stage from 0).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn scaled_sumsq(
    acc: &mut [f64; LANES],
    y0: &[f64],
    y1: &[f64],
    fs: &[f64],
    n: usize,
    ws: &[f64],
    atol: f64,
    rtol: f64,
) {
    let b = y0.len();
    let full = b - b % LANES;
    let mut c = 0;
    while c < full {
        let mut e = [0.0f64; LANES];
        for (k, &wk) in ws.iter().enumerate() {
            if wk == 0.0 {
                continue;
            }
            let fk = &fs[k * n + c..k * n + c + LANES];
            for l in 0..LANES {
                e[l] += wk * fk[l];
            }
        }
        let (yb0, yb1) = (&y0[c..c + LANES], &y1[c..c + LANES]);
        for l in 0..LANES {
            let sc = atol + rtol * yb0[l].abs().max(yb1[l].abs());
            let q = e[l] / sc;
            acc[l] += q * q;
        }
        c += LANES;
    }
    for j in full..b {
        let mut e = 0.0;
        for (k, &wk) in ws.iter().enumerate() {
            if wk != 0.0 {
                e += wk * fs[k * n + j];
            }
        }
        let sc = atol + rtol * y0[j].abs().max(y1[j].abs());
        let q = e / sc;
        acc[j % LANES] += q * q;
    }
}

/// The end velocity and the velocity term of the error norm in one pass over the stages:
/// `v1_j = v0_j + sum_k wb_k F_k[j]`, then `acc[j % LANES] += (sum_k we_k F_k[j] / (atol +
/// rtol max(|v0_j|, |v1_j|)))^2`, for `j < v0.len()` (zero weights skipped). Per bead the same
/// operations in the same order as forming `v1` stage by stage and then [`scaled_sumsq`]; it
/// reads each stage once instead of twice.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn velocity_sumsq(
    acc: &mut [f64; LANES],
    v0: &[f64],
    v1: &mut [f64],
    fs: &[f64],
    n: usize,
    (wb, we): (&[f64], &[f64]),
    atol: f64,
    rtol: f64,
) {
    let b = v0.len();
    let v1 = &mut v1[..b];
    let full = b - b % LANES;
    let mut c = 0;
    while c < full {
        let mut y = [0.0f64; LANES];
        let mut e = [0.0f64; LANES];
        y.copy_from_slice(&v0[c..c + LANES]);
        for (k, &wk) in wb.iter().enumerate() {
            if wk == 0.0 {
                continue;
            }
            let fk = &fs[k * n + c..k * n + c + LANES];
            for l in 0..LANES {
                y[l] += wk * fk[l];
            }
        }
        for (k, &wk) in we.iter().enumerate() {
            if wk == 0.0 {
                continue;
            }
            let fk = &fs[k * n + c..k * n + c + LANES];
            for l in 0..LANES {
                e[l] += wk * fk[l];
            }
        }
        let yb0 = &v0[c..c + LANES];
        for l in 0..LANES {
            let sc = atol + rtol * yb0[l].abs().max(y[l].abs());
            let q = e[l] / sc;
            acc[l] += q * q;
        }
        v1[c..c + LANES].copy_from_slice(&y);
        c += LANES;
    }
    for j in full..b {
        let mut y = v0[j];
        for (k, &wk) in wb.iter().enumerate() {
            if wk != 0.0 {
                y += wk * fs[k * n + j];
            }
        }
        let mut e = 0.0;
        for (k, &wk) in we.iter().enumerate() {
            if wk != 0.0 {
                e += wk * fs[k * n + j];
            }
        }
        let sc = atol + rtol * v0[j].abs().max(y.abs());
        let q = e / sc;
        acc[j % LANES] += q * q;
        v1[j] = y;
    }
}

/// [`dense_point`]'s sweep with the weights `(wx, wv, wa)` of each stage scaled by `h^2`,
/// `h`, 1, in blocks of `LANES` held in registers.
#[inline(always)]
pub(super) fn dense_blocked(
    x0: &[f64],
    v0: &[f64],
    fs: &[f64],
    n: usize,
    ws: &[[f64; 3]],
    ch: f64,
    (nx, nv, na): (&mut [f64], &mut [f64], &mut [f64]),
) {
    let b = x0.len();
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
