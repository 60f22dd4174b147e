//! Velocity-dependent (dissipative) contacts: the damping a chain's contacts carry on top of
//! their elastic law, and the force of one damped contact.
//!
//! A damped contact of stiffness `k` at overlap `d > 0` and overlap rate `d'` pushes with
//!
//! ```text
//! F = F_el(d) + eta(d) d'
//! ```
//!
//! where `F_el` is the chain's elastic [`super::Law`] and `eta(d) = dF/dd'` the damping
//! coefficient of the [`DampingModel`]: `A (dF_el/dd)` for viscoelastic Hertz
//! ([`super::Viscoelastic`]), the constant `c` for a linear dashpot ([`super::Dashpot`]).
//! An open contact (`d <= 0`) pushes with zero force. While the beads touch, the
//! [`ContactEnd`] rule decides what happens when `F` turns negative during restitution (the
//! damping term pulls when `d' < 0`):
//!
//! - [`ContactEnd::Force`] (default): the force is clipped at zero, `F = max(F, 0)`. Contacts
//!   cannot pull, so the surfaces part when `F` reaches zero while `d > 0` and the overlap
//!   recovers afterwards without force ("delayed recovery", Schwager & Pöschel, Phys. Rev. E
//!   78, 051304 (2008)).
//! - [`ContactEnd::Overlap`]: the tensile force acts until `d = 0`.
//!
//! Power dissipated by a contact (docs/dissipation.md §3): `P = (F - F_el) d' >= 0`, so that
//! `K + U + D` is constant with `D = integral P dt` and `U` the elastic potential.

/// The damping model of a chain's contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingModel {
    /// Viscoelastic Hertz, `F = k (d^{3/2} + (3/2) A d^{1/2} d')`, coefficient `A` (s).
    Viscoelastic,
    /// Linear dashpot, `F = k d^n + c d'`, coefficient `c` (N s/m).
    Dashpot,
}

impl DampingModel {
    /// The names `chain.dissipation` accepts (besides `"none"`).
    pub const NAMES: &'static [&'static str] = &["viscoelastic", "dashpot"];

    /// The model called `name`.
    pub fn named(name: &str) -> Option<Self> {
        match name {
            "viscoelastic" => Some(DampingModel::Viscoelastic),
            "dashpot" => Some(DampingModel::Dashpot),
            _ => None,
        }
    }

    /// `eta(d)`, the damping coefficient at overlap `d >= 0`, for the contact's elastic law
    /// `law`, stiffness `k` and the model's coefficient `coeff` (A or c).
    #[inline(always)]
    pub fn viscosity<L: super::Law>(self, law: L, k: f64, coeff: f64, d: f64) -> f64 {
        match self {
            // A dF_el/dd: for Hertz (3/2) A k sqrt(d) (`Viscoelastic::viscosity`).
            DampingModel::Viscoelastic => coeff * law.tangent(k, d),
            DampingModel::Dashpot => super::Dashpot.viscosity(k, coeff, d),
        }
    }
}

/// What ends a damped contact (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactEnd {
    /// The force is clipped at zero: the beads part when the force vanishes (default).
    Force,
    /// The force may be tensile until the overlap vanishes.
    Overlap,
}

impl ContactEnd {
    /// The names `chain.contact_end` accepts.
    pub const NAMES: &'static [&'static str] = &["force", "overlap"];

    /// The rule called `name`.
    pub fn named(name: &str) -> Option<Self> {
        match name {
            "force" => Some(ContactEnd::Force),
            "overlap" => Some(ContactEnd::Overlap),
            _ => None,
        }
    }
}

/// The damping of a chain: model, end-of-contact rule and one coefficient per contact.
///
/// A chain whose every coefficient is zero has no `Damping` at all (the builder drops it), so
/// the undamped limit runs exactly the elastic code.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Damping {
    /// The model (what the coefficients mean).
    pub model: DampingModel,
    /// The end-of-contact rule.
    pub end: ContactEnd,
    /// Coefficient of contact `i` (beads `i`, `i + 1`): `A` (s) or `c` (N s/m).
    pub coefficient: Vec<f64>,
    /// Coefficient of the left wall contact (used only with a left wall).
    pub left_wall: f64,
    /// Coefficient of the right wall contact (used only with a right wall).
    pub right_wall: f64,
}

impl Damping {
    /// The force of a damped contact: elastic law `law`, stiffness `k`, coefficient `coeff`,
    /// overlap `d` (any sign) and overlap rate `rate`. Zero for an open contact.
    #[inline(always)]
    pub fn force<L: super::Law>(&self, law: L, k: f64, coeff: f64, d: f64, rate: f64) -> f64 {
        contact_force(self.model, self.end, law, k, coeff, d, rate)
    }
}

/// [`Damping::force`] with the model and rule passed by value (for the loops).
#[inline(always)]
pub fn contact_force<L: super::Law>(
    model: DampingModel,
    end: ContactEnd,
    law: L,
    k: f64,
    coeff: f64,
    d: f64,
    rate: f64,
) -> f64 {
    if d.is_nan() || d <= 0.0 {
        // Open (or NaN: propagate it).
        return if d.is_nan() { d } else { 0.0 };
    }
    let f = law.force(k, d) + model.viscosity(law, k, coeff, d) * rate;
    match end {
        ContactEnd::Force => f.max(0.0),
        ContactEnd::Overlap => f,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Hertz, Power};
    use super::*;

    #[test]
    fn clipped_force_never_pulls_and_tensile_does() {
        let (k, a, d) = (1.6e10, 1e-5, 1e-5);
        let pull = -1e3; // fast separation: the damping term beats the elastic one
        let clip = contact_force(
            DampingModel::Viscoelastic,
            ContactEnd::Force,
            Hertz,
            k,
            a,
            d,
            pull,
        );
        let tens = contact_force(
            DampingModel::Viscoelastic,
            ContactEnd::Overlap,
            Hertz,
            k,
            a,
            d,
            pull,
        );
        assert_eq!(clip, 0.0);
        assert!(tens < 0.0);
        // Open contacts push with zero force whatever the rate.
        for end in [ContactEnd::Force, ContactEnd::Overlap] {
            assert_eq!(
                contact_force(
                    DampingModel::Dashpot,
                    end,
                    Power::new(1.0),
                    k,
                    5.0,
                    -1e-9,
                    3.0
                ),
                0.0
            );
        }
    }

    #[test]
    fn zero_rate_is_the_elastic_law() {
        let (k, d) = (1.6e10, 2e-5);
        for m in [DampingModel::Viscoelastic, DampingModel::Dashpot] {
            let f = contact_force(m, ContactEnd::Force, Hertz, k, 1e-4, d, 0.0);
            assert_eq!(f, super::super::Law::force(Hertz, k, d));
        }
    }
}
