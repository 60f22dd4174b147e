//! Choosing an integrator and a timestep by measurement: the work-precision study
//! (`granchain study`) and the recommendation (`granchain advise`).
//!
//! - [`problem`]: the problem every run solves (all runs end at one fixed time) and one
//!   measured run (force evaluations, wall and thread-CPU time, the observables);
//! - [`observables`]: arrival time, peak velocity, final state, energy, and their errors;
//! - [`mod@reference`]: a converged reference found automatically, with its achieved accuracy;
//! - [`sweep`]: every registered method (`integrators::METHODS`, so methods added later are
//!   included) over dt (fixed-step) or rtol (adaptive), in parallel; flags errors the
//!   reference cannot resolve; observed orders;
//! - [`mod@write`]: CSV, markdown and the work-precision diagram;
//! - [`advise`]: pilots on a shorter chain, extrapolated to the full run.
//!
//! # The common end time
//!
//! A config that stops when the peak passes bead K is turned into a fixed end time so that
//! the final states of all methods are compared at the same instant: one run of the reference
//! method at its first (coarsest) level finds the arrival t_K, and every run ends at
//! `1.05 t_K` (the peak has then passed bead K by about 0.05 K beads, for every method whose
//! arrival error is below 5 %). A config with `stop.end_time` and no bead uses that time.

pub mod advise;
pub mod fit;
pub mod observables;
pub mod problem;
pub mod reference;
pub mod sweep;
pub mod write;

use crate::cli::{load_config, Failure, MethodArgs};
use crate::config::Resolved;
use crate::integrators::{find, MethodEntry, METHODS};
use crate::report::markdown::Markdown;
use crate::run::{self, Observe, Stop};
use crate::state::State;
use clap::Args;
use observables::Observable;
use problem::{measure, Knob, Problem, Setting};
use reference::{RefOptions, Reference};
use std::path::PathBuf;
use sweep::{Cost, Row, SweepOptions};

/// Margin of the common end time over the arrival at the last measured bead.
pub const END_MARGIN: f64 = 1.05;

/// Build the study problem of a resolved config. `beads` are 1-based (default: the stop
/// bead). The end time is found with `finder` (see the module docs).
pub fn problem_from(r: &Resolved, beads: &[usize], finder: &Setting) -> Result<Problem, String> {
    let n = r.chain.len();
    let mut beads: Vec<usize> = beads.iter().map(|b| b.saturating_sub(1)).collect();
    if beads.is_empty() {
        beads.extend(r.stop.peak_passed_bead);
    }
    if let Some(b) = beads.iter().find(|&&b| b >= n) {
        return Err(format!("bead {} is not in the chain (1..={n})", b + 1));
    }
    let mut p = Problem {
        chain: r.chain.clone(),
        velocities: r.velocities.clone(),
        beads: beads.clone(),
        end_time: r.stop.end_time.unwrap_or(f64::NAN),
        peak_threshold: r.observe.peak_threshold,
        limits: r.observe.limits,
        h0: r.settings.dt,
    };
    if let Some(&last) = beads.iter().max() {
        if r.stop.peak_passed_bead.is_some() || r.stop.end_time.is_none() {
            p.end_time = END_MARGIN * arrival(&p, finder, last)?;
        }
    }
    if !p.end_time.is_finite() {
        return Err("set stop.peak_passed_bead (or stop.end_time and --beads)".into());
    }
    Ok(p)
}

/// Arrival time at bead `bead` (0-based) with `setting`, stopping as soon as it is seen.
pub fn arrival(p: &Problem, setting: &Setting, bead: usize) -> Result<f64, String> {
    let s = match setting.knob {
        Knob::Dt(dt) => crate::integrators::Settings {
            dt,
            rtol: 1e-8,
            atol: None,
        },
        Knob::Rtol(rtol) => crate::integrators::Settings {
            dt: p.h0,
            rtol,
            atol: setting.atol,
        },
    };
    let mut m = (setting.method.make)(&s);
    let observe = Observe {
        peak_threshold: p.peak_threshold,
        invariants_every: 1 << 20,
        limits: p.limits,
        ..Observe::default()
    };
    let stop = Stop {
        end_time: None,
        peak_passed_bead: Some(bead),
    };
    let s0 = State::at_rest_with_velocities(&p.chain, p.velocities.clone());
    let out = run::run(&p.chain, s0, m.as_mut(), stop, &observe, None)
        .map_err(|e| format!("finding the arrival at bead {}: {e}", bead + 1))?;
    out.peaks
        .first(bead)
        .map(|pk| pk.time)
        .ok_or_else(|| format!("no peak at bead {}", bead + 1))
}

/// Parse a comma-separated method list (empty: every registered method).
pub fn methods_from(list: &Option<String>) -> Result<Vec<&'static MethodEntry>, Failure> {
    match list {
        None => Ok(METHODS.iter().collect()),
        Some(s) => s
            .split(',')
            .map(|n| find(n.trim()).map_err(Failure::input))
            .collect(),
    }
}

/// A method at the accuracy it needs for one target.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub method: &'static str,
    pub knob: Knob,
    pub evals: f64,
    pub cpu: f64,
}

/// The cheapest method at one accuracy target, and how it compares with the config's own
/// setting (the baseline).
#[derive(Debug, Clone)]
pub struct Winner {
    pub target: f64,
    /// Least CPU time.
    pub best: Option<Candidate>,
    /// Fewest force evaluations, `method (evals)`.
    pub fewest_evals: Option<String>,
    /// The winner rerun at its interpolated setting: (error, least CPU s over the repeats).
    pub confirmed: Option<(f64, f64)>,
    pub baseline_meets: bool,
    pub baseline_error: f64,
    /// Baseline cost over the winner's (force evaluations, CPU).
    pub factor_evals: f64,
    pub factor_cpu: f64,
    /// The baseline method's own line at the target: (evals, CPU s).
    pub baseline_line: Option<(f64, f64)>,
    /// That over the winner's: (evals, CPU).
    pub line_factor: (f64, f64),
}

/// Winners at each target in observable `o`. With `repeat > 0` each winner is rerun that
/// many times at its interpolated setting (one run at a time) and the least CPU time kept;
/// `baseline_cpu` is the baseline's least CPU time.
pub fn winners(
    problem: &Problem,
    reference: &Reference,
    rows: &[Row],
    o: Observable,
    targets: &[f64],
    repeat: usize,
    baseline_cpu: Option<f64>,
) -> Vec<Winner> {
    let mut names: Vec<&'static str> = Vec::new();
    for r in rows.iter().filter(|r| !r.baseline) {
        if !names.contains(&r.method) {
            names.push(r.method);
        }
    }
    let baseline = rows.iter().find(|r| r.baseline && r.ok());
    targets
        .iter()
        .map(|&eps| {
            let cands: Vec<Candidate> = names
                .iter()
                .filter_map(|&m| {
                    Some(Candidate {
                        method: m,
                        evals: sweep::cost_to_reach(rows, m, o, eps, Cost::ForceEvaluations)?,
                        cpu: sweep::cost_to_reach(rows, m, o, eps, Cost::CpuSeconds)?,
                        knob: {
                            let r = rows.iter().find(|r| r.method == m)?;
                            r.knob.with(sweep::knob_to_reach(rows, m, o, eps)?)
                        },
                    })
                })
                .collect();
            let best = cands.iter().min_by(|a, b| a.cpu.total_cmp(&b.cpu)).cloned();
            let fewest = cands
                .iter()
                .min_by(|a, b| a.evals.total_cmp(&b.evals))
                .map(|c| format!("{} ({:.2e})", c.method, c.evals));
            let confirmed = best.as_ref().filter(|_| repeat > 0).and_then(|c| {
                let m = find(c.method).ok()?;
                let s = Setting {
                    method: m,
                    knob: c.knob,
                    atol: None,
                };
                let mut best_cpu = f64::INFINITY;
                let mut err = f64::NAN;
                for _ in 0..repeat {
                    let r = sweep::row(problem, reference, &s, false);
                    err = r.error(o);
                    best_cpu = best_cpu.min(r.cpu_seconds);
                }
                Some((err, best_cpu))
            });
            let (be, bcpu, bev) = baseline.map_or((f64::NAN, f64::NAN, f64::NAN), |b| {
                (
                    b.error(o),
                    baseline_cpu.unwrap_or(b.cpu_seconds),
                    b.force_evaluations as f64,
                )
            });
            let (wev, wcpu) = best.as_ref().map_or((f64::NAN, f64::NAN), |c| {
                (c.evals, confirmed.map_or(c.cpu, |x| x.1))
            });
            let baseline_line = baseline.and_then(|b| {
                Some((
                    sweep::cost_to_reach(rows, b.method, o, eps, Cost::ForceEvaluations)?,
                    sweep::cost_to_reach(rows, b.method, o, eps, Cost::CpuSeconds)?,
                ))
            });
            Winner {
                target: eps,
                fewest_evals: fewest,
                confirmed,
                baseline_meets: be <= eps,
                baseline_error: be,
                factor_evals: bev / wev,
                factor_cpu: bcpu / wcpu,
                line_factor: baseline_line
                    .map_or((f64::NAN, f64::NAN), |l| (l.0 / wev, l.1 / wcpu)),
                baseline_line,
                best,
            }
        })
        .collect()
}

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
    pub observable: Observable,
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

/// Everything a study produced.
pub struct StudyResult {
    pub problem: Problem,
    pub reference: Reference,
    pub rows: Vec<Row>,
    pub winners: Vec<Winner>,
    pub markdown: String,
    pub seconds: f64,
}

/// Run a study of a resolved config (the library entry point of `granchain study`).
pub fn study(r: &Resolved, a: &StudyArgs, title: &str) -> Result<StudyResult, Failure> {
    let clock = std::time::Instant::now();
    let ref_method = find(&a.reference).map_err(Failure::input)?;
    let ro = RefOptions {
        method: ref_method,
        tol: a.ref_tol,
        max_levels: a.ref_levels,
        max_evals: a.max_evals as u64,
        start: a.ref_start,
        primary: Some(a.observable),
    };
    // the finder is the reference's first level; its dt needs omega of the chain
    let probe = Problem {
        chain: r.chain.clone(),
        velocities: r.velocities.clone(),
        beads: vec![],
        end_time: 1.0,
        peak_threshold: 0.0,
        limits: r.observe.limits,
        h0: r.settings.dt,
    };
    let finder = Setting {
        method: ref_method,
        knob: reference::start_knob(&probe, &ro),
        atol: None,
    };
    let problem = problem_from(r, &a.beads, &finder).map_err(Failure::run)?;
    eprintln!(
        "study: end time {:.6e} s; converging the reference ({})",
        problem.end_time, ref_method.info.name
    );
    let reference = reference::converge(&problem, &ro).map_err(Failure::run)?;
    eprintln!("study: reference {}", reference.describe());
    let mut so = SweepOptions::new(methods_from(&a.methods)?);
    so.primary = a.observable;
    so.max_evals = a.max_evals as u64;
    so.max_points = a.max_points;
    so.dt_start = a.dt_start;
    so.rtol_start = a.rtol_start;
    so.rtol_min = a.rtol_min;
    so.baseline = Some(Setting {
        method: r.method,
        knob: if r.method.info.adaptive {
            Knob::Rtol(r.settings.rtol)
        } else {
            Knob::Dt(r.settings.dt)
        },
        atol: r.settings.atol,
    });
    let rows = sweep::sweep(&problem, &reference, &so);
    eprintln!("study: {} runs done", rows.len());
    let baseline_cpu = rows.iter().find(|r| r.baseline && r.ok()).map(|b| {
        let s = so.baseline.unwrap();
        (0..a.repeat).fold(b.cpu_seconds, |m, _| {
            m.min(measure(&problem, &s).map_or(f64::INFINITY, |x| x.cpu_seconds))
        })
    });
    let w = winners(
        &problem,
        &reference,
        &rows,
        a.observable,
        &a.targets,
        a.repeat,
        baseline_cpu,
    );
    let md = markdown(title, r, &problem, &reference, &rows, &w, a, baseline_cpu);
    Ok(StudyResult {
        problem,
        reference,
        rows,
        winners: w,
        markdown: md,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

#[allow(clippy::too_many_arguments)]
fn markdown(
    title: &str,
    r: &Resolved,
    p: &Problem,
    reference: &Reference,
    rows: &[Row],
    w: &[Winner],
    a: &StudyArgs,
    baseline_cpu: Option<f64>,
) -> String {
    let mut md = Markdown::new();
    md.heading(1, &format!("Work-precision study: {title}"));
    let beads: Vec<String> = p.beads.iter().map(|b| (b + 1).to_string()).collect();
    md.para(&format!(
        "Chain of {} beads; arrival and peak measured at bead(s) {}; every run ends at t = {:.6e} s \
         ({END_MARGIN} x the arrival at the last of them, found with the reference's first level). \
         Errors are relative (see `src/study/observables.rs`). Costs: force evaluations and the \
         CPU time of the thread that ran the run (wall time is in study.csv; the machine may be shared).",
        p.chain.len(),
        beads.join(", "),
        p.end_time
    ));
    md.heading(2, "Reference");
    md.para(&format!(
        "{}. Levels (reference.csv): {}. An error below 10x the reference's uncertainty is \
         flagged `*` and is not used for orders or winners.",
        reference.describe(),
        reference
            .levels
            .iter()
            .map(|l| format!(
                "{} ({:.2e} evals, change in arrival {:.1e})",
                l.knob.label(),
                l.force_evaluations as f64,
                l.change[0]
            ))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    md.heading(2, &format!("Winners ({} error)", a.observable.name()));
    if let Some(b) = rows.iter().find(|x| x.baseline) {
        md.para(&format!(
            "Baseline: the config's own setting, {} at {} ({} force evaluations, {:.3} CPU s{}). \
             Winner = least CPU time to reach the target, interpolated log-log along each method's \
             line from the point after which every point meets it.{}",
            b.method,
            b.knob.label(),
            b.force_evaluations,
            baseline_cpu.unwrap_or(b.cpu_seconds),
            if a.repeat > 0 { ", least of the repeats" } else { "" },
            if a.repeat > 0 {
                format!(" Each winner was rerun {} times at its interpolated setting: the confirmed error and least CPU time.", a.repeat)
            } else {
                String::new()
            }
        ));
    }
    write::winners_table(&mut md, w, rows.iter().find(|x| x.baseline));
    md.heading(2, "Observed orders");
    md.para(
        "Least-squares slope over each method's usable points with error below 1e-2: `dt order` \
         of ln(error) against ln(dt) (fixed-step), `work order` minus the slope against ln(force \
         evaluations) (all methods).",
    );
    write::orders_table(
        &mut md,
        &sweep::orders(rows, Observable::Arrival, 1e-2),
        &sweep::orders(rows, Observable::State, 1e-2),
    );
    md.heading(2, "All runs");
    write::table(&mut md, rows);
    md.para(&format!(
        "Config method {} (dt {:e}, rtol {:e}).",
        r.method.info.name, r.settings.dt, r.settings.rtol
    ));
    md.into_string()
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
    let res = study(&r, &a, &stem)?;
    let fig = write::diagram(
        "work_precision",
        &stem,
        &res.rows,
        &res.reference,
        a.observable,
    );
    let names = write::write_all(&out, &res.markdown, &res.rows, &res.reference, &fig)
        .map_err(Failure::run)?;
    for w in &res.winners {
        match &w.best {
            Some(c) => println!(
                "{:.0e}: {} at {} ({:.3e} force evaluations, {:.3} CPU s); baseline/winner: {:.3} in evals, {:.3} in CPU",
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

pub use advise::{cmd_advise, AdviseArgs};
