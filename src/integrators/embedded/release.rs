//! Release landing: the earliest contact release inside an accepted step, from the quintic
//! Hermite of the overlap.

use super::dense::quintic_basis;
use super::Embedded;
use crate::chain::Chain;

impl Embedded {
    /// Earliest release in the accepted step (overlap > 0 at the start, <= 0 at the end), as
    /// a fraction of the step, from the quintic Hermite of the overlap.
    pub(super) fn first_release(&self, chain: &Chain, h: f64) -> Option<(f64, usize)> {
        let n = self.n;
        let mut best: Option<(f64, usize)> = None;
        let (a0, a1) = (self.stage(0), self.end_a());
        // Contacts beyond the loop bound have zero overlap at the start: no release there.
        for i in 0..self.sweep_end.min(n - 1) {
            if Some(i) == self.landed {
                continue;
            }
            let d0 = chain.overlap(&self.x0, i);
            let d1 = chain.overlap(&self.end.x, i);
            if !(d0 > 0.0 && d1 <= 0.0) {
                continue;
            }
            let p = [
                d0,
                h * (self.v0[i] - self.v0[i + 1]),
                h * h * (a0[i] - a0[i + 1]),
                d1,
                h * (self.end.v[i] - self.end.v[i + 1]),
                h * h * (a1[i] - a1[i + 1]),
            ];
            let th = quintic_falling_zero(&p);
            if best.is_none_or(|(b, _)| th < b) {
                best = Some((th, i));
            }
        }
        best
    }
}

/// Root in (0, 1] of the quintic Hermite with `p[0] > 0 >= p[3]` (bisection + secant).
pub fn quintic_falling_zero(p: &[f64; 6]) -> f64 {
    let val = |t: f64| {
        let (b, _) = quintic_basis(t);
        (0..6).map(|k| b[k] * p[k]).sum::<f64>()
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut flo, mut fhi) = (p[0], p[3]);
    for _ in 0..100 {
        // Regula falsi step (Illinois-free, guarded by bisection every other iteration).
        let mut t = if flo - fhi != 0.0 {
            lo + (hi - lo) * flo / (flo - fhi)
        } else {
            0.5 * (lo + hi)
        };
        if !(t > lo && t < hi) {
            t = 0.5 * (lo + hi);
        }
        let f = val(t);
        if f > 0.0 {
            lo = t;
            flo = f;
        } else {
            hi = t;
            fhi = f;
        }
        // Bisect too, so the bracket always halves.
        let m = 0.5 * (lo + hi);
        let fm = val(m);
        if fm > 0.0 {
            lo = m;
            flo = fm;
        } else {
            hi = m;
            fhi = fm;
        }
        if hi - lo < 1e-14 {
            break;
        }
    }
    hi
}
