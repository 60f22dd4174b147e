//! Run configuration in TOML: plain structs with defaults (the paper's chain), validated once.
//!
//! Every key is declared once, in [`keys::KEYS`], with its type, default, unit, what it
//! accepts and how it is checked; the loader, the `--set` path ([`Config::set`]), the
//! unknown-key suggestions, the type-error help and the validation all read that table.
//! `validation/paper-chain.toml` is the commented example. The chain's shape is a tagged enum
//! ([`ChainKind`]): a key the chosen kind does not use is refused, naming the kind and the keys
//! it uses.
//!
//! - [`keys`]: the declarations and the help drawn from them;
//! - [`chain`]: the chain kinds;
//! - [`load`]: TOML text and `KEY=VALUE` overrides to a [`Config`], with type errors located;
//! - [`resolve`]: checking every value and building what a run needs ([`Resolved`]).

pub mod chain;
mod dissipation;
pub mod keys;
pub mod load;
pub mod resolve;

pub use chain::{ChainKind, CHAIN_KINDS};
pub use keys::{key_help, Key, KEYS, SECTIONS};
pub use load::{apply_override, unknown_keys, LoadError};
pub use resolve::{Resolved, Stop, MAX_BEADS, MAX_END_TIME, MAX_SERIES_SAMPLES};

use crate::chain::Segment;

/// A whole run: the chain, its initial velocities, the method, when to stop and what to record.
///
/// [`Config::default`] is the paper's chain (Huang et al. 2014), built from the defaults
/// declared in [`KEYS`]; [`Config::from_toml`] and [`Config::load`] read the TOML of the
/// command line's config files (`KEY=VALUE` overrides as with `--set`), [`Config::set`] sets
/// one key. [`Config::resolve`] checks every value and returns the [`Resolved`] run that
/// [`crate::run::simulate`] executes.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// `[chain]`: the beads and their contacts.
    pub chain: ChainConfig,
    /// `[initial]`: initial velocities.
    pub initial: InitialConfig,
    /// `[integrator]`: the method and its settings.
    pub integrator: IntegratorConfig,
    /// `[stop]`: when the run ends.
    pub stop: StopConfig,
    /// `[observe]`: what is recorded besides peaks and invariants.
    pub observe: ObserveConfig,
}

/// `[chain]`: the beads and their contacts. The keys' units, ranges and defaults are declared
/// in [`KEYS`]; the shape (and the keys only some shapes use) is [`ChainKind`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChainConfig {
    /// The shape of the chain, with the settings only that shape uses (`chain.kind`).
    pub kind: ChainKind,
    /// Number of beads N (`chain.beads`).
    pub beads: usize,
    /// Bead radius R, m (`chain.radius`; bead 1 of a tapered chain).
    pub radius: f64,
    /// Density of the heavy beads, kg/m^3 (`chain.density`).
    pub density: f64,
    /// Young's modulus E, Pa (`chain.youngs_modulus`).
    pub youngs_modulus: f64,
    /// Poisson ratio nu (`chain.poisson_ratio`).
    pub poisson_ratio: f64,
    /// Exponent n of the contact law F = k delta^n (`chain.contact_exponent`).
    pub contact_exponent: f64,
    /// Static precompression force F0, N (`chain.precompression`).
    pub precompression: f64,
    /// Rigid wall left of bead 1 (`chain.left_wall`).
    pub left_wall: bool,
    /// Rigid wall right of bead N (`chain.right_wall`).
    pub right_wall: bool,
    /// Damped contacts (`chain.dissipation` and its keys; all absent: elastic).
    pub dissipation: DissipationConfig,
}

/// The damping keys of `[chain]` (docs/dissipation.md). Every one is optional and left out
/// of `config.toml` and `summary.json` when absent, so an elastic config reads and writes
/// exactly as before.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DissipationConfig {
    /// `"none"`, `"viscoelastic"` or `"dashpot"` (`chain.dissipation`).
    pub model: Option<String>,
    /// Dissipative constant A of viscoelastic Hertz, s (`chain.dissipative_constant`).
    pub dissipative_constant: Option<f64>,
    /// The viscous constants `[eta1, eta2]`, Pa s, that give A (`chain.viscous_constants`).
    pub viscous_constants: Option<Vec<f64>>,
    /// Dashpot coefficient c, N s/m (`chain.dashpot_coefficient`).
    pub dashpot_coefficient: Option<f64>,
    /// One coefficient per contact, A (s) or c (N s/m), explicit chains
    /// (`chain.damping_coefficients`).
    pub damping_coefficients: Option<Vec<f64>>,
    /// `"force"` (clipped at zero, default) or `"overlap"` (`chain.contact_end`).
    pub contact_end: Option<String>,
}

/// `[initial]`: initial velocities (displacements start at zero).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialConfig {
    /// Velocity of bead 1, m/s, all others at rest (`initial.striker_velocity`).
    pub striker_velocity: f64,
    /// Velocity of every bead, m/s (`initial.velocities`; overrides `striker_velocity`).
    pub velocities: Option<Vec<f64>>,
}

/// `[integrator]`: the method and its settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratorConfig {
    /// Method name, see `granchain methods` (`integrator.method`).
    pub method: String,
    /// Time step, s (`integrator.dt`).
    pub dt: f64,
    /// Relative tolerance of adaptive methods (`integrator.rtol`).
    pub rtol: f64,
    /// Absolute tolerance on displacements, m (`integrator.atol`; default from rtol).
    pub atol: Option<f64>,
}

impl IntegratorConfig {
    /// Replace the settings that are given (the command line's `--method`, `--dt`, `--rtol`,
    /// `--atol`, or a reproduction's method options) and keep the others. The values are
    /// checked by [`Config::resolve`], and named there, exactly as the same keys in a file.
    pub fn override_with(
        &mut self,
        method: Option<&str>,
        dt: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) {
        if let Some(m) = method {
            self.method = m.to_string();
        }
        if let Some(x) = dt {
            self.dt = x;
        }
        if let Some(x) = rtol {
            self.rtol = x;
        }
        if let Some(x) = atol {
            self.atol = Some(x);
        }
    }
}

/// `[stop]`: when the run ends.
#[derive(Debug, Clone, PartialEq)]
pub struct StopConfig {
    /// End time, s (`stop.end_time`).
    pub end_time: Option<f64>,
    /// Stop once the leading peak has passed this bead, 1..N (`stop.peak_passed_bead`). 200
    /// when the whole `[stop]` section is absent; a `[stop]` section that gives only
    /// `end_time` means "stop at that time", so a short chain needs no dummy bead.
    pub peak_passed_bead: Option<usize>,
}

/// `[observe]`: what is recorded besides peaks and invariants.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserveConfig {
    /// Peak threshold, fraction of the largest initial speed (`observe.peak_threshold`).
    pub peak_threshold: f64,
    /// Snapshot the chain when the leading peak reaches these beads (`observe.snapshot_beads`).
    pub snapshot_beads: Vec<usize>,
    /// Snapshot the chain at these times, s (`observe.snapshot_times`).
    pub snapshot_times: Vec<f64>,
    /// Record the velocity of these beads (`observe.series_beads`).
    pub series_beads: Vec<usize>,
    /// Sampling interval of the series, s (`observe.series_interval`).
    pub series_interval: Option<f64>,
    /// Follow these contacts (`observe.contacts`; contact j joins beads j and j+1).
    pub contacts: Vec<usize>,
    /// Sample energy and momentum every this many steps (`observe.invariants_every`).
    pub invariants_every: Option<u64>,
    /// Stop when an overlap exceeds this fraction of the radius (`observe.overlap_limit`).
    pub overlap_limit: f64,
    /// Stop when the relative energy error exceeds this (`observe.energy_error_limit`).
    pub energy_error_limit: f64,
}

impl Default for Config {
    fn default() -> Self {
        let mut c = Config::blank();
        keys::apply_defaults(&mut c);
        c
    }
}

impl Config {
    /// Every field zero or empty: the canvas the declared defaults are applied to.
    pub(crate) fn blank() -> Config {
        Config {
            chain: ChainConfig {
                kind: ChainKind::Uniform,
                beads: 0,
                radius: 0.0,
                density: 0.0,
                youngs_modulus: 0.0,
                poisson_ratio: 0.0,
                contact_exponent: 0.0,
                precompression: 0.0,
                left_wall: false,
                right_wall: false,
                dissipation: DissipationConfig::default(),
            },
            initial: InitialConfig {
                striker_velocity: 0.0,
                velocities: None,
            },
            integrator: IntegratorConfig {
                method: String::new(),
                dt: 0.0,
                rtol: 0.0,
                atol: None,
            },
            stop: StopConfig {
                end_time: None,
                peak_passed_bead: None,
            },
            observe: ObserveConfig {
                peak_threshold: 0.0,
                snapshot_beads: vec![],
                snapshot_times: vec![],
                series_beads: vec![],
                series_interval: None,
                contacts: vec![],
                invariants_every: None,
                overlap_limit: 0.0,
                energy_error_limit: 0.0,
            },
        }
    }
}

impl ChainConfig {
    /// The mass ratio gamma of an alternating or two-segment chain (`None` for other kinds).
    pub fn gamma(&self) -> Option<f64> {
        self.kind.gamma()
    }

    /// The segment kind of a two-segment chain's first beads (`None` for other kinds).
    pub fn first_segment(&self) -> Option<Segment> {
        match self.kind {
            ChainKind::TwoSegment { first_segment, .. } => Some(first_segment),
            _ => None,
        }
    }
}

impl Config {
    /// The config as TOML (the resolved config written beside results).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("config serialises")
    }
}
