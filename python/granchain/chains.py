"""Chain builders: a :class:`granchain.Config` made in code, without a TOML file.

Each builder writes the config a user would write by hand (the same keys, read by the same
loader and checked by the same rules), so ``chains.alternating(400, gamma=0.5)`` is the
paper chain. SI units throughout; beads counted from 1.

Common keyword arguments (all optional; the defaults are the paper chain's, see
``validation/paper-chain.toml``): ``radius`` (m), ``density`` (kg/m^3), ``youngs_modulus``
(Pa), ``poisson_ratio``, ``contact_exponent`` (F = k delta^n), ``precompression`` (N),
``left_wall``, ``right_wall``; ``striker_velocity`` (m/s) or ``velocities`` (one per bead);
``method``, ``dt`` (s), ``rtol``, ``atol`` (m); the stop: ``end_time`` (s) and/or
``stop_bead`` (stop once the leading peak has passed it; default ``beads // 2`` when no
``end_time`` is given); and any other key as ``observe={"series_beads": [...], ...}``.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence

from ._native import Config

__all__ = ["uniform", "alternating", "two_segment", "tapered", "explicit", "from_dict"]

_CHAIN_COMMON = (
    "radius",
    "density",
    "youngs_modulus",
    "poisson_ratio",
    "contact_exponent",
    "precompression",
    "left_wall",
    "right_wall",
)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        return _toml_value(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"a config value must be a bool, number, string or list, not {type(v).__name__}")


def from_dict(sections: Dict[str, Dict[str, Any]], name: str = "<code>") -> Config:
    """A config from nested dicts ``{section: {key: value}}``, read as the same TOML file
    would be (unknown keys refused with the closest one suggested, every problem listed)."""
    lines = []
    for sec, keys in sections.items():
        lines.append(f"[{sec}]")
        for k, v in keys.items():
            if v is not None:
                lines.append(f"{k} = {_toml_value(v)}")
        lines.append("")
    return Config.from_toml("\n".join(lines), [], name)


def _build(kind: str, beads: int, kind_keys: Dict[str, Any], kw: Dict[str, Any]) -> Config:
    chain: Dict[str, Any] = {"kind": kind, "beads": beads}
    chain.update({k: v for k, v in kind_keys.items() if v is not None})
    for k in _CHAIN_COMMON:
        if k in kw:
            chain[k] = kw.pop(k)
    initial: Dict[str, Any] = {}
    for k in ("striker_velocity", "velocities"):
        if k in kw:
            initial[k] = kw.pop(k)
    integrator: Dict[str, Any] = {}
    for k in ("method", "dt", "rtol", "atol"):
        if k in kw:
            integrator[k] = kw.pop(k)
    end_time = kw.pop("end_time", None)
    stop_bead = kw.pop("stop_bead", None)
    if end_time is None and stop_bead is None:
        stop_bead = max(1, beads // 2)
    stop = {"end_time": end_time, "peak_passed_bead": stop_bead}
    # The paper chain's figures record series and snapshots of beads 31..60; a chain built
    # in code records none unless asked for.
    observe: Dict[str, Any] = {"snapshot_beads": [], "series_beads": []}
    observe.update(kw.pop("observe", {}) or {})
    sections: Dict[str, Dict[str, Any]] = {
        "chain": chain,
        "initial": initial,
        "integrator": integrator,
        "stop": stop,
        "observe": observe,
    }
    for sec in list(kw):
        if isinstance(kw[sec], dict):
            sections.setdefault(sec, {}).update(kw.pop(sec))
    if kw:
        raise TypeError(f"unknown argument(s) {', '.join(sorted(kw))}")
    return from_dict(sections, name=f"<{kind} chain>")


def uniform(beads: int, **kw: Any) -> Config:
    """A chain of ``beads`` identical beads (``chain.kind = "uniform"``)."""
    return _build("uniform", beads, {}, kw)


def alternating(beads: int, gamma: float, **kw: Any) -> Config:
    """Heavy and light beads in turn, bead 1 heavy; ``gamma`` = m_light / m_heavy (the
    paper's chain: ``alternating(400, 0.5)``)."""
    return _build("alternating", beads, {"gamma": gamma}, kw)


def two_segment(
    beads: int,
    gamma: float,
    first_segment: str = "light",
    interface: Optional[int] = None,
    **kw: Any,
) -> Config:
    """A light and a heavy segment; ``first_segment`` is ``"light"`` or ``"heavy"``,
    ``interface`` the number of beads in the first segment (default ``beads // 2``)."""
    return _build(
        "two-segment",
        beads,
        {"gamma": gamma, "first_segment": first_segment, "interface": interface},
        kw,
    )


def tapered(beads: int, taper_ratio: float, **kw: Any) -> Config:
    """Radii shrinking (``taper_ratio`` < 1) or growing geometrically from bead 1, whose
    radius is ``radius``."""
    return _build("tapered", beads, {"taper_ratio": taper_ratio}, kw)


def explicit(
    masses: Optional[Sequence[float]] = None,
    radii: Optional[Sequence[float]] = None,
    youngs_moduli: Optional[Sequence[float]] = None,
    poisson_ratios: Optional[Sequence[float]] = None,
    **kw: Any,
) -> Config:
    """Every bead given by its own mass (kg), radius (m) and, optionally, material (Pa;
    Poisson ratio). The bead count is the lists' length (masses default from density and
    radius, radii from ``radius``)."""
    lists = [x for x in (masses, radii, youngs_moduli, poisson_ratios) if x is not None]
    if not lists:
        raise TypeError("explicit() needs masses or radii (one value per bead)")
    beads = len(lists[0])
    return _build(
        "explicit",
        beads,
        {"masses": masses, "radii": radii, "youngs_moduli": youngs_moduli, "poisson_ratios": poisson_ratios},
        kw,
    )
