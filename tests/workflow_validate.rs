//! The validation suite itself under test: the quick subset passes on the current code, and
//! the checks can fail: deliberately wrong variants (a Verlet with a perturbed kick, a chain
//! with the wrong contact exponent, a hand-edited stored reference) fail the right cases.
//!
//! Cost (release, 2 cores): the quick suite ~3-6 s, each failure study < 2 s.

use granchain::chain::Chain;
use granchain::error::RunError;
use granchain::integrators::{
    Counters, Integrator, MethodEntry, MethodInfo, Scheme, Settings, StepClock, StepControl,
    METHODS,
};
use granchain::progress::Silent;
use granchain::state::State;
use granchain::validation::report::{Row, Verdict};
use granchain::validation::{Options, SuiteReport, ValidationError};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn args(cases: &Path, references: &Path, reports: &Path) -> Options {
    Options {
        cases: cases.to_path_buf(),
        references: references.to_path_buf(),
        reports: reports.to_path_buf(),
        ..Options::default()
    }
}

fn run_suite(o: &Options) -> Result<SuiteReport, ValidationError> {
    granchain::validation::run_suite(o, &Silent)
}

fn repo_args(reports: &Path) -> Options {
    args(
        &Path::new(ROOT).join("validation/cases"),
        &Path::new(ROOT).join("validation/reference"),
        reports,
    )
}

fn rows<'a>(r: &'a SuiteReport, case: &str, check_prefix: &str, source: &str) -> Vec<&'a Row> {
    r.rows
        .iter()
        .filter(|x| {
            x.case == case
                && x.check.starts_with(check_prefix)
                && (source.is_empty() || x.reference_source == source)
        })
        .collect()
}

fn verdict(r: &SuiteReport, case: &str, check_prefix: &str, source: &str) -> Verdict {
    let v = rows(r, case, check_prefix, source);
    assert_eq!(
        v.len(),
        1,
        "{case} / {check_prefix} / {source}: {} rows",
        v.len()
    );
    v[0].verdict
}

/// Copy the case files named by `stems` into a fresh directory, applying `edit` to the text.
fn copy_cases(dir: &Path, stems: &[&str], edit: impl Fn(&str) -> String) -> PathBuf {
    let cases = dir.join("cases");
    std::fs::create_dir_all(&cases).unwrap();
    for s in stems {
        let text =
            std::fs::read_to_string(Path::new(ROOT).join(format!("validation/cases/{s}.toml")))
                .unwrap();
        std::fs::write(cases.join(format!("{s}.toml")), edit(&text)).unwrap();
    }
    cases
}

// ---------------------------------------------------------------------------------------
// Test-only methods.

/// Velocity Verlet with the kick split `(1/2 + EPS) a(x) + (1/2 - EPS) a(x')` instead of
/// 1/2 + 1/2: still consistent, still momentum-conserving (each kick is a sum of pairwise
/// forces), but first order and not symplectic. It claims order 2.
const EPS: f64 = 0.05;

static BAD_VERLET: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "test-perturbed-verlet",
        summary: "velocity Verlet with a perturbed kick (test only)",
        citation: "-",
        order: 2,
        variable_order: false,
        symplectic: true,
        time_reversible: true,
        adaptive: false,
        implicit: false,
        evals_per_step: 1,
        step_control: StepControl::Fixed,
        velocity_forces: false,
    },
    scheme: Scheme::Opaque,
    make: |s: &Settings| {
        Box::new(PerturbedVerlet {
            dt: s.dt,
            clock: None,
        })
    },
};

struct PerturbedVerlet {
    dt: f64,
    clock: Option<StepClock>,
}

impl Integrator for PerturbedVerlet {
    fn info(&self) -> &'static MethodInfo {
        &BAD_VERLET.info
    }
    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        c: &mut Counters,
    ) -> Result<(), RunError> {
        let clock = self
            .clock
            .get_or_insert_with(|| StepClock::new(cur.t, self.dt));
        let (h, t_new) = clock.next_step(cur.t, t_max);
        for i in 0..cur.x.len() {
            next.x[i] = cur.x[i] + h * cur.v[i] + 0.5 * h * h * cur.a[i];
        }
        chain.accelerations(&next.x, &mut next.a);
        for i in 0..cur.x.len() {
            next.v[i] = cur.v[i] + h * ((0.5 + EPS) * cur.a[i] + (0.5 - EPS) * next.a[i]);
        }
        next.t = t_new;
        c.steps += 1;
        c.force_evaluations += 1;
        Ok(())
    }
}

/// A correct classical RK4 (order 4), to show that a method of another order added to the
/// registry is validated by the same cases without changing them.
static TEST_RK4: MethodEntry = MethodEntry {
    info: MethodInfo {
        name: "test-rk4",
        summary: "classical Runge-Kutta 4 (test only)",
        citation: "Kutta 1901",
        order: 4,
        variable_order: false,
        symplectic: false,
        time_reversible: false,
        adaptive: false,
        implicit: false,
        evals_per_step: 4,
        step_control: StepControl::Fixed,
        velocity_forces: false,
    },
    scheme: Scheme::Opaque,
    make: |s: &Settings| {
        Box::new(Rk4 {
            dt: s.dt,
            clock: None,
            k: Vec::new(),
        })
    },
};

struct Rk4 {
    dt: f64,
    clock: Option<StepClock>,
    k: Vec<Vec<f64>>,
}

impl Integrator for Rk4 {
    fn info(&self) -> &'static MethodInfo {
        &TEST_RK4.info
    }
    fn start(&mut self, chain: &Chain, s: &State) -> Result<(), RunError> {
        self.clock = Some(StepClock::new(s.t, self.dt));
        self.k = vec![vec![0.0; chain.len()]; 7];
        Ok(())
    }
    fn step(
        &mut self,
        chain: &Chain,
        cur: &State,
        next: &mut State,
        t_max: f64,
        c: &mut Counters,
    ) -> Result<(), RunError> {
        let (h, t_new) = self.clock.as_mut().unwrap().next_step(cur.t, t_max);
        let n = cur.x.len();
        let [xt, a2, a3, a4, v2, v3, v4] = &mut self.k[..] else {
            unreachable!()
        };
        for i in 0..n {
            xt[i] = cur.x[i] + 0.5 * h * cur.v[i];
            v2[i] = cur.v[i] + 0.5 * h * cur.a[i];
        }
        chain.accelerations(xt, a2);
        for i in 0..n {
            xt[i] = cur.x[i] + 0.5 * h * v2[i];
            v3[i] = cur.v[i] + 0.5 * h * a2[i];
        }
        chain.accelerations(xt, a3);
        for i in 0..n {
            xt[i] = cur.x[i] + h * v3[i];
            v4[i] = cur.v[i] + h * a3[i];
        }
        chain.accelerations(xt, a4);
        for i in 0..n {
            next.x[i] = cur.x[i] + h / 6.0 * (cur.v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            next.v[i] = cur.v[i] + h / 6.0 * (cur.a[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
        chain.accelerations(&next.x, &mut next.a);
        next.t = t_new;
        c.steps += 1;
        c.force_evaluations += 4; // the end acceleration is the next step's first stage
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------

/// `granchain validate --quick` passes on the current code, with every registered method,
/// and every quick case produced rows.
#[test]
fn quick_suite_passes() {
    let tmp = tempfile::tempdir().unwrap();
    let mut a = repo_args(tmp.path());
    a.quick = true;
    let opts = a;
    let r = run_suite(&opts).unwrap();
    let failed: Vec<String> = r
        .failures()
        .iter()
        .map(|f| format!("{} / {} / {}: {}", f.case, f.check, f.method, f.note))
        .collect();
    assert!(r.passed(), "quick suite failed:\n{}", failed.join("\n"));
    for case in [
        "two-body-s0.5",
        "soliton-monodisperse",
        "power-law",
        "conservation-paper-chain",
        "convergence-order",
        "bca-gamma0.8",
        "bca-gamma0.1",
        "regression-paper-chain",
    ] {
        assert!(r.rows.iter().any(|x| x.case == case), "no rows for {case}");
    }
    // One of the convergence cases ran for every fixed-step method in the registry.
    for m in METHODS.iter().filter(|m| !m.info.adaptive) {
        assert!(
            r.rows
                .iter()
                .any(|x| x.case.starts_with("convergence-order") && x.method == m.info.name),
            "{}",
            m.info.name
        );
    }
    granchain::validation::write_reports(&opts, &r).unwrap();
    assert!(
        tmp.path().join("validation.md").exists() && tmp.path().join("validation.json").exists()
    );
}

/// A correct fourth-order method passes the same order, two-body and soliton cases, with its
/// observed order 4 (not Verlet's 2).
#[test]
fn another_correct_method_passes_unchanged_cases() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = copy_cases(
        tmp.path(),
        &["convergence-order", "two-body-s0.5", "soliton-monodisperse"],
        |t| t.to_string(),
    );
    let opts = Options {
        methods: vec![&TEST_RK4],
        ..args(&cases, tmp.path(), tmp.path())
    };
    let r = run_suite(&opts).unwrap();
    let failed: Vec<String> = r
        .failures()
        .iter()
        .map(|f| format!("{} / {}: {}", f.case, f.check, f.note))
        .collect();
    assert!(r.passed(), "{}", failed.join("\n"));
    let order = rows(&r, "convergence-order", "observed-order", "")[0].value;
    assert!((order - 4.0).abs() < 0.2, "observed order {order}");
}

/// The perturbed-kick Verlet is caught where physics says it must be: its observed order is
/// 1, not the claimed 2, and the first-order error spoils energy conservation and the tight
/// two-body checks; momentum, which the pairwise kick still conserves, passes.
#[test]
fn perturbed_kick_fails_the_right_cases() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = copy_cases(
        tmp.path(),
        &[
            "convergence-order",
            "conservation-paper-chain",
            "two-body-s0.5",
        ],
        |t| {
            // A shorter conservation run keeps the test fast; the first-order energy error
            // (~EPS dt/T0 ~ 1e-5) is there from the first contact on.
            t.replace("beads = 200", "beads = 60")
                .replace("peak_passed_bead = 100", "peak_passed_bead = 30")
        },
    );
    let opts = Options {
        methods: vec![&BAD_VERLET],
        ..args(&cases, tmp.path(), tmp.path())
    };
    let r = run_suite(&opts).unwrap();
    assert!(!r.passed());
    let order = rows(&r, "convergence-order", "observed-order", "")[0];
    assert_eq!(order.verdict, Verdict::Fail, "{order:?}");
    assert!(
        (order.value - 1.0).abs() < 0.3,
        "observed order {} (first order expected)",
        order.value
    );
    assert_eq!(
        verdict(&r, "conservation-paper-chain", "energy-error", ""),
        Verdict::Fail
    );
    assert_eq!(
        verdict(&r, "conservation-paper-chain", "momentum-error", ""),
        Verdict::Pass
    );
    assert_eq!(
        verdict(&r, "two-body-s0.5", "contact-duration", ""),
        Verdict::Fail
    );
    // Velocity Verlet itself passes the same copies.
    let opts = Options {
        methods: vec![&METHODS[0]],
        ..args(&cases, tmp.path(), tmp.path())
    };
    assert!(run_suite(&opts).unwrap().passed());
}

/// A chain with the wrong contact exponent (delta^1.6 instead of Hertz's delta^1.5) fails the
/// Hertz-specific checks (contact time, overlap, soliton speed, the 1/5 law: 0.6/2.6 = 0.231
/// instead of 0.2) but not the final velocities of a two-body collision, which follow from
/// momentum and energy for any force law.
#[test]
fn wrong_contact_exponent_fails_the_right_cases() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = copy_cases(
        tmp.path(),
        &["two-body-s0.5", "soliton-monodisperse", "power-law"],
        |t| {
            t.replace(
                "[config.chain]\n",
                "[config.chain]\ncontact_exponent = 1.6\n",
            )
        },
    );
    let opts = Options {
        methods: vec![&METHODS[0]],
        ..args(&cases, tmp.path(), tmp.path())
    };
    let r = run_suite(&opts).unwrap();
    assert_eq!(
        verdict(&r, "two-body-s0.5", "final-velocity-ratio[2]", ""),
        Verdict::Pass
    );
    assert_eq!(
        verdict(&r, "two-body-s0.5", "final-velocity-ratio[1]", ""),
        Verdict::Pass
    );
    assert_eq!(
        verdict(&r, "two-body-s0.5", "contact-duration", ""),
        Verdict::Fail
    );
    assert_eq!(
        verdict(&r, "two-body-s0.5", "max-overlap", ""),
        Verdict::Fail
    );
    assert_eq!(
        verdict(
            &r,
            "soliton-monodisperse",
            "soliton-speed",
            "discrete.speed_from_peak_velocity"
        ),
        Verdict::Fail
    );
    assert_eq!(
        verdict(
            &r,
            "soliton-monodisperse",
            "soliton-speed",
            "nesterenko.speed_from_peak_velocity"
        ),
        Verdict::Fail
    );
    let p = rows(&r, "power-law", "power-law-exponent", "")[0];
    assert_eq!(p.verdict, Verdict::Fail);
    assert!((p.value - 0.6 / 2.6).abs() < 1e-3, "exponent {}", p.value);
}

/// Stored references change only with --bless: a missing one fails, bless creates it, an
/// edit by hand fails until bless restores it and reports the change.
#[test]
fn stored_reference_changes_only_with_bless() {
    let tmp = tempfile::tempdir().unwrap();
    // A small copy of the regression case (60 beads, to bead 30) keeps this fast.
    let cases = copy_cases(tmp.path(), &["regression-paper-chain"], |t| {
        t.replace("beads = 400", "beads = 60")
            .replace("peak_passed_bead = 200", "peak_passed_bead = 30")
            .replace("to_bead = 200", "to_bead = 30")
    });
    let refs = tmp.path().join("reference");
    let mut a = args(&cases, &refs, tmp.path());
    let run = |a: &Options| run_suite(a).unwrap();
    let r = run(&a);
    assert!(
        !r.passed() && r.rows.iter().all(|x| x.verdict == Verdict::Error),
        "missing reference must fail"
    );
    a.bless = true;
    let r = run(&a);
    assert!(
        r.passed() && r.blessed.iter().any(|b| b.contains("new reference")),
        "{:?}",
        r.blessed
    );
    let file = refs.join("paper-chain.json");
    assert!(file.exists());
    a.bless = false;
    assert!(run(&a).passed());
    // Edit one stored peak velocity by 1e-6 relative, as a hand edit would.
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let v = &mut j["values"]["first-peak-velocities[2..30]"][10];
    *v = serde_json::json!(v.as_f64().unwrap() * (1.0 + 1e-6));
    std::fs::write(&file, serde_json::to_string_pretty(&j).unwrap()).unwrap();
    let r = run(&a);
    assert_eq!(
        verdict(&r, "regression-paper-chain", "first-peak-velocities", ""),
        Verdict::Fail
    );
    assert_eq!(
        verdict(&r, "regression-paper-chain", "arrival-times", ""),
        Verdict::Pass
    );
    let edited = std::fs::read_to_string(&file).unwrap();
    assert!(
        run(&a).rows.iter().any(|x| x.verdict == Verdict::Fail),
        "still failing without --bless"
    );
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        edited,
        "validate without --bless wrote the reference"
    );
    a.bless = true;
    let r = run(&a);
    assert!(r.passed());
    assert!(
        r.blessed
            .iter()
            .any(|b| b.contains("1 of 29 values changed") && b.contains("bead 12")),
        "{:?}",
        r.blessed
    );
    a.bless = false;
    assert!(run(&a).passed());
}

/// The binary: exit 0 when every check passes, 1 when one fails, 2 on a bad case file; the
/// table is printed and the reports written.
#[test]
fn binary_exit_codes() {
    let tmp = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_granchain");
    let good = copy_cases(&tmp.path().join("good"), &["two-body-s2"], |t| {
        t.to_string()
    });
    let bad = copy_cases(&tmp.path().join("bad"), &["two-body-s2"], |t| {
        t.replace(
            "[config.chain]\n",
            "[config.chain]\ncontact_exponent = 1.6\n",
        )
    });
    let broken = copy_cases(&tmp.path().join("broken"), &["two-body-s2"], |t| {
        t.replace(
            "observable = \"max-overlap\"",
            "observable = \"max-overlapp\"",
        )
    });
    let run = |cases: &Path| {
        std::process::Command::new(bin)
            .args(["validate", "--cases"])
            .arg(cases)
            .arg("--references")
            .arg(tmp.path())
            .arg("--reports")
            .arg(tmp.path().join("reports"))
            .output()
            .unwrap()
    };
    let o = run(&good);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(text.contains("two-body-s2") && text.contains("verdict") && text.contains("pass"));
    assert!(tmp.path().join("reports/validation.md").exists());
    let o = run(&bad);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("FAIL"));
    let o = run(&broken);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `max-overlap`"));
}

// ---------------------------------------------------------------------------------------
// Planted model defects: the theory rows take their references from the case's inputs
// (src/validation/independent.rs), so a wrong factor in the chain the model builds fails
// them. Each defect is applied to the resolved chain through `Options::model_defect`.

/// k_n without its 4/3: every contact (and wall) stiffness times 3/4.
fn stiffness_without_four_thirds(c: &mut Chain) {
    for k in &mut c.stiffness {
        *k *= 0.75;
    }
    for w in [&mut c.left_wall, &mut c.right_wall].into_iter().flatten() {
        w.stiffness *= 0.75;
    }
}

/// Every mass from the density 7800 kg/m^3 instead of the case's 7900.
fn mass_from_wrong_density(c: &mut Chain) {
    for (m, inv) in c.mass.iter_mut().zip(&mut c.inv_mass) {
        *m *= 7800.0 / 7900.0;
        *inv = 1.0 / *m;
    }
}

/// Only the light bead of the two-body case from the heavy density (the mass ratio lost).
fn light_bead_from_heavy_density(c: &mut Chain) {
    if c.len() == 2 {
        c.mass[1] = c.mass[0];
        c.inv_mass[1] = 1.0 / c.mass[1];
    }
}

fn planted(defect: fn(&mut Chain)) -> SuiteReport {
    let tmp = tempfile::tempdir().unwrap();
    let cases = copy_cases(
        tmp.path(),
        &["two-body-s0.5", "soliton-monodisperse"],
        |t| t.to_string(),
    );
    let opts = Options {
        methods: vec![&METHODS[0]],
        model_defect: Some(defect),
        ..args(&cases, tmp.path(), tmp.path())
    };
    run_suite(&opts).unwrap()
}

/// The rows a stiffness or overall mass defect must fail: every theory row that depends on
/// k/m (the velocity ratios depend on the mass ratio alone and stay right).
fn assert_k_over_m_rows_fail(r: &SuiteReport, what: &str, long_wave_too: bool) {
    for (case, check, source) in [
        ("two-body-s0.5", "contact-duration", ""),
        ("two-body-s0.5", "max-overlap", ""),
        (
            "soliton-monodisperse",
            "soliton-speed",
            "discrete.speed_from_peak_velocity",
        ),
        (
            "soliton-monodisperse",
            "soliton-speed",
            "discrete.speed_from_peak_overlap",
        ),
        (
            "soliton-monodisperse",
            "soliton-speed",
            "nesterenko.speed_from_peak_velocity",
        ),
    ]
    .into_iter()
    .filter(|r| long_wave_too || !r.2.starts_with("nesterenko"))
    {
        assert_eq!(
            verdict(r, case, check, source),
            Verdict::Fail,
            "{what}: {case} {check} {source} should fail"
        );
    }
    for bead in ["final-velocity-ratio[1]", "final-velocity-ratio[2]"] {
        assert_eq!(
            verdict(r, "two-body-s0.5", bead, ""),
            Verdict::Pass,
            "{what}: {bead}"
        );
    }
    // The dimensionless ratios of the wave are the same for any k and m: they pass.
    assert_eq!(
        verdict(r, "soliton-monodisperse", "soliton-amplitude", ""),
        Verdict::Pass,
        "{what}"
    );
}

#[test]
fn planted_stiffness_without_four_thirds_fails_theory_rows() {
    let r = planted(stiffness_without_four_thirds);
    assert_k_over_m_rows_fail(&r, "k without 4/3", true);
    // t_c ~ k^{-2/5}: (3/4)^{-2/5} = 1.122, the 12 % the row reports.
    let tc = rows(&r, "two-body-s0.5", "contact-duration", "")[0];
    assert!(
        (tc.value / tc.reference - 0.75f64.powf(-0.4)).abs() < 1e-6,
        "{}",
        tc.value / tc.reference
    );
}

#[test]
fn planted_wrong_density_fails_theory_rows() {
    let r = planted(mass_from_wrong_density);
    // The speed moves by (79/78)^{2/5} - 1 = 0.51 %: the exact-wave rows (1e-5) fail; the
    // long-wave rows cannot see it, being themselves 0.78 % off the exact wave (their 1.5 %
    // tolerance is the theory's own accuracy).
    assert_k_over_m_rows_fail(&r, "density 7800", false);
    // t_c ~ mu^{2/5}: (78/79)^{2/5} = 0.99492.
    let tc = rows(&r, "two-body-s0.5", "contact-duration", "")[0];
    assert!((tc.value / tc.reference - (78.0f64 / 79.0).powf(0.4)).abs() < 1e-6);
}

#[test]
fn planted_lost_mass_ratio_fails_the_velocity_ratios() {
    let r = planted(light_bead_from_heavy_density);
    for bead in ["final-velocity-ratio[1]", "final-velocity-ratio[2]"] {
        assert_eq!(
            verdict(&r, "two-body-s0.5", bead, ""),
            Verdict::Fail,
            "{bead}"
        );
    }
}

/// A NaN measurement is an error row, never the pass of a "disagree" check, and an agreeing
/// measurement fails it: the BCA check of gamma = 0.1 run on the gamma = 0.5 chain (where
/// the BCA's signs all hold) must fail.
#[test]
fn disagree_check_fails_on_agreement() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = copy_cases(tmp.path(), &["bca-gamma0.1"], |t| {
        t.replace("gamma = 0.1\n", "gamma = 0.5\n")
    });
    let opts = Options {
        methods: vec![&METHODS[0]],
        ..args(&cases, tmp.path(), tmp.path())
    };
    let r = run_suite(&opts).unwrap();
    assert_eq!(
        verdict(&r, "bca-gamma0.1", "bca-jump-agreement", ""),
        Verdict::Fail
    );
}

/// A disagree check must state the disagreement it expects: tolerance 0 is refused.
#[test]
fn disagree_check_without_expected_disagreement_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = copy_cases(tmp.path(), &["bca-gamma0.1"], |t| {
        t.replace(
            "tolerance = { absolute = 0.47 }",
            "tolerance = { absolute = 0.0 }",
        )
    });
    let err = run_suite(&args(&cases, tmp.path(), tmp.path()))
        .err()
        .expect("refused");
    assert!(
        err.to_string()
            .contains("states the disagreement it expects"),
        "{err}"
    );
}

/// The two full-suite regression cases with their own stored references (the paper chain at
/// gamma = 0.1 and at gamma = 1, velocity Verlet at dt = 1e-8 s, N 400 to bead 200) are not in
/// the quick subset, so this runs them in the default suite: each produces its peak-velocity
/// and arrival-time rows against its stored file, and they pass. About 2 x 1.5e6 steps of
/// velocity Verlet on the active region of the chain (a few seconds in release).
#[test]
fn full_regression_cases_with_their_stored_references_pass() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = repo_args(dir.path());
    a.case = Some("regression-paper-chain-gamma*".into());
    let r = run_suite(&a).unwrap();
    for case in [
        "regression-paper-chain-gamma0.1",
        "regression-paper-chain-gamma1",
    ] {
        let stored: Vec<&Row> = r
            .rows
            .iter()
            .filter(|x| x.case == case && x.reference_source.starts_with("stored"))
            .collect();
        assert!(
            stored.len() >= 2,
            "{case}: {} rows against its stored reference",
            stored.len()
        );
        for row in stored {
            assert_eq!(row.verdict, Verdict::Pass, "{case} / {}", row.check);
        }
    }
    assert!(r.passed());
}
