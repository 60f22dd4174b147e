//! Locating extrema and level crossings of an observable along one axis.
//!
//! A coarse grid brackets every candidate: an interior grid point higher (lower) than both
//! neighbours brackets a local maximum (minimum), a sign change of `f - level` between two
//! neighbours brackets a crossing. Each bracket is then refined by a derivative-free method
//! that needs no smoothness to stay inside its bracket, and takes parabolic (extrema) or
//! secant / inverse-quadratic (crossings) steps where the function is smooth enough to make them
//! pay: Brent's minimiser (golden section with parabolic steps) and Brent's root finder
//! (bisection with secant and inverse quadratic steps), both as in R. P. Brent, "Algorithms for
//! Minimization without Derivatives" (1973), written as state machines that ask for one point
//! at a time, so that every bracket's next point is evaluated in the same round.
//!
//! The evaluation is abstract ([`Evaluate`]): a round is a list of axis values, the answer one
//! value per target and point. The sweep driver ([`super::locate_run`]) makes every round an
//! ordinary sweep; the unit tests use closed-form functions. The rounds depend only on the
//! values returned, so a rerun that finds its rounds already evaluated asks for the same points
//! again and costs nothing.
//!
//! **Jumps.** An observable that is only piecewise continuous (the time of the largest peak,
//! when the largest peak switches from one hump to another) can have a "maximum" that is a
//! jump. A refined bracket is reported as a [`Kind::Jump`] when the secant slope across its
//! final bracket is more than [`Options::jump_slope_ratio`] times the largest secant slope of
//! the coarse intervals it started from: a continuous function's slope stays bounded as the
//! bracket shrinks (it goes to zero at a smooth extremum, to the one-sided slopes at a kink),
//! a jump's grows like one over the bracket width.
//!
//! **Uncertainty.** Two parts, both reported: the bracket (the located value is within it by
//! construction; the half-width or distance to the far end, see [`Located::bracket_uncertainty`]),
//! and the observable's numerical error, estimated by re-evaluating the final point at a finer
//! setting (half the time step) and carried to the axis through the local shape: at an extremum
//! the half-width of the parabola through the final three points over which it stays within
//! that error of its top, at a crossing the error over the bracket's secant slope.

use serde::{Deserialize, Serialize};

/// What to find along the axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Find {
    /// Every interior local maximum.
    Maxima,
    /// Every interior local minimum.
    Minima,
    /// Every crossing of this level.
    Level(f64),
}

impl Find {
    /// `max`, `min` or `level=VALUE`.
    pub fn label(&self) -> String {
        match self {
            Find::Maxima => "max".into(),
            Find::Minima => "min".into(),
            Find::Level(l) => format!("level={l:?}"),
        }
    }
}

/// One thing to locate: an observable (by index into the evaluation's values), what to find in
/// it and the tolerance on the axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// Name of the observable (a sweep column), for the report.
    pub observable: String,
    /// What to find.
    pub find: Find,
    /// Requested uncertainty on the axis from the bracket (absolute, > 0).
    pub tol: f64,
}

/// Options of [`locate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The coarse grid, increasing.
    pub grid: Vec<f64>,
    /// The targets; every evaluation returns one value per target, in this order.
    pub targets: Vec<Target>,
    /// Re-evaluate every located point at the finer setting (numerical error estimate).
    pub fine_check: bool,
    /// A final bracket whose secant slope exceeds this multiple of the coarse slope is a jump.
    pub jump_slope_ratio: f64,
    /// Refinement rounds at most (a safeguard; Brent's methods need about
    /// `log(width / tol) / log(1.618)` at worst).
    pub max_rounds: usize,
}

impl Options {
    /// The defaults for a grid and targets: fine check on, jump ratio 10, at most 200 rounds.
    pub fn new(grid: Vec<f64>, targets: Vec<Target>) -> Options {
        Options {
            grid,
            targets,
            fine_check: true,
            jump_slope_ratio: 10.0,
            max_rounds: 200,
        }
    }
}

/// The evaluation of a round: for each axis value, one value per target (NaN where the
/// observable does not exist). `fine` asks for the finer setting of the numerical-error check.
pub trait Evaluate {
    /// Why an evaluation could not be made.
    type Error;
    /// Evaluate every point of a round.
    fn evaluate(&mut self, points: &[f64], fine: bool) -> Result<Vec<Vec<f64>>, Self::Error>;
}

impl<E, F: FnMut(&[f64], bool) -> Result<Vec<Vec<f64>>, E>> Evaluate for F {
    type Error = E;
    fn evaluate(&mut self, points: &[f64], fine: bool) -> Result<Vec<Vec<f64>>, E> {
        self(points, fine)
    }
}

/// The spec's `[locate]` table: which axis, and what to find in which observables.
///
/// ```toml
/// [locate]
/// axis = "chain.gamma"          # default: the spec's only axis (its values are the coarse grid)
/// fine_check = true             # re-run each located point at half dt (and half rtol)
///
/// [[locate.target]]
/// observable = "arrival_time_200"   # a column of the spec's observables
/// find = "max"                      # "max", "min" or "level" (then `level = VALUE`)
/// tol = 1e-3                        # on the axis
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocateSection {
    /// The located axis (default: the only axis of the spec).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<String>,
    /// Re-run each located point at the finer setting (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fine_check: Option<bool>,
    /// The targets.
    #[serde(default)]
    pub target: Vec<TargetSpec>,
}

/// One `[[locate.target]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// An observable column of the spec.
    pub observable: String,
    /// `max`, `min` or `level`.
    pub find: String,
    /// The level, with `find = "level"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<f64>,
    /// Tolerance on the axis.
    pub tol: f64,
}

impl TargetSpec {
    /// The target, or what is wrong with it.
    pub fn target(&self) -> Result<Target, String> {
        let find = match (self.find.as_str(), self.level) {
            ("max", None) => Find::Maxima,
            ("min", None) => Find::Minima,
            ("level", Some(l)) => Find::Level(l),
            ("level", None) => {
                return Err(format!(
                    "{}: find = \"level\" needs `level = VALUE`",
                    self.observable
                ))
            }
            ("max" | "min", Some(_)) => {
                return Err(format!(
                    "{}: `level` is only for find = \"level\"",
                    self.observable
                ))
            }
            (f, _) => {
                return Err(format!(
                    "{}: find = \"{f}\": must be \"max\", \"min\" or \"level\"",
                    self.observable
                ))
            }
        };
        Ok(Target {
            observable: self.observable.clone(),
            find,
            tol: self.tol,
        })
    }
}

/// What a located point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A local maximum.
    Maximum,
    /// A local minimum.
    Minimum,
    /// A crossing of the level.
    Crossing,
    /// A discontinuity where a maximum, minimum or crossing was bracketed.
    Jump,
    /// The largest (smallest) value of the grid is at an end: no interior extremum there.
    Edge,
    /// The refinement did not reach the tolerance within `max_rounds`.
    Unconverged,
}

impl Kind {
    /// The snake-case name used in CSV files.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Maximum => "maximum",
            Kind::Minimum => "minimum",
            Kind::Crossing => "crossing",
            Kind::Jump => "jump",
            Kind::Edge => "edge",
            Kind::Unconverged => "unconverged",
        }
    }
}

/// One located point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Located {
    /// Index of the target.
    pub target: usize,
    /// What it is.
    pub kind: Kind,
    /// The located axis value: the best point of the final bracket.
    pub x: f64,
    /// Lower end of the final bracket.
    pub lo: f64,
    /// Upper end of the final bracket.
    pub hi: f64,
    /// The observable at `x`.
    pub value: f64,
    /// The observable at `lo`.
    pub value_lo: f64,
    /// The observable at `hi`.
    pub value_hi: f64,
    /// The coarse bracket it started from.
    pub coarse_lo: f64,
    /// The coarse bracket it started from.
    pub coarse_hi: f64,
    /// New evaluations the refinement made for this point (grid points not counted; a point
    /// another bracket asked for in the same or an earlier round counted once, for the first).
    pub evaluations: usize,
    /// Rounds the refinement took.
    pub rounds: usize,
    /// The observable at `x` at the finer setting (NaN without the fine check).
    pub value_fine: f64,
    /// Uncertainty on the axis from the bracket: the distance from `x` to the farther end.
    pub bracket_uncertainty: f64,
    /// Uncertainty on the axis from the observable's numerical error (`|value_fine - value|`
    /// carried to the axis); NaN where it cannot be carried (jumps, edges, no fine check).
    pub numerical_uncertainty: f64,
    /// Secant slope across the final bracket over the coarse slope (the jump test).
    pub slope_ratio: f64,
}

impl Located {
    /// The total uncertainty on the axis: bracket plus numerical part (a numerical part that
    /// could not be estimated counts as zero here; it is reported as NaN beside it).
    pub fn uncertainty(&self) -> f64 {
        self.bracket_uncertainty
            + if self.numerical_uncertainty.is_finite() {
                self.numerical_uncertainty
            } else {
                0.0
            }
    }
}

/// The result of [`locate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Every located point, by target then axis value.
    pub points: Vec<Located>,
    /// Evaluations of the coarse grid.
    pub grid_evaluations: usize,
    /// Evaluations of the refinement rounds (distinct points).
    pub refine_evaluations: usize,
    /// Evaluations of the fine check.
    pub fine_evaluations: usize,
    /// Rounds: the grid, the refinement rounds, the fine check.
    pub rounds: usize,
    /// The coarse grid's values, one row per grid point, one column per target.
    pub grid_values: Vec<Vec<f64>>,
}

/// Why [`locate`] could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LocateError<E> {
    /// A bad grid, tolerance or target.
    #[error("{0}")]
    Input(String),
    /// The evaluation failed.
    #[error("{0}")]
    Evaluate(E),
    /// The evaluation returned the wrong number of values.
    #[error("the evaluation returned {got} values for {want}")]
    Shape {
        /// Values wanted.
        want: usize,
        /// Values returned.
        got: usize,
    },
}

const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 - sqrt 5) / 2

/// Brent's minimiser of `g` on `[a, b]` from an interior point `x` with `g(x)` known.
#[derive(Debug, Clone)]
struct BrentMin {
    a: f64,
    b: f64,
    ga: f64,
    gb: f64,
    x: f64,
    w: f64,
    v: f64,
    gx: f64,
    gw: f64,
    gv: f64,
    d: f64,
    e: f64,
    /// Brent's `tol`, 1.5 times the axis tolerance (his stop is `max(x - a, b - x) <= 2 tol/3`).
    tol: f64,
    pending: Option<f64>,
}

impl BrentMin {
    fn new(a: f64, b: f64, ga: f64, gb: f64, x: f64, gx: f64, tol_axis: f64) -> BrentMin {
        BrentMin {
            a,
            b,
            ga,
            gb,
            x,
            w: x,
            v: x,
            gx,
            gw: gx,
            gv: gx,
            d: 0.0,
            e: 0.0,
            tol: 1.5 * tol_axis,
            pending: None,
        }
    }

    /// Brent's smallest step: `tol/3` (half the axis tolerance) plus a few ulps of `x`.
    fn tol1(&self) -> f64 {
        4.0 * f64::EPSILON * self.x.abs() + self.tol / 3.0
    }

    /// Brent's stop, `max(x - a, b - x) <= 2 tol1`, without the ulps: the bracket meets
    /// the axis tolerance exactly.
    fn converged(&self) -> bool {
        (self.x - self.a).max(self.b - self.x) <= self.tol / 1.5
    }

    /// The next point to evaluate, or `None` when converged.
    fn propose(&mut self) -> Option<f64> {
        if self.converged() {
            return None;
        }
        let (a, b, x, w, v) = (self.a, self.b, self.x, self.w, self.v);
        let xm = 0.5 * (a + b);
        let tol1 = self.tol1();
        let tol2 = 2.0 * tol1;
        let mut golden = true;
        if self.e.abs() > tol1 {
            let r = (x - w) * (self.gx - self.gv);
            let mut q = (x - v) * (self.gx - self.gw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = self.e;
            if !(p.abs() >= (0.5 * q * etemp).abs() || p <= q * (a - x) || p >= q * (b - x)) {
                // Parabolic step.
                self.e = self.d;
                self.d = p / q;
                let u = x + self.d;
                if u - a < tol2 || b - u < tol2 {
                    self.d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            self.e = if x >= xm { a - x } else { b - x };
            self.d = GOLDEN * self.e;
        }
        let u = if self.d.abs() >= tol1 {
            x + self.d
        } else {
            x + tol1.copysign(self.d)
        };
        self.pending = Some(u);
        Some(u)
    }

    fn tell(&mut self, gu: f64) {
        let u = self.pending.take().expect("a point was proposed");
        // A NaN is treated as +inf: never the best point, so the bracket shrinks away from it.
        let gu = if gu.is_nan() { f64::INFINITY } else { gu };
        if gu <= self.gx {
            if u >= self.x {
                self.a = self.x;
                self.ga = self.gx;
            } else {
                self.b = self.x;
                self.gb = self.gx;
            }
            self.v = self.w;
            self.gv = self.gw;
            self.w = self.x;
            self.gw = self.gx;
            self.x = u;
            self.gx = gu;
        } else {
            if u < self.x {
                self.a = u;
                self.ga = gu;
            } else {
                self.b = u;
                self.gb = gu;
            }
            if gu <= self.gw || self.w == self.x {
                self.v = self.w;
                self.gv = self.gw;
                self.w = u;
                self.gw = gu;
            } else if gu <= self.gv || self.v == self.x || self.v == self.w {
                self.v = u;
                self.gv = gu;
            }
        }
    }
}

/// Brent's root finder of `h = f - level` on a bracket with a sign change.
#[derive(Debug, Clone)]
struct BrentRoot {
    a: f64,
    b: f64,
    c: f64,
    ha: f64,
    hb: f64,
    hc: f64,
    d: f64,
    e: f64,
    /// Brent's `tol`: his stop is `|c - b| <= 2 (2 eps |b| + tol/2)`, about `tol`.
    tol: f64,
    pending: bool,
}

impl BrentRoot {
    fn new(a: f64, b: f64, ha: f64, hb: f64, tol_axis: f64) -> BrentRoot {
        let mut s = BrentRoot {
            a,
            b,
            c: a,
            ha,
            hb,
            hc: ha,
            d: b - a,
            e: b - a,
            tol: tol_axis,
            pending: false,
        };
        s.order();
        s
    }

    /// Keep `b` the best point (smallest |h|), `c` across the root from it.
    fn order(&mut self) {
        if self.hc.abs() < self.hb.abs() {
            self.a = self.b;
            self.b = self.c;
            self.c = self.a;
            self.ha = self.hb;
            self.hb = self.hc;
            self.hc = self.ha;
        }
    }

    fn tol1(&self) -> f64 {
        2.0 * f64::EPSILON * self.b.abs() + 0.5 * self.tol
    }

    /// Brent's stop, `|c - b| / 2 <= tol1`, without the ulps: the bracket meets the axis
    /// tolerance exactly.
    fn converged(&self) -> bool {
        (self.c - self.b).abs() <= self.tol || self.hb == 0.0
    }

    fn propose(&mut self) -> Option<f64> {
        if self.converged() {
            return None;
        }
        let tol1 = self.tol1();
        let xm = 0.5 * (self.c - self.b);
        if self.e.abs() >= tol1 && self.ha.abs() > self.hb.abs() {
            let s = self.hb / self.ha;
            let (mut p, mut q);
            if self.a == self.c {
                // Secant step.
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                // Inverse quadratic interpolation.
                let qq = self.ha / self.hc;
                let r = self.hb / self.hc;
                p = s * (2.0 * xm * qq * (qq - r) - (self.b - self.a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((self.e * q).abs()) {
                self.e = self.d;
                self.d = p / q;
            } else {
                self.d = xm;
                self.e = xm;
            }
        } else {
            self.d = xm;
            self.e = xm;
        }
        self.a = self.b;
        self.ha = self.hb;
        self.b += if self.d.abs() > tol1 {
            self.d
        } else {
            tol1.copysign(xm)
        };
        self.pending = true;
        Some(self.b)
    }

    fn tell(&mut self, hb: f64) {
        assert!(self.pending, "a point was proposed");
        self.pending = false;
        self.hb = hb;
        if (self.hb > 0.0) == (self.hc > 0.0) && self.hb != 0.0 {
            self.c = self.a;
            self.hc = self.ha;
            self.d = self.b - self.a;
            self.e = self.d;
        }
        self.order();
    }
}

#[derive(Debug, Clone)]
enum Refiner {
    Min(BrentMin),
    Root(BrentRoot),
}

#[derive(Debug, Clone)]
struct Bracket {
    target: usize,
    kind: Kind,
    coarse_lo: f64,
    coarse_hi: f64,
    coarse_slope: f64,
    /// +1 to minimise f, -1 to maximise it; for roots the level.
    sign: f64,
    level: f64,
    refiner: Refiner,
    evaluations: usize,
    rounds: usize,
    done: bool,
}

fn check_input<E>(o: &Options) -> Result<(), LocateError<E>> {
    let g = &o.grid;
    if g.len() < 3 {
        return Err(LocateError::Input(format!(
            "the coarse grid has {} point(s); locating needs at least 3",
            g.len()
        )));
    }
    if g.iter().any(|x| !x.is_finite()) || g.windows(2).any(|w| w[1] <= w[0]) {
        return Err(LocateError::Input(
            "the coarse grid must be finite and strictly increasing".into(),
        ));
    }
    if o.targets.is_empty() {
        return Err(LocateError::Input("nothing to locate: no target".into()));
    }
    for t in &o.targets {
        if !(t.tol > 0.0 && t.tol.is_finite()) {
            return Err(LocateError::Input(format!(
                "{}: tol = {:?}: must be a positive number",
                t.observable, t.tol
            )));
        }
        if let Find::Level(l) = t.find {
            if !l.is_finite() {
                return Err(LocateError::Input(format!(
                    "{}: level = {l:?}: must be finite",
                    t.observable
                )));
            }
        }
    }
    Ok(())
}

fn secant(x0: f64, f0: f64, x1: f64, f1: f64) -> f64 {
    ((f1 - f0) / (x1 - x0)).abs()
}

/// The brackets of the coarse grid, and the edge extrema.
fn brackets(o: &Options, values: &[Vec<f64>]) -> (Vec<Bracket>, Vec<Located>) {
    let g = &o.grid;
    let n = g.len();
    let mut out = Vec::new();
    let mut edges = Vec::new();
    for (t, target) in o.targets.iter().enumerate() {
        let f: Vec<f64> = values.iter().map(|v| v[t]).collect();
        match target.find {
            Find::Maxima | Find::Minima => {
                let sign = if target.find == Find::Minima {
                    1.0
                } else {
                    -1.0
                };
                let kind = if sign > 0.0 {
                    Kind::Minimum
                } else {
                    Kind::Maximum
                };
                let gv: Vec<f64> = f.iter().map(|y| sign * y).collect();
                for i in 1..n - 1 {
                    let (l, m, r) = (gv[i - 1], gv[i], gv[i + 1]);
                    if !(l.is_finite() && m.is_finite() && r.is_finite()) {
                        continue;
                    }
                    // Strictly below the left neighbour, not above the right one: a plateau of
                    // equal values gives one bracket, at its left end.
                    if m < l && m <= r {
                        let slope = secant(g[i - 1], f[i - 1], g[i], f[i]).max(secant(
                            g[i],
                            f[i],
                            g[i + 1],
                            f[i + 1],
                        ));
                        out.push(Bracket {
                            target: t,
                            kind,
                            coarse_lo: g[i - 1],
                            coarse_hi: g[i + 1],
                            coarse_slope: slope,
                            sign,
                            level: 0.0,
                            refiner: Refiner::Min(BrentMin::new(
                                g[i - 1],
                                g[i + 1],
                                l,
                                r,
                                g[i],
                                m,
                                target.tol,
                            )),
                            evaluations: 0,
                            rounds: 0,
                            done: false,
                        });
                    }
                }
                for (i, j) in [(0, 1), (n - 1, n - 2)] {
                    if gv[i].is_finite() && gv[j].is_finite() && gv[i] < gv[j] {
                        edges.push(Located {
                            target: t,
                            kind: Kind::Edge,
                            x: g[i],
                            lo: g[i.min(j)],
                            hi: g[i.max(j)],
                            value: f[i],
                            value_lo: f[i.min(j)],
                            value_hi: f[i.max(j)],
                            coarse_lo: g[i.min(j)],
                            coarse_hi: g[i.max(j)],
                            evaluations: 0,
                            rounds: 0,
                            value_fine: f64::NAN,
                            bracket_uncertainty: f64::NAN,
                            numerical_uncertainty: f64::NAN,
                            slope_ratio: f64::NAN,
                        });
                    }
                }
            }
            Find::Level(level) => {
                let h: Vec<f64> = f.iter().map(|y| y - level).collect();
                for i in 0..n - 1 {
                    let (h0, h1) = (h[i], h[i + 1]);
                    if !(h0.is_finite() && h1.is_finite()) {
                        continue;
                    }
                    // A grid point exactly on the level is a crossing there (counted once, with
                    // the interval on its right, or its left at the last point).
                    let crosses = (h0 < 0.0 && h1 > 0.0)
                        || (h0 > 0.0 && h1 < 0.0)
                        || h0 == 0.0
                        || (h1 == 0.0 && i + 1 == n - 1);
                    if !crosses || (h0 == 0.0 && i > 0 && h[i - 1] == 0.0) {
                        continue;
                    }
                    out.push(Bracket {
                        target: t,
                        kind: Kind::Crossing,
                        coarse_lo: g[i],
                        coarse_hi: g[i + 1],
                        coarse_slope: secant(g[i], f[i], g[i + 1], f[i + 1]),
                        sign: 1.0,
                        level,
                        refiner: Refiner::Root(BrentRoot::new(g[i], g[i + 1], h0, h1, target.tol)),
                        evaluations: 0,
                        rounds: 0,
                        done: false,
                    });
                }
            }
        }
    }
    (out, edges)
}

/// Locate every target's extrema or crossings: the grid, refinement rounds until every
/// bracket meets its tolerance, then (with [`Options::fine_check`]) one round at the finer
/// setting. Rounds evaluate distinct points only: a point asked for twice is evaluated once.
pub fn locate<V: Evaluate>(o: &Options, eval: &mut V) -> Result<Outcome, LocateError<V::Error>> {
    check_input(o)?;
    let nt = o.targets.len();
    let mut call = |pts: &[f64], fine: bool| -> Result<Vec<Vec<f64>>, LocateError<V::Error>> {
        let v = eval.evaluate(pts, fine).map_err(LocateError::Evaluate)?;
        if v.len() != pts.len() {
            return Err(LocateError::Shape {
                want: pts.len(),
                got: v.len(),
            });
        }
        if let Some(r) = v.iter().find(|r| r.len() != nt) {
            return Err(LocateError::Shape {
                want: nt,
                got: r.len(),
            });
        }
        Ok(v)
    };
    let grid_values = call(&o.grid, false)?;
    let mut known: std::collections::HashMap<u64, Vec<f64>> = o
        .grid
        .iter()
        .zip(&grid_values)
        .map(|(x, v)| (x.to_bits(), v.clone()))
        .collect();
    let (mut brackets, edges) = brackets(o, &grid_values);
    let mut refine_evaluations = 0;
    let mut rounds = 1;
    let mut refine_rounds = 0;
    loop {
        // Every active bracket's next point.
        let mut asks: Vec<(usize, f64)> = Vec::new();
        for (k, b) in brackets.iter_mut().enumerate() {
            if b.done {
                continue;
            }
            let next = match &mut b.refiner {
                Refiner::Min(m) => m.propose(),
                Refiner::Root(r) => r.propose(),
            };
            match next {
                Some(x) => asks.push((k, x)),
                None => b.done = true,
            }
        }
        if asks.is_empty() {
            break;
        }
        if refine_rounds == o.max_rounds {
            for b in brackets.iter_mut().filter(|b| !b.done) {
                b.kind = Kind::Unconverged;
                b.done = true;
                // Drop the pending point: the bracket stays as it was.
                match &mut b.refiner {
                    Refiner::Min(m) => m.pending = None,
                    Refiner::Root(r) => r.pending = false,
                }
            }
            break;
        }
        let mut new: Vec<f64> = Vec::new();
        for &(k, x) in &asks {
            if !known.contains_key(&x.to_bits()) && !new.iter().any(|y| y.to_bits() == x.to_bits())
            {
                new.push(x);
                brackets[k].evaluations += 1;
            }
        }
        if !new.is_empty() {
            let v = call(&new, false)?;
            refine_evaluations += new.len();
            rounds += 1;
            for (x, v) in new.iter().zip(v) {
                known.insert(x.to_bits(), v);
            }
        }
        refine_rounds += 1;
        for &(k, x) in &asks {
            let b = &mut brackets[k];
            let y = known[&x.to_bits()][b.target];
            b.rounds += 1;
            match &mut b.refiner {
                Refiner::Min(m) => m.tell(b.sign * y),
                Refiner::Root(r) => r.tell(y - b.level),
            }
        }
    }
    let mut points: Vec<Located> = brackets.iter().map(|b| finish(b, o)).collect();
    let mut fine_evaluations = 0;
    if o.fine_check {
        let mut xs: Vec<f64> = points
            .iter()
            .filter(|p| p.kind != Kind::Unconverged)
            .map(|p| p.x)
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| a.to_bits() == b.to_bits());
        if !xs.is_empty() {
            let v = call(&xs, true)?;
            fine_evaluations = xs.len();
            rounds += 1;
            for p in points.iter_mut().filter(|p| p.kind != Kind::Unconverged) {
                let i = xs
                    .iter()
                    .position(|x| x.to_bits() == p.x.to_bits())
                    .unwrap();
                p.value_fine = v[i][p.target];
                p.numerical_uncertainty = numerical(p);
            }
        }
    }
    points.extend(edges);
    points.sort_by(|a, b| a.target.cmp(&b.target).then(a.x.total_cmp(&b.x)));
    Ok(Outcome {
        points,
        grid_evaluations: o.grid.len(),
        refine_evaluations,
        fine_evaluations,
        rounds,
        grid_values,
    })
}

/// The located point of a finished bracket, with the jump test.
fn finish(b: &Bracket, o: &Options) -> Located {
    let (x, lo, hi, value, value_lo, value_hi) = match &b.refiner {
        Refiner::Min(m) => (m.x, m.a, m.b, b.sign * m.gx, b.sign * m.ga, b.sign * m.gb),
        Refiner::Root(r) => {
            let (lo, hi, hlo, hhi) = if r.b <= r.c {
                (r.b, r.c, r.hb, r.hc)
            } else {
                (r.c, r.b, r.hc, r.hb)
            };
            (r.b, lo, hi, r.hb + b.level, hlo + b.level, hhi + b.level)
        }
    };
    let slope = if x > lo && hi > x {
        secant(lo, value_lo, x, value).max(secant(x, value, hi, value_hi))
    } else {
        secant(lo, value_lo, hi, value_hi)
    };
    let slope_ratio = if b.coarse_slope > 0.0 {
        slope / b.coarse_slope
    } else if slope > 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
    // The steps a jump leaves must also be more than rounding of the observable.
    let step = (value - value_lo).abs().max((value_hi - value).abs());
    let rounding = 1e3 * f64::EPSILON * value.abs().max(value_lo.abs()).max(value_hi.abs());
    let kind = if b.kind != Kind::Unconverged && slope_ratio > o.jump_slope_ratio && step > rounding
    {
        Kind::Jump
    } else {
        b.kind
    };
    Located {
        target: b.target,
        kind,
        x,
        lo,
        hi,
        value,
        value_lo,
        value_hi,
        coarse_lo: b.coarse_lo,
        coarse_hi: b.coarse_hi,
        evaluations: b.evaluations,
        rounds: b.rounds,
        value_fine: f64::NAN,
        bracket_uncertainty: (x - lo).max(hi - x),
        numerical_uncertainty: f64::NAN,
        slope_ratio,
    }
}

/// The observable's numerical error carried to the axis (see the module docs).
fn numerical(p: &Located) -> f64 {
    let df = (p.value_fine - p.value).abs();
    if !df.is_finite() {
        return f64::NAN;
    }
    match p.kind {
        Kind::Maximum | Kind::Minimum => {
            if df == 0.0 {
                return 0.0;
            }
            // Second divided difference through (lo, x, hi): f ~ top - c/2 (x - x*)^2.
            let (x0, x1, x2) = (p.lo, p.x, p.hi);
            if !(x0 < x1 && x1 < x2) {
                return f64::NAN;
            }
            let d01 = (p.value - p.value_lo) / (x1 - x0);
            let d12 = (p.value_hi - p.value) / (x2 - x1);
            let c = 2.0 * ((d12 - d01) / (x2 - x0)).abs();
            if c > 0.0 {
                (2.0 * df / c).sqrt()
            } else {
                f64::INFINITY
            }
        }
        Kind::Crossing => {
            let s = secant(p.lo, p.value_lo, p.hi, p.value_hi);
            if s > 0.0 {
                df / s
            } else {
                f64::INFINITY
            }
        }
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// Locate with a closed-form function of the axis; returns the outcome and the number of
    /// evaluations the function saw (grid, refinement, fine check).
    fn run(f: impl Fn(f64) -> f64, grid: Vec<f64>, find: Find, tol: f64) -> (Outcome, usize) {
        let calls = Cell::new(0usize);
        let mut eval = |pts: &[f64], fine: bool| -> Result<Vec<Vec<f64>>, String> {
            calls.set(calls.get() + pts.len());
            // The "finer setting" perturbs the value by a known 1e-9: the numerical error.
            Ok(pts
                .iter()
                .map(|&x| vec![f(x) + if fine { 1e-9 } else { 0.0 }])
                .collect())
        };
        let o = Options::new(
            grid,
            vec![Target {
                observable: "f".into(),
                find,
                tol,
            }],
        );
        let out = locate(&o, &mut eval).unwrap();
        (out, calls.get())
    }

    fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// Golden section alone needs ceil(log(w / tol) / log(1/0.618)) evaluations to shrink a
    /// bracket of width w to tol; Brent never needs many more (its parabolic steps are
    /// accepted only when they shrink the bracket at least half as fast, plus one tol-sized
    /// step at the end), and on a smooth function far fewer.
    fn golden_count(width: f64, tol: f64) -> usize {
        ((width / tol).ln() / (1.0 / (1.0 - GOLDEN)).ln()).ceil() as usize
    }

    /// A smooth function with two interior maxima: both found to the tolerance, each true
    /// maximum inside its bracket, with fewer evaluations than golden section would need.
    #[test]
    fn smooth_maxima_are_found_fast() {
        // sin(2 pi x) on [0, 2.2): maxima at 0.25 and 1.25; x^3/100 moves them slightly:
        // f'(x) = 2 pi cos(2 pi x) + 3x^2/100 = 0 solved by Newton below.
        let f = |x: f64| (2.0 * std::f64::consts::PI * x).sin() + x.powi(3) / 100.0;
        let fp = |x: f64| {
            2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * x).cos() + 0.03 * x * x
        };
        let fpp = |x: f64| {
            -4.0 * std::f64::consts::PI.powi(2) * (2.0 * std::f64::consts::PI * x).sin() + 0.06 * x
        };
        let truth = |mut x: f64| {
            for _ in 0..50 {
                x -= fp(x) / fpp(x);
            }
            x
        };
        let tol = 1e-6;
        let (out, calls) = run(f, grid(0.0, 2.2, 12), Find::Maxima, tol);
        let max: Vec<&Located> = out
            .points
            .iter()
            .filter(|p| p.kind == Kind::Maximum)
            .collect();
        assert_eq!(max.len(), 2, "{:?}", out.points);
        for (p, guess) in max.iter().zip([0.25, 1.25]) {
            let t = truth(guess);
            assert!(p.lo <= t && t <= p.hi, "{t} outside [{}, {}]", p.lo, p.hi);
            assert!(p.bracket_uncertainty <= tol, "{p:?}");
            assert!((p.x - t).abs() <= tol);
            let width = p.coarse_hi - p.coarse_lo;
            // Parabolic steps on a smooth function: at most half of golden section's count.
            assert!(
                p.evaluations <= golden_count(width, tol) / 2,
                "{} evaluations, golden section {}",
                p.evaluations,
                golden_count(width, tol)
            );
            // Fine check: a 1e-9 error at a maximum of curvature 4 pi^2 moves it by at most
            // sqrt(2e-9 / 4 pi^2) = 7e-6 (the parabola estimate).
            let bound = (2.0e-9 / (4.0 * std::f64::consts::PI.powi(2))).sqrt();
            assert!(
                (p.numerical_uncertainty / bound - 1.0).abs() < 0.05,
                "{} vs {bound}",
                p.numerical_uncertainty
            );
        }
        // The right end (2.2 > 2.0 + 1/4 - ...) rises toward the next maximum: an edge.
        assert!(out
            .points
            .iter()
            .any(|p| p.kind == Kind::Edge && p.x == 2.2));
        assert_eq!(
            calls,
            out.grid_evaluations + out.refine_evaluations + out.fine_evaluations
        );
        assert_eq!(out.fine_evaluations, 2);
    }

    /// A kink (|x - x0| minimum, no derivative there): parabolic steps do not help; Brent falls
    /// back to golden section and still reaches the tolerance in about golden section's count.
    #[test]
    fn kinked_minimum_within_golden_section_count() {
        let x0 = 0.437_123_9;
        let f = |x: f64| 2.0 * (x - x0).abs() + 0.3 * x;
        let tol = 1e-7;
        let (out, _) = run(f, grid(0.0, 1.0, 11), Find::Minima, tol);
        assert_eq!(out.points.len(), 1, "{:?}", out.points);
        let p = &out.points[0];
        assert_eq!(p.kind, Kind::Minimum);
        assert!(
            p.lo <= x0 && x0 <= p.hi && p.bracket_uncertainty <= tol,
            "{p:?}"
        );
        let g = golden_count(p.coarse_hi - p.coarse_lo, tol);
        assert!(
            p.evaluations <= g + 6,
            "{} evaluations, golden section {g}",
            p.evaluations
        );
        // A kink is not a jump: its final secant slopes (1.7, 2.3) are those of the grid.
        assert!(p.slope_ratio < 2.0, "{}", p.slope_ratio);
    }

    /// A function that jumps down just after rising: the grid sees a "maximum", the
    /// refinement shrinks onto the jump, and it is reported as a jump, not an extremum.
    #[test]
    fn a_jump_is_reported_as_a_jump() {
        let xj = 0.6137;
        let f = |x: f64| if x < xj { x } else { x - 0.5 };
        let tol = 1e-5;
        let (out, _) = run(f, grid(0.0, 1.0, 11), Find::Maxima, tol);
        let interior: Vec<&Located> = out.points.iter().filter(|p| p.kind != Kind::Edge).collect();
        assert_eq!(interior.len(), 1, "{:?}", out.points);
        let p = interior[0];
        assert_eq!(p.kind, Kind::Jump, "{p:?}");
        assert!(
            p.lo <= xj && xj <= p.hi && p.hi - p.lo <= 2.0 * tol,
            "{p:?}"
        );
        // The step across the final bracket is the jump's 0.5.
        assert!((p.value - p.value_hi - 0.5).abs() < 1e-3, "{p:?}");
        // A jump is not an extremum: no axis error is carried from the observable.
        assert!(p.numerical_uncertainty.is_nan());
        // No parabola fits a jump: golden section's count, plus the final tol-sized steps.
        assert!(
            p.evaluations <= golden_count(0.2, tol) + 6,
            "{}",
            p.evaluations
        );
    }

    /// Crossings of a level: a smooth one (Brent's secant/inverse-quadratic steps) and one
    /// through a jump (reported as a jump), and one exactly on a grid point.
    #[test]
    fn crossings_smooth_and_through_a_jump() {
        // Rises smoothly through 0.5 at x = sqrt(0.5) on the left, jumps over it at 1.7.
        let f = |x: f64| {
            if x < 1.0 {
                x * x
            } else if x < 1.73 {
                1.0 - 0.5 * (x - 1.0)
            } else {
                0.0
            }
        };
        let tol = 1e-9;
        let (out, _) = run(f, grid(0.0, 2.0, 21), Find::Level(0.5), tol);
        assert_eq!(out.points.len(), 2, "{:?}", out.points);
        let smooth = &out.points[0];
        assert_eq!(smooth.kind, Kind::Crossing);
        let t = 0.5f64.sqrt();
        assert!(smooth.lo <= t && t <= smooth.hi, "{smooth:?}");
        assert!((smooth.x - t).abs() <= tol);
        // Bisection would need log2(0.1 / 1e-9) = 27; secant/inverse quadratic steps on x^2
        // converge superlinearly.
        assert!(smooth.evaluations <= 10, "{}", smooth.evaluations);
        // Numerical part: 1e-9 over the slope 2 sqrt(0.5).
        assert!((smooth.numerical_uncertainty * 2.0 * t / 1e-9 - 1.0).abs() < 1e-3);
        let jump = &out.points[1];
        assert_eq!(jump.kind, Kind::Jump, "{jump:?}");
        assert!(jump.lo <= 1.73 && 1.73 <= jump.hi);
        assert!(jump.evaluations <= 40, "{}", jump.evaluations);
    }

    /// Several targets share the grid and the rounds: each round evaluates distinct points,
    /// and the grid is evaluated once for all.
    #[test]
    fn targets_share_rounds() {
        let calls = Cell::new(0usize);
        let batches = Cell::new(0usize);
        let mut eval = |pts: &[f64], _fine: bool| -> Result<Vec<Vec<f64>>, String> {
            calls.set(calls.get() + pts.len());
            batches.set(batches.get() + 1);
            Ok(pts
                .iter()
                .map(|&x| vec![-(x - 0.3).powi(2), (x - 0.7).powi(2)])
                .collect())
        };
        let t = |find| Target {
            observable: "f".into(),
            find,
            tol: 1e-6,
        };
        let mut o = Options::new(grid(0.0, 1.0, 11), vec![t(Find::Maxima), t(Find::Minima)]);
        o.fine_check = false;
        let out = locate(&o, &mut eval).unwrap();
        let p: Vec<f64> = out
            .points
            .iter()
            .filter(|p| p.kind != Kind::Edge)
            .map(|p| p.x)
            .collect();
        assert!(
            (p[0] - 0.3).abs() < 1e-6 && (p[1] - 0.7).abs() < 1e-6,
            "{p:?}"
        );
        assert_eq!(calls.get(), 11 + out.refine_evaluations);
        assert_eq!(batches.get(), out.rounds);
        // Both brackets advance in the same rounds: rounds are at most the slower one's.
        let most = out.points.iter().map(|p| p.rounds).max().unwrap();
        assert!(out.rounds <= 1 + most, "{} rounds, {most}", out.rounds);
    }

    #[test]
    fn bad_input_is_named() {
        let mut eval =
            |pts: &[f64], _| -> Result<Vec<Vec<f64>>, String> { Ok(vec![vec![0.0]; pts.len()]) };
        let t = Target {
            observable: "f".into(),
            find: Find::Maxima,
            tol: 0.0,
        };
        let e = locate(&Options::new(grid(0.0, 1.0, 5), vec![t]), &mut eval).unwrap_err();
        assert!(e.to_string().contains("tol = 0.0"), "{e}");
        let t = Target {
            observable: "f".into(),
            find: Find::Maxima,
            tol: 1e-3,
        };
        let e = locate(&Options::new(vec![0.0, 1.0], vec![t]), &mut eval).unwrap_err();
        assert!(e.to_string().contains("at least 3"), "{e}");
    }
}
