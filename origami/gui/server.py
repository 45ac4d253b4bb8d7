"""The GUI's local web server: a JSON API over the design and a WebSocket for simulation.

Built on Starlette (served by uvicorn, see :mod:`origami.gui.cli`).  The page
(``static/``) only draws and sends edits; everything else happens here through
:class:`origami.gui.state.Design` and the package's pattern, kinematics and simulation
functions.

HTTP API (JSON bodies, at most :data:`MAX_BODY` bytes; errors are ``{"error": message}``
with status 400, 403, 404, 409 or 413)

=====================  =====================================================================
``GET  /api/state``    the design, its triangulation, 3D preview, warnings and sim status
``POST /api/edit``     ``{"op": ..., ...}``: one edit (:meth:`Design.apply`); returns
                       ``{"result", "state"}``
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
import os
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from origami.atomic import atomic_write_text
from origami.errors import OrigamiError
from origami.gui.simulation import FRAME_MAGIC, SimRunner, decode_frame, encode_frame
from origami.gui.state import Design, DesignError

if TYPE_CHECKING:  # starlette is the gui extra: imported when the app is created
    from starlette.applications import Starlette
    from starlette.requests import Request
    from starlette.responses import JSONResponse, Response
    from starlette.websockets import WebSocket

__all__ = [
    "FRAME_MAGIC",
    "MAX_BODY",
    "GuiSession",
    "PathError",
    "compute_derived",
    "compute_dof",
    "create_app",
    "decode_frame",
    "encode_frame",
    "file_kind",
    "scene_text",
]

#: Largest request body accepted (bytes).
MAX_BODY = 256 * 1024
#: Largest file the page may open (bytes).
MAX_FILE = 64 * 1024 * 1024
STATIC_DIR = Path(__file__).resolve().parent / "static"
PATTERN_SUFFIXES = (".fold", ".svg", ".json")
SCENE_SUFFIXES = (".toml", ".scene.json")
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")


class PathError(OrigamiError, ValueError):
    """A file path is outside the start folder or of an unknown type."""


class HttpError(Exception):
    """An error answered with a status code and ``{"error": message}``."""

    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status = status
        self.message = message


# --------------------------------------------------------------------------------------
# the session: design + derived data + simulation
# --------------------------------------------------------------------------------------
class GuiSession:
    """Everything one running GUI holds: the design, the start folder and the simulation.

    Parameters
    ----------
    root : path-like
        The folder files may be opened from and saved to.
    design : Design, optional
        Start from this design (default empty).

    Examples
    --------
    >>> import tempfile
    >>> s = GuiSession(tempfile.mkdtemp())
    >>> s.resolve("a.fold").name
    'a.fold'
    >>> s.resolve("../a.fold")
    Traceback (most recent call last):
    ...
    origami.gui.server.PathError: '../a.fold' is outside the folder the GUI was started in
    """

    def __init__(self, root: str | os.PathLike, design: Design | None = None):
        self.root = Path(root).resolve()
        self.design = design or Design()
        self.lock = threading.RLock()
        self._derived: tuple[int, dict] | None = None
        self._dof: tuple[int, dict] | None = None
        self._dof_lock = threading.Lock()  # one count at a time (the cores are shared)
        #: How many DOF counts ran and how many requests were superseded by a newer design.
        self.dof_stats = {"computed": 0, "superseded": 0}
        self.sim = SimRunner(self)

    # ---------------------------------------------------------------- files
    def resolve(self, rel: Any, *, must_exist: bool = False) -> Path:
        """An absolute path inside :attr:`root` for a relative path from the page."""
        if not isinstance(rel, str) or not rel or len(rel) > 1024 or "\0" in rel:
            raise PathError(f"a path must be a non-empty string of at most 1024 characters, "
                            f"got {rel!r}")
        p = Path(rel)
        if p.is_absolute() or p.drive:
            raise PathError(f"{rel!r} must be relative to the folder the GUI was started in")
        full = (self.root / p).resolve()
        if full != self.root and self.root not in full.parents:
            raise PathError(f"{rel!r} is outside the folder the GUI was started in")
        if must_exist and not full.is_file():
            raise PathError(f"{rel!r}: no such file")
        return full

    def rel(self, path: Path) -> str:
        """``path`` relative to the root, with forward slashes."""
        return path.relative_to(self.root).as_posix()

    def list_files(self, *, limit: int = 2000, depth: int = 4) -> list[dict[str, Any]]:
        """Pattern and scene files under the root (hidden folders and virtualenvs skipped)."""
        out: list[dict[str, Any]] = []
        skip = {"node_modules", "__pycache__", ".venv", "venv", ".git"}
        for dirpath, dirnames, filenames in os.walk(self.root):
            d = Path(dirpath)
            level = len(d.relative_to(self.root).parts)
            dirnames[:] = sorted(n for n in dirnames if n not in skip and not n.startswith(".")
                                 and level < depth)
            for name in sorted(filenames):
                kind = file_kind(name)
                if kind is None:
                    continue
                p = d / name
                try:
                    size = p.stat().st_size
                except OSError:
                    continue
                out.append({"path": self.rel(p), "kind": kind, "size": size})
                if len(out) >= limit:
                    return out
        return out

    def open(self, rel: str) -> dict[str, Any]:
        """Open a pattern or scene file (inside the root) as the design."""
        path = self.resolve(rel, must_exist=True)
        if path.stat().st_size > MAX_FILE:
            raise PathError(f"{rel!r} is {path.stat().st_size} bytes; the GUI opens files up to "
                            f"{MAX_FILE} bytes")
        kind = file_kind(path.name)
        if kind is None:
            raise PathError(f"{rel!r}: unknown file type; open .fold, .svg, .json (FOLD or "
                            "scene) or .toml (scene)")
        if kind == "pattern" and path.suffix.lower() == ".json" and _looks_like_scene(path):
            kind = "scene"
        with self.lock:
            self.sim.stop()
            if kind == "scene":
                self.open_scene(path)
            else:
                from origami.pattern import io as pio

                self.design.load_pattern(pio.load(path), name=path.stem)
        return {"kind": kind, "path": self.rel(path), "notices": list(self.design.notices)}

    def open_scene(self, path: Path) -> None:
        """Load a scene file; its pattern file must also be inside the root."""
        from origami.sim.scene import load_scene

        doc = _read_scene_document(path)
        pat = doc.get("pattern")
        pfile = pat if isinstance(pat, str) else (pat.get("file") if isinstance(pat, dict)
                                                  else None)
        if isinstance(pfile, str):
            target = (path.parent / pfile).resolve()
            if self.root not in target.parents:
                raise PathError(f"{self.rel(path)}: its pattern file {pfile!r} is outside the "
                                "folder the GUI was started in")
        scene = load_scene(doc, base_dir=str(path.parent))
        name = scene.name if scene.name != "scene" else path.name.split(".")[0]
        self.design.load_scene(scene, name=name)

    def save(self, rel: str, kind: str | None = None, overwrite: bool = False) -> dict:
        """Save the design as a pattern, scene or MJCF file inside the root (atomically)."""
        path = self.resolve(rel)
        kind = kind or file_kind(path.name)
        if kind not in ("pattern", "scene", "mjcf"):
            raise PathError(f"{rel!r}: save as .fold or .svg (pattern), .scene.json or .toml "
                            "(scene) or .xml (MJCF)")
        if path.exists() and not overwrite:
            raise HttpError(409, f"{rel!r} exists; save again with overwrite to replace it")
        if not path.parent.is_dir():
            raise PathError(f"{rel!r}: folder {self.rel(path.parent)!r} does not exist")
        with self.lock:
            if kind == "pattern":
                from origami.pattern import io as pio

                if path.suffix.lower() not in PATTERN_SUFFIXES:
                    raise PathError(f"{rel!r}: a pattern is saved as .fold, .json or .svg")
                pio.save(self.design.pattern(), path)
            elif kind == "scene":
                if path.suffix.lower() not in (".json", ".toml"):
                    raise PathError(f"{rel!r}: a scene is saved as .scene.json or .toml")
                doc = self.design.to_scene_dict()
                self.check_scene(doc)
                atomic_write_text(path, scene_text(doc, toml=path.suffix.lower() == ".toml"))
            else:
                if path.suffix.lower() != ".xml":
                    raise PathError(f"{rel!r}: MJCF is saved as .xml")
                atomic_write_text(path, self.mjcf())
        return {"path": self.rel(path), "kind": kind, "bytes": path.stat().st_size}

    # ---------------------------------------------------------------- scene / model
    def check_scene(self, doc: dict) -> Any:
        """Validate a scene document with the scene loader; return the Scene."""
        from origami.sim.scene import load_scene

        return load_scene(doc, base_dir=str(self.root))

    def scene(self) -> Any:
        """The current design as a validated :class:`origami.sim.scene.Scene`."""
        return self.check_scene(self.design.to_scene_dict())

    def mjcf(self) -> str:
        """MJCF text of the current design (from the model builder's MjSpec)."""
        from origami.sim.build import build_model, mjcf_exact

        scene = self.scene()
        built = build_model(scene)
        notes = []
        if not mjcf_exact(built) and built.layout == "single":
            # as `origami mjcf`: the single flex's fold stiffnesses are set after compiling
            built = build_model(scene, layout="per_face")
            notes.append("fold stiffness of the single-flex layout is set after compiling and "
                         "cannot be written in MJCF; this is the equivalent per_face layout")
        if not mjcf_exact(built):
            notes.append("fold rest angles other than the start shape's cannot be written in "
                         "MJCF; the exported springs rest at the start shape")
        head = "".join(f"<!-- origami: {n} -->\n" for n in notes)
        return head + built.spec.to_xml()

    # ---------------------------------------------------------------- derived data
    def derived(self) -> dict[str, Any]:
        """Triangulation and 3D preview of the sheet, cached per design revision."""
        with self.lock:
            rev = self.design.revision
            if self._derived is not None and self._derived[0] == rev:
                return self._derived[1]
            # edits that leave the sheet's geometry alone (joints, pins, actuators, ground,
            # objects, settings) reuse the triangulation and start shape
            key = self.design.geometry_key()
            if self._derived is not None and self._derived[2] == key:
                out = self._derived[1]
            else:
                out = compute_derived(self.design)
            self._derived = (rev, out, key)
            return out

    def _dof_key(self) -> tuple:
        self.derived()
        return (self._derived[2], len(self.design.doc["actuators"]))

    def dof(self) -> dict[str, Any]:
        """The DOF readout of the sheet, cached per sheet geometry.

        Counts run one at a time, outside the design lock (edits are not held up).  A
        request that waited for a running count while the design changed again is
        superseded: it returns ``{"available": False, "superseded": True}`` at once instead
        of counting a design that is already gone (the page asks again for the new one).
        A count that is already running is not interrupted; its answer carries the
        revision it was asked at, and ``current`` says whether the design still has that
        geometry.
        """
        with self.lock:
            rev = self.design.revision
            key = self._dof_key()
            if self._dof is not None and self._dof[0] == key:
                return {**self._dof[1], "revision": rev, "current": True}
        with self._dof_lock:
            with self.lock:
                now = self._dof_key()
                if self._dof is not None and self._dof[0] == key:
                    return {**self._dof[1], "revision": rev, "current": now == key}
                if now != key:
                    self.dof_stats["superseded"] += 1
                    return {"available": False, "superseded": True, "revision": rev,
                            "current": False,
                            "message": "the design changed; counting the new design"}
                prepared = _dof_input(self.design, self.derived())
            out = prepared if isinstance(prepared, dict) else _dof_run(*prepared)
            self.dof_stats["computed"] += 1
            with self.lock:
                self._dof = (key, out)
                current = self._dof_key() == key
        return {**out, "revision": rev, "current": current}

    def state(self) -> dict[str, Any]:
        """Everything the page draws."""
        with self.lock:
            s = self.design.to_json()
            s["derived"] = self.derived()
            s["sim"] = self.sim.status()
            s["root"] = str(self.root)
            return s


def scene_text(doc: dict[str, Any], *, toml: bool = False) -> str:
    """A scene document as JSON text, or as TOML text (``toml=True``).

    TOML has no null: the inline pattern's ``edges_foldAngle`` (null for boundary and cut
    edges) is left out of a TOML scene, which loses nothing the scene uses (fold edges then
    read as 0 in the pattern; the start shape is ``shape.fold_angles``).

    Examples
    --------
    >>> import tomllib
    >>> doc = {"version": 1, "pattern": {"fold": {"edges_foldAngle": [None, 90.0]}}}
    >>> tomllib.loads(scene_text(doc, toml=True))
    {'version': 1, 'pattern': {'fold': {}}}
    >>> scene_text(doc).startswith('{')
    True
    """
    if not toml:
        return json.dumps(doc, indent=1) + "\n"
    from origami.gui.toml_writer import dumps_toml

    doc = dict(doc)
    pat = doc.get("pattern")
    if isinstance(pat, dict) and isinstance(pat.get("fold"), dict):
        fold = {k: v for k, v in pat["fold"].items() if k != "edges_foldAngle"}
        doc["pattern"] = {**pat, "fold": fold}
    return dumps_toml(doc)


def file_kind(name: str) -> str | None:
    """``"scene"``, ``"pattern"``, ``"mjcf"`` or None from a file name.

    Examples
    --------
    >>> [file_kind(n) for n in ("a.fold", "b.SVG", "c.scene.json", "d.toml", "e.xml", "f.py")]
    ['pattern', 'pattern', 'scene', 'scene', 'mjcf', None]
    """
    low = name.lower()
    if low.endswith(SCENE_SUFFIXES):
        return "scene"
    if low.endswith(PATTERN_SUFFIXES):
        return "pattern"
    if low.endswith(".xml"):
        return "mjcf"
    return None


def _looks_like_scene(path: Path) -> bool:
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(1 << 20)
        doc = json.loads(head)
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and "version" in doc and "pattern" in doc


def _read_scene_document(path: Path) -> dict:
    from origami.documents import read_document
    from origami.errors import SceneError

    return read_document(path, error=SceneError, label=path.name)


def compute_derived(design: Design) -> dict[str, Any]:
    """Triangulated sheet and its 3D start shape for the page.

    The triangulation and the start shape are the simulator's own
    (:func:`origami.sim.build.triangulate_sheet`, :func:`origami.sim.build.start_positions`:
    target fold angles solved into positions, then repositioned vertices), so the preview
    is what a run starts from.

    Returns
    -------
    dict
        ``{"mesh": None | {...}, "messages": [...]}``; the mesh holds ``vertex_ids`` (design
        ids, -1 for vertices the triangulation added), ``coords`` (3D start), ``triangles``,
        ``edges`` and ``kinds`` of the triangulated sheet, ``fold_edges`` (design ids of
        fold edges) and ``preview`` (what the coordinates show).

    Examples
    --------
    >>> from origami.pattern.model import CreasePattern
    >>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                          [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                          faces_vertices=[[0, 1, 2], [0, 2, 3]]))
    >>> _ = d.apply({"op": "set_edges", "ids": [4], "angle": 90})
    >>> mesh = compute_derived(d)["mesh"]
    >>> mesh["preview"], [round(abs(c), 6) for c in mesh["coords"][3]]
    ('target fold angles', [0.5, 0.5, 0.707107])
    """
    out: dict[str, Any] = {"mesh": None, "messages": []}
    if not design.doc["faces"]:
        return out
    try:
        sheet, vids, eids = design.sheet()
        from origami.sim.build import triangulate_sheet

        mesh = triangulate_sheet(sheet)
    except OrigamiError as exc:
        out["messages"].append(f"cannot triangulate the faces: {exc}")
        return out
    tcp = mesh.pattern
    nv = len(vids)
    xyz = np.array(tcp.vertices_coords, dtype=float)
    xyz[:nv] = design.start_positions(vids)
    preview = "start positions" if design.has_positions() else "flat"
    wants_angles = any(design.doc["edges"][e]["angle"] for e in eids)
    if wants_angles or design.has_positions():
        try:
            from origami.sim.build import start_positions
            from origami.sim.scene import load_scene

            x0 = start_positions(load_scene(design.to_scene_dict(sheet_only=True)))
            if len(x0) == tcp.num_vertices:
                xyz = x0
            else:
                xyz[:nv] = x0[:nv]
            preview = "target fold angles" if wants_angles else preview
        except OrigamiError as exc:
            out["messages"].append(f"start shape: {exc}")
    fold = np.asarray(mesh.fold_edges, dtype=np.int64)
    src = np.asarray(mesh.source_edge, dtype=np.int64)
    out["mesh"] = {
        "vertex_ids": vids + [-1] * (tcp.num_vertices - nv),
        "coords": np.round(xyz, 12).tolist(),
        "triangles": np.asarray(mesh.triangles).tolist(),
        "edges": tcp.edges_vertices.tolist(),
        "kinds": tcp.edges_assignment.tolist(),
        "fold_edges": [int(eids[k]) if k >= 0 else -1 for k in src[fold].tolist()],
        "preview": preview,
    }
    return out


def compute_dof(design: Design, derived: dict[str, Any]) -> dict[str, Any]:
    """Live DOF readout of the sheet in its 3D start shape.

    :func:`origami.kinematics.counting.dof_report` of the sheet (defined faces, start
    positions): infinitesimal isometries of the triangulated sheet with free folds, the
    nontrivial flexes (minus the six rigid motions), the counting theory's prediction, and
    the count with the original faces kept planar.  A degenerate start shape (vertices
    coinciding, e.g. folded flat) is counted flat, with a note.

    Examples
    --------
    >>> from origami.pattern.model import CreasePattern
    >>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                          [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                          faces_vertices=[[0, 1, 2], [0, 2, 3]]))
    >>> r = compute_dof(d, compute_derived(d))
    >>> r["isometries"], r["nontrivial"], r["predicted"]
    (7, 1, 7)
    """
    prepared = _dof_input(design, derived)
    return prepared if isinstance(prepared, dict) else _dof_run(*prepared)


def _dof_input(design: Design, derived: dict[str, Any]):
    mesh = derived.get("mesh")
    if mesh is None:
        return {"available": False, "message": "define faces to see the degrees of freedom"}
    try:
        sheet, vids, _ = design.sheet()
    except OrigamiError as exc:
        return {"available": False, "message": str(exc)}
    x = np.array(mesh["coords"], dtype=float)[: len(vids)]
    note = None
    try:
        cp = sheet.replace(vertices_coords=x)
    except OrigamiError as exc:  # e.g. a start shape folded flat: vertices coincide
        cp = sheet
        note = f"counted on the flat sheet: the start shape is degenerate ({exc})"
    return cp, note, mesh["preview"], len(design.doc["actuators"])


def _dof_run(cp, note: str | None, preview: str, n_actuators: int) -> dict[str, Any]:
    try:
        from origami.kinematics.counting import dof_report
    except ImportError as exc:
        return {"available": False, "message": f"origami.kinematics unavailable: {exc}"}
    try:
        t0 = time.perf_counter()
        rep = dof_report(cp)
        dt = time.perf_counter() - t0
    except OrigamiError as exc:
        return {"available": False, "message": str(exc)}
    keys = ("vertices", "edges", "faces", "boundary_vertices", "interior_vertices", "flat",
            "isometries", "rigid", "nontrivial", "predicted", "planar_faces_isometries",
            "planar_faces_nontrivial", "ambiguous", "theory_applies", "notes")
    out = {k: _jsonable(rep[k]) for k in keys if k in rep}
    out["available"] = True
    out["shape"] = "flat" if note else preview
    if note:
        out["notes"] = [note, *(out.get("notes") or [])]
    out["seconds"] = round(dt, 4)
    out["actuators"] = n_actuators
    return out


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, list | tuple):
        return [_jsonable(y) for y in x]
    if isinstance(x, dict):
        return {str(k): _jsonable(y) for k, y in x.items()}
    return x


# --------------------------------------------------------------------------------------
# HTTP
# --------------------------------------------------------------------------------------
async def _json_body(request: Request, limit: int = MAX_BODY) -> dict[str, Any]:
    ctype = request.headers.get("content-type", "")
    if not ctype.split(";")[0].strip() == "application/json":
        raise HttpError(415, "send the request body as application/json")
    length = request.headers.get("content-length")
    if length is not None:
        try:
            n = int(length)
        except ValueError:
            raise HttpError(400, "bad Content-Length") from None
        if n > limit:
            raise HttpError(413, f"request body of {n} bytes exceeds the limit of {limit}")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise HttpError(413, f"request body exceeds the limit of {limit} bytes")
        chunks.append(chunk)
    try:
        body = json.loads(b"".join(chunks) or b"null")
    except ValueError as exc:
        raise HttpError(400, f"request body is not valid JSON: {exc}") from None
    if not isinstance(body, dict):
        raise HttpError(400, f"request body must be a JSON object, got {type(body).__name__}")
    return body


def _error_response(exc: BaseException) -> JSONResponse:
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


def _host_allowed(host: str | None, allowed: tuple[str, ...]) -> bool:
    if not host:
        return False
    h = host.strip().lower()
    if h.startswith("["):
        h = h[: h.find("]") + 1]
    elif h.count(":") == 1:
        h = h.split(":")[0]
    return h in allowed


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
            if not _host_allowed(request.headers.get("host"), allowed_hosts):
                return JSONResponse({"error": "this server only answers requests to this "
                                     "machine (127.0.0.1)"}, status_code=403)
            origin = request.headers.get("origin")
            if origin and origin != "null":
                ohost = origin.split("://", 1)[-1]
                if not _host_allowed(ohost, allowed_hosts):
                    return JSONResponse({"error": f"cross-origin request from {origin} refused"},
                                        status_code=403)
            try:
                return await handler(request)
            except Exception as exc:  # noqa: BLE001 - turned into an error response
                return _error_response(exc)

        return endpoint

    async def index(request: Request) -> Response:
        return FileResponse(STATIC_DIR / "index.html", headers={"Cache-Control": "no-store"})

    async def vendor_version(request: Request) -> Response:
        return PlainTextResponse((STATIC_DIR / "vendor" / "three" / "VERSION").read_text())

    async def get_state(request: Request) -> Response:
        return JSONResponse(await asyncio.to_thread(session.state))

    async def post_edit(request: Request) -> Response:
        body = await _json_body(request)

        def run():
            with session.lock:
                result = session.design.apply(body)
                return {"result": result, "state": session.state()}

        try:
            return JSONResponse(await asyncio.to_thread(run))
        except DesignError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)

    async def get_dof(request: Request) -> Response:
        return JSONResponse(await asyncio.to_thread(session.dof))

    async def get_files(request: Request) -> Response:
        files = await asyncio.to_thread(session.list_files)
        return JSONResponse({"root": str(session.root), "files": files})

    async def post_open(request: Request) -> Response:
        body = await _json_body(request)
        result = await asyncio.to_thread(session.open, body.get("path"))
        return JSONResponse({"result": result, "state": await asyncio.to_thread(session.state)})

    async def post_save(request: Request) -> Response:
        body = await _json_body(request)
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
        body = await _json_body(request)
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
        body = await _json_body(request)
        name = body.get("name")
        value = body.get("value")
        if body.get("follow_signal") is True and isinstance(name, str) and value is None:
            applied = session.sim.follow_signal(name)
            return JSONResponse({"name": name, "value": applied, "mode": "signal",
                                 "version": session.sim.ctrl_version(name)})
        if not isinstance(name, str) or isinstance(value, bool) or not isinstance(
                value, int | float) or not math.isfinite(value):
            raise HttpError(400, "send {'name': actuator name, 'value': finite number} or "
                            "{'name': actuator name, 'follow_signal': true}")
        applied = session.sim.set_ctrl(name, float(value))
        return JSONResponse({"name": name, "value": applied, "mode": "manual",
                             "version": session.sim.ctrl_version(name)})

    async def ws_endpoint(ws: WebSocket) -> None:
        if not _host_allowed(ws.headers.get("host"), allowed_hosts):
            await ws.close(code=1008)
            return
        origin = ws.headers.get("origin")
        if origin and not _host_allowed(origin.split("://", 1)[-1], allowed_hosts):
            await ws.close(code=1008)
            return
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
            if recv is not None and not recv.done():
                recv.cancel()

    routes = [
        Route("/", guarded(index)),
        Route("/api/vendor", guarded(vendor_version)),
        Route("/api/state", guarded(get_state)),
        Route("/api/edit", guarded(post_edit), methods=["POST"]),
        Route("/api/dof", guarded(get_dof)),
        Route("/api/files", guarded(get_files)),
        Route("/api/open", guarded(post_open), methods=["POST"]),
        Route("/api/save", guarded(post_save), methods=["POST"]),
        Route("/api/mjcf", guarded(get_mjcf)),
        Route("/api/scene", guarded(get_scene)),
        Route("/api/sim", guarded(post_sim), methods=["POST"]),
        Route("/api/ctrl", guarded(post_ctrl), methods=["POST"]),
        WebSocketRoute("/ws", ws_endpoint),
        Mount("/static", StaticFiles(directory=STATIC_DIR), name="static"),
    ]
    @contextlib.asynccontextmanager
    async def lifespan(app):
        yield
        session.sim.stop()

    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.session = session
    return app
