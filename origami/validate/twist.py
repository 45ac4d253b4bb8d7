"""Square-twist cases: a pattern that is not rigidly foldable with its flat-foldable
assignment, and a rigid mode it has with another one.

``square_twist``
    Twisting the square twist (its four central creases driven together as mountains, the
    flat-foldable assignment) is not rigid: the theory
    (:func:`origami.kinematics.folding.rigid_fold_path`) must raise KinematicsError and the
    simulation must show strain or bent faces.
``square_twist_rigid_mode``
    With a *single* central crease driven the square twist folds rigidly, with a
    mountain-valley assignment that is not the flat-foldable one
    (:data:`TWIST_RIGID_SIGNS`); compared with ``rigid_fold_path`` on that branch.

>>> [c.name for c in cases()]
['square_twist', 'square_twist_rigid_mode']
"""

from __future__ import annotations

import math
import time

import numpy as np

from origami.errors import KinematicsError
from origami.pattern import library
from origami.validate.harness import Motion, run_motion
from origami.validate.result import Case

__all__ = ["TWIST_FACE_RIGIDITY", "TWIST_FLATNESS_DEG", "TWIST_RIGID_SIGNS", "TWIST_STRAIN",
           "cases"]

#: strain / face-flatness levels that count as "the sheet had to deform" (a rigidly foldable
#: sheet under the same drive stays below 1e-4 strain and 0.1 degree)
TWIST_STRAIN = 1e-3
TWIST_FLATNESS_DEG = 1.0
#: Face rigidity of the twisting case unless the settings give one: the card's own plate
#: stiffness (a paper square twist twists by bending its faces).  With the scene's default
#: (100, near-rigid faces) the drive is blocked instead: measured final lag of the driven
#: folds behind their rest angles up to 77 degrees, strain 3.5e-4, faces within 0.08 degree,
#: so the ``simulation_deforms`` check (strain >= 1e-3 or faces >= 1 degree) fails there.
TWIST_FACE_RIGIDITY = 1.0


def _square_twist_case():
    desc = ("square twist (30 deg) twisting: the four central creases driven together to "
            "-60 deg (mountains, the flat-foldable assignment); theory must refuse, "
            "simulation must strain or bend faces")

    def run(st):
        from origami.kinematics import folding

        if st.face_rigidity is None:
            st = st.replace(face_rigidity=TWIST_FACE_RIGIDITY)
        from origami.kinematics.folding import rigid_fold_path

        # (renamed from flat_branches in the kinematics module; accept either)
        flat_tangents = getattr(folding, "flat_fold_tangents", None) or folding.flat_branches

        t0 = time.perf_counter()
        cp = library.square_twist()
        target = -math.radians(60.0)
        signs = np.where(cp.edges_assignment == "V", 1.0,
                         np.where(cp.edges_assignment == "M", -1.0, 0.0))
        theory = "rigidly foldable"
        refused = False
        try:
            rigid_fold_path(cp, dict.fromkeys(range(4), target), steps=20, signs=signs)
        except KinematicsError as exc:
            theory = f"not rigidly foldable (KinematicsError: {exc})"
            refused = True
        # the other rigid modes of the twist (other mountain-valley assignments)
        lines = flat_tangents(cp)
        hinge = np.isfinite(lines).any(axis=0)
        match = [bool(np.all(np.sign(np.nan_to_num(r))[hinge] * signs[hinge] > 0) or np.all(
            np.sign(np.nan_to_num(r))[hinge] * signs[hinge] < 0)) for r in lines]
        start = np.zeros(cp.num_edges)
        start[cp.edges_assignment == "B"] = np.nan
        centre = cp.vertices_coords.mean(axis=0)
        fc = np.array([cp.vertices_coords[list(f)].mean(axis=0) for f in cp.faces_vertices])
        centre_face = int(np.argmin(np.linalg.norm(fc - centre, axis=1)))
        folds = [int(e) for e in np.flatnonzero(np.isin(cp.edges_assignment, ("M", "V")))]
        mo = Motion(name="square_twist", pattern={"library": "square_twist", "params": {}},
                     cp=cp, start=start,
                     pinned=tuple(int(v) for v in cp.faces_vertices[centre_face][:3]),
                     driven=(0, 1, 2, 3), schedule=lambda u: np.full(4, target * u),
                     compared=tuple(e for e in folds if e > 3), predict=None, drive_time=2.0,
                     max_strain=0.5)
        res = run_motion(mo, st, tolerance=None, kind="not_rigid", description=desc,
                          theory=theory)
        res.checks["theory_refuses"] = refused
        deformed = (res.max_strain >= TWIST_STRAIN) or (res.max_flatness_deg
                                                          >= TWIST_FLATNESS_DEG)
        res.checks["simulation_deforms"] = bool(deformed)
        res.extra["final_driven_deg"] = res.series["driving_deg"][-1].tolist()
        res.extra["final_rest_deg"] = res.series["rest_deg"][-1].tolist()
        res.extra["flat_branch_lines"] = int(len(lines))
        res.extra["branches_with_assignment_signs"] = int(sum(match))
        res.passed = all(res.checks.values())
        res.wall_time_s = time.perf_counter() - t0
        return res

    return Case("square_twist", "not_rigid", desc, run, tier="fast", family="twist")


#: fold signs (edges 0-11: the central square, then each corner's valley and mountain) of a
#: rigid mode of the square twist with a mountain-valley assignment that is not the
#: flat-foldable one: what the simulation follows when one central crease is driven
TWIST_RIGID_SIGNS = (-1, 1, 1, -1, 1, -1, -1, -1, -1, 1, 1, 1)


def _twist_rigid_motion(name="square_twist_rigid_mode") -> Motion:
    from origami.kinematics.folding import rigid_fold_path

    cp = library.square_twist()
    signs = np.zeros(cp.num_edges)
    signs[:12] = TWIST_RIGID_SIGNS
    path = rigid_fold_path(cp, {0: -math.radians(100.0)}, steps=200, signs=signs)
    drive_path = path.fold_angles[:, 0]
    folds = [int(e) for e in np.flatnonzero(np.isin(cp.edges_assignment, ("M", "V")))]
    compared = tuple(e for e in folds if e != 0)
    lo, hi = -math.radians(5.0), -math.radians(90.0)
    start = np.array([np.interp(-lo, -drive_path, path.fold_angles[:, e])
                      if cp.edges_assignment[e] in ("M", "V") else np.nan
                      for e in range(cp.num_edges)])

    def predict(drv):
        x = -drv[:, 0]
        return np.column_stack([np.interp(x, -drive_path, path.fold_angles[:, e],
                                          left=np.nan, right=np.nan) for e in compared])

    centre = cp.vertices_coords.mean(axis=0)
    fc = np.array([cp.vertices_coords[list(f)].mean(axis=0) for f in cp.faces_vertices])
    far = int(np.argmax(np.linalg.norm(fc - centre, axis=1)))
    return Motion(name=name, pattern={"library": "square_twist", "params": {}}, cp=cp,
                   start=start, pinned=tuple(int(v) for v in cp.faces_vertices[far][:3]),
                   driven=(0,), schedule=lambda u: np.array([lo + (hi - lo) * u]),
                   compared=compared, predict=predict, drive_time=2.0)


def _twist_rigid_case():
    desc = ("square twist (30 deg) with one central crease driven to -90 deg: it folds "
            "rigidly with a non-flat-foldable assignment (TWIST_RIGID_SIGNS), against "
            "rigid_fold_path on that branch")

    def run(st):
        return run_motion(_twist_rigid_motion(), st, tolerance=0.5, description=desc)

    return Case("square_twist_rigid_mode", "motion", desc, run, tier="fast", tolerance_deg=0.5,
                family="twist")




def cases() -> list[Case]:
    """The square-twist cases."""
    return [_square_twist_case(), _twist_rigid_case()]
