"""API tests of the live DOF readout: a count asked for a design that changed is superseded,
and a count is cached per sheet geometry (a pin does not start a new one)."""

from __future__ import annotations

import threading

import pytest
from gui_helpers import draw_folded_square, edit

pytest.importorskip("starlette", reason="the gui extra (starlette, uvicorn) is not installed")
pytest.importorskip("httpx", reason="starlette's test client needs httpx (gui-test extra)")


def test_dof_requests_for_a_design_that_changed_are_superseded(client, session):
    pytest.importorskip("origami.kinematics.counting", reason="kinematics counting not built")
    ids = draw_folded_square(client)
    out = {}
    # hold the count slot as a long count would; a request for this design waits for it
    session._dof_lock.acquire()
    try:
        t = threading.Thread(target=lambda: out.setdefault("old", session.dof()))
        t.start()
        t.join(0.3)
        assert t.is_alive()  # waiting for the running count
        edit(client, op="set_position", id=ids[3], z=0.2)  # the design changes meanwhile
    finally:
        session._dof_lock.release()
    t.join(10)
    assert out["old"]["superseded"] is True and out["old"]["available"] is False
    assert session.dof_stats == {"computed": 0, "superseded": 1}
    new = client.get("/api/dof").json()
    assert new["available"] and new["current"] and new["revision"] == session.design.revision
    assert session.dof_stats["computed"] == 1
    # asked again for the same geometry (a pin does not change it): answered from the cache
    edit(client, op="pin", ids=[ids[0]])
    again = client.get("/api/dof").json()
    assert again["isometries"] == new["isometries"] and session.dof_stats["computed"] == 1
    assert again["revision"] == session.design.revision
