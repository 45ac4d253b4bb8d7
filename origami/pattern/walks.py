"""Boundary walks of a plane straight-line drawing: ordering and the planarity certificate.

Helpers of :func:`origami.pattern.faces.planar_embedding` (its module docstring gives the
definitions).  :func:`rotation_system` gives the successor of every half-edge (edges sorted
by angle around each vertex), :func:`walk_labels` its cycles (the boundary walks) and
:func:`outer_walks` the unbounded one of each component.  :func:`order_walks` and
:func:`rotate_to_min` put the half-edges of every walk in traversal order from its smallest
vertex.  :func:`certify_areas`, :func:`certify_simple` (every walk is a simple polygon) and
:func:`check_nesting` (components do not cross and sit in holes) together certify that the
drawing is plane; :func:`segment_crossings` is the exact search that names two crossing
edges when the certificate fails.

>>> import numpy as np
>>> xy = np.array([[0.0, 0], [1, 1], [1, 0], [0, 1]])
>>> segment_crossings(xy, np.array([[0, 1], [2, 3]]), None, 0.0)
[(0, 1)]
"""

from __future__ import annotations

import numpy as np

from origami.errors import PatternError
from origami.pattern.int_arrays import unique_ints
from origami.tolerances import DEGENERACY_RTOL, SHOELACE_RTOL

__all__ = [
    "certify_areas",
    "outer_walks",
    "rotation_system",
    "walk_labels",
    "certify_simple",
    "check_nesting",
    "crossing_error",
    "order_walks",
    "raise_crossing",
    "rotate_to_min",
    "segment_crossings",
]


def segment_crossings(xy: np.ndarray, e: np.ndarray, candidates: np.ndarray | None, tol: float):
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


def crossing_error(i: int, j: int, n_pairs: int, source: str | None) -> PatternError:
    return PatternError(
        f"crosses or overlaps edge {j} away from a shared vertex ({n_pairs} such pairs): not "
        "a planar graph; split the edges at their intersections (origami.pattern.planarize)",
        source=source,
        element=f"edge {i}",
    )


def raise_crossing(xy, e, tol, source=None, reason=None) -> None:
    pairs = segment_crossings(xy, e, None, tol)
    if pairs:
        i, j = pairs[0]
        raise crossing_error(i, j, len(pairs), source)
    if reason is not None:
        raise PatternError(reason, source=source)


def order_walks(nxt: np.ndarray, walk: np.ndarray, n_walks: int):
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


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _segments_meet(a, b, c, d) -> np.ndarray:
    """Conservative: True when segments ab and cd may intersect (touching counts)."""
    return (_orient(a, b, c) * _orient(a, b, d) <= 0) & (_orient(c, d, a) * _orient(c, d, b) <= 0)


def certify_simple(xy, e, src, order, wstart, lengths, is_outer, tol, source) -> None:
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
    pairs = segment_crossings(xy, e, cand, tol)
    if pairs:
        i, j = pairs[0]
        raise crossing_error(i, j, len(pairs), source)


def rotate_to_min(order: np.ndarray, wstart: np.ndarray, src: np.ndarray) -> np.ndarray:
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


def check_nesting(xy, src, order, wstart, area, wcomp, is_outer, is_hole, is_sheet, vcomp,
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
        raise crossing_error(i, j, int(diff.sum()) // 2, source)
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


def rotation_system(xy: np.ndarray, e: np.ndarray, source: str | None):
    """Half-edges ``src, dst, twin, next`` of the geometric rotation system.

    Half-edge ``k < E`` is edge ``k`` as stored, ``k + E`` the reverse.  The successor of
    ``u -> v`` is the half-edge leaving ``v`` just clockwise of ``v -> u``.  Two half-edges
    leaving a vertex in the same direction (overlapping edges) are refused.
    """
    ne, nv = len(e), len(xy)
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
    return src, dst, twin, nxt


def walk_labels(nxt: np.ndarray) -> tuple[np.ndarray, int]:
    """Walk (cycle of ``next``) of every half-edge, numbered by their smallest half-edge."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nh = len(nxt)
    perm = coo_matrix((np.ones(nh), (np.arange(nh), nxt)), shape=(nh, nh))
    n_walks, walk = connected_components(perm, directed=True, connection="weak")
    walk = walk.astype(np.int64)
    # renumber walks by their smallest half-edge (deterministic output order)
    first = np.full(n_walks, nh, dtype=np.int64)
    np.minimum.at(first, walk, np.arange(nh))
    renum = np.empty(n_walks, dtype=np.int64)
    renum[np.argsort(first)] = np.arange(n_walks)
    return renum[walk], n_walks


def outer_walks(area: np.ndarray, wcomp: np.ndarray) -> np.ndarray:
    """The outer walk of every component: its walk of smallest signed area (mask)."""
    key = np.lexsort((area, wcomp))
    first_of_comp = np.ones(len(area), dtype=bool)
    first_of_comp[1:] = wcomp[key[1:]] != wcomp[key[:-1]]
    is_outer = np.zeros(len(area), dtype=bool)
    is_outer[key[first_of_comp]] = True
    return is_outer


def certify_areas(xy, e, area, is_outer, tol, source) -> None:
    """Bounded walks must have positive area and outer walks non-positive (else a crossing)."""
    scale = float(np.linalg.norm(np.ptp(xy, axis=0)))
    area_tol = SHOELACE_RTOL * scale * scale  # round-off level of the shoelace sums
    bad_area = ~is_outer & (area <= area_tol)
    if bad_area.any() or (is_outer & (area > area_tol)).any():
        worst = float(area[np.flatnonzero(bad_area)[0]]) if bad_area.any() else 0.0
        raise_crossing(xy, e, tol, source,
                       "the face walks are not those of a plane drawing (a degenerate face "
                       f"of area {worst:.3g})")
