"""The fold-percent slider: fold the sheet along a rigid-folding path, or say it cannot.

The slider's 0-100 % is a fraction of the pattern's target fold angles: each fold edge's
``target`` (an Origami Simulator SVG's opacity angle), else its start ``angle``, else a
magnitude (the page's "M/V angle", default :data:`DEFAULT_ANGLE` degrees) signed by the
edge's kind (valley +, mountain -).

:func:`fold_path` follows the rigid-folding manifold from the flat sheet
(:func:`origami.kinematics.folding.rigid_fold_path`), driving one crease (the one with the
largest target, nearest the middle; a few are tried) from 0 to its target, with the other
creases free and the flat-state branch chosen by the targets' mountain/valley signs.  The
path is computed once per sheet and targets (:class:`FoldPaths`, in a background thread: a
large sheet takes seconds) and the slider's preview interpolates its samples
(:func:`preview_at`).  Setting the start shape (:func:`closed_state_at`) projects the
interpolated angles back onto the closure manifold with the driven crease held
(:func:`origami.kinematics.folding.rigid_state`), so the next Run starts from a closed state.

Where no rigid path with the targets' signs exists (the drive leaves no real branch, or
none with that mountain/valley pattern, or the continuation dead-ends), the slider folds by
the simulation instead: springs on the folds rest at the percent of their targets (op
``fold_to_targets``) and Run folds the sheet; the page says which.

Examples
--------
>>> from origami.gui.state import Design
>>> from origami.pattern.library import miura_ori
>>> d = Design(miura_ori(m=2, n=2))
>>> r = fold_path(*fold_targets(d, 90.0)[:4])
>>> r["method"], r["reached"]
('rigid', 100.0)
>>> th, x, res = closed_state_at(r, 50.0)
>>> bool(res < 1e-8), round(float(np.degrees(th[r["driven"]])), 6)
(True, 45.0)
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numpy as np

from origami.errors import OrigamiError
from origami.gui.document import ANGLE_KINDS, copy_doc
from origami.tolerances import CLOSURE_ATOL

__all__ = ["DEFAULT_ANGLE", "FOLD_STEPS", "FoldPaths", "closed_state_at", "fold_path",
           "fold_targets", "preview_at", "set_fold_percent"]

#: Target magnitude (degrees) of mountain/valley edges without a target of their own.
DEFAULT_ANGLE = 180.0
#: Continuation steps of the rigid path (the preview interpolates between them).
FOLD_STEPS = 40
#: How many driven creases are tried before giving up on a rigid path.
CANDIDATES = 3
#: Fractions of the targets tried when the path to the full targets dead-ends (a fully
#: folded state, 180 degrees, is singular).
REACH = (1.0, 0.95, 0.8, 0.5)


def fold_targets(design, angle: float | None = None):
    """The sheet and its target fold angles.

    Parameters
    ----------
    design : origami.gui.state.Design
    angle : float, optional
        Magnitude (degrees) for mountain/valley edges without ``target`` or ``angle``
        (default :data:`DEFAULT_ANGLE`); given, it replaces every M/V edge's target.

    Returns
    -------
    cp : CreasePattern
        The flat sheet (:meth:`Design.sheet`).
    targets : (E,) float
        Radians, valley +; NaN on edges without a target.
    vids, eids : list of int
        Design ids of the sheet's vertices and edges.
    key : tuple
        What the path depends on (for caching).
    """
    cp, vids, eids = design.sheet()
    doc = design.doc
    mag = DEFAULT_ANGLE if angle is None else float(angle)
    out = np.full(len(eids), np.nan)
    for k, e in enumerate(eids):
        r = doc["edges"][e]
        if r["kind"] not in ANGLE_KINDS:
            continue
        t = r.get("target")
        if t is None:
            t = r.get("angle")
        if r["kind"] in ("M", "V") and (angle is not None or t is None):
            t = mag if r["kind"] == "V" else -mag
        if t is not None and float(t) != 0.0:
            out[k] = math.radians(float(t))
    key = (np.round(cp.vertices_coords, 12).tobytes(), cp.edges_vertices.tobytes(),
           tuple(map(tuple, cp.faces_vertices or ())), np.round(out, 12).tobytes(), tuple(vids),
           tuple(eids))
    return cp, out, vids, eids, key


def _candidates(cp, targets: np.ndarray, n: int) -> list[int]:
    """Edges to drive: largest target first, then nearest the pattern's middle."""
    x = np.asarray(cp.vertices_coords, dtype=float)[:, :2]
    ev = np.asarray(cp.edges_vertices)
    mid = 0.5 * (x[ev[:, 0]] + x[ev[:, 1]])
    dist = np.linalg.norm(mid - x.mean(axis=0), axis=1)
    order = np.lexsort((dist, -np.round(np.abs(np.nan_to_num(targets)), 9)))
    return [int(k) for k in order if np.isfinite(targets[k])][:n]


def fold_path(cp, targets: np.ndarray, vids=None, eids=None, *, steps: int = FOLD_STEPS,
              candidates: int = CANDIDATES) -> dict[str, Any]:
    """A rigid-folding path from the flat sheet towards ``targets``, or why there is none.

    Parameters
    ----------
    cp : CreasePattern
        Flat sheet with faces.
    targets : (E,) float
        Radians, valley +, NaN where none.
    steps, candidates : int

    Returns
    -------
    dict
        ``method`` ``"rigid"`` with ``path`` (:class:`~origami.kinematics.folding.FoldPath`),
        ``driven`` (sheet edge index), ``target`` (its target, rad), ``reached`` (percent of
        the targets the path covers), ``cp`` (the sheet the path folds: ``cp`` itself, or
        its projection onto flat-foldability, :mod:`origami.gui.flat_projection`, when the
        pattern has no rigid branch as given but one after moving its vertices by a
        rounding error; then ``projection`` describes it), ``seconds``; or ``method``
        ``"simulation"`` with ``reason``.
    """
    t0 = time.process_time()
    targets = np.asarray(targets, dtype=float)
    if not np.isfinite(targets).any():
        return {"method": "simulation", "reason": "no fold edge has a target angle",
                "seconds": 0.0}
    out = _rigid_path(cp, targets, steps, candidates)
    if out["method"] != "rigid":
        # a file's rounded coordinates can leave a rigidly foldable design without a rigid
        # branch at the flat state: project it onto flat-foldability, if that is a rounding
        from origami.gui.flat_projection import project_flat_foldable

        projected, info = project_flat_foldable(cp)
        if info["projected"]:
            again = _rigid_path(projected, targets, steps, candidates)
            if again["method"] == "rigid":
                again["projection"] = info
                out = again
            else:
                out["reason"] += (f"; also after projecting the pattern onto "
                                  f"flat-foldability ({again['reason']})")
        elif info.get("reason") and "already" not in info["reason"]:
            out["projection_refused"] = info["reason"]
    out["seconds"] = round(time.process_time() - t0, 3)
    return out


def _rigid_path(cp, targets, steps, candidates) -> dict[str, Any]:
    from origami.kinematics.folding import rigid_fold_path

    signs = np.where(np.isfinite(targets), np.sign(np.nan_to_num(targets)), 0.0)
    reasons = []
    for k in _candidates(cp, targets, candidates):
        for reach in REACH:
            try:
                path = rigid_fold_path(cp, {k: reach * targets[k]}, steps=steps, signs=signs)
            except OrigamiError as exc:
                msg = str(exc)
                reasons.append(f"edge {k}: {msg}")
                if "dead end" in msg or "corrector" in msg or "halv" in msg:
                    continue  # the path stopped on the way: try reaching less far
                break  # no branch with these signs: another drive, not a shorter one
            return {"method": "rigid", "path": path, "driven": k, "target": float(targets[k]),
                    "targets": targets, "reached": round(100.0 * reach, 6), "cp": cp}
    short = reasons[0] if reasons else "no drivable crease"
    if len(short) > 220:
        short = short[:217] + "..."
    return {"method": "simulation", "reason": f"no rigid folding path with the targets' "
            f"mountain/valley signs ({short})"}


def _interp(result: dict, percent: float):
    """Fold angles (E,) and positions (V, 3) interpolated on the path at ``percent``."""
    path = result["path"]
    s = min(max(float(percent), 0.0), result["reached"]) / result["reached"]
    p = path.parameter
    i = int(np.clip(np.searchsorted(p, s, side="right") - 1, 0, len(p) - 2))
    w = (s - p[i]) / (p[i + 1] - p[i])
    th = (1 - w) * path.fold_angles[i] + w * path.fold_angles[i + 1]
    x = (1 - w) * path.positions[i] + w * path.positions[i + 1]
    return th, x


def preview_at(result: dict, percent: float) -> np.ndarray:
    """(V, 3) float: the sheet at ``percent`` of its targets, interpolated on the path.

    Linear between the path's samples (a chord of the manifold: edge lengths are off by
    O(step^2), far below what a drag can show); :func:`closed_state_at` is exact.
    """
    return _interp(result, percent)[1]


def closed_state_at(result: dict, percent: float):
    """The closed rigid state at ``percent``: fold angles, positions and closure residual.

    The interpolated angles projected onto the closure manifold with the driven crease held
    at ``percent`` of its target (:func:`origami.kinematics.folding.rigid_state`).

    Returns
    -------
    fold_angles : (E,) float
        Radians, valley +, NaN off hinges.
    positions : (V, 3) float
    residual : float
        Largest vertex-closure residual (radians).
    """
    from origami.kinematics.closure import closure_system
    from origami.kinematics.folding import rigid_state

    cp, k = result["cp"], result["driven"]
    th, _ = _interp(result, percent)
    th = th.copy()
    pct = min(max(float(percent), 0.0), result["reached"])
    th[k] = pct / 100.0 * result["target"]
    if pct == 0.0:
        th = np.where(np.isnan(th), np.nan, 0.0)
        from origami.kinematics.positions import positions_from_fold_angles

        return th, positions_from_fold_angles(cp, np.nan_to_num(th)), 0.0
    th, x = rigid_state(cp, th, fixed=(k,))
    sys_ = closure_system(cp)
    res = float(np.abs(sys_.residual(th[sys_.hinges])).max(initial=0.0))
    return th, x, res


def set_fold_percent(design, result: dict, eids: list[int], percent: float,
                     vids: list[int] | None = None) -> dict:
    """Make the closed state at ``percent`` the design's start shape (one undoable edit).

    The fold edges' start angles become the state's angles (degrees) and the sheet's
    vertices lose their own 3D positions (the angles shape the sheet).  Edges without a
    ``target`` keep the one the path was computed for, so that the slider's 100 % stays
    the same targets after the start angles changed (and the cached path stays valid).
    When the path folds the pattern projected onto flat-foldability (``result["projection"]``)
    the sheet's vertices (design ids ``vids``) take the projected coordinates in the same
    edit, and the reply's ``notices`` say so.
    """
    th, _, res = closed_state_at(result, percent)
    if res > 1e3 * CLOSURE_ATOL:
        raise OrigamiError(f"the rigid state at {percent:g} % does not close (residual "
                           f"{res:.3g} rad)")
    work = copy_doc(design.doc)
    for k, e in enumerate(eids):
        r = work["edges"][e]
        if r["kind"] not in ANGLE_KINDS:
            continue
        a = float(np.degrees(th[k])) if np.isfinite(th[k]) else 0.0
        r["angle"] = None if abs(a) < 1e-9 else round(a, 9)
        tk = result["targets"][k]
        if r.get("target") is None and np.isfinite(tk):
            r["target"] = round(float(np.degrees(tk)), 9)
    sheet_v = {int(a) for e in eids for a in (work["edges"][e]["a"], work["edges"][e]["b"])}
    for v in sheet_v:
        work["vertices"][v]["pos"] = None
    notices = []
    if result.get("projection") is not None and vids is not None:
        # the path folds the pattern projected onto flat-foldability: the design takes its
        # coordinates (moved by a rounding error), so that the start shape closes on it
        xy = np.asarray(result["cp"].vertices_coords, dtype=float)[:, :2]
        for i, v in enumerate(vids):
            work["vertices"][v]["x"], work["vertices"][v]["y"] = (float(xy[i, 0]),
                                                                  float(xy[i, 1]))
        p = result["projection"]
        notices.append(f"the pattern was projected onto flat-foldability first (vertices "
                       f"moved by at most {p['moved']:.3g}; residual {p['residual_before']:.2g}"
                       f" -> {p['residual_after']:.2g}) so that a rigid path exists")
    design.notices = list(notices)
    design._commit(work)  # one undo step, like an edit op
    return {"ok": True, "revision": design.revision, "percent": float(percent),
            "residual": res, "notices": notices}


class FoldPaths:
    """The rigid path of a session's sheet, computed once per sheet and targets.

    :meth:`get` returns the cached result for the design as it is, or asks the one
    background thread to compute it (the latest design wins: paths of designs edited away
    while waiting are not computed) and returns ``None`` (ask again).  Edits that only
    change the start angles (the slider's own) keep the path.
    """

    def __init__(self, session):
        self.session = session
        self._cond = threading.Condition()
        self._cache: dict[tuple, dict] = {}
        self._wanted = None
        self._worker: threading.Thread | None = None
        self.computed = 0
        self._last: tuple | None = None  # (angle, key, result) of the last answer given

    def last(self):
        """``(result, eids)`` of the last path given out, if the design still has its sheet
        and targets (else None); computes nothing."""
        if self._last is None:
            return None
        angle, key, result = self._last
        inputs = self.inputs(angle)
        return (result, inputs[3]) if inputs[4] == key else None

    def inputs(self, angle: float | None):
        with self.session.lock:
            return fold_targets(self.session.design, angle)

    def get(self, angle: float | None = None, *, wait: float = 0.0):
        """``(result or None, inputs)``; ``wait`` seconds for a computation under way."""
        cp, targets, vids, eids, key = inputs = self.inputs(angle)
        deadline = time.monotonic() + wait
        with self._cond:
            if key not in self._cache:
                self._wanted = (key, cp, targets)
                if self._worker is None:
                    self._worker = threading.Thread(target=self._work, daemon=True,
                                                    name="fold-path")
                    self._worker.start()
            while key not in self._cache and (left := deadline - time.monotonic()) > 0:
                self._cond.wait(left)
            out = self._cache.get(key)
            if out is not None:
                self._last = (angle, key, out)
            return out, inputs

    def _work(self) -> None:
        while True:
            with self._cond:
                job, self._wanted = self._wanted, None
                if job is None:
                    self._worker = None
                    return
            key, cp, targets = job
            if key in self._cache:
                continue
            try:
                out = fold_path(cp, targets)
            except Exception as exc:  # noqa: BLE001 - reported to the page, not raised
                out = {"method": "simulation", "reason": f"rigid path failed: {exc}"}
            with self._cond:
                if len(self._cache) > 8:
                    self._cache.clear()
                self._cache[key] = out
                self.computed += 1
                self._cond.notify_all()


def describe(result: dict | None) -> dict[str, Any]:
    """What the page shows about the path (JSON)."""
    if result is None:
        return {"state": "computing", "message": "computing the rigid folding path..."}
    if result["method"] == "rigid":
        path = result["path"]
        return {"state": "rigid", "reached": result["reached"],
                "driven_edge": result.get("driven_id"), "seconds": result.get("seconds"),
                "residual": float(np.max(path.residuals)),
                "projection": result.get("projection"),
                "message": f"rigid folding path (driving one crease; {len(path.parameter)} "
                           f"samples, reaches {result['reached']:g} % of the targets)"
                           + (f"; the pattern is first projected onto flat-foldability "
                              f"(vertices move by at most {result['projection']['moved']:.3g})"
                              if result.get("projection") else "")}
    return {"state": "simulation", "message": "no rigid path: the slider folds by the "
            "simulation (springs at the percent; press Run). " + result.get("reason", "")}
