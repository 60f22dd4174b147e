//! The validation table: terminal text, `reports/validation.md` and `reports/validation.json`.

use super::case::Expect;
use serde::Serialize;

/// The outcome of one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The check came out as the case expects.
    Pass,
    /// It did not.
    Fail,
    /// The run or the measurement failed.
    Error,
}

/// One line of the table: one check of one case with one method.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Name of the case.
    pub case: String,
    /// Label of the check's observable.
    pub check: String,
    /// Where the reference comes from (theory name, `value` or `stored:<file>`).
    pub reference_source: String,
    /// Name of the method.
    pub method: String,
    /// The measured value (for a vector: at the worst bead), in the observable's unit.
    pub value: f64,
    /// The reference value, same unit and bead.
    pub reference: f64,
    /// Error of `value` against `reference`: relative or absolute as `tolerance_kind` says.
    pub error: f64,
    /// The tolerance the error is compared with.
    pub tolerance: f64,
    /// `rel` or `abs`.
    pub tolerance_kind: &'static str,
    /// What the check asserts (agree or disagree).
    pub expect: Expect,
    /// The outcome.
    pub verdict: Verdict,
    /// Details: worst bead of a vector, sweep points, the error message.
    pub note: String,
    /// Why the tolerance (from the case file).
    pub why: String,
    /// Wall time of the run(s) behind this row, s.
    pub seconds: f64,
}

impl Row {
    /// The verdict as printed, taking the expectation into account.
    pub fn verdict_text(&self) -> &'static str {
        match (self.verdict, self.expect) {
            (Verdict::Pass, Expect::Agree) => "pass",
            (Verdict::Pass, Expect::Disagree) => "pass (disagrees, as expected)",
            (Verdict::Fail, Expect::Agree) => "FAIL",
            (Verdict::Fail, Expect::Disagree) => "FAIL (agrees, expected to disagree)",
            (Verdict::Error, _) => "ERROR",
        }
    }
}

/// A number in 7 significant digits, plain when readable.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "-".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (6 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.6e}")
    }
}

fn short(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x.is_infinite() {
        "inf".into()
    } else {
        format!("{x:.2e}")
    }
}

/// The table as printed on the terminal.
pub fn table(rows: &[Row]) -> String {
    let head = [
        "case",
        "check",
        "against",
        "method",
        "value",
        "reference",
        "error",
        "tolerance",
        "verdict",
    ];
    let cells: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            [
                r.case.clone(),
                r.check.clone(),
                r.reference_source.clone(),
                r.method.clone(),
                num(r.value),
                num(r.reference),
                short(r.error),
                format!("{} {}", short(r.tolerance), r.tolerance_kind),
                r.verdict_text().to_string(),
            ]
        })
        .collect();
    let mut w: Vec<usize> = head.iter().map(|h| h.len()).collect();
    for c in &cells {
        for (i, s) in c.iter().enumerate() {
            w[i] = w[i].max(s.len());
        }
    }
    let line = |c: &[String]| {
        let mut s = String::new();
        for (i, x) in c.iter().enumerate() {
            if (4..8).contains(&i) {
                s += &format!("{:>1$}  ", x, w[i]);
            } else {
                s += &format!("{:<1$}  ", x, w[i]);
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut s = line(&head.map(String::from));
    s += &line(&w.iter().map(|n| "-".repeat(*n)).collect::<Vec<_>>());
    for c in &cells {
        s += &line(c);
    }
    for r in rows.iter().filter(|r| r.verdict != Verdict::Pass) {
        s += &format!("  {} / {} / {}: {}\n", r.case, r.check, r.method, r.note);
    }
    s
}

/// `reports/validation.md`.
pub fn markdown(rows: &[Row], summary: &str) -> String {
    let mut s = String::from("# granchain validation\n\n");
    s += summary;
    s += "\n\n| case | check | reference | method | value | reference value | error | tolerance | verdict | note |\n";
    s += "|---|---|---|---|---:|---:|---:|---:|---|---|\n";
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} {} | {} | {} |\n",
            r.case,
            r.check,
            r.reference_source,
            r.method,
            num(r.value),
            num(r.reference),
            short(r.error),
            short(r.tolerance),
            r.tolerance_kind,
            r.verdict_text(),
            r.note.replace('|', "/")
        );
    }
    s += "\n## Why each tolerance\n\n";
    let mut seen = std::collections::BTreeSet::new();
    for r in rows {
        if seen.insert((r.case.clone(), r.check.clone(), r.reference_source.clone())) {
            s += &format!(
                "- **{} / {}** vs {}: {}\n",
                r.case, r.check, r.reference_source, r.why
            );
        }
    }
    s
}

#[derive(Serialize)]
struct JsonReport<'a> {
    granchain_version: &'static str,
    git_commit: String,
    date: String,
    quick: bool,
    wall_seconds: f64,
    passed: bool,
    blessed: &'a [String],
    rows: &'a [Row],
}

/// `reports/validation.json` (NaN and infinities are written as null).
pub fn json(
    rows: &[Row],
    quick: bool,
    wall_seconds: f64,
    blessed: &[String],
    cases_dir: &std::path::Path,
) -> String {
    let r = JsonReport {
        granchain_version: env!("CARGO_PKG_VERSION"),
        git_commit: super::reference::git_commit(&cases_dir.join("x"), None),
        date: super::reference::utc_date(),
        quick,
        wall_seconds,
        passed: rows.iter().all(|r| r.verdict == Verdict::Pass),
        blessed,
        rows,
    };
    serde_json::to_string_pretty(&r).expect("report serialises") + "\n"
}
