"""Second-order constraints of flat sheets and the real branches through the flat state."""

from __future__ import annotations

import numpy as np
import pytest
from kin_fixtures import annulus, grid_sheet, square_disk

from origami.errors import KinematicsError
from origami.kinematics.branches import (
    branch_fold_angles,
    pattern_second_order_branches,
    second_order_branches,
    second_order_constraints,
    second_order_system,
    self_stresses,
)
from origami.kinematics.rigidity import rigidity_matrix
from origami.pattern import library


def _interior_degrees(e, nv, n_boundary=4):
    d = np.bincount(np.asarray(e).ravel(), minlength=nv)
    return d[n_boundary:]


def _generic_square_disk(n_interior, start_seed=0):
    """First seed whose interior vertices all have degree >= 4 (degree 3 is degenerate)."""
    seed = start_seed
    while True:
        x, e, t = square_disk(n_interior, seed=seed)
        if np.all(_interior_degrees(e, len(x)) >= 4):
            return x, e, t, seed
        seed += 1


@pytest.mark.parametrize("n", [3, 5, 8])
def test_flat_sheet_has_v_i_self_stresses(n):
    x, e, _ = grid_sheet(n, z=0.0, seed=n)
    w, gap = self_stresses(x, e)
    assert w.shape == ((n - 2) ** 2, len(e))
    assert gap > 1e-8
    # equilibrium with the raw rigidity rows (in-plane block)
    r = rigidity_matrix(x, e).toarray()
    np.testing.assert_allclose(w @ r, 0.0, atol=1e-12)


def test_annulus_has_three_extra_self_stresses():
    x, e, _ = annulus(8, rings=3)
    w, _ = self_stresses(x, e)
    assert len(w) == 8 + 3  # V_i + 3h


def test_quadrics_vanish_on_affine_heights_and_match_definition():
    x, e, _ = square_disk(5, seed=3)
    s = second_order_system(x, e)
    assert s.quadrics.shape == (5, len(x), len(x))
    aff = np.column_stack([np.ones(len(x)), x[:, 0], x[:, 1]])
    rng = np.random.default_rng(0)
    h = rng.standard_normal(len(x))
    for q, om in zip(s.quadrics, s.stresses, strict=True):
        np.testing.assert_allclose(q, q.T, atol=0)
        np.testing.assert_allclose(q @ aff, 0.0, atol=1e-12)  # affine heights drop out
        direct = np.sum(om * (h[e[:, 0]] - h[e[:, 1]]) ** 2)
        assert h @ q @ h == pytest.approx(direct, rel=1e-12, abs=1e-14)
    assert s.basis.shape == (len(x), len(x) - 3)
    np.testing.assert_allclose(s.basis.T @ aff, 0.0, atol=1e-12)


def test_second_order_condition_is_exactly_solvability():
    """h satisfies all Q_k(h) = 0 iff R_2D u2 = -q(h)/2 has a solution (least squares)."""
    x, e, _, _ = _generic_square_disk(2)
    r = second_order_branches(x, e)
    nv = len(x)
    r2 = rigidity_matrix(x, e).toarray()[:, np.arange(3 * nv) % 3 != 2]
    for h in r.heights:
        q = (h[e[:, 0]] - h[e[:, 1]]) ** 2
        u2 = np.linalg.lstsq(r2, -q / 2, rcond=None)[0]
        assert np.linalg.norm(r2 @ u2 + q / 2) <= 1e-10 * np.linalg.norm(q)
    h = np.random.default_rng(1).standard_normal(nv)
    q = (h[e[:, 0]] - h[e[:, 1]]) ** 2
    u2 = np.linalg.lstsq(r2, -q / 2, rcond=None)[0]
    assert np.linalg.norm(r2 @ u2 + q / 2) > 1e-3 * np.linalg.norm(q)


def test_degree4_vertex_has_two_lines():
    for sectors in ([90, 90, 90, 90], [80, 100, 95, 85], [45, 100, 135, 80]):
        r = pattern_second_order_branches(library.degree4_vertex(sectors))
        assert (r.lines, r.rays, r.complex_solutions, r.bezout) == (2, 4, 2, 2)
        assert r.complete
        assert r.published == 1  # the review's 2^(V_i - 1): half of what is found
        assert np.all(r.residuals < 1e-12)


def test_degree4_branches_fold_directions():
    """Generic sectors: both branches fold all four creases, three one way and one the other.

    (With two collinear creases, e.g. sectors 80, 100, 95, 85, one branch is the straight
    fold along that line and the other two creases stay flat to first order.)
    """
    cp = library.degree4_vertex([70, 100, 95, 95])
    r = pattern_second_order_branches(cp)
    tris = np.array(cp.faces_vertices)
    creases = np.asarray(cp.edges_vertices)[:4]
    a = branch_fold_angles(cp.vertices_coords, tris, creases, r.heights)
    assert a.shape == (2, 4) and np.all(np.isfinite(a))
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    assert abs(a[0] @ a[1]) < 1 - 1e-3
    for row in a:
        assert np.all(np.abs(row) > 1e-3)
        assert sorted(np.sign(row).tolist()) in ([-1, -1, -1, 1], [-1, 1, 1, 1])
    odd = [int(np.flatnonzero(np.sign(row) != np.sign(np.median(row)))[0]) for row in a]
    assert odd[0] != odd[1]  # the two branches differ in which crease is the odd one
    cp2 = library.degree4_vertex([80, 100, 95, 85])
    straight = pattern_second_order_branches(cp2)
    b = branch_fold_angles(cp2.vertices_coords, np.array(cp2.faces_vertices),
                           np.asarray(cp2.edges_vertices)[:4], straight.heights)
    assert np.min(np.max(np.abs(b[:, [1, 3]]), axis=1)) < 1e-8  # one branch: creases 0, 2


@pytest.mark.parametrize("n_interior", [1, 2, 3, 4])
def test_random_disks_with_four_boundary_vertices(n_interior):
    """All 2^V_i complex solutions are real: 2^V_i lines, 2^(V_i+1) rays (not 2^(V_i-1))."""
    x, e, _, seed = _generic_square_disk(n_interior, start_seed=10 * n_interior)
    r = second_order_branches(x, e, seed=seed)
    assert r.complete, (r.paths_failed, r.complex_solutions)
    assert r.lines == r.complex_solutions == 2**n_interior == r.bezout
    assert r.rays == 2 * r.lines
    assert r.lines == 2 * r.published
    assert r.newton_lines == r.lines  # the independent random-start search agrees
    assert np.all(r.residuals < 1e-10) and np.all(r.conditions < 1e8)


def test_degree3_interior_vertex_is_degenerate_and_flagged():
    x, e, t = None, None, None
    for seed in range(200):
        x, e, t = square_disk(2, seed=seed)
        if np.any(_interior_degrees(e, len(x)) == 3):
            break
    r = second_order_branches(x, e, seed=0)
    assert not r.complete  # double solutions: homotopy endpoints singular
    assert r.lines < 2**2


def test_refusals():
    x, e, _ = square_disk(3, seed=0, z=0.1)
    with pytest.raises(KinematicsError, match="needs a flat state"):
        second_order_system(x, e)
    x, e, _ = grid_sheet(4)  # V_b = 12: a positive-dimensional solution set
    with pytest.raises(KinematicsError, match="finitely many"):
        second_order_branches(x, e)
    with pytest.raises(KinematicsError, match="triangulated pattern"):
        second_order_constraints(library.miura_ori(m=2, n=2))
    with pytest.raises(KinematicsError, match="method must be"):
        second_order_branches(*square_disk(1)[:2], method="guess")


def test_no_interior_vertex_gives_the_one_line():
    """V_i = 0, V_b = 4 (a square with one diagonal): no quadric, one line {+h, -h}.

    Hand derivation: the heights orthogonal to the affine functions on the corners of a
    unit square are the multiples of the bilinear pattern (1, -1, -1, 1) / 2 (corners
    (0,0), (1,0), (0,1), (1,1)); it is the fold about the diagonal.
    """
    cp = library.triangulated_grid(1)
    r = pattern_second_order_branches(cp)
    assert (r.lines, r.rays, r.interior_vertices, r.bezout) == (1, 2, 0, 1)
    assert r.complete
    x = np.asarray(cp.vertices_coords)
    bil = (x[:, 0] - 0.5) * (x[:, 1] - 0.5)
    bil /= np.linalg.norm(bil)
    assert abs(abs(float(r.heights[0] @ bil)) - 1.0) < 1e-12
    from origami.kinematics.cli import branches_report

    rep = branches_report(cp)
    assert rep["lines"] == 1 and len(rep["branches"]) == 1


def test_complete_when_all_bezout_lines_are_real():
    """2^k distinct nonsingular real lines is complete (Bezout), whatever homotopy reported.

    Random-start Newton alone never proves completeness, except in this case: k quadrics in
    P^k have at most 2^k isolated solutions, and a degree-4 vertex has its 2 real lines.
    """
    cp = library.degree4_vertex([80, 100, 95, 85])
    res = pattern_second_order_branches(cp, method="newton")
    assert res.complex_solutions is None and res.interior_vertices == 1
    assert res.lines == 2 and res.complete
