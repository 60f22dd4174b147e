//! Dense output: the quintic Hermite of a step in stage form (the inner sub-step points
//! handed to the observers) and the choice of the number of sub-steps.

use super::blocks::{dense_blocked, midpoint_sumsq, LANES, MAX_STAGES};
use super::{Embedded, NystromPair};

/// The quintic Hermite of a step at `theta`, written as a combination of the stage
/// accelerations (module docs): `x = x0 + theta h v0 + h^2 sum_k wx_k F_k`,
/// `v = v0 + h sum_k wv_k F_k`, `a = sum_k wa_k F_k`, for beads `0..x0.len()`; with
/// `linear = Some((v1, atol_v))`, `a` is interpolated linearly where `|v0| + |v1| < atol_v`.
#[allow(clippy::too_many_arguments)]
pub(super) fn dense_point(
    pair: &NystromPair,
    x0: &[f64],
    v0: &[f64],
    fs: &[f64],
    n: usize,
    th: f64,
    h: f64,
    linear: Option<(&[f64], f64)>,
    (nx, nv, na): (&mut [f64], &mut [f64], &mut [f64]),
) {
    let s = pair.stages();
    let (q, dq) = quintic_basis(th);
    let ddq = quintic_basis_dd(th);
    // Weights of stage k: the quintic's coefficients of h^2 a0 (k = 0), of x1 - x0 - h v0
    // (= h^2 sum bx_k F_k), of h (v1 - v0) (= h^2 sum bv_k F_k) and of h^2 a1 (k = s - 1).
    let w = |k: usize, c: &[f64; 6]| {
        let mut w = c[3] * pair.bx[k] + c[4] * pair.bv[k];
        if k == 0 {
            w += c[2];
        }
        if k == s - 1 {
            w += c[5];
        }
        w
    };
    let (h2, ch) = (h * h, th * h);
    let mut ws = [[0.0f64; 3]; MAX_STAGES];
    for (k, wk) in ws.iter_mut().enumerate().take(s) {
        *wk = [h2 * w(k, &q), h * w(k, &dq), w(k, &ddq)];
    }
    crate::dispatch!(
        crate::simd::level(),
        dense_blocked(
            x0,
            v0,
            fs,
            n,
            &ws[..s],
            ch,
            linear.map(|(v1, av)| (v1, av, th)),
            (nx, nv, na)
        )
    );
}

/// Quintic Hermite basis on [0, 1]: values and derivatives for `(p0, p0', p0'', p1, p1', p1'')`
/// (derivatives per unit `theta`).
pub fn quintic_basis(t: f64) -> ([f64; 6], [f64; 6]) {
    let (t2, t3, t4, t5) = (t * t, t * t * t, t * t * t * t, t * t * t * t * t);
    (
        [
            1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
            t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),
            10.0 * t3 - 15.0 * t4 + 6.0 * t5,
            -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            0.5 * (t3 - 2.0 * t4 + t5),
        ],
        [
            -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
            1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
            0.5 * (2.0 * t - 9.0 * t2 + 12.0 * t3 - 5.0 * t4),
            30.0 * t2 - 60.0 * t3 + 30.0 * t4,
            -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
            0.5 * (3.0 * t2 - 8.0 * t3 + 5.0 * t4),
        ],
    )
}

/// Second derivatives (per unit `theta` squared) of the quintic Hermite basis of
/// [`quintic_basis`].
pub fn quintic_basis_dd(t: f64) -> [f64; 6] {
    let (t2, t3) = (t * t, t * t * t);
    [
        -60.0 * t + 180.0 * t2 - 120.0 * t3,
        -36.0 * t + 96.0 * t2 - 60.0 * t3,
        1.0 - 9.0 * t + 18.0 * t2 - 10.0 * t3,
        60.0 * t - 180.0 * t2 + 120.0 * t3,
        -24.0 * t + 84.0 * t2 - 60.0 * t3,
        3.0 * t - 12.0 * t2 + 10.0 * t3,
    ]
}

impl Embedded {
    /// Sub-steps for the step just taken.
    pub(super) fn choose_substeps(&self) -> u32 {
        if self.opts.substeps > 0 {
            return self.opts.substeps;
        }
        let n = self.n;
        let h = self.end.t - self.t0;
        // A step cut short (landing on a release, or on t_max) is not subdivided: the cubic's
        // error falls as h^4 and is negligible there, while the estimate below is not: its
        // quintic velocity contains (x1 - x0) / h, in which the position error the controller
        // allows (~atol_x) becomes ~atol_x / h.
        if h < 0.25 * self.h {
            return 1;
        }
        let (rtol, ax, av) = (self.settings.rtol, self.atol_x, self.atol_v);
        let b = self.sweep_end.min(n);
        // Beads beyond the bound are zero at both ends and contribute exactly 0.
        let (a0, xs0, vs0) = (&self.stage(0)[..b], &self.x0[..b], &self.v0[..b]);
        let (x1, v1, a1) = (&self.end.x[..b], &self.end.v[..b], &self.end.a[..b]);
        let mut acc = [0.0f64; LANES];
        crate::dispatch!(
            crate::simd::level(),
            midpoint_sumsq(&mut acc, (xs0, vs0, a0), (x1, v1, a1), h, (rtol, ax, av))
        );
        let d = (crate::chain::combine_lanes(&acc) / (2 * n) as f64).sqrt();
        if d <= 1.0 {
            1
        } else {
            (d.powf(0.25).ceil() as u32).min(16)
        }
    }
}
