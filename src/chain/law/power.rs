//! A general power law `F = k d^n`, `n >= 1` (`n = 1`: a linear spring that only pushes).

use super::Law;

/// Power law `F = k d^n`, `V = k d^{n+1} / (n + 1)`, `dF/dd = n k d^{n-1}`, through `powf`.
#[derive(Debug, Clone, Copy)]
pub struct Power {
    /// The exponent n.
    n: f64,
    /// `1 / (n + 1)`, the factor of the potential (formed once, outside the loops).
    inv_np1: f64,
}

impl Power {
    /// The law with exponent `n >= 1`.
    #[inline(always)]
    pub fn new(n: f64) -> Self {
        Power {
            n,
            inv_np1: 1.0 / (n + 1.0),
        }
    }
}

impl Law for Power {
    // `powf` is a library call at every level: nothing to gain from SIMD copies.
    const SIMD: bool = false;

    #[inline(always)]
    fn force(self, k: f64, d: f64) -> f64 {
        k * d.powf(self.n)
    }

    #[inline(always)]
    fn tangent(self, k: f64, d: f64) -> f64 {
        self.n * k * d.powf(self.n - 1.0)
    }

    #[inline(always)]
    fn potential(self, k: f64, d: f64) -> f64 {
        k * d * d.powf(self.n) * self.inv_np1
    }

    #[inline(always)]
    fn exponent(self) -> f64 {
        self.n
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn is_a_consistent_law() {
        for n in [1.0, 1.25, 1.5, 1.7, 2.0] {
            super::super::check_law(super::Power::new(n));
        }
    }
}
