//! Dormand-Prince 5(4), the FSAL pair of MATLAB's `ode45` and Hairer's DOPRI5, in granchain's
//! own adaptive engine ([`super::embedded`]).
//!
//! Dormand & Prince, "A family of embedded Runge-Kutta formulae", J. Comput. Appl. Math. 6,
//! 19 (1980); coefficients as in Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, sec. II.5, Table 5.2. Seven stages, the seventh at
//! the new point (FSAL), fifth-order propagation (local extrapolation), fourth-order embedded
//! estimate, which needs the seventh stage: 6 evaluations per attempt, accepted or rejected.
//! Controller clamps (0.2, 10) as in DOPRI5.
//!
//! `dopri5-release` is the same pair with release landing ([`super::embedded`], module docs).

use super::embedded::{Embedded, NystromPair, Options};
use super::{MethodEntry, MethodInfo, Scheme, Settings, StepControl};

const fn info(name: &'static str, summary: &'static str) -> MethodInfo {
    MethodInfo {
        name,
        summary,
        citation: "Dormand & Prince, J. Comput. Appl. Math. 6, 19 (1980); Hairer, Norsett & Wanner I (1993) II.5",
        symplectic: false,
        time_reversible: false,
        implicit: false,
        step_control: StepControl::Adaptive,
        ..MethodInfo::DERIVED
    }
}

/// Registry entry of dopri5.
pub const ENTRY: MethodEntry = MethodEntry {
    info: info(
        "dopri5",
        "adaptive Dormand-Prince 5(4), FSAL, granchain's own engine (x and v tolerances)",
    ),
    make: |s: &Settings| Box::new(Embedded::new(ENTRY.registered(), pair(), s, Options::default())),
    scheme: Scheme::EmbeddedPair(pair),
};

/// Registry entry of dopri5 landing on contact releases.
pub const RELEASE: MethodEntry = MethodEntry {
    info: info(
        "dopri5-release",
        "dopri5 whose steps end exactly on contact releases (located from the step's quintic)",
    ),
    make: |s: &Settings| {
        let o = Options {
            land_releases: true,
            ..Options::default()
        };
        Box::new(Embedded::new(RELEASE.registered(), pair(), s, o))
    },
    scheme: Scheme::EmbeddedPair(pair),
};

/// Rows of `A` (strictly lower triangular; the last row is `b`).
pub fn a() -> Vec<Vec<f64>> {
    vec![
        vec![],
        vec![1.0 / 5.0],
        vec![3.0 / 40.0, 9.0 / 40.0],
        vec![44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        vec![
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        vec![
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        b()[..6].to_vec(),
    ]
}

/// Fifth-order weights.
pub fn b() -> Vec<f64> {
    vec![
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ]
}

/// Fourth-order (embedded) weights.
pub fn bhat() -> Vec<f64> {
    vec![
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ]
}

/// Dormand-Prince 5(4) in Nyström form.
pub fn pair() -> NystromPair {
    NystromPair::from_rk(&a(), &b(), &bhat(), 5, 4)
}
