//! Contact laws, and the one place where a law is matched to a kernel and a SIMD level.
//!
//! A law is one file in this folder: a type implementing [`Law`] with its force (for the
//! kernels), its tangent stiffness (for the Jacobian) and its potential (for the energy).
//! It is registered by one line in the `contact_laws!` list of this file, which generates the
//! [`ContactLaw`] enum a [`Chain`](super::Chain) stores and `ContactLaw::run`, the only match
//! from the chain's law to a concrete type and a SIMD level. Every kernel (the force kernels
//! and fused steps of [`crate::kernels`], the potential energy) is generic over [`Law`], so
//! the compiler builds one copy per law with the law's arithmetic inlined into the loop: the
//! Hertz path computes `d^{3/2}` as `d * sqrt(d)` (one correctly rounded `sqrt`, no `powf`).
//! Code outside the loops (the Jacobian, single contacts) calls the same methods through
//! [`ContactLaw`].
//!
//! # Velocity-dependent (dissipative) contacts
//!
//! Damping is not a law of its own but a [`Damping`] the chain carries on top of its elastic
//! law (`damping`): a model ([`Viscoelastic`], Kuwabara & Kono, Jpn. J. Appl. Phys. 26, 1230
//! (1987), Brilliantov et al., Phys. Rev. E 53, 5382 (1996); [`Dashpot`]), an end-of-contact
//! rule and one coefficient per contact. The elastic kernels above never see it: a chain
//! without damping runs exactly the code it always ran (fused and hand-written kernels
//! included), and a damped chain takes the generic velocity-dependent path of
//! `Chain::accelerations_xv` (`src/chain/damped.rs`), compiled per law through the same
//! `Kernel` dispatch. docs/dissipation.md has the physics and the numerics.

mod damping;
mod dashpot;
mod viscoelastic;

pub use damping::{contact_force as damped_force, ContactEnd, Damping, DampingModel};
pub use dashpot::Dashpot;
pub use viscoelastic::{dissipative_constant, Viscoelastic};

mod hertz;
mod power;

pub use hertz::Hertz;
pub use power::Power;

use crate::simd::Level;

/// A contact law: force, tangent stiffness and potential of one contact of stiffness `k` at
/// overlap `d >= 0` (the callers clamp `d` with `max(d, 0)`, so an open contact is `d = 0`).
///
/// Every method is called inside the per-contact loops and must be `#[inline(always)]`.
/// The operations and their order are part of the bit-for-bit contract of the kernels
/// (no fused multiply-add; the same expression at every SIMD level).
pub trait Law: Copy + Send + Sync + 'static {
    /// Compile the generic kernels for every SIMD level (`true`), or only for the portable
    /// level (`false`: for laws whose arithmetic does not vectorise, such as `powf` calls).
    const SIMD: bool;
    /// The force `F(d)` of a contact of stiffness `k`, N.
    fn force(self, k: f64, d: f64) -> f64;
    /// The tangent stiffness `dF/dd` at `d`, N/m, for the Jacobian. Must give NaN for NaN `d`
    /// (diffsol probes the sparsity pattern with NaN; [`Power`] with `n = 1` gives `k`).
    fn tangent(self, k: f64, d: f64) -> f64;
    /// The potential `V(d)` with `V' = F` and `V(0) = 0`, J.
    fn potential(self, k: f64, d: f64) -> f64;
    /// The exponent `n` of the force `F ~ k d^n`: the collision time scales and the stability
    /// limit are formed from it.
    fn exponent(self) -> f64;
}

/// A kernel written once for every law: [`ContactLaw::run`] calls it with the chain's law as
/// a concrete type, at the SIMD level asked for.
pub(crate) trait Kernel: Sized {
    /// What the kernel returns.
    type Output;
    /// The kernel for law `L`; `PRE`: the chain is precompressed (contacts have a static
    /// overlap). Must be `#[inline(always)]` so that it is compiled at the dispatched level.
    fn run<L: Law, const PRE: bool>(self, law: L) -> Self::Output;
    /// True when [`Kernel::hertz_at`] has a hand-written kernel for the Hertz law at `level`.
    fn has_hertz_at(&self, _level: Level) -> bool {
        false
    }
    /// The hand-written Hertz kernel at `level` (only called when [`Kernel::has_hertz_at`]).
    ///
    /// # Safety
    /// The CPU must support `level`.
    unsafe fn hertz_at<const PRE: bool>(self, _level: Level) -> Self::Output {
        unreachable!("no hand-written kernel at this level")
    }
}

/// Run `kernel` with the concrete law `law`: the hand-written Hertz kernel when there is one
/// at `level`, else the generic kernel compiled for `level` (or portable, see [`Law::SIMD`]).
#[inline(always)]
fn run_law<L: Law, K: Kernel>(law: L, level: Level, precompressed: bool, kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if std::any::TypeId::of::<L>() == std::any::TypeId::of::<Hertz>() && kernel.has_hertz_at(level)
    {
        // SAFETY: the level is never above what the CPU supports (`simd::level`).
        return unsafe {
            if precompressed {
                kernel.hertz_at::<true>(level)
            } else {
                kernel.hertz_at::<false>(level)
            }
        };
    }
    match (precompressed, L::SIMD) {
        (false, true) => crate::dispatch!(level, kernel.run::<L, false>(law)),
        (true, true) => crate::dispatch!(level, kernel.run::<L, true>(law)),
        (false, false) => kernel.run::<L, false>(law),
        (true, false) => kernel.run::<L, true>(law),
    }
}

/// The registry of laws: one line per law, `Variant(parameter: type) => constructor`.
macro_rules! contact_laws {
    ($( $(#[$doc:meta])* $variant:ident $(($param:ident: $ty:ty))? => $make:expr, )*) => {
        /// The law a chain uses, resolved once; kernels are matched to it outside the hot
        /// loops (by `ContactLaw::run`, crate-internal).
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
        pub enum ContactLaw {
            $( $(#[$doc])* $variant $(($ty))?, )*
        }

        impl ContactLaw {
            /// Run `kernel` with this law as a concrete [`Law`] type, at `level`
            /// (`precompressed`: the chain has a static precompression).
            #[inline]
            pub(crate) fn run<K: Kernel>(
                self,
                level: Level,
                precompressed: bool,
                kernel: K,
            ) -> K::Output {
                match self {
                    $( ContactLaw::$variant $(($param))? => {
                        run_law($make, level, precompressed, kernel)
                    } )*
                }
            }

            /// [`Law::force`] of this law.
            pub fn force(self, k: f64, d: f64) -> f64 {
                match self {
                    $( ContactLaw::$variant $(($param))? => $make.force(k, d), )*
                }
            }

            /// [`Law::tangent`] of this law.
            pub fn tangent(self, k: f64, d: f64) -> f64 {
                match self {
                    $( ContactLaw::$variant $(($param))? => $make.tangent(k, d), )*
                }
            }

            /// [`Law::potential`] of this law.
            pub fn potential(self, k: f64, d: f64) -> f64 {
                match self {
                    $( ContactLaw::$variant $(($param))? => $make.potential(k, d), )*
                }
            }

            /// [`Law::exponent`] of this law.
            pub fn exponent(self) -> f64 {
                match self {
                    $( ContactLaw::$variant $(($param))? => $make.exponent(), )*
                }
            }
        }
    };
}

contact_laws! {
    /// Hertz, `F = k d^{3/2}` ([`Hertz`]).
    Hertz => Hertz,
    /// `F = k d^n` for any `n >= 1` ([`Power`]).
    Power(n: f64) => Power::new(n),
}

impl ContactLaw {
    /// The power law `F = k d^n`: [`ContactLaw::Hertz`] for `n = 3/2`, else
    /// [`ContactLaw::Power`].
    pub fn from_exponent(n: f64) -> Self {
        if n == 1.5 {
            ContactLaw::Hertz
        } else {
            ContactLaw::Power(n)
        }
    }
}

/// The checks every law passes: `V(0) = F(0) = 0`, `V' = F` and `F' = tangent` (central
/// differences), and NaN in, NaN out for the tangent. A law's file calls it from its tests.
#[cfg(test)]
pub(crate) fn check_law<L: Law>(law: L) {
    let k = 1.6e10;
    assert_eq!(law.force(k, 0.0), 0.0);
    assert_eq!(law.potential(k, 0.0), 0.0);
    // `powf(NaN, 0) = 1`: the linear law (n = 1) gives `k` for a NaN probe, as it always has.
    assert!(law.tangent(k, f64::NAN).is_nan() || law.exponent() == 1.0);
    for d in [1e-6, 1e-5, 1e-4, 1e-3] {
        let h = 1e-4 * d;
        let dv = (law.potential(k, d + h) - law.potential(k, d - h)) / (2.0 * h);
        let df = (law.force(k, d + h) - law.force(k, d - h)) / (2.0 * h);
        let f = law.force(k, d);
        let g = law.tangent(k, d);
        assert!((dv / f - 1.0).abs() < 1e-6, "V' = {dv}, F = {f} at d = {d}");
        assert!(
            (df / g - 1.0).abs() < 1e-6,
            "F' = {df}, tangent = {g} at d = {d}"
        );
    }
    assert!(law.exponent() >= 1.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The enum gives each variant's law (the kernels' copies and the per-contact methods agree).
    #[test]
    fn contact_law_matches_its_type() {
        let (k, d) = (1.6e10, 3e-5);
        assert_eq!(ContactLaw::Hertz.force(k, d), Hertz.force(k, d));
        assert_eq!(
            ContactLaw::Power(1.7).tangent(k, d),
            Power::new(1.7).tangent(k, d)
        );
        assert_eq!(ContactLaw::from_exponent(1.5), ContactLaw::Hertz);
        assert_eq!(ContactLaw::from_exponent(2.0).exponent(), 2.0);
    }
}
