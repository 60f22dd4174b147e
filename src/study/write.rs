//! Study outputs: `study.csv` (every run), `reference.csv` (the reference's levels),
//! `study.md` (tables, orders, winners), `work_precision.{svg,png}` (the diagram).

use super::grid::{Order, Row};
use super::observables::Observable;
use super::reference::Reference;
use super::Winner;
use crate::output::{csv_text, write_atomic};
use crate::report::figure::{Axis, Figure, LegendAt, Marker, Panel, Series, Style, GREY, PALETTE};
use crate::report::markdown::Markdown;
use serde::Serialize;
use std::path::Path;

/// Header of `study.csv`, in column order (tested).
pub const CSV_HEADER: &[&str] = &[
    "method",
    "order",
    "adaptive",
    "implicit",
    "baseline",
    "dt",
    "rtol",
    "steps",
    "rejected_steps",
    "force_evaluations",
    "jacobian_evaluations",
    "lu_factorisations",
    "wall_seconds",
    "cpu_seconds",
    "arrival_error",
    "arrival_flag",
    "peak_error",
    "peak_flag",
    "state_error",
    "state_flag",
    "energy_error",
    "status",
];

#[derive(Serialize)]
struct CsvRow<'a> {
    method: &'a str,
    order: u32,
    adaptive: bool,
    implicit: bool,
    baseline: bool,
    dt: Option<f64>,
    rtol: Option<f64>,
    steps: u64,
    rejected_steps: u64,
    force_evaluations: u64,
    jacobian_evaluations: u64,
    lu_factorisations: u64,
    wall_seconds: f64,
    cpu_seconds: f64,
    arrival_error: f64,
    arrival_flag: bool,
    peak_error: f64,
    peak_flag: bool,
    state_error: f64,
    state_flag: bool,
    energy_error: f64,
    status: &'a str,
}

/// The text of `study.csv`: one row per run; dt empty for methods refined by rtol, rtol empty
/// for those refined by dt (fixed-step ones and `rk4-contact`, whose `adaptive` is true);
/// errors NaN for failed runs.
pub fn csv(rows: &[Row]) -> String {
    use super::problem::Knob;
    csv_text(
        CSV_HEADER,
        rows.iter().map(|r| {
            let (dt, rtol) = match r.knob {
                Knob::Dt(x) => (Some(x), None),
                Knob::Rtol(x) => (None, Some(x)),
            };
            CsvRow {
                method: r.method,
                order: r.order,
                adaptive: r.adaptive,
                implicit: r.implicit,
                baseline: r.baseline,
                dt,
                rtol,
                steps: r.steps,
                rejected_steps: r.rejected_steps,
                force_evaluations: r.force_evaluations,
                jacobian_evaluations: r.jacobian_evaluations,
                lu_factorisations: r.lu_factorisations,
                wall_seconds: r.wall_seconds,
                cpu_seconds: r.cpu_seconds,
                arrival_error: r.errors[0],
                arrival_flag: r.flags[0],
                peak_error: r.errors[1],
                peak_flag: r.flags[1],
                state_error: r.errors[2],
                state_flag: r.flags[2],
                energy_error: r.errors[3],
                status: &r.status,
            }
        }),
    )
}

fn reference_csv(reference: &Reference) -> String {
    #[derive(Serialize)]
    struct L {
        method: &'static str,
        setting: f64,
        force_evaluations: u64,
        cpu_seconds: f64,
        change_arrival: f64,
        change_peak: f64,
        change_state: f64,
        uncertainty_arrival: f64,
        uncertainty_peak: f64,
        uncertainty_state: f64,
    }
    let head = [
        "method",
        "setting",
        "force_evaluations",
        "cpu_seconds",
        "change_arrival",
        "change_peak",
        "change_state",
        "uncertainty_arrival",
        "uncertainty_peak",
        "uncertainty_state",
    ];
    csv_text(
        &head,
        reference.levels.iter().map(|l| L {
            method: reference.method,
            setting: l.knob.value(),
            force_evaluations: l.force_evaluations,
            cpu_seconds: l.cpu_seconds,
            change_arrival: l.change[0],
            change_peak: l.change[1],
            change_state: l.change[2],
            uncertainty_arrival: l.uncertainty[0],
            uncertainty_peak: l.uncertainty[1],
            uncertainty_state: l.uncertainty[2],
        }),
    )
}

fn e(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else {
        format!("{x:.2e}")
    }
}

fn err_cell(r: &Row, o: Observable) -> String {
    let f = if r.flagged(o) { "*" } else { "" };
    format!("{}{f}", e(r.error(o)))
}

/// The markdown work-precision table (one line per run).
pub fn table(md: &mut Markdown, rows: &[Row]) {
    let head = [
        "method",
        "setting",
        "force evals",
        "CPU s",
        "arrival err",
        "peak err",
        "state err",
        "energy err",
        "status",
    ];
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                format!("{}{}", r.method, if r.baseline { " (config)" } else { "" }),
                r.knob.label(),
                r.force_evaluations.to_string(),
                format!("{:.3e}", r.cpu_seconds),
                err_cell(r, Observable::Arrival),
                err_cell(r, Observable::Peak),
                err_cell(r, Observable::State),
                e(r.error(Observable::Energy)),
                if r.ok() {
                    "ok".into()
                } else {
                    r.status.chars().take(60).collect()
                },
            ]
        })
        .collect();
    md.table(&head, &body);
}

/// Orders table.
pub fn orders_table(md: &mut Markdown, arrival: &[Order], state: &[Order]) {
    let head = [
        "method",
        "nominal",
        "arrival: dt order",
        "arrival: work order",
        "state: dt order",
        "state: work order",
        "points (arrival/state)",
    ];
    let f = |x: f64| {
        if x.is_finite() {
            format!("{x:.2}")
        } else {
            "-".into()
        }
    };
    let body: Vec<Vec<String>> = arrival
        .iter()
        .zip(state)
        .map(|(a, s)| {
            vec![
                a.method.to_string(),
                a.nominal.to_string(),
                f(a.dt_order),
                f(a.work_order),
                f(s.dt_order),
                f(s.work_order),
                format!("{}/{}", a.points, s.points),
            ]
        })
        .collect();
    md.table(&head, &body);
}

/// Winners table.
pub fn winners_table(md: &mut Markdown, winners: &[Winner], baseline: Option<&Row>) {
    let head = [
        "target",
        "winner (CPU)",
        "setting",
        "force evals",
        "CPU s",
        "confirmed error",
        "confirmed CPU s",
        "fewest evals",
        "baseline reaches it?",
        "factor evals vs baseline",
        "factor CPU vs baseline",
        "baseline method's line at target: evals / CPU s",
        "factor vs that (evals / CPU)",
    ];
    let b = baseline.map(|b| b.method).unwrap_or("-");
    let body: Vec<Vec<String>> = winners
        .iter()
        .map(|w| match &w.best {
            None => vec![
                e(w.target),
                "none reaches it".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
            ],
            Some(c) => vec![
                e(w.target),
                c.method.to_string(),
                c.knob.label(),
                format!("{:.3e}", c.evals),
                format!("{:.3e}", c.cpu),
                w.confirmed.as_ref().map_or("-".into(), |r| e(r.0)),
                w.confirmed
                    .as_ref()
                    .map_or("-".into(), |r| format!("{:.3e}", r.1)),
                w.fewest_evals.clone().unwrap_or_default(),
                format!(
                    "{} (error {})",
                    if w.baseline_meets { "yes" } else { "no" },
                    e(w.baseline_error)
                ),
                e(w.factor_evals),
                e(w.factor_cpu),
                format!(
                    "{b}: {} / {}",
                    e(w.baseline_line.map_or(f64::NAN, |x| x.0)),
                    e(w.baseline_line.map_or(f64::NAN, |x| x.1))
                ),
                format!("{} / {}", e(w.line_factor.0), e(w.line_factor.1)),
            ],
        })
        .collect();
    md.table(&head, &body);
}

/// "Which method for which tolerance": fewest evaluations and least CPU at each target, with
/// the settings.
pub fn which_method_table(md: &mut Markdown, winners: &[Winner]) {
    let head = [
        "target",
        "fewest evaluations: method",
        "setting",
        "force evals",
        "least CPU: method",
        "setting",
        "CPU s",
    ];
    let body: Vec<Vec<String>> = winners
        .iter()
        .map(|w| {
            let mut row = vec![e(w.target)];
            for (c, cpu) in [(&w.fewest, false), (&w.best, true)] {
                match c {
                    None => row.extend(["none reaches it".into(), "-".into(), "-".into()]),
                    Some(c) => row.extend([
                        c.method.to_string(),
                        c.knob.label(),
                        if cpu {
                            format!("{:.3e}", c.cpu)
                        } else {
                            format!("{:.3e}", c.evals)
                        },
                    ]),
                }
            }
            row
        })
        .collect();
    md.table(&head, &body);
}

/// The method families of the work-precision panels, from the registry's facts.
pub const FAMILIES: [&str; 4] = [
    "symplectic splittings",
    "fixed-step RK / RKN",
    "explicit adaptive pairs",
    "implicit",
];

/// The family (index into [`FAMILIES`]) of a method.
pub fn family(info: &crate::integrators::MethodInfo) -> usize {
    if info.implicit {
        3
    } else if info.adaptive {
        2
    } else if info.symplectic {
        0
    } else {
        1
    }
}

/// The Pareto front of `(cost, error)` points (log10 or not: only the order matters): the
/// points no other point beats in both, by increasing cost, as a staircase.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for q in p {
        if front.last().is_none_or(|l| q.1 < l.1) {
            front.push(q);
        }
    }
    let mut stairs = Vec::new();
    for (i, q) in front.iter().enumerate() {
        if i > 0 {
            stairs.push((q.0, front[i - 1].1));
        }
        stairs.push(*q);
    }
    stairs
}

/// The range of a log10 axis: the smallest and largest value rounded outward to half a
/// decade. Whole decades left up to 0.99 of a decade empty at an end (CPU seconds up to
/// 10^2.13 drew an axis to 10^3); half decades leave less than half of one.
fn decades(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |m, x| {
            (m.0.min(x), m.1.max(x))
        });
    (lo.is_finite() && hi >= lo).then(|| {
        let (a, b) = ((2.0 * lo).floor() / 2.0, (2.0 * hi).ceil() / 2.0);
        if b > a {
            (a, b)
        } else {
            (a, a + 0.5)
        }
    })
}

/// A run's cost on a work-precision axis.
type CostOf = fn(&Row) -> f64;

const MARKERS: [Marker; 5] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
];

/// The work-precision diagram: one row of panels per method family ([`FAMILIES`]), log10 of
/// the error in `o` against log10 of force evaluations (left) and of CPU seconds (right), on
/// the same half-decade axes in every panel; filled markers usable points, open markers
/// flagged ones, the grey staircase the Pareto front over all methods, the dashed line 10x the
/// reference's uncertainty.
pub fn diagram(
    stem: &str,
    title: &str,
    rows: &[Row],
    reference: &Reference,
    o: Observable,
) -> Figure {
    diagram_with_floor(stem, title, rows, 10.0 * reference.uncertainty_of(o), o)
}

/// [`diagram`] with the flag line at `floor` (10x the reference's uncertainty).
pub fn diagram_with_floor(
    stem: &str,
    title: &str,
    rows: &[Row],
    floor: f64,
    o: Observable,
) -> Figure {
    let mut names: Vec<&'static str> = Vec::new();
    for r in rows.iter().filter(|r| !r.baseline) {
        if !names.contains(&r.method) {
            names.push(r.method);
        }
    }
    let costs: [(&str, CostOf); 2] = [
        ("force evaluations", |r| r.force_evaluations as f64),
        ("CPU seconds", |r| r.cpu_seconds),
    ];
    let mut panels = Vec::new();
    let fam = |m: &str| {
        crate::integrators::find(m)
            .map(|e| family(&e.info))
            .unwrap_or(0)
    };
    for (f, fname) in FAMILIES.iter().enumerate() {
        if !names.iter().any(|n| fam(n) == f) {
            continue;
        }
        for (cost_name, cost) in costs {
            panels.push(family_panel(
                title, fname, f, &names, rows, floor, o, cost_name, cost, &fam,
            ));
        }
    }
    Figure {
        stem: stem.into(),
        panels,
        columns: 2,
        panel_size: (820, 560),
    }
}

/// One panel: the methods of family `f` against one cost, on axes common to every panel
/// (half decades spanning every point drawn), with the Pareto front over all
/// methods (grey staircase) and 10x the reference's uncertainty (dashed).
#[allow(clippy::too_many_arguments)]
fn family_panel(
    title: &str,
    family_name: &str,
    f: usize,
    names: &[&'static str],
    rows: &[Row],
    floor: f64,
    o: Observable,
    cost_name: &str,
    cost: fn(&Row) -> f64,
    fam: &dyn Fn(&str) -> usize,
) -> Panel {
    let usable = |r: &&Row| {
        !r.baseline && r.ok() && r.error(o).is_finite() && r.error(o) > 0.0 && cost(r) > 0.0
    };
    let all: Vec<(f64, f64)> = rows
        .iter()
        .filter(usable)
        .filter(|r| !r.flagged(o))
        .map(|r| (cost(r).log10(), r.error(o).log10()))
        .collect();
    let mut series = Vec::new();
    let front = pareto_front(&all);
    if !front.is_empty() {
        series.push(Series::new(
            "Pareto front, all methods",
            GREY,
            Style::Line {
                width: 2,
                dashed: false,
            },
            front,
        ));
    }
    for (i, name) in names.iter().filter(|n| fam(n) == f).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let marker = MARKERS[(i / PALETTE.len()) % MARKERS.len()];
        let pts = |flagged: bool| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(usable)
                .filter(|r| r.method == *name && r.flagged(o) == flagged)
                .map(|r| (cost(r).log10(), r.error(o).log10()))
                .collect()
        };
        let good = pts(false);
        if !good.is_empty() {
            series.push(Series::new(
                *name,
                color,
                Style::LineMarkers {
                    width: 1,
                    marker,
                    filled: true,
                    size: 4,
                },
                good,
            ));
        }
        let bad = pts(true);
        if !bad.is_empty() {
            let mut s = Series::new(
                "",
                color,
                Style::Markers {
                    marker,
                    filled: false,
                    size: 4,
                },
                bad,
            );
            s.label = None;
            series.push(s);
        }
    }
    // The axes span every point drawn in any panel (flagged ones included, and the flag line),
    // so that the panels share their axes and no marker falls outside.
    let drawn: Vec<(f64, f64)> = rows
        .iter()
        .filter(usable)
        .map(|r| (cost(r).log10(), r.error(o).log10()))
        .collect();
    let flag_line =
        (o.needs_reference() && floor > 0.0 && floor.is_finite()).then(|| floor.log10());
    let x = decades(drawn.iter().map(|p| p.0));
    let y = decades(drawn.iter().map(|p| p.1).chain(flag_line));
    if let (Some((lo, hi)), true) = (x, o.needs_reference() && floor > 0.0 && floor.is_finite()) {
        series.push(Series::new(
            "10 x reference uncertainty",
            GREY,
            Style::Line {
                width: 1,
                dashed: true,
            },
            vec![(lo, floor.log10()), (hi, floor.log10())],
        ));
    }
    Panel {
        title: format!("{title}: {family_name}, {} error vs {cost_name}", o.name()),
        x: Axis::new(format!("log10 {cost_name}"), x),
        y: Axis::new(format!("log10 relative {} error", o.name()), y),
        series,
        legend: LegendAt::UpperRight,
    }
}

/// Write every study file into `dir`; returns the names written.
pub fn write_all(
    dir: &Path,
    md: &str,
    rows: &[Row],
    reference: &Reference,
    figure: &Figure,
) -> Result<Vec<String>, super::StudyError> {
    let err = |name: String, e: std::io::Error| super::StudyError::Write {
        name,
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| err(dir.display().to_string(), e))?;
    let w = |name: &str, text: &str| {
        write_atomic(&dir.join(name), text.as_bytes()).map_err(|e| err(name.to_string(), e))
    };
    w("study.csv", &csv(rows))?;
    w("reference.csv", &reference_csv(reference))?;
    w("study.md", md)?;
    let mut names = vec![
        "study.csv".to_string(),
        "reference.csv".into(),
        "study.md".into(),
    ];
    names.extend(figure.write(dir).map_err(super::StudyError::Figure)?);
    Ok(names)
}

/// The rows of a committed `study.csv` (the columns [`csv()`] writes).
pub fn rows_from_csv(text: &str) -> Result<Vec<Row>, String> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .ok_or_else(|| format!("study.csv has no column {n}"))
    };
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        let get = |n: &str| -> Result<&str, String> { Ok(rec.get(col(n)?).unwrap_or("")) };
        let num = |n: &str| -> Result<f64, String> {
            let t = get(n)?;
            if t.is_empty() {
                return Ok(f64::NAN);
            }
            t.parse::<f64>().map_err(|e| format!("{n} = {t}: {e}"))
        };
        let int = |n: &str| -> Result<u64, String> {
            get(n)?.parse::<u64>().map_err(|e| format!("{n}: {e}"))
        };
        let flag = |n: &str| -> Result<bool, String> { Ok(get(n)? == "true") };
        let m = crate::integrators::find(get("method")?).map_err(|e| e.to_string())?;
        let adaptive = flag("adaptive")?;
        out.push(Row {
            method: m.info.name,
            order: int("order")? as u32,
            adaptive,
            implicit: flag("implicit")?,
            baseline: flag("baseline")?,
            // The filled column is the knob: `rk4-contact` is adaptive and refined by dt
            // (studies written before it was kept an rtol, and still read back).
            knob: if !get("rtol")?.is_empty() {
                super::problem::Knob::Rtol(num("rtol")?)
            } else {
                super::problem::Knob::Dt(num("dt")?)
            },
            steps: int("steps")?,
            rejected_steps: int("rejected_steps")?,
            force_evaluations: int("force_evaluations")?,
            jacobian_evaluations: int("jacobian_evaluations")?,
            lu_factorisations: int("lu_factorisations")?,
            wall_seconds: num("wall_seconds")?,
            cpu_seconds: num("cpu_seconds")?,
            errors: [
                num("arrival_error")?,
                num("peak_error")?,
                num("state_error")?,
                num("energy_error")?,
            ],
            flags: [
                flag("arrival_flag")?,
                flag("peak_flag")?,
                flag("state_flag")?,
                false,
            ],
            status: get("status")?.to_string(),
        });
    }
    Ok(out)
}

/// Redraw a study directory's figure from its committed `study.csv` and `reference.csv`
/// (arrival error; the flag line from the finest reference level's arrival uncertainty), and
/// write the "which method for which tolerance" table of `targets` into `which_method.md`,
/// without running anything. Returns the names written.
pub fn redraw(dir: &Path, title: &str, targets: &[f64]) -> Result<Vec<String>, super::StudyError> {
    let read = |n: &str| {
        std::fs::read_to_string(dir.join(n)).map_err(|e| super::StudyError::Write {
            name: dir.join(n).display().to_string(),
            message: e.to_string(),
        })
    };
    let bad = |n: &str, m: String| super::StudyError::Write {
        name: dir.join(n).display().to_string(),
        message: m,
    };
    let rows = rows_from_csv(&read("study.csv")?).map_err(|m| bad("study.csv", m))?;
    let refs = read("reference.csv")?;
    let floor = {
        let mut r = csv::Reader::from_reader(refs.as_bytes());
        let h = r
            .headers()
            .map_err(|e| bad("reference.csv", e.to_string()))?
            .clone();
        let i = h
            .iter()
            .position(|c| c == "uncertainty_arrival")
            .ok_or_else(|| bad("reference.csv", "no column uncertainty_arrival".into()))?;
        let last = r
            .records()
            .filter_map(|x| x.ok())
            .last()
            .ok_or_else(|| bad("reference.csv", "no level".into()))?;
        10.0 * last[i].parse::<f64>().unwrap_or(f64::NAN)
    };
    let o = Observable::Arrival;
    let fig = diagram_with_floor("work_precision", title, &rows, floor, o);
    let mut names = fig.write(dir).map_err(super::StudyError::Figure)?;
    let mut names_m: Vec<&'static str> = Vec::new();
    for r in rows.iter().filter(|r| !r.baseline) {
        if !names_m.contains(&r.method) {
            names_m.push(r.method);
        }
    }
    let winners: Vec<Winner> = targets
        .iter()
        .map(|&eps| {
            let cands: Vec<super::Candidate> = names_m
                .iter()
                .filter_map(|&m| {
                    use super::grid::{cost_to_reach, knob_to_reach, Cost};
                    Some(super::Candidate {
                        method: m,
                        evals: cost_to_reach(&rows, m, o, eps, Cost::ForceEvaluations)?,
                        cpu: cost_to_reach(&rows, m, o, eps, Cost::CpuSeconds)?,
                        knob: rows
                            .iter()
                            .find(|r| r.method == m)?
                            .knob
                            .with(knob_to_reach(&rows, m, o, eps)?),
                    })
                })
                .collect();
            let best = cands.iter().min_by(|a, b| a.cpu.total_cmp(&b.cpu)).cloned();
            let fewest = cands
                .iter()
                .min_by(|a, b| a.evals.total_cmp(&b.evals))
                .cloned();
            Winner {
                target: eps,
                fewest_evals: fewest
                    .as_ref()
                    .map(|c| format!("{} ({:.2e})", c.method, c.evals)),
                fewest,
                best,
                confirmed: None,
                baseline_meets: false,
                baseline_error: f64::NAN,
                factor_evals: f64::NAN,
                factor_cpu: f64::NAN,
                baseline_line: None,
                line_factor: (f64::NAN, f64::NAN),
            }
        })
        .collect();
    let mut md = Markdown::new();
    md.heading(1, &format!("{title}: which method for which tolerance"));
    md.para("Generated by `granchain report study` from this directory's study.csv (arrival error; no run repeated): at each target the method of fewest force evaluations and the method of least CPU time, each with the setting to use, interpolated log-log along each method's line from the point after which every point meets the target (flagged points not used). Evaluations do not depend on the machine; the CPU times are those measured when the study ran. The figure work_precision.{svg,png}: one row of panels per family, the grey staircase the Pareto front over all methods, the same axes in every panel (rounded out to half decades).");
    which_method_table(&mut md, &winners);
    let which = dir.join("which_method.md");
    write_atomic(&which, md.as_str().as_bytes()).map_err(|e| super::StudyError::Write {
        name: which.display().to_string(),
        message: e.to_string(),
    })?;
    names.push("which_method.md".into());
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::decades;

    /// The CPU axis of the paper-chain study (10^-2.68 to 10^2.13 s) ends within half a
    /// decade of the data at both ends, and every value is inside.
    #[test]
    fn axis_ends_within_half_a_decade_of_the_data() {
        let data = [-2.68, 0.4, 2.13];
        let (lo, hi) = decades(data.iter().copied()).unwrap();
        assert_eq!((lo, hi), (-3.0, 2.5));
        assert!(data.iter().all(|&x| lo <= x && x <= hi));
        assert!(-2.68 - lo < 0.5 && hi - 2.13 < 0.5);
        // Values on a half decade are not padded; one value gets half a decade.
        assert_eq!(decades([3.0, 7.5].into_iter()), Some((3.0, 7.5)));
        assert_eq!(decades([2.0].into_iter()), Some((2.0, 2.5)));
        assert_eq!(decades([f64::NAN].into_iter()), None);
    }
}
