//! granchain: a validated numerical-methods testbed for one-dimensional granular chains of
//! elastic beads with Hertzian contact (`F = k_n delta^{3/2}`).
//!
//! # Running a chain from Rust
//!
//! A run is a [`config::Config`]: [`Config::default`](config::Config::default) is the chain
//! of Huang et al. (Acta Phys. Sin. 63, 154502, 2014), and
//! [`Config::from_toml`](config::Config::from_toml) reads the TOML of the command line's
//! config files, with `KEY=VALUE` overrides as `--set` takes them.
//! [`Config::resolve`](config::Config::resolve) checks every value into a
//! [`config::Resolved`], [`run::simulate`] runs it, and the [`run::RunOutput`] holds what the
//! observers recorded: the first and largest velocity peak of every bead
//! ([`observe::peaks::Peaks`]), contact histories, energy and momentum errors, cost counters.
//!
//! ```
//! use granchain::config::Config;
//! use granchain::run::simulate;
//! // The paper's chain, shortened to 40 beads and stopped once the pulse has passed bead 20.
//! let set = ["chain.beads=40", "stop.peak_passed_bead=20", "integrator.dt=1e-7"];
//! let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
//! let config = Config::from_toml("", &set, "example")?;
//! let out = simulate(&config.resolve()?, None)?;
//! let arrival = out.peaks.first(19).expect("the pulse reached bead 20"); // beads from 0
//! assert!(arrival.time > 0.0 && arrival.velocity > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The programs in `examples/` go further, each checking its own result
//! (`cargo run --release --example NAME`): `paper_chain` reads the peaks of the paper chain,
//! `two_methods_vs_theory` compares two methods with the exact two-body collision
//! ([`theory::two_body`]), and `tapered_sweep` sweeps the taper of a tapered chain.
//!
//! # Layout
//!
//! The problem ([`chain`]: forces, energy, Jacobian) is separate from the methods
//! ([`integrators`], one file each behind one trait, listed in [`integrators::METHODS`]), and
//! the observers ([`observe`]) see every method the same way. [`run`] is the one driver loop;
//! [`config`] reads and validates TOML; [`measure`] turns a finished run into numbers;
//! [`theory`] holds the closed-form results runs are
//! checked against. The model, the definitions of the measured quantities and the numerics
//! of each method are described in `docs/`.

#![warn(missing_docs)]

pub mod chain;
pub mod cli;
pub mod config;
pub mod error;
pub mod export;
pub mod integrators;
pub mod jobs;
pub mod kernels;
pub mod layout;
pub mod measure;
pub mod numerics;
pub mod observe;
pub mod output;
pub mod preflight;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod simd;
pub mod stability;
pub mod state;
pub mod study;
pub mod suggest;
pub mod sweep;
pub mod tasks;
pub mod theory;
pub mod validation;
pub mod verify;
