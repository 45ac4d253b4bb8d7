"""Simulation and measurement: basic physics sanity, instability detection, main scene."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.special import ellipk

from origami.errors import SimulationError
from origami.kinematics.vertex import degree4_fold_angles
from origami.pattern.geometry import fold_angles as geometry_fold_angles
from origami.sim.run import Simulation, simulate
from origami.sim.scene import builtin_scene_path, load_scene

SQUARE = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}
SIDE = 0.1


def flap_scene(layout, **extra):
    """Unit square scaled to 10 cm, triangle (0, 2, 3) pinned, vertex 1 free: a hinge."""
    d = {"version": 1, "pattern": {"fold": SQUARE, "scale": SIDE},
         "joints": [{"vertices": [0, 2, 3], "type": "pinned"}],
         "sim": {"layout": layout, "record_rate": 2000}}
    d.update(extra)
    return load_scene(d)


@pytest.mark.parametrize("layout", ["single", "per_face"])
def test_free_crease_falls_like_a_hinge(layout):
    """The free flap is a point mass on rigid links: a simple pendulum of length h released
    horizontally reaches the vertical after T/4 = sqrt(h/g) K(sin^2 45 deg)."""
    sc = flap_scene(layout, sim={"layout": layout, "duration": 0.3, "timestep": 2.5e-4,
                                 "record_rate": 4000})
    res = simulate(sc)
    t, fa = res["time"], np.degrees(res["fold_angles"][:, 0])
    assert fa[0] == pytest.approx(0.0, abs=1e-9)
    h = SIDE / np.sqrt(2)
    t_quarter = np.sqrt(h / 9.81) * ellipk(0.5)
    k = int(np.argmax(np.abs(fa) >= 90.0))  # first sample at/after the vertical
    assert t[k] == pytest.approx(t_quarter, rel=0.02)
    # the fold hangs down: the flap (left triangle of edge 0 -> 2) fell below the sheet
    assert fa[k] < 0
    assert res.summary["max_edge_strain"] < 2e-3


@pytest.mark.parametrize("layout", ["single", "per_face"])
def test_fold_spring_period(layout):
    """A torsional spring k with rest 0: small oscillations at omega = sqrt(k / (m h^2))."""
    k = 1e-3
    sc = flap_scene(layout, gravity=[0, 0, 0],
                    folds={"default": {"model": "spring", "stiffness": k, "rest_angle": 0}},
                    shape={"fold_angles": {"4": 5}},
                    sim={"layout": layout, "duration": 0.6, "timestep": 2.5e-4,
                         "record_rate": 4000})
    sim = Simulation(sc)
    m1 = sim.built.masses[1]
    period = 2 * np.pi / np.sqrt(k / (m1 * (SIDE / np.sqrt(2)) ** 2))
    res = simulate(sc)
    t, fa = res["time"], res["fold_angles"][:, 0]
    down = t[1:][(fa[:-1] > 0) & (fa[1:] <= 0)]
    assert len(down) >= 2
    assert np.mean(np.diff(down)) == pytest.approx(period, rel=0.01)
    assert np.degrees(fa.max()) == pytest.approx(5.0, abs=1e-6)


def test_degree4_vertex_servo_tracks_rigid_theory():
    """A degree-4 vertex (60/120/120/60) with face 0 pinned, vertex 3 lifted by a z servo:
    the four measured fold angles stay on the rigid branch of the driven crease."""
    sectors = np.radians([60, 120, 120, 60])
    start = degree4_fold_angles(sectors, np.radians(30), driving_fold=1, branch=0)
    doc = {"version": 1,
           "pattern": {"library": "degree4_vertex",
                       "params": {"sector_angles": [60, 120, 120, 60], "radius": 0.1}},
           "shape": {"fold_angles": {str(i): float(np.degrees(a)) for i, a in
                                     enumerate(start)}},
           "material": {"face_rigidity": 100},
           "gravity": [0, 0, 0],
           "joints": [{"vertices": [0, 1, 2], "type": "pinned"}],
           "actuators": [{"name": "lift", "joint": "v3_z", "kp": 50,
                          "signal": {"type": "ramp", "to": 0.02, "end": 0.6}}],
           "sim": {"duration": 1.0, "record_rate": 50}}
    sim = Simulation(load_scene(doc))
    b = sim.built
    assert b.fold_edges.tolist() == [0, 1, 2, 3]
    np.testing.assert_allclose(sim.fold_angles(), start, atol=1e-9)
    x0 = sim.vertex_positions()
    sim.step(int(round(1.0 / sim.timestep)))
    x = sim.vertex_positions()
    assert x[3, 2] - x0[3, 2] == pytest.approx(0.02, abs=2e-3)
    measured = sim.fold_angles()
    # measurement = geometry.fold_angles of the positions
    tri = b.mesh.triangles
    np.testing.assert_allclose(
        measured, geometry_fold_angles(x, tri, b.mesh.pattern.edges_vertices[:4]), atol=1e-12)
    theory = degree4_fold_angles(sectors, measured[1], driving_fold=1, branch=0)
    assert abs(measured[1] - start[1]) > np.radians(5)  # it really moved
    np.testing.assert_allclose(np.degrees(measured), np.degrees(theory), atol=0.5)
    assert np.abs(sim.edge_strain()).max() < 1e-3


def test_instability_is_detected_not_returned():
    sc = flap_scene("single", folds={"default": {"model": "spring", "stiffness": 50.0,
                                                  "rest_angle": 90}},
                    sim={"timestep": 0.05, "integrator": "euler", "duration": 5.0})
    with pytest.raises(SimulationError) as info:
        simulate(sc)
    msg = str(info.value)
    assert info.value.step is not None and info.value.time is not None
    assert "step" in msg and "timestep" in msg


def test_simulation_api_controls_and_reset():
    sc = flap_scene("single", gravity=[0, 0, 0],
                    actuators=[{"name": "up", "joint": "v1_z", "kp": 20,
                                "signal": {"type": "constant", "value": 0.0}}])
    sim = Simulation(sc)
    sim.set_ctrl("up", 0.01)
    sim.step(500)
    assert sim.vertex_positions()[1, 2] == pytest.approx(0.01, abs=1e-3)
    sim.clear_ctrl("up")
    sim.reset()
    assert sim.time == 0.0 and sim.vertex_positions()[1, 2] == 0.0
    with pytest.raises(KeyError, match="no actuator named 'down'"):
        sim.set_ctrl("down", 1.0)


def test_main_scene_sphere_stays_on_the_sheet(tmp_path):
    sc = load_scene(builtin_scene_path())
    res = simulate(sc.replace(sim={"duration": 2.0}))
    ball = res["object_pos"][:, 0]
    x = res["positions"]
    top_x = x[:, [2, 3, 6, 7], 0]
    # inside the top of the table in x and y, above the lowest top vertex all the time
    assert np.all(ball[:, 0] > top_x.min(axis=1)) and np.all(ball[:, 0] < top_x.max(axis=1))
    assert np.all(np.abs(ball[:, 1]) < 0.04)
    assert np.all(ball[:, 2] > x[:, [4, 5], 2].min(axis=1))
    assert res.summary["max_edge_strain"] < 0.01
    # the sheet carries the ball's weight: mean contact force over the last second ~ m g
    late = res["time"] > res["time"][-1] - 1.0
    fz = res["contact_objects"][late, 0, 2].mean()
    assert fz == pytest.approx(sc.objects[0].mass * 9.81, rel=0.1)
    paths = res.save(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scene"] == "main_scene" and set(paths) >= {"results.npz", "summary.json"}
    with np.load(tmp_path / "results.npz") as z:
        assert z["positions"].shape == x.shape
    head = (tmp_path / "fold_angles.csv").read_text().splitlines()[0]
    assert head == "time,edge10_deg,edge11_deg,edge12_deg"
    assert not list(tmp_path.glob(".*tmp"))


def test_progress_bar_on_stderr(capsys):
    simulate(flap_scene("single", sim={"duration": 0.05}), progress=True)
    err = capsys.readouterr().err
    assert "100.0%" in err and err.endswith("\n")


# ----------------------------------------------------------------- issue 13: hardening
def test_start_shape_with_coincident_vertices_is_refused():
    """Vertex 1 moved onto vertex 0: edge 0 has zero rest length.  Before, the run went on
    and returned NaN fold angles / strain with exit 0."""
    from origami.errors import SceneError

    with pytest.raises(SceneError, match=r"edge 0 \(vertices 0-1\) has zero rest length"):
        simulate(flap_scene("single", shape={"vertices": {"1": [0, 0, 0]}},
                            sim={"duration": 0.01}))


def test_start_shape_collapsed_triangle_is_refused():
    """Vertex 1 put on the diagonal 0-2 (all edges non-zero): triangle (0, 1, 2) has no
    normal, so its fold angle would be NaN."""
    from origami.errors import SceneError

    with pytest.raises(SceneError, match="collapsed to a line"):
        simulate(flap_scene("single", shape={"vertices": {"1": [0.5, 0.5, 0]}},
                            sim={"duration": 0.01}))


def test_check_is_nan_safe(monkeypatch):
    """A NaN strain must fail the strain check (``NaN > max_strain`` is False)."""
    sim = Simulation(flap_scene("single"))
    sim.step(2)
    monkeypatch.setattr(sim, "edge_strain", lambda: np.array([0.0, np.nan, 0.0]))
    with pytest.raises(SimulationError, match=r"edge strain nan \(edge 1\)"):
        sim.check()


def test_nan_in_a_recorded_quantity_stops_the_run(monkeypatch):
    # (a record evaluates every dihedral in one call: NaN fold angles come from there)
    monkeypatch.setattr(Simulation, "_sheet_angles",
                        lambda self, x: (np.array([np.nan]), np.zeros(0)))
    with pytest.raises(SimulationError, match="fold angles became NaN"):
        simulate(flap_scene("single", sim={"duration": 0.01}))


def test_summary_json_is_strict_json(tmp_path):
    """No bare NaN/Infinity in summary.json: non-finite numbers are written as null."""
    from origami.sim.run import SimResult

    res = SimResult(data={"time": np.zeros(2)}, summary={"a": float("nan"), "b": [1.0, np.inf],
                                                         "c": np.float64(2.5)})
    res.save(tmp_path)

    def refuse(name):
        raise AssertionError(f"bare {name} in summary.json")

    doc = json.loads((tmp_path / "summary.json").read_text(), parse_constant=refuse)
    assert doc == {"a": None, "b": [1.0, None], "c": 2.5}


def test_warning_at_the_first_step_is_reported_at_once(capfd):
    """A NaN control warns at t = 0.  The record interval here is 10^6 steps; before, the
    check came only after it (seconds of stepping) and named step 1000000.  Now the first
    chunk is one step, the error names step 1 at t = 0, in one line, and MuJoCo's own
    "WARNING: ..." is not printed."""
    sc = flap_scene("single", gravity=[0, 0, 0],
                    actuators=[{"name": "up", "joint": "v1_z", "kp": 20}],
                    sim={"timestep": 1e-6, "record_rate": 1, "duration": 1.0})
    with pytest.raises(SimulationError) as info:
        simulate(sc, controls={"up": lambda t: float("nan")})
    assert info.value.step == 1 and info.value.time == 0.0
    msg = str(info.value)
    assert "bad ctrl" in msg and "\n" not in msg
    out, err = capfd.readouterr()
    assert "WARNING" not in out + err


def test_warning_after_many_steps_names_the_step_that_warned():
    """A control that turns huge at t = 0.0105 s gives MuJoCo's bad-acceleration reset (the
    state, time included, is reset): the error must name the step that warned and its
    time, not the time read after the reset (issue 13 item 9)."""
    dt = 1e-4
    sc = flap_scene("single", gravity=[0, 0, 0],
                    actuators=[{"name": "up", "joint": "v1_z", "kp": 20}],
                    sim={"timestep": dt, "record_rate": 1, "duration": 1.0})
    t_bad = 0.0105
    with pytest.raises(SimulationError) as info:
        simulate(sc, controls={"up": lambda t: 0.0 if t < t_bad else 1e9})
    step = info.value.step
    # the control is evaluated before each step at the time the step starts
    assert info.value.time == pytest.approx(t_bad, abs=1.5 * dt)
    assert step == pytest.approx(t_bad / dt + 1, abs=1.5)


def test_killed_rerun_is_detectable(tmp_path, monkeypatch):
    """Kill a second save right after the new results.npz lands: the folder then holds the
    new results.npz beside the old summary.json; read_results must refuse it."""
    import origami.sim.results as results
    from origami.errors import OrigamiError
    from origami.sim.run import read_results

    sc = flap_scene("single", sim={"duration": 0.02})
    first = simulate(sc)
    first.save(tmp_path)
    data, summary = read_results(tmp_path)
    assert summary["steps"] == first.summary["steps"]
    np.testing.assert_array_equal(data["time"], first["time"])
    second = simulate(sc.replace(sim={"duration": 0.04}))
    real = results.atomic_output
    written = []

    def killing(path, *a, **k):
        if written:  # results.npz is done: the process dies before summary.json
            raise KeyboardInterrupt
        written.append(path)
        return real(path, *a, **k)

    monkeypatch.setattr(results, "atomic_output", killing)
    with pytest.raises(KeyboardInterrupt):
        second.save(tmp_path)
    monkeypatch.setattr(results, "atomic_output", real)
    assert (tmp_path / "results.npz").is_file() and (tmp_path / "summary.json").is_file()
    with pytest.raises(OrigamiError, match="did not finish"):
        read_results(tmp_path)
    second.save(tmp_path)
    assert read_results(tmp_path)[1]["steps"] == second.summary["steps"]
    # a file swapped from another run is caught by the manifest's checksums
    first.save(tmp_path / "other")
    (tmp_path / "other" / "summary.json").replace(tmp_path / "summary.json")
    with pytest.raises(OrigamiError, match="mixed set"):
        read_results(tmp_path)
