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

from origami.errors import KinematicsError, PatternError, SceneError, SimulationError
from origami.lazy import lazy_attributes

#: Public name -> the module that defines it (imported on first use, PEP 562: ``import
#: origami.sim`` or ``origami simulate`` does not import every pattern module).
_LAZY = {
    "CreasePattern": "origami.pattern.model",
    "load": "origami.pattern.io",
    "save": "origami.pattern.io",
}


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY,
                                       modules={"library": "origami.pattern.library"})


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
