//! The error norm of an attempt: weighted RMS over the 2N components, summed in fixed
//! lanes so that the active region does not change its bits.

// The per-bead loops index several arrays of one length at once; plain indices keep them
// readable and vectorise as well as zips.
#![allow(clippy::needless_range_loop)]

use super::blocks::{end_and_sumsq, scaled_sumsq, SumSq, Terms, MAX_STAGES};
use super::Embedded;

impl Embedded {
    /// Error norm of the attempt (stages 0..s-1 valid as the pair needs). Forms `end.v`
    /// (without the last stage unless the error uses it), and `end.x` too unless `x_formed`
    /// (a pair whose error needs `a(x')` has formed it already).
    pub(super) fn error(&mut self, h: f64, x_formed: bool) -> f64 {
        let n = self.n;
        let b = self.sweep_end;
        let s = self.pair.stages();
        let (rtol, ax, av) = (self.settings.rtol, self.atol_x, self.atol_v);
        let h2 = h * h;
        // The step end (needed for the weights) in the same sweeps as the first estimate's
        // terms; the last stage only when the error uses it.
        let l = s - 1;
        let last_ok = self.error_uses_last;
        let mut wb = [0.0f64; MAX_STAGES];
        for (k, &w) in self.pair.bv.iter().enumerate() {
            if w != 0.0 && (k != l || last_ok) {
                wb[k] = h * w;
            }
        }
        let nb = self.pair.bv.len();
        let mut wp = [0.0f64; MAX_STAGES];
        for (d, &w) in wp.iter_mut().zip(&self.pair.bx[..l]) {
            *d = h2 * w;
        }
        // Sum of squares in LANES fixed lanes (bead j in lane j % LANES), combined in a fixed
        // order: the same bits for any loop length beyond the non-zero beads (zeros add
        // exactly nothing), so the active region does not change the norm.
        let mut est = |ex: &[f64], ev: &[f64], first: bool| -> f64 {
            let mut acc = SumSq::new(&mut self.squares);
            let (mut wx, mut wv) = ([0.0f64; MAX_STAGES], [0.0f64; MAX_STAGES]);
            for k in 0..ex.len() {
                wx[k] = h2 * ex[k];
                wv[k] = h * ev[k];
            }
            let fs = &self.fs;
            let (x0, v0) = (&self.x0[..b], &self.v0[..b]);
            let tx = Terms::new(fs, n, b, &wx[..ex.len()], false);
            let tv = Terms::new(fs, n, b, &wv[..ev.len()], false);
            if first && !x_formed {
                // x' (positions' operations: `(x0 + h v0) + h^2 bx_0 F_0 + ...`).
                let tp = Terms::new(fs, n, b, &wp[..l], true);
                let x1 = &mut self.end.x[..b];
                end_and_sumsq(&mut acc, (x0, v0, h, true), (&tp, &tx), (ax, rtol), x1);
            } else {
                scaled_sumsq(&mut acc, (x0, &self.end.x[..b]), &tx, (ax, rtol));
            }
            let v1 = &mut self.end.v[..b];
            if first {
                let tb = Terms::new(fs, n, b, &wb[..nb], false);
                end_and_sumsq(&mut acc, (v0, v0, 0.0, false), (&tb, &tv), (av, rtol), v1);
            } else {
                scaled_sumsq(&mut acc, (v0, v1), &tv, (av, rtol));
            }
            crate::chain::combine_lanes(&acc.lanes)
        };
        let e5 = est(&self.pair.ex, &self.pair.ev, true);
        match &self.pair.e3 {
            None => (e5 / (2 * n) as f64).sqrt(),
            Some((ex3, ev3)) => {
                let e3 = est(ex3, ev3, false);
                let deno = e5 + 0.01 * e3;
                if deno > 0.0 {
                    e5 / ((2 * n) as f64 * deno).sqrt()
                } else if deno == 0.0 {
                    0.0
                } else {
                    // A stage overflowed: no estimate, and not a zero one (the controller
                    // rejects a NaN norm and shrinks the step).
                    f64::NAN
                }
            }
        }
    }
}
