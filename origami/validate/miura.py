"""Miura-ori cases: a driven zigzag fold, every other fold against rigid theory.

``miura_2x2``, ``miura_3x3``
    The zigzag fold nearest the centre driven 10..160 degrees, the face nearest the centre
    pinned; theory :func:`origami.kinematics.miura.miura_edge_fold_angles` at the folding
    parameter measured from the driven fold.

>>> [c.name for c in cases()][:2]
['miura_2x2', 'miura_3x3']
"""

from __future__ import annotations

import math

import numpy as np

from origami.pattern import library
from origami.tolerances import GEOMETRY_RTOL
from origami.validate.harness import Motion, run_motion
from origami.validate.result import Case

__all__ = ["cases", "miura_motion"]


def _zigzag_folds(cp) -> np.ndarray:
    """(E,) bool: folds that are not parallel to y (the zigzag creases)."""
    x = cp.vertices_coords
    ev = cp.edges_vertices
    fold = np.isin(cp.edges_assignment, ("M", "V"))
    scale = float(np.ptp(x, axis=0).max()) or 1.0
    return fold & (np.abs(x[ev[:, 1], 0] - x[ev[:, 0], 0]) > GEOMETRY_RTOL * scale)


def miura_motion(name, m, n, alpha_deg=60.0, start_deg=5.0, end_deg=80.0,
                 drive_time=2.0) -> Motion:
    """The centre zigzag fold of an ``m x n`` Miura-ori driven from ``2 start_deg`` to
    ``2 end_deg``; the centre face pinned; closed-form theory."""
    from origami.kinematics.miura import miura_edge_fold_angles, miura_theta

    cp = library.miura_ori(m, n, sector_angle=alpha_deg, folded=False)
    alpha = math.radians(alpha_deg)
    start = miura_edge_fold_angles(cp, alpha, math.radians(start_deg))
    x = cp.vertices_coords
    ev = cp.edges_vertices
    fold = np.isin(cp.edges_assignment, ("M", "V"))
    zig = _zigzag_folds(cp)
    centre = x.mean(axis=0)
    mid = 0.5 * (x[ev[:, 0]] + x[ev[:, 1]])
    dist = np.linalg.norm(mid - centre, axis=1)
    drive = int(np.flatnonzero(zig)[np.argmin(dist[zig])])
    sign = 1.0 if cp.edges_assignment[drive] == "V" else -1.0
    compared = tuple(int(e) for e in np.flatnonzero(fold) if e != drive)
    fc = np.array([x[list(f)].mean(axis=0) for f in cp.faces_vertices])
    face = cp.faces_vertices[int(np.argmin(np.linalg.norm(fc - centre, axis=1)))]
    lo, hi = 2 * math.radians(start_deg), 2 * math.radians(end_deg)

    def predict(drv):
        out = []
        for z in drv[:, 0]:
            th = float(miura_theta(alpha, zigzag=min(abs(float(z)), math.pi)))
            out.append(miura_edge_fold_angles(cp, alpha, th)[list(compared)])
        return np.array(out)

    return Motion(name=name, pattern={"library": "miura_ori", "params": {
        "m": m, "n": n, "sector_angle": alpha_deg, "folded": False}}, cp=cp, start=start,
        pinned=tuple(int(v) for v in face), driven=(drive,),
        schedule=lambda u: np.array([sign * (lo + (hi - lo) * u)]), compared=compared,
        predict=predict, drive_time=drive_time)


def _case(name, m, n, tier) -> Case:
    desc = f"{m}x{n} Miura-ori (60 deg), zigzag fold driven 10..160 deg"

    def run(st):
        return run_motion(miura_motion(name, m, n), st, tolerance=0.5, description=desc)
    return Case(name, "motion", desc, run, tier=tier, tolerance_deg=0.5, family="miura")


def cases() -> list[Case]:
    """The Miura-ori motion cases."""
    return [_case("miura_2x2", 2, 2, "fast"), _case("miura_3x3", 3, 3, "standard")]
