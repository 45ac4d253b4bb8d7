"""What lies near what in a drawing: tolerance clusters of points and candidate edge pairs.

The search half of :func:`origami.pattern.planarize.planarize`.  :func:`merge_vertices`
labels every vertex with the lowest index of its tolerance cluster (exact duplicates
collapsed first, the rest binned into cells of side ``tol / sqrt(2)`` so that only
neighbouring cells are compared: near-linear whatever the input);
:func:`candidate_pairs` lists the edge pairs whose grown bounding boxes overlap (a shapely
``STRtree`` of the boxes); :func:`duplicate_groups` groups edges joining the same vertices
and :func:`point_segment` projects points on segments.

>>> import numpy as np
>>> merge_vertices(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1e-9]]), 1e-6).tolist()
[0, 1, 0]
"""

from __future__ import annotations

import math

import numpy as np

from origami.tolerances import DEGENERACY_RTOL

__all__ = [
    "candidate_pairs",
    "duplicate_groups",
    "merge_vertices",
    "point_segment",
    "unique_pairs",
]


def merge_vertices(v: np.ndarray, tol: float, extra: np.ndarray | None = None) -> np.ndarray:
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


#: Up to this many edges :func:`candidate_pairs` compares all pairs directly (at most
#: ~45,000 box tests) instead of building a shapely tree.
_ALL_PAIRS_MAX_EDGES = 300


def candidate_pairs(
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
    p, q = v[e[:, 0]], v[e[:, 1]]
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    if only is None and len(e) <= _ALL_PAIRS_MAX_EDGES:
        # a small pattern: every pair's boxes at once (the tree's own test), no tree to build
        # and no shapely import (``origami simulate`` of the Fig. 1 scene checks 13 edges)
        a, b = np.triu_indices(len(e), 1)
        hit = ((lo[b, 0] <= hi[a, 0] + tol) & (hi[b, 0] >= lo[a, 0] - tol)
               & (lo[b, 1] <= hi[a, 1] + tol) & (hi[b, 1] >= lo[a, 1] - tol))
        return np.column_stack([a[hit], b[hit]]).astype(np.int64)
    import shapely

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
        return unique_pairs(pairs, len(e))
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
    return unique_pairs(pairs, len(e))


def unique_pairs(pairs: np.ndarray, n: int) -> np.ndarray:
    """Sorted unique rows of a (K, 2) array of indices in ``0..n-1`` (1D keys: fast)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0:
        return pairs
    key = np.sort(pairs[:, 0] * np.int64(n) + pairs[:, 1])
    key = key[np.concatenate([[True], key[1:] != key[:-1]])]
    return np.column_stack([key // n, key % n])


def duplicate_groups(e: np.ndarray, n_vertices: int) -> list[np.ndarray]:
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


def point_segment(x, a, b):
    """Parameter ``t`` of the projection of ``x`` on ``a + t (b - a)`` and the distance."""
    d = b - a
    l2 = np.einsum("ij,ij->i", d, d)
    t = np.einsum("ij,ij->i", x - a, d) / np.where(l2 > 0, l2, 1.0)
    tc = np.clip(t, 0.0, 1.0)
    dist = np.linalg.norm(a + tc[:, None] * d - x, axis=1)
    return t, dist
