"""The GUI's design model: editing, planarity, undo/redo, joints, scene parts, exports."""

from __future__ import annotations

import numpy as np
import pytest

from origami.errors import OrigamiError
from origami.gui.state import LIMITS, Design, DesignError, snap
from origami.pattern.model import CreasePattern


def square(d: Design, kind: str = "B", size: float = 1.0) -> list[int]:
    """Draw a square boundary; return its vertex ids counter-clockwise."""
    pts = [(0, 0), (size, 0), (size, size), (0, size)]
    ids = [d.apply({"op": "add_vertex", "x": x, "y": y, "snap": False})["id"] for x, y in pts]
    for a, b in zip(ids, ids[1:] + ids[:1], strict=True):
        d.apply({"op": "add_edge", "a": a, "b": b, "kind": kind})
    return ids


def test_snap_rounds_to_grid():
    assert snap(0.37, 0.25) == 0.25
    assert snap(0.38, 0.25) == 0.5
    assert snap(-1.12, 0.5) == -1.0
    assert snap(0.1 + 0.2, 0.1) == 0.3
    assert snap(0.123, 0.0) == 0.123


def test_add_vertex_snaps_and_refuses_duplicates():
    d = Design()
    r = d.apply({"op": "add_vertex", "x": 0.26, "y": 0.49})
    assert (r["x"], r["y"]) == (0.25, 0.5)
    with pytest.raises(DesignError, match="vertex 0: already at"):
        d.apply({"op": "add_vertex", "x": 0.24, "y": 0.51})
    r = d.apply({"op": "add_vertex", "x": 0.26, "y": 0.49, "snap": False})
    assert (r["x"], r["y"]) == (0.26, 0.49)
    assert len(d.doc["vertices"]) == 2


@pytest.mark.parametrize(
    "req, msg",
    [
        ({"op": "nope"}, "unknown edit op"),
        ({"op": "add_vertex", "x": "a", "y": 0}, "'x' must be a number"),
        ({"op": "add_vertex", "x": float("nan"), "y": 0}, "must be finite"),
        ({"op": "add_vertex", "x": 1e9, "y": 0}, "outside"),
        ({"op": "add_vertex", "y": 0}, "missing number 'x'"),
        ({"op": "add_edge", "a": 0, "b": 99}, "vertex 99: no such vertex"),
        ({"op": "add_edge", "a": 0, "b": 0}, "two different vertices"),
        ({"op": "add_edge", "a": 0, "b": 1, "kind": "Q"}, "expected one of B, M, V, F, U, C"),
        ({"op": "set_edges", "ids": [0], "kind": "J"}, "expected one of"),
        ({"op": "delete_vertices", "ids": []}, "non-empty list"),
        ({"op": "add_joint", "vertices": [0], "axis": "w"}, "'axes' must be one of x, y, z"),
        ({"op": "add_joint", "vertices": [0], "axis": [0, 0, 0]}, "zero vector"),
        ({"op": "add_actuator", "joint": 5}, "joint 5: no such joint"),
        ({"op": "add_object", "shape": "sphere"}, "needs a 'face'"),
        ({"op": "undo"}, "nothing to undo"),
        ({"op": "redo"}, "nothing to redo"),
        ({"op": "set_settings", "grid": 0}, "outside"),
        ([1, 2], "must be a JSON object"),
    ],
)
def test_bad_edits_are_refused_and_leave_the_design_unchanged(req, msg):
    d = Design()
    d.apply({"op": "add_vertex", "x": 0, "y": 0})
    d.apply({"op": "add_vertex", "x": 1, "y": 0})
    d.apply({"op": "add_edge", "a": 0, "b": 1, "kind": "B"})
    d._undo.clear()  # start with an empty history
    before = d.to_json()
    with pytest.raises(DesignError, match=msg) as info:
        d.apply(req)
    assert isinstance(info.value, OrigamiError) and isinstance(info.value, ValueError)
    assert d.to_json() == before


def test_crossing_edges_are_split_at_their_intersection():
    d = Design()
    a = d.apply({"op": "add_edge", "a": [0, 0], "b": [1, 1], "kind": "M", "snap": False})
    assert len(a["ids"]) == 1
    b = d.apply({"op": "add_edge", "a": [1, 0], "b": [0, 1], "kind": "V", "snap": False})
    # the second segment crosses the first at (0.5, 0.5): both are split there
    assert len(b["ids"]) == 2
    cp = d.pattern()
    assert cp.num_vertices == 5 and cp.num_edges == 4
    centre = [v for v in d.doc["vertices"].values() if abs(v["x"] - 0.5) < 1e-12]
    assert len(centre) == 1 and centre[0]["y"] == pytest.approx(0.5, abs=1e-12)
    assert sorted(cp.edges_assignment.tolist()) == ["M", "M", "V", "V"]


def test_segment_through_a_vertex_and_overlapping_an_edge():
    d = Design()
    d.apply({"op": "add_edge", "a": [0, 0], "b": [1, 0], "kind": "B", "snap": False})
    d.apply({"op": "add_vertex", "x": 2, "y": 0, "snap": False})
    # from (0.5, 0) to (2, 0): splits the edge at 0.5, reuses its piece, reaches vertex 2
    r = d.apply({"op": "add_edge", "a": [0.5, 0], "b": 2, "kind": "V", "snap": False})
    assert len(r["ids"]) == 2
    cp = d.pattern()
    kinds = {tuple(sorted(cp.vertices_coords[e][:, 0].tolist())): k
             for e, k in zip(cp.edges_vertices, cp.edges_assignment, strict=True)}
    assert kinds == {(0.0, 0.5): "B", (0.5, 1.0): "V", (1.0, 2.0): "V"}


def test_vertex_on_an_edge_splits_it():
    d = Design()
    d.apply({"op": "add_edge", "a": [0, 0], "b": [2, 0], "kind": "M", "angle": -30,
             "snap": False})
    d.apply({"op": "add_vertex", "x": 1, "y": 0})
    cp = d.pattern()
    assert cp.num_edges == 2
    np.testing.assert_allclose(cp.edges_foldAngle, [-30, -30], atol=0)


def test_move_vertex_keeps_the_graph_planar():
    d = Design()
    ids = square(d)
    centre = d.apply({"op": "add_vertex", "x": 0.5, "y": 0.5, "snap": False})["id"]
    d.apply({"op": "add_edge", "a": ids[0], "b": centre, "kind": "V"})
    d.apply({"op": "move_vertex", "id": centre, "x": 0.75, "y": 0.5, "snap": False})
    assert d.doc["vertices"][centre]["x"] == 0.75
    with pytest.raises(DesignError, match="cross"):
        d.apply({"op": "move_vertex", "id": centre, "x": 1.5, "y": 0.5, "snap": False})
    with pytest.raises(DesignError, match="onto vertex"):
        d.apply({"op": "move_vertex", "id": centre, "x": 1, "y": 1})
    with pytest.raises(DesignError, match="onto edge"):
        d.apply({"op": "move_vertex", "id": centre, "x": 1, "y": 0.5})
    assert d.doc["vertices"][centre]["x"] == 0.75


def test_undo_redo_walks_the_history():
    d = Design()
    states = [d.to_json()["vertices"]]
    for x in range(4):
        d.apply({"op": "add_vertex", "x": x, "y": 0})
        states.append(d.to_json()["vertices"])
    for k in range(4, 0, -1):
        d.apply({"op": "undo"})
        assert d.to_json()["vertices"] == states[k - 1]
    for k in range(1, 5):
        d.apply({"op": "redo"})
        assert d.to_json()["vertices"] == states[k]
    d.apply({"op": "undo"})
    d.apply({"op": "add_vertex", "x": 9, "y": 9})  # a new edit clears the redo stack
    assert not d.can_redo


def test_undo_history_is_bounded():
    d = Design()
    for x in range(LIMITS["undo"] + 5):
        d.apply({"op": "add_vertex", "x": x, "y": 0})
    assert len(d._undo) == LIMITS["undo"]


def test_edits_do_not_alias_history():
    d = Design()
    v = d.apply({"op": "add_vertex", "x": 0, "y": 0})["id"]
    d.apply({"op": "set_position", "id": v, "xyz": [0, 0, 1]})
    d.apply({"op": "set_position", "id": v, "z": 2})
    d.apply({"op": "undo"})
    assert d.doc["vertices"][v]["pos"] == [0.0, 0.0, 1.0]


def test_delete_vertex_removes_edges_joints_actuators_and_pins():
    d = Design()
    ids = square(d)
    j = d.apply({"op": "add_joint", "vertices": [ids[2]], "axis": "z"})["ids"][0]
    d.apply({"op": "add_actuator", "joint": j, "kp": 10})
    d.apply({"op": "pin", "ids": [ids[0]]})
    d.apply({"op": "delete_vertices", "ids": [ids[2], ids[0]]})
    s = d.to_json()
    assert len(s["vertices"]) == 2 and len(s["edges"]) == 0
    assert s["joints"] == [] and s["actuators"] == [] and s["pins"] == []


def test_joints_actuators_and_pins():
    d = Design()
    ids = square(d)
    jx, jy = (d.apply({"op": "add_joint", "vertices": [ids[1]], "axis": ax})["ids"][0]
              for ax in ("x", "y"))
    with pytest.raises(DesignError, match="already has a slide joint on x"):
        d.apply({"op": "add_joint", "vertices": [ids[1]], "axis": "x"})
    with pytest.raises(DesignError, match="not both; it has x, y"):
        d.apply({"op": "add_joint", "vertices": [ids[1]], "axis": [1, 1, 0]})
    jc = d.apply({"op": "add_joint", "vertices": [ids[2]], "axis": [0, 3, 4]})["ids"][0]
    assert d.doc["joints"][jc]["axis"] == pytest.approx([0, 0.6, 0.8], abs=1e-15)
    with pytest.raises(DesignError, match="not both"):
        d.apply({"op": "add_joint", "vertices": [ids[2]], "axis": "z"})
    a = d.apply({"op": "add_actuator", "joint": jx, "type": "velocity", "kv": 5,
                 "ctrlrange": [-1, 1]})
    with pytest.raises(DesignError, match="already driven"):
        d.apply({"op": "add_actuator", "joint": jx})
    with pytest.raises(DesignError, match="taken"):
        d.apply({"op": "add_actuator", "joint": jy, "name": a["name"]})
    d.apply({"op": "set_actuator", "id": a["id"], "kv": 7.5, "name": "lift"})
    act = d.to_json()["actuators"][0]
    assert (act["name"], act["kv"], act["type"], act["ctrlrange"]) == ("lift", 7.5,
                                                                     "velocity", [-1, 1])
    # a type change drops the old type's gain and gives the new one its default
    d.apply({"op": "set_actuator", "id": a["id"], "type": "motor"})
    act = d.to_json()["actuators"][0]
    assert "kv" not in act and act["gear"] == 1.0
    with pytest.raises(DesignError, match="has slide joints"):
        d.apply({"op": "pin", "ids": [ids[1]]})
    d.apply({"op": "pin", "ids": [ids[0], ids[3]]})
    with pytest.raises(DesignError, match="is pinned"):
        d.apply({"op": "add_joint", "vertices": [ids[0]], "axis": "z"})
    d.apply({"op": "unpin", "ids": [ids[0]]})
    assert d.to_json()["pins"] == [ids[3]]
    d.apply({"op": "delete_joints", "ids": [jx]})
    assert d.to_json()["actuators"] == []


def test_positions_and_fold_angles():
    d = Design()
    ids = square(d)
    d.apply({"op": "add_edge", "a": ids[0], "b": ids[2], "kind": "V"})
    e = [eid for eid, rec in d.doc["edges"].items() if rec["kind"] == "V"][0]
    d.apply({"op": "set_edges", "ids": [e], "angle": 45})
    with pytest.raises(DesignError, match="needs a fold"):
        d.apply({"op": "set_edges", "ids": [0], "angle": 45})
    cp = d.pattern()
    k = int(np.flatnonzero(cp.edges_assignment == "V")[0])
    assert cp.edges_foldAngle[k] == 45.0
    assert np.isnan(cp.edges_foldAngle[cp.edges_assignment == "B"]).all()
    d.apply({"op": "set_position", "id": ids[2], "z": 0.3})
    d.apply({"op": "move_vertex", "id": ids[3], "x": 0, "y": 1.5, "snap": False})
    x = d.start_positions()
    np.testing.assert_allclose(x[ids.index(ids[2])], [1, 1, 0.3], atol=0)
    np.testing.assert_allclose(x[ids.index(ids[3])], [0, 1.5, 0], atol=0)
    assert d.has_positions()
    d.apply({"op": "clear_positions"})
    assert not d.has_positions()


def test_load_pattern_round_trip_and_j_edges():
    cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
                       [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBJ",
                       faces_vertices=[[0, 1, 2], [0, 2, 3]])
    d = Design(cp)
    assert not d.can_undo
    out = d.pattern()
    np.testing.assert_array_equal(out.vertices_coords, cp.vertices_coords)
    np.testing.assert_array_equal(out.edges_vertices, cp.edges_vertices)
    assert "".join(out.edges_assignment) == "BBBBF"
    assert out.faces_vertices == ((0, 1, 2), (0, 2, 3))
    sheet, vids, eids = d.sheet()
    assert sheet.num_faces == 2 and vids == [0, 1, 2, 3] and eids == [0, 1, 2, 3, 4]


def test_folded_pattern_keeps_its_start_positions():
    cp = CreasePattern([[0, 0, 0], [1, 0, 0], [0.5, 0.5, 0.5]], [[0, 1], [1, 2], [2, 0]], "BBB")
    d = Design(cp)
    np.testing.assert_array_equal(d.start_positions(), cp.vertices_coords)
    assert any("not flat" in n for n in d.notices)


def test_faces_are_dropped_when_an_edge_cuts_them():
    cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1], [1, 2], [2, 3], [3, 0]],
                       "BBBB", faces_vertices=[[0, 1, 2, 3]])
    d = Design(cp)
    r = d.apply({"op": "add_edge", "a": 0, "b": 2, "kind": "V"})
    assert d.doc["faces"] == {}
    assert any("face 0 was removed" in n for n in r["notices"])
    d.apply({"op": "undo"})
    assert list(d.doc["faces"]) == [0]
    # a vertex on a face's edge keeps the face (it gains the vertex)
    d.apply({"op": "add_vertex", "x": 0.5, "y": 0, "snap": False})
    assert d.doc["faces"][0]["cycle"] == [0, 4, 1, 2, 3]
    # deleting one of its edges removes the face
    e = next(eid for eid, rec in d.doc["edges"].items() if {rec["a"], rec["b"]} == {2, 3})
    r = d.apply({"op": "delete_edges", "ids": [e]})
    assert d.doc["faces"] == {} and r["notices"]


def test_sheet_needs_faces_and_sphere_rests_on_its_face():
    d = Design()
    square(d)
    with pytest.raises(DesignError, match="define at least one face"):
        d.sheet()
    d2 = Design(CreasePattern([[0, 0], [2, 0], [2, 2], [0, 2]], [[0, 1], [1, 2], [2, 3], [3, 0]],
                              "BBBB", faces_vertices=[[0, 1, 2, 3]]))
    for v in range(4):
        d2.apply({"op": "set_position", "id": v, "z": 1.0})
    o = d2.apply({"op": "add_object", "shape": "sphere", "size": [0.25], "mass": 0.1,
                  "face": 0})["id"]
    np.testing.assert_allclose(d2.object_positions()[o], [1, 1, 1 + 0.25 * 1.001],
                               rtol=0, atol=1e-12)
    with pytest.raises(DesignError, match="needs 'size' with 3"):
        d2.apply({"op": "add_object", "shape": "box", "size": [1], "face": 0})
    d2.apply({"op": "delete_faces", "ids": [0]})
    assert d2.doc["objects"] == {}


def test_warnings_name_loose_and_misassigned_edges():
    cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1], [2, 0]],
                       [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 4]], "BBBBBM",
                       faces_vertices=[[0, 1, 2], [0, 2, 3]])
    w = Design(cp).warnings()
    assert any("on no face" in s and "5" in s for s in w)
    assert any("boundary edge(s) between two faces" in s and "4" in s for s in w)


def test_ground_settings_and_clear():
    d = Design()
    d.apply({"op": "set_ground", "enabled": True, "height": -0.1})
    d.apply({"op": "set_settings", "grid": 0.5, "snap": False, "name": "demo"})
    s = d.to_json()
    assert s["ground"] == {"enabled": True, "height": -0.1}
    assert s["settings"] == {"grid": 0.5, "snap": False, "others": "free"}
    assert s["name"] == "demo"
    square(d)
    d.apply({"op": "clear"})
    assert d.to_json()["vertices"] == [] and d.to_json()["settings"]["grid"] == 0.5
    d.apply({"op": "undo"})
    assert len(d.to_json()["vertices"]) == 4


def folded_square() -> tuple[Design, list[int]]:
    d = Design()
    ids = square(d)
    d.apply({"op": "add_edge", "a": ids[0], "b": ids[2], "kind": "V"})
    return d, ids


def test_define_face_by_click_follows_the_seed_papers_rule():
    d, ids = folded_square()
    r = d.apply({"op": "define_face", "x": 0.7, "y": 0.3})
    assert sorted(r["cycle"]) == sorted([ids[0], ids[1], ids[2]])
    poly = np.array([[d.doc["vertices"][v]["x"], d.doc["vertices"][v]["y"]] for v in r["cycle"]])
    x, y = poly[:, 0], poly[:, 1]
    assert np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) > 0  # counter-clockwise
    with pytest.raises(DesignError, match="already defined"):
        d.apply({"op": "define_face", "x": 0.8, "y": 0.1})
    with pytest.raises(DesignError, match="outside the sheet"):
        d.apply({"op": "define_face", "x": 3, "y": 3})
    with pytest.raises(DesignError, match="on edge"):
        d.apply({"op": "define_face", "x": 0.5, "y": 0.5})
    d.apply({"op": "define_face", "x": 0.2, "y": 0.7})
    sheet, vids, eids = d.sheet()
    assert sheet.num_faces == 2 and sheet.num_edges == 5 and not d.warnings()


def test_click_in_a_region_without_folds_is_refused_with_a_message():
    d = Design()
    square(d)
    with pytest.raises(DesignError, match=r"no face at \(0.5, 0.5\)"):
        d.apply({"op": "define_face", "x": 0.5, "y": 0.5})
    with pytest.raises(DesignError, match="draw edges first"):
        Design().apply({"op": "define_face", "x": 0, "y": 0})


def test_face_across_a_facet_edge_is_the_smallest_cycle_with_a_fold():
    # a 2 x 1 rectangle: left square split by a facet edge F, a valley between the squares
    d = Design()
    pts = [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1)]
    v = [d.apply({"op": "add_vertex", "x": x, "y": y})["id"] for x, y in pts]
    for a, b in zip(v, v[1:] + v[:1], strict=True):
        d.apply({"op": "add_edge", "a": a, "b": b, "kind": "B"})
    d.apply({"op": "add_edge", "a": v[1], "b": v[4], "kind": "V"})
    d.apply({"op": "add_edge", "a": v[0], "b": v[4], "kind": "F"})
    r = d.apply({"op": "define_face", "x": 0.2, "y": 0.6})  # triangle 0-4-5 has no fold
    assert sorted(r["cycle"]) == sorted([v[0], v[1], v[4], v[5]])
    # the facet edge inside the face does not invalidate it on later edits nearby
    d.apply({"op": "add_vertex", "x": 1.5, "y": 0.5})
    assert r["id"] in d.doc["faces"]
    # but a new edge across it does
    d.apply({"op": "add_edge", "a": v[5], "b": v[1], "kind": "M"})
    assert r["id"] not in d.doc["faces"]


def test_define_all_faces_and_triangulated_sheet_numbering():
    d, ids = folded_square()
    d.apply({"op": "add_edge", "a": [1, 0], "b": [2, 0], "kind": "B"})  # loose edge
    r = d.apply({"op": "define_all_faces"})
    assert len(r["ids"]) == 2
    sheet, vids, eids = d.sheet()
    assert vids == ids and len(eids) == 5
    assert any("on no face" in w for w in d.warnings())


def test_flat_start_clears_positions_and_target_angles():
    d, ids = folded_square()
    e = next(eid for eid, rec in d.doc["edges"].items() if rec["kind"] == "V")
    d.apply({"op": "set_edges", "ids": [e], "angle": 60})
    d.apply({"op": "set_position", "id": ids[1], "z": 0.2})
    d.apply({"op": "clear_positions", "angles": True})
    assert not d.has_positions() and d.doc["edges"][e]["angle"] is None
