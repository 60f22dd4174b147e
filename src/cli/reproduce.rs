//! `granchain reproduce PAPER`: the paper reproductions.
//!
//! The reproduction still declares its own flags (`crate::reproduce::ReproduceArgs`) and
//! prints its summary; this file is where they move when the reproduction becomes a plain
//! library call.

use super::failure::Failure;

pub use crate::reproduce::ReproduceArgs;

/// The `reproduce` subcommand.
pub fn command(a: ReproduceArgs) -> Result<(), Failure> {
    crate::reproduce::command(a)
}
