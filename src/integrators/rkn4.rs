//! The three-stage fourth-order Runge-Kutta-Nyström method for `x'' = a(x)`:
//!
//! ```text
//! c    | abar            b     bbar = b (1 - c)
//! 0    |                 1/6   1/6
//! 1/2  | 1/8             2/3   1/3
//! 1    | 0    1/2        1/6   0
//! ```
//!
//! Nyström, Acta Soc. Sci. Fenn. 50 (13), 1 (1925); Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., Springer 1993, sec. II.14. It is what RK4
//! becomes when applied to a second-order equation whose force does not depend on `v`
//! (stages 2 and 3 of RK4 share one force evaluation). Fourth order, not symplectic, not
//! time reversible. First stage `cur.a` (free), stages 2-3 one evaluation each, plus `a(x')`
//! for `next.a`: 3 evaluations per step.

use super::butcher::{NystromTableau, RknMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of the 3-stage RKN4.
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "rkn4",
        summary: "Runge-Kutta-Nystrom 4th order, 3 stages (Nystrom 1925) for x'' = a(x)",
        citation:
            "Nystrom, Acta Soc. Sci. Fenn. 50(13) (1925); Hairer, Norsett & Wanner I (1993) II.14",
        order: 4,
        symplectic: false,
        time_reversible: false,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(RknMethod::new(ENTRY.registered(), tableau(), s.dt)),
    scheme: Scheme::Nystrom(tableau),
};

/// Nodes, `abar` and `b` as printed; `bbar` is computed by [`NystromTableau::new`].
pub fn tableau() -> NystromTableau {
    NystromTableau::new(
        vec![0.0, 0.5, 1.0],
        vec![vec![], vec![1.0 / 8.0], vec![0.0, 0.5]],
        vec![1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    )
}
