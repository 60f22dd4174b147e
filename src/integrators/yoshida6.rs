//! Yoshida sixth order, solution A: the symmetric composition of seven velocity-Verlet steps
//! `S(w3 h) S(w2 h) S(w1 h) S(w0 h) S(w1 h) S(w2 h) S(w3 h)`.
//!
//! Yoshida, Phys. Lett. A 150, 262 (1990), Table 1 (solution A); Hairer, Lubich & Wanner,
//! *Geometric Numerical Integration*, 2nd ed., sec. V.3.2. Sixth order,
//! symplectic, time reversible; kick-first form, 7 force evaluations per step, `next.a` free.
//! `w1, w2, w3` are Yoshida's printed digits; `w0 = 1 - 2 (w1 + w2 + w3)` (consistency).

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of Yoshida's 6th-order composition.
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "yoshida6",
        summary: "Yoshida 6th order (solution A), 7-stage composition of velocity Verlet",
        citation: "Yoshida, Phys. Lett. A 150, 262 (1990), Table 1, solution A",
        order: 6,
        symplectic: true,
        time_reversible: true,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(SplittingMethod::new(ENTRY.registered(), table(), s.dt)),
    scheme: Scheme::Splitting(table),
};

/// Yoshida (1990), Table 1, solution A: w1, w2, w3.
const W: [f64; 3] = [
    -0.117767998417887e1,
    0.235573213359357e0,
    0.784513610477560e0,
];

/// Symmetric composition of velocity Verlet with the weights `W`.
pub fn table() -> Splitting {
    Splitting::symmetric_verlet_composition(&W)
}
