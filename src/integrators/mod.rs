//! Integrators: one trait, one file per method, one registry.
//!
//! To add a method: write `integrators/my_method.rs` with a `pub const ENTRY: MethodEntry`
//! and add one line to [`METHODS`]. Everything else (config, `--method`, `granchain methods`,
//! the order and conservation tests, benchmarks) iterates the registry.

use crate::chain::Chain;
use crate::error::{InvalidValue, RunError};
use crate::state::State;
use serde::Serialize;

pub mod active;
pub mod butcher;
mod clock;
pub mod diffsol_adapter;
pub mod dop853;
pub mod dopri5;
pub mod embedded;
pub mod forest_ruth;
pub mod leapfrog;
pub mod pefrl;
pub mod pefrl_velocity;
pub mod rk4;
pub mod rk4_contact;
pub mod rkn4;
pub mod rkn64;
pub mod splitting;
pub mod symplectic_euler;
pub mod velocity_verlet;
pub mod yoshida6;
pub mod yoshida8;

pub use clock::StepClock;

/// What a method is, for the registry, `granchain methods` and the tests.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MethodInfo {
    /// Name used in configs and on the command line (kebab-case).
    pub name: &'static str,
    /// One line saying what it is.
    pub summary: &'static str,
    /// Literature reference.
    pub citation: &'static str,
    /// Classical order on smooth problems.
    pub order: u32,
    pub symplectic: bool,
    pub time_reversible: bool,
    pub adaptive: bool,
    pub implicit: bool,
    /// Force evaluations per step (fixed-step methods; FSAL reuse counted once); 0 when it
    /// varies (adaptive and implicit methods).
    pub evals_per_step: u32,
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

/// A registered method: its description and its constructor.
pub struct MethodEntry {
    pub info: MethodInfo,
    pub make: fn(&Settings) -> Box<dyn Integrator>,
}

/// Every method granchain knows, in the order `granchain methods` lists them.
pub static METHODS: &[MethodEntry] = &[
    velocity_verlet::ENTRY,
    leapfrog::ENTRY,
    symplectic_euler::ENTRY,
    forest_ruth::ENTRY,
    pefrl::ENTRY,
    pefrl_velocity::ENTRY,
    yoshida6::ENTRY,
    yoshida8::ENTRY,
    rk4::ENTRY,
    rkn4::ENTRY,
    diffsol_adapter::BDF,
    diffsol_adapter::TR_BDF2,
    diffsol_adapter::ESDIRK34,
    diffsol_adapter::TSIT45,
    dopri5::ENTRY,
    dopri5::RELEASE,
    dop853::ENTRY,
    dop853::RELEASE,
    rkn64::ENTRY,
    rk4_contact::ENTRY,
];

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
