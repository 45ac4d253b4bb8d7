"""Files of the GUI: what a name is (pattern, scene, MJCF), reading a scene, writing one.

The GUI reads and writes only inside the folder it was started in (see
:meth:`origami.gui.session.GuiSession.resolve`); :class:`PathError` is the refusal.

Examples
--------
>>> file_kind("a.fold"), file_kind("b.scene.json"), file_kind("c.txt")
('pattern', 'scene', None)
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from origami.errors import OrigamiError

__all__ = ["MAX_FILE", "PATTERN_SUFFIXES", "SCENE_SUFFIXES", "HttpError", "PathError", "file_kind",
           "looks_like_scene", "read_scene_document", "scene_text"]

#: Largest file the page may open (bytes): a pretty-printed FOLD of the design limit
#: (50,000 vertices, 150,000 edges) is about 10 MB; larger files are refused unparsed.
MAX_FILE = 16 * 1024 * 1024
PATTERN_SUFFIXES = (".fold", ".svg", ".json")
SCENE_SUFFIXES = (".toml", ".scene.json")


class PathError(OrigamiError, ValueError):
    """A file path is outside the start folder, too large or of an unknown type.

    Examples
    --------
    >>> str(PathError("no such file", element="a.fold"))
    'a.fold: no such file'
    """

    def __init__(self, message: str, *, element: str | None = None, key: str | None = None):
        self.element = element
        self.key = key
        super().__init__(f"{element}: {message}" if element else message)


class HttpError(OrigamiError):
    """An error answered with an HTTP status code and ``{"error": message}``.

    Examples
    --------
    >>> e = HttpError(409, "a.fold exists", element="a.fold")
    >>> e.status, str(e)
    (409, 'a.fold exists')
    """

    def __init__(self, status: int, message: str, *, element: str | None = None,
                 key: str | None = None):
        super().__init__(message)
        self.status = status
        self.message = message
        self.element = element
        self.key = key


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
    import tomli_w

    doc = dict(doc)
    pat = doc.get("pattern")
    if isinstance(pat, dict) and isinstance(pat.get("fold"), dict):
        fold = {k: v for k, v in pat["fold"].items() if k != "edges_foldAngle"}
        doc["pattern"] = {**pat, "fold": fold}
    return tomli_w.dumps(doc)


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


def looks_like_scene(path: Path) -> bool:
    """True when a ``.json`` file is a scene (an object with ``version`` and ``pattern``)."""
    from origami.documents import read_document

    try:
        doc = read_document(path, fmt="json", label=path.name, max_bytes=MAX_FILE)
    except OrigamiError:
        return False
    return "version" in doc and "pattern" in doc


def read_scene_document(path: Path) -> dict:
    """A scene file as a dict (:func:`origami.documents.read_document`, SceneError)."""
    from origami.documents import read_document

    return read_document(path, label=path.name, max_bytes=MAX_FILE)
