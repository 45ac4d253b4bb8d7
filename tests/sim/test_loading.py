"""Quasi-static loading through the MuJoCo simulator: a single fold pushed by a servo and by
a motor against the analytic moment balance, the quasi-static check, the record's files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from origami.errors import SimulationError
from origami.sim.loading import quasi_static_load, smooth_ramp
from origami.sim.scene import _SQUARE_FOLD

K = 1.0  # fold spring, N m / rad (stiff against the light sheet: quasi-static in 1 s)
H = np.sqrt(0.5)  # distance of vertex 1 from the fold 0-2 of the unit square


def _scene(kind, **act):
    return {"version": 1, "pattern": {"fold": _SQUARE_FOLD}, "gravity": [0, 0, 0],
            "material": {"density": 8.0},
            "folds": {"default": {"model": "spring", "stiffness": K}},
            "joints": [{"vertices": [0, 2, 3], "type": "pinned"}],
            "actuators": [{"name": "push", "joint": "v1_z", "type": kind, **act}],
            "sim": {"duration": 1.0}}


def _rho(x):
    # flap (0, 1, 2) turned about the diagonal 0-2: height of vertex 1 over its arm
    return np.arcsin(np.clip(x[1, 2] / H, -1, 1))


def test_displacement_control_reaction_balances_the_fold_spring():
    rec = quasi_static_load(_scene("position", kp=200.0), ["push"], amplitude=0.3,
                            ramp_time=3.0, hold_time=0.3)
    assert rec.quasi_static["ok"], rec.quasi_static
    rho = np.array([_rho(x) for x in rec.positions])
    # moment about the fold: F_z times the horizontal arm h cos(rho) balances the spring's
    # moment, k sin(rho) (the MuJoCo sheet's springs store k (1 - cos), origami.sim.build)
    hold = rec.time > 3.05
    expect = K * np.sin(rho) / (H * np.cos(rho))
    np.testing.assert_allclose(rec.force[hold, 0], expect[hold], rtol=1e-3)
    # along the ramp the force exceeds the static one by a viscous part (servo damping and
    # the soft constraints' damping): it halves when the ramp is twice as slow
    mid = np.argmin(np.abs(rec.time - 1.5))
    excess = rec.force[mid, 0] - expect[mid]
    slow = quasi_static_load(_scene("position", kp=200.0), ["push"], amplitude=0.3,
                             ramp_time=6.0, hold_time=0.0)
    i = np.argmin(np.abs(slow.time - 3.0))  # the same ramp fraction
    rho_s = _rho(slow.positions[i])
    excess_slow = slow.force[i, 0] - K * np.sin(rho_s) / (H * np.cos(rho_s))
    assert 0 < excess < 0.06 * expect[mid]
    np.testing.assert_allclose(excess_slow / excess, 0.5, atol=0.1)
    np.testing.assert_allclose(rec.displacement[-1, 0], rec.positions[-1][1, 2], atol=1e-9)
    # the driver's work is the fold's elastic energy k (1 - cos rho), within the damping loss
    np.testing.assert_allclose(rec.work[-1], K * (1 - np.cos(rho[-1])), rtol=0.04)


def test_reaction_follows_the_static_law_along_the_ramp_and_force_leads_by_kp_dt_v():
    """The sheet's reaction on the driven joint matches the static moment balance during the
    ramp (to 1e-3), while ``actuator_force`` leads it by ``kp dt dq/dt`` (module notes)."""
    kp = 200.0
    rec = quasi_static_load(_scene("position", kp=kp), ["push"], amplitude=0.3,
                            ramp_time=3.0, hold_time=0.3)
    rho = np.array([_rho(x) for x in rec.positions])
    expect = K * np.sin(rho) / (H * np.cos(rho))
    ramp = (rec.time > 0.3) & (rec.time < 2.7)
    np.testing.assert_allclose(rec.reaction[ramp, 0], expect[ramp], rtol=1e-3,
                               atol=1e-3 * expect.max())
    v = np.gradient(rec.displacement[:, 0], rec.time)
    lead = kp * rec.quasi_static["timestep_s"] * v
    # "about": measured within 10 % over the ramp (the rest is the driven vertex's inertia and
    # the servo's kv acting on the step's velocity change)
    np.testing.assert_allclose((rec.force - rec.reaction)[ramp, 0], lead[ramp], rtol=0.15,
                               atol=0.02 * lead[ramp].max())
    hold = rec.time > 3.05
    np.testing.assert_allclose(rec.reaction[hold, 0], rec.force[hold, 0], rtol=1e-4)
    assert rec.units["reaction"] == "N" and "push_reaction_N" in rec.columns()


def test_force_control_turns_the_fold_to_the_analytic_angle():
    F = 1.0
    rec = quasi_static_load(_scene("motor"), ["push"], amplitude=F, mode="force",
                            ramp_time=1.5, hold_time=1.0)
    rho = _rho(rec.positions[-1])
    np.testing.assert_allclose(rec.force[-1, 0], F, rtol=1e-9)
    from scipy.optimize import brentq
    expect = brentq(lambda r: K * np.sin(r) - F * H * np.cos(r), 0, np.pi / 2)
    # undamped hinge: what is left of the ramp's oscillation is the error
    np.testing.assert_allclose(rho, expect, rtol=0.05)


def test_fast_loading_is_flagged_and_refused_on_request():
    fast = dict(amplitude=0.3, ramp_time=0.004, hold_time=0.02, ke_fraction=1e-3)
    rec = quasi_static_load(_scene("position", kp=200.0), ["push"], **fast)
    assert not rec.quasi_static["ok"] and rec.quasi_static["max_ratio"] > 1e-3
    with pytest.raises(SimulationError, match="not quasi-static.*ramp_time"):
        quasi_static_load(_scene("position", kp=200.0), ["push"], require=True, **fast)


def test_wrong_actuators_are_refused():
    with pytest.raises(SimulationError, match="no actuator named 'pull'"):
        quasi_static_load(_scene("motor"), ["pull"], amplitude=1.0)
    with pytest.raises(SimulationError, match="needs 'position'"):
        quasi_static_load(_scene("motor"), ["push"], amplitude=1.0)


def test_record_saves_csv_and_json(tmp_path):
    rec = quasi_static_load(_scene("position", kp=200.0), ["push"], amplitude=0.05,
                            ramp_time=0.3, hold_time=0.0)
    p = rec.save(tmp_path / "fd.csv")
    head = p.read_text().splitlines()[0].split(",")
    assert "total_force_N" in head and "mean_displacement_m" in head
    data = np.loadtxt(p, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, head.index("total_force_N")], rec.total_force,
                               rtol=1e-10, atol=1e-15)
    doc = json.loads(rec.save(tmp_path / "fd.json").read_text())
    assert doc["units"]["force"] == "N" and doc["mode"] == "displacement"
    assert doc["quasi_static"]["ok"] in (True, False)
    np.testing.assert_allclose(smooth_ramp([0.0, 0.25, 1.0]), [0.0, 0.15625, 1.0])


def _loading_scene(**loading):
    doc = _scene("position", kp=200.0)
    doc["loading"] = {"actuators": ["push"], "amplitude": 0.3, "ramp_time": 3.0,
                      "hold_time": 0.3, "ke_fraction": 0.01, **loading}
    return doc


def test_scene_loading_section_round_trips_and_gives_the_spring_law(tmp_path):
    from origami.sim.loading import RECORD_FILES, run_scene_loading
    from origami.sim.scene import dump_scene, load_scene, scene_to_dict

    path = dump_scene(load_scene(_loading_scene()), tmp_path / "fold.toml")
    scene = load_scene(path)
    assert scene.loading.actuators == ("push",) and scene.loading.require is True
    again = load_scene(scene_to_dict(scene))
    assert again == scene and again.loading == scene.loading
    rec = run_scene_loading(path, tmp_path / "out")
    assert rec.quasi_static["ok"] and rec.quasi_static["max_ratio"] <= 0.01
    # the force-displacement curve of the hold: F = k sin(rho) / (h cos(rho)) with
    # rho = asin(d / h), d the measured displacement of vertex 1 (lever arm h = 1/sqrt 2)
    hold = rec.time > 3.05
    rho = np.arcsin(rec.displacement[hold, 0] / H)
    np.testing.assert_allclose(rec.force[hold, 0], K * np.tan(rho) / H, rtol=1e-3)
    # small displacements: the linear stiffness k / h^2 (2 N/m here), within the servo lag
    assert 0.25 < rec.displacement[-1, 0] < 0.3
    csv, js = (tmp_path / "out" / f for f in RECORD_FILES)
    doc = json.loads(js.read_text())
    assert doc["units"] == {"time": "s", "displacement": "m", "force": "N", "kinetic": "J",
                            "work": "J", "target": "m", "reaction": "N"}
    assert doc["loading"]["amplitude"] == 0.3 and doc["quasi_static"]["ok"] is True
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    head = csv.read_text().splitlines()[0].split(",")
    np.testing.assert_allclose(data[:, head.index("push_force_N")], rec.force[:, 0],
                               rtol=1e-10, atol=1e-15)
    # explicit arguments override the section
    short = quasi_static_load(scene, amplitude=0.05, ramp_time=1.0, hold_time=0.0, samples=20)
    assert 20 <= len(short.time) <= 22
    # the last control was set one step (2e-4 s) before the ramp's end: 3 (dt/T)^2 short
    np.testing.assert_allclose(short.target[-1, 0], 0.05, rtol=1e-6)


def test_scene_loading_section_is_checked_on_load_and_run(tmp_path):
    from origami.errors import SceneError
    from origami.sim.loading import run_scene_loading
    from origami.sim.scene import load_scene

    bad = [({"actuators": ["pull"]}, r"loading.actuators\[0\]: no actuator named 'pull'"),
           ({"mode": "force"}, "force loading drives motor actuators"),
           ({"actuators": []}, "at least one name"),
           ({"ke_fraction": 0}, "loading.ke_fraction"),
           ({"ramp_time": -1}, "loading.ramp_time")]
    for change, message in bad:
        with pytest.raises(SceneError, match=message):
            load_scene(_loading_scene(**change))
    from origami.sim.scene import apply_overrides

    doc = apply_overrides(_loading_scene(), {"loading.amplitude": 0.2})
    assert load_scene(doc).loading.amplitude == 0.2
    with pytest.raises(SceneError, match="loading.ramp_time"):
        apply_overrides(_loading_scene(), {"loading.ramp_time": 0})
    with pytest.raises(SceneError, match="loading.amplitude"):
        doc = _loading_scene()
        del doc["loading"]["amplitude"]
        load_scene(doc)
    with pytest.raises(SceneError, match="no loading section"):
        run_scene_loading(_scene("position", kp=200.0), tmp_path)
    with pytest.raises(SceneError, match="no loading section"):
        quasi_static_load(_scene("position", kp=200.0))
    # a fast ramp with require = true: refused, nothing written
    fast = _loading_scene(ramp_time=0.004, hold_time=0.02, ke_fraction=1e-3)
    with pytest.raises(SimulationError, match="not quasi-static"):
        run_scene_loading(fast, tmp_path / "fast")
    assert not (tmp_path / "fast").exists() or not any((tmp_path / "fast").iterdir())
    rec = run_scene_loading({**fast, "loading": {**fast["loading"], "require": False}},
                            tmp_path / "kept")
    assert not rec.quasi_static["ok"]
    assert json.loads((tmp_path / "kept" / "force_displacement.json").read_text())[
        "quasi_static"]["ok"] is False


def test_origami_simulate_runs_the_loading_section_and_writes_fields(tmp_path, capsys):
    """``origami simulate scene --fields`` on a scene with a loading section: the
    force-displacement files (units in the names), where they are, and the fields of the
    loaded fold against the hand geometry (fold angle rho = asin(z1 / h), moment k sin rho)."""
    from origami.cli import main
    from origami.sim.scene import dump_scene, load_scene

    path = dump_scene(load_scene(_loading_scene(amplitude=0.2, ramp_time=2.0,
                                                hold_time=0.2, samples=40)),
                      tmp_path / "fold.toml")
    out = tmp_path / "run"
    assert main(["simulate", str(path), "-o", str(out), "--no-render", "--fields"]) == 0
    text = capsys.readouterr().out
    csv = out / "force_displacement.csv"
    assert str(csv) in text and "quasi-static" in text and "N" in text
    head = csv.read_text().splitlines()[0].split(",")
    assert head[:3] == ["time_s", "mean_displacement_m", "total_force_N"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    d, f = data[-1, head.index("push_displacement_m")], data[-1, head.index("push_force_N")]
    rho = np.arcsin(d / H)
    np.testing.assert_allclose(f, K * np.tan(rho) / H, rtol=2e-3)
    assert json.loads((out / "force_displacement.json").read_text())["units"]["force"] == "N"
    meshio = pytest.importorskip("meshio")
    last = meshio.read(out / "fields_final.vtu")
    np.testing.assert_allclose(last.points[1, 2], d, atol=1e-9)
    angle = abs(last.cell_data["fold_angle"][1][0])
    np.testing.assert_allclose(angle, rho, atol=1e-6)
    np.testing.assert_allclose(abs(last.cell_data["fold_moment"][1][0]), K * np.sin(rho),
                               atol=1e-6)
    assert np.abs(last.cell_data["strain_max"][0]).max() < 1e-3  # near-inextensible sheet
    with meshio.xdmf.TimeSeriesReader(str(out / "fields.xdmf")) as r:
        r.read_points_cells()
        assert r.num_steps == len(data)
    # the JSON summary says the same
    assert main(["simulate", str(path), "-o", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["units"]["force"] == "N" and doc["files"]["force_displacement.csv"] == str(csv)
