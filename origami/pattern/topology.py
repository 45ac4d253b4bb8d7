"""Topology of a crease pattern: boundary and interior vertices, components, holes, Euler.

Definitions
-----------
* A **boundary vertex** lies on a boundary edge (``B``, or a cut ``C``), including the
  edges around holes; every other vertex is **interior** (isolated vertices too).
* **Components** are the connected components of the graph ``(V, E)``; an isolated vertex
  is a component of its own.
* **Holes** (flat patterns) are the bounded faces of the plane graph enclosed by boundary
  edges on the inside of the sheet, as defined in :mod:`origami.pattern.faces`.  For a
  folded pattern with given faces, a hole is a boundary loop of the face complex beyond
  the one outer loop of each component that has faces.

Euler's formula
---------------
For a plane graph with ``c`` components, ``V - E + F_all = 1 + c`` when ``F_all`` counts
every face including the single unbounded one.  The bounded faces are the sheet faces and
the holes (a component drawn inside a hole leaves the hole one face, now with a hole of
its own), so with ``F`` counting sheet faces only

    V - E + F = c - h.

:func:`check_euler` verifies that identity for a pattern's ``faces_vertices``; it fails
for faces that do not tile the sheet (missing, duplicated or overlapping faces).
"""

from __future__ import annotations

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import ASSIGNMENTS, CreasePattern

__all__ = [
    "boundary_vertex_mask",
    "check_euler",
    "check_faces_match_edges",
    "component_labels",
    "count_holes",
    "euler_characteristic",
    "topology_summary",
]

_BOUNDARY = ("B", "C")


def boundary_vertex_mask(cp: CreasePattern) -> np.ndarray:
    """Vertices on a boundary (``B``) or cut (``C``) edge.

    Returns
    -------
    (V,) bool

    Examples
    --------
    >>> from origami.pattern.library import degree4_vertex
    >>> boundary_vertex_mask(degree4_vertex()).tolist()
    [False, True, True, True, True]
    """
    mask = np.zeros(cp.num_vertices, dtype=bool)
    e = cp.edges_vertices[cp.edges_mask(*_BOUNDARY)]
    mask[e.reshape(-1)] = True
    return mask


def component_labels(cp: CreasePattern) -> np.ndarray:
    """Connected-component label of every vertex (isolated vertices get their own).

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [5, 5]], [[0, 1]], "B")
    >>> component_labels(cp).tolist()
    [0, 0, 1]
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nv = cp.num_vertices
    if nv == 0:
        return np.zeros(0, dtype=np.int64)
    e = cp.edges_vertices
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(nv, nv))
    return connected_components(g, directed=False)[1].astype(np.int64)


def count_holes(cp: CreasePattern) -> int:
    """Number of holes of the sheet (see the module docstring).

    A flat pattern uses the planar embedding (holes are decided by the boundary edges, so a
    face missing from ``faces_vertices`` is not mistaken for a hole); a folded pattern, or
    a flat one whose coordinates are not a plane graph (a flat-folded state with
    coincident vertices), counts the boundary loops of its face complex.

    Examples
    --------
    A square sheet with a square hole, the ring cut into four trapezoids by creases:

    >>> outer = [[0, 0], [3, 0], [3, 3], [0, 3]]
    >>> inner = [[1, 1], [2, 1], [2, 2], [1, 2]]
    >>> edges = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
    ...          [0, 4], [1, 5], [2, 6], [3, 7]]
    >>> count_holes(CreasePattern(outer + inner, edges, "BBBBBBBBVVVV"))
    1
    """
    if cp.is_flat:
        from origami.pattern.faces import planar_embedding

        try:
            pf = planar_embedding(cp.vertices_coords, cp.edges_vertices,
                                  edges_assignment=cp.edges_assignment, source=cp.source)
        except PatternError:
            if cp.faces_vertices is None:
                raise
        else:
            return int(pf.is_hole.sum())
    if cp.faces_vertices is None:
        raise PatternError("counting holes of a folded pattern needs faces_vertices",
                           source=cp.source)
    return _holes_from_faces(cp)


def _holes_from_faces(cp: CreasePattern) -> int:
    """Boundary loops of the face complex minus one per face-carrying component."""
    faces = cp.faces_vertices
    if not faces:
        return 0
    a = np.fromiter((v for f in faces for v in f), dtype=np.int64)
    b = np.fromiter((v for f in faces for v in (*f[1:], f[0])), dtype=np.int64)
    nv = cp.num_vertices
    key = a * nv + b
    rev = b * nv + a
    from origami.pattern.faces import isin_ints, unique_ints

    on_boundary = ~isin_ints(key, rev)
    bs, bd = a[on_boundary], b[on_boundary]
    if not len(bs):
        return 0
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    # loops: components of the boundary-edge graph (pinched loops count once)
    g = coo_matrix((np.ones(len(bs)), (bs, bd)), shape=(nv, nv))
    _, lab = connected_components(g, directed=False)
    loops = len(unique_ints(lab[bs]))
    comp = component_labels(cp)
    comps_with_faces = len(unique_ints(comp[a]))
    return max(loops - comps_with_faces, 0)


def euler_characteristic(cp: CreasePattern) -> int:
    """``V - E + F`` with ``F`` the pattern's faces (built when missing, flat patterns).

    Examples
    --------
    >>> from origami.pattern.library import miura_ori
    >>> euler_characteristic(miura_ori(4, 3))
    1
    """
    if cp.faces_vertices is None:
        from origami.pattern.faces import with_faces

        cp = with_faces(cp)
    return cp.num_vertices - cp.num_edges + cp.num_faces


def check_euler(cp: CreasePattern) -> None:
    """Raise :class:`~origami.errors.PatternError` unless ``V - E + F = c - h``.

    Examples
    --------
    >>> from origami.pattern.library import square_twist
    >>> check_euler(square_twist())
    >>> cp = square_twist()
    >>> check_euler(cp.replace(faces_vertices=cp.faces_vertices[1:]))
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: library:square_twist: Euler's formula fails: V - E + F = \
16 - 24 + 8 = 0, expected components - holes = 1 - 0 = 1 (faces missing, duplicated or not \
tiling the sheet)
    """
    chi = euler_characteristic(cp)
    c = int(component_labels(cp).max(initial=-1)) + 1
    h = count_holes(cp)
    if chi != c - h:
        raise PatternError(
            f"Euler's formula fails: V - E + F = {cp.num_vertices} - {cp.num_edges} + "
            f"{cp.num_faces} = {chi}, expected components - holes = {c} - {h} = {c - h} "
            "(faces missing, duplicated or not tiling the sheet)",
            source=cp.source,
        )


def topology_summary(cp: CreasePattern) -> dict:
    """The counts ``origami info`` prints.

    Returns
    -------
    dict
        Integer ``vertices``, ``edges``, ``faces`` (the pattern's faces, built from the
        planar embedding when missing and the pattern is flat), ``boundary_vertices``,
        ``interior_vertices``, ``components``, ``holes``, and ``edges_by_assignment``
        (every letter ``B M V F U C J`` with its count, zeros included).

    Examples
    --------
    >>> from origami.pattern.library import degree4_vertex
    >>> s = topology_summary(degree4_vertex())
    >>> [s[k] for k in ("vertices", "edges", "faces", "boundary_vertices", "interior_vertices",
    ...                 "components", "holes")]
    [5, 8, 4, 4, 1, 1, 0]
    >>> s["edges_by_assignment"]
    {'B': 4, 'M': 3, 'V': 1, 'F': 0, 'U': 0, 'C': 0, 'J': 0}
    """
    if cp.faces_vertices is None and cp.is_flat:
        from origami.pattern.faces import with_faces

        cp = with_faces(cp)
    bmask = boundary_vertex_mask(cp)
    comp = component_labels(cp)
    holes = count_holes(cp) if (cp.is_flat or cp.faces_vertices is not None) else 0
    counts = {a: int(np.count_nonzero(cp.edges_assignment == a)) for a in ASSIGNMENTS}
    return {
        "vertices": cp.num_vertices,
        "edges": cp.num_edges,
        "faces": cp.num_faces,
        "boundary_vertices": int(bmask.sum()),
        "interior_vertices": int((~bmask).sum()),
        "components": int(comp.max(initial=-1)) + 1,
        "holes": int(holes),
        "edges_by_assignment": counts,
    }


def _point_in_polygon(p: np.ndarray, poly: np.ndarray) -> bool:
    """Even-odd test of the 2D point ``p`` against the polygon ``poly`` (n, 2)."""
    x, y = p
    a, b = poly, np.roll(poly, -1, axis=0)
    up = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(up & (x < xc)) % 2)


def check_faces_match_edges(vertices_coords, edges_vertices, faces_vertices, *,
                            source: str | None = None) -> None:
    """Refuse faces that disagree with the edges.

    Every side of every face must be an edge, and every edge must be a side of one face
    (a boundary or cut edge) or two faces (a crease), with at most one face on each side
    (each directed side used once).  An edge on no face is located: for a flat pattern the
    face whose interior holds its midpoint is named ("runs through the interior of face
    k").

    Parameters
    ----------
    vertices_coords : (V, 2) or (V, 3) float
    edges_vertices : (E, 2) int
    faces_vertices : sequence of sequences of int
    source : str, optional
        File name for the message.

    Raises
    ------
    PatternError
        Naming the face and the edge (or vertex pair).

    Examples
    --------
    The issue-13 case: a valley edge 0-2 drawn through two faces split along 1-3.

    >>> v = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> e = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
    >>> check_faces_match_edges(v, e, [[0, 1, 2], [0, 2, 3]])
    >>> check_faces_match_edges(v, e, [[0, 1, 3], [1, 2, 3]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: face 0: its side 1-3 is not an edge ...
    """
    v = np.asarray(vertices_coords, dtype=float)
    e = np.asarray(edges_vertices, dtype=np.int64).reshape(-1, 2)
    faces = [list(f) for f in faces_vertices]
    if not faces:
        return
    nv = max(len(v), 1)
    sizes = np.array([len(f) for f in faces])
    flat = np.concatenate([np.asarray(f, dtype=np.int64) for f in faces])
    face_of = np.repeat(np.arange(len(faces)), sizes)
    starts = np.cumsum(sizes) - sizes
    nxt = np.arange(len(flat)) + 1
    nxt[starts + sizes - 1] = starts  # wrap around each face
    a, b = flat, flat[nxt]
    key_side = np.minimum(a, b) * nv + np.maximum(a, b)
    key_edge = np.minimum(e[:, 0], e[:, 1]) * nv + np.maximum(e[:, 0], e[:, 1])
    order = np.argsort(key_edge, kind="stable")
    sorted_keys = key_edge[order]
    pos = np.searchsorted(sorted_keys, key_side)
    found = pos < len(sorted_keys)
    found[found] = sorted_keys[pos[found]] == key_side[found]
    if not found.all():
        k = int(np.flatnonzero(~found)[0])
        raise PatternError(
            f"its side {int(a[k])}-{int(b[k])} is not an edge (faces must be bounded by edges)",
            source=source, element=f"face {int(face_of[k])}",
        )
    edge_of_side = order[pos]
    # each directed side at most once (two faces on the same side overlap)
    directed = a * nv + b
    uniq, first, counts = np.unique(directed, return_index=True, return_counts=True)
    if (counts > 1).any():
        d = uniq[counts > 1][0]
        fs = np.unique(face_of[directed == d])
        raise PatternError(
            f"faces {', '.join(map(str, fs.tolist()))} all lie on the same side of edge "
            f"{int(edge_of_side[first[counts > 1][0]])} ({int(d // nv)}-{int(d % nv)}): "
            "faces overlap", source=source, element=f"face {int(fs[0])}",
        )
    use = np.bincount(edge_of_side, minlength=len(e))
    if (use > 2).any():
        j = int(np.flatnonzero(use > 2)[0])
        fs = np.unique(face_of[edge_of_side == j]).tolist()
        raise PatternError(
            f"is a side of {int(use[j])} faces ({fs}); an edge bounds at most two faces",
            source=source, element=f"edge {j}",
        )
    unused = np.flatnonzero(use == 0)
    if len(unused):
        j = int(unused[0])
        p, q = int(e[j, 0]), int(e[j, 1])
        where = "is a side of no face"
        if v.ndim == 2 and v.shape[1] >= 2 and (v.shape[1] == 2 or np.ptp(v[:, 2]) == 0):
            mid = 0.5 * (v[p, :2] + v[q, :2])
            for k, f in enumerate(faces):
                if _point_in_polygon(mid, v[f, :2]):
                    where = f"runs through the interior of face {k}"
                    break
        more = f" ({len(unused) - 1} more such edges)" if len(unused) > 1 else ""
        raise PatternError(
            f"(vertices {p}-{q}) {where}{more}; faces_vertices must be the faces the edges "
            "cut the sheet into", source=source, element=f"edge {j}",
        )
