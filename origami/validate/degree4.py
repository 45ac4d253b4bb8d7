"""Degree-4 vertex cases: one crease driven, the other three against rigid theory.

``degree4_flat_b0/b1``, ``degree4_generic_b0/b1``
    Degree-4 vertices, flat-foldable (60, 100, 120, 80) and generic (80, 100, 95, 85), on
    both branches; theory :func:`origami.kinematics.vertex.degree4_fold_angles`.

>>> [c.name for c in cases()][:2]
['degree4_flat_b0', 'degree4_flat_b1']
"""

from __future__ import annotations

import math

import numpy as np

from origami.errors import KinematicsError
from origami.pattern import library
from origami.validate.harness import Motion, run_motion
from origami.validate.result import Case

__all__ = ["FLAT_SECTORS", "GENERIC_SECTORS", "cases", "degree4_motion"]

FLAT_SECTORS = (60.0, 100.0, 120.0, 80.0)
GENERIC_SECTORS = (80.0, 100.0, 95.0, 85.0)


def degree4_motion(name, sectors_deg, branch, *, driving_fold=0, start_deg=10.0,
                   end_deg=170.0, drive_time=2.0) -> Motion:
    """Crease ``driving_fold`` of a degree-4 vertex driven from ``start_deg`` towards
    ``end_deg`` along ``branch`` (stopping 2 degrees before a dead point)."""
    from origami.kinematics.vertex import degree4_fold_angles

    s = np.radians(sectors_deg)
    cp = library.degree4_vertex(sectors_deg, assignments="UUUU")
    grid = np.radians(np.linspace(start_deg, end_deg, 321))
    vals = degree4_fold_angles(s, grid, driving_fold, branch)
    finite = np.isfinite(vals).all(axis=1)
    if not finite[0]:
        raise KinematicsError(f"{name}: branch {branch} does not reach {start_deg} degrees")
    last = int(np.flatnonzero(~finite)[0]) - 1 if (~finite).any() else len(grid) - 1
    hi = float(grid[last]) - (math.radians(2.0) if last < len(grid) - 1 else 0.0)
    lo = math.radians(start_deg)
    start = np.full(cp.num_edges, np.nan)
    start[:4] = degree4_fold_angles(s, lo, driving_fold, branch)
    others = tuple(i for i in range(4) if i != driving_fold)

    def predict(drv):
        full = degree4_fold_angles(s, np.clip(drv[:, 0], -2 * np.pi + 1e-12, 2 * np.pi),
                                   driving_fold, branch)
        return np.atleast_2d(full)[:, list(others)]

    # pin the face between creases driving_fold and driving_fold + 1 (vertices 0, d+1, d+2)
    pinned = (0, driving_fold + 1, (driving_fold + 1) % 4 + 1)
    return Motion(name=name, pattern={"library": "degree4_vertex", "params": {
        "sector_angles": list(map(float, sectors_deg)), "assignments": "UUUU"}}, cp=cp,
        start=start, pinned=pinned, driven=(driving_fold,),
        schedule=lambda u: np.array([lo + (hi - lo) * u]), compared=others, predict=predict,
        drive_time=drive_time)


def _case(name, sectors, branch, desc) -> Case:
    def run(st):
        return run_motion(degree4_motion(name, sectors, branch), st, tolerance=0.5,
                          description=desc)
    return Case(name, "motion", desc, run, tier="fast", tolerance_deg=0.5, family="degree4")


def cases() -> list[Case]:
    """The degree-4 motion cases."""
    return [
        _case("degree4_flat_b0", FLAT_SECTORS, 0,
              "flat-foldable degree-4 vertex (60,100,120,80), branch 0"),
        _case("degree4_flat_b1", FLAT_SECTORS, 1,
              "flat-foldable degree-4 vertex (60,100,120,80), branch 1"),
        _case("degree4_generic_b0", GENERIC_SECTORS, 0,
              "generic degree-4 vertex (80,100,95,85), branch 0"),
        _case("degree4_generic_b1", GENERIC_SECTORS, 1,
              "generic degree-4 vertex (80,100,95,85), branch 1"),
    ]
