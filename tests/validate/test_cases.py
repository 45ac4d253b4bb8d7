"""The fast validation subset: simulated fold motion against ideal-origami theory.

Stated tolerances (default settings): fold angles within 0.5 degree of theory over the whole
motion for the degree-4 and Miura cases; soft-mode counts exact.
"""

import math

import numpy as np
import pytest

from origami.errors import SceneError
from origami.kinematics.miura import miura_edge_fold_angles, miura_theta
from origami.kinematics.vertex import closure_residual, degree4_fold_angles
from origami.pattern import library
from origami.validate import cases as C
from origami.validate import twist

MOTION = ["degree4_flat_b0", "degree4_flat_b1", "degree4_generic_b0", "degree4_generic_b1",
          "miura_2x2"]
TOL_DEG = 0.5


@pytest.fixture(scope="module")
def results():
    return {}


def _get(results, name):
    if name not in results:
        results[name] = C.run_case(name)
    return results[name]


@pytest.mark.parametrize("name", MOTION)
def test_motion_within_half_degree(results, name):
    r = _get(results, name)
    assert r.error is None
    assert r.tolerance_deg == TOL_DEG
    assert r.max_error_deg <= TOL_DEG
    assert 0.0 < r.rms_error_deg <= r.max_error_deg  # a real comparison, not a copy
    assert r.max_strain < 1e-3
    assert r.max_flatness_deg < 0.5
    assert r.soft_modes == r.predicted_isometries
    assert r.extra["soft_modes_bars"] == r.extra["predicted_isometries_bars"]
    assert r.passed
    # the motion covered a large range of the driving fold
    lo, hi = r.extra["driving_range_deg"]
    assert hi - lo > 60.0


@pytest.mark.parametrize("name", ["degree4_flat_b0", "degree4_generic_b1"])
def test_degree4_prediction_is_independent_theory(results, name):
    """The predicted series is the closed form at the measured driving angle and closes."""
    r = _get(results, name)
    sectors = (60.0, 100.0, 120.0, 80.0) if "flat" in name else (80.0, 100.0, 95.0, 85.0)
    branch = int(name[-1])
    s = np.radians(sectors)
    drv = np.radians(r.series["driving_deg"][:, 0])
    full = degree4_fold_angles(s, drv, 0, branch, method="newton")
    assert np.allclose(np.degrees(full[:, 1:]), r.series["predicted_deg"], atol=1e-7)
    assert max(closure_residual(s, f) for f in full) < 1e-10
    # both branches differ, so the simulation really is on the predicted one
    other = degree4_fold_angles(s, drv, 0, 1 - branch)
    ok = np.isfinite(other).all(axis=1) & (np.abs(drv) > np.radians(30))
    sep = np.abs(np.degrees(other[ok, 1:]) - r.series["simulated_deg"][ok]).max()
    assert sep > 10.0


def test_miura_prediction(results):
    r = _get(results, "miura_2x2")
    cp = library.miura_ori(2, 2, folded=False)
    z = np.radians(r.series["driving_deg"][-1, 0])
    th = miura_theta(math.radians(60.0), zigzag=abs(z))
    pred = miura_edge_fold_angles(cp, math.radians(60.0), th)[r.series["compared_edges"]]
    assert np.allclose(np.degrees(pred), r.series["predicted_deg"][-1], atol=1e-9)


def test_square_twist_refused_and_strained(results):
    r = _get(results, "square_twist")
    assert r.theory.startswith("not rigidly foldable (KinematicsError")
    assert r.checks["theory_refuses"]
    # a rigidly foldable sheet under the same drive stays below 1e-4 strain, 0.1 degree
    assert r.max_strain >= twist.TWIST_STRAIN or r.max_flatness_deg >= twist.TWIST_FLATNESS_DEG
    # the drive could not reach its rest angles: the sheet resists
    lag = np.abs(np.array(r.extra["final_driven_deg"]) - np.array(r.extra["final_rest_deg"]))
    assert lag.max() > 20.0
    # no rigid branch has the flat-foldable mountain-valley signs
    assert r.extra["branches_with_assignment_signs"] == 0
    assert r.extra["flat_branch_lines"] >= 1
    assert r.passed


def test_self_folding_branch_and_minimum(results):
    r = _get(results, "self_folding")
    e = r.extra
    assert r.error is None
    assert e["observed_branch"] == e["predicted_branch"]
    assert e["error_vs_cosine_minimum_deg"] <= TOL_DEG
    # the rest angles are off the branch: the quadratic and cosine minima differ measurably
    assert e["quadratic_vs_cosine_minimum_deg"] > 1.0
    assert e["error_vs_quadratic_minimum_deg"] > e["error_vs_cosine_minimum_deg"]
    # the sheet is at rest and at (not below) the rigid minimum of the cosine energy
    assert e["final_speed"] < 1e-3
    assert e["final_energy_cosine"] >= e["energy_cosine_at_min"] * (1 - 1e-3)
    # quadratic and cosine energies differ by ~ x^2/12 at the largest deviation x
    x = math.radians(e["rest_deg"][0])  # every fold starts at 0: deviation = rest angle
    assert e["energy_max_rel_difference"] <= x**2 / 12 * 1.05 + 0.05
    # MuJoCo's fold springs are exactly -k sin(theta - thetabar) along the rigid branch
    assert e["torque_law_rel_error_cosine"] < 1e-6
    assert e["torque_law_rel_error_quadratic"] > 0.05


@pytest.mark.parametrize("name, branch", [("self_folding_unique_b0", 0),
                                          ("self_folding_unique_b1", 1)])
def test_self_folding_unique_selection(results, name, branch):
    r = _get(results, name)
    e = r.extra
    assert e["unique"] and e["selected"] == [branch]
    assert e["observed_branch"] == branch
    assert e["error_vs_cosine_minimum_deg"] <= TOL_DEG
    assert r.passed


@pytest.mark.parametrize("name, count", [("modes_degree4_flat", 8), ("modes_degree4_folded", 7),
                                         ("modes_miura_flat", 10), ("modes_miura_folded", 7)])
def test_soft_mode_counts_exact(name, count):
    r = C.run_case(name)
    assert r.soft_modes == r.predicted_isometries == count
    assert r.extra["soft_modes_bars"] == r.extra["predicted_isometries_bars"]
    assert r.extra["mode_gap"] > 1e6
    assert r.passed


def test_coarse_timestep_degrades_accuracy(results):
    """The tolerance is meaningful: a 4x coarser step than derived costs accuracy."""
    fine = _get(results, "degree4_flat_b0")
    coarse = C.run_case("degree4_flat_b0", settings={"timestep": 4 * fine.extra["timestep"]})
    assert coarse.max_strain > 4 * fine.max_strain
    assert coarse.max_error_deg > fine.max_error_deg


def test_bad_input():
    with pytest.raises(SceneError, match="unknown validation case"):
        C.run_case("nope")
    with pytest.raises(SceneError, match="unknown settings"):
        C.run_case("modes_degree4_flat", settings={"dt": 1})
    with pytest.raises(SceneError, match="size"):
        C.run_case("degree4_flat_b0", settings={"size": -1.0})


def test_registry():
    assert set(C.fast_cases()) <= set(C.standard_cases()) == set(C.CASES)
    assert {"waterbomb", "miura_3x3", "square_twist"} <= set(C.CASES)
    for name, case in C.CASES.items():
        assert case.name == name and case.description


@pytest.mark.slow
@pytest.mark.parametrize("name", ["miura_3x3", "waterbomb"])
def test_standard_motion_cases(name):
    r = C.run_case(name)
    assert r.error is None and r.max_error_deg <= TOL_DEG
    assert r.soft_modes == r.predicted_isometries


def test_square_twist_folds_rigidly_with_another_assignment(results):
    """Deviation from the usual statement: the square twist is not rigidly foldable with its
    flat-foldable assignment, but with one central crease driven the sheet follows a rigid
    mode of another assignment, and rigid_fold_path on that branch predicts it."""
    r = _get(results, "square_twist_rigid_mode")
    assert r.error is None and r.max_error_deg <= TOL_DEG
    assert r.max_strain < 1e-4 and r.max_flatness_deg < 0.1
    final = np.concatenate([r.series["driving_deg"][-1], r.series["simulated_deg"][-1]])
    assert np.array_equal(np.sign(final[:12]), np.array(twist.TWIST_RIGID_SIGNS))
    cp = library.square_twist()
    flat_foldable = np.where(cp.edges_assignment[:12] == "V", 1, -1)
    assert not np.array_equal(np.sign(final[:12]), flat_foldable)
