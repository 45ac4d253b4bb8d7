"""HTTP helpers shared by the GUI's routes: the bounded request body (raw or JSON) and the JSON
error answer of a user-facing error.

Examples
--------
>>> MAX_BODY
262144
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from origami.errors import OrigamiError
from origami.gui.files import HttpError, PathError

if TYPE_CHECKING:  # starlette is the gui extra
    from starlette.requests import Request
    from starlette.responses import JSONResponse

__all__ = ["MAX_BODY", "error_response", "json_body", "read_body"]

#: Largest request body accepted (bytes).
MAX_BODY = 256 * 1024


async def read_body(request: Request, limit: int, *, too_big: str,
                    declared_too_big: Callable[[int], str] | None = None) -> bytes:
    """The raw request body, refused (413) past ``limit`` bytes: by its declared
    Content-Length before reading (message ``declared_too_big(n)``, else ``too_big``) and
    while it streams (``too_big``); 400 for a malformed Content-Length."""
    length = request.headers.get("content-length")
    if length is not None:
        try:
            n = int(length)
        except ValueError:
            raise HttpError(400, "bad Content-Length") from None
        if n > limit:
            raise HttpError(413, declared_too_big(n) if declared_too_big else too_big)
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HttpError(413, too_big)
        chunks.append(chunk)
    return b"".join(chunks)


async def json_body(request: Request, limit: int = MAX_BODY) -> dict[str, Any]:
    """The request's JSON object body, at most ``limit`` bytes (:class:`HttpError` 415, 413
    or 400 otherwise)."""
    ctype = request.headers.get("content-type", "")
    if not ctype.split(";")[0].strip() == "application/json":
        raise HttpError(415, "send the request body as application/json")
    data = await read_body(
        request, limit, too_big=f"request body exceeds the limit of {limit} bytes",
        declared_too_big=lambda n: f"request body of {n} bytes exceeds the limit of {limit}")
    try:
        body = json.loads(data or b"null")
    except ValueError as exc:
        raise HttpError(400, f"request body is not valid JSON: {exc}") from None
    if not isinstance(body, dict):
        raise HttpError(400, f"request body must be a JSON object, got {type(body).__name__}")
    return body


def error_response(exc: BaseException) -> JSONResponse:
    """The JSON error answer for a user-facing error (HTTP 400/403/404/4xx); anything else
    is re-raised."""
    from starlette.responses import JSONResponse

    if isinstance(exc, HttpError):
        return JSONResponse({"error": exc.message}, status_code=exc.status)
    if isinstance(exc, PathError):
        return JSONResponse({"error": str(exc)}, status_code=403)
    if isinstance(exc, FileNotFoundError):
        return JSONResponse({"error": f"no such file: {exc.filename}"}, status_code=404)
    if isinstance(exc, OrigamiError | OSError):
        return JSONResponse({"error": str(exc)}, status_code=400)
    raise exc
