"""Faces of a flat crease pattern from its planar embedding, and the GUI's face rule.

The faces come from the *geometric rotation system*: around every vertex the incident
edges are sorted by angle, and the successor of the half-edge ``u -> v`` is the half-edge
leaving ``v`` that comes next clockwise after ``v -> u``.  The cycles of that permutation
are the boundary walks of the faces of the plane graph (the combinatorial embedding that
networkx's ``PlanarEmbedding`` would hold, computed here with vectorised NumPy so that
10^5 vertices take well under a second).

Definitions used throughout the package
---------------------------------------
* A *walk* with positive signed area (counter-clockwise) is a **bounded face**; each
  connected component has exactly one walk of non-positive area, its **outer walk** (the
  unbounded side), which is never a face.
* A bounded face is a **hole** when every edge of its walk is a boundary edge (``B`` or
  ``C``; a cut counts as boundary) *and* the other side of every one of those edges is a
  bounded face of the same component (so the region is enclosed by sheet, not by the
  outside).  A single square with only ``B`` edges is therefore a sheet face, not a hole
  (its other side is the outside), while a square ring of ``B`` edges inside a creased
  sheet is a hole.  A region cut out along a closed loop of cuts is a hole (the piece
  falls out).  Without ``edges_assignment`` no face is a hole.
* A component drawn inside a hole is a separate piece of sheet (fine).  A component drawn
  inside a *sheet* face (a hole whose boundary is not joined to the rest by creases, or a
  free-floating crease) would make that face a polygon with a hole, which FOLD's
  ``faces_vertices`` cannot represent: :class:`~origami.errors.PatternError`.
* An edge with the same sheet face on both sides (a crease ending inside a face, a slit)
  likewise makes the face non-simple: :class:`~origami.errors.PatternError` naming it.
* The **sheet faces** (bounded, not holes) are returned counter-clockwise.

Planarity is certified, not assumed: every bounded walk must be a simple
counter-clockwise polygon and every outer walk a simple clockwise one.  If every face
walk is simple then the faces cover the inside of the outer walk exactly once, and two
crossing edges would make a point near the crossing covered twice, so the drawing is
plane.  When the certificate fails, an exact segment search names two crossing edges.

The GUI rule (:func:`face_at_point`) follows the seed paper: the face picked by a point is
the region bounded by the smallest cycle around the point that includes at least one
*fold* edge (``M``, ``V`` or ``U``; see :data:`FACE_FOLD_ASSIGNMENTS`).
"""

from __future__ import annotations

import dataclasses
import heapq
from collections.abc import Sequence

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import CreasePattern, short_list
from origami.tolerances import DEGENERACY_RTOL, GEOMETRY_RTOL

__all__ = [
    "FACE_FOLD_ASSIGNMENTS",
    "PlanarFaces",
    "face_at_point",
    "planar_embedding",
    "planar_faces",
    "with_faces",
]

#: Assignments that count as a *fold* for the GUI's face rule.  ``F`` (flat facet line,
#: kept at 0 degrees) and ``J`` (triangulation join) lie inside faces; ``B``/``C`` bound the
#: sheet.
FACE_FOLD_ASSIGNMENTS = ("M", "V", "U")
_BOUNDARY = ("B", "C")


@dataclasses.dataclass(frozen=True)
class PlanarFaces:
    """The half-edge structure of a plane straight-line graph.

    Half-edge ``h < E`` is edge ``h`` traversed ``u -> v`` (as stored), ``h + E`` the same
    edge ``v -> u``.  The face on the *left* of a half-edge is its walk.

    Attributes
    ----------
    src, dst : (2E,) int
        Tail and head vertex of each half-edge.
    next : (2E,) int
        Successor half-edge along the walk (face on the left).
    walk : (2E,) int
        Walk index of each half-edge.
    walk_order : (2E,) int
        Half-edges grouped by walk, each walk in traversal order starting at its smallest
        vertex; walks are numbered by their smallest half-edge; walk ``w`` occupies
        ``walk_order[walk_start[w]:walk_start[w + 1]]``.
    walk_start : (W + 1,) int
    walk_area : (W,) float
        Signed area (positive counter-clockwise).
    walk_component : (W,) int
        Connected component (of the vertex graph) of each walk.
    is_outer, is_hole, is_sheet : (W,) bool
        Outer walk of its component; hole; sheet face (bounded and not a hole).
    vertex_component : (V,) int
        Component label of every vertex (isolated vertices get their own).
    """

    src: np.ndarray
    dst: np.ndarray
    next: np.ndarray
    walk: np.ndarray
    walk_order: np.ndarray
    walk_start: np.ndarray
    walk_area: np.ndarray
    walk_component: np.ndarray
    is_outer: np.ndarray
    is_hole: np.ndarray
    is_sheet: np.ndarray
    vertex_component: np.ndarray

    @property
    def num_edges(self) -> int:
        """Number of (undirected) edges E."""
        return len(self.src) // 2

    def walk_vertices(self, w: int) -> list[int]:
        """Vertex cycle of walk ``w`` (in traversal order)."""
        return self.src[self.walk_order[self.walk_start[w] : self.walk_start[w + 1]]].tolist()

    def walk_edges(self, w: int) -> np.ndarray:
        """Edge indices along walk ``w`` (in traversal order)."""
        return self.walk_order[self.walk_start[w] : self.walk_start[w + 1]] % self.num_edges

    @property
    def edges_walks(self) -> np.ndarray:
        """(E, 2) int: walk on the left and on the right of each edge ``u -> v``."""
        e = self.num_edges
        return np.column_stack([self.walk[:e], self.walk[e:]])

    @property
    def sheet_walks(self) -> np.ndarray:
        """Indices of the sheet-face walks, in the order :func:`planar_faces` returns them."""
        return np.flatnonzero(self.is_sheet)

    @property
    def num_components(self) -> int:
        """Connected components of the vertex graph (isolated vertices count)."""
        return int(self.vertex_component.max(initial=-1)) + 1


def unique_ints(a: np.ndarray) -> np.ndarray:
    """Sorted unique values (sort-based: NumPy 2.4's hash-based ``np.unique`` is ~50x
    slower on 10^5-10^6 integers on this kind of machine)."""
    s = np.sort(np.asarray(a).reshape(-1))
    if len(s) < 2:
        return s
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]


def isin_ints(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.isin(a, b)`` for integer arrays, sort-based."""
    a = np.asarray(a)
    bs = np.sort(np.asarray(b).reshape(-1))
    if not len(bs):
        return np.zeros(a.shape, dtype=bool)
    idx = np.minimum(np.searchsorted(bs, a), len(bs) - 1)
    return bs[idx] == a


def _flat_xy(vertices_coords, atol: float | None) -> tuple[np.ndarray, float]:
    try:
        v = np.asarray(vertices_coords, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PatternError(f"vertices_coords is not numeric: {exc}") from None
    if v.size == 0:
        v = v.reshape(0, 2)
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise PatternError(f"vertices_coords must have shape (V, 2) or (V, 3), got {v.shape}")
    if not np.isfinite(v).all():
        i = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise PatternError(f"coordinates must be finite, got {v[i].tolist()}",
                           element=f"vertex {i}")
    scale = float(np.linalg.norm(np.ptp(v, axis=0))) if len(v) else 0.0
    tol = GEOMETRY_RTOL * scale if atol is None else float(atol)
    if v.shape[1] == 3 and len(v):
        z = np.abs(v[:, 2])
        if (z > max(tol, DEGENERACY_RTOL * scale)).any():
            i = int(np.argmax(z))
            raise PatternError(
                f"is at z = {v[i, 2]:.6g}: faces come from the flat crease pattern "
                "(z = 0); give the flat state or faces_vertices",
                element=f"vertex {i}",
            )
    return np.ascontiguousarray(v[:, :2]), tol


def _check_edges(edges_vertices, nv: int) -> np.ndarray:
    try:
        e = np.asarray(edges_vertices, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PatternError(f"edges_vertices is not an array of vertex indices: {exc}") from None
    if e.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if e.ndim != 2 or e.shape[1] != 2:
        raise PatternError(f"edges_vertices must have shape (E, 2), got {e.shape}")
    whole = np.isfinite(e).all(axis=1) & (e == np.round(e)).all(axis=1)
    if not whole.all():
        i = int(np.flatnonzero(~whole)[0])
        raise PatternError(f"vertex indices must be whole numbers, got {e[i].tolist()}",
                           element=f"edge {i}")
    e = e.astype(np.int64)
    bad = (e < 0) | (e >= nv)
    if bad.any():
        i = int(np.flatnonzero(bad.any(axis=1))[0])
        raise PatternError(
            f"refers to vertex {e[i].tolist()} but there are {nv} vertices", element=f"edge {i}"
        )
    loops = e[:, 0] == e[:, 1]
    if loops.any():
        i = int(np.flatnonzero(loops)[0])
        raise PatternError(f"joins vertex {e[i, 0]} to itself", element=f"edge {i}")
    return e


def _segment_crossings(xy: np.ndarray, e: np.ndarray, candidates: np.ndarray | None, tol: float):
    """Pairs of edges that cross, overlap or touch away from a shared endpoint (exact search)."""
    import shapely

    idx = np.arange(len(e)) if candidates is None else np.asarray(candidates, dtype=np.int64)
    lines = shapely.linestrings(np.stack([xy[e[idx, 0]], xy[e[idx, 1]]], axis=1))
    tree = shapely.STRtree(lines)
    a, b = tree.query(lines, predicate="dwithin", distance=tol) if tol > 0 else tree.query(
        lines, predicate="intersects")
    keep = a < b
    a, b = idx[a[keep]], idx[b[keep]]
    shared = (
        (e[a, 0] == e[b, 0]) | (e[a, 0] == e[b, 1]) | (e[a, 1] == e[b, 0]) | (e[a, 1] == e[b, 1])
    )
    out = [(int(i), int(j)) for i, j in zip(a[~shared], b[~shared], strict=True)]
    if shared.any():
        # edges sharing an endpoint conflict only when they overlap (collinear, same side)
        for i, j in zip(a[shared], b[shared], strict=True):
            common = set(e[i].tolist()) & set(e[j].tolist())
            c = common.pop()
            ui = xy[e[i, 1] if e[i, 0] == c else e[i, 0]] - xy[c]
            uj = xy[e[j, 1] if e[j, 0] == c else e[j, 0]] - xy[c]
            cross = ui[0] * uj[1] - ui[1] * uj[0]
            dot = ui @ uj
            li, lj = np.hypot(*ui), np.hypot(*uj)
            if dot > 0 and abs(cross) <= max(tol, DEGENERACY_RTOL * li * lj) * max(li, lj):
                out.append((int(i), int(j)))
    out.sort()
    return out


def _crossing_error(i: int, j: int, n_pairs: int, source: str | None) -> PatternError:
    return PatternError(
        f"crosses or overlaps edge {j} away from a shared vertex ({n_pairs} such pairs): not "
        "a planar graph; split the edges at their intersections (origami.pattern.planarize)",
        source=source,
        element=f"edge {i}",
    )


def _raise_crossing(xy, e, tol, source=None, reason=None) -> None:
    pairs = _segment_crossings(xy, e, None, tol)
    if pairs:
        i, j = pairs[0]
        raise _crossing_error(i, j, len(pairs), source)
    if reason is not None:
        raise PatternError(reason, source=source)


def _order_walks(nxt: np.ndarray, walk: np.ndarray, n_walks: int):
    """Half-edges grouped by walk, each in traversal order from its smallest half-edge."""
    nh = len(nxt)
    lengths = np.bincount(walk, minlength=n_walks)
    roots = np.full(n_walks, nh, dtype=np.int64)
    np.minimum.at(roots, walk, np.arange(nh))
    start = np.zeros(n_walks + 1, dtype=np.int64)
    np.cumsum(lengths, out=start[1:])
    by_len = np.argsort(-lengths, kind="stable")
    sorted_len = lengths[by_len]
    cur = roots[by_len].copy()
    offs = start[by_len]
    out = np.empty(nh, dtype=np.int64)
    max_len = int(sorted_len[0]) if n_walks else 0
    # number of walks longer than k, for every k (walks are sorted by decreasing length)
    active_count = np.searchsorted(-sorted_len, -np.arange(max_len), side="left")
    for k in range(max_len):
        n = active_count[k]
        out[offs[:n] + k] = cur[:n]
        cur[:n] = nxt[cur[:n]]
    return out, start


def planar_embedding(
    vertices_coords,
    edges_vertices,
    *,
    edges_assignment: Sequence[str] | np.ndarray | None = None,
    atol: float | None = None,
    source: str | None = None,
) -> PlanarFaces:
    """The half-edge structure (walks, outer walks, holes) of a flat straight-line graph.

    Parameters
    ----------
    vertices_coords : (V, 2) or (V, 3) float
        Flat coordinates (z must be zero).
    edges_vertices : (E, 2) int
    edges_assignment : (E,) str, optional
        Needed to recognise holes (see the module docstring); without it no face is a hole.
    atol : float, optional
        Length tolerance for touching edges; default ``1e-9`` times the pattern size.
    source : str, optional
        File name for error messages.

    Returns
    -------
    PlanarFaces

    Raises
    ------
    PatternError
        Crossing or overlapping edges (naming two of them), a component inside a sheet
        face, an edge with the same sheet face on both sides, non-flat coordinates.

    Examples
    --------
    A unit square split by a diagonal: two sheet faces and one outer walk.

    >>> pf = planar_embedding([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                       [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], edges_assignment="BBBBV")
    >>> int(pf.is_sheet.sum()), int(pf.is_outer.sum()), pf.walk_area.round(3).tolist()
    (2, 1, [0.5, 0.5, -1.0])
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    xy, tol = _flat_xy(vertices_coords, atol)
    nv = len(xy)
    e = _check_edges(edges_vertices, nv)
    ne = len(e)
    if ne:
        short = np.hypot(*(xy[e[:, 1]] - xy[e[:, 0]]).T) <= max(tol, 0.0)
        if short.any():
            i = int(np.flatnonzero(short)[0])
            raise PatternError(f"has zero length (vertices {e[i, 0]} and {e[i, 1]} coincide)",
                               source=source, element=f"edge {i}")
    if edges_assignment is not None:
        a = np.asarray(list(edges_assignment) if isinstance(edges_assignment, str)
                       else edges_assignment).astype("<U1")
        if a.shape != (ne,):
            raise PatternError(f"edges_assignment must have {ne} letters, got {a.shape}")
    else:
        a = None
    if nv:
        g = coo_matrix((np.ones(ne), (e[:, 0], e[:, 1])), shape=(nv, nv))
        _, vcomp = connected_components(g, directed=False)
    else:
        vcomp = np.zeros(0, dtype=np.int64)
    vcomp = vcomp.astype(np.int64)
    if ne == 0:
        z = np.zeros(0, dtype=np.int64)
        zb = np.zeros(0, dtype=bool)
        return PlanarFaces(z, z, z, z, z, np.zeros(1, np.int64), np.zeros(0), z, zb, zb, zb, vcomp)

    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    d = xy[dst] - xy[src]
    ang = np.arctan2(d[:, 1], d[:, 0])
    rot = np.lexsort((ang, src))  # half-edges sorted around each vertex, counter-clockwise
    nh = 2 * ne
    pos = np.empty(nh, dtype=np.int64)
    pos[rot] = np.arange(nh)
    deg = np.bincount(src, minlength=nv)
    vstart = np.zeros(nv + 1, dtype=np.int64)
    np.cumsum(deg, out=vstart[1:])
    # overlapping edges: two half-edges leaving a vertex in the same direction
    same = (src[rot[1:]] == src[rot[:-1]]) & (ang[rot[1:]] == ang[rot[:-1]])
    if same.any():
        k = int(np.flatnonzero(same)[0])
        i, j = sorted((int(rot[k] % ne), int(rot[k + 1] % ne)))
        raise PatternError(
            f"overlaps edge {j} (both leave vertex {int(src[rot[k]])} in the same direction): "
            "not a planar graph",
            source=source,
            element=f"edge {i}",
        )
    twin = np.concatenate([np.arange(ne, nh), np.arange(ne)])
    # successor of u -> v: the half-edge leaving v just clockwise of v -> u
    vt = dst
    p = pos[twin] - vstart[vt]
    nxt = rot[vstart[vt] + (p - 1) % deg[vt]]

    perm = coo_matrix((np.ones(nh), (np.arange(nh), nxt)), shape=(nh, nh))
    n_walks, walk = connected_components(perm, directed=True, connection="weak")
    walk = walk.astype(np.int64)
    # renumber walks by their smallest half-edge (deterministic output order)
    first = np.full(n_walks, nh, dtype=np.int64)
    np.minimum.at(first, walk, np.arange(nh))
    renum = np.empty(n_walks, dtype=np.int64)
    renum[np.argsort(first)] = np.arange(n_walks)
    walk = renum[walk]
    order, wstart = _order_walks(nxt, walk, n_walks)
    order = _rotate_to_min(order, wstart, src)
    # shift to a local origin to keep the shoelace sum accurate far from the origin
    x0 = xy.min(axis=0)
    xs, ys = xy[src] - x0, xy[dst] - x0
    cross = xs[:, 0] * ys[:, 1] - ys[:, 0] * xs[:, 1]
    area = np.bincount(walk, weights=cross, minlength=n_walks) / 2.0
    wcomp = vcomp[src[order[wstart[:-1]]]]
    ncomp = int(vcomp.max()) + 1
    # the outer walk of a component: its walk of smallest signed area
    key = np.lexsort((area, wcomp))
    first_of_comp = np.ones(n_walks, dtype=bool)
    first_of_comp[1:] = wcomp[key[1:]] != wcomp[key[:-1]]
    is_outer = np.zeros(n_walks, dtype=bool)
    is_outer[key[first_of_comp]] = True
    lengths = np.diff(wstart)

    scale = float(np.linalg.norm(np.ptp(xy, axis=0)))
    area_tol = 1e-13 * scale * scale  # round-off level of the shoelace sums
    bounded = ~is_outer
    bad_area = bounded & (area <= area_tol)
    if bad_area.any() or (is_outer & (area > area_tol)).any():
        worst = float(area[np.flatnonzero(bad_area)[0]]) if bad_area.any() else 0.0
        _raise_crossing(xy, e, tol, source,
                        "the face walks are not those of a plane drawing (a degenerate face "
                        f"of area {worst:.3g})")
    _certify_simple(xy, e, src, order, wstart, lengths, is_outer, tol, source)

    left = walk[:ne]
    right = walk[ne:]
    # holes
    is_hole = np.zeros(n_walks, dtype=bool)
    if a is not None:
        eb = np.isin(a, _BOUNDARY)
        he_edge = np.arange(nh) % ne
        he_ok = eb[he_edge] & ~is_outer[walk[twin]]
        ok = np.bincount(walk, weights=he_ok.astype(float), minlength=n_walks)
        is_hole = bounded & (ok == lengths)
    is_sheet = bounded & ~is_hole

    if ncomp > 1 and len(np.unique(wcomp)) > 1:
        _check_nesting(xy, src, order, wstart, area, wcomp, is_outer, is_hole, is_sheet, vcomp,
                       e, source)
    # an edge with the same sheet face on both sides
    both = (left == right) & is_sheet[left]
    if both.any():
        i = int(np.flatnonzero(both)[0])
        kind = "" if a is None else f" ({a[i]})"
        raise PatternError(
            f"has the same face on both sides{kind}: it ends inside a face (a dangling crease "
            "or a slit); FOLD faces must be simple polygons, so extend it to another crease "
            "or the boundary, or remove it",
            source=source,
            element=f"edge {i}",
        )
    return PlanarFaces(
        src=src, dst=dst, next=nxt, walk=walk, walk_order=order, walk_start=wstart,
        walk_area=area, walk_component=wcomp, is_outer=is_outer, is_hole=is_hole,
        is_sheet=is_sheet, vertex_component=vcomp,
    )


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _segments_meet(a, b, c, d) -> np.ndarray:
    """Conservative: True when segments ab and cd may intersect (touching counts)."""
    return (_orient(a, b, c) * _orient(a, b, d) <= 0) & (_orient(c, d, a) * _orient(c, d, b) <= 0)


def _certify_simple(xy, e, src, order, wstart, lengths, is_outer, tol, source) -> None:
    """Check every walk of 4+ half-edges (and every outer walk) is a simple polygon.

    Triangles of positive area are simple.  Bounded quadrilaterals are simple when neither
    pair of opposite sides meets (vectorised); longer walks and outer walks go through
    ``shapely.is_simple``.  A walk that fails is searched for crossings exactly.
    """
    import shapely

    quads = np.flatnonzero((lengths == 4) & ~is_outer)
    bad_walks = []
    if len(quads):
        he = order[wstart[quads][:, None] + np.arange(4)]
        p = [xy[src[he[:, k]]] for k in range(4)]
        meet = _segments_meet(p[0], p[1], p[2], p[3]) | _segments_meet(p[1], p[2], p[3], p[0])
        bad_walks.append(quads[meet])
    walks = np.flatnonzero(((lengths > 4) | is_outer) & (lengths >= 3))
    if len(walks):
        ln = lengths[walks]
        he = order[_ranges(wstart[walks], ln)]
        ring_id = np.repeat(np.arange(len(walks)), ln)
        coords = xy[src[he]]
        ends = np.cumsum(ln)
        starts = ends - ln
        coords_closed = np.insert(coords, ends, coords[starts], axis=0)
        ids_closed = np.insert(ring_id, ends, np.arange(len(walks)))
        rings = shapely.linestrings(coords_closed, indices=ids_closed)
        bad_walks.append(walks[~shapely.is_simple(rings)])
    bad = np.concatenate(bad_walks) if bad_walks else np.zeros(0, dtype=np.int64)
    if not len(bad):
        return
    # A walk that is not simple either has two of its own edges crossing (an error) or
    # only repeats a vertex or an edge (a pinch or a dangling edge), which keeps the
    # coverage argument valid.  Self-crossings are between edges of the same walk, so
    # searching the edges of the non-simple walks is enough.
    cand = unique_ints(order[_ranges(wstart[bad], lengths[bad])] % len(e))
    pairs = _segment_crossings(xy, e, cand, tol)
    if pairs:
        i, j = pairs[0]
        raise _crossing_error(i, j, len(pairs), source)


def _rotate_to_min(order: np.ndarray, wstart: np.ndarray, src: np.ndarray) -> np.ndarray:
    """Rotate every walk so that it starts at its smallest vertex (first occurrence)."""
    lengths = np.diff(wstart)
    n_walks = len(lengths)
    if not n_walks:
        return order
    starts = wstart[:-1]
    walk_of = np.repeat(np.arange(n_walks), lengths)
    v = src[order]
    vmin = np.minimum.reduceat(v, starts)
    local = np.arange(len(v)) - starts[walk_of]
    cand = np.where(v == vmin[walk_of], local, len(v))
    shift = np.minimum.reduceat(cand, starts)  # position of the smallest vertex in each walk
    return order[starts[walk_of] + (local + shift[walk_of]) % lengths[walk_of]]


def _ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Concatenation of ``arange(s, s + n)`` for every start ``s`` and length ``n``."""
    total = int(lengths.sum())
    offs = np.repeat(starts - np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths)
    return np.arange(total) + offs


def _check_nesting(xy, src, order, wstart, area, wcomp, is_outer, is_hole, is_sheet, vcomp,
                   e, source) -> None:
    """Refuse crossings between components; a component inside another must sit in a hole."""
    import shapely

    comps = np.unique(wcomp)
    ecomp = vcomp[e[:, 0]]
    # exact crossing check between components whose bounding boxes overlap
    nc = int(vcomp.max()) + 1
    lo = np.full((nc, 2), np.inf)
    hi = np.full((nc, 2), -np.inf)
    np.minimum.at(lo, vcomp, xy)
    np.maximum.at(hi, vcomp, xy)
    lo, hi = lo[comps], hi[comps]
    overlap = (lo[:, None, :] <= hi[None, :, :]).all(axis=2) & (
        lo[None, :, :] <= hi[:, None, :]).all(axis=2)
    np.fill_diagonal(overlap, False)
    if not overlap.any():
        return
    involved = np.flatnonzero(np.isin(ecomp, comps[overlap.any(axis=1)]))
    lines = shapely.linestrings(np.stack([xy[e[involved, 0]], xy[e[involved, 1]]], axis=1))
    a_, b_ = shapely.STRtree(lines).query(lines, predicate="intersects")
    a_, b_ = involved[a_], involved[b_]
    diff = ecomp[a_] != ecomp[b_]
    if diff.any():
        i, j = sorted((int(a_[diff][0]), int(b_[diff][0])))
        raise _crossing_error(i, j, int(diff.sum()) // 2, source)
    # nesting: the innermost bounded walk of another component around a vertex of each one
    bounded = np.flatnonzero(~is_outer & np.isin(wcomp, comps[overlap.any(axis=1)]))
    ln = np.diff(wstart)[bounded]
    he = order[_ranges(wstart[bounded], ln)]
    rings = shapely.linearrings(xy[src[he]], indices=np.repeat(np.arange(len(bounded)), ln))
    polys = shapely.polygons(rings)
    tree = shapely.STRtree(polys)
    first_vertex = {int(wcomp[w]): int(src[order[wstart[w]]]) for w in np.flatnonzero(is_outer)}
    for c in comps[overlap.any(axis=1)]:
        probe = shapely.points(xy[first_vertex[int(c)]])
        hits = [int(bounded[h]) for h in tree.query(probe, predicate="intersects")
                if wcomp[bounded[h]] != c]
        if hits:
            parent = min(hits, key=lambda w_: area[w_])
            if not is_hole[parent]:
                ce = int(np.flatnonzero(ecomp == c)[0])
                raise PatternError(
                    "lies inside a face of the sheet without touching its edges (the face "
                    "would have a hole, which faces_vertices cannot hold): join it to the "
                    "surrounding creases or boundary, or make the region around it a hole",
                    source=source,
                    element=f"edge {ce}",
                )


def planar_faces(
    vertices_coords,
    edges_vertices,
    *,
    edges_assignment: Sequence[str] | np.ndarray | None = None,
    atol: float | None = None,
    source: str | None = None,
) -> list[list[int]]:
    """All sheet faces of a flat plane graph, counter-clockwise.

    Bounded faces of every component, without each component's outer walk and without
    holes (see the module docstring for the exact definitions).

    Parameters
    ----------
    vertices_coords : (V, 2) or (V, 3) float
    edges_vertices : (E, 2) int
    edges_assignment : (E,) str, optional
        Used to recognise holes; without it every bounded face is returned.
    atol : float, optional
        Length tolerance; default ``1e-9`` times the pattern size.
    source : str, optional
        File name for error messages.

    Returns
    -------
    list of list of int
        Vertex cycles, counter-clockwise, each starting at its smallest vertex, ordered by
        their smallest half-edge (edge ``k`` traversed as stored is half-edge ``k``).

    Raises
    ------
    PatternError
        Crossing edges (naming two of them) and the cases of :func:`planar_embedding`.

    Examples
    --------
    >>> planar_faces([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]])
    [[0, 1, 2], [0, 2, 3]]
    >>> planar_faces([[0, 0], [1, 1], [1, 0], [0, 1]], [[0, 1], [2, 3]])
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: edge 0: crosses or overlaps edge 1 away from a shared vertex \
(1 such pairs): not a planar graph; split the edges at their intersections \
(origami.pattern.planarize)
    """
    pf = planar_embedding(vertices_coords, edges_vertices, edges_assignment=edges_assignment,
                          atol=atol, source=source)
    sheet = pf.sheet_walks
    if not len(sheet):
        return []
    flat = pf.src[pf.walk_order].tolist()
    st = pf.walk_start.tolist()
    return [flat[st[w] : st[w + 1]] for w in sheet.tolist()]


def with_faces(cp: CreasePattern, *, atol: float | None = None) -> CreasePattern:
    """The pattern with ``faces_vertices`` filled from the planar embedding.

    Returns ``cp`` itself when it already has faces.

    Parameters
    ----------
    cp : CreasePattern
        A flat pattern (z = 0) when it has no faces.
    atol : float, optional
        Length tolerance, see :func:`planar_faces`.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV")
    >>> with_faces(cp).faces_vertices
    ((0, 1, 2), (0, 2, 3))
    """
    if cp.faces_vertices is not None:
        return cp
    faces = planar_faces(cp.vertices_coords, cp.edges_vertices,
                         edges_assignment=cp.edges_assignment, atol=atol, source=cp.source)
    return dataclasses.replace(cp, faces_vertices=faces, validate=False)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    ll = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
    q = a + t[:, None] * ab
    return np.hypot(*(p - q).T)


def face_at_point(cp: CreasePattern, point, *, atol: float | None = None) -> list[int]:
    """The seed paper's GUI rule: the face around ``point``.

    The face is the region bounded by the *smallest* (least enclosed area) simple cycle of
    the crease pattern's graph that encloses ``point``, encloses only sheet (no hole, no
    outside, no boundary or cut edge inside it), and has at least one fold edge
    (:data:`FACE_FOLD_ASSIGNMENTS`: ``M``, ``V``, ``U``) on it.  Such a cycle bounds a
    union of planar faces containing the face under the point, so the search is a
    uniform-cost search over connected unions of planar faces joined across creases,
    ordered by area: when the planar face under the point has a fold edge it is the
    answer (always so in the paper's graphs, whose edges are boundaries and folds); when
    it is bounded only by ``B``/``C``/``F``/``J`` edges the region grows across its
    ``F``/``J`` (and fold) edges until its boundary cycle contains a fold.

    Parameters
    ----------
    cp : CreasePattern
        A flat pattern.
    point : (2,) float
        In the pattern's xy coordinates.
    atol : float, optional
        Distance below which the point is on an edge; default ``1e-9`` times the size.

    Returns
    -------
    list of int
        The cycle's vertices, counter-clockwise.

    Raises
    ------
    PatternError
        When the point is outside the sheet (or in a hole), on an edge or vertex, or no
        cycle around it contains a fold edge.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [2, 0], [2, 1], [0, 1], [1, 0], [1, 1]],
    ...                    [[0, 4], [4, 1], [1, 2], [2, 5], [5, 3], [3, 0], [4, 5]], "BBBBBBV")
    >>> face_at_point(cp, (0.5, 0.5)), face_at_point(cp, (1.5, 0.5))
    ([0, 4, 5, 3], [1, 2, 5, 4])
    >>> face_at_point(cp, (3.0, 0.5))
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: point (3, 0.5) is outside the sheet
    """
    import shapely

    p = np.asarray(point, dtype=float).reshape(-1)
    if p.shape[0] not in (2, 3) or not np.isfinite(p).all():
        raise PatternError(f"point must be 2 finite coordinates, got {np.asarray(point).tolist()}")
    p = p[:2]
    pf = planar_embedding(cp.vertices_coords, cp.edges_vertices,
                          edges_assignment=cp.edges_assignment, atol=atol, source=cp.source)
    xy = cp.vertices_coords[:, :2]
    tol = GEOMETRY_RTOL * cp.scale if atol is None else float(atol)
    label = f"point ({p[0]:.6g}, {p[1]:.6g})"
    e = cp.edges_vertices
    if len(e):
        dist = _point_segment_distance(p[None, :], xy[e[:, 0]], xy[e[:, 1]])
        k = int(np.argmin(dist))
        if dist[k] <= tol:
            dv = np.hypot(*(xy[e[k]] - p).T)
            if dv.min() <= tol:
                raise PatternError(f"{label} is on vertex {int(e[k][np.argmin(dv)])}, not "
                                   "inside a face", source=cp.source)
            raise PatternError(f"{label} is on edge {k} ({cp.edges_assignment[k]}), not inside "
                               "a face", source=cp.source)
    bounded = np.flatnonzero(~pf.is_outer)
    polys = [shapely.Polygon(xy[pf.src[pf.walk_order[pf.walk_start[w]:pf.walk_start[w + 1]]]])
             for w in bounded]
    inside = shapely.contains_xy(np.array(polys, dtype=object), p[0], p[1]) if polys else []
    hits = bounded[np.asarray(inside, dtype=bool)] if len(polys) else bounded
    if not len(hits):
        raise PatternError(f"{label} is outside the sheet", source=cp.source)
    f0 = int(min(hits, key=lambda w: pf.walk_area[w]))  # innermost
    if pf.is_hole[f0]:
        raise PatternError(f"{label} is outside the sheet (in a hole bounded by edges "
                           f"{short_list(sorted(set(pf.walk_edges(f0).tolist())))})",
                           source=cp.source)
    return _smallest_fold_cycle(cp, pf, f0, label)


def _smallest_fold_cycle(cp: CreasePattern, pf: PlanarFaces, f0: int, label: str,
                         max_states: int = 20000) -> list[int]:
    ne = pf.num_edges
    fold = np.isin(cp.edges_assignment, FACE_FOLD_ASSIGNMENTS)
    ew = pf.edges_walks
    # sheet faces reachable from f0 across edges with sheet faces on both sides
    adj: dict[int, set[int]] = {}
    # a face grows across creases only: B and C edges separate pieces of sheet
    inner = (pf.is_sheet[ew[:, 0]] & pf.is_sheet[ew[:, 1]] & (ew[:, 0] != ew[:, 1])
             & ~np.isin(cp.edges_assignment, _BOUNDARY))
    for (l_, r_) in ew[inner].tolist():
        adj.setdefault(l_, set()).add(r_)
        adj.setdefault(r_, set()).add(l_)
    reach, stack = {f0}, [f0]
    while stack:
        w = stack.pop()
        for u in adj.get(w, ()):
            if u not in reach:
                reach.add(u)
                stack.append(u)
    reach_edges = np.isin(ew[:, 0], list(reach)) | np.isin(ew[:, 1], list(reach))
    if not (fold & reach_edges).any():
        raise PatternError(
            f"no cycle around {label} contains a fold edge (M, V or U): the piece of sheet "
            "containing it has no folds",
            source=cp.source,
        )
    walk_he = {}

    def he_of(w):
        if w not in walk_he:
            walk_he[w] = pf.walk_order[pf.walk_start[w]:pf.walk_start[w + 1]]
        return walk_he[w]

    def boundary_cycle(union: frozenset) -> list[int] | None:
        hes = np.concatenate([he_of(w) for w in union])
        twin_walk = pf.walk[(hes + ne) % (2 * ne)]
        bnd = hes[~np.isin(twin_walk, list(union))]
        if not len(bnd) or not fold[bnd % ne].any():
            return None
        srcs = pf.src[bnd]
        if len(np.unique(srcs)) != len(srcs):
            return None  # pinched or with a hole: not one simple cycle
        nxt = {int(s): int(h) for s, h in zip(srcs, bnd, strict=True)}
        h = int(bnd[0])
        cyc = []
        while True:
            cyc.append(int(pf.src[h]))
            h = nxt.get(int(pf.dst[h]), -1)
            if h < 0:
                return None
            if h == int(bnd[0]):
                break
        return cyc if len(cyc) == len(bnd) else None  # else: several boundary cycles

    start = frozenset([f0])
    heap = [(float(pf.walk_area[f0]), 0, start)]
    seen = {start}
    counter = 1
    while heap:
        area, _, union = heapq.heappop(heap)
        cyc = boundary_cycle(union)
        if cyc is not None:
            k = cyc.index(min(cyc))
            return cyc[k:] + cyc[:k]
        if len(seen) > max_states:
            break
        for w in union:
            for u in adj.get(w, ()):
                if u in union:
                    continue
                nu = union | {u}
                if nu in seen:
                    continue
                seen.add(nu)
                heapq.heappush(heap, (area + float(pf.walk_area[u]), counter, nu))
                counter += 1
    raise PatternError(
        f"no simple cycle around {label} with a fold edge (M, V or U) was found"
        + (f" among the {max_states} smallest candidate regions" if heap else ""),
        source=cp.source,
    )
