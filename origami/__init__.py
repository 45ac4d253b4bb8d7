"""origami: crease patterns, ideal-origami kinematics and MuJoCo flex dynamics.

The public API is small; each stage lives in its own sub-package:

* :mod:`origami.pattern` - the crease pattern, FOLD/SVG I/O, faces, triangulation, library
* :mod:`origami.kinematics` - ideal-origami theory (never imports mujoco)
* :mod:`origami.sim` - scenes, the MuJoCo model builder, simulation and measurement
* :mod:`origami.validate` - the simulator checked against the theory
* :mod:`origami.studies` - parameter sweeps and optimisation
* :mod:`origami.gui` - the browser design tool

>>> import origami
>>> cp = origami.library.degree4_vertex()
>>> cp.num_vertices
5
"""

import importlib

from origami.errors import KinematicsError, PatternError, SceneError, SimulationError

#: Public name -> the module that defines it (imported on first use, PEP 562: ``import
#: origami.sim`` or ``origami simulate`` does not import every pattern module).
_LAZY = {
    "CreasePattern": "origami.pattern.model",
    "library": None,
    "load": "origami.pattern.io",
    "save": "origami.pattern.io",
}


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'origami' has no attribute {name!r}")
    module = _LAZY[name]
    value = (importlib.import_module("origami.pattern.library") if module is None
             else getattr(importlib.import_module(module), name))
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "CreasePattern",
    "KinematicsError",
    "PatternError",
    "SceneError",
    "SimulationError",
    "library",
    "load",
    "save",
]
__version__ = "0.1.0"
