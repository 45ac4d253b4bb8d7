"""Planarize drawn line segments: merge near vertices, split at crossings, drop duplicates.

A drawing (an SVG, or a FOLD file from a careless editor) is a set of straight segments
that may cross, end on another segment's interior (T-junctions), overlap collinearly or
miss each other's endpoints by a rounding error.  :func:`planarize` turns it into a proper
planar straight-line graph:

1. vertices closer than ``tol`` are merged (clusters of the tolerance graph, represented by
   their lowest-index vertex, so exactly drawn corners stay exact).  Near-linear whatever
   the input: exact duplicates are collapsed first, the rest binned into cells of side
   ``tol / sqrt(2)`` (one cell is one cluster) and only neighbouring cells are compared,
   densely filled pairs through a k-d tree query; thousands of coincident points cost no
   more than thousands of distinct ones (``cKDTree.query_pairs`` listed every pair);
2. zero-length edges are dropped, and so are identical edges (a drawing repeated many
   times over), before the pairwise tests of step 3;
3. every pair of segments within ``tol`` of each other (found with a shapely ``STRtree``
   query, so thousands of segments take milliseconds) is tested in one vectorised pass:
   an endpoint within ``tol`` of another segment's interior splits that segment there
   (T-junctions and collinear overlaps); two segments crossing in both interiors get a new
   vertex at the crossing (new vertices within ``tol`` of each other are merged);
4. each edge is cut at its split points in order; sub-edges that now join the same pair of
   vertices are duplicates and only one is kept;
5. vertices no edge uses are dropped.

The pass is repeated (at most six times, later passes only on edges that changed) while
:func:`find_crossings` still finds a pair among the new sub-edges;
what remains then raises :class:`~origami.errors.PatternError` naming the edges.

Duplicate edges keep the assignment with the highest priority (:data:`PRIORITY`):
``C > B > M = V > U > F > J`` - a cut or the sheet's outline beats a crease drawn on top of
it, and any driven crease beats an undriven, facet or join line; between equal priorities
(e.g. an M drawn over a V) the first-drawn edge wins.  Every duplicate whose assignment or
fold angle differs from the kept one is listed in :attr:`PlanarizeReport.conflicts`.

Tolerance: by default ``1e-6`` times the diameter of the drawing's bounding box (scale
aware: the same drawing scaled by 1000 gives the same graph).  The SVG importer passes its
own (see :mod:`origami.pattern.svg_io`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from origami.errors import PatternError
from origami.tolerances import DEGENERACY_RTOL, GEOMETRY_RTOL, scaled

__all__ = [
    "PRIORITY",
    "PatternWarning",
    "PlanarizeReport",
    "find_crossings",
    "planarize",
]

#: Priority of an assignment when two drawn edges coincide (higher wins).
PRIORITY = {"C": 6, "B": 5, "M": 4, "V": 4, "U": 3, "F": 2, "J": 1}


class PatternWarning(UserWarning):
    """A pattern was repaired or partly ignored (merged duplicates, unknown colours...)."""


@dataclasses.dataclass
class PlanarizeReport:
    """What :func:`planarize` changed.

    Attributes
    ----------
    tol : float
        The tolerance used.
    merged_vertices : int
        Input vertices merged into another one.
    zero_length : int
        Edges dropped because their ends merged.
    new_vertices : int
        Crossing points added.
    splits : int
        Edges that were cut at one or more points.
    duplicates : int
        Sub-edges dropped because another edge joins the same vertices.
    unused_vertices : int
        Vertices dropped at the end because no edge uses them (merged ones included).
    conflicts : list of tuple
        ``(kept_edge, dropped_edge, kept_assignment, dropped_assignment, kept_angle,
        dropped_angle)`` for duplicates that disagree (input edge indices).
    """

    tol: float = 0.0
    merged_vertices: int = 0
    zero_length: int = 0
    new_vertices: int = 0
    splits: int = 0
    duplicates: int = 0
    unused_vertices: int = 0
    conflicts: list[tuple] = dataclasses.field(default_factory=list)

    @property
    def changed(self) -> bool:
        """True when the graph was modified."""
        return bool(
            self.merged_vertices
            or self.zero_length
            or self.new_vertices
            or self.splits
            or self.duplicates
            or self.unused_vertices
        )


def _default_tol(v: np.ndarray) -> float:
    if len(v) == 0:
        return 0.0
    return 1e-6 * float(np.linalg.norm(np.ptp(v, axis=0)))


def _as_xy(vertices_coords, name="vertices_coords") -> np.ndarray:
    v = np.asarray(vertices_coords, dtype=float)
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise PatternError(f"{name} must have shape (V, 2) or (V, 3), got {v.shape}")
    if v.shape[1] == 3 and np.isfinite(v).all():
        scale = float(np.linalg.norm(np.ptp(v, axis=0))) if len(v) else 0.0
        if len(v) and np.abs(v[:, 2]).max() > scaled(GEOMETRY_RTOL, scale):
            raise PatternError("planarize needs a flat pattern (z = 0)")
        v = v[:, :2]
    from origami.pattern.model import MAX_COORDINATE

    bad = ~(np.abs(v) <= MAX_COORDINATE).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise PatternError(
            f"coordinates must be finite and at most {MAX_COORDINATE:g} in magnitude "
            f"(MAX_COORDINATE), got {v[i].tolist()}",
            element=f"vertex {i}",
        )
    return v.copy()


def _merge_vertices(v: np.ndarray, tol: float, extra: np.ndarray | None = None) -> np.ndarray:
    """Representative (lowest index of its tolerance cluster) of every vertex.

    Clusters are the connected components of the graph joining vertices at most ``tol``
    apart.  ``extra`` are (K, 2) vertex pairs to merge as well.  Near-linear whatever the
    input (see :func:`_tolerance_components`): thousands of coincident points cost no more
    than thousands of distinct ones.
    """
    n = len(v)
    if n == 0:
        return np.arange(0)
    # exact duplicates first: any number of coincident points is one point from here on
    _, inverse = np.unique(v, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    u = v[np.unique(inverse, return_index=True)[1]]
    if len(u) > 1 and tol > 0:
        labels = _tolerance_components(u, tol)[inverse]
    else:
        labels = inverse
    if extra is not None and len(extra):
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        extra = np.asarray(extra, dtype=np.int64)
        k = int(labels.max()) + 1
        g = coo_matrix(
            (np.ones(len(extra)), (labels[extra[:, 0]], labels[extra[:, 1]])), shape=(k, k)
        )
        _, lab2 = connected_components(g, directed=False)
        labels = lab2[labels]
    rep = np.full(int(labels.max()) + 1, n, dtype=np.int64)
    np.minimum.at(rep, labels, np.arange(n))
    return rep[labels]


#: Cell pairs with more candidate point pairs than this are tested with a k-d tree query
#: (O(n log n)) instead of all their point pairs.
_DENSE_PAIRS = 1024
#: Point pairs tested at once (bounds the temporary arrays).
_CHUNK = 1 << 20

# half of the neighbour offsets of a cell of side tol / sqrt(2): cells up to two apart can
# hold points within tol (the other half is the same pairs seen from the other cell)
_OFFSETS = [(1, 0), (2, 0)] + [(dx, dy) for dy in (1, 2) for dx in range(-2, 3)]


def _close_cell_pairs(u, tol, order, start, count, la, lb) -> np.ndarray:
    """Indices into ``la``/``lb`` of the cell pairs with a point pair within ``tol``."""
    na, nb = count[la], count[lb]
    tot = na * nb
    pair = np.repeat(np.arange(len(la)), tot)
    local = np.arange(int(tot.sum())) - np.repeat(np.cumsum(tot) - tot, tot)
    pa = order[start[la[pair]] + local // nb[pair]]
    pb = order[start[lb[pair]] + local % nb[pair]]
    d2 = ((u[pa] - u[pb]) ** 2).sum(axis=1)
    return np.unique(pair[d2 <= tol * tol])


def _tolerance_components(u: np.ndarray, tol: float) -> np.ndarray:
    """Component label of every point of ``u`` (N, 2) (distinct) in its tolerance graph.

    Points are binned into square cells of side ``tol / sqrt(2)``: all points of a cell are
    within ``tol`` of each other, so a cell is one component.  Two cells (at most two apart)
    are joined when some pair of their points is within ``tol``; small cell pairs test all
    their point pairs, dense ones query a k-d tree of one cell with the other's points, so
    no input enumerates a quadratic number of pairs.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    lo = u.min(axis=0)
    side = tol / math.sqrt(2.0)
    cf = np.floor((u - lo) / side)
    if not np.isfinite(cf).all() or cf.max() > 2.0**52:
        # tol below the float resolution of the coordinates: distinct points are further
        # apart than tol except within a few ulps; the tree pairs are then few
        pairs = cKDTree(u).query_pairs(tol, output_type="ndarray")
        g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(u),) * 2)
        return connected_components(g, directed=False)[1]
    c = cf.astype(np.int64)
    # dense ranks of the cell coordinates keep the combined key small (<= N^2)
    ux, rx = np.unique(c[:, 0], return_inverse=True)
    uy, ry = np.unique(c[:, 1], return_inverse=True)
    ny = len(uy)
    key = rx.ravel() * ny + ry.ravel()
    cells, cell_of = np.unique(key, return_inverse=True)
    cell_of = cell_of.ravel()
    ncell = len(cells)
    order = np.argsort(cell_of, kind="stable")
    start = np.searchsorted(cell_of[order], np.arange(ncell + 1))
    count = np.diff(start)
    cx, cy = ux[cells // ny], uy[cells % ny]
    src, dst = [], []
    trees: dict = {}  # k-d trees of the dense cells, built once
    for dx, dy in _OFFSETS:
        # the neighbour cell (cx + dx, cy + dy), if occupied
        ix = np.searchsorted(ux, cx + dx)
        iy = np.searchsorted(uy, cy + dy)
        ok = (ix < len(ux)) & (iy < ny)
        ok[ok] &= (ux[ix[ok]] == cx[ok] + dx) & (uy[iy[ok]] == cy[ok] + dy)
        a = np.flatnonzero(ok)
        if len(a) == 0:
            continue
        b = np.searchsorted(cells, ix[a] * ny + iy[a])
        found = b < ncell
        found[found] &= cells[b[found]] == ix[a[found]] * ny + iy[a[found]]
        a, b = a[found], b[found]
        work = count[a] * count[b]
        light = work <= _DENSE_PAIRS
        la, lb = a[light], b[light]
        # every point pair of the light cell pairs, vectorised in chunks of bounded size
        csum = np.cumsum(work[light])
        k0 = 0
        while k0 < len(la):
            k1 = int(np.searchsorted(csum, (csum[k0 - 1] if k0 else 0) + _CHUNK, "right"))
            k1 = max(k1, k0 + 1)
            hit = _close_cell_pairs(u, tol, order, start, count, la[k0:k1], lb[k0:k1])
            src.append(la[k0:k1][hit])
            dst.append(lb[k0:k1][hit])
            k0 = k1
        for ca, cb in zip(a[~light].tolist(), b[~light].tolist(), strict=True):
            if count[ca] < count[cb]:
                big, small = cb, ca
            else:
                big, small = ca, cb
            if big not in trees:
                trees[big] = cKDTree(u[order[start[big] : start[big + 1]]])
            pts = u[order[start[small] : start[small + 1]]]
            dist, _ = trees[big].query(pts, k=1, distance_upper_bound=tol * (1 + DEGENERACY_RTOL))
            if np.any(dist <= tol):
                src.append(np.array([ca]))
                dst.append(np.array([cb]))
    if src:
        s, t = np.concatenate(src), np.concatenate(dst)
    else:
        s = t = np.zeros(0, dtype=np.int64)
    g = coo_matrix((np.ones(len(s)), (s, t)), shape=(ncell, ncell))
    return connected_components(g, directed=False)[1][cell_of]


def _candidate_pairs(
    v: np.ndarray, e: np.ndarray, tol: float, only: np.ndarray | None = None
) -> np.ndarray:
    """Edge pairs ``i < j`` whose bounding boxes, grown by ``tol``, overlap.

    With a boolean mask ``only``, just the pairs with at least one edge in it.

    A shapely ``STRtree`` of the segments' boxes answers the box queries (envelope tests
    only, which is much faster than GEOS distance predicates); the exact tests are done in
    :func:`_interactions` with NumPy.
    """
    if len(e) < 2 or (only is not None and not only.any()):
        return np.zeros((0, 2), dtype=np.int64)
    import shapely

    p, q = v[e[:, 0]], v[e[:, 1]]
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    if only is not None and int(only.sum()) <= 256:
        # few changed edges: a direct box test against all edges beats building a tree
        sel = np.flatnonzero(only)
        found = []
        block = max(1, int(4e6 // len(e)))
        for start in range(0, len(sel), block):
            s_ = sel[start : start + block]
            hit = (
                (lo[None, :, 0] <= hi[s_, None, 0] + tol)
                & (hi[None, :, 0] >= lo[s_, None, 0] - tol)
                & (lo[None, :, 1] <= hi[s_, None, 1] + tol)
                & (hi[None, :, 1] >= lo[s_, None, 1] - tol)
            )
            r, c = np.nonzero(hit)
            found.append(np.column_stack([s_[r], c]))
        a, b = np.concatenate(found).T
        keep = a != b
        pairs = np.column_stack([np.minimum(a, b), np.maximum(a, b)])[keep]
        return _unique_pairs(pairs, len(e))
    # a two-point line from one box corner to the other has that box as its envelope, and
    # vectorised line creation is much cheaper than polygons
    index = np.repeat(np.arange(len(e)), 2)
    boxes = shapely.linestrings(np.stack([lo, hi], axis=1).reshape(-1, 2), indices=index)
    grown = shapely.linestrings(
        np.stack([lo - tol, hi + tol], axis=1).reshape(-1, 2), indices=index
    )
    tree = shapely.STRtree(boxes)
    if only is None:
        qq = tree.query(grown)
        qq = qq[:, qq[0] < qq[1]]
        return qq.T.astype(np.int64)
    sel = np.flatnonzero(only)
    qq = tree.query(grown[sel])
    a, b = sel[qq[0]], qq[1]
    keep = a != b
    pairs = np.column_stack([np.minimum(a, b), np.maximum(a, b)])[keep]
    return _unique_pairs(pairs, len(e))


def _unique_pairs(pairs: np.ndarray, n: int) -> np.ndarray:
    """Sorted unique rows of a (K, 2) array of indices in ``0..n-1`` (1D keys: fast)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0:
        return pairs
    key = np.sort(pairs[:, 0] * np.int64(n) + pairs[:, 1])
    key = key[np.concatenate([[True], key[1:] != key[:-1]])]
    return np.column_stack([key // n, key % n])


def _duplicate_groups(e: np.ndarray, n_vertices: int) -> list[np.ndarray]:
    """Groups (ascending edge indices) of edges joining the same two vertices."""
    if len(e) < 2:
        return []
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    key = lo * np.int64(max(n_vertices, 1)) + hi
    order = np.argsort(key, kind="stable")
    ks = key[order]
    start = np.flatnonzero(np.concatenate([[True], ks[1:] != ks[:-1]]))
    sizes = np.diff(np.concatenate([start, [len(ks)]]))
    return [order[a : a + n] for a, n in zip(start[sizes > 1], sizes[sizes > 1], strict=True)]


def _point_segment(x, a, b):
    """Parameter ``t`` of the projection of ``x`` on ``a + t (b - a)`` and the distance."""
    d = b - a
    l2 = np.einsum("ij,ij->i", d, d)
    t = np.einsum("ij,ij->i", x - a, d) / np.where(l2 > 0, l2, 1.0)
    tc = np.clip(t, 0.0, 1.0)
    dist = np.linalg.norm(a + tc[:, None] * d - x, axis=1)
    return t, dist


def _interactions(v, e, pairs, tol):
    """Split requests ``(edge, vertex, pair)`` and crossings ``(edge_i, edge_j, point)``."""
    i, j = pairs[:, 0], pairs[:, 1]
    a0, a1 = v[e[i, 0]], v[e[i, 1]]
    b0, b1 = v[e[j, 0]], v[e[j, 1]]
    la = np.linalg.norm(a1 - a0, axis=1)
    lb = np.linalg.norm(b1 - b0, axis=1)
    split_edge, split_vertex, split_pair, end_merge, end_pair = [], [], [], [], []
    k = np.arange(len(pairs))
    # endpoints of one segment on the other's interior
    for pts, vid, seg0, seg1, seg, length in (
        (b0, e[j, 0], a0, a1, i, la),
        (b1, e[j, 1], a0, a1, i, la),
        (a0, e[i, 0], b0, b1, j, lb),
        (a1, e[i, 1], b0, b1, j, lb),
    ):
        t, dist = _point_segment(pts, seg0, seg1)
        other = (vid != e[seg, 0]) & (vid != e[seg, 1])
        close = (dist <= tol) & other
        inside = close & (t * length > tol) & ((1 - t) * length > tol)
        split_edge.append(seg[inside])
        split_vertex.append(vid[inside])
        split_pair.append(k[inside])
        # within tol of the segment but its projection within tol of an end: that end and
        # the vertex must become one (they are at most sqrt(2) tol apart)
        end = close & ~inside
        near_end = np.where(t < 0.5, e[seg, 0], e[seg, 1])
        end_merge.append(np.column_stack([vid[end], near_end[end]]))
        end_pair.append(k[end])
    # proper crossings in both interiors
    r, s = a1 - a0, b1 - b0
    denom = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    qp = b0 - a0
    nonpar = np.abs(denom) > DEGENERACY_RTOL * la * lb
    dsafe = np.where(nonpar, denom, 1.0)
    t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / dsafe
    u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / dsafe
    margin_a = np.maximum(tol, DEGENERACY_RTOL * la) / np.where(la > 0, la, 1.0)
    margin_b = np.maximum(tol, DEGENERACY_RTOL * lb) / np.where(lb > 0, lb, 1.0)
    cross = nonpar & (t > margin_a) & (t < 1 - margin_a) & (u > margin_b) & (u < 1 - margin_b)
    shared = (
        (e[i, 0] == e[j, 0]) | (e[i, 0] == e[j, 1]) | (e[i, 1] == e[j, 0]) | (e[i, 1] == e[j, 1])
    )
    cross &= ~shared
    points = a0[cross] + t[cross, None] * r[cross]
    # segments that really cross within ``tol`` of an end of each, at two different end
    # vertices farther apart than ``tol``: neither end lies on the other's interior, so
    # the two ends must be merged
    hit = nonpar & ~shared & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    near_a = np.minimum(t, 1 - t) * la <= tol
    near_b = np.minimum(u, 1 - u) * lb <= tol
    both = hit & near_a & near_b
    pa = np.where(t < 0.5, e[i, 0], e[i, 1])[both]
    pb = np.where(u < 0.5, e[j, 0], e[j, 1])[both]
    return (
        np.concatenate(split_edge),
        np.concatenate(split_vertex),
        np.concatenate(split_pair),
        i[cross],
        j[cross],
        points,
        np.concatenate([np.column_stack([pa, pb]), *end_merge]),
        np.concatenate([k[both], *end_pair]),
    )


def find_crossings(
    vertices_coords, edges_vertices, *, tol: float | None = None, only: np.ndarray | None = None
) -> np.ndarray:
    """Pairs of edges that cross, overlap or touch other than at a shared end vertex.

    Parameters
    ----------
    vertices_coords : (V, 2) or (V, 3) float
        A flat pattern.
    edges_vertices : (E, 2) int
    tol : float, optional
        Distance below which a vertex counts as lying on an edge; default ``1e-9`` times
        the pattern diameter.
    only : (E,) bool, optional
        Report only pairs involving at least one of these edges.

    Returns
    -------
    (K, 2) int
        Edge index pairs ``i < j``, sorted.

    Examples
    --------
    >>> v = [[0, 0], [2, 0], [1, -1], [1, 1], [3, 0]]
    >>> find_crossings(v, [[0, 1], [2, 3], [1, 4]]).tolist()
    [[0, 1]]
    """
    v = _as_xy(vertices_coords)
    e = np.asarray(edges_vertices, dtype=np.int64).reshape(-1, 2)
    if tol is None:
        tol = 1e-3 * _default_tol(v)
    pairs = _candidate_pairs(v, e, tol, only)
    if len(pairs) == 0:
        return pairs
    _se, _sv, hit_pair, ci, cj, _, _merge, merge_pair = _interactions(v, e, pairs, tol)
    touched = np.zeros(len(pairs), dtype=bool)
    touched[hit_pair] = True
    touched[merge_pair] = True
    out = pairs[touched]
    if len(ci):
        out = np.concatenate([out, np.column_stack([ci, cj])])
    # also identical edges (same vertex pair) overlap completely
    dup = [
        (members[0], m)
        for members in _duplicate_groups(e, len(v))
        for m in members[1:]
        if only is None or only[members[0]] or only[m]
    ]
    if dup:
        out = np.concatenate([out, np.array(dup, dtype=np.int64).reshape(-1, 2)])
    if len(out) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    return _unique_pairs(np.sort(out, axis=1), len(e))


def _near_new_vertices(v, e, new_ids, tol) -> np.ndarray:
    """Edges within ``tol`` of a new vertex they do not end at, and the edges at it.

    A crossing point of two edges can land near a third (nearly concurrent lines); the
    sub-edges around it are then the only ones that can newly touch something.
    """
    import shapely

    mask = np.zeros(len(e), dtype=bool)
    p, q = v[e[:, 0]], v[e[:, 1]]
    lo, hi = np.minimum(p, q) - tol, np.maximum(p, q) + tol
    index = np.repeat(np.arange(len(e)), 2)
    tree = shapely.STRtree(
        shapely.linestrings(np.stack([lo, hi], axis=1).reshape(-1, 2), indices=index)
    )
    pt_idx, edge_idx = tree.query(shapely.points(v[new_ids]))
    if len(pt_idx) == 0:
        return mask
    vid = new_ids[pt_idx]
    _, dist = _point_segment(v[vid], p[edge_idx], q[edge_idx])
    own = (e[edge_idx, 0] == vid) | (e[edge_idx, 1] == vid)
    hit = (dist <= tol) & ~own
    if hit.any():
        mask[edge_idx[hit]] = True
        touched = np.zeros(len(v), dtype=bool)
        touched[vid[hit]] = True
        mask |= touched[e[:, 0]] | touched[e[:, 1]]
    return mask


def _drop_duplicates(e, a, f, orig, rep: PlanarizeReport) -> np.ndarray:
    """Sorted indices of the edges to keep: one per vertex pair, the highest priority
    (then first drawn); disagreeing duplicates are recorded in ``rep.conflicts``."""
    key = np.sort(e, axis=1)
    prio = np.zeros(len(a), dtype=np.int64)
    for letter, rank in PRIORITY.items():
        prio[a == letter] = rank
    order = np.lexsort((orig, -prio, key[:, 1], key[:, 0]))
    ks = key[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = (ks[1:] != ks[:-1]).any(axis=1)
    if not first.all():
        group = np.cumsum(first) - 1
        kept_of_group = order[first]
        for pos in np.flatnonzero(~first):
            k, dropped = kept_of_group[group[pos]], order[pos]
            fa, fb = f[k], f[dropped]
            same_angle = (np.isnan(fa) and np.isnan(fb)) or fa == fb
            if a[k] != a[dropped] or not same_angle:
                rep.conflicts.append(
                    (
                        int(orig[k]),
                        int(orig[dropped]),
                        str(a[k]),
                        str(a[dropped]),
                        float(fa),
                        float(fb),
                    )
                )
        rep.duplicates += int((~first).sum())
    return np.sort(order[first])


def _one_pass(v, e, a, f, orig, tol, rep: PlanarizeReport, extra=None, dirty=None):
    """One round; ``dirty`` marks the edges that changed since the last round (None: all).

    Returns the new arrays, vertex pairs to merge next round, and the new ``dirty`` mask
    (sub-edges next to split points that were not exactly on their edge).
    """
    n_v = len(v)
    # 1. merge vertices
    root = _merge_vertices(v, tol, extra)
    rep.merged_vertices += int((root != np.arange(n_v)).sum())
    moved = (root[e] != e).any(axis=1)
    e = root[e]
    dirty = None if dirty is None else (dirty | moved)
    # 2. zero-length edges
    keep = e[:, 0] != e[:, 1]
    rep.zero_length += int((~keep).sum())
    e, a, f, orig = e[keep], a[keep], f[keep], orig[keep]
    if dirty is not None:
        dirty = dirty[keep]
    # identical edges (a drawing repeated many times over) are dropped before the pairwise
    # tests, which would otherwise grow with the square of the number of copies
    sel = _drop_duplicates(e, a, f, orig, rep)
    if len(sel) < len(e):
        e, a, f, orig = e[sel], a[sel], f[sel], orig[sel]
        if dirty is not None:
            dirty = dirty[sel]
    # 3. interactions
    pairs = _candidate_pairs(v, e, tol, dirty)
    if len(pairs):
        se, sv, _, ci, cj, pts, merge, _ = _interactions(v, e, pairs, tol)
    else:
        se = sv = ci = cj = np.zeros(0, dtype=np.int64)
        pts = np.zeros((0, 2))
        merge = np.zeros((0, 2), dtype=np.int64)
    if len(pts):
        # merge new points with each other and with existing vertices
        allpts = np.concatenate([v, pts])
        root2 = _merge_vertices(allpts, tol)
        used = root2[n_v:]
        fresh = used >= n_v
        uniq_new = np.unique(used[fresh])
        remap = np.full(len(allpts), -1, dtype=np.int64)
        remap[uniq_new] = n_v + np.arange(len(uniq_new))
        vid = np.where(fresh, remap[used], used)
        v = np.concatenate([v, allpts[uniq_new]])
        rep.new_vertices += len(uniq_new)
        se = np.concatenate([se, ci, cj])
        sv = np.concatenate([sv, vid, vid])
    # 4. cut edges at their split points
    new_dirty = np.zeros(len(e), dtype=bool)
    if len(se):
        rep.splits += len(np.unique(se))
        ne = len(e)
        edge_ids = np.concatenate([np.arange(ne), np.arange(ne), se])
        verts = np.concatenate([e[:, 0], e[:, 1], sv])
        p0, p1 = v[e[edge_ids, 0]], v[e[edge_ids, 1]]
        d = p1 - p0
        dd = np.einsum("ij,ij->i", d, d)
        rel = v[verts] - p0
        t = np.einsum("ij,ij->i", rel, d) / dd
        t[:ne], t[ne : 2 * ne] = 0.0, 1.0
        # a split point off its segment (a snapped T-junction or merged crossing) bends the
        # sub-edges next to it by up to tol: only those can meet other edges anew.  Exact
        # crossing points (off by rounding only) leave the sub-edges inside the segment.
        off = np.abs(rel[:, 0] * d[:, 1] - rel[:, 1] * d[:, 0]) / np.sqrt(dd)
        snapped = off > 1e-3 * tol
        snapped[: 2 * ne] = False
        order = np.lexsort((t, edge_ids))
        edge_ids, verts, snapped = edge_ids[order], verts[order], snapped[order]
        same = edge_ids[1:] == edge_ids[:-1]
        src = edge_ids[:-1][same]
        sub = np.column_stack([verts[:-1][same], verts[1:][same]])
        bent = (snapped[:-1] | snapped[1:])[same]
        ok = sub[:, 0] != sub[:, 1]
        e, src, bent = sub[ok], src[ok], bent[ok]
        a, f, orig, new_dirty = a[src], f[src], orig[src], bent
        if len(v) > n_v:
            new_dirty |= _near_new_vertices(v, e, np.arange(n_v, len(v)), tol)
    # 5. duplicates
    sel = _drop_duplicates(e, a, f, orig, rep)
    e, a, f, orig = e[sel], a[sel], f[sel], orig[sel]
    return v, e, a, f, orig, merge, new_dirty[sel]


def planarize(
    vertices_coords,
    edges_vertices,
    edges_assignment,
    edges_foldAngle,
    *,
    tol: float | None = None,
    return_report: bool = False,
):
    """Make segments a planar graph: merge, split at crossings/T-junctions, deduplicate.

    Parameters
    ----------
    vertices_coords : (V, 2) or (V, 3) float
        Flat positions (z must be 0).
    edges_vertices : (E, 2) int
    edges_assignment : (E,) str
    edges_foldAngle : (E,) float
        NaN for none.
    tol : float, optional
        Merge/touch distance; default ``1e-6`` times the bounding-box diameter.
    return_report : bool
        Also return a :class:`PlanarizeReport`.

    Returns
    -------
    vertices : (V', 2) float
    edges : (E', 2) int
    assignment : (E',) str
    fold_angle : (E',) float
        Each new edge inherits the assignment and angle of the input edge it lies on.
    report : PlanarizeReport
        Only with ``return_report=True``.

    Raises
    ------
    PatternError
        Bad shapes or indices, or crossings that remain after repeated passes.

    Examples
    --------
    Two crossing creases inside a square become four creases meeting at the centre:

    >>> v = [[0, 0], [2, 0], [2, 2], [0, 2]]
    >>> e = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]]
    >>> v2, e2, a2, f2 = planarize(v, e, list("BBBBMV"), [np.nan] * 4 + [-180, 180])
    >>> len(v2), len(e2), v2[4].tolist(), sorted(a2.tolist())
    (5, 8, [1.0, 1.0], ['B', 'B', 'B', 'B', 'M', 'M', 'V', 'V'])
    """
    v = _as_xy(vertices_coords)
    e = np.asarray(edges_vertices)
    if e.size == 0:
        e = e.reshape(0, 2)
    if e.ndim != 2 or e.shape[1] != 2:
        raise PatternError(f"edges_vertices must have shape (E, 2), got {e.shape}")
    e = e.astype(np.int64)
    if len(e) and (e.min() < 0 or e.max() >= len(v)):
        i = int(np.flatnonzero(((e < 0) | (e >= len(v))).any(axis=1))[0])
        raise PatternError(
            f"refers to vertex {e[i].tolist()} but there are {len(v)} vertices",
            element=f"edge {i}",
        )
    a = np.asarray(list(edges_assignment), dtype="<U1")
    f = np.asarray(edges_foldAngle, dtype=float).copy()
    if a.shape != (len(e),) or f.shape != (len(e),):
        raise PatternError(
            f"edges_assignment {a.shape} and edges_foldAngle {f.shape} must have one entry per "
            f"edge ({len(e)})"
        )
    if tol is None:
        tol = _default_tol(v)
    tol = float(tol)
    rep = PlanarizeReport(tol=tol)
    orig = np.arange(len(e))
    merge, dirty = None, None
    for _ in range(6):
        v, e, a, f, orig, merge, dirty = _one_pass(v, e, a, f, orig, tol, rep, merge, dirty)
        # every pair was tested this round except pairs of unchanged edges (tested before);
        # sub-edges inside their old segment cannot meet anything new, so only the bent
        # ones (next to snapped split points) are checked again
        if dirty.any():
            left = find_crossings(v, e, tol=0.5 * tol, only=dirty)
        else:
            left = np.zeros((0, 2), dtype=np.int64)
        if len(left) == 0 and len(merge) == 0:
            break
        # next round: the edges still in trouble (plus, inside it, those moved by merges)
        dirty = np.zeros(len(e), dtype=bool)
        dirty[left.ravel()] = True
    else:
        i, j = (int(x) for x in left[0])
        raise PatternError(
            f"still crosses edge {int(orig[j])} after planarizing (tolerance {tol:.3g}); "
            f"{len(left)} pairs left",
            element=f"edge {int(orig[i])}",
        )
    used = np.zeros(len(v), dtype=bool)
    used[e.ravel()] = True
    rep.unused_vertices = int((~used).sum())
    new_index = np.cumsum(used) - 1
    v, e = v[used], new_index[e]
    if return_report:
        return v, e, a, f, rep
    return v, e, a, f


# --------------------------------------------------------------------------------------
# cutting the sheet open along C edges
# --------------------------------------------------------------------------------------
def _rotation(v: np.ndarray, e: np.ndarray):
    """Half-edge rotation system: ``src, dst, next, walk, area, order, start, deg``."""
    m = len(e)
    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    d = v[dst] - v[src]
    ang = np.arctan2(d[:, 1], d[:, 0])
    order = np.lexsort((ang, src))  # outgoing half-edges of each vertex, counter-clockwise
    deg = np.bincount(src, minlength=len(v))
    start = np.concatenate([[0], np.cumsum(deg)[:-1]])
    pos = np.empty(2 * m, dtype=np.int64)
    pos[order] = np.arange(2 * m)
    twin = np.concatenate([np.arange(m, 2 * m), np.arange(m)])
    # next(h) = the outgoing half-edge at dst(h) just clockwise of twin(h)
    t = twin
    local = pos[t] - start[src[t]]
    prev_local = (local - 1) % deg[src[t]]
    nxt = order[start[src[t]] + prev_local]
    walk = np.full(2 * m, -1, dtype=np.int64)
    n_walks = 0
    for h0 in range(2 * m):
        if walk[h0] >= 0:
            continue
        h = h0
        while walk[h] < 0:
            walk[h] = n_walks
            h = nxt[h]
        n_walks += 1
    cross = v[src, 0] * v[dst, 1] - v[dst, 0] * v[src, 1]
    area = 0.5 * np.bincount(walk, weights=cross, minlength=n_walks)
    return src, dst, twin, nxt, walk, area, order, start, deg, ang


def _outside_walks(v, e, a, src, twin, walk, area) -> np.ndarray:
    """Walks that are not paper: outer walks and holes (all-B/C walks enclosed by sheet)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n_walks = len(area)
    n = len(v)
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    _, comp = connected_components(g, directed=False)
    wcomp = np.zeros(n_walks, dtype=np.int64)
    wcomp[walk] = comp[src]
    # the outer walk of each component: the one of least signed area (it is <= 0)
    outer = np.zeros(n_walks, dtype=bool)
    best = {}
    for w in range(n_walks):
        c = wcomp[w]
        if c not in best or area[w] < area[best[c]]:
            best[c] = w
    outer[list(best.values())] = True
    m = len(e)
    boundary_edge = np.isin(a, ["B", "C"])
    he_boundary = np.concatenate([boundary_edge, boundary_edge])
    all_boundary = np.ones(n_walks, dtype=bool)
    np.logical_and.at(all_boundary, walk, he_boundary)
    other_bounded = np.ones(n_walks, dtype=bool)
    np.logical_and.at(other_bounded, walk, ~outer[walk[twin]])
    hole = ~outer & all_boundary & other_bounded
    del m
    return outer | hole


def open_cuts(vertices_coords, edges_vertices, edges_assignment, edges_foldAngle, *, gap):
    """Cut a flat sheet open along its ``C`` edges.

    Around every vertex the sectors between consecutive edges are grouped into runs of
    paper not separated by a cut or by the outside (the outer region or a hole).  A vertex
    with two or more runs is split into one copy per run (an interior point of a slit, or a
    point where a cut meets the boundary), each copy keeping the edges of its run and moved
    by ``gap`` along its run's bisector (the package's model refuses coincident vertices).
    A slit tip (one cut, paper all around) is not split.  Each cut edge becomes one
    boundary edge ``B`` per side; a cut edge between two tips is first halved so that it
    opens.

    Parameters
    ----------
    vertices_coords : (V, 2) float
    edges_vertices : (E, 2) int
        A planar graph (see :func:`planarize`).
    edges_assignment : (E,) str
    edges_foldAngle : (E,) float
    gap : float
        Distance each copy moves into its own side.

    Returns
    -------
    vertices : (V', 2) float
    edges : (E', 2) int
    assignment : (E',) str
        The former cut edges are ``B``.
    fold_angle : (E',) float
    is_cut : (E',) bool
        Edges that came from a cut.

    Examples
    --------
    A square with a cut from the middle of its bottom edge to the centre:

    >>> v = [[0, 0], [1, 0], [2, 0], [2, 2], [0, 2], [1, 1]]
    >>> e = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 0], [1, 5]]
    >>> v2, e2, a2, f2, cut = open_cuts(v, e, list("BBBBBC"), [np.nan] * 6, gap=1e-3)
    >>> len(v2), len(e2), a2.tolist().count("B"), int(cut.sum())
    (7, 7, 7, 2)
    """
    v = _as_xy(vertices_coords)
    e = np.asarray(edges_vertices, dtype=np.int64).reshape(-1, 2).copy()
    a = np.asarray(list(edges_assignment), dtype="<U1").copy()
    f = np.asarray(edges_foldAngle, dtype=float).copy()
    if not (a == "C").any():
        return v, e, a, f, np.zeros(len(e), dtype=bool)
    for _attempt in range(2):
        src, dst, twin, nxt, walk, area, order, start, deg, ang = _rotation(v, e)
        outside = _outside_walks(v, e, a, src, twin, walk, area)
        m = len(e)
        he_cut = np.concatenate([a == "C", a == "C"])
        cut_deg = np.bincount(src[he_cut], minlength=len(v))
        touches_outside = np.zeros(len(v), dtype=bool)
        touches_outside[src[outside[walk]]] = True
        tip = (cut_deg == 1) & ~touches_outside
        cut_idx = np.flatnonzero(a == "C")
        both_tips = cut_idx[tip[e[cut_idx, 0]] & tip[e[cut_idx, 1]]]
        if _attempt == 1 or len(both_tips) == 0:
            break
        # halve cut edges between two tips so that the slit has an interior vertex
        mids = 0.5 * (v[e[both_tips, 0]] + v[e[both_tips, 1]])
        new_ids = len(v) + np.arange(len(both_tips))
        v = np.concatenate([v, mids])
        second = np.column_stack([new_ids, e[both_tips, 1]])
        e[both_tips, 1] = new_ids
        e = np.concatenate([e, second])
        a = np.concatenate([a, a[both_tips]])
        f = np.concatenate([f, f[both_tips]])
    n = len(v)
    v0 = v.copy()
    # copy of the vertex for the sector after each outgoing half-edge (its left side)
    sector_copy = src.copy()  # indexed by half-edge: copy owning the sector CCW after it
    new_pos: list[np.ndarray] = []
    next_id = n
    for vid in np.unique(src[he_cut]):
        k = int(deg[vid])
        outs = order[start[vid] : start[vid] + k]
        paper = ~outside[walk[outs]]  # sector i (after outs[i]) is paper
        # sector i-1 and i are joined across outs[i] iff outs[i] is not a cut and both paper
        joined = ~he_cut[outs] & paper & np.roll(paper, 1)
        if not paper.any():
            continue
        # label runs of paper sectors
        label = np.full(k, -1, dtype=np.int64)
        starts_run = [i for i in range(k) if paper[i] and not joined[i]]
        if not starts_run:  # paper all around with no separator: one run
            continue
        for r, i0 in enumerate(starts_run):
            i = i0
            while paper[i] and label[i] < 0:
                label[i] = r
                i = (i + 1) % k
                if not joined[i]:
                    break
        n_runs = len(starts_run)
        if n_runs < 2:
            continue
        ids = [int(vid)] + list(range(next_id, next_id + n_runs - 1))
        next_id += n_runs - 1
        a_out = ang[outs]
        for r, i0 in enumerate(starts_run):
            members = np.flatnonzero(label == r)
            last = members[-1] if len(members) else i0
            # angular span from outs[i0] counter-clockwise to outs[last + 1]
            end_i = (int(last) + 1) % k
            span = (a_out[end_i] - a_out[i0]) % (2 * np.pi)
            if span == 0:
                span = 2 * np.pi
            mid = a_out[i0] + 0.5 * span
            pos_r = v0[vid] + gap * np.array([np.cos(mid), np.sin(mid)])
            if r == 0:
                v[vid] = pos_r
            else:
                new_pos.append(pos_r)
            sector_copy[outs[members]] = ids[r]
        # sectors that are outside keep the original id (unused by paper edges)
    if new_pos:
        v = np.concatenate([v, np.array(new_pos)])
    # left copy of half-edge h at src(h): sector after h; right copy: sector before h
    left = sector_copy
    prev_at_src = np.empty(2 * m, dtype=np.int64)
    for vid_start, k in zip(start.tolist(), deg.tolist(), strict=True):
        outs = order[vid_start : vid_start + k]
        prev_at_src[outs] = np.roll(outs, 1)
    right = sector_copy[prev_at_src]
    paper_left = ~outside[walk]
    out_e, out_a, out_f, out_cut = [], [], [], []
    for k in range(m):
        h, t = k, k + m
        if a[k] != "C":
            u = left[h] if paper_left[h] else right[h]
            w = left[t] if paper_left[t] else right[t]
            out_e.append((u, w))
            out_a.append(a[k])
            out_f.append(f[k])
            out_cut.append(False)
            continue
        sides = set()
        if paper_left[h]:  # the paper on the left of u -> w
            sides.add((int(left[h]), int(right[t])))
        if paper_left[t]:  # the paper on the right of u -> w
            sides.add((int(right[h]), int(left[t])))
        if not sides:
            p, q = v0[e[k, 0]], v0[e[k, 1]]
            raise PatternError(
                f"cut from {p.tolist()} to {q.tolist()} has no paper on either side: it lies "
                "outside the sheet, or floats inside a face without touching a crease or the "
                "boundary (a face with a hole, which FOLD faces cannot represent)",
                element=f"edge {k}",
            )
        for u, w in sorted(sides):
            out_e.append((u, w))
            out_a.append("B")
            out_f.append(np.nan)
            out_cut.append(True)
    e2 = np.array(out_e, dtype=np.int64).reshape(-1, 2)
    return v, e2, np.array(out_a, dtype="<U1"), np.array(out_f, dtype=float), np.array(out_cut)
