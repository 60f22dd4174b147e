//! The dump format `granchain verify` reads: a LAMMPS text dump of style `custom`, sorted by
//! atom id, with the columns `id mass radius x vx fx` (any order, `type` and others allowed),
//! written by
//!
//! ```text
//! dump        chain all custom N dump.granchain id type mass radius x vx fx
//! dump_modify chain sort id format float %.17g units yes time yes
//! ```
//!
//! Atom ids are bead numbers 1..N in chain order along x. Every frame must hold every atom,
//! in id order; the units (`ITEM: UNITS`) must be `si` when given. Anything else is refused
//! with a [`DumpError`] saying where and what to change: a dump that cannot be read
//! unambiguously gets no verdict.

use std::fmt::Write as _;

/// Columns every dump must have.
pub const REQUIRED_COLUMNS: [&str; 6] = ["id", "mass", "radius", "x", "vx", "fx"];

/// One frame: time step number, time and the per-atom values in id order.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Step number (`ITEM: TIMESTEP`).
    pub step: u64,
    /// Time, s (`ITEM: TIME`), when the dump has it.
    pub time: Option<f64>,
    /// Absolute x of every centre, m.
    pub x: Vec<f64>,
    /// x velocity, m/s.
    pub v: Vec<f64>,
    /// x force, N.
    pub f: Vec<f64>,
}

/// A whole dump.
#[derive(Debug, Clone, PartialEq)]
pub struct Dump {
    /// The units the dump declares (`ITEM: UNITS`), if any.
    pub units: Option<String>,
    /// The atom columns, as named in the header.
    pub columns: Vec<String>,
    /// Atom types from the first frame (1 when the dump has no `type` column).
    pub types: Vec<u32>,
    /// Masses from the first frame, kg.
    pub mass: Vec<f64>,
    /// Radii from the first frame, m.
    pub radius: Vec<f64>,
    /// Every frame, in order.
    pub frames: Vec<Frame>,
}

/// Why a dump could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DumpError {
    /// Nothing to read.
    #[error("{path}: the dump is empty (no `ITEM: TIMESTEP` frame); did the engine run?")]
    Empty {
        /// The file.
        path: String,
    },
    /// A frame stops before all of its atoms.
    #[error(
        "{path}: frame {frame} (step {step}) is truncated: {found} of {expected} atom lines; \
         the engine stopped while writing or is still running"
    )]
    Truncated {
        /// The file.
        path: String,
        /// 1-based frame.
        frame: usize,
        /// Its step.
        step: u64,
        /// Atom lines present.
        found: usize,
        /// Atom lines announced.
        expected: usize,
    },
    /// A column the verifier needs is absent.
    #[error(
        "{path}: the dump has no `{column}` column (it has: {have}); verify needs {}; write \
         it with `dump ID all custom N FILE id type mass radius x vx fx`",
        REQUIRED_COLUMNS.join(", ")
    )]
    MissingColumn {
        /// The file.
        path: String,
        /// The missing column.
        column: String,
        /// The columns present.
        have: String,
    },
    /// Atoms are not listed by id.
    #[error(
        "{path}:{line}: atom id {found} where id {expected} belongs (frame {frame}): atoms \
         must be listed in id order 1..N; add `dump_modify ID sort id`"
    )]
    OutOfOrder {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based frame.
        frame: usize,
        /// Id expected.
        expected: usize,
        /// Id found.
        found: String,
    },
    /// Units other than SI, or unknown.
    #[error(
        "{path}:{line}: units `{found}`: {}",
        if KNOWN_UNITS.contains(&found.as_str()) {
            "verify reads SI only (metres, kilograms, seconds); run with `units si`"
        } else {
            "unknown units style (LAMMPS knows lj, real, metal, si, cgs, electron, micro, nano); verify reads si"
        }
    )]
    Units {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// The units named.
        found: String,
    },
    /// A line that does not parse.
    #[error("{path}:{line}: {what} (the line reads `{text}`)")]
    Malformed {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What was wrong.
        what: String,
        /// The line, shortened.
        text: String,
    },
    /// The chain changed between frames.
    #[error("{path}: frame {frame} has {found} atoms, the first frame {expected}: every frame must hold the whole chain")]
    AtomCount {
        /// The file.
        path: String,
        /// 1-based frame.
        frame: usize,
        /// Atoms in this frame.
        found: usize,
        /// Atoms in the first frame.
        expected: usize,
    },
    /// Steps that do not increase.
    #[error("{path}: frame {frame} has step {step}, not after the previous frame's {previous}: one run per dump, frames in order")]
    StepOrder {
        /// The file.
        path: String,
        /// 1-based frame.
        frame: usize,
        /// Its step.
        step: u64,
        /// The previous frame's step.
        previous: u64,
    },
}

/// Units styles LAMMPS knows.
pub const KNOWN_UNITS: [&str; 8] = [
    "lj", "real", "metal", "si", "cgs", "electron", "micro", "nano",
];

fn short(s: &str) -> String {
    let s = s.trim();
    if s.len() > 80 {
        format!(
            "{}...",
            &s[..s.char_indices().nth(77).map_or(s.len(), |(i, _)| i)]
        )
    } else {
        s.to_string()
    }
}

impl Dump {
    /// Number of atoms (beads).
    pub fn atoms(&self) -> usize {
        self.mass.len()
    }

    /// Parse dump text; `path` names the file in messages.
    pub fn parse(text: &str, path: &str) -> Result<Dump, DumpError> {
        let lines: Vec<&str> = text.lines().collect();
        let mut i = 0usize;
        let mut units: Option<String> = None;
        let mut columns: Vec<String> = Vec::new();
        let mut col = [usize::MAX; 6];
        let mut type_col = None;
        let mut frames: Vec<Frame> = Vec::new();
        let (mut types, mut mass, mut radius) = (Vec::new(), Vec::new(), Vec::new());
        let malformed = |line: usize, what: String| DumpError::Malformed {
            path: path.into(),
            line: line + 1,
            what,
            text: short(lines.get(line).copied().unwrap_or("")),
        };
        let mut time: Option<f64> = None;
        let mut step: Option<u64> = None;
        let mut count: Option<usize> = None;
        while i < lines.len() {
            let l = lines[i].trim();
            if l.is_empty() {
                i += 1;
                continue;
            }
            let Some(item) = l.strip_prefix("ITEM:") else {
                return Err(malformed(i, "expected an `ITEM:` line".into()));
            };
            let item = item.trim();
            let next = |i: usize| lines.get(i + 1).map(|s| s.trim());
            if item == "UNITS" {
                let u =
                    next(i).ok_or_else(|| malformed(i, "`ITEM: UNITS` without a value".into()))?;
                if u != "si" {
                    return Err(DumpError::Units {
                        path: path.into(),
                        line: i + 2,
                        found: u.into(),
                    });
                }
                units = Some(u.into());
                i += 2;
            } else if item == "TIME" {
                let t = next(i).and_then(|s| s.parse::<f64>().ok());
                time =
                    Some(t.ok_or_else(|| malformed(i + 1, "`ITEM: TIME` needs a number".into()))?);
                i += 2;
            } else if item == "TIMESTEP" {
                let s = next(i).and_then(|s| s.parse::<u64>().ok());
                step = Some(s.ok_or_else(|| {
                    malformed(i + 1, "`ITEM: TIMESTEP` needs a step number".into())
                })?);
                i += 2;
            } else if item == "NUMBER OF ATOMS" {
                let s = next(i).and_then(|s| s.parse::<usize>().ok());
                count = Some(s.ok_or_else(|| {
                    malformed(i + 1, "`ITEM: NUMBER OF ATOMS` needs a count".into())
                })?);
                i += 2;
            } else if item.starts_with("BOX BOUNDS") {
                i += 4;
            } else if let Some(cols) = item.strip_prefix("ATOMS") {
                let here: Vec<String> = cols.split_whitespace().map(String::from).collect();
                if frames.is_empty() {
                    for (k, name) in REQUIRED_COLUMNS.iter().enumerate() {
                        col[k] = here.iter().position(|c| c == name).ok_or_else(|| {
                            DumpError::MissingColumn {
                                path: path.into(),
                                column: name.to_string(),
                                have: here.join(" "),
                            }
                        })?;
                    }
                    type_col = here.iter().position(|c| c == "type");
                    columns = here;
                } else if here != columns {
                    return Err(malformed(
                        i,
                        format!("the columns changed from `{}`", columns.join(" ")),
                    ));
                }
                let frame_no = frames.len() + 1;
                let st =
                    step.ok_or_else(|| malformed(i, "atoms before `ITEM: TIMESTEP`".into()))?;
                let n = count
                    .ok_or_else(|| malformed(i, "atoms before `ITEM: NUMBER OF ATOMS`".into()))?;
                if let Some(prev) = frames.last() {
                    if n != mass.len() {
                        return Err(DumpError::AtomCount {
                            path: path.into(),
                            frame: frame_no,
                            found: n,
                            expected: mass.len(),
                        });
                    }
                    if st <= prev.step {
                        return Err(DumpError::StepOrder {
                            path: path.into(),
                            frame: frame_no,
                            step: st,
                            previous: prev.step,
                        });
                    }
                }
                let mut f = Frame {
                    step: st,
                    time: time.take(),
                    x: Vec::with_capacity(n),
                    v: Vec::with_capacity(n),
                    f: Vec::with_capacity(n),
                };
                let first = frames.is_empty();
                for a in 0..n {
                    let li = i + 1 + a;
                    let Some(row) = lines
                        .get(li)
                        .map(|s| s.trim())
                        .filter(|s| !s.starts_with("ITEM:"))
                    else {
                        return Err(DumpError::Truncated {
                            path: path.into(),
                            frame: frame_no,
                            step: st,
                            found: a,
                            expected: n,
                        });
                    };
                    let fields: Vec<&str> = row.split_whitespace().collect();
                    if fields.len() < columns.len() {
                        // A last line cut short is a truncated file, not a format error.
                        if li + 1 == lines.len() {
                            return Err(DumpError::Truncated {
                                path: path.into(),
                                frame: frame_no,
                                step: st,
                                found: a,
                                expected: n,
                            });
                        }
                        return Err(malformed(
                            li,
                            format!("{} values for {} columns", fields.len(), columns.len()),
                        ));
                    }
                    let id = fields[col[0]];
                    if id.parse::<usize>().ok() != Some(a + 1) {
                        return Err(DumpError::OutOfOrder {
                            path: path.into(),
                            line: li + 1,
                            frame: frame_no,
                            expected: a + 1,
                            found: id.into(),
                        });
                    }
                    let val = |k: usize| -> Result<f64, DumpError> {
                        let s = fields[col[k]];
                        s.parse::<f64>().map_err(|_| {
                            malformed(
                                li,
                                format!("`{}` is not a number ({})", s, REQUIRED_COLUMNS[k]),
                            )
                        })
                    };
                    if first {
                        mass.push(val(1)?);
                        radius.push(val(2)?);
                        let t = match type_col {
                            Some(c) => fields[c].parse::<u32>().map_err(|_| {
                                malformed(li, format!("`{}` is not an atom type", fields[c]))
                            })?,
                            None => 1,
                        };
                        types.push(t);
                    }
                    f.x.push(val(3)?);
                    f.v.push(val(4)?);
                    f.f.push(val(5)?);
                }
                frames.push(f);
                step = None;
                count = None;
                i += 1 + n;
            } else {
                // Other items (a newer engine's additions) are skipped with their one value line.
                i += 2;
            }
        }
        if frames.is_empty() {
            if step.is_some() {
                return Err(DumpError::Truncated {
                    path: path.into(),
                    frame: 1,
                    step: step.unwrap_or(0),
                    found: 0,
                    expected: count.unwrap_or(0),
                });
            }
            return Err(DumpError::Empty { path: path.into() });
        }
        if step.is_some() {
            let last = frames.last().map_or(0, |f| f.step);
            return Err(DumpError::Truncated {
                path: path.into(),
                frame: frames.len() + 1,
                step: step.unwrap_or(last),
                found: 0,
                expected: count.unwrap_or(mass.len()),
            });
        }
        Ok(Dump {
            units,
            columns,
            types,
            mass,
            radius,
            frames,
        })
    }

    /// The dump as text in the format [`Dump::parse`] reads (what the exported LAMMPS input
    /// writes): used to turn a granchain run into an engine-shaped output for tests.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let n = self.atoms();
        for f in &self.frames {
            if let Some(u) = &self.units {
                let _ = writeln!(s, "ITEM: UNITS\n{u}");
            }
            if let Some(t) = f.time {
                let _ = writeln!(s, "ITEM: TIME\n{t:?}");
            }
            let _ = writeln!(s, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{n}", f.step);
            let _ = writeln!(s, "ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1");
            let _ = writeln!(s, "ITEM: ATOMS id type mass radius x vx fx");
            for i in 0..n {
                let _ = writeln!(
                    s,
                    "{} {} {:?} {:?} {:?} {:?} {:?}",
                    i + 1,
                    self.types[i],
                    self.mass[i],
                    self.radius[i],
                    f.x[i],
                    f.v[i],
                    f.f[i]
                );
            }
        }
        s
    }
}
