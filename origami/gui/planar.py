"""Planar geometry of the GUI's drawing: segment crossings, points on segments, containment.

Small vectorised helpers used by the edit operations to keep the drawing planar (split a new
edge where it crosses others, refuse moves that make edges cross, find what lies inside a
face).  Every predicate takes an explicit length tolerance ``tol``.

Examples
--------
>>> import numpy as np
>>> signed_area(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float))
1.0
>>> t, s = segment_hits(np.array([0.0, 0.0]), np.array([1.0, 1.0]),
...                     np.array([[0.0, 1.0]]), np.array([[1.0, 0.0]]), 1e-9)
>>> t.tolist(), s.tolist()
([0.5], [0.5])
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from origami.gui.requests import DesignError

__all__ = [
    "as_cycle",
    "contains",
    "cross2",
    "point_on_segments",
    "points_on_segment",
    "segment_hits",
    "signed_area",
]


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def segment_hits(p, q, a, b, tol):
    """Proper crossings of segment ``p q`` with segments ``a[i] b[i]``.

    Returns ``(t, s)`` arrays (parameters along ``p q`` and along each ``a b``), NaN where the
    segments do not cross at interior points of both.
    """
    d = q - p
    e = b - a
    den = cross2(d[None, :], e)
    ap = a - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross2(ap, e) / den
        s = cross2(ap, d[None, :]) / den
    ld = float(np.hypot(*d))
    le = np.hypot(e[:, 0], e[:, 1])
    ok = (np.abs(den) > tol * (ld + le) * 1e-3) & (t * ld > tol) & ((1 - t) * ld > tol)
    ok &= (s * le > tol) & ((1 - s) * le > tol)
    return np.where(ok, t, np.nan), np.where(ok, s, np.nan)


def points_on_segment(p, q, pts, tol):
    """Parameters t in (0, 1) of points lying on the interior of segment p q (NaN if not)."""
    d = q - p
    ld2 = float(d @ d)
    ld = math.sqrt(ld2)
    rel = pts - p
    t = (rel @ d) / ld2
    dist = np.abs(cross2(rel, d[None, :])) / ld
    ok = (dist <= tol) & (t * ld > tol) & ((1 - t) * ld > tol)
    return np.where(ok, t, np.nan)


def contains(poly: np.ndarray, pts: np.ndarray, tol: float) -> np.ndarray:
    """Points strictly inside a simple polygon (farther than ``tol`` from its boundary)."""
    import shapely

    if len(pts) == 0:
        return np.zeros(0, dtype=bool)
    shape = shapely.Polygon(poly)
    inner = shape.buffer(-tol) if tol > 0 else shape
    if inner.is_empty:
        return np.zeros(len(pts), dtype=bool)
    return np.asarray(shapely.contains_xy(inner, pts[:, 0], pts[:, 1]), dtype=bool)


def point_on_segments(p: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float):
    """Whether point p lies on the interior of each segment a[i] b[i]."""
    d = b - a
    ln = np.hypot(d[:, 0], d[:, 1])
    t = np.einsum("ij,ij->i", p - a, d) / (ln * ln)
    dist = np.abs(cross2(p - a, d)) / ln
    return (dist <= tol) & (t * ln > tol) & ((1 - t) * ln > tol)


def as_cycle(face: Any) -> list[int]:
    """Vertex indices of a face returned by the pattern module (a sequence or an object)."""
    for attr in ("vertices", "cycle", "faces_vertices"):
        if hasattr(face, attr) and not isinstance(face, list | tuple | np.ndarray):
            face = getattr(face, attr)
            break
    out = [int(i) for i in np.asarray(face).reshape(-1).tolist()]
    if len(out) < 3:
        raise DesignError(f"the pattern module returned a face with {len(out)} vertices")
    return out
