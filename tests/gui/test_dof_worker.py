"""The DOF count's worker process and the page's schema (issue 14 item 7, issue 10)."""

from __future__ import annotations

import pytest

from origami.gui.derived import compute_derived, dof_input, dof_run
from origami.gui.state import Design, DesignError
from origami.pattern.library import miura_ori


def test_worker_counts_as_the_server_would_and_ends_with_its_pipe():
    from origami.gui.dof_worker import DofWorker

    d = Design(miura_ori(m=2, n=2, fold_angle=30))
    prepared = dof_input(d, compute_derived(d))
    w = DofWorker()
    try:
        assert w.ready.wait(120), "the worker did not start"
        got = w.run(prepared)
        assert got == dof_run(*prepared) | {"seconds": got["seconds"]}
        assert got["available"] and got["nontrivial"] >= 1
    finally:
        w.close()
    assert w.proc.wait(timeout=10) == 0  # closing its stdin ends it
    with pytest.raises(OSError, match="not running"):
        w.run(prepared)


def test_session_counts_in_the_worker_and_falls_back_without_it(tmp_path):
    from origami.gui.session import GuiSession

    s = GuiSession(tmp_path, Design(miura_ori(m=2, n=2, fold_angle=30)))
    here = dof_run(*dof_input(s.design, s.derived()))["nontrivial"]
    s.start_dof_worker()
    assert s._dof_pool.ready.wait(120)
    assert s.dof()["nontrivial"] == here
    s._dof_pool.proc.kill()  # a dead worker: the count is done here instead
    s._dof_pool.proc.wait()
    s._dof = None
    assert s.dof()["nontrivial"] == here and s._dof_pool is None
    s.close()


def test_page_schema_comes_from_the_scene():
    import dataclasses

    from origami.gui.server import page_schema
    from origami.sim.scene import MaterialSpec

    sch = page_schema()
    assert [f["key"] for f in sch["material"]] == [f.name for f in dataclasses.fields(MaterialSpec)]
    assert sch["gain_keys"] == {"position": "kp", "velocity": "kv", "motor": "gear"}


def test_messages_use_user_facing_names():
    """Issue 14 item 14: a sphere of radius -1 names the sphere's size, not 's'."""
    d = Design(miura_ori(m=1, n=1))
    with pytest.raises(DesignError, match="sphere size") as exc:
        d.apply({"op": "add_object", "shape": "sphere", "size": [-1], "face": 0})
    assert "'s'" not in str(exc.value)
    with pytest.raises(DesignError, match="ground height"):
        d.apply({"op": "set_ground", "enabled": True, "height": float("nan")})
