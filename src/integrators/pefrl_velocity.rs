//! PEFRL in velocity form: the kick-first fourth-order scheme of Omelyan, Mryglod & Folk,
//! Comput. Phys. Commun. 146, 188 (2002), eq. (31) with their optimised parameters:
//!
//! ```text
//! K(xi) D((1-2 lambda)/2) K(chi) D(lambda) K(1-2(chi+xi)) D(lambda) K(chi) D((1-2 lambda)/2) K(xi)
//! ```
//!
//! The same family as [`super::pefrl`] with the roles of kicks and drifts exchanged. Fourth
//! order, symplectic, time reversible. The step starts and ends with a kick, so the first
//! kick reuses the previous step's end acceleration and the last one needs `a(x')`, which the
//! state must carry anyway: four force evaluations per step instead of PEFRL's five (FSAL).
//! Only `xi`, `lambda`, `chi` are typed (the paper's digits); the middle kick and the end
//! drifts follow from consistency.

use super::splitting::{Splitting, SplittingMethod};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

/// Registry entry of PEFRL (velocity form).
pub const ENTRY: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "pefrl-velocity",
        summary: "PEFRL 4th order, velocity (kick-first) form: 4 evals per step (FSAL)",
        citation: "Omelyan, Mryglod & Folk, Comput. Phys. Commun. 146, 188 (2002), eq. 31",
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

/// Omelyan, Mryglod & Folk (2002), the velocity-version parameters (16 digits as printed).
#[allow(clippy::excessive_precision)] // the paper's digits, kept as printed
const XI: f64 = 0.1644986515575760;
#[allow(clippy::excessive_precision)]
const LAMBDA: f64 = -0.02094333910398989;
#[allow(clippy::excessive_precision)]
const CHI: f64 = 1.235692651138917;

/// The velocity (kick-first) form of PEFRL with the coefficients `XI`, `LAMBDA`, `CHI`.
pub fn table() -> Splitting {
    let mid = 1.0 - 2.0 * (CHI + XI);
    let end_drift = (1.0 - 2.0 * LAMBDA) / 2.0;
    Splitting::new(
        vec![XI, CHI, mid, CHI, XI],
        vec![end_drift, LAMBDA, LAMBDA, end_drift],
    )
}
