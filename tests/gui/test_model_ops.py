"""Design edits added for 3D dragging, per-edge fold models, mesh objects and TOML scenes."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from origami.gui.state import Design, DesignError
from origami.pattern.model import CreasePattern
from origami.sim.scene import load_scene, scene_to_dict


def folded_square() -> Design:
    return Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
                                [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
                                faces_vertices=[[0, 1, 2], [0, 2, 3]]))


# ------------------------------------------------------------------ 3D dragging
def _closest_on_axis_brute(b, a, o, d):
    """Point b + t a nearest to the ray o + s d, by dense sampling then refinement."""
    def dist(t):
        p = b + t * a
        s = max(float((p - o) @ d), 0.0)
        return float(np.linalg.norm(o + s * d - p))

    ts = np.linspace(-10, 10, 20001)
    t0 = ts[int(np.argmin([dist(t) for t in ts]))]
    ts = np.linspace(t0 - 1e-3, t0 + 1e-3, 2001)
    return b + ts[int(np.argmin([dist(t) for t in ts]))] * a


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_drag_along_an_axis_is_the_axis_point_nearest_the_ray(axis):
    rng = np.random.default_rng(3)
    for _ in range(5):
        d = folded_square()
        o = rng.normal(size=3) * 3 + np.array([0, -4, 3])
        target = rng.uniform(-0.5, 1.5, size=3)
        ray = target - o
        r = d.apply({"op": "drag_position", "id": 3, "origin": o.tolist(),
                     "direction": ray.tolist(), "constraint": axis})
        pos = np.array(r["pos"])
        a = np.eye(3)["xyz".index(axis)]
        b = np.array([0.0, 1.0, 0.0])
        # stays on the axis line through the vertex
        off = pos - b
        np.testing.assert_allclose(off - (off @ a) * a, 0.0, atol=1e-12)
        ref = _closest_on_axis_brute(b, a, o, ray / np.linalg.norm(ray))
        np.testing.assert_allclose(pos, ref, atol=2e-6)
        assert d.doc["vertices"][3]["pos"] == r["pos"]
        # the other vertices keep following the blueprint
        assert all(d.doc["vertices"][v]["pos"] is None for v in (0, 1, 2))


def test_drag_in_the_view_plane_meets_the_ray_and_the_plane():
    d = folded_square()
    o = np.array([0.3, -3.0, 2.0])
    n = np.array([0.0, 1.0, -0.5])
    direction = np.array([0.2, 1.0, -0.6])
    r = d.apply({"op": "drag_position", "id": 2, "origin": o.tolist(),
                 "direction": direction.tolist(), "constraint": "plane",
                 "normal": n.tolist()})
    p = np.array(r["pos"])
    b = np.array([1.0, 1.0, 0.0])
    assert float((p - b) @ n) == pytest.approx(0.0, abs=1e-12)
    u = (p - o) / np.linalg.norm(p - o)
    np.testing.assert_allclose(u, direction / np.linalg.norm(direction), atol=1e-12)


def test_drag_from_the_shown_position_snap_and_undo():
    d = folded_square()
    d.apply({"op": "set_settings", "grid": 0.25})
    # the page shows vertex 3 folded up at (0.5, 0.5, 0.7071) and drags it along z
    shown = [0.5, 0.5, math.sqrt(0.5)]
    r = d.apply({"op": "drag_position", "id": 3, "origin": [0.5, -3, 0.62],
                 "direction": [0, 1, 0], "constraint": "z", "from": shown, "snap": True})
    assert r["pos"] == [0.5, 0.5, 0.5]
    d.apply({"op": "undo"})
    assert d.doc["vertices"][3]["pos"] is None


@pytest.mark.parametrize("req, msg", [
    ({"constraint": "z", "direction": [0, 0, -1], "origin": [0, 1, 5]}, "looks along the z"),
    ({"constraint": "plane", "normal": [0, 0, 1], "direction": [1, 0, 0],
      "origin": [0, 0, 1]}, "parallel to the drag plane"),
    ({"constraint": "plane", "normal": [0, 0, 1], "direction": [0, 0, 1],
      "origin": [0, 0, 1]}, "behind the camera"),
    ({"constraint": "w", "direction": [0, 0, 1], "origin": [0, 0, 1]}, "'constraint' = 'w'"),
    ({"constraint": "z", "direction": [0, 0, 0], "origin": [0, 0, 1]}, "zero vector"),
    ({"constraint": "z", "direction": [0, 1], "origin": [0, 0, 1]}, "list of 3 numbers"),
])
def test_bad_drags_are_refused_and_change_nothing(req, msg):
    d = folded_square()
    rev = d.revision
    with pytest.raises(DesignError, match=msg):
        d.apply({"op": "drag_position", "id": 3, **req})
    assert d.revision == rev and d.doc["vertices"][3]["pos"] is None


# ------------------------------------------------------------------ fold models
def test_fold_models_of_edges_reach_the_scene():
    d = folded_square()
    r = d.apply({"op": "set_folds", "ids": [4],
                 "fold": {"model": "spring", "stiffness": 0.02, "rest_angle": 45}})
    assert r["fold"] == {"model": "spring", "stiffness": 0.02, "rest_angle": 45.0}
    assert d.to_json()["edges"][4]["fold"] == r["fold"]
    scene = load_scene(d.to_scene_dict())
    spec = scene.fold_spec(4)
    assert (spec.model, spec.stiffness, spec.rest_angle) == ("spring", 0.02, 45.0)
    assert scene.fold_spec(0) == scene.folds  # the boundary keeps the default
    d.apply({"op": "set_folds", "ids": [4], "fold": {"model": "continuum", "kappa": 2.0}})
    spec = load_scene(d.to_scene_dict()).fold_spec(4)
    assert (spec.model, spec.kappa, spec.width, spec.rest_angle) == ("continuum", 2.0, None, None)
    d.apply({"op": "set_folds", "ids": [4], "fold": None})
    assert "edges" not in (d.to_scene_dict().get("folds") or {})
    d.apply({"op": "undo"})
    assert d.to_json()["edges"][4]["fold"]["model"] == "continuum"


def test_fold_models_are_checked_by_the_scene_loader():
    d = folded_square()
    with pytest.raises(DesignError, match="stiffness.*required"):
        d.apply({"op": "set_folds", "ids": [4], "fold": {"model": "spring"}})
    with pytest.raises(DesignError, match="rest_angle"):
        d.apply({"op": "set_folds", "ids": [4], "fold": {"model": "spring", "stiffness": 1,
                                                         "rest_angle": 270}})
    with pytest.raises(DesignError, match="edge 0: a fold model needs a fold"):
        d.apply({"op": "set_folds", "ids": [4, 0], "fold": {"model": "free"}})
    assert d.to_json()["edges"][4]["fold"] is None
    with pytest.raises(DesignError, match="set_folds"):
        d.apply({"op": "set_scene", "key": "folds",
                 "value": {"default": "free", "edges": {"4": "free"}}})


def test_fold_model_survives_splitting_and_goes_with_a_kind_change():
    d = folded_square()
    d.apply({"op": "set_folds", "ids": [4], "fold": {"model": "spring", "stiffness": 0.5}})
    d.apply({"op": "delete_faces", "ids": list(d.doc["faces"])})
    v = d.apply({"op": "add_vertex", "x": 0.5, "y": 0.5})["id"]
    halves = [e for e in d.to_json()["edges"] if v in (e["a"], e["b"])]
    assert len(halves) == 2
    assert all(e["fold"] == {"model": "spring", "stiffness": 0.5} for e in halves)
    d.apply({"op": "set_edges", "ids": [halves[0]["id"]], "kind": "B"})
    kinds = {e["id"]: (e["kind"], e["fold"]) for e in d.to_json()["edges"]}
    assert kinds[halves[0]["id"]] == ("B", None)
    assert kinds[halves[1]["id"]][1]["model"] == "spring"


def test_fold_models_of_a_scene_file_load_into_the_edges():
    from origami.gui.cli import load_initial
    from origami.sim.scene import builtin_scene_path

    original = load_scene(builtin_scene_path("main_scene"))
    design = load_initial("main_scene")
    again = load_scene(design.to_scene_dict())
    assert again.folds == original.folds
    assert again.fold_overrides == original.fold_overrides


# ------------------------------------------------------------------ mesh objects
TETRA = {"vertices": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]],
         "faces": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]}


def _scene_with_mesh() -> dict:
    from origami.sim.scene import _SQUARE_FOLD

    return {"version": 1, "name": "meshy", "pattern": {"fold": _SQUARE_FOLD},
            "joints": [{"vertices": [0, 1, 2], "type": "pinned"}],
            "objects": [{"name": "wedge", "shape": "mesh", "mesh": TETRA, "mass": 0.02,
                         "pos": [0.2, 0.3, 0.4], "euler": [0, 0, 30]},
                        {"name": "ball", "shape": "sphere", "size": [0.05], "mass": 0.01,
                         "pos": [0.5, 0.5, 0.2]}]}


def test_mesh_objects_survive_a_scene_round_trip():
    scene = load_scene(_scene_with_mesh())
    d = Design()
    d.load_scene(scene)
    assert any("mesh" in n and "not editable" in n for n in d.notices)
    objs = d.to_json()["objects"]
    assert [o["shape"] for o in objs] == ["mesh", "sphere"]
    again = load_scene(d.to_scene_dict())
    assert again.objects == scene.objects
    # edits elsewhere keep it; deleting it works like any object
    d.apply({"op": "set_ground", "enabled": True})
    assert load_scene(d.to_scene_dict()).objects == scene.objects
    d.apply({"op": "delete_objects", "ids": [objs[0]["id"]]})
    assert [o.shape for o in load_scene(d.to_scene_dict()).objects] == ["sphere"]


def test_mesh_object_simulates():
    from origami.sim.build import build_model

    d = Design()
    d.load_scene(load_scene(_scene_with_mesh()))
    built = build_model(load_scene(d.to_scene_dict()))
    assert built.model.nmesh == 1


# ------------------------------------------------------------------ TOML
def test_toml_scene_text_round_trips_scene_documents():
    from origami.gui.cli import load_initial
    from origami.gui.files import scene_text

    doc = load_initial("main_scene").to_scene_dict()
    mesh = scene_to_dict(load_scene(_scene_with_mesh()))
    for d in (doc, mesh):
        back = tomllib.loads(scene_text(d, toml=True))
        d["pattern"]["fold"].pop("edges_foldAngle", None)  # TOML has no null (see scene_text)
        assert back == d
        assert scene_to_dict(load_scene(back)) == scene_to_dict(load_scene(d))
