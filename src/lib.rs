//! granchain: a validated numerical-methods testbed for one-dimensional granular chains of
//! elastic beads with Hertzian contact.
//!
//! The problem ([`chain`]: forces, energy, Jacobian) is separate from the methods
//! ([`integrators`], one file each behind one trait), and the observers ([`observe`]) see every
//! method the same way. [`run`] is the one driver loop; [`config`] reads and validates TOML.
//!
//! ```
//! use granchain::config::Config;
//! let mut cfg = Config::default();            // the paper's chain, gamma = 0.5
//! cfg.chain.beads = 40;
//! cfg.stop.peak_passed_bead = Some(20);
//! cfg.integrator.dt = 1e-7;
//! let r = cfg.resolve().unwrap();
//! let mut m = (r.method.make)(&r.settings);
//! let s0 = granchain::state::State::at_rest_with_velocities(&r.chain, r.velocities.clone());
//! let out = granchain::run::run(&r.chain, s0, m.as_mut(), r.stop, &r.observe, None).unwrap();
//! assert!(out.peaks.first(19).is_some());
//! ```

pub mod chain;
pub mod cli;
pub mod config;
pub mod error;
pub mod integrators;
pub mod kernels;
pub mod observe;
pub mod output;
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
