"""Small frameworks built from plain arrays, shared by the kinematics tests."""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay


def grid_sheet(n: int, m: int | None = None, *, z: float = 0.0, jitter: float = 0.1,
               seed: int = 0):
    """A jittered, triangulated (n x m)-vertex grid; z noise of amplitude ``z``."""
    m = n if m is None else m
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    x = np.column_stack([i.ravel(), j.ravel(), np.zeros(n * m)]).astype(float)
    x[:, :2] += jitter * rng.uniform(-1, 1, (n * m, 2))
    x[:, 2] = z * rng.uniform(-1, 1, n * m)
    a, b = np.meshgrid(np.arange(n - 1), np.arange(m - 1), indexing="ij")
    a, b = a.ravel(), b.ravel()
    p, q, r, s = a * m + b, (a + 1) * m + b, (a + 1) * m + b + 1, a * m + b + 1
    tris = np.concatenate([np.column_stack([p, q, r]), np.column_stack([p, r, s])])
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    return x, e, tris


def edges_of(tris):
    t = np.asarray(tris)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0)


def annulus(n: int = 8, rings: int = 3, *, z: float = 0.0, seed: int = 0):
    """Triangulated annulus: ``rings`` concentric rings of ``n`` vertices (radii 1..rings)."""
    rng = np.random.default_rng(seed)
    pts, tris = [], []
    for r in range(rings):
        ang = 2 * np.pi * (np.arange(n) + 0.5 * r) / n
        pts.append(np.column_stack([(1 + r) * np.cos(ang), (1 + r) * np.sin(ang),
                                    z * rng.uniform(-1, 1, n)]))
    x = np.concatenate(pts)
    for r in range(rings - 1):
        for k in range(n):
            a, b = r * n + k, r * n + (k + 1) % n
            c, d = (r + 1) * n + k, (r + 1) * n + (k + 1) % n
            tris += [(a, b, c), (b, d, c)]
    tris = np.array(tris)
    return x, edges_of(tris), tris


def square_disk(n_interior: int, seed: int = 0, *, z: float = 0.0):
    """Delaunay disk: the unit square's 4 corners (V_b = 4) and random interior points."""
    rng = np.random.default_rng(seed)
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    inner = 0.15 + 0.7 * rng.random((n_interior, 2))
    xy = np.concatenate([corners, inner])
    tri = Delaunay(xy).simplices
    u, v = xy[tri[:, 1]] - xy[tri[:, 0]], xy[tri[:, 2]] - xy[tri[:, 0]]
    area = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    tri[area < 0] = tri[area < 0][:, [0, 2, 1]]
    x = np.column_stack([xy, z * rng.uniform(-1, 1, len(xy))])
    return x, edges_of(tri), tri


def folded_grid(n: int, angle: float, *, jitter: float = 0.1, seed: int = 0):
    """A jittered triangulated grid folded rigidly along the line x = (n - 1) / 2.

    Both halves stay flat, so every interior vertex off the fold line has a flat star: a
    state with self-stresses (each flat half) and many flexes (its vertical motions), the
    case the certified row/column factorisations alone cannot count.  The fold line is a
    grid column (vertices on it are not jittered in x).
    """
    x, e, tris = grid_sheet(n, z=0.0, jitter=jitter, seed=seed)
    i = np.repeat(np.arange(n), n)
    mid = (n - 1) // 2
    x[i == mid, 0] = mid
    right = i > mid
    d = x[right, 0] - mid
    x[right, 0] = mid + d * np.cos(angle)
    x[right, 2] = d * np.sin(angle)
    return x, e, tris
