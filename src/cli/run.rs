//! `granchain run`: one chain from a TOML config, results written to a directory.

use super::failure::Failure;
use super::progress::progress_bar;
use super::say;
use crate::config::Config;
use crate::integrators::embedded::MIN_RTOL;
use crate::output;
use crate::preflight;
use crate::run;
use clap::Args;
use std::path::PathBuf;

/// Options that override the integrator settings of a config.
#[derive(Args, Clone, Default)]
pub struct MethodArgs {
    /// Integration method (see `granchain methods`); overrides integrator.method.
    #[arg(long, value_name = "NAME")]
    pub method: Option<String>,
    /// Time step in seconds (fixed-step methods); overrides integrator.dt.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Relative tolerance (adaptive methods, dimensionless); overrides integrator.rtol.
    #[arg(long, value_name = "RTOL", allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance on displacements in metres (adaptive methods); overrides integrator.atol.
    #[arg(long, value_name = "METRES", allow_hyphen_values = true)]
    pub atol: Option<f64>,
}

impl MethodArgs {
    /// Set the typed integrator fields of `config` from the flags given. Values are checked
    /// (and named in messages) by [`Config::resolve`], exactly as the same keys in a file.
    pub fn apply(&self, config: &mut Config) {
        config
            .integrator
            .override_with(self.method.as_deref(), self.dt, self.rtol, self.atol);
    }
}

/// `granchain run` options.
#[derive(Args)]
pub struct RunArgs {
    /// Run configuration (TOML); see validation/paper-chain.toml for every key with units.
    pub config: PathBuf,
    /// Output directory [default: out/<config file stem>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override any config key, e.g. --set chain.gamma=0.6 (repeatable; VALUE is TOML).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    // The method and its step-size or tolerance options.
    #[allow(missing_docs)]
    #[command(flatten)]
    pub method: MethodArgs,
    /// Replace the results in an existing output directory.
    #[arg(long)]
    pub overwrite: bool,
    /// Run even when the fixed dt is far above the estimated stability limit, or the run
    /// would take more than 1e11 steps or a day (estimated before it starts).
    #[arg(long)]
    pub force: bool,
}

/// Load a config with the `--set` overrides (text, through the config's parser) and then the
/// method flags (typed fields, set directly) applied: flags last.
pub fn load_config(
    path: &std::path::Path,
    set: &[String],
    method: &MethodArgs,
) -> Result<Config, Failure> {
    let mut c = Config::load(path, set)?;
    method.apply(&mut c);
    Ok(c)
}

/// `granchain run`.
pub fn cmd_run(a: RunArgs) -> Result<(), Failure> {
    let config = load_config(&a.config, &a.set, &a.method)?;
    let path = a.config.display().to_string();
    // Building the chain allocates; refuse a bead count that cannot fit before that.
    preflight::check_beads(config.chain.beads)
        .map_err(|e| Failure::input(format!("{path}: {e}")))?;
    let r = config
        .resolve()
        .map_err(|e| Failure::input(format!("{path}: {e}")))?;
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(a.config.file_stem().unwrap_or_default()));
    if out_dir.join("summary.json").exists() && !a.overwrite {
        return Err(Failure::input(format!(
            "{}: holds the results of an earlier run; pass --overwrite to replace them, or choose another --out",
            out_dir.display()
        )));
    }
    if !a.force {
        preflight::check_stability(&r).map_err(|m| Failure::input(format!("{path}: {m}")))?;
        preflight::check_length(&r).map_err(|m| Failure::input(format!("{path}: {m}")))?;
    }
    preflight::check_memory(&r).map_err(|m| Failure::input(format!("{path}: {m}")))?;
    // An output directory that cannot be written is bad input, found before the run rather
    // than after it. A directory made here is removed again if the run fails.
    let created = !out_dir.exists();
    preflight::check_writable(&out_dir).map_err(|e| {
        Failure::input(format!(
            "{}: cannot write to the output directory: {e}",
            out_dir.display()
        ))
    })?;
    let cleanup = || {
        if created {
            let _ = std::fs::remove_dir(&out_dir);
        }
    };
    let pb = progress_bar(1000, r.method.info.name);
    let progress = |f: f64| pb.set_position((f * 1000.0) as u64);
    let result = run::simulate(&r, Some(&progress));
    pb.finish_and_clear();
    if result.is_err() {
        cleanup();
    }
    let out = result.map_err(|e| match e {
        crate::error::RunError::Interrupted { time } => Failure {
            code: 130,
            message: format!(
                "{path}: interrupted at t = {time:.6e} s; nothing was written to {} (results are written only when a run completes)",
                out_dir.display()
            ),
        },
        e => Failure::run(format!("{path}: run failed: {e}")),
    })?;
    let written = output::write_run(&out_dir, &config, &r.method.info, &out)
        .map_err(|e| Failure::run(format!("{}: cannot write results: {e}", out_dir.display())))?;
    say(&run_report(&config, &out));
    say(&format!(
        "wrote {} to {}\n",
        written.join(", "),
        out_dir.display()
    ));
    Ok(())
}

/// The terminal summary of a run.
pub fn run_report(config: &Config, out: &run::RunOutput) -> String {
    let s = &out.stats;
    let c = &s.counters;
    let mut t = String::new();
    let ic = &config.integrator;
    let raised = ic.rtol < MIN_RTOL
        && crate::integrators::find(&ic.method)
            .is_ok_and(|m| matches!(m.scheme, crate::integrators::Scheme::EmbeddedPair(_)));
    t += &format!(
        "method {}  dt {:e} s  rtol {:e}{}\n",
        ic.method,
        ic.dt,
        ic.rtol,
        if raised {
            format!(
                " (run at {MIN_RTOL:e}, the smallest rtol the pair can meet in double precision)"
            )
        } else {
            String::new()
        }
    );
    t += &format!(
        "stopped: {:?} at t = {:.9e} s\nsteps {} (rejected {})  force evaluations {}  jacobians {}  LU {}\n",
        out.stop_reason, out.final_state.t, c.steps, c.rejected_steps, c.force_evaluations, c.jacobian_evaluations, c.lu_factorisations
    );
    if c.steps == 0 {
        // (A run that stops at its start, e.g. on a peak at bead 1, has no rate.)
        t += &format!("wall {:.3} s  (no steps)\n", s.wall_seconds);
    } else {
        t += &format!(
            "wall {:.3} s  {:.3e} particle-steps/s ({:.3} ns per particle-step)\n",
            s.wall_seconds,
            s.particle_steps_per_second,
            1e9 / s.particle_steps_per_second.max(1e-300)
        );
    }
    t += &format!(
        "energy: initial {:.9e} J, final {:.9e} J, largest relative error {:.3e}\nmomentum: largest relative error {:.3e}\n",
        out.energy.initial, out.energy.final_, out.energy.max_relative_error, out.momentum.max_relative_error
    );
    t
}
