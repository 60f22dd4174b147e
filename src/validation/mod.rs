//! The validation suite: `granchain validate`.
//!
//! Cases are data (`validation/cases/*.toml`, see [`case`]); each is run with every
//! registered method it applies to ([`crate::integrators::METHODS`], filtered by the case's
//! `[methods]`), in parallel; each check compares an observable ([`measure`]) with a
//! reference ([`mod@reference`]: a theory function, a value or a stored regression reference)
//! within the case's tolerance. The table goes to the terminal, `reports/validation.md` and
//! `reports/validation.json`. Stored references change only with `--bless`.

pub mod case;
pub mod independent;
pub mod measure;
pub mod reference;
pub mod report;

use crate::integrators::{MethodEntry, METHODS};
use crate::progress::Progress;
use case::{glob_match, Case, Expect, Observable};
use reference::{Ctx, StoredFile, Value};
use report::{Row, Verdict};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// What to validate: the library form of `granchain validate`'s options.
#[derive(Clone)]
pub struct Options {
    /// Only methods whose name matches (exact name or glob, e.g. `yoshida*`).
    pub method: Option<String>,
    /// Only cases whose file stem matches the glob (e.g. `two-body-*`).
    pub case: Option<String>,
    /// Only the quick subset (cases with `quick = true`).
    pub quick: bool,
    /// Rewrite stored references from this run (the changes are listed in the report).
    pub bless: bool,
    /// Directory of case files.
    pub cases: PathBuf,
    /// Directory of stored references.
    pub references: PathBuf,
    /// Where validation.md and validation.json are written.
    pub reports: PathBuf,
    /// Methods to validate; default the registry. Tests add deliberately wrong variants.
    pub methods: Vec<&'static MethodEntry>,
    /// A change applied to every resolved chain before it runs; `None` in normal use. Tests
    /// plant model defects with it (a stiffness without its 4/3, a mass from the wrong
    /// density) to show that the theory rows, whose references come from the case's inputs
    /// ([`independent`]), fail.
    pub model_defect: Option<fn(&mut crate::chain::Chain)>,
}

impl Default for Options {
    /// Every case of `validation/cases` with every registered method, references in
    /// `validation/reference`, reports in `reports` (paths relative to the working directory).
    fn default() -> Self {
        Options {
            method: None,
            case: None,
            quick: false,
            bless: false,
            cases: PathBuf::from("validation/cases"),
            references: PathBuf::from("validation/reference"),
            reports: PathBuf::from("reports"),
            methods: METHODS.iter().collect(),
            model_defect: None,
        }
    }
}

/// Why the suite could not run (bad input) or its reports could not be written.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ValidationError {
    /// Case files that could not be listed or read, one message each.
    #[error("{}", .0.join("\n"))]
    CaseFiles(Vec<String>),
    /// No case file matches the selection.
    #[error(
        "no case in {} matches{}{}",
        .dir.display(),
        .case.as_deref().map(|g| format!(" --case {g}")).unwrap_or_default(),
        if *.quick { " --quick" } else { "" }
    )]
    NoCase {
        /// The case directory.
        dir: PathBuf,
        /// The `--case` glob, if any.
        case: Option<String>,
        /// Only quick cases were asked for.
        quick: bool,
    },
    /// No method matches `--method`.
    #[error(
        "--method {pattern}: no such method; {}valid: {}",
        .closest.as_ref().map(|s| format!("did you mean `{s}`? ")).unwrap_or_default(),
        .valid.join(", ")
    )]
    UnknownMethod {
        /// The pattern given.
        pattern: String,
        /// The closest method name, if one is close.
        closest: Option<String>,
        /// Every method name.
        valid: Vec<String>,
    },
    /// A case with a stored reference selects more than one method.
    #[error(
        "{}: a case with a stored reference must select one method ([methods] include), it selects {}",
        .case.display(),
        .methods.join(", ")
    )]
    StoredNeedsOneMethod {
        /// The case file.
        case: PathBuf,
        /// The methods it selects.
        methods: Vec<String>,
    },
    /// A file (blessed reference or report) could not be written.
    #[error("{}: {message}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
}

/// What a suite run produced.
pub struct SuiteReport {
    /// One row per check, case and method.
    pub rows: Vec<Row>,
    /// Messages of `--bless` (what changed in which reference).
    pub blessed: Vec<String>,
    /// Wall-clock time of the suite, s.
    pub wall_seconds: f64,
    /// Whether only the quick subset ran.
    pub quick: bool,
}

impl SuiteReport {
    /// Whether there were checks and every one passed.
    pub fn passed(&self) -> bool {
        !self.rows.is_empty() && self.rows.iter().all(|r| r.verdict == Verdict::Pass)
    }
    /// The rows that did not pass (failed or errors).
    pub fn failures(&self) -> Vec<&Row> {
        self.rows
            .iter()
            .filter(|r| r.verdict != Verdict::Pass)
            .collect()
    }
    /// One line: quick or full suite, checks, passed, failed, wall time.
    pub fn summary(&self) -> String {
        let n = self.rows.len();
        let f = self.failures().len();
        format!(
            "{} suite: {} checks, {} passed, {} failed; wall time {:.1} s",
            if self.quick { "quick" } else { "full" },
            n,
            n - f,
            f,
            self.wall_seconds
        )
    }
}

/// One (case, method) run.
struct Job<'a> {
    case: &'a Case,
    method: &'static MethodEntry,
    defect: Option<fn(&mut crate::chain::Chain)>,
}

/// A check's measurement and, unless stored, its reference.
struct Outcome {
    case: usize,
    check: usize,
    method: &'static MethodEntry,
    measured: Result<Value, String>,
    reference: Option<Result<Value, String>>,
    note: String,
    seconds: f64,
    config: Option<crate::config::Config>,
}

/// Load the cases the options select. Errors are input errors (exit 2).
pub fn load_cases(args: &Options) -> Result<Vec<Case>, ValidationError> {
    let mut cases = Vec::new();
    let mut errors = Vec::new();
    for p in case::case_paths(&args.cases).map_err(|e| ValidationError::CaseFiles(vec![e]))? {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if args.case.as_deref().is_some_and(|g| !glob_match(g, stem)) {
            continue;
        }
        match case::load(&p) {
            Ok(c) if args.quick && !c.file.quick => {}
            Ok(c) => cases.push(c),
            Err(e) => errors.push(e),
        }
    }
    if !errors.is_empty() {
        return Err(ValidationError::CaseFiles(errors));
    }
    if cases.is_empty() {
        return Err(ValidationError::NoCase {
            dir: args.cases.clone(),
            case: args.case.clone(),
            quick: args.quick,
        });
    }
    Ok(cases)
}

/// Run the suite. `Err` is an input error (bad case file, unknown method); failed checks are
/// rows with a failing verdict.
pub fn run_suite(opts: &Options, progress: &dyn Progress) -> Result<SuiteReport, ValidationError> {
    let wall = Instant::now();
    let a = opts;
    let methods: Vec<&'static MethodEntry> = match &a.method {
        None => opts.methods.clone(),
        Some(g) => {
            let m: Vec<_> = opts
                .methods
                .iter()
                .copied()
                .filter(|m| glob_match(g, m.info.name))
                .collect();
            if m.is_empty() {
                let names: Vec<&str> = opts.methods.iter().map(|m| m.info.name).collect();
                return Err(ValidationError::UnknownMethod {
                    pattern: g.clone(),
                    closest: crate::suggest::closest(g, &names).map(|s| s.to_string()),
                    valid: names.iter().map(|s| s.to_string()).collect(),
                });
            }
            m
        }
    };
    let cases = load_cases(a)?;
    let mut jobs = Vec::new();
    for c in &cases {
        let ms = c.methods(&methods);
        if c.stored().is_some() && ms.len() > 1 {
            return Err(ValidationError::StoredNeedsOneMethod {
                case: c.path.clone(),
                methods: ms.iter().map(|m| m.info.name.to_string()).collect(),
            });
        }
        for m in ms {
            jobs.push(Job {
                case: c,
                method: m,
                defect: opts.model_defect,
            });
        }
    }
    let index: BTreeMap<&str, usize> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| (c.name.as_str(), i))
        .collect();
    let outcomes: Vec<Outcome> = crate::jobs::run_all(&jobs, "validate", progress, |j| {
        run_job(j, index[j.case.name.as_str()])
    })
    .into_iter()
    .flatten()
    .collect();

    // Stored references: compare, or bless first.
    let mut stored: BTreeMap<usize, Result<StoredFile, String>> = BTreeMap::new();
    let mut blessed = Vec::new();
    for (ci, c) in cases.iter().enumerate() {
        let Some(name) = c.stored() else { continue };
        let mine: Vec<&Outcome> = outcomes.iter().filter(|o| o.case == ci).collect();
        if mine.is_empty() {
            continue;
        }
        let old = StoredFile::load(&a.references, name);
        if a.bless {
            let mut values = BTreeMap::new();
            let mut failed = None;
            for o in &mine {
                match &o.measured {
                    Ok(Value::Vector(v)) => {
                        values.insert(c.checks[o.check].observable.label(), v.clone());
                    }
                    Ok(Value::Scalar(_)) => {}
                    Err(e) => failed = Some(e.clone()),
                }
            }
            if let Some(e) = failed {
                blessed.push(format!("{name}: not blessed, the run failed: {e}"));
            } else {
                let cfg = mine[0]
                    .config
                    .as_ref()
                    .expect("a stored case has a run config");
                let new = StoredFile::new(c, &mine[0].method.info, values, cfg, &a.references);
                let prev = old.as_ref().ok().and_then(|o| o.as_ref());
                let changes = new.changes_from(prev);
                if changes.is_empty() {
                    blessed.push(format!("{name}: unchanged"));
                    stored.insert(ci, Ok(prev.unwrap().clone()));
                } else {
                    let path = StoredFile::path(&a.references, name);
                    let text =
                        serde_json::to_string_pretty(&new).expect("reference serialises") + "\n";
                    crate::output::write_atomic(&path, text.as_bytes()).map_err(|e| {
                        // Each reference is written atomically: this one is as it was, those
                        // listed are the new ones, every other is as it was.
                        let written: Vec<&str> = blessed
                            .iter()
                            .filter_map(|b| b.split_once(": wrote ").map(|(_, p)| p))
                            .collect();
                        let written = if written.is_empty() {
                            "no stored reference was rewritten".to_string()
                        } else {
                            format!("stored references rewritten before: {}", written.join(", "))
                        };
                        ValidationError::Write {
                            path: path.clone(),
                            message: format!("{e}; this reference is left as it was; {written}"),
                        }
                    })?;
                    for ch in changes {
                        blessed.push(format!("{name}: {ch}"));
                    }
                    blessed.push(format!("{name}: wrote {}", path.display()));
                    stored.insert(ci, Ok(new));
                }
                continue;
            }
        }
        stored.insert(
            ci,
            match old {
                Ok(Some(f)) => Ok(f),
                Ok(None) => Err(format!(
                    "no stored reference {}; create it with `granchain validate --case {} --bless`",
                    StoredFile::path(&a.references, name).display(),
                    c.name
                )),
                Err(e) => Err(e.to_string()),
            },
        );
    }

    let mut rows: Vec<Row> = outcomes
        .iter()
        .map(|o| {
            let c = &cases[o.case];
            let check = &c.checks[o.check];
            let reference = match &o.reference {
                Some(r) => r.clone(),
                None => match &stored[&o.case] {
                    Ok(f) => {
                        let label = check.observable.label();
                        f.vector(&label).map(Value::Vector).ok_or_else(|| {
                            format!("the stored reference has no `{label}`; run with --bless to add it")
                        })
                    }
                    Err(e) => Err(e.clone()),
                },
            };
            compare(c, o, reference)
        })
        .collect();
    let order: BTreeMap<&str, usize> = opts
        .methods
        .iter()
        .enumerate()
        .map(|(i, m)| (m.info.name, i))
        .collect();
    rows.sort_by(|x, y| {
        (x.case.as_str(), order.get(x.method.as_str()))
            .cmp(&(y.case.as_str(), order.get(y.method.as_str())))
    });
    Ok(SuiteReport {
        rows,
        blessed,
        wall_seconds: wall.elapsed().as_secs_f64(),
        quick: a.quick,
    })
}

fn run_job(j: &Job, ci: usize) -> Vec<Outcome> {
    let case = j.case;
    let entry = j.method;
    let t0 = Instant::now();
    let mut out = Vec::new();
    let single: Vec<usize> = (0..case.checks.len())
        .filter(|&i| !case.checks[i].observable.is_sweep())
        .collect();
    if !single.is_empty() {
        let obs: Vec<&Observable> = single.iter().map(|&i| &case.checks[i].observable).collect();
        let cfg = measure::configure(case, entry, &obs);
        let run = measure::execute_with(&cfg, entry, j.defect);
        let secs = t0.elapsed().as_secs_f64();
        for &i in &single {
            let check = &case.checks[i];
            let (measured, reference, note) = match &run {
                Err(e) => (Err(e.clone()), Some(Err(e.clone())), String::new()),
                Ok((r, o)) => match measure::measure(&check.observable, r, o) {
                    Err(e) => (Err(e.clone()), Some(Err(e)), String::new()),
                    Ok((value, aux, note)) => {
                        let reference = if check.spec.reference.stored.is_some() {
                            None
                        } else {
                            let ctx = Ctx {
                                chain: &r.chain,
                                beads: independent::beads(&cfg.chain),
                                v1: measure::striker_speed(r),
                                method: &entry.info,
                                observable: &check.observable,
                                aux,
                            };
                            Some(literal_or_theory(check, &ctx))
                        };
                        (Ok(value), reference, note)
                    }
                },
            };
            out.push(Outcome {
                case: ci,
                check: i,
                method: entry,
                measured,
                reference,
                note,
                seconds: secs,
                config: Some(cfg.clone()),
            });
        }
    }
    for (i, check) in case
        .checks
        .iter()
        .enumerate()
        .filter(|(_, c)| c.observable.is_sweep())
    {
        let t = Instant::now();
        let res = match check.observable {
            Observable::PowerLawExponent { .. } => {
                measure::power_law(case, entry, &check.observable, j.defect)
            }
            _ => measure::observed_order(case, entry, &check.observable),
        };
        let (measured, note) = match res {
            Ok((v, n)) => (Ok(v), n),
            Err(e) => (Err(e), String::new()),
        };
        // Sweep references need no measured auxiliaries: theory of the chain or the method.
        let chain = case.config.resolve().map(|r| r.chain);
        let reference = match &chain {
            Ok(ch) => {
                let ctx = Ctx {
                    chain: ch,
                    beads: independent::beads(&case.config.chain),
                    v1: 1.0,
                    method: &entry.info,
                    observable: &check.observable,
                    aux: Default::default(),
                };
                literal_or_theory(check, &ctx)
            }
            Err(e) => Err(e.to_string()),
        };
        out.push(Outcome {
            case: ci,
            check: i,
            method: entry,
            measured,
            reference: Some(reference),
            note,
            seconds: t.elapsed().as_secs_f64(),
            config: None,
        });
    }
    out
}

fn literal_or_theory(check: &case::Check, ctx: &Ctx) -> Result<Value, String> {
    match (&check.spec.reference.value, &check.spec.reference.theory) {
        (Some(v), _) => Ok(Value::Scalar(*v)),
        (None, Some(t)) => reference::theory(t, ctx).map_err(|e| e.to_string()),
        _ => Err("no reference".into()),
    }
}

/// Compare a measurement with its reference; vectors by their worst entry.
fn compare(c: &Case, o: &Outcome, reference: Result<Value, String>) -> Row {
    let check = &c.checks[o.check];
    let spec = &check.spec;
    let (tol, kind) = match (spec.tolerance.relative, spec.tolerance.absolute) {
        (Some(t), _) => (t, "rel"),
        (None, Some(t)) => (t, "abs"),
        _ => (f64::NAN, "?"),
    };
    let source = match (
        &spec.reference.theory,
        spec.reference.value,
        &spec.reference.stored,
    ) {
        (Some(t), _, _) => t.clone(),
        (_, Some(_), _) => "value".into(),
        (_, _, Some(s)) => format!("stored:{s}"),
        _ => "-".into(),
    };
    let mut row = Row {
        case: c.name.clone(),
        check: check.observable.label(),
        reference_source: source,
        method: o.method.info.name.into(),
        value: f64::NAN,
        reference: f64::NAN,
        error: f64::NAN,
        tolerance: tol,
        tolerance_kind: kind,
        expect: spec.expect,
        verdict: Verdict::Error,
        note: o.note.clone(),
        why: spec.why.clone(),
        seconds: o.seconds,
    };
    let err_of = |v: f64, r: f64| {
        let e = if kind == "rel" {
            ((v - r) / r).abs()
        } else {
            (v - r).abs()
        };
        // A NaN error (a NaN measurement or reference) is kept: it is neither within nor
        // beyond any tolerance, and the verdict below makes it an error, never a pass.
        e
    };
    let (value, reference) = match (&o.measured, reference) {
        (Err(e), _) => {
            row.note = e.clone();
            return row;
        }
        (_, Err(e)) => {
            row.note = e;
            return row;
        }
        (Ok(v), Ok(r)) => (v.clone(), r),
    };
    match (value, reference) {
        (Value::Scalar(v), Value::Scalar(r)) => {
            row.value = v;
            row.reference = r;
            row.error = err_of(v, r);
        }
        (Value::Vector(v), Value::Vector(r)) if v.len() == r.len() => {
            let first = check.observable.beads().map_or(1, |b| b.0);
            let (i, e) = v
                .iter()
                .zip(&r)
                .map(|(a, b)| err_of(*a, *b))
                .enumerate()
                .fold((0, -1.0f64), |m, (i, e)| {
                    // The worst entry; a NaN one is the worst of all.
                    if !m.1.is_nan() && (e.is_nan() || e > m.1) {
                        (i, e)
                    } else {
                        m
                    }
                });
            row.value = v[i];
            row.reference = r[i];
            row.error = e;
            let worst = format!("worst of {} beads: bead {}", v.len(), first + i);
            row.note = if row.note.is_empty() {
                worst
            } else {
                format!("{worst}; {}", row.note)
            };
        }
        (v, r) => {
            row.note = format!("value and reference do not match in shape: {v:?} vs {r:?}");
            return row;
        }
    }
    row.verdict = verdict_of(row.error, tol, spec.expect);
    if row.verdict == Verdict::Error {
        row.note = format!(
            "not a number (value {}, reference {}): neither agreement nor disagreement",
            row.value, row.reference
        );
    }
    row
}

/// The verdict of an error against a tolerance: a pass when within it for `agree` and beyond
/// it for `disagree`; an error (never a pass) when the error is not a number.
fn verdict_of(error: f64, tol: f64, expect: Expect) -> Verdict {
    if error.is_nan() || tol.is_nan() {
        return Verdict::Error;
    }
    match (error <= tol, expect) {
        (true, Expect::Agree) | (false, Expect::Disagree) => Verdict::Pass,
        _ => Verdict::Fail,
    }
}

/// Write `validation.md` and `validation.json` into the report directory.
pub fn write_reports(opts: &Options, r: &SuiteReport) -> Result<Vec<PathBuf>, ValidationError> {
    let dir = &opts.reports;
    let md = dir.join("validation.md");
    let js = dir.join("validation.json");
    let io = |p: &PathBuf, t: String| {
        crate::output::write_atomic(p, t.as_bytes()).map_err(|e| ValidationError::Write {
            path: p.clone(),
            message: e.to_string(),
        })
    };
    io(&md, report::markdown(&r.rows, &r.summary()))?;
    io(
        &js,
        report::json(&r.rows, r.quick, r.wall_seconds, &r.blessed, &opts.cases),
    )?;
    Ok(vec![md, js])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN passes no check, in particular no "disagree" one (whose pass is "beyond the
    /// tolerance", which a NaN compared as infinity used to be).
    #[test]
    fn nan_is_an_error_for_agree_and_disagree() {
        for e in [Expect::Agree, Expect::Disagree] {
            assert_eq!(verdict_of(f64::NAN, 0.1, e), Verdict::Error);
        }
        assert_eq!(verdict_of(0.2, 0.1, Expect::Disagree), Verdict::Pass);
        assert_eq!(verdict_of(0.05, 0.1, Expect::Disagree), Verdict::Fail);
        assert_eq!(verdict_of(f64::INFINITY, 0.1, Expect::Agree), Verdict::Fail);
    }
}
