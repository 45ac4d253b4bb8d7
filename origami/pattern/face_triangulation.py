"""Triangles of planar polygon faces, adding no vertex: the unrefined path of ``triangulate``.

:func:`face_triangles` (and :func:`split_faces`, the same with the caller's scale) replaces
every face by triangles that exactly tile it:

* triangles pass through untouched;
* quadrilaterals (the bulk of tessellations) are split in one vectorised step along the
  diagonal that lies inside the face and satisfies the Delaunay criterion (the opposite
  angles sum to at most 180 degrees), which is their constrained Delaunay triangulation;
* other polygons go through GEOS's constrained Delaunay triangulation
  (:func:`cdt_polygon`, ``shapely.constrained_delaunay_triangles``), which respects the
  polygon edges, never puts a triangle outside a non-convex face and adds no vertices.

Folded (3D) faces are triangulated in their own plane (:func:`face_frames`); a face that is
not planar, of (nearly) zero area or not simple is refused, naming it.  The helpers
:func:`checked_normals`, :func:`check_planar_polygon`, :func:`face_edge_keys` and
:func:`cross2` are shared with :mod:`origami.pattern.mesh_refinement` and
:mod:`origami.pattern.mesh`.
"""

from __future__ import annotations

import itertools

import numpy as np

from origami.errors import PatternError
from origami.pattern.int_arrays import unique_ints
from origami.tolerances import GEOMETRY_RTOL, SHOELACE_RTOL

__all__ = [
    "cdt_polygon",
    "check_planar_polygon",
    "checked_normals",
    "cross2",
    "face_edge_keys",
    "face_frames",
    "face_normals",
    "face_triangles",
    "split_faces",
]


def _flatten(faces) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ragged faces as (flat vertex array, lengths, start offsets)."""
    lengths = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    flat = np.fromiter(itertools.chain.from_iterable(faces), dtype=np.int64,
                       count=int(lengths.sum()))
    starts = np.zeros(len(faces), dtype=np.int64)
    np.cumsum(lengths[:-1], out=starts[1:])
    return flat, lengths, starts


def _successor(lengths: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Index of the next corner of the same face in the flat array."""
    owner = np.repeat(np.arange(len(lengths)), lengths)
    pos = np.arange(int(lengths.sum()))
    return np.where(pos + 1 == starts[owner] + lengths[owner], starts[owner], pos + 1)


def face_normals(vertices: np.ndarray, faces) -> np.ndarray:
    """Newell normals of polygonal faces (length = twice the area for planar faces).

    Parameters
    ----------
    vertices : (V, 3) float
    faces : sequence of vertex cycles

    Returns
    -------
    (F, 3) float

    Examples
    --------
    >>> face_normals(np.array([[0., 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]]), [[0, 1, 2, 3]])
    array([[0., 0., 4.]])
    """
    x = np.asarray(vertices, dtype=float)
    if not len(faces):
        return np.zeros((0, 3))
    idx, lengths, starts = _flatten(faces)
    owner = np.repeat(np.arange(len(faces)), lengths)
    nxt = _successor(lengths, starts)
    origin = x[idx[starts]][owner]
    c = np.cross(x[idx] - origin, x[idx[nxt]] - origin)
    out = np.zeros((len(faces), 3))
    np.add.at(out, owner, c)
    return out


def face_frames(x: np.ndarray, faces, normals: np.ndarray):
    """Orthonormal in-plane axes of every face, with ``u x v`` along its normal.

    Parameters
    ----------
    x : (V, 3) float
    faces : sequence of vertex cycles
    normals : (F, 3) float
        Nonzero face normals (e.g. :func:`face_normals`).

    Returns
    -------
    u, v, n : (F, 3) float each
        ``u`` along the first side projected into the plane, ``n`` the unit normal.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> [a.tolist() for a in face_frames(x, [[0, 1, 2]], face_normals(x, [[0, 1, 2]]))]
    [[[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]]]
    """
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    first_edge = np.array([x[f[1]] - x[f[0]] for f in faces])
    u = first_edge - np.einsum("ij,ij->i", first_edge, n)[:, None] * n
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(n, u)
    return u, v, n


def cross2(u, v):
    """z component of the cross product of 2D vectors: ``u`` and ``v`` (..., 2) -> (...).

    Examples
    --------
    >>> float(cross2(np.array([1.0, 0.0]), np.array([0.0, 2.0])))
    2.0
    """
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def face_triangles(vertices, faces, *, atol: float | None = None,
                   source: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The triangles :func:`~origami.pattern.mesh.triangulate` makes of faces, as arrays.

    The same triangles in the same order as ``triangulate`` (without refinement) puts in
    ``faces_vertices``, for callers that only need them (counting): no crease pattern is
    built.

    Parameters
    ----------
    vertices : (V, 3) or (V, 2) float
    faces : sequence of vertex cycles (CCW), each with at least 3 vertices
    atol : float, optional
        Length tolerance (planarity); default ``GEOMETRY_RTOL`` times the diameter of the
        vertex bounding box.
    source : str, optional
        Named in error messages.

    Returns
    -------
    triangles : (T, 3) int
        Counter-clockwise, grouped by face in face order.
    parent : (T,) int
        The face of every triangle.

    Raises
    ------
    PatternError
        A degenerate, non-planar or non-simple face (naming it).

    Examples
    --------
    >>> t, parent = face_triangles([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2, 3]])
    >>> t.tolist(), parent.tolist()
    ([[0, 1, 2], [0, 2, 3]], [0, 0])
    """
    x = np.asarray(vertices, dtype=float)
    if x.ndim == 2 and x.shape[1] == 2:
        x = np.column_stack([x, np.zeros(len(x))])
    scale = float(np.linalg.norm(np.ptp(x, axis=0))) if len(x) else 0.0
    tol = GEOMETRY_RTOL * scale if atol is None else float(atol)
    if not len(faces):
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    return split_faces(x, faces, scale, tol, source)


def checked_normals(x, faces, scale, source):
    """Newell normals (:func:`face_normals`), refusing a face of (nearly) zero area.

    ``x`` (V, 3) float, ``faces`` vertex cycles, ``scale`` the pattern size, ``source`` named
    in the error.  Returns (F, 3) float; raises :class:`~origami.errors.PatternError` naming
    the first face whose area is at most ``SHOELACE_RTOL * scale**2``.

    Examples
    --------
    >>> checked_normals(np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]], 1.0, None)
    array([[0., 0., 1.]])
    """
    normals = face_normals(x, faces)
    nn = np.linalg.norm(normals, axis=1)
    # |Newell normal| is twice the area: zero area up to the round-off of the Newell sums
    degenerate = nn <= 2 * SHOELACE_RTOL * scale * scale
    if degenerate.any():
        k = int(np.flatnonzero(degenerate)[0])
        raise PatternError(f"has (nearly) zero area {nn[k] / 2:.3g}: cannot triangulate",
                           source=source, element=f"face {k}")
    return normals


def _quad_triangles(x, q, n, scale, source, quad_idx):
    """Both triangles of every quad (Q, 4): the inside diagonal with the Delaunay criterion.

    ``n`` (Q, 3) are the unit normals.  Returns ``(t1, t2)``, each (Q, 3).
    """
    pa, pb, pc, pd = (x[q[:, i]] for i in range(4))
    area_tol = SHOELACE_RTOL * scale * scale  # (twice) a corner triangle's area: round-off
    # one set of corner vectors for all orientations and angles (was: recomputed per call)
    ab, bc, cd, da = pb - pa, pc - pb, pd - pc, pa - pd
    ac, bd = pc - pa, pd - pb

    def orient(u, v):  # (u x v) . n
        return np.einsum("ij,ij->i", np.cross(u, v), n)

    ok_ac = (orient(ab, ac) > area_tol) & (orient(ac, -da) > area_tol)
    ok_bd = (orient(bc, bd) > area_tol) & (orient(bd, -ab) > area_tol)
    if not (ok_ac | ok_bd).all():
        k = int(quad_idx[np.flatnonzero(~(ok_ac | ok_bd))[0]])
        raise PatternError("is not a simple polygon (no diagonal lies inside it)",
                           source=source, element=f"face {k}")

    def angle(u, v):  # angle between u and v
        return np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), np.einsum("ij,ij->i", u, v))

    sum_bd = angle(bc, -ab) + angle(da, -cd)
    sum_ac = angle(ab, -da) + angle(cd, -bc)
    use_ac = ok_ac & (~ok_bd | (sum_bd <= sum_ac))
    t1 = np.where(use_ac[:, None], q[:, [0, 1, 2]], q[:, [1, 2, 3]])
    t2 = np.where(use_ac[:, None], q[:, [0, 2, 3]], q[:, [1, 3, 0]])
    return t1, t2


def split_faces(x, faces, scale, tol, source):
    """:func:`face_triangles` with the caller's length ``scale`` and tolerance ``tol``.

    ``x`` (V, 3) float, ``faces`` a non-empty sequence of vertex cycles.  Triangles are
    kept, quads split along their Delaunay diagonal, other polygons by :func:`cdt_polygon`.
    Returns ``(triangles (T, 3) int, parent (T,) int)``, grouped by face in face order.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> [a.tolist() for a in split_faces(x, [[0, 1, 2, 3]], 1.4, 1e-9, None)]
    [[[0, 1, 2], [0, 2, 3]], [0, 0]]
    """
    flat, lengths, starts = _flatten(faces)
    normals = checked_normals(x, faces, scale, source)
    nn = np.linalg.norm(normals, axis=1)
    nf = len(lengths)
    tri_idx = np.flatnonzero(lengths == 3)
    quad_idx = np.flatnonzero(lengths == 4)
    poly_idx = np.flatnonzero(lengths > 4)
    # triangles per face: 1 for a triangle, 2 for a quad, k - 2 otherwise; the output is
    # written in place, grouped by face in face order (no final sort)
    per = np.maximum(lengths - 2, 0)
    first = np.zeros(nf + 1, dtype=np.int64)
    np.cumsum(per, out=first[1:])
    tris = np.empty((int(first[-1]), 3), dtype=np.int64)
    parent = np.repeat(np.arange(nf, dtype=np.int64), per)
    if len(tri_idx):
        tris[first[tri_idx]] = flat[starts[tri_idx][:, None] + np.arange(3)]
    if len(quad_idx):
        q = flat[starts[quad_idx][:, None] + np.arange(4)]
        n = normals[quad_idx] / nn[quad_idx, None]
        _check_planar(source, scale, quad_idx, q, x, n, tol)
        t1, t2 = _quad_triangles(x, q, n, scale, source, quad_idx)
        tris[first[quad_idx]] = t1
        tris[first[quad_idx] + 1] = t2
    if len(poly_idx):
        pf = [faces[k] for k in poly_idx]
        u, v, n = face_frames(x, pf, normals[poly_idx])
        for row, k in enumerate(poly_idx):
            f = np.array(faces[k], dtype=np.int64)
            rel = x[f] - x[f[0]]
            check_planar_polygon(source, scale, k, rel, n[row], tol)
            p2 = np.column_stack([rel @ u[row], rel @ v[row]])
            t = cdt_polygon(p2, source, k, tol)
            tris[first[k]:first[k] + len(t)] = f[t]
    return tris, parent

def face_edge_keys(faces, nall: int) -> np.ndarray:
    """Sorted unique keys ``lo * nall + hi`` of the sides of ``faces`` (``nall`` vertices).

    Examples
    --------
    >>> face_edge_keys([[0, 1, 2]], 3).tolist()
    [1, 2, 5]
    """
    a, lengths, starts = _flatten(faces)
    b = a[_successor(lengths, starts)]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return unique_ints(lo * nall + hi)


def _check_planar(source, scale, quad_idx, q, x, n, tol):
    d = np.abs(np.einsum("ijk,ik->ij", x[q] - x[q[:, :1]], n))
    bad = d.max(axis=1) > max(tol, GEOMETRY_RTOL * scale) * 1e3
    if bad.any():
        k = int(quad_idx[np.flatnonzero(bad)[0]])
        off = float(d.max(axis=1)[np.flatnonzero(bad)[0]])
        raise PatternError(f"is not planar (a vertex is {off:.3g} off its plane): cannot "
                           "triangulate it in its plane",
                           source=source, element=f"face {k}")


def check_planar_polygon(source, scale, k, rel, n, tol):
    """Refuse face ``k`` when a vertex is off its plane by more than ``1e3 x`` the tolerance.

    ``rel`` (n, 3) float are its vertices relative to its first one, ``n`` (3,) its normal
    (any length), ``tol`` the length tolerance (at least ``GEOMETRY_RTOL * scale`` is used).

    Examples
    --------
    >>> check_planar_polygon(None, 1.0, 0, np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0.1]]),
    ...                      np.array([0., 0, 1]), 1e-9)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: face 0: is not planar (a vertex is 0.1 off its plane): ...
    """
    d = np.abs(rel @ n) / np.linalg.norm(n)
    if d.max() > max(tol, GEOMETRY_RTOL * scale) * 1e3:
        raise PatternError(f"is not planar (a vertex is {d.max():.3g} off its plane): cannot "
                           "triangulate it in its plane", source=source, element=f"face {k}")


def cdt_polygon(p2: np.ndarray, source, k: int, tol: float) -> np.ndarray:
    """Constrained Delaunay triangles of a simple polygon, as local vertex indices (CCW).

    ``p2`` (n, 2) float is the polygon (face ``k`` of ``source`` in errors); GEOS may add no
    vertex (checked to ``tol``).  Returns (n - 2, 3) int.

    Examples
    --------
    >>> cdt_polygon(np.array([[0., 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]), None, 0,
    ...             1e-9).shape
    (4, 3)
    """
    import shapely
    from scipy.spatial import cKDTree

    poly = shapely.Polygon(p2)
    if not poly.is_valid:
        raise PatternError(f"is not a simple polygon ({shapely.is_valid_reason(poly)})",
                           source=source, element=f"face {k}")
    geoms = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
    coords = shapely.get_coordinates(geoms)  # 4 per triangle (closed ring)
    tree = cKDTree(p2)
    dist, idx = tree.query(coords)
    if dist.max(initial=0) > max(tol, 1e-12):
        raise PatternError("constrained Delaunay added a vertex", source=source,
                           element=f"face {k}")
    t = idx.reshape(-1, 4)[:, :3]
    area = cross2(p2[t[:, 1]] - p2[t[:, 0]], p2[t[:, 2]] - p2[t[:, 0]])
    t[area < 0] = t[area < 0][:, [0, 2, 1]]
    return t
