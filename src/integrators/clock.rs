//! Exact time bookkeeping for fixed-step methods: `t = t0 + n * dt` from a `u64` counter,
//! never `t += dt` (which drifts by one rounding per step).

/// Step counter of a fixed-step method.
#[derive(Debug, Clone, Copy)]
pub struct StepClock {
    /// Start time, s.
    pub t0: f64,
    /// Step size, s.
    pub dt: f64,
    /// Number of steps taken.
    pub n: u64,
}

impl StepClock {
    /// A clock at `t0` with step `dt`, no steps taken.
    pub fn new(t0: f64, dt: f64) -> Self {
        StepClock { t0, dt, n: 0 }
    }

    /// The size of the next step and the time it ends at: a full `dt`, or the shorter step
    /// that lands exactly on `t_max` when the full one would pass it.
    #[inline]
    pub fn next_step(&mut self, t_cur: f64, t_max: f64) -> (f64, f64) {
        let t_new = self.t0 + (self.n + 1) as f64 * self.dt;
        self.n += 1;
        if t_new > t_max {
            (t_max - t_cur, t_max)
        } else {
            (t_new - t_cur, t_new)
        }
    }
}
