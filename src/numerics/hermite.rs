//! Cubic Hermite interpolation on one step, `theta = (t - t0) / h` in [0, 1].

/// Value at `theta` of the cubic with values `y0`, `y1` and derivatives `d0`, `d1` (per unit
/// time) at the ends of a step of length `h`.
#[inline]
pub fn value(y0: f64, d0: f64, y1: f64, d1: f64, h: f64, theta: f64) -> f64 {
    let (c1, c2, c3) = coefficients(y0, d0, y1, d1, h);
    y0 + theta * (c1 + theta * (c2 + theta * c3))
}

/// Power-basis coefficients: `y(theta) = y0 + c1 theta + c2 theta^2 + c3 theta^3`.
#[inline]
fn coefficients(y0: f64, d0: f64, y1: f64, d1: f64, h: f64) -> (f64, f64, f64) {
    let (m0, m1) = (h * d0, h * d1);
    let dy = y1 - y0;
    (m0, 3.0 * dy - 2.0 * m0 - m1, -2.0 * dy + m0 + m1)
}

/// Interior maximum of the cubic on [0, 1], where its derivative changes from positive to
/// non-positive: returns `(theta, value)`. Callers ensure `d0 > 0 >= d1`, so a root exists.
pub fn maximum(y0: f64, d0: f64, y1: f64, d1: f64, h: f64) -> (f64, f64) {
    let (c1, c2, c3) = coefficients(y0, d0, y1, d1, h);
    // y'(theta) = c1 + 2 c2 theta + 3 c3 theta^2, with y'(0) = h d0 > 0 >= y'(1) = h d1.
    let th = falling_root(c1, 2.0 * c2, 3.0 * c3);
    (th, y0 + th * (c1 + th * (c2 + th * c3)))
}

/// Root in [0, 1] of `p(theta) = b0 + b1 theta + b2 theta^2` with `p(0) > 0 >= p(1)`.
fn falling_root(b0: f64, b1: f64, b2: f64) -> f64 {
    // Safeguarded Newton on a bracketed root: converges in a few iterations, never leaves
    // the bracket, and needs no case analysis for degenerate quadratics.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let p = |t: f64| b0 + t * (b1 + t * b2);
    let mut t = if b0 - (b0 + b1 + b2) != 0.0 {
        b0 / (b0 - (b0 + b1 + b2))
    } else {
        0.5
    };
    t = t.clamp(0.0, 1.0);
    for _ in 0..60 {
        let pt = p(t);
        if pt > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let dp = b1 + 2.0 * b2 * t;
        let mut tn = if dp != 0.0 {
            t - pt / dp
        } else {
            0.5 * (lo + hi)
        };
        if !(tn > lo && tn < hi) {
            tn = 0.5 * (lo + hi);
        }
        if (tn - t).abs() <= 1e-15 {
            return tn;
        }
        t = tn;
    }
    t
}

/// Root in [0, 1] of the Hermite cubic itself, with `y0 > 0 >= y1` (a falling crossing of zero).
pub fn falling_zero(y0: f64, d0: f64, y1: f64, d1: f64, h: f64) -> f64 {
    let (c1, c2, c3) = coefficients(y0, d0, y1, d1, h);
    let p = |t: f64| y0 + t * (c1 + t * (c2 + t * c3));
    let dp = |t: f64| c1 + t * (2.0 * c2 + 3.0 * c3 * t);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut t = (y0 / (y0 - y1)).clamp(0.0, 1.0);
    for _ in 0..60 {
        let pt = p(t);
        if pt > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let d = dp(t);
        let mut tn = if d != 0.0 {
            t - pt / d
        } else {
            0.5 * (lo + hi)
        };
        if !(tn > lo && tn < hi) {
            tn = 0.5 * (lo + hi);
        }
        if (tn - t).abs() <= 1e-15 {
            return tn;
        }
        t = tn;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_cubics_exactly() {
        // y = 1 + 2t - 3t^2 + 0.5 t^3 on [0, 2]
        let y = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t * t * t;
        let d = |t: f64| 2.0 - 6.0 * t + 1.5 * t * t;
        let h = 2.0;
        for k in 0..=10 {
            let th = k as f64 / 10.0;
            let got = value(y(0.0), d(0.0), y(h), d(h), h, th);
            assert!((got - y(th * h)).abs() < 1e-13);
        }
        // Maximum of y on [0, 2]: y' = 0 at t = 2 - 2/sqrt(3)... root of 1.5t^2 - 6t + 2.
        let t_star = (6.0 - (36.0f64 - 12.0).sqrt()) / 3.0;
        let (th, ymax) = maximum(y(0.0), d(0.0), y(h), d(h), h);
        assert!((th * h - t_star).abs() < 1e-13, "{} vs {}", th * h, t_star);
        assert!((ymax - y(t_star)).abs() < 1e-13);
    }

    #[test]
    fn finds_zero_crossing() {
        let y = |t: f64| 0.3 - t * t; // zero at sqrt(0.3)
        let d = |t: f64| -2.0 * t;
        let th = falling_zero(y(0.0), d(0.0), y(1.0), d(1.0), 1.0);
        assert!((th - 0.3f64.sqrt()).abs() < 1e-14);
    }
}
