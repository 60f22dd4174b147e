//! Result files. Every file is written to a temporary name in the same directory, flushed,
//! synced and renamed: a crash, Ctrl-C or a full disk never leaves a truncated file under the
//! final name.
//!
//! A run's directory holds one file per observer that has something to write (each observer
//! names and writes its own file, [`crate::observe::Observer::write`]), then `config.toml`
//! and, last, `summary.json`.

use crate::config::Config;
use crate::integrators::MethodInfo;
use crate::observe::invariants::InvariantSummary;
use crate::run::{RunOutput, RunStats, StopReason};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Write to `path` atomically, streaming: `fill` writes into a buffered temporary file that is
/// synced and renamed only when `fill` succeeds. Large results (a million-bead peak table)
/// are never held as one string in memory.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, std::fs::File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Stream rows as CSV with the given header into `w`.
pub fn csv_write<R: Serialize>(
    w: &mut dyn Write,
    header: &[&str],
    rows: impl IntoIterator<Item = R>,
) -> std::io::Result<()> {
    crate::observe::write_csv(w, header, rows)
}

/// Serialise rows to CSV text with the given header.
pub fn csv_text<R: Serialize>(header: &[&str], rows: impl IntoIterator<Item = R>) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.write_record(header).expect("in-memory csv");
    for r in rows {
        w.serialize(r).expect("in-memory csv");
    }
    String::from_utf8(w.into_inner().expect("in-memory csv")).expect("csv is utf-8")
}

pub use crate::observe::peaks::PeakRow;

/// Peak table of a run, one row per bead; beads without a peak get NaN (written `NaN` in CSV
/// and `null` in JSON).
pub fn peak_rows(out: &RunOutput) -> Vec<PeakRow> {
    out.peaks.rows()
}

#[derive(Serialize)]
struct Summary<'a> {
    granchain_version: &'static str,
    config: &'a Config,
    method: &'static MethodInfo,
    dt: f64,
    rtol: f64,
    beads: usize,
    stop_reason: StopReason,
    end_time: f64,
    stats: RunStats,
    energy: &'a InvariantSummary,
    momentum: &'a InvariantSummary,
    peaks: Vec<PeakRow>,
}

/// The text of `summary.json`.
pub fn summary_json(config: &Config, method: &'static MethodInfo, out: &RunOutput) -> String {
    let mut v = Vec::new();
    write_summary_json(&mut v, config, method, out).expect("in-memory json");
    String::from_utf8(v).expect("json is utf-8")
}

/// Stream `summary.json` into `w`.
pub fn write_summary_json(
    w: &mut dyn Write,
    config: &Config,
    method: &'static MethodInfo,
    out: &RunOutput,
) -> std::io::Result<()> {
    let s = Summary {
        granchain_version: env!("CARGO_PKG_VERSION"),
        config,
        method,
        dt: config.integrator.dt,
        rtol: config.integrator.rtol,
        beads: out.final_state.x.len(),
        stop_reason: out.stop_reason,
        end_time: out.final_state.t,
        stats: out.stats,
        energy: &out.energy,
        momentum: &out.momentum,
        peaks: peak_rows(out),
    };
    serde_json::to_writer_pretty(&mut *w, &s)?;
    w.write_all(b"\n")
}

/// Write every result file of a run into `dir`; returns the names written.
pub fn write_run(
    dir: &Path,
    config: &Config,
    method: &'static MethodInfo,
    out: &RunOutput,
) -> std::io::Result<Vec<String>> {
    // Streamed into their files: at a million beads the texts would be hundreds of MB.
    let mut written = Vec::new();
    let mut put = |name: &str,
                   fill: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>|
     -> std::io::Result<()> {
        write_atomic_with(&dir.join(name), fill)?;
        written.push(name.to_string());
        Ok(())
    };
    for o in out.observers() {
        if let Some(name) = o.file_name() {
            put(name, &mut |w| o.write(w))?;
        }
    }
    put("config.toml", &mut |w| {
        w.write_all(config.to_toml().as_bytes())
    })?;
    // summary.json last: its presence marks a complete result directory.
    put("summary.json", &mut |w| {
        write_summary_json(w, config, method, out)
    })?;
    Ok(written)
}
