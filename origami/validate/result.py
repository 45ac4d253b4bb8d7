"""Records of validation cases: :class:`Case` (what runs) and :class:`CaseResult` (outcome).

>>> r = CaseResult(case="demo", kind="motion", max_error_deg=float("nan"))
>>> r.to_dict()["max_error_deg"] is None
True
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

__all__ = ["KINDS", "TIERS", "Case", "CaseResult"]

#: Kinds of case.
KINDS = ("motion", "not_rigid", "self_folding", "modes", "continuum", "mechanics")
#: Tiers: ``fast`` (the tests, ``origami validate --fast``), ``standard`` (``origami
#: validate``) and ``slow`` (``origami validate --slow``: large sheets, minutes each).
TIERS = ("fast", "standard", "slow")


@dataclasses.dataclass(eq=False)
class CaseResult:
    """Outcome of one validation case.

    Attributes
    ----------
    case, kind, description : str
        ``kind`` is ``motion``, ``not_rigid``, ``self_folding``, ``modes``, ``continuum``
        (the elastic sheet against continuum mechanics; no fold angles) or ``mechanics``
        (force-displacement comparisons, rows in ``extra["rows"]``).
    max_error_deg, rms_error_deg : float or None
        Fold angles against theory over the whole motion (None where nothing is compared).
    max_strain : float or None
        Largest absolute edge strain seen.
    max_flatness_deg : float or None
        Largest change of a panel dihedral inside a face (degrees).
    soft_modes, predicted_isometries : int or None
        Near-zero stiffness modes of the simulated start shape and the theory's count.
    wall_time_s : float
        Wall time of the whole case (build, run, theory, modes).
    steps : int
        Simulation steps.
    tolerance_deg : float or None
        The case's stated tolerance on ``max_error_deg``.
    passed : bool or None
        Every check of the case held (see ``checks``).
    checks : dict of str -> bool
    theory : str
        What the theory says (``rigidly foldable`` or the KinematicsError message).
    settings : dict
    extra : dict
        Case-specific figures (branches, energies, spectra, ...).
    series : dict of str -> ndarray
        ``time`` (S,), ``driving_deg`` (S, d), ``simulated_deg`` and ``predicted_deg``
        (S, N), ``strain`` (S,), ``flatness_deg`` (S,), ``driven_edges`` (d,),
        ``compared_edges`` (N,), and for modes cases ``eigenvalues``.
    error : str or None
        The SimulationError message when the run went unstable.
    """

    case: str
    kind: str
    description: str = ""
    max_error_deg: float | None = None
    rms_error_deg: float | None = None
    max_strain: float | None = None
    max_flatness_deg: float | None = None
    soft_modes: int | None = None
    predicted_isometries: int | None = None
    wall_time_s: float = 0.0
    steps: int = 0
    tolerance_deg: float | None = None
    passed: bool | None = None
    checks: dict = dataclasses.field(default_factory=dict)
    theory: str = ""
    settings: dict = dataclasses.field(default_factory=dict)
    extra: dict = dataclasses.field(default_factory=dict)
    series: dict = dataclasses.field(default_factory=dict)
    error: str | None = None

    def to_dict(self, *, series: bool = False) -> dict:
        """JSON-ready dict (``series`` as lists when asked)."""
        out = {
            "case": self.case, "kind": self.kind, "description": self.description,
            "max_error_deg": _num(self.max_error_deg), "rms_error_deg": _num(self.rms_error_deg),
            "max_strain": _num(self.max_strain), "max_flatness_deg": _num(self.max_flatness_deg),
            "soft_modes": self.soft_modes, "predicted_isometries": self.predicted_isometries,
            "wall_time_s": round(float(self.wall_time_s), 4), "steps": int(self.steps),
            "tolerance_deg": self.tolerance_deg, "passed": self.passed,
            "checks": {k: bool(v) for k, v in self.checks.items()}, "theory": self.theory,
            "settings": self.settings, "extra": _jsonable(self.extra), "error": self.error,
        }
        if series:
            out["series"] = _jsonable(self.series)
        return out


def _num(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (float, np.floating)):
        return _num(x)
    return x


@dataclasses.dataclass(frozen=True)
class Case:
    """A named validation case.

    Attributes
    ----------
    name, kind, description : str
        ``kind`` is one of :data:`KINDS`.
    run : callable
        ``run(settings: Settings) -> CaseResult``.
    tier : {"fast", "standard", "slow"}
        ``fast``: part of the test subset (``origami validate --fast``); ``standard``: run
        by ``origami validate``; ``slow``: only with ``--slow`` (minutes each).
    tolerance_deg : float or None
        Stated tolerance on the fold-angle error.
    family : str
        The module that defines it (``origami.validate.<family>``).
    """

    name: str
    kind: str
    description: str
    run: Callable
    tier: str = "fast"
    tolerance_deg: float | None = None
    family: str = ""

    def __post_init__(self):
        if self.tier not in TIERS:
            raise ValueError(f"case {self.name!r}: tier must be one of {TIERS}, "
                             f"got {self.tier!r}")
        if self.kind not in KINDS:
            raise ValueError(f"case {self.name!r}: kind must be one of {KINDS}, "
                             f"got {self.kind!r}")

    @property
    def fast(self) -> bool:
        """Part of the fast subset."""
        return self.tier == "fast"
