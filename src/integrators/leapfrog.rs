//! Position Verlet / leapfrog, drift-kick-drift: `x_half = x + h/2 v`,
//! `v' = v + h a(x_half)`, `x' = x_half + h/2 v'`.
//!
//! Second order, symplectic, time reversible. The trajectory needs one force evaluation per
//! step (at the midpoint); leaving `next.a = a(x')` valid for the observers costs a second
//! one, which is counted: 2 evaluations per step. Verlet, Phys. Rev. 159, 98 (1967);
//! Hairer, Lubich & Wanner, *Geometric Numerical Integration*, 2nd ed., Springer 2006,
//! sec. I.1.4 (the adjoint of velocity Verlet, eq. (1.17) with the roles of q and p swapped).

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of leapfrog (position Verlet).
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "leapfrog",
        summary: "position Verlet (drift-kick-drift); 2nd eval per step only to leave a(x') valid",
        citation: "Verlet, Phys. Rev. 159, 98 (1967); Hairer, Lubich & Wanner, GNI (2006) I.1.4",
        order: 2,
        symplectic: true,
        time_reversible: true,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(SplittingMethod::new(ENTRY.registered(), table(), s.dt)),
    scheme: Scheme::Splitting(table),
};

/// `D(1/2) K(1) D(1/2)`.
pub fn table() -> Splitting {
    Splitting::position_form(&[0.5, 0.5], &[1.0])
}
