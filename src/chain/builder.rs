//! Builders for the chains of the paper and of the validation suite.

use super::law::{ContactEnd, Damping, DampingModel};
use super::material::{hertz_stiffness, wall_stiffness, Material};
use super::{Chain, ContactLaw, Wall};
use crate::error::{ConfigErrors, InvalidValue};
use crate::layout::{slot, PerBead};
use std::f64::consts::PI;

/// Which kind of bead makes up the first segment of a two-segment chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Segment {
    /// Light beads (density `gamma * density`).
    Light,
    /// Heavy beads (density `density`).
    Heavy,
}

/// Per-bead description of a chain, turned into a [`Chain`] by [`ChainBuilder::build`].
#[derive(Debug, Clone)]
pub struct ChainBuilder {
    /// Mass of each bead, kg.
    pub mass: Vec<f64>,
    /// Radius of each bead, m.
    pub radius: Vec<f64>,
    /// Material of each bead.
    pub material: Vec<Material>,
    /// Contact-law exponent `n` of `F = k delta^n` (1.5 for Hertz), dimensionless.
    pub exponent: f64,
    /// Static precompression force `F0` on every contact, N (0: none).
    pub precompression: f64,
    /// Whether a rigid wall touches bead 1 from the left.
    pub left_wall: bool,
    /// Whether a rigid wall touches bead N from the right.
    pub right_wall: bool,
    /// Damping of the contacts (`None`: elastic), see [`ChainBuilder::damping`].
    pub damping: Option<DampingSpec>,
}

/// The damping asked of a chain: model, end-of-contact rule and coefficients, one for every
/// contact or one for all (walls take the first / last one).
#[derive(Debug, Clone, PartialEq)]
pub struct DampingSpec {
    /// The model.
    pub model: DampingModel,
    /// The end-of-contact rule.
    pub end: ContactEnd,
    /// `A` (s) or `c` (N s/m): one value for every contact, or `N - 1` values.
    pub coefficients: Vec<f64>,
}

/// Mass of a sphere of radius `r` and density `rho`, kg.
pub fn sphere_mass(rho: f64, r: f64) -> f64 {
    rho * (4.0 / 3.0) * PI * r * r * r
}

impl ChainBuilder {
    /// Explicit per-bead lists.
    pub fn explicit(mass: Vec<f64>, radius: Vec<f64>, material: Vec<Material>) -> Self {
        ChainBuilder {
            mass,
            radius,
            material,
            exponent: 1.5,
            precompression: 0.0,
            left_wall: false,
            right_wall: false,
            damping: None,
        }
    }

    /// `n` identical beads.
    pub fn uniform(n: usize, radius: f64, density: f64, material: Material) -> Self {
        Self::explicit(
            vec![sphere_mass(density, radius); n],
            vec![radius; n],
            vec![material; n],
        )
    }

    /// The paper's alternating chain: beads counted from 1, odd beads heavy (density
    /// `density`), even beads light (density `gamma * density`), all of radius `radius` and
    /// the same material, so `gamma = m_even / m_odd` and every contact has the same k_n.
    pub fn alternating(
        n: usize,
        gamma: f64,
        radius: f64,
        density: f64,
        material: Material,
    ) -> Self {
        let heavy = sphere_mass(density, radius);
        let mass = (0..n)
            .map(|i| if i % 2 == 0 { heavy } else { gamma * heavy })
            .collect();
        Self::explicit(mass, vec![radius; n], vec![material; n])
    }

    /// Two segments of `n_first` and `n - n_first` beads, light (density `gamma * density`)
    /// and heavy, in the order given by `first`.
    pub fn two_segment(
        n: usize,
        n_first: usize,
        first: Segment,
        gamma: f64,
        radius: f64,
        density: f64,
        material: Material,
    ) -> Self {
        let heavy = sphere_mass(density, radius);
        let (m1, m2) = match first {
            Segment::Light => (gamma * heavy, heavy),
            Segment::Heavy => (heavy, gamma * heavy),
        };
        let mass = (0..n).map(|i| if i < n_first { m1 } else { m2 }).collect();
        Self::explicit(mass, vec![radius; n], vec![material; n])
    }

    /// A tapered chain: radius `r1` for bead 1, each next bead `q` times the previous one,
    /// same density and material.
    pub fn tapered(n: usize, q: f64, r1: f64, density: f64, material: Material) -> Self {
        let radius: Vec<f64> = (0..n).map(|i| r1 * q.powi(i as i32)).collect();
        let mass = radius.iter().map(|&r| sphere_mass(density, r)).collect();
        Self::explicit(mass, radius, vec![material; n])
    }

    /// Set the contact-law exponent `n` (1.5 for Hertz).
    pub fn exponent(mut self, n: f64) -> Self {
        self.exponent = n;
        self
    }
    /// Set the static precompression force `f0`, N.
    pub fn precompression(mut self, f0: f64) -> Self {
        self.precompression = f0;
        self
    }
    /// Put rigid walls at the left and/or right end.
    pub fn walls(mut self, left: bool, right: bool) -> Self {
        self.left_wall = left;
        self.right_wall = right;
        self
    }

    /// Damp the contacts: `model` with coefficients `coefficients` (one for all contacts, or
    /// one per contact) and the end-of-contact rule `end`. All coefficients zero is the
    /// elastic chain itself (no damping is stored: the undamped limit runs the elastic code).
    pub fn damping(mut self, model: DampingModel, end: ContactEnd, coefficients: Vec<f64>) -> Self {
        self.damping = Some(DampingSpec {
            model,
            end,
            coefficients,
        });
        self
    }

    fn check_damping(&self, e: &mut Vec<InvalidValue>) {
        let Some(d) = &self.damping else { return };
        let n = self.mass.len();
        let (key, unit) = match d.model {
            DampingModel::Viscoelastic => ("chain.dissipative_constant", "s"),
            DampingModel::Dashpot => ("chain.dashpot_coefficient", "N s/m"),
        };
        if d.coefficients.len() != 1 && d.coefficients.len() + 1 != n {
            e.push(InvalidValue::new(
                "chain.damping_coefficients",
                format!("{} values", d.coefficients.len()),
                format!("one per contact ({})", n.saturating_sub(1)),
            ));
        }
        for (i, &c) in d.coefficients.iter().enumerate() {
            if !(c.is_finite() && c >= 0.0) {
                let key = if d.coefficients.len() == 1 {
                    key.to_string()
                } else {
                    format!("chain.damping_coefficients[{}]", i + 1)
                };
                e.push(InvalidValue::new(
                    key,
                    crate::error::num(c),
                    format!("must be finite and >= 0 ({unit})"),
                ));
            }
        }
        if d.model == DampingModel::Viscoelastic && self.exponent != 1.5 {
            e.push(InvalidValue::new(
                "chain.dissipation",
                "\"viscoelastic\"",
                format!(
                    "viscoelastic damping is derived for Hertz contacts only (chain.contact_exponent = 1.5, is {}); use \"dashpot\" for other exponents",
                    self.exponent
                ),
            ));
        }
    }

    fn check(&self) -> Vec<InvalidValue> {
        let mut e = Vec::new();
        let n = self.mass.len();
        if n < 2 {
            e.push(InvalidValue::new(
                "chain.beads",
                n,
                "a chain needs at least 2 beads",
            ));
        }
        if self.radius.len() != n || self.material.len() != n {
            e.push(InvalidValue::new(
                "chain.radii",
                format!(
                    "{} radii, {} materials",
                    self.radius.len(),
                    self.material.len()
                ),
                format!("one entry per bead ({n})"),
            ));
        }
        let positive = |key: &str, i: usize, x: f64, unit: &str, e: &mut Vec<InvalidValue>| {
            if !(x.is_finite() && x > 0.0) {
                e.push(InvalidValue::new(
                    format!("{key}[{}]", i + 1),
                    crate::error::num(x),
                    format!("must be finite and > 0 ({unit})"),
                ));
            }
        };
        for (i, &m) in self.mass.iter().enumerate() {
            positive("chain.masses", i, m, "kg", &mut e);
        }
        for (i, &r) in self.radius.iter().enumerate() {
            positive("chain.radii", i, r, "m", &mut e);
        }
        for (i, m) in self.material.iter().enumerate() {
            positive("chain.youngs_moduli", i, m.youngs_modulus, "Pa", &mut e);
            let nu = m.poisson_ratio;
            if !(nu > -1.0 && nu < 0.5) {
                e.push(InvalidValue::new(
                    format!("chain.poisson_ratios[{}]", i + 1),
                    nu,
                    "must lie in (-1, 0.5)",
                ));
            }
        }
        if !(self.exponent.is_finite() && self.exponent >= 1.0) {
            e.push(InvalidValue::new(
                "chain.contact_exponent",
                self.exponent,
                "must be finite and >= 1 (3/2 is Hertz)",
            ));
        }
        if !(self.precompression.is_finite() && self.precompression >= 0.0) {
            e.push(InvalidValue::new(
                "chain.precompression",
                self.precompression,
                "must be finite and >= 0 (static force, N)",
            ));
        }
        self.check_damping(&mut e);
        e
    }

    /// Check every value and assemble the chain.
    pub fn build(self) -> Result<Chain, ConfigErrors> {
        let errors = self.check();
        if !errors.is_empty() {
            return Err(ConfigErrors(errors));
        }
        let n = self.mass.len();
        let law = ContactLaw::from_exponent(self.exponent);
        let stiffness: Vec<f64> = (0..n - 1)
            .map(|i| {
                hertz_stiffness(
                    self.material[i],
                    self.radius[i],
                    self.material[i + 1],
                    self.radius[i + 1],
                )
            })
            .collect();
        let f0 = self.precompression;
        // Static overlap at force F0: d0 = (F0 / k)^(1/n).
        let rest = |k: f64| {
            if f0 > 0.0 {
                (f0 / k).powf(1.0 / self.exponent)
            } else {
                0.0
            }
        };
        let rest_overlap: Vec<f64> = stiffness.iter().map(|&k| rest(k)).collect();
        let wall = |i: usize| {
            let k = wall_stiffness(self.material[i], self.radius[i]);
            Wall {
                stiffness: k,
                rest_overlap: rest(k),
            }
        };
        let damping = self.damping.as_ref().and_then(|d| {
            let per: Vec<f64> = if d.coefficients.len() == 1 {
                vec![d.coefficients[0]; n - 1]
            } else {
                d.coefficients.clone()
            };
            // The undamped limit is the elastic chain: no damping stored at all.
            per.iter().any(|&c| c != 0.0).then(|| Damping {
                model: d.model,
                end: d.end,
                left_wall: per[0],
                right_wall: per[n - 2],
                coefficient: per,
            })
        });
        Ok(Chain {
            damping,
            inv_mass: PerBead::from_slice(
                &self.mass.iter().map(|m| 1.0 / m).collect::<Vec<_>>(),
                slot::INV_MASS,
            ),
            left_wall: self.left_wall.then(|| wall(0)),
            right_wall: self.right_wall.then(|| wall(n - 1)),
            mass: self.mass,
            radius: self.radius,
            stiffness: PerBead::from_slice(&stiffness, slot::STIFFNESS),
            rest_overlap: PerBead::from_slice(&rest_overlap, slot::REST_OVERLAP),
            law,
            precompression: f0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEEL: Material = Material {
        youngs_modulus: 193e9,
        poisson_ratio: 0.3,
    };

    #[test]
    fn alternating_chain_has_odd_beads_heavy() {
        let c = ChainBuilder::alternating(5, 0.25, 0.025, 7900.0, STEEL)
            .build()
            .unwrap();
        let m = sphere_mass(7900.0, 0.025);
        // The paper's parameters (docs/model.md): m_heavy = 0.5170538 kg.
        assert!((m / 0.5170538 - 1.0).abs() < 1e-6);
        assert_eq!(c.mass, vec![m, 0.25 * m, m, 0.25 * m, m]);
        // Same radius and material everywhere: one stiffness for every contact.
        assert!(c.stiffness.iter().all(|&k| k == c.stiffness[0]));
    }

    #[test]
    fn two_segment_and_tapered_chains() {
        let c = ChainBuilder::two_segment(6, 2, Segment::Light, 0.5, 0.025, 7900.0, STEEL)
            .build()
            .unwrap();
        let m = sphere_mass(7900.0, 0.025);
        assert_eq!(c.mass, vec![0.5 * m, 0.5 * m, m, m, m, m]);
        let c = ChainBuilder::two_segment(6, 4, Segment::Heavy, 0.5, 0.025, 7900.0, STEEL)
            .build()
            .unwrap();
        assert_eq!(c.mass, vec![m, m, m, m, 0.5 * m, 0.5 * m]);
        let t = ChainBuilder::tapered(4, 0.9, 0.02, 7900.0, STEEL)
            .build()
            .unwrap();
        for i in 0..3 {
            assert!((t.radius[i + 1] / t.radius[i] - 0.9).abs() < 1e-15);
            // Mass goes with the cube of the radius.
            assert!((t.mass[i + 1] / t.mass[i] - 0.729).abs() < 1e-12);
            let k = hertz_stiffness(STEEL, t.radius[i], STEEL, t.radius[i + 1]);
            assert_eq!(t.stiffness[i], k);
        }
    }

    #[test]
    fn precompression_sets_static_overlaps_and_walls() {
        let c = ChainBuilder::uniform(3, 0.025, 7900.0, STEEL)
            .precompression(100.0)
            .walls(true, false)
            .build()
            .unwrap();
        for (&k, &d0) in c.stiffness.iter().zip(&c.rest_overlap) {
            // k d0^{3/2} = F0
            assert!((k * d0.powf(1.5) / 100.0 - 1.0).abs() < 1e-12);
        }
        let w = c.left_wall.unwrap();
        assert_eq!(w.stiffness, wall_stiffness(STEEL, 0.025));
        assert!((w.stiffness * w.rest_overlap.powf(1.5) / 100.0 - 1.0).abs() < 1e-12);
        assert!(c.right_wall.is_none());
        // The left wall holds the force, so only the right end has an external force.
        assert_eq!(
            (c.left_external_force(), c.right_external_force()),
            (0.0, 100.0)
        );
    }
}
