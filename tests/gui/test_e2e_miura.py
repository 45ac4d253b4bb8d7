"""End to end in Chromium (issue 14): edit and run a 441-vertex Miura-ori through the page.

Opens a 20 x 20 Miura FOLD file from the start folder, edits it (a vertex beside the sheet,
undo, a typed vertex on a boundary edge that splits it, a pin), checks after every edit
that the page's state (merged from the edit replies' deltas) is exactly the server's, and
that the edit replies are small; then springs every fold towards 30 degrees, runs, and
checks the frames.  Times are recorded (client-side round trip and the share spent in the
page), never asserted: on a shared 2-core machine they are noise.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from test_browser import (  # noqa: F401 - the module's server and browser fixtures
    browser,
    browser_page,
    click_world,
    screenshot_pixels,
    server,
    wait_until,
)

pytestmark = [pytest.mark.browser, pytest.mark.slow]


def settle(page, timeout=120_000):
    page.wait_for_function("window.__app.pending === 0", timeout=timeout)


def _timed_edit(page, act):
    """Run ``act`` (a click or key press making one edit); the page's round trip in ms and
    the network part of it (resource timing of the edit request)."""
    r0 = page.evaluate("window.__app.state.revision")
    page.evaluate("performance.clearResourceTimings(); window.__t0 = performance.now()")
    act()
    page.wait_for_function(f"window.__app.state.revision > {r0} && window.__app.pending === 0",
                           timeout=120_000)
    total, net, size = page.evaluate(
        "(() => { const e = performance.getEntriesByType('resource')"
        ".filter((x) => x.name.includes('/api/edit')); const r = e[e.length - 1];"
        " return [performance.now() - window.__t0, r ? r.duration : null,"
        " r ? r.encodedBodySize : null]; })()")
    return {"total_ms": round(total, 1), "network_ms": net and round(net, 1), "bytes": size}


def _same_as_server(page, session):
    st = page.evaluate("window.__app.state")
    srv = session.design.to_json()
    assert st["revision"] == session.design.revision
    for key in ("vertices", "edges", "faces", "pins", "joints", "warnings"):
        assert st[key] == srv[key], key
    return st


def test_edit_and_run_a_441_vertex_miura(server, browser_page):  # noqa: F811
    from origami.pattern import io as pio
    from origami.pattern.library import miura_ori

    session, _ = server
    page, offsite, errors = browser_page
    page.set_default_timeout(120_000)
    pio.save(miura_ori(m=20, n=20, a=0.01, b=0.01), session.root / "miura441.fold")
    page.fill("#file-path", "miura441.fold")
    page.click("#btn-open")
    settle(page)
    page.click("#btn-fit")
    st = _same_as_server(page, session)
    assert len(st["vertices"]) == 441 and len(st["faces"]) == 400
    xs = [v["x"] for v in st["vertices"]]
    ys = [v["y"] for v in st["vertices"]]
    x_off, y_mid = max(xs) + 0.02, 0.5 * (min(ys) + max(ys))
    timings = {}
    # --- a vertex beside the sheet: the preview is unchanged and is not sent again
    page.click("#tools button[data-tool=vertex]")
    timings["add_vertex"] = _timed_edit(page, lambda: click_world(page, x_off, y_mid))
    st = _same_as_server(page, session)
    assert len(st["vertices"]) == 442
    assert timings["add_vertex"]["bytes"] is None or timings["add_vertex"]["bytes"] < 20_000
    page.mouse.click(5, 5)  # focus the page, not an input
    timings["undo"] = _timed_edit(page, lambda: page.keyboard.press("Control+z"))
    assert len(_same_as_server(page, session)["vertices"]) == 441
    # --- a vertex at the middle of a boundary edge: it splits the edge, the sheet changes
    xy = {v["id"]: (v["x"], v["y"]) for v in st["vertices"]}
    edge = next(e for e in st["edges"] if e["kind"] == "B")
    mx, my = (0.5 * (xy[edge["a"]][k] + xy[edge["b"]][k]) for k in (0, 1))
    faces_before = session.derived()["mesh"]["triangles"]
    n_edges = len(st["edges"])
    page.fill("#new-x", repr(mx))  # typed: a click lands on an edge only by chance
    page.fill("#new-y", repr(my))
    timings["split_edge"] = _timed_edit(page, lambda: page.click("#btn-add-xy"))
    st = _same_as_server(page, session)
    assert len(st["edges"]) == n_edges + 1  # the edge split in two
    mesh = page.evaluate("window.__app.state.derived.mesh")
    assert mesh == session.derived()["mesh"]  # the new preview came with the delta
    assert mesh["triangles"] != faces_before and len(mesh["vertex_ids"]) == 442
    # --- pin the new vertex from the inspector
    page.click("#tools button[data-tool=select]")
    new = max(v["id"] for v in st["vertices"])
    click_world(page, mx, my)
    page.wait_for_function(f"window.__app.selection.vertices.includes({new})")
    timings["pin"] = _timed_edit(page, lambda: page.click("#ins-pin"))
    assert _same_as_server(page, session)["pins"] == [new]
    screenshot_pixels(page, "body", "miura441-edited")
    # --- spring every fold towards 30 degrees (M/V signed) and run
    page.fill("#fold-angle", "30")
    page.fill("#fold-k", "0.0001")
    page.click("#btn-fold-targets")
    settle(page)
    folds = [e for e in session.design.doc["edges"].values() if e["kind"] in ("M", "V")]
    assert folds and all(e.get("fold", {}).get("rest_angle") == (30.0 if e["kind"] == "V"
                                                                  else -30.0) for e in folds)
    n0 = page.evaluate("window.__app.sim.framesReceived")
    page.click("#btn-run")
    page.wait_for_function(f"window.__app.sim.framesReceived > {n0 + 3}", timeout=180_000)
    wait_until(lambda: session.sim.status()["steps"] > 3, "the run did not step", 120)
    frame = page.evaluate("window.__app.sim.frame")
    x = np.array(frame["positions"]).reshape(-1, 3)
    assert x.shape[0] >= 442 and np.isfinite(x).all() and frame["strain"] < 0.05
    assert session.sim.status()["state"] == "running", session.sim.status()["error"]
    # the pinned vertex stays where it was drawn
    i = page.evaluate("window.__app.sim.hello.vertex_ids").index(new)
    np.testing.assert_allclose(x[i], [mx, my, 0.0], atol=1e-6)
    # an edit while the run goes on (and the page's DOF count of the last change)
    page.click("#tools button[data-tool=vertex]")
    timings["add_vertex_while_running"] = _timed_edit(
        page, lambda: click_world(page, x_off, y_mid + 0.01))
    _same_as_server(page, session)
    img, path = screenshot_pixels(page, "#view3d", "miura441-run")
    bg = np.array([0xE8, 0xEC, 0xF1]) / 255
    assert (np.abs(img - bg).max(axis=2) > 0.08).mean() > 0.02, f"blank 3D view, see {path}"
    page.click("#btn-stop")
    settle(page)
    shots = os.environ.get("ORIGAMI_GUI_SHOTS")
    if shots:
        Path(shots, "miura441-timings.json").write_text(json.dumps(timings, indent=1))
    print("edit timings in the page (ms):", json.dumps(timings))
    assert not offsite, f"the page requested other machines: {offsite}"
    assert not errors, f"errors in the page: {errors}"
