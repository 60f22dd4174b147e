//! PEFRL, the position-extended Forest-Ruth-like fourth-order scheme of Omelyan, Mryglod &
//! Folk, Comput. Phys. Commun. 146, 188 (2002), with their optimised parameters:
//!
//! ```text
//! D(xi) K((1-2 lambda)/2) D(chi) K(lambda) D(1-2(chi+xi)) K(lambda) D(chi) K((1-2 lambda)/2) D(xi)
//! ```
//!
//! Fourth order, symplectic, time reversible, with an error constant about 20 times smaller
//! than Forest-Ruth's. The scheme starts and ends with a drift: four force evaluations per
//! step move the trajectory, and a fifth, `a(x')`, is spent only to leave `next.a` valid for
//! the observers (5 counted per step). Only `xi`, `lambda`, `chi` are typed (the paper's
//! digits); the middle drift and the end kicks follow from consistency.

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of PEFRL (position form).
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "pefrl",
        summary: "PEFRL 4th order (drift first); 5th eval per step only to leave a(x') valid",
        citation: "Omelyan, Mryglod & Folk, Comput. Phys. Commun. 146, 188 (2002)",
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

/// Omelyan, Mryglod & Folk (2002), the PEFRL parameters (16 digits as printed).
const XI: f64 = 0.1786178958448091;
const LAMBDA: f64 = -0.2123418310626054;
#[allow(clippy::excessive_precision)] // the paper's 16 digits, kept as printed
const CHI: f64 = -0.06626458266981849;

/// The position (drift-first) form of PEFRL with the coefficients `XI`, `LAMBDA`, `CHI`.
pub fn table() -> Splitting {
    let mid = 1.0 - 2.0 * (CHI + XI);
    let end_kick = (1.0 - 2.0 * LAMBDA) / 2.0;
    Splitting::position_form(
        &[XI, CHI, mid, CHI, XI],
        &[end_kick, LAMBDA, LAMBDA, end_kick],
    )
}
