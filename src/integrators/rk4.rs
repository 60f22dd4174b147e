//! The classical fourth-order Runge-Kutta method on `(x, v)' = (v, a(x))`.
//!
//! Kutta, Z. Math. Phys. 46, 435 (1901); Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, sec. II.1 (the classical tableau,
//! c = 0, 1/2, 1/2, 1). Fourth order, neither symplectic nor time reversible: its
//! energy error drifts. The first stage's acceleration is `cur.a` (free); stages 2-4 cost one
//! evaluation each and `a(x')` one more, which is `next.a` and the next step's first stage:
//! 4 evaluations per step.

use super::butcher::{ButcherTableau, RkMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of classical RK4.
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "rk4",
        summary: "classical Runge-Kutta 4 on (x, v); k1 = previous end acceleration",
        citation: "Kutta, Z. Math. Phys. 46, 435 (1901); Hairer, Nørsett & Wanner I (1993) II.1",
        order: 4,
        symplectic: false,
        time_reversible: false,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(RkMethod::new(ENTRY.registered(), tableau(), s.dt)),
    scheme: Scheme::RungeKutta(tableau),
};

/// The classical tableau; the nodes `c` are the row sums.
pub fn tableau() -> ButcherTableau {
    ButcherTableau::explicit(
        vec![vec![], vec![0.5], vec![0.0, 0.5], vec![0.0, 0.0, 1.0]],
        vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    )
}
