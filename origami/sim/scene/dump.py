"""Writing scenes back: the serialiser derived from the schema declaration.

:func:`scene_to_dict` walks the same field declarations the parser reads, so a loaded scene
round-trips (``load_scene(scene_to_dict(s)) == s``).  :data:`DUMPS` holds the few sections
written in their own shape (a fold writes only its model's keys, a joint its axes as
``"xz"`` or ``axis``).  :func:`scene_to_toml` and :func:`dump_scene` write documents
(TOML through ``tomli-w``; every file atomically).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from origami.atomic import atomic_write_text
from origami.errors import SceneError
from origami.sim.scene.fields import schema_fields
from origami.sim.scene.schema import (
    ActuatorSpec,
    FoldSpec,
    JointSpec,
    ObjectSpec,
    PatternSource,
    Scene,
)

__all__ = ["dump_scene", "dump_section", "fold_to_dict", "scene_to_dict", "scene_to_toml"]


def _plain(x: Any) -> Any:
    if isinstance(x, tuple | list):
        return [_plain(v) for v in x]
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    return x


def _put(out: dict, dkey: str, value: Any) -> None:
    *heads, last = dkey.split(".")
    for h in heads:
        out = out.setdefault(h, {})
    out[last] = value


def dump_section(obj: Any, cls: type) -> dict:
    """The document table of a schema dataclass instance (values of None are left out)."""
    hook = DUMPS.get(cls)
    return hook(obj) if hook is not None else _fields_to_dict(obj, cls)


def _fields_to_dict(obj: Any, cls: type) -> dict:
    out: dict = {}
    for f, m, dk in schema_fields(cls):
        val = getattr(obj, f.name)
        if val is None:
            continue
        if m.kind == "section":
            if isinstance(val, dict):  # stored as the dict of the keys given
                if not val:
                    continue
                val = dict(val)
            else:
                val = dump_section(val, m.cls)
        elif m.kind == "list":
            val = [dump_section(v, m.cls) for v in val]
        elif m.kind == "map":
            val = {str(k): (dump_section(v, m.cls) if m.cls is not None else _plain(v))
                   for k, v in val.items()}
        elif m.parse == "signal":
            val = _signal_to_dict(val)
        else:
            val = _plain(val)
        _put(out, dk, val)
    return out


def _signal_to_dict(s) -> dict:
    return {"type": s.kind, **_plain(s.params)}


def fold_to_dict(f: FoldSpec) -> dict:
    """The document table of a :class:`FoldSpec` (the keys its model reads)."""
    d: dict = {"model": f.model}
    if f.model == "spring":
        d["stiffness"] = f.stiffness
    if f.model == "continuum":
        if f.kappa is not None:
            d["kappa"] = f.kappa
        if f.width is not None:
            d["width"] = f.width
    if f.model != "free":
        d["rest_angle"] = "initial" if f.rest_angle is None else f.rest_angle
    return d


def _pattern_to_dict(p: PatternSource) -> dict:
    src: dict = {}
    if p.file is not None:
        src["file"] = p.file
    elif p.library is not None:
        src["library"] = p.library
        src["params"] = _plain(p.params)
    else:
        src["fold"] = dict(p.fold or {})
    if p.scale != 1.0:
        src["scale"] = p.scale
    if p.mesh:
        src["mesh"] = dict(p.mesh)
    return src


def _joint_to_dict(j: JointSpec) -> dict:
    d: dict = {"vertices": list(j.vertices), "type": j.kind}
    if j.kind == "slide":
        if j.axes[0][0] == "a":
            d["axis"] = list(j.axes[0][1])
        else:
            d["axes"] = "".join(a for a, _ in j.axes)
    return d


def _actuator_to_dict(a: ActuatorSpec) -> dict:
    if a.signal.kind == "callable":
        raise SceneError(f"actuator {a.name!r} has a Python callable signal, which cannot "
                         "be written to a scene document", key="actuators")
    return _fields_to_dict(a, ActuatorSpec)


def _object_to_dict(o: ObjectSpec) -> dict:
    d = _fields_to_dict(o, ObjectSpec)
    if o.shape == "mesh":
        d.pop("size", None)
        d["mesh"] = {"vertices": _plain(o.mesh_vertices), "faces": _plain(o.mesh_faces)}
    return d


def _scene_to_dict(s: Scene) -> dict:
    d = _fields_to_dict(s, Scene)
    return {"version": d.pop("version"), **d}


#: Sections written in their own shape: ``{class: f(instance) -> dict}``.
DUMPS: dict[type, Callable[[Any], dict]] = {
    FoldSpec: fold_to_dict, PatternSource: _pattern_to_dict, JointSpec: _joint_to_dict,
    ActuatorSpec: _actuator_to_dict, ObjectSpec: _object_to_dict, Scene: _scene_to_dict,
}


def scene_to_dict(scene: Scene) -> dict:
    """The scene as a schema document (JSON-serialisable; callables cannot be).

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> doc = {"version": 1, "pattern": {"fold": _SQUARE_FOLD}, "gravity": [0, 0, 0]}
    >>> d = scene_to_dict(load_scene(doc))
    >>> d["gravity"], d["sim"]["layout"]
    ([0.0, 0.0, 0.0], 'single')
    >>> scene_to_dict(load_scene(d)) == d
    True
    """
    return dump_section(scene, Scene)


def scene_to_toml(scene: Scene | Mapping) -> str:
    """The scene (or a scene document) as TOML text, written by ``tomli-w``.

    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> text = scene_to_toml(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}))
    >>> text.splitlines()[0]
    'version = 1'
    """
    import tomli_w

    doc = scene_to_dict(scene) if isinstance(scene, Scene) else _plain(scene)
    null = _first_null(doc, "")
    if null is not None:
        raise SceneError("is null, which TOML cannot write (FOLD allows null entries, e.g. "
                         "an unknown edges_foldAngle); save the scene as .json", key=null)
    try:
        return tomli_w.dumps(doc)
    except (TypeError, ValueError) as exc:
        raise SceneError(f"cannot be written as TOML: {exc}") from None


def _first_null(x: Any, key: str) -> str | None:
    if x is None:
        return key
    if isinstance(x, Mapping):
        items = ((f"{key}.{k}" if key else str(k), v) for k, v in x.items())
    elif isinstance(x, list):
        items = ((f"{key}[{i}]", v) for i, v in enumerate(x))
    else:
        return None
    for k, v in items:
        found = _first_null(v, k)
        if found is not None:
            return found
    return None


def dump_scene(scene: Scene | Mapping, path: str | os.PathLike) -> Path:
    """Write a scene (or a scene document) to ``path`` atomically: TOML for ``.toml``,
    JSON otherwise.  Returns the path.

    >>> import tempfile, pathlib
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> s = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}, "name": "sq"})
    >>> p = dump_scene(s, pathlib.Path(tempfile.mkdtemp()) / "sq.toml")
    >>> load_scene(p) == s
    True
    """
    path = Path(path)
    if path.suffix.lower() == ".toml":
        text = scene_to_toml(scene)
    else:
        doc = scene_to_dict(scene) if isinstance(scene, Scene) else _plain(scene)
        try:
            text = json.dumps(doc, indent=1, allow_nan=False) + "\n"
        except ValueError as exc:
            raise SceneError(f"cannot be written as JSON: {exc}", source=str(path)) from None
    return atomic_write_text(path, text)
