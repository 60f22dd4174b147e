//! Checks made before a run starts: will it fit in memory, is its fixed step far above the
//! stability limit, can its output directory be written. Each returns a typed error that
//! says what to change; callers (the command line, sweep planning) decide how to report it.

use crate::config::Resolved;
use thiserror::Error;

/// Bytes a run holds per bead, with a margin of 2: the chain (mass, inverse mass, radius,
/// stiffness, rest overlap: 5 f64), two states (x, v, a: 6 f64), the peak observer and the
/// peak table written at the end, and the integrator's scratch (the diffsol methods hold
/// more, see [`check_memory`]). The test `million_beads_memory_is_linear` in
/// tests/cli_robustness.rs measures the peak resident memory per bead against this bound.
pub const BYTES_PER_BEAD: f64 = 400.0;

/// A run refused before it started.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum PreflightError {
    /// The bead count alone needs more memory than is available (checked before the chain
    /// is built, so nothing is allocated for it).
    #[error(
        "chain.beads = {beads}: needs about {:.1} GB, more than the {:.1} GB of memory available",
        .needed_bytes / 1e9,
        .available_bytes / 1e9
    )]
    BeadsTooMany {
        /// The requested bead count.
        beads: usize,
        /// Estimated bytes the chain needs.
        needed_bytes: f64,
        /// Bytes of memory available now.
        available_bytes: f64,
    },
    /// Chain, states, scratch, snapshots and series together need more than is available.
    #[error(
        "the run needs about {:.1} GB (chain.beads = {beads}, snapshots and series), more than the {:.1} GB of memory available; use fewer beads, snapshots or series samples",
        .needed_bytes / 1e9,
        .available_bytes / 1e9
    )]
    OutOfMemory {
        /// Beads of the chain.
        beads: usize,
        /// Estimated bytes the run needs.
        needed_bytes: f64,
        /// Bytes of memory available now.
        available_bytes: f64,
    },
    /// A fixed step above the refusal limit of [`crate::stability::dt_refusal_limit`].
    #[error(
        "integrator.dt = {dt:?}: far above the stability limit of this chain (refused above 4/omega_max = {limit:.3e} s, \
         omega_max = {omega_max:.4e} rad/s from the striker's collision); use a smaller dt or an adaptive method, or pass --force to run anyway"
    )]
    Unstable {
        /// The requested step, s.
        dt: f64,
        /// The refusal limit `4 / omega_max`, s.
        limit: f64,
        /// The highest angular frequency estimate, rad/s.
        omega_max: f64,
    },
}

/// Refuse a bead count whose chain alone cannot fit in the memory available now (before the
/// chain is built). No check where the available memory cannot be read.
pub fn check_beads(beads: usize) -> Result<(), PreflightError> {
    let Some(avail) = mem_available() else {
        return Ok(());
    };
    let need = beads as f64 * BYTES_PER_BEAD;
    if need > avail {
        return Err(PreflightError::BeadsTooMany {
            beads,
            needed_bytes: need,
            available_bytes: avail,
        });
    }
    Ok(())
}

/// Refuse a run that cannot fit in the memory available now (`MemAvailable` of
/// /proc/meminfo; no check where it cannot be read): chain, states and scratch, plus series
/// samples and snapshots. A refusal is clearer than the allocator's abort halfway through.
pub fn check_memory(r: &Resolved) -> Result<(), PreflightError> {
    let n = r.chain.len() as f64;
    // The implicit diffsol methods keep a sparse Jacobian and its LU factors (~10 f64 per
    // unknown, 2N unknowns) and several solution vectors on top.
    let per_bead = if r.method.info.implicit {
        3.0 * BYTES_PER_BEAD
    } else {
        BYTES_PER_BEAD
    };
    let mut bytes = n * per_bead;
    bytes += (r.observe.snapshot_beads.len() + r.observe.snapshot_times.len()) as f64 * n * 16.0;
    if let Some(dt) = r.observe.series_interval {
        let t_max = r.stop.end_time.unwrap_or_else(|| {
            let speed = r.velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            crate::run::peak_time_limit(&r.chain, r.stop.peak_passed_bead.unwrap_or(0), speed)
        });
        bytes += (t_max / dt) * (r.observe.series_beads.len() as f64 + 1.0) * 8.0;
    }
    let Some(avail) = mem_available() else {
        return Ok(());
    };
    if bytes > avail {
        return Err(PreflightError::OutOfMemory {
            beads: r.chain.len(),
            needed_bytes: bytes,
            available_bytes: avail,
        });
    }
    Ok(())
}

/// Bytes of memory available now (`MemAvailable` of /proc/meminfo), if it can be read.
pub fn mem_available() -> Option<f64> {
    let t = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = t.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Refuse a fixed step far above the stability limit ([`crate::stability`]); adaptive
/// methods choose their own steps and are never refused.
pub fn check_stability(r: &Resolved) -> Result<(), PreflightError> {
    if r.method.info.adaptive {
        return Ok(());
    }
    let limit = crate::stability::dt_refusal_limit(&r.chain, &r.velocities);
    if r.settings.dt > limit {
        return Err(PreflightError::Unstable {
            dt: r.settings.dt,
            limit,
            omega_max: crate::stability::omega_max(&r.chain, &r.velocities),
        });
    }
    Ok(())
}

/// Create `dir` if needed and check that a file can be made in it.
pub fn check_writable(dir: &std::path::Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".granchain-probe{}", std::process::id()));
    std::fs::File::create(&probe)?;
    std::fs::remove_file(&probe)
}
