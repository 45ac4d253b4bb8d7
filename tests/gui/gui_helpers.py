"""Helpers shared by the GUI tests (imported by name: tests/gui is on sys.path)."""

from __future__ import annotations

import os

BASE = "http://127.0.0.1:8765"


def ws_until(ws, pred, limit=600):
    """The first JSON text message on the test-client WebSocket ``ws`` that ``pred`` accepts
    (fails after ``limit`` messages)."""
    import json

    for _ in range(limit):
        m = ws.receive()
        if m.get("text"):
            msg = json.loads(m["text"])
            if pred(msg):
                return msg
    raise AssertionError("no such message")


def write_lift_scene(folder, name: str, *, to: float, end: float) -> None:
    """Write ``name``: a unit-square sheet, three corners pinned, the fourth lifted along z by
    a position servo ramping from 0 to ``to`` m until ``end`` s, no gravity."""
    import json
    from pathlib import Path

    from origami.sim.scene import _SQUARE_FOLD

    doc = {"version": 1, "pattern": {"fold": _SQUARE_FOLD}, "gravity": [0, 0, 0],
           "joints": [{"vertices": [0, 1, 2], "type": "pinned"},
                      {"vertex": 3, "type": "slide", "axes": "xyz"}],
           "actuators": [{"name": "lift", "joint": "v3_z", "type": "position", "kp": 100.0,
                          "signal": {"type": "ramp", "from": 0.0, "to": to, "end": end}}]}
    (Path(folder) / name).write_text(json.dumps(doc))


def edit(client, **request):
    """POST one edit; fail with the server's message when it is refused."""
    r = client.post("/api/edit", json=request)
    assert r.status_code == 200, r.text
    return r.json()


def draw_folded_square(client) -> list[int]:
    """A unit square with a valley diagonal and its two faces; return the vertex ids."""
    ids = [edit(client, op="add_vertex", x=x, y=y)["result"]["id"]
           for x, y in [(0, 0), (1, 0), (1, 1), (0, 1)]]
    for a, b in zip(ids, ids[1:] + ids[:1], strict=True):
        edit(client, op="add_edge", a=a, b=b, kind="B")
    edit(client, op="add_edge", a=ids[0], b=ids[2], kind="V")
    edit(client, op="define_face", x=0.7, y=0.3)
    edit(client, op="define_face", x=0.3, y=0.7)
    return ids


CHROMIUM = os.environ.get("ORIGAMI_CHROMIUM", "/usr/bin/chromium")
#: Headless Chromium with software WebGL (SwiftShader) and no network of its own.
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--use-gl=angle",
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free right now."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def serve_app(session):
    """Serve ``create_app(session)`` with uvicorn in a thread; a generator yielding its URL
    (use it from a fixture: ``yield from serve_app(session)``-style, see the browser tests)."""
    import threading
    import time

    import pytest

    uvicorn = pytest.importorskip("uvicorn", reason="the gui extra (uvicorn) is not installed")
    from origami.gui.server import create_app

    port = free_port()
    srv = uvicorn.Server(uvicorn.Config(create_app(session), host="127.0.0.1", port=port,
                                        log_level="warning", lifespan="on"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not srv.started:
        if time.monotonic() > deadline or not thread.is_alive():
            pytest.fail("the GUI server did not start")
        time.sleep(0.02)
    try:
        yield f"http://127.0.0.1:{port}/"
    finally:
        srv.should_exit = True
        thread.join(timeout=10)


def chromium_context(profile, viewport):
    """A headless Chromium context that may talk to this machine only; a generator yielding
    ``(context, offsite)``: ``offsite`` collects the refused off-machine URLs.  Open pages
    in it with :func:`open_page` (one per test keeps tests independent)."""
    import pytest

    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright is not installed (pip install playwright)")
    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium, or set "
                    "ORIGAMI_CHROMIUM)")
    with sync_api.sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(profile), executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
            viewport=viewport)
        offsite: list[str] = []

        def guard(route):
            u = route.request.url
            if u.startswith(("http://127.0.0.1:", "ws://127.0.0.1:")):
                route.continue_()
            else:
                offsite.append(u)
                route.abort()

        ctx.route("**/*", guard)
        try:
            yield ctx, offsite
        finally:
            ctx.close()


def open_page(ctx, url, page=None):
    """Open ``url`` in a page of ``ctx`` (a new one unless given) and wait until the app is
    ready; return ``(page, errors)``: the page's errors (console errors other than the 4xx
    answers of refused edits, which the page shows)."""
    page = page or ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" and
            "the server responded with a status of 4" not in m.text else None)
    page.goto(url)
    page.wait_for_function("window.__app && window.__app.ready", timeout=60_000)
    return page, errors


def chromium_page(url, profile, viewport):
    """A headless Chromium page on ``url`` that may talk to this machine only; a generator
    yielding ``(page, offsite, errors)``: the refused off-machine URLs and the page's errors
    (console errors other than the 4xx answers of refused edits, which the page shows)."""
    for ctx, offsite in chromium_context(profile, viewport):
        page, errors = open_page(ctx, url, ctx.pages[0] if ctx.pages else None)
        yield page, offsite, errors


def square_design(session, *, actuated: bool = False) -> list[int]:
    """Give ``session`` a unit square with a valley diagonal and its two faces (as drawn by
    hand in the first browser test); with ``actuated`` the corner (0, 1) gets slide joints
    x, y, z and a position servo ``kp`` 200 on z, and the other three corners are pinned.
    Returns the vertex ids (corners counter-clockwise from (0, 0))."""
    d = session.design
    with session.lock:
        session.sim.stop(forget=True)
        d.apply({"op": "clear"})
        ids = [d.apply({"op": "add_vertex", "x": x, "y": y})["id"]
               for x, y in [(0, 0), (1, 0), (1, 1), (0, 1)]]
        for a, b in zip(ids, ids[1:] + ids[:1], strict=True):
            d.apply({"op": "add_edge", "a": a, "b": b, "kind": "B"})
        d.apply({"op": "add_edge", "a": ids[0], "b": ids[2], "kind": "V"})
        d.apply({"op": "define_face", "x": 0.7, "y": 0.3})
        d.apply({"op": "define_face", "x": 0.3, "y": 0.7})
        if actuated:
            d.apply({"op": "pin", "ids": ids[:3]})
            for ax in "xyz":
                d.apply({"op": "add_joint", "vertices": [ids[3]], "axis": ax})
            jz = [j["id"] for j in d.to_json()["joints"] if j["axes"] == "z"][0]
            d.apply({"op": "add_actuator", "joint": jz, "kp": 200.0})
    return ids
