//! `granchain sweep plan|run|collect|submit|locate`: parameter sweeps.

use super::failure::Failure;
use super::progress::Bar;
use crate::progress::Silent;
use crate::sweep::{collect, exec, load_plan_forced, out_dir, slurm};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `granchain sweep ...`.
#[derive(Args)]
pub struct SweepArgs {
    // The sweep subcommand to run.
    #[allow(missing_docs)]
    #[command(subcommand)]
    pub command: SweepCommand,
}

/// The sweep subcommands.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Check a sweep spec and print its tasks, each with the content hash of its config.
    Plan {
        /// Sweep spec (TOML); see validation/sweeps/gamma-scan.toml.
        spec: PathBuf,
        /// Accept tasks above the stability or run-length limits (as `run --force`).
        #[arg(long)]
        force: bool,
    },
    /// Run the tasks in parallel (skipping those already done), then collect.
    Run(SweepRunArgs),
    /// Merge the task results of a sweep directory into sweep.csv and sweep.npy.
    Collect {
        /// The sweep directory.
        dir: PathBuf,
    },
    /// Run the tasks as a SLURM job array (sbatch), optionally waiting and collecting.
    Submit(SubmitArgs),
    /// Locate the extrema or level crossings of observables along the spec's axis: coarse grid,
    /// brackets, Brent refinement, each round a sweep (resumable; SLURM with --slurm).
    Locate(LocateArgs),
}

/// `granchain sweep locate` options.
#[derive(Args)]
pub struct LocateArgs {
    /// Sweep spec (TOML) with one axis (the coarse grid); targets in [[locate.target]] or flags.
    pub spec: PathBuf,
    /// Locate directory [default: the spec's sweep.out, else out/sweeps/<spec file stem>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The located axis [default: the spec's [locate] axis, else its only axis].
    // (The brackets are clap's help text, not a rustdoc link.)
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, value_name = "KEY")]
    pub axis: Option<String>,
    /// Observable column to locate in (replaces the spec's targets); with --find and --tol.
    #[arg(long, value_name = "NAME")]
    pub observable: Option<String>,
    /// What to find: max, min or level=VALUE.
    #[arg(long, value_name = "WHAT", requires = "observable")]
    pub find: Option<String>,
    /// Tolerance on the axis.
    #[arg(long, value_name = "T", requires = "observable")]
    pub tol: Option<f64>,
    /// Do not re-run the located points at half the time step.
    #[arg(long)]
    pub no_fine_check: bool,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run every round as a SLURM job array and wait for it.
    #[arg(long)]
    pub slurm: bool,
    /// With --slurm: partition (sbatch --partition).
    #[arg(long, value_name = "P", requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: time limit per array index.
    #[arg(long, value_name = "T", requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: tasks per array index.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub tasks_per_job: usize,
}

/// `granchain sweep run` options.
#[derive(Args)]
pub struct SweepRunArgs {
    /// Sweep spec (TOML).
    pub spec: PathBuf,
    /// Sweep directory [default: the spec's sweep.out, else out/sweeps/<spec file stem>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only these tasks (I, I-J or a comma list), e.g. from a scheduler; does not collect.
    #[arg(long, value_name = "LIST")]
    pub task: Option<String>,
    /// Run tasks above the stability or run-length limits (sets the spec's sweep.force).
    #[arg(long)]
    pub force: bool,
}

/// `granchain sweep submit` options.
#[derive(Args)]
pub struct SubmitArgs {
    /// Sweep spec (TOML).
    pub spec: PathBuf,
    /// Use the SLURM backend (the only one).
    #[arg(long)]
    pub slurm: bool,
    /// Sweep directory [default: as for `sweep run`]; must be on a file system the nodes share.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// SLURM partition (sbatch --partition).
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// Time limit per array index (sbatch --time, e.g. 00:30:00).
    #[arg(long, value_name = "T")]
    pub time: Option<String>,
    /// At most this many array indices running at once (--array=...%M).
    #[arg(long, value_name = "M")]
    pub array_max: Option<usize>,
    /// Tasks per array index.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub tasks_per_job: usize,
    /// Follow the job until it ends, list failed tasks, collect.
    #[arg(long)]
    pub wait: bool,
    /// With --wait: give up following after this many seconds (the job keeps running).
    #[arg(long, value_name = "SECONDS")]
    pub wait_timeout: Option<f64>,
    /// Resubmit only the tasks of earlier submissions that have no result.
    #[arg(long)]
    pub retry_failed: bool,
    /// Write the job script but do not submit it.
    #[arg(long)]
    pub script_only: bool,
    /// Run tasks above the stability or run-length limits (sets the spec's sweep.force).
    #[arg(long)]
    pub force: bool,
}

/// The `sweep` subcommand.
pub fn command(a: SweepArgs) -> Result<(), Failure> {
    match a.command {
        SweepCommand::Plan { spec, force } => {
            print!(
                "{}",
                load_plan_forced(&spec, force)
                    .map_err(Failure::input)?
                    .table()
            );
            Ok(())
        }
        SweepCommand::Run(r) => cmd_run(r),
        SweepCommand::Collect { dir } => {
            let (c, paths) = collect::collect(&dir).map_err(Failure::run)?;
            println!(
                "collected {} task(s) x {} column(s) into {}",
                c.text.len(),
                c.columns.len(),
                paths
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(())
        }
        SweepCommand::Submit(s) => cmd_submit(s),
        SweepCommand::Locate(l) => cmd_locate(l),
    }
}

fn cmd_locate(a: LocateArgs) -> Result<(), Failure> {
    use crate::sweep::locate::Target;
    use crate::sweep::locate_run::{self, LocateRunError};
    let spec = crate::sweep::spec::Spec::load(&a.spec).map_err(Failure::input)?;
    let mut targets = Vec::new();
    if let Some(obs) = &a.observable {
        let find =
            locate_run::parse_find(a.find.as_deref().unwrap_or("max")).map_err(Failure::input)?;
        let tol = a.tol.ok_or_else(|| {
            Failure::input("--observable needs --tol T (the tolerance on the axis)")
        })?;
        targets.push(Target {
            observable: obs.clone(),
            find,
            tol,
        });
    }
    let dir = a
        .out
        .clone()
        .or_else(|| spec.file.sweep.out.clone())
        .unwrap_or_else(|| {
            PathBuf::from("out")
                .join("sweeps")
                .join(a.spec.file_stem().unwrap_or_default())
        });
    let o = locate_run::Options {
        axis: a.axis,
        targets,
        no_fine_check: a.no_fine_check,
        jobs: a.jobs,
        slurm: a.slurm.then(|| slurm::Options {
            partition: a.partition,
            time: a.time,
            tasks_per_job: a.tasks_per_job,
            ..Default::default()
        }),
    };
    let bar = Bar::new();
    let log = |text: &str| eprint!("{text}");
    match locate_run::run(&spec, &dir, &o, &bar, &log) {
        Ok(r) => {
            print!("{}", r.table());
            println!(
                "wrote {}, {}",
                dir.join("locate.csv").display(),
                dir.join("locate.json").display()
            );
            Ok(())
        }
        Err(e @ (LocateRunError::Input(_) | LocateRunError::Plan(_))) => Err(Failure::input(e)),
        Err(e @ LocateRunError::Interrupted { .. }) => Err(Failure {
            code: 130,
            message: e.to_string(),
        }),
        Err(e @ LocateRunError::Run(_)) => Err(Failure::run(e)),
    }
}

fn cmd_run(a: SweepRunArgs) -> Result<(), Failure> {
    let plan = load_plan_forced(&a.spec, a.force).map_err(Failure::input)?;
    let dir = out_dir(&plan, &a.spec, &a.out);
    let selection = a
        .task
        .as_deref()
        .map(|s| exec::parse_selection(s, plan.tasks.len()))
        .transpose()
        .map_err(Failure::input)?;
    // A bar for a whole sweep; none for a scheduler's slice (`--task`).
    let bar = Bar::new();
    let progress: &dyn crate::progress::Progress = if a.task.is_none() { &bar } else { &Silent };
    let o = exec::run_tasks(&plan, &dir, selection.as_deref(), a.jobs, progress)
        .map_err(Failure::input)?;
    println!(
        "{}: {} task(s) selected: ran {}, skipped {} already done, {} run(s) failed; wall {:.2} s, task time {:.2} s",
        dir.display(),
        o.selected,
        o.ran,
        o.skipped,
        o.run_failed.len(),
        o.wall_seconds,
        o.task_seconds
    );
    if !o.run_failed.is_empty() {
        println!(
            "runs that failed (recorded with ok = 0, see tasks/NNNNN.json for why): {}",
            collect::list(&o.run_failed)
        );
    }
    if o.interrupted {
        return Err(Failure {
            code: 130,
            message: format!(
                "interrupted: {} task(s) not finished; run the same command again to continue (finished tasks are kept)",
                o.not_written.len()
            ),
        });
    }
    if !o.not_written.is_empty() {
        let l: Vec<String> = o
            .not_written
            .iter()
            .map(|(t, e)| format!("task {t}: {e}"))
            .collect();
        return Err(Failure::run(l.join("\n")));
    }
    if a.task.is_none() {
        let (_, paths) = collect::collect(&dir).map_err(Failure::run)?;
        println!(
            "collected {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

fn cmd_submit(a: SubmitArgs) -> Result<(), Failure> {
    if !a.slurm {
        return Err(Failure::input(
            "sweep submit needs a backend: pass --slurm (the only one)",
        ));
    }
    let plan = load_plan_forced(&a.spec, a.force).map_err(Failure::input)?;
    let dir = out_dir(&plan, &a.spec, &a.out);
    let o = slurm::Options {
        partition: a.partition,
        time: a.time,
        array_max: a.array_max,
        tasks_per_job: a.tasks_per_job,
        wait: a.wait,
        wait_timeout: a.wait_timeout,
        retry_failed: a.retry_failed,
        script_only: a.script_only,
    };
    let log = |text: &str| eprint!("{text}");
    match slurm::submit(&plan, &dir, &o, &log) {
        Ok(text) => {
            print!("{text}");
            Ok(())
        }
        Err(e) => Err(match e {
            slurm::SubmitError::Directory(_)
            | slurm::SubmitError::Busy { .. }
            | slurm::SubmitError::SubmittedBefore { .. } => Failure::input(e),
            slurm::SubmitError::Collect(_)
            | slurm::SubmitError::Slurm(_)
            | slurm::SubmitError::Write(_)
            | slurm::SubmitError::TasksFailed { .. } => Failure::run(e),
        }),
    }
}
