"""API tests of scenes and signals: TOML scenes, mesh objects, actuators following their signal
or the slider, frames and control messages interleaved on the WebSocket."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest
from gui_helpers import BASE, draw_folded_square, edit, write_lift_scene, ws_until
from test_model_ops import _scene_with_mesh

from origami.gui.simulation import decode_frame
from origami.sim.scene import load_scene, scene_to_dict

pytest.importorskip("starlette", reason="the gui extra (starlette, uvicorn) is not installed")
pytest.importorskip("httpx", reason="starlette's test client needs httpx (gui-test extra)")

WS = BASE.replace("http", "ws") + "/ws"


def _full_design(client):
    ids = draw_folded_square(client)
    for ax in "xyz":
        edit(client, op="add_joint", vertices=[ids[3]], axis=ax)
    j = client.get("/api/state").json()["joints"][2]["id"]
    edit(client, op="add_actuator", joint=j, kp=50.0, name="lift", ctrlrange=[-0.5, 0.5])
    edit(client, op="pin", ids=ids[:3])
    edit(client, op="set_position", id=ids[3], z=0.1)
    e = next(x["id"] for x in client.get("/api/state").json()["edges"] if x["kind"] == "V")
    edit(client, op="set_folds", ids=[e], fold={"model": "spring", "stiffness": 0.01})
    edit(client, op="set_scene", key="material", value={"young": 2e9, "poisson": 0.25,
                                                        "damping": 0.1, "face_rigidity": 5})
    return ids


def test_scene_saves_as_toml_and_opens_again(client, session, tmp_path):
    _full_design(client)
    before = client.get("/api/scene").json()
    assert before["folds"]["edges"] == {"4": {"model": "spring", "stiffness": 0.01}}
    r = client.post("/api/save", json={"path": "demo.toml"})
    assert r.status_code == 200, r.text
    assert r.json()["result"]["kind"] == "scene"
    doc = tomllib.loads((tmp_path / "demo.toml").read_text())
    assert doc["actuators"][0]["name"] == "lift" and doc["material"]["poisson"] == 0.25
    assert client.post("/api/save", json={"path": "demo.scene.json"}).status_code == 200
    design_before = session.design.to_json()
    opened = {}
    for name in ("demo.toml", "demo.scene.json"):
        edit(client, op="clear")
        r = client.post("/api/open", json={"path": name})
        assert r.status_code == 200, r.text
        opened[name] = after = session.design.to_json()
        for key in ("vertices", "joints", "pins"):
            assert after[key] == design_before[key], (name, key)
        # fold models come back in the scene's normal form (rest_angle "initial" spelled out)
        strip = [{k: x for k, x in e.items() if k != "fold"} for e in after["edges"]]
        assert strip == [{k: x for k, x in e.items() if k != "fold"}
                         for e in design_before["edges"]], name
        assert [f["cycle"] for f in after["faces"]] == [
            f["cycle"] for f in design_before["faces"]]
        a = scene_to_dict(load_scene(client.get("/api/scene").json()))
        b = scene_to_dict(load_scene(before))
        for x in (a, b):  # TOML has no null: the pattern's edges_foldAngle is left out
            x["pattern"]["fold"].pop("edges_foldAngle", None)
        assert a == b, name
    # the TOML and the JSON scene open as the same design
    toml_d, json_d = opened["demo.toml"], opened["demo.scene.json"]
    for key in ("vertices", "edges", "faces", "joints", "actuators", "pins", "scene", "objects"):
        assert toml_d[key] == json_d[key], key
    r = client.post("/api/save", json={"path": "x.yaml"})
    assert r.status_code == 403 and ".toml" in r.json()["error"]


def test_mesh_objects_are_kept_through_the_page_api(client, session, tmp_path):
    (tmp_path / "m.scene.json").write_text(json.dumps(_scene_with_mesh()))
    r = client.post("/api/open", json={"path": "m.scene.json"})
    assert r.status_code == 200, r.text
    assert any("mesh" in n for n in r.json()["result"]["notices"])
    objs = r.json()["state"]["objects"]
    assert objs[0]["shape"] == "mesh" and len(objs[0]["mesh"]["faces"]) == 4
    assert client.post("/api/save", json={"path": "again.scene.json"}).status_code == 200
    again = load_scene(json.loads((tmp_path / "again.scene.json").read_text()))
    assert again.objects == load_scene(_scene_with_mesh()).objects
    with client.websocket_connect(WS) as ws:
        assert client.post("/api/sim", json={"action": "start"}).status_code == 200
        hello = ws.receive_json()
        assert [o["shape"] for o in hello["objects"]] == ["mesh", "sphere"]
        assert hello["objects"][0]["mesh"]["faces"] == _scene_with_mesh()["objects"][0][
            "mesh"]["faces"]
        client.post("/api/sim", json={"action": "stop"})


def test_actuators_follow_their_signal_until_moved_and_back(client, session, tmp_path):
    _ramp_scene(tmp_path)
    assert client.post("/api/open", json={"path": "ramp.scene.json"}).status_code == 200
    r = client.post("/api/ctrl", json={"name": "lift", "follow_signal": True})
    assert r.status_code == 400 and "press Run" in r.json()["error"]
    with client.websocket_connect(WS) as ws:
        assert client.post("/api/sim", json={"action": "start"}).status_code == 200
        hello = ws.receive_json()
        assert hello["actuators"][0]["signal"] == "ramp"
        msg = _until(ws, lambda m: m["type"] == "ctrl" and m["time"] > 0)
        assert msg["modes"] == {"lift": "signal"}
        # the control is the ramp's value at the message's time
        assert msg["values"]["lift"] == pytest.approx(0.2 * msg["time"], abs=0.2 * 0.02)
        r = client.post("/api/ctrl", json={"name": "lift", "value": -0.1})
        assert r.json() == {"name": "lift", "value": -0.1, "mode": "manual", "version": 1}
        msg = _until(ws, lambda m: m["type"] == "ctrl" and m["modes"]["lift"] == "manual")
        assert msg["values"]["lift"] == -0.1 and msg["versions"] == {"lift": 1}
        assert session.sim.status()["modes"] == {"lift": "manual"}
        client.post("/api/sim", json={"action": "pause"})
        t = session.sim.status()["time"]
        r = client.post("/api/ctrl", json={"name": "lift", "follow_signal": True})
        assert r.json()["mode"] == "signal" and r.json()["version"] == 2
        assert r.json()["value"] == pytest.approx(0.2 * min(t, 2.0), abs=1e-12)
        st = session.sim.status()
        assert st["modes"] == {"lift": "signal"} and st["manual"] == []
        assert st["ctrl"]["lift"] == pytest.approx(r.json()["value"], abs=1e-12)
        client.post("/api/sim", json={"action": "resume"})
        msg = _until(ws, lambda m: m["type"] == "ctrl" and m["time"] > t + 0.01)
        assert msg["versions"] == {"lift": 2} and msg["modes"] == {"lift": "signal"}
        assert msg["values"]["lift"] == pytest.approx(0.2 * min(msg["time"], 2.0), abs=0.01)
        r = client.post("/api/ctrl", json={"name": "nope", "follow_signal": True})
        assert r.status_code == 400 and "no actuator named 'nope'" in r.json()["error"]
        client.post("/api/sim", json={"action": "stop"})


def test_frames_and_ctrl_messages_interleave(client):
    ids = draw_folded_square(client)
    edit(client, op="pin", ids=ids[:3])
    edit(client, op="add_joint", vertices=[ids[3]], axis="z")
    j = client.get("/api/state").json()["joints"][0]["id"]
    edit(client, op="add_actuator", joint=j, kp=100.0, name="up")
    with client.websocket_connect(WS) as ws:
        client.post("/api/sim", json={"action": "start"})
        kinds = []
        for _ in range(40):
            m = ws.receive()
            if m.get("bytes"):
                decode_frame(m["bytes"])
                kinds.append("frame")
            else:
                kinds.append(json.loads(m["text"])["type"])
        client.post("/api/sim", json={"action": "stop"})
    assert kinds[0] == "sim" and "ctrl" in kinds and kinds.count("frame") > 20
    np.testing.assert_equal(kinds.count("error"), 0)


def _ramp_scene(tmp_path):
    write_lift_scene(tmp_path, "ramp.scene.json", to=0.4, end=2.0)


_until = ws_until
