//! `granchain validate`: run the suite, print the table, write the reports.

use super::failure::{interrupted, Failure};
use super::say;
use crate::validation::{report, run_suite, write_reports, Options};
use std::path::PathBuf;

/// `granchain validate` options.
#[derive(clap::Args, Clone, Debug)]
pub struct ValidateArgs {
    /// Only methods whose name matches (exact name or glob, e.g. 'yoshida*').
    #[arg(long, value_name = "NAME")]
    pub method: Option<String>,
    /// Only cases whose file stem matches the glob (e.g. 'two-body-*').
    #[arg(long, value_name = "GLOB")]
    pub case: Option<String>,
    /// Only the quick subset (cases with `quick = true`).
    #[arg(long)]
    pub quick: bool,
    /// Rewrite stored references from this run, printing what changed.
    #[arg(long)]
    pub bless: bool,
    /// Directory of case files.
    #[arg(long, value_name = "DIR", default_value = "validation/cases")]
    pub cases: PathBuf,
    /// Directory of stored references.
    #[arg(long, value_name = "DIR", default_value = "validation/reference")]
    pub references: PathBuf,
    /// Where validation.md and validation.json are written.
    #[arg(long, value_name = "DIR", default_value = "reports")]
    pub reports: PathBuf,
}

impl ValidateArgs {
    /// The library options (every registered method).
    pub fn options(self) -> Options {
        Options {
            method: self.method,
            case: self.case,
            quick: self.quick,
            bless: self.bless,
            cases: self.cases,
            references: self.references,
            reports: self.reports,
            ..Options::default()
        }
    }
}

/// `granchain validate`: run, print, write the reports; exit 1 when a check fails.
pub fn cmd_validate(args: ValidateArgs) -> Result<(), Failure> {
    let opts = args.options();
    // A reference that cannot be written (`--bless` on a full disk) is a failure of the run
    // (exit 1); every other error of the suite is bad input.
    let r = run_suite(&opts, &crate::progress::Silent).map_err(|e| match e {
        crate::validation::ValidationError::Write { .. } => Failure::run(e),
        e => Failure::input(e),
    })?;
    if crate::run::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
        // Interrupted runs are failed rows; a report of them would look like a failed
        // validation, so nothing is written.
        let blessed: Vec<&str> = r
            .blessed
            .iter()
            .filter_map(|b| b.split_once(": wrote ").map(|(_, p)| p))
            .collect();
        return Err(interrupted(&if blessed.is_empty() {
            format!(
                "nothing was written ({} left as it was)",
                opts.reports.display()
            )
        } else {
            format!(
                "wrote only the blessed references {}; no report ({} left as it was)",
                blessed.join(", "),
                opts.reports.display()
            )
        }));
    }
    let mut text = report::table(&r.rows);
    for b in &r.blessed {
        text += &format!("bless: {b}\n");
    }
    say(&text);
    let written = write_reports(&opts, &r).map_err(Failure::run)?;
    say(&format!(
        "{}\nwrote {}\n",
        r.summary(),
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if r.passed() {
        Ok(())
    } else {
        Err(Failure::run(format!(
            "{} validation check(s) failed",
            r.failures().len()
        )))
    }
}
