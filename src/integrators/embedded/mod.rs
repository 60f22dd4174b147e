//! Adaptive embedded Runge-Kutta(-Nyström) pairs for `x'' = a(x)`, in granchain's hot-loop
//! style: flat arrays, one pass per stage weight, no allocation in `step`, FSAL, every force
//! evaluation counted (rejected attempts included).
//!
//! By concern: [`NystromPair`] (`pair`, the coefficients), `controller` (step-size factor
//! and the loop of attempts), `norm` (the error norm), `dense` (the quintic Hermite handed to
//! the observers), `release` (landing on contact releases), `blocks` (the per-bead sweeps,
//! straight-line sums compiled per number of terms); this file holds the engine's state, one
//! attempt and the [`Integrator`] implementation.
//!
//! # One engine for RK and RKN pairs
//!
//! An explicit Runge-Kutta method `(A, b, bhat)` applied to `(x, v)' = (v, a(x))` has stage
//! positions `X_i = x + c_i h v + h^2 sum_k (A^2)_ik F_k` and ends at
//! `x' = x + h v + h^2 sum_k (bA)_k F_k`, `v' = v + h sum_k b_k F_k` (substitute the stage
//! velocities `V_j = v + h sum_k a_jk F_k`). So every RK pair *is* a Runge-Kutta-Nyström pair
//! with `abar = A^2`, position weights `bA` and velocity weights `b` ([`NystromPair::from_rk`]);
//! native RKN pairs (Dormand, El-Mikkawy & Prince) come with their own `abar`. The engine only
//! stores the stage accelerations `F_k`.
//!
//! # Velocity-dependent forces (damped contacts)
//!
//! The substitution above does not use what `F_k` is a function of, so it holds as well for
//! `F_k = a(X_k, V_k)`: an RK pair stays exactly the RK method on `(x, v)` if each stage is
//! evaluated at its stage velocity `V_i = v + h sum_k a_ik F_k`. On a damped chain
//! ([`Chain::is_damped`]) the engine forms `V_i` into one scratch row (from the pair's kept
//! matrix, [`NystromPair::rk`]) just before stage `i` and calls
//! [`Chain::accelerations_xv_prefix`]; the FSAL stage is at `(x', v')` (`A_s = b` and
//! `b_s = 0`, so `V_s = v'`). Nothing else changes: the error estimates, controller, dense
//! output (which reads `a` at the step ends, `= dv/dt` there) and active region are the same
//! formulas. An elastic chain never takes this branch (one test of a flag per stage), so its
//! bits are those of the elastic engine. A native Nyström pair has no `A` and refuses damped
//! chains (docs/dissipation.md §4).
//!
//! # Work per attempt (the count `tests/methods_adaptive.rs` checks exactly)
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
//! after a rejection). A NaN norm (a stage overflowed) is a rejection with the factor
//! `fac_min`. A step shrunk below what the time resolves (`t + h == t`, far from t = 0) fails
//! the run (`RunError::TimeResolution`). The first step is `settings.dt`. A step shortened to
//! land on `t_max` does not shrink the next proposal.
//!
//! # What the observers see
//!
//! Without an interpolant of the method's own, observers interpolate each step they are given
//! with cubic Hermite polynomials from `(x, v, a)` at both ends. Over a long step of a
//! high-order pair that cubic is much less accurate than the step. The engine's interpolant is
//! the quintic Hermite of the step (from `x, v, a` at both ends; order 6 in the positions, 5 in
//! the velocities, 4 in the accelerations; no extra stages). It is offered bead by bead
//! ([`crate::observe::DenseOutput`], in `dense`: the stage form below in powers of `theta`), and
//! the built-in observers locate their events on it. When every observer of the run reads it
//! (the driver calls [`Integrator::set_dense_observers`]), each accepted step is handed over
//! whole. Otherwise (an observer of its own, a damped chain's dissipation sum) it is handed
//! over as `m` sub-steps whose inner ends are points of the quintic.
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
//! caller reads `final_state.a` (a run stopped on a peak may end on an inner point). Against
//! a fresh force evaluation per inner point (`Options::substep_forces`) this gives first-peak
//! errors of the same size for fewer evaluations. One exception:
//! where a bead's velocity is below its absolute tolerance `atol_v` at both ends (the
//! precursor ahead of the pulse, which grows by orders of magnitude inside one step and which
//! the controller does not resolve), the quintic's `a` is not sign-faithful (its weight of the
//! last stage is negative at mid-step) and would hand the peak observer spurious "maxima";
//! there `a` is interpolated linearly between the ends, which keeps its sign.
//!
//! `m` is chosen per step (`substeps = 0`, the default; 1 when every observer reads the
//! interpolant and `substep_forces` is off): the cubic and the quintic are
//! compared at the step's midpoint in the step's own error norm (weighted RMS over the 2N
//! components, the same weights and tolerances as the controller), and `m = ceil(d^{1/4})`
//! (the cubic's error falls as `m^-4`), at most 16; or fixed by the constructor. The RMS
//! comparison matches the step's own accuracy; a max-norm one would be stricter by about the
//! square root of the number of beads the pulse spans and hand out several times more
//! sub-steps for no gain in the first-peak errors.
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

mod blocks;
mod controller;
mod dense;
mod norm;
mod pair;
mod release;

pub use dense::{quintic_basis, quintic_basis_dd};
pub use pair::NystromPair;
pub use release::quintic_falling_zero;

/// The smallest `rtol` the pairs run at (about 450 rounding units): near the rounding unit the
/// error estimate is rounding noise and the controller could only shrink the step until it
/// underflows, so a smaller `rtol` is raised to this. (Hairer's DOPRI5 and DOP853 codes refuse
/// an `rtol` below 10 rounding units.)
pub const MIN_RTOL: f64 = 1e-13;

use crate::integrators::active::ActiveRegion;
use crate::integrators::scales::tolerances;
use crate::integrators::{Counters, Integrator, MethodInfo, Settings};
use crate::kernels::stage::StageOut;
use blocks::{positions, stage_rows};
use dense::dense_point;

use crate::chain::Chain;
use crate::error::RunError;
use crate::state::State;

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
    /// Run every stage as passes (positions into a row, then the force kernel) where the
    /// one-pass stages would run; the same bits. For the test that compares the two.
    pub stage_passes: bool,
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
    /// Every inner stage of the pair has a one-pass kernel ([`blocks::positions_sum`]).
    one_pass: bool,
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
    /// Stage velocity scratch (damped chains only; empty otherwise).
    vs: Vec<f64>,
    /// The chain's forces depend on the velocities: stages are evaluated at `(X_i, V_i)`.
    damped: bool,
    /// Start of the current step.
    x0: Vec<f64>,
    v0: Vec<f64>,
    t0: f64,
    /// End of the current step: `x`, `v` and `t` (its acceleration is the last stage row,
    /// [`Embedded::end_a`]).
    end: State,
    /// Sub-step bookkeeping: `step_substeps` for the current step, `substeps_handed` handed so far.
    step_substeps: u32,
    substeps_handed: u32,
    /// Contact landed on by the last step (ignored once).
    landed: Option<usize>,
    stats: EngineStats,
    /// Active region: beads `active..n` are exactly zero in `x0`, `v0`, `fs[0]` (the start of
    /// the next internal step; `n` with `full_sweep`).
    active: usize,
    /// Per-bead loop bound of the current internal step, `min(active + s, n)` (module docs).
    sweep_end: usize,
    /// Beads `zero_from..n` are exactly zero at both ends of the current internal step (`active`,
    /// or found by a scan with `full_sweep`), so at its inner points too.
    zero_from: usize,
    /// Reported active length: the largest over every state handed out (monotone).
    reported_active: usize,
    /// Which beads of the driver's two buffers are known to be zero.
    region: ActiveRegion,
    /// Every observer of the run reads [`DenseOutput`]: no sub-steps unless asked for.
    dense_observers: bool,
    /// [`dense::motion_weights`] of the pair.
    motion_w: Vec<[f64; 4]>,
    /// [`NystromPair::error_uses_last`] of the pair (asked in every attempt).
    error_uses_last: bool,
    /// Scratch of the error norm's sweeps ([`blocks::SumSq`]).
    squares: Vec<f64>,
}

impl Embedded {
    /// An engine for `pair` with the step-size settings `s` and the engine options `opts`.
    pub fn new(info: &'static MethodInfo, pair: NystromPair, s: &Settings, opts: Options) -> Self {
        let motion_w = dense::motion_weights(&pair);
        let error_uses_last = pair.error_uses_last();
        Embedded {
            info,
            one_pass: blocks::one_pass_shapes(&pair),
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
            vs: Vec::new(),
            damped: false,
            x0: Vec::new(),
            v0: Vec::new(),
            t0: 0.0,
            end: State::zeros(0),
            step_substeps: 1,
            substeps_handed: 1,
            landed: None,
            stats: EngineStats::default(),
            active: 0,
            zero_from: 0,
            sweep_end: 0,
            reported_active: 0,
            region: ActiveRegion::default(),
            dense_observers: false,
            motion_w,
            error_uses_last,
            squares: vec![0.0; blocks::CHUNK],
        }
    }

    /// The embedded pair this engine runs.
    pub fn pair(&self) -> &NystromPair {
        &self.pair
    }

    /// Step statistics so far.
    pub fn stats(&self) -> EngineStats {
        self.stats
    }

    /// Beads whose stage accelerations are computed this step, `min(active + s - 1, n)`: stage
    /// `k` can set in motion at most bead `active + k - 1` (module docs).
    fn kernel_bound(&self) -> usize {
        (self.active + self.pair.stages() - 1).min(self.n)
    }

    fn stage(&self, i: usize) -> &[f64] {
        &self.fs[i * self.n..(i + 1) * self.n]
    }

    /// The acceleration at the end of the step: the last stage, `a(x')` (FSAL), which is not
    /// copied into `end.a` (that row of `end` stays unused).
    fn end_a(&self) -> &[f64] {
        self.stage(self.pair.stages() - 1)
    }

    /// One attempt of size `h` from (x0, v0, fs[0]). Returns the error norm; on return
    /// `end.x` holds `x'` and `end.v` the velocity without the last stage's term (unless the
    /// error uses it, then complete); [`Embedded::finish`] completes an accepted attempt.
    fn attempt(&mut self, chain: &Chain, h: f64, counters: &mut Counters) -> f64 {
        let n = self.n;
        let s = self.pair.stages();
        let h2 = h * h;
        let (b, ka) = (self.sweep_end, self.kernel_bound());
        let one_pass = self.one_pass && !self.opts.stage_passes && chain.takes_one_pass(ka);
        for i in 1..s - 1 {
            if self.damped {
                self.stage_velocities(i, h, b);
            }
            let (done, rest) = self.fs.split_at_mut(i * n);
            if one_pass {
                // The positions summed in registers and fed to the force sweep, bit for bit
                // the two passes below (which form bead `ka` too when `ka < b`).
                let rows = stage_rows(done, n, b);
                let xs = blocks::positions_sum(
                    [&self.x0[..b], &self.v0[..b]],
                    rows.get(),
                    &self.pair.abar[i],
                    self.pair.c[i] * h,
                    h2,
                );
                let out = StageOut {
                    x: &mut self.xs,
                    store_x: false,
                    sum_past_m: ka < b,
                    v: None,
                };
                chain.stage(&xs, out, &mut rest[..n], ka);
                counters.force_evaluations += 1;
                continue;
            }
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
            if self.damped {
                chain.accelerations_xv_prefix(&self.xs, &self.vs, &mut rest[..n], ka);
            } else {
                chain.accelerations_prefix(&self.xs, &mut rest[..n], ka);
            }
            counters.force_evaluations += 1;
        }
        if self.error_uses_last {
            // x' (the last stage's position) first: the error needs a(x').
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
            self.eval_last(chain, h, counters);
            self.error(h, true)
        } else {
            // x' is formed in the norm's sweep over the same stages.
            self.error(h, false)
        }
    }

    fn eval_last(&mut self, chain: &Chain, h: f64, counters: &mut Counters) {
        let n = self.n;
        let l = self.pair.stages() - 1;
        let ka = self.kernel_bound();
        if self.damped {
            // V_s = v' (the last row of A is b), formed here: the error test may need a(x', v')
            // before `end.v` is complete.
            let b = self.sweep_end;
            self.stage_velocities(l, h, b);
            let f = &mut self.fs[l * n..(l + 1) * n];
            chain.accelerations_xv_prefix(&self.end.x, &self.vs, f, ka);
        } else {
            chain.accelerations_prefix(&self.end.x, &mut self.fs[l * n..(l + 1) * n], ka);
        }
        counters.force_evaluations += 1;
    }

    /// `vs = v0 + h sum_{k < i} a_ik F_k` over beads `0..b` (beads beyond stay zero: `b` never
    /// decreases and `vs` starts zero, the contract of the prefix kernel), stage `i`'s
    /// velocity on a damped chain.
    fn stage_velocities(&mut self, i: usize, h: f64, b: usize) {
        let n = self.n;
        let row = &self
            .pair
            .rk
            .as_ref()
            .expect("damped chains run RK pairs only")[i];
        blocks::velocities(&self.v0[..b], &self.fs, n, row, h, &mut self.vs[..b]);
    }

    /// Complete an accepted attempt: `a(x')` (if not yet; [`Embedded::end_a`]), `v'`, `end.t`.
    fn finish(&mut self, chain: &Chain, h: f64, counters: &mut Counters) {
        let n = self.n;
        let b = self.sweep_end;
        let l = self.pair.stages() - 1;
        if !self.error_uses_last {
            self.eval_last(chain, h, counters);
            let w = h * self.pair.bv[l];
            if w != 0.0 {
                // Two distinct slices: the loop vectorises (no aliasing to rule out).
                let (ev, fl) = (&mut self.end.v[..b], &self.fs[l * n..l * n + b]);
                crate::dispatch!(crate::simd::level(), {
                    for (e, &f) in ev.iter_mut().zip(fl) {
                        *e += w * f;
                    }
                });
            }
        }
        self.end.t = self.t0 + h;
    }
}

impl Integrator for Embedded {
    fn info(&self) -> &'static MethodInfo {
        self.info
    }

    fn interpolated(&self) -> bool {
        self.substeps_handed < self.step_substeps
    }

    fn dense_output(&self) -> Option<&dyn crate::observe::DenseOutput> {
        Some(self)
    }

    fn set_dense_observers(&mut self, all: bool) {
        self.dense_observers = all;
    }

    fn active_len(&self) -> Option<usize> {
        if self.opts.full_sweep {
            None
        } else {
            Some(self.reported_active)
        }
    }

    fn start(&mut self, chain: &Chain, state: &State) -> Result<(), RunError> {
        let n = chain.len();
        self.n = n;
        self.settings.rtol = self.settings.rtol.max(MIN_RTOL);
        let (ax, av) = tolerances(chain, state, &self.settings);
        self.atol_x = ax;
        self.atol_v = av;
        self.h = self.settings.dt;
        self.after_reject = false;
        self.fs = vec![0.0; self.pair.stages() * n];
        self.xs = vec![0.0; n];
        self.damped = chain.is_damped();
        if self.damped && !self.pair.velocity_forces() {
            return Err(RunError::Solver {
                method: self.info.name.to_string(),
                time: state.t,
                message:
                    "a Nystrom pair has no stage velocities for velocity-dependent (damped) forces"
                        .into(),
            });
        }
        self.vs = if self.damped {
            vec![0.0; n]
        } else {
            Vec::new()
        };
        self.x0 = vec![0.0; n];
        self.v0 = vec![0.0; n];
        self.end = State::zeros(n);
        self.step_substeps = 1;
        self.substeps_handed = 1;
        self.landed = None;
        self.stats = EngineStats::default();
        self.active = if self.opts.full_sweep {
            n
        } else {
            super::active::active_len(state)
        };
        self.sweep_end = n;
        self.reported_active = self.active;
        self.zero_from = super::active::active_len(state);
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
        if self.substeps_handed >= self.step_substeps {
            // A new internal step from `cur` (the end of the previous one), zero from `active`
            // on.
            let a = self.active;
            self.x0[..a].copy_from_slice(&cur.x[..a]);
            self.v0[..a].copy_from_slice(&cur.v[..a]);
            self.fs[..a].copy_from_slice(&cur.a[..a]);
            self.t0 = cur.t;
            self.sweep_end = (a + s).min(n);
            self.internal_step(chain, t_max, counters)?;
            // The end state is zero beyond its last non-zero bead (at most `active + s - 1`).
            let hi = self.kernel_bound();
            let (e, ea) = (&self.end, self.end_a());
            if let Some(i) = (a..hi)
                .rev()
                .find(|&i| e.x[i] != 0.0 || e.v[i] != 0.0 || ea[i] != 0.0)
            {
                self.active = i + 1;
            }
            self.zero_from = if self.opts.full_sweep {
                let (e, ea, f) = (&self.end, self.end_a(), self.zero_from);
                (f..n)
                    .rev()
                    .find(|&i| e.x[i] != 0.0 || e.v[i] != 0.0 || ea[i] != 0.0)
                    .map_or(f, |i| i + 1)
            } else {
                self.active
            };
            self.step_substeps = self.choose_substeps();
            self.substeps_handed = 0;
            // Inner sub-step states: x and v zero from `active` on (both ends are); `a` too when
            // it is interpolated, from `active + 1` on when it is evaluated.
            let reach = if self.step_substeps > 1 && self.opts.substep_forces {
                (self.active + 1).min(n)
            } else {
                self.active
            };
            self.reported_active = self.reported_active.max(reach);
            if !self.opts.full_sweep {
                // Loops of the sub-steps: bead `active + 1` may move; `active + s >= active + 2`.
                self.sweep_end = (self.active + s).min(n);
            }
        }
        self.substeps_handed += 1;
        let b = self.sweep_end;
        self.region.prepare(next, b);
        if self.substeps_handed == self.step_substeps {
            next.x[..b].copy_from_slice(&self.end.x[..b]);
            next.v[..b].copy_from_slice(&self.end.v[..b]);
            next.a[..b].copy_from_slice(&self.end_a()[..b]);
            next.t = self.end.t;
            return Ok(());
        }
        // An inner sub-step end from the quintic Hermite of the step, in its stage form
        // (module docs), over the beads that are not zero at both ends.
        let h = self.end.t - self.t0;
        let th = f64::from(self.substeps_handed) / f64::from(self.step_substeps);
        next.t = self.t0 + th * h;
        let f = self.zero_from.min(b);
        let (nx, nv, na) = (&mut next.x[..b], &mut next.v[..b], &mut next.a[..b]);
        // Beads below the velocity's absolute tolerance at both ends are not resolved by the
        // step (the controller's weights there are atol_v): there the quintic's second
        // derivative is not even sign-faithful (the precursor ahead of the pulse grows by
        // orders of magnitude within one step), while the observers read the sign of `a` as
        // the mark of a velocity maximum. Linear interpolation of `a` keeps its sign (module
        // docs); the sweep picks it bead by bead.
        let linear = (!self.opts.substep_forces).then(|| (&self.end.v[..f], self.atol_v));
        dense_point(
            &self.pair,
            &self.x0[..f],
            &self.v0[..f],
            &self.fs,
            n,
            th,
            h,
            linear,
            (&mut nx[..f], &mut nv[..f], &mut na[..f]),
        );
        nx[f..].fill(0.0);
        nv[f..].fill(0.0);
        na[f..].fill(0.0);
        if self.opts.substep_forces {
            let ma = (self.active + 1).min(n);
            chain.accelerations_xv_prefix(&next.x, &next.v, &mut next.a, ma);
            counters.force_evaluations += 1;
            self.stats.substep_evaluations += 1;
        }
        self.stats.substeps += 1;
        Ok(())
    }
}
