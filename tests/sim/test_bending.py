"""Force-free bending blocks: certificate, hinge stiffness, energy law, MuJoCo's own forces."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from origami.pattern.geometry import fold_angles
from origami.sim.bending import (
    _rotate_flap,
    _stencil_angles,
    flat_bending_block,
    fold_bending_block,
    force_free_blocks,
    hinge_stiffness,
    rest_stencils,
    stencil_energy,
    stencil_forces,
)
from origami.sim.build import build_model, rest_force
from origami.sim.scene import load_scene


def random_stencils(rng, n, theta=None):
    """Stencils [x0, x1, flap0, flap1] with the flaps on either side, folded to theta."""
    out = np.zeros((n, 4, 3))
    length = rng.uniform(0.05, 0.2, n)
    out[:, 1, 0] = length
    out[:, 2] = np.column_stack([rng.uniform(-0.05, 0.25, n), rng.uniform(0.03, 0.1, n),
                                 np.zeros(n)])
    out[:, 3] = np.column_stack([rng.uniform(-0.05, 0.25, n), -rng.uniform(0.03, 0.1, n),
                                 np.zeros(n)])
    side = np.ones(n, dtype=bool)
    th = rng.uniform(-2.8, 2.8, n) if theta is None else np.full(n, theta)
    x = rest_stencils(out, side, th)
    # an arbitrary rigid placement: the blocks must not depend on it
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    return x @ q.T + rng.normal(size=3), side, th


@pytest.mark.parametrize("seed", range(3))
def test_force_at_the_rest_stencil_is_zero(seed):
    """The certificate: K X0 + b grad V(X0) = 0 for any rest angle."""
    rng = np.random.default_rng(seed)
    x, _, _ = random_stencils(rng, 50)
    k = rng.uniform(1e-4, 1.0, 50)
    blk = force_free_blocks(x, k)
    f = stencil_forces(x, blk)
    scale = np.abs(blk[:, :16]).max(axis=1) * 0.2  # |K| x stencil size
    assert (np.abs(f).max(axis=(1, 2)) <= 1e-10 * scale).all()


@pytest.mark.parametrize("seed", range(3))
def test_hinge_stiffness_is_k_for_a_rigid_flap_rotation(seed):
    """Finite differences of the energy when either flap turns rigidly about the edge."""
    rng = np.random.default_rng(seed)
    x, _, _ = random_stencils(rng, 20)
    k = rng.uniform(1e-3, 1.0, 20)
    blk = force_free_blocks(x, k)
    h = 1e-3  # truncation ~ h^2 / 12, round-off ~ eps |E| / (k h^2): both below 1e-6
    e0 = stencil_energy(x, blk)
    ep = stencil_energy(_rotate_flap(x, np.full(20, h)), blk)
    em = stencil_energy(_rotate_flap(x, np.full(20, -h)), blk)
    np.testing.assert_allclose((ep - 2 * e0 + em) / h**2, k, rtol=1e-5)
    # the other flap: swap the roles of x0/x1 and the flaps (the same hinge)
    xs = x[:, [1, 0, 3, 2]]
    bs = np.zeros_like(blk)
    perm = [1, 0, 3, 2]
    kk = blk[:, :16].reshape(-1, 4, 4)[:, perm][:, :, perm]
    bs[:, :16] = kk.reshape(-1, 16)
    bs[:, 16] = blk[:, 16]  # V changes sign twice under this permutation
    np.testing.assert_allclose(stencil_energy(xs, bs), e0, rtol=1e-9)  # round-off of sums
    ep = stencil_energy(_rotate_flap(xs, np.full(20, h)), bs)
    em = stencil_energy(_rotate_flap(xs, np.full(20, -h)), bs)
    np.testing.assert_allclose((ep - 2 * e0 + em) / h**2, k, rtol=1e-5)
    np.testing.assert_allclose(hinge_stiffness(x, blk, 2), k, rtol=1e-9)


def test_energy_is_k_one_minus_cos_along_rigid_folding():
    rng = np.random.default_rng(7)
    x, side, th0 = random_stencils(rng, 10)
    k = rng.uniform(0.1, 2.0, 10)
    blk = force_free_blocks(x, k)
    e0 = stencil_energy(x, blk)
    for phi in np.linspace(-3.0, 3.0, 13):
        xp = _rotate_flap(x, np.full(10, phi))
        dth = np.angle(np.exp(1j * (_stencil_angles(xp, side) - th0)))
        np.testing.assert_allclose(stencil_energy(xp, blk) - e0, k * (1 - np.cos(dth)),
                                   rtol=1e-9, atol=1e-12 * k.max())


def test_flat_rest_is_mujocos_own_flat_block():
    """At flat rest the unique force-free block is MuJoCo's cotangent block k/L^2 c c'."""
    rng = np.random.default_rng(3)
    x, _, _ = random_stencils(rng, 5, theta=0.0)
    for xi, ki in zip(x, rng.uniform(0.1, 1.0, 5), strict=True):
        np.testing.assert_allclose(force_free_blocks(xi[None], np.array([ki]))[0],
                                   flat_bending_block(xi, ki), rtol=1e-9,
                                   atol=1e-12 * ki / 0.01)


def _four_vertex_model(x, tris):
    spec = mujoco.MjSpec()
    spec.option.gravity = [0, 0, 0]
    for i, p in enumerate(x):
        body = spec.worldbody.add_body(name=f"v{i}", pos=p.tolist(), mass=1e-3, ipos=[0, 0, 0],
                                       inertia=[1e-9] * 3)
        for ax in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
            body.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(ax))
    spec.add_flex(name="F", dim=2, radius=1e-3, vertbody=[f"v{i}" for i in range(4)],
                  vert=[0.0] * 12, elem=np.asarray(tris).ravel().tolist(), young=1e9,
                  poisson=0.3, thickness=1e-3, elastic2d=1)
    return spec.compile()


@pytest.mark.parametrize("seed", range(4))
def test_mujoco_applies_the_block_as_derived(seed):
    """MuJoCo's passive force with our block equals -(K X + b grad V) in its stencil order,
    and its own compile of a folded stencil is *not* force-free (the root cause)."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.5, 2.8) * rng.choice([-1, 1])
    flat = np.array([[0, 0, 0], [0.1, 0, 0], [0.04, 0.07, 0], [0.06, -0.05, 0.0]])
    tris = [np.array([[0, 1, 2], [1, 0, 3]]), np.array([[1, 0, 3], [0, 1, 2]]),
            np.array([[1, 2, 0], [3, 1, 0]]), np.array([[2, 0, 1], [0, 3, 1]])][seed]
    x = rest_stencils(flat[None], np.array([True]), np.array([theta]))[0]
    assert fold_angles(x, tris, np.array([[0, 1]]))[0] == pytest.approx(theta, abs=1e-9)
    m = _four_vertex_model(x, tris)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    own = float(np.abs(d.qfrc_spring).max())
    edge = m.flex_edge[m.flex_edgeflap[:, 1] >= 0][0]
    flap = m.flex_edgeflap[m.flex_edgeflap[:, 1] >= 0][0]
    st = [int(edge[0]), int(edge[1]), int(flap[0]), int(flap[1])]
    j = int(np.flatnonzero(m.flex_edgeflap[:, 1] >= 0)[0])
    k = 0.01
    blk = force_free_blocks(x[st][None], np.array([k]))[0]
    m.flex_bending[17 * j: 17 * j + 17] = blk
    mujoco.mj_setConst(m, d)
    # displaced state: compare with our formula
    y = x + rng.normal(scale=2e-3, size=x.shape)
    d.qpos[:] = (y - x).ravel()
    mujoco.mj_forward(m, d)
    want = np.zeros((4, 3))
    want[st] = stencil_forces(y[st][None], blk[None])[0]
    np.testing.assert_allclose(d.qfrc_spring.reshape(4, 3), want, rtol=1e-9,
                               atol=1e-12 * np.abs(want).max())
    d.qpos[:] = 0
    mujoco.mj_forward(m, d)
    assert np.abs(d.qfrc_spring).max() <= 1e-12 * k / 0.01
    assert own > 1e3 * np.abs(d.qfrc_spring).max()


def test_fold_bending_block_rests_at_theta0():
    ref = np.array([[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.3, -1, 0]])
    tris = np.array([[0, 1, 2], [1, 0, 3]])
    blk = fold_bending_block(ref, [0, 1, 2, 3], 2.0, 1.0, 1)
    x = rest_stencils(ref[None], np.array([True]), np.array([1.0]))
    assert fold_angles(x[0], tris, np.array([[0, 1]]))[0] == pytest.approx(1.0, abs=1e-12)
    assert np.abs(stencil_forces(x, blk[None])).max() < 1e-12
    assert math.isclose(hinge_stiffness(x, blk[None])[0], 2.0, rel_tol=1e-9)


@pytest.mark.parametrize("rest", [None, 30.0, -120.0])
def test_built_sheet_is_force_free_at_its_rest(rest):
    """The whole model: no passive force at the start when rests are the start angles, and
    a torque only (no net force) when the fold's rest angle differs."""
    folds = {"model": "spring", "stiffness": 1e-3}
    if rest is not None:
        folds["rest_angle"] = rest
    doc = {"version": 1, "pattern": {"library": "miura_ori",
                                     "params": {"m": 3, "n": 3, "fold_angle": 60.0}},
           "folds": {"default": folds}, "gravity": [0, 0, 0]}
    b = build_model(load_scene(doc))
    f = rest_force(b)
    if rest is None:
        assert f < 1e-12
    else:
        assert f > 1e-5
        m = b.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        net = d.qfrc_spring.reshape(-1, 3).sum(axis=0)
        assert np.abs(net).max() < 1e-9 * f
