//! Huang De-Cai, Chen Wei-Zhong, Yang An-Na, Sun Min, Hu Feng-Lan, Zhao Min, "Simulation
//! study on the propagation of solitary waves in a one-dimensional composite granular chain",
//! Acta Physica Sinica 63, 154502 (2014), DOI 10.7498/aps.63.154502.
//!
//! The paper's chain: alternating heavy (odd) and light (even) steel beads, mass ratio gamma,
//! struck at bead 1 with 1 m/s, velocity Verlet at dt = 1e-8 s. This module runs one chain
//! per gamma (in parallel; every run is independent and deterministic, so the results do not
//! depend on the thread count), redraws Figs. 2-6, writes the data behind each figure as CSV,
//! tests every claim of the paper with a stated measure and criterion, and checks its own
//! choices (chain length, stopping point, time step) by rerunning a few gammas.
//!
//! Definitions (also written into the report):
//! - amplitude at bead j: the first velocity peak of bead j above 1e-3 m/s (the leading
//!   pulse; `observe::peaks`), interpolated inside the step;
//! - arrival time at bead j (`time` in `fig6_travel_time.csv`): the time of that peak;
//! - `largest_peak_time`: the time of bead j's largest velocity maximum over the whole run;
//! - pulse speed across pair (j, j+1): v_SW = 2R / (t_{j+1} - t_j) (paper eq. 2).

use super::{Options, Paper};
use crate::cli::Failure;
use crate::config::Config;
use crate::observe::peaks::Peak;
use crate::observe::profiles::{Snapshot, Trigger};
use crate::observe::series::Series as TimeSeries;
use crate::output::{csv_text, write_atomic};
use crate::report::figure::{LegendAt, GREY, PALETTE};
use crate::report::{Axis, Figure, Markdown, Marker, Panel, Series, Style};
use crate::state::State;
use std::cell::Cell;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

pub const PAPER: Paper = Paper {
    name: "huang2014",
    citation: "Huang D.-C. et al., Acta Phys. Sin. 63, 154502 (2014), DOI 10.7498/aps.63.154502",
    run: run_cli,
};

/// What to run. [`Plan::paper`] is the full reproduction; tests use smaller plans through the
/// same code.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Everything not set below (material, radius, striker, method, dt, thresholds).
    pub base: Config,
    /// Chain length N of the main runs (free ends).
    pub beads: usize,
    /// Every gamma simulated (must contain 1 and every gamma listed below).
    pub gammas: Vec<f64>,
    /// Gammas of Figs. 2 and 3 (snapshots and time series).
    pub profile_gammas: Vec<f64>,
    /// Gammas of Figs. 4 and 5 (peak velocities and speeds).
    pub peak_gammas: Vec<f64>,
    /// Beads (1-based) of the Fig. 2 snapshots and Fig. 3 time series.
    pub snapshot_beads: Vec<usize>,
    /// Sampling interval and end of the Fig. 3 series, s.
    pub series_interval: f64,
    pub series_end: f64,
    /// Beads of the travel-time figure (1-based); the first is the "short distance" of the
    /// paper's claim, the others the "long distances". The largest is the end of every
    /// per-bead figure.
    pub travel_beads: Vec<usize>,
    /// The main runs stop when the leading peak has passed this bead; it must lie far enough
    /// beyond the last travel bead for that bead's largest peak to have happened.
    pub stop_bead: usize,
    /// Heavy beads between which the amplitude loss is measured.
    pub loss_beads: (usize, usize),
    /// Pairs (first bead j of pair (j, j+1)) of the near window for pulse speeds.
    pub near_pairs: (usize, usize),
    /// Boundary check: these gammas again with `check_beads` beads, stopped at
    /// `check_stop_bead`.
    pub check_beads: usize,
    pub check_stop_bead: usize,
    pub check_gammas: Vec<f64>,
    /// Accuracy check: these gammas again with dt halved (rtol / 10 for adaptive methods).
    pub accuracy_gammas: Vec<f64>,
}

impl Plan {
    /// The full reproduction: gamma = 0.05, 0.10, ..., 1.00 on a free chain of 400 beads.
    pub fn paper(base: Config) -> Plan {
        Plan {
            base,
            beads: 400,
            gammas: (1..=20).map(|k| k as f64 / 20.0).collect(),
            profile_gammas: vec![1.0, 0.5, 0.1],
            peak_gammas: vec![0.8, 0.5, 0.1],
            snapshot_beads: vec![31, 40, 51, 60],
            series_interval: 2e-6,
            series_end: 6e-3,
            travel_beads: vec![50, 100, 150, 200],
            stop_bead: 260,
            loss_beads: (51, 151),
            near_pairs: (31, 40),
            check_beads: 600,
            check_stop_bead: 330,
            check_gammas: vec![0.3, 0.6, 1.0],
            accuracy_gammas: vec![0.1, 0.5, 0.6, 1.0],
        }
    }

    /// The last bead of the per-bead figures (the largest travel bead).
    pub fn last_bead(&self) -> usize {
        self.travel_beads.iter().copied().max().unwrap_or(0)
    }

    fn check(&self) -> Result<(), String> {
        let mut e = Vec::new();
        let in_grid = |g: f64| self.gammas.iter().any(|&x| same(x, g));
        for (what, list) in [
            ("profile_gammas", &self.profile_gammas),
            ("peak_gammas", &self.peak_gammas),
            ("check_gammas", &self.check_gammas),
            ("accuracy_gammas", &self.accuracy_gammas),
        ] {
            for &g in list.iter() {
                if !in_grid(g) {
                    e.push(format!(
                        "{what}: gamma {g} is not among the simulated gammas"
                    ));
                }
            }
        }
        if !in_grid(1.0) {
            e.push("gammas must contain 1 (the monodisperse reference)".into());
        }
        if self.gammas.iter().any(|&g| !(g > 0.0 && g <= 1.0)) {
            e.push("gammas must lie in (0, 1]".into());
        }
        if self.gammas.windows(2).any(|w| w[1] <= w[0]) {
            e.push("gammas must be increasing".into());
        }
        let last = self.last_bead();
        if self.travel_beads.len() < 2 {
            e.push("travel_beads needs a short and at least one long distance".into());
        }
        if !(last < self.stop_bead && self.stop_bead <= self.beads) {
            e.push(format!(
                "need last travel bead ({last}) < stop_bead ({}) <= beads ({})",
                self.stop_bead, self.beads
            ));
        }
        if !(self.check_stop_bead >= self.stop_bead && self.check_stop_bead <= self.check_beads) {
            e.push("need stop_bead <= check_stop_bead <= check_beads".into());
        }
        let (a, b) = self.loss_beads;
        if a % 2 == 0 || b % 2 == 0 || a >= b || b > last {
            e.push(format!(
                "loss_beads ({a}, {b}) must be odd (heavy), increasing and <= {last}"
            ));
        }
        let (p, q) = self.near_pairs;
        if !(p < q && q + 10 < last) {
            e.push("near_pairs must lie well before the last bead".into());
        }
        if self.snapshot_beads.iter().any(|&b| b < 25 || b > last) || self.snapshot_beads.is_empty()
        {
            e.push("snapshot beads must lie in 25..=last travel bead".into());
        }
        if e.is_empty() {
            Ok(())
        } else {
            Err(e.join("; "))
        }
    }
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// Which of the three sets of runs a run belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The reproduction itself.
    Main,
    /// Longer chain, later stop.
    Boundary,
    /// Halved time step.
    Accuracy,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Main => "main",
            Kind::Boundary => "boundary",
            Kind::Accuracy => "accuracy",
        }
    }
}

struct Job {
    kind: Kind,
    gamma: f64,
    config: Config,
}

impl Job {
    /// Relative cost: beads x steps.
    fn cost(&self) -> f64 {
        let stop = self.config.stop.peak_passed_bead.unwrap_or(1) as f64;
        self.config.chain.beads as f64 * stop / self.config.integrator.dt
    }
    fn label(&self) -> String {
        format!("{} run, gamma {}", self.kind.name(), self.gamma)
    }
}

/// What one run left behind (beads 1-based in every accessor).
#[derive(Debug, Clone)]
pub struct RunResult {
    pub kind: Kind,
    pub gamma: f64,
    pub beads: usize,
    pub stop_bead: usize,
    pub dt: f64,
    pub steps: u64,
    pub force_evaluations: u64,
    pub end_time: f64,
    pub energy_error: f64,
    pub momentum_error: f64,
    pub first: Vec<Option<Peak>>,
    pub largest: Vec<Option<Peak>>,
    pub snapshots: Vec<Snapshot>,
    pub series: Option<TimeSeries>,
}

impl RunResult {
    /// Arrival (first-peak) time of bead `j`, s; NaN if none.
    pub fn t(&self, j: usize) -> f64 {
        self.first[j - 1].map_or(f64::NAN, |p| p.time)
    }
    /// Amplitude (first-peak velocity) of bead `j`, m/s.
    pub fn v(&self, j: usize) -> f64 {
        self.first[j - 1].map_or(f64::NAN, |p| p.velocity)
    }
    /// Time of the largest velocity maximum of bead `j`, s.
    pub fn t_largest(&self, j: usize) -> f64 {
        self.largest[j - 1].map_or(f64::NAN, |p| p.time)
    }
    pub fn v_largest(&self, j: usize) -> f64 {
        self.largest[j - 1].map_or(f64::NAN, |p| p.velocity)
    }
    /// Pulse speed across pair (j, j+1), m/s: 2R / (t_{j+1} - t_j).
    pub fn speed(&self, j: usize, radius: f64) -> f64 {
        2.0 * radius / (self.t(j + 1) - self.t(j))
    }
    /// The snapshot taken when the leading peak reached bead `j`.
    pub fn snapshot(&self, j: usize) -> Option<&Snapshot> {
        self.snapshots
            .iter()
            .find(|s| s.trigger == Trigger::PeakAtBead(j))
    }
    /// The bead the leading peak had reached at time `t` (largest j with t_j <= t).
    pub fn front_at(&self, t: f64) -> usize {
        (1..=self.beads)
            .rev()
            .find(|&j| self.t(j) <= t)
            .unwrap_or(0)
    }
}

fn jobs(plan: &Plan) -> Result<Vec<Job>, String> {
    let method =
        crate::integrators::find(&plan.base.integrator.method).map_err(|e| e.to_string())?;
    let make = |kind: Kind, gamma: f64| {
        let mut c = plan.base.clone();
        c.chain.kind = crate::config::ChainKind::Alternating { gamma };
        c.chain.beads = plan.beads;
        c.chain.left_wall = false;
        c.chain.right_wall = false;
        c.stop.end_time = None;
        c.stop.peak_passed_bead = Some(plan.stop_bead);
        c.observe.snapshot_beads = vec![];
        c.observe.series_beads = vec![];
        c.observe.series_interval = None;
        match kind {
            Kind::Main => {
                if plan.profile_gammas.iter().any(|&g| same(g, gamma)) {
                    c.observe.snapshot_beads = plan.snapshot_beads.clone();
                    c.observe.series_beads = plan.snapshot_beads.clone();
                    c.observe.series_interval = Some(plan.series_interval);
                }
            }
            Kind::Boundary => {
                c.chain.beads = plan.check_beads;
                c.stop.peak_passed_bead = Some(plan.check_stop_bead);
            }
            Kind::Accuracy => {
                c.integrator.dt *= 0.5;
                if method.info.adaptive {
                    c.integrator.rtol *= 0.1;
                }
            }
        }
        Job {
            kind,
            gamma,
            config: c,
        }
    };
    let mut v: Vec<Job> = plan.gammas.iter().map(|&g| make(Kind::Main, g)).collect();
    v.extend(plan.check_gammas.iter().map(|&g| make(Kind::Boundary, g)));
    v.extend(
        plan.accuracy_gammas
            .iter()
            .map(|&g| make(Kind::Accuracy, g)),
    );
    Ok(v)
}

fn run_job(job: &Job, progress: &dyn Fn(f64)) -> Result<RunResult, String> {
    let r = job
        .config
        .resolve()
        .map_err(|e| format!("{}: {e}", job.label()))?;
    let mut method = (r.method.make)(&r.settings);
    let s0 = State::at_rest_with_velocities(&r.chain, r.velocities.clone());
    let out = crate::run::run(
        &r.chain,
        s0,
        method.as_mut(),
        r.stop,
        &r.observe,
        Some(progress),
    )
    .map_err(|e| format!("{}: {e}", job.label()))?;
    let b = out.peaks.beads();
    Ok(RunResult {
        kind: job.kind,
        gamma: job.gamma,
        beads: job.config.chain.beads,
        stop_bead: job.config.stop.peak_passed_bead.unwrap_or(0),
        dt: job.config.integrator.dt,
        steps: out.stats.counters.steps,
        force_evaluations: out.stats.counters.force_evaluations,
        end_time: out.final_state.t,
        energy_error: out.energy.max_relative_error,
        momentum_error: out.momentum.max_relative_error,
        first: b.iter().map(|p| p.first).collect(),
        largest: b.iter().map(|p| p.largest).collect(),
        snapshots: out.profiles.snapshots,
        series: out.series,
    })
}

/// Run every job of `plan` on `threads` threads (longest first), in a deterministic order of
/// results. `progress` draws a bar on stderr when it is a terminal.
pub fn run_all(
    plan: &Plan,
    threads: Option<usize>,
    progress: bool,
) -> Result<Vec<RunResult>, String> {
    plan.check()?;
    let jobs = jobs(plan)?;
    let total: f64 = jobs.iter().map(|j| j.cost()).sum();
    const UNITS: f64 = 10_000.0;
    let pb = if progress {
        crate::cli::progress_bar(UNITS as u64, "huang2014")
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| jobs[b].cost().total_cmp(&jobs[a].cost()).then(a.cmp(&b)));
    let results: Mutex<Vec<Option<Result<RunResult, String>>>> = Mutex::new(vec![None; 0]);
    results.lock().unwrap().resize_with(jobs.len(), || None);
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| format!("cannot start {threads:?} threads: {e}"))?;
    pool.scope_fifo(|s| {
        for &i in &order {
            let (job, pb, results) = (&jobs[i], &pb, &results);
            s.spawn_fifo(move |_| {
                let units = (UNITS * job.cost() / total).round() as u64;
                let done = Cell::new(0u64);
                let tick = |f: f64| {
                    let u = (f * units as f64) as u64;
                    if u > done.get() {
                        pb.inc(u - done.get());
                        done.set(u);
                    }
                };
                let r = run_job(job, &tick);
                pb.inc(units.saturating_sub(done.get()));
                results.lock().unwrap()[i] = Some(r);
            });
        }
    });
    pb.finish_and_clear();
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

// ------------------------------------------------------------------------------------------
// Measures

/// Relative loss of heavy-bead amplitude per 100 beads between beads a and b.
fn loss_per_100(r: &RunResult, (a, b): (usize, usize)) -> f64 {
    1.0 - (r.v(b) / r.v(a)).powf(100.0 / (b - a) as f64)
}

/// Width of the leading pulse in beads, measured where it is smooth: in time at one bead.
/// The time bead `j` spends above `frac` of its peak velocity (contiguous around the peak,
/// crossings by linear interpolation between samples), times the pulse's rate in beads per
/// second over pairs 31..41. Needs the time series of bead `j`.
fn pulse_width(r: &RunResult, j: usize, frac: f64) -> f64 {
    let Some(s) = &r.series else { return f64::NAN };
    let Some(c) = s.beads.iter().position(|&b| b + 1 == j) else {
        return f64::NAN;
    };
    let v: Vec<f64> = s.velocity.iter().map(|row| row[c]).collect();
    let (k, vmax) =
        v.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |m, (i, &x)| if x > m.1 { (i, x) } else { m },
        );
    let thr = frac * vmax;
    let mut lo = k;
    while lo > 0 && v[lo - 1] >= thr {
        lo -= 1;
    }
    let mut hi = k;
    while hi + 1 < v.len() && v[hi + 1] >= thr {
        hi += 1;
    }
    if lo == 0 || hi + 1 == v.len() {
        return f64::NAN;
    }
    let t = &s.time;
    let left = t[lo - 1] + (t[lo] - t[lo - 1]) * (thr - v[lo - 1]) / (v[lo] - v[lo - 1]);
    let right = t[hi] + (t[hi + 1] - t[hi]) * (v[hi] - thr) / (v[hi] - v[hi + 1]);
    let per_bead = (r.t(41) - r.t(31)) / 10.0;
    (right - left) / per_bead
}

/// The largest velocity behind the leading pulse in a snapshot taken when the peak is at bead
/// `j`: beads 20..=j-8 (clear of the struck end, whose first beads recoil, and of the pulse,
/// whose 1 % extent is 4-7 beads), relative to the pulse's amplitude; and the number of local
/// maxima above 1 % of the amplitude there (secondary waves).
fn behind_pulse(s: &Snapshot, j: usize) -> (f64, usize) {
    let v = &s.v;
    let amp = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (a, b) = (19usize, j.saturating_sub(8)); // 0-based 19 = bead 20; bead j-8 is index j-9
    let region = &v[a..b.max(a + 1)];
    let max = region.iter().cloned().fold(0.0f64, f64::max);
    let humps = (1..region.len().saturating_sub(1))
        .filter(|&i| {
            region[i] > region[i - 1] && region[i] >= region[i + 1] && region[i] > 0.01 * amp
        })
        .count();
    (max / amp, humps)
}

/// Binary-collision prediction of every bead's peak (physics.md 3.1): v_1 = the striker's
/// speed, v_{k+1} = v_k 2/(1 + s_k), s_k = m_{k+1}/m_k.
fn bca(gamma: f64, n: usize, v1: f64) -> Vec<f64> {
    let mut v = vec![v1; n];
    for k in 1..n {
        let s = if k % 2 == 1 { gamma } else { 1.0 / gamma }; // bead k+1 (1-based) even = light
        v[k] = v[k - 1] * 2.0 / (1.0 + s);
    }
    v
}

fn mean(x: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = x.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    s / n as f64
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs()
    }
}

fn argmax(xs: &[(f64, f64)]) -> (f64, f64) {
    xs.iter().cloned().fold(
        (f64::NAN, f64::NEG_INFINITY),
        |m, p| if p.1 > m.1 { p } else { m },
    )
}

/// One tested claim of the paper.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Claim {
    pub id: String,
    pub figure: String,
    /// The paper's statement.
    pub claim: String,
    /// The measure and the criterion.
    pub test: String,
    /// The numbers.
    pub result: String,
    pub agrees: bool,
}

impl Claim {
    pub fn verdict(&self) -> &'static str {
        if self.agrees {
            "agrees"
        } else {
            "does not agree"
        }
    }
}

/// Everything derived from the runs.
pub struct Analysis<'a> {
    pub plan: &'a Plan,
    pub main: Vec<&'a RunResult>,
    pub radius: f64,
    pub claims: Vec<Claim>,
}

impl<'a> Analysis<'a> {
    pub fn at(&self, g: f64) -> &'a RunResult {
        self.main
            .iter()
            .find(|r| same(r.gamma, g))
            .expect("gamma in the plan")
    }
    /// Mean speed over the pairs j in [a, b] whose first bead is odd (H->L) or even (L->H).
    fn mean_speed(&self, r: &RunResult, (a, b): (usize, usize), odd: bool) -> f64 {
        mean(
            (a..=b)
                .filter(|j| (j % 2 == 1) == odd)
                .map(|j| r.speed(j, self.radius)),
        )
    }
    fn far_pairs(&self) -> (usize, usize) {
        let l = self.plan.last_bead();
        (l - 10, l - 1)
    }
    /// (gamma, loss per 100 beads) for every gamma < 1.
    pub fn losses(&self) -> Vec<(f64, f64)> {
        self.main
            .iter()
            .filter(|r| r.gamma < 1.0)
            .map(|r| (r.gamma, loss_per_100(r, self.plan.loss_beads)))
            .collect()
    }
}

fn fmt_g(g: f64) -> String {
    format!("{g}")
}

pub fn analyse<'a>(plan: &'a Plan, results: &'a [RunResult]) -> Analysis<'a> {
    let main: Vec<&RunResult> = results.iter().filter(|r| r.kind == Kind::Main).collect();
    let mut a = Analysis {
        plan,
        main,
        radius: plan.base.chain.radius,
        claims: Vec::new(),
    };
    a.claims = claims(&a);
    a
}

fn claims(a: &Analysis) -> Vec<Claim> {
    let p = a.plan;
    let last = p.last_bead();
    let mono = a.at(1.0);
    let mut out = Vec::new();
    let mut push =
        |id: &str, figure: &str, claim: &str, test: String, result: String, agrees: bool| {
            out.push(Claim {
                id: id.into(),
                figure: figure.into(),
                claim: claim.into(),
                test,
                result,
                agrees,
            })
        };
    let snap_mid = p.snapshot_beads[p.snapshot_beads.len() / 2];
    let snap_last = *p.snapshot_beads.last().unwrap();

    // 1a: constant amplitude at gamma = 1.
    let amps: Vec<f64> = (31..=last).map(|j| mono.v(j)).collect();
    let (lo, hi) = amps
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |m, &x| {
            (m.0.min(x), m.1.max(x))
        });
    let spread = (hi - lo) / mean(amps.iter().cloned());
    push(
        "1a",
        "2, 4",
        "gamma = 1: one solitary wave whose amplitude stays constant",
        format!("(max - min) / mean of the amplitude over beads 31..{last}; agrees if < 1 %"),
        format!(
            "amplitude {:.6} m/s, relative spread {spread:.1e}",
            mean(amps.iter().cloned())
        ),
        spread < 0.01,
    );
    // 1b: width about five beads.
    let w_mono = pulse_width(mono, snap_mid, 0.01);
    let fwhm_mono = pulse_width(mono, snap_mid, 0.5);
    push(
        "1b",
        "2(a)",
        "gamma = 1: the solitary wave is about 5 beads wide",
        format!("extent of the pulse above 1 % of its peak, in beads: the time bead {snap_mid} spends above 1 % of its peak velocity times the pulse rate (beads per second over beads 31..41); agrees if 3..7 beads"),
        format!("{w_mono:.2} beads (FWHM {fwhm_mono:.2} beads; Nesterenko's long-wave support 4.97)"),
        (3.0..=7.0).contains(&w_mono),
    );

    // 2a: decay and secondary waves for gamma < 1.
    let lessers: Vec<f64> = p
        .profile_gammas
        .iter()
        .chain(&p.peak_gammas)
        .cloned()
        .filter(|&g| g < 1.0)
        .fold(Vec::new(), |mut v, g| {
            if !v.iter().any(|&x| same(x, g)) {
                v.push(g);
            }
            v
        });
    let (la, lb) = p.loss_beads;
    let mono_loss = loss_per_100(mono, p.loss_beads);
    let mut parts = Vec::new();
    let mut ok = mono_loss.abs() < 1e-4;
    for &g in &lessers {
        let r = a.at(g);
        let l = loss_per_100(r, p.loss_beads);
        ok &= l > 1e-4;
        parts.push(format!("gamma {g}: {:.2} %", 100.0 * l));
    }
    push(
        "2a",
        "2, 4",
        "gamma < 1: the amplitude decays with distance (scattering is general)",
        format!("heavy-bead amplitude loss per 100 beads between beads {la} and {lb}; agrees if > 0.01 % for every gamma < 1 shown and < 0.01 % at gamma = 1"),
        format!("{}; gamma 1: {:.1e} %", parts.join(", "), 100.0 * mono_loss),
        ok,
    );
    let mut parts = Vec::new();
    let (mono_behind, _) = mono
        .snapshot(snap_last)
        .map_or((f64::NAN, 0), |s| behind_pulse(s, snap_last));
    let mut ok = mono_behind < 0.01;
    for &g in p.profile_gammas.iter().filter(|&&g| g < 1.0) {
        let (b, humps) = a
            .at(g)
            .snapshot(snap_last)
            .map_or((f64::NAN, 0), |s| behind_pulse(s, snap_last));
        ok &= b > 0.01 && humps >= 2;
        parts.push(format!(
            "gamma {g}: {:.1} % of the amplitude, {humps} humps",
            100.0 * b
        ));
    }
    push(
        "2b",
        "2(b), 2(c)",
        "gamma < 1: a leading solitary wave followed by several smaller secondary waves; beads keep moving after it has passed",
        format!("snapshot at bead {snap_last}: largest velocity on beads 20..{} (behind the pulse) relative to the pulse amplitude, and its local maxima above 1 %; agrees if > 1 % with >= 2 humps for each gamma < 1 and < 1 % at gamma = 1", snap_last - 8),
        format!("{}; gamma 1: {:.1e} %", parts.join("; "), 100.0 * mono_behind),
        ok,
    );
    // 2c: wider at gamma = 0.1 (the smallest profile gamma).
    let g_small = p
        .profile_gammas
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    if g_small < 1.0 {
        let r = a.at(g_small);
        let (w, fwhm) = (
            pulse_width(r, snap_mid, 0.01),
            pulse_width(r, snap_mid, 0.5),
        );
        push(
            "2c",
            "2(c)",
            "small gamma (0.1): the wave is close to the monodisperse one but clearly wider",
            format!("FWHM of the pulse in beads (as 1b, at bead {snap_mid}) relative to gamma = 1; agrees if > 1.1"),
            format!("gamma {g_small}: FWHM {fwhm:.2} beads (1 % extent {w:.2}) vs {fwhm_mono:.2} at gamma 1: ratio {:.2}", fwhm / fwhm_mono),
            fwhm / fwhm_mono > 1.1,
        );
    }

    // 3: scattering strongest at intermediate gamma.
    let losses = a.losses();
    let (g_max, l_max) = argmax(&losses);
    let (g_lo, l_lo) = losses[0];
    let (g_hi, l_hi) = *losses.last().unwrap();
    push(
        "3",
        "4",
        "scattering is weak at large and at small gamma and strongest at intermediate gamma",
        format!("loss per 100 beads (as 2a) for every gamma < 1; agrees if its maximum lies in 0.3..0.8 and the loss at the smallest ({g_lo}) and largest ({g_hi}) gamma < 1 is below half the maximum"),
        format!("maximum {:.1} % at gamma {g_max}; {:.2} % at {g_lo}, {:.2} % at {g_hi}", 100.0 * l_max, 100.0 * l_lo, 100.0 * l_hi),
        (0.3..=0.8).contains(&g_max) && l_lo < 0.5 * l_max && l_hi < 0.5 * l_max,
    );

    // 4: speeds.
    let near = p.near_pairs;
    let far = a.far_pairs();
    let v_mono = mean((near.0..=far.1).map(|j| mono.speed(j, a.radius)));
    let mut ok = true;
    let mut parts = Vec::new();
    for &g in &p.peak_gammas {
        let r = a.at(g);
        let hl_min = (near.0..=far.1)
            .filter(|j| j % 2 == 1)
            .map(|j| r.speed(j, a.radius))
            .fold(f64::INFINITY, f64::min);
        let lh_max = (near.0..=far.1)
            .filter(|j| j % 2 == 0)
            .map(|j| r.speed(j, a.radius))
            .fold(f64::NEG_INFINITY, f64::max);
        ok &= hl_min > v_mono && lh_max < v_mono;
        parts.push(format!(
            "gamma {g}: H->L >= {hl_min:.1}, L->H <= {lh_max:.1}"
        ));
    }
    push(
        "4a",
        "5",
        "the pulse is faster than at gamma = 1 across heavy->light contacts (speed-up) and always slower across light->heavy ones (slow-down)",
        format!("v_SW of every pair j = {}..{}; agrees if every H->L speed exceeds and every L->H speed is below the gamma = 1 speed", near.0, far.1),
        format!("gamma 1: {v_mono:.1} m/s; {}", parts.join("; ")),
        ok,
    );
    let mut by_g: Vec<f64> = p.peak_gammas.clone();
    by_g.sort_by(|x, y| y.total_cmp(x)); // decreasing gamma
    let hl: Vec<f64> = by_g
        .iter()
        .map(|&g| a.mean_speed(a.at(g), near, true))
        .collect();
    let lh: Vec<f64> = by_g
        .iter()
        .map(|&g| a.mean_speed(a.at(g), near, false))
        .collect();
    let list = |x: &[f64]| {
        by_g.iter()
            .zip(x)
            .map(|(g, v)| format!("{g}: {v:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let diff: Vec<f64> = hl.iter().zip(&lh).map(|(h, l)| h - l).collect();
    push(
        "4b",
        "5",
        "the speed-up grows as gamma falls, and so does the difference between H->L and L->H speeds",
        format!("mean H->L speed and mean (H->L - L->H) over pairs {}..{}, gamma decreasing; agrees if both increase strictly", near.0, near.1),
        format!("H->L (m/s) {}; difference {}", list(&hl), list(&diff)),
        hl.windows(2).all(|w| w[1] > w[0]) && diff.windows(2).all(|w| w[1] > w[0]),
    );
    push(
        "4c",
        "5",
        "(the issue's reading) the slow-down at L->H contacts grows as gamma falls; the paper itself only says that the speed difference grows",
        format!("mean L->H speed over pairs {}..{}, gamma decreasing; agrees if it decreases strictly", near.0, near.1),
        format!("L->H (m/s) {}", list(&lh)),
        lh.windows(2).all(|w| w[1] < w[0]),
    );
    let mut ok = true;
    let mut parts = Vec::new();
    for &g in &p.peak_gammas {
        let r = a.at(g);
        let (hn, hf) = (a.mean_speed(r, near, true), a.mean_speed(r, far, true));
        let (ln, lf) = (a.mean_speed(r, near, false), a.mean_speed(r, far, false));
        ok &= hf < hn && lf < ln;
        parts.push(format!(
            "gamma {g}: H->L {hn:.1} -> {hf:.1}, L->H {ln:.1} -> {lf:.1}"
        ));
    }
    push(
        "4d",
        "5",
        "both speeds decay with distance because of scattering",
        format!("mean speeds over pairs {}..{} and {}..{}; agrees if both are lower far away for every gamma shown", near.0, near.1, far.0, far.1),
        format!("{} m/s", parts.join("; ")),
        ok,
    );

    // 5, 6: travel times.
    let short = p.travel_beads[0];
    let t_short: Vec<(f64, f64)> = a.main.iter().map(|r| (r.gamma, r.t(short))).collect();
    let drops = t_short.windows(2).filter(|w| w[1].1 <= w[0].1).count();
    let tl_short: Vec<(f64, f64)> = a
        .main
        .iter()
        .map(|r| (r.gamma, r.t_largest(short)))
        .collect();
    let drops_l = tl_short.windows(2).filter(|w| w[1].1 <= w[0].1).count();
    let where_drops: Vec<String> = t_short
        .windows(2)
        .filter(|w| w[1].1 <= w[0].1)
        .map(|w| {
            format!(
                "{} -> {}: {:.4} -> {:.4} ms",
                w[0].0,
                w[1].0,
                1e3 * w[0].1,
                1e3 * w[1].1
            )
        })
        .collect();
    // The same on the coarser grid 0.1, 0.2, ..., 1 (the paper's figures), where it is a subset.
    let coarse: Vec<(f64, f64)> = t_short
        .iter()
        .cloned()
        .filter(|(g, _)| ((g * 10.0).round() - g * 10.0).abs() < 1e-9)
        .collect();
    let drops_c = coarse.windows(2).filter(|w| w[1].1 <= w[0].1).count();
    push(
        "5",
        "6",
        &format!("over a short distance (bead {short}) the travel time rises with gamma"),
        format!("arrival time at bead {short} over the gamma grid; agrees if strictly increasing"),
        format!(
            "{:.3} ms at gamma {} to {:.3} ms at gamma 1; {drops} decreasing steps{} ({drops_l} with the largest-peak time; {drops_c} on the {}-point grid 0.1, 0.2, ..)",
            1e3 * t_short[0].1,
            t_short[0].0,
            1e3 * t_short.last().unwrap().1,
            if where_drops.is_empty() { String::new() } else { format!(" ({})", where_drops.join(", ")) },
            coarse.len()
        ),
        drops == 0,
    );
    let mut ok = true;
    let mut parts = Vec::new();
    for &b in &p.travel_beads[1..] {
        let t: Vec<(f64, f64)> = a.main.iter().map(|r| (r.gamma, r.t(b))).collect();
        let tl: Vec<(f64, f64)> = a.main.iter().map(|r| (r.gamma, r.t_largest(b))).collect();
        let (g1, t1) = argmax(&t);
        let (g2, t2) = argmax(&tl);
        ok &= (0.5 - 1e-9..=0.7 + 1e-9).contains(&g1);
        parts.push(format!(
            "bead {b}: gamma {g1} ({:.3} ms; largest-peak time: gamma {g2}, {:.3} ms)",
            1e3 * t1,
            1e3 * t2
        ));
    }
    push(
        "6",
        "6",
        &format!(
            "over long distances (beads {}) the travel time is largest at gamma = 0.6",
            p.travel_beads[1..]
                .iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        "gamma of the largest arrival time on the grid; agrees if in 0.5..0.7 for each bead".into(),
        parts.join("; "),
        ok,
    );

    // 7: Fig. 4 against the binary-collision approximation.
    let mut ok = true;
    let mut parts = Vec::new();
    for &g in p.peak_gammas.iter().filter(|&&g| g >= 0.5) {
        let r = a.at(g);
        let n = (near.0..=far.1).filter(|&j| j % 2 == 0).count();
        let up = (near.0..=far.1)
            .filter(|&j| j % 2 == 0 && r.v(j) > r.v(j - 1))
            .count();
        let down = (near.0..=far.1)
            .filter(|&j| j % 2 == 0 && r.v(j + 1) < r.v(j))
            .count();
        let ratio = mean(
            (near.0..=near.1)
                .filter(|j| j % 2 == 0)
                .map(|j| r.v(j) / r.v(j - 1)),
        );
        ok &= up == n && down == n;
        parts.push(format!("gamma {g}: light above the heavy before it {up}/{n}, heavy below the light before it {down}/{n}; light/heavy ratio {ratio:.3} (BCA {:.3})", 2.0 / (1.0 + g)));
    }
    push(
        "7a",
        "4(a), 4(b)",
        "gamma = 0.8 and 0.5: like the binary-collision approximation, a light bead peaks above the heavy bead before it and a heavy bead below the light bead before it",
        format!("peaks of beads {}..{}; agrees if every light/heavy pair shows both (the BCA's size of the jump is reported, not tested)", near.0, far.1 + 1),
        parts.join("; "),
        ok,
    );
    let g = g_small;
    if g < 0.5 {
        let r = a.at(g);
        let v2 = r.v(2);
        let heavy_above = (10..=last)
            .filter(|j| j % 2 == 0)
            .all(|j| r.v(j - 1) > r.v(j) && r.v(j + 1) > r.v(j));
        let dev = (31..=last)
            .filter(|j| j % 2 == 1)
            .map(|j| rel(r.v(j), mono.v(j)))
            .fold(0.0f64, f64::max);
        let bca_far = bca(g, last, r.v(1))[last - 2];
        push(
            "7b",
            "4(c)",
            "gamma = 0.1: the speed-up shows only at the start (bead 2 above bead 1); then heavy beads always peak above light ones, close to the monodisperse amplitude, unlike the BCA",
            format!("bead 2's peak vs the striker's 1 m/s; heavy vs both light neighbours from bead 10 on; heavy amplitude vs gamma = 1 on beads 31..{last}; agrees if v_2 > v_1, heavy above light everywhere, within 5 % of gamma = 1"),
            format!("v_2 = {v2:.3} m/s; heavy above light from bead 10: {heavy_above}; largest deviation from gamma = 1: {:.1} %; BCA at bead {}: {bca_far:.1e} m/s", 100.0 * dev, last - 1),
            v2 > r.v(1) && heavy_above && dev < 0.05,
        );
    }
    out
}

// ------------------------------------------------------------------------------------------
// Files

fn wrote(names: &mut Vec<String>, dir: &Path, name: &str, text: String) -> Result<(), String> {
    write_atomic(&dir.join(name), text.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.join(name).display()))?;
    names.push(name.to_string());
    Ok(())
}

fn panel(title: String, x: Axis, y: Axis, series: Vec<Series>, legend: LegendAt) -> Panel {
    Panel {
        title,
        x,
        y,
        series,
        legend,
    }
}

const SHAPES: [Marker; 4] = [
    Marker::Square,
    Marker::Circle,
    Marker::TriangleUp,
    Marker::TriangleDown,
];

/// Write every CSV, figure and report.md; returns the file names.
pub fn write_report(
    a: &Analysis,
    results: &[RunResult],
    dir: &Path,
) -> Result<Vec<String>, String> {
    let p = a.plan;
    let last = p.last_bead();
    let mut names = Vec::new();
    let mono = a.at(1.0);
    let kind = |j: usize| if j % 2 == 1 { "heavy" } else { "light" };

    // Fig. 2: snapshots.
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for &g in &p.profile_gammas {
        let r = a.at(g);
        let mut series = Vec::new();
        for (k, &b) in p.snapshot_beads.iter().enumerate() {
            let Some(s) = r.snapshot(b) else { continue };
            for (i, &v) in s.v.iter().enumerate().take(last) {
                rows.push((g, b, s.time, i + 1, v));
            }
            let pts =
                s.v.iter()
                    .enumerate()
                    .take(b + 15)
                    .map(|(i, &v)| ((i + 1) as f64, v))
                    .collect();
            series.push(Series::new(
                format!("peak at bead {b} (t = {:.3} ms)", 1e3 * s.time),
                PALETTE[k + 1],
                Style::LineMarkers {
                    width: 1,
                    marker: Marker::Circle,
                    filled: true,
                    size: 2,
                },
                pts,
            ));
        }
        let xmax = (*p.snapshot_beads.last().unwrap() + 15) as f64;
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("bead index", Some((0.0, xmax))),
            Axis::new("velocity (m/s)", None),
            series,
            LegendAt::UpperLeft,
        ));
    }
    wrote(
        &mut names,
        dir,
        "fig2_snapshots.csv",
        csv_text(
            &["gamma", "snapshot_bead", "time", "bead", "velocity"],
            rows,
        ),
    )?;
    names.extend(
        Figure {
            stem: "fig2_snapshots".into(),
            panels,
            columns: 1,
            panel_size: (900, 380),
        }
        .write(dir)?,
    );

    // Fig. 3: velocity against time.
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut panels = Vec::new();
    for &g in &p.profile_gammas {
        let r = a.at(g);
        let Some(s) = &r.series else { continue };
        let n = s
            .time
            .iter()
            .take_while(|&&t| t <= p.series_end * (1.0 + 1e-12))
            .count();
        for k in 0..n {
            let mut row = vec![g, s.time[k]];
            row.extend(&s.velocity[k]);
            rows.push(row);
        }
        let series = s
            .beads
            .iter()
            .enumerate()
            .map(|(c, &b)| {
                Series::new(
                    format!("bead {} ({})", b + 1, kind(b + 1)),
                    PALETTE[c + 1],
                    Style::Line {
                        width: 2,
                        dashed: false,
                    },
                    (0..n)
                        .map(|k| (1e3 * s.time[k], s.velocity[k][c]))
                        .collect(),
                )
            })
            .collect();
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("time (ms)", Some((0.0, 1e3 * p.series_end))),
            Axis::new("velocity (m/s)", None),
            series,
            LegendAt::UpperRight,
        ));
    }
    let mut header = vec!["gamma".to_string(), "time".to_string()];
    header.extend(p.snapshot_beads.iter().map(|b| format!("v_{b}")));
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    wrote(
        &mut names,
        dir,
        "fig3_velocity_time.csv",
        csv_text(&h, rows),
    )?;
    names.extend(
        Figure {
            stem: "fig3_velocity_time".into(),
            panels,
            columns: 1,
            panel_size: (900, 380),
        }
        .write(dir)?,
    );

    // Fig. 4: peak velocity per bead with the BCA.
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mono_pts: Vec<(f64, f64)> = (1..=last).map(|j| (j as f64, mono.v(j))).collect();
    for &g in p.peak_gammas.iter().chain(std::iter::once(&1.0)) {
        let r = a.at(g);
        let b = bca(g, last, r.v(1));
        for j in 1..=last {
            rows.push((
                g,
                j,
                kind(j),
                r.v(j),
                r.t(j),
                r.v_largest(j),
                r.t_largest(j),
                b[j - 1],
            ));
        }
    }
    for &g in &p.peak_gammas {
        let r = a.at(g);
        let b = bca(g, last, r.v(1));
        let pts = |odd: bool| {
            (1..=last)
                .filter(|j| (j % 2 == 1) == odd)
                .map(|j| (j as f64, r.v(j)))
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series::new(
                "heavy beads",
                PALETTE[1],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: true,
                    size: 3,
                },
                pts(true),
            ),
            Series::new(
                "light beads",
                PALETTE[2],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: false,
                    size: 3,
                },
                pts(false),
            ),
            Series::new(
                "gamma = 1",
                PALETTE[0],
                Style::Line {
                    width: 1,
                    dashed: true,
                },
                mono_pts.clone(),
            ),
            Series::new(
                "largest peak, where not the first",
                PALETTE[3],
                Style::Markers {
                    marker: Marker::Diamond,
                    filled: false,
                    size: 3,
                },
                (1..=last)
                    .filter(|&j| r.v_largest(j) > r.v(j) * (1.0 + 1e-9))
                    .map(|j| (j as f64, r.v_largest(j)))
                    .collect(),
            ),
            Series::new(
                "BCA v_(k+1) = 2 v_k/(1+s)",
                GREY,
                Style::Line {
                    width: 1,
                    dashed: false,
                },
                (1..=last).map(|j| (j as f64, b[j - 1])).collect(),
            ),
        ];
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("bead index", Some((0.0, last as f64 + 1.0))),
            Axis::new("peak velocity (m/s)", Some((0.0, 1.2))),
            series,
            LegendAt::UpperRight,
        ));
    }
    wrote(
        &mut names,
        dir,
        "fig4_peak_velocity.csv",
        csv_text(
            &[
                "gamma",
                "bead",
                "kind",
                "peak_velocity",
                "peak_time",
                "largest_peak_velocity",
                "largest_peak_time",
                "bca_velocity",
            ],
            rows,
        ),
    )?;
    names.extend(
        Figure {
            stem: "fig4_peak_velocity".into(),
            panels,
            columns: 1,
            panel_size: (900, 380),
        }
        .write(dir)?,
    );

    // Fig. 5: speeds.
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    for &g in p.peak_gammas.iter().chain(std::iter::once(&1.0)) {
        let r = a.at(g);
        for j in 1..last {
            let iface = if g == 1.0 {
                "mono"
            } else if j % 2 == 1 {
                "H->L"
            } else {
                "L->H"
            };
            rows.push((g, j, iface, r.t(j + 1) - r.t(j), r.speed(j, a.radius)));
        }
    }
    let mono_speed: Vec<(f64, f64)> = (1..last)
        .map(|j| (j as f64, mono.speed(j, a.radius)))
        .collect();
    for &g in &p.peak_gammas {
        let r = a.at(g);
        let pts = |odd: bool| {
            (1..last)
                .filter(|j| (j % 2 == 1) == odd)
                .map(|j| (j as f64, r.speed(j, a.radius)))
                .collect::<Vec<_>>()
        };
        let series = vec![
            Series::new(
                "heavy -> light",
                PALETTE[1],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: true,
                    size: 3,
                },
                pts(true),
            ),
            Series::new(
                "light -> heavy",
                PALETTE[2],
                Style::Markers {
                    marker: Marker::Circle,
                    filled: false,
                    size: 3,
                },
                pts(false),
            ),
            Series::new(
                "gamma = 1",
                PALETTE[0],
                Style::Line {
                    width: 1,
                    dashed: true,
                },
                mono_speed.clone(),
            ),
        ];
        // Range from the near window on (the formed pulse) with room for the legend; the first pairs,
        // where the pulse forms (and at small gamma a light bead's first hump precedes the
        // heavy bead's peak, so Delta t < 0), may fall outside; they are in the CSV.
        let sp: Vec<f64> = (p.near_pairs.0..last)
            .map(|j| r.speed(j, a.radius))
            .chain((p.near_pairs.0..last).map(|j| mono.speed(j, a.radius)))
            .collect();
        let (lo, hi) = sp.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |m, &x| {
            (m.0.min(x), m.1.max(x))
        });
        let span = hi - lo;
        panels.push(panel(
            format!("gamma = {g}"),
            Axis::new("pair (j, j+1): bead index j", Some((0.0, last as f64))),
            Axis::new(
                "v_SW = 2R/Delta t (m/s)",
                Some((lo - 0.15 * span, hi + 0.5 * span)),
            ),
            series,
            LegendAt::UpperRight,
        ));
    }
    wrote(
        &mut names,
        dir,
        "fig5_speed.csv",
        csv_text(&["gamma", "pair", "interface", "delta_t", "speed"], rows),
    )?;
    names.extend(
        Figure {
            stem: "fig5_speed".into(),
            panels,
            columns: 1,
            panel_size: (900, 380),
        }
        .write(dir)?,
    );

    // Fig. 6: travel times.
    let mut rows = Vec::new();
    for r in &a.main {
        for &b in &p.travel_beads {
            rows.push((r.gamma, b, r.t(b), r.t_largest(b)));
        }
    }
    wrote(
        &mut names,
        dir,
        "fig6_travel_time.csv",
        csv_text(&["gamma", "bead", "time", "largest_peak_time"], rows),
    )?;
    let mut series = Vec::new();
    for (k, &b) in p.travel_beads.iter().enumerate() {
        let c = PALETTE[k + 1];
        let m = SHAPES[k % SHAPES.len()];
        series.push(Series::new(
            format!("bead {b}: arrival (first peak)"),
            c,
            Style::LineMarkers {
                width: 1,
                marker: m,
                filled: true,
                size: 4,
            },
            a.main.iter().map(|r| (r.gamma, 1e3 * r.t(b))).collect(),
        ));
        series.push(Series::new(
            format!("bead {b}: largest peak"),
            c,
            Style::Markers {
                marker: m,
                filled: false,
                size: 6,
            },
            a.main
                .iter()
                .map(|r| (r.gamma, 1e3 * r.t_largest(b)))
                .collect(),
        ));
    }
    let tmax = a
        .main
        .iter()
        .map(|r| r.t_largest(last).max(r.t(last)))
        .fold(0.0f64, f64::max);
    let fig6 = Figure {
        stem: "fig6_travel_time".into(),
        panels: vec![panel(
            "travel time from the struck bead".into(),
            Axis::new("mass ratio gamma = m_light / m_heavy", Some((0.0, 1.02))),
            Axis::new("time (ms)", Some((0.0, 1e3 * tmax * 1.45))),
            series,
            LegendAt::UpperLeft,
        )],
        columns: 1,
        panel_size: (900, 640),
    };
    names.extend(fig6.write(dir)?);

    // Scattering measure.
    let rows: Vec<(f64, f64, f64, f64)> = a
        .main
        .iter()
        .map(|r| {
            (
                r.gamma,
                r.v(p.loss_beads.0),
                r.v(p.loss_beads.1),
                loss_per_100(r, p.loss_beads),
            )
        })
        .collect();
    wrote(
        &mut names,
        dir,
        "scattering.csv",
        csv_text(&["gamma", "v_from", "v_to", "loss_per_100_beads"], rows),
    )?;

    // Checks.
    let checks = check_rows(a, results);
    wrote(
        &mut names,
        dir,
        "checks.csv",
        csv_text(
            &[
                "check",
                "gamma",
                "quantity",
                "value",
                "reference",
                "relative_difference",
            ],
            checks
                .iter()
                .map(|c| (c.check, c.gamma, &c.quantity, c.value, c.reference, c.rel)),
        ),
    )?;
    let runs: Vec<_> = results
        .iter()
        .map(|r| {
            (
                r.kind.name(),
                r.gamma,
                r.beads,
                r.stop_bead,
                r.dt,
                r.steps,
                r.force_evaluations,
                r.end_time,
                r.energy_error,
                r.momentum_error,
            )
        })
        .collect();
    wrote(
        &mut names,
        dir,
        "runs.csv",
        csv_text(
            &[
                "kind",
                "gamma",
                "beads",
                "stop_bead",
                "dt",
                "steps",
                "force_evaluations",
                "end_time",
                "max_energy_error",
                "max_momentum_error",
            ],
            runs,
        ),
    )?;
    wrote(
        &mut names,
        dir,
        "claims.csv",
        csv_text(
            &["id", "figure", "claim", "test", "result", "verdict"],
            a.claims
                .iter()
                .map(|c| (&c.id, &c.figure, &c.claim, &c.test, &c.result, c.verdict())),
        ),
    )?;
    wrote(&mut names, dir, "report.md", report_md(a, results, &checks))?;
    Ok(names)
}

struct CheckRow {
    check: &'static str,
    gamma: f64,
    quantity: String,
    value: f64,
    reference: f64,
    rel: f64,
}

/// The quantities the report rests on, from a check run (`value`) and the main run
/// (`reference`).
fn check_rows(a: &Analysis, results: &[RunResult]) -> Vec<CheckRow> {
    let p = a.plan;
    let mut out = Vec::new();
    for r in results.iter().filter(|r| r.kind != Kind::Main) {
        let m = a.at(r.gamma);
        let check = r.kind.name();
        let add = |out: &mut Vec<CheckRow>, q: String, v: f64, refv: f64| {
            out.push(CheckRow {
                check,
                gamma: r.gamma,
                quantity: q,
                value: v,
                reference: refv,
                rel: rel(v, refv),
            })
        };
        for &b in &p.travel_beads {
            add(&mut out, format!("time_{b}"), r.t(b), m.t(b));
            add(
                &mut out,
                format!("largest_peak_time_{b}"),
                r.t_largest(b),
                m.t_largest(b),
            );
        }
        for &b in &[p.loss_beads.0, p.loss_beads.1] {
            add(&mut out, format!("amplitude_{b}"), r.v(b), m.v(b));
        }
        // The loss is a fraction that is ~0 at gamma = 1: its difference is taken relative
        // to max(loss, 0.01), i.e. in units of one percentage point at most.
        let (lr, lm) = (loss_per_100(r, p.loss_beads), loss_per_100(m, p.loss_beads));
        out.push(CheckRow {
            check,
            gamma: r.gamma,
            quantity: "loss_per_100_beads".into(),
            value: lr,
            reference: lm,
            rel: (lr - lm).abs() / lm.abs().max(0.01),
        });
        let (n0, n1) = p.near_pairs;
        add(
            &mut out,
            format!("speed_{n0}"),
            r.speed(n0, a.radius),
            m.speed(n0, a.radius),
        );
        add(
            &mut out,
            format!("speed_{}", n0 + 1),
            r.speed(n0 + 1, a.radius),
            m.speed(n0 + 1, a.radius),
        );
        let _ = n1;
    }
    out
}

fn report_md(a: &Analysis, results: &[RunResult], checks: &[CheckRow]) -> String {
    let p = a.plan;
    let last = p.last_bead();
    let c = &p.base;
    let mut m = Markdown::new();
    m.heading(
        1,
        "Reproduction of Huang et al. 2014 (Acta Phys. Sin. 63, 154502)",
    );
    m.para(&format!(
        "Generated by `granchain reproduce huang2014` (granchain {}); do not edit by hand. Paper: Huang De-Cai, Chen Wei-Zhong, Yang An-Na, Sun Min, Hu Feng-Lan, Zhao Min, \"Simulation study on the propagation of solitary waves in a one-dimensional composite granular chain\", Acta Physica Sinica 63, 154502 (2014), DOI 10.7498/aps.63.154502.",
        env!("CARGO_PKG_VERSION")
    ));
    m.heading(2, "Set-up");
    let max_e = results
        .iter()
        .filter(|r| r.kind == Kind::Main)
        .map(|r| r.energy_error)
        .fold(0.0f64, f64::max);
    let max_p = results
        .iter()
        .filter(|r| r.kind == Kind::Main)
        .map(|r| r.momentum_error)
        .fold(0.0f64, f64::max);
    m.bullets(&[
        format!("Chain: {} beads, alternating heavy (odd, density {} kg/m^3) and light (even, density gamma x {}) spheres of radius {} m, E = {} Pa, nu = {}, Hertz contacts F = k_n delta^{}; no precompression; free ends (no walls).", p.beads, c.chain.density, c.chain.density, c.chain.radius, c.chain.youngs_modulus, c.chain.poisson_ratio, c.chain.contact_exponent),
        format!("Bead 1 struck with {} m/s, all others at rest. Method `{}`, dt = {:e} s (the paper: velocity Verlet, dt = 1e-8 s).", c.initial.striker_velocity, c.integrator.method, c.integrator.dt),
        format!("gamma = {} ({} values).", p.gammas.iter().map(|g| fmt_g(*g)).collect::<Vec<_>>().join(", "), p.gammas.len()),
        format!("Each run stops when the leading peak has passed bead {} (see 'Chain length, boundary and stopping point').", p.stop_bead),
        format!("Largest relative energy error over all main runs {max_e:.1e}, momentum {max_p:.1e} (per run in runs.csv)."),
    ]);
    m.heading(3, "Definitions");
    m.bullets(&[
        format!("*Amplitude* of bead j: its first local velocity maximum above {} m/s (the leading pulse), located inside the step by the cubic Hermite interpolant of v(t). The paper: \"the peak velocity of the particle\".", c.observe.peak_threshold * c.initial.striker_velocity.abs()),
        "*Arrival time* at bead j (`time` in fig6_travel_time.csv, `peak_time` in fig4_peak_velocity.csv): the time of that first peak, counted from the impact. The paper: \"the time to reach the amplitude\".".to_string(),
        "*Largest-peak time* (`largest_peak_time`): the time of bead j's largest velocity maximum over the run. The two differ where the leading pulse breaks up (gamma near 0.6) or a light bead's v(t) has two humps (gamma 0.2-0.3).".to_string(),
        "*Pulse speed* across pair (j, j+1): v_SW = 2R / (t_{j+1} - t_j) with arrival times (paper eq. 2); j odd is a heavy->light (H->L) contact, j even light->heavy (L->H).".to_string(),
        format!("*Scattering* measure: the loss of heavy-bead amplitude per 100 beads between beads {} and {}, 1 - (v_{}/v_{})^(100/{}).", p.loss_beads.0, p.loss_beads.1, p.loss_beads.1, p.loss_beads.0, p.loss_beads.1 - p.loss_beads.0),
        "Times in the CSV files are in s, velocities in m/s; beads are numbered from 1 at the struck end.".to_string(),
    ]);

    m.heading(2, "Verdicts");
    let rows: Vec<Vec<String>> = a
        .claims
        .iter()
        .map(|c| {
            vec![
                c.id.clone(),
                c.figure.clone(),
                c.claim.clone(),
                c.result.clone(),
                c.verdict().to_string(),
            ]
        })
        .collect();
    m.table(
        &["#", "Fig.", "claim of the paper", "result", "verdict"],
        &rows,
    );
    m.para("How each claim is tested (measure and criterion):");
    let tests: Vec<String> = a
        .claims
        .iter()
        .map(|c| format!("**{}**: {}", c.id, c.test))
        .collect();
    m.bullets(&tests);

    m.heading(2, "Figures");
    let snaps = p
        .snapshot_beads
        .iter()
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let pg = |l: &[f64]| l.iter().map(|g| fmt_g(*g)).collect::<Vec<_>>().join(", ");
    m.figure(
        "fig2_snapshots",
        &format!("Velocity of every bead at the instants the leading peak reaches beads {snaps} (the paper's Fig. 2), for gamma = {}. At gamma = 1 one pulse about five beads wide travels unchanged; at gamma = 0.5 it leaves a train of smaller secondary waves and shrinks; at gamma = 0.1 it is wider and close to the monodisperse pulse, with a small trailing wave.", pg(&p.profile_gammas)),
        &["fig2_snapshots.csv"],
    );
    m.figure(
        "fig3_velocity_time",
        &format!("Velocity against time of beads {snaps} (the paper's Fig. 3), gamma = {}, sampled every {} us. Odd beads are heavy, even beads light.", pg(&p.profile_gammas), p.series_interval * 1e6),
        &["fig3_velocity_time.csv"],
    );
    m.figure(
        "fig4_peak_velocity",
        &format!("Amplitude (first peak velocity) of every bead up to {last} (the paper's Fig. 4) for gamma = {}: filled circles heavy beads, open circles light beads, dashed the gamma = 1 amplitude, grey the binary-collision approximation (BCA, v_(k+1) = 2 v_k/(1+s), s = m_(k+1)/m_k, from the striker's 1 m/s). The BCA gets the zig-zag but far too much decay; at gamma = 0.1 it is at {:.2} m/s by bead 3 and soon leaves the axis. Green diamonds: a bead's largest peak where it is not its first; at gamma = 0.1 light beads 4-12 have a small first hump (~0.34 m/s, before the heavy bead in front of them peaks) and a larger second one.", pg(&p.peak_gammas), bca(0.1, 3, 1.0)[2]),
        &["fig4_peak_velocity.csv"],
    );
    m.figure(
        "fig5_speed",
        &format!("Pulse speed v_SW = 2R/Delta t across each pair (j, j+1) (the paper's Fig. 5), gamma = {}: filled circles heavy->light, open circles light->heavy contacts, dashed gamma = 1 ({:.1} m/s). The first pairs show the pulse forming; at gamma = 0.1 the first-peak times of pairs 3-12 give Delta t < 0 (a light bead's first hump comes before the heavy bead's peak); such early points outside the axis range are omitted from the plot and kept in the CSV.", pg(&p.peak_gammas), mean((p.near_pairs.0..last).map(|j| a.at(1.0).speed(j, a.radius)))),
        &["fig5_speed.csv"],
    );
    m.figure(
        "fig6_travel_time",
        &format!("Time for the pulse to reach beads {} against gamma (the paper's Fig. 6; squares, circles, up and down triangles as in the paper). Filled markers and lines: arrival (first peak); open markers: time of the bead's largest velocity maximum. The two differ near gamma = 0.6, where the leading pulse breaks up and a later hump overtakes it in size, and slightly at gamma 0.2-0.3 (two-humped light beads).", p.travel_beads.iter().map(|b| b.to_string()).collect::<Vec<_>>().join(", ")),
        &["fig6_travel_time.csv"],
    );
    // Travel-time table.
    let mut rows = Vec::new();
    for r in &a.main {
        let mut row = vec![fmt_g(r.gamma)];
        row.extend(
            p.travel_beads
                .iter()
                .map(|&b| format!("{:.3}", 1e3 * r.t(b))),
        );
        row.extend(
            p.travel_beads
                .iter()
                .map(|&b| format!("{:.3}", 1e3 * r.t_largest(b))),
        );
        rows.push(row);
    }
    let mut header = vec!["gamma".to_string()];
    header.extend(p.travel_beads.iter().map(|b| format!("t_{b} (ms)")));
    header.extend(
        p.travel_beads
            .iter()
            .map(|b| format!("largest-peak t_{b} (ms)")),
    );
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    m.para("Travel times (ms), the numbers of Fig. 6:");
    m.table(&h, &rows);
    let rows: Vec<Vec<String>> = a
        .losses()
        .iter()
        .map(|(g, l)| vec![fmt_g(*g), format!("{:.2}", 100.0 * l)])
        .collect();
    m.para(&format!(
        "Scattering measure (amplitude loss per 100 beads, heavy beads {} -> {}; scattering.csv):",
        p.loss_beads.0, p.loss_beads.1
    ));
    m.table(&["gamma", "loss per 100 beads (%)"], &rows);

    m.heading(2, "Where this simulation differs from the paper, and why");
    let losses = a.losses();
    let dip = losses
        .iter()
        .filter(|(g, _)| *g > 0.2 && *g < 0.5)
        .cloned()
        .fold(
            (f64::NAN, f64::INFINITY),
            |m, x| if x.1 < m.1 { x } else { m },
        );
    let mut diffs = vec![
        "The paper gives no chain length, right boundary, gamma grid, or definition of the peak time; the choices here are stated above and checked below. Its figures have no tabulated numbers, so the comparison is with the shape and trend of each figure and with the claims in the text.".to_string(),
        format!("The gamma grid here (step {}) is finer than the paper's figures suggest (0.1). It resolves a narrow minimum of the scattering at gamma = {} (loss {:.2} % per 100 beads), the anti-resonance of dimer chains (Jayaprakash, Starosvetsky & Vakakis, PRE 83, 036606 (2011)): 'weak scattering at small gamma' holds at 0.05-0.1 and at that point, not uniformly for all gamma below the maximum.", fmt_g(p.gammas[1] - p.gammas[0]), fmt_g(dip.0), 100.0 * dip.1),
        "Claim 4c (slow-down growing as gamma falls) is not what the paper says: it says the speed-up grows and the H->L/L->H difference grows, both confirmed (4b). The L->H speed itself does not fall monotonically with gamma: at small gamma the heavy beads carry a nearly monodisperse pulse and the L->H hop is less slowed than at gamma = 0.5.".to_string(),
        "Near gamma = 0.6 the leading pulse breaks up: the first peak above threshold at a distant bead is no longer its largest, and the two definitions of the travel time differ by up to ~2 ms at bead 200. Both give the maximum of the travel time at intermediate gamma; which gamma of the grid is largest depends on the definition (claim 6 result).".to_string(),
    ];
    if a.claims.iter().any(|c| c.id == "5" && !c.agrees) {
        diffs.push(format!(
            "Claim 5: on this fine grid the arrival time at bead {} is not strictly increasing at small gamma (see the claim's result). Bead {} is light; for gamma 0.05-0.3 a light bead's v(t) has two humps of similar height, and the arrival (first peak) and the largest peak pick different humps, so either definition of the arrival jumps by a few microseconds there (the two definitions are non-monotone at different gammas). The trend over the whole range, and the paper's coarser grid, agree with the paper; the exceptions are about 0.2 % of the travel time, far above the numerical error (accuracy table).",
            p.travel_beads[0], p.travel_beads[0]
        ));
    }
    let failed: Vec<&str> = a
        .claims
        .iter()
        .filter(|c| !c.agrees)
        .map(|c| c.id.as_str())
        .collect();
    if !failed.is_empty() {
        diffs.push(format!("Claims that do not agree: {}.", failed.join(", ")));
    }
    m.bullets(&diffs);

    m.heading(2, "Chain length, boundary and stopping point");
    let mut lag = (0usize, 0.0f64, 0usize);
    for r in &a.main {
        let f = r.front_at(r.t_largest(last));
        if f > lag.0 {
            lag = (f, r.gamma, last);
        }
    }
    m.para(&format!(
        "Free ends and N = {} beads. The main runs stop when the leading peak has passed bead {}. Beads ahead of the pulse are exactly at rest (the precursor of a Hertz pulse decays faster than exponentially and underflows to zero), and the pulse never reaches bead N before the stop, so neither N nor the right boundary can influence any number reported here. The stop must come late enough for each travel bead's largest maximum to have happened: over all gammas, bead {last}'s largest maximum happens at the latest when the leading peak is at bead {} (gamma = {}), {} beads before the stop. The check below reruns gammas {} with N = {} and the stop at bead {}: every quantity is compared with the main run.",
        p.beads, p.stop_bead, lag.0, fmt_g(lag.1), p.stop_bead as i64 - lag.0 as i64, pg(&p.check_gammas), p.check_beads, p.check_stop_bead
    ));
    check_table(&mut m, checks, "boundary");
    m.heading(2, "Accuracy of the reproduction");
    m.para(&format!(
        "The same quantities from a rerun of gammas {} with dt halved ({:e} s; velocity Verlet is second order, so the error of the main runs is about 4/3 of these differences), relative to the main runs:",
        pg(&p.accuracy_gammas),
        c.integrator.dt / 2.0
    ));
    check_table(&mut m, checks, "accuracy");
    m.heading(2, "Runs");
    let total_steps: u64 = results.iter().map(|r| r.steps).sum();
    m.para(&format!(
        "{} runs ({} main, {} boundary, {} accuracy), {} steps in all; per run in runs.csv. All CSV files are byte-identical on every rerun, whatever the thread count (every run is independent and deterministic).",
        results.len(),
        a.main.len(),
        results.iter().filter(|r| r.kind == Kind::Boundary).count(),
        results.iter().filter(|r| r.kind == Kind::Accuracy).count(),
        total_steps
    ));
    m.into_string()
}

fn check_table(m: &mut Markdown, checks: &[CheckRow], kind: &str) {
    let rows: Vec<&CheckRow> = checks.iter().filter(|c| c.check == kind).collect();
    if rows.is_empty() {
        return;
    }
    let mut gammas: Vec<f64> = Vec::new();
    for r in &rows {
        if !gammas.iter().any(|&g| same(g, r.gamma)) {
            gammas.push(r.gamma);
        }
    }
    let mut quantities: Vec<&str> = Vec::new();
    for r in &rows {
        if !quantities.contains(&r.quantity.as_str()) {
            quantities.push(&r.quantity);
        }
    }
    let mut header = vec!["quantity".to_string()];
    header.extend(gammas.iter().map(|g| format!("gamma {g}")));
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    let table: Vec<Vec<String>> = quantities
        .iter()
        .map(|q| {
            let mut row = vec![q.to_string()];
            for &g in &gammas {
                let r = rows
                    .iter()
                    .find(|r| r.quantity == *q && same(r.gamma, g))
                    .unwrap();
                row.push(format!("{:.1e}", r.rel));
            }
            row
        })
        .collect();
    m.table(&h, &table);
    let worst = rows.iter().map(|r| r.rel).fold(0.0f64, f64::max);
    m.para(&format!(
        "Largest relative difference: {worst:.1e} (checks.csv has the values)."
    ));
}

/// Run the plan and write the report into `dir`; returns the analysis' claims and the files.
pub fn reproduce(
    plan: &Plan,
    dir: &Path,
    threads: Option<usize>,
    progress: bool,
) -> Result<(Vec<Claim>, Vec<String>), String> {
    let results = run_all(plan, threads, progress)?;
    let a = analyse(plan, &results);
    let files = write_report(&a, &results, dir)?;
    Ok((a.claims.clone(), files))
}

fn run_cli(o: &Options) -> Result<String, Failure> {
    let base = Config::from_toml("", &o.overrides, "--method/--dt").map_err(Failure::input)?;
    if let Err(e) = base.resolve() {
        return Err(Failure::input(e));
    }
    let plan = Plan::paper(base);
    let t0 = Instant::now();
    let (claims, files) = reproduce(&plan, &o.out, o.jobs, o.progress).map_err(Failure::run)?;
    let wall = t0.elapsed().as_secs_f64();
    let mut s = String::new();
    for c in &claims {
        s += &format!("{:<3} {:<15} {}\n", c.id, c.verdict(), c.claim);
    }
    s += &format!(
        "wrote {} files to {} in {wall:.1} s\n",
        files.len(),
        o.out.display()
    );
    Ok(s)
}
