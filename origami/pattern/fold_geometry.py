"""Geometry of FOLD files as read: flat 3D sheets turned into the plane, folded-state checks.

Helpers of :mod:`origami.pattern.fold_io` (its module docstring states the rules):
:func:`plane_frame` and :func:`flatten_to_plane` take a 3D vertex set lying in one plane to
the xy plane by a proper rotation; :func:`has_coincident`, :func:`edges_cross` and
:func:`validate_folded` decide whether a frame is a folded state and check it;
:func:`signed_areas` gives shoelace areas of ragged faces.

>>> plane_frame([0.0, 0.0, 2.0]).tolist()
[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
"""

from __future__ import annotations

import math

import numpy as np

from origami.pattern.model import refuse_finite_coordinates, refuse_zero_length, validate_arrays
from origami.tolerances import COINCIDENT_RTOL, GEOMETRY_RTOL, scaled

__all__ = [
    "edges_cross",
    "flatten_to_plane",
    "has_coincident",
    "plane_frame",
    "signed_areas",
    "validate_folded",
]


#: Relative tolerance for an identically zero coordinate axis (as in ``CreasePattern.is_flat``).
_FLAT_RTOL = GEOMETRY_RTOL


#: Relative tolerance for coincident vertices (as in ``validate_arrays``).
_DUP_RTOL = COINCIDENT_RTOL


def plane_frame(normal: np.ndarray) -> np.ndarray:
    """Rows ``u, w, n``: a proper rotation taking the unit ``normal`` to ``+z``.

    The sign of ``n`` makes its largest component (the first of equal ones) positive;
    ``u`` is the x axis projected into the plane, or the y axis when ``n`` is closest to x;
    ``w = n x u``.  For ``n = +z, +y, +x`` this gives the maps ``(x, y)``, ``(x, -z)`` and
    ``(y, z)`` of the axis-aligned cases.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    k = int(np.argmax(np.abs(n)))
    if n[k] < 0:
        n = -n
    axis = np.eye(3)[1 if k == 0 else 0]
    u = axis - (axis @ n) * n
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    return np.array([u, w, n])


def flatten_to_plane(v: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Map a 3D vertex set lying in one plane to the xy plane by a proper rotation.

    Returns the (V, 2) coordinates and the rotation (rows ``u, w, n``; the 2D point is
    ``(p . u, p . w)``), or ``v`` itself and ``None`` when the set is not planar to
    ``_FLAT_RTOL`` of its diameter (largest distance from the best plane).
    """
    if v.shape[1] == 2 or len(v) == 0:
        return v, None
    scale = float(np.linalg.norm(np.ptp(v, axis=0)))
    tol = scaled(_FLAT_RTOL, scale)
    zero = np.abs(v).max(axis=0) <= tol
    # identically zero axes: the exact special cases of the rule in plane_frame
    if zero[2]:
        return v[:, :2].copy(), np.eye(3)
    if zero[1]:
        return np.column_stack([v[:, 0], 0.0 - v[:, 2]]), plane_frame([0.0, 1.0, 0.0])
    if zero[0]:
        return np.column_stack([v[:, 1], v[:, 2]]), plane_frame([1.0, 0.0, 0.0])
    if len(v) < 3:
        return v, None
    centred = v - v.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[-1] > tol * math.sqrt(len(v)):  # the RMS distance already exceeds tol
        return v, None
    normal = vt[-1]
    if np.abs(centred @ normal).max() > tol:
        return v, None
    rot = plane_frame(normal)
    return v @ rot[:2].T, rot


def edges_cross(v2: np.ndarray, e: np.ndarray) -> bool:
    """True if some edges cross (overlapping layers of a flat-folded state)."""
    from origami.pattern.planarize import find_crossings

    ok = len(e) == 0 or (e.min() >= 0 and e.max() < len(v2))
    return bool(ok and len(find_crossings(v2, e)))


def has_coincident(v: np.ndarray) -> bool:
    if len(v) < 2:
        return False
    from scipy.spatial import cKDTree

    scale = float(np.linalg.norm(np.ptp(v, axis=0)))
    return cKDTree(v).query_pairs(_DUP_RTOL * scale, output_type="ndarray").shape[0] > 0


def signed_areas(v2: np.ndarray, faces) -> np.ndarray:
    """Shoelace areas of ragged faces, vectorised."""
    if not faces:
        return np.zeros(0)
    lengths = np.fromiter((len(f) for f in faces), dtype=np.int64, count=len(faces))
    idx = np.fromiter((x for f in faces for x in f), dtype=np.int64, count=int(lengths.sum()))
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    nxt = np.arange(len(idx)) + 1
    ends = starts + lengths
    nxt[ends - 1] = starts
    p, q = v2[idx], v2[idx[nxt]]
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    return 0.5 * np.add.reduceat(cross, starts)


def validate_folded(v, e, a, f, faces, source):
    """validate_arrays without the coincident-vertex check (a folded state may touch)."""
    refuse_finite_coordinates(v, source=source)
    # distinct stand-in positions: every other check of validate_arrays applies unchanged
    proxy = np.column_stack([np.arange(len(v), dtype=float), np.zeros((len(v), 2))])
    validate_arrays(proxy, e, a, f, faces, source=source)
    if len(e):
        scale = float(np.linalg.norm(np.ptp(v, axis=0)))
        lengths = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
        refuse_zero_length(e, lengths <= _DUP_RTOL * scale, source=source)
