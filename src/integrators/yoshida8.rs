//! Yoshida eighth order, solution A: the symmetric composition of fifteen velocity-Verlet
//! steps `S(w7 h) ... S(w1 h) S(w0 h) S(w1 h) ... S(w7 h)`.
//!
//! Yoshida, Phys. Lett. A 150, 262 (1990), Table 2 (solution A). Eighth order, symplectic,
//! time reversible; kick-first form, 15 force evaluations per step, `next.a` free. Its
//! substeps reach |w| = 2.45 h, so it is stable only for h below about 0.8 / omega_max.
//! `w1 .. w7` are Yoshida's printed digits; `w0 = 1 - 2 (w1 + ... + w7)` (consistency).

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of Yoshida's 8th-order composition.
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "yoshida8",
        summary: "Yoshida 8th order (solution A), 15-stage composition of velocity Verlet",
        citation: "Yoshida, Phys. Lett. A 150, 262 (1990), Table 2, solution A",
        order: 8,
        symplectic: true,
        time_reversible: true,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(SplittingMethod::new(ENTRY.registered(), table(), s.dt)),
    scheme: Scheme::Splitting(table),
};

/// Yoshida (1990), Table 2, solution A: w1 .. w7.
const W: [f64; 7] = [
    -0.161582374150097e1,
    -0.244699182370524e1,
    -0.716989419708120e-2,
    0.244002732616735e1,
    0.157739928123617e0,
    0.182020630970714e1,
    0.104242620869991e1,
];

/// Symmetric composition of velocity Verlet with the weights `W`.
pub fn table() -> Splitting {
    Splitting::symmetric_verlet_composition(&W)
}
