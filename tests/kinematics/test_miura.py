"""Miura-ori closed forms against geometry, the degree-4 closed form and the pattern library."""

from __future__ import annotations

import numpy as np
import pytest

from origami.errors import KinematicsError
from origami.kinematics.miura import (
    miura_cell_dimensions,
    miura_edge_fold_angles,
    miura_fold_angles,
    miura_pattern,
    miura_poisson_ratio,
    miura_positions,
    miura_theta,
)
from origami.kinematics.positions import fold_angles_from_positions
from origami.kinematics.vertex import degree4_fold_angles

PARAMS = [(1.0, 1.0, 60.0, 30.0), (1.3, 0.7, 45.0, 10.0), (0.8, 1.6, 75.0, 80.0),
          (1.0, 2.0, 30.0, 55.0)]


@pytest.mark.parametrize("a,b,alpha,theta", PARAMS)
def test_positions_are_an_isometry_with_planar_faces(a, b, alpha, theta):
    al, th = np.radians(alpha), np.radians(theta)
    cp = miura_pattern(2, 3, a, b, al)
    x = miura_positions(2, 3, a, b, al, th)
    e = cp.edges_vertices
    np.testing.assert_allclose(np.linalg.norm(x[e[:, 1]] - x[e[:, 0]], axis=1),
                               np.linalg.norm(cp.vertices_coords[e[:, 1]]
                                              - cp.vertices_coords[e[:, 0]], axis=1),
                               atol=1e-12)
    for f in cp.faces_vertices:
        p = x[list(f)]
        sv = np.linalg.svd(p - p.mean(axis=0), compute_uv=False)
        assert sv[2] < 1e-12
        u, v = p[1] - p[0], p[3] - p[0]
        ang = np.arccos(u @ v / np.linalg.norm(u) / np.linalg.norm(v))
        assert min(ang, np.pi - ang) == pytest.approx(al, abs=1e-12)


def _cell_dimensions_by_newton(a, b, al, th, steps=20):
    """Independent reference: solve the cell's defining constraints by Newton continuation.

    Face sides ``u = (S, V, 0)`` (length b) and ``w = (0, L, H)`` (length a) at the sector
    angle ``alpha`` (``u . w = a b cos(alpha)``), face inclination ``theta``
    (``cos(theta) = n_z / |n|``, ``n = u x w``); continued from the flat cell.
    """
    from scipy.optimize import fsolve

    def eqs(p, t):
        s_, v_, l_, h_ = p
        n = np.cross([s_, v_, 0.0], [0.0, l_, h_])
        return [s_**2 + v_**2 - b**2, l_**2 + h_**2 - a**2, v_ * l_ - a * b * np.cos(al),
                n[2] / np.linalg.norm(n) - np.cos(t)]

    p = np.array([b * np.sin(al), b * np.cos(al), a, 0.0])
    for t in np.linspace(0.0, th, steps + 1)[1:]:
        p = fsolve(eqs, p + [0, 0, 0, 1e-3], args=(t,), xtol=1e-14)
    assert np.max(np.abs(eqs(p, th))) < 1e-12
    p[3] = abs(p[3])  # the mirror image (H < 0) solves the same equations: H up by convention
    return dict(zip("SVLH", p, strict=True))


@pytest.mark.parametrize("a,b,alpha,theta", PARAMS)
def test_cell_dimensions_measured(a, b, alpha, theta):
    al, th = np.radians(alpha), np.radians(theta)
    d = miura_cell_dimensions(a, b, al, th)
    ref = _cell_dimensions_by_newton(a, b, al, th)
    for key in ("H", "S", "L", "V"):
        assert d[key] == pytest.approx(ref[key], abs=1e-10), key
    x = miura_positions(1, 1, a, b, al, th).reshape(3, 3, 3)  # [j, i]
    assert np.ptp(x[..., 2]) == pytest.approx(d["H"], abs=1e-12)
    assert x[0, 1, 0] - x[0, 0, 0] == pytest.approx(d["S"], abs=1e-12)
    assert x[1, 0, 1] - x[0, 0, 1] == pytest.approx(d["L"], abs=1e-12)
    assert x[0, 1, 1] - x[0, 0, 1] == pytest.approx(d["V"], abs=1e-12)
    # facet inclination is theta
    n = np.cross(x[0, 1] - x[0, 0], x[1, 0] - x[0, 0])
    assert np.arccos(abs(n[2]) / np.linalg.norm(n)) == pytest.approx(th, abs=1e-12)


@pytest.mark.parametrize("a,b,alpha,theta", PARAMS)
def test_fold_angles_measured_with_signs(a, b, alpha, theta):
    al, th = np.radians(alpha), np.radians(theta)
    cp = miura_pattern(3, 2, a, b, al)
    x = miura_positions(3, 2, a, b, al, th)
    measured = fold_angles_from_positions(cp, x)
    predicted = miura_edge_fold_angles(cp, al, th)
    np.testing.assert_allclose(measured, predicted, atol=1e-12, equal_nan=True)
    rz, rs = miura_fold_angles(al, th)
    assert rz == pytest.approx(2 * th, abs=1e-15)
    assert np.tan(rs / 2) == pytest.approx(np.cos(al) * np.tan(th), rel=1e-12)


@pytest.mark.parametrize("alpha", [30.0, 60.0, 80.0])
def test_miura_vertex_is_the_flat_foldable_degree4_branch(alpha):
    al = np.radians(alpha)
    sectors = np.array([al, al, np.pi - al, np.pi - al])  # from a zigzag crease
    for th in np.radians([5.0, 40.0, 85.0]):
        rz, rs = miura_fold_angles(al, th)
        v = degree4_fold_angles(sectors, rz, 0, branch=1)
        # zigzag creases 0 and 2 alike, straight creases 1 and 3 opposite
        np.testing.assert_allclose(v, [rz, -rs, rz, rs], atol=1e-12)


@pytest.mark.parametrize("alpha", [20.0, 45.0, 70.0])
def test_poisson_ratio_by_finite_differences(alpha):
    al = np.radians(alpha)
    for th in np.radians([10.0, 35.0, 60.0]):
        h = 1e-6
        dp = miura_cell_dimensions(1.0, 1.0, al, th + h)
        dm = miura_cell_dimensions(1.0, 1.0, al, th - h)
        d0 = miura_cell_dimensions(1.0, 1.0, al, th)
        dlnS = (dp["S"] - dm["S"]) / (2 * h) / d0["S"]
        dlnL = (dp["L"] - dm["L"]) / (2 * h) / d0["L"]
        nu = -dlnL / dlnS
        assert nu == pytest.approx(float(miura_poisson_ratio(al, th)), rel=1e-7)
        assert nu < 0  # auxetic
    # -1 only where tan(alpha) cos(theta) = 1
    assert float(miura_poisson_ratio(np.radians(60.0), np.radians(30.0))) == pytest.approx(-2.25)


def test_theta_inverse_and_errors():
    al = np.radians(50.0)
    for th in np.radians([0.0, 20.0, 70.0, 90.0]):
        rz, rs = miura_fold_angles(al, th)
        assert float(miura_theta(al, zigzag=rz)) == pytest.approx(th, abs=1e-12)
        assert float(miura_theta(al, straight=-rs)) == pytest.approx(th, abs=1e-12)
    with pytest.raises(KinematicsError, match="exactly one"):
        miura_theta(al)
    with pytest.raises(KinematicsError, match="acute"):
        miura_fold_angles(np.radians(95.0), 0.1)
    with pytest.raises(KinematicsError, match=r"\[0, pi/2\]"):
        miura_fold_angles(al, 2.0)
    with pytest.raises(KinematicsError, match="m and n"):
        miura_pattern(0, 2)


def test_agrees_with_pattern_library_folded_states():
    from origami.pattern import library

    alpha, a, b = 60.0, 1.0, 1.2
    for theta in (20.0, 50.0):
        lib = library.miura_ori(4, 2, sector_angle=alpha, a=a, b=b, fold_angle=theta)
        x = miura_positions(2, 1, a, b, np.radians(alpha), np.radians(theta))
        np.testing.assert_allclose(lib.vertices_coords, x, atol=1e-12)
        ours = miura_pattern(2, 1, a, b, np.radians(alpha))
        pred = np.degrees(miura_edge_fold_angles(ours, np.radians(alpha), np.radians(theta)))
        key = {tuple(sorted(e)): i for i, e in enumerate(ours.edges_vertices.tolist())}
        for i, e in enumerate(lib.edges_vertices.tolist()):
            j = key[tuple(sorted(e))]
            if lib.edges_assignment[i] == "B":
                assert ours.edges_assignment[j] == "B"
                continue
            assert lib.edges_assignment[i] == ours.edges_assignment[j]
            assert lib.edges_foldAngle[i] == pytest.approx(pred[j], abs=1e-9)
