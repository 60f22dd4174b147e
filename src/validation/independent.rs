//! Independent references: the theory values of the validation suite computed from a case's
//! *inputs* (Young's modulus, Poisson ratio, radius, density, mass ratio, striker speed) by
//! code that shares nothing with the chain model.
//!
//! The model builds its masses in `chain::builder`, its stiffnesses in `chain::material` and
//! its theory in [`crate::theory`]. A theory row that took the stiffness or the masses from
//! the built chain would pass with any wrong factor in them (a stiffness without its 4/3, a
//! mass from the wrong density), because run and reference would share it. This module uses
//! only [`crate::config::ChainConfig`] (plain numbers read from the case file) and writes every
//! formula again, in the textbook form rather than the model's: the stiffness from the
//! effective modulus `1/E* = (1-nu_1^2)/E_1 + (1-nu_2^2)/E_2` and radius `1/R* = 1/R_1 + 1/R_2`
//! (K. L. Johnson, *Contact Mechanics*, Cambridge 1985, sec. 4.2 and 11.4), the collision from
//! Johnson's impact formulas, the waves from the material constant
//! `c^2 = 2E/(pi rho (1-nu^2))` (Nesterenko, *Dynamics of Heterogeneous Materials*, 2001, ch. 1).
//! A unit test below keeps it that way: this file names no other module of the crate than the
//! config.
//!
//! It lives in `src/validation/` (not in the tests) because the suite's theory rows, which
//! `granchain validate` prints, must use it; the integration tests call it through the
//! public API.

use crate::chain::Segment; // a tag of the input (which segment comes first), not model code
use crate::config::{ChainConfig, ChainKind};
use std::f64::consts::PI;

/// One bead's inputs, as the case file gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bead {
    /// Mass, kg: density times the sphere's volume.
    pub mass: f64,
    /// Radius, m.
    pub radius: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio.
    pub poisson_ratio: f64,
}

/// Mass of a sphere, `rho * (4/3) pi R^3`, kg.
pub fn sphere_mass(density: f64, radius: f64) -> f64 {
    let volume = 4.0 * PI * radius.powi(3) / 3.0;
    density * volume
}

/// The beads of a chain described by `c`, from the inputs alone. Kinds whose beads are not
/// made of the scalar inputs (tapered, explicit) have no independent reference here: an
/// error names them.
pub fn beads(c: &ChainConfig) -> Result<Vec<Bead>, String> {
    // The references are Hertz theory whatever exponent the case sets: a case with another
    // exponent is compared with Hertz and fails its theory rows, as it should.
    let bead = |density: f64| Bead {
        mass: sphere_mass(density, c.radius),
        radius: c.radius,
        youngs_modulus: c.youngs_modulus,
        poisson_ratio: c.poisson_ratio,
    };
    let n = c.beads;
    let heavy = bead(c.density);
    Ok(match c.kind {
        ChainKind::Uniform => vec![bead(c.density); n],
        // Bead 1 (index 0) heavy, then alternating.
        ChainKind::Alternating { gamma } => (0..n)
            .map(|i| {
                if i % 2 == 0 {
                    heavy
                } else {
                    bead(gamma * c.density)
                }
            })
            .collect(),
        ChainKind::TwoSegment {
            gamma,
            first_segment,
            interface,
        } => {
            let first = interface.unwrap_or(n / 2);
            let (a, b) = match first_segment {
                Segment::Light => (bead(gamma * c.density), heavy),
                Segment::Heavy => (heavy, bead(gamma * c.density)),
            };
            (0..n).map(|i| if i < first { a } else { b }).collect()
        }
        ref k => return Err(format!("no independent reference for a {} chain", k.name())),
    })
}

/// Hertz stiffness `k = (4/3) E* sqrt(R*)` of two spheres (Johnson 1985, eq. 4.22), N m^-3/2.
pub fn hertz_stiffness(a: &Bead, b: &Bead) -> f64 {
    let e_star = 1.0
        / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus
            + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus);
    let r_star = 1.0 / (1.0 / a.radius + 1.0 / b.radius);
    4.0 / 3.0 * e_star * r_star.sqrt()
}

/// `integral_0^1 (1 - x^{5/2})^{-1/2} dx = (2/5) B(2/5, 1/2) = (2/5) sqrt(pi) Gamma(2/5) /
/// Gamma(9/10)`, with the Gamma values of Abramowitz & Stegun (1964), table 6.1.
pub fn hertz_time_integral() -> f64 {
    const GAMMA_2_5: f64 = 2.218_159_543_757_688;
    const GAMMA_9_10: f64 = 1.068_628_702_119_319;
    0.4 * PI.sqrt() * GAMMA_2_5 / GAMMA_9_10
}

/// The head-on collision of two Hertz spheres (Johnson 1985, sec. 11.4): bead `a` at speed
/// `v` hits bead `b` at rest.
pub mod collision {
    use super::{hertz_stiffness, hertz_time_integral, Bead};

    /// Speed of `b` after the collision over `v`: momentum and energy conserved,
    /// `2 m_a / (m_a + m_b)`.
    pub fn struck_velocity_ratio(a: &Bead, b: &Bead) -> f64 {
        2.0 * a.mass / (a.mass + b.mass)
    }

    /// Speed of `a` after the collision over `v`, `(m_a - m_b) / (m_a + m_b)`.
    pub fn striker_velocity_ratio(a: &Bead, b: &Bead) -> f64 {
        (a.mass - b.mass) / (a.mass + b.mass)
    }

    /// Largest approach, from the energy balance `mu v^2 / 2 = (2/5) k delta^{5/2}`, m.
    pub fn max_overlap(a: &Bead, b: &Bead, v: f64) -> f64 {
        let mu = a.mass * b.mass / (a.mass + b.mass);
        let k = hertz_stiffness(a, b);
        (5.0 * mu * v * v / (4.0 * k)).powf(0.4)
    }

    /// Duration of the contact, twice the time to the largest approach:
    /// `t_c = 2 (delta_max / v) integral_0^1 (1 - x^{5/2})^{-1/2} dx`, s.
    pub fn contact_duration(a: &Bead, b: &Bead, v: f64) -> f64 {
        2.0 * hertz_time_integral() * max_overlap(a, b, v) / v
    }
}

/// The solitary wave of a monodisperse chain of beads like `b` (spacing `2R`).
pub mod wave {
    use super::{hertz_stiffness, Bead, PI};

    /// Nesterenko's material constant `c = sqrt(2E / (pi rho (1 - nu^2)))`, m/s, with the
    /// density recovered from the bead's mass and radius.
    pub fn material_constant(b: &Bead) -> f64 {
        let density = b.mass / (4.0 / 3.0 * PI * b.radius.powi(3));
        (2.0 * b.youngs_modulus / (PI * density * (1.0 - b.poisson_ratio.powi(2)))).sqrt()
    }

    /// Long-wave speed at peak particle velocity `v_m`: with `V_s = (2/sqrt 5) c xi_m^{1/4}`
    /// and `v_m = V_s xi_m`, `V_s^5 = (16/25) c^4 v_m`, m/s.
    pub fn long_wave_speed_from_peak_velocity(b: &Bead, v_m: f64) -> f64 {
        let c = material_constant(b);
        (16.0 / 25.0 * c.powi(4) * v_m).powf(0.2)
    }

    /// Long-wave speed at the peak contact force of overlap `delta_m`: `V_s = (2/sqrt 5) c
    /// xi_m^{1/4}` with the peak strain `xi_m = delta_m / (2R)`, m/s.
    pub fn long_wave_speed_from_peak_overlap(b: &Bead, delta_m: f64) -> f64 {
        let c = material_constant(b);
        2.0 / 5f64.sqrt() * c * (delta_m / (2.0 * b.radius)).powf(0.25)
    }

    /// The exact discrete wave's speed per `(k/m)^{2/5} v_m^{1/5}` in spacings, from the
    /// numerical solutions of the advance-delay equation (S. Sen and M. Manciu, Phys. Rev. E 64,
    /// 056605 (2001); E. J. Hinch and S. Saint-Jean, Proc. R. Soc. A 455, 3201 (1999);
    /// recomputed to 6 digits in docs/model.md).
    pub const DISCRETE_SPEED_PER_VELOCITY: f64 = 0.907470;
    /// The same per `(k/m)^{1/2} delta_m^{1/4}`.
    pub const DISCRETE_SPEED_PER_OVERLAP: f64 = 0.905516;

    /// Exact discrete wave's speed at peak velocity `v_m`, m/s.
    pub fn discrete_speed_from_peak_velocity(b: &Bead, v_m: f64) -> f64 {
        let k_over_m = hertz_stiffness(b, b) / b.mass;
        2.0 * b.radius * DISCRETE_SPEED_PER_VELOCITY * k_over_m.powf(0.4) * v_m.powf(0.2)
    }

    /// Exact discrete wave's speed at peak overlap `delta_m`, m/s.
    pub fn discrete_speed_from_peak_overlap(b: &Bead, delta_m: f64) -> f64 {
        let k_over_m = hertz_stiffness(b, b) / b.mass;
        2.0 * b.radius * DISCRETE_SPEED_PER_OVERLAP * k_over_m.sqrt() * delta_m.powf(0.25)
    }
}

/// Binary-collision approximation: each bead's peak is what a two-body collision with its
/// left neighbour at that neighbour's peak gives it, `v_{k+1} = 2 m_k v_k / (m_k + m_{k+1})`.
pub fn bca_peak_velocities(beads: &[Bead], v1: f64) -> Vec<f64> {
    let mut v = Vec::with_capacity(beads.len());
    let mut cur = v1;
    for (k, b) in beads.iter().enumerate() {
        if k > 0 {
            cur *= collision::struck_velocity_ratio(&beads[k - 1], b);
        }
        v.push(cur);
    }
    v
}

/// Potential energy of a Hertz contact of the beads `a`, `b` at overlap `d`,
/// `(2/5) k d^{5/2}` (the work of `F = k d^{3/2}`), J.
pub fn contact_energy(a: &Bead, b: &Bead, d: f64) -> f64 {
    0.4 * hertz_stiffness(a, b) * d.max(0.0).powf(2.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The module's independence is its point: it names no module of the crate but the
    /// config (no `chain`, no `theory`, no `integrators`).
    #[test]
    fn names_no_model_code() {
        let src = include_str!("independent.rs");
        let code = src.split("#[cfg(test)]").next().unwrap();
        let code_lines = code.lines().filter(|l| !l.trim_start().starts_with("//"));
        for line in code_lines.filter(|l| l.contains("crate::")) {
            let rest = line.split("crate::").nth(1).unwrap();
            assert!(
                rest.starts_with("config") || rest.starts_with("chain::Segment;"),
                "independent.rs must not use model code: {line}"
            );
        }
    }

    /// Literal values from the literature, not from granchain: the paper's steel beads
    /// (E = 193 GPa, nu = 0.3, R = 25 mm) have k = E sqrt(2R) / (3 (1 - nu^2)) =
    /// 1.580810e10 N m^-3/2 (Huang et al. 2014 quote the same stiffness), and the Hertz
    /// time integral is 1.4716 (Johnson 1985, eq. 11.24: t_c = 2.94 delta_max / v).
    #[test]
    fn literature_values() {
        let b = Bead {
            mass: sphere_mass(7900.0, 0.025),
            radius: 0.025,
            youngs_modulus: 193e9,
            poisson_ratio: 0.3,
        };
        assert!((hertz_stiffness(&b, &b) / 1.580810e10 - 1.0).abs() < 1e-6);
        assert!((2.0 * hertz_time_integral() / 2.94 - 1.0).abs() < 2e-3);
        // The same integral by the midpoint rule after x = 1 - s^2 (which removes the
        // endpoint singularity): 1.4716376 to the rule's 1e-9.
        let n = 200_000;
        let h = 1.0 / n as f64;
        let quad: f64 = (0..n)
            .map(|i| {
                let s = (i as f64 + 0.5) * h;
                let x: f64 = 1.0 - s * s;
                2.0 * s / (1.0 - x.powf(2.5)).sqrt() * h
            })
            .sum();
        assert!((hertz_time_integral() / quad - 1.0).abs() < 1e-8, "{quad}");
        // 4/3 pi (0.025)^3 7900 = 0.517 kg.
        assert!((b.mass / 0.51705 - 1.0).abs() < 1e-4, "{}", b.mass);
    }
}
