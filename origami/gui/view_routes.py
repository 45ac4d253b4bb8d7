"""HTTP endpoints of the GUI's view and file features (registered by :mod:`origami.gui.server`).

=============================  ==============================================================
``GET  /api/run_fields``       colour-map fields and energies of the run on screen
                               (:func:`origami.gui.view_fields.run_fields`)
``POST /api/upload``           raw file bytes, ``?name=<file name>&open=1``: copy a file into
                               the start folder and open it
                               (:func:`origami.gui.uploads.save_upload`)
``POST /api/open_scaled``      ``{"path", "unit" | "width", "revision"?}``: open a pattern
                               with its coordinates scaled
                               (:func:`origami.gui.uploads.open_scaled`)
=============================  ==============================================================

Each handler takes the Starlette request; the session is ``request.app.state.session``.
Errors are raised (:class:`origami.gui.files.HttpError`, PathError, OrigamiError) and turned
into ``{"error": message}`` responses by the server's guard.
"""

from __future__ import annotations

import asyncio
import json
from typing import Any

from origami.gui import files
from origami.gui.files import HttpError
from origami.gui.http import read_body

__all__ = ["get_fields", "post_open_scaled", "post_upload", "read_upload"]


async def read_upload(request: Any, limit: int | None = None, name: str | None = None) -> bytes:
    """The raw body of an upload, refused (413) past ``limit`` bytes (default
    :data:`origami.gui.files.MAX_FILE`) before it is read whole."""
    limit = files.MAX_FILE if limit is None else limit
    name = name or request.query_params.get("name") or "the file"
    too_big = (f"{name} is larger than {limit} bytes ({limit / 2**20:.3g} MB), the "
               "largest file the GUI takes")
    return await read_body(request, limit, too_big=too_big, declared_too_big=lambda n:
                           too_big.replace("larger than", f"{n} bytes, larger than"))


async def get_fields(request: Any) -> Any:
    """``GET /api/run_fields``."""
    from starlette.responses import JSONResponse

    from origami.gui.view_fields import run_fields

    session = request.app.state.session
    return JSONResponse(await asyncio.to_thread(run_fields, session))


async def post_upload(request: Any) -> Any:
    """``POST /api/upload?name=...&open=1`` with the file as the body."""
    from starlette.responses import JSONResponse

    from origami.gui.uploads import save_upload, upload_name

    session = request.app.state.session
    name = upload_name(request.query_params.get("name"))  # refused before the body is read
    open_it = request.query_params.get("open", "1") not in ("0", "false", "no")
    data = await read_upload(request)
    result = await asyncio.to_thread(save_upload, session, name, data, open_it=open_it)
    return JSONResponse({"result": result, "state": await asyncio.to_thread(session.state)})


async def post_open_scaled(request: Any) -> Any:
    """``POST /api/open_scaled`` ``{"path", "unit" | "width", "revision"?}``."""
    from starlette.responses import JSONResponse

    from origami.gui.uploads import open_scaled

    session = request.app.state.session
    if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
        raise HttpError(415, "send the request body as application/json")
    raw = await read_upload(request, limit=4096, name="the request body")
    try:
        body = json.loads(raw or b"null")
    except ValueError as exc:
        raise HttpError(400, f"request body is not valid JSON: {exc}") from None
    if not isinstance(body, dict):
        raise HttpError(400, "request body must be a JSON object")
    revision = body.get("revision")
    if revision is not None and (isinstance(revision, bool) or not isinstance(revision, int)):
        raise HttpError(400, f"'revision' must be an integer, got {revision!r}")
    result = await asyncio.to_thread(open_scaled, session, body.get("path"),
                                     unit=body.get("unit"), width=body.get("width"),
                                     revision=revision)
    return JSONResponse({"result": result, "state": await asyncio.to_thread(session.state)})
