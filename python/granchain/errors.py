"""The exceptions granchain raises.

Every error of the package derives from :class:`GranchainError`. Bad input is a
:class:`ConfigError`, which is also a :class:`ValueError`; a run that blew up is an
:class:`IntegrationError` (also a :class:`RuntimeError`). Ctrl-C during a call raises the
ordinary :class:`KeyboardInterrupt`.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional


class GranchainError(Exception):
    """Any error raised by granchain (an internal error, a panic of the library, is one too)."""


class ConfigError(GranchainError, ValueError):
    """Bad input: the message is the command line's, word for word, with every problem
    found listed (one per line).

    Attributes:
        problems: one dict ``{"key", "value", "allowed"}`` per problem, when known.
    """

    problems: List[Dict[str, str]]

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.problems = []


class IntegrationError(GranchainError, RuntimeError):
    """A run that could not be completed: a blow-up (non-finite value, overlap beyond the
    small-strain limit, energy drift), a stop bead the pulse never reached, or a solver
    failure. The message is the command line's (``PATH: run failed: ...``).

    Attributes:
        kind: ``"non_finite"``, ``"overlap"``, ``"energy_drift"``, ``"peak_never_arrived"``,
            ``"solver"``, ``"invalid_stop"`` (a stop condition no run can meet; a config
            refuses it before the run) or ``"time_resolution"`` (a step the time cannot
            resolve; runs started from Python start at t = 0, so only a step that shrank to
            nothing can raise it).
        time: simulated time of the failure, s (None for ``"invalid_stop"``).
        bead: the bead concerned, counted from 1 (None when no single bead is).
        quantity: what went wrong (``"velocity"``, ``"displacement"``, ``"acceleration"``,
            ``"overlap"``, ``"energy"``, ...), or None.
        step: the step number, or None.
        contact: for an overlap, the contact's description.
    """

    kind: Optional[str]
    time: Optional[float]
    bead: Optional[int]
    quantity: Optional[str]
    step: Optional[int]
    contact: Optional[str]

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.kind = self.time = self.bead = self.quantity = self.step = self.contact = None

    def __reduce__(self) -> Any:  # keep the attributes through pickling (multiprocessing)
        return (_rebuild, (type(self), str(self), dict(self.__dict__)))


def _rebuild(cls: type, message: str, attrs: Dict[str, Any]) -> Exception:
    e = cls(message)
    e.__dict__.update(attrs)
    return e
