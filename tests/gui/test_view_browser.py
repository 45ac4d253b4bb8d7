"""The view and file features in a real browser (Debian's Chromium, headless, Playwright):
colour maps with their legend, plots, edge ids on hover (issue 14 item 10), the file picker,
drag and drop and SVG units (item 11), and no stale run after Run, Stop, Open / New and a
reload, nor a wrong state when reloading during a run (item 4).  Skipped (with the reason)
only where Playwright or Chromium is missing.  Screenshots go to $ORIGAMI_GUI_SHOTS (or the
temporary folder) as origami-view-*.png.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import pytest
from gui_helpers import chromium_page, serve_app

from origami.pattern import io as pio
from origami.pattern.library import miura_ori

pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("ORIGAMI_GUI_SHOTS") or os.environ.get("TMPDIR", "/tmp"))
PATTERNS = Path(__file__).resolve().parents[2].parent / "shared" / "patterns"  # ../shared/patterns


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    pytest.importorskip("starlette", reason="the gui extra (starlette) is not installed")
    from origami.gui.server import GuiSession

    session = GuiSession(tmp_path_factory.mktemp("view-root"))
    session.dof_workers = 0  # tiny sheets: counted in the server, no extra process
    # a reload on 2 shared cores can take longer than the 3 s after which a run nobody
    # watches stops; these tests check what the reloaded page shows, not that timing
    session.sim.orphan_grace = 30.0
    for url in serve_app(session):
        yield session, url


@pytest.fixture(scope="module")
def browser(server, tmp_path_factory):
    yield from chromium_page(server[1], tmp_path_factory.mktemp("chromium-view-profile"),
                             {"width": 1400, "height": 900})


def ready(page):
    page.wait_for_function("window.__app && window.__app.ready", timeout=20_000)


def settle(page):
    page.wait_for_function("window.__app.pending === 0", timeout=15_000)


def shot(page, selector, name):
    import matplotlib.image as mpimg

    path = SHOTS / f"origami-view-{name}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(page.locator(selector).screenshot())
    return mpimg.imread(str(path))[..., :3], path


def open_file(page, name):
    page.fill("#file-path", name)
    page.click("#btn-open")
    settle(page)


def lift_scene(*, sphere=False, ground=False, pull=False) -> dict:
    from origami.sim.scene import _SQUARE_FOLD

    doc = {"version": 1, "name": "lift", "pattern": {"fold": _SQUARE_FOLD},
           "gravity": [0, 0, 0],
           # long enough that no run in these tests pauses at its duration
           "sim": {"duration": 600.0},
           "joints": [{"vertices": [0, 1, 2], "type": "pinned"},
                      {"vertex": 3, "type": "slide", "axes": "xyz"}],
           "actuators": [{"name": "lift", "joint": "v3_z", "type": "position", "kp": 100.0,
                          "signal": {"type": "ramp", "from": 0.0, "to": 0.5, "end": 0.5}}]}
    if pull:  # in the sheet's plane: the corner's triangle stretches
        doc["actuators"].append({"name": "pull", "joint": "v3_x", "type": "position",
                                 "kp": 200.0, "signal": {"type": "ramp", "from": 0.0,
                                                         "to": -0.2, "end": 0.5}})
    if sphere:
        doc["objects"] = [{"name": "ball", "shape": "sphere", "size": [0.1], "mass": 0.01,
                           "pos": [1.5, 0.5, 0.3], "fixed": True}]
    if ground:
        doc["ground"] = {"height": -0.2}
    return doc


def run_until(page, condition, n0=None):
    n0 = page.evaluate("window.__app.sim.framesReceived") if n0 is None else n0
    page.click("#btn-run")
    page.wait_for_function(f"window.__app.sim.hello && window.__app.sim.framesReceived > {n0 + 3}"
                           f" && ({condition})", timeout=30_000)


def test_colour_maps_with_legend_and_plots(server, browser):
    session, _ = server
    page, offsite, errors = browser
    (session.root / "pull.scene.json").write_text(json.dumps(lift_scene(pull=True)))
    open_file(page, "pull.scene.json")
    run_until(page, "Math.abs(window.__app.sim.frame.folds[0]) > 20 && "
              "window.__app.sim.frame.time > 0.6")
    page.click("#btn-pause")
    page.wait_for_function("window.__app.sim.status.state === 'paused'")
    # the crease gets a target: its error is the simulated angle minus 120 degrees
    eid = session.sim.describe()["fold_edges"][0]
    session.design.doc["edges"][eid]["target"] = 120.0
    # --- strain per triangle, with its legend
    page.select_option("#field-select", "strain")
    page.wait_for_function("window.__app.fields.applied > 0 && !document.querySelector("
                           "'#field-legend').hidden", timeout=15_000)
    data = page.evaluate("window.__app.fields.data")
    assert len(data["strain"]) == len(session.sim.sim.built.mesh.triangles)
    legend = page.inner_text("#field-legend")
    assert "membrane strain" in legend and "%" in legend and "range" in legend
    lo, hi = (float(page.inner_text(f"#field-legend .{k}").split()[0]) for k in ("lo", "hi"))
    print("strain per triangle", data["strain"])
    assert lo == 0 and hi == pytest.approx(max(100 * max(data["strain"]), 1e-4), rel=0.02)
    page.wait_for_function("window.__app.renders > 3")
    img, path = shot(page, "#view3d", "strain")
    # viridis: purple to yellow, none of the plain sheet's cream (0xf4e3c1)
    cream = np.abs(img - np.array([0xF4, 0xE3, 0xC1]) / 255).max(axis=2) < 0.06
    purple = (img[..., 2] > img[..., 1] + 0.08) & (img[..., 0] > img[..., 1])
    assert purple.mean() > 0.01 and cream.mean() < 0.002, (purple.mean(), cream.mean(), path)
    # --- fold-angle error per crease: blue (the fold is short of its target)
    page.select_option("#field-select", "fold_error")
    page.wait_for_function("window.__app.fields.data && window.__app.fields.data.fold_error"
                           " && document.querySelector('#field-legend .title').textContent"
                           ".includes('fold-angle error')", timeout=15_000)
    data = page.evaluate("window.__app.fields.data")
    assert data["reference_kind"] == ["target"]
    assert data["fold_error"][0] == pytest.approx(data["fold_angle"][0] - 120.0, abs=1e-6)
    assert data["fold_error"][0] < -30
    legend = page.inner_text("#field-legend")
    assert "deg" in legend and "1 target / 0 rest" in legend
    img, path = shot(page, "#view3d", "fold-error")
    blue = (img[..., 2] > img[..., 0] + 0.25) & (img[..., 2] > img[..., 1] + 0.15)
    assert blue.mean() > 0.002, (blue.mean(), path)
    # --- plots: fold angles, height, energy over time
    page.wait_for_function("window.__app.plots.drawn > 0")
    names = page.evaluate("window.__app.plots.names")
    assert names == [f"edge {eid}"]
    series = page.evaluate(f"window.__app.plots.series['fold:edge {eid}']")
    assert max(abs(x) for x in series if x is not None) > 20
    img, path = shot(page, "#plot-canvas", "plot-folds")
    line = (np.abs(img - np.array([0x1F, 0x77, 0xB4]) / 255).max(axis=2) < 0.12)
    assert line.mean() > 0.002, (line.mean(), path)
    page.select_option("#plot-select", "height")
    page.wait_for_function("window.__app.plots.names.includes('sheet top')")
    page.select_option("#plot-select", "energy")
    page.click("#btn-pause")  # resume: energies arrive with the polled fields
    page.wait_for_function("window.__app.plots.energyT.length > 2 && "
                           "window.__app.plots.names.includes('kinetic')", timeout=20_000)
    shot(page, "#plot-canvas", "plot-energy")
    shot(page, "body", "fields-page")
    page.select_option("#field-select", "none")
    page.wait_for_function("document.querySelector('#field-legend').hidden")
    page.select_option("#plot-select", "folds")
    page.click("#btn-stop")
    settle(page)
    assert not offsite and not errors, (offsite, errors)


def test_edge_ids_on_hover(server, browser):
    session, _ = server
    page, offsite, errors = browser
    (session.root / "lift.scene.json").write_text(json.dumps(lift_scene()))
    open_file(page, "lift.scene.json")
    st = page.evaluate("window.__app.state")
    V = {v["id"]: (v["x"], v["y"]) for v in st["vertices"]}
    diag = next(e for e in st["edges"] if e["kind"] in "MV")
    (ax, ay), (bx, by) = V[diag["a"]], V[diag["b"]]
    px, py = page.evaluate(f"window.__app.worldToPage({0.5 * (ax + bx)}, {0.5 * (ay + by)})")
    page.mouse.move(px - 20, py - 40)
    page.mouse.move(px, py)
    page.wait_for_selector("#hover-id:not([hidden])")
    text = page.inner_text("#hover-id")
    assert text.startswith(f"edge {diag['id']},"), text
    assert f"v{diag['a']}-v{diag['b']}" in text
    assert page.evaluate("window.__app.hover.edge") == diag["id"]
    shot(page, "#left", "hover")
    vx, vy = page.evaluate(f"window.__app.worldToPage({ax}, {ay})")
    page.mouse.move(vx, vy)
    page.wait_for_function(f"window.__app.hover.vertex === {diag['a']}")
    assert page.inner_text("#hover-id").startswith(f"vertex {diag['a']} ")
    # during a run, the fold table's rows outline their edge
    run_until(page, "true")
    page.hover("#fold-table tbody tr")
    page.wait_for_function(f"window.__app.hover.row === {diag['id']}")
    page.mouse.move(px, py)
    page.wait_for_function("document.querySelector('#hover-id').textContent.includes('now')")
    page.click("#btn-stop")
    settle(page)
    assert not offsite and not errors, (offsite, errors)


def test_file_picker_and_drop_open_patterns_and_svg_units(server, browser, tmp_path):
    session, _ = server
    page, offsite, errors = browser
    src = tmp_path / "picked.fold"  # outside the start folder
    pio.save(miura_ori(m=2, n=2), src)
    page.set_input_files("#file-upload", str(src))
    page.wait_for_function("window.__app.uploads.lastResult && window.__app.uploads.lastResult"
                           ".path === 'picked.fold'", timeout=15_000)
    settle(page)
    assert (session.root / "picked.fold").read_bytes() == src.read_bytes()
    n = miura_ori(m=2, n=2).num_vertices
    assert page.evaluate("window.__app.state.vertices.length") == n == len(
        session.design.to_json()["vertices"])
    assert "copied picked.fold into the start folder" in page.inner_text("#message")
    assert page.is_hidden("#svg-units")
    # drop an SVG drawn in pixels on the page: copied, opened, the unit bar offered
    svg = PATTERNS / "miura-ori.svg"
    text = svg.read_text() if svg.is_file() else None
    if text is None:
        cp = miura_ori(m=3, n=3)
        x = np.asarray(cp.vertices_coords, float) * 300.0
        pio.save(cp.replace(vertices_coords=x), tmp_path / "miura-ori.svg")
        text = (tmp_path / "miura-ori.svg").read_text()
    page.evaluate("""(text) => {
        const dt = new DataTransfer();
        dt.items.add(new File([text], 'miura-ori.svg', { type: 'image/svg+xml' }));
        const target = document.getElementById('canvas2d');
        for (const type of ['dragenter', 'dragover', 'drop']) {
          target.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true,
            cancelable: true }));
        }
    }""", text)
    page.wait_for_selector("#svg-units:not([hidden])", timeout=15_000)
    settle(page)
    assert (session.root / "miura-ori.svg").read_text() == text

    def width():
        xs = [v["x"] for v in session.design.to_json()["vertices"]]
        return max(xs) - min(xs)

    w_px = width()
    assert w_px > 100  # pixels, read as metres
    assert f"{w_px:.4g}" in page.inner_text("#svg-units")
    shot(page, "body", "svg-units")
    page.click("#svg-css")
    page.wait_for_selector("#svg-units", state="hidden")
    settle(page)
    assert width() == pytest.approx(w_px * 0.0254 / 96, rel=1e-9)
    assert "m per SVG unit" in page.inner_text("#message")
    page_w = page.evaluate("Math.max(...window.__app.state.vertices.map((v) => v.x)) - "
                           "Math.min(...window.__app.state.vertices.map((v) => v.x))")
    assert page_w == pytest.approx(width(), rel=1e-12)
    # Open the SVG by name: the bar again; a target width
    open_file(page, "miura-ori.svg")
    page.wait_for_selector("#svg-units:not([hidden])")
    page.fill("#svg-width", "0.3")
    page.click("#svg-width-apply")
    page.wait_for_selector("#svg-units", state="hidden")
    settle(page)
    assert width() == pytest.approx(0.3, rel=1e-9)
    shot(page, "body", "svg-scaled")
    # a file that is not a pattern is refused with its reason, nothing copied
    bad = tmp_path / "notes.txt"
    bad.write_text("hello")
    page.set_input_files("#file-upload", str(bad))
    page.wait_for_function("document.querySelector('#message').className === 'error'")
    assert "not a pattern or scene file" in page.inner_text("#message")
    assert not (session.root / "notes.txt").exists()
    assert not offsite and not errors, (offsite, errors)


def test_no_stale_run_after_stop_open_new_and_reload(server, browser):
    """Item 4: after Run, Stop, Open another file (or New) and a reload, the 3D view, the
    sliders, the fold table and the ground are the new design's only; a reload during a run
    shows the running state and the real slider values."""
    session, _ = server
    page, offsite, errors = browser
    (session.root / "ball.scene.json").write_text(json.dumps(lift_scene(sphere=True,
                                                                        ground=True)))
    pio.save(miura_ori(m=2, n=1), session.root / "plain.fold")
    open_file(page, "ball.scene.json")
    assert page.evaluate("window.__app.view3d.objects()") == 1
    assert page.evaluate("window.__app.view3d.ground()")
    run_until(page, "window.__app.sim.frame.time > 0.6")
    assert page.locator("#sliders .slider").count() == 1
    page.click("#btn-stop")
    settle(page)
    open_file(page, "plain.fold")

    def assert_plain():
        mesh = session.derived()["mesh"]
        assert page.evaluate("window.__app.sim.source") == "design"
        assert page.evaluate("window.__app.sim.hello") is None
        assert page.locator("#sliders .slider").count() == 0
        assert page.locator("#fold-table tbody tr").count() == 0
        assert page.inner_text("#sim-readout") == ""  # no time / strain of the old run
        assert page.evaluate("window.__app.view3d.objects()") == 0
        assert not page.evaluate("window.__app.view3d.ground()")
        assert len(page.evaluate("window.__app.sheetPositions()")) == 3 * len(mesh["coords"])
        assert page.inner_text("#sim-status").startswith("idle")

    assert_plain()
    page.reload()
    ready(page)
    settle(page)
    time.sleep(0.5)  # a stale hello or frame would arrive on the new WebSocket by now
    assert_plain()
    img, path = shot(page, "#view3d", "after-open-reload")
    # the grey sphere (0x7f8c8d) and the ground (0xb9c4cf) are gone
    grey = np.abs(img - np.array([0x7F, 0x8C, 0x8D]) / 255).max(axis=2) < 0.05
    assert grey.mean() < 0.001, (grey.mean(), path)
    # the next run has no ground either
    run_until(page, "true")
    assert page.evaluate("window.__app.sim.hello.ground") is None
    assert not page.evaluate("window.__app.view3d.ground()")
    page.click("#btn-stop")
    settle(page)
    # New after a run, then a reload: an empty design
    open_file(page, "ball.scene.json")
    run_until(page, "true")
    page.click("#btn-stop")
    settle(page)
    page.click("#btn-clear")
    settle(page)
    page.reload()
    ready(page)
    settle(page)
    time.sleep(0.5)
    assert page.evaluate("window.__app.state.vertices.length") == 0
    assert page.evaluate("window.__app.sheetPositions()") is None
    assert page.evaluate("window.__app.view3d.objects()") == 0
    assert page.locator("#sliders .slider").count() == 0
    # reloading during a run: the running state and the real control values
    open_file(page, "ball.scene.json")
    run_until(page, "window.__app.sim.frame.time > 0.7")
    page.reload()
    ready(page)
    assert session.sim.status()["state"] == "running"
    page.wait_for_function("document.querySelector('#sim-status').textContent"
                           ".startsWith('running')", timeout=15_000)
    page.wait_for_function("document.querySelectorAll('#sliders .slider').length === 1")
    value = float(page.locator("#sliders input[type=range]").input_value())
    server_value = session.sim.status()["ctrl"]["lift"]
    assert server_value == pytest.approx(0.5, abs=1e-9)  # the ramp has ended at 0.5
    assert value == pytest.approx(server_value, abs=0.002)  # a slider step is 1/500
    assert page.evaluate("window.__app.view3d.objects()") == 1
    shot(page, "body", "reload-running")
    page.click("#btn-stop")
    settle(page)
    assert not offsite and not errors, (offsite, errors)
