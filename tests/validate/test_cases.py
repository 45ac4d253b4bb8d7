"""The fast validation subset: simulated fold motion against ideal-origami theory.

Stated tolerances (default settings): fold angles within 0.5 degree of theory over the whole
motion for the degree-4 and Miura cases; soft-mode counts exact.
"""

import math

import numpy as np
import pytest

from origami.errors import SceneError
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


def _rotation(axis, angle):
    """Rodrigues' rotation matrix about the unit ``axis`` by ``angle``."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def _closure_residual(dirs, rho):
    """The vertex rotation product ``R(c_1, rho_1) ... R(c_n, rho_n) - I`` as 3 numbers
    (its antisymmetric part; the product is a rotation, so this vanishes iff it is I near
    the identity).  Independent of the package: creases as flat unit vectors in cyclic
    order; the sign convention of the angles does not matter (a mirror maps every closed
    state to its negative)."""
    r = np.eye(3)
    for c, a in zip(dirs, rho, strict=True):
        r = r @ _rotation(c, a)
    return np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2, r


def _newton_closure(dirs, rho, fixed):
    """Solve the closure for the angles not in ``fixed`` by Newton's method (finite-
    difference Jacobian, least squares), starting from ``rho``."""
    rho = np.array(rho, dtype=float)
    free = [i for i in range(len(rho)) if i not in fixed]
    for _ in range(50):
        f, _r = _closure_residual(dirs, rho)
        if np.abs(f).max() < 1e-14:
            break
        jac = np.empty((3, len(free)))
        for j, i in enumerate(free):
            d = rho.copy()
            d[i] += 1e-7
            jac[:, j] = (_closure_residual(dirs, d)[0] - f) / 1e-7
        rho[free] -= np.linalg.lstsq(jac, f, rcond=None)[0]
    f, r = _closure_residual(dirs, rho)
    assert np.abs(r - np.eye(3)).max() < 1e-11  # the whole product, not just its skew part
    return rho


def _crease_dirs(cp, vertex, edges):
    x = cp.vertices_coords
    out = []
    for e in edges:
        a, b = cp.edges_vertices[e]
        other = b if a == vertex else a
        d = x[other] - x[vertex]
        out.append(d / np.linalg.norm(d))
    return out


def _cyclic(cp, vertex, edges):
    """``edges`` around ``vertex`` sorted counter-clockwise in the flat pattern, starting
    with ``edges[0]``."""
    dirs = _crease_dirs(cp, vertex, edges)
    order = [edges[i] for i in np.argsort([math.atan2(d[1], d[0]) for d in dirs])]
    k = order.index(edges[0])
    return order[k:] + order[:k]


@pytest.mark.parametrize("name", ["degree4_flat_b0", "degree4_generic_b1"])
def test_degree4_prediction_against_independent_closure(results, name):
    """The predicted series equals the closure of the vertex solved here by Newton on the
    rotation product (started from the *simulated* angles, the driving angle fixed)."""
    r = _get(results, name)
    sectors = (60.0, 100.0, 120.0, 80.0) if "flat" in name else (80.0, 100.0, 95.0, 85.0)
    cp = library.degree4_vertex(sectors, assignments="UUUU")
    creases = [0, 1, 2, 3]
    assert _cyclic(cp, 0, creases) == creases  # crease i of the library is the i-th CCW
    dirs = _crease_dirs(cp, 0, creases)
    drv = np.radians(r.series["driving_deg"][:, 0])
    sim = np.radians(r.series["simulated_deg"])
    pred = np.radians(r.series["predicted_deg"])
    worst = 0.0
    for k in range(0, len(drv), 3):
        guess = np.concatenate([[drv[k]], sim[k]])
        ref = _newton_closure(dirs, guess, fixed=[0])
        worst = max(worst, float(np.abs(ref[1:] - pred[k]).max()))
    assert worst < 1e-9
    # the other branch differs, so the simulation really is on the predicted one: a Newton
    # solve started from the other sign of the smallest fold converges elsewhere
    k = len(drv) - 1
    if abs(drv[k]) > math.radians(30):
        guess = np.concatenate([[drv[k]], -sim[k]])
        other = _newton_closure(dirs, guess, fixed=[0])
        assert np.degrees(np.abs(other[1:] - sim[k]).max()) > 10.0


def test_miura_prediction_against_independent_closure(results):
    """A 2 x 2 Miura-ori has one interior vertex carrying the driven and the three compared
    folds: its closure solved here by Newton gives the predicted angles."""
    r = _get(results, "miura_2x2")
    cp = library.miura_ori(2, 2, folded=False)
    compared = [int(e) for e in r.series["compared_edges"]]
    driven = [int(e) for e in r.series["driven_edges"]]
    ev = cp.edges_vertices
    inner = 4  # vertex (1, 1) of the 3 x 3 vertex grid
    at_inner = sorted(int(e) for e in np.flatnonzero((ev == inner).any(axis=1)))
    assert sorted(driven + compared) == at_inner
    order = _cyclic(cp, inner, at_inner)
    dirs = _crease_dirs(cp, inner, order)
    fixed = [order.index(driven[0])]
    drv = np.radians(r.series["driving_deg"][:, 0])
    sim = np.radians(r.series["simulated_deg"])
    pred = np.radians(r.series["predicted_deg"])
    worst = 0.0
    for k in range(0, len(drv), 3):
        angle = dict(zip(compared, sim[k], strict=True))
        angle[driven[0]] = drv[k]
        ref = _newton_closure(dirs, [angle[e] for e in order], fixed=fixed)
        got = dict(zip(order, ref, strict=True))
        worst = max(worst, max(abs(got[e] - p) for e, p in zip(compared, pred[k],
                                                                 strict=True)))
    assert worst < 1e-9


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
    # The force-free fold block's torque is exactly -k sin(theta - thetabar) for a rigid flap
    # rotation (tests/sim/test_bending.py, to 1e-12); along the simulated branch the stencil
    # also strains by ~1e-5 (soft edge constraints), which enters the torque at first order
    # (measured 4.5e-6): the bound is that strain, three orders below the quadratic law's 5 %.
    assert e["torque_law_rel_error_cosine"] < 1e-5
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
    fast, standard, slow = map(set, (C.fast_cases(), C.standard_cases(), C.slow_cases()))
    assert fast <= standard and not standard & slow and standard | slow == set(C.CASES)
    assert {"waterbomb", "miura_3x3", "square_twist", "miura_corner_20x20"} <= set(C.CASES)
    for name, case in C.CASES.items():
        assert case.name == name and case.description and case.family in C.FAMILIES


def test_registry_rejects_duplicates():
    with pytest.raises(ValueError, match="already registered"):
        C._registry(("degree4", "degree4"))


def test_settings_are_scene_overrides():
    """Settings mean what the scene keys mean; None keeps the scene's default."""
    from origami.sim.scene import MaterialSpec
    from origami.validate.degree4 import FLAT_SECTORS, degree4_motion
    from origami.validate.harness import scene_doc
    from origami.validate.settings import as_settings

    mo = degree4_motion("x", FLAT_SECTORS, 0)
    doc = scene_doc(mo, as_settings(None), springs={})
    assert "face_rigidity" not in doc["material"]  # the scene's default applies
    assert MaterialSpec().face_rigidity == 100.0
    doc = scene_doc(mo, as_settings({"max_area": 1e-4, "sim.timestep": 1e-3,
                                     "material.poisson": 0.4}), springs={})
    assert doc["pattern"]["mesh"] == {"max_area": 1e-4}  # m^2, the scene's meaning
    assert doc["sim"]["timestep"] == 1e-3 and doc["material"]["poisson"] == 0.4
    with pytest.raises(SceneError, match="may only be changed"):
        as_settings({"folds.default": {}})
    with pytest.raises(SceneError, match="has its own setting"):
        as_settings({"scene": {"sim.timestep": 1e-3}})


@pytest.mark.slow
@pytest.mark.parametrize("name", ["miura_3x3", "waterbomb"])
def test_standard_motion_cases(name):
    r = C.run_case(name)
    assert r.error is None and r.max_error_deg <= TOL_DEG
    assert r.soft_modes == r.predicted_isometries


@pytest.mark.slow
@pytest.mark.parametrize("name", [
    "miura_corner_10x10",
    # Known defect found at integration (17 Dec): with the force-free fold drive merged, the
    # 20x20 run finishes but none of its 759 samples can be compared with rigid_fold_path
    # (the drive leaves the range the path covers); it passed (0.058 deg) before that merge.
    pytest.param("miura_corner_20x20", marks=pytest.mark.xfail(
        reason="20x20: no sample comparable with rigid_fold_path since the force-free drive "
               "(integration defect, issue 11)", strict=False)),
])
def test_large_corner_driven_miura(name):
    """Large sheets driven from a corner follow rigid_fold_path within 0.5 degree."""
    r = C.run_case(name)
    assert r.error is None and r.extra["uncompared"] == 0
    assert r.max_error_deg <= TOL_DEG, r.max_error_deg
    assert 0.0 < r.rms_error_deg <= r.max_error_deg
    lo, hi = r.extra["driving_range_deg"]
    assert hi - lo > 90.0
    assert r.passed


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


def test_miura_sheet_self_folds_along_the_selected_branch(results):
    """A flat 3 x 3 Miura sheet under fold springs leaves the flat state along the branch
    with the largest energy-gradient slope (select_branch, 40 flat branches) and comes to
    rest at the cosine-energy minimum along the Miura branch, not at its rest angles."""
    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.validate import selffold
    from origami.validate.miura import zigzag_folds

    r = _get(results, "self_folding_miura_3x3")
    e = r.extra
    assert r.error is None and r.passed
    assert e["branches"] == 40 and e["observed_branch"] == e["predicted_branch"]
    assert e["observed_direction"] == e["predicted_direction"] != 0
    assert e["observed_branch"] == e["miura_branch"]
    # the branch was read clearly: its tangent is much more parallel than any other
    c = e["cosines_sorted"]
    assert c[0] > 0.9 and c[1] < 0.6
    assert r.max_error_deg <= TOL_DEG and e["final_speed"] < 1e-3
    # the rest angles are off the branch, so the minimum is not the rest state
    cp = library.miura_ori(3, 3, folded=False)
    fold = np.isin(cp.edges_assignment, ("M", "V"))
    tb = miura_edge_fold_angles(cp, math.radians(60.0),
                                math.radians(selffold.MIURA_REST_THETA_DEG))
    tb = np.where(zigzag_folds(cp), tb, selffold.MIURA_STRAIGHT_FACTOR * tb)[fold]
    off = np.abs(np.array(e["minimum_cosine_deg"]) - np.degrees(tb)).max()
    assert off > 1.0 > r.max_error_deg


def test_waterbomb_tessellation(results):
    """A waterbomb tessellation patch (3 interior degree-6 vertices) driven along 8 folds
    follows the closure of the whole sheet with its other 9 folds, which move by tens of
    degrees; every interior vertex of the predicted states closes (the test's own
    rotation product)."""
    from origami.validate.waterbomb import waterbomb_tessellation

    r = _get(results, "waterbomb_tessellation")
    assert r.error is None and r.passed and r.extra["uncompared"] == 0
    assert r.max_error_deg <= TOL_DEG and 0.0 < r.rms_error_deg <= r.max_error_deg
    moved = np.ptp(r.series["simulated_deg"], axis=0)
    assert moved.min() > 5.0 and moved.max() > 20.0
    cp = waterbomb_tessellation(3, 3)
    ev = cp.edges_vertices
    driven = [int(e) for e in r.series["driven_edges"]]
    compared = [int(e) for e in r.series["compared_edges"]]
    deg = np.bincount(ev.ravel(), minlength=cp.num_vertices)
    boundary = set(ev[cp.edges_assignment == "B"].ravel().tolist())
    inner = [v for v in range(cp.num_vertices) if v not in boundary]
    assert len(inner) == 3 and all(deg[v] == 6 for v in inner)
    k = len(r.series["time"]) - 1
    angle = dict(zip(compared, np.radians(r.series["predicted_deg"][k]), strict=True))
    angle.update(zip(driven, np.radians(r.series["driving_deg"][k]), strict=True))
    for v in inner:
        around = _cyclic(cp, v, sorted(int(e) for e in np.flatnonzero((ev == v).any(axis=1))))
        f, rot = _closure_residual(_crease_dirs(cp, v, around), [angle[e] for e in around])
        assert np.abs(rot - np.eye(3)).max() < 1e-9
