"""granchain: a validated numerical-methods testbed for 1-D granular chains of Hertzian beads.

The Python API over the Rust library: the same code path as the ``granchain`` command line,
so the numbers are the command line's bit for bit. Units are SI throughout (m, s, kg, m/s,
J); beads and contacts are counted from 1, as in config files.

>>> import granchain
>>> cfg = granchain.Config.default()            # the paper chain (Huang et al. 2014)
>>> cfg.set("chain.beads", 60); cfg.set("stop.peak_passed_bead", 30)
>>> cfg.set("observe.series_beads", []); cfg.set("observe.snapshot_beads", [])
>>> r = granchain.run(cfg, dt=1e-7)
>>> r.peaks["time"][29] > 0                     # arrival of the pulse at bead 30, s
True

Main names: :func:`methods`, :class:`Config`, the chain builders in :mod:`granchain.chains`
(also :func:`uniform`, :func:`alternating`, ...), :func:`run` (a :class:`Result`),
:func:`advise`, :func:`study`, :func:`validate`, :func:`reproduce`, :func:`sweep`; errors in
:mod:`granchain.errors`.

Long calls release the GIL (other Python threads keep running), run the library's parallel
work outside it, and stop on Ctrl-C with ``KeyboardInterrupt`` within a fraction of a second,
writing nothing partial. The module never installs a signal handler of its own.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import Config
from .errors import ConfigError, GranchainError, IntegrationError
from . import chains
from .chains import alternating, explicit, tapered, two_segment, uniform

__version__: str = _native.__version__

__all__ = [
    "Config",
    "ConfigError",
    "GranchainError",
    "IntegrationError",
    "Result",
    "Peaks",
    "Series",
    "State",
    "SweepResult",
    "advise",
    "alternating",
    "chains",
    "explicit",
    "methods",
    "methods_table",
    "reproduce",
    "run",
    "study",
    "sweep",
    "sweep_collect",
    "sweep_plan",
    "tapered",
    "two_segment",
    "uniform",
    "validate",
]

PathLike = Union[str, "os.PathLike[str]"]
ProgressArg = Union[None, bool, Callable[[float], Any]]


def methods() -> List[Dict[str, Any]]:
    """Every integration method, in the order ``granchain methods`` lists them.

    Returns a list of dicts with the table's fields: ``name``, ``order`` (classical order on
    smooth problems), ``symplectic``, ``reversible``, ``adaptive``, ``implicit``,
    ``evals_per_step`` (force evaluations per step; ``None`` where it varies: adaptive and
    implicit methods), ``summary`` and ``citation``.
    """
    return _native.methods()


def methods_table() -> str:
    """The text ``granchain methods`` prints."""
    return _native.methods_table()


# ------------------------------------------------------------------------------------------
# Progress


class _TextProgress:
    """A one-line progress display on stderr (used when tqdm is not installed)."""

    def __init__(self, label: str) -> None:
        import sys

        self.label = label
        self.stream = sys.stderr
        self.last = -1

    def __call__(self, f: float) -> None:
        pct = int(f * 100)
        if pct != self.last:
            self.last = pct
            self.stream.write(f"\r{self.label}: {pct:3d}%")
            self.stream.flush()

    def close(self) -> None:
        if self.last >= 0:
            self.stream.write("\n")
            self.stream.flush()


class _TqdmProgress:
    """Progress through tqdm.auto: a bar in a terminal, a widget in Jupyter."""

    def __init__(self, label: str) -> None:
        from tqdm.auto import tqdm

        self.bar = tqdm(total=1000, desc=label, leave=False)
        self.n = 0

    def __call__(self, f: float) -> None:
        n = int(f * 1000)
        if n > self.n:
            self.bar.update(n - self.n)
            self.n = n

    def close(self) -> None:
        self.bar.close()


def _progress(arg: ProgressArg, label: str) -> Any:
    """``None``/``False``: no display; ``True``: tqdm (terminal or Jupyter) if installed, else
    a line on stderr; a callable: called with the fraction done (0..1) from the calling
    thread."""
    if arg is None or arg is False:
        return None
    if arg is True:
        try:
            return _TqdmProgress(label)
        except ImportError:
            return _TextProgress(label)
    if callable(arg):
        return arg
    raise TypeError(f"progress must be None, a bool or a callable(fraction), not {type(arg).__name__}")


def _call(fn: Callable[..., Any], progress: ProgressArg, label: str, *args: Any, **kw: Any) -> Any:
    p = _progress(progress, label)
    try:
        return fn(*args, progress=p, **kw)
    finally:
        if progress is True:
            p.close()


# ------------------------------------------------------------------------------------------
# Results of a run


class Peaks:
    """The peak table of a run: one entry per bead, as numpy arrays (float64 unless said).

    Columns (``peaks["time"]``, ``peaks.time``): ``bead`` (int64, from 1), ``time`` and
    ``velocity`` (the first peak above the threshold: the pulse's arrival, s and m/s),
    ``max_time`` and ``max_velocity`` (the largest peak), ``onset_time`` (when the velocity
    first rose through the threshold, s). NaN where a bead had no such peak. The same
    numbers as ``peaks.csv``.
    """

    COLUMNS = ("bead", "time", "velocity", "max_time", "max_velocity", "onset_time")

    def __init__(self, columns: Dict[str, np.ndarray]) -> None:
        self._c = columns

    def __getitem__(self, name: str) -> np.ndarray:
        return self._c[name]

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__["_c"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.COLUMNS)

    def __len__(self) -> int:
        return len(self._c["bead"])

    def keys(self) -> List[str]:
        return list(self.COLUMNS)

    def items(self):  # type: ignore[no-untyped-def]
        return [(k, self._c[k]) for k in self.COLUMNS]

    def to_pandas(self) -> Any:
        """A pandas DataFrame indexed by bead (needs pandas)."""
        import pandas as pd

        return pd.DataFrame({k: self._c[k] for k in self.COLUMNS}).set_index("bead")

    def __repr__(self) -> str:
        return f"Peaks({len(self)} beads: {', '.join(self.COLUMNS)})"


class Series:
    """Velocity time series of the beads of ``observe.series_beads``.

    ``t``: sample times, shape (n,), s; ``v``: velocities, shape (n, k), m/s, column j for
    ``beads[j]`` (from 1); ``column(bead)`` is one bead's series.
    """

    def __init__(self, beads: np.ndarray, t: np.ndarray, v: np.ndarray) -> None:
        self.beads = beads
        self.t = t
        self.v = v

    def column(self, bead: int) -> np.ndarray:
        """The velocity series of ``bead`` (from 1), m/s."""
        hits = np.nonzero(self.beads == bead)[0]
        if len(hits) == 0:
            raise KeyError(f"bead {bead} is not in the series (series beads: {self.beads.tolist()})")
        return self.v[:, hits[0]]

    def to_pandas(self) -> Any:
        """A pandas DataFrame indexed by time, one column ``v_BEAD`` per bead (as series.csv)."""
        import pandas as pd

        return pd.DataFrame(self.v, index=pd.Index(self.t, name="time"), columns=[f"v_{b}" for b in self.beads])

    def __repr__(self) -> str:
        return f"Series({len(self.t)} samples of beads {self.beads.tolist()})"


class State:
    """The state of the chain at the end of the run: ``t`` (s), ``x`` displacements (m),
    ``v`` velocities (m/s), ``a`` accelerations (m/s^2), each of shape (N,)."""

    def __init__(self, t: float, x: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        self.t, self.x, self.v, self.a = t, x, v, a

    def __repr__(self) -> str:
        return f"State(t={self.t!r} s, {len(self.x)} beads)"


class Result:
    """A finished run. Parts are read from the library once, on first use; the large arrays
    (peaks, final state) are handed to numpy without a copy.

    Attributes:
        peaks: :class:`Peaks`, one row per bead (``peaks.csv``).
        series: :class:`Series` or None (``series.csv``).
        snapshots: list of dicts ``{trigger, bead, time, x, v}`` (``snapshots.csv``).
        contacts: list of dicts ``{contact, closings, releases, max_overlap,
            max_overlap_time}`` (``contacts.json``).
        final_state: :class:`State` at the end.
        stats: dict: steps, rejected_steps, force_evaluations, jacobian_evaluations,
            lu_factorisations, wall_seconds, particle_steps_per_second.
        energy, momentum: dicts ``{initial, final, max_relative_error}`` (J; kg m/s).
        summary: the dict of ``summary.json``.
        config: the :class:`Config` that ran (method overrides applied).
        method: the method's registry entry (as in :func:`methods`).
        stop_reason: ``"end_time"`` or ``"peak_passed_bead"``; end_time: s.
    """

    def __init__(self, native: Any) -> None:
        self._n = native
        self._cache: Dict[str, Any] = {}

    def _get(self, name: str, make: Callable[[], Any]) -> Any:
        if name not in self._cache:
            self._cache[name] = make()
        return self._cache[name]

    @property
    def peaks(self) -> Peaks:
        return self._get("peaks", lambda: Peaks(self._n.peaks()))

    @property
    def series(self) -> Optional[Series]:
        def make() -> Optional[Series]:
            s = self._n.series()
            return None if s is None else Series(*s)

        return self._get("series", make)

    @property
    def snapshots(self) -> List[Dict[str, Any]]:
        return self._get("snapshots", self._n.snapshots)

    @property
    def contacts(self) -> List[Dict[str, Any]]:
        return self._get("contacts", self._n.contacts)

    @property
    def final_state(self) -> State:
        return self._get("final_state", lambda: State(*self._n.take_final_state()))

    @property
    def stats(self) -> Dict[str, Any]:
        return self._get("stats", self._n.stats)

    @property
    def energy(self) -> Dict[str, float]:
        return self._get("energy", self._n.energy)

    @property
    def momentum(self) -> Dict[str, float]:
        return self._get("momentum", self._n.momentum)

    @property
    def stop_reason(self) -> str:
        return self._get("stop_reason", self._n.stop_reason)

    @property
    def end_time(self) -> float:
        return self._n.end_time()

    @property
    def config(self) -> Config:
        return self._get("config", self._n.config)

    @property
    def method(self) -> Dict[str, Any]:
        return self._get("method", self._n.method)

    @property
    def summary(self) -> Dict[str, Any]:
        """The dict of ``summary.json`` (built on each access: for a long chain it holds one
        entry per bead)."""
        return json.loads(self._n.summary_json())

    def save(self, dir: PathLike, overwrite: bool = False) -> List[str]:
        """Write the files ``granchain run --out DIR`` writes (peaks.csv, series.csv,
        snapshots.csv, contacts.json, config.toml, summary.json last), each atomically.
        A directory holding earlier results is refused unless ``overwrite``. Returns the
        names written."""
        return self._n.save(os.fspath(dir), overwrite)

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"Result(method {self.config['integrator.method']}, stopped: {self.stop_reason} at t = "
            f"{self.end_time:.6e} s, {s['steps']} steps, {s['force_evaluations']} force evaluations)"
        )


def run(
    config: Config,
    method: Optional[str] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: ProgressArg = None,
    force: bool = False,
) -> Result:
    """Run one chain, as ``granchain run CONFIG [--method M] [--dt DT] [--rtol R] [--atol A]``.

    Args:
        config: the run (:class:`Config`; not modified).
        method: integration method (see :func:`methods`); overrides ``integrator.method``.
        dt: time step, s (fixed-step methods; the first guess of adaptive ones).
        rtol: relative tolerance of adaptive methods (dimensionless).
        atol: absolute tolerance on displacements of adaptive methods, m.
        progress: ``True`` for a progress bar (tqdm in a terminal or Jupyter, else a line on
            stderr), or a callable receiving the fraction done (0..1).
        force: run even when a fixed dt is far above the stability limit ``4/omega_max``
            (as ``--force``).

    Returns:
        a :class:`Result`.

    Raises:
        ConfigError: bad input (the command line's message, every problem listed); an
            unknown method names the closest one.
        IntegrationError: a blow-up or failed run, with ``.time``, ``.bead``, ``.quantity``.
        KeyboardInterrupt: Ctrl-C; nothing was written.

    The GIL is released during the run.
    """
    n = _call(_native.run, progress, "run", config, method, dt, rtol, atol, force=force)
    return Result(n)


# ------------------------------------------------------------------------------------------
# Suites, studies, reproductions, sweeps


def advise(
    config: Config,
    tol: float,
    observable: str = "arrival",
    budget: Optional[float] = None,
    methods: Optional[Sequence[str]] = None,
    reference: str = "rk4",
    pilot_max_evals: float = 3e5,
    progress: ProgressArg = None,
) -> Dict[str, Any]:
    """The cheapest method and dt or rtol meeting ``tol``, from short pilot runs, as
    ``granchain advise CONFIG --tol TOL --observable O --json`` (the same dict).

    Args:
        tol: relative error allowed in the observable.
        observable: ``"arrival"`` (first-peak times of the stop bead), ``"peak"`` (their
            velocities), ``"state"`` (final state) or ``"energy"`` (largest relative energy
            error).
        budget: CPU seconds available for the full run.
        methods: methods to consider (default all).
        reference: method of the pilots' reference.
        pilot_max_evals: most force evaluations of one pilot run.
    """
    return _call(
        _native.advise, progress, "advise", config, tol, observable, budget,
        None if methods is None else list(methods), reference, pilot_max_evals,
    )


def study(config: Config, out: Optional[PathLike] = None, progress: ProgressArg = None, **options: Any) -> Dict[str, Any]:
    """The work-precision study of ``granchain study CONFIG``: every method over dt or rtol
    against a converged reference.

    Returns a dict: ``rows`` (one per run: method, setting, errors, cost), ``reference``,
    ``winners`` (cheapest method per accuracy target), ``markdown`` (the report),
    ``seconds``, and ``written`` (files, when ``out`` is given: the same files as
    ``granchain study --out``). Options as the command line's flags: ``methods`` (list),
    ``beads``, ``observable``, ``reference``, ``ref_tol``, ``ref_start``, ``ref_levels``,
    ``max_evals``, ``max_points``, ``dt_start`` (s), ``rtol_start``, ``rtol_min``,
    ``targets``, ``repeat``, ``title``.
    """
    if out is not None:
        out = os.fspath(out)
    return _call(_native.study, progress, "study", config, out=out, **options)


def validate(
    quick: bool = False,
    method: Optional[str] = None,
    case: Optional[str] = None,
    cases: PathLike = "validation/cases",
    references: PathLike = "validation/reference",
    reports: Optional[PathLike] = "reports",
    bless: bool = False,
    progress: ProgressArg = None,
) -> Dict[str, Any]:
    """The validation suite, as ``granchain validate``: every case of ``cases`` with every
    applicable method. Paths are relative to the working directory (the repository's root
    for the defaults). ``reports=None`` writes no report.

    Returns a dict: ``rows`` (case, method, check, value, reference, error, tolerance,
    verdict, ...), ``passed``, ``summary``, ``table`` (the printed table), ``blessed``,
    ``wall_seconds``, ``written``.
    """
    return _call(
        _native.validate, progress, "validate", quick, method, case, os.fspath(cases),
        os.fspath(references), None if reports is None else os.fspath(reports), bless,
    )


def reproduce(
    paper: str = "huang2014",
    out: Optional[PathLike] = None,
    method: Optional[str] = None,
    dt: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    jobs: Optional[int] = None,
    progress: ProgressArg = None,
) -> Dict[str, Any]:
    """A paper's reproduction, as ``granchain reproduce PAPER [--out DIR]``: reruns its
    simulations, redraws its figures (SVG, PNG, CSV) and tests its claims into ``out``
    (default ``reports/PAPER``). Returns ``claims`` (with ``verdicts``), ``files``, ``out``,
    ``wall_seconds`` and ``text`` (the command line's summary)."""
    return _call(
        _native.reproduce, progress, "reproduce", paper,
        None if out is None else os.fspath(out), method, dt, rtol, atol, jobs,
    )


class SweepResult:
    """The collected table of a sweep (``sweep.csv`` / ``sweep.npy``).

    ``columns``: names (``task``, the axis keys, ``ok``, the observables); ``table``: float64
    array, one row per task (a string axis stored as the index of its value);
    ``result["chain.gamma"]``: one column; ``text``: the CSV cells as written. ``ran``,
    ``skipped``, ``run_failed``: what this call did; ``dir``: the sweep directory.
    """

    def __init__(self, d: Dict[str, Any]) -> None:
        self._d = d
        self.dir: str = d["dir"]
        self.columns: List[str] = d.get("columns", [])
        self.table: Optional[np.ndarray] = d.get("table")
        self.text: List[List[str]] = d.get("text", [])
        self.ran: int = d.get("ran", 0)
        self.skipped: int = d.get("skipped", 0)
        self.run_failed: List[int] = d.get("run_failed", [])
        self.written: List[str] = d.get("written", [])

    def __getitem__(self, column: str) -> np.ndarray:
        if self.table is None:
            raise KeyError("not collected (a selection of tasks ran)")
        try:
            return self.table[:, self.columns.index(column)]
        except ValueError:
            raise KeyError(f"no column {column!r}; columns: {', '.join(self.columns)}") from None

    def to_pandas(self) -> Any:
        """A pandas DataFrame of the table (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.table, columns=self.columns)

    def __repr__(self) -> str:
        rows = 0 if self.table is None else self.table.shape[0]
        return f"SweepResult({self.dir}: {rows} tasks x {len(self.columns)} columns; ran {self.ran}, skipped {self.skipped})"


def sweep(
    spec: PathLike,
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    tasks: Optional[str] = None,
    progress: ProgressArg = None,
) -> SweepResult:
    """Run a sweep spec, as ``granchain sweep run SPEC [--out DIR] [--jobs N] [--task LIST]``,
    then collect it into ``DIR/sweep.csv`` and ``sweep.npy``.

    Resumable like the command line: each task's result is written atomically as it
    finishes, and a call on the same directory skips the tasks done (so after a Ctrl-C,
    ``KeyboardInterrupt``, call it again). With ``tasks`` (``"3"``, ``"0-7"``, ``"1,4-5"``)
    only those run and nothing is collected.
    """
    d = _call(
        _native.sweep, progress, "sweep", os.fspath(spec),
        None if out is None else os.fspath(out), jobs, tasks,
    )
    return SweepResult(d)


def sweep_collect(dir: PathLike) -> SweepResult:
    """The table of the task results in a sweep directory (nothing written)."""
    return SweepResult(_native.sweep_collect(os.fspath(dir)))


def sweep_plan(spec: PathLike) -> str:
    """The tasks of a sweep spec with their config hashes (``granchain sweep plan``)."""
    return _native.sweep_plan(os.fspath(spec))
