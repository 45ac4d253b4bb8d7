"""Triangulation invariants, refinement and triangle quality."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from origami.errors import PatternError
from origami.pattern import library
from origami.pattern.geometry import fold_angles
from origami.pattern.mesh import _cross2, face_normals, triangle_quality, triangulate
from origami.pattern.model import CreasePattern

PATTERNS = Path(__file__).resolve().parents[2] / ".." / "shared" / "patterns"


def polygon_pattern(points):
    n = len(points)
    edges = [[i, (i + 1) % n] for i in range(n)]
    return CreasePattern(points, edges, "B" * n, faces_vertices=[list(range(n))])


def l_shape():
    return polygon_pattern([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]])


def star(k=7, r_in=0.3):
    pts = []
    for i in range(2 * k):
        r = 1.0 if i % 2 == 0 else r_in
        a = math.pi * i / k
        pts.append([r * math.cos(a), r * math.sin(a)])
    return polygon_pattern(pts)


def comb():
    """A comb: three teeth (deeply non-convex) and a straight vertex on the spine."""
    return polygon_pattern([[0, 0], [2.5, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3],
                            [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]])


def check_invariants(cp, tri, atol=1e-12):
    """Every triangulation certificate the issue asks for."""
    nv, ne = cp.num_vertices, cp.num_edges
    x = tri.vertices_coords
    np.testing.assert_array_equal(x[:nv], cp.vertices_coords)
    np.testing.assert_array_equal(tri.edges_vertices[:ne], cp.edges_vertices)
    np.testing.assert_array_equal(tri.edges_assignment[:ne], cp.edges_assignment)
    assert set(tri.edges_assignment[ne:].tolist()) <= {"J"}
    np.testing.assert_array_equal(tri.edges_foldAngle[ne:], 0.0)
    t = np.array(tri.faces_vertices)
    assert t.shape[1] == 3
    parent = np.array(tri.metadata["origami:faces_parent"])
    assert len(parent) == len(t)
    n = face_normals(x, cp.faces_vertices)
    nt = face_normals(x, t)
    # counter-clockwise: each triangle's normal points along its face's normal
    assert (np.einsum("ij,ij->i", nt, n[parent]) > 0).all()
    # triangle areas sum to the face area
    area_f = np.linalg.norm(n, axis=1) / 2
    area_t = np.bincount(parent, weights=np.linalg.norm(nt, axis=1) / 2, minlength=len(n))
    np.testing.assert_allclose(area_t, area_f, rtol=1e-12, atol=atol * cp.scale**2)
    # every face edge survives as an edge of a triangle of that face
    tedges = {}
    for k, tr in zip(parent.tolist(), t.tolist(), strict=True):
        for a, b in zip(tr, tr[1:] + tr[:1], strict=True):
            tedges.setdefault(k, set()).add(frozenset((a, b)))
    for k, f in enumerate(cp.faces_vertices):
        for a, b in zip(f, (*f[1:], f[0]), strict=True):
            assert frozenset((a, b)) in tedges[k]
    # triangle edges = original edges + joins, no duplicates
    keys = {frozenset(e) for e in tri.edges_vertices.tolist()}
    assert len(keys) == tri.num_edges
    assert set().union(*tedges.values()) == keys
    # no triangle outside its (flat) face
    if cp.is_flat:
        xy = x[:, :2]
        for k, f in enumerate(cp.faces_vertices):
            poly = shapely.Polygon(xy[list(f)]).buffer(1e-9 * cp.scale)
            cen = xy[t[parent == k]].mean(axis=1)
            assert shapely.contains_xy(poly, cen[:, 0], cen[:, 1]).all()


@pytest.mark.parametrize("cp", [l_shape(), star(), star(12, 0.1), comb()],
                         ids=["L", "star7", "star12", "comb"])
def test_non_convex_faces(cp):
    tri = triangulate(cp)
    check_invariants(cp, tri)
    n = len(cp.faces_vertices[0])
    assert tri.num_faces == n - 2
    assert tri.num_vertices == cp.num_vertices


def test_l_shape_union_is_the_face():
    cp = l_shape()
    tri = triangulate(cp)
    xy = tri.vertices_coords[:, :2]
    union = shapely.union_all([shapely.Polygon(xy[list(f)]) for f in tri.faces_vertices])
    face = shapely.Polygon(xy[list(cp.faces_vertices[0])])
    assert union.symmetric_difference(face).area == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name", sorted(library.LIBRARY))
def test_library_patterns(name):
    cp = library.get(name)
    check_invariants(cp, triangulate(cp))


def test_folded_miura_triangulated_in_face_planes():
    cp = library.miura_ori(4, 3, 55, fold_angle=40)
    tri = triangulate(cp)
    check_invariants(cp, tri)
    t = np.array(tri.faces_vertices)
    rho = np.degrees(fold_angles(tri.vertices_coords, t, tri.edges_vertices))
    crease = tri.edges_assignment[: cp.num_edges] != "B"
    np.testing.assert_allclose(rho[: cp.num_edges][crease], cp.edges_foldAngle[crease],
                               atol=1e-9)
    np.testing.assert_allclose(rho[cp.num_edges:], 0.0, atol=1e-9)  # joins stay flat


def test_triangles_pass_through():
    cp = library.triangulated_grid(3)
    tri = triangulate(cp)
    assert tri.faces_vertices == cp.faces_vertices
    assert tri.num_edges == cp.num_edges
    assert tri.metadata["origami:faces_parent"] == list(range(cp.num_faces))


def test_quad_diagonal_is_delaunay_and_inside():
    # a convex kite: the Delaunay diagonal is the short one
    kite = polygon_pattern([[0, 0], [3, -1], [4, 0], [3, 1]])
    tri = triangulate(kite)
    assert {frozenset(e) for e in tri.edges_vertices[4:].tolist()} == {frozenset((1, 3))}
    # a non-convex quad (dart): only the diagonal through the reflex vertex is inside
    dart = polygon_pattern([[0, 0], [2, 1], [0, 2], [0.5, 1]])
    tri = triangulate(dart)
    assert {frozenset(e) for e in tri.edges_vertices[4:].tolist()} == {frozenset((1, 3))}
    check_invariants(dart, tri)
    # a quad with a straight (180 degree) vertex
    tri = triangulate(polygon_pattern([[0, 0], [1, 0], [2, 0], [1, 1]]))
    assert {frozenset(e) for e in tri.edges_vertices[4:].tolist()} == {frozenset((1, 3))}


def test_faces_built_when_missing():
    cp = library.square_twist().replace(faces_vertices=None)
    tri = triangulate(cp)
    assert tri.is_triangulated
    nb = int(cp.edges_mask("B").sum())
    assert tri.num_faces == 2 * cp.num_vertices - nb - 2  # a triangulated disk


def test_metadata_face_keys_dropped_and_input_untouched():
    cp = library.miura_ori(2, 2)
    cp = cp.replace(metadata={**cp.metadata, "faces_edges": [[0]], "faceOrders": [[0, 1, 1]]})
    before = cp.vertices_coords.copy()
    tri = triangulate(cp)
    assert "faces_edges" not in tri.metadata and "faceOrders" not in tri.metadata
    assert "faces_edges" in cp.metadata
    np.testing.assert_array_equal(cp.vertices_coords, before)


def test_bad_faces():
    cp = CreasePattern([[0, 0], [1, 0], [2, 0]], [[0, 1], [1, 2], [2, 0]], "BBB",
                       faces_vertices=[[0, 1, 2]])
    with pytest.raises(PatternError, match="face 0: has .nearly. zero area"):
        triangulate(cp.replace(faces_vertices=[[0, 1, 2, 1]], validate=False))
    bent = library.miura_ori(1, 1)
    x = bent.vertices_coords.copy()
    x[3, 2] = 0.3
    with pytest.raises(PatternError, match="face 0: is not planar"):
        triangulate(bent.replace(vertices_coords=x))
    with pytest.raises(PatternError, match="max_area must be positive"):
        triangulate(l_shape(), max_area=0)
    with pytest.raises(PatternError, match="min_angle must be in"):
        triangulate(l_shape(), min_angle=40)


# -- refinement --------------------------------------------------------------------------
def test_refine_max_area():
    cp = l_shape()
    tri = triangulate(cp, max_area=0.02)
    check_invariants(cp, tri)
    q = triangle_quality(tri)
    assert q["triangles"] > 3 / 0.02 * 0.9
    t = np.array(tri.faces_vertices)
    x = tri.vertices_coords
    area = np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]), axis=1) / 2
    assert area.max() <= 0.02 * (1 + 1e-12)
    assert tri.num_vertices > cp.num_vertices
    # Steiner points lie strictly inside the face
    xy = x[cp.num_vertices:, :2]
    face = shapely.Polygon(cp.vertices_coords[:, :2])
    assert shapely.contains_xy(face, xy[:, 0], xy[:, 1]).all()


def test_refine_min_angle_improves_a_fan():
    # a regular 24-gon: its plain CDT has slivers near 7.5 degrees
    k = 24
    pts = [[math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k)] for i in range(k)]
    cp = polygon_pattern(pts)
    plain = triangle_quality(triangulate(cp))["min_angle"]
    tri = triangulate(cp, min_angle=25)
    check_invariants(cp, tri)
    q = triangle_quality(tri)
    assert plain < 10
    assert q["min_angle"] >= 25 - 1e-9


def test_refine_folded_faces_stay_in_their_planes():
    cp = library.miura_ori(2, 2, fold_angle=30)
    tri = triangulate(cp, max_area=0.05)
    check_invariants(cp, tri)
    rho = np.degrees(fold_angles(tri.vertices_coords, np.array(tri.faces_vertices),
                                 tri.edges_vertices))
    np.testing.assert_allclose(rho[cp.num_edges:], 0.0, atol=1e-9)


def test_triangle_quality_figures():
    q = triangle_quality(triangulate(library.miura_ori(3, 3, sector_angle=60)))
    assert q["min_angle"] == pytest.approx(60.0, abs=1e-9)  # rhombi of 60/120 -> equilateral
    assert q["aspect_ratio_max"] == pytest.approx(1.0, abs=1e-12)
    assert len(q["per_face_min_angle"]) == 9
    with pytest.raises(PatternError, match="needs triangular faces"):
        triangle_quality(library.miura_ori(2, 2))


@pytest.mark.skipif(not PATTERNS.is_dir(), reason="shared patterns not available")
@pytest.mark.parametrize("name", ["BoxPleatPyramid.fold", "huffmanTower.svg", "honeycombKiri.svg",
                                  "traditionalCrane.svg"])
def test_real_patterns(name):
    from origami.pattern.io import load

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cp = load(PATTERNS / name)
    check_invariants(cp, triangulate(cp), atol=1e-9)


@pytest.mark.parametrize("cp", [l_shape(), library.miura_ori(3, 2, fold_angle=35),
                                library.square_twist()], ids=["L", "miura-folded", "twist"])
def test_refine_split_edges(cp):
    max_area = cp.scale**2 / 300
    tri = triangulate(cp, max_area=max_area, min_angle=30, split_edges=True)
    x = tri.vertices_coords
    nv, ne = cp.num_vertices, cp.num_edges
    np.testing.assert_array_equal(x[:nv], cp.vertices_coords)
    parent_e = np.array(tri.metadata["origami:edges_parent"])
    assert len(parent_e) == tri.num_edges
    np.testing.assert_array_equal(parent_e[:ne], np.arange(ne))
    # the pieces of every original edge tile it: same assignment, collinear, same length
    for k in range(ne):
        pieces = np.flatnonzero(parent_e == k)
        assert pieces[0] == k
        assert set(tri.edges_assignment[pieces]) == {cp.edges_assignment[k]}
        a, b = cp.edges_vertices[k]
        total = np.linalg.norm(x[tri.edges_vertices[pieces, 1]] - x[tri.edges_vertices[pieces, 0]],
                               axis=1).sum()
        assert total == pytest.approx(np.linalg.norm(x[b] - x[a]), rel=1e-12)
        d = x[b] - x[a]
        for p in tri.edges_vertices[pieces].reshape(-1):
            assert np.linalg.norm(np.cross(x[p] - x[a], d)) <= 1e-12 * cp.scale**2
    assert set(tri.edges_assignment[parent_e == -1]) <= {"J"}
    # areas per face, orientation, size and quality
    t = np.array(tri.faces_vertices)
    parent = np.array(tri.metadata["origami:faces_parent"])
    n = face_normals(x, cp.faces_vertices)
    nt = face_normals(x, t)
    assert (np.einsum("ij,ij->i", nt, n[parent]) > 0).all()
    area_t = np.bincount(parent, weights=np.linalg.norm(nt, axis=1) / 2, minlength=len(n))
    np.testing.assert_allclose(area_t, np.linalg.norm(n, axis=1) / 2, rtol=1e-12)
    q = triangle_quality(tri)
    assert q["min_angle"] >= 30 - 1e-9
    assert np.linalg.norm(nt, axis=1).max() / 2 <= max_area * (1 + 1e-12)


def test_refine_without_split_keeps_edges():
    cp = library.miura_ori(2, 2)
    tri = triangulate(cp, max_area=0.2)
    np.testing.assert_array_equal(tri.edges_vertices[: cp.num_edges], cp.edges_vertices)
    assert "origami:edges_parent" not in tri.metadata
    with pytest.raises(PatternError, match="max_points"):
        triangulate(cp, max_area=1e-7, max_points=100)


@settings(max_examples=120, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 8))
def test_scrambled_faces_raise_or_tile(seed, n):
    """A face given as a random vertex order (often self-intersecting): a PatternError or a
    triangulation that tiles the polygon."""
    rng = np.random.default_rng(seed)
    pts = rng.random((n, 2))
    order = rng.permutation(n).tolist()
    edges = [[order[i], order[(i + 1) % n]] for i in range(n)]
    try:
        cp = CreasePattern(pts, edges, "B" * n, faces_vertices=[order])
    except PatternError:
        return
    try:
        tri = triangulate(cp)
    except PatternError:
        return
    poly = shapely.Polygon(pts[order])
    assert poly.is_valid
    t = np.array(tri.faces_vertices)
    xy = tri.vertices_coords[:, :2]
    area = _cross2(xy[t[:, 1]] - xy[t[:, 0]], xy[t[:, 2]] - xy[t[:, 0]]) / 2
    sign = np.sign(shapely.Polygon(pts[order]).exterior.is_ccw - 0.5)
    assert (area * sign > 0).all()
    assert abs(area).sum() == pytest.approx(poly.area, rel=1e-9)


def test_slivers_are_faces_not_errors():
    # a thin but valid triangle next to a square: area 5e-10 of a unit-size pattern
    v = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, -1e-9]]
    e = [[0, 4], [4, 1], [1, 2], [2, 3], [3, 0], [0, 1]]
    from origami.pattern.faces import with_faces

    cp = with_faces(CreasePattern(v, e, "BBBBBV"))
    tri = triangulate(cp)
    check_invariants(cp, tri)
    assert triangle_quality(tri)["min_area"] == pytest.approx(5e-10, rel=1e-6)


def test_refine_non_convex_uses_constrained_insertion(monkeypatch):
    """Where the Delaunay triangulation of the lattice cuts a reflex corner, the points go
    into the constrained triangulation one by one: still inside, every side kept."""
    import origami.pattern.mesh_refinement as refinement

    calls = []
    real = refinement.cdt_polygon

    def spy(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(refinement, "cdt_polygon", spy)  # where _mesh_face looks it up
    for cp in (star(5, 0.2), comb()):
        tri = triangulate(cp, max_area=cp.scale**2 / 150)
        check_invariants(cp, tri)
        t = np.array(tri.faces_vertices)
        x = tri.vertices_coords
        area = np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                              axis=1) / 2
        assert area.max() <= cp.scale**2 / 150 * (1 + 1e-12)
    assert calls  # the fallback ran at least once


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 12), st.booleans())
def test_random_star_shaped_faces(seed, n, refine):
    """Random simple (star-shaped, often non-convex) polygons: every invariant holds."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
    if gaps.min() < 1e-3 or gaps.max() > np.pi - 1e-3:
        return  # star-shaped about the origin (hence simple) only if every gap is < pi
    rad = rng.uniform(0.2, 1.0, n)
    pts = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    cp = polygon_pattern(pts)
    tri = triangulate(cp, max_area=0.05, split_edges=True) if refine else triangulate(cp)
    if refine:
        t = np.array(tri.faces_vertices)
        x = tri.vertices_coords
        area = np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                              axis=1) / 2
        face = shapely.Polygon(pts)
        assert area.sum() == pytest.approx(face.area, rel=1e-9)
        assert area.max() <= 0.05 * (1 + 1e-12)
        cen = x[t].mean(axis=1)
        assert shapely.contains_xy(face.buffer(1e-9), cen[:, 0], cen[:, 1]).all()
    else:
        check_invariants(cp, tri)
        assert tri.num_faces == n - 2


def test_holes_are_not_triangulated():
    v = [[0, 0], [3, 0], [3, 3], [0, 3], [1, 1], [2, 1], [2, 2], [1, 2]]
    e = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
         [0, 4], [1, 5], [2, 6], [3, 7]]
    tri = triangulate(CreasePattern(v, e, "BBBBBBBBVVMM"))
    assert triangle_quality(tri)["area"] == pytest.approx(8.0, rel=1e-12)
    assert tri.num_faces == 8
