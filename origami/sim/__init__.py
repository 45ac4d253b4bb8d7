"""MuJoCo 4 dynamics of crease patterns: scenes, the lean flex model, simulation, measurement.

>>> from origami.sim import load_scene, build_model
>>> from origami.sim.scene import builtin_scene_path
>>> built = build_model(load_scene(builtin_scene_path("main_scene")))
>>> built.model.nflex >= 1
True

The public names are imported on first use (PEP 562): ``import origami.sim.scene`` (the
scene documents, which do not need MuJoCo) does not import the model builder, the runner
or MuJoCo itself.
"""

from __future__ import annotations

from origami.lazy import lazy_attributes
from origami.sim import _gl  # noqa: F401  (must run before mujoco is imported)

#: Public name -> the module that defines it.
_LAZY = {
    "BuiltModel": "origami.sim.build",
    "build_model": "origami.sim.build",
    "build_spec": "origami.sim.build",
    "derive_options": "origami.sim.build",
    "SimResult": "origami.sim.run",
    "Simulation": "origami.sim.run",
    "simulate": "origami.sim.run",
    "Scene": "origami.sim.scene",
    "builtin_scenes": "origami.sim.scene",
    "load_scene": "origami.sim.scene",
    "scene_to_dict": "origami.sim.scene",
}

__all__ = sorted(_LAZY)


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
