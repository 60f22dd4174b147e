//! The problem every study run solves (one chain, one initial state, one fixed end time), the
//! settings a method is run at, and one measured run.

use crate::chain::Chain;
use crate::error::RunError;
use crate::integrators::{Counters, MethodEntry, Settings, StepControl};
use crate::observe::invariants::Limits;
use crate::run::{self, Observe, Stop};
use crate::state::{PerBead, State};
use serde::Serialize;
use std::time::Instant;

/// One chain and what is measured on it. Every run of a study ends exactly at `end_time`, so
/// final states of different methods are comparable.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The chain.
    pub chain: Chain,
    /// Initial velocities, m/s.
    pub velocities: Vec<f64>,
    /// Beads (0-based) whose first-peak arrival time and peak velocity are measured.
    pub beads: Vec<usize>,
    /// Every run stops here, s.
    pub end_time: f64,
    /// Absolute peak threshold, m/s.
    pub peak_threshold: f64,
    /// Limits beyond which a run is stopped as unphysical.
    pub limits: Limits,
    /// First-step guess of adaptive methods, s.
    pub h0: f64,
}

impl Problem {
    /// Largest initial speed, m/s (the velocity scale of the state error).
    pub fn speed(&self) -> f64 {
        self.velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// Highest angular frequency estimate (`crate::stability`), rad/s.
    pub fn omega(&self) -> f64 {
        crate::stability::omega_max(&self.chain, &self.velocities)
    }
}

/// Whether `method` is refined by rtol: only when an error estimate held to rtol chooses its
/// steps ([`StepControl::Adaptive`]). Fixed-step methods and `rk4-contact` (steps of dt with
/// graded windows at the contact events it locates, [`StepControl::EventWindows`]; it ignores
/// rtol) are refined by dt. The `adaptive` flag says something else: that the step sequence
/// depends on the solution, so the work is measured, not counted from dt.
pub fn refined_by_rtol(method: &MethodEntry) -> bool {
    method.info.step_control == StepControl::Adaptive
}

/// What is refined: the step of a fixed-step method or the tolerance of an adaptive one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// Fixed step, s.
    Dt(f64),
    /// Relative tolerance (atol from [`Setting::atol`], default rtol times the striker's
    /// two-body maximum overlap).
    Rtol(f64),
}

impl Knob {
    /// The dt (s) or rtol.
    pub fn value(&self) -> f64 {
        match *self {
            Knob::Dt(x) | Knob::Rtol(x) => x,
        }
    }
    /// The same kind of knob at another value.
    pub fn with(&self, x: f64) -> Knob {
        match self {
            Knob::Dt(_) => Knob::Dt(x),
            Knob::Rtol(_) => Knob::Rtol(x),
        }
    }
    /// The setting as printed, e.g. `dt = 1.000e-7 s`.
    pub fn label(&self) -> String {
        match self {
            Knob::Dt(x) => format!("dt = {x:.3e} s"),
            Knob::Rtol(x) => format!("rtol = {x:.1e}"),
        }
    }
}

/// A method at one setting.
#[derive(Clone, Copy)]
pub struct Setting {
    /// The method.
    pub method: &'static MethodEntry,
    /// Its dt or rtol.
    pub knob: Knob,
    /// Absolute displacement tolerance, m (adaptive methods); `None`: the method's default.
    pub atol: Option<f64>,
}

impl Setting {
    /// The knob a method is refined by ([`refined_by_rtol`]): rtol for methods whose steps an
    /// error estimate chooses, dt for the others (fixed-step ones and `rk4-contact`).
    pub fn new(method: &'static MethodEntry, value: f64) -> Self {
        let knob = if refined_by_rtol(method) {
            Knob::Rtol(value)
        } else {
            Knob::Dt(value)
        };
        Setting {
            method,
            knob,
            atol: None,
        }
    }

    /// Name of the method.
    pub fn name(&self) -> &'static str {
        self.method.info.name
    }
}

/// What a run produced that the study compares.
#[derive(Debug, Clone, PartialEq)]
pub struct Observed {
    /// First-peak (arrival) time of each measured bead, s; NaN if it never arrived.
    pub arrival: Vec<f64>,
    /// First-peak velocity of each measured bead, m/s; NaN if none.
    pub peak: Vec<f64>,
    /// Final displacements at `end_time`, m.
    pub x: Vec<f64>,
    /// Final velocities at `end_time`, m/s.
    pub v: Vec<f64>,
    /// Largest relative energy error over the run.
    pub energy_error: f64,
}

/// One measured run.
#[derive(Debug, Clone)]
pub struct Measurement {
    /// Cost counters of the run.
    pub counters: Counters,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// CPU time of the thread that ran it ([`thread_cpu_seconds`]), s; the wall time where
    /// that is not available. Unlike wall time it does not grow when other processes share the
    /// cores.
    pub cpu_seconds: f64,
    /// What the run produced that the study compares.
    pub observed: Observed,
}

/// CPU time consumed by the calling thread so far, s (`clock_gettime` of
/// `CLOCK_THREAD_CPUTIME_ID`; `None` where there is no such clock).
///
/// Not `/proc/thread-self/schedstat`: for a thread that reads its own, the kernel reports the
/// run time accounted at the last scheduler tick or switch, so a run shorter than a few ticks
/// (4 ms at 250 Hz) measured 0, 4 or 8 ms. The clock adds the time since then.
#[cfg(unix)]
pub fn thread_cpu_seconds() -> Option<f64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the call writes only into it.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
}

/// CPU time consumed by the calling thread so far, s: not measured on this platform.
#[cfg(not(unix))]
pub fn thread_cpu_seconds() -> Option<f64> {
    None
}

/// Run `setting` on `problem` to `problem.end_time`.
pub fn measure(problem: &Problem, setting: &Setting) -> Result<Measurement, RunError> {
    let settings = match setting.knob {
        Knob::Dt(dt) => Settings {
            dt,
            rtol: 1e-8,
            atol: None,
        },
        Knob::Rtol(rtol) => Settings {
            dt: problem.h0,
            rtol,
            atol: setting.atol,
        },
    };
    let observe = Observe {
        peak_threshold: problem.peak_threshold,
        invariants_every: if setting.method.info.adaptive { 1 } else { 16 },
        invariants_interval: None,
        limits: problem.limits,
        ..Observe::default()
    };
    let stop = Stop {
        end_time: Some(problem.end_time),
        peak_passed_bead: None,
    };
    let mut method = (setting.method.make)(&settings);
    let initial = State::at_rest_with_velocities(&problem.chain, problem.velocities.clone());
    let cpu0 = thread_cpu_seconds();
    let wall = Instant::now();
    let out = run::run(
        &problem.chain,
        initial,
        method.as_mut(),
        stop,
        &observe,
        None,
    )?;
    let wall_seconds = wall.elapsed().as_secs_f64();
    let cpu_seconds = match (cpu0, thread_cpu_seconds()) {
        (Some(a), Some(b)) if b > a => b - a,
        _ => wall_seconds,
    };
    let observed = super::observables::observed(&out, &problem.beads);
    Ok(Measurement {
        counters: out.stats.counters,
        wall_seconds,
        cpu_seconds,
        observed,
    })
}

/// The first `n` beads of `chain` (same masses, radii, contacts and precompression; a right
/// wall is replaced by the external force that holds the precompression). Exact for a run
/// that stops before the pulse (and, with precompression, the linear precursor) reaches bead
/// `n`: beads ahead of the pulse are at rest and exert no force.
pub fn truncate(chain: &Chain, n: usize) -> Chain {
    let n = n.clamp(2, chain.len());
    if n == chain.len() {
        return chain.clone();
    }
    Chain {
        mass: chain.mass[..n].to_vec(),
        inv_mass: PerBead::from_slice(&chain.inv_mass[..n], chain.inv_mass.slot()),
        radius: chain.radius[..n].to_vec(),
        stiffness: PerBead::from_slice(&chain.stiffness[..n - 1], chain.stiffness.slot()),
        rest_overlap: PerBead::from_slice(&chain.rest_overlap[..n - 1], chain.rest_overlap.slot()),
        law: chain.law,
        precompression: chain.precompression,
        left_wall: chain.left_wall,
        right_wall: None,
        damping: chain.damping.as_ref().map(|d| crate::chain::law::Damping {
            coefficient: d.coefficient[..n - 1].to_vec(),
            ..d.clone()
        }),
    }
}

#[cfg(all(test, unix))]
mod tests {
    /// The clock resolves runs far shorter than a scheduler tick (4 ms at 250 Hz), where the
    /// schedstat counter it replaced advanced by 0 or by a whole tick, and it counts this
    /// thread alone. The bound on `dc` is what tells a thread clock from a process clock (the
    /// other tests' threads would count too, up to twice the wall time on two cores); it is not
    /// `dc <= dw`, because the thread clock (the scheduler's) and `Instant` (the monotonic
    /// clock) are read from different sources: on a KVM guest the thread clock ran 10 % ahead
    /// over a 0.2 ms spin in about one run in forty.
    #[test]
    fn thread_cpu_time_resolves_short_runs() {
        for _ in 0..20 {
            let c0 = super::thread_cpu_seconds().expect("a thread CPU clock on unix");
            let w0 = std::time::Instant::now();
            while w0.elapsed().as_secs_f64() < 2e-4 {
                std::hint::spin_loop();
            }
            let dc = super::thread_cpu_seconds().unwrap() - c0;
            let dw = w0.elapsed().as_secs_f64();
            assert!(
                dc > 0.0 && dc <= 1.25 * dw + 1e-5,
                "CPU {dc:.3e} s over a spin of {dw:.3e} s wall"
            );
        }
    }
}
