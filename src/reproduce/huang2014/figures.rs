//! The paper's Figs. 2-6 redrawn (SVG and PNG) and the data behind each as CSV, plus the
//! scattering measure.

use super::measures::{loss_per_100, Analysis};
use crate::report::figure::{LegendAt, GREY, PALETTE};
use crate::report::{Axis, Figure, Marker, Panel, Series, Style};
use crate::reproduce::files::Files;
use crate::reproduce::ReproduceError;
use crate::theory::bca;

fn panel(title: String, x: Axis, y: Axis, series: Vec<Series>, legend: LegendAt) -> Panel {
    Panel {
        title,
        x,
        y,
        series,
        legend,
    }
}

const SHAPES: [Marker; 4] = [
    Marker::Square,
    Marker::Circle,
    Marker::TriangleUp,
    Marker::TriangleDown,
];

/// Write every figure with its CSV, and scattering.csv.
pub fn write_figures(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    fig2_snapshots(a, files)?;
    fig3_velocity_time(a, files)?;
    fig4_peak_velocity(a, files)?;
    fig5_speed(a, files)?;
    fig6_travel_time(a, files)?;
    scattering(a, files)?;
    Ok(())
}

/// Heavy (odd) or light (even) bead.
fn kind(j: usize) -> &'static str {
    if j % 2 == 1 {
        "heavy"
    } else {
        "light"
    }
}

/// Fig. 2: the velocity of every bead at the instants the leading peak reaches the snapshot beads.
fn fig2_snapshots(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    let p = a.plan;
    let last = p.last_bead();
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for &g in &p.profile_gammas {
        let r = a.at(g);
        let mut series = Vec::new();
        for (k, &b) in p.snapshot_beads.iter().enumerate() {
            let Some(s) = r.snapshot(b) else { continue };
            for (i, &v) in s.v.iter().enumerate().take(last) {
                rows.push((g, b, s.time, i + 1, v));
            }
            let pts =
                s.v.iter()
                    .enumerate()
                    .take(b + 15)
                    .map(|(i, &v)| ((i + 1) as f64, v))
                    .collect();
            series.push(Series::new(
                format!("peak at bead {b} (t = {:.3} ms)", 1e3 * s.time),
                PALETTE[k + 1],
                Style::LineMarkers {
                    width: 1,
                    marker: Marker::Circle,
                    filled: true,
                    size: 2,
                },
                pts,
            ));
        }
        let xmax = (*p.snapshot_beads.last().unwrap() + 15) as f64;
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("bead index", Some((0.0, xmax))),
            Axis::new("velocity (m/s)", None),
            series,
            LegendAt::UpperLeft,
        ));
    }
    files.csv(
        "fig2_snapshots.csv",
        &["gamma", "snapshot_bead", "time", "bead", "velocity"],
        rows,
    )?;
    files.figure(&Figure {
        stem: "fig2_snapshots".into(),
        panels,
        columns: 1,
        panel_size: (900, 380),
    })?;
    Ok(())
}

/// Fig. 3: velocity against time of the snapshot beads.
fn fig3_velocity_time(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    let p = a.plan;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut panels = Vec::new();
    for &g in &p.profile_gammas {
        let r = a.at(g);
        let Some(s) = &r.series else { continue };
        let n = s
            .time
            .iter()
            .take_while(|&&t| t <= p.series_end * (1.0 + 1e-12))
            .count();
        for k in 0..n {
            let mut row = vec![g, s.time[k]];
            row.extend(&s.velocity[k]);
            rows.push(row);
        }
        let series = s
            .beads
            .iter()
            .enumerate()
            .map(|(c, &b)| {
                Series::new(
                    format!("bead {} ({})", b + 1, kind(b + 1)),
                    PALETTE[c + 1],
                    Style::Line {
                        width: 2,
                        dashed: false,
                    },
                    (0..n)
                        .map(|k| (1e3 * s.time[k], s.velocity[k][c]))
                        .collect(),
                )
            })
            .collect();
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("time (ms)", Some((0.0, 1e3 * p.series_end))),
            Axis::new("velocity (m/s)", None),
            series,
            LegendAt::UpperRight,
        ));
    }
    let mut header = vec!["gamma".to_string(), "time".to_string()];
    header.extend(p.snapshot_beads.iter().map(|b| format!("v_{b}")));
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    files.csv("fig3_velocity_time.csv", &h, rows)?;
    files.figure(&Figure {
        stem: "fig3_velocity_time".into(),
        panels,
        columns: 1,
        panel_size: (900, 380),
    })?;
    Ok(())
}

/// Fig. 4: the amplitude of every bead, with the largest peaks and the BCA.
fn fig4_peak_velocity(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    let p = a.plan;
    let last = p.last_bead();
    let mono = a.at(1.0);
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mono_pts: Vec<(f64, f64)> = (1..=last).map(|j| (j as f64, mono.v(j))).collect();
    for &g in p.peak_gammas.iter().chain(std::iter::once(&1.0)) {
        let r = a.at(g);
        let b = bca::alternating_peaks(g, last, r.v(1));
        for j in 1..=last {
            rows.push((
                g,
                j,
                kind(j),
                r.v(j),
                r.t(j),
                r.v_largest(j),
                r.t_largest(j),
                b[j - 1],
            ));
        }
    }
    for &g in &p.peak_gammas {
        let r = a.at(g);
        let b = bca::alternating_peaks(g, last, r.v(1));
        let pts = |odd: bool| {
            (1..=last)
                .filter(|j| (j % 2 == 1) == odd)
                .map(|j| (j as f64, r.v(j)))
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series::new(
                "heavy beads",
                PALETTE[1],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: true,
                    size: 3,
                },
                pts(true),
            ),
            Series::new(
                "light beads",
                PALETTE[2],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: false,
                    size: 3,
                },
                pts(false),
            ),
            Series::new(
                "gamma = 1",
                PALETTE[0],
                Style::Line {
                    width: 1,
                    dashed: true,
                },
                mono_pts.clone(),
            ),
            Series::new(
                "largest peak, where not the first",
                PALETTE[3],
                Style::Markers {
                    marker: Marker::Diamond,
                    filled: false,
                    size: 3,
                },
                (1..=last)
                    .filter(|&j| r.v_largest(j) > r.v(j) * (1.0 + 1e-9))
                    .map(|j| (j as f64, r.v_largest(j)))
                    .collect(),
            ),
            Series::new(
                "BCA v_(k+1) = 2 v_k/(1+s)",
                GREY,
                Style::Line {
                    width: 1,
                    dashed: false,
                },
                (1..=last).map(|j| (j as f64, b[j - 1])).collect(),
            ),
        ];
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("bead index", Some((0.0, last as f64 + 1.0))),
            Axis::new("peak velocity (m/s)", Some((0.0, 1.2))),
            series,
            LegendAt::UpperRight,
        ));
    }
    files.csv(
        "fig4_peak_velocity.csv",
        &[
            "gamma",
            "bead",
            "kind",
            "peak_velocity",
            "peak_time",
            "largest_peak_velocity",
            "largest_peak_time",
            "bca_velocity",
        ],
        rows,
    )?;
    files.figure(&Figure {
        stem: "fig4_peak_velocity".into(),
        panels,
        columns: 1,
        panel_size: (900, 380),
    })?;
    Ok(())
}

/// Fig. 5: the pulse speed across every pair.
fn fig5_speed(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    let p = a.plan;
    let last = p.last_bead();
    let mono = a.at(1.0);
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for &g in p.peak_gammas.iter().chain(std::iter::once(&1.0)) {
        let r = a.at(g);
        for j in 1..last {
            let iface = if g == 1.0 {
                "mono"
            } else if j % 2 == 1 {
                "H->L"
            } else {
                "L->H"
            };
            rows.push((g, j, iface, r.t(j + 1) - r.t(j), r.speed(j, a.radius)));
        }
    }
    let mono_speed: Vec<(f64, f64)> = (1..last)
        .map(|j| (j as f64, mono.speed(j, a.radius)))
        .collect();
    for &g in &p.peak_gammas {
        let r = a.at(g);
        let pts = |odd: bool| {
            (1..last)
                .filter(|j| (j % 2 == 1) == odd)
                .map(|j| (j as f64, r.speed(j, a.radius)))
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series::new(
                "heavy -> light",
                PALETTE[1],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: true,
                    size: 3,
                },
                pts(true),
            ),
            Series::new(
                "light -> heavy",
                PALETTE[2],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: false,
                    size: 3,
                },
                pts(false),
            ),
            Series::new(
                "gamma = 1",
                PALETTE[0],
                Style::Line {
                    width: 1,
                    dashed: true,
                },
                mono_speed.clone(),
            ),
        ];
        // Range from the near window on (the formed pulse) with room for the legend; the first pairs,
        // where the pulse forms (and at small gamma a light bead's first hump precedes the
        // heavy bead's peak, so Delta t < 0), may fall outside; they are in the CSV.
        let sp: Vec<f64> = (p.near_pairs.0..last)
            .map(|j| r.speed(j, a.radius))
            .chain((p.near_pairs.0..last).map(|j| mono.speed(j, a.radius)))
            .collect();
        let (lo, hi) = sp.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |m, &x| {
            (m.0.min(x), m.1.max(x))
        });
        let span = hi - lo;
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("pair (j, j+1): bead index j", Some((0.0, last as f64))),
            Axis::new(
                "v_SW = 2R/Delta t (m/s)",
                Some((lo - 0.15 * span, hi + 0.5 * span)),
            ),
            series,
            LegendAt::UpperRight,
        ));
    }
    files.csv(
        "fig5_speed.csv",
        &["gamma", "pair", "interface", "delta_t", "speed"],
        rows,
    )?;
    files.figure(&Figure {
        stem: "fig5_speed".into(),
        panels,
        columns: 1,
        panel_size: (900, 380),
    })?;
    Ok(())
}

/// Fig. 6: travel times against gamma.
fn fig6_travel_time(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    let p = a.plan;
    let last = p.last_bead();
    let mut rows = Vec::new();
    for r in &a.main {
        for &b in &p.travel_beads {
            rows.push((r.gamma, b, r.t(b), r.t_largest(b)));
        }
    }
    files.csv(
        "fig6_travel_time.csv",
        &["gamma", "bead", "time", "largest_peak_time"],
        rows,
    )?;
    let mut series = Vec::new();
    for (k, &b) in p.travel_beads.iter().enumerate() {
        let c = PALETTE[k + 1];
        let m = SHAPES[k % SHAPES.len()];
        series.push(Series::new(
            format!("bead {b}: arrival (first peak)"),
            c,
            Style::LineMarkers {
                width: 1,
                marker: m,
                filled: true,
                size: 4,
            },
            a.main.iter().map(|r| (r.gamma, 1e3 * r.t(b))).collect(),
        ));
        series.push(Series::new(
            format!("bead {b}: largest peak"),
            c,
            Style::Markers {
                marker: m,
                filled: false,
                size: 6,
            },
            a.main
                .iter()
                .map(|r| (r.gamma, 1e3 * r.t_largest(b)))
                .collect(),
        ));
    }
    let tmax = a
        .main
        .iter()
        .map(|r| r.t_largest(last).max(r.t(last)))
        .fold(0.0f64, f64::max);
    let fig6 = Figure {
        stem: "fig6_travel_time".into(),
        panels: vec![panel(
            "travel time from the struck bead".into(),
            Axis::new("mass ratio gamma = m_light / m_heavy", Some((0.0, 1.02))),
            Axis::new("time (ms)", Some((0.0, 1e3 * tmax * 1.45))),
            series,
            LegendAt::UpperLeft,
        )],
        columns: 1,
        panel_size: (900, 640),
    };
    files.figure(&fig6)?;
    Ok(())
}

/// scattering.csv: the amplitude loss per 100 beads for every gamma.
fn scattering(a: &Analysis, files: &mut Files) -> Result<(), ReproduceError> {
    let p = a.plan;
    let rows: Vec<(f64, f64, f64, f64)> = a
        .main
        .iter()
        .map(|r| {
            (
                r.gamma,
                r.v(p.loss_beads.0),
                r.v(p.loss_beads.1),
                loss_per_100(r, p.loss_beads),
            )
        })
        .collect();
    files.csv(
        "scattering.csv",
        &["gamma", "v_from", "v_to", "loss_per_100_beads"],
        rows,
    )?;
    Ok(())
}
