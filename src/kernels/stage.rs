//! A Runge-Kutta(-Nyström) stage in one pass: the stage positions, formed bead by bead as a
//! linear combination of rows, go straight into the force kernel and never to memory.
//!
//! As separate passes, an s-stage Runge-Kutta step on `(x, v)' = (v, a(x))` writes and reads
//! back every stage's positions `X_i` and velocities `V_i`: about 46 row passes per classical
//! RK4 step against 8 per velocity-Verlet step. The sweep here forms `X_i` in registers, and
//! for Runge-Kutta it also forms each `V_k` it needs there from `v` and the stage
//! accelerations (`V_k = v + h sum_j a_kj A_j`), so the `V_k` are never stored either: a
//! stage reads `x`, `v`, the accelerations it combines and the chain's rows, and writes its
//! accelerations only. The last stage of a step also writes `x'` and `v'`.
//!
//! Every value is formed with the operations of the passes, in their order (one term added
//! at a time, `V_k` as its own pass forms it), so the bits are those of the passes
//! (tests/bitwise_simd.rs compares them). Only the elastic Hertz law at the AVX2 and AVX-512
//! levels has the one-pass kernel (`avx2_stage`), for the shapes of sum listed
//! below (those of the registry's tableaus and their near kin): each is a straight line of
//! operations, as a loop over a sum's terms costs twice the sweep. Elsewhere
//! ([`Chain::has_one_pass_stage`], [`has_straight_line`]) the engines run the passes.

use crate::chain::Chain;
use crate::simd::Level;

/// Most outer terms of a [`Sum`] (one per stage and the base row).
pub const MAX_TERMS: usize = 8;
/// Most inner terms of a nested [`Sum`], over all its outer terms.
pub const MAX_INNER: usize = 16;

/// A linear combination of rows, added left to right:
/// `((first + w_1 s_1) + w_2 s_2) + ...`. Each term `s_t` is a row, or, in a nested sum,
/// `((base + u_1 r_1) + u_2 r_2) + ...` with its own inner terms (a Runge-Kutta stage
/// velocity `V_k` formed from `v` and the stage accelerations, as its own pass forms it).
pub struct Sum<'a> {
    pub(crate) first: &'a [f64],
    /// The base row of every outer term of a nested sum.
    pub(crate) base: Option<&'a [f64]>,
    /// `(w_t, row_t, end_t)`: the weight, the row (plain sums) and the end of the term's inner
    /// terms in `inner` (nested sums; they start where the previous term's end).
    pub(crate) terms: [(f64, &'a [f64], usize); MAX_TERMS],
    pub(crate) len: usize,
    pub(crate) inner: [(f64, &'a [f64]); MAX_INNER],
    pub(crate) inner_len: usize,
}

impl<'a> Sum<'a> {
    /// `first + sum_t w_t row_t`, no terms yet.
    pub fn plain(first: &'a [f64]) -> Self {
        Sum {
            first,
            base: None,
            terms: [(0.0, &[][..], 0); MAX_TERMS],
            len: 0,
            inner: [(0.0, &[][..]); MAX_INNER],
            inner_len: 0,
        }
    }

    /// `first + sum_t w_t (base + sum_u u_tu r_tu)`, no terms yet.
    pub fn nested(first: &'a [f64], base: &'a [f64]) -> Self {
        Sum {
            base: Some(base),
            ..Sum::plain(first)
        }
    }

    /// Adds the term `w row` to a plain sum.
    pub fn push(&mut self, w: f64, row: &'a [f64]) {
        assert!(
            self.base.is_none() && self.len < MAX_TERMS,
            "plain sum terms"
        );
        self.terms[self.len] = (w, row, 0);
        self.len += 1;
    }

    /// Adds the term `w base` to a nested sum; [`Sum::inner`] then adds to it.
    pub fn push_nested(&mut self, w: f64) {
        assert!(
            self.base.is_some() && self.len < MAX_TERMS,
            "nested sum terms"
        );
        self.terms[self.len] = (w, &[][..], self.inner_len);
        self.len += 1;
    }

    /// Adds `u r` inside the last term of a nested sum.
    pub fn inner(&mut self, u: f64, r: &'a [f64]) {
        assert!(self.base.is_some() && self.len > 0 && self.inner_len < MAX_INNER);
        self.inner[self.inner_len] = (u, r);
        self.inner_len += 1;
        self.terms[self.len - 1].2 = self.inner_len;
    }

    /// The inner terms of outer term `t` (none in a plain sum, whose ends are all 0).
    #[inline(always)]
    pub(crate) fn inner_of(&self, t: usize) -> &[(f64, &'a [f64])] {
        let start = if t == 0 { 0 } else { self.terms[t - 1].2 };
        &self.inner[start..self.terms[t].2]
    }

    /// The sum at bead `j`, as the passes form it.
    #[inline(always)]
    pub(crate) fn at(&self, j: usize) -> f64 {
        let mut acc = self.first[j];
        for t in 0..self.len {
            let (w, row, _) = self.terms[t];
            let s = match self.base {
                None => row[j],
                Some(base) => {
                    let mut s = base[j];
                    for &(u, r) in self.inner_of(t) {
                        s += u * r[j];
                    }
                    s
                }
            };
            acc += w * s;
        }
        acc
    }

    /// A bit for each outer term that has one inner term, when none has more (0 for a plain
    /// sum); `u32::MAX` otherwise.
    pub(crate) fn mask(&self) -> u32 {
        let mut mask = 0;
        for t in 0..self.len {
            match self.inner_of(t).len() {
                0 => {}
                1 => mask |= 1 << t,
                _ => return u32::MAX,
            }
        }
        mask
    }

    /// `(nested, terms, mask, velocity terms)`: what [`shapes!`] lists (0 velocity terms: no
    /// velocity sum).
    fn shape(&self, vs: Option<&Sum>) -> (bool, usize, u32, usize) {
        (
            self.base.is_some(),
            self.len,
            self.mask(),
            vs.map_or(0, |s| s.len),
        )
    }

    /// True when every row holds at least `m` beads.
    pub(crate) fn covers(&self, m: usize) -> bool {
        self.first.len() >= m
            && self.base.is_none_or(|b| b.len() >= m)
            && self.terms[..self.len]
                .iter()
                .all(|t| self.base.is_some() || t.1.len() >= m)
            && self.inner[..self.inner_len].iter().all(|t| t.1.len() >= m)
    }
}

/// Fewest beads a sweep must cover for the engines to take the one-pass stages. A one-pass
/// call has a larger fixed cost than a pass (its sums' set-up, and the fill and drain of its
/// pipelined sweep), which the rows it saves repay only on longer sweeps. The embedded pairs,
/// whose error estimate and dense output outweigh their stages at a few hundred beads, repay
/// it last, and they share this bound with the fixed-step engines (benches/README.md).
pub const ONE_PASS_MIN_BEADS: usize = 512;

/// What a one-pass stage writes besides the accelerations.
pub struct StageOut<'a> {
    /// The positions' row (`N` beads): bead `m` is read from it as the force kernel reads it
    /// (unless `sum_past_m`); beads `0..m` are overwritten by the sum when `store_x`.
    pub x: &'a mut [f64],
    /// Store the positions (the last stage of a step: `x'`).
    pub store_x: bool,
    /// Bead `m` (when `m < N`) is the sum's, not the row's: the sum covers `m + 1` beads (as
    /// when the passes form one bead more than the force kernel writes).
    pub sum_past_m: bool,
    /// A second sum stored into a row over beads `0..m` (the last stage of a step: `v'`).
    pub v: Option<(&'a Sum<'a>, &'a mut [f64])>,
}

impl Chain {
    /// True when the engines take the one-pass stages for a sweep of `m` beads: the chain has
    /// them ([`Chain::has_one_pass_stage`]) and `m` is at least [`ONE_PASS_MIN_BEADS`]. (The
    /// tableau must also have their shapes, [`has_straight_line`].)
    pub fn takes_one_pass(&self, m: usize) -> bool {
        m >= ONE_PASS_MIN_BEADS && self.has_one_pass_stage()
    }

    /// True when [`Chain::stage`] has a one-pass kernel for this chain at the kernels' level:
    /// the elastic Hertz law at AVX2 or AVX-512.
    pub fn has_one_pass_stage(&self) -> bool {
        let level = crate::simd::level();
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        avx2 && !self.is_damped()
            && matches!(self.law, crate::chain::law::ContactLaw::Hertz)
            && (level == Level::Avx2 || level == Level::Avx512)
    }

    /// One stage in one pass over beads `0..m`: `a[0..m] = accelerations(X)[0..m]` for the
    /// positions `X = xs` (and, when `m < N`, bead `m` as [`StageOut::sum_past_m`] says), bit
    /// for bit [`Chain::accelerations_prefix`] on `X` formed by the passes; and what `out`
    /// asks for. Panics unless [`Chain::has_one_pass_stage`] and [`has_straight_line`];
    /// `1 <= m <= N`.
    pub fn stage(&self, xs: &Sum, out: StageOut, a: &mut [f64], m: usize) {
        assert!(self.has_one_pass_stage(), "no one-pass stage kernel here");
        let shape = xs.shape(out.v.as_ref().map(|(s, _)| *s));
        assert!(straight_line(shape), "no one-pass kernel for this shape");
        let n = self.len();
        assert!(1 <= m && m <= n && out.x.len() == n && a.len() == n && xs.covers(m));
        assert!(!out.sum_past_m || m == n || xs.covers(m + 1));
        if let Some((vs, row)) = &out.v {
            assert!(vs.base.is_none() && vs.covers(m) && row.len() >= m);
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `has_one_pass_stage` checked that the CPU has AVX2.
        unsafe {
            if self.precompression != 0.0 {
                one_pass::<true>(shape, self, xs, out, a, m)
            } else {
                one_pass::<false>(shape, self, xs, out, a, m)
            }
        }
    }
}

/// True when a stage of this shape has a one-pass kernel (the engines use the one-pass
/// kernels only when all their stages have one).
pub fn has_straight_line(xs: &Sum, vs: Option<&Sum>) -> bool {
    straight_line(xs.shape(vs))
}

/// The shapes `(nested, terms, mask, velocity terms)` of [`Sum`] with a straight-line
/// kernel (see [`Sum::mask`]; 0 velocity terms: no velocity sum), and the dispatch to them.
macro_rules! shapes {
    ($( ($nested:literal, $nt:literal, $mask:literal, $nv:literal) ),* $(,)?) => {
        /// True when a [`Sum::shape`] has a one-pass kernel.
        fn straight_line(shape: (bool, usize, u32, usize)) -> bool {
            matches!(shape, $( ($nested, $nt, $mask, $nv) )|*)
        }

        /// # Safety
        /// The CPU must support AVX2.
        #[cfg(target_arch = "x86_64")]
        unsafe fn one_pass<const PRE: bool>(
            shape: (bool, usize, u32, usize),
            chain: &Chain,
            xs: &Sum,
            out: StageOut,
            a: &mut [f64],
            m: usize,
        ) {
            use super::avx2_stage::stage;
            match shape {
                $( ($nested, $nt, $mask, $nv) => {
                    stage::<PRE, $nested, $nt, $mask, $nv>(chain, xs, out, a, m)
                } )*
                _ => unreachable!("checked by Chain::stage"),
            }
        }
    };
}

// Runge-Kutta-Nyström stages of up to five terms and their step ends (`x'` of one term
// fewer or as many as `v'`: the last position weight of a tableau is often zero); the inner
// stages of the embedded pairs, up to eight terms (RKN6(4), DOPRI5; DOP853's reach ten and
// run the passes); and the stages and step end of subdiagonal Runge-Kutta tableaus
// (classical RK4: `V_1 = v`, then each `V_k = v + h a_k,k-1 A_k-1`).
shapes! {
    (false, 2, 0, 0), (false, 3, 0, 0), (false, 4, 0, 0), (false, 5, 0, 0),
    (false, 2, 0, 2), (false, 2, 0, 3), (false, 3, 0, 3), (false, 3, 0, 4),
    (false, 4, 0, 4), (false, 4, 0, 5), (false, 5, 0, 5),
    (false, 6, 0, 0), (false, 7, 0, 0), (false, 8, 0, 0),
    (true, 1, 0b0, 0), (true, 1, 0b1, 0),
    (true, 4, 0b1110, 4),
}
