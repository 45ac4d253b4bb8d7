"""The ``optimize`` table of a study: its keys, defaults and validation.

Read by :func:`origami.studies.spec.load_study` (every value checked on load) and by
:func:`origami.studies.optimize.optimize` (which runs it); keeping it apart from the
optimiser keeps the study loader free of the optimiser and the import graph one-way.

``optimize`` keys
-----------------
=============  ====================================================================
key            meaning (default)
=============  ====================================================================
``objective``  metric column to optimise (``ball_max_travel``, ``target_error_deg``)
``goal``       ``minimize`` (default) or ``maximize``
``target``     a number: minimise ``|objective - target|`` instead
``method``     ``cma`` (CMA-ES from the ``cma`` package, default), ``nelder-mead``
               or ``powell`` (:func:`scipy.optimize.minimize` with bounds), or
               ``bounded`` (one parameter: Brent's method on the bounded interval,
               :func:`scipy.optimize.minimize_scalar`)
``budget``     maximum number of evaluations (30); CMA-ES evaluates whole
               generations, ``budget // popsize`` of them
``popsize``    CMA-ES population per generation (4 + 3 ln n); evaluated in parallel
               by the process-pool and Dask backends
``sigma0``     CMA-ES initial step in the unit cube (0.25)
``x0``         ``{parameter: value}`` start point (the centre of every range)
``xtol``       stop when the search step in the unit cube falls below this (1e-3;
               CMA-ES: ``sigma`` times the largest standard deviation; Nelder-Mead
               and Brent: their ``xatol``; Powell: ``xtol``)
``ftol``       stop when the minimised values of a generation (CMA-ES) or simplex
               (Nelder-Mead) differ by less than this (0: off)
``ftarget``    stop as soon as the minimised value is at or below this (none)
``penalty``    minimised value of an unstable/failed run or of one that breaks
               ``require`` (1e6)
``require``    ``{column: [lo, hi]}`` bounds on metric columns (``null``: open), e.g.
               ``{"ball_min_z": [0.02, null]}``: the sphere must stay on the sheet
``seed``       seed of CMA-ES (the study's ``seed``)
=============  ====================================================================
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from origami.studies.errors import StudyError
from origami.studies.registry import metric_columns

if TYPE_CHECKING:  # pragma: no cover
    from origami.studies.spec import Study

__all__ = ["METHODS", "OPTIMIZE_KEYS", "check_optimize", "optimize_defaults",
           "possible_columns", "violates"]

#: Optimisers.
METHODS = ("cma", "nelder-mead", "powell", "bounded")
#: Keys of the ``optimize`` table.
OPTIMIZE_KEYS = ("objective", "goal", "target", "method", "budget", "popsize", "sigma0",
                 "x0", "xtol", "ftol", "ftarget", "penalty", "seed", "require")


def optimize_defaults(study: Study) -> dict:
    """The ``optimize`` table with every default filled in."""
    o = dict(study.optimize)
    n = len(study.parameters)
    o.setdefault("goal", "minimize")
    o.setdefault("method", "cma")
    o.setdefault("budget", 30)
    o.setdefault("popsize", 4 + int(3 * math.log(max(n, 1))))
    o.setdefault("sigma0", 0.25)
    o.setdefault("x0", {})
    o.setdefault("xtol", 1e-3)
    o.setdefault("ftol", 0.0)
    o.setdefault("ftarget", None)
    o.setdefault("penalty", 1e6)
    o.setdefault("seed", study.seed)
    o.setdefault("require", {})
    return o


def _is_number(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def check_optimize(study: Study) -> dict:
    """Validate the ``optimize`` table of a study; returns it with defaults filled in.

    Raises
    ------
    StudyError
        Naming the ``optimize.*`` key.
    """
    o = study.optimize
    src = study.source

    def err(k, msg):
        return StudyError(msg, key=f"optimize.{k}" if k else "optimize", source=src)

    unknown = set(o) - set(OPTIMIZE_KEYS)
    if unknown:
        raise err(sorted(unknown)[0], f"unknown key; accepted: {', '.join(OPTIMIZE_KEYS)}")
    if not isinstance(o.get("objective"), str) or not o.get("objective"):
        raise err("objective", "must name a metric column, e.g. 'target_error_deg'")
    o = optimize_defaults(study)
    if o["goal"] not in ("minimize", "maximize"):
        raise err("goal", f"must be 'minimize' or 'maximize', got {o['goal']!r}")
    if "target" in o and not _is_number(o["target"]):
        raise err("target", f"must be a number, got {o['target']!r}")
    if o["method"] not in METHODS:
        raise err("method", f"must be one of {', '.join(METHODS)}, got {o['method']!r}")
    for k, lo in (("budget", 1), ("popsize", 2), ("seed", 0)):
        v = o[k]
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise err(k, f"must be an integer >= {lo}, got {v!r}")
    if o["method"] == "cma" and o["budget"] < o["popsize"]:
        raise err("budget", f"CMA-ES evaluates whole generations: budget {o['budget']} < "
                  f"popsize {o['popsize']}")
    if o["method"] == "bounded" and len(study.parameters) != 1:
        raise err("method", f"'bounded' searches one parameter, the study has "
                  f"{len(study.parameters)}")
    s = o["sigma0"]
    if not _is_number(s) or not 0 < s <= 1:
        raise err("sigma0", f"must be a number in (0, 1] (unit-cube step), got {s!r}")
    if not _is_number(o["xtol"]) or not 0 < o["xtol"] < 1:
        raise err("xtol", f"must be a number in (0, 1) (unit-cube step), got {o['xtol']!r}")
    if not _is_number(o["ftol"]) or o["ftol"] < 0:
        raise err("ftol", f"must be a number >= 0, got {o['ftol']!r}")
    if o["ftarget"] is not None and not _is_number(o["ftarget"]):
        raise err("ftarget", f"must be a number, got {o['ftarget']!r}")
    if not _is_number(o["penalty"]):
        raise err("penalty", f"must be a finite number, got {o['penalty']!r}")
    if not study.parameters:
        raise err("", "needs at least one parameter to optimise")
    for prm in study.parameters:
        if prm.range is None:
            raise StudyError("an optimised parameter needs a range [lo, hi] (not values)",
                             key=f"parameters.{prm.name}", source=src)
    if not isinstance(o["x0"], dict):
        raise err("x0", f"must be a table {{parameter: value}}, got {o['x0']!r}")
    names = [q.name for q in study.parameters]
    for k, v in o["x0"].items():
        if k not in names:
            raise err(f"x0.{k}", f"not a parameter; parameters: {names}")
        prm = study.parameter(k)
        if not _is_number(v) or not prm.range[0] <= v <= prm.range[1]:
            raise err(f"x0.{k}", f"must be a number in {list(prm.range)}, got {v!r}")
    cols = possible_columns(study) if study.kind == "scene" else None
    if cols is not None and o["objective"] not in cols:
        raise err("objective", f"{o['objective']!r} is not a metric column of this study; "
                  f"columns: {', '.join(cols)}")
    if not isinstance(o["require"], dict):
        raise err("require", f"must be a table {{column: [lo, hi]}}, got {o['require']!r}")
    for k, b in o["require"].items():
        if cols is not None and k not in cols:
            raise err(f"require.{k}", f"not a metric column of this study; columns: "
                      f"{', '.join(cols)}")
        ok = isinstance(b, list) and len(b) == 2 and all(
            x is None or (not isinstance(x, bool) and isinstance(x, (int, float))) for x in b)
        if not ok or all(x is None for x in b):
            raise err(f"require.{k}", f"must be [lo, hi] (numbers, null for open), got {b!r}")
    return o


def violates(row: dict, require: dict) -> bool:
    """True when a row breaks one of the ``require`` bounds (a missing value does)."""
    for k, (lo, hi) in require.items():
        v = row.get(k)
        if v is None or (lo is not None and v < lo) or (hi is not None and v > hi):
            return True
    return False


def possible_columns(study: Study) -> list[str] | None:
    """The metric columns a scene study's rows can have (None when a metric does not say)."""
    cols = metric_columns(study.metrics, study.base, study.base_dir)
    if cols is None:
        return None
    return cols + ["sim_steps", "wall_time_s", "cpu_time_s"]
