"""Soft modes of compiled sheets: spectra, gap-aware counts, constraint stiffness."""

import numpy as np
import pytest

from origami.errors import SimulationError
from origami.kinematics.counting import dof_report
from origami.kinematics.vertex import degree4_fold_angles
from origami.sim.build import build_model
from origami.sim.modes import count_near_zero, soft_modes, stiffness_matrices
from origami.sim.scene import load_scene

SECTORS = [60.0, 100.0, 120.0, 80.0]


def _scene(fold_deg=None, **extra):
    doc = {"version": 1, "gravity": [0, 0, 0],
           "pattern": {"library": "degree4_vertex", "params": {"sector_angles": SECTORS}}}
    if fold_deg is not None:
        doc["shape"] = {"fold_angles": {str(i): float(a) for i, a in enumerate(fold_deg)}}
    doc.update(extra)
    return load_scene(doc)


def _folded():
    return np.degrees(degree4_fold_angles(np.radians(SECTORS), np.radians(40.0), 0, 1))


def test_count_near_zero_gap_placement():
    w = [3e-14, 1e-13, 2e-7, 3e-7, 1.0, 2.0]
    n, gap, amb = count_near_zero(w)
    assert n == 2
    assert gap == pytest.approx(2e-7 / 1e-13, rel=1e-12)
    # values below the round-off floor (eps * n * max) count as exact zeros
    n, gap, _ = count_near_zero([0.0, -1e-18, 1.0])
    assert n == 2 and gap == pytest.approx(1.0 / (np.finfo(float).eps * 3), rel=1e-12)
    assert not amb
    # without a gap the count is flagged ambiguous
    n, gap, amb = count_near_zero(np.geomspace(1e-12, 1.0, 13))
    assert amb and gap == pytest.approx(10.0, rel=1e-9)
    with pytest.raises(SimulationError):
        count_near_zero([1.0, np.nan])


def test_count_scale_invariant():
    rng = np.random.default_rng(3)
    w = np.concatenate([rng.uniform(0, 1e-15, 5), rng.uniform(0.5, 1.0, 7)])
    for scale in (1e-9, 1.0, 1e9):
        assert count_near_zero(w * scale)[0] == 5


@pytest.mark.parametrize("folded, expected", [(False, 8), (True, 7)])
def test_degree4_counts_match_theory(folded, expected):
    built = build_model(_scene(_folded() if folded else None))
    res = soft_modes(built)
    x = built.start
    rep = dof_report(built.scene.pattern.replace(vertices_coords=x))
    assert res.count == res.constraint_count == expected == rep["isometries"]
    assert res.gap > 1e8 and not res.ambiguous
    # modes are mass-orthonormal and contain the rigid translations
    m = np.diag(np.sqrt(built.masses.repeat(3)))
    basis = res.modes
    assert np.allclose(basis.T @ basis, np.eye(res.count), atol=1e-10)
    t = m @ np.tile([1.0, 0.0, 0.0], len(built.masses))
    t /= np.linalg.norm(t)
    assert np.linalg.norm(basis @ (basis.T @ t) - t) < 1e-8


def test_constraint_stiffness_matches_finite_differences():
    built = build_model(_scene(_folded()))
    kc, kb, mass = stiffness_matrices(built.model)
    kc_fd, kb_fd, _ = stiffness_matrices(built.model, method="fd")
    assert np.abs(kc - kc.T).max() <= 1e-12 * np.abs(kc).max()
    assert np.linalg.eigvalsh(kc).min() >= -1e-9 * np.abs(kc).max()
    assert np.abs(kc - kc_fd).max() <= 1e-4 * np.abs(kc).max()
    assert np.array_equal(kb, kb_fd)
    assert soft_modes(built, method="fd").count == 7
    # rigid translations are in the kernel
    z = np.tile([0.0, 0.0, 1.0], len(built.masses))
    assert np.abs(kc @ z).max() <= 1e-9 * np.abs(kc).max()


def test_face_bending_keeps_quads_planar():
    doc = {"version": 1, "gravity": [0, 0, 0],
           "pattern": {"library": "miura_ori", "params": {"m": 2, "n": 2, "folded": False}}}
    built = build_model(load_scene(doc))
    res = soft_modes(built)
    rep = dof_report(built.scene.pattern)
    assert res.constraint_count == rep["isometries"] == 12
    assert res.count == rep["planar_faces_isometries"] == 8
    # the bending modes sit between the zeros and the stretching modes
    w = res.eigenvalues
    assert w[res.count] > 1e6 * max(w[res.count - 1], 1e-300 * w[-1])
    assert w[res.constraint_count - 1] < 1e-3 * w[-1]


def test_springs_remove_the_mechanisms():
    free = soft_modes(build_model(_scene()))
    sprung = soft_modes(build_model(_scene(folds={"default": {
        "model": "spring", "stiffness": 1.0, "rest_angle": 0.0}})))
    assert free.count == 8 and sprung.count == 6  # only rigid motions remain


def test_folded_rest_shape_is_force_free():
    """The package's bending blocks are force-free at a folded rest shape
    (origami.sim.bending): no torque about the fold and no in-plane force either (MuJoCo's
    own folded compile had forces of order k (1 - cos theta0) / h there)."""
    import mujoco

    from origami.sim.scene import _SQUARE_FOLD

    for ang in (0.0, 30.0, 150.0):
        doc = {"version": 1, "gravity": [0, 0, 0], "pattern": {"fold": _SQUARE_FOLD},
               "shape": {"fold_angles": {"4": ang}},
               "folds": {"default": {"model": "spring", "stiffness": 1.0,
                                     "rest_angle": "initial"}}}
        b = build_model(load_scene(doc))
        d = mujoco.MjData(b.model)
        mujoco.mj_forward(b.model, d)
        assert np.abs(d.qfrc_spring).max() < 1e-12


def test_pinned_vertices_remove_rigid_modes():
    built = build_model(_scene(_folded(), joints=[{"vertices": [0, 1, 2], "type": "pinned"}]))
    assert soft_modes(built).count == 1  # the one-parameter folding motion


def test_stiff_faces_do_not_turn_constraint_modes_into_soft_modes():
    """hypar.svg at 10 cm: face bending ~1e9 x stiffer than the soft edge constraints.

    Adding a positive semi-definite stiffness can only remove zero modes (issue 12: the
    summed spectrum counted 288 soft modes against 101 bar modes).  Reference: the
    kinematic counts of the same sheet (bars alone; faces with diagonals kept planar).
    """
    from pathlib import Path

    from origami.pattern.cli import load_pattern

    path = Path(__file__).resolve().parents[2].parent / "shared" / "patterns" / "hypar.svg"
    if not path.exists():
        pytest.skip("shared patterns not found")
    cp = load_pattern(str(path))
    size = float(np.ptp(np.asarray(cp.vertices_coords)[:, :2], axis=0).max())
    scene = load_scene({"version": 1, "gravity": [0, 0, 0],
                        "pattern": {"file": str(path), "scale": 0.1 / size}})
    built = build_model(scene)
    res = soft_modes(built)
    rep = dof_report(built.scene.pattern)
    assert res.constraint_count == rep["isometries"]
    assert res.count <= res.constraint_count
    assert res.count == rep["planar_faces_isometries"]
