"""Miura-ori cases: a driven zigzag fold, every other fold against rigid theory.

``miura_2x2``, ``miura_3x3``
    The zigzag fold nearest the centre driven 10..160 degrees, the face nearest the centre
    pinned; theory :func:`origami.kinematics.miura.miura_edge_fold_angles` at the folding
    parameter measured from the driven fold.
``miura_corner_10x10``, ``miura_corner_20x20``
    Large sheets (121 and 441 vertices) driven from a corner: the face at one corner pinned,
    the zigzag fold at the opposite corner driven, so the drive's load crosses the whole
    sheet; every other fold against the numerical rigid-folding path
    (:func:`origami.kinematics.folding.rigid_fold_path`, continued from the closed-form
    state at the first driving angle) at the measured driving angle.  No soft-mode count
    (a dense eigenproblem of the whole sheet).

>>> [c.name for c in cases()][:2]
['miura_2x2', 'miura_3x3']
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline

from origami.errors import KinematicsError
from origami.pattern import library
from origami.tolerances import CLOSURE_ATOL, GEOMETRY_RTOL
from origami.validate.harness import Motion, run_motion
from origami.validate.result import Case

__all__ = ["CORNER_DRIVE_TIME", "PATH_END_DEG", "cases", "miura_corner_motion", "miura_motion"]

#: Angles (rad) by which a measured driving angle may precede the path's start and still
#: count as its start (rounding of the start state).
ANGLE_ATOL = 1e3 * CLOSURE_ATOL
#: Driven-fold angle (degrees) to which the rigid path of the corner-driven cases is followed.
PATH_END_DEG = 175.0


def zigzag_folds(cp) -> np.ndarray:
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
    zig = zigzag_folds(cp)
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


def miura_corner_motion(name, m, n, alpha_deg=60.0, start_deg=5.0, end_deg=60.0,
                        drive_time=2.0, path_steps=120) -> Motion:
    """The zigzag fold at the corner opposite the pinned corner face of an ``m x n``
    Miura-ori driven from ``2 start_deg`` to ``2 end_deg`` (the folding parameter theta of
    :func:`origami.kinematics.miura.miura_theta` from the zigzag angle); theory from
    :func:`origami.kinematics.folding.rigid_fold_path` along the driven fold."""
    from origami.kinematics.folding import rigid_fold_path
    from origami.kinematics.miura import miura_edge_fold_angles

    cp = library.miura_ori(m, n, sector_angle=alpha_deg, folded=False)
    alpha = math.radians(alpha_deg)
    x = cp.vertices_coords
    ev = cp.edges_vertices
    fold = np.isin(cp.edges_assignment, ("M", "V"))
    zig = zigzag_folds(cp)
    lo_corner = x.min(axis=0)
    hi_corner = x.max(axis=0)
    fc = np.array([x[list(f)].mean(axis=0) for f in cp.faces_vertices])
    face = int(np.argmin(np.linalg.norm(fc - lo_corner, axis=1)))
    mid = 0.5 * (x[ev[:, 0]] + x[ev[:, 1]])
    dist = np.linalg.norm(mid - hi_corner, axis=1)
    drive = int(np.flatnonzero(zig)[np.argmin(dist[zig])])
    sign = 1.0 if cp.edges_assignment[drive] == "V" else -1.0
    compared = tuple(int(e) for e in np.flatnonzero(fold) if e != drive)
    start = miura_edge_fold_angles(cp, alpha, math.radians(start_deg))
    lo = float(start[drive])
    hi_abs = float(abs(miura_edge_fold_angles(cp, alpha, math.radians(end_deg))[drive]))
    # the path to near the flat-folded state: a dynamic drive overshoots its rest angle
    # (measured on 10 x 10: 20 degrees beyond it), and an overshoot must still be compared
    target = sign * math.radians(PATH_END_DEG)
    path = rigid_fold_path(cp, {drive: target}, steps=path_steps,
                           start=np.where(fold, start, np.nan), root_face=face)
    along = sign * path.fold_angles[:, drive]
    if np.any(np.diff(along) <= 0):
        raise KinematicsError(f"{name}: the rigid path is not monotonic in the driven fold")
    # cubic interpolation between the path's states (its steps are ~1.4 degrees apart)
    spline = CubicSpline(along, path.fold_angles[:, list(compared)], axis=0,
                         extrapolate=False)

    def predict(drv):
        u = sign * drv[:, 0]
        # the first sample is the start state (equal to the path's first up to rounding)
        u = np.where((u < along[0]) & (u > along[0] - ANGLE_ATOL), along[0], u)
        return spline(u)

    hi = sign * hi_abs
    return Motion(name=name, pattern={"library": "miura_ori", "params": {
        "m": m, "n": n, "sector_angle": alpha_deg, "folded": False}}, cp=cp, start=start,
        pinned=tuple(int(v) for v in cp.faces_vertices[face]), driven=(drive,),
        schedule=lambda u: np.array([lo + (hi - lo) * u]), compared=compared,
        predict=predict, drive_time=drive_time)


#: Drive durations (s) of the corner-driven cases: the drive spring is calibrated on the
#: lightest vertex, the sheet's folding mode moves all of it; measured on 20 x 20 with a
#: 2 s ramp the driven fold reached only 34 of its 120 degrees (the 10 x 10 reaches 142).
CORNER_DRIVE_TIME = {10: 2.0, 20: 6.0}


def _corner_case(name, m, n, tier) -> Case:
    desc = (f"{m}x{n} Miura-ori (60 deg) driven from a corner: the far corner's zigzag fold "
            "10..120 deg, every fold against rigid_fold_path")

    def run(st):
        mo = miura_corner_motion(name, m, n, drive_time=CORNER_DRIVE_TIME.get(m, 2.0))
        return run_motion(mo, st, tolerance=0.5, description=desc, modes=False)
    return Case(name, "motion", desc, run, tier=tier, tolerance_deg=0.5, family="miura")


def _case(name, m, n, tier) -> Case:
    desc = f"{m}x{n} Miura-ori (60 deg), zigzag fold driven 10..160 deg"

    def run(st):
        return run_motion(miura_motion(name, m, n), st, tolerance=0.5, description=desc)
    return Case(name, "motion", desc, run, tier=tier, tolerance_deg=0.5, family="miura")


def cases() -> list[Case]:
    """The Miura-ori motion cases."""
    return [_case("miura_2x2", 2, 2, "fast"), _case("miura_3x3", 3, 3, "standard"),
            _corner_case("miura_corner_10x10", 10, 10, "slow"),
            _corner_case("miura_corner_20x20", 20, 20, "slow")]
