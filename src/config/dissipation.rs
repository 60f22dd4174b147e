//! The damping keys of `[chain]` to a [`DampingSpec`] for the chain builder, with the checks
//! that need several keys at once (docs/dissipation.md §1). Single values (negative or
//! non-finite coefficients, a viscoelastic law on a non-Hertz exponent) are checked by the
//! builder, which names the key.

use super::{ChainKind, Config};
use crate::chain::law::{dissipative_constant, ContactEnd, DampingModel};
use crate::chain::DampingSpec;
use crate::error::InvalidValue;

impl Config {
    /// The damping the config asks for: `None` for an elastic chain (no `chain.dissipation`,
    /// or `"none"`). `n` is the number of beads.
    pub(crate) fn damping_spec(&self, n: usize, e: &mut Vec<InvalidValue>) -> Option<DampingSpec> {
        let d = &self.chain.dissipation;
        let name = d.model.as_deref().unwrap_or("none");
        let model = match name {
            "none" => None,
            other => match DampingModel::named(other) {
                Some(m) => Some(m),
                None => {
                    e.push(InvalidValue::new(
                        "chain.dissipation",
                        format!("\"{other}\""),
                        format!(
                            "unknown damping model; valid: none, {}",
                            DampingModel::NAMES.join(", ")
                        ),
                    ));
                    return None;
                }
            },
        };
        let end = match d.contact_end.as_deref() {
            None => ContactEnd::Force,
            Some(s) => match ContactEnd::named(s) {
                Some(r) => r,
                None => {
                    e.push(InvalidValue::new(
                        "chain.contact_end",
                        format!("\"{s}\""),
                        format!("valid: {}", ContactEnd::NAMES.join(", ")),
                    ));
                    return None;
                }
            },
        };
        // Keys that belong to another model (or to none) are refused, not ignored.
        let stray = |key: &str, given: bool, needs: &str, e: &mut Vec<InvalidValue>| {
            if given {
                e.push(InvalidValue::new(
                    format!("chain.{key}"),
                    "(given)",
                    format!("needs chain.dissipation = \"{needs}\" (is \"{name}\")"),
                ));
            }
        };
        let is = |m: DampingModel| model == Some(m);
        if !is(DampingModel::Viscoelastic) {
            stray(
                "dissipative_constant",
                d.dissipative_constant.is_some(),
                "viscoelastic",
                e,
            );
            stray(
                "viscous_constants",
                d.viscous_constants.is_some(),
                "viscoelastic",
                e,
            );
        }
        if !is(DampingModel::Dashpot) {
            stray(
                "dashpot_coefficient",
                d.dashpot_coefficient.is_some(),
                "dashpot",
                e,
            );
        }
        if model.is_none() {
            stray(
                "damping_coefficients",
                d.damping_coefficients.is_some(),
                "viscoelastic\" or \"dashpot",
                e,
            );
            stray(
                "contact_end",
                d.contact_end.is_some(),
                "viscoelastic\" or \"dashpot",
                e,
            );
            return None;
        }
        let model = model?;
        if let Some(list) = &d.damping_coefficients {
            if !matches!(self.chain.kind, ChainKind::Explicit { .. }) {
                e.push(InvalidValue::new(
                    "chain.damping_coefficients",
                    "(list)",
                    format!(
                        "per-contact lists need chain.kind = \"explicit\" (kind is \"{}\")",
                        self.chain.kind.name()
                    ),
                ));
                return None;
            }
            if list.len() + 1 != n {
                e.push(InvalidValue::new(
                    "chain.damping_coefficients",
                    format!("{} values", list.len()),
                    format!("one per contact ({})", n.saturating_sub(1)),
                ));
                return None;
            }
        }
        let scalar = match model {
            DampingModel::Viscoelastic => {
                match (d.dissipative_constant, d.viscous_constants.as_deref()) {
                    (Some(_), Some(_)) => {
                        e.push(InvalidValue::new(
                            "chain.viscous_constants",
                            "(given)",
                            "give either chain.dissipative_constant or chain.viscous_constants",
                        ));
                        return None;
                    }
                    (Some(a), None) => Some(a),
                    (None, Some(eta)) => {
                        if eta.len() != 2 || !eta.iter().all(|x| x.is_finite() && *x >= 0.0) {
                            e.push(InvalidValue::new(
                                "chain.viscous_constants",
                                format!("{eta:?}"),
                                "two numbers [eta1, eta2], finite and >= 0 (Pa s)",
                            ));
                            return None;
                        }
                        Some(dissipative_constant(
                            eta[0],
                            eta[1],
                            self.chain.youngs_modulus,
                            self.chain.poisson_ratio,
                        ))
                    }
                    (None, None) => None,
                }
            }
            DampingModel::Dashpot => d.dashpot_coefficient,
        };
        let coefficients = match (&d.damping_coefficients, scalar) {
            (Some(list), None) => list.clone(),
            (None, Some(x)) => vec![x],
            (Some(_), Some(_)) => {
                e.push(InvalidValue::new(
                    "chain.damping_coefficients",
                    "(list)",
                    "give either the per-contact list or the scalar coefficient",
                ));
                return None;
            }
            (None, None) => {
                let key = match model {
                    DampingModel::Viscoelastic => {
                        "chain.dissipative_constant (s) or chain.viscous_constants (Pa s)"
                    }
                    DampingModel::Dashpot => "chain.dashpot_coefficient (N s/m)",
                };
                e.push(InvalidValue::new(
                    "chain.dissipation",
                    format!("\"{name}\""),
                    format!("needs {key}"),
                ));
                return None;
            }
        };
        Some(DampingSpec {
            model,
            end,
            coefficients,
        })
    }
}
