"""The matrices of a bar framework: rigidity rows, planarity rows and rigid motions.

:func:`rigidity_matrix` (one row per bar), :func:`planarity_matrix` (one row per extra
vertex of a face kept planar), the rigid motions of a point set and of every connected
component, and the best-fit plane; :mod:`origami.kinematics.rigidity` decides the rank of
these matrices (the isometry count).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from origami.errors import KinematicsError
from origami.tolerances import DEGENERACY_RTOL

__all__ = [
    "candidate_columns",
    "check_arrays",
    "component_labels",
    "component_motions",
    "kernel_matrix",
    "out_of_plane_slope",
    "planarity_matrix",
    "plane_frame",
    "rigid_motions",
    "rigidity_matrix",
]


def check_arrays(vertices, edges) -> tuple[np.ndarray, np.ndarray]:
    """Positions (V, 3) float (2D gets z = 0) and bars (E, 2) int, checked.

    Examples
    --------
    >>> x, e = check_arrays([[0, 0], [1, 0]], [[0, 1]])
    >>> x.tolist(), e.tolist()
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[0, 1]])
    """
    x = np.array(vertices, dtype=float, copy=True)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise KinematicsError(f"vertices must have shape (V, 3) or (V, 2), got {x.shape}")
    if x.shape[1] == 2:
        x = np.column_stack([x, np.zeros(len(x))])
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise KinematicsError(f"vertex {i}: coordinates must be finite, got {x[i].tolist()}")
    e = np.asarray(edges)
    if e.size == 0:
        e = np.zeros((0, 2), dtype=np.int64)
    if e.ndim != 2 or e.shape[1] != 2:
        raise KinematicsError(f"edges must have shape (E, 2), got {e.shape}")
    if not np.issubdtype(e.dtype, np.integer):
        ef = e.astype(float)
        if not np.all(ef == np.round(ef)):
            raise KinematicsError("edges must hold integer vertex indices")
    e = e.astype(np.int64)
    out = (e < 0) | (e >= len(x))
    if out.any():
        i = int(np.flatnonzero(out.any(axis=1))[0])
        raise KinematicsError(
            f"edge {i}: refers to vertex {e[i].tolist()} but there are {len(x)} vertices"
        )
    loops = e[:, 0] == e[:, 1]
    if loops.any():
        i = int(np.flatnonzero(loops)[0])
        raise KinematicsError(f"edge {i}: joins vertex {e[i, 0]} to itself")
    return x, e


def rigidity_matrix(vertices, edges, *, normalize: bool = False) -> sp.csr_matrix:
    """The rigidity matrix ``R`` (E, 3V) as CSR, built vectorised.

    Parameters
    ----------
    vertices : (V, 3) or (V, 2) float
        Positions (2D input gets z = 0).
    edges : (E, 2) int
        Bars ``(n, m)``.
    normalize : bool
        Divide each row by ``|X_n - X_m|`` (rows become unit vectors times ``sqrt 2``).
        The kernel is unchanged; the rank decisions use normalised rows.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (E, 3V)
        Row ``e`` holds ``X_n - X_m`` at columns ``3n..3n+2`` and ``X_m - X_n`` at
        ``3m..3m+2``.

    Raises
    ------
    KinematicsError
        Non-finite coordinates, bad indices, self-loops, or (with ``normalize``) a bar of
        zero length.

    Examples
    --------
    >>> rigidity_matrix([[0, 0, 0], [2, 0, 0]], [[0, 1]]).toarray()
    array([[-2.,  0.,  0.,  2.,  0.,  0.]])
    """
    x, e = check_arrays(vertices, edges)
    nv, ne = len(x), len(e)
    d = x[e[:, 0]] - x[e[:, 1]] if ne else np.zeros((0, 3))
    if normalize and ne:
        length = np.linalg.norm(d, axis=1)
        scale = float(np.abs(x).max()) if nv else 0.0
        short = length <= 1e-14 * max(scale, 1e-300)
        if short.any():
            i = int(np.flatnonzero(short)[0])
            raise KinematicsError(
                f"edge {i}: has zero length (vertices {e[i, 0]} and {e[i, 1]} coincide)"
            )
        d = d / length[:, None]
    indptr = np.arange(0, 6 * ne + 1, 6, dtype=np.int64)
    cols = np.empty((ne, 6), dtype=np.int64)
    cols[:, :3] = 3 * e[:, [0]] + np.arange(3)
    cols[:, 3:] = 3 * e[:, [1]] + np.arange(3)
    vals = np.concatenate([d, -d], axis=1)
    # CSR wants sorted column indices within a row.
    swap = e[:, 0] > e[:, 1]
    cols[swap] = cols[swap][:, [3, 4, 5, 0, 1, 2]]
    vals[swap] = vals[swap][:, [3, 4, 5, 0, 1, 2]]
    return sp.csr_matrix((vals.ravel(), cols.ravel(), indptr), shape=(ne, 3 * nv))


def rigid_motions(vertices, *, rtol: float = 1e-10) -> np.ndarray:
    """Orthonormal basis of the rigid-body velocity fields of a point set.

    Parameters
    ----------
    vertices : (V, 3) float
    rtol : float
        Directions with singular value below ``rtol`` times the largest are dropped
        (collinear points have 5 rigid motions, one point 3).

    Returns
    -------
    (k, 3V) float
        Orthonormal rows spanning translations and rotations ``w x (X - c)``.

    Examples
    --------
    >>> rigid_motions([[0, 0, 0], [1, 0, 0], [0, 1, 0]]).shape
    (6, 9)
    >>> rigid_motions([[0, 0, 0], [1, 0, 0], [2, 0, 0]]).shape
    (5, 9)
    """
    x = np.asarray(vertices, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        x, _ = check_arrays(x, np.zeros((0, 2), dtype=np.int64))
    nv = len(x)
    if nv == 0:
        return np.zeros((0, 0))
    c = x - x.mean(axis=0)
    scale = float(np.abs(c).max()) or 1.0
    c = c / scale
    m = np.zeros((6, nv, 3))
    for k in range(3):
        m[k, :, k] = 1.0
        w = np.zeros(3)
        w[k] = 1.0
        m[3 + k] = np.cross(w, c)
    m = m.reshape(6, 3 * nv)
    # orthonormalise through the 6 x 6 Gram matrix (cheap for large V)
    lam, u = np.linalg.eigh(m @ m.T)
    keep = lam > (rtol**2) * lam[-1]
    basis = (u[:, keep].T @ m) / np.sqrt(lam[keep])[:, None]
    # one re-orthonormalisation pass removes the squared-conditioning round-off
    q, _ = np.linalg.qr(basis.T)
    return q.T


def component_labels(num_vertices: int, edges) -> tuple[int, np.ndarray]:
    """Connected components of the bar graph (isolated vertices are components).

    Examples
    --------
    >>> component_labels(4, [[0, 1], [2, 3]])
    (2, array([0, 0, 1, 1], dtype=int32))
    """
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    g = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(num_vertices,) * 2)
    return connected_components(g, directed=False)


def plane_frame(vertices) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Best-fit plane of a point set: origin, in-plane basis (2, 3), unit normal (3,).

    When all z are equal the frame is the coordinate one (exact decoupling).

    Examples
    --------
    >>> o, b, n = plane_frame([[0, 0, 1.0], [1, 0, 1], [0, 1, 1]])
    >>> n.tolist(), b.tolist()
    ([0.0, 0.0, 1.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    """
    x = np.asarray(vertices, dtype=float)
    if len(x) and np.all(x[:, 2] == x[0, 2]):
        return np.array([0.0, 0.0, x[0, 2]]), np.eye(3)[:2], np.array([0.0, 0.0, 1.0])
    o = x.mean(axis=0)
    c = x - o
    _, vecs = np.linalg.eigh(c.T @ c)  # ascending: the normal is the first
    return o, np.stack([vecs[:, 2], vecs[:, 1]]), vecs[:, 0]


def out_of_plane_slope(x, e, normal) -> float:
    """Largest ``|d . normal| / |d|`` over the bars ``d`` (0 for a framework in the plane).

    Examples
    --------
    >>> out_of_plane_slope(np.array([[0, 0, 0], [1, 0, 1.0]]), np.array([[0, 1]]),
    ...                    np.array([0, 0, 1.0])).__round__(6)
    0.707107
    """
    if not len(e):
        return 0.0
    d = x[e[:, 0]] - x[e[:, 1]]
    return float(np.max(np.abs(d @ normal) / np.linalg.norm(d, axis=1)))


def component_motions(x: np.ndarray, labels: np.ndarray, ncomp: int, dim: int):
    """Rigid motions of every component: ``(blocks, k, V)``.

    ``blocks`` holds one ``(t, cols)`` per component (``t`` orthonormal rows over the
    columns ``cols`` of a ``dim * V`` vector), ``k`` their total number.

    Examples
    --------
    >>> x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 0]], dtype=float)
    >>> blocks, k, nv = component_motions(x, np.array([0, 0, 0, 1]), 2, 3)
    >>> k, [len(t) for t, _ in blocks]
    (9, [6, 3])
    """
    nv = len(x)
    blocks, counts = [], []
    order = np.argsort(labels, kind="stable")
    starts = np.searchsorted(labels[order], np.arange(ncomp + 1))
    for c in range(ncomp):
        idx = order[starts[c]:starts[c + 1]]
        if dim == 3:
            t = rigid_motions(x[idx])
        else:
            p = x[idx, :2] - x[idx, :2].mean(axis=0)
            p = p / (float(np.abs(p).max()) or 1.0)
            m = np.zeros((3, len(idx), 2))
            m[0, :, 0] = 1
            m[1, :, 1] = 1
            m[2, :, 0] = -p[:, 1]
            m[2, :, 1] = p[:, 0]
            m = m.reshape(3, 2 * len(idx))
            _, s, vt = np.linalg.svd(m, full_matrices=False)
            t = vt[s > 1e-10 * s[0]]
        cols = (dim * idx[:, None] + np.arange(dim)).ravel()
        blocks.append((t, cols))
        counts.append(len(t))
    k = int(sum(counts))
    return blocks, k, nv


def candidate_columns(x, labels, ncomp, dim) -> np.ndarray:
    """A few well-spread vertices per component, as column indices (pinning candidates).

    Examples
    --------
    >>> x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.1, 0]])
    >>> candidate_columns(x, np.zeros(4, dtype=int), 1, 2).tolist()
    [0, 1, 2, 3, 4, 5]
    """
    out = []
    order = np.argsort(labels, kind="stable")
    starts = np.searchsorted(labels[order], np.arange(ncomp + 1))
    for c in range(ncomp):
        idx = order[starts[c]:starts[c + 1]]
        p = x[idx]
        a = 0
        b = int(np.argmax(np.linalg.norm(p - p[a], axis=1)))
        ab = p[b] - p[a]
        nab = np.linalg.norm(ab)
        if nab > 0:
            r = p - p[a]
            dist = np.linalg.norm(r - np.outer(r @ ab / nab**2, ab), axis=1)
            cc = int(np.argmax(dist))
        else:
            cc = a
        for v in sorted({a, b, cc}):
            out.extend(dim * idx[v] + np.arange(dim))
    return np.array(sorted(out), dtype=np.int64)


def kernel_matrix(blocks, k, ncols):
    """The ``blocks`` of :func:`component_motions` as one dense (k, ncols) matrix.

    Examples
    --------
    >>> kernel_matrix([(np.ones((1, 2)), np.array([0, 2]))], 1, 3).tolist()
    [[1.0, 0.0, 1.0]]
    """
    t = np.zeros((k, ncols))
    r = 0
    for tb, cols in blocks:
        t[r:r + len(tb), cols] = tb
        r += len(tb)
    return t


def planarity_matrix(vertices, groups) -> sp.csr_matrix:
    """Linearised coplanarity constraints of vertex groups (faces kept planar).

    For a group of ``k >= 4`` vertices, three well-spread reference vertices ``a, b, c``
    are chosen and, for every other vertex ``p`` of the group, the derivative of the
    signed volume ``det[x_b - x_a, x_c - x_a, x_p - x_a]`` gives one row (``k - 3`` rows
    per group, one per diagonal a triangulation of a planar k-gon adds).  Rows are
    normalised to unit length.

    Parameters
    ----------
    vertices : (V, 3) float
    groups : sequence of sequences of int

    Returns
    -------
    scipy.sparse.csr_matrix, shape (K, 3V)

    Raises
    ------
    KinematicsError
        A group whose vertices are collinear (no plane to keep).

    Examples
    --------
    >>> sq = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> planarity_matrix(sq, [[0, 1, 2, 3]]).toarray().round(3).reshape(4, 3)[:, 2]
    array([ 0.5, -0.5,  0.5, -0.5])
    """
    x, _ = check_arrays(vertices, np.zeros((0, 2), dtype=np.int64))
    nv = len(x)
    if not isinstance(groups, list | tuple):
        groups = list(groups)
    sizes = np.fromiter(map(len, groups), dtype=np.int64, count=len(groups))
    row_blocks, col_blocks, val_blocks, order_blocks = [], [], [], []
    # vectorised over all groups of one size (a Miura-ori is one batch of quads)
    for k in np.unique(sizes[sizes >= 4]):
        ids = np.flatnonzero(sizes == k)
        # one conversion of the whole batch (not one array per group)
        g = np.array([groups[i] for i in ids.tolist()], dtype=np.int64).reshape(len(ids), k)
        bad = (g < 0) | (g >= nv)
        if bad.any():
            gi = int(ids[np.flatnonzero(bad.any(axis=1))[0]])
            raise KinematicsError(f"planar group {gi}: vertex index outside 0..{nv - 1}")
        p = x[g]  # (G, k, 3)
        rel = p - p[:, :1]
        b = np.argmax(np.linalg.norm(rel, axis=2), axis=1)
        ar = np.arange(len(g))
        xb = rel[ar, b]
        area = np.linalg.norm(np.cross(xb[:, None, :], rel), axis=2)
        c = np.argmax(area, axis=1)
        size = np.linalg.norm(xb, axis=1)
        degenerate = (size == 0.0) | (area[ar, c] <= DEGENERACY_RTOL * size**2)
        if degenerate.any():
            j = int(np.flatnonzero(degenerate)[0])
            raise KinematicsError(f"planar group {int(ids[j])}: vertices {g[j].tolist()} are "
                                  "collinear")
        xc = rel[ar, c]
        # every vertex other than the references a = 0, b, c gives one row
        mask = np.ones((len(g), k), dtype=bool)
        mask[:, 0] = False
        mask[ar, b] = False
        mask[ar, c] = False
        gr, kk = np.nonzero(mask)  # (R,), (R,)
        xp = rel[gr, kk]
        xbr, xcr = xb[gr], xc[gr]
        gb = np.cross(xcr, xp)
        gc = np.cross(xp, xbr)
        gp = np.cross(xbr, xcr)
        ga = -(gb + gc + gp)
        block = np.stack([ga, gb, gc, gp], axis=1)  # (R, 4, 3)
        block /= np.linalg.norm(block.reshape(len(block), -1), axis=1)[:, None, None]
        verts = np.stack([g[gr, 0], g[gr, b[gr]], g[gr, c[gr]], g[gr, kk]], axis=1)  # (R, 4)
        cols = 3 * verts[:, :, None] + np.arange(3)
        row_blocks.append(np.repeat(np.arange(len(gr)), 12))
        col_blocks.append(cols.reshape(-1))
        val_blocks.append(block.reshape(-1))
        order_blocks.append(ids[gr] * (int(sizes.max()) + 1) + kk)
    if not row_blocks:
        return sp.csr_matrix((0, 3 * nv))
    # rows in group order, then vertex order inside a group (as a loop over groups would)
    key = np.concatenate(order_blocks)
    offsets = np.cumsum([0] + [len(o) for o in order_blocks[:-1]])
    rows_local = np.concatenate([rb + off for rb, off in zip(row_blocks, offsets, strict=True)])
    rank_of = np.empty(len(key), dtype=np.int64)
    rank_of[np.argsort(key, kind="stable")] = np.arange(len(key))
    rows = rank_of[rows_local]
    return sp.csr_matrix((np.concatenate(val_blocks), (rows, np.concatenate(col_blocks))),
                         shape=(len(key), 3 * nv))
