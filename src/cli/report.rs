//! `granchain report sweep|study`: plots from collected sweep results and study directories.

use super::failure::Failure;
use crate::sweep::plot::{plot, PlotError, PlotOptions};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `granchain report ...`.
#[derive(Args)]
pub struct ReportArgs {
    // The report to draw.
    #[allow(missing_docs)]
    #[command(subcommand)]
    pub what: ReportWhat,
}

/// What `granchain report` draws.
#[derive(Subcommand)]
pub enum ReportWhat {
    /// Plot a collected sweep observable against an axis (SVG and PNG).
    Sweep(ReportSweepArgs),
    /// Damped contacts: restitution against its theory, amplitude decay, energy balance
    /// (writes reports/dissipation/ by default).
    Dissipation(ReportDissipationArgs),
    /// Redraw a study directory's work-precision figure (panels by family, Pareto front) and
    /// write its which-method-for-which-tolerance table, from its study.csv (runs nothing).
    Study(ReportStudyArgs),
}

/// `granchain report dissipation` options.
#[derive(Args)]
pub struct ReportDissipationArgs {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "reports/dissipation")]
    pub out: PathBuf,
}

/// `granchain report study` options.
#[derive(Args)]
pub struct ReportStudyArgs {
    /// The study directory (study.csv and reference.csv of `granchain study --out DIR`).
    pub dir: PathBuf,
    /// Figure title [default: the directory's name].
    #[arg(long)]
    pub title: Option<String>,
    /// Accuracy targets of the table.
    #[arg(long, value_delimiter = ',', default_value = "1e-4,1e-6,1e-8,1e-10")]
    pub targets: Vec<f64>,
}

/// `granchain report sweep` options.
#[derive(Args)]
pub struct ReportSweepArgs {
    /// The sweep directory (after `granchain sweep collect`).
    pub dir: PathBuf,
    /// The axis (or any column) on the horizontal axis, e.g. chain.gamma.
    #[arg(long, value_name = "AXIS")]
    pub x: String,
    /// The observable column(s) to plot, e.g. attenuation_51_199 (repeatable: one panel each).
    #[arg(long, value_name = "OBSERVABLE", required = true)]
    pub y: Vec<String>,
    /// Output directory [default: DIR/plots].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// File name stem [default: <y>-vs-<x>].
    #[arg(long)]
    pub name: Option<String>,
    /// Figure title [default: the sweep directory's name].
    #[arg(long)]
    pub title: Option<String>,
}

/// The `report` subcommand.
pub fn command(a: ReportArgs) -> Result<(), Failure> {
    match a.what {
        ReportWhat::Sweep(s) => sweep(s),
        ReportWhat::Dissipation(d) => {
            crate::report::dissipation::write(&d.out).map_err(|e| Failure::run(e.to_string()))
        }
        ReportWhat::Study(s) => {
            let title = s.title.unwrap_or_else(|| {
                s.dir
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            });
            // A study directory that cannot be read is bad input (exit 2); a figure or table
            // that cannot be written (a full disk) is a failure of the run (exit 1).
            let which = s.dir.join("which_method.md").display().to_string();
            let names = crate::study::write::redraw(&s.dir, &title, &s.targets).map_err(|e| {
                use crate::study::StudyError;
                match e {
                    StudyError::Figure(_) => Failure::run(e),
                    StudyError::Write { ref name, .. } if *name == which => Failure::run(e),
                    e => Failure::input(e),
                }
            })?;
            for n in names {
                println!("wrote {}", s.dir.join(n).display());
            }
            Ok(())
        }
    }
}

fn sweep(a: ReportSweepArgs) -> Result<(), Failure> {
    let o = PlotOptions {
        dir: a.dir,
        x: a.x,
        y: a.y,
        out: a.out,
        name: a.name,
        title: a.title,
    };
    let written = plot(&o).map_err(|e| match e {
        PlotError::Input(_) => Failure::input(e),
        PlotError::Write(_) => Failure::run(e),
    })?;
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
