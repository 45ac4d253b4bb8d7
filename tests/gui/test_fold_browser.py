"""Issue 14 items 8 and 12 in the browser: the fold-percent slider and the 3D camera.

Dragging the slider moves the 3D sheet along the rigid folding path; releasing it makes that
closed state the start of the next Run (the run's t = 0 frame is checked against the state
the server computes independently with ``closed_state_at``).  An Origami Simulator SVG whose
targets admit no rigid path says so and folds by the simulation.  Reset view restores the
default camera; the view refits when the design grows.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_browser import browser, browser_page, screenshot_pixels, server, settle  # noqa: F401

pytestmark = pytest.mark.browser
PATTERNS = Path(__file__).resolve().parents[2].parent / "shared" / "patterns"  # ../shared/patterns


def _load(page, session, cp, name):
    page.click("#btn-stop")
    with session.lock:
        session.design.load_pattern(cp, name=name)
    page.evaluate("window.__app.refresh()")
    settle(page)


def test_fold_slider_rigid_path_and_run_start(server, browser_page):  # noqa: F811
    from origami.gui.folding import closed_state_at, fold_path, fold_targets
    from origami.pattern.library import miura_ori

    session, _ = server
    page, offsite, errors = browser_page
    _load(page, session, miura_ori(m=3, n=3), "miura3")
    page.fill("#fold-angle", "90")
    page.dispatch_event("#fold-angle", "change")
    page.wait_for_function("document.querySelector('#fold-method').dataset.state === 'rigid'",
                           timeout=60_000)
    assert "rigid folding path" in page.inner_text("#fold-method")
    flat = np.array(page.evaluate("window.__app.sheetPositions()")).reshape(-1, 3)
    assert np.abs(flat[:, 2]).max() < 1e-9
    # drag the slider from its left end to the middle with the mouse
    box = page.locator("#fold-percent").bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 2, y)
    page.mouse.down()
    for f in (0.2, 0.35, 0.5):
        page.mouse.move(box["x"] + f * box["width"], y)
    page.wait_for_function("window.__app.fold.previews > 0", timeout=20_000)
    rev = page.evaluate("window.__app.state.revision")
    page.mouse.up()
    settle(page, rev + 1)
    pct = float(page.input_value("#fold-percent"))
    assert 40 <= pct <= 60
    assert page.inner_text("#fold-percent-value") == str(int(pct))
    assert "rigid folding path" in page.inner_text("#message")
    # the page's 3D sheet and the server's start shape are the closed state at pct
    with session.lock:
        cp, targets, vids, eids, _ = fold_targets(session.design, 90.0)
    th, x, res = closed_state_at(fold_path(cp, targets), pct)
    assert res < 1e-9
    shown = np.array(page.evaluate("window.__app.sheetPositions()")).reshape(-1, 3)
    np.testing.assert_allclose(shown[: len(x)], x, atol=1e-5)
    assert np.ptp(shown[:, 2]) > 0.1  # really folded
    kinds = np.asarray(cp.edges_assignment)
    angles = {e["id"]: e["angle"] for e in page.evaluate("window.__app.state.edges")}
    sheet_angles = np.array([angles[e] or 0.0 for e in eids])
    assert np.all(sheet_angles[kinds == "V"] > 0) and np.all(sheet_angles[kinds == "M"] < 0)
    img, _ = screenshot_pixels(page, "#view3d", "fold-slider-50")
    # Run: the run starts from that shape (its t = 0 frame after Reset)
    page.fill("#speed", "0.05")
    page.click("#btn-run")
    page.wait_for_function("window.__app.sim.framesReceived > 2", timeout=30_000)
    page.click("#btn-pause")
    page.click("#btn-reset")
    page.wait_for_function("window.__app.sim.frame && window.__app.sim.frame.time === 0",
                           timeout=20_000)
    f0 = np.array(page.evaluate("window.__app.sim.frame.positions")).reshape(-1, 3)
    np.testing.assert_allclose(f0[: len(x)], x, atol=1e-5)
    page.click("#btn-stop")
    assert not errors, errors
    assert not offsite


def test_fold_slider_origami_simulator_svg(server, browser_page):  # noqa: F811
    svg = PATTERNS / "miura-ori.svg"
    if not svg.is_file():
        pytest.skip(f"{svg} is absent")
    from origami.pattern import io as pio

    session, _ = server
    page, offsite, errors = browser_page
    _load(page, session, pio.load(svg), "miura-ori")
    page.fill("#fold-angle", "")
    page.dispatch_event("#fold-angle", "change")
    page.wait_for_function(
        "['rigid', 'simulation'].includes(document.querySelector('#fold-method').dataset.state)",
        timeout=120_000)
    state = page.evaluate("document.querySelector('#fold-method').dataset.state")
    rev = page.evaluate("window.__app.state.revision")
    page.eval_on_selector("#fold-percent", "(el) => { el.value = 50; "
                          "el.dispatchEvent(new Event('input')); "
                          "el.dispatchEvent(new Event('change')); }")
    settle(page, rev + 1)
    edges = session.design.doc["edges"]
    # the file's rounding (Kawasaki defect 8e-5 rad) leaves no rigid branch as written; the
    # pattern projected onto flat-foldability has one (tests/gui/test_flat_projection.py)
    assert state == "rigid", page.inner_text("#fold-method")
    assert "projected onto flat-foldability" in page.inner_text("#fold-method")
    assert any(e["angle"] for e in edges.values())
    screenshot_pixels(page, "#panel", "fold-svg-panel")
    assert not errors, errors
    assert not offsite


def test_camera_reset_and_refit_as_design_grows(server, browser_page):  # noqa: F811
    from origami.pattern.library import miura_ori

    session, _ = server
    page, offsite, errors = browser_page
    _load(page, session, miura_ori(m=2, n=2), "small")
    page.click("#btn-reset-view")
    home = page.evaluate("window.__app.camera.position()")
    # orbit the view with the mouse
    box = page.locator("#view3d").bounding_box()
    cx, cy = box["x"] + box["width"] * 0.3, box["y"] + box["height"] * 0.3
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 120, cy + 40, steps=5)
    page.mouse.up()
    moved = page.evaluate("window.__app.camera.position()")
    assert np.linalg.norm(np.subtract(moved, home)) > 1e-3
    page.click("#btn-reset-view")
    np.testing.assert_allclose(page.evaluate("window.__app.camera.position()"), home, atol=1e-9)
    # the design grows (an edit, not an open): the view refits, keeping its direction
    refits = page.evaluate("window.__app.camera.refits")
    with session.lock:
        session.design.load_pattern(miura_ori(m=6, n=6), name="big")
    page.evaluate("window.__app.refresh()")
    settle(page)
    page.wait_for_function(f"window.__app.camera.refits > {refits}", timeout=10_000)
    ids = [v for v in page.evaluate("window.__app.state.derived.mesh.vertex_ids") if v >= 0]
    pts = np.array([page.evaluate(f"window.__app.vertexToPage3d({v})") for v in ids])
    inside = ((pts[:, 0] >= box["x"]) & (pts[:, 0] <= box["x"] + box["width"])
              & (pts[:, 1] >= box["y"]) & (pts[:, 1] <= box["y"] + box["height"]))
    assert inside.all(), f"{(~inside).sum()} vertices outside the 3D view after the refit"
    screenshot_pixels(page, "#view3d", "camera-refit")
    assert not errors, errors
    assert not offsite
