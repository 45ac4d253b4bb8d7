"""Scene loading and validation: every wrong value names its key path."""

from __future__ import annotations

import json

import pytest

from origami.errors import SceneError
from origami.sim.scene import (
    Signal,
    builtin_scene_path,
    load_scene,
    scene_to_dict,
)

SQUARE = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}


def doc(**extra):
    d = {"version": 1, "pattern": {"fold": SQUARE}}
    d.update(extra)
    return d


@pytest.mark.parametrize(
    "extra, key, phrase",
    [
        ({"version": 2}, "version", "must be 1"),
        ({"bogus": 1}, "bogus", "unknown key"),
        ({"sim": {"timestep": -1}}, "sim.timestep", "(0, 1]"),
        ({"sim": {"timestep": "fast"}}, "sim.timestep", "auto"),
        ({"sim": {"integrator": "implicitfast"}}, "sim.integrator", "discrete"),
        ({"sim": {"solver": "PGS"}}, "sim.solver", "CG"),
        ({"sim": {"layout": "faces"}}, "sim.layout", "per_face"),
        ({"sim": {"record": ["positions", "vorticity"]}}, "sim.record[1]", "fold_angles"),
        ({"material": {"poisson": 0.5}}, "material.poisson", "[0, 0.5)"),
        ({"material": {"young": 0}}, "material.young", "(0, 1e+13]"),
        ({"material": {"face_rigidity": 0.5}}, "material.face_rigidity", "[1, 1e+06]"),
        ({"joints": [{"vertex": 1, "type": "pinned"}, {"vertex": 2, "axis": [0, 0, 0]}]},
         "joints[1].axis", "non-zero"),
        ({"joints": [{"vertex": 1, "axes": "xw"}]}, "joints[0].axes", "xyz"),
        ({"joints": [{"vertex": 9, "type": "pinned"}]}, "joints[0].vertex", "0..3"),
        ({"joints": [{"vertices": [1, 1], "type": "pinned"}]}, "joints[0].vertices[1]",
         "already"),
        ({"joints": [{"vertex": 1, "type": "pinned", "axes": "x"}]}, "joints[0].axes",
         "slide"),
        ({"actuators": [{"joint": "v0_x", "type": "position"}]}, "actuators[0].kp", "required"),
        ({"actuators": [{"joint": "v0_x", "kp": -3}]}, "actuators[0].kp", "> 0"),
        ({"vertices": "pinned", "actuators": [{"joint": "v0_x", "kp": 3}]},
         "actuators[0].joint", "pinned"),
        ({"actuators": [{"joint": "v0_x", "kp": 3, "ctrlrange": [1, 0]}]},
         "actuators[0].ctrlrange", "lo < hi"),
        ({"actuators": [{"joint": "v0_x", "kp": 3, "signal": {"type": "piecewise",
                                                                "times": [0, 1, 1],
                                                                "values": [0, 1, 2]}}]},
         "actuators[0].signal.times", "increasing"),
        ({"actuators": [{"joint": "v0_x", "kp": 3, "signal": {"type": "sine"}}]},
         "actuators[0].signal.amplitude", "required"),
        ({"actuators": [{"joint": "v0_x", "kp": 1}, {"joint": "v1_x", "kp": 1,
                                                      "name": "act0"}]},
         "actuators[1].name", "duplicate"),
        ({"objects": [{"shape": "sphere", "size": [-1], "mass": 1}]}, "objects[0].size[0]",
         "sphere radius must be a finite number in (0, 1e+06]"),
        ({"objects": [{"shape": "cone", "size": [1], "mass": 1}]}, "objects[0].shape",
         "sphere"),
        ({"objects": [{"shape": "sphere", "size": [1]}]}, "objects[0].mass", "required"),
        ({"objects": [{"name": "ground", "shape": "sphere", "size": [1], "mass": 1}]},
         "objects[0].name", "other than"),
        ({"folds": {"default": {"model": "spring"}}}, "folds.default.stiffness", "required"),
        ({"folds": {"default": {"model": "free", "stiffness": 1}}}, "folds.default.stiffness",
         "free"),
        ({"folds": {"edges": {"0": {"model": "free"}}}}, "folds.edges.0", "fold edge"),
        ({"folds": {"edges": {"4": {"rest_angle": 200, "stiffness": 1}}}},
         "folds.edges.4.rest_angle", "[-180, 180]"),
        ({"shape": {"vertices": {"7": [0, 0, 0]}}}, "shape.vertices.7", "0..3"),
        ({"shape": {"vertices": {"1": [0, 0]}}}, "shape.vertices.1", "3 numbers"),
        ({"gravity": [0, 0, float("nan")]}, "gravity[2]", "number"),
        ({"contact": {"self_collision": "maybe"}}, "contact.self_collision", "bvh"),
    ],
)
def test_wrong_values_name_key_path(extra, key, phrase):
    with pytest.raises(SceneError) as info:
        load_scene(doc(**extra))
    assert info.value.key == key, str(info.value)
    assert phrase in str(info.value)


def test_pattern_sources(tmp_path):
    with pytest.raises(SceneError, match="exactly one"):
        load_scene({"version": 1, "pattern": {}})
    with pytest.raises(SceneError, match="unknown pattern 'nope'"):
        load_scene({"version": 1, "pattern": {"library": "nope"}})
    with pytest.raises(SceneError) as info:
        load_scene({"version": 1, "pattern": {"library": "degree4_vertex",
                                              "params": {"sides": 3}}})
    assert info.value.key == "pattern.params.sides"
    s = load_scene({"version": 1, "pattern": {"library": "degree4_vertex",
                                              "params": {"radius": 0.1}}})
    assert s.pattern.num_vertices == 5
    # a relative pattern file next to a TOML scene
    (tmp_path / "sq.fold").write_text(json.dumps(SQUARE))
    (tmp_path / "s.toml").write_text('version = 1\n[pattern]\nfile = "sq.fold"\n'
                                     '[sim]\nduration = 0.5\n')
    s = load_scene(tmp_path / "s.toml")
    assert s.pattern.num_vertices == 4 and s.sim.duration == 0.5 and s.name == "s"
    with pytest.raises(SceneError, match="no such file"):
        load_scene({"version": 1, "pattern": {"file": "missing.fold"}},
                   base_dir=str(tmp_path))
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(SceneError, match="not valid JSON"):
        load_scene(tmp_path / "bad.json")


def test_round_trip_main_scene():
    s = load_scene(builtin_scene_path())
    d = scene_to_dict(s)
    s2 = load_scene(json.loads(json.dumps(d)))
    assert scene_to_dict(s2) == d
    assert s2 == s  # frozen dataclass equality (the pattern is compared by its source)


def test_signals():
    assert Signal("constant", {"value": 2.5})(10.0) == 2.5
    r = Signal("ramp", {"from": 1.0, "to": 3.0, "start": 1.0, "end": 2.0})
    assert [r(t) for t in (0.0, 1.5, 5.0)] == [1.0, 2.0, 3.0]
    p = Signal("piecewise", {"times": [0.0, 1.0, 2.0], "values": [0.0, 1.0, 0.0],
                             "interp": "step"})
    assert [p(t) for t in (0.5, 1.0, 1.5, 9.0)] == [0.0, 1.0, 1.0, 0.0]
    s = Signal("sine", {"amplitude": 1.0, "frequency": 1.0, "phase": 90.0, "offset": 1.0,
                        "start": 1.0})
    assert s(0.5) == 1.0 and s(1.0) == pytest.approx(2.0, abs=1e-12)


def test_callable_controls_replace_signal():
    s = load_scene(doc(actuators=[{"joint": "v1_z", "kp": 5, "name": "lift"}]),
                   controls={"lift": lambda t: 2 * t})
    assert s.actuators[0].signal(0.25) == 0.5
    with pytest.raises(SceneError, match="no actuator named 'nope'"):
        load_scene(doc(), controls={"nope": abs})
    with pytest.raises(SceneError, match="callable"):
        scene_to_dict(s)
