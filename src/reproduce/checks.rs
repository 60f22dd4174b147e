//! A reproduction's checks of its own choices: the quantities its report rests on, from a
//! rerun with one choice changed (a longer chain, a smaller step), against the main run.

use crate::output::csv_text;
use crate::report::Markdown;

/// One quantity of one check run against the main run of the same case.
#[derive(Debug, Clone)]
pub struct CheckRow {
    /// The kind of check, e.g. `boundary` or `accuracy`.
    pub check: &'static str,
    /// The case's parameter (e.g. the mass ratio gamma).
    pub case: f64,
    /// The quantity, e.g. `time_100`.
    pub quantity: String,
    /// Its value in the check run.
    pub value: f64,
    /// Its value in the main run.
    pub reference: f64,
    /// The relative difference (see [`rel`], or a paper's own scale).
    pub rel: f64,
}

impl CheckRow {
    /// A row whose difference is [`rel`]`(value, reference)`.
    pub fn new(
        check: &'static str,
        case: f64,
        quantity: String,
        value: f64,
        reference: f64,
    ) -> Self {
        CheckRow {
            check,
            case,
            quantity,
            value,
            reference,
            rel: rel(value, reference),
        }
    }
}

/// Relative difference `|a - b| / |b|`, and 0 when the two are equal (also when both are 0).
pub fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs()
    }
}

/// Whether two parameter values name the same case (equal within 1e-9).
pub fn same(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// `checks.csv`: columns `check, <parameter>, quantity, value, reference,
/// relative_difference`.
pub fn checks_csv(rows: &[CheckRow], parameter: &str) -> String {
    csv_text(
        &[
            "check",
            parameter,
            "quantity",
            "value",
            "reference",
            "relative_difference",
        ],
        rows.iter()
            .map(|c| (c.check, c.case, &c.quantity, c.value, c.reference, c.rel)),
    )
}

/// A table of the relative differences of the `kind` checks (a row per quantity, a column
/// per case, headed `<parameter> <value>`) and the largest of them.
pub fn check_table(m: &mut Markdown, checks: &[CheckRow], kind: &str, parameter: &str) {
    let rows: Vec<&CheckRow> = checks.iter().filter(|c| c.check == kind).collect();
    if rows.is_empty() {
        return;
    }
    let mut cases: Vec<f64> = Vec::new();
    for r in &rows {
        if !cases.iter().any(|&g| same(g, r.case)) {
            cases.push(r.case);
        }
    }
    let mut quantities: Vec<&str> = Vec::new();
    for r in &rows {
        if !quantities.contains(&r.quantity.as_str()) {
            quantities.push(&r.quantity);
        }
    }
    let mut header = vec!["quantity".to_string()];
    header.extend(cases.iter().map(|g| format!("{parameter} {g}")));
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    let table: Vec<Vec<String>> = quantities
        .iter()
        .map(|q| {
            let mut row = vec![q.to_string()];
            for &g in &cases {
                let r = rows
                    .iter()
                    .find(|r| r.quantity == *q && same(r.case, g))
                    .unwrap();
                row.push(format!("{:.1e}", r.rel));
            }
            row
        })
        .collect();
    m.table(&h, &table);
    let worst = rows.iter().map(|r| r.rel).fold(0.0f64, f64::max);
    m.para(&format!(
        "Largest relative difference: {worst:.1e} (checks.csv has the values)."
    ));
}
