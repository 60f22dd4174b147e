//! A claim of a paper as a reproduction tests it: the paper's statement, the measure and the
//! criterion, the numbers, and the verdict; with the CSV and the report section every paper
//! writes from its claims.

use crate::output::csv_text;
use crate::report::Markdown;
use serde::Serialize;

/// One tested claim of a paper.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// Short id, e.g. `4b`.
    pub id: String,
    /// The paper's figures the claim is about, e.g. `2(a), 4`.
    pub figure: String,
    /// The paper's statement.
    pub claim: String,
    /// The measure and the criterion.
    pub test: String,
    /// The numbers.
    pub result: String,
    /// Whether the numbers meet the criterion.
    pub agrees: bool,
}

impl Claim {
    /// `agrees` or `does not agree`.
    pub fn verdict(&self) -> &'static str {
        if self.agrees {
            "agrees"
        } else {
            "does not agree"
        }
    }
}

/// `claims.csv`: one row per claim, columns `id, figure, claim, test, result, verdict`.
pub fn claims_csv(claims: &[Claim]) -> String {
    csv_text(
        &["id", "figure", "claim", "test", "result", "verdict"],
        claims
            .iter()
            .map(|c| (&c.id, &c.figure, &c.claim, &c.test, &c.result, c.verdict())),
    )
}

/// The report's "Verdicts" section: a table of every claim with its result and verdict, then
/// how each is tested.
pub fn write_verdicts(m: &mut Markdown, claims: &[Claim]) {
    m.heading(2, "Verdicts");
    let rows: Vec<Vec<String>> = claims
        .iter()
        .map(|c| {
            vec![
                c.id.clone(),
                c.figure.clone(),
                c.claim.clone(),
                c.result.clone(),
                c.verdict().to_string(),
            ]
        })
        .collect();
    m.table(
        &["#", "Fig.", "claim of the paper", "result", "verdict"],
        &rows,
    );
    m.para("How each claim is tested (measure and criterion):");
    let tests: Vec<String> = claims
        .iter()
        .map(|c| format!("**{}**: {}", c.id, c.test))
        .collect();
    m.bullets(&tests);
}
