//! Integrators: one trait, one file per method, one registry.
//!
//! To add a method: write `integrators/my_method.rs` with a `pub const ENTRY: MethodEntry`
//! (its facts, its constructor and its coefficient table, [`Scheme`]) and add one line to the
//! `registry!` list below, which declares the module and registers the entry. Everything else
//! (config, `--method`, `granchain methods`, the order, symmetry, conservation and agreement
//! tests, benchmarks) iterates the registry; facts that follow from the table (evaluations
//! per step, an embedded pair's order) are derived, not typed. A fixed-step method holds only
//! its scheme: [`FixedStep`] owns the step clock, the active region and the counters.

use crate::chain::Chain;
use crate::error::{InvalidValue, RunError};
use crate::observe::DenseOutput;
use crate::state::State;
use serde::Serialize;
use std::sync::LazyLock;

pub mod active;
pub mod butcher;
mod clock;
pub mod embedded;
pub mod fixed_step;
pub mod scales;
pub mod splitting;
pub mod velocity_kick;

pub use clock::StepClock;
pub use fixed_step::{FixedScheme, FixedStep};

/// How a method chooses its steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepControl {
    /// Every step is `dt` (the last one shortened to land on the end time).
    Fixed,
    /// An error estimate held to `rtol` / `atol` chooses the steps; `dt` is the first guess.
    Adaptive,
    /// Steps of `dt`, except in graded windows around the contact events the method locates
    /// (rolling back when it finds one late): `dt` drives it, but the step sequence depends
    /// on the solution, so it is run, refined and reported like an adaptive method
    /// (`rk4-contact`).
    EventWindows,
}

impl StepControl {
    /// The `adaptive` column of `granchain methods` (and field of its JSON): true unless every
    /// step is `dt`. Study, advise, validation and the stability check read it.
    pub const fn adaptive(self) -> bool {
        !matches!(self, StepControl::Fixed)
    }
}

/// What a method is, for the registry, `granchain methods` and the tests.
///
/// A method file states the facts in the first block of fields; the registry fills in the
/// derived ones (`adaptive`, `evals_per_step`, and `order` of an embedded pair) from
/// `step_control` and the entry's [`Scheme`]. Read a method's description from [`METHODS`]
/// or [`find`] (derived fields filled in), not from a method file's `ENTRY` constant.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MethodInfo {
    /// Name used in configs and on the command line (kebab-case).
    pub name: &'static str,
    /// One line saying what it is.
    pub summary: &'static str,
    /// Literature reference.
    pub citation: &'static str,
    /// Classical order on smooth problems (of the propagated solution for an embedded pair,
    /// taken from the pair by the registry).
    pub order: u32,
    /// Whether the method changes its order within a run (diffsol's BDF: from 1 while its
    /// history builds up, to at most `order`), so that an order measured over a run may fall
    /// below `order - 1` for no fault of the method.
    pub variable_order: bool,
    /// Whether the flow map of a step is symplectic.
    pub symplectic: bool,
    /// Whether a step is time-symmetric (its adjoint is itself).
    pub time_reversible: bool,
    /// Derived: `step_control.adaptive()` (the `adaptive` column of `granchain methods`).
    pub adaptive: bool,
    /// Whether the method solves an implicit equation per step (diffsol's BDF and ESDIRKs).
    pub implicit: bool,
    /// Derived: force evaluations per step of a fixed-step method, from its coefficient table
    /// (the first stage reuses the previous step's end acceleration, first same as last, so
    /// it is counted once); 0 when it varies (adaptive and implicit methods).
    pub evals_per_step: u32,
    /// How the steps are chosen. Not serialised: summary.json and the reports keep the
    /// fields they had (`adaptive` carries the same meaning as before).
    #[serde(skip)]
    pub step_control: StepControl,
    /// Derived: whether the method runs velocity-dependent forces `a(x, v)` (damped
    /// contacts), decided per family of [`Scheme`] (docs/dissipation.md §4): explicit
    /// Runge-Kutta methods on `(x, v)`, the embedded RK pairs (stage velocities from their
    /// matrix `A`) and splittings (with the trapezoidal velocity kick of [`velocity_kick`])
    /// do; Nyström methods and pairs (`x'' = a(x)` only) do not, and refuse a damped chain.
    /// A method with an [`Scheme::Opaque`] table (diffsol's, `rk4-contact`) states it in its
    /// own file instead.
    pub velocity_forces: bool,
}

impl MethodInfo {
    /// The derived fields' placeholders for a method file's `..MethodInfo::DERIVED`; the
    /// registry replaces them.
    pub const DERIVED: MethodInfo = MethodInfo {
        name: "",
        summary: "",
        citation: "",
        order: 0,
        variable_order: false,
        symplectic: false,
        time_reversible: false,
        adaptive: false,
        implicit: false,
        evals_per_step: 0,
        step_control: StepControl::Fixed,
        velocity_forces: false,
    };
}

/// Settings a method is built from. Units: seconds for `dt`; `atol` is for displacements in
/// metres (velocity tolerance is scaled by the striker speed / natural time, see diffsol).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Settings {
    /// Fixed time step, s (fixed-step methods; first step guess otherwise).
    pub dt: f64,
    /// Relative tolerance (adaptive methods).
    pub rtol: f64,
    /// Absolute tolerance (adaptive methods); `None` picks one from the chain's scales.
    pub atol: Option<f64>,
}

/// Work counters, counted in one place for every method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Counters {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts (adaptive methods).
    pub rejected_steps: u64,
    /// Force (right-hand-side) evaluations, including those of rejected attempts.
    pub force_evaluations: u64,
    /// Jacobian evaluations (implicit methods).
    pub jacobian_evaluations: u64,
    /// LU factorisations (implicit methods).
    pub lu_factorisations: u64,
}

/// One integration method.
///
/// The driver calls [`Integrator::start`] once, then [`Integrator::step`] until a stop
/// condition holds, swapping `cur` and `next` after each step.
pub trait Integrator: Send {
    /// The registry entry of this method.
    fn info(&self) -> &'static MethodInfo;

    /// Prepare a run from `state` (with `state.a` valid).
    fn start(&mut self, _chain: &Chain, _state: &State) -> Result<(), RunError> {
        Ok(())
    }

    /// If the method tracks it: the number of leading beads that may be non-zero; beads from
    /// there on have displacement, velocity and acceleration exactly zero in the state the last
    /// step produced (observers skip them). `None`: every bead may be non-zero.
    fn active_len(&self) -> Option<usize> {
        None
    }

    /// Whether the state the last step produced is an interpolated point inside one of the
    /// method's own steps (the adaptive pairs hand the observers sub-steps of a long step), not
    /// a step end. The driver samples the invariants at step ends only. Such a state's `a` may
    /// be the interpolant's second derivative rather than `accelerations(x)` (the embedded
    /// pairs: `integrators/embedded.rs`, "What the observers see").
    fn interpolated(&self) -> bool {
        false
    }

    /// The method's own interpolant of the internal step that contains the step it produced
    /// last, if it has one (the embedded pairs' quintic Hermite); observers locate events on
    /// it ([`crate::observe::dense`]).
    fn dense_output(&self) -> Option<&dyn DenseOutput> {
        None
    }

    /// Told by the driver after [`Integrator::start`]: every observer of the run reads
    /// [`Integrator::dense_output`] ([`crate::observe::Observer::reads_dense_output`]), so a
    /// method that cuts its steps into sub-steps for the observers' cubics need not.
    fn set_dense_observers(&mut self, _all: bool) {}

    /// Advance one step from `cur`, writing the new state into `next` (`t`, `x`, `v` and
    /// `a = accelerations(x)` all valid on return). The step ends at `t_max` at the latest.
    /// Must not allocate.
    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        counters: &mut Counters,
    ) -> Result<(), RunError>;
}

/// The coefficient table a method is driven by, for the registry's derived facts and for
/// the tests that check order conditions and symmetry of every table.
#[derive(Clone, Copy)]
pub enum Scheme {
    /// A splitting (composition) method, [`splitting::Splitting`].
    Splitting(fn() -> splitting::Splitting),
    /// An explicit Runge-Kutta method on `(x, v)`.
    RungeKutta(fn() -> butcher::ButcherTableau),
    /// An explicit Runge-Kutta-Nyström method.
    Nystrom(fn() -> butcher::NystromTableau),
    /// An embedded (adaptive) Runge-Kutta-Nyström pair.
    EmbeddedPair(fn() -> embedded::NystromPair),
    /// No table the tests can read (diffsol's solvers, `rk4-contact`).
    Opaque,
}

impl Scheme {
    /// Force evaluations per fixed step: one per drift of a splitting, one per stage of an
    /// explicit RK or RKN method (stage 1 is the previous end acceleration, and the last
    /// evaluation, `a(x')`, is the next step's stage 1); 0 for the others.
    pub fn evals_per_step(&self) -> u32 {
        match self {
            Scheme::Splitting(t) => t().evals_per_step(),
            Scheme::RungeKutta(t) => t().stages() as u32,
            Scheme::Nystrom(t) => t().stages() as u32,
            Scheme::EmbeddedPair(_) | Scheme::Opaque => 0,
        }
    }
}

impl Scheme {
    /// Whether a method of this family runs velocity-dependent forces (docs/dissipation.md
    /// §4): an explicit RK method evaluates `a(X_i, V_i)` at its stage velocities, a
    /// splitting kicks with the trapezoidal velocity kick ([`velocity_kick`]), an embedded
    /// pair that is an RK pair on `(x, v)` (dopri5, dop853) forms its stage velocities from its
    /// kept matrix `A` ([`embedded`], "Velocity-dependent forces"); a Nyström tableau or pair
    /// is derived for `x'' = a(x)` (its stages carry no velocities), and an opaque method
    /// does not say.
    pub fn velocity_forces(&self) -> bool {
        match self {
            Scheme::Splitting(_) | Scheme::RungeKutta(_) => true,
            Scheme::EmbeddedPair(pair) => pair().velocity_forces(),
            Scheme::Nystrom(_) | Scheme::Opaque => false,
        }
    }
}

/// The names of the registered methods that run velocity-dependent (damped) forces.
pub fn velocity_force_methods() -> Vec<&'static str> {
    METHODS
        .iter()
        .filter(|m| m.info.velocity_forces)
        .map(|m| m.info.name)
        .collect()
}

/// Refuse a damped chain for a method that cannot run velocity-dependent forces: the error
/// names the methods that can (`integrator.method`, exit 2 like every config error).
pub fn check_velocity_forces(entry: &MethodEntry, chain: &Chain) -> Result<(), InvalidValue> {
    if !chain.is_damped() || entry.info.velocity_forces {
        return Ok(());
    }
    Err(InvalidValue::new(
        "integrator.method",
        format!("\"{}\"", entry.info.name),
        format!(
            "cannot run velocity-dependent (damped) contact forces (chain.dissipation); methods that can: {}",
            velocity_force_methods().join(", ")
        ),
    ))
}

/// A registered method: its description, its constructor and its coefficient table.
pub struct MethodEntry {
    /// What the method is (derived fields filled in when read from [`METHODS`]).
    pub info: MethodInfo,
    /// Builds the method from its settings.
    pub make: fn(&Settings) -> Box<dyn Integrator>,
    /// The table the method is driven by.
    pub scheme: Scheme,
}

impl MethodEntry {
    /// This entry as registered, with the derived facts filled in.
    ///
    /// # Panics
    /// If no registered method has this entry's name (a method file whose entry is missing
    /// from the registry).
    pub fn registered(&self) -> &'static MethodInfo {
        match METHODS.iter().find(|m| m.info.name == self.info.name) {
            Some(m) => &m.info,
            None => panic!("method `{}` is not in the registry", self.info.name),
        }
    }

    fn derive(&self) -> MethodEntry {
        let mut info = self.info;
        info.adaptive = info.step_control.adaptive();
        info.evals_per_step = if info.adaptive || info.implicit {
            0
        } else {
            self.scheme.evals_per_step()
        };
        if let Scheme::EmbeddedPair(pair) = self.scheme {
            info.order = pair().order;
        }
        // An opaque method states the fact in its own file; the others derive it.
        info.velocity_forces = match self.scheme {
            Scheme::Opaque => self.info.velocity_forces,
            _ => self.scheme.velocity_forces(),
        };
        MethodEntry {
            info,
            make: self.make,
            scheme: self.scheme,
        }
    }
}

/// Declares every method module and lists its entries, in the order `granchain methods`
/// lists them: adding a method is its file plus one line here.
macro_rules! registry {
    ($($module:ident => [$($entry:ident),+],)+) => {
        $(pub mod $module;)+
        const DECLARED: &[MethodEntry] = &[$($($module::$entry,)+)+];
    };
}

registry! {
    velocity_verlet => [ENTRY],
    leapfrog => [ENTRY],
    symplectic_euler => [ENTRY],
    forest_ruth => [ENTRY],
    pefrl => [ENTRY],
    pefrl_velocity => [ENTRY],
    yoshida6 => [ENTRY],
    yoshida8 => [ENTRY],
    mclachlan_sb3a => [ENTRY],
    rk4 => [ENTRY],
    rkn4 => [ENTRY],
    diffsol_adapter => [BDF, TR_BDF2, ESDIRK34, TSIT45],
    dopri5 => [ENTRY, RELEASE],
    dop853 => [ENTRY, RELEASE],
    rkn64 => [ENTRY],
    rk4_contact => [ENTRY],
}

static REGISTERED: LazyLock<Vec<MethodEntry>> =
    LazyLock::new(|| DECLARED.iter().map(MethodEntry::derive).collect());

/// The registry: every method granchain knows, derived facts filled in. Reads as a slice of
/// [`MethodEntry`] (`METHODS.iter()`, `METHODS[0]`, `for m in METHODS`).
#[derive(Debug, Clone, Copy)]
pub struct Registry;

impl std::ops::Deref for Registry {
    type Target = [MethodEntry];
    fn deref(&self) -> &[MethodEntry] {
        &REGISTERED
    }
}

impl IntoIterator for Registry {
    type Item = &'static MethodEntry;
    type IntoIter = std::slice::Iter<'static, MethodEntry>;
    fn into_iter(self) -> Self::IntoIter {
        REGISTERED.iter()
    }
}

/// Every method granchain knows, in the order `granchain methods` lists them.
pub static METHODS: Registry = Registry;

/// Look a method up by name; an unknown name gets the closest valid one suggested.
pub fn find(name: &str) -> Result<&'static MethodEntry, InvalidValue> {
    METHODS.iter().find(|m| m.info.name == name).ok_or_else(|| {
        let names: Vec<&str> = METHODS.iter().map(|m| m.info.name).collect();
        let hint = crate::suggest::closest(name, &names)
            .map(|s| format!("did you mean `{s}`? "))
            .unwrap_or_default();
        InvalidValue::new(
            "integrator.method",
            format!("\"{name}\""),
            format!("unknown method; {hint}valid: {}", names.join(", ")),
        )
    })
}
