//! The command line: clap types, one `cmd_*` per command, terminal printing, progress bars
//! and the mapping of library errors to exit codes (0 success, 1 a run failed, 2 bad input,
//! 130 Ctrl-C). Nothing outside `src/cli/` (and `src/main.rs`) uses this module or clap: the
//! library underneath takes plain option structs and returns typed errors
//! (tests/cli_layering.rs checks this).

// The doc comments of the clap types are the --help text, where `<NAME>` is the placeholder a
// user sees; rustdoc would read it as an unclosed HTML tag.
#![allow(rustdoc::invalid_html_tags)]

pub mod advise;
pub mod export;
pub mod failure;
pub mod methods;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod study;
pub mod sweep;
pub mod validate;
pub mod verify;

use clap::{Parser, Subcommand};

pub use failure::{interrupted, Failure};
pub use methods::methods_table;
pub use progress::progress_bar;
pub use run::{load_config, run_report, MethodArgs, RunArgs};

// The whole command line. (No doc comment: clap would print it in `--help`.)
#[allow(missing_docs)]
#[derive(Parser)]
#[command(
    name = "granchain",
    version,
    about = "A validated numerical-methods testbed for 1-D Hertzian granular chains"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

// The commands, each documented by its `--help` line.
#[allow(missing_docs)]
#[derive(Subcommand)]
pub enum Command {
    /// Run one chain from a TOML config and write summary.json, peaks.csv and friends.
    Run(RunArgs),
    /// List every integration method with its properties.
    Methods,
    /// Run the validation suite (validation/cases) and write reports/validation.{md,json}.
    Validate(validate::ValidateArgs),
    /// Rerun a paper's simulations, redraw its figures and test its claims (e.g. huang2014).
    Reproduce(reproduce::ReproduceArgs),
    /// Parameter sweeps: plan, run in parallel, collect, or submit to SLURM.
    Sweep(sweep::SweepArgs),
    /// Plots from collected results (e.g. `report sweep DIR --x chain.gamma --y OBS`).
    Report(report::ReportArgs),
    /// Work-precision study: every method over dt or rtol against a converged reference.
    Study(study::StudyArgs),
    /// Recommend the cheapest method and setting that meet a tolerance (pilot runs).
    Advise(advise::AdviseArgs),
    /// Write a runnable input for another engine (LAMMPS) that computes a config's chain.
    Export(export::ExportArgs),
    /// Check another engine's run (a LAMMPS dump) against granchain and the theory.
    Verify(verify::VerifyArgs),
}

/// Run one parsed command line.
pub fn main_with(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run(a) => run::cmd_run(a),
        Command::Validate(a) => validate::cmd_validate(a),
        Command::Methods => {
            say(&methods_table());
            Ok(())
        }
        Command::Reproduce(a) => reproduce::command(a),
        Command::Sweep(a) => sweep::command(a),
        Command::Report(a) => report::command(a),
        Command::Study(a) => study::cmd_study(a),
        Command::Advise(a) => advise::cmd_advise(a),
        Command::Export(a) => export::command(a),
        Command::Verify(a) => verify::command(a),
    }
}

/// Print to stdout. A closed stdout (`granchain methods | head -1`, a full disk) is not an
/// error of the run: results go to files, so the text is dropped instead of panicking the way
/// `print!` does.
pub fn say(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}
