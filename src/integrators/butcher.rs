//! Generic explicit Runge-Kutta and Runge-Kutta-Nyström engines for `x'' = a(x)`, driven by
//! their tableaus.
//!
//! **Runge-Kutta** on the first-order system `(x, v)' = (v, a(x))` with tableau `(A, b, c)`:
//! stage `i` has `X_i = x + h sum_j a_ij V_j`, `V_i = v + h sum_j a_ij A_j`, `A_i = a(X_i)`;
//! the step ends at `x' = x + h sum b_i V_i`, `v' = v + h sum b_i A_i`.
//!
//! **Runge-Kutta-Nyström** (Nyström 1925; Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, sec. II.14) with tableau
//! `(c, Abar, b, bbar)`: `X_i = x + c_i h v + h^2 sum_j abar_ij F_j`, `F_i = a(X_i)`;
//! `x' = x + h v + h^2 sum bbar_i F_i`, `v' = v + h sum b_i F_i`.
//!
//! Work per step, both engines: the first stage is at `x` itself (`c_1 = 0`, explicit), so its
//! force is `cur.a`, free; stages 2..s cost one evaluation each; `a(x')` costs one more and is
//! `next.a`, which the next step's first stage reuses. So `s` evaluations per step. Scratch
//! (one velocity and one acceleration vector per stage) is allocated in `start`, never in
//! `step`.
//!
//! Active region ([`super::active`]): when beads `active..N` of `cur` are exactly zero, stage
//! `i`'s force can set in motion at most bead `active + i - 1`, so every array of the step is
//! zero from bead `active + s` on; the engines sweep beads `0..min(active + s, N)` only, with
//! the same operations per bead (bitwise the full sweep; tests/bitwise_simd.rs).

use super::active::ActiveRegion;
use super::{FixedScheme, FixedStep, MethodInfo};
use crate::chain::Chain;
use crate::kernels::stage::{self, StageOut, Sum};
use crate::layout::{slot, PerBead};
use crate::state::State;

/// An explicit Runge-Kutta tableau; row `i` of `a` has `i` entries (strictly lower
/// triangular).
#[derive(Debug, Clone, PartialEq)]
pub struct ButcherTableau {
    /// Coefficients `a_ij`, row `i` with `i` entries.
    pub a: Vec<Vec<f64>>,
    /// Weights `b_i`.
    pub b: Vec<f64>,
    /// Nodes, computed as the row sums of `a` (the usual simplifying condition).
    pub c: Vec<f64>,
}

impl ButcherTableau {
    /// From the rows of `A` and the weights `b`; `c_i = sum_j a_ij`.
    pub fn explicit(a: Vec<Vec<f64>>, b: Vec<f64>) -> Self {
        assert!(
            a.len() == b.len() && a.iter().enumerate().all(|(i, r)| r.len() == i),
            "explicit tableau shape"
        );
        let c = a.iter().map(|r| r.iter().sum()).collect();
        ButcherTableau { a, b, c }
    }

    /// Number of stages `s`.
    pub fn stages(&self) -> usize {
        self.b.len()
    }
}

/// An explicit Runge-Kutta-Nyström tableau for `x'' = a(x)`; row `i` of `abar` has `i`
/// entries.
#[derive(Debug, Clone, PartialEq)]
pub struct NystromTableau {
    /// Nodes `c_i`, `c_1 = 0`.
    pub c: Vec<f64>,
    /// Position coefficients `abar_ij`, row `i` with `i` entries.
    pub abar: Vec<Vec<f64>>,
    /// Velocity weights.
    pub b: Vec<f64>,
    /// Position weights, computed as `bbar_i = b_i (1 - c_i)` (the simplifying assumption that
    /// holds for every RKN method derived from a collocation-type quadrature, HNW I, II.14).
    pub bbar: Vec<f64>,
}

impl NystromTableau {
    /// From the nodes, `abar` and the velocity weights `b`; `bbar_i = b_i (1 - c_i)`.
    pub fn new(c: Vec<f64>, abar: Vec<Vec<f64>>, b: Vec<f64>) -> Self {
        assert!(
            c.len() == b.len()
                && abar.len() == b.len()
                && abar.iter().enumerate().all(|(i, r)| r.len() == i),
            "explicit RKN tableau shape"
        );
        assert_eq!(c[0], 0.0, "explicit: the first stage is at x");
        let bbar = b.iter().zip(&c).map(|(b, c)| b * (1.0 - c)).collect();
        NystromTableau { c, abar, b, bbar }
    }

    /// Number of stages `s`.
    pub fn stages(&self) -> usize {
        self.b.len()
    }
}

/// Per-stage scratch vectors; index 0 is unused (stage 1 lives in `cur`).
/// Most terms a stage or step combination has here: the base, `v` or `a`, and one per stage.
const MAX_TERMS: usize = 16;

/// A linear combination `out[j] = ((first[j] + w_1 t_1[j]) + w_2 t_2[j]) + ...`, added in
/// this order (the bits of adding one term per pass), over `out.len()` beads in one pass,
/// eight beads at a time so that it vectorises, compiled for the widest SIMD level.
fn combine(out: &mut [f64], first: &[f64], terms: &[(f64, &[f64])]) {
    crate::dispatch!(crate::simd::level(), combine_in(out, first, terms))
}

#[inline(always)]
fn combine_in(out: &mut [f64], first: &[f64], terms: &[(f64, &[f64])]) {
    let len = out.len();
    let first = &first[..len];
    let mut j = 0;
    while j + 8 <= len {
        let mut acc = [0.0f64; 8];
        acc.copy_from_slice(&first[j..j + 8]);
        for &(w, t) in terms {
            let t = &t[j..j + 8];
            for l in 0..8 {
                acc[l] += w * t[l];
            }
        }
        out[j..j + 8].copy_from_slice(&acc);
        j += 8;
    }
    for j in j..len {
        let mut acc = first[j];
        for &(w, t) in terms {
            acc += w * t[j];
        }
        out[j] = acc;
    }
}

/// A fixed-capacity list of combination terms (no allocation in `step`).
struct Terms<'a> {
    items: [(f64, &'a [f64]); MAX_TERMS],
    len: usize,
}

impl<'a> Terms<'a> {
    fn new() -> Self {
        Terms {
            items: [(0.0, &[][..]); MAX_TERMS],
            len: 0,
        }
    }
    fn push(&mut self, w: f64, t: &'a [f64]) {
        self.items[self.len] = (w, t);
        self.len += 1;
    }
    fn get(&self) -> &[(f64, &'a [f64])] {
        &self.items[..self.len]
    }
}

/// Stage rows `1..stages` of `n` beads (row 0, the step's start, is the state's own), placed
/// in `slot` as the state's rows are (`crate::layout`): plain vectors of a power-of-two length
/// land a few bytes past a multiple of 4 KiB from each other, and a step end that loads three
/// of them while it stores into the next state was 1.17x slower at N 4096 than at 4000.
fn scratch(stages: usize, n: usize, slot: usize) -> Vec<PerBead> {
    (0..stages)
        .map(|i| PerBead::zeros(if i == 0 { 0 } else { n }, slot))
        .collect()
}

/// An explicit Runge-Kutta method: [`RkScheme`] in the fixed-step harness.
pub type RkMethod = FixedStep<RkScheme>;

/// One step of an explicit Runge-Kutta tableau (the scheme of [`RkMethod`]).
pub struct RkScheme {
    tab: ButcherTableau,
    /// Stage velocities `V_i` (the `x` slopes).
    vs: Vec<PerBead>,
    /// Stage accelerations `A_i`.
    fs: Vec<PerBead>,
    skip_inactive: bool,
    /// Every stage of the tableau has a one-pass kernel ([`one_pass_shapes`]).
    one_pass: bool,
}

impl RkMethod {
    /// The method `info` with tableau `tab` and step `dt`.
    pub fn new(info: &'static MethodInfo, tab: ButcherTableau, dt: f64) -> Self {
        Self::with_options(info, tab, dt, true)
    }

    /// `skip_inactive = false` sweeps every bead (for tests comparing the two).
    pub fn with_options(
        info: &'static MethodInfo,
        tab: ButcherTableau,
        dt: f64,
        skip_inactive: bool,
    ) -> Self {
        FixedStep::with_scheme(
            info,
            dt,
            RkScheme {
                one_pass: one_pass_shapes(&tab),
                tab,
                vs: Vec::new(),
                fs: Vec::new(),
                skip_inactive,
            },
        )
    }
}

impl RkScheme {
    fn ensure_scratch(&mut self, n: usize) {
        if self.fs.len() != self.tab.stages() || self.fs.get(1).is_some_and(|f| f.len() != n) {
            self.vs = scratch(self.tab.stages(), n, slot::V);
            self.fs = scratch(self.tab.stages(), n, slot::A);
        }
    }
}

impl FixedScheme for RkScheme {
    fn prepare(&mut self, n: usize) {
        self.ensure_scratch(n);
    }

    fn tracks_active(&self) -> bool {
        self.skip_inactive
    }

    fn advance(
        &mut self,
        chain: &Chain,
        h: f64,
        cur: &State,
        next: &mut State,
        region: &mut ActiveRegion,
    ) -> u64 {
        self.ensure_scratch(chain.len()); // no-op after `prepare`
        let s = self.tab.stages();
        let hi = sweep_bound(self.skip_inactive, s, chain.len(), next, region);
        if self.one_pass && chain.takes_one_pass(hi) {
            one_pass_step(&self.tab, chain, h, cur, next, &mut self.fs, hi);
        } else {
            self.advance_passes(chain, h, cur, next, hi);
        }
        if self.skip_inactive {
            region.grow(&next.x, &next.v, &next.a, hi);
        }
        s as u64
    }
}

impl RkScheme {
    /// The step as passes over rows: each stage's `X_i` and `V_i` formed into rows, then
    /// `a(X_i, V_i)`.
    fn advance_passes(&mut self, chain: &Chain, h: f64, cur: &State, next: &mut State, hi: usize) {
        let s = self.tab.stages();
        let (x0, v0, a0) = (&cur.x[..hi], &cur.v[..hi], &cur.a[..hi]);
        for i in 1..s {
            let row = &self.tab.a[i];
            let (vs_done, vs_rest) = self.vs.split_at_mut(i);
            // X_i = x + h a_i0 v + sum_k h a_ik V_k, V_i = v + h a_i0 a + sum_k h a_ik A_k.
            let (mut tx, mut tv) = (Terms::new(), Terms::new());
            // A zero weight adds nothing but a pass over a row (classical RK4's stages 3
            // and 4 have a_i0 = 0): skipped, as the other zero weights are.
            if row[0] != 0.0 {
                tx.push(h * row[0], v0);
                tv.push(h * row[0], a0);
            }
            for k in 1..i {
                let w = h * row[k];
                if w != 0.0 {
                    tx.push(w, &vs_done[k][..hi]);
                    tv.push(w, &self.fs[k][..hi]);
                }
            }
            combine(&mut next.x[..hi], x0, tx.get());
            combine(&mut vs_rest[0][..hi], v0, tv.get());
            // a(X_i, V_i): the elastic kernel itself unless the contacts are damped.
            chain.accelerations_xv_prefix(&next.x, &vs_rest[0], &mut self.fs[i], hi);
        }
        let b = &self.tab.b;
        let (mut tx, mut tv) = (Terms::new(), Terms::new());
        tx.push(h * b[0], v0);
        tv.push(h * b[0], a0);
        for (k, &bk) in b.iter().enumerate().skip(1) {
            let w = h * bk;
            if w != 0.0 {
                tx.push(w, &self.vs[k][..hi]);
                tv.push(w, &self.fs[k][..hi]);
            }
        }
        combine(&mut next.x[..hi], x0, tx.get());
        combine(&mut next.v[..hi], v0, tv.get());
        chain.accelerations_xv_prefix(&next.x, &next.v, &mut next.a, hi);
    }
}

/// The beads a step of `s` stages sweeps: the active region and the `s` beads beyond it that
/// its stages can set in motion (`skip_inactive`), else all `n`. Beads from there on of `next`
/// are zeroed: stage positions are formed in `next.x`, the stage arrays were never written
/// beyond any earlier bound, and the bound never shrinks.
fn sweep_bound(
    skip_inactive: bool,
    s: usize,
    n: usize,
    next: &mut State,
    region: &mut ActiveRegion,
) -> usize {
    let hi = if skip_inactive {
        (region.active + s).min(n)
    } else {
        n
    };
    region.prepare(next, hi);
    hi
}

/// `X_i = x + h a_i0 v + sum_k h a_ik V_k` (`i >= 1`) as a nested sum over `[x, v, a]` and the
/// stage accelerations `fs` (index 0 unused), zero weights skipped as the passes skip them.
fn rk_stage_sum<'a>(
    tab: &ButcherTableau,
    i: usize,
    h: f64,
    [x0, v0, a0]: [&'a [f64]; 3],
    fs: &[&'a [f64]],
) -> Sum<'a> {
    let row = &tab.a[i];
    let mut xs = Sum::nested(x0, v0);
    if row[0] != 0.0 {
        xs.push_nested(h * row[0]);
    }
    for (k, &a_ik) in row.iter().enumerate().skip(1) {
        let w = h * a_ik;
        if w != 0.0 {
            xs.push_nested(w);
            stage_velocity(&mut xs, &tab.a[k], h, a0, fs);
        }
    }
    xs
}

/// The step end `x' = x + h b_0 v + sum_k h b_k V_k`, `v' = v + h b_0 a + sum_k h b_k A_k`
/// (the first terms always added, the others when their weight is not zero, as the passes).
fn rk_end_sums<'a>(
    tab: &ButcherTableau,
    h: f64,
    [x0, v0, a0]: [&'a [f64]; 3],
    fs: &[&'a [f64]],
) -> (Sum<'a>, Sum<'a>) {
    let b = &tab.b;
    let mut xs = Sum::nested(x0, v0);
    let mut vs = Sum::plain(v0);
    xs.push_nested(h * b[0]);
    vs.push(h * b[0], a0);
    for (k, &bk) in b.iter().enumerate().skip(1) {
        let w = h * bk;
        if w != 0.0 {
            xs.push_nested(w);
            stage_velocity(&mut xs, &tab.a[k], h, a0, fs);
            vs.push(w, fs[k]);
        }
    }
    (xs, vs)
}

/// The sums of an engine's one-pass step: each stage's positions and the step end's `x'` and
/// `v'`, over the rows `[x, v, a]` of the step's start and the stage accelerations `fs`
/// (index 0 unused), with the operations of the engine's passes.
trait OnePassSums {
    fn stages(&self) -> usize;
    /// True when the sums fit a [`Sum`] (checked before any is built).
    fn fits(&self) -> bool;
    /// Stage `i >= 1`'s positions `X_i`.
    fn stage_sum<'a>(&self, i: usize, h: f64, base: [&'a [f64]; 3], fs: &[&'a [f64]]) -> Sum<'a>;
    /// `x'` and `v'`.
    fn end_sums<'a>(&self, h: f64, base: [&'a [f64]; 3], fs: &[&'a [f64]]) -> (Sum<'a>, Sum<'a>);
}

impl OnePassSums for ButcherTableau {
    fn stages(&self) -> usize {
        self.stages()
    }
    fn fits(&self) -> bool {
        // A nested sum of s outer terms holds at most s (s + 1) / 2 inner terms.
        let s = self.stages();
        s < stage::MAX_TERMS && s * (s + 1) / 2 <= stage::MAX_INNER
    }
    fn stage_sum<'a>(&self, i: usize, h: f64, base: [&'a [f64]; 3], fs: &[&'a [f64]]) -> Sum<'a> {
        rk_stage_sum(self, i, h, base, fs)
    }
    fn end_sums<'a>(&self, h: f64, base: [&'a [f64]; 3], fs: &[&'a [f64]]) -> (Sum<'a>, Sum<'a>) {
        rk_end_sums(self, h, base, fs)
    }
}

impl OnePassSums for NystromTableau {
    fn stages(&self) -> usize {
        self.stages()
    }
    fn fits(&self) -> bool {
        self.stages() + 1 < stage::MAX_TERMS
    }
    fn stage_sum<'a>(&self, i: usize, h: f64, base: [&'a [f64]; 3], fs: &[&'a [f64]]) -> Sum<'a> {
        rkn_stage_sum(self, i, h, base, fs)
    }
    fn end_sums<'a>(&self, h: f64, base: [&'a [f64]; 3], fs: &[&'a [f64]]) -> (Sum<'a>, Sum<'a>) {
        rkn_end_sums(self, h, base, fs)
    }
}

/// True when every stage of `tab`, and its step end, has a one-pass kernel (the shapes
/// depend on the tableau's zeros only).
fn one_pass_shapes<T: OnePassSums>(tab: &T) -> bool {
    let s = tab.stages();
    if !tab.fits() {
        return false;
    }
    let fs = [&[][..]; stage::MAX_TERMS];
    let base = [&[][..]; 3];
    (1..s).all(|i| stage::has_straight_line(&tab.stage_sum(i, 1.0, base, &fs[..i]), None)) && {
        let (xs, vs) = tab.end_sums(1.0, base, &fs[..s]);
        stage::has_straight_line(&xs, Some(&vs))
    }
}

/// A step, bit for bit the engine's passes, with each stage in one pass ([`Chain::stage`]):
/// `X_i` formed in registers and never stored (for Runge-Kutta, each `V_k` in it formed
/// there again from `v` and the stage accelerations, so that no `V_i` is stored either:
/// elastic chains, whose forces do not read `V_i`); the last sweep writes `x'`, `v'`, `a'`.
#[allow(clippy::too_many_arguments)]
fn one_pass_step<T: OnePassSums>(
    tab: &T,
    chain: &Chain,
    h: f64,
    cur: &State,
    next: &mut State,
    fs: &mut [PerBead],
    hi: usize,
) {
    let base = [&cur.x[..hi], &cur.v[..hi], &cur.a[..hi]];
    for i in 1..tab.stages() {
        let (fs_done, fs_rest) = fs.split_at_mut(i);
        let xs = tab.stage_sum(i, h, base, rows(fs_done, hi).get());
        let out = StageOut {
            x: &mut next.x,
            store_x: false,
            sum_past_m: false,
            v: None,
        };
        chain.stage(&xs, out, &mut fs_rest[0], hi);
    }
    let (xs, vs) = tab.end_sums(h, base, rows(fs, hi).get());
    let out = StageOut {
        x: &mut next.x,
        store_x: true,
        sum_past_m: false,
        v: Some((&vs, &mut next.v)),
    };
    chain.stage(&xs, out, &mut next.a, hi);
}

/// Adds the inner terms of a stage velocity `V_k = v + h a_k0 a + sum_j h a_kj A_j` (`row` is
/// row `k` of the tableau) to the last term of `xs`, zero weights skipped as the pass forming
/// `V_k` skips them.
fn stage_velocity<'a>(xs: &mut Sum<'a>, row: &[f64], h: f64, a0: &'a [f64], fs: &[&'a [f64]]) {
    if row[0] != 0.0 {
        xs.inner(h * row[0], a0);
    }
    for (j, f) in fs.iter().enumerate().take(row.len()).skip(1) {
        let w = h * row[j];
        if w != 0.0 {
            xs.inner(w, f);
        }
    }
}

/// The first `hi` beads of each stage row (index 0, unused, empty), without allocating.
fn rows(fs: &[PerBead], hi: usize) -> Rows<'_> {
    let mut r = Rows {
        items: [&[][..]; MAX_TERMS],
        len: fs.len(),
    };
    for (k, f) in fs.iter().enumerate().skip(1) {
        r.items[k] = &f[..hi];
    }
    r
}

/// Stage rows borrowed as slices (see [`rows`]).
struct Rows<'a> {
    items: [&'a [f64]; MAX_TERMS],
    len: usize,
}

impl<'a> Rows<'a> {
    fn get(&self) -> &[&'a [f64]] {
        &self.items[..self.len]
    }
}

/// An explicit Runge-Kutta-Nyström method: [`RknScheme`] in the fixed-step harness.
pub type RknMethod = FixedStep<RknScheme>;

/// One step of an explicit Runge-Kutta-Nyström tableau (the scheme of [`RknMethod`]).
pub struct RknScheme {
    tab: NystromTableau,
    /// Stage accelerations `F_i`.
    fs: Vec<PerBead>,
    skip_inactive: bool,
    /// Every stage of the tableau has a one-pass kernel ([`one_pass_shapes`]).
    one_pass: bool,
}

impl RknMethod {
    /// The method `info` with tableau `tab` and step `dt`.
    pub fn new(info: &'static MethodInfo, tab: NystromTableau, dt: f64) -> Self {
        Self::with_options(info, tab, dt, true)
    }

    /// `skip_inactive = false` sweeps every bead (for tests comparing the two).
    pub fn with_options(
        info: &'static MethodInfo,
        tab: NystromTableau,
        dt: f64,
        skip_inactive: bool,
    ) -> Self {
        FixedStep::with_scheme(
            info,
            dt,
            RknScheme {
                one_pass: one_pass_shapes(&tab),
                tab,
                fs: Vec::new(),
                skip_inactive,
            },
        )
    }
}

impl RknScheme {
    fn ensure_scratch(&mut self, n: usize) {
        if self.fs.len() != self.tab.stages() || self.fs.get(1).is_some_and(|f| f.len() != n) {
            self.fs = scratch(self.tab.stages(), n, slot::A);
        }
    }
}

impl FixedScheme for RknScheme {
    fn prepare(&mut self, n: usize) {
        self.ensure_scratch(n);
    }

    fn tracks_active(&self) -> bool {
        self.skip_inactive
    }

    fn advance(
        &mut self,
        chain: &Chain,
        h: f64,
        cur: &State,
        next: &mut State,
        region: &mut ActiveRegion,
    ) -> u64 {
        self.ensure_scratch(chain.len()); // no-op after `prepare`
        let s = self.tab.stages();
        let hi = sweep_bound(self.skip_inactive, s, chain.len(), next, region);
        if self.one_pass && chain.takes_one_pass(hi) {
            one_pass_step(&self.tab, chain, h, cur, next, &mut self.fs, hi);
        } else {
            self.advance_passes(chain, h, cur, next, hi);
        }
        if self.skip_inactive {
            region.grow(&next.x, &next.v, &next.a, hi);
        }
        s as u64
    }
}

impl RknScheme {
    /// The step as passes over rows: each stage's `X_i` formed into a row, then `a(X_i)`.
    fn advance_passes(&mut self, chain: &Chain, h: f64, cur: &State, next: &mut State, hi: usize) {
        let h2 = h * h;
        let s = self.tab.stages();
        let (x0, v0, a0) = (&cur.x[..hi], &cur.v[..hi], &cur.a[..hi]);
        for i in 1..s {
            let row = &self.tab.abar[i];
            // X_i = (x + c_i h v) + h^2 abar_i0 a + sum_k h^2 abar_ik F_k.
            let mut tx = Terms::new();
            tx.push(self.tab.c[i] * h, v0);
            tx.push(h2 * row[0], a0);
            let (fs_done, fs_rest) = self.fs.split_at_mut(i);
            for k in 1..i {
                let w = h2 * row[k];
                if w != 0.0 {
                    tx.push(w, &fs_done[k][..hi]);
                }
            }
            combine(&mut next.x[..hi], x0, tx.get());
            chain.accelerations_prefix(&next.x, &mut fs_rest[0], hi);
        }
        // x' = (x + h v) + h^2 sum bbar_k F_k (zero weights skipped), v' = v + h sum b_k F_k
        // (every term added, as the plain passes did).
        let (mut tx, mut tv) = (Terms::new(), Terms::new());
        tx.push(h, v0);
        tx.push(h2 * self.tab.bbar[0], a0);
        tv.push(h * self.tab.b[0], a0);
        for k in 1..s {
            let (wa, wb) = (h2 * self.tab.bbar[k], h * self.tab.b[k]);
            if wa != 0.0 {
                tx.push(wa, &self.fs[k][..hi]);
            }
            tv.push(wb, &self.fs[k][..hi]);
        }
        combine(&mut next.x[..hi], x0, tx.get());
        combine(&mut next.v[..hi], v0, tv.get());
        chain.accelerations_prefix(&next.x, &mut next.a, hi);
    }
}

/// `X_i = (x + c_i h v) + h^2 abar_i0 a + sum_k h^2 abar_ik F_k` (`i >= 1`; the first two
/// terms always added, the others when their weight is not zero, as the passes).
fn rkn_stage_sum<'a>(
    tab: &NystromTableau,
    i: usize,
    h: f64,
    [x0, v0, a0]: [&'a [f64]; 3],
    fs: &[&'a [f64]],
) -> Sum<'a> {
    let (row, h2) = (&tab.abar[i], h * h);
    let mut xs = Sum::plain(x0);
    xs.push(tab.c[i] * h, v0);
    xs.push(h2 * row[0], a0);
    for k in 1..i {
        let w = h2 * row[k];
        if w != 0.0 {
            xs.push(w, fs[k]);
        }
    }
    xs
}

/// The step end `x' = (x + h v) + h^2 sum bbar_k F_k` (zero weights skipped) and
/// `v' = v + h sum b_k F_k` (every term), as the passes form them.
fn rkn_end_sums<'a>(
    tab: &NystromTableau,
    h: f64,
    [x0, v0, a0]: [&'a [f64]; 3],
    fs: &[&'a [f64]],
) -> (Sum<'a>, Sum<'a>) {
    let h2 = h * h;
    let mut xs = Sum::plain(x0);
    let mut vs = Sum::plain(v0);
    xs.push(h, v0);
    xs.push(h2 * tab.bbar[0], a0);
    vs.push(h * tab.b[0], a0);
    for (k, &f) in fs.iter().enumerate().take(tab.stages()).skip(1) {
        let (wa, wb) = (h2 * tab.bbar[k], h * tab.b[k]);
        if wa != 0.0 {
            xs.push(wa, f);
        }
        vs.push(wb, f);
    }
    (xs, vs)
}

#[cfg(test)]
mod tests {
    use crate::integrators::{Scheme, METHODS};

    fn close(name: &str, got: f64, want: f64) {
        // Rational coefficients rounded to f64 and summed over <= 4 stages: a few ulps.
        assert!((got - want).abs() < 1e-15, "{name}: {got} != {want}");
    }

    /// The registry's Runge-Kutta(-Nyström) tableaus run one pass per stage where the
    /// kernels have one (a new shape of tableau would silently fall back to the passes); a
    /// tableau with full rows has none.
    #[test]
    fn registry_tableaus_have_one_pass_stages() {
        for m in METHODS {
            match m.scheme {
                Scheme::RungeKutta(t) => assert!(super::one_pass_shapes(&t()), "{}", m.info.name),
                Scheme::Nystrom(t) => assert!(super::one_pass_shapes(&t()), "{}", m.info.name),
                _ => {}
            }
        }
        let three_eighths = super::ButcherTableau::explicit(
            vec![
                vec![],
                vec![1.0 / 3.0],
                vec![-1.0 / 3.0, 1.0],
                vec![1.0, -1.0, 1.0],
            ],
            vec![1.0 / 8.0, 3.0 / 8.0, 3.0 / 8.0, 1.0 / 8.0],
        );
        assert!(!super::one_pass_shapes(&three_eighths));
    }

    /// The eight order conditions of an order-4 Runge-Kutta method (the Butcher trees up
    /// to order 4; Hairer, Nørsett & Wanner I, sec. II.2), with `c` the row sums, for every
    /// Runge-Kutta tableau of the registry that claims order 4 or more.
    #[test]
    fn rk4_order_conditions() {
        let tables: Vec<_> = METHODS
            .iter()
            .filter_map(|m| match m.scheme {
                Scheme::RungeKutta(t) if m.info.order >= 4 => Some(t()),
                _ => None,
            })
            .collect();
        assert!(!tables.is_empty(), "rk4 is in the registry");
        for t in tables {
            rk_order4(&t);
        }
    }

    fn rk_order4(t: &super::ButcherTableau) {
        let s = t.stages();
        let (a, b, c) = (&t.a, &t.b, &t.c);
        let aij = |i: usize, j: usize| if j < i { a[i][j] } else { 0.0 };
        let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
        close("b", sum(&|i| b[i]), 1.0);
        close("bc", sum(&|i| b[i] * c[i]), 1.0 / 2.0);
        close("bc2", sum(&|i| b[i] * c[i] * c[i]), 1.0 / 3.0);
        close(
            "bac",
            sum(&|i| b[i] * sum(&|j| aij(i, j) * c[j])),
            1.0 / 6.0,
        );
        close("bc3", sum(&|i| b[i] * c[i].powi(3)), 1.0 / 4.0);
        close(
            "bcac",
            sum(&|i| b[i] * c[i] * sum(&|j| aij(i, j) * c[j])),
            1.0 / 8.0,
        );
        close(
            "bac2",
            sum(&|i| b[i] * sum(&|j| aij(i, j) * c[j] * c[j])),
            1.0 / 12.0,
        );
        close(
            "baac",
            sum(&|i| b[i] * sum(&|j| aij(i, j) * sum(&|k| aij(j, k) * c[k]))),
            1.0 / 24.0,
        );
    }

    /// Order conditions of an RKN method for `y'' = f(y)` up to order 4 (the Nyström trees;
    /// HNW I, sec. II.14): for `b` the trees of order <= 4, for `bbar` those of order <= 3 plus the
    /// one of order 4, which the simplifying assumption `bbar = b (1 - c)` makes redundant
    /// but which we check anyway. Row sums of `abar` must be `c^2 / 2`. For every
    /// Runge-Kutta-Nyström tableau of the registry that claims order 4 or more.
    #[test]
    fn rkn4_order_conditions() {
        let tables: Vec<_> = METHODS
            .iter()
            .filter_map(|m| match m.scheme {
                Scheme::Nystrom(t) if m.info.order >= 4 => Some(t()),
                _ => None,
            })
            .collect();
        assert!(!tables.is_empty(), "rkn4 is in the registry");
        for t in tables {
            rkn_order4(&t);
        }
    }

    fn rkn_order4(t: &super::NystromTableau) {
        let s = t.stages();
        let (a, b, bb, c) = (&t.abar, &t.b, &t.bbar, &t.c);
        let aij = |i: usize, j: usize| if j < i { a[i][j] } else { 0.0 };
        let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(f).sum::<f64>();
        for (i, &ci) in c.iter().enumerate() {
            close("abar row sum", sum(&|j| aij(i, j)), ci * ci / 2.0);
        }
        close("b", sum(&|i| b[i]), 1.0);
        close("bc", sum(&|i| b[i] * c[i]), 1.0 / 2.0);
        close("bc2", sum(&|i| b[i] * c[i] * c[i]), 1.0 / 3.0);
        close("bc3", sum(&|i| b[i] * c[i].powi(3)), 1.0 / 4.0);
        close("b abar", sum(&|i| b[i] * sum(&|j| aij(i, j))), 1.0 / 6.0);
        close(
            "b c abar",
            sum(&|i| b[i] * c[i] * sum(&|j| aij(i, j))),
            1.0 / 8.0,
        );
        close(
            "b abar c",
            sum(&|i| b[i] * sum(&|j| aij(i, j) * c[j])),
            1.0 / 24.0,
        );
        close("bbar", sum(&|i| bb[i]), 1.0 / 2.0);
        close("bbar c", sum(&|i| bb[i] * c[i]), 1.0 / 6.0);
        close("bbar c2", sum(&|i| bb[i] * c[i] * c[i]), 1.0 / 12.0);
        close(
            "bbar abar",
            sum(&|i| bb[i] * sum(&|j| aij(i, j))),
            1.0 / 24.0,
        );
    }
}
