"""Optimising a design objective over a study's parameters (CMA-ES or scipy.optimize).

The ``optimize`` table of a study (keys and defaults: :mod:`origami.studies.optimize_settings`)
names a metric column and what to do with it; the study's parameters, each with a
``range`` (log-spaced ranges are searched in log space), span the search space, mapped to
the unit cube.  Every evaluation is an ordinary study run (the same task, backends and
results folder as :func:`origami.studies.runner.run_study`, its id the hash of its
parameter values), so an interrupted optimisation resumes by replaying the optimiser: the
seeded optimiser asks for the same points again, finds their runs finished in the folder
and only simulates what is new.

Convergence is reported, not assumed: every evaluation's row (``optimize.csv``) has the
minimised value ``f``, the best so far and, for CMA-ES, the search step in the unit cube;
the result (and ``best.json``) says why the search stopped: ``xtol`` (the step fell below
``optimize.xtol``), ``ftol``, ``ftarget``, ``budget`` (evaluations exhausted before
converging) or the optimiser's own reason.

The folder gets ``optimize.csv`` (one row per evaluation: generation, run id, parameters,
objective, the minimised value ``f``, best so far, step), ``best.json`` and ``results.csv``.

Examples
--------
>>> st = load_study({"study": 1, "scene": {"version": 1, "pattern": {
...     "library": "single_crease", "params": {"width": 0.1, "height": 0.05}},
...     "joints": [{"vertices": [0, 1, 4, 5], "type": "pinned"}], "gravity": [0, 0, -9.81],
...     "folds": {"default": {"model": "spring", "stiffness": 0.01, "rest_angle": 0}},
...     "sim": {"duration": 0.1}}, "metrics": ["target"],
...     "target": {"fold_angles": {"6": -2.0}},
...     "parameters": {"k": {"path": "folds.default.stiffness", "range": [1e-4, 1e-1],
...                          "spacing": "log"}},
...     "optimize": {"objective": "target_error_deg", "method": "cma", "budget": 12,
...                  "popsize": 4, "seed": 1}, "record": False})
>>> import tempfile
>>> res = optimize(st, tempfile.mkdtemp())
>>> len(res.history), res.best_value < res.history[0]["f"] or res.history[0]["f"] == 0
(12, True)
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from origami.atomic import atomic_write_bytes
from origami.studies import store
from origami.studies.errors import StudyError
from origami.studies.optimize_settings import METHODS, check_optimize, violates
from origami.studies.runner import Progress, evaluate, make_backend, order_columns
from origami.studies.spec import load_study

__all__ = ["METHODS", "OptimizeResult", "check_optimize", "optimize"]

#: Why a search stopped (besides the optimiser's own reasons, prefixed ``cma:``/``scipy:``).
STOP_REASONS = ("xtol", "ftol", "ftarget", "budget")


class _Stop(Exception):
    """Raised inside a scipy objective to end the search (budget, ftarget)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclasses.dataclass
class OptimizeResult:
    """Outcome of :func:`optimize`.

    Attributes
    ----------
    best_params : dict
    best_value : float
        The minimised value ``f`` of the best run.
    best_row : dict
        Its row (all metrics).
    history : list of dict
        One row per evaluation (``optimize.csv``): ``eval``, ``generation``, ``run``, the
        parameters, ``status``, ``objective``, ``f``, ``best_f`` (best so far),
        ``best_run`` and ``step`` (CMA-ES search step in the unit cube, else None).
    out : Path
    executed, reused : int
        Evaluations simulated now and read back from the folder.
    wall_time_s : float
    stop_reason : str
        ``xtol``, ``ftol``, ``ftarget``, ``budget`` or the optimiser's own
        (``cma: tolflatfitness``, ``scipy: ...``).
    converged : bool
        Stopped by ``xtol``, ``ftol`` or ``ftarget`` (or the optimiser's own convergence
        test), not by running out of budget.
    generations : int
    """

    best_params: dict
    best_value: float
    best_row: dict
    history: list
    out: Path
    executed: int
    reused: int
    wall_time_s: float
    stop_reason: str = "budget"
    converged: bool = False
    generations: int = 0


def optimize(study, out: str | os.PathLike, *, backend=None, workers: int | None = None,
             dask=None, resume: bool = False, progress: bool = False) -> OptimizeResult:
    """Optimise the study's ``optimize.objective`` over its parameters.

    Parameters
    ----------
    study : Study, mapping or path
        With an ``optimize`` table (see :mod:`origami.studies.optimize_settings`).
    out : path
        Results folder (resumable like a study's).
    backend, workers, dask, resume, progress
        As in :func:`origami.studies.runner.run_study`.

    Returns
    -------
    OptimizeResult
    """
    study = load_study(study)
    if not study.optimize:
        raise StudyError("the study has no optimize table (objective, method, budget)",
                         key="optimize", source=study.source)
    o = check_optimize(study)
    t0 = time.perf_counter()
    out = store.prepare_folder(out, study, resume=resume)
    backend = backend if backend is not None else make_backend(workers=workers, dask=dask)
    ps = study.parameters
    budget = o["budget"]
    sign = -1.0 if o["goal"] == "maximize" else 1.0
    history: list[dict] = []
    rows_by_id: dict = {}
    counts = {"executed": 0}
    bar = Progress(budget, 0, enabled=progress, label=f"{study.name} ")

    def f_of(row) -> float:
        v = row.get(o["objective"])
        if (row.get("status") != "ok" or v is None or not math.isfinite(float(v))
                or violates(row, o["require"])):
            return float(o["penalty"])
        v = float(v)
        if "target" in o:
            return abs(v - float(o["target"]))
        return sign * v

    def batch(us, generation, step=None) -> list[float]:
        runs = []
        for u in us:
            params = {p.name: p.from_unit(x) for p, x in zip(ps, u, strict=True)}
            runs.append(study.make_run(params, index=len(history) + len(runs)))
        rows, executed = evaluate(study, runs, out, backend)
        counts["executed"] += executed
        fs = []
        for r in runs:
            row = rows[r.id]
            rows_by_id.setdefault(r.id, {**row, "index": r.index})
            f = f_of(row)
            fs.append(f)
            best = min([h["f"] for h in history] + [f])
            best_run = r.id if f == best else next(h["run"] for h in history if h["f"] == best)
            history.append({"eval": len(history), "generation": generation, "run": r.id,
                            **r.params, "status": row["status"],
                            "objective": row.get(o["objective"]), "f": f, "best_f": best,
                            "best_run": best_run, "step": step})
            bar.update(row)
        store.write_table(out, history, stem="optimize")
        return fs

    u0 = np.array([p.to_unit(o["x0"][p.name]) if p.name in o["x0"] else 0.5 for p in ps])
    try:
        with backend:
            if o["method"] == "cma":
                reason, generations = _run_cma(batch, u0, o, budget)
            elif o["method"] == "bounded":
                reason, generations = _run_bounded(batch, o, budget)
            else:
                reason, generations = _run_scipy(batch, u0, o, budget)
    finally:
        bar.close()
    best = min(history, key=lambda h: h["f"])
    best_row = rows_by_id[best["run"]]
    best_params = {p.name: best[p.name] for p in ps}
    converged = reason != "budget"
    store.write_table(out, order_columns(study, rows_by_id.values()))
    atomic_write_bytes(out / "best.json", (json.dumps(store.json_clean({
        "objective": o["objective"], "goal": "target" if "target" in o else o["goal"],
        "target": o.get("target"), "method": o["method"], "f": best["f"],
        "params": best_params, "run": best["run"], "row": best_row,
        "evaluations": len(history), "generations": generations, "stop_reason": reason,
        "converged": converged}), indent=1) + "\n").encode())
    return OptimizeResult(best_params=best_params, best_value=best["f"], best_row=best_row,
                          history=history, out=out, executed=counts["executed"],
                          reused=len(history) - counts["executed"],
                          wall_time_s=time.perf_counter() - t0, stop_reason=reason,
                          converged=converged, generations=generations)


def _hit_target(fs, o) -> bool:
    return o["ftarget"] is not None and min(fs) <= float(o["ftarget"])


def _run_cma(batch, u0, o, budget) -> tuple[str, int]:
    try:
        import cma
    except ImportError:
        raise StudyError("method 'cma' needs the cma package: pip install cma",
                         key="optimize.method") from None
    rng = np.random.default_rng(o["seed"])
    opts = {"seed": np.nan, "randn": lambda *shape: rng.standard_normal(shape),
            "bounds": [0.0, 1.0], "popsize": o["popsize"], "maxfevals": budget,
            "tolx": 0.0, "tolfun": 0.0, "tolfunhist": 0.0,
            "verbose": -9, "verb_log": 0, "verb_disp": 0}
    n = len(u0)
    if n == 1:  # cma needs n >= 2: a second coordinate, fixed (not searched, ignored)
        u0 = np.array([u0[0], 0.5])
        opts["fixed_variables"] = {1: 0.5}
        # cma 4 cannot set up fixed variables unseeded; the samples still come from ``rng``
        opts["seed"] = int(o["seed"]) + 1
        opts["maxstd_boundrange"] = math.inf  # cma 4.6 fails limiting a fixed variable's std
    es = cma.CMAEvolutionStrategy(list(u0), float(o["sigma0"]), opts)
    generation = 0
    done = 0
    step = float(o["sigma0"])  # the search step of the generation about to be asked
    while True:
        if done + o["popsize"] > budget:
            return "budget", generation
        us = es.ask()
        fs = batch([u[:n] for u in us], generation, step)
        es.tell(us, fs)
        done += len(us)
        generation += 1
        if _hit_target(fs, o):
            return "ftarget", generation
        step = float(np.max(np.asarray(es.stds)[:n]))
        if step < o["xtol"]:
            return "xtol", generation
        if o["ftol"] > 0 and max(fs) - min(fs) < o["ftol"]:
            return "ftol", generation
        stop = {k: v for k, v in es.stop().items() if k != "maxfevals"}
        if stop:
            return "cma: " + ", ".join(sorted(stop)), generation


def _counted(batch, o, budget):
    """A scalar objective over the unit cube that ends the search at the budget/ftarget."""
    state = {"n": 0}

    def fun(u):
        if state["n"] >= budget:
            raise _Stop("budget")
        state["n"] += 1
        f = batch([np.clip(np.atleast_1d(u), 0.0, 1.0)], state["n"] - 1)[0]
        if _hit_target([f], o):
            raise _Stop("ftarget")
        return f

    return fun, state


def _run_scipy(batch, u0, o, budget) -> tuple[str, int]:
    from scipy.optimize import minimize

    method = {"nelder-mead": "Nelder-Mead", "powell": "Powell"}[o["method"]]
    fun, state = _counted(batch, o, budget)
    if method == "Nelder-Mead":
        # scipy stops when both hold; ftol = 0 means "off", i.e. x alone decides
        options = {"maxfev": budget + 1, "xatol": o["xtol"],
                   "fatol": o["ftol"] if o["ftol"] > 0 else math.inf}
    else:
        options = {"maxfev": budget + 1, "xtol": o["xtol"], "ftol": o["ftol"] or 1e-12}
    try:
        res = minimize(fun, u0, method=method, bounds=[(0.0, 1.0)] * len(u0), options=options)
    except _Stop as stop:
        return stop.reason, state["n"]
    return ("xtol" if res.success else f"scipy: {res.message}"), state["n"]


def _run_bounded(batch, o, budget) -> tuple[str, int]:
    from scipy.optimize import minimize_scalar

    fun, state = _counted(batch, o, budget)
    try:
        res = minimize_scalar(lambda u: fun([u]), bounds=(0.0, 1.0), method="bounded",
                              options={"xatol": o["xtol"], "maxiter": budget + 1})
    except _Stop as stop:
        return stop.reason, state["n"]
    return ("xtol" if res.success else f"scipy: {res.message}"), state["n"]
