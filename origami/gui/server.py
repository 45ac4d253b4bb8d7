"""The GUI's local web server: a JSON API over the design and a WebSocket for simulation.

Built on Starlette (served by uvicorn, see :mod:`origami.gui.cli`).  The page
(``static/``) only draws and sends edits; everything else happens here through
:class:`origami.gui.session.GuiSession` (the design, files, derived data and the
simulation).

HTTP API (JSON bodies, at most :data:`MAX_BODY` bytes; errors are ``{"error": message}``
with status 400, 403, 404, 409 or 413)

=====================  =====================================================================
``GET  /api/state``    the design, its triangulation, 3D preview, warnings and sim status
``POST /api/edit``     ``{"op": ..., ...}``: one edit (:meth:`Design.apply`); returns
                       ``{"result", "state"}``; with ``?since=R`` (the page has revision R)
                       ``{"result", "delta"}`` (:func:`origami.gui.delta.state_delta`)
``GET  /api/dof``      live DOF readout of the sheet (:func:`origami.kinematics.counting.
                       dof_report`)
``GET  /api/files``    pattern and scene files in the folder the server started in
``POST /api/open``     ``{"path"}``: open a FOLD/SVG pattern or a scene (JSON/TOML)
``POST /api/save``     ``{"path", "kind"?, "overwrite"?}``: save pattern (FOLD/SVG), scene
                       (``.scene.json`` or ``.toml``) or MJCF (``.xml``)
``GET  /api/mjcf``     the MJCF of the current design (text)
``POST /api/sim``      ``{"action": "start"|"pause"|"resume"|"reset"|"stop"}``
``POST /api/ctrl``     ``{"name", "value"}``: hold an actuator's control while it runs
                       (manual); ``{"name", "follow_signal": true}``: back to its signal
=====================  =====================================================================

WebSocket ``/ws``: JSON text messages ``{"type": "sim", ...}`` describe the running model
(vertex ids in frame order, fold edges, actuators); binary frames (little endian) carry the
motion, see :func:`encode_frame`.

Only requests whose ``Host`` (and ``Origin``, when sent) is this machine are served, so
other web pages cannot drive the server; file access is confined to the start folder.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from origami.gui.derived import compute_derived, compute_dof
from origami.gui.files import HttpError, PathError, file_kind, scene_text
from origami.gui.http import MAX_BODY, error_response, json_body
from origami.gui.session import GuiSession
from origami.gui.simulation import FRAME_MAGIC, decode_frame, encode_frame
from origami.gui.state import DesignError
from origami.gui.view_routes import get_fields, post_open_scaled, post_upload  # guiview

if TYPE_CHECKING:  # starlette is the gui extra: imported when the app is created
    from starlette.applications import Starlette
    from starlette.requests import Request
    from starlette.responses import Response
    from starlette.websockets import WebSocket

__all__ = [
    "FRAME_MAGIC",
    "MAX_BODY",
    "GuiSession",
    "HttpError",
    "PathError",
    "compute_derived",
    "compute_dof",
    "create_app",
    "decode_frame",
    "encode_frame",
    "file_kind",
    "scene_text",
]

STATIC_DIR = Path(__file__).resolve().parent / "static"
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")


# --------------------------------------------------------------------------------------
# HTTP
# --------------------------------------------------------------------------------------
def page_schema() -> dict[str, Any]:
    """What the page builds its scene fields from: the scene schema, not a copy of it.

    ``material``: the scene's material fields with their defaults (from
    :class:`origami.sim.scene.MaterialSpec`); ``gain_keys``: the gain field of each actuator
    type; ``json_schema``: :func:`origami.sim.scene.scene_json_schema` when the scene module
    provides it (None otherwise).

    Examples
    --------
    >>> s = page_schema()
    >>> [f["key"] for f in s["material"]][:2], s["gain_keys"]["velocity"]
    (['young', 'poisson'], 'kv')
    """
    import dataclasses

    from origami.gui.ops_model import GAIN_DEFAULTS
    from origami.sim import scene as scene_module

    material = [{"key": f.name, "default": f.default}
                for f in dataclasses.fields(scene_module.MaterialSpec)]
    make = getattr(scene_module, "scene_json_schema", None)  # integration point (schema)
    return {"material": material,
            "gain_keys": {t: k for t, (k, _) in GAIN_DEFAULTS.items()},
            "json_schema": make() if callable(make) else None}


def _host_allowed(host: str | None, allowed: tuple[str, ...]) -> bool:
    if not host:
        return False
    h = host.strip().lower()
    if h.startswith("["):
        h = h[: h.find("]") + 1]
    elif h.count(":") == 1:
        h = h.split(":")[0]
    return h in allowed


class LocalOnly:
    """ASGI middleware: only this machine, and only this page, may use the server.

    Every request (the page, ``/static``, the API, the WebSocket) must name this machine in
    ``Host`` (a DNS-rebinding page names another host); API and WebSocket requests that
    carry an ``Origin`` must come from this very server (same scheme, host and port):
    ``Origin: null`` (a sandboxed frame, a file) and other local ports are refused.
    """

    def __init__(self, app, allowed_hosts: tuple[str, ...] = LOCAL_HOSTS):
        self.app = app
        self.allowed_hosts = allowed_hosts

    def refusal(self, scope) -> str | None:
        """Why the request is refused, or None."""
        headers = {k.decode("latin-1").lower(): v.decode("latin-1")
                   for k, v in scope.get("headers", ())}
        host = headers.get("host")
        if not _host_allowed(host, self.allowed_hosts):
            return "this server only answers requests to this machine (127.0.0.1)"
        origin = headers.get("origin")
        path = scope.get("path", "")
        if origin is not None and (path.startswith("/api/") or scope["type"] == "websocket"):
            same = {f"http://{host.strip().lower()}", f"ws://{host.strip().lower()}"}
            if origin.strip().lower() not in same:
                return f"cross-origin request from {origin} refused"
        return None

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] in ("http", "websocket"):
            why = self.refusal(scope)
            if why is not None:
                if scope["type"] == "websocket":
                    await send({"type": "websocket.close", "code": 1008, "reason": why})
                    return
                from starlette.responses import JSONResponse

                await JSONResponse({"error": why}, status_code=403)(scope, receive, send)
                return
        await self.app(scope, receive, send)


def create_app(session: GuiSession, *, allowed_hosts: tuple[str, ...] = LOCAL_HOSTS) -> Starlette:
    """The Starlette application serving the page, the API and the WebSocket.

    Parameters
    ----------
    session : GuiSession
    allowed_hosts : tuple of str
        Host names accepted in ``Host`` and ``Origin`` headers (this machine by default).

    Examples
    --------
    >>> import tempfile
    >>> app = create_app(GuiSession(tempfile.mkdtemp()))
    >>> sorted(r.path for r in app.routes if r.path.startswith("/api/"))[:4]
    ['/api/ctrl', '/api/dof', '/api/edit', '/api/files']
    """
    from starlette.applications import Starlette
    from starlette.responses import FileResponse, JSONResponse, PlainTextResponse
    from starlette.routing import Mount, Route, WebSocketRoute
    from starlette.staticfiles import StaticFiles
    from starlette.websockets import WebSocketDisconnect

    def guarded(handler):
        async def endpoint(request: Request) -> Response:
            try:
                return await handler(request)
            except Exception as exc:  # noqa: BLE001 - turned into an error response
                return error_response(exc)

        return endpoint

    async def index(request: Request) -> Response:
        return FileResponse(STATIC_DIR / "index.html", headers={"Cache-Control": "no-store"})

    async def vendor_version(request: Request) -> Response:
        return PlainTextResponse((STATIC_DIR / "vendor" / "three" / "VERSION").read_text())

    async def get_state(request: Request) -> Response:
        return JSONResponse(await asyncio.to_thread(session.state))

    async def post_edit(request: Request) -> Response:
        body = await json_body(request)
        # ?since=R: the page has the state at revision R and takes a delta (a few records
        # instead of ~200 KB on a 441-vertex sheet); without it the whole state
        since = request.query_params.get("since")
        try:
            since = int(since) if since is not None else None
        except ValueError:
            raise HttpError(400, f"'since' must be a revision number, got {since!r}") from None

        def run():
            with session.lock:
                result = session.design.apply(body)
                if body.get("op") == "clear":  # New: the old run is not this design's
                    session.sim.stop(forget=True)
                return {"result": result, **session.state_reply(since)}

        try:
            return JSONResponse(await asyncio.to_thread(run))
        except DesignError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)

    async def get_schema(request: Request) -> Response:
        return JSONResponse(page_schema())

    async def get_dof(request: Request) -> Response:
        return JSONResponse(await asyncio.to_thread(session.dof))

    async def get_files(request: Request) -> Response:
        files = await asyncio.to_thread(session.list_files)
        return JSONResponse({"root": str(session.root), "files": files})

    async def post_open(request: Request) -> Response:
        body = await json_body(request)
        result = await asyncio.to_thread(session.open, body.get("path"))
        return JSONResponse({"result": result, "state": await asyncio.to_thread(session.state)})

    async def post_save(request: Request) -> Response:
        body = await json_body(request)
        kind = body.get("kind")
        if kind is not None and kind not in ("pattern", "scene", "mjcf"):
            raise HttpError(400, f"'kind' must be pattern, scene or mjcf, got {kind!r}")
        overwrite = body.get("overwrite", False)
        if not isinstance(overwrite, bool):
            raise HttpError(400, "'overwrite' must be true or false")
        result = await asyncio.to_thread(session.save, body.get("path"), kind, overwrite)
        return JSONResponse({"result": result})

    async def get_mjcf(request: Request) -> Response:
        xml = await asyncio.to_thread(session.mjcf)
        return PlainTextResponse(xml, media_type="application/xml")

    async def get_scene(request: Request) -> Response:
        def run():
            doc = session.design.to_scene_dict()
            session.check_scene(doc)
            return doc

        return JSONResponse(await asyncio.to_thread(run))

    async def post_sim(request: Request) -> Response:
        body = await json_body(request)
        action = body.get("action")
        actions = ("start", "pause", "resume", "reset", "stop")
        if action not in actions:
            raise HttpError(400, f"'action' must be one of {', '.join(actions)}, got {action!r}")
        if action == "start":
            await session.sim.start(body)
        elif action == "pause":
            session.sim.pause()
        elif action == "resume":
            session.sim.resume()
        elif action == "reset":
            await asyncio.to_thread(session.sim.reset)
        else:
            session.sim.stop()
        return JSONResponse({"sim": session.sim.status()})

    async def post_ctrl(request: Request) -> Response:
        body = await json_body(request)
        name = body.get("name")
        value = body.get("value")
        if body.get("follow_signal") is True and isinstance(name, str) and value is None:
            applied = await asyncio.to_thread(session.sim.follow_signal, name)
            return JSONResponse({"name": name, "value": applied, "mode": "signal",
                                 "version": session.sim.ctrl_version(name)})
        if not isinstance(name, str) or isinstance(value, bool) or not isinstance(
                value, int | float) or not math.isfinite(value):
            raise HttpError(400, "send {'name': actuator name, 'value': finite number} or "
                            "{'name': actuator name, 'follow_signal': true}")
        # in a thread: the stepping thread holds the simulation's lock for a chunk of steps
        applied = await asyncio.to_thread(session.sim.set_ctrl, name, float(value))
        return JSONResponse({"name": name, "value": applied, "mode": "manual",
                             "version": session.sim.ctrl_version(name)})

    async def ws_endpoint(ws: WebSocket) -> None:
        await ws.accept()
        queue = session.sim.subscribe()
        recv: asyncio.Future | None = None
        try:
            hello = session.sim.describe()
            if hello is not None:
                await ws.send_text(json.dumps(hello))
            recv = asyncio.ensure_future(ws.receive())
            while True:
                get = asyncio.ensure_future(queue.get())
                done, _ = await asyncio.wait({recv, get}, return_when=asyncio.FIRST_COMPLETED)
                if recv in done:
                    get.cancel()
                    msg = recv.result()
                    if msg["type"] == "websocket.disconnect":
                        break
                    recv = asyncio.ensure_future(ws.receive())
                    continue
                item = get.result()
                if isinstance(item, bytes):
                    await ws.send_bytes(item)
                else:
                    await ws.send_text(json.dumps(item))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            session.sim.unsubscribe(queue)
            session.sim.orphaned()
            if recv is not None and not recv.done():
                recv.cancel()

    routes = [
        Route("/", guarded(index)),
        Route("/api/vendor", guarded(vendor_version)),
        Route("/api/state", guarded(get_state)),
        Route("/api/edit", guarded(post_edit), methods=["POST"]),
        Route("/api/dof", guarded(get_dof)),
        Route("/api/schema", guarded(get_schema)),
        Route("/api/files", guarded(get_files)),
        Route("/api/open", guarded(post_open), methods=["POST"]),
        Route("/api/save", guarded(post_save), methods=["POST"]),
        Route("/api/mjcf", guarded(get_mjcf)),
        Route("/api/scene", guarded(get_scene)),
        Route("/api/sim", guarded(post_sim), methods=["POST"]),
        Route("/api/ctrl", guarded(post_ctrl), methods=["POST"]),
        # guiview (issue 14 items 10, 11): colour-map fields, uploads, SVG units
        Route("/api/run_fields", guarded(get_fields)),
        Route("/api/upload", guarded(post_upload), methods=["POST"]),
        Route("/api/open_scaled", guarded(post_open_scaled), methods=["POST"]),
        WebSocketRoute("/ws", ws_endpoint),
        Mount("/static", StaticFiles(directory=STATIC_DIR), name="static"),
    ]
    # guifold: fold-percent slider (rigid path) and signal schema routes
    from origami.gui.run_routes import run_routes

    routes[-1:-1] = run_routes(session)
    @contextlib.asynccontextmanager
    async def lifespan(app):
        session.start_dof_worker()
        yield
        session.close()

    from starlette.middleware import Middleware

    app = Starlette(routes=routes, lifespan=lifespan,
                    middleware=[Middleware(LocalOnly, allowed_hosts=allowed_hosts)])
    app.state.session = session
    return app
