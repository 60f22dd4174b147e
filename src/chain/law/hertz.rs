//! The Hertz law of two elastic spheres, `F = k d^{3/2}` (Hertz, J. reine angew. Math. 92,
//! 156 (1882); the stiffness `k` from the radii and materials is in docs/model.md).

use super::Law;

/// Hertz law, `F = k d^{3/2}`, `V = (2/5) k d^{5/2}`, `dF/dd = (3/2) k d^{1/2}`.
///
/// `d^{3/2}` is `d * sqrt(d)`: one correctly rounded square root, which every SIMD level
/// computes alike (the hand-written kernels in [`crate::kernels`] use the same expression).
#[derive(Debug, Clone, Copy)]
pub struct Hertz;

impl Hertz {
    /// `1 / (n + 1)` for `n = 3/2`, the factor of the potential.
    const INV_NP1: f64 = 1.0 / (1.5 + 1.0);
}

impl Law for Hertz {
    const SIMD: bool = true;

    #[inline(always)]
    fn force(self, k: f64, d: f64) -> f64 {
        k * (d * d.sqrt())
    }

    #[inline(always)]
    fn tangent(self, k: f64, d: f64) -> f64 {
        1.5 * k * d.sqrt()
    }

    #[inline(always)]
    fn potential(self, k: f64, d: f64) -> f64 {
        // k d^{5/2} / (5/2) = k d d^{3/2} / (5/2): no powf.
        k * d * (d * d.sqrt()) * Self::INV_NP1
    }

    #[inline(always)]
    fn exponent(self) -> f64 {
        1.5
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn is_a_consistent_law() {
        super::super::check_law(super::Hertz);
    }

    /// `d^{3/2}` through `sqrt`, not `powf` (the power-of-two scaling of tests/physics_core.rs
    /// rests on it).
    #[test]
    fn force_is_d_sqrt_d() {
        use super::super::Law;
        let d = 2.5e-5f64;
        assert_eq!(super::Hertz.force(3.0, d), 3.0 * (d * d.sqrt()));
    }
}
