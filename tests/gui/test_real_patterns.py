"""Real patterns in the GUI: Origami Simulator SVGs, the package's own folded FOLD, folding a
flat sheet from the page (issue 14 items 1-3), through the page's API."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from gui_helpers import edit

from origami.pattern import io as pio
from origami.pattern.library import miura_ori

PATTERNS = Path(__file__).resolve().parents[2].parent / "shared" / "patterns"  # ../shared/patterns
OS_SVGS = ["miura-ori.svg", "waterbomb.svg", "flappingBird.svg", "traditionalCrane.svg",
           "huffmanWaterbomb.svg", "honeycombKiri.svg", "singlesquaretwist.svg"]


def _pairwise(xy):
    xy = np.asarray(xy, dtype=float)[:, :2]
    return np.linalg.norm(xy[:, None] - xy[None], axis=-1)


@pytest.mark.parametrize("name", OS_SVGS)
def test_origami_simulator_svg_opens_flat_and_offers_folding(client, session, tmp_path, name):
    """Item 1: the opacity-as-angle targets do not close; the sheet opens flat, Run is not
    refused, and folding to the targets is one edit whose springs are signed by M/V."""
    src = PATTERNS / name
    if not src.is_file():
        pytest.skip(f"{src} is not on this machine")
    shutil.copy(src, tmp_path / name)
    r = client.post("/api/open", json={"path": name})
    assert r.status_code == 200, r.text
    notices = r.json()["result"]["notices"]
    assert any("Fold to targets" in n for n in notices), notices
    state = r.json()["state"]
    assert state["derived"]["mesh"]["preview"] == "flat"
    assert all(e["angle"] is None for e in state["edges"])
    targets = {e["id"]: (e["kind"], e["target"]) for e in state["edges"] if e["target"]}
    assert targets
    # the scene (what Run builds) is accepted: no closure refusal
    session.scene()
    out = edit(client, op="fold_to_targets", percent=50, stiffness=0.01)
    folds = {e["id"]: e["fold"] for e in out["state"]["edges"] if e["fold"]}
    assert set(folds) == set(targets)
    for eid, (kind, target) in targets.items():
        rest = folds[eid]["rest_angle"]
        assert rest == pytest.approx(0.5 * target, abs=1e-9)
        if kind in "MV":
            assert np.sign(rest) == (1 if kind == "V" else -1), (eid, kind, rest)
    session.scene()


def test_origami_simulator_miura_runs_from_the_page(client, session, tmp_path):
    """Item 1, the run itself: Run starts on the opened SVG (not refused)."""
    src = PATTERNS / "miura-ori.svg"
    if not src.is_file():
        pytest.skip(f"{src} is not on this machine")
    shutil.copy(src, tmp_path / src.name)
    assert client.post("/api/open", json={"path": src.name}).status_code == 200
    edit(client, op="fold_to_targets", percent=100, stiffness=0.01)
    r = client.post("/api/sim", json={"action": "start"})
    assert r.status_code == 200, r.text
    assert r.json()["sim"]["state"] == "running"
    client.post("/api/sim", json={"action": "stop"})


def test_packages_folded_fold_runs_and_shows_its_crease_pattern(client, session, tmp_path):
    """Item 2: `origami convert miura_ori -p m=10 -p n=10 -p fold_angle=40 miura10.fold`,
    opened: the 2D view is the crease pattern (not the projection), the start shape is the
    folded form, and Run's scene builds."""
    folded = miura_ori(m=10, n=10, fold_angle=40)
    flat = miura_ori(m=10, n=10)
    pio.save(folded, tmp_path / "miura10.fold")
    r = client.post("/api/open", json={"path": "miura10.fold"})
    assert r.status_code == 200, r.text
    s = r.json()["state"]
    xy = [[v["x"], v["y"]] for v in s["vertices"]]
    np.testing.assert_allclose(_pairwise(xy), _pairwise(flat.vertices_coords), atol=1e-9)
    # not the projection: the projection is shorter than the crease pattern
    assert not np.allclose(_pairwise(folded.vertices_coords), _pairwise(flat.vertices_coords),
                           atol=1e-3)
    assert any("unfolded crease pattern" in n for n in r.json()["result"]["notices"])
    from origami.sim.build import build_model, start_positions

    scene = session.scene()
    x0 = start_positions(scene)
    np.testing.assert_allclose(x0[: folded.num_vertices], folded.vertices_coords, atol=1e-9)
    assert build_model(scene).model.nv > 0
    r = client.post("/api/sim", json={"action": "start"})
    assert r.status_code == 200, r.text
    client.post("/api/sim", json={"action": "stop"})


def test_flat_miura_folds_with_springs_signed_by_mountain_valley(session):
    """Item 3: Miura, flat start, springs k = 0.01 resting at 60 deg signed by M/V on every
    selected edge (one edit over many edges): the folds move towards their signs."""
    from origami.sim.build import build_model
    from origami.sim.run import Simulation

    cp = miura_ori(m=3, n=3)
    session.design.load_pattern(cp)
    d = session.design
    d.apply({"op": "set_scene", "key": "gravity", "value": [0, 0, 0]})
    mv = [eid for eid, e in d.doc["edges"].items() if e["kind"] in "MV"]
    d.apply({"op": "fold_to_targets", "ids": mv, "angle": 60, "stiffness": 0.01})
    built = build_model(session.scene())
    sim = Simulation(built)
    sim.step(int(round(0.6 / sim.timestep)))
    angles = np.degrees(sim.fold_angles())
    rest = np.degrees(np.asarray(built.fold_rest, dtype=float))
    assert np.all(np.abs(rest) == pytest.approx(60.0))
    moved = np.abs(angles) > 1.0
    assert moved.mean() > 0.9, angles
    assert np.all(np.sign(angles[moved]) == np.sign(rest[moved]))


def test_fold_to_targets_refuses_when_nothing_has_a_target():
    from origami.gui.state import Design, DesignError

    d = Design(miura_ori(m=1, n=1))
    with pytest.raises(DesignError, match="no fold edge has a target"):
        d.apply({"op": "fold_to_targets"})
    with pytest.raises(DesignError, match="'fold percent' = 120 is outside"):
        d.apply({"op": "fold_to_targets", "percent": 120, "angle": 10})
