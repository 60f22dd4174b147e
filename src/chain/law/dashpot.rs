//! Linear dashpot in parallel with the contact law: `F = k d^n + c d'` while the beads touch
//! (Herbold & Nesterenko, Phys. Rev. E 75, 021304 (2007), for shocks in granular chains; with
//! `n = 1` it is the linear spring-dashpot of discrete-element codes, whose restitution is
//! that of a damped harmonic oscillator, [`crate::theory::restitution::dashpot_linear`]).

/// The linear dashpot: damping coefficient `eta(d) = c` (N s/m), independent of the overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dashpot;

impl Dashpot {
    /// `eta(d) = c` for the dashpot coefficient `c` (N s/m).
    #[inline(always)]
    pub fn viscosity(self, _k: f64, c: f64, _d: f64) -> f64 {
        c
    }

    /// `d eta / dd = 0`.
    #[inline(always)]
    pub fn viscosity_slope(self, _k: f64, _c: f64, _d: f64) -> f64 {
        0.0
    }
}
