"""Issue 14 item 9 in the browser: signal editing, duration and timestep, the live RTF.

The seed paper's Fig. 1 scene (four position actuators with sine signals): edit one sine's
amplitude and frequency and make another a ramp, set the run's duration and timestep, save
the scene and read the file back; Run and watch the real-time factor readout update, and the
run pause at the duration.  A wrong value gets the scene loader's message naming the key.
"""

from __future__ import annotations

import json

import pytest
from test_browser import (  # noqa: F401 - the shared server and browser fixtures
    browser,
    browser_page,
    screenshot_pixels,
    server,
    settle,
    wait_until,
)

pytestmark = pytest.mark.browser


def test_signal_editing_duration_and_rtf(server, browser_page):  # noqa: F811
    from origami.sim.scene import load_scene

    session, _ = server
    page, offsite, errors = browser_page
    page.click("#btn-stop")
    with session.lock:
        session.design.load_scene(load_scene("origami/data/main_scene.json"))
    page.evaluate("window.__app.refresh()")
    settle(page)
    acts = page.evaluate("window.__app.state.actuators")
    assert page.locator("#signals-panel .signal").count() == len(acts) == 4
    # the editor's types and fields are the scene schema's (GET /api/signals)
    opts = page.eval_on_selector(f"#sig-{acts[0]['id']}-type",
                                 "(s) => Array.from(s.options).map((o) => o.value)")
    assert sorted(opts) == ["constant", "piecewise", "ramp", "sine"]
    a0, a1 = acts[0], acts[1]
    assert page.input_value(f"#sig-{a0['id']}-amplitude") == str(a0["signal"]["amplitude"])
    # edit the first sine's amplitude and frequency
    rev = page.evaluate("window.__app.state.revision")
    page.fill(f"#sig-{a0['id']}-amplitude", "0.004")
    page.fill(f"#sig-{a0['id']}-frequency", "2")
    page.click(f"#sig-{a0['id']}-set")
    settle(page, rev + 1)
    sig = session.design.doc["actuators"][a0["id"]]["signal"]
    assert sig["type"] == "sine" and sig["amplitude"] == 0.004 and sig["frequency"] == 2.0
    # a ramp on the second actuator
    page.select_option(f"#sig-{a1['id']}-type", "ramp")
    page.fill(f"#sig-{a1['id']}-to", "0.005")
    page.fill(f"#sig-{a1['id']}-end", "0.2")
    page.click(f"#sig-{a1['id']}-set")
    settle(page, rev + 2)
    assert session.design.doc["actuators"][a1["id"]]["signal"] == {"type": "ramp", "to": 0.005,
                                                                   "end": 0.2}
    # a wrong value is refused with the scene's message naming the key
    page.fill(f"#sig-{a0['id']}-frequency", "-1")
    page.click(f"#sig-{a0['id']}-set")
    page.wait_for_function("window.__app.lastError && window.__app.lastError.includes('frequency')")
    assert session.design.doc["actuators"][a0["id"]]["signal"]["frequency"] == 2.0
    # duration and timestep of the run
    page.fill("#run-duration", "0.3")
    page.fill("#run-timestep", "0.001")
    rev = page.evaluate("window.__app.state.revision")
    page.click("#btn-run-settings")
    settle(page, rev + 1)
    assert session.design.doc["scene"]["sim"]["duration"] == 0.3
    assert session.design.doc["scene"]["sim"]["timestep"] == 0.001
    # the saved scene holds them
    page.fill("#file-path", "signals.scene.json")
    page.click("#btn-save")
    page.wait_for_function("document.querySelector('#message').textContent.includes('saved')")
    doc = json.loads((session.root / "signals.scene.json").read_text())
    by_name = {a["name"]: a for a in doc["actuators"]}
    s0 = by_name[a0["name"]]["signal"]
    assert (s0["type"], s0["amplitude"], s0["frequency"]) == ("sine", 0.004, 2.0)
    assert by_name[a1["name"]]["signal"]["type"] == "ramp"
    assert by_name[a1["name"]]["signal"]["to"] == 0.005
    assert doc["sim"]["duration"] == 0.3 and doc["sim"]["timestep"] == 0.001
    # Run: the real-time factor readout updates while it runs, and it pauses at 0.3 s
    page.click("#btn-run")
    page.wait_for_function("window.__app.run.rtfUpdates >= 2", timeout=60_000)
    first = page.inner_text("#rtf")
    assert "real-time factor" in first and "/ 0.3 s" in first
    page.wait_for_function(f"document.querySelector('#rtf').textContent !== {json.dumps(first)}",
                           timeout=30_000)
    assert page.evaluate("window.__app.run.rtf") > 0
    wait_until(lambda: session.sim.state == "paused", "the run did not pause at its duration",
               timeout=120)
    assert session.sim.sim.time == pytest.approx(0.3, abs=1.5e-3)
    assert session.sim.sim.timestep == 0.001
    screenshot_pixels(page, "#right", "signals-run")
    screenshot_pixels(page, "#panel", "signals-panel")
    page.click("#btn-stop")
    assert not errors, errors
    assert not offsite
