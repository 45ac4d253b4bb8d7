"""End to end in Chromium (issue 14): the seed paper's Fig. 1 mechanism built through the page.

A new user's path, by clicks and typed values only: the grid, two typed corner vertices and
a fitted view, the boundary and the three folds drawn with the edge tool, the four faces
clicked, the start fold angles typed (-75, 12, -75 degrees: legs down, a shallow cradle),
slide joints on x at the four feet with position servos, a sphere on the top, the ground
under the feet; then run, save the scene, start a new design, open the scene again, and
export MJCF that MuJoCo loads.  The design the page made is compared with the package's own
Fig. 1 scene (``origami/data/main_scene.json``) and the 3D start shape with the typed fold
angles (dihedral angles of the face normals, an independent computation).
"""

from __future__ import annotations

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

XS = (0.0, 0.04, 0.09, 0.14, 0.18)
H = 0.08
FOLDS = {0.04: ("M", -75.0), 0.09: ("V", 12.0), 0.14: ("M", -75.0)}


def settle(page, timeout=60_000):
    """Wait until the page has no request in flight (generous: the CI machine is shared)."""
    page.wait_for_function("window.__app.pending === 0", timeout=timeout)


def _type_change(page, selector, value):
    page.fill(selector, str(value))
    page.dispatch_event(selector, "change")


def _dihedral(coords, quad_a, quad_b):
    """Angle (degrees) between the normals of two planar quads sharing an edge."""
    def normal(q):
        p = coords[list(q)]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        return n / np.linalg.norm(n)

    c = float(np.clip(normal(quad_a) @ normal(quad_b), -1.0, 1.0))
    return float(np.degrees(np.arccos(c)))


def test_build_run_save_reopen_and_export_fig1(server, browser_page):  # noqa: F811
    mujoco = pytest.importorskip("mujoco")
    from origami.documents import read_document
    from origami.sim.scene import builtin_scene_path, load_scene

    session, _ = server
    page, offsite, errors = browser_page
    page.set_default_timeout(60_000)
    # --- grid 1 cm; two typed corners and a fitted view (the sheet is 18 x 8 cm)
    _type_change(page, "#grid", 0.01)
    settle(page)
    for x, y in [(0.0, 0.0), (0.18, H)]:
        page.fill("#new-x", str(x))
        page.fill("#new-y", str(y))
        page.click("#btn-add-xy")
        settle(page)
    page.click("#btn-fit")
    # --- the boundary with the edge tool (clicks on the grid), then the three folds
    page.click("#tools button[data-tool=edge]")
    page.check("#kinds input[value=B]")
    ring = [(x, 0.0) for x in XS] + [(x, H) for x in reversed(XS)] + [(0.0, 0.0)]
    for x, y in ring:
        click_world(page, x, y)
        settle(page)
    page.keyboard.press("Escape")
    for x, (kind, _) in FOLDS.items():
        page.check(f"#kinds input[value={kind}]")
        click_world(page, x, 0.0)
        click_world(page, x, H)
        settle(page)
        page.keyboard.press("Escape")
    st = page.evaluate("window.__app.state")
    assert len(st["vertices"]) == 10 and len(st["edges"]) == 13, st["warnings"]
    assert sorted(e["kind"] for e in st["edges"]) == ["B"] * 10 + ["M", "M", "V"]
    # --- faces by clicking inside the four panels
    page.click("#tools button[data-tool=face]")
    for a, b in zip(XS, XS[1:], strict=False):
        click_world(page, 0.5 * (a + b), 0.5 * H)
        settle(page)
    assert page.evaluate("window.__app.state.faces.length") == 4
    # --- start fold angles typed in the edge inspector
    page.click("#tools button[data-tool=select]")
    vid = {(v["x"], v["y"]): v["id"] for v in page.evaluate("window.__app.state.vertices")}
    for x, (_, angle) in FOLDS.items():
        click_world(page, x, 0.5 * H)
        page.wait_for_function("window.__app.selection.edge !== null")
        _type_change(page, "#ins-angle", angle)
        page.click("#ins-set-angle")
        settle(page)
    mesh = page.evaluate("window.__app.state.derived.mesh")
    assert mesh["preview"] == "target fold angles", page.inner_text("#warnings")
    coords = np.array(mesh["coords"])[[mesh["vertex_ids"].index(vid[p]) for p in sorted(vid)]]
    key = {p: i for i, p in enumerate(sorted(vid))}
    quads = [[key[(a, 0.0)], key[(b, 0.0)], key[(b, H)], key[(a, H)]]
             for a, b in zip(XS, XS[1:], strict=False)]
    for k, (_, angle) in enumerate(FOLDS.values()):
        assert _dihedral(coords, quads[k], quads[k + 1]) == pytest.approx(abs(angle), abs=1e-3)
    # --- typed 3D start positions: the paper's table (top up, legs down; from the package's
    # Fig. 1 scene), one vertex at a time in the vertex inspector
    ref_doc = read_document(builtin_scene_path("main_scene"))
    ref_xy = ref_doc["pattern"]["fold"]["vertices_coords"]
    table = {tuple(map(float, ref_xy[int(i)])): p for i, p in ref_doc["shape"]["vertices"].items()}
    for (x, y), p in table.items():
        click_world(page, x, y)
        page.wait_for_function(f"window.__app.selection.vertices.includes({vid[(x, y)]})")
        for axis, value in zip("xyz", p, strict=True):
            page.fill(f"#ins-p{axis}", repr(value))
        page.click("#ins-setpos")
        settle(page)
    page.keyboard.press("Escape")
    mesh = page.evaluate("window.__app.state.derived.mesh")
    assert mesh["preview"] in ("start positions", "target fold angles"), mesh["preview"]
    coords = np.array(mesh["coords"])[[mesh["vertex_ids"].index(vid[p]) for p in sorted(vid)]]
    np.testing.assert_allclose(coords, [table[p] for p in sorted(vid)], atol=1e-9)
    for k, (_, angle) in enumerate(FOLDS.values()):  # the paper's positions fold as typed
        assert _dihedral(coords, quads[k], quads[k + 1]) == pytest.approx(abs(angle), abs=0.01)
    # --- slide joints on x and a position servo (kp 20) at each foot
    feet = [vid[(0.0, 0.0)], vid[(0.0, H)], vid[(0.18, 0.0)], vid[(0.18, H)]]
    for v in feet:
        x, y = next(p for p, i in vid.items() if i == v)
        click_world(page, x, y)
        page.wait_for_function(f"window.__app.selection.vertices.includes({v})")
        page.click("#ins-joint-x")
        settle(page)
        j = next(j["id"] for j in page.evaluate("window.__app.state.joints") if j["vertex"] == v)
        page.select_option(f"#act-type-{j}", "position")
        page.fill(f"#act-newgain-{j}", "20")
        page.click(f"button.add-actuator[data-joint='{j}']")
        settle(page)
    design = session.design.to_json()
    assert len(design["joints"]) == 4 and {j["axes"] for j in design["joints"]} == {"x"}
    assert [(a["type"], a["kp"]) for a in design["actuators"]] == [("position", 20.0)] * 4
    # --- a sphere (r 12 mm, 5 g) on the top panel left of the valley (it rolls into the
    # cradle); the ground 1.5 mm under the feet, as in the paper's scene
    click_world(page, 0.065, 0.5 * H)
    page.wait_for_function("window.__app.selection.face !== null")
    _type_change(page, "#ins-radius", 0.012)
    _type_change(page, "#ins-mass", 0.005)
    page.click("#ins-add-sphere")
    settle(page)
    z_min = float(np.min(np.array(page.evaluate("window.__app.state.derived.mesh.coords"))[:, 2]))
    page.check("#ground")
    settle(page)
    _type_change(page, "#ground-z", round(z_min - 0.0015, 6))
    settle(page)
    design = session.design.to_json()
    assert design["ground"]["enabled"] and design["ground"]["height"] < z_min
    assert [(o["shape"], o["size"], o["mass"]) for o in design["objects"]] == [
        ("sphere", [0.012], 0.005)]
    # --- the paper's folds (springs, k = 0.02 N m/rad, resting at the start shape) and its
    # face rigidity, in the Scene panel
    page.select_option("#fold-default-model", "spring")
    page.fill("#fold-default-stiffness", "0.02")
    page.fill("#fold-default-rest", "")
    page.click("#fold-default-set")
    settle(page)
    page.fill("#mat-face_rigidity", "1000")
    page.click("#btn-material")
    settle(page)
    scene = session.design.doc["scene"]
    assert scene["folds"] == {"default": {"model": "spring", "stiffness": 0.02,
                                          "rest_angle": "initial"}}
    assert scene["material"]["face_rigidity"] == 1000
    page.click("#btn-fit3d")
    page.wait_for_function("window.__app.renders > 0")
    screenshot_pixels(page, "body", "fig1-built")
    # --- run: frames arrive with the four servos and the sphere; nothing tears or sinks
    n0 = page.evaluate("window.__app.sim.framesReceived")
    page.click("#btn-run")
    page.wait_for_function(f"window.__app.sim.framesReceived > {n0 + 10}", timeout=60_000)
    hello = page.evaluate("window.__app.sim.hello")
    assert len(hello["actuators"]) == 4 and [o["shape"] for o in hello["objects"]] == ["sphere"]
    wait_until(lambda: session.sim.status()["time"] > 0.05, "the run did not advance", 60)
    frame = page.evaluate("window.__app.sim.frame")
    x = np.array(frame["positions"]).reshape(-1, 3)
    assert np.isfinite(x).all() and frame["strain"] < 0.05
    ground = design["ground"]["height"]
    assert x[:, 2].min() > ground - 0.002  # the feet stand on the ground
    assert frame["objects"][2] > ground + 0.012  # the sphere has not fallen through
    img, path = screenshot_pixels(page, "#view3d", "fig1-run")
    bg = np.array([0xE8, 0xEC, 0xF1]) / 255
    assert (np.abs(img - bg).max(axis=2) > 0.08).mean() > 0.02, f"blank 3D view, see {path}"
    page.click("#btn-stop")
    # --- save the scene, start anew, open it again: the same design
    page.fill("#file-path", "fig1.scene.json")
    page.click("#btn-save")
    settle(page)
    assert "saved fig1.scene.json" in page.inner_text("#message")
    page.click("#btn-clear")
    settle(page)
    assert page.evaluate("window.__app.state.vertices.length") == 0
    page.fill("#file-path", "fig1.scene.json")
    page.click("#btn-open")
    settle(page)
    again = session.design.to_json()

    def placed(d):  # the design by blueprint position (a reopened file renumbers vertices)
        xy = {v["id"]: (v["x"], v["y"]) for v in d["vertices"]}
        joint = {j["id"]: xy[j["vertex"]] for j in d["joints"]}
        return (sorted((xy[v["id"]], v["pos"]) for v in d["vertices"]),
                sorted((xy[e["a"]], xy[e["b"]], e["kind"], e["angle"]) for e in d["edges"]),
                sorted((joint[j["id"]], j["axes"]) for j in d["joints"]),
                sorted((joint[a["joint"]], a["type"], a["kp"]) for a in d["actuators"]),
                [(o["shape"], o["size"], o["mass"]) for o in d["objects"]],
                (d["ground"]["enabled"], d["ground"]["height"]))

    assert placed(again) == placed(design)
    assert page.evaluate("window.__app.state.revision") == session.design.revision
    # the page's scene is the paper's Fig. 1 mechanism (the package's own scene of it)
    mine = load_scene(str(session.root / "fig1.scene.json"))
    ref = load_scene(builtin_scene_path("main_scene"))
    cp, rp = mine.pattern, ref.pattern
    assert cp.num_vertices == rp.num_vertices and len(cp.edges_vertices) == len(rp.edges_vertices)
    assert sorted(cp.edges_assignment.tolist()) == sorted(rp.edges_assignment.tolist())
    assert sorted(cp.vertices_coords[:, :2].round(9).tolist()) == sorted(
        rp.vertices_coords[:, :2].round(9).tolist())
    assert [(a.kind, a.kp) for a in mine.actuators] == [(a.kind, a.kp) for a in ref.actuators]
    assert [(o.shape, tuple(o.size), o.mass) for o in mine.objects] == [
        (o.shape, tuple(o.size), o.mass) for o in ref.objects]
    assert mine.material.face_rigidity == ref.material.face_rigidity
    assert mine.ground.height == ref.ground.height
    # --- MJCF from the page, loaded by MuJoCo
    page.fill("#file-path", "fig1.xml")
    page.click("#btn-save")
    settle(page)
    model = mujoco.MjModel.from_xml_path(str(session.root / "fig1.xml"))
    assert model.nu == 4 and model.nflex >= 1
    assert mujoco.mjtGeom.mjGEOM_SPHERE in set(model.geom_type.tolist())
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 20)
    assert np.isfinite(data.qpos).all()
    assert not offsite, f"the page requested other machines: {offsite}"
    assert not errors, f"errors in the page: {errors}"
