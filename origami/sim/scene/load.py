"""Reading scene documents: the parser derived from the schema declaration.

:func:`parse_section` reads any schema dataclass generically from its fields' :class:`Meta`
(kinds, ranges, choices, defaults).  What one key cannot say alone lives in two small
tables: :data:`CUSTOM` (values with their own syntax: signals, friction, record lists) and
:data:`RULES` (checks across the keys of one section: a position servo needs ``kp``).
:func:`load_scene` adds what needs the pattern (indices in range, joint names, size limits).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from origami.documents import check_depth, read_document
from origami.errors import SceneError
from origami.sim.scene.dump import dump_section
from origami.sim.scene.fields import Checker, Meta, field_default, schema_fields, show
from origami.sim.scene.patterns import load_pattern
from origami.sim.scene.schema import (
    RECORDABLE,
    SCHEMA_VERSION,
    STRING_SHORTHANDS,
    ActuatorSpec,
    FoldSpec,
    JointSpec,
    ObjectSpec,
    PatternSource,
    Scene,
    register_section_reader,
)
from origami.sim.scene.signals import SIGNAL_PARAMS, Signal
from origami.tolerances import DEFAULT_FRICTION, DEGENERACY_RTOL

__all__ = ["builtin_scene_path", "builtin_scenes", "load_scene", "parse_section",
           "replace_section"]

_NOTHING = object()
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _join(key: str, sub: str) -> str:
    return f"{key}.{sub}" if key else sub


def _lookup(doc: dict, dkey: str) -> tuple[Any, bool]:
    cur: Any = doc
    for part in dkey.split("."):
        if not isinstance(cur, Mapping) or part not in cur:
            return None, False
        cur = cur[part]
    return cur, True


# ----------------------------------------------------------------------------- generic
def parse_section(ck: Checker, cls: type, x: Any, key: str, *,
                  index: int | None = None) -> dict[str, Any]:
    """Read the document table ``x`` at ``key`` into ``cls``'s attribute values.

    Parameters
    ----------
    ck : Checker
    cls : schema dataclass
    x : any
        The table (or a shorthand :data:`SHORTHANDS` accepts).
    key : str
        Its key path (``""`` for the scene root).
    index : int, optional
        Position in a list (for default names such as ``act3``).

    Returns
    -------
    dict
        ``{attribute: value}`` for every schema field; pass to ``cls(**values)``.
    """
    x = _expand(cls, x)
    fields = schema_fields(cls)
    heads: dict[str, list[str]] = {}
    for _, m, dk in fields:
        head, _, rest = dk.partition(".")
        heads.setdefault(head, [])
        if rest:
            heads[head].append(rest)
        for extra, _ in m.extra:
            heads.setdefault(extra, [])
    doc = ck.mapping(x, key, tuple(heads))
    for head, subs in heads.items():
        if subs and doc.get(head) is not None:
            ck.mapping(doc[head], _join(key, head), tuple(subs))
    values: dict[str, Any] = {}
    for f, m, dk in fields:
        raw, present = _lookup(doc, dk)
        k = _join(key, dk)
        default = field_default(f, m)
        if present and raw is None and (default is None or m.kind == "custom"):
            present = False  # null is "absent" for optional keys
        if not present:
            if m.required:
                hint = f": {m.required}" if isinstance(m.required, str) else ""
                raise ck.err(k, f"{m.label + ' ' if m.label else ''}is required{hint}")
            values[f.name] = None if default is _NOTHING else default
            continue
        values[f.name] = _read(ck, f, m, raw, k, doc)
    rule = RULES.get(cls)
    if rule is not None:
        rule(ck, doc, values, key, index)
    return values


def _read(ck: Checker, f: dataclasses.Field, m: Meta, raw: Any, k: str, doc: dict) -> Any:
    if m.kind == "custom":
        return CUSTOM[m.parse](ck, raw, k, m)
    if m.kind == "section":
        if isinstance(raw, bool) and field_default(f, m) is None:  # ground = true/false
            if not raw:
                return None
            raw = {}
        vals = parse_section(ck, m.cls, raw, k)
        if isinstance(field_default(f, m), dict):  # stored as the dict of the keys given
            given = _expand(m.cls, raw)
            return {n: v for n, v in vals.items() if n in given}
        return m.cls(**vals)
    if m.kind == "list":
        return tuple(m.cls(**parse_section(ck, m.cls, item, f"{k}[{i}]", index=i))
                     for i, item in enumerate(ck.list(raw, k)))
    if m.kind == "map":
        out: dict = {}
        for kk, v in ck.mapping(raw, k).items():
            idx = "all" if (m.all_key and kk == "all") else ck.index_key(kk, k)
            sub = f"{k}.{kk}"
            out[idx] = (m.cls(**parse_section(ck, m.cls, v, sub)) if m.cls is not None
                        else ck.value(m.item, v, sub))
        return out
    return ck.value(m, raw, k)


def replace_section(obj: Any, changes: Mapping, key: str) -> Any:
    """``obj`` (a schema dataclass) with document keys ``changes`` applied and validated."""
    doc = dump_section(obj, type(obj))
    doc.update(changes)
    return type(obj)(**parse_section(Checker(None), type(obj), doc, key))


register_section_reader(replace_section)  # Scene.replace reads dict sections with it


# ----------------------------------------------------------------------------- custom values
def _friction(ck: Checker, x: Any, key: str, m: Meta) -> tuple:
    if isinstance(x, int | float) and not isinstance(x, bool):
        x = [x, *DEFAULT_FRICTION[1:]]
    return ck.vector(x, key, (1, 2, 3), lo=m.lo, hi=m.hi, label=m.label)


def _mapping_copy(ck: Checker, x: Any, key: str, m: Meta) -> dict:
    return dict(ck.mapping(x, key))


def _fold(ck: Checker, x: Any, key: str, m: Meta) -> dict:
    if not isinstance(x, Mapping):
        raise ck.err(key, "must be a FOLD object (vertices_coords, edges_vertices, ...)")
    return dict(x)


def _identity(ck: Checker, x: Any, key: str, m: Meta) -> Any:
    return x  # read by the section's rule, which sees the other keys too


def _record(ck: Checker, x: Any, key: str, m: Meta) -> tuple:
    if x == "all":
        return RECORDABLE
    rec = ck.list(x, key)
    for i, r in enumerate(rec):
        ck.choice(r, f"{key}[{i}]", RECORDABLE)
    return tuple(r for r in RECORDABLE if r in rec)


def _names(ck: Checker, x: Any, key: str, m: Meta) -> tuple:
    items = ck.list(x, key)
    if not items:
        raise ck.err(key, f"{m.label} must list at least one name")
    for i, n in enumerate(items):
        if not isinstance(n, str) or not n:
            raise ck.err(f"{key}[{i}]", f"must be a non-empty name, got {show(n)}")
        if n in items[:i]:
            raise ck.err(f"{key}[{i}]", f"duplicate name {show(n)}")
    return tuple(items)


def _version(ck: Checker, x: Any, key: str, m: Meta) -> int:
    if isinstance(x, bool) or x != SCHEMA_VERSION:
        raise ck.err(key, f"must be {SCHEMA_VERSION} (this package reads scene version "
                     f"{SCHEMA_VERSION}), got {show(x)}")
    return SCHEMA_VERSION


def _signal(ck: Checker, s: Any, key: str, m: Meta) -> Signal:
    if isinstance(s, int | float) and not isinstance(s, bool):
        return Signal("constant", {"value": ck.number(s, key, label="signal value")})
    if callable(s):
        return Signal("callable", {}, s)
    if not isinstance(s, Mapping):
        raise ck.err(key, f"must be a number, a signal table or a callable, got {show(s)}")
    kind = ck.choice(s.get("type"), f"{key}.type", tuple(SIGNAL_PARAMS), label="signal type")
    decl = SIGNAL_PARAMS[kind]
    s = ck.mapping(s, key, ("type", *decl))
    p: dict = {}
    for name, pm in decl.items():
        k = f"{key}.{name}"
        if name not in s:
            if pm.required:
                raise ck.err(k, f"{pm.label} is required for a {kind} signal")
            p[name] = pm.missing
            continue
        p[name] = ck.value(pm, s[name], k)
        if pm.kind == "vector":
            p[name] = list(p[name])
    if kind == "ramp" and not p["end"] > p["start"]:
        raise ck.err(f"{key}.end", f"ramp end time must be > start ({p['start']:g}), got "
                     f"{show(s['end'])}")
    if kind == "piecewise":
        if not p["times"] or len(p["times"]) != len(p["values"]):
            raise ck.err(f"{key}.values", f"must have one value per time ({len(p['times'])}), "
                         f"got {len(p['values'])}")
        if any(b <= a for a, b in zip(p["times"], p["times"][1:], strict=False)):
            raise ck.err(f"{key}.times", "must be strictly increasing")
    return Signal(kind, p)


#: Readers of ``custom`` values, by ``Meta.parse`` name: ``f(checker, value, key, meta)``.
CUSTOM: dict[str, Callable[[Checker, Any, str, Meta], Any]] = {
    "friction": _friction, "params": _mapping_copy, "fold": _fold, "record": _record,
    "version": _version, "signal": _signal, "joint_vertices": _identity,
    "joint_axes": _identity, "object_size": _identity, "object_mesh": _identity,
    "names": _names,
}

def _expand(cls: type, x: Any) -> Any:
    """A bare string given for a section in :data:`STRING_SHORTHANDS` as its table."""
    key = STRING_SHORTHANDS.get(cls)
    return {key: x} if key is not None and isinstance(x, str) else x


# ----------------------------------------------------------------------------- section rules
def _rule_pattern(ck: Checker, doc: dict, values: dict, key: str, index) -> None:
    given = [k for k in ("file", "library", "fold") if k in doc]
    if len(given) != 1:
        raise ck.err("pattern", f"give exactly one of file, library, fold (got "
                     f"{given or 'none'})")
    if "params" in doc and "library" not in doc:
        raise ck.err("pattern.params", "only applies to pattern.library")
    for k in ("file", "library"):
        if k in doc and not values[k]:
            raise ck.err(f"pattern.{k}", f"must be a non-empty string, got {show(doc[k])}")


def _rule_fold(ck: Checker, doc: dict, values: dict, key: str, index) -> None:
    if "model" not in doc:
        values["model"] = "spring" if "stiffness" in doc else "free"
    model = values["model"]
    extra = [k for k in ("stiffness", "kappa", "width", "rest_angle") if k in doc]
    if model == "free" and extra:
        raise ck.err(f"{key}.{extra[0]}", 'does not apply to model "free"')
    if model == "spring" and "stiffness" not in doc:
        raise ck.err(f"{key}.stiffness", 'fold stiffness is required for model "spring" '
                     '(N m/rad, >= 0)')


def _rule_joint(ck: Checker, j: dict, values: dict, key: str, index) -> None:
    if ("vertices" in j) == ("vertex" in j):
        raise ck.err(key, "give exactly one of vertex (index) or vertices (list of indices)")
    if "vertex" in j:
        verts = (ck.integer(j["vertex"], f"{key}.vertex", 0, label="joint vertex"),)
    else:
        verts = tuple(ck.integer(x, f"{key}.vertices[{i}]", 0, label="joint vertex")
                      for i, x in enumerate(ck.list(j["vertices"], f"{key}.vertices")))
    if not verts:
        raise ck.err(f"{key}.vertices", "must list at least one vertex")
    values["vertices"] = verts
    kind = values["kind"]
    axes: tuple = ()
    if kind == "slide":
        if ("axes" in j) == ("axis" in j):
            raise ck.err(key, 'a slide joint needs exactly one of axes ("xz") or axis '
                         '([ax, ay, az])')
        if "axes" in j:
            a = j["axes"]
            letters = list(a) if isinstance(a, str) else a
            if (not isinstance(letters, list) or not letters
                    or any(x not in _AXES for x in letters) or len(set(letters)) != len(letters)):
                raise ck.err(f"{key}.axes", f'must be a non-empty subset of "xyz", got {show(a)}')
            axes = tuple((x, _AXES[x]) for x in "xyz" if x in letters)
        else:
            ax = np.array(ck.vector(j["axis"], f"{key}.axis", label="slide axis"))
            n = float(np.linalg.norm(ax))
            if n < DEGENERACY_RTOL:
                raise ck.err(f"{key}.axis", f"must be a non-zero vector, got {show(j['axis'])}")
            axes = (("a", tuple((ax / n).tolist())),)
    elif "axes" in j or "axis" in j:
        raise ck.err(f"{key}.{'axes' if 'axes' in j else 'axis'}",
                     f'only applies to type "slide", not {kind!r}')
    values["axes"] = axes


def _rule_actuator(ck: Checker, a: dict, values: dict, key: str, index) -> None:
    if values["name"] is None:
        values["name"] = f"act{index}"
    elif not values["name"]:
        raise ck.err(f"{key}.name", "actuator name must be a non-empty string, got ''")
    kind = values["kind"]
    if kind == "position" and values["kp"] is None:
        raise ck.err(f"{key}.kp", "position gain is required for a position servo (N/m, > 0)")
    if kind == "velocity":
        if values["kv"] is None:
            raise ck.err(f"{key}.kv", "velocity gain is required for a velocity servo (N s/m, > 0)")
        if not values["kv"] > 0:
            raise ck.err(f"{key}.kv", f"velocity gain must be > 0, got {show(a['kv'])}")
    for k in ("kp", "kv"):
        if k in a and ((k == "kp" and kind != "position") or (k == "kv" and kind == "motor")):
            raise ck.err(f"{key}.{k}", f"does not apply to a {kind} actuator")
    for k in ("ctrlrange", "forcerange"):
        r = values[k]
        if r is not None and r[1] <= r[0]:
            raise ck.err(f"{key}.{k}", f"must be [lo, hi] with lo < hi, got {list(r)}")


_SIZES = {"sphere": (1,), "box": (3,), "capsule": (2,), "mesh": (0,)}
_SIZE_LABELS = {"sphere": "sphere radius", "box": "box half size",
                "capsule": "capsule radius / half length"}


def _rule_object(ck: Checker, o: dict, values: dict, key: str, index) -> None:
    name = values["name"]
    if name is None:
        name = values["name"] = f"object{index}"
    reserved = name in ("ground", "sheet", "world") or any(
        name.startswith(p) and name[len(p):].isdigit() for p in ("v", "face", "fold"))
    if not name or reserved:
        raise ck.err(f"{key}.name", "must be a non-empty string other than ground, sheet, "
                     f"world, v<N>, face<N>, fold<N> (names of the sheet's elements), got "
                     f"{show(name)}")
    shape = values["shape"]
    if shape == "mesh":
        if "mesh" not in o:
            raise ck.err(f"{key}.mesh", "is required for shape mesh: {vertices, faces}")
        mesh = ck.mapping(o["mesh"], f"{key}.mesh", ("vertices", "faces"))
        verts = ck.list(mesh.get("vertices", []), f"{key}.mesh.vertices")
        faces = ck.list(mesh.get("faces", []), f"{key}.mesh.faces")
        if len(verts) < 4 or len(faces) < 4:
            raise ck.err(f"{key}.mesh", "needs at least 4 vertices and 4 triangular faces")
        values["mesh_vertices"] = tuple(
            ck.vector(p, f"{key}.mesh.vertices[{k}]", lo=-1e6, hi=1e6)
            for k, p in enumerate(verts))
        values["mesh_faces"] = tuple(
            tuple(ck.integer(x, f"{key}.mesh.faces[{k}][{c}]", 0, len(verts) - 1)
                  for c, x in enumerate(ck.list(f, f"{key}.mesh.faces[{k}]")))
            for k, f in enumerate(faces))
        if any(len(f) != 3 for f in values["mesh_faces"]):
            raise ck.err(f"{key}.mesh.faces", "must be triangles (3 indices each)")
        values["size"] = ()
    else:
        if "size" not in o:
            raise ck.err(f"{key}.size", f"is required: {_SIZES[shape][0]} positive number(s)")
        values["size"] = ck.vector(o["size"], f"{key}.size", _SIZES[shape], lo=0.0, hi=1e6,
                                   lo_open=True, label=_SIZE_LABELS[shape])
        if "mesh" in o:
            raise ck.err(f"{key}.mesh", f"only applies to shape mesh, not {shape!r}")


#: Checks across the keys of one section, run after its keys are read:
#: ``f(checker, document table, values, key, index)``; may fill or change ``values``.
RULES: dict[type, Callable[..., None]] = {
    PatternSource: _rule_pattern, FoldSpec: _rule_fold, JointSpec: _rule_joint,
    ActuatorSpec: _rule_actuator, ObjectSpec: _rule_object,
}


# ----------------------------------------------------------------------------- loading
_DATA = Path(__file__).resolve().parents[2] / "data"


def builtin_scenes() -> list[str]:
    """Names of the built-in scenes (files in ``origami/data``).

    >>> "main_scene" in builtin_scenes()
    True
    """
    return sorted(p.stem for p in _DATA.glob("*.json")) + sorted(
        p.stem for p in _DATA.glob("*.toml"))


def builtin_scene_path(name: str = "main_scene") -> Path:
    """Path of a built-in scene (default: the seed paper's Fig. 1 scene).

    >>> builtin_scene_path().name
    'main_scene.json'
    """
    for suffix in (".json", ".toml"):
        p = _DATA / f"{name}{suffix}"
        if p.is_file():
            return p
    raise SceneError(f"no built-in scene {name!r}; available: {', '.join(builtin_scenes())}")


def load_scene(scene: str | os.PathLike | Mapping | Scene, *, base_dir: str | None = None,
               controls: Mapping[str, Callable[[float], float]] | None = None) -> Scene:
    """Load and validate a scene from a JSON/TOML file, a dict, or pass a Scene through.

    Parameters
    ----------
    scene : path, name, mapping or Scene
        A ``.json`` / ``.toml`` file (read by :func:`origami.documents.read_document`), the
        name of a built-in scene (:func:`builtin_scenes`, e.g. ``"main_scene"``; a file of
        that name takes precedence), a dict following the schema, or a :class:`Scene`.
    base_dir : str, optional
        Directory relative pattern paths are resolved against (default: the scene file's
        directory, or the working directory for dicts).
    controls : mapping, optional
        ``{actuator name: callable(t) -> float}`` replacing those actuators' signals
        (library use).

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        Naming the key path and the accepted range of the first wrong value.

    Examples
    --------
    >>> load_scene("main_scene").name
    'main_scene'
    >>> load_scene({"version": 2, "pattern": {"library": "x"}})
    Traceback (most recent call last):
    ...
    origami.errors.SceneError: version: must be 1 (this package reads scene version 1), got 2
    """
    if isinstance(scene, Scene):
        out = scene
    else:
        source = None
        if isinstance(scene, Mapping):
            check_depth(scene)  # a caller's dict nested past the document limit: one line
            doc = dict(scene)
        else:
            path = Path(scene)
            if (not path.is_file() and isinstance(scene, str) and path.suffix == ""
                    and scene in builtin_scenes()):
                path = builtin_scene_path(scene)
            source = str(path)
            if not path.is_file():
                raise SceneError("no such scene file (built-in scenes: "
                                 f"{', '.join(builtin_scenes())})", source=source)
            doc = read_document(path, error=SceneError)
            if base_dir is None:
                base_dir = str(path.resolve().parent)
            doc.setdefault("name", path.stem)
        out = _parse(doc, source=source, base_dir=base_dir)
    if controls:
        names = {a.name for a in out.actuators}
        for name in controls:
            if name not in names:
                raise SceneError(f"no actuator named {name!r}; actuators: {sorted(names)}",
                                 key="controls")
        acts = tuple(dataclasses.replace(a, signal=Signal("callable", {}, controls[a.name]))
                     if a.name in controls else a for a in out.actuators)
        out = dataclasses.replace(out, actuators=acts)
    return out


def _parse(doc: dict, *, source: str | None, base_dir: str | None) -> Scene:
    ck = Checker(source)
    # every option is checked before the pattern is built, so value errors are reported
    # even when the pattern cannot be
    values = parse_section(ck, Scene, doc, "")
    cp = load_pattern(ck, values["pattern_source"], base_dir)
    scene = Scene(pattern=cp, base_dir=base_dir, **values)
    _cross_check(ck, scene)
    return scene


def _cross_check(ck: Checker, scene: Scene) -> None:
    """Checks that need the pattern: indices in range, joint names, duplicate names."""
    cp = scene.pattern
    nv, ne = cp.num_vertices, cp.num_edges
    for k in scene.shape.vertices:
        if k >= nv:
            raise ck.err(f"shape.vertices.{k}", f"vertex index out of range 0..{nv - 1}")
    fold_mask = cp.edges_mask("M", "V", "U")
    for k in scene.shape.fold_angles:
        if k != "all" and (k >= ne or not fold_mask[k]):
            raise ck.err(f"shape.fold_angles.{k}", f"must be the index of a fold edge "
                         f"(M/V/U) in 0..{ne - 1}")
    for k in scene.fold_overrides:
        if k >= ne or not fold_mask[k]:
            raise ck.err(f"folds.edges.{k}", f"must be the index of a fold edge (M/V/U) in "
                         f"0..{ne - 1}")
    seen: dict[int, int] = {}
    for i, j in enumerate(scene.joints):
        for c, x in enumerate(j.vertices):
            key = f"joints[{i}].vertex" if len(j.vertices) == 1 else f"joints[{i}].vertices[{c}]"
            if x >= nv:
                raise ck.err(key, f"vertex index out of range 0..{nv - 1}, got {x}")
            if x in seen:
                raise ck.err(key, f"vertex {x} already has joints from joints[{seen[x]}]")
            seen[x] = i
    joint_names = set()
    for x in range(nv):
        kinds = [j for j in scene.joints if x in j.vertices]
        kind = kinds[0].kind if kinds else scene.default_joint
        if kind == "free":
            joint_names.update(f"v{x}_{a}" for a in "xyz")
        elif kind == "slide":
            joint_names.update(f"v{x}_{a}" for a, _ in kinds[0].axes)
    names: set[str] = set()
    for i, a in enumerate(scene.actuators):
        if a.joint not in joint_names:
            hint = ""
            if a.joint.startswith("v") and "_" in a.joint:
                hint = " (is the vertex pinned, or the axis not one of its slide joints?)"
            raise ck.err(f"actuators[{i}].joint", f"no joint named {show(a.joint)}{hint}; joints "
                         "are named v<vertex>_<axis>")
        if a.name in names:
            raise ck.err(f"actuators[{i}].name", f"duplicate actuator name {show(a.name)}")
        names.add(a.name)
    if scene.loading is not None:
        _check_loading(ck, scene)
    onames: set[str] = set()
    for i, o in enumerate(scene.objects):
        if o.name in onames:
            raise ck.err(f"objects[{i}].name", f"duplicate object name {show(o.name)}")
        onames.add(o.name)



def _check_loading(ck: Checker, scene: Scene) -> None:
    """``loading.actuators`` name actuators of the kind the mode drives, with gear 1."""
    acts = {a.name: a for a in scene.actuators}
    want = "position" if scene.loading.mode == "displacement" else "motor"
    for i, name in enumerate(scene.loading.actuators):
        k = f"loading.actuators[{i}]"
        if name not in acts:
            raise ck.err(k, f"no actuator named {show(name)}; actuators: {sorted(acts)}")
        a = acts[name]
        if a.kind != want:
            raise ck.err(k, f"actuator {show(name)} is a {a.kind} actuator; "
                         f"{scene.loading.mode} loading drives {want} actuators")
        if a.gear != 1.0:
            raise ck.err(k, f"actuator {show(name)} has gear {a.gear:g}; driven actuators "
                         "need gear 1 (the record is in joint units, m and N)")
