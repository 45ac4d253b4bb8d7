"""The vectorised face triangulation against the per-face reference it replaced.

``reference_triangles`` is the previous implementation of ``origami.pattern.mesh.triangulate``
(no refinement) written as a plain loop over faces: a triangle is kept, a quad is split
along the diagonal that lies inside it and satisfies the Delaunay criterion (opposite
angles summing to at most 180 degrees, ties to ``a-c``), other polygons go through GEOS's
constrained Delaunay triangulation.  The fast path must give the same triangles in the
same order, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from origami.kinematics.counting import sheet_bars, triangulate_faces
from origami.pattern import library
from origami.pattern.mesh import _cdt_polygon, face_triangles, triangulate
from origami.pattern.model import CreasePattern


def _angle(p0, p1, p2):
    u, v = p1 - p0, p2 - p0
    return math.atan2(float(np.linalg.norm(np.cross(u, v))), float(u @ v))


def reference_triangles(x, faces, scale):
    """Per-face loop: (triangles, parent)."""
    x = np.asarray(x, dtype=float)
    area_tol = 1e-13 * scale * scale
    tris, parent = [], []
    for k, f in enumerate(faces):
        f = [int(v) for v in f]
        if len(f) == 3:
            tris.append(f)
            parent.append(k)
            continue
        pts = x[f]
        # Newell normal
        n = np.zeros(3)
        for i in range(len(f)):
            n += np.cross(pts[i] - pts[0], pts[(i + 1) % len(f)] - pts[0])
        n /= np.linalg.norm(n)
        if len(f) == 4:
            a, b, c, d = pts

            def orient(p1, p2, p3, n=n):
                return float(np.cross(p2 - p1, p3 - p1) @ n)

            ok_ac = orient(a, b, c) > area_tol and orient(a, c, d) > area_tol
            ok_bd = orient(b, c, d) > area_tol and orient(b, d, a) > area_tol
            sum_bd = _angle(b, c, a) + _angle(d, a, c)
            sum_ac = _angle(a, b, d) + _angle(c, d, b)
            if ok_ac and (not ok_bd or sum_bd <= sum_ac):
                new = [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]
            else:
                new = [[f[1], f[2], f[3]], [f[1], f[3], f[0]]]
        else:
            u = pts[1] - pts[0]
            u = u - (u @ n) * n
            u /= np.linalg.norm(u)
            v = np.cross(n, u)
            rel = pts - pts[0]
            p2 = np.column_stack([rel @ u, rel @ v])
            t = _cdt_polygon(p2, None, k, 1e-9 * scale)
            new = [[f[i] for i in tri] for tri in t]
        tris += new
        parent += [k] * len(new)
    return np.array(tris, dtype=np.int64).reshape(-1, 3), np.array(parent, dtype=np.int64)


def _star(n, seed, z=0.0):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(0.3, 1.0, n)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang), np.full(n, z)])


def _cases():
    out = []
    for cp in (library.miura_ori(m=6, n=5, fold_angle=40.0), library.miura_ori(m=4, n=4),
               library.miura_ori(m=3, n=7, fold_angle=85.0)):
        out.append((cp.vertices_coords, cp.faces_vertices))
    # random quads, convex and not (one reflex corner), in a tilted plane
    rng = np.random.default_rng(3)
    frame = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    x, faces = [], []
    for _ in range(300):
        gaps = rng.uniform(0.6, 1.0, 4)  # every angular gap below pi: the origin is inside
        ang = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
        r = rng.uniform(0.5, 1.0, 4)
        p = np.column_stack([r * np.cos(ang), r * np.sin(ang), np.zeros(4)])
        if rng.random() < 0.3:  # corner 1 inside triangle 0 2 3: a dart (non-convex)
            p[1] = 0.4 * p[0] + 0.4 * p[2] + 0.2 * p[3]
        p = p @ frame.T + rng.standard_normal(3)
        faces.append(list(range(len(x), len(x) + 4)))
        x.extend(p.tolist())
    # square quads: both diagonals Delaunay (the tie)
    for _ in range(20):
        p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float) + rng.standard_normal(3)
        faces.append(list(range(len(x), len(x) + 4)))
        x.extend(p.tolist())
    # polygons and triangles mixed in
    for n in (3, 5, 6, 9, 3, 12):
        p = _star(n, n) + rng.standard_normal(3)
        faces.append(list(range(len(x), len(x) + n)))
        x.extend(p.tolist())
    out.append((np.array(x), faces))
    return out


@pytest.mark.parametrize("case", range(4))
def test_face_triangles_match_the_per_face_reference(case):
    x, faces = _cases()[case]
    scale = float(np.linalg.norm(np.ptp(np.asarray(x), axis=0)))
    ref_t, ref_p = reference_triangles(x, faces, scale)
    t, p = face_triangles(x, faces)
    np.testing.assert_array_equal(t, ref_t)
    np.testing.assert_array_equal(p, ref_p)
    # the counting entry point gives the same, and the polygons in face order
    t2, p2, polys = triangulate_faces(x, faces)
    np.testing.assert_array_equal(t2, ref_t)
    np.testing.assert_array_equal(p2, ref_p)
    assert polys == [[int(v) for v in f] for f in faces if len(f) > 3]


def test_triangulate_pattern_matches_the_reference():
    cp = library.miura_ori(m=5, n=4, fold_angle=55.0)
    tri = triangulate(cp)
    ref_t, ref_p = reference_triangles(cp.vertices_coords, cp.faces_vertices, cp.scale)
    np.testing.assert_array_equal(np.array(tri.faces_vertices), ref_t)
    assert tri.metadata["origami:faces_parent"] == ref_p.tolist()
    assert all(type(f) is tuple and all(type(v) is int for v in f) for f in tri.faces_vertices)
    # original edges first and unchanged, then one J diagonal per quad
    n0 = cp.num_edges
    np.testing.assert_array_equal(tri.edges_vertices[:n0], cp.edges_vertices)
    assert (tri.edges_assignment[n0:] == "J").all()
    assert tri.num_edges - n0 == sum(len(f) - 3 for f in cp.faces_vertices)


def test_sheet_bars_from_a_pattern_equal_those_of_triangulate():
    cp = library.miura_ori(m=4, n=3, fold_angle=35.0)
    x, t, bars, polys = sheet_bars(cp)
    tri = triangulate(cp)
    np.testing.assert_array_equal(t, np.array(tri.faces_vertices))
    ev = np.sort(tri.edges_vertices, axis=1)
    np.testing.assert_array_equal(bars, ev[np.lexsort((ev[:, 1], ev[:, 0]))])
    assert polys == [list(f) for f in cp.faces_vertices]


def test_bad_faces_are_refused_with_their_index():
    x = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 2, 1.0]])
    with pytest.raises(Exception, match="face 1"):
        face_triangles(x, [[0, 1, 2], [0, 1, 4, 3]])  # vertex 4 off the plane
    with pytest.raises(Exception, match="face 0"):
        face_triangles(x, [[0, 1, 1, 0]])  # zero area
    cp = CreasePattern(x[:4], [[0, 1], [1, 2], [2, 3], [3, 0]], "BBBB",
                       faces_vertices=[[0, 1, 2, 3]])
    assert triangulate(cp).num_faces == 2
