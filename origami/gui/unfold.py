"""Unfold a folded form into its flat crease pattern (face by face, across shared edges).

A folded FOLD (3D coordinates, or a flat-folded state whose vertices coincide) describes the
paper after folding; the GUI edits the crease pattern, so it lays the faces flat again: the
first face in its own plane, then every face that shares an edge with a placed face, its
vertices placed by their distances along and across that edge (on the face's own side of
it, given by the faces' common orientation).  Faces are rigid in a folded form, so this is
an isometry of each face; where two routes place a vertex differently the form is not
developable and :func:`unfold` refuses it.

Examples
--------
>>> from origami.pattern.library import miura_ori
>>> flat, folded = miura_ori(m=2, n=2), miura_ori(m=2, n=2, fold_angle=60)
>>> xy = unfold(folded)
>>> d = lambda p: np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=-1)
>>> bool(np.allclose(d(xy), d(flat.vertices_coords), atol=1e-9))
True
"""

from __future__ import annotations

from collections import deque

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import CreasePattern
from origami.tolerances import GEOMETRY_RTOL, scaled

__all__ = ["unfold"]


def unfold(cp: CreasePattern, *, rtol: float = 1e-6) -> np.ndarray:
    """(V, 2) float: flat crease-pattern coordinates of a folded pattern.

    Parameters
    ----------
    cp : CreasePattern
        A folded form with ``faces_vertices`` (consistently oriented) over all vertices.
    rtol : float
        Relative disagreement (x the pattern size) allowed between two placements of one
        vertex reached through different faces.

    Returns
    -------
    (V, 2) float
        Coordinates; the first face keeps its orientation (counter-clockwise seen from the
        side its normal points to).

    Raises
    ------
    PatternError
        No faces, faces not connected, a vertex on no face, or a form that is not
        developable (two placements of a vertex disagree).
    """
    x = np.asarray(cp.vertices_coords, dtype=float)
    if x.shape[1] == 2:
        x = np.column_stack([x, np.zeros(len(x))])
    faces = [list(map(int, f)) for f in (cp.faces_vertices or ())]
    if not faces:
        raise PatternError("a folded form needs faces_vertices to be unfolded")
    size = float(np.linalg.norm(np.ptp(x, axis=0)))
    tol = scaled(rtol, size)
    degenerate = scaled(GEOMETRY_RTOL, size)
    edge_faces: dict[frozenset, list[tuple[int, int, int]]] = {}
    for fi, f in enumerate(faces):
        for k in range(len(f)):
            a, b = f[k], f[(k + 1) % len(f)]
            edge_faces.setdefault(frozenset((a, b)), []).append((fi, a, b))
    out = np.full((len(x), 2), np.nan)
    placed_face = np.zeros(len(faces), dtype=bool)
    for root in range(len(faces)):
        if placed_face[root]:
            continue
        if root > 0:
            raise PatternError("the faces are not connected across edges; cannot unfold",
                               element=f"face {root}")
        _place_first(x, faces[0], out, degenerate)
        placed_face[0] = True
        queue = deque([0])
        while queue:
            fi = queue.popleft()
            f = faces[fi]
            for k in range(len(f)):
                a, b = f[k], f[(k + 1) % len(f)]
                for gi, ga, gb in edge_faces[frozenset((a, b))]:
                    if placed_face[gi]:
                        continue
                    _place_across(x, faces[gi], ga, gb, out, tol, degenerate, gi)
                    placed_face[gi] = True
                    queue.append(gi)
    missing = np.flatnonzero(np.isnan(out[:, 0]))
    if len(missing):
        raise PatternError("is on no face; cannot unfold", element=f"vertex {missing[0]}")
    return out


def _place_first(x: np.ndarray, f: list[int], out: np.ndarray, degenerate: float) -> None:
    p = x[f]
    n = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)  # Newell normal
    nn = float(np.linalg.norm(n))
    if nn <= degenerate * degenerate:
        raise PatternError("has no area; cannot unfold", element="face 0")
    n /= nn
    e1 = p[1] - p[0]
    e1 -= n * (e1 @ n)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    rel = p - p[0]
    out[f] = np.column_stack([rel @ e1, rel @ e2])


def _place_across(x, f, a, b, out, tol, degenerate, fi) -> None:
    """Place face ``f`` whose directed edge a -> b is already placed (interior on its left)."""
    pa, pb = x[a], x[b]
    d3 = pb - pa
    length = float(np.linalg.norm(d3))
    if length <= degenerate:
        raise PatternError("has a zero-length edge; cannot unfold", element=f"face {fi}")
    u3 = d3 / length
    qa, qb = out[a], out[b]
    d2 = qb - qa
    l2 = float(np.linalg.norm(d2))
    if abs(l2 - length) > tol:
        raise PatternError(f"edge {a}-{b} has length {length:g} here and {l2:g} where it was "
                           "placed: the form is not developable", element=f"face {fi}")
    u2 = d2 / l2
    left = np.array([-u2[1], u2[0]])
    p = x[f]
    n = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)  # Newell normal: f is CCW about it
    nn = float(np.linalg.norm(n))
    if nn <= degenerate * degenerate:
        raise PatternError("has no area; cannot unfold", element=f"face {fi}")
    inward = np.cross(n / nn, u3)  # in the face's plane, to the left of a -> b
    for w in f:
        rel = x[w] - pa
        along = float(rel @ u3)
        across = float(rel @ inward)
        q = qa + along * u2 + across * left
        if np.isnan(out[w, 0]):
            out[w] = q
        elif (gap := float(np.linalg.norm(out[w] - q))) > tol:
            raise PatternError(f"vertex {w} unfolds to two places {gap:.3g} apart: the form "
                               "is not developable", element=f"face {fi}")
