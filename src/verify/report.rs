//! The report of one verification: `report.md` (setup, the table of checks with verdicts,
//! the recognised causes) and the figure `verify.svg`/`.png` (the probe bead's velocity in
//! both codes, their difference, and the force-overlap relation the engine applied).

use super::{Row, Verification};
use crate::report::figure::{LegendAt, PALETTE};
use crate::report::{Axis, Figure, Markdown, Panel, Series, Style};
use std::path::{Path, PathBuf};

/// A number for a table cell.
pub fn cell(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_nan() {
        "NaN".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e5 {
        format!("{x:.6}")
    } else {
        format!("{x:.3e}")
    }
}

/// The table's header.
pub const HEADER: [&str; 8] = [
    "check",
    "quantity",
    "engine",
    "reference",
    "",
    "difference",
    "tolerance",
    "verdict",
];

/// One table row.
pub fn table_row(r: &Row) -> Vec<String> {
    vec![
        r.check.clone(),
        r.quantity.clone(),
        cell(r.engine),
        cell(r.reference),
        r.reference_kind.to_string(),
        cell(r.difference),
        cell(r.tolerance),
        if r.passed { "agree" } else { "DISAGREE" }.to_string(),
    ]
}

/// The markdown body (without figures) of `v`.
pub fn markdown(v: &Verification, title: &str, figure: Option<&str>) -> String {
    let mut md = Markdown::new();
    md.heading(1, title);
    let verdict = if v.agrees() {
        "**The engine agrees with granchain** on every check below."
    } else {
        "**The engine DISAGREES with granchain**: see the failed checks and the likely cause below."
    };
    md.para(verdict);
    md.para(&format!(
        "Dump `{}`, model from {}: {} beads, {} frames over {} steps of dt = {:e} s; contact \
         law F = k delta^{} with plane-strain modulus Y = E/(1-nu^2) = {:.6e} Pa{}. granchain \
         reran the first frame with velocity Verlet at dt and dt/2 in {:.2} s.",
        v.dump,
        v.source,
        v.beads,
        v.frames,
        v.steps,
        v.dt,
        v.exponent,
        v.plane_strain_modulus,
        if v.precompression > 0.0 {
            format!(
                ", precompression F0 = {:.6e} N (from the first frame's overlaps)",
                v.precompression
            )
        } else {
            String::new()
        },
        v.granchain_seconds
    ));
    let rows: Vec<Vec<String>> = v.rows.iter().map(table_row).collect();
    md.table(&HEADER, &rows);
    if !v.causes.is_empty() {
        md.heading(2, "Likely cause");
        let items: Vec<String> = v
            .causes
            .iter()
            .map(|c| format!("**{}**: {}", c.name, c.text))
            .collect();
        md.bullets(&items);
    }
    if !v.notes.is_empty() {
        md.heading(2, "Notes");
        md.bullets(&v.notes);
    }
    md.heading(2, "Where the tolerances come from");
    let items: Vec<String> = v
        .rows
        .iter()
        .map(|r| format!("{} / {}: {}", r.check, r.quantity, r.why))
        .collect();
    md.bullets(&items);
    if let Some(stem) = figure {
        md.para(&format!(
            "![granchain vs the engine]({stem}.svg)\n\nTop: velocity of bead {} in both codes. \
             Middle: their difference over the largest initial speed. Bottom: the force the \
             engine applied at contact 1 against its overlap, with granchain's law.",
            v.probe.bead
        ));
    }
    md.into_string()
}

/// The figure of `v` named `stem`.
pub fn figure(v: &Verification, stem: &str) -> Figure {
    let p = &v.probe;
    // At most about 1000 points per curve keeps the SVG small; the dump's frames are dense.
    let every = (p.time.len() / 1000).max(1);
    let ms = |t: f64| t * 1e3;
    let line = |w: u32, dashed: bool| Style::Line { width: w, dashed };
    let vel = Panel {
        title: format!("bead {}: velocity", p.bead),
        x: Axis::new("t (ms)", None),
        y: Axis::new("v (m/s)", None),
        series: vec![
            Series::new(
                "engine",
                PALETTE[2],
                line(3, false),
                p.time
                    .iter()
                    .zip(&p.engine)
                    .step_by(every)
                    .map(|(&t, &x)| (ms(t), x))
                    .collect(),
            ),
            Series::new(
                "granchain",
                PALETTE[0],
                line(1, true),
                p.time
                    .iter()
                    .zip(&p.granchain)
                    .step_by(every)
                    .map(|(&t, &x)| (ms(t), x))
                    .collect(),
            ),
        ],
        legend: LegendAt::UpperRight,
    };
    // Tick labels stay short: the difference is drawn in units of a power of ten.
    let d: Vec<f64> = p
        .engine
        .iter()
        .zip(&p.granchain)
        .map(|(&a, &b)| (a - b) / p.scale)
        .collect();
    let d_max = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let e10 = if d_max > 0.0 {
        d_max.log10().floor() as i32
    } else {
        0
    };
    let unit = 10f64.powi(e10);
    let diff = Panel {
        title: "engine - granchain".into(),
        x: Axis::new("t (ms)", None),
        y: Axis::new(format!("(v_engine - v_granchain)/v_max, 1e{e10}"), None),
        series: vec![Series::new(
            "difference",
            PALETTE[1],
            line(1, false),
            p.time
                .iter()
                .zip(&d)
                .step_by(every)
                .map(|(&t, &x)| (ms(t), x / unit))
                .collect(),
        )],
        legend: LegendAt::UpperRight,
    };
    let (k, n) = v.law.expected;
    let mut pts: Vec<(f64, f64)> = v.law.engine.iter().map(|&(d, f)| (d * 1e6, f)).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let d_hi = pts.iter().fold(0.0f64, |m, p| m.max(p.0));
    let theory: Vec<(f64, f64)> = (0..=50)
        .map(|i| {
            let d = d_hi * i as f64 / 50.0;
            (d, k * (d * 1e-6).powf(n))
        })
        .collect();
    // Thin the engine's points so the SVG stays small.
    let step = (pts.len() / 200).max(1);
    let pts: Vec<(f64, f64)> = pts.into_iter().step_by(step).collect();
    let law = Panel {
        title: "contact 1: force against overlap".into(),
        x: Axis::new("overlap (um)", None),
        y: Axis::new("force (N)", None),
        series: vec![
            Series::new(
                "engine (from the dump)",
                PALETTE[2],
                Style::Markers {
                    marker: crate::report::Marker::Circle,
                    filled: false,
                    size: 2,
                },
                pts,
            ),
            Series::new(
                format!("granchain k delta^{n}"),
                PALETTE[0],
                line(1, false),
                theory,
            ),
        ],
        legend: LegendAt::UpperLeft,
    };
    Figure {
        stem: stem.into(),
        panels: vec![vel, diff, law],
        columns: 1,
        panel_size: (760, 300),
    }
}

/// Write `report.md` and the figure into `dir`.
pub fn write(v: &Verification, dir: &Path, title: &str) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let files = figure(v, "verify").write(dir)?;
    let md = markdown(v, title, Some("verify"));
    let path = dir.join("report.md");
    crate::output::write_atomic(&path, md.as_bytes()).map_err(|e| e.to_string())?;
    let mut out = vec![path];
    out.extend(files.iter().map(|f| dir.join(f)));
    Ok(out)
}
