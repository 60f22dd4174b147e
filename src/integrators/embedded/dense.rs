//! Dense output: the quintic Hermite of a step in stage form (the inner sub-step points
//! handed to the observers) and the choice of the number of sub-steps.

use super::blocks::{dense_blocked, midpoint_sumsq, LANES, MAX_STAGES};
use super::{Embedded, NystromPair};
use crate::observe::dense::QUINTIC_POWERS;
use crate::observe::{BeadMotion, DenseOutput};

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

/// Weights of each stage acceleration in the coefficients `g2 .. g5` of the step's quintic
/// ([`BeadMotion`]): `g_p = sum_k w_kp F_k`, the stage form of [`dense_point`] in powers of
/// `theta`.
pub(super) fn motion_weights(pair: &NystromPair) -> Vec<[f64; 4]> {
    let s = pair.stages();
    let [q2, q3, q4, q5] = QUINTIC_POWERS;
    (0..s)
        .map(|k| {
            std::array::from_fn(|p| {
                let mut w = q3[p] * pair.bx[k] + q4[p] * pair.bv[k];
                if k == 0 {
                    w += q2[p];
                }
                if k == s - 1 {
                    w += q5[p];
                }
                w
            })
        })
        .collect()
}

impl DenseOutput for Embedded {
    /// Bead `i` over the current internal step: the quintic Hermite of `dense_point` in
    /// powers of `theta`, with its linear `a` for the beads below `atol_v` at both ends.
    fn bead(&self, i: usize) -> BeadMotion {
        let h = self.end.t - self.t0;
        if i >= self.zero_from.min(self.sweep_end) {
            return BeadMotion::at_rest(self.t0, h);
        }
        let n = self.n;
        let mut g = [0.0f64; 4];
        for (k, w) in self.motion_w.iter().enumerate() {
            let f = self.fs[k * n + i];
            for p in 0..4 {
                g[p] += w[p] * f;
            }
        }
        let last = (self.motion_w.len() - 1) * n;
        let slow = self.v0[i].abs() + self.end.v[i].abs() < self.atol_v;
        BeadMotion {
            t0: self.t0,
            h,
            x0: self.x0[i],
            v0: self.v0[i],
            g,
            linear_a: (slow && !self.opts.substep_forces).then(|| (self.fs[i], self.fs[last + i])),
        }
    }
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
        // Observers that locate their events on the quintic itself need no sub-steps.
        if self.dense_observers && !self.opts.substep_forces {
            return 1;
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
        let (x1, v1, a1) = (&self.end.x[..b], &self.end.v[..b], &self.end_a()[..b]);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The power coefficients are those of the basis functions they stand for.
    #[test]
    fn quintic_powers_match_the_basis() {
        for th in [0.0, 0.17, 0.5, 0.83, 1.0] {
            let (q, _) = quintic_basis(th);
            for (j, c) in QUINTIC_POWERS.iter().enumerate() {
                let p = th * th * (c[0] + th * (c[1] + th * (c[2] + th * c[3])));
                assert!(
                    (p - q[j + 2]).abs() < 1e-15,
                    "basis {} at {th}: {p} vs {}",
                    j + 2,
                    q[j + 2]
                );
            }
        }
    }
}
