"""The GUI in a real browser: Debian's Chromium, headless, driven by Playwright.

Draws a small pattern by clicking, defines faces, adds joints, an actuator and pins, runs the
simulation, moves the actuator's slider and checks that the page state matches the server's,
that the 3D view renders, and that the page never talks to another machine.  Skipped (with
the reason) only where Playwright or Chromium is missing.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
from gui_helpers import chromium_context, open_page, serve_app, square_design

pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("ORIGAMI_GUI_SHOTS", "")) if os.environ.get("ORIGAMI_GUI_SHOTS") \
    else None


@pytest.fixture
def server(tmp_path):
    """A server of its own for each test (its own session and folder)."""
    pytest.importorskip("starlette", reason="the gui extra (starlette) is not installed")
    from origami.gui.server import GuiSession

    session = GuiSession(tmp_path / "gui-root-dir")
    session.root.mkdir(exist_ok=True)
    for url in serve_app(session):
        yield session, url
    session.close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """One headless Chromium for the module (starting it costs seconds)."""
    yield from chromium_context(tmp_path_factory.mktemp("chromium-profile"),
                                {"width": 1400, "height": 820})


@pytest.fixture
def browser_page(server, browser):
    """A new page of the test's own server: ``(page, offsite, errors)``."""
    ctx, offsite = browser
    offsite.clear()
    page, errors = open_page(ctx, server[1])
    try:
        yield page, offsite, errors
    finally:
        page.close()


def show(page, session, *, actuated=False):
    """Give the session the hand-drawn square of the first test and show it on the page."""
    ids = square_design(session, actuated=actuated)
    page.evaluate("window.__app.refresh()")
    settle(page, session.design.revision)
    return ids


def click_world(page, x, y, *, shift=False):
    px, py = page.evaluate(f"window.__app.worldToPage({x}, {y})")
    if shift:
        page.keyboard.down("Shift")
    page.mouse.click(px, py)
    if shift:
        page.keyboard.up("Shift")


def settle(page, revision=None):
    """Wait until the page has no request in flight (and has seen ``revision``)."""
    cond = "window.__app.pending === 0"
    if revision is not None:
        cond += f" && window.__app.state.revision >= {revision}"
    # generous: requests in flight include the DOF count, whose worker process may still be
    # importing the package on a loaded 2-core machine (seconds)
    page.wait_for_function(cond, timeout=60_000)


def wait_until(pred, message, timeout=60.0):
    """Poll a server-side condition (the page's are waited for with wait_for_function)."""
    deadline = time.monotonic() + timeout
    while not pred():
        assert time.monotonic() < deadline, message
        time.sleep(0.02)


def screenshot_pixels(page, selector, name):
    import matplotlib.image as mpimg

    png = page.locator(selector).screenshot()
    path = (SHOTS or Path(os.environ.get("TMPDIR", "/tmp"))) / f"origami-gui-{name}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png)
    return mpimg.imread(str(path))[..., :3], path


def test_draw_faces_actuate_simulate(server, browser_page):
    session, _ = server
    page, offsite, errors = browser_page
    # draw a unit square (boundary) and its valley diagonal by clicking
    page.click("#tools button[data-tool=edge]")
    page.check("#kinds input[value=B]")
    for x, y in [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]:
        click_world(page, x, y)
        settle(page)
    page.keyboard.press("Escape")
    page.check("#kinds input[value=V]")
    click_world(page, 0, 0)
    click_world(page, 1, 1)
    settle(page)
    page.keyboard.press("Escape")
    st = page.evaluate("window.__app.state")
    assert len(st["vertices"]) == 4 and len(st["edges"]) == 5
    assert sorted(e["kind"] for e in st["edges"]) == ["B", "B", "B", "B", "V"]
    # faces by clicking inside the regions; a click outside gets a clear message
    page.click("#tools button[data-tool=face]")
    click_world(page, 0.75, 0.25)
    settle(page)
    click_world(page, 0.25, 0.75)
    settle(page)
    click_world(page, 0.5, 1.2)
    settle(page)
    assert "outside the sheet" in page.inner_text("#message")
    st = page.evaluate("window.__app.state")
    assert len(st["faces"]) == 2 and len(st["derived"]["mesh"]["triangles"]) == 2
    # the page shows exactly the server's design
    design = session.design.to_json()
    assert st["revision"] == session.design.revision
    for key in ("vertices", "edges", "faces"):
        assert st[key] == design[key], key
    # joints x, y, z and a position actuator on the corner (0, 1); pin the other three
    page.click("#tools button[data-tool=select]")
    click_world(page, 0, 1)
    for a in "xyz":
        page.click(f"#ins-joint-{a}")
        settle(page)
    zj = [j["id"] for j in session.design.to_json()["joints"] if j["axes"] == "z"][0]
    page.fill(f"#act-newgain-{zj}", "200")
    page.click(f"button.add-actuator[data-joint='{zj}']")
    settle(page)
    # rubber-band select the bottom edge's vertices, shift-click the third
    x0, y0 = page.evaluate("window.__app.worldToPage(-0.2, -0.2)")
    x1, y1 = page.evaluate("window.__app.worldToPage(1.2, 0.2)")
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move((x0 + x1) / 2, (y0 + y1) / 2)
    page.mouse.move(x1, y1)
    page.mouse.up()
    assert sorted(page.evaluate("window.__app.selection.vertices")) == [0, 1]
    click_world(page, 1, 1, shift=True)
    page.click("#ins-pin")
    settle(page)
    design = session.design.to_json()
    assert len(design["pins"]) == 3 and len(design["actuators"]) == 1
    assert page.evaluate("window.__app.state.actuators.length") == 1
    # the DOF worker process may still be importing the package on a loaded machine
    page.wait_for_function("window.__app.dof && window.__app.dof.available", timeout=120_000)
    dof = page.evaluate("window.__app.dof")
    assert (dof["isometries"], dof["nontrivial"]) == (7, 1)
    assert "nontrivial" in page.inner_text("#dof")
    # run the simulation and drive the actuator with its slider
    page.click("#btn-run")
    page.wait_for_function("window.__app.sim.framesReceived > 3", timeout=60_000)
    slider = page.locator("#sliders input[type=range]")
    assert slider.count() == 1
    box = slider.bounding_box()
    page.mouse.click(box["x"] + 0.9 * box["width"], box["y"] + box["height"] / 2)
    value = float(slider.input_value())
    assert value > 0.2
    name = design["actuators"][0]["name"]
    page.wait_for_function(
        "window.__app.sim.frame && window.__app.sim.frame.positions[11] > 0.2", timeout=120_000)
    wait_until(lambda: session.sim.status()["ctrl"][name] == pytest.approx(value, abs=1e-9),
               "the server never got the slider value", 60)
    page.wait_for_function(
        f"document.querySelector('#sliders .slider[data-actuator=\"{name}\"] .mode')"
        ".textContent === 'manual'")
    frame = page.evaluate("window.__app.sim.frame")
    x = np.array(frame["positions"]).reshape(-1, 3)
    # the flap turned about the diagonal: the pinned corners stay, the edges keep length
    np.testing.assert_allclose(x[:3], [[0, 0, 0], [1, 0, 0], [1, 1, 0]], atol=1e-6)
    assert np.linalg.norm(x[3] - x[0]) == pytest.approx(1.0, abs=0.02)
    assert abs(frame["folds"][0]) > 10.0
    cell = page.inner_text("#fold-table .fold-angle")
    assert abs(float(cell)) > 10.0
    assert "max strain" in page.inner_text("#sim-readout")
    # the 3D view rendered the folded sheet (not a blank canvas)
    page.wait_for_function("window.__app.renders > 3")
    img, path = screenshot_pixels(page, "#view3d", "view3d")
    bg = np.array([0xE8, 0xEC, 0xF1]) / 255
    differs = np.abs(img - bg).max(axis=2) > 0.08
    assert differs.mean() > 0.02, f"3D view looks blank ({differs.mean():.4f}), see {path}"
    assert len(np.unique((img * 31).astype(int).reshape(-1, 3), axis=0)) > 8
    # pause: the time stops; reset: back to the flat start, slider back to the scene's value
    page.click("#btn-pause")
    page.wait_for_function("window.__app.sim.status.state === 'paused'")
    t1 = session.sim.status()["time"]
    time.sleep(0.3)  # a negative check (no step while paused) needs some time to pass
    assert session.sim.status()["time"] == t1
    page.click("#btn-reset")
    page.wait_for_function(
        "window.__app.sim.frame.time === 0 && window.__app.pending === 0 "
        "&& Math.abs(Number(document.querySelector('#sliders input').value)) < 1e-9")
    assert float(slider.input_value()) == pytest.approx(0.0, abs=1e-9)
    x = np.array(page.evaluate("window.__app.sim.frame.positions")).reshape(-1, 3)
    np.testing.assert_allclose(x[3], [0, 1, 0], atol=1e-6)
    screenshot_pixels(page, "body", "page")
    assert not offsite, f"the page requested other machines: {offsite}"
    assert not errors, f"errors in the page: {errors}"


def test_page_keeps_working_offline_and_undo_from_the_keyboard(server, browser_page):
    session, _ = server
    page, offsite, errors = browser_page
    show(page, session)
    n = len(session.design.to_json()["vertices"])
    page.click("#tools button[data-tool=vertex]")
    click_world(page, 0.5, -0.25)
    settle(page)
    assert len(session.design.to_json()["vertices"]) == n + 1
    page.locator("#canvas2d").focus()
    page.keyboard.press("Control+z")
    settle(page)
    assert len(session.design.to_json()["vertices"]) == n
    assert page.evaluate("window.__app.state.vertices.length") == n
    # exact coordinates typed in
    page.fill("#new-x", "1.37")
    page.fill("#new-y", "-0.5")
    page.click("#btn-add-xy")
    settle(page)
    xs = [(v["x"], v["y"]) for v in session.design.to_json()["vertices"]]
    assert (1.37, -0.5) in xs
    assert not offsite and not errors, (offsite, errors)


def test_save_open_and_mjcf_from_the_page(server, browser_page):
    session, _ = server
    page, offsite, errors = browser_page
    show(page, session, actuated=True)
    before = session.design.to_json()
    page.fill("#file-path", "drawn.fold")
    page.click("#btn-save")
    settle(page)
    assert "saved drawn.fold" in page.inner_text("#message")
    assert (session.root / "drawn.fold").is_file()
    page.click("#btn-clear")
    settle(page)
    assert page.evaluate("window.__app.state.vertices.length") == 0
    page.click("#btn-open")
    settle(page)
    after = session.design.to_json()
    assert [(v["x"], v["y"]) for v in after["vertices"]] == [
        (v["x"], v["y"]) for v in before["vertices"]]
    assert len(after["faces"]) == len(before["faces"]) == 2
    assert page.evaluate("window.__app.state.revision") == session.design.revision
    page.fill("#file-path", "../escape.fold")
    page.click("#btn-save")
    settle(page)
    assert "outside the folder" in page.inner_text("#message")
    page.click("#btn-mjcf")
    page.wait_for_selector("#mjcf-dialog[open]")
    assert "<mujoco" in page.inner_text("#mjcf-text")
    page.click("#mjcf-close")
    assert not offsite and not errors, (offsite, errors)


def _ramp_scene_with_mesh() -> dict:
    from origami.sim.scene import _SQUARE_FOLD

    tetra = {"vertices": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]],
             "faces": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]}
    return {"version": 1, "name": "ramp", "pattern": {"fold": _SQUARE_FOLD},
            "gravity": [0, 0, 0],
            "joints": [{"vertices": [0, 1, 2], "type": "pinned"},
                       {"vertex": 3, "type": "slide", "axes": "xyz"}],
            "actuators": [{"name": "lift", "joint": "v3_z", "type": "position", "kp": 100.0,
                           "signal": {"type": "ramp", "from": 0.0, "to": 0.4, "end": 1.0}}],
            "objects": [{"name": "wedge", "shape": "mesh", "mesh": tetra, "mass": 0.02,
                         "pos": [1.3, 0.2, 0.0], "fixed": True}]}


def test_3d_drag_fold_model_material_signals_and_toml(server, browser_page):
    import json
    import tomllib

    session, _ = server
    page, offsite, errors = browser_page
    show(page, session, actuated=True)
    page.wait_for_function("window.__app.sim.source === 'design' && window.__app.pending === 0")
    # --- a DOF count that waits while the design changes again is superseded; the page
    # shows the count of the design on screen only
    page.wait_for_function("window.__app.dofPending === 0")
    before = dict(session.dof_stats)
    page.click("#tools button[data-tool=vertex]")
    session._dof_lock.acquire()  # as if a long count were running
    try:
        # vertices on the sheet's boundary (they split it; a vertex beside the sheet would
        # not change the count and is answered from the cache)
        click_world(page, 0.5, 0.0)
        page.wait_for_function("window.__app.dofPending === 1")
        click_world(page, 0.25, 0.0)
        page.wait_for_function("window.__app.dofPending === 2")
    finally:
        session._dof_lock.release()
    page.wait_for_function("window.__app.dofPending === 0 && window.__app.dof.revision === "
                           "window.__app.state.revision")
    assert session.dof_stats["superseded"] == before["superseded"] + 1
    assert session.dof_stats["computed"] == before["computed"] + 1
    assert page.evaluate("window.__app.dofDropped") >= 1
    for _ in range(2):
        page.click("#btn-undo")
        settle(page)
    page.click("#tools button[data-tool=select]")
    # --- drag a vertex up along z in the 3D view
    corner = next(v["id"] for v in session.design.to_json()["vertices"]
                  if (v["x"], v["y"]) == (0.0, 1.0))
    page.select_option("#drag-axis", "z")
    cam = page.evaluate("window.__app.cameraPosition()")
    px, py = page.evaluate(f"window.__app.vertexToPage3d({corner})")
    rev = page.evaluate("window.__app.state.revision")
    page.mouse.move(px, py)
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(px, py - 12 * k)
    drag = page.evaluate("window.__app.drag3d")
    assert drag["vid"] == corner and drag["moved"] and drag["constraint"] == "z"
    assert drag["point"][2] > 0.05  # the preview follows the pointer up the z axis
    # issue 14 item 6: the preview moves the sheet itself, not only a marker
    i = page.evaluate("window.__app.state.derived.mesh.vertex_ids").index(corner)
    drawn = page.evaluate("window.__app.sheetPositions()")
    assert drawn[3 * i: 3 * i + 3] == pytest.approx(drag["point"], abs=1e-5)
    screenshot_pixels(page, "#view3d", "drag3d-moving")
    page.mouse.up()
    settle(page, rev + 1)
    pos = session.design.doc["vertices"][corner]["pos"]
    assert pos is not None and pos[:2] == pytest.approx([0.0, 1.0], abs=1e-9) and pos[2] > 0.05
    assert page.evaluate("window.__app.selection.vertices") == [corner]
    # the press on the vertex did not orbit the camera; the page shows the server's design
    assert page.evaluate("window.__app.cameraPosition()") == pytest.approx(cam, abs=1e-9)
    st = page.evaluate("window.__app.state")
    assert st["vertices"] == session.design.to_json()["vertices"]
    mesh = st["derived"]["mesh"]
    assert mesh["coords"][mesh["vertex_ids"].index(corner)] == pytest.approx(pos, abs=1e-9)
    assert page.locator("#ins-pz").input_value() == str(pos[2]) or float(
        page.locator("#ins-pz").input_value()) == pytest.approx(pos[2], abs=1e-9)
    screenshot_pixels(page, "#view3d", "drag3d")
    # in the view plane: the vertex moves in the plane through it facing the camera
    page.select_option("#drag-axis", "plane")
    px, py = page.evaluate(f"window.__app.vertexToPage3d({corner})")
    rev = page.evaluate("window.__app.state.revision")
    page.mouse.move(px, py)
    page.mouse.down()
    for k in range(1, 5):
        page.mouse.move(px + 10 * k, py + 4 * k)
    drag = page.evaluate("window.__app.drag3d")
    page.mouse.up()
    settle(page, rev + 1)
    new = np.array(session.design.doc["vertices"][corner]["pos"])
    old = np.array(drag["from"])
    assert np.linalg.norm(new - old) > 0.05
    assert float((new - old) @ np.array(drag["normal"])) == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(new, drag["point"], atol=1e-6)  # the preview was exact
    assert page.evaluate("window.__app.cameraPosition()") == pytest.approx(cam, abs=1e-9)
    page.select_option("#drag-axis", "z")
    # --- a fold model on the valley edge, picked in the 2D view
    page.click("#tools button[data-tool=select]")
    click_world(page, 0.5, 0.5)
    valley = next(e["id"] for e in session.design.to_json()["edges"] if e["kind"] == "V")
    page.wait_for_function(f"window.__app.selection.edge === {valley}")
    page.select_option("#ins-fold-model", "spring")
    page.fill("#ins-fold-stiffness", "0.05")
    page.fill("#ins-fold-rest", "30")
    page.click("#ins-fold-set")
    settle(page)
    assert session.design.doc["edges"][valley]["fold"] == {
        "model": "spring", "stiffness": 0.05, "rest_angle": 30.0}
    assert "own fold model" in page.inner_text("#fold-model")
    # --- the sheet material
    page.fill("#mat-poisson", "0.2")
    page.fill("#mat-damping", "0.5")
    page.fill("#mat-face_rigidity", "3")
    page.click("#btn-material")
    settle(page)
    assert session.design.doc["scene"]["material"] == {"poisson": 0.2, "damping": 0.5,
                                                       "face_rigidity": 3}
    # --- save as TOML from the page
    page.fill("#file-path", "drawn.toml")
    page.click("#btn-save")
    settle(page)
    assert "saved drawn.toml" in page.inner_text("#message")
    doc = tomllib.loads((session.root / "drawn.toml").read_text())
    assert doc["folds"]["edges"] and doc["material"]["damping"] == 0.5
    # --- a scene with a ramp signal and a mesh object: signal vs manual per actuator
    (session.root / "ramp.scene.json").write_text(json.dumps(_ramp_scene_with_mesh()))
    page.fill("#file-path", "ramp.scene.json")
    page.click("#btn-open")
    settle(page)
    assert "mesh" in page.inner_text("#objects")
    n0 = page.evaluate("window.__app.sim.framesReceived")
    page.click("#btn-run")
    page.wait_for_function("window.__app.sim.hello && window.__app.sim.hello.actuators"
                           f".some((a) => a.name === 'lift') && window.__app.sim.framesReceived"
                           f" > {n0 + 3}", timeout=60_000)
    mode = "#sliders .slider[data-actuator=lift] .mode"
    slider = page.locator("#sliders .slider[data-actuator=lift] input[type=range]")
    page.wait_for_function(f"document.querySelector('{mode}').textContent === 'signal (ramp)'")
    # the slider follows the ramp
    page.wait_for_function(
        "Number(document.querySelector('#sliders .slider[data-actuator=lift] input').value)"
        " > 0.05", timeout=60_000)
    assert page.locator("#sliders .slider[data-actuator=lift] .follow").is_disabled()
    box = slider.bounding_box()
    page.mouse.click(box["x"] + 0.2 * box["width"], box["y"] + box["height"] / 2)
    page.wait_for_function(f"document.querySelector('{mode}').textContent === 'manual'")
    wait_until(lambda: session.sim.status()["modes"] == {"lift": "manual"},
               "the server never took the slider")
    held = float(slider.input_value())
    assert held < 0.0
    wait_until(lambda: session.sim.status()["ctrl"]["lift"] == pytest.approx(held, abs=1e-9),
               "the server does not hold the slider value")
    page.click("#sliders .slider[data-actuator=lift] .follow")
    page.wait_for_function(f"document.querySelector('{mode}').textContent === 'signal (ramp)'")
    wait_until(lambda: session.sim.status()["modes"] == {"lift": "signal"},
               "the server did not give the actuator back to its signal")
    page.wait_for_function(
        "Number(document.querySelector('#sliders .slider[data-actuator=lift] input').value)"
        " > 0.05", timeout=60_000)
    # the ramp (0.4 at t >= 1 s) lifts the corner: the sheet folds about its diagonal
    page.wait_for_function("Math.abs(window.__app.sim.frame.folds[0]) > 10", timeout=60_000)
    page.wait_for_function("window.__app.renders > 3")
    img, path = screenshot_pixels(page, "body", "signals")
    page.click("#btn-stop")
    assert not offsite, f"the page requested other machines: {offsite}"
    assert not errors, f"errors in the page: {errors}"


def test_multi_edge_fold_to_targets_redo_and_labels(server, browser_page):
    """Issue 14 items 3, 5, 13: shift-click selects several edges, the fold slider springs
    them to a percent of their M/V-signed target, Ctrl+Z / Ctrl+Shift+Z undo and redo,
    angle labels are rounded."""
    from origami.pattern.library import miura_ori

    session, _ = server
    page, offsite, errors = browser_page
    with session.lock:
        session.design.load_pattern(miura_ori(m=2, n=2), name="m2")
    page.evaluate("window.__app.refresh()")
    settle(page)
    page.click("#btn-fit")
    page.click("#tools button[data-tool=select]")
    st = page.evaluate("window.__app.state")
    V = {v["id"]: (v["x"], v["y"]) for v in st["vertices"]}
    mv = [e for e in st["edges"] if e["kind"] in "MV"]
    m = next(e for e in mv if e["kind"] == "M")
    v = next(e for e in mv if e["kind"] == "V")

    def mid(e):
        (ax, ay), (bx, by) = V[e["a"]], V[e["b"]]
        return 0.5 * (ax + bx), 0.5 * (ay + by)

    click_world(page, *mid(m))
    click_world(page, *mid(v), shift=True)
    assert sorted(page.evaluate("window.__app.selection.edges")) == sorted([m["id"], v["id"]])
    assert "2 edges" in page.inner_text("#ins-edges")
    page.fill("#fold-angle", "60")
    page.fill("#fold-k", "0.02")
    rev = page.evaluate("window.__app.state.revision")
    page.eval_on_selector("#fold-percent", "(el) => { el.value = 50; "
                          "el.dispatchEvent(new Event('change')); }")
    settle(page, rev + 1)
    edges = session.design.doc["edges"]
    assert edges[m["id"]]["fold"] == {"model": "spring", "stiffness": 0.02, "rest_angle": -30.0}
    assert edges[v["id"]]["fold"] == {"model": "spring", "stiffness": 0.02, "rest_angle": 30.0}
    others = [e["id"] for e in mv if e["id"] not in (m["id"], v["id"])]
    assert all("fold" not in edges[i] for i in others)
    # Ctrl+Z undoes, Ctrl+Shift+Z redoes (it used to undo again)
    page.mouse.click(5, 5)  # focus the page, not an input
    page.keyboard.press("Control+z")
    settle(page, rev + 2)
    assert "fold" not in session.design.doc["edges"][m["id"]]
    page.keyboard.press("Control+Shift+Z")
    settle(page, rev + 3)
    assert session.design.doc["edges"][m["id"]]["fold"]["rest_angle"] == -30.0
    assert page.evaluate("window.__app.fmtAngle(-45.52095254923328)") == "-45.5"
    assert page.evaluate("window.__app.fmtAngle(90)") == "90"
    screenshot_pixels(page, "#canvas2d", "multi-edge-fold")
    # item 13: the help panel (shown on a first visit; automated browsers open it by hand)
    page.click("#btn-help")
    assert page.is_visible("#help-panel") and "Ctrl+Shift+Z" in page.inner_text("#help-panel")
    page.click("#help-close")
    assert not page.is_visible("#help-panel")
    # item 12: fit the 3D view
    page.click("#btn-fit3d")
    assert not errors, errors
    assert not offsite
