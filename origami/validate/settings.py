"""Settings of a validation run: scene overrides with the scene's own meanings and defaults.

A validation case writes its own scene (pattern, start shape, pinned face, fold springs);
:class:`Settings` says what to change in that scene and how to drive it.  Three kinds of
field:

* **scene overrides** (:data:`SCENE_PATHS`): each field is one key path of the scene schema
  (:mod:`origami.sim.scene`) with exactly that key's meaning and unit; ``None`` (the default
  of every one of them) leaves the scene's own default.  ``max_area`` is
  ``pattern.mesh.max_area`` in m^2 of the scaled sheet, ``face_rigidity`` is
  ``material.face_rigidity`` (scene default 100).  Any other scene key path under
  ``material``, ``sim``, ``pattern.mesh`` or ``contact`` can be given in ``scene``
  (``{"material.poisson": 0.4}``); dict settings may also use the key paths themselves
  (``{"sim.timestep": 1e-3}``).
* **model tunings** the scene schema has no key for: ``tolerance`` (``opt.tolerance``) and
  ``edge_solref`` (solref of the edge-length constraints), written into the compiled model.
* **harness** parameters of the validation itself: ``size``, ``drive_time``,
  ``drive_omega``, ``spring_omega``, ``samples``.

Examples
--------
>>> st = as_settings({"sim.timestep": 1e-3, "face_rigidity": 1000.0})
>>> st.timestep, st.scene_overrides()
(0.001, {'sim.timestep': 0.001, 'material.face_rigidity': 1000.0})
>>> as_settings({"material.poisson": 0.4}).scene_overrides()
{'material.poisson': 0.4}
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from origami.errors import SceneError

__all__ = ["HARNESS_FIELDS", "SCENE_PATHS", "Settings", "apply_scene_overrides", "as_settings"]

#: Settings fields that are scene overrides: field name -> scene key path.
SCENE_PATHS = {
    "timestep": "sim.timestep",
    "integrator": "sim.integrator",
    "solver": "sim.solver",
    "iterations": "sim.iterations",
    "layout": "sim.layout",
    "young": "material.young",
    "thickness": "material.thickness",
    "density": "material.density",
    "face_rigidity": "material.face_rigidity",
    "max_area": "pattern.mesh.max_area",
}
#: Fields of the validation harness (not in the scene).
HARNESS_FIELDS = ("size", "drive_time", "drive_omega", "spring_omega", "samples")
#: Scene sections a ``scene`` override may write (the case owns the rest: pattern, shape,
#: folds, joints, gravity, and ``sim.duration`` / ``sim.record``).
_OVERRIDABLE = ("material.", "sim.", "pattern.mesh.", "contact.")
_CASE_OWNED = ("sim.duration", "sim.record")


@dataclasses.dataclass(frozen=True)
class Settings:
    """What a case changes in its scene, and how it drives it (``None``: scene default).

    Attributes
    ----------
    timestep : float or None
        ``sim.timestep`` (s); None derives it (:func:`origami.sim.build.derive_options`).
    integrator : {"discrete", "euler", "rk4"} or None
        ``sim.integrator``.
    solver : {"CG", "Newton", "auto"} or None
        ``sim.solver`` (auto: :mod:`origami.sim.solver_choice`).
    iterations : int or None
        ``sim.iterations``.
    layout : {"single", "per_face"} or None
        ``sim.layout``.
    young, thickness, density : float or None
        ``material.young`` (Pa), ``material.thickness`` (m), ``material.density``
        (kg/m^3).
    face_rigidity : float or None
        ``material.face_rigidity`` (factor on the face bending stiffness; scene default 100).
    max_area : float or None
        ``pattern.mesh.max_area``: largest triangle area of the refined mesh, m^2 of the
        scaled sheet (None: faces split without new vertices).
    scene : tuple of (str, value)
        Further overrides by scene key path (a dict is accepted and stored sorted).
    tolerance : float or None
        MuJoCo solver tolerance (``opt.tolerance``; None keeps MuJoCo's 1e-8).  No scene key.
    edge_solref : (2,) float or None
        Solref of the edge-length constraints (time constant, damping ratio; or negative
        stiffness, damping); None keeps the builder's integrator-aware default
        (``origami.sim.build.EDGE_TIMECONST``).  No scene key.
    size : float
        Sheet size in metres (the pattern is scaled so that its largest extent is ``size``;
        default 10 cm, a paper model: a 1 m sheet of 0.3 mm card has faces so floppy that
        its bending modes are slower than any practical drive).
    drive_time : float or None
        Duration of the driving ramp (s); None uses the case's default (quasi-static).
    drive_omega : float
        Angular frequency (rad/s) of the driving springs on the lightest vertex.
    spring_omega : float
        Angular frequency (rad/s) of the self-folding fold springs on the lightest vertex
        (their prestress strains the soft edge constraints by about ``(omega * 2 dt)^2``).
    samples : int
        Number of comparison samples over the motion.
    """

    timestep: float | None = None
    integrator: str | None = None
    solver: str | None = None
    iterations: int | None = None
    layout: str | None = None
    young: float | None = None
    thickness: float | None = None
    density: float | None = None
    face_rigidity: float | None = None
    max_area: float | None = None
    scene: tuple = ()
    tolerance: float | None = None
    edge_solref: tuple | None = None
    size: float = 0.1
    drive_time: float | None = None
    drive_omega: float = 100.0
    spring_omega: float = 20.0
    samples: int = 60

    def __post_init__(self):
        sc = self.scene
        if isinstance(sc, Mapping):
            sc = tuple(sorted((str(k), v) for k, v in sc.items()))
        else:
            sc = tuple((str(k), v) for k, v in sc)
        for path, _ in sc:
            _check_path(path)
        object.__setattr__(self, "scene", sc)
        if self.edge_solref is not None:
            object.__setattr__(self, "edge_solref", tuple(float(x) for x in self.edge_solref))
        if not (isinstance(self.size, (int, float)) and math.isfinite(self.size)
                and self.size > 0):
            raise SceneError(f"size must be a positive length in metres, got {self.size!r}",
                             key="settings.size")

    def replace(self, **changes) -> Settings:
        """A copy with some fields changed (unknown names raise TypeError).

        >>> Settings().replace(timestep=1e-3).timestep
        0.001
        """
        return dataclasses.replace(self, **changes)

    def scene_overrides(self) -> dict:
        """``{scene key path: value}`` of every override that is set (fields, then ``scene``).

        >>> Settings(young=1e9, scene={"sim.max_strain": 0.1}).scene_overrides()
        {'material.young': 1000000000.0, 'sim.max_strain': 0.1}
        """
        out = {p: getattr(self, f) for f, p in SCENE_PATHS.items()
               if getattr(self, f) is not None}
        out.update(dict(self.scene))
        return out

    def to_dict(self) -> dict:
        """Plain dict (JSON-ready)."""
        d = dataclasses.asdict(self)
        d["scene"] = dict(self.scene)
        if d["edge_solref"] is not None:
            d["edge_solref"] = list(d["edge_solref"])
        return d


def _check_path(path: str) -> None:
    if path in SCENE_PATHS.values():
        field = next(f for f, p in SCENE_PATHS.items() if p == path)
        raise SceneError(f"scene override {path!r} has its own setting {field!r}",
                         key=f"settings.scene.{path}")
    if not path.startswith(_OVERRIDABLE) or path in _CASE_OWNED:
        raise SceneError(f"scene override {path!r}: a case may only be changed under "
                         f"{', '.join(p.rstrip('.') for p in _OVERRIDABLE)} (not "
                         f"{', '.join(_CASE_OWNED)})", key=f"settings.scene.{path}")


def as_settings(settings: Settings | Mapping | None) -> Settings:
    """A :class:`Settings` from ``None``, a Settings, or a dict of fields / scene key paths.

    Raises
    ------
    SceneError
        Unknown names (naming the accepted ones) or a bad size.
    """
    if settings is None:
        return Settings()
    if isinstance(settings, Settings):
        return settings
    if not isinstance(settings, Mapping):
        raise SceneError(f"settings must be a Settings or a dict, got "
                         f"{type(settings).__name__}", key="settings")
    names = {f.name for f in dataclasses.fields(Settings)}
    by_path = {p: f for f, p in SCENE_PATHS.items()}
    fields: dict[str, Any] = {}
    scene = dict(settings.get("scene") or {})
    unknown = []
    for k, v in settings.items():
        if k == "scene":
            continue
        if k in names:
            fields[k] = v
        elif k in by_path:
            fields[by_path[k]] = v
        elif "." in k:
            scene[k] = v
        else:
            unknown.append(k)
    if unknown:
        raise SceneError(f"unknown settings {sorted(unknown)}; accepted: {sorted(names)} or "
                         "scene key paths (sim.timestep, material.young, ...)",
                         key="settings")
    return Settings(**fields, scene=scene)


def apply_scene_overrides(doc: dict, st: Settings) -> dict:
    """Write ``st``'s scene overrides into the scene document ``doc`` (in place; returned).

    >>> apply_scene_overrides({"sim": {}}, Settings(max_area=1e-4))["pattern"]
    {'mesh': {'max_area': 0.0001}}
    """
    for path, value in st.scene_overrides().items():
        node = doc
        *head, last = path.split(".")
        for key in head:
            node = node.setdefault(key, {})
        node[last] = list(value) if isinstance(value, tuple) else value
    return doc
