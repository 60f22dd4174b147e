//! Inputs for other simulation engines that compute the same chain as a granchain config.
//!
//! [`lammps`] writes a commented, runnable LAMMPS input: the beads on the x axis, their
//! masses, radii and initial velocities, the elastic Hertz (or linear) normal force with no
//! damping and no tangential force, velocity Verlet at the config's time step, and a dump in
//! the format [`crate::verify`] reads back. What the engine cannot express in that input is
//! refused with an [`ExportError`] naming the config key, rather than exported approximately.

pub mod lammps;

use crate::config::{ChainKind, Config};
use crate::error::ConfigErrors;
use std::path::PathBuf;

/// How atom types are assigned in an exported input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AtomTypes {
    /// Every bead one type, one `pair_coeff * *` line (the setting that matches granchain).
    One,
    /// One type per distinct bead mass, with a `pair_coeff` line for every pair of types
    /// (diagonal and mixed), so every contact is told its law.
    ByMass,
    /// One type per distinct bead mass with only the diagonal `pair_coeff I I` lines: the
    /// common setup whose mixed contacts some engine versions do not treat as Hertz. Written
    /// only to check an engine for that pitfall; the input says so in a comment.
    ByMassDiagonalOnly,
}

/// What to write besides the chain itself.
#[derive(Debug, Clone)]
pub struct ExportOptions {
    /// Write a dump frame every this many steps.
    pub dump_every: u64,
    /// Atom types (see [`AtomTypes`]).
    pub atom_types: AtomTypes,
    /// Name of the dump file the input writes (in the directory the engine runs in).
    pub dump_file: String,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            dump_every: 100,
            atom_types: AtomTypes::One,
            dump_file: DUMP_FILE.into(),
        }
    }
}

/// The dump file an exported input writes.
pub const DUMP_FILE: &str = "dump.granchain";

/// The input file an export writes.
pub const INPUT_FILE: &str = "in.granchain";

/// Why a config could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The config itself is invalid.
    #[error("{0}")]
    Config(#[from] ConfigErrors),
    /// The config asks for something the engine's input cannot express.
    #[error("{key} = {value}: {engine} cannot express this: {why}")]
    Unsupported {
        /// The engine.
        engine: &'static str,
        /// Config key.
        key: String,
        /// Its value.
        value: String,
        /// Why, and what would be needed.
        why: String,
    },
    /// An export option is out of range.
    #[error("{key} = {value}: {allowed}")]
    Option {
        /// Option name.
        key: &'static str,
        /// Its value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The run that fixes the end time failed.
    #[error("the granchain run that sets the end time failed: {0}")]
    Run(#[from] crate::error::RunError),
    /// Writing the files failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
}

/// What an export wrote or would write.
#[derive(Debug, Clone)]
pub struct Exported {
    /// The input text.
    pub input: String,
    /// Number of steps the input runs.
    pub steps: u64,
    /// The time step, s.
    pub dt: f64,
    /// Dump interval, steps.
    pub dump_every: u64,
}

/// Checks common to every engine: the parts of a config no exported input expresses.
pub(crate) fn refuse_common(config: &Config, engine: &'static str) -> Result<(), ExportError> {
    let c = &config.chain;
    let unsupported = |key: &str, value: String, why: &str| ExportError::Unsupported {
        engine,
        key: key.into(),
        value,
        why: why.into(),
    };
    if c.left_wall || c.right_wall {
        let key = if c.left_wall {
            "chain.left_wall"
        } else {
            "chain.right_wall"
        };
        return Err(unsupported(
            key,
            "true".into(),
            "granchain's wall is a Hertz flat of the bead's own material; the exported input has \
             no wall yet (a fixed wall with the same law would be needed), so walls are not exported",
        ));
    }
    if let ChainKind::Explicit {
        youngs_moduli,
        poisson_ratios,
        ..
    } = &c.kind
    {
        let varies =
            |l: &Option<Vec<f64>>| l.as_ref().is_some_and(|l| l.iter().any(|&x| x != l[0]));
        if varies(youngs_moduli) || varies(poisson_ratios) {
            return Err(unsupported(
                if varies(youngs_moduli) {
                    "chain.youngs_moduli"
                } else {
                    "chain.poisson_ratios"
                },
                "(list)".into(),
                "beads of different materials need one atom type per material and the engine's \
                 own mixing rule for unlike contacts, which is not granchain's; use one material",
            ));
        }
    }
    if config.integrator.method != "velocity-verlet" {
        return Err(unsupported(
            "integrator.method",
            format!("\"{}\"", config.integrator.method),
            "the engine integrates with velocity Verlet (fix nve/sphere); export a config with \
             method = \"velocity-verlet\" so that the two runs can be compared step for step",
        ));
    }
    Ok(())
}
