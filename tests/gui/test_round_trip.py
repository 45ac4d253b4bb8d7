"""Open -> save keeps every scene field (issue 14 item 6), for every example scene."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from origami.sim.scene import load_scene, scene_to_dict

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted([*ROOT.glob("examples/*.json"), *ROOT.glob("examples/*.toml"),
                 *ROOT.glob("origami/data/*.json")])


def _same_scene(a, b) -> None:
    da, db = scene_to_dict(a), scene_to_dict(b)
    pa, pb = da.pop("pattern"), db.pop("pattern")
    # the pattern is written inline; its refinement and scale go with it
    for key in ("mesh", "scale"):
        assert pa.get(key) == pb.get(key), key
    assert da == db
    ca, cb = a.pattern, b.pattern
    np.testing.assert_allclose(ca.vertices_coords, cb.vertices_coords, rtol=0, atol=1e-12)
    assert ca.edges_vertices.tolist() == cb.edges_vertices.tolist()
    assert ca.edges_assignment.tolist() == cb.edges_assignment.tolist()
    assert [list(f) for f in ca.faces_vertices] == [list(f) for f in cb.faces_vertices]


def test_there_are_example_scenes():
    assert len(SCENES) >= 4, SCENES


@pytest.mark.parametrize("path", SCENES, ids=[p.name for p in SCENES])
@pytest.mark.parametrize("suffix", [".scene.json", ".toml"])
def test_open_save_keeps_every_scene_field(client, session, tmp_path, path, suffix):
    name = path.name if path.name.endswith((".toml", ".scene.json")) else \
        path.stem + ".scene.json"
    shutil.copy(path, tmp_path / name)
    r = client.post("/api/open", json={"path": name})
    assert r.status_code == 200, r.text
    r = client.post("/api/save", json={"path": "again" + suffix})
    assert r.status_code == 200, r.text
    original = load_scene(path)
    again = load_scene(tmp_path / ("again" + suffix))
    _same_scene(original, again)
