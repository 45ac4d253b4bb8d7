"""Edit replies as deltas (issue 14 item 7): merged into the page's state they give exactly
the state the server has, record for record, and the unchanged 3D preview is not resent."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gui_helpers import draw_folded_square, edit

from origami.gui.delta import apply_delta, state_delta


def _edit_since(client, since, **request):
    r = client.post(f"/api/edit?since={since}", json=request)
    assert r.status_code == 200, r.text
    return r.json()


def test_delta_replies_rebuild_the_servers_state(client):
    draw_folded_square(client)
    page = client.get("/api/state").json()
    rng = np.random.default_rng(7)
    kinds = []
    for i in range(25):
        ids = [v["id"] for v in page["vertices"]]
        choice = rng.integers(5)
        if choice == 0 or len(ids) < 5:
            req = {"op": "add_vertex", "x": 3.0 + float(rng.random()), "y": float(i)}
        elif choice == 1 and page["can_undo"]:
            req = {"op": "undo"}
        elif choice == 2:
            fold = [e["id"] for e in page["edges"] if e["kind"] == "V"]
            req = {"op": "set_edges", "ids": fold, "angle": float(rng.uniform(-90, 90))}
        elif choice == 3:
            req = {"op": "pin", "ids": [int(rng.choice(ids))]}
        else:
            req = {"op": "move_vertex", "id": max(ids), "x": 5.0 + i, "y": -1.0}
        reply = _edit_since(client, page["revision"], **req)
        assert "state" not in reply
        kinds.append(sorted(reply["delta"]["set"]) + sorted(reply["delta"]["records"]))
        page = apply_delta(page, reply["delta"])
        assert page == client.get("/api/state").json(), req
    # a vertex drawn beside the sheet changes records, not the preview: it is not resent
    assert any("derived" not in k and "vertices" in k for k in kinds)
    assert any("derived" in k for k in kinds)  # a new fold angle does resend it


def test_delta_is_small_and_a_stale_page_gets_the_whole_state(client):
    draw_folded_square(client)
    rev = client.get("/api/state").json()["revision"]
    full = edit(client, op="add_vertex", x=4, y=4)
    delta = _edit_since(client, full["state"]["revision"], op="add_vertex", x=5, y=4)
    assert len(json.dumps(delta)) < len(json.dumps(full)) / 2
    assert delta["delta"]["records"]["vertices"]["changed"][0]["x"] == 5
    # a page still at an older revision (another tab edited) gets everything
    stale = _edit_since(client, rev, op="add_vertex", x=6, y=4)
    assert "delta" not in stale and stale["state"]["revision"] == rev + 3
    r = client.post("/api/edit?since=x", json={"op": "add_vertex", "x": 0, "y": 9})
    assert r.status_code == 400 and "since" in r.json()["error"]


def test_state_delta_of_removed_and_dropped_keys():
    old = {"revision": 3, "edges": [{"id": 1}, {"id": 4}], "gone": 1, "derived": {"m": 1}}
    new = {"revision": 4, "edges": [{"id": 4}], "derived": old["derived"]}
    d = state_delta(old, new)
    assert d == {"base": 3, "set": {"revision": 4},
                 "records": {"edges": {"changed": [], "removed": [1]}}, "dropped": ["gone"]}
    assert apply_delta(old, d) == new
    with pytest.raises(ValueError, match="revision 2"):
        apply_delta({"revision": 2}, d)
