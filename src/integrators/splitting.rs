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
use super::{FixedScheme, FixedStep, MethodInfo};
use crate::chain::Chain;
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

/// A splitting method: [`SplittingScheme`] in the fixed-step harness.
pub type SplittingMethod = FixedStep<SplittingScheme>;

/// One step of a splitting table (the scheme of [`SplittingMethod`]).
pub struct SplittingScheme {
    table: Splitting,
    /// SIMD level of the fused stage sweeps.
    level: Level,
    /// Sweep only the active region (false: every bead, every stage).
    skip_inactive: bool,
    /// Contact forces of one block.
    forces: Vec<f64>,
    /// Scratch of the damped (velocity-dependent) step.
    damped: super::velocity_kick::DampedScratch,
}

impl SplittingMethod {
    /// The method `info` with table `table` and step `dt`, at the widest SIMD level.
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
        FixedStep::with_scheme(
            info,
            dt,
            SplittingScheme {
                table,
                level,
                skip_inactive,
                forces: vec![0.0; BLOCK + 1],
                damped: Default::default(),
            },
        )
    }

    /// The kick and drift weights.
    pub fn table(&self) -> &Splitting {
        &self.scheme.table
    }
}

impl FixedScheme for SplittingScheme {
    fn prepare(&mut self, n: usize) {
        self.damped.ensure(n);
    }

    fn tracks_active(&self) -> bool {
        self.skip_inactive
    }

    fn advance(
        &mut self,
        chain: &Chain,
        h: f64,
        cur: &State,
        next: &mut State,
        region: &mut ActiveRegion,
    ) -> u64 {
        let (kicks, drifts) = (&self.table.kicks, &self.table.drifts);
        let s = drifts.len();
        let n = chain.len();
        if chain.is_damped() {
            // Velocity-dependent forces: trapezoidal kicks over every bead.
            region.prepare(next, n);
            (region.active, region.quiet) = (n, 0);
            return super::velocity_kick::damped_splitting_step(
                chain,
                kicks,
                drifts,
                h,
                cur,
                next,
                &mut self.damped,
            );
        }
        let full = !self.skip_inactive;
        // Beads beyond the active region are zero in `cur` and stay zero under K(b_0) D(a_0).
        let hi0 = if full { n } else { region.active };
        region.prepare(next, hi0);

        // K(b_0) D(a_0) from `cur`, fused into one pass, and with the first stage where the
        // level has a kernel for both (the stage's bound is the region's before any write).
        let (c, d) = (kicks[0] * h, drifts[0] * h);
        let hi1 = if full { n } else { region.stage_end(n) };
        let closing = (kicks[1] * h, if s > 1 { drifts[1] * h } else { 0.0 });
        let opened = crate::kernels::kick_drift::opening_stage(
            self.level,
            chain,
            cur,
            next,
            kicks[0] != 0.0,
            (c, d),
            closing,
            hi1,
        );
        if opened {
            region.grow(&next.x, &next.v, &next.a, hi1);
            region.wrote(next, hi1);
        } else {
            opening_pass(cur, next, hi0, kicks[0] == 0.0, c, d);
        }
        // a(x) then K(b_i) D(a_i), i = 1 .. s-1, and the final a(x_end) K(b_s), each one fused
        // sweep in place over the active region (which may grow by one bead per stage).
        for i in (if opened { 2 } else { 1 })..=s {
            let hi = if full { n } else { region.stage_end(n) };
            let c = kicks[i] * h;
            let d = if i < s { drifts[i] * h } else { 0.0 };
            crate::kernels::kick_drift::stage(self.level, chain, next, c, d, hi, &mut self.forces);
            region.grow(&next.x, &next.v, &next.a, hi);
            region.wrote(next, hi);
        }
        s as u64
    }
}

/// `K(c) D(d)` from `cur` into `next` over beads `..hi` (no kick when `no_kick`).
fn opening_pass(cur: &State, next: &mut State, hi: usize, no_kick: bool, c: f64, d: f64) {
    let it = next.x[..hi]
        .iter_mut()
        .zip(next.v[..hi].iter_mut())
        .zip(cur.x[..hi].iter().zip(&cur.v[..hi]).zip(&cur.a[..hi]));
    if no_kick {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrators::{Scheme, METHODS};

    /// Every splitting table of the registry, with its method's (derived) description.
    fn tables() -> Vec<(&'static MethodInfo, Splitting)> {
        METHODS
            .iter()
            .filter_map(|m| match m.scheme {
                Scheme::Splitting(t) => Some((&m.info, t())),
                _ => None,
            })
            .collect()
    }

    /// Whether `t` is a composition of velocity-Verlet steps with substeps `t.drifts`
    /// (the kicks are the merged half kicks, computed by the same expression).
    fn is_verlet_composition(t: &Splitting) -> bool {
        t == &Splitting::verlet_composition(&t.drifts)
    }

    #[test]
    fn registry_has_the_splittings() {
        assert!(
            tables().len() >= 8,
            "splitting tables missing from the registry"
        );
    }

    /// Order-1 consistency of every table: the weights sum to 1. The tolerance is a few
    /// roundings of the sum (weights up to ~2.5 in magnitude, at most 16 terms): 16 * 2.5 *
    /// 2^-52 = 9e-15.
    #[test]
    fn weights_sum_to_one() {
        for (info, t) in tables() {
            let (dk, dd) = t.consistency_defect();
            assert!(
                dk.abs() < 1e-14 && dd.abs() < 1e-14,
                "{}: kicks {dk:e}, drifts {dd:e}",
                info.name
            );
        }
    }

    /// Methods flagged time-reversible have palindromic tables (exact: the entries are
    /// computed by the same expression from the same inputs), and the flag in the registry
    /// agrees with the table.
    #[test]
    fn symmetry_as_claimed() {
        for (info, t) in tables() {
            let name = info.name;
            assert!(info.symplectic, "{name}: every splitting is symplectic");
            if info.time_reversible {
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

    /// The order conditions of a symmetric Verlet composition beyond consistency (Yoshida,
    /// Phys. Lett. A 150, 262 (1990), eq. 4.5; Hairer, Lubich & Wanner sec. V.3.2), for every
    /// time-reversible composition of the registry up to its claimed order: sum g_i^3 = 0 for
    /// order >= 4, also sum g_i^5 = 0 for order >= 6 and sum g_i^7 = 0 for order 8. A wrong
    /// typed coefficient fails this at the 1e-6 level; the tolerance covers Yoshida's 15
    /// printed digits times weights up to 2.5^5 ~ 1e2 (2.5^7 ~ 6e2 for the seventh powers).
    #[test]
    fn composition_order_conditions() {
        let mut checked = 0;
        for (info, t) in tables() {
            if !(info.time_reversible && is_verlet_composition(&t)) {
                continue;
            }
            let power_sum = |k: i32| t.drifts.iter().map(|g| g.powi(k)).sum::<f64>();
            for (k, from_order, tol) in [(3, 4, 1e-12), (5, 6, 1e-12), (7, 8, 1e-11)] {
                if info.order >= from_order {
                    let sk = power_sum(k);
                    assert!(sk.abs() < tol, "{}: sum g^{k} = {sk:e}", info.name);
                }
            }
            checked += (info.order >= 4) as u32;
        }
        assert!(
            checked >= 3,
            "forest-ruth, yoshida6, yoshida8 are compositions"
        );
    }
}
