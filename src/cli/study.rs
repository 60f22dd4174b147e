//! `granchain study`: the work-precision study of a config.

use super::failure::Failure;
use super::progress::Bar;
use super::run::{load_config, MethodArgs};
use crate::integrators::find;
use crate::study::observables::Observable;
use crate::study::{methods_from, study, write, StudyOptions};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// The observable flag's values: the library's [`Observable`] (its variants, undocumented
/// here so that `--help` lists the bare names).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObservableArg {
    Arrival,
    Peak,
    State,
    Energy,
}

impl From<ObservableArg> for Observable {
    fn from(o: ObservableArg) -> Self {
        match o {
            ObservableArg::Arrival => Observable::Arrival,
            ObservableArg::Peak => Observable::Peak,
            ObservableArg::State => Observable::State,
            ObservableArg::Energy => Observable::Energy,
        }
    }
}

/// `granchain study` options.
#[derive(Args)]
pub struct StudyArgs {
    /// Run configuration (TOML); the chain, initial state, stop and the baseline setting.
    pub config: PathBuf,
    /// Output directory [default: out/study-<config file stem>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override any config key (repeatable; VALUE is TOML).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Methods to study, comma-separated [default: every registered method].
    #[arg(long, value_name = "A,B,...")]
    pub methods: Option<String>,
    /// Beads (1-based, comma-separated) whose arrival and peak are measured [default: the stop bead].
    #[arg(long, value_name = "I,J,...", value_delimiter = ',')]
    pub beads: Vec<usize>,
    /// The observable that ends each method's refinement and ranks the winners.
    #[arg(long, value_enum, default_value = "arrival")]
    pub observable: ObservableArg,
    /// Reference method (refined by dt, or by rtol if adaptive).
    #[arg(long, value_name = "NAME", default_value = "rk4")]
    pub reference: String,
    /// Requested uncertainty of the reference (relative, arrival/peak/state).
    #[arg(long, value_name = "TOL", default_value_t = 3e-12)]
    pub ref_tol: f64,
    /// First level of the reference: dt (s) or rtol [default: 0.004/omega_max, or 1e-9].
    #[arg(long, value_name = "X")]
    pub ref_start: Option<f64>,
    /// Most levels of the reference.
    #[arg(long, default_value_t = 8)]
    pub ref_levels: usize,
    /// Most force evaluations of one run (sweep and reference levels).
    #[arg(long, value_name = "N", default_value_t = 1e7)]
    pub max_evals: f64,
    /// Most settings per method (rtol from 1e-3 to 1e-14 by sqrt 10 is 23 settings).
    #[arg(long, default_value_t = 24)]
    pub max_points: usize,
    /// Largest dt of the sweep, s [default: 0.25/omega_max].
    #[arg(long, value_name = "SECONDS")]
    pub dt_start: Option<f64>,
    /// Loosest rtol of the sweep.
    #[arg(long, default_value_t = 1e-3)]
    pub rtol_start: f64,
    /// Tightest rtol of the sweep.
    #[arg(long, default_value_t = 1e-14)]
    pub rtol_min: f64,
    /// Accuracy targets for the winners table (relative error in the observable).
    #[arg(long, value_delimiter = ',', default_value = "1e-4,1e-6,1e-8,1e-10")]
    pub targets: Vec<f64>,
    /// Rerun each winner and the baseline this many times, one at a time, and keep the least CPU time.
    #[arg(long, default_value_t = 0)]
    pub repeat: usize,
}

/// `granchain study`.
pub fn cmd_study(a: StudyArgs) -> Result<(), Failure> {
    let config = load_config(&a.config, &a.set, &MethodArgs::default())?;
    let path = a.config.display().to_string();
    let r = config
        .resolve()
        .map_err(|e| Failure::input(format!("{path}: {e}")))?;
    let stem = a
        .config
        .file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .to_string();
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("study-{stem}")));
    let reference = find(&a.reference).map_err(Failure::input)?;
    let methods = methods_from(a.methods.as_deref()).map_err(Failure::input)?;
    let observable: Observable = a.observable.into();
    let opts = StudyOptions {
        methods,
        beads: a.beads.clone(),
        observable,
        reference,
        ref_tol: a.ref_tol,
        ref_start: a.ref_start,
        ref_levels: a.ref_levels,
        max_evals: a.max_evals,
        max_points: a.max_points,
        dt_start: a.dt_start,
        rtol_start: a.rtol_start,
        rtol_min: a.rtol_min,
        targets: a.targets.clone(),
        repeat: a.repeat,
    };
    let log = |line: &str| eprintln!("{line}");
    let res = study(&r, &opts, &stem, &Bar::new(), &log).map_err(Failure::run)?;
    let fig = write::diagram(
        "work_precision",
        &stem,
        &res.rows,
        &res.reference,
        observable,
    );
    let names = write::write_all(&out, &res.markdown, &res.rows, &res.reference, &fig)
        .map_err(Failure::run)?;
    for w in &res.winners {
        match &w.best {
            Some(c) => println!(
                "{:.0e}: {} at {} ({:.3e} force evaluations, {:.3e} CPU s); baseline/winner: {:.3} in evals, {:.3} in CPU",
                w.target, c.method, c.knob.label(), c.evals, c.cpu, w.factor_evals, w.factor_cpu
            ),
            None => println!("{:.0e}: no method reaches it", w.target),
        }
    }
    println!(
        "study took {:.1} s; wrote {} to {}",
        res.seconds,
        names.join(", "),
        out.display()
    );
    Ok(())
}
