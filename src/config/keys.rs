//! The declaration of every config key, once: section, name, the chain kinds that use it, its
//! default, unit, what it accepts, how it is checked, and how it is read and written. The
//! loader, `Config::set`, the unknown-key suggestions, the help appended to type errors, the
//! validation and the TOML/JSON output all read this table.

use super::chain::ChainKind;
use super::Config;
use crate::error::InvalidValue;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The sections of a config, in the order messages list them and files are written.
pub const SECTIONS: &[&str] = &["chain", "initial", "integrator", "stop", "observe"];

/// A key's default, as it would be written in TOML.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DefaultValue {
    /// No value: the key is optional (its meaning when absent is in the key's doc).
    None,
    /// A number.
    Float(f64),
    /// An integer.
    Integer(i64),
    /// `true` or `false`.
    Bool(bool),
    /// A string (a name).
    Str(&'static str),
    /// An empty list.
    EmptyList,
}

impl DefaultValue {
    fn value(self) -> Option<toml::Value> {
        match self {
            DefaultValue::None => None,
            DefaultValue::Float(x) => Some(toml::Value::Float(x)),
            DefaultValue::Integer(i) => Some(toml::Value::Integer(i)),
            DefaultValue::Bool(b) => Some(toml::Value::Boolean(b)),
            DefaultValue::Str(s) => Some(toml::Value::String(s.into())),
            DefaultValue::EmptyList => Some(toml::Value::Array(vec![])),
        }
    }
}

/// How `resolve` checks a key's value (each element of a list). The parenthesised note of a
/// message is the check's text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// Finite and > 0, shown as a number is written (`1e-8`).
    Positive(&'static str),
    /// Finite and > 0, shown plainly (`-0.9`).
    PositivePlain(&'static str),
    /// An end time, s: finite, > 0 and at most [`super::MAX_END_TIME`].
    EndTime,
    /// Strictly between the bounds (NaN refused); an empty note adds nothing.
    Open(f64, f64, &'static str),
    /// Finite and >= 0.
    NonNegative(&'static str),
    /// An integer >= the bound.
    AtLeast(i64, &'static str),
    /// A bead number, 1..=N.
    Bead,
    /// A contact number, 1..=N-1 (contact j joins beads j and j+1).
    Contact,
    /// Checked with other keys by `resolve` or by the chain builder.
    Elsewhere,
}

/// One config key.
pub struct Key {
    /// `[section]` of the key.
    pub section: &'static str,
    /// Name within the section.
    pub name: &'static str,
    /// The chain kinds that use the key (empty: every config uses it).
    pub kinds: &'static [&'static str],
    /// What the key means.
    pub doc: &'static str,
    /// Unit (empty when dimensionless or not a quantity).
    pub unit: &'static str,
    /// Its default value.
    pub default: DefaultValue,
    /// What it accepts, with units: the help appended to type errors.
    pub allowed: &'static str,
    /// How `resolve` checks it.
    pub check: Check,
    pub(crate) set: fn(&mut Config, toml::Value) -> Result<(), SetError>,
    pub(crate) get: fn(&Config) -> Got,
}

impl Key {
    /// `section.name`.
    pub fn dotted(&self) -> String {
        format!("{}.{}", self.section, self.name)
    }
}

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Key({}.{})", self.section, self.name)
    }
}

/// Why a value could not be stored.
pub(crate) enum SetError {
    /// Wrong type (the deserialiser's words, e.g. "invalid type: string ..., expected usize").
    Type(String),
    /// Right type, refused outright (an unknown chain kind).
    Invalid(InvalidValue),
}

/// A key's current value, for output and checks.
pub(crate) enum Got {
    /// The key does not apply (the chain kind does not use it): not written.
    Absent,
    /// An optional key without a value (omitted in TOML, `null` in JSON).
    Null,
    /// A value.
    Value(toml::Value),
}

fn put<T: DeserializeOwned>(slot: &mut T, v: toml::Value) -> Result<(), SetError> {
    *slot = v
        .try_into()
        .map_err(|e: toml::de::Error| SetError::Type(e.message().into()))?;
    Ok(())
}

fn got<T: Serialize>(x: &T) -> Got {
    match toml::Value::try_from(x) {
        Ok(v) => Got::Value(v),
        Err(_) => Got::Null,
    }
}

fn set_kind(c: &mut Config, v: toml::Value) -> Result<(), SetError> {
    let mut name = String::new();
    put(&mut name, v)?;
    if name == c.chain.kind.name() {
        return Ok(());
    }
    match ChainKind::named(&name) {
        Some(k) => {
            c.chain.kind = k;
            Ok(())
        }
        None => {
            let hint = crate::suggest::closest(&name, super::CHAIN_KINDS)
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            Err(SetError::Invalid(InvalidValue::new(
                "chain.kind",
                format!("\"{name}\""),
                format!(
                    "unknown chain kind; {hint}valid: {}",
                    super::CHAIN_KINDS.join(", ")
                ),
            )))
        }
    }
}

/// A key every config has: `$field` is the path from the config, e.g. `chain.beads`.
macro_rules! key {
    ($sec:literal, $name:literal, $field:ident . $sub:ident, doc: $doc:literal, unit: $unit:literal,
     default: $def:expr, allowed: $allowed:literal, check: $check:expr) => {
        Key {
            section: $sec,
            name: $name,
            kinds: &[],
            doc: $doc,
            unit: $unit,
            default: $def,
            allowed: $allowed,
            check: $check,
            set: |c, v| put(&mut c.$field.$sub, v),
            get: |c| got(&c.$field.$sub),
        }
    };
}

/// The `[chain]` damping keys (docs/dissipation.md), declared with `damping_key!`.
pub const DAMPING_KEYS: &[&str] = &[
    "dissipation",
    "dissipative_constant",
    "viscous_constants",
    "dashpot_coefficient",
    "damping_coefficients",
    "contact_end",
];

/// An optional `[chain]` damping key (`chain.dissipation.$f`): left out of the output when
/// absent, so that elastic configs are written exactly as before.
macro_rules! damping_key {
    ($name:literal, $f:ident, doc: $doc:literal, unit: $unit:literal, allowed: $allowed:literal,
     check: $check:expr) => {
        Key {
            section: "chain",
            name: $name,
            kinds: &[],
            doc: $doc,
            unit: $unit,
            default: DefaultValue::None,
            allowed: $allowed,
            check: $check,
            set: |c, v| put(&mut c.chain.dissipation.$f, v),
            get: |c| match &c.chain.dissipation.$f {
                None => Got::Absent,
                Some(x) => got(x),
            },
        }
    };
}

/// A `[chain]` key that only the kinds matching `$pat` use; `$f` is the variant's field.
macro_rules! kind_key {
    ($name:literal, [$($kind:literal),+], $pat:pat => $f:ident, doc: $doc:literal, unit: $unit:literal,
     default: $def:expr, allowed: $allowed:literal, check: $check:expr) => {
        Key {
            section: "chain",
            name: $name,
            kinds: &[$($kind),+],
            doc: $doc,
            unit: $unit,
            default: $def,
            allowed: $allowed,
            check: $check,
            set: |c, v| match &mut c.chain.kind {
                $pat => put($f, v),
                _ => Ok(()),
            },
            get: |c| match &c.chain.kind {
                $pat => got($f),
                _ => Got::Absent,
            },
        }
    };
}

use ChainKind::{Alternating, Explicit, Tapered, TwoSegment};
use Check::*;

/// Every key a config may have, by section, in the order messages list them and files are
/// written. Defaults are the chain of Huang et al. (2014), Acta Phys. Sin. 63, 154502.
pub static KEYS: &[Key] = &[
    Key {
        section: "chain",
        name: "kind",
        kinds: &[],
        doc: "the shape of the chain; decides which other [chain] keys apply",
        unit: "",
        default: DefaultValue::Str("alternating"),
        allowed: "a string: uniform, alternating, two-segment, tapered or explicit",
        check: Elsewhere,
        set: set_kind,
        get: |c| Got::Value(toml::Value::String(c.chain.kind.name().into())),
    },
    key!("chain", "beads", chain.beads, doc: "number of beads N (>= 2); an explicit chain's lists give it",
        unit: "", default: DefaultValue::Integer(400), allowed: "an integer >= 2 (number of beads)", check: Elsewhere),
    kind_key!("gamma", ["alternating", "two-segment"], Alternating { gamma } | TwoSegment { gamma, .. } => gamma,
        doc: "mass ratio m_light/m_heavy: even beads of an alternating chain, the light segment of a two-segment one; light beads have density gamma * density",
        unit: "", default: DefaultValue::Float(0.5), allowed: "a number > 0 (mass ratio m_light/m_heavy)",
        check: Positive("mass ratio m_light/m_heavy")),
    key!("chain", "radius", chain.radius, doc: "bead radius R (bead 1 of a tapered chain)",
        unit: "m", default: DefaultValue::Float(0.025), allowed: "a number > 0 (m)", check: Positive("m")),
    key!("chain", "density", chain.density, doc: "density of the heavy beads",
        unit: "kg/m^3", default: DefaultValue::Float(7900.0), allowed: "a number > 0 (kg/m^3)", check: Positive("kg/m^3")),
    key!("chain", "youngs_modulus", chain.youngs_modulus, doc: "Young's modulus E",
        unit: "Pa", default: DefaultValue::Float(193e9), allowed: "a number > 0 (Pa)", check: Positive("Pa")),
    key!("chain", "poisson_ratio", chain.poisson_ratio, doc: "Poisson ratio nu",
        unit: "", default: DefaultValue::Float(0.3), allowed: "a number in (-1, 0.5)", check: Open(-1.0, 0.5, "")),
    key!("chain", "contact_exponent", chain.contact_exponent, doc: "exponent n of the contact law F = k delta^n (1.5 is Hertz)",
        unit: "", default: DefaultValue::Float(1.5), allowed: "a number >= 1 (3/2 is Hertz)", check: Elsewhere),
    key!("chain", "precompression", chain.precompression,
        doc: "static precompression force F0; initial overlaps are at static equilibrium, held by the walls or by constant forces on the end beads",
        unit: "N", default: DefaultValue::Float(0.0), allowed: "a number >= 0 (static force, N)", check: Elsewhere),
    key!("chain", "left_wall", chain.left_wall, doc: "rigid wall left of bead 1 (Hertz contact with a flat of the same material)",
        unit: "", default: DefaultValue::Bool(false), allowed: "true or false", check: Elsewhere),
    key!("chain", "right_wall", chain.right_wall, doc: "rigid wall right of bead N",
        unit: "", default: DefaultValue::Bool(false), allowed: "true or false", check: Elsewhere),
    kind_key!("first_segment", ["two-segment"], TwoSegment { first_segment, .. } => first_segment,
        doc: "which segment comes first, light or heavy",
        unit: "", default: DefaultValue::Str("light"), allowed: "\"light\" or \"heavy\"", check: Elsewhere),
    kind_key!("interface", ["two-segment"], TwoSegment { interface, .. } => interface,
        doc: "number of beads in the first segment (1..N-1; default N/2)",
        unit: "", default: DefaultValue::None, allowed: "an integer in 1..N-1 (beads in the first segment)", check: Elsewhere),
    kind_key!("taper_ratio", ["tapered"], Tapered { taper_ratio } => taper_ratio,
        doc: "radius ratio q of bead i+1 to bead i (required)",
        unit: "", default: DefaultValue::None, allowed: "a number > 0 (radius of bead i+1 / bead i)",
        check: PositivePlain("radius of bead i+1 / bead i")),
    kind_key!("masses", ["explicit"], Explicit { masses, .. } => masses,
        doc: "mass of every bead (default: from density and the radius)",
        unit: "kg", default: DefaultValue::None, allowed: "a list of numbers > 0, one per bead (kg)", check: Elsewhere),
    kind_key!("radii", ["explicit"], Explicit { radii, .. } => radii,
        doc: "radius of every bead (default: radius)",
        unit: "m", default: DefaultValue::None, allowed: "a list of numbers > 0, one per bead (m)", check: Elsewhere),
    kind_key!("youngs_moduli", ["explicit"], Explicit { youngs_moduli, .. } => youngs_moduli,
        doc: "Young's modulus of every bead (default: youngs_modulus)",
        unit: "Pa", default: DefaultValue::None, allowed: "a list of numbers > 0, one per bead (Pa)", check: Elsewhere),
    kind_key!("poisson_ratios", ["explicit"], Explicit { poisson_ratios, .. } => poisson_ratios,
        doc: "Poisson ratio of every bead (default: poisson_ratio)",
        unit: "", default: DefaultValue::None, allowed: "a list of numbers in (-1, 0.5), one per bead", check: Elsewhere),
    damping_key!("dissipation", model,
        doc: "damped contacts: \"viscoelastic\" (F = k (d^{3/2} + (3/2) A d^{1/2} d'), Hertz only) or \"dashpot\" (F = k d^n + c d'); absent or \"none\": elastic",
        unit: "", allowed: "\"none\", \"viscoelastic\" or \"dashpot\"", check: Elsewhere),
    damping_key!("dissipative_constant", dissipative_constant,
        doc: "dissipative constant A of viscoelastic Hertz contacts (0: elastic)",
        unit: "s", allowed: "a number >= 0 (s)", check: Elsewhere),
    damping_key!("viscous_constants", viscous_constants,
        doc: "the viscous constants [eta1, eta2] that give A (Brilliantov et al. 1996), instead of dissipative_constant",
        unit: "Pa s", allowed: "a list of two numbers >= 0 (Pa s)", check: Elsewhere),
    damping_key!("dashpot_coefficient", dashpot_coefficient,
        doc: "coefficient c of the linear dashpot (0: elastic)",
        unit: "N s/m", allowed: "a number >= 0 (N s/m)", check: Elsewhere),
    damping_key!("damping_coefficients", damping_coefficients,
        doc: "explicit chains: one damping coefficient per contact (A in s or c in N s/m), instead of the scalar",
        unit: "", allowed: "a list of numbers >= 0, one per contact", check: Elsewhere),
    damping_key!("contact_end", contact_end,
        doc: "end of a damped contact: \"force\" (force clipped at zero, beads part when it vanishes; default) or \"overlap\" (tensile until the overlap vanishes)",
        unit: "", allowed: "\"force\" or \"overlap\"", check: Elsewhere),
    key!("initial", "striker_velocity", initial.striker_velocity, doc: "velocity of bead 1, all others at rest",
        unit: "m/s", default: DefaultValue::Float(1.0), allowed: "a non-zero number (m/s)", check: Elsewhere),
    key!("initial", "velocities", initial.velocities, doc: "velocity of every bead (overrides striker_velocity)",
        unit: "m/s", default: DefaultValue::None, allowed: "a list of numbers, one per bead (m/s)", check: Elsewhere),
    key!("integrator", "method", integrator.method, doc: "method name (see `granchain methods`)",
        unit: "", default: DefaultValue::Str("velocity-verlet"), allowed: "a method name (see `granchain methods`)", check: Elsewhere),
    key!("integrator", "dt", integrator.dt, doc: "time step (fixed-step methods; an adaptive method's first step)",
        unit: "s", default: DefaultValue::Float(1e-8), allowed: "a number > 0 (s)", check: Positive("s")),
    key!("integrator", "rtol", integrator.rtol, doc: "relative tolerance (adaptive methods; granchain's pairs run at 1e-13 at least)",
        unit: "", default: DefaultValue::Float(1e-8), allowed: "a number in (0, 1)", check: Open(0.0, 1.0, "")),
    key!("integrator", "atol", integrator.atol,
        doc: "absolute tolerance on displacements (adaptive methods; default: rtol times the two-body maximum overlap of the striker's collision)",
        unit: "m", default: DefaultValue::None, allowed: "a number > 0 (m)", check: Positive("m")),
    key!("stop", "end_time", stop.end_time, doc: "end time; with peak_passed_bead, whichever comes first ends the run (stop_reason says which)",
        unit: "s", default: DefaultValue::None, allowed: "a number in (0, 1e150] (s)",
        check: EndTime),
    key!("stop", "peak_passed_bead", stop.peak_passed_bead,
        doc: "stop once the leading peak has passed this bead (200 when [stop] is absent; none when [stop] is given without it)",
        unit: "", default: DefaultValue::Integer(200), allowed: "an integer in 1..N (bead)", check: Bead),
    key!("observe", "peak_threshold", observe.peak_threshold, doc: "peak threshold as a fraction of the largest initial speed",
        unit: "", default: DefaultValue::Float(1e-3), allowed: "a number in (0, 1) (fraction of the largest initial speed)",
        check: Open(0.0, 1.0, "fraction of the largest initial speed")),
    key!("observe", "snapshot_beads", observe.snapshot_beads, doc: "snapshot the chain when the leading peak reaches these beads (1-based)",
        unit: "", default: DefaultValue::EmptyList, allowed: "a list of integers in 1..N (beads)", check: Bead),
    key!("observe", "snapshot_times", observe.snapshot_times, doc: "snapshot the chain at these times",
        unit: "s", default: DefaultValue::EmptyList, allowed: "a list of numbers >= 0 (s)", check: NonNegative("s")),
    key!("observe", "series_beads", observe.series_beads, doc: "record the velocity of these beads (1-based) every series_interval",
        unit: "", default: DefaultValue::EmptyList, allowed: "a list of integers in 1..N (beads)", check: Bead),
    key!("observe", "series_interval", observe.series_interval, doc: "sampling interval of the series (required with series_beads)",
        unit: "s", default: DefaultValue::None, allowed: "a number > 0 (s)", check: Positive("s")),
    key!("observe", "contacts", observe.contacts, doc: "follow these contacts (1-based; contact j is between beads j and j+1)",
        unit: "", default: DefaultValue::EmptyList, allowed: "a list of integers in 1..N-1 (contact j joins beads j, j+1)", check: Contact),
    key!("observe", "invariants_every", observe.invariants_every,
        doc: "sample energy and momentum every this many steps (default 16 for fixed-step methods; adaptive ones sample every half collision time unless this is set)",
        unit: "steps", default: DefaultValue::None, allowed: "an integer >= 1 (steps)", check: AtLeast(1, "steps")),
    key!("observe", "overlap_limit", observe.overlap_limit, doc: "stop when an overlap exceeds this fraction of the bead radius",
        unit: "", default: DefaultValue::Float(0.1), allowed: "a number > 0 (fraction of the radius)", check: Positive("fraction of the radius")),
    key!("observe", "energy_error_limit", observe.energy_error_limit, doc: "stop when the relative energy error exceeds this",
        unit: "", default: DefaultValue::Float(1e-2), allowed: "a number > 0 (relative)", check: Positive("relative")),
];

/// The declaration of `section.name`.
pub fn find(section: &str, name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.section == section && k.name == name)
}

/// The names of the keys of `section`, in declaration order.
pub fn names(section: &str) -> Vec<&'static str> {
    KEYS.iter()
        .filter(|k| k.section == section)
        .map(|k| k.name)
        .collect()
}

/// What each key accepts, with units: appended to type errors (a string where a number
/// belongs, a negative bead count), whose parser message says only the Rust type.
pub fn key_help(section: &str, key: &str) -> &'static str {
    find(section, key).map_or("see validation/paper-chain.toml", |k| k.allowed)
}

/// Set every key that has a default (the chain kind first, so its keys apply).
pub(crate) fn apply_defaults(c: &mut Config) {
    for k in KEYS {
        if let Some(v) = k.default.value() {
            if c.chain.kind.uses(k) {
                let _ = (k.set)(c, v);
            }
        }
    }
}

/// Set the keys of the config's chain kind to their defaults.
pub(crate) fn apply_kind_defaults(c: &mut Config) {
    for k in KEYS.iter().filter(|k| !k.kinds.is_empty()) {
        if let Some(v) = k.default.value() {
            if c.chain.kind.uses(k) {
                let _ = (k.set)(c, v);
            }
        }
    }
}

/// Store `value` under `key`: the one typed setter, shared by files, `--set` and sweep axes.
/// A `[chain]` key that the config's chain kind does not use is refused, naming the kind,
/// unless it holds the key's default: the resolved `config.toml` that earlier versions wrote
/// lists every key (e.g. `gamma = 0.5` on a uniform chain, `first_segment = "light"` on an
/// alternating one), and those files stay runnable as they are. Such a value is ignored.
pub(crate) fn store(c: &mut Config, key: &Key, value: toml::Value) -> Result<(), SetError> {
    if !c.chain.kind.uses(key) {
        if key.default.value().as_ref() == Some(&value) {
            return Ok(());
        }
        return Err(SetError::Invalid(not_used(&c.chain.kind, key, &value)));
    }
    (key.set)(c, value)
}

/// "not used by kind": the per-bead lists keep their own wording.
fn not_used(kind: &ChainKind, key: &Key, value: &toml::Value) -> InvalidValue {
    let name = kind.name();
    if key.kinds == ["explicit"] {
        return InvalidValue::new(
            key.dotted(),
            "(list)",
            format!("per-bead lists need chain.kind = \"explicit\" (kind is \"{name}\")"),
        );
    }
    // The damping keys apply to every kind and are not part of this (contract) message.
    let uses: Vec<&str> = KEYS
        .iter()
        .filter(|k| k.section == "chain" && kind.uses(k) && !DAMPING_KEYS.contains(&k.name))
        .map(|k| k.name)
        .collect();
    InvalidValue::new(
        key.dotted(),
        value,
        format!(
            "not used by kind = \"{name}\" (only by {}); kind = \"{name}\" uses {}",
            key.kinds.join(", "),
            uses.join(", ")
        ),
    )
}

/// Check every key of `section` against its declared [`Check`]; `n` is the number of beads.
pub(crate) fn check_section(c: &Config, section: &str, n: usize, e: &mut Vec<InvalidValue>) {
    for k in KEYS.iter().filter(|k| k.section == section) {
        let Got::Value(v) = (k.get)(c) else { continue };
        let items = match v {
            toml::Value::Array(a) => a,
            v => vec![v],
        };
        for v in items {
            if let Some(bad) = check_one(k, &v, n) {
                e.push(bad);
            }
        }
    }
}

fn check_one(k: &Key, v: &toml::Value, n: usize) -> Option<InvalidValue> {
    let key = k.dotted();
    let note = |s: &str| {
        if s.is_empty() {
            String::new()
        } else {
            format!(" ({s})")
        }
    };
    match k.check {
        Positive(s) | PositivePlain(s) => {
            let x = v.as_float()?;
            if x.is_finite() && x > 0.0 {
                return None;
            }
            let shown = match k.check {
                Positive(_) => crate::error::num(x),
                _ => x.to_string(),
            };
            Some(InvalidValue::new(
                key,
                shown,
                format!("must be finite and > 0{}", note(s)),
            ))
        }
        EndTime => {
            let x = v.as_float()?;
            let why = if !(x.is_finite() && x > 0.0) {
                "must be finite and > 0 (s)".to_string()
            } else if x > super::MAX_END_TIME {
                format!(
                    "must be <= {:e} (s; a step of more than about 1e154 s overflows its square)",
                    super::MAX_END_TIME
                )
            } else {
                return None;
            };
            Some(InvalidValue::new(key, crate::error::num(x), why))
        }
        Open(lo, hi, s) => {
            let x = v.as_float()?;
            (!(x > lo && x < hi))
                .then(|| InvalidValue::new(key, x, format!("must lie in ({lo}, {hi}){}", note(s))))
        }
        NonNegative(s) => {
            let x = v.as_float()?;
            (!(x.is_finite() && x >= 0.0))
                .then(|| InvalidValue::new(key, x, format!("must be finite and >= 0{}", note(s))))
        }
        AtLeast(min, s) => {
            let i = v.as_integer()?;
            (i < min).then(|| InvalidValue::new(key, i, format!("must be >= {min}{}", note(s))))
        }
        Bead => {
            let b = v.as_integer()?;
            (!(1..=n as i64).contains(&b))
                .then(|| InvalidValue::new(key, b, format!("beads are numbered 1..={n}")))
        }
        Contact => {
            let j = v.as_integer()?;
            (!(1..n as i64).contains(&j)).then(|| {
                InvalidValue::new(
                    key,
                    j,
                    format!(
                        "contact j joins beads j and j+1: must be in 1..={}",
                        n.saturating_sub(1)
                    ),
                )
            })
        }
        Elsewhere => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::Segment;

    /// A value of the right type for `k`.
    fn sample(k: &Key) -> &'static str {
        match (k.section, k.name) {
            ("chain", "kind") => "\"uniform\"",
            ("integrator", "method") => "\"rk4\"",
            ("chain", "first_segment") => "\"heavy\"",
            ("chain", "dissipation") => "\"dashpot\"",
            ("chain", "contact_end") => "\"overlap\"",
            ("chain", "viscous_constants" | "damping_coefficients") => "[1.0, 2.0]",
            ("chain", "left_wall" | "right_wall") => "true",
            ("chain", "beads" | "interface")
            | ("stop", "peak_passed_bead")
            | ("observe", "invariants_every") => "3",
            ("chain", "masses" | "radii" | "youngs_moduli" | "poisson_ratios")
            | ("initial", "velocities")
            | ("observe", "snapshot_times") => "[1.0, 2.0]",
            ("observe", "snapshot_beads" | "series_beads" | "contacts") => "[1, 2]",
            _ => "0.25",
        }
    }

    /// Every declared key is read from a file (under a kind that uses it), stored, written
    /// back by `to_toml` and read again to the same config; `Config::set` stores the same.
    #[test]
    fn every_key_is_read_written_and_set() {
        for k in KEYS {
            let kind = k.kinds.first().copied().unwrap_or("alternating");
            let text = if (k.section, k.name) == ("chain", "kind") {
                format!("[chain]\nkind = {}\n", sample(k))
            } else if k.section == "chain" {
                format!("[chain]\nkind = \"{kind}\"\n{} = {}\n", k.name, sample(k))
            } else {
                format!(
                    "[chain]\nkind = \"{kind}\"\n[{}]\n{} = {}\n",
                    k.section,
                    k.name,
                    sample(k)
                )
            };
            let c = Config::from_toml(&text, &[], "x").unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_ne!(c, Config::default(), "{text}");
            let back = Config::from_toml(&c.to_toml(), &[], "x").unwrap();
            assert_eq!(back, c, "{}", c.to_toml());
            let mut d = Config::default();
            d.set("chain.kind", &format!("\"{kind}\"")).unwrap();
            if k.section == "stop" {
                d.stop.peak_passed_bead = None;
            }
            d.set(&k.dotted(), sample(k)).unwrap();
            assert_eq!(d, c, "{}", k.dotted());
        }
    }

    /// The declared defaults are the paper chain (Huang et al. 2014) with the observers'
    /// default limits.
    #[test]
    fn defaults_are_the_paper_chain() {
        let c = Config::default();
        assert_eq!(c.chain.kind, ChainKind::Alternating { gamma: 0.5 });
        assert_eq!(
            (
                c.chain.beads,
                c.chain.radius,
                c.chain.density,
                c.chain.youngs_modulus
            ),
            (400, 0.025, 7900.0, 193e9)
        );
        assert_eq!(
            (c.chain.poisson_ratio, c.chain.contact_exponent),
            (0.3, 1.5)
        );
        assert_eq!(
            (c.integrator.method.as_str(), c.integrator.dt),
            ("velocity-verlet", 1e-8)
        );
        assert_eq!(
            (c.stop.end_time, c.stop.peak_passed_bead),
            (None, Some(200))
        );
        let l = crate::observe::invariants::Limits::default();
        assert_eq!(
            (c.observe.overlap_limit, c.observe.energy_error_limit),
            (l.overlap, l.energy_error)
        );
        assert_eq!(
            ChainKind::named("two-segment"),
            Some(ChainKind::TwoSegment {
                gamma: 0.5,
                first_segment: Segment::Light,
                interface: None
            })
        );
    }

    /// A `[chain]` key is refused on every kind that does not use it, in a file and by `set`.
    #[test]
    fn kind_keys_are_refused_on_other_kinds() {
        for k in KEYS.iter().filter(|k| !k.kinds.is_empty()) {
            for kind in super::super::CHAIN_KINDS
                .iter()
                .filter(|n| !k.kinds.contains(n))
            {
                let text = format!("[chain]\nkind = \"{kind}\"\n{} = {}\n", k.name, sample(k));
                let e = Config::from_toml(&text, &[], "x").unwrap_err().to_string();
                assert!(
                    e.contains(&format!("not used by kind = \"{kind}\""))
                        || e.contains(&format!("(kind is \"{kind}\")")),
                    "{e}"
                );
                let mut c = Config::default();
                c.set("chain.kind", kind).unwrap();
                let e2 = c.set(&k.dotted(), sample(k)).unwrap_err();
                assert_eq!(format!("x: {e2}"), e);
            }
        }
    }

    /// The resolved config.toml of earlier versions lists every key, unused ones at their
    /// defaults: such a file still loads (the default is ignored), while a non-default value of
    /// a key the kind does not use is still refused.
    #[test]
    fn earlier_config_files_with_unused_defaults_still_load() {
        let text = "[chain]\nkind = \"uniform\"\ngamma = 0.5\nfirst_segment = \"light\"\n";
        let c = Config::from_toml(text, &[], "x").unwrap();
        assert_eq!(c.chain.gamma(), None);
        let text = "[chain]\nkind = \"uniform\"\ngamma = 0.6\n";
        let e = Config::from_toml(text, &[], "x").unwrap_err().to_string();
        assert!(e.contains("not used by kind = \"uniform\""), "{e}");
    }

    /// `summary.json` keeps today's field names: optional keys are `null`, unused kind keys
    /// are left out.
    #[test]
    fn json_names_every_key_of_the_kind() {
        let v = serde_json::to_value(Config::default()).unwrap();
        for k in KEYS {
            if k.section == "chain" && DAMPING_KEYS.contains(&k.name) {
                // The damping keys: left out when absent (elastic configs unchanged).
                assert!(v["chain"].get(k.name).is_none(), "{}", k.dotted());
                continue;
            }
            let present = v[k.section].get(k.name).is_some();
            assert_eq!(
                present,
                Config::default().chain.kind.uses(k),
                "{}",
                k.dotted()
            );
        }
        assert!(v["integrator"]["atol"].is_null());
        assert_eq!(v["chain"]["gamma"], 0.5);
    }
}
