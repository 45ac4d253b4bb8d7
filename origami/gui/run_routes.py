"""HTTP routes of the fold slider and the run settings (registered by :mod:`origami.gui.server`).

=========================  =================================================================
``GET  /api/fold``         the rigid folding path of the sheet: ``{"state": "computing" |
                           "rigid" | "simulation", "message", "reached", ...}``; query
                           ``angle`` (M/V magnitude, degrees) and ``wait`` (seconds)
``GET  /api/fold/preview`` ``?percent=p``: ``{"state", "coords"}``, the sheet's vertices
                           (in the 3D mesh's order) at ``p`` % of the targets on the path
``POST /api/fold/set``     ``{"percent", "angle"?, "stiffness"?}``: the start shape of the
                           next Run at ``percent`` (rigid: closed fold angles; otherwise
                           springs resting at the percent, op ``fold_to_targets``)
``GET  /api/signals``      the signal types and their parameters, from the scene schema's
                           declaration (:data:`origami.sim.scene.signals.SIGNAL_PARAMS`)
=========================  =================================================================
"""

from __future__ import annotations

import asyncio
import math
from typing import Any

from origami.gui.files import HttpError
from origami.gui.folding import describe, preview_at, set_fold_percent
from origami.gui.http import error_response, json_body

__all__ = ["run_routes", "signal_schema"]


def signal_schema() -> dict[str, Any]:
    """The signal types and their keys, as the page builds its signal editor from them.

    Examples
    --------
    >>> s = signal_schema()
    >>> sorted(s["types"]), [p["key"] for p in s["types"]["sine"]][:2]
    (['constant', 'piecewise', 'ramp', 'sine'], ['amplitude', 'frequency'])
    >>> s["types"]["ramp"][1]["required"], s["types"]["sine"][1]["unit"]
    (True, 'Hz')
    """
    from origami.sim.scene.signals import SIGNAL_PARAMS

    out = {}
    for kind, params in SIGNAL_PARAMS.items():
        rows = []
        for key, m in params.items():
            rows.append({"key": key, "kind": m.kind, "label": m.label or key, "doc": m.doc,
                         "unit": m.unit, "required": bool(m.required),
                         "default": None if m.missing is _missing_marker() else m.missing,
                         "lo": m.lo, "hi": m.hi,
                         "choices": list(m.choices) if m.choices else None})
        out[kind] = rows
    return {"types": out}


def _missing_marker():
    from origami.sim.scene import fields

    return getattr(fields, "_NOTHING", None)


def _number(value: Any, name: str, lo: float, hi: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise HttpError(400, f"'{name}' must be a number in [{lo:g}, {hi:g}], got {value!r}") \
            from None
    if not math.isfinite(x) or not lo <= x <= hi:
        raise HttpError(400, f"'{name}' must be a number in [{lo:g}, {hi:g}], got {value!r}")
    return x


def run_routes(session) -> list:
    """Starlette routes of the fold slider and the signal schema for ``session``."""
    from starlette.responses import JSONResponse
    from starlette.routing import Route

    from origami.gui.folding import FoldPaths

    paths = FoldPaths(session)
    session.fold_paths = paths

    def guarded(handler):
        async def endpoint(request):
            try:
                return await handler(request)
            except Exception as exc:  # noqa: BLE001 - turned into an error response
                return error_response(exc)

        return endpoint

    def angle_of(q) -> float | None:
        a = q.get("angle")
        return None if a in (None, "") else _number(a, "angle", 0.0, 180.0)

    def status(result, inputs) -> dict:
        out = describe(result)
        if result is not None and result["method"] == "rigid":
            out["driven_edge"] = inputs[3][result["driven"]]
        out["revision"] = session.design.revision
        return out

    async def get_fold(request):
        q = request.query_params
        wait = _number(q.get("wait", 0), "wait", 0.0, 60.0)
        angle = angle_of(q)
        result, inputs = await asyncio.to_thread(paths.get, angle, wait=wait)
        return JSONResponse(status(result, inputs))

    async def get_preview(request):
        q = request.query_params
        pct = _number(q.get("percent"), "percent", 0.0, 100.0)
        result, inputs = await asyncio.to_thread(paths.get, angle_of(q))
        out = status(result, inputs)
        if result is not None and result["method"] == "rigid":
            out["coords"] = preview_at(result, pct).round(9).tolist()
            out["vertex_ids"] = inputs[2]
        out["percent"] = pct
        return JSONResponse(out)

    async def post_set(request):
        body = await json_body(request)
        pct = _number(body.get("percent"), "percent", 0.0, 100.0)
        angle = angle_of(body)
        result, inputs = await asyncio.to_thread(paths.get, angle, wait=60.0)
        if result is None:
            raise HttpError(409, "the rigid folding path is still being computed; try again")

        def run():
            with session.lock:
                if result["method"] == "rigid":
                    res = set_fold_percent(session.design, result, inputs[3], pct, inputs[2])
                    res["method"] = "rigid"
                else:
                    req = {"op": "fold_to_targets", "percent": pct}
                    if angle is not None:
                        req["angle"] = angle
                    if "stiffness" in body:
                        req["stiffness"] = body["stiffness"]
                    res = session.design.apply(req)
                    res["method"] = "simulation"
                return {"result": res, "fold": status(result, inputs), "state": session.state()}

        return JSONResponse(await asyncio.to_thread(run))

    async def get_signals(request):
        return JSONResponse(signal_schema())

    return [
        Route("/api/fold", guarded(get_fold)),
        Route("/api/fold/preview", guarded(get_preview)),
        Route("/api/fold/set", guarded(post_set), methods=["POST"]),
        Route("/api/signals", guarded(get_signals)),
    ]
