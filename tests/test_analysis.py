"""Analysis scripts: driven cases against theory, the error/run-time sweep, DOF tables."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported (as in test_figures)

import csv
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from analysis import (  # noqa: E402
    common,
    dof_counts,
    driving,
    error_vs_time,
    fold_energy,
    validation_results,  # noqa: E402
)

SHARED = Path(__file__).resolve().parents[1] / ".." / "shared" / "patterns"


# ----------------------------------------------------------------------------- common
def test_atomic_write_and_tables(tmp_path):
    rows = [{"a": 1, "b": 0.5, "c": None}, {"a": 2, "b": float("nan"), "d": "x|y"}]
    paths = common.write_table(tmp_path / "sub", "t", rows, title="T")
    with open(paths["csv"], newline="") as fh:
        got = list(csv.DictReader(fh))
    assert got == [{"a": "1", "b": "0.5", "c": "", "d": ""},
                   {"a": "2", "b": "", "c": "", "d": "x|y"}]
    md = paths["md"].read_text()
    assert md.startswith("# T\n") and "| x/y |" in md
    assert json.loads(paths["json"].read_text())[1]["b"] is None  # NaN -> null
    assert not [p for p in (tmp_path / "sub").iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pareto_front_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0, 1, 40)
    e = rng.uniform(0, 1, 40)
    e[[3, 7]] = np.nan
    front = error_vs_time.pareto_front(t, e)
    ok = np.isfinite(e)
    brute = [i for i in range(40) if ok[i] and not any(
        ok[j] and t[j] <= t[i] and e[j] <= e[i] and (t[j] < t[i] or e[j] < e[i])
        for j in range(40))]
    assert sorted(front) == sorted(brute)
    assert [t[i] for i in front] == sorted(t[i] for i in front)


# ----------------------------------------------------------------------------- driving
def test_degree4_driven_case_tracks_rigid_theory():
    r = driving.run_driving("degree4", duration=0.5)
    assert r.stable, r.message
    assert r.max_error_deg < 0.5 and r.rms_error_deg <= r.max_error_deg
    assert r.max_strain < 1e-3
    # it really folded: crease 1 moved by tens of degrees
    assert r.driving_deg[-1] - r.driving_deg[0] > 20.0
    np.testing.assert_allclose(r.measured_deg[:, 1], r.driving_deg, atol=1e-12)
    # the error is the largest deviation of the three compared folds from theory
    err = np.abs(r.measured_deg - r.theory_deg)[:, [0, 2, 3]]
    assert r.max_error_deg == pytest.approx(err.max(), rel=1e-12)


def test_miura_driven_case_tracks_rigid_theory():
    r = driving.run_driving("miura", duration=0.5)
    assert r.stable, r.message
    assert r.max_error_deg < 0.5
    assert abs(r.driving_deg[-1] - r.driving_deg[0]) > 20.0


def test_unstable_setting_is_reported_not_measured():
    s = driving.Settings(integrator="euler", timestep=0.05)
    r = driving.run_driving("degree4", s, duration=0.5)
    assert not r.stable
    assert math.isnan(r.max_error_deg) and "step" in r.message
    row = r.row()
    assert row["stable"] is False and row["max_error_deg"] is None


def test_model_settings_reach_the_compiled_model():
    s = driving.Settings(tolerance=1e-5, edge_solref="mujoco", integrator="rk4", solver="PGS")
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    built = build_model(load_scene(driving.driving_scene("degree4", s)))
    driving._apply_model_settings(built.model, s, built)
    m = built.model
    import mujoco

    assert m.opt.tolerance == 1e-5
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert m.opt.solver == mujoco.mjtSolver.mjSOL_PGS
    flex = m.eq_type == mujoco.mjtEq.mjEQ_FLEX
    assert flex.any()
    np.testing.assert_allclose(m.eq_solref[flex], [[0.02, 1.0]] * int(flex.sum()))


def test_unknown_case_is_rejected():
    with pytest.raises(ValueError, match="unknown case"):
        driving.driving_scene("crane")


def test_sweep_labels_are_unique_and_cover_the_factors():
    for quick in (True, False):
        pairs = error_vs_time.sweep_settings(quick)
        labels = [s.label() for _, s in pairs]
        assert len(labels) == len(set(labels))
        groups = {g for g, _ in pairs}
        assert {"defaults", "baseline", "timestep", "integrator", "solver", "edge", "face",
                "mesh", "layout"} <= groups
    base = [s for g, s in error_vs_time.sweep_settings(False) if g == "baseline"]
    assert all(s.layout == "per_face" and s.integrator == "euler" and s.solver == "Newton"
               and s.edge_solref == "mujoco" for s in base)


def test_mujoco_defaults_baseline_matches_mujoco():
    import mujoco

    o = mujoco.MjModel.from_xml_string("<mujoco/>").opt
    b = driving.MUJOCO_DEFAULTS
    assert b.timestep == o.timestep
    assert o.integrator == mujoco.mjtIntegrator.mjINT_EULER and b.integrator == "euler"
    assert o.solver == mujoco.mjtSolver.mjSOL_NEWTON and b.solver == "Newton"
    assert b.iterations == o.iterations and b.tolerance == o.tolerance
    np.testing.assert_allclose(mujoco.MjSpec().default.equality.solref, [0.02, 1.0])


def test_summarize_speedups():
    def row(group, t, e, dt, stable=True):
        return {"case": "c", "group": group, "setting": f"{group}{dt}", "stable": stable,
                "max_error_deg": e, "rms_error_deg": e, "time_s": t, "timestep": dt,
                "max_strain": 0.0}

    rows = [row("defaults", 2.0, 0.1, 1e-3), row("baseline", 1.0, 1.0, 2e-3, False),
            row("baseline", 8.0, 0.9, 5e-4), row("timestep", 0.5, 0.8, 1e-2),
            row("timestep", 0.2, 2.0, 2e-2)]
    s = error_vs_time.summarize(rows)["c"]
    assert s["baseline"]["timestep"] == 5e-4 and not s["baseline_dt_0.002_stable"]
    assert s["speedup_same_error"] == pytest.approx(8.0 / 0.5)
    assert s["defaults_speedup"] == pytest.approx(4.0)
    assert s["defaults_error_ratio"] == pytest.approx(9.0)


def test_small_sweep_writes_rows(tmp_path):
    pairs = [("defaults", driving.PACKAGE_DEFAULTS),
             ("timestep", dataclasses.replace(driving.PACKAGE_DEFAULTS, timestep=5e-3,
                                              name=""))]
    rows = []
    for g, s in pairs:
        r = driving.run_driving("degree4", s, duration=0.3).row()
        r["group"] = g
        rows.append(r)
    assert all(r["stable"] for r in rows)
    # the larger step is cheaper (fewer steps) and not more accurate
    assert rows[1]["steps"] < rows[0]["steps"]
    assert rows[1]["max_error_deg"] >= rows[0]["max_error_deg"]
    paths = common.write_table(tmp_path, "error_vs_time", rows, error_vs_time.COLUMNS)
    assert len(paths["csv"].read_text().splitlines()) == 3


# ----------------------------------------------------------------------------- dof table
def test_dof_row_library_degree4():
    from origami.pattern import library

    r = dof_counts.dof_row("library", "degree4_vertex", library.degree4_vertex(),
                           {"library": "degree4_vertex", "params": {}})
    assert (r["V"], r["V_b"], r["V_i"], r["isometries"], r["predicted"]) == (5, 4, 1, 8, 8)
    assert r["match"] and r["sim_bar_modes"] == 8 and r["sim_soft_modes"] == 8


def test_dof_table_library(tmp_path):
    assert dof_counts.main(["-o", str(tmp_path), "--no-shared", "--max-sim-vertices",
                            "30"]) == 0
    rows = json.loads((tmp_path / "dof_counts.json").read_text())
    assert len(rows) == len(dof_counts.LIBRARY_CASES)
    for r in rows:
        assert r["isometries"] == r["predicted"], r
        if r.get("sim_bar_modes") is not None:
            assert r["sim_bar_modes"] == r["isometries"], r
            assert r["sim_soft_modes"] == r["planar_faces_isometries"], r
    folded = next(r for r in rows if r["pattern"] == "miura_ori 3x3 folded 30")
    assert not folded["flat"] and folded["isometries"] == folded["V_b"] + 3
    flat = next(r for r in rows if r["pattern"] == "miura_ori 3x3")
    assert flat["flat"] and flat["isometries"] == flat["V_b"] + flat["V_i"] + 3
    assert (tmp_path / "dof_counts.md").read_text().count("\n") == len(rows) + 4


@pytest.mark.skipif(not SHARED.is_dir(), reason="../shared/patterns not present")
def test_dof_rows_shared_patterns():
    items = {name: (cp, src) for name, cp, src in dof_counts.shared_patterns(SHARED)}
    assert "simpleVertex.svg" in items and "diagonal-cp.fold" in items
    for name in ("simpleVertex.svg", "diagonal-cp.fold", "waterbombBase.svg"):
        cp, src = items[name]
        r = dof_counts.dof_row("shared", name, cp, src)
        assert r["isometries"] == r["predicted"], r
        assert r["sim_bar_modes"] == r["isometries"], r


def test_dof_row_reports_load_errors():
    r = dof_counts.dof_row("shared", "bad.svg", ValueError("broken"), None)
    assert r["notes"] == "load failed: broken" and "isometries" not in r


# ----------------------------------------------------------------------------- validation
def test_validation_driving_rows_have_the_report_keys():
    rows, series = validation_results.driving_rows(["degree4_gen_b1"], duration=0.5)
    (r,) = rows
    for k in ("case", "max_error_deg", "rms_error_deg", "max_strain", "soft_modes",
              "predicted_isometries", "wall_time_s"):
        assert k in r
    assert r["stable"] and r["max_error_deg"] < 0.5
    assert r["soft_modes"] == r["predicted_isometries"] == 7  # folded single vertex
    s = series["degree4_gen_b1"]
    assert s["branch"] == 1 and np.asarray(s["measured_deg"]).shape[1] == 4


# ----------------------------------------------------------------------------- fold energy
@pytest.mark.parametrize("layout", ["single", "per_face"])
def test_mujoco_fold_torque_is_a_sine_law(layout):
    k, th0 = 2e-3, 60.0
    angles = np.array([-150.0, -60.0, 0.0, 30.0, 60.0, 120.0, 170.0])
    d = fold_energy.measure_fold_torque(k, th0, angles, layout=layout)
    np.testing.assert_allclose(d["angle_deg"], angles, atol=1e-9)
    a = np.radians(angles - th0)
    np.testing.assert_allclose(np.asarray(d["torque"]) / k, -np.sin(a), atol=1e-6)
    # ... which is the ideal spring only near the rest angle
    assert abs(d["torque"][-2] / k + a[-2]) > 0.1


def test_continuum_stiffness():
    from origami.sim.scene import MaterialSpec

    kappa = MaterialSpec().bending_rigidity
    assert fold_energy.card_fold_stiffness(2e-3, 0.1) == pytest.approx(kappa * 0.1 / 8e-3)


# ----------------------------------------------------------------------------- doctests
@pytest.mark.parametrize("module", [common, driving, error_vs_time, fold_energy],
                         ids=lambda m: m.__name__)
def test_doctests(module):
    import doctest

    res = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0
