//! Symplectic Euler, kick first: `v' = v + h a(x)`, `x' = x + h v'`.
//!
//! First order, symplectic, not time reversible (its adjoint is the drift-first variant): the
//! contrast to the second-order methods. One force evaluation per step, `a(x')`, which is both
//! `next.a` and the next step's kick. Note that `v'` is a second-order approximation of the
//! velocity half a step earlier, `v(t + h/2)`; that offset is the O(h) error seen in peak
//! times. Hairer, Lubich & Wanner, *Geometric Numerical Integration*, 2nd ed., Springer 2006,
//! sec. I.1.2 and Theorem VI.3.3; de Vogelaere (1956).

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of symplectic Euler.
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "symplectic-euler",
        summary: "symplectic Euler (kick, then drift), order 1: the contrast",
        citation: "Hairer, Lubich & Wanner, GNI (2006) I.1.2, Thm VI.3.3",
        order: 1,
        symplectic: true,
        time_reversible: false,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(SplittingMethod::new(ENTRY.registered(), table(), s.dt)),
    scheme: Scheme::Splitting(table),
};

/// `K(1) D(1) K(0)`: the final zero kick only evaluates `a(x')` for `next.a`, which the next
/// step's kick uses.
pub fn table() -> Splitting {
    Splitting::new(vec![1.0, 0.0], vec![1.0])
}
