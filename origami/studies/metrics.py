"""Metrics of one study run: what a row of the results table holds besides the parameters.

Metrics are registered in code, never loaded from a study file: a study names registered
metrics in its ``metrics`` list, and :func:`register_metric` (a decorator) adds one.  A
study file therefore cannot make the package import or call anything; a metric a user
writes lives in the user's own module, which registers it when imported::

    from origami.studies.metrics import register_metric

    @register_metric("tip_height", needs=("positions",), columns=lambda base, base_dir: ["tip_z"])
    def tip_height(result, ctx):  # ctx: MetricContext (scene, theory, target)
        return {"tip_z": float(result.data["positions"][-1, 3, 2])}

and ``{"metrics": ["fold_angles", "tip_height"]}`` in the study.  Process-pool workers
import the module that registered each metric the study uses (recorded by the parent from
its registry, not from the file) before running; a metric defined in an interactive
session (``__main__``) is only available to the sequential backend.

Built-in metrics (``metrics`` of a study; default: every one marked *default* that applies)
-----------------------------------------------------------------------------------------
Scene studies (from the :class:`~origami.sim.run.SimResult` of the run):

``fold_angles`` (default)
    ``fold<e>_deg``: final fold angle of every fold edge ``e`` of the pattern (degrees,
    valley positive, unwrapped).
``strain`` (default)
    ``max_strain``: largest absolute edge strain over the run; ``final_strain``.
``flatness`` (default)
    ``max_flatness_deg``: largest change of a panel dihedral inside a face.
``energy`` (default)
    ``kinetic_final``, ``kinetic_max``, ``fold_energy_final`` (J) and ``potential_final``
    (MuJoCo's potential energy, gravity and springs).
``objects`` (default when the scene has objects)
    Per rigid object ``<name>``: final position ``<name>_x``, ``_y``, ``_z``; lowest and
    highest centre ``_min_z``, ``_max_z``; ``_travel``: final horizontal distance from the
    start; ``_max_travel``: the largest horizontal distance reached during the run (m).
``contact``
    Contact and lift-off of every rigid object ``<name>`` (from the recorded contact force
    on the object, ``contact_objects``, and the sheet's vertex positions): ``_contact_max_N``
    and ``_contact_mean_N`` (largest and time-averaged magnitude of the total contact force,
    N); ``_contact_fraction``: the fraction of samples in contact (force above
    :data:`CONTACT_FORCE_RTOL` times the object's weight, or times the largest force when
    gravity is off); ``_liftoff_s``: time out of contact after the first contact (s);
    ``_first_liftoff_s``: when contact was first lost (None if never); ``_on_sheet_fraction``:
    the fraction of samples whose centre lies above the sheet (inside the convex hull of
    the sheet's vertices seen from above); ``_stays_on_sheet``: above the sheet at every
    sample and in contact with the sheet at the end.  The same force split by what touches
    the object (``contact_objects_sheet``, ``contact_objects_ground``, recorded with
    ``contacts``): ``_sheet_contact_max_N``, ``_sheet_contact_mean_N``,
    ``_sheet_contact_fraction`` and ``_ground_contact_max_N``, ``_ground_contact_mean_N``,
    ``_ground_contact_fraction`` (None for results recorded without the split).  The force
    over time is in ``runs/<id>.npz`` (``contact_objects``, ``contact_objects_sheet``,
    ``contact_objects_ground``, ``time``) when the study records.
``theory``
    Degree-4 vertex scenes (``pattern.library = "degree4_vertex"``): over every recorded
    sample, the fold angles against the rigid-folding prediction
    (:func:`origami.kinematics.vertex.degree4_fold_angles`) at the *measured* angle of the
    driving fold ``theory.driving_fold``, on the branch that fits best:
    ``theory_max_error_deg``, ``theory_rms_error_deg``, ``theory_branch``.
``target`` (default when the study has a ``target``)
    ``target_error_deg``: largest absolute difference between the final fold angles and
    ``target.fold_angles`` (``{"edge": deg}``); ``target_rms_deg``.

Validation-case studies (from the :class:`~origami.validate.cases.CaseResult`):

``validation`` (default)
    ``max_error_deg``, ``rms_error_deg``, ``max_strain``, ``max_flatness_deg``,
    ``soft_modes``, ``predicted_isometries``, ``passed``, ``steps``.

Every row also has ``status`` (``ok``, ``unstable``: the simulation stopped with a
:class:`~origami.errors.SimulationError`, or ``failed``: another error), ``error``,
``error_step``, ``error_time`` and ``wall_time_s`` (the run's wall time, s).

Examples
--------
>>> check_metrics(None, None, {"fold_angles": {"1": 30}}, kind="scene",
...               base={"objects": [], "pattern": {"library": "degree4_vertex"}})[0]
('fold_angles', 'strain', 'flatness', 'energy', 'target')
>>> sorted(m for m in METRICS if METRICS[m].kind == "scene")  # doctest: +NORMALIZE_WHITESPACE
['contact', 'energy', 'flatness', 'fold_angles', 'objects', 'strain', 'target', 'theory']
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from origami.studies.errors import StudyError
from origami.studies.registry import (
    METRICS,
    Metric,
    MetricContext,
    ensure_metrics,
    metric_columns,
    metric_modules,
    needed_records,
    register_metric,
    run_metrics,
)

__all__ = [
    "CONTACT_FORCE_RTOL",
    "METRICS",
    "Metric",
    "MetricContext",
    "case_metrics",
    "check_metrics",
    "ensure_metrics",
    "metric_columns",
    "metric_modules",
    "needed_records",
    "register_metric",
    "run_metrics",
    "scene_metrics",
]

#: An object is in contact when the magnitude of the total contact force on it exceeds
#: this fraction of its weight ``m |g|`` (of the largest force of the run when g = 0).
CONTACT_FORCE_RTOL: float = 1e-3


def _is_default(m: Metric, base: Mapping, theory: Mapping, target: Mapping) -> bool:
    return bool(m.default(base, theory, target) if callable(m.default) else m.default)


def check_metrics(metrics, theory, target, *, kind: str, base: Mapping,
                  source: str | None = None):
    """Validate the ``metrics``, ``theory`` and ``target`` keys of a study.

    Returns
    -------
    metrics : tuple of str
    theory, target : dict

    Raises
    ------
    StudyError
        Naming the key path (``metrics[1]``, ``theory.driving_fold``, ...).
    """
    def err(msg, key):
        return StudyError(msg, key=key, source=source)

    theory = {} if theory is None else theory
    target = {} if target is None else target
    if not isinstance(theory, Mapping):
        raise err(f"must be a table, got {theory!r}", "theory")
    if not isinstance(target, Mapping):
        raise err(f"must be a table, got {target!r}", "target")
    if kind == "case" and (theory or target):
        raise err("a validation-case study compares with theory already (metric "
                  "'validation'); theory/target apply to scene studies",
                  "theory" if theory else "target")
    names = [n for n, m in METRICS.items() if m.kind == kind]
    if metrics is None:
        metrics = [n for n in names if _is_default(METRICS[n], base, theory, target)]
    if not isinstance(metrics, (list, tuple)) or not metrics:
        raise err(f"must be a non-empty list of metric names, got {metrics!r}", "metrics")
    for i, m in enumerate(metrics):
        if m not in names:
            raise err(f"unknown metric {m!r}; {kind} studies have: {', '.join(names)} "
                      "(a metric of your own is registered in code with "
                      "origami.studies.metrics.register_metric)", f"metrics[{i}]")
    if len(set(metrics)) != len(metrics):
        raise err(f"lists a metric twice: {list(metrics)}", "metrics")
    for m in ("objects", "contact"):
        if m in metrics and not base.get("objects"):
            raise err(f"{m!r} needs rigid objects in the scene (objects is empty)", "metrics")
    if "theory" in metrics or theory:
        if "theory" not in metrics:
            raise err("theory is given but 'theory' is not in metrics", "metrics")
        extra = set(theory) - {"driving_fold"}
        if extra:
            raise err(f"unknown keys {sorted(extra)}; accepted: driving_fold", "theory")
        lib = base.get("pattern", {}).get("library")
        if lib != "degree4_vertex":
            raise err("the theory metric compares a degree-4 vertex: the scene's "
                      f"pattern.library must be 'degree4_vertex', got {lib!r}", "theory")
        d = theory.get("driving_fold", 0)
        if isinstance(d, bool) or d not in (0, 1, 2, 3):
            raise err(f"must be a crease 0..3, got {d!r}", "theory.driving_fold")
        theory = {"driving_fold": int(d)}
    if "target" in metrics or target:
        if "target" not in metrics:
            raise err("target is given but 'target' is not in metrics", "metrics")
        extra = set(target) - {"fold_angles"}
        fa = target.get("fold_angles")
        if extra or not isinstance(fa, Mapping) or not fa:
            raise err("must be {fold_angles = {edge = degrees, ...}}", "target")
        clean = {}
        for k, v in fa.items():
            try:
                e = int(k)
            except (TypeError, ValueError):
                raise err(f"edge index must be an integer, got {k!r}",
                          f"target.fold_angles.{k}") from None
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise err(f"must be an angle in degrees, got {v!r}", f"target.fold_angles.{k}")
            clean[str(e)] = float(v)
        target = {"fold_angles": clean}
    return tuple(metrics), dict(theory), dict(target)


def scene_metrics(result, scene: Mapping, metrics, *, theory: Mapping | None = None,
                  target: Mapping | None = None) -> dict:
    """The metric columns of a finished scene run.

    Parameters
    ----------
    result : SimResult
    scene : dict
        The run's scene document (object names, pattern parameters).
    metrics : sequence of str
        Registered scene metrics.
    theory, target : dict, optional
        The study's ``theory`` and ``target`` tables.

    Returns
    -------
    dict
        ``{column: value}`` (floats, ints, or None where undefined).

    Examples
    --------
    >>> from origami.sim.run import simulate
    >>> doc = {"version": 1, "pattern": {"library": "single_crease",
    ...        "params": {"width": 0.1, "height": 0.05}},
    ...        "joints": [{"vertices": [0, 1, 4, 5], "type": "pinned"}],
    ...        "sim": {"duration": 0.05}}
    >>> m = scene_metrics(simulate(doc), doc, ["fold_angles", "strain"])
    >>> sorted(m), m["max_strain"] < 1e-3
    (['final_strain', 'fold6_deg', 'max_strain'], True)
    """
    return run_metrics(result, metrics, MetricContext(scene=scene, theory=theory or {},
                                                      target=target or {}))


def case_metrics(result) -> dict:
    """The metric columns of a validation case run (a CaseResult).

    >>> from origami.validate.cases import CaseResult
    >>> case_metrics(CaseResult(case="x", kind="motion", max_error_deg=0.2, steps=10))["steps"]
    10
    """
    return _validation(result, MetricContext())


# ----------------------------------------------------------------------------- built-ins
def _f(x) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _fold_columns(data: dict) -> list[str]:
    out = []
    for src, k in zip(data["fold_source_edges"], data["fold_edges"], strict=True):
        out.append(f"fold{int(src)}_deg" if src >= 0 else f"foldJ{int(k)}_deg")
    return out


def _base_fold_columns(base: Mapping, base_dir: str | None) -> list[str]:
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    b = build_model(load_scene(base, base_dir=base_dir))
    src = b.mesh.source_edge[b.fold_edges]
    return [f"fold{int(e)}_deg" if e >= 0 else f"foldJ{int(k)}_deg"
            for e, k in zip(src, b.fold_edges, strict=True)]


def _object_names(base: Mapping) -> list[str]:
    return [o["name"] for o in base.get("objects", [])]


@register_metric("fold_angles", needs=("fold_angles",), columns=_base_fold_columns,
                 default=True)
def _fold_angles(result, ctx: MetricContext) -> dict:
    data = result.data
    final = np.degrees(data["fold_angles"][-1])
    return {c: _f(a) for c, a in zip(_fold_columns(data), final, strict=True)}


@register_metric("strain", needs=("strain",), default=True,
                 columns=lambda base, base_dir: ["max_strain", "final_strain"])
def _strain(result, ctx: MetricContext) -> dict:
    return {"max_strain": _f(result.summary["max_edge_strain"]),
            "final_strain": _f(np.abs(result.data["strain"][-1]).max(initial=0.0))}


@register_metric("flatness", needs=("flatness",), default=True,
                 columns=lambda base, base_dir: ["max_flatness_deg"])
def _flatness(result, ctx: MetricContext) -> dict:
    return {"max_flatness_deg": _f(result.summary.get("max_face_flatness_deg"))}


@register_metric("energy", needs=("energy",), default=True,
                 columns=lambda base, base_dir: ["kinetic_final", "kinetic_max",
                                                 "fold_energy_final", "potential_final"])
def _energy(result, ctx: MetricContext) -> dict:
    data = result.data
    return {"kinetic_final": _f(data["kinetic"][-1]), "kinetic_max": _f(np.max(data["kinetic"])),
            "fold_energy_final": _f(data["fold_energy"][-1]),
            "potential_final": _f(data["potential"][-1])}


_OBJECT_COLS = ("x", "y", "z", "min_z", "max_z", "travel", "max_travel")


@register_metric("objects", needs=("objects",),
                 default=lambda base, theory, target: bool(base.get("objects")),
                 columns=lambda base, base_dir: [f"{n}_{s}" for n in _object_names(base)
                                       for s in _OBJECT_COLS])
def _objects(result, ctx: MetricContext) -> dict:
    out: dict = {}
    pos = np.asarray(result.data["object_pos"])  # (S, n, 3)
    for i, n in enumerate(_object_names(ctx.scene)):
        p = pos[:, i]
        horiz = np.linalg.norm(p[:, :2] - p[0, :2], axis=1)
        out[f"{n}_x"], out[f"{n}_y"], out[f"{n}_z"] = (_f(c) for c in p[-1])
        out[f"{n}_min_z"] = _f(p[:, 2].min())
        out[f"{n}_max_z"] = _f(p[:, 2].max())
        out[f"{n}_travel"] = _f(horiz[-1])
        out[f"{n}_max_travel"] = _f(horiz.max())
    return out


_CONTACT_COLS = ("contact_max_N", "contact_mean_N", "contact_fraction", "liftoff_s",
                 "first_liftoff_s", "on_sheet_fraction", "stays_on_sheet",
                 "sheet_contact_max_N", "sheet_contact_mean_N", "sheet_contact_fraction",
                 "ground_contact_max_N", "ground_contact_mean_N", "ground_contact_fraction")


def _contact_stats(f, t, dt, on) -> tuple:
    """``(max, time mean, fraction in contact)`` of a force-magnitude series ``f`` (S,)."""
    mean = np.sum(f * dt) / (t[-1] - t[0]) if len(t) > 1 else f[0]
    return _f(f.max(initial=0.0)), _f(mean), float(on.mean())


def above_sheet(points_xy, sheet_xy, tol: float) -> bool:
    """True when the point lies inside the convex hull of the sheet's vertices (from above).

    Parameters
    ----------
    points_xy : (2,) float
    sheet_xy : (V, 2) float
    tol : float
        Slack in metres (points up to ``tol`` outside count as inside).

    >>> sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    >>> above_sheet([0.5, 0.5], sq, 1e-9), above_sheet([1.2, 0.5], sq, 1e-9)
    (True, False)
    """
    from scipy.spatial import ConvexHull, QhullError

    p = np.asarray(points_xy, dtype=float)
    q = np.asarray(sheet_xy, dtype=float)
    try:
        hull = ConvexHull(q)
    except QhullError:  # a sheet seen edge-on: no area to stand on
        return False
    return bool((hull.equations[:, :2] @ p + hull.equations[:, 2] <= tol).all())


@register_metric("contact", needs=("contacts", "objects", "positions"),
                 columns=lambda base, base_dir: [f"{n}_{s}" for n in _object_names(base)
                                       for s in _CONTACT_COLS])
def _contact(result, ctx: MetricContext) -> dict:
    from origami.tolerances import GEOMETRY_RTOL, scaled

    data = result.data
    t = np.asarray(data["time"], dtype=float)
    force = np.linalg.norm(np.asarray(data["contact_objects"], dtype=float), axis=2)  # (S, n)
    split = {k: np.linalg.norm(np.asarray(data[f"contact_objects_{k}"], dtype=float), axis=2)
             for k in ("sheet", "ground") if f"contact_objects_{k}" in data}
    pos = np.asarray(data["object_pos"], dtype=float)
    verts = np.asarray(data["positions"], dtype=float)  # (S, V, 3)
    size = float(np.ptp(verts[0].reshape(-1, 3), axis=0).max(initial=0.0))
    g = np.linalg.norm(np.asarray(ctx.scene.get("gravity", [0, 0, -9.81]), dtype=float))
    dt = np.diff(t, append=t[-1]) if len(t) > 1 else np.zeros(1)
    out: dict = {}
    for i, o in enumerate(ctx.scene.get("objects", [])):
        n = o["name"]
        f = force[:, i]
        weight = float(o.get("mass", 0.0)) * g
        scale = weight if weight > 0 else float(f.max(initial=0.0))
        on = f > CONTACT_FORCE_RTOL * scale if scale > 0 else np.zeros(len(f), bool)
        first = int(np.argmax(on)) if on.any() else None
        off_after = ~on[first:] if first is not None else np.zeros(0, bool)
        lift = float(np.sum(dt[first:][off_after])) if first is not None else None
        first_off = None
        if first is not None and off_after.any():
            first_off = float(t[first + int(np.argmax(off_after))])
        inside = np.array([above_sheet(pos[s, i, :2], verts[s, :, :2],
                                       scaled(GEOMETRY_RTOL, size)) for s in range(len(t))])
        (out[f"{n}_contact_max_N"], out[f"{n}_contact_mean_N"],
         out[f"{n}_contact_fraction"]) = _contact_stats(f, t, dt, on)
        out[f"{n}_liftoff_s"] = _f(lift)
        out[f"{n}_first_liftoff_s"] = first_off
        out[f"{n}_on_sheet_fraction"] = float(inside.mean())
        on_sheet = on
        for k in ("sheet", "ground"):
            cols = [f"{n}_{k}_contact_max_N", f"{n}_{k}_contact_mean_N",
                    f"{n}_{k}_contact_fraction"]
            if k not in split:
                out.update(dict.fromkeys(cols, None))
                continue
            fk = split[k][:, i]
            onk = fk > CONTACT_FORCE_RTOL * scale if scale > 0 else np.zeros(len(fk), bool)
            out.update(zip(cols, _contact_stats(fk, t, dt, onk), strict=True))
            if k == "sheet":
                on_sheet = onk
        out[f"{n}_stays_on_sheet"] = bool(inside.all() and on_sheet[-1])
    return out


def _degree4_errors(scene: Mapping, data: dict, driving: int) -> dict:
    from origami.kinematics.vertex import degree4_fold_angles

    sectors = scene["pattern"].get("params", {}).get("sector_angles", (90.0,) * 4)
    src = np.asarray(data["fold_source_edges"])
    cols = [int(np.flatnonzero(src == e)[0]) for e in range(4)]
    sim = np.asarray(data["fold_angles"])[:, cols]  # (S, 4) rad
    others = [i for i in range(4) if i != driving]
    best = None
    for branch in (0, 1):
        pred = degree4_fold_angles(np.radians(sectors), sim[:, driving], driving, branch)
        err = np.degrees(np.abs(sim[:, others] - np.asarray(pred)[:, others]))
        if not np.isfinite(err).all():
            continue
        cand = (float(err.max()), float(np.sqrt(np.mean(err ** 2))), branch)
        if best is None or cand[0] < best[0]:
            best = cand
    if best is None:
        return {"theory_max_error_deg": None, "theory_rms_error_deg": None,
                "theory_branch": None}
    return {"theory_max_error_deg": best[0], "theory_rms_error_deg": best[1],
            "theory_branch": best[2]}


@register_metric("theory", needs=("fold_angles",),
                 default=lambda base, theory, target: bool(theory),
                 columns=lambda base, base_dir: ["theory_max_error_deg", "theory_rms_error_deg",
                                       "theory_branch"])
def _theory(result, ctx: MetricContext) -> dict:
    return _degree4_errors(ctx.scene, result.data, int(ctx.theory.get("driving_fold", 0)))


@register_metric("target", needs=("fold_angles",),
                 default=lambda base, theory, target: bool(target),
                 columns=lambda base, base_dir: ["target_error_deg", "target_rms_deg"])
def _target(result, ctx: MetricContext) -> dict:
    data = result.data
    cols = dict(zip([int(e) for e in data["fold_source_edges"]],
                    np.degrees(data["fold_angles"][-1]), strict=True))
    diffs = []
    for e, want in ctx.target["fold_angles"].items():
        if int(e) not in cols:
            raise StudyError(f"edge {e} is not a fold of the pattern (folds: {sorted(cols)})",
                             key=f"target.fold_angles.{e}")
        diffs.append(abs(cols[int(e)] - want))
    return {"target_error_deg": _f(max(diffs)),
            "target_rms_deg": _f(math.sqrt(sum(d * d for d in diffs) / len(diffs)))}


@register_metric("validation", kind="case", default=True,
                 columns=lambda base, base_dir: ["max_error_deg", "rms_error_deg", "max_strain",
                                       "max_flatness_deg", "soft_modes",
                                       "predicted_isometries", "passed", "steps"])
def _validation(result, ctx: MetricContext) -> dict:
    return {
        "max_error_deg": _f(result.max_error_deg), "rms_error_deg": _f(result.rms_error_deg),
        "max_strain": _f(result.max_strain), "max_flatness_deg": _f(result.max_flatness_deg),
        "soft_modes": result.soft_modes, "predicted_isometries": result.predicted_isometries,
        "passed": result.passed, "steps": int(result.steps),
    }
