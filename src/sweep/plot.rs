//! `granchain report sweep DIR --x AXIS --y OBSERVABLE`: a collected observable against an
//! axis, one curve per combination of the other axes, as SVG and PNG.

use super::SweepError;
use crate::report::figure::{Axis, Figure, LegendAt, Marker, Panel, Series, Style, PALETTE};
use std::path::PathBuf;

/// What to plot: the library form of `granchain report sweep`'s options.
#[derive(Debug, Clone, Default)]
pub struct PlotOptions {
    /// The sweep directory (after collecting).
    pub dir: PathBuf,
    /// The axis (or any column) on the horizontal axis, e.g. `chain.gamma`.
    pub x: String,
    /// The observable column(s) to plot, one panel each.
    pub y: Vec<String>,
    /// Output directory; `None`: `DIR/plots`.
    pub out: Option<PathBuf>,
    /// File name stem; `None`: `<y>-vs-<x>`.
    pub name: Option<String>,
    /// Figure title; `None`: the sweep directory's name.
    pub title: Option<String>,
}

/// Where a plot went and what failed, with the exit-code class of the failure.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum PlotError {
    /// Bad input: no sweep, not collected, an unknown column.
    #[error(transparent)]
    Input(SweepError),
    /// The figure could not be drawn or written.
    #[error(transparent)]
    Write(SweepError),
}

/// Label and scale factor of a column for plotting.
fn label(col: &str) -> (String, f64) {
    if col.starts_with("arrival_time_") || col == "end_time" {
        (format!("{col} (ms)"), 1e3)
    } else if col.contains("velocity") {
        (format!("{col} (m/s)"), 1.0)
    } else if col == "chain.gamma" {
        ("mass ratio gamma = m_light / m_heavy".into(), 1.0)
    } else if col == "integrator.dt" {
        ("dt (s)".into(), 1.0)
    } else {
        (col.to_string(), 1.0)
    }
}

/// Draw a collected observable against an axis (SVG and PNG); returns the files written.
pub fn plot(a: &PlotOptions) -> Result<Vec<PathBuf>, PlotError> {
    let input = PlotError::Input;
    let m = super::dir::read_manifest(&a.dir).map_err(input)?;
    let csv_path = a.dir.join("sweep.csv");
    let mut rd = csv::Reader::from_path(&csv_path).map_err(|e| {
        input(SweepError::NotCollected {
            path: csv_path.clone(),
            dir: a.dir.clone(),
            message: e.to_string(),
        })
    })?;
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| input(SweepError::Table(e.to_string())))?
        .iter()
        .map(String::from)
        .collect();
    let col = |name: &str| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            let names: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
            input(SweepError::NoColumn {
                path: csv_path.clone(),
                name: name.to_string(),
                closest: crate::suggest::closest(name, &names).map(|s| s.to_string()),
                columns: header.clone(),
            })
        })
    };
    let xi = col(&a.x)?;
    let yis: Vec<usize> = a.y.iter().map(|y| col(y)).collect::<Result<_, _>>()?;
    let others: Vec<usize> = m
        .axes
        .iter()
        .filter(|k| **k != a.x)
        .map(|k| col(k))
        .collect::<Result<_, _>>()?;
    let rows: Vec<Vec<String>> = rd
        .records()
        .map(|r| r.map(|r| r.iter().map(String::from).collect()))
        .collect::<Result<_, _>>()
        .map_err(|e| input(SweepError::Table(e.to_string())))?;
    let (xlabel, xs) = label(&a.x);
    let mut panels = Vec::new();
    for (&yi, yname) in yis.iter().zip(&a.y) {
        let (ylabel, ys) = label(yname);
        // One series per combination of the other axes, in order of first appearance.
        let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for r in &rows {
            let key = others
                .iter()
                .map(|&k| format!("{} = {}", header[k], r[k]))
                .collect::<Vec<_>>()
                .join(", ");
            let (Ok(x), Ok(y)) = (r[xi].parse::<f64>(), r[yi].parse::<f64>()) else {
                continue;
            };
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, p)) => p.push((x * xs, y * ys)),
                None => groups.push((key, vec![(x * xs, y * ys)])),
            }
        }
        let series = groups
            .into_iter()
            .enumerate()
            .map(|(i, (k, mut p))| {
                p.sort_by(|a, b| a.0.total_cmp(&b.0));
                let mut s = Series::new(
                    if k.is_empty() { yname.clone() } else { k },
                    PALETTE[i % PALETTE.len()],
                    Style::LineMarkers {
                        width: 1,
                        marker: Marker::Circle,
                        filled: true,
                        size: 3,
                    },
                    p,
                );
                if others.is_empty() {
                    s.label = None;
                }
                s
            })
            .collect();
        panels.push(Panel {
            title: a.title.clone().unwrap_or_else(|| {
                a.dir
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            }),
            x: Axis::new(xlabel.clone(), None),
            y: Axis::new(ylabel, None),
            series,
            legend: LegendAt::UpperRight,
        });
    }
    let stem = a
        .name
        .clone()
        .unwrap_or_else(|| format!("{}-vs-{}", a.y.join("+"), a.x).replace('.', "_"));
    let out = a.out.clone().unwrap_or_else(|| a.dir.join("plots"));
    let fig = Figure {
        stem,
        columns: 1,
        panel_size: (900, 520),
        panels,
    };
    let names = fig
        .write(&out)
        .map_err(|e| PlotError::Write(SweepError::Figure(e)))?;
    Ok(names.into_iter().map(|n| out.join(n)).collect())
}
