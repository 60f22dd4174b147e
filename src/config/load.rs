//! TOML text and `KEY=VALUE` overrides to a [`Config`], and back. Every value goes through the
//! one typed setter of its key declaration ([`Config::set`] for overrides), so a file, `--set`
//! and a sweep axis are read, refused and explained the same way; type errors name the key, its
//! value, what it accepts and where it was written (line and column, or `--set`).

use super::keys::{self, Got, Key, SetError, SECTIONS};
use super::Config;
use crate::error::{ConfigErrors, InvalidValue};
use serde::ser::{Serialize, SerializeStruct, Serializer};

/// Errors while reading a config: syntax (with line and column) or invalid values.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The text is not TOML.
    #[error("{path}: {message}")]
    Syntax {
        /// The source named in messages.
        path: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// Unknown keys, values of the wrong type, or bad overrides.
    #[error("{path}: {errors}")]
    Invalid {
        /// The source named in messages.
        path: String,
        /// Every problem found.
        errors: ConfigErrors,
    },
    /// The file could not be read.
    #[error("{path}: cannot read: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// An override's value: TOML if it parses as one, else the text as a string.
fn parse_value(raw: &str) -> toml::Value {
    let text = format!("v = {raw}");
    // A list holding a number too large for TOML: the number quoted, the list kept.
    let text = quote_oversized_numbers(&text).unwrap_or(text);
    match text.parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap(),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}

/// `SECTION.KEY` split in two.
fn split_key(key: &str) -> Option<(&str, &str)> {
    let (s, k) = key.split_once('.')?;
    (!s.is_empty() && !k.is_empty() && !k.contains('.')).then_some((s, k))
}

/// A number literal beyond the range a config holds (an integer beyond i64, a float beyond
/// f64), written where `value` is, if any: a `--set` value or a quoted-back file literal
/// reaches the setter as a string.
fn oversized_number(value: &toml::Value) -> Option<&str> {
    match value {
        toml::Value::String(s) => oversized_literal(s).map(|_| s.as_str()),
        toml::Value::Array(a) => a.iter().find_map(oversized_number),
        _ => None,
    }
}

/// What kind of oversized number `s` is: `Some(true)` an integer beyond i64, `Some(false)` a
/// float beyond f64.
fn oversized_literal(s: &str) -> Option<bool> {
    let plain = s.replace('_', "");
    let digits = plain.strip_prefix(['-', '+']).unwrap_or(&plain);
    if digits.is_empty() || !digits.as_bytes()[0].is_ascii_digit() {
        return None;
    }
    if digits.bytes().all(|b| b.is_ascii_digit()) {
        return plain.parse::<i64>().is_err().then_some(true);
    }
    let float_like = digits
        .bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'-' | b'+'));
    (float_like && plain.parse::<f64>().is_ok_and(f64::is_infinite)).then_some(false)
}

/// The value with its oversized integer literals as floats (an integer too large for i64
/// is a fine value of a float key, `gamma = 100000000000000000000`).
fn widened(value: &toml::Value) -> Option<toml::Value> {
    match value {
        toml::Value::String(s) if oversized_literal(s) == Some(true) => {
            Some(toml::Value::Float(s.replace('_', "").parse().ok()?))
        }
        toml::Value::Array(a) if oversized_number(value).is_some() => Some(toml::Value::Array(
            a.iter()
                .map(|x| widened(x).unwrap_or_else(|| x.clone()))
                .collect(),
        )),
        _ => None,
    }
}

/// Store `v` with the key's setter; a type error from an oversized integer is tried again
/// with it as a float (float keys take it), else reported as too large by [`explain`].
fn store_widening(c: &mut Config, key: &Key, v: &toml::Value) -> Result<(), SetError> {
    match keys::store(c, key, v.clone()) {
        Err(SetError::Type(m)) => match widened(v) {
            Some(w) if keys::store(c, key, w.clone()).is_ok() => Ok(()),
            _ => Err(SetError::Type(m)),
        },
        r => r,
    }
}

/// The largest value an integer key takes, for the "too large" message.
fn integer_ceiling(key: &Key) -> String {
    match (key.section, key.name, key.check) {
        ("chain", "beads", _) => format!("{}", super::MAX_BEADS),
        (_, _, keys::Check::Bead) => "N, the number of beads".into(),
        (_, _, keys::Check::Contact) | ("chain", "interface", _) => {
            "N - 1, one less than the number of beads".into()
        }
        _ => format!("{} (the largest integer a config holds)", i64::MAX),
    }
}

/// A refused value as a message: type errors get their location `at` and the key's help.
fn explain(e: SetError, key: &Key, value: &toml::Value, at: &str) -> InvalidValue {
    if let (SetError::Type(_), Some(big)) = (&e, oversized_number(value)) {
        let what = if oversized_literal(big) == Some(false) {
            format!(
                "too large for a number (at most about {:.4e}); allowed: {}",
                f64::MAX,
                key.allowed
            )
        } else if big.starts_with('-') {
            format!("too large a negative number; allowed: {}", key.allowed)
        } else {
            format!("too large; at most {}", integer_ceiling(key))
        };
        return InvalidValue::new(key.dotted(), big, format!("{what}{at}"));
    }
    match e {
        SetError::Type(message) => InvalidValue::new(
            key.dotted(),
            value,
            format!("{message}{at}; allowed: {}", key.allowed),
        ),
        SetError::Invalid(e) => e,
    }
}

impl Config {
    /// Parse TOML text, apply `KEY=VALUE` overrides (through [`Config::set`]), reject unknown
    /// keys. `path` names the source in messages.
    pub fn from_toml(text: &str, overrides: &[String], path: &str) -> Result<Config, LoadError> {
        // Numbers too large for TOML are a syntax error of the parser; quoted, they reach the
        // key's setter, which names the key and its range ("too large; at most ...").
        let quoted = quote_oversized_numbers(text);
        let text = quoted.as_deref().unwrap_or(text);
        let file: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| LoadError::Syntax {
                path: path.into(),
                message: e.to_string(),
            })?;
        let invalid = |errors: Vec<InvalidValue>| LoadError::Invalid {
            path: path.into(),
            errors: ConfigErrors(errors),
        };
        // The file with the overrides in it: which sections and keys the config has.
        let mut merged = file.clone();
        let mut errors = Vec::new();
        let mut sets: Vec<(&str, &str)> = Vec::new();
        for o in overrides {
            match apply_override(&mut merged, o) {
                Ok(()) => {
                    let (k, v) = o.split_once('=').expect("checked by apply_override");
                    sets.push((k.trim(), v.trim()));
                }
                Err(e) => errors.push(e),
            }
        }
        errors.extend(unknown_keys(&merged));
        if !errors.is_empty() {
            return Err(invalid(errors));
        }
        // The last override of a key wins.
        let sets: Vec<(&str, &str)> = sets
            .iter()
            .enumerate()
            .filter(|(i, (k, _))| !sets[i + 1..].iter().any(|(l, _)| l == k))
            .map(|(_, s)| *s)
            .collect();
        let overridden = |key: &str| sets.iter().any(|(k, _)| *k == key);

        let mut c = Config::default();
        // A `[stop]` section (written or created by an override) replaces the default bead stop.
        if merged.contains_key("stop") {
            c.stop.peak_passed_bead = None;
        }
        type Spans = std::collections::BTreeMap<
            String,
            std::collections::BTreeMap<String, toml::Spanned<toml::Value>>,
        >;
        let spans: Option<Spans> = toml::from_str(text).ok();
        let at = |sec: &str, k: &str| {
            spans
                .as_ref()
                .and_then(|s| s.get(sec)?.get(k))
                .map(|sp| {
                    let (l, c) = line_column(text, sp.span().start);
                    format!(" (line {l}, column {c})")
                })
                .unwrap_or_default()
        };
        // The chain kind first: which other [chain] keys apply depends on it. When it is
        // refused, the keys of a kind are not judged.
        let kind_key = keys::find("chain", "kind").expect("declared");
        let mut kind_ok = true;
        if let Some((_, raw)) = sets.iter().find(|(k, _)| *k == "chain.kind") {
            if let Err(e) = c.set("chain.kind", raw) {
                errors.push(e);
                kind_ok = false;
            }
        } else if let Some(v) = file.get("chain").and_then(|s| s.get("kind")) {
            if let Err(e) = store_widening(&mut c, kind_key, v) {
                errors.push(explain(e, kind_key, v, &at("chain", "kind")));
                kind_ok = false;
            }
        }
        for (sec, val) in &file {
            let Some(t) = val.as_table() else { continue };
            for (k, v) in t {
                let key = keys::find(sec, k).expect("unknown keys were refused");
                if std::ptr::eq(key, kind_key)
                    || overridden(&key.dotted())
                    || (!kind_ok && !key.kinds.is_empty())
                {
                    continue;
                }
                if let Err(e) = store_widening(&mut c, key, v) {
                    errors.push(explain(e, key, v, &at(sec, k)));
                }
            }
        }
        for (k, raw) in &sets {
            let key = split_key(k).and_then(|(s, n)| keys::find(s, n));
            if key.is_some_and(|key| {
                std::ptr::eq(key, kind_key) || (!kind_ok && !key.kinds.is_empty())
            }) {
                continue;
            }
            if let Err(e) = c.set(k, raw) {
                errors.push(e);
            }
        }
        if errors.is_empty() {
            Ok(c)
        } else {
            Err(invalid(errors))
        }
    }

    /// Read a config file.
    pub fn load(path: &std::path::Path, overrides: &[String]) -> Result<Config, LoadError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| LoadError::Io {
            path: p.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, overrides, &p)
    }

    /// Set one key from its value as TOML text (`"0.6"`, `"\"uniform\""`, `"[1, 2]"`; text
    /// that is not TOML is taken as a string), as `--set KEY=VALUE` does: the same typed
    /// setter, the same refusals (unknown key with the closest one suggested, a value of the
    /// wrong type, a `[chain]` key the chain kind does not use) and the same messages. Ranges
    /// are checked by [`Config::resolve`]. Setting `chain.kind` to another kind sets that
    /// kind's keys to their defaults; setting a `[stop]` key leaves the other one as it is.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), InvalidValue> {
        let v = parse_value(value.trim());
        self.store_value(key.trim(), v, " (from --set)")
            .map_err(|e| match e {
                None => InvalidValue::new(
                    "--set",
                    format!("\"{key}={value}\""),
                    "the key must be SECTION.KEY, e.g. chain.gamma",
                ),
                Some(e) => e,
            })
    }

    /// Set one key to a typed value (`0.6`, `"uniform"`, a list): [`Config::set`] without
    /// the text step.
    pub fn set_value(
        &mut self,
        key: &str,
        value: impl Into<toml::Value>,
    ) -> Result<(), InvalidValue> {
        self.store_value(key, value.into(), "").map_err(|e| {
            e.unwrap_or_else(|| {
                InvalidValue::new(
                    key,
                    "(key)",
                    "the key must be SECTION.KEY, e.g. chain.gamma",
                )
            })
        })
    }

    /// `None`: the key is not `SECTION.KEY`.
    fn store_value(
        &mut self,
        key: &str,
        v: toml::Value,
        at: &str,
    ) -> Result<(), Option<InvalidValue>> {
        let (sec, name) = split_key(key).ok_or(None)?;
        let Some(k) = keys::find(sec, name) else {
            return Err(Some(unknown(sec, name, v)));
        };
        store_widening(self, k, &v).map_err(|e| Some(explain(e, k, &v, at)))
    }
}

/// `text` with every number literal that TOML cannot hold (beyond i64 or f64) in quotes, if there
/// is one; the value's start, and so its line and column, stay where they were.
fn quote_oversized_numbers(text: &str) -> Option<String> {
    let mut t = text.to_string();
    let mut changed = false;
    // Each round quotes the literal the parser stopped at; a bound keeps a pathological text
    // (thousands of such literals) from costing more than a few parses.
    for _ in 0..64 {
        let Err(e) = t.parse::<toml::Table>() else {
            break;
        };
        let Some(span) = e.span() else { break };
        let Some(lit) = t.get(span.clone()) else {
            break;
        };
        if oversized_literal(lit).is_none() {
            break;
        }
        t.insert(span.end, '"');
        t.insert(span.start, '"');
        changed = true;
    }
    changed.then_some(t)
}

/// Line and column (1-based) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Apply one `KEY=VALUE` override to a TOML table (dotted key; the value is read as TOML, or
/// as a string). [`Config::from_toml`] uses it to know which sections and keys a config has
/// before storing each value with [`Config::set`].
pub fn apply_override(table: &mut toml::Table, kv: &str) -> Result<(), InvalidValue> {
    let (key, raw) = kv.split_once('=').ok_or_else(|| {
        InvalidValue::new(
            "--set",
            format!("\"{kv}\""),
            "expected KEY=VALUE, e.g. chain.gamma=0.6",
        )
    })?;
    let value = parse_value(raw.trim());
    let Some((sec, name)) = split_key(key.trim()) else {
        return Err(InvalidValue::new(
            "--set",
            format!("\"{kv}\""),
            "the key must be SECTION.KEY, e.g. chain.gamma",
        ));
    };
    let section = table
        .entry(sec.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    match section {
        toml::Value::Table(t) => {
            t.insert(name.to_string(), value);
            Ok(())
        }
        _ => Err(InvalidValue::new(
            sec,
            "(not a table)",
            "must be a [section]",
        )),
    }
}

/// An unknown section, or an unknown key of a known one, with the closest name suggested.
fn unknown(sec: &str, k: &str, value: toml::Value) -> InvalidValue {
    if !SECTIONS.contains(&sec) {
        return unknown_section(sec);
    }
    let names = keys::names(sec);
    let hint = crate::suggest::closest(k, &names)
        .map(|s| format!("did you mean `{sec}.{s}`? "))
        .unwrap_or_default();
    InvalidValue::new(
        format!("{sec}.{k}"),
        value,
        format!(
            "unknown key; {hint}valid keys of [{sec}]: {}",
            names.join(", ")
        ),
    )
}

fn unknown_section(sec: &str) -> InvalidValue {
    let hint = crate::suggest::closest(sec, SECTIONS)
        .map(|s| format!("did you mean [{s}]? "))
        .unwrap_or_default();
    InvalidValue::new(
        format!("[{sec}]"),
        "(section)",
        format!("unknown section; {hint}valid: {}", SECTIONS.join(", ")),
    )
}

/// Keys of `table` that no section knows, each with the closest known key suggested.
pub fn unknown_keys(table: &toml::Table) -> Vec<InvalidValue> {
    let mut out = Vec::new();
    for (sec, val) in table {
        if !SECTIONS.contains(&sec.as_str()) {
            out.push(unknown_section(sec));
            continue;
        }
        let toml::Value::Table(t) = val else {
            out.push(InvalidValue::new(
                sec.as_str(),
                val,
                "must be a [section] of keys",
            ));
            continue;
        };
        for (k, v) in t {
            if keys::find(sec, k).is_none() {
                out.push(unknown(sec, k, v.clone()));
            }
        }
    }
    out
}

/// The config as written to `config.toml` and `summary.json`: sections and keys in
/// declaration order, optional keys without a value omitted from TOML (`null` in JSON), and
/// the keys the chain kind does not use left out.
impl Serialize for Config {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_struct("Config", SECTIONS.len())?;
        for &sec in SECTIONS {
            m.serialize_field(sec, &Section(self, sec))?;
        }
        m.end()
    }
}

struct Section<'a>(&'a Config, &'static str);

impl Serialize for Section<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let keys: Vec<&Key> = keys::KEYS.iter().filter(|k| k.section == self.1).collect();
        let mut m = s.serialize_struct(self.1, keys.len())?;
        for k in keys {
            match (k.get)(self.0) {
                Got::Absent => m.skip_field(k.name)?,
                Got::Null => m.serialize_field(k.name, &None::<toml::Value>)?,
                Got::Value(v) => m.serialize_field(k.name, &v)?,
            }
        }
        m.end()
    }
}
