//! The Jacobian of the accelerations with respect to the displacements, `J = M^{-1} dF/dx`.
//!
//! Forces couple only neighbours, so `J` is tridiagonal and symmetric up to the mass scaling.
//! The contact's tangent stiffness `g = dF/dd` comes from its law
//! ([`super::law::Law::tangent`]; `n k d^{n-1}` for a power law, zero for an open contact).
//! Both the assembled matrix and the matrix-vector product are written without branches on
//! the overlap, so that a NaN probe (diffsol's sparsity detection) reaches every coupled
//! entry.

use super::Chain;

/// A tridiagonal matrix: `lower[i] = J[i+1][i]`, `diag[i] = J[i][i]`, `upper[i] = J[i][i+1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Tridiagonal {
    /// Sub-diagonal, `N - 1` entries.
    pub lower: Vec<f64>,
    /// Diagonal, `N` entries.
    pub diag: Vec<f64>,
    /// Super-diagonal, `N - 1` entries.
    pub upper: Vec<f64>,
}

impl Chain {
    fn tangent(&self, k: f64, d: f64) -> f64 {
        // `d.max(0.0)` would turn NaN into 0: use a multiply by the step instead.
        let open = if d > 0.0 { 1.0 } else { 0.0 };
        let d_pos = if d.is_nan() { d } else { d * open };
        self.law.tangent(k, d_pos)
    }

    /// Tangent stiffness of every contact and of the walls: (left wall, contacts, right wall).
    fn tangents(&self, x: &[f64]) -> (f64, Vec<f64>, f64) {
        let g: Vec<f64> = (0..self.len() - 1)
            .map(|i| self.tangent(self.stiffness[i], self.overlap(x, i)))
            .collect();
        let gl = self
            .left_wall
            .map_or(0.0, |w| self.tangent(w.stiffness, w.rest_overlap - x[0]));
        let n = self.len();
        let gr = self.right_wall.map_or(0.0, |w| {
            self.tangent(w.stiffness, w.rest_overlap + x[n - 1])
        });
        (gl, g, gr)
    }

    /// The assembled tridiagonal Jacobian `d a / d x` at `x`.
    pub fn jacobian(&self, x: &[f64]) -> Tridiagonal {
        let n = self.len();
        let (gl, g, gr) = self.tangents(x);
        let mut diag = vec![0.0; n];
        for i in 0..n {
            let left = if i == 0 { gl } else { g[i - 1] };
            let right = if i == n - 1 { gr } else { g[i] };
            diag[i] = -(left + right) * self.inv_mass[i];
        }
        let upper = (0..n - 1).map(|i| g[i] * self.inv_mass[i]).collect();
        let lower = (0..n - 1).map(|i| g[i] * self.inv_mass[i + 1]).collect();
        Tridiagonal { lower, diag, upper }
    }

    /// `y = J(x) w`, the Jacobian-vector product, without assembling `J`.
    pub fn jacobian_mul(&self, x: &[f64], w: &[f64], y: &mut [f64]) {
        let n = self.len();
        let gl = self
            .left_wall
            .map_or(0.0, |wl| self.tangent(wl.stiffness, wl.rest_overlap - x[0]));
        let gr = self.right_wall.map_or(0.0, |wr| {
            self.tangent(wr.stiffness, wr.rest_overlap + x[n - 1])
        });
        // Contact i pushes bead i+1 and pulls bead i by g_i (w_i - w_{i+1}).
        y[..n].fill(0.0);
        y[0] = -gl * w[0];
        y[n - 1] = -gr * w[n - 1];
        for i in 0..n - 1 {
            let g = self.tangent(self.stiffness[i], self.overlap(x, i));
            let f = g * (w[i] - w[i + 1]);
            y[i] -= f;
            y[i + 1] += f;
        }
        for (yi, im) in y[..n].iter_mut().zip(&self.inv_mass) {
            *yi *= im;
        }
    }
}

impl Tridiagonal {
    /// `y = T w`.
    pub fn mul(&self, w: &[f64], y: &mut [f64]) {
        let n = self.diag.len();
        for i in 0..n {
            let mut s = self.diag[i] * w[i];
            if i > 0 {
                s += self.lower[i - 1] * w[i - 1];
            }
            if i + 1 < n {
                s += self.upper[i] * w[i + 1];
            }
            y[i] = s;
        }
    }
}
