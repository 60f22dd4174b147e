//! Run configuration in TOML: plain structs with defaults (the paper's chain), validated once.
//!
//! Every key is documented with its unit, range and default; `validation/paper-chain.toml`
//! is the commented example. Unknown keys are rejected with the closest valid key suggested,
//! and `validate` reports every bad value at once, naming key, value and what is allowed.

use crate::chain::{Chain, ChainBuilder, Material, Segment};
use crate::error::{ConfigErrors, InvalidValue};
use crate::integrators::{self, MethodEntry, Settings};
use crate::observe::invariants::Limits;
use crate::run::{Observe, Stop};
use serde::{Deserialize, Serialize};

/// A whole run: the chain, its initial velocities, the method, when to stop and what to record.
///
/// [`Config::default`] is the paper's chain (Huang et al. 2014); [`Config::from_toml`] and
/// [`Config::load`] read the TOML of the command line's config files (`KEY=VALUE` overrides
/// as with `--set`). [`Config::resolve`] checks every value and returns the [`Resolved`] run
/// that [`crate::run::simulate`] executes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub chain: ChainConfig,
    pub initial: InitialConfig,
    pub integrator: IntegratorConfig,
    pub stop: StopConfig,
    pub observe: ObserveConfig,
}

/// `[chain]`: the beads and their contacts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChainConfig {
    /// `uniform`, `alternating` (the paper's), `two-segment`, `tapered` or `explicit`.
    pub kind: String,
    /// Number of beads N (>= 2). Default 400.
    pub beads: usize,
    /// Mass ratio gamma = m_light / m_heavy (> 0): even beads of `alternating`, the light
    /// segment of `two-segment`. Light beads have the same radius and material and density
    /// gamma * `density`. Default 0.5.
    pub gamma: f64,
    /// Bead radius R, m (radius of bead 1 for `tapered`). Default 0.025.
    pub radius: f64,
    /// Density of the heavy beads, kg/m^3. Default 7900.
    pub density: f64,
    /// Young's modulus E, Pa. Default 193e9.
    pub youngs_modulus: f64,
    /// Poisson ratio nu, in (-1, 0.5). Default 0.3.
    pub poisson_ratio: f64,
    /// Exponent n of the contact law F = k delta^n (>= 1). Default 1.5 (Hertz).
    pub contact_exponent: f64,
    /// Static precompression force F0, N (>= 0). Initial overlaps are at static equilibrium;
    /// the force is held by the walls or by constant forces on the end beads. Default 0.
    pub precompression: f64,
    /// Rigid wall left of bead 1 (Hertz contact with a flat of the same material).
    pub left_wall: bool,
    /// Rigid wall right of bead N.
    pub right_wall: bool,
    /// `two-segment`: which segment comes first, `light` or `heavy`. Default `light`.
    pub first_segment: Segment,
    /// `two-segment`: number of beads in the first segment (1..N-1). Default N/2.
    pub interface: Option<usize>,
    /// `tapered`: radius ratio q of bead i+1 to bead i (> 0).
    pub taper_ratio: Option<f64>,
    /// `explicit`: mass of every bead, kg (default: from `density` and the radius).
    pub masses: Option<Vec<f64>>,
    /// `explicit`: radius of every bead, m (default: `radius`).
    pub radii: Option<Vec<f64>>,
    /// `explicit`: Young's modulus of every bead, Pa (default: `youngs_modulus`).
    pub youngs_moduli: Option<Vec<f64>>,
    /// `explicit`: Poisson ratio of every bead (default: `poisson_ratio`).
    pub poisson_ratios: Option<Vec<f64>>,
}

impl Default for ChainConfig {
    fn default() -> Self {
        ChainConfig {
            kind: "alternating".into(),
            beads: 400,
            gamma: 0.5,
            radius: 0.025,
            density: 7900.0,
            youngs_modulus: 193e9,
            poisson_ratio: 0.3,
            contact_exponent: 1.5,
            precompression: 0.0,
            left_wall: false,
            right_wall: false,
            first_segment: Segment::Light,
            interface: None,
            taper_ratio: None,
            masses: None,
            radii: None,
            youngs_moduli: None,
            poisson_ratios: None,
        }
    }
}

/// `[initial]`: initial velocities (displacements start at zero).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialConfig {
    /// Velocity of bead 1, m/s, all others at rest. Default 1.0 (the paper's).
    pub striker_velocity: f64,
    /// Velocity of every bead, m/s (overrides `striker_velocity`).
    pub velocities: Option<Vec<f64>>,
}

impl Default for InitialConfig {
    fn default() -> Self {
        InitialConfig {
            striker_velocity: 1.0,
            velocities: None,
        }
    }
}

/// `[integrator]`: the method and its settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorConfig {
    /// Method name (see `granchain methods`). Default `velocity-verlet`.
    pub method: String,
    /// Time step, s (fixed-step methods). Default 1e-8 (the paper's).
    pub dt: f64,
    /// Relative tolerance (adaptive methods). Default 1e-8.
    pub rtol: f64,
    /// Absolute tolerance on displacements, m (adaptive methods). Default: rtol times the
    /// two-body maximum overlap of the striker's collision.
    pub atol: Option<f64>,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        IntegratorConfig {
            method: "velocity-verlet".into(),
            dt: 1e-8,
            rtol: 1e-8,
            atol: None,
        }
    }
}

/// `[stop]`: when the run ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StopConfig {
    /// End time, s; with `peak_passed_bead`, the time by which the peak must have arrived.
    pub end_time: Option<f64>,
    /// Stop once the leading peak has passed this bead (1..N). Default 200 when the whole
    /// `[stop]` section is absent; a `[stop]` section that gives only `end_time` means "stop at
    /// that time" (no bead condition), so a short chain needs no dummy bead.
    #[serde(default)]
    pub peak_passed_bead: Option<usize>,
}

impl Default for StopConfig {
    fn default() -> Self {
        StopConfig {
            end_time: None,
            peak_passed_bead: Some(200),
        }
    }
}

/// `[observe]`: what is recorded besides peaks and invariants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObserveConfig {
    /// Peak threshold as a fraction of the largest initial speed (0..1). Default 1e-3.
    pub peak_threshold: f64,
    /// Snapshot the chain when the leading peak reaches these beads (1-based).
    pub snapshot_beads: Vec<usize>,
    /// Snapshot the chain at these times, s.
    pub snapshot_times: Vec<f64>,
    /// Record the velocity of these beads (1-based) every `series_interval`.
    pub series_beads: Vec<usize>,
    /// Sampling interval of the series, s (> 0).
    pub series_interval: Option<f64>,
    /// Follow these contacts (1-based; contact j is between beads j and j+1).
    pub contacts: Vec<usize>,
    /// Sample energy and momentum every this many steps (>= 1). Default 16 for fixed-step
    /// methods, 1 for adaptive ones.
    pub invariants_every: Option<u64>,
    /// Stop when an overlap exceeds this fraction of the bead radius. Default 0.1.
    pub overlap_limit: f64,
    /// Stop when the relative energy error exceeds this. Default 1e-2.
    pub energy_error_limit: f64,
}

impl Default for ObserveConfig {
    fn default() -> Self {
        let l = Limits::default();
        ObserveConfig {
            peak_threshold: 1e-3,
            snapshot_beads: vec![],
            snapshot_times: vec![],
            series_beads: vec![],
            series_interval: None,
            contacts: vec![],
            invariants_every: None,
            overlap_limit: l.overlap,
            energy_error_limit: l.energy_error,
        }
    }
}

/// Every key a config file may have, by section.
pub const KNOWN_KEYS: &[(&str, &[&str])] = &[
    (
        "chain",
        &[
            "kind",
            "beads",
            "gamma",
            "radius",
            "density",
            "youngs_modulus",
            "poisson_ratio",
            "contact_exponent",
            "precompression",
            "left_wall",
            "right_wall",
            "first_segment",
            "interface",
            "taper_ratio",
            "masses",
            "radii",
            "youngs_moduli",
            "poisson_ratios",
        ],
    ),
    ("initial", &["striker_velocity", "velocities"]),
    ("integrator", &["method", "dt", "rtol", "atol"]),
    ("stop", &["end_time", "peak_passed_bead"]),
    (
        "observe",
        &[
            "peak_threshold",
            "snapshot_beads",
            "snapshot_times",
            "series_beads",
            "series_interval",
            "contacts",
            "invariants_every",
            "overlap_limit",
            "energy_error_limit",
        ],
    ),
];

/// Chain kinds accepted by `chain.kind`.
pub const CHAIN_KINDS: &[&str] = &[
    "uniform",
    "alternating",
    "two-segment",
    "tapered",
    "explicit",
];

/// A config that has been checked: everything a run needs, made by [`Config::resolve`] and
/// run by [`crate::run::simulate`].
pub struct Resolved {
    /// The beads and their contacts.
    pub chain: Chain,
    /// Initial velocity of every bead (0-based), m/s; displacements start at zero.
    pub velocities: Vec<f64>,
    /// The method's registry entry ([`crate::integrators::METHODS`]).
    pub method: &'static MethodEntry,
    /// Step size and tolerances the method is built with.
    pub settings: Settings,
    /// When the run ends.
    pub stop: Stop,
    /// What the observers record.
    pub observe: Observe,
}

/// Errors while reading a config: syntax (with line and column) or invalid values.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: {message}")]
    Syntax { path: String, message: String },
    #[error("{path}: {errors}")]
    Invalid { path: String, errors: ConfigErrors },
    #[error("{path}: cannot read: {message}")]
    Io { path: String, message: String },
}

impl Config {
    /// Parse TOML text, apply `KEY=VALUE` overrides, reject unknown keys. `path` names the
    /// source in messages.
    pub fn from_toml(text: &str, overrides: &[String], path: &str) -> Result<Config, LoadError> {
        let syntax = |message: String| LoadError::Syntax {
            path: path.into(),
            message,
        };
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| syntax(e.to_string()))?;
        let mut errors = Vec::new();
        for o in overrides {
            if let Err(e) = apply_override(&mut table, o) {
                errors.push(e);
            }
        }
        errors.extend(unknown_keys(&table));
        if !errors.is_empty() {
            return Err(LoadError::Invalid {
                path: path.into(),
                errors: ConfigErrors(errors),
            });
        }
        let whole = if overrides.is_empty() {
            toml::from_str(text)
        } else {
            toml::Value::Table(table.clone()).try_into()
        };
        whole.map_err(|e: toml::de::Error| {
            // A value of the wrong type: name its key, value and location.
            let overridden: Vec<&str> = overrides
                .iter()
                .filter_map(|o| o.split_once('=').map(|(k, _)| k.trim()))
                .collect();
            let errors = type_errors(&table, text, &overridden);
            if errors.is_empty() {
                let after = if overrides.is_empty() {
                    ""
                } else {
                    "after --set overrides: "
                };
                syntax(format!("{after}{e}"))
            } else {
                LoadError::Invalid {
                    path: path.into(),
                    errors: ConfigErrors(errors),
                }
            }
        })
    }

    /// Read a config file.
    pub fn load(path: &std::path::Path, overrides: &[String]) -> Result<Config, LoadError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| LoadError::Io {
            path: p.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, overrides, &p)
    }

    /// The config as TOML (the resolved config written beside results).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("config serialises")
    }

    /// Check every value and build what the run needs.
    pub fn resolve(&self) -> Result<Resolved, ConfigErrors> {
        let mut e = Vec::new();
        let chain = self.build_chain(&mut e);
        let n = chain.as_ref().map_or(self.chain.beads, |c| c.len());
        let method = integrators::find(&self.integrator.method)
            .map_err(|x| e.push(x))
            .ok();
        let ic = &self.integrator;
        check_pos(&mut e, "integrator.dt", ic.dt, "s");
        if !(ic.rtol.is_finite() && ic.rtol > 0.0 && ic.rtol < 1.0) {
            e.push(InvalidValue::new(
                "integrator.rtol",
                ic.rtol,
                "must lie in (0, 1)",
            ));
        }
        if let Some(a) = ic.atol {
            check_pos(&mut e, "integrator.atol", a, "m");
        }
        // Without a chain the velocities are checked but not built: nothing is allocated
        // for a bead count that was refused.
        let velocities = self.initial_velocities(n, chain.is_some(), &mut e);
        let st = &self.stop;
        if let Some(t) = st.end_time {
            check_pos(&mut e, "stop.end_time", t, "s");
        }
        if let Some(k) = st.peak_passed_bead {
            check_bead(&mut e, "stop.peak_passed_bead", k, n);
        }
        if st.end_time.is_none() && st.peak_passed_bead.is_none() {
            e.push(InvalidValue::new(
                "stop",
                "(neither end_time nor peak_passed_bead)",
                "set stop.end_time (s) or stop.peak_passed_bead (1..N)",
            ));
        }
        let ob = &self.observe;
        if !(ob.peak_threshold > 0.0 && ob.peak_threshold < 1.0) {
            e.push(InvalidValue::new(
                "observe.peak_threshold",
                ob.peak_threshold,
                "must lie in (0, 1) (fraction of the largest initial speed)",
            ));
        }
        for (key, list) in [
            ("observe.snapshot_beads", &ob.snapshot_beads),
            ("observe.series_beads", &ob.series_beads),
        ] {
            for &b in list {
                check_bead(&mut e, key, b, n);
            }
        }
        for &c in &ob.contacts {
            if !(1..n).contains(&c) {
                e.push(InvalidValue::new(
                    "observe.contacts",
                    c,
                    format!("contact j joins beads j and j+1: must be in 1..={}", n - 1),
                ));
            }
        }
        for &t in &ob.snapshot_times {
            if !(t.is_finite() && t >= 0.0) {
                e.push(InvalidValue::new(
                    "observe.snapshot_times",
                    t,
                    "must be finite and >= 0 (s)",
                ));
            }
        }
        if let Some(dt) = ob.series_interval {
            check_pos(&mut e, "observe.series_interval", dt, "s");
        }
        if !ob.series_beads.is_empty() && ob.series_interval.is_none() {
            e.push(InvalidValue::new(
                "observe.series_interval",
                "(missing)",
                "required with observe.series_beads (s, > 0)",
            ));
        }
        if ob.invariants_every == Some(0) {
            e.push(InvalidValue::new(
                "observe.invariants_every",
                0,
                "must be >= 1 (steps)",
            ));
        }
        check_pos(
            &mut e,
            "observe.overlap_limit",
            ob.overlap_limit,
            "fraction of the radius",
        );
        check_pos(
            &mut e,
            "observe.energy_error_limit",
            ob.energy_error_limit,
            "relative",
        );
        if let Some(c) = &chain {
            self.check_static_overlap(c, &mut e);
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
                crate::run::peak_time_limit(c, k - 1, speed)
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
        let n = c.beads;
        let explicit = c.kind == "explicit";
        if !CHAIN_KINDS.contains(&c.kind.as_str()) {
            let hint = crate::suggest::closest(&c.kind, CHAIN_KINDS)
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            e.push(InvalidValue::new(
                "chain.kind",
                format!("\"{}\"", c.kind),
                format!(
                    "unknown chain kind; {hint}valid: {}",
                    CHAIN_KINDS.join(", ")
                ),
            ));
            return None;
        }
        // With explicit lists the length is theirs; `beads` must agree when both are given.
        let n = if explicit {
            c.masses
                .as_ref()
                .or(c.radii.as_ref())
                .map_or(n, |l| l.len())
        } else {
            n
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
        check_pos(e, "chain.radius", c.radius, "m");
        check_pos(e, "chain.density", c.density, "kg/m^3");
        check_pos(e, "chain.youngs_modulus", c.youngs_modulus, "Pa");
        if !(c.poisson_ratio > -1.0 && c.poisson_ratio < 0.5) {
            e.push(InvalidValue::new(
                "chain.poisson_ratio",
                c.poisson_ratio,
                "must lie in (-1, 0.5)",
            ));
        }
        if matches!(c.kind.as_str(), "alternating" | "two-segment") {
            check_pos(e, "chain.gamma", c.gamma, "mass ratio m_light/m_heavy");
        }
        if !explicit {
            for (key, given) in [
                ("chain.masses", c.masses.is_some()),
                ("chain.radii", c.radii.is_some()),
                ("chain.youngs_moduli", c.youngs_moduli.is_some()),
                ("chain.poisson_ratios", c.poisson_ratios.is_some()),
            ] {
                if given {
                    e.push(InvalidValue::new(
                        key,
                        "(list)",
                        format!(
                            "per-bead lists need chain.kind = \"explicit\" (kind is \"{}\")",
                            c.kind
                        ),
                    ));
                }
            }
        }
        if e.len() > before {
            return None;
        }
        let mat = Material {
            youngs_modulus: c.youngs_modulus,
            poisson_ratio: c.poisson_ratio,
        };
        let b = match c.kind.as_str() {
            "uniform" => ChainBuilder::uniform(n, c.radius, c.density, mat),
            "alternating" => ChainBuilder::alternating(n, c.gamma, c.radius, c.density, mat),
            "two-segment" => {
                let k = c.interface.unwrap_or(n / 2);
                if !(1..n).contains(&k) {
                    e.push(InvalidValue::new(
                        "chain.interface",
                        k,
                        format!("beads in the first segment: 1..={}", n - 1),
                    ));
                    return None;
                }
                ChainBuilder::two_segment(n, k, c.first_segment, c.gamma, c.radius, c.density, mat)
            }
            "tapered" => {
                let q = match c.taper_ratio {
                    Some(q) if q.is_finite() && q > 0.0 => q,
                    Some(q) => {
                        e.push(InvalidValue::new(
                            "chain.taper_ratio",
                            q,
                            "must be finite and > 0 (radius of bead i+1 / bead i)",
                        ));
                        return None;
                    }
                    None => {
                        e.push(InvalidValue::new(
                            "chain.taper_ratio",
                            "(missing)",
                            "required for chain.kind = \"tapered\" (> 0)",
                        ));
                        return None;
                    }
                };
                ChainBuilder::tapered(n, q, c.radius, c.density, mat)
            }
            _ => {
                let list = |key: &str,
                            l: &Option<Vec<f64>>,
                            def: f64,
                            e: &mut Vec<InvalidValue>|
                 -> Vec<f64> {
                    match l {
                        Some(l) if l.len() == n => l.clone(),
                        Some(l) => {
                            let unit = match key {
                                "chain.masses" => ", kg",
                                "chain.radii" => ", m",
                                "chain.youngs_moduli" => ", Pa",
                                _ => "",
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
                let radii = list("chain.radii", &c.radii, c.radius, e);
                let es = list("chain.youngs_moduli", &c.youngs_moduli, c.youngs_modulus, e);
                let nus = list(
                    "chain.poisson_ratios",
                    &c.poisson_ratios,
                    c.poisson_ratio,
                    e,
                );
                let masses = match &c.masses {
                    Some(_) => list("chain.masses", &c.masses, 0.0, e),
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
        match b.build() {
            Ok(ch) => Some(ch),
            Err(ConfigErrors(list)) => {
                e.extend(list);
                None
            }
        }
    }
}

/// The largest chain a config may ask for (2e8 beads: ~40 GB). Larger counts are refused
/// before anything is allocated; the CLI also checks the memory actually available.
pub const MAX_BEADS: usize = 200_000_000;

/// The most samples `observe.series_*` may record (each a time and one velocity per bead).
pub const MAX_SERIES_SAMPLES: f64 = 1e8;

/// What each key accepts, with units: appended to type errors (a string where a number
/// belongs, a negative bead count), whose parser message says only the Rust type.
pub fn key_help(section: &str, key: &str) -> &'static str {
    match (section, key) {
        ("chain", "kind") => "a string: uniform, alternating, two-segment, tapered or explicit",
        ("chain", "beads") => "an integer >= 2 (number of beads)",
        ("chain", "gamma") => "a number > 0 (mass ratio m_light/m_heavy)",
        ("chain", "radius") => "a number > 0 (m)",
        ("chain", "density") => "a number > 0 (kg/m^3)",
        ("chain", "youngs_modulus") => "a number > 0 (Pa)",
        ("chain", "poisson_ratio") => "a number in (-1, 0.5)",
        ("chain", "contact_exponent") => "a number >= 1 (3/2 is Hertz)",
        ("chain", "precompression") => "a number >= 0 (static force, N)",
        ("chain", "left_wall" | "right_wall") => "true or false",
        ("chain", "first_segment") => "\"light\" or \"heavy\"",
        ("chain", "interface") => "an integer in 1..N-1 (beads in the first segment)",
        ("chain", "taper_ratio") => "a number > 0 (radius of bead i+1 / bead i)",
        ("chain", "masses") => "a list of numbers > 0, one per bead (kg)",
        ("chain", "radii") => "a list of numbers > 0, one per bead (m)",
        ("chain", "youngs_moduli") => "a list of numbers > 0, one per bead (Pa)",
        ("chain", "poisson_ratios") => "a list of numbers in (-1, 0.5), one per bead",
        ("initial", "striker_velocity") => "a non-zero number (m/s)",
        ("initial", "velocities") => "a list of numbers, one per bead (m/s)",
        ("integrator", "method") => "a method name (see `granchain methods`)",
        ("integrator", "dt") => "a number > 0 (s)",
        ("integrator", "rtol") => "a number in (0, 1)",
        ("integrator", "atol") => "a number > 0 (m)",
        ("stop", "end_time") => "a number > 0 (s)",
        ("stop", "peak_passed_bead") => "an integer in 1..N (bead)",
        ("observe", "peak_threshold") => {
            "a number in (0, 1) (fraction of the largest initial speed)"
        }
        ("observe", "snapshot_beads" | "series_beads") => "a list of integers in 1..N (beads)",
        ("observe", "snapshot_times") => "a list of numbers >= 0 (s)",
        ("observe", "series_interval") => "a number > 0 (s)",
        ("observe", "contacts") => "a list of integers in 1..N-1 (contact j joins beads j, j+1)",
        ("observe", "invariants_every") => "an integer >= 1 (steps)",
        ("observe", "overlap_limit") => "a number > 0 (fraction of the radius)",
        ("observe", "energy_error_limit") => "a number > 0 (relative)",
        _ => "see validation/paper-chain.toml",
    }
}

/// Line and column (1-based) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Every key whose value has the wrong type, found by deserialising each key alone, named
/// with its value, what the key accepts and where it was written (line and column in `text`,
/// or `--set` for the keys in `overridden`).
fn type_errors(table: &toml::Table, text: &str, overridden: &[&str]) -> Vec<InvalidValue> {
    type Spans = std::collections::BTreeMap<
        String,
        std::collections::BTreeMap<String, toml::Spanned<toml::Value>>,
    >;
    let spans: Option<Spans> = toml::from_str(text).ok();
    let mut out = Vec::new();
    for (sec, val) in table {
        let Some(t) = val.as_table() else { continue };
        for (k, v) in t {
            let mut one = toml::Table::new();
            let mut inner = toml::Table::new();
            inner.insert(k.clone(), v.clone());
            one.insert(sec.clone(), toml::Value::Table(inner));
            let Err(err) = toml::Value::Table(one).try_into::<Config>() else {
                continue;
            };
            let key = format!("{sec}.{k}");
            let at = if overridden.contains(&key.as_str()) {
                " (from --set)".to_string()
            } else {
                spans
                    .as_ref()
                    .and_then(|s| s.get(sec)?.get(k))
                    .map(|sp| {
                        let (l, c) = line_column(text, sp.span().start);
                        format!(" (line {l}, column {c})")
                    })
                    .unwrap_or_default()
            };
            out.push(InvalidValue::new(
                key,
                v,
                format!("{}{at}; allowed: {}", err.message(), key_help(sec, k)),
            ));
        }
    }
    out
}

fn check_pos(e: &mut Vec<InvalidValue>, key: &str, x: f64, unit: &str) {
    if !(x.is_finite() && x > 0.0) {
        e.push(InvalidValue::new(
            key,
            crate::error::num(x),
            format!("must be finite and > 0 ({unit})"),
        ));
    }
}

fn check_bead(e: &mut Vec<InvalidValue>, key: &str, b: usize, n: usize) {
    if !(1..=n).contains(&b) {
        e.push(InvalidValue::new(
            key,
            b,
            format!("beads are numbered 1..={n}"),
        ));
    }
}

/// Apply one `KEY=VALUE` override (dotted key; the value is read as TOML, or as a string).
pub fn apply_override(table: &mut toml::Table, kv: &str) -> Result<(), InvalidValue> {
    let (key, raw) = kv.split_once('=').ok_or_else(|| {
        InvalidValue::new(
            "--set",
            format!("\"{kv}\""),
            "expected KEY=VALUE, e.g. chain.gamma=0.6",
        )
    })?;
    let key = key.trim();
    let raw = raw.trim();
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap(),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() != 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(InvalidValue::new(
            "--set",
            format!("\"{kv}\""),
            "the key must be SECTION.KEY, e.g. chain.gamma",
        ));
    }
    let section = table
        .entry(parts[0].to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    match section {
        toml::Value::Table(t) => {
            t.insert(parts[1].to_string(), value);
            Ok(())
        }
        _ => Err(InvalidValue::new(
            parts[0],
            "(not a table)",
            "must be a [section]",
        )),
    }
}

/// Keys of `table` that no section knows, each with the closest known key suggested.
pub fn unknown_keys(table: &toml::Table) -> Vec<InvalidValue> {
    let sections: Vec<&str> = KNOWN_KEYS.iter().map(|(s, _)| *s).collect();
    let mut out = Vec::new();
    for (sec, val) in table {
        let Some((_, keys)) = KNOWN_KEYS.iter().find(|(s, _)| s == sec) else {
            let hint = crate::suggest::closest(sec, &sections)
                .map(|s| format!("did you mean [{s}]? "))
                .unwrap_or_default();
            out.push(InvalidValue::new(
                format!("[{sec}]"),
                "(section)",
                format!("unknown section; {hint}valid: {}", sections.join(", ")),
            ));
            continue;
        };
        let toml::Value::Table(t) = val else {
            out.push(InvalidValue::new(
                sec.as_str(),
                val,
                "must be a [section] of keys",
            ));
            continue;
        };
        for k in t.keys() {
            if !keys.contains(&k.as_str()) {
                let hint = crate::suggest::closest(k, keys)
                    .map(|s| format!("did you mean `{sec}.{s}`? "))
                    .unwrap_or_default();
                out.push(InvalidValue::new(
                    format!("{sec}.{k}"),
                    t[k].clone(),
                    format!(
                        "unknown key; {hint}valid keys of [{sec}]: {}",
                        keys.join(", ")
                    ),
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every key the defaults serialise is listed in KNOWN_KEYS, and vice versa modulo the
    /// optional keys, so the unknown-key check cannot drift from the structs.
    #[test]
    fn known_keys_match_structs() {
        let t: toml::Table = toml::to_string(&Config::default())
            .unwrap()
            .parse()
            .unwrap();
        for (sec, v) in &t {
            let keys = KNOWN_KEYS.iter().find(|(s, _)| s == sec).unwrap().1;
            for k in v.as_table().unwrap().keys() {
                assert!(
                    keys.contains(&k.as_str()),
                    "{sec}.{k} missing from KNOWN_KEYS"
                );
            }
        }
        for (sec, keys) in KNOWN_KEYS {
            for k in *keys {
                // Each listed key must be accepted by serde (deny_unknown_fields would reject).
                let text = format!("[{sec}]\n{k} = {}\n", sample_value(sec, k));
                let r: Result<Config, _> = toml::from_str(&text);
                assert!(r.is_ok(), "{sec}.{k}: {:?}", r.err());
            }
        }
    }

    fn sample_value(sec: &str, k: &str) -> &'static str {
        match (sec, k) {
            ("chain", "kind") | ("integrator", "method") => "\"uniform\"",
            ("chain", "first_segment") => "\"heavy\"",
            ("chain", "left_wall" | "right_wall") => "true",
            ("chain", "beads" | "interface")
            | ("stop", "peak_passed_bead")
            | ("observe", "invariants_every") => "3",
            ("chain", "masses" | "radii" | "youngs_moduli" | "poisson_ratios")
            | ("initial", "velocities")
            | ("observe", "snapshot_times") => "[1.0]",
            ("observe", "snapshot_beads" | "series_beads" | "contacts") => "[1]",
            _ => "0.5",
        }
    }
}
