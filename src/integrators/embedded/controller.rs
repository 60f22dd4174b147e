//! The step-size controller: the factor from an error norm, and the loop of attempts that
//! takes one accepted internal step (with the optional landing on a release).

use super::Embedded;
use crate::chain::Chain;
use crate::error::RunError;
use crate::integrators::Counters;

/// The longest step the engine takes, s: `2^511`, the largest power of two whose square is a
/// finite double. The stage sums scale the forces by `h^2`; past this `h^2` is infinite and a
/// zero force (free flight) gives NaN, which the controller would reject step after step.
const MAX_STEP: f64 = f64::from_bits((1023 + 511) << 52);

impl Embedded {
    /// Step-size factor from an error norm.
    pub(super) fn factor(&self, err: f64) -> f64 {
        let q = self.pair.embedded_order.min(self.pair.order) as f64;
        let f = if err > 0.0 {
            0.9 * err.powf(-1.0 / (q + 1.0))
        } else if err.is_nan() {
            // A stage overflowed (a step far too long for the contacts): shrink as far as
            // allowed. Growing instead (or keeping `h`, as the cap after a rejection would)
            // retook the same attempt for ever.
            self.pair.fac_min
        } else {
            self.pair.fac_max
        };
        let max = if self.after_reject {
            1.0
        } else {
            self.pair.fac_max
        };
        f.clamp(self.pair.fac_min, max)
    }

    /// Take one accepted internal step from (x0, v0, fs[0]) at `t0`, ending at `t_max` at the
    /// latest; leaves it in `end`. Fails when the step the tolerance needs is below the
    /// resolution of the time at `t0`.
    pub(super) fn internal_step(
        &mut self,
        chain: &Chain,
        t_max: f64,
        counters: &mut Counters,
    ) -> Result<(), RunError> {
        let mut landing_done = false;
        loop {
            let room = t_max - self.t0;
            let clipped = self.h >= room;
            let h = if clipped { room } else { self.h.min(MAX_STEP) };
            let err = self.attempt(chain, h, counters);
            if err <= 1.0 {
                self.finish(chain, h, counters);
                let fac = self.factor(err);
                if self.opts.land_releases && !landing_done {
                    if let Some((th, i)) = self.first_release(chain, h) {
                        // (A landing step that would not advance the time is not taken.)
                        if th > 1e-9 && th < 1.0 - 1e-9 && self.t0 + th * h > self.t0 {
                            // Discard and retake the step to end on the release.
                            counters.rejected_steps += 1;
                            self.stats.landings += 1;
                            landing_done = true;
                            let hn = self.h.max(h * fac);
                            let hl = th * h;
                            let err = self.attempt(chain, hl, counters);
                            if err <= 1.0 {
                                self.finish(chain, hl, counters);
                                self.landed = Some(i);
                                self.h = hn;
                                self.after_reject = false;
                                break;
                            }
                            counters.rejected_steps += 1;
                            self.stats.error_rejections += 1;
                            self.after_reject = true;
                            self.h = hl * self.factor(err);
                            continue;
                        }
                    }
                    self.landed = None;
                }
                if !clipped || h * fac > self.h {
                    self.h = h * fac;
                }
                self.after_reject = false;
                break;
            }
            counters.rejected_steps += 1;
            self.stats.error_rejections += 1;
            let f = self.factor(err);
            self.after_reject = true;
            self.h = h * f;
            if self.h.is_nan() || self.h <= 0.0 || self.t0 + self.h == self.t0 {
                // The step the tolerance asks for rounds to nothing at this time: no step can
                // meet it here (accepting the last attempt instead went on silently with a
                // step the controller had rejected).
                return Err(RunError::time_stalled(self.info.name, self.t0));
            }
        }
        counters.steps += 1;
        self.stats.accepted += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::MAX_STEP;

    /// The ceiling is 2^511 (about 6.7e153 s): its square is finite, the next power of two's
    /// is not.
    #[test]
    fn max_step_squares_to_a_finite_double() {
        assert_eq!(MAX_STEP, 2f64.powi(511));
        assert!((MAX_STEP * MAX_STEP).is_finite());
        assert!((2.0 * MAX_STEP * (2.0 * MAX_STEP)).is_infinite());
    }
}
