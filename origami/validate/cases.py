"""The registry of validation cases: the MuJoCo sheet against ideal-origami theory.

Every case is a :class:`~origami.validate.result.Case` (name, kind, description, a
``run(settings) -> CaseResult`` function, a tier and a tolerance) defined by one *family*
module of :mod:`origami.validate`, listed in :data:`FAMILIES`:

=====================  ===============================================================
family                 cases
=====================  ===============================================================
``degree4``            degree-4 vertices driven along both branches
``miura``              Miura-ori sheets, a zigzag fold driven (up to 20 x 20 cells)
``waterbomb``          the waterbomb vertex and a waterbomb tessellation
``twist``              the square twist: refused twisting, and its rigid mode
``selffold``           fold springs releasing a vertex / a Miura sheet from near flat
``softmodes``          soft-mode counts of flat and folded sheets
``continuum``          the elastic sheet: strip stretch, plate strip (mesh convergence)
``barhinge_compare``   force-displacement: MuJoCo vs bar-and-hinge vs analytic (Miura
                       Poisson ratio and in-plane force; Kresling bistability)
=====================  ===============================================================

How the motion cases are driven (fold springs with ramped rest angles, compared at the
measured driving angles) is described in :mod:`origami.validate.harness`; the settings a
case accepts (scene overrides with the scene's meanings) in
:mod:`origami.validate.settings`.

Tiers: ``fast`` cases are the test subset (``origami validate --fast``), ``origami
validate`` runs ``fast`` and ``standard``, ``--slow`` adds the ``slow`` ones (large sheets,
minutes each).

Adding a case family
--------------------
1. Write a module ``origami/validate/<family>.py`` with a function ``cases() -> list[Case]``
   (import :class:`~origami.validate.result.Case` and
   :class:`~origami.validate.result.CaseResult` from :mod:`origami.validate.result`, and,
   for driven motions, :class:`~origami.validate.harness.Motion` and
   :func:`~origami.validate.harness.run_motion`).  Each ``run(settings)`` receives a
   :class:`~origami.validate.settings.Settings` and returns a ``CaseResult`` with
   ``checks`` (name -> bool) and ``passed = all(checks.values())``; raise
   :class:`~origami.errors.SimulationError` for an unstable run (:func:`run_case` reports
   it as a failed result).  Never import this module from a family (the registry imports
   the families).
2. Add ``"<family>"`` to :data:`FAMILIES` (order = the report's order).  Case names must
   be unique across families (checked at import).
3. Add its tests to ``tests/validate/test_<family>.py``.

Examples
--------
>>> fast_cases()[:3]  # registration order: FAMILIES, then each family's list
['degree4_flat_b0', 'degree4_flat_b1', 'degree4_generic_b0']
>>> r = run_case("modes_degree4_flat")
>>> r.soft_modes, r.predicted_isometries, r.passed
(8, 8, True)
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from origami.errors import SceneError, SimulationError
from origami.validate.result import Case, CaseResult
from origami.validate.settings import Settings, as_settings

__all__ = [
    "CASES",
    "FAMILIES",
    "QUICK_CASES",
    "Case",
    "CaseResult",
    "Settings",
    "fast_cases",
    "run_case",
    "run_cases",
    "slow_cases",
    "standard_cases",
]

#: Family modules of :mod:`origami.validate` whose ``cases()`` make up the registry.
FAMILIES: tuple = ("degree4", "miura", "waterbomb", "twist", "selffold", "softmodes",
                   "continuum", "barhinge_compare")


def _registry(families=FAMILIES) -> dict:
    out: dict = {}
    for fam in families:
        mod = importlib.import_module(f"origami.validate.{fam}")
        for case in mod.cases():
            if case.name in out:
                raise ValueError(f"validation case {case.name!r} of family {fam!r} is "
                                 f"already registered by {out[case.name].family!r}")
            out[case.name] = case
    return out


#: Every validation case by name.
CASES: dict = _registry()

#: Names of the fast subset (same as :func:`fast_cases`).
QUICK_CASES: tuple = tuple(n for n, c in CASES.items() if c.tier == "fast")


def standard_cases() -> list[str]:
    """Names of the standard set (what ``origami validate`` runs): fast and standard tiers.

    >>> "miura_3x3" in standard_cases()
    True
    """
    return [n for n, c in CASES.items() if c.tier != "slow"]


def fast_cases() -> list[str]:
    """Names of the fast subset (the tests, ``origami validate --fast``).

    >>> "miura_3x3" in fast_cases(), "miura_2x2" in fast_cases()
    (False, True)
    """
    return [n for n, c in CASES.items() if c.tier == "fast"]


def slow_cases() -> list[str]:
    """Names of the slow tier (``origami validate --slow`` adds them)."""
    return [n for n, c in CASES.items() if c.tier == "slow"]


def run_case(name: str, *, settings: Settings | dict | None = None) -> CaseResult:
    """Run one validation case.

    Parameters
    ----------
    name : str
        A key of :data:`CASES`.
    settings : Settings or dict, optional
        Overrides (see :class:`~origami.validate.settings.Settings`; a dict may name fields
        or scene key paths).

    Returns
    -------
    CaseResult
        An unstable run is a result with ``error`` set and ``passed = False``.

    Raises
    ------
    SceneError
        Unknown case or settings.
    """
    if name not in CASES:
        raise SceneError(f"unknown validation case {name!r}; cases: {', '.join(CASES)}",
                         key="case")
    st = as_settings(settings)
    case = CASES[name]
    try:
        return case.run(st)
    except SimulationError as exc:
        return CaseResult(case=name, kind=case.kind, description=case.description,
                          error=str(exc), passed=False, settings=st.to_dict(),
                          tolerance_deg=case.tolerance_deg)


def run_cases(names=None, *, settings=None, progress: Callable | None = None) -> list:
    """Run several cases (default the standard set); ``progress(name)`` is called first.

    >>> [r.soft_modes for r in run_cases(["modes_degree4_flat", "modes_degree4_folded"])]
    [8, 7]
    """
    out = []
    for n in standard_cases() if names is None else names:
        if progress is not None:
            progress(n)
        out.append(run_case(n, settings=settings))
    return out
