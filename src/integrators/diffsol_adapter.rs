//! diffsol's adaptive solvers behind the [`Integrator`] trait: variable-order BDF, the
//! ESDIRK pair TR-BDF2 and ESDIRK34, and the explicit Tsitouras 4(5).
//!
//! Robinson, Bridge, Gould et al., diffsol (<https://github.com/martinjrobins/diffsol>),
//! version 0.19. The BDF is the NDF/BDF of Shampine & Reichelt, SIAM J. Sci. Comput. 18, 1
//! (1997) as in scipy's `BDF`; TR-BDF2: Bank et al., IEEE Trans. CAD 4, 436 (1985) and
//! Hosea & Shampine, Appl. Numer. Math. 20, 21 (1996); ESDIRK34: Kennedy & Carpenter,
//! NASA/TM-2016-219173; Tsit45: Tsitouras, Comput. Math. Appl. 62, 770 (2011).
//!
//! # The problem handed to diffsol
//!
//! State `y = [x; v]` (the N displacements, then the N velocities), right-hand side
//! `y' = [v; a(x, v)]` with `a` = [`Chain::accelerations_xv`] ([`Chain::accelerations`] on an
//! elastic chain). Its Jacobian is `[[0, I], [J_x, J_v]]` with `J_x` the tridiagonal force
//! Jacobian and `J_v` the tridiagonal velocity block of damped contacts (`eta / m` per
//! contact, zero on an elastic chain; [`Chain::jacobian_mul_xv`]), given to diffsol as the
//! Jacobian-vector product (branch-free, so diffsol's NaN sparsity probe
//! at t0 sees every contact even though they all start open; docs/numerics.md, diffsol adapter). The matrix
//! type is `FaerSparseMat` with `FaerSparseLU`: the Newton matrix `I - h gamma J` has
//! 2N + N + (3N - 2) non-zeros (3N - 2 more with damping) and a sparse LU linear in N, where a dense 2N x 2N LU would cost (2N)^3 / 3 per factorisation (50 M flops at
//! N = 400, every setup). Every solver uses the same problem type, so the build compiles one
//! equation set and four solvers, nothing more.
//!
//! # Tolerances
//!
//! diffsol's error test is a weighted RMS over all 2N states with weights
//! `atol_i + rtol |y_i|`. `Settings::rtol` is used as is. `Settings::atol` is the absolute
//! tolerance of the displacements, m; when it is `None` it is `rtol * delta_max`, with
//! `delta_max` the maximum overlap of the two-body collision of the fastest bead with its
//! neighbour (docs/model.md, two-body collision: `delta_max = ((n+1) mu v^2 / (2 k))^{1/(n+1)}`). The velocity
//! tolerance is `atol_v = atol_x / T` with `T = delta_max / v` the collision's own time
//! scale, so both halves of the state are held to the same fraction of their natural scale
//! (`v` for velocities, `delta_max` for displacements). With the natural time `T0 = (m/k)^{2/5}
//! v^{-1/5}` instead, atol_v would be (5/8)^{2/5} = 0.83 times this value for two equal
//! beads: the same scale up to a constant of order one. Because the norm is an RMS over all
//! beads, a pulse that occupies a few beads of a long chain is held less tightly than the same
//! rtol suggests (docs/numerics.md, tolerances); compare methods at equal chain length.
//!
//! # Steps and dense output
//!
//! Each internal step of the solver (`OdeSolverMethod::step`, with the stop time set to
//! `t_max` so that the last step lands on it) ends at the solver's state, where
//! `a = accelerations(x)` is evaluated (one force evaluation, counted).
//!
//! When every observer reads a method's interpolant (the built-in ones do;
//! [`Integrator::set_dense_observers`]), the step is handed whole and its interpolant drawn
//! through its two ends is [`Integrator::dense_output`]: for Tsit45 the quintic Hermite
//! through `x`, `v`, `a`, for the implicit solvers the cubic of `v` through `v`, `a` (their
//! short steps' `x` and `v` agree only to the solver's error, which the quintic would divide
//! by `h^2`; docs/numerics.md, diffsol adapter).
//!
//! Otherwise the step is handed as `m` equal sub-steps ([`default_substeps`]), the inner ends
//! from the solver's dense output (`interpolate`), each with its own counted evaluation of
//! `a`, and the observers interpolate each sub-step with their cubic Hermite polynomials on
//! `(v, a)` exactly as for the fixed-step methods. Whether the cubic is accurate enough over
//! the solvers' long steps was measured, see [`default_substeps`]: it is for BDF and the
//! ESDIRKs (m = 1), not for Tsit45 (m = 4). [`DiffsolIntegrator::with_substeps`] fixes `m`
//! whatever the observers read. `Counters::steps` counts the solver's accepted steps, not
//! sub-steps.
//!
//! # Counters
//!
//! - `steps`: accepted steps (diffsol's `number_of_steps`);
//! - `rejected_steps`: discarded attempts, error-test failures plus Newton convergence
//!   failures (each throws the attempt away and retries with a new Jacobian or a smaller
//!   step);
//! - `force_evaluations`: diffsol's right-hand-side calls (every one evaluates the forces,
//!   including the initial step-size estimate and Newton iterations of rejected attempts) plus
//!   the one evaluation per step or sub-step handed out, made here for the observers.
//!   Jacobian-vector products (`jacobian_mul`, one per colour of a Jacobian evaluation plus
//!   the sparsity probe) are not force evaluations and are not counted;
//! - `jacobian_evaluations`: diffsol's `number_of_matrix_evals` of the right-hand side;
//! - `lu_factorisations`: diffsol's `number_of_linear_solver_setups` (each setup
//!   refactorises the Newton matrix `I - h gamma J`).
//!
//! # Ownership
//!
//! diffsol's solvers borrow their problem (`Bdf<'a, ..>` holds `&'a OdeSolverProblem`). The
//! integrator must own both, so the problem is boxed and its address handed to the solver as
//! a `'static` borrow; `Held` frees the solver before the box and never hands the borrow
//! out. diffsol keeps statistics in `RefCell`s, so its types are not `Send`; `Held` owns
//! every value that can reach them (the closures share only an `Arc<Chain>`), so moving the
//! whole of it to another thread is sound, which is what the `unsafe impl Send` asserts.
//!
//! The code here does not allocate per step (the dense-output buffer is made in `start`); what
//! diffsol's own `step` does inside is not under its control.

pub use super::scales::{tolerances, CollisionScales};
use super::{Counters, Integrator, MethodEntry, MethodInfo, Scheme, Settings, StepControl};
use crate::chain::Chain;
use crate::error::RunError;
use crate::observe::{BeadMotion, DenseOutput};
use crate::state::State;
use diffsol::{
    DiffsolError, FaerSparseLU, FaerSparseMat, FaerVec, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverProblem, OdeSolverStopReason, Op, VectorCommon,
};
use std::mem::ManuallyDrop;
use std::ptr::NonNull;
use std::sync::Arc;

/// Which diffsol solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// Variable-order BDF (implicit).
    Bdf,
    /// TR-BDF2 (implicit, ESDIRK).
    TrBdf2,
    /// ESDIRK 3(4) (implicit).
    Esdirk34,
    /// Tsitouras 4(5) (explicit).
    Tsit45,
}

const fn info(
    name: &'static str,
    summary: &'static str,
    citation: &'static str,
    order: u32,
    implicit: bool,
) -> MethodInfo {
    MethodInfo {
        name,
        summary,
        citation,
        order,
        symplectic: false,
        time_reversible: false,
        implicit,
        step_control: StepControl::Adaptive,
        // diffsol integrates y' = f(y) on y = (x, v) with the Jacobian it is given: a(x, v)
        // and its velocity block are just part of f (docs/dissipation.md §4).
        velocity_forces: true,
        ..MethodInfo::DERIVED
    }
}

const fn entry(solver: Solver, info: MethodInfo) -> MethodEntry {
    let make: fn(&Settings) -> Box<dyn Integrator> = match solver {
        Solver::Bdf => |s| Box::new(DiffsolIntegrator::new(Solver::Bdf, s)),
        Solver::TrBdf2 => |s| Box::new(DiffsolIntegrator::new(Solver::TrBdf2, s)),
        Solver::Esdirk34 => |s| Box::new(DiffsolIntegrator::new(Solver::Esdirk34, s)),
        Solver::Tsit45 => |s| Box::new(DiffsolIntegrator::new(Solver::Tsit45, s)),
    };
    MethodEntry {
        info,
        make,
        scheme: Scheme::Opaque,
    }
}

/// Registry entry of diffsol's BDF.
pub const BDF: MethodEntry = entry(
    Solver::Bdf,
    MethodInfo {
        variable_order: true,
        ..info(
            "bdf",
            "diffsol adaptive variable-order BDF (orders 1-5), sparse analytic Jacobian",
            "Shampine & Reichelt, SIAM J. Sci. Comput. 18, 1 (1997); diffsol 0.19",
            5,
            true,
        )
    },
);

/// Registry entry of diffsol's TR-BDF2.
pub const TR_BDF2: MethodEntry = entry(
    Solver::TrBdf2,
    info(
        "tr-bdf2",
        "diffsol TR-BDF2 (ESDIRK, order 2, embedded error estimate), sparse analytic Jacobian",
        "Hosea & Shampine, Appl. Numer. Math. 20, 21 (1996); diffsol 0.19",
        2,
        true,
    ),
);

/// Registry entry of diffsol's ESDIRK 3(4).
pub const ESDIRK34: MethodEntry = entry(
    Solver::Esdirk34,
    info(
        "esdirk34",
        "diffsol ESDIRK 3(4), sparse analytic Jacobian",
        "Kennedy & Carpenter, NASA/TM-2016-219173; diffsol 0.19",
        3,
        true,
    ),
);

/// Registry entry of diffsol's Tsitouras 5(4): a fifth-order solution propagated, the
/// fourth-order one only for the error estimate (the pair's title in Tsitouras 2011).
pub const TSIT45: MethodEntry = entry(
    Solver::Tsit45,
    info(
        "tsit45",
        "diffsol explicit adaptive Runge-Kutta 5(4) of Tsitouras",
        "Tsitouras, Comput. Math. Appl. 62, 770 (2011); diffsol 0.19",
        5,
        false,
    ),
);

/// Cumulative statistics of one solver run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Steps taken.
    pub steps: u64,
    /// Steps rejected by the error test.
    pub error_test_failures: u64,
    /// Failures of the nonlinear (Newton) solver.
    pub newton_failures: u64,
    /// Newton iterations.
    pub newton_iterations: u64,
    /// Setups (factorisations) of the linear solver.
    pub linear_solver_setups: u64,
    /// Evaluations of the right-hand side.
    pub rhs_calls: u64,
    /// Jacobian-vector products.
    pub jac_muls: u64,
    /// Evaluations of the Jacobian matrix.
    pub jacobian_evaluations: u64,
}

/// A type-erased running solver.
trait Driver {
    fn set_stop_time(&mut self, t: f64) -> Result<(), DiffsolError>;
    fn step(&mut self) -> Result<OdeSolverStopReason<f64>, DiffsolError>;
    fn t(&self) -> f64;
    fn y(&self) -> &[f64];
    fn interpolate(&self, t: f64, y: &mut FaerVec<f64>) -> Result<(), DiffsolError>;
    fn stats(&self) -> SolverStats;
}

/// A boxed problem and the solver that borrows it.
struct Held<E: OdeEquations + 'static, S> {
    solver: ManuallyDrop<S>,
    problem: NonNull<OdeSolverProblem<E>>,
}

impl<E: OdeEquations + 'static, S> Held<E, S> {
    fn new(
        problem: OdeSolverProblem<E>,
        make: impl FnOnce(&'static OdeSolverProblem<E>) -> Result<S, DiffsolError>,
    ) -> Result<Self, DiffsolError> {
        let ptr = NonNull::from(Box::leak(Box::new(problem)));
        // SAFETY: the box is freed only in `Drop` (or below on failure), after the solver, the
        // only holder of this borrow, has been dropped; the borrow is never handed out.
        let borrowed: &'static OdeSolverProblem<E> = unsafe { ptr.as_ref() };
        match make(borrowed) {
            Ok(s) => Ok(Held {
                solver: ManuallyDrop::new(s),
                problem: ptr,
            }),
            Err(e) => {
                // SAFETY: `make` failed, so nothing borrows the problem any more.
                drop(unsafe { Box::from_raw(ptr.as_ptr()) });
                Err(e)
            }
        }
    }

    fn problem(&self) -> &OdeSolverProblem<E> {
        // SAFETY: the box lives as long as `self`.
        unsafe { self.problem.as_ref() }
    }
}

impl<E: OdeEquations + 'static, S> Drop for Held<E, S> {
    fn drop(&mut self) {
        // SAFETY: the solver goes first (it borrows the problem), then the box it borrowed.
        unsafe {
            ManuallyDrop::drop(&mut self.solver);
            drop(Box::from_raw(self.problem.as_ptr()));
        }
    }
}

// SAFETY: `Held` owns the problem, the solver and everything reachable from them (the `RefCell`
// statistics, diffsol's `Rc`s); the only shared value outside is an `Arc<Chain>`, which is
// `Send + Sync`. Moving the whole to another thread moves every alias with it.
unsafe impl<E: OdeEquations + 'static, S> Send for Held<E, S> {}

impl<E, S> Driver for Held<E, S>
where
    E: OdeEquations<T = f64, V = FaerVec<f64>> + 'static,
    S: OdeSolverMethod<'static, E>,
{
    fn set_stop_time(&mut self, t: f64) -> Result<(), DiffsolError> {
        self.solver.set_stop_time(t)
    }
    fn step(&mut self) -> Result<OdeSolverStopReason<f64>, DiffsolError> {
        self.solver.step()
    }
    fn t(&self) -> f64 {
        self.solver.state().t
    }
    fn y(&self) -> &[f64] {
        self.solver.state().y.inner().col_as_slice(0)
    }
    fn interpolate(&self, t: f64, y: &mut FaerVec<f64>) -> Result<(), DiffsolError> {
        self.solver.interpolate_inplace(t, y)
    }
    fn stats(&self) -> SolverStats {
        let s = self.solver.get_statistics();
        let o = self.problem().eqn.rhs().statistics();
        SolverStats {
            steps: s.number_of_steps as u64,
            error_test_failures: s.number_of_error_test_failures as u64,
            newton_failures: s.number_of_nonlinear_solver_fails as u64,
            newton_iterations: s.number_of_nonlinear_solver_iterations as u64,
            linear_solver_setups: s.number_of_linear_solver_setups as u64,
            rhs_calls: o.number_of_calls as u64,
            jac_muls: o.number_of_jac_muls as u64,
            jacobian_evaluations: o.number_of_matrix_evals as u64,
        }
    }
}

/// The sparse matrix type every solver here works with.
type Mat = FaerSparseMat<f64>;
type Lu = FaerSparseLU<f64>;

/// Build the problem for `chain` from `state` and start `solver` on it.
fn launch(
    solver: Solver,
    chain: &Chain,
    state: &State,
    settings: &Settings,
) -> Result<Box<dyn Driver + Send>, DiffsolError> {
    let n = chain.len();
    let (atol_x, atol_v) = tolerances(chain, state, settings);
    let atol = std::iter::repeat_n(atol_x, n).chain(std::iter::repeat_n(atol_v, n));
    let (c_rhs, c_jac) = (Arc::new(chain.clone()), Arc::new(chain.clone()));
    let y0: Vec<f64> = state.x.iter().chain(&state.v).copied().collect();
    let mut problem = OdeBuilder::<Mat>::new()
        .t0(state.t)
        .h0(settings.dt)
        .rtol(settings.rtol)
        .atol(atol)
        .rhs_implicit(
            move |y: &[f64], _p: &[f64], _t: f64, dy: &mut [f64]| {
                let (x, v) = y.split_at(n);
                let (dx, dv) = dy.split_at_mut(n);
                dx.copy_from_slice(v);
                // a(x, v): the elastic kernel itself unless the contacts are damped.
                c_rhs.accelerations_xv(x, v, dv);
            },
            move |y: &[f64], _p: &[f64], _t: f64, w: &[f64], jw: &mut [f64]| {
                let (wx, wv) = w.split_at(n);
                let (jx, jv) = jw.split_at_mut(n);
                jx.copy_from_slice(wv);
                // J_x wx + J_v wv; J_v (the damping) is absent on an elastic chain, and this
                // is then `jacobian_mul(x, wx)` itself.
                c_jac.jacobian_mul_xv(&y[..n], &y[n..], wx, wv, jv);
            },
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0),
            2 * n,
        )
        .build()?;
    problem.ode_options.max_number_timesteps = usize::MAX;
    Ok(match solver {
        Solver::Bdf => Box::new(Held::new(problem, |p| p.bdf::<Lu>())?),
        Solver::TrBdf2 => Box::new(Held::new(problem, |p| p.tr_bdf2::<Lu>())?),
        Solver::Esdirk34 => Box::new(Held::new(problem, |p| p.esdirk34::<Lu>())?),
        Solver::Tsit45 => Box::new(Held::new(problem, |p| p.tsit45())?),
    })
}

/// A diffsol solver as a granchain [`Integrator`].
pub struct DiffsolIntegrator {
    solver: Solver,
    settings: Settings,
    driver: Option<Box<dyn Driver + Send>>,
    /// The stop time the solver was last given.
    t_stop: Option<f64>,
    /// Statistics already added to the counters.
    counted: SolverStats,
    /// Force evaluations made here for the observers.
    own_evaluations: u64,
    /// Sub-steps per internal step handed to the observers when some observer needs them (1:
    /// the step itself).
    substeps: u32,
    /// `substeps` was chosen by the caller ([`DiffsolIntegrator::with_substeps`]): keep it even
    /// when every observer reads the interpolant.
    explicit_substeps: bool,
    /// Every observer reads the interpolant ([`Integrator::set_dense_observers`]) and the
    /// sub-step count is not explicit: each internal step is handed whole, with the
    /// interpolant through its ends as [`Integrator::dense_output`].
    dense: bool,
    /// The two ends of the internal step last handed whole (`dense` mode).
    ends: StepEnds,
    /// Sub-step of the current internal step returned last (`substeps`: the step is done).
    sub: u32,
    /// Start and end time of the current internal step.
    span: (f64, f64),
    /// Dense-output buffer (2N), allocated in `start`.
    ybuf: Option<FaerVec<f64>>,
}

impl DiffsolIntegrator {
    /// A `solver` integrator with the tolerances of `settings` and the solver's default number of observer sub-steps.
    pub fn new(solver: Solver, settings: &Settings) -> Self {
        Self::chosen(solver, settings, default_substeps(solver))
    }

    /// Hand each internal step to the observers as `substeps` equal sub-steps, with the states
    /// inside taken from the solver's dense output (`substeps >= 1`), whatever the observers
    /// read.
    pub fn with_substeps(solver: Solver, settings: &Settings, substeps: u32) -> Self {
        DiffsolIntegrator {
            explicit_substeps: true,
            ..Self::chosen(solver, settings, substeps)
        }
    }

    fn chosen(solver: Solver, settings: &Settings, substeps: u32) -> Self {
        DiffsolIntegrator {
            solver,
            settings: *settings,
            driver: None,
            t_stop: None,
            counted: SolverStats::default(),
            own_evaluations: 0,
            substeps: substeps.max(1),
            explicit_substeps: false,
            dense: false,
            ends: StepEnds::new(0),
            sub: substeps.max(1),
            span: (0.0, 0.0),
            ybuf: None,
        }
    }

    fn entry(&self) -> &'static MethodEntry {
        match self.solver {
            Solver::Bdf => &BDF,
            Solver::TrBdf2 => &TR_BDF2,
            Solver::Esdirk34 => &ESDIRK34,
            Solver::Tsit45 => &TSIT45,
        }
    }

    fn error(&self, time: f64, e: impl std::fmt::Display) -> RunError {
        RunError::Solver {
            method: self.entry().info.name.into(),
            time,
            message: e.to_string(),
        }
    }

    /// diffsol's own cumulative statistics of the current run (zero before `start`).
    pub fn solver_stats(&self) -> SolverStats {
        self.driver
            .as_ref()
            .map_or_else(SolverStats::default, |d| d.stats())
    }

    /// Sub-steps per internal step in this run: `substeps`, or 1 in `dense` mode.
    fn handed(&self) -> u32 {
        if self.dense {
            1
        } else {
            self.substeps
        }
    }

    /// Force evaluations this adapter made itself (one per step or sub-step handed out, for
    /// `next.a`).
    pub fn own_evaluations(&self) -> u64 {
        self.own_evaluations
    }

    /// The solver's dense output at `t` inside the last step: displacements into `x`,
    /// velocities into `v`. Allocates (a diffsol vector); for tests and studies.
    pub fn interpolate(&self, t: f64, x: &mut [f64], v: &mut [f64]) -> Result<(), RunError> {
        let d = self
            .driver
            .as_ref()
            .ok_or_else(|| self.error(t, "not started"))?;
        let n = x.len();
        let mut y = <FaerVec<f64> as diffsol::Vector>::zeros(2 * n, Default::default());
        d.interpolate(t, &mut y).map_err(|e| self.error(t, e))?;
        let s = y.inner().col_as_slice(0);
        x.copy_from_slice(&s[..n]);
        v.copy_from_slice(&s[n..]);
        Ok(())
    }
}

/// The ends of the internal step handed whole, through which its interpolant is drawn
/// (module docs). diffsol's own interpolant is not in a form the observers can take bead by
/// bead, and for Tsit45 it is of lower order than the step (4 against 5), where the quintic
/// through `x, v, a` at both ends is good to `h^6`.
struct StepEnds {
    start: State,
    end: State,
    /// Beads slower than this at both ends get a linear `a`, as in the embedded pairs
    /// (`atol_v` of [`tolerances`]).
    slow_v: f64,
}

impl StepEnds {
    fn new(n: usize) -> Self {
        StepEnds {
            start: State::zeros(n),
            end: State::zeros(n),
            slow_v: 0.0,
        }
    }
}

impl DenseOutput for DiffsolIntegrator {
    fn bead(&self, i: usize) -> BeadMotion {
        let e = &self.ends;
        let (s, f) = (&e.start, &e.end);
        let (t0, h) = (s.t, f.t - s.t);
        let slow = s.v[i].abs() + f.v[i].abs() < e.slow_v;
        let start = [s.x[i], s.v[i], s.a[i]];
        if self.solver == Solver::Tsit45 {
            BeadMotion::hermite(t0, h, start, [f.x[i], f.v[i], f.a[i]], slow)
        } else {
            BeadMotion::velocity_cubic(t0, h, start, [f.v[i], f.a[i]], slow)
        }
    }
}

impl Integrator for DiffsolIntegrator {
    fn info(&self) -> &'static MethodInfo {
        self.entry().registered()
    }

    fn set_dense_observers(&mut self, all: bool) {
        self.dense = all && !self.explicit_substeps;
        self.sub = self.handed();
    }

    fn dense_output(&self) -> Option<&dyn DenseOutput> {
        self.dense.then_some(self as &dyn DenseOutput)
    }

    fn start(&mut self, chain: &Chain, state: &State) -> Result<(), RunError> {
        self.driver = None;
        self.t_stop = None;
        self.counted = SolverStats::default();
        self.own_evaluations = 0;
        self.dense = false;
        self.sub = self.handed();
        self.ends = StepEnds::new(chain.len());
        self.ends.slow_v = tolerances(chain, state, &self.settings).1;
        self.ybuf = Some(<FaerVec<f64> as diffsol::Vector>::zeros(
            2 * chain.len(),
            Default::default(),
        ));
        let d = launch(self.solver, chain, state, &self.settings)
            .map_err(|e| self.error(state.t, e))?;
        self.driver = Some(d);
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
        if self.driver.is_none() {
            self.start(chain, cur)?;
        }
        let (n, m) = (chain.len(), self.handed());
        if self.sub < m {
            // A sub-step inside the current internal step, from the solver's dense output.
            self.sub += 1;
            let (t0, t1) = self.span;
            let t = t0 + (t1 - t0) * f64::from(self.sub) / f64::from(m);
            let d = self.driver.as_ref().expect("started");
            let y = self.ybuf.as_mut().expect("started");
            if self.sub < m {
                if let Err(e) = d.interpolate(t, y) {
                    return Err(self.error(t, e));
                }
                let y = y.inner().col_as_slice(0);
                next.x.copy_from_slice(&y[..n]);
                next.v.copy_from_slice(&y[n..]);
                next.t = t;
            } else {
                let y = d.y();
                next.x.copy_from_slice(&y[..n]);
                next.v.copy_from_slice(&y[n..]);
                next.t = t1;
            }
            chain.accelerations_xv(&next.x, &next.v, &mut next.a);
            self.own_evaluations += 1;
            counters.force_evaluations += 1;
            if self.dense {
                self.ends.end.copy_from(next);
            }
            return Ok(());
        }
        let d = self.driver.as_mut().expect("started above");
        if self.t_stop != Some(t_max) {
            if let Err(e) = d.set_stop_time(t_max) {
                return Err(self.error(cur.t, e));
            }
            self.t_stop = Some(t_max);
        }
        let t_start = d.t();
        if self.dense {
            // The step starts where the last one handed out ended: the driver's `cur`.
            self.ends.start.copy_from(cur);
        }
        if let Err(e) = d.step() {
            return Err(self.error(cur.t, e));
        }
        let s = d.stats();
        let c = self.counted;
        counters.steps += s.steps - c.steps;
        counters.rejected_steps += (s.error_test_failures + s.newton_failures)
            - (c.error_test_failures + c.newton_failures);
        counters.force_evaluations += s.rhs_calls - c.rhs_calls;
        counters.jacobian_evaluations += s.jacobian_evaluations - c.jacobian_evaluations;
        counters.lu_factorisations += s.linear_solver_setups - c.linear_solver_setups;
        self.counted = s;
        self.span = (t_start, d.t());
        self.sub = 0;
        // The first sub-step (or the whole step).
        self.step(chain, cur, next, t_max, counters)
    }
}

/// Sub-steps per internal step handed to the observers when some observer does not read the
/// adapter's interpolant (module docs).
///
/// Measured on the paper chain (gamma 0.5, N = 100, first-peak times of beads 2..50, largest
/// absolute error against velocity Verlet at dt = 2e-9 s, whose own error is ~3e-13 s), for
/// m = 1, 2, 3, 4 sub-steps:
///
/// | method | rtol | m = 1 | m = 2 | m = 3 | m = 4 | peak from dense output by bisection |
/// |---|---|---|---|---|---|---|
/// | bdf | 1e-8 | 5.4e-10 s | 6.7e-10 | 7.7e-10 | 8.2e-10 | 5.3e-10 |
/// | bdf | 1e-10 | 3.1e-11 | 1.7e-11 | 1.7e-11 | 1.7e-11 | 8.7e-12 |
/// | tr-bdf2, esdirk34 | 1e-8, 1e-10 | same for every m to 3 digits | | | | |
/// | tsit45 | 1e-8 | 5.0e-9 | 6.5e-10 | 2.8e-10 | 1.9e-10 | 2.1e-10 |
/// | tsit45 | 1e-10 | 3.1e-10 | 4.1e-11 | 1.6e-11 | 4.9e-12 | 2.9e-12 |
///
/// For BDF and the ESDIRKs the step is short enough that the Hermite cubic on `(v, a)` adds
/// nothing visible to the solver's own error (on the N = 400 chain at rtol 1e-10 the bead-200
/// arrival moves by 6e-12 s against a solver error of 1.9e-9 s), so they hand over their
/// steps as they are. Tsit45 takes steps 5-15 times longer, where the cubic's error (falling as
/// m^-3) is 25-100 times the solver's: it hands over 4 sub-steps per step, each end from
/// `interpolate` with one force evaluation (+32 % evaluations at rtol 1e-8).
pub const fn default_substeps(solver: Solver) -> u32 {
    match solver {
        Solver::Bdf | Solver::TrBdf2 | Solver::Esdirk34 => 1,
        Solver::Tsit45 => 4,
    }
}
