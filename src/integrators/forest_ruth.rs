//! Forest-Ruth / Yoshida fourth order: the symmetric "triple jump" composition of velocity
//! Verlet, `S(theta h) S((1 - 2 theta) h) S(theta h)` with `theta = 1 / (2 - 2^{1/3})`.
//!
//! Fourth order, symplectic, time reversible. Forest & Ruth, Physica D 43, 105 (1990) give
//! the scheme in drift-first form; Yoshida, Phys. Lett. A 150, 262 (1990), derives it as
//! this composition. We use the kick-first (velocity-Verlet) form so the end
//! acceleration is the next step's first kick: 3 force evaluations per step, `next.a` free.
//! Both weights follow from the order conditions `2 theta + g = 1`, `2 theta^3 + g^3 = 0`;
//! nothing is typed.

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of Forest-Ruth.
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "forest-ruth",
        summary: "Forest-Ruth / Yoshida 4th order, triple-jump composition of velocity Verlet",
        citation: "Forest & Ruth, Physica D 43, 105 (1990); Yoshida, Phys. Lett. A 150, 262 (1990)",
        order: 4,
        symplectic: true,
        time_reversible: true,
        implicit: false,
        step_control: StepControl::Fixed,
        ..MethodInfo::DERIVED
    },
    make: |s: &Settings| Box::new(SplittingMethod::new(ENTRY.registered(), table(), s.dt)),
    scheme: Scheme::Splitting(table),
};

/// Triple jump of velocity Verlet with weights `theta, 1 - 2 theta, theta`, `theta = 1 / (2 - 2^(1/3))`.
pub fn table() -> Splitting {
    let theta = 1.0 / (2.0 - 2f64.cbrt());
    Splitting::verlet_composition(&[theta, 1.0 - 2.0 * theta, theta])
}
