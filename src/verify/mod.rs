//! Verifying another engine's run of a chain against granchain: read the engine's dump,
//! rebuild the chain from its first frame, rerun it in granchain with velocity Verlet at the
//! same time step, and compare frame by frame and peak by peak; then check the theory that
//! applies (the exact two-body collision, the discrete solitary wave, energy conservation
//! computed from the dumped overlaps) and the contact law the engine actually applied,
//! fitted from the dumped forces and overlaps. A failed check comes with the most likely
//! cause where it can be recognised ([`Cause`]).
//!
//! Tolerances (docs/verifying-dem-codes.md):
//! - *rounding*: the engine integrates absolute centres, granchain displacements. A centre at
//!   `X` carries an error `eps X`, so an overlap `delta` an error `eps X / delta` relative and
//!   a force `n eps X / delta`; over `s` steps such independent errors grow like `sqrt(s)`.
//!   The bound is ten times `n eps X_max / delta_ref sqrt(s)` with `delta_ref` the largest
//!   overlap of the striker's two-body collision.
//! - *method*: an engine may use any consistent second-order scheme at this dt; velocity
//!   Verlet's own error there, estimated by Richardson extrapolation from granchain's runs at
//!   dt and dt/2 (`4/3 |y(dt) - y(dt/2)|`), is allowed on top.
//! - theory checks allow twice granchain's own deviation from the theory at the same frames
//!   (which holds the step's and the sampling's errors) plus the digits the theory is known to.

pub mod dump;
pub mod input;
pub mod report;
pub mod suite;

use crate::chain::{Chain, ChainBuilder, Material};
use crate::config::Config;
use crate::error::RunError;
use crate::integrators::Settings;
use crate::observe::{Observe, Observer, Observers, StepView};
use crate::run::Stop;
use crate::state::State;
use dump::{Dump, DumpError};
use input::Input;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Where the model the engine should have computed comes from.
#[derive(Debug, Clone)]
pub enum Source {
    /// A granchain config: E, nu, the contact exponent and dt; the dump's chain is also
    /// compared with the config's.
    Config {
        /// The config.
        config: Box<Config>,
        /// Its path, for messages.
        path: String,
    },
    /// The engine's input: `units`, `timestep`, `pair_style`/`pair_coeff`, fixes.
    Input(PathBuf),
    /// Only the flags of [`Options`].
    Flags,
}

/// What to verify and how.
#[derive(Debug, Clone)]
pub struct Options {
    /// The engine's dump.
    pub dump: PathBuf,
    /// Where E, nu and dt come from.
    pub source: Source,
    /// Young's modulus, Pa (overrides the source).
    pub youngs_modulus: Option<f64>,
    /// Poisson ratio (overrides the source).
    pub poisson_ratio: Option<f64>,
    /// Time step, s (overrides the source).
    pub dt: Option<f64>,
    /// Contact exponent (overrides the source; 1.5 by default).
    pub contact_exponent: Option<f64>,
    /// The bead whose velocity the report plots (1-based; default 4/5 of the chain).
    pub probe_bead: Option<usize>,
}

/// Why a verification could not be made (bad input: exit 2).
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// Reading a file failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The dump is unreadable.
    #[error("{0}")]
    Dump(#[from] DumpError),
    /// A value the verification needs is missing or out of range.
    #[error("{what}: {why}")]
    Setup {
        /// What.
        what: String,
        /// Why, and what to do.
        why: String,
    },
    /// The granchain rerun failed.
    #[error("granchain's rerun of the dumped chain failed: {0}")]
    Run(#[from] RunError),
}

fn setup(what: impl Into<String>, why: impl Into<String>) -> VerifyError {
    VerifyError::Setup {
        what: what.into(),
        why: why.into(),
    }
}

/// One check: a quantity of the engine's run against granchain's or the theory's.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Group: `setup`, `frames`, `peaks`, `theory`, `energy`, `contact law`.
    pub check: String,
    /// The quantity, with its unit or normalisation.
    pub quantity: String,
    /// The engine's value.
    pub engine: f64,
    /// What it is compared with.
    pub reference: f64,
    /// `granchain`, `theory` or `config`.
    pub reference_kind: &'static str,
    /// The difference the verdict is on (a relative one where the quantity says so).
    pub difference: f64,
    /// The tolerance.
    pub tolerance: f64,
    /// `difference <= tolerance` (NaN fails).
    pub passed: bool,
    /// Where the tolerance comes from.
    pub why: String,
}

impl Row {
    #[allow(clippy::too_many_arguments)]
    fn new(
        check: &str,
        quantity: impl Into<String>,
        engine: f64,
        reference: f64,
        reference_kind: &'static str,
        difference: f64,
        tolerance: f64,
        why: impl Into<String>,
    ) -> Row {
        Row {
            check: check.into(),
            quantity: quantity.into(),
            engine,
            reference,
            reference_kind,
            difference,
            tolerance,
            passed: difference.abs() <= tolerance,
            why: why.into(),
        }
    }
}

/// A recognised cause of a disagreement.
#[derive(Debug, Clone, Serialize)]
pub struct Cause {
    /// Short name: `linear-spring`, `stiffness`, `damping`, `dt-stability`, `dt`,
    /// `precompression`, `setup`, `unrecognised`.
    pub name: &'static str,
    /// What was seen and what to change.
    pub text: String,
}

/// The velocity of one bead in both codes, for the figure.
#[derive(Debug, Clone, Default)]
pub struct ProbeSeries {
    /// 1-based bead.
    pub bead: usize,
    /// Frame times, s.
    pub time: Vec<f64>,
    /// The engine's velocity, m/s.
    pub engine: Vec<f64>,
    /// granchain's velocity, m/s.
    pub granchain: Vec<f64>,
    /// Velocity scale (largest initial speed), m/s.
    pub scale: f64,
}

/// Force against overlap of the first contact, as the engine applied it.
#[derive(Debug, Clone, Default)]
pub struct LawPoints {
    /// `(overlap m, force N)` rebuilt from the dump.
    pub engine: Vec<(f64, f64)>,
    /// `k` and `n` of the expected law.
    pub expected: (f64, f64),
}

/// The result of a verification.
#[derive(Debug, Clone)]
pub struct Verification {
    /// The dump.
    pub dump: String,
    /// Where the model came from.
    pub source: String,
    /// Beads.
    pub beads: usize,
    /// Frames.
    pub frames: usize,
    /// Steps from the first to the last frame.
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Expected contact exponent.
    pub exponent: f64,
    /// Plane-strain modulus Y = E/(1-nu^2) of the expected law, Pa.
    pub plane_strain_modulus: f64,
    /// Static precompression force found in the first frame, N.
    pub precompression: f64,
    /// The checks.
    pub rows: Vec<Row>,
    /// Recognised causes (empty when everything agrees).
    pub causes: Vec<Cause>,
    /// Remarks that are not verdicts.
    pub notes: Vec<String>,
    /// The probe bead's velocity in both codes.
    pub probe: ProbeSeries,
    /// The first contact's force law.
    pub law: LawPoints,
    /// Wall time of granchain's two reruns, s.
    pub granchain_seconds: f64,
}

impl Verification {
    /// True when every check passed.
    pub fn agrees(&self) -> bool {
        self.rows.iter().all(|r| r.passed)
    }

    /// The failed checks.
    pub fn failures(&self) -> Vec<&Row> {
        self.rows.iter().filter(|r| !r.passed).collect()
    }
}

/// The damping the engine should have computed, in granchain's terms.
#[derive(Debug, Clone)]
enum ExpectedDamping {
    /// From a config: its model, rule and coefficients (one, or one per contact).
    Config(crate::chain::DampingSpec),
    /// From pair granular lines: (type field I, type field J, model keyword, eta_n0), the
    /// rule, converted per contact once the dump's masses and types are known.
    Pairs(
        Vec<(String, String, String, f64)>,
        crate::chain::law::ContactEnd,
    ),
}

/// The model the engine should have computed.
struct Expected {
    damping: Option<ExpectedDamping>,
    y: f64,
    exponent: f64,
    dt: f64,
    linear_k: Option<f64>,
    input: Option<Input>,
    config: Option<(Box<Config>, String)>,
    source: String,
}

fn expected(opts: &Options, dump: &Dump) -> Result<Expected, VerifyError> {
    let mut e = Expected {
        damping: None,
        y: f64::NAN,
        exponent: 1.5,
        dt: f64::NAN,
        linear_k: None,
        input: None,
        config: None,
        source: "flags".into(),
    };
    let (mut youngs, mut nu) = (None, None);
    match &opts.source {
        Source::Config { config, path } => {
            youngs = Some(config.chain.youngs_modulus);
            nu = Some(config.chain.poisson_ratio);
            e.exponent = config.chain.contact_exponent;
            e.dt = config.integrator.dt;
            let r = config
                .resolve()
                .map_err(|err| setup(path.clone(), err.to_string()))?;
            e.damping = r.chain.damping.as_ref().map(|d| {
                ExpectedDamping::Config(crate::chain::DampingSpec {
                    model: d.model,
                    end: d.end,
                    coefficients: d.coefficient.clone(),
                })
            });
            e.config = Some((config.clone(), path.clone()));
            e.source = format!("config {path}");
        }
        Source::Input(p) => {
            let text = std::fs::read_to_string(p).map_err(|err| VerifyError::Io {
                path: p.display().to_string(),
                message: err.to_string(),
            })?;
            let inp = Input::parse(&text, &p.display().to_string())?;
            if let Some(dt) = inp.dt {
                e.dt = dt;
            }
            if let Some(law) = inp.laws.first() {
                e.exponent = law.exponent;
                if let Some((ye, ynu)) = law.material {
                    youngs = Some(ye);
                    nu = Some(ynu);
                } else if let Some(y) = law.plane_strain_modulus {
                    e.y = y;
                }
                e.linear_k = law.linear_stiffness;
                for other in &inp.laws[1..] {
                    if other.exponent != law.exponent
                        || other.plane_strain_modulus != law.plane_strain_modulus
                        || other.linear_stiffness != law.linear_stiffness
                    {
                        return Err(setup(
                            format!("{}: pair_coeff", p.display()),
                            format!(
                                "the input gives different laws (`{}` and `{}`); granchain's chain \
                                 has one law, so verify one material at a time",
                                law.text, other.text
                            ),
                        ));
                    }
                }
            }
            // pair granular's damping models with a granchain equivalent: viscoelastic
            // (eta_n0 a m_eff), velocity (eta_n0), mass_velocity (eta_n0 m_eff). Others (tsuji,
            // the gran/* styles' gamma_n, LIGGGHTS' restitution) stay "damping left on".
            let damped: Vec<&input::PairLaw> = inp
                .laws
                .iter()
                .filter(|l| {
                    l.damping != 0.0
                        && inp.pair_style.as_deref().map(str::trim) == Some("granular")
                        && matches!(
                            l.damping_model.as_str(),
                            "viscoelastic" | "velocity" | "mass_velocity"
                        )
                })
                .collect();
            if !damped.is_empty() {
                let limit = damped[0].limit_damping;
                if damped.iter().any(|l| l.limit_damping != limit) {
                    return Err(setup(
                        format!("{}: pair_coeff", p.display()),
                        "limit_damping on some pair_coeff lines only: granchain's chain has one end-of-contact rule",
                    ));
                }
                use crate::chain::law::ContactEnd;
                e.damping = Some(ExpectedDamping::Pairs(
                    inp.laws
                        .iter()
                        .map(|l| {
                            (
                                l.types.0.clone(),
                                l.types.1.clone(),
                                l.damping_model.clone(),
                                l.damping,
                            )
                        })
                        .collect(),
                    if limit {
                        ContactEnd::Force
                    } else {
                        ContactEnd::Overlap
                    },
                ));
            }
            e.source = format!("input {}", p.display());
            e.input = Some(inp);
        }
        Source::Flags => {}
    }
    if let Some(x) = opts.youngs_modulus {
        youngs = Some(x);
    }
    if let Some(x) = opts.poisson_ratio {
        nu = Some(x);
    }
    if let Some(x) = opts.contact_exponent {
        e.exponent = x;
    }
    if let Some(x) = opts.dt {
        e.dt = x;
    }
    if let Some(ye) = youngs {
        let nu = nu.unwrap_or(0.0);
        if !(nu > -1.0 && nu < 0.5) {
            return Err(setup(
                format!("--poisson-ratio {nu}"),
                "must lie in (-1, 0.5)",
            ));
        }
        e.y = ye / (1.0 - nu * nu);
    }
    if let Some(k) = e.linear_k {
        // A linear spring given by its constant: the modulus whose granchain contact has it.
        let r = &dump.radius;
        if r.iter().any(|&x| x != r[0]) {
            return Err(setup(
                "hooke k",
                "a linear spring constant with beads of different radii: granchain forms each \
                 contact's constant from the radii, so it cannot give all contacts this k",
            ));
        }
        e.y = 1.5 * k / (0.5 * r[0]).sqrt();
    }
    if !(e.y.is_finite() && e.y > 0.0) {
        return Err(setup(
            "--youngs-modulus",
            "missing: give --youngs-modulus and --poisson-ratio, a --config, or an --input whose \
             pair_coeff line holds the law (hertz/material E damping nu)",
        ));
    }
    if !(e.dt.is_finite() && e.dt > 0.0) {
        return Err(setup(
            "--dt",
            "missing: give --dt (s), a --config, or an --input with a `timestep` line",
        ));
    }
    if !(e.exponent.is_finite() && e.exponent >= 1.0) {
        return Err(setup(
            format!("--contact-exponent {}", e.exponent),
            "must be >= 1 (3/2 is Hertz)",
        ));
    }
    Ok(e)
}

/// Records the full state at chosen step numbers.
struct FrameRecorder {
    steps: Vec<u64>,
    next: usize,
    frames: Vec<State>,
}

impl Observer for FrameRecorder {
    fn start(&mut self, _chain: &Chain, s: &State) -> Result<(), RunError> {
        if self.steps.first() == Some(&0) {
            self.frames.push(s.clone());
            self.next = 1;
        }
        Ok(())
    }
    fn observe(&mut self, _chain: &Chain, view: &StepView) -> Result<(), RunError> {
        if self.steps.get(self.next) == Some(&view.step) {
            self.frames.push(view.cur.clone());
            self.next += 1;
        }
        Ok(())
    }
}

/// granchain's velocity Verlet run of `chain` at `dt`, recorded at `steps` (counted from the
/// first frame).
fn rerun(chain: &Chain, v0: &[f64], dt: f64, steps: &[u64]) -> Result<Vec<State>, VerifyError> {
    let entry =
        crate::integrators::find("velocity-verlet").map_err(|e| setup("method", e.to_string()))?;
    let mut method = (entry.make)(&Settings {
        dt,
        rtol: 1e-8,
        atol: None,
    });
    let last = *steps.last().unwrap_or(&0);
    let observe = Observe {
        peak_threshold: f64::INFINITY,
        invariants_every: u64::MAX,
        invariants_interval: None,
        limits: crate::observe::invariants::Limits {
            overlap: f64::INFINITY,
            energy_error: f64::INFINITY,
        },
        ..Observe::default()
    };
    let mut observers = Observers::new(chain, &observe);
    observers.push(Box::new(FrameRecorder {
        steps: steps.to_vec(),
        next: 0,
        frames: Vec::with_capacity(steps.len()),
    }));
    let initial = State::at_rest_with_velocities(chain, v0.to_vec());
    let stop = Stop {
        end_time: Some(last as f64 * dt),
        peak_passed_bead: None,
    };
    let mut out =
        crate::run::run_with_observers(chain, initial, method.as_mut(), stop, observers, None)?;
    let rec = out
        .other_observers
        .iter_mut()
        .find_map(|o| (o.as_mut() as &mut dyn std::any::Any).downcast_mut::<FrameRecorder>())
        .expect("the recorder was pushed");
    let frames = std::mem::take(&mut rec.frames);
    if frames.len() != steps.len() {
        return Err(setup(
            "rerun",
            format!(
                "granchain recorded {} of {} frames",
                frames.len(),
                steps.len()
            ),
        ));
    }
    Ok(frames)
}

/// A frame in granchain's variables: displacement from the first frame, velocity,
/// acceleration, time.
struct Sampled {
    t: Vec<f64>,
    u: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

fn from_states(states: &[State], t: &[f64]) -> Sampled {
    Sampled {
        t: t.to_vec(),
        u: states.iter().map(|s| s.x.to_vec()).collect(),
        v: states.iter().map(|s| s.v.to_vec()).collect(),
        a: states.iter().map(|s| s.a.to_vec()).collect(),
    }
}

/// First velocity peak of every bead above `threshold`, on the cubic Hermite interpolant of
/// the frames (v with derivative a), as granchain's peak observer defines it.
fn first_peaks(s: &Sampled, threshold: f64) -> Vec<Option<(f64, f64)>> {
    let n = s.v[0].len();
    let mut out = vec![None; n];
    for (i, slot) in out.iter_mut().enumerate() {
        if s.a[0][i] <= 0.0 && s.v[0][i] > threshold {
            *slot = Some((s.t[0], s.v[0][i]));
            continue;
        }
        for k in 0..s.t.len() - 1 {
            let (a0, a1) = (s.a[k][i], s.a[k + 1][i]);
            if a0 > 0.0 && a1 <= 0.0 {
                let h = s.t[k + 1] - s.t[k];
                let (th, vm) =
                    crate::numerics::hermite::maximum(s.v[k][i], a0, s.v[k + 1][i], a1, h);
                if vm > threshold {
                    *slot = Some((s.t[k] + th * h, vm));
                    break;
                }
            }
        }
    }
    out
}

/// Time around bead `i`'s first peak during which its velocity is at least half the peak,
/// crossings on the Hermite interpolant; NaN when not contained in the frames.
fn fwhm(s: &Sampled, i: usize, peak: (f64, f64)) -> f64 {
    let half = 0.5 * peak.1;
    let k = match s.t.iter().position(|&t| t >= peak.0) {
        Some(k) => k,
        None => return f64::NAN,
    };
    let hz = crate::numerics::hermite::falling_zero;
    let mut r = k;
    while r + 1 < s.t.len() && s.v[r + 1][i] >= half {
        r += 1;
    }
    let mut l = k.saturating_sub(1);
    while l > 0 && s.v[l][i] >= half {
        l -= 1;
    }
    if r + 1 >= s.t.len() || s.v[l][i] >= half || s.v[r][i] < half {
        return f64::NAN;
    }
    let h = s.t[r + 1] - s.t[r];
    let right = s.t[r]
        + h * hz(
            s.v[r][i] - half,
            s.a[r][i],
            s.v[r + 1][i] - half,
            s.a[r + 1][i],
            h,
        );
    let h = s.t[l + 1] - s.t[l];
    // A rising crossing is a falling one of half - v.
    let left = s.t[l]
        + h * hz(
            half - s.v[l][i],
            -s.a[l][i],
            half - s.v[l + 1][i],
            -s.a[l + 1][i],
            h,
        );
    right - left
}

/// Contact forces rebuilt from per-bead forces: `F_0 = F_ext - m_0 a_0`,
/// `F_j = F_{j-1} - m_j a_j` (compression positive), with overlaps from displacements.
/// Only overlaps above `min_fraction` of the largest one the code reached are kept: below,
/// the rebuilt force is a small difference of large sums. On a damped chain the damping
/// force `eta(delta) delta'` is taken off, leaving the elastic part to fit; `lag` is how far
/// before the frame the code's force saw the velocities (dt/2 for fix nve/sphere, whose force
/// at a frame used `v - (dt/2) a`; 0 for granchain), and samples where the force is nearly
/// clipped (below 1% of the contact's largest) are left out.
fn contact_samples(
    chain: &Chain,
    s: &Sampled,
    min_fraction: f64,
    lag: f64,
) -> Vec<Vec<(f64, f64)>> {
    let n = chain.len();
    let largest = (0..s.t.len())
        .flat_map(|k| (0..n - 1).map(move |j| (k, j)))
        .fold(0.0f64, |m, (k, j)| m.max(chain.overlap(&s.u[k], j)));
    let min_overlap = min_fraction * largest;
    let mut per = vec![Vec::new(); n - 1];
    let mut f_max = vec![0.0f64; n - 1];
    for k in 0..s.t.len() {
        let mut f = chain.left_external_force();
        for (j, samples) in per.iter_mut().enumerate() {
            f -= chain.mass[j] * s.a[k][j];
            f_max[j] = f_max[j].max(f);
            let d = chain.overlap(&s.u[k], j);
            let elastic = match &chain.damping {
                Some(dm) if d > 0.0 => {
                    let rate = (s.v[k][j] - s.v[k][j + 1]) - lag * (s.a[k][j] - s.a[k][j + 1]);
                    f - viscosity(chain, dm, j, d) * rate
                }
                _ => f,
            };
            if d > min_overlap && f > 0.0 {
                samples.push((d, elastic, f));
            }
        }
    }
    per.into_iter()
        .zip(f_max)
        .map(|(v, fm)| {
            v.into_iter()
                .filter(|p| chain.damping.is_none() || p.2 > 0.01 * fm)
                .map(|p| (p.0, p.1))
                .collect()
        })
        .collect()
}

/// `eta(delta)` of contact `j` of a damped chain (docs/dissipation.md §1).
fn viscosity(chain: &Chain, d: &crate::chain::law::Damping, j: usize, delta: f64) -> f64 {
    use crate::chain::law::DampingModel;
    match d.model {
        DampingModel::Viscoelastic => {
            d.coefficient[j] * chain.law.tangent(chain.stiffness[j], delta)
        }
        DampingModel::Dashpot => d.coefficient[j],
    }
}

/// The velocity bound of the damping's half-step lag (see its use in [`verify_dump`]), m/s:
/// `2 (dt/2) max_i sum_{contacts j of i} eta_max_j TV_j / m_i` from granchain's frames; 0 for
/// an elastic chain.
fn stale_velocity_bound(chain: &Chain, g: &Sampled, dt: f64) -> f64 {
    let Some(d) = &chain.damping else {
        return 0.0;
    };
    let n = chain.len();
    let mut per_contact = vec![0.0f64; n - 1];
    for (j, pc) in per_contact.iter_mut().enumerate() {
        let (mut eta_max, mut tv) = (0.0f64, 0.0f64);
        for k in 0..g.t.len() {
            let delta = chain.overlap(&g.u[k], j);
            if delta > 0.0 {
                eta_max = eta_max.max(viscosity(chain, d, j, delta));
            }
            if k > 0 {
                let rel = |k: usize| g.v[k][j] - g.v[k][j + 1];
                tv += (rel(k) - rel(k - 1)).abs();
            }
        }
        *pc = eta_max * tv;
    }
    let worst = (0..n)
        .map(|i| {
            let left = if i > 0 { per_contact[i - 1] } else { 0.0 };
            let right = if i < n - 1 { per_contact[i] } else { 0.0 };
            (left + right) / chain.mass[i]
        })
        .fold(0.0f64, f64::max);
    dt * worst
}

/// The theory of a damped two-body collision: the coefficient of restitution against
/// granchain's converged reference (viscoelastic Hertz, Hertz with a dashpot) or the closed
/// form (linear spring with a dashpot), docs/dissipation.md §2.
fn damped_theory_checks(
    chain: &Chain,
    e: &Sampled,
    g: &Sampled,
    dt: f64,
    rounding: f64,
    rows: &mut Vec<Row>,
    notes: &mut Vec<String>,
) {
    use crate::chain::law::DampingModel;
    use crate::theory::restitution_reference::{reference, ScaledDamping};
    let n = chain.len();
    let v0 = &e.v[0];
    let Some(d) = &chain.damping else { return };
    if !(n == 2 && v0[0] != 0.0 && v0[1] == 0.0 && chain.precompression == 0.0) {
        notes.push("damped chain: no closed-form theory for more than two beads; the checks are against granchain's rerun".into());
        return;
    }
    let last = e.t.len() - 1;
    // Apart and moving apart: the overlap negative (under the force rule it recovers after
    // the force has vanished).
    let apart = |s: &Sampled| chain.overlap(&s.u[last], 0) < 0.0 && s.v[last][1] > s.v[last][0];
    if !(apart(e) && apart(g)) {
        notes.push("two-body: the beads had not separated by the last frame; run longer for the restitution".into());
        return;
    }
    let v = v0[0];
    let (m1, m2) = (chain.mass[0], chain.mass[1]);
    let m_eff = m1 * m2 / (m1 + m2);
    let k = chain.stiffness[0];
    let coeff = d.coefficient[0];
    let eps = |s: &Sampled| (s.v[last][1] - s.v[last][0]) / v;
    let (ee, eg) = (eps(e), eps(g));
    let n_exp = chain.law.exponent();
    let (theory, th_err, what) = match (d.model, n_exp == 1.0) {
        (DampingModel::Dashpot, true) => {
            match crate::theory::restitution::dashpot_linear(k, coeff, m_eff, d.end) {
                Some(x) => (
                    x,
                    0.0,
                    "exact restitution of a linear spring-dashpot".to_string(),
                ),
                None => return,
            }
        }
        (DampingModel::Viscoelastic, _) => {
            let beta = crate::theory::restitution::beta(coeff, k, m_eff, v);
            let r = reference(ScaledDamping::Viscoelastic(beta), d.end, 128_000);
            (
                r.epsilon,
                r.change,
                format!("granchain's converged reference at beta = {beta:.4e}"),
            )
        }
        (DampingModel::Dashpot, false) => {
            let t = (m_eff / k).powf(0.4) * v.abs().powf(-0.2);
            let gamma = coeff * t / m_eff;
            let r = reference(ScaledDamping::Dashpot(gamma), d.end, 128_000);
            (
                r.epsilon,
                r.change,
                format!("granchain's converged reference at gamma = {gamma:.4e}"),
            )
        }
    };
    // The lag of the damping force by dt/2 changes the rebound by at most
    // (dt/2) (eta_max/m_eff) int |dv_rel| = (dt/2) (eta_max/m_eff) v (1 + eps) (v_rel falls
    // monotonically while the force pushes); allowed twice.
    let eta_max = (0..g.t.len())
        .map(|kk| chain.overlap(&g.u[kk], 0))
        .filter(|&x| x > 0.0)
        .map(|x| viscosity(chain, d, 0, x))
        .fold(0.0f64, f64::max);
    let lag = dt * eta_max / m_eff * (1.0 + eg.abs());
    let dg = (eg - theory).abs();
    let tol = 2.0 * dg.max(rounding) + th_err + lag;
    rows.push(Row::new(
        "theory",
        format!("two-body restitution e = (v2' - v1')/v1 ({:?} damping, {:?} rule, s = m2/m1 = {:.4})", d.model, d.end, m2 / m1).to_lowercase(),
        ee,
        theory,
        "theory",
        ee - theory,
        tol,
        format!("{what}; twice granchain's deviation ({dg:.1e}) or the rounding bound, + the reference's convergence {th_err:.1e}, + the damping's half-step lag dt (eta_max/m_eff)(1+e) = {lag:.1e}"),
    ));
    let dge = (ee - eg).abs();
    rows.push(Row::new(
        "theory",
        "two-body restitution: engine against granchain's rerun",
        ee,
        eg,
        "granchain",
        ee - eg,
        2.0 * rounding + lag + (eg - theory).abs().max(th_err),
        format!("the damping's half-step lag {lag:.1e} + rounding + granchain's own error at this dt ({:.1e}); difference {dge:.1e}", (eg - theory).abs()),
    ));
}

/// Least-squares fit of `ln(F/k_j) = ln r + n ln d` over the samples of several contacts:
/// returns `(n, r)`.
fn fit_law(chain: &Chain, per: &[Vec<(f64, f64)>], contacts: &[usize]) -> Option<(f64, f64)> {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for &j in contacts {
        for &(d, f) in &per[j] {
            x.push(d.ln());
            y.push((f / chain.stiffness[j]).ln());
        }
    }
    if x.len() < 4 {
        return None;
    }
    let n = crate::numerics::fit::least_squares_slope(&x, &y);
    let mx = x.iter().sum::<f64>() / x.len() as f64;
    let my = y.iter().sum::<f64>() / y.len() as f64;
    Some((n, (my - n * mx).exp()))
}

/// The larger of two deviations, NaN if either is: a NaN in the engine's output must fail.
fn worse(m: f64, d: f64) -> f64 {
    if m.is_nan() || d.is_nan() {
        f64::NAN
    } else {
        m.max(d)
    }
}

/// Energy of every frame (kinetic plus the contacts' potential from the overlaps, with the
/// work of the precompression's end forces), relative to the first: the largest deviation
/// and the last frame's.
fn energy_drift(chain: &Chain, s: &Sampled) -> (f64, f64) {
    let e0 = chain.energy(&s.u[0], &s.v[0]);
    let mut worst: f64 = 0.0;
    let mut last = 0.0;
    for k in 0..s.t.len() {
        let e = chain.energy(&s.u[k], &s.v[k]);
        last = e / e0 - 1.0;
        worst = worse(worst, last.abs());
    }
    (worst, last)
}

/// Verify the engine's dump as `opts` says.
pub fn verify(opts: &Options) -> Result<Verification, VerifyError> {
    let path = opts.dump.display().to_string();
    let text = std::fs::read_to_string(&opts.dump).map_err(|e| VerifyError::Io {
        path: path.clone(),
        message: e.to_string(),
    })?;
    let dump = Dump::parse(&text, &path)?;
    verify_dump(&dump, &path, opts)
}

/// Verify an already parsed dump (`path` names it in the report).
pub fn verify_dump(dump: &Dump, path: &str, opts: &Options) -> Result<Verification, VerifyError> {
    let exp = expected(opts, dump)?;
    let n = dump.atoms();
    if n < 2 {
        return Err(setup(
            path,
            "the dump holds one atom; a chain needs at least two",
        ));
    }
    if dump.frames.len() < 3 {
        return Err(setup(path, format!("the dump holds {} frame(s); verify needs at least 3 (dump more often or run longer)", dump.frames.len())));
    }
    let f0 = &dump.frames[0];
    for (i, (&m, &r)) in dump.mass.iter().zip(&dump.radius).enumerate() {
        if !(m.is_finite() && m > 0.0 && r.is_finite() && r > 0.0) {
            return Err(setup(
                format!("{path}: atom {}", i + 1),
                format!("mass {m} kg and radius {r} m must be finite and > 0"),
            ));
        }
    }
    for i in 0..n {
        if !(f0.x[i].is_finite() && f0.v[i].is_finite() && f0.f[i].is_finite()) {
            return Err(setup(
                format!("{path}: atom {} of the first frame", i + 1),
                "x, vx and fx must be finite",
            ));
        }
    }
    // The chain from the first frame: masses, radii, and the static overlaps of a
    // precompression (or beads just touching).
    let mat = Material {
        youngs_modulus: exp.y,
        poisson_ratio: 0.0,
    };
    let damping = match &exp.damping {
        None => None,
        Some(ExpectedDamping::Config(spec)) => Some(spec.clone()),
        Some(ExpectedDamping::Pairs(lines, end)) => {
            Some(pair_damping(lines, *end, dump, exp.y, exp.exponent)?)
        }
    };
    let build = |f0: f64| {
        let b = ChainBuilder::explicit(dump.mass.clone(), dump.radius.clone(), vec![mat; n])
            .exponent(exp.exponent)
            .precompression(f0);
        match &damping {
            Some(d) => b.damping(d.model, d.end, d.coefficients.clone()),
            None => b,
        }
        .build()
        .map_err(|e| setup("the dumped chain", e.to_string()))
    };
    let bare = build(0.0)?;
    let mut static_force = Vec::with_capacity(n - 1);
    for j in 0..n - 1 {
        let gap = f0.x[j + 1] - f0.x[j];
        if gap <= 0.0 {
            return Err(setup(
                format!("{path}: atoms {} and {}", j + 1, j + 2),
                "are not in chain order along x in the first frame: atom ids must number the beads from one end",
            ));
        }
        let d = dump.radius[j] + dump.radius[j + 1] - gap;
        // Centres carry eps |x|; touching beads may show a few ulp of overlap or gap.
        let slack = 64.0 * f64::EPSILON * f0.x[j].abs().max(f0.x[j + 1].abs()).max(dump.radius[j]);
        if d < -slack {
            return Err(setup(
                format!("{path}: atoms {} and {}", j + 1, j + 2),
                format!("start {:.3e} m apart: granchain's chains start in contact (touching or precompressed)", -d),
            ));
        }
        static_force.push(if d > slack {
            bare.law.force(bare.stiffness[j], d)
        } else {
            0.0
        });
    }
    let f_pre = static_force.iter().sum::<f64>() / static_force.len() as f64;
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let mut causes = Vec::new();
    if f_pre > 0.0 {
        let spread = static_force
            .iter()
            .fold(0.0f64, |m, f| m.max((f / f_pre - 1.0).abs()));
        // A static overlap d0 from centres of size X carries eps X / d0; the force n times that.
        let x_max = f0.x.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let d0 = (f_pre / bare.stiffness[0]).powf(1.0 / exp.exponent);
        let tol = 100.0 * exp.exponent * f64::EPSILON * x_max / d0 + 1e-12;
        rows.push(Row::new(
            "setup",
            "static forces of the first frame: largest |F_j/F0 - 1|",
            spread,
            0.0,
            "theory",
            spread,
            tol,
            "one precompression F0 on every contact; 100 n eps X_max / d0 from the rounding of the centres",
        ));
    }
    let chain = build(f_pre)?;
    let v0 = f0.v.clone();
    let v_scale = v0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if v_scale == 0.0 {
        return Err(setup(
            format!("{path}: first frame"),
            "every atom is at rest: nothing to verify",
        ));
    }
    let first_step = f0.step;
    let steps: Vec<u64> = dump.frames.iter().map(|f| f.step - first_step).collect();
    let n_steps = *steps.last().unwrap();
    let dt = exp.dt;
    let times: Vec<f64> = steps.iter().map(|&s| s as f64 * dt).collect();

    // The engine's frames in granchain's variables.
    let engine = Sampled {
        t: times.clone(),
        u: dump
            .frames
            .iter()
            .map(|f| f.x.iter().zip(&f0.x).map(|(x, x0)| x - x0).collect())
            .collect(),
        v: dump.frames.iter().map(|f| f.v.clone()).collect(),
        a: dump
            .frames
            .iter()
            .map(|f| f.f.iter().zip(&dump.mass).map(|(f, m)| f / m).collect())
            .collect(),
    };

    let wall = std::time::Instant::now();
    let g = from_states(&rerun(&chain, &v0, dt, &steps)?, &times);
    let half_steps: Vec<u64> = steps.iter().map(|s| 2 * s).collect();
    let g2 = from_states(&rerun(&chain, &v0, 0.5 * dt, &half_steps)?, &times);
    let granchain_seconds = wall.elapsed().as_secs_f64();

    // Scales of the tolerances.
    let n_exp = exp.exponent;
    let mut delta_ref: f64 = 0.0;
    let fastest = (0..n)
        .max_by(|&a, &b| v0[a].abs().total_cmp(&v0[b].abs()))
        .unwrap();
    for j in [fastest.saturating_sub(1), fastest.min(n - 2)] {
        let (m1, m2) = (chain.mass[j], chain.mass[j + 1]);
        let mu = m1 * m2 / (m1 + m2);
        let d = ((n_exp + 1.0) * mu * v_scale * v_scale / (2.0 * chain.stiffness[j]))
            .powf(1.0 / (n_exp + 1.0));
        delta_ref = delta_ref.max(d + chain.rest_overlap[j]);
    }
    let x_max = dump
        .frames
        .iter()
        .flat_map(|f| f.x.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let eps_force = n_exp * f64::EPSILON * x_max.max(dump.radius[0]) / delta_ref;
    let rounding = 10.0 * eps_force * (n_steps.max(1) as f64).sqrt();
    let rounding_why = format!(
        "rounding 10 n eps X_max/delta_ref sqrt(steps) = {rounding:.2e} (X_max {x_max:.3} m, delta_ref {delta_ref:.3e} m, {n_steps} steps)"
    );

    // A damped chain: fix nve/sphere evaluates the damping force at x_{n+1} with the
    // half-step velocity v_{n+1/2} (the pair style sees the velocities of the moment), where
    // granchain's trapezoidal kick uses v_{n+1}. The engine's acceleration is then off by
    // (eta/m)|v_{n+1} - v_{n+1/2}| = (eta/m)(dt/2)|a_rel| per contact, a first-order term
    // granchain's Richardson estimate does not hold; integrated over the run it moves a bead's
    // velocity by at most (dt/2) sum_contacts (eta_max/m) int |a_rel| dt = (dt/2) sum (eta_max/m)
    // TV(v_rel), with TV the total variation of the contact's relative velocity over
    // granchain's frames. Allowed twice (the frames under-sample TV; second-order terms).
    let stale = stale_velocity_bound(&chain, &g, dt) / v_scale;
    let stale_why = if chain.is_damped() {
        format!(" + the engine's half-step velocity in the damping force (dt/2) sum (eta_max/m) TV(v_rel), twice: {stale:.2e}")
    } else {
        String::new()
    };

    // Setup against the config, and the engine's dt.
    if let Some(tdt) = dump
        .frames
        .iter()
        .rev()
        .find_map(|f| f.time.map(|t| (t, f.step)))
    {
        if tdt.1 > 0 {
            let engine_dt = tdt.0 / tdt.1 as f64;
            let d = engine_dt / dt - 1.0;
            rows.push(Row::new(
                "setup",
                "time step from the dump's TIME/TIMESTEP, s",
                engine_dt,
                dt,
                "config",
                d,
                1e-9,
                "relative; the dumped time carries 16 digits",
            ));
            if d.abs() > 1e-9 {
                causes.push(Cause { name: "dt", text: format!("the engine ran at dt = {engine_dt:.6e} s, not {dt:.6e} s: set `timestep {dt:e}` or verify with --dt {engine_dt:e}") });
            }
        }
    }
    if let Some((config, cpath)) = &exp.config {
        match config.resolve() {
            Ok(r) if r.chain.len() == n => {
                let rel = |a: &[f64], b: &[f64], scale: f64| {
                    a.iter().zip(b).fold(0.0f64, |m, (x, y)| {
                        m.max(
                            ((x - y)
                                / if scale > 0.0 {
                                    scale
                                } else {
                                    y.abs().max(1e-300)
                                })
                            .abs(),
                        )
                    })
                };
                let dm = rel(&dump.mass, &r.chain.mass, 0.0);
                let dr = rel(&dump.radius, &r.chain.radius, 0.0);
                let dv = rel(&v0, &r.velocities, v_scale);
                let why = "relative; the input gives 17 digits and the engine forms mass = rho (4/3) pi R^3: a few ulp";
                rows.push(Row::new(
                    "setup",
                    "masses vs the config: largest relative difference",
                    dm,
                    0.0,
                    "config",
                    dm,
                    1e-12,
                    why,
                ));
                rows.push(Row::new(
                    "setup",
                    "radii vs the config: largest relative difference",
                    dr,
                    0.0,
                    "config",
                    dr,
                    1e-12,
                    why,
                ));
                rows.push(Row::new(
                    "setup",
                    "initial velocities vs the config (of the largest speed)",
                    dv,
                    0.0,
                    "config",
                    dv,
                    1e-12,
                    why,
                ));
                if dr > 1e-12 {
                    causes.push(Cause { name: "setup", text: format!("the engine's radii differ from {cpath}'s by up to {:.3e} relative: a wrong diameter changes R_eff and the mass", dr) });
                }
                if dm > 1e-12 {
                    causes.push(Cause { name: "setup", text: format!("the engine's masses differ from {cpath}'s by up to {:.3e} relative (density or diameter)", dm) });
                }
                if dv > 1e-12 {
                    causes.push(Cause {
                        name: "setup",
                        text: "the engine's initial velocities differ from the config's".into(),
                    });
                }
                if (f_pre - config.chain.precompression).abs()
                    > 1e-6 * config.chain.precompression.max(1e-300)
                    && (f_pre > 0.0 || config.chain.precompression > 0.0)
                {
                    causes.push(Cause { name: "precompression", text: format!("the first frame's static overlaps hold F0 = {f_pre:.6e} N, the config asks for {:.6e} N", config.chain.precompression) });
                }
            }
            Ok(r) => {
                rows.push(Row::new(
                    "setup",
                    "beads vs the config",
                    n as f64,
                    r.chain.len() as f64,
                    "config",
                    n as f64 - r.chain.len() as f64,
                    0.0,
                    "the same chain",
                ));
            }
            Err(e) => return Err(setup(cpath.clone(), e.to_string())),
        }
    }

    // Frame by frame.
    let mut dv_max: f64 = 0.0;
    let mut vv_v: f64 = 0.0;
    let mut at = (0usize, 0usize);
    for k in 0..times.len() {
        for i in 0..n {
            let d = (engine.v[k][i] - g.v[k][i]).abs() / v_scale;
            if d.is_nan() || d > dv_max {
                at = (i, k);
            }
            dv_max = worse(dv_max, d);
            vv_v = vv_v.max(4.0 / 3.0 * (g.v[k][i] - g2.v[k][i]).abs() / v_scale);
        }
    }
    rows.push(Row::new("frames", format!("velocities: largest |v_engine - v_granchain| / v_max over all frames and beads (bead {} at t = {:.4e} s)", at.0 + 1, times[at.1]), dv_max, 0.0, "granchain", dv_max, rounding + vv_v + stale,
        format!("{rounding_why} + velocity Verlet's error at this dt {vv_v:.2e} (Richardson, dt vs dt/2){stale_why}")));

    // Peak by peak.
    let threshold = 1e-3 * v_scale;
    let pe = first_peaks(&engine, threshold);
    let pg = first_peaks(&g, threshold);
    let pg2 = first_peaks(&g2, threshold);
    let (mut dt_max, mut dvp_max, mut vv_t, mut vv_p) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut missing = Vec::new();
    let mut compared = 0usize;
    for i in 0..n {
        match (pe[i], pg[i]) {
            (Some(e), Some(r)) => {
                compared += 1;
                if r.0 > 0.0 {
                    let d = (e.0 - r.0).abs() / r.0;
                    dt_max = worse(dt_max, d);
                }
                let d = (e.1 - r.1).abs() / r.1;
                dvp_max = worse(dvp_max, d);
                if let Some(r2) = pg2[i] {
                    if r.0 > 0.0 {
                        vv_t = vv_t.max(4.0 / 3.0 * (r.0 - r2.0).abs() / r.0);
                    }
                    vv_p = vv_p.max(4.0 / 3.0 * (r.1 - r2.1).abs() / r.1);
                }
            }
            (None, None) => {}
            _ => missing.push(i + 1),
        }
    }
    // The damping's half-step lag, relative: the velocity bound over the smallest peak
    // compared, and a delay of the damping force by dt/2 moving a peak by at most that (twice).
    let (stale_p, stale_t) = if chain.is_damped() {
        let v_min = pg
            .iter()
            .flatten()
            .fold(f64::INFINITY, |m, p| m.min(p.1.abs()));
        let t_min = pg
            .iter()
            .flatten()
            .filter(|p| p.0 > 0.0)
            .fold(f64::INFINITY, |m, p| m.min(p.0));
        (
            stale * v_scale / v_min,
            if t_min.is_finite() { dt / t_min } else { 0.0 },
        )
    } else {
        (0.0, 0.0)
    };
    vv_t += stale_t;
    vv_p += stale_p;
    let peak_why = |vv: f64| {
        format!(
            "{rounding_why} + velocity Verlet's error at this dt{} {vv:.2e} (Richardson)",
            if chain.is_damped() {
                " and the damping's half-step lag"
            } else {
                ""
            }
        )
    };
    rows.push(Row::new(
        "peaks",
        format!("first-peak times: largest relative difference ({compared} beads)"),
        dt_max,
        0.0,
        "granchain",
        dt_max,
        rounding + vv_t,
        peak_why(vv_t),
    ));
    rows.push(Row::new(
        "peaks",
        "first-peak velocities: largest relative difference",
        dvp_max,
        0.0,
        "granchain",
        dvp_max,
        rounding + vv_p,
        peak_why(vv_p),
    ));
    rows.push(Row::new(
        "peaks",
        "beads with a first peak in one code only",
        missing.len() as f64,
        0.0,
        "granchain",
        missing.len() as f64,
        0.0,
        if missing.is_empty() {
            "every bead the pulse reached in one code it reached in the other".to_string()
        } else {
            format!("beads {}", list(&missing))
        },
    ));
    let probe = opts.probe_bead.unwrap_or(((4 * n) / 5).max(1)).clamp(1, n);
    if let (Some(e), Some(r)) = (pe[probe - 1], pg[probe - 1]) {
        let dtp = if r.0 > 0.0 {
            (e.0 - r.0) / r.0
        } else {
            e.0 - r.0
        };
        rows.push(Row::new(
            "peaks",
            format!("bead {probe}: first-peak time, s (relative difference)"),
            e.0,
            r.0,
            "granchain",
            dtp,
            rounding + vv_t,
            peak_why(vv_t),
        ));
        rows.push(Row::new(
            "peaks",
            format!("bead {probe}: first-peak velocity, m/s (relative difference)"),
            e.1,
            r.1,
            "granchain",
            (e.1 - r.1) / r.1,
            rounding + vv_p,
            peak_why(vv_p),
        ));
    }

    // Theory.
    if chain.is_damped() {
        damped_theory_checks(&chain, &engine, &g, dt, rounding, &mut rows, &mut notes);
    } else {
        theory_checks(
            &chain, &engine, &g, &pe, &pg, rounding, &mut rows, &mut notes,
        );
    }

    // Energy from the dumped overlaps.
    let (ee, ee_last) = energy_drift(&chain, &engine);
    let (eg, _) = energy_drift(&chain, &g);
    let e_round =
        10.0 * (n_exp + 1.0) * f64::EPSILON * x_max / delta_ref * (times.len() as f64).sqrt();
    if chain.is_damped() {
        // The mechanical energy falls; compare it with granchain's frame by frame. Bound:
        // dE <= sum m_i |v_i| dv + sum_j F_j d(delta_j), with dv the frames' velocity
        // tolerance and d(delta) <= 2 dv t (two beads' velocity errors integrated).
        let dv = (rounding + vv_v + stale) * v_scale;
        let e0 = chain.energy(&g.u[0], &g.v[0]);
        let (mut d_max, mut bound) = (0.0f64, 0.0f64);
        for (k, &t_k) in times.iter().enumerate() {
            let de = (chain.energy(&engine.u[k], &engine.v[k]) - chain.energy(&g.u[k], &g.v[k]))
                .abs()
                / e0;
            d_max = worse(d_max, de);
            let kin: f64 = (0..n).map(|i| chain.mass[i] * g.v[k][i].abs()).sum::<f64>() * dv;
            let pot: f64 = (0..n - 1)
                .map(|j| {
                    chain
                        .law
                        .force(chain.stiffness[j], chain.overlap(&g.u[k], j).max(0.0))
                })
                .sum::<f64>()
                * 2.0
                * dv
                * t_k;
            bound = bound.max((kin + pot) / e0);
        }
        rows.push(Row::new("energy", "mechanical energy: largest |E_engine - E_granchain| / E0 over the frames (E from the dumped overlaps and velocities)", d_max, 0.0, "granchain", d_max, bound + e_round,
            format!("sum m|v| dv + sum F 2 dv t over E0 with dv the frames' velocity tolerance, plus the potential's rounding {e_round:.1e}")));
        let (el, gl) = (
            chain.energy(&engine.u[times.len() - 1], &engine.v[times.len() - 1]) / e0,
            chain.energy(&g.u[times.len() - 1], &g.v[times.len() - 1]) / e0,
        );
        notes.push(format!("damped chain: the mechanical energy at the last frame is {el:.6} E0 in the engine, {gl:.6} E0 in granchain"));
    } else {
        rows.push(Row::new("energy", "largest |E/E0 - 1| over the frames (E from the dumped overlaps and velocities)", ee, eg, "granchain", ee - eg, eg + e_round,
            format!("an engine may drift up to twice granchain's velocity Verlet at this dt, plus the potential's rounding {e_round:.1e}")));
    }

    // The contact law the engine applied.
    let per_e = contact_samples(&chain, &engine, 0.05, 0.5 * dt);
    let per_g = contact_samples(&chain, &g, 0.05, 0.0);
    let mut classes: Vec<((u32, u32), Vec<usize>)> = Vec::new();
    for j in 0..n - 1 {
        let (a, b) = (
            dump.types[j].min(dump.types[j + 1]),
            dump.types[j].max(dump.types[j + 1]),
        );
        match classes.iter_mut().find(|c| c.0 == (a, b)) {
            Some(c) => c.1.push(j),
            None => classes.push(((a, b), vec![j])),
        }
    }
    let mixed_missing: Vec<String> = exp
        .input
        .as_ref()
        .map(|inp| {
            let given: Vec<(String, String)> = inp.laws.iter().map(|l| l.types.clone()).collect();
            classes
                .iter()
                .filter(|((a, b), _)| {
                    a != b
                        && !given.iter().any(|(x, y)| {
                            covers(x, *a) && covers(y, *b) || covers(x, *b) && covers(y, *a)
                        })
                })
                .map(|((a, b), _)| format!("{a}-{b}"))
                .collect()
        })
        .unwrap_or_default();
    let several_types = dump.types.iter().any(|&t| t != dump.types[0]);
    // A damped chain's elastic part is the dumped force less eta(delta) times the overlap
    // rate the engine's force saw, taken as fix nve/sphere's half-step rate; an engine that
    // used the full-step rate differs by eta (dt/2) |delta''| = (eta/m_eff)(dt/2) F at most,
    // relative to the force: allowed.
    let law_lag = match &chain.damping {
        Some(d) => (0..n - 1)
            .map(|j| {
                let eta = (0..g.t.len())
                    .map(|k| chain.overlap(&g.u[k], j))
                    .filter(|&x| x > 0.0)
                    .map(|x| viscosity(&chain, d, j, x))
                    .fold(0.0f64, f64::max);
                let (m1, m2) = (chain.mass[j], chain.mass[j + 1]);
                0.5 * dt * eta * (m1 + m2) / (m1 * m2)
            })
            .fold(0.0f64, f64::max),
        None => 0.0,
    };
    let mut law_causes = Vec::new();
    for ((a, b), contacts) in &classes {
        let (Some((ne, re)), Some((ng, rg))) = (
            fit_law(&chain, &per_e, contacts),
            fit_law(&chain, &per_g, contacts),
        ) else {
            continue;
        };
        let name = if several_types {
            format!(" (contacts of types {a}-{b})")
        } else {
            String::new()
        };
        let tol_n = 2.0 * (ng - n_exp).abs() + 1e-6 + law_lag;
        rows.push(Row::new(
            "contact law",
            format!("exponent n of F = k delta^n, fitted to the dumped forces{name}"),
            ne,
            n_exp,
            "theory",
            ne - n_exp,
            tol_n,
            format!(
                "twice the same fit's error on granchain's frames ({:.1e}) + 1e-6{}",
                (ng - n_exp).abs(),
                if law_lag > 0.0 { format!(" + the damping rate's half-step ambiguity (eta/m_eff)(dt/2) = {law_lag:.1e}") } else { String::new() }
            ),
        ));
        // The fitted force at delta_ref against the expected one.
        let ratio_e = re * delta_ref.powf(ne - n_exp);
        let ratio_g = rg * delta_ref.powf(ng - n_exp);
        let tol_k = 2.0 * (ratio_g - 1.0).abs() + 1e-6 + law_lag;
        rows.push(Row::new(
            "contact law",
            format!("force at delta_ref over k delta_ref^n{name}"),
            ratio_e,
            1.0,
            "theory",
            ratio_e - 1.0,
            tol_k,
            format!(
                "twice the same fit's error on granchain's frames ({:.1e}) + 1e-6{}",
                (ratio_g - 1.0).abs(),
                if law_lag > 0.0 { format!(" + the damping rate's half-step ambiguity (eta/m_eff)(dt/2) = {law_lag:.1e}") } else { String::new() }
            ),
        ));
        if (ne - 1.0).abs() < 0.05 && (n_exp - 1.0).abs() > 0.05 {
            let k_lin = re * chain.stiffness[contacts[0]];
            let hint = if mixed_missing.contains(&format!("{a}-{b}")) {
                format!("; the input has no pair_coeff line for types {a} {b}, so the engine chose their law itself: give `pair_coeff * *` or `pair_coeff {a} {b} ...`")
            } else {
                String::new()
            };
            law_causes.push(Cause { name: "linear-spring", text: format!(
                "a linear spring where Hertz was meant: the {} contacts{} follow F = k delta with k = {k_lin:.4e} N/m (fitted exponent {ne:.3}), not k_n delta^{n_exp}{hint}",
                contacts.len(), if several_types { format!(" between types {a} and {b}") } else { String::new() }) });
        } else if (ne - n_exp).abs() <= tol_n.max(0.01) && (ratio_e - 1.0).abs() > tol_k {
            law_causes.push(Cause { name: "stiffness", text: format!(
                "the right law with the wrong stiffness{name}: the engine's force is {ratio_e:.6} times granchain's k_n delta^{n_exp}. k_n = (4/3) E* sqrt(R_eff): an effective modulus E* off by that factor (check E and nu in pair_coeff; E* = E/(2(1-nu^2)) for one material), or R_eff off by its square (check the diameters)") });
        } else if (ne - n_exp).abs() > tol_n.max(0.01) {
            law_causes.push(Cause { name: "law", text: format!("the engine's contact force goes as delta^{ne:.3}{name}, not delta^{n_exp}: another normal model than the one expected") });
        }
    }

    // Causes of a disagreement.
    let failed = rows.iter().any(|r| !r.passed);
    if failed {
        causes.extend(law_causes);
        if let Some(inp) = exp.input.as_ref().filter(|_| exp.damping.is_none()) {
            if !inp.damping.is_empty() {
                causes.push(Cause {
                    name: "damping",
                    text: format!(
                        "damping left on in the input: {}; granchain's chain is elastic",
                        inp.damping.join("; ")
                    ),
                });
            }
        }
        if !chain.is_damped()
            && ee_last < -(2.0 * eg + e_round)
            && !causes.iter().any(|c| c.name == "damping")
        {
            causes.push(Cause { name: "damping", text: format!("the engine's energy falls by {:.3e} of E0 over the run while granchain's stays within {eg:.1e}: something dissipates (damping left on in the contact model, or a viscous fix)", -ee_last) });
        }
        let omega = crate::stability::omega_max(&chain, &v0);
        if dt * omega > 2.0 {
            causes.push(Cause { name: "dt-stability", text: format!("dt = {dt:e} s is above velocity Verlet's stability limit 2/omega_max = {:.3e} s of this chain: both codes are unstable at it; take dt well below", 2.0 / omega) });
        }
        if causes.is_empty() {
            causes.push(Cause { name: "unrecognised", text: "no cause recognised: the contact law and the energy look right; compare the input with the settings in docs/verifying-dem-codes.md (integrator, neighbour lists, boundaries)".into() });
        }
    }

    let probe_series = ProbeSeries {
        bead: probe,
        time: times.clone(),
        engine: engine.v.iter().map(|v| v[probe - 1]).collect(),
        granchain: g.v.iter().map(|v| v[probe - 1]).collect(),
        scale: v_scale,
    };
    let law = LawPoints {
        engine: per_e.first().cloned().unwrap_or_default(),
        expected: (chain.stiffness[0], n_exp),
    };
    Ok(Verification {
        dump: path.into(),
        source: exp.source,
        beads: n,
        frames: times.len(),
        steps: n_steps,
        dt,
        exponent: n_exp,
        plane_strain_modulus: exp.y,
        precompression: f_pre,
        rows,
        causes,
        notes,
        probe: probe_series,
        law,
        granchain_seconds,
    })
}

/// The per-contact damping of pair granular lines `(I, J, keyword, eta_n0)` in granchain's
/// terms: `damping viscoelastic` (`eta_n = eta_n0 sqrt(R_eff delta) m_eff`) is granchain's
/// viscoelastic law with `A = eta_n0 m_eff / Y`; `velocity` (`eta_n = eta_n0`) its dashpot with
/// `c = eta_n0`; `mass_velocity` (`eta_n0 m_eff`) its dashpot with `c = eta_n0 m_eff`. The
/// last line covering a contact's types decides, as in LAMMPS.
fn pair_damping(
    lines: &[(String, String, String, f64)],
    end: crate::chain::law::ContactEnd,
    dump: &Dump,
    y: f64,
    exponent: f64,
) -> Result<crate::chain::DampingSpec, VerifyError> {
    use crate::chain::law::DampingModel;
    let n = dump.atoms();
    let mut model: Option<DampingModel> = None;
    let mut coefficients = Vec::with_capacity(n - 1);
    for j in 0..n - 1 {
        let (a, b) = (dump.types[j], dump.types[j + 1]);
        let line = lines
            .iter()
            .rev()
            .find(|(x, yf, _, _)| covers(x, a) && covers(yf, b) || covers(x, b) && covers(yf, a));
        let Some((_, _, kw, eta)) = line else {
            coefficients.push(0.0);
            continue;
        };
        let (m1, m2) = (dump.mass[j], dump.mass[j + 1]);
        let m_eff = m1 * m2 / (m1 + m2);
        let (m, c) = match kw.as_str() {
            "viscoelastic" => (DampingModel::Viscoelastic, eta * m_eff / y),
            "velocity" => (DampingModel::Dashpot, *eta),
            _ => (DampingModel::Dashpot, eta * m_eff),
        };
        if *eta != 0.0 {
            if model.is_some_and(|x| x != m) {
                return Err(setup(
                    "pair_coeff damping",
                    "the input mixes damping models (viscoelastic and velocity) over the contacts; granchain's chain has one model",
                ));
            }
            model = Some(m);
        }
        coefficients.push(c);
    }
    let model = model.unwrap_or(DampingModel::Dashpot);
    if model == DampingModel::Viscoelastic && exponent != 1.5 {
        return Err(setup(
            "pair_coeff damping viscoelastic",
            "viscoelastic damping on a non-Hertz law: granchain's viscoelastic model is derived for Hertz contacts",
        ));
    }
    Ok(crate::chain::DampingSpec {
        model,
        end,
        coefficients,
    })
}

/// Whether a LAMMPS type field (`*`, `2`, `1*3`, `*2`, `2*`) covers type `t`.
fn covers(field: &str, t: u32) -> bool {
    if field == "*" {
        return true;
    }
    if let Some((a, b)) = field.split_once('*') {
        let lo = a.parse::<u32>().unwrap_or(1);
        let hi = b.parse::<u32>().unwrap_or(u32::MAX);
        return (lo..=hi).contains(&t);
    }
    field.parse::<u32>().ok() == Some(t)
}

fn list(v: &[usize]) -> String {
    if v.len() > 8 {
        format!(
            "{} ... {} ({} beads)",
            v[..4]
                .iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            v[v.len() - 1],
            v.len()
        )
    } else {
        v.iter()
            .map(|b| b.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The theory that applies to the dumped chain: the two-body collision (two beads), the
/// solitary wave (a uniform chain struck at one end, no precompression).
#[allow(clippy::too_many_arguments)]
fn theory_checks(
    chain: &Chain,
    e: &Sampled,
    g: &Sampled,
    pe: &[Option<(f64, f64)>],
    pg: &[Option<(f64, f64)>],
    rounding: f64,
    rows: &mut Vec<Row>,
    notes: &mut Vec<String>,
) {
    let n = chain.len();
    let v0 = &e.v[0];
    let n_exp = chain.law.exponent();
    let struck = v0[0] != 0.0 && v0[1..].iter().all(|&v| v == 0.0);
    let uniform = chain.mass.iter().all(|&m| m == chain.mass[0])
        && chain.radius.iter().all(|&r| r == chain.radius[0]);
    let row_vs_theory = |rows: &mut Vec<Row>,
                         q: &str,
                         eng: f64,
                         gran: f64,
                         th: f64,
                         extra: f64,
                         extra_why: &str| {
        let dg = (gran / th - 1.0).abs();
        let tol = 2.0 * dg.max(rounding) + extra;
        rows.push(Row::new("theory", q, eng, th, "theory", eng / th - 1.0, tol,
            format!("relative; twice granchain's deviation at the same frames ({dg:.1e}) or the rounding bound{extra_why}")));
    };
    if n == 2 && struck && chain.precompression == 0.0 {
        let (m1, m2) = (chain.mass[0], chain.mass[1]);
        let s = m2 / m1;
        let v = v0[0];
        let mu = m1 * m2 / (m1 + m2);
        let k = chain.stiffness[0];
        let last = e.t.len() - 1;
        let separated = |s: &Sampled| chain.overlap(&s.u[last], 0) < 0.0;
        if separated(e) && separated(g) {
            row_vs_theory(
                rows,
                &format!("two-body: v2'/v1 after the collision (s = m2/m1 = {s:.4})"),
                e.v[last][1] / v,
                g.v[last][1] / v,
                crate::theory::two_body::velocity_ratio(s),
                0.0,
                "",
            );
            if s != 1.0 {
                row_vs_theory(
                    rows,
                    "two-body: v1'/v1 after the collision",
                    e.v[last][0] / v,
                    g.v[last][0] / v,
                    crate::theory::two_body::rebound_ratio(s),
                    0.0,
                    "",
                );
            }
        } else {
            notes.push("two-body: the beads had not separated by the last frame; run longer for the velocity ratio and contact time".into());
        }
        // Contact time: from the start (touching at t0) to the falling zero of the overlap.
        let contact_end = |s: &Sampled| -> Option<f64> {
            let d = |k: usize| chain.overlap(&s.u[k], 0);
            let dd = |k: usize| s.v[k][0] - s.v[k][1];
            (1..s.t.len())
                .find(|&k| d(k - 1) > 0.0 && d(k) <= 0.0)
                .map(|k| {
                    let h = s.t[k] - s.t[k - 1];
                    s.t[k - 1]
                        + h * crate::numerics::hermite::falling_zero(
                            d(k - 1),
                            dd(k - 1),
                            d(k),
                            dd(k),
                            h,
                        )
                })
        };
        let max_overlap = |s: &Sampled| -> Option<f64> {
            let d = |k: usize| chain.overlap(&s.u[k], 0);
            let dd = |k: usize| s.v[k][0] - s.v[k][1];
            (1..s.t.len())
                .find(|&k| dd(k - 1) > 0.0 && dd(k) <= 0.0)
                .map(|k| {
                    let h = s.t[k] - s.t[k - 1];
                    // The overlap's Hermite cubic uses the relative velocity as its derivative.
                    crate::numerics::hermite::maximum(d(k - 1), dd(k - 1), d(k), dd(k), h).1
                })
        };
        let d_max = ((n_exp + 1.0) * mu * v * v / (2.0 * k)).powf(1.0 / (n_exp + 1.0));
        if let (Some(de), Some(dg)) = (max_overlap(e), max_overlap(g)) {
            row_vs_theory(rows, "two-body: largest overlap, m", de, dg, d_max, 0.0, "");
        }
        let t_c = if n_exp == 1.5 {
            Some(crate::theory::two_body::contact_duration(mu, k, v))
        } else if n_exp == 1.0 {
            Some(std::f64::consts::PI * (mu / k).sqrt())
        } else {
            None
        };
        match (t_c, contact_end(e), contact_end(g)) {
            (Some(tc), Some(te), Some(tg)) => row_vs_theory(rows, "two-body: contact time, s", te - e.t[0], tg - g.t[0], tc, 0.0, ""),
            (Some(_), _, _) => notes.push("two-body: the contact did not open inside the frames; run longer for the contact time".into()),
            _ => {}
        }
    }
    if uniform && struck && chain.precompression == 0.0 && n >= 30 {
        let (j1, j2) = ((2 * n) / 5, (4 * n) / 5);
        if let (Some(e1), Some(e2), Some(g1), Some(g2)) =
            (pe[j1 - 1], pe[j2 - 1], pg[j1 - 1], pg[j2 - 1])
        {
            let (m, k, a) = (chain.mass[0], chain.stiffness[0], 2.0 * chain.radius[0]);
            let mean_v = |p: &[Option<(f64, f64)>]| {
                let vs: Vec<f64> = p[j1 - 1..j2].iter().flatten().map(|x| x.1).collect();
                vs.iter().sum::<f64>() / vs.len() as f64
            };
            let (vme, vmg) = (mean_v(pe), mean_v(pg));
            let nu_e = (j2 - j1) as f64 / (e2.0 - e1.0);
            let nu_g = (j2 - j1) as f64 / (g2.0 - g1.0);
            if n_exp == 1.5 {
                use crate::theory::nesterenko::discrete;
                // Compare each code's speed with the wave of its own amplitude.
                let th_e = discrete::speed_from_peak_velocity(k, a, m, vme);
                let th_g = discrete::speed_from_peak_velocity(k, a, m, vmg);
                let dg = (nu_g * a / th_g - 1.0).abs();
                let tol = 2.0 * dg.max(rounding) + 1e-6;
                rows.push(Row::new("theory", format!("solitary wave: speed between beads {j1} and {j2}, m/s"), nu_e * a, th_e, "theory", nu_e * a / th_e - 1.0, tol,
                    format!("relative; exact discrete wave 0.907470 a (k/m)^(2/5) v_m^(1/5) at the mean peak velocity; twice granchain's deviation ({dg:.1e}) + the constant's 6 digits")));
                let we = fwhm(e, j2 - 1, e2) * nu_e;
                let wg = fwhm(g, j2 - 1, g2) * nu_g;
                if we.is_finite() && wg.is_finite() {
                    let th = discrete::VELOCITY_FWHM;
                    let dg = (wg / th - 1.0).abs();
                    rows.push(Row::new("theory", format!("solitary wave: velocity FWHM at bead {j2}, particles"), we, th, "theory", we / th - 1.0, 2.0 * dg + 0.005 / th,
                        format!("relative; the constant 1.58 is known to 3 digits (0.005/1.58); twice granchain's deviation at the same frames ({dg:.1e})")));
                } else {
                    notes.push(format!("solitary wave: the velocity of bead {j2} does not fall to half its peak inside the frames; no width"));
                }
            }
        } else {
            notes.push(format!("solitary wave: beads {j1} and {j2} need first peaks in both codes for the speed; run longer"));
        }
    }
}

/// Write the report of `v` into `dir`: `report.md` and the figure `verify.svg`/`.png`.
pub fn write_report(
    v: &Verification,
    dir: &Path,
    title: &str,
) -> Result<Vec<PathBuf>, VerifyError> {
    report::write(v, dir, title).map_err(|message| VerifyError::Io {
        path: dir.display().to_string(),
        message,
    })
}

/// granchain's own run of `config` as a dump in the engine's format: every `every` steps,
/// the absolute centres (bead 1 at the origin, beads touching less their static overlaps),
/// velocities and forces `m a`. An engine that computes granchain's model writes the same
/// dump up to rounding; tests and examples use it as a stand-in engine.
pub fn granchain_dump(config: &Config, every: u64) -> Result<Dump, VerifyError> {
    let r = config
        .resolve()
        .map_err(|e| setup("config", e.to_string()))?;
    if every == 0 {
        return Err(setup("every", "a dump interval of at least 1 step"));
    }
    let dt = config.integrator.dt;
    let end = match config.stop.end_time {
        Some(t) => t,
        None => crate::run::simulate(&r, None)?.final_state.t,
    };
    let last = ((end / dt).ceil() as u64).div_ceil(every) * every;
    let steps: Vec<u64> = (0..=last / every).map(|k| k * every).collect();
    let states = rerun(&r.chain, &r.velocities, dt, &steps)?;
    let c = &r.chain;
    let n = c.len();
    let mut x0 = vec![0.0; n];
    for i in 1..n {
        x0[i] = x0[i - 1] + c.radius[i - 1] + c.radius[i] - c.rest_overlap[i - 1];
    }
    let frames = states
        .iter()
        .zip(&steps)
        .map(|(s, &st)| dump::Frame {
            step: st,
            time: Some(st as f64 * dt),
            x: x0.iter().zip(&s.x).map(|(a, u)| a + u).collect(),
            v: s.v.to_vec(),
            f: s.a.iter().zip(&c.mass).map(|(a, m)| a * m).collect(),
        })
        .collect();
    Ok(Dump {
        units: Some("si".into()),
        columns: ["id", "type", "mass", "radius", "x", "vx", "fx"]
            .map(String::from)
            .to_vec(),
        types: vec![1; n],
        mass: c.mass.clone(),
        radius: c.radius.clone(),
        frames,
    })
}
