"""The fold-percent slider on the server: rigid path, percent -> shape, start shape of a run.

The rigid state the slider sets is checked against independent computations: its closure
residual (vertex loop closure), the isometry of every edge against the flat pattern, the
mountain/valley signs, and the simulator's own start shape (``origami.sim`` builds it from
the saved fold angles by another route, :func:`origami.sim.build.start_positions`).
"""

from __future__ import annotations

import numpy as np
import pytest
from gui_helpers import edit

from origami.gui.folding import closed_state_at, fold_path, fold_targets, preview_at
from origami.gui.state import Design
from origami.pattern.library import degree4_vertex, miura_ori


def _edge_lengths(x, cp):
    ev = np.asarray(cp.edges_vertices)
    return np.linalg.norm(x[ev[:, 0]] - x[ev[:, 1]], axis=1)


@pytest.fixture(scope="module")
def miura():
    d = Design(miura_ori(m=3, n=3))
    cp, targets, vids, eids, _ = fold_targets(d, 90.0)
    return d, cp, targets, fold_path(cp, targets)


def test_rigid_path_found_for_miura(miura):
    _, cp, targets, r = miura
    assert r["method"] == "rigid", r.get("reason")
    assert r["reached"] == 100.0
    assert float(np.max(r["path"].residuals)) < 1e-9


@pytest.mark.parametrize("percent", [25.0, 50.0, 80.0])
def test_closed_state_is_rigid_and_signed(miura, percent):
    _, cp, targets, r = miura
    th, x, res = closed_state_at(r, percent)
    assert res < 1e-9
    # driven crease exactly at the percent of its target
    k = r["driven"]
    assert th[k] == pytest.approx(percent / 100 * targets[k], abs=1e-12)
    # every edge keeps its flat length (faces rigid)
    flat = np.column_stack([cp.vertices_coords[:, :2], np.zeros(cp.num_vertices)])
    np.testing.assert_allclose(_edge_lengths(x, cp), _edge_lengths(flat, cp), atol=1e-9)
    # mountain/valley signs: valleys fold positive, mountains negative, all of them move
    kinds = np.asarray(cp.edges_assignment)
    assert np.all(th[kinds == "V"] > 1e-3)
    assert np.all(th[kinds == "M"] < -1e-3)
    # the preview (linear between path samples) is within the chord error of the state
    gap = np.abs(preview_at(r, percent) - x).max()
    assert gap < 1e-2 * np.ptp(flat[:, 0])


def test_no_rigid_path_falls_back_to_simulation():
    d = Design(degree4_vertex())
    ids = [e for e, r in d.doc["edges"].items() if r["kind"] in "MV"]
    d.apply({"op": "set_edges", "ids": ids, "kind": "V"})  # four valleys: Maekawa violated
    cp, targets, *_ = fold_targets(d, 90.0)
    r = fold_path(cp, targets)
    assert r["method"] == "simulation"
    assert "mountain/valley" in r["reason"]


def test_api_slider_sets_the_start_shape(client, session):
    session.design.load_pattern(miura_ori(m=3, n=3))
    st = client.get("/api/fold", params={"wait": 60, "angle": 90}).json()
    assert st["state"] == "rigid", st
    pv = client.get("/api/fold/preview", params={"percent": 50, "angle": 90}).json()
    assert pv["state"] == "rigid" and len(pv["coords"]) == len(pv["vertex_ids"])
    rev = session.design.revision
    r = client.post("/api/fold/set", json={"percent": 50, "angle": 90})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["result"]["method"] == "rigid" and body["result"]["residual"] < 1e-9
    assert session.design.revision == rev + 1  # one undoable edit
    # the run's start shape: the simulator's start positions from the saved fold angles
    from origami.sim.build import start_positions

    x0 = start_positions(session.scene())
    cp, targets, vids, eids, _ = fold_targets(session.design, 90.0)
    _, x, _ = closed_state_at(fold_path(cp, targets), 50.0)
    np.testing.assert_allclose(x0[: len(x)], x, atol=1e-7)
    mesh = body["state"]["derived"]["mesh"]
    assert mesh["preview"] == "target fold angles"
    np.testing.assert_allclose(np.asarray(mesh["coords"])[: len(x)], x, atol=1e-7)
    # the path is cached: the edit the slider made does not recompute it
    n = session.fold_paths.computed
    assert client.get("/api/fold", params={"angle": 90}).json()["state"] == "rigid"
    assert session.fold_paths.computed == n
    edit(client, op="undo")
    assert all(e["angle"] is None for e in session.design.doc["edges"].values())


def test_api_simulation_fallback_sets_springs(client, session):
    d = session.design
    d.load_pattern(degree4_vertex())
    ids = [e for e, r in d.doc["edges"].items() if r["kind"] in "MV"]
    d.apply({"op": "set_edges", "ids": ids, "kind": "V"})
    st = client.get("/api/fold", params={"wait": 60, "angle": 60}).json()
    assert st["state"] == "simulation" and "simulation" in st["message"]
    r = client.post("/api/fold/set", json={"percent": 50, "angle": 60})
    assert r.status_code == 200, r.text
    assert r.json()["result"]["method"] == "simulation"
    rests = {d.doc["edges"][e]["fold"]["rest_angle"] for e in ids}
    assert rests == {30.0}


def test_api_percent_out_of_range(client):
    r = client.get("/api/fold/preview", params={"percent": 150})
    assert r.status_code == 400 and "percent" in r.json()["error"]


def test_targets_stay_after_the_slider_set_the_start_angles():
    """Without targets of its own (the M/V magnitude, or the file's angles) the sheet keeps
    the targets its path was computed for: 100 % means the same after a set."""
    from origami.gui.folding import set_fold_percent

    d = Design(miura_ori(m=2, n=2))
    cp, targets, vids, eids, key = fold_targets(d)  # default magnitude, no M/V angle
    r = fold_path(cp, targets)
    assert r["method"] == "rigid", r.get("reason")
    set_fold_percent(d, r, eids, 50.0)
    assert any(e["angle"] for e in d.doc["edges"].values())
    assert fold_targets(d)[4] == key
    np.testing.assert_allclose(fold_targets(d)[1], targets, atol=1e-9)
