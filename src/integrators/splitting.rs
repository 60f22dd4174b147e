//! Generic splitting (composition) engine for `x'' = a(x)`, driven by a table of kick and
//! drift weights.
//!
//! A step of size `h` is the sequence, in *kick-first* (velocity) form,
//!
//! ```text
//! K(b_0) D(a_0) K(b_1) D(a_1) ... K(b_{s-1}) D(a_{s-1}) K(b_s)
//! ```
//!
//! with the kick `K(b): v += b h a(x)` and the drift `D(a): x += a h v`. The first kick uses
//! `cur.a`, which is valid on entry (the end acceleration of the previous step), and the last
//! kick needs `a(x_end)`, which is exactly `next.a`: so a step costs one force evaluation per
//! drift, `s`, and `next.a` comes for free (first same as last, FSAL). A scheme whose natural
//! form starts and ends with a drift (position Verlet, PEFRL) is written here with zero end
//! kicks, `K(0) D(a_0) ... D(a_{s-1}) K(0)`: the trajectory is the method's, and the one extra
//! evaluation needed to leave `next.a` valid is counted (it is the `s`-th drift's force).
//!
//! Consistency: `sum a_i = 1` and `sum b_i = 1` (order 1). A table that reads the same
//! backwards (`a_i = a_{s-1-i}`, `b_i = b_{s-i}`) gives a symmetric, hence time-reversible,
//! method of even order (Hairer, Lubich & Wanner, *Geometric Numerical Integration*, 2nd ed.,
//! Springer 2006, sec. II.4-II.5, V.3). Every splitting is symplectic.
//!
//! Each method file builds its table from the coefficients its source prints, computing the
//! entries that consistency or symmetry fixes; `tests` below check the conditions for every
//! table in the crate.

use super::active::ActiveRegion;
use super::{Counters, Integrator, MethodInfo, StepClock};
use crate::chain::Chain;
use crate::error::RunError;
use crate::kernels::BLOCK;
use crate::simd::Level;
use crate::state::State;

/// Kick and drift weights of a splitting method, kick-first form: `kicks.len() ==
/// drifts.len() + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Splitting {
    /// `b_0 .. b_s`: velocity updates `v += b_i h a(x)`.
    pub kicks: Vec<f64>,
    /// `a_0 .. a_{s-1}`: position updates `x += a_i h v`.
    pub drifts: Vec<f64>,
}

impl Splitting {
    /// A table from its weights in kick-first form.
    ///
    /// # Panics
    /// If `kicks.len() != drifts.len() + 1` or there is no drift (a table is a constant of
    /// the program, so this is a programming error, not a user error).
    pub fn new(kicks: Vec<f64>, drifts: Vec<f64>) -> Self {
        assert!(
            !drifts.is_empty() && kicks.len() == drifts.len() + 1,
            "kicks must be drifts + 1"
        );
        Splitting { kicks, drifts }
    }

    /// The composition `S(g_1 h) S(g_2 h) ... S(g_m h)` of velocity-Verlet steps
    /// `S(h) = K(1/2) D(1) K(1/2)`, adjacent half kicks merged:
    /// `K(g_1/2) D(g_1) K((g_1+g_2)/2) D(g_2) ... D(g_m) K(g_m/2)`.
    /// This is how Yoshida (Phys. Lett. A 150, 262 (1990)) builds his methods of order 4, 6, 8.
    pub fn verlet_composition(gammas: &[f64]) -> Self {
        let m = gammas.len();
        let mut kicks = Vec::with_capacity(m + 1);
        kicks.push(gammas[0] / 2.0);
        for w in gammas.windows(2) {
            kicks.push((w[0] + w[1]) / 2.0);
        }
        kicks.push(gammas[m - 1] / 2.0);
        Splitting::new(kicks, gammas.to_vec())
    }

    /// Yoshida's symmetric composition from the outer weights `w_1 .. w_m` of his solution
    /// tables: `S(w_m) .. S(w_1) S(w_0) S(w_1) .. S(w_m)` with `w_0 = 1 - 2 sum w_i` (computed,
    /// so the weights sum to 1 exactly up to rounding).
    pub fn symmetric_verlet_composition(outer: &[f64]) -> Self {
        let w0 = 1.0 - 2.0 * outer.iter().sum::<f64>();
        let g: Vec<f64> = outer
            .iter()
            .rev()
            .copied()
            .chain([w0])
            .chain(outer.iter().copied())
            .collect();
        Self::verlet_composition(&g)
    }

    /// A scheme in drift-first (position) form `D(a_0) K(b_0) D(a_1) ... K(b_{s-2}) D(a_{s-1})`
    /// (`kicks.len() == drifts.len() - 1`), written kick-first with zero end kicks.
    pub fn position_form(drifts: &[f64], kicks: &[f64]) -> Self {
        assert!(
            kicks.len() + 1 == drifts.len(),
            "position form: kicks must be drifts - 1"
        );
        let mut k = Vec::with_capacity(kicks.len() + 2);
        k.push(0.0);
        k.extend_from_slice(kicks);
        k.push(0.0);
        Splitting::new(k, drifts.to_vec())
    }

    /// Force evaluations per step: one per drift (the first kick reuses `cur.a`).
    pub fn evals_per_step(&self) -> u32 {
        self.drifts.len() as u32
    }

    /// Largest deviation from palindromic symmetry, `max |a_i - a_{s-1-i}|, |b_i - b_{s-i}|`.
    pub fn asymmetry(&self) -> f64 {
        let asym = |w: &[f64]| {
            w.iter()
                .zip(w.iter().rev())
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max)
        };
        asym(&self.kicks).max(asym(&self.drifts))
    }

    /// `(sum of kicks - 1, sum of drifts - 1)`.
    pub fn consistency_defect(&self) -> (f64, f64) {
        (
            self.kicks.iter().sum::<f64>() - 1.0,
            self.drifts.iter().sum::<f64>() - 1.0,
        )
    }
}

/// A splitting method behind the [`Integrator`] trait.
pub struct SplittingMethod {
    info: &'static MethodInfo,
    table: Splitting,
    dt: f64,
    clock: Option<StepClock>,
    /// SIMD level of the fused stage sweeps.
    level: Level,
    /// Sweep only the active region (`None`: every bead, every stage).
    region: Option<ActiveRegion>,
    skip_inactive: bool,
    /// Contact forces of one block.
    forces: Vec<f64>,
}

impl SplittingMethod {
    pub fn new(info: &'static MethodInfo, table: Splitting, dt: f64) -> Self {
        Self::with_options(info, table, dt, crate::simd::level(), true)
    }

    /// Choose the SIMD level and whether to skip the quiet beads ahead of the pulse (every
    /// choice gives the same bits; tests compare them).
    pub fn with_options(
        info: &'static MethodInfo,
        table: Splitting,
        dt: f64,
        level: Level,
        skip_inactive: bool,
    ) -> Self {
        SplittingMethod {
            info,
            table,
            dt,
            clock: None,
            level,
            region: None,
            skip_inactive,
            forces: vec![0.0; BLOCK + 1],
        }
    }

    pub fn table(&self) -> &Splitting {
        &self.table
    }
}

impl Integrator for SplittingMethod {
    fn info(&self) -> &'static MethodInfo {
        self.info
    }

    fn start(&mut self, _chain: &Chain, state: &State) -> Result<(), RunError> {
        self.clock = Some(StepClock::new(state.t, self.dt));
        self.region = Some(ActiveRegion::start(state));
        Ok(())
    }

    fn active_len(&self) -> Option<usize> {
        match (&self.region, self.skip_inactive) {
            (Some(r), true) => Some(r.active),
            _ => None,
        }
    }

    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        counters: &mut Counters,
    ) -> Result<(), RunError> {
        let clock = self
            .clock
            .get_or_insert_with(|| StepClock::new(cur.t, self.dt));
        let (h, t_new) = clock.next_step(cur.t, t_max);
        let (kicks, drifts) = (&self.table.kicks, &self.table.drifts);
        let s = drifts.len();
        let n = chain.len();
        let region = self.region.get_or_insert_with(|| ActiveRegion::start(cur));
        let full = !self.skip_inactive;
        // Beads beyond the active region are zero in `cur` and stay zero under K(b_0) D(a_0).
        let hi0 = if full { n } else { region.active };
        region.prepare(next, hi0);

        // K(b_0) D(a_0) from `cur`, fused into one pass.
        let (c, d) = (kicks[0] * h, drifts[0] * h);
        let it = next.x[..hi0]
            .iter_mut()
            .zip(next.v[..hi0].iter_mut())
            .zip(cur.x[..hi0].iter().zip(&cur.v[..hi0]).zip(&cur.a[..hi0]));
        if kicks[0] == 0.0 {
            for ((xn, vn), ((&x, &v), _)) in it {
                *vn = v;
                *xn = x + d * v;
            }
        } else {
            for ((xn, vn), ((&x, &v), &a)) in it {
                let v = v + c * a;
                *vn = v;
                *xn = x + d * v;
            }
        }
        // a(x) then K(b_i) D(a_i), i = 1 .. s-1, and the final a(x_end) K(b_s), each one fused
        // sweep in place over the active region (which may grow by one bead per stage).
        for i in 1..=s {
            let hi = if full { n } else { region.stage_end(n) };
            let c = kicks[i] * h;
            let d = if i < s { drifts[i] * h } else { 0.0 };
            crate::kernels::kick_drift::stage(self.level, chain, next, c, d, hi, &mut self.forces);
            region.grow(&next.x, &next.v, &next.a, hi);
            region.wrote(next, hi);
        }
        next.t = t_new;
        counters.steps += 1;
        counters.force_evaluations += s as u64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrators::{
        forest_ruth, leapfrog, pefrl, pefrl_velocity, symplectic_euler, velocity_verlet, yoshida6,
        yoshida8,
    };

    /// Every table of the crate, with whether its method claims to be symmetric.
    fn tables() -> Vec<(&'static str, Splitting, bool)> {
        vec![
            ("velocity-verlet", velocity_verlet::table(), true),
            ("leapfrog", leapfrog::table(), true),
            ("symplectic-euler", symplectic_euler::table(), false),
            ("forest-ruth", forest_ruth::table(), true),
            ("pefrl", pefrl::table(), true),
            ("pefrl-velocity", pefrl_velocity::table(), true),
            ("yoshida6", yoshida6::table(), true),
            ("yoshida8", yoshida8::table(), true),
        ]
    }

    /// Order-1 consistency of every table: the weights sum to 1. The tolerance is a few
    /// roundings of the sum (weights up to ~2.5 in magnitude, at most 16 terms): 16 * 2.5 *
    /// 2^-52 = 9e-15.
    #[test]
    fn weights_sum_to_one() {
        for (name, t, _) in tables() {
            let (dk, dd) = t.consistency_defect();
            assert!(
                dk.abs() < 1e-14 && dd.abs() < 1e-14,
                "{name}: kicks {dk:e}, drifts {dd:e}"
            );
        }
    }

    /// Methods flagged time-reversible have palindromic tables (exact: the entries are
    /// computed by the same expression from the same inputs), and the flag in the registry
    /// agrees with the table.
    #[test]
    fn symmetry_as_claimed() {
        for (name, t, symmetric) in tables() {
            let info = crate::integrators::find(name).unwrap().info;
            assert_eq!(info.time_reversible, symmetric, "{name}: registry flag");
            assert!(info.symplectic, "{name}: every splitting is symplectic");
            if symmetric {
                assert_eq!(t.asymmetry(), 0.0, "{name} is not palindromic");
            } else {
                assert!(t.asymmetry() > 0.1, "{name} claimed not symmetric but is");
            }
            assert_eq!(
                info.evals_per_step,
                t.evals_per_step(),
                "{name}: evals_per_step"
            );
        }
    }

    /// The order-3 condition of a symmetric Verlet composition (Yoshida 1990, eq. 4.5 for
    /// m = 1..): sum g_i^3 = 0, and for order 6 and 8 also sum g_i^5 = 0 (Hairer, Lubich &
    /// Wanner sec. V.3.2: the first condition beyond consistency). A wrong typed coefficient
    /// fails this at the 1e-6 level; the tolerance covers Yoshida's 15 printed digits times
    /// weights up to 2.5^5 ~ 1e2.
    #[test]
    fn composition_order_conditions() {
        for (name, t) in [
            ("forest-ruth", forest_ruth::table()),
            ("yoshida6", yoshida6::table()),
            ("yoshida8", yoshida8::table()),
        ] {
            let s3: f64 = t.drifts.iter().map(|g| g.powi(3)).sum();
            assert!(s3.abs() < 1e-12, "{name}: sum g^3 = {s3:e}");
        }
        for (name, t) in [
            ("yoshida6", yoshida6::table()),
            ("yoshida8", yoshida8::table()),
        ] {
            let s5: f64 = t.drifts.iter().map(|g| g.powi(5)).sum();
            assert!(s5.abs() < 1e-12, "{name}: sum g^5 = {s5:e}");
        }
        let t = yoshida8::table();
        let s7: f64 = t.drifts.iter().map(|g| g.powi(7)).sum();
        assert!(s7.abs() < 1e-11, "yoshida8: sum g^7 = {s7:e}");
    }
}
