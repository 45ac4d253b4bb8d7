"""The bar-and-hinge model's exact plane-stress membrane (``in_plane="cst"``) against
independent references: finite differences of its own energy, the deformation-gradient
form of the Green-Lagrange plane-stress energy (analysis/kresling_membrane.py, through
``origami.sim.fields.membrane_strain``), and hand derivations (uniaxial strip, patch test).

Hand derivation of the strip (Saint Venant-Kirchhoff plane stress, free long edges): a
uniform state with stretches ``l1`` (along x) and ``l2`` has Green strains
``E11 = (l1^2 - 1)/2``, ``E22 = (l2^2 - 1)/2`` and second Piola-Kirchhoff stresses
``S11 = E/(1-nu^2) (E11 + nu E22)``, ``S22 = E/(1-nu^2) (E22 + nu E11)``.  Free edges give
``S22 = 0``, so ``E22 = -nu E11`` and ``S11 = E E11``; the nominal (first Piola-Kirchhoff)
stress is ``l1 S11`` and the end force ``F = E t w l1 (l1^2 - 1) / 2`` (``E t w eps`` to first
order), the lateral stretch ``l2 = sqrt(1 - nu (l1^2 - 1))`` (``1 - nu eps``).  The uniform
state is in the span of linear triangles, so a mesh reproduces it exactly.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from origami.barhinge import barhinge_model, solve_displacement
from origami.barhinge.membrane import cst_matrices, cst_terms

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from analysis.kresling_membrane import plane_stress_energy  # noqa: E402

E, T = 2.0e3, 1e-2


def _strip(length, width, nx, ny, jitter=0.0, seed=0):
    """A structured strip of triangles (alternating diagonals), interior nodes jittered."""
    xs, ys = np.linspace(0, length, nx + 1), np.linspace(0, width, ny + 1)
    X, Y = np.meshgrid(xs, ys)
    x = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    rng = np.random.default_rng(seed)
    inner = ((x[:, 0] > 0) & (x[:, 0] < length) & (x[:, 1] > 0) & (x[:, 1] < width))
    x[inner, :2] += jitter * rng.uniform(-1, 1, (int(inner.sum()), 2)) * min(
        length / nx, width / ny)

    def vid(i, j):
        return j * (nx + 1) + i

    faces = []
    for j in range(ny):
        for i in range(nx):
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            faces += ([[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]])
    return x, np.array(faces)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cst_gradient_and_hessian_match_finite_differences(seed):
    rng = np.random.default_rng(seed)
    x0 = rng.normal(size=(3, 3))
    tri = np.array([[0, 1, 2]])
    Q = cst_matrices(x0, tri, E, T, 0.3)
    rest = np.array([[np.sum((x0[j] - x0[i]) ** 2) for i, j in ((0, 1), (1, 2), (2, 0))]])
    x = x0 + 0.2 * rng.normal(size=(3, 3))
    e, g, H = cst_terms(x, tri, Q, rest)
    h = 1e-6
    for i in range(9):
        xp, xm = x.ravel().copy(), x.ravel().copy()
        xp[i] += h
        xm[i] -= h
        ep, gp, _ = cst_terms(xp.reshape(3, 3), tri, Q, rest, hessian=False)
        em, gm, _ = cst_terms(xm.reshape(3, 3), tri, Q, rest, hessian=False)
        np.testing.assert_allclose((ep - em)[0] / (2 * h), g[0, i], rtol=1e-6,
                                   atol=1e-8 * np.abs(g).max())
        np.testing.assert_allclose((gp - gm)[0] / (2 * h), H[0, i], rtol=1e-5,
                                   atol=1e-7 * np.abs(H).max())
    np.testing.assert_allclose(H[0], H[0].T, atol=1e-12 * np.abs(H).max())


@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45])
def test_cst_energy_equals_the_deformation_gradient_form(nu):
    """Edge form (this model) vs F-based Green-Lagrange strain (analysis script): the same
    energy, on an irregular mesh under a large non-uniform deformation plus a rotation."""
    x0, faces = _strip(2.0, 1.0, 4, 3, jitter=0.3, seed=4)
    m = barhinge_model(x0, faces, young=E, thickness=T, poisson=nu, in_plane="cst")
    rng = np.random.default_rng(5)
    rot, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # a rotation (or reflection) of space
    x = (x0 + 0.1 * rng.normal(size=x0.shape)) @ rot.T + [3.0, -1.0, 2.0]
    want = plane_stress_energy(x0, x, faces, E, T, nu)
    got = m.energies(x)["membrane"]
    np.testing.assert_allclose(got, want, rtol=1e-11)
    assert m.energies(x)["bars"] == 0.0 and len(m.bars) == 0


@pytest.mark.parametrize("stretch", [1.001, 1.2])
@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_uniaxial_strip_force_and_contraction_match_the_hand_derivation(stretch, nu):
    L, w = 2.0, 0.5
    x0, faces = _strip(L, w, 8, 3, jitter=0.25, seed=1)
    m = barhinge_model(x0, faces, young=E, thickness=T, poisson=nu, in_plane="cst")
    left = np.flatnonzero(np.isclose(x0[:, 0], 0.0))
    right = np.flatnonzero(np.isclose(x0[:, 0], L))
    corner = int(left[np.argmin(x0[left, 1])])
    fixed = np.r_[3 * left, 3 * corner + 1, 3 * np.arange(len(x0)) + 2]
    u = (stretch - 1.0) * L
    p = solve_displacement(m, fixed, 3 * right, 1.0, np.linspace(0, u, 4))
    force = E * T * w * stretch * (stretch**2 - 1) / 2
    np.testing.assert_allclose(p.force[-1], force, rtol=1e-9)
    xe = p.positions[-1]
    lat = np.sqrt(1 - nu * (stretch**2 - 1))
    np.testing.assert_allclose(xe[:, 1] - xe[corner, 1], lat * (x0[:, 1] - x0[corner, 1]),
                               rtol=0, atol=1e-10 * w)
    np.testing.assert_allclose(xe[:, 0], stretch * x0[:, 0], rtol=0, atol=1e-10 * L)
    if stretch < 1.01:  # the small-strain law F = E t w eps, -nu eps
        eps = stretch - 1
        np.testing.assert_allclose(p.force[-1], E * T * w * eps, rtol=2 * eps)
        np.testing.assert_allclose(lat - 1, -nu * eps, rtol=2 * eps, atol=1e-15)


def test_patch_test_affine_boundary_gives_an_affine_interior_and_the_exact_energy():
    """Boundary nodes on a large affine map (stretch, shear, rotation out of the plane): the
    free interior nodes settle on the same map and the energy is A t e'Ce/2 of its strain."""
    nu = 0.25
    x0, faces = _strip(1.0, 1.0, 4, 4, jitter=0.35, seed=2)
    m = barhinge_model(x0, faces, young=E, thickness=T, poisson=nu, in_plane="cst")
    F2 = np.array([[1.15, 0.2], [-0.05, 0.9]])
    q, _ = np.linalg.qr(np.array([[1.0, 0.3, 0.2], [0.1, 1.0, -0.4], [0.3, 0.2, 1.0]]))
    F = q[:, :2] @ F2  # 3 x 2: the affine map of the plane into space
    target = x0[:, :2] @ F.T + [0.5, 0.2, -0.3]
    bnd = np.flatnonzero(np.isclose(x0[:, 0], 0) | np.isclose(x0[:, 0], 1)
                         | np.isclose(x0[:, 1], 0) | np.isclose(x0[:, 1], 1))
    inner = np.setdiff1d(np.arange(len(x0)), bnd)
    start = target.copy()
    start[inner] += 0.03 * np.random.default_rng(3).normal(size=(len(inner), 3))
    driven = (3 * bnd[:, None] + np.arange(3)).ravel()
    direction = (target - start).reshape(-1)[driven]  # zero: boundary starts on target
    p = solve_displacement(m, [], driven, direction, [0.0], x0=start)
    np.testing.assert_allclose(p.positions[-1][inner], target[inner], atol=1e-10)
    Eg = 0.5 * (F.T @ F - np.eye(2))
    e = np.array([Eg[0, 0], Eg[1, 1], 2 * Eg[0, 1]])
    C = E / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    np.testing.assert_allclose(p.energy[-1], 0.5 * 1.0 * T * e @ C @ e, rtol=1e-10)


def test_equilateral_lattice_at_one_third_has_the_same_tangent_as_the_bars():
    """The classical triangular-lattice result: at nu = 1/3 the bars match the plane-stress
    triangle exactly, so both in-plane laws have the same stiffness at rest."""
    xs = []
    for j in range(3):
        for i in range(4):
            xs.append([i + 0.5 * (j % 2), j * np.sqrt(3) / 2, 0.0])
    x = np.array(xs)

    def vid(i, j):
        return 4 * j + i

    faces = []
    for j in range(2):
        for i in range(3):
            if j % 2 == 0:
                faces += [[vid(i, j), vid(i + 1, j), vid(i, j + 1)],
                          [vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)]]
            else:
                faces += [[vid(i, j), vid(i + 1, j), vid(i + 1, j + 1)],
                          [vid(i, j), vid(i + 1, j + 1), vid(i, j + 1)]]
    bars = barhinge_model(x, faces, young=E, thickness=T, poisson=1 / 3)
    cst = barhinge_model(x, faces, young=E, thickness=T, poisson=1 / 3, in_plane="cst")
    assert bars.bar_residual < 1e-12
    Kb, Kc = bars.tangent(x).toarray(), cst.tangent(x).toarray()
    np.testing.assert_allclose(Kc, Kb, atol=1e-9 * np.abs(Kb).max())


def test_in_plane_law_is_checked():
    from origami.barhinge import BarHingeError

    with pytest.raises(BarHingeError, match="in_plane"):
        barhinge_model([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], young=1.0,
                       thickness=1.0, in_plane="shells")
