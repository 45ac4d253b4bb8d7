"""Plate bending of the flex (origami.sim.plate_bending) against the hand derivation.

The derivation (docs/science.md, "Plate bending of the flex"): a flat hinge's energy is
``k (s . w)^2 / 2`` with ``s`` the affine-annihilating stencil vector; for ``w = x'Kx/2`` it
is ``s . w = M : K / 2``; the relaxed sheet attains the lower bound
``(sum (L^2/k) r r' / A)^-1``, a ``nu = -1/3`` plate wherever it is isotropic.
"""

from __future__ import annotations

import math
import warnings

import mujoco
import numpy as np
import pytest

from origami.pattern.geometry import edge_triangle_pairs
from origami.sim.bending import cotangent_weights, flat_bending_block, hinge_stiffness
from origami.sim.plate_bending import (
    MESH_POISSON,
    PlateBendingWarning,
    bending_form,
    curvature_moments,
    effective_bending_form,
    elastic_sheet_rigidity_factor,
    hinge_bound_form,
    hinge_deflection,
    hinge_vectors,
    plate_bending_error,
    plate_form,
    plate_rigidity_factor,
)


def _lattice(kind: str, n: int):
    """Flat lattice meshes: vertices (V, 2), triangles, interior stencils [a, b, c, d]."""
    vid, verts = {}, []

    def add(key, p):
        vid[key] = len(verts)
        verts.append(p)

    for j in range(n + 1):
        for i in range(n + 1):
            add((i, j), [i + 0.5 * j, j * math.sqrt(3) / 2] if kind == "equilateral"
                else [float(i), float(j)])
    tris = []
    for j in range(n):
        for i in range(n):
            a, b, c, d = vid[i, j], vid[i + 1, j], vid[i + 1, j + 1], vid[i, j + 1]
            if kind == "equilateral":
                tris += [[a, b, d], [b, c, d]]
            elif kind == "uniform" or (i + j) % 2 == 0:
                tris += [[a, b, c], [a, c, d]]
            else:
                tris += [[a, b, d], [b, c, d]]
    x = np.array(verts)
    t = np.array(tris)
    e = np.array(sorted({tuple(sorted((f[k], f[(k + 1) % 3]))) for f in t for k in range(3)}))
    pr = edge_triangle_pairs(t, e)
    inner = (pr >= 0).all(axis=1)
    e, pr = e[inner], pr[inner]
    flap = [(tp * ((tp != e[:, :1]) & (tp != e[:, 1:]))).sum(axis=1)
            for tp in (t[pr[:, 0]], t[pr[:, 1]])]
    return x, t, np.column_stack([e, flap[0], flap[1]]), pr


def _areas(x, t):
    e1, e2 = x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]
    return 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])


def test_hinge_vector_is_mujocos_cotangent_vector_and_the_fold_angle():
    """s annihilates 1, x, y; MuJoCo's cotangent vector is -L s; s . w is the linearised
    fold angle of the lifted stencil (finite lift against the exact dihedral)."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = np.array([[0.0, 0.0], [1.0, 0.0], [rng.uniform(-0.5, 1.5), rng.uniform(0.2, 1)],
                      [rng.uniform(-0.5, 1.5), -rng.uniform(0.2, 1)]])
        rot = rng.uniform(0, 2 * np.pi)
        q = np.array([[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])
        y = x @ q.T * 0.1 + rng.normal(size=2)
        s = hinge_vectors(y[None])[0]
        np.testing.assert_allclose(s @ np.column_stack([np.ones(4), y]), 0, atol=1e-9)
        c = cotangent_weights(np.column_stack([y, np.zeros(4)]), [0, 1, 2, 3])
        np.testing.assert_allclose(c, -0.1 * s, rtol=1e-9)
        # the fold angle of a small lift w: both faces' slopes across the edge
        w = rng.normal(size=4) * 1e-6
        p3 = np.column_stack([y, w])
        n1 = np.cross(p3[1] - p3[0], p3[2] - p3[0])
        n2 = np.cross(p3[3] - p3[0], p3[1] - p3[0])
        ang = math.atan2(np.dot(np.cross(n1, n2), p3[1] - p3[0]) / 0.1, np.dot(n1, n2))
        assert s @ w == pytest.approx(-ang, rel=1e-4)


def test_curvature_moment_closed_form_in_the_edge_frame():
    """M = [[p(p-L)/h + q(q-L)/k, p - q], [p - q, h + k]], tr M = L (cot c + cot d), and
    s . w = M : K / 2 for a quadratic w."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        length, p, q = rng.uniform(0.5, 2), rng.uniform(-1, 2), rng.uniform(-1, 2)
        h, k = rng.uniform(0.2, 1.5), rng.uniform(0.2, 1.5)
        x = np.array([[0, 0], [length, 0], [p, h], [q, -k]], dtype=float)
        m = curvature_moments(x[None])[0]
        want = np.array([[p * (p - length) / h + q * (q - length) / k, p - q], [p - q, h + k]])
        np.testing.assert_allclose(m, want, rtol=1e-12, atol=1e-12)
        kap = rng.normal(size=(2, 2))
        kap = kap + kap.T
        w = 0.5 * np.einsum("ni,ij,nj->n", x, kap, x)
        assert hinge_vectors(x[None])[0] @ w == pytest.approx(0.5 * np.sum(m * kap), rel=1e-10)

        def cot(a, b, c):
            u, v = b - a, c - a
            return (u @ v) / abs(u[0] * v[1] - u[1] * v[0])

        tr = length * (cot(x[2], x[0], x[1]) + cot(x[3], x[0], x[1]))
        assert np.trace(m) == pytest.approx(tr, rel=1e-10)


def test_mujoco_flat_hinge_stiffness_is_d_l2_over_areas():
    """MuJoCo 4.1.0 compiles a flat flex edge to k = D |e|^2 / (A1 + A2), D = E t^3 /
    (12 (1 - nu^2)) (the coefficient the analysis scales)."""
    x = np.array([[0, 0, 0], [1, 0, 0], [0.5, 0.8, 0], [0.3, -0.6, 0.0]]) * 0.1
    spec = mujoco.MjSpec()
    for i, p in enumerate(x):
        b = spec.worldbody.add_body(name=f"v{i}", pos=p.tolist(), mass=1e-3, ipos=[0, 0, 0],
                                    inertia=[1e-9] * 3)
        b.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
    young, nu, t = 1e9, 0.3, 1e-3
    spec.add_flex(name="F", dim=2, radius=1e-3, vertbody=[f"v{i}" for i in range(4)],
                  vert=[0.0] * 12, elem=[0, 1, 2, 1, 0, 3], young=young, poisson=nu,
                  thickness=t, elastic2d=1)
    m = spec.compile()
    j = int(np.flatnonzero(m.flex_edgeflap[:, 1] >= 0)[0])
    st = [*map(int, m.flex_edge[j]), *map(int, m.flex_edgeflap[j])]
    k = hinge_stiffness(x[st][None], m.flex_bending[17 * j: 17 * j + 17][None])[0]
    area = 0.5 * (0.1 * 0.08 + 0.1 * 0.06)
    d_plate = young * t**3 / (12 * (1 - nu**2))
    assert k == pytest.approx(d_plate * 0.01 / area, rel=1e-9)
    np.testing.assert_allclose(m.flex_bending[17 * j: 17 * j + 16],
                               flat_bending_block(x[st], k)[:16], rtol=1e-9)


def test_equilateral_lattice_is_the_minus_one_third_plate():
    """Affine field, relaxed field and lower bound agree: MuJoCo's k gives D, nu = -1/3."""
    x, t, st, pr = _lattice("equilateral", 12)
    area = _areas(x, t)
    k = np.sum((x[st[:, 1]] - x[st[:, 0]]) ** 2, axis=1) / area[pr].sum(axis=1)
    want = plate_form(1.0, -1 / 3)
    np.testing.assert_allclose(effective_bending_form(x, t, st, k, margin=2.01), want,
                               atol=1e-9)
    # the affine form of one cell: its three edge classes over the cell's area sqrt3/2
    v = 6 * 13 + 6
    key = {tuple(sorted(p)): i for i, p in enumerate(st[:, :2].tolist())}
    cell = [key[(v, v + 1)], key[(v, v + 13)], key[(v + 1, v + 13)]]
    q = bending_form(curvature_moments(x[st[cell]]), k[cell]) / (math.sqrt(3) / 2)
    np.testing.assert_allclose(q, want, atol=1e-9)
    np.testing.assert_allclose(hinge_bound_form(x, st[cell], k[cell], math.sqrt(3) / 2),
                               want, atol=1e-9)


def _supercell_relaxed_form(x, st, k, n):
    """The 2 x 2-cell periodic form of the alternating mesh, the odd sublattice offset by a
    uniform ``delta`` that minimises the energy (a periodic fluctuation of this lattice)."""
    vid = lambda i, j: j * (n + 1) + i  # noqa: E731
    key = {tuple(sorted(p)): e for e, p in enumerate(st[:, :2].tolist())}
    cells = [(n // 2 + a, n // 2 + b) for a in (0, 1) for b in (0, 1)]
    edges = []
    for i, j in cells:
        edges += [key[(vid(i, j), vid(i + 1, j))], key[(vid(i, j), vid(i, j + 1))]]
        edges.append(key[tuple(sorted((vid(i, j), vid(i + 1, j + 1))))] if (i + j) % 2 == 0
                     else key[tuple(sorted((vid(i + 1, j), vid(i, j + 1))))])
    edges = np.array(edges)
    g = curvature_moments(x[st[edges]])
    g = np.column_stack([g[:, 0, 0] / 2, g[:, 1, 1] / 2, g[:, 0, 1]])  # theta = g . kappa
    odd = (np.round(x[:, 0] + x[:, 1]).astype(int) % 2 == 1)
    b = (hinge_vectors(x[st[edges]]) * odd[st[edges]]).sum(axis=1)  # d theta / d delta
    kk = k[edges]
    q_aff = np.einsum("n,ni,nj->ij", kk, g, g)
    c = np.einsum("n,ni,n->i", kk, g, b)
    return (q_aff - np.outer(c, c) / np.sum(kk * b * b)) / 4, q_aff / 4


def test_alternating_square_mesh_relaxes_to_the_bound():
    """Square cells, alternating diagonals, axis edges c, diagonals c_d: the affine form
    has no K_xx K_yy coupling (nu = 0), but the sublattice of degree-4 vertices relaxes.
    By hand (a uniform sublattice offset delta: axis angles K - 2 delta, diagonal angles
    +-sqrt2 K_xy + 2 sqrt2 delta): Q_xx = c - c^2 / (2 (c + c_d)), Q_xy = -c^2 / (2 (c +
    c_d)), Q_twist = 2 c_d; isotropic only at c = c_d, and then nu = -1/3.  The finite
    patch with held boundary (effective_bending_form) approaches it from above."""
    n = 24
    x, t, st, pr = _lattice("alternating", n)
    diag = np.abs(np.sum((x[st[:, 1]] - x[st[:, 0]]) ** 2, axis=1) - 2) < 1e-9
    for c, cd in [(1.0, 1.0), (1.0, 2.0), (2.0, 0.5)]:
        k = np.where(diag, cd, c)
        q, q_aff = _supercell_relaxed_form(x, st, k, n)
        want = np.array([[c - c**2 / (2 * (c + cd)), -c**2 / (2 * (c + cd)), 0],
                         [-c**2 / (2 * (c + cd)), c - c**2 / (2 * (c + cd)), 0],
                         [0, 0, 2 * cd]])
        np.testing.assert_allclose(q, want, atol=1e-9)
        np.testing.assert_allclose(q_aff, np.diag([c, c, 2 * cd]), atol=1e-9)  # nu = 0
    k = np.ones(len(st))
    q, _ = _supercell_relaxed_form(x, st, k, n)
    assert q[0, 1] / q[0, 0] == pytest.approx(MESH_POISSON, abs=1e-12)
    np.testing.assert_allclose(q, plate_form(0.75, MESH_POISSON), atol=1e-12)
    small = _lattice("alternating", 12)
    e12 = effective_bending_form(small[0], small[1], small[2], np.ones(len(small[2])),
                                 margin=2.01)
    e24 = effective_bending_form(x, t, st, k, margin=2.01, count_margin=8.01)
    assert q[0, 0] < e24[0, 0] < e12[0, 0] < 1.0
    assert e24[0, 0] - q[0, 0] < 0.5 * (e12[0, 0] - q[0, 0])
    np.testing.assert_allclose(e24[2, 2], 2.0, atol=1e-9)  # the twist does not relax


def test_uniform_diagonal_square_mesh_is_not_isotropic():
    """One diagonal direction: the axis edges couple K_yy (K_xx) with the twist, for any
    weights: no plate (a lattice with one vertex per cell: relaxed = affine)."""
    x, t, st, pr = _lattice("uniform", 12)
    q = effective_bending_form(x, t, st, np.ones(len(st)), margin=2.01)
    # by hand, per unit cell: theta_h = K_yy + K_xy, theta_v = K_xx + K_xy,
    # theta_d = -sqrt2 K_xy (each weight 1)
    want = np.array([[1.0, 0, 1], [0, 1, 1], [1, 1, 4]])
    np.testing.assert_allclose(q, want, atol=1e-9)


def test_package_refined_square_is_the_bound_plate():
    """The package's refined meshing of a square (its interior is the equilateral lattice)
    with MuJoCo's k: relaxed form = D, nu = -1/3."""
    from origami.sim.scene import load_scene
    from origami.sim.sheet import scene_mesh
    from origami.validate.continuum import _rectangle_fold

    h = 0.1 / 12
    doc = {"version": 1, "pattern": {"fold": _rectangle_fold(0.1, 0.1, 12),
                                     "mesh": {"max_area": 0.5 * h * h, "min_angle": 28}},
           "material": {"in_plane": "elastic", "face_rigidity": 1.0}}
    mesh = scene_mesh(load_scene(doc))
    x, t = mesh.pattern.vertices_coords[:, :2], mesh.triangles
    ev, pr = mesh.pattern.edges_vertices, mesh.pairs
    inner = (pr >= 0).all(axis=1)
    e, pr = ev[inner], pr[inner]
    flap = [(tp * ((tp != e[:, :1]) & (tp != e[:, 1:]))).sum(axis=1)
            for tp in (t[pr[:, 0]], t[pr[:, 1]])]
    st = np.column_stack([e, flap[0], flap[1]])
    k = np.sum((x[e[:, 1]] - x[e[:, 0]]) ** 2, axis=1) / _areas(x, t)[pr].sum(axis=1)
    q = effective_bending_form(x, t, st, k, margin=2.5 * h)
    np.testing.assert_allclose(q, plate_form(1.0, -1 / 3), atol=1e-3)


def test_balanced_rigidity_errors():
    """sqrt(9 (1 - nu^2) / 8): reciprocal errors for the two strip references; exact at
    |nu| = 1/3; within 5 % exactly on 0.141 <= |nu| <= 0.440."""
    assert plate_rigidity_factor(1 / 3) == pytest.approx(1.0)
    for nu in (0.0, 0.3, 0.45):
        e = plate_bending_error(nu)
        assert (1 + e["cylinder"]) * (1 + e["free_strip"]) == pytest.approx(1.0)

    def worst(nu):
        e = plate_bending_error(nu)
        return max(abs(e["cylinder"]), abs(e["free_strip"]))

    assert worst(0.1415) < 0.05 < worst(0.1405)
    assert worst(0.440) < 0.05 < worst(0.441)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        elastic_sheet_rigidity_factor(0.3)
        assert not rec
        elastic_sheet_rigidity_factor(0.0)
    assert len(rec) == 1 and issubclass(rec[0].category, PlateBendingWarning)
    assert "+6.1 %" in str(rec[0].message) and "-5.7 %" in str(rec[0].message)


def test_built_elastic_sheet_uses_the_balanced_rigidity():
    """The panel blocks of an elastic sheet: hinge stiffness D f |e|^2 / (A1 + A2)."""
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene
    from origami.validate.continuum import _scene, lattice_strip_fold

    for nu in (0.3, 0.45):
        doc = _scene(lattice_strip_fold(0.1, 0.02, 2), 1e9, nu, 1e-3, [])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PlateBendingWarning)
            b = build_model(load_scene(doc))
        x = b.start
        st = b.edit_stencil
        length2 = np.sum((st[:, 1] - st[:, 0]) ** 2, axis=1)
        h1 = np.linalg.norm(np.cross(st[:, 1] - st[:, 0], st[:, 2] - st[:, 0]), axis=1)
        h2 = np.linalg.norm(np.cross(st[:, 1] - st[:, 0], st[:, 3] - st[:, 0]), axis=1)
        areas = 0.5 * (h1 + h2)
        d_plate = 1e9 * 1e-9 / (12 * (1 - nu**2))
        np.testing.assert_allclose(b.edit_k, d_plate * plate_rigidity_factor(nu) * length2
                                   / areas, rtol=1e-9)
        assert len(x)


def test_linear_hinge_solve_matches_a_hand_case():
    """One hinge, three vertices held: k (s_c w_c) s_c = F."""
    x = np.array([[0, 0], [1, 0], [0.3, 0.5], [0.6, -0.4]])
    w = hinge_deflection(x, np.array([[0, 1, 2, 3]]), np.array([2.0]), np.array([0, 0, 1., 0]),
                         np.array([0, 1, 3]))
    assert w[2] == pytest.approx(1 / (2.0 * (1 / 0.5) ** 2))
