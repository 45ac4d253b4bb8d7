"""Metrics: the registry (metrics named in files, defined in code), contact and lift-off."""

from __future__ import annotations

import types

import numpy as np
import pytest

from origami.studies import metrics as M
from origami.studies.errors import StudyError
from origami.studies.runner import execute, make_task, run_study
from origami.studies.spec import load_study

G = 9.81
MASS = 0.01
RADIUS = 0.01


def drop_scene(height: float, x: float = 0.05, duration: float = 0.3) -> dict:
    """A sphere released ``height`` above a pinned flat sheet (or beside it, ``x``)."""
    return {"version": 1, "pattern": {"library": "single_crease",
                                      "params": {"width": 0.1, "height": 0.05}},
            "vertices": "pinned", "folds": {"default": {"model": "free"}},
            "objects": [{"name": "ball", "shape": "sphere", "size": [RADIUS], "mass": MASS,
                         "pos": [x, 0.025, RADIUS + 2e-4 + height]}],
            "sim": {"duration": duration, "record_rate": 500}}


def _row(scene, metrics):
    st = load_study({"study": 1, "scene": scene, "metrics": metrics, "record": False,
                     "parameters": {"d": {"path": "sim.duration",
                                          "values": [scene["sim"]["duration"]]}}})
    row = execute(make_task(st, st.runs()[0]))["row"]
    assert row["status"] == "ok", row["error"]
    return row


def test_dropped_sphere_contact_and_impulse_balance():
    h, duration = 0.02, 0.3
    row = _row(drop_scene(h, duration=duration), ["objects", "contact"])
    # in free fall for sqrt(2 h / g), then in contact to the end
    t_fall = np.sqrt(2 * h / G)
    assert row["ball_contact_fraction"] == pytest.approx(1 - t_fall / duration, abs=0.03)
    # at rest at the start and at the end: the contact impulse equals the weight's, so
    # the time-averaged contact force is the weight m g (whatever the impact did)
    assert row["ball_contact_mean_N"] == pytest.approx(MASS * G, rel=0.03)
    assert row["ball_contact_max_N"] > 2 * MASS * G  # the impact
    assert row["ball_stays_on_sheet"] is True and row["ball_on_sheet_fraction"] == 1.0
    assert row["ball_liftoff_s"] == 0.0 and row["ball_first_liftoff_s"] is None


def test_sphere_beside_the_sheet_falls_off():
    row = _row(drop_scene(0.0, x=0.2, duration=0.1), ["objects", "contact"])
    assert row["ball_on_sheet_fraction"] == 0.0 and row["ball_stays_on_sheet"] is False
    assert row["ball_contact_fraction"] == 0.0 and row["ball_contact_max_N"] == 0.0
    assert row["ball_liftoff_s"] is None  # never touched
    assert row["ball_min_z"] < -0.01  # no ground: it fell


def test_liftoff_times_from_a_known_force_history():
    # contact on [0.1, 0.3), off on [0.3, 0.5), on again to the end: lift-off 0.2 s at 0.3 s
    t = np.round(np.arange(0, 1.0001, 0.01), 10)
    f = np.where((t >= 0.1) & ((t < 0.3) | (t >= 0.5)), MASS * G, 0.0)
    s = len(t)
    data = {"time": t, "contact_objects": np.stack([np.zeros(s), np.zeros(s), f], 1)[:, None],
            "object_pos": np.tile([0.05, 0.025, 0.02], (s, 1))[:, None],
            "positions": np.tile(np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0],
                                           [0, 0.05, 0.0]]), (s, 1, 1))}
    scene = {"gravity": [0, 0, -G], "objects": [{"name": "ball", "mass": MASS}]}
    out = M.METRICS["contact"].compute(types.SimpleNamespace(data=data),
                                       M.MetricContext(scene=scene))
    assert out["ball_first_liftoff_s"] == pytest.approx(0.3, abs=1e-12)
    assert out["ball_liftoff_s"] == pytest.approx(0.2, abs=1e-9)
    assert out["ball_contact_fraction"] == pytest.approx((20 + 51) / 101, abs=1e-12)
    assert out["ball_stays_on_sheet"] is True


def test_a_registered_metric_is_named_in_the_study(tmp_path):
    @M.register_metric("tip_lowest_z", needs=("positions",),
                       columns=lambda base, base_dir: ["tip_lowest_z"])
    def tip(result, ctx):
        return {"tip_lowest_z": float(result.data["positions"][:, :, 2].min())}

    try:
        scene = drop_scene(0.0, duration=0.05)
        scene["vertices"] = "free"
        scene["joints"] = [{"vertices": [0, 1], "type": "pinned"}]
        scene.pop("objects")
        doc = {"study": 1, "scene": scene, "metrics": ["strain", "tip_lowest_z"],
               "record": False, "parameters": {"g": {"path": "gravity[2]",
                                                     "values": [-9.81, -1.0]}}}
        res = run_study(doc, tmp_path / "o")
        z = [r["tip_lowest_z"] for r in res.rows]
        assert z[0] < z[1] < 0  # the free flap sags more under more gravity
        # the optimiser sees the column on load
        load_study({**doc, "parameters": {"g": {"path": "gravity[2]", "range": [-9.81, -1]}},
                    "optimize": {"objective": "tip_lowest_z", "budget": 4, "popsize": 4}})
        with pytest.raises(ValueError, match="already registered"):
            M.register_metric("tip_lowest_z")(lambda r, c: {})
    finally:
        M.METRICS.pop("tip_lowest_z", None)
    with pytest.raises(StudyError, match=r"metrics\[1\].*register_metric"):
        load_study(doc)


def test_a_file_cannot_name_code():
    with pytest.raises(StudyError, match=r"metrics\[0\]: unknown metric 'os.system'"):
        load_study({"study": 1, "scene": drop_scene(0.0), "metrics": ["os.system"]})
    with pytest.raises(StudyError, match="needs rigid objects"):
        scene = drop_scene(0.0)
        scene.pop("objects")
        load_study({"study": 1, "scene": scene, "metrics": ["contact"]})


def test_contact_metric_separates_the_sheet_from_the_ground():
    """Two spheres at rest: ``ball`` on the pinned sheet (z = 0), ``rock`` beside it on the
    ground 5 cm below.  Each one's contact force is its weight m g, from the sheet for the
    ball and from the ground for the rock, and never from the other partner."""
    scene = drop_scene(0.0, duration=0.3)
    scene["ground"] = {"height": -0.05}
    scene["objects"].append({"name": "rock", "shape": "sphere", "size": [RADIUS],
                             "mass": 2 * MASS, "pos": [0.3, 0.025, -0.05 + RADIUS + 2e-4]})
    row = _row(scene, ["objects", "contact"])
    w = {"ball": MASS * G, "rock": 2 * MASS * G}
    # at rest from (almost) the start: time-averaged force = weight (impulse balance)
    assert row["ball_sheet_contact_mean_N"] == pytest.approx(w["ball"], rel=0.03)
    assert row["rock_ground_contact_mean_N"] == pytest.approx(w["rock"], rel=0.03)
    assert row["ball_ground_contact_max_N"] == 0.0 and row["ball_ground_contact_fraction"] == 0
    assert row["rock_sheet_contact_max_N"] == 0.0 and row["rock_sheet_contact_fraction"] == 0
    for n in w:  # the parts add up to the total
        part = row[f"{n}_sheet_contact_mean_N"] + row[f"{n}_ground_contact_mean_N"]
        assert part == pytest.approx(row[f"{n}_contact_mean_N"], rel=1e-9)
    assert row["ball_stays_on_sheet"] is True and row["rock_stays_on_sheet"] is False
    assert row["ball_sheet_contact_fraction"] > 0.95 and row["rock_ground_contact_fraction"] > 0.95


def test_contact_split_is_none_for_results_recorded_without_it():
    t = np.linspace(0, 1, 11)
    s = len(t)
    data = {"time": t, "contact_objects": np.tile([0, 0, MASS * G], (s, 1))[:, None],
            "object_pos": np.tile([0.05, 0.025, 0.02], (s, 1))[:, None],
            "positions": np.tile(np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0]]),
                                 (s, 1, 1))}
    out = M.METRICS["contact"].compute(types.SimpleNamespace(data=data), M.MetricContext(
        scene={"gravity": [0, 0, -G], "objects": [{"name": "ball", "mass": MASS}]}))
    assert out["ball_sheet_contact_max_N"] is None and out["ball_ground_contact_fraction"] is None
    assert out["ball_stays_on_sheet"] is True  # the total force decides without the split
