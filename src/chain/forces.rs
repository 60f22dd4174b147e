//! The force kernel: accelerations from displacements. This is the hot loop of every method.
//!
//! Contract: no allocation, flat slices, overlaps clamped with `max(d, 0)` (branch-free), and
//! for the Hertz law `d^{3/2}` as `d * sqrt(d)`. Compiled for each SIMD level
//! ([`crate::simd`]) with identical results.

use super::law::{Hertz, Law, Power};
use super::{Chain, ContactLaw};

impl Chain {
    /// Accelerations `a = M^{-1} F(x)` for displacements `x`. `a` has one entry per bead.
    ///
    /// The contact forces are formed once per contact; each contributes `+f` to the bead on
    /// its right and `-f` to the bead on its left.
    #[inline]
    pub fn accelerations(&self, x: &[f64], a: &mut [f64]) {
        self.accelerations_at(crate::simd::level(), x, a)
    }

    /// [`Chain::accelerations`] compiled for a chosen SIMD level (tests compare the levels).
    pub fn accelerations_at(&self, level: crate::simd::Level, x: &[f64], a: &mut [f64]) {
        let precompressed = self.precompression != 0.0;
        #[cfg(target_arch = "x86_64")]
        if level == crate::simd::Level::Avx512 && self.law == ContactLaw::Hertz {
            // SAFETY: the level is never above what the CPU supports (`simd::level`).
            unsafe {
                let n = self.len();
                if precompressed {
                    super::sweep_avx512::accelerations::<true>(self, x, a, n);
                } else {
                    super::sweep_avx512::accelerations::<false>(self, x, a, n);
                }
            }
            return;
        }
        match (self.law, precompressed) {
            (ContactLaw::Hertz, false) => {
                crate::dispatch!(level, self.kernel::<Hertz, false>(Hertz, x, a))
            }
            (ContactLaw::Hertz, true) => {
                crate::dispatch!(level, self.kernel::<Hertz, true>(Hertz, x, a))
            }
            (ContactLaw::Power(n), false) => self.kernel::<Power, false>(Power(n), x, a),
            (ContactLaw::Power(n), true) => self.kernel::<Power, true>(Power(n), x, a),
        }
    }

    /// `a[0..m] = accelerations(x)[0..m]`, bitwise, when beads `m..N` of `x` are zero: the
    /// force kernel restricted to the contacts `0..m` (contact `m - 1` sees bead `m`). The
    /// explicit methods call it on their active region. Beads `m..N` of `a` are not written;
    /// the caller knows they are zero (all of them from `m + 1` on, and bead `m` whenever bead
    /// `m - 1` is at rest at zero too). `m >= N` is the full kernel.
    pub fn accelerations_prefix(&self, x: &[f64], a: &mut [f64], m: usize) {
        let n = self.len();
        if m >= n {
            return self.accelerations(x, a);
        }
        if m == 0 {
            return;
        }
        let level = crate::simd::level();
        let pre = self.precompression != 0.0;
        #[cfg(target_arch = "x86_64")]
        if level == crate::simd::Level::Avx512 && self.law == ContactLaw::Hertz {
            // SAFETY: the level is never above what the CPU supports (`simd::level`).
            unsafe {
                if pre {
                    super::sweep_avx512::accelerations::<true>(self, x, a, m);
                } else {
                    super::sweep_avx512::accelerations::<false>(self, x, a, m);
                }
            }
            return;
        }
        match (self.law, pre) {
            (ContactLaw::Hertz, false) => {
                crate::dispatch!(level, self.prefix_kernel::<Hertz, false>(Hertz, x, a, m))
            }
            (ContactLaw::Hertz, true) => {
                crate::dispatch!(level, self.prefix_kernel::<Hertz, true>(Hertz, x, a, m))
            }
            (ContactLaw::Power(p), false) => self.prefix_kernel::<Power, false>(Power(p), x, a, m),
            (ContactLaw::Power(p), true) => self.prefix_kernel::<Power, true>(Power(p), x, a, m),
        }
    }

    /// [`Chain::accelerations_prefix`] for `0 < m < N`: the kernel below on beads `0..m`.
    #[inline(always)]
    fn prefix_kernel<L: Law, const PRE: bool>(&self, law: L, x: &[f64], a: &mut [f64], m: usize) {
        let k = &self.stiffness[..m];
        let d0 = &self.rest_overlap[..m];
        let inv_m = &self.inv_mass[..m];
        let (x_l, x_r) = (&x[..m], &x[1..m + 1]);
        let a = &mut a[..m];
        let f_left = self.left_boundary_force(law, x[0]);
        for i in 0..m {
            let mut d = x_l[i] - x_r[i];
            if PRE {
                d += d0[i];
            }
            a[i] = k[i] * law.pow_n(d.max(0.0));
        }
        for i in (1..m).rev() {
            a[i] = (a[i - 1] - a[i]) * inv_m[i];
        }
        a[0] = (f_left - a[0]) * inv_m[0];
    }

    /// Force pushing bead 1 to the right from its left side (wall contact and/or the external
    /// force holding the precompression), for its displacement `x0`.
    #[inline(always)]
    pub(crate) fn left_boundary_force<L: Law>(&self, law: L, x0: f64) -> f64 {
        let mut f = self.left_external_force();
        if let Some(w) = self.left_wall {
            let d = (w.rest_overlap - x0).max(0.0);
            f += w.stiffness * law.pow_n(d);
        }
        f
    }

    /// The force on the left side of bead `i`, from the displacements `x_left` of bead `i - 1`
    /// (ignored when `i == 0`) and `x_i` of bead `i`: the left boundary force for bead 0,
    /// contact `i - 1`'s force otherwise. The sweeps that start at bead `i > 0` use it.
    #[inline(always)]
    pub(crate) fn force_left_of<L: Law, const PRE: bool>(
        &self,
        law: L,
        i: usize,
        x_left: f64,
        x_i: f64,
    ) -> f64 {
        if i == 0 {
            return self.left_boundary_force(law, x_i);
        }
        let mut d = x_left - x_i;
        if PRE {
            d += self.rest_overlap[i - 1];
        }
        self.stiffness[i - 1] * law.pow_n(d.max(0.0))
    }

    /// Shape checks of a hand-written velocity-Verlet sweep over beads `lo..hi` (which index
    /// raw pointers after them) and its two end forces, from the drifted displacements: the
    /// force on the left of bead `lo` and, when `hi = N`, the right boundary force.
    #[inline(always)]
    pub(crate) fn vv_sweep_ends<const PRE: bool>(
        &self,
        h: f64,
        cur: &crate::state::State,
        next: &crate::state::State,
        lo: usize,
        hi: usize,
    ) -> (f64, f64) {
        let n = self.len();
        assert!(hi <= n && n >= 1 && (lo < hi || (lo == 0 && hi == 0)));
        assert!(cur.x.len() == n && cur.v.len() == n && cur.a.len() == n);
        assert!(next.x.len() == n && next.v.len() == n && next.a.len() == n);
        assert!(self.stiffness.len() + 1 >= n && self.rest_overlap.len() + 1 >= n);
        assert!(self.inv_mass.len() >= n);
        let half_h = 0.5 * h;
        let drift = |i: usize| cur.x[i] + h * (cur.v[i] + half_h * cur.a[i]);
        // Contact lo-1 sits between two beads at rest when lo > 0, drifted exactly as the full
        // sweep drifts them.
        let f_left = self.force_left_of::<_, PRE>(Hertz, lo, drift(lo.max(1) - 1), drift(lo));
        let f_right = if hi == n {
            self.right_boundary_force(Hertz, drift(n - 1))
        } else {
            0.0
        };
        (f_left, f_right)
    }

    /// Shape checks of a hand-written sweep over beads `0..m` of displacements `x` (with `a`
    /// and, for stages, `v` of the same length) and its two end forces from `x` as it is.
    #[inline(always)]
    pub(crate) fn sweep_ends(&self, x: &[f64], a_len: usize, m: usize) -> (f64, f64) {
        let n = self.len();
        assert!(m <= n && n >= 1 && x.len() == n && a_len >= m);
        assert!(self.stiffness.len() + 1 >= n && self.rest_overlap.len() + 1 >= n);
        assert!(self.inv_mass.len() >= n);
        (
            self.left_boundary_force(Hertz, x[0]),
            self.right_boundary_force(Hertz, x[n - 1]),
        )
    }

    /// Force pushing bead N to the left from its right side, for its displacement `xn`.
    #[inline(always)]
    pub(crate) fn right_boundary_force<L: Law>(&self, law: L, xn: f64) -> f64 {
        let mut f = self.right_external_force();
        if let Some(w) = self.right_wall {
            let d = (w.rest_overlap + xn).max(0.0);
            f += w.stiffness * law.pow_n(d);
        }
        f
    }

    #[inline(always)]
    fn kernel<L: Law, const PRE: bool>(&self, law: L, x: &[f64], a: &mut [f64]) {
        let n = self.len();
        assert!(x.len() == n && a.len() == n);
        let k = &self.stiffness[..n - 1];
        let d0 = &self.rest_overlap[..n - 1];
        let inv_m = &self.inv_mass[..n];
        let (x_l, x_r) = (&x[..n - 1], &x[1..n]);
        let f_left = self.left_boundary_force(law, x[0]);
        let f_right = self.right_boundary_force(law, x[n - 1]);
        // Contact forces, written into `a` as a scratch row, then differenced in place:
        // a[i] holds f_i (contact i, i+1) before the second pass.
        for i in 0..n - 1 {
            let mut d = x_l[i] - x_r[i];
            if PRE {
                d += d0[i];
            }
            a[i] = k[i] * law.pow_n(d.max(0.0));
        }
        // Second pass, back to front so that a[i-1] still holds f_{i-1} when a[i] is formed:
        // a[i] = (f_{i-1} - f_i) / m_i.
        a[n - 1] = (a[n - 2] - f_right) * inv_m[n - 1];
        for i in (1..n - 1).rev() {
            a[i] = (a[i - 1] - a[i]) * inv_m[i];
        }
        a[0] = (f_left - a[0]) * inv_m[0];
    }

    /// Force of contact `i` at overlap `d` (any sign), N.
    pub fn contact_force(&self, stiffness: f64, d: f64) -> f64 {
        let d = d.max(0.0);
        match self.law {
            ContactLaw::Hertz => stiffness * Hertz.pow_n(d),
            ContactLaw::Power(n) => stiffness * Power(n).pow_n(d),
        }
    }
}

/// Beads per block of the fused sweeps: the block's slices and its forces stay in L1.
pub const BLOCK: usize = 256;

impl Chain {
    /// One fused stage of a splitting method, in place, over beads `0..hi`:
    /// `a = accelerations(x)`, then `v += c a` (skipped when `c == 0`), then `x += d v`
    /// (skipped when `d == 0`). Bitwise the same as the three separate passes. Beads `hi..N`
    /// must be at rest at zero displacement with zero acceleration (they are left as they are).
    /// `f`: scratch of at least `BLOCK + 1` entries.
    #[allow(clippy::too_many_arguments)]
    pub fn kick_drift_stage(
        &self,
        level: crate::simd::Level,
        s: &mut crate::state::State,
        c: f64,
        d: f64,
        hi: usize,
        f: &mut [f64],
    ) {
        let pre = self.precompression != 0.0;
        #[cfg(target_arch = "x86_64")]
        if level == crate::simd::Level::Avx512 && self.law == ContactLaw::Hertz {
            // SAFETY: the level is never above what the CPU supports (`simd::level`).
            unsafe {
                if pre {
                    super::sweep_avx512::kick_drift_stage::<true>(self, s, c, d, hi);
                } else {
                    super::sweep_avx512::kick_drift_stage::<false>(self, s, c, d, hi);
                }
            }
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if level == crate::simd::Level::Avx2 && self.law == ContactLaw::Hertz {
            // SAFETY: as above.
            unsafe {
                if pre {
                    super::sweep_avx2::kick_drift_stage::<true>(self, s, c, d, hi);
                } else {
                    super::sweep_avx2::kick_drift_stage::<false>(self, s, c, d, hi);
                }
            }
            return;
        }
        match (self.law, pre) {
            (ContactLaw::Hertz, false) => {
                crate::dispatch!(level, self.stage::<Hertz, false>(Hertz, s, c, d, hi, f))
            }
            (ContactLaw::Hertz, true) => {
                crate::dispatch!(level, self.stage::<Hertz, true>(Hertz, s, c, d, hi, f))
            }
            (ContactLaw::Power(p), false) => self.stage::<Power, false>(Power(p), s, c, d, hi, f),
            (ContactLaw::Power(p), true) => self.stage::<Power, true>(Power(p), s, c, d, hi, f),
        }
    }

    #[inline(always)]
    fn stage<L: Law, const PRE: bool>(
        &self,
        law: L,
        s: &mut crate::state::State,
        c: f64,
        d: f64,
        hi: usize,
        f: &mut [f64],
    ) {
        let n = self.len();
        let (x, v, a) = (&mut s.x[..n], &mut s.v[..n], &mut s.a[..n]);
        let f = &mut f[..BLOCK + 1];
        // Boundary forces from the displacements before this stage's drift.
        let mut f_prev = self.left_boundary_force(law, x[0]);
        let f_right = self.right_boundary_force(law, x[n - 1]);
        let mut b = 0;
        while b < hi {
            let e = (b + BLOCK).min(hi);
            // Contacts b..ce use x[b..=ce], not yet drifted: bead e belongs to the next block,
            // and contact b-1 is carried in f_prev (bead b-1 has been drifted already).
            let ce = e.min(n - 1);
            let m = ce - b;
            f[0] = f_prev;
            {
                let (xl, xr) = (&x[b..ce], &x[b + 1..ce + 1]);
                let k = &self.stiffness[b..ce];
                let d0 = &self.rest_overlap[b..ce];
                let fo = &mut f[1..m + 1];
                for i in 0..m {
                    let mut dl = xl[i] - xr[i];
                    if PRE {
                        dl += d0[i];
                    }
                    fo[i] = k[i] * law.pow_n(dl.max(0.0));
                }
            }
            if e == n {
                f[n - b] = f_right;
            }
            let len = e - b;
            let inv_m = &self.inv_mass[b..e];
            let (fl, fr) = (&f[..len], &f[1..len + 1]);
            let (xb, vb, ab) = (&mut x[b..e], &mut v[b..e], &mut a[b..e]);
            for i in 0..len {
                ab[i] = (fl[i] - fr[i]) * inv_m[i];
            }
            if c != 0.0 {
                for i in 0..len {
                    vb[i] += c * ab[i];
                }
            }
            if d != 0.0 {
                for i in 0..len {
                    xb[i] += d * vb[i];
                }
            }
            f_prev = f[len];
            b = e;
        }
    }
}
