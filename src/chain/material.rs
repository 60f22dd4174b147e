//! Elastic material and the Hertz contact stiffness between two beads.

/// Isotropic elastic material of a bead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio nu, dimensionless, in (-1, 0.5).
    pub poisson_ratio: f64,
}

impl Material {
    /// Plane-strain modulus `Y = E / (1 - nu^2)`, Pa.
    pub fn plane_strain_modulus(&self) -> f64 {
        self.youngs_modulus / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }
}

/// Hertz stiffness `k_n` of the contact of two spheres, N m^{-3/2}.
///
/// `k_n = (4/3) * Y_i Y_j / (Y_i + Y_j) * sqrt(R_i R_j / (R_i + R_j))`, the paper's eq. (1)
/// below, identical to the classical `(4/3) E* sqrt(R*)` (Johnson, *Contact Mechanics*, ch. 4).
pub fn hertz_stiffness(mat_i: Material, r_i: f64, mat_j: Material, r_j: f64) -> f64 {
    let (yi, yj) = (mat_i.plane_strain_modulus(), mat_j.plane_strain_modulus());
    (4.0 / 3.0) * (yi * yj / (yi + yj)) * (r_i * r_j / (r_i + r_j)).sqrt()
}

/// Hertz stiffness of a sphere against a rigid flat of the same material (radius of the flat
/// taken to infinity in [`hertz_stiffness`]): `(4/3) (Y/2) sqrt(R)`.
pub fn wall_stiffness(mat: Material, r: f64) -> f64 {
    (4.0 / 3.0) * (mat.plane_strain_modulus() / 2.0) * r.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's parameters (docs/model.md): k_n = 1.580810e10 N m^{-3/2} for its steel
    /// beads.
    #[test]
    fn paper_stiffness() {
        let steel = Material {
            youngs_modulus: 193e9,
            poisson_ratio: 0.3,
        };
        let k = hertz_stiffness(steel, 0.025, steel, 0.025);
        assert!((k / 1.580810e10 - 1.0).abs() < 1e-6, "k = {k}");
        // Same-material identity (docs/model.md, contact stiffness):
        // k = E sqrt(2R) / (3 (1 - nu^2)).
        let alt = 193e9 * (0.05f64).sqrt() / (3.0 * 0.91);
        assert!((k / alt - 1.0).abs() < 1e-14);
    }
}
