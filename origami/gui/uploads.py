"""Files given to the page (file picker, drag and drop) and the units of a pixel SVG.

An uploaded file is copied into the folder the GUI was started in, which stays the only place
the server reads and writes, and then opened from there:

* its name must be a plain file name (no folder, not hidden, no control characters, at most
  255 characters) of a pattern or scene (``.fold``, ``.svg``, ``.json``, ``.toml``);
* it is at most :data:`origami.gui.files.MAX_FILE` bytes (16 MB), refused before it
  is read whole;
* it is written atomically (:func:`origami.atomic.atomic_write_bytes`); a file of that name
  with other content is never replaced: the copy gets the first free name ``stem-2.ext``,
  ``stem-3.ext``, ... (the same content is reused);
* a copy that does not open is removed again (nothing half-done is left).

SVG units
---------
SVG coordinates are user units (CSS pixels), so an Origami Simulator SVG opens about 970
units wide, i.e. 970 m under the scene's SI gravity and material.  :func:`scale_factor`
turns a unit choice (``px_mm``: 1 px = 1 mm; ``css``: 1 px = 1/96 in = 0.2646 mm; ``m``:
keep; or a target width) into the factor :func:`open_scaled` applies to the pattern
coordinates when it opens the file (the pattern reader is unchanged).

Examples
--------
>>> upload_name("miura.svg")
'miura.svg'
>>> upload_name("../x.fold")
Traceback (most recent call last):
...
origami.gui.files.PathError: '../x.fold': a file name without folders, e.g. design.fold
>>> round(scale_factor("css", width=970.0), 9)
0.000264583
>>> round(scale_factor(None, width=970.0, target=0.5), 9)
0.000515464
"""

from __future__ import annotations

import math
import unicodedata
from pathlib import Path
from typing import Any

import numpy as np

from origami.atomic import atomic_write_bytes
from origami.errors import OrigamiError
from origami.gui import files
from origami.gui.files import SCENE_SUFFIXES, HttpError, PathError, file_kind

__all__ = ["UNIT_CHOICES", "open_scaled", "save_upload", "scale_factor", "svg_units",
           "upload_name"]

#: Unit choices for a pixel SVG: key -> (label, metres per SVG unit).
UNIT_CHOICES = {
    "px_mm": ("1 px = 1 mm", 1e-3),
    "css": ("1 px = 1/96 in (0.2646 mm)", 0.0254 / 96.0),
    "m": ("1 px = 1 m (as read)", 1.0),
}
#: Longest uploaded file name (characters).
MAX_NAME = 255
#: Other names tried for an upload whose name is taken (``stem-2`` ... ``stem-N``).
MAX_RENAMES = 99


def upload_name(name: Any) -> str:
    """The checked file name of an upload (a plain pattern or scene file name).

    Raises
    ------
    PathError
        For folders, hidden names, control characters, over-long names or other file types.
    """
    if not isinstance(name, str) or not name.strip():
        raise PathError(f"an upload needs a file name, got {name!r}")
    if len(name) > MAX_NAME:
        raise PathError(f"file name of {len(name)} characters; at most {MAX_NAME}",
                        element=repr(name[:40] + "..."))
    if "/" in name or "\\" in name or name in (".", ".."):
        raise PathError("a file name without folders, e.g. design.fold", element=repr(name))
    if any(unicodedata.category(c).startswith("C") for c in name):
        raise PathError("the file name has control characters", element=repr(name))
    if name.startswith("."):
        raise PathError("hidden file names (starting with '.') are not taken",
                        element=repr(name))
    kind = file_kind(name)
    if kind not in ("pattern", "scene"):
        raise PathError("not a pattern or scene file; give .fold, .svg, .json or .toml",
                        element=repr(name))
    return name


def _split(name: str) -> tuple[str, str]:
    low = name.lower()
    for suf in SCENE_SUFFIXES:
        if low.endswith(suf):
            return name[: -len(suf)], name[-len(suf):]
    p = Path(name)
    return p.stem, p.suffix


def save_upload(session: Any, name: Any, data: bytes, *, open_it: bool = True) -> dict:
    """Copy an uploaded file into the session's start folder (module notes), then open it.

    Parameters
    ----------
    session : origami.gui.session.GuiSession
    name : str
        The file's own name (no folders).
    data : bytes
    open_it : bool
        Open it as the design (default); else only copy it (a scene's pattern file).

    Returns
    -------
    dict
        ``path`` (relative to the start folder), ``bytes``, ``renamed`` (bool), ``reused``
        (the same file was there already) and, when opened, what
        :meth:`~origami.gui.session.GuiSession.open` returns under ``opened``.
    """
    name = upload_name(name)
    limit = files.MAX_FILE
    if len(data) > limit:
        raise HttpError(413, f"{name} is {len(data)} bytes; the GUI takes files up to "
                        f"{limit} bytes ({limit / 2**20:.3g} MB)", element=name)
    if not data:
        raise HttpError(400, f"{name} is empty", element=name)
    stem, suffix = _split(name)
    target, reused, created = None, False, False
    for k in range(1, MAX_RENAMES + 2):
        candidate = name if k == 1 else f"{stem}-{k}{suffix}"
        path = session.resolve(candidate)  # inside the root (a symlink out is refused)
        if path.is_symlink():
            raise PathError("is a symbolic link in the start folder; not replaced",
                            element=candidate)
        if path.exists():
            if path.is_file() and path.stat().st_size == len(data) and path.read_bytes() == data:
                target, reused = path, True
                break
            continue
        target = path
        break
    if target is None:
        raise HttpError(409, f"{name}: {stem}-2{suffix} ... {stem}-{MAX_RENAMES + 1}{suffix} "
                        "are all taken in the start folder; rename the file", element=name)
    if not reused:
        atomic_write_bytes(target, data)
        created = True
    rel = session.rel(target)
    out = {"path": rel, "bytes": len(data), "renamed": rel != name, "reused": reused}
    if open_it:
        try:
            out["opened"] = session.open(rel)
        except (OrigamiError, OSError, ValueError):
            if created:  # the copy that does not open is not kept
                target.unlink(missing_ok=True)
            raise
    return out


def svg_units(cp: Any) -> dict[str, float]:
    """Width and height of a pattern in its own units (for the unit choice of an SVG)."""
    xy = np.asarray(cp.vertices_coords, dtype=float)[:, :2]
    if not len(xy):
        return {"width": 0.0, "height": 0.0}
    w, h = np.ptp(xy, axis=0)
    return {"width": float(w), "height": float(h)}


def scale_factor(unit: str | None, *, width: float, target: float | None = None) -> float:
    """Metres per pattern unit for a unit choice or a target width.

    Parameters
    ----------
    unit : {"px_mm", "css", "m"} or None
        A key of :data:`UNIT_CHOICES`; None with ``target``.
    width : float
        The pattern's width in its own units.
    target : float, optional
        The width the pattern should have, m (instead of ``unit``).

    Examples
    --------
    >>> scale_factor("px_mm", width=970.0)
    0.001
    """
    if target is not None:
        if isinstance(target, bool) or not isinstance(target, int | float) or not (
                math.isfinite(target) and 1e-6 <= target <= 1e3):
            raise HttpError(400, f"'target width' = {target!r} is outside [1e-06, 1000] m",
                            key="width")
        if not (width > 0 and math.isfinite(width)):
            raise HttpError(400, "the pattern has no width to scale", key="width")
        return float(target) / float(width)
    if unit not in UNIT_CHOICES:
        raise HttpError(400, f"'unit' must be one of {', '.join(UNIT_CHOICES)} or give a "
                        f"target width, got {unit!r}", key="unit")
    return UNIT_CHOICES[unit][1]


def open_scaled(session: Any, rel: Any, *, unit: str | None = None,
                width: float | None = None, revision: int | None = None) -> dict:
    """Open pattern file ``rel`` again with its coordinates scaled (module notes).

    ``revision``: the design revision the page saw after opening the file; if the design has
    changed since, the request is refused (409) instead of dropping those edits.
    """
    from origami.pattern import io as pio

    path = session.resolve(rel, must_exist=True)
    if file_kind(path.name) != "pattern" or path.suffix.lower() == ".json":
        raise PathError("only a pattern file (.svg, .fold) is scaled on opening",
                        element=str(rel))
    if path.stat().st_size > files.MAX_FILE:
        raise PathError(f"is {path.stat().st_size} bytes; the GUI opens files up to "
                        f"{files.MAX_FILE} bytes", element=str(rel))
    if revision is not None and revision != session.design.revision:
        raise HttpError(409, f"the design changed since {rel} was opened; open it again to "
                        "choose its units", element=str(rel))
    cp = pio.load(path)
    size = svg_units(cp)
    factor = scale_factor(unit, width=size["width"], target=width)
    cp = cp.replace(vertices_coords=np.asarray(cp.vertices_coords, dtype=float) * factor)
    with session.lock:
        session.sim.stop(forget=True)
        session.design.load_pattern(cp, name=path.stem)
    return {"kind": "pattern", "path": session.rel(path), "factor": factor,
            "width": size["width"] * factor, "height": size["height"] * factor,
            "notices": list(session.design.notices)}
