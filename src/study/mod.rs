//! Choosing an integrator and a timestep by measurement: the work-precision study
//! (`granchain study`) and the recommendation (`granchain advise`).
//!
//! - [`problem`]: the problem every run solves (all runs end at one fixed time) and one
//!   measured run (force evaluations, wall and thread-CPU time, the observables);
//! - [`observables`]: arrival time, peak velocity, final state, energy, and their errors;
//! - [`mod@reference`]: a converged reference found automatically, with its achieved accuracy;
//! - [`grid`]: every registered method (`integrators::METHODS`, so methods added later are
//!   included) over a grid of dt (fixed-step) or rtol (adaptive), in parallel; flags errors
//!   the reference cannot resolve; observed orders;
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
pub mod grid;
pub mod observables;
pub mod problem;
pub mod reference;
pub mod write;

use crate::config::Resolved;
use crate::error::{InvalidValue, RunError};
use crate::integrators::{find, MethodEntry, METHODS};
use crate::progress::Progress;
use crate::report::markdown::Markdown;
use crate::run::{self, Observe, Stop};
use crate::state::State;
use grid::{Cost, GridOptions, Row};
use observables::Observable;
use problem::{measure, refined_by_rtol, Knob, Problem, Setting};
use reference::{RefOptions, Reference};

/// Why a study or an advice could not be made.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum StudyError {
    /// A method name that is not registered.
    #[error(transparent)]
    UnknownMethod(#[from] InvalidValue),
    /// A measured bead outside the chain (1-based).
    #[error("bead {bead} is not in the chain (1..={beads})")]
    BeadNotInChain {
        /// The bead asked for, 1-based.
        bead: usize,
        /// Beads of the chain.
        beads: usize,
    },
    /// Neither a stop bead nor an end time with measured beads.
    #[error("set stop.peak_passed_bead (or stop.end_time and --beads)")]
    NoEndTime,
    /// The run that finds the common end time failed.
    #[error("finding the arrival at bead {bead}: {source}")]
    Arrival {
        /// The bead, 1-based.
        bead: usize,
        /// Why the run failed.
        source: RunError,
    },
    /// The run that finds the common end time saw no peak at the bead.
    #[error("no peak at bead {bead}")]
    NoPeak {
        /// The bead, 1-based.
        bead: usize,
    },
    /// A level of the converged reference failed.
    #[error("reference {method} at {setting}: {source}")]
    Reference {
        /// The reference method.
        method: String,
        /// The level's setting (`dt ...` or `rtol ...`).
        setting: String,
        /// Why the run failed.
        source: RunError,
    },
    /// An advice tolerance outside (0, 1).
    #[error("--tol {tol}: must lie in (0, 1)")]
    Tolerance {
        /// The tolerance given.
        tol: f64,
    },
    /// An advice needs the full run's stop bead.
    #[error("advise needs stop.peak_passed_bead (the full run)")]
    NoStopBead,
    /// A result file could not be written.
    #[error("{name}: {message}")]
    Write {
        /// The file (or directory) name.
        name: String,
        /// The I/O error.
        message: String,
    },
    /// The work-precision diagram could not be drawn or written.
    #[error("{0}")]
    Figure(String),
}

/// Margin of the common end time over the arrival at the last measured bead.
pub const END_MARGIN: f64 = 1.05;

/// Build the study problem of a resolved config. `beads` are 1-based (default: the stop
/// bead). The end time is found with `finder` (see the module docs).
pub fn problem_from(
    r: &Resolved,
    beads: &[usize],
    finder: &Setting,
) -> Result<Problem, StudyError> {
    let n = r.chain.len();
    let mut beads: Vec<usize> = beads.iter().map(|b| b.saturating_sub(1)).collect();
    if beads.is_empty() {
        beads.extend(r.stop.peak_passed_bead);
    }
    if let Some(b) = beads.iter().find(|&&b| b >= n) {
        return Err(StudyError::BeadNotInChain {
            bead: b + 1,
            beads: n,
        });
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
        return Err(StudyError::NoEndTime);
    }
    Ok(p)
}

/// Arrival time at bead `bead` (0-based) with `setting`, stopping as soon as it is seen.
pub fn arrival(p: &Problem, setting: &Setting, bead: usize) -> Result<f64, StudyError> {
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
        invariants_interval: None,
        limits: p.limits,
        ..Observe::default()
    };
    let stop = Stop {
        end_time: None,
        peak_passed_bead: Some(bead),
    };
    let s0 = State::at_rest_with_velocities(&p.chain, p.velocities.clone());
    let out = run::run(&p.chain, s0, m.as_mut(), stop, &observe, None).map_err(|e| {
        StudyError::Arrival {
            bead: bead + 1,
            source: e,
        }
    })?;
    out.peaks
        .first(bead)
        .map(|pk| pk.time)
        .ok_or(StudyError::NoPeak { bead: bead + 1 })
}

/// The methods of `methods` that can run `chain`: on a damped chain those that run
/// velocity-dependent forces (`MethodInfo::velocity_forces`; the others refuse every run),
/// otherwise all of them. Study and advise compare only these.
pub fn runnable_on(
    chain: &crate::chain::Chain,
    methods: &[&'static MethodEntry],
) -> Vec<&'static MethodEntry> {
    methods
        .iter()
        .copied()
        .filter(|m| !chain.is_damped() || m.info.velocity_forces)
        .collect()
}

/// Parse a comma-separated method list (`None`: every registered method).
pub fn methods_from(list: Option<&str>) -> Result<Vec<&'static MethodEntry>, InvalidValue> {
    match list {
        None => Ok(METHODS.iter().collect()),
        Some(s) => s.split(',').map(|n| find(n.trim())).collect(),
    }
}

/// A method at the accuracy it needs for one target.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Name of the method.
    pub method: &'static str,
    /// The setting (dt or rtol) interpolated to meet the target.
    pub knob: Knob,
    /// Force evaluations to meet the target (interpolated).
    pub evals: f64,
    /// CPU time to meet the target (interpolated), s.
    pub cpu: f64,
}

/// The cheapest method at one accuracy target, and how it compares with the config's own
/// setting (the baseline).
#[derive(Debug, Clone)]
pub struct Winner {
    /// Accuracy target: relative error in the observable.
    pub target: f64,
    /// Least CPU time.
    pub best: Option<Candidate>,
    /// Fewest force evaluations, `method (evals)`.
    pub fewest_evals: Option<String>,
    /// The method of fewest force evaluations, with its setting.
    pub fewest: Option<Candidate>,
    /// The winner rerun at its interpolated setting: (error, least CPU s over the repeats).
    pub confirmed: Option<(f64, f64)>,
    /// Whether the baseline setting meets the target.
    pub baseline_meets: bool,
    /// Error of the baseline setting in the observable.
    pub baseline_error: f64,
    /// Baseline cost over the winner's (force evaluations, CPU).
    pub factor_evals: f64,
    /// Baseline CPU time over the winner's.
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
                        evals: grid::cost_to_reach(rows, m, o, eps, Cost::ForceEvaluations)?,
                        cpu: grid::cost_to_reach(rows, m, o, eps, Cost::CpuSeconds)?,
                        knob: {
                            let r = rows.iter().find(|r| r.method == m)?;
                            r.knob.with(grid::knob_to_reach(rows, m, o, eps)?)
                        },
                    })
                })
                .collect();
            let best = cands.iter().min_by(|a, b| a.cpu.total_cmp(&b.cpu)).cloned();
            let fewest_candidate = cands
                .iter()
                .min_by(|a, b| a.evals.total_cmp(&b.evals))
                .cloned();
            let fewest = fewest_candidate
                .as_ref()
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
                    let r = grid::row(problem, reference, &s, false);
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
                    grid::cost_to_reach(rows, b.method, o, eps, Cost::ForceEvaluations)?,
                    grid::cost_to_reach(rows, b.method, o, eps, Cost::CpuSeconds)?,
                ))
            });
            Winner {
                target: eps,
                fewest_evals: fewest,
                fewest: fewest_candidate,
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

/// What a study does besides the config: the library form of `granchain study`'s options.
#[derive(Clone)]
pub struct StudyOptions {
    /// Methods to study.
    pub methods: Vec<&'static MethodEntry>,
    /// Beads (1-based) whose arrival and peak are measured; empty: the stop bead.
    pub beads: Vec<usize>,
    /// The observable that ends each method's refinement and ranks the winners.
    pub observable: Observable,
    /// Reference method (refined by dt, or by rtol if adaptive).
    pub reference: &'static MethodEntry,
    /// Requested uncertainty of the reference (relative, arrival/peak/state).
    pub ref_tol: f64,
    /// First level of the reference: dt (s) or rtol; `None`: 0.004/omega_max, or 1e-9.
    pub ref_start: Option<f64>,
    /// Most levels of the reference.
    pub ref_levels: usize,
    /// Most force evaluations of one run (grid and reference levels).
    pub max_evals: f64,
    /// Most settings per method.
    pub max_points: usize,
    /// Largest dt of the grid, s; `None`: 0.25/omega_max.
    pub dt_start: Option<f64>,
    /// Loosest rtol of the grid.
    pub rtol_start: f64,
    /// Tightest rtol of the grid.
    pub rtol_min: f64,
    /// Accuracy targets for the winners table (relative error in the observable).
    pub targets: Vec<f64>,
    /// Rerun each winner and the baseline this many times, one at a time, and keep the least
    /// CPU time.
    pub repeat: usize,
}

impl Default for StudyOptions {
    /// The defaults of `granchain study`: every method, reference rk4 to 3e-12.
    fn default() -> Self {
        StudyOptions {
            methods: METHODS.iter().collect(),
            beads: Vec::new(),
            observable: Observable::Arrival,
            reference: find("rk4").expect("rk4 is registered"),
            ref_tol: 3e-12,
            ref_start: None,
            ref_levels: 8,
            max_evals: 1e7,
            max_points: 24,
            dt_start: None,
            rtol_start: 1e-3,
            rtol_min: 1e-14,
            targets: vec![1e-4, 1e-6, 1e-8, 1e-10],
            repeat: 0,
        }
    }
}

/// Everything a study produced.
pub struct StudyResult {
    /// The chain and what was measured on it.
    pub problem: Problem,
    /// The converged reference the runs are compared with.
    pub reference: Reference,
    /// One row per run of the grid.
    pub rows: Vec<Row>,
    /// The cheapest method at each accuracy target.
    pub winners: Vec<Winner>,
    /// The study report as Markdown.
    pub markdown: String,
    /// Wall-clock time of the whole study, s.
    pub seconds: f64,
}

/// Run a study of a resolved config (the library entry point of `granchain study`).
///
/// Progress lines (end time, reference, runs done) go to `log`; the command line passes a
/// printer to stderr. Each method's grid line is one job of `progress`.
pub fn study(
    r: &Resolved,
    a: &StudyOptions,
    title: &str,
    progress: &dyn Progress,
    log: &dyn Fn(&str),
) -> Result<StudyResult, StudyError> {
    let clock = std::time::Instant::now();
    let ref_method = a.reference;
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
    let problem = problem_from(r, &a.beads, &finder)?;
    log(&format!(
        "study: end time {:.6e} s; converging the reference ({})",
        problem.end_time, ref_method.info.name
    ));
    let reference = reference::converge(&problem, &ro)?;
    log(&format!("study: reference {}", reference.describe()));
    let methods = runnable_on(&r.chain, &a.methods);
    if methods.len() < a.methods.len() {
        let dropped: Vec<&str> = a
            .methods
            .iter()
            .filter(|m| !m.info.velocity_forces)
            .map(|m| m.info.name)
            .collect();
        log(&format!(
            "study: damped contacts: leaving out the methods that cannot run velocity-dependent forces ({})",
            dropped.join(", ")
        ));
    }
    let mut so = GridOptions::new(methods);
    so.primary = a.observable;
    so.max_evals = a.max_evals as u64;
    so.max_points = a.max_points;
    so.dt_start = a.dt_start;
    so.rtol_start = a.rtol_start;
    so.rtol_min = a.rtol_min;
    so.baseline = Some(Setting {
        method: r.method,
        knob: if refined_by_rtol(r.method) {
            Knob::Rtol(r.settings.rtol)
        } else {
            Knob::Dt(r.settings.dt)
        },
        atol: r.settings.atol,
    });
    let rows = grid::run(&problem, &reference, &so, progress);
    log(&format!("study: {} runs done", rows.len()));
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
    a: &StudyOptions,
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
            "Baseline: the config's own setting, {} at {} ({} force evaluations, {:.3e} CPU s{}). \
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
    md.heading(2, "Which method for which tolerance");
    md.para(
        "At each target: the method of fewest force evaluations and the method of least CPU time \
         (from this machine's measured times), each with the setting to use (interpolated as \
         above). Evaluations do not depend on the machine; CPU times do, and close candidates \
         can swap between runs.",
    );
    write::which_method_table(&mut md, w);
    md.heading(2, "Observed orders");
    md.para(
        "Least-squares slope over each method's usable points with error below 1e-2: `dt order` \
         of ln(error) against ln(dt) (fixed-step), `work order` minus the slope against ln(force \
         evaluations) (all methods).",
    );
    write::orders_table(
        &mut md,
        &grid::orders(rows, Observable::Arrival, 1e-2),
        &grid::orders(rows, Observable::State, 1e-2),
    );
    md.heading(2, "All runs");
    write::table(&mut md, rows);
    md.para(&format!(
        "Config method {} (dt {:e}, rtol {:e}).",
        r.method.info.name, r.settings.dt, r.settings.rtol
    ));
    md.into_string()
}
