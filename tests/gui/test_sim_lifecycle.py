"""The simulation's life beside the design (issue 14 item 4): no stale run after Open or
New, a reload sees the real state, a closed tab stops the run."""

from __future__ import annotations

import json
import time

from gui_helpers import edit
from test_server_signals import _ramp_scene, _until  # guiperf: file renamed

WS = "ws://127.0.0.1:8765/ws"


def _start(client, ws):
    assert client.post("/api/sim", json={"action": "start"}).status_code == 200
    return _until(ws, lambda m: m["type"] == "sim")


def test_open_and_new_drop_the_old_run(client, session, tmp_path):
    _ramp_scene(tmp_path)
    (tmp_path / "other.scene.json").write_text((tmp_path / "ramp.scene.json").read_text()
                                               .replace('"kp": 100.0', '"kp": 50.0'))
    assert client.post("/api/open", json={"path": "ramp.scene.json"}).status_code == 200
    with client.websocket_connect(WS) as ws:
        _start(client, ws)
        client.post("/api/sim", json={"action": "stop"})
        assert client.post("/api/open", json={"path": "other.scene.json"}).status_code == 200
        _until(ws, lambda m: m["type"] == "reset")
    st = client.get("/api/state").json()
    assert st["sim"]["state"] == "idle" and st["sim"]["revision"] is None
    assert session.sim.describe() is None
    with client.websocket_connect(WS) as ws:  # a reload: nothing of the old run is sent
        edit(client, op="add_vertex", x=5, y=5)
        client.post("/api/sim", json={"action": "start"})
        hello = _until(ws, lambda m: m["type"] == "sim")
        assert hello["revision"] == session.design.revision  # the new design's run
        # New (op clear) during a run: stopped and dropped, pages told
        edit(client, op="clear")
        _until(ws, lambda m: m["type"] == "reset")
    assert session.sim.status()["state"] == "idle" and session.sim.describe() is None


def test_reload_during_a_run_sees_its_state_and_controls(client, session, tmp_path):
    _ramp_scene(tmp_path)
    assert client.post("/api/open", json={"path": "ramp.scene.json"}).status_code == 200
    with client.websocket_connect(WS) as ws:
        _start(client, ws)
        _until(ws, lambda m: m["type"] == "ctrl" and m["time"] > 0.2)
        client.post("/api/sim", json={"action": "pause"})  # hold the control still
        with client.websocket_connect(WS) as ws2:  # the reloaded page
            st = client.get("/api/state").json()
            assert st["sim"]["state"] == "paused"
            hello = _until(ws2, lambda m: m["type"] == "sim")
            value = hello["actuators"][0]["value"]
            now = session.sim.status()["ctrl"]["lift"]
            assert value > 0.02 and value == now  # not the signal's value at t = 0
            assert hello["state"] == "paused"
        client.post("/api/sim", json={"action": "resume"})
        with client.websocket_connect(WS) as ws3:
            assert _until(ws3, lambda m: m["type"] == "sim")["state"] == "running"
        client.post("/api/sim", json={"action": "stop"})


def test_closing_the_last_tab_stops_the_run(client, session, tmp_path):
    _ramp_scene(tmp_path)
    session.sim.orphan_grace = 0.3
    assert client.post("/api/open", json={"path": "ramp.scene.json"}).status_code == 200
    with client.websocket_connect(WS) as ws:
        _start(client, ws)
        assert session.sim.status()["state"] == "running"
    deadline = time.monotonic() + 10
    while session.sim.status()["state"] == "running" and time.monotonic() < deadline:
        time.sleep(0.05)
    assert session.sim.status()["state"] == "idle"
    # a page that reconnects within the grace time keeps the run going
    session.sim.orphan_grace = 5.0
    with client.websocket_connect(WS) as ws:
        _start(client, ws)
    with client.websocket_connect(WS) as ws:
        time.sleep(0.3)
        assert session.sim.status()["state"] == "running"
        _until(ws, lambda m: m["type"] in ("sim", "ctrl"))
    client.post("/api/sim", json={"action": "stop"})
    assert json.dumps(session.sim.status())


def test_run_pauses_at_the_scene_duration_and_reports_rtf(client, session, tmp_path):
    """Issue 14 item 9: a duration set in the design stops the run there (to the step);
    the ctrl messages carry the measured real-time factor."""
    _ramp_scene(tmp_path)
    assert client.post("/api/open", json={"path": "ramp.scene.json"}).status_code == 200
    sim = dict(session.design.doc["scene"].get("sim") or {})
    edit(client, op="set_scene", key="sim", value={**sim, "duration": 0.05})
    with client.websocket_connect(WS) as ws:
        hello = _start(client, ws)
        assert hello["duration"] == 0.05
        msg = _until(ws, lambda m: m["type"] == "ctrl" and m["time"] > 0)
        assert msg["duration"] == 0.05 and msg["rtf"] >= 0
        deadline = time.monotonic() + 60
        while session.sim.status()["state"] == "running" and time.monotonic() < deadline:
            time.sleep(0.05)
        st = session.sim.status()
        assert st["state"] == "paused" and st["duration"] == 0.05
        dt = session.sim.sim.timestep
        assert 0.05 - 1e-9 <= st["time"] < 0.05 + dt + 1e-9
        assert st["rtf"] > 0
        client.post("/api/sim", json={"action": "stop"})
    # without a duration of its own the run goes on (the scene default does not stop it)
    rest = {k: v for k, v in sim.items() if k != "duration"}
    edit(client, op="set_scene", key="sim", value=rest or None)
    with client.websocket_connect(WS) as ws:
        assert client.post("/api/sim", json={"action": "start"}).status_code == 200
        rev = session.design.revision  # (the stopped run's hello comes first)
        hello = _until(ws, lambda m: m["type"] == "sim" and m["revision"] == rev)
        assert hello["duration"] is None and session.sim.duration is None
        client.post("/api/sim", json={"action": "stop"})
