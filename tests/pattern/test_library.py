"""The named pattern library: geometry certificates of every generator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from origami.errors import PatternError
from origami.pattern import library
from origami.pattern.geometry import fold_angles
from origami.pattern.topology import boundary_vertex_mask

FLAT_FOLDABLE = ["degree4_vertex", "waterbomb_vertex", "miura_ori", "yoshimura", "kresling",
                 "square_twist"]


def flat_of(cp):
    """The flat state of a library pattern (folded Miura / single crease -> flat)."""
    name = cp.metadata["origami:library"]["name"]
    params = dict(cp.metadata["origami:library"])
    if name == "miura_ori":
        return library.miura_ori(params["m"], params["n"], params["sector_angle"], params["a"],
                                 params["b"], params["theta"], folded=False)
    if name == "single_crease":
        return library.single_crease(params["width"], params["height"], params["fold_angle"],
                                     folded=False)
    return cp


def sector_angles(cp, v):
    """Sector angles (degrees, counter-clockwise) and crease letters around vertex v."""
    xy = cp.vertices_coords[:, :2]
    e = cp.edges_vertices
    inc = np.flatnonzero((e == v).any(axis=1))
    other = np.where(e[inc, 0] == v, e[inc, 1], e[inc, 0])
    ang = np.degrees(np.arctan2(*(xy[other] - xy[v]).T[::-1])) % 360
    order = np.argsort(ang)
    ang, letters = ang[order], cp.edges_assignment[inc][order]
    sectors = np.diff(np.concatenate([ang, [ang[0] + 360]]))
    return sectors, letters


def interior_vertices(cp):
    return np.flatnonzero(~boundary_vertex_mask(cp))


def all_patterns():
    out = [pytest.param(fn(), id=name) for name, fn in library.LIBRARY.items()]
    out += [
        pytest.param(library.miura_ori(4, 3, 55, 1.3, 0.7, 37.0), id="miura-folded"),
        pytest.param(library.miura_ori(2, 2, 70, fold_angle=89.0), id="miura-nearly-flat"),
        pytest.param(library.single_crease(2, 1, -120), id="crease-mountain"),
        pytest.param(library.degree4_vertex((100, 80, 80, 100)), id="d4-kawasaki"),
        pytest.param(library.degree4_vertex((200, 60, 40, 60)), id="d4-reflex"),
        pytest.param(library.yoshimura(3, 3, 1.5, 50), id="yoshimura-3x3"),
        pytest.param(library.kresling(5, 3, 1, 0.6, 0.8), id="kresling-5x3"),
        pytest.param(library.square_twist(15, 1, 4), id="square-twist-15"),
        pytest.param(library.triangulated_grid(3, 4, 0.5, "right", noise=0.05, seed=3),
                     id="grid-noisy"),
    ]
    return out


@pytest.mark.parametrize("cp", all_patterns())
def test_faces_ccw_and_consistent_with_edges(cp):
    flat = flat_of(cp)
    xy = flat.vertices_coords[:, :2]
    for f in cp.faces_vertices:
        p = xy[list(f)]
        q = np.roll(p, -1, axis=0)
        assert 0.5 * np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]) > 0
    # every face side is an edge; B edges border one face, creases two
    count = {}
    for f in cp.faces_vertices:
        for a, b in zip(f, (*f[1:], f[0]), strict=True):
            count[frozenset((a, b))] = count.get(frozenset((a, b)), 0) + 1
    for k, (a, b) in enumerate(cp.edges_vertices.tolist()):
        expected = 1 if cp.edges_assignment[k] == "B" else 2
        assert count.pop(frozenset((a, b))) == expected, k
    assert not count
    assert cp.num_vertices - cp.num_edges + cp.num_faces == 1


@pytest.mark.parametrize("cp", all_patterns())
def test_isometric_and_planar_faces(cp):
    flat = flat_of(cp)
    e = cp.edges_vertices
    length = np.linalg.norm(np.diff(cp.vertices_coords[e], axis=1)[:, 0], axis=1)
    flat_length = np.linalg.norm(np.diff(flat.vertices_coords[e], axis=1)[:, 0], axis=1)
    if cp.metadata["origami:library"].get("noise", 0) == 0:
        np.testing.assert_allclose(length, flat_length, rtol=1e-12)
    x = cp.vertices_coords
    for f in cp.faces_vertices:
        if len(f) > 3:
            p = x[list(f)]
            n = np.cross(p[1] - p[0], p[2] - p[0])
            n /= np.linalg.norm(n)
            np.testing.assert_allclose((p - p[0]) @ n, 0.0, atol=1e-12 * cp.scale)


@pytest.mark.parametrize("name", FLAT_FOLDABLE)
def test_maekawa_and_kawasaki(name):
    params = {"kresling": {"n_storeys": 3}, "miura_ori": {"fold_angle": 25.0}}
    cp = library.get(name, **params.get(name, {}))
    flat = flat_of(cp)
    inner = interior_vertices(cp)
    assert len(inner) >= 1
    for v in inner:
        sectors, letters = sector_angles(flat, v)
        m, vv = int((letters == "M").sum()), int((letters == "V").sum())
        assert abs(m - vv) == 2, (v, letters)
        assert sectors.sum() == pytest.approx(360.0, abs=1e-9)
        assert sectors[0::2].sum() == pytest.approx(180.0, abs=1e-9)


@pytest.mark.parametrize("gamma", [45.0, 60.0, 75.0])
@pytest.mark.parametrize("theta", [0.0, 10.0, 45.0, 80.0])
def test_miura_closed_form(gamma, theta):
    m, n = 4, 3
    cp = library.miura_ori(m, n, gamma, 1.2, 0.9, theta)
    st = library.miura_state(theta, gamma, 1.2, 0.9)
    assert st["S"] ** 2 + st["V"] ** 2 == pytest.approx(0.9**2, rel=1e-12)
    assert st["L"] ** 2 + st["H"] ** 2 == pytest.approx(1.2**2, rel=1e-12)
    x = cp.vertices_coords
    assert np.ptp(x[:, 2]) == pytest.approx(st["H"], abs=1e-12)
    # the measured dihedral angles match the closed form
    quads = np.array(cp.faces_vertices)
    tris = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    rho = np.degrees(fold_angles(x, tris, cp.edges_vertices))
    crease = cp.edges_assignment != "B"
    n_b = (n + 1) * m
    zig = crease & (np.arange(cp.num_edges) < n_b)
    straight = crease & (np.arange(cp.num_edges) >= n_b)
    np.testing.assert_allclose(np.abs(rho[zig]), st["rho_zigzag"], atol=1e-9)
    np.testing.assert_allclose(np.abs(rho[straight]), st["rho_straight"], atol=1e-9)
    np.testing.assert_allclose(rho[crease], cp.edges_foldAngle[crease], atol=1e-9)
    # sign of the fold angle agrees with the assignment (valley +)
    if theta > 0:
        assert (np.sign(rho[crease]) == np.where(cp.edges_assignment[crease] == "V", 1, -1)).all()
    # angles of the parallelograms are preserved
    f = quads[0]
    u, w = x[f[1]] - x[f[0]], x[f[3]] - x[f[0]]
    cos = u @ w / np.linalg.norm(u) / np.linalg.norm(w)
    assert math.degrees(math.acos(abs(cos))) == pytest.approx(gamma, abs=1e-9)


def test_miura_flat_targets_and_assignment_pattern():
    cp = library.miura_ori(3, 4, fold_angle=30, folded=False)
    assert cp.is_flat
    folded = library.miura_ori(3, 4, fold_angle=30)
    np.testing.assert_array_equal(cp.edges_assignment, folded.edges_assignment)
    np.testing.assert_allclose(cp.edges_foldAngle, folded.edges_foldAngle, equal_nan=True)
    flat0 = library.miura_ori(3, 4)
    np.testing.assert_array_equal(flat0.edges_assignment, folded.edges_assignment)
    assert np.nan_to_num(flat0.edges_foldAngle).tolist() == [0.0] * flat0.num_edges
    # every zigzag crease line is all M or all V (alternating line to line); along every
    # straight line the assignment alternates segment by segment
    m, n = 3, 4
    b_edges = folded.edges_assignment[:(n + 1) * m].reshape(n + 1, m)
    assert all(len(set(b_edges[j])) == 1 for j in range(1, n))
    assert all(b_edges[j, 0] != b_edges[j + 1, 0] for j in range(1, n - 1))
    a_edges = folded.edges_assignment[(n + 1) * m:].reshape(n, m + 1)
    for i in range(1, m):
        col = a_edges[:, i]
        assert all(col[j] != col[j + 1] for j in range(n - 1))


def test_single_crease_fold():
    for rho in (-170.0, -90.0, 0.0, 45.0, 179.0):
        cp = library.single_crease(2.0, 1.0, rho)
        x = cp.vertices_coords
        tris = np.array([[0, 1, 4], [0, 4, 5], [1, 2, 3], [1, 3, 4]])
        got = np.degrees(fold_angles(x, tris, cp.edges_vertices[6:]))[0]
        assert got == pytest.approx(rho, abs=1e-9)
        assert cp.edges_assignment[6] == ("V" if rho >= 0 else "M")


def test_degree4_vertex_shapes():
    cp = library.degree4_vertex()
    assert (cp.num_vertices, cp.num_edges, cp.num_faces) == (5, 8, 4)
    assert all(len(f) == 3 for f in cp.faces_vertices)
    np.testing.assert_allclose(np.linalg.norm(cp.vertices_coords[1:], axis=1), 1.0, rtol=1e-15)
    s, _ = sector_angles(cp, 0)
    np.testing.assert_allclose(s, 90.0, atol=1e-12)
    cp = library.degree4_vertex((30, 150, 150, 30), "VMMM", radius=2)
    s, letters = sector_angles(cp, 0)
    np.testing.assert_allclose(sorted(s), [30, 30, 150, 150], atol=1e-9)
    assert cp.edges_assignment[:4].tolist() == ["V", "M", "M", "M"]
    # default assignment: the V on the second crease of the smallest sector
    assert library.degree4_vertex((100, 70, 110, 80)).edges_assignment[:4].tolist() == [
        "M", "M", "V", "M"]
    assert library.degree4_vertex((80, 100, 100, 80)).edges_assignment[:4].tolist() == [
        "M", "V", "M", "M"]
    r = library.degree4_vertex((200, 60, 40, 60))
    assert r.num_vertices == 6 and sorted(map(len, r.faces_vertices)) == [3, 3, 3, 4]


@pytest.mark.parametrize("bad", [(90, 90, 90), (90, 90, 90, 91), (0, 180, 90, 90),
                                 (90, 90, np.nan, 180)])
def test_degree4_vertex_bad_sectors(bad):
    with pytest.raises(PatternError, match="sector angles"):
        library.degree4_vertex(bad)


def test_bad_parameters():
    with pytest.raises(PatternError, match="assignments must be 4 letters"):
        library.degree4_vertex(assignments="MVM")
    with pytest.raises(PatternError, match="m must be an integer"):
        library.miura_ori(0, 2)
    with pytest.raises(PatternError, match=r"theta\) must be in \[0, 90\]"):
        library.miura_ori(fold_angle=95)
    with pytest.raises(PatternError, match="sector_angle must be in"):
        library.miura_ori(sector_angle=90)
    with pytest.raises(PatternError, match="twist_angle"):
        library.square_twist(0)
    with pytest.raises(PatternError, match="exactly into a sheet corner"):
        library.square_twist(45.0, 1.0, 3.0)
    with pytest.raises(PatternError, match="too small"):
        library.square_twist(30.0, 1.0, 1.2)
    with pytest.raises(PatternError, match="diagonal must be"):
        library.triangulated_grid(2, diagonal="up")
    with pytest.raises(PatternError, match="assignment must be one of"):
        library.random_triangulated_disk(10, assignment="X")
    with pytest.raises(PatternError, match="unknown library pattern 'crane'"):
        library.get("crane")
    with pytest.raises(PatternError, match="library pattern 'miura_ori'"):
        library.get("miura_ori", rows=3)


def test_waterbomb_vertex():
    cp = library.waterbomb_vertex(2.0)
    s, letters = sector_angles(cp, 0)
    np.testing.assert_allclose(s, [45, 90, 45, 45, 90, 45], atol=1e-9)
    assert "".join(letters) == "MVVMVV"


def test_triangulated_grid_options():
    cp = library.triangulated_grid(3, 2, size=2.0)
    assert (cp.num_vertices, cp.num_faces) == (12, 12)
    assert set(cp.edges_assignment[cp.edges_assignment != "B"]) == {"U"}
    assert cp.is_flat and np.ptp(cp.vertices_coords[:, 0]) == 6.0
    deg = np.bincount(library.triangulated_grid(4).edges_vertices.reshape(-1))
    inner = [6, 7, 8, 11, 12, 13, 16, 17, 18]
    assert set(deg[inner].tolist()) == {4, 8}
    deg_r = np.bincount(library.triangulated_grid(4, diagonal="right").edges_vertices.reshape(-1))
    assert set(deg_r[inner].tolist()) == {6}
    noisy = library.triangulated_grid(3, noise=0.1, seed=7)
    again = library.triangulated_grid(3, noise=0.1, seed=7)
    assert not noisy.is_flat
    np.testing.assert_array_equal(noisy.vertices_coords, again.vertices_coords)
    assert np.std(noisy.vertices_coords[:, 2]) == pytest.approx(0.1, rel=0.5)
    assert library.triangulated_grid(2, assignment="f").edges_assignment.tolist().count("F") == 8


def test_random_disk_reproducible_and_convex():
    import shapely

    a = library.random_triangulated_disk(200, seed=5)
    b = library.random_triangulated_disk(200, seed=5)
    c = library.random_triangulated_disk(200, seed=6)
    np.testing.assert_array_equal(a.vertices_coords, b.vertices_coords)
    assert not np.array_equal(a.vertices_coords, c.vertices_coords)
    xy = a.vertices_coords[:, :2]
    assert (np.linalg.norm(xy, axis=1) <= 1.0).all()
    hull = shapely.MultiPoint(xy).convex_hull
    total = sum(shapely.Polygon(xy[list(f)]).area for f in a.faces_vertices)
    assert total == pytest.approx(hull.area, rel=1e-12)
    nb = int(a.edges_mask("B").sum())
    assert nb == len(hull.exterior.coords) - 1


@pytest.mark.parametrize("alpha,size", [(5.0, 1.5), (20.0, 3.0), (60.0, 2.0), (85.0, 6.0)])
def test_square_twist_structure(alpha, size):
    cp = library.square_twist(alpha, 1.0, size)
    assert cp.num_faces == 9
    assert sorted(map(len, cp.faces_vertices)).count(4) >= 1  # the central square
    inner = interior_vertices(cp)
    assert len(inner) == 4
    for v in inner:
        s, letters = sector_angles(cp, v)
        assert sorted(np.round(s, 9).tolist()) == sorted([90.0 - alpha, 90.0, 90.0, 90.0 + alpha])
        assert sorted(letters.tolist()) == ["M", "M", "M", "V"]


def test_kresling_and_yoshimura_counts():
    k = library.kresling(6, 3)
    assert k.num_vertices == 7 * 4 and k.num_faces == 2 * 6 * 3
    y = library.yoshimura(4, 3)
    # rows: 5, 6, 5, 6 vertices
    assert y.num_vertices == 22
    assert all(len(f) == 3 for f in y.faces_vertices)
    with pytest.raises(PatternError, match="shift must be finite"):
        library.kresling(4, 1, shift=float("-inf"))
    with pytest.raises(PatternError, match="n_sides must be an integer >= 3"):
        library.kresling(2)


def test_library_registry_round_trip():
    for name, fn in library.LIBRARY.items():
        assert library.get(name).num_faces == fn().num_faces
        assert fn().metadata["origami:library"]["name"] == name


def test_edges_from_int32_faces_do_not_overflow():
    from origami.pattern.library_tools import edges_from_faces as _edges_from_faces

    faces = np.array([[0, 60000, 70000], [60000, 80000, 70000]], dtype=np.int32)
    edges, counts = _edges_from_faces(faces)
    assert edges.tolist() == [[0, 60000], [0, 70000], [60000, 70000], [60000, 80000],
                              [70000, 80000]]
    assert counts.tolist() == [1, 1, 2, 1, 1]
