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

/// The text of `study.csv`: one row per run; dt empty for adaptive methods, rtol empty for
/// fixed-step ones; errors NaN for failed runs.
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
                format!("{:.3}", r.cpu_seconds),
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
                format!("{:.3}", c.cpu),
                w.confirmed.as_ref().map_or("-".into(), |r| e(r.0)),
                w.confirmed
                    .as_ref()
                    .map_or("-".into(), |r| format!("{:.3}", r.1)),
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

const MARKERS: [Marker; 5] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
];

/// The work-precision diagram: log10 of the error in `o` against log10 of force evaluations
/// (left) and of CPU seconds (right); filled markers usable points, open markers flagged ones,
/// the grey line 10x the reference's uncertainty, the big square the config's own setting.
pub fn diagram(
    stem: &str,
    title: &str,
    rows: &[Row],
    reference: &Reference,
    o: Observable,
) -> Figure {
    let mut names: Vec<&'static str> = Vec::new();
    for r in rows.iter().filter(|r| !r.baseline) {
        if !names.contains(&r.method) {
            names.push(r.method);
        }
    }
    let panel = |cost_name: &str, cost: fn(&Row) -> f64| {
        let mut series = Vec::new();
        for (i, name) in names.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let marker = MARKERS[(i / PALETTE.len()) % MARKERS.len()];
            let pts = |flagged: bool| -> Vec<(f64, f64)> {
                rows.iter()
                    .filter(|r| !r.baseline && r.method == *name && r.ok())
                    .filter(|r| r.error(o).is_finite() && r.error(o) > 0.0 && cost(r) > 0.0)
                    .filter(|r| r.flagged(o) == flagged)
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
        for b in rows
            .iter()
            .filter(|r| r.baseline && r.ok() && r.error(o) > 0.0)
        {
            series.push(Series::new(
                format!("config: {} {}", b.method, b.knob.label()),
                PALETTE[0],
                Style::Markers {
                    marker: Marker::Square,
                    filled: false,
                    size: 8,
                },
                vec![(cost(b).log10(), b.error(o).log10())],
            ));
        }
        let floor = 10.0 * reference.uncertainty_of(o);
        if o.needs_reference() && floor > 0.0 && floor.is_finite() {
            let xs: Vec<f64> = series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .collect();
            let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |m, &x| {
                (m.0.min(x), m.1.max(x))
            });
            if lo.is_finite() {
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
        }
        // Room on the right for the legend (about 20 entries): the lower left, where the
        // legend used to sit, is exactly where the best methods' lines end.
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |m, x| {
                (m.0.min(x), m.1.max(x))
            });
        let x_range = (lo.is_finite() && hi > lo).then(|| {
            let span = hi - lo;
            (lo - 0.04 * span, hi + 0.6 * span)
        });
        Panel {
            title: format!("{title}: {} error vs {cost_name}", o.name()),
            x: Axis::new(format!("log10 {cost_name}"), x_range),
            y: Axis::new(format!("log10 relative {} error", o.name()), None),
            series,
            legend: LegendAt::UpperRight,
        }
    };
    Figure {
        stem: stem.into(),
        panels: vec![
            panel("force evaluations", |r| r.force_evaluations as f64),
            panel("CPU seconds", |r| r.cpu_seconds),
        ],
        columns: 2,
        panel_size: (1000, 680),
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
