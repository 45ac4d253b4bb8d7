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

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import as_xy, refuse_first
from origami.pattern.proximity import (
    candidate_pairs,
    duplicate_groups,
    merge_vertices,
    point_segment,
    unique_pairs,
)
from origami.tolerances import DEGENERACY_RTOL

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
        t, dist = point_segment(pts, seg0, seg1)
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
    v = as_xy(vertices_coords)
    e = np.asarray(edges_vertices, dtype=np.int64).reshape(-1, 2)
    if tol is None:
        tol = 1e-3 * _default_tol(v)
    pairs = candidate_pairs(v, e, tol, only)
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
        for members in duplicate_groups(e, len(v))
        for m in members[1:]
        if only is None or only[members[0]] or only[m]
    ]
    if dup:
        out = np.concatenate([out, np.array(dup, dtype=np.int64).reshape(-1, 2)])
    if len(out) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    return unique_pairs(np.sort(out, axis=1), len(e))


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
    _, dist = point_segment(v[vid], p[edge_idx], q[edge_idx])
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
    root = merge_vertices(v, tol, extra)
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
    pairs = candidate_pairs(v, e, tol, dirty)
    if len(pairs):
        se, sv, _, ci, cj, pts, merge, _ = _interactions(v, e, pairs, tol)
    else:
        se = sv = ci = cj = np.zeros(0, dtype=np.int64)
        pts = np.zeros((0, 2))
        merge = np.zeros((0, 2), dtype=np.int64)
    if len(pts):
        # merge new points with each other and with existing vertices
        allpts = np.concatenate([v, pts])
        root2 = merge_vertices(allpts, tol)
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
    v = as_xy(vertices_coords)
    e = np.asarray(edges_vertices)
    if e.size == 0:
        e = e.reshape(0, 2)
    if e.ndim != 2 or e.shape[1] != 2:
        raise PatternError(f"edges_vertices must have shape (E, 2), got {e.shape}")
    e = e.astype(np.int64)
    if len(e) and (e.min() < 0 or e.max() >= len(v)):
        refuse_first(((e < 0) | (e >= len(v))).any(axis=1),
                     lambda i: f"refers to vertex {e[i].tolist()} but there are {len(v)} vertices",
                     element="edge")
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


def __getattr__(name: str):
    """``open_cuts`` at its old import path, imported on first use (loading a pattern checks
    crossings with this module and does not need :mod:`origami.pattern.cuts`)."""
    if name == "open_cuts":
        from origami.pattern.cuts import open_cuts

        return open_cuts
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
