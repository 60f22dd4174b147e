//! Least-squares straight lines: the slope of `y` against `x`, and the observed order of a
//! convergence study (the slope of `ln e` against `ln dt`).

/// A least-squares straight line `y = intercept + slope x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// `sum (x - mean x)(y - mean y) / sum (x - mean x)^2`.
    pub slope: f64,
    /// `mean y - slope mean x`.
    pub intercept: f64,
    /// Largest `|y - intercept - slope x|` over the points.
    pub largest_residual: f64,
}

/// The least-squares line through the points `(x[i], y[i])`. With fewer than two distinct `x`
/// the slope is not finite (0/0 or y/0): callers that may meet that case check it.
pub fn fit_line(x: &[f64], y: &[f64]) -> Line {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let largest_residual = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).abs())
        .fold(0.0, f64::max);
    Line {
        slope,
        intercept,
        largest_residual,
    }
}

/// Least-squares slope of `y` against `x` (the slope of [`fit_line`]).
pub fn least_squares_slope(x: &[f64], y: &[f64]) -> f64 {
    fit_line(x, y).slope
}

/// Least-squares slope of `ln y` against `ln x`: the observed order when `x` holds the step
/// sizes and `y` the errors.
pub fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    least_squares_slope(&lx, &ly)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let x = [1e-3, 5e-4, 2.5e-4, 1.25e-4];
        let y: Vec<f64> = x.iter().map(|h: &f64| 3.0 * h.powf(2.5)).collect();
        assert!((log_log_slope(&x, &y) - 2.5).abs() < 1e-12);
        assert!((least_squares_slope(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn line_through_points_off_a_line() {
        // y = 1 + 2x with +-0.5 at the ends and -+0.5 in the middle: slope and intercept by
        // hand from the normal equations, residuals 0.5.
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.5, 2.5, 4.5, 7.5];
        let l = fit_line(&x, &y);
        // mean x = 1.5, mean y = 4; sxy = (-1.5)(-2.5)+(-0.5)(-1.5)+(0.5)(0.5)+(1.5)(3.5) = 10;
        // sxx = 5: slope 2, intercept 4 - 3 = 1; residuals 0.5, -0.5, -0.5, 0.5.
        assert_eq!(l.slope, 2.0);
        assert_eq!(l.intercept, 1.0);
        assert_eq!(l.largest_residual, 0.5);
    }
}
