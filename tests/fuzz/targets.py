"""What the fuzz suite runs on each input: the package's public parsers.

Each target takes one input (JSON-compatible, or ``{"__bytes__": base64}`` for raw
bytes), calls the public function(s), and returns normally when the input was either
accepted with a result free of NaN (where NaN is not a documented "none" value) or
refused with the package's own :class:`~origami.errors.OrigamiError`.  Anything else
raises :class:`FuzzFailure` (or lets the unexpected exception through).
"""

from __future__ import annotations

import base64
import dataclasses
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from origami.errors import OrigamiError


class FuzzFailure(Exception):
    """An input was accepted but the result is wrong (NaN, bad indices...)."""


def decode(x):
    if isinstance(x, dict) and set(x) == {"__bytes__"}:
        return base64.b64decode(x["__bytes__"])
    return x


def encode(x):
    """Raw bytes (an input, or one request of a GUI input list) as ``{"__bytes__": b64}``."""
    if isinstance(x, bytes | bytearray):
        return {"__bytes__": base64.b64encode(bytes(x)).decode()}
    if isinstance(x, list) and any(isinstance(v, bytes | bytearray) for v in x):
        return [encode(v) if isinstance(v, bytes | bytearray) else v for v in x]
    return x


def _check_pattern(cp) -> None:
    v = np.asarray(cp.vertices_coords, dtype=float)
    if not np.isfinite(v).all():
        raise FuzzFailure("accepted a pattern with non-finite vertices_coords")
    e = np.asarray(cp.edges_vertices)
    if e.size and (e.min() < 0 or e.max() >= len(v)):
        raise FuzzFailure("accepted a pattern with out-of-range edges")
    for k, f in enumerate(cp.faces_vertices or ()):
        if any(i < 0 or i >= len(v) for i in f):
            raise FuzzFailure(f"accepted face {k} with out-of-range vertices")


def _no_nan(obj, path="", skip=()) -> None:
    """Raise FuzzFailure at the first NaN float inside dataclasses/dicts/lists/arrays."""
    if any(path.endswith(s) for s in skip):
        return
    if isinstance(obj, float):
        if math.isnan(obj):
            raise FuzzFailure(f"NaN at {path or '<root>'}")
    elif isinstance(obj, np.ndarray):
        if obj.dtype.kind == "f" and np.isnan(obj).any():
            raise FuzzFailure(f"NaN in array at {path}")
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            _no_nan(getattr(obj, f.name), f"{path}.{f.name}", skip)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            _no_nan(v, f"{path}.{k}", skip)
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj[:10000]):
            _no_nan(v, f"{path}[{i}]", skip)


def strict_json(text: str):
    def refuse(name):
        raise FuzzFailure(f"bare {name} in a JSON response")

    return json.loads(text, parse_constant=refuse)


# ------------------------------------------------------------------------------ targets
def run_fold(doc) -> None:
    from origami.pattern.fold_io import fold_to_pattern

    doc = decode(doc)
    try:
        if isinstance(doc, bytes):
            with tempfile.TemporaryDirectory() as tmp:
                p = Path(tmp) / "x.fold"
                p.write_bytes(doc)
                from origami.pattern.fold_io import read_fold

                cp = read_fold(p)
        else:
            cp = fold_to_pattern(doc)
    except OrigamiError:
        return
    _check_pattern(cp)


def run_svg(text) -> None:
    from origami.pattern.svg_io import svg_to_pattern

    text = decode(text)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            cp = svg_to_pattern(text.encode() if isinstance(text, str) else text)
        except OrigamiError:
            return
    _check_pattern(cp)


# pattern fold angles are NaN for "none" (boundary, cut edges): documented, not a defect
_SCENE_NAN_OK = (".edges_foldAngle",)


def run_scene(doc) -> None:
    from origami.sim.scene import load_scene

    doc = decode(doc)
    try:
        if isinstance(doc, bytes):
            with tempfile.TemporaryDirectory() as tmp:
                for suffix in (".json", ".toml"):
                    p = Path(tmp) / f"s{suffix}"
                    p.write_bytes(doc)
                    try:
                        sc = load_scene(p)
                    except OrigamiError:
                        continue
                    _no_nan(sc, "scene", _SCENE_NAN_OK)
            return
        if not isinstance(doc, dict):
            doc = {"version": 1, "pattern": doc}
        sc = load_scene(doc, base_dir=os.devnull)
    except OrigamiError:
        return
    _no_nan(sc, "scene", _SCENE_NAN_OK)
    _check_pattern(sc.pattern)


def run_study(doc) -> None:
    from origami.studies.spec import load_study

    doc = decode(doc)
    try:
        if isinstance(doc, bytes):
            with tempfile.TemporaryDirectory() as tmp:
                p = Path(tmp) / "s.json"
                p.write_bytes(doc)
                st = load_study(p)
        else:
            st = load_study(doc)
        runs = st.runs()
    except OrigamiError:
        return
    for r in runs[:1000]:
        _no_nan(r.settings, "run.settings")


_GUI: dict = {}


def _gui_client():
    if "client" not in _GUI:
        from starlette.testclient import TestClient

        from origami.gui.server import GuiSession, create_app

        tmp = tempfile.mkdtemp(prefix="fuzz_gui_")
        session = GuiSession(tmp)
        client = TestClient(create_app(session), base_url="http://127.0.0.1")
        _GUI.update(client=client, session=session)
    return _GUI["client"], _GUI["session"]


_PROLOGUE = [{"op": "add_vertex", "x": 0, "y": 0}, {"op": "add_vertex", "x": 1, "y": 0},
             {"op": "add_vertex", "x": 1, "y": 1}, {"op": "add_vertex", "x": 0, "y": 1}]


def run_gui(requests) -> None:
    """Post each request to ``/api/edit`` (raw bytes as they are), then read the state:
    every answer must be 200 or a 4xx with a JSON error (never 500), strict JSON."""
    from origami.gui.state import Design

    client, session = _gui_client()
    session.design = Design()
    for req in [*_PROLOGUE, *requests]:
        req = decode(req)
        try:
            body = req if isinstance(req, bytes) else json.dumps(req).encode()
        except (ValueError, TypeError, RecursionError):
            continue  # (not expressible as JSON text by this client)
        r = client.post("/api/edit", content=body, headers={"content-type": "application/json"})
        if r.status_code >= 500:
            raise FuzzFailure(f"/api/edit answered {r.status_code}: {r.text[:200]}")
        doc = strict_json(r.text)
        if r.status_code != 200 and "error" not in doc:
            raise FuzzFailure(f"/api/edit answered {r.status_code} without an error: {doc}")
    r = client.get("/api/state")
    if r.status_code != 200:
        raise FuzzFailure(f"/api/state answered {r.status_code}: {r.text[:200]}")
    strict_json(r.text)


TARGETS = {"fold": run_fold, "svg": run_svg, "scene": run_scene, "study": run_study,
           "gui": run_gui}
