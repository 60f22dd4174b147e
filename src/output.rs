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

/// Write `bytes` to `path` atomically (temporary file + rename). A failure (a full disk)
/// says how many bytes the file needed; the file under its final name is then unchanged.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes)).map_err(|e| {
        std::io::Error::new(
            e.kind(),
            format!("{e}; the file needs {} bytes", bytes.len()),
        )
    })
}

/// Write to `path` atomically, streaming: `fill` writes into a buffered temporary file that is
/// synced and renamed only when `fill` succeeds. Large results (a million-bead peak table)
/// are never held as one string in memory. On failure the temporary file is removed and the
/// file under the final name is as it was (complete and old, or absent); the error says
/// which step failed and how many bytes had been written.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = stage(path, fill)?;
    commit(&tmp, path)
}

/// [`write_atomic`], committing only if `still_wanted` says so right before the rename (a
/// sweep task's claim is still this worker's): `Ok(false)` when it did not, the staged file
/// then removed and the file under the final name untouched.
pub fn write_atomic_if(
    path: &Path,
    bytes: &[u8],
    still_wanted: impl FnOnce() -> bool,
) -> std::io::Result<bool> {
    let tmp = stage(path, |w| w.write_all(bytes)).map_err(|e| {
        std::io::Error::new(
            e.kind(),
            format!("{e}; the file needs {} bytes", bytes.len()),
        )
    })?;
    if !still_wanted() {
        let _ = std::fs::remove_file(&tmp);
        return Ok(false);
    }
    commit(&tmp, path).map(|_| true)
}

/// Counts the bytes that pass, for the messages of a failed write.
struct Counting<W: Write> {
    inner: W,
    bytes: u64,
}

impl<W: Write> Write for Counting<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

fn temporary_path(path: &Path) -> std::path::PathBuf {
    temporary_path_of(path, &host_name(), std::process::id())
}

/// The temporary name under which process `pid` on host `host` stages `path`
/// (`.NAME.tmpPID-HOST` next to it): what a writer killed before its rename leaves behind,
/// for the one who takes over its work to remove ([`crate::sweep::claim::try_claim`]). The
/// host is part of it because sweep workers on several hosts share one directory and a pid
/// is unique on one host only: a worker that takes over a task whose stale worker is still
/// writing must not stage its result in the same file.
pub fn temporary_path_of(path: &Path, host: &str, pid: u32) -> std::path::PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    // A host name is letters, digits, '-' and '.'; anything else would not make a file name.
    let host: String = host
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    dir.join(format!(".{name}.tmp{pid}-{host}"))
}

/// This host's name as the sweep claims and temporary files record it: `GRANCHAIN_HOST_NAME`
/// if set (for tests, which make a worker on this machine look like one on another host),
/// else the kernel's host name.
pub fn host_name() -> String {
    if let Some(h) = std::env::var("GRANCHAIN_HOST_NAME")
        .ok()
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty() && !h.contains(char::is_whitespace))
    {
        return h;
    }
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Write and sync the content of `path` to a temporary file next to it; returns the
/// temporary path, for [`commit`]. On failure nothing is left behind.
fn stage(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<std::path::PathBuf> {
    use std::io::Error;
    let tmp = temporary_path(path);
    let dir = tmp.parent().expect("a temporary path has a directory");
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::new(e.kind(), format!("creating {}: {e}", dir.display())))?;
    let file = std::fs::File::create(&tmp).map_err(|e| {
        Error::new(
            e.kind(),
            format!("creating the temporary file {}: {e}", tmp.display()),
        )
    })?;
    // The buffer sits above the counter, so the count is what reached the file system.
    let mut w = std::io::BufWriter::with_capacity(
        1 << 16,
        Counting {
            inner: file,
            bytes: 0,
        },
    );
    let result = fill(&mut w)
        .and_then(|_| w.flush())
        .map_err(|e| {
            Error::new(
                e.kind(),
                format!("{e} after writing {} bytes", w.get_ref().bytes),
            )
        })
        .and_then(|_| {
            let c = w.get_ref();
            c.inner
                .sync_all()
                .map_err(|e| Error::new(e.kind(), format!("{e} while syncing {} bytes", c.bytes)))
        });
    drop(w);
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    Ok(tmp)
}

/// Move a staged file to its final name (atomic on one file system), then sync the
/// directory so the new name survives a crash.
fn commit(tmp: &Path, path: &Path) -> std::io::Result<()> {
    if let Err(e) = std::fs::rename(tmp, path) {
        let _ = std::fs::remove_file(tmp);
        return Err(std::io::Error::new(
            e.kind(),
            format!("renaming {} to its final name: {e}", tmp.display()),
        ));
    }
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        // Some file systems cannot sync a directory; the rename has happened either way.
        let _ = std::fs::File::open(dir).and_then(|d| d.sync_all());
    }
    Ok(())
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

/// Write every result file of a run into `dir`; returns the names written. Every file is
/// staged (written and synced under a temporary name) before any is renamed, `summary.json`
/// last: a failure while writing (a full disk) leaves the directory exactly as it was, each
/// earlier result complete and old, and the error names the file.
pub fn write_run(
    dir: &Path,
    config: &Config,
    method: &'static MethodInfo,
    out: &RunOutput,
) -> std::io::Result<Vec<String>> {
    // Streamed into their files: at a million beads the texts would be hundreds of MB.
    let mut staged: Vec<(std::path::PathBuf, String)> = Vec::new();
    let named = |name: &str, e: std::io::Error| {
        std::io::Error::new(e.kind(), format!("{}: {e}", dir.join(name).display()))
    };
    let result = (|| -> std::io::Result<()> {
        let mut put = |name: &str,
                       fill: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>|
         -> std::io::Result<()> {
            let tmp = stage(&dir.join(name), fill).map_err(|e| named(name, e))?;
            staged.push((tmp, name.to_string()));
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
        })
    })();
    if let Err(e) = result {
        for (tmp, _) in &staged {
            let _ = std::fs::remove_file(tmp);
        }
        return Err(e);
    }
    let mut written = Vec::new();
    for (i, (tmp, name)) in staged.iter().enumerate() {
        if let Err(e) = commit(tmp, &dir.join(name)) {
            for (t, _) in &staged[i + 1..] {
                let _ = std::fs::remove_file(t);
            }
            return Err(named(name, e));
        }
        written.push(name.clone());
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::temporary_path_of;
    use std::path::Path;

    /// Two workers with the same pid on two hosts stage one result under two names, and a
    /// host name never leaves the directory.
    #[test]
    fn temporary_names_differ_by_host_and_stay_in_the_directory() {
        let p = Path::new("sweep/tasks/00001.json");
        let a = temporary_path_of(p, "node-a", 4242);
        let b = temporary_path_of(p, "node-b.cluster", 4242);
        assert_ne!(a, b);
        assert_eq!(a, Path::new("sweep/tasks/.00001.json.tmp4242-node-a"));
        let odd = temporary_path_of(p, "../x y", 1);
        assert_eq!(odd.parent(), p.parent());
        assert_eq!(odd.file_name().unwrap(), ".00001.json.tmp1-.._x_y");
    }
}
