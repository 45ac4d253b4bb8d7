"""Counting theory: Euler counts, predicted vs computed isometries, planar faces."""

from __future__ import annotations

import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from kin_fixtures import annulus, edges_of, grid_sheet, square_disk

from origami.errors import KinematicsError
from origami.kinematics.counting import (
    dof_report,
    mesh_topology,
    predicted_flat,
    predicted_generic,
    sheet_bars,
    triangulate_faces,
)
from origami.kinematics.exact import exact_isometry_count, exact_rank
from origami.kinematics.rigidity import RankWarning, isometry_count, rigidity_matrix
from origami.pattern import library
from origami.pattern.model import CreasePattern

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "patterns"
SHARED_FILES = sorted(p.name for p in SHARED.glob("*") if p.suffix in (".fold", ".svg")) \
    if SHARED.is_dir() else []


def _pattern(x, tris):
    e = edges_of(tris)
    topo_counts = {}
    for t in np.asarray(tris):
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            k = (min(a, b), max(a, b))
            topo_counts[k] = topo_counts.get(k, 0) + 1
    letters = ["B" if topo_counts[(int(a), int(b))] == 1 else "U" for a, b in e]
    return CreasePattern(x, e, letters, faces_vertices=[list(map(int, t)) for t in tris])


@pytest.mark.parametrize("n", [3, 6])
def test_euler_and_disk_counts(n):
    x, e, tris = grid_sheet(n, z=0.0)
    t = mesh_topology(len(x), tris)
    assert t["vertices"] - t["edges"] + t["triangles"] == 1 == t["euler_characteristic"]
    assert 3 * t["triangles"] == 2 * t["interior_edges"] + t["boundary_edges"]
    assert t["boundary_edges"] == t["boundary_vertices"] == 4 * (n - 1)
    assert t["interior_vertices"] == (n - 2) ** 2
    assert t["holes"] == 0 and t["components"] == 1


@pytest.mark.parametrize("z", [0.0, 0.4])
@pytest.mark.parametrize("n_interior", [0, 1, 5, 12])
def test_disk_formula(z, n_interior):
    x, e, tris = square_disk(n_interior, seed=n_interior, z=z)
    x = np.round(x * 1024) / 1024  # short dyadic rationals keep the exact rank fast
    r = dof_report(_pattern(x, tris))
    vb, vi = r["boundary_vertices"], r["interior_vertices"]
    assert (vb, vi) == (4, n_interior)
    expected = vb + vi + 3 if z == 0 else vb + 3
    assert r["predicted"] == expected == r["isometries"]
    assert r["isometries"] == exact_isometry_count(x, e)


@pytest.mark.parametrize("z", [0.0, 0.5])
@pytest.mark.parametrize("rings", [2, 3, 4])
def test_annulus_count_has_minus_three_per_hole(z, rings):
    """Generic annulus: V_b (not V_b + 3); flat: V + 3 = D_generic + V_i + 3 (not + V_i)."""
    x, e, tris = annulus(9, rings=rings, z=z, seed=rings)
    x = np.round(x * 1024) / 1024  # short dyadic rationals keep the exact rank fast
    r = dof_report(_pattern(x, tris))
    assert r["holes"] == 1 and r["components"] == 1 and r["euler_characteristic"] == 0
    vb, vi = r["boundary_vertices"], r["interior_vertices"]
    assert vb == 18 and vi == 9 * (rings - 2)
    gen = vb + 3 * 1 - 3 * 1
    assert r["predicted_generic"] == gen
    assert r["predicted_flat"] == len(x) + 3 == gen + vi + 3
    assert r["isometries"] == (r["predicted_flat"] if z == 0 else gen)
    assert r["isometries"] == exact_isometry_count(x, e)
    # the disk formulas would be wrong here: V_b + 3 generic, "D_generic + V_i" flat
    # (the flat V_b + V_i + 3 = V + 3c still holds: holes cost 3 generic isometries each
    # but add 3 in-plane self-stresses each)
    assert r["isometries"] != (vb + 3 if z else gen + vi)


@pytest.mark.parametrize("z", [0.0, 0.3])
def test_two_disjoint_disks(z):
    x1, _, t1 = square_disk(3, seed=1, z=z)
    x2, _, t2 = square_disk(5, seed=2, z=z)
    x = np.concatenate([x1, x2 + [3.0, 0.0, 0.0]])
    tris = np.concatenate([t1, t2 + len(x1)])
    r = dof_report(_pattern(x, tris))
    assert r["components"] == 2 and r["holes"] == 0
    vb, vi = r["boundary_vertices"], r["interior_vertices"]
    expected = vb + vi + 6 if z == 0 else vb + 6
    assert r["isometries"] == r["predicted"] == expected
    assert r["rigid"] == 12


def test_isolated_vertex_counts_three():
    x, _, tris = square_disk(2, seed=0, z=0.3)
    x = np.concatenate([x, [[5.0, 5.0, 0.0]]])
    t = mesh_topology(len(x), tris)
    assert t["isolated_vertices"] == 1
    assert predicted_generic(t["boundary_edges"], t["euler_characteristic"]) == 4 + 3 + 3
    assert isometry_count(x, edges_of(tris)).count == 10


def test_prediction_helpers():
    assert predicted_generic(12, 1) == 15 and predicted_flat(20, 2) == 26


LIB_CASES = [
    ("degree4_vertex", {}),
    ("degree4_vertex", {"sector_angles": [80, 100, 95, 85]}),
    ("waterbomb_vertex", {}),
    ("single_crease", {}),
    ("miura_ori", {"m": 3, "n": 2}),
    ("miura_ori", {"m": 4, "n": 4, "fold_angle": 40.0}),
    ("yoshimura", {}),
    ("kresling", {}),
    ("square_twist", {}),
    ("triangulated_grid", {"n": 5}),
    ("triangulated_grid", {"n": 5, "noise": 0.2}),
    ("random_triangulated_disk", {"n_points": 40, "seed": 3}),
]


@pytest.mark.parametrize("name,params", LIB_CASES)
def test_library_patterns_match_theory(name, params):
    cp = library.get(name, **params)
    r = dof_report(cp)
    assert r["theory_applies"]
    assert r["isometries"] == r["predicted"], r["notes"]
    # independent references: components from networkx, nullity of the raw rigidity matrix
    # of the triangulated sheet from LAPACK (numpy's matrix_rank rule)
    import networkx as nx

    x, _t, bars, _p = sheet_bars(cp)
    g = nx.Graph()
    g.add_nodes_from(range(len(x)))
    g.add_edges_from(map(tuple, bars.tolist()))
    if r["flat"]:
        assert r["predicted"] == len(x) + 3 * nx.number_connected_components(g)
    raw = rigidity_matrix(x, bars).toarray()
    assert r["isometries"] == 3 * len(x) - np.linalg.matrix_rank(raw)
    assert r["planar_faces_isometries"] <= r["isometries"]
    assert r["nontrivial"] == r["isometries"] - r["rigid"]


@pytest.mark.parametrize("m,n", [(2, 2), (4, 3), (6, 5)])
@pytest.mark.parametrize("angle", [20.0, 70.0])
def test_folded_miura_is_one_dof_with_planar_faces(m, n, angle):
    """Quads kept planar: the folded Miura-ori has exactly one nontrivial flex.

    The naive count (isometries minus one per rigidified diagonal) would be lower: the
    planarity constraints of a Miura-ori are redundant (its rigid foldability), which is
    why the report carries no naive planar-faces prediction.
    """
    r = dof_report(library.miura_ori(m=m, n=n, fold_angle=angle))
    assert not r["flat"]
    assert r["planar_faces_nontrivial"] == 1
    assert r["planar_constraints"] == m * n
    assert r["isometries"] == r["predicted"]
    assert "planar_faces_predicted" not in r
    if m * n > 4:
        assert r["isometries"] - r["planar_constraints"] < r["planar_faces_isometries"]


def _exact_planarity_rows(x, quads):
    """Unnormalised, exact signed-volume gradient rows (first three corners as reference)."""
    q = [[Fraction(c) for c in p] for p in x]

    def sub(a, b):
        return [a[i] - b[i] for i in range(3)]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    rows = []
    for a, b, c, p in quads:
        xa, xb, xc, xp = q[a], q[b], q[c], q[p]
        gb = cross(sub(xc, xa), sub(xp, xa))
        gc = cross(sub(xp, xa), sub(xb, xa))
        gp = cross(sub(xb, xa), sub(xc, xa))
        ga = [-(gb[i] + gc[i] + gp[i]) for i in range(3)]
        row = [Fraction(0)] * (3 * len(x))
        for v, g in ((a, ga), (b, gb), (c, gc), (p, gp)):
            for i in range(3):
                row[3 * v + i] += g[i]
        rows.append(row)
    return rows


def test_exact_certifies_rational_degree4_vertex_and_planar_quads():
    """Flat degree-4 vertex (rational coordinates) and the Miura 2x2 with quads planar."""
    x = [[0, 0, 0], [1, 0, 0], [Fraction(3, 5), Fraction(4, 5), 0], [-1, 0, 0],
         [Fraction(-3, 5), Fraction(-4, 5), 0]]
    tris = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]
    e = edges_of(np.array(tris))
    xf = np.array(x, dtype=float)
    assert exact_isometry_count(x, e) == 8 == isometry_count(xf, e).count
    cp = library.miura_ori(m=2, n=2)
    xm = np.round(cp.vertices_coords * 2**20) / 2**20  # dyadic, so exactly representable
    r = dof_report(cp.replace(vertices_coords=xm))
    tris, _, polys = triangulate_faces(xm, cp.faces_vertices)
    e = edges_of(tris)
    rows = _exact_planarity_rows(xm.tolist(), [tuple(p) for p in polys])
    assert 3 * len(xm) - exact_rank(xm.tolist(), e, rows) == r["planar_faces_isometries"]
    assert 3 * len(xm) - exact_rank(xm.tolist(), e) == r["isometries"]


def test_pythagorean_straight_fold_of_degree4_vertex():
    """Folding the square vertex along one straight line (cos = 3/5, sin = 4/5).

    The state is not flat, so the generic count V_b + 3 = 7 applies even though the
    interior vertex sits between two collinear creases (their rows involve different
    far vertices, so no dependency arises); the flat state had V_b + V_i + 3 = 8.  The
    numeric count matches the exact one.
    """
    x = [[0, 0, 0], [1, 0, 0], [0, Fraction(3, 5), Fraction(4, 5)], [-1, 0, 0], [0, -1, 0]]
    tris = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    e = edges_of(tris)
    exact = exact_isometry_count(x, e)
    num = isometry_count(np.array(x, dtype=float), e)
    assert num.count == exact == 4 + 3
    assert not num.flat
    flat = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    assert exact_isometry_count(flat, e) == isometry_count(np.array(flat, float), e).count == 8


def test_non_simple_face_is_refused():
    bowtie = CreasePattern([[0, 0], [1, 1], [1, 0], [0, 1]],
                           [[0, 1], [1, 2], [2, 3], [3, 0]], "BBBB",
                           faces_vertices=[[0, 1, 2, 3]], validate=False)
    with pytest.raises(KinematicsError, match="face 0: has \\(nearly\\) zero area"):
        dof_report(bowtie)
    crossed = CreasePattern([[0, 0], [3, 0], [3, 2], [2, -1], [0, 2]],
                            [[0, 1], [1, 2], [2, 3], [3, 4], [4, 0]], "BBBBB",
                            faces_vertices=[[0, 1, 2, 3, 4]], validate=False)
    with pytest.raises(KinematicsError, match="face 0: is not a simple polygon"):
        dof_report(crossed)


def test_folded_pattern_without_faces_is_refused():
    cp = CreasePattern([[0, 0, 0], [1, 0, 0], [0, 1, 1]], [[0, 1], [1, 2], [2, 0]], "BBB")
    with pytest.raises(KinematicsError, match="has no faces and is not flat"):
        dof_report(cp)


def _locally_flat_interior_vertices(cp):
    x = cp.vertices_coords
    t, _, _ = triangulate_faces(x, cp.faces_vertices)
    n = np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    te = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    u, c = np.unique(te, axis=0, return_counts=True)
    boundary = set(u[c == 1].ravel().tolist())
    count = 0
    for v in range(len(x)):
        if v in boundary:
            continue
        star = np.flatnonzero((t == v).any(axis=1))
        if np.all(np.abs(np.abs(n[star] @ n[star[0]]) - 1) < 1e-9):
            count += 1
    return count


@pytest.mark.skipif(not SHARED_FILES, reason=f"shared patterns not found at {SHARED}")
@pytest.mark.parametrize("name", SHARED_FILES)
def test_shared_patterns_match_theory(name):
    from origami.pattern.io import load

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # importer warnings (overlapping lines) are not ours
        cp = load(SHARED / name)
    r = dof_report(cp)
    assert r["theory_applies"], r["notes"]
    assert not r["ambiguous"]
    assert r["vertices"] - r["edges"] + r["triangles"] == r["euler_characteristic"]
    if name == "box.fold":
        # A folded box: its walls are flat patches of several triangles.  Every interior
        # vertex whose star is planar moves normal to it to first order, one extra
        # isometry each beyond the generic V_b + 3 (here 8 such vertices: 33 = 25 + 8).
        assert not r["flat"]
        extra = _locally_flat_interior_vertices(cp)
        assert extra == 8 == r["locally_flat_interior_vertices"]
        assert r["isometries"] == r["predicted_generic"] + extra
    else:
        assert r["isometries"] == r["predicted"], r["notes"]
    if r["flat"]:
        assert r["predicted"] == r["vertices"] + 3 * r["components"]


def test_pattern_isometry_count_matches_report():
    from origami.kinematics.counting import pattern_isometry_count

    cp = library.miura_ori(m=3, n=2, fold_angle=35.0)
    r = dof_report(cp)
    assert pattern_isometry_count(cp).count == r["isometries"]
    assert pattern_isometry_count(cp, planar_faces=True).count == r["planar_faces_isometries"]


def test_closed_octahedron_is_rigid_and_predicted():
    """E_b + 3 chi also covers closed spheres (chi = 2): 6, Gluck's theorem."""
    x = [[1.0, 0, 0], [-1, 0, 0], [0, 1.1, 0], [0, -1, 0], [0, 0, 1.2], [0.05, 0, -1]]
    f = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5],
         [0, 3, 5]]
    e = sorted({tuple(sorted((t[i], t[(i + 1) % 3]))) for t in f for i in range(3)})
    cp = CreasePattern(x, e, ["U"] * len(e), faces_vertices=f)
    r = dof_report(cp)
    assert (r["euler_characteristic"], r["holes"], r["boundary_vertices"]) == (2, 0, 0)
    assert r["isometries"] == r["predicted"] == 6


def test_floating_bar_inside_a_face_is_not_called_a_closed_component():
    """A bar on no face, not touching the sheet: a bar-only component, not a closed one."""
    x = [[0, 0, 0], [3, 0, 0], [3, 3, 0], [0, 3, 0], [1, 1, 0], [2, 2, 0]]
    tris = [[0, 1, 2], [0, 2, 3]]
    e = np.concatenate([edges_of(tris), [[4, 5]]])
    topo = mesh_topology(6, tris, e)
    assert topo["closed_components"] == 0 and topo["bar_components"] == 1
    cp = CreasePattern(np.array(x, float), e, ["B"] * 4 + ["U"] + ["U"], faces_vertices=tris,
                       validate=False)
    notes = " | ".join(dof_report(cp)["notes"])
    assert "closed" not in notes and "1 components made of bars only" in notes


def test_closed_octahedron_note_counts_one_closed_component():
    tris = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5],
            [0, 3, 5]]
    topo = mesh_topology(6, tris)
    assert topo["closed_components"] == 1 and topo["bar_components"] == 0


def test_nearly_flat_grid_warns_and_is_flagged_ambiguous():
    """Amplitude 1e-15: the flat count (52) is a tolerance decision; the exact rank differs."""
    x, e, _ = grid_sheet(7, z=0.0, jitter=0.0, seed=0)
    # heights k * 2^-50 (|k| <= 4, ~1e-15): exact binary rationals with small denominators,
    # so the exact rank (sympy) is quick
    x[:, 2] = np.random.default_rng(0).integers(-4, 5, len(x)) * 2.0**-50
    with pytest.warns(RankWarning, match="nearly flat"):
        r = isometry_count(x, e)
    assert r.ambiguous and r.count == 7 * 7 + 3
    assert exact_isometry_count(x, e) < r.count  # the exact coordinates are not flat
    x0, e0, _ = grid_sheet(7, z=0.0, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not isometry_count(x0, e0).ambiguous


def test_sorted_unique_matches_numpy_unique():
    """The sort-and-mask unique of the edge keys against ``np.unique`` (values, counts)."""
    from origami.kinematics.counting import _sorted_unique

    rng = np.random.default_rng(3)
    for n in (0, 1, 7, 2000):
        keys = rng.integers(0, 60, n)
        u, c = np.unique(keys, return_counts=True)
        u2, c2 = _sorted_unique(keys, return_counts=True)
        np.testing.assert_array_equal(u2, u)
        np.testing.assert_array_equal(c2, c)
