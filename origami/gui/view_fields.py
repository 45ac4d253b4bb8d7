"""Fields the GUI colours the 3D sheet with: membrane strain per triangle, fold-angle error per
crease, and the recorded values the page plots (energies).

Membrane strain
---------------
The Green-Lagrange strain ``E = (F'F - I) / 2`` of each triangle against the rest mesh
(:func:`origami.sim.fields.membrane_strain`, the simulation's start shape, from which the
flex takes its rest lengths).  The page shows ``max |principal strain|`` (dimensionless):
zero for a rigid motion, ``((1 + s)^2 - 1) / 2`` for a stretch by ``s``.

Fold-angle error
----------------
Each crease's fold angle (:func:`origami.pattern.geometry.fold_angles`, degrees, valley +)
minus its reference.  Where the sheet has a rigid-folding path (the fold slider's,
:mod:`origami.gui.folding`) the reference is rigid theory's prediction (``rigid``): the
closed rigid state whose driven crease has the simulated angle of that crease
(:func:`rigid_reference`), so the map shows how far the simulated sheet is from ideal
rigid folding at the same stage.  Elsewhere it is the edge's target angle (``target``: the
angle the file asks for, e.g. an Origami Simulator SVG's opacity) where it has one, else
the rest angle of its fold spring (``rest``, the start angle for free folds).  The error is
wrapped into (-180, 180].

Crease ribbons
--------------
A crease is drawn as a band along it on both of its triangles: :func:`crease_ribbons` gives
each crease's vertex pair and the apex of the triangle on either side (-1 where there is
none).

Examples
--------
>>> X = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
>>> triangle_strain(X, X * [1.1, 1, 1], [[0, 1, 2]]).round(6).tolist()
[0.105]
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from origami.pattern.geometry import edge_triangle_pairs, fold_angles
from origami.sim.fields import membrane_strain

__all__ = ["FIELD_INFO", "crease_error", "crease_ribbons", "rigid_reference", "run_fields",
           "triangle_strain"]

#: What the page's legend says about each field: label, unit, colour scale.
FIELD_INFO = {
    "strain": {"label": "membrane strain (max |principal|, Green-Lagrange)", "unit": "%",
               "scale": 100.0, "diverging": False},
    "fold_error": {"label": "fold-angle error (simulated - rigid prediction, target or rest)",
                   "unit": "deg", "scale": 1.0, "diverging": True},
}


def triangle_strain(reference, positions, triangles) -> np.ndarray:
    """Largest principal Green-Lagrange strain magnitude of each triangle.

    Parameters
    ----------
    reference : (V, 3) float
        Rest mesh.
    positions : (V, 3) float
        Current shape.
    triangles : (T, 3) int

    Returns
    -------
    (T,) float
        ``max(|e1|, |e2|)`` of the principal strains (dimensionless).

    Examples
    --------
    A rigid rotation does not strain:

    >>> X = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> R = np.array([[0., -1, 0], [1, 0, 0], [0, 0, 1]])
    >>> float(triangle_strain(X, X @ R.T, [[0, 1, 2]])[0]) < 1e-12
    True
    """
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if not len(t):
        return np.zeros(0)
    _, principal = membrane_strain(np.asarray(reference, dtype=float),
                                   np.asarray(positions, dtype=float), t)
    return np.abs(principal).max(axis=1)


def crease_error(positions, triangles, creases, reference_deg) -> tuple[np.ndarray, np.ndarray]:
    """Fold angle and its error against a reference angle, per crease (degrees).

    Parameters
    ----------
    positions : (V, 3) float
    triangles : (T, 3) int
        Counter-clockwise in the flat crease pattern.
    creases : (N, 2) int
        Vertex pairs of the creases.
    reference_deg : (N,) float
        Target (or rest) angle of each crease, degrees, valley +.

    Returns
    -------
    angle : (N,) float
        Degrees, valley + (NaN for an edge without two triangles).
    error : (N,) float
        ``angle - reference`` wrapped into (-180, 180].

    Examples
    --------
    A valley folded to 90 degrees against a target of 120:

    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> a, err = crease_error(x, [[0, 1, 2], [1, 0, 3]], [[0, 1]], [120.0])
    >>> a.round(6).tolist(), err.round(6).tolist()
    ([90.0], [-30.0])
    """
    e = np.asarray(creases, dtype=np.int64).reshape(-1, 2)
    ref = np.asarray(reference_deg, dtype=float).reshape(-1)
    if len(ref) != len(e):
        raise ValueError(f"{len(e)} creases but {len(ref)} reference angles")
    if not len(e):
        return np.zeros(0), np.zeros(0)
    a = np.degrees(fold_angles(np.asarray(positions, dtype=float), triangles, e))
    d = a - ref
    err = d - 360.0 * np.ceil((d - 180.0) / 360.0)  # into (-180, 180]
    return a, err


def rigid_reference(result: dict, eids: list, fold_eids: list, angle_deg) -> np.ndarray | None:
    """Rigid theory's angle of every crease at the stage the simulated sheet has reached.

    Parameters
    ----------
    result : dict
        A rigid path (:func:`origami.gui.folding.fold_path`, ``method`` ``"rigid"``).
    eids : list of int
        Design edge id of each edge of the path's sheet.
    fold_eids : list of int
        Design edge id of each crease of the simulated mesh (-1: none).
    angle_deg : (N,) float
        Simulated fold angle of each crease, degrees.

    Returns
    -------
    (N,) float or None
        Degrees (NaN for creases off the path's sheet); None when the driven crease is not
        among the simulated creases or the rigid state does not close.
    """
    from origami.gui.folding import closed_state_at
    from origami.tolerances import CLOSURE_ATOL

    driven = eids[result["driven"]]
    ang = np.asarray(angle_deg, dtype=float).reshape(-1)
    js = [j for j, e in enumerate(fold_eids) if e == driven and np.isfinite(ang[j])]
    target = math.degrees(result["target"])
    if not js or target == 0.0:
        return None
    pct = float(np.clip(100.0 * float(np.mean(ang[js])) / target, 0.0, result["reached"]))
    th, _, res = closed_state_at(result, pct)
    if not res <= 1e3 * CLOSURE_ATOL:
        return None
    where = {e: i for i, e in enumerate(eids)}
    return np.array([math.degrees(th[where[e]]) if e in where and np.isfinite(th[where[e]])
                     else np.nan for e in fold_eids])


def crease_ribbons(triangles, creases) -> np.ndarray:
    """Each crease's two vertices and the apex of the triangle on either side.

    Parameters
    ----------
    triangles : (T, 3) int
    creases : (N, 2) int

    Returns
    -------
    (N, 4) int
        ``[a, b, c, d]``: the crease ``a-b``, ``c`` and ``d`` the third vertices of its two
        triangles (-1 for a side without one).

    Examples
    --------
    >>> crease_ribbons([[0, 1, 2], [1, 0, 3]], [[0, 1]]).tolist()
    [[0, 1, 2, 3]]
    """
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    e = np.asarray(creases, dtype=np.int64).reshape(-1, 2)
    out = np.full((len(e), 4), -1, dtype=np.int64)
    if not len(e):
        return out
    out[:, :2] = e
    pairs = edge_triangle_pairs(t, e)
    for side in (0, 1):
        k = pairs[:, side]
        ok = k >= 0
        tri = t[k[ok]]
        # the vertex of the triangle that is neither end of the crease
        apex = np.where((tri != e[ok, :1]) & (tri != e[ok, 1:]), tri, -1).max(axis=1)
        out[np.flatnonzero(ok), 2 + side] = apex
    return out


def _finite_list(x: np.ndarray, digits: int = 9) -> list:
    """A float array as a JSON list (NaN -> None)."""
    x = np.asarray(x, dtype=float)
    return [None if not np.isfinite(v) else round(float(v), digits) for v in x]


def run_fields(session: Any) -> dict[str, Any]:
    """The fields of the run the page shows (its last frame), for ``GET /api/run_fields``.

    Returns ``{"available": False, "message"}`` without a run; else ``time``, ``seq``,
    ``strain`` (T,), the creases (``creases`` (N, 4) from :func:`crease_ribbons`,
    ``fold_angle``, ``reference``, ``reference_kind`` ("target" or "rest"), ``fold_error``,
    all degrees), ``energy`` (J: kinetic, fold springs, MuJoCo's potential when recorded),
    ``info`` (:data:`FIELD_INFO`) and each field's ``range``.

    Parameters
    ----------
    session : origami.gui.session.GuiSession
    """
    from origami.gui.simulation import decode_frame

    runner = session.sim
    sim, hello, frame = runner.sim, runner._hello, runner._last_frame
    if sim is None or hello is None or frame is None:
        return {"available": False, "message": "no run to show; press Run"}
    d = decode_frame(frame)
    built = sim.built
    x = d["positions"]
    tri = np.asarray(built.mesh.triangles, dtype=np.int64)
    strain = triangle_strain(built.start, x, tri)
    fold = np.asarray(built.fold_edges, dtype=np.int64)
    creases = np.asarray(built.mesh.pattern.edges_vertices, dtype=np.int64)[fold]
    rest = np.degrees(np.asarray(built.fold_rest, dtype=float)).reshape(-1)
    reference, kinds = rest.copy(), ["rest"] * len(fold)
    with session.lock:  # the design's targets now (an edit may be under way)
        edges = session.design.doc["edges"]
        revision = session.design.revision
        for k, eid in enumerate(hello["fold_edges"]):
            target = edges.get(eid, {}).get("target") if eid >= 0 else None
            if target is not None and np.isfinite(target):
                reference[k], kinds[k] = float(target), "target"
    angle, _ = crease_error(x, tri, creases, reference)
    paths = getattr(session, "fold_paths", None)
    last = paths.last() if paths is not None else None
    if last is not None and last[0]["method"] == "rigid":
        rigid = rigid_reference(last[0], last[1], list(hello["fold_edges"]), angle)
        if rigid is not None:
            for k in np.flatnonzero(np.isfinite(rigid)):
                reference[k], kinds[k] = float(rigid[k]), "rigid"
    angle, err = crease_error(x, tri, creases, reference)
    energy: dict[str, float] = {}
    with runner._lock:  # the stepping thread holds it while it steps
        if runner.sim is sim:
            energy = {k: float(v) for k, v in sim.energies().items()}
            energy_time = float(sim.time)
    ranges = {"strain": [0.0, float(np.max(strain, initial=0.0))],
              "fold_error": [float(np.nanmin(err, initial=0.0)),
                             float(np.nanmax(err, initial=0.0))]}
    return {"available": True, "time": float(d["time"]), "seq": int(d["seq"]),
            "revision": hello["revision"], "current": hello["revision"] == revision,
            "strain": _finite_list(strain, 12), "creases": crease_ribbons(tri, creases).tolist(),
            "fold_edges": list(hello["fold_edges"]), "fold_angle": _finite_list(angle, 6),
            "reference": _finite_list(reference, 6), "reference_kind": kinds,
            "fold_error": _finite_list(err, 6), "energy": energy,
            "energy_time": energy_time if energy else None,
            "info": FIELD_INFO, "range": ranges}
