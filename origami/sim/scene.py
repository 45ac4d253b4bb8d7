"""Scene descriptions: a crease pattern plus everything needed to simulate it.

A scene is a versioned JSON or TOML document (``"version": 1``) loaded by
:func:`load_scene` into a frozen tree of dataclasses (:class:`Scene`).  Every value is
checked on load; a wrong one raises :class:`~origami.errors.SceneError` naming the key path
(for example ``joints[2].axis``) and the accepted range.  :func:`scene_to_dict` gives the
document back (a loaded scene round-trips through it).

Schema (version 1)
------------------
All lengths are in metres, masses in kg, angles in degrees, times in seconds.  Only
``version`` and ``pattern`` are required.

=============================  ============================================================
key                            meaning (default)
=============================  ============================================================
``version``                    schema version, must be ``1``
``name``                       free text (file stem)
``description``                free text ("")
``pattern.file``               pattern file (FOLD/SVG/...; relative to the scene file)
``pattern.library``            built-in pattern name from :mod:`origami.pattern.library`
``pattern.params``             keyword arguments of the library function (``{}``)
``pattern.fold``               inline FOLD object (``vertices_coords``, ``edges_vertices``,
                               ``edges_assignment``, optional ``faces_vertices``, ...)
``pattern.scale``              factor applied to pattern coordinates (1)
``pattern.mesh``               refinement of the face triangulation: ``{"max_area": m^2,
                               "min_angle": deg <= 30, "split_edges": true}`` (none: faces
                               split without new vertices; ``split_edges`` also subdivides
                               long pattern edges, default true)
``shape.vertices``             ``{"index": [x, y, z]}`` start positions overriding the pattern
``shape.fold_angles``          ``{"edge": deg}`` or ``{"all": deg}``: target fold angles
                               solved into a start shape by :mod:`origami.kinematics`
``shape.offset``               translation ``[x, y, z]`` applied to the start shape ([0,0,0])
``shape.euler``                rotation (degrees, xyz) applied to the start shape ([0,0,0])
``material.young``             Young's modulus E, Pa, > 0 (3e9, paper-like card)
``material.poisson``           Poisson's ratio, [0, 0.5) (0.3)
``material.thickness``         sheet thickness t, m, > 0 (3e-4)
``material.density``           mass density, kg/m^3, > 0 (800)
``material.damping``           flex (bending) damping, >= 0 (0)
``material.face_rigidity``     factor on the face bending stiffness, >= 1 (100: near-rigid
                               faces at no cost with the ``discrete`` integrator, see
                               :data:`DEFAULT_FACE_RIGIDITY`)
``material.in_plane``          ``inextensible`` (edge-length constraints, default) or
                               ``elastic`` (MuJoCo flex stretch elasticity from young,
                               poisson, thickness; see :mod:`origami.sim.build`)
``folds.default``              fold model of every fold edge (``{"model": "free"}``)
``folds.edges``                ``{"edge": {fold model}}`` per-edge overrides
fold ``model``                 ``free`` hinge, ``spring`` (E = k (theta - theta0)^2 / 2) or
                               ``continuum`` (k = kappa L / (4 w))
fold ``stiffness``             spring k, N m / rad per fold edge, >= 0 (0); ``0`` is free
fold ``kappa``, ``width``      continuum bending modulus (N m, default the sheet's
                               D = E t^3 / (12 (1 - nu^2))) and crease width w (m, default t)
fold ``rest_angle``            theta0 in degrees in [-180, 180] or ``"initial"`` (start shape)
``vertices``                   default joint of vertices not listed in ``joints``:
                               ``"free"`` (3 slide joints, default) or ``"pinned"``
``joints[i].vertices``         vertex indices (or ``joints[i].vertex``: one index)
``joints[i].type``             ``slide``, ``pinned`` or ``free``
``joints[i].axes``             for ``slide``: subset of ``"xyz"`` (e.g. ``"xz"``)
``joints[i].axis``             for ``slide``: one arbitrary axis ``[ax, ay, az]`` instead
``actuators[i].joint``         joint name ``v<vertex>_<axis>`` (``v3_z``; ``v3_a`` for an
                               arbitrary axis)
``actuators[i].name``          actuator name (``act<i>``)
``actuators[i].type``          ``position`` (servo), ``velocity`` or ``motor`` (force)
``actuators[i].kp``/``kv``     position gain N/m (required for position), velocity gain N s/m
                               (required for velocity; damping of a position servo, auto)
``actuators[i].gear``          motor gear (1)
``actuators[i].ctrlrange``     ``[lo, hi]`` control clamp (none)
``actuators[i].forcerange``    ``[lo, hi]`` force clamp in N (none)
``actuators[i].signal``        control over time (constant 0): ``{"type": "constant",
                               "value"}``, ``{"type": "ramp", "from", "to", "start",
                               "end"}``, ``{"type": "piecewise", "times", "values",
                               "interp": "linear"|"step"}``, ``{"type": "sine", "amplitude",
                               "frequency", "phase" (deg), "offset", "start"}``
``objects[i]``                 rigid body: ``name``, ``shape`` (sphere/box/capsule/mesh),
                               ``size`` (sphere [r], box half sizes [a,b,c], capsule [r, half
                               length]), ``mesh`` ({``vertices``, ``faces``}), ``mass`` (kg),
                               ``pos``, ``euler`` (deg), ``friction`` ([1, 0.005, 1e-4]),
                               ``fixed`` (false), ``rgba``
``ground``                     ``{"height": 0, "friction": [1, 0.005, 1e-4]}`` or absent
``gravity``                    ``[gx, gy, gz]`` m/s^2 ([0, 0, -9.81])
``contact.sheet``              the sheet collides with the ground and objects (true)
``contact.self_collision``     ``none``, ``auto``, ``narrow``, ``bvh``, ``sap`` (none)
``contact.radius``             sheet collision radius, m (max(t / 2, 1e-3 * sheet size))
``sim.duration``               simulated time, s, > 0 (1)
``sim.timestep``               step, s, or ``"auto"`` (derived, see :mod:`origami.sim.build`)
``sim.integrator``             ``discrete`` (default), ``euler`` or ``rk4`` (explicit: the
                               derived step resolves face bending; ``implicit`` and
                               ``implicitfast`` are rejected by MuJoCo 4 for flex elasticity)
``sim.solver``                 ``CG`` (default) or ``Newton``
``sim.layout``                 ``single`` flex over the sheet (default) or ``per_face``
``sim.iterations``             constraint solver iterations (100)
``sim.record``                 any of ``positions fold_angles strain flatness contacts
                               energy objects ctrl`` (all)
``sim.record_rate``            samples per second of simulated time (100)
``sim.max_strain``             edge strain that counts as instability (0.05)
``sim.max_speed``              vertex speed (m/s) that counts as instability (auto)
=============================  ============================================================

Examples
--------
>>> scene = load_scene({"version": 1, "pattern": {"fold": {
...     "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
...     "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
...     "edges_assignment": ["B", "B", "B", "B", "V"],
...     "faces_vertices": [[0, 1, 2], [0, 2, 3]]}},
...     "joints": [{"vertices": [0, 2], "type": "pinned"}]})
>>> scene.pattern.num_vertices, scene.joints[0].kind
(4, 'pinned')
>>> load_scene({"version": 1, "pattern": {"library": "x"}, "sim": {"timestep": -1}})
Traceback (most recent call last):
...
origami.errors.SceneError: sim.timestep: must be a number > 0 or "auto", got -1
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from origami.errors import PatternError, SceneError
from origami.pattern.model import CreasePattern

__all__ = [
    "ActuatorSpec",
    "ContactSpec",
    "DEFAULT_FACE_RIGIDITY",
    "FoldSpec",
    "GroundSpec",
    "JointSpec",
    "MaterialSpec",
    "ObjectSpec",
    "PatternSource",
    "RECORDABLE",
    "Scene",
    "ShapeSpec",
    "Signal",
    "SimOptions",
    "builtin_scene_path",
    "builtin_scenes",
    "load_scene",
    "scene_to_dict",
]

SCHEMA_VERSION = 1
#: Quantities :func:`origami.sim.run.simulate` can record.
RECORDABLE = ("positions", "fold_angles", "strain", "flatness", "contacts", "energy", "objects",
              "ctrl")
#: A unit square folded along its diagonal (used in examples and tests).
_SQUARE_FOLD = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
#: Default factor on the faces' bending stiffness (``material.face_rigidity``).  Ideal
#: origami has rigid faces; with the sheet's own plate stiffness (factor 1) a 3 x 3 Miura
#: pushed at a corner vertex by a servo bends its faces and misses rigid theory by 4.47
#: degrees (10: 0.46, 100: 0.066, 1000: 0.013, 10000: 0.011; fold-driven sheets are within
#: 0.01 degree at any factor).  With the default ``discrete`` integrator stiffer faces cost
#: nothing measurable: the derived step is unchanged (face bending is integrated
#: implicitly), steps/s of a 100-vertex Miura sheet are equal within the machine's noise
#: (1.7k-2.8k for factors 1..10000) and it stays stable at 10 ms.  The explicit integrators
#: pay: their derived step resolves face bending and shrinks as 1 / sqrt(factor) (euler:
#: 2e-4 s at 1, 2e-5 s at 100, 1e-5 s at 1000).  100 is the default: near-rigid faces
#: (0.066 degree on the servo-driven Miura, well inside the 0.5 degree validation bounds)
#: while face bending stays a separate scale between the mechanisms and the edge
#: stretching, which the soft-mode analysis (:mod:`origami.sim.modes`) relies on: the
#: largest bending eigenvalue of a flat Miura 2 x 2 is 8.6e-4 of the stretching one at 100
#: but 8.6e-3 at 1000 (it grows with the factor).  The main scene sets 1000.  Measured by
#: ``benchmarks/bench_sim.py`` (face rigidity section).
DEFAULT_FACE_RIGIDITY = 100.0


# ----------------------------------------------------------------------------- signals
@dataclasses.dataclass(frozen=True)
class Signal:
    """A control signal u(t).

    Parameters
    ----------
    kind : {"constant", "ramp", "piecewise", "sine", "callable"}
    params : dict
        ``value``; ``from, to, start, end``; ``times, values, interp``;
        ``amplitude, frequency, phase (deg), offset, start``.
    func : callable, optional
        For ``kind="callable"`` (library use only): ``func(t) -> float``.

    Examples
    --------
    >>> Signal("ramp", {"from": 0.0, "to": 1.0, "start": 1.0, "end": 3.0})(2.0)
    0.5
    >>> Signal("piecewise", {"times": [0, 1], "values": [0, 2], "interp": "linear"})(0.25)
    0.5
    >>> round(Signal("sine", {"amplitude": 2.0, "frequency": 0.25})(1.0), 12)
    2.0
    """

    kind: str
    params: dict = dataclasses.field(default_factory=dict)
    func: Callable[[float], float] | None = dataclasses.field(default=None, compare=False)

    def __call__(self, t: float) -> float:
        p = self.params
        if self.kind == "constant":
            return float(p.get("value", 0.0))
        if self.kind == "ramp":
            t0, t1 = float(p.get("start", 0.0)), float(p["end"])
            a, b = float(p.get("from", 0.0)), float(p["to"])
            if t <= t0:
                return a
            if t >= t1:
                return b
            return a + (b - a) * (t - t0) / (t1 - t0)
        if self.kind == "piecewise":
            times, values = p["times"], p["values"]
            if p.get("interp", "linear") == "step":
                k = int(np.searchsorted(times, t, side="right")) - 1
                return float(values[max(k, 0)])
            return float(np.interp(t, times, values))
        if self.kind == "sine":
            start = float(p.get("start", 0.0))
            if t < start:
                return float(p.get("offset", 0.0))
            w = 2.0 * math.pi * float(p["frequency"])
            return float(p.get("offset", 0.0)) + float(p["amplitude"]) * math.sin(
                w * (t - start) + math.radians(float(p.get("phase", 0.0))))
        if self.kind == "callable":
            return float(self.func(t))
        raise SceneError(f"unknown signal type {self.kind!r}")


# ----------------------------------------------------------------------------- dataclasses
@dataclasses.dataclass(frozen=True)
class PatternSource:
    """Where the pattern came from: a file, a library name + params, or inline FOLD."""

    file: str | None = None
    library: str | None = None
    params: dict = dataclasses.field(default_factory=dict)
    fold: dict | None = None
    scale: float = 1.0
    mesh: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class ShapeSpec:
    """The 3D start shape: vertex overrides, target fold angles, a rigid transform."""

    vertices: dict = dataclasses.field(default_factory=dict)  # int -> (3,) tuple
    fold_angles: dict = dataclasses.field(default_factory=dict)  # int | "all" -> degrees
    offset: tuple = (0.0, 0.0, 0.0)
    euler: tuple = (0.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class MaterialSpec:
    """Sheet material (SI units)."""

    young: float = 3e9
    poisson: float = 0.3
    thickness: float = 3e-4
    density: float = 800.0
    damping: float = 0.0
    face_rigidity: float = DEFAULT_FACE_RIGIDITY
    in_plane: str = "inextensible"

    @property
    def bending_rigidity(self) -> float:
        """Plate bending rigidity D = E t^3 / (12 (1 - nu^2)) in N m.

        >>> round(MaterialSpec(young=12e9, poisson=0.0, thickness=1e-3).bending_rigidity, 9)
        1.0
        """
        return self.young * self.thickness**3 / (12.0 * (1.0 - self.poisson**2))


@dataclasses.dataclass(frozen=True)
class FoldSpec:
    """Mechanics of a fold edge.

    ``model`` is ``"free"``, ``"spring"`` (``stiffness`` k in N m/rad) or ``"continuum"``
    (k = kappa L / (4 w)); ``rest_angle`` is in degrees or None for the start shape's angle.
    """

    model: str = "free"
    stiffness: float = 0.0
    kappa: float | None = None
    width: float | None = None
    rest_angle: float | None = None

    def edge_stiffness(self, length: float, material: MaterialSpec) -> float:
        """Torsional stiffness (N m/rad) of a fold edge of the given length.

        >>> FoldSpec("continuum", kappa=2.0, width=0.5).edge_stiffness(1.0, MaterialSpec())
        1.0
        >>> FoldSpec("free").edge_stiffness(1.0, MaterialSpec())
        0.0
        """
        if self.model == "free":
            return 0.0
        if self.model == "spring":
            return float(self.stiffness)
        kappa = material.bending_rigidity if self.kappa is None else self.kappa
        width = material.thickness if self.width is None else self.width
        return float(kappa * length / (4.0 * width))


@dataclasses.dataclass(frozen=True)
class JointSpec:
    """Joints of some vertices: ``kind`` slide (on ``axes``), pinned or free."""

    vertices: tuple
    kind: str
    axes: tuple = ()  # tuple of (name, (ax, ay, az))


@dataclasses.dataclass(frozen=True)
class ActuatorSpec:
    """An actuator on a vertex slide joint with its control signal."""

    name: str
    joint: str
    kind: str
    kp: float | None = None
    kv: float | None = None
    gear: float = 1.0
    ctrlrange: tuple | None = None
    forcerange: tuple | None = None
    signal: Signal = Signal("constant", {"value": 0.0})


@dataclasses.dataclass(frozen=True)
class ObjectSpec:
    """A rigid object."""

    name: str
    shape: str
    size: tuple
    mass: float
    pos: tuple
    euler: tuple = (0.0, 0.0, 0.0)
    friction: tuple = (1.0, 0.005, 1e-4)
    fixed: bool = False
    rgba: tuple = (0.8, 0.3, 0.2, 1.0)
    mesh_vertices: tuple | None = None
    mesh_faces: tuple | None = None


@dataclasses.dataclass(frozen=True)
class GroundSpec:
    """A ground plane z = height."""

    height: float = 0.0
    friction: tuple = (1.0, 0.005, 1e-4)


@dataclasses.dataclass(frozen=True)
class ContactSpec:
    """Sheet contact settings."""

    sheet: bool = True
    self_collision: str = "none"
    radius: float | None = None


@dataclasses.dataclass(frozen=True)
class SimOptions:
    """Simulation options; ``timestep=None`` means derived from the scene."""

    duration: float = 1.0
    timestep: float | None = None
    integrator: str = "discrete"
    solver: str = "CG"
    layout: str = "single"
    iterations: int = 100
    record: tuple = RECORDABLE
    record_rate: float = 100.0
    max_strain: float = 0.05
    max_speed: float | None = None


@dataclasses.dataclass(frozen=True)
class Scene:
    """A validated scene (see the module docstring for the schema).

    ``pattern`` is the loaded crease pattern (flat reference); ``pattern_source`` says where
    it came from; ``base_dir`` resolves relative paths.
    """

    pattern: CreasePattern = dataclasses.field(compare=False)
    pattern_source: PatternSource = PatternSource()
    name: str = "scene"
    description: str = ""
    shape: ShapeSpec = ShapeSpec()
    material: MaterialSpec = MaterialSpec()
    folds: FoldSpec = FoldSpec()
    fold_overrides: dict = dataclasses.field(default_factory=dict)  # edge -> FoldSpec
    default_joint: str = "free"
    joints: tuple = ()
    actuators: tuple = ()
    objects: tuple = ()
    ground: GroundSpec | None = None
    gravity: tuple = (0.0, 0.0, -9.81)
    contact: ContactSpec = ContactSpec()
    sim: SimOptions = SimOptions()
    base_dir: str | None = dataclasses.field(default=None, compare=False)
    version: int = SCHEMA_VERSION

    def fold_spec(self, edge: int) -> FoldSpec:
        """The fold model of pattern edge ``edge`` (override or default)."""
        return self.fold_overrides.get(int(edge), self.folds)

    def replace(self, **changes: Any) -> Scene:
        """A copy with some fields replaced; ``sim=dict(...)`` replaces sim options.

        >>> s = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}})
        >>> s.replace(sim={"duration": 2.0}).sim.duration
        2.0
        """
        for key in ("sim", "material", "contact", "shape"):
            if isinstance(changes.get(key), Mapping):
                changes[key] = dataclasses.replace(getattr(self, key), **changes[key])
        return dataclasses.replace(self, **changes)


# ----------------------------------------------------------------------------- validation
class _V:
    """Small validation helpers producing SceneError with key paths."""

    def __init__(self, source: str | None):
        self.source = source

    def err(self, key: str, msg: str) -> SceneError:
        return SceneError(msg, key=key, source=self.source)

    def mapping(self, x: Any, key: str, allowed: tuple) -> dict:
        if not isinstance(x, Mapping):
            raise self.err(key, f"must be a table/object, got {type(x).__name__}")
        for k in x:
            if k not in allowed:
                raise self.err(
                    f"{key}.{k}" if key else str(k),
                    f"unknown key; accepted keys: {', '.join(allowed)}",
                )
        return dict(x)

    def number(self, x: Any, key: str, lo: float | None = None, hi: float | None = None, *,
               lo_open: bool = False, hi_open: bool = False) -> float:
        rng = _range_text(lo, hi, lo_open, hi_open)
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise self.err(key, f"must be a number {rng}, got {x!r}".rstrip())
        v = float(x)
        bad = not math.isfinite(v)
        if lo is not None:
            bad |= v <= lo if lo_open else v < lo
        if hi is not None:
            bad |= v >= hi if hi_open else v > hi
        if bad:
            raise self.err(key, f"must be a number {rng}, got {x!r}".rstrip())
        return v

    def integer(self, x: Any, key: str, lo: int | None = None, hi: int | None = None) -> int:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or float(x) != int(x):
            raise self.err(key, f"must be an integer {_range_text(lo, hi)}, got {x!r}".rstrip())
        v = int(x)
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise self.err(key, f"must be an integer {_range_text(lo, hi)}, got {x!r}".rstrip())
        return v

    def choice(self, x: Any, key: str, options: tuple, *, fold_case: bool = False) -> str:
        if isinstance(x, str):
            for o in options:
                if x == o or (fold_case and x.lower() == o.lower()):
                    return o
        raise self.err(key, f"must be one of {', '.join(map(repr, options))}, got {x!r}")

    def vector(self, x: Any, key: str, n: int | tuple = 3, *, lo=None, hi=None,
               lo_open=False) -> tuple:
        sizes = (n,) if isinstance(n, int) else n
        if not isinstance(x, (list, tuple)) or len(x) not in sizes:
            want = " or ".join(str(s) for s in sizes)
            raise self.err(key, f"must be a list of {want} numbers, got {x!r}")
        return tuple(self.number(v, f"{key}[{i}]", lo, hi, lo_open=lo_open)
                     for i, v in enumerate(x))

    def boolean(self, x: Any, key: str) -> bool:
        if not isinstance(x, bool):
            raise self.err(key, f"must be true or false, got {x!r}")
        return x


def _range_text(lo, hi, lo_open=False, hi_open=False) -> str:
    if lo is None and hi is None:
        return ""
    if hi is None:
        return f"{'>' if lo_open else '>='} {lo:g}"
    if lo is None:
        return f"{'<' if hi_open else '<='} {hi:g}"
    return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def _read_document(path: Path) -> dict:
    text = path.read_text(encoding="utf-8")
    suffix = path.suffix.lower()
    try:
        if suffix == ".toml":
            import tomllib

            return tomllib.loads(text)
        return json.loads(text)
    except (ValueError, json.JSONDecodeError) as exc:
        raise SceneError(f"not valid {'TOML' if suffix == '.toml' else 'JSON'}: {exc}",
                         source=str(path)) from None


def load_scene(scene: str | os.PathLike | Mapping | Scene, *, base_dir: str | None = None,
               controls: Mapping[str, Callable[[float], float]] | None = None) -> Scene:
    """Load and validate a scene from a JSON/TOML file, a dict, or pass a Scene through.

    Parameters
    ----------
    scene : path, name, mapping or Scene
        A ``.json`` / ``.toml`` file, the name of a built-in scene (:func:`builtin_scenes`,
        e.g. ``"main_scene"``; a file of that name takes precedence), a dict following the
        schema, or a :class:`Scene`.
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
            doc = _read_document(path)
            if base_dir is None:
                base_dir = str(path.resolve().parent)
            doc.setdefault("name", path.stem)
        out = _parse(doc, source=source, base_dir=base_dir)
    if controls:
        names = {a.name for a in out.actuators}
        acts = []
        for name in controls:
            if name not in names:
                raise SceneError(f"no actuator named {name!r}; actuators: {sorted(names)}",
                                 key="controls")
        for a in out.actuators:
            if a.name in controls:
                a = dataclasses.replace(a, signal=Signal("callable", {}, controls[a.name]))
            acts.append(a)
        out = dataclasses.replace(out, actuators=tuple(acts))
    return out


_TOP = ("version", "name", "pattern", "shape", "material", "folds", "vertices", "joints",
        "actuators", "objects", "ground", "gravity", "contact", "sim", "description")


def _parse(doc: dict, *, source: str | None, base_dir: str | None) -> Scene:
    v = _V(source)
    doc = v.mapping(doc, "", _TOP)
    if "version" not in doc:
        raise v.err("version", f"is required (use {SCHEMA_VERSION})")
    if doc["version"] != SCHEMA_VERSION or isinstance(doc["version"], bool):
        raise v.err("version", f"must be {SCHEMA_VERSION} (this package reads scene version "
                    f"{SCHEMA_VERSION}), got {doc['version']!r}")
    name = doc.get("name", "scene")
    if not isinstance(name, str):
        raise v.err("name", f"must be a string, got {name!r}")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise v.err("description", f"must be a string, got {description!r}")
    if "pattern" not in doc:
        raise v.err("pattern", "is required: {file = ...}, {library = ...} or {fold = {...}}")
    # options are validated before the pattern is built so that value errors are reported
    # even when the pattern library is unavailable.
    material = _parse_material(v, doc.get("material", {}))
    folds, fold_over = _parse_folds(v, doc.get("folds", {}))
    default_joint = v.choice(doc.get("vertices", "free"), "vertices", ("free", "pinned"))
    joints = tuple(_parse_joint(v, j, f"joints[{i}]")
                   for i, j in enumerate(_list(v, doc.get("joints", []), "joints")))
    actuators = tuple(_parse_actuator(v, a, f"actuators[{i}]", i)
                      for i, a in enumerate(_list(v, doc.get("actuators", []), "actuators")))
    objects = tuple(_parse_object(v, o, f"objects[{i}]", i)
                    for i, o in enumerate(_list(v, doc.get("objects", []), "objects")))
    ground = None
    if doc.get("ground") not in (None, False):
        g = {} if doc["ground"] is True else v.mapping(doc["ground"], "ground",
                                                       ("height", "friction"))
        ground = GroundSpec(
            height=v.number(g.get("height", 0.0), "ground.height"),
            friction=_friction(v, g.get("friction", GroundSpec.friction), "ground.friction"),
        )
    gravity = v.vector(doc.get("gravity", [0.0, 0.0, -9.81]), "gravity")
    contact = _parse_contact(v, doc.get("contact", {}))
    sim = _parse_sim(v, doc.get("sim", {}))
    shape = _parse_shape(v, doc.get("shape", {}))
    src = _parse_pattern_source(v, doc["pattern"])
    cp = _load_pattern(v, src, base_dir)
    scene = Scene(
        pattern=cp, pattern_source=src, name=name, description=description, shape=shape,
        material=material, folds=folds, fold_overrides=fold_over, default_joint=default_joint,
        joints=joints, actuators=actuators, objects=objects, ground=ground, gravity=gravity,
        contact=contact, sim=sim, base_dir=base_dir,
    )
    _cross_check(v, scene)
    return scene


def _list(v: _V, x: Any, key: str) -> list:
    if not isinstance(x, (list, tuple)):
        raise v.err(key, f"must be a list, got {type(x).__name__}")
    return list(x)


def _friction(v: _V, x: Any, key: str) -> tuple:
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        x = [x, 0.005, 1e-4]
    return v.vector(x, key, (1, 2, 3), lo=0.0)


def _parse_pattern_source(v: _V, p: Any) -> PatternSource:
    if isinstance(p, str):
        p = {"file": p}
    p = v.mapping(p, "pattern", ("file", "library", "params", "fold", "scale", "mesh"))
    given = [k for k in ("file", "library", "fold") if k in p]
    if len(given) != 1:
        raise v.err("pattern", f"give exactly one of file, library, fold (got {given or 'none'})")
    params = p.get("params", {})
    if not isinstance(params, Mapping):
        raise v.err("pattern.params", f"must be a table/object, got {params!r}")
    if "params" in p and "library" not in p:
        raise v.err("pattern.params", "only applies to pattern.library")
    for k in ("file", "library"):
        if k in p and not (isinstance(p[k], str) and p[k]):
            raise v.err(f"pattern.{k}", f"must be a non-empty string, got {p[k]!r}")
    if "fold" in p and not isinstance(p["fold"], Mapping):
        raise v.err("pattern.fold", "must be a FOLD object (vertices_coords, edges_vertices, ...)")
    scale = v.number(p.get("scale", 1.0), "pattern.scale", 0.0, lo_open=True)
    mesh = v.mapping(p.get("mesh", {}), "pattern.mesh", ("max_area", "min_angle",
                                                         "split_edges"))
    if "split_edges" in mesh:
        mesh["split_edges"] = v.boolean(mesh["split_edges"], "pattern.mesh.split_edges")
    if "max_area" in mesh:
        mesh["max_area"] = v.number(mesh["max_area"], "pattern.mesh.max_area", 0.0,
                                    lo_open=True)
    if "min_angle" in mesh:
        mesh["min_angle"] = v.number(mesh["min_angle"], "pattern.mesh.min_angle", 0.0, 30.0,
                                     lo_open=True)
    return PatternSource(file=p.get("file"), library=p.get("library"), params=dict(params),
                         fold=dict(p["fold"]) if "fold" in p else None, scale=scale,
                         mesh=mesh)


def _load_pattern(v: _V, src: PatternSource, base_dir: str | None) -> CreasePattern:
    try:
        if src.file is not None:
            path = Path(src.file)
            if not path.is_absolute():
                path = Path(base_dir or ".") / path
            if not path.is_file():
                raise v.err("pattern.file", f"no such file: {path}")
            from origami.pattern import io as pio

            cp = pio.load(str(path))
        elif src.library is not None:
            from origami.pattern.library import LIBRARY

            func = LIBRARY.get(src.library)
            if func is None:
                raise v.err("pattern.library", f"unknown pattern {src.library!r}; available: "
                            f"{', '.join(sorted(LIBRARY))}")
            try:
                cp = func(**src.params)
            except TypeError as exc:
                raise v.err("pattern.params",
                            f"wrong parameters for {src.library}: {exc}") from None
        else:
            cp = _fold_dict_to_pattern(v, src.fold)
    except PatternError as exc:
        raise v.err("pattern", str(exc)) from None
    if src.scale != 1.0:
        cp = cp.replace(vertices_coords=cp.vertices_coords * src.scale)
    if cp.faces_vertices is None:
        try:
            from origami.pattern.faces import with_faces
        except ImportError:
            raise v.err("pattern", "the pattern has no faces_vertices and origami.pattern.faces "
                        "is unavailable to compute them") from None
        cp = with_faces(cp)
    return cp


def _fold_dict_to_pattern(v: _V, fold: dict) -> CreasePattern:
    try:
        from origami.pattern.fold_io import fold_to_pattern

        return fold_to_pattern(fold)
    except ImportError:
        pass
    for k in ("vertices_coords", "edges_vertices", "edges_assignment"):
        if k not in fold:
            raise v.err(f"pattern.fold.{k}", "is required")
    return CreasePattern(fold["vertices_coords"], fold["edges_vertices"],
                         fold["edges_assignment"], fold.get("edges_foldAngle"),
                         fold.get("faces_vertices"), source="pattern.fold")


def _parse_shape(v: _V, s: Any) -> ShapeSpec:
    s = v.mapping(s, "shape", ("vertices", "fold_angles", "offset", "euler"))
    verts = {}
    for k, x in v.mapping(s.get("vertices", {}), "shape.vertices",
                          tuple(s.get("vertices", {}) or ())).items():
        idx = _index_key(v, k, "shape.vertices")
        verts[idx] = v.vector(x, f"shape.vertices.{k}")
    angles: dict = {}
    for k, x in v.mapping(s.get("fold_angles", {}), "shape.fold_angles",
                          tuple(s.get("fold_angles", {}) or ())).items():
        key = "all" if k == "all" else _index_key(v, k, "shape.fold_angles")
        angles[key] = v.number(x, f"shape.fold_angles.{k}", -180.0, 180.0)
    return ShapeSpec(vertices=verts, fold_angles=angles,
                     offset=v.vector(s.get("offset", [0, 0, 0]), "shape.offset"),
                     euler=v.vector(s.get("euler", [0, 0, 0]), "shape.euler"))


def _index_key(v: _V, k: Any, key: str) -> int:
    try:
        i = int(k)
    except (TypeError, ValueError):
        raise v.err(f"{key}.{k}", "keys must be integer indices") from None
    if i < 0 or str(i) != str(k).strip():
        raise v.err(f"{key}.{k}", "keys must be non-negative integer indices")
    return i


def _parse_material(v: _V, m: Any) -> MaterialSpec:
    m = v.mapping(m, "material", ("young", "poisson", "thickness", "density", "damping",
                                  "face_rigidity", "in_plane"))
    d = MaterialSpec()
    return MaterialSpec(
        young=v.number(m.get("young", d.young), "material.young", 0.0, 1e13, lo_open=True),
        poisson=v.number(m.get("poisson", d.poisson), "material.poisson", 0.0, 0.5,
                         hi_open=True),
        thickness=v.number(m.get("thickness", d.thickness), "material.thickness", 0.0, 1.0,
                           lo_open=True),
        density=v.number(m.get("density", d.density), "material.density", 0.0, 1e5,
                         lo_open=True),
        damping=v.number(m.get("damping", d.damping), "material.damping", 0.0),
        face_rigidity=v.number(m.get("face_rigidity", d.face_rigidity),
                               "material.face_rigidity", 1.0, 1e6),
        in_plane=v.choice(m.get("in_plane", d.in_plane), "material.in_plane",
                          ("inextensible", "elastic")),
    )


def _parse_fold(v: _V, f: Any, key: str) -> FoldSpec:
    if isinstance(f, str):
        f = {"model": f}
    f = v.mapping(f, key, ("model", "stiffness", "kappa", "width", "rest_angle"))
    model = v.choice(f.get("model", "spring" if "stiffness" in f else "free"), f"{key}.model",
                     ("free", "spring", "continuum"))
    if model == "free" and any(k in f for k in ("stiffness", "kappa", "width", "rest_angle")):
        extra = [k for k in ("stiffness", "kappa", "width", "rest_angle") if k in f]
        raise v.err(f"{key}.{extra[0]}", 'does not apply to model "free"')
    if model == "spring" and "stiffness" not in f:
        raise v.err(f"{key}.stiffness", 'is required for model "spring" (N m/rad, >= 0)')
    rest = f.get("rest_angle", "initial")
    rest_val = None if rest == "initial" else v.number(rest, f"{key}.rest_angle", -180.0, 180.0)
    return FoldSpec(
        model=model,
        stiffness=v.number(f.get("stiffness", 0.0), f"{key}.stiffness", 0.0, 1e6),
        kappa=(v.number(f["kappa"], f"{key}.kappa", 0.0, lo_open=True) if "kappa" in f
               else None),
        width=(v.number(f["width"], f"{key}.width", 0.0, lo_open=True) if "width" in f
               else None),
        rest_angle=rest_val,
    )


def _parse_folds(v: _V, f: Any) -> tuple[FoldSpec, dict]:
    f = v.mapping(f, "folds", ("default", "edges"))
    default = _parse_fold(v, f.get("default", {}), "folds.default")
    over = {}
    edges = f.get("edges", {})
    for k, x in v.mapping(edges, "folds.edges", tuple(edges) if isinstance(edges, Mapping)
                          else ()).items():
        over[_index_key(v, k, "folds.edges")] = _parse_fold(v, x, f"folds.edges.{k}")
    return default, over


def _parse_joint(v: _V, j: Any, key: str) -> JointSpec:
    j = v.mapping(j, key, ("vertices", "vertex", "type", "axes", "axis"))
    if ("vertices" in j) == ("vertex" in j):
        raise v.err(key, "give exactly one of vertex (index) or vertices (list of indices)")
    raw = [j["vertex"]] if "vertex" in j else _list(v, j["vertices"], f"{key}.vertices")
    name = "vertex" if "vertex" in j else "vertices"
    verts = tuple(v.integer(x, f"{key}.{name}" if name == "vertex" else f"{key}.vertices[{i}]",
                            0) for i, x in enumerate(raw))
    if not verts:
        raise v.err(f"{key}.vertices", "must list at least one vertex")
    kind = v.choice(j.get("type", "slide"), f"{key}.type", ("slide", "pinned", "free"))
    axes: tuple = ()
    if kind == "slide":
        if ("axes" in j) == ("axis" in j):
            raise v.err(key, 'a slide joint needs exactly one of axes ("xz") or axis ([ax, ay, '
                        'az])')
        if "axes" in j:
            a = j["axes"]
            letters = list(a) if isinstance(a, str) else a
            if (not isinstance(letters, list) or not letters
                    or any(x not in _AXES for x in letters) or len(set(letters)) != len(letters)):
                raise v.err(f"{key}.axes", f'must be a non-empty subset of "xyz", got {a!r}')
            axes = tuple((x, _AXES[x]) for x in "xyz" if x in letters)
        else:
            ax = np.array(v.vector(j["axis"], f"{key}.axis"))
            n = float(np.linalg.norm(ax))
            if n < 1e-12:
                raise v.err(f"{key}.axis", f"must be a non-zero vector, got {j['axis']!r}")
            axes = (("a", tuple((ax / n).tolist())),)
    elif "axes" in j or "axis" in j:
        raise v.err(f"{key}.{'axes' if 'axes' in j else 'axis'}",
                    f'only applies to type "slide", not {kind!r}')
    return JointSpec(vertices=verts, kind=kind, axes=axes)


def _parse_signal(v: _V, s: Any, key: str) -> Signal:
    if isinstance(s, (int, float)) and not isinstance(s, bool):
        return Signal("constant", {"value": v.number(s, key)})
    if callable(s):
        return Signal("callable", {}, s)
    keys = {"constant": ("type", "value"),
            "ramp": ("type", "from", "to", "start", "end"),
            "piecewise": ("type", "times", "values", "interp"),
            "sine": ("type", "amplitude", "frequency", "phase", "offset", "start")}
    if not isinstance(s, Mapping):
        raise v.err(key, f"must be a number, a signal table or a callable, got {s!r}")
    kind = v.choice(s.get("type"), f"{key}.type", tuple(keys))
    s = v.mapping(s, key, keys[kind])
    p: dict = {}
    if kind == "constant":
        p["value"] = v.number(s.get("value", 0.0), f"{key}.value")
    elif kind == "ramp":
        for k in ("to", "end"):
            if k not in s:
                raise v.err(f"{key}.{k}", "is required for a ramp")
        p["from"] = v.number(s.get("from", 0.0), f"{key}.from")
        p["to"] = v.number(s["to"], f"{key}.to")
        p["start"] = v.number(s.get("start", 0.0), f"{key}.start", 0.0)
        p["end"] = v.number(s["end"], f"{key}.end", p["start"], lo_open=True)
    elif kind == "piecewise":
        for k in ("times", "values"):
            if k not in s:
                raise v.err(f"{key}.{k}", "is required for a piecewise signal")
        times = _list(v, s["times"], f"{key}.times")
        values = _list(v, s["values"], f"{key}.values")
        if not times or len(times) != len(values):
            raise v.err(f"{key}.values", f"must have one value per time ({len(times)}), got "
                        f"{len(values)}")
        p["times"] = [v.number(t, f"{key}.times[{i}]", 0.0) for i, t in enumerate(times)]
        if any(b <= a for a, b in zip(p["times"], p["times"][1:], strict=False)):
            raise v.err(f"{key}.times", "must be strictly increasing")
        p["values"] = [v.number(x, f"{key}.values[{i}]") for i, x in enumerate(values)]
        p["interp"] = v.choice(s.get("interp", "linear"), f"{key}.interp", ("linear", "step"))
    else:
        for k in ("amplitude", "frequency"):
            if k not in s:
                raise v.err(f"{key}.{k}", "is required for a sine signal")
        p["amplitude"] = v.number(s["amplitude"], f"{key}.amplitude")
        p["frequency"] = v.number(s["frequency"], f"{key}.frequency", 0.0)
        p["phase"] = v.number(s.get("phase", 0.0), f"{key}.phase")
        p["offset"] = v.number(s.get("offset", 0.0), f"{key}.offset")
        p["start"] = v.number(s.get("start", 0.0), f"{key}.start", 0.0)
    return Signal(kind, p)


def _parse_actuator(v: _V, a: Any, key: str, i: int) -> ActuatorSpec:
    a = v.mapping(a, key, ("name", "joint", "type", "kp", "kv", "gear", "ctrlrange",
                           "forcerange", "signal"))
    if "joint" not in a or not isinstance(a["joint"], str):
        raise v.err(f"{key}.joint", 'is required: a joint name such as "v3_z"')
    name = a.get("name", f"act{i}")
    if not isinstance(name, str) or not name:
        raise v.err(f"{key}.name", f"must be a non-empty string, got {name!r}")
    kind = v.choice(a.get("type", "position"), f"{key}.type", ("position", "velocity", "motor"))
    kp = kv = None
    if kind == "position":
        if "kp" not in a:
            raise v.err(f"{key}.kp", "is required for a position servo (N/m, > 0)")
        kp = v.number(a["kp"], f"{key}.kp", 0.0, lo_open=True)
        kv = v.number(a["kv"], f"{key}.kv", 0.0) if "kv" in a else None
    elif kind == "velocity":
        if "kv" not in a:
            raise v.err(f"{key}.kv", "is required for a velocity servo (N s/m, > 0)")
        kv = v.number(a["kv"], f"{key}.kv", 0.0, lo_open=True)
    for k in ("kp", "kv"):
        if k in a and ((k == "kp" and kind != "position") or (k == "kv" and kind == "motor")):
            raise v.err(f"{key}.{k}", f"does not apply to a {kind} actuator")
    ranges = {}
    for k in ("ctrlrange", "forcerange"):
        if k in a:
            r = v.vector(a[k], f"{key}.{k}", 2)
            if r[1] <= r[0]:
                raise v.err(f"{key}.{k}", f"must be [lo, hi] with lo < hi, got {list(r)}")
            ranges[k] = r
    signal = _parse_signal(v, a.get("signal", 0.0), f"{key}.signal")
    return ActuatorSpec(name=name, joint=a["joint"], kind=kind, kp=kp, kv=kv,
                        gear=v.number(a.get("gear", 1.0), f"{key}.gear"),
                        ctrlrange=ranges.get("ctrlrange"), forcerange=ranges.get("forcerange"),
                        signal=signal)


_SIZES = {"sphere": (1,), "box": (3,), "capsule": (2,), "mesh": (0,)}


def _parse_object(v: _V, o: Any, key: str, i: int) -> ObjectSpec:
    o = v.mapping(o, key, ("name", "shape", "size", "mesh", "mass", "pos", "euler", "friction",
                           "fixed", "rgba"))
    shape = v.choice(o.get("shape"), f"{key}.shape", tuple(_SIZES))
    name = o.get("name", f"object{i}")
    reserved = isinstance(name, str) and (
        name in ("ground", "sheet", "world")
        or any(name.startswith(p) and name[len(p):].isdigit() for p in ("v", "face", "fold")))
    if not isinstance(name, str) or not name or reserved:
        raise v.err(f"{key}.name", "must be a non-empty string other than ground, sheet, world, "
                    f"v<N>, face<N>, fold<N> (names of the sheet's elements), got {name!r}")
    size: tuple = ()
    mv = mf = None
    if shape == "mesh":
        if "mesh" not in o:
            raise v.err(f"{key}.mesh", "is required for shape mesh: {vertices, faces}")
        mesh = v.mapping(o["mesh"], f"{key}.mesh", ("vertices", "faces"))
        verts = _list(v, mesh.get("vertices", []), f"{key}.mesh.vertices")
        faces = _list(v, mesh.get("faces", []), f"{key}.mesh.faces")
        if len(verts) < 4 or len(faces) < 4:
            raise v.err(f"{key}.mesh", "needs at least 4 vertices and 4 triangular faces")
        mv = tuple(v.vector(p, f"{key}.mesh.vertices[{k}]") for k, p in enumerate(verts))
        mf = tuple(tuple(v.integer(x, f"{key}.mesh.faces[{k}][{c}]", 0, len(verts) - 1)
                         for c, x in enumerate(_list(v, f, f"{key}.mesh.faces[{k}]")))
                   for k, f in enumerate(faces))
        if any(len(f) != 3 for f in mf):
            raise v.err(f"{key}.mesh.faces", "must be triangles (3 indices each)")
    else:
        if "size" not in o:
            raise v.err(f"{key}.size", f"is required: {_SIZES[shape][0]} positive number(s)")
        size = v.vector(o["size"], f"{key}.size", _SIZES[shape], lo=0.0, lo_open=True)
    if "mass" not in o:
        raise v.err(f"{key}.mass", "is required (kg, > 0)")
    rgba = v.vector(o.get("rgba", ObjectSpec.rgba), f"{key}.rgba", 4, lo=0.0, hi=1.0)
    return ObjectSpec(
        name=name, shape=shape, size=size,
        mass=v.number(o["mass"], f"{key}.mass", 0.0, lo_open=True),
        pos=v.vector(o.get("pos", [0, 0, 0]), f"{key}.pos"),
        euler=v.vector(o.get("euler", [0, 0, 0]), f"{key}.euler"),
        friction=_friction(v, o.get("friction", ObjectSpec.friction), f"{key}.friction"),
        fixed=v.boolean(o.get("fixed", False), f"{key}.fixed"),
        rgba=rgba, mesh_vertices=mv, mesh_faces=mf,
    )


def _parse_contact(v: _V, c: Any) -> ContactSpec:
    c = v.mapping(c, "contact", ("sheet", "self_collision", "radius"))
    sc = c.get("self_collision", "none")
    if sc is False:
        sc = "none"
    if sc is True:
        sc = "auto"
    return ContactSpec(
        sheet=v.boolean(c.get("sheet", True), "contact.sheet"),
        self_collision=v.choice(sc, "contact.self_collision",
                                ("none", "auto", "narrow", "bvh", "sap")),
        radius=(v.number(c["radius"], "contact.radius", 0.0, lo_open=True) if "radius" in c
                else None),
    )


def _parse_sim(v: _V, s: Any) -> SimOptions:
    s = v.mapping(s, "sim", ("duration", "timestep", "integrator", "solver", "layout",
                             "iterations", "record", "record_rate", "max_strain", "max_speed"))
    d = SimOptions()
    ts = s.get("timestep", "auto")
    if ts == "auto":
        timestep = None
    else:
        if isinstance(ts, bool) or not isinstance(ts, (int, float)) or not (
                math.isfinite(ts) and 0 < ts <= 1.0):
            raise v.err("sim.timestep", f'must be a number > 0 or "auto", got {ts!r}')
        timestep = float(ts)
    integ = s.get("integrator", d.integrator)
    if isinstance(integ, str) and integ.lower() in ("implicit", "implicitfast"):
        raise v.err("sim.integrator", f"{integ!r} is rejected by MuJoCo 4 at run time for a "
                    "flex with elasticity (\"flex elasticity is no longer integrated "
                    "implicitly\"; the bending of faces with diagonals and of spring folds is flex "
                    "elasticity); use 'discrete' "
                    "(default), or the explicit 'euler' or 'rk4' (smaller derived timestep)")
    integrator = v.choice(integ, "sim.integrator", ("discrete", "euler", "rk4"),
                          fold_case=True)
    solver = s.get("solver", d.solver)
    if isinstance(solver, str) and solver.upper() == "PGS":
        raise v.err("sim.solver", "PGS is rejected by MuJoCo 4 with a flex under the discrete "
                    "integrator; use 'CG' (default) or 'Newton'")
    solver = v.choice(solver, "sim.solver", ("CG", "Newton"), fold_case=True)
    rec = s.get("record", list(RECORDABLE))
    if rec == "all":
        rec = list(RECORDABLE)
    rec = _list(v, rec, "sim.record")
    for i, r in enumerate(rec):
        v.choice(r, f"sim.record[{i}]", RECORDABLE)
    return SimOptions(
        duration=v.number(s.get("duration", d.duration), "sim.duration", 0.0, 1e6, lo_open=True),
        timestep=timestep, integrator=integrator, solver=solver,
        layout=v.choice(s.get("layout", d.layout), "sim.layout", ("single", "per_face")),
        iterations=v.integer(s.get("iterations", d.iterations), "sim.iterations", 1, 10000),
        record=tuple(r for r in RECORDABLE if r in rec),
        record_rate=v.number(s.get("record_rate", d.record_rate), "sim.record_rate", 0.0, 1e6,
                             lo_open=True),
        max_strain=v.number(s.get("max_strain", d.max_strain), "sim.max_strain", 0.0, 10.0,
                            lo_open=True),
        max_speed=(v.number(s["max_speed"], "sim.max_speed", 0.0, lo_open=True)
                   if "max_speed" in s else None),
    )


def _cross_check(v: _V, scene: Scene) -> None:
    """Checks that need the pattern: indices in range, joint names, duplicate names."""
    cp = scene.pattern
    nv, ne = cp.num_vertices, cp.num_edges
    for k in scene.shape.vertices:
        if k >= nv:
            raise v.err(f"shape.vertices.{k}", f"vertex index out of range 0..{nv - 1}")
    fold_mask = cp.edges_mask("M", "V", "U")
    for k in scene.shape.fold_angles:
        if k != "all" and (k >= ne or not fold_mask[k]):
            raise v.err(f"shape.fold_angles.{k}", f"must be the index of a fold edge "
                        f"(M/V/U) in 0..{ne - 1}")
    for k in scene.fold_overrides:
        if k >= ne or not fold_mask[k]:
            raise v.err(f"folds.edges.{k}", f"must be the index of a fold edge (M/V/U) in "
                        f"0..{ne - 1}")
    seen: dict[int, int] = {}
    for i, j in enumerate(scene.joints):
        for c, x in enumerate(j.vertices):
            key = f"joints[{i}].vertex" if len(j.vertices) == 1 else f"joints[{i}].vertices[{c}]"
            if x >= nv:
                raise v.err(key, f"vertex index out of range 0..{nv - 1}, got {x}")
            if x in seen:
                raise v.err(key, f"vertex {x} already has joints from joints[{seen[x]}]")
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
            raise v.err(f"actuators[{i}].joint", f"no joint named {a.joint!r}{hint}; joints are "
                        "named v<vertex>_<axis>")
        if a.name in names:
            raise v.err(f"actuators[{i}].name", f"duplicate actuator name {a.name!r}")
        names.add(a.name)
    onames: set[str] = set()
    for i, o in enumerate(scene.objects):
        if o.name in onames:
            raise v.err(f"objects[{i}].name", f"duplicate object name {o.name!r}")
        onames.add(o.name)


_DATA = Path(__file__).resolve().parents[1] / "data"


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


# ----------------------------------------------------------------------------- to dict
def _fold_to_dict(f: FoldSpec) -> dict:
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


def scene_to_dict(scene: Scene) -> dict:
    """The scene as a schema document (JSON-serialisable; callables cannot be).

    Examples
    --------
    >>> doc = {"version": 1, "pattern": {"fold": _SQUARE_FOLD}, "gravity": [0, 0, 0]}
    >>> d = scene_to_dict(load_scene(doc))
    >>> d["gravity"], d["sim"]["layout"]
    ([0.0, 0.0, 0.0], 'single')
    >>> scene_to_dict(load_scene(d)) == d
    True
    """
    s = scene
    src: dict = {}
    if s.pattern_source.file is not None:
        src["file"] = s.pattern_source.file
    elif s.pattern_source.library is not None:
        src["library"] = s.pattern_source.library
        src["params"] = dict(s.pattern_source.params)
    else:
        src["fold"] = dict(s.pattern_source.fold or {})
    if s.pattern_source.scale != 1.0:
        src["scale"] = s.pattern_source.scale
    if s.pattern_source.mesh:
        src["mesh"] = dict(s.pattern_source.mesh)
    joints = []
    for j in s.joints:
        d: dict = {"vertices": list(j.vertices), "type": j.kind}
        if j.kind == "slide":
            if j.axes[0][0] == "a":
                d["axis"] = list(j.axes[0][1])
            else:
                d["axes"] = "".join(a for a, _ in j.axes)
        joints.append(d)
    acts = []
    for a in s.actuators:
        if a.signal.kind == "callable":
            raise SceneError(f"actuator {a.name!r} has a Python callable signal, which cannot "
                             "be written to a scene document", key="actuators")
        d = {"name": a.name, "joint": a.joint, "type": a.kind, "gear": a.gear,
             "signal": {"type": a.signal.kind, **a.signal.params}}
        for k in ("kp", "kv"):
            if getattr(a, k) is not None:
                d[k] = getattr(a, k)
        for k in ("ctrlrange", "forcerange"):
            if getattr(a, k) is not None:
                d[k] = list(getattr(a, k))
        acts.append(d)
    objs = []
    for o in s.objects:
        d = {"name": o.name, "shape": o.shape, "mass": o.mass, "pos": list(o.pos),
             "euler": list(o.euler), "friction": list(o.friction), "fixed": o.fixed,
             "rgba": list(o.rgba)}
        if o.shape == "mesh":
            d["mesh"] = {"vertices": [list(p) for p in o.mesh_vertices],
                         "faces": [list(f) for f in o.mesh_faces]}
        else:
            d["size"] = list(o.size)
        objs.append(d)
    out: dict = {
        "version": s.version,
        "name": s.name,
        "description": s.description,
        "pattern": src,
        "shape": {
            "vertices": {str(k): list(x) for k, x in s.shape.vertices.items()},
            "fold_angles": {str(k): x for k, x in s.shape.fold_angles.items()},
            "offset": list(s.shape.offset), "euler": list(s.shape.euler),
        },
        "material": dataclasses.asdict(s.material),
        "folds": {"default": _fold_to_dict(s.folds),
                  "edges": {str(k): _fold_to_dict(f) for k, f in s.fold_overrides.items()}},
        "vertices": s.default_joint,
        "joints": joints,
        "actuators": acts,
        "objects": objs,
        "gravity": list(s.gravity),
        "contact": {"sheet": s.contact.sheet, "self_collision": s.contact.self_collision,
                    **({"radius": s.contact.radius} if s.contact.radius is not None else {})},
        "sim": {k: (list(x) if isinstance(x, tuple) else x)
                for k, x in dataclasses.asdict(s.sim).items()
                if not (k in ("timestep", "max_speed") and x is None)},
    }
    if s.ground is not None:
        out["ground"] = {"height": s.ground.height, "friction": list(s.ground.friction)}
    return out
