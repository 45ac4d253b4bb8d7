"""Cutting a flat sheet open along its cut (``C``) edges, so that a slit really opens.

:func:`open_cuts` (its docstring gives the rule) is used by the SVG importer after
:func:`~origami.pattern.planarize.planarize`; :func:`rotation_system` and
:func:`outside_walks` give the half-edge structure it needs (which sectors around a vertex
are paper).
"""

from __future__ import annotations

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import as_xy

__all__ = [
    "open_cuts",
    "outside_walks",
    "rotation_system",
]


def rotation_system(v: np.ndarray, e: np.ndarray):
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


def outside_walks(v, e, a, src, twin, walk, area) -> np.ndarray:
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
    v = as_xy(vertices_coords)
    e = np.asarray(edges_vertices, dtype=np.int64).reshape(-1, 2).copy()
    a = np.asarray(list(edges_assignment), dtype="<U1").copy()
    f = np.asarray(edges_foldAngle, dtype=float).copy()
    if not (a == "C").any():
        return v, e, a, f, np.zeros(len(e), dtype=bool)
    v, e, a, f, rot, outside = _halve_tip_cuts(v, e, a, f)
    src, dst, twin, nxt, walk, area, order, start, deg, ang = rot
    he_cut = np.concatenate([a == "C", a == "C"])
    v0 = v.copy()
    v, sector_copy = _split_vertices(v, src, order, start, deg, ang, walk, outside, he_cut, gap)
    # left copy of half-edge h at src(h): sector after h; right copy: sector before h
    m = len(e)
    prev_at_src = np.empty(2 * m, dtype=np.int64)
    for vid_start, k in zip(start.tolist(), deg.tolist(), strict=True):
        outs = order[vid_start : vid_start + k]
        prev_at_src[outs] = np.roll(outs, 1)
    e2, a2, f2, cut = _opened_edges(v0, e, a, f, sector_copy, sector_copy[prev_at_src],
                                    ~outside[walk])
    return v, e2, a2, f2, cut


def _halve_tip_cuts(v, e, a, f):
    """Halve every cut edge between two slit tips (so that the slit has an interior vertex).

    Returns the new ``v, e, a, f``, the :func:`rotation_system` of the result and the mask
    of its :func:`outside_walks`.
    """
    for _attempt in range(2):
        rot = rotation_system(v, e)
        src, dst, twin, nxt, walk, area, order, start, deg, ang = rot
        outside = outside_walks(v, e, a, src, twin, walk, area)
        he_cut = np.concatenate([a == "C", a == "C"])
        cut_deg = np.bincount(src[he_cut], minlength=len(v))
        touches_outside = np.zeros(len(v), dtype=bool)
        touches_outside[src[outside[walk]]] = True
        tip = (cut_deg == 1) & ~touches_outside
        cut_idx = np.flatnonzero(a == "C")
        both_tips = cut_idx[tip[e[cut_idx, 0]] & tip[e[cut_idx, 1]]]
        if _attempt == 1 or len(both_tips) == 0:
            break
        mids = 0.5 * (v[e[both_tips, 0]] + v[e[both_tips, 1]])
        new_ids = len(v) + np.arange(len(both_tips))
        v = np.concatenate([v, mids])
        second = np.column_stack([new_ids, e[both_tips, 1]])
        e[both_tips, 1] = new_ids
        e = np.concatenate([e, second])
        a = np.concatenate([a, a[both_tips]])
        f = np.concatenate([f, f[both_tips]])
    return v, e, a, f, rot, outside


def _split_vertices(v, src, order, start, deg, ang, walk, outside, he_cut, gap):
    """One copy of every cut vertex per run of paper sectors around it, moved by ``gap``.

    Returns the coordinates (moved copies in place, new copies appended) and, for every
    outgoing half-edge, the copy owning the sector counter-clockwise after it.
    """
    v = v.copy()
    v0 = v.copy()
    sector_copy = src.copy()  # indexed by half-edge: copy owning the sector CCW after it
    new_pos: list[np.ndarray] = []
    next_id = len(v)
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
    return v, sector_copy


def _opened_edges(v0, e, a, f, left, right, paper_left):
    """Edges between the vertex copies; a cut becomes one ``B`` edge per paper side."""
    m = len(e)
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
    return e2, np.array(out_a, dtype="<U1"), np.array(out_f, dtype=float), np.array(out_cut)
