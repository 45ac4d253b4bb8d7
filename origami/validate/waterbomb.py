"""Waterbomb cases: the degree-6 waterbomb vertex (three degrees of freedom).

``waterbomb``
    Three alternate creases driven along an asymmetric path, the other three against the
    closure of the vertex (:func:`origami.kinematics.vertex.solve_closure`).

>>> [c.name for c in cases()]
['waterbomb']
"""

from __future__ import annotations

import math

import numpy as np

from origami.pattern import library
from origami.validate.harness import Motion, run_motion
from origami.validate.result import Case

__all__ = ["cases", "waterbomb_motion"]


def waterbomb_motion(name="waterbomb", drive_time=2.0) -> Motion:
    from origami.kinematics.vertex import solve_closure

    cp = library.waterbomb_vertex()
    sectors = np.radians([45.0, 90.0, 45.0, 45.0, 90.0, 45.0])
    # alternate creases as coordinates: their closure Jacobian of the other three is
    # well conditioned along the whole symmetric motion (smallest singular value >= 0.13)
    driven = (0, 2, 4)
    compared = (1, 3, 5)

    def symmetric(valley):
        """The symmetric state with every valley at ``valley`` (mountains from closure)."""
        guess = np.array([-valley, valley, valley, -valley, valley, valley])
        return solve_closure(sectors, guess, fixed=[1, 2, 4, 5])

    lo_state = symmetric(math.radians(15.0))
    hi_state = symmetric(math.radians(120.0))
    # an asymmetric path: the three driven folds move at different rates
    lo_d = lo_state[list(driven)]
    hi_d = hi_state[list(driven)] * np.array([1.0, 0.9, 1.0])

    def schedule(u):
        return lo_d + (hi_d - lo_d) * u

    start = np.full(cp.num_edges, np.nan)
    start[:6] = lo_state

    def predict(drv):
        out, prev = [], lo_state.copy()
        for row in drv:
            guess = prev.copy()
            guess[list(driven)] = row
            prev = solve_closure(sectors, guess, fixed=list(driven), tol=1e-13)
            out.append(prev[list(compared)])
        return np.array(out)

    return Motion(name=name, pattern={"library": "waterbomb_vertex", "params": {}}, cp=cp,
                   start=start, pinned=(0, 1, 2), driven=driven, schedule=schedule,
                   compared=compared, predict=predict, drive_time=drive_time)


def _waterbomb_case():
    desc = "waterbomb vertex (degree 6, 3 dof): folds 0, 2, 4 driven, 1, 3, 5 against closure"

    def run(st):
        return run_motion(waterbomb_motion(), st, tolerance=0.5, description=desc)
    return Case("waterbomb", "motion", desc, run, tier="standard", tolerance_deg=0.5,
                family="waterbomb")




def cases() -> list[Case]:
    """The waterbomb motion cases."""
    return [_waterbomb_case()]
