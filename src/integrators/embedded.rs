//! Adaptive embedded Runge-Kutta(-Nyström) pairs for `x'' = a(x)`, in granchain's hot-loop
//! style: flat arrays, one pass per stage weight, no allocation in `step`, FSAL, every force
//! evaluation counted (rejected attempts included).
//!
//! # One engine for RK and RKN pairs
//!
//! An explicit Runge-Kutta method `(A, b, bhat)` applied to `(x, v)' = (v, a(x))` has stage
//! positions `X_i = x + c_i h v + h^2 sum_k (A^2)_ik F_k` and ends at
//! `x' = x + h v + h^2 sum_k (bA)_k F_k`, `v' = v + h sum_k b_k F_k` (substitute the stage
//! velocities `V_j = v + h sum_k a_jk F_k`). So every RK pair *is* a Runge-Kutta-Nyström pair
//! with `abar = A^2`, position weights `bA` and velocity weights `b` ([`NystromPair::from_rk`]);
//! native RKN pairs (Dormand, El-Mikkawy & Prince) come with their own `abar`. The engine only
//! stores the stage accelerations `F_k` (no stage velocities).
//!
//! # Work per attempt (the count `tests/adaptive_methods.rs` checks exactly)
//!
//! Every pair here has `c_1 = 0` (stage 1 is `a(x)`, the previous step's end acceleration:
//! free) and a last stage at `x'` itself (FSAL: `c_s = 1`, `abar_s = ` position weights), whose
//! value is `a(x')`, the end acceleration the state must carry anyway. An attempt costs the
//! `s - 2` middle stages, plus the last one when the error estimate needs it (Dormand-Prince
//! 5(4)) or when the step is accepted. Hence, with `A` accepted and `R` rejected attempts:
//! `evaluations = (s - 1) A + (s - 1 - [error does not use stage s]) R` (an attempt discarded
//! to land on a release, counted in `rejected_steps`, was complete and costs `s - 1`). Observer
//! sub-steps cost no evaluation (below), unless `Options::substep_forces` asks for one each.
//!
//! # Error norm and tolerances
//!
//! Weighted RMS over all 2N components, as diffsol's (and Hairer's) controllers:
//! `err^2 = 1/(2N) sum_j [(ex_j / sx_j)^2 + (ev_j / sv_j)^2]`, with
//! `sx_j = atol_x + rtol max(|x_j|, |x'_j|)` and `sv_j = atol_v + rtol max(|v_j|, |v'_j|)`.
//! `atol_x, atol_v` come from [`super::scales::tolerances`], the same as for the
//! diffsol methods: `atol_x = settings.atol` or `rtol delta_max` (two-body maximum overlap of
//! the fastest bead with its neighbour), `atol_v = atol_x / (delta_max / v)` = `rtol v` by
//! default, i.e. each half of the state is held to the same fraction of its natural scale.
//! DOP853 combines its 5th- and 3rd-order estimates as Hairer does:
//! `err = e5^2 / sqrt(e5^2 + 0.01 e3^2)` (both as RMS).
//!
//! # Controller
//!
//! `h_new = h min(fac_max, max(fac_min, 0.9 err^{-1/(q+1)}))`, `q` the lower order of the
//! pair; after a rejection the factor is capped at 1 for the next proposal (no growth right
//! after a rejection). The first step is `settings.dt`. A step shortened to land on `t_max`
//! does not shrink the next proposal.
//!
//! # What the observers see
//!
//! Observers interpolate each step they are given with cubic Hermite polynomials from
//! `(x, v, a)` at both ends. Over a long step of a high-order pair that cubic is much less
//! accurate than the step. So each accepted step is handed over as `m` sub-steps whose inner
//! ends are points of the quintic Hermite interpolant of the step (from `x, v, a` at both ends;
//! order 6 in the positions, 5 in the velocities, 4 in the accelerations; no extra stages).
//! Substituting the step's own `x1 - x0 - h v0 = h^2 sum bx_k F_k` and
//! `h (v1 - v0) = h^2 sum bv_k F_k`, the quintic is written in *stage form*,
//! `x = x0 + theta h v0 + h^2 sum wx_k F_k`, `v = v0 + h sum wv_k F_k`, `a = sum wa_k F_k`:
//! the same polynomial, but without the `1/h` and `1/h^2` that amplify the rounding of
//! `x1 - x0`, so a bead in free flight (all its `F_k` exactly zero) interpolates to exactly
//! `a = 0` and the zero region ahead of the pulse stays exactly zero.
//!
//! An inner point's `a` is the quintic's second derivative, not `accelerations(x)`
//! (`Integrator::interpolated()` is true for it). What reads it: the peak observer (the sign
//! change of `a` marks a velocity maximum, and `a` is `dv/dt` of its cubic), the series and
//! snapshot observers (`dv/dt` of their cubics); the invariants are not sampled there (the
//! driver skips interpolated points), the contacts observer reads `x` and `v` only, and no
//! caller reads `final_state.a` (a run stopped on a peak may end on an inner point). Measured
//! against a fresh force evaluation per inner point (`Options::substep_forces`, the former
//! behaviour) on the bead-100 task: the same first-peak errors to 2 digits (rkn64 rtol 2e-7:
//! 6.00e-7 vs 6.01e-7, 3e-8: 2.90e-8 vs 3.18e-8) with 1350 of 3590 evaluations fewer. One
//! exception: where a bead's velocity is below its absolute tolerance `atol_v` at both ends
//! (the precursor ahead of the pulse, which grows by orders of magnitude inside one step and
//! which the controller does not resolve), the quintic's `a` is not sign-faithful (its weight
//! of the last stage is negative at mid-step) and gave ~2200 spurious "maxima" per bead-100
//! run, each a root search in the peak observer (twice the run's wall time); there `a` is
//! interpolated linearly between the ends, which keeps its sign.
//!
//! `m` is chosen per step (`substeps = 0`, the default): the cubic and the quintic are
//! compared at the step's midpoint in the step's own error norm (weighted RMS over the 2N
//! components, the same weights and tolerances as the controller), and `m = ceil(d^{1/4})`
//! (the cubic's error falls as `m^-4`), at most 16; or fixed by the constructor. A max-norm
//! comparison (the former rule) is stricter than the step's own accuracy by about the square
//! root of the number of beads the pulse spans: on the bead-100 task it handed out 1732 steps
//! for 404 accepted ones at rtol 2e-7, the RMS rule 985, with first-peak errors of the same
//! size (4.1e-7 vs 6.0e-7; 3e-8: 6.3e-8 vs 2.9e-8); a further 10x looser criterion gave
//! 9.2e-7 at rtol 1e-7 and m = 1 gave 2e-5 (the cubic's error then dominates).
//!
//! # Release landing (option)
//!
//! With `land_releases`, an accepted step in which some contact's overlap falls through zero
//! (a release, or a re-opening in a scattered tail) is discarded (counted as rejected, its
//! evaluations counted) and retaken shorter so that it ends at the earliest such root of the
//! quintic Hermite of the overlap. The next step then starts on the kink instead of straddling
//! it.

// The per-bead loops index several arrays of one length at once; plain indices keep them
// readable and vectorise as well as zips.
#![allow(clippy::needless_range_loop)]

use super::active::ActiveRegion;
use super::scales::tolerances;
use super::{Counters, Integrator, MethodInfo, Settings};

use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;

/// An explicit embedded Runge-Kutta-Nyström pair for `x'' = a(x)` (FSAL form).
#[derive(Debug, Clone, PartialEq)]
pub struct NystromPair {
    /// Nodes; `c[0] = 0`, `c[s-1] = 1`.
    pub c: Vec<f64>,
    /// Row `i` has `i` entries: `X_i = x + c_i h v + h^2 sum_k abar_ik F_k`. The last row
    /// equals `bx` (the last stage is at `x'`).
    pub abar: Vec<Vec<f64>>,
    /// Position weights of the propagated solution: `x' = x + h v + h^2 sum bx_k F_k`.
    pub bx: Vec<f64>,
    /// Velocity weights: `v' = v + h sum bv_k F_k`.
    pub bv: Vec<f64>,
    /// Position error weights (`bx - bx_hat`).
    pub ex: Vec<f64>,
    /// Velocity error weights (`bv - bv_hat`).
    pub ev: Vec<f64>,
    /// A second (lower-order) estimate, combined as in DOP853.
    pub e3: Option<(Vec<f64>, Vec<f64>)>,
    /// Order of the propagated solution and of the embedded one.
    pub order: u32,
    pub embedded_order: u32,
    /// Step factor clamps.
    pub fac_min: f64,
    pub fac_max: f64,
}

impl NystromPair {
    /// The Nyström form of an explicit RK pair `(A, b, bhat)` (rows of `A` strictly lower
    /// triangular, `c` = row sums) whose last stage is at the new point (`A_s = b`).
    pub fn from_rk(a: &[Vec<f64>], b: &[f64], bhat: &[f64], order: u32, emb: u32) -> Self {
        let s = b.len();
        assert!(a.len() == s && bhat.len() == s);
        let at = |i: usize, j: usize| if j < a[i].len() { a[i][j] } else { 0.0 };
        let c: Vec<f64> = a.iter().map(|r| r.iter().sum()).collect();
        let abar = (0..s)
            .map(|i| {
                (0..i)
                    .map(|k| (0..i).map(|j| at(i, j) * at(j, k)).sum())
                    .collect()
            })
            .collect();
        let ba = |w: &[f64]| -> Vec<f64> {
            (0..s)
                .map(|k| (0..s).map(|j| w[j] * at(j, k)).sum())
                .collect()
        };
        let bx = ba(b);
        let bxh = ba(bhat);
        NystromPair {
            c,
            abar,
            ex: bx.iter().zip(&bxh).map(|(p, q)| p - q).collect(),
            ev: b.iter().zip(bhat).map(|(p, q)| p - q).collect(),
            bx,
            bv: b.to_vec(),
            e3: None,
            order,
            embedded_order: emb,
            fac_min: 0.2,
            fac_max: 10.0,
        }
    }

    pub fn stages(&self) -> usize {
        self.c.len()
    }

    /// Whether the error estimate needs the last stage `a(x')`.
    pub fn error_uses_last(&self) -> bool {
        let l = self.stages() - 1;
        let e3 = self
            .e3
            .as_ref()
            .is_some_and(|(x, v)| x[l] != 0.0 || v[l] != 0.0);
        self.ex[l] != 0.0 || self.ev[l] != 0.0 || e3
    }

    /// Force evaluations of `complete` attempts (accepted, or discarded for a landing) and of
    /// `rejected` ones (failed the error test); observer sub-steps excluded.
    pub fn evaluations(&self, complete: u64, rejected: u64) -> u64 {
        let s = self.stages() as u64;
        let r = if self.error_uses_last() { s - 1 } else { s - 2 };
        (s - 1) * complete + r * rejected
    }
}

/// Options of the engine (default: sub-steps chosen per step, no landing).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Options {
    /// Observer sub-steps per accepted step; 0 chooses them per step (see module docs).
    pub substeps: u32,
    /// End steps on contact releases.
    pub land_releases: bool,
    /// Sweep every bead in every stage (no active region); the same bits, slower. For the
    /// test that compares the two.
    pub full_sweep: bool,
    /// Give each inner sub-step point `a = accelerations(x)` (one counted force evaluation
    /// each) instead of the quintic's second derivative (module docs). For the study that
    /// compares the two.
    pub substep_forces: bool,
}

/// Statistics the counters do not hold.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EngineStats {
    /// Accepted steps (internal, not sub-steps).
    pub accepted: u64,
    /// Attempts rejected by the error test.
    pub error_rejections: u64,
    /// Accepted attempts discarded to land on a release.
    pub landings: u64,
    /// Evaluations for observer sub-steps.
    pub substep_evaluations: u64,
    /// Observer sub-steps handed out beyond the step ends.
    pub substeps: u64,
}

/// An embedded pair behind the [`Integrator`] trait.
pub struct Embedded {
    info: &'static MethodInfo,
    pair: NystromPair,
    settings: Settings,
    opts: Options,
    n: usize,
    atol_x: f64,
    atol_v: f64,
    /// Proposed next step size.
    h: f64,
    /// The previous attempt was rejected (no growth).
    after_reject: bool,
    /// Stage accelerations, stage-major (`s * n`).
    fs: Vec<f64>,
    /// Stage position scratch.
    xs: Vec<f64>,
    /// Start of the current step.
    x0: Vec<f64>,
    v0: Vec<f64>,
    t0: f64,
    /// End of the current step (a = last stage).
    end: State,
    /// Sub-step bookkeeping: `m` for the current step, `sub` handed so far.
    m: u32,
    sub: u32,
    /// Contact landed on by the last step (ignored once).
    landed: Option<usize>,
    stats: EngineStats,
    /// Active region: beads `act..n` are exactly zero in `x0`, `v0`, `fs[0]` (the start of
    /// the next internal step; `n` with `full_sweep`).
    act: usize,
    /// Per-bead loop bound of the current internal step, `min(act + s, n)` (module docs).
    bound: usize,
    /// Beads `front..n` are exactly zero at both ends of the current internal step (`act`,
    /// or found by a scan with `full_sweep`), so at its inner points too.
    front: usize,
    /// Reported active length: the largest over every state handed out (monotone).
    hand: usize,
    /// Which beads of the driver's two buffers are known to be zero.
    region: ActiveRegion,
}

impl Embedded {
    pub fn new(info: &'static MethodInfo, pair: NystromPair, s: &Settings, opts: Options) -> Self {
        Embedded {
            info,
            pair,
            settings: *s,
            opts,
            n: 0,
            atol_x: 0.0,
            atol_v: 0.0,
            h: s.dt,
            after_reject: false,
            fs: Vec::new(),
            xs: Vec::new(),
            x0: Vec::new(),
            v0: Vec::new(),
            t0: 0.0,
            end: State::zeros(0),
            m: 1,
            sub: 1,
            landed: None,
            stats: EngineStats::default(),
            act: 0,
            front: 0,
            bound: 0,
            hand: 0,
            region: ActiveRegion::default(),
        }
    }

    pub fn pair(&self) -> &NystromPair {
        &self.pair
    }

    pub fn stats(&self) -> EngineStats {
        self.stats
    }

    /// Beads whose stage accelerations are computed this step, `min(act + s - 1, n)`: stage
    /// `k` can set in motion at most bead `act + k - 1` (module docs).
    fn kernel_bound(&self) -> usize {
        (self.act + self.pair.stages() - 1).min(self.n)
    }

    fn stage(&self, i: usize) -> &[f64] {
        &self.fs[i * self.n..(i + 1) * self.n]
    }

    /// One attempt of size `h` from (x0, v0, fs[0]). Returns the error norm; on return
    /// `end.x` holds `x'` and `end.v` the velocity without the last stage's term (unless the
    /// error uses it, then complete); [`Embedded::finish`] completes an accepted attempt.
    fn attempt(&mut self, chain: &Chain, h: f64, counters: &mut Counters) -> f64 {
        let n = self.n;
        let s = self.pair.stages();
        let h2 = h * h;
        let (b, ka) = (self.bound, self.kernel_bound());
        for i in 1..s - 1 {
            let (done, rest) = self.fs.split_at_mut(i * n);
            positions(
                &self.x0,
                &self.v0,
                done,
                n,
                &self.pair.abar[i],
                self.pair.c[i] * h,
                h2,
                &mut self.xs[..b],
            );
            chain.accelerations_prefix(&self.xs, &mut rest[..n], ka);
            counters.force_evaluations += 1;
        }
        // x' (the last stage's position).
        positions(
            &self.x0,
            &self.v0,
            &self.fs,
            n,
            &self.pair.bx[..s - 1],
            h,
            h2,
            &mut self.end.x[..b],
        );
        if self.pair.error_uses_last() {
            self.eval_last(chain, counters);
        }
        self.error(h)
    }

    fn eval_last(&mut self, chain: &Chain, counters: &mut Counters) {
        let n = self.n;
        let l = self.pair.stages() - 1;
        let ka = self.kernel_bound();
        chain.accelerations_prefix(&self.end.x, &mut self.fs[l * n..(l + 1) * n], ka);
        counters.force_evaluations += 1;
    }

    /// Error norm of the attempt (stages 0..s-1 valid as the pair needs).
    fn error(&mut self, h: f64) -> f64 {
        let n = self.n;
        let b = self.bound;
        let s = self.pair.stages();
        let (rtol, ax, av) = (self.settings.rtol, self.atol_x, self.atol_v);
        let h2 = h * h;
        // Velocity at the end (needed for the weights) into end.v.
        let l = s - 1;
        let last_ok = self.pair.error_uses_last();
        let bv = &self.pair.bv;
        for j in 0..b {
            self.end.v[j] = self.v0[j];
        }
        for (k, &w) in bv.iter().enumerate() {
            if w == 0.0 || (k == l && !last_ok) {
                continue;
            }
            let w = h * w;
            let fk = &self.fs[k * n..k * n + b];
            for j in 0..b {
                self.end.v[j] += w * fk[j];
            }
        }
        // Sum of squares in LANES fixed lanes (bead j in lane j % LANES), combined in a fixed
        // order: the same bits for any loop length beyond the non-zero beads (zeros add
        // exactly nothing), so the active region does not change the norm.
        let est = |ex: &[f64], ev: &[f64]| -> f64 {
            let mut acc = [0.0f64; LANES];
            let (mut wx, mut wv) = ([0.0f64; MAX_STAGES], [0.0f64; MAX_STAGES]);
            for k in 0..ex.len() {
                wx[k] = h2 * ex[k];
                wv[k] = h * ev[k];
            }
            let fs = &self.fs;
            let (x0, x1) = (&self.x0[..b], &self.end.x[..b]);
            let (v0, v1) = (&self.v0[..b], &self.end.v[..b]);
            crate::dispatch!(crate::simd::level(), {
                scaled_sumsq(&mut acc, x0, x1, fs, n, &wx[..ex.len()], ax, rtol);
                scaled_sumsq(&mut acc, v0, v1, fs, n, &wv[..ev.len()], av, rtol);
            });
            crate::chain::combine_lanes(&acc)
        };
        let e5 = est(&self.pair.ex, &self.pair.ev);
        match &self.pair.e3 {
            None => (e5 / (2 * n) as f64).sqrt(),
            Some((ex3, ev3)) => {
                let e3 = est(ex3, ev3);
                let deno = e5 + 0.01 * e3;
                if deno > 0.0 {
                    e5 / ((2 * n) as f64 * deno).sqrt()
                } else {
                    0.0
                }
            }
        }
    }

    /// Complete an accepted attempt: `a(x')` (if not yet), `v'`, `end.a`, `end.t`.
    fn finish(&mut self, chain: &Chain, h: f64, counters: &mut Counters) {
        let n = self.n;
        let b = self.bound;
        let l = self.pair.stages() - 1;
        if !self.pair.error_uses_last() {
            self.eval_last(chain, counters);
            let w = h * self.pair.bv[l];
            if w != 0.0 {
                let fl = &self.fs[l * n..l * n + b];
                for j in 0..b {
                    self.end.v[j] += w * fl[j];
                }
            }
        }
        self.end.a[..b].copy_from_slice(&self.fs[l * n..l * n + b]);
        self.end.t = self.t0 + h;
    }

    /// Step-size factor from an error norm.
    fn factor(&self, err: f64) -> f64 {
        let q = self.pair.embedded_order.min(self.pair.order) as f64;
        let f = if err > 0.0 {
            0.9 * err.powf(-1.0 / (q + 1.0))
        } else {
            self.pair.fac_max
        };
        let max = if self.after_reject {
            1.0
        } else {
            self.pair.fac_max
        };
        f.clamp(self.pair.fac_min, max)
    }

    /// Earliest release in the accepted step (overlap > 0 at the start, <= 0 at the end), as
    /// a fraction of the step, from the quintic Hermite of the overlap.
    fn first_release(&self, chain: &Chain, h: f64) -> Option<(f64, usize)> {
        let n = self.n;
        let mut best: Option<(f64, usize)> = None;
        let a0 = self.stage(0);
        // Contacts beyond the loop bound have zero overlap at the start: no release there.
        for i in 0..self.bound.min(n - 1) {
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
                h * h * (self.end.a[i] - self.end.a[i + 1]),
            ];
            let th = quintic_falling_zero(&p);
            if best.is_none_or(|(b, _)| th < b) {
                best = Some((th, i));
            }
        }
        best
    }

    /// Take one accepted internal step from (x0, v0, fs[0]) at `t0`, ending at `t_max` at the
    /// latest; leaves it in `end`.
    fn internal_step(&mut self, chain: &Chain, t_max: f64, counters: &mut Counters) {
        let mut landing_done = false;
        loop {
            let room = t_max - self.t0;
            let clipped = self.h >= room;
            let h = if clipped { room } else { self.h };
            let err = self.attempt(chain, h, counters);
            if err <= 1.0 {
                self.finish(chain, h, counters);
                let fac = self.factor(err);
                if self.opts.land_releases && !landing_done {
                    if let Some((th, i)) = self.first_release(chain, h) {
                        if th > 1e-9 && th < 1.0 - 1e-9 {
                            // Discard and retake the step to end on the release.
                            counters.rejected_steps += 1;
                            self.stats.landings += 1;
                            landing_done = true;
                            let hn = self.h.max(h * fac);
                            let hl = th * h;
                            let err = self.attempt(chain, hl, counters);
                            if err <= 1.0 {
                                self.finish(chain, hl, counters);
                                self.landed = Some(i);
                                self.h = hn;
                                self.after_reject = false;
                                break;
                            }
                            counters.rejected_steps += 1;
                            self.stats.error_rejections += 1;
                            self.after_reject = true;
                            self.h = hl * self.factor(err);
                            continue;
                        }
                    }
                    self.landed = None;
                }
                if !clipped || h * fac > self.h {
                    self.h = h * fac;
                }
                self.after_reject = false;
                break;
            }
            counters.rejected_steps += 1;
            self.stats.error_rejections += 1;
            let f = self.factor(err);
            self.after_reject = true;
            self.h = h * f;
            if self.h.is_nan() || self.h <= 0.0 || self.t0 + self.h == self.t0 {
                // Step underflow: accept what we have rather than loop forever (reported by
                // the health checks if it goes wrong).
                self.h = h;
                self.finish(chain, h, counters);
                self.after_reject = false;
                break;
            }
        }
        counters.steps += 1;
        self.stats.accepted += 1;
    }

    /// Sub-steps for the step just taken.
    fn choose_substeps(&self) -> u32 {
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
        let b = self.bound.min(n);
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

/// `out = x0 + ch v0 + h2 sum_k w_k F_k` over the stages `k < w.len()` held in `fs`
/// (stage-major, `n` per stage), for beads `0..out.len()`.
#[allow(clippy::too_many_arguments)]
fn positions(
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

/// Most stages of a pair (DOP853 has 12).
const MAX_STAGES: usize = 16;

/// [`positions`] with the weights scaled by `h^2`, one pass over the beads in blocks of
/// `LANES` held in registers (the same operations per bead, in the same order, as one pass
/// per stage: `x0 + ch v0 + w_0 F_0`, then `+ w_k F_k` for every non-zero `w_k`).
#[inline(always)]
fn positions_blocked(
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
fn scaled_sumsq(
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

/// The quintic Hermite of a step at `theta`, written as a combination of the stage
/// accelerations (module docs): `x = x0 + theta h v0 + h^2 sum_k wx_k F_k`,
/// `v = v0 + h sum_k wv_k F_k`, `a = sum_k wa_k F_k`, for beads `0..x0.len()`.
#[allow(clippy::too_many_arguments)]
fn dense_point(
    pair: &NystromPair,
    x0: &[f64],
    v0: &[f64],
    fs: &[f64],
    n: usize,
    th: f64,
    h: f64,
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
        dense_blocked(x0, v0, fs, n, &ws[..s], ch, (nx, nv, na))
    );
}

/// [`dense_point`]'s sweep with the weights `(wx, wv, wa)` of each stage scaled by `h^2`,
/// `h`, 1, in blocks of `LANES` held in registers.
#[inline(always)]
fn dense_blocked(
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
const LANES: usize = 8;

/// The weighted sum of squares of cubic - quintic Hermite at the step's midpoint (positions
/// and velocities as two components per bead, the error norm's weights), in lanes.
#[inline(always)]
fn midpoint_sumsq(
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

impl Integrator for Embedded {
    fn info(&self) -> &'static MethodInfo {
        self.info
    }

    fn interpolated(&self) -> bool {
        self.sub < self.m
    }

    fn active_len(&self) -> Option<usize> {
        if self.opts.full_sweep {
            None
        } else {
            Some(self.hand)
        }
    }

    fn start(&mut self, chain: &Chain, state: &State) -> Result<(), RunError> {
        let n = chain.len();
        self.n = n;
        // Tolerances below ~450 ulp cannot be met in double precision (the error estimate is
        // rounding noise there); they are raised to 1e-13, as Hairer's codes require.
        self.settings.rtol = self.settings.rtol.max(1e-13);
        let (ax, av) = tolerances(chain, state, &self.settings);
        self.atol_x = ax;
        self.atol_v = av;
        self.h = self.settings.dt;
        self.after_reject = false;
        self.fs = vec![0.0; self.pair.stages() * n];
        self.xs = vec![0.0; n];
        self.x0 = vec![0.0; n];
        self.v0 = vec![0.0; n];
        self.end = State::zeros(n);
        self.m = 1;
        self.sub = 1;
        self.landed = None;
        self.stats = EngineStats::default();
        self.act = if self.opts.full_sweep {
            n
        } else {
            super::active::active_len(state)
        };
        self.bound = n;
        self.hand = self.act;
        self.front = super::active::active_len(state);
        self.region = ActiveRegion::start(state);
        Ok(())
    }

    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        counters: &mut Counters,
    ) -> Result<(), RunError> {
        if self.n != chain.len() {
            self.start(chain, cur)?;
        }
        let n = self.n;
        let s = self.pair.stages();
        if self.sub >= self.m {
            // A new internal step from `cur` (the end of the previous one), zero from `act`
            // on.
            let a = self.act;
            self.x0[..a].copy_from_slice(&cur.x[..a]);
            self.v0[..a].copy_from_slice(&cur.v[..a]);
            self.fs[..a].copy_from_slice(&cur.a[..a]);
            self.t0 = cur.t;
            self.bound = (a + s).min(n);
            self.internal_step(chain, t_max, counters);
            // The end state is zero beyond its last non-zero bead (at most `act + s - 1`).
            let hi = self.kernel_bound();
            let e = &self.end;
            if let Some(i) = (a..hi)
                .rev()
                .find(|&i| e.x[i] != 0.0 || e.v[i] != 0.0 || e.a[i] != 0.0)
            {
                self.act = i + 1;
            }
            self.front = if self.opts.full_sweep {
                let (e, f) = (&self.end, self.front);
                (f..n)
                    .rev()
                    .find(|&i| e.x[i] != 0.0 || e.v[i] != 0.0 || e.a[i] != 0.0)
                    .map_or(f, |i| i + 1)
            } else {
                self.act
            };
            self.m = self.choose_substeps();
            self.sub = 0;
            // Inner sub-step states: x and v zero from `act` on (both ends are); `a` too when
            // it is interpolated, from `act + 1` on when it is evaluated.
            let reach = if self.m > 1 && self.opts.substep_forces {
                (self.act + 1).min(n)
            } else {
                self.act
            };
            self.hand = self.hand.max(reach);
            if !self.opts.full_sweep {
                // Loops of the sub-steps: bead `act + 1` may move; `act + s >= act + 2`.
                self.bound = (self.act + s).min(n);
            }
        }
        self.sub += 1;
        let b = self.bound;
        self.region.prepare(next, b);
        if self.sub == self.m {
            next.x[..b].copy_from_slice(&self.end.x[..b]);
            next.v[..b].copy_from_slice(&self.end.v[..b]);
            next.a[..b].copy_from_slice(&self.end.a[..b]);
            next.t = self.end.t;
            return Ok(());
        }
        // An inner sub-step end from the quintic Hermite of the step, in its stage form
        // (module docs), over the beads that are not zero at both ends.
        let h = self.end.t - self.t0;
        let th = f64::from(self.sub) / f64::from(self.m);
        next.t = self.t0 + th * h;
        let f = self.front.min(b);
        let (nx, nv, na) = (&mut next.x[..b], &mut next.v[..b], &mut next.a[..b]);
        dense_point(
            &self.pair,
            &self.x0[..f],
            &self.v0[..f],
            &self.fs,
            n,
            th,
            h,
            (&mut nx[..f], &mut nv[..f], &mut na[..f]),
        );
        nx[f..].fill(0.0);
        nv[f..].fill(0.0);
        na[f..].fill(0.0);
        if !self.opts.substep_forces {
            // Beads below the velocity's absolute tolerance at both ends are not resolved by
            // the step (the controller's weights there are atol_v): there the quintic's second
            // derivative is not even sign-faithful (the precursor ahead of the pulse grows
            // by orders of magnitude within one step), while the observers read the sign of
            // `a` as the mark of a velocity maximum. Linear interpolation of `a` keeps its
            // sign (module docs).
            let l = self.pair.stages() - 1;
            let (a0, a1) = (&self.fs[..f], &self.fs[l * n..l * n + f]);
            let (v0, v1) = (&self.v0[..f], &self.end.v[..f]);
            let av = self.atol_v;
            for j in 0..f {
                if v0[j].abs() + v1[j].abs() < av {
                    na[j] = (1.0 - th) * a0[j] + th * a1[j];
                }
            }
        }
        if self.opts.substep_forces {
            let ma = (self.act + 1).min(n);
            chain.accelerations_prefix(&next.x, &mut next.a, ma);
            counters.force_evaluations += 1;
            self.stats.substep_evaluations += 1;
        }
        self.stats.substeps += 1;
        Ok(())
    }
}
