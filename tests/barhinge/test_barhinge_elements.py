"""Certificates of the bar-and-hinge elements and assembly: exact derivatives against finite
differences, rigid-motion invariance, the bar law's exact case, the moment laws."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from origami.barhinge.elements import bar_terms, dihedral_angles, dihedral_terms
from origami.barhinge.laws import fold_moment, triangle_bar_stiffness
from origami.barhinge.model import BarHingeError, barhinge_model, model_from_pattern
from origami.barhinge.solve import solve_displacement
from origami.kinematics.miura import miura_pattern, miura_positions
from origami.pattern.geometry import fold_angles

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_dihedral_gradient_and_hessian_match_finite_differences(seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(4, 3))
    h = np.array([[0, 1, 2, 3]])
    rho, g, H = dihedral_terms(x, h)
    eps = 1e-6
    for i in range(12):
        xp, xm = x.ravel().copy(), x.ravel().copy()
        xp[i] += eps
        xm[i] -= eps
        rp, gp, _ = dihedral_terms(xp.reshape(4, 3), h, hessian=False)
        rm, gm, _ = dihedral_terms(xm.reshape(4, 3), h, hessian=False)
        np.testing.assert_allclose((rp - rm)[0] / (2 * eps), g[0, i], atol=1e-7)
        np.testing.assert_allclose((gp - gm)[0] / (2 * eps), H[0, i], atol=1e-6)
    np.testing.assert_allclose(H[0], H[0].T, atol=1e-12)


def test_dihedral_angle_is_the_package_fold_angle():
    rng = np.random.default_rng(5)
    x = miura_positions(2, 2, 1.0, 1.3, np.radians(55), np.radians(40))
    x = x + 0.05 * rng.normal(size=x.shape)
    cp = miura_pattern(2, 2, 1.0, 1.3, np.radians(55))
    m = model_from_pattern(cp, x, young=1e6, thickness=1e-3, fold_stiffness=1.0)
    ours = dihedral_angles(x, m.hinges)
    edges = m.hinges[:, :2]
    theirs = fold_angles(x, m.triangles, edges)
    np.testing.assert_allclose(ours, theirs, atol=1e-12)


def test_bar_hessian_matches_finite_differences():
    rng = np.random.default_rng(7)
    x = rng.normal(size=(2, 3))
    args = (np.array([[0, 1]]), np.array([3.5]), np.array([0.4]))
    _, g, H = bar_terms(x, *args)
    eps = 1e-6
    for i in range(6):
        xp, xm = x.ravel().copy(), x.ravel().copy()
        xp[i] += eps
        xm[i] -= eps
        ep, gp, _ = bar_terms(xp.reshape(2, 3), *args)
        em, gm, _ = bar_terms(xm.reshape(2, 3), *args)
        np.testing.assert_allclose((ep - em)[0] / (2 * eps), g[0, i], rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose((gp - gm)[0] / (2 * eps), H[0, i], rtol=1e-6, atol=1e-7)


def _folded_miura(law="linear"):
    al, th = np.radians(60), np.radians(35)
    cp = miura_pattern(2, 2, 1.0, 1.0, al)
    x = miura_positions(2, 2, 1.0, 1.0, al, th)
    return model_from_pattern(cp, x, young=1e5, thickness=1e-3, poisson=0.3,
                              fold_stiffness=0.2, law=law, limit=np.radians(100)), x


@pytest.mark.parametrize("law", ["linear", "cosine", "enhanced"])
def test_tangent_is_the_derivative_of_the_internal_force(law):
    m, x = _folded_miura(law)
    rng = np.random.default_rng(11)
    xx = x + 0.02 * rng.normal(size=x.shape)
    _, f, K = m.evaluate(xx)
    for seed in range(3):
        d = np.random.default_rng(seed).normal(size=f.shape)
        eps = 1e-6
        fp = m.internal_force(xx + eps * d.reshape(-1, 3))
        fm = m.internal_force(xx - eps * d.reshape(-1, 3))
        np.testing.assert_allclose((fp - fm) / (2 * eps), K @ d, atol=1e-6 * np.abs(K @ d).max())
        ep = m.energy(xx + eps * d.reshape(-1, 3))
        em = m.energy(xx - eps * d.reshape(-1, 3))
        np.testing.assert_allclose((ep - em) / (2 * eps), f @ d, rtol=1e-7)
    assert abs(K - K.T).max() <= 1e-9 * abs(K).max()


def _rigid_modes(x):
    c = x - x.mean(axis=0)
    modes = []
    for i in range(3):
        t = np.zeros_like(x)
        t[:, i] = 1.0
        modes.append(t.ravel())
    for axis in np.eye(3):
        modes.append(np.cross(axis, c).ravel())
    return np.array(modes)


def test_six_rigid_motions_give_zero_force_and_stiffness():
    m, x = _folded_miura()
    _, f0, K0 = m.evaluate(x)
    assert np.abs(f0).max() < 1e-12
    R = _rigid_modes(x)
    scale = abs(K0).max() * np.abs(R).max()
    assert np.abs(K0 @ R.T).max() <= 1e-10 * scale  # stress-free: K v = 0 for the six
    rng = np.random.default_rng(3)
    xx = x + 0.03 * rng.normal(size=x.shape)  # a stressed state: work of f on them is 0
    _, f, _ = m.evaluate(xx)
    Rx = _rigid_modes(xx)
    assert np.abs(Rx @ f).max() <= 1e-10 * np.abs(f).max() * np.abs(Rx).max() * len(f)
    # a finite rotation + translation leaves the energy unchanged
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    np.testing.assert_allclose(m.energy(xx @ q.T + [0.3, -1.0, 2.0]), m.energy(xx), rtol=1e-10)


def test_bar_law_is_exact_for_equilateral_triangles_at_nu_one_third():
    p = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    k, res = triangle_bar_stiffness(p * 2.0, 3.0, 0.1, 1 / 3)
    np.testing.assert_allclose(k, 3.0 * 0.1 * np.sqrt(3) / 4 * 4 / 4, rtol=1e-12)
    assert res < 1e-12
    _, res_skew = triangle_bar_stiffness(np.array([[0, 0], [1, 0], [0.2, 0.3]]), 1.0, 1.0, 0.3)
    assert res_skew > 1e-3  # a skew triangle cannot be matched exactly: reported, not hidden


def _lattice(nx, ny):
    """Equilateral triangular lattice, rows offset by half a spacing."""
    pts = [(i + 0.5 * (j % 2), j * np.sqrt(3) / 2) for j in range(ny) for i in range(nx)]
    faces = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a, b = j * nx + i, j * nx + i + 1
            c, d = (j + 1) * nx + i, (j + 1) * nx + i + 1
            if j % 2 == 0:
                faces += [[a, b, c], [b, d, c]]
            else:
                faces += [[a, b, d], [a, d, c]]
    return np.array(pts), faces


def test_triangular_lattice_has_the_plate_stiffness_at_nu_one_third():
    """Equilateral lattice under uniform strains: the bars store exactly the plane-stress
    energy t A eps' C eps / 2 of the plate (E, nu = 1/3), for stretch, biaxial and shear
    strains, and interior nodes are in equilibrium (uniform lattice, affine state)."""
    x, faces = _lattice(7, 5)
    E, t, nu, eps = 2.0e3, 1e-3, 1 / 3, 1e-7
    m = barhinge_model(x, faces, young=E, thickness=t, poisson=nu)
    X = m.nodes
    area = sum(0.5 * np.linalg.norm(np.cross(X[f[1]] - X[f[0]], X[f[2]] - X[f[0]]))
               for f in faces)
    C = E / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    interior = np.flatnonzero(np.bincount(m.bars.ravel(), minlength=len(X)) == 6)
    assert len(interior) > 5
    for exx, eyy, gxy in ((1, -nu, 0), (1, 0, 0), (1, 1, 0), (0, 0, 1), (0.3, -0.7, 0.5)):
        v = eps * np.array([exx, eyy, gxy])
        F = np.array([[1 + v[0], v[2] / 2, 0], [v[2] / 2, 1 + v[1], 0], [0, 0, 1]])
        y = X @ F.T
        f = m.internal_force(y).reshape(-1, 3)
        assert np.abs(f[interior]).max() <= 1e-6 * np.abs(f).max()
        np.testing.assert_allclose(m.energy(y), 0.5 * t * area * v @ C @ v, rtol=1e-5)


def test_moment_laws_are_consistent():
    rho = np.linspace(-2.9, 2.9, 201)
    rest = np.full_like(rho, 0.4)
    k = np.full_like(rho, 1.7)
    e, mo, s = fold_moment(rho, rest, k, law="enhanced", limit=np.radians(120))
    h = 1e-6
    ep, mp, _ = fold_moment(rho + h, rest, k, law="enhanced", limit=np.radians(120))
    em, mm, _ = fold_moment(rho - h, rest, k, law="enhanced", limit=np.radians(120))
    np.testing.assert_allclose((ep - em) / (2 * h), mo, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose((mp - mm) / (2 * h), s, rtol=1e-6, atol=1e-8)
    inside = np.abs(rho) <= np.radians(120)
    np.testing.assert_allclose(mo[inside], 1.7 * (rho[inside] - 0.4), rtol=1e-12)
    assert (s[~inside] > 1.7).all()
    e_pi, _, _ = fold_moment(np.array([np.pi]), np.array([0.0]), np.array([1.0]), law="enhanced")
    e, mo, s = fold_moment(rho, rest, k, law="cosine")
    np.testing.assert_allclose(mo, 1.7 * np.sin(rho - 0.4), rtol=1e-12)
    np.testing.assert_allclose(e, 1.7 * (1 - np.cos(rho - 0.4)), rtol=1e-12)
    assert np.isinf(e_pi[0])


def test_bad_input_names_the_element():
    with pytest.raises(BarHingeError, match="vertex 1"):
        barhinge_model([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [[0, 1, 2]], young=1.0,
                       thickness=1.0)
    with pytest.raises(BarHingeError, match="triangle 0"):
        barhinge_model([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]], young=1.0,
                       thickness=1.0)
    with pytest.raises(BarHingeError, match="singular"):
        m = barhinge_model([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], young=1.0,
                           thickness=1.0)
        solve_displacement(m, [], [0], 1.0, [0.0, 0.1])


def test_barhinge_imports_without_mujoco():
    code = ("import sys, numpy as np\n"
            "import origami.barhinge as bh\n"
            "from origami.barhinge.reference import kresling_vertices\n"
            "x, f = kresling_vertices(6, 1.0, 1.5, 1.7)\n"
            "m = bh.barhinge_model(x, f, young=1e3, thickness=1e-2, fold_stiffness=1e-3)\n"
            "assert m.energy(m.nodes) == 0.0\n"
            "bad = sorted(k for k in sys.modules if k == 'mujoco' or k.startswith('mujoco.'))\n"
            "print('MUJOCO' if bad else 'CLEAN', bad)\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("CLEAN"), proc.stdout
