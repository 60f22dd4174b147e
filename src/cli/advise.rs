//! `granchain advise`: the cheapest method and setting that meet a tolerance.

use super::failure::Failure;
use super::progress::Bar;
use super::run::{load_config, MethodArgs};
use super::study::ObservableArg;
use crate::integrators::find;
use crate::study::advise::{advise, report, AdviseOptions};
use crate::study::methods_from;
use clap::Args;
use std::path::PathBuf;

/// `granchain advise` options.
#[derive(Args)]
pub struct AdviseArgs {
    /// Run configuration (TOML); the stop bead sets the full run.
    pub config: PathBuf,
    /// Tolerance: relative error in the observable.
    #[arg(long)]
    pub tol: f64,
    // The observable whose relative error must meet `--tol`.
    #[allow(missing_docs)]
    #[arg(long, value_enum, default_value = "arrival")]
    pub observable: ObservableArg,
    /// Print the recommendation as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Time available for the full run, CPU seconds.
    #[arg(long, value_name = "SECONDS")]
    pub budget: Option<f64>,
    /// Override any config key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Methods to consider, comma-separated [default: all].
    #[arg(long, value_name = "A,B,...")]
    pub methods: Option<String>,
    /// Reference method of the pilots.
    #[arg(long, default_value = "rk4")]
    pub reference: String,
    /// Most force evaluations of one pilot run (a method that needs more extrapolates further).
    #[arg(long, default_value_t = 3e5)]
    pub pilot_max_evals: f64,
}

/// `granchain advise`.
pub fn cmd_advise(a: AdviseArgs) -> Result<(), Failure> {
    let config = load_config(&a.config, &a.set, &MethodArgs::default())?;
    let path = a.config.display().to_string();
    let r = config
        .resolve()
        .map_err(|e| Failure::input(format!("{path}: {e}")))?;
    let methods = methods_from(a.methods.as_deref()).map_err(Failure::input)?;
    let rm = find(&a.reference).map_err(Failure::input)?;
    let clock = std::time::Instant::now();
    let opts = AdviseOptions {
        tol: a.tol,
        observable: a.observable.into(),
        budget: a.budget,
        methods,
        reference: rm,
        pilot_max_evals: a.pilot_max_evals,
    };
    let adv = advise(&r, &opts, &Bar::new()).map_err(|e| Failure::run(format!("{path}: {e}")))?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string(&adv).expect("advice serialises")
        );
    } else {
        print!("{}", report(&adv));
        println!("advise took {:.1} s wall", clock.elapsed().as_secs_f64());
    }
    Ok(())
}
