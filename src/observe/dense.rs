//! A method's own interpolant of its step (dense output), bead by bead, for observers that
//! locate events inside a step.
//!
//! Without it, an observer interpolates between the two states of a step it is handed with
//! the cubic Hermite of each bead ([`super::StepView`]). Over a long step of a high-order
//! adaptive pair that cubic is much less accurate than the step, so such a method either hands
//! out its step cut into sub-steps (each an extra state to compute and observe) or offers its
//! own interpolant here. Observers that read the interpolant only through [`super::StepView`]
//! say so ([`super::Observer::reads_dense_output`]); when every observer of a run does, the
//! driver tells the method ([`crate::integrators::Integrator::set_dense_observers`]) and the
//! method may hand its steps whole.
//!
//! The interpolant of one bead over a step from `t0` of length `h`, `theta = (t - t0) / h`:
//! `x = x0 + theta h v0 + h^2 (g2 theta^2 + g3 theta^3 + g4 theta^4 + g5 theta^5)`, with `v`
//! and `a` its first and second time derivatives. This is the form of the embedded pairs'
//! quintic Hermite written over their stage accelerations: a bead in free flight has every
//! `g` exactly zero, so its `a` is exactly zero and its `x` exact, with no `1/h` amplifying
//! the rounding of `x1 - x0`.

/// Power-basis coefficients of `theta^2 .. theta^5` of the quintic Hermite basis functions
/// of `h^2 a0`, `x1`, `h v1` and `h^2 a1` (the basis of values and first and second
/// derivatives at both ends of `[0, 1]`; the functions of `x0` and `h v0` have no terms there
/// once the interpolant is written as `x0 + theta h v0 + h^2 (...)`).
pub(crate) const QUINTIC_POWERS: [[f64; 4]; 4] = [
    [0.5, -1.5, 1.5, -0.5],
    [0.0, 10.0, -15.0, 6.0],
    [0.0, -4.0, 7.0, -3.0],
    [0.0, 0.5, -1.0, 0.5],
];

/// A method's interpolant of the internal step that contains the step last handed to the
/// observers.
pub trait DenseOutput {
    /// The motion of bead `i` over that internal step.
    fn bead(&self, i: usize) -> BeadMotion;
}

/// What a [`BeadMotion`] crossing is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The displacement `x`.
    Displacement,
    /// The velocity `v`.
    Velocity,
}

/// One bead's motion over one internal step (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeadMotion {
    /// Start of the internal step, s.
    pub t0: f64,
    /// Its length, s.
    pub h: f64,
    /// Displacement at `t0`, m.
    pub x0: f64,
    /// Velocity at `t0`, m/s.
    pub v0: f64,
    /// Coefficients of `theta^2 .. theta^5` of `(x - x0 - theta h v0) / h^2`, m/s^2.
    pub g: [f64; 4],
    /// Where set, `a` is interpolated linearly between these end values instead of being the
    /// polynomial's second derivative (the embedded pairs do so for beads slower than their
    /// absolute velocity tolerance, where the quintic's `a` is not sign-faithful).
    pub linear_a: Option<(f64, f64)>,
}

impl BeadMotion {
    /// A bead at rest at zero displacement over the step.
    pub fn at_rest(t0: f64, h: f64) -> Self {
        BeadMotion {
            t0,
            h,
            x0: 0.0,
            v0: 0.0,
            g: [0.0; 4],
            linear_a: None,
        }
    }

    /// The quintic Hermite of a step from its two ends, for a method without an interpolant
    /// of its own in stage form: displacement, velocity and acceleration at `t0` and at
    /// `t0 + h`. `x1 - x0 - h v0` is divided by `h^2` here, so a bead in free flight (no
    /// acceleration at either end, the same velocity) is taken as exactly that, `g = 0`,
    /// rather than handed the rounding of the difference as an acceleration. Where `slow`,
    /// `a` is interpolated linearly between the ends ([`BeadMotion::linear_a`]).
    pub fn hermite(t0: f64, h: f64, start: [f64; 3], end: [f64; 3], slow: bool) -> Self {
        let ([x0, v0, a0], [x1, v1, a1]) = (start, end);
        let free = a0 == 0.0 && a1 == 0.0 && v0 == v1;
        let g = if free || h <= 0.0 {
            [0.0; 4]
        } else {
            let d = (x1 - x0 - h * v0) / (h * h);
            let e = (v1 - v0) / h;
            let [q2, q3, q4, q5] = QUINTIC_POWERS;
            std::array::from_fn(|p| q2[p] * a0 + q3[p] * d + q4[p] * e + q5[p] * a1)
        };
        BeadMotion {
            t0,
            h,
            x0,
            v0,
            g,
            linear_a: slow.then_some((a0, a1)),
        }
    }

    /// The cubic Hermite of the velocity through `(v, a)` at both ends of a step, with the
    /// displacement its integral from `x0` (a quartic): for a method whose displacements and
    /// velocities are not consistent to within `h^2 a` of each other (a low-order implicit
    /// method on short steps), where the quintic through `x1` would turn that difference into
    /// an acceleration of order `error / h^2`. Exact in free flight.
    pub fn velocity_cubic(t0: f64, h: f64, start: [f64; 3], end: [f64; 2], slow: bool) -> Self {
        let ([x0, v0, a0], [v1, a1]) = (start, end);
        let e = if h > 0.0 { (v1 - v0) / h } else { 0.0 };
        BeadMotion {
            t0,
            h,
            x0,
            v0,
            g: [
                0.5 * a0,
                e - (2.0 * a0 + a1) / 3.0,
                0.25 * (a0 + a1 - 2.0 * e),
                0.0,
            ],
            linear_a: slow.then_some((a0, a1)),
        }
    }

    /// `theta` of time `t`.
    pub fn theta(&self, t: f64) -> f64 {
        if self.h > 0.0 {
            (t - self.t0) / self.h
        } else {
            1.0
        }
    }

    /// Displacement at `theta`, m.
    pub fn displacement(&self, th: f64) -> f64 {
        let [g2, g3, g4, g5] = self.g;
        let p = th * th * (g2 + th * (g3 + th * (g4 + th * g5)));
        self.x0 + th * self.h * self.v0 + self.h * self.h * p
    }

    /// Velocity at `theta`, m/s.
    pub fn velocity(&self, th: f64) -> f64 {
        let [g2, g3, g4, g5] = self.g;
        let p = th * (2.0 * g2 + th * (3.0 * g3 + th * (4.0 * g4 + th * 5.0 * g5)));
        self.v0 + self.h * p
    }

    /// Acceleration at `theta`, m/s^2.
    pub fn acceleration(&self, th: f64) -> f64 {
        match self.linear_a {
            Some((a0, a1)) => (1.0 - th) * a0 + th * a1,
            None => self.poly_acceleration(th),
        }
    }

    fn poly_acceleration(&self, th: f64) -> f64 {
        let [g2, g3, g4, g5] = self.g;
        2.0 * g2 + th * (6.0 * g3 + th * (12.0 * g4 + th * 20.0 * g5))
    }

    /// `h` times the time derivative of [`BeadMotion::acceleration`] at `theta`.
    fn acceleration_per_theta(&self, th: f64) -> f64 {
        match self.linear_a {
            Some((a0, a1)) => a1 - a0,
            None => {
                let [_, g3, g4, g5] = self.g;
                6.0 * g3 + th * (24.0 * g4 + th * 60.0 * g5)
            }
        }
    }

    /// `self - other` (two beads of the same step), e.g. a contact's overlap without its rest
    /// overlap; its `a` is the polynomial's.
    pub fn minus(&self, other: &BeadMotion) -> BeadMotion {
        let g = std::array::from_fn(|p| self.g[p] - other.g[p]);
        BeadMotion {
            t0: self.t0,
            h: self.h,
            x0: self.x0 - other.x0,
            v0: self.v0 - other.v0,
            g,
            linear_a: None,
        }
    }

    /// The velocity maximum in `[lo, hi]` (in `theta`) where the acceleration falls from
    /// `> 0` at `lo` to `<= 0` at `hi`: `(theta, velocity)`.
    pub fn velocity_maximum(&self, lo: f64, hi: f64) -> (f64, f64) {
        let th = falling_root(
            |t| (self.acceleration(t), self.acceleration_per_theta(t)),
            lo,
            hi,
        );
        (th, self.velocity(th))
    }

    /// Where in `[lo, hi]` (in `theta`) `what` falls through `level`, given that it is above
    /// it at `lo` and not at `hi`.
    pub fn falling_through(&self, what: Quantity, level: f64, lo: f64, hi: f64) -> f64 {
        self.crossing(what, level, 1.0, lo, hi)
    }

    /// Where in `[lo, hi]` `what` rises through `level`, given that it is below it at `lo`
    /// and not at `hi`.
    pub fn rising_through(&self, what: Quantity, level: f64, lo: f64, hi: f64) -> f64 {
        self.crossing(what, level, -1.0, lo, hi)
    }

    /// Root of `sign (value - level)`, falling through zero in `[lo, hi]`.
    fn crossing(&self, what: Quantity, level: f64, sign: f64, lo: f64, hi: f64) -> f64 {
        let h = self.h;
        let f = |t: f64| {
            // The value and its derivative per unit theta.
            let (y, dy) = match what {
                Quantity::Displacement => (self.displacement(t), h * self.velocity(t)),
                Quantity::Velocity => (self.velocity(t), h * self.poly_acceleration(t)),
            };
            (sign * (y - level), sign * dy)
        };
        falling_root(f, lo, hi)
    }
}

/// Root in `[lo, hi]` of `f` (value and derivative) with `f(lo) > 0 >= f(hi)`: Newton's
/// method kept inside the bracket (bisection where a Newton step would leave it), to a few
/// ulp of `theta`. If the end values disagree with the bracket (rounding between the states
/// handed out and the polynomial), the end at which the sign already has changed is
/// returned: `lo` when `f(lo) <= 0`, else `hi` when `f(hi) > 0`.
pub fn falling_root(f: impl Fn(f64) -> (f64, f64), lo: f64, hi: f64) -> f64 {
    let ((flo, _), (fhi, _)) = (f(lo), f(hi));
    // A NaN end is not above zero either.
    if flo.is_nan() || flo <= 0.0 {
        return lo;
    }
    if fhi > 0.0 {
        return hi;
    }
    let (mut lo, mut hi) = (lo, hi);
    let mut t = (lo + (hi - lo) * flo / (flo - fhi)).clamp(lo, hi);
    for _ in 0..100 {
        let (ft, dt) = f(t);
        if ft > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = if dt != 0.0 { t - ft / dt } else { f64::NAN };
        // Converged: the Newton step is below a few ulp of theta (test before the bracket,
        // which a step from the root itself may touch).
        if (newton - t).abs() <= 4.0 * f64::EPSILON {
            return t;
        }
        let tn = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 4.0 * f64::EPSILON {
            return tn;
        }
        t = tn;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bead whose quintic is known in closed form: x = 1 + 2 theta h + h^2 (theta^2 - theta^5).
    fn sample() -> BeadMotion {
        BeadMotion {
            t0: 3.0,
            h: 0.5,
            x0: 1.0,
            v0: 2.0,
            g: [1.0, 0.0, 0.0, -1.0],
            linear_a: None,
        }
    }

    #[test]
    fn derivatives_are_those_of_the_polynomial() {
        let m = sample();
        let (h, th) = (m.h, 0.3f64);
        assert_eq!(m.displacement(0.0), 1.0);
        let x = 1.0 + 2.0 * th * h + h * h * (th * th - th.powi(5));
        assert!((m.displacement(th) - x).abs() < 1e-15);
        let v = 2.0 + h * (2.0 * th - 5.0 * th.powi(4));
        assert!((m.velocity(th) - v).abs() < 1e-15);
        let a = 2.0 - 20.0 * th.powi(3);
        assert!((m.acceleration(th) - a).abs() < 1e-14);
        // Central differences of x and v in time.
        let e = 1e-6;
        let dx = (m.displacement(th + e) - m.displacement(th - e)) / (2.0 * e * h);
        assert!((dx - v).abs() < 1e-8);
        let dv = (m.velocity(th + e) - m.velocity(th - e)) / (2.0 * e * h);
        assert!((dv - a).abs() < 1e-7);
    }

    #[test]
    fn velocity_maximum_is_where_the_acceleration_vanishes() {
        // a = 2 - 20 theta^3 = 0 at theta = 0.1^(1/3).
        let (th, v) = sample().velocity_maximum(0.0, 1.0);
        let want = 0.1f64.cbrt();
        assert!((th - want).abs() < 1e-15, "{th} vs {want}");
        let m = sample();
        assert!(v >= m.velocity(want - 1e-4) && v >= m.velocity(want + 1e-4));
    }

    #[test]
    fn falling_through_finds_the_level_crossing() {
        // v = 2 + 0.5 (2 theta - 5 theta^4) falls through 2 at theta^3 = 0.4.
        let m = sample();
        let th = m.falling_through(Quantity::Velocity, 2.0, 0.5, 1.0);
        assert!((th - 0.4f64.cbrt()).abs() < 1e-15, "{th}");
        // Rising through 2.2 on the way up: 0.2 = theta - 2.5 theta^4 near 0.2.
        let up = m.rising_through(Quantity::Velocity, 2.2, 0.0, 0.5);
        assert!(
            (m.velocity(up) - 2.2).abs() < 1e-15 && up > 0.2 && up < 0.25,
            "{up}"
        );
        // Linear acceleration: its root is the linear one.
        let lin = BeadMotion {
            linear_a: Some((3.0, -1.0)),
            ..m
        };
        assert!((lin.velocity_maximum(0.0, 1.0).0 - 0.75).abs() < 1e-15);
    }

    /// The interpolants drawn through a step's ends take the end values they are given
    /// (`x`, `v`, `a` for the quintic; `v`, `a` for the velocity cubic), reproduce the
    /// polynomials of their degree exactly, and give free flight exactly.
    #[test]
    fn interpolants_through_the_ends_match_them() {
        // The quintic of `sample()`, from its ends.
        let m = sample();
        let end =
            |b: &BeadMotion, th: f64| [b.displacement(th), b.velocity(th), b.acceleration(th)];
        let q = BeadMotion::hermite(m.t0, m.h, end(&m, 0.0), end(&m, 1.0), false);
        for (p, (a, b)) in q.g.iter().zip(&m.g).enumerate() {
            assert!((a - b).abs() < 1e-13, "g{}: {a} vs {b}", p + 2);
        }
        // A cubic velocity, v = 2 + h (theta - theta^3): the velocity cubic is it.
        let c = BeadMotion {
            g: [0.5, 0.0, -0.25, 0.0],
            ..m
        };
        let vc = BeadMotion::velocity_cubic(
            c.t0,
            c.h,
            end(&c, 0.0),
            [c.velocity(1.0), c.acceleration(1.0)],
            false,
        );
        for th in [0.0, 0.3, 0.7, 1.0] {
            assert!(
                (vc.velocity(th) - c.velocity(th)).abs() < 1e-15,
                "v at {th}"
            );
            assert!(
                (vc.acceleration(th) - c.acceleration(th)).abs() < 1e-14,
                "a at {th}"
            );
            assert!(
                (vc.displacement(th) - c.displacement(th)).abs() < 1e-15,
                "x at {th}"
            );
        }
        // Free flight at 0.3 m/s from 1e-3 m over 1e-6 s: x1 - x0 - h v0 is rounding only.
        let (x0, v, h) = (1e-3, 0.3, 1e-6);
        let f = BeadMotion::hermite(0.0, h, [x0, v, 0.0], [x0 + h * v, v, 0.0], false);
        assert_eq!((f.g, f.acceleration(0.5)), ([0.0; 4], 0.0));
        // Slow beads: the linear `a` between the ends.
        let s = BeadMotion::hermite(0.0, h, [x0, v, 1.0], [x0 + h * v, v, 3.0], true);
        assert_eq!(s.acceleration(0.5), 2.0);
    }

    #[test]
    fn root_outside_a_bracket_returns_the_end_past_it() {
        assert_eq!(falling_root(|t| (t - 2.0, 1.0), 0.0, 1.0), 0.0);
        assert_eq!(falling_root(|t| (2.0 - t, -1.0), 0.0, 1.0), 1.0);
    }
}
