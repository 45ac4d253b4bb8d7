"""The scene schema, declared once: frozen dataclasses whose fields carry their :class:`Meta`.

Each field made with :func:`~origami.sim.scene.fields.spec` is one document key: its kind,
unit, range, choices, default, meaning and label live here and nowhere else.  The parser
(:mod:`.load`), the writer (:mod:`.dump`), the docs table and the JSON Schema (:mod:`.docs`)
are derived from these classes.  Fields without ``spec`` (``Scene.pattern``,
``Scene.base_dir``) are not part of the document.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any

from origami.pattern.model import CreasePattern
from origami.sim.scene.fields import Meta, spec
from origami.sim.scene.signals import Signal
from origami.tolerances import DEFAULT_FRICTION

__all__ = [
    "ActuatorSpec", "ContactSpec", "DEFAULT_FACE_RIGIDITY", "FoldSpec", "GroundSpec",
    "JointSpec", "LoadingSpec", "MAX_GRAVITY", "MAX_LENGTH", "MAX_MESH_TRIANGLES",
    "MAX_PATTERN_VERTICES", "MaterialSpec", "MeshOptions", "ObjectSpec", "PatternSource",
    "RECORDABLE",
    "SCHEMA_VERSION", "STRING_SHORTHANDS", "Scene", "ShapeSpec", "SimOptions",
    "register_section_reader",
]

SCHEMA_VERSION = 1
#: Quantities :func:`origami.sim.run.simulate` can record.
RECORDABLE = ("positions", "fold_angles", "strain", "flatness", "contacts", "energy", "objects",
              "ctrl")
#: Largest number of pattern vertices a ``pattern.library`` call may build, estimated from
#: its parameters before it runs (:func:`~origami.sim.scene.patterns.estimate_vertices`:
#: the product of ``count + 1`` over its integer parameters,
#: ``len + 1`` over its lists): far above what a simulation can run, far below an
#: allocation that exhausts memory.
MAX_PATTERN_VERTICES = 200_000
#: Largest number of triangles ``pattern.mesh.max_area`` may ask for, estimated before
#: meshing as sheet area / max_area.
MAX_MESH_TRIANGLES = 400_000
#: Bound on every length and coordinate in a scene, in metres.
MAX_LENGTH = 1e6
#: Bound on each gravity component, m/s^2 (about 100 g).
MAX_GRAVITY = 1e3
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

_L = MAX_LENGTH
_FRICTION_JSON = {"anyOf": [{"type": "number", "minimum": 0},
                            {"type": "array", "items": {"type": "number", "minimum": 0},
                             "minItems": 1, "maxItems": 3}]}
_FRICTION_DOC = ("contact friction [slide, torsion, roll] (a number sets slide only)")


def _friction(label: str) -> Any:
    return spec(tuple(DEFAULT_FRICTION), kind="custom", parse="friction", doc=_FRICTION_DOC,
                json=_FRICTION_JSON, label=label, lo=0.0, hi=100.0)


# ----------------------------------------------------------------------------- pattern
@dataclasses.dataclass(frozen=True)
class MeshOptions:
    """Refinement of the face triangulation (``pattern.mesh``; stored as a dict of the keys
    given, the keyword arguments of :func:`origami.sim.build.triangulate_sheet`)."""

    max_area: float | None = spec(None, kind="number", lo=0.0, lo_open=True, unit="m^2",
                                  label="largest triangle area",
                                  doc="largest triangle area (sheet area / max_area "
                                      f"triangles, at most {MAX_MESH_TRIANGLES})")
    min_angle: float | None = spec(None, kind="number", lo=0.0, hi=30.0, lo_open=True,
                                   unit="deg", label="smallest triangle angle",
                                   doc="smallest triangle angle")
    split_edges: bool | None = spec(None, kind="bool", missing=None, label="split edges",
                                    doc="also subdivide long pattern edges (default true)")


@dataclasses.dataclass(frozen=True)
class PatternSource:
    """Where the pattern came from: a file, a library name + params, or inline FOLD.

    Exactly one of ``file``, ``library``, ``fold``; a bare string is a file.
    """

    file: str | None = spec(None, kind="string", label="pattern file",
                            doc="pattern file (FOLD/SVG/...; relative to the scene file)")
    library: str | None = spec(None, kind="string", label="library pattern",
                               doc="built-in pattern name from origami.pattern.library")
    params: dict = spec(factory=dict, kind="custom", parse="params",
                        json={"type": "object"}, label="pattern parameters",
                        doc="keyword arguments of the library function, checked against its "
                            f"signature; at most {MAX_PATTERN_VERTICES} estimated vertices")
    fold: dict | None = spec(None, kind="custom", parse="fold", json={"type": "object"},
                             label="inline FOLD",
                             doc="inline FOLD object (vertices_coords, edges_vertices, "
                                 "edges_assignment, optional faces_vertices, ...)")
    scale: float = spec(1.0, kind="number", lo=0.0, hi=_L, lo_open=True, label="pattern scale",
                        doc="factor applied to pattern coordinates")
    mesh: dict = spec(factory=dict, kind="section", cls=MeshOptions, label="mesh refinement",
                      doc="refinement of the face triangulation (none: faces split without "
                          "new vertices)")


# ----------------------------------------------------------------------------- shape
@dataclasses.dataclass(frozen=True)
class ShapeSpec:
    """The 3D start shape: vertex overrides, target fold angles, a rigid transform."""

    vertices: dict = spec(factory=dict, kind="map",  # int -> (3,) tuple
                          item=Meta(kind="vector", lo=-_L, hi=_L, unit="m",
                                    label="start position"),
                          label="start positions",
                          doc='{"index": [x, y, z]} start positions overriding the pattern')
    fold_angles: dict = spec(factory=dict, kind="map", all_key=True,  # int | "all" -> deg
                             item=Meta(kind="number", lo=-180.0, hi=180.0, unit="deg",
                                       label="target fold angle"),
                             label="target fold angles",
                             doc='{"edge": deg} or {"all": deg}: target fold angles solved '
                                 "into a start shape by origami.kinematics")
    offset: tuple = spec((0.0, 0.0, 0.0), kind="vector", lo=-_L, hi=_L, unit="m",
                         label="start offset", doc="translation applied to the start shape")
    euler: tuple = spec((0.0, 0.0, 0.0), kind="vector", lo=-360.0, hi=360.0, unit="deg",
                        label="start rotation",
                        doc="rotation (xyz Euler angles) applied to the start shape")


# ----------------------------------------------------------------------------- material
@dataclasses.dataclass(frozen=True)
class MaterialSpec:
    """Sheet material (SI units)."""

    young: float = spec(3e9, kind="number", lo=0.0, hi=1e13, lo_open=True, unit="Pa",
                        label="Young's modulus", doc="Young's modulus E (paper-like card)")
    poisson: float = spec(0.3, kind="number", lo=0.0, hi=0.5, hi_open=True,
                          label="Poisson's ratio", doc="Poisson's ratio nu")
    thickness: float = spec(3e-4, kind="number", lo=0.0, hi=1.0, lo_open=True, unit="m",
                            label="sheet thickness", doc="sheet thickness t")
    density: float = spec(800.0, kind="number", lo=0.0, hi=1e5, lo_open=True, unit="kg/m^3",
                          label="density", doc="mass density")
    damping: float = spec(0.0, kind="number", lo=0.0, hi=1e6, label="bending damping",
                          doc="flex (bending) damping")
    face_rigidity: float = spec(DEFAULT_FACE_RIGIDITY, kind="number", lo=1.0, hi=1e6,
                                label="face rigidity",
                                doc="factor on the face bending stiffness (100: near-rigid "
                                    "faces at no cost with the discrete integrator, see "
                                    "DEFAULT_FACE_RIGIDITY)")
    in_plane: str = spec("inextensible", kind="choice", choices=("inextensible", "elastic"),
                         label="in-plane behaviour",
                         doc="inextensible: edge-length constraints; elastic: MuJoCo flex "
                             "stretch elasticity from young, poisson and thickness (needs "
                             "sim.layout single)")

    @property
    def bending_rigidity(self) -> float:
        """Plate bending rigidity D = E t^3 / (12 (1 - nu^2)) in N m.

        >>> round(MaterialSpec(young=12e9, poisson=0.0, thickness=1e-3).bending_rigidity, 9)
        1.0
        """
        return self.young * self.thickness**3 / (12.0 * (1.0 - self.poisson**2))


# ----------------------------------------------------------------------------- folds
@dataclasses.dataclass(frozen=True)
class FoldSpec:
    """Mechanics of a fold edge.

    ``model`` is ``"free"``, ``"spring"`` (``stiffness`` k in N m/rad) or ``"continuum"``
    (k = kappa L / (4 w)); ``rest_angle`` is in degrees or None for the start shape's angle.
    A bare string is a model name.
    """

    model: str = spec("free", kind="choice", choices=("free", "spring", "continuum"),
                      label="fold model",
                      doc='free hinge, spring (E = k (theta - theta0)^2 / 2) or continuum '
                          '(k = kappa L / (4 w)); default "spring" when stiffness is given')
    stiffness: float = spec(0.0, kind="number", lo=0.0, hi=1e6, unit="N m/rad",
                            label="fold stiffness",
                            doc="spring k per fold edge (required for spring; 0 is free)")
    kappa: float | None = spec(None, kind="number", lo=0.0, lo_open=True, hi=1e12, unit="N m",
                               label="crease bending modulus",
                               doc="continuum bending modulus (default the sheet's D = "
                                   "E t^3 / (12 (1 - nu^2)))")
    width: float | None = spec(None, kind="number", lo=0.0, lo_open=True, hi=_L, unit="m",
                               label="crease width", doc="continuum crease width w "
                                                         "(default t)")
    rest_angle: float | None = spec(None, kind="number", lo=-180.0, hi=180.0, auto="initial",
                                    unit="deg", label="rest angle",
                                    doc='theta0, or "initial" (the start shape\'s angle)')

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


# ----------------------------------------------------------------------------- joints
@dataclasses.dataclass(frozen=True)
class JointSpec:
    """Joints of some vertices: ``kind`` slide (on ``axes``), pinned or free."""

    vertices: tuple = spec(kind="custom", parse="joint_vertices", label="joint vertices",
                           json={"type": "array", "items": {"type": "integer", "minimum": 0},
                                 "minItems": 1},
                           doc="vertex indices", extra=(("vertex", "one vertex index instead "
                                                                   "of vertices"),))
    kind: str = spec(key="type", kind="choice", choices=("slide", "pinned", "free"),
                     missing="slide", label="joint type", doc="slide, pinned or free")
    axes: tuple = spec((), kind="custom", parse="joint_axes",  # tuple of (name, (ax, ay, az))
                       label="slide axes", json={"type": "string", "pattern": "^[xyz]{1,3}$"},
                       doc='for slide: a subset of "xyz" (e.g. "xz")',
                       extra=(("axis", "for slide: one arbitrary axis [ax, ay, az] instead "
                                       "(joint name v<vertex>_a)"),))


# ----------------------------------------------------------------------------- actuators
@dataclasses.dataclass(frozen=True)
class ActuatorSpec:
    """An actuator on a vertex slide joint with its control signal."""

    name: str = spec(kind="string", required=False, missing=None, label="actuator name",
                     doc="actuator name (act<i>)")
    joint: str = spec(kind="string", required='a joint name such as "v3_z"',
                      label="actuated joint",
                      doc="joint name v<vertex>_<axis> (v3_z; v3_a for an arbitrary axis)")
    kind: str = spec(key="type", kind="choice", choices=("position", "velocity", "motor"),
                     missing="position", label="actuator type",
                     doc="position (servo), velocity or motor (force)")
    kp: float | None = spec(None, kind="number", lo=0.0, lo_open=True, unit="N/m",
                            label="position gain", doc="position gain (required for position)")
    kv: float | None = spec(None, kind="number", lo=0.0, unit="N s/m", label="velocity gain",
                            doc="velocity gain (required for velocity; damping of a position "
                                "servo, auto)")
    gear: float = spec(1.0, kind="number", lo=-1e6, hi=1e6, label="gear", doc="motor gear")
    ctrlrange: tuple | None = spec(None, kind="vector", size=2, label="control range",
                                   doc="[lo, hi] control clamp (none)")
    forcerange: tuple | None = spec(None, kind="vector", size=2, unit="N", label="force range",
                                    doc="[lo, hi] force clamp (none)")
    signal: Signal = spec(Signal("constant", {"value": 0.0}), kind="custom", parse="signal",
                          label="control signal",
                          json={"anyOf": [{"type": "number"}, {"type": "object"}]},
                          doc="control over time (a number: constant); see the signal table")


# ----------------------------------------------------------------------------- objects
_OBJECT_SHAPES = ("sphere", "box", "capsule", "mesh")


@dataclasses.dataclass(frozen=True)
class ObjectSpec:
    """A rigid object."""

    name: str = spec(kind="string", missing=None, label="object name",
                     doc="object name (object<i>; not ground, sheet, world, v<N>, face<N>, "
                         "fold<N>)")
    shape: str = spec(kind="choice", choices=_OBJECT_SHAPES, required=True,
                      label="object shape", doc="sphere, box, capsule or mesh")
    size: tuple = spec(kind="custom", parse="object_size", missing=(), unit="m",
                       label="object size",
                       json={"type": "array", "items": {"type": "number",
                                                        "exclusiveMinimum": 0}},
                       doc="sphere [r], box half sizes [a, b, c], capsule [r, half length]")
    mass: float = spec(kind="number", lo=0.0, lo_open=True, hi=1e6, unit="kg", required=True,
                       label="object mass", doc="mass")
    pos: tuple = spec(kind="vector", lo=-_L, hi=_L, unit="m", missing=(0.0, 0.0, 0.0),
                      label="object position", doc="position")
    euler: tuple = spec((0.0, 0.0, 0.0), kind="vector", lo=-360.0, hi=360.0, unit="deg",
                        label="object rotation", doc="orientation (xyz Euler angles)")
    friction: tuple = _friction("object friction")
    fixed: bool = spec(False, kind="bool", label="fixed", doc="welded to the world")
    rgba: tuple = spec((0.8, 0.3, 0.2, 1.0), kind="vector", size=4, lo=0.0, hi=1.0,
                       label="colour", doc="colour [r, g, b, a]")
    mesh_vertices: tuple | None = spec(None, key="mesh", kind="custom", parse="object_mesh",
                                       label="object mesh",
                                       json={"type": "object", "properties": {
                                           "vertices": {"type": "array"},
                                           "faces": {"type": "array"}}},
                                       doc="for shape mesh: {vertices, faces} (triangles)")
    mesh_faces: tuple | None = None


@dataclasses.dataclass(frozen=True)
class GroundSpec:
    """A ground plane z = height (``true`` is the default ground, absent or false none)."""

    height: float = spec(0.0, kind="number", lo=-_L, hi=_L, unit="m", label="ground height",
                         doc="height of the plane z = height")
    friction: tuple = _friction("ground friction")


@dataclasses.dataclass(frozen=True)
class ContactSpec:
    """Sheet contact settings."""

    sheet: bool = spec(True, kind="bool", label="sheet contact",
                       doc="the sheet collides with the ground and objects")
    self_collision: str = spec("none", kind="choice",
                               choices=("none", "auto", "narrow", "bvh", "sap"),
                               aliases={False: "none", True: "auto"}, label="self-collision",
                               doc="sheet self-collision (false: none, true: auto)")
    radius: float | None = spec(None, kind="number", lo=0.0, lo_open=True, hi=_L, unit="m",
                                label="contact radius",
                                doc="sheet collision radius (max(t / 2, 1e-3 * sheet size))")


@dataclasses.dataclass(frozen=True)
class SimOptions:
    """Simulation options; ``timestep=None`` means derived from the scene."""

    duration: float = spec(1.0, kind="number", lo=0.0, hi=1e6, lo_open=True, unit="s",
                           label="duration", doc="simulated time")
    timestep: float | None = spec(None, kind="number", lo=0.0, hi=1.0, lo_open=True,
                                  auto="auto", unit="s", label="timestep",
                                  doc='step, or "auto" (derived, see origami.sim.build)')
    integrator: str = spec("discrete", kind="choice", choices=("discrete", "euler", "rk4"),
                           fold_case=True, label="integrator",
                           rejected={m: "is rejected by MuJoCo 4 at run time for a flex with "
                                     "elasticity (\"flex elasticity is no longer integrated "
                                     "implicitly\"; the bending of faces with diagonals and of "
                                     "spring folds is flex elasticity); use 'discrete' "
                                     "(default), or the explicit 'euler' or 'rk4' (smaller "
                                     "derived timestep)" for m in ("implicit", "implicitfast")},
                           doc="discrete, or explicit euler / rk4 (their derived step "
                               "resolves face bending)")
    solver: str = spec("CG", kind="choice", choices=("CG", "Newton", "auto"), fold_case=True,
                       label="solver",
                       rejected={"PGS": "is rejected by MuJoCo 4 with a flex under the "
                                        "discrete integrator; use 'CG' (default), 'Newton' "
                                        "or 'auto'"},
                       doc="constraint solver; auto: CG, or Newton on the steps where CG "
                           "needs more than 25 iterations, chosen from iteration counts "
                           "(deterministic; origami.sim.solver_choice)")
    layout: str = spec("single", kind="choice", choices=("single", "per_face"), label="layout",
                       doc="single flex over the sheet, or one per face")
    iterations: int = spec(100, kind="integer", lo=1, hi=10000, label="solver iterations",
                           doc="constraint solver iterations")
    record: tuple = spec(RECORDABLE, kind="custom", parse="record", label="recorded values",
                         json={"anyOf": [{"const": "all"}, {"type": "array", "items": {
                             "enum": list(RECORDABLE)}}]},
                         doc="any of " + " ".join(RECORDABLE) + ', or "all"')
    record_rate: float = spec(100.0, kind="number", lo=0.0, hi=1e6, lo_open=True, unit="1/s",
                              label="record rate", doc="samples per second of simulated time")
    max_strain: float = spec(0.05, kind="number", lo=0.0, hi=10.0, lo_open=True,
                             label="instability strain",
                             doc="edge strain that counts as instability")
    max_speed: float | None = spec(None, kind="number", lo=0.0, lo_open=True, hi=1e9,
                                   unit="m/s", label="instability speed",
                                   doc="vertex speed that counts as instability (auto)")


# ----------------------------------------------------------------------------- loading
@dataclasses.dataclass(frozen=True)
class LoadingSpec:
    """Quasi-static loading of named actuators (:func:`origami.sim.loading.quasi_static_load`).

    The driven actuators keep their joints (``v3_z``; ``v3_a`` with the joint's own axis):
    the load acts along that joint's axis and the sign of ``amplitude`` is its direction.
    Their control follows ``amplitude * (3u^2 - 2u^3)``, ``u = t / ramp_time``, then holds
    for ``hold_time`` (``sim.duration`` is not used).
    """

    actuators: tuple = spec(kind="custom", parse="names", required="a list of actuator names",
                            label="driven actuators",
                            json={"type": "array", "items": {"type": "string", "minLength": 1},
                                  "minItems": 1, "uniqueItems": True},
                            doc="names of the driven actuators: position servos for "
                                "displacement, motors (gear 1) for force")
    amplitude: float = spec(kind="number", lo=-_L, hi=_L, unit="m or N", required=True,
                            label="loading amplitude",
                            doc="final displacement (m, displacement mode) or force (N, force "
                                "mode) of every driven actuator, along its joint axis")
    mode: str = spec("displacement", kind="choice", choices=("displacement", "force"),
                     label="loading mode",
                     doc="displacement (position servos follow the ramp) or force (motors "
                         "apply it)")
    ramp_time: float = spec(1.0, kind="number", lo=0.0, lo_open=True, hi=1e6, unit="s",
                            label="ramp time", doc="duration of the smooth ramp")
    hold_time: float = spec(0.2, kind="number", lo=0.0, hi=1e6, unit="s", label="hold time",
                            doc="hold at the final value after the ramp")
    samples: int = spec(200, kind="integer", lo=2, hi=1_000_000, label="samples",
                        doc="recorded samples over ramp and hold (at most one per step)")
    ke_fraction: float = spec(0.01, kind="number", lo=0.0, lo_open=True, hi=1.0,
                              label="quasi-static bound",
                              doc="bound on kinetic energy / driver work after a quarter of "
                                  "the ramp (the quasi-static criterion)")
    require: bool = spec(True, kind="bool", label="require quasi-static",
                         doc="refuse a run that breaks the bound (false: record it, marked "
                             "not quasi-static)")


#: Sections that may be given as a bare string: the value of this key (``pattern =
#: "sheet.fold"`` is ``pattern.file``; ``folds.default = "free"`` is its ``model``).  An
#: optional section (default None, such as ``ground``) also takes ``true`` (defaults) and
#: ``false`` (none).
STRING_SHORTHANDS: dict[type, str] = {PatternSource: "file", FoldSpec: "model"}

# ----------------------------------------------------------------------------- scene
_SECTIONS_BY_DICT = ("sim", "material", "contact", "shape")


@dataclasses.dataclass(frozen=True)
class Scene:
    """A validated scene (see :mod:`origami.sim.scene` for the schema).

    ``pattern`` is the loaded crease pattern (flat reference); ``pattern_source`` says where
    it came from; ``base_dir`` resolves relative paths.
    """

    pattern: CreasePattern = dataclasses.field(compare=False)
    pattern_source: PatternSource = spec(PatternSource(), key="pattern", kind="section",
                                         cls=PatternSource, label="pattern",
                                         required="{file = ...}, {library = ...} or "
                                                  "{fold = {...}}",
                                         doc="the crease pattern: a file, a library pattern "
                                             "or an inline FOLD")
    name: str = spec("scene", kind="string", label="name", doc="free text (the file stem)")
    description: str = spec("", kind="string", label="description", doc="free text")
    shape: ShapeSpec = spec(ShapeSpec(), kind="section", cls=ShapeSpec, label="start shape",
                            doc="the 3D start shape")
    material: MaterialSpec = spec(MaterialSpec(), kind="section", cls=MaterialSpec,
                                  label="material", doc="sheet material")
    folds: FoldSpec = spec(FoldSpec(), key="folds.default", kind="section", cls=FoldSpec,
                           label="default fold model", doc="fold model of every fold edge")
    fold_overrides: dict = spec(factory=dict, key="folds.edges", kind="map", cls=FoldSpec,
                                label="per-edge fold models",
                                doc='{"edge": {fold model}} per-edge overrides')
    default_joint: str = spec("free", key="vertices", kind="choice", choices=("free", "pinned"),
                              label="default joint",
                              doc="joint of vertices not listed in joints: free (3 slide "
                                  "joints) or pinned")
    joints: tuple = spec((), kind="list", cls=JointSpec, label="joints",
                         doc="joints of listed vertices")
    actuators: tuple = spec((), kind="list", cls=ActuatorSpec, label="actuators",
                            doc="actuators on vertex slide joints")
    objects: tuple = spec((), kind="list", cls=ObjectSpec, label="objects",
                          doc="rigid bodies")
    ground: GroundSpec | None = spec(None, kind="section", cls=GroundSpec, label="ground",
                                     doc="ground plane (true: the default one; absent: none)")
    gravity: tuple = spec((0.0, 0.0, -9.81), kind="vector", lo=-MAX_GRAVITY, hi=MAX_GRAVITY,
                          unit="m/s^2", label="gravity", doc="gravity [gx, gy, gz]")
    contact: ContactSpec = spec(ContactSpec(), kind="section", cls=ContactSpec,
                                label="contact", doc="sheet contact")
    sim: SimOptions = spec(SimOptions(), kind="section", cls=SimOptions,
                           label="simulation options", doc="simulation options")
    loading: LoadingSpec | None = spec(None, kind="section", cls=LoadingSpec,
                                       label="quasi-static loading",
                                       doc="force-displacement loading of actuators (absent: "
                                           "none; see origami.sim.loading)")
    base_dir: str | None = dataclasses.field(default=None, compare=False)
    version: int = spec(SCHEMA_VERSION, kind="custom", parse="version", required="use 1",
                        label="schema version", json={"const": SCHEMA_VERSION},
                        doc=f"schema version, must be {SCHEMA_VERSION}")

    def fold_spec(self, edge: int) -> FoldSpec:
        """The fold model of pattern edge ``edge`` (override or default)."""
        return self.fold_overrides.get(int(edge), self.folds)

    def replace(self, **changes: Any) -> Scene:
        """A copy with some fields replaced; ``sim=dict(...)`` replaces sim options.

        A dict given for ``sim``, ``material``, ``contact`` or ``shape`` is validated like
        the scene document (its keys are document keys).

        >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
        >>> s = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}})
        >>> s.replace(sim={"duration": 2.0}).sim.duration
        2.0
        >>> s.replace(sim={"duration": float("inf")})
        Traceback (most recent call last):
        ...
        origami.errors.SceneError: sim.duration: duration must be a finite number \
in (0, 1e+06], got inf
        """
        for key in _SECTIONS_BY_DICT:
            if isinstance(changes.get(key), Mapping):
                changes[key] = _SECTION_READER[0](getattr(self, key), changes[key], key)
        return dataclasses.replace(self, **changes)


def _no_reader(obj: Any, changes: Mapping, key: str) -> Any:
    raise RuntimeError("origami.sim.scene.load registers the section reader; import "
                       "origami.sim.scene")  # unreachable: importing schema imports the package


#: The function :meth:`Scene.replace` reads a section table with,
#: ``reader(section, changes, key) -> section``.  The parser owns it
#: (:func:`origami.sim.scene.load.replace_section`) and installs it with
#: :func:`register_section_reader` when imported, so the schema imports nothing of the parser
#: (load -> schema, never back).
_SECTION_READER: list[Callable[[Any, Mapping, str], Any]] = [_no_reader]


def register_section_reader(reader: Callable[[Any, Mapping, str], Any]) -> None:
    """Install the function :meth:`Scene.replace` validates a section table with.

    Parameters
    ----------
    reader : callable
        ``reader(section, changes, key)``: the schema dataclass ``section`` with the
        document keys ``changes`` applied and validated (key path ``key`` in errors).
    """
    _SECTION_READER[0] = reader
