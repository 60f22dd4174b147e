//! Checks made before a run starts: will it fit in memory, is its fixed step far above the
//! stability limit, will it end in a sensible number of steps, can its output directory be
//! written. Each returns a typed error that
//! says what to change; callers (the command line, sweep planning) decide how to report it.

use crate::config::Resolved;
use thiserror::Error;

/// Bytes a run holds per bead, with a margin of 2: the chain (mass, inverse mass, radius,
/// stiffness, rest overlap: 5 f64), two states (x, v, a: 6 f64), the peak observer and the
/// peak table written at the end, and the integrator's scratch (the diffsol methods hold
/// more, see [`check_memory`]). The test `million_beads_memory_is_linear` in
/// tests/cli_robustness.rs measures the peak resident memory per bead against this bound.
pub const BYTES_PER_BEAD: f64 = 400.0;

/// The most fixed steps a run takes without `--force`. A run of the paper's chain (400 beads,
/// dt = 1e-8 s) takes 1.5e6; 1e11 steps of even a 2-bead chain are hours of work, and a step
/// count above it is almost always a mistyped dt or stop.
pub const MAX_STEPS: f64 = 1e11;

/// The longest predicted wall time of a run without `--force`: one day, s.
pub const MAX_WALL_SECONDS: f64 = 86_400.0;

/// Particle-steps per second the predicted wall time assumes: above the fastest rate granchain
/// reaches (velocity Verlet with its active region, 2.2e9 on one core of the development
/// machine; the full chain 3.0e8), so a predicted day is at least a day.
pub const FASTEST_RATE: f64 = 1e10;

/// How long a run will be, estimated before it starts ([`estimate_length`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RunLength {
    /// Simulated time the run covers, s.
    pub duration: f64,
    /// Where the duration comes from, for messages (`stop.end_time`, or the pulse's
    /// expected arrival at the stop bead).
    pub from: String,
    /// Fixed steps (`duration / dt`); `None` for adaptive methods, which choose their steps.
    pub steps: Option<f64>,
    /// Beads of the chain.
    pub beads: usize,
}

impl RunLength {
    /// Particle-steps (`steps * beads`), 0 for adaptive methods.
    pub fn particle_steps(&self) -> f64 {
        self.steps.unwrap_or(0.0) * self.beads as f64
    }

    /// The least wall time the run can take, at [`FASTEST_RATE`], s.
    pub fn min_wall_seconds(&self) -> f64 {
        self.particle_steps() / FASTEST_RATE
    }

    /// Whether the run is above [`MAX_STEPS`] or [`MAX_WALL_SECONDS`].
    pub fn too_long(&self) -> bool {
        self.steps.is_some_and(|s| s.is_nan() || s > MAX_STEPS)
            || self.min_wall_seconds().is_nan()
            || self.min_wall_seconds() > MAX_WALL_SECONDS
    }
}

/// A wall time in the largest unit that keeps it above 1 (`3.2 h`, `1.5e289 days`).
pub fn human_seconds(s: f64) -> String {
    if !s.is_finite() {
        return format!("{s} s");
    }
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 2.0 * 86_400.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s < 1e6 * 86_400.0 {
        format!("{:.1} days", s / 86_400.0)
    } else {
        format!("{:.1e} days", s / 86_400.0)
    }
}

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
    /// A fixed step above the method's refusal limit,
    /// [`crate::stability::dt_refusal_limit_for`].
    #[error(
        "integrator.dt = {dt:?}: far above the stability limit of {method} on this chain (refused above 2 z/omega_max = {limit:.3e} s, \
         twice its linear stability interval z = {interval:.3} at omega_max = {omega_max:.4e} rad/s from the striker's collision); \
         use a smaller dt or an adaptive method, or pass --force to run anyway"
    )]
    Unstable {
        /// The requested step, s.
        dt: f64,
        /// The method.
        method: &'static str,
        /// Its linear stability interval `h omega` (2 for velocity Verlet).
        interval: f64,
        /// The refusal limit `2 interval / omega_max`, s.
        limit: f64,
        /// The highest angular frequency estimate, rad/s.
        omega_max: f64,
    },
    /// A fixed-step run of more than [`MAX_STEPS`] steps, or of more than
    /// [`MAX_WALL_SECONDS`] at [`FASTEST_RATE`].
    #[error(
        "integrator.dt = {dt:?}: the run would take about {steps:.2e} steps (t = {duration:.3e} s, {from}, divided by dt) \
         of {beads} beads, at least {wall} at {rate:.0e} particle-steps/s; refused above {max_steps:.0e} steps or a day; \
         use a larger dt, an adaptive method or an earlier stop, or pass --force to run anyway",
        rate = FASTEST_RATE,
        max_steps = MAX_STEPS
    )]
    TooLong {
        /// The requested step, s.
        dt: f64,
        /// The estimated number of steps.
        steps: f64,
        /// The simulated time, s.
        duration: f64,
        /// Where the simulated time comes from.
        from: String,
        /// Beads of the chain.
        beads: usize,
        /// The least wall time, as text.
        wall: String,
    },
}

impl PreflightError {
    /// The run-length refusal of a run whose estimate is `l` (`None` if it is within the
    /// limits).
    pub fn too_long(l: &RunLength, dt: f64) -> Option<PreflightError> {
        l.too_long().then(|| PreflightError::TooLong {
            dt,
            steps: l.steps.unwrap_or(f64::NAN),
            duration: l.duration,
            from: l.from.clone(),
            beads: l.beads,
            wall: human_seconds(l.min_wall_seconds()),
        })
    }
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

/// Refuse a fixed step far above the method's own stability limit ([`crate::stability`]):
/// twice its linear stability interval, so velocity Verlet at `4 / omega_max` and Yoshida's
/// eighth-order composition already at about `1.6 / omega_max`; adaptive methods choose their
/// own steps and are never refused.
pub fn check_stability(r: &Resolved) -> Result<(), PreflightError> {
    if r.method.info.adaptive {
        return Ok(());
    }
    let limit = crate::stability::dt_refusal_limit_for(r.method, &r.chain, &r.velocities);
    if r.settings.dt > limit {
        return Err(PreflightError::Unstable {
            dt: r.settings.dt,
            method: r.method.info.name,
            interval: crate::stability::stability_interval(&r.method.scheme).unwrap_or(2.0),
            limit,
            omega_max: crate::stability::omega_max(&r.chain, &r.velocities),
        });
    }
    Ok(())
}

/// Estimate how long a run is before it starts. The simulated time is `stop.end_time`, or,
/// when the run stops at a bead (the earlier of the two when both are set), the pulse's
/// expected arrival there: one bead per 1.19 T0 (the spacing of the peaks of Nesterenko's
/// solitary wave launched by a striker, docs/model.md), T0 = (m/k)^{2/5} v^{-1/5} of the
/// heaviest bead, the softest contact and the fastest initial speed. It is an estimate, not a
/// bound: long for chains whose pulse is faster (precompressed, lighter beads), a fraction of
/// a per cent short on the paper's alternating chain, which the refusal limits (orders of
/// magnitude above any real run) absorb. A fixed-step method takes `duration / dt` steps.
pub fn estimate_length(r: &Resolved) -> RunLength {
    let speed = r.velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let arrival = r.stop.peak_passed_bead.map(|k| {
        let m = r.chain.mass.iter().cloned().fold(0.0, f64::max);
        let kn = r
            .chain
            .stiffness
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let t0 = crate::theory::natural_time(m, kn, speed.max(1e-300));
        (
            crate::theory::nesterenko::discrete::PEAK_SPACING_T0 * t0 * (k as f64 + 1.0),
            k,
        )
    });
    let (duration, from) = match (r.stop.end_time, arrival) {
        (Some(t), Some((a, k))) if a < t => {
            (a, format!("the pulse's expected arrival at bead {}", k + 1))
        }
        (Some(t), _) => (t, "stop.end_time".to_string()),
        (None, Some((a, k))) => (a, format!("the pulse's expected arrival at bead {}", k + 1)),
        (None, None) => (0.0, "no stop".to_string()),
    };
    let steps = (!r.method.info.adaptive).then(|| (duration / r.settings.dt).ceil());
    RunLength {
        duration,
        from,
        steps,
        beads: r.chain.len(),
    }
}

/// Refuse a fixed-step run above [`MAX_STEPS`] steps or a predicted day ([`estimate_length`]);
/// adaptive methods are not estimated. Returns the estimate when the run is accepted.
pub fn check_length(r: &Resolved) -> Result<RunLength, PreflightError> {
    let l = estimate_length(r);
    match PreflightError::too_long(&l, r.settings.dt) {
        Some(e) => Err(e),
        None => Ok(l),
    }
}

/// Create `dir` if needed and check that a file can be made in it.
pub fn check_writable(dir: &std::path::Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".granchain-probe{}", std::process::id()));
    std::fs::File::create(&probe)?;
    std::fs::remove_file(&probe)
}
