//! `granchain advise`: the cheapest method and setting that meet a tolerance, from pilots.
//!
//! # Pilots
//!
//! The full run stops when the peak passes bead K of a chain of N beads. The pilots solve the
//! same chain to two earlier beads, `K1 = max(8, K/10)` and `K2 = 2 K1` (both capped at K), on
//! its first `K_i N / K + 10` beads (so pilot and full run have the same shape: the same
//! fraction of the chain is in motion, which matters for the RMS error norm of the adaptive
//! methods and for the active region of velocity Verlet). Beads ahead of the pulse are at rest
//! and exert no force, so truncating the chain changes nothing the pilots measure. Each pilot
//! problem gets its own converged reference ([`super::reference`], tolerance
//! `clamp(tol / 100, 3e-12, 1e-6)`), and every method runs on both pilots at settings refined
//! as in the study (dt halved from 0.25 / omega_max, rtol divided by sqrt 10 from 1e-3; the
//! knob is rtol only for methods whose steps an error estimate chooses, dt for the others,
//! `rk4-contact` included, [`super::problem::refined_by_rtol`]) until
//! its K2-pilot error is below tol / 10 or the next run would pass the pilot evaluation cap
//! (`--pilot-max-evals`, 3e5).
//!
//! # Extrapolation
//!
//! 1. *In the setting*: a least-squares fit `ln e2 = a + p ln x` over the (at most four)
//!    finest usable K2-pilot points, `x` = dt or rtol; `p` is the measured order on this chain
//!    (about 2 for second-order methods, capped near 2.5 for higher ones: tests/methods_order_nonsmooth.rs).
//! 2. *In distance*: the growth of the error from K1 to K2 at the same setting,
//!    `beta = mean ln(e2 / e1) / ln(K2 / K1)`, gives the factor `G = (K / K2)^beta` to the full
//!    run, never taken below 1.
//! 3. The recommended setting solves `G exp(a) x^p = tol / S`, with the safety factor
//!    `S = max(2, exp(largest fit residual))` (errors of this non-smooth problem scatter about
//!    the power law), and is never coarser than the coarsest pilot setting that succeeded.
//!    The predicted error is `G exp(a) x^p`. Where the pilot errors are not monotone in the
//!    setting, the data overrule the fit: the setting is never at or coarser than a pilot
//!    setting whose measured error (times G) misses `tol / S`; it is then the next finer pilot
//!    setting, predicted at no less than its measured error.
//! 4. Cost: fixed-step methods need `ceil(T / dt)` steps times the pilot's evaluations per
//!    step; adaptive ones (and `rk4-contact`, whose event windows depend on the solution) the
//!    K2-pilot evaluations at the finest pilot setting times `T / T2` times `(x_pilot / x)^q`,
//!    with `q` the fitted slope of ln(evaluations) against ln(1/x), x = rtol or dt.
//!    CPU time: the pilot's CPU time per evaluation times `N / N2`.
//!
//! 5. Modelled cost: the predicted force evaluations times a cost per evaluation that is fixed
//!    per method ([`cost_per_evaluation`]), in force evaluations of a fixed-step explicit
//!    method. Unlike the pilots' CPU times it does not change with the machine's load, so the
//!    same question gets the same answer.
//!
//! Nothing is promised beyond what the pilots can show: below ten times the uncertainty of the
//! K2 pilot's reference in the observable no method is recommended (the message names that
//! floor), and a method whose extrapolated rtol is below 1e-13 ([`MIN_RTOL`], the smallest a
//! method can meet in double precision) is passed over.
//!
//! The method of least modelled cost is recommended (equal costs: the one earlier in the
//! registry); the predicted CPU time from the pilots' measured CPU per evaluation is reported
//! beside it. With `--budget`, methods whose predicted CPU time exceeds it are passed over (a
//! budget in seconds can only be checked against measured times); if none fits, that is said,
//! with the cheapest one anyway.

use super::fit::loglog_fit;
use super::observables::{error, Observable};
use super::problem::{measure, refined_by_rtol, truncate, Knob, Measurement, Problem, Setting};
use super::reference::{self, RefOptions, Reference};
use super::{problem_from, StudyError};
use crate::config::Resolved;
use crate::integrators::diffsol_adapter::CollisionScales;
use crate::integrators::embedded::MIN_RTOL;
use crate::integrators::{find, MethodEntry};
use crate::progress::Progress;
use crate::state::State;
use serde::Serialize;

/// What to advise on besides the config: the library form of `granchain advise`'s options.
#[derive(Clone)]
pub struct AdviseOptions {
    /// Tolerance: relative error in the observable.
    pub tol: f64,
    /// The observable the tolerance is on.
    pub observable: Observable,
    /// Time available for the full run, CPU seconds.
    pub budget: Option<f64>,
    /// Methods to consider.
    pub methods: Vec<&'static MethodEntry>,
    /// Reference method of the pilots.
    pub reference: &'static MethodEntry,
    /// Most force evaluations of one pilot run.
    pub pilot_max_evals: f64,
}

/// One pilot run of a method.
#[derive(Debug, Clone, Serialize)]
pub struct PilotPoint {
    /// Pilot setting: rtol for a method refined by rtol, dt (s) for the others.
    pub setting: f64,
    /// Relative error in the observable on the K1 pilot.
    pub error_k1: f64,
    /// Relative error in the observable on the K2 pilot.
    pub error_k2: f64,
    /// Force evaluations of the K2 pilot.
    pub force_evaluations_k2: u64,
    /// Steps of the K2 pilot.
    pub steps_k2: u64,
    /// CPU time of the K2 pilot, s.
    pub cpu_seconds: f64,
    /// Whether the point enters the fit: both errors finite, positive, below 1e-2 and not below what the pilot references can verify.
    pub usable: bool,
}

/// A method's prediction for the full run.
#[derive(Debug, Clone, Serialize)]
pub struct Prediction {
    /// Name of the method.
    pub method: &'static str,
    /// Whether the method is refined by rtol (then `setting` is an rtol, else a dt).
    pub adaptive: bool,
    /// dt (s) or rtol.
    pub setting: f64,
    /// atol, m (method refined by rtol).
    pub atol: Option<f64>,
    /// Predicted relative error of the full run in the observable, `G exp(a) x^p`.
    pub predicted_error: f64,
    /// Predicted force evaluations of the full run.
    pub predicted_force_evaluations: f64,
    /// Predicted CPU time of the full run, s (from the pilots' measured CPU per evaluation:
    /// changes with the machine's load).
    pub predicted_cpu_seconds: f64,
    /// Modelled cost of one force evaluation of this method ([`cost_per_evaluation`]).
    pub cost_per_evaluation: f64,
    /// Modelled cost of the full run: predicted force evaluations times
    /// `cost_per_evaluation`, in fixed-step explicit force evaluations (what the choice is by).
    pub predicted_cost: f64,
    /// Fitted order in the setting, growth exponent and factor, safety factor.
    pub order: f64,
    /// Growth exponent `beta` of the error from the K1 to the K2 pilot.
    pub growth_exponent: f64,
    /// Growth factor `G = (K / K2)^beta` of the error from the K2 pilot to the full run.
    pub growth_factor: f64,
    /// Safety factor `S` on the tolerance.
    pub safety: f64,
    /// The pilot runs of the method, coarsest first.
    pub pilots: Vec<PilotPoint>,
    /// Why the method cannot be recommended (empty if it can).
    pub problem: String,
}

/// The recommendation with its evidence.
#[derive(Debug, Clone, Serialize)]
pub struct Advice {
    /// The observable the tolerance is on.
    pub observable: Observable,
    /// Tolerance: relative error in the observable.
    pub tol: f64,
    /// CPU time available for the full run, s.
    pub budget: Option<f64>,
    /// Whether a method is predicted to meet the tolerance within the budget.
    pub feasible: bool,
    /// The recommendation (or why there is none) in one sentence.
    pub message: String,
    /// Name of the recommended method.
    pub method: Option<&'static str>,
    /// Recommended time step, s (fixed-step method).
    pub dt: Option<f64>,
    /// Recommended relative tolerance (method refined by rtol).
    pub rtol: Option<f64>,
    /// Recommended absolute displacement tolerance, m (method refined by rtol).
    pub atol: Option<f64>,
    /// Predicted relative error of the recommendation (NaN without one).
    pub predicted_error: f64,
    /// Predicted force evaluations of the recommendation.
    pub predicted_force_evaluations: f64,
    /// Predicted CPU time of the recommendation, s.
    pub predicted_cpu_seconds: f64,
    /// Modelled cost of the recommendation (what the choice is by; see [`cost_per_evaluation`]).
    pub predicted_cost: f64,
    /// How the choice was made, in one sentence.
    pub cost_model: String,
    /// Full run: stop bead (1-based), chain beads, end time.
    pub full_bead: usize,
    /// Number of beads of the full run's chain.
    pub full_beads: usize,
    /// Estimated end time of the full run, s.
    pub full_end_time: f64,
    /// Pilots: stop beads (1-based), chain beads, end times.
    pub pilot_beads: [usize; 2],
    /// Number of beads of the two pilot chains.
    pub pilot_chain_beads: [usize; 2],
    /// End times of the two pilots, s.
    pub pilot_end_times: [f64; 2],
    /// Description of each pilot's reference and its uncertainty.
    pub pilot_reference: [String; 2],
    /// CPU seconds of all pilots and their references.
    pub pilot_cpu_seconds: f64,
    /// The prediction of every method considered, by predicted CPU time, those that cannot be recommended last.
    pub candidates: Vec<Prediction>,
}

impl Advice {
    /// The recommended setting, ready to run.
    pub fn setting(&self) -> Option<Setting> {
        let m = find(self.method?).ok()?;
        Some(Setting {
            method: m,
            knob: match (self.dt, self.rtol) {
                (Some(dt), _) => Knob::Dt(dt),
                (_, Some(r)) => Knob::Rtol(r),
                _ => return None,
            },
            atol: self.atol,
        })
    }
}

/// atol used with `rtol`: rtol times the striker's two-body maximum overlap (the diffsol
/// adapter's default, made explicit so pilot and full run use the same rule).
pub fn atol_for(p: &Problem, rtol: f64) -> f64 {
    let s0 = State::at_rest_with_velocities(&p.chain, p.velocities.clone());
    rtol * CollisionScales::of(&p.chain, &s0).delta_max
}

/// The modelled cost of one force evaluation of a method, in force evaluations of a fixed-step
/// explicit method (splittings, RK4, RKN4: 1).
///
/// A force evaluation is the same kernel for every method; what differs is the work around
/// it. Calibrated once from the committed work-precision study (reports/work-precision,
/// gamma 0.5, runs of more than 1e5 force evaluations): the median CPU time per force
/// evaluation is 150-280 ns for the fixed-step explicit methods, 600-650 ns for the explicit
/// embedded pairs (dopri5, dop853, rkn64: error estimate and stage storage), about 1.7 us for
/// tsit45 and rk4-contact (per-step overhead of their step control), and 13-18 us for the
/// implicit methods (Newton iterations with a Jacobian and a banded LU per step), i.e. about
/// 1, 3, 8 and 70 times the fixed-step figure, rounded to one significant digit so that
/// methods of a class compare by their evaluations alone.
pub fn cost_per_evaluation(info: &crate::integrators::MethodInfo) -> f64 {
    match info.name {
        "tsit45" | "rk4-contact" => 8.0,
        _ if info.implicit => 70.0,
        _ if info.adaptive => 3.0,
        _ => 1.0,
    }
}

fn setting(p: &Problem, m: &'static MethodEntry, x: f64) -> Setting {
    let mut s = Setting::new(m, x);
    if refined_by_rtol(m) {
        s.atol = Some(atol_for(p, x));
    }
    s
}

fn cpu_of(m: &Result<Measurement, crate::error::RunError>) -> f64 {
    m.as_ref().map_or(0.0, |m| m.cpu_seconds)
}

struct Pilot {
    problem: Problem,
    reference: Reference,
    bead: usize,
}

impl Pilot {
    /// The smallest error of `o` this pilot can verify: ten times its reference's uncertainty.
    fn floor(&self, o: Observable) -> f64 {
        10.0 * self.reference.uncertainty_of(o)
    }
}

/// Pilot runs of one method on both pilots.
fn pilot_line(
    pilots: &[Pilot; 2],
    m: &'static MethodEntry,
    o: Observable,
    tol: f64,
    max_evals: f64,
) -> (Vec<PilotPoint>, f64) {
    let by_rtol = refined_by_rtol(m);
    let (mut x, factor) = if by_rtol {
        (1e-3, 10f64.powf(-0.5))
    } else {
        (0.25 / pilots[1].problem.omega(), 0.5)
    };
    let mut pts = Vec::new();
    let mut cpu = 0.0;
    let floor: Vec<f64> = pilots.iter().map(|p| p.floor(o)).collect();
    for _ in 0..24 {
        if by_rtol && x < 1e-14 {
            break;
        }
        let r2 = measure(&pilots[1].problem, &setting(&pilots[1].problem, m, x));
        let r1 = measure(&pilots[0].problem, &setting(&pilots[0].problem, m, x));
        cpu += cpu_of(&r1) + cpu_of(&r2);
        let v = pilots[1].problem.speed();
        let e = |r: &Result<Measurement, _>, p: &Pilot| {
            r.as_ref().map_or(f64::NAN, |m| {
                error(o, &m.observed, &p.reference.observed, v)
            })
        };
        let (e1, e2) = (e(&r1, &pilots[0]), e(&r2, &pilots[1]));
        let usable = e1.is_finite()
            && e2.is_finite()
            && e1 > 0.0
            && e2 > 0.0
            && e2 < 1e-2
            && e1 >= floor[0]
            && e2 >= floor[1];
        let (evals, steps, c2) = r2.as_ref().map_or((0, 0, 0.0), |m| {
            (
                m.counters.force_evaluations,
                m.counters.steps,
                m.cpu_seconds,
            )
        });
        pts.push(PilotPoint {
            setting: x,
            error_k1: e1,
            error_k2: e2,
            force_evaluations_k2: evals,
            steps_k2: steps,
            cpu_seconds: c2,
            usable,
        });
        let reached = e2.is_finite() && e2 <= tol / 10.0;
        let at_floor = e2.is_finite() && e2 < floor[1];
        if reached || at_floor || evals as f64 * 2.0 > max_evals {
            break;
        }
        x *= factor;
    }
    (pts, cpu)
}

#[allow(clippy::too_many_arguments)]
fn predict(
    m: &'static MethodEntry,
    pts: Vec<PilotPoint>,
    full: &Problem,
    full_bead: usize,
    pilots: &[Pilot; 2],
    (tol, o): (f64, Observable),
) -> Prediction {
    let mut pr = Prediction {
        method: m.info.name,
        adaptive: refined_by_rtol(m),
        setting: f64::NAN,
        atol: None,
        predicted_error: f64::NAN,
        predicted_force_evaluations: f64::NAN,
        predicted_cpu_seconds: f64::NAN,
        cost_per_evaluation: cost_per_evaluation(&m.info),
        predicted_cost: f64::NAN,
        order: f64::NAN,
        growth_exponent: f64::NAN,
        growth_factor: f64::NAN,
        safety: f64::NAN,
        pilots: vec![],
        problem: String::new(),
    };
    // Below ten times the pilot reference's uncertainty no pilot can show a method meets the
    // tolerance, and the fit would only be extrapolated into rounding (the recommendation
    // used to follow the power law to any tolerance, 1e-20 included).
    let floor = pilots[1].floor(o);
    if tol < floor {
        pr.problem = format!(
            "{tol:.1e} is below what the pilot reference can verify ({floor:.1e}, ten times \
             its uncertainty)"
        );
        pr.pilots = pts;
        return pr;
    }
    let usable: Vec<&PilotPoint> = pts.iter().filter(|p| p.usable).collect();
    let fitpts: Vec<&PilotPoint> = usable.iter().rev().take(4).rev().cloned().collect();
    if fitpts.len() < 2 {
        pr.problem = "fewer than two usable pilot points (unstable, not converging, or at the reference's floor)".into();
        pr.pilots = pts;
        return pr;
    }
    let x: Vec<f64> = fitpts.iter().map(|p| p.setting).collect();
    let e2: Vec<f64> = fitpts.iter().map(|p| p.error_k2).collect();
    let (p, a, resid) = loglog_fit(&x, &e2);
    pr.order = p;
    let (k1, k2) = (pilots[0].bead as f64 + 1.0, pilots[1].bead as f64 + 1.0);
    let beta = if k2 > k1 {
        fitpts
            .iter()
            .map(|q| (q.error_k2 / q.error_k1).ln() / (k2 / k1).ln())
            .sum::<f64>()
            / fitpts.len() as f64
    } else {
        0.0
    };
    let g = ((full_bead as f64 + 1.0) / k2).powf(beta).max(1.0);
    let safety = resid.exp().max(2.0);
    pr.growth_exponent = beta;
    pr.growth_factor = g;
    pr.safety = safety;
    if p.is_nan() || p <= 0.3 {
        pr.problem = format!("no convergence measured (fitted order {p:.2})");
        pr.pilots = pts;
        return pr;
    }
    let coarsest = pts
        .iter()
        .find(|q| q.error_k2.is_finite())
        .map_or(x[0], |q| q.setting);
    let mut xs = (((tol / (safety * g)).ln() - a) / p).exp().min(coarsest);
    let mut predicted = g * (a + p * xs.ln()).exp();
    // The fit smooths over the scatter of this non-smooth problem's errors, which for some
    // methods is not monotone in the setting (an error that cancels at one dt and not at the
    // next). The data overrule the fit: never recommend a setting at or coarser than a pilot
    // setting whose own measured error, grown by G, already misses tol / S; take the next finer
    // pilot setting instead, predicted at no less than what was measured there.
    let misses = |q: &&&PilotPoint| g * q.error_k2 > tol / safety;
    if let Some(finest_miss) = usable
        .iter()
        .filter(misses)
        .map(|q| q.setting)
        .reduce(f64::min)
    {
        if xs >= finest_miss {
            match usable
                .iter()
                .filter(|q| q.setting < finest_miss)
                .max_by(|u, v| u.setting.total_cmp(&v.setting))
            {
                Some(q) => {
                    xs = q.setting;
                    predicted = (g * (a + p * xs.ln()).exp()).max(g * q.error_k2);
                }
                None => {
                    pr.problem = format!(
                        "no pilot setting meets tol / S = {:.1e} (finest measured {finest_miss:.3e})",
                        tol / safety
                    );
                    pr.pilots = pts;
                    return pr;
                }
            }
        }
    }
    if pr.adaptive && xs < MIN_RTOL {
        // The pairs raise a smaller rtol to this one, and diffsol's solvers fail on steps
        // too small for the time: the extrapolated setting cannot be run.
        pr.problem = format!(
            "needs rtol {xs:.1e}, below {MIN_RTOL:.0e}, the smallest rtol a method can meet in \
             double precision"
        );
        pr.pilots = pts;
        return pr;
    }
    pr.setting = xs;
    pr.predicted_error = predicted;
    let last = fitpts[fitpts.len() - 1];
    let t_ratio = full.end_time / pilots[1].problem.end_time;
    // A method whose step sequence depends on the solution (adaptive, and rk4-contact's event
    // windows, refined by dt) has its work extrapolated from the measured growth; only for
    // steps that are all dt is it counted from the end time.
    pr.predicted_force_evaluations = if m.info.adaptive {
        let ev: Vec<f64> = fitpts
            .iter()
            .map(|q| q.force_evaluations_k2 as f64)
            .collect();
        let inv: Vec<f64> = x.iter().map(|x| 1.0 / x).collect();
        let q = loglog_fit(&inv, &ev).0.max(0.0);
        last.force_evaluations_k2 as f64 * t_ratio * (last.setting / xs).powf(q)
    } else {
        let per_step = last.force_evaluations_k2 as f64 / last.steps_k2.max(1) as f64;
        (full.end_time / xs).ceil() * per_step
    };
    let biggest = fitpts
        .iter()
        .max_by_key(|q| q.force_evaluations_k2)
        .unwrap();
    let cpu_per_eval = biggest.cpu_seconds / biggest.force_evaluations_k2.max(1) as f64;
    let n_ratio = full.chain.len() as f64 / pilots[1].problem.chain.len() as f64;
    pr.predicted_cpu_seconds = pr.predicted_force_evaluations * cpu_per_eval * n_ratio;
    pr.predicted_cost = pr.predicted_force_evaluations * pr.cost_per_evaluation;
    if refined_by_rtol(m) {
        pr.atol = Some(atol_for(full, xs));
    }
    pr.pilots = pts;
    pr
}

/// Advise on a resolved config. The two pilots' references, then every method's pilot line,
/// run as jobs of `progress`.
pub fn advise(
    r: &Resolved,
    options: &AdviseOptions,
    progress: &dyn Progress,
) -> Result<Advice, StudyError> {
    let AdviseOptions {
        tol,
        observable: o,
        budget,
        reference: ref_method,
        pilot_max_evals,
        ..
    } = *options;
    // On a damped chain only the methods that run velocity-dependent forces are candidates.
    let methods = &super::runnable_on(&r.chain, &options.methods);
    if !(tol > 0.0 && tol < 1.0) {
        return Err(StudyError::Tolerance { tol });
    }
    let n = r.chain.len();
    let full_bead = r.stop.peak_passed_bead.ok_or(StudyError::NoStopBead)?;
    let ro = |tol_ref: f64| RefOptions {
        method: ref_method,
        tol: tol_ref,
        max_levels: 8,
        max_evals: 2e7 as u64,
        start: None,
        primary: Some(o),
    };
    let ref_tol = (tol / 100.0).clamp(3e-12, 1e-6);
    let k1 = (full_bead / 10).max(7).min(full_bead);
    let k2 = (2 * k1 + 1).min(full_bead);
    let mut cpu = 0.0;
    let make = |k: usize| -> Result<(Pilot, f64), StudyError> {
        let nb = ((k + 1) * n).div_ceil(full_bead + 1) + 10;
        let mut rr = Resolved {
            chain: truncate(&r.chain, nb),
            velocities: r.velocities[..nb.min(n)].to_vec(),
            method: r.method,
            settings: r.settings,
            stop: r.stop,
            observe: r.observe.clone(),
        };
        rr.stop.peak_passed_bead = Some(k);
        rr.stop.end_time = None;
        let probe = Problem {
            chain: rr.chain.clone(),
            velocities: rr.velocities.clone(),
            beads: vec![],
            end_time: 1.0,
            peak_threshold: 0.0,
            limits: rr.observe.limits,
            h0: rr.settings.dt,
        };
        let finder = Setting {
            method: ref_method,
            knob: reference::start_knob(&probe, &ro(ref_tol)),
            atol: None,
        };
        let problem = problem_from(&rr, &[], &finder)?;
        let reference = reference::converge(&problem, &ro(ref_tol))?;
        let c = reference.levels.iter().map(|l| l.cpu_seconds).sum::<f64>();
        Ok((
            Pilot {
                problem,
                reference,
                bead: k,
            },
            c,
        ))
    };
    let ((p1, c1), (p2, c2)) = {
        let mut made = crate::jobs::run_all(
            &[k1, k2],
            "advise: pilot references",
            progress,
            |k: &usize| make(*k),
        )
        .into_iter();
        let (a, b) = (
            made.next().expect("two pilots"),
            made.next().expect("two pilots"),
        );
        (a?, b?)
    };
    cpu += c1 + c2;
    let pilots = [p1, p2];
    let full_probe = Problem {
        chain: r.chain.clone(),
        velocities: r.velocities.clone(),
        beads: vec![full_bead],
        // the full end time by the pilots' own speed: arrival scales with distance
        end_time: pilots[1].problem.end_time * (full_bead as f64 + 1.0) / (k2 as f64 + 1.0),
        peak_threshold: r.observe.peak_threshold,
        limits: r.observe.limits,
        h0: r.settings.dt,
    };
    let lines: Vec<(Vec<PilotPoint>, f64)> =
        crate::jobs::run_all(methods, "advise", progress, |m| {
            pilot_line(&pilots, m, o, tol, pilot_max_evals)
        });
    cpu += lines.iter().map(|l| l.1).sum::<f64>();
    let mut cands: Vec<Prediction> = methods
        .iter()
        .zip(lines)
        .map(|(m, (pts, _))| predict(m, pts, &full_probe, full_bead, &pilots, (tol, o)))
        .collect();
    // By modelled cost, never by measured time (which swaps close candidates with the
    // machine's load); equal costs by registry order.
    let registry = |name: &str| {
        crate::integrators::METHODS
            .iter()
            .position(|m| m.info.name == name)
            .unwrap_or(usize::MAX)
    };
    cands.sort_by(|a, b| {
        let key = |p: &Prediction| {
            if p.problem.is_empty() {
                p.predicted_cost
            } else {
                f64::INFINITY
            }
        };
        key(a)
            .total_cmp(&key(b))
            .then(registry(a.method).cmp(&registry(b.method)))
    });
    let ok: Vec<&Prediction> = cands.iter().filter(|p| p.problem.is_empty()).collect();
    let within = ok
        .iter()
        .find(|p| budget.is_none_or(|b| p.predicted_cpu_seconds <= b));
    let floor = pilots[1].floor(o);
    let (feasible, pick, message) = match (within, ok.first()) {
        (Some(p), _) => (
            true,
            Some(*p),
            format!(
                "{} at {} is predicted to meet {:.1e} ({} error {:.2e}) with {:.3e} force evaluations (modelled cost {:.3e})",
                p.method,
                if p.adaptive { format!("rtol {:.3e}", p.setting) } else { format!("dt {:.4e} s", p.setting) },
                tol,
                o.name(),
                p.predicted_error,
                p.predicted_force_evaluations,
                p.predicted_cost
            ),
        ),
        (None, Some(p)) => (
            false,
            Some(*p),
            format!(
                "no method can reach {:.1e} within the budget of {:.1} s: the cheapest, {}, needs about {:.1} CPU s",
                tol,
                budget.unwrap_or(f64::NAN),
                p.method,
                p.predicted_cpu_seconds
            ),
        ),
        (None, None) => (
            false,
            None,
            if tol < floor {
                format!(
                    "no recommendation for {tol:.1e}: below what the pilot reference can verify \
                     ({floor:.1e}, ten times its uncertainty in the {}); ask for {floor:.1e} or \
                     more",
                    o.name()
                )
            } else {
                format!("no method's pilots converged to {tol:.1e}")
            },
        ),
    };
    Ok(Advice {
        observable: o,
        tol,
        budget,
        feasible,
        message,
        method: pick.map(|p| p.method),
        dt: pick.filter(|p| !p.adaptive).map(|p| p.setting),
        rtol: pick.filter(|p| p.adaptive).map(|p| p.setting),
        atol: pick.and_then(|p| p.atol),
        predicted_error: pick.map_or(f64::NAN, |p| p.predicted_error),
        predicted_force_evaluations: pick.map_or(f64::NAN, |p| p.predicted_force_evaluations),
        predicted_cpu_seconds: pick.map_or(f64::NAN, |p| p.predicted_cpu_seconds),
        predicted_cost: pick.map_or(f64::NAN, |p| p.predicted_cost),
        cost_model: "least modelled cost: predicted force evaluations x a fixed cost per evaluation (1 fixed-step explicit, 3 embedded pairs, 8 tsit45 and rk4-contact, 70 implicit); equal costs by registry order; CPU times measured, reported beside".into(),
        full_bead: full_bead + 1,
        full_beads: n,
        full_end_time: full_probe.end_time,
        pilot_beads: [k1 + 1, k2 + 1],
        pilot_chain_beads: [pilots[0].problem.chain.len(), pilots[1].problem.chain.len()],
        pilot_end_times: [pilots[0].problem.end_time, pilots[1].problem.end_time],
        pilot_reference: [
            pilots[0].reference.describe(),
            pilots[1].reference.describe(),
        ],
        pilot_cpu_seconds: cpu,
        candidates: cands,
    })
}

/// The human-readable report of an advice.
pub fn report(a: &Advice) -> String {
    let mut s = format!("{}\n\n", a.message);
    s += &format!(
        "full run: peak past bead {} of {} (t ~ {:.4e} s)\npilots: beads {} and {} on chains of {} and {} beads (t = {:.4e}, {:.4e} s), {:.2} CPU s in all\n",
        a.full_bead, a.full_beads, a.full_end_time, a.pilot_beads[0], a.pilot_beads[1],
        a.pilot_chain_beads[0], a.pilot_chain_beads[1], a.pilot_end_times[0], a.pilot_end_times[1], a.pilot_cpu_seconds
    );
    s += &format!(
        "pilot references: {}\n                  {}\n",
        a.pilot_reference[0], a.pilot_reference[1]
    );
    s += "extrapolation: error = G exp(a) x^p fitted on the longer pilot (x = dt or rtol), G = (K/K2)^beta from the two pilots, aimed at tol/S\n\n";
    s += &format!("choice: {}\n\n", a.cost_model);
    s += &format!(
        "{:<18} {:>12} {:>10} {:>12} {:>10} {:>10} {:>6} {:>6} {:>6}  {}\n",
        "method",
        "setting",
        "pred.err",
        "pred.evals",
        "pred.cost",
        "pred.CPU s",
        "p",
        "G",
        "S",
        "pilot points (setting: error at K1 / K2)"
    );
    for c in &a.candidates {
        let pts: Vec<String> = c
            .pilots
            .iter()
            .map(|q| {
                format!(
                    "{:.2e}: {:.1e}/{:.1e}{}",
                    q.setting,
                    q.error_k1,
                    q.error_k2,
                    if q.usable { "" } else { "x" }
                )
            })
            .collect();
        if c.problem.is_empty() {
            s += &format!(
                "{:<18} {:>12.4e} {:>10.2e} {:>12.3e} {:>10.3e} {:>10.3} {:>6.2} {:>6.2} {:>6.2}  {}\n",
                c.method,
                c.setting,
                c.predicted_error,
                c.predicted_force_evaluations,
                c.predicted_cost,
                c.predicted_cpu_seconds,
                c.order,
                c.growth_factor,
                c.safety,
                pts.join(", ")
            );
        } else {
            s += &format!("{:<18} {}  {}\n", c.method, c.problem, pts.join(", "));
        }
    }
    s
}
