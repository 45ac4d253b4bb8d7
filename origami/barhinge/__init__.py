"""Bar-and-hinge reference model of origami sheets (independent of MuJoCo).

Bars carry stretching and shear of the panels, fold hinges the creases and panel-bending
hinges the panel diagonals; equilibrium is found by Newton's method under displacement or
force control and by an arc-length method (modified generalised displacement control)
through limit points.  Built on numpy and scipy.sparse only: importing it never imports
mujoco.

* :mod:`origami.barhinge.laws` - the stiffness laws, with their sources and derivations
* :mod:`origami.barhinge.elements` - bar length and dihedral angle with exact derivatives
* :mod:`origami.barhinge.model` - :class:`BarHingeModel`, :func:`model_from_pattern`
* :mod:`origami.barhinge.solve` - Newton and arc-length solvers, :class:`EquilibriumPath`
* :mod:`origami.barhinge.reference` - closed-form references (Kresling truss, Miura path)
"""

from origami.barhinge.model import BarHingeError, BarHingeModel, barhinge_model, model_from_pattern
from origami.barhinge.solve import (
    EquilibriumPath,
    solve_arclength,
    solve_displacement,
    solve_force,
)

__all__ = [
    "BarHingeError",
    "BarHingeModel",
    "EquilibriumPath",
    "barhinge_model",
    "model_from_pattern",
    "solve_arclength",
    "solve_displacement",
    "solve_force",
]
