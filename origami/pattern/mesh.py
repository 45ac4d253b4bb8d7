"""Triangulation of the faces of a crease pattern, refinement and triangle quality.

:func:`triangulate` replaces every face by triangles that exactly tile it: without
refinement by :func:`~origami.pattern.face_triangulation.split_faces` (triangles kept,
quadrilaterals split along their Delaunay diagonal, other polygons by GEOS's constrained
Delaunay triangulation, no vertex added); with ``max_area`` / ``min_angle`` by
:func:`~origami.pattern.mesh_refinement.refine_faces` (optionally split edges, lattice
Steiner points, Ruppert-style circumcentre insertion).  :func:`triangle_quality` measures the
result.

Folded (3D) patterns are triangulated in the plane of each face (faces must be planar).
Original vertices and edges keep their indices; added edges come after them with
assignment ``J`` and fold angle 0; ``metadata["origami:faces_parent"]`` gives the original
face of every triangle.

:func:`face_normals` and :func:`face_triangles` live in
:mod:`origami.pattern.face_triangulation` and are re-exported here (their old import path).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from origami.errors import PatternError
from origami.pattern.face_triangulation import (
    cdt_polygon as _cdt_polygon,  # noqa: F401  (old private path, used by tests)
)
from origami.pattern.face_triangulation import (
    checked_normals,
    face_edge_keys,
    face_normals,
    face_triangles,
    split_faces,
)
from origami.pattern.face_triangulation import (
    cross2 as _cross2,  # noqa: F401  (old private path, used by tests)
)
from origami.pattern.int_arrays import isin_ints, unique_ints
from origami.pattern.model import CreasePattern
from origami.tolerances import GEOMETRY_RTOL

__all__ = ["face_normals", "face_triangles", "triangle_quality", "triangulate"]


def triangulate(
    cp: CreasePattern,
    *,
    max_area: float | None = None,
    min_angle: float | None = None,
    split_edges: bool = False,
    atol: float | None = None,
    max_points: int = 100000,
) -> CreasePattern:
    """Constrained Delaunay triangulation of every face.

    Parameters
    ----------
    cp : CreasePattern
        With faces (they are built with :func:`~origami.pattern.faces.with_faces` when
        missing, which needs a flat pattern).  Faces must be planar.
    max_area : float, optional
        Refine until no triangle is larger (same units as the coordinates): Steiner
        points on a triangular lattice of that size inside each face, Delaunay
        triangulated, then circumcentres (or centroids) of remaining large triangles.
    min_angle : float, optional
        Refine towards triangles with no angle below this (degrees, at most 34) by
        inserting circumcentres of sharp triangles that fall inside the face without
        encroaching on a face side: best effort, since a face corner sharper than
        ``min_angle`` stays and, without ``split_edges``, long sides next to small
        triangles leave slivers.
    split_edges : bool
        With refinement, subdivide every edge longer than the target size into equal
        pieces (new vertices appended).  Edge ``k`` is then its first piece, the other
        pieces follow the original edges with the same assignment and fold angle, and
        ``metadata["origami:edges_parent"]`` maps every edge to its original edge (-1 for
        joins).  Without it, original edges are never split.
    atol : float, optional
        Length tolerance (planarity of faces, degenerate triangles); default ``1e-9``
        times the pattern size.
    max_points : int
        Cap on the Steiner points added per face by refinement (a lattice far larger
        raises :class:`~origami.errors.PatternError`).

    Returns
    -------
    CreasePattern
        Triangulated: vertices ``0..V-1`` and edges ``0..E-1`` unchanged (Steiner points
        appended), added edges ``J`` with fold angle 0, counter-clockwise triangles, and
        ``metadata["origami:faces_parent"]`` (list of int, one per triangle).

    Raises
    ------
    PatternError
        For a degenerate (zero-area) or non-planar face, or a face that repeats a vertex.

    Examples
    --------
    An L-shaped (non-convex) face:

    >>> cp = CreasePattern([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0]], "BBBBBB",
    ...                    faces_vertices=[[0, 1, 2, 3, 4, 5]])
    >>> tri = triangulate(cp)
    >>> tri.num_faces, tri.edges_assignment[6:].tolist(), tri.metadata["origami:faces_parent"]
    (4, ['J', 'J', 'J'], [0, 0, 0, 0])
    >>> round(triangle_quality(tri)["area"], 12)
    3.0
    """
    from origami.pattern.faces import with_faces

    cp = with_faces(cp, atol=atol)
    faces = cp.faces_vertices
    x = cp.vertices_coords
    scale = cp.scale
    tol = GEOMETRY_RTOL * scale if atol is None else float(atol)
    if min_angle is not None and not 0 < float(min_angle) <= 34.0:
        raise PatternError(f"min_angle must be in (0, 34] degrees, got {min_angle!r}")
    if max_area is not None and not float(max_area) > 0:
        raise PatternError(f"max_area must be positive, got {max_area!r}")
    refine = max_area is not None or min_angle is not None
    if not faces:
        meta = dict(cp.metadata)
        meta["origami:faces_parent"] = []
        return dataclasses.replace(cp, faces_vertices=[], metadata=meta, validate=False)
    if refine:
        from origami.pattern.mesh_refinement import refine_faces  # (only to refine)

        normals = checked_normals(x, faces, scale, cp.source)
        return _assemble(cp, *refine_faces(cp, normals, max_area, min_angle, split_edges, tol,
                                           max_points))
    tris, parent = split_faces(x, faces, scale, tol, cp.source)
    return _assemble(cp, x, cp.edges_vertices, cp.edges_assignment, cp.edges_foldAngle, tris,
                     parent, face_edge_keys(faces, len(x)), None)


def _assemble(cp, coords, base_e, base_a, base_f, tris, parent, side_keys, edges_parent):
    """The triangulated pattern: base edges first, then the joins (J, fold angle 0)."""
    nall = len(coords)
    key_base = np.sort(base_e, axis=1)
    kbase = key_base[:, 0] * nall + key_base[:, 1]
    te = np.sort(np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    kt = unique_ints(te[:, 0] * nall + te[:, 1])
    knew = kt[~isin_ints(kt, kbase)]
    e_new = np.column_stack([knew // nall, knew % nall])
    missing = side_keys[~isin_ints(side_keys, kt)]
    if len(missing):  # pragma: no cover - guarded by construction
        raise PatternError(f"triangulation lost face edge {divmod(int(missing[0]), nall)}",
                           source=cp.source)
    edges = np.vstack([base_e, e_new]) if len(e_new) else base_e
    assign = np.concatenate([base_a, np.full(len(e_new), "J")])
    fold = np.concatenate([base_f, np.zeros(len(e_new))])
    meta = {k: val for k, val in cp.metadata.items()
            if not (k.startswith("faces_") or k.endswith("_faces") or k == "faceOrders")}
    meta["origami:faces_parent"] = np.asarray(parent).tolist()
    if edges_parent is not None:
        meta["origami:edges_parent"] = list(edges_parent) + [-1] * len(e_new)
    # an int array (not a list of lists): the pattern converts it to tuples in one C call
    return CreasePattern(coords, edges, assign, fold, np.asarray(tris, dtype=np.int64),
                         metadata=meta, source=cp.source, validate=False)


def triangle_quality(cp: CreasePattern) -> dict:
    """Quality figures of a triangulated pattern.

    Parameters
    ----------
    cp : CreasePattern
        With triangular faces (e.g. from :func:`triangulate`).

    Returns
    -------
    dict
        ``min_angle`` (smallest angle of any triangle, degrees), ``max_angle``,
        ``mean_min_angle``, ``per_face_min_angle`` (list, degrees, one per original face
        when ``origami:faces_parent`` is known, else per triangle), ``aspect_ratio_max``
        and ``aspect_ratio_mean`` (longest side over the height onto it, times
        ``sqrt(3) / 2`` so an equilateral triangle has 1), ``min_area``, ``area`` (total)
        and ``triangles``.

    Examples
    --------
    >>> from origami.pattern.library import triangulated_grid
    >>> q = triangle_quality(triangulated_grid(2))
    >>> round(q["min_angle"], 9), round(q["max_angle"], 9), q["triangles"]
    (45.0, 90.0, 8)
    """
    if not cp.is_triangulated:
        raise PatternError("triangle_quality needs triangular faces: call triangulate first",
                           source=cp.source)
    t = np.array(cp.faces_vertices, dtype=np.int64).reshape(-1, 3)
    x = cp.vertices_coords
    from origami.pattern.mesh_refinement import triangle_stats

    area, min_ang, ls = triangle_stats(x, t)
    a, b, c = x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]
    angles = []
    for p0, p1, p2 in ((a, b, c), (b, c, a), (c, a, b)):
        u, v = p1 - p0, p2 - p0
        angles.append(np.degrees(np.arctan2(np.linalg.norm(np.cross(u, v), axis=1),
                                            np.einsum("ij,ij->i", u, v))))
    max_ang = np.max(angles, axis=0) if len(t) else np.zeros(0)
    with np.errstate(divide="ignore"):
        aspect = ls[:, 2] ** 2 / (2 * area) * (math.sqrt(3) / 2)
    parent = cp.metadata.get("origami:faces_parent")
    if parent is not None and len(parent) == len(t):
        par = np.asarray(parent, dtype=np.int64)
        nf = int(par.max(initial=-1)) + 1
        per = np.full(nf, np.inf)
        np.minimum.at(per, par, min_ang)
        per_face = per.tolist()
    else:
        per_face = min_ang.tolist()
    empty = not len(t)
    return {
        "triangles": int(len(t)),
        "min_angle": float("nan") if empty else float(min_ang.min()),
        "max_angle": float("nan") if empty else float(max_ang.max()),
        "mean_min_angle": float("nan") if empty else float(min_ang.mean()),
        "per_face_min_angle": per_face,
        "aspect_ratio_max": float("nan") if empty else float(aspect.max()),
        "aspect_ratio_mean": float("nan") if empty else float(aspect.mean()),
        "min_area": float("nan") if empty else float(area.min()),
        "area": float(area.sum()),
    }
