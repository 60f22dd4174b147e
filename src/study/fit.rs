//! Least-squares slopes and the cost at which a work-precision line reaches an accuracy.

/// Least-squares fit of `ln y = a + p ln x`: returns `(p, a, largest |residual|)`; NaN slope
/// with fewer than two usable (finite, positive) points.
pub fn loglog_fit(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(x, y)| x.is_finite() && y.is_finite() && **x > 0.0 && **y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .unzip();
    // Fewer than two points, or all at one x, fit no line.
    if lx.len() < 2 || lx.iter().all(|&v| v == lx[0]) {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let l = crate::numerics::fit::fit_line(&lx, &ly);
    (l.slope, l.intercept, l.largest_residual)
}

/// Slope of `ln y` against `ln x` (the observed order when x = dt and y = error).
pub fn lsq_slope(x: &[f64], y: &[f64]) -> f64 {
    loglog_fit(x, y).0
}

/// The cost at which a method's work-precision line meets `eps` for good: `points` are
/// (cost, error) in order of increasing cost; the answer is interpolated log-log between the
/// last point above `eps` and the first point from which on *every* point meets it (errors of
/// this non-smooth problem are not monotone, so a single lucky point does not count). `None`
/// if the last point does not meet it. If the first point already meets it, its cost (an
/// upper bound).
pub fn cost_to_reach(points: &[(f64, f64)], eps: f64) -> Option<f64> {
    let last_above = points.iter().rposition(|p| p.1.is_nan() || p.1 > eps);
    match last_above {
        None => points.first().map(|p| p.0),
        Some(i) if i + 1 == points.len() => None,
        Some(i) => {
            let (c0, e0) = points[i];
            let (c1, e1) = points[i + 1];
            if !(e0.is_finite() && e0 > 0.0 && e1 > 0.0) {
                return Some(c1);
            }
            let f = (eps.ln() - e0.ln()) / (e1.ln() - e0.ln());
            Some((c0.ln() + f.clamp(0.0, 1.0) * (c1.ln() - c0.ln())).exp())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let x = [1.0, 0.5, 0.25, 0.125];
        let y: Vec<f64> = x.iter().map(|x: &f64| 3.0 * x.powf(2.5)).collect();
        assert!((lsq_slope(&x, &y) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn cost_interpolates_and_ignores_lucky_points() {
        // error 1e-2, 1e-4 (lucky), 1e-3, 1e-5 at cost 1, 2, 4, 8
        let p = [(1.0, 1e-2), (2.0, 1e-4), (4.0, 1e-3), (8.0, 1e-5)];
        let c = cost_to_reach(&p, 1e-4).unwrap();
        assert!((c - 4.0 * 2f64.sqrt()).abs() < 1e-9, "{c}");
        assert_eq!(cost_to_reach(&p, 1e-6), None);
        assert_eq!(cost_to_reach(&p, 1.0), Some(1.0));
    }
}
