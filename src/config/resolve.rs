//! Checking a config and building what a run needs: the chain, the initial velocities, the
//! method, its settings, the stop rule and the observers. Single values are checked as their
//! declarations say ([`keys::Check`]); here are the checks that need several keys (bead
//! numbers against the chain's length, a series that would not fit in memory, a precompression
//! beyond the overlap limit) and the chain built from its kind.

use super::keys;
use super::{ChainKind, Config};
use crate::chain::{Chain, ChainBuilder, Material};
use crate::error::{ConfigErrors, InvalidValue};
use crate::integrators::scales::CollisionScales;
use crate::integrators::{self, MethodEntry, Settings};
use crate::observe::invariants::Limits;
use crate::observe::Observe;
use crate::state::State;

/// A config that has been checked: everything a run needs.
pub struct Resolved {
    /// The chain, built.
    pub chain: Chain,
    /// The initial velocity of every bead, m/s.
    pub velocities: Vec<f64>,
    /// The method.
    pub method: &'static MethodEntry,
    /// Its settings (dt, rtol, atol).
    pub settings: Settings,
    /// When the run ends (0-based beads).
    pub stop: Stop,
    /// What is recorded (0-based beads and contacts, absolute thresholds).
    pub observe: Observe,
}

/// The largest chain a config may ask for (2e8 beads: ~40 GB). Larger counts are refused
/// before anything is allocated; the CLI also checks the memory actually available.
pub const MAX_BEADS: usize = 200_000_000;

/// The most samples `observe.series_*` may record (each a time and one velocity per bead).
pub const MAX_SERIES_SAMPLES: f64 = 1e8;

impl Config {
    /// Check every value and build what the run needs.
    pub fn resolve(&self) -> Result<Resolved, ConfigErrors> {
        let mut e = Vec::new();
        let chain = self.build_chain(&mut e);
        let n = chain.as_ref().map_or(self.chain.beads, |c| c.len());
        let method = integrators::find(&self.integrator.method)
            .map_err(|x| e.push(x))
            .ok();
        let ic = &self.integrator;
        keys::check_section(self, "integrator", n, &mut e);
        // Without a chain the velocities are checked but not built: nothing is allocated
        // for a bead count that was refused.
        let velocities = self.initial_velocities(n, chain.is_some(), &mut e);
        keys::check_section(self, "initial", n, &mut e);
        let st = &self.stop;
        keys::check_section(self, "stop", n, &mut e);
        if st.end_time.is_none() && st.peak_passed_bead.is_none() {
            e.push(InvalidValue::new(
                "stop",
                "(neither end_time nor peak_passed_bead)",
                "set stop.end_time (s) or stop.peak_passed_bead (1..N)",
            ));
        }
        let ob = &self.observe;
        keys::check_section(self, "observe", n, &mut e);
        if !ob.series_beads.is_empty() && ob.series_interval.is_none() {
            e.push(InvalidValue::new(
                "observe.series_interval",
                "(missing)",
                "required with observe.series_beads (s, > 0)",
            ));
        }
        if let (Some(c), Some(m)) = (&chain, method) {
            if let Err(x) = integrators::check_velocity_forces(m, c) {
                e.push(x);
            }
        }
        if let Some(c) = &chain {
            self.check_static_overlap(c, &mut e);
            self.check_striker_overlap(c, &velocities, &mut e);
            if let Some(dt) = ob.series_interval.filter(|d| d.is_finite() && *d > 0.0) {
                self.check_series_length(c, &velocities, dt, &mut e);
            }
        }
        if !e.is_empty() {
            return Err(ConfigErrors(e));
        }
        let method = method.unwrap();
        let max_speed = velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let default_every = if method.info.adaptive { 1 } else { 16 };
        // Adaptive methods sample the invariants by time unless steps are asked for
        // (src/observe/invariants.rs): every half collision time of the striker.
        let invariants_interval = if method.info.adaptive && ob.invariants_every.is_none() {
            let c = chain.as_ref().expect("checked above");
            let s0 = State::at_rest_with_velocities(c, velocities.clone());
            Some(0.5 * CollisionScales::of(c, &s0).time())
        } else {
            None
        };
        Ok(Resolved {
            chain: chain.unwrap(),
            method,
            settings: Settings {
                dt: ic.dt,
                rtol: ic.rtol,
                atol: ic.atol,
            },
            stop: Stop {
                end_time: st.end_time,
                peak_passed_bead: st.peak_passed_bead.map(|k| k - 1),
            },
            observe: Observe {
                peak_threshold: ob.peak_threshold * max_speed,
                snapshot_beads: ob.snapshot_beads.iter().map(|b| b - 1).collect(),
                snapshot_times: ob.snapshot_times.clone(),
                series_beads: ob.series_beads.iter().map(|b| b - 1).collect(),
                series_interval: ob.series_interval,
                contacts: ob.contacts.iter().map(|c| c - 1).collect(),
                invariants_every: ob.invariants_every.unwrap_or(default_every),
                invariants_interval,
                limits: Limits {
                    overlap: ob.overlap_limit,
                    energy_error: ob.energy_error_limit,
                },
            },
            velocities,
        })
    }

    /// The static overlap of the precompression must be within `observe.overlap_limit`: a
    /// run would otherwise stop at t = 0 as a "blow-up" that no smaller dt can cure.
    fn check_static_overlap(&self, c: &Chain, e: &mut Vec<InvalidValue>) {
        let limit = self.observe.overlap_limit;
        if self.chain.precompression <= 0.0 || !(limit.is_finite() && limit > 0.0) {
            return;
        }
        let (rel, i) = c.largest_relative_overlap(&vec![0.0; c.len()], c.len());
        if rel > limit {
            let n = c.len();
            let at = match i {
                usize::MAX => "the left wall contact".to_string(),
                i if i == n - 1 => "the right wall contact".to_string(),
                i => format!("contact {}-{}", i + 1, i + 2),
            };
            // F = k delta^n: the force whose overlap is exactly the limit.
            let f_max = self.chain.precompression * (limit / rel).powf(c.law.exponent());
            e.push(InvalidValue::new(
                "chain.precompression",
                crate::error::num(self.chain.precompression),
                format!(
                    "the static overlap at {at} is {rel:.3e} of the bead radius, beyond \
                     observe.overlap_limit = {limit} (Hertz contact needs small strain); \
                     at most about {f_max:.3e} N"
                ),
            ));
        }
    }

    /// The striker's collision with bead 2 must stay within `observe.overlap_limit`. Its
    /// two-body maximum overlap (two free beads) is a lower bound of what the chain reaches
    /// there: bead 2 backed by the chain gives way more slowly than a free bead, and a
    /// precompression only adds (docs/model.md §3; tests/physics_two_body.rs measures the
    /// bound). Beyond the limit no step size keeps the run within Hertz contact, and the run
    /// would stop at its first contact advising a smaller dt.
    fn check_striker_overlap(&self, c: &Chain, velocities: &[f64], e: &mut Vec<InvalidValue>) {
        let limit = self.observe.overlap_limit;
        let v = self.initial.striker_velocity;
        let striker = self.initial.velocities.is_none() && v.is_finite() && v > 0.0;
        if !(striker && limit.is_finite() && limit > 0.0) {
            return;
        }
        let s0 = State::at_rest_with_velocities(c, velocities.to_vec());
        let rel = CollisionScales::of(c, &s0).delta_max / c.radius[0].min(c.radius[1]);
        if rel > limit {
            // delta_max grows as v^{2/(n+1)}.
            let v_max = v * (limit / rel).powf(0.5 * (c.law.exponent() + 1.0));
            e.push(InvalidValue::new(
                "initial.striker_velocity",
                crate::error::num(v),
                format!(
                    "the collision of bead 1 with bead 2 alone (two free beads; the chain \
                     only resists more) overlaps {rel:.3e} of the bead radius, beyond \
                     observe.overlap_limit = {limit} (Hertz contact needs small strain); at \
                     most about {v_max:.3e} m/s for these beads and this material"
                ),
            ));
        }
    }

    /// A series interval so short that the samples cannot be held is bad input, not a run
    /// that dies of memory exhaustion. The run ends by `stop.end_time` or, failing that, by
    /// the generous limit of [`crate::run::peak_time_limit`].
    fn check_series_length(
        &self,
        c: &Chain,
        velocities: &[f64],
        dt: f64,
        e: &mut Vec<InvalidValue>,
    ) {
        let st = &self.stop;
        let t_max = match (st.end_time, st.peak_passed_bead) {
            (Some(t), _) if t.is_finite() && t > 0.0 => t,
            (None, Some(k)) if (1..=c.len()).contains(&k) => {
                let speed = velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                crate::theory::peak_time_limit(c, k - 1, speed)
            }
            _ => return,
        };
        let samples = t_max / dt;
        if samples > MAX_SERIES_SAMPLES {
            e.push(InvalidValue::new(
                "observe.series_interval",
                crate::error::num(dt),
                format!(
                    "would record {samples:.3e} samples by t = {t_max:.3e} s; at most \
                     {MAX_SERIES_SAMPLES:e}, so the interval must be >= {:.3e} s",
                    t_max / MAX_SERIES_SAMPLES
                ),
            ));
        }
    }

    fn initial_velocities(&self, n: usize, build: bool, e: &mut Vec<InvalidValue>) -> Vec<f64> {
        match &self.initial.velocities {
            Some(v) => {
                if v.len() != n {
                    e.push(InvalidValue::new(
                        "initial.velocities",
                        format!("{} values", v.len()),
                        format!("one per bead ({n}), m/s"),
                    ));
                }
                for (i, x) in v.iter().enumerate() {
                    if !x.is_finite() {
                        e.push(InvalidValue::new(
                            format!("initial.velocities[{}]", i + 1),
                            x,
                            "must be finite (m/s)",
                        ));
                    }
                }
                if v.iter().all(|&x| x == 0.0) {
                    e.push(InvalidValue::new(
                        "initial.velocities",
                        "all zero",
                        "at least one bead must move (m/s)",
                    ));
                }
                if !build {
                    return Vec::new();
                }
                let mut out = v.clone();
                out.resize(n, 0.0);
                out
            }
            None => {
                let s = self.initial.striker_velocity;
                if !(s.is_finite() && s != 0.0) {
                    e.push(InvalidValue::new(
                        "initial.striker_velocity",
                        s,
                        "must be finite and non-zero (m/s)",
                    ));
                }
                if !build {
                    return Vec::new();
                }
                let mut v = vec![0.0; n.max(1)];
                v[0] = s;
                v
            }
        }
    }

    fn build_chain(&self, e: &mut Vec<InvalidValue>) -> Option<Chain> {
        let c = &self.chain;
        let before = e.len();
        // With explicit lists the length is theirs; `beads` must agree when both are given.
        let n = match &c.kind {
            ChainKind::Explicit { masses, radii, .. } => masses
                .as_ref()
                .or(radii.as_ref())
                .map_or(c.beads, |l| l.len()),
            _ => c.beads,
        };
        if n < 2 {
            e.push(InvalidValue::new(
                "chain.beads",
                n,
                "a chain needs at least 2 beads",
            ));
            return None;
        }
        if n > MAX_BEADS {
            e.push(InvalidValue::new(
                "chain.beads",
                n,
                format!("at most {MAX_BEADS} beads (a run holds ~200 bytes per bead)"),
            ));
            return None;
        }
        keys::check_section(self, "chain", n, e);
        if e.len() > before {
            return None;
        }
        let mat = Material {
            youngs_modulus: c.youngs_modulus,
            poisson_ratio: c.poisson_ratio,
        };
        let b = match &c.kind {
            ChainKind::Uniform => ChainBuilder::uniform(n, c.radius, c.density, mat),
            &ChainKind::Alternating { gamma } => {
                ChainBuilder::alternating(n, gamma, c.radius, c.density, mat)
            }
            &ChainKind::TwoSegment {
                gamma,
                first_segment,
                interface,
            } => {
                let k = interface.unwrap_or(n / 2);
                if !(1..n).contains(&k) {
                    e.push(InvalidValue::new(
                        "chain.interface",
                        k,
                        format!("beads in the first segment: 1..={}", n - 1),
                    ));
                    return None;
                }
                ChainBuilder::two_segment(n, k, first_segment, gamma, c.radius, c.density, mat)
            }
            &ChainKind::Tapered { taper_ratio } => {
                let Some(q) = taper_ratio else {
                    e.push(InvalidValue::new(
                        "chain.taper_ratio",
                        "(missing)",
                        "required for chain.kind = \"tapered\" (> 0)",
                    ));
                    return None;
                };
                ChainBuilder::tapered(n, q, c.radius, c.density, mat)
            }
            ChainKind::Explicit {
                masses,
                radii,
                youngs_moduli,
                poisson_ratios,
            } => {
                let list = |key: &str,
                            l: &Option<Vec<f64>>,
                            def: f64,
                            e: &mut Vec<InvalidValue>|
                 -> Vec<f64> {
                    match l {
                        Some(l) if l.len() == n => l.clone(),
                        Some(l) => {
                            let unit =
                                keys::find("chain", &key["chain.".len()..]).map_or("", |k| k.unit);
                            let unit = if unit.is_empty() {
                                String::new()
                            } else {
                                format!(", {unit}")
                            };
                            e.push(InvalidValue::new(
                                key,
                                format!("{} values", l.len()),
                                format!("one per bead ({n}){unit}"),
                            ));
                            vec![def; n]
                        }
                        None => vec![def; n],
                    }
                };
                let radii = list("chain.radii", radii, c.radius, e);
                let es = list("chain.youngs_moduli", youngs_moduli, c.youngs_modulus, e);
                let nus = list("chain.poisson_ratios", poisson_ratios, c.poisson_ratio, e);
                let masses = match masses {
                    Some(_) => list("chain.masses", masses, 0.0, e),
                    None => radii
                        .iter()
                        .map(|&r| crate::chain::builder_sphere_mass(c.density, r))
                        .collect(),
                };
                let mats = es
                    .iter()
                    .zip(&nus)
                    .map(|(&y, &nu)| Material {
                        youngs_modulus: y,
                        poisson_ratio: nu,
                    })
                    .collect();
                ChainBuilder::explicit(masses, radii, mats)
            }
        };
        let b = b
            .exponent(c.contact_exponent)
            .precompression(c.precompression)
            .walls(c.left_wall, c.right_wall);
        let b = match self.damping_spec(n, e) {
            Some(d) => b.damping(d.model, d.end, d.coefficients),
            None => b,
        };
        match b.build() {
            Ok(ch) => Some(ch),
            Err(ConfigErrors(list)) => {
                e.extend(list);
                None
            }
        }
    }
}

/// The latest end time a run accepts, s. Past it a run cannot end in reasonable time: the
/// integrators form `h^2` of their step, which overflows for `h` above about 1.3e154 s, and a
/// free-flying chain then makes NaN stages out of zero forces. 1e150 s keeps four orders of
/// magnitude of room and is far beyond any physical time (the age of the universe is about
/// 4e17 s); a stop that is only meant as "never" is `peak_passed_bead` alone. The driver
/// ([`crate::run`]) refuses a later one, and so does the config.
pub const MAX_END_TIME: f64 = 1e150;

/// When a run stops (the driver, [`crate::run`], reads it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stop {
    /// Stop at this time, s. With `peak_passed_bead`, whichever comes first ends the run (one
    /// that reaches this time first ends with stop reason `EndTime`; only without an end time
    /// is a peak that never arrives an error).
    pub end_time: Option<f64>,
    /// Stop as soon as the leading peak has passed this bead (0-based).
    pub peak_passed_bead: Option<usize>,
}
