//! References: named theory functions (from [`crate::theory`]) and stored regression values.
//!
//! Theory functions see the case's inputs (the beads' masses, radii and elastic constants as
//! the case file gives them, built by [`super::independent`], never the chain the model built
//! from them), the striker speed, the method and what the run measured besides the observable
//! itself (the wave's peak velocity, peak overlap), so that e.g. Nesterenko's speed is
//! evaluated at the amplitude the run actually produced while a wrong stiffness or mass in the
//! model still fails the row.
//!
//! Stored references (`validation/reference/<name>.json`) are written only by
//! `granchain validate --bless`, with a header saying what produced them.

use super::case::{Case, Observable};
use super::independent::{self, collision, wave, Bead};
use crate::chain::Chain;
use crate::integrators::MethodInfo;
use crate::theory::nesterenko;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A scalar or a per-bead vector.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// One number.
    Scalar(f64),
    /// One number per bead of a range.
    Vector(Vec<f64>),
}

/// What a run measured besides the observable (NaN when not measured).
#[derive(Debug, Clone, Copy)]
pub struct Aux {
    /// Wave speed in particles per second.
    pub nu: f64,
    /// Mean peak particle velocity of the wave, m/s.
    pub v_m: f64,
    /// Mean peak overlap of the wave, m.
    pub delta_m: f64,
    /// Bead spacing (sum of the two radii) at the middle of the range, m.
    pub a: f64,
    /// Bead mass at the middle of the range, kg.
    pub m: f64,
    /// Contact stiffness at the middle of the range, N m^-3/2.
    pub k: f64,
}

impl Default for Aux {
    fn default() -> Self {
        Aux {
            nu: f64::NAN,
            v_m: f64::NAN,
            delta_m: f64::NAN,
            a: f64::NAN,
            m: f64::NAN,
            k: f64::NAN,
        }
    }
}

/// Why a reference could not be had: an unknown or inapplicable theory function, or a
/// stored reference that cannot be read.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ReferenceError {
    /// `reference.theory` names no registered function.
    #[error("unknown theory `{0}`")]
    UnknownTheory(String),
    /// A two-body theory on a chain of fewer than two beads.
    #[error("needs two beads")]
    NeedsTwoBeads,
    /// A wave theory without the measured wave it is evaluated at.
    #[error("needs a soliton observable (peak velocity, peak overlap)")]
    NeedsWave,
    /// The case's chain has no independent reference (see [`super::independent::beads`]).
    #[error("{0}")]
    NoInputs(String),
    /// A theory function paired with an observable it does not compare with.
    #[error("{theory} compares with {observable}")]
    WrongObservable {
        /// The theory function.
        theory: &'static str,
        /// The observable it compares with.
        observable: &'static str,
    },
    /// A stored reference file that cannot be read or parsed.
    #[error("{}: {message}", .path.display())]
    Stored {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O or parse error.
        message: String,
    },
}

/// Everything a theory function may use.
pub struct Ctx<'a> {
    /// The chain of the run (what the model built; theory functions do not read it).
    pub chain: &'a Chain,
    /// The beads as the case's inputs describe them ([`independent::beads`]).
    pub beads: Result<Vec<Bead>, String>,
    /// Initial velocity of bead 1, m/s.
    pub v1: f64,
    /// The method that ran.
    pub method: &'a MethodInfo,
    /// The observable being checked.
    pub observable: &'a Observable,
    /// What the run measured besides the observable.
    pub aux: Aux,
}

impl Ctx<'_> {
    fn beads(&self) -> Result<&[Bead], ReferenceError> {
        self.beads
            .as_deref()
            .map_err(|e| ReferenceError::NoInputs(e.clone()))
    }
    /// Beads 1 and 2 of the inputs.
    fn two_body(&self) -> Result<(Bead, Bead), ReferenceError> {
        match self.beads()? {
            [a, b, ..] => Ok((*a, *b)),
            _ => Err(ReferenceError::NeedsTwoBeads),
        }
    }
    /// The measured wave and the input bead at the middle of its range.
    fn wave(&self) -> Result<(Aux, Bead), ReferenceError> {
        let a = self.aux;
        let mid = match *self.observable {
            Observable::SolitonSpeed { from, to }
            | Observable::SolitonAmplitude { from, to }
            | Observable::SolitonVelocityOverlapRatio { from, to }
            | Observable::SolitonVelocityFwhm { from, to, .. } => (from + to) / 2,
            _ => return Err(ReferenceError::NeedsWave),
        };
        if !a.v_m.is_finite() {
            return Err(ReferenceError::NeedsWave);
        }
        let b = *self
            .beads()?
            .get(mid - 1)
            .ok_or(ReferenceError::NeedsWave)?;
        Ok((a, b))
    }
}

/// A named reference function.
pub struct TheoryFn {
    /// Name a case gives in `reference.theory`, e.g. `two_body.velocity_ratio`.
    pub name: &'static str,
    /// What it computes and where it comes from.
    pub doc: &'static str,
    /// The function: the reference value for a run.
    pub f: fn(&Ctx) -> Result<Value, ReferenceError>,
}

use Value::Scalar;

/// Every theory function a case may name in `reference.theory`.
pub static THEORY: &[TheoryFn] = &[
    TheoryFn {
        name: "two_body.velocity_ratio",
        doc: "2/(1+s), s = m2/m1 (docs/model.md, two-body collision)",
        f: |c| c.two_body().map(|(a, b)| Scalar(collision::struck_velocity_ratio(&a, &b))),
    },
    TheoryFn {
        name: "two_body.rebound_ratio",
        doc: "(1-s)/(1+s), s = m2/m1 (docs/model.md, two-body collision)",
        f: |c| c.two_body().map(|(a, b)| Scalar(collision::striker_velocity_ratio(&a, &b))),
    },
    TheoryFn {
        name: "two_body.contact_duration",
        doc: "t_c = 2I (5 mu v^2/(4k))^{2/5} / v (docs/model.md, two-body collision)",
        f: |c| c.two_body().map(|(a, b)| Scalar(collision::contact_duration(&a, &b, c.v1))),
    },
    TheoryFn {
        name: "two_body.max_overlap",
        doc: "delta_max = (5 mu v^2/(4k))^{2/5} (docs/model.md, two-body collision)",
        f: |c| c.two_body().map(|(a, b)| Scalar(collision::max_overlap(&a, &b, c.v1))),
    },
    TheoryFn {
        name: "nesterenko.speed_from_peak_velocity",
        doc: "V_s = (4/5)^{2/5} c^{4/5} v_m^{1/5}, c^2 = k a^{5/2}/m, at the measured v_m (docs/model.md, Nesterenko wave)",
        f: |c| {
            let (w, b) = c.wave()?;
            Ok(Scalar(wave::long_wave_speed_from_peak_velocity(&b, w.v_m)))
        },
    },
    TheoryFn {
        name: "nesterenko.speed_from_peak_force",
        doc: "V_s = (2/sqrt 5) c xi_m^{1/4}, xi_m = delta_m / 2R at the measured peak overlap (the force form (2/sqrt 5) k^{1/3} a m^{-1/2} F_m^{1/6} with F_m = k delta_m^{3/2}; docs/model.md, Nesterenko wave)",
        f: |c| {
            let (w, b) = c.wave()?;
            Ok(Scalar(wave::long_wave_speed_from_peak_overlap(&b, w.delta_m)))
        },
    },
    TheoryFn {
        name: "nesterenko.fwhm",
        doc: "FWHM of the cos^4 profile, sqrt(10) acos(2^{-1/4}) = 1.808 particles (docs/model.md, Nesterenko wave)",
        f: |_| Ok(Scalar(nesterenko::fwhm())),
    },
    TheoryFn {
        name: "nesterenko.velocity_exponent",
        doc: "V_s ~ v_m^{1/5} (docs/model.md, Nesterenko wave; exact by the scale invariance of docs/model.md)",
        f: |_| Ok(Scalar(nesterenko::VELOCITY_EXPONENT)),
    },
    TheoryFn {
        name: "nesterenko.velocity_overlap_ratio",
        doc: "v_m / (nu_s delta_m) = 1 in the long-wave theory (docs/model.md, Nesterenko wave)",
        f: |_| Ok(Scalar(nesterenko::VELOCITY_OVERLAP_RATIO)),
    },
    TheoryFn {
        name: "discrete.speed_from_peak_velocity",
        doc: "exact discrete wave: nu_s = 0.907470 (k/m)^{2/5} v_m^{1/5}, times a (docs/model.md, exact discrete solitary wave)",
        f: |c| {
            let (w, b) = c.wave()?;
            Ok(Scalar(wave::discrete_speed_from_peak_velocity(&b, w.v_m)))
        },
    },
    TheoryFn {
        name: "discrete.speed_from_peak_overlap",
        doc: "exact discrete wave: nu_s = 0.905516 (k/m)^{1/2} delta_m^{1/4}, times a (docs/model.md, exact discrete solitary wave)",
        f: |c| {
            let (w, b) = c.wave()?;
            Ok(Scalar(wave::discrete_speed_from_peak_overlap(&b, w.delta_m)))
        },
    },
    TheoryFn {
        name: "discrete.velocity_overlap_ratio",
        doc: "exact discrete wave: v_m / (nu_s delta_m) = 1.09250 (docs/model.md, exact discrete solitary wave)",
        f: |_| Ok(Scalar(nesterenko::discrete::VELOCITY_OVERLAP_RATIO)),
    },
    TheoryFn {
        name: "discrete.velocity_fwhm",
        doc: "exact discrete wave: velocity FWHM 1.58 particles (docs/model.md, exact discrete solitary wave)",
        f: |_| Ok(Scalar(nesterenko::discrete::VELOCITY_FWHM)),
    },
    TheoryFn {
        name: "discrete.striker_amplitude",
        doc: "peak velocity of the wave an equal-mass striker launches, 0.6816315 v1 (docs/model.md, equal-mass striker)",
        f: |_| Ok(Scalar(nesterenko::discrete::STRIKER_AMPLITUDE)),
    },
    TheoryFn {
        name: "bca.peak_velocities",
        doc: "BCA peak of each bead of the range, v_{k+1} = 2 v_k/(1 + m_{k+1}/m_k) (docs/model.md, binary-collision approximation)",
        f: |c| {
            let (from, to) = match c.observable {
                Observable::FirstPeakVelocities { from, to } => (*from, *to),
                _ => {
                    return Err(ReferenceError::WrongObservable {
                        theory: "bca.peak_velocities",
                        observable: "first-peak-velocities",
                    })
                }
            };
            let v = independent::bca_peak_velocities(c.beads()?, c.v1);
            Ok(Value::Vector(v[from - 1..to].to_vec()))
        },
    },
    TheoryFn {
        name: "bca.jump_agreement",
        doc: "the BCA's own jump signs agree with themselves: 1 (docs/model.md, binary-collision approximation)",
        f: |_| Ok(Scalar(1.0)),
    },
    TheoryFn {
        name: "method.order",
        doc: "the method's classical order from the registry (MethodInfo.order)",
        f: |c| Ok(Scalar(c.method.order as f64)),
    },
];

/// Evaluate the theory function `name`.
pub fn theory(name: &str, ctx: &Ctx) -> Result<Value, ReferenceError> {
    let f = THEORY
        .iter()
        .find(|f| f.name == name)
        .ok_or_else(|| ReferenceError::UnknownTheory(name.to_string()))?;
    (f.f)(ctx)
}

/// Header of a stored reference file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StoredHeader {
    /// Name of the case (file stem).
    pub case: String,
    /// The case's description.
    pub description: String,
    /// Version of granchain that wrote the file.
    pub granchain_version: String,
    /// Git commit the file was blessed at.
    pub git_commit: String,
    /// UTC date of the bless, YYYY-MM-DD.
    pub date: String,
    /// Name of the method that produced the values.
    pub method: String,
    /// Time step, s (fixed-step methods).
    pub dt: f64,
    /// Relative tolerance (adaptive methods).
    pub rtol: f64,
    /// The resolved run config, TOML.
    pub config: String,
    /// Per quantity: the tolerance used when comparing and why.
    pub tolerances: BTreeMap<String, StoredTolerance>,
}

/// The tolerance a stored-reference check compares with, and the reason for it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StoredTolerance {
    /// Largest relative error, dimensionless.
    pub relative: Option<f64>,
    /// Largest absolute error, in the quantity's unit.
    pub absolute: Option<f64>,
    /// Why this tolerance.
    pub why: String,
}

/// A stored reference: header and one vector per quantity (`null` where a bead had no peak).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StoredFile {
    /// Who made the file, when, and with what.
    pub header: StoredHeader,
    /// Per quantity label: one value per bead.
    pub values: BTreeMap<String, Vec<Option<f64>>>,
}

impl StoredFile {
    /// Path of the stored reference `name` in `dir`, `<dir>/<name>.json`.
    pub fn path(dir: &Path, name: &str) -> std::path::PathBuf {
        dir.join(format!("{name}.json"))
    }

    /// Read the stored reference `name` from `dir`; `None` when there is none yet.
    pub fn load(dir: &Path, name: &str) -> Result<Option<StoredFile>, ReferenceError> {
        let p = Self::path(dir, name);
        let stored = |message: String| ReferenceError::Stored {
            path: p.clone(),
            message,
        };
        match std::fs::read_to_string(&p) {
            Ok(t) => serde_json::from_str(&t)
                .map(Some)
                .map_err(|e| stored(e.to_string())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(stored(e.to_string())),
        }
    }

    /// The values of `quantity`, NaN where a bead had no peak; `None` when the file does not have it.
    pub fn vector(&self, quantity: &str) -> Option<Vec<f64>> {
        self.values
            .get(quantity)
            .map(|v| v.iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }

    /// Build the file for `case` from measured vectors (quantity label -> values).
    pub fn new(
        case: &Case,
        method: &MethodInfo,
        values: BTreeMap<String, Vec<f64>>,
        config: &crate::config::Config,
        reference_dir: &Path,
    ) -> Self {
        let tolerances = case
            .checks
            .iter()
            .filter(|c| c.spec.reference.stored.is_some())
            .map(|c| {
                let t = c.spec.tolerance;
                (
                    c.observable.label(),
                    StoredTolerance {
                        relative: t.relative,
                        absolute: t.absolute,
                        why: c.spec.why.clone(),
                    },
                )
            })
            .collect();
        StoredFile {
            header: StoredHeader {
                case: case.name.clone(),
                description: case.file.description.clone(),
                granchain_version: env!("CARGO_PKG_VERSION").into(),
                git_commit: git_commit(&case.path, Some(reference_dir)),
                date: utc_date(),
                method: method.name.into(),
                dt: config.integrator.dt,
                rtol: config.integrator.rtol,
                config: config.to_toml(),
                tolerances,
            },
            values: values
                .into_iter()
                .map(|(k, v)| {
                    (
                        k,
                        v.into_iter().map(|x| x.is_finite().then_some(x)).collect(),
                    )
                })
                .collect(),
        }
    }

    /// What changed between `old` and `self`, one line per quantity; empty when the values
    /// are identical.
    pub fn changes_from(&self, old: Option<&StoredFile>) -> Vec<String> {
        let Some(old) = old else {
            return vec![format!("new reference ({} quantities)", self.values.len())];
        };
        let mut out = Vec::new();
        for (q, new) in &self.values {
            let Some(prev) = old.values.get(q) else {
                out.push(format!("{q}: new quantity ({} values)", new.len()));
                continue;
            };
            if prev.len() != new.len() {
                out.push(format!("{q}: {} values, was {}", new.len(), prev.len()));
                continue;
            }
            let mut changed = Vec::new();
            let mut worst = 0.0f64;
            for (i, (a, b)) in prev.iter().zip(new).enumerate() {
                let rel = match (a, b) {
                    (Some(a), Some(b)) if a == b => 0.0,
                    (Some(a), Some(b)) => ((b - a) / a).abs(),
                    (None, None) => 0.0,
                    _ => f64::INFINITY,
                };
                // serde_json reads floats to within an ulp or two (no `float_roundtrip`), so a
                // value read back may differ from the one written by ~2e-16: that is no change.
                if rel > SAME {
                    worst = worst.max(rel);
                    changed.push((i, *a, *b));
                }
            }
            if !changed.is_empty() {
                let first = old_beads(q).map_or(1, |(f, _)| f);
                let show: Vec<String> = changed
                    .iter()
                    .take(3)
                    .map(|(i, a, b)| format!("bead {}: {} -> {}", first + i, opt(*a), opt(*b)))
                    .collect();
                out.push(format!(
                    "{q}: {} of {} values changed, largest relative change {worst:.3e} ({}{})",
                    changed.len(),
                    new.len(),
                    show.join(", "),
                    if changed.len() > 3 { ", ..." } else { "" }
                ));
            }
        }
        for q in old.values.keys() {
            if !self.values.contains_key(q) {
                out.push(format!("{q}: removed"));
            }
        }
        if out.is_empty()
            && (old.header.config != self.header.config
                || old.header.tolerances != self.header.tolerances)
        {
            out.push("values unchanged; header (config or tolerances) changed".into());
        }
        out
    }
}

/// Relative difference below which two stored values are the same value (JSON read-back).
const SAME: f64 = 1e-15;

fn opt(x: Option<f64>) -> String {
    x.map_or("none".into(), |x| format!("{x:.15e}"))
}

/// First bead of a label like `arrival-times[1..200]`.
fn old_beads(label: &str) -> Option<(usize, usize)> {
    let inner = label.split_once('[')?.1.strip_suffix(']')?;
    let (a, b) = inner.split_once("..")?;
    Some((a.parse().ok()?, b.parse().ok()?))
}

/// The git commit of the checkout holding `path` (`unknown` outside git), `+dirty` when the
/// tree has uncommitted changes to tracked files outside `exclude` (the reference directory:
/// the files being blessed do not make the code that produced them dirty).
pub fn git_commit(path: &Path, exclude: Option<&Path>) -> String {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(dir)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match run(&["rev-parse", "HEAD"]) {
        Some(c) => {
            let mut args = vec![
                "status".to_string(),
                "--porcelain".into(),
                "--untracked-files=no".into(),
            ];
            if let Some(x) = exclude.and_then(|x| std::fs::canonicalize(x).ok()) {
                args.push("--".into());
                args.push(".".into());
                args.push(format!(":(exclude){}", x.display()));
            }
            let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
            let dirty = run(&args).is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c}+dirty")
            } else {
                c
            }
        }
        None => "unknown".into(),
    }
}

/// Today's UTC date, YYYY-MM-DD (civil-from-days, H. Hinnant's algorithm).
pub fn utc_date() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    #[test]
    fn date_format() {
        let d = super::utc_date();
        assert_eq!(d.len(), 10);
        assert!(d.starts_with("20"), "{d}");
    }
}
