"""One running GUI: the design, the folder it may read and write, derived data, the simulation.

:class:`GuiSession` is what the web server (:mod:`origami.gui.server`) serves: it opens and
saves files inside its root folder only, caches the triangulated sheet per design revision and
the DOF count per sheet geometry, and owns the simulation (:class:`origami.gui.simulation.
SimRunner`).
"""

from __future__ import annotations

import os
import threading
from pathlib import Path
from typing import Any

from origami.atomic import atomic_write_text
from origami.gui.derived import compute_derived, dof_input, dof_run
from origami.gui.files import (
    MAX_FILE,
    PATTERN_SUFFIXES,
    HttpError,
    PathError,
    file_kind,
    looks_like_scene,
    read_scene_document,
    scene_text,
)
from origami.gui.requests import LIMITS
from origami.gui.simulation import SimRunner
from origami.gui.state import Design

__all__ = ["DOF_WORKER_START_S", "GuiSession"]

#: Seconds a DOF request waits for the worker process to start before counting in-process.
DOF_WORKER_START_S = 120.0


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
    origami.gui.files.PathError: '../a.fold' is outside the folder the GUI was started in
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
        #: Worker processes of the DOF count: a count holds the interpreter for seconds on
        #: large sheets, so it runs in another process and edits and frames go on (0: here).
        self.dof_workers = 1
        self._dof_pool = None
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
            # refused before parsing: a file this large holds more than the design limits
            raise PathError(f"{rel!r} is {path.stat().st_size} bytes; the GUI opens files up to "
                            f"{MAX_FILE} bytes (about {LIMITS['vertices']} vertices)")
        kind = file_kind(path.name)
        if kind is None:
            raise PathError(f"{rel!r}: unknown file type; open .fold, .svg, .json (FOLD or "
                            "scene) or .toml (scene)")
        if kind == "pattern" and path.suffix.lower() == ".json" and looks_like_scene(path):
            kind = "scene"
        # parse outside the session lock: a large file does not hold up other requests
        if kind == "scene":
            scene, name = self._read_scene(path)
        else:
            from origami.pattern import io as pio

            cp = pio.load(path)
        with self.lock:
            self.sim.stop(forget=True)
            if kind == "scene":
                self.design.load_scene(scene, name=name)
            else:
                self.design.load_pattern(cp, name=path.stem)
        return {"kind": kind, "path": self.rel(path), "notices": list(self.design.notices)}

    def open_scene(self, path: Path) -> None:
        """Load a scene file; its pattern file must also be inside the root."""
        scene, name = self._read_scene(path)
        self.design.load_scene(scene, name=name)

    def _read_scene(self, path: Path):
        from origami.sim.scene import load_scene

        doc = read_scene_document(path)
        pat = doc.get("pattern")
        pfile = pat if isinstance(pat, str) else (pat.get("file") if isinstance(pat, dict)
                                                  else None)
        if isinstance(pfile, str):
            target = (path.parent / pfile).resolve()
            if self.root not in target.parents:
                raise PathError(f"{self.rel(path)}: its pattern file {pfile!r} is outside the "
                                "folder the GUI was started in")
            if target.is_file() and target.stat().st_size > MAX_FILE:
                raise PathError(f"{pfile!r} is {target.stat().st_size} bytes; the GUI opens "
                                f"files up to {MAX_FILE} bytes (about "
                                f"{LIMITS['vertices']} vertices)")
        scene = load_scene(doc, base_dir=str(path.parent))
        name = scene.name if scene.name != "scene" else path.name.split(".")[0]
        return scene, name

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
                prepared = dof_input(self.design, self.derived())
            out = prepared if isinstance(prepared, dict) else self._run_dof(prepared)
            self.dof_stats["computed"] += 1
            with self.lock:
                self._dof = (key, out)
                current = self._dof_key() == key
        return {**out, "revision": rev, "current": current}

    def start_dof_worker(self) -> None:
        """Start the DOF worker process now (it takes seconds to import the package)."""
        if self.dof_workers <= 0 or self._dof_pool is not None:
            return
        from origami.gui.dof_worker import DofWorker

        self._dof_pool = DofWorker()

    def _run_dof(self, prepared) -> dict[str, Any]:
        """Run the count in the worker process once it is up (here until then, or when
        ``dof_workers`` is 0)."""
        self.start_dof_worker()
        # a worker still importing the package is waited for (in this request's thread,
        # so only the DOF answer waits): counting here would hold the server meanwhile
        if self._dof_pool is None or not self._dof_pool.ready.wait(DOF_WORKER_START_S):
            return dof_run(*prepared)
        try:
            return self._dof_pool.run(prepared)
        except (OSError, EOFError, ValueError):  # the worker died or was closed: count here
            self._dof_pool = None
            return dof_run(*prepared)

    def close(self) -> None:
        """Stop the simulation and the DOF worker process."""
        self.sim.stop()
        if self._dof_pool is not None:
            self._dof_pool.close()
            self._dof_pool = None

    def state(self) -> dict[str, Any]:
        """Everything the page draws."""
        with self.lock:
            s = self.design.to_json()
            s["derived"] = self.derived()
            s["sim"] = self.sim.status()
            s["root"] = str(self.root)
            return s

