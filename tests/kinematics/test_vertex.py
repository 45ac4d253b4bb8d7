"""Single vertices: closure conventions against 3D geometry, degree-4 closed forms, branches."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from origami.errors import KinematicsError
from origami.kinematics.positions import fold_angles_from_positions, positions_from_fold_angles
from origami.kinematics.vertex import (
    closure_jacobian,
    closure_product,
    closure_residual,
    crease_directions,
    degree4_branches,
    degree4_fold_angles,
    flat_tangent_cone,
    frame_product,
    is_flat_foldable,
    solve_closure,
    vertex_configuration_space,
    vertex_pattern,
)

RNG_SEED = 20261212


def _random_developable(rng, n=4, lo=0.25):
    while True:
        s = rng.dirichlet(np.full(n, 4.0)) * 2 * np.pi
        if (s > lo).all() and (s < np.pi - lo).all():
            return s


def _random_flat_foldable(rng):
    a, b = rng.uniform(0.3, np.pi - 0.3, 2)
    return np.array([a, b, np.pi - a, np.pi - b])


def _sectors_cases():
    rng = np.random.default_rng(RNG_SEED)
    cases = [np.radians([60, 60, 120, 120]), np.radians([80, 100, 100, 80])]
    cases += [_random_flat_foldable(rng) for _ in range(3)]
    cases += [_random_developable(rng) for _ in range(5)]
    return cases


CASES = _sectors_cases()


def _folded_vertex(s, theta):
    cp = vertex_pattern(s)
    th = np.zeros(cp.num_edges)
    th[: len(s)] = theta
    return cp, positions_from_fold_angles(cp, th)


@pytest.mark.parametrize("k", range(len(CASES)))
@pytest.mark.parametrize("branch", [0, 1])
def test_closure_conventions_against_3d_geometry(k, branch):
    s = CASES[k]
    d = int(np.argmax(np.abs(degree4_branches(s)[branch].tangent)))
    theta = degree4_fold_angles(s, 0.7, d, branch=branch)
    cp, x = _folded_vertex(s, theta)
    measured = fold_angles_from_positions(cp, x)[:4]
    np.testing.assert_allclose(measured, np.angle(np.exp(1j * theta)), atol=1e-10)
    assert closure_residual(s, measured) < 1e-12
    np.testing.assert_allclose(frame_product(s, measured), np.eye(3), atol=1e-12)
    # crease directions of the frame composition are the folded crease vectors
    np.testing.assert_allclose(crease_directions(s, measured), x[1:5] - x[0], atol=1e-12)


def test_closure_detects_a_non_closing_state_and_review_order_differs_from_naive():
    s = np.radians([70, 100, 110, 80])
    theta = degree4_fold_angles(s, 1.1, branch=0)
    assert closure_residual(s, theta) < 1e-12
    # one crease changed: no longer closed
    bad = theta.copy()
    bad[2] += 0.05
    assert closure_residual(s, bad) > 1e-2
    # the review's product is the frame product conjugated and inverted
    p = closure_product(s, bad)
    m = frame_product(s, bad)
    sm = np.diag([1.0, -1.0, 1.0])
    np.testing.assert_allclose(p, sm @ np.linalg.inv(m) @ sm, atol=1e-13)


@pytest.mark.parametrize("n", [4, 5, 6, 7])
def test_closure_jacobian_matches_finite_differences(n):
    rng = np.random.default_rng(n)
    s = _random_developable(rng, n, lo=0.2)
    cs = vertex_configuration_space(s, samples=3, step=0.2, seed=n)
    theta = cs.samples[-1]
    j = closure_jacobian(s, theta)
    eps = 1e-6
    fd = np.zeros_like(j)
    for i in range(n):
        tp, tm = theta.copy(), theta.copy()
        tp[i] += eps
        tm[i] -= eps
        fd[:, i] = (Rotation.from_matrix(closure_product(s, tp)).as_rotvec()
                    - Rotation.from_matrix(closure_product(s, tm)).as_rotvec()) / (2 * eps)
    np.testing.assert_allclose(j, fd, atol=1e-8)


@pytest.mark.parametrize("k", range(len(CASES)))
@pytest.mark.parametrize("branch", [0, 1])
@pytest.mark.parametrize("driving", [0, 1, 2, 3])
def test_degree4_closed_forms_agree_with_newton(k, branch, driving):
    s = CASES[k]
    br = degree4_branches(s)[branch]
    if abs(br.tangent[driving]) < 1e-9:
        with pytest.raises(KinematicsError, match="does not move"):
            degree4_fold_angles(s, 0.3, driving, branch)
        return
    t = np.linspace(-2 * np.pi + 0.02, 2 * np.pi - 0.02, 29)
    fb = degree4_fold_angles(s, t, driving, branch, method="fourbar")
    ok = ~np.isnan(fb[:, 0])
    assert ok.sum() >= 3
    if driving == 0 or k == 1:  # the slower numerical path on a subset
        nw = degree4_fold_angles(s, t, driving, branch, method="newton")
        np.testing.assert_array_equal(np.isnan(fb), np.isnan(nw))
        np.testing.assert_allclose(fb[ok], nw[ok], atol=1e-10)
    np.testing.assert_allclose(fb[ok, driving], t[ok], atol=1e-15)
    assert closure_residual(s, fb[ok]).max() < 1e-12
    assert (np.abs(fb[ok]) <= 2 * np.pi).all()
    if is_flat_foldable(s):
        tn = degree4_fold_angles(s, t, driving, branch, method="tan")
        assert not np.isnan(tn).any()  # flat-foldable branches cover the whole range
        np.testing.assert_allclose(tn, fb, atol=1e-10)


@pytest.mark.parametrize("k", range(len(CASES)))
def test_branch_tangents_are_limits_of_the_closed_form(k):
    s = CASES[k]
    for b in degree4_branches(s):
        lin, q = flat_tangent_cone(s)
        np.testing.assert_allclose(lin @ b.tangent, 0.0, atol=1e-12)
        assert abs(b.tangent @ q @ b.tangent) < 1e-12
        d = int(np.argmax(np.abs(b.tangent)))
        eps = 1e-5
        th = degree4_fold_angles(s, eps * np.sign(b.tangent[d]), d, b.label)
        np.testing.assert_allclose(th / eps, b.tangent / abs(b.tangent[d]), atol=1e-4)


def test_branch_labels_sign_patterns():
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(40):
        s = _random_developable(rng, lo=0.1)
        br = degree4_branches(s)
        assert [b.label for b in br] == [0, 1]
        for b in br:
            t = b.tangent
            p = b.label
            # on branch p the opposite creases p, p+2 fold oppositely, the others alike
            assert t[p] * t[p + 2] < 0 < t[1 - p] * t[3 - p]
            assert b.minority is not None and (np.sign(t) < 0).sum() == 1
        # the two minority creases are neighbours
        assert abs(br[0].minority - br[1].minority) % 2 == 1


def test_huffman_multipliers_explicit():
    a, b = np.radians(50.0), np.radians(75.0)
    s = np.array([a, b, np.pi - a, np.pi - b])
    t0 = np.radians(40.0)
    one = degree4_fold_angles(s, t0, 0, 1, method="fourbar")
    ratio = np.tan(one[1] / 2) / np.tan(t0 / 2)
    assert ratio == pytest.approx(-np.cos((a + b) / 2) / np.cos((a - b) / 2), rel=1e-10)
    assert one[2] == pytest.approx(t0, abs=1e-12) and one[3] == pytest.approx(-one[1], abs=1e-12)
    zero = degree4_fold_angles(s, t0, 0, 0, method="fourbar")
    ratio = np.tan(zero[1] / 2) / np.tan(t0 / 2)
    assert ratio == pytest.approx(np.sin((a + b) / 2) / np.sin((a - b) / 2), rel=1e-10)
    assert zero[2] == pytest.approx(-t0, abs=1e-12) and zero[3] == pytest.approx(zero[1], abs=1e-12)


def test_flat_foldable_reaches_flat_folded_state_together():
    s = np.radians([55, 80, 125, 100])
    for b in (0, 1):
        th = degree4_fold_angles(s, np.pi, branch=b)
        np.testing.assert_allclose(np.abs(th), np.pi, atol=1e-12)
        beyond = degree4_fold_angles(s, np.radians(200.0), branch=b)
        assert (np.abs(beyond) > np.pi).all()  # faces have passed through each other


def test_generic_rocker_ends_at_a_dead_point():
    s = np.radians([70.0, 160.0, 60.0, 70.0])
    t = np.linspace(0.0, np.pi, 400)
    for b in (0, 1):
        a = degree4_fold_angles(s, t, branch=b)
        ok = ~np.isnan(a[:, 0])
        assert ok.sum() < len(t)  # the driving crease cannot reach pi
        last = np.flatnonzero(ok)[-1]
        assert ok[: last + 1].all()
        lo, hi = t[last], t[last + 1]
        for _ in range(30):  # bisect for the end of the branch
            mid = 0.5 * (lo + hi)
            if np.isnan(degree4_fold_angles(s, mid, branch=b)[0]):
                hi = mid
            else:
                lo = mid
        # at the dead point the closure restricted to the driven creases is singular
        det_end = np.linalg.det(closure_jacobian(s, degree4_fold_angles(s, lo, branch=b))[:, 1:])
        det_mid = np.linalg.det(closure_jacobian(s, a[last // 2])[:, 1:])
        assert abs(det_end) < 1e-3 * abs(det_mid)


def test_solve_closure_and_errors():
    s = np.radians([80, 100, 100, 80])
    with pytest.raises(KinematicsError, match="not developable"):
        degree4_fold_angles(np.radians([80, 100, 100, 70]), 0.3, branch=0)
    with pytest.raises(KinematicsError, match="branch"):
        degree4_fold_angles(s, 0.3)
    with pytest.raises(KinematicsError, match="not 0 or 1"):
        degree4_fold_angles(s, 0.3, branch=4)
    with pytest.raises(KinematicsError, match=r"\(-2 pi, 2 pi\]"):
        degree4_fold_angles(s, 7.0, branch=0)
    with pytest.raises(KinematicsError, match="sector angle 2"):
        closure_product([1.0, 2.0, -1.0], [0, 0, 0])
    with pytest.raises(KinematicsError, match="did not converge"):
        solve_closure(np.radians([90, 90, 90, 90]), [0.3, 0.0, 0.0, 0.0], fixed=[0, 2])


def test_configuration_space_dimensions():
    rigid = vertex_configuration_space(np.radians([100, 120, 140]), samples=3)
    assert rigid.dimension == 0 and rigid.samples.shape == (0, 3)
    for n in (4, 5, 6):
        rng = np.random.default_rng(100 + n)
        s = _random_developable(rng, n, lo=0.2)
        cs = vertex_configuration_space(s, samples=6, step=0.15, seed=n)
        assert cs.rank == 2 and cs.dimension == n - 3
        assert cs.samples.shape == (6, n)
        assert cs.residuals.max() < 1e-12
        assert closure_residual(s, cs.samples).max() < 1e-12
    # a non-developable (cone) vertex at a folded, closed configuration
    s = np.radians([80, 80, 80, 80, 80])
    guess = solve_closure(s, np.full(5, 0.9))
    cs = vertex_configuration_space(s, guess, samples=4)
    assert cs.rank == 3 and cs.dimension == 2 and cs.residuals.max() < 1e-12


def test_inputs_not_mutated():
    s = np.radians([80, 100, 100, 80])
    t = np.array([0.2, 0.4])
    keep_s, keep_t = s.copy(), t.copy()
    degree4_fold_angles(s, t, branch=1)
    np.testing.assert_array_equal(s, keep_s)
    np.testing.assert_array_equal(t, keep_t)


def test_library_degree4_vertex_folds_with_our_closure():
    from origami.pattern import library

    sectors = (70.0, 95.0, 110.0, 85.0)
    cp = library.degree4_vertex(sectors)
    s = np.radians(sectors)
    th = np.zeros(cp.num_edges)
    th[:4] = degree4_fold_angles(s, 1.0, branch=0)
    x, spread = positions_from_fold_angles(cp, th, return_residual=True)
    assert spread < 1e-12
    np.testing.assert_allclose(fold_angles_from_positions(cp, x)[:4], th[:4], atol=1e-10)


def test_minority_creases_bound_the_sector_smallest_against_its_opposite():
    # found numerically here: the two branches' minority creases bound the sector k that
    # minimises s_k - s_{k+2}; for flat-foldable vertices (s_{k+2} = pi - s_k) that is the
    # smallest sector (big-little-big)
    rng = np.random.default_rng(RNG_SEED + 2)
    for i in range(200):
        s = _random_flat_foldable(rng) if i % 2 else _random_developable(rng, lo=0.1)
        k = int(np.argmin([s[j] - s[(j + 2) % 4] for j in range(4)]))
        assert {b.minority for b in degree4_branches(s)} == {k, (k + 1) % 4}
        if i % 2:
            assert k == int(np.argmin(s))


def _mp_closure_newton(sectors_deg, t, guess, digits=45):
    """Independent reference: Newton on the closure product in 45-digit arithmetic.

    The product R(t0,x) R(s3,z) R(t3,x) R(s2,z) R(t2,x) R(s1,z) R(t1,x) R(s0,z) (the
    review's closure) must be the identity; its antisymmetric part gives three equations in
    the three fold angles other than the driving one.  High precision resolves the O(t^2)
    out-of-plane part that double precision cannot see at t = 1e-12.
    """
    import mpmath as mp

    mp.mp.dps = digits
    s = [mp.radians(mp.mpf(a)) for a in sectors_deg]

    def rx(a):
        c, sn = mp.cos(a), mp.sin(a)
        return mp.matrix([[1, 0, 0], [0, c, -sn], [0, sn, c]])

    def rz(a):
        c, sn = mp.cos(a), mp.sin(a)
        return mp.matrix([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])

    def resid(th):
        p = rx(th[0]) * rz(s[3]) * rx(th[3]) * rz(s[2]) * rx(th[2]) * rz(s[1]) * rx(th[1]) \
            * rz(s[0])
        return mp.matrix([p[2, 1] - p[1, 2], p[0, 2] - p[2, 0], p[1, 0] - p[0, 1]])

    th = [mp.mpf(t)] + [mp.mpf(float(g)) for g in guess[1:]]
    h = mp.mpf(10) ** (-digits // 2)
    for _ in range(40):
        r = resid(th)
        jac = mp.matrix(3, 3)
        for k in range(3):
            tp = list(th)
            tp[k + 1] += h
            col = (resid(tp) - r) / h
            for i in range(3):
                jac[i, k] = col[i]
        step = mp.lu_solve(jac, -r)
        for k in range(3):
            th[k + 1] += step[k]
        if mp.norm(step) < mp.mpf(10) ** (-digits + 15) * abs(th[0]):
            break
    return np.array([float(v) for v in th])


@pytest.mark.parametrize("sectors", [[75, 95, 110, 80], [60, 100, 130, 70], [70, 100, 115, 75]])
def test_degree4_fold_angles_accurate_near_flat(sectors):
    """Non-flat-foldable vertices: relative accuracy 1e-9 from 1e-2 down to 1e-12 rad.

    Reference: Newton in 45-digit arithmetic started from the first-order tangent (issue 12:
    the closed form had lost the branch at 1e-8, ratios [1, 1.90, 1.90, 2.20] instead of
    [1, -0.0888, 1.0081, 0.0906] for the first vertex).
    """
    s = np.radians(sectors)
    assert not is_flat_foldable(s)
    for br in degree4_branches(s):
        for t in (1e-2, 1e-5, 1e-8, 1e-10, 1e-12, -1e-7):
            got = degree4_fold_angles(s, t, branch=br.label)
            ref = _mp_closure_newton(sectors, t, t * br.tangent / br.tangent[0])
            np.testing.assert_allclose(got, ref, rtol=1e-9, atol=0)
    got = degree4_fold_angles(np.radians([75, 95, 110, 80]), 1e-8, branch=1) / 1e-8
    np.testing.assert_allclose(got, [1, -0.0888496, 1.0080512, 0.0906006], atol=1e-6)
