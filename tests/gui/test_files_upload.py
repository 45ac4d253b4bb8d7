"""Files given to the page (issue 14 item 11): an upload is copied into the start folder (names
escaping it and oversized files refused, written atomically, never replacing another file)
and opened; a pixel SVG is opened again at a chosen unit or width."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from origami.pattern import io as pio
from origami.pattern.library import miura_ori

#: ``../shared/patterns`` beside the repository (real pattern files; tests skip without it).
SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "patterns"

@pytest.fixture
def dof_workers():
    """These tests count no DOF: the session runs without a DOF worker process."""
    return 0


def _fold_bytes(tmp_path_factory, **kw) -> bytes:
    out = tmp_path_factory.mktemp("elsewhere") / "m.fold"
    pio.save(miura_ori(**kw), out)
    return out.read_bytes()


def _upload(client, name, data, **params):
    return client.post("/api/upload", params={"name": name, **params}, content=data,
                       headers={"Content-Type": "application/octet-stream"})


def test_upload_is_copied_into_the_start_folder_and_opened(client, session,
                                                           tmp_path_factory):
    data = _fold_bytes(tmp_path_factory, m=2, n=3)
    r = _upload(client, "miura.fold", data)
    assert r.status_code == 200, r.text
    res = r.json()["result"]
    assert res["path"] == "miura.fold" and not res["renamed"] and not res["reused"]
    assert res["opened"]["kind"] == "pattern"
    assert (session.root / "miura.fold").read_bytes() == data
    st = r.json()["state"]
    assert len(st["vertices"]) == miura_ori(m=2, n=3).num_vertices
    assert st["revision"] == session.design.revision
    # nothing else was written (no temporary file left beside it)
    assert sorted(os.listdir(session.root)) == ["miura.fold"]
    # the same file again is reused; other content under that name is never replaced
    assert _upload(client, "miura.fold", data).json()["result"]["reused"]
    other = _fold_bytes(tmp_path_factory, m=3, n=3)
    res = _upload(client, "miura.fold", other).json()["result"]
    assert res["path"] == "miura-2.fold" and res["renamed"]
    assert (session.root / "miura.fold").read_bytes() == data
    assert (session.root / "miura-2.fold").read_bytes() == other
    assert len(session.design.to_json()["vertices"]) == miura_ori(m=3, n=3).num_vertices


@pytest.mark.parametrize(("name", "why"), [
    ("../escape.fold", "without folders"), ("sub/x.fold", "without folders"),
    ("..\\x.fold", "without folders"), ("/etc/x.fold", "without folders"),
    (".hidden.fold", "hidden"), ("x\u0000.fold", "control characters"),
    ("x\n.fold", "control characters"), ("notes.txt", "not a pattern or scene"),
    ("model.xml", "not a pattern or scene"), ("a" * 300 + ".fold", "at most 255"),
    ("", "needs a file name"),
])
def test_upload_names_escaping_or_unknown_are_refused(client, session, name, why):
    r = _upload(client, name, b'{"vertices_coords": []}')
    assert r.status_code == 403, r.text
    assert why in r.json()["error"]
    assert os.listdir(session.root) == []


def test_upload_through_a_symlink_out_of_the_folder_is_refused(client, session, tmp_path_factory):
    outside = tmp_path_factory.mktemp("outside")
    (session.root / "link.fold").symlink_to(outside / "target.fold")
    r = _upload(client, "link.fold", _fold_bytes(tmp_path_factory, m=1, n=1))
    assert r.status_code == 403 and "outside the folder" in r.json()["error"]
    assert os.listdir(outside) == []


def test_oversized_uploads_are_refused_with_the_limit(client, session, monkeypatch):
    from origami.gui import files

    big = b" " * (files.MAX_FILE + 1)
    r = _upload(client, "big.fold", big)  # refused from its Content-Length
    assert r.status_code == 413
    assert "the largest file the GUI takes" in r.json()["error"] and "16 MB" in r.json()["error"]
    monkeypatch.setattr(files, "MAX_FILE", 100)
    r = _upload(client, "small.fold", b"x" * 101)
    assert r.status_code == 413 and "100 bytes" in r.json()["error"]
    assert os.listdir(session.root) == []


def test_a_file_that_does_not_open_is_not_kept(client, session):
    before = session.design.revision
    r = _upload(client, "broken.fold", b'{"vertices_coords": [[0, 0], [1')
    assert r.status_code == 400, r.text
    assert "broken.fold" in r.json()["error"]
    assert os.listdir(session.root) == []
    assert session.design.revision == before
    r = _upload(client, "empty.fold", b"")
    assert r.status_code == 400 and "empty" in r.json()["error"]


def test_a_scene_and_its_pattern_file_upload_together(client, session, tmp_path_factory):
    fold = _fold_bytes(tmp_path_factory, m=1, n=2)
    r = _upload(client, "sheet.fold", fold, open="0")
    assert r.status_code == 200 and "opened" not in r.json()["result"]
    scene = json.dumps({"version": 1, "pattern": "sheet.fold", "gravity": [0, 0, -9.81]})
    r = _upload(client, "run.scene.json", scene.encode())
    assert r.status_code == 200, r.text
    assert r.json()["result"]["opened"]["kind"] == "scene"
    # a scene name that is taken keeps its double suffix when renamed
    r = _upload(client, "run.scene.json", scene.replace("-9.81", "-1").encode())
    assert r.json()["result"]["path"] == "run-2.scene.json"


# ----------------------------------------------------------------------- SVG units
def _svg(session, name="px.svg", width=970.0):
    cp = miura_ori(m=2, n=2)
    x = np.asarray(cp.vertices_coords, dtype=float)
    x = x * (width / np.ptp(x[:, 0]))
    pio.save(cp.replace(vertices_coords=x), session.root / name)
    return name


def _width(state):
    xs = [v["x"] for v in state["vertices"]]
    return max(xs) - min(xs)


@pytest.mark.parametrize(("body", "width"), [
    ({"unit": "px_mm"}, 0.970), ({"unit": "css"}, 970 * 0.0254 / 96), ({"unit": "m"}, 970.0),
    ({"width": 0.25}, 0.25)])
def test_a_pixel_svg_opens_at_the_chosen_unit(client, session, body, width):
    name = _svg(session)
    r = client.post("/api/open", json={"path": name})
    assert r.status_code == 200
    w0 = _width(r.json()["state"])
    assert w0 == pytest.approx(970.0, rel=1e-3)
    rev = r.json()["state"]["revision"]
    r = client.post("/api/open_scaled", json={"path": name, "revision": rev, **body})
    assert r.status_code == 200, r.text
    st = r.json()["state"]
    assert _width(st) == pytest.approx(width, rel=1e-6 if "unit" in body else 1e-9)
    assert r.json()["result"]["factor"] == pytest.approx(width / w0, rel=1e-9)
    # only the size changes: same shape, same edges and kinds
    raw = pio.load(session.root / name)
    xy = np.array([[v["x"], v["y"]] for v in st["vertices"]])
    ref = np.asarray(raw.vertices_coords, float)[:, :2] * (width / w0)
    np.testing.assert_allclose(xy - xy.min(axis=0), ref - ref.min(axis=0),
                               atol=1e-9 * max(width, 1))
    assert sorted(e["kind"] for e in st["edges"]) == sorted(raw.edges_assignment.tolist())


def test_svg_units_are_refused_with_clear_messages(client, session):
    name = _svg(session)
    rev = client.post("/api/open", json={"path": name}).json()["state"]["revision"]
    cases = [({"unit": "inch"}, 400, "'unit' must be one of px_mm, css, m"),
             ({"width": -1}, 400, "'target width' = -1 is outside"),
             ({"width": float("inf")}, 400, "not valid JSON"),
             ({"unit": "css", "path": "../x.svg"}, 403, "outside the folder"),
             ({"unit": "css", "revision": rev + 5}, 409, "the design changed since")]
    for body, status, text in cases:
        req = {"path": name, "revision": rev, **body}
        raw = json.dumps(req).replace("Infinity", "1e999x")
        r = client.post("/api/open_scaled", content=raw,
                        headers={"Content-Type": "application/json"})
        assert r.status_code == status, (body, r.text)
        assert text in r.json()["error"], (body, r.json())
    assert _width(client.get("/api/state").json()) == pytest.approx(970.0, rel=1e-3)


def test_origami_simulator_svg_uploaded_scaled_and_folded(client, session):
    """The real miura-ori.svg (970 px wide): uploaded, opened at 1 px = 1/96 in, its fold
    targets kept, folded to them; the scene Run builds is accepted."""
    from gui_helpers import edit

    src = str(SHARED / "miura-ori.svg")
    if not os.path.isfile(src):
        pytest.skip(f"{src} is not on this machine")
    with open(src, "rb") as f:
        r = _upload(client, "miura-ori.svg", f.read())
    assert r.status_code == 200, r.text
    st = r.json()["state"]
    w_px = _width(st)
    assert w_px == pytest.approx(970.0, rel=1e-3)
    targets = {e["id"]: e["target"] for e in st["edges"] if e["target"] is not None}
    assert targets
    r = client.post("/api/open_scaled", json={"path": "miura-ori.svg", "unit": "css",
                                              "revision": st["revision"]})
    assert r.status_code == 200, r.text
    st = r.json()["state"]
    assert _width(st) == pytest.approx(w_px * 0.0254 / 96, rel=1e-9)
    assert {e["id"]: e["target"] for e in st["edges"] if e["target"] is not None} == targets
    edit(client, op="fold_to_targets", percent=50, stiffness=0.01)
    scene = session.scene()
    assert np.ptp(np.asarray(scene.pattern.vertices_coords)[:, 0]) == pytest.approx(
        _width(st), rel=1e-9)
