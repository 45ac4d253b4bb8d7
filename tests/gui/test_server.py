"""The GUI's HTTP/WebSocket API with Starlette's test client (no browser)."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest
from gui_helpers import BASE, draw_folded_square, edit

from origami.gui.simulation import decode_frame, encode_frame

pytest.importorskip("starlette", reason="the gui extra (starlette, uvicorn) is not installed")
pytest.importorskip("httpx", reason="starlette's test client needs httpx (gui-test extra)")

WS = BASE.replace("http", "ws") + "/ws"


def test_page_and_vendored_three_are_served(client):
    r = client.get("/")
    assert r.status_code == 200 and "<canvas" in r.text and "importmap" in r.text
    r = client.get("/static/vendor/three/three.module.js")
    assert r.status_code == 200 and "REVISION" in r.text
    assert "0.187.0" in client.get("/api/vendor").text
    js = client.get("/static/app.js")
    assert js.status_code == 200
    # the page loads nothing from other machines
    for text in (client.get("/").text, js.text):
        assert "http://" not in text.replace("http://127.0.0.1", "") and "https://" not in text


def test_draw_faces_mesh_and_scene_through_the_api(client, session):
    ids = draw_folded_square(client)
    s = client.get("/api/state").json()
    assert [v["id"] for v in s["vertices"]] == ids
    assert len(s["faces"]) == 2
    mesh = s["derived"]["mesh"]
    assert mesh["vertex_ids"] == ids and len(mesh["triangles"]) == 2
    assert len(mesh["fold_edges"]) == 1 and mesh["preview"] == "flat"
    # server state and the design agree
    assert s["revision"] == session.design.revision
    j = edit(client, op="add_joint", vertices=[ids[3]], axis="z")["result"]["ids"][0]
    edit(client, op="add_actuator", joint=j, kp=20.0)
    doc = client.get("/api/scene").json()
    assert doc["actuators"][0]["joint"] == "v3_z" and doc["actuators"][0]["kp"] == 20.0


def test_target_fold_angle_preview_is_the_simulators_start_shape(client):
    draw_folded_square(client)
    e = next(x["id"] for x in client.get("/api/state").json()["edges"] if x["kind"] == "V")
    s = edit(client, op="set_edges", ids=[e], angle=90)["state"]
    mesh = s["derived"]["mesh"]
    assert mesh["preview"] == "target fold angles"
    x = np.array(mesh["coords"])
    # vertex 3 rotates 90 degrees about the diagonal: (0.5, 0.5, +-0.7071)
    np.testing.assert_allclose(np.abs(x[3]), [0.5, 0.5, np.sqrt(0.5)], atol=1e-9)


def test_bad_edit_gives_400_with_the_message(client):
    r = client.post("/api/edit", json={"op": "add_edge", "a": 0, "b": 9})
    assert r.status_code == 400 and "vertex 0: no such vertex" in r.json()["error"]


def test_define_face_without_fold_has_a_clear_message(client):
    ids = [edit(client, op="add_vertex", x=x, y=y)["result"]["id"]
           for x, y in [(0, 0), (1, 0), (1, 1)]]
    for a, b in zip(ids, ids[1:] + ids[:1], strict=True):
        edit(client, op="add_edge", a=a, b=b, kind="B")
    r = client.post("/api/edit", json={"op": "define_face", "x": 0.7, "y": 0.2})
    assert r.status_code == 400 and "no face at (0.7, 0.2)" in r.json()["error"]
    assert "fold" in r.json()["error"]


@pytest.mark.parametrize(
    "kwargs, status, msg",
    [
        ({"content": b"{", "headers": {"content-type": "application/json"}}, 400, "not valid"),
        ({"content": b"[1]", "headers": {"content-type": "application/json"}}, 400,
         "JSON object"),
        ({"content": b"op=add", "headers": {"content-type": "text/plain"}}, 415,
         "application/json"),
        ({"content": b"{" + b" " * 300_000 + b"}",
          "headers": {"content-type": "application/json"}}, 413, "exceeds the limit"),
    ],
)
def test_request_bodies_are_validated(client, kwargs, status, msg):
    r = client.post("/api/edit", **kwargs)
    assert r.status_code == status and msg in r.json()["error"]


def test_other_hosts_and_origins_are_refused(client):
    r = client.get("/api/state", headers={"host": "evil.example:8765"})
    assert r.status_code == 403
    r = client.post("/api/edit", json={"op": "add_vertex", "x": 0, "y": 0},
                    headers={"origin": "http://evil.example"})
    assert r.status_code == 403 and "cross-origin" in r.json()["error"]
    assert client.get("/api/state").json()["vertices"] == []
    r = client.get("/api/state", headers={"origin": "http://127.0.0.1:8765"})
    assert r.status_code == 200


@pytest.mark.parametrize("headers", [
    {"origin": "null"},                                   # sandboxed frame, file:// page
    {"origin": "http://localhost:3000"},                  # another local server's page
    {"origin": "http://127.0.0.1:9999"},                  # same host, another port
    {"origin": "http://localhost:8765"},                  # another origin for the same port
])
def test_api_calls_from_other_local_origins_are_refused(client, headers):
    """Issue 13 item 12: Origin null and localhost on any port are refused for API calls."""
    r = client.post("/api/edit", json={"op": "add_vertex", "x": 0, "y": 0}, headers=headers)
    assert r.status_code == 403 and "cross-origin" in r.json()["error"]
    assert client.get("/api/state").json()["vertices"] == []


def test_static_files_only_for_this_machine(client):
    """Issue 13 item 12: /static is served only for an allowed Host (DNS rebinding)."""
    assert client.get("/static/app.js").status_code == 200
    for path in ("/static/app.js", "/", "/static/index.html"):
        r = client.get(path, headers={"host": "rebind.example:8765"})
        assert r.status_code == 403, path


def test_websocket_from_another_origin_is_refused(client):
    from starlette.websockets import WebSocketDisconnect

    with pytest.raises(WebSocketDisconnect):
        with client.websocket_connect("/ws", headers={"origin": "null"}) as ws:
            ws.receive()


def test_huge_fold_is_refused_by_size_before_parsing(client, session, tmp_path):
    """Issue 13 item 12: a file over the limit is refused unread, the state stays served."""
    import time

    from origami.gui.files import MAX_FILE

    big = tmp_path / "huge.fold"
    with open(big, "w") as fh:  # valid JSON, but larger than any design the GUI edits
        fh.write('{"vertices_coords": [' + "[0, 0], " * (MAX_FILE // 8) + "[0, 0]]}")
    t0 = time.process_time()
    r = client.post("/api/open", json={"path": "huge.fold"})
    assert r.status_code == 403 and "bytes" in r.json()["error"]
    assert time.process_time() - t0 < 1.0  # not parsed
    assert client.get("/api/state").status_code == 200


def test_files_save_open_and_path_traversal(client, session, tmp_path):
    draw_folded_square(client)
    r = client.post("/api/save", json={"path": "sq.fold"})
    assert r.status_code == 200, r.text
    assert client.post("/api/save", json={"path": "sq.fold"}).status_code == 409
    assert client.post("/api/save", json={"path": "sq.fold", "overwrite": True}).status_code == 200
    assert client.post("/api/save", json={"path": "sq.svg"}).status_code == 200
    fold = json.loads((tmp_path / "sq.fold").read_text())
    assert fold["edges_assignment"] == ["B", "B", "B", "B", "V"]
    for bad in ("../x.fold", "/tmp/x.fold", "a/../../x.fold", ""):
        r = client.post("/api/save", json={"path": bad})
        assert r.status_code == 403, bad
    outside = tmp_path.parent / f"outside-{os.getpid()}.fold"
    outside.write_text((tmp_path / "sq.fold").read_text())
    try:
        (tmp_path / "link.fold").symlink_to(outside)
        r = client.post("/api/open", json={"path": "link.fold"})
        assert r.status_code == 403 and "outside" in r.json()["error"]
    finally:
        outside.unlink()
    files = client.get("/api/files").json()["files"]
    assert {f["path"] for f in files} >= {"sq.fold", "sq.svg"}
    edit(client, op="clear")
    r = client.post("/api/open", json={"path": "sq.fold"})
    assert r.status_code == 200, r.text
    s = r.json()["state"]
    assert len(s["vertices"]) == 4 and len(s["faces"]) == 2
    r = client.post("/api/open", json={"path": "sq.svg"})
    assert r.status_code == 200 and len(r.json()["state"]["edges"]) == 5
    assert client.post("/api/open", json={"path": "missing.fold"}).status_code == 403


def test_scene_file_round_trip(client, tmp_path):
    ids = draw_folded_square(client)
    for ax in "xyz":
        edit(client, op="add_joint", vertices=[ids[3]], axis=ax)
    j = client.get("/api/state").json()["joints"][2]["id"]
    edit(client, op="add_actuator", joint=j, kp=50.0, name="lift", ctrlrange=[-0.5, 0.5])
    edit(client, op="pin", ids=ids[:3])
    edit(client, op="set_ground", enabled=True, height=-0.01)
    f0 = client.get("/api/state").json()["faces"][0]["id"]
    edit(client, op="add_object", type="sphere", size=[0.05], mass=0.01, face=f0)
    edit(client, op="set_position", id=ids[3], z=0.1)
    edit(client, op="set_scene", key="sim", value={"duration": 2.0})
    assert client.post("/api/save", json={"path": "demo.scene.json"}).status_code == 200
    before = client.get("/api/scene").json()
    edit(client, op="clear")
    r = client.post("/api/open", json={"path": "demo.scene.json"})
    assert r.status_code == 200 and r.json()["result"]["kind"] == "scene"
    after = client.get("/api/scene").json()
    from origami.sim.scene import load_scene, scene_to_dict

    norm_before = scene_to_dict(load_scene(before))
    norm_after = scene_to_dict(load_scene(after))
    assert norm_after["sim"]["duration"] == 2.0
    assert norm_after == norm_before
    bad = client.post("/api/edit", json={"op": "set_scene", "key": "sim",
                                         "value": {"timestep": -1}})
    assert bad.status_code == 400 and "sim.timestep" in bad.json()["error"]


def test_scene_pattern_file_outside_the_folder_is_refused(client, tmp_path):
    (tmp_path / "s.scene.json").write_text(json.dumps(
        {"version": 1, "pattern": {"file": "../../elsewhere.fold"}}))
    r = client.post("/api/open", json={"path": "s.scene.json"})
    assert r.status_code == 403 and "outside" in r.json()["error"]


def test_mjcf_export_loads_in_mujoco(client, tmp_path):
    import mujoco

    ids = draw_folded_square(client)
    edit(client, op="pin", ids=ids[:3])
    edit(client, op="set_scene", key="sim", value={"layout": "per_face"})
    xml = client.get("/api/mjcf").text
    m = mujoco.MjModel.from_xml_string(xml)
    assert m.nflex == 2 and m.njnt == 3
    assert client.post("/api/save", json={"path": "m.xml"}).status_code == 200
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "m.xml")).nflex == 2


def test_frames_encode_and_decode():
    x = np.arange(12, dtype=float).reshape(4, 3)
    obj = np.array([[0, 0, 1, 1, 0, 0, 0]], dtype=float)
    b = encode_frame(7, 1.5, x, np.array([10.0, -20.0]), 0.25, obj)
    assert len(b) == 28 + 12 * 4 + 4 * 2 + 28
    d = decode_frame(b)
    assert d["seq"] == 7 and d["time"] == 1.5 and d["max_strain"] == 0.25
    np.testing.assert_array_equal(d["positions"], x)
    np.testing.assert_array_equal(d["fold_angles"], [10, -20])
    np.testing.assert_array_equal(d["objects"], obj)
    with pytest.raises(ValueError, match="does not hold"):
        decode_frame(b[:-4])


def _next_frame(ws):
    while True:
        m = ws.receive()
        if m.get("bytes"):
            return decode_frame(m["bytes"])


def test_simulation_streams_frames_and_follows_the_slider(client):
    ids = draw_folded_square(client)
    edit(client, op="pin", ids=ids[:3])
    for ax in "xyz":
        edit(client, op="add_joint", vertices=[ids[3]], axis=ax)
    jz = client.get("/api/state").json()["joints"][2]["id"]
    edit(client, op="add_actuator", joint=jz, kp=200.0, name="lift")
    edit(client, op="set_scene", key="gravity", value=[0, 0, 0])
    assert client.post("/api/ctrl", json={"name": "lift", "value": 0.1}).status_code == 400
    with client.websocket_connect(WS) as ws:
        r = client.post("/api/sim", json={"action": "start"})
        assert r.status_code == 200, r.text
        hello = ws.receive_json()
        assert hello["type"] == "sim" and hello["vertex_ids"] == ids
        assert [a["name"] for a in hello["actuators"]] == ["lift"]
        f0 = _next_frame(ws)
        assert f0["positions"].shape == (4, 3) and len(f0["fold_angles"]) == 1
        r = client.post("/api/ctrl", json={"name": "lift", "value": 0.3})
        assert r.json()["value"] == 0.3
        r = client.post("/api/ctrl", json={"name": "nope", "value": 0.3})
        assert r.status_code == 400 and "no actuator named 'nope'" in r.json()["error"]
        # wait on the condition, not on a number of frames: a loaded machine runs the
        # simulation slower than real time (frames keep coming at the fixed rate)
        deadline = time.monotonic() + 120
        f = _next_frame(ws)
        while f["positions"][3, 2] <= 0.25 and time.monotonic() < deadline:
            f = _next_frame(ws)
        # the vertex followed the servo up: the sheet folds about the diagonal
        assert f["positions"][3, 2] > 0.25
        assert abs(f["fold_angles"][0]) > 20.0
        assert f["max_strain"] < 0.05
        assert client.post("/api/sim", json={"action": "pause"}).json()["sim"]["state"] == "paused"
        r = client.post("/api/sim", json={"action": "reset"})
        st = r.json()["sim"]
        assert st["time"] == 0.0 and st["ctrl"] == {"lift": 0.0}
        # frames sent before the pause may still be queued ahead of the reset's frame (the
        # queue holds at most 4); no frame follows it while paused
        deadline = time.monotonic() + 60
        f = _next_frame(ws)
        while f["time"] != 0.0 and time.monotonic() < deadline:
            f = _next_frame(ws)
        assert f["time"] == 0.0
        np.testing.assert_allclose(f["positions"][3], [0, 1, 0], atol=1e-6)
        assert client.post("/api/sim", json={"action": "fly"}).status_code == 400
        client.post("/api/sim", json={"action": "stop"})


def test_simulation_without_faces_reports_why(client):
    r = client.post("/api/sim", json={"action": "start"})
    assert r.status_code == 400 and "define at least one face" in r.json()["error"]


def test_dof_readout(client):
    pytest.importorskip("origami.kinematics.counting", reason="kinematics counting not built")
    assert client.get("/api/dof").json()["available"] is False
    draw_folded_square(client)
    d = client.get("/api/dof").json()
    assert d["available"] is True
    # flat triangulated square, V = 4, E = 5, R has full row rank: dim ker R = 3V - E = 7
    # = V_b + V_i + 3 (flat count), of which 6 rigid motions and 1 flex (the fold)
    assert (d["isometries"], d["nontrivial"], d["predicted"]) == (7, 1, 7)
    assert d["actuators"] == 0


def test_the_papers_fig1_scene_round_trips_through_the_design():
    """The built-in Fig. 1 scene, loaded into the GUI and exported again, is the same model."""
    import mujoco

    from origami.gui.cli import load_initial
    from origami.sim.build import build_model
    from origami.sim.run import Simulation
    from origami.sim.scene import builtin_scene_path, load_scene

    original = load_scene(builtin_scene_path("main_scene"))
    design = load_initial("main_scene")
    assert not design.can_undo
    s = design.to_json()
    assert len(s["faces"]) == 4 and len(s["actuators"]) == len(original.actuators)
    assert [o["shape"] for o in s["objects"]] == [o.shape for o in original.objects]
    again = load_scene(design.to_scene_dict())
    a, b = build_model(original), build_model(again)
    assert (a.model.nq, a.model.nu, a.model.ngeom, a.model.nflex) == (
        b.model.nq, b.model.nu, b.model.ngeom, b.model.nflex)
    assert a.joint_names == b.joint_names and a.actuator_names == b.actuator_names
    np.testing.assert_allclose(a.start, b.start, rtol=0, atol=1e-12)
    sa, sb = Simulation(a), Simulation(b)
    sa.step(200)
    sb.step(200)
    np.testing.assert_allclose(sa.vertex_positions(), sb.vertex_positions(), rtol=0, atol=1e-12)
    pa, pb = sa.object_poses(), sb.object_poses()
    assert list(pa) == list(pb)
    for name in pa:
        np.testing.assert_allclose(pa[name][0], pb[name][0], rtol=0, atol=1e-12)
    assert mujoco.mj_name2id(b.model, mujoco.mjtObj.mjOBJ_GEOM, "ground") >= 0


def test_fig1_scene_streams_the_sphere(tmp_path):
    import warnings

    from origami.gui.cli import load_initial
    from origami.gui.server import GuiSession, create_app

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from starlette.testclient import TestClient
    session = GuiSession(tmp_path, load_initial("main_scene"))
    with TestClient(create_app(session), base_url=BASE) as c, c.websocket_connect(WS) as ws:
        assert c.post("/api/sim", json={"action": "start"}).status_code == 200
        hello = ws.receive_json()
        assert [o["shape"] for o in hello["objects"]] == ["sphere"]
        assert hello["ground"] is not None
        f0 = _next_frame(ws)
        for _ in range(10):
            f = _next_frame(ws)
        assert f["objects"].shape == (1, 7) and f["time"] > f0["time"]
        # the sphere stays on the top face (above the sheet's highest start point)
        assert f["objects"][0, 2] > 0.03
        c.post("/api/sim", json={"action": "stop"})
