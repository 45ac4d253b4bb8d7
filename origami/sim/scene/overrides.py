"""Scene-path overrides: set values in a scene document by key path, checked against the schema.

Validation cases, studies and the CLI change a few values of a scene; they name them by the
document's own key paths (``material.face_rigidity``, ``actuators[0].kp``,
``pattern.params.m``), so each value keeps the scene's meaning and default.

>>> doc = {"version": 1, "pattern": {"library": "miura_ori"}}
>>> apply_overrides(doc, {"material.face_rigidity": 10, "sim.duration": 0.5})["material"]
{'face_rigidity': 10}
>>> apply_overrides(doc, {"material.rigidity": 10})
Traceback (most recent call last):
...
origami.errors.SceneError: material.rigidity: unknown key 'rigidity'; accepted keys: young, \
poisson, thickness, density, damping, face_rigidity, in_plane
>>> apply_overrides(doc, {"sim.iterations": 1.5})
Traceback (most recent call last):
...
origami.errors.SceneError: sim.iterations: solver iterations must be an integer in \
[1, 10000], got 1.5
"""

from __future__ import annotations

import copy
import dataclasses
import re
from collections.abc import Mapping
from typing import Any

from origami.errors import SceneError
from origami.sim.scene.fields import Checker, Meta, schema_fields
from origami.sim.scene.schema import Scene

__all__ = ["apply_overrides", "override_meta", "split_path"]

_TOKEN = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def split_path(path: str) -> list[str | int]:
    """``"joints[2].axis"`` -> ``["joints", 2, "axis"]``.

    >>> split_path("actuators[0].signal.to")
    ['actuators', 0, 'signal', 'to']
    """
    tokens: list[str | int] = []
    pos = 0
    for m in _TOKEN.finditer(path):
        gap = path[pos:m.start()]
        if gap not in ("", "."):
            break
        tokens.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    if not path or pos != len(path) or path.endswith(".") or path.startswith("."):
        raise SceneError('must be a key path such as "material.young" or "joints[0].vertex"',
                         key=path)
    return tokens


def override_meta(path: str) -> Meta | None:
    """The declaration a key path ends at (None inside a free-form value such as
    ``pattern.params``); raises :class:`SceneError` for a path the schema does not have."""
    tokens = split_path(path)
    cls: type | None = Scene
    meta: Meta | None = None
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if cls is None:  # a leaf or a map/list item
            if meta is None:
                return None  # free-form value: any sub-path
            if meta.kind == "vector" and isinstance(tok, int):
                return dataclasses.replace(meta, kind="number")
            raise SceneError(f"{meta.label or 'this value'} has no key {tok!r}", key=path)
        if not isinstance(tok, str):
            raise SceneError(f"{tok} is an index, but this is a table", key=path)
        fields = schema_fields(cls)
        heads = {}
        for _, m, dk in fields:
            heads.setdefault(dk.split(".")[0], []).append((dk, m))
            for extra, _ in m.extra:
                heads.setdefault(extra, []).append((extra, None))
        if tok not in heads:
            raise SceneError(f"unknown key {tok!r}; accepted keys: {', '.join(heads)}", key=path)
        cands = heads[tok]
        dk, meta = cands[0]
        if "." in dk:  # e.g. folds.default / folds.edges
            if i + 1 >= len(tokens):
                return None
            sub = {d.split(".", 1)[1]: m for d, m in cands}
            nxt = tokens[i + 1]
            if nxt not in sub:
                raise SceneError(f"unknown key {nxt!r}; accepted keys: {', '.join(sub)}",
                                 key=path)
            meta = sub[nxt]
            i += 1
        i += 1
        if meta is None or meta.kind == "custom":
            return meta if i == len(tokens) else None
        if meta.kind == "section":
            cls = meta.cls
            continue
        if meta.kind in ("list", "map"):
            if i < len(tokens):
                if meta.kind == "list" and not isinstance(tokens[i], int):
                    raise SceneError(f"{meta.label} is a list: give an index [i]", key=path)
                i += 1
            cls = meta.cls
            if meta.kind == "map" and meta.cls is None:
                meta, cls = meta.item, None
            continue
        cls = None  # a leaf
    return meta


def apply_overrides(doc: Mapping, overrides: Mapping[str, Any]) -> dict:
    """A copy of the scene document ``doc`` with ``{key path: value}`` set.

    Every path is checked against the schema (an unknown key is refused, naming it and the
    accepted keys); a value whose declaration is a plain kind (number, integer, choice,
    vector, ...) is checked now, the rest when the document is loaded.  Missing tables on
    the way are created; a list index must exist.

    Parameters
    ----------
    doc : mapping
        A scene document (as read from a file, or :func:`scene_to_dict` of a scene).
    overrides : mapping
        ``{"material.face_rigidity": 100, "actuators[0].kp": 5, ...}``.

    Returns
    -------
    dict
        The new document; ``doc`` is not changed.  Load it with :func:`load_scene`.
    """
    out = copy.deepcopy(dict(doc))
    ck = Checker(None)
    for path, value in overrides.items():
        meta = override_meta(path)
        if meta is not None and meta.kind not in ("custom", "section", "list", "map"):
            ck.value(meta, value, path)
        tokens = split_path(path)
        cur: Any = out
        for k, tok in enumerate(tokens[:-1]):
            where = _render(tokens[:k + 1])
            if isinstance(tok, int):
                if not isinstance(cur, list) or tok >= len(cur):
                    n = len(cur) if isinstance(cur, list) else 0
                    raise SceneError(f"index out of range: the document has {n} entries",
                                     key=where)
                cur = cur[tok]
                continue
            if not isinstance(cur, dict):
                raise SceneError(f"is a {type(cur).__name__}, not a table", key=where)
            if isinstance(cur.get(tok), str) and tok == "pattern":
                cur[tok] = {"file": cur[tok]}  # the path-string shorthand
            cur = cur.setdefault(tok, {} if not isinstance(tokens[k + 1], int) else [])
        last = tokens[-1]
        if isinstance(last, int):
            if not isinstance(cur, list) or last >= len(cur):
                raise SceneError("index out of range", key=path)
        elif not isinstance(cur, dict):
            raise SceneError(f"is inside a {type(cur).__name__}, not a table", key=path)
        cur[last] = copy.deepcopy(value)
    return out


def _render(tokens: list) -> str:
    s = ""
    for t in tokens:
        s += f"[{t}]" if isinstance(t, int) else (f".{t}" if s else t)
    return s
