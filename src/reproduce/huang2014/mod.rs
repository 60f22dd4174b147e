//! Huang De-Cai, Chen Wei-Zhong, Yang An-Na, Sun Min, Hu Feng-Lan, Zhao Min, "Simulation
//! study on the propagation of solitary waves in a one-dimensional composite granular chain",
//! Acta Physica Sinica 63, 154502 (2014), DOI 10.7498/aps.63.154502.
//!
//! The paper's chain: alternating heavy (odd) and light (even) steel beads, mass ratio gamma,
//! struck at bead 1 with 1 m/s, velocity Verlet at dt = 1e-8 s. The reproduction runs one
//! chain per gamma in parallel, redraws Figs. 2-6, writes the data behind each figure as CSV,
//! tests every claim of the paper with a stated measure and criterion, and checks its own
//! choices (chain length, stopping point, time step) by rerunning a few gammas.
//!
//! - [`setup`]: the plan, the chains and jobs it makes, and what each run leaves behind;
//! - [`measures`]: amplitudes, arrival times, pulse speed, width and scattering from the runs;
//! - [`claims`]: each claim of the paper tested with a measure and a criterion;
//! - [`figures`]: Figs. 2-6 and the CSV data behind them;
//! - [`report`]: the self-checks, the run table and `report.md`;
//! - [`beyond`]: the report's section "Beyond the paper's grid", from committed located data.
//!
//! Definitions (also written into the report; see docs/definitions.md):
//! - amplitude at bead j: the first velocity peak of bead j above 1e-3 m/s (the leading
//!   pulse; `observe::peaks`), interpolated inside the step;
//! - arrival time at bead j (`time` in `fig6_travel_time.csv`): the time of that peak;
//! - `largest_peak_time`: the time of bead j's largest velocity maximum over the whole run;
//! - pulse speed across pair (j, j+1): v_SW = 2R / (t_{j+1} - t_j) (paper eq. 2).

pub mod beyond;
pub mod claims;
pub mod figures;
pub mod measures;
pub mod report;
pub mod setup;

pub use measures::{analyse, Analysis};
pub use setup::{run_all, Kind, Plan, RunResult};

use super::{Claim, Paper, ReproduceError, ReproduceOptions, Reproduced};
use crate::config::Config;
use crate::progress::Progress;
use std::path::Path;

/// The registry entry.
pub const PAPER: Paper = Paper {
    name: "huang2014",
    title: "Simulation study on the propagation of solitary waves in a one-dimensional composite granular chain",
    citation: "Huang D.-C. et al., Acta Phys. Sin. 63, 154502 (2014), DOI 10.7498/aps.63.154502",
    run,
};

/// Run `plan` on `threads` threads and write the report into `dir`; returns the claims and
/// the names of the files written.
pub fn reproduce(
    plan: &Plan,
    dir: &Path,
    threads: Option<usize>,
    progress: &dyn Progress,
) -> Result<(Vec<Claim>, Vec<String>), ReproduceError> {
    let results = run_all(plan, threads, progress)?;
    let a = analyse(plan, &results);
    let files = report::write_report(&a, &results, dir)?;
    Ok((a.claims.clone(), files))
}

/// The full reproduction ([`Plan::paper`]) with the options' method settings.
fn run(opts: &ReproduceOptions, progress: &dyn Progress) -> Result<Reproduced, ReproduceError> {
    let base = opts.base_config(Config::default())?;
    let plan = Plan::paper(base);
    let (claims, files) = reproduce(&plan, &opts.out, opts.jobs, progress)?;
    Ok(Reproduced { claims, files })
}
